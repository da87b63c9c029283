/* NLopt backends: minimise Pi over the active coordinates with LD_SLSQP,
   LD_MMA, LD_CCSAQ (bounds and the inequalities of options->constraints) or
   LD_LBFGS (bounds only), then recover the multipliers by least squares on
   the stationarity condition.

   Scaling.  The optimiser sees x_i = q_i / c_i with c_i the longest strut
   Lmax for a base coordinate (a, b) and 1 for an angle, so that every
   variable is O(1); the objective Pi / P with P the residual scale of
   tsg_residual() at the start state (the largest tie force or load times its
   lever, N mm), so that its gradient is O(1) as well; and each constraint
   g_k / Lmax (a tie's extension or a top's height as a fraction of the
   longest strut).  The initial step of MMA and CCSAQ is
   options->max_angle_step for an angle and options->max_length_step (a
   fraction of Lmax) for a base coordinate, the same limits as Newton's.

   Stopping: xtol_rel = ftol_rel = options->opt_tol, maxeval =
   options->opt_maxeval; a constraint is satisfied to options->active_tol
   (times Lmax).  The start is moved into the bounds if it lies outside. */
#ifdef TSG_HAVE_NLOPT

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>
#include <nlopt.h>

#include "backend.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

typedef struct {
    /* sizes of the model: coordinates, constraints of every kind */
    size_t nq, ncon_all;
    /* per solve */
    const tsg_model *model;
    const double *lv;
    unsigned flags;     /* options->constraints */
    size_t na, ncon;    /* active coordinates, live constraints */
    size_t *act;        /* na active indices into q */
    long *pos;          /* nq: position of q_i among the active ones, or -1 */
    size_t *con;        /* ncon live constraints (indices into all of them) */
    double *c;          /* nq: q_i = c_i x_i */
    double lmax, pscale;
    double *x, *xlo, *xhi, *ctol, *dx; /* na (ctol: ncon_all) */
    double *q, *grad, *f;               /* nq scratch */
    double *gall;                       /* ncon_all constraint values */
    nlopt_opt opt;
    int nevals;
    tsg_status fail;    /* TSG_EDOMAIN when a callback hit a zero-length tie */
    /* least squares for the multipliers: at most nq rows and ncon_all + 2 nq
       columns (big); A holds 2 big^2 doubles, V big^2 */
    double *A, *V, *S, *work, *b, *y, *cnorm;
    size_t *col;        /* what each column is: constraint k, or ncon_all + i
                           for the lower bound of q_i, or ncon_all + nq + i
                           for its upper bound */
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
    free(w->xlo);
    free(w->xhi);
    free(w->ctol);
    free(w->dx);
    free(w->q);
    free(w->grad);
    free(w->f);
    free(w->gall);
    free(w->A);
    free(w->V);
    free(w->S);
    free(w->work);
    free(w->b);
    free(w->y);
    free(w->cnorm);
    free(w->col);
    free(w);
}

