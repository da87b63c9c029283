#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark of tensegrity explore (not a test): starts per second per core
# for prisms of n = 3, 6 and 12 struts like the thesis' Example 1, and the
# number of distinct equilibria against the number of starts (a saturation
# curve) for Example 1.  Prints Markdown tables for docs/explore.md.
#
#   sh scripts/bench_explore.sh [BUILD]          (BUILD defaults to build)
#
# "Per core" is starts per CPU second of the process (user + system time,
# clock_gettime(CLOCK_PROCESS_CPUTIME_ID), from --stats): it does not depend
# on what else the machine runs, while the wall-clock rate does.
BUILD=${1:-build}
cd "$(dirname "$0")/.." || exit 2
BIN=$BUILD/tensegrity
[ -x "$BIN" ] || { echo "bench_explore: $BIN is not built (make)" >&2; exit 2; }
TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsg-bench-explore.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT

# n-strut prisms with Example 1's stiffnesses, lateral ties and 10 N on every
# top; the free lengths of the top and bottom ties scaled by
# sin(pi/n)/sin(pi/3), so that the radii stay near Example 1's.
prism() { # N FILE
    awk -v n="$1" 'BEGIN {
        pi = atan2(0, -1); r = sin(pi / n) / sin(pi / 3)
        printf "{\n  \"source\": \"scripts/bench_explore.sh: a %d-strut prism like Example 1 (Section 4.3), top and bottom free lengths scaled by sin(pi/n)/sin(pi/3)\",\n", n
        printf "  \"prism\": {\"n\": %d, \"strut_length\": 100,\n", n
        printf "            \"top\": {\"k\": 0.5, \"free_length\": %.6f},\n", 35 * r
        printf "            \"bottom\": {\"k\": 0.3, \"free_length\": %.6f},\n", 52 * r
        printf "            \"lateral\": {\"k\": 1, \"free_length\": 80}},\n"
        printf "  \"loads\": [{\"strut\": \"all\", \"force\": [0, 0, -10], \"at\": 100}],\n"
        printf "  \"steps\": 1\n}\n" }' >"$2"
}

# One row: starts, wall s, starts/s, starts per cpu second, converged,
# distinct, iterations per start.
run() { # PROBLEM STARTS THREADS LABEL [OPTIONS...]
    rp=$1 rn=$2 rt=$3 label=$4
    shift 4
    "$BIN" explore "$rp" --starts "$rn" --threads "$rt" --seed 1 --json --stats --no-progress "$@" \
        >"$TMP/out.json" 2>"$TMP/err" || { cat "$TMP/err" >&2; return 1; }
    conv=$(sed -n 's/^  "converged": \([0-9]*\),$/\1/p' "$TMP/out.json")
    dist=$(sed -n 's/^  "count": \([0-9]*\),$/\1/p' "$TMP/out.json")
    sed -n 's/.*explore \([0-9.]*\) ms .*), \([0-9]*\) starts, \([0-9]*\) starts\/s, cpu \([0-9.]*\) s, \([0-9]*\) starts per cpu second, [0-9]* threads, \([0-9]*\) iterations.*/\2 \1 \3 \5 \6/p' \
        "$TMP/err" | { read -r s ms rate cpurate its
        printf '| %s | %s | %s | %.2f | %s | **%s** | %.1f | %s | %s |\n' "$label" "$rt" "$s" \
            "$(echo "$ms / 1000" | bc -l)" "$rate" "$cpurate" "$(echo "$its / $s" | bc -l)" \
            "$conv" "$dist"; }
}

NEAR="--eps-range -45,45 --beta-range -45,45 --base-radius 0.1"
echo "Starts per second (seed 1; at most 30 Newton iterations per start; 'full': the"
echo "default starts, angles over their whole range and bases within 0.25 strut lengths;"
echo "'near': $NEAR):"
echo
echo "| problem | threads | starts | wall s | starts/s | starts per cpu second | iterations per start | converged | distinct |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for n in 3 6 12; do
    prism "$n" "$TMP/prism$n.json"
    case $n in 3) N=20000 ;; 6) N=5000 ;; *) N=2000 ;; esac
    run "$TMP/prism$n.json" "$N" 1 "n = $n prism, full"
    # shellcheck disable=SC2086
    run "$TMP/prism$n.json" "$N" 1 "n = $n prism, near" $NEAR
done
run "$TMP/prism3.json" 20000 2 "n = 3 prism, full"
run problems/example3.json 2000 1 "problems/example3.json (n = 6, bases fixed), full"

# Saturation: the entries of one run of N starts are the distinct equilibria
# of its first M starts for every M < N, the ones with first_start < M
# (the merge is in start order), so one run gives the whole curve.
N=64000
"$BIN" explore problems/example1.json --starts $N --seed 1 --json --no-progress >"$TMP/sat.json" || exit 1
echo
echo "Distinct equilibria of problems/example1.json (10 N on every top) against the number"
echo "of starts (seed 1, default options; one run of $N starts):"
echo
echo "| starts | distinct | of them valid tensegrities | modulo cyclic symmetry |"
echo "| --- | --- | --- | --- |"
"$BIN" explore problems/example1.json --starts $N --seed 1 --symmetry cyclic --json --no-progress >"$TMP/satsym.json" || exit 1
for m in 250 500 1000 2000 4000 8000 16000 32000 64000; do
    d=$(awk -v m="$m" '/^      "first_start": / { gsub(/[^0-9]/, "", $2); if ($2 + 0 < m) c++ } END { print c + 0 }' "$TMP/sat.json")
    v=$(awk -v m="$m" '/^      "valid": / { v = ($2 ~ /true/) } /^      "first_start": / { gsub(/[^0-9]/, "", $2); if ($2 + 0 < m && v) c++ } END { print c + 0 }' "$TMP/sat.json")
    s=$(awk -v m="$m" '/^      "first_start": / { gsub(/[^0-9]/, "", $2); if ($2 + 0 < m) c++ } END { print c + 0 }' "$TMP/satsym.json")
    echo "| $m | $d | $v | $s |"
done
