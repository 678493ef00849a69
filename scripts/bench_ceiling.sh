#!/usr/bin/env bash
# What two threads can gain on this host at most.  For one bench_step
# benchmark (one thread), ROUNDS times: the benchmark alone on each core
# (pinned), then two copies at once, one per core (independent processes:
# no shared data, no barrier), then the two-thread version of the benchmark
# (unpinned).  Prints each round and the medians of
#   fast     the faster core alone (the one-thread figure to beat),
#   ceiling  the two copies' summed rate over `fast`: what a perfect two-thread
#            engine would give over the faster core,
#   2t       the two-thread rate over `fast`, and over the two copies' sum
#            (the share of the ceiling the engine reaches).
#   scripts/bench_ceiling.sh [ROUNDS] [BENCH] [BIN]
# defaults: 3, HertzMindlinViscous/rep:1 (N = 4000, store:0), build/bin/bench_step
set -euo pipefail
rounds=${1:-3}
bench=${2:-HertzMindlinViscous/rep:1}
bin=${3:-build/bin/bench_step}
[ -x "$bin" ] || { echo "bench_ceiling.sh: no $bin (build first: scripts/build.sh)" >&2; exit 2; }
[ "$(nproc)" -ge 2 ] || { echo "bench_ceiling.sh: needs two cores" >&2; exit 2; }
one="$bench/threads:1/store:0"
two="$bench/threads:2/store:0"
rate() {  # rate FILTER [CPU]: particle-steps/s in millions
  local pin=()
  [ -n "${2:-}" ] && pin=(taskset -c "$2")
  "${pin[@]}" "$bin" --benchmark_filter="$1" --benchmark_min_time=1 2>&1 |
    grep -o 'particle_steps/s=[0-9.]*M' | head -1 | grep -o '[0-9.]*' || echo nan
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-6s %8s %8s %16s %8s\n' round cpu0 cpu1 "both at once" 2t
for ((k = 0; k < rounds; ++k)); do
  c0=$(rate "$one" 0)
  c1=$(rate "$one" 1)
  rate "$one" 0 >"$tmp/a" &
  rate "$one" 1 >"$tmp/b"
  wait
  p0=$(cat "$tmp/a") p1=$(cat "$tmp/b")
  t2=$(rate "$two")
  printf '%-6s %8s %8s %7s + %-6s %8s\n' "$k" "$c0" "$c1" "$p0" "$p1" "$t2"
  echo "$c0 $c1 $p0 $p1 $t2" >>"$tmp/rounds"
done
awk '
  function median(v, n,   i, j, t) {
    for (i = 1; i <= n; ++i) for (j = i + 1; j <= n; ++j) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
    return n % 2 ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
  }
  { n++; fast = $1 > $2 ? $1 : $2; f[n] = fast; c[n] = ($3 + $4) / fast; t[n] = $5 / fast; e[n] = $5 / ($3 + $4) }
  END {
    printf "medians: fast core %.2fe6; ceiling %.2fx; two threads %.2fx the fast core, %.0f%% of the ceiling\n",
      median(f, n), median(c, n), median(t, n), 100 * median(e, n)
  }' "$tmp/rounds"
