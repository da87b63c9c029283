/* SPDX-License-Identifier: MIT */
/* The structure model and its geometry: struts, ties, loads, fixed
   coordinates, the anti-prism generator (eqs. 3.8-3.10) and the kinematics of
   eqs. 2.36-2.39, 3.6, 3.7. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"

tsg_model *tsg_model_alloc(size_t nstruts)
{
    tsg_model *m;
    if (nstruts == 0 || nstruts > ((size_t)-1) / (8 * sizeof(double)))
        return NULL;
    m = calloc(1, sizeof *m);
    if (!m)
        return NULL;
    m->n = nstruts;
    m->length = calloc(nstruts, sizeof *m->length);
    m->fixed = calloc(nstruts, sizeof *m->fixed);
    m->lo = malloc(TSG_QPS * nstruts * sizeof *m->lo);
    m->hi = malloc(TSG_QPS * nstruts * sizeof *m->hi);
    /* the nodes: base 2j (sliding on the floor), top 2j + 1 */
    m->nnodes = m->cap_nodes = 2 * nstruts;
    m->cap_struts = nstruts;
    m->x0 = calloc(3 * m->nnodes, sizeof *m->x0);
    m->support = calloc(m->nnodes, sizeof *m->support);
    m->strut_node = malloc(m->nnodes * sizeof *m->strut_node);
    if (!m->length || !m->fixed || !m->lo || !m->hi || !m->x0 || !m->support || !m->strut_node) {
        tsg_model_free(m);
        return NULL;
    }
    for (size_t i = 0; i < TSG_QPS * nstruts; i++)
        m->lo[i] = -HUGE_VAL, m->hi[i] = HUGE_VAL;
    for (size_t i = 0; i < m->nnodes; i++) {
        m->strut_node[i] = i;
        m->support[i] = i % 2 ? 0 : TSG_SUPPORT_Z;
    }
    return m;
}

void tsg_model_free(tsg_model *m)
{
    if (!m)
        return;
    free(m->length);
    free(m->fixed);
    free(m->lo);
    free(m->hi);
    free(m->ties);
    free(m->loads);
    free(m->x0);
    free(m->support);
    free(m->strut_node);
    free(m->tie_node);
    free(m->node_loads);
    free(m->bars);
    tsg_model_unfinalise(m);
    free(m);
}

tsg_status tsg_model_set_length(tsg_model *m, size_t strut, double length)
{
    if (!m || strut >= m->n || !isfinite(length) || length <= 0)
        return TSG_EINVAL;
    m->length[strut] = length;
    m->finalised = 0;
    return TSG_OK;
}

int tsg_grow(void **p, size_t *cap, size_t need, size_t size)
{
    void *q;
    size_t ncap;
    if (need <= *cap)
        return 1;
    ncap = *cap ? 2 * *cap : 8;
    while (ncap < need)
        ncap *= 2;
    q = realloc(*p, ncap * size);
    if (!q)
        return 0;
    *p = q;
    *cap = ncap;
    return 1;
}

tsg_status tsg_model_add_tie(tsg_model *m, const tsg_tie *t)
{
    if (!m || !t || t->strut1 >= m->n || t->strut2 >= m->n)
        return TSG_EINVAL;
    if ((t->end1 != TSG_BASE && t->end1 != TSG_TOP) || (t->end2 != TSG_BASE && t->end2 != TSG_TOP))
        return TSG_EINVAL;
    if (t->strut1 == t->strut2 && t->end1 == t->end2)
        return TSG_EINVAL;
    if (!isfinite(t->k) || t->k <= 0 || !isfinite(t->free_length) || t->free_length < 0 ||
        (t->kind != TSG_TIE_SPRING && t->kind != TSG_TIE_CABLE))
        return TSG_EINVAL;
    return tsg_model_append_tie(m, t, m->strut_node[2 * t->strut1 + (t->end1 == TSG_TOP)],
                                m->strut_node[2 * t->strut2 + (t->end2 == TSG_TOP)]);
}

