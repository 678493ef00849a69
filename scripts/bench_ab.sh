#!/usr/bin/env bash
# Interleaved A/B of bench_step binaries on this (noisy, shared) host: runs
# each binary in turn, ROUNDS times, on the benchmarks matching FILTER, and
# prints each binary's particle-steps/s (in millions), sorted, so that a
# phase of the host hits both alike.  Compare medians.
#   scripts/bench_ab.sh FILTER ROUNDS BIN...
#   git worktree add ../old <rev> && ../old/scripts/build.sh
#   scripts/bench_ab.sh 'HertzMindlinViscous/rep:1/threads:2/store:0' 5 ../old/build/bin/bench_step build/bin/bench_step
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,8p' "$0" >&2
  exit 2
fi
filter=$1 rounds=$2
shift 2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((k = 0; k < rounds; ++k)); do
  for b in "$@"; do
    v=$("$b" --benchmark_filter="$filter" --benchmark_min_time=0.5 2>&1 |
      grep -o 'particle_steps/s=[0-9.]*M' | head -1 | grep -o '[0-9.]*' || true)
    echo "$b ${v:-failed}" >>"$out"
  done
done
for b in "$@"; do
  printf '%s: ' "$b"
  awk -v b="$b" '$1 == b {print $2}' "$out" | sort -g | tr '\n' ' '
  echo
done
