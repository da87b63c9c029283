/* SPDX-License-Identifier: MIT */
/* Verification of a state by code independent of the energy's derivatives:
   the virtual-work residuals written from the tie forces (eqs. 3.43-3.46),
   Pluecker coordinates (eqs. 2.14-2.30), the Newton's-third-law wrench
   balance of each strut with its reactions (eqs. 2.43-2.44, 2.74-2.84), the
   planar rigid motions, and the stability class from the Hessian. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/dense.h"
#include "core/model_impl.h"
#include "physics/energy_sparse.h"
#include "tsg_energy.h"
#include "physics/verify_impl.h"
#include "tsg_verify.h"

static double dot3(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}

static void cross3(const double *x, const double *y, double *z)
{
    z[0] = x[1] * y[2] - x[2] * y[1];
    z[1] = x[2] * y[0] - x[0] * y[2];
    z[2] = x[0] * y[1] - x[1] * y[0];
}

static double fmax3(double a, double b, double c)
{
    return fmax(a, fmax(b, c));
}

/* Trigonometry and end points of one strut (eqs. 3.6, 3.7), computed once
   per verification. */
typedef struct {
    double se, ce, sb, cb;
    double end[2][3]; /* [TSG_BASE], [TSG_TOP] */
} strut_geo;

/* Structures up to this many struts keep their geometry on the stack. */
#define GEO_STACK_STRUTS 64

static strut_geo *geometry(const tsg_model *m, const double *q, strut_geo *local)
{
    strut_geo *g = m->n <= GEO_STACK_STRUTS ? local : malloc(m->n * sizeof *g);
    size_t j;
    if (!g)
        return NULL;
    for (j = 0; j < m->n; j++) {
        const double *qj = q + TSG_QPS * j;
        double Ls = m->length[j];
        g[j].se = sin(qj[TSG_Q_EPS]), g[j].ce = cos(qj[TSG_Q_EPS]);
        g[j].sb = sin(qj[TSG_Q_BETA]), g[j].cb = cos(qj[TSG_Q_BETA]);
        g[j].end[TSG_BASE][0] = qj[TSG_Q_A];
        g[j].end[TSG_BASE][1] = qj[TSG_Q_B];
        g[j].end[TSG_BASE][2] = 0;
        g[j].end[TSG_TOP][0] = qj[TSG_Q_A] + Ls * g[j].sb; /* eq. 3.7 */
        g[j].end[TSG_TOP][1] = qj[TSG_Q_B] - Ls * g[j].se * g[j].cb;
        g[j].end[TSG_TOP][2] = Ls * g[j].ce * g[j].cb;
    }
    return g;
}

static void geometry_free(const tsg_model *m, strut_geo *g)
{
    if (m->n > GEO_STACK_STRUTS)
        free(g);
}

/* Generalized forces on a strut of a force F at distance l along it, in the
   form of eqs. 3.43-3.46:
   (Fx, Fy, l(-Fy ce cb - Fz se cb), l(Fx cb + Fy se sb - Fz ce sb)). */
static void generalized_force(const strut_geo *g, const double F[3], double l, double Q[4])
{
    Q[TSG_Q_A] = F[0];
    Q[TSG_Q_B] = F[1];
    Q[TSG_Q_EPS] = l * (-F[1] * g->ce * g->cb - F[2] * g->se * g->cb);
    Q[TSG_Q_BETA] = l * (F[0] * g->cb + F[1] * g->se * g->sb - F[2] * g->ce * g->sb);
}

/* The generalized force Q of strut j in units of energy (tsg_residual):
   the base components, forces, times the longest strut lmax. */
static void as_energy(double Q[4], double lmax)
{
    Q[TSG_Q_A] *= lmax;
    Q[TSG_Q_B] *= lmax;
}

/* The size of the terms that a force of magnitude fmag, with lever `lever`
   (the moment arm magnitude |l F| over fmag), adds to the free coordinates
   of strut j, in tsg_residual's units: fmag times the longest strut lmax
   for a base coordinate, fmag times the lever for an angle.  Measured
   before the projection onto the coordinate, which vanishes where the
   force points along the strut (a strut in line with its load) while its
   round-off does not. */
static double term_scale(const tsg_model *m, size_t j, double fmag, double lever, double lmax)
{
    const unsigned fx = m->fixed[j];
    double s = 0;
    if ((fx & (TSG_FIX_A | TSG_FIX_B)) != (TSG_FIX_A | TSG_FIX_B))
        s = fmag * lmax;
    if ((fx & (TSG_FIX_EPS | TSG_FIX_BETA)) != (TSG_FIX_EPS | TSG_FIX_BETA))
        s = tsg_max(s, fmag * lever);
    return s;
}

/* tsg_residual, with two yardsticks: *forces (may be NULL) the largest
   term of a load or a tie's tension, the energy scale of the stability
   class; *scale the same with each tie's spring force k max(w, w0) counted
   too -- the tension k (w - w0) is a difference of such forces, and its
   round-off is theirs, so that near its free length (little prestress) or
   for a stiff tie the residual of an exact equilibrium is of that order. */
