/* SPDX-License-Identifier: MIT */
/* Verification of a state of a structure of nodes and members
   (tsg_verify.h, docs/solver.md "Verification of a structure of nodes"),
   by code independent of the energy's derivatives and of the solver:
   - the generalized residual, the virtual work of the tie forces and the
     loads (eqs. 3.43-3.46 at any point (body, c)) on every free
     coordinate, plus J^T mu with mu the least-squares multipliers of the
     equality constraints computed here;
   - the nodal balance in node space: tie tensions and loads at the nodes
     (a strut's loads split to its two nodes by the lever rule), unknowns
     the rigid struts' axial forces (compression positive) and the
     reactions at supported components, by least squares (the equilibrium
     matrix of the struts and supports, block by block: src/linalg/lsq.h); its largest imbalance, and the
     balance of the reactions with the loads (force and moment);
   - the stability class from the Hessian of the Lagrangian on the
     constraints' tangent space with the gauge modes removed. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
#include "linalg/lsq.h"
#include "physics/verify_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double norm3(const double *a)
{
    return sqrt(dot3(a, a));
}

/* R0 v into g (global axes). */
static void to_global(const double *R, const double *v, double *g)
{
    size_t k;
    for (k = 0; k < 3; k++)
        g[k] = R[3 * k] * v[0] + R[3 * k + 1] * v[1] + R[3 * k + 2] * v[2];
}

/* The directions R0 s_eps, R0 s_beta of strut body B at q (eq. 2.36
   differentiated). */
static void angle_axes(const tsg_body *B, const double *q, double se[3], double sb[3])
{
    const double e = q[B->off + B->nbase], b = q[B->off + B->nbase + 1];
    const double le[3] = { 0, -cos(e) * cos(b), -sin(e) * cos(b) };
    const double lb[3] = { cos(b), sin(e) * sin(b), -cos(e) * sin(b) };
    to_global(B->R0, le, se);
    to_global(B->R0, lb, sb);
}

/* f += (dp/dq)^T F for the point (body b, tip) at q: the base's
   components, and c F . R0 s_eps, c F . R0 s_beta on the angles. */
static void add_point_force(const tsg_model *m, const double *q, size_t b, int tip,
                            const double F[3], double *f)
{
    const tsg_body *B = &m->bodies[b];
    size_t k;
    for (k = 0; k < B->nbase; k++)
        f[B->off + (size_t)k] += F[k];
    if (B->strut && tip) {
        double se[3], sb[3];
        const double c = m->length[b];
        angle_axes(B, q, se, sb);
        f[B->off + B->nbase] += c * dot3(F, se);
        f[B->off + B->nbase + 1] += c * dot3(F, sb);
    }
}

/* The tension of tie i of length w, with the constraint forces cf (may be
   NULL) added. */
static double tension(const tsg_model *m, const tsg_node_forces *cf, size_t i, double w)
{
    return tsg_tie_tension(&m->ties[i], w) + (cf && cf->tie_extra ? cf->tie_extra[i] : 0);
}

/* The floor's upward push on node i (cf may be NULL). */
static double floor_push(const tsg_node_forces *cf, size_t i)
{
    return cf && cf->node_up ? cf->node_up[i] : 0;
}

/* tsg_residual_nodes with the constraint forces cf (may be NULL): each as
   a force at its point. */
