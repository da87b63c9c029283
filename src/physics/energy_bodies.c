/* SPDX-License-Identifier: MIT */
/* Pi, its gradient and Hessian for the bodies of the general model, and
   its equality constraints (docs/model.md "The general model"): the
   thesis' eqs. 3.26-3.46 with a tie end at any point (body, c),
   p = base(q) + c R0 s(eps, beta), into the Hessian sinks of
   src/physics/energy_impl.h.  The thesis model keeps its own kernel
   (src/physics/energy.c); on a thesis structure written as nodes the two
   agree to round-off (tests/test_nodes.c).  No I/O, no allocation. */
#include <math.h>
#include <string.h>

#include "physics/energy_impl.h"

/* R v for the row-major 3 x 3 R, in place. */
static void rotate(const double *R, double *v)
{
    const double x = v[0], y = v[1], z = v[2];
    v[0] = R[0] * x + R[1] * y + R[2] * z;
    v[1] = R[3] * x + R[4] * y + R[5] * z;
    v[2] = R[6] * x + R[7] * y + R[8] * z;
}

/* The frame of body b in global axes: R0 applied to s(eps, beta) and its
   derivatives (eq. 2.36, docs/model.md); zeros for a node body. */
static void body_frame(const tsg_model *m, const double *q, size_t b, strut_frame *f)
{
    const tsg_body *B = &m->bodies[b];
    const double *qb = q + B->off;
    if (!B->strut) {
        memset(f, 0, sizeof *f);
        return;
    }
    frame(qb[B->nbase], qb[B->nbase + 1], f);
    if (B->rotated) {
        rotate(B->R0, f->s), rotate(B->R0, f->se), rotate(B->R0, f->sb);
        rotate(B->R0, f->see), rotate(B->R0, f->seb), rotate(B->R0, f->sbb);
    }
}

/* A point (body, c) at q: its position and its derivatives dp/dq, one
   column per coordinate it depends on: the base's unit vectors (2 or 3),
   then, if c != 0, c R0 s_eps and c R0 s_beta (eqs. 2.40-2.42). */
typedef struct {
    int n;         /* columns */
    int ang;       /* the eps column's place in idx, or -1 */
    size_t idx[5]; /* their coordinates in q */
    double D[5][3];
    double c;
    const strut_frame *f;
    strut_frame fl; /* the frame when no cache is given */
    double p[3];
} body_pt;

static void point_eval(const tsg_model *m, const double *q, const strut_frame *fr, size_t b,
                       int tip, body_pt *pt)
{
    const tsg_body *B = &m->bodies[b];
    const double *qb = q + B->off;
    int k, a;
    pt->c = B->strut ? tsg_body_c(m, b, tip) : 0;
    if (fr) {
        pt->f = &fr[b];
    } else {
        body_frame(m, q, b, &pt->fl);
        pt->f = &pt->fl;
    }
    pt->p[0] = qb[0], pt->p[1] = qb[1], pt->p[2] = B->nbase == 3 ? qb[2] : B->z0;
    for (k = 0; k < 3; k++)
        pt->p[k] += pt->c * pt->f->s[k];
    pt->n = B->nbase;
    for (a = 0; a < B->nbase; a++) {
        pt->idx[a] = B->off + (size_t)a;
        pt->D[a][0] = pt->D[a][1] = pt->D[a][2] = 0;
        pt->D[a][a] = 1;
    }
    pt->ang = -1;
    if (pt->c != 0) {
        pt->ang = pt->n;
        pt->idx[pt->n] = B->off + B->nbase;
        pt->idx[pt->n + 1] = B->off + B->nbase + 1;
        for (k = 0; k < 3; k++) {
            pt->D[pt->n][k] = pt->c * pt->f->se[k];
            pt->D[pt->n + 1][k] = pt->c * pt->f->sb[k];
        }
        pt->n += 2;
    }
}

