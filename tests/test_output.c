/* SPDX-License-Identifier: MIT */
/* Compute only what is asked (tsg_options.output): on every bundled problem
   the states are the same whatever the output list (the list changes what
   is verified, never the solve), items not asked are NaN or not flagged as
   computed, and the class from the inertia of the gauged Hessian (what the
   states before the last get) equals the class from the eigenvalues of the
   projected Hessian (Sylvester's law of inertia: the rigid tangents are null
   vectors of the Hessian at an equilibrium). */
#include <math.h>
#include <string.h>

#include "test_util.h"

static const char *const problems[] = {
    "problems/section2_5.json",   "problems/example1.json",    "problems/example2.json",
    "problems/example3.json",     "problems/cable_slack.json", "problems/slack_lateral.json",
    "problems/ground_strut.json", "problems/slots.json",
};

static tsg_result *solve_with(tsg_problem *p, unsigned output)
{
    tsg_result *r = NULL;
    tsg_problem_options(p)->output = output;
    tsg_solve(p, &r, NULL, 0);
    return r;
}

int main(void)
{
    size_t k;
    for (k = 0; k < sizeof problems / sizeof problems[0]; k++) {
        tsg_problem *p = load(problems[k]);
        tsg_result *all, *core, *report;
        size_t i, ns, j, nq;
        double dq = 0;
        int same_class = 1, core_nan = 1, report_ok = 1;
        if (!p)
            continue;
        nq = 4 * tsg_model_nstruts(tsg_problem_model_const(p));
        all = solve_with(p, TSG_OUTPUT_ALL);
        core = solve_with(p, 0);
        report = solve_with(p, TSG_OUTPUT_ALL & ~(unsigned)(TSG_OUTPUT_STEPS | TSG_OUTPUT_PLUCKER));
        if (!all || !core || !report) {
            test_int(0, 1, "%s: solved with every output list", problems[k]);
            tsg_result_free(all);
            tsg_result_free(core);
            tsg_result_free(report);
            tsg_problem_free(p);
            continue;
        }
        ns = tsg_result_nsteps(all);
        test_int((long)tsg_result_nsteps(core), (long)ns,
                 "%s: as many states with output none as with all", problems[k]);
        test_int((long)tsg_result_status(core), (long)tsg_result_status(all),
                 "%s: the same status with output none as with all", problems[k]);
        for (i = 0; i < ns && i < tsg_result_nsteps(core); i++) {
            const tsg_step *a = tsg_result_step(all, i), *c = tsg_result_step(core, i);
            const tsg_step *rp = tsg_result_step(report, i);
            for (j = 0; j < nq; j++)
                dq = fmax(dq, fabs(a->q[j] - c->q[j]));
            /* core: nothing beyond it */
            core_nan &= c->computed == 0 && isnan(c->newton3_max) && isnan(c->strut_distance) &&
                        c->stab_class == TSG_STAB_UNKNOWN && c->neig == 0 &&
                        (tsg_model_nties(tsg_result_model(core)) == 0 || c->plucker[0] == 0);
            /* the default report's list: the last state in full but the
               Pluecker coordinates, the class alone before it */
            if (i + 1 < tsg_result_nsteps(report) && rp->converged)
                /* a constrained state's class comes from its eigenvalues */
                report_ok &= rp->constrained
                                 ? rp->computed == (TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES)
                                 : rp->computed == TSG_OUTPUT_STABILITY && rp->neig == 0;
            else if (i + 1 == tsg_result_nsteps(report))
                report_ok &=
                    rp->computed ==
                    (TSG_OUTPUT_ALL & ~(unsigned)(TSG_OUTPUT_STEPS | TSG_OUTPUT_PLUCKER |
                                                  TSG_OUTPUT_EVENTS | TSG_OUTPUT_COMPARISON));
            /* the inertia's class against the eigenvalues' (unconstrained
               converged states; a constrained one always uses eigenvalues) */
            if (a->converged && !a->constrained && rp->computed == TSG_OUTPUT_STABILITY &&
                (a->stab_class != rp->stab_class || a->stab_index != rp->stab_index)) {
                same_class = 0;
                printf("  state %zu: eigenvalues say %s %zu, inertia says %s %zu\n", i,
                       tsg_stab_class_name(a->stab_class), a->stab_index,
                       tsg_stab_class_name(rp->stab_class), rp->stab_index);
            }
        }
        /* the verification reads the state, never writes it: bit for bit */
        test_abs(dq, 0, 0, "%s: the same states with output none as with all (max |dq|)",
                 problems[k]);
        test_int(core_nan, 1, "%s: output none computes nothing beyond the core", problems[k]);
        test_int(report_ok, 1,
                 "%s: the report's list: the class before the last state, the "
                 "rest at the last",
                 problems[k]);
        test_int(same_class, 1, "%s: class and index from the inertia = from the eigenvalues",
                 problems[k]);
        tsg_result_free(all);
        tsg_result_free(core);
        tsg_result_free(report);
        tsg_problem_free(p);
    }
    {
        /* a path that stops (one Newton iteration per step is too few):
           its last state, stored thin while it was a state before the last,
           has its bases and tops after all (tsg_model_points), and the
           states before it have none */
        tsg_problem *p = load("problems/example1.json");
        tsg_result *r = NULL;
        if (p) {
            tsg_problem_options(p)->max_iter = 1;
            tsg_problem_options(p)->output = TSG_OUTPUT_STABILITY;
            tsg_solve(p, &r, NULL, 0);
        }
        if (r) {
            const size_t ns = tsg_result_nsteps(r), n = 3;
            const tsg_step *last = tsg_result_step(r, ns - 1);
            double E[9], A[9], d = 0;
            size_t c;
            test_int(tsg_result_status(r), TSG_ENOCONV, "Example 1 with max_iter 1 stops");
            test_int(last->E != NULL && last->lv != NULL, 1,
                     "  its last state has its bases, tops and loads");
            if (last->E) {
                tsg_model_points(tsg_result_model(r), last->q, E, A);
                for (c = 0; c < 3 * n; c++)
                    d = fmax(d, fmax(fabs(E[c] - last->E[c]), fabs(A[c] - last->A[c])));
                test_abs(d, 0, 0, "  equal to tsg_model_points of its q");
            }
            test_int(ns >= 2 && tsg_result_step(r, 0)->E == NULL, 1,
                     "  the start state, before it, keeps none");
        }
        tsg_result_free(r);
        tsg_problem_free(p);
    }
    {
        /* names and bits */
        unsigned bit;
        int ok = 1;
        for (bit = 1; bit < TSG_OUTPUT_ALL; bit <<= 1)
            ok &= tsg_output_from_name(tsg_output_name(bit)) == bit;
        test_int(ok, 1, "every output bit round-trips through its name");
        test_int((long)tsg_output_from_name("eigenvalue"), 0, "no output called \"eigenvalue\"");
        test_int(tsg_output_name(3) == NULL, 1, "two bits have no single name");
    }
    return test_summary("output");
}
