/* SPDX-License-Identifier: MIT */
/* The floor as a constraint along a path (solver.ground): the floor's push
   on the held tops, the verification of a state it holds, and the switch
   of the held set when a top lands or lifts off. */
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

/* The floor's push on every held top at q under w->load.lv (tsg_path_evaluate()
   sets it) into fl->up: for each held strut j, the force along +z at its
   top that balances its eps equation, from tsg_residual_constrained (the
   verification's residual) without and with a unit push on every held top
   (a push on top j enters strut j's equations only).  Returns the
   status. */
tsg_status tsg_path_floor_push(pw *w, const double *q)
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
   with the floor's pushes of tsg_path_floor_push() as constraint forces, into *fmx
   and its yardstick into *scale. */
tsg_status tsg_path_floor_residual(pw *w, const double *q, double *fmx, double *scale)
{
    pw_floor *fl = w->fl;
    tsg_constraint_forces cf = { NULL, NULL, NULL };
    tsg_status st = tsg_path_floor_push(w, q);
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
double *tsg_path_floor_copy(const pw *w, int *oom)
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
    tsg_path_pw_free(w);
    memset(w, 0, sizeof *w);
    ng = tsg_rigid_gauge(m, q, rigid, run->T, gauge);
    if (!tsg_path_pw_alloc(w, m, rigid, ng, tsg_path_use_sparse(m, &run->po)))
        goto done;
    tsg_path_gauge_set(w, gauge);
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
int tsg_path_floor_switch(path_run *run, const tsg_event *e, int hold)
{
    pw *w = &run->w;
    pw_floor *fl = &run->fl;
    tsg_path_result *r = run->r;
    const size_t j = e->which, n = tsg_model_nstruts(fl->orig);
    const double dir = w->tan.tau[w->na] < 0 ? -1.0 : 1.0;
    double *q = run->q, lambda = e->load_factor;
    size_t k;
    memcpy(q, e->q, run->nq * sizeof *q);
    /* the step's point past the event (tsg_path_step_events keeps it) is not a state
       of the constrained path: a top below the floor, or a floor that pulls */
    if (r->np > 1 && e->point == r->np - 2)
        tsg_path_pop_point(r);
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
    if (tsg_path_correct(w, q, &lambda, NULL, q, lambda) < 0 ||
        !tsg_path_tangent(w, q, lambda, NULL, w->tan.tau))
        return tsg_path_unconverged(run,
                                    hold ? "at load factor %.10g the floor holds the top of "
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
            f[side] = tsg_path_event_value(w, kind, j, 1, run->q1, lambda + s * w->tan.tau[w->na]);
        }
        if (f[1] > f[0] || (f[1] == f[0] && (w->tan.tau[w->na] < 0 ? -1.0 : 1.0) != dir))
            for (k = 0; k <= w->na; k++)
                w->tan.tau[k] = -w->tan.tau[k];
    }
    if (!tsg_path_push_point(r, w, q, lambda, 0, 0)) {
        run->st = TSG_ENOMEM;
        return STEP_FAIL;
    }
    run->lambda = lambda;
    run->h = run->po.h_start;
    w->ev.retries = 0;
    return STEP_ON;
}
