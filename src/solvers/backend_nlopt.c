/* SPDX-License-Identifier: MIT */
/* NLopt backends: minimise Pi over the active coordinates with LD_SLSQP,
   LD_MMA, LD_CCSAQ (bounds and the inequalities of options->constraints) or
   LD_LBFGS (bounds only), then recover the multipliers by least squares on
   the stationarity condition.

   Scaling.  The optimiser sees x_i = q_i / c_i with c_i the longest strut
   Lmax for a base coordinate (a, b) and 1 for an angle, so that every
   variable is O(1); the objective Pi / P with P the energy scale of
   tsg_stab_energy() at the start state (the largest tie force or load times
   its lever, N mm), so that its gradient is O(1) as well; and each constraint
   g_k / Lmax (a tie's extension or a top's height as a fraction of the
   longest strut), as NLopt's -g_k / Lmax <= 0 with tolerance
   options->active_tol.  (None of the four algorithms uses NLopt's initial
   step: MMA and CCSAQ start their asymptotes 1 from x, that is 1 rad or
   Lmax, when a variable has no bounds.)

   Stopping: xtol_rel = ftol_rel = options->opt_tol, and at most
   options->opt_maxeval evaluations over all the runs below.

   Restarts and feasibility.  NLopt's stopping tests look at changes of x and
   of Pi, not at the gradient, and MMA and CCSAQ keep the best point they
   have accepted, which may lie outside a constraint by their approximation
   error (1e-6 of a strut on the test problems) and then stall there.  So
   after each run the state is projected onto the constraints active to
   options->active_tol (min-norm Gauss-Newton steps on g_k = 0 over the
   coordinates not at a bound: the shift is of the size of the violation,
   and so is its effect on stationarity), its KKT residual is measured, and
   the optimiser is started again from there while that residual decreases:
   at most NLOPT_MAX_RUNS runs of at most opt_maxeval / NLOPT_MAX_RUNS
   evaluations each; the best state is kept.  Measured on the constrained
   test problems of tests/test_backends.c with loads from 9 to 20 N, the
   relative stationarity reached is 3e-16..4e-8 for SLSQP, 3e-10..8e-6 for
   MMA and 2e-13..2e-5 for CCSAQ (a single run: up to 6e-5).  MMA and CCSAQ
   thus do not always meet a KKT tolerance of 1e-6.

   Multipliers: NLopt's algorithms do not report them, so they are the
   least-squares solution of the stationarity condition over the active
   coordinates (constraints with g_k <= active_tol Lmax and bounds within
   active_tol c_i), negative ones set to 0; the KKT check is the caller's.

   The start is moved into the bounds if it lies outside.

   A structure of nodes and members (backend.h): its equality constraints
   h_k / Lmax = 0 go to SLSQP as NLopt's equality constraints (tolerance
   options->active_tol), are kept by the projection beside the active
   inequalities, and get multipliers of either sign in the least squares
   (the Lagrangian Pi - mu . h); MMA, CCSAQ and L-BFGS take no equality
   constraint and refuse a model that has one. */
#ifdef TSG_HAVE_NLOPT

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "linalg/dense.h"
#include "solvers/backend.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

/* Runs of the optimiser (see above); each may take at most 1 / NLOPT_MAX_RUNS
   of options->opt_maxeval (MMA was seen to spend all 20000 evaluations of one
   run in a stall that a restart left at once). */
#define NLOPT_MAX_RUNS 10
/* Gauss-Newton steps of the projection onto the active constraints (a
   violation of 1e-6 of a strut goes to round-off in two; the third costs
   little). */
#define NLOPT_PROJECT_STEPS 3
/* Singular values below this fraction of the largest are dropped in the
   least-squares solves (multipliers of dependent constraints share). */
#define NLOPT_SVD_DROP 1e-12

