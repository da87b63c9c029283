#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmarks (not tests): median in-process time of each bundled problem's
# whole load path, and median whole-process time of `tensegrity solve`.
# Usage: make bench, or sh scripts/bench.sh [BUILD_DIR] [REPS] after
# make build/bench_path
set -e
BUILD=${1:-build}
REPS=${2:-201}
echo "# $(date -u +%Y-%m-%d) $(uname -m), $(nproc) cores, median of $REPS runs"
"$BUILD/bench_path" "$BUILD/tensegrity" "$REPS" problems/*.json
echo
echo "# every backend on every bundled problem (median of 21 runs)"
"$BUILD/bench_backends" 21 problems/*.json
