/* SPDX-License-Identifier: MIT */
/* Load paths as a first-class analysis: pseudo-arclength continuation in the
   load factor with adaptive steps, and the events where a structure stops
   being a tensegrity or changes its stability, each located and explained. */
#ifndef TSG_PATH_H
#define TSG_PATH_H

#include <stdio.h>
#include "tsg_solve.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the path does after a fold (a limit point, where the load factor
   turns back). */
typedef enum {
    TSG_AFTER_FOLD_JUMP = 0,  /* continue from the stable state the structure
                                 snaps to (default) */
    TSG_AFTER_FOLD_FOLLOW = 1 /* follow the branch past the fold (unstable, the
                                 load factor decreasing) */
} tsg_after_fold;

/* Options of a path; tsg_path_options_default() fills every field. */
typedef struct {
    double lambda_end;    /* the load factor where the path ends (default 1;
                            more than 1 extends the problem's load) */
    double h_start;       /* first arclength step (scaled units: load factor,
                            angles in rad, base coordinates in longest struts) */
    double h_min, h_max;  /* step limits; a step below h_min ends the path */
    double grow;          /* step growth after an easy step (> 1) */
    int easy_iter;        /* a corrector taking at most this many iterations is easy */
    int max_corrector;    /* corrector iterations before the step is halved */
    double max_change;    /* largest change of an angle (rad) or base coordinate
                            (longest struts) in one step before it is halved */
    size_t max_points;    /* largest number of points on the path */
    double event_tol;     /* events located in the load factor to this,
                            relative; 0 (the default): the problem's
                            solver.event_tol, the one tolerance of events */
    double nudge;         /* snap-through: the fold state is nudged this far
                            along the critical eigenvector (unit in the
                            metric of the motions, over the longest strut) */
    double snap_overload; /* snap-through on a structure of nodes and
                            members: the minimiser runs at the fold's load
                            factor times 1 + snap_overload, past the fold,
                            where no equilibrium lies near the fold's state
                            (at the fold's load Pi is flat to third order
                            there, and a minimiser stops in that flat
                            valley); Newton then brings its state back to
                            the fold's load */
    int branch_new;       /* at a bifurcation, switch to the crossing branch */
    tsg_after_fold after_fold;
    int snap_max_iter; /* iterations of the snap-through minimisation */
    /* large structures (docs/path.md, "Large structures"): from this many
       struts on (conservative loads), the Hessian is sparse, the bordered
       systems are solved by block elimination on its LDL^T with iterative
       refinement, and the stability index comes from the LDL^T's inertia;
       below it, dense matrices (default 20: the measured crossover) */
    int sparse_min_struts;
    int refine_max;   /* the refinement steps of one sparse bordered solve */
    int inverse_iter; /* the inverse iterations of the sparse path's
                         eigenvalue nearest zero (eigen-events) */
    /* stopping early: before each step the path calls stop(stop_user)
       (stop NULL: never), and a non-zero return ends it there with the
       points so far (tsg_path_interrupted); the function may read a flag
       that a signal handler sets */
    int (*stop)(void *stop_user);
    void *stop_user;
    /* progress: after each accepted point the path calls
       progress(load_factor, npoints, progress_user) (NULL: never), from the
       calling thread; for a progress line with an estimate of the time
       left (the CLI's) */
    void (*progress)(double load_factor, size_t npoints, void *progress_user);
    void *progress_user;
} tsg_path_options;

void tsg_path_options_default(tsg_path_options *options);
/* TSG_OK if every field lies in its range (lambda_end, h_start, h_min,
   h_max, max_change, nudge and snap_overload > 0 with h_min <= h_max; grow
   > 1; event_tol in [0, 1); easy_iter >= 0; max_corrector, max_points,
   snap_max_iter, sparse_min_struts, refine_max, inverse_iter >= 1;
   branch_new 0 or 1; a known after_fold); else TSG_EINVAL, and message
   (may be NULL) names the field, its range and its value. */
tsg_status tsg_path_options_check(const tsg_path_options *options, char *message, size_t msglen);
/* For callers that do not see this struct's layout (a language binding):
   its size in bytes, and the field called `name` (as above: "lambda_end",
   "h_start", "h_max", "branch_new", "after_fold", ...; not max_points, stop
   and stop_user) set to value, checked against its range as
   tsg_path_options_check does.  TSG_EINVAL for an unknown name, a
   fraction for an integer field or a value out of range, with *options
   unchanged and message saying which. */
size_t tsg_path_options_size(void);
tsg_status tsg_path_options_set(tsg_path_options *options, const char *name, double value,
                                char *message, size_t msglen);

