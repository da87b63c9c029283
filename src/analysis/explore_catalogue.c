/* SPDX-License-Identifier: MIT */
/* The catalogue of an exploration: its accessors, and the verification and
   sorting of the merged entries into it (tsg_explorer_finish). */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "analysis/driver.h"
#include "analysis/explore_impl.h"
#include "analysis/explore_parts.h"
#include "core/status_impl.h"
#include "core/problem_impl.h" /* the problem's model and options */
#include "tsg_energy.h"
#include "tsg_verify.h"

/* ------------------------------------------------------------ catalogue */

struct tsg_catalogue {
    tsg_model *model;
    size_t count;
    size_t dropped; /* entries left out by valid_only */
    tsg_equilibrium *eq;
    double **data; /* per entry, the arrays of eq[k] */
    tsg_catalogue_info info;
    double t_solve, t_merge, t_verify;
};

void tsg_catalogue_free(tsg_catalogue *c)
{
    size_t k;
    if (!c)
        return;
    if (c->data)
        for (k = 0; k < c->count; k++)
            free(c->data[k]);
    free(c->data);
    free(c->eq);
    tsg_model_free(c->model);
    free(c);
}

size_t tsg_catalogue_count(const tsg_catalogue *c)
{
    return c ? c->count : 0;
}

const tsg_equilibrium *tsg_catalogue_entry(const tsg_catalogue *c, size_t k)
{
    return c && k < c->count ? &c->eq[k] : NULL;
}

void tsg_catalogue_info_get(const tsg_catalogue *c, tsg_catalogue_info *info)
{
    *info = c->info;
}

const tsg_model *tsg_catalogue_model(const tsg_catalogue *c)
{
    return c->model;
}

void tsg_catalogue_timing(const tsg_catalogue *c, double *solve, double *merge, double *verify)
{
    if (solve)
        *solve = c->t_solve;
    if (merge)
        *merge = c->t_merge;
    if (verify)
        *verify = c->t_verify;
}

static int by_pi(const void *a, const void *b)
{
    const tsg_equilibrium *x = a, *y = b;
    if (x->pi < y->pi)
        return -1;
    if (x->pi > y->pi)
        return 1;
    return (x->first_start > y->first_start) - (x->first_start < y->first_start);
}

/* Verifies entry e with a one-step solve from its state (stability on) and
   fills *eq, whose arrays live in data. */
