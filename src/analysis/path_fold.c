/* SPDX-License-Identifier: MIT */
/* After a fold or at a bifurcation: the snap-through (a descent to a
   minimum of Pi at the fold's load) and its validity, the switch to the
   crossing branch, and the test for a fold passed before (a closed loop). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/driver.h"
#include "analysis/path_impl.h"
#include "core/model_impl.h"
#include "core/status_impl.h"
#include "core/problem_impl.h"
#include "linalg/dense.h"
#include "solvers/backend.h"
#include "tsg_contact.h"
#include "tsg_energy.h"
#include "tsg_follower.h"
#include "tsg_path.h"
#include "tsg_verify.h"

/* A descent-Newton minimisation of Pi at load factor lambda from qout
   (in/out), on the free coordinates with the rigid motions projected out
   (tsg_path_spectrum()'s eigenvectors, so no gauge is held): the Hessian shifted to
   be positive definite, a line search on Pi.  Returns 1 if it ends at a
   minimum (verified on every free coordinate); *pi_out and *cls then, or at
   the equilibrium it ends at, its Pi and class. */
static int descend(pw *w, double lambda, double *qout, double *pi_out, tsg_stab_class *cls)
{
    const size_t na = w->na, nf = w->nf;
    double pi, *d = w->corr.qs; /* nf: the step, physical units */
    size_t i, k, index;
    int it, ds;
    for (it = 0; it < w->po->snap_max_iter; it++) {
        double gmax = 0, scale, shift, gd = 0, t = 1, big = 0, fmx;
        if (!tsg_path_spectrum(w, qout, lambda, &index, &ds))
            return 0;
        for (k = 0; k < TSG_LV * w->n; k++)
            w->load.lv[k] = lambda * w->load.lv1[k];
        tsg_energy(w->m, w->load.lv, qout, &pi, w->corr.g, NULL);
        if (tsg_path_free_residual(w, qout, &fmx, &scale) != TSG_OK)
            return 0;
        for (i = 0; i < nf; i++) /* in tsg_residual's units */
            gmax = fmax(gmax, fabs(w->corr.g[w->vars.fr[i]]) * w->vars.scf[i]);
        for (i = 0; i < na; i++)
            big = fmax(big, fabs(w->spec.eval[i]));
        if (fmx <= w->o->ftol * scale) {
            *pi_out = pi;
            *cls = index ? TSG_STAB_SADDLE : (ds == 0 ? TSG_STAB_SINGULAR : TSG_STAB_MINIMUM);
            return index == 0 && ds != 0;
        }
        /* in the scaled coordinates, with u_k = S^-1 v_k orthonormal:
           d = -S sum_k u_k (u_k . S g) / (e_k + shift), every e_k + shift > 0 */
        shift = w->spec.eval[0] < w->o->eig_tol * big ? -w->spec.eval[0] + w->o->eig_tol * big : 0;
        memset(d, 0, nf * sizeof *d);
        for (k = 0; k < na; k++) {
            double ug = 0;
            for (i = 0; i < nf; i++)
                ug += w->spec.vec[i * na + k] * w->corr.g[w->vars.fr[i]];
            for (i = 0; i < nf; i++)
                d[i] -= w->spec.vec[i * na + k] * ug / (w->spec.eval[k] + shift);
        }
        for (i = 0; i < nf; i++) {
            gd += w->corr.g[w->vars.fr[i]] * d[i];
            if (fabs(d[i]) / w->vars.scf[i] * t > w->po->max_change)
                t = w->po->max_change * w->vars.scf[i] / fabs(d[i]);
        }
        for (;;) {
            double pit, gnew = 0;
            int ok;
            memcpy(w->corr.qt, qout, w->nq * sizeof *qout);
            for (i = 0; i < nf; i++)
                w->corr.qt[w->vars.fr[i]] += t * d[i];
            ok = tsg_energy(w->m, w->load.lv, w->corr.qt, &pit, w->corr.g1, NULL) == TSG_OK;
            for (i = 0; ok && i < nf; i++)
                gnew = fmax(gnew, fabs(w->corr.g1[w->vars.fr[i]]) * w->vars.scf[i]);
            /* descent on Pi (Armijo); once the Hessian is positive definite,
               Newton's steps may be judged by the gradient instead (next to
               the minimum Pi's round-off would stall the Armijo test) */
            if (ok && (pit <= pi + w->o->ls_armijo * t * gd ||
                       (shift == 0 && index == 0 && gnew < gmax))) {
                memcpy(qout, w->corr.qt, w->nq * sizeof *qout);
                break;
            }
            t *= w->o->ls_shrink;
            if (t < w->o->ls_min)
                return 0;
        }
    }
    return 0;
}

/* The largest difference, over the longest strut, of the distances between
   any two of the bases and tops of states qa and qb: zero when they differ
   by a rigid motion. */
