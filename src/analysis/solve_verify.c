/* SPDX-License-Identifier: MIT */
/* The verification of every state tsg_solve stores (src/analysis/solve_impl.h),
   by src/physics/verify.c's code independent of the solvers: the core
   (coordinates, points, ties, bounds and a minimiser's constraints, Pi and
   the residual that decides whether the state converged), then the output
   items the options ask for (Pluecker coordinates, contact distances, the
   wrench balance, the stability class). */
#include <math.h>
#include <string.h>

#include "analysis/solve_impl.h"
#include "core/model_impl.h"
#include "core/status_impl.h"
#include "tsg_contact.h"
#include "tsg_energy.h"
#include "tsg_inverse.h"

/* The TSG_OUTPUT_* items a state gets: `last` for the last stored state. */
static unsigned wanted(const tsg_options *o, int last)
{
    unsigned want = o->output & TSG_OUTPUT_ALL;
    if (want & TSG_OUTPUT_EIGENVALUES)
        want |= TSG_OUTPUT_STABILITY;
    if (!last && !(want & TSG_OUTPUT_STEPS))
        want &= TSG_OUTPUT_STABILITY;
    return want & ~(unsigned)(TSG_OUTPUT_STEPS | TSG_OUTPUT_EVENTS | TSG_OUTPUT_COMPARISON);
}

/* The constraint forces of a constrained minimiser's state s, into *forces;
   NULL when there are none to count. */
static const tsg_constraint_forces *state_forces(const solve_ws *w, const tsg_step *s,
                                                 tsg_constraint_forces *forces)
{
    if (!w->minimiser || !s->constrained)
        return NULL;
    forces->tie_extra = w->mn.tie_extra;
    forces->top_up = w->mn.top_up;
    forces->base_force = w->mn.base_force;
    return forces;
}

/* Pluecker coordinates of every tie and the contact distances of s. */
static void extra_geometry(const tsg_model *m, const tsg_options *o, const solve_ws *w, tsg_step *s,
                           unsigned want)
{
    size_t i, c;
    if (want & TSG_OUTPUT_PLUCKER) {
        for (i = 0; i < tsg_model_nties(m); i++) {
            const tsg_tie *t = tsg_model_tie(m, i);
            const double *P1 = t->end1 == TSG_TOP ? s->A : s->E;
            const double *P2 = t->end2 == TSG_TOP ? s->A : s->E;
            if (tsg_plucker(P1 + 3 * t->strut1, P2 + 3 * t->strut2, s->plucker + 6 * i) != TSG_OK)
                for (c = 0; c < 6; c++)
                    s->plucker[6 * i + c] = NAN;
        }
        s->computed |= TSG_OUTPUT_PLUCKER;
    }
    if (want & TSG_OUTPUT_CONTACT) {
        tsg_contact_report cr;
        if (tsg_contact_check(m, w->q, o->contact_radius * tsg_model_longest(m), &cr) == TSG_OK) {
            s->strut_distance = cr.strut_distance;
            s->strut_pair[0] = cr.strut_a, s->strut_pair[1] = cr.strut_b;
            s->tie_distance = cr.tie_distance;
            s->tie_strut[0] = cr.tie, s->tie_strut[1] = cr.tie_strut;
            s->touching = cr.touching;
            s->computed |= TSG_OUTPUT_CONTACT;
        }
    }
}

/* The tie-line index of a thesis model's state (tsg_tie_line_index's
   sigma_min), beside its stability class; NaN where it refuses (no tie, a
   strut at the pole of its angles) and for a general model, whose
   coordinates it does not know. */
static void line_index(const tsg_model *m, const double *q, tsg_step *s)
{
    tsg_line_index_info info;
    s->line_index = NAN;
    if (!tsg_model_is_general(m) && tsg_model_nties(m) > 0 &&
        tsg_tie_line_index(m, q, NULL, NULL, &info, NULL, 0) == TSG_OK)
        s->line_index = info.sigma_min;
}

/* The stability class of s (and its eigenvalues when they are asked or the
   state is constrained): the sparse inertia for a large structure, the
   constrained Hessian's eigenvalues, the eigenvalues, or the inertia of the
   gauged Hessian. */
