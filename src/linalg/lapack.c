/* SPDX-License-Identifier: MIT */
/* The LAPACK routines of src/linalg/lapack.h: the SVD
   (dgesdd), the null spaces of a matrix (dgebrd, dbdsdc, dormbr), the
   symmetric eigenproblem (dsyev) and the symmetric-definite pencil (dsygv),
   with their workspaces, and the rank rule; the only file that calls LAPACK.
   LAPACK is linked (Makefile: pkg-config lapack); Debian has no LAPACKE
   header for the reference LAPACK, so the Fortran entry points are declared
   here, with gfortran's hidden lengths of the character arguments. */
#include <float.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/lapack.h"

typedef size_t fortran_len; /* gfortran >= 8: the hidden length is a size_t */

void dgesdd_(const char *jobz, const int *m, const int *n, double *a, const int *lda, double *s,
             double *u, const int *ldu, double *vt, const int *ldvt, double *work, const int *lwork,
             int *iwork, int *info, fortran_len ljobz);
void dgebrd_(const int *m, const int *n, double *a, const int *lda, double *d, double *e,
             double *tauq, double *taup, double *work, const int *lwork, int *info);
void dbdsdc_(const char *uplo, const char *compq, const int *n, double *d, double *e, double *u,
             const int *ldu, double *vt, const int *ldvt, double *q, int *iq, double *work,
             int *iwork, int *info, fortran_len luplo, fortran_len lcompq);
void dormbr_(const char *vect, const char *side, const char *trans, const int *m, const int *n,
             const int *k, const double *a, const int *lda, const double *tau, double *c,
             const int *ldc, double *work, const int *lwork, int *info, fortran_len lvect,
             fortran_len lside, fortran_len ltrans);
void dsyev_(const char *jobz, const char *uplo, const int *n, double *a, const int *lda, double *w,
            double *work, const int *lwork, int *info, fortran_len ljobz, fortran_len luplo);
void dsygv_(const int *itype, const char *jobz, const char *uplo, const int *n, double *a,
            const int *lda, double *b, const int *ldb, double *w, double *work, const int *lwork,
            int *info, fortran_len ljobz, fortran_len luplo);

/* A size LAPACK's int can hold (with m * n below SIZE_MAX). */
static int fits(size_t m, size_t n)
{
    return m <= INT_MAX && n <= INT_MAX && (n == 0 || m <= SIZE_MAX / sizeof(double) / n);
}

/* The workspace size a query returned, as an int (rounded up). */
static int query_size(double w)
{
    return w < INT_MAX - 1 ? (int)w + 1 : INT_MAX;
}

size_t tsg_svd_rank(const double *s, size_t k, size_t m, size_t n, double smax, double rank_eps,
                    double *tol)
{
    double t = rank_eps * (double)(m > n ? m : n) * DBL_EPSILON * smax;
    size_t r = 0;
    while (r < k && s[r] > t)
        r++;
    if (tol)
        *tol = t;
    return r;
}

tsg_status tsg_lapack_svd(char jobz, size_t m, size_t n, double *a, double *s, double *u,
                          double *vt)
{
    int M = (int)m, N = (int)n, K, lda, ldu, ldvt, lwork = -1, info = 0, *iwork;
    double wq = 0, *work, dummy = 0;
    size_t k = m < n ? m : n;
    if (!fits(m, n) || !fits(m, m) || !fits(n, n) || k > INT_MAX / 8)
        return TSG_EINVAL;
    if (k == 0)
        return TSG_OK;
    K = (int)k;
    lda = M;
    ldu = M;
    ldvt = jobz == 'A' ? N : jobz == 'S' ? K : 1;
    if (jobz == 'N') {
        u = vt = &dummy;
        ldu = 1;
    }
    iwork = malloc(8 * k * sizeof *iwork);
    if (!iwork)
        return TSG_ENOMEM;
    dgesdd_(&jobz, &M, &N, a, &lda, s, u, &ldu, vt, &ldvt, &wq, &lwork, iwork, &info, 1);
    if (info != 0) {
        free(iwork);
        return TSG_EINVAL;
    }
    lwork = query_size(wq);
    work = malloc((size_t)lwork * sizeof *work);
    if (!work) {
        free(iwork);
        return TSG_ENOMEM;
    }
    dgesdd_(&jobz, &M, &N, a, &lda, s, u, &ldu, vt, &ldvt, work, &lwork, iwork, &info, 1);
    free(work);
    free(iwork);
    return info == 0 ? TSG_OK : info > 0 ? TSG_ENOCONV : TSG_EINVAL;
}

