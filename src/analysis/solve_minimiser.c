/* SPDX-License-Identifier: MIT */
/* What follows a minimiser's solve of a load step (src/analysis/solve_impl.h):
   the active constraints and bounds and the forces they exert, the test of
   a strut on its joint's pole, the polish (Newton on the KKT system of the
   active set, or on the residuals when none is active) with its
   second-order test, and the step off a saddle the minimiser stalled next
   to (docs/solver.md). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/solve_impl.h"
#include "core/model_impl.h"
#include "linalg/dense.h"
#include "solvers/line_search.h"
#include "tsg_energy.h"

/* Largest ratio of two successive Newton corrections that the constrained
   polish accepts.  The affine-covariant theory of Newton's method (Deuflhard,
   "Newton Methods for Nonlinear Problems", 2004, Theorem 2.2 and the
   monotonicity test of NLEQ-ERR) gives Theta_k = |dx_{k+1}| / |dx_k| <= h_k / 2
   with h_k the local Kantorovich quantity, and convergence for h_0 < 2;
   Theta_k <= 1/2 at every step estimates h_k <= 1, so that the corrections
   at least halve and the solution lies within their sum, 2 |dx_0|, of the
   start.  The polish is then the KKT point the minimiser was converging
   to, brought to round-off, not another one further away. */
#define POLISH_CONTRACTION 0.5

/* ------------------------------------------------------ the active rows */

/* The name of active row ref (a constraint, nc of them, or a bound; see
   solve_min.rowref), for messages. */
static void row_name(const tsg_model *m, unsigned flags, size_t ref, char *buf, size_t len)
{
    static const char *coord[TSG_QPS] = { "a", "b", "eps", "beta" };
    const size_t nc = tsg_constraints_count(m, flags), nq = TSG_QPS * tsg_model_nstruts(m);
    const size_t ntc = (flags & TSG_CON_TENSION) ? tsg_model_nties(m) : 0;
    if (ref < ntc)
        snprintf(buf, len, "%s at its free length", tsg_model_tie(m, ref)->name);
    else if (ref < nc)
        snprintf(buf, len, "the top of strut %zu on the floor", ref - ntc + 1);
    else
        snprintf(buf, len, "the %s bound of %s_%zu", ref < nc + nq ? "lower" : "upper",
                 coord[(ref - nc) % nq % TSG_QPS], (ref - nc) % nq / TSG_QPS + 1);
}

/* The multiplier of active row ref (solve_min.rowref: constraint, lower or
   upper bound), and where it is kept. */
static double *row_multiplier(solve_min *mn, size_t nc, size_t nq, size_t ref)
{
    return ref < nc        ? &mn->mult[ref]
           : ref < nc + nq ? &mn->lower[ref - nc]
                           : &mn->upper[ref - nc - nq];
}

/* The gradient of constraint k at q into row (4n numbers). */
static void constraint_row(const tsg_model *m, unsigned flags, const double *q, size_t k,
                           double *row)
{
    size_t idx[TSG_CON_NNZ], c, nnz;
    double val[TSG_CON_NNZ];
    memset(row, 0, TSG_QPS * tsg_model_nstruts(m) * sizeof *row);
    nnz = tsg_constraint_gradient(m, flags, q, k, idx, val);
    for (c = 0; c < nnz; c++)
        row[idx[c]] += val[c];
}

/* Whether an active constraint with multiplier mu, whose gradient's
   largest term is force, carries a force above tol: the callers pass
   kkt_tol times the residual scale, the size below which the cross-check
   counts a force as zero.  A constraint that carries none (a top resting on
   the floor with nothing pressing it there) does not hold the structure:
   the second-order test lets the structure leave it. */
static int carries_force(double mu, double force, double tol)
{
    return fabs(mu) * force > tol;
}

/* The force of a unit multiplier on the active row `row` (4n numbers): its
   largest term in the stationarity equations over the active coordinates,
   in the units of the residual's scale (tsg_residual: a base coordinate's
   term times the longest strut lmax, an angle's as it is), so that
   carries_force does not depend on the units. */
static double row_force(const double *row, const unsigned char *active, size_t nq, double lmax)
{
    double f = 0;
    size_t i;
    for (i = 0; i < nq; i++)
        if (active[i])
            f = fmax(f, fabs(row[i]) * tsg_coord_scale(i, lmax));
    return f;
}

