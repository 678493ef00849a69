"""The bindings: recipes validated as the CLI validates them, a run from Python equal to the
CLI's bit for bit (through a Ctrl-C and a resume), views without copy that go stale safely."""
import logging
import math
import os
import signal

import numpy as np
import pytest

import wetdem
from conftest import QUICK, cli, physics_lines, small_recipe


@pytest.mark.parametrize("pointer,value", [("/contact_laws/1/mu", -0.3), ("/particles/colour", 1),
                                           ("/protocol/2/P_star_max", "high"), ("/time_step/fraction", 0)])
def test_recipe_errors_carry_the_pointer_and_the_cli_message(pointer, value):
    r = wetdem.Recipe.load(str(QUICK))
    with pytest.raises(wetdem.RecipeError) as e:
        r.set(pointer, value)
    assert e.value.pointer == pointer
    assert isinstance(e.value, ValueError)
    assert r.overrides == [], "a refused value is not kept"
    import json
    c = cli("check", QUICK, "--set", f"{pointer}={json.dumps(value)}", check=False)
    assert c.returncode == 2
    assert c.stderr.strip() == f"wetdem: error in recipe: {e.value}"


def test_recipe_resolved_and_from_dict():
    r = small_recipe()
    res = r.resolved
    assert res["particles"]["count"] == 60
    assert res["protocol"][2]["P_star_max"] == 1.0
    assert res["neighbour"]["skin_over_a"] == 0.2  # defaults filled in
    d = wetdem.Recipe.from_dict(res, base_dir=str(QUICK.parent))
    assert d.resolved == res
    with pytest.raises(wetdem.RecipeError) as e:
        wetdem.Recipe.from_dict({**res, "colour": 3})
    assert e.value.pointer == "/colour"
    with pytest.raises(wetdem.RecipeError) as e:
        r.set("particles/count", 10)
    assert "JSON pointer" in str(e.value)


def test_bad_run_options(work):
    r = small_recipe()
    with pytest.raises(wetdem.RecipeError, match="threads"):
        wetdem.Run(r, out=str(work / "t0"), threads=0)
    full = work / "full"
    full.mkdir()
    (full / "mine.txt").write_text("keep")
    with pytest.raises(wetdem.RecipeError, match="not empty"):
        wetdem.Run(r, out=str(full))
    assert (full / "mine.txt").read_text() == "keep"


def test_modules_list_the_laws_with_their_parameters():
    mods = {(m["kind"], m["name"]): m for m in wetdem.modules()}
    hertz = mods[("contact_law", "hertz")]
    params = {p["name"]: p for p in hertz["params"]}
    assert params["E"] == {"name": "E", "type": "real", "unit": "Pa", "default": 7e10, "required": False,
                           "min": 0.0, "max": math.inf, "min_exclusive": True,
                           "description": "Young's modulus of the grains (glass: 70 GPa)"}
    assert (params["nu"]["min"], params["nu"]["max"], params["nu"]["min_exclusive"]) == (-1.0, 0.5, True)
    assert ("protocol", "compress") in mods and ("integrator", "velocity_verlet") in mods
    listed = cli("modules").stdout
    for kind, name in mods:
        assert f"{kind} {name} " in listed


@pytest.fixture(scope="module")
def py_run(work):
    """The small cycle from Python: stopped by a SIGINT at its first level (a checkpoint, then
    KeyboardInterrupt), resumed, with a callback that checks the views at every row."""
    out = work / "py"
    seen = {"rows": [], "stale": [], "checks": []}

    def check_state(run, row):
        g, c = run.grains(), run.contacts()
        n = len(g)
        # zero copy: the arrays are the kernel's, read-only, and keep the view alive
        for view, names in ((g, ("sx", "vx", "radius", "id")), (c, ("i", "fn"))):
            for name in names:
                a = getattr(view, name)
                assert a.__array_interface__["data"][0] == view._address(name)
                assert not a.flags.writeable and not a.flags.owndata
                assert a.base is view
        with pytest.raises(ValueError):
            g.sx[0] = 1.0
        # the views against the row: void ratio e = V/V_s - 1, zc = 2 N_c / N
        L = run.L
        assert row["L1"] == L[0] and row["L2"] == L[1] and row["L3"] == L[2]
        vs = (4.0 / 3.0) * math.pi * np.sum(g.radius ** 3)
        assert math.isclose(L[0] * L[1] * L[2] / vs - 1.0, row["e"], rel_tol=1e-12)
        assert math.isclose(2.0 * np.count_nonzero(c.touching()) / n, row["zc"], rel_tol=1e-12)
        assert math.isclose(2.0 * np.count_nonzero(c.meniscus()) / n, row["zd"], rel_tol=1e-12, abs_tol=1e-15)
        # the pair forces sum to the grains' forces: +F on j, -F on i
        act = c.active()
        f = np.zeros((n, 3))
        F = np.stack([c.fx, c.fy, c.fz], axis=1)[act]
        np.add.at(f, c.j[act], F)
        np.add.at(f, c.i[act], -F)
        fg = np.stack([g.fx, g.fy, g.fz], axis=1)
        assert np.allclose(f, fg, rtol=1e-9, atol=1e-9 * np.abs(fg).max())
        # normal + tangential decomposition
        nrm, ft = c.normal()[act], c.tangential()[act]
        assert np.allclose(np.einsum("ij,ij->i", ft, nrm), 0, atol=1e-9 * np.abs(F).max())
        # wrapped real positions
        x = g.positions()
        assert np.all((x >= 0) & (x < np.array(L)))
        assert np.allclose(x[:, 0], np.mod(g.sx, 1.0) * L[0], rtol=0, atol=1e-12 * L[0])
        seen["checks"].append((row["branch"], row["level"], run.steps, x, g.id.copy()))
        return g

    def callback_for(run):
        def cb(table, row):
            seen["rows"].append((table, row))
            if table != "curve.csv":
                return
            seen["stale"].append(check_state(run, row))
            if len(seen["rows"]) and not seen.get("stopped"):
                seen["stopped"] = True
                os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C: checkpoint, then a stop
        return cb

    run = wetdem.Run(small_recipe(), out=str(out), threads=1)
    run.callback = callback_for(run)
    old = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt, match="resume"):
        run.run()
    assert signal.getsignal(signal.SIGINT) is old, "Python's handler is back after run()"
    stopped_rows = len([r for r in seen["rows"] if r[0] == "curve.csv"])
    with pytest.raises(wetdem.FolderInUse):
        wetdem.Run.resume(str(out))  # one writer per folder, in this process too
    run.close()
    with pytest.raises(wetdem.Error, match="closed"):
        run.steps
    run = wetdem.Run.resume(str(out), threads=1)
    run.callback = callback_for(run)
    assert run.run() is True
    seen["stopped_rows"] = stopped_rows
    seen["run"] = run
    return out, seen