/* The null spaces from the bidiagonalisation M = Q B P^T (dgebrd), the
   SVD of B by divide and conquer (dbdsdc, the kernel of dgesdd), and the
   reflectors applied (dormbr) to the null vectors only: dgesdd's
   back-transformation of every vector, O(m^2 n + n^3), is what this
   saves (docs/statics.md, Speed). */
tsg_status tsg_lapack_nullspaces(size_t m, size_t n, double *a, double rank_eps, double *s,
                                 size_t *rank, double *tol, double **left, double **right)
{
    int M = (int)m, N = (int)n, lwork = -1, info = 0, *iwork = NULL, nl, nr;
    double wq = 0, wq2 = 0, *d = NULL, *e = NULL, *tauq = NULL, *taup = NULL, *work = NULL;
    double *ub = NULL, *vtb = NULL, *L = NULL, *R = NULL, dq[1];
    int iq[1];
    size_t r, i, j;
    tsg_status st = TSG_ENOMEM;
    *left = *right = NULL;
    *rank = 0;
    /* dbdsdc's workspace 3 n^2 + 4 n is indexed by an int */
    if (m < n || n == 0 || !fits(m, m) || !fits(n, n) ||
        (double)n * (3.0 * (double)n + 4.0) > (double)INT_MAX)
        return TSG_EINVAL;
    d = malloc(n * sizeof *d);
    e = malloc(n * sizeof *e);
    tauq = malloc(n * sizeof *tauq);
    taup = malloc(n * sizeof *taup);
    ub = malloc(n * n * sizeof *ub);
    vtb = malloc(n * n * sizeof *vtb);
    iwork = malloc(8 * n * sizeof *iwork);
    if (!d || !e || !tauq || !taup || !ub || !vtb || !iwork)
        goto out;
    dgebrd_(&M, &N, a, &M, d, e, tauq, taup, &wq, &lwork, &info);
    if (info != 0) {
        st = TSG_EINVAL;
        goto out;
    }
    lwork = query_size(wq);
    if ((size_t)lwork < 3 * n * n + 4 * n)
        lwork = (int)(3 * n * n + 4 * n); /* dbdsdc's workspace with vectors */
    work = malloc((size_t)lwork * sizeof *work);
    if (!work)
        goto out;
    dgebrd_(&M, &N, a, &M, d, e, tauq, taup, work, &lwork, &info);
    if (info != 0) {
        st = TSG_EINVAL;
        goto out;
    }
    dbdsdc_("U", "I", &N, d, e, ub, &N, vtb, &N, dq, iq, work, iwork, &info, 1, 1);
    if (info != 0) {
        st = info > 0 ? TSG_ENOCONV : TSG_EINVAL;
        goto out;
    }
    memcpy(s, d, n * sizeof *s);
    r = tsg_svd_rank(s, n, m, n, s[0], rank_eps, tol);
    *rank = r;
    nl = (int)(m - r);
    nr = (int)(n - r);
    /* the right null vectors: P [VT_B rows r..n-1]^T; the left: Q [U_B
       columns r..n-1; 0] and Q [0; I_(m-n)] */
    L = calloc(m * (m - r) > 0 ? m * (m - r) : 1, sizeof *L);
    R = malloc(n * (n - r) > 0 ? n * (n - r) * sizeof *R : sizeof *R);
    if (!L || !R)
        goto out;
    for (j = 0; j < n - r; j++)
        for (i = 0; i < n; i++) {
            R[i + n * j] = vtb[(r + j) + n * i];
            L[i + m * j] = ub[i + n * (r + j)];
        }
    for (j = 0; j < m - n; j++)
        L[n + j + m * (n - r + j)] = 1;
    free(work);
    work = NULL;
    lwork = -1;
    if (nr > 0)
        dormbr_("P", "L", "N", &N, &nr, &M, a, &M, taup, R, &N, &wq, &lwork, &info, 1, 1, 1);
    if (info == 0 && nl > 0) {
        lwork = -1;
        dormbr_("Q", "L", "N", &M, &nl, &N, a, &M, tauq, L, &M, &wq2, &lwork, &info, 1, 1, 1);
    }
    if (info != 0) {
        st = TSG_EINVAL;
        goto out;
    }
    lwork = query_size(wq > wq2 ? wq : wq2);
    work = malloc((size_t)lwork * sizeof *work);
    if (!work)
        goto out;
    if (nr > 0)
        dormbr_("P", "L", "N", &N, &nr, &M, a, &M, taup, R, &N, work, &lwork, &info, 1, 1, 1);
    if (info == 0 && nl > 0)
        dormbr_("Q", "L", "N", &M, &nl, &N, a, &M, tauq, L, &M, work, &lwork, &info, 1, 1, 1);
    if (info != 0) {
        st = TSG_EINVAL;
        goto out;
    }
    *left = L;
    *right = R;
    L = R = NULL;
    st = TSG_OK;
out:
    free(d);
    free(e);
    free(tauq);
    free(taup);
    free(ub);
    free(vtb);
    free(iwork);
    free(work);
    free(L);
    free(R);
    return st;
}

