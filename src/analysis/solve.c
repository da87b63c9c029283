/* SPDX-License-Identifier: MIT */
/* The load path (tsg_solve, tsg_solve_stream): a sequence of phases, the
   set-up (the checks on entry and the workspace), the start state, one load
   step s/N after the other by the chosen backend, each verified
   (src/analysis/solve_verify.c) and checked for a slack tie
   (src/analysis/solve_slack.c), and a minimiser's comparison with Newton.
   The step itself is src/analysis/solve_step.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/driver.h"
#include "analysis/solve_impl.h"
#include "core/problem_impl.h"
#include "core/status_impl.h"
#include "tsg_energy.h"
#include "tsg_solve.h"

/* ---------------------------------------------------------- workspace */

static void solve_ws_free(solve_ws *w)
{
    if (w->be)
        w->be->free(w->bws);
    if (w->pws)
        w->nb->free(w->pws);
    tsg_stab_ws_free(w->stab.sws);
    tsg_stab_ws_free(w->stab.kws);
    if (!w->stab.sborrowed) {
        tsg_sparse_factor_free(w->stab.sf);
        tsg_sparse_hessian_free(w->stab.sh);
    }
    free(w->stab.smask);
    free(w->lv), free(w->q), free(w->f), free(w->T), free(w->active), free(w->ework);
    free(w->pred.qprev), free(w->pred.qprev2), free(w->pred.qlast), free(w->pred.qstart);
    free(w->pred.qaside), free(w->pred.qhalf), free(w->pred.lvhalf), free(w->pred.pts);
    free(w->pred.gstart);
    free(w->mn.mult), free(w->mn.g), free(w->mn.lower), free(w->mn.upper);
    free(w->mn.tie_extra), free(w->mn.top_up), free(w->mn.base_force), free(w->mn.rows);
    free(w->mn.rowref), free(w->mn.qsave), free(w->mn.qsaddle), free(w->mn.dsaddle);
    free(w->mn.saddle_mu);
}

/* A minimiser's multipliers, constraint values, their forces and active
   rows (the rows for minimisers only).  Returns 0 if out of memory. */
static int alloc_min(solve_min *mn, const tsg_model *m, const tsg_options *o, int minimiser)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n, nt = tsg_model_nties(m);
    const size_t nc = tsg_constraints_count(m, o->constraints);
    mn->mult = calloc(nc ? nc : 1, sizeof *mn->mult);
    mn->g = calloc(nc ? nc : 1, sizeof *mn->g);
    mn->lower = calloc(nq, sizeof *mn->lower);
    mn->upper = calloc(nq, sizeof *mn->upper);
    mn->tie_extra = calloc(nt ? nt : 1, sizeof *mn->tie_extra);
    mn->top_up = calloc(n, sizeof *mn->top_up);
    mn->base_force = calloc(2 * n, sizeof *mn->base_force);
    mn->rows = calloc(minimiser ? (nc + nq) * nq : 1, sizeof *mn->rows);
    mn->rowref = calloc(nc + nq, sizeof *mn->rowref);
    mn->qsave = calloc(nq, sizeof *mn->qsave);
    mn->qsaddle = calloc(nq, sizeof *mn->qsaddle);
    mn->dsaddle = calloc(nq, sizeof *mn->dsaddle);
    mn->saddle_mu = calloc(nc + nq, sizeof *mn->saddle_mu);
    return mn->mult && mn->g && mn->lower && mn->upper && mn->tie_extra && mn->top_up &&
           mn->base_force && mn->rows && mn->rowref && mn->qsave && mn->qsaddle && mn->dsaddle &&
           mn->saddle_mu;
}

/* The stability class: dense eigenvalues for at most eig_max_struts, the
   sparse inertia for large structures (both in between); none when the
   output list asks for no class.  Returns 0 if out of memory. */
