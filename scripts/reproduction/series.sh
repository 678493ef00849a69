# series FILE BRANCH Y TITLE STYLE — prints one gnuplot plot element (with a
# trailing ", "): the rows of FILE on BRANCH ('load' or 'unload') against P*.
# FILE is a run's curve.csv (branch in column 1, P* in 3) or a statistics table
# of stats.awk, *_stats.csv (branch in 2, P* in 4); Y is a column, or
# "COLUMN:ERROR_COLUMN" for error bars; TITLE is "title '...'" or "notitle".
# Sourced by plot_all.sh, plot_curves.sh and plot_sweep.sh.
series() {
  local f=$1 branch=$2 y=$3 title=$4 style=$5 bc=1 xc=3
  case $f in *_stats.csv) bc=2 xc=4 ;; esac
  printf "'%s' using (strcol(%d) eq '%s' ? \$%d : NaN):%s %s with %s, " "$f" "$bc" "$branch" "$xc" "$y" "$title" "$style"
}
