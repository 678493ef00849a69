"""The reproduction tooling on small run folders: statistics, fits and summaries against numpy,
the figures drawn, and a sweep redrawn from its statistics table alone."""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

import matplotlib.image
import numpy as np
import pytest

from conftest import BUILD
from wetdem.reproduction import plot_all, tables

SCALES = (1.0, 1.01, 0.985)  # three "samples": the small run with e scaled


@pytest.fixture(scope="module")
def runs(work, cli_run):
    r = work / "runs"
    shutil.copytree(cli_run, r / "reference_4000")
    with open(cli_run / "curve.csv") as f:
        rows = list(csv.DictReader(f))
    head = list(rows[0])
    os.makedirs(r / "reference_seeds")
    with open(r / "reference_seeds" / "results.csv", "w") as f:
        f.write("variant,seed," + ",".join(head) + "\n")
        for k, s in enumerate(SCALES, 1):
            for row in rows:
                f.write(f'"seed={k}",{k},' + ",".join(repr(float(row[h]) * s) if h == "e" else row[h]
                                                       for h in head) + "\n")
    sweep = r / "table1_phi0"
    sweep.mkdir()
    with open(sweep / "status.csv", "w") as f:
        f.write('variant,status\n"phi0=0.3,seed=1",done\n"phi0=0.45,seed=1",done\n')
    with open(sweep / "results.csv", "w") as f:
        f.write("variant,phi0,seed," + ",".join(head) + "\n")
        for v, phi0 in (("phi0=0.3,seed=1", "0.3"), ("phi0=0.45,seed=1", "0.45")):
            shutil.copytree(cli_run, sweep / v)
            for row in rows:
                f.write(f'"{v}",{phi0},1,' + ",".join(row[h] for h in head) + "\n")
    hyp = r / "agitation_convention"
    hyp.mkdir()
    with open(hyp / "results.csv", "w") as f:
        f.write("variant,V0_over_V_star,seed," + ",".join(head) + "\n")
        for v0, shift in (("0.2041", 0.0), ("0.35355", 0.05)):
            for k, sc in enumerate(SCALES, 1):
                for row in rows:
                    f.write(f'"V0_over_V_star={v0},seed={k}",{v0},{k},' + ",".join(
                        repr(float(row[h]) * sc + shift) if h == "e" else row[h] for h in head) + "\n")
    # the loading hypotheses' control, an arm of two named variants and an arm of one
    base = r / "loading_baseline"
    base.mkdir()
    with open(base / "results.csv", "w") as f:
        f.write("variant,seed," + ",".join(head) + "\n")
        for k, sc in enumerate(SCALES, 1):
            for row in rows:
                f.write(f'"seed={k}",{k},' + ",".join(repr(float(row[h]) * sc) if h == "e" else row[h]
                                                      for h in head) + "\n")
    for name, arms in (("loading_tolerances", (("tol=strict", SHIFTS[0]), ("tol=loose", SHIFTS[1]))),
                       ("loading_ramp", ((None, SHIFTS[2]),)), ("loading_creep", ((None, SHIFTS[0]),))):
        (r / name).mkdir()
        creep = name == "loading_creep"  # with the columns of a held level: e_met = e + 0.001 k
        with open(r / name / "results.csv", "w") as f:
            f.write("variant," + ("variant_set," if arms[0][0] else "") + "seed," + ",".join(head)
                    + (",steps_met,e_met" if creep else "") + "\n")
            for arm, shift in arms:
                for k, sc in enumerate(SCALES, 1):
                    for row in rows:
                        e = float(row["e"]) * sc + shift(k, float(row["P_star"]))
                        cells = [repr(e) if h == "e" else row[h] for h in head]
                        cells += [row["steps"], repr(e + 0.001 * k)] if creep else []
                        v = f"{arm},seed={k}" if arm else f"seed={k}"
                        f.write(f'"{v}",' + (f"{arm}," if arm else "") + f"{k}," + ",".join(cells) + "\n")
    return r, rows


# e(arm) - e(control) of sample k at P*: a constant, a shift growing with the sample, a tilt in log10 P*
SHIFTS = (lambda k, p: -0.02, lambda k, p: 0.01 * k, lambda k, p: 0.03 * math.log10(p))