size_t tsg_solve_forced_rows_first(const tsg_model *m, const tsg_options *o, solve_ws *w,
                                   double tol)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const size_t nc = tsg_constraints_count(m, o->constraints);
    size_t r, i, ns = 0;
    for (r = 0; r < w->mn.nactive; r++) {
        const size_t ref = w->mn.rowref[r];
        const double mu = *row_multiplier(&w->mn, nc, nq, ref);
        const double force = row_force(w->mn.rows + r * nq, w->active, nq, tsg_model_longest(m));
        if (!carries_force(mu, force, tol))
            continue;
        if (r != ns) {
            /* swap rows r and ns */
            for (i = 0; i < nq; i++) {
                const double t = w->mn.rows[r * nq + i];
                w->mn.rows[r * nq + i] = w->mn.rows[ns * nq + i];
                w->mn.rows[ns * nq + i] = t;
            }
            w->mn.rowref[r] = w->mn.rowref[ns];
            w->mn.rowref[ns] = ref;
        }
        ns++;
    }
    return ns;
}

/* The constraints and bounds active at w->q (g <= active_tol times the
   longest strut): their references and gradient rows into w->mn. */
static void find_active(const tsg_model *m, const tsg_options *o, solve_ws *w)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const size_t nc = tsg_constraints_count(m, o->constraints);
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    const double act = o->active_tol * tsg_model_longest(m);
    size_t k, i;
    w->mn.nactive = 0;
    tsg_constraints(m, o->constraints, w->q, w->mn.g);
    for (k = 0; k < nc; k++)
        if (w->mn.g[k] <= act) {
            w->mn.rowref[w->mn.nactive] = k;
            constraint_row(m, o->constraints, w->q, k, w->mn.rows + w->mn.nactive++ * nq);
        }
    for (i = 0; i < nq; i++)
        if (w->active[i] && (w->q[i] - lo[i] <= act || hi[i] - w->q[i] <= act)) {
            double *row;
            int upper = hi[i] - w->q[i] <= act;
            w->mn.rowref[w->mn.nactive] = nc + (upper ? nq : 0) + i;
            row = w->mn.rows + w->mn.nactive++ * nq;
            memset(row, 0, nq * sizeof *row);
            row[i] = upper ? -1 : 1; /* gradient of hi - x, or of x - lo */
        }
}

/* The forces the constraints and bounds exert, from the multipliers
   (w->mn.mult, lower, upper): w->mn.tie_extra, top_up and base_force. */
static void constraint_forces(const tsg_model *m, const tsg_options *o, solve_ws *w)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const size_t ntc = (o->constraints & TSG_CON_TENSION) ? nt : 0;
    const double *lower = w->mn.lower, *upper = w->mn.upper;
    size_t i, j;
    for (i = 0; i < nt; i++)
        w->mn.tie_extra[i] = i < ntc ? -w->mn.mult[i] : 0;
    for (j = 0; j < n; j++) {
        w->mn.top_up[j] = (o->constraints & TSG_CON_GROUND) ? w->mn.mult[ntc + j] : 0;
        w->mn.base_force[2 * j] = lower[TSG_QPS * j + TSG_Q_A] - upper[TSG_QPS * j + TSG_Q_A];
        w->mn.base_force[2 * j + 1] = lower[TSG_QPS * j + TSG_Q_B] - upper[TSG_QPS * j + TSG_Q_B];
    }
}

