/* SPDX-License-Identifier: MIT */
/* The events of a load path: the event functions, their comparison at the
   two ends of a step, their location by regula falsi on the arclength, the
   details of each event, and step_events, which takes them in path order
   (src/analysis/path.c is the driver). */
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

/* Contact event functions (tsg_contact.h) at q into v: v[i n + j] for
   struts i < j, the distance of their axes minus two strut radii; then
   v[n n + l n + j] for tie l and a strut j it does not end on, the distance
   of the tie from the strut's axis minus one radius (other entries are left
   alone).  Segment distances are continuous in q, so a sign change brackets
   the touch. */
static void contact_all(pw *w, const double *q, double *v)
{
    const size_t n = w->n, nt = tsg_model_nties(w->m);
    double *E = w->ev.pe, *A = w->ev.pa;
    size_t i, j;
    tsg_model_points(w->m, q, E, A);
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++)
            v[i * n + j] =
                tsg_segment_distance(E + 3 * i, A + 3 * i, E + 3 * j, A + 3 * j, NULL, NULL) -
                2 * w->ev.radius;
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(w->m, i);
        const double *p = (t->end1 == TSG_TOP ? A : E) + 3 * t->strut1;
        const double *r = (t->end2 == TSG_TOP ? A : E) + 3 * t->strut2;
        for (j = 0; j < n; j++)
            if (j != t->strut1 && j != t->strut2)
                v[n * n + i * n + j] =
                    tsg_segment_distance(p, r, E + 3 * j, A + 3 * j, NULL, NULL) - w->ev.radius;
    }
}

/* The event function at q: a tie's extension, a top's height, the mean of
   the span eigenvalues from the which-th smallest on, or a contact distance
   minus its threshold. */
double tsg_path_event_value(pw *w, ef_kind kind, size_t which, size_t span, const double *q,
                            double lambda)
{
    if (kind == EF_STRUTS || kind == EF_TIE) {
        /* locating (beside a corrector, cheap): the third block of cv */
        double *v = w->ev.cv + 2 * (w->n * w->n + tsg_model_nties(w->m) * w->n);
        contact_all(w, q, v);
        return v[(kind == EF_TIE ? w->n * w->n : 0) + which];
    }
    if (kind == EF_DET)
        return tsg_path_jacobian_det_scaled(w, q, lambda);
    if (kind == EF_TURN) /* oriented along the bracket's near end, w->ev.tlo */
        return tsg_path_tangent(w, q, lambda, w->ev.tlo, w->tan.tturn) ? w->tan.tturn[w->na] : NAN;
    if (kind == EF_SLACK) {
        tsg_model_tie_lengths(w->m, q, w->ev.tl);
        return w->ev.tl[which] - tsg_model_tie(w->m, which)->free_length;
    }
    if (kind == EF_GROUND)
        return tsg_model_length(w->m, which) * cos(q[TSG_QPS * which + TSG_Q_EPS]) *
               cos(q[TSG_QPS * which + TSG_Q_BETA]);
    if (kind == EF_CHART) /* a held strut turning to lie along x */
        return cos(q[TSG_QPS * which + TSG_Q_BETA]);
    if (kind == EF_LIFT) {
        /* the floor's push on a held top, times the longest strut: work */
        tsg_path_evaluate(w, q, lambda, 0);
        return tsg_path_floor_push(w, q) == TSG_OK ? w->fl->up[which] * w->lmax : NAN;
    }
    {
        /* several eigenvalues crossing together (a symmetric pair): their
           mean, smooth through the crossing where the smallest of them is
           not, and insensitive to first order to the corrector's errors
           that break the symmetry (they split the pair, +d and -d) */
        size_t index, k;
        int ds;
        double sum = 0;
        if (!tsg_path_spectrum(w, q, lambda, &index, &ds) || which + span > w->na)
            return NAN;
        if (w->sp.on) {
            /* sparse: eigenvalue `which` is negative where more than
               `which` pivots are (the inertia), and its size is that of
               the eigenvalue nearest zero, which it is next to the
               crossing; one eigenvalue at a time (span 1: cluster()) */
            double rho = fabs(tsg_path_sparse_eig(w, NULL, NULL, NULL));
            return index > which ? -rho : rho;
        }
        for (k = 0; k < span; k++)
            sum += w->spec.eval[which + k];
        return sum / (double)span;
    }
}

