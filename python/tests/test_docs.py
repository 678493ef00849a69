"""docs/python.md's scripts run as written, and do what they say."""
import os
import pathlib
import re
import subprocess
import sys

import matplotlib.image

from conftest import BUILD, ROOT


def run_block(work, first_line, name):
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 2
    [block] = [b for b in blocks if b.startswith(first_line)]
    script = work / f"{name}.py"
    script.write_text(block)
    out = work / name
    env = dict(os.environ, PYTHONPATH=str(BUILD / "python"))
    env.pop("WETDEM_MODULE_PATH", None)
    r = subprocess.run([sys.executable, str(script), str(out)], cwd=ROOT, capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return r, out


def test_worked_script_of_docs_python_md(work):
    r, out = run_block(work, "import logging", "worked")
    assert "refused: /contact_laws/1/mu - /contact_laws/1/mu: must be >= 0" in r.stdout
    assert len(re.findall(r"^(load|unload) +P\* = ", r.stdout, re.M)) == 5
    assert "wetdem: stage 2: compress" in r.stderr  # progress through logging
    for png in ("e_vs_Pstar.py.png", "network.py.png"):
        img = matplotlib.image.imread(out / png)
        assert img.shape[0] > 300 and img.std() > 0.05


def test_stepping_script_of_docs_python_md(work):
    r, out = run_block(work, "# PYTHONPATH=build/python /usr/bin/python3 step.py", "stepping")
    lines = r.stdout.splitlines()
    assert re.fullmatch(r"\['prepare_gas', 'aggregate'\] done at step [1-9]\d*, next: compress", lines[0]), lines[0]
    steps = [re.match(r"step (\d+) \(\+(\d+)\): (\d+) contacts, \d+ menisci apart, largest fn \S+ N; (.*)", line)
             for line in lines[1:]]
    assert len(steps) >= 2 and all(steps), lines
    assert all(m[4].startswith("compress") for m in steps[:-1]) and steps[-1][4] == "finished"
    assert all(int(m[2]) == 20000 for m in steps[:-1]) and 0 < int(steps[-1][2]) <= 20000
    assert all(int(m[3]) > 0 for m in steps)
    assert (out / "curve.csv").read_text().count("\n") == 6  # the header and 5 levels
