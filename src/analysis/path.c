/* SPDX-License-Identifier: MIT */
/* Load paths: pseudo-arclength continuation in the load factor lambda
   (Keller), Newton on the bordered system [g(q, lambda); t . (y - y_p)] as
   the corrector, adaptive steps, and the events along the way -- a tie
   reaching its free length, a top reaching the floor, an eigenvalue of the
   Hessian crossing zero (a fold or a bifurcation) -- each located by regula
   falsi on the arclength, with the snap-through after a fold. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/driver.h"
#include "core/model_impl.h"
#include "core/status_impl.h"
#include "core/problem_impl.h"
#include "linalg/dense.h"
#include "solvers/backend.h"
#include "tsg_contact.h"
#include "tsg_energy.h"
#include "tsg_follower.h"
#include "tsg_path.h"
#include "tsg_verify.h"

const char *tsg_event_kind_name(tsg_event_kind k)
{
    switch (k) {
    case TSG_EVENT_SLACK: return "slack";
    case TSG_EVENT_GROUND: return "ground";
    case TSG_EVENT_FOLD: return "fold";
    case TSG_EVENT_BIFURCATION: return "bifurcation";
    case TSG_EVENT_NO_CONVERGENCE: return "no convergence";
    case TSG_EVENT_STRUT_CONTACT: return "strut contact";
    case TSG_EVENT_TIE_CONTACT: return "tie contact";
    case TSG_EVENT_LIFTOFF: return "lift-off";
    }
    return "unknown";
}

struct tsg_path_result {
    tsg_model *model; /* a copy of the problem's, owned */
    int follower;  /* follower loads: not conservative */
    int interrupted; /* options.stop ended it */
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

void tsg_path_result_free(tsg_path_result *r)
{
    size_t i;
    if (!r)
        return;
    for (i = 0; i < r->np; i++) {
        free(r->pts[i].q);
        free(r->pts[i].top_up);
    }
    for (i = 0; i < r->ne; i++) {
        free(r->ev[i].q);
        free(r->ev[i].top_up);
        free(r->ev[i].eigvec);
        free(r->ev[i].snap_q);
    }
    free(r->pts);
    free(r->ev);
    tsg_model_free(r->model);
    free(r);
}

size_t tsg_path_npoints(const tsg_path_result *r) { return r->np; }
const tsg_path_point *tsg_path_point_at(const tsg_path_result *r, size_t i)
{
    return i < r->np ? &r->pts[i] : NULL;
}
size_t tsg_path_nevents(const tsg_path_result *r) { return r->ne; }
const tsg_event *tsg_path_event(const tsg_path_result *r, size_t i)
{
    return i < r->ne ? &r->ev[i] : NULL;
}
const tsg_model *tsg_path_model(const tsg_path_result *r) { return r->model; }
tsg_status tsg_path_status(const tsg_path_result *r) { return r->status; }
int tsg_path_conservative(const tsg_path_result *r) { return !r->follower; }
int tsg_path_start_turn(const tsg_path_result *r, double *theta)
{
    if (theta)
        *theta = r->start_turn;
    return r->start_turns;
}
int tsg_path_interrupted(const tsg_path_result *r) { return r->interrupted; }
const char *tsg_path_message(const tsg_path_result *r)
{
    return r->message[0] ? r->message : tsg_strerror(r->status);
}

/* ---------------------------------------------------------------- work */

/* Event functions: a tie's extension, a top's height, an eigenvalue, the
   distance of two struts or of a tie and a strut minus its threshold, and
   (with follower loads, which have no Hessian of a potential) the load
   component of the unit tangent, zero where the load factor turns back,
   and the determinant of the tangent stiffness over the product of its
   rows' norms (Hadamard: between -1 and 1), zero where it is singular. */
typedef enum {
    EF_SLACK, EF_GROUND, EF_EIG, EF_STRUTS, EF_TIE, EF_TURN, EF_DET, EF_LIFT, EF_CHART
} ef_kind;

/* An event function that reaches its bound between two accepted points. */
typedef struct {
    double s, fa, fb; /* arclength estimate; the values at the two ends */
    ef_kind kind;
    size_t which;
    size_t span;      /* EF_EIG: the mean of eigenvalues which..which+span-1 */
    int ok;           /* located to event_tol */
    double sl, ll;    /* where: its arclength from the step's start, load factor */
    double *q;        /* the state there (nq, in the step's buffer) */
} event_pick;


/* The continuation's workspace, allocated once per path (pw_alloc), in
   parts: the coordinates, the rigid motions, the load, the corrector, the
   tangents, the spectrum and the events. */
typedef struct {
    size_t *act;   /* na active (free, not gauge) coordinates */
    double *sc;    /* na scales: 1 for angles, the longest strut for bases */
    size_t *fr;    /* nf free coordinates: the active ones and the gauge,
                      whose residuals are verified too */
    double *scf;   /* nf scales of the free coordinates (as sc) */
    size_t *b0, *b1; /* nf: the first and one past the last free coordinate
                        of each one's strut (the metric's blocks) */
} pw_vars;

typedef struct {
    unsigned rigid;   /* the rigid motions of the load (tsg_rigid_modes) */
    size_t gauge[3], ng; /* the coordinates held to fix them */
    double *T;       /* 3 nq: the rigid tangents (tsg_rigid_gauge's workspace) */
    double *Tq, *Rq;   /* 3 nf each: the scaled tangents' QR, and R */
    double *qrtau; /* ng */
} pw_rigid;

typedef struct {
    double *lv1;   /* the load at factor 1 */
    double *lv, *zero;
    double *qref;    /* the start: where loads that turn in steps are held */
    int follower;    /* follower loads: no potential, non-symmetric Jacobian */
    double *K;       /* nq^2: the follower's load stiffness */
} pw_load;

typedef struct {
    double *g, *g0, *g1, *H;
    double *J, *rhs, *dy; /* (na + 1)^2, na + 1, na + 1 */
    size_t *perm;  /* na + 1: the LU of the bordered matrix */
    size_t *perma; /* na: LU of the Jacobian on the moved coordinates */
    double *qs, *qt, *qt2; /* state scratch (nq) */
    double *qs2;   /* the corrector's state before a step */
} pw_corr;

typedef struct {
    double *tau, *tau1, *taus; /* tangents (na + 1), scaled */
    double *tturn;   /* na + 1: the tangent at a trial point of a fold */
} pw_tan;

typedef struct {
    double *Ha, *evec, *eval; /* na^2, na^2, na */
    double *Hs;    /* nf^2: the Hessian on the free coordinates in the
                      metric's coordinates (spectrum()) */
    double *Li;    /* nf^2: L^-1, L the Cholesky factor of that metric */
    double *Zq;    /* nf^2: Q of the QR of the scaled rigid tangents; its last
                      na columns Z span their orthogonal complement */
    double *Mz;    /* nf na: Hs Z */
    double *vec;   /* nf na: the eigenvectors of spectrum(), S Z y (physical
                      units, orthogonal to the rigid motions in the scaled
                      metric) */
    tsg_eigen_ws *ew; /* of order na */
} pw_spec;

typedef struct {
    double *tl;    /* tie lengths */
    double *shp;   /* 12 n: the bases and tops of two states (shape_distance) */
    double *qlo, *tlo, *tau1s; /* locate: the bracket's near end, its tangent */
    double *pe, *pa; /* bases and tops (3n each), for the contact events */
    double *cv;      /* 3 (n^2 + nties n): the contact functions at the path
                        point, at the new point, at a trial of locate() */
    int cv_fresh;    /* the first block is that of the current path point */
    event_pick *cand; /* candidate events of one step */
    double *qnew, lnew; /* the state the path goes on from after a jump */
    double radius;   /* strut radius: contact_radius times the longest strut */
    int start_turns; /* the structure turns freely at zero load, not under it */
    int retries;     /* times the current step was halved to locate an event */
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

typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    const tsg_path_options *po;
    pw_floor *fl;    /* the floor as a constraint; NULL without solver.ground */
    size_t n, nq, na, nf;
    double lmax;     /* the longest strut */
    pw_vars vars;
    pw_rigid rig;
    pw_load load;
    pw_corr corr;
    pw_tan tan;
    pw_spec spec;
    pw_events ev;
} pw;

static void pw_free(pw *w)
{
    free(w->vars.act);
    free(w->vars.sc);
    free(w->vars.fr);
    free(w->rig.T);
    free(w->load.lv1);
    free(w->load.lv);
    free(w->load.zero);
    free(w->corr.g);
    free(w->corr.g0);
    free(w->corr.g1);
    free(w->corr.H);
    free(w->corr.J);
    free(w->corr.rhs);
    free(w->corr.dy);
    free(w->corr.perm);
    free(w->spec.Ha);
    free(w->spec.evec);
    free(w->spec.eval);
    free(w->vars.scf);
    free(w->spec.Hs);
    free(w->spec.Li);
    free(w->vars.b0);
    free(w->vars.b1);
    free(w->spec.Zq);
    free(w->spec.Mz);
    free(w->spec.vec);
    free(w->rig.Tq);
    free(w->rig.Rq);
    free(w->rig.qrtau);
    tsg_eigen_ws_free(w->spec.ew);
    free(w->corr.qs);
    free(w->corr.qt);
    free(w->corr.qt2);
    free(w->tan.tau);
    free(w->tan.tau1);
    free(w->tan.taus);
    free(w->ev.tl);
    free(w->corr.qs2);
    free(w->ev.shp);
    free(w->ev.qlo);
    free(w->ev.tlo);
    free(w->ev.tau1s);
    free(w->ev.pe);
    free(w->ev.pa);
    free(w->ev.cv);
    free(w->ev.cand);
    free(w->ev.qnew);
    free(w->load.qref);
    free(w->tan.tturn);
    free(w->load.K);
    free(w->corr.perma);
}

/* The workspace of a path on model m whose rigid motions `rigid` are fixed
   by ng held coordinates (the moved coordinates are the free ones less
   those; gauge_set() says which). */
static int pw_alloc(pw *w, const tsg_model *m, unsigned rigid, size_t ng)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n, nf = tsg_model_nfree(m),
                 na = nf - ng;
    size_t i;
    w->m = m, w->n = n, w->nq = nq, w->na = na, w->nf = nf;
    w->rig.rigid = rigid, w->rig.ng = ng;
    w->vars.act = malloc((na ? na : 1) * sizeof *w->vars.act);
    w->vars.sc = malloc((na ? na : 1) * sizeof *w->vars.sc);
    w->vars.fr = malloc((nf ? nf : 1) * sizeof *w->vars.fr);
    w->rig.T = calloc(3 * nq, sizeof *w->rig.T);
    w->load.lv1 = calloc(TSG_LV * n, sizeof *w->load.lv1);
    w->load.lv = calloc(TSG_LV * n, sizeof *w->load.lv);
    w->load.zero = calloc(TSG_LV * n, sizeof *w->load.zero);
    w->corr.g = calloc(nq, sizeof *w->corr.g);
    w->corr.g0 = calloc(nq, sizeof *w->corr.g0);
    w->corr.g1 = calloc(nq, sizeof *w->corr.g1);
    w->corr.H = calloc(nq * nq, sizeof *w->corr.H);
    w->corr.J = calloc((na + 1) * (na + 1), sizeof *w->corr.J);
    w->corr.rhs = calloc(na + 1, sizeof *w->corr.rhs);
    w->corr.dy = calloc(na + 1, sizeof *w->corr.dy);
    w->corr.perm = calloc(na + 1, sizeof *w->corr.perm);
    w->spec.Ha = calloc(na ? na * na : 1, sizeof *w->spec.Ha);
    w->vars.scf = calloc(nf ? nf : 1, sizeof *w->vars.scf);
    w->spec.Hs = calloc(nf ? nf * nf : 1, sizeof *w->spec.Hs);
    w->spec.Li = calloc(nf ? nf * nf : 1, sizeof *w->spec.Li);
    w->vars.b0 = calloc(nf ? nf : 1, sizeof *w->vars.b0);
    w->vars.b1 = calloc(nf ? nf : 1, sizeof *w->vars.b1);
    w->spec.Zq = calloc(nf ? nf * nf : 1, sizeof *w->spec.Zq);
    w->spec.Mz = calloc(nf && na ? nf * na : 1, sizeof *w->spec.Mz);
    w->spec.vec = calloc(nf && na ? nf * na : 1, sizeof *w->spec.vec);
    w->rig.Tq = calloc(3 * (nf ? nf : 1), sizeof *w->rig.Tq);
    w->rig.Rq = calloc(3 * (nf ? nf : 1), sizeof *w->rig.Rq);
    w->rig.qrtau = ng ? calloc(ng, sizeof *w->rig.qrtau) : NULL;
    w->spec.evec = calloc(na ? na * na : 1, sizeof *w->spec.evec);
    w->spec.eval = calloc(na ? na : 1, sizeof *w->spec.eval);
    w->spec.ew = tsg_eigen_ws_alloc(na ? na : 1);
    w->corr.qs = calloc(nq, sizeof *w->corr.qs);
    w->corr.qt = calloc(nq, sizeof *w->corr.qt);
    w->corr.qt2 = calloc(nq, sizeof *w->corr.qt2);
    w->tan.tau = calloc(na + 1, sizeof *w->tan.tau);
    w->tan.tau1 = calloc(na + 1, sizeof *w->tan.tau1);
    w->tan.taus = calloc(na + 1, sizeof *w->tan.taus);
    w->ev.tl = calloc(tsg_model_nties(m) + 1, sizeof *w->ev.tl);
    w->corr.qs2 = calloc(nq, sizeof *w->corr.qs2);
    w->ev.shp = calloc(12 * n, sizeof *w->ev.shp);
    w->ev.qlo = calloc(nq, sizeof *w->ev.qlo);
    w->ev.tlo = calloc(na + 1, sizeof *w->ev.tlo);
    w->ev.tau1s = calloc(na + 1, sizeof *w->ev.tau1s);
    w->ev.pe = calloc(3 * n, sizeof *w->ev.pe);
    w->ev.pa = calloc(3 * n, sizeof *w->ev.pa);
    {
        /* ties, tops, strut pairs, tie-strut pairs and one eigenvalue */
        size_t nt = tsg_model_nties(m), ncand = nt + n + n * n + nt * n + 1;
        w->ev.cand = calloc(ncand, sizeof *w->ev.cand);
        w->ev.cv = calloc(3 * (n * n + nt * n), sizeof *w->ev.cv);
    }
    w->ev.qnew = calloc(nq, sizeof *w->ev.qnew);
    w->load.qref = calloc(nq, sizeof *w->load.qref);
    w->tan.tturn = calloc(na + 1, sizeof *w->tan.tturn);
    w->load.follower = tsg_model_nfollower(m) > 0;
    w->load.K = calloc(w->load.follower ? nq * nq : 1, sizeof *w->load.K);
    w->corr.perma = calloc(na ? na : 1, sizeof *w->corr.perma);
    if (!w->ev.cv || !w->load.qref || !w->tan.tturn || !w->load.K || !w->corr.perma ||
        !w->ev.cand || !w->ev.qnew || !w->ev.pe || !w->ev.pa || !w->ev.tl || !w->corr.qs2 ||
        !w->ev.shp || !w->ev.qlo || !w->ev.tlo || !w->ev.tau1s || !w->vars.act || !w->vars.sc ||
        !w->load.lv1 || !w->load.lv || !w->load.zero || !w->corr.g || !w->corr.g0 ||
        !w->corr.g1 || !w->corr.H || !w->corr.J || !w->corr.rhs || !w->corr.dy ||
        !w->corr.perm || !w->spec.Ha || !w->spec.evec || !w->spec.eval || !w->spec.ew ||
        !w->corr.qs || !w->corr.qt || !w->corr.qt2 || !w->tan.tau || !w->tan.tau1 ||
        !w->tan.taus || !w->vars.fr || !w->rig.T || !w->vars.scf || !w->spec.Hs ||
        !w->spec.Li || !w->vars.b0 || !w->vars.b1 || !w->spec.Zq || !w->spec.Mz ||
        !w->spec.vec || !w->rig.Tq || !w->rig.Rq || (ng && !w->rig.qrtau))
        return 0;
    w->lmax = tsg_model_longest(m);
    tsg_model_active(m, NULL, 0, NULL, w->vars.fr);
    for (i = 0; i < nf; i++)
        w->vars.scf[i] = (w->vars.fr[i] % TSG_QPS) >= TSG_Q_EPS ? 1.0 : w->lmax;
    for (i = 0; i < nf; i++) {
        size_t a = i, b = i;
        while (a > 0 && w->vars.fr[a - 1] / TSG_QPS == w->vars.fr[i] / TSG_QPS)
            a--;
        while (b < nf && w->vars.fr[b] / TSG_QPS == w->vars.fr[i] / TSG_QPS)
            b++;
        w->vars.b0[i] = a, w->vars.b1[i] = b;
    }
    return 1;
}

