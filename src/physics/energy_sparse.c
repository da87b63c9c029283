/* SPDX-License-Identifier: MIT */
/* The sparse Hessian of Pi (src/physics/energy_sparse.h): its fixed pattern,
   built once from the ties, and the sparse sink of the energy's kernels
   (src/physics/energy_impl.h), so that the sparse and the dense Hessian come
   from the same per-tie and per-strut code (eqs. 3.37-3.46). */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "physics/energy_impl.h"
#include "physics/energy_sparse.h"

void tsg_sparse_hessian_free(tsg_sparse_hessian *h)
{
    if (!h)
        return;
    free(h->lower.colptr);
    free(h->lower.rowind);
    free(h->lower.val);
    free(h->tie_rank);
    free(h->frames);
    free(h);
}

/* A pair of struts joined by a tie: lo < hi. */
typedef struct {
    size_t lo, hi, tie;
} strut_pair;

static int pair_cmp(const void *x, const void *y)
{
    const strut_pair *a = x, *b = y;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    return (a->tie > b->tie) - (a->tie < b->tie);
}

tsg_sparse_hessian *tsg_sparse_hessian_alloc(const tsg_model *m)
{
    const size_t n = m->n, nq = TSG_QPS * n;
    tsg_sparse_hessian *h = calloc(1, sizeof *h);
    tsg_sparse_matrix *lw;
    strut_pair *pr = NULL;
    size_t *nb = NULL, np = 0, i, j, nnz;
    int a;
    if (!h || m->general) {
        free(h); /* the general model's pattern: src/physics/energy_bodies_sparse.c */
        return h ? tsg_sparse_hessian_alloc_bodies(m) : NULL;
    }
    lw = &h->lower;
    h->n = n, lw->n = nq;
    pr = malloc((m->nties ? m->nties : 1) * sizeof *pr);
    nb = calloc(n, sizeof *nb); /* distinct neighbours numbered above each strut */
    h->tie_rank = malloc((m->nties ? m->nties : 1) * sizeof *h->tie_rank);
    lw->colptr = malloc((nq + 1) * sizeof *lw->colptr);
    h->frames = malloc((tsg_energy_work_size(m) ? tsg_energy_work_size(m) : 1) * sizeof *h->frames);
    if (!pr || !nb || !h->tie_rank || !lw->colptr || !h->frames)
        goto fail;
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        h->tie_rank[i] = -1;
        if (t->strut1 == t->strut2)
            continue;
        pr[np].lo = t->strut1 < t->strut2 ? t->strut1 : t->strut2;
        pr[np].hi = t->strut1 < t->strut2 ? t->strut2 : t->strut1;
        pr[np++].tie = i;
    }
    qsort(pr, np, sizeof *pr, pair_cmp);
    for (i = 0; i < np; i++) {
        if (i == 0 || pr[i].lo != pr[i - 1].lo || pr[i].hi != pr[i - 1].hi)
            nb[pr[i].lo]++;
        h->tie_rank[pr[i].tie] = (int)nb[pr[i].lo] - 1;
    }
    /* column 4j + a: the diagonal block's rows 4j + a .. 4j + 3, then four
       rows for each neighbour, in increasing order */
    nnz = 0;
    for (j = 0; j < n; j++)
        for (a = 0; a < TSG_QPS; a++) {
            if (nnz > (size_t)INT_MAX - (TSG_QPS + TSG_QPS * nb[j]))
                goto fail;
            lw->colptr[TSG_QPS * j + (size_t)a] = (int)nnz;
            nnz += (size_t)(TSG_QPS - a) + TSG_QPS * nb[j];
        }
    lw->colptr[nq] = (int)nnz;
    lw->nnz = nnz;
    lw->rowind = malloc((nnz ? nnz : 1) * sizeof *lw->rowind);
    lw->val = calloc(nnz ? nnz : 1, sizeof *lw->val);
    if (!lw->rowind || !lw->val)
        goto fail;
    for (j = 0, i = 0; j < n; j++) {
        size_t first = i, k; /* pr[first ..] are strut j's pairs */
        while (i < np && pr[i].lo == j)
            i++;
        for (a = 0; a < TSG_QPS; a++) {
            int *row = lw->rowind + lw->colptr[TSG_QPS * j + (size_t)a];
            int b;
            for (b = a; b < TSG_QPS; b++)
                *row++ = (int)(TSG_QPS * j) + b;
            for (k = first; k < i; k++)
                if (k == first || pr[k].hi != pr[k - 1].hi)
                    for (b = 0; b < TSG_QPS; b++)
                        *row++ = (int)(TSG_QPS * pr[k].hi) + b;
        }
    }
    free(pr);
    free(nb);
    return h;
