# stats.awk — per-level statistics over the samples of a sweep's results.csv.
#
#   awk -F, -v group=COL [-v filter_col=C -v filter_val=V] -f stats.awk results.csv
#
# Input: a results.csv written by `wetdem sweep` (columns variant, <labels>,
# then curve.csv's columns; a quoted variant name may contain commas).
# Output (CSV): group,branch,level,P_star,n, then mean and sample standard
# deviation of e, phi, z, zc, zd, rattlers, steps — one row per group value
# (e.g. V0_over_V_star; "all" when group is empty) and level, load then unload.
function unquote_line(line,    out, q, i, c) {
  # replace commas inside double quotes by ';' so that -F, splits correctly
  out = ""; q = 0
  for (i = 1; i <= length(line); i++) {
    c = substr(line, i, 1)
    if (c == "\"") { q = !q; continue }
    if (q && c == ",") c = ";"
    out = out c
  }
  return out
}
BEGIN { nq = split("e phi z zc zd rattlers steps", Q, " ") }
NR == 1 {
  $0 = unquote_line($0)
  for (i = 1; i <= NF; i++) col[$i] = i
  if (group != "" && !(group in col)) { print "stats.awk: no column " group > "/dev/stderr"; exit 2 }
  next
}
{
  $0 = unquote_line($0)
  if (filter_col != "" && $(col[filter_col]) != filter_val) next
  g = (group == "") ? "all" : $(col[group])
  key = g SUBSEP $(col["branch"]) SUBSEP $(col["level"])
  if (!(key in n)) { order[++nk] = key; pstar[key] = $(col["P_star"]) }
  n[key]++
  for (q = 1; q <= nq; q++) {
    x = $(col[Q[q]]) + 0
    s1[key, q] += x; s2[key, q] += x * x
  }
}
END {
  printf "group,branch,level,P_star,n"
  for (q = 1; q <= nq; q++) printf ",%s_mean,%s_std", Q[q], Q[q]
  printf "\n"
  for (k = 1; k <= nk; k++) {
    key = order[k]; split(key, parts, SUBSEP)
    printf "%s,%s,%s,%s,%d", parts[1], parts[2], parts[3], pstar[key], n[key]
    for (q = 1; q <= nq; q++) {
      m = s1[key, q] / n[key]
      v = n[key] > 1 ? (s2[key, q] - n[key] * m * m) / (n[key] - 1) : 0
      printf ",%.10g,%.10g", m, (v > 0 ? sqrt(v) : 0)
    }
    printf "\n"
  }
}
