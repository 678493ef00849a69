# summary.awk — the numbers docs/reproduction.md quotes for one run, from its
# curve.csv: the state after aggregation, where regime I ends, e, zc, zd at a
# few pressures on loading, at the end of unloading, and the regime-II fit.
#
#   awk -F, -v label=NAME [-v header=1] [-v half_decades=1] -f summary.awk RUN/curve.csv
#
# half_decades=1 keeps only the levels P* = 10^(k/2) (the sqrt(10) ladder of
# recipes/sweeps/n300/), so that runs on a finer ladder compare point for point.
# P_collapse is the first loading P* at which e has fallen 5 % below its value
# at the first level ("larger regime-I plateaus", sec. 4.2-4.3); the fit is
# least squares e = slope log10 P* + intercept on 0.02 <= P* <= 2 (loading).
function near(p, q) { return p > q * (1 - 1e-6) && p < q * (1 + 1e-6) }
NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
{
  br = $(col["branch"]); p = $(col["P_star"]) + 0; e = $(col["e"]) + 0
  if (half_decades) { t = 2 * log(p) / log(10); if (t - int(t + (t < 0 ? -0.5 : 0.5)) > 1e-6 || int(t + (t < 0 ? -0.5 : 0.5)) - t > 1e-6) next }
  zc = $(col["zc"]) + 0; zd = $(col["zd"]) + 0
  if (br == "load") {
    if (!started) { started = 1; e0 = e; zc0 = zc; zd0 = zd }
    if (!collapsed && e < 0.95 * e0) { collapsed = 1; pcol = p }
    for (k = 1; k <= 4; k++) if (near(p, Pq[k])) { Eq[k] = e; ZCq[k] = zc; ZDq[k] = zd }
    if (p >= 0.02 * (1 - 1e-9) && p <= 2 * (1 + 1e-9)) {
      x = log(p) / log(10); n++; sx += x; sy += e; sxx += x * x; sxy += x * e
    }
    emax_p = p
  } else if (br == "unload") { eend = e; zcend = zc; zdend = zd; pend = p }
}
BEGIN { split("0.1 1 100 10000", Pq, " ") }
END {
  if (header) print "run,e0,zc0,zd0,P_collapse,e_0.1,e_1,e_100,e_1e4,e_end,zc_1,zd_1,zc_1e4,zd_1e4,zc_end,zd_end,fit_points,slope,intercept"
  d = n * sxx - sx * sx
  b = (n > 1 && d > 0) ? (n * sxy - sx * sy) / d : "nan"
  a = (n > 1 && d > 0) ? (sy - b * sx) / n : "nan"
  v = "%.3f"
  q = label; gsub(/"/, "\"\"", q)  # quoted: variant names may hold commas
  if (started) printf "\"%s\"," v "," v "," v ",%s", q, e0, zc0, zd0, (collapsed ? sprintf("%.3g", pcol) : "none")
  else printf "\"%s\",,,,", q
  for (k = 1; k <= 4; k++) printf ",%s", (k in Eq) ? sprintf(v, Eq[k]) : ""
  printf ",%s", (pend != "") ? sprintf(v, eend) : ""
  printf ",%s,%s", (2 in ZCq) ? sprintf(v, ZCq[2]) : "", (2 in ZDq) ? sprintf(v, ZDq[2]) : ""
  printf ",%s,%s", (4 in ZCq) ? sprintf(v, ZCq[4]) : "", (4 in ZDq) ? sprintf(v, ZDq[4]) : ""
  printf ",%s,%s", (pend != "") ? sprintf(v, zcend) : "", (pend != "") ? sprintf(v, zdend) : ""
  printf ",%d,%s,%s\n", n, (b == "nan" ? b : sprintf("%.3f", b)), (a == "nan" ? a : sprintf("%.3f", a))
}
