"""The figures of docs/reproduction.md (matplotlib, Agg): Figs. 2 and 3 of
chosen runs or of the samples' statistics, and one e figure, one zc/zd figure
and one summary table per sweep.  The paper's fit lines are drawn with both
readings of x: ln P* solid (the one docs/reproduction.md takes), log10 P* dashed.
Legends sit outside the axes, so that they hide no data."""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import tables  # noqa: E402

XLABEL = r"$P^* = a^2 P / F_0$"
PALETTE = plt.get_cmap("tab10").colors + plt.get_cmap("Dark2").colors


def _branch(rows, branch, y, err=None):
    sel = [r for r in rows if r["branch"] == branch]
    x = np.array([tables.num(r["P_star"]) for r in sel])
    yv = np.array([tables.num(r[y]) for r in sel])
    if err is None:
        return x, yv
    return x, yv, np.array([tables.num(r[err]) for r in sel])


def paper_line(ax, line, colour="black"):
    """One of the paper's fit lines y = slope x + intercept on 0.02 <= P* <= 2."""
    slope, intercept, label = line
    x = np.logspace(math.log10(tables.FIT_RANGE[0]), math.log10(tables.FIT_RANGE[1]), 200)
    ax.plot(x, slope * np.log(x) + intercept, "-", color=colour, lw=2.5, label=f"paper {label}, x = ln P*", zorder=5)
    ax.plot(x, slope * np.log10(x) + intercept, "--", color=colour, lw=1.8,
            label=f"paper {label}, x = log$_{{10}}$ P*", zorder=5)


def _axes(title, ylabel, size=(11, 6.5)):
    fig, ax = plt.subplots(figsize=size)
    _style(ax, title, ylabel)
    return fig, ax


def _style(ax, title, ylabel):
    ax.set_xscale("log")
    ax.set_xlabel(XLABEL)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=11)
    ax.grid(True, which="major", alpha=0.5)
    ax.grid(True, which="minor", alpha=0.15)


def _save(fig, ax, path, legend=True, fontsize=9):
    if legend:
        handles, labels = (ax if not isinstance(ax, (list, tuple)) else ax[-1]).get_legend_handles_labels()
        if handles:
            (ax if not isinstance(ax, (list, tuple)) else ax[-1]).legend(
                loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=fontsize, frameon=True, borderaxespad=0)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)


def _e_limits(ax, ys):
    ys = np.concatenate([y[np.isfinite(y)] for y in ys if len(y)]) if ys else np.array([])
    lo, hi = 0.6, 2.4
    if len(ys):
        lo, hi = min(lo, ys.min() - 0.05), max(hi, ys.max() + 0.05)
    ax.set_ylim(lo, hi)


def reference_figures(out, curve4000=None, stats_rows=None, label4000="N = 4000", label1000="N = 1000"):
    """Figs. 2 and 3 of plot_all: the N = 4000 cycle (curve rows, labelled label4000) and/or the
    N = 1000 samples (statistics rows, mean +- s.d., labelled label1000).  Returns the files
    written."""
    written = []
    if curve4000 is None and stats_rows is None:
        return written
    fig, ax = _axes("Fig. 2: void ratio, reference case", "e")
    ys = []
    if curve4000 is not None:
        for br, style, lab in (("load", "o-", "load"), ("unload", "o--", "unload")):
            x, y = _branch(curve4000, br, "e")
            ax.plot(x, y, style, color="C0", lw=2 if br == "load" else 1.2, ms=5,
                    mfc="C0" if br == "load" else "white", label=f"{label4000}, {lab}")
            ys.append(y)
    if stats_rows is not None:
        for br, style, lab in (("load", "s-", "mean ± s.d. (load)"), ("unload", "s:", "unload")):
            x, y, s = _branch(stats_rows, br, "e_mean", "e_std")
            ax.errorbar(x, y, yerr=s, fmt=style, color="C3", ms=4, capsize=3, lw=1.5,
                        mfc="C3" if br == "load" else "white", label=f"{label1000}, {lab}" if br == "load" else "N = 1000 (unload)")
            ys.append(y)
    paper_line(ax, tables.PAPER_FIG2)
    _e_limits(ax, ys)
    path = os.path.join(out, "fig2_e_vs_Pstar.png")
    _save(fig, ax, path)
    written.append(path)

    fig, ax = _axes("Fig. 3: coordination numbers, reference case (N = 1000: mean ± s.d. of the samples)",
                    "z, zc, zd")
    for k, q in enumerate(("z", "zc", "zd")):
        c = f"C{k}"
        if stats_rows is not None:
            for br, style in (("load", "o-"), ("unload", "o--")):
                x, y, s = _branch(stats_rows, br, f"{q}_mean", f"{q}_std")
                ax.errorbar(x, y, yerr=s, fmt=style, color=c, ms=4, capsize=3,
                            mfc=c if br == "load" else "white",
                            label=f"{q}, {label1000}, {'loading' if br == 'load' else 'unloading'}")
        if curve4000 is not None:
            for br, marker in (("load", "D"), ("unload", "d")):
                x, y = _branch(curve4000, br, q)
                ax.plot(x, y, marker, color=c, ms=7, mfc="none" if br == "unload" else c, alpha=0.8,
                        label=f"{q}, {label4000}, {'loading' if br == 'load' else 'unloading'}")
    path = os.path.join(out, "fig3_z_vs_Pstar.png")
    _save(fig, ax, path)
    written.append(path)
    return written


