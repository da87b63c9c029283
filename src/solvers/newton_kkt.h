/* SPDX-License-Identifier: MIT */
/* Private: Newton's method on a structure of nodes and members
   (src/solvers/newton_kkt.c): on the residuals of the free coordinates less
   the gauge, and with m > 0 equality constraints on the KKT system of the
   Lagrangian L = Pi - mu . h. */
#ifndef TSG_NEWTON_KKT_H
#define TSG_NEWTON_KKT_H

#include "linalg/sparse.h"
#include "solvers/backend.h"

struct tsg_sparse_hessian;

typedef struct tsg_newton_kkt_ws tsg_newton_kkt_ws;

/* Workspace for the finalised general model (dense: O((nq + neq)^2));
   NULL if out of memory.  Free with tsg_newton_kkt_free (accepts NULL). */
tsg_newton_kkt_ws *tsg_newton_kkt_alloc(const tsg_model *model);
void tsg_newton_kkt_free(tsg_newton_kkt_ws *ws);

/* 1 if Newton on the model takes the sparse step: no equality constraints
   and at least options->sparse_min_struts bodies (struts and nodes on no
   strut; docs/scaling.md). */
int tsg_newton_kkt_sparse(const tsg_model *model, const tsg_options *options);

/* The workspace for the model as options choose: with the sparse step of
   src/solvers/newton_kkt_sparse.c (memory O(size)) where
   tsg_newton_kkt_sparse says so, else dense.  NULL if out of memory (or
   CHOLMOD cannot be loaded). */
tsg_newton_kkt_ws *tsg_newton_kkt_alloc_for(const tsg_model *model, const tsg_options *options);

/* The sparse Hessian and factorisation of a workspace with the sparse step
   into *h, *f (their values those of the last step), for the stability
   class of the state (tsg_sparse_stability_nodes); 0 for a dense one. */
int tsg_newton_kkt_matrices(tsg_newton_kkt_ws *ws, struct tsg_sparse_hessian **h,
                            tsg_sparse_factor **f);

/* Newton on F(q, mu) = (dPi/dq - J^T mu on the active coordinates, h) = 0:
   the matrix K = [D H_L D, D J^T S; S J D, 0] (H_L = H - sum mu d2h, D the
   coordinate scales: the longest strut on a position, 1 on an angle, S the
   residual's yardstick over the longest strut), factorised by the dense
   Bunch-Kaufman LDL^T (regularised on its (1,1) block as
   options->singular_rcond says; without constraints in a sparse workspace
   of tsg_newton_kkt_alloc_for, CHOLMOD's LDL^T of D H D regularised alike), the step limits max_angle_step and
   max_length_step, and a backtracking line search on 1/2 |(D F_q, S h)|^2.
   Without constraints it is Newton on the residuals with the same scaling,
   limits and line search as for thesis models (without chord steps).
   Converged when the largest scaled component is at most ftol times the
   yardstick (tsg_residual_nodes at the start, or info->scale if > 0,
   confirmed at the end) and the independent residual with these
   multipliers holds too on every free coordinate, the held gauge ones
   included.  q (nq) and mu (neq) are updated in place.  TSG_OK, TSG_ENOCONV
   (info->reason says why), TSG_ESINGULAR, TSG_EDOMAIN. */
tsg_status tsg_newton_kkt(const tsg_model *model, const double *lv, const unsigned char *active,
                          const tsg_options *options, tsg_newton_kkt_ws *ws, double *q, double *mu,
                          tsg_backend_info *info);

#endif /* TSG_NEWTON_KKT_H */
