/* SPDX-License-Identifier: MIT */
/* Verification of a state, by code independent of the energy's gradient:
   the virtual-work residuals, the Newton's-third-law wrench balance of every
   strut in Pluecker coordinates, the reactions, and the stability class. */
#ifndef TSG_VERIFY_H
#define TSG_VERIFY_H

#include <stddef.h>

#include "tsg_model.h"
#include "tsg_stability.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Forces that active inequality constraints exert, from a minimiser's
   multipliers, for the verification of a constrained equilibrium (not the
   contact geometry of tsg_contact.h).  Any pointer may be NULL (no such
   force). */
typedef struct {
    const double *tie_extra;  /* nties: added to each tie's tension (minus the
                                 multiplier of its tension constraint: the
                                 compression a tie at its free length carries) */
    const double *top_up;     /* n: upward force at each top (the multiplier of
                                 its ground constraint: the floor's push) */
    const double *base_force; /* 2n: horizontal force on each base (the slot's
                                 push: lower minus upper bound multiplier) */
} tsg_constraint_forces;

/* Virtual-work residuals f (eqs. 3.43-3.46), computed from the tie forces and
   the loads, in units of energy: the base equations (forces) times the
   longest strut Lmax, the angle equations (moments) as they are -- the
   virtual work of each generalized force over a move of one strut length
   or one radian, so that every component is measured alike whatever the
   units.  f receives 4n numbers, strut-major (f may be NULL: the scale
   alone); fixed coordinates are included (their equations are carried by
   the supports).  If scale is not NULL it receives the yardstick of
   tsg_options.ftol, in the same units: the largest single term over the
   free coordinates -- a load, a tie's tension or its spring force k
   max(w, w0) (the tension is a difference of such forces, with their
   round-off), times the longest strut for a base coordinate and times its
   lever for an angle, measured before the projection onto the coordinate
   (which vanishes where a force points along its strut).  Returns
   TSG_EDOMAIN if a tie has zero length. */
tsg_status tsg_residual(const tsg_model *model, const double *lv, const double *q, double *f,
                        double *scale);
/* The same with the constraint forces of *forces (NULL: none) added. */
tsg_status tsg_residual_constrained(const tsg_model *model, const double *lv, const double *q,
                                    const tsg_constraint_forces *forces, double *f, double *scale);

/* Unitized Pluecker coordinates (eq. 2.22) of the line from p to r:
   out[0..2] = (r - p)/|r - p|, out[3..5] = p x out[0..2].  TSG_EDOMAIN if
   p == r. */
tsg_status tsg_plucker(const double p[3], const double r[3], double out[6]);

/* Expresses the line (or wrench) `line` (6 numbers, global frame A) in the
   joint frame C of a strut with base `base` (3 numbers) and first rotation
   eps: $C = e^{-1} $A with e of eqs. 2.26-2.30, R = Rx(eps) (eq. 2.67). */
void tsg_plucker_to_joint(const double line[6], const double base[3], double eps, double out[6]);

/* Newton's-third-law check of every strut (Sections 2.4, 2.6, 4.3.2,
   4.4.2): the wrench of the tie forces at the strut's two ends, of the
   external forces and of the external moments, about its base.  The joint
   cannot carry moment along its two axes (base x, and (0, cos eps, sin eps))
   unless that rotation is fixed, nor horizontal force along a free base
   coordinate; the largest such component over all struts goes to *max_dev,
   in tsg_residual's units (a force times the longest strut).
   What the support does carry is the reaction: force and moment (3n each,
   global frame, either may be NULL). */
tsg_status tsg_newton3(const tsg_model *model, const double *lv, const double *q, double *max_dev,
                       double *reaction_force, double *reaction_moment);
/* The same with the constraint forces of *forces (NULL: none) in the
   balance of each strut. */
tsg_status tsg_newton3_constrained(const tsg_model *model, const double *lv, const double *q,
                                   const tsg_constraint_forces *forces, double *max_dev,
                                   double *reaction_force, double *reaction_moment);

