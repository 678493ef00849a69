"""The reproduction tooling of docs/reproduction.md:

    /usr/bin/python3 -m wetdem.reproduction plot RUNS docs/figures
    /usr/bin/python3 -m wetdem.reproduction curves OUT LABEL::RUN_DIR [LABEL::RUN_DIR ...]
    /usr/bin/python3 -m wetdem.reproduction sweep [--paper SLOPE:INTERCEPT:LABEL ...] SWEEP_DIR PREFIX TITLE \
        [LABEL::RUN_DIR ...]
    /usr/bin/python3 -m wetdem.reproduction summary [--half-decades] LABEL::RUN_DIR [LABEL::RUN_DIR ...]

`plot` redraws every figure and table from the run folders that
scripts/reproduction/run_all.sh makes in RUNS:
  reference_4000/                      one reference cycle at N = 4000 (today's recipe)
  reference_cycle/                     today's recipe at N = 1000, 5 samples, full cycle (sweep)
  reference_seeds{,_dt,_f02}/          5 samples at N = 1000 (sweeps)
  agitation_convention/ loading_*/ reference_zeta_roll{,_limit}/
                                       the plan's hypotheses, 5 samples per arm (sweeps);
                                       loading_baseline/ is their control
  zeta_roll_stages/STAGES,seed=K/      the same, runs of two chained recipes (run_rows)
  table1_V0/ table1_Vm/ table1_phi0/ rolling/ rolling_none/ finite_size/   (sweeps)
  n300_table1_V0/ ... n300_rolling_none/, n300_rolling{,_none}_damped/      (N = 300)
Missing folders are skipped with a note; a sweep whose folder is missing and whose
statistics table OUT/NAME_stats.csv is there (one sample per variant) is redrawn
from that table, and Figs. 2 and 3 from OUT/reference_seeds_stats.csv; a hypothesis's
sweep from the copy OUT/NAME_results.csv that each plot writes.
"""
import json
import os
import sys

from . import figures, tables

__all__ = ["plot_all", "figures", "tables"]


def _note(msg):
    print(f"reproduction: {msg}", file=sys.stderr)


def _curve_rows(run_dir):
    f = os.path.join(run_dir, "curve.csv")
    return tables.read_rows(f) if os.path.exists(f) else None


def _finished(run_dir):
    try:
        with open(os.path.join(run_dir, "log.txt")) as f:
            return any("finished:" in line for line in f)
    except OSError:
        return False


class SweepSource:
    """A sweep's variants [(name, status, curve rows or None)], from its folder or rebuilt from
    its statistics table (one sample per variant)."""

    def __init__(self, name, variants, rebuilt):
        self.name, self.variants, self.rebuilt = name, variants, rebuilt

    def finished_variant(self, name):
        for v, st, rows, done in self.variants:
            if v == name and done and rows:
                return rows
        return None


def sweep_source(runs, out, name, key):
    d = os.path.join(runs, name)
    if os.path.exists(os.path.join(d, "status.csv")):
        variants = []
        for r in tables.read_rows(os.path.join(d, "status.csv")):
            v = r["variant"]
            variants.append((v, r["status"], _curve_rows(os.path.join(d, v)), _finished(os.path.join(d, v))))
        return SweepSource(name, variants, False)
    stats = os.path.join(out, f"{name}_stats.csv")
    if not key or not os.path.exists(stats):
        return None
    by_variant, order = {}, []
    for r in tables.read_rows(stats):
        if r["n"] != "1":
            raise ValueError(f"{stats} has {r['n']} samples per variant, not a curve")
        g = r["group"]
        v = (g if "=" in g else f"{key}={g}") + ",seed=1"
        if v not in by_variant:
            by_variant[v] = []
            order.append(v)
        by_variant[v].append({"branch": r["branch"], "level": r["level"], "P_star": r["P_star"], "P": "",
                              "e": r["e_mean"], "phi": r["phi_mean"], "z": r["z_mean"], "zc": r["zc_mean"],
                              "zd": r["zd_mean"]})
    _note(f"{d} is not here, drawn from {stats}")
    return SweepSource(name, [(v, "done", by_variant[v], True) for v in order], True)


