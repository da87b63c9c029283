/* SPDX-License-Identifier: MIT */
/* The general model: nodes, rigid struts and ties by node pair, supports
   per node, forces at nodes; tsg_model_finalise() builds its bodies (rigid
   struts of 4 or 5 coordinates, nodes of 3), their charts and the equality
   constraints of shared nodes and supported tips (docs/model.md "The
   general model"). */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"

tsg_model *tsg_model_new(void)
{
    tsg_model *m = calloc(1, sizeof *m);
    if (m)
        m->general = 1;
    return m;
}

static int finite3(const double *x)
{
    return x && isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2]);
}

tsg_status tsg_model_add_node(tsg_model *m, const double x[3], size_t *index)
{
    if (!m || !m->general || !finite3(x))
        return TSG_EINVAL;
    if (!tsg_grow((void **)&m->x0, &m->cap_nodes, m->nnodes + 1, 3 * sizeof *m->x0))
        return TSG_ENOMEM;
    {
        /* support has the same capacity as x0 */
        unsigned *s = realloc(m->support, m->cap_nodes * sizeof *s);
        if (!s)
            return TSG_ENOMEM;
        m->support = s;
    }
    memcpy(m->x0 + 3 * m->nnodes, x, 3 * sizeof *x);
    m->support[m->nnodes] = 0;
    if (index)
        *index = m->nnodes;
    m->nnodes++;
    m->finalised = 0;
    return TSG_OK;
}

tsg_status tsg_model_add_strut_nodes(tsg_model *m, size_t i, size_t j, double length, size_t *index)
{
    size_t cap;
    if (!m || !m->general || !isfinite(length) || length < 0)
        return TSG_EINVAL;
    if (m->n == m->cap_struts) {
        /* length, fixed, strut_node, lo and hi grow together */
        double *l, *lo, *hi;
        unsigned *f;
        size_t *sn, k;
        cap = m->cap_struts ? 2 * m->cap_struts : 8;
        l = realloc(m->length, cap * sizeof *l);
        if (l)
            m->length = l;
        f = realloc(m->fixed, cap * sizeof *f);
        if (f)
            m->fixed = f;
        sn = realloc(m->strut_node, 2 * cap * sizeof *sn);
        if (sn)
            m->strut_node = sn;
        lo = realloc(m->lo, TSG_QPS * cap * sizeof *lo);
        if (lo)
            m->lo = lo;
        hi = realloc(m->hi, TSG_QPS * cap * sizeof *hi);
        if (hi)
            m->hi = hi;
        if (!l || !f || !sn || !lo || !hi)
            return TSG_ENOMEM;
        for (k = TSG_QPS * m->cap_struts; k < TSG_QPS * cap; k++)
            m->lo[k] = -HUGE_VAL, m->hi[k] = HUGE_VAL;
        m->cap_struts = cap;
    }
    m->length[m->n] = length; /* 0: the distance, set by tsg_model_finalise */
    m->fixed[m->n] = 0;
    m->strut_node[2 * m->n] = i;
    m->strut_node[2 * m->n + 1] = j;
    if (index)
        *index = m->n;
    m->n++;
    m->finalised = 0;
    return TSG_OK;
}

tsg_status tsg_model_append_tie(tsg_model *m, const tsg_tie *t, size_t i, size_t j)
{
    size_t cap = m->cap_ties;
    if (!tsg_grow((void **)&m->ties, &cap, m->nties + 1, sizeof *m->ties))
        return TSG_ENOMEM;
    if (cap != m->cap_ties) {
        size_t *tn = realloc(m->tie_node, 2 * cap * sizeof *tn);
        if (!tn)
            return TSG_ENOMEM; /* ties grew, cap_ties not: the next call retries */
        m->tie_node = tn;
        m->cap_ties = cap;
    }
    m->ties[m->nties] = *t;
    m->ties[m->nties].name[sizeof t->name - 1] = '\0';
    m->tie_node[2 * m->nties] = i;
    m->tie_node[2 * m->nties + 1] = j;
    m->nties++;
    m->finalised = 0;
    return TSG_OK;
}

