#!/bin/sh
# SPDX-License-Identifier: MIT
# Every source file of the repository says its licence (LICENSE, MIT) in an
# SPDX line among its first two lines, and no file refers to a path outside
# the repository (docs/licences.md; the model is described in docs/model.md).
GROUP=licence
. "$(dirname "$0")/lib.sh"

if ! command -v git >/dev/null 2>&1 || ! git rev-parse --git-dir >/dev/null 2>&1; then
    skip "the source files' licence lines" "not a git checkout, or git not found (apt-get install git)"
    summary
fi
git ls-files >"$TMP/files"
missing=0
checked=0
while read -r f; do
    case $f in
    *.c | *.h | *.sh | *.py | *.toml | *.in | *.html | Makefile | .ci/run) ;;
    *) continue ;;
    esac
    checked=$((checked + 1))
    if ! head -n 2 "$f" | grep -q 'SPDX-License-Identifier: MIT'; then
        echo "    no SPDX line in the first two lines: $f"
        missing=$((missing + 1))
    fi
done <"$TMP/files"
check_eq "source files without the SPDX line (of $checked)" "$missing" 0
check_grep "LICENSE is the MIT licence" "^MIT License" LICENSE
# no reference to a file outside the repository (such as ../shared/)
outside=$(git grep -n -I -e '\.\./shared' -e '/work/' -- . ':!tests/licence.sh' | head -n 5)
check_eq "references to paths outside the repository" "${outside:-none}" none
summary
