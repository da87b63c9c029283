/* SPDX-License-Identifier: MIT */
/* The minimiser backends (src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c), called
   through tsg_solve with options.method set, so that the caller's gauge,
   polish and cross-check are on the path:
   - Example 2 in one load step and Example 3 in four: every minimiser
     reaches Newton's equilibrium (a minimum) and the thesis' Table 4.12;
     every two minimisers agree; without the caller's Newton polish they
     still come within the thesis' printed precision;
   - tension and ground constraints: feasibility, multipliers >= 0,
     complementarity, stationarity of the Lagrangian, SLSQP against Ipopt;
   - bounds (problems/slots.json): the slot forces' signs and stationarity;
   - error paths: LBFGS with constraints, evaluation limits, and silence
     (nothing printed on stdout or stderr);
   - tsg_solve called from several threads at once with every method
     (include/tsg_solve.h): each thread's result is bit for bit that of a
     solve on its own (Ipopt's calls are serialised inside the library);
   - Ipopt's exact Hessian of the Lagrangian (the triplets it is given)
     against finite differences of its gradient, and that gradient against
     differences of the Lagrangian.
   When a backend is built out (make NO_NLOPT=1 / NO_IPOPT=1) its checks
   are replaced by one that says so: tsg_method_available() is 0 and
   tsg_solve() gives TSG_EBACKEND with a message naming the method.

   Expected values come from Newton's method on the same problem (its
   equilibria converge to round-off, ftol = 1e-12 relative; Examples 2 and 3
   end in minima, tests/test_thesis.c), from the thesis' tables (at their
   printed precision, one unit in the last digit), or from the KKT
   conditions themselves. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <pthread.h>

#include "solvers/backend.h"
#include "test_util.h"
#include "tsg.h"

static const tsg_method all_minimisers[] = { TSG_METHOD_SLSQP, TSG_METHOD_MMA, TSG_METHOD_CCSAQ,
                                             TSG_METHOD_LBFGS, TSG_METHOD_IPOPT };
#define NALL (sizeof all_minimisers / sizeof all_minimisers[0])
/* those that enforce inequalities */
static const tsg_method con_minimisers[] = { TSG_METHOD_SLSQP, TSG_METHOD_MMA, TSG_METHOD_CCSAQ,
                                             TSG_METHOD_IPOPT };
#define NCON (sizeof con_minimisers / sizeof con_minimisers[0])

/* Agreement of two solutions of the same equilibrium in every coordinate
   (rad for the angles, mm for the bases): Newton's residual is 1e-12 of the
   residual scale and the polished minimisers' too, so 1e-8 leaves four
   orders for the conditioning of the Hessian. */
#define SAME_STATE 1e-8

/* Stationarity of the Lagrangian, relative to the residual scale, for the
   methods with second-order convergence near the solution (SLSQP's
   quasi-Newton, Ipopt's Newton): the caller's kkt_tol. */
#define KKT_TOL 1e-6
/* ... and for MMA and CCSAQ, first-order methods stopped by ftol_rel: their
   stationarity at the constrained minima below was measured between 1e-10
   and 2e-5 depending on the load (src/solvers/backend_nlopt.c); 1e-4 bounds it with
   a factor 5.  It is looser than the caller's kkt_tol (1e-6), which they
   do not always meet: on the tension problem below CCSAQ's step 2 misses it
   (1.9e-6, printed as a NOTE), and tests/test_minimise.c's 20-step
   slack_lateral path shows it for both. */
#define KKT_TOL_CCSA 1e-4