static double scaled_norm(const pw *w, const double *v);

/* Holds the coordinates gauge[0..ng) (as tsg_rigid_gauge gives them, ng as
   at pw_alloc) and moves the other free ones. */
static void gauge_set(pw *w, const size_t *gauge)
{
    size_t i, g, na = 0;
    for (g = 0; g < w->rig.ng; g++)
        w->rig.gauge[g] = gauge[g];
    for (i = 0; i < w->nf; i++) {
        size_t c = w->vars.fr[i];
        int held = 0;
        for (g = 0; g < w->rig.ng; g++)
            held |= gauge[g] == c;
        if (held)
            continue;
        w->vars.act[na] = c;
        w->vars.sc[na++] = (c % TSG_QPS) >= TSG_Q_EPS ? 1.0 : w->lmax;
    }
}

/* The largest residual (tsg_residual, written from the tie forces: the
   verification's) over every free coordinate, the gauge's included, at q
   under w->load.lv into *fmax, its yardstick into *scale.  Returns the status. */
static tsg_status free_residual(pw *w, const double *q, double *fmx, double *scale)
{
    double *f = w->corr.qt2;
    size_t i;
    tsg_status st = tsg_residual(w->m, w->load.lv, q, f, scale);
    *fmx = 0;
    for (i = 0; st == TSG_OK && i < w->nf; i++)
        *fmx = fmax(*fmx, fabs(f[w->vars.fr[i]]));
    if (st == TSG_OK && !isfinite(*fmx))
        st = TSG_EDOMAIN;
    return st;
}

/* The floor's push on every held top at q under w->load.lv (evaluate()
   sets it) into fl->up: for each held strut j, the force along +z at its
   top that balances its eps equation, from tsg_residual_constrained (the
   verification's residual) without and with a unit push on every held top
   (a push on top j enters strut j's equations only).  Returns the
   status. */
static tsg_status floor_push(pw *w, const double *q)
{
    pw_floor *fl = w->fl;
    const size_t n = w->n;
    tsg_constraint_forces unit = { NULL, NULL, NULL };
    tsg_status st;
    size_t j;
    for (j = 0; j < n; j++)
        fl->up[j] = fl->on[j] ? 1.0 : 0.0;
    unit.top_up = fl->up;
    st = tsg_residual(fl->orig, w->load.lv, q, fl->f0, NULL);
    if (st == TSG_OK)
        st = tsg_residual_constrained(fl->orig, w->load.lv, q, &unit, fl->f1, NULL);
    for (j = 0; j < n; j++) {
        const size_t e = TSG_QPS * j + TSG_Q_EPS;
        const double d = fl->f1[e] - fl->f0[e];
        fl->up[j] = st == TSG_OK && fl->on[j] ? (d != 0 ? -fl->f0[e] / d : NAN) : 0.0;
    }
    return st;
}

/* The verification of a state the floor holds: the largest residual over
   every free coordinate of the problem's model (the held eps included),
   with the floor's pushes of floor_push() as constraint forces, into *fmx
   and its yardstick into *scale. */
static tsg_status floor_residual(pw *w, const double *q, double *fmx, double *scale)
{
    pw_floor *fl = w->fl;
    tsg_constraint_forces cf = { NULL, NULL, NULL };
    tsg_status st = floor_push(w, q);
    size_t j, k;
    cf.top_up = fl->up;
    if (st == TSG_OK)
        st = tsg_residual_constrained(fl->orig, w->load.lv, q, &cf, fl->f0, scale);
    *fmx = 0;
    for (j = 0; st == TSG_OK && j < w->n; j++)
        for (k = 0; k < TSG_QPS; k++)
            if (!(tsg_model_fixed(fl->orig, j) & (1u << k)))
                *fmx = fmax(*fmx, fabs(fl->f0[TSG_QPS * j + k]));
    if (st == TSG_OK && !isfinite(*fmx))
        st = TSG_EDOMAIN;
    return st;
}

/* A copy of the floor's pushes (n) for a point or an event, NULL when the
   floor holds no top; *oom set if it cannot be allocated. */
static double *floor_copy(const pw *w, int *oom)
{
    double *up;
    if (!w->fl || !w->fl->non)
        return NULL;
    up = malloc(w->n * sizeof *up);
    if (!up) {
        *oom = 1;
        return NULL;
    }
    memcpy(up, w->fl->up, w->n * sizeof *up);
    return up;
}

/* Chooses the gauge again at q if the held coordinates fix the rigid
   motions worse than gauge_tol of the best choice there
   (tsg_rigid_gauge_quality): along a path the bases move, and a held set
   can stop fixing the rotation (two held bases come to share a coordinate),
   whereupon the moved coordinates' equilibrium no longer implies the held
   ones'.  The tangent tau (na + 1, physical units; NULL: none) is carried
   over to the new moved coordinates: the rigid motion that zeroes its new
   held components is added (T c with T_G' c = -t_G'), and it is scaled to
   unit length again.  Returns 1 if the gauge was changed, 0 if kept, -1 if
   no gauge fixes the motions at q. */
static int gauge_check(pw *w, const double *q, double *tau)
{
    size_t best[3], k = w->rig.ng, i, g, c;
    double t[3], A[9], x[3], nrm;
    double *full = w->corr.qt;
    if (k == 0 || tsg_rigid_gauge_quality(w->m, q, w->rig.rigid, w->rig.gauge, k, w->rig.T) >=
                      w->o->gauge_tol)
        return 0;
    if (tsg_rigid_gauge(w->m, q, w->rig.rigid, w->rig.T, best) != k)
        return -1;
    if (tau) {
        memset(full, 0, w->nq * sizeof *full);
        for (i = 0; i < w->na; i++)
            full[w->vars.act[i]] = tau[i];
        tsg_rigid_tangents(w->m, q, w->rig.rigid, w->rig.T);
        for (g = 0; g < k; g++) {
            t[g] = -full[best[g]];
            for (c = 0; c < k; c++)
                A[g * k + c] = w->rig.T[best[g] * k + c];
        }
        /* k <= 3: Gaussian elimination with partial pivoting */
        for (c = 0; c < k; c++) {
            size_t piv = c, r;
            for (r = c + 1; r < k; r++)
                if (fabs(A[r * k + c]) > fabs(A[piv * k + c]))
                    piv = r;
            if (!(fabs(A[piv * k + c]) > 0))
                return -1;
            for (r = 0; r < k; r++) {
                double tmp = A[c * k + r];
                A[c * k + r] = A[piv * k + r], A[piv * k + r] = tmp;
            }
            nrm = t[c], t[c] = t[piv], t[piv] = nrm;
            for (r = c + 1; r < k; r++) {
                double f = A[r * k + c] / A[c * k + c];
                size_t cc;
                for (cc = c; cc < k; cc++)
                    A[r * k + cc] -= f * A[c * k + cc];
                t[r] -= f * t[c];
            }
        }
        for (c = k; c-- > 0;) {
            size_t cc;
            x[c] = t[c];
            for (cc = c + 1; cc < k; cc++)
                x[c] -= A[c * k + cc] * x[cc];
            x[c] /= A[c * k + c];
        }
        for (i = 0; i < w->nq; i++)
            for (c = 0; c < k; c++)
                full[i] += w->rig.T[i * k + c] * x[c];
        gauge_set(w, best);
        for (i = 0; i < w->na; i++)
            tau[i] = full[w->vars.act[i]];
        nrm = scaled_norm(w, tau);
        if (!(nrm > 0) || !isfinite(nrm))
            return -1;
        for (i = 0; i <= w->na; i++)
            tau[i] /= nrm;
        return 1;
    }
    gauge_set(w, best);
    return 1;
}

/* lv = lambda * lv1; the gradient g (and Hessian H if wanted) of Pi there,
   and dg/dlambda = grad(q, lv1) - grad(q, 0) into g1 (Pi is linear in the
   load).  With follower loads lv1 is that of the current q (its directions
   from q; tsg_follower.h), g = -f is minus the residuals and H their
   Jacobian's negative, dV/dq's Hessian at the frozen load minus the load
   stiffness: not symmetric (the bordered systems are solved by LU either
   way).  Returns the status of the energy. */
static tsg_status evaluate(pw *w, const double *q, double lambda, int hess)
{
    size_t k;
    tsg_status st = TSG_OK;
    if (w->load.follower)
        st = tsg_follower_load_vector(w->m, 1.0, w->load.qref, q, w->load.lv1);
    if (st != TSG_OK)
        return st;
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    st = tsg_energy(w->m, w->load.lv, q, NULL, w->corr.g, hess ? w->corr.H : NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->load.lv1, q, NULL, w->corr.g1, NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->load.zero, q, NULL, w->corr.g0, NULL);
    if (st == TSG_OK)
        for (k = 0; k < w->nq; k++)
            w->corr.g1[k] -= w->corr.g0[k];
    if (st == TSG_OK && hess && w->load.follower) {
        memset(w->load.K, 0, w->nq * w->nq * sizeof *w->load.K);
        st = tsg_follower_load_stiffness(w->m, lambda, q, w->load.K);
        for (k = 0; st == TSG_OK && k < w->nq * w->nq; k++)
            w->corr.H[k] -= w->load.K[k];
    }
    return st;
}

/* For a path with follower loads: the sign of the determinant of the
   tangent stiffness dg/dq = -df/dq on the moved coordinates (LU; for a
   conservative load it is det H), 0 if it is singular or cannot be
   evaluated. */
