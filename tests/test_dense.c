/* SPDX-License-Identifier: MIT */
/* The small dense LDL^T of src/linalg/dense.c against independent computations:
   the inertia against GSL's symmetric eigenvalues (Sylvester's law of
   inertia), the solution against the residual |A x - b|, and the
   reconstruction P A P^T = L D L^T, on seeded random symmetric matrices
   (definite, indefinite, with 2x2 pivots forced by a zero diagonal, and
   singular); the symmetric eigenvalues of tsg_symm_eigenvalues and the
   projection of tsg_project_out against GSL's eigenvalues and QR. */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_rng.h>

#include "linalg/dense.h"
#include "test.h"

#define NMAX 40

static void random_symmetric(gsl_rng *rng, size_t n, int kind, double *a);

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

/* GSL's eigenvalues of the n x n symmetric a (kept), ascending, into ev. */
static void gsl_eigenvalues(const double *a, size_t n, double *ev)
{
    static double c[40 * 40];
    gsl_eigen_symm_workspace *ws = gsl_eigen_symm_alloc(n);
    gsl_matrix_view m;
    gsl_vector_view v = gsl_vector_view_array(ev, n);
    memcpy(c, a, n * n * sizeof *a);
    m = gsl_matrix_view_array(c, n, n);
    gsl_eigen_symm(&m.matrix, &v.vector, ws);
    gsl_eigen_symm_free(ws);
    qsort(ev, n, sizeof *ev, cmp_double);
}

/* tsg_symm_eigenvalues on a copy of a, ascending, against GSL's: both are
   backward stable, so by Weyl's inequality they differ by a small multiple
   of n eps |A|.  Returns the largest difference relative to |A|, or -1 if
   the iteration failed. */
static double eigen_error(const double *a, size_t n)
{
    static double c[40 * 40], work[3 * 40], mine[40], ref[40];
    double big = 0, err = 0;
    size_t i;
    memcpy(c, a, n * n * sizeof *a);
    if (tsg_symm_eigenvalues(c, n, work, mine) != 0)
        return -1;
    qsort(mine, n, sizeof *mine, cmp_double);
    gsl_eigenvalues(a, n, ref);
    for (i = 0; i < n * n; i++)
        big = fmax(big, fabs(a[i]));
    for (i = 0; i < n; i++)
        err = fmax(err, fabs(mine[i] - ref[i]));
    return big > 0 ? err / big : err;
}

/* The eigenvalues against GSL's on random, structured and badly scaled
   matrices; the projection against GSL's QR. */
