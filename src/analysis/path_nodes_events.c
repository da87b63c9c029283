/* SPDX-License-Identifier: MIT */
/* The events of the path on a structure of nodes and members
   (src/analysis/path_nodes.c; docs/path.md "Structures of nodes and
   members"): their functions, their location by regula falsi on the
   arclength (as the thesis models', src/analysis/path_events.c) and their
   order along the step. */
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
#include "solvers/backend.h"
#include "tsg_contact.h"
#include "tsg_verify.h"

/* ------------------------------------------------------- the snap-through */

/* The minimiser of the snap-through: the problem's method if it is SLSQP or
   Ipopt (the two that take equality constraints), else SLSQP, else Ipopt;
   NULL if neither is built in. */
static const tsg_backend *np_minimiser(const tsg_options *o)
{
    if ((o->method == TSG_METHOD_SLSQP || o->method == TSG_METHOD_IPOPT) &&
        tsg_method_available(o->method))
        return tsg_backend_for(o->method);
    if (tsg_method_available(TSG_METHOD_SLSQP))
        return tsg_backend_for(TSG_METHOD_SLSQP);
    if (tsg_method_available(TSG_METHOD_IPOPT))
        return tsg_backend_for(TSG_METHOD_IPOPT);
    return NULL;
}

/* The largest difference, over the longest strut, of the distances between
   any two nodes at qa and at qb (node positions xa, xb: 3 nnodes each, the
   caller's): zero when they differ by a rigid motion. */
static double np_shape_distance(const np_run *w, const double *qa, const double *qb, double *xa,
                                double *xb)
{
    double d = 0;
    size_t i, j, k;
    tsg_model_node_positions(w->m, qa, xa);
    tsg_model_node_positions(w->m, qb, xb);
    for (i = 0; i < w->nn; i++)
        for (j = i + 1; j < w->nn; j++) {
            double da = 0, db = 0;
            for (k = 0; k < 3; k++) {
                da += (xa[3 * i + k] - xa[3 * j + k]) * (xa[3 * i + k] - xa[3 * j + k]);
                db += (xb[3 * i + k] - xb[3 * j + k]) * (xb[3 * i + k] - xb[3 * j + k]);
            }
            d = fmax(d, fabs(sqrt(da) - sqrt(db)));
        }
    return d / w->lmax;
}

/* Whether node i lies over the floor of a structure of nodes: some node
   of the structure is supported in z (else its height is a choice of the
   gauge, and there is no floor), node i is not, and it starts at or above
   z = 0 (to active_tol of the longest strut) -- the floor of solver.ground
   (every node not supported in z, z >= 0) for the nodes that start on its
   side of it (a net given hanging below its supports at z = 0 has no floor
   under it). */
int tsg_npath_floor_node(const np_run *w, size_t i)
{
    return w->floor && !(tsg_model_supported(w->m, i) & TSG_SUPPORT_Z) &&
           tsg_model_node(w->m, i)[2] >= -w->o->active_tol * w->lmax;
}

/* One minimisation of Pi at load factor lambda (1 + po.snap_overload),
   past the fold, from q (in/out), its equalities' multipliers into mu, by
   the minimiser be (workspace ws) on the moved coordinates, then Newton on
   the KKT system from there at lambda (the polish of solve's minimiser
   states); 1 if it ends at a verified
   equilibrium whose stability class is a minimum, with its verification in
   *c and Pi in *pi, its class in *cls. */
static int np_minimise(np_run *w, const tsg_backend *be, void *ws, double lambda, double *q,
                       double *mu, tsg_node_check *c, double *pi, tsg_stab_class *cls)
{
    tsg_backend_info info;
    size_t index;
    tsg_status st;
    if (tsg_model_load_vector(w->m, lambda * (1 + w->po.snap_overload), q, w->lv) != TSG_OK)
        return 0;
    memset(&info, 0, sizeof info);
    info.eq_mult = mu;
    st = be->solve(w->m, w->lv, w->active, w->o, ws, q, &info);
    if (st != TSG_OK && st != TSG_ENOCONV)
        return 0;
    memset(&info, 0, sizeof info);
    if (tsg_model_load_vector(w->m, lambda, q, w->lv) != TSG_OK ||
        tsg_newton_kkt(w->m, w->lv, w->active, w->o, w->nw, q, mu, &info) != TSG_OK ||
        !tsg_npath_verified(w, q, lambda, c))
        return 0;
    if (tsg_npath_spectrum(w, q, mu, lambda, cls, &index) == 0 || *cls != TSG_STAB_MINIMUM)
        return 0;
    tsg_model_load_vector(w->m, lambda, q, w->lv);
    return tsg_energy(w->m, w->lv, q, pi, NULL, NULL) == TSG_OK;
}

