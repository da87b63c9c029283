/* SPDX-License-Identifier: MIT */
/* Least squares by the SVD, dense and by independent blocks
   (src/linalg/lsq.h). */
#include <stdlib.h>
#include <string.h>

#include "linalg/dense.h"
#include "linalg/lsq.h"

int tsg_lsq_dense(const double *A, size_t r, size_t c, const double *b, double tol, double *x)
{
    const size_t rows = r > c ? r : c;
    double *U = calloc(rows * c + 1, sizeof *U), *V = malloc((c * c + 1) * sizeof *V);
    double *s = malloc((c + 1) * sizeof *s), *w = malloc((c + 1) * sizeof *w);
    size_t i, j;
    int rc = -1;
    if (!U || !V || !s || !w)
        goto out;
    memcpy(U, A, r * c * sizeof *A);
    if (c == 0) {
        rc = 0;
        goto out;
    }
    if (tsg_svd(U, rows, c, V, s, w) != 0)
        goto out;
    for (j = 0; j < c; j++) {
        /* w_j = (u_j . b) / s_j */
        double d = 0;
        for (i = 0; i < r; i++)
            d += U[i * c + j] * b[i];
        w[j] = s[j] > tol * s[0] && s[j] > 0 ? d / s[j] : 0;
    }
    for (i = 0; i < c; i++) {
        double d = 0;
        for (j = 0; j < c; j++)
            d += V[i * c + j] * w[j];
        x[i] = d;
    }
    rc = 0;
out:
    free(U), free(V), free(s), free(w);
    return rc;
}

/* The root of row i, halving the path. */
static size_t find(size_t *parent, size_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

int tsg_lsq_blocks(size_t r, size_t c, const size_t *colptr, const size_t *rowind,
                   const double *val, const double *b, double tol, double *x)
{
    /* parent: the union-find forest of the rows; blk: each row's block, cb
       each column's (nb for an empty column); block k's rows are
       rlist[rstart[k] .. rstart[k+1]-1] (a counting sort, pos the fill
       pointers), its columns likewise; local: a row's place in its block */
    size_t *parent = malloc((r + 1) * sizeof *parent), *blk = malloc((r + 1) * sizeof *blk);
    size_t *rstart = calloc(r + 2, sizeof *rstart), *cstart = calloc(r + 2, sizeof *cstart);
    size_t *rlist = malloc((r + 1) * sizeof *rlist), *clist = malloc((c + 1) * sizeof *clist);
    size_t *local = malloc((r + 1) * sizeof *local), *cb = malloc((c + 1) * sizeof *cb);
    size_t *pos = malloc((r + 2) * sizeof *pos);
    double *A = NULL, *bb = NULL, *xx = NULL;
    size_t i, j, k, nb = 0, big = 0;
    int rc = -1;
    if (!parent || !blk || !rstart || !cstart || !rlist || !clist || !local || !cb || !pos)
        goto out;
    for (i = 0; i < r; i++)
        parent[i] = i;
    for (j = 0; j < c; j++)
        for (k = colptr[j] + 1; k < colptr[j + 1]; k++) {
            const size_t a = find(parent, rowind[colptr[j]]), z = find(parent, rowind[k]);
            if (a != z)
                parent[a < z ? z : a] = a < z ? a : z; /* the lower row is the root */
        }
    for (i = 0; i < r; i++) {
        const size_t root = find(parent, i); /* <= i: numbered already */
        blk[i] = root == i ? nb++ : blk[root];
        rstart[blk[i] + 1]++;
    }
    for (j = 0; j < c; j++) {
        x[j] = 0;
        cb[j] = colptr[j + 1] > colptr[j] ? blk[rowind[colptr[j]]] : nb;
        if (cb[j] < nb)
            cstart[cb[j] + 1]++;
    }
    for (k = 0; k < nb; k++) {
        const size_t nr = rstart[k + 1], nc = cstart[k + 1];
        big = nr * nc > big ? nr * nc : big;
        rstart[k + 1] += rstart[k], cstart[k + 1] += cstart[k];
    }
    memcpy(pos, rstart, (nb + 1) * sizeof *pos);
    for (i = 0; i < r; i++) {
        local[i] = pos[blk[i]] - rstart[blk[i]];
        rlist[pos[blk[i]]++] = i;
    }
    memcpy(pos, cstart, (nb + 1) * sizeof *pos);
    for (j = 0; j < c; j++)
        if (cb[j] < nb)
            clist[pos[cb[j]]++] = j;
    A = malloc((big + 1) * sizeof *A);
    bb = malloc((r + 1) * sizeof *bb);
    xx = malloc((c + 1) * sizeof *xx);
    if (!A || !bb || !xx)
        goto out;
    for (k = 0; k < nb; k++) {
        const size_t r0 = rstart[k], nr = rstart[k + 1] - r0;
        const size_t c0 = cstart[k], nc = cstart[k + 1] - c0;
        size_t a, e;
        if (nc == 0)
            continue;
        memset(A, 0, nr * nc * sizeof *A);
        for (a = 0; a < nr; a++)
            bb[a] = b[rlist[r0 + a]];
        for (a = 0; a < nc; a++) {
            const size_t col = clist[c0 + a];
            for (e = colptr[col]; e < colptr[col + 1]; e++)
                A[local[rowind[e]] * nc + a] += val[e];
        }
        if (tsg_lsq_dense(A, nr, nc, bb, tol, xx) != 0)
            goto out;
        for (a = 0; a < nc; a++)
            x[clist[c0 + a]] = xx[a];
    }
    rc = 0;
out:
    free(parent), free(blk), free(rstart), free(cstart), free(rlist), free(clist), free(local);
    free(cb), free(pos), free(A), free(bb), free(xx);
    return rc;
}