/* Compares event function (kind, which) at the points (q0, l0) and (q1, l1),
   an arclength h apart: a bound reached (the function from positive to zero
   or below) or, for an eigenvalue or the tangent's load component, a sign
   change either way.  If so fills
   *pk, with its arclength by linear interpolation, and counts it in *nc. */
static void consider_values(event_pick *pk, size_t *nc, ef_kind kind, size_t which, double a,
                            double b, double h)
{
    if (!isfinite(a) || !isfinite(b))
        return;
    if (kind == EF_EIG || kind == EF_TURN || kind == EF_DET || kind == EF_CHART
            ? (a > 0) == (b > 0)
            : !(a > 0 && b <= 0))
        return;
    memset(pk, 0, sizeof *pk);
    pk->s = h * a / (a - b), pk->kind = kind, pk->which = which, pk->fa = a, pk->fb = b;
    pk->span = 1;
    (*nc)++;
}

static void consider(pw *w, event_pick *pk, size_t *nc, ef_kind kind, size_t which, size_t span,
                     const double *q0, double l0, const double *q1, double l1, double h)
{
    size_t before = *nc;
    consider_values(pk, nc, kind, which, tsg_path_event_value(w, kind, which, span, q0, l0),
                    tsg_path_event_value(w, kind, which, span, q1, l1), h);
    if (*nc > before)
        pk->span = span;
}

/* Whether eigenvalues which..which+span-1 of the last tsg_path_spectrum() are equal
   to eig_tol of the largest: the multiple eigenvalue of a symmetry.  Not
   the zero test: a state known to the corrector's tolerance gives a
   Hessian known to some relative accuracy, and its eigenvalues each to that
   accuracy times the largest (Weyl); a pair split by that much (1e-9 of the
   largest on Example 1's path) is still the symmetry's. */
static int cluster(const pw *w, size_t which, size_t span)
{
    double big = 0;
    size_t i;
    if (w->sp.on)
        /* no pairs: the Hessian with the gauge held splits a symmetry's
           pair (docs/path.md, "Large structures"), so each crossing is
           located by itself */
        return 0;
    for (i = 0; i < w->na; i++)
        big = fmax(big, fabs(w->spec.eval[i]));
    return w->spec.eval[which + span - 1] - w->spec.eval[which] <= w->o->eig_tol * big;
}

double tsg_path_bracket_trial(const path_bracket *b, int off_branch, double s_off)
{
    double s = (b->s0 * b->f1 - b->s1 * b->f0) / (b->f1 - b->f0);
    if (!(s > b->s0 && s < b->s1) || off_branch)
        s = off_branch ? b->s0 + 0.5 * (s_off - b->s0) : 0.5 * (b->s0 + b->s1);
    return s;
}

int tsg_path_bracket_take(path_bracket *b, double s, double f, double lam)
{
    if ((f > 0) == (b->f0 > 0)) {
        b->s0 = s, b->f0 = f, b->lam0 = lam;
        if (b->side == -1)
            b->f1 *= 0.5;
        b->side = -1;
        return 1;
    }
    b->s1 = s, b->f1 = f, b->lam1 = lam;
    if (b->side == 1)
        b->f0 *= 0.5;
    b->side = 1;
    return 0;
}

int tsg_path_bracket_located(const path_bracket *b, double lam, double f, double tol)
{
    return (fabs(b->lam1 - b->lam0) <= tol * fmax(1.0, fabs(lam)) &&
            b->s1 - b->s0 <= tol * fmax(1.0, b->s1)) ||
           f == 0;
}

/* Locates the zero of an event function between the path point (q0, l0),
   with tangent tau0, and the point an arclength h1 further, where the
   function has the values f0 and f1 of opposite signs: regula falsi
   (Illinois) on the arclength, each trial corrected onto the path.  The
   state at the event goes to qout, its load factor to *lout.  Returns 1 if
   located to event_tol. */
