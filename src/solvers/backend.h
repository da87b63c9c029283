/* SPDX-License-Identifier: MIT */
/* Private: the one interface every solver backend implements.  A backend
   finds the equilibrium of one load step: it moves the active coordinates of
   q (the free ones minus those held to fix a rigid-motion gauge) and leaves
   the others as they are.  Minimisers minimise Pi (tsg_energy) over the
   active coordinates subject to the bounds tsg_model_lower/upper and to the
   inequalities options->constraints (tsg_constraints*, tsg_energy.h); they
   report the multipliers.  The caller cross-checks every result (KKT,
   residuals) and decides whether it counts as converged.

   On a structure of nodes and members (tsg_model_is_general) q has
   tsg_model_nq numbers wherever this header says 4n, the coordinate scales
   are tsg_model_coord_scales' (per body), there are no bounds, and the
   model's equality constraints h(q) = 0 (tsg_equality: shared nodes,
   supported strut tips) hold at the end: SLSQP and Ipopt enforce them;
   MMA, CCSAQ and L-BFGS take no equality and refuse a model that has one
   (TSG_EINVAL, reason saying so). */
#ifndef TSG_BACKEND_H
#define TSG_BACKEND_H

#include "tsg_model.h"
#include "tsg_options.h"

typedef struct {
    int iterations;      /* iterations (or objective evaluations) taken */
    double residual_max; /* largest |f_i| over the active coordinates at the end */
    double scale;        /* the yardstick of tsg_options.ftol at the end; on
                            input, if > 0, an estimate of it (the previous
                            state's), which Newton uses until it confirms
                            convergence with the independent residual */
    char reason[256];    /* why it stopped without converging ("" if it did) */
    /* Set by the caller before solve() (may be NULL): 4n numbers where the
       Newton backends, when they return TSG_OK, leave the independent
       residual tsg_residual() at the returned q, the one that confirmed
       convergence (its scale in `scale`), and set residual_valid; the
       verification then need not compute it again. */
    double *residual;
    int residual_valid;
    /* Set by the caller before solve() (may be NULL): dPi/dq at q under the
       loads, 4n numbers, which the Newton backends take instead of
       computing it again. */
    const double *gradient;
    /* Set by the caller before solve(): once converged, the Newton backends
       take one more step from the factorisation held (a chord step) and
       keep it if it lowers the independent residual over the free
       coordinates: the round-off floor for about the cost of one residual
       (the last state of a load path). */
    int polish;
    /* Set by the caller before solve(): buffers the minimisers fill (Newton
       zeroes them).  Signs: every multiplier >= 0 at a KKT point, with the
       Lagrangian L = Pi - sum mult_i g_i - sum lower_i (x_i - lo_i)
       - sum upper_i (hi_i - x_i). */
    double *mult;       /* tsg_constraints_count(model, options->constraints) */
    double *lower_mult; /* 4n: multipliers of the lower bounds (0 where inactive) */
    double *upper_mult; /* 4n: multipliers of the upper bounds */
    double *eq_mult;    /* tsg_model_neq (general models): the multipliers mu
                           of the equalities, L = Pi - mu . h (the sign of
                           newton_kkt.h; either sign) */
} tsg_backend_info;

typedef struct {
    const char *name;
    /* workspace for the model's structure, allocated once per solve */
    void *(*alloc)(const tsg_model *model);
    void (*free)(void *ws);
    /* TSG_OK when converged to options->ftol; TSG_ENOCONV (or TSG_ESINGULAR,
       TSG_EDOMAIN) with q holding the best state reached otherwise */
    tsg_status (*solve)(const tsg_model *model, const double *lv, const unsigned char *active,
                        const tsg_options *options, void *ws, double *q, tsg_backend_info *info);
} tsg_backend;

/* The largest change of coordinate i (4j + TSG_Q_*) in one Newton step:
   max_angle_step (rad) for an angle, max_length_step longest struts (lmax)
   for a base coordinate. */
static inline double tsg_step_cap(const tsg_options *o, size_t i, double lmax)
{
    return (i % TSG_QPS) >= TSG_Q_EPS ? o->max_angle_step : o->max_length_step * lmax;
}