typedef struct {
    /* sizes of the model: coordinates, constraints of every kind,
       equalities */
    size_t nq, ncon_all, neq, big;
    /* per solve */
    const tsg_model *model;
    const double *lv;
    unsigned flags;             /* options->constraints */
    size_t na, ncon;            /* active coordinates, live constraints */
    size_t neqa;                /* live equalities */
    size_t *eq;                 /* neqa live equalities (indices into all of them) */
    double *h, *eqtol, *eqmult; /* neq: equality values, tolerances, multipliers */
    double *lo, *hi;            /* nq: the bounds (tsg_backend_bounds) */
    size_t *act;                /* na active indices into q */
    long *pos;                  /* nq: position of q_i among the active ones, or -1 */
    size_t *con;                /* ncon live constraints (indices into all of them) */
    double *c;                  /* nq: q_i = c_i x_i */
    double lmax, pscale;
    double *x, *xbest, *xlo, *xhi, *ctol; /* na (ctol: ncon_all) */
    double *q, *grad, *f;                 /* nq scratch */
    double *gall;                         /* ncon_all constraint values */
    double *mult, *lmult, *umult;         /* ncon_all, nq, nq: multipliers */
    nlopt_opt opt;
    int nevals;
    tsg_status fail; /* TSG_EDOMAIN when a callback hit a zero-length tie */
    /* least squares: at most nq rows and ncon_all + 2 nq columns (big); A
       holds 2 big^2 doubles (the matrix and its transpose), V big^2 */
    double *A, *V, *S, *work, *b, *y, *cnorm;
    size_t *col; /* what each column is: constraint k, or ncon_all + i
                    for the lower bound of q_i, or ncon_all + nq + i
                    for its upper bound, or ncon_all + 2 nq + k for
                    equality k */
    size_t *var; /* projection: the coordinates it may move */
} nlopt_ws;

static void nlopt_ws_free(void *p)
{
    nlopt_ws *w = p;
    if (!w)
        return;
    free(w->act);
    free(w->pos);
    free(w->con);
    free(w->c);
    free(w->x);
    free(w->xbest);
    free(w->xlo);
    free(w->xhi);
    free(w->ctol);
    free(w->q);
    free(w->grad);
    free(w->f);
    free(w->gall);
    free(w->mult);
    free(w->lmult);
    free(w->umult);
    free(w->A);
    free(w->V);
    free(w->S);
    free(w->work);
    free(w->b);
    free(w->y);
    free(w->cnorm);
    free(w->col);
    free(w->var);
    free(w->eq);
    free(w->h);
    free(w->eqtol);
    free(w->eqmult);
    free(w->lo);
    free(w->hi);
    free(w);
}

static void *nlopt_ws_alloc(const tsg_model *m)
{
    nlopt_ws *w = calloc(1, sizeof *w);
    size_t nq, nc, ne, big;
    if (!w)
        return NULL;
    nq = w->nq = tsg_model_nq(m);
    nc = w->ncon_all = tsg_constraints_count(m, TSG_CON_TENSION | TSG_CON_GROUND);
    ne = w->neq = tsg_model_neq(m);
    /* every constraint, both bounds of every coordinate, every equality */
    big = w->big = nc + 2 * nq + ne;
    w->act = malloc(nq * sizeof *w->act);
    w->pos = malloc(nq * sizeof *w->pos);
    w->con = malloc((nc + 1) * sizeof *w->con);
    w->c = malloc(nq * sizeof *w->c);
    w->x = malloc(nq * sizeof *w->x);
    w->xbest = malloc(nq * sizeof *w->xbest);
    w->xlo = malloc(nq * sizeof *w->xlo);
    w->xhi = malloc(nq * sizeof *w->xhi);
    w->ctol = malloc((nc + 1) * sizeof *w->ctol);
    w->q = malloc(nq * sizeof *w->q);
    w->grad = malloc(nq * sizeof *w->grad);
    w->f = malloc(nq * sizeof *w->f);
    w->gall = malloc((nc + 1) * sizeof *w->gall);
    w->mult = malloc((nc + 1) * sizeof *w->mult);
    w->lmult = malloc(nq * sizeof *w->lmult);
    w->umult = malloc(nq * sizeof *w->umult);
    w->A = malloc(2 * big * big * sizeof *w->A);
    w->V = malloc(big * big * sizeof *w->V);
    w->S = malloc(big * sizeof *w->S);
    w->work = malloc(big * sizeof *w->work);
    w->b = malloc(big * sizeof *w->b);
    w->y = malloc(big * sizeof *w->y);
    w->cnorm = malloc(big * sizeof *w->cnorm);
    w->col = malloc(big * sizeof *w->col);
    w->var = malloc(nq * sizeof *w->var);
    w->eq = malloc((ne + 1) * sizeof *w->eq);
    w->h = malloc((ne + 1) * sizeof *w->h);
    w->eqtol = malloc((ne + 1) * sizeof *w->eqtol);
    w->eqmult = calloc(ne + 1, sizeof *w->eqmult);
    w->lo = malloc(nq * sizeof *w->lo);
    w->hi = malloc(nq * sizeof *w->hi);
    if (!w->eq || !w->h || !w->eqtol || !w->eqmult || !w->lo || !w->hi || !w->act || !w->pos ||
        !w->con || !w->c || !w->x || !w->xbest || !w->xlo || !w->xhi || !w->ctol || !w->q ||
        !w->grad || !w->f || !w->gall || !w->mult || !w->lmult || !w->umult || !w->A || !w->V ||
        !w->S || !w->work || !w->b || !w->y || !w->cnorm || !w->col || !w->var) {
        nlopt_ws_free(w);
        return NULL;
    }
    return w;
}

