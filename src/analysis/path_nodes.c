/* SPDX-License-Identifier: MIT */
/* tsg_path on a structure of nodes and members (tsg_model_is_general;
   docs/path.md "Structures of nodes and members"): pseudo-arclength
   continuation in the load factor (Keller) on the general model's
   coordinates q and, where the topology has equality constraints h(q) = 0,
   their multipliers mu: the corrector is Newton on the bordered KKT system

       [ H_L   -J^T  dg/dlambda ] [dq  ]     [ g - J^T mu ]
       [ J      0    0          ] [dmu ] = - [ h          ]
       [ t_q W  0    t_lambda   ] [dlam]     [ c          ]

   (H_L = H - sum mu_k d2h_k, the Hessian of the Lagrangian Pi - mu . h; c
   the arclength condition in the metric W of tsg_model_coord_scales),
   scaled as src/solvers/newton_kkt.c scales Newton's (D the coordinate
   scales, S the residual's yardstick over the longest strut), factorised by
   LU; the gauge of the rigid motions from src/physics/rigid.c, chosen again
   where it degenerates; every point and event verified by tsg_verify_nodes
   (src/physics/verify_nodes.c).  Events: a tie reaching its free length
   (slack), the load factor turning back (fold) and an eigenvalue of the
   Hessian of the Lagrangian on the constraints' tangent space with the
   gauge modes removed (tsg_stability_nodes) crossing zero with the load
   going on (bifurcation), each located by regula falsi on the arclength to
   event_tol as the thesis models' (src/analysis/path_events.c); after a
   fold, unless after_fold is FOLLOW, the snap-through to a stable state
   (a minimiser with the equality constraints) and the path on from there
   (src/analysis/path_nodes_events.c); a node not supported in z reaching
   the floor z = 0 (ground) and two struts, or a tie and a strut, coming
   within the contact radius (strut and tie contact), located in the same
   way.  The switch to a crossing branch and the floor as a constraint
   (solver.ground) are the thesis models' only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/path_nodes_impl.h"
#include "core/model_impl.h"
#include "core/problem_impl.h"
#include "core/status_impl.h"
#include "linalg/dense.h"
#include "solvers/newton_kkt.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

static void np_free(np_run *w)
{
    tsg_newton_kkt_free(w->nw);
    free(w->held), free(w->active), free(w->act), free(w->wt), free(w->lv), free(w->lv1);
    free(w->zero), free(w->g), free(w->g1), free(w->g0), free(w->H), free(w->J), free(w->h);
    free(w->mneg), free(w->f), free(w->K), free(w->rhs), free(w->dy), free(w->perm);
    free(w->tau), free(w->tau1), free(w->tt), free(w->q), free(w->mu), free(w->q1);
    free(w->mu1), free(w->qs), free(w->mus), free(w->qp), free(w->mup), free(w->qa), free(w->mua);
    free(w->x), free(w->sf), free(w->rf), free(w->muv), free(w->fv), free(w->eig), free(w->T);
    free(w->tl), free(w->u), free(w->el);
    free(w->cand), free(w->candbuf), free(w->xe), free(w->xe1);
}

static tsg_status np_alloc(np_run *w)
{
    const size_t nq = w->nq, ne = w->ne, nb = tsg_model_nbodies(w->m), nn = w->nn;
    const size_t nt = w->nt, NN = nq + ne + 1, ns = tsg_model_nstruts(w->m);
    const size_t nc = nt + 2;
    w->nw = tsg_newton_kkt_alloc(w->m);
    w->held = calloc(nq + 1, 1);
    w->active = calloc(nq + 1, 1);
    w->act = calloc(nq + 1, sizeof *w->act);
    w->wt = calloc(nq + 1, sizeof *w->wt);
    w->lv = calloc(TSG_LV * nb + 1, sizeof *w->lv);
    w->lv1 = calloc(TSG_LV * nb + 1, sizeof *w->lv1);
    w->zero = calloc(TSG_LV * nb + 1, sizeof *w->zero);
    w->g = calloc(nq + 1, sizeof *w->g);
    w->g1 = calloc(nq + 1, sizeof *w->g1);
    w->g0 = calloc(nq + 1, sizeof *w->g0);
    w->H = calloc(nq * nq + 1, sizeof *w->H);
    w->J = calloc(ne * nq + 1, sizeof *w->J);
    w->h = calloc(ne + 1, sizeof *w->h);
    w->mneg = calloc(ne + 1, sizeof *w->mneg);
    w->f = calloc(nq + 1, sizeof *w->f);
    w->K = calloc(NN * NN, sizeof *w->K);
    w->rhs = calloc(NN, sizeof *w->rhs);
    w->dy = calloc(NN, sizeof *w->dy);
    w->perm = calloc(NN, sizeof *w->perm);
    w->tau = calloc(NN, sizeof *w->tau);
    w->tau1 = calloc(NN, sizeof *w->tau1);
    w->tt = calloc(NN, sizeof *w->tt);
    w->q = calloc(nq + 1, sizeof *w->q);
    w->mu = calloc(ne + 1, sizeof *w->mu);
    w->q1 = calloc(nq + 1, sizeof *w->q1);
    w->mu1 = calloc(ne + 1, sizeof *w->mu1);
    w->qs = calloc(nq + 1, sizeof *w->qs);
    w->mus = calloc(ne + 1, sizeof *w->mus);
    w->qp = calloc(nq + 1, sizeof *w->qp);
    w->mup = calloc(ne + 1, sizeof *w->mup);
    w->qa = calloc(nq + 1, sizeof *w->qa);
    w->mua = calloc(ne + 1, sizeof *w->mua);
    w->x = calloc(3 * nn + 1, sizeof *w->x);
    w->sf = calloc(ns + 1, sizeof *w->sf);
    w->rf = calloc(3 * nn + 1, sizeof *w->rf);
    w->muv = calloc(ne + 1, sizeof *w->muv);
    w->fv = calloc(nq + 1, sizeof *w->fv);
    w->eig = calloc(nq + 1, sizeof *w->eig);
    w->T = calloc(6 * nq + 1, sizeof *w->T);
    w->tl = calloc(nt + 1, sizeof *w->tl);
    w->u = calloc(NN, sizeof *w->u);
    w->el = calloc(NN, sizeof *w->el);
    w->cand = calloc(nc, sizeof *w->cand);
    w->candbuf = calloc(nc * (nq + ne) + 1, sizeof *w->candbuf);
    w->capcand = nc;
    w->xe = calloc(3 * nn + 1, sizeof *w->xe);
    w->xe1 = calloc(3 * nn + 1, sizeof *w->xe1);
    if (!w->nw || !w->held || !w->active || !w->act || !w->wt || !w->lv || !w->lv1 || !w->zero ||
        !w->g || !w->g1 || !w->g0 || !w->H || !w->J || !w->h || !w->mneg || !w->f || !w->K ||
        !w->rhs || !w->dy || !w->perm || !w->tau || !w->tau1 || !w->tt || !w->q || !w->mu ||
        !w->q1 || !w->mu1 || !w->qs || !w->mus || !w->qp || !w->mup || !w->qa || !w->mua || !w->x ||
        !w->sf || !w->rf || !w->muv || !w->fv || !w->eig || !w->T || !w->tl || !w->u || !w->el ||
        !w->cand || !w->candbuf || !w->xe || !w->xe1)
        return TSG_ENOMEM;
    w->el[NN - 1] = 1;
    tsg_model_held(w->m, w->held);
    tsg_model_coord_scales(w->m, w->lmax, w->wt, NULL);
    return TSG_OK;
}

/* ------------------------------------------------------------ the gauge */

