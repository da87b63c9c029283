/* SPDX-License-Identifier: MIT */
/* Newton's method on the virtual-work residuals f = -dPi/dq (eqs. 3.43-3.47)
   with the analytic Hessian, a symmetric-indefinite LDL^T (src/linalg/dense.c) of
   the scaled Hessian D H D (bases in strut lengths), a step limit and a
   backtracking line search on the merit 1/2 |D f|^2, so that the iteration
   does not depend on the units.  Finds equilibria of any
   stability type: it follows the residual, not the energy.  The iteration
   (tsg_newton_iterate, src/solvers/newton_impl.h) is shared with the sparse backend
   of src/solvers/newton_sparse.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
#include "physics/energy_impl.h"
#include "solvers/line_search.h"
#include "solvers/newton_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

int tsg_newton_core_init(newton_core *c, const newton_linear *la, void *ctx, const tsg_model *m)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const double lmax = tsg_model_longest(m);
    size_t i;
    memset(c, 0, sizeof *c);
    c->la = la;
    c->ctx = ctx;
    c->nq = nq;
    c->wt = malloc((nq ? nq : 1) * sizeof *c->wt);
    for (i = 0; c->wt && i < nq; i++)
        c->wt[i] = tsg_coord_scale(i, lmax);
    c->act = malloc((nq ? nq : 1) * sizeof *c->act);
    c->pos = malloc((nq ? nq : 1) * sizeof *c->pos);
    c->tie_on = malloc(tsg_model_nties(m) ? tsg_model_nties(m) : 1);
    c->g = malloc((nq ? nq : 1) * sizeof *c->g);
    c->r = malloc((nq ? nq : 1) * sizeof *c->r);
    c->dx = malloc((nq ? nq : 1) * sizeof *c->dx);
    c->qtrial = malloc((nq ? nq : 1) * sizeof *c->qtrial);
    c->f = malloc((nq ? nq : 1) * sizeof *c->f);
    return c->wt && c->act && c->pos && c->tie_on && c->g && c->r && c->dx && c->qtrial && c->f;
}

void tsg_newton_core_release(newton_core *c)
{
    free(c->wt);
    free(c->act);
    free(c->pos);
    free(c->tie_on);
    free(c->g);
    free(c->r);
    free(c->dx);
    free(c->qtrial);
    free(c->f);
}

/* The dense backend: the LDL^T of src/linalg/dense.c on the na x na Newton
   matrix D H D, assembled on the active coordinates alone
   (tsg_energy_active). */
typedef struct {
    newton_core core;
    strut_frame *fr; /* the frames of the last evaluation, at frq */
    double *frq;     /* nq: where fr was computed (valid if fr_valid) */
    int fr_valid;
    double *A0;         /* na x na Newton matrix D H D */
    double *A;          /* its factors (regularised) */
    double *d;          /* na pivots of the LDL^T */
    size_t *swap;       /* na: its pivoting record */
    unsigned char *blk; /* na */
} newton_ws;

static void newton_free(void *p)
{
    newton_ws *w = p;
    if (!w)
        return;
    tsg_newton_core_release(&w->core);
    free(w->fr);
    free(w->frq);
    free(w->A);
    free(w->A0);
    free(w->d);
    free(w->swap);
    free(w->blk);
    free(w);
}

/* The gradient and, unless H is NULL, the active Hessian at q, with the
   frames of the last evaluation when it was at q (a step at the point of
   the line search's last trial). */
static tsg_status dense_eval(newton_ws *w, const tsg_model *m, const double *lv, const double *q,
                             double *g, double *H)
{
    const size_t nq = w->core.nq;
    const int held = w->fr_valid && memcmp(q, w->frq, nq * sizeof *q) == 0;
    tsg_status st;
    w->fr_valid = 0;
    st = tsg_energy_active(m, lv, q, w->core.tie_on, w->core.pos, w->core.na, w->fr, held, g, H);
    if (st == TSG_OK) {
        memcpy(w->frq, q, nq * sizeof *q);
        w->fr_valid = 1;
    }
    return st;
}

static tsg_status dense_gradient(newton_core *c, const tsg_model *m, const double *lv,
                                 const double *q, double *g)
{
    return dense_eval(c->ctx, m, lv, q, g, NULL);
}

