#!/bin/sh
# SPDX-License-Identifier: MIT
# tensegrity explore (docs/explore.md): the table, JSON and CSV, the same
# catalogue for 1 and 2 threads (and Ipopt's on 4), the catalogue grid, a
# written start solved again, the option errors, a stop by SIGINT, SIGTERM
# or SIGHUP, the same catalogue under MPI with 1 and 2 ranks, and the
# independent verification of every state explore reports.
#
#   sh tests/cli_explore.sh [BUILD]    (run by tests/run.sh)

GROUP=cli-explore
. "$(dirname "$0")/lib.sh"
need_built "$BIN" "$BUILD/check_states"

P25=problems/section2_5.json
cli explore "$P25" --starts 500 --threads 1 </dev/null
expect 0 out "" "explore $P25: exit 0"
check_grep "explore $P25: 4 distinct equilibria (the closed form's 4, tests/test_explore.c)" \
    '^  distinct:      4 equilibria' "$TMP/stdout"
cli explore "$P25" --starts 500 --threads 1 --json </dev/null
cp "$TMP/stdout" "$TMP/explore1.json"
cli explore "$P25" --starts 500 --threads 2 --json </dev/null
check "explore --json: byte-identical for 1 and 2 threads" cmp -s "$TMP/explore1.json" "$TMP/stdout"

# Ipopt (the method of ground_strut.json) on 4 threads: its sessions are
# serialised (Debian's sequential MUMPS crashed when two ran at once, and
# printed onto stdout); the table of 1 thread, byte for byte, and nothing on
# stderr
cli explore problems/ground_strut.json --starts 300 --threads 1 </dev/null
if [ "$rc" -eq 2 ] && grep -q "not built in" "$TMP/stderr"; then
    skip "explore with Ipopt on several threads" "built out (Ipopt not found: apt-get install coinor-libipopt-dev; or NO_IPOPT=1)"
else
    cp "$TMP/stdout" "$TMP/ipopt1.out"
    cli explore problems/ground_strut.json --starts 300 --threads 4 </dev/null
    if [ "$rc" -eq 0 ] && [ -s "$TMP/stdout" ] && [ ! -s "$TMP/stderr" ] &&
        cmp -s "$TMP/ipopt1.out" "$TMP/stdout"; then
        pass "explore ground_strut.json (ipopt) on 4 threads: exit 0, the table of 1 thread, stderr empty"
    else
        fail "explore ground_strut.json (ipopt) on 4 threads: exit $rc, differs from 1 thread"
        show "$TMP/stderr"
    fi
fi

# ------------------------------------------------ JSON, grid and CSV
# --grid: the catalogue drawn as a grid, one group per equilibrium with one
# bar per strut and one line per tie (the count from the JSON catalogue)
cli explore problems/example1.json --starts 300 --seed 7 --grid "$TMP/grid.svg" --json \
    </dev/null
