/* Problems (a model, a start, a load path, options), the solvers that follow
   the load path, and the verified results they return. */
#ifndef TSG_SOLVE_H
#define TSG_SOLVE_H

#include <stddef.h>
#include "tsg_model.h"
#include "tsg_version.h"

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
    TSG_PREDICT_SECANT = 0, /* extrapolate the last two equilibria (from step 2
                               on); falls back to the previous equilibrium if
                               the solve fails from there */
    TSG_PREDICT_NONE = 1,   /* the previous equilibrium, as the thesis did */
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
   state.  A tsg_step says what it holds in `computed`. */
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
    TSG_OUTPUT_ALL = (1u << 7) - 1
};

/* The name of one output bit ("newton3", "plucker", "stability",
   "eigenvalues", "contact", "steps", "events"; static string), NULL if not a single
   bit; and the bit called `name`, 0 if none. */
const char *tsg_output_name(unsigned bit);
unsigned tsg_output_from_name(const char *name);

/* Every tolerance and limit of the numerics, with defaults from
   tsg_options_default(). */
typedef struct {
    tsg_method method;
    tsg_predictor predictor;
    /* Newton on the residuals (src/solvers/newton.c) */
    double ftol;          /* converged when max |f_i| <= ftol * fscale, where
                             fscale is the largest single term of the residual
                             equations (tie force times lever, load), both in
                             units of energy (tsg_residual, tsg_verify.h) */
    int max_iter;         /* Newton iterations per load step */
    double ls_armijo;     /* sufficient-decrease constant of the line search */
    double ls_shrink;     /* step reduction factor of the line search, in (0,1) */
    double ls_min;        /* smallest step fraction before giving up */
    double max_angle_step;/* largest change of an angle in one Newton step, rad */
    double max_length_step;/* largest change of a base coordinate in one Newton
                              step, as a fraction of the longest strut */
    double singular_rcond;/* reciprocal condition below which a Newton matrix is
                             treated as singular and regularised */
    double newton_reuse;  /* a Newton step that contracted the residual norm by
                             this factor or more lets the next step reuse its
                             factorisation (a chord step, kept only if it
                             passes the line search whole); 0: always a fresh
                             Hessian */
    int sparse_min_struts;/* from this many struts on, Newton and the stability
                             class use the sparse Hessian and CHOLMOD's LDL^T
                             (docs/scaling.md) instead of dense matrices */
    int eig_max_struts;   /* the eigenvalues (dense, O(n^3)) are computed for
                             at most this many struts; above, the class comes
                             from the inertia alone */
    /* Unloaded position (Yin's equations, src/physics/yin.c) */
    double yin_tol;       /* largest relative residual of eqs. 3.16-3.18 at the
                             root, each against its largest term */
    int yin_max_iter;     /* iterations of each bracketing (src/physics/yin.c) */
    /* Verification (src/physics/verify.c) */
    double eig_tol;       /* an eigenvalue or pivot of the Hessian in the metric
                             of the motions with |v| <= eig_tol times the
                             state's energy scale
                             (plus round-off) counts as zero (class
                             "singular"; tsg_stab_zero, tsg_verify.h) */
    double sym_tol;       /* relative size below which a net load component
                             counts as zero when rigid motions are detected */
    double gauge_tol;     /* the coordinates held to fix the rigid motions
                             (the gauge) are chosen again where they fix them
                             worse than this fraction of the best choice there
                             (tsg_rigid_gauge_quality) */
    unsigned output;      /* TSG_OUTPUT_* bits: what the verification
                             computes (default TSG_OUTPUT_ALL); without
                             TSG_OUTPUT_STABILITY and _EIGENVALUES no
                             stability class is computed */
    /* Minimisers (src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c) */
    unsigned constraints; /* TSG_CON_TENSION | TSG_CON_GROUND (tsg_energy.h):
                             inequalities the minimisers enforce */
    double opt_tol;       /* relative tolerance handed to the minimiser (NLopt
                             xtol_rel and ftol_rel; Ipopt tol relative to the
                             residual scale) */
    int opt_maxeval;      /* largest number of objective evaluations */
    double kkt_tol;       /* a minimiser's result passes its cross-check when
                             stationarity and complementarity are within
                             kkt_tol times the residual scale and no
                             constraint or bound is violated by more than
                             kkt_tol times the longest strut */
    double active_tol;    /* a constraint counts as active when g <= active_tol
                             times the longest strut */
    int polish;           /* polish a minimiser's result with Newton (1):
                             on the residuals when no constraint is active,
                             on the KKT system of the active set otherwise
                             (docs/solver.md) */
    double polish_radius; /* the polish on the residuals is kept only if it
                             moves no angle more than this (rad) and no base
                             more than this times the longest strut (the
                             KKT polish is kept when its Newton corrections
                             contract, docs/solver.md) */
    double event_tol;     /* events (a tie reaching its free length) are
                             located in the load factor to this, relative */
    double contact_radius;/* radius of every strut for the contact check, as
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

/* How the first state is obtained. */
typedef enum {
    TSG_START_UNLOADED = 0, /* Yin's unloaded prism (needs a prism model) */
    TSG_START_Q = 1,        /* explicit coordinates */
    TSG_START_TOPS = 2      /* explicit tops and bases, by inverse kinematics */
} tsg_start_kind;

/* Opaque problem: owns a model, a start, the number of load steps and the
   options.  Defined in src/core/problem.c. */
typedef struct tsg_problem tsg_problem;

/* Allocates a problem that takes ownership of model (freed with the
   problem).  Defaults: start unloaded, 1 step, tsg_options_default().
   Returns NULL if model is NULL or out of memory (then model is freed). */
tsg_problem *tsg_problem_alloc(tsg_model *model);
void tsg_problem_free(tsg_problem *problem);

tsg_model *tsg_problem_model(tsg_problem *problem);
const tsg_model *tsg_problem_model_const(const tsg_problem *problem);
tsg_options *tsg_problem_options(tsg_problem *problem);
const tsg_options *tsg_problem_options_const(const tsg_problem *problem);
/* Number of load steps N >= 1: step s applies the load factor s / N. */
tsg_status tsg_problem_set_steps(tsg_problem *problem, size_t steps);
size_t tsg_problem_steps(const tsg_problem *problem);
/* Start from Yin's unloaded position. */
void tsg_problem_start_unloaded(tsg_problem *problem);
/* Start from q (length 4n, copied). */
tsg_status tsg_problem_start_q(tsg_problem *problem, const double *q);
/* Start from the tops (3n numbers) and bases (2n numbers, a_j b_j; NULL puts
   every base at the origin), both copied; the angles follow by inverse
   kinematics.  TSG_EDOMAIN if a top is not at the strut's length from its
   base to options.start_length_tol; then *bad_strut (if not NULL) receives
   the first such strut (0-based). */
tsg_status tsg_problem_start_tops(tsg_problem *problem, const double *tops,
                                  const double *bases, size_t *bad_strut);
tsg_start_kind tsg_problem_start_kind(const tsg_problem *problem);
/* Free-form texts: where the problem comes from (thesis section) and what it
   is; copied; NULL clears.  The getters return NULL when unset. */
tsg_status tsg_problem_set_source(tsg_problem *problem, const char *source);
const char *tsg_problem_source(const tsg_problem *problem);
tsg_status tsg_problem_set_description(tsg_problem *problem, const char *description);
const char *tsg_problem_description(const tsg_problem *problem);
/* The units of the problem's numbers (the file's "units"), names for the
   outputs only: nothing is converted, and no answer depends on them.  The
   name is copied; NULL clears; the getter returns NULL when unset. */
typedef enum { TSG_UNIT_LENGTH = 0, TSG_UNIT_FORCE = 1 } tsg_unit;
tsg_status tsg_problem_set_unit(tsg_problem *problem, tsg_unit which, const char *name);
const char *tsg_problem_unit(const tsg_problem *problem, tsg_unit which);

/* Stability of an equilibrium from the eigenvalues of the Hessian of Pi on
   the free coordinates, rigid motions projected out. */
typedef enum {
    TSG_STAB_MINIMUM = 0, /* every eigenvalue positive: stable */
    TSG_STAB_SADDLE = 1,  /* `index` negative eigenvalues, none zero */
    TSG_STAB_MAXIMUM = 2, /* every eigenvalue negative */
    TSG_STAB_SINGULAR = 3,/* some eigenvalue zero to tolerance */
    TSG_STAB_UNKNOWN = 4  /* not computed */
} tsg_stab_class;

const char *tsg_stab_class_name(tsg_stab_class c);

/* One state on the load path, verified.  Arrays are owned by the result. */
typedef struct {
    double load_factor;    /* s / N; 0 for the start state */
    int converged;         /* 1 if the solver met its tolerance and the
                              verification agrees; for the start state (index
                              0), 1 if it is an equilibrium at zero load */
    tsg_status status;     /* TSG_OK, or why the step failed (TSG_OK for the
                              start state, equilibrium or not) */
    int iterations;        /* Newton iterations of this step */
    double *q;             /* 4n coordinates, strut-major [a, b, eps, beta] */
    double *E, *A;         /* 3n bases and 3n tops; NULL (with lv) for a
                              state before the last when the output list
                              leaves out TSG_OUTPUT_STEPS */
    double *lv;            /* 8 n applied loads (TSG_LV of tsg_energy.h) */
    double *tie_length;    /* nties */
    double *tie_tension;   /* nties, k (w - w0) */
    double *plucker;       /* 6 nties: unitized line coordinates [s; r1 x s]
                              of each tie from its first end to its second,
                              about the global origin (eq. 2.22) */
    double *reaction_force;  /* 3n, global frame, at each base */
    double *reaction_moment; /* 3n, global frame, about each base */
    double pi;             /* total potential Pi = V - W */
    double residual_max;   /* largest |f_i| of eqs. 3.43-3.46 over free coords,
                              in units of energy (tsg_residual) */
    double residual_scale; /* fscale of tsg_options.ftol */
    double newton3_max;    /* largest deviation of the strut wrench balances */
    tsg_stab_class stab_class;
    size_t stab_index;     /* number of negative eigenvalues */
    size_t neig;           /* number of eigenvalues (free coords - rigid modes) */
    double *eig;           /* neig eigenvalues of the Hessian in the metric of
                              the motions, rigid motions projected out,
                              ascending, in units of energy (tsg_verify.h;
                              NULL if not computed) */
    double eig_zero;       /* the eigenvalues of magnitude at most this count
                              as zero (tsg_stab_zero); NaN if not computed */
    size_t rigid_modes;    /* planar rigid motions that leave Pi unchanged */
    /* Loss of tensegrity status and the constraints of the minimisers */
    unsigned char *slack;  /* nties: 1 if the tie is at or below its free
                              length (a spring pushing, a cable carrying
                              nothing, or an active tension constraint) */
    size_t nslack;         /* number of slack ties */
    double *tie_multiplier;    /* nties: multiplier of the tie's tension
                                  constraint, the compression the tie would have
                                  to carry at its free length (0 if inactive) */
    double *ground_multiplier; /* n: multiplier of the ground constraint of each
                                  top, the floor's push (0 if inactive) */
    double *slot_force;        /* 2n: force of the slot on each base (x, y) */
    int constrained;       /* 1 if a minimiser enforced constraints or bounds
                              here; residual_max and newton3_max then include
                              the constraint forces (the KKT stationarity) */
    size_t nactive;        /* active constraints and bounds */
    double complementarity;/* largest |multiplier x constraint value| */
    double infeasibility;  /* largest violation of a constraint or bound */
    int polished;          /* 1 if Newton polished the minimiser's result */
    /* Validity as a tensegrity beyond the ties (the thesis' software crashed
       where struts touched): tsg_contact.h, radius options.contact_radius */
    double strut_distance; /* least distance between two strut axes */
    size_t strut_pair[2];  /* which struts (0-based) */
    double tie_distance;   /* least distance between a tie and a strut it does
                              not end on */
    size_t tie_strut[2];   /* which tie and strut (0-based) */
    int touching;          /* two struts closer than two radii, or a tie
                              closer than a radius to a strut's axis */
    double min_height;     /* lowest top (A_z); below 0 the strut is through
                              the floor */
    unsigned computed;     /* TSG_OUTPUT_* bits of what this state holds
                              (TSG_OUTPUT_STEPS never set); fields not computed
                              are NaN (numbers), zero (arrays, counts) or
                              TSG_STAB_UNKNOWN */
} tsg_step;

/* Opaque result of a solve; defined in src/core/result.c.  A result owns a copy
   of its problem's model (tsg_model_copy), so it outlives the problem: it
   may be written (tsg_io.h) after tsg_problem_free(), and changes to the
   problem's model after the solve do not reach it. */
typedef struct tsg_result tsg_result;
void tsg_result_free(tsg_result *result); /* accepts NULL */

/* Overall status: TSG_OK when every step converged, TSG_ENOCONV when the
   path stopped at a step that did not (that step is the last one stored, with
   what it reached). */
tsg_status tsg_result_status(const tsg_result *result);
/* Message for the overall status (static or owned by the result). */
const char *tsg_result_message(const tsg_result *result);
/* Number of states: the start (index 0) and one per attempted step. */
size_t tsg_result_nsteps(const tsg_result *result);
/* The number N of load steps the path was to take (the problem's steps):
   tsg_result_nsteps() is N + 1 when every step was attempted. */
size_t tsg_result_load_steps(const tsg_result *result);
/* State i; NULL if i >= tsg_result_nsteps() or (a result of
   tsg_solve_stream) the state was released. */
const tsg_step *tsg_result_step(const tsg_result *result, size_t i);
/* 1 for a result of tsg_solve_stream(), which holds only the start, the
   last two states and the first state with a slack tie. */
int tsg_result_streamed(const tsg_result *result);
/* The result's own copy of the problem's model. */
const tsg_model *tsg_result_model(const tsg_result *result);
tsg_method tsg_result_method(const tsg_result *result);
/* Rigid motions found (bit 0: x translation, bit 1: y, bit 2: rotation about z)
   and the coordinates held to fix that gauge (4j + TSG_Q_*), ngauge of them:
   tsg_result_gauge(result, i) for i < ngauge, SIZE_MAX for any other i. */
unsigned tsg_result_rigid_mask(const tsg_result *result);
size_t tsg_result_ngauge(const tsg_result *result);
size_t tsg_result_gauge(const tsg_result *result, size_t i);
/* What the states leave behind, kept even when they are released: the
   first state with a slack tie (tsg_result_nsteps() if none), the Newton
   iterations of every state, and each change of the stability class
   between two consecutive states whose classes are known (k <
   tsg_result_nchanges(); NULL otherwise). */
size_t tsg_result_first_slack(const tsg_result *result);
long tsg_result_iterations(const tsg_result *result);
typedef struct {
    size_t state;               /* the state with the new class */
    tsg_stab_class from_class;  /* that of the state before it */
    size_t from_index;
    double from_load_factor;
    tsg_stab_class to_class;
    size_t to_index;
    double to_load_factor;
    int constrained;            /* 1 if either state is a constrained minimum
                                   (its class that of the constrained problem) */
} tsg_stab_change;
size_t tsg_result_nchanges(const tsg_result *result);
const tsg_stab_change *tsg_result_change(const tsg_result *result, size_t k);
/* In-process wall time (seconds) spent solving (start state and load steps)
   and verifying the stored states; either pointer may be NULL. */
void tsg_result_timing(const tsg_result *result, double *solve_seconds,
                       double *verify_seconds);
/* For a minimiser's path: the equilibrium that Newton reaches along the same
   load path, for comparison (MODEL.md erratum 8: the thesis sometimes reports
   saddles, which minimisers do not find).  Returns 0 if there is none (the
   method was Newton, or the comparison was not made); otherwise fills the
   fields: whether Newton converged, its final state's class and index, and
   the largest coordinate difference between the two final states. */
typedef struct {
    int converged;
    tsg_stab_class stab_class;
    size_t stab_index;
    double max_difference; /* largest difference of a base or top coordinate
                              between the two final states (length units);
                              NaN if Newton stopped before the last step */
    double load_factor;    /* the last load factor Newton reached */
} tsg_newton_comparison;
int tsg_result_newton_comparison(const tsg_result *result, tsg_newton_comparison *out);

/* Where the structure first loses its tensegrity status: a tie reaches its
   free length.  Found at the first state with a tie slack that was taut in
   the state before, and located between the two load factors along Newton's
   unconstrained path from the state before (followed in sub-steps, then
   regula falsi, to options.event_tol).  Returns 0 if no tie went slack. */
typedef struct {
    size_t step;        /* the first state with the newly slack tie */
    size_t tie;         /* the tie that reaches its free length first (0-based) */
    double load_factor; /* where it does, located */
    int located;        /* 0 if the location failed (load_factor is then the
                           step's own) */
} tsg_slack_event;
int tsg_result_slack_event(const tsg_result *result, tsg_slack_event *out);

/* Yin's R_B, R_T, L, H of the unloaded prism (eqs. 3.16-3.22); returns 0 if
   the start was not the unloaded prism. */
int tsg_result_yin(const tsg_result *result, double out[4]);

/* Solves the problem along its load path.  On TSG_OK or TSG_ENOCONV *out owns
   a new result (free with tsg_result_free()); on any other status *out is
   NULL and message (if not NULL, msglen > 0) receives an explanation.  A
   model with follower loads (tsg_model_nfollower) is refused with
   TSG_EINVAL: they have no potential (tsg_path follows them).
   Threads: tsg_solve may be called from several threads at once, on the
   same problem (it is only read) or on different ones, each call with its
   own result; every method gives the result it gives alone, bit for bit.
   The Ipopt sessions of all the threads run one at a time (a lock inside
   the library: Ipopt 3.11 with Debian's sequential MUMPS keeps global
   state, and concurrent solves corrupt the heap), so Ipopt solves do not
   run in parallel; Newton, the NLopt methods and the verification do. */
tsg_status tsg_solve(const tsg_problem *problem, tsg_result **out, char *message,
                     size_t msglen);

/* Called by tsg_solve_stream() with each state i (0: the start) as soon as
   it is stored and verified, in order; tsg_result_step(result, i) is
   complete then, and the states before i - 1 may already be released.
   Anything but TSG_OK stops the solve, and tsg_solve_stream returns it. */
typedef tsg_status (*tsg_state_callback)(const tsg_result *result, size_t i, void *user);

/* tsg_solve() in constant memory, for long load paths: the same states, in
   the same order, handed to on_state (may be NULL) as they come; the
   result then holds only the start, the last two states and the first
   state with a slack tie (tsg_result_streamed), and everything tsg_result_*
   says about the whole path.  Write each state from on_state with tsg_write_state()
   (tsg_io.h), then the head and the tail from the result.  Statuses as for
   tsg_solve(), or the status on_state stopped it with (*out is then NULL). */
tsg_status tsg_solve_stream(const tsg_problem *problem, tsg_state_callback on_state,
                            void *user, tsg_result **out, char *message, size_t msglen);

/* Yin's unloaded prism (eqs. 3.11-3.25, MODEL.md with errata 1-2), the
   prestressed one, every tie in tension: eqs. 3.16-3.18 reduce to one
   decreasing function of the lateral ties' tension per length, whose root
   is bracketed and found to the last bit (src/physics/yin.c); then q (length 4n)
   from eqs. 3.20-3.25.  yin (may be NULL) receives R_B, R_T, L, H.
   TSG_EDOMAIN if no such state exists (shown, not guessed: the function
   does not change sign on the interval where every tie is taut and the
   tops are above the floor), TSG_ENOCONV if the bracket did not close in
   options->yin_max_iter iterations or eqs. 3.16-3.18 hold only to more than
   options->yin_tol relative, TSG_EINVAL for a prism of fewer than 3
   struts. */
tsg_status tsg_yin(const tsg_prism *prism, const tsg_options *options, double *q,
                   double yin[4]);
/* The same, with the reason of a failure in msg (msglen bytes; may be
   NULL): which condition fails, with its numbers. */
tsg_status tsg_yin_explain(const tsg_prism *prism, const tsg_options *options, double *q,
                           double yin[4], char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_SOLVE_H */
