#!/bin/sh
# SPDX-License-Identifier: MIT
# The reference solver (scripts/ref_prism.c, docs/benchmarks.md) against the
# library: the final states of Examples 1-3 (problems/example*.json) and of
# the prisms of scripts/bench_scale.c with n = 10 and 1,000 struts, from
# `ref_prism PROBLEM` and `tensegrity solve PROBLEM --json`, compared within
# stated tolerances; and one state the comparison must reject.  Prints one
# PASS or FAIL line per check and "# ref-prism: X passed, Y failed"; run by
# tests/run.sh.
#
#   sh tests/ref_prism.sh [BUILD]
#   VALGRIND=1      runs both programs under valgrind
#
# Tolerances.  The library stops at its default ftol = 1e-12 (relative
# residual), the reference at round-off (1e-14, or the round-off floor of the
# large prisms); through the Hessians of these states that leaves the two
# within about 5e-11 mm on the examples' tie lengths and heights and 5e-10 mm
# on the heights of the 1,000-strut prism (measured when this test was
# written), so lengths are compared to 1e-10 times the strut length (1e-8 mm
# here) and angles to 1e-10 rad.  Another equilibrium differs by millimetres.

GROUP=ref-prism
. "$(dirname "$0")/lib.sh"
REF=$BUILD/ref_prism
need_built "$REF" "$BIN"
need python3 python3 "the reference solver against the library (python3 compares)" ||
    summary

# compare LABEL REF_JSON LIB_JSON RESIDUAL_BOUND [differ]: the checks of one
# state, PASS/FAIL lines on stdout; with "differ", the one check that the
# two states are not the same equilibrium.
compare() {
    python3 - "$@" <<'EOF'
import json, math, sys

label, ref_file, lib_file, res_bound = sys.argv[1:5]
differ = len(sys.argv) > 5
res_bound = float(res_bound)
ref = json.load(open(ref_file))
lib = json.load(open(lib_file))
final = lib["steps"][-1]
n = ref["n"]
Ls = max(math.dist(e, a) for e, a in zip(ref["E"], ref["A"]))
TOL = 1e-10          # times the strut length, or rad
free = len(lib["gauge"]) > 0   # the library holds a gauge where the bases are free

def check(ok, what, obs, exp):
    print("%s: %s: %s (observed %.3g, %s)" % ("PASS" if ok else "FAIL", label, what, obs, exp))

def planar_fit(P, R):
    """Best planar rigid motion taking the points P onto R (least squares):
    returns P moved."""
    cx = sum(p[0] for p in P) / len(P); cy = sum(p[1] for p in P) / len(P)
    rx = sum(r[0] for r in R) / len(R); ry = sum(r[1] for r in R) / len(R)
    sxx = sum((p[0] - cx) * (r[0] - rx) + (p[1] - cy) * (r[1] - ry) for p, r in zip(P, R))
    sxy = sum((p[0] - cx) * (r[1] - ry) - (p[1] - cy) * (r[0] - rx) for p, r in zip(P, R))
    th = math.atan2(sxy, sxx); c, s = math.cos(th), math.sin(th)
    return [[rx + c * (p[0] - cx) - s * (p[1] - cy), ry + s * (p[0] - cx) + c * (p[1] - cy), p[2]]
            for p in P]

pts_ref = ref["E"] + ref["A"]
pts_lib = final["E"] + final["A"]
if free:
    pts_ref = planar_fit(pts_ref, pts_lib)
dpts = max(abs(x - y) for p, r in zip(pts_ref, pts_lib) for x, y in zip(p, r))

if differ:
    # a state on another equilibrium must be told apart
    check(dpts > 1.0, "a state on another equilibrium is rejected: largest point difference (mm)",
          dpts, "expected > 1")
    sys.exit(0)

check(ref["converged"], "the reference converged", 1.0 * ref["converged"], "expected 1")
check(lib["status"] == "converged", "the library converged", 1.0 * (lib["status"] == "converged"),
      "expected 1")
rel = max(s["relative"] for s in ref["path"])
check(rel <= res_bound, "the reference's largest relative residual on the path", rel,
      "bound %.3g" % res_bound)
for k in ("R_B", "R_T", "H"):
    d = abs(ref["yin"][k] - lib["yin"][k]) / lib["yin"][k]
    check(d <= 1e-12, "Yin's %s (relative difference; the library's yin_tol is 1e-13)" % k, d,
          "tol 1e-12")
dw = max(abs(a["length"] - b["length"]) for a, b in zip(ref["ties"], final["ties"]))
check(len(ref["ties"]) == len(final["ties"]) == 3 * n and dw <= TOL * Ls,
      "%d tie lengths, largest difference (mm)" % (3 * n), dw, "tol %.3g" % (TOL * Ls))
dh = max(abs(a[2] - b[2]) for a, b in zip(ref["A"], final["A"]))
check(dh <= TOL * Ls, "heights of the tops, largest difference (mm)", dh, "tol %.3g" % (TOL * Ls))
check(dpts <= TOL * Ls, "bases and tops%s, largest difference (mm)" %
      (" after the best planar rigid motion (free bases)" if free else ""), dpts,
      "tol %.3g" % (TOL * Ls))
if not free:
    da = max(abs(x - y) for p, r in zip(ref["q"], final["q"]) for x, y in zip(p[2:], r[2:]))
    check(da <= TOL, "joint angles eps, beta, largest difference (rad)", da, "tol %.3g" % TOL)
EOF
}

