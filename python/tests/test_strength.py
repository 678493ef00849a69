"""The Mohr-Coulomb fit (wetdem.strength) on synthetic critical states of a known phi and c*."""
import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import BUILD
import wetdem.strength as strength

PHI, C = 25.0, 0.4  # degrees, c a^2/F0
HEAD = ["variant", "variant_set", "seed", "P_star", "I", "max_strain", "crit_rows", "q_over_p_crit",
        "q_over_p_crit_std", "p_star_crit", "p_star_crit_std", "q_star_crit", "q_star_crit_std", "e_crit", "z_crit"]


def line_of(phi, c):
    s = math.sin(math.radians(phi))
    return 6 * s / (3 - s), c * 6 * math.cos(math.radians(phi)) / (3 - s)


def write_table(path, scatter, seeds=(1, 2, 3), rng=None):
    """A sweep's results.csv: q* = M p* + q0* with a relative scatter between samples."""
    M, q0 = line_of(PHI, C)
    rng = rng or np.random.default_rng(7)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(HEAD)
        for P in (0.1, 1.0, 10.0, 100.0):
            for s in seeds:
                p = P * (1.2 + 0.3 / (1 + P))  # the critical mean stress is above the lateral one
                q = (M * p + q0) * (1 + scatter * rng.standard_normal())
                w.writerow([f"P_star={P:g},seed={s}", f"P_star={P:g}", s, P, 0.002, 0.15, 11, q / p, 0.05, p, 0.01,
                            q, 0.05 * q, 0.7, 6.5])
    return path


def test_exact_states_give_phi_and_c(tmp_path):
    f = strength.fit(strength.read_states([write_table(tmp_path / "r.csv", 0.0)]))
    assert f["phi"] == pytest.approx(PHI, abs=1e-9)
    assert f["c"] == pytest.approx(C, abs=1e-9)
    assert [g["n"] for g in f["groups"]] == [3, 3, 3, 3]


def test_scatter_between_samples_gives_the_errors(tmp_path):
    # 10 samples per P*, scattered by 3 % and 6 %: phi and c* found within their errors as often as a
    # standard error promises, and the errors proportional to the scatter between the samples
    med = []
    for scatter in (0.03, 0.06):
        zp, zc, ce = [], [], []
        for k in range(40):
            t = write_table(tmp_path / "r.csv", scatter, seeds=range(10), rng=np.random.default_rng(k))
            f = strength.fit(strength.read_states([t]))
            zp.append(abs(f["phi"] - PHI) / f["phi_err"])
            zc.append(abs(f["c"] - C) / f["c_err"])
            ce.append(f["c_err"])
        assert np.mean(np.array(zp) < 2) >= 0.85 and np.mean(np.array(zc) < 2) >= 0.85, (zp, zc)
        med.append(np.median(ce))
    assert 1.6 < med[1] / med[0] < 2.5, med


def test_one_sample_uses_the_rows_error(tmp_path):
    g = strength.group(strength.read_states([write_table(tmp_path / "r.csv", 0.0, seeds=(1,))]))
    q = g[0]["q_star_crit"]
    assert g[0]["q_star_se"] == pytest.approx(0.05 * q / math.sqrt(11))
    assert math.isnan(g[0]["q_star_crit_sd"])


def test_cli_fit_and_table(tmp_path):
    t = write_table(tmp_path / "r.csv", 0.0)
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    r = subprocess.run([sys.executable, "-m", "wetdem.strength", "fit", str(t)], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 0, r.stderr
    assert "phi = 25.00 +- 0.00 deg" in r.stdout and "c* = c a^2/F0 = 0.4000" in r.stdout, r.stdout
    r = subprocess.run([sys.executable, "-m", "wetdem.strength", "table", "--dry", str(t), "--wet", str(t)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 6 and all(x.count("|") == 10 for x in lines), r.stdout
    M, q0 = line_of(PHI, C)
    p = 0.1 * (1.2 + 0.3 / 1.1)
    assert lines[2].startswith(f"| 0.1 | {(M * p + q0) / p:.3f} ± 0.000 | {p:.3f} ± 0.000 | {M * p + q0:.3f} ± 0.000 |")
    bad = tmp_path / "bad.csv"
    bad.write_text("P_star,q\n1,2\n")
    r = subprocess.run([sys.executable, "-m", "wetdem.strength", "fit", str(bad)], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 2 and "no column p_star_crit" in r.stderr
