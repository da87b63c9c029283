/* SPDX-License-Identifier: MIT */
/* Load paths: pseudo-arclength continuation in the load factor lambda
   (Keller), Newton on the bordered system [g(q, lambda); t . (y - y_p)] as
   the corrector, adaptive steps, and the events along the way -- a tie
   reaching its free length, a top reaching the floor, an eigenvalue of the
   Hessian crossing zero (a fold or a bifurcation) -- each located by regula
   falsi on the arclength, with the snap-through after a fold.  This file:
   the result and its storage, the start's turn, the driver's phases and
   tsg_path; the parts are in path_corrector.c, path_events.c, path_fold.c
   and path_floor.c (path_impl.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/driver.h"
#include "analysis/path_impl.h"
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

size_t tsg_path_npoints(const tsg_path_result *r)
{
    return r->np;
}
const tsg_path_point *tsg_path_point_at(const tsg_path_result *r, size_t i)
{
    return i < r->np ? &r->pts[i] : NULL;
}
size_t tsg_path_nevents(const tsg_path_result *r)
{
    return r->ne;
}
const tsg_event *tsg_path_event(const tsg_path_result *r, size_t i)
{
    return i < r->ne ? &r->ev[i] : NULL;
}
const tsg_model *tsg_path_model(const tsg_path_result *r)
{
    return r->model;
}
tsg_status tsg_path_status(const tsg_path_result *r)
{
    return r->status;
}
int tsg_path_conservative(const tsg_path_result *r)
{
    return !r->follower;
}
int tsg_path_start_turn(const tsg_path_result *r, double *theta)
{
    if (theta)
        *theta = r->start_turn;
    return r->start_turns;
}
int tsg_path_interrupted(const tsg_path_result *r)
{
    return r->interrupted;
}
const char *tsg_path_message(const tsg_path_result *r)
{
    return r->message[0] ? r->message : tsg_strerror(r->status);
}

/* ------------------------------------------------------------- storage */

void tsg_path_pop_point(tsg_path_result *r)
{
    r->np--;
    free(r->pts[r->np].q);
    free(r->pts[r->np].top_up);
}

tsg_path_point *tsg_path_point_slot(tsg_path_result *r, const double *q, size_t nq)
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
    p->q = malloc((nq ? nq : 1) * sizeof *p->q);
    if (!p->q)
        return NULL;
    memcpy(p->q, q, nq * sizeof *q);
    return p;
}

tsg_path_point *tsg_path_push_point(tsg_path_result *r, pw *w, const double *q, double lambda,
                                    int iters, double h)
{
    tsg_path_point *p = tsg_path_point_slot(r, q, w->nq);
    if (!p)
        return NULL;
    p->load_factor = lambda;
    p->corrector_iter = iters;
    p->h = h;
    p->arclength = r->np ? r->pts[r->np - 1].arclength + h : 0;
    p->branch = r->branch;
    tsg_path_evaluate(w, q, lambda, 0);
    if (w->load.follower)
        p->pi = NAN; /* no potential */
    else
        tsg_energy(w->m, w->load.lv, q, &p->pi, NULL, NULL);
    if ((w->fl && w->fl->non
             ? tsg_path_floor_residual(w, q, &p->residual_max, &p->residual_scale)
             : tsg_path_free_residual(w, q, &p->residual_max, &p->residual_scale)) != TSG_OK)
        p->residual_max = NAN;
    {
        int oom = 0;
        p->top_up = tsg_path_floor_copy(w, &oom);
        if (oom) {
            free(p->q);
            return NULL;
        }
    }
    if (tsg_path_spectrum(w, q, lambda, &p->index, &p->det_sign))
        /* with sparse matrices the inertia alone (docs/path.md) */
        p->min_eig = w->sp.on ? NAN : w->spec.eval[0];
    else
        p->min_eig = NAN;
    if (w->load.follower)
        p->index = 0, p->det_sign = tsg_path_jacobian_det_sign(w, q, lambda);
    r->np++;
    return p;
}

tsg_event *tsg_path_event_slot(tsg_path_result *r, tsg_event_kind kind, const double *q, size_t nq,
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
    e->q = malloc((nq ? nq : 1) * sizeof *e->q);
    if (!e->q)
        return NULL;
    memcpy(e->q, q, nq * sizeof *q);
    e->kind = kind;
    e->load_factor = lambda;
    e->point = r->np ? r->np - 1 : 0;
    e->arclength = r->np ? r->pts[r->np - 1].arclength : 0;
    e->branch = r->branch;
    e->branch_from = r->branch_from;
    return e;
}