tsg_status tsg_lapack_syev(int vectors, size_t n, double *a, double *w)
{
    const char jobz = vectors ? 'V' : 'N', uplo = 'L';
    int N = (int)n, lwork = -1, info = 0;
    double wq = 0, *work;
    if (!fits(n, n))
        return TSG_EINVAL;
    if (n == 0)
        return TSG_OK;
    dsyev_(&jobz, &uplo, &N, a, &N, w, &wq, &lwork, &info, 1, 1);
    if (info != 0)
        return TSG_EINVAL;
    lwork = query_size(wq);
    work = malloc((size_t)lwork * sizeof *work);
    if (!work)
        return TSG_ENOMEM;
    dsyev_(&jobz, &uplo, &N, a, &N, w, work, &lwork, &info, 1, 1);
    free(work);
    return info == 0 ? TSG_OK : info > 0 ? TSG_ENOCONV : TSG_EINVAL;
}

tsg_status tsg_lapack_sygv(size_t n, double *a, double *b, double *w)
{
    const char jobz = 'V', uplo = 'L';
    const int itype = 1;
    int N = (int)n, lwork = -1, info = 0;
    double wq = 0, *work;
    if (!fits(n, n))
        return TSG_EINVAL;
    if (n == 0)
        return TSG_OK;
    dsygv_(&itype, &jobz, &uplo, &N, a, &N, b, &N, w, &wq, &lwork, &info, 1, 1);
    if (info != 0)
        return TSG_EINVAL;
    lwork = query_size(wq);
    work = malloc((size_t)lwork * sizeof *work);
    if (!work)
        return TSG_ENOMEM;
    dsygv_(&itype, &jobz, &uplo, &N, a, &N, b, &N, w, work, &lwork, &info, 1, 1);
    free(work);
    /* info = n + i: the leading minor of order i of b is not positive
       definite; 1..n: the eigenvalue iteration failed */
    return info == 0 ? TSG_OK : info > N ? TSG_EINVAL : info > 0 ? TSG_ENOCONV : TSG_EINVAL;
}
