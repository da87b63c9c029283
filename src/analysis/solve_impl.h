/* SPDX-License-Identifier: MIT */
/* Private: the parts of tsg_solve (src/analysis/solve.c, the driver) and
   their workspace.  solve_step.c solves one load step (the predictor, the
   checks of a jump to another branch, the rigid-motion gauge),
   solve_minimiser.c does what follows a minimiser's solve (the active set,
   the KKT polish, the test at a joint's pole, the step off a saddle),
   solve_verify.c verifies and stores each state, solve_slack.c locates where
   the first tie goes slack. */
#ifndef TSG_SOLVE_IMPL_H
#define TSG_SOLVE_IMPL_H

#include <stddef.h>

#include "core/result_impl.h"
#include "physics/energy_sparse.h"
#include "solvers/backend.h"
#include "tsg_problem.h"
#include "tsg_verify.h"

/* The predictor of a load step and the checks of its branch
   (src/analysis/solve_step.c); 4n numbers each unless said. */
typedef struct {
    double *qprev, *qprev2; /* the last two equilibria before qlast */
    double *qlast;          /* the last equilibrium while a step is tried */
    double *qstart;         /* the start of the attempt being made */
    double *qaside;         /* a state set aside as a suspected branch jump */
    double *qhalf, *lvhalf; /* the branch followed in half steps: 4n, 8n */
    double *pts;            /* 18 n: bases and tops of three states */
    double *gstart;         /* dPi/dq at the quadratic start */
} solve_pred;

/* The stability class of the stored states (src/analysis/solve_verify.c). */
typedef struct {
    tsg_stab_ws *sws;       /* dense stability, or for large n: */
    tsg_stab_ws *kws;       /* the KKT polish's second-order test where sws
                               is not allocated (allocated when needed) */
    tsg_sparse_hessian *sh; /* the sparse Hessian and its factorisation */
    tsg_sparse_factor *sf;
    int sborrowed;        /* sh, sf are the Newton backend's (bws) */
    unsigned char *smask; /* 4n */
} solve_stab;

/* A minimiser's constraints, multipliers and polish
   (src/analysis/solve_minimiser.c). */
typedef struct {
    double *mult, *g;                        /* multipliers and values of the constraints */
    double *lower, *upper;                   /* 4n: multipliers of the bounds */
    double *tie_extra, *top_up, *base_force; /* the forces they exert
                                  (tsg_constraint_forces): nties, n, 2n */
    double *rows;                            /* (nconstraints + 4n) x 4n: active rows */
    size_t *rowref;                          /* what each row is: constraint k, or nc + i
                                  for the lower bound of q_i, nc + 4n + i its
                                  upper */
    size_t nactive;
    int polished;
    double *qsave;             /* a state kept while polishing */
    double *qsaddle, *dsaddle; /* a KKT point that is no minimum, and its
                                  direction of negative curvature (4n each) */
    double *saddle_mu;         /* the multipliers of the active rows there */
    double saddle_curv;        /* the curvature along dsaddle (< 0) */
    int stalled;               /* the minimiser stalled next to that saddle */
} solve_min;

typedef struct {
    /* the solvers */
    const tsg_backend *be; /* the method's backend */
    void *bws;             /* its workspace */
    const tsg_backend *nb; /* Newton's backend: dense, or sparse for large n */
    void *pws;             /* its workspace, to polish a minimiser's result and
                               locate slack events (allocated when needed) */
    int minimiser;         /* the method is a minimiser */
    /* the current state: q under lv */
    double *lv, *q;        /* 8n, 4n */
    double *f;             /* 4n: its residual (scratch) */
    unsigned char *active; /* 4n: the coordinates the step moves */
    double *T;             /* 4n x 3: rigid tangents (tsg_rigid_gauge) */
    double *ework;         /* tsg_energy_work's frames */
    double scale_hint;     /* the residual yardstick of the last stored state */
    int f_valid;           /* f holds tsg_residual at (q, lv), of scale f_scale
                               (Newton's confirmation of convergence) */
    double f_scale;
    solve_pred pred;
    solve_stab stab;
    solve_min mn;
} solve_ws;

/* --- src/analysis/solve_step.c --- */

/* The coordinates the step solves for, into w->active: the free ones less
   the gauge r->gauge holds. */
void tsg_solve_hold_gauge(const tsg_result *r, solve_ws *w);

/* Load step s at load factor lambda from the last equilibrium w->q: the
   predictor's start, the solve, the checks of its branch and gauge; the
   state is stored in r (not yet finished) and left in w->q.  info receives
   the last solve's account. */
tsg_status tsg_solve_step(tsg_result *r, const tsg_problem *p, solve_ws *w, size_t s, double lambda,
                          unsigned rigid, tsg_backend_info *info);

/* --- src/analysis/solve_minimiser.c --- */

/* After a minimiser's step: the active constraints and bounds, the forces
   they exert, the test at a joint's pole and the polish; *bst and info
   updated. */