/* Planar rigid motions that leave Pi unchanged at this load: bit 0 the x
   translation (every a free and in no slot, net x force zero), bit 1 the y
   translation,
   bit 2 the rotation about z (every coordinate free, no horizontal force and
   no moment).  tol is relative to the largest load, forces counted times
   the longest strut, as moments. */
unsigned tsg_rigid_modes(const tsg_model *model, const double *lv, double tol);

/* Tangents at q of the rigid motions in `mask` (in bit order), as columns of
   the 4n x k row-major matrix T (k = number of bits set).  Rotation is about
   the z axis through the origin. */
void tsg_rigid_tangents(const tsg_model *model, const double *q, unsigned mask, double *T);

/* Which coordinates to hold so that the rigid motions in `mask` are removed
   (a gauge): complete-pivoting elimination on the rows of the tangents that
   belong to base coordinates (a, b), which every rigid motion moves.  T is a
   workspace of 4n x 3 doubles; gauge receives the chosen indices into q
   (4j + TSG_Q_*), in increasing order.  Returns their number (the number of
   modes), or 0 if degenerate: a pivot within round-off (4n machine epsilons)
   of the largest base entry of its tangent, as when every base is at one
   point. */
size_t tsg_rigid_gauge(const tsg_model *model, const double *q, unsigned mask, double *T,
                       size_t gauge[3]);

/* How well the held coordinates `gauge` (ng of them, as tsg_rigid_gauge
   returns them) fix the rigid motions of `mask` at q, relative to the best
   choice there: |det| of the tangents' rows of the held coordinates over
   |det| of the rows that complete pivoting chooses at q on tangents free of
   the origin and of the unit of length (the rotation about the bases'
   centroid, over the longest strut): a ratio of pivots, in [0, 1].  1 if mask is empty; 0 if they do not fix the motions
   (ng is not their number, or no choice does at q).  At an equilibrium of
   the moved coordinates, the residuals of the held ones are those of the
   moved ones amplified by up to the inverse of this figure: re-choose the
   gauge when it is small (tsg_options.gauge_tol).  T: workspace of 4n x 3. */
double tsg_rigid_gauge_quality(const tsg_model *model, const double *q, unsigned mask,
                               const size_t *gauge, size_t ng, double *T);

/* Workspace for tsg_stability (dense eigenproblem on the free coordinates). */
typedef struct tsg_stab_ws tsg_stab_ws;
tsg_stab_ws *tsg_stab_ws_alloc(const tsg_model *model);
void tsg_stab_ws_free(tsg_stab_ws *ws);

/* The stability class is decided in the metric of the motions: the
   Hessian of Pi per squared displacement of every base and top, over the
   longest strut squared, G = sum over struts of (dE^T dE + dA^T dA) / Lmax^2
   on the coordinates moved (E a base, A a top), whose Cholesky factor L is
   block diagonal by strut (tsg_motion_metric).  L^-1 H L^-T has the inertia
   of H (Sylvester's law), its every entry, eigenvalue and pivot is an
   energy, a change of the units of length and force scales it as a whole,
   and a rigid motion or a symmetry of the structure (a rotation about z
   that maps struts onto struts) keeps the metric, so that the eigenvalues
   of a symmetric pair stay equal; the rigid motions are projected out in
   it, so the eigenvalues do not depend on the gauge either (tsg_path's are
   the same).  An eigenvalue or pivot v counts as zero when
   |v| <= tsg_stab_zero(eig_tol, E, max|v|, count), E the energy scale of
   the state (tsg_stab_energy): eig_tol times E, plus the round-off of the
   computation, count DBL_EPSILON times the largest |v| (the backward error
   of a symmetric eigensolver or LDL^T, Golub and Van Loan 8.3.1, 4.4).  The
   threshold scales as the values do, so the class does not depend on the
   units, nor on how stiff the stiffest tie is. */
double tsg_stab_zero(double eig_tol, double escale, double vmax, size_t count);

/* The energy scale E of that test at q under lv: tsg_residual's yardstick
   without the spring forces, the largest load or tie tension times its
   lever -- the size of the geometric and load stiffness, which a soft mode
   has, and not of the stiffest tie's. */
