#!/bin/sh
# SPDX-License-Identifier: MIT
# scripts/install-deps.sh for a user without root and without sudo (README,
# Quick start): it must not try to install, and must say which apt-get line an
# administrator has to run.  Simulated with a PATH holding only a fake `id`
# that answers uid 1000 (so neither pkg-config, sudo nor apt-get is found and
# every package is missing), run by the shell itself.
GROUP=setup
. "$(dirname "$0")/lib.sh"

mkdir -p "$TMP/bin"
printf '#!/bin/sh\necho 1000\n' >"$TMP/bin/id"
chmod +x "$TMP/bin/id"
sh_path=$(command -v sh)
PATH="$TMP/bin" "$sh_path" scripts/install-deps.sh </dev/null >"$TMP/out" 2>"$TMP/err"
check_eq "install-deps.sh without root or sudo: exit" "$?" 2
check_eq "it writes nothing on stdout" "$(wc -c <"$TMP/out" | tr -d ' ')" 0
check_grep "it says root is needed" "needs root; ask an administrator to run:" "$TMP/err"
# the line names every package the build needs, in one apt-get command
for p in libgsl-dev libcjson-dev libnlopt-dev coinor-libipopt-dev liblapack-dev libopenblas0-serial pkg-config gcc make; do
    check_grep "the administrator's line installs $p" "^    apt-get update && apt-get install -y .*\b$p\b" "$TMP/err"
done
summary
