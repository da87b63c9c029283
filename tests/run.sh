#!/bin/sh
# Runs every test: the C test programs BUILD/tests/test_*, then the CLI tests
# (golden files tests/cli/, bad problem files tests/bad/, usage errors, CSV,
# JSON syntax).  Adds up the "# NAME: X passed, Y failed" lines and ends with
# the line "N passed, N failed"; exits 1 if anything failed.
#
#   sh tests/run.sh [BUILD]        (BUILD defaults to build; `make check`)
#   VALGRIND=1 sh tests/run.sh     wraps every test program and CLI run in
#                                  valgrind --error-exitcode=99 --leak-check=full -q
#
# The golden files are made by scripts/update_refs.sh with the same commands
# as here: `tensegrity solve P --json` and `tensegrity solve P`.

BUILD=${1:-build}
cd "$(dirname "$0")/.." || exit 2

BIN=$BUILD/tensegrity
NUMDIFF=$BUILD/numdiff
# Golden-file tolerances.  Numbers are compared to 1e-8 relative; the
# absolute floor 1e-9 is for quantities that are zero up to round-off and so
# may change in every digit: residuals, Newton's-third-law deviations,
# reaction components along free directions, eigenvalues near zero (rigid
# modes, singular classes), Pluecker components and coordinates that vanish.
# With the problems' units (mm, N) their round-off is 1e-12 or below.
REL=1e-8
ABS=1e-9

VG=
if [ "${VALGRIND:-0}" = 1 ]; then
    VG="valgrind --error-exitcode=99 --leak-check=full -q"
fi

TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsg-run.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
trap 'exit 2' INT TERM

total_pass=0
total_fail=0
cli_pass=0
cli_fail=0

pass() {
    echo "PASS: $*"
    cli_pass=$((cli_pass + 1))
}

fail() {
    echo "FAIL: $*"
    cli_fail=$((cli_fail + 1))
}

# PASS if the command "$@" succeeds, else FAIL; the label comes first.
check() { # LABEL COMMAND...
    label=$1
    shift
    if "$@"; then pass "$label"; else fail "$label"; fi
}

# Shows a file indented under a FAIL line (at most 20 lines).
show() {
    sed -n '1,20s/^/    /p' "$1"
}

# Runs the CLI; sets rc, leaves $TMP/stdout and $TMP/stderr.
cli() {
    $VG "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr"
    rc=$?
}

# ---------------------------------------------------------------- C tests