/* The snap-through from the fold e (its state e->q, its critical vector
   e->eigvec): from e->q nudged by po.nudge along the critical vector, first
   to the side where Pi is lower, a minimisation of Pi just past the fold's
   load (np_minimise: SLSQP or Ipopt, with the equality constraints, then
   Newton on the KKT system at the fold's load and the stability class); if that side leads to no
   minimum away from the fold's shape (next to a fold Pi is flat to third
   order along the vector, and a minimum within the nudge of the fold's
   shape is the stable state just before it), the other side.  The target
   into e->snap_q (and its multipliers into w->mup, its verification into
   *c), with its Pi, class, largest node displacement, lowest node over the
   floor (tsg_npath_floor_node) and contacts (tsg_contact_check, radius
   contact_radius times the longest strut); e->snap_valid if no node over
   the floor went below it and nothing touches that did not touch at the
   fold.  0 if no minimiser is built
   in or none was found (e->snap 0), 1 if found, -1 out of memory. */
int tsg_npath_snap(np_run *w, tsg_event *e, tsg_node_check *c)
{
    const size_t nq = w->nq, ne = w->ne, nn = w->nn;
    const tsg_backend *be = np_minimiser(w->o);
    const double d = w->po.nudge, lf = e->load_factor;
    double *qt = malloc((2 * nq + 6 * nn + ne + 1) * sizeof *qt), *qm = qt ? qt + nq : NULL;
    double *xa = qm ? qm + nq : NULL, *xb = xa ? xa + 3 * nn : NULL, *mu0 = xb ? xb + 3 * nn : NULL;
    double pip = NAN, pim = NAN;
    void *ws = NULL;
    size_t i;
    int side, found = 0;
    e->snap_q = malloc((nq + 1) * sizeof *e->snap_q);
    if (!qt || !e->snap_q) {
        free(qt);
        return -1;
    }
    if (!be || !e->eigvec) {
        free(qt);
        return 0;
    }
    ws = be->alloc ? be->alloc(w->m) : NULL;
    if (be->alloc && !ws) {
        free(qt);
        return -1;
    }
    memcpy(mu0, w->mu1, ne * sizeof *mu0); /* the multipliers near the fold */
    tsg_model_load_vector(w->m, lf, e->q, w->lv);
    for (i = 0; i < nq; i++) {
        qt[i] = e->q[i] + d * e->eigvec[i];
        qm[i] = e->q[i] - d * e->eigvec[i];
    }
    if (tsg_energy(w->m, w->lv, qt, &pip, NULL, NULL) != TSG_OK ||
        tsg_energy(w->m, w->lv, qm, &pim, NULL, NULL) != TSG_OK)
        pip = pim = 0;
    for (side = 0; side < 2 && !found; side++) {
        const double sg = (pip < pim) == (side == 0) ? 1 : -1;
        for (i = 0; i < nq; i++)
            e->snap_q[i] = e->q[i] + sg * d * e->eigvec[i];
        memcpy(w->mup, mu0, ne * sizeof *w->mup);
        found = np_minimise(w, be, ws, lf, e->snap_q, w->mup, c, &e->snap_pi, &e->snap_class) &&
                np_shape_distance(w, e->snap_q, e->q, xa, xb) > d;
    }
    if (be->free)
        be->free(ws);
    e->snap = found;
    if (found) {
        tsg_contact_report cr;
        int fold_touching;
        const double radius = w->o->contact_radius * w->lmax;
        tsg_model_node_positions(w->m, e->q, xa);
        tsg_model_node_positions(w->m, e->snap_q, xb);
        e->snap_max_jump = 0;
        e->snap_min_z = HUGE_VAL;
        for (i = 0; i < nn; i++) {
            const double dx = xb[3 * i] - xa[3 * i], dy = xb[3 * i + 1] - xa[3 * i + 1];
            const double dz = xb[3 * i + 2] - xa[3 * i + 2];
            e->snap_max_jump = fmax(e->snap_max_jump, sqrt(dx * dx + dy * dy + dz * dz));
            if (tsg_npath_floor_node(w, i))
                e->snap_min_z = fmin(e->snap_min_z, xb[3 * i + 2]);
        }
        e->snap_touching =
            radius > 0 && tsg_contact_check(w->m, e->snap_q, radius, &cr) == TSG_OK && cr.touching;
        /* a contact the fold's state had already (a structure given with
           its members closer than the radius) does not make it invalid */
        fold_touching =
            e->snap_touching && tsg_contact_check(w->m, e->q, radius, &cr) == TSG_OK && cr.touching;
        e->snap_valid =
            !(e->snap_min_z < -w->o->active_tol * w->lmax) && !(e->snap_touching && !fold_touching);
    }
    free(qt);
    return found;
}