tsg_status tsg_model_add_load(tsg_model *m, const tsg_load *l)
{
    if (!m || !l || l->strut >= m->n)
        return TSG_EINVAL;
    if (l->kind != TSG_LOAD_DEAD && l->kind != TSG_LOAD_TURNING)
        return TSG_EINVAL;
    if (!isfinite(l->force[0]) || !isfinite(l->force[1]) || !isfinite(l->force[2]) ||
        !isfinite(l->at) || l->at < 0 || !isfinite(l->moment_eps) || !isfinite(l->moment_beta) ||
        !isfinite(l->magnitude) || !isfinite(l->offset))
        return TSG_EINVAL;
    if (l->reference != TSG_BASE && l->reference != TSG_TOP)
        return TSG_EINVAL;
    if ((l->follow != TSG_FOLLOW_STEPS && l->follow != TSG_FOLLOW_CONTINUOUS) ||
        (l->kind == TSG_LOAD_DEAD && l->follow != TSG_FOLLOW_STEPS))
        return TSG_EINVAL;
    if (!tsg_grow((void **)&m->loads, &m->cap_loads, m->nloads + 1, sizeof *m->loads))
        return TSG_ENOMEM;
    m->loads[m->nloads++] = *l;
    m->finalised = 0;
    if (l->kind == TSG_LOAD_TURNING)
        m->nturning++;
    return TSG_OK;
}

tsg_status tsg_model_fix(tsg_model *m, size_t strut, unsigned coords)
{
    if (!m || strut >= m->n || (coords & ~(unsigned)TSG_FIX_ALL))
        return TSG_EINVAL;
    m->fixed[strut] |= coords;
    m->finalised = 0;
    return TSG_OK;
}

tsg_status tsg_model_set_tie_kind(tsg_model *m, size_t i, tsg_tie_kind kind)
{
    if (!m || i >= m->nties || (kind != TSG_TIE_SPRING && kind != TSG_TIE_CABLE))
        return TSG_EINVAL;
    m->ties[i].kind = kind;
    return TSG_OK;
}

tsg_status tsg_model_set_slot(tsg_model *m, size_t strut, double amin, double amax, double bmin,
                              double bmax)
{
    if (!m || m->general || strut >= m->n || isnan(amin) || isnan(amax) || isnan(bmin) ||
        isnan(bmax) || amin > amax || bmin > bmax)
        return TSG_EINVAL;
    m->lo[TSG_QPS * strut + TSG_Q_A] = amin, m->hi[TSG_QPS * strut + TSG_Q_A] = amax;
    m->lo[TSG_QPS * strut + TSG_Q_B] = bmin, m->hi[TSG_QPS * strut + TSG_Q_B] = bmax;
    return TSG_OK;
}

const double *tsg_model_lower(const tsg_model *m)
{
    return m->lo;
}
const double *tsg_model_upper(const tsg_model *m)
{
    return m->hi;
}

tsg_status tsg_model_from_prism(const tsg_prism *p, tsg_model **out)
{
    tsg_model *m;
    size_t j;
    tsg_status st = TSG_OK;
    if (!p || !out)
        return TSG_EINVAL;
    *out = NULL;
    if (p->n < 3 || !isfinite(p->strut_length) || p->strut_length <= 0)
        return TSG_EINVAL;
    m = tsg_model_alloc(p->n);
    if (!m)
        return TSG_ENOMEM;
    for (j = 0; j < p->n && st == TSG_OK; j++)
        st = tsg_model_set_length(m, j, p->strut_length);
    /* eqs. 3.8-3.10: T_j = A_j A_{j+1}, B_j = E_j E_{j+1}, L_j = A_j E_{j+1} */
    for (j = 0; j < p->n && st == TSG_OK; j++) {
        tsg_tie t;
        size_t next = (j + 1) % p->n;
        memset(&t, 0, sizeof t);
        snprintf(t.name, sizeof t.name, "T%zu", j + 1);
        t.strut1 = j, t.end1 = TSG_TOP, t.strut2 = next, t.end2 = TSG_TOP;
        t.k = p->k_top, t.free_length = p->free_top;
        st = tsg_model_add_tie(m, &t);
    }
    for (j = 0; j < p->n && st == TSG_OK; j++) {
        tsg_tie t;
        size_t next = (j + 1) % p->n;
        memset(&t, 0, sizeof t);
        snprintf(t.name, sizeof t.name, "B%zu", j + 1);
        t.strut1 = j, t.end1 = TSG_BASE, t.strut2 = next, t.end2 = TSG_BASE;
        t.k = p->k_bottom, t.free_length = p->free_bottom;
        st = tsg_model_add_tie(m, &t);
    }
    for (j = 0; j < p->n && st == TSG_OK; j++) {
        tsg_tie t;
        size_t next = (j + 1) % p->n;
        memset(&t, 0, sizeof t);
        snprintf(t.name, sizeof t.name, "L%zu", j + 1);
        t.strut1 = j, t.end1 = TSG_TOP, t.strut2 = next, t.end2 = TSG_BASE;
        t.k = p->k_lateral, t.free_length = p->free_lateral;
        st = tsg_model_add_tie(m, &t);
    }
    if (st != TSG_OK) {
        tsg_model_free(m);
        return st;
    }
    m->prism = *p;
    m->has_prism = 1;
    *out = m;
    return TSG_OK;
}