/* The rigid motions of the load lv at q and the coordinates that hold
   their gauge, chosen again when forced, when their number changed or when
   the held set fixes them worse than gauge_tol of the best choice; then the
   moved coordinates.  Returns 1 if the moved set changed, 0 if not, -1 if
   no choice of coordinates fixes the gauge modes. */
int tsg_npath_gauge(np_run *w, const double *lv, const double *q, int force)
{
    double quality = 0;
    size_t g[6], ng, i, na = 0;
    if (tsg_rigid_analyse(w->m, lv, q, w->o->sym_tol, &w->ri) != TSG_OK)
        return -1;
    ng = tsg_rigid_gauge_nodes(w->m, q, &w->ri, w->o->sym_tol, g, &quality, w->gauge, w->ng);
    if (ng != w->ri.ngauge)
        return -1;
    if (!force && ng == w->ng && quality >= w->o->gauge_tol)
        return 0;
    memcpy(w->gauge, g, ng * sizeof *g);
    w->ng = ng;
    for (i = 0; i < w->nq; i++)
        w->active[i] = !w->held[i];
    for (i = 0; i < ng; i++)
        w->active[g[i]] = 0;
    for (i = 0; i < w->nq; i++)
        if (w->active[i])
            w->act[na++] = i;
    w->na = na;
    w->N = na + w->ne + 1;
    return 1;
}

/* ------------------------------------------------------------ numerics */

/* The load at lambda into w->lv; Pi's gradient g (and, if hess, the
   Hessian of the Lagrangian H_L with the multipliers mu) at q there;
   dg/dlambda = grad(q, load 1) - grad(q, no load) into g1 (Pi is linear in
   the load); the constraints h and their dense Jacobian J at q. */
tsg_status tsg_npath_evaluate(np_run *w, const double *q, const double *mu, double lambda, int hess)
{
    size_t k, j;
    tsg_status st = tsg_model_load_vector(w->m, lambda, q, w->lv);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->lv, q, NULL, w->g, hess ? w->H : NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->lv1, q, NULL, w->g1, NULL);
    if (st == TSG_OK)
        st = tsg_energy(w->m, w->zero, q, NULL, w->g0, NULL);
    if (st != TSG_OK)
        return st;
    for (k = 0; k < w->nq; k++)
        w->g1[k] -= w->g0[k];
    if (!w->ne)
        return TSG_OK;
    st = tsg_equality(w->m, q, w->h);
    if (st != TSG_OK)
        return st;
    memset(w->J, 0, w->ne * w->nq * sizeof *w->J);
    for (k = 0; k < w->ne; k++) {
        size_t idx[TSG_EQ_NNZ];
        double val[TSG_EQ_NNZ];
        const size_t nz = tsg_equality_gradient(w->m, q, k, idx, val);
        for (j = 0; j < nz; j++)
            w->J[k * w->nq + idx[j]] += val[j];
    }
    if (hess) {
        for (k = 0; k < w->ne; k++)
            w->mneg[k] = -mu[k];
        st = tsg_equality_hessian(w->m, q, w->mneg, w->H);
    }
    return st;
}

/* The largest scaled residual at the last tsg_npath_evaluate: (g - J^T mu)_a
   times its coordinate's scale over the moved coordinates, and h times
   S = scale / lmax (both energies). */
static double np_residual(const np_run *w, const double *mu)
{
    const double S = w->scale / w->lmax;
    double mx = 0;
    size_t i, k;
    for (i = 0; i < w->na; i++) {
        const size_t a = w->act[i];
        double r = w->g[a];
        for (k = 0; k < w->ne; k++)
            r -= w->J[k * w->nq + a] * mu[k];
        mx = fmax(mx, fabs(r) * w->wt[a]);
    }
    for (k = 0; k < w->ne; k++)
        mx = fmax(mx, fabs(w->h[k]) * S);
    return isfinite(mx) ? mx : HUGE_VAL;
}

/* The bordered system at the last tsg_npath_evaluate with the arclength row
   `row` (full length: t_q on the coordinates, t_lambda last, physical
   units) and the right-hand side w->rhs (scaled: the moved coordinates'
   rows times their scales, the constraints' times S, then the row's),
   solved in the scaled unknowns (dq = D u, dmu = S v) and returned in
   physical units, full length, into w->dy (zero off the moved
   coordinates).  0 if singular. */
static int np_bordered(np_run *w, const double *row)
{
    const size_t na = w->na, ne = w->ne, N = w->N, nq = w->nq;
    const double S = w->scale / w->lmax;
    double *u = w->u;
    size_t i, j, k;
    int sg;
    memset(w->K, 0, N * N * sizeof *w->K);
    for (i = 0; i < na; i++) {
        const size_t a = w->act[i];
        for (j = 0; j < na; j++)
            w->K[i * N + j] = w->wt[a] * w->H[a * nq + w->act[j]] * w->wt[w->act[j]];
        for (k = 0; k < ne; k++) {
            w->K[i * N + na + k] = -w->wt[a] * w->J[k * nq + a] * S;
            w->K[(na + k) * N + i] = S * w->J[k * nq + a] * w->wt[a];
        }
        w->K[i * N + N - 1] = w->wt[a] * w->g1[a];
        w->K[(N - 1) * N + i] = row[a] / w->wt[a];
    }
    w->K[(N - 1) * N + N - 1] = row[nq + ne];
    if (tsg_lu_factor(w->K, N, w->perm, &sg) != 0)
        return 0;
    for (i = 0; i < N; i++)
        if (!(fabs(w->K[i * N + i]) > 0))
            return 0;
    if (tsg_lu_solve(w->K, N, w->perm, w->rhs, u) != 0)
        return 0;
    memset(w->dy, 0, (nq + ne + 1) * sizeof *w->dy);
    for (i = 0; i < na; i++)
        w->dy[w->act[i]] = w->wt[w->act[i]] * u[i];
    for (k = 0; k < ne; k++)
        w->dy[nq + k] = S * u[na + k];
    w->dy[nq + ne] = u[N - 1];
    for (i = 0; i < nq + ne + 1; i++)
        if (!isfinite(w->dy[i]))
            return 0;
    return 1;
}

