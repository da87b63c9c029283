#!/bin/sh
# SPDX-License-Identifier: MIT
# The command line's conventions (README, "Using the tool"): every command's
# own --help with its options and exit codes; "--" ends the options; "-" as
# the --csv prefix means standard output; -q and -v; options in any order.
GROUP=cli-conventions
. "$(dirname "$0")/lib.sh"
need_built "$BIN"
P=problems/example1.json

for cmd in solve path explore; do
    cli "$cmd" --help </dev/null
    expect 0 out "" "$cmd --help: exit 0"
    check_grep "$cmd --help is its own (its usage line)" "^Usage: tensegrity $cmd " "$TMP/stdout"
    check_grep "$cmd --help lists the exit codes" "^Exit status:" "$TMP/stdout"
    check_grep "$cmd --help names -q, -v and --" "^  --  *end of the options" "$TMP/stdout"
done
# the statics commands (docs/statics.md): their own help, "--", -q
for cmd in analyse formfind design inverse; do
    cli "$cmd" --help </dev/null
    expect 0 out "" "$cmd --help: exit 0"
    check_grep "$cmd --help is its own (its usage line)" "^Usage: tensegrity $cmd " "$TMP/stdout"
    check_grep "$cmd --help lists the exit codes" "^Exit status:" "$TMP/stdout"
    check_grep "$cmd --help names -q and --" "^  --  *end of the options" "$TMP/stdout"
    check_grep "$cmd --help names --csv" "^  --csv PREFIX" "$TMP/stdout"
done
for cmd in formfind design inverse; do
    cli "$cmd" --help </dev/null
    check_grep "$cmd --help names --write-problem" "^  --write-problem FILE" "$TMP/stdout"
done
for cmd in analyse formfind design inverse; do
    case $cmd in
    analyse | design) SP=tests/statics/prism_design.json ;;
    formfind) SP=tests/statics/prism_formfind.json ;;
    inverse) SP=tests/statics/prism_inverse.json ;;
    esac
    "$BIN" "$cmd" "$SP" >"$TMP/plain" 2>/dev/null
    cli "$cmd" -- "$SP" </dev/null
    expect 0 out "" "$cmd -- FILE: exit 0"
    check "$cmd -- FILE: the same report as $cmd FILE" cmp -s "$TMP/plain" "$TMP/stdout"
    cli "$cmd" -q "$SP" </dev/null
    expect 0 empty "" "$cmd -q: exit 0, nothing on standard output"
    cli "$cmd" -q --json "$SP" </dev/null
    expect 0 out "" "$cmd -q --json: the JSON still written"
done
cli render --help </dev/null
expect 0 out "" "render --help: exit 0"
check_grep "render --help is its own (its usage line)" "^Usage: tensegrity render " "$TMP/stdout"
check_grep "render --help names its options" "^  --out DIR" "$TMP/stdout"
check_grep "render --help lists the exit codes" "^Exit status:" "$TMP/stdout"

# "--" ends the options: the same output as without it
"$BIN" solve "$P" >"$TMP/plain" 2>/dev/null
cli solve -- "$P" </dev/null
expect 0 out "" "solve -- FILE: exit 0"
check "solve -- FILE: the same report as solve FILE" cmp -s "$TMP/plain" "$TMP/stdout"
cli path --to 0.5 -- "$P" </dev/null
expect 0 out "" "path --to 0.5 -- FILE: exit 0"
cli explore --starts 5 --threads 1 --no-progress -- "$P" </dev/null
expect 0 out "" "explore ... -- FILE: exit 0"
# options in any order, before or after the file
"$BIN" solve --json "$P" >"$TMP/a.json" 2>/dev/null
"$BIN" solve "$P" --json >"$TMP/b.json" 2>/dev/null
check "solve --json FILE and solve FILE --json: the same output" cmp -s "$TMP/a.json" "$TMP/b.json"

# "-" as the --csv prefix: the tables on standard output, no file made
mkdir -p "$TMP/cwd"
here=$(pwd)
for cmd in solve path explore; do
    case $cmd in
    solve) tables="steps.csv struts.csv ties.csv"; extra="" ;;
    path) tables="path.csv events.csv"; extra="--to 0.5" ;;
    explore) tables="equilibria.csv struts.csv ties.csv"; extra="--starts 5 --threads 1 --no-progress" ;;
    esac
    # shellcheck disable=SC2086
    (cd "$TMP/cwd" && "$here/$BIN" "$cmd" "$here/$P" --csv - $extra >"$TMP/csv.out" 2>"$TMP/csv.err")
    rc=$?
    check_eq "$cmd --csv -: exit" "$rc" 0
    want=$(for t in $tables; do printf '# %s\n' "$t"; done)
    check_eq "$cmd --csv -: its tables on standard output, in turn" "$(grep '^# ' "$TMP/csv.out" | tr '\n' ' ')" "$(printf '%s\n' "$want" | tr '\n' ' ')"
    check_eq "$cmd --csv -: no file made in the working directory" "$(ls -A "$TMP/cwd" | wc -l | tr -d ' ')" 0
    cli "$cmd" "$P" --csv - --json </dev/null
    expect 2 empty "both write to standard output" "$cmd --csv - --json: a usage error"
done

# -q: nothing on standard output but what is asked; -v: the timings (and the
# progress line of a run longer than a second)
for cmd in solve path explore; do
    extra=""
    [ "$cmd" = explore ] && extra="--starts 5 --threads 1"
    # shellcheck disable=SC2086
    cli "$cmd" -q "$P" $extra </dev/null
    expect 0 empty "" "$cmd -q: exit 0, nothing on standard output"
    # shellcheck disable=SC2086
    cli "$cmd" -q --json "$P" $extra </dev/null
    expect 0 out "" "$cmd -q --json: the JSON still written"
    # shellcheck disable=SC2086
    cli "$cmd" -v "$P" $extra </dev/null
    expect 0 out "" "$cmd -v: exit 0"
    check_grep "$cmd -v: the timings on stderr" "^stats: " "$TMP/stderr"
    # shellcheck disable=SC2086
    cli "$cmd" -q -v "$P" $extra </dev/null
    expect 2 empty "-q and -v cannot both be given" "$cmd -q -v: a usage error"
done
summary
