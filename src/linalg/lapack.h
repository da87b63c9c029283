/* SPDX-License-Identifier: MIT */
/* Private: the dense linear algebra of LAPACK (src/linalg/lapack.c, the only
   file that calls it): the SVD, the null spaces of a matrix, the symmetric
   eigenproblem and the symmetric-definite pencil, for the statics module
   (docs/statics.md), and the rank rule on singular values.  Matrices handed
   to LAPACK are column-major. */
#ifndef TSG_LAPACK_H
#define TSG_LAPACK_H

#include <stddef.h>

#include "tsg_status.h"

/* SVD a = U diag(s) VT of the m x n column-major matrix a (destroyed), by
   LAPACK's divide-and-conquer dgesdd.  jobz 'A': U m x m and VT n x n;
   'S': U m x min(m, n) and VT min(m, n) x n; 'N': values only (u and vt
   unused, may be NULL).  s: min(m, n) values, descending.  TSG_OK,
   TSG_ENOCONV (dgesdd's iteration failed), TSG_ENOMEM, TSG_EINVAL (a size
   beyond LAPACK's int). */
tsg_status tsg_lapack_svd(char jobz, size_t m, size_t n, double *a, double *s, double *u,
                          double *vt);

/* The singular values and both null spaces of the m x n column-major a
   (m >= n; destroyed): s receives the n singular values, descending;
   *rank the count above the rank rule (tsg_svd_rank with max(m, n)
   and s[0]), *tol (may be NULL) its threshold; *left an orthonormal basis
   of the left null space (m x (m - rank), column-major), *right of the
   right null space (n x (n - rank)), both malloc'ed (free()).  The same
   vectors as dgesdd's full U and V would give, at about half the cost.
   Statuses as tsg_lapack_svd. */
tsg_status tsg_lapack_nullspaces(size_t m, size_t n, double *a, double rank_eps, double *s,
                                 size_t *rank, double *tol, double **left, double **right);

/* Eigenvalues w (ascending) of the symmetric n x n column-major a (lower
   triangle read; destroyed), by dsyev; with vectors != 0 a receives the
   orthonormal eigenvectors in its columns.  Statuses as tsg_lapack_svd. */
tsg_status tsg_lapack_syev(int vectors, size_t n, double *a, double *w);

/* The symmetric-definite pencil a v = w b v (both n x n column-major,
   lower triangles read, destroyed), by dsygv: w ascending, a receives the
   eigenvectors (b-orthonormal: V^T b V = I).  TSG_EINVAL if b is not
   positive definite; otherwise as tsg_lapack_svd. */
tsg_status tsg_lapack_sygv(size_t n, double *a, double *b, double *w);

/* The number of the k descending singular values s of an m x n matrix
   above rank_eps * max(m, n) * DBL_EPSILON * smax (smax: the largest
   singular value that sets the scale, usually s[0]); *tol (may be NULL)
   receives the threshold. */
size_t tsg_svd_rank(const double *s, size_t k, size_t m, size_t n, double smax, double rank_eps,
                    double *tol);

#endif /* TSG_LAPACK_H */