def test_each_arm_is_paired_with_its_control_sample_by_sample(work, runs):
    r, rows = runs
    out = work / "figures_paired"
    written = plot_all(str(r), str(out))
    for name in ("loading_tolerances", "loading_ramp"):
        for f in ("_e.png", "_de.png", "_paired.csv", "_stats.csv", "_fit.csv"):
            assert str(out / (name + f)) in written, name + f
    load = [float(x["P_star"]) for x in rows if x["branch"] == "load"]
    tol = tables.read_rows(out / "loading_tolerances_paired.csv")
    assert {t["arm"] for t in tol} == {"tol=strict", "tol=loose"}
    for t in tol:
        if t["quantity"] == "e":
            d = np.array([SHIFTS[0 if t["arm"] == "tol=strict" else 1](k, float(t["P_star"])) for k in (1, 2, 3)])
            assert t["n"] == "3" and float(t["difference_mean"]) == pytest.approx(d.mean(), abs=1e-9)
            assert float(t["difference_stderr"]) == pytest.approx(d.std(ddof=1) / math.sqrt(3), abs=1e-9)
        elif t["quantity"] in ("zc", "steps", "slope"):
            assert float(t["difference_mean"]) == pytest.approx(0.0, abs=1e-9), t
    assert sorted(float(t["P_star"]) for t in tol if t["quantity"] == "e" and t["arm"] == "tol=loose") == sorted(load)
    ramp = tables.read_rows(out / "loading_ramp_paired.csv")
    assert {t["arm"] for t in ramp} == {"20000"}  # one arm, named by the plan's label key
    slope = [t for t in ramp if t["quantity"] == "slope"]
    assert len(slope) == 1 and float(slope[0]["difference_mean"]) == pytest.approx(0.03, abs=1e-6)
    creep = tables.read_rows(out / "loading_creep_paired.csv")
    held = [t for t in creep if t["quantity"] == "creep"]
    assert len(held) == len(load) and all(t["n"] == "3" for t in held)
    assert all(float(t["difference_mean"]) == pytest.approx(-0.002, abs=1e-9) for t in held)  # -(0.001 k)
    assert all(float(t["difference_stderr"]) == pytest.approx(0.001 / math.sqrt(3), abs=1e-9) for t in held)
    assert not [t for t in ramp if t["quantity"] == "creep"]
    st = tables.read_rows(out / "loading_ramp_stats.csv")
    assert [s["group"] for s in st][0] == "baseline" and {s["group"] for s in st} == {"baseline", "20000"}

    # the run folders gone, the tables come back from the copies of results.csv
    before = {f: (out / f).read_text() for f in ("loading_ramp_paired.csv", "loading_tolerances_stats.csv")}
    empty = work / "runs_gone"
    empty.mkdir(exist_ok=True)
    for f in before:
        (out / f).unlink()
    plot_all(str(empty), str(out))
    assert {f: (out / f).read_text() for f in before} == before


def test_a_hypothesis_is_fitted_per_arm(work, runs):
    r, rows = runs
    out = work / "figures_hyp"
    written = plot_all(str(r), str(out))
    assert str(out / "agitation_convention_e.png") in written
    fits = tables.read_rows(out / "agitation_convention_fit.csv")
    assert [(f["group"], f["sample"]) for f in fits] == [
        (g, s) for g in ("0.2041", "0.35355") for s in ("1", "2", "3", "mean_of_3")]
    load = [(float(x["P_star"]), float(x["e"])) for x in rows if x["branch"] == "load"]
    p, e = np.array(load).T
    for f in fits[:3] + fits[4:7]:
        k = SCALES[int(f["sample"]) - 1]
        b, a = np.polyfit(np.log10(p), e * k + (0.05 if f["group"] == "0.35355" else 0.0), 1)
        assert float(f["slope"]) == pytest.approx(b, abs=2e-6) and float(f["intercept"]) == pytest.approx(a, abs=2e-6)
    st = tables.read_rows(out / "agitation_convention_stats.csv")
    assert {s["group"] for s in st} == {"0.2041", "0.35355"} and all(s["n"] == "3" for s in st)