void tsg_solve_minimiser_result(const tsg_model *m, const tsg_options *o, solve_ws *w,
                                unsigned rigid, tsg_status *bst, tsg_backend_info *info);

/* A start off the saddle a minimiser stalled next to, into w->q; 0 if none. */
int tsg_solve_leave_saddle(const tsg_model *m, const tsg_options *o, solve_ws *w);

/* Moves the active rows that carry a force to tol to the front and returns
   their number. */
size_t tsg_solve_forced_rows_first(const tsg_model *m, const tsg_options *o, solve_ws *w,
                                   double tol);

/* --- src/analysis/solve_verify.c --- */

/* Verifies w->q under w->lv and stores it as a new state of r at
   load_factor (`last`: the last state of the path, which gets every output
   item), timed in r->t_verify. */
tsg_status tsg_solve_store(tsg_result *r, const tsg_options *o, solve_ws *w, double load_factor,
                           unsigned rigid, int iterations, tsg_status step_status, int last);

/* --- src/analysis/solve_slack.c --- */

/* After the step at lambda: if its state is the first with a slack tie, the
   slack event (r->slack_event), located along Newton's path when the
   output list has TSG_OUTPUT_EVENTS.  TSG_OK or TSG_ENOMEM. */
tsg_status tsg_solve_slack_event(tsg_result *r, const tsg_options *o, solve_ws *w, double lambda);

/* --- src/analysis/solve_snap.c --- */

/* A branch of equilibria to follow in sub-steps: its states (nx numbers
   each), Newton at a load factor, and the distance of two states. */
typedef struct {
    size_t nx;
    void *ctx; /* the callbacks' own */
    /* Newton at load factor lambda from x, its solution into x: 1 if it
       converged, 0 if not, -1 out of memory */
    int (*solve)(void *ctx, double lambda, double *x);
    /* the distance of two states over the longest strut (the largest move
       of a node, or of a base or top) */
    double (*distance)(void *ctx, const double *x1, const double *x2);
} tsg_branch;

/* Where a followed branch went: ended (1) between the load factors lo (the
   last sub-step that converged on it) and hi (the next, which did not);
   the solves it took. */
typedef struct {
    int ended;
    double lo, hi;
    int solves;
    int unknown; /* Newton failed at the start itself: nothing is known (x is
                    x0) */
} tsg_branch_end;

/* Follows the branch through the equilibrium x0 at lam0 (xbefore at
   lam_before, the equilibrium before it on the branch, for the secant;
   NULL: none) towards lam1 > lam0 in sub-steps, from x0 solved again at
   lam0 under the sub-steps' loads unless same_loads says they are x0's
   own (end->unknown if that fails), the first
   half the step,
   each from the secant through the last two states; a sub-step that does
   not converge, or lands further from its start than ratio times the
   secant's move (and than radius), is halved, down to min_step times lam1 - lam0:
   where that smallest fails the branch ends (end->ended).  The branch's
   last state (at lam1, or at end->lo) into x (nx).  TSG_OK or
   TSG_ENOMEM. */
tsg_status tsg_branch_follow(const tsg_branch *b, const double *xbefore, double lam_before,
                             const double *x0, double lam0, double lam1, double min_step,
                             double ratio, double radius, int same_loads, double *x,
                             tsg_branch_end *end);

/* Whether the stability of prev and cur (both known) differ as they do
   across a fold: by an odd number of negative eigenvalues (the
   determinant's sign changes), or either singular.  An even change (two
   eigenvalues crossing at a symmetric bifurcation, Example 1's last step)
   keeps the determinant's sign, which a simple fold does not. */
int tsg_branch_class_crossed(const tsg_step *prev, const tsg_step *cur);

/* --- src/analysis/solve.c --- */

/* The checks of the method on entry, thesis model or not: its backend
   into *be (TSG_EBACKEND if it is built out), the inequalities of
   solver.tension and solver.ground with a method that cannot take them
   (Newton, L-BFGS: TSG_EINVAL).  The reason in msg. */
tsg_status tsg_solve_check_method(const tsg_options *o, const tsg_backend **be, char *msg,
                                  size_t msglen);

/* --- src/analysis/solve_nodes.c --- */

/* tsg_solve and tsg_solve_stream (streamed) on a structure of nodes and
   members (tsg_model_is_general): the same statuses and result. */
tsg_status tsg_solve_nodes(const tsg_problem *problem, int streamed, tsg_state_callback on_state,
                           void *user, tsg_result **out, char *msg, size_t msglen);

/* The loads of the finalised general model m at full load against the
   translations no support prevents: TSG_EINVAL with msg naming the net
   force and the free direction if no equilibrium exists (also tsg_path's
   check), TSG_ENOMEM, else TSG_OK. */
tsg_status tsg_nodes_check_loads(const tsg_model *m, const tsg_options *o, char *msg,
                                 size_t msglen);

#endif /* TSG_SOLVE_IMPL_H */
