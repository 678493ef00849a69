#!/usr/bin/env bash
# Redraws every figure and table of docs/reproduction.md from the run folders.
#
#   scripts/reproduction/plot_all.sh [RUNS_DIR] [OUT_DIR]      (defaults: runs, docs/figures)
#
# RUNS_DIR holds what scripts/reproduction/run_all.sh produced:
#   reference_4000/curve.csv            one reference cycle at N = 4000
#   reference_seeds/results.csv         5 samples at N = 1000 (sweep)
#   table1_V0/ table1_Vm/ table1_phi0/ rolling/ rolling_none/ finite_size/   (sweeps)
# Missing folders are skipped with a note.  Needs gnuplot and awk.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
runs=${1:-runs}
out=${2:-docs/figures}
mkdir -p "$out"
STATS="awk -F, -f $here/stats.awk"
FIT="awk -F, -f $here/fit.awk"
paper_fit='-0.3576*log10(x)+0.9727'

have() { [ -f "$1" ] || { echo "plot_all: skipping, no $1"; return 1; }; }

# ---- statistics tables -------------------------------------------------------
if have "$runs/reference_seeds/results.csv"; then
  $STATS -v group= "$runs/reference_seeds/results.csv" > "$out/reference_seeds_stats.csv"
  $FIT -v pmin=0.02 -v pmax=2 -v sample=seed "$runs/reference_seeds/results.csv" > "$out/reference_seeds_fit.csv"
fi
if have "$runs/reference_4000/curve.csv"; then
  $FIT -v pmin=0.02 -v pmax=2 "$runs/reference_4000/curve.csv" > "$out/reference_4000_fit.csv"
fi
for sweep in table1_V0:variant_set table1_Vm:variant_set table1_phi0:phi0 rolling:variant_set rolling_none:variant_set finite_size:count; do
  name=${sweep%%:*}; group=${sweep##*:}
  have "$runs/$name/results.csv" || continue
  $STATS -v group="$group" "$runs/$name/results.csv" > "$out/${name}_stats.csv"
done

# ---- figures ----------------------------------------------------------------
# gnuplot helpers: one series per group value of a stats table
series() {  # stats.csv group_value ycol label style
  printf "'%s' using (strcol(1) eq '%s' && strcol(2) eq 'load' ? \$4 : NaN):%s title '%s' with linespoints %s, " "$1" "$2" "$3" "$4" "$5"
}

plot() {  # png title xlabel ylabel plot-commands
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
set key inside top right box opaque
plot $5
GP
}

if [ -f "$runs/reference_4000/curve.csv" ] || [ -f "$out/reference_seeds_stats.csv" ]; then
  cmd=""
  [ -f "$runs/reference_4000/curve.csv" ] && cmd+="'$runs/reference_4000/curve.csv' using (strcol(1) eq 'load' ? \$3 : NaN):5 title 'N = 4000, load' with linespoints lw 2 pt 7, '$runs/reference_4000/curve.csv' using (strcol(1) eq 'unload' ? \$3 : NaN):5 title 'N = 4000, unload' with linespoints dt 2 pt 6, "
  [ -f "$out/reference_seeds_stats.csv" ] && cmd+="'$out/reference_seeds_stats.csv' using (strcol(2) eq 'load' ? \$4 : NaN):6:7 title 'N = 1000, 5 samples: mean ± s.d. (load)' with yerrorlines pt 5, '$out/reference_seeds_stats.csv' using (strcol(2) eq 'unload' ? \$4 : NaN):6:7 title 'N = 1000 (unload)' with yerrorlines dt 3 pt 4, "
  cmd+="(x >= 0.02 && x <= 2 ? $paper_fit : NaN) title 'paper: e = -0.3576 log P* + 0.9727' with lines lw 3 lc rgb 'black'"
  plot "$out/fig2_e_vs_Pstar.png" "Fig. 2: void ratio, reference case" "P* = a^2 P / F0" "e" "$cmd"
fi

if [ -f "$runs/reference_4000/curve.csv" ]; then
  f="$runs/reference_4000/curve.csv"
  cmd=""
  for c in 7:z 8:zc 9:zd; do
    n=${c%%:*}; l=${c##*:}
    cmd+="'$f' using (strcol(1) eq 'load' ? \$3 : NaN):$n title '$l (load)' with linespoints pt 7, '$f' using (strcol(1) eq 'unload' ? \$3 : NaN):$n title '$l (unload)' with linespoints dt 2 pt 6, "
  done
  [ -f "$out/reference_seeds_stats.csv" ] && cmd+="'$out/reference_seeds_stats.csv' using (strcol(2) eq 'load' ? \$4 : NaN):10:11 title 'z, N = 1000 (mean ± s.d.)' with yerrorbars pt 5, "
  plot "$out/fig3_z_vs_Pstar.png" "Fig. 3: coordination numbers, reference case (N = 4000)" "P*" "z, zc, zd" "${cmd%, }"
fi

sweep_figure() {  # name title ycol ylabel png
  local s="$out/$1_stats.csv"
  [ -f "$s" ] || return 0
  local cmd="" groups
  groups=$(awk -F, 'NR > 1 && !seen[$1]++ { print $1 }' "$s")
  while IFS= read -r g; do cmd+=$(series "$s" "$g" "$3" "$g" "pt 7"); done <<< "$groups"
  plot "$5" "$2" "P*" "$4" "${cmd%, }"
}
sweep_figure table1_phi0 "Fig. 4: effect of phi0 (loading)" 6 e "$out/fig4_e_phi0.png"
sweep_figure table1_phi0 "Fig. 4: zc vs P*, effect of phi0" 12 zc "$out/fig4_zc_phi0.png"
sweep_figure table1_V0 "Fig. 5: effect of V0/V* (loading)" 6 e "$out/fig5_e_V0.png"
sweep_figure table1_V0 "Fig. 5: zc vs P*, effect of V0/V*" 12 zc "$out/fig5_zc_V0.png"
sweep_figure table1_Vm "Fig. 6: effect of V_m/a^3 on e (loading)" 6 e "$out/fig6_e_Vm.png"
sweep_figure table1_Vm "Fig. 6: zd vs P*, effect of V_m/a^3" 14 zd "$out/fig6_zd_Vm.png"
sweep_figure rolling "Fig. 7: rolling resistance, e" 6 e "$out/fig7_e_rr.png"
sweep_figure rolling_none "Fig. 7 (comparison): linear contacts without RR, e" 6 e "$out/fig7_e_norr.png"
sweep_figure finite_size "Finite size: reference case at several N" 6 e "$out/finite_size_e.png"
echo "plot_all: figures in $out"