/* Adds sc times the angle block of one point, x . (s_ee, s_eb, s_bb) for the
   vector x, to the n x n matrix H at its angle columns a0, a0 + 1. */
static void add_angle_terms(double *H, int n, int a0, double sc, const strut_frame *f,
                            const double *x)
{
    const double heb = sc * dot3(x, f->seb);
    H[a0 * n + a0] += sc * dot3(x, f->see);
    H[a0 * n + a0 + 1] += heb;
    H[(a0 + 1) * n + a0] += heb;
    H[(a0 + 1) * n + a0 + 1] += sc * dot3(x, f->sbb);
}

/* A spring member between the points (body, c) of nodes na and nb at q (a
   tie, or an elastic strut): d = r - p from its first node to its second, its length w and direction u, and the columns of
   dd/dq (-dp/dq of the first end, +dr/dq of the second: idx, Dc, n of
   them) with v = u . Dc = dw/dq; the columns only if deriv and w > 0. */
typedef struct {
    body_pt P[2];
    double d[3], u[3], w, v[10], Dc[10][3];
    size_t idx[10];
    int n;
} tie_pts;

static void member_points(const tsg_model *m, const double *q, const strut_frame *fr, size_t na,
                          size_t nb, int deriv, tie_pts *t)
{
    int k, a, side;
    point_eval(m, q, fr, m->node_body[na], m->node_tip[na], &t->P[0]);
    point_eval(m, q, fr, m->node_body[nb], m->node_tip[nb], &t->P[1]);
    for (k = 0; k < 3; k++)
        t->d[k] = t->P[1].p[k] - t->P[0].p[k];
    t->w = sqrt(dot3(t->d, t->d));
    t->n = 0;
    if (!deriv || !(t->w > 0))
        return;
    for (k = 0; k < 3; k++)
        t->u[k] = t->d[k] / t->w;
    for (side = 0; side < 2; side++)
        for (a = 0; a < t->P[side].n; a++, t->n++) {
            t->idx[t->n] = t->P[side].idx[a];
            for (k = 0; k < 3; k++)
                t->Dc[t->n][k] = side ? t->P[side].D[a][k] : -t->P[side].D[a][k];
            t->v[t->n] = dot3(t->u, t->Dc[t->n]);
        }
}

/* Adds c1 v v^T + c2 Dc^T Dc + c3 u . d2d/dq2 (d2d: the angle block
   c R0 s_** of each end) of tie t to the sink: the Hessian of 1/2 k
   (w - w0)^2 with c1 = k - t/w, c2 = t/w, c3 = t (t the tension), and of
   mult w with c1 = -mult/w, c2 = mult/w, c3 = mult. */
static void tie_hessian(const tie_pts *t, double c1, double c2, double c3, const hess_sink *sink)
{
    double H[100];
    const int n = t->n;
    int a, c, side;
    for (a = 0; a < n; a++)
        for (c = 0; c < n; c++)
            H[a * n + c] = c1 * t->v[a] * t->v[c] + c2 * dot3(t->Dc[a], t->Dc[c]);
    for (side = 0; side < 2; side++)
        if (t->P[side].ang >= 0)
            add_angle_terms(H, n, (side ? t->P[0].n : 0) + t->P[side].ang,
                            (side ? c3 : -c3) * t->P[side].c, t->P[side].f, t->u);
    sink->add_entries(sink, (size_t)n, t->idx, H);
}

/* Tie i's points (member_points). */
static void tie_points(const tsg_model *m, const double *q, const strut_frame *fr, size_t i,
                       int deriv, tie_pts *t)
{
    member_points(m, q, fr, m->tie_node[2 * i], m->tie_node[2 * i + 1], deriv, t);
}

/* The energy of one spring member t between nodes na and nb (eqs.
   3.37-3.39): V added to *V, its gradient and Hessian. */
