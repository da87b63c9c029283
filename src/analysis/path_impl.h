/* SPDX-License-Identifier: MIT */
/* Private: what the parts of tsg_path share -- the result, the event
   functions, the continuation's workspace (pw) and the run of the driver
   (path_run), and the functions each part gives the others.  The driver's
   phases are in src/analysis/path.c; the corrector, tangent and spectrum in
   path_corrector.c; the events in path_events.c; the snap-through and the
   branch switch in path_fold.c; the floor as a constraint in
   path_floor.c. */
#ifndef TSG_PATH_IMPL_H
#define TSG_PATH_IMPL_H

#include <stddef.h>

#include "linalg/dense.h"
#include "physics/energy_sparse.h"
#include "tsg_model.h"
#include "tsg_path.h"
#include "tsg_problem.h"
#include "tsg_verify.h"

struct tsg_path_result {
    tsg_model *model; /* a copy of the problem's, owned */
    int follower;     /* follower loads: not conservative */
    int interrupted;  /* options.stop ended it */
    tsg_status status;
    char message[512];
    tsg_path_point *pts;
    size_t np, capp;
    tsg_event *ev;
    size_t ne, cape;
    size_t branch;      /* the current piece of the path (tsg_event.branch) */
    int start_turns;    /* the start is free to turn at zero load, not under it */
    double start_turn;  /* the turn given to it (rad) */
    double branch_from; /* where it began */
};

/* Event functions: a tie's extension, a top's height, an eigenvalue, the
   distance of two struts or of a tie and a strut minus its threshold, and
   (with follower loads, which have no Hessian of a potential) the load
   component of the unit tangent, zero where the load factor turns back,
   and the determinant of the tangent stiffness over the product of its
   rows' norms (Hadamard: between -1 and 1), zero where it is singular. */
typedef enum {
    EF_SLACK,
    EF_GROUND,
    EF_EIG,
    EF_STRUTS,
    EF_TIE,
    EF_TURN,
    EF_DET,
    EF_LIFT,
    EF_CHART
} ef_kind;

/* An event function that reaches its bound between two accepted points. */
typedef struct {
    double s, fa, fb; /* arclength estimate; the values at the two ends */
    ef_kind kind;
    size_t which;
    size_t span;   /* EF_EIG: the mean of eigenvalues which..which+span-1 */
    int ok;        /* located to event_tol */
    double sl, ll; /* where: its arclength from the step's start, load factor */
    double *q;     /* the state there (nq, in the step's buffer) */
} event_pick;

/* The continuation's workspace, allocated once per path (tsg_path_pw_alloc), in
   parts: the coordinates, the rigid motions, the load, the corrector, the
   tangents, the spectrum and the events. */
typedef struct {
    size_t *act;     /* na active (free, not gauge) coordinates */
    double *sc;      /* na scales: 1 for angles, the longest strut for bases */
    size_t *fr;      /* nf free coordinates: the active ones and the gauge,
                      whose residuals are verified too */
    double *scf;     /* nf scales of the free coordinates (as sc) */
    size_t *b0, *b1; /* nf: the first and one past the last free coordinate
                        of each one's strut (the metric's blocks) */
} pw_vars;

typedef struct {
    unsigned rigid;      /* the rigid motions of the load (tsg_rigid_modes) */
    size_t gauge[3], ng; /* the coordinates held to fix them */
    double *T;           /* 3 nq: the rigid tangents (tsg_rigid_gauge's workspace) */
    double *Tq, *Rq;     /* 3 nf each: the scaled tangents' QR, and R */
    double *qrtau;       /* ng */
} pw_rigid;

typedef struct {
    double *lv1; /* the load at factor 1 */
    double *lv, *zero;
    double *qref; /* the start: where loads that turn in steps are held */
    int follower; /* follower loads: no potential, non-symmetric Jacobian */
    double *K;    /* nq^2: the follower's load stiffness */
} pw_load;

