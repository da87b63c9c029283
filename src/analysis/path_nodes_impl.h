/* SPDX-License-Identifier: MIT */
/* Private: the path on a structure of nodes and members, shared by its
   continuation (src/analysis/path_nodes.c: the run, its gauge, corrector,
   tangent, spectrum and stored points) and its events
   (src/analysis/path_nodes_events.c: their functions, their location and,
   after a fold, the snap-through). */
#ifndef TSG_PATH_NODES_IMPL_H
#define TSG_PATH_NODES_IMPL_H

#include "analysis/path_impl.h"
#include "analysis/solve_impl.h"
#include "solvers/newton_kkt.h"
#include "tsg_verify.h"

/* Event functions of a node model's path. */
enum {
    NE_SLACK, /* a tie's length less its free length */
    NE_EIG,   /* the mean of eigenvalues crossing zero */
    NE_TURN,  /* the tangent's load component */
    NE_FLOOR, /* a node's height over the floor (tsg_npath_floor_node) */
    NE_STRUT, /* two struts' axes' distance less two strut radii */
    NE_TIE    /* a tie's distance from a strut's axis less one radius */
};

typedef struct {
    double s;     /* arclength from the step's start where it lies */
    int kind;     /* NE_* */
    size_t which; /* the tie (NE_SLACK, NE_TIE), the first eigenvalue
                     (NE_EIG), the node (NE_FLOOR), the first strut
                     (NE_STRUT) */
    size_t span;  /* NE_EIG: the mean of eigenvalues which..which+span-1;
                     NE_STRUT, NE_TIE: the (second) strut */
    double fa, fb;
    int ok;          /* located to event_tol */
    double l, value; /* its load factor and the function's value there */
    double *q, *mu;  /* the state there */
} np_pick;

typedef struct {
    const tsg_problem *p;
    const tsg_options *o;
    tsg_path_options po;
    tsg_path_result *r;
    const tsg_model *m;        /* r->model, finalised */
    tsg_newton_kkt_ws *nw;     /* the start's Newton */
    size_t nq, ne, nt, na, nn; /* coordinates, constraints, ties, moved, nodes */
    size_t N;                  /* na + ne + 1: the bordered system's order */
    double lmax, scale;        /* longest strut; the residual's yardstick */
    unsigned char *held, *active;
    size_t *act; /* na moved coordinates */
    double *wt;  /* nq coordinate scales */
    double *lv, *lv1, *zero;
    double *g, *g1, *g0, *H, *J, *h, *mneg, *f;
    double *K, *rhs, *dy;
    size_t *perm;
    /* tangents, full length (nq + ne + 1: q, mu, lambda; zero on the
       coordinates not moved) */
    double *tau, *tau1, *tt;
    double *q, *mu, lambda; /* the current point */
    double *q1, *mu1;       /* the trial point */
    double *qs, *mus;       /* the corrector's state before a step */
    double *qp, *mup;       /* a prediction */
    double *qa, *mua;       /* the near end of a location's bracket */
    double *x, *sf, *rf, *muv, *fv;
    double *eig, *T, *tl, *u, *el; /* el: the unit vector of lambda (full) */
    tsg_rigid_info ri;             /* the load's rigid motions */
    size_t gauge[6], ng;
    np_pick *cand;
    double *candbuf;
    size_t ncand, capcand; /* candidates of a step, and room for them */
    double *xe, *xe1;      /* node positions at the step's two ends (3 nn) */
    double radius;         /* the strut radius of the contact events (0: none) */
    int floor;             /* some node is supported in z: the structure's
                              height is no gauge choice, and z = 0 a floor */
    double h_step;
} np_run;

/* Outcomes of tsg_npath_events. */
enum { NPE_NONE, NPE_FOUND, NPE_FOLD_END, NPE_JUMPED, NPE_RETRY, NPE_OOM };

/* The gauge of the load lv at q (chosen again when force, or when it
   degenerates) and the moved coordinates: 1 if they changed, 0 if not, -1
   if no choice fixes the rigid motions (path_nodes.c). */
int tsg_npath_gauge(np_run *w, const double *lv, const double *q, int force);
/* The load at lambda, Pi's gradient (and with hess the Hessian of the
   Lagrangian with the multipliers mu), dg/dlambda, h and J at q. */
tsg_status tsg_npath_evaluate(np_run *w, const double *q, const double *mu, double lambda,
                              int hess);
/* The scaled norm of a full-length vector (nq + ne + 1). */
double tsg_npath_norm(const np_run *w, const double *v);
/* The unit tangent at (q, mu, lambda) into tau (nq + ne + 1), oriented
   along prev (NULL: increasing lambda); 0 if singular. */
int tsg_npath_tangent(np_run *w, const double *q, const double *mu, double lambda,
                      const double *prev, double *tau);
/* Newton on the bordered system from (q, mu, *lambda) (in/out) with the
   arclength condition along t from (qp, lp) (t NULL: lambda = lp), at most
   max_it iterations; the iterations, or -1. */
int tsg_npath_correct(np_run *w, double *q, double *mu, double *lambda, const double *t,
                      const double *qp, double lp, int max_it);
/* The independent verification of (q, lambda) (tsg_verify_nodes); *chk
   (may be NULL) its numbers; 1 if it holds. */
int tsg_npath_verified(np_run *w, const double *q, double lambda, tsg_node_check *chk);
/* The eigenvalues of the Hessian of the Lagrangian on the constraints'
   tangent space, the gauge modes projected out, ascending into w->eig;
   their number (0 if not computed), the class and index into *cls,
   *index; with e not NULL, the critical eigenvector of eigenvalue crit
   into e instead. */
size_t tsg_npath_spectrum_at(np_run *w, const double *q, const double *mu, double lambda,
                             tsg_stab_class *cls, size_t *index, tsg_event *e, size_t crit);
size_t tsg_npath_spectrum(np_run *w, const double *q, const double *mu, double lambda,
                          tsg_stab_class *cls, size_t *index);
/* A verified point after the last, an arclength h further; 0 if out of
   memory. */
int tsg_npath_push_point(np_run *w, const double *q, const double *mu, double lambda, int iters,
                         double h, const tsg_node_check *c);
/* An event at (q, mu, lambda) after the last point; NULL if out of memory. */
tsg_event *tsg_npath_push_event(np_run *w, tsg_event_kind kind, const double *q, const double *mu,
                                double lambda);
/* Ends the path at the current point with a loss-of-convergence event
   and the message fmt (with a and b); 0 if out of memory. */
int tsg_npath_unconverged(np_run *w, const char *fmt, double a, double b);
/* The events of the step from the point prev to the trial (w->q1, w->mu1,
   l1) an arclength hs further (path_nodes_events.c): NPE_*. */
int tsg_npath_events(np_run *w, const tsg_path_point *prev, double l1, double hs, int *retries);

/* Whether node i lies over the floor (not supported in z, at or above
   z = 0 at the start; path_nodes_events.c). */
int tsg_npath_floor_node(const np_run *w, size_t i);
/* The snap-through from the fold e into e->snap (path_nodes_events.c): 1
   found (its multipliers in w->mup, its verification in *c), 0 not, -1 out
   of memory. */
int tsg_npath_snap(np_run *w, tsg_event *e, tsg_node_check *c);

#endif /* TSG_PATH_NODES_IMPL_H */
