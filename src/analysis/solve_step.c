/* SPDX-License-Identifier: MIT */
/* One load step of tsg_solve (src/analysis/solve_impl.h): the predictor's
   start (the last equilibrium, the secant or the quadratic through the last
   ones), one attempt per start until the verified state converges, the
   check that a Newton step stayed on the branch through the last
   equilibrium, and the gauge chosen anew where it stopped fixing the rigid
   motions. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/solve_impl.h"
#include "core/model_impl.h"
#include "core/problem_impl.h"
#include "tsg_energy.h"

/* The start of a step in w->q: the last equilibrium w->pred.qlast (order 0),
   the secant through it and w->pred.qprev (1), or the quadratic through those
   and w->pred.qprev2 (2), for equal load increments. */
static void extrapolate(solve_ws *w, int order, size_t nq)
{
    size_t i;
    for (i = 0; i < nq; i++) {
        const double q1 = w->pred.qlast[i], q2 = w->pred.qprev[i], q3 = w->pred.qprev2[i];
        w->q[i] = order == 2 ? 3 * q1 - 3 * q2 + q3 : order == 1 ? 2 * q1 - q2 : q1;
    }
}

/* Whether the quadratic extrapolation of the last three equilibria
   (w->pred.qlast, w->pred.qprev, w->pred.qprev2) has a smaller residual norm over the
   active coordinates than the secant from the last two, under the step's
   loads w->lv; w->q is left at the quadratic start and w->pred.gstart holds the
   gradient there.  w->f is scratch. */
static int start_residual_smaller(const tsg_model *m, solve_ws *w, size_t nq)
{
    double norm[2] = { 0, 0 };
    double *g[2] = { w->f, w->pred.gstart };
    size_t i;
    int k;
    /* the secant first, so that w->q is left at the quadratic start, where
       w->pred.gstart is */
    for (k = 0; k < 2; k++) {
        extrapolate(w, k + 1, nq);
        if (tsg_energy_work(m, w->lv, w->q, w->ework, NULL, g[k], NULL) != TSG_OK) {
            norm[k] = HUGE_VAL; /* outside the model */
            continue;
        }
        for (i = 0; i < nq; i++)
            if (w->active[i])
                norm[k] += g[k][i] * g[k][i];
    }
    return norm[1] < norm[0];
}

/* One backend solve of the current step, with the multiplier buffers;
   gradient (may be NULL): dPi/dq at w->q, if the caller has it; `last`: the
   path's last step, whose state Newton polishes (tsg_backend_info). */
static tsg_status backend_step(const tsg_model *m, const tsg_options *o, solve_ws *w,
                               const double *gradient, int last, tsg_backend_info *info)
{
    size_t nc = tsg_constraints_count(m, o->constraints), nq = TSG_QPS * tsg_model_nstruts(m);
    memset(info, 0, sizeof *info);
    memset(w->mn.mult, 0, (nc ? nc : 1) * sizeof *w->mn.mult);
    memset(w->mn.lower, 0, nq * sizeof *w->mn.lower);
    memset(w->mn.upper, 0, nq * sizeof *w->mn.upper);
    info->mult = w->mn.mult;
    info->lower_mult = w->mn.lower;
    info->upper_mult = w->mn.upper;
    info->scale = w->scale_hint; /* the last verified state's yardstick */
    info->residual = w->f;
    info->gradient = gradient;
    info->polish = last;
    return w->be->solve(m, w->lv, w->active, o, w->bws, w->q, info);
}

/* The largest move of a base or a top between the points P1 and P2 (6 n
   numbers each, bases then tops: tsg_model_points), over the longest
   strut. */
static double points_distance(const tsg_model *m, const double *P1, const double *P2)
{
    const size_t n6 = 6 * tsg_model_nstruts(m);
    double d = 0;
    size_t i;
    for (i = 0; i < n6; i++)
        d = fmax(d, fabs(P1[i] - P2[i]));
    return d / tsg_model_longest(m);
}

/* The points of q into P (6 n numbers: bases then tops). */
static const double *points(const tsg_model *m, const double *q, double *P)
{
    tsg_model_points(m, q, P, P + 3 * tsg_model_nstruts(m));
    return P;
}

/* The distance of two states: the largest move of a base or a top, over
   the longest strut (the same whatever the turns of the angles). */
static double state_distance(const tsg_model *m, solve_ws *w, const double *q1, const double *q2)
{
    const size_t n6 = 6 * tsg_model_nstruts(m);
    return points_distance(m, points(m, q1, w->pred.pts), points(m, q2, w->pred.pts + n6));
}

