#!/usr/bin/env bash
# The tests that run a thread team, under ThreadSanitizer: a data race between
# the threads of the force loop (a grain's force written by one thread while
# another reads it, a sum read before its barrier) stops them with a report.
# Built with clang and LLVM's OpenMP run time, whose Archer tool tells TSan
# about OpenMP's barriers (GCC's libgomp is not instrumented, and TSan would
# report races that are not there).  Used by .ci/run.
#   scripts/tsan.sh [BUILD_DIR]      (default build-tsan)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-tsan}
scripts/setup-debian.sh --tsan
archer=$(dpkg -L libomp-14-dev 2>/dev/null | grep -m 1 '/libarcher\.so$' || true)
[ -n "$archer" ] || { echo "tsan: libarcher.so not found (package libomp-14-dev)" >&2; exit 1; }
CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETDEM_TSAN=ON \
  -DWETDEM_BENCH=OFF >/dev/null
# every test program that runs the force loop with two or three threads
tests=(test_determinism test_law_composition)
cmake --build "$dir" -j"$(nproc)" --target "${tests[@]}"
export OMP_TOOL_LIBRARIES=$archer TSAN_OPTIONS="halt_on_error=1 ignore_noninstrumented_modules=1"
for t in "${tests[@]}"; do
  echo "tsan: $t"
  "$dir/tests/$t" --gtest_brief=1
done
echo "tsan: no data race"
