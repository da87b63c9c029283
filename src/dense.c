/* Small dense symmetric-indefinite LDL^T with Bunch-Kaufman partial
   pivoting (Golub and Van Loan, Matrix Computations, 4th ed., Algorithm
   4.4.4; LAPACK dsytf2, lower form).  Rows and columns are
   exchanged in full, so that P A P^T = L D L^T holds explicitly with P the
   product of the recorded exchanges in their order. */
#include <math.h>
#include <string.h>

#include "dense.h"

/* Bunch and Kaufman's constant (1 + sqrt 17) / 8: it bounds the growth of
   the entries of L and D (Golub and Van Loan, 4.4.4). */
#define BK_ALPHA 0.6403882032022076

static void swap_rc(double *a, size_t n, size_t i, size_t j)
{
    size_t c;
    if (i == j)
        return;
    for (c = 0; c < n; c++) {
        double t = a[i * n + c];
        a[i * n + c] = a[j * n + c];
        a[j * n + c] = t;
    }
    for (c = 0; c < n; c++) {
        double t = a[c * n + i];
        a[c * n + i] = a[c * n + j];
        a[c * n + j] = t;
    }
}

void tsg_ldlt_factor(double *a, size_t n, tsg_ldlt_piv piv)
{
    size_t k = 0, i, j;
    while (k < n) {
        size_t imax = k, kp = k, kstep = 1;
        double absakk = fabs(a[k * n + k]), colmax = 0;
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > colmax) {
                colmax = fabs(a[i * n + k]);
                imax = i;
            }
        if (absakk < BK_ALPHA * colmax) {
            /* the largest off-diagonal entry of row imax in the trailing
               block */
            double rowmax = 0;
            for (j = k; j < n; j++)
                if (j != imax)
                    rowmax = fmax(rowmax, fabs(a[imax * n + j]));
            if (absakk * rowmax >= BK_ALPHA * colmax * colmax)
                kp = k;
            else if (fabs(a[imax * n + imax]) >= BK_ALPHA * rowmax)
                kp = imax;
            else {
                kp = imax;
                kstep = 2;
            }
        }
        /* bring the pivot row to k (1x1) or k + 1 (2x2) */
        swap_rc(a, n, k + kstep - 1, kp);
        piv.swap[k] = k;
        piv.swap[k + kstep - 1] = kp;
        piv.blk[k] = (unsigned char)kstep;
        if (kstep == 1) {
            double d = a[k * n + k];
            if (d != 0) {
                for (i = k + 1; i < n; i++)
                    a[i * n + k] /= d;
                for (i = k + 1; i < n; i++) {
                    double li = a[i * n + k] * d;
                    for (j = k + 1; j < n; j++)
                        a[i * n + j] -= li * a[j * n + k];
                }
            }
        } else {
            const double d11 = a[k * n + k], d21 = a[(k + 1) * n + k],
                         d22 = a[(k + 1) * n + k + 1];
            const double det = d11 * d22 - d21 * d21;
            piv.blk[k + 1] = 0;
            /* [l_i0 l_i1] = [w_i0 w_i1] D^-1; rows k and k + 1 above the
               diagonal keep the original w_j while column k is replaced */
            for (i = k + 2; i < n; i++) {
                double w0 = a[i * n + k], w1 = a[i * n + k + 1];
                double l0 = (d22 * w0 - d21 * w1) / det, l1 = (d11 * w1 - d21 * w0) / det;
                for (j = k + 2; j < n; j++)
                    a[i * n + j] -= l0 * a[k * n + j] + l1 * a[(k + 1) * n + j];
                a[i * n + k] = l0;
                a[i * n + k + 1] = l1;
            }
        }
        k += kstep;
    }
}

void tsg_ldlt_pivots(const double *a, size_t n, tsg_ldlt_piv piv, double *d)
{
    size_t k = 0;
    while (k < n) {
        if (piv.blk[k] == 2) {
            /* eigenvalues of the symmetric 2x2 block */
            double p = a[k * n + k], q = a[(k + 1) * n + k + 1], r = a[(k + 1) * n + k];
            double m = 0.5 * (p + q), h = hypot(0.5 * (p - q), r);
            d[k] = m - h;
            d[k + 1] = m + h;
            k += 2;
        } else {
            d[k] = a[k * n + k];
            k += 1;
        }
    }
}

int tsg_ldlt_solve(const double *a, size_t n, tsg_ldlt_piv piv, double *b)
{
    size_t k, i;
    /* b <- P b */
    for (k = 0; k < n; k++)
        if (piv.swap[k] != k) {
            double t = b[k];
            b[k] = b[piv.swap[k]];
            b[piv.swap[k]] = t;
        }
    /* L y = P b */
    for (k = 0; k < n; k++)
        for (i = k + 1; i < n; i++)
            if (!(piv.blk[k] == 2 && i == k + 1))
                b[i] -= a[i * n + k] * b[k];
    /* D z = y */
    for (k = 0; k < n;) {
        if (piv.blk[k] == 2) {
            double p = a[k * n + k], q = a[(k + 1) * n + k + 1], r = a[(k + 1) * n + k];
            double det = p * q - r * r, z0, z1;
            if (det == 0)
                return -1;
            z0 = (q * b[k] - r * b[k + 1]) / det;
            z1 = (p * b[k + 1] - r * b[k]) / det;
            b[k] = z0;
            b[k + 1] = z1;
            k += 2;
        } else {
            if (a[k * n + k] == 0)
                return -1;
            b[k] /= a[k * n + k];
            k += 1;
        }
    }
    /* L^T w = z */
    for (k = n; k-- > 0;)
        for (i = k + 1; i < n; i++)
            if (!(piv.blk[k] == 2 && i == k + 1))
                b[k] -= a[i * n + k] * b[i];
    /* x = P^T w */
    for (k = n; k-- > 0;)
        if (piv.swap[k] != k) {
            double t = b[k];
            b[k] = b[piv.swap[k]];
            b[piv.swap[k]] = t;
        }
    return 0;
}