size_t tsg_model_nstruts(const tsg_model *m)
{
    return m->n;
}
size_t tsg_model_nties(const tsg_model *m)
{
    return m->nties;
}
size_t tsg_model_nloads(const tsg_model *m)
{
    return m->nloads;
}
size_t tsg_model_nfollower(const tsg_model *m)
{
    size_t i, k = 0;
    for (i = 0; i < m->nloads; i++)
        k += m->loads[i].kind == TSG_LOAD_TURNING && m->loads[i].follow == TSG_FOLLOW_CONTINUOUS;
    return k;
}
double tsg_model_length(const tsg_model *m, size_t j)
{
    return m->length[j];
}

double tsg_model_start_distance(const tsg_model *m, size_t a, size_t b)
{
    const double *p = m->x0 + 3 * a, *r = m->x0 + 3 * b;
    if (a >= m->nnodes || b >= m->nnodes)
        return 0;
    return sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                (r[2] - p[2]) * (r[2] - p[2]));
}

double tsg_model_longest(const tsg_model *m)
{
    double l = 0;
    size_t j;
    for (j = 0; j < m->n; j++)
        l = fmax(l, m->length[j]);
    if (l == 0 && m->general) {
        /* a structure of nodes without rigid struts (a cable net): the
           longest tie or elastic strut at the start positions, a length of
           the model all the same */
        for (j = 0; j < m->nbars; j++)
            l = fmax(l, tsg_model_start_distance(m, m->bars[j].node[0], m->bars[j].node[1]));
        for (j = 0; j < m->nties; j++)
            l = fmax(l, tsg_model_start_distance(m, m->tie_node[2 * j], m->tie_node[2 * j + 1]));
    }
    return l;
}
const tsg_tie *tsg_model_tie(const tsg_model *m, size_t i)
{
    return &m->ties[i];
}
const tsg_load *tsg_model_load(const tsg_model *m, size_t i)
{
    return &m->loads[i];
}
unsigned tsg_model_fixed(const tsg_model *m, size_t j)
{
    return m->fixed[j];
}
const tsg_prism *tsg_model_prism(const tsg_model *m)
{
    return m->has_prism ? &m->prism : NULL;
}

size_t tsg_model_nfree(const tsg_model *m)
{
    return tsg_model_active(m, NULL, 0, NULL, NULL);
}

size_t tsg_model_active(const tsg_model *m, const size_t *held, size_t nheld, unsigned char *mask,
                        size_t *list)
{
    const size_t nq = TSG_QPS * m->n;
    size_t i, g, na = 0;
    for (i = 0; i < nq; i++) {
        int on = tsg_model_coord_free(m, i);
        for (g = 0; on && g < nheld; g++)
            on = held[g] != i;
        if (mask)
            mask[i] = (unsigned char)on;
        if (on && list)
            list[na] = i;
        na += (size_t)on;
    }
    return na;
}