static tsg_status member_term(const tsg_model *m, const double *q, const strut_frame *fr,
                              const tsg_tie *t, size_t na, size_t nb, double *V, double *grad,
                              const hess_sink *hess)
{
    tie_pts tp;
    double ext, ten;
    int a;
    member_points(m, q, fr, na, nb, grad || hess, &tp);
    ext = tie_extension(t, tp.w);
    *V += 0.5 * t->k * ext * ext;
    if ((!grad && !hess) || tie_slack(t, tp.w))
        return TSG_OK;
    if (!(tp.w > 0))
        return TSG_EDOMAIN;
    ten = t->k * ext;
    if (grad)
        for (a = 0; a < tp.n; a++)
            grad[tp.idx[a]] += ten * tp.v[a];
    if (hess)
        tie_hessian(&tp, t->k - ten / tp.w, ten / tp.w, ten, hess);
    return TSG_OK;
}

/* An elastic strut as the spring tie of its energy. */
static tsg_tie bar_spring(const tsg_bar *b)
{
    tsg_tie t;
    memset(&t, 0, sizeof t);
    t.k = b->k, t.free_length = b->free_length, t.kind = TSG_TIE_SPRING;
    return t;
}

/* Pi = V - W of the general model (V and W each to *vout, *wout if not
   NULL) with its gradient and Hessian into *sink; fr: nbodies frames or
   NULL.  The energy of the ties and of the elastic struts, springs in
   tension and compression (member_term, eqs. 3.37-3.39).  The work of
   eqs. 3.26-3.36 per body: W_b = F . base + G . s + M_eps eps
   + M_beta beta (a floor base's constant F_z z0 left out, as the thesis
   does). */
tsg_status tsg_energy_eval_bodies(const tsg_model *m, const double *lv, const double *q,
                                  strut_frame *fr, double *pi, double *vout, double *wout,
                                  double *grad, const hess_sink *hess)
{
    double V = 0, W = 0;
    size_t i, b;
    tsg_status st;
    if (!m->finalised || (hess && !hess->add_entries))
        return TSG_EINVAL;
    if (grad)
        memset(grad, 0, m->nq * sizeof *grad);
    if (hess)
        hess->clear(hess);
    if (fr)
        for (b = 0; b < m->nbodies; b++)
            body_frame(m, q, b, &fr[b]);

    for (i = 0; i < m->nties; i++)
        if ((st = member_term(m, q, fr, &m->ties[i], m->tie_node[2 * i], m->tie_node[2 * i + 1], &V,
                              grad, hess)) != TSG_OK)
            return st;
    for (i = 0; i < m->nbars; i++) {
        const tsg_tie t = bar_spring(&m->bars[i]);
        if ((st = member_term(m, q, fr, &t, m->bars[i].node[0], m->bars[i].node[1], &V, grad,
                              hess)) != TSG_OK)
            return st;
    }

    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const double *v = lv + TSG_LV * b, *qb = q + B->off;
        int k;
        for (k = 0; k < B->nbase; k++) {
            W += v[TSG_LV_F + k] * qb[k];
            if (grad)
                grad[B->off + (size_t)k] -= v[TSG_LV_F + k];
        }
        if (B->strut) {
            const size_t e = B->off + B->nbase;
            strut_frame fl;
            const strut_frame *f = fr ? &fr[b] : &fl;
            if (!fr)
                body_frame(m, q, b, &fl);
            W += dot3(v + TSG_LV_G, f->s) + v[TSG_LV_MEPS] * qb[B->nbase] +
                 v[TSG_LV_MBETA] * qb[B->nbase + 1];
            if (grad) {
                grad[e] -= dot3(v + TSG_LV_G, f->se) + v[TSG_LV_MEPS];
                grad[e + 1] -= dot3(v + TSG_LV_G, f->sb) + v[TSG_LV_MBETA];
            }
            if (hess) {
                double h[3], H[4];
                const size_t idx[2] = { e, e + 1 };
                load_hessian_angles(v, f, h);
                H[0] = h[0], H[1] = H[2] = h[1], H[3] = h[2];
                hess->add_entries(hess, 2, idx, H);
            }
        }
    }
    if (hess && hess->finish)
        hess->finish(hess);
    if (pi)
        *pi = V - W;
    if (vout)
        *vout = V;
    if (wout)
        *wout = W;
    return TSG_OK;
}

