/* Total potential Pi = V - W (eqs. 3.26-3.39), its gradient (the negated
   virtual-work residuals of eqs. 3.43-3.46) and its Hessian, analytic.
   Pure functions of the model, the applied loads and the coordinates: no
   I/O, no allocation. */
#include <math.h>
#include <string.h>

#include "model_impl.h"
#include "tsg_energy.h"

/* Strut direction s (eq. 2.36) and its first and second derivatives with
   respect to eps and beta (MODEL.md). */
typedef struct {
    double s[3], se[3], sb[3], see[3], seb[3], sbb[3];
} strut_frame;

/* Structures up to this many struts keep their frames on the stack in
   tsg_energy() (18 doubles each). */
#define TSG_ENERGY_STACK_STRUTS 64

static void frame(double eps, double beta, strut_frame *f)
{
    double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta);
    f->s[0] = sb, f->s[1] = -se * cb, f->s[2] = ce * cb;
    f->se[0] = 0, f->se[1] = -ce * cb, f->se[2] = -se * cb;
    f->sb[0] = cb, f->sb[1] = se * sb, f->sb[2] = -ce * sb;
    f->see[0] = 0, f->see[1] = se * cb, f->see[2] = -ce * cb;
    f->seb[0] = 0, f->seb[1] = ce * sb, f->seb[2] = se * sb;
    f->sbb[0] = -sb, f->sbb[1] = se * cb, f->sbb[2] = -ce * cb;
}

static double dot3(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}

/* Columns of dp/dq for the point at distance c along a strut with frame f:
   d/da = e_x, d/db = e_y, d/deps = c s_eps, d/dbeta = c s_beta (eq. 2.40-2.42). */
static void point_jacobian(const strut_frame *f, double c, double sign, double J[][3])
{
    int k;
    memset(J, 0, 4 * sizeof J[0]);
    J[0][0] = sign;
    J[1][1] = sign;
    for (k = 0; k < 3; k++) {
        J[2][k] = sign * c * f->se[k];
        J[3][k] = sign * c * f->sb[k];
    }
}

tsg_status tsg_model_load_vector(const tsg_model *m, double lambda, const double *qref,
                                 double *lv)
{
    size_t i;
    memset(lv, 0, TSG_LV * m->n * sizeof *lv);
    if (m->nturning && !qref)
        return TSG_EINVAL;
    for (i = 0; i < m->nloads; i++) {
        const tsg_load *l = &m->loads[i];
        double *v = lv + TSG_LV * l->strut, F[3];
        int k;
        if (l->kind == TSG_LOAD_TURNING) {
            /* Section 4.5 with MODEL.md erratum 6: direction = polar angle of
               the reference point at the previous equilibrium + offset */
            double p[3], theta;
            tsg_model_end_point(m, qref, l->strut, l->reference, p);
            theta = atan2(p[1], p[0]) + l->offset;
            F[0] = lambda * l->magnitude * cos(theta);
            F[1] = lambda * l->magnitude * sin(theta);
            F[2] = 0;
        } else {
            for (k = 0; k < 3; k++)
                F[k] = lambda * l->force[k];
        }
        for (k = 0; k < 3; k++) {
            v[TSG_LV_F + k] += F[k];
            v[TSG_LV_G + k] += l->at * F[k];
        }
        v[TSG_LV_MEPS] += lambda * l->moment_eps;
        v[TSG_LV_MBETA] += lambda * l->moment_beta;
    }
    return TSG_OK;
}

/* External work of strut j, eqs. 3.26-3.36: W = F.E + G.s + Me eps + Mb beta. */
static double strut_work(const double *v, const double *qj, const strut_frame *f)
{
    return v[TSG_LV_F] * qj[TSG_Q_A] + v[TSG_LV_F + 1] * qj[TSG_Q_B] +
           dot3(v + TSG_LV_G, f->s) + v[TSG_LV_MEPS] * qj[TSG_Q_EPS] +
           v[TSG_LV_MBETA] * qj[TSG_Q_BETA];
}