static tsg_status residual_nodes(const tsg_model *m, const double *lv, const double *q,
                                 const tsg_node_forces *cf, double *f, double *scale,
                                 double *escale)
{
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double sc = 0, es = 0;
    size_t i, b;
    size_t k;
    if (!m->general || !m->finalised)
        return TSG_EINVAL;
    if (f)
        memset(f, 0, m->nq * sizeof *f);
    /* ties and elastic struts: tension t along u, from each end toward the
       other (eq. 3.38; an elastic strut's t is negative in compression) */
    for (i = 0; i < m->nties + m->nbars; i++) {
        const int tie = i < m->nties;
        const tsg_bar *bar = tie ? NULL : &m->bars[i - m->nties];
        const size_t na = tie ? m->tie_node[2 * i] : bar->node[0],
                     nc = tie ? m->tie_node[2 * i + 1] : bar->node[1];
        const double k_i = tie ? m->ties[i].k : bar->k,
                     w0 = tie ? m->ties[i].free_length : bar->free_length;
        double p[3], r[3], u[3], w, ten, Fa[3], Fc[3];
        tsg_model_body_point(m, q, m->node_body[na], m->node_tip[na], p);
        tsg_model_body_point(m, q, m->node_body[nc], m->node_tip[nc], r);
        for (k = 0; k < 3; k++)
            u[k] = r[k] - p[k];
        w = norm3(u);
        if (!(w > 0))
            return TSG_EDOMAIN;
        ten = tie ? tension(m, cf, i, w) : k_i * (w - w0);
        for (k = 0; k < 3; k++) {
            u[k] /= w;
            Fa[k] = ten * u[k];
            Fc[k] = -ten * u[k];
        }
        if (f) {
            add_point_force(m, q, m->node_body[na], m->node_tip[na], Fa, f);
            add_point_force(m, q, m->node_body[nc], m->node_tip[nc], Fc, f);
        }
        sc = fmax(sc, k_i * fmax(w, w0) * lmax);
        es = fmax(es, fabs(ten) * lmax);
    }
    /* loads: W_b = F . base + G . s + M_eps eps + M_beta beta (eqs.
       3.26-3.36) */
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const double *v = lv + TSG_LV * b;
        if (f) {
            for (k = 0; k < B->nbase; k++)
                f[B->off + (size_t)k] += v[TSG_LV_F + k];
            if (B->strut) {
                double se[3], sb[3];
                angle_axes(B, q, se, sb);
                f[B->off + B->nbase] += dot3(v + TSG_LV_G, se) + v[TSG_LV_MEPS];
                f[B->off + B->nbase + 1] += dot3(v + TSG_LV_G, sb) + v[TSG_LV_MBETA];
            }
        }
        es = fmax(es, fmax(norm3(v + TSG_LV_F) * lmax, norm3(v + TSG_LV_G)));
        es = fmax(es, fmax(fabs(v[TSG_LV_MEPS]), fabs(v[TSG_LV_MBETA])));
    }
    for (i = 0; i < m->nnodes; i++)
        if (floor_push(cf, i) != 0) {
            const double F[3] = { 0, 0, floor_push(cf, i) };
            if (f)
                add_point_force(m, q, m->node_body[i], m->node_tip[i], F, f);
            es = fmax(es, fabs(F[2]) * lmax);
        }
    if (scale)
        *scale = fmax(sc, es);
    if (escale)
        *escale = es;
    return TSG_OK;
}

tsg_status tsg_residual_nodes(const tsg_model *m, const double *lv, const double *q, double *f,
                              double *scale, double *escale)
{
    return residual_nodes(m, lv, q, NULL, f, scale, escale);
}

/* The dense Jacobian of the equality constraints (neq x nq) at q. */
static void equality_jacobian(const tsg_model *m, const double *q, double *J)
{
    size_t k, j;
    memset(J, 0, m->neq * m->nq * sizeof *J);
    for (k = 0; k < m->neq; k++) {
        size_t idx[TSG_EQ_NNZ];
        double val[TSG_EQ_NNZ];
        const size_t nz = tsg_equality_gradient(m, q, k, idx, val);
        for (j = 0; j < nz; j++)
            J[k * m->nq + idx[j]] += val[j];
    }
}

/* The generalized residual with the least-squares multipliers: mu
   minimises |D (f + J^T mu)| over the free coordinates, D the coordinate
   scales; f receives f + J^T mu. */
static tsg_status residual_with_multipliers(const tsg_model *m, const double *q, const double *wt,
                                            const unsigned char *held, double *f, double *mu)
{
    const size_t nq = m->nq, ne = m->neq;
    size_t nf = 0, i, k, r;
    double *J, *A, *bb;
    if (ne == 0)
        return TSG_OK;
    J = malloc(ne * nq * sizeof *J);
    A = malloc((nq * ne + 1) * sizeof *A);
    bb = malloc((nq + 1) * sizeof *bb);
    if (!J || !A || !bb) {
        free(J), free(A), free(bb);
        return TSG_ENOMEM;
    }
    equality_jacobian(m, q, J);
    for (i = 0; i < nq; i++)
        if (!held[i]) {
            for (k = 0; k < ne; k++)
                A[nf * ne + k] = wt[i] * J[k * nq + i];
            bb[nf++] = -wt[i] * f[i];
        }
    r = nf;
    if (tsg_lsq_dense(A, r, ne, bb, (double)(r > ne ? r : ne) * DBL_EPSILON, mu) != 0) {
        free(J), free(A), free(bb);
        return TSG_ENOMEM;
    }
    for (i = 0; i < nq; i++)
        for (k = 0; k < ne; k++)
            f[i] += J[k * nq + i] * mu[k];
    free(J), free(A), free(bb);
    return TSG_OK;
}

