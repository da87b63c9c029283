/* SPDX-License-Identifier: MIT */
/* Results: the verified states of a load path. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/result_impl.h"
#include "tsg_energy.h"

tsg_result *tsg_result_alloc(const tsg_model *model, size_t cap, int streamed)
{
    tsg_result *r = calloc(1, sizeof *r);
    size_t k;
    if (!r)
        return NULL;
    if (streamed)
        cap = TSG_RESULT_WINDOW;
    r->model = tsg_model_copy(model);
    r->steps = calloc(cap ? cap : 1, sizeof *r->steps);
    if (!r->model || !r->steps) {
        tsg_model_free(r->model);
        free(r->steps);
        free(r);
        return NULL;
    }
    r->cap = cap;
    r->streamed = streamed;
    r->first_slack = SIZE_MAX;
    for (k = 0; k < TSG_RESULT_WINDOW; k++)
        r->held[k] = SIZE_MAX;
    return r;
}

/* Every array of a state lives in one block, at s->q. */
static void step_free(tsg_step *s)
{
    free(s->q);
    memset(s, 0, sizeof *s);
}

void tsg_result_free(tsg_result *r)
{
    size_t i;
    if (!r)
        return;
    for (i = 0; i < (r->streamed ? r->cap : r->nsteps); i++)
        if (!r->streamed || r->held[i] != SIZE_MAX)
            step_free(&r->steps[i]);
    free(r->steps);
    free(r->changes);
    free(r->snaps);
    tsg_model_free(r->model);
    free(r);
}

/* The slot of state i, or NULL if it is not held (released, or not yet
   stored). */
static tsg_step *slot_of(const tsg_result *r, size_t i)
{
    size_t k;
    if (i >= r->nsteps)
        return NULL;
    if (!r->streamed)
        return &r->steps[i];
    for (k = 0; k < r->cap; k++)
        if (r->held[k] == i)
            return &r->steps[k];
    return NULL;
}

/* A streamed result about to store state r->nsteps: releases every state
   but the start, the last and the first slack one, and returns a free slot
   (or NULL). */
static tsg_step *free_slot(tsg_result *r)
{
    tsg_step *free_one = NULL;
    size_t k;
    for (k = 0; k < r->cap; k++) {
        size_t h = r->held[k];
        if (h != SIZE_MAX && h != 0 && h + 1 < r->nsteps && h != r->first_slack) {
            step_free(&r->steps[k]);
            r->held[k] = SIZE_MAX;
        }
        if (r->held[k] == SIZE_MAX && !free_one) {
            free_one = &r->steps[k];
            r->held[k] = r->nsteps;
        }
    }
    return free_one;
}

/* The sizes of a state's arrays: n struts, nt ties (at least 1), nq
   coordinates, nb bodies, nf the room of the eigenvalues, nn nodes; for a
   general model ng = 1 (its strut forces, reactions and multipliers), ne
   equations. */
typedef struct {
    size_t n, ntt, nq, nb, nf, nn, ng, ne, nbar;
} step_dims;

static step_dims dims_of(const tsg_model *m)
{
    step_dims d;
    const size_t nf = tsg_model_nfree(m);
    d.n = tsg_model_nstruts(m);
    d.ntt = tsg_model_nties(m) ? tsg_model_nties(m) : 1;
    d.ng = tsg_model_is_general(m) != 0;
    d.nq = tsg_model_nq(m);
    d.nb = tsg_model_nbodies(m);
    d.nf = d.ng ? d.nq : nf;
    d.nf = d.nf ? d.nf : 1;
    d.nn = d.ng ? tsg_model_nnodes(m) : 2 * d.n;
    d.ne = tsg_model_neq(m);
    d.nbar = d.ng ? tsg_model_nbars(m) : 0;
    return d;
}

/* Sizes of a state's block: the doubles that every state keeps, the slack
   flags padded to a whole number of doubles, then E, A, lv and the nodes. */
static void block_sizes(const tsg_result *r, size_t *keep, size_t *flags, size_t *points)
{
    const step_dims d = dims_of(r->model);
    const size_t n = d.n, ntt = d.ntt;
    *keep = d.nq + ntt + ntt + 6 * ntt + 3 * n + 3 * n + d.nf + ntt + n + 2 * n +
            d.ng * (n + d.nbar + 3 * d.nn + d.ne);
    *flags = (ntt + sizeof(double) - 1) / sizeof(double);
    *points = 3 * n + 3 * n + TSG_LV * d.nb + 3 * d.nn;
}