tsg_event *tsg_path_push_event(tsg_path_result *r, pw *w, tsg_event_kind kind, const double *q,
                               double lambda)
{
    tsg_event *e = tsg_path_event_slot(r, kind, q, w->nq, lambda);
    if (!e)
        return NULL;
    if (w->fl && w->fl->non) {
        int oom = 0;
        tsg_path_evaluate(w, q, lambda, 0);
        tsg_path_floor_push(w, q);
        e->top_up = tsg_path_floor_copy(w, &oom);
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
    if (!tsg_path_push_event(r, w, TSG_EVENT_NO_CONVERGENCE, q, lambda))
        return 0;
    r->status = TSG_ENOCONV;
    return 1;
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
            tsg_say(msg, msglen,
                    "strut %zu's base is in a slot: tensegrity path does not "
                    "follow bounds (tensegrity solve with a minimiser does)",
                    i / TSG_QPS + 1);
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
static tsg_status path_rigid(path_run *run, unsigned *rigid, int *turns, char *msg, size_t msglen)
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
        tsg_say(msg, msglen,
                "the load has a net force along %s and every base is free to "
                "slide that way: there is no equilibrium under any load",
                rigid0 & ~*rigid & 1u ? "x" : "y");
        st = TSG_EINVAL;
    } else if (rigid0 & ~*rigid & 4u) {
        /* the structure turns freely at zero load but not under it: the
           start is a branch point (every turn of it an equilibrium), and
           the path leaves it along the load alone from the turn where the
           load's moment about z vanishes */
        run->r->start_turn =
            align_start(run->m, run->o, lv1, zero, run->q, run->q1, run->T + nq, run->T + 2 * nq);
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
    if (!tsg_path_pw_alloc(w, run->m, rigid, ng, tsg_path_use_sparse(run->m, &run->po)))
        return TSG_ENOMEM;
    tsg_path_gauge_set(w, gauge);
    w->o = run->o, w->po = &run->po;
    /* no contact events with sparse matrices (docs/path.md) */
    w->ev.radius = w->sp.on ? 0 : run->o->contact_radius * w->lmax;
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
    if (tsg_path_correct(w, run->q, &run->lambda, NULL, run->q, 0.0) < 0) {
        tsg_say(msg, msglen,
                "the start is not an equilibrium at zero load, and Newton could "
                "not make it one");
        return TSG_ENOCONV;
    }
    if (!tsg_path_push_point(run->r, w, run->q, run->lambda, 0, 0))
        return TSG_ENOMEM;
    if (turns) {
        /* the first step in the load alone (its corrector keeps lambda at
           the predicted load factor): the tangent at the start is not
           defined, the start's turn being free at zero load */
        memset(w->tan.tau, 0, (w->na + 1) * sizeof *w->tan.tau);
        w->tan.tau[w->na] = 1;
    } else if (!tsg_path_tangent(w, run->q, run->lambda, NULL, w->tan.tau)) {
        tsg_say(msg, msglen,
                "the path cannot start: the system is singular at zero load (no "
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
int tsg_path_unconverged(path_run *run, const char *fmt, double a, double b)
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
        snprintf(r->message, sizeof r->message,
                 "INTERRUPTED at load factor %.10g: the "
                 "path is kept up to there",
                 run->lambda);
        return STEP_END;
    }
    /* the held coordinates must still fix the rigid motions here */
    if (tsg_path_gauge_check(&run->w, run->q, run->w.tan.tau) < 0)
        return tsg_path_unconverged(run,
                                    "at load factor %.10g no choice of coordinates fixes "
                                    "the rigid motions",
                                    run->lambda, 0);
    if (r->np >= run->po.max_points) {
        r->status = TSG_ENOCONV;
        snprintf(r->message, sizeof r->message,
                 "the path reached %zu points at load "
                 "factor %.6g without reaching %.6g",
                 run->po.max_points, run->lambda, run->po.lambda_end);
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
                 "follow goes on along the branch)",
                 f->load_factor);
    else if (ev == EV_NOSNAP && run->w.sp.on)
        snprintf(r->message, sizeof r->message,
                 "the path ends at the fold at load factor %.10g: the snap-through is "
                 "not computed for a structure of %zu struts (path option "
                 "sparse_min_struts %d; --after-fold follow follows the branch past the fold)",
                 f->load_factor, tsg_model_nstruts(run->m), run->po.sparse_min_struts);
    else if (ev == EV_NOSNAP && f->snap)
        snprintf(r->message, sizeof r->message,
                 "at the fold at load factor %.10g the structure snaps through to a "
                 "stable state that is not physically valid (%s%.4g%s): the path "
                 "does not go on from it (--after-fold follow follows the branch "
                 "past the fold%s)",
                 f->load_factor,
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

/* Events: every event between the point (q, lambda) and the corrected
   trial (q1, l1), found by tsg_path_step_events; it iterations, hs the step's
   arclength.  STEP_ON with *done 1 when the events decided the step
   (a retry, a jump, a stop at an event), *done 0 when the trial is to be
   accepted as it is. */
static int path_events(path_run *run, double l1, int it, double hs, int *done)
{
    pw *w = &run->w;
    tsg_path_result *r = run->r;
    const size_t nq = run->nq;
    int ev =
        tsg_path_step_events(w, r, &r->pts[r->np - 1], run->q, run->lambda, run->q1, l1, it, hs);
    *done = 1;
    if (ev != EV_RETRY)
        w->ev.retries = 0;
    if (ev < 0) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    if (ev == EV_FLOOR || ev == EV_LIFT)
        return tsg_path_floor_switch(run, &r->ev[r->ne - 1], ev == EV_FLOOR);
    if (ev == EV_CHART) {
        const tsg_event *f = &r->ev[r->ne - 1];
        if (r->np > 1 && f->point == r->np - 2) {
            /* the step's point past it: beyond what the angles can hold */
            tsg_path_pop_point(r);
        }
        r->status = TSG_ENOCONV;
        snprintf(r->message, sizeof r->message,
                 "at load factor %.10g strut %zu, held on the floor, turns to lie along x "
                 "(beta = 90 deg), where the joint's angles cannot carry the floor's push: "
                 "the path ends there (tensegrity solve with a minimiser finds where it "
                 "comes to rest)",
                 f->load_factor, f->which + 1);
        return STEP_END;
    }
    if (ev == EV_STOP || ev == EV_NOSNAP || ev == EV_LOOP) {
        const tsg_path_point *last = &r->pts[r->np - 1];
        size_t j;
        for (j = 0; last->top_up && r->np > 1 && j < w->n; j++)
            if (last->top_up[j] <
                -fmax(run->o->ftol, run->po.event_tol) * last->residual_scale / w->lmax) {
                /* the step's point past the events, where the floor would
                   pull on a top (a lift-off the path ends before) */
                tsg_path_pop_point(r);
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
    it = tsg_path_step_resolve(w, run->m, run->active, run->q1, run->lambda);
    if (it < 0 || !tsg_path_tangent(w, run->q1, l1, NULL, w->tan.tau))
        return tsg_path_unconverged(run,
                                    "at load factor %.10g the turning loads took their new "
                                    "directions and Newton found no equilibrium there",
                                    run->lambda, 0);
    if (!tsg_path_push_point(run->r, w, run->q1, l1, it, 0)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    memcpy(run->q, run->q1, nq * sizeof *run->q);
    run->h = run->po.h_start;
    return STEP_ON;
}

/* Load step: the predictor (the last step lands on lambda_end, or on the
   next step's load factor, exactly), Newton's corrector, the tangent, the
   events, and the new point stored (verified by tsg_path_push_point) with the next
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
    it = final ? tsg_path_correct(w, q1, &l1, NULL, w->corr.qs, lstop)
               : tsg_path_correct(w, q1, &l1, w->tan.tau, w->corr.qs, l1);
    if (it < 0) {
        run->h = 0.5 * hs;
        if (run->h < po->h_min)
            return tsg_path_unconverged(run,
                                        "the step fell below %.3g at load factor %.10g: "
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
    if (!tsg_path_tangent(w, q1, l1, w->tan.tau, w->tan.tau1)) {
        run->h = 0.5 * hs;
        return STEP_ON;
    }
    rc = path_events(run, l1, it, hs, &done);
    if (done)
        return rc;
    if (!tsg_path_push_point(run->r, w, q1, l1, it, hs)) {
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
    tsg_path_pw_free(&run->w);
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
    if (p && po && p->model && tsg_model_is_general(p->model))
        return tsg_path_nodes(p, po, out, msg, msglen);
    st = path_setup(&run, p, po, msg, msglen);
    if (st == TSG_OK)
        st = path_start(&run, msg, msglen);
    while (st == TSG_OK && rc == STEP_ON && run.lambda < run.po.lambda_end * (1 - run.po.event_tol))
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
