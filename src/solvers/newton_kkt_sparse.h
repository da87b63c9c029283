/* SPDX-License-Identifier: MIT */
/* Private: the sparse Newton step of a structure of nodes and members with
   no equality constraints (src/solvers/newton_kkt_sparse.c), behind
   tsg_newton_kkt (src/solvers/newton_kkt.h) for large structures. */
#ifndef TSG_NEWTON_KKT_SPARSE_H
#define TSG_NEWTON_KKT_SPARSE_H

#include <stddef.h>

#include "linalg/sparse.h"
#include "tsg_model.h"

typedef struct tsg_kkt_sparse tsg_kkt_sparse;
struct tsg_sparse_hessian;

/* The sparse Hessian's pattern and its analysed factorisation for the
   finalised general model; NULL if out of memory or CHOLMOD cannot be
   loaded.  Free with tsg_kkt_sparse_free (accepts NULL). */
tsg_kkt_sparse *tsg_kkt_sparse_alloc(const tsg_model *model);
void tsg_kkt_sparse_free(tsg_kkt_sparse *s);

/* The Newton step at q under lv: g (nq) receives dPi/dq, dq (na) the step
   D y on the active coordinates act[0..na-1] (active: their nq flags) with
   (D H D) y = -D g, D = diag(wt), the factorisation regularised as
   tsg_sparse_factorise_regularised says with rcond.  TSG_OK, TSG_EDOMAIN
   (a tie of zero length), TSG_ESINGULAR, TSG_ENOMEM. */
tsg_status tsg_kkt_sparse_step(tsg_kkt_sparse *s, const tsg_model *model, const double *lv,
                               const double *q, const double *wt, const unsigned char *active,
                               const size_t *act, size_t na, double rcond, double *g, double *dq);

/* The workspace's sparse Hessian (its values those of the last step, in
   the scaled coordinates) and its factorisation, for the stability class
   of a state (src/physics/verify_nodes_sparse.c) to reuse. */
struct tsg_sparse_hessian *tsg_kkt_sparse_hessian(tsg_kkt_sparse *s, tsg_sparse_factor **f);

#endif /* TSG_NEWTON_KKT_SPARSE_H */