tsg_status tsg_model_add_tie_nodes(tsg_model *m, size_t i, size_t j, double k, double free_length,
                                   tsg_tie_kind kind, const char *name, size_t *index)
{
    tsg_tie t;
    tsg_status st;
    if (!m || !m->general || !isfinite(k) || k <= 0 || !isfinite(free_length) || free_length < 0 ||
        (kind != TSG_TIE_SPRING && kind != TSG_TIE_CABLE))
        return TSG_EINVAL;
    memset(&t, 0, sizeof t);
    if (name)
        snprintf(t.name, sizeof t.name, "%s", name);
    t.strut1 = t.strut2 = TSG_NO_STRUT;
    t.k = k, t.free_length = free_length, t.kind = kind;
    st = tsg_model_append_tie(m, &t, i, j);
    if (st == TSG_OK && index)
        *index = m->nties - 1;
    return st;
}

tsg_status tsg_model_add_bar_nodes(tsg_model *m, size_t i, size_t j, double k, double free_length,
                                   size_t *index)
{
    tsg_bar *b;
    if (!m || !m->general || !isfinite(k) || k <= 0 || !isfinite(free_length) || free_length < 0)
        return TSG_EINVAL;
    if (!tsg_grow((void **)&m->bars, &m->cap_bars, m->nbars + 1, sizeof *m->bars))
        return TSG_ENOMEM;
    b = &m->bars[m->nbars];
    b->node[0] = i, b->node[1] = j;
    b->k = k, b->free_length = free_length;
    b->before = m->n;
    if (index)
        *index = m->nbars;
    m->nbars++;
    m->finalised = 0;
    return TSG_OK;
}

size_t tsg_model_nbars(const tsg_model *m)
{
    return m->nbars;
}

void tsg_model_bar(const tsg_model *m, size_t b, size_t nodes[2], double *k, double *free_length)
{
    if (nodes)
        nodes[0] = m->bars[b].node[0], nodes[1] = m->bars[b].node[1];
    if (k)
        *k = m->bars[b].k;
    if (free_length)
        *free_length = m->bars[b].free_length;
}

size_t tsg_model_bar_place(const tsg_model *m, size_t b)
{
    return m->bars[b].before + b;
}

size_t tsg_model_strut_place(const tsg_model *m, size_t j)
{
    /* the bars added before strut j: those with before <= j (before grows
       with b) */
    size_t lo = 0, hi = m->nbars;
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (m->bars[mid].before <= j)
            lo = mid + 1;
        else
            hi = mid;
    }
    return j + lo;
}

double tsg_model_bar_force(const tsg_model *m, size_t b, const double *x)
{
    const tsg_bar *B = &m->bars[b];
    const double *p = x + 3 * B->node[0], *r = x + 3 * B->node[1];
    const double w = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                          (r[2] - p[2]) * (r[2] - p[2]));
    return -B->k * (w - B->free_length);
}

tsg_status tsg_model_set_gravity(tsg_model *m, double strut_weight)
{
    if (!m || !m->general || !isfinite(strut_weight) || strut_weight < 0)
        return TSG_EINVAL;
    m->strut_weight = strut_weight;
    m->finalised = 0;
    return TSG_OK;
}

double tsg_model_gravity(const tsg_model *m)
{
    return m->strut_weight;
}

tsg_status tsg_model_support(tsg_model *m, size_t node, unsigned mask)
{
    if (!m || !m->general || (mask & ~(unsigned)TSG_SUPPORT_ALL))
        return TSG_EINVAL;
    if (node >= m->nnodes) {
        /* remembered so that tsg_model_finalise names it */
        m->finalised = 0;
        m->bad_support = m->bad_support ? m->bad_support : node + 1;
        return TSG_OK;
    }
    m->support[node] |= mask;
    m->finalised = 0;
    return TSG_OK;
}