static const tsg_step *last(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

static double max_diff(const double *a, const double *b, size_t n)
{
    double d = 0;
    size_t i;
    for (i = 0; i < n; i++)
        d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* Solves p with `method`; returns the result (or NULL) and reports whether
   the path converged (TSG_OK, the caller's cross-check included). */
static tsg_result *solve_with(tsg_problem *p, tsg_method method, const char *label,
                              int must_converge)
{
    tsg_result *r = NULL;
    char msg[256] = "", what[256];
    tsg_problem_options(p)->method = method;
    snprintf(what, sizeof what, "%s, %s", label, tsg_method_name(method));
    if (must_converge)
        return solve_checked(p, what);
    tsg_solve(p, &r, msg, sizeof msg);
    printf("NOTE: %s: %s\n", what, r ? tsg_result_message(r) : msg);
    return r;
}

/* ---------------------------------------------------------------- built out */

static int built_out_checks(void)
{
    size_t k, out = 0;
    for (k = 0; k < NALL; k++) {
        tsg_method mth = all_minimisers[k];
        int expect = 1;
#ifndef TSG_HAVE_NLOPT
        if (mth != TSG_METHOD_IPOPT)
            expect = 0;
#endif
#ifndef TSG_HAVE_IPOPT
        if (mth == TSG_METHOD_IPOPT)
            expect = 0;
#endif
        test_int(tsg_method_available(mth), expect, "tsg_method_available(%s) (this build: %s)",
                 tsg_method_name(mth), expect ? "built in" : "built out");
        if (!expect) {
            tsg_problem *p = load("problems/example2.json");
            tsg_result *r = NULL;
            char msg[256] = "", what[64];
            tsg_status st;
            out++;
            snprintf(what, sizeof what, "the checks of %s", tsg_method_name(mth));
            test_skip(
                "backends", what,
                mth == TSG_METHOD_IPOPT
                    ? "built out (Ipopt not found: apt-get install coinor-libipopt-dev; or "
                      "NO_IPOPT=1)"
                    : "built out (NLopt not found: apt-get install libnlopt-dev; or NO_NLOPT=1)");
            if (!p)
                continue;
            tsg_problem_options(p)->method = mth;
            st = tsg_solve(p, &r, msg, sizeof msg);
            test_int(st, TSG_EBACKEND, "%s built out: tsg_solve gives TSG_EBACKEND",
                     tsg_method_name(mth));
            test_int(r == NULL, 1, "%s built out: no result", tsg_method_name(mth));
            test_int(strstr(msg, tsg_method_name(mth)) != NULL &&
                         strstr(msg, "not built in") != NULL,
                     1, "%s built out: the message says so (\"%s\")", tsg_method_name(mth), msg);
            tsg_result_free(r);
            tsg_problem_free(p);
        }
    }
    return out < NALL;
}

/* -------------------------------------------- Examples 2 and 3, unconstrained */

/* Newton's equilibria of a problem file with its own load path (the thesis'
   10 steps for Example 2) into q (4n). */
static int newton_final(const char *path, double *q)
{
    tsg_problem *p = load(path);
    tsg_result *r = NULL;
    int ok = 0;
    if (!p)
        return 0;
    if (tsg_solve(p, &r, NULL, 0) == TSG_OK) {
        memcpy(q, last(r)->q, 4 * tsg_model_nstruts(tsg_problem_model(p)) * sizeof *q);
        ok = 1;
    }
    test_int(ok, 1, "%s: Newton's reference solve converges", path);
    tsg_result_free(r);
    tsg_problem_free(p);
    return ok;
}

static void example_checks(const char *path, size_t steps, const char *label,
                           const char *(*table)[2])
{
    double qn[64], qs[NALL][64];
    int have[NALL] = { 0 };
    tsg_problem *p;
    size_t k, l, j, c, nq;
    if (!newton_final(path, qn) || !(p = load(path)))
        return;
    nq = 4 * tsg_model_nstruts(tsg_problem_model(p));
    tsg_problem_set_steps(p, steps);
    for (k = 0; k < NALL; k++) {
        tsg_method mth = all_minimisers[k];
        tsg_result *r;
        const tsg_step *s;
        if (!tsg_method_available(mth))
            continue;
        r = solve_with(p, mth, label, 1);
        if (!r)
            continue;
        s = last(r);
        test_int((long)tsg_result_nsteps(r), (long)steps + 1, "%s, %s: every load step stored",
                 label, tsg_method_name(mth));
        test_le(max_diff(s->q, qn, nq), SAME_STATE,
                "%s, %s: final state equals Newton's in every coordinate (max |dq|)", label,
                tsg_method_name(mth));
        test_int(s->stab_class, TSG_STAB_MINIMUM, "%s, %s: the state reached is a minimum", label,
                 tsg_method_name(mth));
        if (table)
            for (j = 0; j < nq / 4; j++)
                for (c = 0; c < 2; c++) {
                    double exp = strtod(table[j][c], NULL);
                    /* one unit in the 4th decimal, as printed */
                    test_abs(s->q[4 * j + 2 + c], exp, 1e-4 * (1 + 1e-9),
                             "%s, %s: Table 4.12 strut %zu %s = %s", label, tsg_method_name(mth),
                             j + 1, c ? "beta" : "eps", table[j][c]);
                }
        memcpy(qs[k], s->q, nq * sizeof *qs[k]);
        have[k] = 1;
        tsg_result_free(r);
    }
    for (k = 0; k < NALL; k++)
        for (l = k + 1; l < NALL; l++)
            if (have[k] && have[l])
                test_le(max_diff(qs[k], qs[l], nq), SAME_STATE,
                        "%s: %s and %s reach the same equilibrium (max |dq|)", label,
                        tsg_method_name(all_minimisers[k]), tsg_method_name(all_minimisers[l]));
    tsg_problem_free(p);
}

/* The minimisers on their own, without the caller's Newton polish: Example 2
   in one step.  They stop on NLopt's ftol_rel / xtol_rel (1e-12) or Ipopt's
   tol, so they come within about |grad| / lambda_min of the minimum:
   observed max |dq| 2e-8 (SLSQP), 3e-8 (LBFGS), 3e-6 (MMA), 6e-6 (CCSAQ),
   2e-13 (Ipopt); 1e-4 leaves a margin of 15 and is the thesis' printed
   precision.  Their relative residuals were 3e-9 .. 7e-7 (Ipopt 4e-16);
   the bound 1e-5 is the same margin. */
static void unpolished_checks(void)
{
    double qn[64];
    tsg_problem *p;
    size_t k, nq;
    if (!newton_final("problems/example2.json", qn) || !(p = load("problems/example2.json")))
        return;
    nq = 4 * tsg_model_nstruts(tsg_problem_model(p));
    tsg_problem_set_steps(p, 1);
    tsg_problem_options(p)->polish = 0;
    for (k = 0; k < NALL; k++) {
        tsg_method mth = all_minimisers[k];
        tsg_result *r;
        if (!tsg_method_available(mth))
            continue;
        r = solve_with(p, mth, "Example 2 in one step, no polish", 0);
        if (!r)
            continue;
        test_int(last(r)->polished, 0, "Example 2 unpolished, %s: not polished",
                 tsg_method_name(mth));
        test_le(max_diff(last(r)->q, qn, nq), 1e-4,
                "Example 2 unpolished, %s: within the printed precision of Newton's state "
                "(max |dq|)",
                tsg_method_name(mth));
        test_le(last(r)->residual_max / last(r)->residual_scale, 1e-5,
                "Example 2 unpolished, %s: relative residual of the minimiser's own answer",
                tsg_method_name(mth));
        tsg_result_free(r);
    }
    if (tsg_method_available(TSG_METHOD_IPOPT)) {
        /* Ipopt converges quadratically with the exact Hessian: its own
           answer meets Newton's tolerance */
        tsg_result *r = solve_with(p, TSG_METHOD_IPOPT, "Example 2 unpolished", 1);
        if (r)
            test_le(max_diff(last(r)->q, qn, nq), SAME_STATE,
                    "Example 2 unpolished, ipopt: equals Newton's state (max |dq|)");
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

/* ---------------------------------------------------------- constraints */

/* Stationarity of the Lagrangian L = Pi - sum mult_k g_k at the stored state,
   written here from tsg_energy and tsg_constraint_gradient: the largest
   |dL/dq_i| over the coordinates not fixed, relative to the residual scale. */
static double stationarity(const tsg_model *m, unsigned flags, const tsg_step *s)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const size_t nc = tsg_constraints_count(m, flags);
    double grad[64], worst = 0;
    size_t k, e, j, i;
    if (tsg_energy(m, s->lv, s->q, NULL, grad, NULL) != TSG_OK)
        return HUGE_VAL;
    for (k = 0; k < nc; k++) {
        size_t idx[TSG_CON_NNZ], nnz;
        double val[TSG_CON_NNZ], mult;
        size_t ntc = (flags & TSG_CON_TENSION) ? nt : 0;
        mult = k < ntc ? s->tie_multiplier[k] : s->ground_multiplier[k - ntc];
        nnz = tsg_constraint_gradient(m, flags, s->q, k, idx, val);
        for (e = 0; e < nnz; e++)
            grad[idx[e]] -= mult * val[e];
    }
    for (j = 0; j < n; j++)
        for (i = 0; i < 4; i++)
            if (!(tsg_model_fixed(m, j) & (1u << i)))
                worst = fmax(worst, fabs(grad[4 * j + i]));
    return worst / s->residual_scale;
}

/* Feasibility, signs, complementarity and stationarity of the final state of
   r; the values of every constraint g (nc) and the multipliers into mult. */
static void kkt_checks(const tsg_result *r, unsigned flags, tsg_method mth, const char *label,
                       size_t expect_active, double *mult)
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *s = last(r);
    const size_t nt = tsg_model_nties(m), n = tsg_model_nstruts(m);
    const size_t nc = tsg_constraints_count(m, flags), ntc = (flags & TSG_CON_TENSION) ? nt : 0;
    const double lmax = tsg_model_length(m, 0);
    const tsg_options *o;
    double g[64], gmin = HUGE_VAL, mneg = 0, stray = 0;
    size_t k, nact = 0;
    tsg_options def;
    tsg_options_default(&def);
    o = &def;
    tsg_constraints(m, flags, s->q, g);
    for (k = 0; k < nc; k++) {
        double mu = k < ntc ? s->tie_multiplier[k] : s->ground_multiplier[k - ntc];
        mult[k] = mu;
        gmin = fmin(gmin, g[k]);
        mneg = fmin(mneg, mu);
        if (g[k] > o->active_tol * lmax)
            stray = fmax(stray, fabs(mu)); /* a multiplier off its constraint */
        else
            nact += mu > 0;
    }
    (void)n;
    test_le(-gmin, 1e-9, "%s, %s: every constraint holds to 1e-9 mm (largest violation, -min g)",
            label, tsg_method_name(mth));
    test_le(-mneg, 0, "%s, %s: every multiplier >= 0 (-min mult)", label, tsg_method_name(mth));
    test_abs(stray, 0, 0, "%s, %s: complementarity: no multiplier where g > active_tol Lmax", label,
             tsg_method_name(mth));
    test_int((long)nact, (long)expect_active,
             "%s, %s: constraints at their bound with a positive multiplier (Newton's path "
             "says which)",
             label, tsg_method_name(mth));
    test_le(stationarity(m, flags, s),
            (mth == TSG_METHOD_MMA || mth == TSG_METHOD_CCSAQ) ? KKT_TOL_CCSA : KKT_TOL,
            "%s, %s: stationarity |dPi/dq - sum mult dg/dq| / scale over the free coordinates",
            label, tsg_method_name(mth));
}

/* The pinned prism of Example 1 (Table 4.1 ties, every base fixed) under a
   horizontal force of -10 N x on the top of strut 1, in 2 steps.  Newton
   along the path (no constraint) finds lateral tie L1 (A1-E2) reaching its
   free length near 8.5 N (its extension 0.290 mm at 8 N, -0.279 mm at 9 N):
   step 1 (5 N) is unconstrained, step 2 holds L1 at 80 mm. */
static tsg_problem *tension_problem(void)
{
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *m = NULL;
    tsg_problem *p;
    tsg_load l;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < 3; j++)
        tsg_model_fix(m, j, TSG_FIX_A | TSG_FIX_B);
    memset(&l, 0, sizeof l);
    l.strut = 0, l.at = 100, l.force[0] = -10;
    tsg_model_add_load(m, &l);
    p = tsg_problem_alloc(m);
    if (p) {
        tsg_problem_set_steps(p, 2);
        tsg_problem_options(p)->constraints = TSG_CON_TENSION;
    }
    return p;
}

/* The same prism with struts 2 and 3 held entirely and strut 1 pinned at its
   base, a force (0, -60, -60) N at its top: unconstrained, the top would go
   below the floor; with the ground constraint it comes to rest on it
   (eps_1 = pi/2) with every tie on it taut. */
static tsg_problem *ground_problem(void)
{
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *m = NULL;
    tsg_problem *p;
    tsg_load l;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    tsg_model_fix(m, 0, TSG_FIX_A | TSG_FIX_B);
    tsg_model_fix(m, 1, TSG_FIX_ALL);
    tsg_model_fix(m, 2, TSG_FIX_ALL);
    memset(&l, 0, sizeof l);
    l.strut = 0, l.at = 100, l.force[1] = -60, l.force[2] = -60;
    tsg_model_add_load(m, &l);
    p = tsg_problem_alloc(m);
    if (p)
        tsg_problem_options(p)->constraints = TSG_CON_GROUND;
    return p;
}

static void constrained_checks(const char *label, tsg_problem *p, unsigned flags,
                               size_t expect_active, size_t expect_constrained_steps)
{
    double q[NCON][64], mult[NCON][64];
    int have[NCON] = { 0 };
    size_t k, nq, nc, i;
    int slsqp = -1, ipopt = -1;
    if (!p)
        return;
    nq = 4 * tsg_model_nstruts(tsg_problem_model(p));
    nc = tsg_constraints_count(tsg_problem_model(p), flags);
    for (k = 0; k < NCON; k++) {
        tsg_method mth = con_minimisers[k];
        int strict = mth == TSG_METHOD_SLSQP || mth == TSG_METHOD_IPOPT;
        tsg_result *r;
        size_t ncons = 0;
        if (!tsg_method_available(mth))
            continue;
        /* MMA and CCSAQ may miss the caller's kkt_tol (see KKT_TOL_CCSA) */
        r = solve_with(p, mth, label, strict);
        if (!r)
            continue;
        for (i = 1; i < tsg_result_nsteps(r); i++)
            ncons += tsg_result_step(r, i)->constrained != 0;
        test_int((long)ncons, (long)expect_constrained_steps,
                 "%s, %s: steps where a constraint binds", label, tsg_method_name(mth));
        kkt_checks(r, flags, mth, label, expect_active, mult[k]);
        memcpy(q[k], last(r)->q, nq * sizeof *q[k]);
        have[k] = 1;
        if (mth == TSG_METHOD_SLSQP)
            slsqp = (int)k;
        if (mth == TSG_METHOD_IPOPT)
            ipopt = (int)k;
        tsg_result_free(r);
    }
    /* both meet kkt_tol 1e-6 (relative stationarity) at a minimum whose
       reduced Hessian is O(1) in these units: states and multipliers agree
       to about that */
    if (slsqp >= 0 && ipopt >= 0 && have[slsqp] && have[ipopt]) {
        double dm = 0, mm = 0;
        for (i = 0; i < nc; i++) {
            dm = fmax(dm, fabs(mult[slsqp][i] - mult[ipopt][i]));
            mm = fmax(mm, fabs(mult[ipopt][i]));
        }
        test_le(max_diff(q[slsqp], q[ipopt], nq), 1e-6,
                "%s: slsqp and ipopt reach the same state (max |dq|)", label);
        test_le(dm, 1e-6 * fmax(1, mm), "%s: slsqp and ipopt give the same multipliers", label);
    }
    tsg_problem_free(p);
}

/* Bounds: problems/slots.json (Example 1's prism, 10 N down on every top, each
   base in a 6 mm slot): the bases spread against the slots' walls.  With
   L = Pi - sum lower_i (q_i - lo_i) - sum upper_i (hi_i - q_i), stationarity
   is dPi/dq_i = lower_i - upper_i, the slot force the caller reports; it
   must push inward from a wall (>= 0 at a lower bound, <= 0 at an upper one)
   and vanish inside. */
static void bounds_checks(void)
{
    static const tsg_method mths[] = { TSG_METHOD_SLSQP, TSG_METHOD_IPOPT };
    tsg_problem *p = load("problems/slots.json");
    double qs[2][64];
    int have[2] = { 0, 0 };
    size_t k;
    if (!p)
        return;
    for (k = 0; k < 2; k++) {
        const tsg_model *m = tsg_problem_model(p);
        const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
        const size_t n = tsg_model_nstruts(m);
        const double tol = 1e-9 * tsg_model_length(m, 0); /* active_tol x Lmax */
        tsg_result *r;
        const tsg_step *s;
        double grad[64], stat = 0, wrong = 0, out = 0;
        size_t j, c, walls = 0;
        if (!tsg_method_available(mths[k]))
            continue;
        r = solve_with(p, mths[k], "slots", 1);
        if (!r)
            continue;
        s = last(r);
        tsg_energy(m, s->lv, s->q, NULL, grad, NULL);
        for (j = 0; j < n; j++)
            for (c = 0; c < 4; c++) {
                size_t i = 4 * j + c;
                double force = c < 2 ? s->slot_force[2 * j + c] : 0;
                int atlo = s->q[i] - lo[i] <= tol, athi = hi[i] - s->q[i] <= tol;
                out = fmax(out, fmax(lo[i] - s->q[i], s->q[i] - hi[i]));
                walls += atlo || athi;
                if ((atlo && force < 0) || (athi && force > 0) || (!atlo && !athi && force != 0))
                    wrong = fmax(wrong, fabs(force));
                stat = fmax(stat, fabs(grad[i] - force));
            }
        test_le(out, 0, "slots, %s: every base inside its slot (largest excess, mm)",
                tsg_method_name(mths[k]));
        test_int((long)walls, 6, "slots, %s: the three bases against the walls (a and b each)",
                 tsg_method_name(mths[k]));
        test_abs(wrong, 0, 0, "slots, %s: slot forces push inward at a wall, none inside",
                 tsg_method_name(mths[k]));
        test_le(stat / s->residual_scale, KKT_TOL,
                "slots, %s: stationarity |dPi/dq - slot force| / scale", tsg_method_name(mths[k]));
        memcpy(qs[k], s->q, 4 * n * sizeof *qs[k]);
        have[k] = 1;
        tsg_result_free(r);
    }
    if (have[0] && have[1])
        test_le(max_diff(qs[0], qs[1], 4 * tsg_model_nstruts(tsg_problem_model(p))), 1e-6,
                "slots: slsqp and ipopt reach the same state (max |dq|)");
    tsg_problem_free(p);
}

/* ------------------------------------------ tsg_solve from several threads */

/* Threads and solves per thread: enough that every pair of solves overlaps
   many times (an Ipopt solve of these problems takes 5 to 20 ms). */
#define NTHREADS 4
#define NREPEAT 3

typedef struct {
    const tsg_problem *p; /* shared, read only */
    const tsg_result *ref;
    size_t nq;
    long differ; /* solves whose result is not bit for bit ref's */
    double dq;   /* largest |q - q_ref| of the final states */
} thread_job;

static void *thread_solves(void *arg)
{
    thread_job *j = arg;
    int k;
    for (k = 0; k < NREPEAT; k++) {
        tsg_result *r = NULL;
        tsg_status st = tsg_solve(j->p, &r, NULL, 0);
        if (!r || st != tsg_result_status(j->ref) ||
            tsg_result_nsteps(r) != tsg_result_nsteps(j->ref)) {
            j->differ++;
            j->dq = HUGE_VAL;
        } else {
            const tsg_step *a = last(r), *b = last(j->ref);
            double d = max_diff(a->q, b->q, j->nq);
            j->dq = fmax(j->dq, d);
            j->differ += d != 0 || memcmp(&a->residual_max, &b->residual_max, sizeof(double)) != 0;
        }
        tsg_result_free(r);
    }
    return NULL;
}

/* One problem solved with `method` by NTHREADS threads at once, NREPEAT times
   each, against the same solve alone: a user's program may call tsg_solve
   from several threads (include/tsg_solve.h), and then every result must be
   the one it gets alone, bit for bit (the same arithmetic in the same
   order).  Before Ipopt's calls were serialised, Ipopt's MUMPS corrupted the
   heap here. */
static void threads_check(tsg_problem *p, tsg_method method, const char *label)
{
    thread_job job[NTHREADS];
    pthread_t th[NTHREADS];
    tsg_result *ref = NULL;
    long differ = 0;
    double dq = 0;
    int t, started = 0;
    tsg_problem_options(p)->method = method;
    tsg_solve(p, &ref, NULL, 0);
    if (!ref) {
        test_int(0, 1, "%s, %s: the reference solve gives a result", label,
                 tsg_method_name(method));
        return;
    }
    for (t = 0; t < NTHREADS; t++) {
        job[t].p = p, job[t].ref = ref, job[t].differ = 0, job[t].dq = 0;
        job[t].nq = 4 * tsg_model_nstruts(tsg_problem_model(p));
        if (pthread_create(&th[t], NULL, thread_solves, &job[t]) != 0)
            break;
        started++;
    }
    for (t = 0; t < started; t++) {
        pthread_join(th[t], NULL);
        differ += job[t].differ;
        dq = fmax(dq, job[t].dq);
    }
    test_int(started, NTHREADS, "%s, %s: %d threads started", label, tsg_method_name(method),
             NTHREADS);
    test_int(differ, 0,
             "%s, %s: %d x %d concurrent solves, results that differ from the solve "
             "alone (%s)",
             label, tsg_method_name(method), NTHREADS, NREPEAT, tsg_result_message(ref));
    test_abs(dq, 0, 0, "%s, %s: largest |q - q alone| of the final states", label,
             tsg_method_name(method));
    tsg_result_free(ref);
}

static void threads_checks(void)
{
    tsg_problem *p = load("problems/example2.json");
    size_t k;
    if (p) {
        tsg_problem_set_steps(p, 1);
        threads_check(p, TSG_METHOD_NEWTON, "threads, Example 2 in one step");
        for (k = 0; k < NALL; k++)
            if (tsg_method_available(all_minimisers[k]))
                threads_check(p, all_minimisers[k], "threads, Example 2 in one step");
        tsg_problem_free(p);
    }
    p = tension_problem();
    if (p) {
        for (k = 0; k < NCON; k++)
            if (tsg_method_available(con_minimisers[k]))
                threads_check(p, con_minimisers[k], "threads, tension, pinned prism");
        tsg_problem_free(p);
    }
}

/* --------------------------------------------------------- error paths */

/* Runs f with stdout and stderr sent to a temporary file; returns the number
   of bytes written there (-1 if the redirection failed). */
static long silent(void (*f)(void *), void *arg)
{
    FILE *tmp = tmpfile();
    int out, err;
    long size;
    if (!tmp)
        return -1;
    fflush(stdout);
    fflush(stderr);
    out = dup(1), err = dup(2);
    if (out < 0 || err < 0 || dup2(fileno(tmp), 1) < 0 || dup2(fileno(tmp), 2) < 0) {
        fclose(tmp);
        return -1;
    }
    f(arg);
    fflush(stdout);
    fflush(stderr);
    dup2(out, 1), dup2(err, 2);
    close(out), close(err);
    fseek(tmp, 0, SEEK_END);
    size = ftell(tmp);
    fclose(tmp);
    return size;
}

typedef struct {
    tsg_problem *p;
    tsg_status st[NALL];
    char msg[NALL][256];
} quiet_run;

/* Every available minimiser on a problem, results dropped. */
static void run_all(void *arg)
{
    quiet_run *qr = arg;
    size_t k;
    for (k = 0; k < NALL; k++) {
        tsg_result *r = NULL;
        if (!tsg_method_available(all_minimisers[k]))
            continue;
        tsg_problem_options(qr->p)->method = all_minimisers[k];
        qr->st[k] = tsg_solve(qr->p, &r, qr->msg[k], sizeof qr->msg[k]);
        if (r)
            snprintf(qr->msg[k], sizeof qr->msg[k], "%s", tsg_result_message(r));
        tsg_result_free(r);
    }
}

static void error_checks(void)
{
    tsg_problem *p;
    quiet_run qr;
    long bytes;
    size_t k;

    /* LBFGS has bounds but no inequality constraints */
    if (tsg_method_available(TSG_METHOD_LBFGS) && (p = tension_problem())) {
        /* tsg_solve refuses it before the path starts */
        const char *want = "lbfgs cannot enforce inequality constraints";
        tsg_result *r = NULL;
        char msg[256] = "";
        tsg_status st;
        tsg_problem_options(p)->method = TSG_METHOD_LBFGS;
        st = tsg_solve(p, &r, msg, sizeof msg);
        test_int(st, TSG_EINVAL, "lbfgs with the tension constraints: tsg_solve refuses (%s)",
                 r ? tsg_result_message(r) : msg);
        test_int(strstr(r ? tsg_result_message(r) : msg, want) != NULL, 1,
                 "lbfgs with constraints: the message says why (\"%s\")", want);
        if (r && tsg_result_nsteps(r) > 1)
            test_int(tsg_result_step(r, 1)->status, TSG_EINVAL,
                     "lbfgs with constraints: the step's status is TSG_EINVAL");
        tsg_result_free(r);
#ifdef TSG_HAVE_NLOPT
        {
            /* the backend itself, as backend.h describes it */
            const tsg_model *m = tsg_problem_model(p);
            void *ws = tsg_backend_lbfgs.alloc(m);
            double q[12] = { 0 }, lv[24] = { 0 }, mult[9], lo[12], up[12];
            unsigned char act[12];
            tsg_backend_info info;
            memset(&info, 0, sizeof info);
            memset(act, 1, sizeof act);
            info.mult = mult, info.lower_mult = lo, info.upper_mult = up;
            st = tsg_backend_lbfgs.solve(m, lv, act, tsg_problem_options(p), ws, q, &info);
            test_int(st, TSG_EINVAL, "lbfgs backend with constraints: TSG_EINVAL");
            test_int(strstr(info.reason, want) != NULL, 1, "lbfgs backend: reason \"%s\"",
                     info.reason);
            tsg_backend_lbfgs.free(ws);
        }
#endif
        tsg_problem_free(p);
    }

    /* evaluation limits: NLopt's and Ipopt's own words, TSG_ENOCONV */
    if ((p = load("problems/example2.json"))) {
        tsg_problem_set_steps(p, 1);
        tsg_problem_options(p)->opt_maxeval = 3;
        tsg_problem_options(p)->polish = 0;
        memset(&qr, 0, sizeof qr);
        qr.p = p;
        bytes = silent(run_all, &qr);
        test_int(bytes, 0, "every minimiser stopped by its evaluation limit prints nothing");
        for (k = 0; k < NALL; k++) {
            const char *words = all_minimisers[k] == TSG_METHOD_IPOPT
                                    ? "Maximum_Iterations_Exceeded"
                                    : "MAXEVAL_REACHED";
            if (!tsg_method_available(all_minimisers[k]))
                continue;
            test_int(qr.st[k], TSG_ENOCONV, "%s with 3 evaluations: TSG_ENOCONV (%s)",
                     tsg_method_name(all_minimisers[k]), qr.msg[k]);
            test_int(strstr(qr.msg[k], words) != NULL, 1,
                     "%s with 3 evaluations: the message has the optimiser's words \"%s\"",
                     tsg_method_name(all_minimisers[k]), words);
        }
        tsg_problem_free(p);
    }

    /* silence on ordinary solves too, constrained ones included */
    if ((p = tension_problem())) {
        memset(&qr, 0, sizeof qr);
        qr.p = p;
        bytes = silent(run_all, &qr);
        test_int(bytes, 0, "every minimiser on the tension problem prints nothing");
        tsg_problem_free(p);
    }
}

/* ----------------------------------------------- Ipopt's Hessian triplets */

#ifdef TSG_HAVE_IPOPT
/* src/solvers/backend_ipopt.c's test hook (see there). */
tsg_status tsg_ipopt_lagrangian(const tsg_model *m, const double *lv, const unsigned char *active,
                                const tsg_options *o, const double *q, double obj_factor,
                                const double *lambda, double *scale, size_t *na, double *c,
                                double *lag, double *grad, double *hess);

/* An irregular structure and state: Example 1's prism with unequal struts,
   an extra top-to-top tie, forces below the tops and moments on every
   strut, one base held, every constraint on with multipliers of both signs
   (Ipopt's lambda of an active lower bound is <= 0, but the Hessian must be
   right for any). */
static void ipopt_hessian_checks(void)
{
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    static const double len[3] = { 97.3, 104.1, 88.6 };
    static const double q[12] = { 31.2, 2.4,   -0.41, -0.77, -18.1, 27.9,
                                  0.63, -0.58, -14.6, -29.3, 0.77,  0.093 };
    const double obj_factor = 0.7, h = 1e-5;
    tsg_model *m = NULL;
    tsg_options o;
    tsg_tie t;
    double lv[24], lambda[16], c[12], g0[12], gp[12], gm[12], H[144], Lp, Lm, q1[12];
    unsigned char active[12];
    size_t na = 0, i, j, k, nc;
    double herr = 0, hmax = 0, gerr = 0, gmax = 0, asym = 0, P = 0; /* P from q */
    tsg_options_default(&o);
    o.constraints = TSG_CON_TENSION | TSG_CON_GROUND;
    tsg_model_from_prism(&pr, &m);
    for (j = 0; j < 3; j++) {
        tsg_load l;
        tsg_model_set_length(m, j, len[j]);
        memset(&l, 0, sizeof l);
        l.strut = j, l.at = 30 + 15 * (double)j;
        l.force[0] = 2.5 - (double)j, l.force[1] = 1.5 * (double)j - 1, l.force[2] = -7;
        l.moment_eps = 40 - 35 * (double)j, l.moment_beta = 25 * (double)j - 20;
        tsg_model_add_load(m, &l);
    }
    memset(&t, 0, sizeof t);
    strcpy(t.name, "X1");
    t.strut1 = 0, t.end1 = TSG_TOP, t.strut2 = 2, t.end2 = TSG_BASE, t.k = 0.7, t.free_length = 60;
    tsg_model_add_tie(m, &t);
    tsg_model_fix(m, 1, TSG_FIX_A | TSG_FIX_B);
    tsg_model_load_vector(m, 1.0, q, lv);
    nc = tsg_constraints_count(m, o.constraints);
    for (k = 0; k < nc; k++)
        lambda[k] = (k % 3 == 0 ? -1.0 : 0.6) * (0.3 + 0.1 * (double)k);
    for (i = 0; i < 12; i++)
        active[i] = !(tsg_model_fixed(m, i / 4) & (1u << (i % 4)));
    if (tsg_ipopt_lagrangian(m, lv, active, &o, q, obj_factor, lambda, &P, &na, c, NULL, g0, H) !=
        TSG_OK) {
        test_int(0, 1, "ipopt hook evaluates the Lagrangian");
        tsg_model_free(m);
        return;
    }
    test_int((long)na, 10, "ipopt Hessian check: 10 active coordinates (base 2 held)");
    /* central differences in Ipopt's variables x = q / c */
    for (i = 0, j = 0; i < 12; i++) {
        if (!active[i])
            continue;
        memcpy(q1, q, sizeof q1);
        q1[i] = q[i] + h * c[j];
        tsg_ipopt_lagrangian(m, lv, active, &o, q1, obj_factor, lambda, &P, NULL, NULL, &Lp, gp,
                             NULL);
        q1[i] = q[i] - h * c[j];
        tsg_ipopt_lagrangian(m, lv, active, &o, q1, obj_factor, lambda, &P, NULL, NULL, &Lm, gm,
                             NULL);
        gerr = fmax(gerr, fabs((Lp - Lm) / (2 * h) - g0[j]));
        gmax = fmax(gmax, fabs(g0[j]));
        for (k = 0; k < na; k++) {
            double fd = (gp[k] - gm[k]) / (2 * h);
            herr = fmax(herr, fabs(fd - H[k * na + j]));
            hmax = fmax(hmax, fabs(H[k * na + j]));
        }
        j++;
    }
    for (i = 0; i < na; i++)
        for (j = 0; j < na; j++)
            asym = fmax(asym, fabs(H[i * na + j] - H[j * na + i]));
    /* central differences with h = 1e-5 in O(1) variables: truncation
       h^2 |f'''| ~ 1e-10, round-off eps |f| / h ~ 1e-11, relative to the
       largest entry */
    test_le(gerr / gmax, 1e-8,
            "ipopt: gradient of the Lagrangian (eval_grad_f + eval_jac_g triplets) against "
            "central differences of L, relative");
    test_le(herr / hmax, 1e-8,
            "ipopt: Hessian of the Lagrangian (eval_h lower-triangle triplets) against central "
            "differences of its gradient, relative");
    test_abs(asym, 0, 0, "ipopt: the Hessian built from the lower triangle is symmetric");
    tsg_model_free(m);
}
#endif

int main(void)
{
    static const char *t412[4][2] = { { "-0.4689", "-0.2916" },
                                      { "0.6311", "0.1598" },
                                      { "0.8140", "1.2136" },
                                      { "-1.1716", "0.5948" } };
    if (!built_out_checks())
        return test_summary("backends");
    /* Example 2: the full load in one step from the unloaded prism */
    example_checks("problems/example2.json", 1, "Example 2 in one step", t412);
    /* Example 3: the turning load in its 4 steps */
    example_checks("problems/example3.json", 4, "Example 3", NULL);
    unpolished_checks();
    /* one tie (L1) slack at step 2 of 2 */
    constrained_checks("tension, pinned prism, 10 N on top 1", tension_problem(), TSG_CON_TENSION,
                       1, 1);
    /* the top of strut 1 on the floor */
    constrained_checks("ground, strut 1 pushed to the floor", ground_problem(), TSG_CON_GROUND, 1,
                       1);
    bounds_checks();
    threads_checks();
    error_checks();
#ifdef TSG_HAVE_IPOPT
    ipopt_hessian_checks();
#endif
    return test_summary("backends");
}