tsg_status tsg_stab_energy(const tsg_model *model, const double *lv, const double *q,
                           double *escale);

/* Eigenvalues of the Hessian of Pi in the metric of the motions on the
   free coordinates, with the rigid motions of `rigid` projected out in that
   metric (eig receives nfree - k numbers, ascending, in units of energy;
   *neig their count), and the class with tolerance eig_tol. */
tsg_status tsg_stability(const tsg_model *model, const double *lv, const double *q, unsigned rigid,
                         double eig_tol, tsg_stab_ws *ws, double *eig, size_t *neig,
                         tsg_stab_class *cls, size_t *index);

/* The class and index alone, without eigenvalues: the inertia (Sylvester's
   law) of the Hessian of Pi on the free coordinates less the gauge that
   tsg_rigid_gauge holds, from the pivots of a symmetric-indefinite LDL^T of
   L^-1 H L^-T, L the metric's factor on those coordinates; a pivot counts
   as zero as tsg_stab_zero says.  At an equilibrium the
   rigid tangents are null vectors of the Hessian, so this inertia equals that
   of tsg_stability's projected Hessian.  TSG_ESINGULAR if no gauge exists. */
tsg_status tsg_stability_inertia(const tsg_model *model, const double *lv, const double *q,
                                 unsigned rigid, double eig_tol, tsg_stab_ws *ws,
                                 tsg_stab_class *cls, size_t *index);

/* The metric of the motions on the coordinates of strut j in mask (bits
   1 << TSG_Q_*): G = (dE^T dE + dA^T dA) / Lmax^2 (E the strut's base, A its
   top, Lmax the longest strut; G_aa = G_bb = 2 / Lmax^2, G_eps,eps = Ls^2
   cos^2 beta / Lmax^2, G_beta,beta = Ls^2 / Lmax^2, and the terms between a
   base and its top), its Cholesky factor into L and the factor's inverse
   into Li (f x f each, row-major, lower triangular, f the bits in mask).  A
   strut on the pole of its angles (cos beta = 0) moves nothing along eps:
   that pivot is held at round-off, DBL_EPSILON Ls^2 / Lmax^2.  Returns f,
   or -1 if a pivot is not positive (q not finite). */
int tsg_motion_metric(const tsg_model *model, const double *q, size_t j, unsigned mask, double *L,
                      double *Li);
/* The same on the coordinates idx[0..ni) of q (ascending, so strut by
   strut): the factor and its inverse as ni x ni matrices (row-major, zero
   outside the struts' diagonal blocks; L may be NULL).  Returns 0, or -1 if
   a pivot is not positive. */
int tsg_motion_metric_on(const tsg_model *model, const double *q, const size_t *idx, size_t ni,
                         double *L, double *Li);
/* Hs = L^-1 H L^-T on those coordinates (ni x ni, both triangles, from Li
   as tsg_motion_metric_on gives it and H the 4n x 4n matrix, row-major):
   the Hessian per squared displacement in the metric of the motions.  tmp:
   ni x ni numbers. */
void tsg_motion_congruence(const double *Li, const size_t *idx, size_t ni, const double *H,
                           size_t nq, double *tmp, double *Hs);

/* Whether strut j's joint is at the pole of its angles at q: cos^2 beta
   below DBL_EPSILON, the strut along the base x axis to round-off, where
   eps turns the joint's ring about the strut and moves nothing (the pivot
   tsg_motion_metric holds at round-off).  The joint's two axes are then
   the strut itself and (0, cos eps, sin eps), and it resists the moment
   about its cross axis (0, -sin eps, cos eps) only by this singularity. */
int tsg_joint_at_pole(const double *q, size_t j);

/* Stability of a constrained equilibrium: the Hessian of the Lagrangian
   Pi - sum mult_k g_k (constraints `flags`, mult one per constraint as in
   tsg_constraints; NULL: none) on the free coordinates, restricted to the
   directions that keep the active constraints: orthogonal to the rigid
   motions and to the nactive gradient rows `active_rows` (nactive x 4n,
   row-major; an active bound is the row of its unit vector), in the metric
   of the motions.  The second-order test of a constrained minimum (strict
   complementarity assumed). */