static tsg_status residual(const tsg_model *m, const double *lv, const double *q, double *f,
                           double *scale, double *forces)
{
    strut_geo local[GEO_STACK_STRUTS], *g = geometry(m, q, local);
    const double lmax = tsg_model_longest(m);
    double sc = 0, sp = 0;
    size_t i, j;
    if (!g)
        return TSG_ENOMEM;
    if (f)
        memset(f, 0, TSG_QPS * m->n * sizeof *f);
    /* external loads: Q_k of eq. 2.11 with the moments of eq. 3.36 */
    for (j = 0; j < m->n; j++) {
        const double *v = lv + TSG_LV * j;
        const unsigned fx = m->fixed[j];
        double Q[4];
        size_t c;
        generalized_force(&g[j], v + TSG_LV_G, 1.0, Q);
        Q[TSG_Q_A] = v[TSG_LV_F];
        Q[TSG_Q_B] = v[TSG_LV_F + 1];
        as_energy(Q, lmax);
        /* the forces F at the base, their moment arms G = sum l F at the
           angles (lever 1: G is a force times its lever) */
        sc = tsg_max(sc, term_scale(m, j, sqrt(dot3(v + TSG_LV_F, v + TSG_LV_F)), 0, lmax));
        sc = tsg_max(sc, term_scale(m, j, sqrt(dot3(v + TSG_LV_G, v + TSG_LV_G)), 1, 0));
        Q[TSG_Q_EPS] += v[TSG_LV_MEPS];
        Q[TSG_Q_BETA] += v[TSG_LV_MBETA];
        if (!(fx & TSG_FIX_EPS))
            sc = tsg_max(sc, fabs(v[TSG_LV_MEPS]));
        if (!(fx & TSG_FIX_BETA))
            sc = tsg_max(sc, fabs(v[TSG_LV_MBETA]));
        for (c = 0; f && c < TSG_QPS; c++)
            f[TSG_QPS * j + c] += Q[c];
    }
    /* ties: -sum k (w - w0) dw/dq is the virtual work of the tie forces on
       their ends; the tie pulls each end toward the other */
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        const double *p1 = g[t->strut1].end[t->end1], *p2 = g[t->strut2].end[t->end2];
        const size_t js[2] = { t->strut1, t->strut2 };
        const double lever[2] = { t->end1 == TSG_TOP ? m->length[t->strut1] : 0,
                                  t->end2 == TSG_TOP ? m->length[t->strut2] : 0 };
        double u[3], w, ten, spring;
        size_t k, c;
        int side;
        for (k = 0; k < 3; k++)
            u[k] = p2[k] - p1[k];
        w = sqrt(dot3(u, u));
        if (!(w > 0)) {
            geometry_free(m, g);
            return TSG_EDOMAIN;
        }
        ten = tsg_tie_tension(t, w);
        spring = t->k * fmax(w, t->free_length);
        for (side = 0; side < 2; side++) {
            double F[3], Q[4];
            for (k = 0; k < 3; k++)
                F[k] = (side ? -ten : ten) * u[k] / w;
            generalized_force(&g[js[side]], F, lever[side], Q);
            as_energy(Q, lmax);
            sc = tsg_max(sc, term_scale(m, js[side], fabs(ten), lever[side], lmax));
            sp = tsg_max(sp, term_scale(m, js[side], spring, lever[side], lmax));
            for (c = 0; f && c < TSG_QPS; c++)
                f[TSG_QPS * js[side] + c] += Q[c];
        }
    }
    geometry_free(m, g);
    if (scale)
        *scale = tsg_max(sc, sp);
    if (forces)
        *forces = sc;
    return TSG_OK;
}

tsg_status tsg_residual(const tsg_model *m, const double *lv, const double *q, double *f,
                        double *scale)
{
    return residual(m, lv, q, f, scale, NULL);
}

tsg_status tsg_stab_energy(const tsg_model *m, const double *lv, const double *q, double *escale)
{
    return residual(m, lv, q, NULL, NULL, escale);
}

/* The load vector lv plus the constraint forces of *c, at q, as applied
   forces (out: TSG_LV * n numbers). */
static tsg_status constrained_loads(const tsg_model *m, const double *lv, const double *q,
                                    const tsg_constraint_forces *c, double *out)
{
    size_t i, j;
    size_t k;
    memcpy(out, lv, TSG_LV * m->n * sizeof *out);
    if (!c)
        return TSG_OK;
    for (j = 0; j < m->n; j++) {
        double *v = out + TSG_LV * j;
        if (c->top_up) { /* upward force at the top: at distance Ls */
            v[TSG_LV_F + 2] += c->top_up[j];
            v[TSG_LV_G + 2] += m->length[j] * c->top_up[j];
        }
        if (c->base_force) { /* horizontal force at the base: distance 0 */
            v[TSG_LV_F] += c->base_force[2 * j];
            v[TSG_LV_F + 1] += c->base_force[2 * j + 1];
        }
    }
    if (c->tie_extra)
        for (i = 0; i < m->nties; i++) {
            const tsg_tie *t = &m->ties[i];
            double p1[3], p2[3], u[3], w;
            size_t js[2] = { t->strut1, t->strut2 };
            double cs[2] = { t->end1 == TSG_TOP ? m->length[t->strut1] : 0,
                             t->end2 == TSG_TOP ? m->length[t->strut2] : 0 };
            int side;
            if (c->tie_extra[i] == 0)
                continue;
            tsg_model_end_point(m, q, t->strut1, t->end1, p1);
            tsg_model_end_point(m, q, t->strut2, t->end2, p2);
            for (k = 0; k < 3; k++)
                u[k] = p2[k] - p1[k];
            w = sqrt(dot3(u, u));
            if (!(w > 0))
                return TSG_EDOMAIN;
            /* extra tension t pulls the first end toward the second, and back */
            for (side = 0; side < 2; side++) {
                double *v = out + TSG_LV * js[side];
                double sg = (side ? -1.0 : 1.0) * c->tie_extra[i] / w;
                for (k = 0; k < 3; k++) {
                    v[TSG_LV_F + k] += sg * u[k];
                    v[TSG_LV_G + k] += cs[side] * sg * u[k];
                }
            }
        }
    return TSG_OK;
}

tsg_status tsg_residual_constrained(const tsg_model *m, const double *lv, const double *q,
                                    const tsg_constraint_forces *c, double *f, double *scale)
{
    double *aug;
    tsg_status st;
    if (!c)
        return tsg_residual(m, lv, q, f, scale);
    aug = malloc(TSG_LV * m->n * sizeof *aug);
    if (!aug)
        return TSG_ENOMEM;
    st = constrained_loads(m, lv, q, c, aug);
    if (st == TSG_OK) {
        /* the yardstick counts the loads and the constraint forces apart:
           where they cancel, the sum is no measure of the terms */
        double s_loads = 0, s_all = 0;
        st = tsg_residual(m, lv, q, NULL, &s_loads);
        if (st == TSG_OK)
            st = tsg_residual(m, aug, q, f, &s_all);
        if (scale)
            *scale = fmax(s_loads, s_all);
    }
    free(aug);
    return st;
}

tsg_status tsg_newton3_constrained(const tsg_model *m, const double *lv, const double *q,
                                   const tsg_constraint_forces *c, double *max_dev, double *rf,
                                   double *rm)
{
    double *aug;
    tsg_status st;
    if (!c)
        return tsg_newton3(m, lv, q, max_dev, rf, rm);
    aug = malloc(TSG_LV * m->n * sizeof *aug);
    if (!aug)
        return TSG_ENOMEM;
    st = constrained_loads(m, lv, q, c, aug);
    if (st == TSG_OK)
        st = tsg_newton3(m, aug, q, max_dev, rf, rm);
    free(aug);
    return st;
}

/* eqs. 2.14-2.22 */
tsg_status tsg_plucker(const double p[3], const double r[3], double out[6])
{
    double d[3] = { r[0] - p[0], r[1] - p[1], r[2] - p[2] };
    double len = sqrt(dot3(d, d));
    size_t k;
    if (!(len > 0))
        return TSG_EDOMAIN;
    for (k = 0; k < 3; k++)
        out[k] = d[k] / len;
    cross3(p, out, out + 3);
    return TSG_OK;
}