/* A0 = (D H D)_aa from H_aa in A0. */
static void newton_matrix(newton_ws *w)
{
    const size_t na = w->core.na, *act = w->core.act;
    const double *d = w->core.wt;
    size_t i, j;
    for (i = 0; i < na; i++)
        for (j = 0; j < na; j++)
            w->A0[i * na + j] = w->A0[i * na + j] * d[act[i]] * d[act[j]];
}

/* Factorises A = (D H D)_aa (na x na) by LDL^T; if its pivots (the
   eigenvalues of the blocks of the LDL^T's diagonal) say it is singular to
   options->singular_rcond, adds mu I (Levenberg) with mu growing tenfold
   from sqrt(singular_rcond) times the largest entry up to that entry
   (tsg_ldlt_factor_regularised). */
static tsg_status factorise(newton_ws *w, const tsg_options *o)
{
    const size_t na = w->core.na;
    const tsg_ldlt_piv piv = { w->swap, w->blk };
    return tsg_ldlt_factor_regularised(w->A0, na, na, o->singular_rcond, w->A, piv, w->d) == 0
               ? TSG_OK
               : TSG_ESINGULAR;
}

/* The step for c->r from the factorisation held (the chord step, and the
   end of a fresh one): dx = D y with (D H D) y = D r. */
static tsg_status dense_resolve(newton_core *c)
{
    newton_ws *w = c->ctx;
    const tsg_ldlt_piv piv = { w->swap, w->blk };
    size_t i;
    for (i = 0; i < c->na; i++)
        c->dx[i] = c->r[i] * c->wt[c->act[i]];
    if (tsg_ldlt_solve(w->A, c->na, piv, c->dx) != 0)
        return TSG_ESINGULAR;
    for (i = 0; i < c->na; i++)
        c->dx[i] *= c->wt[c->act[i]];
    return TSG_OK;
}

static tsg_status dense_step(newton_core *c, const tsg_model *m, const double *lv, const double *q,
                             const unsigned char *active, const tsg_options *o)
{
    newton_ws *w = c->ctx;
    size_t i;
    tsg_status st;
    (void)active;
    st = dense_eval(w, m, lv, q, c->g, w->A0);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < c->na; i++)
        c->r[i] = -c->g[c->act[i]];
    newton_matrix(w);
    if (factorise(w, o) != TSG_OK)
        return TSG_ESINGULAR;
    return dense_resolve(c);
}

static const newton_linear dense_linear = { dense_gradient, dense_step, dense_resolve };

static void *newton_alloc(const tsg_model *m)
{
    newton_ws *w = calloc(1, sizeof *w);
    size_t nq = TSG_QPS * tsg_model_nstruts(m);
    if (!w)
        return NULL;
    if (!tsg_newton_core_init(&w->core, &dense_linear, w, m)) {
        newton_free(w);
        return NULL;
    }
    w->fr = malloc((tsg_model_nbodies(m) ? tsg_model_nbodies(m) : 1) * sizeof *w->fr);
    w->frq = malloc((nq ? nq : 1) * sizeof *w->frq);
    w->A = malloc(nq * nq * sizeof *w->A);
    w->A0 = malloc(nq * nq * sizeof *w->A0);
    w->d = malloc((nq ? nq : 1) * sizeof *w->d);
    w->swap = malloc((nq ? nq : 1) * sizeof *w->swap);
    w->blk = malloc(nq ? nq : 1);
    if (!w->fr || !w->frq || !w->A || !w->A0 || !w->d || !w->swap || !w->blk) {
        newton_free(w);
        return NULL;
    }
    return w;
}

/* Merit 1/2 |D f|^2 over the active coordinates, with f = -grad Pi (from
   the gradient `given` at q, when not NULL) and D f in units of energy
   (tsg_residual); also the largest |D f|_i. */