/* Whether the state cur, reached from the extrapolated start w->pred.qstart,
   may lie on another branch than the one through the last equilibrium
   w->pred.qlast: its stability class or index differs from the previous
   state's, or the solve moved it further from the start than the
   extrapolation moved the start from the last equilibrium (the step's
   expected change). */
static int branch_suspect(const tsg_model *m, const tsg_result *r, solve_ws *w, const tsg_step *cur)
{
    const tsg_step *prev = tsg_result_step(r, r->nsteps - 2);
    const size_t n6 = 6 * tsg_model_nstruts(m);
    const double *start;
    if (prev->stab_class != TSG_STAB_UNKNOWN && cur->stab_class != TSG_STAB_UNKNOWN &&
        (prev->stab_class != cur->stab_class || prev->stab_index != cur->stab_index))
        return 1;
    start = points(m, w->pred.qstart, w->pred.pts + 2 * n6);
    return points_distance(m, points(m, cur->q, w->pred.pts), start) >
           points_distance(m, start, points(m, w->pred.qlast, w->pred.pts + n6));
}

/* The state the branch through the last equilibrium w->pred.qlast reaches at
   load factor lambda, followed from lam_prev in two half steps, each from
   the state before, by Newton, into w->pred.qhalf; the loads
   between are the step's own (turning ones in the directions the last
   equilibrium gives them).  Returns 1 if both solves converged. */
static int half_steps(const tsg_model *m, const tsg_options *o, solve_ws *w, double lam_prev,
                      double lambda)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    tsg_backend_info info;
    memcpy(w->pred.qhalf, w->pred.qlast, nq * sizeof *w->pred.qhalf);
    if (tsg_model_load_vector(m, 0.5 * (lam_prev + lambda), w->pred.qlast, w->pred.lvhalf) !=
        TSG_OK)
        return 0;
    memset(&info, 0, sizeof info);
    info.scale = w->scale_hint;
    if (w->be->solve(m, w->pred.lvhalf, w->active, o, w->bws, w->pred.qhalf, &info) != TSG_OK)
        return 0;
    memset(&info, 0, sizeof info);
    info.scale = w->scale_hint;
    return w->be->solve(m, w->lv, w->active, o, w->bws, w->pred.qhalf, &info) == TSG_OK;
}

/* Whether the state cur, reached from the last equilibrium, replaces the
   state set aside (w->pred.qaside): it converged to another equilibrium
   (further than polish_radius), and it is nearer the state that the branch
   reaches when followed in half steps (half_steps).  Without that
   reference the state set aside stands. */
static int fallback_better(const tsg_model *m, const tsg_options *o, solve_ws *w,
                           const tsg_step *cur, double lam_prev, double lambda)
{
    if (!cur->converged || state_distance(m, w, cur->q, w->pred.qaside) <= o->polish_radius ||
        !half_steps(m, o, w, lam_prev, lambda))
        return 0;
    return state_distance(m, w, cur->q, w->pred.qhalf) <
           state_distance(m, w, w->pred.qaside, w->pred.qhalf);
}

/* One attempt at the current step from w->q: the backend, a minimiser's
   cross-check and polish, and the verified state stored in r; *its adds
   the iterations, the state stores all of them so far.  A minimiser that
   stalls next to a saddle is started again once off it (tsg_solve_leave_saddle). */
static tsg_status attempt(tsg_result *r, const tsg_problem *p, solve_ws *w, double lambda,
                          unsigned rigid, const double *gradient, int *its, tsg_backend_info *info)
{
    const tsg_model *m = r->model;
    const tsg_options *o = &p->options;
    const int last = r->nsteps == tsg_problem_steps(p);
    tsg_status bst;
    memcpy(w->pred.qstart, w->q, TSG_QPS * tsg_model_nstruts(m) * sizeof *w->q);
    bst = backend_step(m, o, w, gradient, last, info);
    /* Newton's residual at q serves the verification; a minimiser's
       state is checked (and maybe polished) anew */
    w->f_valid = !w->minimiser && bst == TSG_OK && info->residual_valid;
    w->f_scale = info->scale;
    if (w->minimiser) {
        w->mn.stalled = 0;
        tsg_solve_minimiser_result(m, o, w, rigid, &bst, info);
        if (w->mn.stalled && tsg_solve_leave_saddle(m, o, w)) {
            *its += info->iterations;
            bst = backend_step(m, o, w, NULL, last, info);
            w->mn.stalled = 0;
            tsg_solve_minimiser_result(m, o, w, rigid, &bst, info);
        }
    }
    *its += info->iterations;
    return tsg_solve_store(r, o, w, lambda, rigid, *its, bst, last);
}

