# SPDX-License-Identifier: MIT
"""solve: Example 1 in a fresh interpreter to the CLI's numbers; a path that
does not converge; method and steps."""

import json
import os
import subprocess
import sys

from conftest import BUILD, LIB, ROOT, cli_json, close, problem, same

# Example 1 of the thesis (problems/example1.json, Correa 2001 Section 4.3).
# The reference is `tensegrity solve problems/example1.json --json`: the same
# library (statically linked into the CLI) on the same input, so every
# number agrees to round-off; 1e-12 relative, with 1e-12 absolute for the
# coordinates and forces that are zero up to round-off (the library prints
# %.17g: lengths of 100 mm carry round-off near 1e-14).
RTOL = 1e-12
ATOL = 1e-12

FRESH = r"""
import json, sys
import tensegrity
r = tensegrity.solve(sys.argv[1])
out = {"status": r["status"], "states": [
    {"q": s["q"].tolist(), "E": s["E"].tolist(), "A": s["A"].tolist(),
     "tension": s["tie_tension"].tolist(), "load_factor": s["load_factor"], "pi": s["pi"]}
    for s in r["steps"]],
    "modules": sorted(m for m in sys.modules if m.startswith("tensegrity"))}
json.dump(out, sys.stdout)
"""


def test_example1_fresh_interpreter_matches_cli():
    env = dict(os.environ, TENSEGRITY_LIB=LIB, PYTHONPATH=os.path.join(ROOT, "python"))
    p = subprocess.run([sys.executable, "-c", FRESH, problem("problems/example1.json")],
                       cwd="/", env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout)
    ref, rc = cli_json("solve", "problems/example1.json", "--json")
    same("exit status of the CLI", rc, 0)
    same("status", got["status"], ref["status"])
    same("number of states", len(got["states"]), len(ref["steps"]))
    for i, (g, s) in enumerate(zip(got["states"], ref["steps"])):
        close("state %d load factor" % i, g["load_factor"], s["load_factor"], RTOL, ATOL)
        close("state %d q" % i, g["q"], s["q"], RTOL, ATOL)
        close("state %d A (tops)" % i, g["A"], s["A"], RTOL, ATOL)
        close("state %d E (bases)" % i, g["E"], s["E"], RTOL, ATOL)
        close("state %d tie tensions" % i, g["tension"], [t["tension"] for t in s["ties"]],
              RTOL, ATOL)
        close("state %d Pi" % i, g["pi"], s["pi"], RTOL, ATOL)


def test_example1_thesis_numbers(tsg):
    # Correa (2001) Section 4.3.2 at 10 N: T1 46.5865 mm long carrying
    # 5.7932 N (eq. 4.11), L2 81.0714 mm carrying 1.0714 N (eq. 4.16);
    # Table 4.6: every top at z = 73.5888 mm (z does not change under the
    # planar rigid motion the answer is defined up to).  The thesis prints 4
    # decimals: half a unit of the last one.
    r = tsg.solve(problem("problems/example1.json"))
    last = r["steps"][-1]
    names = [t["name"] for t in last["ties"]]
    close("T1 length (mm), Section 4.3.2", last["tie_length"][names.index("T1")], 46.5865, 0, 5e-5)
    close("T1 tension (N), eq. 4.11", last["tie_tension"][names.index("T1")], 5.7932, 0, 5e-5)
    close("L2 length (mm), Section 4.3.2", last["tie_length"][names.index("L2")], 81.0714, 0, 5e-5)
    close("L2 tension (N), eq. 4.16", last["tie_tension"][names.index("L2")], 1.0714, 0, 5e-5)
    close("top heights (mm), Table 4.6", last["A"][:, 2], [73.5888] * 3, 0, 5e-5)
    same("status", (r["status"], r["status_code"]), ("converged", "TSG_OK"))
    same("q of a state is n x 4", last["q"].shape, (3, 4))


NOCONV = {
    "source": "python/tests: Example 1 with one Newton iteration per step (as tests/cli_solve.sh)",
    "prism": {"n": 3, "strut_length": 100, "top": {"k": 0.5, "free_length": 35},
              "bottom": {"k": 0.3, "free_length": 52},
              "lateral": {"k": 1, "free_length": 80}},
    "loads": [{"strut": "all", "force": [0, 0, -10], "at": 100}],
    "steps": 4,
    "solver": {"max_iter": 1},
}


def test_not_converged_is_a_result(tsg, tmp_path):
    f = tmp_path / "noconv.json"
    f.write_text(json.dumps(NOCONV))
    ref, rc = cli_json("solve", str(f), "--json")
    same("CLI exit status (1: did not converge, result written)", rc, 1)
    r = tsg.solve(NOCONV)
    same("status", (r["status"], r["status_code"]), (ref["status"], "TSG_ENOCONV"))
    same("message", r["message"], ref["message"])
    same("states returned (the start and the failed step)", len(r["steps"]), len(ref["steps"]))
    close("what the failed step reached: q", r["steps"][-1]["q"], ref["steps"][-1]["q"],
          RTOL, ATOL)
    try:
        tsg.solve(NOCONV, raise_on_failure=True)
    except tsg.NotConvergedError as e:
        same("raise_on_failure: the status", e.status, "TSG_ENOCONV")
        same("raise_on_failure: the result travels with it", len(e.result["steps"]),
             len(ref["steps"]))
        same("raise_on_failure: the message", str(e), "<dict>: " + ref["message"])
    else:
        raise AssertionError("raise_on_failure=True did not raise")


def test_method_and_steps(tsg):
    # the CLI's --method; steps as the file's "steps" (the CLI has no flag:
    # the reference is the file with "steps": 5)
    ref, _ = cli_json("solve", "problems/example1.json", "--json", "--method", "lbfgs")
    r = tsg.solve(problem("problems/example1.json"), method="lbfgs")
    same("method", r["method"], ref["method"])
    close("lbfgs: final tops", r["steps"][-1]["A"], ref["steps"][-1]["A"], RTOL, ATOL)
    with open(problem("problems/example1.json")) as f:
        d = json.load(f)
    d["steps"] = 5
    five = tsg.solve(d)
    r = tsg.solve(problem("problems/example1.json"), steps=5)
    same("steps=5: states", len(r["steps"]), 6)
    close("steps=5: final tops as the file with steps 5", r["steps"][-1]["A"],
          five["steps"][-1]["A"], 0, 0)
    try:
        tsg.solve(problem("problems/example1.json"), method="simplex")
    except tsg.InputError as e:
        print("unknown method: %s" % e)
        assert "solver.method" in str(e) and "simplex" in str(e)
    else:
        raise AssertionError("an unknown method did not raise")
