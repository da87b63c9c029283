/* The small dense LDL^T of src/dense.c against independent computations:
   the inertia against GSL's symmetric eigenvalues (Sylvester's law of
   inertia), the solution against the residual |A x - b|, and the
   reconstruction P A P^T = L D L^T, on seeded random symmetric matrices
   (definite, indefinite, with 2x2 pivots forced by a zero diagonal, and
   singular). */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_rng.h>

#include "dense.h"
#include "test.h"

#define NMAX 40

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
                     "kind %d n %zu: negative pivots = negative eigenvalues (Sylvester)", kind,
                     n);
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
    gsl_rng_free(rng);
    return test_summary("test_dense");
}
