/* SPDX-License-Identifier: MIT */
/* The continuation's workspace (path_impl.h) and its numerics: the gauge
   of the rigid motions, the energy and its derivatives in the load factor,
   the bordered corrector and the tangent, the re-solve after the turning
   loads turn, and the spectrum of the Hessian with the rigid motions
   projected out (src/analysis/path.c is the driver). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/driver.h"
#include "analysis/path_impl.h"
#include "core/model_impl.h"
#include "core/status_impl.h"
#include "core/problem_impl.h"
#include "linalg/dense.h"
#include "solvers/backend.h"
#include "tsg_contact.h"
#include "tsg_energy.h"
#include "tsg_follower.h"
#include "tsg_path.h"
#include "tsg_verify.h"

void tsg_path_pw_free(pw *w)
{
    free(w->vars.act);
    free(w->vars.sc);
    free(w->vars.fr);
    free(w->rig.T);
    free(w->load.lv1);
    free(w->load.lv);
    free(w->load.zero);
    free(w->corr.g);
    free(w->corr.g0);
    free(w->corr.g1);
    free(w->corr.H);
    free(w->corr.J);
    free(w->corr.rhs);
    free(w->corr.dy);
    free(w->corr.perm);
    free(w->spec.Ha);
    free(w->spec.evec);
    free(w->spec.eval);
    free(w->vars.scf);
    free(w->spec.Hs);
    free(w->spec.Li);
    free(w->vars.b0);
    free(w->vars.b1);
    free(w->spec.Zq);
    free(w->spec.Mz);
    free(w->spec.vec);
    free(w->rig.Tq);
    free(w->rig.Rq);
    free(w->rig.qrtau);
    tsg_eigen_ws_free(w->spec.ew);
    free(w->corr.qs);
    free(w->corr.qt);
    free(w->corr.qt2);
    free(w->tan.tau);
    free(w->tan.tau1);
    free(w->tan.taus);
    free(w->ev.tl);
    free(w->corr.qs2);
    free(w->ev.shp);
    free(w->ev.qlo);
    free(w->ev.tlo);
    free(w->ev.tau1s);
    free(w->ev.pe);
    free(w->ev.pa);
    free(w->ev.cv);
    free(w->ev.cand);
    free(w->ev.qnew);
    free(w->load.qref);
    free(w->tan.tturn);
    free(w->load.K);
    free(w->corr.perma);
    tsg_path_sparse_free(w);
}

/* The workspace of a path on model m whose rigid motions `rigid` are fixed
   by ng held coordinates (the moved coordinates are the free ones less
   those; tsg_path_gauge_set() says which). */