static int alloc_stab(solve_ws *w, const tsg_model *m, const tsg_options *o, int large)
{
    const size_t n = tsg_model_nstruts(m);
    if (!(o->output & (TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES)))
        return 1;
    if (n <= (size_t)(o->eig_max_struts > 0 ? o->eig_max_struts : 0) &&
        !(w->stab.sws = tsg_stab_ws_alloc(m)))
        return 0;
    if (!large)
        return 1;
    if (w->be == &tsg_backend_newton_sparse) {
        /* the solver's own matrices, re-assembled at each state */
        tsg_newton_sparse_matrices(w->bws, &w->stab.sh, &w->stab.sf);
        w->stab.sborrowed = 1;
    } else {
        w->stab.sh = tsg_sparse_hessian_alloc(m);
        w->stab.sf = w->stab.sh ? tsg_sparse_factor_alloc(&w->stab.sh->lower) : NULL;
    }
    w->stab.smask = malloc(TSG_QPS * n);
    return w->stab.sh && w->stab.sf && w->stab.smask;
}

/* The workspace of a solve of model m with the method's backend be: Newton
   with the sparse Hessian from sparse_min_struts struts on
   (docs/scaling.md).  TSG_OK or TSG_ENOMEM (free it either way). */
static tsg_status solve_ws_alloc(solve_ws *w, const tsg_model *m, const tsg_options *o,
                                 const tsg_backend *be)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n;
    const int large = n >= (size_t)(o->sparse_min_struts > 0 ? o->sparse_min_struts : 1);
    solve_pred *pr = &w->pred;
    memset(w, 0, sizeof *w);
    w->minimiser = o->method != TSG_METHOD_NEWTON;
    w->nb = large ? &tsg_backend_newton_sparse : &tsg_backend_newton;
    w->be = w->minimiser ? be : w->nb;
    if (!alloc_min(&w->mn, m, o, w->minimiser))
        return TSG_ENOMEM;
    w->lv = calloc(TSG_LV * n, sizeof *w->lv);
    w->q = calloc(nq, sizeof *w->q);
    w->f = calloc(nq, sizeof *w->f);
    w->T = calloc(3 * nq, sizeof *w->T);
    w->active = calloc(nq, sizeof *w->active);
    w->ework = calloc(tsg_energy_work_size(m), sizeof *w->ework);
    pr->qprev = calloc(nq, sizeof *pr->qprev);
    pr->qprev2 = calloc(nq, sizeof *pr->qprev2);
    pr->qlast = calloc(nq, sizeof *pr->qlast);
    pr->qstart = calloc(nq, sizeof *pr->qstart);
    pr->qaside = calloc(nq, sizeof *pr->qaside);
    pr->qhalf = calloc(nq, sizeof *pr->qhalf);
    pr->lvhalf = calloc(TSG_LV * n, sizeof *pr->lvhalf);
    pr->pts = calloc(18 * n, sizeof *pr->pts);
    pr->gstart = calloc(nq, sizeof *pr->gstart);
    w->bws = w->be->alloc(m);
    if (!w->lv || !w->q || !w->f || !w->T || !w->active || !w->ework || !pr->qprev || !pr->qprev2 ||
        !pr->qlast || !pr->qstart || !pr->qaside || !pr->qhalf || !pr->lvhalf || !pr->pts ||
        !pr->gstart || !w->bws || !alloc_stab(w, m, o, large))
        return TSG_ENOMEM;
    return TSG_OK;
}

/* ------------------------------------------------------------- phases */

/* One solve: the problem, its result, the workspace. */
typedef struct {
    const tsg_problem *p;
    const tsg_model *m; /* the problem's model */
    const tsg_options *o;
    tsg_result *r;
    solve_ws w;
    tsg_state_callback on_state;
    void *user;
    unsigned gauge_mask; /* the rigid motions the gauge was chosen for */
    int stopped;         /* on_state (or its summary) stopped the solve */
} solve_run;

/* The checks tsg_solve makes on entry beyond every driver's
   (tsg_driver_check), and the method's backend into *be.  TSG_OK, or the
   status with the reason in msg. */