tsg_status tsg_model_add_node_load(tsg_model *m, size_t node, const double force[3])
{
    if (!m || !m->general || !finite3(force))
        return TSG_EINVAL;
    if (!tsg_grow((void **)&m->node_loads, &m->cap_node_loads, m->nnode_loads + 1,
                  sizeof *m->node_loads))
        return TSG_ENOMEM;
    m->node_loads[m->nnode_loads].node = node;
    memcpy(m->node_loads[m->nnode_loads].force, force, 3 * sizeof *force);
    m->nnode_loads++;
    m->finalised = 0;
    return TSG_OK;
}

void tsg_model_unfinalise(tsg_model *m)
{
    free(m->bodies);
    free(m->node_body);
    free(m->node_tip);
    free(m->eqc);
    m->bodies = NULL, m->node_body = NULL, m->node_tip = NULL, m->eqc = NULL;
    m->nbodies = m->nq = m->neqc = m->neq = 0;
    m->finalised = 0;
}

static int popcount3(unsigned s)
{
    return (int)(s & 1u) + (int)((s >> 1) & 1u) + (int)((s >> 2) & 1u);
}

/* The shortest-arc rotation taking e_z to the unit vector d (row-major R):
   Rodrigues' formula R = I + [k]x + [k]x^2 / (1 + d_z), k = e_z x d;
   d_z > -1 is the caller's (|d_x| > sin(pi/4) there). */
static void shortest_arc(const double d[3], double R[9])
{
    const double kx = -d[1], ky = d[0], f = 1 / (1 + d[2]);
    /* [k]x = [[0, 0, ky], [0, 0, -kx], [-ky, kx, 0]] (k_z = 0) */
    R[0] = 1 - f * ky * ky, R[1] = f * kx * ky, R[2] = ky;
    R[3] = f * kx * ky, R[4] = 1 - f * kx * kx, R[5] = -kx;
    R[6] = -ky, R[7] = kx, R[8] = 1 - f * (kx * kx + ky * ky);
}

