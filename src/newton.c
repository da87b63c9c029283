/* Newton's method on the virtual-work residuals f = -dPi/dq (eqs. 3.43-3.47)
   with the analytic Hessian, a symmetric-indefinite LDL^T (src/dense.c), a
   step limit and a
   backtracking line search on the merit 1/2 |f|^2.  Finds equilibria of any
   stability type: it follows the residual, not the energy. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "backend.h"
#include "dense.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

typedef struct {
    size_t nq, na;
    size_t *act;        /* na active indices into q */
    double *g, *H;      /* full gradient and Hessian */
    double *A;          /* na x na Newton matrix */
    double *r, *dx;     /* active residual and step */
    double *qtrial, *f; /* trial state, residual scratch */
    double *d;          /* na pivots of the LDL^T */
    size_t *swap;       /* na: its pivoting record */
    unsigned char *blk; /* na */
} newton_ws;

static void newton_free(void *p)
{
    newton_ws *w = p;
    if (!w)
        return;
    free(w->act);
    free(w->g);
    free(w->H);
    free(w->A);
    free(w->r);
    free(w->dx);
    free(w->qtrial);
    free(w->f);
    free(w->d);
    free(w->swap);
    free(w->blk);
    free(w);
}

static void *newton_alloc(const tsg_model *m)
{
    newton_ws *w = calloc(1, sizeof *w);
    size_t nq = TSG_QPS * tsg_model_nstruts(m);
    if (!w)
        return NULL;
    w->nq = nq;
    w->act = malloc(nq * sizeof *w->act);
    w->g = malloc(nq * sizeof *w->g);
    w->H = malloc(nq * nq * sizeof *w->H);
    w->A = malloc(nq * nq * sizeof *w->A);
    w->r = malloc(nq * sizeof *w->r);
    w->dx = malloc(nq * sizeof *w->dx);
    w->qtrial = malloc(nq * sizeof *w->qtrial);
    w->f = malloc(nq * sizeof *w->f);
    w->d = malloc(nq * sizeof *w->d);
    w->swap = malloc(nq * sizeof *w->swap);
    w->blk = malloc(nq);
    if (!w->act || !w->g || !w->H || !w->A || !w->r || !w->dx || !w->qtrial || !w->f || !w->d ||
        !w->swap || !w->blk) {
        newton_free(w);
        return NULL;
    }
    return w;
}

/* Merit 1/2 |f|^2 over the active coordinates, with f = -grad Pi; also the
   largest |f_i|. */
static tsg_status merit(const tsg_model *m, const double *lv, const double *q,
                        newton_ws *w, double *phi, double *fmax_out)
{
    double s = 0, mx = 0;
    size_t i;
    tsg_status st = tsg_energy(m, lv, q, NULL, w->g, NULL);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < w->na; i++) {
        double v = w->g[w->act[i]];
        s += v * v;
        mx = fmax(mx, fabs(v));
    }
    if (!isfinite(s))
        return TSG_EDOMAIN;
    *phi = 0.5 * s;
    *fmax_out = mx;
    return TSG_OK;
}

/* Factorises A (na x na) by LDL^T; if its pivots say it is singular to
   options->singular_rcond, adds mu I (Levenberg) with mu growing tenfold from
   sqrt(singular_rcond) times the largest entry up to that entry. */
static tsg_status factorise(newton_ws *w, const tsg_options *o)
{
    const size_t na = w->na;
    const tsg_ldlt_piv piv = { w->swap, w->blk };
    double big = 0, mu = 0;
    size_t i, j;
    for (i = 0; i < na * na; i++)
        big = fmax(big, fabs(w->A[i]));
    if (!(big > 0) || !isfinite(big))
        return TSG_ESINGULAR;
    for (;;) {
        double pmin = HUGE_VAL, pmax = 0;
        tsg_ldlt_factor(w->A, na, piv);
        tsg_ldlt_pivots(w->A, na, piv, w->d);
        for (i = 0; i < na; i++) {
            double d = fabs(w->d[i]);
            pmin = fmin(pmin, d);
            pmax = fmax(pmax, d);
        }
        if (pmax > 0 && pmin > o->singular_rcond * pmax)
            return TSG_OK;
        mu = mu > 0 ? mu * 10 : big * sqrt(o->singular_rcond);
        if (mu > big)
            return TSG_ESINGULAR;
        for (i = 0; i < na; i++)
            for (j = 0; j < na; j++)
                w->A[i * na + j] = w->H[w->act[i] * w->nq + w->act[j]] + (i == j) * mu;
    }
}