static int locate(pw *w, ef_kind kind, size_t which, size_t span, const double *q0, double l0,
                  const double *tau0, double h1, double f0, double f1, double *qout, double *lout,
                  double *sout)
{
    /* the bracket's near end (s0) is kept as a state on the path with its own
       tangent: each trial is predicted from there, so the correction is small
       and stays on the branch even next to a bifurcation */
    path_bracket b = { 0, h1, f0, f1, l0, l0 + h1 * tau0[w->na], 0 };
    double *qlo = w->ev.qlo, *tlo = w->ev.tlo, s_off = 0;
    int it, off_branch = 0;
    size_t i;
    memcpy(qlo, q0, w->nq * sizeof *q0);
    memcpy(tlo, tau0, (w->na + 1) * sizeof *tau0);
    memcpy(qout, q0, w->nq * sizeof *q0);
    *lout = l0;
    *sout = 0;
    for (it = 0; it < LOCATE_MAX_ITER; it++) {
        double s = tsg_path_bracket_trial(&b, off_branch, s_off), lam, f, lpred;
        off_branch = 0;
        memcpy(w->corr.qs, qlo, w->nq * sizeof *qlo);
        for (i = 0; i < w->na; i++)
            w->corr.qs[w->vars.act[i]] += (s - b.s0) * tlo[i];
        lam = b.lam0 + (s - b.s0) * tlo[w->na];
        memcpy(w->corr.qt, w->corr.qs, w->nq * sizeof *w->corr.qt);
        /* near a bifurcation the bordered matrix is nearly singular and
           Newton converges linearly: allow it more iterations here */
        lpred = lam;
        if (tsg_path_correct_n(w, w->corr.qt, &lam, tlo, w->corr.qs, lam,
                               LOCATE_CORRECTOR_FACTOR * w->po->max_corrector) < 0)
            return 0;
        {
            /* a correction longer than the prediction's step went to
               another branch (where branches meet, the arclength plane cuts
               several): a trial nearer the bracket's near end instead */
            double dc = (lam - lpred) * (lam - lpred);
            for (i = 0; i < w->na; i++)
                dc += (w->corr.qt[w->vars.act[i]] - w->corr.qs[w->vars.act[i]]) *
                      (w->corr.qt[w->vars.act[i]] - w->corr.qs[w->vars.act[i]]) /
                      (w->vars.sc[i] * w->vars.sc[i]);
            if (sqrt(dc) > s - b.s0) {
                off_branch = 1, s_off = s;
                continue;
            }
        }
        f = tsg_path_event_value(w, kind, which, span, w->corr.qt, lam);
        if (!isfinite(f))
            return 0;
        if (kind == EF_EIG && span > 1 && !cluster(w, which, span)) {
            /* the eigenvalues that cross together split: the corrector
               left the branch for the one crossing it (next to a
               bifurcation both meet the arclength plane); a trial nearer
               the bracket's near end, where the branches lie further apart
               than the prediction's error */
            off_branch = 1, s_off = s;
            continue;
        }
        memcpy(qout, w->corr.qt, w->nq * sizeof *w->corr.qt);
        *lout = lam;
        *sout = s;
        if (tsg_path_bracket_take(&b, s, f, lam)) {
            memcpy(qlo, w->corr.qt, w->nq * sizeof *qlo);
            if (!tsg_path_tangent(w, qlo, b.lam0, tlo, w->ev.tau1s))
                return 0;
            memcpy(tlo, w->ev.tau1s, (w->na + 1) * sizeof *tlo);
        }
        if (tsg_path_bracket_located(&b, lam, f, w->po->event_tol))
            return 1;
    }
    return 0;
}

/* Fills the eigen-event details at the located state: the eigenvector of
   eigenvalue k (tsg_path_spectrum()), unit in the metric of the motions; |H v| / |H|
   and the load alignment |dg/dlambda . v| / |dg/dlambda| in that metric too
   (free of the unit of length). */
