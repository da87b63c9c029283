# SPDX-License-Identifier: MIT
# Shared by the shell tests (docs/testing.md); sourced, not run:
#
#   GROUP=cli-solve                  the name in the summary line
#   . "$(dirname "$0")/lib.sh"       reads BUILD from $1 (default build),
#                                    goes to the top of the source tree
#   ... checks ...
#   summary                          "# GROUP: X passed, Y failed"; exits
#
# Sets BUILD, BIN (the CLI), NUMDIFF, VG (the valgrind prefix under
# VALGRIND=1, else empty), FIRST (the first problems/*.json) and TMP (a
# temporary directory, removed on exit); defines, among the helpers below,
# page_lines, page_checks and browser for pages in headless Chromium.
# Every check prints one line, "PASS: LABEL" or "FAIL: LABEL", and where it
# compares values, the observed against the expected; a FAIL shows what went
# wrong indented below it.  A check that cannot run because a tool is
# missing is named on a "SKIP:" line with the tool and its Debian package
# (under CI=true, a tool that .ci/run installs is a failure instead).

BUILD=${1:-build}
cd "$(dirname "$0")/.." || exit 2
BIN=$BUILD/tensegrity
NUMDIFF=$BUILD/numdiff
# Golden-file tolerances.  Numbers are compared to 1e-8 relative; the
# absolute floor 1e-9 is for quantities that are zero up to round-off and so
# may change in every digit: residuals, Newton's-third-law deviations,
# reaction components along free directions, eigenvalues near zero (rigid
# modes, singular classes), Pluecker components and coordinates that vanish.
# With the problems' units (mm, N) their round-off is 1e-12 or below.
REL=1e-8
ABS=1e-9
# The first bundled problem: the option and usage checks run on it.
FIRST=
for FIRST in problems/*.json; do break; done
[ -f "$FIRST" ] || FIRST=

TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsg-$GROUP.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
trap 'exit 2' INT TERM

npass=0
nfail=0
: >"$TMP/skipped"

pass() { echo "PASS: $*"; npass=$((npass + 1)); }
fail() { echo "FAIL: $*"; nfail=$((nfail + 1)); }

# Prints "SKIP: GROUP: WHAT: WHY" (the runner lists the skipped groups after
# its summary line; WHAT holds no colon).
skip() { # WHAT WHY
    echo "SKIP: $GROUP: $1: $2"
    [ "${SKIP_LOG:-0}" = 1 ] && echo "SKIP: $GROUP: $1: $2" >>"$TMP/skipped"
    :
}

# Shows a file indented under a FAIL line (at most 20 lines).
show() { sed -n '1,20s/^/    /p' "$1"; }

# The line "# GROUP: X passed, Y failed", then exits 0 if nothing failed.
summary() {
    echo "# $GROUP: $npass passed, $nfail failed"
    [ "$nfail" -eq 0 ]
    exit
}

# ------------------------------------------------------------------ tools

# Whether the command TOOL is installed; if not, a SKIP line for WHAT naming
# the Debian package PACKAGE, or under CI=true a FAIL for the tools CI
# installs (.ci/run: python3, chromium, mpirun).  Returns 0 if it is there.
need() { # TOOL PACKAGE WHAT
    command -v "$1" >/dev/null 2>&1 && return 0
    case $1 in
    python3 | chromium | mpirun | mpicc | clang-format | */chromium)
        if [ "${CI:-}" = true ]; then
            fail "$GROUP: $3: $1 is missing, and CI=true: .ci/run installs it (apt-get install $2)"
            return 1
        fi
        ;;
    esac
    skip "$3" "$1 not found (apt-get install $2)"
    return 1
}

# Whether the checks can run under valgrind when VALGRIND=1 asks for it.
VG=
if [ "${VALGRIND:-0}" = 1 ]; then
    if command -v valgrind >/dev/null 2>&1; then
        VG="valgrind --error-exitcode=99 --leak-check=full -q --suppressions=$(pwd)/tests/valgrind.supp"
    else
        skip "valgrind (VALGRIND=1), the checks run without it" \
            "valgrind not found (apt-get install valgrind)"
        VALGRIND=0
        export VALGRIND
    fi
fi

have_python=0
command -v python3 >/dev/null 2>&1 && have_python=1

# Whether PROGRAM was built with AddressSanitizer (make asan).
sanitized() { nm "$1" 2>/dev/null | grep -qi __asan_init; }

# Fails and ends the script unless every FILE is built (a program
# executable, a library there): the checks below need them.
need_built() { # FILE...
    for _f in "$@"; do
        if [ ! -x "$_f" ] && { [ "${_f%.a}" = "$_f" ] || [ ! -f "$_f" ]; }; then
            fail "$_f is not built (make $_f): no checks of $GROUP run"
            summary
        fi
    done
}