tsg_status tsg_stability_constrained(const tsg_model *model, const double *lv, const double *q,
                                     unsigned rigid, unsigned flags, const double *mult,
                                     const double *active_rows, size_t nactive, double eig_tol,
                                     tsg_stab_ws *ws, double *eig, size_t *neig,
                                     tsg_stab_class *cls, size_t *index);

/* The direction of least curvature of that constrained Hessian (the
   Hessian of the Lagrangian on the directions that keep the nactive rows,
   rigid motions projected out, in the metric of the motions): into dq (4n
   numbers, zero on the fixed coordinates) the eigenvector of its least
   eigenvalue as a move of q, of unit length in that metric, into
   *curvature the eigenvalue (an energy: the second derivative of Pi along
   dq).  Where the eigenvalue is negative the state is a constrained saddle
   and Pi decreases along +-dq to second order: a minimiser stalled there
   leaves it along dq (tsg_solve).  TSG_ESINGULAR if no direction keeps the
   constraints or the eigenproblem fails. */
tsg_status tsg_stability_descent(const tsg_model *model, const double *lv, const double *q,
                                 unsigned rigid, unsigned flags, const double *mult,
                                 const double *active_rows, size_t nactive, tsg_stab_ws *ws,
                                 double *dq, double *curvature);

/* --- Structures of nodes and members (tsg_model_new; docs/solver.md
   "Rigid motions in 3D", "Verification of a structure of nodes") --- */

/* The rigid motions of a finalised general model at q under loads lv.  A
   motion is 6 numbers (t, w), dimensionless: every point x moves by
   lmax t + w x (x - centre), lmax the longest strut (1 if none), centre the
   nodes' centroid at q. */
typedef struct {
    double lmax, centre[3];
    size_t nadm;           /* admissible motions: they move no held
                              coordinate and no supported component of a
                              node (and so keep every constraint) */
    double admissible[36]; /* their orthonormal basis, nadm rows of 6 */
    size_t ngauge;         /* gauge modes: the admissible motions that leave
                              W unchanged (translations t with F_net . t = 0;
                              rotations about an axis parallel to every load
                              force when no generalized moment acts) */
    double gauge[36];      /* their orthonormal basis, ngauge rows of 6 */
    double net_force[3];   /* F_net, the sum of the loads' forces */
    double free_force;     /* the largest component of F_net along an
                              admissible translation ... */
    double free_dir[3];    /* ... and that translation (unit vector) */
    int unbalanced;        /* 1 if free_force is not zero (beyond tol of the
                              sum of the loads' magnitudes, or their
                              rounding): no equilibrium exists */
} tsg_rigid_info;

/* The admissible motions (null space of the admissibility rows by the SVD,
   relative tolerance tol: tsg_options.sym_tol), the gauge modes (their
   intersection with the symmetries of W) and the net force along an
   admissible translation.  TSG_EINVAL for a thesis model or one not
   finalised; TSG_ENOMEM. */
tsg_status tsg_rigid_analyse(const tsg_model *model, const double *lv, const double *q, double tol,
                             tsg_rigid_info *info);

/* The tangents in q (tsg_model_nq rows) of the k motions (rows of 6, as in
   tsg_rigid_info) at q, as the columns of the nq x k row-major T. */
void tsg_rigid_motion_tangents(const tsg_model *model, const double *q, const tsg_rigid_info *info,
                               const double *motions, size_t k, double *T);

/* The coordinates to hold so that info's gauge modes are fixed: complete
   pivoting on the rows of their tangents (each over its coordinate's
   scale) that belong to free position coordinates, a pivot counting as
   zero at tol times the largest entry.  gauge receives info->ngauge
   indices into q, increasing; returns their number, or 0 if the modes
   cannot be fixed (degenerate, or out of memory).  If current (ncurrent
   indices; may be NULL) is given, *quality (may be NULL) receives how well
   it fixes them relative to the choice made, |det| of its rows over |det|
   of the chosen rows (in [0, 1]; 1 if there is no mode). */