static void eigen_details(pw *w, tsg_event *e, size_t k, const tsg_path_point *before,
                          const tsg_path_point *after)
{
    const size_t nf = w->nf, na = w->na;
    size_t index, i, j;
    int ds;
    double hv = 0, hn = 0, gl = 0, gv = 0;
    e->eigvec = calloc(w->nq, sizeof *e->eigvec);
    if (!e->eigvec || !tsg_path_spectrum(w, e->q, e->load_factor, &index, &ds))
        return;
    e->det_sign_before = before->det_sign;
    e->det_sign_after = after->det_sign;
    e->index_before = before->index;
    e->index_after = after->index;
    if (w->sp.on) {
        /* the eigenvalue nearest zero of S H_aa S (inverse iteration) and
           its vector, unit in the scaled coordinates */
        e->value = tsg_path_sparse_eig(w, e->eigvec, &e->hv_residual, &e->load_alignment);
        return;
    }
    e->value = w->spec.eval[k];
    for (i = 0; i < nf; i++)
        e->eigvec[w->vars.fr[i]] = w->spec.vec[i * na + k];
    /* in the metric's coordinates: u = Z y (w->spec.Mz), Hs u, |Hs|_F, and
       dg/dlambda there, L^-1 g1 */
    for (i = 0; i < nf; i++) {
        double sum = 0, gi = 0;
        for (j = 0; j < nf; j++) {
            double h = w->spec.Hs[i * nf + j];
            sum += h * w->spec.Mz[j * na + k];
            hn += h * h;
            gi += w->spec.Li[i * nf + j] * w->corr.g1[w->vars.fr[j]];
        }
        hv += sum * sum;
        gl += gi * gi;
        gv += gi * w->spec.Mz[i * na + k];
    }
    e->hv_residual = sqrt(hv) / sqrt(hn);
    e->load_alignment = gl > 0 ? fabs(gv) / sqrt(gl) : 0;
    e->det_sign_before = before->det_sign;
    e->det_sign_after = after->det_sign;
    e->index_before = before->index;
    e->index_after = after->index;
}

/* A fold or bifurcation of a path with follower loads, at the located
   state e->q: the null vector v of the Jacobian, unit -- at a fold the
   tangent's state part (J v = 0 where the tangent's load component is
   zero), at a bifurcation the right singular vector of the least singular
   value -- with |J v| / |J| on the moved coordinates and the signs of det of
   the tangent stiffness on either side.  There is no index (no potential),
   no load alignment (the left null vector of a non-symmetric J is not v)
   and no snap-through: the state a structure snaps to under a
   non-conservative load is a question of its dynamics.  Returns 0 if out of
   memory. */
static int follower_critical(pw *w, tsg_event *e, ef_kind kind, const tsg_path_point *before,
                             const tsg_path_point *after)
{
    const size_t na = w->na;
    size_t i, j;
    double nv = 0, hv = 0, hn = 0;
    e->eigvec = calloc(w->nq, sizeof *e->eigvec);
    if (!e->eigvec)
        return 0;
    e->det_sign_before = before->det_sign;
    e->det_sign_after = after->det_sign;
    e->load_alignment = NAN;
    e->hv_residual = NAN;
    if (kind == EF_TURN) {
        if (!tsg_path_tangent(w, e->q, e->load_factor, w->ev.tlo, w->tan.tturn))
            return 1;
        for (i = 0; i < na; i++)
            nv += w->tan.tturn[i] * w->tan.tturn[i];
        nv = sqrt(nv);
        if (!(nv > 0))
            return 1;
        for (i = 0; i < na; i++)
            e->eigvec[w->vars.act[i]] = w->tan.tturn[i] / nv;
    } else {
        /* SVD of the na x na Jacobian: A = U S V^T, V's last column */
        if (na == 0 || tsg_path_evaluate(w, e->q, e->load_factor, 1) != TSG_OK)
            return 1;
        for (i = 0; i < na; i++)
            for (j = 0; j < na; j++)
                w->spec.Ha[i * na + j] = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
        if (tsg_svd(w->spec.Ha, na, na, w->spec.evec, w->spec.eval, w->corr.dy) != 0)
            return 1;
        for (i = 0; i < na; i++)
            e->eigvec[w->vars.act[i]] = w->spec.evec[i * na + na - 1];
    }
    /* |J v| / |J| with J evaluated again at e->q */
    if (tsg_path_evaluate(w, e->q, e->load_factor, 1) != TSG_OK)
        return 1;
    for (i = 0; i < na; i++) {
        double sum = 0;
        for (j = 0; j < na; j++) {
            double h = w->corr.H[w->vars.act[i] * w->nq + w->vars.act[j]];
            sum += h * e->eigvec[w->vars.act[j]];
            hn += h * h;
        }
        hv += sum * sum;
    }
    e->hv_residual = sqrt(hv / hn);
    return 1;
}

/* Builds event e at the located state: which struts or ties, the value of
   its function (span: of an eigenvalue event, how many eigenvalues cross
   together), Pi, the stability there, and for an eigenvalue (or a
   conservative fold found by the load factor turning back: the eigenvalue
   nearest zero) the details. */