/* eqs. 2.29-2.30 with R = Rx(eps) of eq. 2.67: $C = [R^T s; R^T (s0 - E x s)] */
void tsg_plucker_to_joint(const double line[6], const double base[3], double eps, double out[6])
{
    double ce = cos(eps), se = sin(eps), m[3], exs[3];
    size_t k;
    cross3(base, line, exs);
    for (k = 0; k < 3; k++)
        m[k] = line[3 + k] - exs[k];
    out[0] = line[0];
    out[1] = ce * line[1] + se * line[2];
    out[2] = -se * line[1] + ce * line[2];
    out[3] = m[0];
    out[4] = ce * m[1] + se * m[2];
    out[5] = -se * m[1] + ce * m[2];
}

/* Adds t * (Pluecker line of the tie from the strut's end toward the other end)
   to the wrench wr (about the global origin). */
static tsg_status add_tie_wrench(const strut_geo *g, const tsg_tie *t, int from_first, double wr[6])
{
    const double *p1 = g[t->strut1].end[t->end1], *p2 = g[t->strut2].end[t->end2];
    double line[6], w;
    size_t k;
    tsg_status st;
    w = sqrt((p2[0] - p1[0]) * (p2[0] - p1[0]) + (p2[1] - p1[1]) * (p2[1] - p1[1]) +
             (p2[2] - p1[2]) * (p2[2] - p1[2]));
    st = from_first ? tsg_plucker(p1, p2, line) : tsg_plucker(p2, p1, line);
    if (st != TSG_OK)
        return st;
    for (k = 0; k < 6; k++)
        wr[k] += tsg_tie_tension(t, w) * line[k];
    return TSG_OK;
}

tsg_status tsg_newton3(const tsg_model *m, const double *lv, const double *q, double *max_dev,
                       double *rf, double *rm)
{
    strut_geo local[GEO_STACK_STRUTS], *g = geometry(m, q, local);
    const double lmax = tsg_model_longest(m);
    double dev = 0, wlocal[6 * GEO_STACK_STRUTS], *wall;
    size_t i, j;
    tsg_status st = TSG_OK;
    if (!g)
        return TSG_ENOMEM;
    /* tie forces at the struts' ends (Table 4.14's lines), in one pass over
       the ties: each strut's sum in tie order */
    wall = m->n <= GEO_STACK_STRUTS ? wlocal : malloc(6 * m->n * sizeof *wall);
    if (!wall) {
        geometry_free(m, g);
        return TSG_ENOMEM;
    }
    memset(wall, 0, 6 * m->n * sizeof *wall);
    for (i = 0; i < m->nties && st == TSG_OK; i++) {
        const tsg_tie *t = &m->ties[i];
        st = add_tie_wrench(g, t, 1, wall + 6 * t->strut1);
        if (st == TSG_OK)
            st = add_tie_wrench(g, t, 0, wall + 6 * t->strut2);
    }
    for (j = 0; j < m->n && st == TSG_OK; j++) {
        const double *qj = q + TSG_QPS * j, *v = lv + TSG_LV * j;
        const unsigned fx = m->fixed[j];
        double wr[6] = { 0 }, E[3] = { qj[TSG_Q_A], qj[TSG_Q_B], 0 }, s[3], c[6];
        double ce = g[j].ce, se = g[j].se, tmp[3];
        double axis_y[3] = { 0, ce, se }, axis_z[3] = { 0, -se, ce }, mr[3];
        size_t k;
        memcpy(wr, wall + 6 * j, sizeof wr);
        /* external forces: sum [F_k; (E + l_k s) x F_k] = [F; E x F + s x G] */
        s[0] = g[j].sb, s[1] = -g[j].se * g[j].cb, s[2] = g[j].ce * g[j].cb;
        for (k = 0; k < 3; k++)
            wr[k] += v[TSG_LV_F + k];
        cross3(E, v + TSG_LV_F, tmp);
        for (k = 0; k < 3; k++)
            wr[3 + k] += tmp[k];
        cross3(s, v + TSG_LV_G, tmp);
        for (k = 0; k < 3; k++)
            wr[3 + k] += tmp[k];
        /* external moments along the joint axes (eqs. 2.69-2.71) */
        wr[3] += v[TSG_LV_MEPS];
        for (k = 0; k < 3; k++)
            wr[3 + k] += v[TSG_LV_MBETA] * axis_y[k];
        /* in the joint frame C (eq. 2.74): rows 4 and 5 vanish at equilibrium;
           a force counts in the residual's units (tsg_residual), times the
           longest strut */
        tsg_plucker_to_joint(wr, E, qj[TSG_Q_EPS], c);
        if (!(fx & TSG_FIX_A))
            dev = fmax(dev, lmax * fabs(wr[0]));
        if (!(fx & TSG_FIX_B))
            dev = fmax(dev, lmax * fabs(wr[1]));
        if (!(fx & TSG_FIX_EPS))
            dev = fmax(dev, fabs(c[3]));
        if (!(fx & TSG_FIX_BETA))
            dev = fmax(dev, fabs(c[4]));
        /* reactions: what the support carries, opposite to the applied wrench */
        if (rf) {
            rf[3 * j] = (fx & TSG_FIX_A) ? -wr[0] : 0;
            rf[3 * j + 1] = (fx & TSG_FIX_B) ? -wr[1] : 0;
            rf[3 * j + 2] = -wr[2];
        }
        if (rm) {
            for (k = 0; k < 3; k++) {
                mr[k] = -c[5] * axis_z[k];
                if (fx & TSG_FIX_EPS)
                    mr[k] -= (k == 0) * c[3];
                if (fx & TSG_FIX_BETA)
                    mr[k] -= c[4] * axis_y[k];
                rm[3 * j + k] = mr[k];
            }
        }
    }
    geometry_free(m, g);
    if (wall != wlocal)
        free(wall);
    if (st != TSG_OK)
        return st;
    if (max_dev)
        *max_dev = dev;
    return TSG_OK;
}

