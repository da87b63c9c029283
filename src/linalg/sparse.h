/* SPDX-License-Identifier: MIT */
/* Private: sparse symmetric matrices and their symmetric-indefinite
   factorisation, for the systems too large for dense matrices
   (docs/scaling.md): the sparse Hessian of Pi (src/physics/energy_sparse.h)
   and the force density matrix of form-finding (src/statics/formfind.c).
   Nothing here knows the model.

   A matrix is its lower triangle (row >= column) in compressed sparse
   columns with 0-based int indices, the diagonal first in each column and
   the rows increasing.

   The factorisation (src/linalg/sparse_cholmod.c, the only file that
   includes CHOLMOD's header) is CHOLMOD's simplicial LDL^T with an AMD
   fill-reducing ordering: the ordering and the symbolic analysis once per
   tsg_sparse_factor_alloc, a numeric factorisation per call of
   tsg_sparse_factorise.  LDL^T does not pivot for stability, so a pivot may
   be small where the matrix is not; Newton (src/solvers/newton_sparse.c)
   treats a small pivot ratio as singular and regularises as
   src/solvers/newton.c does.  By Sylvester's law of inertia the signs of
   the pivots D are those of the eigenvalues: tsg_sparse_inertia counts
   them. */
#ifndef TSG_SPARSE_H
#define TSG_SPARSE_H

#include <stddef.h>

#include "tsg_status.h"

/* The lower triangle of a symmetric n x n matrix. */
typedef struct {
    size_t n;    /* order */
    size_t nnz;  /* stored entries */
    int *colptr; /* n + 1: column c holds entries colptr[c] .. colptr[c+1]-1;
                    the first is its diagonal */
    int *rowind; /* nnz: row of each entry, increasing within a column */
    double *val; /* nnz: values */
} tsg_sparse_matrix;

/* Value at (row, col) of the full symmetric matrix (either triangle), 0
   outside the pattern.  O(entries of the column); for tests. */
double tsg_sparse_entry(const tsg_sparse_matrix *a, size_t row, size_t col);

/* Replaces the values by those of D A D, D = diag(d) (n positive numbers):
   the matrix in the coordinates D^-1 x, of the inertia of A (Sylvester's
   law). */
void tsg_sparse_congruence(tsg_sparse_matrix *a, const double *d);

/* y = A x for the full symmetric matrix of a (x and y of length n, not the
   same array). */
void tsg_sparse_symv(const tsg_sparse_matrix *a, const double *x, double *y);

/* --- The factorisation (src/linalg/sparse_cholmod.c) --- */

typedef struct tsg_sparse_factor tsg_sparse_factor;

/* Fill-reducing ordering and symbolic analysis of a's pattern.  NULL if out
   of memory, if the analysis fails, or if CHOLMOD (loaded with dlopen on
   first use, soname TSG_CHOLMOD_SONAME) cannot be loaded.  Free with
   tsg_sparse_factor_free(), which accepts NULL. */
tsg_sparse_factor *tsg_sparse_factor_alloc(const tsg_sparse_matrix *a);
void tsg_sparse_factor_free(tsg_sparse_factor *f);

/* Entries of L (with D) that the symbolic analysis predicts: the fill of
   the ordering. */
size_t tsg_sparse_factor_nnz(const tsg_sparse_factor *f);

/* Numeric LDL^T of the matrix A + shift I on the active coordinates
   (active: n flags, nonzero = active; NULL = all), where A is a's current
   values (a has the pattern the factor was analysed for): the rows and
   columns of inactive coordinates are replaced by those of the identity
   times the largest |entry| of the shifted matrix, so that a solve leaves
   them at zero and they add positive pivots only.  *big (may be NULL)
   receives that largest |entry| (also when TSG_ESINGULAR); *pmin and *pmax
   (may be NULL) the least and largest |pivot| over the active coordinates
   (pmin = 0 if the factorisation met an exactly zero pivot).  TSG_OK,
   TSG_ESINGULAR if the matrix is zero or not finite, TSG_ENOMEM. */
tsg_status tsg_sparse_factorise(tsg_sparse_factor *f, const tsg_sparse_matrix *a,
                                const unsigned char *active, double shift, double *big,
                                double *pmin, double *pmax);

/* The factorisation of Newton's methods, regularised as the dense
   tsg_ldlt_factor_regularised (src/linalg/dense.h) is: if the ratio of the
   least to the largest |pivot| on the active coordinates is at or below
   rcond (or a pivot is zero), A + mu I with mu growing tenfold from
   sqrt(rcond) times the largest |entry| up to that entry.  TSG_OK,
   TSG_ESINGULAR (a zero or non-finite matrix, or singular even so),
   TSG_ENOMEM. */
tsg_status tsg_sparse_factorise_regularised(tsg_sparse_factor *f, const tsg_sparse_matrix *a,
                                            const unsigned char *active, double rcond);

/* Solves A x = b with the last factorisation (b and x of length n; they may
   be the same array).  TSG_ESINGULAR if the solve fails or is not finite,
   TSG_ENOMEM. */
tsg_status tsg_sparse_solve(tsg_sparse_factor *f, const double *b, double *x);

/* Inertia of the last factorised matrix on the active coordinates (the
   mask given to tsg_sparse_factorise): *neg receives the number of pivots
   d < -zero_tol * max|d|, *zero the number with |d| <= zero_tol * max|d|
   (either may be NULL).  The negative count equals the number of negative
   eigenvalues of the matrix restricted to the active coordinates
   (Sylvester's law); the zero count is a pivot test, not an eigenvalue
   test.  Meaningless after a factorisation that met an exactly zero pivot
   (*pmin = 0 there). */
void tsg_sparse_inertia(const tsg_sparse_factor *f, double zero_tol, size_t *neg, size_t *zero);

#endif /* TSG_SPARSE_H */
