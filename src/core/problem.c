/* SPDX-License-Identifier: MIT */
/* Problems: a model with its start, load steps, options and source. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/problem_impl.h"
#include "core/status_impl.h"
#include "tsg_energy.h"

tsg_problem *tsg_problem_alloc(tsg_model *model)
{
    tsg_problem *p;
    if (!model)
        return NULL;
    p = calloc(1, sizeof *p);
    if (!p) {
        tsg_model_free(model);
        return NULL;
    }
    p->model = model;
    p->steps = 1;
    p->start = TSG_START_UNLOADED;
    tsg_options_default(&p->options);
    return p;
}

void tsg_problem_free(tsg_problem *p)
{
    if (!p)
        return;
    tsg_model_free(p->model);
    free(p->q0);
    free(p->tops);
    free(p->bases);
    free(p->source);
    free(p->description);
    free(p->units[0]);
    free(p->units[1]);
    free(p);
}

tsg_model *tsg_problem_model(tsg_problem *p)
{
    return p->model;
}
const tsg_model *tsg_problem_model_const(const tsg_problem *p)
{
    return p->model;
}
tsg_options *tsg_problem_options(tsg_problem *p)
{
    return &p->options;
}
const tsg_options *tsg_problem_options_const(const tsg_problem *p)
{
    return &p->options;
}
size_t tsg_problem_steps(const tsg_problem *p)
{
    return p->steps;
}
tsg_start_kind tsg_problem_start_kind(const tsg_problem *p)
{
    return p->start;
}
const char *tsg_problem_source(const tsg_problem *p)
{
    return p->source;
}

tsg_status tsg_problem_set_steps(tsg_problem *p, size_t steps)
{
    if (!p || steps < 1)
        return TSG_EINVAL;
    p->steps = steps;
    return TSG_OK;
}

void tsg_problem_start_unloaded(tsg_problem *p)
{
    p->start = TSG_START_UNLOADED;
}

tsg_status tsg_problem_start_nodes(tsg_problem *p)
{
    if (!p || !tsg_model_is_general(p->model))
        return TSG_EINVAL;
    p->start = TSG_START_NODES;
    return TSG_OK;
}

tsg_status tsg_problem_start_settle(tsg_problem *p)
{
    if (!p || !tsg_model_is_general(p->model))
        return TSG_EINVAL;
    p->start = TSG_START_SETTLE;
    return TSG_OK;
}

tsg_status tsg_problem_start_q(tsg_problem *p, const double *q)
{
    /* a structure of nodes: its generalised coordinates (finalised model) */
    size_t n = tsg_model_is_general(p->model) ? tsg_model_nq(p->model)
                                              : TSG_QPS * tsg_model_nstruts(p->model),
           i;
    double *c;
    if (!q || (n == 0 && tsg_model_is_general(p->model)))
        return TSG_EINVAL;
    for (i = 0; i < n; i++)
        if (!isfinite(q[i]))
            return TSG_EINVAL;
    c = malloc(n * sizeof *c);
    if (!c)
        return TSG_ENOMEM;
    memcpy(c, q, n * sizeof *c);
    free(p->q0);
    p->q0 = c;
    p->start = TSG_START_Q;
    return TSG_OK;
}

