#!/bin/sh
# SPDX-License-Identifier: MIT
# Regenerates the CLI golden files tests/cli/NAME.json and tests/cli/NAME.out
# from the current build, for every problems/NAME.json, with the commands that
# tests/cli_solve.sh compares: `tensegrity solve P --json` and `tensegrity solve P`.
# Run it by hand after a change that is meant to alter the output, then
# review the diff (git diff tests/cli) before committing it.
#
#   sh scripts/update_refs.sh [BUILD]      (BUILD defaults to build)

BUILD=${1:-build}
cd "$(dirname "$0")/.." || exit 2
BIN=$BUILD/tensegrity

if [ ! -x "$BIN" ]; then
    echo "update_refs: $BIN is not built (run make)" >&2
    exit 2
fi
mkdir -p tests/cli || exit 2

status=0
# Writes the output of `tensegrity solve ARGS...` to FILE, keeping the old
# FILE if the run fails (exit status other than 0 or 1).
refresh() { # FILE ARGS...
    file=$1
    shift
    "$BIN" solve "$@" >"$file.tmp" </dev/null
    rc=$?
    case $rc in
    0 | 1)
        mv "$file.tmp" "$file" && echo "update_refs: $file (exit $rc)"
        ;;
    *)
        rm -f "$file.tmp"
        echo "update_refs: tensegrity solve $* failed with exit status $rc; $file kept" >&2
        status=1
        ;;
    esac
}

for p in problems/*.json; do
    [ -f "$p" ] || continue
    name=$(basename "$p" .json)
    refresh "tests/cli/$name.json" "$p" --json
    refresh "tests/cli/$name.out" "$p"
done

# References whose problem is gone
for r in tests/cli/*.json tests/cli/*.out; do
    [ -f "$r" ] || continue
    name=$(basename "$r")
    name=${name%.*}
    [ -f "problems/$name.json" ] ||
        echo "update_refs: $r has no problems/$name.json (remove it?)" >&2
done

command -v git >/dev/null 2>&1 && git status --short tests/cli 2>/dev/null
exit $status