/* q from x: the active coordinates of w->q (the others keep their values). */
static void to_q(nlopt_ws *w, const double *x)
{
    size_t i;
    for (i = 0; i < w->na; i++)
        w->q[w->act[i]] = w->c[w->act[i]] * x[i];
}

/* Objective Pi / P and its gradient in x. */
static double nlopt_objective(unsigned n, const double *x, double *gx, void *data)
{
    nlopt_ws *w = data;
    double pi;
    size_t i;
    (void)n;
    w->nevals++;
    to_q(w, x);
    if (tsg_energy(w->model, w->lv, w->q, &pi, gx ? w->grad : NULL, NULL) != TSG_OK ||
        !isfinite(pi)) {
        w->fail = TSG_EDOMAIN;
        nlopt_force_stop(w->opt);
        return HUGE_VAL;
    }
    if (gx)
        for (i = 0; i < w->na; i++)
            gx[i] = w->grad[w->act[i]] * w->c[w->act[i]] / w->pscale;
    return pi / w->pscale;
}

/* The live constraints as NLopt's r_k = -g_k / Lmax <= 0, with the dense
   Jacobian dr_k/dx_i at gx[k n + i]. */
static void nlopt_constraints(unsigned m, double *r, unsigned n, const double *x, double *gx,
                              void *data)
{
    nlopt_ws *w = data;
    size_t k, e;
    (void)m;
    to_q(w, x);
    tsg_constraints(w->model, w->flags, w->q, w->gall);
    for (k = 0; k < w->ncon; k++)
        r[k] = -w->gall[w->con[k]] / w->lmax;
    if (!gx)
        return;
    memset(gx, 0, (size_t)m * n * sizeof *gx);
    for (k = 0; k < w->ncon; k++) {
        size_t idx[TSG_CON_NNZ];
        double val[TSG_CON_NNZ];
        size_t nnz = tsg_constraint_gradient(w->model, w->flags, w->q, w->con[k], idx, val);
        for (e = 0; e < nnz; e++)
            if (w->pos[idx[e]] >= 0)
                gx[k * n + (size_t)w->pos[idx[e]]] = -val[e] * w->c[idx[e]] / w->lmax;
    }
}

/* The gradient of equality k at w->q in x over the active coordinates,
   over Lmax, into the dense row (n numbers, zeroed first). */
static void equality_row(nlopt_ws *w, size_t k, double *row, size_t n)
{
    size_t idx[TSG_EQ_NNZ], e, nnz;
    double val[TSG_EQ_NNZ];
    memset(row, 0, n * sizeof *row);
    nnz = tsg_equality_gradient(w->model, w->q, k, idx, val);
    for (e = 0; e < nnz; e++)
        if (w->pos[idx[e]] >= 0)
            row[w->pos[idx[e]]] += val[e] * w->c[idx[e]] / w->lmax;
}

/* The live equalities as NLopt's r_k = h_k / Lmax = 0, with the dense
   Jacobian at gx[k n + i]. */
static void nlopt_equalities(unsigned m, double *r, unsigned n, const double *x, double *gx,
                             void *data)
{
    nlopt_ws *w = data;
    size_t k;
    (void)m;
    to_q(w, x);
    tsg_equality(w->model, w->q, w->h);
    for (k = 0; k < w->neqa; k++) {
        r[k] = w->h[w->eq[k]] / w->lmax;
        if (gx)
            equality_row(w, w->eq[k], gx + k * n, n);
    }
}

/* Least squares min |M y - b| for the m x p matrix M (row-major, in w->A)
   and b (w->b) by the SVD, singular values below NLOPT_SVD_DROP of the
   largest dropped; y (p) receives the minimum-norm solution.  Uses w->V,
   w->S, w->work; destroys w->A. */