double tsg_model_free_max(const tsg_model *m, const double *v)
{
    const size_t nq = TSG_QPS * m->n;
    double mx = 0;
    size_t i;
    for (i = 0; i < nq; i++)
        if (tsg_model_coord_free(m, i))
            mx = fmax(mx, fabs(v[i]));
    return mx;
}

/* eq. 2.36: s = (sin beta, -sin eps cos beta, cos eps cos beta) */
void tsg_strut_direction(double eps, double beta, double s[3])
{
    double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta);
    s[0] = sb;
    s[1] = -se * cb;
    s[2] = ce * cb;
}

/* eqs. 3.6, 3.7: E = (a, b, 0), A = E + Ls s */
void tsg_model_points(const tsg_model *m, const double *q, double *E, double *A)
{
    size_t j;
    for (j = 0; j < m->n; j++) {
        const double *qj = q + TSG_QPS * j;
        double s[3];
        tsg_strut_direction(qj[TSG_Q_EPS], qj[TSG_Q_BETA], s);
        if (E) {
            E[3 * j] = qj[TSG_Q_A];
            E[3 * j + 1] = qj[TSG_Q_B];
            E[3 * j + 2] = 0;
        }
        if (A) {
            A[3 * j] = qj[TSG_Q_A] + m->length[j] * s[0];
            A[3 * j + 1] = qj[TSG_Q_B] + m->length[j] * s[1];
            A[3 * j + 2] = m->length[j] * s[2];
        }
    }
}

/* The point at distance c along strut j (coordinates qj, direction s):
   eq. 3.7 at c = Ls. */
static void point_along(const double *qj, double c, const double s[3], double p[3])
{
    p[0] = qj[TSG_Q_A] + c * s[0];
    p[1] = qj[TSG_Q_B] + c * s[1];
    p[2] = c * s[2];
}

void tsg_model_end_point(const tsg_model *m, const double *q, size_t strut, tsg_end end,
                         double p[3])
{
    const double *qj = q + TSG_QPS * strut;
    double s[3];
    tsg_strut_direction(qj[TSG_Q_EPS], qj[TSG_Q_BETA], s);
    point_along(qj, end == TSG_TOP ? m->length[strut] : 0, s, p);
}

/* Structures up to this many struts get their strut directions computed
   once in tsg_model_tie_lengths (on the stack) rather than at each tie end. */
#define TIE_LENGTHS_STACK_STRUTS 64

void tsg_model_tie_lengths(const tsg_model *m, const double *q, double *w)
{
    double dir[TIE_LENGTHS_STACK_STRUTS][3];
    const int cached = m->n <= TIE_LENGTHS_STACK_STRUTS;
    size_t i, j;
    if (m->general) {
        /* a tie between nodes: each where its owner puts it */
        for (i = 0; i < m->nties; i++) {
            const size_t a = m->tie_node[2 * i], c = m->tie_node[2 * i + 1];
            double p[3], r[3];
            tsg_model_body_point(m, q, m->node_body[a], m->node_tip[a], p);
            tsg_model_body_point(m, q, m->node_body[c], m->node_tip[c], r);
            w[i] = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                        (r[2] - p[2]) * (r[2] - p[2]));
        }
        return;
    }
    if (cached)
        for (j = 0; j < m->n; j++)
            tsg_strut_direction(q[TSG_QPS * j + TSG_Q_EPS], q[TSG_QPS * j + TSG_Q_BETA], dir[j]);
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        double p[3], r[3];
        if (cached) {
            point_along(q + TSG_QPS * t->strut1, t->end1 == TSG_TOP ? m->length[t->strut1] : 0,
                        dir[t->strut1], p);
            point_along(q + TSG_QPS * t->strut2, t->end2 == TSG_TOP ? m->length[t->strut2] : 0,
                        dir[t->strut2], r);
        } else {
            tsg_model_end_point(m, q, t->strut1, t->end1, p);
            tsg_model_end_point(m, q, t->strut2, t->end2, r);
        }
        w[i] = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                    (r[2] - p[2]) * (r[2] - p[2]));
    }
}

double tsg_tie_tension(const tsg_tie *t, double w)
{
    double ext = w - t->free_length;
    return t->k * (t->kind == TSG_TIE_CABLE && ext < 0 ? 0 : ext);
}