unsigned tsg_rigid_modes(const tsg_model *m, const double *lv, double tol)
{
    /* forces count times the longest strut, as moments, so that the test
       does not depend on the units (tsg_residual) */
    const double lmax = tsg_model_longest(m);
    double big = 0, sx = 0, sy = 0, horiz = 0;
    unsigned all_fixed = 0, mask = 0;
    size_t j;
    int k;
    for (j = 0; j < m->n; j++) {
        const double *v = lv + TSG_LV * j;
        for (k = 0; k < TSG_LV; k++)
            big = fmax(big, fabs(v[k]) * (k >= TSG_LV_F && k < TSG_LV_F + 3 ? lmax : 1.0));
        sx += v[TSG_LV_F];
        sy += v[TSG_LV_F + 1];
        horiz = fmax(horiz, fmax3(lmax * fabs(v[TSG_LV_F]), lmax * fabs(v[TSG_LV_F + 1]),
                                  fmax3(fabs(v[TSG_LV_G]), fabs(v[TSG_LV_G + 1]),
                                        fmax(fabs(v[TSG_LV_MEPS]), fabs(v[TSG_LV_MBETA])))));
        all_fixed |= m->fixed[j];
        /* a slot (finite bound) holds its base like a fixed coordinate */
        if (isfinite(m->lo[TSG_QPS * j + TSG_Q_A]) || isfinite(m->hi[TSG_QPS * j + TSG_Q_A]))
            all_fixed |= TSG_FIX_A;
        if (isfinite(m->lo[TSG_QPS * j + TSG_Q_B]) || isfinite(m->hi[TSG_QPS * j + TSG_Q_B]))
            all_fixed |= TSG_FIX_B;
    }
    if (!(all_fixed & TSG_FIX_A) && lmax * fabs(sx) <= tol * big)
        mask |= 1u;
    if (!(all_fixed & TSG_FIX_B) && lmax * fabs(sy) <= tol * big)
        mask |= 2u;
    if (!all_fixed && horiz <= tol * big)
        mask |= 4u;
    return mask;
}

void tsg_rigid_tangents(const tsg_model *m, const double *q, unsigned mask, double *T)
{
    size_t nq = TSG_QPS * m->n, j, col = 0, k = 0;
    unsigned b;
    for (b = mask; b; b >>= 1)
        k += b & 1u;
    memset(T, 0, nq * k * sizeof *T);
    for (b = 0; b < 3; b++) {
        if (!(mask & (1u << b)))
            continue;
        for (j = 0; j < m->n; j++) {
            double *row = T + TSG_QPS * j * k + col;
            const double *qj = q + TSG_QPS * j;
            if (b < 2) {
                row[(b == 0 ? TSG_Q_A : TSG_Q_B) * k] = 1;
            } else {
                /* rotation about z: dE = e_z x E, ds = e_z x s, and
                   (deps, dbeta) from ds = s_eps deps + s_beta dbeta, where
                   s_eps and s_beta are orthogonal, |s_eps| = cos beta, |s_beta| = 1 */
                double se = sin(qj[TSG_Q_EPS]), ce = cos(qj[TSG_Q_EPS]);
                double sb = sin(qj[TSG_Q_BETA]), cb = cos(qj[TSG_Q_BETA]);
                double s[3] = { sb, -se * cb, ce * cb }, ds[3] = { -s[1], s[0], 0 };
                double s_e[3] = { 0, -ce * cb, -se * cb }, s_b[3] = { cb, se * sb, -ce * sb };
                row[TSG_Q_A * k] = -qj[TSG_Q_B];
                row[TSG_Q_B * k] = qj[TSG_Q_A];
                row[TSG_Q_EPS * k] = cb != 0 ? dot3(ds, s_e) / (cb * cb) : 0;
                row[TSG_Q_BETA * k] = dot3(ds, s_b);
            }
        }
        col++;
    }
}

/* The tangents of tsg_rigid_tangents, with the rotation (when all three
   motions are there) taken about the bases' centroid and divided by the
   longest strut: columns of one unit, free of the origin.  Adding multiples
   of the translations to the rotation's column and scaling it leaves every
   determinant of k of its rows the same up to one factor, common to all. */
static void invariant_tangents(const tsg_model *m, const double *q, unsigned mask, double *T)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n;
    double cx = 0, cy = 0, lmax = tsg_model_longest(m);
    size_t i, j;
    tsg_rigid_tangents(m, q, mask, T);
    if (mask != 7u || !(lmax > 0))
        return;
    for (j = 0; j < n; j++)
        cx += q[TSG_QPS * j + TSG_Q_A] / (double)n, cy += q[TSG_QPS * j + TSG_Q_B] / (double)n;
    for (i = 0; i < nq; i++)
        T[i * 3 + 2] = (T[i * 3 + 2] + cy * T[i * 3] - cx * T[i * 3 + 1]) / lmax;
}

/* Complete-pivoting elimination on the rows of the tangent matrix T (nq x
   k, from tsg_rigid_tangents; overwritten) that belong to base coordinates
   (a, b), which every rigid motion moves: the k rows chosen into gauge, in
   increasing order.  Returns k, or 0 if degenerate (a pivot within
   round-off of its column's largest base entry). */
static size_t pivot_rows(size_t nq, size_t k, double *T, size_t gauge[3])
{
    size_t used_cols = 0, g, i, c;
    double colmax[3];
    /* each column's largest base entry before the elimination: a pivot that
       round-off could make (a few units in the last place of it) is zero */
    for (c = 0; c < k; c++) {
        colmax[c] = 0;
        for (i = 0; i < nq; i++)
            if (i % TSG_QPS <= TSG_Q_B)
                colmax[c] = fmax(colmax[c], fabs(T[i * k + c]));
    }
    for (g = 0; g < k; g++) {
        double best = 0;
        size_t bi = 0, bc = 0;
        for (i = 0; i < nq; i++) {
            if (i % TSG_QPS > TSG_Q_B)
                continue;
            for (c = 0; c < k; c++)
                if (!(used_cols & (1u << c)) && fabs(T[i * k + c]) > best)
                    best = fabs(T[i * k + c]), bi = i, bc = c;
        }
        if (!(best > (double)nq * DBL_EPSILON * colmax[bc]))
            return 0;
        gauge[g] = bi;
        used_cols |= 1u << bc;
        /* eliminate column bc from the other rows */
        for (i = 0; i < nq; i++) {
            double f;
            if (i == bi)
                continue;
            f = T[i * k + bc] / T[bi * k + bc];
            for (c = 0; c < k; c++)
                T[i * k + c] -= f * T[bi * k + c];
        }
        for (c = 0; c < k; c++)
            T[bi * k + c] = 0;
    }
    /* in coordinate order, for the reader of the output */
    for (g = 1; g < k; g++)
        for (i = g; i > 0 && gauge[i - 1] > gauge[i]; i--) {
            size_t tmp = gauge[i];
            gauge[i] = gauge[i - 1];
            gauge[i - 1] = tmp;
        }
    return k;
}

static size_t mode_count(unsigned mask)
{
    size_t k = 0;
    for (; mask; mask >>= 1)
        k += mask & 1u;
    return k;
}

size_t tsg_rigid_gauge(const tsg_model *m, const double *q, unsigned mask, double *T,
                       size_t gauge[3])
{
    const size_t k = mode_count(mask);
    if (k == 0)
        return 0;
    tsg_rigid_tangents(m, q, mask, T);
    return pivot_rows(TSG_QPS * tsg_model_nstruts(m), k, T, gauge);
}

