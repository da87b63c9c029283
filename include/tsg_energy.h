/* SPDX-License-Identifier: MIT */
/* Total potential Pi = V - W, its gradient and Hessian (eqs. 3.26-3.46), and
   the applied-load vector they take.  Pure functions: no I/O, no allocation. */
#ifndef TSG_ENERGY_H
#define TSG_ENERGY_H

#include "tsg_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The loads on strut j at one load step reduce to TSG_LV numbers at
   lv[TSG_LV*j + ...]:
     F[3]  = sum of the force vectors on the strut,
     G[3]  = sum of L_F times each force (its moment arm along the strut),
     M_eps, M_beta = sums of the generalized moments.
   The external work of eqs. 3.26-3.36 is then
     W_j = F . E_j + G . s_j + M_eps eps_j + M_beta beta_j. */
enum { TSG_LV_F = 0, TSG_LV_G = 3, TSG_LV_MEPS = 6, TSG_LV_MBETA = 7, TSG_LV = 8 };

/* For a general model the same numbers stand per body (tsg_model_nbodies;
   its struts first), F the force on its base, G the sum of c times each
   force at its point (body, c), in global axes (W_b = F . base_b + G . s_b
   with s_b = R0 s(eps, beta)); a node body has F alone.  A force at a node
   goes to its owner.  lv and q then have tsg_model_nbodies TSG_LV and
   tsg_model_nq numbers wherever this header says 4n and TSG_LV n. */

/* Fills lv (length TSG_LV * nstruts, output) with the model's loads scaled
   by load_factor.  TURNING loads take their direction from the state qref
   (length 4n, input; the previous step's equilibrium); qref may be NULL only
   if the model has no TURNING load. */
tsg_status tsg_model_load_vector(const tsg_model *model, double load_factor, const double *qref,
                                 double *lv);

/* Total potential Pi (eq. 3.37 summed, minus W) at q (length 4n) under lv.
   If grad is not NULL it receives dPi/dq (length 4n).  If hess is not NULL
   it receives d2Pi/dq2 as a dense row-major 4n x 4n matrix.  pi may be NULL.
   Returns TSG_OK, or TSG_EDOMAIN if a tie has zero length at q. */
tsg_status tsg_energy(const tsg_model *model, const double *lv, const double *q, double *pi,
                      double *grad, double *hess);

/* The same with a caller's workspace `work` of tsg_energy_work_size(model)
   doubles (or NULL), so that large structures compute each strut's frame
   once per evaluation without allocating. */
size_t tsg_energy_work_size(const tsg_model *model);
tsg_status tsg_energy_work(const tsg_model *model, const double *lv, const double *q, double *work,
                           double *pi, double *grad, double *hess);

/* --- Inequality constraints g_i(q) >= 0 for the minimisers --- */

/* Which constraints: TSG_CON_TENSION, one per tie, g = w - w0 (the tie is at
   least its free length: tensegrity status); TSG_CON_GROUND, one per strut,
   g = A_z = Ls cos eps cos beta (the strut stays above the floor).  They are
   numbered ties first (in tie order), then struts.  On a general model the
   ground constraints are one per node not supported in z, g = its z (the
   floor z = 0), in node order. */
enum { TSG_CON_TENSION = 1u, TSG_CON_GROUND = 2u };

size_t tsg_constraints_count(const tsg_model *model, unsigned flags);

/* Values of every selected constraint at q (g receives the count).
   TSG_EDOMAIN if a tie has zero length. */
tsg_status tsg_constraints(const tsg_model *model, unsigned flags, const double *q, double *g);

/* Sparse gradient of constraint i at q: at most TSG_CON_NNZ entries, dg/dq[idx[k]]
   = val[k]; returns their number (the pattern depends on i alone, not on q:
   8 for a tie between two struts, 4 for a tie on one strut, 2 for the ground;
   on a general model up to 10 for a tie between two free struts' tips, 3 for
   a node on the floor). */
enum { TSG_CON_NNZ = 10 };
size_t tsg_constraint_gradient(const tsg_model *model, unsigned flags, const double *q, size_t i,
                               size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ]);

/* Adds sum_i mult[i] * d2g_i/dq2 to the dense row-major 4n x 4n matrix hess,
   which must be symmetric on input (a Hessian from tsg_energy, for
   instance): the sum is formed in its lower triangle and copied over the
   upper one. */
tsg_status tsg_constraints_hessian(const tsg_model *model, unsigned flags, const double *q,
                                   const double *mult, double *hess);

/* --- Equality constraints h(q) = 0 of a general model (tsg_model_finalise,
   docs/model.md "The general model") ---
   tsg_model_neq(model) equations (none for a thesis model): for each node
   of a rigid strut that another body owns, 3 equations p_S(node) -
   p_owner(node) = 0 (strut S's point minus the owner's), in strut order,
   the strut's base before its tip; then for each supported component of a
   strut's tip, p_tip,c - x0_c = 0 in node order, x before y before z.
   Before tsg_model_finalise they return TSG_EINVAL or 0 entries. */

/* Values of every equation at q (h receives tsg_model_neq numbers). */
tsg_status tsg_equality(const tsg_model *model, const double *q, double *h);

/* Sparse gradient of equation i at q: at most TSG_EQ_NNZ entries; the
   pattern depends on i alone.  Returns their number. */
enum { TSG_EQ_NNZ = 6 };
size_t tsg_equality_gradient(const tsg_model *model, const double *q, size_t i,
                             size_t idx[TSG_EQ_NNZ], double val[TSG_EQ_NNZ]);

/* Adds sum_i mu[i] d2h_i/dq2 to the dense row-major nq x nq matrix hess
   (nq = tsg_model_nq), symmetric on input, as tsg_constraints_hessian does:
   with H = d2Pi/dq2 it gives the Hessian of the Lagrangian Pi - mu . h when
   called with -mu. */
tsg_status tsg_equality_hessian(const tsg_model *model, const double *q, const double *mu,
                                double *hess);

/* Tie part V alone and the external work W alone (either may be NULL). */
tsg_status tsg_energy_parts(const tsg_model *model, const double *lv, const double *q, double *v,
                            double *w);

#ifdef __cplusplus
}
#endif

#endif /* TSG_ENERGY_H */
