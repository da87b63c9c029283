/* SPDX-License-Identifier: MIT */
/* Equilibrium as constrained minimisation (src/analysis/solve.c with the NLopt and
   Ipopt backends): tension, ground and slot constraints, slack ties and
   their location along the load path, tension-only cables, the KKT
   cross-check, minima against Newton's saddles, and the four-strut prism
   of tests/slack_prism4*.json through its slack point with every minimiser.  Skipped, with a check
   that says so, when the backends are built out. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"
#include "tsg.h"

static const tsg_method minimisers[] = { TSG_METHOD_SLSQP, TSG_METHOD_MMA, TSG_METHOD_CCSAQ,
                                         TSG_METHOD_IPOPT };
#define NMIN (sizeof minimisers / sizeof minimisers[0])

static tsg_result *solve_with(tsg_problem *p, tsg_method method, const char *label)
{
    char what[256];
    tsg_problem_options(p)->method = method;
    snprintf(what, sizeof what, "%s with %s", label, tsg_method_name(method));
    return solve_checked(p, what);
}

static const tsg_step *last(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

/* KKT figures of every state, relative to the residual scale (the
   cross-check's own bound is kkt_tol = 1e-6; these are the observed ones). */
static void check_kkt(const tsg_result *r, const char *label)
{
    double stat = 0, comp = 0, infeas = 0;
    size_t i;
    for (i = 1; i < tsg_result_nsteps(r); i++) {
        const tsg_step *s = tsg_result_step(r, i);
        stat = fmax(stat, s->residual_max / s->residual_scale);
        comp = fmax(comp, s->complementarity / s->residual_scale);
        infeas = fmax(infeas, s->infeasibility);
    }
    test_le(stat, 1e-6, "%s: KKT stationarity (residual with constraint forces, relative)", label);
    test_le(comp, 1e-6, "%s: complementarity (relative)", label);
    test_le(infeas, 1e-6, "%s: largest constraint violation", label);
}

/* The prism pr with every base pinned under (fx, 0, 0) N on the top of
   strut 1, solved by Newton from q0 (NULL: the unloaded prism) in `steps`
   load steps; ext (nties) receives each tie's length minus its free length
   and qout (4n, may be NULL) the final state.  Returns 0 if Newton did not
   converge. */
static int pinned_prism_newton(const tsg_prism *pr, double fx, const double *q0, size_t steps,
                               double *ext, double *qout)
{
    tsg_model *m = NULL;
    tsg_problem *p;
    tsg_result *r = NULL;
    tsg_load l;
    size_t j;
    int ok = 0;
    if (tsg_model_from_prism(pr, &m) != TSG_OK)
        return 0;
    memset(&l, 0, sizeof l);
    l.strut = 0, l.at = pr->strut_length, l.force[0] = fx;
    tsg_model_add_load(m, &l);
    for (j = 0; j < pr->n; j++)
        tsg_model_fix(m, j, TSG_FIX_A | TSG_FIX_B);
    p = tsg_problem_alloc(m);
    tsg_problem_set_steps(p, steps);
    if (q0)
        tsg_problem_start_q(p, q0);
    if (tsg_solve(p, &r, NULL, 0) == TSG_OK) {
        const tsg_step *s = last(r);
        for (j = 0; j < tsg_model_nties(m); j++)
            ext[j] = s->tie_length[j] - tsg_model_tie(m, j)->free_length;
        if (qout)
            memcpy(qout, s->q, 4 * pr->n * sizeof *qout);
        ok = 1;
    }
    tsg_result_free(r);
    tsg_problem_free(p);
    return ok;
}

/* The pinned prism under a horizontal force 20 lambda N on top 1 (as
   problems/slack_lateral.json), Newton from q0 at load factor lambda; returns
   the least w - w0 over the ties and which tie. */
static double newton_extension(double lambda, const double *q0, double *qout, size_t *which)
{
    const tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    double ext[9], best = HUGE_VAL;
    size_t i;
    if (!pinned_prism_newton(&pr, 20 * lambda, q0, 1, ext, qout))
        return NAN;
    for (i = 0; i < 9; i++)
        if (ext[i] < best)
            best = ext[i], *which = i;
    return best;
}

