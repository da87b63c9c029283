#!/bin/sh
# SPDX-License-Identifier: MIT
# tensegrity path (docs/path.md): a contact event, follower loads (which only
# path solves, docs/problem-format.md), solve's report recommending path
# only where path can follow it, a stop by SIGINT or SIGTERM that writes the
# points so far, and the independent verification of every state path
# reports.
#
#   sh tests/cli_path.sh [BUILD]       (run by tests/run.sh)

GROUP=cli-path
. "$(dirname "$0")/lib.sh"
need_built "$BIN" "$BUILD/check_states"

# ---------------------------------------------------------------- events
cli path problems/example1.json --to 1.2 </dev/null
expect 0 out "" "path example1 --to 1.2: exit 0"
check_grep "path example1: struts 1 and 2 touch (strut contact event)" \
    '^  strut contact  at load factor .*: struts 1 and 2 touch' "$TMP/stdout"

# -------------------------------------------------------- follower loads
sed 's/"reference": "top" }/"reference": "top", "follow": "continuous" }/' \
    problems/example3.json >"$TMP/follower.json"
cli solve "$TMP/follower.json" </dev/null
expect 2 empty "solve cannot solve a follower load" \
    "solve refuses a follower load: exit 2, no output"
cli path "$TMP/follower.json" </dev/null
expect 1 out "" "path with a follower load: ends at its fold, exit 1"
check_grep "path with a follower load: the report says how it was solved" \
    '^  load:     non-conservative (follower load): Newton on the residuals' "$TMP/stdout"
cli path "$TMP/follower.json" --json </dev/null
check_grep "path with a follower load: JSON \"conservative\": false" \
    '^  "conservative": false,$' "$TMP/stdout"

# ------------------------------------- solve's report recommends path
# only where path can follow the class change from the start
for p in problems/*.json; do
    cli solve "$p" </dev/null
    if grep -q '(tensegrity path locates it)' "$TMP/stdout"; then
        cli path "$p" </dev/null
        if [ "$rc" -le 1 ] && ! grep -q 'cannot start' "$TMP/stderr"; then
            pass "solve $p recommends path, and path follows it (observed exit $rc, expected 0 or 1)"
        else
            fail "solve $p recommends path, but path refuses it (observed exit $rc, expected 0 or 1)"
            show "$TMP/stderr"
        fi
    fi
done
cli solve problems/section2_5.json </dev/null
check_grep "solve section2_5 (no ties: the start is singular) does not recommend path" \
    'tensegrity path cannot locate it: the start state is singular' "$TMP/stdout"

# --------------------------------------------------------------- signals
# path stops on SIGINT and SIGTERM, writing the points so far, marked
# interrupted, with exit 1 as explore's interrupted run (not under valgrind,
# whose start-up outlasts the second the path is given)
if [ -n "$VG" ]; then
    skip "path stopped by SIGINT and SIGTERM" "not under valgrind (timed)"
else
    # a prism of 120 struts (scripts/path_prism.sh: the family of docs/path.md,
    # "Large structures", on the sparse path): its 2,000 points take seconds
    # (a prism of 24 ends its path in less than the second given)
    sh scripts/path_prism.sh 120 15 >"$TMP/p24.json"
    for sig in INT TERM; do
        interrupt "$sig" 1 path "$TMP/p24.json" --h-max 1e-4 --json
        {
            [ "$rc" -eq 1 ] || echo "exit status $rc, expected 1"
            grep -q '^  "status": "interrupted",$' "$TMP/int.out" || echo "the JSON does not say interrupted"
            grep -q 'interrupted: the path is written up to load factor' "$TMP/int.err" ||
                echo "stderr: $(cat "$TMP/int.err")"
            if [ "$have_python" = 1 ]; then
                python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
sys.exit(0 if len(d["points"]) >= 2 else 1)' "$TMP/int.out" || echo "not valid JSON with points"
            fi
        } >"$TMP/why"
        judge "path stopped by SIG$sig: the points so far, marked interrupted, exit 1" \
            "path stopped by SIG$sig: $(grep -c '"load_factor"' "$TMP/int.out") points written, marked interrupted, exit 1 (observed $rc, expected 1)"
    done
    [ "$have_python" = 1 ] ||
        need python3 python3 "the interrupted path's JSON read back (python3)"
fi

# ---------------------------------------- every state path reports
# passes the independent verification (tests/check_states.c)
for p in problems/*.json tests/path/*.json; do
    [ -f "$p" ] && check_states path "$p"
done

# ----------------------------------------- the floor as a constraint
# (docs/path.md, "The floor"): with solver.ground the floor holds a top that
# reaches it and the path goes on along the constrained branch; every point
# passes the verification with the floor's push (check_states), which is
# >= 0 with the top at z = 0.  Reference: SLSQP with solver.ground from the
# path's last state stays there with the same push (tests/test_path.c).
check_states path tests/path/example2_ground.json --to 1.1 --after-fold follow
cli path tests/path/example2_ground.json --to 1.1 --after-fold follow </dev/null
expect 0 out "" "Example 2 with solver.ground past its fold: the path completes (exit 0)"
check_grep "the ground event: the floor holds the top from there" \
    "the top of strut 3 reaches the floor (height .*); the floor holds it from here (solver.ground)" "$TMP/stdout"
cli path tests/path/example2_ground.json --to 1.1 --after-fold follow --json </dev/null
check_grep "the points on the floor carry its push" '"ground_force": \[0, 0, 150.63' "$TMP/stdout"

# ----------------------------------------- reactions along the path
# each point carries the base reactions from the wrench balance and each
# strut's axial force (docs/path.md); reference: solve's final state of
# Example 1, an independent run (the same equilibrium to the solvers'
# tolerances), 7.35888 N per strut = 10 N x A.z / L (Table 4.6); and render
# draws them as reaction arrows
if [ "$have_python" = 1 ]; then
    "$BIN" path problems/example1.json --json >"$TMP/p.json" 2>/dev/null
    "$BIN" solve problems/example1.json --json >"$TMP/s.json" 2>/dev/null
    python3 - "$TMP/p.json" "$TMP/s.json" >"$TMP/react.out" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["points"][-1]["reactions"]
s = json.load(open(sys.argv[2]))["steps"][-1]["reactions"]
err = max(abs(a["axial_force"] - b["axial_force"]) / abs(b["axial_force"]) for a, b in zip(p, s))
print("%s: path's final axial forces against solve's (observed relative %.3g, expected <= 1e-8; %.6g N)"
      % ("PASS" if err <= 1e-8 else "FAIL", err, p[0]["axial_force"]))
PY
    adopt "path reactions against solve" "$TMP/react.out"
    mkdir -p "$TMP/pic"
    "$BIN" render "$TMP/p.json" --out "$TMP/pic" >/dev/null 2>&1
    check_eq "render of a path result: reaction arrows in the final 3D state" \
        "$(cat "$TMP"/pic/state-*-3d.svg | grep -o 'class="reaction-arrow"' | wc -l | tr -d ' ')" 3
else
    skip "path reactions against solve" "python3 not found (apt-get install python3)"
fi

# -------------------------------------- structures of nodes and members
# (docs/path.md, "Structures of nodes and members"): path follows each
# bundled node structure followed past its folds with --after-fold follow
# (the default snaps through: class2 below), and every
# point and event it reports passes the independent nodal balance of
# tests/check_states.c (the document's nodes, strut forces, tensions and
# reactions against the problem's loads).  References of the numbers:
# tests/test_path_nodes.c.
for p in tests/nodes/*.json tests/path/nodes/*.json; do
    # Example 3 as nodes: its turning loads are followed by path for
    # thesis-format problems only (path refuses it, exit 3)
    case $p in */example3_nodes.json) continue ;; esac
    cli path "$p" --after-fold follow --json </dev/null
    expect_le1=$rc
    {
        [ "$expect_le1" -le 1 ] || echo "exit status $expect_le1, expected 0 or 1: $(head -n 2 "$TMP/stderr")"
    } >"$TMP/why"
    judge "path $p --after-fold follow: states reported" \
        "path $p --after-fold follow: states reported (observed exit $expect_le1, expected 0 or 1)"
    check_states path "$p" --after-fold follow
