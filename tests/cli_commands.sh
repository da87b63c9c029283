#!/bin/sh
# The command table of the CLI (src/cli/main.c, docs/architecture.md): every
# command is in the help and in the list of an unknown command, each runs by
# its name, solve's and render's options may come before their name, and the
# one map from a status to an exit code gives every command the same code
# for the same failure.  Prints one PASS or FAIL line per check and
# "# cli-commands: X passed, Y failed"; run by tests/run.sh.
#
#   sh tests/cli_commands.sh [BUILD]

BUILD=${1:-build}
cd "$(dirname "$0")/.." || exit 2
BIN=$BUILD/tensegrity
VG=
if [ "${VALGRIND:-0}" = 1 ]; then
    VG="valgrind --error-exitcode=99 --leak-check=full -q"
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsg-commands.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
trap 'exit 2' INT TERM

npass=0
nfail=0
pass() { echo "PASS: $*"; npass=$((npass + 1)); }
fail() { echo "FAIL: $*"; nfail=$((nfail + 1)); }
cli() {
    $VG "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr" </dev/null
    rc=$?
}

if [ ! -x "$BIN" ]; then
    fail "$BIN is not built"
    echo "# cli-commands: $npass passed, $nfail failed"
    exit 1
fi

# The commands, as docs/output.md, docs/path.md, docs/explore.md and
# docs/render.md describe them.
COMMANDS="solve path explore render"
LIST="solve, path, explore, render"

cli --help
for c in $COMMANDS; do
    if [ "$rc" -eq 0 ] && grep -q "^\(Usage:\| *\) tensegrity $c " "$TMP/stdout"; then
        pass "--help has a synopsis line of $c"
    else
        fail "--help has no synopsis line of $c (exit $rc)"
    fi
done
cli frobnicate
if [ "$rc" -eq 2 ] &&
    grep -qx "tensegrity: unknown command 'frobnicate' (the commands are: $LIST)" "$TMP/stderr"; then
    pass "an unknown command: exit 2, and the list of every command ($LIST)"
else
    fail "an unknown command: exit $rc, $(head -n 1 "$TMP/stderr")"
fi
cli --json
if [ "$rc" -eq 2 ] &&
    grep -qx "tensegrity: no command given (the commands are: $LIST)" "$TMP/stderr"; then
    pass "no command: exit 2, and the list of every command"
else
    fail "no command: exit $rc, $(head -n 1 "$TMP/stderr")"
fi
for c in $COMMANDS; do
    cli "$c"
    if [ "$rc" -eq 2 ] && grep -q "no .* given" "$TMP/stderr"; then
        pass "$c without its file: exit 2, $(head -n 1 "$TMP/stderr")"
    else
        fail "$c without its file: exit $rc, $(head -n 1 "$TMP/stderr")"
    fi
done
for c in path explore; do
    cli "$c" --help
    if [ "$rc" -eq 0 ] && grep -q "^Usage: tensegrity $c " "$TMP/stdout"; then
        pass "$c --help: its own usage"
    else
        fail "$c --help: exit $rc, $(head -n 1 "$TMP/stdout")"
    fi
done

# solve's options before the command, as before the command table
cli solve problems/example1.json --json
cp "$TMP/stdout" "$TMP/after.json"
cli --json solve problems/example1.json
if [ "$rc" -eq 0 ] && cmp -s "$TMP/after.json" "$TMP/stdout"; then
    pass "tensegrity --json solve P: the JSON of solve P --json"
else
    fail "tensegrity --json solve P: exit $rc, not the JSON of solve P --json"
fi
cli --json path problems/example1.json
if [ "$rc" -eq 2 ] && grep -q "path: the command comes first" "$TMP/stderr"; then
    pass "tensegrity --json path P: exit 2, the command comes first"
else
    fail "tensegrity --json path P: exit $rc, $(head -n 1 "$TMP/stderr")"
fi

# one status, one exit code: a prism without Yin's unloaded state (the
# lateral ties' free length 150 exceeds their length 88.87 at the start, the
# message says) stops solve, path and explore before any state, with the
# same message and exit code
sed 's/"free_length": 80/"free_length": 150/' problems/example1.json >"$TMP/noyin.json"
cli solve "$TMP/noyin.json"
want=$rc
cp "$TMP/stderr" "$TMP/solve.err"
for c in path explore; do
    cli "$c" "$TMP/noyin.json" --json
    if [ "$rc" -eq "$want" ] && [ ! -s "$TMP/stdout" ] && cmp -s "$TMP/solve.err" "$TMP/stderr"; then
        pass "$c: no unloaded state, the message and exit code ($want) of solve"
    else
        fail "$c: no unloaded state: exit $rc (solve: $want), $(head -n 1 "$TMP/stderr")"
    fi
done
if grep -q "Yin's unloaded prism" "$TMP/solve.err" && [ "$want" -eq 1 ]; then
    pass "solve: no unloaded state is exit 1 (docs/output.md), $(head -c 80 "$TMP/solve.err")..."
else
    fail "solve: no unloaded state: exit $want, $(cat "$TMP/solve.err")"
fi

echo "# cli-commands: $npass passed, $nfail failed"
[ "$nfail" -eq 0 ]
