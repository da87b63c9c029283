/* SPDX-License-Identifier: MIT */
/* tsg_solve on a structure of nodes and members (tsg_model_new; docs/solver.md
   "Structures of nodes and members"): the model finalised, the loads'
   balance against the admissible translations checked before solving, the
   start (the given nodes, or settled from them with no load), then one load
   step s/N after the other by Newton (src/solvers/newton_kkt.c: the KKT
   system where the topology has equality constraints), the gauge of the
   rigid motions chosen by src/physics/rigid.c and chosen again where it
   degenerates, every state verified by src/physics/verify_nodes.c and
   stored with its nodes, strut forces and reactions. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/solve_impl.h"
#include "core/model_impl.h"
#include "core/problem_impl.h"
#include "core/status_impl.h"
#include "solvers/newton_kkt.h"
#include "tsg_energy.h"
#include "tsg_solve.h"

typedef struct {
    const tsg_problem *p;
    const tsg_options *o;
    const tsg_model *m; /* the result's finalised copy */
    tsg_result *r;
    tsg_newton_kkt_ws *nw;
    size_t nq, ne;
    double *q, *mu, *lv, *qlast, *qprev, *mulast, *muprev, *T;
    double *f; /* nq (a residual), or nties at the start (the tie lengths) */
    unsigned char *held, *active;
    tsg_rigid_info ri;
    size_t gauge[6], ngauge;
    double scale_hint;
    tsg_state_callback on_state;
    void *user;
    int stopped;
} nodes_run;

static void run_free(nodes_run *w)
{
    tsg_newton_kkt_free(w->nw);
    free(w->q), free(w->mu), free(w->lv), free(w->qlast), free(w->qprev), free(w->mulast);
    free(w->muprev), free(w->T), free(w->f), free(w->held), free(w->active);
}

static tsg_status run_alloc(nodes_run *w)
{
    const size_t nq = w->nq, ne = w->ne, nb = tsg_model_nbodies(w->m);
    w->nw = tsg_newton_kkt_alloc(w->m);
    w->q = calloc(nq + 1, sizeof *w->q);
    w->mu = calloc(ne + 1, sizeof *w->mu);
    w->lv = calloc(TSG_LV * nb + 1, sizeof *w->lv);
    w->qlast = calloc(nq + 1, sizeof *w->qlast);
    w->qprev = calloc(nq + 1, sizeof *w->qprev);
    w->mulast = calloc(ne + 1, sizeof *w->mulast);
    w->muprev = calloc(ne + 1, sizeof *w->muprev);
    w->T = calloc(6 * nq + 1, sizeof *w->T);
    /* the residual (nq) and, at the start, the tie lengths (nties) */
    w->f = calloc((nq > tsg_model_nties(w->m) ? nq : tsg_model_nties(w->m)) + 1, sizeof *w->f);
    w->held = calloc(nq + 1, 1);
    w->active = calloc(nq + 1, 1);
    if (!w->nw || !w->q || !w->mu || !w->lv || !w->qlast || !w->qprev || !w->mulast || !w->muprev ||
        !w->T || !w->f || !w->held || !w->active)
        return TSG_ENOMEM;
    tsg_model_held(w->m, w->held);
    return TSG_OK;
}

/* The gauge modes at q under w->lv and the coordinates that hold them,
   chosen again when their number changed or the held set fixes them worse
   than gauge_tol of the best choice; then the active coordinates. */
static tsg_status choose_gauge(nodes_run *w, int force)
{
    double quality = 0;
    size_t g[6], ng, i;
    tsg_status st = tsg_rigid_analyse(w->m, w->lv, w->q, w->o->sym_tol, &w->ri);
    if (st != TSG_OK)
        return st;
    ng = tsg_rigid_gauge_nodes(w->m, w->q, &w->ri, w->o->sym_tol, g, &quality, w->gauge, w->ngauge);
    if (ng != w->ri.ngauge)
        return TSG_ESINGULAR;
    if (force || ng != w->ngauge || quality < w->o->gauge_tol) {
        memcpy(w->gauge, g, ng * sizeof *g);
        w->ngauge = ng;
    }
    for (i = 0; i < w->nq; i++)
        w->active[i] = !w->held[i];
    for (i = 0; i < w->ngauge; i++)
        w->active[w->gauge[i]] = 0;
    w->r->ngauge = w->ngauge;
    memcpy(w->r->gauge, w->gauge, w->ngauge * sizeof *w->gauge);
    w->r->ngauge_modes = w->ri.ngauge;
    memcpy(w->r->gauge_modes, w->ri.gauge, sizeof w->ri.gauge);
    memcpy(w->r->gauge_centre, w->ri.centre, sizeof w->ri.centre);
    return TSG_OK;
}

