/* SPDX-License-Identifier: MIT */
/* Newton's method on a structure of nodes and members
   (src/solvers/newton_kkt.h, docs/solver.md "Newton with constraints"):
   the residuals of eqs. 3.43-3.46 at any point (body, c) and, where the
   topology needs them, the equality constraints h(q) = 0 with their
   multipliers, on the KKT matrix [H_L, J^T; J, 0] scaled to units of
   energy, factorised by the dense Bunch-Kaufman LDL^T of src/linalg/dense.c
   (or, without constraints on a large structure, the sparse step of
   src/solvers/newton_kkt_sparse.c), with the step limits and the backtracking line search of the thesis
   models' Newton (src/solvers/newton.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
#include "solvers/line_search.h"
#include "solvers/newton_kkt.h"
#include "solvers/newton_kkt_sparse.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

struct tsg_newton_kkt_ws {
    size_t nq, ne, na;
    double *H;            /* nq x nq: Hessian of the Lagrangian */
    double *J;            /* ne x nq: constraint Jacobian */
    double *h, *g, *f;    /* ne, nq, nq */
    double *wt;           /* nq: coordinate scales */
    unsigned char *angle; /* nq: 1 on an angle */
    unsigned char *held;  /* nq */
    size_t *act;          /* na active coordinates */
    double *K, *d;        /* (na + ne)^2, na + ne */
    size_t *swap;
    unsigned char *blk;
    double *rhs;                 /* na + ne */
    double *dq, *dmu;            /* na, ne */
    double *qt, *mut, *mneg;     /* trial state (nq, ne), -mu (ne) */
    tsg_kkt_sparse *sp;          /* the sparse step, or NULL (H, K unused then) */
    const unsigned char *active; /* nq: the mask of the current solve */
};

void tsg_newton_kkt_free(tsg_newton_kkt_ws *w)
{
    if (!w)
        return;
    free(w->H), free(w->J), free(w->h), free(w->g), free(w->f), free(w->wt), free(w->angle);
    free(w->held), free(w->act), free(w->K), free(w->d), free(w->swap), free(w->blk);
    free(w->rhs), free(w->dq), free(w->dmu), free(w->qt), free(w->mut), free(w->mneg);
    tsg_kkt_sparse_free(w->sp);
    free(w);
}

/* The workspace, with the sparse step if `sparse`. */
static tsg_newton_kkt_ws *kkt_alloc(const tsg_model *m, int sparse)
{
    tsg_newton_kkt_ws *w = calloc(1, sizeof *w);
    size_t nq, ne, n;
    if (!w)
        return NULL;
    nq = w->nq = tsg_model_nq(m);
    ne = w->ne = tsg_model_neq(m);
    n = nq + ne;
    if (sparse && !(w->sp = tsg_kkt_sparse_alloc(m))) {
        free(w);
        return NULL;
    }
    w->H = malloc((sparse ? 1 : nq * nq + 1) * sizeof *w->H);
    w->J = malloc((ne * nq + 1) * sizeof *w->J);
    w->h = malloc((ne + 1) * sizeof *w->h);
    w->g = malloc((nq + 1) * sizeof *w->g);
    w->f = malloc((nq + 1) * sizeof *w->f);
    w->wt = malloc((nq + 1) * sizeof *w->wt);
    w->angle = malloc(nq + 1);
    w->held = malloc(nq + 1);
    w->act = malloc((nq + 1) * sizeof *w->act);
    w->K = malloc((sparse ? 1 : n * n + 1) * sizeof *w->K);
    w->d = malloc((n + 1) * sizeof *w->d);
    w->swap = malloc((n + 1) * sizeof *w->swap);
    w->blk = malloc(n + 1);
    w->rhs = malloc((n + 1) * sizeof *w->rhs);
    w->dq = malloc((nq + 1) * sizeof *w->dq);
    w->dmu = malloc((ne + 1) * sizeof *w->dmu);
    w->qt = malloc((nq + 1) * sizeof *w->qt);
    w->mut = malloc((ne + 1) * sizeof *w->mut);
    w->mneg = malloc((ne + 1) * sizeof *w->mneg);
    if (!w->H || !w->J || !w->h || !w->g || !w->f || !w->wt || !w->angle || !w->held || !w->act ||
        !w->K || !w->d || !w->swap || !w->blk || !w->rhs || !w->dq || !w->dmu || !w->qt ||
        !w->mut || !w->mneg) {
        tsg_newton_kkt_free(w);
        return NULL;
    }
    tsg_model_coord_scales(m, tsg_model_longest(m), w->wt, w->angle);
    tsg_model_held(m, w->held);
    return w;
}

tsg_newton_kkt_ws *tsg_newton_kkt_alloc(const tsg_model *m)
{
    return kkt_alloc(m, 0);
}

int tsg_newton_kkt_sparse(const tsg_model *m, const tsg_options *o)
{
    return tsg_model_neq(m) == 0 &&
           tsg_model_nbodies(m) >= (size_t)(o->sparse_min_struts > 0 ? o->sparse_min_struts : 1);
}