static double shape_distance(pw *w, const double *qa, const double *qb)
{
    const size_t n = w->n;
    double *Pa = w->ev.shp, *Pb = w->ev.shp + 6 * n, d = 0; /* 2n points each */
    size_t i, j;
    tsg_model_points(w->m, qa, Pa, Pa + 3 * n);
    tsg_model_points(w->m, qb, Pb, Pb + 3 * n);
    for (i = 0; i < 2 * n; i++)
        for (j = i + 1; j < 2 * n; j++) {
            double da = 0, db = 0;
            size_t k;
            for (k = 0; k < 3; k++) {
                da += (Pa[3 * i + k] - Pa[3 * j + k]) * (Pa[3 * i + k] - Pa[3 * j + k]);
                db += (Pb[3 * i + k] - Pb[3 * j + k]) * (Pb[3 * i + k] - Pb[3 * j + k]);
            }
            d = fmax(d, fabs(sqrt(da) - sqrt(db)));
        }
    return d / w->lmax;
}

/* The snap-through from a fold: from q nudged along the critical direction
   v, first to the side where Pi is lower, a descent to a minimum of Pi at
   the same load (descend()); if that side leads to no minimum (next to a
   fold Pi is flat to third order along v, and round-off can pick the side
   that leads back to the fold), the other side. */
static int snap_through(pw *w, const double *qf, double lambda, const double *v, double *qout,
                        double *pi_out, tsg_stab_class *cls, int *turns, double *turn_pi)
{
    const size_t nf = w->nf;
    double pip, pim, d = w->po->nudge;
    size_t i, k;
    int side;
    for (k = 0; k < TSG_LV * w->n; k++)
        w->load.lv[k] = lambda * w->load.lv1[k];
    memcpy(w->corr.qt, qf, w->nq * sizeof *qf);
    memcpy(qout, qf, w->nq * sizeof *qf);
    for (i = 0; i < nf; i++) {
        w->corr.qt[w->vars.fr[i]] += d * v[w->vars.fr[i]];
        qout[w->vars.fr[i]] -= d * v[w->vars.fr[i]];
    }
    if (tsg_energy(w->m, w->load.lv, w->corr.qt, &pip, NULL, NULL) != TSG_OK ||
        tsg_energy(w->m, w->load.lv, qout, &pim, NULL, NULL) != TSG_OK)
        return 0;
    for (side = 0; side < 2; side++) {
        const double sg = (pip < pim) == (side == 0) ? 1 : -1;
        memcpy(qout, qf, w->nq * sizeof *qf);
        for (i = 0; i < nf; i++)
            qout[w->vars.fr[i]] += sg * d * v[w->vars.fr[i]];
        /* a minimum within the nudge of the fold's shape is none to snap
           to: the stable state just before the fold (located to event_tol,
           it lies about its square root away), or the fold's shape again
           after a full turn of a strut (moments work over each turn) */
        if (descend(w, lambda, qout, pi_out, cls)) {
            double pf = NAN;
            if (shape_distance(w, qout, qf) > d)
                return 1;
            tsg_energy(w->m, w->load.lv, qf, &pf, NULL, NULL);
            if (*pi_out < pf - w->o->ftol * fabs(pf)) {
                *turns = 1;
                *turn_pi = *pi_out - pf;
            }
        }
    }
    return 0;
}

/* Whether the snap-through's target e->snap_q is physically valid: every
   top at or above the floor (to active_tol of the longest strut), no two
   struts closer than two radii, no tie within a radius of a strut
   (tsg_contact_check, radius contact_radius times the longest strut). */
static void snap_validity(pw *w, tsg_event *e)
{
    tsg_contact_report cr;
    size_t j;
    e->snap_min_z = HUGE_VAL;
    for (j = 0; j < w->n; j++) /* A_z = Ls cos eps cos beta (eq. 3.7) */
        e->snap_min_z = fmin(e->snap_min_z, tsg_model_length(w->m, j) *
                                                cos(e->snap_q[TSG_QPS * j + TSG_Q_EPS]) *
                                                cos(e->snap_q[TSG_QPS * j + TSG_Q_BETA]));
    e->snap_touching = w->ev.radius > 0 &&
                       tsg_contact_check(w->m, e->snap_q, w->ev.radius, &cr) == TSG_OK &&
                       cr.touching;
    e->snap_valid = e->snap_min_z >= -w->o->active_tol * w->lmax && !e->snap_touching;
}

/* At the fold e just located, with its critical direction e->eigvec: the
   snap-through (snap_through) into e->snap_q with its validity, and what
   the path does after it -- with after_fold jump, goes on from the state
   it snaps to (put in w->ev.qnew, w->ev.lnew, w->tan.tau and stored as a
   point: EV_JUMPED) or ends (EV_NOSNAP: nothing to go on from); with
   after_fold follow, a new branch begins at the fold (EV_FOUND, the step's
   events go on).  -1 out of memory. */
