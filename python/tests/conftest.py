"""Shared set-up of the Python tests: the build tree (WETDEM_BUILD, default build/), the CLI,
and the small runs every test looks at, made once per session."""
import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("WETDEM_BUILD", ROOT / "build")).resolve()
CLI = BUILD / "bin" / "wetdem"
sys.path.insert(0, str(BUILD / "python"))

# quick.json at N = 60, a dense gas aggregated fast, P* 0.1 -> 1 -> 0.1 by sqrt(10): 5 levels.
SMALL = ["/particles/count=60", "/protocol/0/phi0=0.45", "/protocol/1/V0_over_V_star=1.0",
         "/protocol/2/P_star_min=0.1", "/protocol/2/P_star_max=1.0", "/output/plots=false"]
QUICK = ROOT / "recipes" / "quick.json"


def small_recipe():
    """SMALL as a wetdem.Recipe."""
    import wetdem
    r = wetdem.Recipe.load(str(QUICK))
    for s in SMALL:
        p, v = s.split("=", 1)
        r.set(p, float(v) if v[0].isdigit() else v == "true")
    return r


def cli(*args, check=True):
    r = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, env=_env())
    if check and r.returncode != 0:
        raise AssertionError(f"wetdem {' '.join(map(str, args))}: status {r.returncode}\n{r.stderr}")
    return r


def _env():
    env = dict(os.environ)
    env.pop("WETDEM_MODULE_PATH", None)
    return env


def physics_lines(path):
    """The lines of a CSV table without its columns of wall-clock time."""
    lines = pathlib.Path(path).read_text().splitlines()
    head = lines[0].split(",")
    keep = [k for k, h in enumerate(head) if h != "wall_s"]
    return [",".join(c for k, c in enumerate(line.split(",")) if k in keep) for line in lines]


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("wetdem")


@pytest.fixture(scope="session")
def cli_run(work):
    """The small cycle run by the CLI."""
    out = work / "cli"
    cli("run", QUICK, "--out", out, "-q", *[a for s in SMALL for a in ("--set", s)])
    return out


@pytest.fixture(scope="session")
def small_sweep(work):
    """A sweep of two short dynamics runs (mu = 0.3, 0.5), for the sweep readers."""
    recipe = json.loads(QUICK.read_text())
    recipe["particles"]["count"] = 30
    recipe["output"] = {"vtk": False, "xyz": False, "plots": False}
    recipe["protocol"] = [{"protocol": "prepare_gas", "phi0": 0.3},
                          {"protocol": "dynamics", "steps": 200, "every": 100}]
    (work / "dyn.json").write_text(json.dumps(recipe))
    (work / "sweep.json").write_text(json.dumps({"recipe": "dyn.json", "grid": {"/contact_laws/1/mu": [0.3, 0.5]},
                                                 "table": "dynamics.csv"}))
    cli("sweep", work / "sweep.json", "--out", work / "sweep", "-j", "1")
    return work / "sweep"