def test_plot_all_tables_and_figures(work, runs):
    r, rows = runs
    out = work / "figures"
    written = plot_all(str(r), str(out))
    for name in ("reference_seeds_stats.csv", "reference_seeds_fit.csv", "reference_4000_fit.csv",
                 "table1_phi0_stats.csv", "fig2_e_vs_Pstar.png", "fig3_z_vs_Pstar.png", "fig4_phi0_e.png",
                 "fig4_phi0_zczd.png", "fig4_phi0_summary.csv"):
        assert str(out / name) in written and (out / name).stat().st_size > 0, name
    for png in [w for w in written if w.endswith(".png")]:
        img = matplotlib.image.imread(png)
        assert img.shape[0] > 400 and img.shape[1] > 800 and img.std() > 0.05, png  # drawn, not blank

    # statistics over the samples: mean and sample s.d. per level
    st = tables.read_rows(out / "reference_seeds_stats.csv")
    assert len(st) == len(rows)
    for s, row in zip(st, rows):
        e = np.array([float(row["e"]) * k for k in SCALES])
        assert s["n"] == "3" and s["branch"] == row["branch"] and s["P_star"] == row["P_star"]
        assert math.isclose(float(s["e_mean"]), e.mean(), rel_tol=1e-9)
        assert math.isclose(float(s["e_std"]), e.std(ddof=1), rel_tol=1e-8)
        # equal values: 0 but for the cancellation of the one-pass variance (kept: the tables in
        # docs/figures were made with it)
        assert float(s["zc_std"]) < 1e-6 * float(row["zc"]) + 1e-12 and float(s["zc_mean"]) == pytest.approx(float(row["zc"]), rel=1e-9)

    # the regime-II fits: e = slope log10 P* + intercept on 0.02 <= P* <= 2, loading
    load = [(float(x["P_star"]), float(x["e"])) for x in rows if x["branch"] == "load"]
    p, e = np.array(load).T
    fits = tables.read_rows(out / "reference_seeds_fit.csv")
    assert [f["sample"] for f in fits] == ["1", "2", "3", "mean_of_3"]
    for f, k in zip(fits, SCALES):
        b, a = np.polyfit(np.log10(p), e * k, 1)
        assert int(f["points"]) == len(p) == 3
        assert float(f["slope"]) == pytest.approx(b, abs=2e-6) and float(f["intercept"]) == pytest.approx(a, abs=2e-6)
    b1 = np.polyfit(np.log10(p), e, 1)[0]
    assert float(fits[3]["slope"]) == pytest.approx(b1 * np.mean(SCALES), abs=2e-6)
    assert float(fits[3]["slope_stderr"]) == pytest.approx(abs(b1) * np.std(SCALES, ddof=1), abs=2e-6)

    # the summary of each variant: first level, where e has fallen 5 %, the fit
    summ = tables.read_rows(out / "fig4_phi0_summary.csv")
    assert [s["run"] for s in summ] == ["phi0=0.3", "phi0=0.45"]
    assert float(summ[0]["e0"]) == pytest.approx(e[0], abs=5e-4)
    assert float(summ[0]["e_1"]) == pytest.approx(e[-1], abs=5e-4)
    assert float(summ[0]["slope"]) == pytest.approx(b1, abs=5e-4)
    assert summ[0]["fit_points"] == "3"


def test_a_sweep_redrawn_from_its_statistics_table(work, runs):
    r, _ = runs
    out = work / "figures"
    plot_all(str(r), str(out))
    before = (out / "fig4_phi0_summary.csv").read_text()
    gone = work / "runs_without_phi0"
    os.makedirs(gone, exist_ok=True)
    (out / "fig4_phi0_summary.csv").unlink()
    written = plot_all(str(gone), str(out))
    assert str(out / "fig4_phi0_e.png") in written
    assert (out / "fig4_phi0_summary.csv").read_text() == before


