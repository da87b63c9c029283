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

/* One tie at q: its ends, length, direction and the derivatives of
   d = r - p (r its second end, p its first) with respect to the coordinates
   of its two struts. */
typedef struct {
    size_t js[2];          /* the struts of the first and second end */
    double cs[2];          /* distance of each end from its base (0 or Ls) */
    const strut_frame *f[2];
    strut_frame fl[2];     /* frames when no cache is given */
    double w;              /* length */
    double u[3];           /* unit vector from the first end to the second */
    double col[2][4][3];   /* dp/dq of each end's point (unsigned) */
    double uc[2][4];       /* u . dd/dq: -u.dp/dq for the first end, +u.dr/dq */
} tie_geo;

/* Fills *g for tie t; derivatives only if `derivs`.  Returns 0 if the tie
   has zero length (derivatives undefined). */
static int tie_geometry(const tsg_model *m, const double *q, const strut_frame *fr,
                        const tsg_tie *t, int derivs, tie_geo *g)
{
    double p[2][3], d[3];
    int side, k, a;
    g->js[0] = t->strut1, g->js[1] = t->strut2;
    g->cs[0] = t->end1 == TSG_TOP ? m->length[t->strut1] : 0;
    g->cs[1] = t->end2 == TSG_TOP ? m->length[t->strut2] : 0;
    for (side = 0; side < 2; side++) {
        const double *qj = q + TSG_QPS * g->js[side];
        if (fr) {
            g->f[side] = &fr[g->js[side]];
        } else {
            frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &g->fl[side]);
            g->f[side] = &g->fl[side];
        }
        for (k = 0; k < 3; k++)
            p[side][k] = g->cs[side] * g->f[side]->s[k];
        p[side][0] += qj[TSG_Q_A];
        p[side][1] += qj[TSG_Q_B];
    }
    for (k = 0; k < 3; k++)
        d[k] = p[1][k] - p[0][k];
    g->w = sqrt(dot3(d, d));
    if (!derivs)
        return 1;
    if (!(g->w > 0))
        return 0;
    for (k = 0; k < 3; k++)
        g->u[k] = d[k] / g->w;
    for (side = 0; side < 2; side++) {
        point_jacobian(g->f[side], g->cs[side], 1.0, g->col[side]);
        for (a = 0; a < TSG_QPS; a++)
            g->uc[side][a] = (side ? 1.0 : -1.0) * dot3(g->u, g->col[side][a]);
    }
    return 1;
}

/* Adds c1 (u.dd_a)(u.dd_b) + c2 (dd_a . dd_b) + c3 u . d2d/dq_a dq_b to the
   dense nq x nq matrix hess, over the coordinates of the tie's struts.  With
   c1 = k - t/w, c2 = t/w, c3 = t (t the tension) this is the tie's energy
   Hessian; with c1 = -mu/w, c2 = mu/w, c3 = mu it is mu times the Hessian of
   its length w, since d2w = (dd.dd - (u.dd)(u.dd))/w + u.d2d. */
static void tie_hessian_add(const tie_geo *g, double c1, double c2, double c3, double *hess,
                            size_t nq)
{
    int si, sj, a, b, side;
    for (si = 0; si < 2; si++)
        for (sj = si; sj < 2; sj++) {
            const double sg = si == sj ? 1.0 : -1.0;
            double *rowi = hess + TSG_QPS * g->js[si] * nq + TSG_QPS * g->js[sj];
            double *rowj = hess + TSG_QPS * g->js[sj] * nq + TSG_QPS * g->js[si];
            for (a = 0; a < TSG_QPS; a++)
                for (b = (si == sj ? a : 0); b < TSG_QPS; b++) {
                    /* dot of the Jacobian columns: e_x, e_y are unit */
                    double gg = a < 2 ? g->col[sj][b][a]
                                      : b < 2 ? g->col[si][a][b]
                                              : dot3(g->col[si][a], g->col[sj][b]);
                    double h = c1 * g->uc[si][a] * g->uc[sj][b] + sg * c2 * gg;
                    rowi[(size_t)a * nq + (size_t)b] += h;
                    if (si != sj || a != b)
                        rowj[(size_t)b * nq + (size_t)a] += h;
                }
        }
    /* u . d2d/dq2: only the angle pairs of one strut */
    for (side = 0; side < 2; side++) {
        const double sg = side ? g->cs[1] : -g->cs[0];
        const strut_frame *f = g->f[side];
        const size_t base = TSG_QPS * g->js[side];
        double hee = c3 * sg * dot3(g->u, f->see);
        double heb = c3 * sg * dot3(g->u, f->seb);
        double hbb = c3 * sg * dot3(g->u, f->sbb);
        hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_EPS] += hee;
        hess[(base + TSG_Q_EPS) * nq + base + TSG_Q_BETA] += heb;
        hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_EPS] += heb;
        hess[(base + TSG_Q_BETA) * nq + base + TSG_Q_BETA] += hbb;
    }
}

/* Extension that carries tension: w - w0 for a spring; max(0, w - w0) for a
   cable, which is slack when shorter than its free length. */