static void slack_tests(void)
{
    tsg_problem *p = load("problems/slack_lateral.json");
    tsg_result *r;
    tsg_slack_event ev;
    size_t k;
    if (!p)
        return;
    for (k = 0; k < NMIN; k++) {
        char label[64];
        snprintf(label, sizeof label, "slack_lateral (%s)", tsg_method_name(minimisers[k]));
        r = solve_with(p, minimisers[k], "slack_lateral");
        if (!r)
            continue;
        check_kkt(r, label);
        test_int(tsg_result_slack_event(r, &ev), 1, "%s: a tie goes slack", label);
        {
            const tsg_step *s = last(r);
            const tsg_model *m = tsg_result_model(r);
            double neg = 0, wmin = HUGE_VAL;
            size_t i;
            for (i = 0; i < tsg_model_nties(m); i++) {
                neg = fmin(neg, s->tie_multiplier[i]);
                wmin = fmin(wmin, s->tie_length[i] - tsg_model_tie(m, i)->free_length);
            }
            test_le(-wmin, 1e-6, "%s: every tie at least its free length at full load", label);
            test_le(-neg, 0, "%s: multipliers of the tension constraints are >= 0", label);
            {
                double most = 0;
                size_t bad = 0;
                for (i = 0; i < tsg_model_nties(m); i++) {
                    most = fmax(most, s->tie_multiplier[i]);
                    bad += s->tie_multiplier[i] > 0 && !s->slack[i];
                }
                test_le(1e-3, most,
                        "%s: a slack tie would have to carry compression "
                        "(largest multiplier)",
                        label);
                test_int((long)bad, 0, "%s: only slack ties have multipliers", label);
            }
            test_int(s->stab_class, TSG_STAB_MINIMUM,
                     "%s: the constrained state is a minimum on its active set", label);
        }
        if (k == 0) {
            /* independent location: bisection along Newton's path, from the
               last state before the event (step ev.step - 1 of 20) */
            const tsg_step *before = tsg_result_step(r, ev.step - 1);
            double lo = before->load_factor, hi = tsg_result_step(r, ev.step)->load_factor;
            double q[12], qlo[12], qt[12];
            size_t which = 0, wlo = 0;
            memcpy(q, before->q, sizeof q);
            memcpy(qlo, q, sizeof q);
            newton_extension(lo, q, qt, &wlo);
            while (hi - lo > 1e-10) {
                double mid = 0.5 * (lo + hi), e = newton_extension(mid, qlo, qt, &which);
                if (e > 0) {
                    lo = mid, wlo = which;
                    memcpy(qlo, qt, sizeof qlo);
                } else {
                    hi = mid;
                }
            }
            test_abs(ev.load_factor, 0.5 * (lo + hi), 1e-6,
                     "slack_lateral: located load factor vs bisection along Newton's path");
            /* T2, T3 and L3 reach their free length at the same load factor
               (to 1e-9: the bisection shows all three within 1e-5 mm of it at
               1e-6 before), so the named tie must be one at its free length
               there: its extension at the bisected load factor */
            {
                double qq[12];
                size_t wq = 0;
                double ext;
                newton_extension(0.5 * (lo + hi), qlo, qq, &wq);
                {
                    tsg_model *mm = NULL;
                    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
                    double len[9];
                    tsg_model_from_prism(&pr, &mm);
                    tsg_model_tie_lengths(mm, qq, len);
                    ext = len[ev.tie] - tsg_model_tie(mm, ev.tie)->free_length;
                    tsg_model_free(mm);
                }
                test_abs(ext, 0, 1e-6,
                         "slack_lateral: the named tie (%s) is at its free length "
                         "at the bisected load factor (mm)",
                         tsg_model_tie(tsg_result_model(r), ev.tie)->name);
                (void)wlo;
            }
            test_int(ev.located, 1, "slack_lateral: the event was located");
        }
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

static void cable_tests(void)
{
    /* tension-only cables: Newton continues past slackening (the spring
       model's Newton stops at 0.75, see slack_lateral's comparison); a slack
       cable carries nothing, and minimisers without any constraint reach the
       same states */
    tsg_problem *p = load("problems/cable_slack.json");
    tsg_result *rn, *rs;
    if (!p)
        return;
    rn = solve_with(p, TSG_METHOD_NEWTON, "cable_slack");
    rs = solve_with(p, TSG_METHOD_IPOPT, "cable_slack");
    if (rn && rs) {
        const tsg_step *a = last(rn), *b = last(rs);
        const tsg_model *m = tsg_result_model(rn);
        double diff = 0, slack_tension = 0;
        size_t i, nslack = 0;
        for (i = 0; i < 12; i++)
            diff = fmax(diff, fabs(a->q[i] - b->q[i]));
        test_le(diff, 1e-6, "cable_slack: Newton and Ipopt reach the same state");
        for (i = 0; i < tsg_model_nties(m); i++)
            if (a->slack[i]) {
                nslack++;
                slack_tension = fmax(slack_tension, fabs(a->tie_tension[i]));
            }
        test_le(1, (double)nslack, "cable_slack: slack cables at full load are listed");
        test_abs(slack_tension, 0, 0, "cable_slack: a slack cable carries no tension");
        test_int((long)nslack, (long)a->nslack, "cable_slack: nslack counts them");
        test_le(a->residual_max / a->residual_scale, 1e-12,
                "cable_slack: Newton's residual at round-off with slack cables");
    }
    tsg_result_free(rn);
    tsg_result_free(rs);
    tsg_problem_free(p);
}

static void ground_tests(void)
{
    /* closed form: with Fz < 0 and the top held at z >= 0, the strut lies
       along the horizontal part of F = (0, -1, -1): s = (0, -1, 0), i.e.
       eps = pi/2, beta = 0; the floor pushes up with -Fz = 1 */
    tsg_problem *p = load("problems/ground_strut.json");
    size_t k;
    if (!p)
        return;
    for (k = 0; k < NMIN; k++) {
        tsg_result *r = solve_with(p, minimisers[k], "ground_strut");
        const char *name = tsg_method_name(minimisers[k]);
        const tsg_step *s;
        if (!r)
            continue;
        s = last(r);
        test_abs(s->q[TSG_Q_EPS], M_PI / 2, 1e-6, "ground_strut (%s): eps = pi/2", name);
        test_abs(s->q[TSG_Q_BETA], 0, 1e-6, "ground_strut (%s): beta = 0", name);
        test_abs(s->A[2], 0, 1e-6, "ground_strut (%s): the top on the floor", name);
        test_abs(s->ground_multiplier[0], 1, 1e-6, "ground_strut (%s): the floor's push = -Fz",
                 name);
        test_int(s->constrained, 1, "ground_strut (%s): the ground constraint is active", name);
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

/* ground_strut started on the pole of its joint angles: the strut along
   -x with its top on the floor (eps = -0.1626, beta = -pi/2 + 1.5e-13, a
   state explore's Ipopt starts reached).  The virtual work on eps and beta
   vanishes there (eps turns the joint's ring and moves nothing), but the
   joint carries the moment of the force's y component about its cross
   axis (0, -sin eps, cos eps), 1 / cos eps = 1.013 N m: a turn of the ring,
   which costs nothing, turns the strut, which falls to the floor's minimum
   along -y (Pi = -1 against 0).  A minimiser must not report it as
   converged: each either leaves it (and then converges to a minimum away
   from the pole) or says it stopped on the pole.  SLSQP, MMA and CCSAQ
   reported it converged before (and Ipopt's second-order test turned on
   the sign of numbers that mean nothing there). */
static void pole_tests(void)
{
    tsg_problem *p = load("problems/ground_strut.json");
    const double q0[4] = { 0, 0, -0.16262687418742444, -1.5707963267947422 };
    size_t k;
    if (!p)
        return;
    test_int(tsg_problem_start_q(p, q0), TSG_OK, "ground_strut: a start on the pole");
    for (k = 0; k < NMIN; k++) {
        tsg_result *r = NULL;
        const char *name = tsg_method_name(minimisers[k]);
        tsg_problem_options(p)->method = minimisers[k];
        tsg_solve(p, &r, NULL, 0);
        if (!r) {
            test_int(0, 1, "ground_strut from the pole (%s): a result", name);
            continue;
        }
        if (tsg_result_status(r) == TSG_OK) {
            const tsg_step *s = last(r);
            const double cb = cos(s->q[TSG_Q_BETA]);
            test_le(1e-8, fabs(cb),
                    "ground_strut from the pole (%s): converged away from the "
                    "pole (|cos beta|)",
                    name);
            test_int(s->stab_class, TSG_STAB_MINIMUM,
                     "ground_strut from the pole (%s): to a "
                     "minimum",
                     name);
        } else {
            test_int(strstr(tsg_result_message(r), "pole of its joint angles") != NULL, 1,
                     "ground_strut from the pole (%s): not converged, saying it is on the pole "
                     "(%s)",
                     name, tsg_result_message(r));
        }
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

static void slot_tests(void)
{
    tsg_problem *p = load("problems/slots.json");
    tsg_result *a, *b;
    if (!p)
        return;
    a = solve_with(p, TSG_METHOD_SLSQP, "slots");
    b = solve_with(p, TSG_METHOD_IPOPT, "slots");
    if (a && b) {
        const tsg_step *s = last(a), *t = last(b);
        const double *hi = tsg_model_upper(tsg_result_model(a));
        const double *lo = tsg_model_lower(tsg_result_model(a));
        double diff = 0, out = 0;
        size_t i, j, at_wall = 0;
        check_kkt(a, "slots (slsqp)");
        check_kkt(b, "slots (ipopt)");
        for (i = 0; i < 12; i++)
            diff = fmax(diff, fabs(s->q[i] - t->q[i]));
        test_le(diff, 1e-6, "slots: slsqp and ipopt reach the same state");
        for (j = 0; j < 3; j++) {
            for (i = 4 * j; i < 4 * j + 2; i++)
                at_wall += fabs(s->q[i] - hi[i]) < 1e-6 || fabs(s->q[i] - lo[i]) < 1e-6;
            /* the slot pushes the base back toward the centre: the slot force
               points inward, against the radius */
            out = fmax(out, s->slot_force[2 * j] * s->E[3 * j] +
                                s->slot_force[2 * j + 1] * s->E[3 * j + 1]);
        }
        test_le(3, (double)at_wall, "slots: the bases rest against their slots' walls");
        test_le(out, 0, "slots: every slot force points inward (force . E <= 0)");
        test_int(tsg_result_rigid_mask(a), 0, "slots: slots remove the rigid motions");
    }
    tsg_result_free(a);
    tsg_result_free(b);
    tsg_problem_free(p);
}

static void saddle_tests(void)
{
    /* Example 1: Newton reproduces the thesis' symmetric saddle (index 2) at
       10 N; a minimiser along the same path finds a minimum elsewhere, and
       the result says so (docs/model.md erratum 8) */
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r;
    tsg_newton_comparison c;
    if (!p)
        return;
    r = solve_with(p, TSG_METHOD_SLSQP, "example1");
    if (r) {
        test_int(last(r)->stab_class, TSG_STAB_MINIMUM, "example1 (slsqp): a minimum at 10 N");
        test_int(tsg_result_newton_comparison(r, &c), 1, "example1 (slsqp): compared with Newton");
        test_int(c.stab_class, TSG_STAB_SADDLE, "example1: Newton's state is a saddle");
        test_int((long)c.stab_index, 2, "example1: of index 2");
        test_le(1e-3, c.max_difference, "example1: the two equilibria differ (mm or rad)");
        test_le(last(r)->pi, tsg_result_step(r, tsg_result_nsteps(r) - 1)->pi,
                "example1: (Pi of the minimum, for the record)");
    }
    tsg_result_free(r);
    /* Newton cannot enforce inequalities: a clear refusal */
    {
        char msg[256] = "";
        tsg_result *rr = NULL;
        tsg_problem_options(p)->method = TSG_METHOD_NEWTON;
        tsg_problem_options(p)->constraints = TSG_CON_TENSION;
        test_int(tsg_solve(p, &rr, msg, sizeof msg), TSG_EINVAL,
                 "newton with solver.tension is refused (%s)", msg);
        test_int(rr == NULL, 1, "no result when refused");
    }
    tsg_problem_free(p);
}

/* Every backend on every bundled problem: each either converges with its
   states verified (residual within the tolerance it claims) or says it did
   not; the bundled problems each converge with their own method, and the
   minimisers with the cases the docs list as failing (MMA and CCSAQ on
   slots.json) reported as not converged, never as an answer. */
static void every_backend(void)
{
    static const char *files[] = { "problems/section2_5.json",    "problems/example1.json",
                                   "problems/example2.json",      "problems/example3.json",
                                   "problems/slack_lateral.json", "problems/cable_slack.json",
                                   "problems/ground_strut.json",  "problems/slots.json" };
    static const tsg_method all[] = { TSG_METHOD_NEWTON, TSG_METHOD_SLSQP, TSG_METHOD_MMA,
                                      TSG_METHOD_CCSAQ,  TSG_METHOD_LBFGS, TSG_METHOD_IPOPT };
    size_t f, k, i;
    for (f = 0; f < sizeof files / sizeof files[0]; f++) {
        tsg_problem *p = load(files[f]);
        tsg_method own;
        if (!p)
            continue;
        own = tsg_problem_options(p)->method;
        for (k = 0; k < sizeof all / sizeof all[0]; k++) {
            tsg_result *r = NULL;
            tsg_status st;
            size_t lying = 0;
            tsg_problem_options(p)->method = all[k];
            st = tsg_solve(p, &r, NULL, 0);
            if (!r) {
                test_int(st == TSG_EINVAL, 1, "%s with %s: refused as bad input (%s)", files[f],
                         tsg_method_name(all[k]), tsg_strerror(st));
                continue;
            }
            for (i = 1; i < tsg_result_nsteps(r); i++) {
                const tsg_step *s = tsg_result_step(r, i);
                const tsg_options *o = tsg_problem_options(p);
                double tol = all[k] != TSG_METHOD_NEWTON && !s->polished ? o->kkt_tol : o->ftol;
                lying += s->converged && !(s->residual_max <= tol * s->residual_scale);
            }
            test_int((long)lying, 0,
                     "%s with %s: no state claims convergence beyond its "
                     "tolerance (%s)",
                     files[f], tsg_method_name(all[k]), tsg_result_message(r));
            if (all[k] == own)
                test_int(st, TSG_OK, "%s: converges with its own method %s", files[f],
                         tsg_method_name(own));
            tsg_result_free(r);
        }
        tsg_problem_free(p);
    }
}

/* ---------------- the four-strut prism through its slack point ----------------
   tests/slack_prism4.json (issue 12): Example 2's prism with every base
   pinned and (60, 0, 0) N on top 1, in 20 steps with solver.tension; and
   tests/slack_prism4_ground.json, the same with solver.ground.  MMA and
   CCSAQ stopped at load factor 0.5, where T2 is held at its free length,
   because the KKT polish that brings them to round-off was refused for
   moving more than polish_radius (1.1e-4 to 1.7e-4 rad: they stall at 3e-6
   to 1e-5 relative stationarity, and the reduced Hessian there is soft). */

/* Two computations of the same equilibrium, in every coordinate (rad: the
   bases are pinned).  Newton and the polished minimisers converge to ftol =
   1e-12 of the residual scale; their states were seen to agree to 3e-12
   rad.  1e-8 is SAME_STATE of tests/test_backends.c: four orders for the
   conditioning of the reduced Hessian, which is soft next to the slack
   point, and far below the 1e-4 rad by which MMA and CCSAQ stopped short. */
#define PRISM4_SAME 1e-8

/* The extension of tie `tie` at load factor lambda along Newton's
   unconstrained path: the prism of tests/slack_prism4.json with its force
   scaled by lambda, solved by Newton in 20 steps from the unloaded prism.
   This is the problem's own load path, without the library's event
   location (src/analysis/solve.c, locate_slack). */
static double prism4_extension(double lambda, size_t tie)
{
    const tsg_prism pr = { 4, 100, 0.5, 40, 0.5, 40, 0.5, 40 };
    double ext[12];
    return pinned_prism_newton(&pr, 60 * lambda, NULL, 20, ext, NULL) ? ext[tie] : NAN;
}

/* Where T2 (tie 1) reaches its free length along Newton's path: bisection
   of prism4_extension on [0.4, 0.5] (T2 is 2.5 mm longer than its free
   length at 0.4, 1.1 mm shorter at 0.5) to 1e-13. */
static double prism4_bisected(void)
{
    double lo = 0.4, hi = 0.5;
    if (!(prism4_extension(lo, 1) > 0) || !(prism4_extension(hi, 1) < 0))
        return NAN;
    while (hi - lo > 1e-13) {
        const double mid = 0.5 * (lo + hi);
        if (prism4_extension(mid, 1) > 0)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double max_dq(const tsg_step *a, const tsg_step *b, size_t nq)
{
    double d = 0;
    size_t i;
    for (i = 0; i < nq; i++)
        d = fmax(d, fabs(a->q[i] - b->q[i]));
    return d;
}

/* The located slack event of r against the bisection: T2, located, and its
   load factor within 1e-9 (event_tol is 1e-10; the bisection's own error,
   from Newton's ftol, is about 1e-12). */
static void prism4_event(const tsg_result *r, double bisected, const char *label)
{
    tsg_slack_event ev;
    if (!test_int(tsg_result_slack_event(r, &ev), 1, "%s: a slack event", label))
        return;
    test_int(ev.located, 1, "%s: the slack event is located", label);
    test_int((long)ev.tie, 1, "%s: the tie is T2", label);
    test_abs(ev.load_factor - bisected, 0, 1e-9,
             "%s: its load factor %.13f minus the bisection's along Newton's path", label,
             ev.load_factor);
}

/* SLSQP's constrained state checked on its own: T2 at its free length, its
   multiplier positive, and grad Pi = mult grad g over the free coordinates
   (the KKT stationarity, from tsg_energy and tsg_constraint_gradient). */
static void prism4_kkt(const tsg_result *r, size_t step, const char *label)
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *s = tsg_result_step(r, step);
    double grad[16], stat = 0, val[TSG_CON_NNZ];
    size_t idx[TSG_CON_NNZ], nnz, k, i;
    tsg_energy(m, s->lv, s->q, NULL, grad, NULL);
    nnz = tsg_constraint_gradient(m, TSG_CON_TENSION, s->q, 1, idx, val);
    for (k = 0; k < nnz; k++)
        grad[idx[k]] -= s->tie_multiplier[1] * val[k];
    for (i = 0; i < 16; i++)
        if ((i % 4) >= 2) /* the angles: the bases are pinned */
            stat = fmax(stat, fabs(grad[i]));
    test_abs(s->tie_length[1] - tsg_model_tie(m, 1)->free_length, 0, 1e-9,
             "%s: T2 at its free length at load factor %g (mm)", label, s->load_factor);
    test_int(s->tie_multiplier[1] > 0, 1, "%s: T2's multiplier %.6g N is positive", label,
             s->tie_multiplier[1]);
    test_le(stat / s->residual_scale, 1e-11, "%s: |grad Pi - mult grad g| / scale at %g", label,
            s->load_factor);
    for (i = 0; i < tsg_model_nties(m); i++)
        if (i != 1 && s->tie_length[i] - tsg_model_tie(m, i)->free_length < 1e-3)
            break;
    test_int(i == tsg_model_nties(m), 1, "%s: every other tie taut (> 1e-3 mm over)", label);
}

static void prism4_tests(void)
{
    tsg_problem *p = load("tests/slack_prism4.json"), *pg = load("tests/slack_prism4_ground.json");
    tsg_result *newton = NULL, *ref = NULL, *refg = NULL;
    const double bisected = prism4_bisected();
    size_t k, i;
    if (!p || !pg)
        goto out;
    printf("NOTE: T2 reaches its free length at load factor %.13f (bisection)\n", bisected);
    test_int(isfinite(bisected), 1, "prism4: the bisection brackets T2's slack point");
    /* Newton without the constraint: the same path up to the slack point */
    tsg_problem_options(p)->method = TSG_METHOD_NEWTON;
    tsg_problem_options(p)->constraints = 0;
    test_int(tsg_solve(p, &newton, NULL, 0), TSG_OK, "prism4: Newton without solver.tension");
    tsg_problem_options(p)->constraints = TSG_CON_TENSION;
    ref = solve_with(p, TSG_METHOD_SLSQP, "prism4");
    refg = solve_with(pg, TSG_METHOD_SLSQP, "prism4, ground");
    if (!newton || !ref || !refg)
        goto out;
    prism4_kkt(ref, 10, "prism4 (slsqp)");
    prism4_kkt(ref, 20, "prism4 (slsqp)");
    prism4_kkt(refg, 10, "prism4, ground (slsqp)");
    for (k = 0; k < NMIN; k++) {
        const tsg_method mth = minimisers[k];
        char label[64];
        tsg_result *r;
        double before = 0, after = 0, ground = 0;
        snprintf(label, sizeof label, "prism4 (%s)", tsg_method_name(mth));
        r = solve_with(p, mth, "prism4, 20 steps, solver.tension");
        if (!r)
            continue;
        check_kkt(r, label);
        /* up to load factor 0.45 the states are Newton's; from 0.5 on, with
           T2 held, SLSQP's (checked on its own above) */
        for (i = 1; i < tsg_result_nsteps(r) && i < tsg_result_nsteps(ref); i++) {
            const tsg_step *s = tsg_result_step(r, i);
            if (i <= 9)
                before = fmax(before, max_dq(s, tsg_result_step(newton, i), 16));
            else
                after = fmax(after, max_dq(s, tsg_result_step(ref, i), 16));
        }
        test_le(before, PRISM4_SAME,
                "%s: states to load factor 0.45 equal Newton's (max |dq|, "
                "rad)",
                label);
        test_le(after, PRISM4_SAME, "%s: states from 0.5 on equal SLSQP's (max |dq|, rad)", label);
        test_int(last(r)->stab_class, TSG_STAB_MINIMUM, "%s: the final state is a minimum", label);
        prism4_event(r, bisected, label);
        tsg_result_free(r);
        /* one step: the event is located along Newton's path from the
           unloaded prism (Newton straight to the full load lands on another
           branch, a flat saddle) */
        tsg_problem_set_steps(p, 1);
        snprintf(label, sizeof label, "prism4 in 1 step (%s)", tsg_method_name(mth));
        r = solve_with(p, mth, label);
        if (r)
            prism4_event(r, bisected, label);
        tsg_result_free(r);
        /* 10 and 40 steps, where MMA and CCSAQ stopped too: the same final
           state as SLSQP's in 20 (the minimum at the full load with T2 held),
           and the same event; with 40 steps Ipopt's bracket ended on a state
           at T2's free length to the last bit, which was returned as the
           middle of the bracket, 7e-7 off */
        {
            static const size_t nsteps[] = { 10, 40 };
            size_t v;
            for (v = 0; v < 2; v++) {
                tsg_problem_set_steps(p, nsteps[v]);
                snprintf(label, sizeof label, "prism4 in %zu steps (%s)", nsteps[v],
                         tsg_method_name(mth));
                r = solve_with(p, mth, label);
                if (!r)
                    continue;
                test_le(max_dq(last(r), last(ref), 16), PRISM4_SAME,
                        "%s: the final state equals SLSQP's in 20 steps (max |dq|, rad)", label);
                prism4_event(r, bisected, label);
                tsg_result_free(r);
            }
        }
        tsg_problem_set_steps(p, 20);
        /* with the floor: every state up to 0.9 converges and equals
           SLSQP's; the tops come down to the floor near the full load,
           where several constrained minima lie close together (Ipopt and
           SLSQP reach different ones at 0.95) and MMA and CCSAQ may stop:
           they must then say why */
        snprintf(label, sizeof label, "prism4, ground (%s)", tsg_method_name(mth));
        tsg_problem_options(pg)->method = mth;
        r = NULL;
        tsg_solve(pg, &r, NULL, 0);
        if (!r) {
            test_int(0, 1, "%s: a result", label);
            continue;
        }
        for (i = 1; i <= 18; i++) {
            const tsg_step *s = i < tsg_result_nsteps(r) ? tsg_result_step(r, i) : NULL;
            if (!s || !s->converged) {
                ground = HUGE_VAL;
                break;
            }
            ground = fmax(ground, max_dq(s, tsg_result_step(refg, i), 16));
        }
        test_le(ground, PRISM4_SAME,
                "%s: every state to 0.9 converges and equals SLSQP's (max "
                "|dq|, rad) (%s)",
                label, tsg_result_message(r));
        prism4_event(r, bisected, label);
        if (tsg_result_status(r) == TSG_OK)
            test_int(last(r)->stab_class, TSG_STAB_MINIMUM, "%s: converged to a minimum", label);
        else
            test_int(strstr(tsg_result_message(r), "did not converge: did not converge") == NULL &&
                         strstr(tsg_result_message(r), "(tolerance") != NULL,
                     1, "%s: not converged, and the message says why (%s)", label,
                     tsg_result_message(r));
        tsg_result_free(r);
    }
    /* without the polish, MMA's own state at 0.5 is 3e-6 from stationary:
       the result must say which test failed, against which tolerance */
    {
        tsg_result *r = NULL;
        tsg_problem_options(p)->method = TSG_METHOD_MMA;
        tsg_problem_options(p)->polish = 0;
        tsg_solve(p, &r, NULL, 0);
        if (r && tsg_result_status(r) != TSG_OK) {
            const char *msg = tsg_result_message(r);
            test_int(strstr(msg, "fails the KKT check") != NULL &&
                         strstr(msg, "(tolerance") != NULL,
                     1, "prism4 (mma, no polish): the message names the failed check (%s)", msg);
        } else {
            printf("NOTE: prism4 (mma, no polish) converged: %s\n", r ? tsg_result_message(r) : "");
        }
        tsg_result_free(r);
        tsg_problem_options(p)->polish = 1;
    }
    /* lbfgs takes bounds only */
    {
        tsg_result *r = NULL;
        char msg[256] = "";
        tsg_problem_options(p)->method = TSG_METHOD_LBFGS;
        test_int(tsg_solve(p, &r, msg, sizeof msg), TSG_EINVAL,
                 "prism4 (lbfgs): refused, it cannot enforce solver.tension (%s)", msg);
        tsg_result_free(r);
    }
out:
    tsg_result_free(newton);
    tsg_result_free(ref);
    tsg_result_free(refg);
    tsg_problem_free(p);
    tsg_problem_free(pg);
}

int main(void)
{
    size_t k, built = 0;
    for (k = 0; k < NMIN; k++)
        built += (size_t)tsg_method_available(minimisers[k]);
    if (built < NMIN) {
        tsg_problem *p = load("problems/ground_strut.json");
        tsg_result *r = NULL;
        char msg[256] = "";
        char why[128];
        snprintf(why, sizeof why,
                 "%zu of %zu minimisers built out (apt-get install libnlopt-dev "
                 "coinor-libipopt-dev)",
                 NMIN - built, NMIN);
        test_skip("minimise", "the constrained tests", why);
        if (p) {
            tsg_problem_options(p)->method = TSG_METHOD_IPOPT;
            test_int(tsg_method_available(TSG_METHOD_IPOPT) ||
                         tsg_solve(p, &r, msg, sizeof msg) == TSG_EBACKEND,
                     1, "a built-out backend gives TSG_EBACKEND (%s)", msg);
            tsg_result_free(r);
            tsg_problem_free(p);
        }
        return test_summary("minimise");
    }
    every_backend();
    slack_tests();
    cable_tests();
    ground_tests();
    pole_tests();
    slot_tests();
    saddle_tests();
    prism4_tests();
    return test_summary("minimise");
}