static int jacobian_det_sign(pw *w, const double *q, double lambda)
{
    const size_t na = w->na;
    size_t i, j;
    int sg = 0, neg = 0;
    if (na == 0 || evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    for (i = 0; i < na; i++)
        for (j = 0; j < na; j++)
            w->spec.Ha[i * na + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
    if (tsg_lu_factor(w->spec.Ha, na, w->corr.perma, &sg) != 0)
        return 0;
    for (i = 0; i < na; i++) {
        if (!(fabs(w->spec.Ha[i * na + i]) > 0))
            return 0;
        neg += w->spec.Ha[i * na + i] < 0;
    }
    return sg * (neg % 2 ? -1 : 1);
}

/* For a path with follower loads: det of the tangent stiffness on the moved
   coordinates over the product of the norms of its rows (|.| <= 1 by
   Hadamard's inequality), continuous in q; NaN if it cannot be evaluated. */
static double jacobian_det_scaled(pw *w, const double *q, double lambda)
{
    const size_t na = w->na;
    size_t i, j;
    int sg = 0;
    double d = 1;
    if (na == 0 || evaluate(w, q, lambda, 1) != TSG_OK)
        return NAN;
    for (i = 0; i < na; i++) {
        double rn = 0;
        for (j = 0; j < na; j++) {
            double h = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
            w->spec.Ha[i * na + j] = h;
            rn += h * h;
        }
        if (!(rn > 0))
            return 0;
        for (j = 0; j < na; j++)
            w->spec.Ha[i * na + j] /= sqrt(rn);
    }
    if (tsg_lu_factor(w->spec.Ha, na, w->corr.perma, &sg) != 0)
        return NAN;
    for (i = 0; i < na; i++)
        d *= w->spec.Ha[i * na + i];
    return sg * d;
}

/* Solves the bordered system [H_aa g_l; row] d = rhs (na + 1). */
static int bordered_solve(pw *w, const double *row)
{
    const size_t na = w->na, N = na + 1;
    size_t i, j;
    int sg;
    for (i = 0; i < na; i++) {
        for (j = 0; j < na; j++)
            w->corr.J[i * N + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
        w->corr.J[i * N + na] = w->corr.g1[w->vars.act[i]];
    }
    for (j = 0; j < N; j++)
        w->corr.J[na * N + j] = row[j];
    if (tsg_lu_factor(w->corr.J, N, w->corr.perm, &sg) != 0)
        return 0;
    for (i = 0; i < N; i++)
        if (!(fabs(w->corr.J[i * N + i]) > 0))
            return 0;
    return tsg_lu_solve(w->corr.J, N, w->corr.perm, w->corr.rhs, w->corr.dy) == 0;
}

/* Scaled norm of a vector of na + 1 unknowns given in physical units; if
   the sum of squares overflows (a load of 1e200 has a tangent of that size
   at the start), summed again relative to the largest entry. */
static double scaled_norm(const pw *w, const double *v)
{
    double s = v[w->na] * v[w->na], big;
    size_t i;
    for (i = 0; i < w->na; i++)
        s += (v[i] / w->vars.sc[i]) * (v[i] / w->vars.sc[i]);
    if (!isinf(s))
        return sqrt(s);
    big = fabs(v[w->na]);
    for (i = 0; i < w->na; i++)
        big = fmax(big, fabs(v[i] / w->vars.sc[i]));
    if (!isfinite(big))
        return big;
    s = (v[w->na] / big) * (v[w->na] / big);
    for (i = 0; i < w->na; i++)
        s += (v[i] / w->vars.sc[i] / big) * (v[i] / w->vars.sc[i] / big);
    return big * sqrt(s);
}

/* The unit tangent at (q, lambda) in physical units (tau, na + 1), oriented
   along prev (also physical; NULL: increasing lambda). */
static int tangent(pw *w, const double *q, double lambda, const double *prev, double *tau)
{
    size_t i;
    double nrm, *row = w->tan.taus;
    if (evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    for (i = 0; i < w->na; i++)
        row[i] = prev ? prev[i] / (w->vars.sc[i] * w->vars.sc[i]) : 0;
    row[w->na] = prev ? prev[w->na] : 1;
    memset(w->corr.rhs, 0, w->na * sizeof *w->corr.rhs);
    w->corr.rhs[w->na] = 1;
    if (!bordered_solve(w, row))
        return 0;
    nrm = scaled_norm(w, w->corr.dy);
    if (!(nrm > 0) || !isfinite(nrm))
        return 0;
    for (i = 0; i <= w->na; i++)
        tau[i] = w->corr.dy[i] / nrm;
    return 1;
}

/* Newton on [g(q, lambda) = 0; c = 0] from (q, *lambda): c is the arclength
   condition tau . W (y - y_pred) with y_pred = (qp, lp) when tau is not
   NULL, or lambda = lp.  Returns the iterations, or -1 if it failed. */
static int correct_n(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                     double lp, int max_it)
{
    const tsg_options *o = w->o;
    size_t i;
    int it;
    double scale = 0;
    for (it = 0; it <= max_it; it++) {
        double gmax = 0, c, *row = w->tan.taus;
        if (evaluate(w, q, *lambda, 1) != TSG_OK)
            return -1;
        for (i = 0; i < w->na; i++) /* in tsg_residual's units */
            gmax = fmax(gmax, fabs(w->corr.g[w->vars.act[i]]) * w->vars.sc[i]);
        if (tau) {
            c = tau[w->na] * (*lambda - lp);
            for (i = 0; i < w->na; i++)
                c += tau[i] * (q[w->vars.act[i]] - qp[w->vars.act[i]]) /
                     (w->vars.sc[i] * w->vars.sc[i]);
        } else {
            c = *lambda - lp;
        }
        if (it == 0 || gmax <= o->ftol * scale) {
            /* the yardstick of the tolerance, as in tsg_solve, and the
               verification: the residual on every free coordinate, the
               gauge's included (converged moved coordinates imply the held
               ones' only as far as the gauge fixes the rigid motions) */
            double fmx;
            if (free_residual(w, q, &fmx, &scale) != TSG_OK)
                return -1;
            if (fmx <= o->ftol * scale && fabs(c) <= o->ftol)
                return it;
        }
        if (it == max_it)
            break;
        for (i = 0; i < w->na; i++) {
            row[i] = tau ? tau[i] / (w->vars.sc[i] * w->vars.sc[i]) : 0;
            w->corr.rhs[i] = -w->corr.g[w->vars.act[i]];
        }
        row[w->na] = tau ? tau[w->na] : 1;
        w->corr.rhs[w->na] = -c;
        if (!bordered_solve(w, row))
            return -1;
        for (i = 0; i < w->na; i++)
            if (!(fabs(w->corr.dy[i]) / w->vars.sc[i] <= w->po->max_change))
                return -1;
        {
            /* damped: near a bifurcation the bordered matrix is nearly
               singular and a full step can wander; halve until the residual
               does not grow (the arclength condition is linear, so it holds
               along the step) */
            double t = 1, lam0 = *lambda;
            memcpy(w->corr.qs2, q, w->nq * sizeof *q);
            for (;;) {
                double gnew = 0;
                for (i = 0; i < w->na; i++)
                    q[w->vars.act[i]] = w->corr.qs2[w->vars.act[i]] + t * w->corr.dy[i];
                *lambda = lam0 + t * w->corr.dy[w->na];
                if (evaluate(w, q, *lambda, 0) == TSG_OK) {
                    for (i = 0; i < w->na; i++)
                        gnew = fmax(gnew, fabs(w->corr.g[w->vars.act[i]]) * w->vars.sc[i]);
                    if (gnew <= gmax || t < o->ls_min)
                        break;
                }
                t *= o->ls_shrink;
                if (t < o->ls_min)
                    return -1;
            }
        }
    }
    return -1;
}

static int correct(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                   double lp)
{
    return correct_n(w, q, lambda, tau, qp, lp, w->po->max_corrector);
}

/* The equilibrium at the fixed load factor lambda from q (in/out) once the
   loads that turn in steps have new directions: Newton on the residuals
   with its line search and step limits (src/solvers/newton.c), as tsg_solve solves
   a load step, since the state may move far; the path's own corrector for
   follower loads.  Returns the iterations, or -1. */
static int step_resolve(pw *w, const tsg_model *m, unsigned char *active, double *q,
                        double lambda)
{
    tsg_backend_info info;
    void *ws;
    size_t k;
    tsg_status st;
    double l = lambda, fmx, scale;
    if (w->load.follower)
        return correct_n(w, q, &l, NULL, w->corr.qs, lambda, w->o->max_iter);
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    memset(active, 0, w->nq);
    for (k = 0; k < w->na; k++)
        active[w->vars.act[k]] = 1;
    ws = tsg_backend_newton.alloc(m);
    if (!ws)
        return -1;
    memset(&info, 0, sizeof info);
    st = tsg_backend_newton.solve(m, w->load.lv, active, w->o, ws, q, &info);
    tsg_backend_newton.free(ws);
    /* verified on every free coordinate, the gauge's too */
    if (st == TSG_OK && (free_residual(w, q, &fmx, &scale) != TSG_OK ||
                         !(fmx <= w->o->ftol * scale)))
        st = TSG_ENOCONV;
    return st == TSG_OK ? info.iterations : -1;
}

/* The metric of the motions at q (tsg_motion_metric, the stability
   class's: the displacements of every base and top over the longest
   strut, free of the unit of length; a rotation of the structure about z
   and a relabelling of its struts keep it) on the free coordinates, block
   diagonal by strut: into w->spec.Li its Cholesky factor's inverse L^-1 (G = L
   L^T).  Returns 0 if a pivot is not positive. */
static int motion_metric(pw *w, const double *q)
{
    return tsg_motion_metric_on(w->m, q, w->vars.fr, w->nf, NULL, w->spec.Li) == 0;
}

/* Eigenvalues of the Hessian of Pi at (q, lambda) on the free coordinates
   with the rigid motions projected out, in the metric of the motions
   (motion_metric(), G = L L^T): those of Z^T (L^-1 H L^-T) Z with Z an
   orthonormal basis of the complement of L^T T, T the rigid tangents
   (Householder QR) -- the stiffness per squared displacement, over the
   longest strut.  Free of the gauge held and of the unit of length; a
   symmetry of the structure (a rotation of the bases about z that maps
   struts onto struts) keeps the metric, so its multiple eigenvalues stay
   equal and their mean is insensitive, to first order, to errors of the
   state that break the symmetry (the Hessian on the moved coordinates, the
   gauge held, splits them).  Ascending in w->spec.eval (na of them, energy
   units), eigenvectors L^-T Z y in the columns of w->spec.vec (physical units, on
   the free coordinates).  *index the negative ones, *det_sign the sign of
   the determinant (0 if one is zero by the stability class's test,
   tsg_stab_zero: eig_tol of the state's energy scale).  These are the
   eigenvalues of tsg_stability, the class of tsg_solve's states.  At an
   equilibrium the inertia is that of the Hessian on the moved coordinates
   (Sylvester's law). */
static int spectrum(pw *w, const double *q, double lambda, size_t *index, int *det_sign)
{
    const size_t na = w->na, nf = w->nf, k = w->rig.ng, nq = w->nq;
    size_t i, j, a, b, neg = 0, zero = 0;
    double big = 0, escale = 0, zero_at;
    /* a follower load has no potential: the Jacobian is not symmetric and
       its spectrum is no test of stability (no eigenvalue events) */
    if (na == 0 || w->load.follower || evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    if (!motion_metric(w, q))
        return 0;
    /* Hs = L^-1 H L^-T (Zq as scratch, before it holds Q) */
    tsg_motion_congruence(w->spec.Li, w->vars.fr, nf, w->corr.H, nq, w->spec.Zq, w->spec.Hs);
    if (k) {
        /* L^T T: L^T = (L^-1)^-T, so solve (L^-1)^T x = T by back
           substitution on the block-triangular L^-1 */
        tsg_rigid_tangents(w->m, q, w->rig.rigid, w->rig.T);
        for (j = 0; j < k; j++)
            for (i = nf; i-- > 0;) {
                double sum = w->rig.T[w->vars.fr[i] * k + j];
                for (a = i + 1; a < w->vars.b1[i]; a++)
                    sum -= w->spec.Li[a * nf + i] * w->rig.Tq[a * k + j];
                w->rig.Tq[i * k + j] = sum / w->spec.Li[i * nf + i];
            }
        if (tsg_qr(w->rig.Tq, nf, k, w->rig.qrtau, w->spec.Zq, w->rig.Rq) != 0)
            return 0;
    } else {
        for (i = 0; i < nf; i++)
            for (j = 0; j < nf; j++)
                w->spec.Zq[i * nf + j] = i == j;
    }
    /* Z is columns k.. of Zq: Mz = Hs Z, then Z^T Mz, symmetrised */
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (j = 0; j < nf; j++)
                sum += w->spec.Hs[i * nf + j] * w->spec.Zq[j * nf + k + a];
            w->spec.Mz[i * na + a] = sum;
        }
    for (a = 0; a < na; a++)
        for (b = 0; b <= a; b++) {
            double s1 = 0, s2 = 0;
            for (i = 0; i < nf; i++) {
                s1 += w->spec.Zq[i * nf + k + a] * w->spec.Mz[i * na + b];
                s2 += w->spec.Zq[i * nf + k + b] * w->spec.Mz[i * na + a];
            }
            w->spec.Ha[a * na + b] = w->spec.Ha[b * na + a] = 0.5 * (s1 + s2);
        }
    if (tsg_symm_eigen(w->spec.Ha, na, w->spec.eval, w->spec.evec, w->spec.ew) != 0)
        return 0;
    /* vec = L^-T Z y: first Z y into Mz, then L^-T */
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (b = 0; b < na; b++)
                sum += w->spec.Zq[i * nf + k + b] * w->spec.evec[b * na + a];
            w->spec.Mz[i * na + a] = sum;
        }
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (j = i; j < w->vars.b1[i]; j++)
                sum += w->spec.Li[j * nf + i] * w->spec.Mz[j * na + a];
            w->spec.vec[i * na + a] = sum;
        }
    /* zero as the stability class decides it (tsg_stab_zero): eig_tol of
       the state's energy scale, plus the eigensolver's round-off */
    for (i = 0; i < na; i++)
        big = fmax(big, fabs(w->spec.eval[i]));
    if (tsg_stab_energy(w->m, w->load.lv, q, &escale) != TSG_OK)
        return 0;
    zero_at = tsg_stab_zero(w->o->eig_tol, escale, big, na);
    for (i = 0; i < na; i++) {
        if (fabs(w->spec.eval[i]) <= zero_at)
            zero++;
        else if (w->spec.eval[i] < 0)
            neg++;
    }
    *index = neg;
    *det_sign = zero ? 0 : (neg % 2 ? -1 : 1);
    return 1;
}

/* ------------------------------------------------------------- storage */

static tsg_path_point *push_point(tsg_path_result *r, pw *w, const double *q, double lambda,
                                  int iters, double h)
{
    tsg_path_point *p;
    if (r->np == r->capp) {
        size_t cap = r->capp ? 2 * r->capp : 64;
        tsg_path_point *np = realloc(r->pts, cap * sizeof *np);
        if (!np)
            return NULL;
        r->pts = np, r->capp = cap;
    }
    p = &r->pts[r->np];
    memset(p, 0, sizeof *p);
    p->q = malloc(w->nq * sizeof *p->q);
    if (!p->q)
        return NULL;
    memcpy(p->q, q, w->nq * sizeof *q);
    p->load_factor = lambda;
    p->corrector_iter = iters;
    p->h = h;
    p->arclength = r->np ? r->pts[r->np - 1].arclength + h : 0;
    p->branch = r->branch;
    evaluate(w, q, lambda, 0);
    if (w->load.follower)
        p->pi = NAN; /* no potential */
    else
        tsg_energy(w->m, w->load.lv, q, &p->pi, NULL, NULL);
    if ((w->fl && w->fl->non ? floor_residual(w, q, &p->residual_max, &p->residual_scale)
                             : free_residual(w, q, &p->residual_max, &p->residual_scale)) !=
        TSG_OK)
        p->residual_max = NAN;
    {
        int oom = 0;
        p->top_up = floor_copy(w, &oom);
        if (oom) {
            free(p->q);
            return NULL;
        }
    }
    if (spectrum(w, q, lambda, &p->index, &p->det_sign))
        p->min_eig = w->spec.eval[0];
    else
        p->min_eig = NAN;
    if (w->load.follower)
        p->index = 0, p->det_sign = jacobian_det_sign(w, q, lambda);
    r->np++;
    return p;
}

static tsg_event *push_event(tsg_path_result *r, pw *w, tsg_event_kind kind, const double *q,
                             double lambda)
{
    tsg_event *e;
    if (r->ne == r->cape) {
        size_t cap = r->cape ? 2 * r->cape : 16;
        tsg_event *ne = realloc(r->ev, cap * sizeof *ne);
        if (!ne)
            return NULL;
        r->ev = ne, r->cape = cap;
    }
    e = &r->ev[r->ne];
    memset(e, 0, sizeof *e);
    e->q = malloc(w->nq * sizeof *e->q);
    if (!e->q)
        return NULL;
    memcpy(e->q, q, w->nq * sizeof *q);
    e->kind = kind;
    e->load_factor = lambda;
    e->point = r->np ? r->np - 1 : 0;
    e->arclength = r->np ? r->pts[r->np - 1].arclength : 0;
    e->branch = r->branch;
    e->branch_from = r->branch_from;
    if (w->fl && w->fl->non) {
        int oom = 0;
        evaluate(w, q, lambda, 0);
        floor_push(w, q);
        e->top_up = floor_copy(w, &oom);
        if (oom) {
            free(e->q);
            return NULL;
        }
    }
    r->ne++;
    return e;
}

/* Ends the path at (q, lambda) with a loss-of-convergence event; the caller
   writes the message.  Returns 0 if out of memory. */
static int stop_unconverged(tsg_path_result *r, pw *w, const double *q, double lambda)
{
    if (!push_event(r, w, TSG_EVENT_NO_CONVERGENCE, q, lambda))
        return 0;
    r->status = TSG_ENOCONV;
    return 1;
}

/* -------------------------------------------------------------- events */


/* Contact event functions (tsg_contact.h) at q into v: v[i n + j] for
   struts i < j, the distance of their axes minus two strut radii; then
   v[n n + l n + j] for tie l and a strut j it does not end on, the distance
   of the tie from the strut's axis minus one radius (other entries are left
   alone).  Segment distances are continuous in q, so a sign change brackets
   the touch. */
static void contact_all(pw *w, const double *q, double *v)
{
    const size_t n = w->n, nt = tsg_model_nties(w->m);
    double *E = w->ev.pe, *A = w->ev.pa;
    size_t i, j;
    tsg_model_points(w->m, q, E, A);
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++)
            v[i * n + j] =
                tsg_segment_distance(E + 3 * i, A + 3 * i, E + 3 * j, A + 3 * j, NULL, NULL) -
                2 * w->ev.radius;
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(w->m, i);
        const double *p = (t->end1 == TSG_TOP ? A : E) + 3 * t->strut1;
        const double *r = (t->end2 == TSG_TOP ? A : E) + 3 * t->strut2;
        for (j = 0; j < n; j++)
            if (j != t->strut1 && j != t->strut2)
                v[n * n + i * n + j] =
                    tsg_segment_distance(p, r, E + 3 * j, A + 3 * j, NULL, NULL) - w->ev.radius;
    }
}