static void lsq_svd(nlopt_ws *w, size_t m, size_t p, double *y)
{
    size_t i, j, k;
    memset(y, 0, p * sizeof *y);
    if (m == 0 || p == 0)
        return;
    if (m >= p) {
        /* M = U S V^T, U overwrites M (m x p): y = V S^+ U^T b */
        tsg_svd(w->A, m, p, w->V, w->S, w->work);
        for (k = 0; k < p; k++) {
            double t = 0;
            if (!(w->S[k] > NLOPT_SVD_DROP * w->S[0]))
                continue;
            for (i = 0; i < m; i++)
                t += w->A[i * p + k] * w->b[i];
            t /= w->S[k];
            for (j = 0; j < p; j++)
                y[j] += w->V[j * p + k] * t;
        }
    } else {
        /* fewer equations than unknowns: M^T = U S V^T (p x m, U written over
           M^T, which is stored after M), so M = V S U^T and the minimum-norm
           solution is y = U S^+ V^T b */
        double *T = w->A + m * p;
        for (i = 0; i < m; i++)
            for (j = 0; j < p; j++)
                T[j * m + i] = w->A[i * p + j];
        tsg_svd(T, p, m, w->V, w->S, w->work);
        for (k = 0; k < m; k++) {
            double t = 0;
            if (!(w->S[k] > NLOPT_SVD_DROP * w->S[0]))
                continue;
            for (i = 0; i < m; i++)
                t += w->V[i * m + k] * w->b[i];
            t /= w->S[k];
            for (j = 0; j < p; j++)
                y[j] += T[j * m + k] * t;
        }
    }
}

static int at_lower(const nlopt_ws *w, const tsg_options *o, size_t j)
{
    return isfinite(w->lo[j]) && w->q[j] - w->lo[j] <= o->active_tol * w->c[j];
}

static int at_upper(const nlopt_ws *w, const tsg_options *o, size_t j)
{
    return isfinite(w->hi[j]) && w->hi[j] - w->q[j] <= o->active_tol * w->c[j];
}

/* The sparse gradient of the row of column code ce (an inequality or an
   equality, see nlopt_ws.col) at w->q; returns its number of entries. */
static size_t row_gradient(nlopt_ws *w, size_t ce, size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ])
{
    if (ce < w->ncon_all)
        return tsg_constraint_gradient(w->model, w->flags, w->q, ce, idx, val);
    return tsg_equality_gradient(w->model, w->q, ce - w->ncon_all - 2 * w->nq, idx, val);
}

/* Moves w->x (and w->q) onto the live constraints with g_k <= active_tol
   Lmax, g_k = 0, and the live equalities, by min-norm Gauss-Newton steps in
   x over the active coordinates that are not at a bound, then back into
   the bounds. */
static void project(nlopt_ws *w, const tsg_options *o)
{
    size_t it, i, k, e, nv, nr;
    if (w->ncon == 0 && w->neqa == 0)
        return;
    to_q(w, w->x);
    nv = 0;
    for (i = 0; i < w->na; i++) {
        size_t j = w->act[i];
        if (!at_lower(w, o, j) && !at_upper(w, o, j))
            w->var[nv++] = i;
    }
    for (it = 0; it < NLOPT_PROJECT_STEPS && nv > 0; it++) {
        nr = 0;
        if (w->ncon > 0)
            tsg_constraints(w->model, w->flags, w->q, w->gall);
        for (k = 0; k < w->ncon; k++)
            if (w->gall[w->con[k]] <= o->active_tol * w->lmax)
                w->col[nr++] = w->con[k];
        if (w->neqa > 0)
            tsg_equality(w->model, w->q, w->h);
        for (k = 0; k < w->neqa; k++)
            w->col[nr++] = w->ncon_all + 2 * w->nq + w->eq[k];
        if (nr == 0)
            return;
        memset(w->A, 0, nr * nv * sizeof *w->A);
        for (k = 0; k < nr; k++) {
            size_t idx[TSG_CON_NNZ];
            double val[TSG_CON_NNZ];
            const size_t ce = w->col[k], nnz = row_gradient(w, ce, idx, val);
            w->b[k] =
                -(ce < w->ncon_all ? w->gall[ce] : w->h[ce - w->ncon_all - 2 * w->nq]) / w->lmax;
            for (e = 0; e < nnz; e++) {
                long p = w->pos[idx[e]];
                size_t v;
                if (p < 0)
                    continue;
                for (v = 0; v < nv && w->var[v] != (size_t)p; v++)
                    ;
                if (v < nv)
                    w->A[k * nv + v] += val[e] * w->c[idx[e]] / w->lmax;
            }
        }
        lsq_svd(w, nr, nv, w->y);
        for (i = 0; i < nv; i++) {
            size_t a = w->var[i];
            w->x[a] = fmin(fmax(w->x[a] + w->y[i], w->xlo[a]), w->xhi[a]);
        }
        to_q(w, w->x);
    }
}