static tsg_status solve_check(const tsg_problem *p, const tsg_backend **be, char *msg,
                              size_t msglen)
{
    const tsg_options *o;
    if (tsg_driver_check(p, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    o = &p->options;
    if (tsg_model_nfollower(p->model) > 0) {
        tsg_say(msg, msglen,
                "a follower load (turning_force \"follow\": \"continuous\") has no "
                "potential: tsg_path follows it, tsg_solve does not");
        return TSG_EINVAL;
    }
    return tsg_solve_check_method(o, be, msg, msglen);
}

tsg_status tsg_solve_check_method(const tsg_options *o, const tsg_backend **be, char *msg,
                                  size_t msglen)
{
    *be = tsg_backend_for(o->method); /* a known method (tsg_options_check) */
    if (!*be) {
        tsg_say(msg, msglen, "method %s is not built in: this build of tensegrity left out %s",
                tsg_method_name(o->method), o->method == TSG_METHOD_IPOPT ? "Ipopt" : "NLopt");
        return TSG_EBACKEND;
    }
    if (o->method == TSG_METHOD_LBFGS && o->constraints) {
        tsg_say(msg, msglen,
                "lbfgs cannot enforce inequality constraints (solver.tension, "
                "solver.ground); use slsqp, mma, ccsaq or ipopt");
        return TSG_EINVAL;
    }
    if (o->method == TSG_METHOD_NEWTON && o->constraints) {
        tsg_say(msg, msglen,
                "solver.tension and solver.ground need a minimiser (slsqp, mma, "
                "ccsaq or ipopt): newton follows the residuals and cannot enforce "
                "inequalities");
        return TSG_EINVAL;
    }
    return TSG_OK;
}

/* Set-up: the checks on entry, the workspace and the empty result. */
static tsg_status solve_setup(solve_run *run, int streamed, char *msg, size_t msglen)
{
    const tsg_problem *p = run->p;
    const tsg_backend *be = NULL;
    tsg_status st = solve_check(p, &be, msg, msglen);
    if (st != TSG_OK)
        return st;
    run->m = p->model;
    run->o = &p->options;
    st = solve_ws_alloc(&run->w, run->m, run->o, be);
    if (st == TSG_OK && !(run->r = tsg_result_alloc(run->m, p->steps + 1, streamed)))
        st = TSG_ENOMEM;
    if (st != TSG_OK)
        return st;
    run->r->method = run->o->method;
    run->r->load_steps = p->steps;
    return TSG_OK;
}

/* Hands the last stored state to the summary and to on_state; a status
   other than TSG_OK stops the solve there. */
static tsg_status finish_state(solve_run *run)
{
    tsg_status st = tsg_result_finish_state(run->r, run->on_state, run->user);
    run->stopped = st != TSG_OK;
    return st;
}

/* The start: Yin's unloaded prism or the given state, checked, verified and
   stored as state 0; it need not be an equilibrium (converged says whether
   it is one at zero load). */
static tsg_status solve_start(solve_run *run, char *msg, size_t msglen)
{
    const tsg_options *o = run->o;
    solve_ws *w = &run->w;
    tsg_result *r = run->r;
    tsg_step *s0;
    tsg_status st = tsg_driver_start(run->p, w->q, r->yin, msg, msglen);
    if (st != TSG_OK)
        return st;
    r->has_yin = run->p->start == TSG_START_UNLOADED;
    st = tsg_problem_check_start(run->p, w->q, msg, msglen);
    if (st == TSG_OK)
        st = tsg_model_load_vector(run->m, 0.0, w->q, w->lv);
    if (st == TSG_OK)
        st =
            tsg_solve_store(r, o, w, 0.0, tsg_rigid_modes(run->m, w->lv, o->sym_tol), 0, TSG_OK, 0);
    if (st != TSG_OK)
        return st;
    s0 = tsg_result_last(r);
    s0->converged = s0->residual_max <= o->ftol * s0->residual_scale;
    return finish_state(run);
}

/* The result's message for load step s that did not converge (the last
   state stored): why, what it reached, and the minimisers' other tests
   where they failed. */
static void step_failure(solve_run *run, size_t s, double lambda, const tsg_backend_info *info)
{
    tsg_result *r = run->r;
    const tsg_options *o = run->o;
    const tsg_step *last = tsg_result_last(r);
    const double lmax = tsg_model_longest(run->m);
    const int minimiser = run->w.minimiser;
    int len;
    r->status = TSG_ENOCONV;
    len = snprintf(
        r->message, sizeof r->message,
        "step %zu of %zu (load factor %.6g) did not converge: %s; reached "
        "residual %.3g (tolerance %.3g)",
        s, run->p->steps, lambda,
        info->reason[0]               ? info->reason
        : last->status == TSG_EDOMAIN ? "the state leaves a base's slot or breaks a constraint"
        : minimiser && last->status == TSG_ENOCONV ? "the minimiser's state fails the KKT check"
                                                   : tsg_strerror(last->status),
        last->residual_max,
        (minimiser && !last->polished ? o->kkt_tol : o->ftol) * last->residual_scale);
    if (len > 0 && (size_t)len < sizeof r->message &&
        last->complementarity > o->kkt_tol * last->residual_scale)
        len += snprintf(r->message + len, sizeof r->message - (size_t)len,
                        ", complementarity %.3g (tolerance %.3g)", last->complementarity,
                        o->kkt_tol * last->residual_scale);
    if (len > 0 && (size_t)len < sizeof r->message && last->infeasibility > o->kkt_tol * lmax)
        snprintf(r->message + len, sizeof r->message - (size_t)len,
                 ", a constraint or bound broken by %.3g (tolerance %.3g)", last->infeasibility,
                 o->kkt_tol * lmax);
}

/* Load step s at load factor s/N: its loads (turning ones from the previous
   equilibrium), the gauge of its rigid motions (chosen again when they
   change), the step (src/analysis/solve_step.c), the slack event, and the
   state handed on.  *ended is set when the step did not converge (the path
   stops there, with the message said). */
static tsg_status solve_load_step(solve_run *run, size_t s, int *ended)
{
    const tsg_model *m = run->m;
    solve_ws *w = &run->w;
    tsg_result *r = run->r;
    const double lambda = (double)s / (double)run->p->steps;
    tsg_backend_info info;
    unsigned rigid;
    tsg_status st;
    memset(&info, 0, sizeof info);
    st = tsg_model_load_vector(m, lambda, w->q, w->lv);
    if (st != TSG_OK)
        return st;
    rigid = tsg_rigid_modes(m, w->lv, run->o->sym_tol);
    if (rigid != run->gauge_mask || s == 1) {
        run->gauge_mask = rigid;
        r->rigid_mask = rigid;
        r->ngauge = tsg_rigid_gauge(m, w->q, rigid, w->T, r->gauge);
    }
    tsg_solve_hold_gauge(r, w);
    st = tsg_solve_step(r, run->p, w, s, lambda, rigid, &info);
    if (st == TSG_OK)
        st = tsg_solve_slack_event(r, run->o, w, lambda);
    if (st == TSG_OK)
        st = finish_state(run);
    if (st == TSG_OK && !tsg_result_last(r)->converged) {
        step_failure(run, s, lambda, &info);
        *ended = 1;
    }
    return st;
}

/* The comparison of a minimiser's path with Newton's (TSG_OUTPUT_COMPARISON,
   docs/model.md erratum 8: the thesis sometimes reports saddles, which
   minimisers do not find): the same load path followed by Newton, and how
   its final state compares with the minimiser's (by the bases and tops, or
   on a structure of nodes and members by its nodes). */
static void compare_with_newton(const tsg_problem *p, tsg_result *r)
{
    tsg_problem np = *p; /* shallow: the same model and start, read only */
    tsg_result *nr = NULL;
    const tsg_step *a, *b;
    const int general = tsg_model_is_general(p->model);
    size_t i, nq = general ? 0 : TSG_QPS * tsg_model_nstruts(p->model);
    const double *lo = tsg_model_lower(p->model), *hi = tsg_model_upper(p->model);
    for (i = 0; i < nq; i++)
        if (isfinite(lo[i]) || isfinite(hi[i]))
            return; /* Newton cannot hold a base in its slot: nothing to compare */
    np.options.method = TSG_METHOD_NEWTON;
    np.options.constraints = 0;
    np.options.output |= TSG_OUTPUT_STABILITY; /* its class, to compare */
    np.options.output &= ~(unsigned)TSG_OUTPUT_COMPARISON;
    /* streamed: it keeps only its last two states */
    if (tsg_solve_stream(&np, NULL, NULL, &nr, NULL, 0) == TSG_EINVAL || !nr ||
        tsg_result_nsteps(nr) == 0) {
        tsg_result_free(nr);
        return;
    }
    a = tsg_result_step(r, tsg_result_nsteps(r) - 1);
    b = tsg_result_step(nr, tsg_result_nsteps(nr) - 1);
    if (!b->converged && tsg_result_nsteps(nr) > 1)
        b = tsg_result_step(nr, tsg_result_nsteps(nr) - 2); /* the last it reached */
    r->has_comparison = 1;
    r->comparison.converged = tsg_result_status(nr) == TSG_OK;
    r->comparison.stab_class = b->stab_class;
    r->comparison.stab_index = b->stab_index;
    r->comparison.load_factor = b->load_factor;
    r->comparison.max_difference = 0;
    /* the same physical state whatever turns the angles took: compare the
       bases and tops */
    if (a->load_factor == b->load_factor && general)
        for (i = 0; i < 3 * tsg_model_nnodes(p->model); i++)
            r->comparison.max_difference =
                fmax(r->comparison.max_difference, fabs(a->nodes[i] - b->nodes[i]));
    else if (a->load_factor == b->load_factor)
        for (i = 0; i < 3 * tsg_model_nstruts(p->model); i++)
            r->comparison.max_difference =
                fmax(r->comparison.max_difference,
                     fmax(fabs(a->E[i] - b->E[i]), fabs(a->A[i] - b->A[i])));
    else
        r->comparison.max_difference = NAN;
    tsg_result_free(nr);
}

/* tsg_solve and tsg_solve_stream: set-up, start, the load steps, and for
   a minimiser the comparison (when the output list has it).  Streamed, the
   result keeps only the window of states it still needs
   (src/core/result.c), and on_state (may be NULL) sees each state as it
   is complete. */
static tsg_status solve(const tsg_problem *p, int streamed, tsg_state_callback on_state, void *user,
                        tsg_result **out, char *msg, size_t msglen)
{
    solve_run run;
    tsg_status st;
    double t_start;
    size_t s;
    int ended = 0;
    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    if (p && p->model && tsg_model_is_general(p->model)) {
        if (tsg_model_nfollower(p->model) > 0) {
            tsg_say(msg, msglen,
                    "a follower load (turning_force \"follow\": \"continuous\") "
                    "has no potential: tsg_path follows it, tsg_solve does not");
            return TSG_EINVAL;
        }
        st = tsg_solve_nodes(p, streamed, on_state, user, out, msg, msglen);
        if (*out && p->options.method != TSG_METHOD_NEWTON &&
            (p->options.output & TSG_OUTPUT_COMPARISON))
            compare_with_newton(p, *out);
        return st;
    }
    memset(&run, 0, sizeof run);
    run.p = p;
    run.on_state = on_state;
    run.user = user;
    st = solve_setup(&run, streamed, msg, msglen);
    t_start = tsg_seconds();
    if (st == TSG_OK)
        st = solve_start(&run, msg, msglen);
    for (s = 1; st == TSG_OK && !ended && s <= p->steps; s++)
        st = solve_load_step(&run, s, &ended);
    solve_ws_free(&run.w);
    if (st != TSG_OK) {
        if (st == TSG_ENOMEM)
            tsg_say(msg, msglen, "out of memory");
        else if (run.stopped)
            tsg_say(msg, msglen, "stopped at state %zu by the state callback: %s",
                    run.r->nsteps - 1, tsg_strerror(st));
        tsg_result_free(run.r);
        return st;
    }
    if (run.w.minimiser && (p->options.output & TSG_OUTPUT_COMPARISON))
        compare_with_newton(p, run.r);
    run.r->t_solve = tsg_seconds() - t_start - run.r->t_verify;
    *out = run.r;
    return run.r->status;
}

tsg_status tsg_solve(const tsg_problem *p, tsg_result **out, char *msg, size_t msglen)
{
    return solve(p, 0, NULL, NULL, out, msg, msglen);
}

tsg_status tsg_solve_stream(const tsg_problem *p, tsg_state_callback on_state, void *user,
                            tsg_result **out, char *msg, size_t msglen)
{
    return solve(p, 1, on_state, user, out, msg, msglen);
}