size_t tsg_rigid_gauge_nodes(const tsg_model *model, const double *q, const tsg_rigid_info *info,
                             double tol, size_t *gauge, double *quality, const size_t *current,
                             size_t ncurrent);

/* The generalized residual of a general model at q under lv: f (nq
   numbers, may be NULL) the virtual work of the tie forces and the loads
   on each coordinate (eqs. 3.43-3.46 at any point (body, c): the forces at
   a point times dp/dq), held ones included, minus dPi/dq; *scale (may be
   NULL) the yardstick of tsg_options.ftol in units of energy: the largest
   tie tension, spring force k max(w, w0) or load force times the longest
   strut, or lever sum G or generalized moment; *escale (may be NULL) the
   same without the spring forces (the energy scale of tsg_stab_zero).
   Scale f_i by the longest strut on a position (tsg_model_body: the base
   coordinates, a node's) and by 1 on an angle to compare it with them.
   TSG_EDOMAIN if a tie has zero length, TSG_EINVAL for a thesis model. */
tsg_status tsg_residual_nodes(const tsg_model *model, const double *lv, const double *q, double *f,
                              double *scale, double *escale);

/* The checks of tsg_verify_nodes. */
typedef struct {
    double residual_max;     /* largest |f_i + (J^T mu)_i| over the free
                                coordinates (the gauge's included), in units
                                of energy (positions times the longest strut) */
    double residual_scale;   /* its yardstick (tsg_residual_nodes) */
    double energy_scale;     /* the energy scale of the stability class */
    double constraint_max;   /* largest |h_i| (a length; 0 if none) */
    double nodal_imbalance;  /* largest component of the nodal balance left
                                by the least-squares strut forces and
                                reactions (a force) */
    double nodal_scale;      /* the largest tie tension or nodal load */
    double reaction_balance; /* |loads + reactions|: the larger of the net
                                force and the net moment about the nodes'
                                centroid over the longest strut (a force) */
    double reaction_lever;   /* how much of the nodal imbalance the reaction
                                balance can sum: it is the sum over the nodes
                                of the imbalance left at each (force) and of
                                its moment over the longest strut, so with
                                every node within e it is within e times
                                sqrt(3) max(nnodes, sum |x_i - centroid| /
                                longest), this number: its tolerance is the
                                nodal balance's times it */
    int two_force;           /* 1 if the nodal balance holds every load: a
                                strut's joint moments (thesis generalized
                                moments) as the pair of forces at its nodes
                                with the couple's virtual work (docs/model.md
                                "Loads on struts"); 0 if some strut carries a
                                moment left out (at its chart's pole, cos beta
                                = 0), its check then residual_max alone */
} tsg_node_check;

/* The verification of a state q of a general model under lv, independent
   of the solver: (1) the generalized residual (tsg_residual_nodes) plus
   J^T mu, mu (neq numbers, may be NULL) the least-squares multipliers of
   the equality constraints that minimise it over the free coordinates
   (the Lagrangian Pi - mu . h), into f (nq numbers, may be NULL);
   (2) the nodal balance at the node positions x (3 nnodes, may be NULL):
   tie tensions and loads at the nodes (a strut's loads split to its nodes
   by the lever rule, its joint moments as a pair of forces normal to it)
   and the elastic struts' forces, unknowns each rigid
   strut's axial force strut_force (nstruts + nbars, compression positive,
   may be NULL: the rigid struts' from the balance, then the elastic
   struts' from their law at x) and the
   reactions at the supported components (reaction: 3 nnodes, global
   frame, 0 on unsupported components; may be NULL), found by least
   squares (the SVD; the least-norm solution where the struts and supports
   are statically indeterminate); (3) the reactions' balance with the
   loads.  TSG_EINVAL for a thesis model, TSG_EDOMAIN if a tie has zero
   length, TSG_ENOMEM. */
tsg_status tsg_verify_nodes(const tsg_model *model, const double *lv, const double *q, double *f,
                            double *mu, double *x, double *strut_force, double *reaction,
                            tsg_node_check *check);