/* The geometry of the state: nodes, the struts' ends (E at the first
   node, A at the second, input order), ties, Pluecker lines, lowest node. */
static void state_geometry(const nodes_run *w, tsg_step *s)
{
    const tsg_model *m = w->m;
    const double act = w->o->active_tol * tsg_model_longest(m);
    size_t i, j, nodes[2];
    size_t k;
    memcpy(s->q, w->q, w->nq * sizeof *s->q);
    memcpy(s->lv, w->lv, TSG_LV * tsg_model_nbodies(m) * sizeof *s->lv);
    tsg_model_node_positions(m, w->q, s->nodes);
    for (j = 0; j < tsg_model_nstruts(m); j++) {
        tsg_model_strut_nodes(m, j, nodes);
        memcpy(s->E + 3 * j, s->nodes + 3 * nodes[0], 3 * sizeof *s->E);
        memcpy(s->A + 3 * j, s->nodes + 3 * nodes[1], 3 * sizeof *s->A);
    }
    tsg_model_tie_lengths(m, w->q, s->tie_length);
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nodes);
        s->tie_tension[i] = tsg_tie_tension(t, s->tie_length[i]);
        s->slack[i] = s->tie_length[i] - t->free_length <= act;
        s->nslack += s->slack[i];
        if (tsg_plucker(s->nodes + 3 * nodes[0], s->nodes + 3 * nodes[1], s->plucker + 6 * i) !=
            TSG_OK)
            for (k = 0; k < 6; k++)
                s->plucker[6 * i + k] = NAN;
    }
    s->computed |= TSG_OUTPUT_PLUCKER;
    s->min_height = HUGE_VAL;
    for (i = 0; i < tsg_model_nnodes(m); i++)
        s->min_height = fmin(s->min_height, s->nodes[3 * i + 2]);
}

/* The stability class of s from the Hessian of the Lagrangian on the
   constraints' tangent space, the gauge modes removed. */
static tsg_status state_stability(nodes_run *w, tsg_step *s, const double *mu)
{
    const tsg_options *o = w->o;
    double escale = 0, big = 0;
    size_t i;
    tsg_status st;
    if (!(o->output & (TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES)) ||
        tsg_model_nstruts(w->m) > (size_t)(o->eig_max_struts > 0 ? o->eig_max_struts : 0))
        return TSG_OK;
    tsg_rigid_motion_tangents(w->m, w->q, &w->ri, w->ri.gauge, w->ri.ngauge, w->T);
    st = tsg_stability_nodes(w->m, w->lv, w->q, mu, w->T, w->ri.ngauge, o->sym_tol, o->eig_tol,
                             s->eig, &s->neig, &s->stab_class, &s->stab_index);
    if (st != TSG_OK)
        return st;
    s->computed |= TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES;
    for (i = 0; i < s->neig; i++)
        big = fmax(big, fabs(s->eig[i]));
    if (tsg_residual_nodes(w->m, w->lv, w->q, NULL, NULL, &escale) == TSG_OK)
        s->eig_zero = tsg_stab_zero(o->eig_tol, escale, big, s->neig);
    return TSG_OK;
}

/* Verifies w->q under w->lv (tsg_verify_nodes) and stores it as a new state
   at load factor lambda; whether it converged: the solver's status, the
   independent residual with the verification's multipliers, the
   constraints, the nodal balance and the reactions' balance, each within
   ftol (of the residual's yardstick, a length over the longest strut, a
   force over the yardstick over the longest strut). */
