/* SPDX-License-Identifier: MIT */
/* Private: the sparse Hessian of Pi, for structures too large for the dense
   4n x 4n matrices (docs/scaling.md), and the stability class computed
   from it.

   The Hessian's pattern is fixed by the model: each strut's 4x4 diagonal
   block and one 4x4 block for each pair of struts joined by a tie (the
   constraint Hessians of tsg_constraints_hessian fall in the same pattern).
   It is kept as a sparse symmetric matrix of src/linalg/sparse.h (its lower
   triangle in compressed columns), so that nnz = 10 n + 16 (number of
   distinct strut pairs joined by ties), and factorised there.  Building it
   costs O(nties log nties) once; each assembly costs O(n + nties) and
   allocates nothing. */
#ifndef TSG_ENERGY_SPARSE_H
#define TSG_ENERGY_SPARSE_H

#include <stddef.h>

#include "linalg/sparse.h"
#include "tsg_model.h"
#include "tsg_stability.h"

/* The pattern and values of the Hessian.  The fields are read-only outside
   src/physics/energy_sparse.c. */
typedef struct tsg_sparse_hessian {
    size_t n;                /* struts */
    tsg_sparse_matrix lower; /* its lower triangle, of order 4n; values
                                filled by tsg_sparse_assemble */
    /* for each tie: the rank, among the struts joined to the lower-numbered
       of its two struts and numbered above it, of the other one (-1 if both
       ends are on one strut) */
    int *tie_rank;
    double *frames; /* workspace: the strut frames of one evaluation */
} tsg_sparse_hessian;

/* Builds the pattern for the model's ties: a thesis model's as above, a
   general model's (finalised) that of tsg_sparse_hessian_alloc_bodies.  Returns NULL if out of memory or
   if the pattern has more entries than an int can count.  The model must
   outlive the result and keep its ties.  Free with tsg_sparse_hessian_free(),
   which accepts NULL. */
tsg_sparse_hessian *tsg_sparse_hessian_alloc(const tsg_model *model);
void tsg_sparse_hessian_free(tsg_sparse_hessian *h);

/* The pattern of a finalised general model (src/physics/energy_bodies_sparse.c):
   each body's coordinates among themselves and with those of every body
   joined to it by a tie; n is then the number of struts, tie_rank NULL, and
   its order tsg_model_nq.  tsg_sparse_assemble fills it with the Hessian of
   tsg_energy (the same kernel); tsg_sparse_congruence_blocks does not take
   it. */
tsg_sparse_hessian *tsg_sparse_hessian_alloc_bodies(const tsg_model *model);

/* Fills h's values with d2Pi/dq2 at q (length 4n, tsg_model_nq of a general
   model) under the loads lv (TSG_LV per body, tsg_model_load_vector), the
   same numbers as tsg_energy's dense Hessian.  grad (length of q) receives dPi/dq and pi receives Pi if not NULL.
   Returns TSG_OK, or TSG_EDOMAIN if a tie has zero length at q. */
tsg_status tsg_sparse_assemble(const tsg_model *model, const double *lv, const double *q,
                               tsg_sparse_hessian *h, double *pi, double *grad);

/* Multiplies every value by `factor` and then adds sum_k mult[k] d2g_k/dq2
   of the constraints `flags` (tsg_constraints_hessian; mult one per
   constraint, tsg_constraints_count of them): the Hessian of a Lagrangian.
   TSG_EDOMAIN if a tie with a nonzero multiplier has zero length. */
tsg_status tsg_sparse_add_constraints(const tsg_model *model, unsigned flags, const double *q,
                                      const double *mult, double factor, tsg_sparse_hessian *h);

/* Replaces the values by those of B H B^T with a block-diagonal B, one
   4 x 4 block per strut (B: 16 n numbers, row-major blocks, each
   invertible): of the inertia of H and with its pattern (the metric of the
   motions, tsg_motion_metric). */
void tsg_sparse_congruence_blocks(tsg_sparse_hessian *h, const double *B);

/* --- The stability class of a large structure (src/physics/verify.c) --- */

/* The class and index of the state q under lv from the inertia of the
   sparse Hessian on the free coordinates less the gauge of the rigid motions
   `rigid` (tsg_rigid_gauge, T a workspace of 4n x 3 doubles): as
   tsg_stability_inertia (include/tsg_verify.h) does with dense matrices,
   in the metric of the motions, a pivot within tsg_stab_zero counting as
   zero.  f is a factorisation analysed for h's pattern.  An exactly zero
   pivot, after which the counts mean nothing, gives TSG_STAB_SINGULAR.
   TSG_ESINGULAR if no gauge exists, TSG_EDOMAIN, TSG_ENOMEM. */
tsg_status tsg_sparse_stability(const tsg_model *model, const double *lv, const double *q,
                                unsigned rigid, double eig_tol, tsg_sparse_hessian *h,
                                tsg_sparse_factor *f, double *T, unsigned char *mask,
                                tsg_stab_class *cls, size_t *index);

/* The class and index of nr active coordinates from the factorisation f
   that returned st with least and largest |pivot| pmin, pmax: a zero or
   exactly singular matrix TSG_STAB_SINGULAR, else the inertia with a pivot
   zero at tsg_stab_zero(eig_tol, escale, pmax, nr).  Returns st if it is
   another failure, else TSG_OK. */
tsg_status tsg_sparse_class(const tsg_sparse_factor *f, tsg_status st, double pmin, double pmax,
                            double eig_tol, double escale, size_t nr, tsg_stab_class *cls,
                            size_t *index);

/* The same for a finalised general model without equality constraints
   (src/physics/verify_nodes_sparse.c): the inertia of D H D (D the
   coordinate scales) on the coordinates `active` (nq flags: the free ones
   less those that hold the gauge), h a pattern of
   tsg_sparse_hessian_alloc and f a factorisation analysed for it; the
   energy scale that of tsg_residual_nodes.  The zero count is a pivot
   test.  TSG_EINVAL with constraints (their class is the dense
   tsg_stability_nodes'), TSG_EDOMAIN, TSG_ENOMEM. */
tsg_status tsg_sparse_stability_nodes(const tsg_model *model, const double *lv, const double *q,
                                      const unsigned char *active, double eig_tol,
                                      tsg_sparse_hessian *h, tsg_sparse_factor *f,
                                      tsg_stab_class *cls, size_t *index);

#endif /* TSG_ENERGY_SPARSE_H */