for t in "$BUILD"/tests/test_*; do
    if [ ! -f "$t" ] || [ ! -x "$t" ]; then
        continue
    fi
    name=$(basename "$t")
    $VG "$t" >"$TMP/test.out"
    rc=$?
    cat "$TMP/test.out"
    summary=$(grep '^# .*: [0-9][0-9]* passed, [0-9][0-9]* failed$' "$TMP/test.out" | tail -n 1)
    if [ -z "$summary" ]; then
        echo "FAIL: $name printed no summary line (exit status $rc)"
        echo "# $name: 0 passed, 1 failed"
        total_fail=$((total_fail + 1))
        continue
    fi
    p=$(echo "$summary" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\1/')
    f=$(echo "$summary" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\2/')
    want=$f
    [ "$want" -gt 255 ] && want=255
    if [ "$rc" -ne "$want" ]; then
        echo "FAIL: $name exit status $rc, but its summary counts $f failures"
        f=$((f + 1))
    fi
    total_pass=$((total_pass + p))
    total_fail=$((total_fail + f))
done

# ---------------------------------------------------------------- CLI tests

# (a) golden files: numdiff EXPECTED ACTUAL, one check each.
golden() { # LABEL REFERENCE
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
        fail "$1: exit status $rc"
        show "$TMP/stderr"
    elif [ ! -f "$2" ]; then
        fail "$1: no reference $2 (make one with scripts/update_refs.sh)"
    elif "$NUMDIFF" -r "$REL" -a "$ABS" "$2" "$TMP/stdout" >"$TMP/diff" 2>&1; then
        pass "$1 matches $2"
    else
        fail "$1 differs from $2"
        show "$TMP/diff"
    fi
}

# The number after `"KEY": ` on a line of its own in a JSON output.
json_count() { # KEY FILE
    sed -n "s/^  \"$1\": \([0-9][0-9]*\),\$/\1/p" "$2"
}

# (d) the CSV tables: header line and number of rows.
csv_check() { # FILE HEADER ROWS
    if [ ! -f "$1" ]; then
        echo "missing $1"
    elif [ "$(head -n 1 "$1")" != "$2" ]; then
        echo "$1: header is '$(head -n 1 "$1")'"
    elif [ "$(($(wc -l <"$1") - 1))" -ne "$3" ]; then
        echo "$1: $(($(wc -l <"$1") - 1)) rows, expected $3"
    fi
}

H_STEPS="step,load_factor,converged,iterations,pi,residual_max,newton3_max,stability,index,min_eigenvalue"
H_STRUTS="step,load_factor,strut,a,b,eps,beta,Ex,Ey,Ez,Ax,Ay,Az,reaction_fx,reaction_fy,reaction_fz,reaction_mx,reaction_my,reaction_mz"
H_TIES="step,load_factor,tie,name,end1,end2,length,free_length,tension,s0,s1,s2,s3,s4,s5"

if command -v python3 >/dev/null 2>&1; then
    have_python=1
else
    have_python=0
    echo "NOTE: python3 not found; the JSON syntax checks (e) are skipped"
fi

first=
if [ ! -x "$BIN" ] || [ ! -x "$NUMDIFF" ]; then
    fail "$BIN or $NUMDIFF is not built: no CLI tests run"
else
    for p in problems/*.json; do
        [ -f "$p" ] || continue
        name=$(basename "$p" .json)
        [ -n "$first" ] || first=$p
        out=$TMP/$name.json

        # (a) JSON and report against the golden files
        cli solve "$p" --json </dev/null
        json_rc=$rc
        cp "$TMP/stdout" "$out"
        golden "solve $p --json" "tests/cli/$name.json"
        cli solve "$p" </dev/null
        golden "solve $p" "tests/cli/$name.out"

        # the exit status agrees with the status in the JSON
        if grep -q '^  "status": "converged",$' "$out"; then want=0; else want=1; fi
        if [ "$json_rc" -eq "$want" ]; then
            pass "solve $p: exit status $json_rc agrees with the JSON status"
        else
            fail "solve $p: exit status $json_rc, but the JSON status wants $want"
        fi

        nsteps=$(grep -c '^      "load_factor": ' "$out")
        n=$(json_count struts "$out")
        nt=$(json_count ties_count "$out")

        # --steps reports every state
        cli solve "$p" --steps </dev/null
        got=$(grep -c '^== ' "$TMP/stdout")
        if [ "$rc" -eq "$json_rc" ] && [ "$got" -eq "$nsteps" ]; then
            pass "solve $p --steps: $got states"
        else
            fail "solve $p --steps: exit status $rc, $got states (expected $json_rc, $nsteps)"
        fi

        # (d) --csv PREFIX: three tables, nothing else left behind
        rm -rf "$TMP/csv"
        mkdir "$TMP/csv"
        cli solve "$p" --csv "$TMP/csv/$name" </dev/null
        {
            [ "$rc" -eq "$json_rc" ] || echo "exit status $rc"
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
        if [ -s "$TMP/why" ]; then
            fail "solve $p --csv PREFIX"
            show "$TMP/why"
        else
            pass "solve $p --csv PREFIX: 3 tables of $nsteps steps"
        fi

        # (e) the JSON parses
        if [ "$have_python" = 1 ]; then
            if python3 -m json.tool "$out" >/dev/null 2>"$TMP/why"; then
                pass "solve $p --json is valid JSON"
            else
                fail "solve $p --json is not valid JSON"
                show "$TMP/why"
            fi
        fi
    done
    [ -n "$first" ] || fail "no problems/*.json to run"

    # (f) every state that every command reports passes the independent
    # verification: the virtual-work residual on every free coordinate, the
    # gauge's included, recomputed from the JSON by $BUILD/check_states
    # (tests/check_states.c), for the bundled problems and issue 12's cases
    # (tests/path/); explore with 20 seeded starts on one thread
    CHECK=$BUILD/check_states
    if [ ! -x "$CHECK" ]; then
        fail "$CHECK is not built: the states are not verified"
    else
        for p in problems/*.json tests/path/*.json; do
            [ -f "$p" ] || continue
            for cmd in solve path explore; do
                set -- "$cmd" "$p" --json
                [ "$cmd" = explore ] && set -- "$@" --starts 20 --seed 1 --threads 1
                cli "$@" </dev/null
                if [ "$rc" -gt 1 ] || [ ! -s "$TMP/stdout" ]; then
                    # refused (path: no stiffness at zero load): no state
                    # reported, nothing to verify; the message must say why
                    if [ -s "$TMP/stderr" ]; then
                        pass "$cmd $p: no state reported (exit $rc, $(head -c 60 "$TMP/stderr")...)"
                    else
                        fail "$cmd $p: exit $rc with no output and no message"
                    fi
                    continue
                fi
                cp "$TMP/stdout" "$TMP/states.json"
                if $VG "$CHECK" "$p" "$TMP/states.json" >"$TMP/check" 2>&1; then
                    pass "$cmd $p: $(sed -n 's/^PASS: [^:]*: //p' "$TMP/check" | head -n 1)"
                else
                    fail "$cmd $p: a reported state fails the independent residual"
                    show "$TMP/check"
                fi
            done
        done
    fi

    # (b) bad problem files: FILE<TAB>EXITCODE<TAB>MESSAGE per line of
    # tests/bad/expected.txt (blank lines and lines starting with # skipped)
    tab=$(printf '\t')
    if [ -f tests/bad/expected.txt ]; then
        while IFS=$tab read -r file code msg; do
            case $file in '' | '#'*) continue ;; esac
            cli solve "tests/bad/$file" </dev/null
            printf 'tensegrity: %s\n' "$msg" >"$TMP/experr"
            {
                [ "$rc" = "$code" ] || echo "exit status $rc, expected $code"
                [ -s "$TMP/stdout" ] && echo "stdout is not empty"
                if ! cmp -s "$TMP/experr" "$TMP/stderr"; then
                    echo "stderr:   $(head -n 3 "$TMP/stderr")"
                    echo "expected: tensegrity: $msg"
                fi
            } >"$TMP/why"
            if [ -s "$TMP/why" ]; then
                fail "bad file tests/bad/$file"
                show "$TMP/why"
            else
                pass "bad file tests/bad/$file: exit $code and its message"
            fi
        done <tests/bad/expected.txt
    else
        fail "tests/bad/expected.txt is missing"
    fi

    # (c) usage errors and the other exit codes.  Checks that the exit status
    # is $1, stdout is empty (unless $2 is "out") and stderr matches the
    # grep pattern $3 (if given).
    expect() { # RC STDOUT PATTERN LABEL
        {
            [ "$rc" -eq "$1" ] || echo "exit status $rc, expected $1"
            if [ "$2" = out ]; then
                [ -s "$TMP/stdout" ] || echo "stdout is empty"
            else
                [ -s "$TMP/stdout" ] && echo "stdout is not empty"
            fi
            if [ -n "$3" ] && ! grep -q -- "$3" "$TMP/stderr"; then
                echo "stderr does not match '$3':"
                head -n 5 "$TMP/stderr"
            fi
        } >"$TMP/why"
        if [ -s "$TMP/why" ]; then
            fail "$4"
            show "$TMP/why"
        else
            pass "$4"
        fi
    }

    cli </dev/null
    expect 2 empty "Usage:" "no arguments: exit 2 and usage on stderr"
    cli --help </dev/null
    expect 0 out "" "--help: exit 0"
    check "--help documents the exit status" grep -q "Exit status" "$TMP/stdout"
    cli --version </dev/null
    expect 0 out "" "--version: exit 0"
    cli frobnicate </dev/null
    expect 2 empty "unknown command" "unknown command: exit 2"
    cli solve </dev/null
    expect 2 empty "no problem file" "solve without a file: exit 2"
    cli solve "$TMP/no-such-file.json" </dev/null
    expect 2 empty "^tensegrity: $TMP/no-such-file.json: " "missing problem file: exit 2"
    if [ -n "$first" ]; then
        ref=$TMP/$(basename "$first" .json).json
        cli solve "$first" --bogus </dev/null
        expect 2 empty "unknown option '--bogus'" "unknown option: exit 2"
        cli solve "$first" --csv </dev/null
        expect 2 empty "needs a value" "--csv without a value: exit 2"
        cli solve "$first" extra </dev/null
        expect 2 empty "unexpected argument" "extra argument: exit 2"
        cli solve "$first" --method bogus </dev/null
        expect 2 empty "newton" "unknown --method: exit 2, listing the known methods"
        cli solve "$first" --json --method newton </dev/null
        check "--method newton gives the same JSON" cmp -s "$ref" "$TMP/stdout"
        cli solve "$first" --output newton3,bogus </dev/null
        expect 2 empty "unknown item 'bogus'" "unknown --output item: exit 2"
        cli solve "$first" --output all --json </dev/null
        check "--output all gives the same JSON as no list" cmp -s "$ref" "$TMP/stdout"
        cli solve problems/example1.json --output none </dev/null
        check "--output none: the report says what was not computed" \
            grep -q "Newton's third law and reactions not computed" "$TMP/stdout"
        cli solve problems/example1.json --output newton3,contact --json </dev/null
        check "--output newton3,contact: only the last state lists them as computed" \
            sh -c 'grep -c "\"computed\": \[\"newton3\", \"contact\"\]" "$1" | grep -qx 1 &&
                   grep -c "\"computed\": \[\]" "$1" | grep -qx 10' sh "$TMP/stdout"
        cli solve - --json <"$first"
        check "'-' reads the problem from stdin" cmp -s "$ref" "$TMP/stdout"
        cli solve "$first" --stats </dev/null
        if grep -q '^stats: read [0-9.]* ms, solve [0-9.]* ms, verify [0-9.]* ms, write [0-9.]* ms' \
            "$TMP/stderr"; then
            pass "--stats prints the timing line"
        else
            fail "--stats: no timing line on stderr"
            show "$TMP/stderr"
        fi
        cli solve "$first" --csv "$TMP/no-such-dir/x" </dev/null
        expect 2 empty "cannot write" "--csv into a missing directory: exit 2, no output"
        # a path that does not converge: exit 1, the result still written,
        # the failure stated at the top and at the end
        cat >"$TMP/noconv.json" <<'EOF'
{
  "source": "tests/run.sh: Example 1 with one Newton iteration per step",
  "prism": {"n": 3, "strut_length": 100, "top": {"k": 0.5, "free_length": 35},
            "bottom": {"k": 0.3, "free_length": 52}, "lateral": {"k": 1, "free_length": 80}},
  "loads": [{"strut": "all", "force": [0, 0, -10], "at": 100}],
  "steps": 4,
  "solver": {"max_iter": 1}
}
EOF
        cli solve "$TMP/noconv.json" </dev/null
        expect 1 out "" "a path that does not converge: exit 1, report written"
        got=$(grep -c '^NOT CONVERGED: step 1 of 4 ' "$TMP/stdout")
        check "the failed step is named at the top and at the end ($got times)" \
            [ "$got" -eq 2 ]
        cli solve "$TMP/noconv.json" --json </dev/null
        expect 1 out "" "a path that does not converge: --json exit 1"
        check "a path that does not converge: JSON status \"not converged\"" \
            grep -q '^  "status": "not converged",$' "$TMP/stdout"
        if [ -w /dev/full ]; then
            $VG "$BIN" solve "$first" >/dev/full 2>"$TMP/stderr" </dev/null
            rc=$?
            : >"$TMP/stdout"
            expect 2 empty "write error" "stdout write error (/dev/full): exit 2"
        fi
        # tensegrity path (docs/path.md): contact events, and follower loads,
        # which only path solves (docs/problem-format.md)
        cli path problems/example1.json --to 1.2 </dev/null
        expect 0 out "" "path example1 --to 1.2: exit 0"
        check "path example1: struts 1 and 2 touch (strut contact event)" \
            grep -q '^  strut contact  at load factor .*: struts 1 and 2 touch' "$TMP/stdout"
        sed 's/"reference": "top" }/"reference": "top", "follow": "continuous" }/' \
            problems/example3.json >"$TMP/follower.json"
        cli solve "$TMP/follower.json" </dev/null
        expect 2 empty "solve cannot solve a follower load" \
            "solve refuses a follower load: exit 2, no output"
        cli path "$TMP/follower.json" </dev/null
        expect 1 out "" "path with a follower load: ends at its fold, exit 1"
        check "path with a follower load: the report says how it was solved" \
            grep -q '^  load:     non-conservative (follower load): Newton on the residuals' \
            "$TMP/stdout"
        cli path "$TMP/follower.json" --json </dev/null
        check "path with a follower load: JSON \"conservative\": false" \
            grep -q '^  "conservative": false,$' "$TMP/stdout"
    fi
fi

# ---------------------------------------------------------------- explore
# tensegrity explore (docs/explore.md): the table, JSON and CSV, the same
# catalogue for 1 and 2 threads, a written start solved again, the option
# errors, Ctrl-C, and the same catalogue under MPI with 1 and 2 ranks.
if [ -x "$BIN" ] && [ -f problems/section2_5.json ]; then
    P25=problems/section2_5.json
    cli explore "$P25" --starts 500 --threads 1 </dev/null
    expect 0 out "" "explore $P25: exit 0"
    check "explore $P25: 4 distinct equilibria (the closed form's 4, tests/test_explore.c)" \
        grep -q '^  distinct:      4 equilibria' "$TMP/stdout"
    cli explore "$P25" --starts 500 --threads 1 --json </dev/null
    cp "$TMP/stdout" "$TMP/explore1.json"
    cli explore "$P25" --starts 500 --threads 2 --json </dev/null
    check "explore --json: byte-identical for 1 and 2 threads" cmp -s "$TMP/explore1.json" "$TMP/stdout"
    # Ipopt (the method of ground_strut.json) on 4 threads: its sessions are
    # serialised (Debian's sequential MUMPS crashed when two ran at once,
    # and printed onto stdout); the table of 1 thread, byte for byte, and
    # nothing on stderr
    cli explore problems/ground_strut.json --starts 300 --threads 1 </dev/null
    if [ "$rc" -eq 2 ] && grep -q "not built in" "$TMP/stderr"; then
        echo "NOTE: Ipopt is built out: explore with Ipopt on several threads is skipped"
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
    if [ "$have_python" = 1 ]; then
        check "explore --json is valid JSON" python3 -m json.tool "$TMP/explore1.json" >/dev/null
    fi
    # --grid: the catalogue drawn as a grid, one group per equilibrium with one
    # bar per strut and one line per tie (the count from the JSON catalogue)
    cli explore problems/example1.json --starts 300 --seed 7 --grid "$TMP/grid.svg" --json \
        </dev/null
    if [ "$have_python" = 1 ]; then
        check "explore --grid: one group per equilibrium, 3 struts and 9 ties in each" \
            python3 -c 'import json, sys, xml.etree.ElementTree as ET
ns = {"s": "http://www.w3.org/2000/svg"}
g = ET.parse(sys.argv[1]).getroot().findall("s:g", ns)
n = json.load(open(sys.argv[2]))["count"]
ok = len(g) == n and n > 0 and all(
    len(x.findall("s:line[@class=\"strut\"]", ns)) == 3 and
    len(x.findall("s:line[@class=\"tie\"]", ns)) == 9 for x in g)
sys.exit(0 if ok else 1)' "$TMP/grid.svg" "$TMP/stdout"
    fi
    ne=$(json_count count "$TMP/explore1.json")
    rm -rf "$TMP/ecsv"
    mkdir "$TMP/ecsv"
    cli explore problems/example1.json --starts 300 --csv "$TMP/ecsv/e1" --json </dev/null
    ne1=$(json_count count "$TMP/stdout")
    {
        [ "$rc" -eq 0 ] || echo "exit status $rc"
        if [ -z "$ne1" ]; then
            echo "no count in the JSON"
        else
            csv_check "$TMP/ecsv/e1-equilibria.csv" "index,pi,verified,residual_max,residual_scale,newton3_max,stability,negative_eigenvalues,min_eigenvalue,valid,taut,min_tension,above_ground,min_top_z,strut_distance,tie_distance,touching,starts,first_start" "$ne1"
            csv_check "$TMP/ecsv/e1-struts.csv" "index,strut,a,b,eps,beta,Ax,Ay,Az,start_a,start_b,start_eps,start_beta" "$((3 * ne1))"
            csv_check "$TMP/ecsv/e1-ties.csv" "index,tie,name,length,free_length,tension" "$((9 * ne1))"
        fi
        [ "$(ls "$TMP/ecsv" | wc -l)" -eq 3 ] || echo "left behind: $(ls "$TMP/ecsv")"
    } >"$TMP/why"
    if [ -s "$TMP/why" ]; then
        fail "explore --csv PREFIX"
        show "$TMP/why"
    else
        pass "explore --csv PREFIX: 3 tables of $ne1 equilibria"
    fi
    # --write-start K FILE, then tensegrity solve FILE: converged, 0 iterations
    cli explore "$P25" --starts 500 --write-start 2 "$TMP/start2.json" </dev/null
    expect 0 out "" "explore --write-start 2 FILE: exit 0"
    cli solve "$TMP/start2.json" --json </dev/null
    {
        [ "$rc" -eq 0 ] || echo "solve of the written start: exit status $rc"
        grep -q '^      "iterations": 0,$' "$TMP/stdout" || echo "not 0 iterations"
    } >"$TMP/why"
    if [ -s "$TMP/why" ]; then
        fail "the written start solves in 0 iterations"
        show "$TMP/why"
    else
        pass "the written start solves in 0 iterations"
    fi
    cli explore "$P25" --starts 100 --write-start 9 "$TMP/start9.json" </dev/null
    expect 2 empty "the catalogue has 4 equilibria" "explore --write-start 9: exit 2, says how many"
    check "explore --write-start 9: no file left" [ ! -e "$TMP/start9.json" ]
    # option errors: exit 2 and a message naming the option
    for args in "--starts 0|--starts: expected a whole number" "--starts abc|--starts: expected a whole number" \
        "--threads 0|--threads: expected a whole number from 1" "--symmetry mirror|unknown symmetry 'mirror'" \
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
    # Ctrl-C: stops cleanly, writes what was found, says so, exit 1
    if [ -z "$VG" ]; then
        "$BIN" explore "$P25" --starts 100000000 --threads 1 >"$TMP/int.out" 2>"$TMP/int.err" </dev/null &
        ipid=$!
        sleep 1
        kill -INT "$ipid" 2>/dev/null
        wait "$ipid"
        rc=$?
        {
            [ "$rc" -eq 1 ] || echo "exit status $rc, expected 1"
            grep -q '^  INTERRUPTED: ' "$TMP/int.out" || echo "the table does not say INTERRUPTED"
            grep -q 'interrupted: the catalogue covers the' "$TMP/int.err" || echo "stderr does not say so"
        } >"$TMP/why"
        if [ -s "$TMP/why" ]; then
            fail "explore stopped by SIGINT: the catalogue so far, exit 1"
            show "$TMP/why"
        else
            pass "explore stopped by SIGINT: the catalogue so far, exit 1 ($(grep INTERRUPTED "$TMP/int.out" | sed 's/^ *//'))"
        fi
    fi
    # MPI: the same catalogue with 1 and 2 ranks as in one process
    MPIBIN=$BUILD/tensegrity-mpi
    if command -v mpicc >/dev/null 2>&1 && command -v mpirun >/dev/null 2>&1; then
        if [ -n "$VG" ]; then
            echo "NOTE: the MPI test is skipped under valgrind"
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
            if "$MPIBIN" --version >/dev/null 2>&1 && [ -z "$(nm "$MPIBIN" 2>/dev/null | grep -i __asan_init)" ] &&
                "$BIN" explore problems/example2.json --starts 40 --threads 1 --method ipopt --json \
                    >"$TMP/mpiip0.json" 2>/dev/null </dev/null; then
                mpirun --allow-run-as-root --oversubscribe -np 2 "$MPIBIN" explore problems/example2.json \
                    --starts 40 --threads 1 --method ipopt --json >"$TMP/mpiip.json" 2>"$TMP/mpi.err" </dev/null
                rc=$?
                if [ "$rc" -eq 0 ] && cmp -s "$TMP/mpiip0.json" "$TMP/mpiip.json"; then
                    pass "explore --method ipopt under MPI with 2 ranks: the single-process catalogue"
                else
                    fail "explore --method ipopt under MPI with 2 ranks: exit $rc, differs from one process"
                    show "$TMP/mpi.err"
                fi
            else
                echo "NOTE: Ipopt under MPI is not tested in this build (AddressSanitizer, or no Ipopt)"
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
                pass "explore under MPI stopped by SIGUSR1: the catalogue so far, exit 1 ($(grep INTERRUPTED "$TMP/mpiint.out" | sed 's/^ *//'))"
            else
                fail "explore under MPI stopped by SIGUSR1: exit $rc, expected 1 and the catalogue so far"
                show "$TMP/mpiint.err"
            fi
        fi
    elif [ "${CI:-}" = true ]; then
        fail "CI: mpicc or mpirun is missing, but the MPI test is mandatory in CI (.ci/run installs them)"
    else
        echo "NOTE: mpicc or mpirun not found: the MPI test of explore is skipped (apt-get install libopenmpi-dev openmpi-bin; make mpi)"
    fi
fi

# ------------------------------------------------- output: errors, all or none
# Every output of every command says a write error and exits 2: standard
# output into /dev/full, and each file through a symbolic link to /dev/full
# (a target that is not a regular file is written in place).  A command's
# files are written all or none: when one cannot be written, the others
# keep their old contents and no temporary file is left (docs/output.md).
if [ -x "$BIN" ] && [ -w /dev/full ]; then
    E1=problems/example1.json
    P25=problems/section2_5.json
    # stdout of every command and format
    for args in "solve $E1" "solve $E1 --json" "solve $E1 --steps" "path $E1" "path $E1 --json" \
        "explore $P25 --starts 50 --no-progress" "explore $P25 --starts 50 --no-progress --json" \
        "solve --help" "path --help" "explore --help"; do
        # shellcheck disable=SC2086
        $VG "$BIN" $args >/dev/full 2>"$TMP/stderr" </dev/null
        rc=$?
        : >"$TMP/stdout"
        expect 2 empty "write error on standard output" "$args >/dev/full: exit 2, says so"
    done
    "$BIN" solve "$E1" --json >"$TMP/e1.json" </dev/null
    mkdir -p "$TMP/rdir" && ln -sf /dev/full "$TMP/rdir/viewer.html"
    cli render "$TMP/e1.json" --out "$TMP/rdir" </dev/null
    expect 2 empty "cannot write $TMP/rdir/viewer.html: No space left" \
        "render --out DIR with DIR/viewer.html on /dev/full: exit 2, says which"
    check "  and no picture of that run is left" [ "$(ls "$TMP/rdir" | wc -l)" -eq 1 ]
    $VG "$BIN" render "$TMP/e1.json" --out "$TMP/rdir2" >/dev/full 2>"$TMP/stderr" </dev/null
    rc=$?
    : >"$TMP/stdout"
    expect 2 empty "write error on standard output" "render's list of files >/dev/full: exit 2"
    # each file output through a link to /dev/full
    rm -rf "$TMP/full" && mkdir "$TMP/full"
    for t in steps struts ties path events equilibria grid.svg start.json viewer.html; do
        ln -s /dev/full "$TMP/full/x-$t"
    done
    ln -s /dev/full "$TMP/full/s-steps.csv"
    ln -s /dev/full "$TMP/full/p-events.csv"
    ln -s /dev/full "$TMP/full/e-equilibria.csv"
    mkdir "$TMP/full/r" && ln -s /dev/full "$TMP/full/r/plot-ties.svg"
    for args in "solve $E1 --csv $TMP/full/s|$TMP/full/s-steps.csv" \
        "solve $E1 --render $TMP/full/r|$TMP/full/r/plot-ties.svg" \
        "path $E1 --csv $TMP/full/p|$TMP/full/p-events.csv" \
        "explore $P25 --starts 50 --no-progress --csv $TMP/full/e|$TMP/full/e-equilibria.csv" \
        "explore $P25 --starts 50 --no-progress --grid $TMP/full/x-grid.svg|$TMP/full/x-grid.svg" \
        "explore $P25 --starts 50 --no-progress --write-start 1 $TMP/full/x-start.json|$TMP/full/x-start.json"; do
        a=${args%%|*}
        f=${args#*|}
        # shellcheck disable=SC2086
        cli $a </dev/null
        expect 2 empty "cannot write $f: No space left on device" "$a (on /dev/full): exit 2, names $f"
        check "  $f is still the link to /dev/full" [ -L "$f" ]
    done
    check "no temporary file is left beside the targets" \
        sh -c '[ -z "$(find "$1" -name "*.??????")" ]' sh "$TMP/full"
    check "solve --csv: no table of the failed run is left" \
        sh -c '[ ! -e "$1/s-struts.csv" ] && [ ! -e "$1/s-ties.csv" ]' sh "$TMP/full"
    check "solve --render: no picture of the failed run is left" \
        [ "$(ls "$TMP/full/r" | wc -l)" -eq 1 ]
    # all or none: the old tables stay when one of the new cannot replace its
    # old one (a directory in its place), for every command with --csv
    for args in "solve $E1|steps struts ties|struts" "path $E1|path events|events" \
        "explore $P25 --starts 50 --no-progress|equilibria struts ties|ties"; do
        a=${args%%|*}
        rest=${args#*|}
        tables=${rest%|*}
        blocked=${rest#*|}
        rm -rf "$TMP/old" && mkdir "$TMP/old"
        for t in $tables; do
            if [ "$t" = "$blocked" ]; then mkdir "$TMP/old/o-$t.csv"; else echo old >"$TMP/old/o-$t.csv"; fi
        done
        # shellcheck disable=SC2086
        cli $a --csv "$TMP/old/o" </dev/null
        {
            [ "$rc" -eq 2 ] || echo "exit status $rc, expected 2"
            grep -q "cannot write $TMP/old/o-$blocked.csv" "$TMP/stderr" || echo "stderr: $(cat "$TMP/stderr")"
            for t in $tables; do
                [ "$t" = "$blocked" ] && continue
                [ "$(cat "$TMP/old/o-$t.csv")" = old ] || echo "o-$t.csv was replaced"
            done
            [ -z "$(find "$TMP/old" -name "*.??????")" ] || echo "left behind: $(ls "$TMP/old")"
        } >"$TMP/why"
        if [ -s "$TMP/why" ]; then
            fail "${a%% *} --csv with o-$blocked.csv blocked: all tables or none"
            show "$TMP/why"
        else
            pass "${a%% *} --csv with o-$blocked.csv blocked: exit 2, the old tables untouched, nothing left"
        fi
    done
fi

# SIGTERM and SIGHUP (a batch scheduler, a closed session) stop explore as
# SIGINT does; path stops on any of them too, writing the points so far,
# marked interrupted, with exit 1 as explore's interrupted run
if [ -x "$BIN" ] && [ -z "$VG" ]; then
    cat >"$TMP/p24.json" <<'JSON'
{"source": "tests/run.sh: Example 1 as a prism of 24 struts (scripts/bench_scale.c)",
 "prism": {"n": 24, "strut_length": 100, "top": {"k": 3.3174391631850533, "free_length": 5.275153255018053},
           "bottom": {"k": 1.9904634979110318, "free_length": 7.837370550312536},
           "lateral": {"k": 1, "free_length": 80}},
 "loads": [{"strut": "all", "force": [0, 0, -0.625], "at": 100}]}
JSON
    for sig in TERM HUP; do
        "$BIN" explore problems/section2_5.json --starts 100000000 --threads 1 >"$TMP/int.out" \
            2>"$TMP/int.err" </dev/null &
        ipid=$!
        sleep 1
        kill -$sig "$ipid" 2>/dev/null
        wait "$ipid"
        rc=$?
        if [ "$rc" -eq 1 ] && grep -q '^  INTERRUPTED: ' "$TMP/int.out" &&
            grep -q 'interrupted: the catalogue covers the' "$TMP/int.err"; then
            pass "explore stopped by SIG$sig: the catalogue so far, exit 1"
        else
            fail "explore stopped by SIG$sig: exit $rc, expected 1 and the catalogue so far"
            show "$TMP/int.err"
        fi
    done
    for sig in INT TERM; do
        "$BIN" path "$TMP/p24.json" --h-max 1e-4 --json >"$TMP/int.out" 2>"$TMP/int.err" </dev/null &
        ipid=$!
        sleep 1
        kill -$sig "$ipid" 2>/dev/null
        wait "$ipid"
        rc=$?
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
        if [ -s "$TMP/why" ]; then
            fail "path stopped by SIG$sig: the points so far, marked interrupted, exit 1"
            show "$TMP/why"
        else
            pass "path stopped by SIG$sig: $(grep -c '"load_factor"' "$TMP/int.out") points written, marked interrupted, exit 1"
        fi
    done
fi

# ---------------------------------------------------------------- input limits
# the input is read up to a limit (docs/problem-format.md): an endless
# stream is refused there (exit 3), --max-input and --max-count move it
if [ -x "$BIN" ]; then
    cli solve /dev/zero </dev/null
    expect 3 empty "/dev/zero: the input is larger than 67108864 bytes, the reader's limit" \
        "solve /dev/zero: refused at the 64 MiB limit, exit 3"
    cli explore /dev/zero </dev/null
    expect 3 empty "/dev/zero: the input is larger than 67108864 bytes" "explore /dev/zero: the same"
    cli render /dev/zero --out "$TMP/zr" </dev/null
    expect 3 empty "/dev/zero: the input is larger than 1073741824 bytes" \
        "render /dev/zero: refused at its 1 GiB limit, exit 3"
    cli solve problems/example1.json --max-input 100 </dev/null
    expect 3 empty "larger than 100 bytes" "solve --max-input 100: example1.json is too long, exit 3"
    cli solve problems/example1.json --max-input 1k </dev/null
    expect 0 out "" "solve --max-input 1k: example1.json is read"
    cli solve problems/example1.json --max-input 0 </dev/null
    expect 2 empty "--max-input: expected a whole number >= 1" "--max-input 0: usage error, exit 2"
    cli solve tests/bad/steps_over_limit.json </dev/null
    expect 3 empty "steps: expected an integer <= 1000000 (the reader's limit on counts" \
        "steps 2000000: over the count limit, exit 3"
    cli path tests/bad/steps_over_limit.json --max-count 2000000 </dev/null
    expect 0 out "" "path --max-count 2000000 reads it (path takes its own steps)"
    cli render "$TMP/e1.json" --out "$TMP/zr" --max-count 5 </dev/null
    expect 2 empty "render: --max-count is an option of solve" "render --max-count: usage error"
    # a file name with a newline stays on the message's one line
    cp tests/bad/syntax_error.json "$TMP/bad
name.json"
    cli solve "$TMP/bad
name.json" </dev/null
    expect 3 empty "bad\\\\nname.json:" "a bad file whose name holds a newline: exit 3, the name escaped"
    check "  the message is one line" [ "$(wc -l <"$TMP/stderr")" -eq 1 ]
    cli solve "$TMP/no
such.json" </dev/null
    expect 2 empty "no\\\\nsuch.json: No such file" "a missing file whose name holds a newline: exit 2"
    check "  the message is one line" [ "$(wc -l <"$TMP/stderr")" -eq 1 ]
fi

# ------------------------------------------------------- messages name the cause
if [ -x "$BIN" ]; then
    # a tie of zero length in the start: named, not "residual nan"
    cat >"$TMP/zero_tie.json" <<'JSON'
{"source": "tests/run.sh: two struts whose bases, joined by a tie, coincide at the start",
 "struts": [{"length": 1}, {"length": 1}],
 "ties": [{"ends": ["E1", "E2"], "k": 1, "free_length": 0.5}, {"ends": ["A1", "E2"], "k": 1, "free_length": 0.5}],
 "loads": [{"strut": 1, "force": [0, 0, -1]}], "fixed": [{"strut": 1, "coords": ["a", "b"]}],
 "start": {"q": [[0, 0, 0.1, 0], [0, 0, -0.1, 0]]}, "steps": 2}
JSON
    for cmd in solve path; do
        cli $cmd "$TMP/zero_tie.json" </dev/null
        expect 3 empty "tie tie1 (E1-E2) has length 0 there (its ends coincide)" \
            "$cmd: a zero-length tie in the start is named, exit 3"
        check "  and no 'nan' in the message" sh -c '! grep -q nan "$1"' sh "$TMP/stderr"
    done
    # a force of 1e308: its moment overflows, and the message says so
    sed 's/\[0, 0, -10\]/[0, 0, -1e308]/' problems/example1.json >"$TMP/force308.json"
    for cmd in solve path; do
        cli $cmd "$TMP/force308.json" </dev/null
        expect 3 empty "the loads on strut 1 overflow double precision" \
            "$cmd: a 1e308 force overflows, said so, exit 3 (not 'no stiffness holds the start')"
    done
    # the report names tensegrity path for a class change only where path
    # can follow it from the start
    for p in problems/*.json; do
        cli solve "$p" </dev/null
        if grep -q '(tensegrity path locates it)' "$TMP/stdout"; then
            cli path "$p" </dev/null
            if [ "$rc" -le 1 ] && ! grep -q 'cannot start' "$TMP/stderr"; then
                pass "solve $p recommends path, and path follows it (exit $rc)"
            else
                fail "solve $p recommends path, but path refuses it (exit $rc)"
                show "$TMP/stderr"
            fi
        fi
    done
    cli solve problems/section2_5.json </dev/null
    check "solve section2_5 (no ties: the start is singular) does not recommend path" \
        grep -q 'tensegrity path cannot locate it: the start state is singular' "$TMP/stdout"
fi

# out of memory while parsing: "out of memory", exit 4, not "invalid JSON"
# (a valid 8 MB document whose parse needs some 250 MB, under a 200 MB
# address-space limit; not under valgrind or AddressSanitizer, which need
# more address space than that)
if [ -x "$BIN" ] && [ -z "$VG" ] && [ -z "$(nm "$BIN" 2>/dev/null | grep -i __asan_init)" ]; then
    awk 'BEGIN { printf "{\"x\": ["; for (i = 0; i < 4000000; i++) printf(i ? ",0" : "0"); printf "]}" }' \
        >"$TMP/big_array.json"
    (ulimit -v 200000 && exec "$BIN" solve "$TMP/big_array.json") >"$TMP/stdout" 2>"$TMP/stderr" </dev/null
    rc=$?
    expect 4 empty "big_array.json: out of memory" \
        "a parse that runs out of memory: 'out of memory', exit 4"
    cli solve "$TMP/big_array.json" </dev/null
    expect 3 empty 'unknown key "x"' "  the same file with the memory: read, and refused for its key"
    rm -f "$TMP/big_array.json"
fi

echo "# cli: $cli_pass passed, $cli_fail failed"
total_pass=$((total_pass + cli_pass))
total_fail=$((total_fail + cli_fail))
# Runs the test script SCRIPT and adds up its summary line "# NAME: X passed,
# Y failed" (a script that fails without counting a failure counts one).
sub_script() { # SCRIPT NAME
    sh "$1" "$BUILD" >"$TMP/sub.out" 2>&1
    sub_rc=$?
    cat "$TMP/sub.out"
    summary=$(grep "^# $2: [0-9][0-9]* passed, [0-9][0-9]* failed\$" "$TMP/sub.out" | tail -n 1)
    if [ -z "$summary" ]; then
        echo "FAIL: $1 printed no summary line (exit status $sub_rc)"
        total_fail=$((total_fail + 1))
    else
        p=$(echo "$summary" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\1/')
        f=$(echo "$summary" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\2/')
        [ "$sub_rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
        total_pass=$((total_pass + p))
        total_fail=$((total_fail + f))
    fi
}

# ---------------------------------------------------------------- pictures
# tensegrity render, solve --render and the viewer in headless Chromium
# (tests/render.sh, docs/render.md).
sub_script tests/render.sh render-cli

# ---------------------------------------------------------------- commands
# the command table: help, unknown commands, one exit code per status
# (tests/cli_commands.sh, docs/architecture.md).
sub_script tests/cli_commands.sh cli-commands

# ---------------------------------------------------------------- reference
# the specialised reference solver against the library (tests/ref_prism.sh,
# docs/benchmarks.md).
sub_script tests/ref_prism.sh ref-prism

# ------------------------------------------------------------------- layers
# the layers of src/ include downward only (tests/layers.sh,
# docs/architecture.md).
sub_script tests/layers.sh layers

echo "$total_pass passed, $total_fail failed"
[ "$total_fail" -eq 0 ]