static void fill_event(pw *w, tsg_path_result *r, tsg_event *e, ef_kind kind, size_t which,
                       size_t span)
{
    double ev_pi;
    e->point = r->np - 2;
    e->which = which;
    if (kind == EF_STRUTS || kind == EF_TIE) {
        e->which = which / w->n;
        e->other = which % w->n;
        e->threshold = kind == EF_STRUTS ? 2 * w->ev.radius : w->ev.radius;
    }
    if (kind == EF_EIG) {
        eigen_details(w, e, which, &r->pts[r->np - 2], &r->pts[r->np - 1]);
        if (span > 1)
            e->value = tsg_path_event_value(w, kind, which, span, e->q, e->load_factor);
    } else if (kind == EF_TURN && !w->load.follower) {
        size_t index, k, best = 0;
        int ds;
        if (w->sp.on)
            eigen_details(w, e, 0, &r->pts[r->np - 2], &r->pts[r->np - 1]);
        else if (tsg_path_spectrum(w, e->q, e->load_factor, &index, &ds)) {
            for (k = 1; k < w->na; k++)
                if (fabs(w->spec.eval[k]) < fabs(w->spec.eval[best]))
                    best = k;
            eigen_details(w, e, best, &r->pts[r->np - 2], &r->pts[r->np - 1]);
        }
    } else {
        e->value = tsg_path_event_value(w, kind, which, 1, e->q, e->load_factor);
    }
    tsg_path_state_stability(w, e->q, e->load_factor, &e->state_class, &e->state_index);
    tsg_path_evaluate(w, e->q, e->load_factor, 0);
    if (w->load.follower)
        ev_pi = NAN; /* no potential */
    else
        tsg_energy(w->m, w->load.lv, e->q, &ev_pi, NULL, NULL);
    e->pi = ev_pi;
}

/* The kind of event of an event function; an eigenvalue's is a fold if the
   load factor turned back in its step. */
static tsg_event_kind event_kind(ef_kind kind, int turned)
{
    switch (kind) {
    case EF_SLACK: return TSG_EVENT_SLACK;
    case EF_GROUND: return TSG_EVENT_GROUND;
    case EF_STRUTS: return TSG_EVENT_STRUT_CONTACT;
    case EF_TIE: return TSG_EVENT_TIE_CONTACT;
    case EF_TURN: return TSG_EVENT_FOLD;
    case EF_DET: return TSG_EVENT_BIFURCATION;
    case EF_LIFT: return TSG_EVENT_LIFTOFF;
    case EF_CHART: return TSG_EVENT_NO_CONVERGENCE;
    case EF_EIG: break;
    }
    return turned ? TSG_EVENT_FOLD : TSG_EVENT_BIFURCATION;
}

static int by_located_arclength(const void *x, const void *y)
{
    const event_pick *a = x, *b = y;
    if (a->sl != b->sl)
        return (a->sl > b->sl) - (a->sl < b->sl);
    if (a->kind != b->kind)
        return (a->kind > b->kind) - (a->kind < b->kind);
    return (a->which > b->which) - (a->which < b->which);
}

/* The event functions that reach their bound between the accepted path
   point (q, lambda), tangent w->tan.tau, and the new point (q1, l1) an
   arclength hs further, tangent w->tan.tau1 (turned: the load factor turned
   back in the step), as candidates in w->ev.cand; the contact functions at
   q1 kept for the next step.  Returns how many; *eig 1 if the last is an
   eigenvalue crossing zero (or, with follower loads, the tangent stiffness
   singular). */
