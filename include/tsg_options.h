/* SPDX-License-Identifier: MIT */
/* The options of the numerics: the solver methods, the predictors of the
   load steps, the output items of the verification, and every tolerance
   and limit, with their defaults and their check. */
#ifndef TSG_OPTIONS_H
#define TSG_OPTIONS_H

#include <stddef.h>
#include "tsg_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Solver methods.  Newton on the virtual-work residuals is always built in;
   the minimisers are drop-in methods of the same interface. */
typedef enum {
    TSG_METHOD_NEWTON = 0, /* Newton on the virtual-work residuals (always built) */
    TSG_METHOD_SLSQP = 1,  /* NLopt LD_SLSQP: minimises Pi, any constraints */
    TSG_METHOD_MMA = 2,    /* NLopt LD_MMA */
    TSG_METHOD_CCSAQ = 3,  /* NLopt LD_CCSAQ */
    TSG_METHOD_LBFGS = 4,  /* NLopt LD_LBFGS: bounds only, no inequality */
    TSG_METHOD_IPOPT = 5   /* Ipopt, exact Hessian of the Lagrangian */
} tsg_method;

/* Name of a method ("newton"; static string), or "unknown". */
const char *tsg_method_name(tsg_method method);
/* The method called `name` ("newton", "slsqp", "mma", "ccsaq", "lbfgs",
   "ipopt"); TSG_EINVAL if none is (or name is NULL).  A known method may
   still be built out (tsg_method_available). */
tsg_status tsg_method_from_name(const char *name, tsg_method *method);
/* The names of every known method, separated by ", " (static string). */
const char *tsg_method_list(void);
/* 1 if the method's backend is built into this library, 0 if it was left out
   (its library was missing at build time). */
int tsg_method_available(tsg_method method);

/* How each load step's solve is started. */
typedef enum {
    TSG_PREDICT_SECANT = 0,   /* extrapolate the last two equilibria (from step 2
                               on); falls back to the previous equilibrium if
                               the solve fails from there */
    TSG_PREDICT_NONE = 1,     /* the previous equilibrium, as the thesis did */
    TSG_PREDICT_QUADRATIC = 2 /* the default: extrapolate the last three
                               equilibria (from step 3 on; the secant at step
                               2) when that start has the smaller residual,
                               falling back to the secant and then to the
                               previous equilibrium if the solve fails; the
                               minimisers take the secant */
} tsg_predictor;

/* What the verification of a state computes beyond its core (coordinates,
   bases and tops, tie lengths, tensions and slack flags, Pi, the largest
   residual of eqs. 3.43-3.46, bounds): bits of tsg_options.output.  The last
   stored state gets every selected item; the states before it get only
   TSG_OUTPUT_STABILITY among them (the class, for the report of stability
   changes along the path), unless TSG_OUTPUT_STEPS asks for all at every
   state.  A tsg_step says what it holds in `computed`.  TSG_OUTPUT_EVENTS
   and TSG_OUTPUT_COMPARISON are items of the whole result, not of a
   state. */
enum {
    TSG_OUTPUT_NEWTON3 = 1u << 0,     /* Newton's-third-law balance of every
                                         strut and the reactions at the bases */
    TSG_OUTPUT_PLUCKER = 1u << 1,     /* Pluecker coordinates of every tie */
    TSG_OUTPUT_STABILITY = 1u << 2,   /* stability class and index */
    TSG_OUTPUT_EIGENVALUES = 1u << 3, /* the eigenvalues of the Hessian (implies
                                         the class from them) */
    TSG_OUTPUT_CONTACT = 1u << 4,     /* strut-strut and tie-strut distances,
                                         lowest top */
    TSG_OUTPUT_STEPS = 1u << 5,       /* every item at every state, not only at
                                         the last */
    TSG_OUTPUT_EVENTS = 1u << 6,      /* locate the load factor where the first
                                         tie goes slack (tsg_result_slack_event;
                                         without it the event is reported at the
                                         step's own load factor, not located) */
    TSG_OUTPUT_COMPARISON = 1u << 7,  /* for a minimiser's path: follow it with
                                         Newton too and compare the final
                                         states (tsg_result_newton_comparison),
                                         a second solve of the whole path */
    TSG_OUTPUT_ALL = (1u << 8) - 1
};

/* The name of one output bit ("newton3", "plucker", "stability",
   "eigenvalues", "contact", "steps", "events", "comparison"; static string),
   NULL if not a single bit; and the bit called `name`, 0 if none. */
const char *tsg_output_name(unsigned bit);
unsigned tsg_output_from_name(const char *name);
/* The names of every output bit, in bit order, separated by ", " (static
   string). */
const char *tsg_output_list(void);

/* Every tolerance and limit of the numerics, with defaults from
   tsg_options_default(). */