def _split_seed(variant):
    """(VALUE, K) of a sweep variant's (or run folder's) name VALUE,seed=K; (name, None) without."""
    k = variant.rfind(",seed=")
    return (variant[:k], variant[k + 6:]) if k >= 0 else (variant, None)


def _label(variant, status):
    label = _split_seed(variant)[0]
    return label if status == "done" else f"{label} ({status})"


def sweep_curves(src, extra=()):
    """[(label, rows)]: the extra runs first, then the variants with at least one level."""
    curves = list(extra)
    for v, st, rows, _ in src.variants:
        if rows:
            curves.append((_label(v, st), rows))
        else:
            _note(f"{v} has no level in curve.csv yet, skipped")
    return curves


# (folder, figure prefix, title, group column of its statistics table, paper lines)
SWEEPS = [
    ("table1_phi0", "fig4_phi0", "Fig. 4, effect of phi0", "phi0", (tables.PAPER_FIG4_Y1, tables.PAPER_FIG4_Y2)),
    ("table1_V0", "fig5_V0", "Fig. 5, effect of V0/V*", "variant_set", (tables.PAPER_FIG2, tables.PAPER_FIG5_Y2)),
    ("table1_Vm", "fig6_Vm", "Fig. 6, effect of V_m/a^3", "variant_set", ()),
    ("rolling", "fig7_rr", "Fig. 7, linear contacts with RR", "", ()),
    ("rolling_none", "fig7_norr", "Fig. 7, linear contacts without RR", "", ()),
    ("rolling_damped", "fig7_rr_damped", "Fig. 7, with RR, zeta-roll = 1e-2", "", ()),
    ("rolling_none_damped", "fig7_norr_damped", "Fig. 7, without RR, zeta-roll = 1e-2", "", ()),
    ("finite_size", "finite_size", "Finite size", "count", (tables.PAPER_FIG2,)),
]
# The plan's hypotheses (docs/reproduction.md): (folder, grid column, title, {value: label}, control).
# The control arm is a value of the grid column, or "sweep:FOLDER", a sweep without grid whose
# samples join as the arm "baseline".  Each arm is compared with it sample by sample (NAME_paired.csv).
BASELINE = "sweep:loading_baseline"
HYPOTHESES = [
    ("agitation_convention", "V0_over_V_star", "Agitation convention, N = 1000, 5 samples each",
     {"0.2041": "V0/V* = 0.2041: V0 the rms speed (aggregate's convention)",
      "0.35355": "V0/V* = 0.35355: V0 the s.d. of one component"}, "0.2041"),
    ("loading_tolerances", "variant_set", "Equilibrium tolerances of compress, N = 1000, 5 samples each",
     {"tol=strict": "tolerances x 0.1", "tol=loose": "tolerances x 10"}, BASELINE),
    ("loading_mass_factor", "mass_factor", "Cell mass M_c, N = 1000, 5 samples each",
     {"0.1": "M_c x 0.1", "10": "M_c x 10"}, BASELINE),
    ("loading_ramp", "ramp_steps", "A pressure ramp of 20000 steps between levels, N = 1000, 5 samples each",
     {"20000": "ramp over 20000 steps"}, BASELINE),
    ("loading_P_star_min", "P_star_min", "The ladder started at P* = 1e-4, N = 1000, 5 samples each",
     {"0.0001": "ladder from P* = 1e-4"}, BASELINE),
    ("loading_creep", "hold_factor", "Each level held 10 times longer, N = 1000",
     {"10": "levels held x 10 (e at the end of the hold)"}, BASELINE),
    ("reference_zeta_roll", "zeta_roll", "Rolling damping during aggregation, N = 1000, 5 samples each",
     {"1e-05": "zeta_roll = 1e-5", "0.001": "zeta_roll = 1e-3"}, BASELINE),
    ("reference_zeta_roll_limit", "zeta_roll", "Rolling damping during aggregation toward none, N = 1000",
     {"1e-06": "zeta_roll = 1e-6"}, BASELINE),
    # runs of scripts/reproduction/zeta_roll_stages/ (run_all.sh): aggregated at one zeta_roll, loaded at another
    ("zeta_roll_stages", "stages", "Where the rolling damping acts, N = 1000",
     {"aggregate_1e-05_load_1e-04": "aggregated at zeta_roll 1e-5, loaded at 1e-4",
      "aggregate_1e-06_load_1e-04": "aggregated at zeta_roll 1e-6, loaded at 1e-4",
      "aggregate_1e-04_load_1e-05": "aggregated at zeta_roll 1e-4, loaded at 1e-5"}, BASELINE),
]
BASELINE_LABEL = "baseline: the reference recipe (zeta_roll 1e-4, M_c x 1, paper's tolerances, jumps)"
STATS = [("table1_V0", "variant_set"), ("table1_Vm", "variant_set"), ("table1_phi0", "phi0"),
         ("rolling", "variant_set"), ("rolling_none", "variant_set"), ("finite_size", "count")]