/* The scaled norm of a full-length vector (the moved coordinates over
   their scales, the load factor; the multipliers are not part of the
   metric: they follow from q and lambda). */
double tsg_npath_norm(const np_run *w, const double *v)
{
    double s = v[w->nq + w->ne] * v[w->nq + w->ne];
    size_t i;
    for (i = 0; i < w->na; i++)
        s += (v[w->act[i]] / w->wt[w->act[i]]) * (v[w->act[i]] / w->wt[w->act[i]]);
    return sqrt(s);
}

/* The arclength of (q, lambda) from (qp, lp) along the tangent t. */
static double np_along(const np_run *w, const double *t, const double *q, double lambda,
                       const double *qp, double lp)
{
    double c = t[w->nq + w->ne] * (lambda - lp);
    size_t i;
    for (i = 0; i < w->na; i++) {
        const size_t a = w->act[i];
        c += t[a] * (q[a] - qp[a]) / (w->wt[a] * w->wt[a]);
    }
    return c;
}

/* The unit tangent at (q, mu, lambda) into tau (full length; may be
   prev), oriented along prev (NULL: increasing lambda).  0 if singular. */
int tsg_npath_tangent(np_run *w, const double *q, const double *mu, double lambda,
                      const double *prev, double *tau)
{
    const size_t L = w->nq + w->ne + 1;
    double nrm;
    size_t i;
    if (tsg_npath_evaluate(w, q, mu, lambda, 1) != TSG_OK)
        return 0;
    memset(w->rhs, 0, w->N * sizeof *w->rhs);
    w->rhs[w->N - 1] = 1;
    if (!np_bordered(w, prev ? prev : w->el))
        return 0;
    nrm = tsg_npath_norm(w, w->dy);
    if (!(nrm > 0) || !isfinite(nrm))
        return 0;
    for (i = 0; i < L; i++)
        tau[i] = w->dy[i] / nrm;
    return 1;
}

/* The independent residual with the multipliers mu on every free
   coordinate, the gauge's included (tsg_residual_nodes), within ftol of
   its yardstick; the yardstick into w->scale. */
static int np_confirmed(np_run *w, const double *q, const double *mu)
{
    double sc = 0;
    size_t i, k;
    if (tsg_residual_nodes(w->m, w->lv, q, w->f, &sc, NULL) != TSG_OK)
        return 0;
    w->scale = sc > 0 ? sc : 1;
    for (i = 0; i < w->nq; i++)
        if (!w->held[i]) {
            double r = w->f[i];
            for (k = 0; k < w->ne; k++)
                r += w->J[k * w->nq + i] * mu[k];
            if (!(fabs(r) * w->wt[i] <= w->o->ftol * w->scale))
                return 0;
        }
    return 1;
}

/* Newton on [g - J^T mu = 0; h = 0; c = 0] from (q, mu, *lambda): c the
   arclength condition t . W (y - y_p) with y_p = (qp, lp) when t is not
   NULL, or lambda = lp; damped (halved while the residual grows), each
   change of a coordinate at most max_change of its scale.  Returns the
   iterations, or -1. */
int tsg_npath_correct(np_run *w, double *q, double *mu, double *lambda, const double *t,
                      const double *qp, double lp, int max_it)
{
    const tsg_options *o = w->o;
    const size_t nq = w->nq, ne = w->ne;
    size_t i;
    int it;
    if (tsg_npath_evaluate(w, q, mu, *lambda, 0) != TSG_OK ||
        tsg_residual_nodes(w->m, w->lv, q, NULL, &w->scale, NULL) != TSG_OK)
        return -1;
    if (!(w->scale > 0))
        w->scale = 1;
    for (it = 0; it <= max_it; it++) {
        double rmax, c;
        if (tsg_npath_evaluate(w, q, mu, *lambda, 1) != TSG_OK)
            return -1;
        rmax = np_residual(w, mu);
        c = t ? np_along(w, t, q, *lambda, qp, lp) : *lambda - lp;
        if (rmax <= o->ftol * w->scale && fabs(c) <= o->ftol) {
            if (np_confirmed(w, q, mu))
                return it;
            rmax = np_residual(w, mu); /* at the confirmed yardstick */
        }
        if (it == max_it)
            break;
        {
            const double S = w->scale / w->lmax;
            size_t k;
            for (i = 0; i < w->na; i++) {
                const size_t a = w->act[i];
                double r = w->g[a];
                for (k = 0; k < ne; k++)
                    r -= w->J[k * nq + a] * mu[k];
                w->rhs[i] = -w->wt[a] * r;
            }
            for (k = 0; k < ne; k++)
                w->rhs[w->na + k] = -S * w->h[k];
            w->rhs[w->N - 1] = -c;
        }
        if (!np_bordered(w, t ? t : w->el))
            return -1;
        for (i = 0; i < w->na; i++)
            if (!(fabs(w->dy[w->act[i]]) / w->wt[w->act[i]] <= w->po.max_change))
                return -1;
        {
            /* damped: near a bifurcation the bordered matrix is nearly
               singular and a full step can wander */
            double s = 1, lam0 = *lambda;
            memcpy(w->qs, q, nq * sizeof *q);
            memcpy(w->mus, mu, ne * sizeof *mu);
            for (;;) {
                for (i = 0; i < w->na; i++)
                    q[w->act[i]] = w->qs[w->act[i]] + s * w->dy[w->act[i]];
                for (i = 0; i < ne; i++)
                    mu[i] = w->mus[i] + s * w->dy[nq + i];
                *lambda = lam0 + s * w->dy[nq + ne];
                if (tsg_npath_evaluate(w, q, mu, *lambda, 0) == TSG_OK &&
                    np_residual(w, mu) <= rmax)
                    break;
                s *= o->ls_shrink;
                if (s < o->ls_min)
                    return -1;
            }
        }
    }
    return -1;
}

