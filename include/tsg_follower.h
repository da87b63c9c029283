/* SPDX-License-Identifier: MIT */
/* True follower loads: the horizontal force of the thesis' Example 3 whose
   direction follows the structure continuously (tsg_load.follow =
   TSG_FOLLOW_CONTINUOUS), its residuals and their non-symmetric Jacobian.
   Such a load has no potential, so Pi is not defined for it; equilibrium is
   f(q) = -dV/dq + Q(q) = 0 with Q the generalized load of eqs. 3.26-3.36 at
   the current direction.  Pure functions: no I/O, no allocation. */
#ifndef TSG_FOLLOWER_H
#define TSG_FOLLOWER_H

#include "tsg_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Fills lv (TSG_LV * nstruts numbers, output; tsg_energy.h's layout) with
   every load of model at load factor load_factor: DEAD loads as they are,
   TURNING loads that follow in steps with their direction from qref (length
   4n, input: the reference state, held), and follower loads with their
   direction from the current state q (length 4n, input).  Returns TSG_OK,
   TSG_EINVAL if an argument is NULL, or TSG_EDOMAIN if a follower load's
   reference point is on the z axis (its polar angle is not defined). */
tsg_status tsg_follower_load_vector(const tsg_model *model, double load_factor, const double *qref,
                                    const double *q, double *lv);

/* The load stiffness of the follower loads at q (length 4n, input) and load
   factor load_factor: ADDS to the dense row-major 4n x 4n matrix K (in/out)
   the derivative of the generalized load Q_k = F . dP/dq_k (P the point of
   application, eqs. 3.28-3.36) through the direction of F alone,
   K[k][m] += dF/dq_m . dP/dq_k.  Not symmetric.  Returns TSG_OK, TSG_EINVAL
   or TSG_EDOMAIN (as above). */
tsg_status tsg_follower_load_stiffness(const tsg_model *model, double load_factor, const double *q,
                                       double *K);

/* The residuals f = -dV/dq + Q(q) (the virtual-work residuals of eqs.
   3.43-3.46 at the current load directions; length 4n, output) and, if J is
   not NULL, their Jacobian J = df/dq (4n x 4n row-major, output): minus the
   Hessian of Pi at the frozen load lv(q), plus the load stiffness.  lv
   (TSG_LV * nstruts, output) receives the load vector at q; qref as for
   tsg_follower_load_vector().  Returns TSG_OK, TSG_EINVAL, or TSG_EDOMAIN (a
   tie of zero length, or a follower's polar angle undefined). */
tsg_status tsg_follower_residual(const tsg_model *model, double load_factor, const double *qref,
                                 const double *q, double *lv, double *f, double *J);

#ifdef __cplusplus
}
#endif

#endif /* TSG_FOLLOWER_H */
