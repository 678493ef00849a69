#!/usr/bin/env bash
# What two threads can gain on this host at most.  For one bench_step
# benchmark, ROUNDS times: the one-thread benchmark alone on each core
# (pinned), then two copies of it at once, one per core (independent
# processes: no shared data, no barrier), then the two-thread benchmark
# (on the same two cores).  Prints each round, the medians of each column and
# the medians of
#   fast     the faster core alone (the one-thread figure to beat),
#   ceiling  the two copies' summed rate over `fast`: what a perfect two-thread
#            engine would give over the faster core,
#   2t       the two-thread rate over `fast`, and over the two copies' sum
#            (the share of the ceiling the engine reaches).
# The copies' timed windows overlap only roughly (each benchmark times its
# last pass), so the ceiling carries a few per cent of noise: above 2x, one
# copy ran faster beside the other than alone.
#   scripts/bench_ceiling.sh [ROUNDS] [BENCH] [BIN]
# BENCH is a bench_step name up to its replication, e.g. HertzMindlinViscous/rep:1
# (N = 4000, the default), HertzMindlinViscous/rep:2 (N = 32000), Reference/rep:1;
# /threads:1/store:0 and /threads:2/store:0 are appended.  ROUNDS defaults to 3,
# BIN to build/bin/bench_step.
set -euo pipefail
rounds=${1:-3}
bench=${2:-HertzMindlinViscous/rep:1}
bin=${3:-build/bin/bench_step}
if ! [[ $rounds =~ ^[1-9][0-9]*$ ]]; then
  sed -n '2,20p' "$0" >&2
  exit 2
fi
[ -x "$bin" ] || { echo "bench_ceiling.sh: no $bin (build first: scripts/build.sh)" >&2; exit 2; }
taskset -c 0,1 true 2>/dev/null || { echo "bench_ceiling.sh: needs CPUs 0 and 1" >&2; exit 2; }
one="$bench/threads:1/store:0"
two="$bench/threads:2/store:0"
for f in "$one" "$two"; do
  "$bin" --benchmark_list_tests --benchmark_filter="$f" 2>/dev/null | grep -q . ||
    { echo "bench_ceiling.sh: no benchmark matches $f" >&2; exit 2; }
done
rate() {  # rate FILTER CPUS: particle-steps/s in millions (the benchmark's own minimum time)
  local v
  v=$(taskset -c "$2" "$bin" --benchmark_filter="$1" 2>&1 |
    grep -o 'particle_steps/s=[0-9.]*M' | head -1 | grep -o '[0-9.]*' || true)
  [ -n "$v" ] || { echo "bench_ceiling.sh: no rate from $1 on CPUs $2" >&2; return 1; }
  echo "$v"
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-6s %8s %8s %16s %8s\n' round cpu0 cpu1 "both at once" 2t
for ((k = 0; k < rounds; ++k)); do
  c0=$(rate "$one" 0)
  c1=$(rate "$one" 1)
  rate "$one" 0 >"$tmp/a" &
  rate "$one" 1 >"$tmp/b"
  wait "$!"
  p0=$(cat "$tmp/a") p1=$(cat "$tmp/b")
  t2=$(rate "$two" 0,1)
  printf '%-6s %8s %8s %7s + %-6s %8s\n' "$k" "$c0" "$c1" "$p0" "$p1" "$t2"
  echo "$c0 $c1 $p0 $p1 $t2" >>"$tmp/rounds"
done
awk '
  function median(v, n,   i, j, t) {
    for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
    return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
  }
  {
    n++
    for (c = 1; c <= 5; ++c) col[c, n] = $c + 0
    fast = $1 + 0 > $2 + 0 ? $1 + 0 : $2 + 0
    f[n] = fast; c2[n] = ($3 + $4) / fast; t[n] = $5 / fast; e[n] = $5 / ($3 + $4)
  }
  END {
    for (c = 1; c <= 5; ++c) { for (i = 1; i <= n; ++i) v[i] = col[c, i]; m[c] = median(v, n) }
    printf "%-6s %8.3f %8.3f %7.3f + %-6.3f %8.3f\n", "median", m[1], m[2], m[3], m[4], m[5]
    printf "medians: fast core %.2fe6; ceiling %.2fx; two threads %.2fx the fast core, %.0f%% of the ceiling\n",
      median(f, n), median(c2, n), median(t, n), 100 * median(e, n)
  }' "$tmp/rounds"
