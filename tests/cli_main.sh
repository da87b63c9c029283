#!/bin/sh
# SPDX-License-Identifier: MIT
# The command line as a whole (README, "Using the tool"): no arguments, an
# unknown command, --help and --version; the command table of src/cli/main.c
# (docs/architecture.md): every command is in the help and in the list of an
# unknown command, each runs by its name, solve's and render's options may
# come before it, and the one map from a status to an exit code gives every
# command the same code for the same failure.  The commands' own options are
# tested in tests/cli_<command>.sh, their bad input in tests/cli_bad.sh.
#
#   sh tests/cli_main.sh [BUILD]       (run by tests/run.sh)

GROUP=cli-main
. "$(dirname "$0")/lib.sh"
need_built "$BIN"

cli </dev/null
expect 2 empty "Usage:" "no arguments: exit 2 and usage on stderr"
cli --help </dev/null
expect 0 out "" "--help: exit 0"
check_grep "--help documents the exit status" "Exit status" "$TMP/stdout"
cli --version </dev/null
expect 0 out "" "--version: exit 0"
cli frobnicate </dev/null
expect 2 empty "unknown command" "unknown command: exit 2"

# The command table: the commands as docs/output.md, docs/path.md,
# docs/explore.md and docs/render.md describe them, in the order of the help.
COMMANDS="solve path explore render"
LIST="solve, path, explore, render, analyse, formfind, design, inverse"
cli --help </dev/null
for c in $COMMANDS; do
    check_grep "--help has a synopsis line of $c" "^\(Usage:\| *\) tensegrity $c " "$TMP/stdout"
done
cli frobnicate </dev/null
expect_error 2 "tensegrity: unknown command 'frobnicate' (the commands are: $LIST)
Try 'tensegrity --help'." "an unknown command lists every command"
cli --json </dev/null
expect_error 2 "tensegrity: no command given (the commands are: $LIST)
Try 'tensegrity --help'." "no command after an option lists every command"
for c in $COMMANDS; do
    cli "$c" </dev/null
    expect 2 empty "no .* given" "$c without its file: exit 2"
done
for c in path explore; do
    cli "$c" --help </dev/null
    expect 0 out "" "$c --help: exit 0"
    check_grep "$c --help: its own usage" "^Usage: tensegrity $c " "$TMP/stdout"
done

# solve's options before the command, as before the command table; path's
# may not come first
if [ -n "$FIRST" ]; then
    cli solve "$FIRST" --json </dev/null
    cp "$TMP/stdout" "$TMP/after.json"
    cli --json solve "$FIRST" </dev/null
    expect 0 out "" "tensegrity --json solve P: exit 0"
    check "tensegrity --json solve P: the JSON of solve P --json" cmp -s "$TMP/after.json" "$TMP/stdout"
    cli --json path "$FIRST" </dev/null
    expect 2 empty "path: the command comes first" "tensegrity --json path P: the command comes first"
fi

# One status, one exit code: a prism without Yin's unloaded state (the
# lateral ties' free length 150 exceeds their length 88.87 at the start, the
# message says) stops solve, path and explore before any state, with the
# same message and exit code 1 (docs/output.md, docs/solver.md: Yin's
# equations without a solution).
if [ -f problems/example1.json ]; then
    sed 's/"free_length": 80/"free_length": 150/' problems/example1.json >"$TMP/noyin.json"
    cli solve "$TMP/noyin.json" </dev/null
    expect 1 empty "Yin's unloaded prism" "solve: no unloaded state: exit 1"
    cp "$TMP/stderr" "$TMP/solve.err"
    for c in path explore; do
        cli "$c" "$TMP/noyin.json" --json </dev/null
        expect 1 empty "Yin's unloaded prism" "$c: no unloaded state: exit 1, as solve"
        check "$c: no unloaded state: the message of solve" cmp -s "$TMP/solve.err" "$TMP/stderr"
    done
else
    skip "the exit code of no unloaded state" "problems/example1.json not found"
fi

summary
