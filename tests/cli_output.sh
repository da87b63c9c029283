#!/bin/sh
# SPDX-License-Identifier: MIT
# Output errors and all-or-none writes (docs/output.md): every output of
# every command says a write error and exits 2 -- standard output into
# /dev/full, and each file through a symbolic link to /dev/full (a target
# that is not a regular file is written in place) -- and a command's files
# are written all or none: when one cannot be written, the others keep their
# old contents and no temporary file is left.
#
#   sh tests/cli_output.sh [BUILD]     (run by tests/run.sh)

GROUP=cli-output
. "$(dirname "$0")/lib.sh"
need_built "$BIN"

E1=problems/example1.json
P25=problems/section2_5.json

cli solve "$FIRST" --csv "$TMP/no-such-dir/x" </dev/null
expect 2 empty "cannot write" "--csv into a missing directory: exit 2, no output"

if [ ! -w /dev/full ]; then
    skip "the write errors on /dev/full" "this system has no writable /dev/full"
    summary
fi

# ------------------------------------------------- standard output
cli_to /dev/full solve "$FIRST"
expect 2 empty "write error" "stdout write error (/dev/full): exit 2"
for args in "solve $E1" "solve $E1 --json" "solve $E1 --steps" "path $E1" "path $E1 --json" \
    "explore $P25 --starts 50 --no-progress" "explore $P25 --starts 50 --no-progress --json" \
    "solve --help" "path --help" "explore --help"; do
    # shellcheck disable=SC2086
    cli_to /dev/full $args
    expect 2 empty "write error on standard output" "$args >/dev/full: exit 2, says so"
done

# ------------------------------------------------------------ render
"$BIN" solve "$E1" --json >"$TMP/e1.json" </dev/null
mkdir -p "$TMP/rdir" && ln -sf /dev/full "$TMP/rdir/viewer.html"
cli render "$TMP/e1.json" --out "$TMP/rdir" </dev/null
expect 2 empty "cannot write $TMP/rdir/viewer.html: No space left" \
    "render --out DIR with DIR/viewer.html on /dev/full: exit 2, says which"
check_eq "  and no picture of that run is left" "$(ls "$TMP/rdir" | tr '\n' ' ')" "viewer.html "
cli_to /dev/full render "$TMP/e1.json" --out "$TMP/rdir2"
expect 2 empty "write error on standard output" "render's list of files >/dev/full: exit 2"

# ------------------------------- each file through a link to /dev/full
rm -rf "$TMP/full" && mkdir "$TMP/full"
for t in steps struts ties path events equilibria grid.svg start.json viewer.html; do
    ln -s /dev/full "$TMP/full/x-$t"
done
ln -s /dev/full "$TMP/full/s-steps.csv"
ln -s /dev/full "$TMP/full/p-events.csv"
ln -s /dev/full "$TMP/full/e-equilibria.csv"
mkdir "$TMP/full/r" && ln -s /dev/full "$TMP/full/r/plot-ties.svg"
for args in "solve $E1 --csv $TMP/full/s|$TMP/full/s-steps.csv" \
    "solve $E1 --render $TMP/full/r|$TMP/full/r/plot-ties.svg" \
    "path $E1 --csv $TMP/full/p|$TMP/full/p-events.csv" \
    "explore $P25 --starts 50 --no-progress --csv $TMP/full/e|$TMP/full/e-equilibria.csv" \
    "explore $P25 --starts 50 --no-progress --grid $TMP/full/x-grid.svg|$TMP/full/x-grid.svg" \
    "explore $P25 --starts 50 --no-progress --write-start 1 $TMP/full/x-start.json|$TMP/full/x-start.json"; do
    a=${args%%|*}
    f=${args#*|}
    # shellcheck disable=SC2086
    cli $a </dev/null
    expect 2 empty "cannot write $f: No space left on device" "$a (on /dev/full): exit 2, names $f"
    check "  $f is still the link to /dev/full" [ -L "$f" ]
done
check_eq "no temporary file is left beside the targets" \
    "$(find "$TMP/full" -name "*.??????" | tr '\n' ' ')" ""
check "solve --csv: no table of the failed run is left" \
    sh -c '[ ! -e "$1/s-struts.csv" ] && [ ! -e "$1/s-ties.csv" ]' sh "$TMP/full"
check_eq "solve --render: no picture of the failed run is left" \
    "$(ls "$TMP/full/r" | tr '\n' ' ')" "plot-ties.svg "

# ------------------------------------------------------- all or none
# the old tables stay when one of the new cannot replace its old one (a
# directory in its place), for every command with --csv
for args in "solve $E1|steps struts ties|struts" "path $E1|path events|events" \
    "explore $P25 --starts 50 --no-progress|equilibria struts ties|ties"; do
    a=${args%%|*}
    rest=${args#*|}
    tables=${rest%|*}
    blocked=${rest#*|}
    rm -rf "$TMP/old" && mkdir "$TMP/old"
    for t in $tables; do
        if [ "$t" = "$blocked" ]; then mkdir "$TMP/old/o-$t.csv"; else echo old >"$TMP/old/o-$t.csv"; fi
    done
    # shellcheck disable=SC2086
    cli $a --csv "$TMP/old/o" </dev/null
    {
        [ "$rc" -eq 2 ] || echo "exit status $rc, expected 2"
        grep -q "cannot write $TMP/old/o-$blocked.csv" "$TMP/stderr" || echo "stderr: $(cat "$TMP/stderr")"
        for t in $tables; do
            [ "$t" = "$blocked" ] && continue
            [ "$(cat "$TMP/old/o-$t.csv")" = old ] || echo "o-$t.csv was replaced"
        done
        [ -z "$(find "$TMP/old" -name "*.??????")" ] || echo "left behind: $(ls "$TMP/old")"
    } >"$TMP/why"
    judge "${a%% *} --csv with o-$blocked.csv blocked: all tables or none" \
        "${a%% *} --csv with o-$blocked.csv blocked: exit 2, the old tables untouched, nothing left"
done

summary