/* The verification of (q, lambda) (tsg_verify_nodes, independent of the
   corrector): the residual with its own least-squares multipliers on
   every free coordinate, the constraints, the nodal balance and the
   reactions' balance, each within ftol as tsg_solve's states (a length
   over the longest strut, a force over the yardstick over it).  Its
   strut forces, reactions and multipliers stay in w->sf, w->rf, w->muv;
   *chk (may be NULL) the numbers.  1 if it holds. */
int tsg_npath_verified(np_run *w, const double *q, double lambda, tsg_node_check *chk)
{
    tsg_node_check c;
    double ftol_force;
    if (tsg_model_load_vector(w->m, lambda, q, w->lv) != TSG_OK ||
        tsg_verify_nodes(w->m, w->lv, q, w->fv, w->muv, w->x, w->sf, w->rf, &c) != TSG_OK)
        return 0;
    if (chk)
        *chk = c;
    ftol_force = w->o->ftol * c.residual_scale / w->lmax;
    return c.residual_max <= w->o->ftol * c.residual_scale &&
           c.constraint_max <= w->o->ftol * w->lmax &&
           (!c.two_force || c.nodal_imbalance <= ftol_force) &&
           (!c.two_force || c.reaction_balance <= ftol_force);
}

/* The node displacements per unit of each coordinate at q, over the
   longest strut: column c of X (3 nnodes x nq, row-major) is dx/dq_c / lmax
   (a node at a base or a node body moves with its base coordinates; a tip
   with its strut's angles too: c R0 ds/deps, c R0 ds/dbeta of eq. 2.37's
   direction s = (sin beta, -sin eps cos beta, cos eps cos beta)). */
static void np_node_jacobian(const np_run *w, const double *q, double *X)
{
    const size_t nq = w->nq;
    size_t i, k;
    memset(X, 0, 3 * w->nn * nq * sizeof *X);
    for (i = 0; i < w->nn; i++) {
        const tsg_body *B = &w->m->bodies[w->m->node_body[i]];
        for (k = 0; k < B->nbase; k++)
            X[(3 * i + k) * nq + B->off + k] = 1 / w->lmax;
        if (B->strut && w->m->node_tip[i]) {
            const double e = q[B->off + B->nbase], b = q[B->off + B->nbase + 1];
            const double c = w->m->length[w->m->node_body[i]] / w->lmax;
            const double se[3] = { 0, -cos(e) * cos(b), -sin(e) * cos(b) };
            const double sb[3] = { cos(b), sin(e) * sin(b), -cos(e) * sin(b) };
            for (k = 0; k < 3; k++) {
                X[(3 * i + k) * nq + B->off + B->nbase] =
                    c *
                    (B->R0[3 * k] * se[0] + B->R0[3 * k + 1] * se[1] + B->R0[3 * k + 2] * se[2]);
                X[(3 * i + k) * nq + B->off + B->nbase + 1] =
                    c *
                    (B->R0[3 * k] * sb[0] + B->R0[3 * k + 1] * sb[1] + B->R0[3 * k + 2] * sb[2]);
            }
        }
    }
}

/* The eigenvalues of the Hessian of the Lagrangian H_L (multipliers mu) at
   (q, lambda) on the free coordinates' motions that keep the constraints
   (J dq = 0), with the load's gauge modes projected out, in the metric of
   the node displacements over the longest strut: the metric of the thesis
   models' path (tsg_motion_metric: every base and top), which a symmetry of
   the structure keeps, so that the pair of eigenvalues of a symmetric
   bifurcation stays equal and their mean is insensitive, to first order, to
   errors of the state that break the symmetry.  Stiffness per squared
   displacement over the longest strut (energy), ascending in w->eig; the
   inertia is that of tsg_stability_nodes (Sylvester's law), the zero the
   stability class's (tsg_stab_zero).  The basis: V, the right singular
   vectors of J's zero singular values (all free coordinates without
   constraints); Y = X V = U S W^T its node displacements; in the
   coordinates S W^T y the metric is the identity, H becomes S^-1 W^T V^T H
   V W S^-1 and the gauge tangents S W^T V^T T, projected out by
   tsg_project_out.  Returns their number (0 if not computed). */
size_t tsg_npath_spectrum(np_run *w, const double *q, const double *mu, double lambda,
                          tsg_stab_class *cls, size_t *index)
{
    return tsg_npath_spectrum_at(w, q, mu, lambda, cls, index, NULL, 0);
}

/* The critical eigenvector of a fold or bifurcation e (eigenvalue crit of
   the projected Hessian Hz = Z^T Hh Z, Z the complement of the gauge
   tangents Th by their QR, in the metric's coordinates): u = Z y, unit in
   the metric of the node displacements, into e->eigvec in q (P u, P the
   map from the metric's coordinates to the free coordinates, zero on the
   held ones); |Hh u| / |Hh| (the Frobenius norm) into e->hv_residual and
   |g1 . u| / |g1| (dg/dlambda in the metric's coordinates: 0 at a
   symmetric bifurcation, not at a fold) into e->load_alignment.  Hh (nb x
   nb) and Th (nb x k) are destroyed; P is nf x nb.  0 if out of memory or
   a factorisation failed. */