/* The multipliers at w->q, by least squares on the stationarity condition
   over the active coordinates,
       dPi/dq_i = sum_k mult_k dg_k/dq_i + lower_i - upper_i + sum_k mu_k dh_k/dq_i,
   with the constraints active to active_tol, the bounds within it and the
   live equalities; negative ones are set to 0 (not the equalities' mu,
   into w->eqmult).  Rows are scaled by c_i (the x variables) and
   columns to unit norm.  Fills w->grad, w->gall, w->mult, w->lmult,
   w->umult.  Returns the KKT residual in x, relative to P: the largest
   stationarity residual |dL/dx_i| / P and constraint violation
   max(0, -g_k) / Lmax or |h_k| / Lmax; *fmx receives the largest |dPi/dq_i| over the active
   coordinates not at a bound.  HUGE_VAL if Pi cannot be evaluated. */
static double kkt(nlopt_ws *w, const tsg_options *o, double *fmx)
{
    const size_t na = w->na, nq = w->nq, nall = tsg_constraints_count(w->model, w->flags);
    size_t i, k, e, ncol = 0;
    double res = 0;

    *fmx = HUGE_VAL;
    memset(w->mult, 0, (nall + 1) * sizeof *w->mult);
    memset(w->lmult, 0, nq * sizeof *w->lmult);
    memset(w->umult, 0, nq * sizeof *w->umult);
    memset(w->eqmult, 0, (w->neq + 1) * sizeof *w->eqmult);
    if (tsg_energy(w->model, w->lv, w->q, NULL, w->grad, NULL) != TSG_OK)
        return HUGE_VAL;
    *fmx = 0;
    if (nall > 0)
        tsg_constraints(w->model, w->flags, w->q, w->gall);
    if (w->neq > 0)
        tsg_equality(w->model, w->q, w->h);
    /* the columns: active constraints, then active bounds */
    for (k = 0; k < w->ncon; k++) {
        double g = w->gall[w->con[k]];
        res = fmax(res, -g / w->lmax);
        if (g <= o->active_tol * w->lmax)
            w->col[ncol++] = w->con[k];
    }
    for (i = 0; i < na; i++) {
        size_t j = w->act[i];
        int bound = 0;
        if (at_lower(w, o, j))
            w->col[ncol++] = w->ncon_all + j, bound = 1;
        if (at_upper(w, o, j))
            w->col[ncol++] = w->ncon_all + nq + j, bound = 1;
        if (!bound)
            *fmx = fmax(*fmx, fabs(w->grad[j]));
    }
    for (k = 0; k < w->neqa; k++) {
        res = fmax(res, fabs(w->h[w->eq[k]]) / w->lmax);
        w->col[ncol++] = w->ncon_all + 2 * nq + w->eq[k];
    }
    for (i = 0; i < na; i++)
        w->f[i] = w->grad[w->act[i]] * w->c[w->act[i]]; /* dPi/dx_i */
    if (ncol > 0) {
        memset(w->A, 0, na * ncol * sizeof *w->A);
        for (e = 0; e < ncol; e++) {
            size_t ce = w->col[e];
            if (ce < w->ncon_all || ce >= w->ncon_all + 2 * nq) {
                size_t idx[TSG_CON_NNZ];
                double val[TSG_CON_NNZ];
                size_t nnz = row_gradient(w, ce, idx, val);
                for (k = 0; k < nnz; k++)
                    if (w->pos[idx[k]] >= 0)
                        w->A[(size_t)w->pos[idx[k]] * ncol + e] += val[k] * w->c[idx[k]];
            } else if (ce < w->ncon_all + nq) {
                size_t j = ce - w->ncon_all;
                w->A[(size_t)w->pos[j] * ncol + e] = w->c[j];
            } else {
                size_t j = ce - w->ncon_all - nq;
                w->A[(size_t)w->pos[j] * ncol + e] = -w->c[j];
            }
        }
        for (e = 0; e < ncol; e++) {
            double s = 0;
            for (i = 0; i < na; i++)
                s += w->A[i * ncol + e] * w->A[i * ncol + e];
            w->cnorm[e] = s > 0 ? sqrt(s) : 1;
        }
        for (i = 0; i < na; i++) {
            w->b[i] = w->f[i];
            for (e = 0; e < ncol; e++)
                w->A[i * ncol + e] /= w->cnorm[e];
        }
        lsq_svd(w, na, ncol, w->y);
        for (e = 0; e < ncol; e++) {
            size_t ce = w->col[e];
            double v = fmax(0.0, w->y[e] / w->cnorm[e]);
            if (ce >= w->ncon_all + 2 * nq)
                w->eqmult[ce - w->ncon_all - 2 * nq] = w->y[e] / w->cnorm[e];
            else if (ce < w->ncon_all)
                w->mult[ce] = v;
            else if (ce < w->ncon_all + nq)
                w->lmult[ce - w->ncon_all] = v;
            else
                w->umult[ce - w->ncon_all - nq] = v;
        }
        /* dL/dx = dPi/dx - sum mult dg/dx - lower + upper */
        for (e = 0; e < ncol; e++) {
            size_t ce = w->col[e];
            if (ce < w->ncon_all || ce >= w->ncon_all + 2 * nq) {
                size_t idx[TSG_CON_NNZ];
                double val[TSG_CON_NNZ];
                const double mu =
                    ce < w->ncon_all ? w->mult[ce] : w->eqmult[ce - w->ncon_all - 2 * nq];
                size_t nnz = row_gradient(w, ce, idx, val);
                for (k = 0; k < nnz; k++)
                    if (w->pos[idx[k]] >= 0)
                        w->f[w->pos[idx[k]]] -= mu * val[k] * w->c[idx[k]];
            } else if (ce < w->ncon_all + nq) {
                size_t j = ce - w->ncon_all;
                w->f[w->pos[j]] -= w->lmult[j] * w->c[j];
            } else {
                size_t j = ce - w->ncon_all - nq;
                w->f[w->pos[j]] += w->umult[j] * w->c[j];
            }
        }
    }
    for (i = 0; i < na; i++)
        res = fmax(res, fabs(w->f[i]) / w->pscale);
    return isfinite(res) ? res : HUGE_VAL;
}