/* Appends a sentence to info->reason, after "; " if it holds one already. */
static void add_reason(tsg_backend_info *info, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
static void add_reason(tsg_backend_info *info, const char *fmt, ...)
{
    size_t used = strlen(info->reason);
    va_list ap;
    if (used > 0 && used + 2 < sizeof info->reason) {
        memcpy(info->reason + used, "; ", 3);
        used += 2;
    }
    if (used + 1 >= sizeof info->reason)
        return;
    va_start(ap, fmt);
    vsnprintf(info->reason + used, sizeof info->reason - used, fmt, ap);
    va_end(ap);
}

/* A minimiser's state with a strut on the pole of its joint angles
   (tsg_joint_at_pole) whose joint carries a moment about its cross axis
   (the reaction of tsg_newton3_constrained, with the constraint forces) is no
   minimum: there eps turns the joint's ring about the strut at no cost, the
   cross axis turns with it, and the moment it carried turns the strut
   (the minimisers stop at such states, whose angles make them look
   stationary: a strut on the floor along x under a force across it).
   Then *bst becomes TSG_ENOCONV, saying why, and 1 is returned.  The
   constraint forces are those of w->mn.tie_extra, top_up and base_force.  A
   moment within ftol of the residual's scale is none, as in the
   verification. */
static int pole_check(const tsg_model *m, const tsg_options *o, solve_ws *w, tsg_status *bst,
                      tsg_backend_info *info)
{
    const size_t n = tsg_model_nstruts(m);
    const tsg_constraint_forces forces = { w->mn.tie_extra, w->mn.top_up, w->mn.base_force };
    double dev, scale, *rf = NULL, *rm = NULL;
    size_t j;
    int found = 0;
    for (j = 0; j < n && !tsg_joint_at_pole(w->q, j); j++)
        ;
    if (j == n)
        return 0;
    rf = malloc(3 * n * sizeof *rf);
    rm = malloc(3 * n * sizeof *rm);
    if (!rf || !rm || tsg_residual(m, w->lv, w->q, NULL, &scale) != TSG_OK ||
        tsg_newton3_constrained(m, w->lv, w->q, &forces, &dev, rf, rm) != TSG_OK) {
        add_reason(info, "the moments on its joints could not be computed");
        *bst = TSG_ENOCONV;
        found = 1;
        j = n;
    }
    for (; j < n; j++) {
        const double e = w->q[TSG_QPS * j + TSG_Q_EPS];
        const double mc = -sin(e) * rm[3 * j + 1] + cos(e) * rm[3 * j + 2];
        if (!tsg_joint_at_pole(w->q, j) || !(fabs(mc) > o->ftol * scale))
            continue;
        add_reason(info,
                   "strut %zu lies on the pole of its joint angles (beta = %.6g deg) "
                   "with its joint carrying a moment of %.3g about its cross axis: turning "
                   "the joint's ring, which costs nothing, turns the strut, so the state is "
                   "no minimum",
                   j + 1, w->q[TSG_QPS * j + TSG_Q_BETA] * 180 / M_PI, mc);
        *bst = TSG_ENOCONV;
        found = 1;
        break;
    }
    free(rf);
    free(rm);
    return found;
}

/* -------------------------------------------------------- the KKT polish */

/* The workspace of the KKT polish: na active coordinates act, nr active
   rows with their multipliers mu, the system's order N = na + nr. */
typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    solve_ws *w;
    size_t nq, nc, na, nr, N;
    double lmax, scale;    /* the longest strut; the residual's yardstick */
    size_t *act;           /* nq (na used) */
    size_t *swap;          /* N: the LDL^T's pivoting */
    unsigned char *blk;    /* N */
    unsigned char *in_set; /* nc + 2 nq: the rows that are active */
    double *mu, *force;    /* nr: multipliers, force of a unit multiplier */
    double *K, *F;         /* N x N, N: the KKT system */
    double *H, *grad;      /* nq x nq, nq */
    double *neg, *gv;      /* nc: -multipliers, constraint values */
    double *frows, *eig;   /* nr x nq: the rows that carry a force; nq */
    double f1;             /* the stationarity at the end (residual units) */
} kkt_ws;

static void kkt_free(kkt_ws *k)
{
    free(k->act), free(k->swap), free(k->blk), free(k->in_set), free(k->mu);
    free(k->force), free(k->K), free(k->F), free(k->H), free(k->grad), free(k->neg);
    free(k->gv), free(k->frows), free(k->eig);
}

/* Allocates *k for the active set of w, with the multipliers of its rows
   as the minimiser left them.  Returns 0 if out of memory. */