def curve_figures(out, runs):
    """Figs. 2 and 3 of chosen runs [(label, curve rows)], each its own series, and
    regime2_fits.csv (the regime-II fit of each).  Returns the files written."""
    os.makedirs(out, exist_ok=True)
    fits = ["run,points,slope,slope_stderr,intercept,intercept_stderr"]
    for label, rows in runs:
        line = tables.fit(rows).splitlines()[1]
        fits.append(label + line[line.index(","):])
    with open(os.path.join(out, "regime2_fits.csv"), "w") as f:
        f.write("\n".join(fits) + "\n")
    markers = "os^vD<>ph*"
    fig, ax = _axes("Fig. 2: void ratio over the compression cycle, reference case", "e")
    ys = []
    for k, (label, rows) in enumerate(runs):
        c, m = PALETTE[k % len(PALETTE)], markers[k % len(markers)]
        for br in ("load", "unload"):
            x, y = _branch(rows, br, "e")
            ax.plot(x, y, m + ("-" if br == "load" else "--"), color=c, ms=5, lw=1.8 if br == "load" else 1,
                    mfc=c if br == "load" else "white", label=f"{label}, {'loading' if br == 'load' else 'unloading'}")
            ys.append(y)
    paper_line(ax, tables.PAPER_FIG2)
    _e_limits(ax, ys)
    _save(fig, ax, os.path.join(out, "fig2_e_vs_Pstar.png"))

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(15, 6))
    _style(a1, "Fig. 3: z = zc + zd", "z")
    _style(a2, "Fig. 3: zc (solid) and zd (dashed); open points: unloading", "zc, zd")
    for k, (label, rows) in enumerate(runs):
        c, m = PALETTE[k % len(PALETTE)], markers[k % len(markers)]
        for br in ("load", "unload"):
            mfc = c if br == "load" else "white"
            x, y = _branch(rows, br, "z")
            a1.plot(x, y, m + ("-" if br == "load" else "--"), color=c, ms=5, mfc=mfc,
                    label=label if br == "load" else None)
            for q, ls in (("zc", "-"), ("zd", "--")):
                x, y = _branch(rows, br, q)
                a2.plot(x, y, m + ls, color=c, ms=4, mfc=mfc, lw=1.5 if br == "load" else 0.8,
                        label=label if (br == "load" and q == "zc") else None)
    _save(fig, [a1, a2], os.path.join(out, "fig3_z_vs_Pstar.png"))
    return [os.path.join(out, n) for n in ("fig2_e_vs_Pstar.png", "fig3_z_vs_Pstar.png", "regime2_fits.csv")]


def _display(label):
    return label.replace("V0_over_V_star", "V0/V*").replace("Vm_over_a3", "Vm/a³")