int tsg_path_pw_alloc(pw *w, const tsg_model *m, unsigned rigid, size_t ng, int sparse)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n, nf = tsg_model_nfree(m), na = nf - ng;
    /* the dense matrices' orders: 1 (unused) with sparse matrices */
    const size_t dq = sparse ? 1 : nq, df = sparse ? 1 : nf, da = sparse ? 1 : na;
    size_t i;
    memset(&w->sp, 0, sizeof w->sp);
    w->m = m, w->n = n, w->nq = nq, w->na = na, w->nf = nf;
    w->rig.rigid = rigid, w->rig.ng = ng;
    w->vars.act = malloc((na ? na : 1) * sizeof *w->vars.act);
    w->vars.sc = malloc((na ? na : 1) * sizeof *w->vars.sc);
    w->vars.fr = malloc((nf ? nf : 1) * sizeof *w->vars.fr);
    w->rig.T = calloc(3 * nq, sizeof *w->rig.T);
    w->load.lv1 = calloc(TSG_LV * n, sizeof *w->load.lv1);
    w->load.lv = calloc(TSG_LV * n, sizeof *w->load.lv);
    w->load.zero = calloc(TSG_LV * n, sizeof *w->load.zero);
    w->corr.g = calloc(nq, sizeof *w->corr.g);
    w->corr.g0 = calloc(nq, sizeof *w->corr.g0);
    w->corr.g1 = calloc(nq, sizeof *w->corr.g1);
    w->corr.H = calloc(dq * dq, sizeof *w->corr.H);
    w->corr.J = calloc((da + 1) * (da + 1), sizeof *w->corr.J);
    w->corr.rhs = calloc(na + 1, sizeof *w->corr.rhs);
    w->corr.dy = calloc(na + 1, sizeof *w->corr.dy);
    w->corr.perm = calloc(na + 1, sizeof *w->corr.perm);
    w->spec.Ha = calloc(na ? da * da : 1, sizeof *w->spec.Ha);
    w->vars.scf = calloc(nf ? nf : 1, sizeof *w->vars.scf);
    w->spec.Hs = calloc(nf ? df * df : 1, sizeof *w->spec.Hs);
    w->spec.Li = calloc(nf ? df * df : 1, sizeof *w->spec.Li);
    w->vars.b0 = calloc(nf ? nf : 1, sizeof *w->vars.b0);
    w->vars.b1 = calloc(nf ? nf : 1, sizeof *w->vars.b1);
    w->spec.Zq = calloc(nf ? df * df : 1, sizeof *w->spec.Zq);
    w->spec.Mz = calloc(nf && na ? df * da : 1, sizeof *w->spec.Mz);
    w->spec.vec = calloc(nf && na ? df * da : 1, sizeof *w->spec.vec);
    w->rig.Tq = calloc(3 * (nf ? nf : 1), sizeof *w->rig.Tq);
    w->rig.Rq = calloc(3 * (nf ? nf : 1), sizeof *w->rig.Rq);
    w->rig.qrtau = ng ? calloc(ng, sizeof *w->rig.qrtau) : NULL;
    w->spec.evec = calloc(na ? da * da : 1, sizeof *w->spec.evec);
    w->spec.eval = calloc(na ? na : 1, sizeof *w->spec.eval);
    w->spec.ew = tsg_eigen_ws_alloc(na ? da : 1);
    w->corr.qs = calloc(nq, sizeof *w->corr.qs);
    w->corr.qt = calloc(nq, sizeof *w->corr.qt);
    w->corr.qt2 = calloc(nq, sizeof *w->corr.qt2);
    w->tan.tau = calloc(na + 1, sizeof *w->tan.tau);
    w->tan.tau1 = calloc(na + 1, sizeof *w->tan.tau1);
    w->tan.taus = calloc(na + 1, sizeof *w->tan.taus);
    w->ev.tl = calloc(2 * (tsg_model_nties(m) + 1), sizeof *w->ev.tl);
    w->corr.qs2 = calloc(nq, sizeof *w->corr.qs2);
    w->ev.shp = calloc(12 * n, sizeof *w->ev.shp);
    w->ev.qlo = calloc(nq, sizeof *w->ev.qlo);
    w->ev.tlo = calloc(na + 1, sizeof *w->ev.tlo);
    w->ev.tau1s = calloc(na + 1, sizeof *w->ev.tau1s);
    w->ev.pe = calloc(3 * n, sizeof *w->ev.pe);
    w->ev.pa = calloc(3 * n, sizeof *w->ev.pa);
    {
        /* ties, tops, strut pairs, tie-strut pairs and one eigenvalue (no
           contact events with sparse matrices: docs/path.md) */
        size_t nt = tsg_model_nties(m), npair = sparse ? 0 : n * n + nt * n;
        w->ev.cand = calloc(nt + n + npair + 1, sizeof *w->ev.cand);
        w->ev.cv = calloc(npair ? 3 * npair : 1, sizeof *w->ev.cv);
    }
    w->ev.qnew = calloc(nq, sizeof *w->ev.qnew);
    w->load.qref = calloc(nq, sizeof *w->load.qref);
    w->tan.tturn = calloc(na + 1, sizeof *w->tan.tturn);
    w->load.follower = tsg_model_nfollower(m) > 0;
    w->load.K = calloc(w->load.follower ? nq * nq : 1, sizeof *w->load.K);
    w->corr.perma = calloc(na ? na : 1, sizeof *w->corr.perma);
    if (!w->ev.cv || !w->load.qref || !w->tan.tturn || !w->load.K || !w->corr.perma ||
        !w->ev.cand || !w->ev.qnew || !w->ev.pe || !w->ev.pa || !w->ev.tl || !w->corr.qs2 ||
        !w->ev.shp || !w->ev.qlo || !w->ev.tlo || !w->ev.tau1s || !w->vars.act || !w->vars.sc ||
        !w->load.lv1 || !w->load.lv || !w->load.zero || !w->corr.g || !w->corr.g0 || !w->corr.g1 ||
        !w->corr.H || !w->corr.J || !w->corr.rhs || !w->corr.dy || !w->corr.perm || !w->spec.Ha ||
        !w->spec.evec || !w->spec.eval || !w->spec.ew || !w->corr.qs || !w->corr.qt ||
        !w->corr.qt2 || !w->tan.tau || !w->tan.tau1 || !w->tan.taus || !w->vars.fr || !w->rig.T ||
        !w->vars.scf || !w->spec.Hs || !w->spec.Li || !w->vars.b0 || !w->vars.b1 || !w->spec.Zq ||
        !w->spec.Mz || !w->spec.vec || !w->rig.Tq || !w->rig.Rq || (ng && !w->rig.qrtau))
        return 0;
    if (sparse && !tsg_path_sparse_alloc(w))
        return 0;
    w->lmax = tsg_model_longest(m);
    tsg_model_active(m, NULL, 0, NULL, w->vars.fr);
    for (i = 0; i < nf; i++)
        w->vars.scf[i] = (w->vars.fr[i] % TSG_QPS) >= TSG_Q_EPS ? 1.0 : w->lmax;
    for (i = 0; i < nf; i++) {
        size_t a = i, b = i;
        while (a > 0 && w->vars.fr[a - 1] / TSG_QPS == w->vars.fr[i] / TSG_QPS)
            a--;
        while (b < nf && w->vars.fr[b] / TSG_QPS == w->vars.fr[i] / TSG_QPS)
            b++;
        w->vars.b0[i] = a, w->vars.b1[i] = b;
    }
    return 1;
}