static void *nlopt_ws_alloc(const tsg_model *m)
{
    nlopt_ws *w = calloc(1, sizeof *w);
    size_t nq, nc, ncol, big;
    if (!w)
        return NULL;
    nq = w->nq = TSG_QPS * tsg_model_nstruts(m);
    nc = w->ncon_all = tsg_constraints_count(m, TSG_CON_TENSION | TSG_CON_GROUND);
    ncol = nc + 2 * nq; /* every constraint and both bounds of every coordinate */
    big = ncol;
    w->act = malloc(nq * sizeof *w->act);
    w->pos = malloc(nq * sizeof *w->pos);
    w->con = malloc((nc + 1) * sizeof *w->con);
    w->c = malloc(nq * sizeof *w->c);
    w->x = malloc(nq * sizeof *w->x);
    w->xlo = malloc(nq * sizeof *w->xlo);
    w->xhi = malloc(nq * sizeof *w->xhi);
    w->ctol = malloc((nc + 1) * sizeof *w->ctol);
    w->dx = malloc(nq * sizeof *w->dx);
    w->q = malloc(nq * sizeof *w->q);
    w->grad = malloc(nq * sizeof *w->grad);
    w->f = malloc(nq * sizeof *w->f);
    w->gall = malloc((nc + 1) * sizeof *w->gall);
    w->A = malloc(2 * big * big * sizeof *w->A);
    w->V = malloc(big * big * sizeof *w->V);
    w->S = malloc(big * sizeof *w->S);
    w->work = malloc(big * sizeof *w->work);
    w->b = malloc(big * sizeof *w->b);
    w->y = malloc(big * sizeof *w->y);
    w->cnorm = malloc(big * sizeof *w->cnorm);
    w->col = malloc(ncol * sizeof *w->col);
    if (!w->act || !w->pos || !w->con || !w->c || !w->x || !w->xlo || !w->xhi || !w->ctol ||
        !w->dx || !w->q || !w->grad || !w->f || !w->gall || !w->A || !w->V || !w->S ||
        !w->work || !w->b || !w->y || !w->cnorm || !w->col) {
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

/* Least squares min |M y - b| for the m x p matrix M (row-major, in w->A)
   by the SVD, singular values below 1e-12 of the largest dropped; y (p)
   receives the minimum-norm solution.  Uses w->V, w->S, w->work. */
static void lsq_svd(nlopt_ws *w, size_t m, size_t p, double *y)
{
    size_t i, j, k;
    const double drop = 1e-12; /* relative singular-value cut-off */
    memset(y, 0, p * sizeof *y);
    if (m == 0 || p == 0)
        return;
    if (m >= p) {
        /* M = U S V^T, U overwrites M (m x p): y = V S^+ U^T b */
        gsl_matrix_view U = gsl_matrix_view_array(w->A, m, p);
        gsl_matrix_view V = gsl_matrix_view_array(w->V, p, p);
        gsl_vector_view S = gsl_vector_view_array(w->S, p);
        gsl_vector_view wk = gsl_vector_view_array(w->work, p);
        gsl_linalg_SV_decomp(&U.matrix, &V.matrix, &S.vector, &wk.vector);
        for (k = 0; k < p; k++) {
            double t = 0;
            if (!(w->S[k] > drop * w->S[0]))
                continue;
            for (i = 0; i < m; i++)
                t += w->A[i * p + k] * w->b[i];
            t /= w->S[k];
            for (j = 0; j < p; j++)
                y[j] += w->V[j * p + k] * t;
        }
    } else {
        /* fewer equations than unknowns: M^T = U S V^T (p x m), so M = V S U^T
           and the minimum-norm solution is y = U S^+ V^T b */
        gsl_matrix_view U;
        gsl_matrix_view V = gsl_matrix_view_array(w->V, m, m);
        gsl_vector_view S = gsl_vector_view_array(w->S, m);
        gsl_vector_view wk = gsl_vector_view_array(w->work, m);
        double *T = w->A + m * p; /* M^T, after M in the buffer (2 big^2) */
        for (i = 0; i < m; i++)
            for (j = 0; j < p; j++)
                T[j * m + i] = w->A[i * p + j];
        U = gsl_matrix_view_array(T, p, m);
        gsl_linalg_SV_decomp(&U.matrix, &V.matrix, &S.vector, &wk.vector);
        for (k = 0; k < m; k++) {
            double t = 0;
            if (!(w->S[k] > drop * w->S[0]))
                continue;
            for (i = 0; i < m; i++)
                t += w->V[i * m + k] * w->b[i];
            t /= w->S[k];
            for (j = 0; j < p; j++)
                y[j] += T[j * m + k] * t;
        }
    }
}

/* After the optimiser: the multipliers, by least squares on the stationarity
   condition over the active coordinates,
       dPi/dq_i = sum_k mult_k dg_k/dq_i + lower_i - upper_i,
   with the constraints active to active_tol (g_k <= active_tol Lmax) and the
   bounds within active_tol (times c_i); negative multipliers are set to 0 and
   the KKT check is the caller's.  Rows are scaled by c_i (the x variables)
   and columns to unit norm.  Also the residual of the coordinates not at an
   active bound.  w->q and w->grad must hold the final state and gradient. */
static tsg_status multipliers(nlopt_ws *w, const tsg_options *o, tsg_backend_info *info)
{
    const double *lo = tsg_model_lower(w->model), *hi = tsg_model_upper(w->model);
    const double gtol = o->active_tol * w->lmax;
    size_t i, k, e, ncol = 0, na = w->na, nq = w->nq;
    size_t ncon = tsg_constraints_count(w->model, w->flags);
    double fmx = 0;

    if (info->mult)
        memset(info->mult, 0, ncon * sizeof *info->mult);
    if (info->lower_mult)
        memset(info->lower_mult, 0, nq * sizeof *info->lower_mult);
    if (info->upper_mult)
        memset(info->upper_mult, 0, nq * sizeof *info->upper_mult);
    if (ncon > 0)
        tsg_constraints(w->model, w->flags, w->q, w->gall);
    /* the columns: active constraints, then active bounds */
    for (k = 0; k < w->ncon; k++)
        if (w->gall[w->con[k]] <= gtol)
            w->col[ncol++] = w->con[k];
    for (i = 0; i < na; i++) {
        size_t j = w->act[i];
        int at_bound = 0;
        if (isfinite(lo[j]) && w->q[j] - lo[j] <= o->active_tol * w->c[j])
            w->col[ncol++] = w->ncon_all + j, at_bound = 1;
        if (isfinite(hi[j]) && hi[j] - w->q[j] <= o->active_tol * w->c[j])
            w->col[ncol++] = w->ncon_all + nq + j, at_bound = 1;
        if (!at_bound)
            fmx = fmax(fmx, fabs(w->grad[j]));
    }
    info->residual_max = fmx;
    if (ncol == 0)
        return TSG_OK;
    memset(w->A, 0, na * ncol * sizeof *w->A);
    for (e = 0; e < ncol; e++) {
        size_t ce = w->col[e];
        if (ce < w->ncon_all) {
            size_t idx[TSG_CON_NNZ];
            double val[TSG_CON_NNZ];
            size_t nnz = tsg_constraint_gradient(w->model, w->flags, w->q, ce, idx, val);
            for (k = 0; k < nnz; k++)
                if (w->pos[idx[k]] >= 0)
                    w->A[(size_t)w->pos[idx[k]] * ncol + e] = val[k] * w->c[idx[k]];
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
        for (i = 0; i < na; i++)
            w->A[i * ncol + e] /= w->cnorm[e];
    }
    for (i = 0; i < na; i++)
        w->b[i] = w->grad[w->act[i]] * w->c[w->act[i]];
    lsq_svd(w, na, ncol, w->y);
    for (e = 0; e < ncol; e++) {
        size_t ce = w->col[e];
        double v = fmax(0.0, w->y[e] / w->cnorm[e]);
        if (ce < w->ncon_all) {
            if (info->mult)
                info->mult[ce] = v;
        } else if (ce < w->ncon_all + nq) {
            if (info->lower_mult)
                info->lower_mult[ce - w->ncon_all] = v;
        } else if (info->upper_mult) {
            info->upper_mult[ce - w->ncon_all - nq] = v;
        }
    }
    return TSG_OK;
}

static tsg_status nlopt_solve(nlopt_algorithm alg, const tsg_model *m, const double *lv,
                              const unsigned char *active, const tsg_options *o, void *ws,
                              double *q, tsg_backend_info *info)
{
    nlopt_ws *w = ws;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    const size_t nq = w->nq, n = tsg_model_nstruts(m);
    double *mult = info->mult, *lmult = info->lower_mult, *umult = info->upper_mult;
    size_t i, j, k;
    double fval = 0, scale;
    nlopt_result res = NLOPT_SUCCESS;
    tsg_status st;

    memset(info, 0, sizeof *info);
    info->mult = mult, info->lower_mult = lmult, info->upper_mult = umult;
    if (alg == NLOPT_LD_LBFGS && o->constraints != 0) {
        snprintf(info->reason, sizeof info->reason,
                 "lbfgs cannot enforce inequality constraints; use slsqp, mma, ccsaq or ipopt");
        return TSG_EINVAL;
    }
    w->model = m, w->lv = lv, w->flags = o->constraints;
    w->nevals = 0, w->fail = TSG_OK;
    w->lmax = 0;
    for (j = 0; j < n; j++)
        w->lmax = fmax(w->lmax, tsg_model_length(m, j));
    w->na = 0;
    for (i = 0; i < nq; i++) {
        int angle = (i % TSG_QPS) >= TSG_Q_EPS;
        w->c[i] = angle ? 1.0 : w->lmax;
        w->pos[i] = -1;
        if (active[i]) {
            w->pos[i] = (long)w->na;
            w->act[w->na++] = i;
        }
    }
    memcpy(w->q, q, nq * sizeof *q);
    /* the start inside the bounds */
    for (i = 0; i < w->na; i++) {
        size_t a = w->act[i];
        w->q[a] = fmin(fmax(w->q[a], lo[a]), hi[a]);
        w->x[i] = w->q[a] / w->c[a];
        w->xlo[i] = isfinite(lo[a]) ? lo[a] / w->c[a] : -HUGE_VAL;
        w->xhi[i] = isfinite(hi[a]) ? hi[a] / w->c[a] : HUGE_VAL;
        w->dx[i] = (a % TSG_QPS) >= TSG_Q_EPS ? o->max_angle_step : o->max_length_step;
    }
    /* live constraints: those that involve an active coordinate; the others
       are constants, which must hold at the start */
    w->ncon = 0;
    k = tsg_constraints_count(m, o->constraints);
    if (k > 0) {
        tsg_constraints(m, o->constraints, w->q, w->gall);
        for (i = 0; i < k; i++) {
            size_t idx[TSG_CON_NNZ], nnz, e;
            double val[TSG_CON_NNZ];
            int live = 0;
            nnz = tsg_constraint_gradient(m, o->constraints, w->q, i, idx, val);
            for (e = 0; e < nnz; e++)
                live |= active[idx[e]] != 0;
            if (live) {
                w->con[w->ncon] = i;
                w->ctol[w->ncon++] = o->active_tol;
            } else if (w->gall[i] < -o->active_tol * w->lmax) {
                snprintf(info->reason, sizeof info->reason,
                         "constraint %zu is violated (%.3g) and moves with held coordinates only",
                         i + 1, w->gall[i]);
                return TSG_ENOCONV;
            }
        }
    }
    st = tsg_energy(m, lv, w->q, NULL, w->grad, NULL);
    if (st == TSG_OK)
        st = tsg_residual(m, lv, w->q, w->f, &w->pscale);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the start state is outside the model");
        return st;
    }
    if (!(w->pscale > 0) || !isfinite(w->pscale))
        w->pscale = 1;

    if (w->na > 0) {
        int run, nrun = getenv("TSG_RUNS") ? atoi(getenv("TSG_RUNS")) : 1;
        for (run = 0; run < nrun; run++) {
        w->opt = nlopt_create(alg, (unsigned)w->na);
        if (!w->opt)
            return TSG_ENOMEM;
        if (nlopt_set_min_objective(w->opt, nlopt_objective, w) < 0 ||
            nlopt_set_lower_bounds(w->opt, w->xlo) < 0 ||
            nlopt_set_upper_bounds(w->opt, w->xhi) < 0 ||
            nlopt_set_xtol_rel(w->opt, o->opt_tol) < 0 ||
            nlopt_set_ftol_rel(w->opt, o->opt_tol) < 0 ||
            nlopt_set_maxeval(w->opt, o->opt_maxeval) < 0 ||
            nlopt_set_initial_step(w->opt, w->dx) < 0 ||
            (w->ncon > 0 && nlopt_add_inequality_mconstraint(w->opt, (unsigned)w->ncon,
                                                             nlopt_constraints, w,
                                                             w->ctol) < 0)) {
            snprintf(info->reason, sizeof info->reason, "NLopt %s rejected the problem: %s",
                     nlopt_algorithm_name(alg), nlopt_get_errmsg(w->opt) ? nlopt_get_errmsg(w->opt) : "");
            nlopt_destroy(w->opt);
            w->opt = NULL;
            return TSG_EINVAL;
        }
        res = nlopt_optimize(w->opt, w->x, &fval);
        if (getenv("TSG_DEBUG")) {
            to_q(w, w->x); tsg_energy(m, lv, w->q, NULL, w->grad, NULL); multipliers(w, o, info);
            {double st2=0; size_t ii, kk, ee; double gg[64]; memcpy(gg,w->grad,nq*sizeof *gg);
             for(kk=0;kk<tsg_constraints_count(m,o->constraints);kk++){size_t idx[8];double v[8];size_t nn=tsg_constraint_gradient(m,o->constraints,w->q,kk,idx,v);for(ee=0;ee<nn;ee++)gg[idx[ee]]-=info->mult[kk]*v[ee];}
             for(ii=0;ii<w->na;ii++) st2=fmax(st2,fabs(gg[w->act[ii]]*w->c[w->act[ii]]/w->pscale));
             tsg_constraints(m,o->constraints,w->q,w->gall);
             fprintf(stderr,"run %d res %s evals %d stat %.3g minG %.3g\n",run,nlopt_result_to_string(res),w->nevals,st2, w->ncon? w->gall[6]:0.0);}
        }
        if (res < 0 && res != NLOPT_FORCED_STOP && res != NLOPT_ROUNDOFF_LIMITED) {
            const char *msg = nlopt_get_errmsg(w->opt);
            snprintf(info->reason, sizeof info->reason, "NLopt %s: %s%s%s",
                     nlopt_algorithm_name(alg), nlopt_result_to_string(res), msg ? ": " : "",
                     msg ? msg : "");
        }
        nlopt_destroy(w->opt);
        w->opt = NULL;
        }
    }
    info->iterations = w->nevals;
    if (w->fail == TSG_EDOMAIN) {
        snprintf(info->reason, sizeof info->reason,
                 "NLopt %s stopped: an evaluation hit a zero-length tie",
                 nlopt_algorithm_name(alg));
        return TSG_EDOMAIN;
    }
    /* the final state (NLopt leaves the best point found in x) */
    to_q(w, w->x);
    st = tsg_energy(m, lv, w->q, NULL, w->grad, NULL);
    if (st == TSG_OK)
        st = tsg_residual(m, lv, w->q, w->f, &scale);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason, "the final state is outside the model");
        return st;
    }
    memcpy(q, w->q, nq * sizeof *q);
    info->scale = scale;
    multipliers(w, o, info);
    switch (res) {
    case NLOPT_SUCCESS:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
        if (getenv("TSG_DEBUG")) snprintf(info->reason, sizeof info->reason, "DEBUG %s", nlopt_result_to_string(res));
        return TSG_OK;
    case NLOPT_MAXEVAL_REACHED:
        snprintf(info->reason, sizeof info->reason,
                 "NLopt %s: MAXEVAL_REACHED after %d evaluations", nlopt_algorithm_name(alg),
                 w->nevals);
        return TSG_ENOCONV;
    case NLOPT_ROUNDOFF_LIMITED:
        snprintf(info->reason, sizeof info->reason,
                 "NLopt %s: ROUNDOFF_LIMITED (halted because roundoff errors limited progress)",
                 nlopt_algorithm_name(alg));
        return TSG_ENOCONV;
    default:
        if (!info->reason[0])
            snprintf(info->reason, sizeof info->reason, "NLopt %s: %s",
                     nlopt_algorithm_name(alg), nlopt_result_to_string(res));
        return res == NLOPT_OUT_OF_MEMORY ? TSG_ENOMEM : TSG_ENOCONV;
    }
}

static tsg_status slsqp_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve(NLOPT_LD_SLSQP, m, lv, active, o, ws, q, info);
}

static tsg_status mma_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                            const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve(NLOPT_LD_MMA, m, lv, active, o, ws, q, info);
}

static tsg_status ccsaq_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve(NLOPT_LD_CCSAQ, m, lv, active, o, ws, q, info);
}

static tsg_status lbfgs_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    return nlopt_solve(NLOPT_LD_LBFGS, m, lv, active, o, ws, q, info);
}

const tsg_backend tsg_backend_slsqp = { "slsqp", nlopt_ws_alloc, nlopt_ws_free, slsqp_solve };
const tsg_backend tsg_backend_mma = { "mma", nlopt_ws_alloc, nlopt_ws_free, mma_solve };
const tsg_backend tsg_backend_ccsaq = { "ccsaq", nlopt_ws_alloc, nlopt_ws_free, ccsaq_solve };
const tsg_backend tsg_backend_lbfgs = { "lbfgs", nlopt_ws_alloc, nlopt_ws_free, lbfgs_solve };

#else

typedef int tsg_backend_nlopt_unused; /* NLopt left out: an empty unit */

#endif /* TSG_HAVE_NLOPT */