static int np_critical(np_run *w, tsg_event *e, size_t crit, double *Hh, double *Th,
                       const double *P, const size_t *fr, size_t nf, size_t nb, size_t k)
{
    const size_t nz = nb - k;
    double *Q = malloc((nb * nb + 1) * sizeof *Q), *R = malloc((nb * (k ? k : 1) + 1) * sizeof *R);
    double *tau = malloc((k + 1) * sizeof *tau), *Hz = malloc((nz * nz + 1) * sizeof *Hz);
    double *ev = malloc((nz * nz + 1) * sizeof *ev), *val = malloc((nz + 1) * sizeof *val);
    double *u = malloc((2 * nb + 1) * sizeof *u), *t = u ? u + nb : NULL;
    double hn = 0, hu = 0, gl = 0, gu = 0;
    tsg_eigen_ws *ws = tsg_eigen_ws_alloc(nz);
    size_t i, j, a, c;
    int ok = 0;
    e->eigvec = calloc(w->nq + 1, sizeof *e->eigvec);
    if (!Q || !R || !tau || !Hz || !ev || !val || !u || !ws || !e->eigvec || crit >= nz)
        goto out;
    if (k && tsg_qr(Th, nb, k, tau, Q, R) != 0)
        goto out;
    if (!k)
        for (i = 0; i < nb; i++)
            for (j = 0; j < nb; j++)
                Q[i * nb + j] = i == j;
    for (i = 0; i < nz; i++)
        for (j = 0; j <= i; j++) {
            double sum = 0;
            for (a = 0; a < nb; a++)
                for (c = 0; c < nb; c++)
                    sum += Q[a * nb + k + i] * Hh[a * nb + c] * Q[c * nb + k + j];
            Hz[i * nz + j] = Hz[j * nz + i] = sum;
        }
    if (tsg_symm_eigen(Hz, nz, val, ev, ws) != 0)
        goto out;
    for (a = 0; a < nb; a++) {
        double sum = 0;
        for (i = 0; i < nz; i++)
            sum += Q[a * nb + k + i] * ev[i * nz + crit];
        u[a] = sum;
    }
    for (a = 0; a < nb; a++) {
        double sum = 0, g = 0;
        for (c = 0; c < nb; c++) {
            sum += Hh[a * nb + c] * u[c];
            hn += Hh[a * nb + c] * Hh[a * nb + c];
        }
        hu += sum * sum;
        for (i = 0; i < nf; i++)
            g += P[i * nb + a] * w->g1[fr[i]];
        t[a] = g;
        gl += g * g;
        gu += g * u[a];
    }
    for (i = 0; i < nf; i++) {
        double sum = 0;
        for (a = 0; a < nb; a++)
            sum += P[i * nb + a] * u[a];
        e->eigvec[fr[i]] = sum;
    }
    e->hv_residual = hn > 0 ? sqrt(hu / hn) : NAN;
    e->load_alignment = gl > 0 ? fabs(gu) / sqrt(gl) : 0;
    ok = 1;
out:
    if (!ok) {
        free(e->eigvec);
        e->eigvec = NULL;
    }
    free(Q), free(R), free(tau), free(Hz), free(ev), free(val), free(u);
    tsg_eigen_ws_free(ws);
    return ok;
}

size_t tsg_npath_spectrum_at(np_run *w, const double *q, const double *mu, double lambda,
                             tsg_stab_class *cls, size_t *index, tsg_event *e, size_t crit)
{
    const size_t nq = w->nq, ne = w->ne, k = w->ri.ngauge, n3 = 3 * w->nn;
    size_t nf = 0, nb = 0, i, j, a, c, rows, neg = 0, zero = 0, nr;
    size_t *fr = malloc((nq + 1) * sizeof *fr);
    double *X = malloc((n3 * nq + 1) * sizeof *X), *M = NULL, *V = NULL, *sv = NULL, *wk = NULL;
    double *Bs = NULL, *Y = NULL, *W = NULL, *Hh = NULL, *Th = NULL, *tmp = NULL;
    double big = 0, escale = 0, zero_at;
    size_t res = 0;
    *cls = TSG_STAB_UNKNOWN, *index = 0;
    if (!fr || !X || tsg_npath_evaluate(w, q, mu, lambda, 1) != TSG_OK)
        goto out;
    for (i = 0; i < nq; i++)
        if (!w->held[i])
            fr[nf++] = i;
    if (nf == 0)
        goto out;
    rows = ne > nf ? ne : nf;
    M = calloc(rows * nf + 1, sizeof *M);
    V = malloc((nf * nf + 1) * sizeof *V);
    sv = malloc((nf + 1) * sizeof *sv);
    wk = malloc((3 * nf + 3 * n3 + 1) * sizeof *wk);
    Bs = malloc((nf * nf + 1) * sizeof *Bs);
    if (!M || !V || !sv || !wk || !Bs)
        goto out;
    if (ne) {
        /* null(J) on the free coordinates, J scaled by the coordinates' scales */
        for (i = 0; i < ne; i++)
            for (a = 0; a < nf; a++)
                M[i * nf + a] = w->J[i * nq + fr[a]] * w->wt[fr[a]] / w->lmax;
        if (tsg_svd(M, rows, nf, V, sv, wk) != 0)
            goto out;
        nr = ne;
        for (j = 0; j < nf; j++)
            if (j >= nr || !(sv[j] > w->o->sym_tol * fmax(sv[0], 1.0))) {
                for (a = 0; a < nf; a++) /* back to unscaled coordinates */
                    Bs[a * nf + nb] = V[a * nf + j] * w->wt[fr[a]];
                nb++;
            }
    } else {
        for (a = 0; a < nf; a++)
            for (j = 0; j < nf; j++)
                Bs[a * nf + j] = a == j;
        nb = nf;
    }
    if (nb <= k || n3 < nb)
        goto out;
    np_node_jacobian(w, q, X);
    Y = calloc(n3 * nb + 1, sizeof *Y);
    W = malloc((nb * nb + 1) * sizeof *W);
    Hh = malloc((nb * nb + 1) * sizeof *Hh);
    Th = calloc(nb * (k ? k : 1) + 1, sizeof *Th);
    tmp = malloc((nq * nb + 1) * sizeof *tmp);
    if (!Y || !W || !Hh || !Th || !tmp)
        goto out;
    for (i = 0; i < n3; i++)
        for (j = 0; j < nb; j++) {
            double sum = 0;
            for (a = 0; a < nf; a++)
                sum += X[i * nq + fr[a]] * Bs[a * nf + j];
            Y[i * nb + j] = sum;
        }
    if (tsg_svd(Y, n3, nb, W, sv, wk) != 0 || !(sv[nb - 1] > 0))
        goto out;
    /* P = Bs W S^-1 (nf x nb) in tmp; Hh = P^T H P */
    for (a = 0; a < nf; a++)
        for (j = 0; j < nb; j++) {
            double sum = 0;
            for (c = 0; c < nb; c++)
                sum += Bs[a * nf + c] * W[c * nb + j];
            tmp[a * nb + j] = sum / sv[j];
        }
    for (i = 0; i < nb; i++)
        for (j = 0; j <= i; j++) {
            double sum = 0;
            for (a = 0; a < nf; a++) {
                double ha = 0;
                for (c = 0; c < nf; c++)
                    ha += w->H[fr[a] * nq + fr[c]] * tmp[c * nb + j];
                sum += tmp[a * nb + i] * ha;
            }
            Hh[i * nb + j] = Hh[j * nb + i] = sum;
        }
    if (k) {
        /* the gauge tangents in these coordinates: S W^T (V^T T), with V^T T
           the least-squares coordinates of T in the basis Bs (exact: the
           gauge keeps the constraints), from P^T G T = S^-1 W^T Y^T (X T) */
        tsg_rigid_motion_tangents(w->m, q, &w->ri, w->ri.gauge, k, w->T);
        for (j = 0; j < nb; j++)
            for (c = 0; c < k; c++) {
                double sum = 0;
                for (i = 0; i < n3; i++) {
                    double xt = 0;
                    for (a = 0; a < nf; a++)
                        xt += X[i * nq + fr[a]] * w->T[fr[a] * k + c];
                    sum += Y[i * nb + j] * xt; /* Y holds U after the SVD */
                }
                Th[j * k + c] = sum;
            }
    }
    if (e) {
        /* the critical eigenvector of an event: from the projected matrix
           formed explicitly (Hh and Th are not needed after) */
        res = np_critical(w, e, crit, Hh, Th, tmp, fr, nf, nb, k) ? nb - k : 0;
        goto out;
    }
    if (k) {
        tsg_project_out(Hh, nb, Th, k, wk);
        for (i = 0; i < nb - k; i++)
            for (j = 0; j < nb - k; j++)
                Hh[i * (nb - k) + j] = Hh[(i + k) * nb + (j + k)];
    }
    if (tsg_symm_eigenvalues(Hh, nb - k, wk, w->eig) != 0)
        goto out;
    res = nb - k;
    for (i = 1; i < res; i++) { /* ascending (insertion: few) */
        double v = w->eig[i];
        for (j = i; j > 0 && w->eig[j - 1] > v; j--)
            w->eig[j] = w->eig[j - 1];
        w->eig[j] = v;
    }
    for (i = 0; i < res; i++)
        big = fmax(big, fabs(w->eig[i]));
    if (tsg_residual_nodes(w->m, w->lv, q, NULL, NULL, &escale) != TSG_OK) {
        res = 0;
        goto out;
    }
    zero_at = tsg_stab_zero(w->o->eig_tol, escale, big, res);
    for (i = 0; i < res; i++) {
        if (fabs(w->eig[i]) <= zero_at)
            zero++;
        else if (w->eig[i] < 0)
            neg++;
    }
    *index = neg;
    *cls = zero         ? TSG_STAB_SINGULAR
           : neg == res ? TSG_STAB_MAXIMUM
           : neg        ? TSG_STAB_SADDLE
                        : TSG_STAB_MINIMUM;
out:
    free(fr), free(X), free(M), free(V), free(sv), free(wk), free(Bs), free(Y), free(W), free(Hh);
    free(Th), free(tmp);
    return res;
}

