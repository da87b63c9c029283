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
     matrix of the struts and supports); its largest imbalance, and the
     balance of the reactions with the loads (force and moment);
   - the stability class from the Hessian of the Lagrangian on the
     constraints' tangent space with the gauge modes removed. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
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

tsg_status tsg_residual_nodes(const tsg_model *m, const double *lv, const double *q, double *f,
                              double *scale, double *escale)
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
        ten = tie ? tsg_tie_tension(&m->ties[i], w) : k_i * (w - w0);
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
    if (scale)
        *scale = fmax(sc, es);
    if (escale)
        *escale = es;
    return TSG_OK;
}

/* Least squares min |A x - b| for the r x c matrix A (destroyed, row-major)
   by the SVD, singular values below tol times the largest dropped (the
   least-norm solution); x receives c numbers.  Returns 0, -1 if out of
   memory or the SVD fails. */
static int lsq(const double *A, size_t r, size_t c, const double *b, double tol, double *x)
{
    const size_t rows = r > c ? r : c;
    double *U = calloc(rows * c + 1, sizeof *U), *V = malloc((c * c + 1) * sizeof *V);
    double *s = malloc((c + 1) * sizeof *s), *w = malloc((c + 1) * sizeof *w);
    size_t i, j;
    int rc = -1;
    if (!U || !V || !s || !w)
        goto out;
    memcpy(U, A, r * c * sizeof *A);
    if (c == 0) {
        rc = 0;
        goto out;
    }
    if (tsg_svd(U, rows, c, V, s, w) != 0)
        goto out;
    for (j = 0; j < c; j++) {
        /* w_j = (u_j . b) / s_j */
        double d = 0;
        for (i = 0; i < r; i++)
            d += U[i * c + j] * b[i];
        w[j] = s[j] > tol * s[0] && s[j] > 0 ? d / s[j] : 0;
    }
    for (i = 0; i < c; i++) {
        double d = 0;
        for (j = 0; j < c; j++)
            d += V[i * c + j] * w[j];
        x[i] = d;
    }
    rc = 0;
out:
    free(U), free(V), free(s), free(w);
    return rc;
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
    if (lsq(A, r, ne, bb, (double)(r > ne ? r : ne) * DBL_EPSILON, mu) != 0) {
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
   F - G / L at its base (the lever rule, exact for a rigid bar).  Returns
   1 if some strut carries a generalized moment (then not a two-force
   member: its moment is left out here). */
static int node_loads(const tsg_model *m, const double *lv, double *P)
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
        moments |= v[TSG_LV_MEPS] != 0 || v[TSG_LV_MBETA] != 0;
        for (k = 0; k < 3; k++) {
            const double tip = v[TSG_LV_G + k] / m->length[b];
            P[3 * B->node[1] + k] += tip;
            P[3 * B->node[0] + k] += v[TSG_LV_F + k] - tip;
        }
    }
    return moments;
}

/* The nodal balance at node positions x: P (3 nnodes) the tie forces and
   loads at the nodes; unknowns the strut forces N (compression positive:
   N (x_i - x_j) / L on node i) and the reactions at supported components;
   by least squares.  *imbalance: the largest |component| of the balance
   left. */
static tsg_status nodal_balance(const tsg_model *m, const double *x, const double *P, double *N,
                                double *R, double *imbalance)
{
    const size_t nn = m->nnodes, ns = m->n, rows = 3 * nn;
    size_t nc = 0, i, k, col, j;
    double *A, *b, *sol, big = 0;
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            nc += (m->support[i] >> k) & 1u;
    A = calloc(rows * (ns + nc) + 1, sizeof *A);
    b = malloc((rows + 1) * sizeof *b);
    sol = malloc((ns + nc + 1) * sizeof *sol);
    if (!A || !b || !sol) {
        free(A), free(b), free(sol);
        return TSG_ENOMEM;
    }
    for (j = 0; j < ns; j++) {
        const size_t a = m->strut_node[2 * j], c = m->strut_node[2 * j + 1];
        double u[3];
        for (k = 0; k < 3; k++)
            u[k] = x[3 * a + k] - x[3 * c + k];
        const double l = norm3(u);
        for (k = 0; k < 3; k++) {
            A[(3 * a + k) * (ns + nc) + j] = u[k] / l;
            A[(3 * c + k) * (ns + nc) + j] = -u[k] / l;
        }
    }
    col = ns;
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            if ((m->support[i] >> k) & 1u)
                A[(3 * i + k) * (ns + nc) + col++] = 1;
    for (i = 0; i < rows; i++)
        b[i] = -P[i];
    if (lsq(A, rows, ns + nc, b, (double)(rows > ns + nc ? rows : ns + nc) * DBL_EPSILON, sol) !=
        0) {
        free(A), free(b), free(sol);
        return TSG_ENOMEM;
    }
    /* the balance left, recomputed from the coordinates */
    for (i = 0; i < rows; i++) {
        double v = P[i];
        for (j = 0; j < ns + nc; j++)
            v += A[i * (ns + nc) + j] * sol[j];
        big = fmax(big, fabs(v));
    }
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
    free(A), free(b), free(sol);
    return TSG_OK;
}