/* The loads of lv at the nodes (P, 3 nnodes, added): a node body's F at
   its node; a strut's W = F . base + G . s is that of G / L at its tip and
   F - G / L at its base (the lever rule, exact for a rigid bar).  A strut's
   generalized moments M_eps, M_beta on its chart's angles (eq. 3.36, the
   couple of eqs. 2.69-2.71) are, given q, the pair of forces P_c at its
   tip and -P_c at its base with L P_c . R0 s_eps = M_eps,
   L P_c . R0 s_beta = M_beta and P_c . s = 0: since s_eps, s_beta and s
   are orthogonal with |s_eps| = cos beta and |s_beta| = 1 (eq. 2.36
   differentiated), P_c = M_eps R0 s_eps / (L cos^2 beta) + M_beta R0 s_beta
   / L.  It does the couple's virtual work on every coordinate and has no
   net force, so the struts' forces and the reactions balance it as the
   thesis' joint does (its component along the strut, a spin, acts on no
   coordinate).  Returns 1 if some strut carries a moment that is left out
   (q NULL, or a strut at its chart's pole, cos beta = 0): not a two-force
   member then. */
static int node_loads(const tsg_model *m, const double *lv, const double *q, double *P)
{
    size_t b;
    size_t k;
    int moments = 0;
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const double *v = lv + TSG_LV * b;
        if (!B->strut) {
            for (k = 0; k < 3; k++)
                P[3 * B->node[0] + k] += v[TSG_LV_F + k];
            continue;
        }
        for (k = 0; k < 3; k++) {
            const double tip = v[TSG_LV_G + k] / m->length[b];
            P[3 * B->node[1] + k] += tip;
            P[3 * B->node[0] + k] += v[TSG_LV_F + k] - tip;
        }
        if (v[TSG_LV_MEPS] != 0 || v[TSG_LV_MBETA] != 0) {
            const double cb = q ? cos(q[B->off + B->nbase + 1]) : 0;
            double se[3], sb[3];
            if (cb == 0) {
                moments = 1;
                continue;
            }
            angle_axes(B, q, se, sb);
            for (k = 0; k < 3; k++) {
                const double pc =
                    (v[TSG_LV_MEPS] * se[k] / (cb * cb) + v[TSG_LV_MBETA] * sb[k]) / m->length[b];
                P[3 * B->node[1] + k] += pc;
                P[3 * B->node[0] + k] -= pc;
            }
        }
    }
    return moments;
}

/* The nodal balance at node positions x: P (3 nnodes) the tie forces and
   loads at the nodes; unknowns the strut forces N (compression positive:
   N (x_i - x_j) / L on node i) and the reactions at supported components;
   by least squares on the equilibrium matrix's columns, block by block
   (tsg_lsq_blocks: exact, and O(size) when each group of struts joined by
   shared nodes is small, as in a class-1 structure).  *imbalance: the
   largest |component| of the balance left. */
static tsg_status nodal_balance(const tsg_model *m, const double *x, const double *P, double *N,
                                double *R, double *imbalance)
{
    const size_t nn = m->nnodes, ns = m->n, rows = 3 * nn;
    size_t nc = 0, i, k, col, j, e;
    size_t *colptr, *rowind;
    double *val, *b, *sol, big = 0;
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            nc += (m->support[i] >> k) & 1u;
    colptr = malloc((ns + nc + 1) * sizeof *colptr);
    rowind = malloc((6 * ns + nc + 1) * sizeof *rowind);
    val = malloc((6 * ns + nc + 1) * sizeof *val);
    b = malloc((rows + 1) * sizeof *b);
    sol = malloc((ns + nc + 1) * sizeof *sol);
    if (!colptr || !rowind || !val || !b || !sol) {
        free(colptr), free(rowind), free(val), free(b), free(sol);
        return TSG_ENOMEM;
    }
    /* column j < ns: strut j, u / l at its first node, -u / l at its
       second; then one unit column per supported component */
    for (j = 0, e = 0; j < ns; j++) {
        const size_t a = m->strut_node[2 * j], c = m->strut_node[2 * j + 1];
        double u[3];
        colptr[j] = e;
        for (k = 0; k < 3; k++)
            u[k] = x[3 * a + k] - x[3 * c + k];
        const double l = norm3(u);
        for (k = 0; k < 3; k++) {
            rowind[e] = 3 * a + k, val[e++] = u[k] / l;
            rowind[e] = 3 * c + k, val[e++] = -u[k] / l;
        }
    }
    col = ns;
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            if ((m->support[i] >> k) & 1u) {
                colptr[col++] = e;
                rowind[e] = 3 * i + k, val[e++] = 1;
            }
    colptr[col] = e;
    for (i = 0; i < rows; i++)
        b[i] = -P[i];
    if (tsg_lsq_blocks(rows, ns + nc, colptr, rowind, val, b,
                       (double)(rows > ns + nc ? rows : ns + nc) * DBL_EPSILON, sol) != 0) {
        free(colptr), free(rowind), free(val), free(b), free(sol);
        return TSG_ENOMEM;
    }
    /* the balance left, recomputed from the coordinates: P + A sol into b */
    for (i = 0; i < rows; i++)
        b[i] = P[i];
    for (j = 0; j < ns + nc; j++)
        for (e = colptr[j]; e < colptr[j + 1]; e++)
            b[rowind[e]] += val[e] * sol[j];
    for (i = 0; i < rows; i++)
        big = fmax(big, fabs(b[i]));
    *imbalance = big;
    if (N)
        memcpy(N, sol, ns * sizeof *N);
    if (R) {
        memset(R, 0, rows * sizeof *R);
        col = ns;
        for (i = 0; i < nn; i++)
            for (k = 0; k < 3; k++)
                if ((m->support[i] >> k) & 1u)
                    R[3 * i + k] = sol[col++];
    }
    free(colptr), free(rowind), free(val), free(b), free(sol);
    return TSG_OK;
}