/* The event function at q: a tie's extension, a top's height, the mean of
   the span eigenvalues from the which-th smallest on, or a contact distance
   minus its threshold. */
static double event_value(pw *w, ef_kind kind, size_t which, size_t span, const double *q,
                          double lambda)
{
    if (kind == EF_STRUTS || kind == EF_TIE) {
        /* locating (beside a corrector, cheap): the third block of cv */
        double *v = w->ev.cv + 2 * (w->n * w->n + tsg_model_nties(w->m) * w->n);
        contact_all(w, q, v);
        return v[(kind == EF_TIE ? w->n * w->n : 0) + which];
    }
    if (kind == EF_DET)
        return jacobian_det_scaled(w, q, lambda);
    if (kind == EF_TURN) /* oriented along the bracket's near end, w->ev.tlo */
        return tangent(w, q, lambda, w->ev.tlo, w->tan.tturn) ? w->tan.tturn[w->na] : NAN;
    if (kind == EF_SLACK) {
        tsg_model_tie_lengths(w->m, q, w->ev.tl);
        return w->ev.tl[which] - tsg_model_tie(w->m, which)->free_length;
    }
    if (kind == EF_GROUND)
        return tsg_model_length(w->m, which) * cos(q[TSG_QPS * which + TSG_Q_EPS]) *
               cos(q[TSG_QPS * which + TSG_Q_BETA]);
    if (kind == EF_CHART) /* a held strut turning to lie along x */
        return cos(q[TSG_QPS * which + TSG_Q_BETA]);
    if (kind == EF_LIFT) {
        /* the floor's push on a held top, times the longest strut: work */
        evaluate(w, q, lambda, 0);
        return floor_push(w, q) == TSG_OK ? w->fl->up[which] * w->lmax : NAN;
    }
    {
        /* several eigenvalues crossing together (a symmetric pair): their
           mean, smooth through the crossing where the smallest of them is
           not, and insensitive to first order to the corrector's errors
           that break the symmetry (they split the pair, +d and -d) */
        size_t index, k;
        int ds;
        double sum = 0;
        if (!spectrum(w, q, lambda, &index, &ds) || which + span > w->na)
            return NAN;
        for (k = 0; k < span; k++)
            sum += w->spec.eval[which + k];
        return sum / (double)span;
    }
}

/* Compares event function (kind, which) at the points (q0, l0) and (q1, l1),
   an arclength h apart: a bound reached (the function from positive to zero
   or below) or, for an eigenvalue or the tangent's load component, a sign
   change either way.  If so fills
   *pk, with its arclength by linear interpolation, and counts it in *nc. */
static void consider_values(event_pick *pk, size_t *nc, ef_kind kind, size_t which, double a,
                            double b, double h)
{
    if (!isfinite(a) || !isfinite(b))
        return;
    if (kind == EF_EIG || kind == EF_TURN || kind == EF_DET || kind == EF_CHART
            ? (a > 0) == (b > 0)
                                                            : !(a > 0 && b <= 0))
        return;
    memset(pk, 0, sizeof *pk);
    pk->s = h * a / (a - b), pk->kind = kind, pk->which = which, pk->fa = a, pk->fb = b;
    pk->span = 1;
    (*nc)++;
}

static void consider(pw *w, event_pick *pk, size_t *nc, ef_kind kind, size_t which,
                     size_t span, const double *q0, double l0, const double *q1, double l1,
                     double h)
{
    size_t before = *nc;
    consider_values(pk, nc, kind, which, event_value(w, kind, which, span, q0, l0),
                    event_value(w, kind, which, span, q1, l1), h);
    if (*nc > before)
        pk->span = span;
}

/* Whether eigenvalues which..which+span-1 of the last spectrum() are equal
   to eig_tol of the largest: the multiple eigenvalue of a symmetry.  Not
   the zero test: a state known to the corrector's tolerance gives a
   Hessian known to some relative accuracy, and its eigenvalues each to that
   accuracy times the largest (Weyl); a pair split by that much (1e-9 of the
   largest on Example 1's path) is still the symmetry's. */
static int cluster(const pw *w, size_t which, size_t span)
{
    double big = 0;
    size_t i;
    for (i = 0; i < w->na; i++)
        big = fmax(big, fabs(w->spec.eval[i]));
    return w->spec.eval[which + span - 1] - w->spec.eval[which] <= w->o->eig_tol * big;
}

/* Corrector iterations allowed while locating, as a multiple of max_corrector,
   regula falsi iterations, and how many times a step with a fold or a
   crossing in it is halved when one of its events is not located. */
#define LOCATE_RETRIES 4
#define LOCATE_CORRECTOR_FACTOR 8
#define LOCATE_MAX_ITER 200

/* Locates the zero of an event function between the path point (q0, l0),
   with tangent tau0, and the point an arclength h1 further, where the
   function has the values f0 and f1 of opposite signs: regula falsi
   (Illinois) on the arclength, each trial corrected onto the path.  The
   state at the event goes to qout, its load factor to *lout.  Returns 1 if
   located to event_tol. */
static int locate(pw *w, ef_kind kind, size_t which, size_t span, const double *q0,
                  double l0, const double *tau0, double h1, double f0, double f1, double *qout,
                  double *lout, double *sout)
{
    /* the bracket's near end (s0) is kept as a state on the path with its own
       tangent: each trial is predicted from there, so the correction is small
       and stays on the branch even next to a bifurcation */
    double s0 = 0, s1 = h1, lam0 = l0, lam1 = l0 + h1 * tau0[w->na];
    double *qlo = w->ev.qlo, *tlo = w->ev.tlo, s_off = 0;
    int side = 0, it, off_branch = 0;
    size_t i;
    memcpy(qlo, q0, w->nq * sizeof *q0);
    memcpy(tlo, tau0, (w->na + 1) * sizeof *tau0);
    memcpy(qout, q0, w->nq * sizeof *q0);
    *lout = l0;
    *sout = 0;
    for (it = 0; it < LOCATE_MAX_ITER; it++) {
        double s = (s0 * f1 - s1 * f0) / (f1 - f0), lam, f, lpred;
        if (!(s > s0 && s < s1) || off_branch)
            s = off_branch ? s0 + 0.5 * (s_off - s0) : 0.5 * (s0 + s1);
        off_branch = 0;
        memcpy(w->corr.qs, qlo, w->nq * sizeof *qlo);
        for (i = 0; i < w->na; i++)
            w->corr.qs[w->vars.act[i]] += (s - s0) * tlo[i];
        lam = lam0 + (s - s0) * tlo[w->na];
        memcpy(w->corr.qt, w->corr.qs, w->nq * sizeof *w->corr.qt);
        /* near a bifurcation the bordered matrix is nearly singular and
           Newton converges linearly: allow it more iterations here */
        lpred = lam;
        if (correct_n(w, w->corr.qt, &lam, tlo, w->corr.qs, lam,
                      LOCATE_CORRECTOR_FACTOR * w->po->max_corrector) < 0)
            return 0;
        {
            /* a correction longer than the prediction's step went to
               another branch (where branches meet, the arclength plane cuts
               several): a trial nearer the bracket's near end instead */
            double dc = (lam - lpred) * (lam - lpred);
            for (i = 0; i < w->na; i++)
                dc += (w->corr.qt[w->vars.act[i]] - w->corr.qs[w->vars.act[i]]) *
                      (w->corr.qt[w->vars.act[i]] - w->corr.qs[w->vars.act[i]]) /
                      (w->vars.sc[i] * w->vars.sc[i]);
            if (sqrt(dc) > s - s0) {
                off_branch = 1, s_off = s;
                continue;
            }
        }
        f = event_value(w, kind, which, span, w->corr.qt, lam);
        if (!isfinite(f))
            return 0;
        if (kind == EF_EIG && span > 1 && !cluster(w, which, span)) {
            /* the eigenvalues that cross together split: the corrector
               left the branch for the one crossing it (next to a
               bifurcation both meet the arclength plane); a trial nearer
               the bracket's near end, where the branches lie further apart
               than the prediction's error */
            off_branch = 1, s_off = s;
            continue;
        }
        memcpy(qout, w->corr.qt, w->nq * sizeof *w->corr.qt);
        *lout = lam;
        *sout = s;
        if ((f > 0) == (f0 > 0)) {
            s0 = s, f0 = f, lam0 = lam;
            memcpy(qlo, w->corr.qt, w->nq * sizeof *qlo);
            if (!tangent(w, qlo, lam0, tlo, w->ev.tau1s))
                return 0;
            memcpy(tlo, w->ev.tau1s, (w->na + 1) * sizeof *tlo);
            if (side == -1)
                f1 *= 0.5;
            side = -1;
        } else {
            s1 = s, f1 = f, lam1 = lam;
            if (side == 1)
                f0 *= 0.5;
            side = 1;
        }
        /* located in the load factor and in the arclength: at a fold the
           load factor is stationary and would be met long before the state */
        if ((fabs(lam1 - lam0) <= w->po->event_tol * fmax(1.0, fabs(lam)) &&
             s1 - s0 <= w->po->event_tol * fmax(1.0, s1)) ||
            f == 0)
            return 1;
    }
    return 0;
}

/* A descent-Newton minimisation of Pi at load factor lambda from qout
   (in/out), on the free coordinates with the rigid motions projected out
   (spectrum()'s eigenvectors, so no gauge is held): the Hessian shifted to
   be positive definite, a line search on Pi.  Returns 1 if it ends at a
   minimum (verified on every free coordinate); *pi_out and *cls then, or at
   the equilibrium it ends at, its Pi and class. */
static int descend(pw *w, double lambda, double *qout, double *pi_out, tsg_stab_class *cls)
{
    const size_t na = w->na, nf = w->nf;
    double pi, *d = w->corr.qs; /* nf: the step, physical units */
    size_t i, k, index;
    int it, ds;
    for (it = 0; it < w->po->snap_max_iter; it++) {
        double gmax = 0, scale, shift, gd = 0, t = 1, big = 0, fmx;
        if (!spectrum(w, qout, lambda, &index, &ds))
            return 0;
        for (k = 0; k < TSG_LV * w->n; k++)
            w->load.lv[k] = lambda * w->load.lv1[k];
        tsg_energy(w->m, w->load.lv, qout, &pi, w->corr.g, NULL);
        if (free_residual(w, qout, &fmx, &scale) != TSG_OK)
            return 0;
        for (i = 0; i < nf; i++) /* in tsg_residual's units */
            gmax = fmax(gmax, fabs(w->corr.g[w->vars.fr[i]]) * w->vars.scf[i]);
        for (i = 0; i < na; i++)
            big = fmax(big, fabs(w->spec.eval[i]));
        if (fmx <= w->o->ftol * scale) {
            *pi_out = pi;
            *cls = index ? TSG_STAB_SADDLE : (ds == 0 ? TSG_STAB_SINGULAR : TSG_STAB_MINIMUM);
            return index == 0 && ds != 0;
        }
        /* in the scaled coordinates, with u_k = S^-1 v_k orthonormal:
           d = -S sum_k u_k (u_k . S g) / (e_k + shift), every e_k + shift > 0 */
        shift =
            w->spec.eval[0] < w->o->eig_tol * big ? -w->spec.eval[0] + w->o->eig_tol * big : 0;
        memset(d, 0, nf * sizeof *d);
        for (k = 0; k < na; k++) {
            double ug = 0;
            for (i = 0; i < nf; i++)
                ug += w->spec.vec[i * na + k] * w->corr.g[w->vars.fr[i]];
            for (i = 0; i < nf; i++)
                d[i] -= w->spec.vec[i * na + k] * ug / (w->spec.eval[k] + shift);
        }
        for (i = 0; i < nf; i++) {
            gd += w->corr.g[w->vars.fr[i]] * d[i];
            if (fabs(d[i]) / w->vars.scf[i] * t > w->po->max_change)
                t = w->po->max_change * w->vars.scf[i] / fabs(d[i]);
        }
        for (;;) {
            double pit, gnew = 0;
            int ok;
            memcpy(w->corr.qt, qout, w->nq * sizeof *qout);
            for (i = 0; i < nf; i++)
                w->corr.qt[w->vars.fr[i]] += t * d[i];
            ok = tsg_energy(w->m, w->load.lv, w->corr.qt, &pit, w->corr.g1, NULL) == TSG_OK;
            for (i = 0; ok && i < nf; i++)
                gnew = fmax(gnew, fabs(w->corr.g1[w->vars.fr[i]]) * w->vars.scf[i]);
            /* descent on Pi (Armijo); once the Hessian is positive definite,
               Newton's steps may be judged by the gradient instead (next to
               the minimum Pi's round-off would stall the Armijo test) */
            if (ok && (pit <= pi + w->o->ls_armijo * t * gd ||
                       (shift == 0 && index == 0 && gnew < gmax))) {
                memcpy(qout, w->corr.qt, w->nq * sizeof *qout);
                break;
            }
            t *= w->o->ls_shrink;
            if (t < w->o->ls_min)
                return 0;
        }
    }
    return 0;
}