typedef struct {
    tsg_method method;
    tsg_predictor predictor;
    /* Newton on the residuals (src/solvers/newton.c) */
    double ftol;            /* converged when max |f_i| <= ftol * fscale, where
                             fscale is the largest single term of the residual
                             equations (tie force times lever, load), both in
                             units of energy (tsg_residual, tsg_verify.h) */
    int max_iter;           /* Newton iterations per load step */
    double ls_armijo;       /* sufficient-decrease constant of the line search */
    double ls_shrink;       /* step reduction factor of the line search, in (0,1) */
    double ls_min;          /* smallest step fraction before giving up */
    double max_angle_step;  /* largest change of an angle in one Newton step, rad */
    double max_length_step; /* largest change of a base coordinate in one Newton
                              step, as a fraction of the longest strut */
    double singular_rcond;  /* reciprocal condition below which a Newton matrix is
                             treated as singular and regularised */
    double newton_reuse;    /* a Newton step that contracted the residual norm by
                             this factor or more lets the next step reuse its
                             factorisation (a chord step, kept only if it
                             passes the line search whole); 0: always a fresh
                             Hessian */
    int sparse_min_struts;  /* from this many struts on, Newton and the stability
                             class use the sparse Hessian and CHOLMOD's LDL^T
                             (docs/scaling.md) instead of dense matrices */
    int eig_max_struts;     /* the eigenvalues (dense, O(n^3)) are computed for
                             at most this many struts; above, the class comes
                             from the inertia alone */
    /* Unloaded position (Yin's equations, src/physics/yin.c) */
    double yin_tol;   /* largest relative residual of eqs. 3.16-3.18 at the
                             root, each against its largest term */
    int yin_max_iter; /* iterations of each bracketing (src/physics/yin.c) */
    /* Verification (src/physics/verify.c) */
    double eig_tol;   /* an eigenvalue or pivot of the Hessian in the metric
                             of the motions with |v| <= eig_tol times the
                             state's energy scale
                             (plus round-off) counts as zero (class
                             "singular"; tsg_stab_zero, tsg_verify.h) */
    double sym_tol;   /* relative size below which a net load component
                             counts as zero when rigid motions are detected */
    double gauge_tol; /* the coordinates held to fix the rigid motions
                             (the gauge) are chosen again where they fix them
                             worse than this fraction of the best choice there
                             (tsg_rigid_gauge_quality) */
    unsigned output;  /* TSG_OUTPUT_* bits: what the verification
                             computes (default TSG_OUTPUT_ALL); without
                             TSG_OUTPUT_STABILITY and _EIGENVALUES no
                             stability class is computed */
    /* Minimisers (src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c) */
    unsigned constraints;  /* TSG_CON_TENSION | TSG_CON_GROUND (tsg_energy.h):
                             inequalities the minimisers enforce */
    double opt_tol;        /* relative tolerance handed to the minimiser (NLopt
                             xtol_rel and ftol_rel; Ipopt tol relative to the
                             residual scale) */
    int opt_maxeval;       /* largest number of objective evaluations */
    double kkt_tol;        /* a minimiser's result passes its cross-check when
                             stationarity and complementarity are within
                             kkt_tol times the residual scale and no
                             constraint or bound is violated by more than
                             kkt_tol times the longest strut */
    double active_tol;     /* a constraint counts as active when g <= active_tol
                             times the longest strut */
    int polish;            /* polish a minimiser's result with Newton (1):
                             on the residuals when no constraint is active,
                             on the KKT system of the active set otherwise
                             (docs/solver.md) */
    double polish_radius;  /* the polish on the residuals is kept only if it
                             moves no angle more than this (rad) and no base
                             more than this times the longest strut (the
                             KKT polish is kept when its Newton corrections
                             contract, docs/solver.md) */
    double event_tol;      /* events (a tie reaching its free length) are
                             located in the load factor to this, relative */
    double snap_min_step;  /* a load step suspected of leaving the branch of
                             the state before is followed along that branch
                             in sub-steps, halved down to this fraction of
                             the load step; where the smallest fails, the
                             branch ends (a snap-through, tsg_result_snap) */
    double snap_ratio;     /* a sub-step of that branch stays on it when it
                             converges no further from its start, the secant
                             through the last two states, than this times
                             the secant's own move (or polish_radius): the
                             secant of a longer sub-step before misses the
                             turn of the branch near a fold */
    double contact_radius; /* radius of every strut for the contact check, as
                             a fraction of the longest strut (0: no contact
                             events on a path) */
    /* Input */
    double start_length_tol; /* relative tolerance on |top - base| - length of
                                an explicit start given by tops: the thesis
                                prints Section 2.5's start to three digits
                                (0.2497 m for a 0.25 m strut) */
} tsg_options;

/* Fills *options with the defaults (documented in docs/solver.md, with the
   range of every field; one table in src/core/options.c holds them all). */
void tsg_options_default(tsg_options *options);
/* TSG_OK if every field of *options lies in its range (docs/solver.md:
   tolerances and line-search factors in (0, 1), step limits > 0, iteration
   limits >= 1, a known method and predictor, known bits); otherwise
   TSG_EINVAL, and message (may be NULL) names the first field out of range,
   its range and its value.  tsg_solve, tsg_path and tsg_explore check their
   problem's options so on entry. */
tsg_status tsg_options_check(const tsg_options *options, char *message, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_OPTIONS_H */