/* ------------------------------------------------------------- events */

/* The endpoints of strut j (tie j with tie) at node positions x into p, r. */
static void np_segment(const np_run *w, const double *x, int tie, size_t j, const double **p,
                       const double **r)
{
    size_t nd[2];
    if (tie)
        tsg_model_tie_nodes(w->m, j, nd);
    else
        tsg_model_strut_nodes(w->m, j, nd);
    *p = x + 3 * nd[0], *r = x + 3 * nd[1];
}

/* Whether strut (or tie, tie) a and strut b meet at a node by
   construction: such members are not compared (as tsg_contact_check). */
static int np_share(const np_run *w, int tie, size_t a, size_t b)
{
    size_t na[2], nb[2];
    if (tie)
        tsg_model_tie_nodes(w->m, a, na);
    else
        tsg_model_strut_nodes(w->m, a, na);
    tsg_model_strut_nodes(w->m, b, nb);
    return na[0] == nb[0] || na[0] == nb[1] || na[1] == nb[0] || na[1] == nb[1];
}

/* The contact event function of struts (or tie, with tie) a and strut b at
   node positions x: their axes' least distance (tsg_segment_distance) less
   two strut radii (a tie: one). */
static double np_contact_value(const np_run *w, const double *x, int tie, size_t a, size_t b)
{
    const double *p1, *r1, *p2, *r2;
    np_segment(w, x, tie, a, &p1, &r1);
    np_segment(w, x, 0, b, &p2, &r2);
    return tsg_segment_distance(p1, r1, p2, r2, NULL, NULL) - (tie ? 1 : 2) * w->radius;
}

/* The value of event function (kind, which, span) at (q, mu, lambda);
   NE_TURN: the load component of the tangent there oriented along t. */
static double np_event_value(np_run *w, int kind, size_t which, size_t span, const double *q,
                             const double *mu, double lambda, const double *t)
{
    if (kind == NE_SLACK) {
        tsg_model_tie_lengths(w->m, q, w->tl);
        return w->tl[which] - tsg_model_tie(w->m, which)->free_length;
    }
    if (kind == NE_TURN)
        return tsg_npath_tangent(w, q, mu, lambda, t, w->tt) ? w->tt[w->nq + w->ne] : NAN;
    if (kind == NE_FLOOR || kind == NE_STRUT || kind == NE_TIE) {
        tsg_model_node_positions(w->m, q, w->xe1);
        return kind == NE_FLOOR ? w->xe1[3 * which + 2]
                                : np_contact_value(w, w->xe1, kind == NE_TIE, which, span);
    }
    {
        /* several eigenvalues crossing together (a symmetric pair): their
           mean, as the thesis models' path (path_events.c) */
        tsg_stab_class cls;
        size_t index, k, neig = tsg_npath_spectrum(w, q, mu, lambda, &cls, &index);
        double sum = 0;
        if (which + span > neig)
            return NAN;
        for (k = 0; k < span; k++)
            sum += w->eig[which + k];
        return sum / (double)span;
    }
}