static int kkt_alloc(kkt_ws *k, const tsg_model *m, const tsg_options *o, solve_ws *w)
{
    size_t i, r;
    memset(k, 0, sizeof *k);
    k->m = m, k->o = o, k->w = w;
    k->nq = TSG_QPS * tsg_model_nstruts(m);
    k->nc = tsg_constraints_count(m, o->constraints);
    k->nr = w->mn.nactive;
    k->lmax = tsg_model_longest(m);
    k->act = malloc(k->nq * sizeof *k->act);
    k->mu = malloc((k->nr ? k->nr : 1) * sizeof *k->mu);
    k->force = malloc((k->nr ? k->nr : 1) * sizeof *k->force);
    k->H = malloc(k->nq * k->nq * sizeof *k->H);
    k->grad = malloc(k->nq * sizeof *k->grad);
    k->neg = malloc((k->nc ? k->nc : 1) * sizeof *k->neg);
    k->gv = malloc((k->nc ? k->nc : 1) * sizeof *k->gv);
    k->frows = malloc((k->nr ? k->nr : 1) * k->nq * sizeof *k->frows);
    k->eig = malloc(k->nq * sizeof *k->eig);
    k->in_set = calloc(k->nc + 2 * k->nq + 1, 1);
    if (!k->act || !k->mu || !k->force || !k->H || !k->grad || !k->neg || !k->gv || !k->frows ||
        !k->eig || !k->in_set)
        return 0;
    for (i = 0; i < k->nq; i++)
        if (w->active[i])
            k->act[k->na++] = i;
    k->N = k->na + k->nr;
    k->K = malloc(k->N * k->N * sizeof *k->K);
    k->F = malloc(k->N * sizeof *k->F);
    k->swap = malloc(k->N * sizeof *k->swap);
    k->blk = malloc(k->N);
    if (!k->K || !k->F || !k->swap || !k->blk)
        return 0;
    for (r = 0; r < k->nr; r++) {
        const size_t ref = w->mn.rowref[r];
        k->mu[r] = *row_multiplier(&w->mn, k->nc, k->nq, ref);
        k->in_set[ref] = 1;
    }
    return 1;
}

/* The symmetric KKT matrix [H, G^T; G, 0] (row-major, order na + nr) of the
   Hessian H (nq x nq) on the active coordinates and the active rows. */
static void kkt_matrix(kkt_ws *k)
{
    const size_t N = k->N, na = k->na, nq = k->nq;
    const double *rows = k->w->mn.rows;
    size_t i, j, r;
    for (i = 0; i < na; i++) {
        for (j = 0; j < na; j++)
            k->K[i * N + j] = k->H[k->act[i] * nq + k->act[j]];
        for (r = 0; r < k->nr; r++)
            k->K[i * N + na + r] = k->K[(na + r) * N + i] = rows[r * nq + k->act[i]];
    }
    for (r = 0; r < k->nr; r++)
        for (j = 0; j < k->nr; j++)
            k->K[(na + r) * N + na + j] = 0;
}

/* At the current state w->q: the Hessian of the Lagrangian into k->H, the
   active rows, and the KKT equations F = (grad Pi - sum mu_r grad g_r,
   g_r) with their largest terms *f1 (stationarity, residual units) and
   *f2 (constraints, lengths).  Returns 0 if the state is outside the
   model. */
static int kkt_equations(kkt_ws *k, double *f1, double *f2)
{
    const tsg_model *m = k->m;
    const tsg_options *o = k->o;
    solve_ws *w = k->w;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    const size_t nq = k->nq, nc = k->nc, na = k->na;
    size_t i, r;
    if (tsg_energy(m, w->lv, w->q, NULL, k->grad, k->H) != TSG_OK ||
        tsg_constraints(m, o->constraints, w->q, k->gv) != TSG_OK)
        return 0;
    memset(k->neg, 0, (nc ? nc : 1) * sizeof *k->neg);
    for (r = 0; r < k->nr; r++)
        if (w->mn.rowref[r] < nc)
            k->neg[w->mn.rowref[r]] = -k->mu[r];
    if (nc && tsg_constraints_hessian(m, o->constraints, w->q, k->neg, k->H) != TSG_OK)
        return 0;
    *f2 = 0;
    for (r = 0; r < k->nr; r++) {
        const size_t ref = w->mn.rowref[r];
        double *row = w->mn.rows + r * nq;
        if (ref < nc) {
            constraint_row(m, o->constraints, w->q, ref, row);
            k->F[na + r] = k->gv[ref];
        } else if (ref < nc + nq) {
            k->F[na + r] = w->q[ref - nc] - lo[ref - nc];
        } else {
            k->F[na + r] = hi[ref - nc - nq] - w->q[ref - nc - nq];
        }
        *f2 = fmax(*f2, fabs(k->F[na + r]));
        k->force[r] = row_force(row, w->active, nq, k->lmax);
    }
    *f1 = 0;
    for (i = 0; i < na; i++) {
        double v = k->grad[k->act[i]];
        for (r = 0; r < k->nr; r++)
            v -= k->mu[r] * w->mn.rows[r * nq + k->act[i]];
        k->F[i] = v;
        *f1 = fmax(*f1, fabs(v) * tsg_coord_scale(k->act[i], k->lmax));
    }
    return 1;
}