/* lambda F at node `node`, the point (body, c) of its owner: F . base
   + (c F) . s into the body's load vector. */
static void add_node_force(const tsg_model *m, size_t node, double lambda, const double F[3],
                           double *lv)
{
    const size_t b = m->node_body[node];
    const double c = m->bodies[b].strut ? tsg_body_c(m, b, m->node_tip[node]) : 0;
    double *v = lv + TSG_LV * b;
    int k;
    for (k = 0; k < 3; k++) {
        v[TSG_LV_F + k] += lambda * F[k];
        v[TSG_LV_G + k] += c * lambda * F[k];
    }
}

tsg_status tsg_model_load_vector_bodies(const tsg_model *m, double lambda, const double *qref,
                                        double *lv)
{
    size_t i;
    if (!m->finalised)
        return TSG_EINVAL;
    memset(lv, 0, TSG_LV * m->nbodies * sizeof *lv);
    if (m->nturning && !qref)
        return TSG_EINVAL;
    for (i = 0; i < m->nloads; i++) {
        /* a strut's loads (eqs. 3.26-3.36): `at` from its first node */
        const tsg_load *l = &m->loads[i];
        const size_t j = l->strut;
        const int flipped = m->bodies[j].node[0] != m->strut_node[2 * j];
        const double c = flipped ? m->length[j] - l->at : l->at;
        double *v = lv + TSG_LV * j, F[3];
        int k;
        if (l->kind == TSG_LOAD_TURNING) {
            /* Section 4.5 with docs/model.md erratum 6 */
            double p[3], theta;
            tsg_model_body_point(m, qref, j, (l->reference == TSG_TOP) != flipped, p);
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
            v[TSG_LV_G + k] += c * F[k];
        }
        v[TSG_LV_MEPS] += lambda * l->moment_eps;
        v[TSG_LV_MBETA] += lambda * l->moment_beta;
    }
    for (i = 0; i < m->nnode_loads; i++)
        add_node_force(m, m->node_loads[i].node, lambda, m->node_loads[i].force, lv);
    if (m->strut_weight > 0) {
        /* gravity: each strut's weight at its middle; a rigid strut's, a
           force at c = L / 2 from its base; an elastic strut's, half at
           each node (its middle's work, exact) */
        const double half[3] = { 0, 0, -0.5 * m->strut_weight };
        for (i = 0; i < m->n; i++) {
            double *v = lv + TSG_LV * i;
            v[TSG_LV_F + 2] -= lambda * m->strut_weight;
            v[TSG_LV_G + 2] -= 0.5 * m->length[i] * lambda * m->strut_weight;
        }
        for (i = 0; i < m->nbars; i++) {
            add_node_force(m, m->bars[i].node[0], lambda, half, lv);
            add_node_force(m, m->bars[i].node[1], lambda, half, lv);
        }
    }
    return TSG_OK;
}

/* --- equality constraints h(q) = 0 (tsg_energy.h) --- */

/* Number of TSG_EQ_SHARED records: they come first, 3 equations each. */
static size_t nshared(const tsg_model *m)
{
    return (m->neq - m->neqc) / 2;
}

/* Record and component of equation i. */
static const tsg_eqc *equation(const tsg_model *m, size_t i, int *comp)
{
    const size_t ns = nshared(m);
    if (i < 3 * ns) {
        *comp = (int)(i % 3);
        return &m->eqc[i / 3];
    }
    *comp = m->eqc[ns + (i - 3 * ns)].comp;
    return &m->eqc[ns + (i - 3 * ns)];
}

