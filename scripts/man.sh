#!/bin/sh
# SPDX-License-Identifier: MIT
# The man page tensegrity(1), made from the CLI's own help texts so that the
# two cannot differ: `tensegrity --help`, then `tensegrity COMMAND --help` for
# every command the usage names whose help is its own.
# usage: scripts/man.sh BUILD/tensegrity VERSION >tensegrity.1
set -e
bin=$1; version=$2
# roff: backslashes doubled, a leading dot or quote guarded, text kept as is
esc() { sed -e 's/\\/\\e/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }
main=$("$bin" --help)
date=$(date -u -d "@${SOURCE_DATE_EPOCH:-0}" +%Y-%m-%d 2>/dev/null || echo 1970-01-01)
echo ".\\\" made by scripts/man.sh from tensegrity --help: do not edit"
echo ".TH TENSEGRITY 1 \"$date\" \"tensegrity $version\" \"User Commands\""
echo ".SH NAME"
echo "tensegrity \\- static analysis of tensegrity structures"
echo ".SH SYNOPSIS"
echo ".nf"
printf '%s\n' "$main" | sed -n '/^Usage:/,/^$/p' | sed 's/^Usage: /       /' | sed '/^$/d' | esc
echo ".fi"
echo ".SH DESCRIPTION"
echo ".nf"
printf '%s\n' "$main" | sed '1,/^$/d' | esc
echo ".fi"
for cmd in $(printf '%s\n' "$main" | sed -n 's/^ *\(Usage:\)\{0,1\} *tensegrity \([a-z][a-z-]*\) .*/\2/p' | sort -u); do
    sub=$("$bin" "$cmd" --help 2>/dev/null) || continue
    [ "$sub" = "$main" ] && continue
    echo ".SH \"tensegrity $cmd\""
    echo ".nf"
    printf '%s\n' "$sub" | esc
    echo ".fi"
done
echo ".SH SEE ALSO"
echo "The documents in the source's docs/ folder; the library's headers in"
echo "include/tensegrity/ (pkg-config --cflags --libs tensegrity)."