static tsg_status newton_solve(const tsg_model *m, const double *lv,
                               const unsigned char *active, const tsg_options *o, void *ws,
                               double *q, tsg_backend_info *info)
{
    newton_ws *w = ws;
    const size_t nq = w->nq;
    size_t i, j, na = 0;
    double lmax = 0, phi, fmx, scale;
    tsg_status st;
    int it;

    info->iterations = 0;
    info->residual_max = info->scale = 0;
    info->reason[0] = '\0';
    for (i = 0; i < nq; i++)
        if (active[i])
            w->act[na++] = i;
    w->na = na;
    for (j = 0; j < tsg_model_nstruts(m); j++)
        lmax = fmax(lmax, tsg_model_length(m, j));

    st = merit(m, lv, q, w, &phi, &fmx);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
        return st;
    }
    /* the yardstick of the tolerance, from the start state and confirmed at
       the end (it changes little within a load step) */
    st = tsg_residual(m, lv, q, w->f, &scale);
    if (st != TSG_OK)
        return st;
    for (it = 0;; it++) {
        double t = 1, limit = 1;
        const tsg_ldlt_piv piv = { w->swap, w->blk };
        info->iterations = it;
        info->residual_max = fmx;
        info->scale = scale;
        if (na == 0 || fmx <= o->ftol * scale) {
            st = tsg_residual(m, lv, q, w->f, &scale);
            if (st != TSG_OK)
                return st;
            info->scale = scale;
            if (na == 0 || fmx <= o->ftol * scale)
                return TSG_OK;
        }
        if (it >= o->max_iter) {
            snprintf(info->reason, sizeof info->reason,
                     "%d iteration%s without reaching the tolerance", o->max_iter,
                     o->max_iter == 1 ? "" : "s");
            return TSG_ENOCONV;
        }
        st = tsg_energy(m, lv, q, NULL, w->g, w->H);
        if (st != TSG_OK)
            return st;
        for (i = 0; i < na; i++) {
            w->r[i] = -w->g[w->act[i]];
            for (j = 0; j < na; j++)
                w->A[i * na + j] = w->H[w->act[i] * nq + w->act[j]];
        }
        if (factorise(w, o) != TSG_OK) {
            snprintf(info->reason, sizeof info->reason, "singular Newton matrix");
            return TSG_ESINGULAR;
        }
        memcpy(w->dx, w->r, na * sizeof *w->dx);
        if (tsg_ldlt_solve(w->A, na, piv, w->dx) != 0) {
            snprintf(info->reason, sizeof info->reason, "singular Newton matrix");
            return TSG_ESINGULAR;
        }
        /* step limit: no angle moves more than max_angle_step, no base more
           than max_length_step times the longest strut */
        for (i = 0; i < na; i++) {
            int angle = (w->act[i] % TSG_QPS) >= TSG_Q_EPS;
            double cap = angle ? o->max_angle_step : o->max_length_step * lmax;
            if (!isfinite(w->dx[i])) {
                snprintf(info->reason, sizeof info->reason, "non-finite Newton step");
                return TSG_ESINGULAR;
            }
            if (fabs(w->dx[i]) * limit > cap)
                limit = cap / fabs(w->dx[i]);
        }
        /* backtracking on phi = 1/2 |f|^2: the Newton direction has
           d phi = -2 phi, so accept phi(t) <= (1 - 2 c t) phi */
        for (;;) {
            double phit, fmxt;
            memcpy(w->qtrial, q, nq * sizeof *q);
            for (i = 0; i < na; i++)
                w->qtrial[w->act[i]] += t * limit * w->dx[i];
            st = merit(m, lv, w->qtrial, w, &phit, &fmxt);
            if (st == TSG_OK && phit <= (1 - 2 * o->ls_armijo * t * limit) * phi) {
                memcpy(q, w->qtrial, nq * sizeof *q);
                phi = phit;
                fmx = fmxt;
                break;
            }
            t *= o->ls_shrink;
            if (t < o->ls_min) {
                snprintf(info->reason, sizeof info->reason,
                         "line search failed: no decrease of the residual");
                return TSG_ENOCONV;
            }
        }
    }
}

const tsg_backend tsg_backend_newton = { "newton", newton_alloc, newton_free, newton_solve };