static void eigen_tests(gsl_rng *rng)
{
    static double a[40 * 40], t[40 * 8], t2[40 * 8], work[2 * 40], z[40 * 40], b[40 * 40], ev1[40],
        ev2[40];
    const size_t sizes[] = { 1, 2, 3, 5, 9, 12, 16, 40 };
    size_t si, i, j, k;
    int kind;
    for (kind = 0; kind < 4; kind++)
        for (si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
            const size_t n = sizes[si];
            if (kind == 3 && n < 2)
                continue;
            random_symmetric(rng, n, kind, a);
            test_le(eigen_error(a, n), 1e2 * (double)n * 2.2e-16,
                    "kind %d n %zu: eigenvalues = GSL's, relative to |A|", kind, n);
        }
    /* structured: diagonal (already tridiagonal), zero, a triple eigenvalue
       in a rotated basis (H D H with H a Householder reflection), and the
       last scaled by 1e200 and 1e-200 (entries past the range of squares) */
    for (kind = 0; kind < 5; kind++) {
        const size_t n = 12;
        const double scale[5] = { 1, 1, 1, 1e200, 1e-200 };
        static double u[40];
        double nu = 0;
        memset(a, 0, sizeof a);
        if (kind == 0)
            for (i = 0; i < n; i++)
                a[i * n + i] = (double)i - 5.5;
        if (kind >= 2) {
            for (i = 0; i < n; i++) {
                u[i] = 2 * gsl_rng_uniform(rng) - 1;
                nu += u[i] * u[i];
            }
            for (i = 0; i < n; i++)
                u[i] /= sqrt(nu);
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) {
                    double s = 0;
                    for (k = 0; k < n; k++) {
                        /* (I - 2uu^T) D (I - 2uu^T), D = diag(1,1,1,2,..) */
                        double d = k < 3 ? 1.0 : (double)k - 1;
                        s += ((i == k) - 2 * u[i] * u[k]) * d * ((k == j) - 2 * u[k] * u[j]);
                    }
                    a[i * n + j] = scale[kind] * s;
                }
            for (i = 0; i < n; i++) /* exactly symmetric */
                for (j = 0; j < i; j++)
                    a[j * n + i] = a[i * n + j];
        }
        test_le(eigen_error(a, n), 1e2 * (double)n * 2.2e-16,
                "structured matrix %d: eigenvalues = GSL's, relative to |A|", kind);
    }
    a[0] = NAN;
    {
        static double wk[3 * 40];
        double one = NAN, three[9] = { NAN, 0, 0, 0, 1, 0, 0, 0, 2 };
        test_int(tsg_symm_eigenvalues(a, 12, wk, ev1), -1, "a NaN entry is refused");
        /* where the NaN cannot spread: a 1 x 1 and a diagonal matrix */
        test_int(tsg_symm_eigenvalues(&one, 1, wk, ev1), -1, "a 1 x 1 NaN is refused");
        test_int(tsg_symm_eigenvalues(three, 3, wk, ev1), -1, "a NaN on a diagonal is refused");
    }
    /* blocks far below the largest entry: their squares underflow, which
       must neither stall the QR steps nor turn the reflectors into NaN */
    {
        const double sm = 1e-170;
        double tiny_block[9] = { 1, 0, 0, 0, 2 * sm, sm, 0, sm, 2 * sm };
        double tiny_column[9] = { 1, sm, sm, sm, 1, 0, sm, 0, 1 };
        static double wk[3 * 40];
        double ev[3], ref[3];
        int k2;
        gsl_eigenvalues(tiny_block, 3, ref);
        test_int(tsg_symm_eigenvalues(tiny_block, 3, wk, ev), 0,
                 "a block of 1e-170 beside 1: the iteration converges");
        qsort(ev, 3, sizeof *ev, cmp_double);
        for (k2 = 0; k2 < 3; k2++) /* GSL: 1e-170, 3e-170, 1 */
            test_abs(ev[k2], ref[k2], 1e-185, "  eigenvalue %d = GSL's", k2);
        gsl_eigenvalues(tiny_column, 3, ref);
        test_int(tsg_symm_eigenvalues(tiny_column, 3, wk, ev), 0,
                 "a column of 1e-170 below a diagonal of 1: the iteration converges");
        qsort(ev, 3, sizeof *ev, cmp_double);
        for (k2 = 0; k2 < 3; k2++)
            test_abs(ev[k2], ref[k2], 1e-15, "  eigenvalue %d = GSL's (1, 1, 1)", k2);
    }
    /* the projection onto the complement of k columns: the eigenvalues of
       the trailing block against those of Z^T A Z with Z from GSL's QR
       (any orthonormal basis of the complement has the same spectrum) */
    for (si = 2; si < sizeof sizes / sizeof sizes[0]; si++)
        for (k = 1; k <= 3 && k < sizes[si]; k++) {
            const size_t n = sizes[si], r = n - k;
            static double q[40 * 40], tau[8], trail[40 * 40];
            gsl_matrix_view T = gsl_matrix_view_array(t2, n, k), Q, R;
            gsl_vector_view tv = gsl_vector_view_array(tau, k);
            static double rr[40 * 8];
            double big = 0, err = 0;
            random_symmetric(rng, n, 0, a);
            for (i = 0; i < n * k; i++)
                t[i] = t2[i] = 2 * gsl_rng_uniform(rng) - 1;
            gsl_linalg_QR_decomp(&T.matrix, &tv.vector);
            Q = gsl_matrix_view_array(q, n, n);
            R = gsl_matrix_view_array(rr, n, k);
            gsl_linalg_QR_unpack(&T.matrix, &tv.vector, &Q.matrix, &R.matrix);
            for (i = 0; i < r; i++)
                for (j = 0; j < r; j++) {
                    double s = 0;
                    size_t u, v;
                    for (u = 0; u < n; u++)
                        for (v = 0; v < n; v++)
                            s += q[u * n + k + i] * a[u * n + v] * q[v * n + k + j];
                    z[i * r + j] = s;
                }
            for (i = 0; i < r; i++) /* exactly symmetric */
                for (j = 0; j < i; j++)
                    z[j * r + i] = z[i * r + j] = 0.5 * (z[i * r + j] + z[j * r + i]);
            memcpy(b, a, n * n * sizeof *a);
            tsg_project_out(b, n, t, k, work);
            for (i = 0; i < r; i++)
                for (j = 0; j < r; j++)
                    trail[i * r + j] = 0.5 * (b[(k + i) * n + k + j] + b[(k + j) * n + k + i]);
            gsl_eigenvalues(z, r, ev1);
            gsl_eigenvalues(trail, r, ev2);
            for (i = 0; i < n * n; i++)
                big = fmax(big, fabs(a[i]));
            for (i = 0; i < r; i++)
                err = fmax(err, fabs(ev1[i] - ev2[i]));
            test_le(err / big, 1e2 * (double)n * 2.2e-16,
                    "n %zu, %zu columns out: projected spectrum = GSL QR's, relative to |A|", n, k);
        }
    /* the projection does not depend on the scale of the columns: the
       same spectrum for columns scaled by 1e-170 and by 1e160 (where the
       reflectors' beta would underflow or overflow unscaled) */
    {
        const size_t n = 12, kk = 2, r = n - kk;
        const double scales[2] = { 1e-170, 1e160 };
        static double ref_ev[40], trail[40 * 40];
        int sc;
        random_symmetric(rng, n, 0, a);
        for (sc = -1; sc < 2; sc++) {
            double big = 0, err = 0;
            for (i = 0; i < n * kk; i++)
                t[i] = (double)((i * 7919) % 13) - 6.0 + 0.5; /* fixed, independent */
            if (sc >= 0)
                for (i = 0; i < n * kk; i++)
                    t[i] *= scales[sc];
            memcpy(b, a, n * n * sizeof *a);
            tsg_project_out(b, n, t, kk, work);
            for (i = 0; i < r; i++)
                for (j = 0; j < r; j++)
                    trail[i * r + j] = 0.5 * (b[(kk + i) * n + kk + j] + b[(kk + j) * n + kk + i]);
            gsl_eigenvalues(trail, r, sc < 0 ? ref_ev : ev2);
            if (sc < 0)
                continue;
            for (i = 0; i < n * n; i++)
                big = fmax(big, fabs(a[i]));
            for (i = 0; i < r; i++)
                err = fmax(err, fabs(ev2[i] - ref_ev[i]));
            test_le(err / big, 1e2 * (double)n * 2.2e-16,
                    "columns scaled by %g: the same projected spectrum", scales[sc]);
        }
    }
}