/* Takes back the last stored state, to try the step again. */
static void unstore(tsg_result *r, solve_ws *w)
{
    tsg_result_pop(r);
    w->scale_hint = tsg_result_last(r)->residual_scale;
}

void tsg_solve_hold_gauge(const tsg_result *r, solve_ws *w)
{
    tsg_model_active(r->model, r->gauge, r->ngauge, w->active, NULL);
}

/* The order of the predictor at load step s: the last equilibrium (0),
   the secant (1) from step 2 on, the quadratic (2) from step 3 on; a
   minimiser takes the secant: a start closer to an unstable branch is one
   it has further to leave (MMA and CCSAQ then stop short on Example 1,
   docs/solver.md). */
static int predictor_order(const tsg_options *o, const solve_ws *w, size_t s)
{
    return o->predictor == TSG_PREDICT_NONE                                   ? 0
           : s >= 3 && o->predictor == TSG_PREDICT_QUADRATIC && !w->minimiser ? 2
           : s >= 2                                                           ? 1
                                                                              : 0;
}

/* Load step s from the predictor's start (the quadratic extrapolation of
   the last three equilibria, q_s ~ 3 q_{s-1} - 3 q_{s-2} + q_{s-3} for
   equal load increments, if its residual is smaller than the secant's, or
   the secant 2 q_{s-1} - q_{s-2}), then, while the verified state does not
   converge, from the secant and from the last equilibrium itself.  With
   Newton, a converged state that may have jumped to another branch
   (branch_suspect) is set aside and the step solved from the last
   equilibrium, as the thesis did; the state reached from there replaces it
   if fallback_better says so. */
static tsg_status from_predictor(tsg_result *r, const tsg_problem *p, solve_ws *w, size_t s,
                                 double lambda, unsigned rigid, int *its, tsg_backend_info *info)
{
    const tsg_model *m = r->model;
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    int order = predictor_order(&p->options, w, s), have_gradient = 0, aside = 0;
    const tsg_step *cur;
    tsg_status st;
    if (order == 2) {
        have_gradient = start_residual_smaller(m, w, nq);
        order = have_gradient ? 2 : 1;
    }
    for (;; order--) {
        /* the quadratic start and its gradient are where
           start_residual_smaller left them */
        const int given = have_gradient && order == 2;
        if (!given)
            extrapolate(w, order, nq);
        st = attempt(r, p, w, lambda, rigid, given ? w->pred.gstart : NULL, its, info);
        if (st != TSG_OK)
            return st;
        cur = tsg_result_last(r);
        if (order == 0 || aside)
            break;
        if (cur->converged) {
            if (w->minimiser || !branch_suspect(m, r, w, cur))
                break;
            memcpy(w->pred.qaside, cur->q, nq * sizeof *cur->q);
            aside = 1;
            order = 1; /* next: the last equilibrium */
        }
        unstore(r, w);
    }
    if (aside &&
        !fallback_better(m, &p->options, w, cur, (double)(s - 1) / (double)p->steps, lambda)) {
        /* the last equilibrium leads to the same state, or to none nearer
           the branch: the state set aside stands (its solve confirms it at
           once) */
        unstore(r, w);
        memcpy(w->q, w->pred.qaside, nq * sizeof *w->q);
        return attempt(r, p, w, lambda, rigid, NULL, its, info);
    }
    return TSG_OK;
}

/* The branch of the thesis' model for tsg_branch_follow: states q, Newton
   (the method's own, or the one that polishes a minimiser's states) under
   the loads at the load factor (turning ones held from the last
   equilibrium), distances by the bases and tops. */
typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    solve_ws *w;
    void *nws; /* Newton's workspace */
} snap_ctx;

static int snap_solve(void *ctx, double lambda, double *x)
{
    snap_ctx *c = ctx;
    tsg_backend_info info;
    if (tsg_model_load_vector(c->m, lambda, c->w->pred.qlast, c->w->pred.lvhalf) != TSG_OK)
        return 0;
    memset(&info, 0, sizeof info);
    info.scale = c->w->scale_hint;
    return c->w->nb->solve(c->m, c->w->pred.lvhalf, c->w->active, c->o, c->nws, x, &info) == TSG_OK;
}

