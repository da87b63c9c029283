#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark (not a test) of `tensegrity path` on large prisms
# (docs/path.md, "Large structures"): for each N, the problem of
# scripts/path_prism.sh (40 N down shared among the tops: a path to the
# family's fold), one run of `tensegrity path FILE --stats` under
# /usr/bin/time -v; prints N, the points, the path's in-process time (ms,
# from --stats), the process's user CPU (s) and its peak RSS (MB).
# Usage: bench_path_scale.sh BUILD N...
build=${1:?usage: bench_path_scale.sh BUILD N...}
shift
tmp=${TMPDIR:-/tmp}/bench_path_scale.$$
mkdir -p "$tmp" || exit 2
trap 'rm -rf "$tmp"' EXIT
printf 'n\tpoints\tpath_ms\tuser_s\tpeak_rss_mb\n'
for n in "$@"; do
    sh "$(dirname "$0")/path_prism.sh" "$n" >"$tmp/p.json" || exit 2
    /usr/bin/time -v "$build/tensegrity" path "$tmp/p.json" --stats >/dev/null 2>"$tmp/err"
    awk -v n="$n" '
        /^stats:/ { for (i = 1; i <= NF; i++) { if ($i == "path") ms = $(i + 1); if ($i == "points,") pts = $(i - 1) } }
        /User time/ { user = $NF }
        /Maximum resident/ { rss = $NF / 1024 }
        END { printf "%s\t%s\t%s\t%s\t%.1f\n", n, pts, ms, user, rss }' "$tmp/err"
done