static tsg_status fail(char *msg, size_t len, tsg_model *m, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static tsg_status fail(char *msg, size_t len, tsg_model *m, const char *fmt, ...)
{
    va_list ap;
    if (msg && len) {
        va_start(ap, fmt);
        vsnprintf(msg, len, fmt, ap);
        va_end(ap);
    }
    tsg_model_unfinalise(m);
    return TSG_EINVAL;
}

/* The nodes a, b of a member: in range and distinct.  what: "strut" or
   "tie", number: its 1-based number. */
static tsg_status check_pair(tsg_model *m, const char *what, size_t number, size_t a, size_t b,
                             char *msg, size_t len)
{
    const size_t nn = m->nnodes;
    if (a >= nn || b >= nn)
        return fail(msg, len, m, "%s %zu: node %zu out of range (%zu nodes)", what, number,
                    (a >= nn ? a : b) + 1, nn);
    if (a == b)
        return fail(msg, len, m, "%s %zu: joins node %zu to itself", what, number, a + 1);
    return TSG_OK;
}

/* The topology and numbers of the members, with messages (1-based; a
   strut's number is its place among the rigid and elastic struts). */
static tsg_status check_members(tsg_model *m, char *msg, size_t len)
{
    const size_t nn = m->nnodes;
    size_t j, i;
    tsg_status st;
    if (m->bad_support)
        return fail(msg, len, m, "support on node %zu: no such node (%zu nodes)", m->bad_support,
                    nn);
    for (j = 0; j < m->n; j++) {
        const size_t a = m->strut_node[2 * j], b = m->strut_node[2 * j + 1];
        const size_t number = (m->general ? tsg_model_strut_place(m, j) : j) + 1;
        if ((st = check_pair(m, "strut", number, a, b, msg, len)) != TSG_OK)
            return st;
        if ((m->support[a] & TSG_SUPPORT_ALL) == TSG_SUPPORT_ALL &&
            (m->support[b] & TSG_SUPPORT_ALL) == TSG_SUPPORT_ALL)
            return fail(msg, len, m, "strut %zu: both its nodes %zu and %zu fully supported",
                        number, a + 1, b + 1);
        if (m->general && m->length[j] == 0) {
            m->length[j] = tsg_model_start_distance(m, a, b);
            if (!(m->length[j] > 0)) {
                m->length[j] = 0;
                return fail(msg, len, m, "strut %zu: zero length (nodes %zu and %zu coincide)",
                            number, a + 1, b + 1);
            }
        }
        if (!(m->length[j] > 0))
            return fail(msg, len, m, "strut %zu: zero length", number);
    }
    for (j = 0; j < m->nbars; j++) {
        const size_t a = m->bars[j].node[0], b = m->bars[j].node[1];
        const size_t number = tsg_model_bar_place(m, j) + 1;
        if ((st = check_pair(m, "strut", number, a, b, msg, len)) != TSG_OK)
            return st;
        if (!(tsg_model_start_distance(m, a, b) > 0))
            return fail(msg, len, m,
                        "strut %zu: zero length (nodes %zu and %zu coincide at the start)", number,
                        a + 1, b + 1);
    }
    for (i = 0; i < m->nties; i++)
        if ((st = check_pair(m, "tie", i + 1, m->tie_node[2 * i], m->tie_node[2 * i + 1], msg,
                             len)) != TSG_OK)
            return st;
    for (i = 0; i < m->nnode_loads; i++)
        if (m->node_loads[i].node >= nn)
            return fail(msg, len, m, "load %zu: node %zu out of range (%zu nodes)", i + 1,
                        m->node_loads[i].node + 1, nn);
    if (m->general) {
        /* every node on some member: a node on none has no stiffness at all
           (its coordinates would be free and unresisted) */
        unsigned char *on = calloc(nn ? nn : 1, 1);
        if (!on)
            return TSG_ENOMEM;
        for (j = 0; j < m->n; j++)
            on[m->strut_node[2 * j]] = on[m->strut_node[2 * j + 1]] = 1;
        for (j = 0; j < m->nbars; j++)
            on[m->bars[j].node[0]] = on[m->bars[j].node[1]] = 1;
        for (i = 0; i < m->nties; i++)
            on[m->tie_node[2 * i]] = on[m->tie_node[2 * i + 1]] = 1;
        for (i = 0; i < nn && on[i]; i++)
            ;
        free(on);
        if (i < nn)
            return fail(msg, len, m,
                        "node %zu: belongs to no strut and no tie, so nothing holds it (a "
                        "node must be on some member)",
                        i + 1);
    }
    return TSG_OK;
}

/* The bodies, their offsets, charts and held coordinates; node owners. */
static tsg_status build_bodies(tsg_model *m)
{
    const size_t nn = m->nnodes;
    size_t j, i, nb = m->n, off = 0;
    for (i = 0; i < nn; i++)
        m->node_body[i] = (size_t)-1;
    for (j = 0; j < m->n; j++) {
        tsg_body *b = &m->bodies[j];
        size_t na = m->strut_node[2 * j], nt = m->strut_node[2 * j + 1], t;
        const unsigned sa = m->support[na], st = m->support[nt];
        int own_base;
        /* the base: the z-supported node, else the more supported, else the
           first; the other one if that one is taken and the other not */
        if (!(sa & TSG_SUPPORT_Z) && (st & TSG_SUPPORT_Z))
            t = na, na = nt, nt = t;
        else if (!((sa & TSG_SUPPORT_Z) && !(st & TSG_SUPPORT_Z)) && popcount3(st) > popcount3(sa))
            t = na, na = nt, nt = t;
        if (m->node_body[na] != (size_t)-1 && m->node_body[nt] == (size_t)-1)
            t = na, na = nt, nt = t;
        memset(b, 0, sizeof *b);
        b->strut = 1;
        b->node[0] = na, b->node[1] = nt;
        own_base = m->node_body[na] == (size_t)-1;
        if (own_base)
            m->node_body[na] = j, m->node_tip[na] = 0;
        if (m->node_body[nt] == (size_t)-1)
            m->node_body[nt] = j, m->node_tip[nt] = 1;
        b->nbase = own_base && (m->support[na] & TSG_SUPPORT_Z) ? 2 : 3;
        b->z0 = m->x0[3 * na + 2];
        b->R0[0] = b->R0[4] = b->R0[8] = 1;
        if (m->general) {
            const double *p = m->x0 + 3 * na, *r = m->x0 + 3 * nt;
            double d[3] = { r[0] - p[0], r[1] - p[1], r[2] - p[2] };
            const double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (l > 0 && fabs(d[0] / l) > sin(M_PI / 4)) {
                d[0] /= l, d[1] /= l, d[2] /= l;
                shortest_arc(d, b->R0);
                b->rotated = 1;
            }
        }
        if (own_base)
            b->held = (m->support[na] & TSG_SUPPORT_X ? 1u : 0) |
                      (m->support[na] & TSG_SUPPORT_Y ? 2u : 0) |
                      (b->nbase == 3 && (m->support[na] & TSG_SUPPORT_Z) ? 4u : 0);
        b->held |= (m->fixed[j] & TSG_FIX_A ? 1u : 0) | (m->fixed[j] & TSG_FIX_B ? 2u : 0) |
                   (m->fixed[j] & TSG_FIX_EPS ? 1u << b->nbase : 0) |
                   (m->fixed[j] & TSG_FIX_BETA ? 2u << b->nbase : 0);
        b->off = off;
        off += (size_t)b->nbase + 2;
    }
    for (i = 0; i < nn; i++)
        if (m->node_body[i] == (size_t)-1) {
            tsg_body *b = &m->bodies[nb];
            memset(b, 0, sizeof *b);
            b->nbase = 3;
            b->node[0] = b->node[1] = i;
            b->R0[0] = b->R0[4] = b->R0[8] = 1;
            b->held = m->support[i] & TSG_SUPPORT_ALL; /* x, y, z: bits 0, 1, 2 */
            b->off = off;
            off += 3;
            m->node_body[i] = nb, m->node_tip[i] = 0;
            nb++;
        }
    m->nbodies = nb;
    m->nq = off;
    return TSG_OK;
}

/* The equality constraints: a strut's node owned by another body (3), a
   supported component of a strut's tip (1). */
static tsg_status build_constraints(tsg_model *m)
{
    size_t j, i, k = 0;
    int side, c;
    for (j = 0; j < m->n; j++)
        for (side = 0; side < 2; side++) {
            const size_t node = m->bodies[j].node[side];
            if (m->node_body[node] == j && m->node_tip[node] == side)
                continue;
            tsg_eqc *e = &m->eqc[k++];
            memset(e, 0, sizeof *e);
            e->kind = TSG_EQ_SHARED;
            e->body = j, e->tip = (unsigned char)side, e->node = node;
            e->obody = m->node_body[node], e->otip = m->node_tip[node];
        }
    m->neq = 3 * k;
    for (i = 0; i < m->nnodes; i++) {
        if (!m->node_tip[i])
            continue;
        for (c = 0; c < 3; c++)
            if (m->support[i] & (1u << c)) {
                tsg_eqc *e = &m->eqc[k++];
                memset(e, 0, sizeof *e);
                e->kind = TSG_EQ_SUPPORT;
                e->node = i, e->comp = (unsigned char)c;
                e->obody = e->body = m->node_body[i], e->otip = e->tip = 1;
                e->value = m->x0[3 * i + (size_t)c];
                m->neq++;
            }
    }
    m->neqc = k;
    return TSG_OK;
}

/* The loads on the rigid struts of a general model (tsg_model_add_load):
   a point of application `at` within the strut's length; generalized
   joint moments (moment_eps, moment_beta: eqs. 3.28 and 3.36, the couple
   of eqs. 2.69-2.71) only where the thesis defines them, on a strut whose
   first node is its own base supported in z (a body [x, y, eps, beta]) and
   whose chart is the identity: eps and beta are then the thesis' joint
   angles, about the x axis through that node and the y axis turned by eps
   (docs/model.md "Loads"). */
static tsg_status check_strut_loads(tsg_model *m, char *msg, size_t len)
{
    size_t i;
    for (i = 0; m->general && i < m->nloads; i++) {
        const tsg_load *l = &m->loads[i];
        const size_t j = l->strut, first = m->strut_node[2 * j];
        const size_t number = tsg_model_strut_place(m, j) + 1;
        const tsg_body *B = &m->bodies[j];
        if (l->at > m->length[j])
            return fail(msg, len, m,
                        "strut load %zu: its point at %.17g from node %zu is beyond the length "
                        "%.17g of strut %zu",
                        i + 1, l->at, first + 1, m->length[j], number);
        if (l->moment_eps == 0 && l->moment_beta == 0)
            continue;
        if (!(m->support[first] & TSG_SUPPORT_Z))
            return fail(msg, len, m,
                        "strut load %zu: the joint moments of strut %zu act about the joint at "
                        "its first node %zu, which must be supported in z (the thesis' base); "
                        "node %zu is not, and the moments of a strut whose base moves in z are "
                        "not defined",
                        i + 1, number, first + 1, first + 1);
        if (B->node[0] != first)
            return fail(msg, len, m,
                        "strut load %zu: the joint moments of strut %zu act about its first "
                        "node %zu, but its base is its second node %zu (more supported, or the "
                        "first is on an earlier strut): give the strut with its base first",
                        i + 1, number, first + 1, B->node[0] + 1);
        if (B->nbase != 2)
            return fail(msg, len, m,
                        "strut load %zu: the joint moments of strut %zu act about the joint at "
                        "its first node %zu, which is the joint of strut %zu before it: a joint "
                        "moment needs a base on no earlier strut",
                        i + 1, number, first + 1,
                        tsg_model_strut_place(m, m->node_body[first]) + 1);
        if (B->rotated)
            return fail(msg, len, m,
                        "strut load %zu: strut %zu starts within 45 degrees of the x axis, "
                        "where its coordinates are not the thesis' joint angles eps and beta "
                        "(its chart is turned, docs/model.md), so its joint moments are not "
                        "defined",
                        i + 1, number);
    }
    return TSG_OK;
}

/* A translation along axis c moves every node: it is prevented by a
   support on component c of any node (a held base or node coordinate or a
   supported tip), a fixed base coordinate, or the z of a floor base.  Dead
   forces (node loads, the thesis' dead loads) with a net component along a
   free axis leave no equilibrium.  The sum is tested against its rounding
   bound, (number of terms) DBL_EPSILON (sum of |terms|). */
static tsg_status check_balance(tsg_model *m, char *msg, size_t len)
{
    static const char axis[3] = { 'x', 'y', 'z' };
    unsigned blocked = 0;
    double F[3] = { 0, 0, 0 }, A[3] = { 0, 0, 0 };
    size_t i, nterm = 0;
    int c;
    for (i = 0; i < m->nnodes; i++)
        blocked |= m->support[i];
    for (i = 0; i < m->n; i++)
        blocked |= (m->fixed[i] & TSG_FIX_A ? TSG_SUPPORT_X : 0) |
                   (m->fixed[i] & TSG_FIX_B ? TSG_SUPPORT_Y : 0);
    for (i = 0; i < m->nnode_loads; i++, nterm++)
        for (c = 0; c < 3; c++)
            F[c] += m->node_loads[i].force[c], A[c] += fabs(m->node_loads[i].force[c]);
    for (i = 0; i < m->nloads; i++)
        if (m->loads[i].kind == TSG_LOAD_DEAD) {
            nterm++;
            for (c = 0; c < 3; c++)
                F[c] += m->loads[i].force[c], A[c] += fabs(m->loads[i].force[c]);
        }
    if (m->strut_weight > 0) {
        /* gravity: every strut's weight along -z */
        const double ns = (double)(m->n + m->nbars);
        nterm += m->n + m->nbars;
        F[2] -= ns * m->strut_weight, A[2] += ns * m->strut_weight;
    }
    for (c = 0; c < 3; c++)
        if (!(blocked & (1u << c)) && fabs(F[c]) > (double)nterm * DBL_EPSILON * A[c])
            return fail(msg, len, m,
                        "loads: net force %.17g along %c, a direction in which no support "
                        "holds the structure: no equilibrium exists",
                        F[c], axis[c]);
    return TSG_OK;
}

tsg_status tsg_model_finalise(tsg_model *m, char *msg, size_t len)
{
    tsg_status st;
    size_t neqc_max;
    if (!m)
        return TSG_EINVAL;
    if (m->finalised)
        return TSG_OK;
    tsg_model_unfinalise(m);
    if ((st = check_members(m, msg, len)) != TSG_OK)
        return st;
    neqc_max = 2 * m->n + 3 * m->nnodes;
    m->bodies = malloc((m->n + m->nnodes ? m->n + m->nnodes : 1) * sizeof *m->bodies);
    m->node_body = malloc((m->nnodes ? m->nnodes : 1) * sizeof *m->node_body);
    m->node_tip = calloc(m->nnodes ? m->nnodes : 1, sizeof *m->node_tip);
    m->eqc = malloc((neqc_max ? neqc_max : 1) * sizeof *m->eqc);
    if (!m->bodies || !m->node_body || !m->node_tip || !m->eqc) {
        tsg_model_unfinalise(m);
        return TSG_ENOMEM;
    }
    build_bodies(m);
    build_constraints(m);
    if ((st = check_strut_loads(m, msg, len)) != TSG_OK ||
        (st = check_balance(m, msg, len)) != TSG_OK)
        return st;
    m->finalised = 1;
    return TSG_OK;
}

int tsg_model_is_general(const tsg_model *m)
{
    return m->general;
}
size_t tsg_model_nnodes(const tsg_model *m)
{
    return m->nnodes;
}
const double *tsg_model_node(const tsg_model *m, size_t i)
{
    return m->x0 + 3 * i;
}
unsigned tsg_model_supported(const tsg_model *m, size_t i)
{
    return m->support[i];
}
size_t tsg_model_nnode_loads(const tsg_model *m)
{
    return m->nnode_loads;
}

void tsg_model_strut_nodes(const tsg_model *m, size_t j, size_t nodes[2])
{
    nodes[0] = m->strut_node[2 * j], nodes[1] = m->strut_node[2 * j + 1];
}

void tsg_model_tie_nodes(const tsg_model *m, size_t i, size_t nodes[2])
{
    nodes[0] = m->tie_node[2 * i], nodes[1] = m->tie_node[2 * i + 1];
}

void tsg_model_node_load(const tsg_model *m, size_t i, size_t *node, double force[3])
{
    if (node)
        *node = m->node_loads[i].node;
    if (force)
        memcpy(force, m->node_loads[i].force, 3 * sizeof *force);
}

size_t tsg_model_nq(const tsg_model *m)
{
    return m->general ? m->nq : TSG_QPS * m->n;
}
size_t tsg_model_nbodies(const tsg_model *m)
{
    return m->general ? m->nbodies : m->n;
}
size_t tsg_model_neq(const tsg_model *m)
{
    return m->general ? m->neq : 0;
}

void tsg_model_body(const tsg_model *m, size_t b, size_t *offset, size_t *ncoords, int *strut,
                    size_t *node)
{
    if (!m->general) {
        if (offset)
            *offset = TSG_QPS * b;
        if (ncoords)
            *ncoords = TSG_QPS;
        if (strut)
            *strut = 1;
        if (node)
            *node = 2 * b;
        return;
    }
    if (offset)
        *offset = m->bodies[b].off;
    if (ncoords)
        *ncoords = (size_t)m->bodies[b].nbase + (m->bodies[b].strut ? 2 : 0);
    if (strut)
        *strut = m->bodies[b].strut;
    if (node)
        *node = m->bodies[b].node[0];
}

void tsg_model_held(const tsg_model *m, unsigned char *held)
{
    size_t b, i;
    if (!m->general) {
        for (i = 0; i < TSG_QPS * m->n; i++)
            held[i] = !tsg_model_coord_free(m, i);
        return;
    }
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const size_t nc = (size_t)B->nbase + (B->strut ? 2 : 0);
        for (i = 0; i < nc; i++)
            held[B->off + i] = (unsigned char)((B->held >> i) & 1u);
    }
}