tsg_newton_kkt_ws *tsg_newton_kkt_alloc_for(const tsg_model *m, const tsg_options *o)
{
    return kkt_alloc(m, tsg_newton_kkt_sparse(m, o));
}

int tsg_newton_kkt_matrices(tsg_newton_kkt_ws *w, struct tsg_sparse_hessian **h,
                            tsg_sparse_factor **f)
{
    if (!w->sp)
        return 0;
    *h = tsg_kkt_sparse_hessian(w->sp, f);
    return 1;
}

/* The constraint values and dense Jacobian at q. */
static void constraints_at(const tsg_model *m, tsg_newton_kkt_ws *w, const double *q)
{
    size_t k, j;
    if (!w->ne)
        return;
    tsg_equality(m, q, w->h);
    memset(w->J, 0, w->ne * w->nq * sizeof *w->J);
    for (k = 0; k < w->ne; k++) {
        size_t idx[TSG_EQ_NNZ];
        double val[TSG_EQ_NNZ];
        const size_t nz = tsg_equality_gradient(m, q, k, idx, val);
        for (j = 0; j < nz; j++)
            w->J[k * w->nq + idx[j]] += val[j];
    }
}

/* The merit 1/2 |(D (g - J^T mu), S h)|^2 over the active coordinates and
   every constraint at (q, mu), and the largest scaled component; w->g,
   w->J, w->h hold the gradient and constraints at q. */
static tsg_status merit(const tsg_model *m, const double *lv, tsg_newton_kkt_ws *w, const double *q,
                        const double *mu, double S, double *phi, double *fmx)
{
    double s = 0, mx = 0;
    size_t i, k;
    tsg_status st = tsg_energy(m, lv, q, NULL, w->g, NULL);
    if (st != TSG_OK)
        return st;
    constraints_at(m, w, q);
    for (i = 0; i < w->na; i++) {
        const size_t c = w->act[i];
        double r = w->g[c];
        for (k = 0; k < w->ne; k++)
            r -= w->J[k * w->nq + c] * mu[k];
        r = fabs(r) * w->wt[c];
        s += r * r;
        mx = r > mx ? r : mx;
    }
    for (k = 0; k < w->ne; k++) {
        const double r = fabs(w->h[k]) * S;
        s += r * r;
        mx = r > mx ? r : mx;
    }
    if (!isfinite(s))
        return TSG_EDOMAIN;
    *phi = 0.5 * s;
    *fmx = mx;
    return TSG_OK;
}

/* The Newton step at (q, mu) into w->dq (na) and w->dmu (ne): with
   dq = D y and dmu = -S z, [D H_L D, D J^T S; S J D, 0] [y; z] =
   [-D (g - J^T mu); -S h].  K0: scratch of (na + ne)^2 (the unfactorised
   matrix). */
static tsg_status newton_step(const tsg_model *m, const double *lv, tsg_newton_kkt_ws *w,
                              const double *q, const double *mu, double S, const tsg_options *o,
                              double *K0)
{
    const size_t na = w->na, ne = w->ne, n = na + ne, nq = w->nq;
    const tsg_ldlt_piv piv = { w->swap, w->blk };
    size_t i, j, k;
    tsg_status st;
    if (w->sp)
        return tsg_kkt_sparse_step(w->sp, m, lv, q, w->wt, w->active, w->act, na, o->singular_rcond,
                                   w->g, w->dq);
    st = tsg_energy(m, lv, q, NULL, w->g, w->H);
    if (st != TSG_OK)
        return st;
    constraints_at(m, w, q);
    if (ne) {
        for (k = 0; k < ne; k++)
            w->mneg[k] = -mu[k];
        st = tsg_equality_hessian(m, q, w->mneg, w->H);
        if (st != TSG_OK)
            return st;
    }
    memset(K0, 0, n * n * sizeof *K0);
    for (i = 0; i < na; i++) {
        const size_t a = w->act[i];
        double r = w->g[a];
        for (j = 0; j < na; j++)
            K0[i * n + j] = w->H[a * nq + w->act[j]] * w->wt[a] * w->wt[w->act[j]];
        for (k = 0; k < ne; k++) {
            K0[i * n + na + k] = K0[(na + k) * n + i] = w->wt[a] * w->J[k * nq + a] * S;
            r -= w->J[k * nq + a] * mu[k];
        }
        w->rhs[i] = -w->wt[a] * r;
    }
    for (k = 0; k < ne; k++)
        w->rhs[na + k] = -S * w->h[k];
    /* regularised where singular: +rho on the coordinates, -rho on the
       multipliers */
    if (tsg_ldlt_factor_regularised(K0, n, na, o->singular_rcond, w->K, piv, w->d) != 0)
        return TSG_ESINGULAR;
    if (tsg_ldlt_solve(w->K, n, piv, w->rhs) != 0)
        return TSG_ESINGULAR;
    for (i = 0; i < na; i++)
        w->dq[i] = w->wt[w->act[i]] * w->rhs[i];
    for (k = 0; k < ne; k++)
        w->dmu[k] = -S * w->rhs[na + k];
    return TSG_OK;
}