static tsg_status store_state(nodes_run *w, double lambda, int iterations, tsg_status step_status)
{
    const tsg_options *o = w->o;
    const double lmax = tsg_model_longest(w->m) > 0 ? tsg_model_longest(w->m) : 1;
    double t0 = tsg_seconds(), ftol_force;
    tsg_node_check c;
    tsg_step *s = tsg_result_push(w->r);
    tsg_status st;
    if (!s)
        return TSG_ENOMEM;
    s->load_factor = lambda;
    s->iterations = iterations;
    s->strut_distance = s->tie_distance = s->newton3_max = s->eig_zero = NAN;
    s->pi = s->residual_max = s->residual_scale = NAN;
    s->rigid_modes = w->ri.ngauge;
    state_geometry(w, s);
    st = tsg_energy(w->m, w->lv, w->q, &s->pi, NULL, NULL);
    if (st == TSG_OK)
        st = tsg_verify_nodes(w->m, w->lv, w->q, w->f, s->multiplier, s->nodes, s->strut_force,
                              s->node_reaction, &c);
    if (st == TSG_OK) {
        s->residual_max = c.residual_max;
        s->residual_scale = c.residual_scale;
        s->constraint_max = c.constraint_max;
        s->nodal_imbalance = c.nodal_imbalance;
        s->reaction_balance = c.reaction_balance;
        w->scale_hint = c.residual_scale;
        st = state_stability(w, s, s->multiplier);
    }
    if (step_status == TSG_OK && st != TSG_OK)
        step_status = st;
    ftol_force = o->ftol * s->residual_scale / lmax;
    s->status = step_status;
    s->converged = step_status == TSG_OK && s->residual_max <= o->ftol * s->residual_scale &&
                   s->constraint_max <= o->ftol * lmax &&
                   (!c.two_force || s->nodal_imbalance <= ftol_force) &&
                   (!c.two_force || s->reaction_balance <= ftol_force);
    if (step_status == TSG_OK && !s->converged)
        s->status = TSG_ENOCONV;
    w->r->t_verify += tsg_seconds() - t0;
    return TSG_OK;
}

static tsg_status finish(nodes_run *w)
{
    tsg_status st = tsg_result_finish_state(w->r, w->on_state, w->user);
    w->stopped = st != TSG_OK;
    return st;
}

/* One Newton solve of the current loads from w->q, w->mu. */
static tsg_status newton(nodes_run *w, tsg_backend_info *info)
{
    memset(info, 0, sizeof *info);
    info->scale = w->scale_hint;
    return tsg_newton_kkt(w->m, w->lv, w->active, w->o, w->nw, w->q, w->mu, info);
}

/* The message of a state that did not converge (the last stored). */
static void failure(nodes_run *w, const char *what, const tsg_backend_info *info)
{
    const tsg_step *s = tsg_result_last(w->r);
    w->r->status = TSG_ENOCONV;
    snprintf(w->r->message, sizeof w->r->message,
             "%s did not converge: %s; reached residual %.3g (tolerance %.3g), nodal imbalance "
             "%.3g, constraints %.3g",
             what, info->reason[0] ? info->reason : tsg_strerror(s->status), s->residual_max,
             w->o->ftol * s->residual_scale, s->nodal_imbalance, s->constraint_max);
}

/* The start: the given nodes, or settled from them with no load (every
   admissible rigid motion then a gauge mode). */