fail:
    free(pr);
    free(nb);
    tsg_sparse_hessian_free(h);
    return NULL;
}

static void sparse_clear(const hess_sink *sink)
{
    const tsg_sparse_hessian *h = sink->matrix;
    memset(h->lower.val, 0, h->lower.nnz * sizeof *h->lower.val);
}

/* Adds the symmetric 4x4 block blk (row-major) to strut j's diagonal block. */
static void add_diagonal_block(tsg_sparse_hessian *h, size_t j, const double *blk)
{
    int a, b;
    for (a = 0; a < TSG_QPS; a++) {
        double *v = h->lower.val + h->lower.colptr[TSG_QPS * j + (size_t)a] - a;
        for (b = a; b < TSG_QPS; b++)
            v[b] += blk[b * 4 + a];
    }
}

/* Block (si, sj) of the tie's Hessian (tie_hessian_block), the rows and
   columns of a base end's angles as zeros. */
static void tie_block(const tie_geo *g, double c1, double c2, double c3, int si, int sj,
                      double B[4][4])
{
    memset(B, 0, 16 * sizeof B[0][0]);
    tie_hessian_block(g, c1, c2, c3, si, sj, B);
}

static void sparse_add_tie(const hess_sink *sink, size_t tie, const tie_geo *g, double c1,
                           double c2, double c3)
{
    tsg_sparse_hessian *h = sink->matrix;
    const int rank = h->tie_rank[tie];
    double B00[4][4], B11[4][4], B01[4][4];
    int a, b;
    tie_block(g, c1, c2, c3, 0, 0, B00);
    tie_block(g, c1, c2, c3, 1, 1, B11);
    tie_block(g, c1, c2, c3, 0, 1, B01);
    if (rank < 0) {
        /* both ends on one strut: every block falls in its diagonal block */
        double B10[4][4];
        tie_block(g, c1, c2, c3, 1, 0, B10);
        for (a = 0; a < TSG_QPS; a++)
            for (b = 0; b < TSG_QPS; b++)
                B00[a][b] += B11[a][b] + B01[a][b] + B10[a][b];
        add_diagonal_block(h, g->js[0], &B00[0][0]);
        return;
    }
    add_diagonal_block(h, g->js[0], &B00[0][0]);
    add_diagonal_block(h, g->js[1], &B11[0][0]);
    {
        /* the off-diagonal block: rows of js[0], columns of js[1]; stored as
           rows of the higher-numbered strut in the columns of the lower one */
        const int swap = g->js[0] < g->js[1];
        const size_t lo = swap ? g->js[0] : g->js[1];
        for (a = 0; a < TSG_QPS; a++) {
            double *v = h->lower.val + h->lower.colptr[TSG_QPS * lo + (size_t)a] + (TSG_QPS - a) +
                        TSG_QPS * rank;
            for (b = 0; b < TSG_QPS; b++)
                v[b] += swap ? B01[a][b] : B01[b][a];
        }
    }
}

static void sparse_add_angles(const hess_sink *sink, size_t j, const double hh[3])
{
    const tsg_sparse_matrix *a = &((const tsg_sparse_hessian *)sink->matrix)->lower;
    double *ve = a->val + a->colptr[TSG_QPS * j + TSG_Q_EPS];
    ve[0] += hh[0];
    ve[TSG_Q_BETA - TSG_Q_EPS] += hh[1];
    a->val[a->colptr[TSG_QPS * j + TSG_Q_BETA]] += hh[2];
}

