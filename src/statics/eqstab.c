/* SPDX-License-Identifier: MIT */
/* Stability of a prestressed framework: prestress stability, the stress
   matrix Omega (x) I_3 positive definite on the mechanisms (Connelly and
   Whiteley 1996; Pellegrino and Calladine 1986's "product forces"), and
   super stability, Omega positive semidefinite of nullity d + 1 with the
   nodes spanning R^d affinely and the stressed members' directions on no
   conic at infinity (Connelly 1982). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "statics/statics_impl.h"

/* Checks t (finite) and returns its imbalance over the components not in
   `fixed` (NULL: every component), or NaN if t is bad; *tmax receives the
   largest |t|. */
static double stress_imbalance(const tsg_framework *fw, const double *t, const unsigned char *fixed,
                               double *tmax, tsg_statics_why *d, tsg_status *st)
{
    double *f, imb;
    size_t k;
    *st = TSG_OK;
    *tmax = 0;
    if (!t && fw->nmembers > 0) {
        tsg_statics_say(d, "no member forces given (t is NULL)", TSG_STATICS_NONE, TSG_STATICS_NONE,
                        NAN);
        *st = TSG_EINVAL;
        return NAN;
    }
    for (k = 0; k < fw->nmembers; k++) {
        if (!isfinite(t[k])) {
            tsg_statics_say(d, "member force is not a finite number", k, TSG_STATICS_NONE, t[k]);
            *st = TSG_EINVAL;
            return NAN;
        }
        *tmax = fmax(*tmax, fabs(t[k]));
    }
    f = malloc(3 * fw->nnodes * sizeof *f);
    if (!f) {
        *st = TSG_ENOMEM;
        return NAN;
    }
    imb = tsg_statics_balance(fw->nnodes, fw->xyz, fw->nmembers, fw->ends, t, fixed, f);
    free(f);
    return imb;
}

