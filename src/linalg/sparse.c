/* SPDX-License-Identifier: MIT */
/* The operations on sparse symmetric matrices (src/linalg/sparse.h) that
   need no factorisation: an entry, the diagonal congruence. */
#include "linalg/sparse.h"

double tsg_sparse_entry(const tsg_sparse_matrix *a, size_t row, size_t col)
{
    int k;
    if (row < col) {
        size_t t = row;
        row = col, col = t;
    }
    for (k = a->colptr[col]; k < a->colptr[col + 1]; k++)
        if ((size_t)a->rowind[k] == row)
            return a->val[k];
    return 0;
}

void tsg_sparse_congruence(tsg_sparse_matrix *a, const double *d)
{
    size_t c;
    int k;
    for (c = 0; c < a->n; c++)
        for (k = a->colptr[c]; k < a->colptr[c + 1]; k++)
            a->val[k] *= d[c] * d[a->rowind[k]];
}
