/* SPDX-License-Identifier: MIT */
/* The stability class of a large structure of nodes and members without
   equality constraints (src/physics/energy_sparse.h, docs/scaling.md):
   Sylvester's law of inertia on CHOLMOD's LDL^T of the scaled Hessian
   D H D (D the coordinate scales of tsg_model_coord_scales) on the free
   coordinates less those that hold the gauge, as tsg_sparse_stability does
   for thesis models.  At an equilibrium the gauge modes' tangents T are
   null vectors of H on the free coordinates, so every free direction is
   z + T a with z zero on the held coordinates and (z + T a)^T H (z + T a) =
   z^T H z: the inertia on the held coordinates' complement is that of the
   Hessian on the tangent space less the rigid modes, the space of the
   dense tsg_stability_nodes, whichever coordinates hold the gauge. */
#include <math.h>
#include <stdlib.h>

#include "core/model_impl.h"
#include "physics/energy_sparse.h"
#include "tsg_verify.h"

tsg_status tsg_sparse_stability_nodes(const tsg_model *m, const double *lv, const double *q,
                                      const unsigned char *active, double eig_tol,
                                      tsg_sparse_hessian *h, tsg_sparse_factor *f,
                                      tsg_stab_class *cls, size_t *index)
{
    const size_t nq = m->nq;
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double pmin = 0, pmax = 0, escale = 0, *wt;
    size_t nr = 0, i;
    tsg_status st;
    *index = 0;
    *cls = TSG_STAB_UNKNOWN;
    if (!m->general || !m->finalised || m->neq || h->lower.n != nq)
        return TSG_EINVAL;
    for (i = 0; i < nq; i++)
        nr += active[i] != 0;
    if (nr == 0) {
        *cls = TSG_STAB_MINIMUM; /* nothing can move: as tsg_stability_nodes */
        return TSG_OK;
    }
    if (!(wt = malloc(nq * sizeof *wt)))
        return TSG_ENOMEM;
    tsg_model_coord_scales(m, lmax, wt, NULL);
    st = tsg_sparse_assemble(m, lv, q, h, NULL, NULL);
    if (st == TSG_OK)
        st = tsg_residual_nodes(m, lv, q, NULL, NULL, &escale);
    if (st == TSG_OK) {
        tsg_sparse_congruence(&h->lower, wt); /* D H D: pivots in energies */
        st = tsg_sparse_factorise(f, &h->lower, active, 0, NULL, &pmin, &pmax);
    }
    free(wt);
    return tsg_sparse_class(f, st, pmin, pmax, eig_tol, escale, nr, cls, index);
}