static tsg_status verify_entry(tsg_explorer *ex, const entry *e, tsg_equilibrium *eq, double *data)
{
    const size_t n = ex->n, nq = ex->nq, nt = ex->nt;
    const size_t nn = ex->general ? tsg_model_nnodes(ex->model) : 0;
    tsg_problem *p = ex->w[0].p;
    tsg_options *po = tsg_problem_options(p);
    double *q = data, *E = q + nq, *A = E + 3 * n, *tl = A + 3 * n, *tt = tl + nt;
    double *eig = tt + nt, *sq = eig + nq, *X = sq + nq, *sf = X + 3 * nn, *re = sf + n;
    tsg_result *r = NULL;
    const tsg_step *s;
    tsg_status st;
    size_t i, j;
    memset(eq, 0, sizeof *eq);
    eq->q = q, eq->E = E, eq->A = A, eq->tie_length = tl, eq->tie_tension = tt;
    eq->eig = eig, eq->start_q = sq;
    eq->nq = nq;
    if (ex->general) {
        eq->nodes = X, eq->strut_force = sf, eq->node_reaction = re;
        tsg_model_node_positions(ex->model, e->q, X);
        for (j = 0; j < n; j++)
            sf[j] = NAN;
        memset(re, 0, 3 * nn * sizeof *re);
    }
    eq->starts = e->count;
    eq->first_start = e->first;
    tsg_explore_draw_start(ex->model, &ex->o, ex->q0, ex->qL, ex->lmax, e->first, sq);
    eq->path_end = e->path_end;
    memcpy(q, e->q, nq * sizeof *q);
    eq->pi = e->pi;
    eq->stab_class = TSG_STAB_UNKNOWN;
    eq->residual_max = eq->residual_scale = eq->newton3_max = NAN;
    eq->nodal_imbalance = eq->reaction_balance = eq->constraint_max = NAN;
    po->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON; /* not catalogued */
    st = tsg_problem_start_q(p, q);
    if (st == TSG_OK)
        st = tsg_solve(p, &r, NULL, 0);
    po->output = 0;
    if (st == TSG_ENOMEM)
        return st;
    if (r) {
        s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        memcpy(ex->cq, s->q, nq * sizeof *ex->cq);
        tsg_explore_canonical(ex, ex->cq);
        tsg_explore_points(ex, ex->cq, ex->pw);
        eq->verified = tsg_result_status(r) == TSG_OK && tsg_result_nsteps(r) == 2 &&
                       s->converged && tsg_explore_distance(ex, ex->pw, ex->cq, e) <= ex->o.tol;
        if (eq->verified) {
            memcpy(q, ex->cq, nq * sizeof *q);
            tsg_energy(ex->model, ex->lv, q, &eq->pi, NULL, NULL);
        }
        eq->residual_max = s->residual_max;
        eq->residual_scale = s->residual_scale;
        eq->newton3_max = s->newton3_max;
        eq->stab_class = s->stab_class;
        if (ex->general && eq->verified) {
            /* what tsg_solve's state holds (src/analysis/solve_nodes.c) */
            memcpy(X, s->nodes, 3 * nn * sizeof *X);
            memcpy(sf, s->strut_force, n * sizeof *sf);
            memcpy(re, s->node_reaction, 3 * nn * sizeof *re);
        }
        if (ex->general) {
            eq->nodal_imbalance = s->nodal_imbalance;
            eq->reaction_balance = s->reaction_balance;
            eq->constraint_max = s->constraint_max;
        }
        eq->stab_index = s->stab_index;
        eq->neig = s->neig;
        if (s->eig)
            memcpy(eig, s->eig, s->neig * sizeof *eig);
        tsg_result_free(r);
    }
    if (ex->general) {
        size_t nd[2];
        for (j = 0; j < n; j++) {
            tsg_model_strut_nodes(ex->model, j, nd);
            memcpy(E + 3 * j, X + 3 * nd[0], 3 * sizeof *E);
            memcpy(A + 3 * j, X + 3 * nd[1], 3 * sizeof *A);
        }
    } else {
        tsg_model_points(ex->model, q, E, A);
    }
    tsg_model_tie_lengths(ex->model, q, tl);
    eq->min_tension = INFINITY;
    for (i = 0; i < nt; i++) {
        tt[i] = tsg_tie_tension(tsg_model_tie(ex->model, i), tl[i]);
        if (tt[i] < eq->min_tension) {
            eq->min_tension = tt[i];
            eq->min_tension_tie = i;
        }
    }
    eq->taut = !(eq->min_tension <= 0);
    eq->min_top_z = INFINITY;
    for (j = 0; j < n; j++)
        if (A[3 * j + 2] < eq->min_top_z) {
            eq->min_top_z = A[3 * j + 2];
            eq->lowest_strut = j;
        }
    eq->above_ground = eq->min_top_z >= 0;
    if (ex->general) {
        /* a structure of nodes has no floor (docs/explore.md); its lowest
           node is reported */
        eq->above_ground = 1;
        eq->min_top_z = INFINITY;
        for (i = 0; i < nn; i++)
            eq->min_top_z = fmin(eq->min_top_z, X[3 * i + 2]);
        tsg_explore_contact_nodes(ex->model, X, ex->o.radius, &eq->contact);
    } else {
        st = tsg_contact_check(ex->model, q, ex->o.radius, &eq->contact);
        if (st != TSG_OK)
            return st;
    }
    eq->valid = eq->taut && eq->above_ground && !eq->contact.touching;
    return TSG_OK;
}