tsg_status tsg_verify_nodes(const tsg_model *m, const double *lv, const double *q, double *f,
                            double *mu, double *x, double *strut_force, double *reaction,
                            tsg_node_check *out)
{
    return tsg_verify_nodes_constrained(m, lv, q, NULL, f, mu, x, strut_force, reaction, out);
}

tsg_status tsg_verify_nodes_constrained(const tsg_model *m, const double *lv, const double *q,
                                        const tsg_node_forces *cf, double *f, double *mu, double *x,
                                        double *strut_force, double *reaction, tsg_node_check *out)
{
    const size_t nq = m->nq, nn = m->nnodes;
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double *wt = NULL, *ff = NULL, *mm = NULL, *xx = NULL, *P = NULL, *R = NULL, *h = NULL;
    unsigned char *held = NULL;
    size_t i, k;
    tsg_status st;
    memset(out, 0, sizeof *out);
    if (!m->general || !m->finalised)
        return TSG_EINVAL;
    wt = malloc((nq + 1) * sizeof *wt);
    ff = f ? f : malloc((nq + 1) * sizeof *ff);
    mm = mu ? mu : malloc((m->neq + 1) * sizeof *mm);
    xx = x ? x : malloc((3 * nn + 1) * sizeof *xx);
    P = calloc(3 * nn + 1, sizeof *P);
    R = reaction ? reaction : malloc((3 * nn + 1) * sizeof *R);
    h = malloc((m->neq + 1) * sizeof *h);
    held = malloc(nq + 1);
    st = TSG_ENOMEM;
    if (!wt || !ff || !mm || !xx || !P || !R || !h || !held)
        goto out;
    tsg_model_coord_scales(m, lmax, wt, NULL);
    tsg_model_held(m, held);
    /* 1: the generalized residual, constraint forces by least squares */
    st = residual_nodes(m, lv, q, cf, ff, &out->residual_scale, &out->energy_scale);
    if (st == TSG_OK)
        st = residual_with_multipliers(m, q, wt, held, ff, mm);
    if (st != TSG_OK)
        goto out;
    out->residual_max = 0;
    for (i = 0; i < nq; i++)
        if (!held[i])
            out->residual_max = fmax(out->residual_max, fabs(ff[i]) * wt[i]);
    tsg_equality(m, q, h);
    for (i = 0; i < m->neq; i++)
        out->constraint_max = fmax(out->constraint_max, fabs(h[i]));
    /* 2: the nodal balance */
    tsg_model_node_positions(m, q, xx);
    for (i = 0; i < m->nties + m->nbars; i++) {
        /* a tie's tension, an elastic strut's -force (its own law at the
           node positions, not the energy's) */
        const int tie = i < m->nties;
        const size_t a = tie ? m->tie_node[2 * i] : m->bars[i - m->nties].node[0],
                     c = tie ? m->tie_node[2 * i + 1] : m->bars[i - m->nties].node[1];
        double u[3], w, t;
        for (k = 0; k < 3; k++)
            u[k] = xx[3 * c + k] - xx[3 * a + k];
        w = norm3(u);
        t = tie ? tension(m, cf, i, w) : -tsg_model_bar_force(m, i - m->nties, xx);
        if (!tie && strut_force)
            strut_force[m->n + i - m->nties] = -t;
        for (k = 0; k < 3; k++) {
            P[3 * a + k] += t * u[k] / w;
            P[3 * c + k] -= t * u[k] / w;
        }
        out->nodal_scale = fmax(out->nodal_scale, fabs(t));
    }
    out->two_force = !node_loads(m, lv, q, P);
    for (i = 0; i < nn; i++)
        P[3 * i + 2] += floor_push(cf, i);
    for (i = 0; i < 3 * nn; i++)
        out->nodal_scale = fmax(out->nodal_scale, fabs(P[i]));
    st = nodal_balance(m, xx, P, strut_force, R, &out->nodal_imbalance);
    if (st != TSG_OK)
        goto out;
    /* the floor's push is a reaction too */
    for (i = 0; i < nn; i++)
        R[3 * i + 2] += floor_push(cf, i);
    /* 3: the reactions' balance with the loads: total force, and total
       moment about the centroid over lmax */
    {
        double Fl[3] = { 0, 0, 0 }, Ml[3] = { 0, 0, 0 }, c0[3] = { 0, 0, 0 }, arm = 0;
        for (i = 0; i < nn; i++)
            for (k = 0; k < 3; k++)
                c0[k] += xx[3 * i + k] / (double)nn;
        /* the loads alone at the nodes (P less the ties, which balance in
           pairs) */
        memset(P, 0, 3 * nn * sizeof *P);
        node_loads(m, lv, q, P);
        for (i = 0; i < nn; i++) {
            double F[3], r[3];
            for (k = 0; k < 3; k++) {
                F[k] = P[3 * i + k] + R[3 * i + k];
                r[k] = xx[3 * i + k] - c0[k];
                Fl[k] += F[k];
            }
            arm += norm3(r);
            Ml[0] += r[1] * F[2] - r[2] * F[1];
            Ml[1] += r[2] * F[0] - r[0] * F[2];
            Ml[2] += r[0] * F[1] - r[1] * F[0];
        }
        out->reaction_balance = fmax(norm3(Fl), norm3(Ml) / lmax);
        out->reaction_lever = sqrt(3.0) * fmax((double)nn, arm / lmax);
    }
out:
    free(wt), free(P), free(h), free(held);
    if (!f)
        free(ff);
    if (!mu)
        free(mm);
    if (!x)
        free(xx);
    if (!reaction)
        free(R);
    return st;
}