/* The snap-through from a fold: from q nudged along the critical direction
   v, first to the side where Pi is lower, a descent to a minimum of Pi at
   the same load (descend()); if that side leads to no minimum (next to a
   fold Pi is flat to third order along v, and round-off can pick the side
   that leads back to the fold), the other side. */
static double shape_distance(pw *w, const double *qa, const double *qb);

static int snap_through(pw *w, const double *qf, double lambda, const double *v, double *qout,
                        double *pi_out, tsg_stab_class *cls, int *turns, double *turn_pi)
{
    const size_t nf = w->nf;
    double pip, pim, d = w->po->nudge;
    size_t i, k;
    int side;
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    memcpy(w->corr.qt, qf, w->nq * sizeof *qf);
    memcpy(qout, qf, w->nq * sizeof *qf);
    for (i = 0; i < nf; i++) {
        w->corr.qt[w->vars.fr[i]] += d * v[w->vars.fr[i]];
        qout[w->vars.fr[i]] -= d * v[w->vars.fr[i]];
    }
    if (tsg_energy(w->m, w->load.lv, w->corr.qt, &pip, NULL, NULL) != TSG_OK ||
        tsg_energy(w->m, w->load.lv, qout, &pim, NULL, NULL) != TSG_OK)
        return 0;
    for (side = 0; side < 2; side++) {
        const double sg = (pip < pim) == (side == 0) ? 1 : -1;
        memcpy(qout, qf, w->nq * sizeof *qf);
        for (i = 0; i < nf; i++)
            qout[w->vars.fr[i]] += sg * d * v[w->vars.fr[i]];
        /* a minimum within the nudge of the fold's shape is none to snap
           to: the stable state just before the fold (located to event_tol,
           it lies about its square root away), or the fold's shape again
           after a full turn of a strut (moments work over each turn) */
        if (descend(w, lambda, qout, pi_out, cls)) {
            double pf = NAN;
            if (shape_distance(w, qout, qf) > d)
                return 1;
            tsg_energy(w->m, w->load.lv, qf, &pf, NULL, NULL);
            if (*pi_out < pf - w->o->ftol * fabs(pf)) {
                *turns = 1;
                *turn_pi = *pi_out - pf;
            }
        }
    }
    return 0;
}

/* Fills the eigen-event details at the located state: the eigenvector of
   eigenvalue k (spectrum()), unit in the metric of the motions; |H v| / |H|
   and the load alignment |dg/dlambda . v| / |dg/dlambda| in that metric too
   (free of the unit of length). */
static void eigen_details(pw *w, tsg_event *e, size_t k, const tsg_path_point *before,
                          const tsg_path_point *after)
{
    const size_t nf = w->nf, na = w->na;
    size_t index, i, j;
    int ds;
    double hv = 0, hn = 0, gl = 0, gv = 0;
    e->eigvec = calloc(w->nq, sizeof *e->eigvec);
    if (!e->eigvec || !spectrum(w, e->q, e->load_factor, &index, &ds))
        return;
    e->value = w->spec.eval[k];
    for (i = 0; i < nf; i++)
        e->eigvec[w->vars.fr[i]] = w->spec.vec[i * na + k];
    /* in the metric's coordinates: u = Z y (w->spec.Mz), Hs u, |Hs|_F, and
       dg/dlambda there, L^-1 g1 */
    for (i = 0; i < nf; i++) {
        double sum = 0, gi = 0;
        for (j = 0; j < nf; j++) {
            double h = w->spec.Hs[i * nf + j];
            sum += h * w->spec.Mz[j * na + k];
            hn += h * h;
            gi += w->spec.Li[i * nf + j] * w->corr.g1[w->vars.fr[j]];
        }
        hv += sum * sum;
        gl += gi * gi;
        gv += gi * w->spec.Mz[i * na + k];
    }
    e->hv_residual = sqrt(hv) / sqrt(hn);
    e->load_alignment = gl > 0 ? fabs(gv) / sqrt(gl) : 0;
    e->det_sign_before = before->det_sign;
    e->det_sign_after = after->det_sign;
    e->index_before = before->index;
    e->index_after = after->index;
}

/* Outcomes of step_events(). */
enum { EV_NONE = 0, EV_FOUND = 1, EV_JUMPED = 2, EV_STOP = 3, EV_LOOP = 4, EV_NOSNAP = 5,
       EV_FLOOR = 6, EV_RETRY = 7, EV_LIFT = 8, EV_CHART = 9 };

/* Whether the snap-through's target e->snap_q is physically valid: every
   top at or above the floor (to active_tol of the longest strut), no two
   struts closer than two radii, no tie within a radius of a strut
   (tsg_contact_check, radius contact_radius times the longest strut). */
static void snap_validity(pw *w, tsg_event *e)
{
    tsg_contact_report cr;
    size_t j;
    e->snap_min_z = HUGE_VAL;
    for (j = 0; j < w->n; j++) /* A_z = Ls cos eps cos beta (eq. 3.7) */
        e->snap_min_z = fmin(e->snap_min_z, tsg_model_length(w->m, j) *
                                                cos(e->snap_q[TSG_QPS * j + TSG_Q_EPS]) *
                                                cos(e->snap_q[TSG_QPS * j + TSG_Q_BETA]));
    e->snap_touching = w->ev.radius > 0 &&
                       tsg_contact_check(w->m, e->snap_q, w->ev.radius, &cr) == TSG_OK &&
                       cr.touching;
    e->snap_valid = e->snap_min_z >= -w->o->active_tol * w->lmax && !e->snap_touching;
}

/* A fold or bifurcation of a path with follower loads, at the located
   state e->q: the null vector v of the Jacobian, unit -- at a fold the
   tangent's state part (J v = 0 where the tangent's load component is
   zero), at a bifurcation the right singular vector of the least singular
   value -- with |J v| / |J| on the moved coordinates and the signs of det of
   the tangent stiffness on either side.  There is no index (no potential),
   no load alignment (the left null vector of a non-symmetric J is not v)
   and no snap-through: the state a structure snaps to under a
   non-conservative load is a question of its dynamics.  Returns 0 if out of
   memory. */