/* ------------------------------------------------------------ storage */

/* A verified point (q, mu, lambda) of the path: Pi, the verification's
   residual and yardstick, the smallest eigenvalue, the index and the sign
   of the determinant; 0 if out of memory. */
int tsg_npath_push_point(np_run *w, const double *q, const double *mu, double lambda, int iters,
                         double h, const tsg_node_check *c)
{
    tsg_path_point *p = tsg_path_point_slot(w->r, q, w->nq);
    tsg_stab_class cls;
    size_t neig;
    if (!p)
        return 0;
    p->load_factor = lambda;
    p->corrector_iter = iters;
    p->h = h;
    p->arclength = w->r->np ? w->r->pts[w->r->np - 1].arclength + h : 0;
    p->branch = w->r->branch;
    tsg_model_load_vector(w->m, lambda, q, w->lv);
    if (tsg_energy(w->m, w->lv, q, &p->pi, NULL, NULL) != TSG_OK)
        p->pi = NAN;
    p->residual_max = c->residual_max;
    p->residual_scale = c->residual_scale;
    neig = tsg_npath_spectrum(w, q, mu, lambda, &cls, &p->index);
    p->min_eig = neig ? w->eig[0] : NAN;
    p->det_sign = !neig || cls == TSG_STAB_SINGULAR ? 0 : p->index % 2 ? -1 : 1;
    w->r->np++;
    return 1;
}

/* An event at (q, mu, lambda) after the last point; NULL if out of memory. */
tsg_event *tsg_npath_push_event(np_run *w, tsg_event_kind kind, const double *q, const double *mu,
                                double lambda)
{
    tsg_event *e = tsg_path_event_slot(w->r, kind, q, w->nq, lambda);
    if (!e)
        return NULL;
    tsg_npath_spectrum(w, q, mu, lambda, &e->state_class, &e->state_index);
    tsg_model_load_vector(w->m, lambda, q, w->lv);
    if (tsg_energy(w->m, w->lv, q, &e->pi, NULL, NULL) != TSG_OK)
        e->pi = NAN;
    e->hv_residual = e->load_alignment = NAN;
    w->r->ne++;
    return e;
}

/* Ends the path at the current point with a loss-of-convergence event and
   the message fmt (with a and b); 0 if out of memory. */
int tsg_npath_unconverged(np_run *w, const char *fmt, double a, double b)
{
    if (!tsg_npath_push_event(w, TSG_EVENT_NO_CONVERGENCE, w->q, w->mu, w->lambda))
        return 0;
    w->r->status = TSG_ENOCONV;
    snprintf(w->r->message, sizeof w->r->message, fmt, a, b);
    return 1;
}

/* ------------------------------------------------------------ the driver */

/* The checks on entry: the options, the model finalised, the loads'
   balance, and what the path on a structure of nodes does not do. */
static tsg_status np_check(np_run *w, tsg_model *m, char *msg, size_t msglen)
{
    const tsg_options *o = w->o;
    size_t i;
    if (tsg_options_check(o, msg, msglen) != TSG_OK ||
        tsg_path_options_check(&w->po, msg, msglen) != TSG_OK ||
        tsg_model_finalise(m, msg, msglen) != TSG_OK)
        return TSG_EINVAL;
    if (o->constraints) {
        tsg_say(msg, msglen,
                "solver.tension and solver.ground are not followed by tensegrity path on a "
                "structure of nodes and members (the floor as a constraint is the thesis "
                "format's only; without solver.ground a node reaching the floor is a ground "
                "event, and the path goes on through it)");
        return TSG_EINVAL;
    }
    if (w->po.branch_new) {
        tsg_say(msg, msglen,
                "the switch to the crossing branch at a bifurcation (branch_new) is done for "
                "thesis-format problems only: a structure of nodes and members marks the "
                "bifurcation and stays on its branch");
        return TSG_EINVAL;
    }
    if (w->p->start == TSG_START_Q || w->p->start == TSG_START_TOPS) {
        tsg_say(msg, msglen,
                "a structure of nodes and members starts from its nodes (or settles from "
                "them), not from thesis coordinates or tops");
        return TSG_EINVAL;
    }
    if (tsg_model_nfollower(m) > 0) {
        tsg_say(msg, msglen,
                "follower loads on a structure of nodes and members are not followed by "
                "tensegrity path (the thesis format's are)");
        return TSG_EINVAL;
    }
    for (i = 0; i < tsg_model_nloads(m); i++)
        if (tsg_model_load(m, i)->kind == TSG_LOAD_TURNING) {
            tsg_say(msg, msglen,
                    "load %zu turns with the structure: tensegrity path follows turning "
                    "loads for thesis-format problems only",
                    i + 1);
            return TSG_EINVAL;
        }
    return tsg_nodes_check_loads(m, o, msg, msglen);
}