/* Points the arrays of s into its block b (s->q == b). */
static void block_layout(const tsg_result *r, tsg_step *s, double *b, int with_points)
{
    const step_dims d = dims_of(r->model);
    const size_t n = d.n, ntt = d.ntt;
    size_t keep, flags, points;
    block_sizes(r, &keep, &flags, &points);
    s->q = b, b += d.nq;
    s->tie_length = b, b += ntt;
    s->tie_tension = b, b += ntt;
    s->plucker = b, b += 6 * ntt;
    s->reaction_force = b, b += 3 * n;
    s->reaction_moment = b, b += 3 * n;
    s->eig = b, b += d.nf;
    s->tie_multiplier = b, b += ntt;
    s->ground_multiplier = b, b += n;
    s->slot_force = b, b += 2 * n;
    s->strut_force = d.ng ? b : NULL, b += d.ng * (n + d.nbar);
    s->node_reaction = d.ng ? b : NULL, b += d.ng * 3 * d.nn;
    s->multiplier = d.ng && d.ne ? b : NULL, b += d.ng * d.ne;
    s->slack = (unsigned char *)b, b += flags;
    s->E = with_points ? b : NULL, b += 3 * n;
    s->A = with_points ? b : NULL, b += 3 * n;
    s->lv = with_points ? b : NULL, b += TSG_LV * d.nb;
    s->nodes = with_points ? b : NULL;
}

static tsg_step *push(tsg_result *r, int with_points)
{
    size_t keep, flags, points;
    tsg_step *s;
    double *b;
    if (r->streamed)
        s = free_slot(r);
    else
        s = r->nsteps < r->cap ? &r->steps[r->nsteps] : NULL;
    if (!s)
        return NULL;
    memset(s, 0, sizeof *s);
    block_sizes(r, &keep, &flags, &points);
    s->nodal_imbalance = s->constraint_max = s->reaction_balance = s->line_index = NAN;
    b = calloc(keep + flags + (with_points ? points : 0), sizeof(double)); /* zeroed */
    if (!b) {
        if (r->streamed)
            r->held[s - r->steps] = SIZE_MAX;
        return NULL;
    }
    block_layout(r, s, b, with_points);
    s->stab_class = TSG_STAB_UNKNOWN;
    r->nsteps++;
    return s;
}

tsg_step *tsg_result_push(tsg_result *r)
{
    return push(r, 1);
}

tsg_step *tsg_result_push_thin(tsg_result *r)
{
    return push(r, 0);
}

void tsg_result_pop(tsg_result *r)
{
    tsg_step *s = tsg_result_last(r);
    if (!s)
        return;
    step_free(s);
    if (r->streamed)
        r->held[s - r->steps] = SIZE_MAX;
    r->nsteps--;
}

tsg_status tsg_result_thicken_last(tsg_result *r)
{
    size_t keep, flags, points;
    tsg_step *s;
    double *b;
    s = tsg_result_last(r);
    if (!s)
        return TSG_EINVAL;
    if (s->E)
        return TSG_OK;
    block_sizes(r, &keep, &flags, &points);
    b = realloc(s->q, (keep + flags + points) * sizeof(double));
    if (!b)
        return TSG_ENOMEM;
    block_layout(r, s, b, 1);
    memset(s->E, 0, points * sizeof(double));
    return TSG_OK;
}

tsg_step *tsg_result_last(tsg_result *r)
{
    return r->nsteps ? slot_of(r, r->nsteps - 1) : NULL;
}

tsg_status tsg_result_finish_state(tsg_result *r, tsg_state_callback on_state, void *user)
{
    const size_t i = r->nsteps - 1;
    const tsg_step *s = slot_of(r, i), *a = i ? slot_of(r, i - 1) : NULL;
    if (!s)
        return TSG_EINVAL;
    r->iterations += s->iterations;
    if (s->nslack && r->first_slack == SIZE_MAX)
        r->first_slack = i;
    /* a change of class between this state and the one before it */
    if (a && a->stab_class != TSG_STAB_UNKNOWN && s->stab_class != TSG_STAB_UNKNOWN &&
        (a->stab_class != s->stab_class || a->stab_index != s->stab_index)) {
        tsg_stab_change *c;
        if (r->nchanges == r->capchanges) {
            size_t cap = r->capchanges ? 2 * r->capchanges : 8;
            tsg_stab_change *grown = realloc(r->changes, cap * sizeof *grown);
            if (!grown)
                return TSG_ENOMEM;
            r->changes = grown, r->capchanges = cap;
        }
        c = &r->changes[r->nchanges++];
        c->state = i;
        c->from_class = a->stab_class, c->from_index = a->stab_index;
        c->from_load_factor = a->load_factor;
        c->to_class = s->stab_class, c->to_index = s->stab_index;
        c->to_load_factor = s->load_factor;
        c->constrained = a->constrained || s->constrained;
    }
    return on_state ? on_state(r, i, user) : TSG_OK;
}