# run_case LABEL REF_ARGS PROBLEM RESIDUAL_BOUND
run_case() {
    label=$1 args=$2 problem=$3 bound=$4
    # shellcheck disable=SC2086
    $VG "$REF" $args >"$TMP/ref.json" 2>"$TMP/ref.err"
    rc=$?
    if [ "$rc" -ne 0 ]; then
        fail "$label: ref_prism $args: exit status $rc"
        show "$TMP/ref.err"
        return
    fi
    $VG "$BIN" solve "$problem" --json --output none >"$TMP/lib.json" 2>"$TMP/lib.err" </dev/null
    rc=$?
    if [ "$rc" -ne 0 ]; then
        fail "$label: tensegrity solve $problem --json: exit status $rc"
        show "$TMP/lib.err"
        return
    fi
    compare "$label" "$TMP/ref.json" "$TMP/lib.json" "$bound" >"$TMP/cmp.out" 2>&1
    adopt "$label: the comparison" "$TMP/cmp.out"
}

# The examples and the n = 10 prism reach round-off: relative residuals of
# 1e-15 to 1e-14 (docs/benchmarks.md), bounded here by 1e-13.  At
# n = 1,000 the ring ties of this family are 100 times shorter than their
# ends' distance from the axis, and double precision leaves a residual of
# about 8e-13 even at Yin's exact state (docs/scaling.md): bound 2e-12.
run_case "Example 1" example1 problems/example1.json 1e-13
run_case "Example 2" example2 problems/example2.json 1e-13
run_case "Example 3" example3 problems/example3.json 1e-13
for n in 10 1000; do
    if "$REF" --problem-json prism "$n" >"$TMP/prism$n.json"; then
        bound=1e-13
        [ "$n" -ge 1000 ] && bound=2e-12
        run_case "prism n = $n" "prism $n" "$TMP/prism$n.json" "$bound"
    else
        fail "prism n = $n: ref_prism --problem-json failed"
    fi
done

# The comparison can fail: with the cubic predictor Example 3's turning load
# takes Newton to the equilibrium with every strut on the floor
# (scripts/ref_prism.c, predict()), which must not pass for the thesis' one.
"$REF" --predictor hermite example3 >"$TMP/ref.json" 2>/dev/null
"$BIN" solve problems/example3.json --json --output none >"$TMP/lib.json" 2>/dev/null </dev/null
compare "Example 3, cubic predictor" "$TMP/ref.json" "$TMP/lib.json" 1 differ >"$TMP/cmp.out" 2>&1
adopt "the rejection check" "$TMP/cmp.out"

summary