static int follower_critical(pw *w, tsg_event *e, ef_kind kind, const tsg_path_point *before,
                             const tsg_path_point *after)
{
    const size_t na = w->na;
    size_t i, j;
    double nv = 0, hv = 0, hn = 0;
    e->eigvec = calloc(w->nq, sizeof *e->eigvec);
    if (!e->eigvec)
        return 0;
    e->det_sign_before = before->det_sign;
    e->det_sign_after = after->det_sign;
    e->load_alignment = NAN;
    e->hv_residual = NAN;
    if (kind == EF_TURN) {
        if (!tangent(w, e->q, e->load_factor, w->ev.tlo, w->tan.tturn))
            return 1;
        for (i = 0; i < na; i++)
            nv += w->tan.tturn[i] * w->tan.tturn[i];
        nv = sqrt(nv);
        if (!(nv > 0))
            return 1;
        for (i = 0; i < na; i++)
            e->eigvec[w->vars.act[i]] = w->tan.tturn[i] / nv;
    } else {
        /* SVD of the na x na Jacobian: A = U S V^T, V's last column */
        if (na == 0 || evaluate(w, e->q, e->load_factor, 1) != TSG_OK)
            return 1;
        for (i = 0; i < na; i++)
            for (j = 0; j < na; j++)
                w->spec.Ha[i * na + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
        if (tsg_svd(w->spec.Ha, na, na, w->spec.evec, w->spec.eval, w->corr.dy) != 0)
            return 1;
        for (i = 0; i < na; i++)
            e->eigvec[w->vars.act[i]] = w->spec.evec[i * na + na - 1];
    }
    /* |J v| / |J| with J evaluated again at e->q */
    if (evaluate(w, e->q, e->load_factor, 1) != TSG_OK)
        return 1;
    for (i = 0; i < na; i++) {
        double sum = 0;
        for (j = 0; j < na; j++) {
            double h = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
            sum += h * e->eigvec[w->vars.act[j]];
            hn += h * h;
        }
        hv += sum * sum;
    }
    e->hv_residual = sqrt(hv / hn);
    return 1;
}

static void state_stability(pw *w, const double *q, double lambda, tsg_stab_class *cls,
                            size_t *index);

/* Builds event e at the located state: which struts or ties, the value of
   its function (span: of an eigenvalue event, how many eigenvalues cross
   together), Pi, the stability there, and for an eigenvalue (or a
   conservative fold found by the load factor turning back: the eigenvalue
   nearest zero) the details. */
static void fill_event(pw *w, tsg_path_result *r, tsg_event *e, ef_kind kind, size_t which,
                       size_t span)
{
    double ev_pi;
    e->point = r->np - 2;
    e->which = which;
    if (kind == EF_STRUTS || kind == EF_TIE) {
        e->which = which / w->n;
        e->other = which % w->n;
        e->threshold = kind == EF_STRUTS ? 2 * w->ev.radius : w->ev.radius;
    }
    if (kind == EF_EIG) {
        eigen_details(w, e, which, &r->pts[r->np - 2], &r->pts[r->np - 1]);
        if (span > 1)
            e->value = event_value(w, kind, which, span, e->q, e->load_factor);
    } else if (kind == EF_TURN && !w->load.follower) {
        size_t index, k, best = 0;
        int ds;
        if (spectrum(w, e->q, e->load_factor, &index, &ds)) {
            for (k = 1; k < w->na; k++)
                if (fabs(w->spec.eval[k]) < fabs(w->spec.eval[best]))
                    best = k;
            eigen_details(w, e, best, &r->pts[r->np - 2], &r->pts[r->np - 1]);
        }
    } else {
        e->value = event_value(w, kind, which, 1, e->q, e->load_factor);
    }
    state_stability(w, e->q, e->load_factor, &e->state_class, &e->state_index);
    evaluate(w, e->q, e->load_factor, 0);
    if (w->load.follower)
        ev_pi = NAN; /* no potential */
    else
        tsg_energy(w->m, w->load.lv, e->q, &ev_pi, NULL, NULL);
    e->pi = ev_pi;
}

/* At a bifurcation, the first point of the crossing branch: predicted along
   the null vector v from the bifurcation point (qb, lb), corrected, and
   oriented toward increasing load.  Into w->ev.qnew, w->ev.lnew, w->tan.tau; returns 1
   on success. */
static int switch_branch(pw *w, const double *qb, double lb, const double *v)
{
    size_t i;
    double nrm, l1 = lb, *q1 = w->ev.qnew;
    for (i = 0; i < w->na; i++)
        w->tan.tau[i] = v[w->vars.act[i]];
    w->tan.tau[w->na] = 0;
    nrm = scaled_norm(w, w->tan.tau);
    for (i = 0; i <= w->na; i++)
        w->tan.tau[i] /= nrm;
    memcpy(q1, qb, w->nq * sizeof *q1);
    for (i = 0; i < w->na; i++)
        q1[w->vars.act[i]] += w->po->h_start * w->tan.tau[i];
    memcpy(w->corr.qs, q1, w->nq * sizeof *q1);
    if (correct(w, q1, &l1, w->tan.tau, w->corr.qs, lb) < 0 ||
        !tangent(w, q1, l1, w->tan.tau, w->tan.tau1))
        return 0;
    if (w->tan.tau1[w->na] < 0) /* go on toward increasing load */
        for (i = 0; i <= w->na; i++)
            w->tan.tau1[i] = -w->tan.tau1[i];
    memcpy(w->tan.tau, w->tan.tau1, (w->na + 1) * sizeof *w->tan.tau);
    w->ev.lnew = l1;
    return 1;
}

/* The largest difference, over the longest strut, of the distances between
   any two of the bases and tops of states qa and qb: zero when they differ
   by a rigid motion. */
static double shape_distance(pw *w, const double *qa, const double *qb)
{
    const size_t n = w->n;
    double *Pa = w->ev.shp, *Pb = w->ev.shp + 6 * n, d = 0; /* 2n points each */
    size_t i, j;
    tsg_model_points(w->m, qa, Pa, Pa + 3 * n);
    tsg_model_points(w->m, qb, Pb, Pb + 3 * n);
    for (i = 0; i < 2 * n; i++)
        for (j = i + 1; j < 2 * n; j++) {
            double da = 0, db = 0;
            size_t k;
            for (k = 0; k < 3; k++) {
                da += (Pa[3 * i + k] - Pa[3 * j + k]) * (Pa[3 * i + k] - Pa[3 * j + k]);
                db += (Pb[3 * i + k] - Pb[3 * j + k]) * (Pb[3 * i + k] - Pb[3 * j + k]);
            }
            d = fmax(d, fabs(sqrt(da) - sqrt(db)));
        }
    return d / w->lmax;
}

/* An earlier fold event at the fold e just located: the path has come
   round to a fold it passed before (a closed loop: a snap-through back onto
   a branch already followed), the same state up to a rigid motion (the
   gauge may have changed since).  Located to event_tol in the arclength, a
   fold's state is known to about its square root (the load factor is
   quadratic in the arclength there), in longest struts.  Returns 1 if so. */
static int repeated_fold(pw *w, const tsg_path_result *r, const tsg_event *e)
{
    const double tol = sqrt(w->po->event_tol);
    size_t k;
    for (k = 0; k + 1 < r->ne; k++) {
        const tsg_event *f = &r->ev[k];
        if (f->kind == TSG_EVENT_FOLD &&
            fabs(f->load_factor - e->load_factor) <= tol * fmax(1.0, fabs(e->load_factor)) &&
            shape_distance(w, f->q, e->q) <= tol)
            return 1;
    }
    return 0;
}

/* The kind of event of an event function; an eigenvalue's is a fold if the
   load factor turned back in its step. */
static tsg_event_kind event_kind(ef_kind kind, int turned)
{
    switch (kind) {
    case EF_SLACK: return TSG_EVENT_SLACK;
    case EF_GROUND: return TSG_EVENT_GROUND;
    case EF_STRUTS: return TSG_EVENT_STRUT_CONTACT;
    case EF_TIE: return TSG_EVENT_TIE_CONTACT;
    case EF_TURN: return TSG_EVENT_FOLD;
    case EF_DET: return TSG_EVENT_BIFURCATION;
    case EF_LIFT: return TSG_EVENT_LIFTOFF;
    case EF_CHART: return TSG_EVENT_NO_CONVERGENCE;
    case EF_EIG: break;
    }
    return turned ? TSG_EVENT_FOLD : TSG_EVENT_BIFURCATION;
}

static int by_located_arclength(const void *x, const void *y)
{
    const event_pick *a = x, *b = y;
    if (a->sl != b->sl)
        return (a->sl > b->sl) - (a->sl < b->sl);
    if (a->kind != b->kind)
        return (a->kind > b->kind) - (a->kind < b->kind);
    return (a->which > b->which) - (a->which < b->which);
}

/* The class of the state q at lambda: from the Hessian's spectrum on the
   moved coordinates (conservative loads only). */
static void state_stability(pw *w, const double *q, double lambda, tsg_stab_class *cls,
                            size_t *index)
{
    int ds;
    *cls = TSG_STAB_UNKNOWN;
    *index = 0;
    if (w->load.follower || !spectrum(w, q, lambda, index, &ds))
        return;
    *cls = ds == 0 ? TSG_STAB_SINGULAR : *index ? TSG_STAB_SADDLE : TSG_STAB_MINIMUM;
}

/* The events between the accepted path point (q, lambda), tangent w->tan.tau,
   and the new point (q1, l1) an arclength hs further, tangent w->tan.tau1: every
   event function that reaches its bound (or eigenvalue that crosses zero,
   or load factor that turns back) is located, and the events are stored in
   the order of their located arclength, after the new point is stored after
   the last path point.  A fold with a snap-through (after_fold jump) or a
   bifurcation with branch_new ends the list: the events after it in the
   step lie on the branch it leaves, and the path goes on from the new
   state, put in w->ev.qnew, w->ev.lnew, w->tan.tau (EV_JUMPED).  Returns EV_NONE
   (nothing stored), EV_FOUND, EV_JUMPED, EV_STOP (the path ends at a fold
   of a follower load), EV_LOOP (the path came back to a fold it passed
   before), or -1 (out of memory). */
static int step_events(pw *w, tsg_path_result *r, const tsg_path_point *prev, const double *q,
                       double lambda, const double *q1, double l1, int it, double hs)
{
    const tsg_model *m = w->m;
    const size_t n = w->n, nt = tsg_model_nties(m), nq = w->nq;
    event_pick *c = w->ev.cand;
    size_t nc = 0, i, j, index1, k;
    int ds1, turned = (w->tan.tau[w->na] > 0) != (w->tan.tau1[w->na] > 0), eig = 0,
             out = EV_FOUND;
    double *buf, s0 = prev->arclength;
    for (i = 0; i < nt; i++)
        consider(w, &c[nc], &nc, EF_SLACK, i, 1, q, lambda, q1, l1, hs);
    for (i = 0; i < n; i++)
        if (w->fl && w->fl->on[i]) {
            /* on the floor: the push reaching zero, or the strut turning
               to lie along x (cos beta = 0), where its push does no work
               on any of the joint's angles and cannot be told (the push
               passes through infinity there, which is no lift-off) */
            const size_t before = nc;
            consider(w, &c[nc], &nc, EF_CHART, i, 1, q, lambda, q1, l1, hs);
            if (nc == before)
                consider(w, &c[nc], &nc, EF_LIFT, i, 1, q, lambda, q1, l1, hs);
        } else
            consider(w, &c[nc], &nc, EF_GROUND, i, 1, q, lambda, q1, l1, hs);
    if (w->ev.radius > 0) {
        /* every contact function at both points, the geometry once each;
           those at q are the last step's at its new point, unless the path
           jumped since */
        double *va = w->ev.cv, *vb = w->ev.cv + n * n + nt * n;
        if (!w->ev.cv_fresh)
            contact_all(w, q, va);
        contact_all(w, q1, vb);
        for (i = 0; i < n; i++)
            for (j = i + 1; j < n; j++)
                consider_values(&c[nc], &nc, EF_STRUTS, i * n + j, va[i * n + j],
                                vb[i * n + j], hs);
        for (i = 0; i < nt; i++)
            for (j = 0; j < n; j++)
                if (j != tsg_model_tie(m, i)->strut1 && j != tsg_model_tie(m, i)->strut2)
                    consider_values(&c[nc], &nc, EF_TIE, i * n + j, va[n * n + i * n + j],
                                    vb[n * n + i * n + j], hs);
    }
    if (spectrum(w, q1, l1, &index1, &ds1) && index1 != prev->index) {
        /* the eigenvalues that cross: numbers prev->index.. going negative,
           or numbers index1.. coming back positive; several together (a
           symmetric pair) by their mean when they are equal at both ends
           to eig_tol, one by one otherwise */
        size_t lo = index1 > prev->index ? prev->index : index1;
        size_t span = index1 > prev->index ? index1 - prev->index : prev->index - index1;
        if (!(span > 1 && cluster(w, lo, span) && spectrum(w, q, lambda, &i, &ds1) &&
              cluster(w, lo, span)))
            span = 1;
        consider(w, &c[nc], &nc, EF_EIG, lo, span, q, lambda, q1, l1, hs);
        eig = nc > 0 && c[nc - 1].kind == EF_EIG;
    }
    if (w->load.follower) {
        /* a limit point: the load factor turns back; or, with the load going
           on, the tangent stiffness singular: a bifurcation */
        if (turned)
            consider_values(&c[nc], &nc, EF_TURN, 0, w->tan.tau[w->na], w->tan.tau1[w->na], hs);
        else
            consider(w, &c[nc], &nc, EF_DET, 0, 1, q, lambda, q1, l1, hs);
        eig = nc > 0 && c[nc - 1].kind == EF_DET;
    } else if (turned && !eig) {
        /* the load factor turns back with no eigenvalue changing sign (one
           that touches zero and comes back): a fold all the same, the limit
           point test of AUTO and MATCONT */
        consider_values(&c[nc], &nc, EF_TURN, 0, w->tan.tau[w->na], w->tan.tau1[w->na], hs);
    }
    /* the path goes on from q1 unless an event below makes it jump */
    memcpy(w->ev.cv, w->ev.cv + n * n + nt * n, (n * n + nt * n) * sizeof *w->ev.cv);
    w->ev.cv_fresh = w->ev.radius > 0;
    if (nc == 0)
        return EV_NONE;
    /* every event located from the step's start, then taken in path order */
    buf = malloc(nc * nq * sizeof *buf);
    if (!buf)
        return -1;
    for (k = 0; k < nc; k++) {
        c[k].q = buf + k * nq;
        if (c[k].kind == EF_EIG && w->ev.start_turns && r->np == 1) {
            /* the first step from a start that turns freely at zero load:
               the eigenvalue that changes sign is the turn's, zero at the
               start by that freedom -- the start is where the loaded branch
               crosses the family of turned unloaded states */
            memcpy(c[k].q, q, nq * sizeof *q);
            c[k].ok = 1, c[k].ll = lambda, c[k].sl = 0;
            continue;
        }
        c[k].ok = locate(w, c[k].kind, c[k].which, c[k].span, q, lambda, w->tan.tau, hs, c[k].fa,
                         c[k].fb, c[k].q, &c[k].ll, &c[k].sl);
        if (!c[k].ok) {
            if ((turned || eig) && hs > 2 * w->po->h_min && w->ev.retries < LOCATE_RETRIES) {
                /* not located in a step with a fold or a crossing in it,
                   where the trials' correctors can land on another branch:
                   the step is taken again, half as long (not for a kink of
                   the equations, a cable at its free length, which smaller
                   steps make harder for the corrector) */
                free(buf);
                w->ev.cv_fresh = 0;
                w->ev.retries++;
                return EV_RETRY;
            }
            /* reported at the point after it */
            memcpy(c[k].q, q1, nq * sizeof *q1);
            c[k].ll = l1, c[k].sl = hs;
        }
    }
    qsort(c, nc, sizeof *c, by_located_arclength);
    /* the point after the events stays on the path */
    if (!push_point(r, w, q1, l1, it, hs)) {
        free(buf);
        return -1;
    }
    for (k = 0; k < nc && out == EV_FOUND; k++) {
        tsg_event *e = push_event(r, w, event_kind(c[k].kind, turned), c[k].q, c[k].ll);
        if (!e) {
            out = -1;
            break;
        }
        e->located = c[k].ok;
        e->arclength = s0 + c[k].sl;
        fill_event(w, r, e, c[k].kind, c[k].which, c[k].span);
        memcpy(w->ev.tlo, w->tan.tau, (w->na + 1) * sizeof *w->ev.tlo);
        if (w->load.follower && (c[k].kind == EF_TURN || c[k].kind == EF_DET) &&
            !follower_critical(w, e, c[k].kind, &r->pts[r->np - 2], &r->pts[r->np - 1])) {
            out = -1;
            break;
        }
        if (c[k].kind == EF_GROUND && w->fl) {
            /* solver.ground: the floor holds the top from here
               (path_events: floor_switch) */
            out = EV_FLOOR;
            break;
        }
        if (c[k].kind == EF_LIFT) {
            out = EV_LIFT; /* the top leaves the floor (floor_switch) */
            break;
        }
        if (c[k].kind == EF_CHART) {
            out = EV_CHART;
            break;
        }
        if (e->kind == TSG_EVENT_FOLD && repeated_fold(w, r, e)) {
            out = EV_LOOP;
            break;
        }
        if (c[k].kind == EF_TURN && w->load.follower) {
            if (w->po->after_fold == TSG_AFTER_FOLD_JUMP) {
                out = EV_STOP; /* no potential: nothing to snap to */
                break;
            }
            r->branch++, r->branch_from = e->load_factor;
            continue;
        }
        if (e->kind == TSG_EVENT_FOLD && e->eigvec) {
            e->snap_q = malloc(nq * sizeof *e->snap_q);
            if (!e->snap_q) {
                out = -1;
                break;
            }
            /* with tops held on the floor the snap would have to keep the
               floor as a constraint, which the descent does not: none */
            e->snap = w->fl && w->fl->non
                          ? 0
                          : snap_through(w, e->q, e->load_factor, e->eigvec, e->snap_q,
                                         &e->snap_pi, &e->snap_class, &e->snap_turns,
                                         &e->snap_turn_pi);
            if (e->snap) {
                for (i = 0; i < nq; i++)
                    e->snap_max_jump = fmax(e->snap_max_jump, fabs(e->snap_q[i] - e->q[i]));
                snap_validity(w, e);
            }
            if (w->po->after_fold == TSG_AFTER_FOLD_JUMP && !(e->snap && e->snap_valid)) {
                /* nothing to go on from: no stable state, or one that is
                   not physically valid */
                out = EV_NOSNAP;
                break;
            }
            if (e->snap) {
                if (w->po->after_fold == TSG_AFTER_FOLD_JUMP) {
                    /* continue from the stable state it snaps to (the
                       gauge as the snap left it, chosen there) */
                    memcpy(w->ev.qnew, e->snap_q, nq * sizeof *w->ev.qnew);
                    w->ev.lnew = e->load_factor;
                    r->branch++, r->branch_from = e->load_factor;
                    if (gauge_check(w, w->ev.qnew, NULL) < 0 ||
                        !push_point(r, w, w->ev.qnew, w->ev.lnew, 0, 0) ||
                        !tangent(w, w->ev.qnew, w->ev.lnew, NULL, w->tan.tau)) {
                        out = -1;
                        break;
                    }
                    w->ev.cv_fresh = 0;
                    out = EV_JUMPED;
                    break;
                }
            }
            r->branch++, r->branch_from = e->load_factor;
        }
        if (e->kind == TSG_EVENT_BIFURCATION && w->po->branch_new && e->eigvec &&
            switch_branch(w, e->q, e->load_factor, e->eigvec)) {
            r->branch++, r->branch_from = e->load_factor;
            if (!push_point(r, w, w->ev.qnew, w->ev.lnew, 0, w->po->h_start))
                out = -1;
            else
                out = EV_JUMPED;
            w->ev.cv_fresh = 0;
            break;
        }
    }
    if (out > EV_FOUND && k < nc) {
        /* the events located at the state of the one that ends the list
           (a symmetric structure meets several bounds there at once: the
           flat state of a mirror-symmetric prism is a fold and the tops'
           floor together) are reported with it: within the square root of
           event_tol of it in every scaled coordinate (as repeated_fold()
           compares folds; the arclength, measured through each location's
           own sequence of trials, agrees only to the steps' curvature) */
        const tsg_event *f = &r->ev[r->ne - 1];
        const size_t after = f->point, branch = f->branch;
        const double from = f->branch_from, near = sqrt(w->po->event_tol);
        const double *qf = c[k].q;
        for (j = k + 1; j < nc; j++) {
            tsg_event *e;
            double d = 0;
            size_t i2;
            if (c[j].kind == EF_EIG || c[j].kind == EF_TURN || c[j].kind == EF_DET || !c[j].ok)
                continue;
            for (i2 = 0; i2 < w->na; i2++)
                d = fmax(d, fabs(c[j].q[w->vars.act[i2]] - qf[w->vars.act[i2]]) / w->vars.sc[i2]);
            if (!(d <= near))
                continue;
            e = push_event(r, w, event_kind(c[j].kind, turned), c[j].q, c[j].ll);
            if (!e) {
                out = -1;
                break;
            }
            e->located = c[j].ok;
            e->arclength = s0 + c[j].sl;
            fill_event(w, r, e, c[j].kind, c[j].which, 1);
            e->point = after, e->branch = branch, e->branch_from = from;
        }
    }
    free(buf);
    return out;
}


/* ---------------------------------------------------------------- path */

/* The work of the load at factor 1 (lv1) on the start q turned by theta
   about the z axis, Pi(no load) - Pi(lv1) (Pi is linear in the load), and
   if torque is not NULL its derivative along the turn: the load's moment
   about z there (the work's gradient along the turn's tangent).  qt, g (4n)
   and T (4n) are scratch. */
static double turned_work(const tsg_model *m, const double *lv1, const double *zero,
                          const double *q, double theta, double *qt, double *g, double *T,
                          double *torque)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    double p0 = NAN, p1 = NAN;
    size_t i;
    tsg_model_rigid_motion(m, q, theta, 0, 0, qt);
    tsg_energy(m, zero, qt, &p0, torque ? g : NULL, NULL);
    if (torque) {
        tsg_rigid_tangents(m, qt, 4u, T);
        *torque = 0;
        for (i = 0; i < nq; i++)
            *torque += g[i] * T[i];
    }
    tsg_energy(m, lv1, qt, &p1, torque ? g : NULL, NULL);
    if (torque)
        for (i = 0; i < nq; i++)
            *torque -= g[i] * T[i];
    return p0 - p1;
}

/* Samples of the turn of the start, and the bisection steps on the moment
   about z (each halves the bracket: 60 take 10 degrees below 1e-17 rad). */
