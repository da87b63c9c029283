/* SPDX-License-Identifier: MIT */
/* Benchmark (not a test) of the statics module (docs/statics.md, Speed):

     bench_statics [REPEATS [GSL_REPEATS]]

   1. Equilibrium-matrix analysis of a 1,000-member structure: a tower of
      33 stages of 10-strut prisms, each stage's top ring the next one's
      bottom ring (340 nodes, 10 ring ties at the base and 30 members per
      stage: 10 bars, 10 vertical ties, 10 ring ties), free-standing, so
      that A is 1020 x 1000.  Times the whole tsg_eqmat_analyse (median of
      REPEATS, default 5), and on the same A LAPACK's dgesdd alone (all
      vectors, and values only) and GSL's gsl_linalg_SV_decomp (one-sided
      Golub-Reinsch: thin U and V; median of GSL_REPEATS, default 3).
   2. Force density form-finding of a 100,800-member net: 225 x 225 nodes,
      the boundary fixed on z = 0.3 (x^2 - y^2) + 0.2 x y over the unit
      square, every density 1; the interior is then the discrete harmonic
      function of the same formula (tests/test_statics.c), against which
      the result's error is reported.  Times tsg_formfind (CHOLMOD's sparse
      LDL^T; median of REPEATS).
   Prints the medians, the counts, the errors and the peak resident memory. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "bench_util.h"
#include "statics/statics_impl.h"
#include "tsg_statics.h"

#define STAGES 33
#define NP 10
#define GRID 225

/* The tower: ring s (0..STAGES) of NP nodes at height 1.1 s, rotated by
   (pi/2 - pi/NP) s; stage s joins ring s to ring s + 1. */
static void tower(double *xyz, size_t *ends, size_t *b)
{
    const double alpha = M_PI / 2 - M_PI / NP;
    size_t s, i, m = 0;
    for (s = 0; s <= STAGES; s++)
        for (i = 0; i < NP; i++) {
            double a = 2 * M_PI * (double)i / NP + alpha * (double)s;
            xyz[3 * (s * NP + i)] = cos(a);
            xyz[3 * (s * NP + i) + 1] = sin(a);
            xyz[3 * (s * NP + i) + 2] = 1.1 * (double)s;
        }
    for (i = 0; i < NP; i++)
        ends[2 * m] = i, ends[2 * m + 1] = (i + 1) % NP, m++;
    for (s = 0; s < STAGES; s++)
        for (i = 0; i < NP; i++) {
            size_t lo = s * NP, hi = (s + 1) * NP;
            ends[2 * m] = hi + i, ends[2 * m + 1] = hi + (i + 1) % NP, m++; /* top ring */
            ends[2 * m] = lo + i, ends[2 * m + 1] = hi + i, m++;            /* vertical */
            ends[2 * m] = lo + i, ends[2 * m + 1] = hi + (i + 1) % NP, m++; /* bar */
        }
    *b = m;
}

static void bench_eqmat(int reps, int gsl_reps)
{
    enum { N = (STAGES + 1) * NP };
    static double xyz[3 * N];
    static size_t ends[2 * 1000];
    double t[64], tc[64], tsvd[64], tval[64], tgsl[64], csvd[64], cval[64], cgsl[64];
    size_t b, nf;
    int r;
    tsg_framework fw;
    tsg_eqmat *e = NULL;
    char d[256];
    const tsg_eqmat_counts *c;
    double *a, *s, *U, *VT;
    tower(xyz, ends, &b);
    fw.nnodes = N;
    fw.xyz = xyz;
    fw.nmembers = b;
    fw.ends = ends;
    fw.fixed = NULL;
    for (r = 0; r < reps; r++) {
        double t0 = now(), c0 = cpu();
        tsg_eqmat_free(e);
        if (tsg_eqmat_analyse(&fw, NULL, &e, d, sizeof d) != TSG_OK) {
            fprintf(stderr, "bench_statics: tsg_eqmat_analyse failed: %s\n", d);
            exit(1);
        }
        t[r] = now() - t0;
        tc[r] = cpu() - c0;
    }
    c = tsg_eqmat_summary(e);
    nf = c->nfree;
    printf("equilibrium matrix: tower of %d stages of %d-strut prisms, %zu nodes, %zu members, "
           "A %zu x %zu\n",
           STAGES, NP, (size_t)N, b, nf, b);
    printf("  counts: rank %zu, s %zu, m %zu, r %zu, b - 3j + c + r = %ld (s - m = %ld); "
           "singular values: least nonzero %.3g, largest zero %.3g, tolerance %.3g\n",
           c->rank, c->nselfstress, c->nmechanisms, c->nrigid, c->maxwell,
           (long)c->nselfstress - (long)c->nmechanisms, c->sigma_min_nonzero, c->sigma_max_zero,
           c->rank_tol);
    printf("  tsg_eqmat_analyse: median %.3f s wall, %.3f s CPU over %d runs\n", median(t, reps),
           median(tc, reps), reps);
    a = malloc(nf * b * sizeof *a);
    s = malloc(b * sizeof *s);
    U = malloc(b * b * sizeof *U);
    VT = malloc(nf * nf * sizeof *VT);
    for (r = 0; r < reps; r++) {
        double t0, c0;
        memcpy(a, tsg_eqmat_matrix(e), nf * b * sizeof *a);
        t0 = now(), c0 = cpu();
        tsg_lapack_svd('A', b, nf, a, s, U, VT);
        tsvd[r] = now() - t0, csvd[r] = cpu() - c0;
        memcpy(a, tsg_eqmat_matrix(e), nf * b * sizeof *a);
        t0 = now(), c0 = cpu();
        tsg_lapack_svd('N', b, nf, a, s, NULL, NULL);
        tval[r] = now() - t0, cval[r] = cpu() - c0;
    }
    printf("  on the same A, LAPACK dgesdd with all vectors (U %zu x %zu, V^T %zu x %zu): median "
           "%.3f s wall, %.3f s CPU; values only: %.3f s wall, %.3f s CPU\n",
           b, b, nf, nf, median(tsvd, reps), median(csvd, reps), median(tval, reps),
           median(cval, reps));
    gsl_set_error_handler_off();
    for (r = 0; r < gsl_reps; r++) {
        gsl_matrix *A = gsl_matrix_alloc(nf, b), *V = gsl_matrix_alloc(b, b);
        gsl_vector *S = gsl_vector_alloc(b), *w = gsl_vector_alloc(b);
        double t0, c0;
        memcpy(A->data, tsg_eqmat_matrix(e), nf * b * sizeof *a); /* row-major nf x b */
        t0 = now(), c0 = cpu();
        gsl_linalg_SV_decomp(A, V, S, w);
        tgsl[r] = now() - t0, cgsl[r] = cpu() - c0;
        gsl_matrix_free(A);
        gsl_matrix_free(V);
        gsl_vector_free(S);
        gsl_vector_free(w);
    }
    if (gsl_reps > 0)
        printf("  GSL gsl_linalg_SV_decomp (thin U %zu x %zu, V): median %.3f s wall, %.3f s CPU "
               "over %d runs\n",
               nf, b, median(tgsl, gsl_reps), median(cgsl, gsl_reps), gsl_reps);
    free(a);
    free(s);
    free(U);
    free(VT);
    tsg_eqmat_free(e);
}