def test_python_run_equals_the_cli_run(cli_run, py_run):
    out, seen = py_run
    assert 1 <= seen["stopped_rows"] < 5, "stopped mid-cycle"
    for table in ("curve.csv", "aggregation.csv"):
        assert physics_lines(out / table) == physics_lines(cli_run / table), table
    states = sorted(os.listdir(cli_run / "states"))
    assert states == sorted(os.listdir(out / "states")) and len(states) > 10
    for f in states:
        assert (out / "states" / f).read_bytes() == (cli_run / "states" / f).read_bytes(), f
    import json
    a, b = (json.loads((d / "run.json").read_text()) for d in (out, cli_run))
    assert a.pop("wetdem")["command"].startswith("python3")
    b.pop("wetdem")
    assert a == b


def _cell(c):
    for kind in (int, float):
        try:
            return kind(c)
        except ValueError:
            pass
    return c


def test_callback_rows_are_the_table_rows(py_run):
    out, seen = py_run
    rows = [r for t, r in seen["rows"] if t == "curve.csv"]
    lines = (out / "curve.csv").read_text().splitlines()
    head = lines[0].split(",")
    expected = [dict(zip(head, map(_cell, line.split(",")))) for line in lines[1:]]
    # the stop comes after the first level's checkpoint: the resumed run goes on from the second
    assert len(rows) == len(expected) == 5
    for got, want in zip(rows, expected):
        assert list(got) == head
        assert {k: v for k, v in got.items() if k != "wall_s"} == {k: v for k, v in want.items() if k != "wall_s"}
    assert {t for t, _ in seen["rows"]} >= {"curve.csv", "aggregation.csv"}


def test_views_go_stale_with_a_clear_error(py_run):
    out, seen = py_run
    old = seen["stale"][0]
    with pytest.raises(wetdem.StaleViewError, match=r"stale: the run has moved on .*run\.grains\(\)"):
        old.sx
    with pytest.raises(wetdem.StaleViewError):
        len(old)
    g = seen["run"].grains()  # after run(): valid until the run continues
    assert len(g) == 60 and g.step == seen["run"].steps


def test_progress_and_log_through_logging(work, caplog):
    r = small_recipe()
    r.set("/protocol", [{"protocol": "prepare_gas", "phi0": 0.3}, {"protocol": "dynamics", "steps": 50, "every": 25}])
    with caplog.at_level(logging.INFO, logger="wetdem"):
        assert wetdem.Run(r, out=str(work / "logged")).run()
    msgs = [rec.getMessage() for rec in caplog.records if rec.name == "wetdem"]
    assert "stage 0: prepare_gas" in msgs and any(m.startswith("finished:") for m in msgs)
    assert "stage 0: prepare_gas" in (work / "logged" / "log.txt").read_text()


def test_an_exception_in_the_callback_stops_the_run_and_keeps_the_folder(work):
    out = work / "raising"

    def cb(table, row):
        raise LookupError(f"stop at {table} step {row['step']}")

    run = wetdem.Run(small_recipe(), out=str(out), callback=cb)
    with pytest.raises(LookupError, match="stop at aggregation.csv step 0"):
        run.run()
    assert run.grains().sx.size == 60  # the state is still there to look at
    run.close()
    with wetdem.Run.resume(str(out)) as again:  # from the checkpoint before the aggregation
        resolved = {k: v for k, v in again.resolved.items() if k != "wetdem"}
        assert again.steps == 0 and resolved == small_recipe().resolved