typedef struct {
    double *g, *g0, *g1, *H;
    double *J, *rhs, *dy;  /* (na + 1)^2, na + 1, na + 1 */
    size_t *perm;          /* na + 1: the LU of the bordered matrix */
    size_t *perma;         /* na: LU of the Jacobian on the moved coordinates */
    double *qs, *qt, *qt2; /* state scratch (nq) */
    double *qs2;           /* the corrector's state before a step */
} pw_corr;

typedef struct {
    double *tau, *tau1, *taus; /* tangents (na + 1), scaled */
    double *tturn;             /* na + 1: the tangent at a trial point of a fold */
} pw_tan;

typedef struct {
    double *Ha, *evec, *eval; /* na^2, na^2, na */
    double *Hs;               /* nf^2: the Hessian on the free coordinates in the
                      metric's coordinates (tsg_path_spectrum()) */
    double *Li;               /* nf^2: L^-1, L the Cholesky factor of that metric */
    double *Zq;               /* nf^2: Q of the QR of the scaled rigid tangents; its last
                      na columns Z span their orthogonal complement */
    double *Mz;               /* nf na: Hs Z */
    double *vec;              /* nf na: the eigenvectors of tsg_path_spectrum(), S Z y (physical
                      units, orthogonal to the rigid motions in the scaled
                      metric) */
    tsg_eigen_ws *ew;         /* of order na */
} pw_spec;

typedef struct {
    double *tl;                /* 2 (nties + 1): tie lengths at two states */
    double *shp;               /* 12 n: the bases and tops of two states (shape_distance) */
    double *qlo, *tlo, *tau1s; /* locate: the bracket's near end, its tangent */
    double *pe, *pa;           /* bases and tops (3n each), for the contact events */
    double *cv;                /* 3 (n^2 + nties n): the contact functions at the path
                        point, at the new point, at a trial of locate() */
    int cv_fresh;              /* the first block is that of the current path point */
    event_pick *cand;          /* candidate events of one step */
    double *qnew, lnew;        /* the state the path goes on from after a jump */
    double radius;             /* strut radius: contact_radius times the longest strut */
    int start_turns;           /* the structure turns freely at zero load, not under it */
    int retries;               /* times the current step was halved to locate an event */
} pw_events;

/* The floor as a constraint (solver.ground): a top that reaches it with its
   strut turned about the joint's first axis (cos eps = 0) is held there by
   holding eps at +-pi/2, which lays the strut on the floor and leaves it
   free to turn in it (beta) and to slide (a, b); the path then follows the
   model `held`, the problem's with those eps fixed, and the floor's push
   on each held top is what balances its eps equation.  It outlives the
   workspaces, which are made again when a top lands or lifts off. */
typedef struct {
    const tsg_model *orig; /* the problem's model */
    tsg_model *held;       /* orig with the eps of the held struts fixed;
                              NULL when none is held */
    unsigned char *on;     /* n: the strut's top is held on the floor */
    size_t non;            /* how many are */
    double *up;            /* n: the floor's push on each held top (0 else) */
    double *f0, *f1;       /* nq: residual scratch */
} pw_floor;

/* A large structure (tsg_path_options.sparse_min_struts, path_sparse.c):
   the Hessian on the moved coordinates in their scales, S H S (S = the
   scales vars.sc: 1 for angles, the longest strut for bases), sparse, and
   its LDL^T; the dense matrices of pw_corr and pw_spec are not allocated. */
typedef struct {
    int on;
    tsg_sparse_hessian *h; /* S H S at the last tsg_path_evaluate with hess */
    tsg_sparse_factor *f;
    unsigned char *mask;                  /* nq: the moved coordinates */
    double *s;                            /* nq: their scales, 1 elsewhere */
    double *c, *a, *x, *y, *res, *u, *dx; /* nq each: S dg/dlambda, (H~ + mu)^-1 c,
                                             scratch, the inverse iteration's vector */
    double *qh, *lvh;                     /* nq, TSG_LV n: the state and load h was assembled at */
    int held;                             /* h is the Hessian at (qh, lvh) */
    int fact;                             /* f holds h's LDL^T (with shift mu) */
    int fact_st;                          /* its status: 0 ok, 1 an exactly zero pivot, -1 failed */
    double mu, big, pmin, pmax;
} pw_sparse;

typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    const tsg_path_options *po;
    pw_floor *fl; /* the floor as a constraint; NULL without solver.ground */
    size_t n, nq, na, nf;
    double lmax; /* the longest strut */
    pw_vars vars;
    pw_rigid rig;
    pw_load load;
    pw_corr corr;
    pw_tan tan;
    pw_spec spec;
    pw_events ev;
    pw_sparse sp;
} pw;

/* Corrector iterations allowed while locating, as a multiple of max_corrector,
   regula falsi iterations, and how many times a step with a fold or a
   crossing in it is halved when one of its events is not located. */
#define LOCATE_RETRIES 4
#define LOCATE_CORRECTOR_FACTOR 8
#define LOCATE_MAX_ITER 200

/* The bracket of an event's location on the arclength (regula falsi,
   Illinois): its ends s0 (near: a state on the path, with its own
   tangent) and s1, the event function's values f0 and f1 there (of
   opposite signs), their load factors, and the end moved last (side: -1
   near, 1 far, 0 none). */
typedef struct {
    double s0, s1, f0, f1, lam0, lam1;
    int side;
} path_bracket;

/* The next trial: the secant's zero, or the middle where that falls
   outside; off_branch: halfway to s_off, a trial that left the branch. */
double tsg_path_bracket_trial(const path_bracket *b, int off_branch, double s_off);

/* The trial s with value f at load factor lam replaces the end of its
   sign (Illinois: the other end's value halved when the same end moves
   twice); 1 if that is the near end (the caller moves its state there). */
int tsg_path_bracket_take(path_bracket *b, double s, double f, double lam);

/* Located: the bracket within tol (event_tol) in the load factor and in
   the arclength (at a fold the load factor is stationary and would be met
   long before the state), or the function zero at the last trial. */
int tsg_path_bracket_located(const path_bracket *b, double lam, double f, double tol);

/* Outcomes of tsg_path_step_events(). */
enum {
    EV_NONE = 0,
    EV_FOUND = 1,
    EV_JUMPED = 2,
    EV_STOP = 3,
    EV_LOOP = 4,
    EV_NOSNAP = 5,
    EV_FLOOR = 6,
    EV_RETRY = 7,
    EV_LIFT = 8,
    EV_CHART = 9
};

/* One run of tsg_path: what its phases share.  The workspace of the
   corrector, the spectrum and the events is w (pw above); this holds the
   run's own state. */
typedef struct {
    const tsg_problem *p;
    const tsg_model *m;
    const tsg_options *o;
    tsg_path_options po; /* as given, event_tol resolved */
    tsg_path_result *r;
    pw w;
    size_t nq;
    double *q, *q1;        /* the current point; the trial point (nq each) */
    double *T;             /* 3 nq: the rigid tangents of the start */
    unsigned char *active; /* nq: tsg_path_step_resolve's mask */
    pw_floor fl;           /* solver.ground: the tops the floor holds */
    double lambda, h;      /* the current load factor; the next step's length */
    size_t stepwise;       /* loads that turn in steps (at each s/N) */
    tsg_status st;         /* a failure's status (TSG_ENOMEM, ...) */
} path_run;

/* What one load step leaves the driver to do. */
enum { STEP_ON, STEP_END, STEP_FAIL };

/* --- src/analysis/path_corrector.c --- */

/* Frees the workspace's buffers (not w itself). */
void tsg_path_pw_free(pw *w);

/* The workspace of a path on model m whose rigid motions `rigid` are fixed
   by ng held coordinates, with sparse matrices if `sparse` (pw_sparse);
   0 out of memory. */
int tsg_path_pw_alloc(pw *w, const tsg_model *m, unsigned rigid, size_t ng, int sparse);

/* Whether a path on m with options po takes the sparse matrices:
   conservative loads and at least po->sparse_min_struts struts. */
