#!/bin/sh
# SPDX-License-Identifier: MIT
# Every C file of the tree is formatted by .clang-format (the style of
# docs/architecture.md, "Habits"): clang-format changes nothing.  Needs
# clang-format (apt-get install clang-format; .ci/run installs it).
GROUP=format
. "$(dirname "$0")/lib.sh"

if ! need clang-format clang-format "the C files' format"; then
    summary
fi
if ! command -v git >/dev/null 2>&1 || ! git rev-parse --git-dir >/dev/null 2>&1; then
    skip "the C files' format" "not a git checkout, or git not found (apt-get install git)"
    summary
fi
n=0
bad=0
for f in $(git ls-files '*.c' '*.h'); do
    n=$((n + 1))
    if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
        bad=$((bad + 1))
        [ "$bad" -le 5 ] && echo "    not formatted: $f (clang-format -i $f)"
    fi
done
check_eq "C files that clang-format would change (of $n)" "$bad" 0
summary
