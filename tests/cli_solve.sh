#!/bin/sh
# SPDX-License-Identifier: MIT
# tensegrity solve (README, docs/output.md): every bundled problem against
# its reference outputs tests/cli/NAME.json and NAME.out (made by
# scripts/update_refs.sh with the same commands), the exit status against
# the JSON status, --steps, --csv PREFIX, the JSON syntax, the options that
# must not change the result (--method newton, --output all, '-' for
# standard input), --output, --stats, a path that does not converge, and
# the independent verification of every state solve reports.
#
#   sh tests/cli_solve.sh [BUILD]      (run by tests/run.sh)

GROUP=cli-solve
. "$(dirname "$0")/lib.sh"
need_built "$BIN" "$NUMDIFF" "$BUILD/check_states"

H_STEPS="step,load_factor,converged,iterations,pi,residual_max,newton3_max,stability,index,min_eigenvalue,snap_through"
H_STRUTS="step,load_factor,strut,a,b,eps,beta,Ex,Ey,Ez,Ax,Ay,Az,reaction_fx,reaction_fy,reaction_fz,reaction_mx,reaction_my,reaction_mz,axial_force"
H_TIES="step,load_factor,tie,name,end1,end2,length,free_length,tension,s0,s1,s2,s3,s4,s5"

need python3 python3 "the JSON syntax of solve --json (python3)" || :