/* Holds the coordinates gauge[0..ng) (as tsg_rigid_gauge gives them, ng as
   at tsg_path_pw_alloc) and moves the other free ones. */
void tsg_path_gauge_set(pw *w, const size_t *gauge)
{
    size_t i, g, na = 0;
    for (g = 0; g < w->rig.ng; g++)
        w->rig.gauge[g] = gauge[g];
    for (i = 0; i < w->nf; i++) {
        size_t c = w->vars.fr[i];
        int held = 0;
        for (g = 0; g < w->rig.ng; g++)
            held |= gauge[g] == c;
        if (held)
            continue;
        w->vars.act[na] = c;
        w->vars.sc[na++] = (c % TSG_QPS) >= TSG_Q_EPS ? 1.0 : w->lmax;
    }
    tsg_path_sparse_gauge(w);
}

/* The largest residual (tsg_residual, written from the tie forces: the
   verification's) over every free coordinate, the gauge's included, at q
   under w->load.lv into *fmax, its yardstick into *scale.  Returns the status. */
tsg_status tsg_path_free_residual(pw *w, const double *q, double *fmx, double *scale)
{
    double *f = w->corr.qt2;
    size_t i;
    tsg_status st = tsg_residual(w->m, w->load.lv, q, f, scale);
    *fmx = 0;
    for (i = 0; st == TSG_OK && i < w->nf; i++)
        *fmx = fmax(*fmx, fabs(f[w->vars.fr[i]]));
    if (st == TSG_OK && !isfinite(*fmx))
        st = TSG_EDOMAIN;
    return st;
}

/* Chooses the gauge again at q if the held coordinates fix the rigid
   motions worse than gauge_tol of the best choice there
   (tsg_rigid_gauge_quality): along a path the bases move, and a held set
   can stop fixing the rotation (two held bases come to share a coordinate),
   whereupon the moved coordinates' equilibrium no longer implies the held
   ones'.  The tangent tau (na + 1, physical units; NULL: none) is carried
   over to the new moved coordinates: the rigid motion that zeroes its new
   held components is added (T c with T_G' c = -t_G'), and it is scaled to
   unit length again.  Returns 1 if the gauge was changed, 0 if kept, -1 if
   no gauge fixes the motions at q. */