tsg_status tsg_explorer_finish(tsg_explorer *ex, tsg_catalogue **out, char *msg, size_t msglen)
{
    tsg_catalogue *c = calloc(1, sizeof *c);
    const size_t nn = ex->general ? tsg_model_nnodes(ex->model) : 0;
    const size_t per = ex->nq + 6 * ex->n + 2 * ex->nt + ex->nq + ex->nq + 6 * nn + ex->n + 1;
    double t0 = tsg_seconds();
    tsg_status st = TSG_OK;
    size_t k;
    *out = NULL;
    if (!c)
        goto oom;
    c->t_solve = ex->t_run0 > 0 ? t0 - ex->t_run0 : 0;
    c->t_merge = ex->t_merge;
    c->eq = calloc(ex->nent ? ex->nent : 1, sizeof *c->eq);
    c->data = calloc(ex->nent ? ex->nent : 1, sizeof *c->data);
    if (!c->eq || !c->data)
        goto oom;
    st = tsg_explore_copy_model(ex->model, ex->q0, &c->model);
    if (st != TSG_OK)
        goto fail;
    for (k = 0; k < ex->nent; k++) {
        c->data[k] = malloc(per * sizeof **c->data);
        if (!c->data[k])
            goto oom;
        c->count = k + 1;
        st = verify_entry(ex, &ex->ent[k], &c->eq[k], c->data[k]);
        if (st != TSG_OK)
            goto fail;
    }
    /* valid_only: the entries that are not valid tensegrities go */
    if (ex->o.valid_only) {
        size_t kept = 0;
        for (k = 0; k < c->count; k++) {
            if (c->eq[k].valid) {
                c->eq[kept] = c->eq[k];
                c->data[kept++] = c->data[k];
            } else {
                free(c->data[k]);
                c->dropped++;
            }
        }
        c->count = kept;
    }
    /* sort the entries and their data together */
    {
        struct pair {
            tsg_equilibrium eq;
            double *data;
        } *pr = malloc((c->count ? c->count : 1) * sizeof *pr);
        if (!pr)
            goto oom;
        for (k = 0; k < c->count; k++)
            pr[k].eq = c->eq[k], pr[k].data = c->data[k];
        qsort(pr, c->count, sizeof *pr, by_pi); /* eq is the first member */
        for (k = 0; k < c->count; k++)
            c->eq[k] = pr[k].eq, c->data[k] = pr[k].data;
        free(pr);
    }
    c->info.starts = ex->total;
    c->info.dropped_invalid = c->dropped;
    c->info.path_end_found = ex->qL != NULL;
    c->info.attempted = ex->attempted;
    c->info.converged = ex->converged;
    memcpy(c->info.failed, ex->failed, sizeof ex->failed);
    c->info.interrupted = ex->attempted < ex->total;
    c->info.iterations = ex->iterations;
    c->info.seed = ex->o.seed;
    c->info.method = tsg_problem_options_const(ex->w[0].p)->method;
    c->info.rigid_mask = ex->rigid;
    c->info.symmetry_order = ex->nsym;
    c->info.symmetry_requested = ex->o.symmetry != TSG_SYMMETRY_NONE;
    c->info.mirror_order = ex->nmirror;
    c->info.symmetry_cut = ex->relabel_cut;
    c->info.tol = ex->o.tol;
    c->info.radius = ex->o.radius;
    c->info.lmax = ex->lmax;
    c->info.options = ex->o;
    if (c->info.options.directions == TSG_DIRECTIONS_AUTO)
        c->info.options.directions = ex->general ? TSG_DIRECTIONS_SPHERE : TSG_DIRECTIONS_ANGLES;
    c->info.options.stop = NULL;
    c->info.options.stop_user = NULL;
    c->t_verify = tsg_seconds() - t0;
    *out = c;
    return TSG_OK;
oom:
    st = TSG_ENOMEM;
fail:
    tsg_say(msg, msglen, "%s", tsg_strerror(st));
    tsg_catalogue_free(c);
    return st;
}
