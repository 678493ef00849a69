#!/usr/bin/env bash
# Every run behind docs/reproduction.md, with the exact commands.  Each step is
# resumable: run this script again after an interruption and it continues
# (`wetdem run --resume`, `wetdem sweep` skips finished variants).
#
#   scripts/reproduction/run_all.sh [RUNS_DIR] [JOBS]     (defaults: runs, 2)
#
# Then: PYTHONPATH=build/python /usr/bin/python3 -m wetdem.reproduction plot RUNS_DIR docs/figures
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-runs}
jobs=${2:-2}
wetdem=build/bin/wetdem
[ -x "$wetdem" ] || scripts/build.sh
mkdir -p "$runs"

run() {  # name recipe [--set ...]
  local name=$1 recipe=$2; shift 2
  if [ -f "$runs/$name/run.json" ]; then
    grep -q "finished:" "$runs/$name/log.txt" 2>/dev/null && { echo "run_all: $name done"; return 0; }
    "$wetdem" run --resume "$runs/$name" -q --threads "$jobs"
  else
    "$wetdem" run "$recipe" --out "$runs/$name" -q "$@"
  fi
}

# Sweeps first (many short runs, $jobs at a time), the long N = 4000 cycle last.
# A failed sweep or run is reported and the others still run; the exit status
# says whether everything finished.
failed=()
# The Table 1 and rolling sweeps at N = 300 (recipes/sweeps/n300/): what
# Figs. 4-7 of docs/reproduction.md show today (about 2 h on 2 cores, without
# `rolling`, last: with the recipes' zeta_roll = 1e-4 its aggregation does not
# reach equilibrium in 2e7 steps, docs/model-choices.md).
for s in table1_phi0 table1_V0 table1_Vm rolling_damped rolling_none_damped rolling_none rolling; do
  "$wetdem" sweep "recipes/sweeps/n300/$s.json" --out "$runs/n300_$s" -j "$jobs" || failed+=("n300_$s")
done
# The plan's hypotheses (docs/reproduction.md, "Plan of runs"): loading_baseline is
# the control every loading_* and reference_zeta_roll sample is paired with.
for s in reference_cycle reference_seeds reference_seeds_dt reference_seeds_f02 agitation_convention loading_baseline \
    loading_tolerances loading_mass_factor loading_creep loading_ramp loading_P_star_min reference_zeta_roll reference_zeta_roll_limit table1_phi0 table1_V0 table1_Vm rolling rolling_none finite_size; do
  "$wetdem" sweep "recipes/sweeps/$s.json" --out "$runs/$s" -j "$jobs" || failed+=("$s")
done
# Where the rolling damping acts (docs/reproduction.md, run 5c): an aggregate made at one
# zeta_roll (scripts/reproduction/zeta_roll_stages/aggregate.json), loaded to P* = 10 at another (compress.json
# from that run's folder); each sample pairs with the same seed of loading_baseline.
for s in 1 2 3 4 5; do
  for pair in 1e-05:1e-04 1e-06:1e-04 1e-04:1e-05; do
    a=${pair%:*} l=${pair#*:}
    agg="zeta_roll_stages_aggregates/zeta_roll=$a,seed=$s"
    run "$agg" scripts/reproduction/zeta_roll_stages/aggregate.json --set "/contact_laws/2/zeta_roll=$a" --set "/seed=$s" \
      --threads 1 || { failed+=("$agg"); continue; }
    run "zeta_roll_stages/aggregate_${a}_load_${l},seed=$s" scripts/reproduction/zeta_roll_stages/compress.json \
      --set "/particles/from=$(realpath "$runs/$agg")" --set "/contact_laws/2/zeta_roll=$l" --threads 1 ||
      failed+=("zeta_roll_stages/aggregate_${a}_load_${l},seed=$s")
  done
done
# Fig. 2(b): the cohesionless cycle at N = 300 (about a minute on one thread).
run dry_300 recipes/dry.json --set /particles/count=300 --threads 1 || failed+=(dry_300)
run reference_4000 recipes/reference.json --threads "$jobs" || failed+=(reference_4000)
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_all: FAILED: ${failed[*]} (see their log.txt / status.csv; run again to resume)" >&2
  exit 1
fi
echo "run_all: done; now PYTHONPATH=build/python /usr/bin/python3 -m wetdem.reproduction plot $runs docs/figures"
