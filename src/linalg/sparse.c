/* SPDX-License-Identifier: MIT */
/* The operations on sparse symmetric matrices (src/linalg/sparse.h) above
   the factorisation: an entry, the diagonal congruence, the regularised
   factorisation of Newton's methods. */
#include <math.h>
#include <string.h>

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

tsg_status tsg_sparse_factorise_regularised(tsg_sparse_factor *f, const tsg_sparse_matrix *a,
                                            const unsigned char *active, double rcond)
{
    double big = 0, mu = 0, pmin, pmax;
    tsg_status st = tsg_sparse_factorise(f, a, active, 0, &big, &pmin, &pmax);
    for (;;) {
        if (st == TSG_ENOMEM)
            return st;
        if (st == TSG_OK && pmax > 0 && pmin > rcond * pmax)
            return TSG_OK;
        if (!(big > 0) || !isfinite(big))
            return TSG_ESINGULAR;
        mu = mu > 0 ? mu * 10 : big * sqrt(rcond);
        if (mu > big)
            return TSG_ESINGULAR;
        st = tsg_sparse_factorise(f, a, active, mu, NULL, &pmin, &pmax);
    }
}

void tsg_sparse_symv(const tsg_sparse_matrix *a, const double *x, double *y)
{
    size_t c;
    int k;
    memset(y, 0, a->n * sizeof *y);
    for (c = 0; c < a->n; c++)
        for (k = a->colptr[c]; k < a->colptr[c + 1]; k++) {
            const size_t r = (size_t)a->rowind[k];
            y[r] += a->val[k] * x[c];
            if (r != c)
                y[c] += a->val[k] * x[r];
        }
}