tsg_status tsg_model_start_state(const tsg_model *m, double *q)
{
    return m ? tsg_model_state_from_nodes(m, m->x0, q) : TSG_EINVAL;
}

tsg_status tsg_model_state_from_nodes(const tsg_model *m, const double *x, double *q)
{
    size_t b;
    if (!m || !x || !q || !m->general || !m->finalised)
        return TSG_EINVAL;
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const double *p = x + 3 * B->node[0];
        double *qb = q + B->off;
        qb[0] = p[0], qb[1] = p[1];
        if (B->nbase == 3)
            qb[2] = p[2];
        if (B->strut) {
            const double *r = x + 3 * B->node[1];
            const double d[3] = { r[0] - p[0], r[1] - p[1], r[2] - p[2] };
            const double *R = B->R0;
            /* local direction R0^T d; eqs. 2.37-2.39 */
            const double lx = R[0] * d[0] + R[3] * d[1] + R[6] * d[2];
            const double ly = R[1] * d[0] + R[4] * d[1] + R[7] * d[2];
            const double lz = R[2] * d[0] + R[5] * d[1] + R[8] * d[2];
            qb[B->nbase] = atan2(-ly, lz);
            qb[B->nbase + 1] = atan2(lx, hypot(ly, lz));
        }
    }
    return TSG_OK;
}

