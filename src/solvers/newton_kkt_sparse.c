/* SPDX-License-Identifier: MIT */
/* The Newton step of src/solvers/newton_kkt.c for a structure of nodes and
   members without equality constraints, with the sparse Hessian of
   src/physics/energy_bodies_sparse.c and CHOLMOD's LDL^T
   (src/linalg/sparse.h): (D H D) y = -D g on the active coordinates,
   dq = D y, the factorisation regularised as the dense one is, so that
   the two take the same steps to round-off.  Memory and cost per step
   O(size) (docs/scaling.md); the ordering and the symbolic analysis are
   done once per workspace, the held and gauge coordinates decoupled in the
   matrix rather than removed, so that the analysis does not depend on the
   gauge. */
#include <stdlib.h>

#include "physics/energy_sparse.h"
#include "solvers/newton_kkt_sparse.h"

struct tsg_kkt_sparse {
    tsg_sparse_hessian *h;
    tsg_sparse_factor *fac;
    double *r; /* nq: the right-hand side and the solution over every coordinate */
};

void tsg_kkt_sparse_free(tsg_kkt_sparse *s)
{
    if (!s)
        return;
    tsg_sparse_factor_free(s->fac);
    tsg_sparse_hessian_free(s->h);
    free(s->r);
    free(s);
}

tsg_kkt_sparse *tsg_kkt_sparse_alloc(const tsg_model *m)
{
    tsg_kkt_sparse *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    if (!(s->h = tsg_sparse_hessian_alloc(m)) ||
        !(s->fac = tsg_sparse_factor_alloc(&s->h->lower)) ||
        !(s->r = malloc((tsg_model_nq(m) + 1) * sizeof *s->r))) {
        tsg_kkt_sparse_free(s);
        return NULL;
    }
    return s;
}

tsg_status tsg_kkt_sparse_step(tsg_kkt_sparse *s, const tsg_model *m, const double *lv,
                               const double *q, const double *wt, const unsigned char *active,
                               const size_t *act, size_t na, double rcond, double *g, double *dq)
{
    const size_t nq = s->h->lower.n;
    size_t i;
    tsg_status st = tsg_sparse_assemble(m, lv, q, s->h, NULL, g);
    if (st != TSG_OK)
        return st;
    tsg_sparse_congruence(&s->h->lower, wt); /* D H D */
    st = tsg_sparse_factorise_regularised(s->fac, &s->h->lower, active, rcond);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < nq; i++)
        s->r[i] = 0;
    for (i = 0; i < na; i++)
        s->r[act[i]] = -wt[act[i]] * g[act[i]];
    st = tsg_sparse_solve(s->fac, s->r, s->r);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < na; i++)
        dq[i] = wt[act[i]] * s->r[act[i]];
    return TSG_OK;
}

tsg_sparse_hessian *tsg_kkt_sparse_hessian(tsg_kkt_sparse *s, tsg_sparse_factor **f)
{
    *f = s->fac;
    return s->h;
}