int tsg_path_gauge_check(pw *w, const double *q, double *tau)
{
    size_t best[3], k = w->rig.ng, i, g, c;
    double t[3], A[9], x[3], nrm;
    double *full = w->corr.qt;
    if (k == 0 || tsg_rigid_gauge_quality(w->m, q, w->rig.rigid, w->rig.gauge, k, w->rig.T) >=
                      w->o->gauge_tol)
        return 0;
    if (tsg_rigid_gauge(w->m, q, w->rig.rigid, w->rig.T, best) != k)
        return -1;
    if (tau) {
        memset(full, 0, w->nq * sizeof *full);
        for (i = 0; i < w->na; i++)
            full[w->vars.act[i]] = tau[i];
        tsg_rigid_tangents(w->m, q, w->rig.rigid, w->rig.T);
        for (g = 0; g < k; g++) {
            t[g] = -full[best[g]];
            for (c = 0; c < k; c++)
                A[g * k + c] = w->rig.T[best[g] * k + c];
        }
        /* k <= 3: Gaussian elimination with partial pivoting */
        for (c = 0; c < k; c++) {
            size_t piv = c, r;
            for (r = c + 1; r < k; r++)
                if (fabs(A[r * k + c]) > fabs(A[piv * k + c]))
                    piv = r;
            if (!(fabs(A[piv * k + c]) > 0))
                return -1;
            for (r = 0; r < k; r++) {
                double tmp = A[c * k + r];
                A[c * k + r] = A[piv * k + r], A[piv * k + r] = tmp;
            }
            nrm = t[c], t[c] = t[piv], t[piv] = nrm;
            for (r = c + 1; r < k; r++) {
                double f = A[r * k + c] / A[c * k + c];
                size_t cc;
                for (cc = c; cc < k; cc++)
                    A[r * k + cc] -= f * A[c * k + cc];
                t[r] -= f * t[c];
            }
        }
        for (c = k; c-- > 0;) {
            size_t cc;
            x[c] = t[c];
            for (cc = c + 1; cc < k; cc++)
                x[c] -= A[c * k + cc] * x[cc];
            x[c] /= A[c * k + c];
        }
        for (i = 0; i < w->nq; i++)
            for (c = 0; c < k; c++)
                full[i] += w->rig.T[i * k + c] * x[c];
        tsg_path_gauge_set(w, best);
        for (i = 0; i < w->na; i++)
            tau[i] = full[w->vars.act[i]];
        nrm = tsg_path_scaled_norm(w, tau);
        if (!(nrm > 0) || !isfinite(nrm))
            return -1;
        for (i = 0; i <= w->na; i++)
            tau[i] /= nrm;
        return 1;
    }
    tsg_path_gauge_set(w, best);
    return 1;
}

/* lv = lambda * lv1; the gradient g (and Hessian H if wanted) of Pi there,
   and dg/dlambda = grad(q, lv1) - grad(q, 0) into g1 (Pi is linear in the
   load).  With follower loads lv1 is that of the current q (its directions
   from q; tsg_follower.h), g = -f is minus the residuals and H their
   Jacobian's negative, dV/dq's Hessian at the frozen load minus the load
   stiffness: not symmetric (the bordered systems are solved by LU either
   way).  Returns the status of the energy. */
tsg_status tsg_path_evaluate(pw *w, const double *q, double lambda, int hess)
{
    size_t k;
    tsg_status st = TSG_OK;
    if (w->load.follower)
        st = tsg_follower_load_vector(w->m, 1.0, w->load.qref, q, w->load.lv1);
    if (st != TSG_OK)
        return st;
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    if (hess && w->sp.on) /* the sparse Hessian, scaled (path_sparse.c) */
        st = tsg_path_sparse_hessian(w, q);
    else
        st = tsg_energy(w->m, w->load.lv, q, NULL, w->corr.g, hess ? w->corr.H : NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->load.lv1, q, NULL, w->corr.g1, NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->load.zero, q, NULL, w->corr.g0, NULL);
    if (st == TSG_OK)
        for (k = 0; k < w->nq; k++)
            w->corr.g1[k] -= w->corr.g0[k];
    if (st == TSG_OK && hess && w->load.follower) {
        memset(w->load.K, 0, w->nq * w->nq * sizeof *w->load.K);
        st = tsg_follower_load_stiffness(w->m, lambda, q, w->load.K);
        for (k = 0; st == TSG_OK && k < w->nq * w->nq; k++)
            w->corr.H[k] -= w->load.K[k];
    }
    return st;
}

/* For a path with follower loads: the sign of the determinant of the
   tangent stiffness dg/dq = -df/dq on the moved coordinates (LU; for a
   conservative load it is det H), 0 if it is singular or cannot be
   evaluated. */