void tsg_model_body_point(const tsg_model *m, const double *q, size_t b, int tip, double p[3])
{
    const tsg_body *B = &m->bodies[b];
    const double *qb = q + B->off;
    p[0] = qb[0], p[1] = qb[1], p[2] = B->nbase == 3 ? qb[2] : B->z0;
    if (B->strut && tip) {
        const double c = m->length[b];
        double s[3];
        int k;
        tsg_strut_direction(qb[B->nbase], qb[B->nbase + 1], s);
        for (k = 0; k < 3; k++)
            p[k] += c * (B->R0[3 * k] * s[0] + B->R0[3 * k + 1] * s[1] + B->R0[3 * k + 2] * s[2]);
    }
}

void tsg_model_node_positions(const tsg_model *m, const double *q, double *x)
{
    size_t i;
    if (!m->general) {
        for (i = 0; i < m->n; i++) {
            tsg_model_end_point(m, q, i, TSG_BASE, x + 6 * i);
            tsg_model_end_point(m, q, i, TSG_TOP, x + 6 * i + 3);
        }
        return;
    }
    for (i = 0; i < m->nnodes; i++)
        tsg_model_body_point(m, q, m->node_body[i], m->node_tip[i], x + 3 * i);
}

void tsg_model_coord_scales(const tsg_model *m, double lmax, double *wt, unsigned char *angle)
{
    size_t b, i;
    if (!m->general) {
        for (i = 0; i < TSG_QPS * m->n; i++) {
            wt[i] = tsg_coord_scale(i, lmax);
            if (angle)
                angle[i] = (i % TSG_QPS) >= TSG_Q_EPS;
        }
        return;
    }
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const size_t nc = (size_t)B->nbase + (B->strut ? 2 : 0);
        for (i = 0; i < nc; i++) {
            const int a = i >= B->nbase;
            wt[B->off + i] = a ? 1.0 : lmax;
            if (angle)
                angle[B->off + i] = (unsigned char)a;
        }
    }
}