tsg_status tsg_problem_start_tops(tsg_problem *p, const double *tops, const double *bases,
                                  size_t *bad_strut)
{
    size_t n = tsg_model_nstruts(p->model), j;
    double *t, *b, *q;
    if (!tops)
        return TSG_EINVAL;
    t = malloc(3 * n * sizeof *t);
    b = calloc(2 * n, sizeof *b);
    q = malloc(TSG_QPS * n * sizeof *q);
    if (!t || !b || !q) {
        free(t), free(b), free(q);
        return TSG_ENOMEM;
    }
    memcpy(t, tops, 3 * n * sizeof *t);
    if (bases)
        memcpy(b, bases, 2 * n * sizeof *b);
    for (j = 0; j < n; j++) {
        double L = tsg_model_length(p->model, j);
        double d[3] = { t[3 * j] - b[2 * j], t[3 * j + 1] - b[2 * j + 1], t[3 * j + 2] };
        double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!isfinite(len) || len == 0 || fabs(len - L) > p->options.start_length_tol * L) {
            free(t), free(b), free(q);
            if (bad_strut)
                *bad_strut = j;
            return TSG_EDOMAIN;
        }
        q[TSG_QPS * j + TSG_Q_A] = b[2 * j];
        q[TSG_QPS * j + TSG_Q_B] = b[2 * j + 1];
        tsg_inverse_kinematics(b[2 * j], b[2 * j + 1], t + 3 * j, &q[TSG_QPS * j + TSG_Q_EPS],
                               &q[TSG_QPS * j + TSG_Q_BETA]);
    }
    free(p->tops), free(p->bases), free(p->q0);
    p->tops = t, p->bases = b, p->q0 = q;
    p->start = TSG_START_TOPS;
    return TSG_OK;
}

/* Replaces *dst by a copy of src (NULL clears). */
static tsg_status set_text(char **dst, const char *src)
{
    char *c = NULL;
    if (src) {
        size_t len = strlen(src);
        c = malloc(len + 1);
        if (!c)
            return TSG_ENOMEM;
        memcpy(c, src, len + 1);
    }
    free(*dst);
    *dst = c;
    return TSG_OK;
}

tsg_status tsg_problem_set_source(tsg_problem *p, const char *source)
{
    return set_text(&p->source, source);
}

tsg_status tsg_problem_set_description(tsg_problem *p, const char *description)
{
    return set_text(&p->description, description);
}

const char *tsg_problem_description(const tsg_problem *p)
{
    return p->description;
}

tsg_status tsg_problem_set_unit(tsg_problem *p, tsg_unit which, const char *name)
{
    if (!p || (unsigned)which > TSG_UNIT_FORCE)
        return TSG_EINVAL;
    return set_text(&p->units[which], name);
}

const char *tsg_problem_unit(const tsg_problem *p, tsg_unit which)
{
    return p && (unsigned)which <= TSG_UNIT_FORCE ? p->units[which] : NULL;
}

tsg_status tsg_problem_check_start(const tsg_problem *p, const double *q, char *msg, size_t msglen)
{
    const tsg_model *m = p->model;
    const size_t n = tsg_model_nbodies(m), nt = tsg_model_nties(m);
    double *w = malloc((nt > TSG_LV * n ? nt : TSG_LV * n) * sizeof *w);
    size_t i;
    if (!w)
        return TSG_ENOMEM;
    tsg_model_tie_lengths(m, q, w);
    for (i = 0; i < nt; i++)
        if (!(w[i] > 0)) {
            const tsg_tie *t = tsg_model_tie(m, i);
            tsg_say(msg, msglen,
                    "the start state is outside the model: tie %s (%c%zu-%c%zu) "
                    "has length %g there (its ends coincide), so its direction "
                    "and the residuals of eqs. 3.43-3.46 are undefined",
                    t->name, t->end1 == TSG_TOP ? 'A' : 'E', t->strut1 + 1,
                    t->end2 == TSG_TOP ? 'A' : 'E', t->strut2 + 1, w[i]);
            free(w);
            return TSG_EINVAL;
        }
    if (tsg_model_load_vector(m, 1.0, q, w) == TSG_OK)
        for (i = 0; i < TSG_LV * n; i++)
            if (!isfinite(w[i])) {
                const size_t c = i % TSG_LV;
                tsg_say(msg, msglen,
                        "the loads on strut %zu overflow double precision: at load "
                        "factor 1 %s is beyond 1.8e308",
                        i / TSG_LV + 1,
                        c < TSG_LV_G      ? "the sum of its forces"
                        : c < TSG_LV_MEPS ? "the sum of its forces times their distances from "
                                            "the base"
                                          : "a generalized moment");
                free(w);
                return TSG_EINVAL;
            }
    free(w);
    return TSG_OK;
}