/* The determinant of the rows `rows` (k of them) of the nq x k matrix T. */
static double rows_det(const double *T, size_t k, const size_t *rows)
{
    const double *r0 = T + rows[0] * k, *r1, *r2;
    if (k == 1)
        return r0[0];
    r1 = T + rows[1] * k;
    if (k == 2)
        return r0[0] * r1[1] - r0[1] * r1[0];
    r2 = T + rows[2] * k;
    return r0[0] * (r1[1] * r2[2] - r1[2] * r2[1]) - r0[1] * (r1[0] * r2[2] - r1[2] * r2[0]) +
           r0[2] * (r1[0] * r2[1] - r1[1] * r2[0]);
}

double tsg_rigid_gauge_quality(const tsg_model *m, const double *q, unsigned mask,
                               const size_t *gauge, size_t ng, double *T)
{
    const size_t k = mode_count(mask), nq = TSG_QPS * tsg_model_nstruts(m);
    size_t best[3], nb;
    double held, top;
    if (k == 0)
        return 1;
    if (ng != k)
        return 0;
    /* the best choice by complete pivoting on tangents free of the origin
       and of the unit of length, so that the ratio is too */
    invariant_tangents(m, q, mask, T);
    nb = pivot_rows(nq, k, T, best);
    invariant_tangents(m, q, mask, T);
    held = fabs(rows_det(T, k, gauge));
    if (nb != k)
        return 0; /* no coordinates fix these motions at q */
    top = fmax(fabs(rows_det(T, k, best)), held);
    return held / top;
}

struct tsg_stab_ws {
    size_t nq, nf;
    size_t *free_idx;
    double *H;       /* nq x nq */
    double *ework;   /* tsg_energy_work's frames */
    double *Hf;      /* nf x nf */
    double *T;       /* nq x 3 */
    double *Tf;      /* nf x nf: rigid tangents and active rows, free coords */
    double *tmp;     /* nf x nf */
    double *tau;     /* nf */
    double *L, *Li;  /* nf x nf: the metric's Cholesky factor and its inverse
                       on the coordinates classified (metric_factors) */
    size_t *b0, *b1; /* nf: each coordinate's strut block [b0, b1) there */
    double *negmult; /* constraints: -mult */
    size_t ncons_max;
    size_t *swap;       /* nf: LDL^T pivoting (tsg_stability_inertia) */
    unsigned char *blk; /* nf */
};

tsg_stab_ws *tsg_stab_ws_alloc(const tsg_model *m)
{
    tsg_stab_ws *w = calloc(1, sizeof *w);
    size_t nf;
    if (!w)
        return NULL;
    w->nq = TSG_QPS * m->n;
    w->nf = nf = tsg_model_nfree(m);
    w->free_idx = malloc((nf ? nf : 1) * sizeof *w->free_idx);
    w->H = malloc(w->nq * w->nq * sizeof *w->H);
    w->ework = malloc((tsg_energy_work_size(m) ? tsg_energy_work_size(m) : 1) * sizeof *w->ework);
    w->Hf = malloc((nf ? nf * nf : 1) * sizeof *w->Hf);
    w->T = malloc(w->nq * 3 * sizeof *w->T);
    w->Tf = malloc((nf ? nf * nf : 1) * sizeof *w->Tf);
    /* nf x nf, and the 3 nf of tsg_symm_eigenvalues */
    w->tmp = malloc((nf * nf > 3 * nf ? nf * nf : 3 * nf + 1) * sizeof *w->tmp);
    w->tau = malloc((nf ? nf : 1) * sizeof *w->tau);
    w->L = malloc((nf ? nf * nf : 1) * sizeof *w->L);
    w->Li = malloc((nf ? nf * nf : 1) * sizeof *w->Li);
    w->b0 = malloc((nf ? nf : 1) * sizeof *w->b0);
    w->b1 = malloc((nf ? nf : 1) * sizeof *w->b1);
    w->ncons_max = tsg_constraints_count(m, TSG_CON_TENSION | TSG_CON_GROUND);
    w->negmult = malloc((w->ncons_max ? w->ncons_max : 1) * sizeof *w->negmult);
    w->swap = malloc((nf ? nf : 1) * sizeof *w->swap);
    w->blk = malloc(nf ? nf : 1);
    if (!w->free_idx || !w->H || !w->ework || !w->Hf || !w->T || !w->Tf || !w->tmp || !w->tau ||
        !w->L || !w->Li || !w->b0 || !w->b1 || !w->negmult || !w->swap || !w->blk) {
        tsg_stab_ws_free(w);
        return NULL;
    }
    tsg_model_active(m, NULL, 0, NULL, w->free_idx);
    return w;
}

