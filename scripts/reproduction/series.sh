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

# paper_line SLOPE INTERCEPT LABEL COLOUR — two plot elements for one of the
# paper's fit lines y = SLOPE x + INTERCEPT on 0.02 <= P* <= 2: solid with
# x = ln P* (the reading docs/reproduction.md takes), dashed with x = log10 P*.
paper_line() {
  printf "(x >= 0.02 && x <= 2 ? %s*log(x) + %s : NaN) title 'paper %s, x = ln P*' with lines lw 3 lc rgb '%s', " \
    "$1" "$2" "$3" "$4"
  printf "(x >= 0.02 && x <= 2 ? %s*log10(x) + %s : NaN) title 'paper %s, x = log_{10} P*' with lines lw 2 dt 2 lc rgb '%s', " \
    "$1" "$2" "$3" "$4"
}