# ----------------------------------------------------------------- checks

# PASS if the command "$@" succeeds, else FAIL; the label comes first.  For
# the presence of a thing (a line in a file, a file); values are compared
# with check_eq.
check() { # LABEL COMMAND...
    _label=$1
    shift
    if "$@"; then pass "$_label"; else fail "$_label"; fi
}

# PASS if OBSERVED is the string EXPECTED; prints both.
check_eq() { # LABEL OBSERVED EXPECTED
    if [ "$2" = "$3" ]; then
        pass "$1 (observed $2, expected $3)"
    else
        fail "$1 (observed $2, expected $3)"
    fi
}

# PASS if grep finds PATTERN in FILE; a FAIL shows the file.
check_grep() { # LABEL PATTERN FILE
    if grep -q -- "$2" "$3"; then
        pass "$1"
    else
        fail "$1: no line matches '$2' in:"
        show "$3"
    fi
}

# Takes the PASS and FAIL lines another checker wrote to FILE as checks of
# this script: prints FILE and counts them.  A FILE without such a line is
# one failure, "LABEL: the checker printed no result", with FILE shown.
adopt() { # LABEL FILE
    if ! grep -q '^PASS: \|^FAIL: ' "$2"; then
        fail "$1: the checker printed no result"
        show "$2"
        return 1
    fi
    cat "$2"
    npass=$((npass + $(grep -c '^PASS: ' "$2")))
    nfail=$((nfail + $(grep -c '^FAIL: ' "$2")))
}

# Runs the CLI; sets rc, leaves $TMP/stdout and $TMP/stderr.
cli() {
    $VG "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr"
    rc=$?
}

# Runs the CLI with standard output to FILE (/dev/full: a write error);
# sets rc, leaves $TMP/stderr and an empty $TMP/stdout.
cli_to() { # FILE ARGS...
    _out=$1
    shift
    $VG "$BIN" "$@" >"$_out" 2>"$TMP/stderr" </dev/null
    rc=$?
    : >"$TMP/stdout"
}

# After a block that wrote to $TMP/why what is wrong (nothing if all
# holds): PASS "PASS_LABEL" (LABEL if not given), or FAIL "LABEL" with the
# reasons shown under it.
judge() { # LABEL [PASS_LABEL]
    if [ -s "$TMP/why" ]; then
        fail "$1"
        show "$TMP/why"
    else
        pass "${2:-$1}"
    fi
}

# After cli: the exit status is RC, stdout is empty (or, with "out", not
# empty) and stderr matches the grep pattern PATTERN (if given).
expect() { # RC empty|out PATTERN LABEL
    {
        [ "$rc" -eq "$1" ] || echo "exit status $rc, expected $1"
        if [ "$2" = out ]; then
            [ -s "$TMP/stdout" ] || echo "stdout is empty, expected output"
        else
            [ -s "$TMP/stdout" ] && echo "stdout is not empty, expected nothing"
        fi
        if [ -n "$3" ] && ! grep -q -- "$3" "$TMP/stderr"; then
            echo "stderr does not match '$3':"
            head -n 5 "$TMP/stderr"
        fi
    } >"$TMP/why"
    judge "$4" \
        "$4 (observed exit $rc, expected $1${3:+; stderr matches '$3'})"
}

# After cli: the exit status is RC, stdout is empty and stderr is exactly
# the lines MESSAGE.
expect_error() { # RC MESSAGE LABEL
    printf '%s\n' "$2" >"$TMP/experr"
    {
        [ "$rc" -eq "$1" ] || echo "exit status $rc, expected $1"
        [ -s "$TMP/stdout" ] && echo "stdout is not empty, expected nothing"
        if ! cmp -s "$TMP/experr" "$TMP/stderr"; then
            echo "stderr:   $(head -n 3 "$TMP/stderr")"
            echo "expected: $2"
        fi
    } >"$TMP/why"
    judge "$3" "$3 (observed exit $rc and the message, expected exit $1 and: ${2%%
*})"
}

# After cli: stdout against the reference file REFERENCE with numdiff
# (numbers to REL relative, ABS absolute, everything else exactly); the exit
# status must be 0 or 1 (a result written).
golden() { # LABEL REFERENCE
    if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
        fail "$1: exit status $rc, expected 0 or 1"
        show "$TMP/stderr"
    elif [ ! -f "$2" ]; then
        fail "$1: no reference $2 (make one with scripts/update_refs.sh)"
    elif "$NUMDIFF" -r "$REL" -a "$ABS" "$2" "$TMP/stdout" >"$TMP/diff" 2>&1; then
        pass "$1 matches $2 (numbers to $REL relative, $ABS absolute)"
    else
        fail "$1 differs from $2 (expected against observed):"
        show "$TMP/diff"
    fi
}