/* Kinds of event. */
typedef enum {
    TSG_EVENT_SLACK = 0,          /* a tie reaches its free length */
    TSG_EVENT_GROUND = 1,         /* a top reaches the floor */
    TSG_EVENT_FOLD = 2,           /* an eigenvalue crosses zero where the load
                                  factor turns back: a limit point (follower
                                  loads: the load factor turns back) */
    TSG_EVENT_BIFURCATION = 3,    /* an eigenvalue crosses zero with the load factor
                                  going on: a branch crossing (follower loads:
                                  det of the tangent stiffness changes sign) */
    TSG_EVENT_NO_CONVERGENCE = 4, /* the step fell below h_min: the path ends */
    TSG_EVENT_STRUT_CONTACT = 5,  /* two struts touch: their axes come within
                                     two strut radii (tsg_contact.h; radius
                                     options.contact_radius times the longest
                                     strut) */
    TSG_EVENT_TIE_CONTACT = 6,    /* a tie touches a strut it does not end on:
                                     within one strut radius of its axis */
    TSG_EVENT_LIFTOFF = 7         /* solver.ground: a top the floor held
                                     leaves it (the floor's push reaches
                                     zero) */
} tsg_event_kind;

const char *tsg_event_kind_name(tsg_event_kind kind);

/* One located event.  Arrays are owned by the path result.  Events are
   listed in path order: by arclength. */
typedef struct {
    tsg_event_kind kind;
    double load_factor;         /* where it happens, located to event_tol */
    size_t point;               /* the path point after which it happens */
    double arclength;           /* where along the path (scaled units, as the
                             points' arclength) */
    size_t branch;              /* the piece of the path it lies on: 0 from the
                             start, one more past each fold (whether the path
                             snaps from it or follows it) and at each switch
                             to a crossing branch */
    double branch_from;         /* the load factor of the fold or bifurcation where
                             that piece began (NaN on piece 0) */
    tsg_stab_class state_class; /* the stability of the state at the event
                             (the Hessian on the moved coordinates; UNKNOWN
                             with follower loads) */
    size_t state_index;         /* its number of negative eigenvalues */
    size_t which;               /* 0-based: the tie (SLACK), the strut (GROUND),
                             the first strut (STRUT_CONTACT) or the tie
                             (TIE_CONTACT) */
    size_t other;               /* 0-based: the second strut (STRUT_CONTACT) or the
                             strut the tie touches (TIE_CONTACT); 0 otherwise */
    double threshold;           /* CONTACT: the distance at which they touch (two
                             radii for struts, one for a tie); value is the
                             axes' distance minus it */
    double *q;                  /* 4n: the state at the event */
    double value;               /* the event function there (extension, height or
                             eigenvalue): zero to tolerance */
    int located;                /* 1 if located to event_tol; 0 if the location
                             failed and the state is the point after it */
    /* FOLD and BIFURCATION */
    double *eigvec;                      /* 4n: the critical eigenvector, on the free
                             coordinates with the rigid motions projected out
                             (unit in the metric of the motions of bases and
                             tops over the longest strut; zero on fixed
                             coordinates); follower loads: a null vector of
                             the Jacobian on the moved coordinates */
    double hv_residual;                  /* |H v| / |H| at the event: H v = 0 to this
                             (follower loads: |J v| / |J|) */
    int det_sign_before, det_sign_after; /* sign of det H on either side
                                            (follower loads: of det(-J)) */
    size_t index_before, index_after;    /* negative eigenvalues on either side */
    double load_alignment;               /* |dg/dlambda . v| / |dg/dlambda|: 0 at a symmetric
                              bifurcation, not at a fold */
    /* FOLD: the snap-through */
    int snap;           /* 1 if a stable state was found */
    double *snap_q;     /* 4n: the stable state it jumps to, same load */
    double snap_pi, pi; /* Pi there and at the fold */
    tsg_stab_class snap_class;
    double snap_max_jump; /* largest coordinate change of the jump */
    int snap_valid;       /* 1 if that state is physically valid: no top
                             below the floor, no two struts touching (and no
                             tie through a strut) for the contact radius */
    double snap_min_z;    /* its lowest top (below 0: through the floor) */
    int snap_touching;    /* struts touch, or a tie passes through one, there */
    int snap_turns;       /* no stable state: the descent brought back the
                             fold's shape after struts turned through full
                             turns, Pi lower by snap_turn_pi (loads, such as
                             generalized moments, that work over each turn:
                             the struts turn on without end) */
    double snap_turn_pi;  /* Pi of that state less the fold's */
    double *top_up;       /* n, or NULL: with solver.ground, the floor's
                             upward push on each top it holds at the event
                             (0 for the others); NULL when it holds none */
} tsg_event;

/* One point of the path, verified like the states of tsg_solve: the
   residual on every free coordinate, those of the gauge included. */