static double snap_distance(void *ctx, const double *x1, const double *x2)
{
    snap_ctx *c = ctx;
    return state_distance(c->m, c->w, x1, x2);
}

/* Whether Newton can follow the branch: no base held in a slot (bounds
   that only a minimiser keeps). */
static int newton_can_follow(const tsg_model *m)
{
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    size_t i;
    for (i = 0; i < TSG_QPS * tsg_model_nstruts(m); i++)
        if (isfinite(lo[i]) || isfinite(hi[i]))
            return 0;
    return 1;
}

/* Whether the converged state cur at load step s may have left the branch
   of the last equilibrium w->pred.qlast (prev): its stability index
   changed as across a fold (tsg_branch_class_crossed), or it lies further from the
   secant through the last two equilibria, 2 q_{s-1} - q_{s-2} (from step
   2 on), than that secant moved from the last one (the step's expected
   change) and than polish_radius.  w->pred.qhalf is scratch. */
static int left_branch_suspect(const tsg_model *m, const tsg_options *o, solve_ws *w, size_t s,
                               const tsg_step *prev, const tsg_step *cur)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    size_t i;
    if (tsg_branch_class_crossed(prev, cur))
        return 1;
    if (s < 2 || prev->snap_through)
        return 0; /* no secant: none before, or across a snap */
    for (i = 0; i < nq; i++)
        w->pred.qhalf[i] = 2 * w->pred.qlast[i] - w->pred.qprev[i];
    return state_distance(m, w, cur->q, w->pred.qhalf) >
           fmax(state_distance(m, w, w->pred.qhalf, w->pred.qlast), o->polish_radius);
}

/* After load step s at lambda: if its state did not converge, or is
   suspect (left_branch_suspect), the branch of the last equilibrium
   followed to lambda in sub-steps (tsg_branch_follow).  If it ends before,
   the step is a snap-through (an event of the result): a state that
   converged stays the one reached; one that did not is solved again from
   the branch's last state (the method's descent: a minimiser's is the
   structure's snap; if it fails too, the event says so with no state
   after it).  If the branch reaches another state at lambda than a
   minimiser's converged one, the step is solved again from the branch's
   state, which replaces it if the minimiser stays there (within
   polish_radius: it leaves a branch state that is no minimum, and its own
   state then stands); Newton's steps keep the branch by branch_suspect and
   fallback_better, as they did. */
