/* The load path: the start state, load steps s/N solved one after the other
   by the chosen backend, the rigid-motion gauge, and the verification of
   every stored state (src/verify.c). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "backend.h"
#include "problem_impl.h"
#include "result_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

/* The built-in methods: the only list of them. */
static const struct {
    tsg_method method;
    const tsg_backend *backend;
} methods[] = {
    { TSG_METHOD_NEWTON, &tsg_backend_newton },
};
#define NMETHODS (sizeof methods / sizeof methods[0])

static const tsg_backend *backend_for(tsg_method method)
{
    size_t i;
    for (i = 0; i < NMETHODS; i++)
        if (methods[i].method == method)
            return methods[i].backend;
    return NULL;
}

const char *tsg_method_name(tsg_method method)
{
    const tsg_backend *b = backend_for(method);
    return b ? b->name : "unknown";
}

tsg_status tsg_method_from_name(const char *name, tsg_method *method)
{
    size_t i;
    if (!name || !method)
        return TSG_EINVAL;
    for (i = 0; i < NMETHODS; i++)
        if (strcmp(name, methods[i].backend->name) == 0) {
            *method = methods[i].method;
            return TSG_OK;
        }
    return TSG_EINVAL;
}

const char *tsg_method_list(void)
{
    return "newton";
}

static void say(char *msg, size_t len, const char *fmt, ...)
{
    va_list ap;
    if (!msg || len == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, len, fmt, ap);
    va_end(ap);
}

/* Chooses which coordinates to hold so that the rigid motions in mask are
   removed: complete-pivoting elimination on the rows of the tangent matrix
   that belong to base coordinates (a, b), which every rigid motion moves.
   Returns the number chosen (the number of modes), or 0 if degenerate. */
static size_t choose_gauge(const tsg_model *m, const double *q, unsigned mask, double *T,
                           size_t gauge[3])
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    size_t k = 0, used_cols = 0, g, i, c;
    unsigned b;
    for (b = mask; b; b >>= 1)
        k += b & 1u;
    if (k == 0)
        return 0;
    tsg_rigid_tangents(m, q, mask, T);
    for (g = 0; g < k; g++) {
        double best = 0;
        size_t bi = 0, bc = 0;
        for (i = 0; i < nq; i++) {
            if (i % TSG_QPS > TSG_Q_B)
                continue;
            for (c = 0; c < k; c++)
                if (!(used_cols & (1u << c)) && fabs(T[i * k + c]) > best)
                    best = fabs(T[i * k + c]), bi = i, bc = c;
        }
        if (!(best > 0))
            return 0;
        gauge[g] = bi;
        used_cols |= 1u << bc;
        /* eliminate column bc from the other rows */
        for (i = 0; i < nq; i++) {
            double f;
            if (i == bi)
                continue;
            f = T[i * k + bc] / T[bi * k + bc];
            for (c = 0; c < k; c++)
                T[i * k + c] -= f * T[bi * k + c];
        }
        for (c = 0; c < k; c++)
            T[bi * k + c] = 0;
    }
    /* in coordinate order, for the reader of the output */
    for (g = 1; g < k; g++)
        for (i = g; i > 0 && gauge[i - 1] > gauge[i]; i--) {
            size_t tmp = gauge[i];
            gauge[i] = gauge[i - 1];
            gauge[i - 1] = tmp;
        }
    return k;
}

typedef struct {
    void *bws;
    tsg_stab_ws *sws;
    double *lv, *q, *f, *T;
    double *qprev;          /* the previous equilibrium, for the predictor */
    unsigned char *active;
} solve_ws;