#define TURN_SAMPLES 72
#define TURN_BISECTIONS 60

/* The start of a structure free to turn about z at zero load whose load
   takes that freedom away (horizontal forces, moments): at zero load every
   turn of the start is an equilibrium, and under the load only those where
   its moment about z vanishes stay near one.  The path starts from such a
   turn: the start itself if its moment about z is zero (to sym_tol of the
   work's range over the turns), otherwise the turn of largest work (least
   Pi at small load: where the structure turns to as the load comes on),
   found by bisection on the moment between the samples next to the largest.
   q (in/out); qt, g, T (4n each) scratch; returns the turn, in radians. */
static double align_start(const tsg_model *m, const tsg_options *o, const double *lv1,
                          const double *zero, double *q, double *qt, double *g, double *T)
{
    const double step = 2 * M_PI / TURN_SAMPLES;
    double wmax = -HUGE_VAL, wmin = HUGE_VAL, best = 0, torque, a, b;
    int k;
    for (k = 0; k < TURN_SAMPLES; k++) {
        double wk = turned_work(m, lv1, zero, q, k * step, qt, g, T, NULL);
        if (wk > wmax)
            wmax = wk, best = k * step;
        wmin = fmin(wmin, wk);
    }
    turned_work(m, lv1, zero, q, 0, qt, g, T, &torque);
    if (!(wmax > wmin) || fabs(torque) <= o->sym_tol * (wmax - wmin))
        return 0;
    /* the moment is positive before the largest work, negative after */
    a = best - step, b = best + step;
    for (k = 0; k < TURN_BISECTIONS; k++) {
        double c = 0.5 * (a + b);
        turned_work(m, lv1, zero, q, c, qt, g, T, &torque);
        if (torque > 0)
            a = c;
        else
            b = c;
    }
    best = 0.5 * (a + b);
    tsg_model_rigid_motion(m, q, best, 0, 0, q);
    return best;
}

/* ------------------------------------------------------------ the driver */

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
    double *q, *q1;      /* the current point; the trial point (nq each) */
    double *T;           /* 3 nq: the rigid tangents of the start */
    unsigned char *active; /* nq: step_resolve's mask */
    pw_floor fl;         /* solver.ground: the tops the floor holds */
    double lambda, h;    /* the current load factor; the next step's length */
    size_t stepwise;     /* loads that turn in steps (at each s/N) */
    tsg_status st;       /* a failure's status (TSG_ENOMEM, ...) */
} path_run;

/* What one load step leaves the driver to do. */
enum { STEP_ON, STEP_END, STEP_FAIL };

/* Set-up: the checks on entry (tsg_driver_check, tsg_path_options_check),
   the options resolved, the run's buffers and result, and the refusal of
   slots.  TSG_OK, or the status with msg saying why. */