/* Locates the zero of an event function between the point (w->q, w->mu,
   w->lambda) with tangent w->tau and the trial an arclength h1 further,
   where the function has the values f0 and f1 of opposite signs: regula
   falsi (Illinois) on the arclength, each trial predicted from the
   bracket's near end (kept as a state on the path with its own tangent)
   and corrected onto the path.  The state at the event into pk.  1 if
   located to event_tol (in the load factor and in the arclength). */
static int np_locate(np_run *w, np_pick *pk, double h1)
{
    const size_t nq = w->nq, ne = w->ne, L = nq + ne + 1;
    path_bracket b = { 0, h1, pk->fa, pk->fb, w->lambda, w->lambda + h1 * w->tau[nq + ne], 0 };
    double *tlo = w->tau1, s_off = 0;
    double *tkeep = malloc(L * sizeof *tkeep);
    int it, off_branch = 0, ok = 0;
    size_t i;
    if (!tkeep)
        return 0;
    /* tau1 (the trial's tangent) is kept aside: the bracket's near-end
       tangent uses its storage */
    memcpy(tkeep, w->tau1, L * sizeof *tkeep);
    memcpy(w->qa, w->q, nq * sizeof *w->q);
    memcpy(w->mua, w->mu, ne * sizeof *w->mu);
    memcpy(tlo, w->tau, L * sizeof *tlo);
    memcpy(pk->q, w->q1, nq * sizeof *pk->q);
    memcpy(pk->mu, w->mu1, ne * sizeof *pk->mu);
    pk->l = b.lam1, pk->s = h1;
    for (it = 0; it < LOCATE_MAX_ITER; it++) {
        double s = tsg_path_bracket_trial(&b, off_branch, s_off), lam, lpred, f, dc = 0;
        off_branch = 0;
        for (i = 0; i < nq; i++)
            w->qp[i] = w->qa[i] + (s - b.s0) * tlo[i];
        for (i = 0; i < ne; i++)
            w->mup[i] = w->mua[i] + (s - b.s0) * tlo[nq + i];
        lpred = lam = b.lam0 + (s - b.s0) * tlo[nq + ne];
        memcpy(w->q1, w->qp, nq * sizeof *w->q1);
        memcpy(w->mu1, w->mup, ne * sizeof *w->mu1);
        if (tsg_npath_correct(w, w->q1, w->mu1, &lam, tlo, w->qp, lpred,
                              LOCATE_CORRECTOR_FACTOR * w->po.max_corrector) < 0)
            break;
        /* a correction longer than the prediction's step went to another
           branch: a trial nearer the bracket's near end */
        dc = (lam - lpred) * (lam - lpred);
        for (i = 0; i < w->na; i++) {
            const size_t a = w->act[i];
            dc += (w->q1[a] - w->qp[a]) * (w->q1[a] - w->qp[a]) / (w->wt[a] * w->wt[a]);
        }
        if (sqrt(dc) > s - b.s0) {
            off_branch = 1, s_off = s;
            continue;
        }
        f = np_event_value(w, pk->kind, pk->which, pk->span, w->q1, w->mu1, lam, tlo);
        if (!isfinite(f))
            break;
        memcpy(pk->q, w->q1, nq * sizeof *pk->q);
        memcpy(pk->mu, w->mu1, ne * sizeof *pk->mu);
        pk->l = lam, pk->s = s, pk->value = f;
        if (tsg_path_bracket_take(&b, s, f, lam)) {
            memcpy(w->qa, w->q1, nq * sizeof *w->qa);
            memcpy(w->mua, w->mu1, ne * sizeof *w->mua);
            if (!tsg_npath_tangent(w, w->qa, w->mua, b.lam0, tlo, w->tt))
                break;
            memcpy(tlo, w->tt, L * sizeof *tlo);
        }
        if (tsg_path_bracket_located(&b, lam, f, w->po.event_tol)) {
            ok = 1;
            break;
        }
    }
    memcpy(w->tau1, tkeep, L * sizeof *tkeep);
    free(tkeep);
    return ok;
}

/* Compares event function values a and b at the step's ends: a bound
   reached (from positive to zero or below: a slack tie, a node on the
   floor, a contact) or, for an eigenvalue and the tangent's load
   component, a sign change either way; if so a candidate (the room for
   them grown as needed; their states' storage is assigned by
   np_candidate_states).  0 if out of memory. */
