/* SPDX-License-Identifier: MIT */
/* Small dense symmetric-indefinite LDL^T with Bunch-Kaufman partial
   pivoting (Golub and Van Loan, Matrix Computations, 4th ed., Algorithm
   4.4.4; LAPACK dsytf2, lower form).  Rows and columns are
   exchanged in full, so that P A P^T = L D L^T holds explicitly with P the
   product of the recorded exchanges in their order. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "linalg/dense.h"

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
                    rowmax = tsg_max(rowmax, fabs(a[imax * n + j]));
            /* absakk rowmax >= alpha colmax^2, written as LAPACK's dsytf2
               does so that the squares cannot underflow (rowmax >= colmax
               > 0 here) */
            if (absakk >= BK_ALPHA * colmax * (colmax / rowmax))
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
                /* l_i = w_i / d below the pivot; row k right of it keeps
                   w_j, so the update a_ij -= l_i w_j runs along rows */
                for (i = k + 1; i < n; i++)
                    a[i * n + k] /= d;
                for (i = k + 1; i < n; i++) {
                    const double li = a[i * n + k];
                    double *ri = a + i * n;
                    const double *rk = a + k * n;
                    for (j = k + 1; j < n; j++)
                        ri[j] -= li * rk[j];
                }
            }
        } else {
            /* D = [d11 d21; d21 d22] with d21 != 0 (the largest entry of
               the column brought here); its inverse in LAPACK dsytf2's
               scaled form, which forms no product of two entries (the
               determinant d11 d22 - d21^2 can underflow where D does not):
               D^-1 = t / d21 [e22 -1; -1 e11], e11 = d11 / d21,
               e22 = d22 / d21, t = 1 / (e11 e22 - 1) */
            const double d21 = a[(k + 1) * n + k];
            const double e11 = a[k * n + k] / d21, e22 = a[(k + 1) * n + k + 1] / d21;
            const double td = 1 / (e11 * e22 - 1) / d21;
            piv.blk[k + 1] = 0;
            /* [l_i0 l_i1] = [w_i0 w_i1] D^-1; rows k and k + 1 above the
               diagonal keep the original w_j while column k is replaced */
            for (i = k + 2; i < n; i++) {
                double w0 = a[i * n + k], w1 = a[i * n + k + 1];
                double l0 = td * (e22 * w0 - w1), l1 = td * (e11 * w1 - w0);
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

int tsg_ldlt_factor_regularised(const double *a0, size_t n, size_t nplus, double rcond, double *a,
                                tsg_ldlt_piv piv, double *d)
{
    double big = 0, rho = 0;
    size_t i;
    for (i = 0; i < n * n; i++)
        big = tsg_max(big, fabs(a0[i]));
    if (!(big > 0) || !isfinite(big))
        return -1;
    for (;;) {
        double pmin = HUGE_VAL, pmax = 0;
        memcpy(a, a0, n * n * sizeof *a);
        if (rho > 0)
            for (i = 0; i < n; i++)
                a[i * n + i] += i < nplus ? rho : -rho;
        tsg_ldlt_factor(a, n, piv);
        tsg_ldlt_pivots(a, n, piv, d);
        for (i = 0; i < n; i++) {
            const double v = fabs(d[i]);
            pmin = v < pmin ? v : pmin;
            pmax = tsg_max(pmax, v);
        }
        if (pmax > 0 && pmin > rcond * pmax)
            return 0;
        rho = rho > 0 ? rho * 10 : big * sqrt(rcond);
        if (rho > big)
            return -1;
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
    /* L y = P b, by rows (a 2x2 block's a[k+1][k] belongs to D) */
    for (i = 1; i < n; i++) {
        const size_t kmax = piv.blk[i - 1] == 2 ? i - 1 : i;
        const double *ri = a + i * n;
        double s = b[i];
        for (k = 0; k < kmax; k++)
            s -= ri[k] * b[k];
        b[i] = s;
    }
    /* D z = y */
    for (k = 0; k < n;) {
        if (piv.blk[k] == 2) {
            /* D^-1 in the scaled form of tsg_ldlt_factor */
            const double r = a[(k + 1) * n + k];
            double e11, e22, td, z0, z1;
            if (r == 0)
                return -1;
            e11 = a[k * n + k] / r, e22 = a[(k + 1) * n + k + 1] / r;
            if (e11 * e22 == 1)
                return -1;
            td = 1 / (e11 * e22 - 1) / r;
            z0 = td * (e22 * b[k] - b[k + 1]);
            z1 = td * (e11 * b[k + 1] - b[k]);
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
    /* L^T w = z, by rows of L from the last */
    for (i = n; i-- > 1;) {
        const size_t kmax = piv.blk[i - 1] == 2 ? i - 1 : i;
        const double *ri = a + i * n;
        for (k = 0; k < kmax; k++)
            b[k] -= ri[k] * b[i];
    }
    /* x = P^T w */
    for (k = n; k-- > 0;)
        if (piv.swap[k] != k) {
            double t = b[k];
            b[k] = b[piv.swap[k]];
            b[piv.swap[k]] = t;
        }
    return 0;
}

/* --- symmetric eigenvalues ---------------------------------------------- */

/* The Householder reflector of x (length m, m >= 1): v (written over x) and
   beta with (I - beta v v^T) x = alpha e_1, |alpha| = |x|; returns alpha.
   beta = 0 (the identity) when x is zero. */
static double householder(double *x, size_t m, double *beta)
{
    double scale = 0, ss = 0, sigma, alpha;
    size_t i;
    for (i = 0; i < m; i++)
        scale = tsg_max(scale, fabs(x[i]));
    if (!(scale > 0)) {
        *beta = 0;
        return 0;
    }
    /* v and beta of x / scale, the same reflector, so that beta neither
       underflows nor overflows (sigma below is in [1, sqrt m]) */
    for (i = 0; i < m; i++) {
        x[i] /= scale;
        ss += x[i] * x[i];
    }
    sigma = sqrt(ss);
    alpha = x[0] >= 0 ? -sigma : sigma;
    /* v = x - alpha e_1, v^T v = 2 sigma (sigma + |x_0|) */
    *beta = 1.0 / (sigma * (sigma + fabs(x[0])));
    x[0] -= alpha;
    return alpha * scale;
}

/* A <- (I - beta v v^T) A (I - beta v v^T) for the symmetric n x n
   row-major a (both triangles), v supported on rows and columns off ..
   off + m - 1 (v[0 .. m-1]), where rows before r0 are zero in those
   columns; w: m numbers of scratch. */
static void reflect_both(double *restrict a, size_t n, size_t r0, size_t off,
                         const double *restrict v, size_t m, double beta, double *restrict w)
{
    double K = 0;
    size_t i, j;
    if (beta == 0)
        return;
    /* the rows and columns outside the support change by one side only:
       A[r][S] <- A[r][S] - beta (A[r][S] . v) v^T for r outside S */
    for (i = r0; i < n; i++) {
        double *row = a + i * n + off, t = 0;
        if (i >= off && i < off + m)
            continue;
        for (j = 0; j < m; j++)
            t += row[j] * v[j];
        t *= beta;
        for (j = 0; j < m; j++)
            row[j] -= t * v[j];
        for (j = 0; j < m; j++)
            a[(off + j) * n + i] = row[j];
    }
    /* the block S x S: p = beta A v, w = p - (beta/2)(p . v) v,
       A <- A - v w^T - w v^T */
    for (i = 0; i < m; i++) {
        const double *row = a + (off + i) * n + off;
        double t = 0;
        for (j = 0; j < m; j++)
            t += row[j] * v[j];
        w[i] = beta * t;
        K += w[i] * v[i];
    }
    K *= 0.5 * beta;
    for (i = 0; i < m; i++)
        w[i] -= K * v[i];
    for (i = 0; i < m; i++) {
        double *row = a + (off + i) * n + off;
        const double vi = v[i], wi = w[i];
        for (j = 0; j < m; j++)
            row[j] -= vi * w[j] + wi * v[j];
    }
}

void tsg_project_out(double *a, size_t n, double *t, size_t k, double *work)
{
    double *v = work, *w = work + n;
    size_t c, i, j;
    for (c = 0; c < k && c < n; c++) {
        double beta, alpha;
        const size_t m = n - c;
        for (i = 0; i < m; i++)
            v[i] = t[(c + i) * k + c];
        alpha = householder(v, m, &beta);
        /* the later columns of t, to be reflected next */
        for (j = c + 1; j < k; j++) {
            double s = 0;
            for (i = 0; i < m; i++)
                s += v[i] * t[(c + i) * k + j];
            s *= beta;
            for (i = 0; i < m; i++)
                t[(c + i) * k + j] -= s * v[i];
        }
        t[c * k + c] = beta != 0 ? alpha : t[c * k + c];
        reflect_both(a, n, 0, c, v, m, beta, w);
    }
}

/* The implicit symmetric QR step with Wilkinson's shift on the unreduced
   block p..q of the tridiagonal (d, e) (Golub and Van Loan, Algorithm
   8.3.2), by Givens rotations chasing the bulge down. */
/* sqrt(x^2 + z^2) without overflow or underflow of the squares, as
   hypot() does, inline (this is the inner loop of the QR steps). */
static inline double pythag(double x, double z)
{
    const double ax = fabs(x), az = fabs(z), m = ax > az ? ax : az;
    if (!(m > 0))
        return 0;
    return m * sqrt((ax / m) * (ax / m) + (az / m) * (az / m));
}

static void tridiagonal_qr_step(double *d, double *e, size_t p, size_t q)
{
    const double dd = 0.5 * (d[q - 1] - d[q]), eq = e[q - 1];
    const double den = dd + (dd >= 0 ? 1.0 : -1.0) * pythag(dd, eq);
    const double mu = d[q] - (den != 0 ? eq * (eq / den) : 0);
    double x = d[p] - mu, z = e[p];
    size_t k;
    for (k = p; k < q; k++) {
        /* R = [c s; -s c] with R [x; z] = [r; 0] */
        const double r = pythag(x, z), c = r > 0 ? x / r : 1, s = r > 0 ? z / r : 0;
        const double a = d[k], b = e[k], d2 = d[k + 1];
        if (k > p)
            e[k - 1] = r;
        d[k] = c * c * a + 2 * c * s * b + s * s * d2;
        d[k + 1] = s * s * a - 2 * c * s * b + c * c * d2;
        e[k] = c * s * (d2 - a) + (c * c - s * s) * b;
        if (k + 1 < q) {
            x = e[k];
            z = s * e[k + 1];
            e[k + 1] *= c;
        }
    }
}

int tsg_symm_eigenvalues(double *a, size_t n, double *work, double *eig)
{
    double *d = eig, *e = work, *v = work + n, *w = work + 2 * n;
    size_t k, i, q, iter = 0;
    const double eps = DBL_EPSILON;
    double big = 0;
    int ex = 0;
    if (n == 0)
        return 0;
    /* scaled by a power of two (exactly) to entries of at most 1 */
    for (i = 0; i < n * n; i++) {
        if (!isfinite(a[i]))
            return -1;
        big = tsg_max(big, fabs(a[i]));
    }
    if (big > 0) {
        double down;
        frexp(big, &ex);
        down = ldexp(1.0, -ex);
        for (i = 0; i < n * n; i++)
            a[i] = ex > -1000 ? a[i] * down : ldexp(a[i], -ex);
    }
    /* Householder tridiagonalisation (Golub and Van Loan, Algorithm
       8.3.1): reflector k zeroes column k below its subdiagonal */
    for (k = 0; k + 2 < n; k++) {
        const size_t m = n - k - 1;
        double beta;
        for (i = 0; i < m; i++)
            v[i] = a[(k + 1 + i) * n + k];
        e[k] = householder(v, m, &beta);
        if (beta == 0)
            e[k] = a[(k + 1) * n + k];
        else
            reflect_both(a, n, k, k + 1, v, m, beta, w);
    }
    for (i = 0; i < n; i++)
        d[i] = a[i * n + i];
    if (n >= 2)
        e[n - 2] = a[(n - 1) * n + n - 2];
    /* implicit QR with deflation: the largest unreduced block p..q at the
       bottom, until every subdiagonal entry is negligible */
    q = n - 1;
    while (q > 0) {
        size_t p;
        for (i = 0; i < q; i++)
            if (fabs(e[i]) <= eps * (fabs(d[i]) + fabs(d[i + 1])))
                e[i] = 0;
        while (q > 0 && e[q - 1] == 0)
            q--;
        if (q == 0)
            break;
        for (p = q - 1; p > 0 && e[p - 1] != 0; p--)
            ;
        if (++iter > 30 * n)
            return -1;
        tridiagonal_qr_step(d, e, p, q);
    }
    {
        const double up = ldexp(1.0, ex);
        for (i = 0; i < n; i++)
            d[i] = ex < 1000 ? d[i] * up : ldexp(d[i], ex);
    }
    return 0;
}
