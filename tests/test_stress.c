/* SPDX-License-Identifier: MIT */
/* Numerical stress test, bounded in time: a seeded generator of random
   problems (n from 1 to 12, stiffness ratios from 1e-3 to 1e3, length units
   from 1e-3 to 1e3, loads from tiny to beyond collapse, 1 to 100 steps,
   random fixed sets), solved by Newton and, on a share of them, by each
   minimiser.  Every run must either converge with verified residual and
   Newton's-third-law figures or say that it did not: no NaN or Inf in the
   output, no crash, never "converged" with a residual above its tolerance. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cjson/cJSON.h>

#include "test_util.h"
#include "tsg.h"

/* Evaluation limit of the minimisers here, to bound the test's time. */
#define STRESS_MAXEVAL 500

static double logu(double lo, double hi)
{
    return lo * pow(hi / lo, urand());
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A random problem; *desc receives a one-line description.  Built with
   lengths times us and forces times uf (stiffnesses uf / us, moments uf us):
   the same draws give the same problem in other units. */
static tsg_problem *random_problem_in(char *desc, size_t len, double us, double uf)
{
    const double unit = logu(1e-3, 1e3) * us, stiff = logu(1e-3, 1e3) * uf / us;
    size_t n = 1 + (size_t)(urand() * 12), j, i;
    size_t steps = 1 + (size_t)(urand() * urand() * 100);
    tsg_model *m = NULL;
    tsg_problem *p;
    double load = logu(1e-6, 1e2); /* in units of a tie force at unit strain */
    int prism = n >= 3 && urand() < 0.8;
    if (prism) {
        tsg_prism pr;
        pr.n = n, pr.strut_length = 100 * unit;
        pr.k_top = stiff * logu(0.1, 10), pr.free_top = urand() * 60 * unit;
        pr.k_bottom = stiff * logu(0.1, 10), pr.free_bottom = urand() * 80 * unit;
        pr.k_lateral = stiff * logu(0.1, 10), pr.free_lateral = (40 + urand() * 60) * unit;
        if (tsg_model_from_prism(&pr, &m) != TSG_OK)
            return NULL;
    } else {
        m = tsg_model_alloc(n);
        for (j = 0; j < n; j++)
            tsg_model_set_length(m, j, (50 + urand() * 100) * unit);
        for (i = 0; n > 1 && i < 2 * n; i++) {
            tsg_tie t;
            memset(&t, 0, sizeof t);
            snprintf(t.name, sizeof t.name, "X%zu", i + 1);
            t.strut1 = (size_t)(urand() * (double)n), t.strut2 = (size_t)(urand() * (double)n);
            t.end1 = urand() < 0.5 ? TSG_TOP : TSG_BASE,
            t.end2 = urand() < 0.5 ? TSG_TOP : TSG_BASE;
            if (t.strut1 == t.strut2 && t.end1 == t.end2)
                continue;
            t.k = stiff * logu(0.1, 10), t.free_length = urand() * 80 * unit;
            t.kind = urand() < 0.3 ? TSG_TIE_CABLE : TSG_TIE_SPRING;
            tsg_model_add_tie(m, &t);
        }
    }
    for (j = 0; j < n; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j;
        l.at = urand() * tsg_model_length(m, j);
        l.force[0] = (urand() - 0.5) * load * stiff * unit * 10;
        l.force[1] = (urand() - 0.5) * load * stiff * unit * 10;
        l.force[2] = -urand() * load * stiff * unit * 10;
        if (urand() < 0.3) {
            l.moment_eps = (urand() - 0.5) * load * stiff * unit * unit * 100;
            l.moment_beta = (urand() - 0.5) * load * stiff * unit * unit * 100;
        }
        tsg_model_add_load(m, &l);
        if (urand() < 0.4)
            tsg_model_fix(m, j, (unsigned)(urand() * 16) & TSG_FIX_ALL);
    }
    if (!prism)
        for (j = 0; j < n; j++)
            tsg_model_fix(m, j, TSG_FIX_A | TSG_FIX_B); /* no rigid drift without a prism */
    p = tsg_problem_alloc(m);
    tsg_problem_set_steps(p, steps);
    if (!prism) {
        double *q = malloc(4 * n * sizeof *q);
        for (j = 0; j < n; j++) {
            q[4 * j] = (urand() - 0.5) * 100 * unit, q[4 * j + 1] = (urand() - 0.5) * 100 * unit;
            q[4 * j + 2] = (urand() - 0.5) * 1.5, q[4 * j + 3] = (urand() - 0.5) * 1.5;
        }
        tsg_problem_start_q(p, q);
        free(q);
    }
    snprintf(desc, len, "n=%zu %s unit=%.2g k=%.2g load=%.2g steps=%zu", n,
             prism ? "prism" : "struts", unit, stiff, load, steps);
    return p;
}

static tsg_problem *random_problem(char *desc, size_t len)
{
    return random_problem_in(desc, len, 1, 1);
}

/* Random problems in random units: each drawn once in its own units and
   once with lengths and forces scaled by independent random factors from
   1e-6 to 1e6, both solved by Newton; every state must converge alike and
   have the same stability class and index (docs/solver.md, "Units").
   Returns the number of problems whose classes differ. */
static size_t unit_invariance(size_t nproblems, size_t *nstates)
{
    size_t i, bad = 0;
    *nstates = 0;
    for (i = 0; i < nproblems; i++) {
        const double us = logu(1e-6, 1e6), uf = logu(1e-6, 1e6);
        const uint64_t seed = test_rng;
        char desc[160], desc2[160];
        tsg_problem *p = random_problem_in(desc, sizeof desc, 1, 1), *q;
        tsg_result *r = NULL, *rq = NULL;
        size_t k, n, differ = 0;
        test_seed(seed); /* the same draws */
        q = random_problem_in(desc2, sizeof desc2, us, uf);
        if (p && q) {
            tsg_problem_options(p)->output |= TSG_OUTPUT_STEPS;
            tsg_problem_options(q)->output |= TSG_OUTPUT_STEPS;
            tsg_solve(p, &r, NULL, 0);
            tsg_solve(q, &rq, NULL, 0);
        }
        if ((r == NULL) != (rq == NULL))
            differ = 1;
        if (r && rq) {
            n = tsg_result_nsteps(r);
            differ |= n != tsg_result_nsteps(rq);
            if (tsg_result_nsteps(rq) < n)
                n = tsg_result_nsteps(rq);
            if (differ)
                printf("#   %zu states / %zu: %s / %s\n", tsg_result_nsteps(r),
                       tsg_result_nsteps(rq), tsg_result_message(r), tsg_result_message(rq));
            for (k = 0; k < n; k++) {
                const tsg_step *a = tsg_result_step(r, k), *b = tsg_result_step(rq, k);
                /* the class of a state that is no equilibrium means nothing */
                if (a->converged != b->converged ||
                    (a->converged &&
                     (a->stab_class != b->stab_class || a->stab_index != b->stab_index))) {
                    if (!differ)
                        printf("#   state %zu: converged %d / %d, %s %zu / %s %zu (residual "
                               "%.3g / %.3g of the scale)\n",
                               k, a->converged, b->converged, tsg_stab_class_name(a->stab_class),
                               a->stab_index, tsg_stab_class_name(b->stab_class), b->stab_index,
                               a->residual_max / a->residual_scale,
                               b->residual_max / b->residual_scale);
                    differ = 1;
                }
                *nstates += (size_t)a->converged;
            }
        }
        if (differ) {
            bad++;
            printf("# units x%.3g (lengths), x%.3g (forces) change the states of: %s\n", us, uf,
                   desc);
        }
        tsg_result_free(r);
        tsg_result_free(rq);
        tsg_problem_free(p);
        tsg_problem_free(q);
    }
    return bad;
}

/* Invariants of one result. */
static void check_result(const tsg_result *r, tsg_status st, const tsg_options *o, const char *desc,
                         size_t *bad, size_t *ok, size_t *noconv)
{
    size_t i, k, n = tsg_model_nstruts(tsg_result_model(r)),
                 nt = tsg_model_nties(tsg_result_model(r));
    int problem = 0, minimiser = tsg_result_method(r) != TSG_METHOD_NEWTON;
    for (i = 1; i < tsg_result_nsteps(r); i++) {
        const tsg_step *s = tsg_result_step(r, i);
        if (!s->converged)
            continue;
        /* a converged state is finite and verified */
        /* the tolerance a state is verified to: Newton's ftol, or for a
           minimiser's state that Newton did not polish, the KKT check's */
        if (!(s->residual_max <=
              (minimiser && !s->polished ? o->kkt_tol : o->ftol) * s->residual_scale))
            problem = 1;
        for (k = 0; k < 4 * n; k++)
            if (!isfinite(s->q[k]))
                problem = 1;
        for (k = 0; k < nt; k++)
            if (!isfinite(s->tie_tension[k]) || !isfinite(s->tie_length[k]))
                problem = 1;
        if (!isfinite(s->pi) || !isfinite(s->newton3_max))
            problem = 1;
    }
    if (st == TSG_OK && tsg_result_status(r) != TSG_OK)
        problem = 1;
    if (problem) {
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        (*bad)++;
        printf("# bad result: %s (%s): last state residual %.3g scale %.3g pi %g n3 %g "
               "constrained %d polished %d method %s\n",
               desc, tsg_result_message(r), s->residual_max, s->residual_scale, s->pi,
               s->newton3_max, s->constrained, s->polished, tsg_method_name(tsg_result_method(r)));
    } else if (st == TSG_OK) {
        (*ok)++;
    } else {
        (*noconv)++;
    }
}

int main(void)
{
    const size_t nproblems = 300;
    size_t i, bad = 0, ok = 0, noconv = 0, nan_json = 0, refused = 0;
    size_t mok[6] = { 0 }, mrun[6] = { 0 };
    double mtime[6] = { 0 }, ntime = 0;
    test_seed(0x243f6a8885a308d3ull);
    for (i = 0; i < nproblems; i++) {
        char desc[160];
        tsg_problem *p = random_problem(desc, sizeof desc);
        tsg_result *r = NULL;
        tsg_status st;
        if (!p) {
            refused++;
            continue;
        }
        {
            double t0 = seconds();
            st = tsg_solve(p, &r, NULL, 0);
            ntime += seconds() - t0;
        }
        if (r) {
            char *buf = NULL;
            size_t len = 0;
            FILE *mem = open_memstream(&buf, &len);
            check_result(r, st, tsg_problem_options(p), desc, &bad, &ok, &noconv);
            tsg_write_json(mem, p, r);
            fclose(mem);
            {
                /* the writer prints null for a non-finite number: the
                   document must parse as JSON (nan and inf do not) */
                cJSON *doc = buf ? cJSON_ParseWithLength(buf, len) : NULL;
                if (!doc)
                    nan_json++;
                cJSON_Delete(doc);
            }
            free(buf);
            tsg_result_free(r);
        } else {
            refused++;
        }
        /* every tenth problem with each minimiser that is built in */
        if (i % 10 == 0) {
            tsg_method ms[] = { TSG_METHOD_SLSQP, TSG_METHOD_MMA, TSG_METHOD_CCSAQ,
                                TSG_METHOD_LBFGS, TSG_METHOD_IPOPT };
            size_t k;
            for (k = 0; k < sizeof ms / sizeof ms[0]; k++) {
                if (!tsg_method_available(ms[k]))
                    continue;
                double t0 = seconds();
                tsg_problem_options(p)->method = ms[k];
                /* bounded in time: a minimiser that needs more says so */
                tsg_problem_options(p)->opt_maxeval = STRESS_MAXEVAL;
                r = NULL;
                st = tsg_solve(p, &r, NULL, 0);
                mtime[k] += seconds() - t0;
                mrun[k]++;
                if (r) {
                    size_t b0 = bad;
                    check_result(r, st, tsg_problem_options(p), desc, &bad, &mok[k], &noconv);
                    if (bad == b0 && st != TSG_OK)
                        noconv--; /* counted apart */
                    tsg_result_free(r);
                }
            }
        }
        tsg_problem_free(p);
    }
    printf("# %zu random problems: Newton converged on %zu, said it did not on %zu, "
           "refused %zu (%.2f s)\n",
           nproblems, ok, noconv, refused, ntime);
    {
        static const char *names[] = { "slsqp", "mma", "ccsaq", "lbfgs", "ipopt" };
        size_t k;
        for (k = 0; k < 5; k++)
            if (mrun[k])
                printf("# %s: converged on %zu of %zu (%.2f s)\n", names[k], mok[k], mrun[k],
                       mtime[k]);
    }
    {
        size_t nstates, differ = unit_invariance(100, &nstates);
        printf("# 100 random problems in random units: %zu converged states compared\n", nstates);
        test_int((long)differ, 0,
                 "random problems in random units (lengths and forces x1e-6 "
                 "to x1e6): the same convergence, class and index at every state");
    }
    test_int((long)bad, 0,
             "random problems: no 'converged' state with a residual above its "
             "tolerance or a non-finite number");
    test_int((long)nan_json, 0, "random problems: no NaN or Inf in the JSON output");
    test_le(0.25 * (double)nproblems, (double)ok,
            "random problems: Newton converges on a good share (at least a quarter)");
    return test_summary("stress");
}