int tsg_path_jacobian_det_sign(pw *w, const double *q, double lambda)
{
    const size_t na = w->na;
    size_t i, j;
    int sg = 0, neg = 0;
    if (na == 0 || tsg_path_evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    for (i = 0; i < na; i++)
        for (j = 0; j < na; j++)
            w->spec.Ha[i * na + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
    if (tsg_lu_factor(w->spec.Ha, na, w->corr.perma, &sg) != 0)
        return 0;
    for (i = 0; i < na; i++) {
        if (!(fabs(w->spec.Ha[i * na + i]) > 0))
            return 0;
        neg += w->spec.Ha[i * na + i] < 0;
    }
    return sg * (neg % 2 ? -1 : 1);
}

/* For a path with follower loads: det of the tangent stiffness on the moved
   coordinates over the product of the norms of its rows (|.| <= 1 by
   Hadamard's inequality), continuous in q; NaN if it cannot be evaluated. */
double tsg_path_jacobian_det_scaled(pw *w, const double *q, double lambda)
{
    const size_t na = w->na;
    size_t i, j;
    int sg = 0;
    double d = 1;
    if (na == 0 || tsg_path_evaluate(w, q, lambda, 1) != TSG_OK)
        return NAN;
    for (i = 0; i < na; i++) {
        double rn = 0;
        for (j = 0; j < na; j++) {
            double h = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
            w->spec.Ha[i * na + j] = h;
            rn += h * h;
        }
        if (!(rn > 0))
            return 0;
        for (j = 0; j < na; j++)
            w->spec.Ha[i * na + j] /= sqrt(rn);
    }
    if (tsg_lu_factor(w->spec.Ha, na, w->corr.perma, &sg) != 0)
        return NAN;
    for (i = 0; i < na; i++)
        d *= w->spec.Ha[i * na + i];
    return sg * d;
}

/* Solves the bordered system [H_aa g_l; row] d = rhs (na + 1). */
static int bordered_solve(pw *w, const double *row)
{
    const size_t na = w->na, N = na + 1;
    size_t i, j;
    int sg;
    if (w->sp.on)
        return tsg_path_sparse_bordered(w, row, w->corr.rhs, w->corr.dy);
    for (i = 0; i < na; i++) {
        for (j = 0; j < na; j++)
            w->corr.J[i * N + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
        w->corr.J[i * N + na] = w->corr.g1[w->vars.act[i]];
    }
    for (j = 0; j < N; j++)
        w->corr.J[na * N + j] = row[j];
    if (tsg_lu_factor(w->corr.J, N, w->corr.perm, &sg) != 0)
        return 0;
    for (i = 0; i < N; i++)
        if (!(fabs(w->corr.J[i * N + i]) > 0))
            return 0;
    return tsg_lu_solve(w->corr.J, N, w->corr.perm, w->corr.rhs, w->corr.dy) == 0;
}

/* Scaled norm of a vector of na + 1 unknowns given in physical units; if
   the sum of squares overflows (a load of 1e200 has a tangent of that size
   at the start), summed again relative to the largest entry. */
double tsg_path_scaled_norm(const pw *w, const double *v)
{
    double s = v[w->na] * v[w->na], big;
    size_t i;
    for (i = 0; i < w->na; i++)
        s += (v[i] / w->vars.sc[i]) * (v[i] / w->vars.sc[i]);
    if (!isinf(s))
        return sqrt(s);
    big = fabs(v[w->na]);
    for (i = 0; i < w->na; i++)
        big = fmax(big, fabs(v[i] / w->vars.sc[i]));
    if (!isfinite(big))
        return big;
    s = (v[w->na] / big) * (v[w->na] / big);
    for (i = 0; i < w->na; i++)
        s += (v[i] / w->vars.sc[i] / big) * (v[i] / w->vars.sc[i] / big);
    return big * sqrt(s);
}

/* The unit tangent at (q, lambda) in physical units (tau, na + 1), oriented
   along prev (also physical; NULL: increasing lambda). */
int tsg_path_tangent(pw *w, const double *q, double lambda, const double *prev, double *tau)
{
    size_t i;
    double nrm, *row = w->tan.taus;
    if (tsg_path_evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    for (i = 0; i < w->na; i++)
        row[i] = prev ? prev[i] / (w->vars.sc[i] * w->vars.sc[i]) : 0;
    row[w->na] = prev ? prev[w->na] : 1;
    memset(w->corr.rhs, 0, w->na * sizeof *w->corr.rhs);
    w->corr.rhs[w->na] = 1;
    if (!bordered_solve(w, row))
        return 0;
    nrm = tsg_path_scaled_norm(w, w->corr.dy);
    if (!(nrm > 0) || !isfinite(nrm))
        return 0;
    for (i = 0; i <= w->na; i++)
        tau[i] = w->corr.dy[i] / nrm;
    return 1;
}

/* Newton on [g(q, lambda) = 0; c = 0] from (q, *lambda): c is the arclength
   condition tau . W (y - y_pred) with y_pred = (qp, lp) when tau is not
   NULL, or lambda = lp.  Returns the iterations, or -1 if it failed. */
int tsg_path_correct_n(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                       double lp, int max_it)
{
    const tsg_options *o = w->o;
    size_t i;
    int it;
    double scale = 0;
    for (it = 0; it <= max_it; it++) {
        double gmax = 0, c, *row = w->tan.taus;
        if (tsg_path_evaluate(w, q, *lambda, 1) != TSG_OK)
            return -1;
        for (i = 0; i < w->na; i++) /* in tsg_residual's units */
            gmax = fmax(gmax, fabs(w->corr.g[w->vars.act[i]]) * w->vars.sc[i]);
        if (tau) {
            c = tau[w->na] * (*lambda - lp);
            for (i = 0; i < w->na; i++)
                c += tau[i] * (q[w->vars.act[i]] - qp[w->vars.act[i]]) /
                     (w->vars.sc[i] * w->vars.sc[i]);
        } else {
            c = *lambda - lp;
        }
        if (it == 0 || gmax <= o->ftol * scale) {
            /* the yardstick of the tolerance, as in tsg_solve, and the
               verification: the residual on every free coordinate, the
               gauge's included (converged moved coordinates imply the held
               ones' only as far as the gauge fixes the rigid motions) */
            double fmx;
            if (tsg_path_free_residual(w, q, &fmx, &scale) != TSG_OK)
                return -1;
            if (fmx <= o->ftol * scale && fabs(c) <= o->ftol)
                return it;
        }
        if (it == max_it)
            break;
        for (i = 0; i < w->na; i++) {
            row[i] = tau ? tau[i] / (w->vars.sc[i] * w->vars.sc[i]) : 0;
            w->corr.rhs[i] = -w->corr.g[w->vars.act[i]];
        }
        row[w->na] = tau ? tau[w->na] : 1;
        w->corr.rhs[w->na] = -c;
        if (!bordered_solve(w, row))
            return -1;
        for (i = 0; i < w->na; i++)
            if (!(fabs(w->corr.dy[i]) / w->vars.sc[i] <= w->po->max_change))
                return -1;
        {
            /* damped: near a bifurcation the bordered matrix is nearly
               singular and a full step can wander; halve until the residual
               does not grow (the arclength condition is linear, so it holds
               along the step) */
            double t = 1, lam0 = *lambda;
            memcpy(w->corr.qs2, q, w->nq * sizeof *q);
            for (;;) {
                double gnew = 0;
                for (i = 0; i < w->na; i++)
                    q[w->vars.act[i]] = w->corr.qs2[w->vars.act[i]] + t * w->corr.dy[i];
                *lambda = lam0 + t * w->corr.dy[w->na];
                if (tsg_path_evaluate(w, q, *lambda, 0) == TSG_OK) {
                    for (i = 0; i < w->na; i++)
                        gnew = fmax(gnew, fabs(w->corr.g[w->vars.act[i]]) * w->vars.sc[i]);
                    if (gnew <= gmax || t < o->ls_min)
                        break;
                }
                t *= o->ls_shrink;
                if (t < o->ls_min)
                    return -1;
            }
        }
    }
    return -1;
}

int tsg_path_correct(pw *w, double *q, double *lambda, const double *tau, const double *qp,
                     double lp)
{
    return tsg_path_correct_n(w, q, lambda, tau, qp, lp, w->po->max_corrector);
}

/* The equilibrium at the fixed load factor lambda from q (in/out) once the
   loads that turn in steps have new directions: Newton on the residuals
   with its line search and step limits (src/solvers/newton.c), as tsg_solve solves
   a load step, since the state may move far; the path's own corrector for
   follower loads.  Returns the iterations, or -1. */
int tsg_path_step_resolve(pw *w, const tsg_model *m, unsigned char *active, double *q,
                          double lambda)
{
    tsg_backend_info info;
    void *ws;
    size_t k;
    tsg_status st;
    double l = lambda, fmx, scale;
    if (w->load.follower)
        return tsg_path_correct_n(w, q, &l, NULL, w->corr.qs, lambda, w->o->max_iter);
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    memset(active, 0, w->nq);
    for (k = 0; k < w->na; k++)
        active[w->vars.act[k]] = 1;
    {
        const tsg_backend *be = w->sp.on ? &tsg_backend_newton_sparse : &tsg_backend_newton;
        ws = be->alloc(m);
        if (!ws)
            return -1;
        memset(&info, 0, sizeof info);
        st = be->solve(m, w->load.lv, active, w->o, ws, q, &info);
        be->free(ws);
    }
    /* verified on every free coordinate, the gauge's too */
    if (st == TSG_OK &&
        (tsg_path_free_residual(w, q, &fmx, &scale) != TSG_OK || !(fmx <= w->o->ftol * scale)))
        st = TSG_ENOCONV;
    return st == TSG_OK ? info.iterations : -1;
}

/* The metric of the motions at q (tsg_motion_metric, the stability
   class's: the displacements of every base and top over the longest
   strut, free of the unit of length; a rotation of the structure about z
   and a relabelling of its struts keep it) on the free coordinates, block
   diagonal by strut: into w->spec.Li its Cholesky factor's inverse L^-1 (G = L
   L^T).  Returns 0 if a pivot is not positive. */
static int motion_metric(pw *w, const double *q)
{
    return tsg_motion_metric_on(w->m, q, w->vars.fr, w->nf, NULL, w->spec.Li) == 0;
}

/* Eigenvalues of the Hessian of Pi at (q, lambda) on the free coordinates
   with the rigid motions projected out, in the metric of the motions
   (motion_metric(), G = L L^T): those of Z^T (L^-1 H L^-T) Z with Z an
   orthonormal basis of the complement of L^T T, T the rigid tangents
   (Householder QR) -- the stiffness per squared displacement, over the
   longest strut.  Free of the gauge held and of the unit of length; a
   symmetry of the structure (a rotation of the bases about z that maps
   struts onto struts) keeps the metric, so its multiple eigenvalues stay
   equal and their mean is insensitive, to first order, to errors of the
   state that break the symmetry (the Hessian on the moved coordinates, the
   gauge held, splits them).  Ascending in w->spec.eval (na of them, energy
   units), eigenvectors L^-T Z y in the columns of w->spec.vec (physical units, on
   the free coordinates).  *index the negative ones, *det_sign the sign of
   the determinant (0 if one is zero by the stability class's test,
   tsg_stab_zero: eig_tol of the state's energy scale).  These are the
   eigenvalues of tsg_stability, the class of tsg_solve's states.  At an
   equilibrium the inertia is that of the Hessian on the moved coordinates
   (Sylvester's law). */
int tsg_path_spectrum(pw *w, const double *q, double lambda, size_t *index, int *det_sign)
{
    const size_t na = w->na, nf = w->nf, k = w->rig.ng, nq = w->nq;
    size_t i, j, a, b, neg = 0, zero = 0;
    double big = 0, escale = 0, zero_at;
    if (w->sp.on) /* the inertia of the sparse LDL^T (path_sparse.c) */
        return tsg_path_sparse_spectrum(w, q, lambda, index, det_sign);
    /* a follower load has no potential: the Jacobian is not symmetric and
       its spectrum is no test of stability (no eigenvalue events) */
    if (na == 0 || w->load.follower || tsg_path_evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    if (!motion_metric(w, q))
        return 0;
    /* Hs = L^-1 H L^-T (Zq as scratch, before it holds Q) */
    tsg_motion_congruence(w->spec.Li, w->vars.fr, nf, w->corr.H, nq, w->spec.Zq, w->spec.Hs);
    if (k) {
        /* L^T T: L^T = (L^-1)^-T, so solve (L^-1)^T x = T by back
           substitution on the block-triangular L^-1 */
        tsg_rigid_tangents(w->m, q, w->rig.rigid, w->rig.T);
        for (j = 0; j < k; j++)
            for (i = nf; i-- > 0;) {
                double sum = w->rig.T[w->vars.fr[i] * k + j];
                for (a = i + 1; a < w->vars.b1[i]; a++)
                    sum -= w->spec.Li[a * nf + i] * w->rig.Tq[a * k + j];
                w->rig.Tq[i * k + j] = sum / w->spec.Li[i * nf + i];
            }
        if (tsg_qr(w->rig.Tq, nf, k, w->rig.qrtau, w->spec.Zq, w->rig.Rq) != 0)
            return 0;
    } else {
        for (i = 0; i < nf; i++)
            for (j = 0; j < nf; j++)
                w->spec.Zq[i * nf + j] = i == j;
    }
    /* Z is columns k.. of Zq: Mz = Hs Z, then Z^T Mz, symmetrised */
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (j = 0; j < nf; j++)
                sum += w->spec.Hs[i * nf + j] * w->spec.Zq[j * nf + k + a];
            w->spec.Mz[i * na + a] = sum;
        }
    for (a = 0; a < na; a++)
        for (b = 0; b <= a; b++) {
            double s1 = 0, s2 = 0;
            for (i = 0; i < nf; i++) {
                s1 += w->spec.Zq[i * nf + k + a] * w->spec.Mz[i * na + b];
                s2 += w->spec.Zq[i * nf + k + b] * w->spec.Mz[i * na + a];
            }
            w->spec.Ha[a * na + b] = w->spec.Ha[b * na + a] = 0.5 * (s1 + s2);
        }
    if (tsg_symm_eigen(w->spec.Ha, na, w->spec.eval, w->spec.evec, w->spec.ew) != 0)
        return 0;
    /* vec = L^-T Z y: first Z y into Mz, then L^-T */
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (b = 0; b < na; b++)
                sum += w->spec.Zq[i * nf + k + b] * w->spec.evec[b * na + a];
            w->spec.Mz[i * na + a] = sum;
        }
    for (i = 0; i < nf; i++)
        for (a = 0; a < na; a++) {
            double sum = 0;
            for (j = i; j < w->vars.b1[i]; j++)
                sum += w->spec.Li[j * nf + i] * w->spec.Mz[j * na + a];
            w->spec.vec[i * na + a] = sum;
        }
    /* zero as the stability class decides it (tsg_stab_zero): eig_tol of
       the state's energy scale, plus the eigensolver's round-off */
    for (i = 0; i < na; i++)
        big = fmax(big, fabs(w->spec.eval[i]));
    if (tsg_stab_energy(w->m, w->load.lv, q, &escale) != TSG_OK)
        return 0;
    zero_at = tsg_stab_zero(w->o->eig_tol, escale, big, na);
    for (i = 0; i < na; i++) {
        if (fabs(w->spec.eval[i]) <= zero_at)
            zero++;
        else if (w->spec.eval[i] < 0)
            neg++;
    }
    *index = neg;
    *det_sign = zero ? 0 : (neg % 2 ? -1 : 1);
    return 1;
}

/* The class of the state q at lambda: from the Hessian's spectrum on the
   moved coordinates (conservative loads only). */
void tsg_path_state_stability(pw *w, const double *q, double lambda, tsg_stab_class *cls,
                              size_t *index)
{
    int ds;
    *cls = TSG_STAB_UNKNOWN;
    *index = 0;
    if (w->load.follower || !tsg_path_spectrum(w, q, lambda, index, &ds))
        return;
    if (w->sp.on && ds != 0) {
        /* the pivots' zero test misses an eigenvalue that is zero where a
           pivot is not (at a located fold): the eigenvalue nearest zero
           by inverse iteration, zero by the class's test (tsg_stab_zero) */
        double escale = 0, rho = tsg_path_sparse_eig(w, NULL, NULL, NULL);
        if (isfinite(rho) && tsg_stab_energy(w->m, w->load.lv, q, &escale) == TSG_OK &&
            fabs(rho) <= tsg_stab_zero(w->o->eig_tol, escale, w->sp.pmax, w->na)) {
            *index -= rho < 0 && *index > 0;
            ds = 0;
        }
    }
    *cls = ds == 0 ? TSG_STAB_SINGULAR : *index ? TSG_STAB_SADDLE : TSG_STAB_MINIMUM;
}
