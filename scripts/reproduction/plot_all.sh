#!/usr/bin/env bash
# Redraws every figure and table of docs/reproduction.md from the run folders.
#
#   scripts/reproduction/plot_all.sh [RUNS_DIR] [OUT_DIR]      (defaults: runs, docs/figures)
#
# RUNS_DIR holds what scripts/reproduction/run_all.sh produced:
#   reference_4000/curve.csv            one reference cycle at N = 4000
#   reference_seeds/results.csv         5 samples at N = 1000 (sweep)
#   reference_seeds_dt/results.csv      the same with the automatic time step
#   reference_seeds_f02/results.csv     the same at the time-step fraction 0.2
#   table1_V0/ table1_Vm/ table1_phi0/ rolling/ rolling_none/ finite_size/   (sweeps)
#   n300_table1_V0/ ... n300_rolling_none/   (the same sweeps at N = 300, recipes/sweeps/n300/)
#   n300_rolling_damped/ n300_rolling_none_damped/   (rolling at zeta_roll = 1e-2, N = 300)
# Missing folders are skipped with a note, but a sweep whose folder is missing
# and whose statistics table OUT_DIR/NAME_stats.csv is there (the N = 1000 Table 1
# and finite-size sweeps: one sample per variant) is redrawn from that table.
# Needs gnuplot and awk.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/series.sh"
runs=${1:-runs}
out=${2:-docs/figures}
mkdir -p "$out"
STATS="awk -F, -f $here/stats.awk"
FIT="awk -F, -f $here/fit.awk"

have() { [ -f "$1" ] || { echo "plot_all: skipping, no $1"; return 1; }; }

# ---- statistics tables -------------------------------------------------------
# the five N = 1000 samples: dt_max = 1e-8, the automatic time step, and at the
# time-step fraction 0.2 (docs/reproduction.md, "Time step"; docs/performance.md)
for s in reference_seeds reference_seeds_dt reference_seeds_f02; do
  have "$runs/$s/results.csv" || continue
  $STATS -v group= "$runs/$s/results.csv" > "$out/${s}_stats.csv"
  $FIT -v pmin=0.02 -v pmax=2 -v sample=seed "$runs/$s/results.csv" > "$out/${s}_fit.csv"
done
if have "$runs/reference_4000/curve.csv"; then
  $FIT -v pmin=0.02 -v pmax=2 "$runs/reference_4000/curve.csv" > "$out/reference_4000_fit.csv"