tsg_status tsg_result_add_snap(tsg_result *r, const tsg_snap_event *e)
{
    if (r->nsnaps == r->capsnaps) {
        size_t cap = r->capsnaps ? 2 * r->capsnaps : 4;
        tsg_snap_event *grown = realloc(r->snaps, cap * sizeof *grown);
        if (!grown)
            return TSG_ENOMEM;
        r->snaps = grown, r->capsnaps = cap;
    }
    r->snaps[r->nsnaps++] = *e;
    return TSG_OK;
}

size_t tsg_result_nsnaps(const tsg_result *r)
{
    return r->nsnaps;
}
const tsg_snap_event *tsg_result_snap(const tsg_result *r, size_t k)
{
    return k < r->nsnaps ? &r->snaps[k] : NULL;
}

tsg_status tsg_result_status(const tsg_result *r)
{
    return r->status;
}
const char *tsg_result_message(const tsg_result *r)
{
    return r->message[0] ? r->message : tsg_strerror(r->status);
}
size_t tsg_result_nsteps(const tsg_result *r)
{
    return r->nsteps;
}
size_t tsg_result_load_steps(const tsg_result *r)
{
    return r->load_steps;
}
const tsg_step *tsg_result_step(const tsg_result *r, size_t i)
{
    return slot_of(r, i);
}
int tsg_result_streamed(const tsg_result *r)
{
    return r->streamed;
}
size_t tsg_result_first_slack(const tsg_result *r)
{
    return r->first_slack == SIZE_MAX ? r->nsteps : r->first_slack;
}
long tsg_result_iterations(const tsg_result *r)
{
    return r->iterations;
}
size_t tsg_result_nchanges(const tsg_result *r)
{
    return r->nchanges;
}
const tsg_stab_change *tsg_result_change(const tsg_result *r, size_t k)
{
    return k < r->nchanges ? &r->changes[k] : NULL;
}
const tsg_model *tsg_result_model(const tsg_result *r)
{
    return r->model;
}
tsg_method tsg_result_method(const tsg_result *r)
{
    return r->method;
}
unsigned tsg_result_rigid_mask(const tsg_result *r)
{
    return r->rigid_mask;
}
size_t tsg_result_ngauge(const tsg_result *r)
{
    return r->ngauge;
}
size_t tsg_result_gauge(const tsg_result *r, size_t i)
{
    return i < r->ngauge ? r->gauge[i] : SIZE_MAX;
}
size_t tsg_result_gauge_modes(const tsg_result *r, double modes[36], double centre[3])
{
    if (modes)
        memcpy(modes, r->gauge_modes, 6 * r->ngauge_modes * sizeof *modes);
    if (centre)
        memcpy(centre, r->gauge_centre, sizeof r->gauge_centre);
    return r->ngauge_modes;
}
void tsg_result_timing(const tsg_result *r, double *solve_seconds, double *verify_seconds)
{
    if (solve_seconds)
        *solve_seconds = r->t_solve;
    if (verify_seconds)
        *verify_seconds = r->t_verify;
}

int tsg_result_slack_event(const tsg_result *r, tsg_slack_event *out)
{
    if (!r->has_slack_event)
        return 0;
    if (out)
        *out = r->slack_event;
    return 1;
}

int tsg_result_newton_comparison(const tsg_result *r, tsg_newton_comparison *out)
{
    if (!r->has_comparison)
        return 0;
    if (out)
        *out = r->comparison;
    return 1;
}

int tsg_result_yin(const tsg_result *r, double out[4])
{
    if (!r->has_yin)
        return 0;
    memcpy(out, r->yin, sizeof r->yin);
    return 1;
}

const char *tsg_stab_class_name(tsg_stab_class c)
{
    switch (c) {
    case TSG_STAB_MINIMUM: return "minimum";
    case TSG_STAB_SADDLE: return "saddle";
    case TSG_STAB_MAXIMUM: return "maximum";
    case TSG_STAB_SINGULAR: return "singular";
    case TSG_STAB_UNKNOWN: break;
    }
    return "unknown";
}