/* Newton on the KKT equations from the minimiser's state and multipliers,
   each full step the symmetric system [H - sum mu_r H_r, G^T; G, 0] (dx,
   -dmu) = -(F_x, F_g) by the LDL^T of src/linalg/dense.h, every correction
   at most POLISH_CONTRACTION times the one before (scaled: angles in rad,
   lengths in longest struts, a multiplier by the force it exerts over the
   residual scale).  Returns 1 when converged to ftol, 0 otherwise (why
   says why). */
static int kkt_newton(kkt_ws *k, char *why, size_t len)
{
    const tsg_options *o = k->o;
    solve_ws *w = k->w;
    const tsg_ldlt_piv piv = { k->swap, k->blk };
    double prev = 0, f2;
    size_t i, r;
    int it;
    for (it = 0;; it++) {
        double step = 0;
        int done;
        snprintf(why, len, "Newton left the model (a tie of zero length)");
        if (!kkt_equations(k, &k->f1, &f2))
            return 0;
        done = k->f1 <= o->ftol * k->scale && f2 <= o->ftol * k->lmax;
        if (!done && it == o->max_iter) {
            snprintf(why, len,
                     "Newton did not converge in %d iterations (stationarity %.3g of "
                     "the residual scale)",
                     o->max_iter, k->f1 / k->scale);
            return 0;
        }
        if (done)
            return 1;
        kkt_matrix(k);
        tsg_ldlt_factor(k->K, k->N, piv);
        for (i = 0; i < k->N; i++)
            k->F[i] = -k->F[i];
        snprintf(why, len, "the KKT matrix of the active set is singular");
        if (tsg_ldlt_solve(k->K, k->N, piv, k->F) != 0)
            return 0;
        for (i = 0; i < k->na; i++)
            step = fmax(step, fabs(k->F[i]) / tsg_coord_scale(k->act[i], k->lmax));
        for (r = 0; r < k->nr; r++)
            step = fmax(step, fabs(k->F[k->na + r]) * k->force[r] / k->scale);
        if (it > 0 && !(step <= POLISH_CONTRACTION * prev)) {
            snprintf(why, len, "its Newton corrections do not contract (%.3g after %.3g)", step,
                     prev);
            return 0;
        }
        prev = step;
        for (i = 0; i < k->na; i++)
            w->q[k->act[i]] += k->F[i];
        for (r = 0; r < k->nr; r++)
            k->mu[r] -= k->F[k->na + r]; /* the unknown is -dmu */
    }
}

/* The sign of each multiplier: one negative by less than the tolerance the
   residual leaves is a constraint active with no force (zero); more, and
   the constraint pulls: it should not be in the set.  Returns 0 then. */
static int kkt_signs(kkt_ws *k, char *why, size_t len)
{
    char name[64];
    size_t r;
    for (r = 0; r < k->nr; r++) {
        if (k->mu[r] >= 0)
            continue;
        if (-k->mu[r] * k->force[r] <= k->o->ftol * k->scale - k->f1) {
            k->mu[r] = 0;
            continue;
        }
        row_name(k->m, k->o->constraints, k->w->mn.rowref[r], name, sizeof name);
        snprintf(why, len,
                 "the multiplier of %s comes out negative (%.3g): the active set is "
                 "wrong",
                 name, k->mu[r]);
        return 0;
    }
    return 1;
}

/* Every constraint and bound outside the set still holds, to active_tol of
   the longest strut.  Returns 0 if one does not (or the state is outside
   the model). */
static int kkt_feasible(kkt_ws *k, char *why, size_t len)
{
    const tsg_model *m = k->m;
    const solve_ws *w = k->w;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    const size_t nc = k->nc, nq = k->nq;
    char name[64];
    size_t i;
    if (nc && tsg_constraints(m, k->o->constraints, w->q, k->gv) != TSG_OK)
        return 0;
    for (i = 0; i < nc + 2 * nq; i++) {
        double g;
        if (k->in_set[i])
            continue;
        if (i < nc) {
            g = k->gv[i];
        } else {
            const size_t c = (i - nc) % nq;
            if (!w->active[c])
                continue;
            g = (i < nc + nq ? w->q[c] - lo[c] : hi[c] - w->q[c]) / tsg_coord_scale(c, k->lmax) *
                k->lmax;
        }
        if (g < -k->o->active_tol * k->lmax) {
            row_name(m, k->o->constraints, i, name, sizeof name);
            snprintf(why, len, "it breaks %s (by %.3g): the active set misses it", name, -g);
            return 0;
        }
    }
    return 1;
}