done
cli path tests/nodes/free_prism.json </dev/null
expect 0 out "" "path on a free-floating prism of nodes: exit 0"
check_grep "path on a structure of nodes: the report says what is located there" \
    '^  solver:   structure of nodes and members: .*slack, floor .*, strut and tie contact, fold and bifurcation, and after a fold the snap-through' \
    "$TMP/stdout"
cli path tests/nodes/class2.json </dev/null
expect 0 out "" "path class2 (a shared node: 3 constraints) snaps through at its fold and completes: exit 0"
check_grep "path class2: the fold located, and the snap-through to a minimum reported" \
    '^                 snap-through to a minimum, Pi 44.79.* -> 37.81.*, largest node displacement' \
    "$TMP/stdout"
cli path tests/nodes/free_prism.json --branch new </dev/null
expect 3 empty "is done for thesis-format problems only" \
    "path --branch new on a structure of nodes: refused, exit 3"
cli path tests/nodes/free_prism.json --json </dev/null
if [ "$have_python" = 1 ]; then
    cp "$TMP/stdout" "$TMP/np.json"
    : >"$TMP/why"
    cli solve tests/nodes/free_prism.json --json </dev/null
    python3 -c 'import json, sys
p = json.load(open(sys.argv[1]))["points"][-1]
s = json.load(open(sys.argv[2]))["steps"][-1]
dx = max(abs(a - b) for u, v in zip(p["nodes"], s["nodes"]) for a, b in zip(u, v))
df = max(abs(a["force"] - b["force"]) for a, b in zip(p["struts"], s["struts"]))
print("%.3g %.3g" % (dx, df))
sys.exit(0 if p["load_factor"] == 1 and dx <= 1e-9 * 100 and df <= 1e-9 * 10 else 1)' \
        "$TMP/np.json" "$TMP/stdout" >"$TMP/diff" 2>&1 || cp "$TMP/diff" "$TMP/why"
    judge "path free_prism --json: the last point's nodes and strut forces equal solve's last state" \
        "path free_prism --json: the last point's nodes (to 1e-9 of the 100 mm struts) and strut forces (to 1e-9 N) equal solve's last state (observed node and force differences $(cat "$TMP/diff"))"
else
    skip "path free_prism against solve" "python3 not found (apt-get install python3)"
fi

summary