tsg_status tsg_verify_nodes(const tsg_model *m, const double *lv, const double *q, double *f,
                            double *mu, double *x, double *strut_force, double *reaction,
                            tsg_node_check *out)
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
    st = tsg_residual_nodes(m, lv, q, ff, &out->residual_scale, &out->energy_scale);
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
        t = tie ? tsg_tie_tension(&m->ties[i], w) : -tsg_model_bar_force(m, i - m->nties, xx);
        if (!tie && strut_force)
            strut_force[m->n + i - m->nties] = -t;
        for (k = 0; k < 3; k++) {
            P[3 * a + k] += t * u[k] / w;
            P[3 * c + k] -= t * u[k] / w;
        }
        out->nodal_scale = fmax(out->nodal_scale, fabs(t));
    }
    out->two_force = !node_loads(m, lv, P);
    for (i = 0; i < 3 * nn; i++)
        out->nodal_scale = fmax(out->nodal_scale, fabs(P[i]));
    st = nodal_balance(m, xx, P, strut_force, R, &out->nodal_imbalance);
    if (st != TSG_OK)
        goto out;
    /* 3: the reactions' balance with the loads: total force, and total
       moment about the centroid over lmax */
    {
        double Fl[3] = { 0, 0, 0 }, Ml[3] = { 0, 0, 0 }, c0[3] = { 0, 0, 0 };
        for (i = 0; i < nn; i++)
            for (k = 0; k < 3; k++)
                c0[k] += xx[3 * i + k] / (double)nn;
        /* the loads alone at the nodes (P less the ties, which balance in
           pairs) */
        memset(P, 0, 3 * nn * sizeof *P);
        node_loads(m, lv, P);
        for (i = 0; i < nn; i++) {
            double F[3], r[3];
            for (k = 0; k < 3; k++) {
                F[k] = P[3 * i + k] + R[3 * i + k];
                r[k] = xx[3 * i + k] - c0[k];
                Fl[k] += F[k];
            }
            Ml[0] += r[1] * F[2] - r[2] * F[1];
            Ml[1] += r[2] * F[0] - r[0] * F[2];
            Ml[2] += r[0] * F[1] - r[1] * F[0];
        }
        out->reaction_balance = fmax(norm3(Fl), norm3(Ml) / lmax);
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
    const size_t nq = m->nq, ne = m->neq;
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
    if (!H || !wt || !J || !held || !fr || !mneg)
        goto out;
    st = tsg_energy(m, lv, q, NULL, NULL, H);
    if (st == TSG_OK && ne) {
        for (i = 0; i < ne; i++)
            mneg[i] = -mu[i];
        st = tsg_equality_hessian(m, q, mneg, H); /* H_L = H - sum mu d2h */
    }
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
    nr = ne + k;
    rows = nr > nf ? nr : nf;
    M = calloc(rows * nf + 1, sizeof *M);
    V = malloc((nf * nf + 1) * sizeof *V);
    s = malloc((nf + 1) * sizeof *s);
    w = malloc((3 * nf + 1) * sizeof *w);
    if (!M || !V || !s || !w)
        goto out;
    if (ne)
        equality_jacobian(m, q, J);
    for (i = 0; i < ne; i++)
        for (a = 0; a < nf; a++)
            M[i * nf + a] = J[i * nq + fr[a]] * wt[fr[a]] / lmax;
    for (j = 0; j < k; j++)
        for (a = 0; a < nf; a++)
            M[(ne + j) * nf + a] = T[fr[a] * k + j] / wt[fr[a]];
    if (nf && tsg_svd(M, rows, nf, V, s, w) != 0) {
        st = TSG_ESINGULAR;
        goto out;
    }
    /* Z: the right singular vectors of (numerically) zero singular values,
       beyond the rank of the nr rows */
    Z = malloc((nf * nf + 1) * sizeof *Z);
    if (!Z)
        goto out;
    for (j = 0; j < nf; j++)
        if (j >= nr || !(s[j] > rank_tol * fmax(s[0], 1.0))) {
            for (a = 0; a < nf; a++)
                Z[a * nf + nz] = V[a * nf + j];
            nz++;
        }
    /* Hz = Z^T (D H_L D) Z, energies */
    HZ = malloc((nf * nz + 1) * sizeof *HZ);
    Hz = malloc((nz * nz + 1) * sizeof *Hz);
    if (!HZ || !Hz)
        goto out;
    for (a = 0; a < nf; a++)
        for (j = 0; j < nz; j++) {
            double d = 0;
            size_t c;
            for (c = 0; c < nf; c++)
                d += H[fr[a] * nq + fr[c]] * wt[fr[a]] * wt[fr[c]] * Z[c * nf + j];
            HZ[a * nz + j] = d;
        }
    for (i = 0; i < nz; i++)
        for (j = 0; j < nz; j++) {
            double d = 0;
            for (a = 0; a < nf; a++)
                d += Z[a * nf + i] * HZ[a * nz + j];
            Hz[i * nz + j] = d;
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
    free(w), free(Z), free(HZ), free(Hz);
    return st;
}