def run_rows(d, group):
    """The rows of curve.csv of the finished runs d/VALUE,seed=K (runs made outside a sweep, such as
    a chain of two recipes), each with the columns `variant`, `group` = VALUE and `seed` = K, as a
    sweep's results.csv has them; [] when there is none."""
    rows = []
    for v in sorted(os.listdir(d)) if os.path.isdir(d) else ():
        value, seed = _split_seed(v)
        if value and seed is not None and _finished(os.path.join(d, v)):
            for r in _curve_rows(os.path.join(d, v)) or ():
                rows.append({"variant": v, group: value, "seed": seed, **r})
    return rows


def _results(runs, out, name, written, group=None):
    """The rows of a sweep's results.csv from RUNS/NAME (or, without one, of its finished runs
    NAME/VALUE,seed=K: run_rows), copied to OUT/NAME_results.csv (kept in git, so that the tables and
    figures can be redrawn once the run folders are gone), or from that copy when the folder is not
    here; None (with a note) when neither is."""
    f = os.path.join(runs, name, "results.csv")
    copy = os.path.join(out, f"{name}_results.csv")
    if os.path.exists(f):
        with open(f) as src:
            _write(copy, src.read())
        written.append(copy)
        return tables.read_rows(f)
    plain = group and not os.path.exists(os.path.join(runs, name, "sweep.json"))  # not a sweep's folder
    rows = run_rows(os.path.join(runs, name), group) if plain else []
    if rows:
        _write(copy, tables.rows_text(rows))
        written.append(copy)
        return rows
    if os.path.exists(copy):
        _note(f"{os.path.join(runs, name)} is not here, drawn from {copy}")
        return tables.read_rows(copy)
    _note(f"skipping, no {f}")
    return None


def _write(path, text):
    with open(path, "w") as f:
        f.write(text)


def rolling_damping(run_dir):
    """How a run's viscous law damped rolling, from its run.json: 'zeta-roll 1e-06 (aggregation),
    1e-04' when the aggregate stage has its own value, 'zeta-roll 1e-04' otherwise ('' without one)."""
    try:
        with open(os.path.join(run_dir, "run.json")) as f:
            recipe = json.load(f)
    except (OSError, ValueError):
        return ""
    base = next((law.get("zeta_roll") for law in recipe.get("contact_laws", []) if law.get("law") == "viscous"), None)
    if base is None:
        return ""
    own = [st["contact_laws"]["viscous"]["zeta_roll"] for st in recipe.get("protocol", [])
           if st.get("protocol") == "aggregate" and "zeta_roll" in st.get("contact_laws", {}).get("viscous", {})]
    return f"zeta-roll {own[0]:.0e} (aggregation), {base:.0e}" if own else f"zeta-roll {base:.0e}"