static tsg_status path_setup(path_run *run, const tsg_problem *p, const tsg_path_options *po,
                             char *msg, size_t msglen)
{
    size_t i;
    tsg_path_result *r;
    if (!p)
        return tsg_driver_check(p, msg, msglen);
    if (tsg_path_options_check(po, msg, msglen) != TSG_OK ||
        tsg_driver_check(p, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    run->p = p;
    run->po = *po;
    if (run->po.event_tol == 0)
        run->po.event_tol = p->options.event_tol;
    run->m = p->model;
    run->o = &p->options;
    run->nq = TSG_QPS * tsg_model_nstruts(run->m);
    run->q = calloc(run->nq, sizeof *run->q);
    run->q1 = calloc(run->nq, sizeof *run->q1);
    run->T = calloc(3 * run->nq, sizeof *run->T);
    run->active = calloc(run->nq, 1);
    run->r = r = calloc(1, sizeof *r);
    if (!run->q || !run->q1 || !run->T || !run->active || !r)
        return TSG_ENOMEM;
    r->model = tsg_model_copy(run->m);
    if (!r->model)
        return TSG_ENOMEM;
    r->follower = tsg_model_nfollower(run->m) > 0;
    for (i = 0; i < run->nq; i++)
        if (isfinite(tsg_model_lower(run->m)[i]) || isfinite(tsg_model_upper(run->m)[i])) {
            /* a slot is a bound: the path would go through its walls */
            tsg_say(msg, msglen, "strut %zu's base is in a slot: tensegrity path does not "
                    "follow bounds (tensegrity solve with a minimiser does)", i / TSG_QPS + 1);
            return TSG_EINVAL;
        }
    for (i = 0; i < tsg_model_nloads(run->m); i++) {
        const tsg_load *l = tsg_model_load(run->m, i);
        run->stepwise += l->kind == TSG_LOAD_TURNING && l->follow == TSG_FOLLOW_STEPS;
    }
    return TSG_OK;
}

/* The rigid motions of the load at factor 1 into *rigid, and the start
   turned to where the load leaves it if it turns freely at zero load only
   (align_start; *turns set).  TSG_EINVAL if a net horizontal force meets
   bases free to slide that way. */
static tsg_status path_rigid(path_run *run, unsigned *rigid, int *turns, char *msg,
                             size_t msglen)
{
    const size_t n = tsg_model_nstruts(run->m), nq = run->nq;
    double *lv1 = calloc(2 * TSG_LV * n, sizeof *lv1), *zero = lv1 + TSG_LV * n;
    unsigned rigid0;
    tsg_status st = TSG_OK;
    if (!lv1)
        return TSG_ENOMEM;
    /* the load at factor 1; a turning load that follows in steps (the
       thesis') takes its direction from the start, and from the state at
       each step's load factor s/N on (path_turn_loads) */
    tsg_model_load_vector(run->m, 1.0, run->q, lv1);
    *rigid = tsg_rigid_modes(run->m, lv1, run->o->sym_tol);
    rigid0 = tsg_rigid_modes(run->m, zero, run->o->sym_tol);
    if (rigid0 & ~*rigid & 3u) {
        /* a net horizontal force on a structure free to slide that way */
        tsg_say(msg, msglen, "the load has a net force along %s and every base is free to "
                "slide that way: there is no equilibrium under any load",
                rigid0 & ~*rigid & 1u ? "x" : "y");
        st = TSG_EINVAL;
    } else if (rigid0 & ~*rigid & 4u) {
        /* the structure turns freely at zero load but not under it: the
           start is a branch point (every turn of it an equilibrium), and
           the path leaves it along the load alone from the turn where the
           load's moment about z vanishes */
        run->r->start_turn = align_start(run->m, run->o, lv1, zero, run->q, run->q1,
                                         run->T + nq, run->T + 2 * nq);
        run->r->start_turns = *turns = 1;
    }
    free(lv1);
    return st;
}

/* Start: the problem's start state (tsg_driver_start) checked, its rigid
   motions and their gauge, the workspace, the start made an equilibrium at
   zero load and stored as the first point, and the first tangent. */
static tsg_status path_start(path_run *run, char *msg, size_t msglen)
{
    pw *w = &run->w;
    double yin[4];
    size_t gauge[3], ng;
    unsigned rigid = 0;
    int turns = 0;
    tsg_status st = tsg_driver_start(run->p, run->q, yin, msg, msglen);
    if (st == TSG_OK)
        st = tsg_problem_check_start(run->p, run->q, msg, msglen);
    if (st == TSG_OK)
        st = path_rigid(run, &rigid, &turns, msg, msglen);
    if (st != TSG_OK)
        return st;
    ng = tsg_rigid_gauge(run->m, run->q, rigid, run->T, gauge);
    if (!pw_alloc(w, run->m, rigid, ng))
        return TSG_ENOMEM;
    gauge_set(w, gauge);
    w->o = run->o, w->po = &run->po;
    w->ev.radius = run->o->contact_radius * w->lmax;
    w->ev.start_turns = turns;
    if (run->o->constraints & TSG_CON_GROUND) {
        const size_t n = tsg_model_nstruts(run->m);
        run->fl.orig = run->m;
        run->fl.on = calloc(n, 1);
        run->fl.up = calloc(n, sizeof *run->fl.up);
        run->fl.f0 = calloc(run->nq, sizeof *run->fl.f0);
        run->fl.f1 = calloc(run->nq, sizeof *run->fl.f1);
        if (!run->fl.on || !run->fl.up || !run->fl.f0 || !run->fl.f1)
            return TSG_ENOMEM;
        w->fl = &run->fl;
    }
    tsg_model_load_vector(run->m, 1.0, run->q, w->load.lv1);
    memcpy(w->load.qref, run->q, run->nq * sizeof *run->q);
    /* the start: an equilibrium at lambda = 0 */
    if (correct(w, run->q, &run->lambda, NULL, run->q, 0.0) < 0) {
        tsg_say(msg, msglen, "the start is not an equilibrium at zero load, and Newton could "
                             "not make it one");
        return TSG_ENOCONV;
    }
    if (!push_point(run->r, w, run->q, run->lambda, 0, 0))
        return TSG_ENOMEM;
    if (turns) {
        /* the first step in the load alone (its corrector keeps lambda at
           the predicted load factor): the tangent at the start is not
           defined, the start's turn being free at zero load */
        memset(w->tan.tau, 0, (w->na + 1) * sizeof *w->tan.tau);
        w->tan.tau[w->na] = 1;
    } else if (!tangent(w, run->q, run->lambda, NULL, w->tan.tau)) {
        tsg_say(msg, msglen, "the path cannot start: the system is singular at zero load (no "
                             "stiffness holds the start; give ties, or fix the free coordinates)");
        return TSG_ESINGULAR;
    }
    run->h = run->po.h_start;
    run->r->status = TSG_OK;
    return TSG_OK;
}

/* The path stopped without converging at the current point: r's status
   and message set (fmt with the numbers a and b, or a alone); STEP_END,
   or STEP_FAIL out of memory. */
static int path_unconverged(path_run *run, const char *fmt, double a, double b)
{
    if (!stop_unconverged(run->r, &run->w, run->q, run->lambda)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    snprintf(run->r->message, sizeof run->r->message, fmt, a, b);
    return STEP_END;
}

/* The reasons to stop before a step: the caller's stop function, a gauge
   that no longer fixes the rigid motions, the limit on points.  STEP_ON to
   go on. */
static int path_stop_before(path_run *run)
{
    tsg_path_result *r = run->r;
    if (run->po.progress)
        run->po.progress(run->lambda, r->np, run->po.progress_user);
    if (run->po.stop && run->po.stop(run->po.stop_user)) {
        r->status = TSG_ENOCONV;
        r->interrupted = 1;
        snprintf(r->message, sizeof r->message, "INTERRUPTED at load factor %.10g: the "
                 "path is kept up to there", run->lambda);
        return STEP_END;
    }
    /* the held coordinates must still fix the rigid motions here */
    if (gauge_check(&run->w, run->q, run->w.tan.tau) < 0)
        return path_unconverged(run, "at load factor %.10g no choice of coordinates fixes "
                                     "the rigid motions", run->lambda, 0);
    if (r->np >= run->po.max_points) {
        r->status = TSG_ENOCONV;
        snprintf(r->message, sizeof r->message, "the path reached %zu points at load "
                 "factor %.6g without reaching %.6g", run->po.max_points, run->lambda,
                 run->po.lambda_end);
        return STEP_END;
    }
    return STEP_ON;
}

/* The message of a step's event that ends the path (EV_STOP, EV_NOSNAP,
   EV_FLOOR, EV_LOOP; f the event), and r's status TSG_ENOCONV. */
static void path_event_end(path_run *run, int ev, const tsg_event *f)
{
    tsg_path_result *r = run->r;
    r->status = TSG_ENOCONV;
    if (ev == EV_STOP)
        snprintf(r->message, sizeof r->message,
                 "a fold of the follower load at load factor %.10g: past it there is "
                 "no nearby equilibrium, and without a potential the state the "
                 "structure snaps to is a question of its dynamics (--after-fold "
                 "follow goes on along the branch)", f->load_factor);
    else if (ev == EV_NOSNAP && f->snap)
        snprintf(r->message, sizeof r->message,
                 "at the fold at load factor %.10g the structure snaps through to a "
                 "stable state that is not physically valid (%s%.4g%s): the path "
                 "does not go on from it (--after-fold follow follows the branch "
                 "past the fold%s)", f->load_factor,
                 f->snap_min_z < 0 ? "its lowest top is below the floor, at z = "
                                   : "its lowest top at z = ",
                 f->snap_min_z, f->snap_touching ? "; struts touch" : "",
                 (run->o->constraints & TSG_CON_GROUND) && f->snap_min_z < 0
                     ? "; with solver.ground, tensegrity solve with a minimiser "
                       "finds where it comes to rest on the floor"
                     : "");
    else if (ev == EV_NOSNAP && f->snap_turns)
        snprintf(r->message, sizeof r->message,
                 "at the fold at load factor %.10g the structure snaps through and "
                 "does not settle: struts turn through full turns back to the "
                 "fold's shape with Pi lower by %.6g, the loads working over each "
                 "turn (--after-fold follow follows the branch past the fold)",
                 f->load_factor, -f->snap_turn_pi);
    else if (ev == EV_NOSNAP && run->fl.non)
        snprintf(r->message, sizeof r->message,
                 "at the fold at load factor %.10g, with tops held on the floor, the "
                 "structure snaps through; where it comes to rest with the floor as a "
                 "constraint is not computed by the path (tensegrity solve with a minimiser "
                 "finds it; --after-fold follow follows the branch past the fold)",
                 f->load_factor);
    else if (ev == EV_NOSNAP)
        snprintf(r->message, sizeof r->message,
                 "at the fold at load factor %.10g the structure snaps through, and "
                 "the minimisation of Pi found no stable state to settle in "
                 "(--after-fold follow follows the branch past the fold)",
                 f->load_factor);
    else if (ev == EV_FLOOR)
        snprintf(r->message, sizeof r->message,
                 "the top of strut %zu reaches the floor at load factor %.10g: with "
                 "solver.ground the floor holds it there, a constraint the path does "
                 "not follow (tensegrity solve with a minimiser does)",
                 f->which + 1, f->load_factor);
    else
        snprintf(r->message, sizeof r->message,
                 "the path came back to the fold at load factor %.10g that it passed "
                 "before: it is a closed loop that does not reach load factor %.6g",
                 f->load_factor, run->po.lambda_end);
}

/* The workspace made again for the model m (the problem's, or the held
   one), at q: the same rigid motions with their gauge chosen again, the
   same options, the load at factor 1 and the turning loads' reference
   kept.  Returns 0 out of memory or if no gauge fixes the motions. */
static int pw_remake(path_run *run, const tsg_model *m, const double *q)
{
    pw *w = &run->w;
    const unsigned rigid = w->rig.rigid;
    const double radius = w->ev.radius;
    double *lv1 = malloc(TSG_LV * w->n * sizeof *lv1), *qref = malloc(run->nq * sizeof *qref);
    size_t gauge[3], ng;
    int ok = 0;
    if (!lv1 || !qref)
        goto done;
    memcpy(lv1, w->load.lv1, TSG_LV * w->n * sizeof *lv1);
    memcpy(qref, w->load.qref, run->nq * sizeof *qref);
    pw_free(w);
    memset(w, 0, sizeof *w);
    ng = tsg_rigid_gauge(m, q, rigid, run->T, gauge);
    if (!pw_alloc(w, m, rigid, ng))
        goto done;
    gauge_set(w, gauge);
    w->o = run->o, w->po = &run->po, w->fl = &run->fl;
    w->ev.radius = radius;
    memcpy(w->load.lv1, lv1, TSG_LV * w->n * sizeof *lv1);
    memcpy(w->load.qref, qref, run->nq * sizeof *qref);
    ok = 1;
done:
    free(lv1), free(qref);
    return ok;
}

/* solver.ground at event e: a top reaches the floor (hold 1) or the floor's
   push on a held top reaches zero (hold 0).  Holding: where the strut lies
   turned about the joint's first axis (|cos eps| <= |cos beta|), eps is
   held at +-pi/2 (the strut on the floor, free to turn in it); where it
   lies along x (cos beta = 0) the joint's angles are singular there and
   the path ends, saying so.  Then the workspace is made for the new set of
   held tops, the state corrected at the event's load factor, stored as a
   point (verified with the floor's pushes), and the tangent taken in the
   direction the load factor was going.  STEP_ON, STEP_END or STEP_FAIL. */
static int floor_switch(path_run *run, const tsg_event *e, int hold)
{
    pw *w = &run->w;
    pw_floor *fl = &run->fl;
    tsg_path_result *r = run->r;
    const size_t j = e->which, n = tsg_model_nstruts(fl->orig);
    const double dir = w->tan.tau[w->na] < 0 ? -1.0 : 1.0;
    double *q = run->q, lambda = e->load_factor;
    size_t k;
    memcpy(q, e->q, run->nq * sizeof *q);
    /* the step's point past the event (step_events keeps it) is not a state
       of the constrained path: a top below the floor, or a floor that pulls */
    if (r->np > 1 && e->point == r->np - 2) {
        r->np--;
        free(r->pts[r->np].q);
        free(r->pts[r->np].top_up);
    }
    if (hold) {
        const double ce = cos(q[TSG_QPS * j + TSG_Q_EPS]), cb = cos(q[TSG_QPS * j + TSG_Q_BETA]);
        if (fabs(ce) > fabs(cb)) {
            r->status = TSG_ENOCONV;
            snprintf(r->message, sizeof r->message,
                     "the top of strut %zu reaches the floor at load factor %.10g with the "
                     "strut along x (beta = %.6g deg), where the joint's angles are singular: "
                     "the path cannot hold it on the floor there (tensegrity solve with a "
                     "minimiser finds where it comes to rest)",
                     j + 1, lambda, q[TSG_QPS * j + TSG_Q_BETA] * 180 / M_PI);
            return STEP_END;
        }
        q[TSG_QPS * j + TSG_Q_EPS] = copysign(M_PI / 2, sin(q[TSG_QPS * j + TSG_Q_EPS]));
        fl->on[j] = 1;
    } else {
        fl->on[j] = 0;
    }
    for (fl->non = 0, k = 0; k < n; k++)
        fl->non += fl->on[k];
    tsg_model_free(fl->held);
    fl->held = NULL;
    if (fl->non) {
        fl->held = tsg_model_copy(fl->orig);
        if (!fl->held) {
            run->st = TSG_ENOMEM;
            return STEP_FAIL;
        }
        for (k = 0; k < n; k++)
            if (fl->on[k])
                tsg_model_fix(fl->held, k, tsg_model_fixed(fl->orig, k) | TSG_FIX_EPS);
    }
    run->m = fl->held ? fl->held : fl->orig;
    if (!pw_remake(run, run->m, q)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    if (correct(w, q, &lambda, NULL, q, lambda) < 0 || !tangent(w, q, lambda, NULL, w->tan.tau))
        return path_unconverged(run, hold ? "at load factor %.10g the floor holds the top of "
                                            "strut %.0f, and Newton found no equilibrium so"
                                          : "at load factor %.10g the top of strut %.0f "
                                            "lifts off the floor, and Newton found no "
                                            "equilibrium so",
                                lambda, (double)(j + 1));
    {
        /* the side where the constraint holds: a held top's push grows, a
           released top rises (the event function, a predictor step of
           h_min either way); the load factor's direction if they agree */
        const ef_kind kind = hold ? EF_LIFT : EF_GROUND;
        double f[2];
        int side;
        for (side = 0; side < 2; side++) {
            const double s = (side ? -1 : 1) * run->po.h_min;
            memcpy(run->q1, q, run->nq * sizeof *q);
            for (k = 0; k < w->na; k++)
                run->q1[w->vars.act[k]] += s * w->tan.tau[k];
            f[side] = event_value(w, kind, j, 1, run->q1, lambda + s * w->tan.tau[w->na]);
        }
        if (f[1] > f[0] || (f[1] == f[0] && (w->tan.tau[w->na] < 0 ? -1.0 : 1.0) != dir))
            for (k = 0; k <= w->na; k++)
                w->tan.tau[k] = -w->tan.tau[k];
    }
    if (!push_point(r, w, q, lambda, 0, 0)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    run->lambda = lambda;
    run->h = run->po.h_start;
    w->ev.retries = 0;
    return STEP_ON;
}

/* Events: every event between the point (q, lambda) and the corrected
   trial (q1, l1), found by step_events; it iterations, hs the step's
   arclength.  STEP_ON with *done 1 when the events decided the step
   (a retry, a jump, a stop at an event), *done 0 when the trial is to be
   accepted as it is. */
static int path_events(path_run *run, double l1, int it, double hs, int *done)
{
    pw *w = &run->w;
    tsg_path_result *r = run->r;
    const size_t nq = run->nq;
    int ev = step_events(w, r, &r->pts[r->np - 1], run->q, run->lambda, run->q1, l1, it, hs);
    *done = 1;
    if (ev != EV_RETRY)
        w->ev.retries = 0;
    if (ev < 0) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    if (ev == EV_FLOOR || ev == EV_LIFT)
        return floor_switch(run, &r->ev[r->ne - 1], ev == EV_FLOOR);
    if (ev == EV_CHART) {
        const tsg_event *f = &r->ev[r->ne - 1];
        if (r->np > 1 && f->point == r->np - 2) {
            /* the step's point past it: beyond what the angles can hold */
            r->np--;
            free(r->pts[r->np].q);
            free(r->pts[r->np].top_up);
        }
        r->status = TSG_ENOCONV;
        snprintf(r->message, sizeof r->message,
                 "at load factor %.10g strut %zu, held on the floor, turns to lie along x "
                 "(beta = 90 deg), where the joint's angles cannot carry the floor's push: "
                 "the path ends there (tensegrity solve with a minimiser finds where it "
                 "comes to rest)", f->load_factor, f->which + 1);
        return STEP_END;
    }
    if (ev == EV_STOP || ev == EV_NOSNAP || ev == EV_LOOP) {
        const tsg_path_point *last = &r->pts[r->np - 1];
        size_t j;
        for (j = 0; last->top_up && r->np > 1 && j < w->n; j++)
            if (last->top_up[j] < -fmax(run->o->ftol, run->po.event_tol) *
                                      last->residual_scale / w->lmax) {
                /* the step's point past the events, where the floor would
                   pull on a top (a lift-off the path ends before) */
                r->np--;
                free(r->pts[r->np].q);
                free(r->pts[r->np].top_up);
                break;
            }
        path_event_end(run, ev, &r->ev[r->ne - 1]);
        return STEP_END;
    }
    if (ev == EV_RETRY) {
        run->h = 0.5 * hs;
        return STEP_ON;
    }
    if (ev == EV_JUMPED) {
        /* snapped through a fold, or switched branch: q, lambda and
           the tangent are the new branch's */
        memcpy(run->q, w->ev.qnew, nq * sizeof *run->q);
        run->lambda = w->ev.lnew;
        run->h = run->po.h_start;
        return STEP_ON;
    }
    if (ev == EV_FOUND) {
        memcpy(run->q, run->q1, nq * sizeof *run->q);
        run->lambda = l1;
        memcpy(w->tan.tau, w->tan.tau1, (w->na + 1) * sizeof *w->tan.tau);
        if (run->lambda < 0) {
            r->status = TSG_ENOCONV;
            snprintf(r->message, sizeof r->message, "the path turned back to zero load");
            return STEP_END;
        }
        return STEP_ON;
    }
    *done = 0;
    return STEP_ON;
}

/* At a step's load factor s/N, reached: the turning loads now point as
   the current state says, so it is no longer an equilibrium; corrected at
   the same load factor, as tsg_solve's next step starts from it. */
static int path_turn_loads(path_run *run)
{
    pw *w = &run->w;
    const size_t nq = run->nq;
    double l1;
    int it;
    memcpy(w->load.qref, run->q, nq * sizeof *run->q);
    if (!w->load.follower)
        tsg_model_load_vector(run->m, 1.0, run->q, w->load.lv1);
    memcpy(run->q1, run->q, nq * sizeof *run->q);
    l1 = run->lambda;
    it = step_resolve(w, run->m, run->active, run->q1, run->lambda);
    if (it < 0 || !tangent(w, run->q1, l1, NULL, w->tan.tau))
        return path_unconverged(run, "at load factor %.10g the turning loads took their new "
                                     "directions and Newton found no equilibrium there",
                                run->lambda, 0);
    if (!push_point(run->r, w, run->q1, l1, it, 0)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    memcpy(run->q, run->q1, nq * sizeof *run->q);
    run->h = run->po.h_start;
    return STEP_ON;
}

/* Load step: the predictor (the last step lands on lambda_end, or on the
   next step's load factor, exactly), Newton's corrector, the tangent, the
   events, and the new point stored (verified by push_point) with the next
   step's length. */
static int path_load_step(path_run *run)
{
    pw *w = &run->w;
    const tsg_path_options *po = &run->po;
    const size_t nq = run->nq;
    double *q = run->q, *q1 = run->q1;
    double lp, l1, hs = run->h, lstop = po->lambda_end;
    size_t i;
    int it, final = 0, at_step = 0, rc, done;
    if (run->stepwise) {
        /* the next step's load factor s/N, where the directions of the
           loads that turn in steps are updated, as tsg_solve does */
        const double N = (double)tsg_problem_steps(run->p);
        const double next = (floor(run->lambda * N * (1 + po->event_tol)) + 1) / N;
        if (next < lstop * (1 - po->event_tol)) {
            lstop = next;
            at_step = 1;
        }
    }
    if ((rc = path_stop_before(run)) != STEP_ON)
        return rc;
    lp = run->lambda + hs * w->tan.tau[w->na];
    if (lp > lstop && w->tan.tau[w->na] > 0) {
        hs = (lstop - run->lambda) / w->tan.tau[w->na];
        final = 1;
    }
    memcpy(q1, q, nq * sizeof *q);
    for (i = 0; i < w->na; i++)
        q1[w->vars.act[i]] += hs * w->tan.tau[i];
    l1 = run->lambda + hs * w->tan.tau[w->na];
    memcpy(w->corr.qs, q1, nq * sizeof *q1);
    it = final ? correct(w, q1, &l1, NULL, w->corr.qs, lstop)
               : correct(w, q1, &l1, w->tan.tau, w->corr.qs, l1);
    if (it < 0) {
        run->h = 0.5 * hs;
        if (run->h < po->h_min)
            return path_unconverged(run, "the step fell below %.3g at load factor %.10g: "
                                         "Newton's corrector does not converge beyond it",
                                    po->h_min, run->lambda);
        return STEP_ON;
    }
    if (final) {
        /* the last point was corrected at lambda_end, not on the
           arclength plane: its arclength is its projection on the
           tangent (the events' brackets are measured in it) */
        hs = w->tan.tau[w->na] * (l1 - run->lambda);
        for (i = 0; i < w->na; i++)
            hs += w->tan.tau[i] * (q1[w->vars.act[i]] - q[w->vars.act[i]]) /
                  (w->vars.sc[i] * w->vars.sc[i]);
    }
    if (!tangent(w, q1, l1, w->tan.tau, w->tan.tau1)) {
        run->h = 0.5 * hs;
        return STEP_ON;
    }
    rc = path_events(run, l1, it, hs, &done);
    if (done)
        return rc;
    if (!push_point(run->r, w, q1, l1, it, hs)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    memcpy(q, q1, nq * sizeof *q);
    run->lambda = l1;
    memcpy(w->tan.tau, w->tan.tau1, (w->na + 1) * sizeof *w->tan.tau);
    if (it <= po->easy_iter)
        run->h = fmin(hs * po->grow, po->h_max);
    if (final && at_step)
        return path_turn_loads(run);
    if (final)
        return STEP_END;
    if (run->lambda < 0) {
        run->r->status = TSG_ENOCONV;
        snprintf(run->r->message, sizeof run->r->message, "the path turned back to zero load");
        return STEP_END;
    }
    return STEP_ON;
}

static void path_run_free(path_run *run)
{
    pw_free(&run->w);
    tsg_model_free(run->fl.held);
    free(run->fl.on), free(run->fl.up), free(run->fl.f0), free(run->fl.f1);
    free(run->q), free(run->q1), free(run->T), free(run->active);
}

/* tsg_path: set-up, start, the load steps (each with its events) until
   lambda_end or a stop. */
tsg_status tsg_path(const tsg_problem *p, const tsg_path_options *po, tsg_path_result **out,
                    char *msg, size_t msglen)
{
    path_run run;
    tsg_status st;
    int rc = STEP_ON;

    memset(&run, 0, sizeof run);
    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    st = path_setup(&run, p, po, msg, msglen);
    if (st == TSG_OK)
        st = path_start(&run, msg, msglen);
    while (st == TSG_OK && rc == STEP_ON &&
           run.lambda < run.po.lambda_end * (1 - run.po.event_tol))
        rc = path_load_step(&run);
    if (st == TSG_OK && rc == STEP_FAIL)
        st = run.st;
    if (st != TSG_OK) {
        if (st == TSG_ENOMEM)
            tsg_say(msg, msglen, "out of memory");
        path_run_free(&run);
        tsg_path_result_free(run.r);
        return st;
    }
    path_run_free(&run);
    *out = run.r;
    return run.r->status;
}
