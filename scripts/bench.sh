#!/bin/sh
# Benchmarks (not tests): median in-process time of each bundled problem's
# whole load path, and median whole-process time of `tensegrity solve`.
# Usage: sh scripts/bench.sh [BUILD_DIR] [REPS]   (make bench)
set -e
BUILD=${1:-build}
REPS=${2:-201}
cc -O2 -std=c11 -D_DEFAULT_SOURCE -Iinclude -o "$BUILD/bench_path" scripts/bench_path.c \
   "$BUILD/libtensegrity.a" $(pkg-config --libs gsl libcjson) -lm
echo "# $(date -u +%Y-%m-%d) $(uname -m), $(nproc) cores, median of $REPS runs"
"$BUILD/bench_path" "$BUILD/tensegrity" "$REPS" problems/*.json