# The N = 1000 samples of Figs. 2 and 3, first choice first: (sweep, rolling damping of its runs
# when their folders are gone, as the sweep files pin it; the samples it needs at every level).
REFERENCE_SAMPLES = [("reference_cycle", "zeta-roll 1e-06 (aggregation), 1e-04", 5),
                     ("reference_seeds", "zeta-roll 1e-04", 1)]


def reference_samples(runs, out):
    """(statistics rows, label) of the first sweep of REFERENCE_SAMPLES whose table OUT/NAME_stats.csv
    has the samples it needs at every level; (None, '') when none has."""
    for name, damping, needed in REFERENCE_SAMPLES:
        f = os.path.join(out, f"{name}_stats.csv")
        rows = tables.read_rows(f) if os.path.exists(f) else []
        n = min((int(r["n"]) for r in rows), default=0)
        if n >= needed:
            run = os.path.join(runs, name, "seed=1")
            return rows, f"N = 1000, {n} samples ({rolling_damping(run) if os.path.exists(run) else damping})"
        if rows:
            _note(f"Figs. 2 and 3: {f} has {n} samples at a level, not the {needed} they are drawn from")
    return None, ""


def plot_all(runs, out):
    """Every figure and table of docs/reproduction.md from the run folders in `runs` (see the
    module's doc).  Returns the files written."""
    os.makedirs(out, exist_ok=True)
    written = []
    have = lambda p: os.path.exists(p) or _note(f"skipping, no {p}")

    # statistics tables
    for s in ("reference_seeds", "reference_seeds_dt", "reference_seeds_f02", "reference_cycle"):
        f = os.path.join(runs, s, "results.csv")
        if have(f):
            rows = tables.read_rows(f)
            _write(os.path.join(out, f"{s}_stats.csv"), tables.stats(rows))
            _write(os.path.join(out, f"{s}_fit.csv"), tables.fit(rows, sample="seed"))
            written += [os.path.join(out, f"{s}_stats.csv"), os.path.join(out, f"{s}_fit.csv")]
    c4000 = os.path.join(runs, "reference_4000", "curve.csv")
    curve4000 = tables.read_rows(c4000) if have(c4000) else None
    if curve4000 is not None:
        _write(os.path.join(out, "reference_4000_fit.csv"), tables.fit(curve4000))
        written.append(os.path.join(out, "reference_4000_fit.csv"))
    for name, group in STATS:
        f = os.path.join(runs, name, "results.csv")
        if have(f):
            _write(os.path.join(out, f"{name}_stats.csv"), tables.stats(tables.read_rows(f), group))
            written.append(os.path.join(out, f"{name}_stats.csv"))

    # the hypotheses of the plan: statistics and fits per arm, each arm against the control
    # sample by sample, two figures each
    controls = {}  # a control sweep is read (and copied) once, however many hypotheses pair with it
    for name, group, title, labels, control in HYPOTHESES:
        rows = _results(runs, out, name, written, group)
        if rows is None:
            continue
        if control.startswith("sweep:"):
            if control not in controls:
                controls[control] = _results(runs, out, control[6:], written)
            base = controls[control]
            if base is None:
                _note(f"skipping {name}: no control {control[6:]}")
                continue
            for r in rows:  # a sweep of one arm has no column for it
                r.setdefault(group, next(iter(labels)))
            rows = [dict(r, **{group: "baseline"}) for r in base] + rows
            control, labels = "baseline", dict(labels, baseline=BASELINE_LABEL)
        stats_text = tables.stats(rows, group)
        paired_text = tables.paired(rows, group, control)
        for kind, text in (("stats", stats_text), ("fit", tables.group_fit(rows, group)), ("paired", paired_text)):
            _write(os.path.join(out, f"{name}_{kind}.csv"), text)
            written.append(os.path.join(out, f"{name}_{kind}.csv"))
        st = tables.parse_csv_text(stats_text)
        arms = [(labels.get(v, f"{group} = {v}"), [r for r in st if r["group"] == v])
                for v in dict.fromkeys(r["group"] for r in st)]
        base = os.path.join(out, "reference_seeds_f02_stats.csv")
        written += figures.hypothesis_figure(os.path.join(out, name), title, arms,
                                             tables.read_rows(base) if os.path.exists(base) else None)
        pr = tables.parse_csv_text(paired_text)
        written += figures.paired_figure(os.path.join(out, name), title,
                                         [(labels.get(a, f"{group} = {a}"), [r for r in pr if r["arm"] == a])
                                          for a in dict.fromkeys(r["arm"] for r in pr)],
                                         labels.get(control, control))

    # Figs. 2 and 3: the N = 4000 cycle and the N = 1000 samples (reference_samples)
    damping = rolling_damping(os.path.join(runs, "reference_4000"))
    samples, label1000 = reference_samples(runs, out)
    written += figures.reference_figures(out, curve4000, samples,
                                         "N = 4000" + (f" ({damping})" if damping else ""), label1000)

    # Figs. 4-7 and the finite-size check, N = 1000 and N = 300 (folders n300_*)
    for name, fig, title, key, paper in SWEEPS:
        for prefix in ("", "n300_"):
            k = key if not prefix else ""  # no statistics tables of the N = 300 sweeps
            src = sweep_source(runs, out, prefix + name, k)
            if src is None:
                _note(f"skipping, no {os.path.join(runs, prefix + name)}")
                continue
            suffix, tag = ("_N300", " (N = 300)") if prefix else ("", "")
            extra = []
            # the reference value of V0/V* and V_m/a^3 is the phi0 = 0.3 run of the same N
            if name in ("table1_V0", "table1_Vm"):
                ref = sweep_source(runs, out, prefix + "table1_phi0", "phi0" if k else "")
                rows = ref.finished_variant("phi0=0.3,seed=1") if ref else None
                if rows:
                    extra = [("V0_over_V_star=0.2041" if name == "table1_V0" else "Vm_over_a3=0.001", rows)]
            curves = sweep_curves(src, extra)
            if not curves:
                _note(f"no variant of {src.name} has a curve yet")
                continue
            written += figures.sweep_figures(curves, os.path.join(out, fig + suffix), title + tag, paper)

    # Fig. 7 with and without RR in one figure, at the recipes' rolling damping and at 1e-2
    for prefix in ("", "n300_"):
        for damp in ("", "_damped"):
            rr, norr = (os.path.join(runs, f"{prefix}{n}{damp}") for n in ("rolling", "rolling_none"))
            if not (os.path.exists(os.path.join(rr, "status.csv")) and os.path.exists(os.path.join(norr, "status.csv"))):
                continue
            finished = [v for v in sorted(os.listdir(rr)) if os.path.exists(os.path.join(rr, v, "DONE"))]
            if not finished:
                _note(f"no finished run in {rr}, no Fig. 7 comparison")
                continue
            suffix = "_N300" if prefix else ""
            src_norr = sweep_source(runs, out, f"{prefix}rolling_none{damp}", "")
            extra = [(_label(v, "done"), rows) for v, st, rows, done in src_norr.variants if rows and done]
            damping = rolling_damping(os.path.join(rr, finished[0]))
            title = "Fig. 7, with and without RR" + (f", {damping}" if damping else "") + (" (N = 300)" if prefix else "")
            written += figures.sweep_figures(sweep_curves(sweep_source(runs, out, f"{prefix}rolling{damp}", ""), extra),
                                             os.path.join(out, f"fig7_rr_vs_norr{damp}{suffix}"), title)
    _note(f"figures in {out}")
    return written