tsg_status tsg_stability_nodes(const tsg_model *m, const double *lv, const double *q,
                               const double *mu, const double *T, size_t k, double rank_tol,
                               double eig_tol, double *eig, size_t *neig, tsg_stab_class *cls,
                               size_t *index)
{
    return tsg_stability_nodes_constrained(m, lv, q, mu, 0, NULL, T, k, rank_tol, eig_tol, eig,
                                           neig, cls, index);
}

/* The null space of the nr x nf row-major M (nr < nf) by the singular
   values of its rows: a right singular vector of M counts as null if its
   singular value is at most rank_tol times the largest and than 1 (and
   each of the nf - nr beyond the rank of nr rows).  Its orthonormal basis
   into the columns of Z (nf x nf row-major, the first *nz columns used).
   0, or -1 (out of memory, or the SVD failed). */
static int null_space_wide(const double *M, size_t nr, size_t nf, double rank_tol, double *Z,
                           size_t *nz)
{
    double *t = malloc((nf * nr + 1) * sizeof *t), *Q = malloc((nf * nf + 1) * sizeof *Q);
    double *R = malloc((nf * nr + 1) * sizeof *R), *A = malloc((nr * nr + 1) * sizeof *A);
    double *W = malloc((nr * nr + 1) * sizeof *W), *sv = malloc((nr + 1) * sizeof *sv);
    double *tau = malloc((nr + 1) * sizeof *tau), *work = malloc((nr + 1) * sizeof *work);
    size_t i, j, a, c;
    int rc = -1;
    *nz = 0;
    if (!t || !Q || !R || !A || !W || !sv || !tau || !work)
        goto out;
    if (nr == 0) {
        for (a = 0; a < nf; a++)
            for (j = 0; j < nf; j++)
                Z[a * nf + j] = a == j;
        *nz = nf;
        rc = 0;
        goto out;
    }
    for (a = 0; a < nf; a++) /* t = M^T */
        for (i = 0; i < nr; i++)
            t[a * nr + i] = M[i * nf + a];
    if (tsg_qr(t, nf, nr, tau, Q, R) != 0)
        goto out;
    for (i = 0; i < nr; i++) /* A = R^T, the top nr x nr of R transposed */
        for (j = 0; j < nr; j++)
            A[i * nr + j] = R[j * nr + i];
    if (tsg_svd(A, nr, nr, W, sv, work) != 0)
        goto out;
    for (j = 0; j < nr; j++)
        if (!(sv[j] > rank_tol * fmax(sv[0], 1.0))) {
            for (a = 0; a < nf; a++) { /* (Q1 W)_j */
                double d = 0;
                for (c = 0; c < nr; c++)
                    d += Q[a * nf + c] * W[c * nr + j];
                Z[a * nf + *nz] = d;
            }
            (*nz)++;
        }
    for (j = nr; j < nf; j++, (*nz)++)
        for (a = 0; a < nf; a++)
            Z[a * nf + *nz] = Q[a * nf + j];
    rc = 0;
out:
    free(t), free(Q), free(R), free(A), free(W), free(sv), free(tau), free(work);
    return rc;
}