static tsg_status extra_stability(const tsg_model *m, const tsg_options *o, solve_ws *w,
                                  tsg_step *s, unsigned rigid, unsigned want)
{
    tsg_status st;
    size_t i;
    if (!(want & TSG_OUTPUT_STABILITY))
        return TSG_OK;
    if (w->stab.sh && !s->constrained && !((want & TSG_OUTPUT_EIGENVALUES) && w->stab.sws)) {
        /* a large structure: the class from the sparse inertia */
        st = tsg_sparse_stability(m, w->lv, w->q, rigid, o->eig_tol, w->stab.sh, w->stab.sf, w->T,
                                  w->stab.smask, &s->stab_class, &s->stab_index);
        if (st == TSG_OK)
            s->computed |= TSG_OUTPUT_STABILITY;
        return st;
    }
    if (!w->stab.sws)
        return TSG_OK;
    if (s->constrained)
        st = tsg_stability_constrained(
            m, w->lv, w->q, rigid, o->constraints, w->mn.mult, w->mn.rows,
            tsg_solve_forced_rows_first(m, o, w, o->kkt_tol * s->residual_scale), o->eig_tol,
            w->stab.sws, s->eig, &s->neig, &s->stab_class, &s->stab_index);
    else if (want & TSG_OUTPUT_EIGENVALUES)
        st = tsg_stability(m, w->lv, w->q, rigid, o->eig_tol, w->stab.sws, s->eig, &s->neig,
                           &s->stab_class, &s->stab_index);
    else
        st = tsg_stability_inertia(m, w->lv, w->q, rigid, o->eig_tol, w->stab.sws, &s->stab_class,
                                   &s->stab_index);
    if (st != TSG_OK)
        return st;
    s->computed |= TSG_OUTPUT_STABILITY;
    line_index(m, w->q, s);
    if (s->neig) {
        /* the zero of the class, for the reader of the eigenvalues */
        double escale = 0, big = 0;
        s->computed |= TSG_OUTPUT_EIGENVALUES;
        for (i = 0; i < s->neig; i++)
            big = fmax(big, fabs(s->eig[i]));
        if (tsg_stab_energy(m, w->lv, w->q, &escale) == TSG_OK)
            s->eig_zero = tsg_stab_zero(o->eig_tol, escale, big, s->neig);
    }
    return TSG_OK;
}

/* The items of `want` that the state s (already verified in its core by
   verify_state) does not hold yet. */
static tsg_status verify_extra(const tsg_model *m, const tsg_options *o, solve_ws *w, tsg_step *s,
                               unsigned rigid, unsigned want)
{
    tsg_constraint_forces forces;
    tsg_status st;
    want &= ~s->computed;
    extra_geometry(m, o, w, s, want);
    if (want & TSG_OUTPUT_NEWTON3) {
        st = tsg_newton3_constrained(m, w->lv, w->q, state_forces(w, s, &forces), &s->newton3_max,
                                     s->reaction_force, s->reaction_moment);
        if (st != TSG_OK)
            return st;
        s->computed |= TSG_OUTPUT_NEWTON3;
    }
    return extra_stability(m, o, w, s, rigid, want);
}

/* The state's coordinates, points (when it keeps them), ties and slack
   flags, and lowest top. */
static void core_geometry(const tsg_model *m, const tsg_options *o, const solve_ws *w, tsg_step *s)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const double act = o->active_tol * tsg_model_longest(m);
    size_t i, j;
    memcpy(s->q, w->q, TSG_QPS * n * sizeof *s->q);
    if (s->E) {
        memcpy(s->lv, w->lv, TSG_LV * n * sizeof *s->lv);
        tsg_model_points(m, w->q, s->E, s->A);
        tsg_model_node_positions(m, w->q, s->nodes);
    }
    tsg_model_tie_lengths(m, w->q, s->tie_length);
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        s->tie_tension[i] = tsg_tie_tension(t, s->tie_length[i]);
        s->slack[i] = s->tie_length[i] - t->free_length <= act;
        s->nslack += s->slack[i];
    }
    s->min_height = HUGE_VAL;
    for (j = 0; j < n; j++) /* A_z = Ls cos eps cos beta (eq. 3.7) */
        s->min_height =
            fmin(s->min_height, tsg_model_length(m, j) * cos(w->q[TSG_QPS * j + TSG_Q_EPS]) *
                                    cos(w->q[TSG_QPS * j + TSG_Q_BETA]));
}

/* How far the state lies outside its bounds (slots), and a minimiser's
   constraints: their violation, complementarity, multipliers and the
   forces they exert. */
static void core_constraints(const tsg_model *m, const tsg_options *o, const solve_ws *w,
                             tsg_step *s)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), nq = TSG_QPS * n;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    size_t i, j;
    for (i = 0; i < nq; i++)
        s->infeasibility = fmax(s->infeasibility, fmax(lo[i] - w->q[i], w->q[i] - hi[i]));
    if (w->minimiser) {
        const size_t nc = tsg_constraints_count(m, o->constraints);
        const size_t ntc = (o->constraints & TSG_CON_TENSION) ? nt : 0;
        for (i = 0; i < nc; i++) {
            s->infeasibility = fmax(s->infeasibility, -w->mn.g[i]);
            s->complementarity = fmax(s->complementarity, fabs(w->mn.mult[i] * w->mn.g[i]));
        }
        for (i = 0; i < nq; i++)
            s->complementarity =
                fmax(s->complementarity, fmax(fabs(w->mn.lower[i] * (w->q[i] - lo[i])),
                                              fabs(w->mn.upper[i] * (hi[i] - w->q[i]))));
        for (i = 0; i < ntc; i++)
            s->tie_multiplier[i] = w->mn.mult[i];
        for (j = 0; j < n; j++) {
            s->ground_multiplier[j] = w->mn.top_up[j];
            s->slot_force[2 * j] = w->mn.base_force[2 * j];
            s->slot_force[2 * j + 1] = w->mn.base_force[2 * j + 1];
        }
        s->nactive = w->mn.nactive;
        s->constrained = w->mn.nactive > 0;
        s->polished = w->mn.polished;
    }
    s->infeasibility = fmax(s->infeasibility, 0);
}

