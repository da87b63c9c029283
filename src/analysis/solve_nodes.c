/* SPDX-License-Identifier: MIT */
/* tsg_solve on a structure of nodes and members (tsg_model_new; docs/solver.md
   "Structures of nodes and members"): the model finalised, the loads'
   balance against the admissible translations checked before solving, the
   start (the given nodes, or settled from them with no load), then one load
   step s/N after the other by Newton (src/solvers/newton_kkt.c: the KKT
   system where the topology has equality constraints) or by a minimiser
   (src/solvers/backend.h: SLSQP and Ipopt with the equalities, MMA, CCSAQ
   and L-BFGS where there is none) polished by that Newton, the gauge of the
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
#include "physics/energy_sparse.h"
#include "physics/rigid_cache.h"
#include "solvers/newton_kkt.h"
#include "tsg_contact.h"
#include "tsg_energy.h"
#include "tsg_solve.h"

typedef struct {
    const tsg_problem *p;
    const tsg_options *o;
    const tsg_model *m; /* the result's finalised copy */
    tsg_result *r;
    tsg_newton_kkt_ws *nw;
    const tsg_backend *be;      /* a minimiser's backend; NULL for Newton */
    const tsg_backend *snap_be; /* Newton's path: the minimiser of its snap-throughs, once
                                   allocated (its workspace bws) */
    void *bws;                  /* its workspace */
    double *mult, *lower, *upper, *qsave, *musave, *wt; /* a minimiser's multipliers
                              (inequalities, bounds), the state before the polish,
                              the coordinate scales */
    int polished;   /* the minimiser's last state was polished by Newton */
    size_t nc;      /* a minimiser's inequality constraints (solver.tension, ground) */
    size_t nactive; /* those active at the last state */
    double *g, *tie_extra, *node_up; /* their values, the forces they exert
                                        (tsg_node_forces: nties, nnodes) */
    double *hold;                    /* the multipliers of those that hold the
                                        structure, for the stability class */
    size_t nq, ne;
    double *q, *mu, *lv, *qlast, *qprev, *mulast, *muprev, *T;
    double *f; /* nq (a residual), or nties at the start (the tie lengths) */
    unsigned char *held, *active;
    tsg_rigid_info ri;
    tsg_rigid_cache *rc; /* ri along the load path (choose_gauge) */
    size_t gauge[6], ngauge;
    double scale_hint;
    tsg_state_callback on_state;
    void *user;
    int stopped;
} nodes_run;

static void run_free(nodes_run *w)
{
    tsg_newton_kkt_free(w->nw);
    tsg_rigid_cache_free(w->rc);
    if (w->be)
        w->be->free(w->bws);
    else if (w->snap_be)
        w->snap_be->free(w->bws);
    free(w->mult), free(w->lower), free(w->upper), free(w->qsave), free(w->musave), free(w->wt);
    free(w->g), free(w->tie_extra), free(w->node_up), free(w->hold);
    free(w->q), free(w->mu), free(w->lv), free(w->qlast), free(w->qprev), free(w->mulast);
    free(w->muprev), free(w->T), free(w->f), free(w->held), free(w->active);
}

static tsg_status alloc_minimiser(nodes_run *w);

static tsg_status run_alloc(nodes_run *w)
{
    const size_t nq = w->nq, ne = w->ne, nb = tsg_model_nbodies(w->m);
    w->nw = tsg_newton_kkt_alloc_for(w->m, w->o);
    w->rc = tsg_rigid_cache_alloc(w->m);
    w->q = calloc(nq + 1, sizeof *w->q);
    w->mu = calloc(ne + 1, sizeof *w->mu);
    w->lv = calloc(TSG_LV * nb + 1, sizeof *w->lv);
    w->qlast = calloc(nq + 1, sizeof *w->qlast);
    w->qprev = calloc(nq + 1, sizeof *w->qprev);
    w->mulast = calloc(ne + 1, sizeof *w->mulast);
    w->muprev = calloc(ne + 1, sizeof *w->muprev);
    w->T = calloc(6 * nq + 1, sizeof *w->T);
    /* the residual (nq), and the tie lengths at the start (nties) */
    w->f = calloc((nq > tsg_model_nties(w->m) ? nq : tsg_model_nties(w->m)) + 1, sizeof *w->f);
    w->held = calloc(nq + 1, 1);
    w->active = calloc(nq + 1, 1);
    if (!w->nw || !w->rc || !w->q || !w->mu || !w->lv || !w->qlast || !w->qprev || !w->mulast ||
        !w->muprev || !w->T || !w->f || !w->held || !w->active)
        return TSG_ENOMEM;
    tsg_model_held(w->m, w->held);
    return w->be ? alloc_minimiser(w) : TSG_OK;
}