void tsg_stab_ws_free(tsg_stab_ws *w)
{
    if (!w)
        return;
    free(w->free_idx);
    free(w->H);
    free(w->ework);
    free(w->Hf);
    free(w->T);
    free(w->Tf);
    free(w->tmp);
    free(w->tau);
    free(w->L);
    free(w->Li);
    free(w->b0);
    free(w->b1);
    free(w->negmult);
    free(w->swap);
    free(w->blk);
    free(w);
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

tsg_status tsg_stability(const tsg_model *m, const double *lv, const double *q, unsigned rigid,
                         double eig_tol, tsg_stab_ws *w, double *eig, size_t *neig,
                         tsg_stab_class *cls, size_t *index)
{
    return tsg_stability_constrained(m, lv, q, rigid, 0, NULL, NULL, 0, eig_tol, w, eig, neig, cls,
                                     index);
}

/* The class of nr values (eigenvalues or pivots) of which nneg are
   negative and nzero zero. */
tsg_stab_class tsg_stab_class_of(size_t nneg, size_t nzero, size_t nr)
{
    return nzero        ? TSG_STAB_SINGULAR
           : nneg == 0  ? TSG_STAB_MINIMUM
           : nneg == nr ? TSG_STAB_MAXIMUM
                        : TSG_STAB_SADDLE;
}

int tsg_joint_at_pole(const double *q, size_t j)
{
    const double cb = cos(q[TSG_QPS * j + TSG_Q_BETA]);
    return cb * cb < DBL_EPSILON;
}

/* tsg_motion_metric with the longest strut lmax given: the callers that
   take every strut in turn find it once (tsg_model_longest is O(n), and
   per strut it made the stability's metric O(n^2)). */
static int motion_metric(const tsg_model *m, const double *q, size_t j, unsigned mask, double lmax,
                         double *L, double *Li)
{
    const double *qj = q + TSG_QPS * j, Ls = m->length[j];
    const double se = sin(qj[TSG_Q_EPS]), ce = cos(qj[TSG_Q_EPS]);
    const double sb = sin(qj[TSG_Q_BETA]), cb = cos(qj[TSG_Q_BETA]);
    /* dA/dq and dE/dq, rows a, b, eps, beta (docs/model.md: the top A = E + Ls s,
       s = (sin beta, -sin eps cos beta, cos eps cos beta), E = (a, b, 0)) */
    const double dA[4][3] = { { 1, 0, 0 },
                              { 0, 1, 0 },
                              { 0, -Ls * ce * cb, -Ls * se * cb },
                              { Ls * cb, Ls * se * sb, -Ls * ce * sb } };
    const double dE[4][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 0 }, { 0, 0, 0 } };
    const double floor_ = DBL_EPSILON * Ls * Ls / (lmax * lmax);
    double G[16];
    size_t c[4], f = 0, a, b, k;
    for (k = 0; k < TSG_QPS; k++)
        if (mask & (1u << k))
            c[f++] = k;
    for (a = 0; a < f; a++)
        for (b = 0; b < f; b++) {
            double sum = 0;
            for (k = 0; k < 3; k++)
                sum += dE[c[a]][k] * dE[c[b]][k] + dA[c[a]][k] * dA[c[b]][k];
            G[a * f + b] = sum / (lmax * lmax);
        }
    /* Cholesky, then the inverse of the lower factor */
    memset(L, 0, f * f * sizeof *L);
    memset(Li, 0, f * f * sizeof *Li);
    for (a = 0; a < f; a++)
        for (b = 0; b <= a; b++) {
            double sum = G[a * f + b];
            for (k = 0; k < b; k++)
                sum -= L[a * f + k] * L[b * f + k];
            if (a == b) {
                if (!(sum > 0) && !(G[a * f + a] > 0))
                    return -1;
                L[a * f + a] = sqrt(fmax(sum, floor_));
            } else {
                L[a * f + b] = sum / L[b * f + b];
            }
        }
    for (b = 0; b < f; b++)
        for (a = b; a < f; a++) {
            double sum = a == b ? 1 : 0;
            for (k = b; k < a; k++)
                sum -= L[a * f + k] * Li[k * f + b];
            Li[a * f + b] = sum / L[a * f + a];
        }
    return (int)f;
}

int tsg_motion_metric(const tsg_model *m, const double *q, size_t j, unsigned mask, double *L,
                      double *Li)
{
    return motion_metric(m, q, j, mask, tsg_model_longest(m), L, Li);
}

int tsg_motion_metric_on(const tsg_model *m, const double *q, const size_t *idx, size_t ni,
                         double *L, double *Li)
{
    const double lmax = tsg_model_longest(m);
    size_t i0 = 0;
    if (L)
        memset(L, 0, ni * ni * sizeof *L);
    memset(Li, 0, ni * ni * sizeof *Li);
    while (i0 < ni) {
        const size_t j = idx[i0] / TSG_QPS;
        double Lb[16], Lib[16];
        unsigned mask = 0;
        size_t f = 0, a, b;
        while (i0 + f < ni && idx[i0 + f] / TSG_QPS == j)
            mask |= 1u << (idx[i0 + f] % TSG_QPS), f++;
        if (motion_metric(m, q, j, mask, lmax, Lb, Lib) < 0)
            return -1;
        for (a = 0; a < f; a++)
            for (b = 0; b < f; b++) {
                if (L)
                    L[(i0 + a) * ni + i0 + b] = Lb[a * f + b];
                Li[(i0 + a) * ni + i0 + b] = Lib[a * f + b];
            }
        i0 += f;
    }
    return 0;
}

/* tsg_motion_metric_on for the coordinates idx[0..ni) into w->L and w->Li,
   with each coordinate's strut block [b0, b1) into w->b0, w->b1.  Returns
   0 if a pivot is not positive (a state that is not finite). */
static int metric_factors(const tsg_model *m, const double *q, const size_t *idx, size_t ni,
                          tsg_stab_ws *w)
{
    size_t i0, i1, i;
    if (tsg_motion_metric_on(m, q, idx, ni, w->L, w->Li) < 0)
        return 0;
    for (i0 = 0; i0 < ni; i0 = i1) {
        for (i1 = i0; i1 < ni && idx[i1] / TSG_QPS == idx[i0] / TSG_QPS; i1++)
            ;
        for (i = i0; i < i1; i++)
            w->b0[i] = i0, w->b1[i] = i1;
    }
    return 1;
}

void tsg_motion_congruence(const double *Li, const size_t *idx, size_t ni, const double *H,
                           size_t nq, double *tmp, double *Hs)
{
    size_t a, b, k, s0;
    /* tmp = L^-1 H (L^-1's row a has entries from its strut's first
       coordinate s0 to a), then Hs = tmp L^-T, both triangles */
    for (a = 0, s0 = 0; a < ni; a++) {
        if (idx[a] / TSG_QPS != idx[s0] / TSG_QPS)
            s0 = a;
        for (b = 0; b < ni; b++) {
            double sum = 0;
            for (k = s0; k <= a; k++)
                sum += Li[a * ni + k] * H[idx[k] * nq + idx[b]];
            tmp[a * ni + b] = sum;
        }
    }
    for (b = 0, s0 = 0; b < ni; b++) {
        if (idx[b] / TSG_QPS != idx[s0] / TSG_QPS)
            s0 = b;
        for (a = b; a < ni; a++) {
            double sum = 0;
            for (k = s0; k <= b; k++)
                sum += tmp[a * ni + k] * Li[b * ni + k];
            Hs[a * ni + b] = Hs[b * ni + a] = sum;
        }
    }
}

double tsg_stab_zero(double eig_tol, double escale, double vmax, size_t nv)
{
    return eig_tol * escale + (double)nv * DBL_EPSILON * vmax;
}

tsg_stab_class tsg_stab_classify(const double *v, size_t nr, double eig_tol, double escale,
                                 size_t *index, size_t *nzero)
{
    double big = 0, zero;
    size_t a, nneg = 0, nz = 0;
    for (a = 0; a < nr; a++)
        big = tsg_max(big, fabs(v[a]));
    zero = tsg_stab_zero(eig_tol, escale, big, nr);
    for (a = 0; a < nr; a++) {
        if (fabs(v[a]) <= zero)
            nz++;
        else if (v[a] < 0)
            nneg++;
    }
    *index = nneg;
    if (nzero)
        *nzero = nz;
    return tsg_stab_class_of(nneg, nz, nr);
}