static void bench_formfind(int reps)
{
    const size_t k = GRID, n = k * k, b = 2 * k * (k - 1);
    double *xyz = malloc(3 * n * sizeof *xyz), *q = malloc(b * sizeof *q), t[64], err = 0;
    size_t *ends = malloc(2 * b * sizeof *ends), i, j, m = 0;
    unsigned char *fix = malloc(n);
    tsg_formfind_info info;
    char d[256];
    int r;
    for (j = 0; j < k; j++)
        for (i = 0; i < k; i++) {
            size_t p = j * k + i;
            if (i + 1 < k)
                ends[2 * m] = p, ends[2 * m + 1] = p + 1, q[m++] = 1;
            if (j + 1 < k)
                ends[2 * m] = p, ends[2 * m + 1] = p + k, q[m++] = 1;
        }
    double tc[64];
    for (r = 0; r < reps; r++) {
        double t0, c0;
        for (j = 0; j < k; j++)
            for (i = 0; i < k; i++) {
                size_t p = j * k + i;
                double x = (double)i / (double)(k - 1), y = (double)j / (double)(k - 1);
                fix[p] = i == 0 || j == 0 || i == k - 1 || j == k - 1;
                xyz[3 * p] = x, xyz[3 * p + 1] = y;
                xyz[3 * p + 2] = fix[p] ? 0.3 * (x * x - y * y) + 0.2 * x * y : 0;
            }
        t0 = now();
        c0 = cpu();
        if (tsg_formfind(n, b, ends, q, fix, NULL, xyz, &info, d, sizeof d) != TSG_OK) {
            fprintf(stderr, "bench_statics: tsg_formfind failed: %s\n", d);
            exit(1);
        }
        t[r] = now() - t0;
        tc[r] = cpu() - c0;
    }
    for (j = 0; j < k; j++)
        for (i = 0; i < k; i++) {
            size_t p = j * k + i;
            double x = (double)i / (double)(k - 1), y = (double)j / (double)(k - 1);
            err = fmax(err, fabs(xyz[3 * p + 2] - (0.3 * (x * x - y * y) + 0.2 * x * y)));
            err = fmax(err, fmax(fabs(xyz[3 * p] - x), fabs(xyz[3 * p + 1] - y)));
        }
    printf("force density: %zu x %zu net, %zu nodes (%zu free), %zu members\n", k, k, n, info.nfree,
           b);
    printf("  tsg_formfind (%s): median %.3f s wall, %.3f s CPU over %d runs; largest error "
           "against the discrete harmonic solution %.3g; relative imbalance %.3g\n",
           info.sparse ? "CHOLMOD" : "dense", median(t, reps), median(tc, reps), reps, err,
           info.imbalance);
    free(xyz);
    free(q);
    free(ends);
    free(fix);
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 5, gsl_reps = argc > 2 ? atoi(argv[2]) : 3;
    if (reps < 1 || reps > 64 || gsl_reps < 0 || gsl_reps > 64) {
        fprintf(stderr, "usage: bench_statics [REPEATS [GSL_REPEATS]] (1..64, 0..64)\n");
        return 2;
    }
    bench_eqmat(reps, gsl_reps);
    bench_formfind(reps);
    printf("peak resident memory: %.0f MB\n", peak_mb());
    return 0;
}