/* Pi and the independent residual over the free coordinates (with the
   constraint forces of a constrained state: the KKT stationarity), and
   whether the state counts as converged: the residual, complementarity and
   feasibility within their tolerances.  s->status is the step's status, or
   why the verification disagrees. */
static void core_residual(const tsg_model *m, const tsg_options *o, solve_ws *w, tsg_step *s,
                          unsigned rigid, tsg_status step_status)
{
    const double feas = o->kkt_tol * tsg_model_longest(m); /* allowed violation */
    tsg_constraint_forces forces;
    const tsg_constraint_forces *cp = state_forces(w, s, &forces);
    double scale, tol;
    size_t c;
    tsg_status st;
    s->strut_distance = s->tie_distance = NAN;
    s->pi = NAN;
    s->residual_max = s->residual_scale = s->newton3_max = s->eig_zero = NAN;
    st = tsg_energy_work(m, w->lv, w->q, w->ework, &s->pi, NULL, NULL);
    if (st == TSG_OK && w->f_valid && !cp)
        scale = w->f_scale; /* Newton's last tsg_residual, at this q */
    else if (st == TSG_OK)
        st = tsg_residual_constrained(m, w->lv, w->q, cp, w->f, &scale);
    w->f_valid = 0;
    if (st == TSG_OK) {
        s->residual_max = tsg_model_free_max(m, w->f);
        s->residual_scale = scale;
    }
    s->rigid_modes = 0;
    for (c = 0; c < 3; c++)
        s->rigid_modes += (rigid >> c) & 1u;
    if (step_status == TSG_OK && st != TSG_OK)
        step_status = st;
    tol = (!w->minimiser || s->polished) ? o->ftol : o->kkt_tol;
    s->status = step_status;
    s->converged = step_status == TSG_OK && isfinite(s->residual_max) &&
                   s->residual_max <= tol * s->residual_scale &&
                   s->complementarity <= o->kkt_tol * s->residual_scale && s->infeasibility <= feas;
    if (step_status == TSG_OK && !s->converged)
        s->status = s->infeasibility > feas ? TSG_EDOMAIN : TSG_ENOCONV;
}

/* The verification of the current state (w->q under w->lv), pushed as a
   new state of r: its core (core_geometry, core_constraints, core_residual:
   whether it converged), then the items of wanted(o, last), where a state
   that did not converge is always the last. */
static tsg_status verify_state(tsg_result *r, const tsg_options *o, solve_ws *w, double load_factor,
                               unsigned rigid, int iterations, tsg_status step_status, int last)
{
    const tsg_model *m = r->model;
    /* a state before the last keeps its bases, tops and loads only if every
       state is asked for (a large structure's path then needs the memory
       of one state's points, not of every state's); one that fails to
       converge is the last and gets them after all */
    const int thin = !last && !(o->output & TSG_OUTPUT_STEPS);
    tsg_step *s = thin ? tsg_result_push_thin(r) : tsg_result_push(r);
    unsigned want;
    tsg_status st;
    if (!s)
        return TSG_ENOMEM;
    s->load_factor = load_factor;
    s->iterations = iterations;
    core_geometry(m, o, w, s);
    core_constraints(m, o, w, s);
    core_residual(m, o, w, s, rigid, step_status);
    want = wanted(o, last || !s->converged);
    if (!s->E && (!s->converged || (want & TSG_OUTPUT_PLUCKER))) {
        /* the last state after all, or items that need the points */
        if (tsg_result_thicken_last(r) != TSG_OK)
            return TSG_ENOMEM;
        memcpy(s->lv, w->lv, TSG_LV * tsg_model_nstruts(m) * sizeof *s->lv);
        tsg_model_points(m, w->q, s->E, s->A);
        tsg_model_node_positions(m, w->q, s->nodes);
    }
    st = verify_extra(m, o, w, s, rigid, want);
    if (st != TSG_OK && s->status == TSG_OK) {
        /* the state could not be verified (a tie of zero length, a
           singular projection): it does not count as converged */
        s->status = st;
        s->converged = 0;
    }
    return TSG_OK;
}

tsg_status tsg_solve_store(tsg_result *r, const tsg_options *o, solve_ws *w, double load_factor,
                           unsigned rigid, int iterations, tsg_status step_status, int last)
{
    double t0 = tsg_seconds();
    tsg_status st = verify_state(r, o, w, load_factor, rigid, iterations, step_status, last);
    r->t_verify += tsg_seconds() - t0;
    if (st == TSG_OK && r->nsteps > 0)
        w->scale_hint = tsg_result_last(r)->residual_scale;
    return st;
}