/* One run of NLopt from w->x with at most maxeval evaluations. */
static nlopt_result nlopt_run(nlopt_ws *w, const char *name, nlopt_algorithm alg,
                              const tsg_options *o, int maxeval, char *reason, size_t len)
{
    nlopt_result res;
    double fval = 0;
    w->opt = nlopt_create(alg, (unsigned)w->na);
    if (!w->opt)
        return NLOPT_OUT_OF_MEMORY;
    if (nlopt_set_min_objective(w->opt, nlopt_objective, w) < 0 ||
        nlopt_set_lower_bounds(w->opt, w->xlo) < 0 || nlopt_set_upper_bounds(w->opt, w->xhi) < 0 ||
        nlopt_set_xtol_rel(w->opt, o->opt_tol) < 0 || nlopt_set_ftol_rel(w->opt, o->opt_tol) < 0 ||
        nlopt_set_maxeval(w->opt, maxeval) < 0 ||
        (w->ncon > 0 && nlopt_add_inequality_mconstraint(w->opt, (unsigned)w->ncon,
                                                         nlopt_constraints, w, w->ctol) < 0) ||
        (w->neqa > 0 && nlopt_add_equality_mconstraint(w->opt, (unsigned)w->neqa, nlopt_equalities,
                                                       w, w->eqtol) < 0)) {
        const char *msg = nlopt_get_errmsg(w->opt);
        snprintf(reason, len, "NLopt %s rejected the problem%s%s", name, msg ? ": " : "",
                 msg ? msg : "");
        nlopt_destroy(w->opt);
        w->opt = NULL;
        return NLOPT_INVALID_ARGS;
    }
    res = nlopt_optimize(w->opt, w->x, &fval);
    if (res < 0 && res != NLOPT_FORCED_STOP && res != NLOPT_ROUNDOFF_LIMITED) {
        const char *msg = nlopt_get_errmsg(w->opt);
        snprintf(reason, len, "NLopt %s: %s%s%s", name, nlopt_result_to_string(res),
                 msg ? ": " : "", msg ? msg : "");
    }
    nlopt_destroy(w->opt);
    w->opt = NULL;
    return res;
}

