# SPDX-License-Identifier: MIT
"""path and explore against the CLI's `path --json` and `explore --json`."""

from conftest import cli_json, close, problem, same

# The same library in the CLI and the binding on the same input: every number
# to 1e-12 relative (1e-12 absolute for those zero up to round-off).
RTOL = 1e-12
ATOL = 1e-12


def compare_paths(got, ref):
    same("status", got["status"], ref["status"])
    same("number of points", len(got["points"]), len(ref["points"]))
    # q has one shape in every document: n rows [a, b, eps, beta]
    n = len(ref["points"][0]["top_z"])
    same("a point's q is n x 4", got["points"][0]["q"].shape, (n, 4))
    same("the CLI's point q is n rows of 4", [len(r) for r in ref["points"][0]["q"]], [4] * n)
    for i, (g, r) in enumerate(zip(got["points"], ref["points"])):
        close("point %d load factor" % i, g["load_factor"], r["load_factor"], RTOL, ATOL)
        close("point %d q" % i, g["q"], r["q"], RTOL, ATOL)
        close("point %d tie tensions" % i, g["tie_tension"], r["tie_tension"], RTOL, ATOL)
        close("point %d top heights" % i, g["top_z"], r["top_z"], RTOL, ATOL)
    same("events", [e["kind"] for e in got["events"]], [e["kind"] for e in ref["events"]])
    for g, r in zip(got["events"], ref["events"]):
        close("%s event: load factor" % g["kind"], g["load_factor"], r["load_factor"], RTOL, ATOL)


def test_path_example1(tsg):
    # Example 1's path: a symmetric bifurcation and the strut contacts
    # (docs/path.md), as `tensegrity path problems/example1.json --json`
    ref, rc = cli_json("path", "problems/example1.json", "--json")
    got = tsg.path(problem("problems/example1.json"))
    same("status code", got["status_code"], "TSG_OK" if rc == 0 else "TSG_ENOCONV")
    compare_paths(got, ref)


def test_path_to(tsg):
    ref, _ = cli_json("path", "problems/example1.json", "--json", "--to", "0.5")
    got = tsg.path(problem("problems/example1.json"), to=0.5)
    close("the last point's load factor", got["points"][-1]["load_factor"], 0.5, 0, 1e-12)
    compare_paths(got, ref)
    try:
        tsg.path(problem("problems/example1.json"), to=-1)
    except tsg.InputError as e:
        same("to=-1: the library's message", str(e),
             "path option lambda_end: expected a number > 0, got -1")
    else:
        raise AssertionError("to=-1 did not raise")


def test_path_ended_early(tsg):
    # tests/path/cable4_snap.json snaps through to a state below the floor:
    # the path ends there (docs/path.md); a result, not an error
    ref, rc = cli_json("path", "tests/path/cable4_snap.json", "--json")
    same("CLI exit status", rc, 1)
    got = tsg.path(problem("tests/path/cable4_snap.json"))
    same("status code", got["status_code"], "TSG_ENOCONV")
    same("message", got["message"], ref["message"])
    compare_paths(got, ref)


def test_explore_seeded(tsg):
    # 200 starts, seed 7: the catalogue does not depend on the threads
    # (docs/explore.md), so 2 threads here and 1 in the CLI give the same
    args = ("explore", "problems/example1.json", "--starts", "200", "--seed", "7",
            "--threads", "1", "--no-progress", "--json")
    ref, _ = cli_json(*args)
    got = tsg.explore(problem("problems/example1.json"), starts=200, seed=7, threads=2)
    same("starts, converged", (got["starts"], got["converged"]),
         (ref["starts"], ref["converged"]))
    same("distinct equilibria", got["count"], ref["count"])
    for k, (g, r) in enumerate(zip(got["equilibria"], ref["equilibria"])):
        close("equilibrium %d Pi" % k, g["pi"], r["pi"], RTOL, ATOL)
        close("equilibrium %d q" % k, g["q"], r["q"], RTOL, ATOL)
        same("equilibrium %d stability, valid" % k, (g["stability"], g["valid"]),
             (r["stability"], r["valid"]))


def test_explore_method_and_errors(tsg):
    ref, _ = cli_json("explore", "problems/section2_5.json", "--starts", "20", "--seed", "3",
                      "--threads", "1", "--method", "lbfgs", "--no-progress", "--json")
    got = tsg.explore(problem("problems/section2_5.json"), starts=20, seed=3, threads=1,
                      method="lbfgs")
    same("method", got["method"], ref["method"])
    same("distinct equilibria", got["count"], ref["count"])
    close("every Pi", [e["pi"] for e in got["equilibria"]],
          [e["pi"] for e in ref["equilibria"]], RTOL, ATOL)
    for kw, cls in ((dict(starts=0), tsg.InputError), (dict(threads=1.5), tsg.InputError),
                    (dict(method="simplex"), tsg.InputError)):
        try:
            tsg.explore(problem("problems/section2_5.json"), **kw)
        except cls as e:
            print("%s: %s %s" % (kw, e.status, e))
        else:
            raise AssertionError("%s did not raise" % kw)