static tsg_status merit(const tsg_model *m, const double *lv, const double *q, const double *given,
                        newton_core *w, double *phi, double *fmax_out)
{
    double s = 0, mx = 0;
    size_t i;
    tsg_status st = TSG_OK;
    if (given)
        memcpy(w->g, given, w->nq * sizeof *w->g);
    else
        st = w->la->gradient(w, m, lv, q, w->g);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < w->na; i++) {
        double v = fabs(w->g[w->act[i]]) * w->wt[w->act[i]];
        s += v * v;
        if (v > mx) /* a NaN makes s NaN, caught below */
            mx = v;
    }
    if (!isfinite(s))
        return TSG_EDOMAIN;
    *phi = 0.5 * s;
    *fmax_out = mx;
    return TSG_OK;
}

/* One trial of the line search: q + t limit dx into w->qtrial, accepted
   when its merit phit has fallen enough (tsg_newton_iterate); a chord
   step's rejection ends the search. */
typedef struct {
    newton_core *w;
    const tsg_model *m;
    const double *lv, *q;
    const tsg_options *o;
    double limit, phi; /* the step limit's fraction; the merit at q */
    double phit, fmxt; /* the trial's merit and largest residual */
    int chord;
} newton_trial;

static int trial(void *user, double t)
{
    newton_trial *c = user;
    newton_core *w = c->w;
    size_t i;
    memcpy(w->qtrial, c->q, w->nq * sizeof *c->q);
    for (i = 0; i < w->na; i++)
        w->qtrial[w->act[i]] += t * c->limit * w->dx[i];
    if (merit(c->m, c->lv, w->qtrial, NULL, w, &c->phit, &c->fmxt) == TSG_OK &&
        c->phit <= (1 - 2 * c->o->ls_armijo * t * c->limit) * c->phi)
        return 1;
    return c->chord ? -1 : 0;
}

/* After convergence at q, with w->g the gradient there, w->f the
   independent residual (largest over the free coordinates fall): the chord
   step from the factorisation held, kept (q, w->f, *fmx, *scale updated)
   if it lowers that residual, still within options->ftol.  w->r (read by
   resolve() before the residual goes there) and w->qtrial are scratch.
   Returns 1 if it was kept. */
static int polish(newton_core *w, const tsg_model *m, const double *lv, const tsg_options *o,
                  double *q, double fall, double *fmx, double *scale)
{
    const size_t nq = w->nq;
    double sc, fnew, mx = 0, *f = w->r;
    size_t i;
    for (i = 0; i < w->na; i++)
        w->r[i] = -w->g[w->act[i]];
    if (w->la->resolve(w) != TSG_OK)
        return 0;
    memcpy(w->qtrial, q, nq * sizeof *q);
    for (i = 0; i < w->na; i++)
        w->qtrial[w->act[i]] += w->dx[i];
    if (tsg_residual(m, lv, w->qtrial, f, &sc) != TSG_OK)
        return 0;
    fnew = tsg_model_free_max(m, f);
    if (!(fnew < fall && fnew <= o->ftol * sc))
        return 0;
    for (i = 0; i < w->na; i++)
        mx = fmax(mx, fabs(f[w->act[i]]));
    memcpy(q, w->qtrial, nq * sizeof *q);
    memcpy(w->f, f, nq * sizeof *f);
    *fmx = mx;
    *scale = sc;
    return 1;
}