static tsg_status tsg_eqmat_prestress_stability_why(const tsg_eqmat *e, const double *t,
                                                    const tsg_statics_options *opt, double *eig,
                                                    tsg_prestress_stability_info *info,
                                                    tsg_statics_why *diag)
{
    const tsg_framework *fw;
    const double *len, *M;
    size_t N, b, n3, m;
    tsg_statics_options buf;
    const tsg_statics_options *o;
    tsg_prestress_stability_info res;
    double tmax, imb, *rowsum = NULL, *G = NULL, *D = NULL, *w = NULL, bound = 0;
    size_t k, i, a, bb, cc;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (!e) {
        tsg_statics_say(diag, "no analysis given", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    fw = tsg_eqmat_framework(e);
    len = tsg_eqmat_lengths(e);
    M = tsg_eqmat_mechanisms(e);
    N = fw->nnodes, b = fw->nmembers, n3 = 3 * N, m = tsg_eqmat_summary(e)->nmechanisms;
    imb = stress_imbalance(fw, t, fw->fixed, &tmax, diag, &st);
    if (st != TSG_OK)
        return st;
    if (!(imb <= o->balance_rtol)) {
        tsg_statics_say(diag,
                        "the member forces are not a self-stress (A t = 0 fails at a free "
                        "component by more than balance_rtol)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, imb);
        return TSG_EINVAL;
    }
    /* Gershgorin's bound on |Omega|: max_i 2 sum_{k at i} |q_k| */
    rowsum = calloc(N, sizeof *rowsum);
    if (!rowsum)
        return TSG_ENOMEM;
    for (k = 0; k < b; k++) {
        double q = fabs(t[k] / len[k]);
        rowsum[fw->ends[2 * k]] += 2 * q;
        rowsum[fw->ends[2 * k + 1]] += 2 * q;
    }
    for (i = 0; i < N; i++)
        bound = fmax(bound, rowsum[i]);
    free(rowsum);
    res.first_order_rigid = m == 0;
    res.nmechanisms = m;
    res.eig_tol = o->eig_eps * (double)n3 * DBL_EPSILON * bound;
    res.eig_min = NAN;
    res.prestress_stable = 1;
    if (m > 0) {
        /* G = M^T (Omega (x) I_3) M = sum_k q_k D_k^T D_k, with D_k (3 x m) the
           differences of the mode velocities at the member's ends */
        G = calloc(m * m, sizeof *G);
        D = malloc(3 * m * sizeof *D);
        w = malloc(m * sizeof *w);
        if (!G || !D || !w) {
            st = TSG_ENOMEM;
            goto out;
        }
        for (k = 0; k < b; k++) {
            size_t ni = fw->ends[2 * k], nj = fw->ends[2 * k + 1];
            double q = t[k] / len[k];
            for (a = 0; a < m; a++)
                for (cc = 0; cc < 3; cc++)
                    D[cc + 3 * a] = M[a * n3 + 3 * nj + cc] - M[a * n3 + 3 * ni + cc];
            for (a = 0; a < m; a++)
                for (bb = a; bb < m; bb++) {
                    double s = D[3 * a] * D[3 * bb] + D[3 * a + 1] * D[3 * bb + 1] +
                               D[3 * a + 2] * D[3 * bb + 2];
                    G[bb + m * a] += q * s; /* lower triangle */
                }
        }
        st = tsg_lapack_syev(0, m, G, w);
        if (st != TSG_OK)
            goto out;
        res.eig_min = w[0];
        res.prestress_stable = w[0] > res.eig_tol ? 1 : w[0] < -res.eig_tol ? 0 : -1;
        if (eig)
            memcpy(eig, w, m * sizeof *eig);
    }
    if (info)
        *info = res;
    st = TSG_OK;
out:
    tsg_statics_say_failure(diag, st);
    free(G);
    free(D);
    free(w);
    return st;
}

tsg_status tsg_eqmat_prestress_stability(const tsg_eqmat *e, const double *t,
                                         const tsg_statics_options *opt, double *eig,
                                         tsg_prestress_stability_info *info, char *message,
                                         size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_eqmat_prestress_stability_why(e, t, opt, eig, info, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}

/* The rank of the rows x cols column-major a (destroyed) by the rank rule;
   cols <= 6. */
static tsg_status rank_of(double *a, size_t rows, size_t cols, double rank_eps, size_t *rank)
{
    size_t k = rows < cols ? rows : cols;
    double sv[6];
    tsg_status st;
    *rank = 0;
    if (k == 0)
        return TSG_OK;
    st = tsg_lapack_svd('N', rows, cols, a, sv, NULL, NULL);
    if (st == TSG_OK)
        *rank = tsg_svd_rank(sv, k, rows, cols, sv[0], rank_eps, NULL);
    return st;
}

static tsg_status tsg_eqmat_super_stability_why(const tsg_eqmat *e, const double *t,
                                                const unsigned char *is_tie,
                                                const tsg_statics_options *opt, double *eig,
                                                tsg_super_stability_info *info,
                                                tsg_statics_why *diag)
{
    const tsg_framework *fw;
    const double *len;
    size_t N, b;
    tsg_statics_options buf;
    const tsg_statics_options *o;
    tsg_super_stability_info res;
    double tmax, imb, *q = NULL, *W = NULL, *w = NULL, *P = NULL, *Q = NULL, big = 0;
    double cen[3] = { 0, 0, 0 };
    size_t k, i, c, ns = 0, row;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (!e) {
        tsg_statics_say(diag, "no analysis given", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    fw = tsg_eqmat_framework(e);
    len = tsg_eqmat_lengths(e);
    N = fw->nnodes, b = fw->nmembers;
    imb = stress_imbalance(fw, t, NULL, &tmax, diag, &st);
    if (st != TSG_OK)
        return st;
    if (!(imb <= o->balance_rtol)) {
        tsg_statics_say(diag,
                        "the member forces do not balance at every node with no reaction "
                        "(super stability is that of the free-standing structure)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, imb);
        return TSG_EINVAL;
    }
    if (N > SIZE_MAX / sizeof(double) / N) {
        tsg_statics_say(diag, "too many nodes for the dense matrix Omega", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    st = TSG_ENOMEM;
    q = malloc((b ? b : 1) * sizeof *q);
    W = malloc(N * N * sizeof *W);
    w = malloc(N * sizeof *w);
    P = malloc(3 * N * sizeof *P);
    Q = malloc((b ? 6 * b : 1) * sizeof *Q);
    if (!q || !W || !w || !P || !Q)
        goto out;
    for (k = 0; k < b; k++)
        q[k] = t[k] / len[k];
    tsg_statics_omega(N, b, fw->ends, q, W);
    st = tsg_lapack_syev(0, N, W, w);
    if (st != TSG_OK)
        goto out;
    for (i = 0; i < N; i++)
        big = fmax(big, fabs(w[i]));
    res.eig_tol = o->eig_eps * (double)N * DBL_EPSILON * big;
    res.nneg = res.nzero = res.npos = 0;
    for (i = 0; i < N; i++) {
        if (w[i] < -res.eig_tol)
            res.nneg++;
        else if (w[i] > res.eig_tol)
            res.npos++;
        else
            res.nzero++;
    }
    if (eig)
        memcpy(eig, w, N * sizeof *eig);
    /* the affine span: 1 + the rank of the centred coordinates (N x 3),
       scaled by the largest |coordinate| so that they are dimensionless */
    for (i = 0; i < N; i++)
        for (c = 0; c < 3; c++)
            cen[c] += fw->xyz[3 * i + c] / (double)N;
    big = 0;
    for (i = 0; i < 3 * N; i++)
        big = fmax(big, fabs(fw->xyz[i] - cen[i % 3]));
    for (i = 0; i < N; i++)
        for (c = 0; c < 3; c++)
            P[i + N * c] = big > 0 ? (fw->xyz[3 * i + c] - cen[c]) / big : 0;
    st = rank_of(P, N, 3, o->rank_eps, &res.affine_rank);
    if (st != TSG_OK)
        goto out;
    res.affine_rank++;
    /* the conic at infinity: rows (ux^2, uy^2, uz^2, sqrt2 ux uy, sqrt2 ux uz,
       sqrt2 uy uz) of the stressed members, each of norm |u u^T|_F = 1 */
    for (k = 0; k < b; k++)
        if (fabs(t[k]) > o->balance_rtol * tmax)
            ns++;
    for (k = 0, row = 0; k < b; k++) {
        const double *pi = fw->xyz + 3 * fw->ends[2 * k], *pj = fw->xyz + 3 * fw->ends[2 * k + 1];
        double u[3], r2 = sqrt(2.0);
        if (!(fabs(t[k]) > o->balance_rtol * tmax))
            continue;
        for (c = 0; c < 3; c++)
            u[c] = (pj[c] - pi[c]) / len[k];
        Q[row + ns * 0] = u[0] * u[0];
        Q[row + ns * 1] = u[1] * u[1];
        Q[row + ns * 2] = u[2] * u[2];
        Q[row + ns * 3] = r2 * u[0] * u[1];
        Q[row + ns * 4] = r2 * u[0] * u[2];
        Q[row + ns * 5] = r2 * u[1] * u[2];
        row++;
    }
    st = rank_of(Q, ns, 6, o->rank_eps, &res.conic_rank);
    if (st != TSG_OK)
        goto out;
    res.ties_in_tension = 1;
    res.bad_tie = TSG_STATICS_NONE;
    for (k = 0; is_tie && k < b; k++)
        if (is_tie[k] && t[k] < -o->balance_rtol * tmax &&
            (res.bad_tie == TSG_STATICS_NONE || t[k] < t[res.bad_tie])) {
            res.ties_in_tension = 0;
            res.bad_tie = k;
        }
    res.psd = res.nneg == 0;
    res.super_stable = res.psd && res.nzero == 4 && res.affine_rank == 4 && res.conic_rank == 6 &&
                       res.ties_in_tension;
    if (info)
        *info = res;
    st = TSG_OK;
out:
    tsg_statics_say_failure(diag, st);
    free(q);
    free(W);
    free(w);
    free(P);
    free(Q);
    return st;
}

tsg_status tsg_eqmat_super_stability(const tsg_eqmat *e, const double *t,
                                     const unsigned char *is_tie, const tsg_statics_options *opt,
                                     double *eig, tsg_super_stability_info *info, char *message,
                                     size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_eqmat_super_stability_why(e, t, is_tie, opt, eig, info, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}