int tsg_path_fold_snap(pw *w, tsg_path_result *r, tsg_event *e)
{
    const size_t nq = w->nq;
    size_t i;
    e->snap_q = malloc(nq * sizeof *e->snap_q);
    if (!e->snap_q)
        return -1;
    /* with tops held on the floor the snap would have to keep the
       floor as a constraint, which the descent does not: none */
    /* with sparse matrices (a large structure) no descent: docs/path.md */
    e->snap = (w->fl && w->fl->non) || w->sp.on
                  ? 0
                  : snap_through(w, e->q, e->load_factor, e->eigvec, e->snap_q, &e->snap_pi,
                                 &e->snap_class, &e->snap_turns, &e->snap_turn_pi);
    if (e->snap) {
        for (i = 0; i < nq; i++)
            e->snap_max_jump = fmax(e->snap_max_jump, fabs(e->snap_q[i] - e->q[i]));
        snap_validity(w, e);
    }
    if (w->po->after_fold == TSG_AFTER_FOLD_JUMP && !(e->snap && e->snap_valid))
        /* nothing to go on from: no stable state, or one that is
           not physically valid */
        return EV_NOSNAP;
    if (e->snap) {
        if (w->po->after_fold == TSG_AFTER_FOLD_JUMP) {
            /* continue from the stable state it snaps to (the
               gauge as the snap left it, chosen there) */
            memcpy(w->ev.qnew, e->snap_q, nq * sizeof *w->ev.qnew);
            w->ev.lnew = e->load_factor;
            r->branch++, r->branch_from = e->load_factor;
            if (tsg_path_gauge_check(w, w->ev.qnew, NULL) < 0 ||
                !tsg_path_push_point(r, w, w->ev.qnew, w->ev.lnew, 0, 0) ||
                !tsg_path_tangent(w, w->ev.qnew, w->ev.lnew, NULL, w->tan.tau))
                return -1;
            w->ev.cv_fresh = 0;
            return EV_JUMPED;
        }
    }
    r->branch++, r->branch_from = e->load_factor;
    return EV_FOUND;
}

/* At a bifurcation, the first point of the crossing branch: predicted along
   the null vector v from the bifurcation point (qb, lb), corrected, and
   oriented toward increasing load.  Into w->ev.qnew, w->ev.lnew, w->tan.tau; returns 1
   on success. */
int tsg_path_switch_branch(pw *w, const double *qb, double lb, const double *v)
{
    size_t i;
    double nrm, l1 = lb, *q1 = w->ev.qnew;
    for (i = 0; i < w->na; i++)
        w->tan.tau[i] = v[w->vars.act[i]];
    w->tan.tau[w->na] = 0;
    nrm = tsg_path_scaled_norm(w, w->tan.tau);
    for (i = 0; i <= w->na; i++)
        w->tan.tau[i] /= nrm;
    memcpy(q1, qb, w->nq * sizeof *q1);
    for (i = 0; i < w->na; i++)
        q1[w->vars.act[i]] += w->po->h_start * w->tan.tau[i];
    memcpy(w->corr.qs, q1, w->nq * sizeof *q1);
    if (tsg_path_correct(w, q1, &l1, w->tan.tau, w->corr.qs, lb) < 0 ||
        !tsg_path_tangent(w, q1, l1, w->tan.tau, w->tan.tau1))
        return 0;
    if (w->tan.tau1[w->na] < 0) /* go on toward increasing load */
        for (i = 0; i <= w->na; i++)
            w->tan.tau1[i] = -w->tan.tau1[i];
    memcpy(w->tan.tau, w->tan.tau1, (w->na + 1) * sizeof *w->tan.tau);
    w->ev.lnew = l1;
    return 1;
}

/* An earlier fold event at the fold e just located: the path has come
   round to a fold it passed before (a closed loop: a snap-through back onto
   a branch already followed), the same state up to a rigid motion (the
   gauge may have changed since).  Located to event_tol in the arclength, a
   fold's state is known to about its square root (the load factor is
   quadratic in the arclength there), in longest struts.  Returns 1 if so. */
int tsg_path_repeated_fold(pw *w, const tsg_path_result *r, const tsg_event *e)
{
    const double tol = sqrt(w->po->event_tol);
    size_t k;
    for (k = 0; k + 1 < r->ne; k++) {
        const tsg_event *f = &r->ev[k];
        if (f->kind == TSG_EVENT_FOLD &&
            fabs(f->load_factor - e->load_factor) <= tol * fmax(1.0, fabs(e->load_factor)) &&
            shape_distance(w, f->q, e->q) <= tol)
            return 1;
    }
    return 0;
}