typedef struct {
    const tsg_model *m;
    const double *lv, *q, *mu;
    tsg_newton_kkt_ws *w;
    const tsg_options *o;
    double S, limit, phi, phit, fmxt;
} kkt_trial;

static int trial(void *user, double t)
{
    kkt_trial *c = user;
    tsg_newton_kkt_ws *w = c->w;
    size_t i;
    memcpy(w->qt, c->q, w->nq * sizeof *w->qt);
    memcpy(w->mut, c->mu, w->ne * sizeof *w->mut);
    for (i = 0; i < w->na; i++)
        w->qt[w->act[i]] += t * c->limit * w->dq[i];
    for (i = 0; i < w->ne; i++)
        w->mut[i] += t * c->limit * w->dmu[i];
    return merit(c->m, c->lv, w, w->qt, w->mut, c->S, &c->phit, &c->fmxt) == TSG_OK &&
           c->phit <= (1 - 2 * c->o->ls_armijo * t * c->limit) * c->phi;
}

/* The independent residual with the solver's multipliers on every free
   coordinate, gauge included: 1 if it is within tol. */
static int confirmed(const tsg_model *m, const double *lv, tsg_newton_kkt_ws *w, const double *q,
                     const double *mu, double tol, double *scale)
{
    size_t i, k;
    if (tsg_residual_nodes(m, lv, q, w->f, scale, NULL) != TSG_OK)
        return 0;
    for (i = 0; i < w->nq; i++)
        if (!w->held[i]) {
            double r = w->f[i];
            for (k = 0; k < w->ne; k++)
                r += w->J[k * w->nq + i] * mu[k];
            if (!(fabs(r) * w->wt[i] <= tol * *scale))
                return 0;
        }
    return 1;
}

tsg_status tsg_newton_kkt(const tsg_model *m, const double *lv, const unsigned char *active,
                          const tsg_options *o, tsg_newton_kkt_ws *w, double *q, double *mu,
                          tsg_backend_info *info)
{
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double scale = info->scale, S, phi, fmx, *K0;
    size_t i;
    int it;
    tsg_status st;
    info->iterations = 0;
    info->residual_valid = 0;
    info->reason[0] = '\0';
    w->na = 0;
    w->active = active;
    for (i = 0; i < w->nq; i++)
        if (active[i])
            w->act[w->na++] = i;
    if (!(scale > 0) || !isfinite(scale)) {
        st = tsg_residual_nodes(m, lv, q, NULL, &scale, NULL);
        if (st != TSG_OK) {
            snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
            return st;
        }
    }
    if (!(scale > 0))
        scale = 1; /* no tie force and no load: every state is an equilibrium */
    S = scale / lmax;
    K0 = malloc((w->sp ? 1 : (w->na + w->ne) * (w->na + w->ne) + 1) * sizeof *K0);
    if (!K0)
        return TSG_ENOMEM;
    st = merit(m, lv, w, q, mu, S, &phi, &fmx);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
        goto out;
    }
    for (it = 0;; it++) {
        double limit = 1, t = 1;
        info->iterations = it;
        info->residual_max = fmx;
        info->scale = scale;
        if (fmx <= o->ftol * scale) {
            double sc = scale;
            if (confirmed(m, lv, w, q, mu, o->ftol, &sc)) {
                info->scale = sc;
                st = TSG_OK;
                goto out;
            }
            scale = sc; /* iterate on at the confirmed yardstick */
        }
        if (it >= o->max_iter) {
            snprintf(info->reason, sizeof info->reason,
                     "%d iteration%s without reaching the tolerance", o->max_iter,
                     o->max_iter == 1 ? "" : "s");
            st = TSG_ENOCONV;
            goto out;
        }
        st = newton_step(m, lv, w, q, mu, S, o, K0);
        if (st == TSG_ESINGULAR)
            snprintf(info->reason, sizeof info->reason, "singular Newton matrix");
        if (st != TSG_OK)
            goto out;
        for (i = 0; i < w->na; i++) {
            const double cap = w->angle[w->act[i]] ? o->max_angle_step : o->max_length_step * lmax;
            if (!isfinite(w->dq[i])) {
                snprintf(info->reason, sizeof info->reason, "non-finite Newton step");
                st = TSG_ESINGULAR;
                goto out;
            }
            if (fabs(w->dq[i]) * limit > cap)
                limit = cap / fabs(w->dq[i]);
        }
        {
            kkt_trial tr = { m, lv, q, mu, w, o, S, limit, phi, 0, 0 };
            if (tsg_line_search(1, o->ls_shrink, o->ls_min, trial, &tr, &t) <= 0) {
                snprintf(info->reason, sizeof info->reason,
                         "line search failed: no decrease of the residual");
                st = TSG_ENOCONV;
                /* w->g, J, h back at q for the caller's view */
                merit(m, lv, w, q, mu, S, &phi, &fmx);
                goto out;
            }
            memcpy(q, w->qt, w->nq * sizeof *q);
            memcpy(mu, w->mut, w->ne * sizeof *mu);
            phi = tr.phit;
            fmx = tr.fmxt;
        }
    }
out:
    free(K0);
    return st;
}