tsg_status tsg_stability_nodes_constrained(const tsg_model *m, const double *lv, const double *q,
                                           const double *mu, unsigned flags, const double *cmult,
                                           const double *T, size_t k, double rank_tol,
                                           double eig_tol, double *eig, size_t *neig,
                                           tsg_stab_class *cls, size_t *index)
{
    const size_t nc = cmult ? tsg_constraints_count(m, flags) : 0;
    size_t ncr = 0, *held_rows = NULL; /* the inequalities held, cmult != 0 */
    double *cneg = NULL;
    const size_t nq = m->nq, ne0 = m->neq;
    size_t ne = ne0;
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double *H = NULL, *wt = NULL, *J = NULL, *M = NULL, *V = NULL, *s = NULL, *w = NULL;
    double *Z = NULL, *HZ = NULL, *Hz = NULL, escale = 0, *mneg = NULL;
    unsigned char *held = NULL;
    size_t *fr = NULL, nf = 0, i, j, a, nr, rows, nz = 0;
    tsg_status st = TSG_ENOMEM;
    *neig = 0;
    *cls = TSG_STAB_UNKNOWN;
    *index = 0;
    if (!m->general || !m->finalised)
        return TSG_EINVAL;
    H = malloc((nq * nq + 1) * sizeof *H);
    wt = malloc((nq + 1) * sizeof *wt);
    J = malloc((ne * nq + 1) * sizeof *J);
    held = malloc(nq + 1);
    fr = malloc((nq + 1) * sizeof *fr);
    mneg = malloc((ne + 1) * sizeof *mneg);
    cneg = malloc((nc + 1) * sizeof *cneg);
    held_rows = malloc((nc + 1) * sizeof *held_rows);
    if (!H || !wt || !J || !held || !fr || !mneg || !cneg || !held_rows)
        goto out;
    for (i = 0; i < nc; i++) {
        cneg[i] = -cmult[i];
        if (cmult[i] != 0)
            held_rows[ncr++] = i;
    }
    st = tsg_energy(m, lv, q, NULL, NULL, H);
    if (st == TSG_OK && ne) {
        for (i = 0; i < ne; i++)
            mneg[i] = -mu[i];
        st = tsg_equality_hessian(m, q, mneg, H); /* H_L = H - sum mu d2h */
    }
    if (st == TSG_OK && ncr)
        st = tsg_constraints_hessian(m, flags, q, cneg, H); /* - sum mult d2g */
    if (st == TSG_OK)
        st = tsg_residual_nodes(m, lv, q, NULL, NULL, &escale);
    if (st != TSG_OK)
        goto out;
    st = TSG_ENOMEM;
    tsg_model_coord_scales(m, lmax, wt, NULL);
    tsg_model_held(m, held);
    for (i = 0; i < nq; i++)
        if (!held[i])
            fr[nf++] = i;
    /* the rows whose null space is the tangent space less the gauge, in the
       scaled coordinates y = D^-1 dq: J D / lmax, and the gauge tangents
       D^-1 T */
    ne = ne0 + ncr; /* the held inequalities are rows as the equalities */
    nr = ne + k;
    rows = nr > nf ? nr : nf;
    M = calloc(rows * nf + 1, sizeof *M);
    V = malloc((nf * nf + 1) * sizeof *V);
    s = malloc((nf + 1) * sizeof *s);
    w = malloc((3 * nf + 1) * sizeof *w);
    if (!M || !V || !s || !w)
        goto out;
    if (ne0)
        equality_jacobian(m, q, J);
    for (i = 0; i < ne0; i++)
        for (a = 0; a < nf; a++)
            M[i * nf + a] = J[i * nq + fr[a]] * wt[fr[a]] / lmax;
    for (i = 0; i < ncr; i++) {
        size_t idx[TSG_CON_NNZ], nnz, e;
        double val[TSG_CON_NNZ];
        nnz = tsg_constraint_gradient(m, flags, q, held_rows[i], idx, val);
        for (e = 0; e < nnz; e++)
            for (a = 0; a < nf; a++)
                if (fr[a] == idx[e])
                    M[(ne0 + i) * nf + a] += val[e] * wt[fr[a]] / lmax;
    }
    for (j = 0; j < k; j++)
        for (a = 0; a < nf; a++)
            M[(ne + j) * nf + a] = T[fr[a] * k + j] / wt[fr[a]];
    Z = malloc((nf * nf + 1) * sizeof *Z);
    if (!Z)
        goto out;
    if (nr < nf) {
        /* fewer rows than coordinates: M^T = Q [R; 0] (Householder), so
           that M = R^T Q1^T = U S (Q1 W)^T with R^T = U S W^T (the SVD of
           the nr x nr R^T): the right singular vectors of M are Q1 W, of
           the singular values of R, and Q2, of zeros -- M's SVD at a
           fraction of its cost (Golub and Van Loan, Section 5.4.5) */
        if (null_space_wide(M, nr, nf, rank_tol, Z, &nz) != 0) {
            st = TSG_ESINGULAR;
            goto out;
        }
    } else {
        if (nf && tsg_svd(M, rows, nf, V, s, w) != 0) {
            st = TSG_ESINGULAR;
            goto out;
        }
        /* Z: the right singular vectors of (numerically) zero singular
           values */
        for (j = 0; j < nf; j++)
            if (!(s[j] > rank_tol * fmax(s[0], 1.0))) {
                for (a = 0; a < nf; a++)
                    Z[a * nf + nz] = V[a * nf + j];
                nz++;
            }
    }
    /* Hz = Z^T (D H_L D) Z, energies; D H_L D on the free coordinates
       into HZ first, and Hz = it where there is no row (Z = I) */
    HZ = malloc((nf * (nf > nz ? nf : nz) + 1) * sizeof *HZ);
    Hz = malloc((nz * nz + 1) * sizeof *Hz);
    if (!HZ || !Hz)
        goto out;
    for (a = 0; a < nf; a++)
        for (j = 0; j < nf; j++)
            HZ[a * nf + j] = H[fr[a] * nq + fr[j]] * wt[fr[a]] * wt[fr[j]];
    if (nr == 0)
        memcpy(Hz, HZ, nf * nf * sizeof *Hz);
    else {
        double *HD = H; /* H is not needed any more: (D H_L D) Z into it */
        size_t c;
        for (a = 0; a < nf; a++) {
            for (j = 0; j < nz; j++)
                HD[a * nz + j] = 0;
            for (c = 0; c < nf; c++) {
                const double h = HZ[a * nf + c];
                for (j = 0; j < nz; j++)
                    HD[a * nz + j] += h * Z[c * nf + j];
            }
        }
        for (i = 0; i < nz; i++)
            for (j = 0; j < nz; j++)
                Hz[i * nz + j] = 0;
        for (a = 0; a < nf; a++)
            for (i = 0; i < nz; i++) {
                const double z = Z[a * nf + i];
                for (j = 0; j < nz; j++)
                    Hz[i * nz + j] += z * HD[a * nz + j];
            }
    }
    for (i = 0; i < nz; i++) /* symmetric to round-off: its mean */
        for (j = 0; j < i; j++)
            Hz[i * nz + j] = Hz[j * nz + i] = 0.5 * (Hz[i * nz + j] + Hz[j * nz + i]);
    if (nz) {
        double *work = malloc((3 * nz + 1) * sizeof *work);
        int rc = work ? tsg_symm_eigenvalues(Hz, nz, work, eig) : -1;
        free(work);
        if (rc != 0) {
            st = work ? TSG_ESINGULAR : TSG_ENOMEM;
            goto out;
        }
        /* ascending */
        for (i = 1; i < nz; i++)
            for (j = i; j > 0 && eig[j - 1] > eig[j]; j--) {
                double t = eig[j];
                eig[j] = eig[j - 1];
                eig[j - 1] = t;
            }
    }
    *neig = nz;
    *cls = nz ? tsg_stab_classify(eig, nz, eig_tol, escale, index, NULL) : TSG_STAB_MINIMUM;
    st = TSG_OK;
out:
    free(H), free(wt), free(J), free(held), free(fr), free(mneg), free(M), free(V), free(s);
    free(w), free(Z), free(HZ), free(Hz), free(cneg), free(held_rows);
    return st;
}

