"""The Mohr-Coulomb fit over triaxial critical states (docs/strength.md).

    python3 -m wetdem.strength fit TABLE.csv [TABLE.csv ...]
    python3 -m wetdem.strength table --dry DRY.csv --wet WET.csv

Each TABLE is a triaxial_summary.csv of a run, or the results.csv that
`wetdem sweep recipes/sweeps/strength_P_star_n250.json --collect` gathers (one
row per variant and seed).  The critical states are grouped by the imposed P*
(column P_star); with several samples (seeds) at a P*, each point is the mean
over them and its error the standard error of that mean (s.d. over the samples
/ sqrt(samples)); with one sample, std/sqrt(crit_rows) of its rows (correlated:
a lower bound).  q* = M p* + q0* is fitted by weighted least squares (the
covariance scaled by chi^2/dof when above 1); for triaxial compression
    sin(phi) = 3 M / (6 + M),   c* = c a^2/F0 = q0* (3 - sin(phi)) / (6 cos(phi)).
"""
import argparse
import math
import sys

import numpy as np

from .reproduction.tables import read_rows

NEED = ("P_star", "p_star_crit", "q_star_crit", "q_star_crit_std", "crit_rows")


class StrengthError(ValueError):
    """A table that cannot be fitted (missing columns, too few states)."""


def read_states(paths):
    """The critical-state rows of the tables, checked for the columns the fit needs."""
    rows = []
    for path in paths:
        got = read_rows(path)
        for k in NEED:
            if got and k not in got[0]:
                raise StrengthError(f"{path}: no column {k} (a triaxial_summary.csv or a sweep's results.csv is needed)")
        rows.extend(got)
    return rows


def group(rows):
    """Per imposed P*, in increasing order: dict of n (samples) and, for each
    quantity X of the summary, X (mean over the samples) and X_sd (their s.d.,
    NaN for one sample); q_star_se, the error of the mean q*."""
    by = {}
    for r in rows:
        by.setdefault(float(r["P_star"]), []).append(r)
    out = []
    for P in sorted(by):
        rs = by[P]
        g = {"P_star": P, "n": len(rs)}
        for k in ("q_over_p_crit", "p_star_crit", "q_star_crit", "e_crit", "z_crit"):
            if k not in rs[0]:
                continue
            x = np.array([float(r[k]) for r in rs])
            g[k] = float(x.mean())
            g[k + "_sd"] = float(x.std(ddof=1)) if len(x) > 1 else math.nan
        if len(rs) > 1:
            g["q_star_se"] = g["q_star_crit_sd"] / math.sqrt(len(rs))
        else:
            r = rs[0]
            g["q_star_se"] = float(r["q_star_crit_std"]) / math.sqrt(max(float(r["crit_rows"]), 1.0))
        out.append(g)
    return out


def mohr_coulomb(M, q0):
    """(phi in radians, c*) of the line q* = M p* + q0* in triaxial compression."""
    s = 3.0 * M / (6.0 + M)
    phi = math.asin(s)
    return phi, q0 * (3.0 - s) / (6.0 * math.cos(phi))


def line_fit(p, q, sq):
    """Weighted least squares q = M p + q0: (M, q0), covariance, chi^2, dof."""
    p, q, sq = (np.asarray(x, dtype=float) for x in (p, q, sq))
    sq = np.maximum(sq, 1e-6 * max(float(np.max(np.abs(q))), 1e-300))
    A = np.vstack([p, np.ones_like(p)]).T
    w = 1.0 / sq**2
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    beta = cov @ (A.T @ (w * q))
    dof = len(p) - 2
    chi2 = float(np.sum(w * (q - A @ beta) ** 2))
    if dof > 0 and chi2 / dof > 1.0:
        cov = cov * (chi2 / dof)
    return (float(beta[0]), float(beta[1])), cov, chi2, dof