/* The start: the given nodes made an equilibrium at zero load by Newton
   with every rigid motion of the unloaded structure held (the given nodes
   themselves if they are one to ftol; "settle" is the same solve), stored
   as the first point; then, if the load fixes rigid motions that are free
   at zero load (a free-floating structure's rotations, fixed by moment
   balance under the load), a first step in the load alone to h_start, and
   the first tangent. */
static tsg_status np_start(np_run *w, char *msg, size_t msglen)
{
    tsg_backend_info info;
    tsg_node_check c;
    size_t i, nodes[2], ng0;
    tsg_status st = tsg_model_start_state(w->m, w->q);
    if (st != TSG_OK)
        return st;
    tsg_model_tie_lengths(w->m, w->q, w->f);
    for (i = 0; i < w->nt; i++)
        if (!(w->f[i] > 0)) {
            tsg_model_tie_nodes(w->m, i, nodes);
            tsg_say(msg, msglen,
                    "the start state is outside the model: tie %zu (nodes %zu and %zu) has "
                    "length 0 there (its ends coincide)",
                    i + 1, nodes[0] + 1, nodes[1] + 1);
            return TSG_EINVAL;
        }
    if (tsg_model_load_vector(w->m, 1.0, w->q, w->lv1) != TSG_OK)
        return TSG_EINVAL;
    memset(w->zero, 0, TSG_LV * tsg_model_nbodies(w->m) * sizeof *w->zero);
    if (tsg_npath_gauge(w, w->zero, w->q, 1) < 0) {
        tsg_say(msg, msglen, "no choice of coordinates fixes the rigid motions of the start");
        return TSG_ESINGULAR;
    }
    ng0 = w->ng;
    memset(&info, 0, sizeof info);
    st = tsg_newton_kkt(w->m, w->zero, w->active, w->o, w->nw, w->q, w->mu, &info);
    if (st != TSG_OK || !tsg_npath_verified(w, w->q, 0.0, &c)) {
        tsg_say(msg, msglen,
                "the start is not an equilibrium at zero load, and Newton could not make it "
                "one (%s)",
                info.reason[0] ? info.reason : tsg_strerror(st == TSG_OK ? TSG_ENOCONV : st));
        return st == TSG_OK || st == TSG_EINVAL ? TSG_ENOCONV : st;
    }
    memcpy(w->mu, w->muv, w->ne * sizeof *w->mu);
    w->lambda = 0;
    w->scale = c.residual_scale > 0 ? c.residual_scale : 1; /* the yardstick of S */
    /* the load's gauge from here on */
    if (tsg_npath_gauge(w, w->lv1, w->q, 1) < 0) {
        tsg_say(msg, msglen, "no choice of coordinates fixes the rigid motions of the load");
        return TSG_ESINGULAR;
    }
    if (!tsg_npath_push_point(w, w->q, w->mu, 0.0, info.iterations, 0, &c))
        return TSG_ENOMEM;
    if (w->ng < ng0) {
        /* free at zero load, fixed by the load: the start is a branch
           point (every such motion of it an equilibrium); the first step
           in the load alone, by Newton at lambda = h_start */
        const double l1 = fmin(w->po.h_start, w->po.lambda_end);
        int it;
        memcpy(w->q1, w->q, w->nq * sizeof *w->q);
        memcpy(w->mu1, w->mu, w->ne * sizeof *w->mu);
        w->lambda = l1; /* the Hessian there, where the load holds them */
        it = tsg_npath_correct(w, w->q1, w->mu1, &w->lambda, NULL, NULL, l1, w->o->max_iter);
        if (it < 0 || !tsg_npath_verified(w, w->q1, l1, &c)) {
            tsg_say(msg, msglen,
                    "the path cannot start: Newton found no equilibrium at load factor %.6g "
                    "from the start (its first step, in the load alone, where the load fixes "
                    "rigid motions that are free without it; a singular system there is a part "
                    "of the structure that no member or support holds)",
                    l1);
            return TSG_ENOCONV;
        }
        memcpy(w->q, w->q1, w->nq * sizeof *w->q);
        memcpy(w->mu, w->mu1, w->ne * sizeof *w->mu);
        w->lambda = l1;
        if (!tsg_npath_push_point(w, w->q, w->mu, l1, it, l1, &c))
            return TSG_ENOMEM;
    }
    if (!tsg_npath_tangent(w, w->q, w->mu, w->lambda, NULL, w->tau)) {
        tsg_say(msg, msglen,
                "the path cannot start: the system is singular at load factor %.6g (no "
                "stiffness holds the start; give ties, or supports)",
                w->lambda);
        return TSG_ESINGULAR;
    }
    w->h_step = w->po.h_start;
    w->r->status = TSG_OK;
    return TSG_OK;
}

/* The tangent carried over to a new set of moved coordinates: zero on the
   ones now held, scaled to unit length again. */
static void np_tangent_regauge(np_run *w, double *t)
{
    size_t i;
    double nrm;
    for (i = 0; i < w->nq; i++)
        if (!w->active[i])
            t[i] = 0;
    nrm = tsg_npath_norm(w, t);
    if (nrm > 0)
        for (i = 0; i < w->nq + w->ne + 1; i++)
            t[i] /= nrm;
}

/* One step: the gauge checked, the predictor (the last step lands on
   lambda_end exactly), the corrector, the verification, the tangent, the
   events, and the new point with the next step's length.  1 to go on, 0
   at the end, -1 out of memory. */