/* The second-order test, on the constraints that carry a force (a
   constraint active with none, like a top resting on the floor with no
   load on it, does not keep the structure from moving off it): the
   stability class of a constrained state (tsg_stability_constrained, in
   the metric of the motions, zero by tsg_stab_zero), so that the polish
   and the class the state gets agree; a singular state is not refused
   here.  Returns 1 for a minimum; -1 for a saddle, whose direction of
   negative curvature it records (w->mn.stalled, qsaddle, dsaddle,
   saddle_mu: tsg_solve_leave_saddle); 0 if it cannot be computed. */
static int kkt_second_order(kkt_ws *k, unsigned rigid, char *why, size_t len)
{
    const tsg_model *m = k->m;
    const tsg_options *o = k->o;
    solve_ws *w = k->w;
    tsg_stab_ws *sw = w->stab.sws ? w->stab.sws : w->stab.kws;
    tsg_stab_class cls;
    size_t ns = 0, neig, index, r;
    if (!sw)
        sw = w->stab.kws = tsg_stab_ws_alloc(m);
    snprintf(why, len, "out of memory");
    if (!sw)
        return 0;
    memset(k->gv, 0, (k->nc ? k->nc : 1) * sizeof *k->gv); /* the multipliers, by constraint */
    for (r = 0; r < k->nr; r++) {
        if (w->mn.rowref[r] < k->nc)
            k->gv[w->mn.rowref[r]] = k->mu[r];
        if (carries_force(k->mu[r], k->force[r], o->kkt_tol * k->scale))
            memcpy(k->frows + ns++ * k->nq, w->mn.rows + r * k->nq, k->nq * sizeof *k->frows);
    }
    snprintf(why, len, "the stability of the KKT point could not be computed");
    if (tsg_stability_constrained(m, w->lv, w->q, rigid, o->constraints, k->gv, k->frows, ns,
                                  o->eig_tol, sw, k->eig, &neig, &cls, &index) != TSG_OK)
        return 0;
    if (index == 0)
        return 1;
    snprintf(why, len,
             "the KKT point it reaches is not a minimum (the Hessian of the "
             "Lagrangian has %zu negative curvature%s along the constraints that carry "
             "a force)",
             index, index == 1 ? "" : "s");
    /* the saddle and the direction that leaves it (tsg_solve_leave_saddle) */
    w->mn.stalled = tsg_stability_descent(m, w->lv, w->q, rigid, o->constraints, k->gv, k->frows,
                                          ns, sw, w->mn.dsaddle, &w->mn.saddle_curv) == TSG_OK &&
                    w->mn.saddle_curv < 0;
    if (w->mn.stalled) {
        memcpy(w->mn.qsaddle, w->q, k->nq * sizeof *w->q);
        memcpy(w->mn.saddle_mu, k->mu, k->nr * sizeof *k->mu);
    }
    return -1;
}

/* Newton on the KKT system of the active set, from the minimiser's state
   and multipliers: the constrained polish.  Unknowns: the active coordinates
   x and one multiplier per active row r (w->mn.rows, w->mn.rowref);
   equations grad Pi - sum mu_r grad g_r = 0 and g_r = 0 (kkt_newton).  Kept
   only if Newton converges; every multiplier is >= 0 (kkt_signs); every
   other constraint and bound holds to active_tol (kkt_feasible); and the
   point is a constrained minimum to second order (kkt_second_order): the
   Hessian of the Lagrangian on the tangent space of the rows that carry a
   force, the rigid motions of `rigid` projected out, has no negative
   eigenvalue -- the stability class the state gets.  Then it is the
   minimum the minimiser was heading for, with the right active set, and the
   multipliers are written back.  Returns 1 if kept, -1 if the KKT point it
   reaches is not a minimum (the minimiser stalled next to a saddle), 0 if
   not kept otherwise; why (len bytes) then says why. */