def sweep_figures(curves, prefix, title, paper=()):
    """A sweep's figures: PREFIX_e.png (e, loading solid, unloading dashed), PREFIX_zczd.png (zc
    solid, zd dashed; open points: unloading) and PREFIX_summary.csv, for the curves
    [(label, rows)] in order.  paper: fit lines (slope, intercept, label) in the e figure."""
    os.makedirs(os.path.dirname(prefix) or ".", exist_ok=True)
    with open(prefix + "_summary.csv", "w") as f:
        f.write(tables.SUMMARY_HEADER + "\n")
        for label, rows in curves:
            f.write(tables.summary(rows, label) + "\n")
    fig, ax = _axes(f"{title}: e (loading solid, unloading dashed)", "void ratio e")
    fz, az = _axes(f"{title}: zc (solid) and zd (dashed); open points: unloading", "zc, zd")
    ys = []
    for k, (label, rows) in enumerate(curves):
        c = PALETTE[k % len(PALETTE)]
        shown = _display(label)
        for br in ("load", "unload"):
            x, y = _branch(rows, br, "e")
            load = br == "load"
            ax.plot(x, y, "o-" if load else "o--", color=c, lw=1.8 if load else 1, ms=5 if load else 4,
                    mfc=c if load else "white", label=shown if load else None)
            ys.append(y)
            x, y = _branch(rows, br, "zc")
            az.plot(x, y, "o-", color=c, lw=1.8 if load else 0.8, ms=5 if load else 4, mfc=c if load else "white",
                    label=shown if load else None)
            x, y = _branch(rows, br, "zd")
            az.plot(x, y, "s--", color=c, lw=1.8 if load else 0.8, ms=4, mfc=c if load else "white")
    for k, line in enumerate(paper):
        paper_line(ax, line, ("black", "0.45")[k % 2])
    _e_limits(ax, ys)
    _save(fig, ax, prefix + "_e.png")
    _save(fz, az, prefix + "_zczd.png")
    return [prefix + "_e.png", prefix + "_zczd.png", prefix + "_summary.csv"]


def hypothesis_figure(prefix, title, groups, baseline=None):
    """A hypothesis of docs/reproduction.md's plan: e (loading, mean +- s.d. of the samples) of each
    arm [(label, statistics rows of that arm)], the five reference samples (statistics rows) if
    given, and the paper's Fig. 2 line.  Returns the files written."""
    fig, ax = _axes(title, "e")
    ys = []
    if baseline is not None:
        x, y, s = _branch(baseline, "load", "e_mean", "e_std")
        ax.fill_between(x, y - s, y + s, color="0.8", label="reference_seeds_f02 (5 samples, older binary): ± s.d.")
        ys.append(y)
    for k, (label, rows) in enumerate(groups):
        x, y, s = _branch(rows, "load", "e_mean", "e_std")
        ax.errorbar(x, y, yerr=s, fmt="o-", color=PALETTE[k], ms=4, capsize=3, lw=1.5, label=label)
        ys.append(y)
    paper_line(ax, tables.PAPER_FIG2)
    _e_limits(ax, ys)
    path = prefix + "_e.png"
    _save(fig, ax, path)
    return [path]


def paired_figure(prefix, title, arms, control_label):
    """A hypothesis against its control, sample by sample: the mean difference of e (loading) and
    its standard error per P* for each arm [(label, rows of tables.paired() of that arm)], with the
    regime-II slope's difference in the legend, and an arm's creep during held levels, dashed.
    Returns the files written."""
    fig, ax = _axes(f"{title}: arm - control, same seeds", "e(arm) - e(control)")
    ax.axhline(0.0, color="black", lw=1)
    for k, (label, rows) in enumerate(arms):
        sel = [r for r in rows if r["quantity"] == "e"]
        x = np.array([tables.num(r["P_star"]) for r in sel])
        y = np.array([tables.num(r["difference_mean"]) for r in sel])
        s = np.array([tables.num(r["difference_stderr"]) for r in sel])
        slope = [r for r in rows if r["quantity"] == "slope"]
        if slope:
            d = slope[0]
            label += (f" (slope {tables.num(d['difference_mean']):+.3f} per decade, one sample)" if d["n"] == "1" else
                      f" (slope {tables.num(d['difference_mean']):+.3f} ± {tables.num(d['difference_stderr']):.3f}"
                      f" per decade, {d['n']} pairs)")
        ax.errorbar(x, y, yerr=s, fmt="o-", color=PALETTE[k + 1], ms=4, capsize=3, lw=1.5, label=label)
        held = [r for r in rows if r["quantity"] == "creep"]
        if held:
            ax.errorbar([tables.num(r["P_star"]) for r in held], [tables.num(r["difference_mean"]) for r in held],
                        yerr=[tables.num(r["difference_stderr"]) for r in held], fmt="s--", color=PALETTE[k + 1],
                        mfc="white", ms=4, capsize=3, lw=1.2, label="e - e_met: the change during the hold, same arm")
    ax.axvspan(*tables.FIT_RANGE, color="0.92", zorder=0, label="regime-II fit window")
    ax.text(0.01, 0.02, f"control: {control_label}; bars: standard error of the mean difference",
            transform=ax.transAxes, fontsize=8)
    path = prefix + "_de.png"
    _save(fig, ax, path)
    return [path]