tsg_status tsg_equality(const tsg_model *m, const double *q, double *h)
{
    size_t i;
    if (!m->general)
        return TSG_OK;
    if (!m->finalised)
        return TSG_EINVAL;
    for (i = 0; i < m->neq; i++) {
        int c;
        const tsg_eqc *e = equation(m, i, &c);
        double p[3], r[3];
        tsg_model_body_point(m, q, e->obody, e->otip, r);
        if (e->kind == TSG_EQ_SHARED) {
            tsg_model_body_point(m, q, e->body, e->tip, p);
            h[i] = p[c] - r[c]; /* p_S(node) - p_owner(node) */
        } else {
            h[i] = r[c] - e->value; /* the supported component at its start */
        }
    }
    return TSG_OK;
}

size_t tsg_equality_gradient(const tsg_model *m, const double *q, size_t i, size_t idx[TSG_EQ_NNZ],
                             double val[TSG_EQ_NNZ])
{
    int c, side, a;
    size_t nnz = 0;
    const tsg_eqc *e;
    if (!m->general || !m->finalised || i >= m->neq)
        return 0;
    e = equation(m, i, &c);
    for (side = 0; side < (e->kind == TSG_EQ_SHARED ? 2 : 1); side++) {
        /* side 0: the owner's point (sign -1 for a shared node), 1: the strut's */
        const double sg = e->kind == TSG_EQ_SHARED && side == 0 ? -1.0 : 1.0;
        body_pt P = { 0 };
        point_eval(m, q, NULL, side ? e->body : e->obody, side ? e->tip : e->otip, &P);
        for (a = 0; a < P.n; a++)
            if (a >= (P.ang >= 0 ? P.ang : P.n) || a == c) {
                /* a base column e_a enters component c only if a == c */
                idx[nnz] = P.idx[a];
                val[nnz++] = sg * P.D[a][c];
            }
    }
    return nnz;
}

tsg_status tsg_equality_hessian_sink(const tsg_model *m, const double *q, const double *mu,
                                     const hess_sink *sink)
{
    size_t i;
    if (!m->general)
        return TSG_OK;
    if (!m->finalised || !sink->add_entries)
        return TSG_EINVAL;
    for (i = 0; i < m->neq; i++) {
        int c, side;
        const tsg_eqc *e = equation(m, i, &c);
        if (mu[i] == 0)
            continue;
        for (side = 0; side < (e->kind == TSG_EQ_SHARED ? 2 : 1); side++) {
            const double sg = e->kind == TSG_EQ_SHARED && side == 0 ? -1.0 : 1.0;
            double ec[3] = { 0, 0, 0 }, H[4] = { 0, 0, 0, 0 };
            body_pt P;
            point_eval(m, q, NULL, side ? e->body : e->obody, side ? e->tip : e->otip, &P);
            if (P.ang < 0)
                continue; /* linear in q */
            ec[c] = 1;
            add_angle_terms(H, 2, 0, sg * mu[i] * P.c, P.f, ec);
            sink->add_entries(sink, 2, P.idx + P.ang, H);
        }
    }
    if (sink->finish)
        sink->finish(sink);
    return TSG_OK;
}

/* --- inequality constraints g(q) >= 0 of a general model (tsg_energy.h) --- */

/* Whether node i rests on the floor constraint (TSG_CON_GROUND): every
   node not supported in z. */
static int on_floor(const tsg_model *m, size_t i)
{
    return !(m->support[i] & TSG_SUPPORT_Z);
}

size_t tsg_constraints_count_bodies(const tsg_model *m, unsigned flags)
{
    size_t i, n = (flags & TSG_CON_TENSION) ? m->nties : 0;
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->nnodes; i++)
            n += (size_t)on_floor(m, i);
    return n;
}