static size_t step_candidates(pw *w, const tsg_path_point *prev, const double *q, double lambda,
                              const double *q1, double l1, double hs, int turned, int *eig)
{
    const tsg_model *m = w->m;
    const size_t n = w->n, nt = tsg_model_nties(m);
    event_pick *c = w->ev.cand;
    size_t nc = 0, i, j, index1;
    int ds1;
    {
        /* the tie lengths once at each end (tsg_path_event_value's per
           tie, all at once) */
        double *ta = w->ev.tl, *tb = w->ev.tl + nt + 1;
        tsg_model_tie_lengths(m, q, ta);
        tsg_model_tie_lengths(m, q1, tb);
        for (i = 0; i < nt; i++) {
            const double w0 = tsg_model_tie(m, i)->free_length;
            consider_values(&c[nc], &nc, EF_SLACK, i, ta[i] - w0, tb[i] - w0, hs);
        }
    }
    for (i = 0; i < n; i++)
        if (w->fl && w->fl->on[i]) {
            /* on the floor: the push reaching zero, or the strut turning
               to lie along x (cos beta = 0), where its push does no work
               on any of the joint's angles and cannot be told (the push
               passes through infinity there, which is no lift-off) */
            const size_t before = nc;
            consider(w, &c[nc], &nc, EF_CHART, i, 1, q, lambda, q1, l1, hs);
            if (nc == before)
                consider(w, &c[nc], &nc, EF_LIFT, i, 1, q, lambda, q1, l1, hs);
        } else
            consider(w, &c[nc], &nc, EF_GROUND, i, 1, q, lambda, q1, l1, hs);
    if (w->ev.radius > 0) {
        /* every contact function at both points, the geometry once each;
           those at q are the last step's at its new point, unless the path
           jumped since */
        double *va = w->ev.cv, *vb = w->ev.cv + n * n + nt * n;
        if (!w->ev.cv_fresh)
            contact_all(w, q, va);
        contact_all(w, q1, vb);
        for (i = 0; i < n; i++)
            for (j = i + 1; j < n; j++)
                consider_values(&c[nc], &nc, EF_STRUTS, i * n + j, va[i * n + j], vb[i * n + j],
                                hs);
        for (i = 0; i < nt; i++)
            for (j = 0; j < n; j++)
                if (j != tsg_model_tie(m, i)->strut1 && j != tsg_model_tie(m, i)->strut2)
                    consider_values(&c[nc], &nc, EF_TIE, i * n + j, va[n * n + i * n + j],
                                    vb[n * n + i * n + j], hs);
    }
    if (tsg_path_spectrum(w, q1, l1, &index1, &ds1) && index1 != prev->index) {
        /* the eigenvalues that cross: numbers prev->index.. going negative,
           or numbers index1.. coming back positive; several together (a
           symmetric pair) by their mean when they are equal at both ends
           to eig_tol, one by one otherwise */
        size_t lo = index1 > prev->index ? prev->index : index1;
        size_t span = index1 > prev->index ? index1 - prev->index : prev->index - index1;
        if (!(span > 1 && cluster(w, lo, span) && tsg_path_spectrum(w, q, lambda, &i, &ds1) &&
              cluster(w, lo, span)))
            span = 1;
        consider(w, &c[nc], &nc, EF_EIG, lo, span, q, lambda, q1, l1, hs);
        *eig = nc > 0 && c[nc - 1].kind == EF_EIG;
    }
    if (w->load.follower) {
        /* a limit point: the load factor turns back; or, with the load going
           on, the tangent stiffness singular: a bifurcation */
        if (turned)
            consider_values(&c[nc], &nc, EF_TURN, 0, w->tan.tau[w->na], w->tan.tau1[w->na], hs);
        else
            consider(w, &c[nc], &nc, EF_DET, 0, 1, q, lambda, q1, l1, hs);
        *eig = nc > 0 && c[nc - 1].kind == EF_DET;
    } else if (turned && !*eig) {
        /* the load factor turns back with no eigenvalue changing sign (one
           that touches zero and comes back): a fold all the same, the limit
           point test of AUTO and MATCONT */
        consider_values(&c[nc], &nc, EF_TURN, 0, w->tan.tau[w->na], w->tan.tau1[w->na], hs);
    }
    /* the path goes on from q1 unless an event below makes it jump */
    if (w->ev.radius > 0)
        memcpy(w->ev.cv, w->ev.cv + n * n + nt * n, (n * n + nt * n) * sizeof *w->ev.cv);
    w->ev.cv_fresh = w->ev.radius > 0;
    return nc;
}

/* Every one of the nc candidates located from the step's start (the step
   as in step_candidates; crossing: a fold or an eigenvalue crossing in
   it), its state in *bufp (nc nq, the caller frees it), then the
   candidates sorted in path order.  Returns EV_FOUND, EV_RETRY (the step
   to be taken again, half as long; nothing allocated) or -1 (out of
   memory). */
