# fit.awk — least-squares line e = slope·log10(P*) + intercept on the loading
# branch over pmin <= P* <= pmax, per sample (per value of column `sample`, or
# one fit for a single curve.csv), then the mean and standard deviation of the
# slopes and intercepts over the samples, and each fit's own standard errors.
#
#   awk -F, -v pmin=0.02 -v pmax=2 [-v sample=seed] [-v filter_col=C -v filter_val=V] -f fit.awk FILE
function unquote_line(line,    out, q, i, c) {
  out = ""; q = 0
  for (i = 1; i <= length(line); i++) {
    c = substr(line, i, 1)
    if (c == "\"") { q = !q; continue }
    if (q && c == ",") c = ";"
    out = out c
  }
  return out
}
NR == 1 { $0 = unquote_line($0); for (i = 1; i <= NF; i++) col[$i] = i; next }
{
  $0 = unquote_line($0)
  if ($(col["branch"]) != "load") next
  if (filter_col != "" && $(col[filter_col]) != filter_val) next
  p = $(col["P_star"]) + 0
  if (p < pmin * (1 - 1e-9) || p > pmax * (1 + 1e-9)) next
  s = (sample == "") ? "curve" : $(col[sample])
  if (!(s in n)) ids[++ns] = s
  x = log(p) / log(10); y = $(col["e"]) + 0
  n[s]++; sx[s] += x; sy[s] += y; sxx[s] += x * x; sxy[s] += x * y; syy[s] += y * y
}
END {
  print "sample,points,slope,slope_stderr,intercept,intercept_stderr"
  for (k = 1; k <= ns; k++) {
    s = ids[k]; m = n[s]
    if (m < 2) { printf "%s,%d,,,,\n", s, m; continue }  # no line through one point (a run still in regime II)
    d = m * sxx[s] - sx[s] * sx[s]
    b = (m * sxy[s] - sx[s] * sy[s]) / d
    a = (sy[s] - b * sx[s]) / m
    rss = syy[s] - a * sy[s] - b * sxy[s]
    se = (m > 2 && rss > 0) ? sqrt(rss / (m - 2)) : 0
    sb = se * sqrt(m / d); sa = se * sqrt(sxx[s] / d)
    printf "%s,%d,%.6f,%.6f,%.6f,%.6f\n", s, m, b, sb, a, sa
    B[++nf] = b; A[nf] = a
  }
  if (nf > 1) {
    for (k = 1; k <= nf; k++) { mb += B[k] / nf; ma += A[k] / nf }
    for (k = 1; k <= nf; k++) { vb += (B[k] - mb)^2 / (nf - 1); va += (A[k] - ma)^2 / (nf - 1) }
    printf "mean_of_%d,,%.6f,%.6f,%.6f,%.6f\n", nf, mb, sqrt(vb), ma, sqrt(va)
  }
}