static int kkt_polish(const tsg_model *m, const tsg_options *o, solve_ws *w, unsigned rigid,
                      char *why, size_t len)
{
    kkt_ws k;
    size_t r;
    int kept = 0, saved = 0;
    snprintf(why, len, "out of memory");
    if (!kkt_alloc(&k, m, o, w))
        goto out;
    memcpy(w->mn.qsave, w->q, k.nq * sizeof *w->q);
    saved = 1;
    snprintf(why, len, "the state is outside the model");
    if (tsg_residual(m, w->lv, w->q, w->f, &k.scale) != TSG_OK)
        goto out;
    if (!kkt_newton(&k, why, len) || !kkt_signs(&k, why, len) || !kkt_feasible(&k, why, len))
        goto out;
    kept = kkt_second_order(&k, rigid, why, len);
    if (kept != 1)
        goto out;
    for (r = 0; r < k.nr; r++)
        *row_multiplier(&w->mn, k.nc, k.nq, w->mn.rowref[r]) = k.mu[r];
    /* the rows stay those of the polished state, for the stability */
    why[0] = '\0';
out:
    if (kept != 1 && saved) {
        /* back to the minimiser's state, and its rows */
        memcpy(w->q, w->mn.qsave, k.nq * sizeof *w->q);
        for (r = 0; r < k.nr; r++)
            if (w->mn.rowref[r] < k.nc)
                constraint_row(m, o->constraints, w->q, w->mn.rowref[r], w->mn.rows + r * k.nq);
    }
    kkt_free(&k);
    return kept;
}

/* ---------------------------------------------------- after a minimiser */

/* No constraint binds: the minimum is an equilibrium of the residuals, and
   Newton brings it to round-off; kept only if it stays within
   polish_radius.  The multipliers are zero after it. */
static void newton_polish(const tsg_model *m, const tsg_options *o, solve_ws *w, tsg_status *bst,
                          tsg_backend_info *info)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const size_t nc = tsg_constraints_count(m, o->constraints);
    tsg_backend_info pinfo;
    double moved = 0, lmax = tsg_model_longest(m);
    size_t i;
    memcpy(w->mn.qsave, w->q, nq * sizeof *w->q);
    memset(&pinfo, 0, sizeof pinfo);
    if (w->nb->solve(m, w->lv, w->active, o, w->pws, w->q, &pinfo) == TSG_OK) {
        for (i = 0; i < nq; i++)
            moved = fmax(moved, fabs(w->q[i] - w->mn.qsave[i]) / tsg_coord_scale(i, lmax));
        if (moved <= o->polish_radius) {
            w->mn.polished = 1;
            info->iterations += pinfo.iterations;
            *bst = TSG_OK;
        } else {
            add_reason(info,
                       "the Newton polish was not kept: it moved %.3g, more than "
                       "polish_radius %.3g",
                       moved, o->polish_radius);
        }
    } else {
        add_reason(info, "the Newton polish was not kept: %s",
                   pinfo.reason[0] ? pinfo.reason : "Newton did not converge");
    }
    if (!w->mn.polished)
        memcpy(w->q, w->mn.qsave, nq * sizeof *w->q);
    memset(w->mn.mult, 0, (nc ? nc : 1) * sizeof *w->mn.mult);
    memset(w->mn.lower, 0, nq * sizeof *w->mn.lower);
    memset(w->mn.upper, 0, nq * sizeof *w->mn.upper);
}

void tsg_solve_minimiser_result(const tsg_model *m, const tsg_options *o, solve_ws *w,
                                unsigned rigid, tsg_status *bst, tsg_backend_info *info)
{
    w->mn.polished = 0;
    find_active(m, o, w);
    /* on a pole no second-order test in the joint angles means anything:
       the minimiser's own state, said to be no minimum */
    constraint_forces(m, o, w);
    if (pole_check(m, o, w, bst, info))
        return;
    if (w->mn.nactive > 0 && o->polish) {
        char why[256], first[64];
        const int kept = kkt_polish(m, o, w, rigid, why, sizeof why);
        if (kept == 1) {
            w->mn.polished = 1;
            *bst = TSG_OK;
        } else {
            row_name(m, o->constraints, w->mn.rowref[0], first, sizeof first);
            add_reason(info, "the KKT polish on the active set (%s%s) was not kept: %s", first,
                       w->mn.nactive > 1 ? " and others" : "", why);
            /* a minimiser's state next to a KKT point that is no minimum
               has not converged to a minimum (docs/solver.md) */
            if (kept < 0)
                *bst = TSG_ENOCONV;
        }
    }
    if (w->mn.nactive == 0 && o->polish && !w->pws)
        w->pws = w->nb->alloc(m);
    if (w->mn.nactive == 0 && o->polish && w->pws)
        newton_polish(m, o, w, bst, info);
    constraint_forces(m, o, w);
}