static int np_step(np_run *w, int *retries)
{
    const tsg_path_options *po = &w->po;
    const size_t nq = w->nq, ne = w->ne, L = nq + ne + 1;
    tsg_node_check c;
    double hs = w->h_step, l1, lstop = po->lambda_end;
    size_t i;
    int it, final = 0, ev, gauge;
    if (po->progress)
        po->progress(w->lambda, w->r->np, po->progress_user);
    if (po->stop && po->stop(po->stop_user)) {
        w->r->status = TSG_ENOCONV;
        w->r->interrupted = 1;
        snprintf(w->r->message, sizeof w->r->message,
                 "INTERRUPTED at load factor %.10g: the path is kept up to there", w->lambda);
        return 0;
    }
    if (w->r->np >= po->max_points) {
        w->r->status = TSG_ENOCONV;
        snprintf(w->r->message, sizeof w->r->message,
                 "the path reached %zu points at load factor %.6g without reaching %.6g",
                 po->max_points, w->lambda, po->lambda_end);
        return 0;
    }
    gauge = tsg_npath_gauge(w, w->lv1, w->q, 0);
    if (gauge < 0)
        return tsg_npath_unconverged(
                   w,
                   "at load factor %.10g no choice of coordinates fixes the rigid "
                   "motions",
                   w->lambda, 0)
                   ? 0
                   : -1;
    if (gauge > 0)
        np_tangent_regauge(w, w->tau);
    if (w->lambda + hs * w->tau[L - 1] > lstop && w->tau[L - 1] > 0) {
        hs = (lstop - w->lambda) / w->tau[L - 1];
        final = 1;
    }
    for (i = 0; i < nq; i++)
        w->q1[i] = w->q[i] + hs * w->tau[i];
    for (i = 0; i < ne; i++)
        w->mu1[i] = w->mu[i] + hs * w->tau[nq + i];
    l1 = w->lambda + hs * w->tau[L - 1];
    memcpy(w->qp, w->q1, nq * sizeof *w->qp);
    it = final ? tsg_npath_correct(w, w->q1, w->mu1, &l1, NULL, NULL, lstop, po->max_corrector)
               : tsg_npath_correct(w, w->q1, w->mu1, &l1, w->tau, w->qp, l1, po->max_corrector);
    if (!final && it >= 0 && l1 > lstop && w->tau[L - 1] > 0) {
        /* corrected past the end (the path bends up): the last step
           instead, predicted to lambda_end and corrected there */
        hs = (lstop - w->lambda) / w->tau[L - 1];
        final = 1;
        for (i = 0; i < nq; i++)
            w->q1[i] = w->q[i] + hs * w->tau[i];
        for (i = 0; i < ne; i++)
            w->mu1[i] = w->mu[i] + hs * w->tau[nq + i];
        l1 = lstop;
        it = tsg_npath_correct(w, w->q1, w->mu1, &l1, NULL, NULL, lstop, po->max_corrector);
    }
    if (it < 0 || !tsg_npath_verified(w, w->q1, l1, &c) ||
        !tsg_npath_tangent(w, w->q1, w->mu1, l1, w->tau, w->tau1)) {
        w->h_step = 0.5 * hs;
        if (w->h_step < po->h_min)
            return tsg_npath_unconverged(w,
                                         "the step fell below %.3g at load factor %.10g: Newton's "
                                         "corrector does not converge beyond it",
                                         po->h_min, w->lambda)
                       ? 0
                       : -1;
        return 1;
    }
    if (final) /* corrected at lambda_end: its arclength is its projection */
        hs = np_along(w, w->tau, w->q1, l1, w->q, w->lambda);
    ev = tsg_npath_events(w, &w->r->pts[w->r->np - 1], l1, hs, retries);
    if (ev == NPE_OOM)
        return -1;
    if (ev == NPE_RETRY) {
        w->h_step = 0.5 * hs;
        return 1;
    }
    if (ev == NPE_FOLD_END)
        return 0;
    if (ev == NPE_JUMPED) {
        /* snapped through: on from the stable state reached (w->q, w->mu
           at w->lambda, stored as a point), toward increasing load */
        if (tsg_npath_gauge(w, w->lv1, w->q, 0) < 0 ||
            !tsg_npath_tangent(w, w->q, w->mu, w->lambda, NULL, w->tau))
            return tsg_npath_unconverged(w,
                                         "the path cannot go on from the state it snapped to "
                                         "at load factor %.10g: the system is singular there",
                                         w->lambda, 0)
                       ? 0
                       : -1;
        w->h_step = po->h_start;
        return 1;
    }
    if (!tsg_npath_push_point(w, w->q1, w->mu1, l1, it, hs, &c)) /* c: its verification above */
        return -1;
    memcpy(w->q, w->q1, nq * sizeof *w->q);
    memcpy(w->mu, w->mu1, ne * sizeof *w->mu);
    w->lambda = l1;
    memcpy(w->tau, w->tau1, L * sizeof *w->tau);
    if (it <= po->easy_iter)
        w->h_step = fmin(hs * po->grow, po->h_max);
    if (final)
        return 0;
    if (w->lambda < 0) {
        w->r->status = TSG_ENOCONV;
        snprintf(w->r->message, sizeof w->r->message, "the path turned back to zero load");
        return 0;
    }
    return 1;
}

tsg_status tsg_path_nodes(const tsg_problem *p, const tsg_path_options *po, tsg_path_result **out,
                          char *msg, size_t msglen)
{
    np_run w;
    tsg_model *m = tsg_model_copy(p->model);
    tsg_status st;
    size_t i;
    int rc = 1, retries = 0;
    memset(&w, 0, sizeof w);
    *out = NULL;
    if (!m)
        return TSG_ENOMEM;
    w.p = p, w.o = &p->options, w.po = *po;
    if (w.po.event_tol == 0)
        w.po.event_tol = p->options.event_tol;
    st = np_check(&w, m, msg, msglen);
    if (st != TSG_OK) {
        tsg_model_free(m);
        return st;
    }
    w.r = calloc(1, sizeof *w.r);
    if (!w.r) {
        tsg_model_free(m);
        return TSG_ENOMEM;
    }
    w.r->model = m;
    w.r->branch_from = NAN;
    w.m = m;
    w.nq = tsg_model_nq(m), w.ne = tsg_model_neq(m), w.nt = tsg_model_nties(m);
    w.nn = tsg_model_nnodes(m);
    w.lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    w.radius = p->options.contact_radius * w.lmax;
    for (i = 0; i < w.nn; i++)
        if (tsg_model_supported(m, i) & TSG_SUPPORT_Z)
            w.floor = 1;
    st = np_alloc(&w);
    if (st == TSG_OK)
        st = np_start(&w, msg, msglen);
    while (st == TSG_OK && rc > 0 && w.lambda < w.po.lambda_end * (1 - w.po.event_tol))
        rc = np_step(&w, &retries);
    if (st == TSG_OK && rc < 0)
        st = TSG_ENOMEM;
    np_free(&w);
    if (st != TSG_OK) {
        if (st == TSG_ENOMEM)
            tsg_say(msg, msglen, "out of memory");
        tsg_path_result_free(w.r);
        return st;
    }
    *out = w.r;
    return w.r->status;
}
