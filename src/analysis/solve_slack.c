/* SPDX-License-Identifier: MIT */
/* Where the structure first loses its tensegrity status along tsg_solve's
   load path (src/analysis/solve_impl.h, tsg_result_slack_event): the first
   state with a tie newly at its free length, and the load factor where
   that tie reaches it, located along Newton's unconstrained path from the
   state before. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/solve_impl.h"
#include "tsg_energy.h"

/* min over the ties taut before (taut[i]) of w_i - w0_i at q, and which. */
static double least_extension(const tsg_model *m, const double *q, const unsigned char *taut,
                              double *w, size_t *which)
{
    double best = HUGE_VAL;
    size_t i;
    tsg_model_tie_lengths(m, q, w);
    for (i = 0; i < tsg_model_nties(m); i++)
        if (taut[i] && w[i] - tsg_model_tie(m, i)->free_length < best) {
            best = w[i] - tsg_model_tie(m, i)->free_length;
            *which = i;
        }
    return best;
}

/* Whether q moved from q0 by no more than one Newton iteration may move it
   (tsg_step_cap). */
static int within_newton_step(const tsg_model *m, const tsg_options *o, const double *q0,
                              const double *q)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const double lmax = tsg_model_longest(m);
    size_t i;
    for (i = 0; i < nq; i++)
        if (!(fabs(q[i] - q0[i]) <= tsg_step_cap(o, i, lmax)))
            return 0;
    return 1;
}

/* The search of locate_slack: the bracket [lo, hi] of the load factor with
   the least extensions flo > 0 and fhi <= 0 there, the state qa on the
   taut side, the trial x with its state qt and extension fx. */
typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    solve_ws *w;
    const double *qlo;          /* the state the path is followed from */
    const unsigned char *taut;  /* the ties taut there */
    double *qa, *qt, *len, *lv; /* 4n, 4n, nties, 8n */
    double lo, hi, flo, fhi, x, fx, tol;
    size_t which, wx; /* the least extended ties at lo and at x */
} slack_search;

/* Newton at load factor x from qa into qt (the loads that turn in steps
   held from qlo); the least extension there into s->fx.  Returns 1, 0 if
   Newton failed, -1 if the loads could not be formed. */
static int slack_solve(slack_search *s, double x)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(s->m);
    tsg_backend_info info;
    s->x = x;
    memcpy(s->qt, s->qa, nq * sizeof *s->qt);
    if (tsg_model_load_vector(s->m, x, s->qlo, s->lv) != TSG_OK)
        return -1;
    memset(&info, 0, sizeof info);
    if (s->w->nb->solve(s->m, s->lv, s->w->active, s->o, s->w->pws, s->qt, &info) != TSG_OK)
        return 0;
    s->fx = least_extension(s->m, s->qt, s->taut, s->len, &s->wx);
    return 1;
}

/* Follows Newton's path from (qlo, lo) in sub-steps to the first state
   with a tie at or below its free length, each sub-step halved when Newton
   fails from the last state on the path or moves a coordinate further than
   one of its own iterations may (within_newton_step), so that it stays on
   the branch through qlo rather than landing on another equilibrium of the
   larger load (from the unloaded prism, Newton at the full load of a
   one-step path does).  Returns 1 with the bracket [lo, hi] set, 0 if
   every tie stays taut up to hi or the path cannot be followed. */
static int follow_to_slack(slack_search *s)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(s->m);
    const double end = s->hi;
    double h = s->hi - s->lo;
    for (;;) {
        int solved;
        if (!(h > s->tol))
            return 0; /* the path cannot be followed further */
        solved = slack_solve(s, fmin(s->lo + h, end));
        if (solved < 0)
            return 0;
        if (!solved || !within_newton_step(s->m, s->o, s->qa, s->qt)) {
            h *= 0.5;
            continue;
        }
        if (s->fx <= 0)
            break;
        if (s->x >= end)
            return 0; /* every tie stays taut along Newton's path up to hi */
        s->lo = s->x, s->flo = s->fx, s->which = s->wx;
        memcpy(s->qa, s->qt, nq * sizeof *s->qa);
        h = fmin(2 * h, end - s->lo);
    }
    s->hi = s->x, s->fhi = s->fx;
    return 1;
}