/* The bounds of the coordinates into lo, hi (4n each): a thesis model's
   slots (tsg_model_lower, tsg_model_upper); none (-HUGE_VAL, HUGE_VAL) on a
   general model. */
void tsg_backend_bounds(const tsg_model *model, double *lo, double *hi);

/* For the minimisers: the scaled variables.  For the 4n coordinates the
   scale c (tsg_model_coord_scales: 1 for the angles, lmax for the
   positions), pos[i] (the place of q_i among the active coordinates, -1 if
   it is held) and act (the active ones in order, na of them); qc is q moved
   into the bounds lo, hi (tsg_backend_bounds), and x = qc / c over the
   active ones with its bounds xlo, xhi (-HUGE_VAL, HUGE_VAL where there is
   none).  c, pos, act, qc: 4n each; x, xlo, xhi: na.  Returns na. */
size_t tsg_backend_scale(const tsg_model *model, const unsigned char *active, const double *q,
                         const double *lo, const double *hi, double lmax, double *c, long *pos,
                         size_t *act, double *qc, double *x, double *xlo, double *xhi);

/* Sorts equality i (value h at q) for a minimiser, as
   tsg_backend_constraint sorts an inequality: 1 if it moves with an active
   coordinate; 0 if only held coordinates move it and it holds (|h| <= tol);
   -1 if it cannot hold, with the reason in reason (len bytes). */
int tsg_backend_equality(const tsg_model *model, const double *q, size_t i, double h,
                         const unsigned char *active, double tol, char *reason, size_t len);

/* Sorts inequality constraint k (value g at q) for a minimiser: 1 if it
   moves with an active coordinate (its gradient's nonzeros are left in idx
   and val, *nnz of them, TSG_CON_NNZ at most); 0 if only held coordinates
   move it and it holds (g >= -tol), so that it can be left out; -1 if it
   cannot hold, with the reason in reason (len bytes). */
int tsg_backend_constraint(const tsg_model *model, unsigned flags, const double *q, size_t k,
                           double g, const unsigned char *active, double tol, size_t *idx,
                           double *val, size_t *nnz, char *reason, size_t len);

/* The energy scale P of the minimisers' objective Pi / P at q
   (tsg_stab_energy; tsg_residual_nodes' escale on a general model). */
tsg_status tsg_backend_energy_scale(const tsg_model *model, const double *lv, const double *q,
                                    double *scale);

/* The independent residual at q into f (4n) and its yardstick
   (tsg_residual; tsg_residual_nodes on a general model). */
tsg_status tsg_backend_residual(const tsg_model *model, const double *lv, const double *q,
                                double *f, double *scale);

extern const tsg_backend tsg_backend_newton;
/* The same Newton iteration with the sparse Hessian and a sparse LDL^T
   (src/solvers/newton_sparse.c, src/physics/energy_sparse.h): memory and cost per
   iteration O(n), for large structures (docs/scaling.md) */
extern const tsg_backend tsg_backend_newton_sparse;
/* The sparse Hessian and factorisation inside a workspace of
   tsg_backend_newton_sparse, borrowed: the stability class of a large
   structure reuses them between Newton's solves rather than holding a
   second copy. */
struct tsg_sparse_hessian;
struct tsg_sparse_factor;
void tsg_newton_sparse_matrices(void *ws, struct tsg_sparse_hessian **h,
                                struct tsg_sparse_factor **f);
#ifdef TSG_HAVE_NLOPT
/* NLopt: one backend per algorithm, sharing src/solvers/backend_nlopt.c */
extern const tsg_backend tsg_backend_slsqp;
extern const tsg_backend tsg_backend_mma;
extern const tsg_backend tsg_backend_ccsaq;
extern const tsg_backend tsg_backend_lbfgs;
#endif
#ifdef TSG_HAVE_IPOPT
extern const tsg_backend tsg_backend_ipopt;
#endif

/* The backend of a method (src/solvers/backend.c), NULL if it is built out
   (tsg_method_available) or unknown: a minimiser's own, Newton's dense one
   for TSG_METHOD_NEWTON. */
const tsg_backend *tsg_backend_for(tsg_method method);

#endif /* TSG_BACKEND_H */