tsg_status tsg_stability_inertia(const tsg_model *m, const double *lv, const double *q,
                                 unsigned rigid, double eig_tol, tsg_stab_ws *w,
                                 tsg_stab_class *cls, size_t *index)
{
    const size_t nf = w->nf;
    size_t gauge[3], ng = 0, nr;
    const tsg_ldlt_piv piv = { w->swap, w->blk };
    double escale = 0;
    tsg_status st;
    *index = 0;
    *cls = TSG_STAB_UNKNOWN;
    if (rigid) {
        ng = tsg_rigid_gauge(m, q, rigid, w->T, gauge);
        if (ng == 0)
            return TSG_ESINGULAR;
    }
    if (nf <= ng)
        return TSG_OK;
    st = tsg_energy_work(m, lv, q, w->ework, NULL, NULL, w->H);
    if (st == TSG_OK)
        st = tsg_stab_energy(m, lv, q, &escale);
    if (st != TSG_OK)
        return st;
    /* the free coordinates less the gauge, listed in w->swap until the
       factorisation needs it */
    nr = tsg_model_active(m, gauge, ng, NULL, w->swap);
    /* in the metric of their motions: the same inertia, pivots in energies */
    if (!metric_factors(m, q, w->swap, nr, w))
        return TSG_EDOMAIN;
    tsg_motion_congruence(w->Li, w->swap, nr, w->H, w->nq, w->tmp, w->Hf);
    tsg_ldlt_factor(w->Hf, nr, piv);
    tsg_ldlt_pivots(w->Hf, nr, piv, w->tau);
    *cls = tsg_stab_classify(w->tau, nr, eig_tol, escale, index, NULL);
    return TSG_OK;
}

/* The sparse counterpart of tsg_stability_inertia for large structures
   (src/linalg/sparse.h): Sylvester's law of inertia on CHOLMOD's LDL^T of the
   Hessian with the same gauge held, in the metric of the motions of the
   coordinates it moves. */
tsg_status tsg_sparse_stability(const tsg_model *m, const double *lv, const double *q,
                                unsigned rigid, double eig_tol, tsg_sparse_hessian *h,
                                tsg_sparse_factor *f, double *T, unsigned char *mask,
                                tsg_stab_class *cls, size_t *index)
{
    const size_t n = m->n;
    const double lmax = tsg_model_longest(m);
    size_t gauge[3], ng = 0, nr = 0, j, c;
    double pmin = 0, pmax = 0, escale = 0, *B = NULL;
    tsg_status st;
    *index = 0;
    *cls = TSG_STAB_UNKNOWN;
    if (rigid) {
        ng = tsg_rigid_gauge(m, q, rigid, T, gauge);
        if (ng == 0)
            return TSG_ESINGULAR;
    }
    nr = tsg_model_active(m, gauge, ng, mask, NULL);
    if (nr == 0)
        return TSG_OK;
    st = tsg_sparse_assemble(m, lv, q, h, NULL, NULL);
    if (st == TSG_OK)
        st = tsg_stab_energy(m, lv, q, &escale);
    if (st == TSG_OK && !(B = malloc(16 * n * sizeof *B)))
        st = TSG_ENOMEM;
    for (j = 0; st == TSG_OK && j < n; j++) {
        /* each strut's block of L^-1 on its moved coordinates, the unit
           on the others (which the factorisation leaves out) */
        double L[16], Li[16], *Bj = B + 16 * j;
        size_t cc[4], k = 0, a, b;
        unsigned bits = 0;
        for (c = 0; c < TSG_QPS; c++)
            if (mask[TSG_QPS * j + c])
                bits |= 1u << c, cc[k++] = c;
        if (motion_metric(m, q, j, bits, lmax, L, Li) < 0) {
            st = TSG_EDOMAIN;
            break;
        }
        for (a = 0; a < 16; a++)
            Bj[a] = (a % 5 == 0 && !mask[TSG_QPS * j + a / 4]) ? 1.0 : 0.0;
        for (a = 0; a < k; a++)
            for (b = 0; b < k; b++)
                Bj[cc[a] * 4 + cc[b]] = Li[a * k + b];
    }
    if (st == TSG_OK) {
        /* L^-1 H L^-T: the same inertia, pivots in energies */
        tsg_sparse_congruence_blocks(h, B);
        st = tsg_sparse_factorise(f, &h->lower, mask, 0, NULL, &pmin, &pmax);
    }
    free(B);
    return tsg_sparse_class(f, st, pmin, pmax, eig_tol, escale, nr, cls, index);
}

tsg_status tsg_sparse_class(const tsg_sparse_factor *f, tsg_status st, double pmin, double pmax,
                            double eig_tol, double escale, size_t nr, tsg_stab_class *cls,
                            size_t *index)
{
    size_t neg = 0, zero = 0;
    if (st == TSG_ESINGULAR || (st == TSG_OK && !(pmin > 0))) {
        *cls = TSG_STAB_SINGULAR; /* a zero matrix, or an exactly zero pivot */
        return TSG_OK;
    }
    if (st != TSG_OK)
        return st;
    /* pmax, the largest |pivot|, is the max |d| of tsg_sparse_inertia's
       relative test */
    tsg_sparse_inertia(f, tsg_stab_zero(eig_tol, escale, pmax, nr) / pmax, &neg, &zero);
    *index = neg;
    *cls = tsg_stab_class_of(neg, zero, nr);
    return TSG_OK;
}

/* The common part of tsg_stability_constrained and tsg_stability_descent:
   the Hessian of the Lagrangian Pi - sum mult_k g_k in the metric of the
   motions on the free coordinates, u = L^T dq (w->Hf = L^-1 H L^-T, nf x
   nf), and the kc = k + nactive directions to remove there (w->Tf, nf x
   kc): the k rigid tangents L^T t, then the active constraint gradients
   L^-1 grad g.  *kc and the state's energy scale *escale
   (tsg_stab_energy).  TSG_OK with *kc >= nf when no direction is left. */