def test_command_line(work, cli_run):
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    out = work / "curves"
    r = subprocess.run([sys.executable, "-m", "wetdem.reproduction", "curves", str(out), f"small::{cli_run}",
                        f"again::{cli_run}"], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    fits = tables.read_rows(out / "regime2_fits.csv")
    assert [f["run"] for f in fits] == ["small", "again"] and fits[0]["slope"] == fits[1]["slope"]
    assert (out / "fig2_e_vs_Pstar.png").exists() and (out / "fig3_z_vs_Pstar.png").exists()
    r = subprocess.run([sys.executable, "-m", "wetdem.reproduction", "curves", str(out), "nolabel"],
                       capture_output=True, text=True, env=env)
    assert r.returncode != 0 and "LABEL::RUN_DIR" in r.stderr


def test_runs_outside_a_sweep_are_paired_by_their_folder_names(work, runs, cli_run):
    """zeta_roll_stages/VALUE,seed=K: finished runs of chained recipes, gathered like a sweep."""
    r, rows = runs
    d = r / "zeta_roll_stages"
    shift = SHIFTS[1]
    for k, sc in enumerate(SCALES, 1):
        v = d / f"aggregate_1e-05_load_1e-04,seed={k}"
        shutil.copytree(cli_run, v)
        (v / "curve.csv").write_text(tables.rows_text(
            [dict(row, e=repr(float(row["e"]) * sc + shift(k, float(row["P_star"])))) for row in rows]))
    unfinished = d / "aggregate_1e-06_load_1e-04,seed=1"  # no "finished:" in its log: left out
    shutil.copytree(cli_run, unfinished)
    (unfinished / "log.txt").write_text("stage 0: compress\n")
    out = work / "figures_stages"
    written = plot_all(str(r), str(out))
    assert str(out / "zeta_roll_stages_de.png") in written
    pr = tables.read_rows(out / "zeta_roll_stages_paired.csv")
    assert {t["arm"] for t in pr} == {"aggregate_1e-05_load_1e-04"}
    e = [t for t in pr if t["quantity"] == "e"]
    assert len(e) == len([x for x in rows if x["branch"] == "load"]) and all(t["n"] == "3" for t in e)
    for t in e:
        assert float(t["difference_mean"]) == pytest.approx(0.02, abs=1e-9)  # 0.01 k over k = 1, 2, 3
    copy = tables.read_rows(out / "zeta_roll_stages_results.csv")
    assert {(x["stages"], x["seed"]) for x in copy} == {("aggregate_1e-05_load_1e-04", str(k)) for k in (1, 2, 3)}
    before = (out / "zeta_roll_stages_paired.csv").read_text()
    (out / "zeta_roll_stages_paired.csv").unlink()
    empty = work / "runs_gone_stages"
    empty.mkdir(exist_ok=True)
    plot_all(str(empty), str(out))
    assert (out / "zeta_roll_stages_paired.csv").read_text() == before


def test_the_rolling_damping_of_a_run_is_read_from_its_run_json(work):
    from wetdem.reproduction import rolling_damping
    laws = [{"law": "hertz"}, {"law": "viscous", "zeta": 0.98, "zeta_roll": 1e-4}]
    stages = [{"protocol": "prepare_gas"}, {"protocol": "aggregate"}, {"protocol": "compress"}]
    for name, recipe, text in (
            ("one", {"contact_laws": laws, "protocol": stages}, "zeta-roll 1e-04"),
            ("own", {"contact_laws": laws, "protocol": [stages[0], dict(stages[1], contact_laws={
                "viscous": {"zeta_roll": 1e-6}}), stages[2]]}, "zeta-roll 1e-06 (aggregation), 1e-04"),
            ("pinned", {"contact_laws": laws, "protocol": [stages[0], dict(stages[1], contact_laws={}), stages[2]]},
             "zeta-roll 1e-04"),
            ("none", {"contact_laws": laws[:1], "protocol": stages}, "")):
        d = work / "damping" / name
        os.makedirs(d)
        with open(d / "run.json", "w") as f:
            json.dump(recipe, f)
        assert rolling_damping(str(d)) == text, name
    assert rolling_damping(str(work / "damping" / "missing")) == ""


def test_figs_2_and_3_take_the_first_sweep_with_the_samples_it_needs(work):
    from wetdem.reproduction import REFERENCE_SAMPLES, reference_samples
    assert [name for name, _, _ in REFERENCE_SAMPLES] == ["reference_cycle", "reference_seeds"]
    out, runs = work / "samples" / "figures", work / "samples" / "runs"
    os.makedirs(out)
    os.makedirs(runs)
    head = "group,branch,level,P_star,n,e_mean,e_std\n"

    def table(name, counts):
        with open(out / f"{name}_stats.csv", "w") as f:
            f.write(head + "".join(f"all,load,{k},{10 ** (k - 3)},{n},2.0,0.01\n" for k, n in enumerate(counts)))

    assert reference_samples(str(runs), str(out)) == (None, "")
    table("reference_seeds", (3, 3))
    rows, label = reference_samples(str(runs), str(out))
    assert [r["n"] for r in rows] == ["3", "3"] and label == "N = 1000, 3 samples (zeta-roll 1e-04)"
    table("reference_cycle", (5, 4))  # a level with four samples: not yet
    assert reference_samples(str(runs), str(out))[1] == label
    table("reference_cycle", (5, 5))
    rows, label = reference_samples(str(runs), str(out))
    assert [r["n"] for r in rows] == ["5", "5"]
    assert label == "N = 1000, 5 samples (zeta-roll 1e-06 (aggregation), 1e-04)"
    # with its run folder here, the label is read from the run's recipe
    os.makedirs(runs / "reference_cycle" / "seed=1")
    with open(runs / "reference_cycle" / "seed=1" / "run.json", "w") as f:
        json.dump({"contact_laws": [{"law": "viscous", "zeta_roll": 1e-3}], "protocol": []}, f)
    assert reference_samples(str(runs), str(out))[1] == "N = 1000, 5 samples (zeta-roll 1e-03)"