static tsg_status start(nodes_run *w, char *msg, size_t msglen, int *ended)
{
    const tsg_model *m = w->m;
    tsg_backend_info info;
    tsg_status st = tsg_model_start_state(m, w->q), bst = TSG_OK;
    size_t i, nodes[2];
    int its = 0;
    memset(&info, 0, sizeof info);
    if (st != TSG_OK)
        return st;
    tsg_model_tie_lengths(m, w->q, w->f);
    for (i = 0; i < tsg_model_nties(m); i++)
        if (!(w->f[i] > 0)) {
            tsg_model_tie_nodes(m, i, nodes);
            tsg_say(msg, msglen,
                    "the start state is outside the model: tie %zu (nodes %zu and "
                    "%zu) has length 0 there (its ends coincide)",
                    i + 1, nodes[0] + 1, nodes[1] + 1);
            return TSG_EINVAL;
        }
    memset(w->lv, 0, TSG_LV * tsg_model_nbodies(m) * sizeof *w->lv);
    if ((st = choose_gauge(w, 1)) != TSG_OK)
        return st;
    if (w->p->start == TSG_START_SETTLE) {
        bst = newton(w, &info);
        its = info.iterations;
    }
    if ((st = store_state(w, 0.0, its, bst)) != TSG_OK)
        return st;
    if (w->p->start == TSG_START_SETTLE && !tsg_result_last(w->r)->converged) {
        failure(w, "the settle solve (no load, from the given nodes)", &info);
        *ended = 1;
    }
    if (w->p->start != TSG_START_SETTLE) {
        /* the given nodes need not be an equilibrium */
        tsg_step *s0 = tsg_result_last(w->r);
        s0->status = TSG_OK;
        s0->converged = s0->converged || (s0->residual_max <= w->o->ftol * s0->residual_scale &&
                                          s0->constraint_max <= w->o->ftol * tsg_model_longest(m));
    }
    return finish(w);
}

/* Load step s at lambda from the last equilibrium: the secant start (from
   step 2 on), then the last equilibrium itself if that does not converge. */
static tsg_status load_step(nodes_run *w, size_t s, double lambda, int *ended)
{
    const size_t nq = w->nq, ne = w->ne;
    tsg_backend_info info;
    tsg_status st, bst;
    size_t i;
    int its = 0, order;
    memcpy(w->qlast, w->q, nq * sizeof *w->q);
    memcpy(w->mulast, w->mu, ne * sizeof *w->mu);
    st = tsg_model_load_vector(w->m, lambda, w->qlast, w->lv);
    if (st == TSG_OK)
        st = choose_gauge(w, 0);
    if (st != TSG_OK)
        return st;
    for (order = s >= 2 && w->o->predictor != TSG_PREDICT_NONE ? 1 : 0; order >= 0; order--) {
        for (i = 0; i < nq; i++)
            w->q[i] = order ? 2 * w->qlast[i] - w->qprev[i] : w->qlast[i];
        for (i = 0; i < ne; i++)
            w->mu[i] = order ? 2 * w->mulast[i] - w->muprev[i] : w->mulast[i];
        bst = newton(w, &info);
        its += info.iterations;
        if ((st = store_state(w, lambda, its, bst)) != TSG_OK)
            return st;
        if (tsg_result_last(w->r)->converged || order == 0)
            break;
        tsg_result_pop(w->r);
    }
    if (!tsg_result_last(w->r)->converged && w->ngauge) {
        /* a state that fails where the held coordinates stopped fixing the
           gauge modes well (their residuals are then no longer implied by
           the others'): held anew there, and solved on from that state */
        const size_t held_before[6] = { w->gauge[0], w->gauge[1], w->gauge[2],
                                        w->gauge[3], w->gauge[4], w->gauge[5] };
        if ((st = choose_gauge(w, 0)) != TSG_OK)
            return st;
        if (memcmp(held_before, w->gauge, w->ngauge * sizeof *w->gauge) != 0) {
            tsg_result_pop(w->r);
            bst = newton(w, &info);
            its += info.iterations;
            if ((st = store_state(w, lambda, its, bst)) != TSG_OK)
                return st;
        }
    }
    memcpy(w->qprev, w->qlast, nq * sizeof *w->q);
    memcpy(w->muprev, w->mulast, ne * sizeof *w->mu);
    if ((st = finish(w)) != TSG_OK)
        return st;
    if (!tsg_result_last(w->r)->converged) {
        char what[80];
        snprintf(what, sizeof what, "step %zu of %zu (load factor %.6g)", s, w->p->steps, lambda);
        failure(w, what, &info);
        *ended = 1;
    }
    return TSG_OK;
}