/* Adds scale times the Pluecker line from p toward r (tsg_plucker: [u; p x u])
   to the wrench w (about the origin); 0 if p and r coincide. */
static int add_line(const double *p, const double *r, double scale, double *w)
{
    double line[6];
    size_t k;
    if (tsg_plucker(p, r, line) != TSG_OK)
        return 0;
    for (k = 0; k < 6; k++)
        w[k] += scale * line[k];
    return 1;
}

/* Adds the point force F at p ([F; p x F]) to the wrench w. */
static void add_point(const double *p, const double *F, double *w)
{
    w[0] += F[0], w[1] += F[1], w[2] += F[2];
    w[3] += p[1] * F[2] - p[2] * F[1];
    w[4] += p[2] * F[0] - p[0] * F[2];
    w[5] += p[0] * F[1] - p[1] * F[0];
}

tsg_status tsg_newton3_nodes(const tsg_model *m, const double *lv, const double *x,
                             const double *strut_force, const double *reaction,
                             const double *tie_extra, double *max_dev)
{
    const size_t nn = m ? m->nnodes : 0;
    const double lmax = m && tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    double *W, *P, dev = 0;
    size_t *at, *on;
    size_t i, j, k, e;
    int moments;
    if (!m || !lv || !x || !strut_force || !reaction || !max_dev || !m->general || !m->finalised)
        return TSG_EINVAL;
    *max_dev = NAN;
    W = calloc(6 * nn + 1, sizeof *W);
    P = calloc(3 * nn + 1, sizeof *P);
    at = calloc(nn + 2, sizeof *at);
    on = malloc((2 * m->n + 1) * sizeof *on);
    if (!W || !P || !at || !on) {
        free(W), free(P), free(at), free(on);
        return TSG_ENOMEM;
    }
    /* the struts at each node: on[at[i] .. at[i + 1]) */
    for (j = 0; j < 2 * m->n; j++)
        at[m->strut_node[j] + 2]++;
    for (i = 0; i < nn; i++)
        at[i + 2] += at[i + 1];
    for (j = 0; j < 2 * m->n; j++)
        on[at[m->strut_node[j] + 1]++] = j / 2;
    /* the wrench of what acts on each node but its struts: the tie forces
       along the ties' lines (eq. 2.22 with the tension, as Table 4.14),
       the loads (lever-rule shares of each strut's) and the reactions, as
       point forces */
    for (i = 0; i < m->nties; i++) {
        const size_t a = m->tie_node[2 * i], c = m->tie_node[2 * i + 1];
        const double *pa = x + 3 * a, *pc = x + 3 * c;
        const double w =
            sqrt((pc[0] - pa[0]) * (pc[0] - pa[0]) + (pc[1] - pa[1]) * (pc[1] - pa[1]) +
                 (pc[2] - pa[2]) * (pc[2] - pa[2]));
        const double t = tsg_tie_tension(&m->ties[i], w) + (tie_extra ? tie_extra[i] : 0);
        if (!add_line(pa, pc, t, W + 6 * a) || !add_line(pc, pa, t, W + 6 * c)) {
            free(W), free(P), free(at), free(on);
            return TSG_EDOMAIN;
        }
    }
    /* elastic struts: their force (compression positive) along their line,
       as a tie's tension with the other sign */
    for (i = 0; i < m->nbars; i++) {
        const size_t a = m->bars[i].node[0], c = m->bars[i].node[1];
        const double t = -strut_force[m->n + i];
        if (!add_line(x + 3 * a, x + 3 * c, t, W + 6 * a) ||
            !add_line(x + 3 * c, x + 3 * a, t, W + 6 * c)) {
            free(W), free(P), free(at), free(on);
            return TSG_EDOMAIN;
        }
    }
    moments = node_loads(m, lv, NULL, P);
    for (i = 0; i < nn; i++) {
        add_point(x + 3 * i, P + 3 * i, W + 6 * i);
        add_point(x + 3 * i, reaction + 3 * i, W + 6 * i);
    }
    /* each strut S: the wrench of everything at its two nodes except its
       own axial force, the other struts' at a shared node included (a
       compression N_T pushes the node along T's line away from T's other
       node); zero for a two-force member in equilibrium, in Pluecker
       coordinates about S's first node */
    for (j = 0; j < m->n && !moments; j++) {
        const size_t *sn = m->strut_node + 2 * j;
        double ws[6] = { 0 }, mb[3];
        for (e = 0; e < 2; e++) {
            const size_t i0 = sn[e];
            size_t a;
            for (k = 0; k < 6; k++)
                ws[k] += W[6 * i0 + k];
            for (a = at[i0]; a < at[i0 + 1]; a++) {
                const size_t t = on[a], *tn = m->strut_node + 2 * t;
                if (t == j)
                    continue;
                add_line(x + 3 * (tn[0] == i0 ? tn[1] : tn[0]), x + 3 * i0, strut_force[t], ws);
            }
        }
        /* the moment about the first node: M - x_a x F */
        {
            const double *pa = x + 3 * sn[0];
            mb[0] = ws[3] - (pa[1] * ws[2] - pa[2] * ws[1]);
            mb[1] = ws[4] - (pa[2] * ws[0] - pa[0] * ws[2]);
            mb[2] = ws[5] - (pa[0] * ws[1] - pa[1] * ws[0]);
        }
        for (k = 0; k < 3; k++)
            dev = fmax(dev, fmax(lmax * fabs(ws[k]), fabs(mb[k])));
    }
    free(W), free(P), free(at), free(on);
    if (!moments)
        *max_dev = dev;
    return TSG_OK;
}
