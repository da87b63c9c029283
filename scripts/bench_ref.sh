#!/bin/sh
# SPDX-License-Identifier: MIT
# Benchmark (not a test): the library against the specialised reference
# solver of scripts/ref_prism.c on the same load paths (docs/benchmarks.md,
# "The reference solver"), in ROUNDS interleaved rounds -- each round runs
# every case of both once, so that a slow spell of the shared machine falls
# on both -- reporting the median and the range over the rounds of each
# time and of the ratio library / reference:
#
# 1. in-process, Examples 1-3: the median wall time of the whole load path
#    (Yin and every step) of `ref_prism --reps R`, against build/bench_path's
#    tsg_solve() with the output list empty (core_us: Yin, the steps and the
#    core verification every state gets) and its solver's share of the full
#    run (solve_us);
# 2. in-process, prisms of N struts (scripts/bench_scale.c's family): CPU
#    time of the 10-step path without Yin and per strut per Newton
#    iteration, and the peak resident memory of each process
#    (`ref_prism --reps R prism N`, `bench_scale N R`: the sparse backend
#    alone, at its ftol = 1e-9);
# 3. whole processes, paired A B A B (scripts/bench_spawn.c): `tensegrity
#    solve PROBLEM` (the default report) against `ref_prism PROBLEM` (which
#    prints its final state as JSON) for the examples; for the prisms
#    `tensegrity solve --output none` with solver.ftol = 1e-9 (the default
#    report's contact check is quadratic in this family, docs/scaling.md).
#
#   sh scripts/bench_ref.sh [BUILD [ROUNDS [N ...]]]    (make bench-ref)
#
# If hyperfine is installed it also times the examples' whole processes
# (not interleaved: a cross-check only).
BUILD=${1:-build}
ROUNDS=${2:-7}
[ $# -ge 2 ] && shift 2 || shift $#
NS=${*:-1000 10000 100000}
REF=$BUILD/ref_prism
BIN=$BUILD/tensegrity
for x in "$REF" "$BIN" "$BUILD/bench_path" "$BUILD/bench_scale" "$BUILD/bench_spawn"; do
    [ -x "$x" ] || { echo "bench_ref.sh: $x is not built (make bench-ref)" >&2; exit 2; }
done
command -v python3 >/dev/null 2>&1 || { echo "bench_ref.sh: python3 is needed" >&2; exit 2; }
TMP=$(mktemp -d "${TMPDIR:-/tmp}/tsg-bench-ref.XXXXXX") || exit 2
trap 'rm -rf "$TMP"' EXIT
trap 'exit 2' INT TERM
EX="example1 example2 example3"

echo "# $(date -u +%Y-%m-%d) $(uname -m), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg); $ROUNDS interleaved rounds"
for n in $NS; do
    "$REF" --problem-json --lib-ftol 1e-9 prism "$n" >"$TMP/prism$n.json"
done
r=1
while [ "$r" -le "$ROUNDS" ]; do
    for e in $EX; do
        "$REF" --reps 101 "$e" | tail -n 1 >>"$TMP/ref_$e"
    done
    "$BUILD/bench_path" "$BIN" 101 problems/example1.json problems/example2.json \
        problems/example3.json | grep '^problems/' >>"$TMP/lib_examples"
    for n in $NS; do
        reps=5
        [ "$n" -ge 10000 ] && reps=3
        [ "$n" -ge 100000 ] && reps=1
        "$REF" --reps "$reps" prism "$n" | tail -n 1 >>"$TMP/ref_prism$n"
        "$BUILD/bench_scale" "$n" "$reps" >>"$TMP/lib_prism$n" 2>/dev/null
    done
    r=$((r + 1))
done
# whole processes, paired
for e in $EX; do
    "$BUILD/bench_spawn" 21 2 "$e" -- "$BIN" solve "problems/$e.json" -- "$REF" "$e" >>"$TMP/proc"
done
for n in $NS; do
    runs=$ROUNDS
    [ "$n" -ge 100000 ] && runs=3
    "$BUILD/bench_spawn" "$runs" 1 "prism$n" -- "$BIN" solve "$TMP/prism$n.json" --output none -- \
        "$REF" prism "$n" >>"$TMP/proc"
done

python3 - "$TMP" "$NS" <<'EOF'
import os, statistics as st, sys
tmp, ns = sys.argv[1], sys.argv[2].split()

def rng(v, f="%.3g"):
    return (f + " (" + f + "-" + f + ")") % (st.median(v), min(v), max(v))

def rows(name):
    return [l.split() for l in open(os.path.join(tmp, name)) if l.strip()]

print("\n## In-process, the thesis' examples (wall us, median over the rounds (range))\n")
print("| problem | reference us | iterations | final rel. residual | library core us | library solve us | core / ref | solve / ref |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
lib = {}
for l in rows("lib_examples"):
    lib.setdefault(l[0].split("/")[-1][:-5], []).append(l)
for e in ("example1", "example2", "example3"):
    R = rows("ref_" + e)
    ref = [float(x[9]) for x in R]
    core = [float(x[6]) for x in lib[e]]
    solve = [float(x[3]) for x in lib[e]]
    print("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
        e, rng(ref), R[0][5], R[-1][16], rng(core), rng(solve),
        rng([c / r for c, r in zip(core, ref)], "%.2f"),
        rng([s / r for s, r in zip(solve, ref)], "%.2f")))

print("\n## In-process, prisms: the 10-step path without Yin (CPU), per strut per Newton iteration, peak memory\n")
print("| n | ref ms | ref its | ref ns/strut/it | ref final rel. | ref MB | lib ms | lib its | lib ns/strut/it | lib MB | path lib/ref | per-iteration lib/ref | memory lib/ref |")
print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
for n in ns:
    R, L = rows("ref_prism" + n), rows("lib_prism" + n)
    rp = [float(x[13]) / 1e3 for x in R]
    ri = [float(x[15]) for x in R]
    lp = [float(x[5]) for x in L]
    li = [float(x[7]) for x in L]
    rm, lm = float(R[-1][19]), float(L[-1][10])
    print("| %s | %s | %s | %s | %s | %.1f | %s | %s | %s | %.1f | %s | %s | %.1f |" % (
        n, rng(rp), R[0][5], rng(ri, "%.0f"), R[-1][16], rm, rng(lp), L[0][3], rng(li, "%.0f"),
        lm, rng([a / b for a, b in zip(lp, rp)], "%.2f"),
        rng([a / b for a, b in zip(li, ri)], "%.2f"), lm / rm))

print("\n## Whole processes, paired A B A B: A = tensegrity solve, B = ref_prism (wall ms: median (min-max); CPU ms; peak MB)\n")
print("| case | library wall | library CPU | library MB | reference wall | reference CPU | reference MB | wall A/B | CPU A/B |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
for l in rows("proc"):
    v = l[1:]
    print("| %s | %s (%s-%s) | %s | %s | %s (%s-%s) | %s | %s | %s (%s-%s) | %s |%s" % (
        l[0], v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12],
        v[13], " " + " ".join(v[14:]) if len(v) > 14 else ""))
EOF

if command -v hyperfine >/dev/null 2>&1; then
    echo
    echo "# hyperfine (not interleaved; a cross-check of the whole-process times)"
    for e in $EX; do
        hyperfine -N --warmup 3 --runs 50 "$BIN solve problems/$e.json" "$REF $e" 2>&1 |
            grep -E 'Time|±|faster' || true
    done
fi
