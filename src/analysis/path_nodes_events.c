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
#include "tsg_verify.h"

/* ------------------------------------------------------------- events */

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
   reached (from positive to zero or below: a slack tie) or, for an
   eigenvalue and the tangent's load component, a sign change either way;
   if so a candidate. */
static void np_consider(np_run *w, int kind, size_t which, size_t span, double a, double b,
                        double h)
{
    np_pick *pk;
    if (!isfinite(a) || !isfinite(b))
        return;
    if (kind == NE_SLACK ? !(a > 0 && b <= 0) : (a > 0) == (b > 0))
        return;
    pk = &w->cand[w->ncand];
    pk->q = w->candbuf + w->ncand * (w->nq + w->ne);
    pk->mu = pk->q + w->nq;
    w->ncand++;
    pk->kind = kind, pk->which = which, pk->span = span, pk->fa = a, pk->fb = b;
    pk->s = h * a / (a - b);
    pk->ok = 0;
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
    int eig = 0, rc = NPE_NONE;
    double *q1 = malloc((nq + ne + 1) * sizeof *q1), *mu1 = q1 ? q1 + nq : NULL;
    if (!q1)
        return NPE_OOM;
    memcpy(q1, w->q1, nq * sizeof *q1);
    memcpy(mu1, w->mu1, ne * sizeof *mu1);
    w->ncand = 0;
    for (i = 0; i < w->nt; i++)
        np_consider(w, NE_SLACK, i, 1,
                    np_event_value(w, NE_SLACK, i, 1, w->q, w->mu, w->lambda, NULL),
                    np_event_value(w, NE_SLACK, i, 1, q1, mu1, l1, NULL), hs);
    neig1 = tsg_npath_spectrum(w, q1, mu1, l1, &cls, &index1);
    if (neig1 && prev->det_sign != 0 && index1 != prev->index) {
        /* the eigenvalues that cross: numbers prev->index.. going negative,
           or numbers index1.. coming back positive, together by their mean */
        const size_t lo = index1 > prev->index ? prev->index : index1;
        const size_t span = index1 > prev->index ? index1 - prev->index : prev->index - index1;
        const size_t before = w->ncand;
        np_consider(w, NE_EIG, lo, span,
                    np_event_value(w, NE_EIG, lo, span, w->q, w->mu, w->lambda, NULL),
                    np_event_value(w, NE_EIG, lo, span, q1, mu1, l1, NULL), hs);
        eig = w->ncand > before;
    }
    if (turned && !eig)
        /* the load factor turns back with no eigenvalue changing sign: a
           fold all the same (the limit point test of AUTO and MATCONT) */
        np_consider(w, NE_TURN, 0, 1, w->tau[nq + ne], w->tau1[nq + ne], hs);
    for (i = 0; i < w->ncand; i++) {
        /* every location starts from the step's start; the trial is put
           back after each */
        w->cand[i].ok =
            np_locate(w, &w->cand[i], hs) && tsg_npath_verified(w, w->cand[i].q, w->cand[i].l, NULL);
        memcpy(w->q1, q1, nq * sizeof *q1);
        memcpy(w->mu1, mu1, ne * sizeof *mu1);
        if (!w->cand[i].ok && w->cand[i].kind != NE_SLACK && hs > 2 * w->po.h_min &&
            *retries < LOCATE_RETRIES) {
            /* a fold or crossing not located: the step again, shorter */
            (*retries)++;
            free(q1);
            return NPE_RETRY;
        }
    }
    *retries = 0;
    qsort(w->cand, w->ncand, sizeof *w->cand, by_arclength);
    for (i = 0; i < w->ncand && rc != NPE_FOLD_END; i++) {
        np_pick *pk = &w->cand[i];
        const int fold = pk->kind == NE_TURN || (pk->kind == NE_EIG && turned);
        const tsg_event_kind kind = pk->kind == NE_SLACK ? TSG_EVENT_SLACK
                                    : fold               ? TSG_EVENT_FOLD
                                                         : TSG_EVENT_BIFURCATION;
        tsg_event *e = tsg_npath_push_event(w, kind, pk->q, pk->mu, pk->l);
        if (!e) {
            free(q1);
            return NPE_OOM;
        }
        e->which = pk->kind == NE_SLACK ? pk->which : 0;
        e->value = pk->value;
        e->located = pk->ok;
        e->arclength = prev->arclength + pk->s;
        if (!pk->ok) { /* the state is the point after it */
            memcpy(e->q, q1, nq * sizeof *q1);
            e->load_factor = l1;
            e->value = pk->fb;
            e->arclength = prev->arclength + hs;
        }
        if (kind != TSG_EVENT_SLACK) {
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
            w->r->status = TSG_ENOCONV;
            snprintf(w->r->message, sizeof w->r->message,
                     "a fold at load factor %.10g: past it there is no nearby equilibrium; the "
                     "snap-through to a stable state is computed for thesis-format problems "
                     "only (it needs a minimiser, which does not take a structure of nodes "
                     "and members yet), so the path ends here (--after-fold follow follows the "
                     "branch past the fold)",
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