/* eqs. 2.37-2.39 */
tsg_status tsg_inverse_kinematics(double a, double b, const double top[3], double *eps,
                                  double *beta)
{
    double dx = top[0] - a, dy = b - top[1], z = top[2], e;
    if (dx == 0 && dy == 0 && z == 0)
        return TSG_EDOMAIN;
    e = atan2(dy, z);
    *eps = e;
    /* z / cos eps = (b - y) / sin eps = hypot(b - y, z) >= 0, so cos beta >= 0 */
    *beta = atan2(dx, hypot(dy, z));
    return TSG_OK;
}

void tsg_model_rigid_motion(const tsg_model *m, const double *q, double theta, double tx, double ty,
                            double *qout)
{
    double c = cos(theta), s = sin(theta);
    size_t j;
    for (j = 0; j < m->n; j++) {
        const double *qj = q + TSG_QPS * j;
        double *oj = qout + TSG_QPS * j;
        double d[3], rd[3], a, b, eps, beta;
        tsg_strut_direction(qj[TSG_Q_EPS], qj[TSG_Q_BETA], d);
        a = c * qj[TSG_Q_A] - s * qj[TSG_Q_B] + tx;
        b = s * qj[TSG_Q_A] + c * qj[TSG_Q_B] + ty;
        rd[0] = a + c * d[0] - s * d[1];
        rd[1] = b + s * d[0] + c * d[1];
        rd[2] = d[2];
        if (tsg_inverse_kinematics(a, b, rd, &eps, &beta) != TSG_OK)
            eps = qj[TSG_Q_EPS], beta = qj[TSG_Q_BETA];
        oj[TSG_Q_A] = a;
        oj[TSG_Q_B] = b;
        oj[TSG_Q_EPS] = eps;
        oj[TSG_Q_BETA] = beta;
    }
}

/* A copy of the n items of `size` bytes at p (NULL when n is 0); *ok
   becomes 0 if out of memory. */
static void *dup(const void *p, size_t n, size_t size, int *ok)
{
    void *c;
    if (!n || !p)
        return NULL;
    c = malloc(n * size);
    if (!c)
        *ok = 0;
    else
        memcpy(c, p, n * size);
    return c;
}

tsg_model *tsg_model_copy(const tsg_model *m)
{
    tsg_model *c;
    int ok = 1;
    if (!m)
        return NULL;
    c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    *c = *m;
    c->cap_struts = m->n, c->cap_ties = m->nties, c->cap_loads = m->nloads;
    c->cap_nodes = m->nnodes, c->cap_node_loads = m->nnode_loads;
    c->length = dup(m->length, m->n, sizeof *m->length, &ok);
    c->fixed = dup(m->fixed, m->n, sizeof *m->fixed, &ok);
    c->lo = dup(m->lo, TSG_QPS * m->n, sizeof *m->lo, &ok);
    c->hi = dup(m->hi, TSG_QPS * m->n, sizeof *m->hi, &ok);
    c->ties = dup(m->ties, m->nties, sizeof *m->ties, &ok);
    c->loads = dup(m->loads, m->nloads, sizeof *m->loads, &ok);
    c->x0 = dup(m->x0, 3 * m->nnodes, sizeof *m->x0, &ok);
    c->support = dup(m->support, m->nnodes, sizeof *m->support, &ok);
    c->strut_node = dup(m->strut_node, 2 * m->n, sizeof *m->strut_node, &ok);
    c->tie_node = dup(m->tie_node, 2 * m->nties, sizeof *m->tie_node, &ok);
    c->node_loads = dup(m->node_loads, m->nnode_loads, sizeof *m->node_loads, &ok);
    c->cap_bars = m->nbars;
    c->bars = dup(m->bars, m->nbars, sizeof *m->bars, &ok);
    c->finalised = 0;
    c->bodies = NULL, c->node_body = NULL, c->node_tip = NULL, c->eqc = NULL;
    if (ok && m->finalised && tsg_model_finalise(c, NULL, 0) != TSG_OK)
        ok = 0;
    if (!ok) {
        tsg_model_free(c);
        return NULL;
    }
    return c;
}
