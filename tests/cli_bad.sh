#!/bin/sh
# SPDX-License-Identifier: MIT
# Bad input to the command line (docs/problem-format.md, "Error messages";
# README, "Exit codes"): every bad problem file of tests/bad/ with its exit
# code and exact message, bad command lines of solve, inputs over the
# reader's limits, file names that hold a newline, messages that must name
# the real cause, and a parse that runs out of memory.  None may write to
# standard output.
#
#   sh tests/cli_bad.sh [BUILD]        (run by tests/run.sh)
#
# A bad problem file is added as tests/bad/NAME.json with its line
# NAME.json<TAB>EXIT CODE<TAB>MESSAGE in tests/bad/expected.txt, which
# tests/test_read.c reads too.

GROUP=cli-bad
. "$(dirname "$0")/lib.sh"
need_built "$BIN"

# ------------------------------------------------------ bad problem files
# FILE<TAB>EXITCODE<TAB>MESSAGE per line of tests/bad/expected.txt (blank
# lines and lines starting with # skipped)
tab=$(printf '\t')
if [ -f tests/bad/expected.txt ]; then
    while IFS=$tab read -r file code msg; do
        case $file in '' | '#'*) continue ;; esac
        cli solve "tests/bad/$file" </dev/null
        expect_error "$code" "tensegrity: $msg" "bad file tests/bad/$file"
    done <tests/bad/expected.txt
else
    fail "tests/bad/expected.txt is missing"
fi

# ------------------------------------------ bad CSV tables of node problems
# the same for tests/bad_tables/*.json, whose CSV tables lie beside them
# (the command opens a problem's tables relative to its folder)
if [ -f tests/bad_tables/expected.txt ]; then
    while IFS=$tab read -r file code msg; do
        case $file in '' | '#'*) continue ;; esac
        cli solve "tests/bad_tables/$file" </dev/null
        expect_error "$code" "tensegrity: $msg" "bad tables tests/bad_tables/$file"
    done <tests/bad_tables/expected.txt
    n_listed=$(grep -c '\.json' tests/bad_tables/expected.txt)
    n_files=$(ls tests/bad_tables/*.json | wc -l)
    [ "$n_listed" -eq "$n_files" ] || fail "tests/bad_tables: $n_files files, $n_listed in expected.txt"
else
    fail "tests/bad_tables/expected.txt is missing"
fi

# ------------------------------------------------------ bad command lines
cli solve </dev/null
expect 2 empty "no problem file" "solve without a file: exit 2"
cli solve "$TMP/no-such-file.json" </dev/null
expect 2 empty "^tensegrity: $TMP/no-such-file.json: " "missing problem file: exit 2"
if [ -n "$FIRST" ]; then
    cli solve "$FIRST" --bogus </dev/null
    expect 2 empty "unknown option '--bogus'" "unknown option: exit 2"
    cli solve "$FIRST" --csv </dev/null
    expect 2 empty "needs a value" "--csv without a value: exit 2"
    cli solve "$FIRST" extra </dev/null
    expect 2 empty "unexpected argument" "extra argument: exit 2"
    cli solve "$FIRST" --method bogus </dev/null
    expect 2 empty "newton" "unknown --method: exit 2, listing the known methods"
    cli solve "$FIRST" --output newton3,bogus </dev/null
    expect 2 empty "unknown item 'bogus'" "unknown --output item: exit 2"
else
    fail "no problems/*.json for the bad command lines"
fi

# ---------------------------------------------------------- input limits
# the input is read up to a limit (docs/problem-format.md): an endless
# stream is refused there (exit 3), --max-input and --max-count move it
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
"$BIN" solve problems/example1.json --json >"$TMP/e1.json" </dev/null
cli render "$TMP/e1.json" --out "$TMP/zr" --max-count 5 </dev/null
expect 2 empty "render: --max-count is an option of solve" "render --max-count: usage error"

# a file name with a newline stays on the message's one line
cp tests/bad/syntax_error.json "$TMP/bad
name.json"
cli solve "$TMP/bad
name.json" </dev/null
expect 3 empty "bad\\\\nname.json:" "a bad file whose name holds a newline: exit 3, the name escaped"
check_eq "  the message is one line" "$(($(wc -l <"$TMP/stderr"))) line(s)" "1 line(s)"
cli solve "$TMP/no
such.json" </dev/null
expect 2 empty "no\\\\nsuch.json: No such file" "a missing file whose name holds a newline: exit 2"
check_eq "  the message is one line" "$(($(wc -l <"$TMP/stderr"))) line(s)" "1 line(s)"

# ---------------------------------------------- messages name the cause
# a tie of zero length in the start: named, not "residual nan"
cat >"$TMP/zero_tie.json" <<'JSON'
{"source": "tests/cli_bad.sh: two struts whose bases, joined by a tie, coincide at the start",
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

# ------------------------------------------- out of memory while parsing
# "out of memory", exit 4, not "invalid JSON" (a valid 8 MB document whose
# parse needs some 250 MB, under a 200 MB address-space limit; not under
# valgrind or AddressSanitizer, which need more address space than that)
if [ -n "$VG" ]; then
    skip "a parse that runs out of memory" "not under valgrind (it needs more address space)"
elif sanitized "$BIN"; then
    skip "a parse that runs out of memory" "not under AddressSanitizer (it needs more address space)"
else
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

summary