static int np_consider(np_run *w, int kind, size_t which, size_t span, double a, double b, double h)
{
    np_pick *pk;
    if (!isfinite(a) || !isfinite(b))
        return 1;
    if (kind == NE_EIG || kind == NE_TURN ? (a > 0) == (b > 0) : !(a > 0 && b <= 0))
        return 1;
    if (w->ncand == w->capcand) {
        const size_t cap = 2 * w->capcand;
        np_pick *c = realloc(w->cand, cap * sizeof *c);
        double *buf;
        if (!c)
            return 0;
        w->cand = c;
        buf = realloc(w->candbuf, (cap * (w->nq + w->ne) + 1) * sizeof *buf);
        if (!buf)
            return 0;
        w->candbuf = buf;
        w->capcand = cap;
    }
    pk = &w->cand[w->ncand++];
    pk->kind = kind, pk->which = which, pk->span = span, pk->fa = a, pk->fb = b;
    pk->s = h * a / (a - b);
    pk->ok = 0;
    return 1;
}

/* Each candidate's state storage in w->candbuf. */
static void np_candidate_states(np_run *w)
{
    size_t i;
    for (i = 0; i < w->ncand; i++) {
        w->cand[i].q = w->candbuf + i * (w->nq + w->ne);
        w->cand[i].mu = w->cand[i].q + w->nq;
    }
}

/* The floor and contact candidates of the step from (w->q) to the trial q1:
   every node over the floor (tsg_npath_floor_node) whose height reaches
   zero, and, where the trial has members closer than the radius
   (tsg_contact_check, which finds the least distances of large structures
   without visiting every pair), every pair of struts, and of a tie and a
   strut, not meeting at a node, whose distance reaches its threshold.  0 if
   out of memory. */
static int np_consider_floor_contact(np_run *w, const double *q1, double hs)
{
    const size_t nn = w->nn, ns = tsg_model_nstruts(w->m), nt = w->nt;
    tsg_contact_report cr;
    size_t i, j;
    int tie;
    tsg_model_node_positions(w->m, w->q, w->xe);
    tsg_model_node_positions(w->m, q1, w->xe1);
    for (i = 0; i < nn; i++)
        if (tsg_npath_floor_node(w, i) &&
            !np_consider(w, NE_FLOOR, i, 0, w->xe[3 * i + 2], w->xe1[3 * i + 2], hs))
            return 0;
    if (!(w->radius > 0))
        return 1;
    {
        const tsg_status st = tsg_contact_check(w->m, q1, w->radius, &cr);
        if (st == TSG_ENOMEM)
            return 0;
        if (st != TSG_OK || !cr.touching)
            return 1;
    }
    for (tie = 0; tie < 2; tie++)
        for (i = 0; i < (tie ? nt : ns); i++)
            for (j = tie ? 0 : i + 1; j < ns; j++) {
                double a, b;
                if (np_share(w, tie, i, j))
                    continue;
                b = np_contact_value(w, w->xe1, tie, i, j);
                if (b > 0)
                    continue;
                a = np_contact_value(w, w->xe, tie, i, j);
                if (!np_consider(w, tie ? NE_TIE : NE_STRUT, i, j, a, b, hs))
                    return 0;
            }
    return 1;
}

static int by_arclength(const void *x, const void *y)
{
    const np_pick *a = x, *b = y;
    if (a->s != b->s)
        return (a->s > b->s) - (a->s < b->s);
    if (a->kind != b->kind)
        return (a->kind > b->kind) - (a->kind < b->kind);
    return (a->which > b->which) - (a->which < b->which);
}

/* The events of the step from the current point (index prev) to the trial
   (w->q1, w->mu1, l1) an arclength hs further with its tangent w->tau1:
   slack ties, an eigenvalue crossing zero (a fold where the load factor
   turns back in the step, a bifurcation where it goes on), and a fold
   where the load factor turns back with no eigenvalue changing sign; each
   located and stored in path order. */