static int step_locate(pw *w, const tsg_path_result *r, const double *q, double lambda,
                       const double *q1, double l1, double hs, size_t nc, int crossing,
                       double **bufp)
{
    const size_t nq = w->nq;
    event_pick *c = w->ev.cand;
    size_t k;
    double *buf = malloc(nc * nq * sizeof *buf);
    if (!buf)
        return -1;
    for (k = 0; k < nc; k++) {
        c[k].q = buf + k * nq;
        if (c[k].kind == EF_EIG && w->ev.start_turns && r->np == 1) {
            /* the first step from a start that turns freely at zero load:
               the eigenvalue that changes sign is the turn's, zero at the
               start by that freedom -- the start is where the loaded branch
               crosses the family of turned unloaded states */
            memcpy(c[k].q, q, nq * sizeof *q);
            c[k].ok = 1, c[k].ll = lambda, c[k].sl = 0;
            continue;
        }
        c[k].ok = locate(w, c[k].kind, c[k].which, c[k].span, q, lambda, w->tan.tau, hs, c[k].fa,
                         c[k].fb, c[k].q, &c[k].ll, &c[k].sl);
        if (!c[k].ok) {
            if (crossing && hs > 2 * w->po->h_min && w->ev.retries < LOCATE_RETRIES) {
                /* not located in a step with a fold or a crossing in it,
                   where the trials' correctors can land on another branch:
                   the step is taken again, half as long (not for a kink of
                   the equations, a cable at its free length, which smaller
                   steps make harder for the corrector) */
                free(buf);
                w->ev.cv_fresh = 0;
                w->ev.retries++;
                return EV_RETRY;
            }
            /* reported at the point after it */
            memcpy(c[k].q, q1, nq * sizeof *q1);
            c[k].ll = l1, c[k].sl = hs;
        }
    }
    qsort(c, nc, sizeof *c, by_located_arclength);
    *bufp = buf;
    return EV_FOUND;
}

/* The located candidates stored as events in path order, from the step's
   start at arclength s0, until one ends the list (the floor, a lift-off,
   a fold passed before, a fold or bifurcation the path jumps from, a
   stop).  *kend the candidate that ended it (nc if none).  Returns the
   outcome, as step_events'. */
static int step_record(pw *w, tsg_path_result *r, size_t nc, int turned, double s0, size_t *kend)
{
    event_pick *c = w->ev.cand;
    size_t k;
    int out = EV_FOUND;
    for (k = 0; k < nc && out == EV_FOUND; k++) {
        tsg_event *e = tsg_path_push_event(r, w, event_kind(c[k].kind, turned), c[k].q, c[k].ll);
        if (!e) {
            out = -1;
            break;
        }
        e->located = c[k].ok;
        e->arclength = s0 + c[k].sl;
        fill_event(w, r, e, c[k].kind, c[k].which, c[k].span);
        memcpy(w->ev.tlo, w->tan.tau, (w->na + 1) * sizeof *w->ev.tlo);
        if (w->load.follower && (c[k].kind == EF_TURN || c[k].kind == EF_DET) &&
            !follower_critical(w, e, c[k].kind, &r->pts[r->np - 2], &r->pts[r->np - 1])) {
            out = -1;
            break;
        }
        if (c[k].kind == EF_GROUND && w->fl) {
            /* solver.ground: the floor holds the top from here
               (path_events: tsg_path_floor_switch) */
            out = EV_FLOOR;
            break;
        }
        if (c[k].kind == EF_LIFT) {
            out = EV_LIFT; /* the top leaves the floor (tsg_path_floor_switch) */
            break;
        }
        if (c[k].kind == EF_CHART) {
            out = EV_CHART;
            break;
        }
        if (e->kind == TSG_EVENT_FOLD && tsg_path_repeated_fold(w, r, e)) {
            out = EV_LOOP;
            break;
        }
        if (c[k].kind == EF_TURN && w->load.follower) {
            if (w->po->after_fold == TSG_AFTER_FOLD_JUMP) {
                out = EV_STOP; /* no potential: nothing to snap to */
                break;
            }
            r->branch++, r->branch_from = e->load_factor;
            continue;
        }
        if (e->kind == TSG_EVENT_FOLD && e->eigvec) {
            out = tsg_path_fold_snap(w, r, e);
            if (out != EV_FOUND)
                break;
        }
        if (e->kind == TSG_EVENT_BIFURCATION && w->po->branch_new && e->eigvec &&
            tsg_path_switch_branch(w, e->q, e->load_factor, e->eigvec)) {
            r->branch++, r->branch_from = e->load_factor;
            if (!tsg_path_push_point(r, w, w->ev.qnew, w->ev.lnew, 0, w->po->h_start))
                out = -1;
            else
                out = EV_JUMPED;
            w->ev.cv_fresh = 0;
            break;
        }
    }
    *kend = k;
    return out;
}