if need python3 python3 "the JSON syntax and the grid's groups (python3)"; then
    check_json "explore --json is valid JSON" "$TMP/explore1.json"
    n=$(json_count count "$TMP/stdout")
    got=$(python3 -c 'import sys, xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
g = ET.parse(sys.argv[1]).getroot().findall("s:g", ns)
ok = sum(len(x.findall("s:line[@class=\"strut\"]", ns)) == 3 and
         len(x.findall("s:line[@class=\"tie\"]", ns)) == 9 for x in g)
print("%d groups, %d of them with 3 struts and 9 ties" % (len(g), ok))' "$TMP/grid.svg" 2>&1)
    if [ "${n:-0}" -gt 0 ]; then
        check_eq "explore --grid: one group per equilibrium, 3 struts and 9 ties in each" \
            "$got" "$n groups, $n of them with 3 struts and 9 ties"
    else
        fail "explore --grid: the catalogue has no equilibrium (count '$n')"
    fi
fi
rm -rf "$TMP/ecsv"
mkdir "$TMP/ecsv"
cli explore problems/example1.json --starts 300 --csv "$TMP/ecsv/e1" --json </dev/null
ne1=$(json_count count "$TMP/stdout")
{
    [ "$rc" -eq 0 ] || echo "exit status $rc, expected 0"
    if [ -z "$ne1" ]; then
        echo "no count in the JSON"
    else
        csv_check "$TMP/ecsv/e1-equilibria.csv" "index,pi,verified,residual_max,residual_scale,newton3_max,stability,negative_eigenvalues,min_eigenvalue,valid,taut,min_tension,above_ground,min_top_z,strut_distance,tie_distance,touching,starts,first_start" "$ne1"
        csv_check "$TMP/ecsv/e1-struts.csv" "index,strut,a,b,eps,beta,Ax,Ay,Az,start_a,start_b,start_eps,start_beta" "$((3 * ne1))"
        csv_check "$TMP/ecsv/e1-ties.csv" "index,tie,name,length,free_length,tension" "$((9 * ne1))"
    fi
    [ "$(ls "$TMP/ecsv" | wc -l)" -eq 3 ] || echo "left behind: $(ls "$TMP/ecsv")"
} >"$TMP/why"
judge "explore --csv PREFIX" \
    "explore --csv PREFIX: 3 tables of $ne1 equilibria, rows $ne1, $((3 * ne1)), $((9 * ne1)) as expected, nothing else"

# ------------------------------------------------------- --write-start
# --write-start K FILE, then tensegrity solve FILE: converged, 0 iterations
cli explore "$P25" --starts 500 --write-start 2 "$TMP/start2.json" </dev/null
expect 0 out "" "explore --write-start 2 FILE: exit 0"
cli solve "$TMP/start2.json" --json </dev/null
{
    [ "$rc" -eq 0 ] || echo "solve of the written start: exit status $rc, expected 0"
    grep -q '^      "iterations": 0,$' "$TMP/stdout" || echo "not 0 iterations"
} >"$TMP/why"
judge "the written start solves in 0 iterations" \
    "the written start solves in 0 iterations (observed exit $rc, expected 0)"
cli explore "$P25" --starts 100 --write-start 9 "$TMP/start9.json" </dev/null
expect 2 empty "the catalogue has 4 equilibria" "explore --write-start 9: exit 2, says how many"
check "explore --write-start 9: no file left" [ ! -e "$TMP/start9.json" ]

# ------------------------------------------------------- option errors
# exit 2 and a message naming the option
for args in "--starts 0|--starts: expected a whole number" "--starts abc|--starts: expected a whole number" \
    "--threads 0|--threads: expected a whole number from 1" "--symmetry spiral|unknown symmetry 'spiral'" \
    "--eps-range 10,5|--eps-range: expected MIN < MAX" "--base-box 1,2,3|--base-box: expected" \
    "--tol -1|--tol: expected a number > 0" "--method bogus|unknown method" "--frob|unknown option '--frob'" \
    "--write-start 1|--write-start needs K and FILE" "--starts|needs a value" \
    "--base-radius 1 --base-box 0,1,0,1|cannot both be given"; do
    a=${args%%|*}
    pat=${args#*|}
    # shellcheck disable=SC2086
    cli explore "$P25" $a </dev/null
    expect 2 empty "$pat" "explore $a: exit 2, '$pat'"
done
cli explore </dev/null
expect 2 empty "no problem file given" "explore without a file: exit 2"
cli explore "$TMP/no-such.json" </dev/null
expect 2 empty "no-such.json" "explore of a missing file: exit 2"
badfile=$(sed -n 's/^\([^#][^	]*\)	3	.*/\1/p' tests/bad/expected.txt | head -n 1)
if [ -n "$badfile" ]; then
    cli explore "tests/bad/$badfile" </dev/null
    expect 3 empty "tests/bad/$badfile" "explore of a bad problem file: exit 3 as for solve"
fi
cli explore --help </dev/null
expect 0 out "" "explore --help: exit 0"
cli solve "$P25" explore </dev/null
expect 2 empty "" "explore as a second word is an unexpected argument: exit 2"

# --------------------------------------------------------------- signals
# SIGINT (Ctrl-C), SIGTERM and SIGHUP (a batch scheduler, a closed session)
# stop explore cleanly: what was found is written, said so, exit 1 (not
# under valgrind, whose start-up outlasts the second explore is given)
if [ -n "$VG" ]; then
    skip "explore stopped by SIGINT, SIGTERM and SIGHUP" "not under valgrind (timed)"
else
    for sig in INT TERM HUP; do
        interrupt "$sig" 1 explore "$P25" --starts 100000000 --threads 1
        {
            [ "$rc" -eq 1 ] || echo "exit status $rc, expected 1"
            grep -q '^  INTERRUPTED: ' "$TMP/int.out" || echo "the table does not say INTERRUPTED"
            grep -q 'interrupted: the catalogue covers the' "$TMP/int.err" || echo "stderr does not say so"
        } >"$TMP/why"
        [ -s "$TMP/why" ] && sed 's/^/stderr: /' "$TMP/int.err" >>"$TMP/why"
        judge "explore stopped by SIG$sig: the catalogue so far, exit 1" \
            "explore stopped by SIG$sig: the catalogue so far, exit 1 (observed $rc; $(grep INTERRUPTED "$TMP/int.out" | sed 's/^ *//'))"
    done
fi

# ------------------------------------------------------------------ MPI
# the same catalogue with 1 and 2 ranks as in one process (make mpi builds
# BUILD/tensegrity-mpi; make check does when mpicc and mpirun are installed)
MPIBIN=$BUILD/tensegrity-mpi
if ! need mpirun openmpi-bin "explore under MPI" ||
    ! need mpicc libopenmpi-dev "explore under MPI"; then
    :
elif [ -n "$VG" ]; then
    skip "explore under MPI" "not under valgrind"
elif [ ! -x "$MPIBIN" ]; then
    fail "$MPIBIN is not built (make mpi)"
else
    "$BIN" explore problems/example1.json --starts 600 --threads 1 --json >"$TMP/mpi0.json" 2>"$TMP/mpi.err" </dev/null
    for np in 1 2; do
        ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np $np \
            "$MPIBIN" explore problems/example1.json --starts 600 --threads 1 --json \
            >"$TMP/mpi$np.json" 2>"$TMP/mpi.err" </dev/null
        rc=$?
        if [ "$rc" -eq 0 ] && [ -s "$TMP/mpi$np.json" ] && cmp -s "$TMP/mpi0.json" "$TMP/mpi$np.json"; then
            pass "explore under MPI with $np rank(s): the single-process catalogue, byte for byte"
        else
            fail "explore under MPI with $np rank(s): exit $rc, differs from one process"
            show "$TMP/mpi.err"
        fi
    done
    # Ipopt in the MPI build (loaded with RTLD_DEEPBIND, which
    # AddressSanitizer refuses: skipped there)
    if sanitized "$MPIBIN"; then
        skip "explore --method ipopt under MPI" "not under AddressSanitizer (it refuses RTLD_DEEPBIND)"
    elif ! "$MPIBIN" --version >/dev/null 2>&1 ||
        ! "$BIN" explore problems/example2.json --starts 40 --threads 1 --method ipopt --json \
            >"$TMP/mpiip0.json" 2>/dev/null </dev/null; then
        skip "explore --method ipopt under MPI" "built out (Ipopt not found: apt-get install coinor-libipopt-dev; or NO_IPOPT=1)"
    else
        mpirun --allow-run-as-root --oversubscribe -np 2 "$MPIBIN" explore problems/example2.json \
            --starts 40 --threads 1 --method ipopt --json >"$TMP/mpiip.json" 2>"$TMP/mpi.err" </dev/null
        rc=$?
        if [ "$rc" -eq 0 ] && cmp -s "$TMP/mpiip0.json" "$TMP/mpiip.json"; then
            pass "explore --method ipopt under MPI with 2 ranks: the single-process catalogue"
        else
            fail "explore --method ipopt under MPI with 2 ranks: exit $rc, differs from one process"
            show "$TMP/mpi.err"
        fi
    fi
    # SIGUSR1 to mpirun, which forwards it to every rank: a clean stop
    ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np 2 \
        "$MPIBIN" explore "$P25" --starts 100000000 --threads 1 \
        >"$TMP/mpiint.out" 2>"$TMP/mpiint.err" </dev/null &
    ipid=$!
    sleep 3
    kill -USR1 "$ipid" 2>/dev/null
    wait "$ipid"
    rc=$?
    if [ "$rc" -eq 1 ] && grep -q '^  INTERRUPTED: ' "$TMP/mpiint.out" &&
        grep -q 'interrupted: the catalogue covers the' "$TMP/mpiint.err"; then
        pass "explore under MPI stopped by SIGUSR1: the catalogue so far, exit 1 (observed $rc; $(grep INTERRUPTED "$TMP/mpiint.out" | sed 's/^ *//'))"
    else
        fail "explore under MPI stopped by SIGUSR1: exit $rc, expected 1 and the catalogue so far"
        show "$TMP/mpiint.err"
    fi
fi

# ------------------------------------------- explore for a newcomer
# (docs/explore.md, "The starts"): the load path's end is in the catalogue
# from the near starts alone, at tensegrity solve's Pi; --valid-only keeps
# only valid entries, the others counted; the valid stable ones lead.
# Reference: Example 2's load path ends in a minimum that is a tensegrity
# (Pi 1103.20673, tests/cli/example2.out), 3 of its 57 equilibria from 300
# starts are valid (measured with tensegrity explore, seed 1).
cli explore problems/example2.json --starts 5 --seed 1 --threads 1 --no-progress </dev/null
expect 0 out "" "explore with 5 random starts and the near ones: exit 0"
pi_end=$(sed -n 's/^ *\([0-9]*\) *\([-0-9.e+]*\) .*(the load path.s end).*/\2/p' "$TMP/stdout" | head -n 1)
pi_solve=$(sed -n 's/.*total potential Pi = \([-0-9.e+]*\).*/\1/p' tests/cli/example2.out | tail -n 1)
check_eq "the load path's end is catalogued at solve's Pi (6 digits)" \
    "$(printf '%.6g' "$pi_end")" "$(printf '%.6g' "$pi_solve")"
check_grep "the report names the load path's end" "^  load path end: K = " "$TMP/stdout"
check_grep "the valid stable equilibria lead" "^  Valid stable equilibria (minima that are tensegrities): 1$" "$TMP/stdout"
cli explore problems/example2.json --starts 200 --seed 1 --threads 1 --no-progress --valid-only </dev/null
expect 0 out "" "explore --valid-only: exit 0"
check_eq "--valid-only: every row of the table valid" \
    "$(grep -c '^ *[0-9][0-9]* .*  no: ' "$TMP/stdout")" 0
check_grep "--valid-only: the entries left out are counted" "; 54 not valid left out (--valid-only)$" "$TMP/stdout"
cli explore problems/example2.json --starts 20 --near 0 --seed 1 --threads 1 --no-progress --json </dev/null
expect 0 out "" "explore --near 0: exit 0"
check_grep "--near 0: no near starts, the path's end not computed" '"near_starts": 0, "near_radius": [0-9.e-]*, "path_end_found": false' "$TMP/stdout"
cli explore problems/example1.json --starts 50 --symmetry mirror --threads 1 --no-progress </dev/null
expect 0 out "" "explore --symmetry mirror: exit 0"
check_grep "--symmetry mirror on the chiral, loaded prism: no reflection, said so" \
    "mirror, order 3, 0 reflections (the structure and loads have no mirror symmetry" "$TMP/stdout"
cli explore problems/example1.json --near -1 </dev/null
expect 2 empty "--near: expected a whole number >= 0" "explore --near -1: a usage error"

# ------------------------------------------- structures of nodes
# (docs/explore.md, "Structures of nodes"): the free-floating prism of
# tests/nodes/free_prism.json; the same JSON for 1 and 2 threads; solve's
# final state is the entry marked the load path's end, at solve's Pi; the
# node keys in each entry; --write-start K solves to entry K's Pi
FP=tests/nodes/free_prism.json
cli explore "$FP" --starts 100 --threads 1 --json </dev/null
expect 0 out "" "explore $FP: exit 0"
cp "$TMP/stdout" "$TMP/nodes1.json"
cli explore "$FP" --starts 100 --threads 2 --json </dev/null
check "explore $FP --json: byte-identical for 1 and 2 threads" cmp -s "$TMP/nodes1.json" "$TMP/stdout"
cli solve "$FP" --json </dev/null
cp "$TMP/stdout" "$TMP/nodes_solve.json"
cli explore "$FP" --starts 100 --write-start 2 "$TMP/nodes_start2.json" </dev/null
expect 0 out "" "explore $FP --write-start 2 FILE: exit 0"
cli solve "$TMP/nodes_start2.json" --json </dev/null
cp "$TMP/stdout" "$TMP/nodes_solve2.json"
if need python3 python3 "the node catalogue's keys and Pi (python3)"; then
    got=$(python3 -c 'import json, sys
c = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
t = json.load(open(sys.argv[3]))
end = [e for e in c["equilibria"] if e["path_end"]]
pi = s["steps"][-1]["pi"]
keys = all(k in e for e in c["equilibria"] for k in ("nodes", "struts", "ties", "reactions"))
forces = all("force" in x for e in c["equilibria"] for x in e["struts"])
tens = all("tension" in x for e in c["equilibria"] for x in e["ties"])
k2 = c["equilibria"][1]["pi"]; p2 = t["steps"][-1]["pi"]
print("%d end, Pi %s; keys %s; K = 2 solved again %s" % (len(end),
      abs(end[0]["pi"] - pi) <= 1e-9 * abs(pi) if end else None, keys and forces and tens,
      abs(p2 - k2) <= 1e-9 * max(1, abs(k2))))' "$TMP/nodes1.json" "$TMP/nodes_solve.json" \
        "$TMP/nodes_solve2.json" 2>&1)
    check_eq "explore $FP: one entry is solve's end, at its Pi (1e-9); nodes, strut forces, tensions, reactions in every entry; --write-start 2 solves to entry 2's Pi (1e-9)" \
        "$got" "1 end, Pi True; keys True; K = 2 solved again True"
fi
cli explore "$FP" --starts 100 --symmetry mirror --threads 1 </dev/null
expect 0 out "" "explore $FP --symmetry mirror: exit 0"
check_grep "--symmetry mirror on the free prism: its 3 turns by a third, each also mirrored" \
    "mirror, order 6: 3 relabellings of the nodes (members, supports and loads onto their like), each also mirrored" "$TMP/stdout"
cli explore "$FP" --directions cube </dev/null
expect 2 empty "--directions: unknown draw 'cube'" "explore --directions cube: a usage error"

# ------------------------------------- every state explore reports
# passes the independent verification (tests/check_states.c), with 20
# seeded starts on one thread
for p in problems/*.json tests/path/*.json tests/nodes/*.json; do
    [ -f "$p" ] && check_states explore "$p" --starts 20 --seed 1 --threads 1
done
# ... and for Example 3 as nodes (turning forces) that is every entry, not
# none: the loads solved are the loads verified (docs/explore.md)
cli explore tests/nodes/example3_nodes.json --starts 20 --seed 1 --threads 1 --no-progress </dev/null
got=$(grep -c "NOT VERIFIED" "$TMP/stdout")
n=$(sed -n 's/^  distinct: *\([0-9]*\) equilibria.*/\1/p' "$TMP/stdout")
[ "$rc" -eq 0 ] && [ "$got" -eq 0 ] && [ "${n:-0}" -gt 0 ] &&
    pass "explore Example 3 as nodes, 120 starts: $n equilibria, none NOT VERIFIED (observed $got unverified, expected 0)" ||
    fail "explore Example 3 as nodes: exit $rc, $n equilibria, $got NOT VERIFIED (expected 0)"
# its --write-start writes the turning forces as the dead ones explored, so
# that solve reproduces the entry in 0 iterations at its Pi
cli explore tests/nodes/example3_nodes.json --starts 20 --seed 1 --threads 1 --no-progress \
    --write-start 1 "$TMP/e3start.json" </dev/null
pi=$(awk '$1 == "1" { print $2; exit }' "$TMP/stdout")
cli solve "$TMP/e3start.json" </dev/null
check_grep "Example 3 as nodes, --write-start 1: solve converges in 0 iterations at its Pi ($pi)" \
    "converged in 0 iterations; total potential Pi = $(printf '%.6g' "$pi")" "$TMP/stdout"

summary