/* Constraint k of flags: a tie (*tie set) or a node on the floor (*node). */
static void which_constraint(const tsg_model *m, unsigned flags, size_t k, size_t *tie,
                             size_t *node)
{
    const size_t nt = (flags & TSG_CON_TENSION) ? m->nties : 0;
    size_t i;
    *tie = *node = (size_t)-1;
    if (k < nt) {
        *tie = k;
        return;
    }
    k -= nt;
    for (i = 0; i < m->nnodes; i++)
        if (on_floor(m, i) && k-- == 0) {
            *node = i;
            return;
        }
}

tsg_status tsg_constraints_bodies(const tsg_model *m, unsigned flags, const double *q, double *g)
{
    size_t i, k = 0;
    if (!m->finalised)
        return TSG_EINVAL;
    if (flags & TSG_CON_TENSION)
        for (i = 0; i < m->nties; i++) {
            tie_pts tp;
            tie_points(m, q, NULL, i, 0, &tp);
            g[k++] = tp.w - m->ties[i].free_length;
        }
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->nnodes; i++)
            if (on_floor(m, i)) {
                double p[3];
                tsg_model_body_point(m, q, m->node_body[i], m->node_tip[i], p);
                g[k++] = p[2];
            }
    return TSG_OK;
}

size_t tsg_constraint_gradient_bodies(const tsg_model *m, unsigned flags, const double *q, size_t k,
                                      size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ])
{
    size_t tie, node, nnz = 0, c;
    int a;
    if (!m->finalised)
        return 0;
    which_constraint(m, flags, k, &tie, &node);
    if (tie != (size_t)-1) {
        /* dw/dq = u . dd/dq; both ends on one body add up */
        tie_pts tp;
        tie_points(m, q, NULL, tie, 1, &tp);
        for (a = 0; a < tp.n; a++) {
            for (c = 0; c < nnz && idx[c] != tp.idx[a]; c++)
                ;
            if (c == nnz)
                idx[nnz] = tp.idx[a], val[nnz++] = 0;
            val[c] += tp.v[a];
        }
        return nnz;
    }
    if (node != (size_t)-1) {
        /* dp_z/dq: the base's z (if it moves) and c R0 s_eps, s_beta's z */
        body_pt P;
        point_eval(m, q, NULL, m->node_body[node], m->node_tip[node], &P);
        for (a = 0; a < P.n; a++)
            if (P.D[a][2] != 0 || a >= (P.ang >= 0 ? P.ang : P.n)) {
                idx[nnz] = P.idx[a];
                val[nnz++] = P.D[a][2];
            }
        return nnz;
    }
    return 0;
}

tsg_status tsg_constraints_hessian_bodies(const tsg_model *m, unsigned flags, const double *q,
                                          const double *mult, const hess_sink *sink)
{
    const size_t nc = tsg_constraints_count_bodies(m, flags);
    size_t k, tie, node;
    if (!m->finalised || !sink->add_entries)
        return TSG_EINVAL;
    for (k = 0; k < nc; k++) {
        if (mult[k] == 0)
            continue;
        which_constraint(m, flags, k, &tie, &node);
        if (tie != (size_t)-1) {
            tie_pts tp;
            tie_points(m, q, NULL, tie, 1, &tp);
            if (!(tp.w > 0))
                return TSG_EDOMAIN;
            tie_hessian(&tp, -mult[k] / tp.w, mult[k] / tp.w, mult[k], sink);
        } else if (node != (size_t)-1) {
            const double ez[3] = { 0, 0, 1 };
            double H[4] = { 0, 0, 0, 0 };
            body_pt P;
            point_eval(m, q, NULL, m->node_body[node], m->node_tip[node], &P);
            if (P.ang < 0)
                continue; /* linear in q */
            add_angle_terms(H, 2, 0, mult[k] * P.c, P.f, ez);
            sink->add_entries(sink, 2, P.idx + P.ang, H);
        }
    }
    if (sink->finish)
        sink->finish(sink);
    return TSG_OK;
}