/* Regula falsi (Illinois) on the bracket to event_tol, each solve
   warm-started from the taut side.  Returns 1 if located. */
static int falsi(slack_search *s)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(s->m);
    int side = 0, it;
    for (it = 0; s->fx != 0 && s->hi - s->lo > s->tol; it++) {
        double x;
        if (it == 4 * s->o->max_iter)
            return 0;
        x = (s->lo * s->fhi - s->hi * s->flo) / (s->fhi - s->flo);
        if (!(x > s->lo && x < s->hi))
            x = 0.5 * (s->lo + s->hi);
        if (slack_solve(s, x) <= 0)
            return 0;
        if (s->fx > 0) {
            s->lo = x, s->flo = s->fx;
            s->which = s->wx; /* the tie closest to slack just before the event */
            memcpy(s->qa, s->qt, nq * sizeof *s->qa); /* warm start from the taut side */
            if (side == -1)
                s->fhi *= 0.5;
            side = -1;
        } else {
            s->hi = x, s->fhi = s->fx;
            if (side == 1)
                s->flo *= 0.5;
            side = 1;
        }
    }
    return 1;
}

/* Locates the load factor between lo (state qlo, every tie in `taut` longer
   than its free length) and hi where the first of them reaches its free
   length along Newton's unconstrained path from qlo: the first state with a
   tie at or below its free length brackets the event (follow_to_slack),
   which regula falsi then locates to event_tol (falsi). */
static void locate_slack(const tsg_model *m, const tsg_options *o, solve_ws *w, const double *qlo,
                         double lo, double hi, const unsigned char *taut, tsg_slack_event *ev)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m), nt = tsg_model_nties(m);
    slack_search s;
    memset(&s, 0, sizeof s);
    s.m = m, s.o = o, s.w = w, s.qlo = qlo, s.taut = taut;
    s.lo = lo, s.hi = hi, s.x = hi, s.fx = 1;
    s.tol = o->event_tol * fmax(1.0, fabs(hi));
    s.qa = calloc(nq, sizeof *s.qa), s.qt = calloc(nq, sizeof *s.qt);
    s.len = calloc(nt ? nt : 1, sizeof *s.len);
    s.lv = calloc(TSG_LV * tsg_model_nstruts(m), sizeof *s.lv);
    ev->located = 0;
    ev->load_factor = hi;
    if (!w->pws)
        w->pws = w->nb->alloc(m);
    if (s.qa && s.qt && s.len && s.lv && w->pws) {
        memcpy(s.qa, qlo, nq * sizeof *s.qa);
        s.flo = least_extension(m, s.qa, taut, s.len, &s.which);
        if (s.flo > 0 && follow_to_slack(&s) && falsi(&s)) {
            /* a state exactly at the free length is the event itself */
            ev->located = 1;
            ev->load_factor = s.fx == 0 ? s.x : 0.5 * (s.lo + s.hi);
            ev->tie = s.fx == 0 ? s.wx : s.which;
        }
    }
    free(s.qa);
    free(s.qt);
    free(s.len);
    free(s.lv);
}

tsg_status tsg_solve_slack_event(tsg_result *r, const tsg_options *o, solve_ws *w, double lambda)
{
    const tsg_model *m = r->model;
    const size_t nt = tsg_model_nties(m);
    const tsg_step *prev, *cur = tsg_result_last(r);
    unsigned char *taut;
    size_t k;
    if (r->has_slack_event || !cur->nslack)
        return TSG_OK;
    /* a tie newly at its free length: where along the path? */
    prev = tsg_result_step(r, r->nsteps - 2);
    taut = malloc(nt);
    if (!taut)
        return TSG_ENOMEM;
    for (k = 0; k < nt; k++)
        taut[k] = !prev->slack[k];
    r->has_slack_event = 1;
    r->slack_event.step = r->nsteps - 1;
    r->slack_event.tie = 0;
    for (k = 0; k < nt; k++)
        if (cur->slack[k] && taut[k]) {
            r->slack_event.tie = k;
            break;
        }
    r->slack_event.load_factor = lambda;
    r->slack_event.located = 0;
    if (!prev->nslack && (o->output & TSG_OUTPUT_EVENTS))
        locate_slack(m, o, w, prev->q, prev->load_factor, lambda, taut, &r->slack_event);
    free(taut);
    return TSG_OK;
}