fi
for sweep in table1_V0:variant_set table1_Vm:variant_set table1_phi0:phi0 rolling:variant_set rolling_none:variant_set finite_size:count; do
  name=${sweep%%:*}; group=${sweep##*:}
  have "$runs/$name/results.csv" || continue
  $STATS -v group="$group" "$runs/$name/results.csv" > "$out/${name}_stats.csv"
done

# ---- figures ----------------------------------------------------------------
plot() {  # png title xlabel ylabel plot-commands [key placement]
  gnuplot <<GP
set terminal pngcairo size 1000,700 font ",12"
set output '$1'
set datafile separator ','
set title "$2"
set xlabel "$3"
set ylabel "$4"
set logscale x
set format x "10^{%L}"
set grid
set samples 500
set key ${6:-inside top right} box opaque
plot $5
GP
}

if [ -f "$runs/reference_4000/curve.csv" ] || [ -f "$out/reference_seeds_stats.csv" ]; then
  cmd=""
  if [ -f "$runs/reference_4000/curve.csv" ]; then
    cmd+=$(series "$runs/reference_4000/curve.csv" load 5 "title 'N = 4000, load'" "linespoints lw 2 pt 7")
    cmd+=$(series "$runs/reference_4000/curve.csv" unload 5 "title 'N = 4000, unload'" "linespoints dt 2 pt 6")
  fi
  if [ -f "$out/reference_seeds_stats.csv" ]; then
    cmd+=$(series "$out/reference_seeds_stats.csv" load 6:7 "title 'N = 1000, 5 samples: mean ± s.d. (load)'" "yerrorlines pt 5")
    cmd+=$(series "$out/reference_seeds_stats.csv" unload 6:7 "title 'N = 1000 (unload)'" "yerrorlines dt 3 pt 4")
  fi
  cmd+=$(paper_line -0.3576 0.9727 "Fig. 2" black)
  plot "$out/fig2_e_vs_Pstar.png" "Fig. 2: void ratio, reference case" "P* = a^2 P / F0" "e" "${cmd%, }"
fi

# Fig. 3: the samples' mean ± s.d. (N = 1000) and/or the N = 4000 run, as far as it got
cmd=""
if [ -f "$out/reference_seeds_stats.csv" ]; then
  f="$out/reference_seeds_stats.csv"
  for c in 10:z:1 12:zc:2 14:zd:3; do
    IFS=: read -r n l k <<< "$c"
    cmd+=$(series "$f" load "$n:$((n + 1))" "title '$l, N = 1000, loading'" "yerrorlines lc $k pt 7")
    cmd+=$(series "$f" unload "$n:$((n + 1))" "title '$l, N = 1000, unloading'" "yerrorlines lc $k dt 2 pt 6")
  done
fi
if [ -f "$runs/reference_4000/curve.csv" ]; then
  f="$runs/reference_4000/curve.csv"
  for c in 7:z:1 8:zc:2 9:zd:3; do
    IFS=: read -r n l k <<< "$c"
    cmd+=$(series "$f" load "$n" "title '$l, N = 4000, loading'" "points lc $k pt 9 ps 1.5")
    cmd+=$(series "$f" unload "$n" "title '$l, N = 4000, unloading'" "points lc $k pt 8 ps 1.5")
  done
fi
[ -n "$cmd" ] && plot "$out/fig3_z_vs_Pstar.png" "Fig. 3: coordination numbers, reference case (N = 1000: mean ± s.d. of the samples)" "P*" "z, zc, zd" "${cmd%, }" "outside right top"

# A sweep folder, or one rebuilt from the sweep's statistics table when the
# folder is not here: each variant's loading and unloading curve (e, z, zc, zd)
# with the status.csv and log.txt that plot_sweep.sh reads.
rebuilt=$(mktemp -d); trap 'rm -rf "$rebuilt"' EXIT
sweep_dir() {  # NAME GROUP_KEY -> the folder to draw NAME from
  local name=$1 key=$2
  if [ -f "$runs/$name/status.csv" ]; then echo "$runs/$name"; return; fi
  [ -n "$key" ] && [ -f "$out/${name}_stats.csv" ] || return 1
  [ -f "$rebuilt/$name/status.csv" ] || awk -F, -v d="$rebuilt/$name" -v key="$key" '
    NR == 1 { next }
    $5 != 1 { print "plot_all: " FILENAME " has " $5 " samples per variant, not a curve" > "/dev/stderr"; exit 1 }
    { v = ($1 ~ /=/ ? $1 : key "=" $1) ",seed=1"; f = d "/" v "/curve.csv" }
    !(v in seen) { seen[v] = 1; order[++n] = v; system("mkdir -p \"" d "/" v "\"")
                   print "branch,level,P_star,P,e,phi,z,zc,zd" > f
                   print "finished: rebuilt from " FILENAME > (d "/" v "/log.txt"); close(d "/" v "/log.txt") }
    { print $2 "," $3 "," $4 ",," $6 "," $8 "," $10 "," $12 "," $14 > f }
    END { print "variant,status" > (d "/status.csv"); for (k = 1; k <= n; k++) print "\"" order[k] "\",done" > (d "/status.csv") }
  ' "$out/${name}_stats.csv" || return 1
  echo "plot_all: $runs/$name is not here, drawn from $out/${name}_stats.csv" >&2
  echo "$rebuilt/$name"
}

# Figs. 4-7 and the finite-size check: one e figure, one zc/zd figure and one
# summary table per sweep (plot_sweep.sh), for the N = 1000 sweeps of
# run_all.sh and for the N = 300 ones of recipes/sweeps/n300/ (folders n300_*),
# with the paper's fit lines of Figs. 2, 4 and 5 (docs/reproduction.md).
ref_line=-0.3576:0.9727:"Fig. 2"
for spec in "table1_phi0:fig4_phi0:Fig. 4, effect of phi0:phi0:-0.3427:0.9926:Fig. 4 y1:-0.1101:0.9187:Fig. 4 y2" \
            "table1_V0:fig5_V0:Fig. 5, effect of V0/V*:variant_set:${ref_line}:-0.5575:0.8876:Fig. 5 y2" \
            "table1_Vm:fig6_Vm:Fig. 6, effect of V_m/a^3:variant_set" "rolling:fig7_rr:Fig. 7, linear contacts with RR" \
            "rolling_none:fig7_norr:Fig. 7, linear contacts without RR" \
            "rolling_damped:fig7_rr_damped:Fig. 7, with RR, zeta-roll = 1e-2" \
            "rolling_none_damped:fig7_norr_damped:Fig. 7, without RR, zeta-roll = 1e-2" \
            "finite_size:finite_size:Finite size:count:${ref_line}"; do
  IFS=: read -r name fig title key s1 b1 l1 s2 b2 l2 <<< "$spec"
  lines=()
  [ -n "$s1" ] && lines+=(--paper "$s1:$b1:$l1")
  [ -n "$s2" ] && lines+=(--paper "$s2:$b2:$l2")
  for prefix in "" n300_; do
    k=$key; [ -n "$prefix" ] && k=""  # no statistics tables of the N = 300 sweeps
    dir=$(sweep_dir "$prefix$name" "$k") || { echo "plot_all: skipping, no $runs/$prefix$name"; continue; }
    suffix=""; tag=""
    [ -n "$prefix" ] && { suffix=_N300; tag=" (N = 300)"; }
    extra=()
    # the reference value of V0/V* and V_m/a^3 is the phi0 = 0.3 run of the same N
    # (same recipe and seed: the sweep files leave it out)
    ref=$(sweep_dir "${prefix}table1_phi0" "$k" 2>/dev/null) && ref+="/phi0=0.3,seed=1" || ref=""
    if grep -q "finished:" "$ref/log.txt" 2>/dev/null; then
      [ "$name" = table1_V0 ] && extra=("V0_over_V_star=0.2041::$ref")
      [ "$name" = table1_Vm ] && extra=("Vm_over_a3=0.001::$ref")
    fi
    "$here/plot_sweep.sh" ${lines[@]+"${lines[@]}"} "$dir" "$out/$fig$suffix" "$title$tag" ${extra[@]+"${extra[@]}"} || true
  done
done
# Fig. 7 with and without RR in one figure (the finished variants of both
# sweeps), at the recipes' rolling damping and at zeta_roll = 1e-2 (_damped).
for prefix in "" n300_; do
  for damp in "" _damped; do
    rr="$runs/${prefix}rolling$damp" norr="$runs/${prefix}rolling_none$damp"
    [ -f "$rr/status.csv" ] && [ -f "$norr/status.csv" ] || continue
    ls "$rr"/*/DONE > /dev/null 2>&1 || { echo "plot_all: no finished run in $rr, no Fig. 7 comparison"; continue; }
    suffix=""; [ -n "$prefix" ] && suffix=_N300
    extra=()
    for d in "$norr"/*/; do
      [ -s "$d/curve.csv" ] && grep -q "finished:" "$d/log.txt" 2>/dev/null && { v=$(basename "$d"); extra+=("${v%,seed=*}::${d%/}"); }
    done
    "$here/plot_sweep.sh" "$rr" "$out/fig7_rr_vs_norr$damp$suffix" \
      "Fig. 7, with and without RR${damp:+, zeta-roll = 1e-2}${suffix:+ (N = 300)}" ${extra[@]+"${extra[@]}"} || true
  done
done
echo "plot_all: figures in $out"