static tsg_status nlopt_solve(const char *name, nlopt_algorithm alg, const tsg_model *m,
                              const double *lv, const unsigned char *active, const tsg_options *o,
                              void *ws, double *q, tsg_backend_info *info)
{
    nlopt_ws *w = ws;
    const size_t nq = w->nq;
    const size_t nall = tsg_constraints_count(m, o->constraints);
    double *mult = info->mult, *lmult = info->lower_mult, *umult = info->upper_mult;
    double *eqmult = info->eq_mult;
    double best = HUGE_VAL, fmx = 0, scale;
    nlopt_result res = NLOPT_SUCCESS, fail_res = NLOPT_SUCCESS;
    char runmsg[sizeof info->reason] = "";
    size_t k;
    tsg_status st;
    int run, succeeded = 0;

    memset(info, 0, sizeof *info);
    info->mult = mult, info->lower_mult = lmult, info->upper_mult = umult;
    info->eq_mult = eqmult;
    if (alg == NLOPT_LD_LBFGS && o->constraints != 0) {
        snprintf(info->reason, sizeof info->reason,
                 "lbfgs cannot enforce inequality constraints; use slsqp, mma, ccsaq or ipopt");
        return TSG_EINVAL;
    }
    if (alg != NLOPT_LD_SLSQP && w->neq > 0) {
        snprintf(info->reason, sizeof info->reason,
                 "%s cannot enforce equality constraints (this structure has %zu: shared nodes "
                 "or supported strut tips); use slsqp or ipopt",
                 name, w->neq);
        return TSG_EINVAL;
    }
    w->model = m, w->lv = lv, w->flags = o->constraints;
    w->nevals = 0, w->fail = TSG_OK;
    w->lmax = tsg_model_longest(m);
    tsg_backend_bounds(m, w->lo, w->hi);
    w->na = tsg_backend_scale(m, active, q, w->lo, w->hi, w->lmax, w->c, w->pos, w->act, w->q, w->x,
                              w->xlo, w->xhi);
    /* live constraints: those that involve an active coordinate; the others
       are constants, which must hold at the start */
    w->ncon = 0;
    if (nall > 0) {
        tsg_constraints(m, o->constraints, w->q, w->gall);
        for (k = 0; k < nall; k++) {
            size_t idx[TSG_CON_NNZ], nnz;
            double val[TSG_CON_NNZ];
            int live = tsg_backend_constraint(m, o->constraints, w->q, k, w->gall[k], active,
                                              o->active_tol * w->lmax, idx, val, &nnz, info->reason,
                                              sizeof info->reason);
            if (live < 0)
                return TSG_ENOCONV;
            if (live) {
                w->con[w->ncon] = k;
                w->ctol[w->ncon++] = o->active_tol;
            }
        }
    }
    /* live equalities likewise */
    w->neqa = 0;
    if (w->neq > 0) {
        tsg_equality(m, w->q, w->h);
        for (k = 0; k < w->neq; k++) {
            int live = tsg_backend_equality(m, w->q, k, w->h[k], active, o->active_tol * w->lmax,
                                            info->reason, sizeof info->reason);
            if (live < 0)
                return TSG_ENOCONV;
            if (live) {
                w->eq[w->neqa] = k;
                w->eqtol[w->neqa++] = o->active_tol;
            }
        }
    }
    st = tsg_energy(m, lv, w->q, NULL, w->grad, NULL);
    if (st == TSG_OK)
        st = tsg_backend_energy_scale(m, lv, w->q, &w->pscale);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
        return st;
    }
    if (!(w->pscale > 0) || !isfinite(w->pscale))
        w->pscale = 1;

    /* runs, each from the projection of the one before, while the KKT
       residual decreases (a run from the same state would repeat itself) */
    memcpy(w->xbest, w->x, w->na * sizeof *w->x);
    for (run = 0; run < NLOPT_MAX_RUNS && w->na > 0 && w->nevals < o->opt_maxeval; run++) {
        int left = o->opt_maxeval - w->nevals, cap = o->opt_maxeval / NLOPT_MAX_RUNS;
        double r;
        res = nlopt_run(w, name, alg, o, cap > 0 && cap < left ? cap : left, runmsg, sizeof runmsg);
        if (w->fail == TSG_EDOMAIN || res == NLOPT_INVALID_ARGS || res == NLOPT_OUT_OF_MEMORY)
            break;
        if (res == NLOPT_SUCCESS || res == NLOPT_FTOL_REACHED || res == NLOPT_XTOL_REACHED)
            succeeded = 1;
        else
            fail_res = res;
        project(w, o);
        r = kkt(w, o, &fmx);
        if (!(r < best))
            break;
        best = r;
        memcpy(w->xbest, w->x, w->na * sizeof *w->x);
        if (r <= o->opt_tol ||
            (res != NLOPT_SUCCESS && res != NLOPT_FTOL_REACHED && res != NLOPT_XTOL_REACHED &&
             res != NLOPT_ROUNDOFF_LIMITED && res != NLOPT_MAXEVAL_REACHED))
            break;
    }
    info->iterations = w->nevals;
    if (best == HUGE_VAL && w->na > 0) {
        /* the first run failed outright */
        if (w->fail == TSG_EDOMAIN) {
            snprintf(info->reason, sizeof info->reason,
                     "NLopt %s stopped: an evaluation hit a zero-length tie", name);
            return TSG_EDOMAIN;
        }
        snprintf(info->reason, sizeof info->reason, "%s", runmsg[0] ? runmsg : "NLopt failed");
        if (res == NLOPT_OUT_OF_MEMORY)
            return TSG_ENOMEM;
        if (res == NLOPT_INVALID_ARGS)
            return TSG_EINVAL;
        return TSG_ENOCONV;
    }
    info->reason[0] = '\0';
    memcpy(w->x, w->xbest, w->na * sizeof *w->x);
    to_q(w, w->x);
    kkt(w, o, &fmx);
    st = tsg_backend_residual(m, lv, w->q, w->f, &scale);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the final state is outside the model");
        return st;
    }
    memcpy(q, w->q, nq * sizeof *q);
    info->scale = scale;
    info->residual_max = fmx;
    if (mult)
        memcpy(mult, w->mult, nall * sizeof *mult);
    if (lmult)
        memcpy(lmult, w->lmult, nq * sizeof *lmult);
    if (umult)
        memcpy(umult, w->umult, nq * sizeof *umult);
    if (eqmult)
        memcpy(eqmult, w->eqmult, w->neq * sizeof *eqmult);
    if (succeeded || w->na == 0)
        return TSG_OK;
    switch (fail_res) {
    case NLOPT_MAXEVAL_REACHED:
        snprintf(info->reason, sizeof info->reason,
                 "NLopt %s: MAXEVAL_REACHED after %d evaluations", name, w->nevals);
        break;
    case NLOPT_ROUNDOFF_LIMITED:
        snprintf(info->reason, sizeof info->reason,
                 "NLopt %s: ROUNDOFF_LIMITED (halted because roundoff errors limited progress)",
                 name);
        break;
    default:
        if (runmsg[0])
            snprintf(info->reason, sizeof info->reason, "%s", runmsg);
        else
            snprintf(info->reason, sizeof info->reason, "NLopt %s: %s", name,
                     nlopt_result_to_string(fail_res));
        break;
    }
    return TSG_ENOCONV;
}