static tsg_status snap_check(tsg_result *r, const tsg_problem *p, solve_ws *w, size_t s,
                             double lambda, unsigned rigid, int *its, tsg_backend_info *info)
{
    const tsg_model *m = r->model;
    const tsg_options *o = &p->options;
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const double lam_prev = (double)(s - 1) / (double)p->steps;
    const tsg_step *prev = tsg_result_step(r, r->nsteps - 2);
    tsg_step *cur = tsg_result_last(r);
    const int failed = !cur->converged;
    snap_ctx c = { m, o, w, NULL };
    tsg_branch b = { nq, NULL, snap_solve, snap_distance };
    tsg_branch_end end;
    double *x;
    int same;
    tsg_status st;
    if (!prev || !prev->converged || cur->constrained || prev->constrained ||
        !newton_can_follow(m) || (!failed && !left_branch_suspect(m, o, w, s, prev, cur)))
        return TSG_OK;
    /* Newton's own workspace, apart from the method's (whose factorisation
       the next step may reuse) */
    if (!(c.nws = w->pws ? w->pws : (w->pws = w->nb->alloc(m))))
        return TSG_ENOMEM;
    b.ctx = &c;
    x = malloc(nq * sizeof *x);
    if (!x)
        return TSG_ENOMEM;
    /* whether the sub-steps' loads at lam_prev are the last equilibrium's
       own (not so for loads that turn in steps) */
    same = prev->lv &&
           tsg_model_load_vector(m, lam_prev, w->pred.qlast, w->pred.lvhalf) == TSG_OK &&
           memcmp(prev->lv, w->pred.lvhalf, TSG_LV * tsg_model_nbodies(m) * sizeof *prev->lv) == 0;
    /* the secant through the state before the last, if it is an
       equilibrium (the start need not be) on the branch (not across a
       snap) */
    st = tsg_branch_follow(&b,
                           s >= 2 && (s >= 3 || tsg_result_step(r, 0)->converged) &&
                                   !prev->snap_through
                               ? w->pred.qprev
                               : NULL,
                           (double)(s - 2) / (double)p->steps, w->pred.qlast, lam_prev, lambda,
                           o->snap_min_step, o->snap_ratio, o->polish_radius, same, x, &end);
    memcpy(w->pred.qaside, cur->q, nq * sizeof *cur->q);
    if (st == TSG_OK && end.unknown) {
        /* nothing known of the branch: the state stands */
    } else if (st == TSG_OK && end.ended) {
        tsg_snap_event e;
        memset(&e, 0, sizeof e);
        if (failed) {
            /* the structure's snap: from the branch's last state */
            unstore(r, w);
            memcpy(w->q, x, nq * sizeof *x);
            st = attempt(r, p, w, lambda, rigid, NULL, its, info);
        }
        cur = st == TSG_OK ? tsg_result_last(r) : NULL;
        e.step = r->nsteps - 1;
        e.from_load_factor = lam_prev, e.to_load_factor = lambda;
        e.lo = end.lo, e.hi = end.hi;
        e.jump = e.pi_before = e.pi_after = NAN;
        e.to_class = TSG_STAB_UNKNOWN;
        if (cur && cur->converged) {
            e.jump = state_distance(m, w, x, cur->q) * tsg_model_longest(m);
            e.pi_after = cur->pi;
            e.to_class = cur->stab_class, e.to_index = cur->stab_index;
            cur->snap_through = 1;
        }
        if (cur && tsg_model_load_vector(m, end.lo, w->pred.qlast, w->pred.lvhalf) == TSG_OK)
            (void)tsg_energy(m, w->pred.lvhalf, x, &e.pi_before, NULL, NULL);
        if (cur)
            st = tsg_result_add_snap(r, &e);
    } else if (st == TSG_OK && !failed && w->minimiser &&
               state_distance(m, w, x, cur->q) > o->polish_radius) {
        /* the branch goes on to another state: the step again from it if
           the method's solve stays there (a minimiser leaves a state that
           is no minimum), else the state reached stands */
        tsg_backend_info binfo;
        memcpy(w->q, x, nq * sizeof *x);
        if (backend_step(m, o, w, NULL, 0, &binfo) == TSG_OK &&
            state_distance(m, w, w->q, x) <= o->polish_radius) {
            unstore(r, w);
            memcpy(w->q, x, nq * sizeof *x);
            st = attempt(r, p, w, lambda, rigid, NULL, its, info);
            cur = st == TSG_OK ? tsg_result_last(r) : NULL;
            if (cur && (!cur->converged || (cur->stab_class != TSG_STAB_UNKNOWN &&
                                            cur->stab_class != TSG_STAB_MINIMUM))) {
                /* a stationary point that is no minimum, where the
                   minimiser stops: its own state stands */
                unstore(r, w);
                memcpy(w->q, w->pred.qaside, nq * sizeof *w->q);
                st = attempt(r, p, w, lambda, rigid, NULL, its, info);
            }
        } else {
            memcpy(w->q, w->pred.qaside, nq * sizeof *w->q);
        }
    }
    free(x);
    return st;
}

tsg_status tsg_solve_step(tsg_result *r, const tsg_problem *p, solve_ws *w, size_t s, double lambda,
                          unsigned rigid, tsg_backend_info *info)
{
    const tsg_model *m = r->model;
    const tsg_options *o = &p->options;
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    int its = 0;
    size_t regauge[3];
    tsg_status st;
    memcpy(w->pred.qlast, w->q, nq * sizeof *w->q);
    st = from_predictor(r, p, w, s, lambda, rigid, &its, info);
    if (st != TSG_OK)
        return st;
    if (!tsg_result_last(r)->converged && r->ngauge &&
        tsg_rigid_gauge_quality(m, w->q, rigid, r->gauge, r->ngauge, w->T) < o->gauge_tol &&
        tsg_rigid_gauge(m, w->q, rigid, w->T, regauge) == r->ngauge) {
        /* a state that still fails where the held coordinates stopped
           fixing the rigid motions (their residuals are then no longer
           implied by the others'): held anew there, and solved on from
           that state */
        memcpy(r->gauge, regauge, sizeof regauge);
        tsg_solve_hold_gauge(r, w);
        unstore(r, w);
        st = attempt(r, p, w, lambda, rigid, NULL, &its, info);
        if (st != TSG_OK)
            return st;
    }
    st = snap_check(r, p, w, s, lambda, rigid, &its, info);
    if (st != TSG_OK)
        return st;
    memcpy(w->pred.qprev2, w->pred.qprev, nq * sizeof *w->q);
    memcpy(w->pred.qprev, w->pred.qlast, nq * sizeof *w->q);
    return TSG_OK;
}