static void solve_ws_free(solve_ws *w, const tsg_backend *be)
{
    if (be)
        be->free(w->bws);
    tsg_stab_ws_free(w->sws);
    free(w->lv);
    free(w->q);
    free(w->f);
    free(w->T);
    free(w->qprev);
    free(w->active);
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Verifies q under lv and stores it as a new state of r. */
static tsg_status verify_state(tsg_result *r, const tsg_options *o, solve_ws *w,
                              double load_factor, unsigned rigid, int iterations,
                              tsg_status step_status)
{
    const tsg_model *m = r->model;
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    tsg_step *s = tsg_result_push(r);
    double scale, fmx = 0;
    size_t i, j, c;
    tsg_status st;
    if (!s)
        return TSG_ENOMEM;
    s->load_factor = load_factor;
    s->iterations = iterations;
    memcpy(s->q, w->q, TSG_QPS * n * sizeof *s->q);
    memcpy(s->lv, w->lv, TSG_LV * n * sizeof *s->lv);
    tsg_model_points(m, w->q, s->E, s->A);
    tsg_model_tie_lengths(m, w->q, s->tie_length);
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        double p[3], q2[3];
        const double *P1 = t->end1 == TSG_TOP ? s->A : s->E;
        const double *P2 = t->end2 == TSG_TOP ? s->A : s->E;
        memcpy(p, P1 + 3 * t->strut1, sizeof p);
        memcpy(q2, P2 + 3 * t->strut2, sizeof q2);
        s->tie_tension[i] = t->k * (s->tie_length[i] - t->free_length);
        if (tsg_plucker(p, q2, s->plucker + 6 * i) != TSG_OK)
            for (c = 0; c < 6; c++)
                s->plucker[6 * i + c] = NAN;
    }
    s->pi = NAN;
    s->residual_max = s->residual_scale = s->newton3_max = NAN;
    st = tsg_energy(m, w->lv, w->q, &s->pi, NULL, NULL);
    if (st == TSG_OK)
        st = tsg_residual(m, w->lv, w->q, w->f, &scale);
    if (st == TSG_OK) {
        for (j = 0; j < n; j++)
            for (c = 0; c < TSG_QPS; c++)
                if (!(tsg_model_fixed(m, j) & (1u << c)))
                    fmx = fmax(fmx, fabs(w->f[TSG_QPS * j + c]));
        s->residual_max = fmx;
        s->residual_scale = scale;
        st = tsg_newton3(m, w->lv, w->q, &s->newton3_max, s->reaction_force,
                         s->reaction_moment);
    }
    s->rigid_modes = 0;
    for (c = 0; c < 3; c++)
        s->rigid_modes += (rigid >> c) & 1u;
    if (st == TSG_OK && o->stability && w->sws)
        st = tsg_stability(m, w->lv, w->q, rigid, o->eig_tol, w->sws, s->eig, &s->neig,
                           &s->stab_class, &s->stab_index);
    if (step_status == TSG_OK && st != TSG_OK)
        step_status = st;
    /* a state counts as converged only if the independent residual agrees */
    s->status = step_status;
    s->converged = step_status == TSG_OK && isfinite(s->residual_max) &&
                   s->residual_max <= o->ftol * s->residual_scale;
    if (step_status == TSG_OK && !s->converged)
        s->status = TSG_ENOCONV;
    return TSG_OK;
}

static tsg_status store_state(tsg_result *r, const tsg_options *o, solve_ws *w,
                              double load_factor, unsigned rigid, int iterations,
                              tsg_status step_status)
{
    double t0 = seconds();
    tsg_status st = verify_state(r, o, w, load_factor, rigid, iterations, step_status);
    r->t_verify += seconds() - t0;
    return st;
}