static double tie_extension(const tsg_tie *t, double w)
{
    return tsg_tie_tension(t, w) / t->k;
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

    /* ties: V = sum 1/2 k (w - w0)^2 (eqs. 3.37-3.39); a slack cable stores
       nothing and has no stiffness */
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        tie_geo g;
        double ext, ten;
        int side, a;
        if (!tie_geometry(m, q, fr, t, grad || hess, &g))
            return TSG_EDOMAIN;
        ext = tie_extension(t, g.w);
        V += 0.5 * t->k * ext * ext;
        if ((!grad && !hess) || (t->kind == TSG_TIE_CABLE && g.w <= t->free_length))
            continue;
        ten = t->k * ext;
        if (grad)
            for (side = 0; side < 2; side++)
                for (a = 0; a < TSG_QPS; a++) /* dV/dq = k (w - w0) u . dd/dq */
                    grad[TSG_QPS * g.js[side] + (size_t)a] += ten * g.uc[side][a];
        if (hess)
            tie_hessian_add(&g, t->k - ten / g.w, ten / g.w, ten, hess, nq);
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

/* --- inequality constraints (tsg_energy.h) --- */

size_t tsg_constraints_count(const tsg_model *m, unsigned flags)
{
    return ((flags & TSG_CON_TENSION) ? m->nties : 0) + ((flags & TSG_CON_GROUND) ? m->n : 0);
}

tsg_status tsg_constraints(const tsg_model *m, unsigned flags, const double *q, double *g)
{
    size_t i, k = 0;
    if (flags & TSG_CON_TENSION)
        for (i = 0; i < m->nties; i++) {
            tie_geo tg;
            tie_geometry(m, q, NULL, &m->ties[i], 0, &tg);
            g[k++] = tg.w - m->ties[i].free_length;
        }
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->n; i++) /* A_z of eq. 3.7 */
            g[k++] = m->length[i] * cos(q[TSG_QPS * i + TSG_Q_EPS]) *
                     cos(q[TSG_QPS * i + TSG_Q_BETA]);
    return TSG_OK;
}

size_t tsg_constraint_gradient(const tsg_model *m, unsigned flags, const double *q, size_t i,
                               size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ])
{
    size_t nt = (flags & TSG_CON_TENSION) ? m->nties : 0, nnz = 0, c;
    int side, a;
    if (i < nt) {
        tie_geo g;
        if (!tie_geometry(m, q, NULL, &m->ties[i], 1, &g)) {
            /* zero length: the direction is undefined; report zeros */
            memset(g.uc, 0, sizeof g.uc);
        }
        for (side = 0; side < 2; side++)
            for (a = 0; a < TSG_QPS; a++) {
                size_t at = TSG_QPS * g.js[side] + (size_t)a;
                for (c = 0; c < nnz && idx[c] != at; c++)
                    ;
                if (c == nnz)
                    idx[nnz] = at, val[nnz++] = 0;
                val[c] += g.uc[side][a]; /* dw/dq = u . dd/dq */
            }
        return nnz;
    }
    i -= nt;
    if ((flags & TSG_CON_GROUND) && i < m->n) {
        double e = q[TSG_QPS * i + TSG_Q_EPS], b = q[TSG_QPS * i + TSG_Q_BETA];
        idx[0] = TSG_QPS * i + TSG_Q_EPS, val[0] = -m->length[i] * sin(e) * cos(b);
        idx[1] = TSG_QPS * i + TSG_Q_BETA, val[1] = -m->length[i] * cos(e) * sin(b);
        return 2;
    }
    return 0;
}

tsg_status tsg_constraints_hessian(const tsg_model *m, unsigned flags, const double *q,
                                   const double *mult, double *hess)
{
    const size_t nq = TSG_QPS * m->n;
    size_t i, k = 0;
    if (flags & TSG_CON_TENSION)
        for (i = 0; i < m->nties; i++, k++) {
            tie_geo g;
            if (mult[k] == 0)
                continue;
            if (!tie_geometry(m, q, NULL, &m->ties[i], 1, &g))
                return TSG_EDOMAIN;
            tie_hessian_add(&g, -mult[k] / g.w, mult[k] / g.w, mult[k], hess, nq);
        }
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->n; i++, k++) {
            const size_t e = TSG_QPS * i + TSG_Q_EPS, b = TSG_QPS * i + TSG_Q_BETA;
            double se = sin(q[e]), ce = cos(q[e]), sb = sin(q[b]), cb = cos(q[b]);
            double L = mult[k] * m->length[i];
            hess[e * nq + e] += -L * ce * cb;
            hess[e * nq + b] += L * se * sb;
            hess[b * nq + e] += L * se * sb;
            hess[b * nq + b] += -L * ce * cb;
        }
    return TSG_OK;
}

tsg_status tsg_energy_parts(const tsg_model *m, const double *lv, const double *q,
                            double *vout, double *wout)
{
    double V = 0, W = 0;
    size_t i, j;
    for (i = 0; i < m->nties; i++) {
        tie_geo g;
        double ext;
        tie_geometry(m, q, NULL, &m->ties[i], 0, &g);
        ext = tie_extension(&m->ties[i], g.w);
        V += 0.5 * m->ties[i].k * ext * ext; /* eq. 3.37 */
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

