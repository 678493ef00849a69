#!/usr/bin/env bash
# A 4-variant N = 100 sweep on the real engines, each compared with the same
# sweep run in process (`wetdem sweep -j 2`):
#   1. Slurm: a job array on a one-node cluster started here (munged, slurmctld,
#      slurmd on localhost, generated config); one task is requeued mid-run (as
#      a preemption does) and resumes from its checkpoint; another is cancelled
#      mid-run (scancel), the re-submission runs only that one, it resumes;
#      `--collect` gives the same results.csv;
#   2. GNU parallel on `--list`: one variant's run is stopped mid-run (SIGTERM),
#      a second pass resumes it;
#   3. the shipped Snakemake workflow (scripts/cluster/Snakefile), run once.
# The daemons are stopped on exit, whatever happens; every wait is bounded.
# Needs root (the Slurm daemons) and scripts/setup-debian.sh --cluster.
#   tests/cluster/run_engines.sh [BUILD_DIR]     (default build; KEEP=1 keeps the temp folder)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
if [ "$(id -u)" -ne 0 ]; then exec sudo -E "$0" "$build"; fi
wetdem=$build/bin/wetdem
for c in "$wetdem" munged slurmctld slurmd sbatch squeue scancel scontrol sinfo parallel snakemake /usr/bin/python3; do
  command -v "$c" >/dev/null || { echo "engines: $c not found (scripts/setup-debian.sh --cluster)" >&2; exit 1; }
