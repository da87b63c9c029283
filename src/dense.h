/* Private: small dense symmetric-indefinite factorisation P A P^T = L D L^T
   with Bunch-Kaufman partial pivoting (Golub and Van Loan, Matrix
   Computations, Section 4.4; LAPACK's dsytf2), D of 1x1 and 2x2 blocks.
   For the Newton matrices and the stability class of small structures,
   where it costs a sixth of GSL's blocked LU and gives the inertia too.
   No allocation: the caller owns every array. */
#ifndef TSG_DENSE_H
#define TSG_DENSE_H

#include <stddef.h>

/* The pivoting record of a factorisation of order n: swap[k] is the index
   exchanged with k at step k (k itself when none), blk[k] the size of the
   block of D that starts at k (1 or 2; 0 for the second row of a 2x2
   block). */
typedef struct {
    size_t *swap; /* n */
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

/* Solves A x = b in place (b, length n) from the factors; returns 0, or -1 if
   a block of D is exactly singular. */
int tsg_ldlt_solve(const double *a, size_t n, tsg_ldlt_piv piv, double *b);

#endif /* TSG_DENSE_H */
