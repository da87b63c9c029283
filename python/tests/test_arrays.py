# SPDX-License-Identifier: MIT
"""Problem.from_arrays: a structure of nodes and members from numpy arrays.
Reference: the same structure read from its node-format file
(tests/nodes/example1_nodes.json, Example 1 as nodes), solved by the library:
every state's nodes equal to 1e-12 (the same problem, built two ways)."""
import json
import os

import numpy as np
import pytest

import tensegrity

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def test_example1_from_arrays():
    d = json.load(open(os.path.join(ROOT, "tests", "nodes", "example1_nodes.json")))
    nodes = np.array(d["nodes"])
    struts = np.array([s["nodes"] for s in d["struts"]]) - 1
    ties = np.array([t["nodes"] for t in d["ties"]]) - 1
    k = np.array([t["k"] for t in d["ties"]])
    w0 = np.array([t["free_length"] for t in d["ties"]])
    supports = {s["node"] - 1: "".join(s["fix"]) for s in d["supports"]}
    loads = np.zeros_like(nodes)
    for l in d["loads"]:
        loads[l["node"] - 1] = l["force"]
    a = tensegrity.Problem.from_arrays(nodes, struts, ties, k=k, free_length=w0,
                                       supports=supports, loads=loads, steps=d["steps"])
    b = tensegrity.Problem.from_file(os.path.join(ROOT, "tests", "nodes", "example1_nodes.json"))
    ra, rb = a.solve(), b.solve()
    assert ra["status"] == rb["status"] == "converged"
    worst = max(np.max(np.abs(np.asarray(sa["nodes"]) - np.asarray(sb["nodes"])))
                for sa, sb in zip(ra["steps"], rb["steps"]))
    print("PASS-value: nodes from arrays against the file, observed %.3g, expected <= 1e-12"
          % worst)
    assert worst <= 1e-12
    a.close(), b.close()


def test_from_arrays_bad_index():
    """A node index out of range: the library's message names the field."""
    with pytest.raises(tensegrity.InputError) as e:
        tensegrity.Problem.from_arrays([[0, 0, 0], [0, 0, 1]], [[0, 5]], [], k=1,
                                       free_length=1)
    assert "struts[0].nodes[1]" in str(e.value)
