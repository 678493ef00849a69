#!/usr/bin/env bash
# End-to-end check of the custom-protocol example, as a user would do it:
#   1. install a built wetdem tree into a prefix,
#   2. configure and build this folder against that prefix (find_package(wetdem),
#      wetdem::protocol_support), producing ./build/wetdem_protocol_relax.so,
#   3. compile the installed wetdem/run/run.hpp (it includes support/scales.hpp),
#   4. run recipe.json (prepare_gas, then relax) with the installed wetdem and
#      check relax.csv: the kinetic energy fell, the stage stopped at the first
#      row below e_stop,
#   5. run it again, stopped (SIGTERM) after a checkpoint, resume it, and
#      compare its relax.csv byte for byte with the uninterrupted run's.
#
# usage: run.sh [BUILD_TREE] [PREFIX] [OUT_DIR]
#   BUILD_TREE  a configured and built wetdem tree (default: ../../build)
#   PREFIX      where to install wetdem (default: a new temporary folder)
#   OUT_DIR     folder for the two runs' folders (default: temporary)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build_tree=$(cd "${1:-$here/../../build}" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/wetdem-custom-protocol.XXXXXX")
prefix=${2:-$tmp/prefix}
out=${3:-$tmp/out}
e_stop=1e-3  # as in recipe.json

echo "== installing $build_tree into $prefix"
cmake --install "$build_tree" --prefix "$prefix" > "$tmp/install.log"

echo "== building the example against $prefix"
rm -rf "$here/build"  # a build of an earlier run would keep that run's wetdem (its cached wetdem_DIR)
cmake -S "$here" -B "$here/build" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/configure.log"
cmake --build "$here/build" > "$tmp/build.log"
test -f "$here/build/wetdem_protocol_relax.so"

echo "== compiling the installed wetdem/run/run.hpp against wetdem::run"
mkdir -p "$tmp/headers"
printf '#include "wetdem/run/run.hpp"\n' > "$tmp/headers/check.cpp"
cat > "$tmp/headers/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.22)
project(wetdem_check_headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(wetdem REQUIRED)
add_library(check OBJECT check.cpp)
target_link_libraries(check PRIVATE wetdem::run)
CMAKE
cmake -S "$tmp/headers" -B "$tmp/headers/build" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/headers.log"
cmake --build "$tmp/headers/build" >> "$tmp/headers.log"

unset WETDEM_MODULE_PATH  # the installed wetdem finds its own modules next to its library
wetdem=$prefix/bin/wetdem
# A checkpoint every few milliseconds of wall time, so that the stop below
# falls after one inside the relax stage.
set_ckpt=(--set /output/checkpoint_minutes=0.0001)

echo "== running recipe.json -> $out/ref"
(cd "$here" && "$wetdem" run recipe.json --out "$out/ref" -q "${set_ckpt[@]}")
table=$out/ref/relax.csv
grep -q "$here/build/wetdem_protocol_relax.so" "$out/ref/run.json"
head -n 1 "$table" | grep -qx "step,time,e_kin"
# At least a few rows; E_kin fell by 100 times and more from the first row to
# the last; every row but the last is at or above e_stop, the last below.
awk -F, -v s="$e_stop" 'NR == 2 { first = $3 } NR > 1 { if (NR > 2 && prev < s) bad = 1; prev = $3; n++ }
  END { printf "%d rows, e_kin %g -> %g (e_stop %g)\n", n, first, prev, s
        exit !(n >= 5 && !bad && prev < s && prev < 0.01 * first) }' "$table"
echo "== ok: the kinetic energy fell and the stage stopped at the first row below e_stop"

echo "== running it again, stopped after a checkpoint in relax, then resumed -> $out/cut"
(cd "$here" && exec "$wetdem" run recipe.json --out "$out/cut" -q "${set_ckpt[@]}") &
pid=$!
rows_ref=$(($(wc -l < "$table") - 1))
for _ in $(seq 2000); do
  if [ -f "$out/cut/checkpoint.bin" ] && [ -f "$out/cut/relax.csv" ] &&
     [ "$(wc -l < "$out/cut/relax.csv")" -gt $((rows_ref / 3)) ]; then break; fi
  sleep 0.01
done
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
[ "$status" -eq 3 ] || { echo "expected the stop on request (exit 3), got $status" >&2; exit 1; }
rows_cut=$(($(wc -l < "$out/cut/relax.csv") - 1))
[ "$rows_cut" -lt "$rows_ref" ] || { echo "the run ended before the stop" >&2; exit 1; }
"$wetdem" run --resume "$out/cut" -q
grep -q "resumed from" "$out/cut/log.txt"
cmp "$table" "$out/cut/relax.csv"
echo "== ok: stopped at row $rows_cut of $rows_ref, the resumed run wrote the same relax.csv"
