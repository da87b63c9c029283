#!/bin/sh
# SPDX-License-Identifier: MIT
# Runs every test (docs/testing.md): the C test programs BUILD/tests/test_*,
# then every test script tests/*.sh but this one and lib.sh -- the command
# line per command (cli_*.sh), the pictures (render.sh), the reference
# solver (ref_prism.sh), the layers of src/ (layers.sh), the fuzzing
# harness (fuzz.sh).  Adds up their summary lines "# NAME: X passed, Y
# failed" and ends with the line "N passed, N failed", followed, when a
# check was skipped (a tool not installed, a check that cannot run under
# valgrind or the sanitizers), by one line naming the skipped groups.
# Exits 1 if anything failed.
#
#   sh tests/run.sh [BUILD]        (BUILD defaults to build; `make check`)
#   VALGRIND=1 sh tests/run.sh     wraps every test program and CLI run in
#                                  valgrind --error-exitcode=99 --leak-check=full -q
#   CI=true                        a missing browser, MPI or python3 fails

GROUP=run
# lib.sh's own SKIP lines go to $TMP/skipped too: a missing valgrind is said
# once, here, and the scripts then run without it
SKIP_LOG=1
. "$(dirname "$0")/lib.sh"

total_pass=0
total_fail=0

# Adds up the summary line "# NAME: X passed, Y failed" of OUTPUT, a run of
# WHAT that ended with exit status RC: a run without a summary line counts
# one failure, and so does one whose exit status does not agree with its
# count (a C test exits with the number of its failures, capped at 255; a
# script with 0 when nothing failed).  Keeps its SKIP lines.
add_up() { # WHAT OUTPUT RC c|sh
    grep '^SKIP: ' "$2" >>"$TMP/skipped"
    summary_line=$(grep '^# .*: [0-9][0-9]* passed, [0-9][0-9]* failed$' "$2" | tail -n 1)
    if [ -z "$summary_line" ]; then
        fail "$1 printed no summary line (exit status $3)"
        return
    fi
    p=$(echo "$summary_line" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\1/')
    f=$(echo "$summary_line" | sed 's/.*: \([0-9]*\) passed, \([0-9]*\) failed$/\2/')
    if [ "$4" = c ]; then
        want=$f
        [ "$want" -gt 255 ] && want=255
        if [ "$3" -ne "$want" ]; then
            fail "$1 exit status $3, but its summary counts $f failures"
        fi
    elif [ "$3" -ne 0 ] && [ "$f" -eq 0 ]; then
        fail "$1 exit status $3, but its summary counts no failure"
    fi
    total_pass=$((total_pass + p))
    total_fail=$((total_fail + f))
}

# ---------------------------------------------------------------- C tests
for t in "$BUILD"/tests/test_*; do
    if [ ! -f "$t" ] || [ ! -x "$t" ]; then
        continue
    fi
    $VG "$t" >"$TMP/out"
    rc=$?
    cat "$TMP/out"
    add_up "$(basename "$t")" "$TMP/out" "$rc" c
done

# ---------------------------------------------------------- test scripts
for s in tests/*.sh; do
    case $s in tests/run.sh | tests/lib.sh) continue ;; esac
    sh "$s" "$BUILD" >"$TMP/out" 2>&1
    rc=$?
    cat "$TMP/out"
    add_up "$s" "$TMP/out" "$rc" sh
done

total_pass=$((total_pass + npass))
total_fail=$((total_fail + nfail))
echo "$total_pass passed, $total_fail failed"
if [ -s "$TMP/skipped" ]; then
    echo "skipped: $(sed 's/^SKIP: \([^:]*: [^:]*\):.*/\1/' "$TMP/skipped" | paste -sd ';' - | sed 's/;/; /g')"
fi
[ "$total_fail" -eq 0 ]
