"""run.step(n) and run.stage(): a run driven in pieces gives the CLI's bits (through a stop on
request, a close() mid-stage and a resume); between calls the state is readable and the views
current."""
import json
import os
import signal

import numpy as np
import pytest

import wetdem
from conftest import physics_lines, small_recipe


def sections(path):
    """The checkpoint's sections; its meta without the wall-clock fields (the time written, and the
    tables' sizes, which count the wall_s column's digits)."""
    s = dict(wetdem._wetdem._checkpoint_sections(str(path)))
    meta = json.loads(s.pop("meta"))
    for key in ("written", "tables"):
        meta.pop(key)
    return meta, s


def pair_forces_are_current(run):
    """The store's pair forces sum to the grains' net forces (+F on j, -F on i): they are those of
    the last step, whichever step the call stopped at."""
    g, c = run.grains(), run.contacts()
    assert g.step == c.step == run.steps
    act = c.active()
    assert act.any()
    f = np.zeros((len(g), 3))
    F = np.stack([c.fx, c.fy, c.fz], axis=1)[act]
    np.add.at(f, c.j[act], F)
    np.add.at(f, c.i[act], -F)
    fg = np.stack([g.fx, g.fy, g.fz], axis=1)
    assert np.allclose(f, fg, rtol=1e-9, atol=1e-9 * np.abs(fg).max())
    return g


def test_stepping_and_stages_give_the_cli_run_bit_for_bit(work, cli_run):
    out = work / "stepped"
    seen = {"rows": [], "stopped": False}

    def cb(table, row):
        seen["rows"].append((table, run.steps))
        if table == "curve.csv" and not seen["stopped"]:
            seen["stopped"] = True
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C within a step() call

    run = wetdem.Run(small_recipe(), out=str(out), callback=cb)
    assert run.stages == ["prepare_gas", "aggregate", "compress"]
    assert (run.stage_index, run.protocol, run.steps, run.done, run.progress) == (0, "prepare_gas", 0, False, None)
    assert run.stage() is False
    assert (run.stage_index, run.protocol, run.progress) == (1, "aggregate", None), "the next call starts it"
    assert run.steps == 0 and run.grains().sx.size == 60

    # step(997) through the aggregation into the compression, until the Ctrl-C at its first level
    old = signal.getsignal(signal.SIGINT)
    views, calls = [], 0
    with pytest.raises(KeyboardInterrupt, match="resume"):
        while True:
            before = run.steps
            assert run.step(997) == 997 and run.steps == before + 997
            assert run.protocol in ("aggregate", "compress")
            if calls % 7 == 0:
                views.append(pair_forces_are_current(run))
            calls += 1
    assert signal.getsignal(signal.SIGINT) is old
    assert calls > 3 and run.protocol == "compress" and seen["stopped"]
    assert run.progress["status"].startswith("compress")
    with pytest.raises(wetdem.StaleViewError):
        views[0].sx

    # the same Run goes on after the KeyboardInterrupt; then close() between two checks
    for _ in range(3):
        assert run.step(997) == 997
        pair_forces_are_current(run)
    at_close, rows = run.steps, len(seen["rows"])
    run.close()

    run = wetdem.Run.resume(str(out), callback=cb)
    assert (run.steps, run.protocol, run.stage_index) == (at_close, "compress", 2), "from close()'s checkpoint"
    assert run.stage() is True
    assert (run.done, run.protocol, run.stage_index, run.progress) == (True, None, 3, None)
    assert run.step(5) == 0 and run.run() is True
    run.close()

    curve = [s for t, s in seen["rows"] if t == "curve.csv"]
    assert len(curve) == 5 and rows < len(seen["rows"])
    for table in ("curve.csv", "aggregation.csv"):
        assert physics_lines(out / table) == physics_lines(cli_run / table), table
    states = sorted(os.listdir(cli_run / "states"))
    assert states == sorted(os.listdir(out / "states"))
    for f in states:
        assert (out / "states" / f).read_bytes() == (cli_run / "states" / f).read_bytes(), f
    (meta, got), (meta_cli, want) = sections(out / "checkpoint.bin"), sections(cli_run / "checkpoint.bin")
    assert meta == meta_cli
    assert sorted(got) == sorted(want) and len(got) > 20
    for name in want:
        assert got[name] == want[name], name
    assert (out / "log.txt").read_text().count("finished:") == 1


def test_step_counts_state_and_refusals_between_calls(work):
    r = small_recipe()
    r.set("/protocol", [{"protocol": "prepare_gas", "phi0": 0.3}, {"protocol": "dynamics", "steps": 50, "every": 25}])
    rows = []

    def cb(table, row):
        for call in (lambda: run.step(1), run.stage, run.run, run.close):
            with pytest.raises(wetdem.Error, match="running"):
                call()
        rows.append(row["step"])

    run = wetdem.Run(r, out=str(work / "counted"), callback=cb)
    for n in (0, -3):
        with pytest.raises(ValueError, match="n must be >= 1"):
            run.step(n)
    assert run.step(30) == 30, "through prepare_gas (no step) into the dynamics"
    assert (run.stage_index, run.protocol, run.steps) == (1, "dynamics", 30)
    p = run.progress
    assert p["status"].startswith("dynamics: step 30,") and p["steps_left"] == 20
    assert run.step(30) == 20, "fewer only at the end of the run"
    assert (run.done, run.steps, run.stage_index, run.protocol) == (True, 50, 2, None)
    assert run.step(7) == 0 and run.stage() is True and run.run() is True
    assert rows == [0, 25, 50]  # the last by end()
    assert (work / "counted" / "log.txt").read_text().count("finished:") == 1
    run.close()