/* The sparse sink of h. */
static hess_sink sparse_sink(tsg_sparse_hessian *h)
{
    hess_sink s = { sparse_clear, sparse_add_tie,        sparse_add_angles, NULL, h,
                    h->lower.n,   tsg_sparse_add_entries };
    return s;
}

tsg_status tsg_sparse_assemble(const tsg_model *m, const double *lv, const double *q,
                               tsg_sparse_hessian *h, double *pi, double *grad)
{
    const hess_sink sink = sparse_sink(h);
    return tsg_energy_eval(m, lv, q, (strut_frame *)h->frames, pi, grad, &sink);
}

tsg_status tsg_sparse_add_constraints(const tsg_model *m, unsigned flags, const double *q,
                                      const double *mult, double factor, tsg_sparse_hessian *h)
{
    const hess_sink sink = sparse_sink(h);
    size_t k;
    for (k = 0; k < h->lower.nnz; k++)
        h->lower.val[k] *= factor;
    return tsg_constraints_hessian_sink(m, flags, q, mult, &sink);
}

/* Bi X Bj^T into X, for 4 x 4 row-major blocks. */
static void block_product(const double *Bi, double *X, const double *Bj)
{
    double Y[16];
    size_t r, c, k;
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) {
            double sum = 0;
            for (k = 0; k < 4; k++)
                sum += Bi[r * 4 + k] * X[k * 4 + c];
            Y[r * 4 + c] = sum;
        }
    for (r = 0; r < 4; r++)
        for (c = 0; c < 4; c++) {
            double sum = 0;
            for (k = 0; k < 4; k++)
                sum += Y[r * 4 + k] * Bj[c * 4 + k];
            X[r * 4 + c] = sum;
        }
}

void tsg_sparse_congruence_blocks(tsg_sparse_hessian *h, const double *B)
{
    const tsg_sparse_matrix *a = &h->lower;
    size_t j, c, r, b;
    for (j = 0; j < h->n; j++) {
        const double *Bj = B + 16 * j;
        /* the neighbours' blocks follow the diagonal block's lower triangle
           in each column 4j + c (tsg_sparse_hessian_alloc) */
        const size_t nb =
            ((size_t)(a->colptr[TSG_QPS * j + 1] - a->colptr[TSG_QPS * j]) - TSG_QPS) / TSG_QPS;
        double X[16];
        /* the diagonal block, both triangles from the lower one */
        for (c = 0; c < TSG_QPS; c++)
            for (r = c; r < TSG_QPS; r++)
                X[r * 4 + c] = X[c * 4 + r] = a->val[(size_t)a->colptr[TSG_QPS * j + c] + (r - c)];
        block_product(Bj, X, Bj);
        for (c = 0; c < TSG_QPS; c++)
            for (r = c; r < TSG_QPS; r++)
                a->val[(size_t)a->colptr[TSG_QPS * j + c] + (r - c)] = X[r * 4 + c];
        for (b = 0; b < nb; b++) {
            const size_t i =
                (size_t)a->rowind[(size_t)a->colptr[TSG_QPS * j] + TSG_QPS + TSG_QPS * b] / TSG_QPS;
            for (c = 0; c < TSG_QPS; c++)
                for (r = 0; r < TSG_QPS; r++)
                    X[r * 4 + c] = a->val[(size_t)a->colptr[TSG_QPS * j + c] + (TSG_QPS - c) +
                                          TSG_QPS * b + r];
            block_product(B + 16 * i, X, Bj);
            for (c = 0; c < TSG_QPS; c++)
                for (r = 0; r < TSG_QPS; r++)
                    a->val[(size_t)a->colptr[TSG_QPS * j + c] + (TSG_QPS - c) + TSG_QPS * b + r] =
                        X[r * 4 + c];
        }
    }
}
