# SPDX-License-Identifier: MIT
"""examples/example1.ipynb: its code cells run in the plain interpreter with
a headless backend (no Jupyter), and print the thesis' numbers."""

import json
import os
import re
import subprocess
import sys

from conftest import LIB, ROOT, close, same

RUNNER = r"""
import json, sys
import matplotlib
nb = json.load(open(sys.argv[1]))
ns = {}
for cell in nb["cells"]:
    if cell["cell_type"] == "code":
        exec(compile("".join(cell["source"]), "example1.ipynb", "exec"), ns)
import matplotlib.pyplot as plt
fig = ns["fig"]
fig.savefig(sys.argv[2], dpi=80)
print("backend", matplotlib.get_backend())
print("axes", len(fig.axes), "curves", sum(len(a.lines) for a in fig.axes))
"""


def test_notebook(tmp_path):
    png = tmp_path / "path.png"
    env = dict(os.environ, MPLBACKEND="Agg", TENSEGRITY_LIB=LIB,
               PYTHONPATH=os.path.join(ROOT, "python"))
    p = subprocess.run([sys.executable, "-c", RUNNER, os.path.join(ROOT, "examples/example1.ipynb"),
                        str(png)], cwd=os.path.join(ROOT, "examples"), env=env,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    out = p.stdout
    print(out)
    # Correa (2001) Section 4.3.2, eqs. 4.11 and 4.16, Table 4.6, printed to
    # 4 decimals (as the notebook prints them): equal to the last digit
    m = re.search(r"T1: length ([0-9.]+) mm, tension ([0-9.]+) N", out)
    same("T1 printed", m.groups(), ("46.5865", "5.7932"))
    m = re.search(r"L2: length ([0-9.]+) mm, tension ([0-9.]+) N", out)
    same("L2 printed", m.groups(), ("81.0714", "1.0714"))
    m = re.search(r"top heights \(mm\): (.*)", out)
    same("top heights printed", m.group(1).split(), ["73.5888"] * 3)
    same("status printed", re.search(r"status: (.*)", out).group(1), "converged")
    # the events: those of `tensegrity path problems/example1.json` (the
    # notebook's path is the library's; test_path_explore compares it with
    # the CLI's to 1e-12); the bifurcation of Example 1's symmetric branch
    ref = subprocess.run([os.path.join(os.path.dirname(LIB), "tensegrity"), "path",
                          "problems/example1.json", "--json"], cwd=ROOT, capture_output=True,
                         text=True)
    events = json.loads(ref.stdout)["events"]
    got = re.findall(r"event: (.+?)\s+at load factor ([0-9.]+)", out)
    same("events printed", [g[0] for g in got], [e["kind"] for e in events])
    for (kind, lf), e in zip(got, events):
        close("%s printed at" % kind, float(lf), e["load_factor"], 0, 5e-7)
    same("backend", re.search(r"backend (\S+)", out).group(1).lower(), "agg")
    m = re.search(r"axes (\d+) curves (\d+)", out)
    same("axes", m.group(1), "2")
    # one curve in the first panel, three tie tensions in the second, and a
    # dashed line in each per place of events (the three strut contacts at
    # one load factor share one)
    places = {round(e["load_factor"], 6) for e in events}
    same("curves", int(m.group(2)), 4 + 2 * len(places))
    assert png.stat().st_size > 10000, "the plot is %d bytes" % png.stat().st_size