int tsg_path_use_sparse(const tsg_model *m, const tsg_path_options *po);

/* Holds the coordinates gauge[0..ng) and moves the other free ones. */
void tsg_path_gauge_set(pw *w, const size_t *gauge);

/* The largest verified residual over every free coordinate at q. */
tsg_status tsg_path_free_residual(pw *w, const double *q, double *fmx, double *scale);

/* Chooses the gauge again at q if the held one fixes the rigid motions
   badly, carrying the tangent tau over; 1 changed, 0 kept, -1 none fits. */
int tsg_path_gauge_check(pw *w, const double *q, double *tau);

/* The load at lambda, Pi's gradient (and Hessian) and dg/dlambda at q. */
tsg_status tsg_path_evaluate(pw *w, const double *q, double lambda, int hess);

/* Follower loads: the sign of det of the tangent stiffness (0: singular). */
int tsg_path_jacobian_det_sign(pw *w, const double *q, double lambda);

/* Follower loads: that determinant over the product of its rows' norms. */
double tsg_path_jacobian_det_scaled(pw *w, const double *q, double lambda);

/* The scaled norm of a vector of na + 1 unknowns in physical units. */
double tsg_path_scaled_norm(const pw *w, const double *v);

/* The unit tangent at (q, lambda), oriented along prev; 0 if singular. */
int tsg_path_tangent(pw *w, const double *q, double lambda, const double *prev, double *tau);

/* Newton's corrector on the bordered system, at most max_it iterations;
   the iterations, or -1. */
int tsg_path_correct_n(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                       double lp, int max_it);

/* tsg_path_correct_n with max_corrector iterations. */
int tsg_path_correct(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                     double lp);

/* The equilibrium at lambda once the turning loads have turned; the
   iterations, or -1. */
int tsg_path_step_resolve(pw *w, const tsg_model *m, unsigned char *active, double *q,
                          double lambda);

/* The Hessian's eigenvalues with the rigid motions projected out, in the
   metric of the motions; *index, *det_sign; 0 if not computed. */
int tsg_path_spectrum(pw *w, const double *q, double lambda, size_t *index, int *det_sign);

/* The stability class of q at lambda (conservative loads only). */
void tsg_path_state_stability(pw *w, const double *q, double lambda, tsg_stab_class *cls,
                              size_t *index);

/* --- src/analysis/path_sparse.c --- */

/* The sparse part of the workspace (pw_sparse) for w->m, its pattern and
   symbolic analysis; 0 out of memory or if the factorisation cannot be
   set up.  tsg_path_sparse_free frees it (w->sp only). */
int tsg_path_sparse_alloc(pw *w);
void tsg_path_sparse_free(pw *w);

/* The mask and scales of the moved coordinates (after the gauge is set). */
void tsg_path_sparse_gauge(pw *w);

/* The Hessian at (q, lv = w->load.lv) into w->sp.h, scaled (S H S), and
   the gradient into w->corr.g; the factor is stale until the next solve. */
tsg_status tsg_path_sparse_hessian(pw *w, const double *q);

/* The bordered system [H_aa g1_a; row] dy = rhs (na + 1, physical units)
   by block elimination on the LDL^T of S H_aa S with iterative
   refinement; 1 on success. */
int tsg_path_sparse_bordered(pw *w, const double *row, const double *rhs, double *dy);

/* The inertia of the Hessian on the moved coordinates at (q, lambda):
   *index, *det_sign (0: a pivot zero by the stability class's test); 0 if
   not computed.  Leaves the factor of the Hessian there (shift 0). */
int tsg_path_sparse_spectrum(pw *w, const double *q, double lambda, size_t *index, int *det_sign);

/* After tsg_path_sparse_spectrum: the eigenvalue of S H_aa S nearest zero
   by inverse iteration on its LDL^T (energy units), its unit eigenvector
   (physical units, S u) into vec (nq; NULL: not wanted), |H~ u| / |H~|_F
   into *hv and |c . u| / |c| (c = S dg/dlambda) into *align (either may be
   NULL).  NaN if it cannot be computed. */