# ------------------------------------------------- every bundled problem
for p in problems/*.json; do
    [ -f "$p" ] || continue
    name=$(basename "$p" .json)
    out=$TMP/$name.json

    # JSON and report against the reference files
    cli solve "$p" --json </dev/null
    json_rc=$rc
    cp "$TMP/stdout" "$out"
    golden "solve $p --json" "tests/cli/$name.json"
    cli solve "$p" </dev/null
    golden "solve $p" "tests/cli/$name.out"

    # the exit status agrees with the status in the JSON
    if grep -q '^  "status": "converged",$' "$out"; then want=0; else want=1; fi
    check_eq "solve $p: the exit status agrees with the JSON status" "$json_rc" "$want"

    nsteps=$(grep -c '^      "load_factor": ' "$out")
    n=$(json_count struts "$out")
    nt=$(json_count ties_count "$out")

    # --steps reports every state
    cli solve "$p" --steps </dev/null
    got=$(grep -c '^== ' "$TMP/stdout")
    check_eq "solve $p --steps: exit status and states" "$rc, $got states" "$json_rc, $nsteps states"

    # --csv PREFIX: three tables, nothing else left behind
    rm -rf "$TMP/csv"
    mkdir "$TMP/csv"
    cli solve "$p" --csv "$TMP/csv/$name" </dev/null
    {
        [ "$rc" -eq "$json_rc" ] || echo "exit status $rc, expected $json_rc"
        if [ -z "$n" ] || [ -z "$nt" ]; then
            echo "cannot read struts/ties_count from the JSON output"
        else
            csv_check "$TMP/csv/$name-steps.csv" "$H_STEPS" "$nsteps"
            csv_check "$TMP/csv/$name-struts.csv" "$H_STRUTS" "$((nsteps * n))"
            csv_check "$TMP/csv/$name-ties.csv" "$H_TIES" "$((nsteps * nt))"
        fi
        for f in "$TMP/csv"/* "$TMP/csv"/.[!.]*; do
            case $f in
            "$TMP/csv/$name-steps.csv" | "$TMP/csv/$name-struts.csv" | \
                "$TMP/csv/$name-ties.csv") ;;
            *) [ -e "$f" ] && echo "left behind: $f" ;;
            esac
        done
    } >"$TMP/why"
    judge "solve $p --csv PREFIX" \
        "solve $p --csv PREFIX: 3 tables of $nsteps steps, rows $nsteps, $((nsteps * n)), $((nsteps * nt)) as expected, nothing else"

    # the JSON parses
    [ "$have_python" = 1 ] && check_json "solve $p --json is valid JSON" "$out"
done
if [ -z "$FIRST" ]; then
    fail "no problems/*.json to run"
    summary
fi

# ------------------------------------------- options that keep the result
ref=$TMP/$(basename "$FIRST" .json).json
cli solve "$FIRST" --json --method newton </dev/null
check "--method newton gives the same JSON" cmp -s "$ref" "$TMP/stdout"
cli solve "$FIRST" --output all --json </dev/null
check "--output all gives the same JSON as no list" cmp -s "$ref" "$TMP/stdout"
cli solve - --json <"$FIRST"
check "'-' reads the problem from stdin" cmp -s "$ref" "$TMP/stdout"

# -------------------------------------------------- --output and --stats
cli solve problems/example1.json --output none </dev/null
check_grep "--output none: the report says what was not computed" \
    "Newton's third law and reactions not computed" "$TMP/stdout"
cli solve problems/example1.json --output newton3,contact --json </dev/null
check_eq "--output newton3,contact: the states that list them as computed, and those that list none" \
    "$(grep -c '"computed": \["newton3", "contact"\]' "$TMP/stdout") and $(grep -c '"computed": \[\]' "$TMP/stdout")" \
    "1 and 10"
cli solve "$FIRST" --stats </dev/null
check_grep "--stats prints the timing line" \
    '^stats: read [0-9.]* ms, solve [0-9.]* ms, verify [0-9.]* ms, write [0-9.]* ms' "$TMP/stderr"

# --------------------------------------- a path that does not converge
# exit 1, the result still written, the failure stated at the top and at
# the end
cat >"$TMP/noconv.json" <<'EOF'
{
  "source": "tests/cli_solve.sh: Example 1 with one Newton iteration per step",
  "prism": {"n": 3, "strut_length": 100, "top": {"k": 0.5, "free_length": 35},
            "bottom": {"k": 0.3, "free_length": 52}, "lateral": {"k": 1, "free_length": 80}},
  "loads": [{"strut": "all", "force": [0, 0, -10], "at": 100}],
  "steps": 4,
  "solver": {"max_iter": 1}
}
EOF
cli solve "$TMP/noconv.json" </dev/null
expect 1 out "" "a path that does not converge: exit 1, report written"
check_eq "the failed step is named at the top and at the end" \
    "$(grep -c '^NOT CONVERGED: step 1 of 4 ' "$TMP/stdout") times" "2 times"
cli solve "$TMP/noconv.json" --json </dev/null
expect 1 out "" "a path that does not converge: --json exit 1"
check_grep "a path that does not converge: JSON status \"not converged\"" \
    '^  "status": "not converged",$' "$TMP/stdout"

# ---------------------------------------- every state solve reports
# passes the independent verification, for the bundled problems and
# issue 12's cases (tests/path/)
for p in problems/*.json tests/path/*.json tests/nodes/*.json; do
    [ -f "$p" ] && check_states solve "$p"
done
# the structures of nodes and members (tests/nodes/): each solves (exit 0)
for p in tests/nodes/*.json; do
    cli solve "$p" </dev/null
    expect 0 out "" "solve $p (a structure of nodes and members): exit 0"
done
# ... and by the minimisers (docs/solver.md, "Structures of nodes and
# members"): SLSQP and Ipopt on the class-2 structure (its shared node three
# equality constraints) and on Example 1 as nodes (class 1, no constraint),
# as MMA, CCSAQ and L-BFGS are; every state they report passes the
# independent residual; MMA, CCSAQ and L-BFGS refuse the class-2 structure
# (exit 3, naming the method and the reason)
for m in slsqp ipopt mma ccsaq lbfgs; do
    cli solve tests/nodes/example1_nodes.json --method "$m" -q </dev/null
    if [ "$rc" -eq 2 ] && grep -q "not built in" "$TMP/stderr"; then
        skip "solve a structure of nodes --method $m" "built out"
        continue
    fi
    expect 0 empty "" "solve example1_nodes.json --method $m: exit 0"
    check_states solve tests/nodes/example1_nodes.json --method "$m"
    cli solve tests/nodes/class2.json --method "$m" </dev/null
    case $m in
    slsqp | ipopt)
        expect 0 out "" "solve class2.json --method $m (equality constraints): exit 0"
        check_states solve tests/nodes/class2.json --method "$m"
        ;;
    *)
        expect 3 empty "method $m takes no equality constraint, and this structure has 3" \
            "solve class2.json --method $m: refused, exit 3"
        ;;
    esac
done
# solver.tension and solver.ground on structures of nodes: the class-2
# structure in 16 steps, its tie a held at its free length from 0.0625 to
# 0.75, and Example 1 as nodes on the floor (its tops come down onto it at
# 10 N): every state passes the independent nodal balance (the held tie
# carrying minus its multiplier, the floor pushing up at the nodes it holds,
# listed among the reactions); Newton refuses them (exit 3)
sed 's/^  "steps": 4$/  "steps": 16, "solver": {"tension": true}/' tests/nodes/class2.json \
    >"$TMP/class2_tension.json"
sed 's/^  "steps": 10$/  "steps": 10, "solver": {"ground": true}/' \
    tests/nodes/example1_nodes.json >"$TMP/nodes_ground.json"
for m in slsqp ipopt; do
    cli solve "$TMP/class2_tension.json" --method "$m" --steps </dev/null
    if [ "$rc" -eq 2 ] && grep -q "not built in" "$TMP/stderr"; then
        skip "solver.tension on a structure of nodes --method $m" "built out"
        continue
    fi
    expect 0 out "" "solve class2.json with solver.tension --method $m --steps: exit 0"
    check_grep "class2.json with solver.tension --method $m: tie a held at its free length" \
        '^  a .*SLACK (held at its free length' "$TMP/stdout"
    check_states solve "$TMP/class2_tension.json" --method "$m"
    cli solve "$TMP/nodes_ground.json" --method "$m" </dev/null
    expect 0 out "" "solve example1_nodes.json with solver.ground --method $m: exit 0"
    check_eq "example1_nodes.json with solver.ground --method $m: three tops on the floor" \
        "$(grep -c '^  [246]  *floor ' "$TMP/stdout")" 3
    check_states solve "$TMP/nodes_ground.json" --method "$m"
done
cli solve "$TMP/class2_tension.json" --method newton </dev/null
expect 3 empty "solver.tension and solver.ground need a minimiser" \
    "solve a structure of nodes with solver.tension --method newton: refused, exit 3"

# the bundled structures of nodes (problems/nodes/) and the grid of
# scripts/grid.py (1104 members): each solves (exit 0), converges at every
# step and passes the independent verification (check_states)
grid=
if need python3 python3 "the grid of scripts/grid.py (python3)"; then
    python3 scripts/grid.py >"$TMP/grid.json" && grid="$TMP/grid.json"
fi
for p in problems/nodes/*.json $grid; do
    check_states solve "$p" # runs solve --json, whose exit and document stay
    expect 0 out "" "solve $p (a bundled structure of nodes): exit 0"
    check_grep "$p: converged at every step" '^  "status": "converged",$' "$TMP/stdout"
done
# closed form: the expanded octahedron with equal ties settles with its
# parallel strut pairs half a strut length apart (Skelton and de Oliveira
# 2009, Section 2.4), to 1e-9 relative, from the settled state (load factor
# 0) of the JSON; the pairs parallel to 1e-12
if need python3 python3 "the octahedron's settled state read from the JSON (python3)"; then
    cli solve problems/nodes/octahedron.json --json </dev/null
    oct=$(python3 -c 'import json, math, sys
d = json.load(open(sys.argv[1])); s = d["steps"][0]; X = s["nodes"]
sub = lambda a, b: [x - y for x, y in zip(a, b)]
dot = lambda a, b: sum(x * y for x, y in zip(a, b))
worst = par = 0
for p in range(3):
    a0, a1, b0, b1 = X[4 * p], X[4 * p + 1], X[4 * p + 2], X[4 * p + 3]
    u = sub(a1, a0); L = math.sqrt(dot(u, u)); u = [c / L for c in u]
    v = sub(b1, b0); v = [c / math.sqrt(dot(v, v)) for c in v]
    w = sub([(x + y) / 2 for x, y in zip(b0, b1)], [(x + y) / 2 for x, y in zip(a0, a1)])
    w = sub(w, [dot(w, u) * c for c in u])
    worst = max(worst, abs(math.sqrt(dot(w, w)) / (L / 2) - 1)); par = max(par, 1 - abs(dot(u, v)))
print("%d %.3g %.3g" % (s["load_factor"] == 0 and s["converged"] and worst <= 1e-9 and par <= 1e-12, worst, par))' "$TMP/stdout" 2>/dev/null)
    case $oct in
    1\ *) pass "octahedron settled: parallel struts L/2 apart (observed relative error and non-parallelism ${oct#1 }, bound 1e-9, 1e-12)" ;;
    *) fail "octahedron settled: parallel struts L/2 apart (observed '$oct', bound 1e-9 relative)" ;;
    esac
fi

# A spring tie in compression is not a tensegrity state, and the report says
# so loudly, naming the physical model (README, "Problem files"): the pinned
# prism of slack_lateral.json on springs, without solver.tension, to 14 N;
# its far ties T2, T3 and L3 push at the last state (tensions -1.98551,
# -0.586152, -3.27395, Newton's equilibrium); with solver.tension (the bundled problem,
# checked against tests/cli/slack_lateral.out above) they are held, not
# pushing.
cli solve tests/compressed_springs.json </dev/null
expect 0 out "" "spring ties in compression: solve exits 0 (every step converged)"
check_eq "the ties flagged IN COMPRESSION at the last state" \
    "$(grep -c '^  [TBL][0-9].*IN COMPRESSION' "$TMP/stdout")" 3
check_grep "the summary says the spring ties push" "spring ties IN COMPRESSION in that state" "$TMP/stdout"
check_eq "slack_lateral.json with solver.tension: no tie flagged in compression" \
    "$(grep -c 'IN COMPRESSION' tests/cli/slack_lateral.out)" 0

# ---------------------------------------- units and strut axial forces
# The file's "units" (docs/problem-format.md) name the numbers in the report,
# the JSON and the CSV headers, and change no number: Example 1 with units
# gives the JSON of Example 1 without them, run here (the golden
# tests/cli/example1.json holds to numdiff's tolerance, not to the bit, on
# another BLAS), but for its "units" line.
sed 's/^  "steps": 10,/  "steps": 10, "units": {"length": "mm", "force": "N"},/' \
    problems/example1.json >"$TMP/units.json"
cli solve "$TMP/units.json" </dev/null
expect 0 out "" "a problem with units: solve exits 0"
check_grep "the report names the units" \
    '^  units:         length mm, force N (moments and energies N mm)$' "$TMP/stdout"
cli solve "$TMP/units.json" --json </dev/null
check_grep "the JSON carries the units" '^  "units": {"length": "mm", "force": "N"},$' "$TMP/stdout"
grep -v '^  "units": ' "$TMP/stdout" >"$TMP/units-json.txt"
cli solve problems/example1.json --json </dev/null
grep -v '^  "units": ' "$TMP/stdout" >"$TMP/units-ref.txt"
check "units change no number: the JSON equals Example 1's without units but for units" \
    cmp -s "$TMP/units-json.txt" "$TMP/units-ref.txt"
# Example 1's last state: each strut's base carries 10 N up (the three 10 N
# loads, by the cyclic symmetry), and no horizontal force, so its axial force
# is 10 A.z / L = 10 x 73.588765731715128 / 100 (A.z of that state, L = 100):
# 7.3588765731715, to 1e-9 relative
ax=
if need python3 python3 "the axial forces read from the JSON (python3)"; then
ax=$(python3 -c 'import json,sys
d=json.load(open(sys.argv[1])); s=d["steps"][-1]
print(" ".join("%.15g" % r["axial_force"] for r in s["reactions"]))' "$TMP/stdout" 2>/dev/null)
for a in $ax; do
    judge_ok=$(awk -v a="$a" 'BEGIN { e = 7.3588765731715128; d = a - e; if (d < 0) d = -d; print (d <= 1e-9 * e) ? 1 : 0 }')
    if [ "$judge_ok" = 1 ]; then pass "Example 1 axial force (observed $a, expected 7.35887657317, 1e-9 relative)"
    else fail "Example 1 axial force (observed $a, expected 7.35887657317, 1e-9 relative)"; fi
done
[ -n "$ax" ] || fail "Example 1 axial forces: none read from the JSON"
fi
rm -rf "$TMP/ucsv" && mkdir "$TMP/ucsv"
cli solve "$TMP/units.json" --csv "$TMP/ucsv/u" </dev/null
check_eq "CSV struts header with units" "$(head -1 "$TMP/ucsv/u-struts.csv")" \
    "step,load_factor,strut,a [mm],b [mm],eps [rad],beta [rad],Ex [mm],Ey [mm],Ez [mm],Ax [mm],Ay [mm],Az [mm],reaction_fx [N],reaction_fy [N],reaction_fz [N],reaction_mx [N mm],reaction_my [N mm],reaction_mz [N mm],axial_force [N]"
check_eq "CSV ties header with units" "$(head -1 "$TMP/ucsv/u-ties.csv")" \
    "step,load_factor,tie,name,end1,end2,length [mm],free_length [mm],tension [N],s0,s1,s2,s3 [mm],s4 [mm],s5 [mm]"


# a snap-through (docs/solver.md "Snap-through"): the class-2 structure's
# branch ends at the fold that tensegrity path locates at 0.606460537,
# between the steps at 0.5 and 0.75; the report's line, the state's mark,
# the JSON event and the CSV column say so
cli solve problems/nodes/class2.json --steps </dev/null
check_eq "class2: solve exits 0 (every step converged)" "$rc" 0
check_grep "class2: the report's snap-through line" \
    '^  snap-through:  between load factors 0.5 and 0.75 (the branch ends near 0.6074): the branch of the state before ends between load factors 0.605469 and 0.609375' \
    "$TMP/stdout"
check_grep "class2: the status says there is one" \
    '^  status:        converged at every step, with 1 snap-through' "$TMP/stdout"
check_eq "class2: one state marked SNAP-THROUGH" "$(grep -c '^  SNAP-THROUGH:  ' "$TMP/stdout")" 1
cli solve problems/nodes/class2.json --json </dev/null
check_grep "class2: the JSON event" \
    '"snap_throughs": \[{"step": 3, "from_load_factor": 0.5, "to_load_factor": 0.75, "branch_ends": \[0.60546875, 0.609375\]' \
    "$TMP/stdout"
check_eq "class2: one JSON state with snap_through true" \
    "$(grep -c '"snap_through": true' "$TMP/stdout")" 1
cli solve problems/nodes/class2.json --csv - </dev/null
check_eq "class2: the CSV steps column snap_through (1 at step 3 only)" \
    "$(grep -E '^[0-9]+,' "$TMP/stdout" | head -5 | awk -F, '{ printf "%s", $NF }')" "00010"

summary