static tsg_status constrained_setup(const tsg_model *m, const double *lv, const double *q,
                                    unsigned rigid, unsigned flags, const double *mult,
                                    const double *rows, size_t nactive, tsg_stab_ws *w, size_t *kc,
                                    double *escale)
{
    const size_t nf = w->nf, nq = w->nq;
    size_t k = 0, a, c, i;
    unsigned bits;
    tsg_status st;
    for (bits = rigid; bits; bits >>= 1)
        k += bits & 1u;
    *kc = k + nactive;
    *escale = 0;
    if (nf == 0 || *kc >= nf)
        return TSG_OK;
    st = tsg_energy_work(m, lv, q, w->ework, NULL, NULL, w->H);
    if (st == TSG_OK)
        st = tsg_stab_energy(m, lv, q, escale);
    if (st != TSG_OK)
        return st;
    if (mult && flags) {
        /* Hessian of the Lagrangian Pi - sum mult_k g_k */
        size_t nc = tsg_constraints_count(m, flags);
        if (nc > w->ncons_max)
            return TSG_EINVAL;
        for (c = 0; c < nc; c++)
            w->negmult[c] = -mult[c];
        st = tsg_constraints_hessian(m, flags, q, w->negmult, w->H);
        if (st != TSG_OK)
            return st;
    }
    if (!metric_factors(m, q, w->free_idx, nf, w))
        return TSG_EDOMAIN;
    tsg_motion_congruence(w->Li, w->free_idx, nf, w->H, nq, w->tmp, w->Hf);
    if (k > 0)
        tsg_rigid_tangents(m, q, rigid, w->T);
    for (a = 0; a < nf; a++) {
        for (c = 0; c < k; c++) {
            double sum = 0;
            for (i = a; i < w->b1[a]; i++)
                sum += w->L[i * nf + a] * w->T[w->free_idx[i] * k + c];
            w->Tf[a * *kc + c] = sum;
        }
        for (c = 0; c < nactive; c++) {
            double sum = 0;
            for (i = w->b0[a]; i <= a; i++)
                sum += w->Li[a * nf + i] * rows[c * nq + w->free_idx[i]];
            w->Tf[a * *kc + k + c] = sum;
        }
    }
    return TSG_OK;
}

tsg_status tsg_stability_constrained(const tsg_model *m, const double *lv, const double *q,
                                     unsigned rigid, unsigned flags, const double *mult,
                                     const double *rows, size_t nactive, double eig_tol,
                                     tsg_stab_ws *w, double *eig, size_t *neig, tsg_stab_class *cls,
                                     size_t *index)
{
    const size_t nf = w->nf;
    size_t kc, nr, a, b;
    double escale;
    tsg_status st;
    *neig = 0;
    *index = 0;
    *cls = TSG_STAB_UNKNOWN;
    st = constrained_setup(m, lv, q, rigid, flags, mult, rows, nactive, w, &kc, &escale);
    if (st != TSG_OK || kc >= nf)
        return st;
    nr = nf - kc;
    if (kc > 0) {
        /* Q of the Householder QR of the kc directions to remove: its first
           kc columns span them, the others their complement Z2; Hr = Z2^T
           Hf Z2 is the trailing nr x nr block of Q^T Hf Q
           (tsg_project_out). */
        tsg_project_out(w->Hf, nf, w->Tf, kc, w->tmp);
        /* trailing block, symmetrised against round-off, packed nr x nr */
        for (a = 0; a < nr; a++)
            for (b = 0; b < nr; b++)
                w->tmp[a * nr + b] =
                    0.5 * (w->Hf[(kc + a) * nf + kc + b] + w->Hf[(kc + b) * nf + kc + a]);
        memcpy(w->Hf, w->tmp, nr * nr * sizeof *w->Hf);
    }
    if (tsg_symm_eigenvalues(w->Hf, nr, w->tmp, eig) != 0)
        return TSG_ESINGULAR;
    qsort(eig, nr, sizeof *eig, cmp_double);
    *neig = nr;
    *cls = tsg_stab_classify(eig, nr, eig_tol, escale, index, NULL);
    return TSG_OK;
}

tsg_status tsg_stability_descent(const tsg_model *m, const double *lv, const double *q,
                                 unsigned rigid, unsigned flags, const double *mult,
                                 const double *rows, size_t nactive, tsg_stab_ws *w, double *dq,
                                 double *curvature)
{
    const size_t nf = w->nf, nq = w->nq;
    size_t kc, nr, a, b, i;
    double escale, *Q = NULL, *Mz = NULL, *Hr = NULL, *V = NULL, *e = NULL, *qrtau = NULL;
    tsg_eigen_ws *ew = NULL;
    tsg_status st;
    memset(dq, 0, nq * sizeof *dq);
    *curvature = NAN;
    st = constrained_setup(m, lv, q, rigid, flags, mult, rows, nactive, w, &kc, &escale);
    if (st != TSG_OK)
        return st;
    if (kc >= nf)
        return TSG_ESINGULAR; /* no direction keeps the constraints */
    nr = nf - kc;
    Q = malloc(nf * nf * sizeof *Q);
    Mz = malloc(nf * nr * sizeof *Mz);
    Hr = malloc(nr * nr * sizeof *Hr);
    V = malloc(nr * nr * sizeof *V);
    e = malloc(nr * sizeof *e);
    ew = tsg_eigen_ws_alloc(nr);
    qrtau = kc ? malloc((kc < nf ? kc : nf) * sizeof *qrtau) : NULL;
    st = TSG_ENOMEM;
    if (!Q || !Mz || !Hr || !V || !e || !ew || (kc && !qrtau))
        goto out;
    /* Z: the last nr columns of Q of the QR of the directions to remove
       (the identity if there are none) */
    st = TSG_ESINGULAR;
    if (kc) {
        if (tsg_qr(w->Tf, nf, kc, qrtau, Q, w->tmp) != 0)
            goto out;
    } else {
        for (i = 0; i < nf * nf; i++)
            Q[i] = i % (nf + 1) == 0;
    }
    /* Hr = Z^T Hf Z (symmetrised), its least eigenvalue and eigenvector y */
    for (i = 0; i < nf; i++)
        for (a = 0; a < nr; a++) {
            double sum = 0;
            for (b = 0; b < nf; b++)
                sum += w->Hf[i * nf + b] * Q[b * nf + kc + a];
            Mz[i * nr + a] = sum;
        }
    for (a = 0; a < nr; a++)
        for (b = 0; b <= a; b++) {
            double s1 = 0, s2 = 0;
            for (i = 0; i < nf; i++) {
                s1 += Q[i * nf + kc + a] * Mz[i * nr + b];
                s2 += Q[i * nf + kc + b] * Mz[i * nr + a];
            }
            Hr[a * nr + b] = Hr[b * nr + a] = 0.5 * (s1 + s2);
        }
    if (tsg_symm_eigen(Hr, nr, e, V, ew) != 0)
        goto out;
    *curvature = e[0];
    /* u = Z y in the metric's coordinates (into Mz's first column), then
       dq = L^-T u on the free coordinates */
    for (i = 0; i < nf; i++) {
        double sum = 0;
        for (a = 0; a < nr; a++)
            sum += Q[i * nf + kc + a] * V[a * nr];
        Mz[i * nr] = sum;
    }
    for (i = 0; i < nf; i++) {
        double sum = 0;
        for (a = i; a < w->b1[i]; a++)
            sum += w->Li[a * nf + i] * Mz[a * nr];
        dq[w->free_idx[i]] = sum;
    }
    st = TSG_OK;
out:
    free(Q);
    free(Mz);
    free(Hr);
    free(V);
    free(e);
    free(qrtau);
    tsg_eigen_ws_free(ew);
    return st;
}