static tsg_status slsqp_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve("LD_SLSQP", NLOPT_LD_SLSQP, m, lv, active, o, ws, q, info);
}

static tsg_status mma_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                            const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve("LD_MMA", NLOPT_LD_MMA, m, lv, active, o, ws, q, info);
}

static tsg_status ccsaq_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve("LD_CCSAQ", NLOPT_LD_CCSAQ, m, lv, active, o, ws, q, info);
}

static tsg_status lbfgs_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve("LD_LBFGS", NLOPT_LD_LBFGS, m, lv, active, o, ws, q, info);
}

const tsg_backend tsg_backend_slsqp = { "slsqp", nlopt_ws_alloc, nlopt_ws_free, slsqp_solve };
const tsg_backend tsg_backend_mma = { "mma", nlopt_ws_alloc, nlopt_ws_free, mma_solve };
const tsg_backend tsg_backend_ccsaq = { "ccsaq", nlopt_ws_alloc, nlopt_ws_free, ccsaq_solve };
const tsg_backend tsg_backend_lbfgs = { "lbfgs", nlopt_ws_alloc, nlopt_ws_free, lbfgs_solve };

#else

typedef int tsg_backend_nlopt_unused; /* NLopt left out: an empty unit */

#endif /* TSG_HAVE_NLOPT */
