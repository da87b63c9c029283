/* SPDX-License-Identifier: MIT */
/* Newton on the virtual-work residuals (eqs. 3.43-3.47) with the sparse
   Hessian (src/physics/energy_sparse.h) and its sparse LDL^T (src/linalg/sparse.h): the iteration of src/solvers/newton.c
   (tsg_newton_iterate), memory and cost per iteration O(n).  The pattern's
   ordering and symbolic analysis are done once per workspace; inactive
   coordinates are decoupled in the matrix rather than removed, so that the
   analysis does not depend on the mask. */
#include <math.h>
#include <stdlib.h>

#include "solvers/newton_impl.h"
#include "physics/energy_sparse.h"
#include "tsg_energy.h"

typedef struct {
    newton_core core;
    tsg_sparse_hessian *h;
    tsg_sparse_factor *fac;
    double *rfull; /* nq: right-hand side and step over every coordinate */
} sparse_ws;

static void sparse_free(void *p)
{
    sparse_ws *w = p;
    if (!w)
        return;
    tsg_newton_core_release(&w->core);
    tsg_sparse_factor_free(w->fac);
    tsg_sparse_hessian_free(w->h);
    free(w->rfull);
    free(w);
}

static tsg_status sparse_gradient(newton_core *c, const tsg_model *m, const double *lv,
                                  const double *q, double *g)
{
    sparse_ws *w = c->ctx;
    return tsg_energy_work(m, lv, q, w->h->frames, NULL, g, NULL);
}

/* The step for c->r from the factorisation held (the chord step, and the
   end of a fresh one): dx = D y with (D H D) y = D r. */
static tsg_status sparse_resolve(newton_core *c)
{
    sparse_ws *w = c->ctx;
    size_t i;
    tsg_status st;
    for (i = 0; i < c->nq; i++)
        w->rfull[i] = 0;
    for (i = 0; i < c->na; i++)
        w->rfull[c->act[i]] = c->r[i] * c->wt[c->act[i]];
    st = tsg_sparse_solve(w->fac, w->rfull, w->rfull);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < c->na; i++)
        c->dx[i] = w->rfull[c->act[i]] * c->wt[c->act[i]];
    return TSG_OK;
}

static tsg_status sparse_step(newton_core *c, const tsg_model *m, const double *lv, const double *q,
                              const unsigned char *active, const tsg_options *o)
{
    sparse_ws *w = c->ctx;
    size_t i;
    tsg_status st = tsg_sparse_assemble(m, lv, q, w->h, NULL, c->g);
    if (st != TSG_OK)
        return st;
    tsg_sparse_congruence(&w->h->lower, c->wt); /* D H D */
    for (i = 0; i < c->na; i++)
        c->r[i] = -c->g[c->act[i]];
    /* regularised as src/solvers/newton.c does */
    st = tsg_sparse_factorise_regularised(w->fac, &w->h->lower, active, o->singular_rcond);
    if (st != TSG_OK)
        return st;
    return sparse_resolve(c);
}

static const newton_linear sparse_linear = { sparse_gradient, sparse_step, sparse_resolve };

void tsg_newton_sparse_matrices(void *ws, tsg_sparse_hessian **h, tsg_sparse_factor **f)
{
    sparse_ws *w = ws;
    *h = w->h;
    *f = w->fac;
}

static void *sparse_alloc(const tsg_model *m)
{
    sparse_ws *w = calloc(1, sizeof *w);
    size_t nq = TSG_QPS * tsg_model_nstruts(m);
    if (!w)
        return NULL;
    if (!tsg_newton_core_init(&w->core, &sparse_linear, w, m) ||
        !(w->h = tsg_sparse_hessian_alloc(m)) ||
        !(w->fac = tsg_sparse_factor_alloc(&w->h->lower)) ||
        !(w->rfull = malloc(nq * sizeof *w->rfull))) {
        sparse_free(w);
        return NULL;
    }
    return w;
}

static tsg_status sparse_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                               const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return tsg_newton_iterate(&((sparse_ws *)ws)->core, m, lv, active, o, q, info);
}

const tsg_backend tsg_backend_newton_sparse = { "newton-sparse", sparse_alloc, sparse_free,
                                                sparse_solve };
