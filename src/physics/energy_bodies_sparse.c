/* SPDX-License-Identifier: MIT */
/* The sparse Hessian of Pi for a structure of nodes and members
   (src/physics/energy_sparse.h, docs/scaling.md): the pattern of the
   bodies' couplings and the sink of tsg_energy_eval_bodies
   (src/physics/energy_bodies.c) into it, so that the sparse Hessian is
   filled by the same per-tie and per-body kernel as the dense one
   (eqs. 3.37-3.46 at any point (body, c)).

   The pattern: each body's coordinates (2 to 5) couple among themselves
   (a full diagonal block) and with those of every body joined to it by a
   tie (a full off-diagonal block), nothing else: the loads and the
   equality constraints' Hessians fall in the diagonal blocks.  Column c of
   a body holds the rows c .. (its last coordinate), then the coordinates
   of each neighbour with a higher offset in q, in increasing order. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "physics/energy_impl.h"
#include "physics/energy_sparse.h"

/* The number of coordinates of body B (its base, and eps, beta on a strut). */
static size_t body_ncoords(const tsg_body *B)
{
    return (size_t)B->nbase + (B->strut ? 2u : 0u);
}

/* A pair of bodies joined by a tie: lo < hi (bodies are numbered in the
   order of their coordinates in q, tsg_model_finalise). */
typedef struct {
    size_t lo, hi;
} body_pair;

static int body_pair_cmp(const void *x, const void *y)
{
    const body_pair *a = x, *b = y;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    return (a->hi > b->hi) - (a->hi < b->hi);
}

tsg_sparse_hessian *tsg_sparse_hessian_alloc_bodies(const tsg_model *m)
{
    const size_t nb = m->nbodies, nq = m->nq;
    tsg_sparse_hessian *h;
    tsg_sparse_matrix *lw;
    body_pair *pr = NULL;
    size_t *ext = NULL, np = 0, i, j, b, nnz = 0, nfr;
    if (!m->general || !m->finalised || !(h = calloc(1, sizeof *h)))
        return NULL;
    lw = &h->lower;
    h->n = m->n, lw->n = nq;
    nfr = tsg_energy_work_size(m);
    pr = malloc((m->nties + m->nbars + 1) * sizeof *pr);
    ext = calloc(nb + 1, sizeof *ext); /* rows of the neighbours above each body */
    lw->colptr = malloc((nq + 1) * sizeof *lw->colptr);
    h->frames = malloc((nfr ? nfr : 1) * sizeof *h->frames);
    if (!pr || !ext || !lw->colptr || !h->frames)
        goto fail;
    for (i = 0; i < m->nties + m->nbars; i++) {
        /* the bodies a tie or an elastic strut joins */
        const size_t *nd = i < m->nties ? m->tie_node + 2 * i : m->bars[i - m->nties].node;
        const size_t b0 = m->node_body[nd[0]];
        const size_t b1 = m->node_body[nd[1]];
        if (b0 == b1)
            continue;                  /* within one body's diagonal block */
        pr[np].lo = b0 < b1 ? b0 : b1; /* bodies are numbered in the order of q */
        pr[np++].hi = b0 < b1 ? b1 : b0;
    }
    qsort(pr, np, sizeof *pr, body_pair_cmp);
    for (i = 0; i < np; i++) {
        if (i == 0 || pr[i].lo != pr[i - 1].lo || pr[i].hi != pr[i - 1].hi)
            ext[pr[i].lo] += body_ncoords(&m->bodies[pr[i].hi]);
    }
    for (b = 0; b < nb; b++) {
        const tsg_body *B = &m->bodies[b];
        const size_t nc = body_ncoords(B);
        size_t a;
        for (a = 0; a < nc; a++) {
            if (nnz > (size_t)INT_MAX - (nc + ext[b]))
                goto fail;
            lw->colptr[B->off + a] = (int)nnz;
            nnz += nc - a + ext[b];
        }
    }
    lw->colptr[nq] = (int)nnz;
    lw->nnz = nnz;
    lw->rowind = malloc((nnz ? nnz : 1) * sizeof *lw->rowind);
    lw->val = calloc(nnz ? nnz : 1, sizeof *lw->val);
    if (!lw->rowind || !lw->val)
        goto fail;
    /* rows; a body's pairs are contiguous in pr, in the order of its
       neighbours' offsets (bodies with no tie above them have none) */
    memset(ext, 0, (nb + 1) * sizeof *ext);
    for (i = 0; i < np; i++)
        ext[pr[i].lo] = ext[pr[i].lo] ? ext[pr[i].lo] : i + 1; /* 1 + first pair */
    for (b = 0; b < nb; b++) {
        const tsg_body *B = &m->bodies[b];
        const size_t nc = body_ncoords(B);
        size_t a;
        for (a = 0; a < nc; a++) {
            int *row = lw->rowind + lw->colptr[B->off + a];
            size_t c;
            for (c = a; c < nc; c++)
                *row++ = (int)(B->off + c);
            if (!ext[b])
                continue;
            for (j = ext[b] - 1; j < np && pr[j].lo == b; j++)
                if (j == ext[b] - 1 || pr[j].hi != pr[j - 1].hi) {
                    const tsg_body *H = &m->bodies[pr[j].hi];
                    for (c = 0; c < body_ncoords(H); c++)
                        *row++ = (int)(H->off + c);
                }
        }
    }
    free(pr);
    free(ext);
    return h;
fail:
    free(pr);
    free(ext);
    tsg_sparse_hessian_free(h);
    return NULL;
}

/* The place of entry (row, col), row >= col, in a's lower triangle (a
   binary search of the column's rows), or NULL outside the pattern. */
static double *entry_at(const tsg_sparse_matrix *a, size_t row, size_t col)
{
    int lo = a->colptr[col], hi = a->colptr[col + 1] - 1;
    while (lo <= hi) {
        const int mid = lo + (hi - lo) / 2;
        const size_t r = (size_t)a->rowind[mid];
        if (r == row)
            return a->val + mid;
        if (r < row)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return NULL;
}

void tsg_sparse_add_entries(const hess_sink *sink, size_t n, const size_t *idx, const double *H)
{
    const tsg_sparse_matrix *a = &((const tsg_sparse_hessian *)sink->matrix)->lower;
    size_t r, c;
    for (r = 0; r < n; r++)
        for (c = 0; c < n; c++)
            if (idx[r] >= idx[c]) {
                double *v = entry_at(a, idx[r], idx[c]);
                if (v) /* always, for the pattern of the model's couplings */
                    *v += H[r * n + c];
            }
}