tsg_status tsg_solve(const tsg_problem *p, tsg_result **out, char *msg, size_t msglen)
{
    const tsg_model *m;
    const tsg_options *o;
    const tsg_backend *be;
    solve_ws w;
    tsg_result *r = NULL;
    size_t n, nq, s, i, j;
    unsigned gauge_mask = 0;
    tsg_status st = TSG_OK;
    double t_start = 0;

    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    if (!p) {
        say(msg, msglen, "no problem given");
        return TSG_EINVAL;
    }
    m = p->model;
    o = &p->options;
    n = tsg_model_nstruts(m);
    nq = TSG_QPS * n;
    for (j = 0; j < n; j++)
        if (!(tsg_model_length(m, j) > 0)) {
            say(msg, msglen, "strut %zu has no length", j + 1);
            return TSG_EINVAL;
        }
    be = backend_for(o->method);
    if (!be) {
        say(msg, msglen, "solver method %d is not built in", (int)o->method);
        return TSG_EBACKEND;
    }
    memset(&w, 0, sizeof w);
    w.lv = calloc(TSG_LV * n, sizeof *w.lv);
    w.q = calloc(nq, sizeof *w.q);
    w.f = calloc(nq, sizeof *w.f);
    w.T = calloc(3 * nq, sizeof *w.T);
    w.qprev = calloc(nq, sizeof *w.qprev);
    w.active = calloc(nq, sizeof *w.active);
    w.bws = be->alloc(m);
    if (o->stability)
        w.sws = tsg_stab_ws_alloc(m);
    r = tsg_result_alloc(m, p->steps + 1);
    if (!w.lv || !w.q || !w.f || !w.T || !w.qprev || !w.active || !w.bws || (o->stability && !w.sws) ||
        !r) {
        st = TSG_ENOMEM;
        goto fail;
    }
    r->method = o->method;
    t_start = seconds();

    /* the start state */
    if (p->start == TSG_START_UNLOADED) {
        const tsg_prism *pr = tsg_model_prism(m);
        if (!pr) {
            say(msg, msglen, "start \"unloaded\" needs a prism");
            st = TSG_EINVAL;
            goto fail;
        }
        st = tsg_yin(pr, o, w.q, r->yin);
        if (st != TSG_OK) {
            say(msg, msglen, "Yin's equations (3.16-3.18) have no solution here: %s",
                tsg_strerror(st));
            goto fail;
        }
        r->has_yin = 1;
    } else {
        memcpy(w.q, p->q0, nq * sizeof *w.q);
    }
    st = tsg_model_load_vector(m, 0.0, w.q, w.lv);
    if (st == TSG_OK)
        st = store_state(r, o, &w, 0.0, tsg_rigid_modes(m, w.lv, o->sym_tol), 0, TSG_OK);
    if (st != TSG_OK)
        goto fail;
    /* the start state of an explicit problem need not be an equilibrium */
    r->steps[0].converged = r->steps[0].residual_max <= o->ftol * r->steps[0].residual_scale;

    for (s = 1; s <= p->steps; s++) {
        const double lambda = (double)s / (double)p->steps;
        tsg_backend_info info;
        unsigned rigid;
        tsg_status bst;
        /* loads of this step, turning ones from the previous equilibrium */
        st = tsg_model_load_vector(m, lambda, w.q, w.lv);
        if (st != TSG_OK)
            goto fail;
        rigid = tsg_rigid_modes(m, w.lv, o->sym_tol);
        if (rigid != gauge_mask || s == 1) {
            gauge_mask = rigid;
            r->rigid_mask = rigid;
            r->ngauge = choose_gauge(m, w.q, rigid, w.T, r->gauge);
        }
        for (j = 0; j < n; j++)
            for (i = 0; i < TSG_QPS; i++)
                w.active[TSG_QPS * j + i] = !(tsg_model_fixed(m, j) & (1u << i));
        for (i = 0; i < r->ngauge; i++)
            w.active[r->gauge[i]] = 0;
        if (o->predictor == TSG_PREDICT_SECANT && s >= 2) {
            /* q_s ~ 2 q_{s-1} - q_{s-2} (equal load increments) */
            for (i = 0; i < nq; i++) {
                double d = w.q[i] - w.qprev[i];
                w.qprev[i] = w.q[i];
                w.q[i] += d;
            }
            bst = be->solve(m, w.lv, w.active, o, w.bws, w.q, &info);
            if (bst != TSG_OK) {
                int its = info.iterations;
                memcpy(w.q, w.qprev, nq * sizeof *w.q);
                bst = be->solve(m, w.lv, w.active, o, w.bws, w.q, &info);
                info.iterations += its;
            }
        } else {
            memcpy(w.qprev, w.q, nq * sizeof *w.q);
            bst = be->solve(m, w.lv, w.active, o, w.bws, w.q, &info);
        }
        st = store_state(r, o, &w, lambda, rigid, info.iterations, bst);
        if (st != TSG_OK)
            goto fail;
        if (!r->steps[r->nsteps - 1].converged) {
            const tsg_step *last = &r->steps[r->nsteps - 1];
            r->status = TSG_ENOCONV;
            snprintf(r->message, sizeof r->message,
                     "step %zu of %zu (load factor %.6g) did not converge: %s; reached "
                     "residual %.3g (tolerance %.3g)",
                     s, p->steps, lambda,
                     info.reason[0] ? info.reason : tsg_strerror(last->status),
                     last->residual_max, o->ftol * last->residual_scale);
            break;
        }
    }
    solve_ws_free(&w, be);
    r->t_solve = seconds() - t_start - r->t_verify;
    *out = r;
    return r->status;

fail:
    if (st == TSG_ENOMEM)
        say(msg, msglen, "out of memory");
    solve_ws_free(&w, be);
    tsg_result_free(r);
    return st;
}