int tsg_npath_events(np_run *w, const tsg_path_point *prev, double l1, double hs, int *retries)
{
    const size_t nq = w->nq, ne = w->ne;
    const int turned = (w->tau[nq + ne] > 0) != (w->tau1[nq + ne] > 0);
    tsg_stab_class cls;
    size_t i, index1 = 0, neig1;
    int eig = 0, rc = NPE_NONE, ok = 1;
    double *q1 = malloc((nq + ne + 1) * sizeof *q1), *mu1 = q1 ? q1 + nq : NULL;
    if (!q1)
        return NPE_OOM;
    memcpy(q1, w->q1, nq * sizeof *q1);
    memcpy(mu1, w->mu1, ne * sizeof *mu1);
    w->ncand = 0;
    for (i = 0; i < w->nt; i++)
        ok = ok && np_consider(w, NE_SLACK, i, 1,
                               np_event_value(w, NE_SLACK, i, 1, w->q, w->mu, w->lambda, NULL),
                               np_event_value(w, NE_SLACK, i, 1, q1, mu1, l1, NULL), hs);
    ok = ok && np_consider_floor_contact(w, q1, hs);
    neig1 = tsg_npath_spectrum(w, q1, mu1, l1, &cls, &index1);
    if (neig1 && prev->det_sign != 0 && index1 != prev->index) {
        /* the eigenvalues that cross: numbers prev->index.. going negative,
           or numbers index1.. coming back positive, together by their mean */
        const size_t lo = index1 > prev->index ? prev->index : index1;
        const size_t span = index1 > prev->index ? index1 - prev->index : prev->index - index1;
        const size_t before = w->ncand;
        ok = ok && np_consider(w, NE_EIG, lo, span,
                               np_event_value(w, NE_EIG, lo, span, w->q, w->mu, w->lambda, NULL),
                               np_event_value(w, NE_EIG, lo, span, q1, mu1, l1, NULL), hs);
        eig = w->ncand > before;
    }
    if (turned && !eig)
        /* the load factor turns back with no eigenvalue changing sign: a
           fold all the same (the limit point test of AUTO and MATCONT) */
        ok = ok && np_consider(w, NE_TURN, 0, 1, w->tau[nq + ne], w->tau1[nq + ne], hs);
    if (!ok) {
        free(q1);
        return NPE_OOM;
    }
    np_candidate_states(w);
    for (i = 0; i < w->ncand; i++) {
        /* every location starts from the step's start; the trial is put
           back after each */
        w->cand[i].ok = np_locate(w, &w->cand[i], hs) &&
                        tsg_npath_verified(w, w->cand[i].q, w->cand[i].l, NULL);
        memcpy(w->q1, q1, nq * sizeof *q1);
        memcpy(w->mu1, mu1, ne * sizeof *mu1);
        if (!w->cand[i].ok && (w->cand[i].kind == NE_EIG || w->cand[i].kind == NE_TURN) &&
            hs > 2 * w->po.h_min && *retries < LOCATE_RETRIES) {
            /* a fold or crossing not located: the step again, shorter */
            (*retries)++;
            free(q1);
            return NPE_RETRY;
        }
    }
    *retries = 0;
    qsort(w->cand, w->ncand, sizeof *w->cand, by_arclength);
    for (i = 0; i < w->ncand && rc != NPE_FOLD_END && rc != NPE_JUMPED; i++) {
        np_pick *pk = &w->cand[i];
        const int fold = pk->kind == NE_TURN || (pk->kind == NE_EIG && turned);
        const tsg_event_kind kind = pk->kind == NE_SLACK   ? TSG_EVENT_SLACK
                                    : pk->kind == NE_FLOOR ? TSG_EVENT_GROUND
                                    : pk->kind == NE_STRUT ? TSG_EVENT_STRUT_CONTACT
                                    : pk->kind == NE_TIE   ? TSG_EVENT_TIE_CONTACT
                                    : fold                 ? TSG_EVENT_FOLD
                                                           : TSG_EVENT_BIFURCATION;
        const int critical = kind == TSG_EVENT_FOLD || kind == TSG_EVENT_BIFURCATION;
        tsg_event *e = tsg_npath_push_event(w, kind, pk->q, pk->mu, pk->l);
        if (!e) {
            free(q1);
            return NPE_OOM;
        }
        e->which = critical ? 0 : pk->which;
        if (pk->kind == NE_STRUT || pk->kind == NE_TIE) {
            e->other = pk->span;
            e->threshold = (pk->kind == NE_TIE ? 1 : 2) * w->radius;
        }
        e->value = pk->value;
        e->located = pk->ok;
        e->arclength = prev->arclength + pk->s;
        if (!pk->ok) { /* the state is the point after it */
            memcpy(e->q, q1, nq * sizeof *q1);
            e->load_factor = l1;
            e->value = pk->fb;
            e->arclength = prev->arclength + hs;
        }
        if (critical) {
            /* the critical eigenvalue: the first of those that cross, or
               at a fold with none changing sign the one nearest zero */
            size_t crit = pk->kind == NE_EIG ? pk->which : 0, idx, neig;
            tsg_stab_class c2;
            const double *emu = pk->ok ? pk->mu : mu1;
            neig = tsg_npath_spectrum(w, e->q, emu, e->load_factor, &c2, &idx);
            for (idx = 0; pk->kind == NE_TURN && idx < neig; idx++)
                if (fabs(w->eig[idx]) < fabs(w->eig[crit]))
                    crit = idx;
            tsg_npath_spectrum_at(w, e->q, emu, e->load_factor, &c2, &idx, e, crit);
            e->det_sign_before = prev->det_sign;
            e->index_before = prev->index;
            e->index_after = index1;
            e->det_sign_after = cls == TSG_STAB_SINGULAR ? 0 : index1 % 2 ? -1 : 1;
        }
        if (fold && w->po.after_fold != TSG_AFTER_FOLD_FOLLOW) {
            /* the snap-through: the path goes on from the stable state it
               reaches, or ends at the fold */
            tsg_node_check c;
            const int sn = pk->ok ? tsg_npath_snap(w, e, &c) : 0;
            if (sn < 0) {
                free(q1);
                return NPE_OOM;
            }
            w->r->branch++;
            w->r->branch_from = e->load_factor;
            if (sn > 0 && e->snap_valid) {
                if (!tsg_npath_push_point(w, e->snap_q, w->mup, e->load_factor, 0, 0, &c)) {
                    free(q1);
                    return NPE_OOM;
                }
                memcpy(w->q, e->snap_q, nq * sizeof *w->q);
                memcpy(w->mu, w->mup, ne * sizeof *w->mu);
                w->lambda = e->load_factor;
                rc = NPE_JUMPED;
                break;
            }
            w->r->status = TSG_ENOCONV;
            if (!pk->ok)
                snprintf(w->r->message, sizeof w->r->message,
                         "a fold before load factor %.10g, not located: no snap-through from "
                         "it, so the path ends here",
                         e->load_factor);
            else if (!np_minimiser(w->o))
                snprintf(w->r->message, sizeof w->r->message,
                         "a fold at load factor %.10g: past it there is no nearby equilibrium, "
                         "and the snap-through needs a minimiser with equality constraints "
                         "(SLSQP or Ipopt), neither of which is built in, so the path ends here "
                         "(--after-fold follow follows the branch past the fold)",
                         e->load_factor);
            else if (sn > 0)
                snprintf(w->r->message, sizeof w->r->message,
                         "a fold at load factor %.10g: the stable state the structure snaps to "
                         "is not physically valid (%s), so the path ends here",
                         e->load_factor,
                         e->snap_touching ? "struts touch or a tie passes through a strut"
                                          : "a node goes below the floor");
            else
                snprintf(w->r->message, sizeof w->r->message,
                         "a fold at load factor %.10g: past it there is no nearby equilibrium, "
                         "and no stable state was found to snap to, so the path ends here "
                         "(--after-fold follow follows the branch past the fold)",
                         e->load_factor);
            rc = NPE_FOLD_END;
        } else {
            rc = NPE_FOUND;
            if (fold) {
                /* past it the path is a new piece, followed */
                w->r->branch++;
                w->r->branch_from = e->load_factor;
            }
        }
    }
    memcpy(w->q1, q1, nq * sizeof *q1);
    memcpy(w->mu1, mu1, ne * sizeof *mu1);
    free(q1);
    return rc;
}