tsg_status tsg_newton_iterate(newton_core *w, const tsg_model *m, const double *lv,
                              const unsigned char *active, const tsg_options *o, double *q,
                              tsg_backend_info *info)
{
    const size_t nq = w->nq;
    size_t i, na = 0;
    double lmax, phi, fmx, scale, contraction = HUGE_VAL;
    tsg_status st;
    int it, factorised = 0; /* a step() of this call left its factors */

    scale = info->scale;
    info->residual_valid = 0;
    info->iterations = 0;
    info->residual_max = info->scale = 0;
    info->reason[0] = '\0';
    for (i = 0; i < nq; i++) {
        w->pos[i] = active[i] ? na : TSG_INACTIVE;
        if (active[i])
            w->act[na++] = i;
    }
    w->na = na;
    tsg_energy_active_ties(m, active, w->tie_on);
    lmax = tsg_model_longest(m);

    st = merit(m, lv, q, info->gradient, w, &phi, &fmx);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
        return st;
    }
    /* the yardstick of the tolerance: the caller's estimate, or that of the
       start state, confirmed at the end either way (it changes little
       within a load step) */
    if (!(scale > 0) || !isfinite(scale)) {
        st = tsg_residual(m, lv, q, w->f, &scale);
        if (st != TSG_OK)
            return st;
    }
    for (it = 0;; it++) {
        double t = 1, limit = 1;
        int chord;
        info->iterations = it;
        info->residual_max = fmx;
        info->scale = scale;
        if (na == 0 || fmx <= o->ftol * scale) {
            /* confirmed by the independent residual over every free
               coordinate, the held gauge coordinates included, as the
               verification will: at an equilibrium their residuals are
               sums of the others' (rigid invariance), which in a large
               structure can add up past the tolerance; then iterate on */
            double fall;
            st = tsg_residual(m, lv, q, w->f, &scale);
            if (st != TSG_OK)
                return st;
            info->scale = scale;
            fall = tsg_model_free_max(m, w->f);
            if (na == 0 || (fmx <= o->ftol * scale && fall <= o->ftol * scale)) {
                if (info->polish && factorised && na > 0 &&
                    polish(w, m, lv, o, q, fall, &fmx, &scale)) {
                    info->iterations = it + 1;
                    info->residual_max = fmx;
                    info->scale = scale;
                }
                if (info->residual) {
                    memcpy(info->residual, w->f, nq * sizeof *w->f);
                    info->residual_valid = 1;
                }
                return TSG_OK;
            }
        }
        if (it >= o->max_iter) {
            snprintf(info->reason, sizeof info->reason,
                     "%d iteration%s without reaching the tolerance", o->max_iter,
                     o->max_iter == 1 ? "" : "s");
            return TSG_ENOCONV;
        }
        /* the chord step while the last step contracted the residual fast
           (w->g is the gradient at q: the last merit evaluation was there) */
        chord = factorised && contraction <= o->newton_reuse;
        if (chord) {
            for (i = 0; i < na; i++)
                w->r[i] = -w->g[w->act[i]];
            chord = w->la->resolve(w) == TSG_OK;
        }
    fresh:
        if (!chord) {
            st = w->la->step(w, m, lv, q, active, o);
            if (st == TSG_ESINGULAR) {
                snprintf(info->reason, sizeof info->reason, "singular Newton matrix");
                return TSG_ESINGULAR;
            }
            if (st != TSG_OK)
                return st;
            factorised = 1;
        }
        /* step limit: no angle moves more than max_angle_step, no base more
           than max_length_step times the longest strut */
        limit = 1;
        for (i = 0; i < na; i++) {
            const double cap = tsg_step_cap(o, w->act[i], lmax);
            if (!isfinite(w->dx[i])) {
                snprintf(info->reason, sizeof info->reason, "non-finite Newton step");
                return TSG_ESINGULAR;
            }
            if (fabs(w->dx[i]) * limit > cap)
                limit = cap / fabs(w->dx[i]);
        }
        /* backtracking on phi = 1/2 |D f|^2 (src/solvers/line_search.h): the
           Newton direction has d phi = -2 phi, so accept phi(t) <= (1 - 2 c
           t) phi; a chord step is tried whole, once, and replaced by a fresh
           Newton step at q if it fails */
        {
            newton_trial tr = { w, m, lv, q, o, limit, phi, 0, 0, chord };
            const int ls = tsg_line_search(1, o->ls_shrink, o->ls_min, trial, &tr, &t);
            if (ls < 0) {
                /* w->g was overwritten at the trial; step() recomputes it */
                chord = 0;
                contraction = HUGE_VAL;
                goto fresh;
            }
            if (ls == 0) {
                snprintf(info->reason, sizeof info->reason,
                         "line search failed: no decrease of the residual");
                return TSG_ENOCONV;
            }
            /* the contraction |f(q + dq)| / |f(q)| of a whole step */
            contraction = t * limit == 1 && phi > 0 ? sqrt(tr.phit / phi) : HUGE_VAL;
            memcpy(q, w->qtrial, nq * sizeof *q);
            phi = tr.phit;
            fmx = tr.fmxt;
        }
    }
}

static tsg_status newton_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                               const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return tsg_newton_iterate(&((newton_ws *)ws)->core, m, lv, active, o, q, info);
}

const tsg_backend tsg_backend_newton = { "newton", newton_alloc, newton_free, newton_solve };
