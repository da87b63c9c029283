/* SPDX-License-Identifier: MIT */
/* Results of a solve along the load path: the verified states, what the
   path leaves behind (slack ties, stability changes, iterations, timing),
   the slack event and the comparison with Newton. */
#ifndef TSG_RESULT_H
#define TSG_RESULT_H

#include <stddef.h>
#include "tsg_model.h"
#include "tsg_options.h"
#include "tsg_stability.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One state on the load path, verified.  Arrays are owned by the result. */
typedef struct {
    double load_factor;      /* s / N; 0 for the start state */
    int converged;           /* 1 if the solver met its tolerance and the
                              verification agrees; for the start state (index
                              0), 1 if it is an equilibrium at zero load */
    tsg_status status;       /* TSG_OK, or why the step failed (TSG_OK for the
                              start state, equilibrium or not) */
    int iterations;          /* Newton iterations of this step */
    double *q;               /* 4n coordinates, strut-major [a, b, eps, beta]
                              (a general model: tsg_model_nq, by body) */
    double *E, *A;           /* 3n bases and 3n tops (a general model: each
                              strut's first and second node); NULL (with lv) for a
                              state before the last when the output list
                              leaves out TSG_OUTPUT_STEPS */
    double *lv;              /* 8 n applied loads (TSG_LV of tsg_energy.h; a
                              general model: 8 per body) */
    double *tie_length;      /* nties */
    double *tie_tension;     /* nties, k (w - w0) */
    double *plucker;         /* 6 nties: unitized line coordinates [s; r1 x s]
                              of each tie from its first end to its second,
                              about the global origin (eq. 2.22) */
    double *reaction_force;  /* 3n, global frame, at each base (thesis models;
                                zero for a general model: node_reaction) */
    double *reaction_moment; /* 3n, global frame, about each base (likewise) */
    double pi;               /* total potential Pi = V - W */
    double residual_max;     /* largest |f_i| of eqs. 3.43-3.46 over free coords,
                              in units of energy (tsg_residual) */
    double residual_scale;   /* fscale of tsg_options.ftol */
    double newton3_max;      /* largest deviation of the strut wrench balances */
    tsg_stab_class stab_class;
    size_t stab_index;  /* number of negative eigenvalues */
    size_t neig;        /* number of eigenvalues (free coords - rigid modes) */
    double *eig;        /* neig eigenvalues of the Hessian in the metric of
                              the motions, rigid motions projected out,
                              ascending, in units of energy (tsg_verify.h;
                              NULL if not computed) */
    double eig_zero;    /* the eigenvalues of magnitude at most this count
                              as zero (tsg_stab_zero); NaN if not computed */
    size_t rigid_modes; /* planar rigid motions that leave Pi unchanged
                              (a general model: its gauge modes in 3D) */
    double line_index;  /* the tie-line stability index at q: sigma_min of
                              tsg_tie_line_index (tsg_inverse.h), the least
                              singular value of the ties' elongations over the
                              longest strut per unit motion (0: the ties have a
                              first-order mechanism); computed with the
                              stability class on thesis models by the dense
                              path, NaN otherwise (docs/statics.md) */
    /* Loss of tensegrity status and the constraints of the minimisers */
    unsigned char *slack;      /* nties: 1 if the tie is at or below its free
                              length (a spring pushing, a cable carrying
                              nothing, or an active tension constraint) */
    size_t nslack;             /* number of slack ties */
    double *tie_multiplier;    /* nties: multiplier of the tie's tension
                                  constraint, the compression the tie would have
                                  to carry at its free length (0 if inactive) */
    double *ground_multiplier; /* n: multiplier of the ground constraint of each
                                  top, the floor's push (0 if inactive) */
    double *slot_force;        /* 2n: force of the slot on each base (x, y) */
    int constrained;           /* 1 if a minimiser enforced constraints or bounds
                              here; residual_max and newton3_max then include
                              the constraint forces (the KKT stationarity) */
    size_t nactive;            /* active constraints and bounds */
    double complementarity;    /* largest |multiplier x constraint value| */
    double infeasibility;      /* largest violation of a constraint or bound */
    int polished;              /* 1 if Newton polished the minimiser's result */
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
    int snap_through;      /* 1 if the branch of the state before ends within
                              this load step (a fold): the structure snapped
                              through to this state (tsg_result_snap) */
    /* Structures of nodes and members (tsg_model_is_general); the
       verification of tsg_verify_nodes (docs/solver.md "Verification of a
       structure of nodes") */
    double *nodes;           /* 3 nnodes: each node's position [x, y, z], in
                              input order (a node shared by struts where its
                              owner puts it).  Thesis models too: E_j at node
                              2j, A_j at 2j + 1 (6n numbers).  NULL with E, A
                              and lv for a thin state (TSG_OUTPUT_STEPS) */
    double *strut_force;     /* nstruts + nbars: each rigid strut's axial
                              force, compression positive, from the nodal
                              balance (least squares), then each elastic
                              strut's (tsg_model_bar_force); NULL for a
                              thesis model */
    double *node_reaction;   /* 3 nnodes: the force each node's support
                              exerts on it, global frame, 0 on unsupported
                              components; NULL for a thesis model (its
                              reactions are reaction_force, reaction_moment) */
    double *multiplier;      /* tsg_model_neq: the least-squares multipliers
                              of the equality constraints (L = Pi - mu . h;
                              for a shared node, the force the owner exerts
                              on the strut's end); NULL when there are none */
    double nodal_imbalance;  /* largest component of the nodal balance left
                                (a force); NaN for a thesis model */
    double reaction_balance; /* |loads + reactions|: net force, or net
                                moment over the longest strut; NaN for a
                                thesis model */
    double constraint_max;   /* largest |h_i| (a length); NaN for a thesis
                                model */
    unsigned computed;       /* TSG_OUTPUT_* bits of what this state holds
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
/* Rigid motions found (bit 0: x translation, bit 1: y, bit 2: rotation about z;
   0 for a general model, whose modes are tsg_result_gauge_modes) and the
   coordinates held to fix that gauge (4j + TSG_Q_*; a general model: indices
   into its q, up to 6), ngauge of them: tsg_result_gauge(result, i) for
   i < ngauge, SIZE_MAX for any other i. */
unsigned tsg_result_rigid_mask(const tsg_result *result);
size_t tsg_result_ngauge(const tsg_result *result);
size_t tsg_result_gauge(const tsg_result *result, size_t i);
/* A general model's gauge modes (tsg_rigid_info of tsg_verify.h) at the
   last load step: their number, and (either may be NULL) their basis as
   rows of 6 (t, w; a point x moves by lmax t + w x (x - centre)) into
   modes and the centre into centre.  0 for a thesis model. */
size_t tsg_result_gauge_modes(const tsg_result *result, double modes[36], double centre[3]);
/* What the states leave behind, kept even when they are released: the
   first state with a slack tie (tsg_result_nsteps() if none), the Newton
   iterations of every state, and each change of the stability class
   between two consecutive states whose classes are known (k <
   tsg_result_nchanges(); NULL otherwise). */
size_t tsg_result_first_slack(const tsg_result *result);
long tsg_result_iterations(const tsg_result *result);
typedef struct {
    size_t state;              /* the state with the new class */
    tsg_stab_class from_class; /* that of the state before it */
    size_t from_index;
    double from_load_factor;
    tsg_stab_class to_class;
    size_t to_index;
    double to_load_factor;
    int constrained; /* 1 if either state is a constrained minimum
                                   (its class that of the constrained problem) */
} tsg_stab_change;
size_t tsg_result_nchanges(const tsg_result *result);
const tsg_stab_change *tsg_result_change(const tsg_result *result, size_t k);
/* In-process wall time (seconds) spent solving (start state and load steps)
   and verifying the stored states; either pointer may be NULL. */
void tsg_result_timing(const tsg_result *result, double *solve_seconds, double *verify_seconds);
/* For a minimiser's path: the equilibrium that Newton reaches along the same
   load path, for comparison (docs/model.md erratum 8: the thesis sometimes reports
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

/* Where the structure loses its branch: a load step whose state is not on
   the branch of the equilibrium before it (it moved much further than the
   secant through the last two equilibria expected, or its stability class
   changed), and that branch, followed from the equilibrium before by
   Newton in sub-steps down to options.snap_min_step of the load step,
   ends between two load factors (a fold): the structure snaps through to
   another equilibrium, the one stored at the step (docs/solver.md
   "Snap-through").  Beside slack ties and contact, one of the ways a
   tensegrity loses its status.  k < tsg_result_nsnaps(); NULL otherwise. */
typedef struct {
    size_t step;             /* the state after the snap (the step's own) */
    double from_load_factor; /* the load step: the state before */
    double to_load_factor;   /* and this state's */
    double lo, hi;           /* the branch ends between these: the last
                                sub-step that converged on it and the next,
                                which did not (the fold lies between) */
    double jump;             /* the largest move of a node (a thesis model: a
                                base or top) from the branch's last state at
                                lo to the state stored (length units) */
    double pi_before;        /* Pi of the branch's last state, at lo */
    double pi_after;         /* Pi of the state stored, at to_load_factor */
    tsg_stab_class to_class; /* that state's class and index */
    size_t to_index;
} tsg_snap_event;
size_t tsg_result_nsnaps(const tsg_result *result);
const tsg_snap_event *tsg_result_snap(const tsg_result *result, size_t k);

/* Yin's R_B, R_T, L, H of the unloaded prism (eqs. 3.16-3.22); returns 0 if
   the start was not the unloaded prism. */
int tsg_result_yin(const tsg_result *result, double out[4]);

/* Called by tsg_solve_stream() with each state i (0: the start) as soon as
   it is stored and verified, in order; tsg_result_step(result, i) is
   complete then, and the states before i - 1 may already be released.
   Anything but TSG_OK stops the solve, and tsg_solve_stream returns it. */
typedef tsg_status (*tsg_state_callback)(const tsg_result *result, size_t i, void *user);

#ifdef __cplusplus
}
#endif

#endif /* TSG_RESULT_H */