double tsg_path_sparse_eig(pw *w, double *vec, double *hv, double *align);

/* After tsg_path_sparse_spectrum: the k (1 or 2) eigenvalues of S H_aa S
   nearest zero, ascending, into rho by block inverse iteration with
   Rayleigh-Ritz (the pair of a symmetry: the irreducible representations
   of a dihedral group have dimension 1 or 2); 0 if not computed. */
int tsg_path_sparse_eigs(pw *w, size_t k, double *rho);

/* --- src/analysis/path_floor.c --- */

/* The floor's push on every held top at q into w->fl->up. */
tsg_status tsg_path_floor_push(pw *w, const double *q);

/* The verified residual of a state the floor holds. */
tsg_status tsg_path_floor_residual(pw *w, const double *q, double *fmx, double *scale);

/* A copy of the floor's pushes, NULL when no top is held. */
double *tsg_path_floor_copy(const pw *w, int *oom);

/* A top lands (hold 1) or lifts off (hold 0) at event e: the held set,
   the workspace and the point made again; STEP_ON, STEP_END or STEP_FAIL. */
int tsg_path_floor_switch(path_run *run, const tsg_event *e, int hold);

/* --- src/analysis/path_events.c --- */

/* The value of event function (kind, which, span) at (q, lambda). */
double tsg_path_event_value(pw *w, ef_kind kind, size_t which, size_t span, const double *q,
                            double lambda);

/* The events of the step from (q, lambda) to (q1, l1), located and stored
   in path order; EV_* or -1 out of memory. */
int tsg_path_step_events(pw *w, tsg_path_result *r, const tsg_path_point *prev, const double *q,
                         double lambda, const double *q1, double l1, int it, double hs);

/* --- src/analysis/path_fold.c --- */

/* At a bifurcation, the first point of the crossing branch; 1 on success. */
int tsg_path_switch_branch(pw *w, const double *qb, double lb, const double *v);

/* At a fold e with its critical direction: the snap-through and what the
   path does after it: EV_FOUND (the step's events go on), EV_JUMPED,
   EV_NOSNAP, or -1 out of memory. */
int tsg_path_fold_snap(pw *w, tsg_path_result *r, tsg_event *e);

/* Whether the fold e just located is one the path passed before. */
int tsg_path_repeated_fold(pw *w, const tsg_path_result *r, const tsg_event *e);

/* --- src/analysis/path.c --- */

/* A new point (an event) of r after its last, zeroed but for its copy of
   q (nq numbers) and, for an event, kind, load factor and place on the
   path; the caller fills it and counts it in r->np (r->ne).  NULL out of
   memory. */
tsg_path_point *tsg_path_point_slot(tsg_path_result *r, const double *q, size_t nq);
tsg_event *tsg_path_event_slot(tsg_path_result *r, tsg_event_kind kind, const double *q, size_t nq,
                               double lambda);

/* Stores (q, lambda) as a new point of r, verified; NULL out of memory. */
/* Drops the last point of r (the step's point past an event that is no
   state of the path), freeing its arrays. */
void tsg_path_pop_point(tsg_path_result *r);
tsg_path_point *tsg_path_push_point(tsg_path_result *r, pw *w, const double *q, double lambda,
                                    int iters, double h);

/* Stores an event of kind `kind` at (q, lambda); NULL out of memory. */
tsg_event *tsg_path_push_event(tsg_path_result *r, pw *w, tsg_event_kind kind, const double *q,
                               double lambda);

/* The path stopped without converging at the current point (fmt with a
   and b); STEP_END, or STEP_FAIL out of memory. */
int tsg_path_unconverged(path_run *run, const char *fmt, double a, double b);

/* --- src/analysis/path_nodes.c --- */

/* tsg_path on a structure of nodes and members (tsg_model_is_general). */
tsg_status tsg_path_nodes(const tsg_problem *p, const tsg_path_options *po, tsg_path_result **out,
                          char *msg, size_t msglen);

#endif /* TSG_PATH_IMPL_H */