# The number after `"KEY": ` on a line of its own in a JSON output.
json_count() { # KEY FILE
    sed -n "s/^  \"$1\": \([0-9][0-9]*\),\$/\1/p" "$2"
}

# What is wrong with the CSV table FILE: its header line is HEADER and it
# has ROWS rows; prints nothing if both hold.
csv_check() { # FILE HEADER ROWS
    if [ ! -f "$1" ]; then
        echo "missing $1"
    elif [ "$(head -n 1 "$1")" != "$2" ]; then
        echo "$1: header is '$(head -n 1 "$1")', expected '$2'"
    elif [ "$(($(wc -l <"$1") - 1))" -ne "$3" ]; then
        echo "$1: $(($(wc -l <"$1") - 1)) rows, expected $3"
    fi
}

# PASS if the JSON document FILE parses (python3's json module).
check_json() { # LABEL FILE
    if python3 -m json.tool "$2" >/dev/null 2>"$TMP/json.err"; then
        pass "$1"
    else
        fail "$1: not valid JSON"
        show "$TMP/json.err"
    fi
}

# Runs `tensegrity CMD PROBLEM --json ARGS...` and checks every state the
# document reports with BUILD/check_states (tests/check_states.c: the
# virtual-work residual on every free coordinate, the gauge's included,
# against the solver's tolerance).  A command that reports no state (exit
# above 1 or no output) must say why on stderr.
check_states() { # CMD PROBLEM ARGS...
    _cmd=$1 _p=$2
    shift 2
    cli "$_cmd" "$_p" --json "$@" </dev/null
    if [ "$rc" -gt 1 ] || [ ! -s "$TMP/stdout" ]; then
        if [ -s "$TMP/stderr" ]; then
            pass "$_cmd $_p: no state reported (exit $rc, $(head -c 60 "$TMP/stderr" | tr '\n' ' ')...)"
        else
            fail "$_cmd $_p: exit $rc with no output and no message"
        fi
        return
    fi
    cp "$TMP/stdout" "$TMP/states.json"
    if $VG "$BUILD/check_states" "$_p" "$TMP/states.json" >"$TMP/check" 2>&1; then
        pass "$_cmd $_p: $(sed -n 's/^PASS: [^:]*: //p' "$TMP/check" | head -n 1)"
    else
        fail "$_cmd $_p: a reported state fails the independent residual"
        show "$TMP/check"
    fi
}

# Starts `BIN ARGS...` in the background (stdout $TMP/int.out, stderr
# $TMP/int.err), sends it SIGNAL after SECONDS, waits; sets rc.
interrupt() { # SIGNAL SECONDS ARGS...
    _sig=$1 _secs=$2
    shift 2
    "$BIN" "$@" >"$TMP/int.out" 2>"$TMP/int.err" </dev/null &
    ipid=$!
    sleep "$_secs"
    kill -"$_sig" "$ipid" 2>/dev/null
    wait "$ipid"
    rc=$?
}

# ------------------------------------------------ pages in headless Chromium
# The lines of <pre id="ID"> in a page dumped by --dump-dom, entities decoded.
page_lines() { # ID DOM
    sed -n "/<pre id=\"$1\"/,/<\/pre>/p" "$2" |
        sed -e "s/.*<pre id=\"$1\"[^>]*>//" -e 's/<\/pre>.*//' \
            -e 's/&gt;/>/g' -e 's/&lt;/</g' -e 's/&quot;/"/g' -e 's/&amp;/\&/g'
}
# Each PASS: or FAIL: line of FILE as a check of this script, after WHAT.
page_checks() { # WHAT FILE
    while IFS= read -r line; do
        case $line in
        PASS:*) pass "$1:${line#PASS:}" ;;
        FAIL:*) fail "$1:${line#FAIL:}" ;;
        esac
    done <"$2"
}
# Headless Chromium ($CHROMIUM, default /usr/bin/chromium) with a fresh
# profile, at most 90 s.
browser() { # ARGS...
    profile=$(mktemp -d "$TMP/chromium.XXXXXX")
    timeout 90 "${CHROMIUM:-/usr/bin/chromium}" --headless --no-sandbox --disable-gpu --disable-background-networking \
        --disable-component-update --disable-sync --no-first-run --user-data-dir="$profile" \
        --enable-logging=stderr --v=0 "$@"
}