/* Newton's third law per strut of a general model (Sections 2.4 and 2.6
   in node form): each rigid strut as a free body, the wrench of what acts
   at its two nodes -- the tie tensions along the ties' Pluecker lines, the
   loads (a strut's split to its nodes by the lever rule), the reactions,
   and at a node shared with other struts their axial forces along their
   lines -- about its first node; zero for a two-force member in
   equilibrium.  x: node positions (3 nnodes), strut_force (nstruts + nbars,
   compression positive) and reaction (3 nnodes): those of
   tsg_verify_nodes (the floor's push of a constrained state among the
   reactions); tie_extra (nties, or NULL: none) the tension a minimiser's
   constraint adds to each tie (tsg_node_forces).  *max_dev: the largest component over all struts, a
   force times the longest strut or a moment (tsg_residual's units); NaN
   when some strut carries a generalized moment (no two-force member: the
   check does not apply).  For a strut whose nodes are neither supported
   nor shared it uses no number of the least squares.  TSG_EINVAL (NULL
   argument, thesis or unfinalised model), TSG_EDOMAIN (a tie of zero
   length), TSG_ENOMEM. */
tsg_status tsg_newton3_nodes(const tsg_model *model, const double *lv, const double *x,
                             const double *strut_force, const double *reaction,
                             const double *tie_extra, double *max_dev);
/* tsg_stability_nodes of a constrained state: the inequalities of flags
   with cmult[k] != 0 (cmult: tsg_constraints_count(model, flags) numbers,
   the multipliers of those that hold the structure, 0 for the others; NULL:
   none) are held as the equalities are, their rows beside J and
   - sum cmult d2g in the Hessian of the Lagrangian. */
tsg_status tsg_stability_nodes_constrained(const tsg_model *model, const double *lv,
                                           const double *q, const double *mu, unsigned flags,
                                           const double *cmult, const double *T, size_t k,
                                           double rank_tol, double eig_tol, double *eig,
                                           size_t *neig, tsg_stab_class *cls, size_t *index);

/* The forces a minimiser's inequality constraints (tsg_energy.h) exert on a
   state of a general model: tie_extra (nties, or NULL) the tension added to
   each tie (a tie held at its free length by TSG_CON_TENSION carries minus
   its multiplier), node_up (nnodes, or NULL) the floor's upward push on each
   node (TSG_CON_GROUND: its multiplier). */
typedef struct {
    const double *tie_extra;
    const double *node_up;
} tsg_node_forces;

/* tsg_verify_nodes with the constraint forces cf (NULL: none) in the
   residual and the nodal balance: the KKT stationarity of a constrained
   state; the floor's push is added to the reactions (reaction, z). */
tsg_status tsg_verify_nodes_constrained(const tsg_model *model, const double *lv, const double *q,
                                        const tsg_node_forces *cf, double *f, double *mu, double *x,
                                        double *strut_force, double *reaction,
                                        tsg_node_check *check);

/* The stability class of a general model's state: the eigenvalues (eig:
   up to nq numbers, ascending; *neig their count) of the Hessian of the
   Lagrangian H + sum (-mu_i) d2h_i (mu: tsg_verify_nodes' multipliers;
   NULL if neq = 0) in the scaled coordinates (positions over the longest
   strut: every entry an energy) on the free coordinates, restricted to
   the constraints' tangent space with the k gauge tangents T (nq x k,
   tsg_rigid_motion_tangents of tsg_rigid_info.gauge) removed (Z an
   orthonormal basis of the null space of [J D; T^T D^-1] by the SVD, a
   singular value counting as zero at rank_tol of the largest), and the
   class by the unit-invariant zero of tsg_stab_zero(eig_tol, E, ...),
   E = tsg_residual_nodes' escale.  It does not depend on which
   coordinates hold the gauge.  TSG_ENOMEM, TSG_ESINGULAR (SVD or
   eigensolver failed), TSG_EDOMAIN. */
tsg_status tsg_stability_nodes(const tsg_model *model, const double *lv, const double *q,
                               const double *mu, const double *T, size_t k, double rank_tol,
                               double eig_tol, double *eig, size_t *neig, tsg_stab_class *cls,
                               size_t *index);

#ifdef __cplusplus
}
#endif

#endif /* TSG_VERIFY_H */
