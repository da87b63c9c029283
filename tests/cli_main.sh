#!/bin/sh
# The command line as a whole (README, "Using the tool"): no arguments, an
# unknown command, --help and --version.  The commands' own options are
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

summary
