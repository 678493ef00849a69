#!/usr/bin/env bash
# Figs. 2 and 3 of the paper from one or more run folders (their curve.csv),
# each drawn as its own series, with the paper's regime-II fit for reference
# (paper_line: read with x = ln P*, solid, and x = log10 P*, dashed).
#
#   scripts/reproduction/plot_curves.sh OUT_DIR LABEL::RUN_DIR [LABEL::RUN_DIR ...]
#
# Writes OUT_DIR/fig2_e_vs_Pstar.png, OUT_DIR/fig3_z_vs_Pstar.png and
# OUT_DIR/regime2_fits.csv (least-squares e = slope log10 P* + intercept on
# 0.02 <= P* <= 2, loading branch, with standard errors; fit.awk).  For the
# statistics over samples of a finished sweep use plot_all.sh.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/series.sh"
[ $# -ge 2 ] || { echo "usage: $0 OUT_DIR LABEL::RUN_DIR [LABEL::RUN_DIR ...]" >&2; exit 2; }
out=$1; shift
mkdir -p "$out"
command -v gnuplot >/dev/null || { echo "plot_curves: gnuplot is not installed (scripts/setup-debian.sh installs it)" >&2; exit 1; }

fits="$out/regime2_fits.csv"
echo "run,points,slope,slope_stderr,intercept,intercept_stderr" > "$fits"
e_cmd="" z_cmd="" zczd_cmd=""
pt=5
for arg in "$@"; do
  label=${arg%%::*}; dir=${arg#*::}
  f="$dir/curve.csv"
  [ -f "$f" ] || { echo "plot_curves: no $f" >&2; exit 1; }
  awk -F, -v pmin=0.02 -v pmax=2 -f "$here/fit.awk" "$f" | awk -F, -v l="$label" 'NR == 2 { print l "," $2 "," $3 "," $4 "," $5 "," $6 }' >> "$fits"
  e_cmd+=$(series "$f" load 5 "title '$label, loading'" "linespoints pt $pt lw 2")
  e_cmd+=$(series "$f" unload 5 "title '$label, unloading'" "linespoints pt $((pt + 1)) dt 2")
  z_cmd+=$(series "$f" load 7 "title 'z, $label (load)'" "linespoints pt $pt")
  z_cmd+=$(series "$f" unload 7 "title 'z, $label (unload)'" "linespoints pt $((pt + 1)) dt 2")
  zczd_cmd+=$(series "$f" load 8 "title 'zc, $label (load)'" "linespoints pt $pt")
  zczd_cmd+=$(series "$f" unload 8 "title 'zc, $label (unload)'" "linespoints pt $((pt + 1)) dt 2")
  zczd_cmd+=$(series "$f" load 9 "title 'zd, $label (load)'" "linespoints pt $pt")
  zczd_cmd+=$(series "$f" unload 9 "title 'zd, $label (unload)'" "linespoints pt $((pt + 1)) dt 2")
  pt=$((pt + 2))
done
e_cmd+=$(paper_line -0.3576 0.9727 "Fig. 2" black)

gnuplot <<GP
set terminal pngcairo size 1000,700 font ",12"
set datafile separator ','
set logscale x
set format x "10^{%L}"
set grid
set xlabel "P* = a^2 P / F0"
set key inside top right box opaque
set output '$out/fig2_e_vs_Pstar.png'
set title "Fig. 2: void ratio over the compression cycle, reference case"
set ylabel "e"
set yrange [0.6:2.4]
set samples 500
plot ${e_cmd%, }
set output '$out/fig3_z_vs_Pstar.png'
set title "Fig. 3: coordination numbers, reference case"
set terminal pngcairo size 1400,600 font ",12"
set multiplot layout 1,2
set ylabel "z = zc + zd"
set yrange [3.5:7]
unset key
set key inside bottom right
plot ${z_cmd%, }
set ylabel "zc, zd"
set yrange [0:8.5]
set key inside top left noopaque nobox font ",10" spacing 0.9
plot ${zczd_cmd%, }
unset multiplot
GP
echo "plot_curves: $out/fig2_e_vs_Pstar.png $out/fig3_z_vs_Pstar.png $fits"
