/* SPDX-License-Identifier: MIT */
/* Private: linear least squares by the SVD (src/linalg/lsq.c), dense, and
   sparse by the independent blocks of a matrix given by its columns: the
   nodal balance of src/physics/verify_nodes.c, whose equilibrium matrix
   falls apart into one small block per group of struts joined by shared
   nodes (docs/scaling.md).  Nothing here knows the model. */
#ifndef TSG_LSQ_H
#define TSG_LSQ_H

#include <stddef.h>

/* The least-norm solution of min |A x - b| for the r x c row-major matrix
   A by its SVD, singular values at or below tol times the largest dropped;
   x receives c numbers.  Returns 0, or -1 if out of memory or the SVD
   fails. */
int tsg_lsq_dense(const double *A, size_t r, size_t c, const double *b, double tol, double *x);

/* The same for the r x c matrix A given by its columns (column j: entries
   colptr[j] .. colptr[j+1]-1, rows rowind, values val; a row may repeat,
   the values then add), solved block by block: rows and columns fall into
   the connected components of the graph that joins the rows of each
   column, A is block-diagonal in them, and the least-norm solution is that
   of each block (tsg_lsq_dense, the same tol relative to the block's
   largest singular value).  Exact; time and memory O(nnz + r + c + the sum
   over the blocks of rows x columns x columns) -- linear in the size when
   the blocks are bounded.  A column with no entry gets 0.  Returns 0, or -1
   if out of memory or an SVD fails. */
int tsg_lsq_blocks(size_t r, size_t c, const size_t *colptr, const size_t *rowind,
                   const double *val, const double *b, double tol, double *x);

#endif /* TSG_LSQ_H */
