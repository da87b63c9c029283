#!/bin/sh
# SPDX-License-Identifier: MIT
# The layers of src/ (docs/architecture.md): a file includes the private
# headers of its own layer and of the layers below it, never above; and each
# third-party library's header is included by its own file(s) only.
# Prints one PASS/FAIL line per rule and a summary line.
#
#   sh tests/layers.sh                 (run by tests/run.sh)
GROUP=layers
. "$(dirname "$0")/lib.sh"
LAYERS="core linalg physics statics solvers analysis io render cli"
rank() { i=0; for l in $LAYERS; do [ "$l" = "$1" ] && { echo $i; return; }; i=$((i + 1)); done; echo 99; }
# Known violations the reshape is removing (tests/layers.known): reported as
# KNOWN, not failed; one that no longer occurs must be taken off the list.
known=tests/layers.known
seen=""
bad() {
    if [ -f "$known" ] && grep -qxF "$*" "$known"; then
        seen="$seen
$*"
        echo "KNOWN: $*"
    else
        fail "$*"
    fi
}
# 1. no include points up
up=""
for f in src/*/*.c src/*/*.h; do
    l=${f#src/}; l=${l%%/*}; r=$(rank "$l")
    for inc in $(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([a-z]*\)\/[^"]*".*/\1/p' "$f"); do
        ri=$(rank "$inc")
        [ "$ri" -gt "$r" ] && up="$up $f->$inc"
    done
done
if [ -z "$up" ]; then pass "no file of src/ includes a header of a layer above its own"
else for u in $up; do bad "include points up a layer: $u"; done; fi
# 2. third-party headers in their own files
owner() { # pattern, allowed files
    pat=$1; shift # alternatives (a\|b) grouped below, so that each is an include
    found=$(grep -l "^[[:space:]]*#[[:space:]]*include[[:space:]]*[<\"]\($pat\)" src/*/*.c src/*/*.h 2>/dev/null)
    for f in $found; do
        allowed=0
        for a in "$@"; do [ "$f" = "$a" ] && allowed=1; done
        if [ $allowed = 1 ]; then pass "$f includes $pat"; else bad "$f includes $pat outside the files that own it"; fi
    done
}
owner 'gsl/' src/linalg/*.c src/linalg/*.h
owner 'nlopt' src/solvers/backend_nlopt.c
owner 'IpStdCInterface' src/solvers/backend_ipopt.c
owner 'suitesparse/\|cholmod' src/linalg/sparse_cholmod.c
owner 'cjson/\|cJSON' src/io/*.c src/io/*.h
if [ -f "$known" ]; then
    while IFS= read -r line; do
        [ -z "$line" ] && continue
        case "$seen" in
        *"
$line"*) ;;
        *) fail "tests/layers.known lists what no longer occurs: $line" ;;
        esac
    done < "$known"
fi
summary