/* A minimiser's part of the workspace, for w->be. */
static tsg_status alloc_minimiser(nodes_run *w)
{
    const size_t nq = w->nq, ne = w->ne;
    const size_t nc = tsg_constraints_count(w->m, TSG_CON_TENSION | TSG_CON_GROUND);
    w->nc = tsg_constraints_count(w->m, w->o->constraints);
    w->g = calloc(nc + 1, sizeof *w->g);
    w->hold = calloc(nc + 1, sizeof *w->hold);
    w->tie_extra = calloc(tsg_model_nties(w->m) + 1, sizeof *w->tie_extra);
    w->node_up = calloc(tsg_model_nnodes(w->m) + 1, sizeof *w->node_up);
    if (!w->g || !w->hold || !w->tie_extra || !w->node_up)
        return TSG_ENOMEM;
    w->bws = w->be->alloc(w->m);
    w->mult = calloc(nc + 1, sizeof *w->mult);
    w->lower = calloc(nq + 1, sizeof *w->lower);
    w->upper = calloc(nq + 1, sizeof *w->upper);
    w->qsave = calloc(nq + 1, sizeof *w->qsave);
    w->musave = calloc(ne + 1, sizeof *w->musave);
    w->wt = calloc(nq + 1, sizeof *w->wt);
    if (!w->bws || !w->mult || !w->lower || !w->upper || !w->qsave || !w->musave || !w->wt)
        return TSG_ENOMEM;
    tsg_model_coord_scales(w->m, tsg_model_longest(w->m), w->wt, NULL);
    return TSG_OK;
}

/* The gauge modes at q under w->lv and the coordinates that hold them,
   chosen again when their number changed or the held set fixes them worse
   than gauge_tol of the best choice; then the active coordinates.  With
   hold 0 (a state that is stored, not solved) modes that no coordinate can
   hold are no error: none is held (the turn about the line of collinear
   floor bases moves no position coordinate, and is a gauge mode of no
   load). */