tsg_status tsg_energy_parts(const tsg_model *m, const double *lv, const double *q,
                            double *vout, double *wout)
{
    double V = 0, W = 0;
    size_t i, j;
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        double p[3], r[3], d[3], w;
        tsg_model_end_point(m, q, t->strut1, t->end1, p);
        tsg_model_end_point(m, q, t->strut2, t->end2, r);
        d[0] = r[0] - p[0], d[1] = r[1] - p[1], d[2] = r[2] - p[2];
        w = sqrt(dot3(d, d));
        V += 0.5 * t->k * (w - t->free_length) * (w - t->free_length); /* eq. 3.37 */
    }
    for (j = 0; j < m->n; j++) {
        strut_frame f;
        const double *qj = q + TSG_QPS * j;
        frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &f);
        W += strut_work(lv + TSG_LV * j, qj, &f);
    }
    if (vout)
        *vout = V;
    if (wout)
        *wout = W;
    return TSG_OK;
}

size_t tsg_energy_work_size(const tsg_model *m)
{
    return m->n * (sizeof(strut_frame) / sizeof(double));
}

/* Frames of every strut, computed once per evaluation into fr (n frames). */
static void all_frames(const tsg_model *m, const double *q, strut_frame *fr)
{
    size_t j;
    for (j = 0; j < m->n; j++)
        frame(q[TSG_QPS * j + TSG_Q_EPS], q[TSG_QPS * j + TSG_Q_BETA], &fr[j]);
}

tsg_status tsg_energy(const tsg_model *m, const double *lv, const double *q, double *pi,
                      double *grad, double *hess)
{
    /* small structures keep their frames on the stack; larger ones compute
       each strut's frame where it is needed (tsg_energy_work avoids that) */
    strut_frame local[TSG_ENERGY_STACK_STRUTS];
    if (m->n <= TSG_ENERGY_STACK_STRUTS)
        return tsg_energy_work(m, lv, q, (double *)local, pi, grad, hess);
    return tsg_energy_work(m, lv, q, NULL, pi, grad, hess);
}

