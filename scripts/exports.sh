#!/bin/sh
# SPDX-License-Identifier: MIT
# The functions of the public API: every function declared in include/*.h.
# Writes them one per line (with --map, as the linker's version script that
# exports them from the shared library and hides every other symbol).
# Used by the Makefile (build/tensegrity.map) and tests/install.sh, which
# compares the shared library's exported symbols with this list.
# usage: scripts/exports.sh CC INCLUDE_DIR [--map] [CFLAGS...]
set -e
cc=$1; inc=$2; shift 2
map=0
[ "${1:-}" = --map ] && { map=1; shift; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for h in "$inc"/*.h; do
    printf '#include "%s"\n' "$(basename "$h")"
done >"$tmp/all.c"
# -aux-info writes the prototype of every function the unit declares, with the
# file and line of the declaration: keep those declared in the public headers.
$cc -I"$inc" "$@" -fsyntax-only -aux-info "$tmp/aux" "$tmp/all.c"
grep "^/\* $inc/[a-z_0-9]*\.h:" "$tmp/aux" |
    sed -n 's/.*[ *]\(tsg_[A-Za-z0-9_]*\) *(.*/\1/p' | LC_ALL=C sort -u >"$tmp/names"
if [ "$map" = 1 ]; then
    echo "/* made by scripts/exports.sh from $inc/*.h: do not edit */"
    echo "TENSEGRITY_0 {"
    echo "  global:"
    sed 's/^/    /; s/$/;/' "$tmp/names"
    echo "  local:"
    echo "    *;"
    echo "};"
else
    cat "$tmp/names"
fi