done
work=$(mktemp -d /tmp/wetdem-engines.XXXXXX)
chmod 755 "$work"
daemons=()
say() { echo "engines: $*"; }
fail() { echo "engines: FAILED: $*" >&2; exit 1; }
cleanup() {
  local st=$?
  trap - EXIT INT TERM
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet --user=root 2>/dev/null || true
  for ((k = ${#daemons[@]} - 1; k >= 0; k--)); do kill "${daemons[k]}" 2>/dev/null || true; done
  for p in "${daemons[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  [ -n "${watchdog:-}" ] && kill "$watchdog" 2>/dev/null || true
  if [ "$st" -ne 0 ]; then
    for f in "$work"/slurm/*.log "$work"/munge/log; do [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done
  fi
  if [ "${KEEP:-0}" = 1 ] || [ "$st" -ne 0 ]; then echo "engines: files kept in $work"; else rm -rf "$work"; fi
  exit "$st"
}
trap cleanup EXIT
trap 'fail "interrupted"' INT TERM
# The whole test is bounded too: a watchdog stops it after 15 minutes.
(trap 'kill "$nap" 2>/dev/null; exit 0' TERM; sleep 900 & nap=$!; wait "$nap"; kill -TERM $$) 2>/dev/null &
watchdog=$!

# until SECONDS CMD...: polls CMD every 0.2 s, fails after SECONDS
until_true() {
  local limit=$1; shift
  local end=$((SECONDS + limit))
  until "$@"; do
    [ "$SECONDS" -lt "$end" ] || return 1
    sleep 0.2
  done
}

# ---- the sweep: quick.json at N = 100, a denser gas aggregated faster, P* from 0.1 to 1 and
# back (5 levels), mu x seed = 2 x 2 variants; about 40 s a variant on a busy core
cat >"$work/sweep.json" <<EOF
{
  "recipe": "$root/recipes/quick.json",
  "set": {"/particles/count": 100, "/protocol/0/phi0": 0.45, "/protocol/1/V0_over_V_star": 1.0,
          "/protocol/2/P_star_min": 0.1, "/protocol/2/P_star_max": 1.0,
          "/output/vtk": false, "/output/xyz": false, "/output/plots": false},
  "grid": {"/contact_laws/1/mu": [0.3, 0.5]},
  "seeds": [1, 2]
}
EOF
sweep=$work/sweep.json
mapfile -t names < <("$wetdem" sweep "$sweep" --out "$work/list" --list | cut -f2)
[ "${#names[@]}" -eq 4 ] || fail "--list gave ${#names[@]} variants, not 4"
victim=${names[1]}     # the variant stopped mid-run
preempted=${names[2]}  # on Slurm, the variant requeued mid-run (as a preemption does)

# results.csv without its columns of wall-clock time: the physics
physics() {
  /usr/bin/python3 - "$1" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [k for k, c in enumerate(rows[0]) if c not in ("wall_s",)]
for r in rows:
    print(",".join(r[k] for k in keep))
EOF
}
same_physics() {  # DIR: its results.csv has the reference's physics, every variant's rows
  physics "$1/results.csv" >"$1/physics.csv"
  cmp -s "$work/ref/physics.csv" "$1/physics.csv" || { diff "$work/ref/physics.csv" "$1/physics.csv" | head; return 1; }
}
# DIR NAME: the variant's curve has at least one level of the compression
mid_run() { [ "$(wc -l 2>/dev/null <"$1/$2/curve.csv" || echo 0)" -ge 2 ]; }
# DIR NAME: the run stopped on request and was resumed (it did not start again)
resumed() {
  grep -q "stopped on request" "$1/$2/log.txt" &&
    [ "$(grep -c "stage 0: prepare_gas" "$1/$2/log.txt")" -eq 1 ] &&
    [ "$(grep -c "stage 2: compress" "$1/$2/log.txt")" -eq 2 ]
}

# ---- reference: in process
say "reference: wetdem sweep -j 2"
t0=$SECONDS
timeout 300 "$wetdem" sweep "$sweep" --out "$work/ref" -j 2 2>"$work/ref.log" || { cat "$work/ref.log"; fail "reference sweep"; }
physics "$work/ref/results.csv" >"$work/ref/physics.csv"
rows=$(($(wc -l <"$work/ref/physics.csv") - 1))
[ "$rows" -ge 8 ] || fail "the reference has $rows rows"
say "reference: 4 variants, $rows rows, $((SECONDS - t0)) s"

# ---- 1. Slurm
say "slurm: starting munged, slurmctld, slurmd"
mkdir -p "$work/munge" "$work/slurm/state" "$work/slurm/spool"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" --log-file="$work/munge/log" \
  >"$work/munge/out" 2>&1 &
daemons+=($!)
until_true 20 test -S "$work/munge/socket" || fail "munged did not start"
host=$(hostname -s)
node=$(slurmd -C | head -n 1 | sed "s/^NodeName=[^ ]*/NodeName=$host NodeAddr=127.0.0.1/; s/ UpTime=.*//")
read -r port1 port2 < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')  # two free ports
export SLURM_CONF=$work/slurm/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=wetdemtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port1
SlurmdPort=$port2
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/slurmctld.log
SlurmdLogFile=$work/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=30
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurm/slurmctld.out" 2>&1 &
daemons+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" >"$work/slurm/slurmd.out" 2>&1 &
daemons+=($!)
idle() { [ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = idle ]; }
until_true 60 idle || { sinfo || true; fail "the Slurm node did not come up"; }
say "slurm: node $host up ($node)"

out=$work/slurm/sweep
submit() {  # submits the unfinished variants; prints the job id
  "$wetdem" sweep "$sweep" --out "$out" --slurm --time 10 -j 2 --submit >"$work/slurm/script.$1" \
    2>"$work/slurm/submit.$1" || { cat "$work/slurm/submit.$1" >&2; return 1; }
  sed -n 's/^sweep: submitted job array \([0-9]*\).*/\1/p' "$work/slurm/submit.$1"
}
finished() { [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ]; }
t0=$SECONDS
job=$(submit 1) || fail "sbatch"
[ -n "$job" ] || fail "no job id"
grep -q "^#SBATCH --array=0-3%2$" "$work/slurm/script.1" || fail "the array is not 0-3%2"
say "slurm: job array $job submitted, waiting for $victim to be mid-run"
until_true 180 mid_run "$out" "$victim" || fail "$victim did not reach the compression"
index=1
scancel "${job}_$index"
say "slurm: scancel ${job}_$index"
# A preemption in REQUEUE mode: SIGTERM, then the task runs again (at once here).
until_true 180 mid_run "$out" "$preempted" || fail "$preempted did not reach the compression"
scontrol requeue "${job}_2"
sleep 1
scontrol update JobId="${job}_2" StartTime=now
say "slurm: scontrol requeue ${job}_2"
until_true 300 finished "$job" || fail "the job array did not end"
resumed "$out" "$preempted" || fail "$preempted did not resume from its checkpoint after its requeue"
[ -e "$out/$preempted/DONE" ] || fail "$preempted did not finish after its requeue"
[ ! -e "$out/$victim/DONE" ] || fail "$victim finished although cancelled"
set +e; "$wetdem" sweep "$sweep" --out "$out" --collect 2>"$work/slurm/collect.1"; st=$?; set -e
[ "$st" -eq 1 ] || fail "--collect with a variant unfinished: exit $st, not 1"
grep -q "3/4 variants done" "$work/slurm/collect.1" || fail "--collect: $(cat "$work/slurm/collect.1")"
job2=$(submit 2) || fail "sbatch (re-submission)"
grep -q "^#SBATCH --array=$index%2$" "$work/slurm/script.2" || fail "the re-submission is not the one cancelled task"
until_true 300 finished "$job2" || fail "the re-submitted array did not end"
"$wetdem" sweep "$sweep" --out "$out" --collect 2>"$work/slurm/collect.2" || fail "--collect: $(cat "$work/slurm/collect.2")"
resumed "$out" "$victim" || fail "$victim did not resume from its checkpoint"
same_physics "$out" || fail "Slurm's results differ from the in-process sweep's"
say "slurm: results identical after a requeued task and a cancelled one re-submitted ($((SECONDS - t0)) s)"

# ---- 2. GNU parallel on --list
out=$work/parallel
t0=$SECONDS
# first pass: the `wetdem run` lines themselves
"$wetdem" sweep "$sweep" --out "$out" --list | timeout 300 parallel --colsep '\t' -j 2 eval '{3}' \
  >"$work/parallel.1.log" 2>&1 &
pass=$!
until_true 180 mid_run "$out" "$victim" || fail "parallel: $victim did not reach the compression"
pid=$(pgrep -f -- "^[^ ]*wetdem run .*--out $out/$victim( |\$)" | head -n 1) || fail "parallel: no run of $victim"
kill -TERM "$pid"
set +e; wait "$pass"; st=$?; set -e
[ "$st" -eq 1 ] || { cat "$work/parallel.1.log"; fail "parallel: first pass exit $st, not 1 (one job stopped)"; }
[ ! -e "$out/$victim/DONE" ] || fail "parallel: $victim finished although stopped"
# second pass: --index, which resumes the unfinished variant and skips the others
"$wetdem" sweep "$sweep" --out "$out" --list | timeout 300 parallel --colsep '\t' -j 2 \
  "$wetdem" sweep "$sweep" --out "$out" --index '{1}' >"$work/parallel.2.log" 2>&1 ||
  { cat "$work/parallel.2.log"; fail "parallel: second pass"; }
[ "$(grep -c "is done already" "$work/parallel.2.log")" -eq 3 ] || fail "parallel: the finished variants ran again"
"$wetdem" sweep "$sweep" --out "$out" --collect 2>"$work/parallel.collect" || fail "--collect: $(cat "$work/parallel.collect")"
resumed "$out" "$victim" || fail "parallel: $victim did not resume from its checkpoint"
same_physics "$out" || fail "GNU parallel's results differ from the in-process sweep's"
say "parallel: results identical after a stopped and resumed variant ($((SECONDS - t0)) s)"

# ---- 3. Snakemake
out=$work/snakemake/out
t0=$SECONDS
mkdir -p "$work/snakemake"
timeout 300 snakemake -s "$root/scripts/cluster/Snakefile" --directory "$work/snakemake" --cores 2 --quiet \
  --config sweep="$sweep" out="$out" wetdem="$wetdem" >"$work/snakemake.log" 2>&1 ||
  { tail -n 30 "$work/snakemake.log"; fail "snakemake"; }
same_physics "$out" || fail "Snakemake's results differ from the in-process sweep's"
say "snakemake: results identical ($((SECONDS - t0)) s)"
say "passed"