/* After candidate k ended the list with outcome out: the candidates after
   it located at its state (a symmetric structure meets several bounds
   there at once: the flat state of a mirror-symmetric prism is a fold and
   the tops' floor together) are reported with it: within the square root
   of event_tol of it in every scaled coordinate (as
   tsg_path_repeated_fold() compares folds; the arclength, measured through
   each location's own sequence of trials, agrees only to the steps'
   curvature).  Returns out, or -1 out of memory. */
static int step_coincident(pw *w, tsg_path_result *r, size_t k, size_t nc, int turned, double s0,
                           int out)
{
    const event_pick *c = w->ev.cand;
    const tsg_event *f = &r->ev[r->ne - 1];
    const size_t after = f->point, branch = f->branch;
    const double from = f->branch_from, near = sqrt(w->po->event_tol);
    const double *qf = c[k].q;
    size_t j;
    for (j = k + 1; j < nc; j++) {
        tsg_event *e;
        double d = 0;
        size_t i2;
        if (c[j].kind == EF_EIG || c[j].kind == EF_TURN || c[j].kind == EF_DET || !c[j].ok)
            continue;
        for (i2 = 0; i2 < w->na; i2++)
            d = fmax(d, fabs(c[j].q[w->vars.act[i2]] - qf[w->vars.act[i2]]) / w->vars.sc[i2]);
        if (!(d <= near))
            continue;
        e = tsg_path_push_event(r, w, event_kind(c[j].kind, turned), c[j].q, c[j].ll);
        if (!e) {
            out = -1;
            break;
        }
        e->located = c[j].ok;
        e->arclength = s0 + c[j].sl;
        fill_event(w, r, e, c[j].kind, c[j].which, 1);
        e->point = after, e->branch = branch, e->branch_from = from;
    }
    return out;
}

/* The events between the accepted path point (q, lambda), tangent w->tan.tau,
   and the new point (q1, l1) an arclength hs further, tangent w->tan.tau1: every
   event function that reaches its bound (or eigenvalue that crosses zero,
   or load factor that turns back) is located (step_candidates,
   step_locate), and the events are stored in the order of their located
   arclength (step_record, step_coincident), after the new point is stored
   after the last path point.  A fold with a snap-through (after_fold jump)
   or a bifurcation with branch_new ends the list: the events after it in
   the step lie on the branch it leaves, and the path goes on from the new
   state, put in w->ev.qnew, w->ev.lnew, w->tan.tau (EV_JUMPED).  Returns EV_NONE
   (nothing stored), EV_FOUND, EV_JUMPED, EV_STOP (the path ends at a fold
   of a follower load), EV_LOOP (the path came back to a fold it passed
   before), or -1 (out of memory). */
int tsg_path_step_events(pw *w, tsg_path_result *r, const tsg_path_point *prev, const double *q,
                         double lambda, const double *q1, double l1, int it, double hs)
{
    size_t nc, k;
    int turned = (w->tan.tau[w->na] > 0) != (w->tan.tau1[w->na] > 0), eig = 0, out;
    double *buf = NULL, s0 = prev->arclength;
    nc = step_candidates(w, prev, q, lambda, q1, l1, hs, turned, &eig);
    if (nc == 0)
        return EV_NONE;
    out = step_locate(w, r, q, lambda, q1, l1, hs, nc, turned || eig, &buf);
    if (out != EV_FOUND)
        return out;
    /* the point after the events stays on the path */
    if (!tsg_path_push_point(r, w, q1, l1, it, hs)) {
        free(buf);
        return -1;
    }
    out = step_record(w, r, nc, turned, s0, &k);
    if (out > EV_FOUND && k < nc)
        out = step_coincident(w, r, k, nc, turned, s0, out);
    free(buf);
    return out;
}
