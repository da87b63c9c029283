/* SPDX-License-Identifier: MIT */
/* Private: the dense linear algebra of the library's numerics, one
   interface for two implementations.  src/linalg/dense.c: a small
   symmetric-indefinite factorisation P A P^T = L D L^T with Bunch-Kaufman
   partial pivoting (Golub and Van Loan, Matrix Computations, Section 4.4;
   LAPACK's dsytf2), D of 1x1 and 2x2 blocks, for the Newton matrices and
   the stability class of small structures, where it costs a sixth of GSL's
   blocked LU and gives the inertia too; symmetric eigenvalues; the
   projection onto a complement.  No allocation: the caller owns every
   array.  src/linalg/dense_gsl.c: LU, QR, the SVD and the symmetric
   eigenproblem with vectors, by GSL (the only file that includes GSL's
   headers).  Matrices are row-major. */
#ifndef TSG_DENSE_H
#define TSG_DENSE_H

#include <stddef.h>

/* The larger of a and b, inline: libm's fmax is a call (it orders NaNs),
   which costs as much as the loops that use it.  Returns a when b is NaN,
   as fmax does when only b is; callers start from a number. */
static inline double tsg_max(double a, double b)
{
    return b > a ? b : a;
}

/* The pivoting record of a factorisation of order n: swap[k] is the index
   exchanged with k at step k (k itself when none), blk[k] the size of the
   block of D that starts at k (1 or 2; 0 for the second row of a 2x2
   block). */
typedef struct {
    size_t *swap;       /* n */
    unsigned char *blk; /* n */
} tsg_ldlt_piv;

/* Factorises the symmetric n x n row-major matrix a (both triangles held)
   in place: L below the diagonal (unit diagonal implied), D on the diagonal
   and, for a 2x2 block at k, in a[k+1][k].  Never fails: a zero column
   gives a zero pivot, which tsg_ldlt_pivots reports. */
void tsg_ldlt_factor(double *a, size_t n, tsg_ldlt_piv piv);

/* The eigenvalues of D's blocks (n numbers: for a 2x2 block its two
   eigenvalues), whose signs give the inertia of A (Sylvester's law).
   Writes them to d (length n). */
void tsg_ldlt_pivots(const double *a, size_t n, tsg_ldlt_piv piv, double *d);

/* Factorises A0 + rho E into a (n x n; a0 is not changed), E the diagonal
   matrix of +1 on its first nplus entries and -1 on the others, with rho = 0
   first; where the pivots (into d, n numbers: tsg_ldlt_pivots) say it is
   singular to rcond (the least |pivot| at most rcond times the largest), rho
   grows tenfold from sqrt(rcond) times the largest |entry| of A0 up to that
   entry (Levenberg on the first nplus unknowns, and on the others with the
   other sign: the regularisation of a KKT matrix).  Returns 0, or -1 if A0
   is zero or not finite, or singular even so. */
int tsg_ldlt_factor_regularised(const double *a0, size_t n, size_t nplus, double rcond, double *a,
                                tsg_ldlt_piv piv, double *d);

/* Solves A x = b in place (b, length n) from the factors; returns 0, or -1 if
   a block of D is exactly singular. */
int tsg_ldlt_solve(const double *a, size_t n, tsg_ldlt_piv piv, double *b);

/* The eigenvalues of the symmetric n x n row-major matrix a (both
   triangles; destroyed), in no particular order, into eig (n numbers):
   Householder tridiagonalisation and the implicit QR iteration with
   Wilkinson's shift (Golub and Van Loan, Sections 8.3.1-8.3.3), backward
   stable like LAPACK's dsyev.  work: 3n numbers.  Returns 0, or -1 if the
   iteration took more than 30 n steps or an entry is not finite. */
int tsg_symm_eigenvalues(double *a, size_t n, double *work, double *eig);

/* Projects the symmetric n x n row-major matrix a (both triangles) onto
   the complement of the k columns of t (n x k, row-major; its upper
   triangle is overwritten by R of their QR factorisation, the rest by
   intermediate values): with Q = P_0 .. P_(k-1) the Householder reflectors of
   t's QR (Golub and Van Loan, Algorithm 5.2.1), a becomes Q^T a Q, whose
   trailing (n - k) x (n - k) block is Z^T a Z for Z an orthonormal basis
   of the complement of t's columns (when they are independent).  work: 2n
   numbers. */
void tsg_project_out(double *a, size_t n, double *t, size_t k, double *work);

/* --- Through GSL (src/linalg/dense_gsl.c) ---
   GSL reports an error to a handler that aborts the program by default.
   These functions turn it off (gsl_set_error_handler_off, once per
   process, before their first call into GSL), so that neither the library
   nor its callers abort on a GSL error; each reports it by its return
   value instead.  A program that wants GSL's handler for its own calls
   sets it after the library's first use. */

/* LU factorisation P a = L U of the n x n matrix a, in place, with partial
   pivoting (gsl_linalg_LU_decomp): perm (n numbers) receives P, *sign its
   sign (+1 or -1).  Returns 0, or -1 on failure. */
int tsg_lu_factor(double *a, size_t n, size_t *perm, int *sign);
/* Solves a x = b from the factors of tsg_lu_factor (b and x of length n).
   Returns 0, or -1 if U is singular. */
int tsg_lu_solve(const double *a, size_t n, const size_t *perm, const double *b, double *x);

/* Householder QR of the m x k matrix t (destroyed), unpacked
   (gsl_linalg_QR_decomp, _unpack): q receives Q (m x m, orthogonal), r
   receives R (m x k, upper triangular); tau: min(m, k) numbers of
   workspace.  Returns 0, or -1 on failure. */
int tsg_qr(double *t, size_t m, size_t k, double *tau, double *q, double *r);

/* The SVD a = U S V^T of the m x n matrix a, m >= n (gsl_linalg_SV_decomp,
   Golub-Reinsch): a receives U (m x n), v receives V
   (n x n), s the n singular values, descending; work: n numbers.  Returns
   0, or -1 on failure. */
int tsg_svd(double *a, size_t m, size_t n, double *v, double *s, double *work);

/* Workspace of the symmetric eigenproblem of order n (n >= 1).  NULL if out
   of memory; free with tsg_eigen_ws_free(), which accepts NULL. */
typedef struct tsg_eigen_ws tsg_eigen_ws;
tsg_eigen_ws *tsg_eigen_ws_alloc(size_t n);
void tsg_eigen_ws_free(tsg_eigen_ws *ws);
/* The eigenvalues of the symmetric n x n matrix a (destroyed; n the order
   of ws) into eval, ascending, and orthonormal eigenvectors into the
   columns of evec (n x n), in the same order (gsl_eigen_symmv, sorted).
   Returns 0, or -1 on failure. */
int tsg_symm_eigen(double *a, size_t n, double *eval, double *evec, tsg_eigen_ws *ws);

#endif /* TSG_DENSE_H */