typedef struct {
    double load_factor;
    double *q;                           /* 4n */
    double pi;                           /* NaN for a non-conservative path (no potential) */
    double residual_max, residual_scale; /* over every free coordinate */
    double min_eig;                      /* smallest eigenvalue of the Hessian of Pi on the
                             free coordinates with the rigid motions projected
                             out, in the metric of the motions of bases and
                             tops over the longest strut squared (free of the
                             gauge and of the unit of length); NaN for a
                             non-conservative path */
    size_t index;                        /* its number of negative eigenvalues (0 for a
                             non-conservative path: not defined) */
    int det_sign;                        /* sign of det H (conservative) or of det(-df/dq),
                             the tangent stiffness (follower loads) */
    int corrector_iter;
    double h;         /* the arclength step that reached it */
    double arclength; /* the distance along the path from the start
                             (scaled units): the sum of the steps; a jump (a
                             snap-through, a switch of branch) adds nothing */
    size_t branch;    /* the piece of the path (tsg_event.branch) */
    double *top_up;   /* n, or NULL: with solver.ground, the floor's
                             upward push on each top it holds (0 for the
                             others), part of the verified balance; NULL
                             when the floor holds none */
} tsg_path_point;

typedef struct tsg_path_result tsg_path_result;
void tsg_path_result_free(tsg_path_result *result);

size_t tsg_path_npoints(const tsg_path_result *result);
const tsg_path_point *tsg_path_point_at(const tsg_path_result *result, size_t i);
size_t tsg_path_nevents(const tsg_path_result *result);
const tsg_event *tsg_path_event(const tsg_path_result *result, size_t i);
const tsg_model *tsg_path_model(const tsg_path_result *result);
/* TSG_OK if the path reached lambda_end, TSG_ENOCONV if it ended early (the
   message says why and where). */
tsg_status tsg_path_status(const tsg_path_result *result);
const char *tsg_path_message(const tsg_path_result *result);
/* 1 if options.stop ended the path (its status is then TSG_ENOCONV and
   every point and event up to there is kept), 0 otherwise. */
int tsg_path_interrupted(const tsg_path_result *result);
/* 1 if every load has a potential (Pi is defined and its Hessian's
   eigenvalues classify stability); 0 if the problem has follower loads
   (tsg_model_nfollower() > 0): then the path was solved by Newton on the
   residuals with their non-symmetric Jacobian, points and events carry no
   Pi (NaN), no eigenvalues (NaN) and no index, det_sign is that of the
   tangent stiffness -df/dq; folds are found where the load factor turns
   back (the tangent's load component crosses zero), with no snap-through,
   and bifurcations where det of the tangent stiffness changes sign with the
   load going on (docs/path.md). */
int tsg_path_conservative(const tsg_path_result *result);

/* 1 if the start turns freely about z at zero load but its load takes that
   freedom away (horizontal forces or moments on free bases): every turn of
   the unloaded start is then an equilibrium, and the path leaves from the
   one where the load's moment about z vanishes -- the start itself if it
   does there, else the turn of largest work of the load -- in a first step
   in the load alone; *theta (may be NULL) receives the turn (rad, about the
   z axis through the origin; 0 if the start was kept).  0 otherwise. */
int tsg_path_start_turn(const tsg_path_result *result, double *theta);

/* Follows the problem's load from its start (the problem's steps are not
   used: the path chooses its own steps).  Newton's method is the corrector
   whatever the problem's method.  On TSG_OK or TSG_ENOCONV *out owns the
   result, which keeps its own copy of the problem's model (tsg_model_copy:
   it outlives the problem); on other statuses *out is NULL (also when
   problem or options is NULL; out must not be) and message explains. */
tsg_status tsg_path(const tsg_problem *problem, const tsg_path_options *options,
                    tsg_path_result **out, char *message, size_t msglen);

/* The path as JSON (docs/path.md): {"status", "message", "events": [...],
   "points": [...]} with per point the load factor, Pi, the smallest
   eigenvalue, the heights of the tops, the tie lengths and tensions. */
tsg_status tsg_write_path_json(FILE *out, const tsg_problem *problem,
                               const tsg_path_result *result);
/* CSV: one row per point (load factor, Pi, smallest eigenvalue, index, the
   tops' heights, the tie lengths, the tie tensions). */
tsg_status tsg_write_path_csv(FILE *out, const tsg_path_result *result);
/* CSV: one row per event. */
tsg_status tsg_write_path_events_csv(FILE *out, const tsg_path_result *result);
/* A readable summary: the events, then a table of the points. */
tsg_status tsg_write_path_report(FILE *out, const tsg_problem *problem,
                                 const tsg_path_result *result);

#ifdef __cplusplus
}
#endif

#endif /* TSG_PATH_H */