static tsg_status choose_gauge(nodes_run *w, int force, int hold)
{
    double quality = 0;
    size_t g[6], ng, i;
    int fresh = force, reused = 0;
    tsg_status st;
    /* the modes of the last SVD where they provably still are the gauge
       modes (src/physics/rigid_cache.h); from a fresh SVD wherever the
       held coordinates are chosen anew, so that the choice is the one
       the SVD's basis gives */
    do {
        st =
            tsg_rigid_gauge_cached(w->m, w->lv, w->q, w->o->sym_tol, fresh, w->rc, &w->ri, &reused);
        if (st != TSG_OK)
            return st;
        ng = tsg_rigid_gauge_nodes(w->m, w->q, &w->ri, w->o->sym_tol, g, &quality, w->gauge,
                                   w->ngauge);
        fresh = 1;
    } while (reused && (ng != w->ri.ngauge || ng != w->ngauge || quality < w->o->gauge_tol));
    if (ng != w->ri.ngauge && hold)
        return TSG_ESINGULAR;
    if (ng != w->ri.ngauge)
        ng = 0;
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

/* Above eig_max_struts: the class alone, from the inertia of the sparse
   Hessian with the gauge held (the sparse Newton's matrices); none where
   Newton is dense (a structure with equality constraints). */
static tsg_status state_stability_sparse(nodes_run *w, tsg_step *s)
{
    struct tsg_sparse_hessian *h;
    tsg_sparse_factor *f;
    tsg_status st;
    if (!tsg_newton_kkt_matrices(w->nw, &h, &f))
        return TSG_OK;
    st = tsg_sparse_stability_nodes(w->m, w->lv, w->q, w->active, w->o->eig_tol, h, f,
                                    &s->stab_class, &s->stab_index);
    if (st == TSG_OK)
        s->computed |= TSG_OUTPUT_STABILITY;
    return st;
}

/* The stability class of s from the Hessian of the Lagrangian on the
   constraints' tangent space, the gauge modes removed; on a minimiser's
   constrained state, the tangent space of the equalities and of the active
   inequalities that carry a force (the multiplier times the longest strut
   above kkt_tol times the residual scale, as for the thesis models: one
   active with none does not hold the structure). */
static tsg_status state_stability(nodes_run *w, tsg_step *s, const double *mu)
{
    const tsg_options *o = w->o;
    const double lmax = tsg_model_longest(w->m);
    double escale = 0, big = 0;
    size_t i;
    tsg_status st;
    if (!(o->output & (TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES)))
        return TSG_OK;
    if (tsg_model_nstruts(w->m) > (size_t)(o->eig_max_struts > 0 ? o->eig_max_struts : 0))
        /* a large structure: the inertia of the sparse LDL^T; a minimiser's
           constrained state has no sparse class (not computed) */
        return s->constrained ? TSG_OK : state_stability_sparse(w, s);
    for (i = 0; s->constrained && i < w->nc; i++)
        w->hold[i] =
            w->g[i] <= o->active_tol * lmax && w->mult[i] * lmax > o->kkt_tol * s->residual_scale
                ? w->mult[i]
                : 0;
    tsg_rigid_motion_tangents(w->m, w->q, &w->ri, w->ri.gauge, w->ri.ngauge, w->T);
    st = tsg_stability_nodes_constrained(
        w->m, w->lv, w->q, mu, w->o->constraints, s->constrained ? w->hold : NULL, w->T,
        w->ri.ngauge, o->sym_tol, o->eig_tol, s->eig, &s->neig, &s->stab_class, &s->stab_index);
    if (st != TSG_OK)
        return st;
    s->computed |= TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES;
    for (i = 0; i < s->neig; i++)
        big = fmax(big, fabs(s->eig[i]));
    if (tsg_residual_nodes(w->m, w->lv, w->q, NULL, NULL, &escale) == TSG_OK)
        s->eig_zero = tsg_stab_zero(o->eig_tol, escale, big, s->neig);
    return TSG_OK;
}

/* The output items of s beyond the verification: Newton's third law per
   strut in Pluecker coordinates (tsg_newton3_nodes, from the nodal
   balance's strut forces and reactions) and the contact distances. */
static tsg_status state_balance_contact(const nodes_run *w, tsg_step *s)
{
    const tsg_model *m = w->m;
    const unsigned want = w->o->output;
    tsg_status st = TSG_OK;
    if (want & TSG_OUTPUT_NEWTON3) {
        st = tsg_newton3_nodes(m, w->lv, s->nodes, s->strut_force, s->node_reaction,
                               s->constrained ? w->tie_extra : NULL, &s->newton3_max);
        if (st != TSG_OK)
            return st;
        s->computed |= TSG_OUTPUT_NEWTON3;
    }
    if (want & TSG_OUTPUT_CONTACT) {
        tsg_contact_report cr;
        st = tsg_contact_check(m, w->q, w->o->contact_radius * tsg_model_longest(m), &cr);
        if (st != TSG_OK)
            return st;
        s->strut_distance = cr.strut_distance;
        s->strut_pair[0] = cr.strut_a, s->strut_pair[1] = cr.strut_b;
        s->tie_distance = cr.tie_distance;
        s->tie_strut[0] = cr.tie, s->tie_strut[1] = cr.tie_strut;
        s->touching = cr.touching;
        s->computed |= TSG_OUTPUT_CONTACT;
    }
    return TSG_OK;
}

/* A minimiser's constraints at w->q (their values w->g and multipliers
   w->mult) into s: the tie multipliers, how many are active (within
   active_tol of the longest strut), the largest violation and
   |multiplier x value|; and the forces they exert, w->tie_extra (minus a
   tension constraint's multiplier) and w->node_up (a ground constraint's,
   at its node: those not supported in z, in node order, tsg_energy.h). */
static void store_constraints(nodes_run *w, tsg_step *s)
{
    const tsg_model *m = w->m;
    const unsigned flags = w->be ? w->o->constraints : 0;
    const size_t nt = tsg_model_nties(m), ntc = (flags & TSG_CON_TENSION) ? nt : 0;
    const double act = w->o->active_tol * tsg_model_longest(m);
    size_t i, k = ntc;
    if (w->nc == 0 || tsg_constraints(m, flags, w->q, w->g) != TSG_OK)
        return;
    memset(w->tie_extra, 0, nt * sizeof *w->tie_extra);
    memset(w->node_up, 0, tsg_model_nnodes(m) * sizeof *w->node_up);
    for (i = 0; i < ntc; i++) {
        s->tie_multiplier[i] = w->mult[i];
        w->tie_extra[i] = -w->mult[i];
    }
    for (i = 0; (flags & TSG_CON_GROUND) && i < tsg_model_nnodes(m); i++)
        if (!(tsg_model_supported(m, i) & TSG_SUPPORT_Z))
            w->node_up[i] = w->mult[k++];
    s->nactive = 0;
    for (k = 0; k < w->nc; k++) {
        s->nactive += w->g[k] <= act;
        s->infeasibility = fmax(s->infeasibility, -w->g[k]);
        s->complementarity = fmax(s->complementarity, fabs(w->mult[k] * w->g[k]));
    }
    s->constrained = s->nactive > 0;
}

/* Verifies w->q under w->lv (tsg_verify_nodes) and stores it as a new state
   at load factor lambda; whether it converged: the solver's status, the
   independent residual with the verification's multipliers, the
   constraints, the nodal balance and the reactions' balance, each within
   ftol (of the residual's yardstick, a length over the longest strut, a
   force over the yardstick over the longest strut; the reactions' balance,
   a sum over the nodes, that force times tsg_node_check.reaction_lever);
   kkt_tol for a minimiser's state that Newton did not polish.  A
   minimiser's constrained state is verified with the forces its active
   constraints exert (tsg_verify_nodes_constrained: the KKT stationarity),
   its complementarity and violation within kkt_tol. */
static tsg_status store_state(nodes_run *w, double lambda, int iterations, tsg_status step_status)
{
    const tsg_options *o = w->o;
    const double lmax = tsg_model_longest(w->m) > 0 ? tsg_model_longest(w->m) : 1;
    const double tol = !w->be || w->polished ? o->ftol : o->kkt_tol;
    const tsg_node_forces forces = { w->tie_extra, w->node_up };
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
        store_constraints(w, s);
    if (st == TSG_OK)
        st = tsg_verify_nodes_constrained(w->m, w->lv, w->q, s->constrained ? &forces : NULL, w->f,
                                          s->multiplier, s->nodes, s->strut_force, s->node_reaction,
                                          &c);
    if (st == TSG_OK) {
        s->residual_max = c.residual_max;
        s->residual_scale = c.residual_scale;
        s->constraint_max = c.constraint_max;
        s->nodal_imbalance = c.nodal_imbalance;
        s->reaction_balance = c.reaction_balance;
        w->scale_hint = c.residual_scale;
        st = state_stability(w, s, s->multiplier);
    }
    if (st == TSG_OK)
        st = state_balance_contact(w, s);
    if (step_status == TSG_OK && st != TSG_OK)
        step_status = st;
    ftol_force = tol * s->residual_scale / lmax;
    s->polished = w->be && w->polished;
    s->status = step_status;
    s->converged = step_status == TSG_OK && s->residual_max <= tol * s->residual_scale &&
                   s->constraint_max <= tol * lmax &&
                   (!c.two_force || s->nodal_imbalance <= ftol_force) &&
                   (!c.two_force || s->reaction_balance <= ftol_force * c.reaction_lever) &&
                   s->complementarity <= o->kkt_tol * s->residual_scale &&
                   s->infeasibility <= o->kkt_tol * lmax;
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

/* The polish of a minimiser's state (w->q, with its equalities'
   multipliers w->mu) by Newton on the KKT system, as for the thesis models
   with no constraint active (docs/solver.md): kept if Newton converges and
   moves no coordinate further than polish_radius (rad, or longest struts);
   otherwise the minimiser's state stays, and info->reason says why. */
static void polish(nodes_run *w, tsg_status *st, tsg_backend_info *info)
{
    const size_t nq = w->nq, ne = w->ne;
    tsg_backend_info pinfo;
    double moved = 0;
    size_t i;
    size_t used;
    tsg_status pst;
    memcpy(w->qsave, w->q, nq * sizeof *w->q);
    memcpy(w->musave, w->mu, ne * sizeof *w->mu);
    pst = newton(w, &pinfo);
    for (i = 0; i < nq; i++)
        moved = fmax(moved, fabs(w->q[i] - w->qsave[i]) / w->wt[i]);
    if (pst == TSG_OK && moved <= w->o->polish_radius) {
        w->polished = 1;
        info->iterations += pinfo.iterations;
        *st = TSG_OK;
        return;
    }
    memcpy(w->q, w->qsave, nq * sizeof *w->q);
    memcpy(w->mu, w->musave, ne * sizeof *w->mu);
    used = strlen(info->reason);
    if (pst == TSG_OK)
        snprintf(info->reason + used, sizeof info->reason - used,
                 "%sthe Newton polish was not kept: it moved %.3g, more than polish_radius %.3g",
                 used ? "; " : "", moved, w->o->polish_radius);
    else
        snprintf(info->reason + used, sizeof info->reason - used,
                 "%sthe Newton polish was not kept: %s", used ? "; " : "",
                 pinfo.reason[0] ? pinfo.reason : tsg_strerror(pst));
}

/* Whether a minimiser's inequality constraint is active at w->q (within
   active_tol of the longest strut). */
static int any_active(nodes_run *w)
{
    const double act = w->o->active_tol * tsg_model_longest(w->m);
    size_t k;
    if (w->nc == 0 || tsg_constraints(w->m, w->o->constraints, w->q, w->g) != TSG_OK)
        return 0;
    for (k = 0; k < w->nc; k++)
        if (w->g[k] <= act)
            return 1;
    return 0;
}

/* One solve of the current loads from w->q, w->mu: Newton, or the method's
   minimiser (the equalities' multipliers into w->mu) and, if polish is on
   and no inequality constraint is active, the Newton polish of its state
   (on an active set the minimiser's own state stays: the KKT polish of the
   thesis models does not take a structure of nodes yet). */
static tsg_status solve_loads(nodes_run *w, tsg_backend_info *info)
{
    tsg_status st;
    w->polished = 0;
    if (!w->be)
        return newton(w, info);
    memset(info, 0, sizeof *info);
    info->mult = w->mult, info->lower_mult = w->lower, info->upper_mult = w->upper;
    info->eq_mult = w->mu;
    st = w->be->solve(w->m, w->lv, w->active, w->o, w->bws, w->q, info);
    if ((st == TSG_OK || st == TSG_ENOCONV) && w->o->polish && !any_active(w))
        polish(w, &st, info);
    return st;
}

/* The message of a state that did not converge (the last stored). */
static void failure(nodes_run *w, const char *what, const tsg_backend_info *info)
{
    const tsg_step *s = tsg_result_last(w->r);
    w->r->status = TSG_ENOCONV;
    snprintf(w->r->message, sizeof w->r->message,
             "%s did not converge: %s; reached residual %.3g (tolerance %.3g), nodal imbalance "
             "%.3g, constraints %.3g",
             what,
             info->reason[0]            ? info->reason
             : s->status == TSG_ENOCONV ? "the state fails the independent verification"
                                        : tsg_strerror(s->status),
             s->residual_max,
             (!w->be || s->polished ? w->o->ftol : w->o->kkt_tol) * s->residual_scale,
             s->nodal_imbalance, s->constraint_max);
}

/* The start: the given nodes, or settled from them with no load (every
   admissible rigid motion then a gauge mode). */
static tsg_status start(nodes_run *w, char *msg, size_t msglen, int *ended)
{
    const tsg_model *m = w->m;
    tsg_backend_info info;
    tsg_status st = TSG_OK, bst = TSG_OK;
    size_t i, nodes[2];
    int its = 0;
    memset(&info, 0, sizeof info);
    /* a start state of the coordinates (tsg_problem_start_q: explore's
       starts), else the given nodes */
    if (w->p->start == TSG_START_Q)
        memcpy(w->q, w->p->q0, w->nq * sizeof *w->q);
    else
        st = tsg_model_start_state(m, w->q);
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
    if ((st = choose_gauge(w, 1, w->p->start == TSG_START_SETTLE)) != TSG_OK)
        return st;
    if (w->p->start == TSG_START_SETTLE) {
        bst = solve_loads(w, &info);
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
        s0->converged =
            (!w->be && s0->converged) || (s0->residual_max <= w->o->ftol * s0->residual_scale &&
                                          s0->constraint_max <= w->o->ftol * tsg_model_longest(m));
    }
    return finish(w);
}

/* The branch of a structure of nodes for tsg_branch_follow: states
   [q, mu] (the coordinates and the equalities' multipliers), Newton on the
   KKT system under the loads at the load factor (turning ones held from
   the last equilibrium), distances by the nodes; pa, pb: 3 nnodes each. */
typedef struct {
    nodes_run *w;
    double *pa, *pb;
} snap_ctx;

static int snap_solve(void *ctx, double lambda, double *x)
{
    snap_ctx *c = ctx;
    nodes_run *w = c->w;
    tsg_backend_info info;
    tsg_status st;
    if (tsg_model_load_vector(w->m, lambda, w->qlast, w->lv) != TSG_OK)
        return 0;
    memcpy(w->q, x, w->nq * sizeof *x);
    memcpy(w->mu, x + w->nq, w->ne * sizeof *x);
    st = newton(w, &info);
    memcpy(x, w->q, w->nq * sizeof *x);
    memcpy(x + w->nq, w->mu, w->ne * sizeof *x);
    return st == TSG_ENOMEM ? -1 : st == TSG_OK;
}

/* The largest move of a node between the states q1 and q2 (pa, pb: 3
   nnodes each), over the longest strut. */
static double nodes_distance(const tsg_model *m, const double *q1, const double *q2, double *pa,
                             double *pb)
{
    const size_t n3 = 3 * tsg_model_nnodes(m);
    double d = 0;
    size_t i;
    tsg_model_node_positions(m, q1, pa);
    tsg_model_node_positions(m, q2, pb);
    for (i = 0; i < n3; i++)
        d = fmax(d, fabs(pa[i] - pb[i]));
    return d / tsg_model_longest(m);
}

static double snap_distance(void *ctx, const double *x1, const double *x2)
{
    snap_ctx *c = ctx;
    return nodes_distance(c->w->m, x1, x2, c->pa, c->pb);
}

/* Whether the converged state cur at load step s may have left the branch
   of the last equilibrium w->qlast (prev): its stability index changed as
   across a fold (tsg_branch_class_crossed), or (from step 2 on) its nodes lie further
   from the secant 2 q_{s-1} - q_{s-2} than that secant moved from the last
   equilibrium (the step's expected change) and than polish_radius.
   start: nq, scratch. */
static int left_branch_suspect(nodes_run *w, snap_ctx *c, size_t s, const tsg_step *prev,
                               const tsg_step *cur, double *start)
{
    size_t i;
    if (tsg_branch_class_crossed(prev, cur))
        return 1;
    if (s < 2 || prev->snap_through)
        return 0; /* no secant: none before, or across a snap */
    for (i = 0; i < w->nq; i++)
        start[i] = 2 * w->qlast[i] - w->qprev[i];
    return nodes_distance(w->m, cur->q, start, c->pa, c->pb) >
           fmax(nodes_distance(w->m, start, w->qlast, c->pa, c->pb), w->o->polish_radius);
}

/* The step solved again at lambda from the state `from` ([q, mu]), that
   state replacing the last stored; *its and info take its solve. */
static tsg_status solve_again(nodes_run *w, const double *from, double lambda, int *its,
                              tsg_backend_info *info)
{
    tsg_status bst;
    memcpy(w->q, from, w->nq * sizeof *w->q);
    memcpy(w->mu, from + w->nq, w->ne * sizeof *w->mu);
    tsg_result_pop(w->r);
    bst = solve_loads(w, info);
    *its += info->iterations;
    return store_state(w, lambda, *its, bst);
}

/* Whether the state's class is known and no minimum. */
static int no_minimum(const tsg_step *s)
{
    return s->stab_class != TSG_STAB_UNKNOWN && s->stab_class != TSG_STAB_MINIMUM;
}

/* The structure's snap on Newton's path: the step solved again at lambda
   from the state `from` (the branch's last) by a minimiser that takes
   equality constraints (SLSQP, else Ipopt; none built: nothing done), whose
   descent of Pi is the snap, its state polished by Newton.  A minimiser's
   path needs none (solve_again is its descent). */
static tsg_status snap_descent(nodes_run *w, const double *from, double lambda, int *its,
                               tsg_backend_info *info)
{
    tsg_status st;
    if (w->be)
        return TSG_OK;
    if (!w->snap_be) {
        const tsg_backend *be = tsg_backend_for(TSG_METHOD_SLSQP);
        if (!be)
            be = tsg_backend_for(TSG_METHOD_IPOPT);
        if (!be)
            return TSG_OK;
        w->be = w->snap_be = be;
        st = alloc_minimiser(w);
        w->be = NULL;
        if (st != TSG_OK)
            return st;
    }
    w->be = w->snap_be;
    st = solve_again(w, from, lambda, its, info);
    w->be = NULL;
    return st;
}

/* After load step s at lambda, the state stored and w->q, w->mu its: if
   the state did not converge, or is suspect (left_branch_suspect), the
   branch of the last equilibrium followed to lambda in sub-steps
   (tsg_branch_follow).  If it ends before, the step is a snap-through (an
   event of the result): a state that converged stays the one reached; one
   that did not is solved again from the branch's last state, by the
   method, then on Newton's path by a minimiser (snap_descent): the
   structure's own snap (if that fails too, the event says so with no state
   after it).  If the branch reaches another state at lambda than the
   step's converged one, the step is solved again from the branch's state,
   which replaces it if the solve confirms it there (within polish_radius:
   a minimiser leaves a branch state that is no minimum, and its own state
   then stands).  On return w->lv holds the step's loads, w->q and w->mu
   the stored state; info the last solve's account. */
static tsg_status snap_check(nodes_run *w, size_t s, double lambda, int *its,
                             tsg_backend_info *info)
{
    const tsg_model *m = w->m;
    const size_t nq = w->nq, ne = w->ne, nx = nq + ne, n3 = 3 * tsg_model_nnodes(m);
    const double lam_prev = (double)(s - 1) / (double)w->p->steps;
    const tsg_step *prev = tsg_result_step(w->r, w->r->nsteps - 2);
    tsg_step *cur = tsg_result_last(w->r);
    const int failed = !cur->converged;
    double *buf, *x, *x0, *xb, *cq, *start;
    snap_ctx c;
    tsg_branch b;
    tsg_branch_end end;
    tsg_status st = TSG_OK;
    int same;
    if (!prev || !prev->converged || cur->constrained || prev->constrained)
        return TSG_OK;
    buf = malloc((4 * nx + 2 * n3 + nq + 1) * sizeof *buf);
    if (!buf)
        return TSG_ENOMEM;
    x = buf, x0 = x + nx, xb = x0 + nx, cq = xb + nx, start = cq + nx;
    c.w = w, c.pa = start + nq, c.pb = c.pa + n3;
    if (!failed && !left_branch_suspect(w, &c, s, prev, cur, start)) {
        free(buf);
        return TSG_OK;
    }
    /* the state reached, and the branch's last two */
    memcpy(cq, w->q, nq * sizeof *cq);
    memcpy(cq + nq, w->mu, ne * sizeof *cq);
    memcpy(x0, w->qlast, nq * sizeof *x0);
    memcpy(x0 + nq, w->mulast, ne * sizeof *x0);
    memcpy(xb, w->qprev, nq * sizeof *xb);
    memcpy(xb + nq, w->muprev, ne * sizeof *xb);
    b.nx = nx, b.ctx = &c, b.solve = snap_solve, b.distance = snap_distance;
    /* whether the sub-steps' loads at lam_prev are the last equilibrium's
       own (not so for loads that turn in steps) */
    same = prev->lv && tsg_model_load_vector(m, lam_prev, w->qlast, w->lv) == TSG_OK &&
           memcmp(prev->lv, w->lv, TSG_LV * tsg_model_nbodies(m) * sizeof *prev->lv) == 0;
    /* the secant through the state before the last, if it is an
       equilibrium (the start need not be) on the branch (not across a
       snap) */
    st = tsg_branch_follow(
        &b,
        s >= 2 && (s >= 3 || tsg_result_step(w->r, 0)->converged) && !prev->snap_through ? xb
                                                                                         : NULL,
        (double)(s - 2) / (double)w->p->steps, x0, lam_prev, lambda, w->o->snap_min_step,
        w->o->snap_ratio, w->o->polish_radius, same, x, &end);
    if (st == TSG_OK)
        st = tsg_model_load_vector(m, lambda, w->qlast, w->lv);
    if (st == TSG_OK && end.ended) {
        tsg_snap_event e;
        memset(&e, 0, sizeof e);
        if (failed) {
            /* the structure's snap: from the branch's last state */
            st = solve_again(w, x, lambda, its, info);
            if (st == TSG_OK && !tsg_result_last(w->r)->converged)
                st = snap_descent(w, x, lambda, its, info);
            cur = tsg_result_last(w->r);
        }
        e.step = w->r->nsteps - 1;
        e.from_load_factor = lam_prev, e.to_load_factor = lambda;
        e.lo = end.lo, e.hi = end.hi;
        e.jump = e.pi_before = e.pi_after = NAN;
        e.to_class = TSG_STAB_UNKNOWN;
        if (st == TSG_OK && cur->converged) {
            e.jump = nodes_distance(m, x, cur->q, c.pa, c.pb) * tsg_model_longest(m);
            e.pi_after = cur->pi;
            e.to_class = cur->stab_class, e.to_index = cur->stab_index;
            cur->snap_through = 1;
        }
        if (st == TSG_OK && tsg_model_load_vector(m, end.lo, w->qlast, w->lv) == TSG_OK)
            (void)tsg_energy(m, w->lv, x, &e.pi_before, NULL, NULL);
        if (st == TSG_OK)
            st = tsg_result_add_snap(w->r, &e);
        if (st == TSG_OK)
            st = tsg_model_load_vector(m, lambda, w->qlast, w->lv);
    } else if (st == TSG_OK && !failed && !end.unknown &&
               nodes_distance(m, x, cq, c.pa, c.pb) > w->o->polish_radius) {
        /* the branch goes on to another state: that state stored instead
           if the method's solve stays there (a minimiser leaves a state
           that is no minimum), else the state reached stands */
        tsg_status bst;
        memcpy(w->q, x, nq * sizeof *w->q);
        memcpy(w->mu, x + nq, ne * sizeof *w->mu);
        bst = solve_loads(w, info);
        *its += info->iterations;
        if (bst == TSG_OK && nodes_distance(m, w->q, x, c.pa, c.pb) <= w->o->polish_radius) {
            tsg_result_pop(w->r);
            st = store_state(w, lambda, *its, bst);
            if (st == TSG_OK && w->be && no_minimum(tsg_result_last(w->r)))
                /* a stationary point that is no minimum, where a minimiser
                   stops: its own state stands */
                st = solve_again(w, cq, lambda, its, info);
        } else {
            memcpy(w->q, cq, nq * sizeof *w->q);
            memcpy(w->mu, cq + nq, ne * sizeof *w->mu);
        }
    } else {
        /* the same state, or nothing known of the branch: the state stands */
        memcpy(w->q, cq, nq * sizeof *w->q);
        memcpy(w->mu, cq + nq, ne * sizeof *w->mu);
    }
    free(buf);
    return st;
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
        st = choose_gauge(w, 0, 1);
    if (st != TSG_OK)
        return st;
    for (order = s >= 2 && w->o->predictor != TSG_PREDICT_NONE ? 1 : 0; order >= 0; order--) {
        for (i = 0; i < nq; i++)
            w->q[i] = order ? 2 * w->qlast[i] - w->qprev[i] : w->qlast[i];
        for (i = 0; i < ne; i++)
            w->mu[i] = order ? 2 * w->mulast[i] - w->muprev[i] : w->mulast[i];
        bst = solve_loads(w, &info);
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
        if ((st = choose_gauge(w, 0, 1)) != TSG_OK)
            return st;
        if (memcmp(held_before, w->gauge, w->ngauge * sizeof *w->gauge) != 0) {
            tsg_result_pop(w->r);
            bst = solve_loads(w, &info);
            its += info.iterations;
            if ((st = store_state(w, lambda, its, bst)) != TSG_OK)
                return st;
        }
    }
    if ((st = snap_check(w, s, lambda, &its, &info)) != TSG_OK)
        return st;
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

tsg_status tsg_nodes_check_loads(const tsg_model *m, const tsg_options *o, char *msg, size_t msglen)
{
    tsg_rigid_info ri;
    double *q, *lv;
    tsg_status st;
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

/* The checks on entry of a general problem, on its finalised copy m. */
static tsg_status check_entry(const tsg_problem *p, tsg_model *m, char *msg, size_t msglen)
{
    const tsg_options *o = &p->options;
    const tsg_backend *be;
    tsg_status st;
    if (tsg_options_check(o, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    if (tsg_model_finalise(m, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    if ((st = tsg_solve_check_method(o, &be, msg, msglen)) != TSG_OK)
        return st;
    if (o->method != TSG_METHOD_NEWTON && o->method != TSG_METHOD_SLSQP &&
        o->method != TSG_METHOD_IPOPT && tsg_model_neq(m) > 0) {
        tsg_say(msg, msglen,
                "method %s takes no equality constraint, and this structure has %zu (a node "
                "shared by struts, a supported strut tip): use slsqp, ipopt or newton",
                tsg_method_name(o->method), tsg_model_neq(m));
        return TSG_EINVAL;
    }
    if (p->start == TSG_START_TOPS || (p->start == TSG_START_Q && !p->q0)) {
        tsg_say(msg, msglen,
                "a structure of nodes and members starts from its nodes (or "
                "settles from them, or from a state of its coordinates), not from tops");
        return TSG_EINVAL;
    }
    /* the loads at full load against the admissible translations */
    return tsg_nodes_check_loads(m, o, msg, msglen);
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
    w.be = p->options.method == TSG_METHOD_NEWTON ? NULL : tsg_backend_for(p->options.method);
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