tsg_status tsg_energy_work(const tsg_model *m, const double *lv, const double *q,
                           double *work, double *pi, double *grad, double *hess)
{
    const size_t n = m->n, nq = TSG_QPS * n;
    strut_frame *fr = (strut_frame *)work;
    double V = 0, W = 0;
    size_t i, j;

    if (grad)
        memset(grad, 0, nq * sizeof *grad);
    if (hess)
        memset(hess, 0, nq * nq * sizeof *hess);
    if (fr)
        all_frames(m, q, fr);

    /* ties: V = sum 1/2 k (w - w0)^2 (eqs. 3.37-3.39) */
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        const size_t js[2] = { t->strut1, t->strut2 };
        const double cs[2] = { t->end1 == TSG_TOP ? m->length[t->strut1] : 0,
                               t->end2 == TSG_TOP ? m->length[t->strut2] : 0 };
        strut_frame fl[2];
        const strut_frame *f[2];
        double p[3], r[3], d[3], u[3], w, ext, ten;
        double col[2][4][3], uc[2][4];
        int a, b, side, k;

        for (side = 0; side < 2; side++) {
            if (fr) {
                f[side] = &fr[js[side]];
            } else {
                const double *qj = q + TSG_QPS * js[side];
                frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &fl[side]);
                f[side] = &fl[side];
            }
        }
        for (k = 0; k < 3; k++) {
            p[k] = cs[0] * f[0]->s[k];
            r[k] = cs[1] * f[1]->s[k];
        }
        p[0] += q[TSG_QPS * js[0] + TSG_Q_A], p[1] += q[TSG_QPS * js[0] + TSG_Q_B];
        r[0] += q[TSG_QPS * js[1] + TSG_Q_A], r[1] += q[TSG_QPS * js[1] + TSG_Q_B];
        for (k = 0; k < 3; k++)
            d[k] = r[k] - p[k];
        w = sqrt(dot3(d, d));
        ext = w - t->free_length;
        V += 0.5 * t->k * ext * ext;
        if (!grad && !hess)
            continue;
        if (!(w > 0))
            return TSG_EDOMAIN;
        for (k = 0; k < 3; k++)
            u[k] = d[k] / w;
        ten = t->k * ext;
        /* d = r - p depends on strut1's coordinates through -dp/dq and on
           strut2's through dr/dq; col[side] holds dp/dq or dr/dq */
        for (side = 0; side < 2; side++) {
            point_jacobian(f[side], cs[side], 1.0, col[side]);
            for (a = 0; a < TSG_QPS; a++)
                uc[side][a] = (side ? 1.0 : -1.0) * dot3(u, col[side][a]);
        }
        if (grad)
            for (side = 0; side < 2; side++)
                for (a = 0; a < TSG_QPS; a++) /* dV/dq = k (w - w0) u . dd/dq */
                    grad[TSG_QPS * js[side] + (size_t)a] += ten * uc[side][a];
        if (!hess)
            continue;
        {
            /* d2V = k (u.dd_a)(u.dd_b) + k (w - w0)/w (dd_a.dd_b - (u.dd_a)(u.dd_b))
               = c1 uc_a uc_b + c2 dd_a.dd_b, block by block */
            const double c1 = t->k - ten / w, c2 = ten / w;
            int si, sj;
            for (si = 0; si < 2; si++)
                for (sj = si; sj < 2; sj++) {
                    const double sg = si == sj ? 1.0 : -1.0;
                    double *rowi = hess + TSG_QPS * js[si] * nq + TSG_QPS * js[sj];
                    double *rowj = hess + TSG_QPS * js[sj] * nq + TSG_QPS * js[si];
                    for (a = 0; a < TSG_QPS; a++)
                        for (b = (si == sj ? a : 0); b < TSG_QPS; b++) {
                            /* dot of the Jacobian columns: e_x, e_y are unit */
                            double g = a < 2 ? col[sj][b][a]
                                             : b < 2 ? col[si][a][b]
                                                     : dot3(col[si][a], col[sj][b]);
                            double h = c1 * uc[si][a] * uc[sj][b] + sg * c2 * g;
                            rowi[(size_t)a * nq + (size_t)b] += h;
                            if (si != sj || a != b)
                                rowj[(size_t)b * nq + (size_t)a] += h;
                        }
                }
        }
        /* k (w - w0) u . d2d/dq2: only the angle pairs of one strut */
        for (side = 0; side < 2; side++) {
            double sg = side ? cs[1] : -cs[0];
            size_t base = TSG_QPS * js[side];
            double hee = ten * sg * dot3(u, f[side]->see);
            double heb = ten * sg * dot3(u, f[side]->seb);
            double hbb = ten * sg * dot3(u, f[side]->sbb);
            hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_EPS] += hee;
            hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_BETA] += heb;
            hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_EPS] += heb;
            hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_BETA] += hbb;
        }
    }

    /* loads: Pi -= W_j, W_j = F.E + G.s + Me eps + Mb beta (eqs. 3.26-3.36) */
    for (j = 0; j < n; j++) {
        const double *v = lv + TSG_LV * j, *qj = q + TSG_QPS * j;
        const size_t base = TSG_QPS * j;
        strut_frame fl;
        const strut_frame *f = fr ? &fr[j] : &fl;
        if (!fr)
            frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &fl);
        W += strut_work(v, qj, f);
        if (grad) {
            grad[base + TSG_Q_A] -= v[TSG_LV_F];
            grad[base + TSG_Q_B] -= v[TSG_LV_F + 1];
            grad[base + TSG_Q_EPS] -= dot3(v + TSG_LV_G, f->se) + v[TSG_LV_MEPS];
            grad[base + TSG_Q_BETA] -= dot3(v + TSG_LV_G, f->sb) + v[TSG_LV_MBETA];
        }
        if (hess) {
            double hee = dot3(v + TSG_LV_G, f->see), heb = dot3(v + TSG_LV_G, f->seb);
            double hbb = dot3(v + TSG_LV_G, f->sbb);
            hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_EPS] -= hee;
            hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_BETA] -= heb;
            hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_EPS] -= heb;
            hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_BETA] -= hbb;
        }
    }
    if (pi)
        *pi = V - W;
    return TSG_OK;
}