static void random_symmetric(gsl_rng *rng, size_t n, int kind, double *a)
{
    size_t i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) {
            double v = 2 * gsl_rng_uniform(rng) - 1;
            a[i * n + j] = a[j * n + i] = v;
        }
    if (kind == 1) /* diagonally dominant: positive definite */
        for (i = 0; i < n; i++)
            a[i * n + i] = (double)n + 1;
    if (kind == 2) /* zero diagonal: Bunch-Kaufman must take 2x2 pivots */
        for (i = 0; i < n; i++)
            a[i * n + i] = 0;
    if (kind == 3 && n >= 2) /* rank one less: last row = first row */
        for (j = 0; j < n; j++) {
            a[(n - 1) * n + j] = a[j];
            a[j * n + n - 1] = a[j];
        }
    if (kind == 3 && n >= 2)
        a[(n - 1) * n + n - 1] = a[0];
}

int main(void)
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    static double a[NMAX * NMAX], f[NMAX * NMAX], e[NMAX * NMAX], d[NMAX], b[NMAX], x[NMAX],
        ev[NMAX];
    size_t swp[NMAX];
    unsigned char blk[NMAX];
    tsg_ldlt_piv piv = { swp, blk };
    const size_t sizes[] = { 1, 2, 3, 5, 9, 12, 16, 40 };
    size_t si, i, j;
    int kind, twos = 0;
    gsl_rng_set(rng, 20261213); /* seeded: reproducible matrices */
    for (kind = 0; kind < 4; kind++)
        for (si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
            const size_t n = sizes[si];
            size_t neg_e = 0, neg_d = 0, zero_e = 0, zero_d = 0;
            double big = 0, res = 0, bnorm = 0, rec = 0, anorm = 0;
            gsl_eigen_symm_workspace *ws = gsl_eigen_symm_alloc(n);
            gsl_matrix_view ev_m;
            gsl_vector_view ev_v = gsl_vector_view_array(ev, n);
            if (kind == 3 && n < 2) {
                gsl_eigen_symm_free(ws);
                continue;
            }
            random_symmetric(rng, n, kind, a);
            memcpy(f, a, n * n * sizeof *a);
            memcpy(e, a, n * n * sizeof *a);
            ev_m = gsl_matrix_view_array(e, n, n);
            gsl_eigen_symm(&ev_m.matrix, &ev_v.vector, ws);
            gsl_eigen_symm_free(ws);
            tsg_ldlt_factor(f, n, piv);
            tsg_ldlt_pivots(f, n, piv, d);
            for (i = 0; i < n; i++) {
                big = fmax(big, fabs(ev[i]));
                twos += blk[i] == 2;
            }
            /* a relative threshold of 1e-10 separates round-off from the
               entries of order 1 of these matrices */
            for (i = 0; i < n; i++) {
                zero_e += fabs(ev[i]) <= 1e-10 * big;
                neg_e += ev[i] < -1e-10 * big;
                zero_d += fabs(d[i]) <= 1e-10 * big;
                neg_d += d[i] < -1e-10 * big;
            }
            test_int((long)neg_d, (long)neg_e,
                     "kind %d n %zu: negative pivots = negative eigenvalues (Sylvester)", kind, n);
            test_int((long)zero_d, (long)zero_e, "kind %d n %zu: zero pivots = zero eigenvalues",
                     kind, n);
            /* P A P^T = L D L^T, rebuilt entry by entry */
            {
                static double L[NMAX * NMAX], D[NMAX * NMAX], pa[NMAX * NMAX];
                size_t p[NMAX], k;
                memset(L, 0, sizeof L);
                memset(D, 0, sizeof D);
                for (i = 0; i < n; i++)
                    p[i] = i;
                for (k = 0; k < n; k++) {
                    size_t t = p[k];
                    p[k] = p[swp[k]];
                    p[swp[k]] = t;
                }
                for (i = 0; i < n; i++) {
                    L[i * n + i] = 1;
                    D[i * n + i] = f[i * n + i];
                    for (j = 0; j < i; j++)
                        if (blk[j] == 2 && i == j + 1)
                            D[i * n + j] = D[j * n + i] = f[i * n + j];
                        else
                            L[i * n + j] = f[i * n + j];
                }
                for (i = 0; i < n; i++)
                    for (j = 0; j < n; j++)
                        pa[i * n + j] = a[p[i] * n + p[j]];
                for (i = 0; i < n; i++)
                    for (j = 0; j < n; j++) {
                        double s = 0;
                        size_t u, v;
                        for (u = 0; u < n; u++)
                            for (v = 0; v < n; v++)
                                s += L[i * n + u] * D[u * n + v] * L[j * n + v];
                        rec = fmax(rec, fabs(s - pa[i * n + j]));
                        anorm = fmax(anorm, fabs(a[i * n + j]));
                    }
                /* backward-stable factorisation: error of order n eps |A| */
                test_le(rec, 1e3 * (double)n * 2.2e-16 * anorm,
                        "kind %d n %zu: |P A P^T - L D L^T|", kind, n);
            }
            if (kind != 3 && !(kind == 2 && n == 1)) { /* both singular */
                for (i = 0; i < n; i++)
                    b[i] = x[i] = 2 * gsl_rng_uniform(rng) - 1;
                test_int(tsg_ldlt_solve(f, n, piv, x), 0, "kind %d n %zu: solve", kind, n);
                for (i = 0; i < n; i++) {
                    double s = 0;
                    for (j = 0; j < n; j++)
                        s += a[i * n + j] * x[j];
                    res = fmax(res, fabs(s - b[i]));
                    bnorm = fmax(bnorm, fabs(b[i]));
                }
                /* residual of a stable solve: a small multiple of eps times
                   |A| |x| (these matrices have condition below 1e6) */
                test_le(res, 1e-8 * bnorm, "kind %d n %zu: |A x - b|", kind, n);
            }
        }
    /* the zero-diagonal matrices can only be factorised with 2x2 blocks */
    test_le(1, (double)twos, "2x2 pivots taken (%d)", twos);
    eigen_tests(rng);
    /* Bunch-Kaufman's pivot test without squares: a matrix of 1e-170,
       whose colmax^2 underflows, is factorised like the same matrix of 1
       (its inertia that of its eigenvalues) and solved */
    {
        double m3[9] = { 0, 1, .5, 1, 0, .3, .5, .3, -2 }, f3[9], d3[3], x3[3], ev3[3], res3 = 0;
        size_t sw3[3], neg_d = 0, neg_e = 0;
        unsigned char bk3[3];
        const tsg_ldlt_piv p3 = { sw3, bk3 };
        for (i = 0; i < 9; i++)
            m3[i] *= 1e-170;
        memcpy(f3, m3, sizeof m3);
        gsl_eigenvalues(m3, 3, ev3);
        tsg_ldlt_factor(f3, 3, p3);
        tsg_ldlt_pivots(f3, 3, p3, d3);
        for (i = 0; i < 3; i++) {
            neg_d += d3[i] < 0;
            neg_e += ev3[i] < 0;
            x3[i] = 1e-170 * (double)(i + 1);
        }
        test_int((long)neg_d, (long)neg_e,
                 "a 3 x 3 of 1e-170: negative pivots = negative "
                 "eigenvalues");
        test_int(tsg_ldlt_solve(f3, 3, p3, x3), 0, "  and it solves");
        for (i = 0; i < 3; i++) {
            double sum = 0;
            for (j = 0; j < 3; j++)
                sum += m3[i * 3 + j] * x3[j];
            res3 = fmax(res3, fabs(sum - 1e-170 * (double)(i + 1)));
        }
        test_le(res3, 1e-184, "  |A x - b| (b of 1e-170)");
    }
    gsl_rng_free(rng);
    return test_summary("test_dense");
}
