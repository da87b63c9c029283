/* SPDX-License-Identifier: MIT */
/* True follower loads (tsg_follower.h): the horizontal force of Section 4.5
   whose direction is the polar angle of its reference point plus an offset
   (eq. 4.25 with docs/model.md erratum 6), taken at the current state; the load
   vector, the load stiffness and the residuals with their Jacobian. */
#include <math.h>
#include <string.h>

#include "core/model_impl.h"
#include "tsg_energy.h"
#include "tsg_follower.h"

static int is_follower(const tsg_load *l)
{
    return l->kind == TSG_LOAD_TURNING && l->follow == TSG_FOLLOW_CONTINUOUS;
}

/* Reference point p of load l at q and the direction theta of its force:
   theta = atan2(p_y, p_x) + offset (eq. 4.25, docs/model.md erratum 6).  Returns
   0 if p is on the z axis. */
static int direction(const tsg_model *m, const tsg_load *l, const double *q, double p[3],
                     double *theta)
{
    tsg_model_end_point(m, q, l->strut, l->reference, p);
    if (p[0] == 0 && p[1] == 0)
        return 0;
    *theta = atan2(p[1], p[0]) + l->offset;
    return 1;
}

/* Adds load l's share of the load vector (eqs. 3.26-3.36: F, G = L_F F and
   the moments) at force F, times sign. */
static void add_share(const tsg_load *l, const double F[3], double lambda, double sign, double *lv)
{
    double *v = lv + TSG_LV * l->strut;
    int k;
    for (k = 0; k < 3; k++) {
        v[TSG_LV_F + k] += sign * F[k];
        v[TSG_LV_G + k] += sign * l->at * F[k];
    }
    v[TSG_LV_MEPS] += sign * lambda * l->moment_eps;
    v[TSG_LV_MBETA] += sign * lambda * l->moment_beta;
}

tsg_status tsg_follower_load_vector(const tsg_model *m, double lambda, const double *qref,
                                    const double *q, double *lv)
{
    size_t i;
    tsg_status st;
    if (!m || !qref || !q || !lv)
        return TSG_EINVAL;
    /* every load as tsg_model_load_vector() makes it from qref; then each
       follower's share from qref is replaced by its share from q */
    st = tsg_model_load_vector(m, lambda, qref, lv);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < m->nloads; i++) {
        const tsg_load *l = &m->loads[i];
        double p[3], th0, th, F0[3], F[3];
        if (!is_follower(l))
            continue;
        if (!direction(m, l, qref, p, &th0) || !direction(m, l, q, p, &th))
            return TSG_EDOMAIN;
        F0[0] = lambda * l->magnitude * cos(th0), F0[1] = lambda * l->magnitude * sin(th0);
        F[0] = lambda * l->magnitude * cos(th), F[1] = lambda * l->magnitude * sin(th);
        F0[2] = F[2] = 0;
        add_share(l, F0, lambda, -1, lv);
        add_share(l, F, lambda, 1, lv);
    }
    return TSG_OK;
}

/* Columns of dp/dq (eqs. 2.40-2.42) for the point at distance c along the
   strut with joint angles eps, beta: d/da = e_x, d/db = e_y,
   d/deps = c ds/deps, d/dbeta = c ds/dbeta (docs/model.md). */
static void point_columns(double eps, double beta, double c, double D[TSG_QPS][3])
{
    double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta);
    memset(D, 0, TSG_QPS * sizeof D[0]);
    D[TSG_Q_A][0] = 1;
    D[TSG_Q_B][1] = 1;
    D[TSG_Q_EPS][0] = 0, D[TSG_Q_EPS][1] = -c * ce * cb, D[TSG_Q_EPS][2] = -c * se * cb;
    D[TSG_Q_BETA][0] = c * cb, D[TSG_Q_BETA][1] = c * se * sb, D[TSG_Q_BETA][2] = -c * ce * sb;
}

tsg_status tsg_follower_load_stiffness(const tsg_model *m, double lambda, const double *q,
                                       double *K)
{
    const size_t nq = TSG_QPS * (m ? m->n : 0);
    size_t i;
    if (!m || !q || !K)
        return TSG_EINVAL;
    for (i = 0; i < m->nloads; i++) {
        const tsg_load *l = &m->loads[i];
        const double *qj = q + TSG_QPS * l->strut;
        double p[3], th, DP[TSG_QPS][3], Dr[TSG_QPS][3], dF[3], r2;
        size_t a, b, j0 = TSG_QPS * l->strut;
        if (!is_follower(l))
            continue;
        if (!direction(m, l, q, p, &th))
            return TSG_EDOMAIN;
        /* dP/dq_k of the point of application (distance L_F = at) and dp/dq_m
           of the reference point (the top, distance Ls, or the base) */
        point_columns(qj[TSG_Q_EPS], qj[TSG_Q_BETA], l->at, DP);
        point_columns(qj[TSG_Q_EPS], qj[TSG_Q_BETA],
                      l->reference == TSG_TOP ? m->length[l->strut] : 0, Dr);
        /* F = lambda |F| (cos th, sin th, 0): dF/dth = lambda |F| (-sin th,
           cos th, 0); dth/dq_m = (p_x dp_y/dq_m - p_y dp_x/dq_m) / (p_x^2 +
           p_y^2) */
        dF[0] = -lambda * l->magnitude * sin(th);
        dF[1] = lambda * l->magnitude * cos(th);
        dF[2] = 0;
        r2 = p[0] * p[0] + p[1] * p[1];
        for (b = 0; b < TSG_QPS; b++) {
            double dth = (p[0] * Dr[b][1] - p[1] * Dr[b][0]) / r2;
            for (a = 0; a < TSG_QPS; a++)
                K[(j0 + a) * nq + j0 + b] +=
                    dth * (dF[0] * DP[a][0] + dF[1] * DP[a][1] + dF[2] * DP[a][2]);
        }
    }
    return TSG_OK;
}

tsg_status tsg_follower_residual(const tsg_model *m, double lambda, const double *qref,
                                 const double *q, double *lv, double *f, double *J)
{
    size_t nq, k;
    tsg_status st;
    if (!m || !qref || !q || !lv || !f)
        return TSG_EINVAL;
    nq = TSG_QPS * m->n;
    st = tsg_follower_load_vector(m, lambda, qref, q, lv);
    /* f = -grad Pi at the frozen load lv(q): -dV/dq + Q(q), eqs. 3.43-3.46 */
    if (st == TSG_OK)
        st = tsg_energy(m, lv, q, NULL, f, J);
    if (st != TSG_OK)
        return st;
    for (k = 0; k < nq; k++)
        f[k] = -f[k];
    if (J) {
        for (k = 0; k < nq * nq; k++)
            J[k] = -J[k];
        st = tsg_follower_load_stiffness(m, lambda, q, J);
    }
    return st;
}