/* The checks on entry of a general problem, on its finalised copy m. */
static tsg_status check_entry(const tsg_problem *p, tsg_model *m, char *msg, size_t msglen)
{
    const tsg_options *o = &p->options;
    tsg_rigid_info ri;
    double *q, *lv;
    tsg_status st;
    if (tsg_options_check(o, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    if (tsg_model_finalise(m, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    if (o->method != TSG_METHOD_NEWTON) {
        tsg_say(msg, msglen,
                "method %s does not take a structure of nodes and members yet: "
                "use newton",
                tsg_method_name(o->method));
        return TSG_EINVAL;
    }
    if (o->constraints) {
        tsg_say(msg, msglen,
                "solver.tension and solver.ground need a minimiser, which does not "
                "take a structure of nodes and members yet");
        return TSG_EINVAL;
    }
    if (p->start == TSG_START_Q || p->start == TSG_START_TOPS) {
        tsg_say(msg, msglen,
                "a structure of nodes and members starts from its nodes (or "
                "settles from them), not from thesis coordinates or tops");
        return TSG_EINVAL;
    }
    /* the loads at full load against the admissible translations */
    q = malloc((tsg_model_nq(m) + 1) * sizeof *q);
    lv = malloc((TSG_LV * tsg_model_nbodies(m) + 1) * sizeof *lv);
    st = q && lv ? TSG_OK : TSG_ENOMEM;
    if (st == TSG_OK)
        st = tsg_model_start_state(m, q);
    if (st == TSG_OK)
        st = tsg_model_load_vector(m, 1.0, q, lv);
    if (st == TSG_OK)
        st = tsg_rigid_analyse(m, lv, q, o->sym_tol, &ri);
    if (st == TSG_OK && ri.unbalanced) {
        tsg_say(msg, msglen,
                "loads: the net force (%.6g, %.6g, %.6g) has a component %.6g along the "
                "translation (%.6g, %.6g, %.6g), which no support prevents: no equilibrium "
                "exists",
                ri.net_force[0], ri.net_force[1], ri.net_force[2], ri.free_force, ri.free_dir[0],
                ri.free_dir[1], ri.free_dir[2]);
        st = TSG_EINVAL;
    }
    free(q), free(lv);
    return st;
}

tsg_status tsg_solve_nodes(const tsg_problem *p, int streamed, tsg_state_callback on_state,
                           void *user, tsg_result **out, char *msg, size_t msglen)
{
    nodes_run w;
    tsg_model *m = tsg_model_copy(p->model);
    tsg_status st;
    double t_start = tsg_seconds();
    size_t s;
    int ended = 0;
    memset(&w, 0, sizeof w);
    *out = NULL;
    if (!m)
        return TSG_ENOMEM;
    st = check_entry(p, m, msg, msglen);
    if (st == TSG_OK && !(w.r = tsg_result_alloc(m, p->steps + 1, streamed)))
        st = TSG_ENOMEM;
    tsg_model_free(m);
    if (st != TSG_OK)
        return st;
    w.p = p, w.o = &p->options, w.m = w.r->model;
    w.nq = tsg_model_nq(w.m), w.ne = tsg_model_neq(w.m);
    w.on_state = on_state, w.user = user;
    w.r->method = p->options.method;
    w.r->load_steps = p->steps;
    st = run_alloc(&w);
    if (st == TSG_OK)
        st = start(&w, msg, msglen, &ended);
    for (s = 1; st == TSG_OK && !ended && s <= p->steps; s++)
        st = load_step(&w, s, (double)s / (double)p->steps, &ended);
    run_free(&w);
    if (st != TSG_OK) {
        if (st == TSG_ENOMEM)
            tsg_say(msg, msglen, "out of memory");
        else if (w.stopped)
            tsg_say(msg, msglen, "stopped at state %zu by the state callback: %s", w.r->nsteps - 1,
                    tsg_strerror(st));
        else if (msg && msglen && !msg[0])
            tsg_say(msg, msglen, "%s", tsg_strerror(st));
        tsg_result_free(w.r);
        return st;
    }
    w.r->t_solve = tsg_seconds() - t_start - w.r->t_verify;
    *out = w.r;
    return w.r->status;
}