/* ----------------------------------------------------- off a saddle */

/* The Lagrangian Pi - sum mu_r g_r at q under w->lv, over the active rows
   of w->mn.rowref with the multipliers mu (constraint rows g_k, bound rows
   q_i - lo_i or hi_i - q_i).  Returns 0 if q is outside the model. */
static int lagrangian(const tsg_model *m, const tsg_options *o, solve_ws *w, const double *q,
                      const double *mu, double *value)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const size_t nc = tsg_constraints_count(m, o->constraints);
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    double pi;
    size_t r;
    if (tsg_energy(m, w->lv, q, &pi, NULL, NULL) != TSG_OK ||
        (nc && tsg_constraints(m, o->constraints, q, w->mn.g) != TSG_OK))
        return 0;
    for (r = 0; r < w->mn.nactive; r++) {
        const size_t ref = w->mn.rowref[r];
        pi -= mu[r] * (ref < nc        ? w->mn.g[ref]
                       : ref < nc + nq ? q[ref - nc] - lo[ref - nc]
                                       : hi[ref - nc - nq] - q[ref - nc - nq]);
    }
    *value = pi;
    return isfinite(pi);
}

/* A trial of the negative-curvature search: qsaddle + sign t dsaddle into
   w->mn.qsave, accepted where the bounds hold and the Lagrangian has
   fallen by ls_armijo times the second-order prediction. */
typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    solve_ws *w;
    double sign, l0, l; /* the direction's sign; the Lagrangian at the saddle, at the trial */
} saddle_trial;

static int saddle_try(void *user, double t)
{
    saddle_trial *c = user;
    solve_ws *w = c->w;
    const double *lo = tsg_model_lower(c->m), *hi = tsg_model_upper(c->m);
    const size_t nq = TSG_QPS * tsg_model_nstruts(c->m);
    size_t i;
    int ok = 1;
    for (i = 0; i < nq; i++) {
        w->mn.qsave[i] = w->mn.qsaddle[i] + c->sign * t * w->mn.dsaddle[i];
        ok &= w->mn.qsave[i] >= lo[i] && w->mn.qsave[i] <= hi[i];
    }
    return ok && lagrangian(c->m, c->o, w, w->mn.qsave, w->mn.saddle_mu, &c->l) &&
           c->l <= c->l0 + c->o->ls_armijo * 0.5 * w->mn.saddle_curv * t * t;
}

/* A start off the saddle a minimiser stalled next to (w->mn.stalled: the
   KKT point w->mn.qsaddle with the multipliers w->mn.saddle_mu, its
   direction of negative curvature w->mn.dsaddle of curvature
   w->mn.saddle_curv < 0, from tsg_stability_descent), into w->q: qsaddle +
   t dsaddle, for the sign and the longest t from Newton's step limits
   (max_length_step, max_angle_step) down by ls_shrink to ls_min of them
   (src/solvers/line_search.h) at which the Lagrangian has fallen by at
   least ls_armijo times the second-order prediction -1/2 curv t^2 (the
   negative-curvature search of More and Sorensen, Math. Programming 16,
   1979) and the bounds hold; of the two signs, the lower.  The constraints
   may be broken there: the minimiser restores them (all four take an
   infeasible start).  Returns 0 if no such t exists (w->q is then
   unchanged). */
int tsg_solve_leave_saddle(const tsg_model *m, const tsg_options *o, solve_ws *w)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    const double lmax = tsg_model_longest(m);
    saddle_trial tr = { m, o, w, 1, 0, 0 };
    double t0 = HUGE_VAL, best = HUGE_VAL;
    int sign, found = 0;
    size_t i;
    if (!lagrangian(m, o, w, w->mn.qsaddle, w->mn.saddle_mu, &tr.l0))
        return 0;
    for (i = 0; i < nq; i++)
        if (w->mn.dsaddle[i] != 0)
            t0 = fmin(t0, tsg_step_cap(o, i, lmax) / fabs(w->mn.dsaddle[i]));
    if (!isfinite(t0))
        return 0;
    for (sign = 1; sign >= -1; sign -= 2) {
        tr.sign = sign;
        if (tsg_line_search(t0, o->ls_shrink, o->ls_min * t0, saddle_try, &tr, NULL) == 1 &&
            tr.l < best) {
            best = tr.l;
            memcpy(w->q, w->mn.qsave, nq * sizeof *w->q);
            found = 1;
        }
    }
    return found;
}
