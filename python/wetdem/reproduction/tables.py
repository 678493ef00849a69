"""The numbers of docs/reproduction.md: per-level statistics over samples, the
regime-II fits and the per-run summaries, as CSV text.

Rows are read as strings (csv module) and every sum is taken in file order, so
the tables are the same from one machine to the next, digit for digit.
"""
import csv
import io
import math

STATS_QUANTITIES = ("e", "phi", "z", "zc", "zd", "rattlers", "steps")
# The paper's regime-II fit lines (slope, intercept, label): Fig. 2 (and y1 of
# Fig. 5), y1 and y2 of Fig. 4, y2 of Fig. 5.
PAPER_FIG2 = (-0.3576, 0.9727, "Fig. 2")
PAPER_FIG4_Y1 = (-0.3427, 0.9926, "Fig. 4 y1")
PAPER_FIG4_Y2 = (-0.1101, 0.9187, "Fig. 4 y2")
PAPER_FIG5_Y2 = (-0.5575, 0.8876, "Fig. 5 y2")
FIT_RANGE = (0.02, 2.0)  # P* range of the regime-II fits, loading branch


def read_rows(path):
    """The rows of a CSV file as dicts of strings (quoted fields may hold commas)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    """A cell as awk reads it: '' (or text) is 0."""
    try:
        return float(s)
    except (TypeError, ValueError):
        return 0.0


def _in_range(p, lo, hi):
    return lo * (1 - 1e-9) <= p <= hi * (1 + 1e-9)


def _line(n, sx, sy, sxx, sxy, syy):
    """Least squares y = b x + a: (b, a, stderr of b, stderr of a)."""
    d = n * sxx - sx * sx
    b = (n * sxy - sx * sy) / d
    a = (sy - b * sx) / n
    rss = syy - a * sy - b * sxy
    se = math.sqrt(rss / (n - 2)) if n > 2 and rss > 0 else 0.0
    return b, a, se * math.sqrt(n / d), se * math.sqrt(sxx / d)


def fit(rows, pmin=FIT_RANGE[0], pmax=FIT_RANGE[1], sample=None, filter=None):
    """e = slope log10 P* + intercept on the loading branch over pmin <= P* <= pmax, one fit per
    value of the column `sample` (or one for a single curve), then the mean and standard deviation
    of the slopes and intercepts over the samples.  filter: (column, value) to keep.  CSV text."""
    acc, order = {}, []
    for r in rows:
        if r["branch"] != "load" or (filter and r[filter[0]] != filter[1]):
            continue
        p = num(r["P_star"])
        if not _in_range(p, pmin, pmax):
            continue
        s = "curve" if sample is None else r[sample]
        if s not in acc:
            acc[s] = [0, 0.0, 0.0, 0.0, 0.0, 0.0]
            order.append(s)
        x, y = math.log(p) / math.log(10), num(r["e"])
        a = acc[s]
        a[0] += 1
        a[1] += x
        a[2] += y
        a[3] += x * x
        a[4] += x * y
        a[5] += y * y
    out = ["sample,points,slope,slope_stderr,intercept,intercept_stderr"]
    slopes, intercepts = [], []
    for s in order:
        n, sx, sy, sxx, sxy, syy = acc[s]
        if n < 2:  # no line through one point (a run still in regime II)
            out.append(f"{s},{n},,,,")
            continue
        b, a, sb, sa = _line(n, sx, sy, sxx, sxy, syy)
        out.append(f"{s},{n},{b:.6f},{sb:.6f},{a:.6f},{sa:.6f}")
        slopes.append(b)
        intercepts.append(a)
    nf = len(slopes)
    if nf > 1:
        mb = ma = vb = va = 0.0
        for b, a in zip(slopes, intercepts):
            mb += b / nf
            ma += a / nf
        for b, a in zip(slopes, intercepts):
            vb += (b - mb) ** 2 / (nf - 1)
            va += (a - ma) ** 2 / (nf - 1)
        out.append(f"mean_of_{nf},,{mb:.6f},{math.sqrt(vb):.6f},{ma:.6f},{math.sqrt(va):.6f}")
    return "\n".join(out) + "\n"


def group_fit(rows, group, sample="seed"):
    """fit() per value of the column `group` (in the order of first appearance), each over the
    samples of that value: the same columns with the group value first.  CSV text."""
    values = []
    for r in rows:
        if r[group] not in values:
            values.append(r[group])
    out = ["group," + fit([], sample=sample).splitlines()[0]]
    for g in values:
        out += [f"{g},{line}" for line in fit(rows, sample=sample, filter=(group, g)).splitlines()[1:]]
    return "\n".join(out) + "\n"


def _g10(x):
    return "%.10g" % x


def stats(rows, group=None, filter=None):
    """Per-level mean and sample standard deviation of e, phi, z, zc, zd, rattlers, steps over the
    samples of a sweep's results.csv: one row per group value ('all' without group) and level, in
    the order of first appearance.  CSV text."""
    if group and rows and group not in rows[0]:
        raise KeyError(f"no column {group}")
    acc, order = {}, []
    for r in rows:
        if filter and r[filter[0]] != filter[1]:
            continue
        key = (r[group] if group else "all", r["branch"], r["level"])
        if key not in acc:
            acc[key] = [r["P_star"], 0, [0.0] * len(STATS_QUANTITIES), [0.0] * len(STATS_QUANTITIES)]
            order.append(key)
        a = acc[key]
        a[1] += 1
        for q, name in enumerate(STATS_QUANTITIES):
            x = num(r[name])
            a[2][q] += x
            a[3][q] += x * x
    head = "group,branch,level,P_star,n" + "".join(f",{q}_mean,{q}_std" for q in STATS_QUANTITIES)
    out = [head]
    for key in order:
        pstar, n, s1, s2 = acc[key]
        line = f"{key[0]},{key[1]},{key[2]},{pstar},{n}"
        for q in range(len(STATS_QUANTITIES)):
            m = s1[q] / n
            v = (s2[q] - n * m * m) / (n - 1) if n > 1 else 0.0
            line += f",{_g10(m)},{_g10(math.sqrt(v) if v > 0 else 0.0)}"
        out.append(line)
    return "\n".join(out) + "\n"


SUMMARY_HEADER = ("run,e0,zc0,zd0,P_collapse,e_0.1,e_1,e_100,e_1e4,e_end,zc_1,zd_1,zc_1e4,zd_1e4,zc_end,zd_end,"
                  "fit_points,slope,intercept")
_SUMMARY_P = (0.1, 1.0, 100.0, 10000.0)


def _round_away(t):
    return int(t + (-0.5 if t < 0 else 0.5))


def summary(rows, label, half_decades=False):
    """One line (no newline) of the summary of a run's curve: the first level (e0, zc0, zd0), the
    first loading P* where e has fallen 5 % below e0 (P_collapse), e at P* = 0.1, 1, 100, 1e4 and
    at the end of unloading, zc and zd at P* = 1, 1e4 and at the end, and the regime-II fit.
    half_decades keeps only the levels P* = 10^(k/2)."""
    started = collapsed = False
    e0 = zc0 = zd0 = pcol = 0.0
    eq, zcq, zdq = {}, {}, {}
    end = None
    n, sx, sy, sxx, sxy = 0, 0.0, 0.0, 0.0, 0.0
    for r in rows:
        br, p, e = r["branch"], num(r["P_star"]), num(r["e"])
        if half_decades:
            t = 2 * math.log(p) / math.log(10)
            if abs(t - _round_away(t)) > 1e-6:
                continue
        zc, zd = num(r["zc"]), num(r["zd"])
        if br == "load":
            if not started:
                started, e0, zc0, zd0 = True, e, zc, zd
            if not collapsed and e < 0.95 * e0:
                collapsed, pcol = True, p
            for k, q in enumerate(_SUMMARY_P):
                if q * (1 - 1e-6) < p < q * (1 + 1e-6):
                    eq[k], zcq[k], zdq[k] = e, zc, zd
            if _in_range(p, *FIT_RANGE):
                x = math.log(p) / math.log(10)
                n += 1
                sx += x
                sy += e
                sxx += x * x
                sxy += x * e
        elif br == "unload":
            end = (e, zc, zd)
    f3 = lambda x: "%.3f" % x
    q = '"' + label.replace('"', '""') + '"'
    if started:
        cells = [q, f3(e0), f3(zc0), f3(zd0), "%.3g" % pcol if collapsed else "none"]
    else:
        cells = [q, "", "", "", ""]
    cells += [f3(eq[k]) if k in eq else "" for k in range(4)]
    cells.append(f3(end[0]) if end else "")
    cells += [f3(zcq[1]) if 1 in zcq else "", f3(zdq[1]) if 1 in zdq else ""]
    cells += [f3(zcq[3]) if 3 in zcq else "", f3(zdq[3]) if 3 in zdq else ""]
    cells += [f3(end[1]), f3(end[2])] if end else ["", ""]
    d = n * sxx - sx * sx
    if n > 1 and d > 0:
        b = (n * sxy - sx * sy) / d
        a = (sy - b * sx) / n
        cells += [str(n), "%.3f" % b, "%.3f" % a]
    else:
        cells += [str(n), "nan", "nan"]
    return ",".join(cells)


def rows_text(rows):
    """CSV text of rows (dicts of strings; the columns of all, in the order first met; a cell a row
    lacks is empty), as read_rows reads it back."""
    f = io.StringIO()
    w = csv.DictWriter(f, fieldnames=list(dict.fromkeys(k for r in rows for k in r)), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return f.getvalue()


def parse_csv_text(text):
    """Rows (dicts of strings) of CSV text made by the functions above."""
    return list(csv.DictReader(io.StringIO(text)))


PAIRED_QUANTITIES = ("e", "zc", "steps")
PAIRED_HEADER = "arm,quantity,P_star,n,difference_mean,difference_stderr"


def _pkey(p):
    return "%.6g" % num(p)


def paired(rows, group, control, sample="seed"):
    """Each arm against the control arm `control` (a value of the column `group`), sample by
    sample: per loading P* (levels matched by P*, so that ladders may start apart), the mean and
    the standard error of the differences arm - control of e, zc and steps over the samples both
    arms have; for an arm whose levels were held on (column e_met), the change e - e_met during the
    hold as quantity `creep` (within the arm); then the difference of the regime-II slope (fit()) as
    quantity `slope`.  CSV text."""
    by = {}  # (group, sample) -> {P* key: row}
    arms, pstr = [], {}
    for r in rows:
        if r["branch"] != "load":
            continue
        g = r[group]
        if g != control and g not in arms:
            arms.append(g)
        by.setdefault((g, r[sample]), {})[_pkey(r["P_star"])] = r
        pstr.setdefault(_pkey(r["P_star"]), r["P_star"])
    samples = list(dict.fromkeys(s for g, s in by if g == control))
    slopes = {}
    for g in [control] + arms:
        f = parse_csv_text(fit(rows, sample=sample, filter=(group, g)))
        slopes[g] = {x["sample"]: num(x["slope"]) for x in f if x["slope"] and not x["sample"].startswith("mean_of")}

    def line(arm, q, p, d):
        n = len(d)
        m = sum(d) / n
        se = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1) / n) if n > 1 else 0.0
        return f"{arm},{q},{p},{n},{_g10(m)},{_g10(se)}"

    out = [PAIRED_HEADER]
    for arm in arms:
        levels = list(dict.fromkeys(p for s in samples for p in by.get((arm, s), {})))
        for q in PAIRED_QUANTITIES:
            for p in levels:
                d = [num(by[(arm, s)][p][q]) - num(by[(control, s)][p][q]) for s in samples
                     if p in by.get((arm, s), {}) and p in by[(control, s)]]
                if d:
                    out.append(line(arm, q, pstr[p], d))
        # a level held on after its criteria were met (compress hold_factor): e - e_met in the arm
        for p in levels:
            d = [num(by[(arm, s)][p]["e"]) - num(by[(arm, s)][p]["e_met"]) for s in samples
                 if p in by.get((arm, s), {}) and by[(arm, s)][p].get("e_met")]
            if d:
                out.append(line(arm, "creep", pstr[p], d))
        d = [slopes[arm][s] - slopes[control][s] for s in samples
             if s in slopes.get(arm, {}) and s in slopes.get(control, {})]
        if d:
            out.append(line(arm, "slope", "", d))
    return "\n".join(out) + "\n"