def fit(rows):
    """The Mohr-Coulomb fit of critical-state rows: a dict with M, q0 and
    their errors, phi (degrees), c and their errors (by the Jacobian of
    (phi, c*) in (M, q0*)), chi2, dof, and the groups it fitted."""
    g = group(rows)
    if len(g) < 2:
        raise StrengthError("critical states at two values of P* at least are needed for a fit")
    (M, q0), cov, chi2, dof = line_fit([x["p_star_crit"] for x in g], [x["q_star_crit"] for x in g],
                                       [x["q_star_se"] for x in g])
    phi, c = mohr_coulomb(M, q0)
    h = 1e-6 * max(abs(M), 1e-3)
    dphi_dM = (mohr_coulomb(M + h, q0)[0] - mohr_coulomb(M - h, q0)[0]) / (2 * h)
    dc_dM = (mohr_coulomb(M + h, q0)[1] - mohr_coulomb(M - h, q0)[1]) / (2 * h)
    J = np.array([[dphi_dM, 0.0], [dc_dM, mohr_coulomb(M, 1.0)[1]]])
    err = np.sqrt(np.diag(J @ cov @ J.T))
    return {"M": M, "M_err": math.sqrt(cov[0, 0]), "q0": q0, "q0_err": math.sqrt(cov[1, 1]),
            "phi": math.degrees(phi), "phi_err": math.degrees(err[0]), "c": c, "c_err": float(err[1]),
            "chi2": chi2, "dof": dof, "groups": g}


def fit_text(f):
    g = f["groups"]
    n = sorted({x["n"] for x in g})
    lines = [f"critical states: {len(g)} values of P* ({', '.join('%g' % x['P_star'] for x in g)}), "
             f"{'/'.join(map(str, n))} sample(s) each",
             "q* = M p* + q0*:  M = %.4f +- %.4f   q0* = %.4f +- %.4f   (chi2/dof = %.3g)"
             % (f["M"], f["M_err"], f["q0"], f["q0_err"], f["chi2"] / f["dof"] if f["dof"] > 0 else math.nan),
             "Mohr-Coulomb:     phi = %.2f +- %.2f deg   c* = c a^2/F0 = %.4f +- %.4f"
             % (f["phi"], f["phi_err"], f["c"], f["c_err"])]
    return "\n".join(lines)


def _pm(x, sd, digits):
    """x ± sd, both to the second significant digit of sd (x to `digits` digits alone)."""
    if math.isnan(sd):
        return f"{x:.{digits}g}"
    d = max(0, 1 - math.floor(math.log10(sd))) if sd > 0 else digits
    return f"{x:.{d}f} ± {sd:.{d}f}"


def table_text(dry, wet):
    """The markdown table of docs/strength.md: per P*, mean ± s.d. over the samples."""
    d = {x["P_star"]: x for x in group(dry)}
    w = {x["P_star"]: x for x in group(wet)}
    out = ["| P\\* | dry q/p | dry p\\* | dry q\\* | wet q/p | wet p\\* | wet q\\* | wet e | wet z |",
           "|---|---|---|---|---|---|---|---|---|"]
    for P in sorted(set(d) | set(w)):
        cells = [f"{P:g}"]
        for s, keys in ((d, ("q_over_p_crit", "p_star_crit", "q_star_crit")),
                        (w, ("q_over_p_crit", "p_star_crit", "q_star_crit", "e_crit", "z_crit"))):
            for k in keys:
                cells.append(_pm(s[P][k], s[P][k + "_sd"], 3) if P in s else "")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m wetdem.strength", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    f = sub.add_parser("fit", help="the Mohr-Coulomb fit over the critical states of the tables")
    f.add_argument("tables", nargs="+")
    t = sub.add_parser("table", help="the per-P* table of docs/strength.md (mean ± s.d. over the samples)")
    t.add_argument("--dry", required=True)
    t.add_argument("--wet", required=True)
    a = ap.parse_args(argv)
    try:
        if a.command == "fit":
            print(fit_text(fit(read_states(a.tables))))
        else:
            print(table_text(read_states([a.dry]), read_states([a.wet])))
    except (StrengthError, OSError) as e:
        print(f"wetdem.strength: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
