/* SPDX-License-Identifier: MIT */
/* Benchmark (not a test): every backend on every bundled problem -- the
   median in-process time of the whole load path (verification included) over
   R runs, the final state's relative residual (with the constraint forces for
   a constrained state) and, where Newton reaches the same load, the largest
   difference of a base or top from Newton's final state.
   Usage: bench_backends R PROBLEM... */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tsg.h"
#include "bench_util.h"

int main(int argc, char **argv)
{
    static const tsg_method methods[] = { TSG_METHOD_NEWTON, TSG_METHOD_SLSQP, TSG_METHOD_MMA,
                                          TSG_METHOD_CCSAQ,  TSG_METHOD_LBFGS, TSG_METHOD_IPOPT };
    int reps, k, i;
    size_t mi;
    double *t;
    if (argc < 3) {
        fprintf(stderr, "usage: bench_backends REPS PROBLEM...\n");
        return 2;
    }
    reps = atoi(argv[1]) > 0 ? atoi(argv[1]) : 1;
    t = malloc((size_t)reps * sizeof *t);
    printf("%-26s %-7s %-14s %12s %12s %14s\n", "problem", "method", "status", "median_ms",
           "rel_residual", "vs_newton");
    for (k = 2; k < argc; k++) {
        FILE *f = fopen(argv[k], "r");
        tsg_problem *p = NULL;
        char err[TSG_MESSAGE_MAX] = "";
        tsg_result *ref = NULL;
        tsg_method own;
        if (!f || tsg_read_problem(f, argv[k], &p, err, sizeof err) != TSG_OK) {
            fprintf(stderr, "bench_backends: cannot read %s\n", argv[k]);
            if (f)
                fclose(f);
            continue;
        }
        fclose(f);
        own = tsg_problem_options(p)->method;
        {
            unsigned cons = tsg_problem_options(p)->constraints;
            tsg_problem_options(p)->method = TSG_METHOD_NEWTON;
            tsg_problem_options(p)->constraints = 0;
            if (tsg_solve(p, &ref, NULL, 0) != TSG_OK) {
                tsg_result_free(ref);
                ref = NULL;
            }
            tsg_problem_options(p)->constraints = cons;
        }
        for (mi = 0; mi < sizeof methods / sizeof methods[0]; mi++) {
            tsg_result *r = NULL;
            tsg_status st = TSG_OK;
            const tsg_step *s;
            double diff = NAN, med;
            if (!tsg_method_available(methods[mi]))
                continue;
            tsg_problem_options(p)->method = methods[mi];
            for (i = 0; i < reps; i++) {
                double t0 = now();
                tsg_result_free(r);
                r = NULL;
                st = tsg_solve(p, &r, NULL, 0);
                t[i] = now() - t0;
            }
            med = median(t, reps);
            if (!r) {
                printf("%-26s %-7s %-14s %12.3f %12s %14s\n", argv[k], tsg_method_name(methods[mi]),
                       "refused", 1e3 * med, "-", "-");
                continue;
            }
            s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
            if (ref && st == TSG_OK) {
                const tsg_step *b = tsg_result_step(ref, tsg_result_nsteps(ref) - 1);
                size_t j;
                diff = 0;
                for (j = 0; j < 3 * tsg_model_nstruts(tsg_problem_model(p)); j++)
                    diff = fmax(diff, fmax(fabs(s->E[j] - b->E[j]), fabs(s->A[j] - b->A[j])));
            }
            printf("%-26s %-7s %-14s %12.3f %12.2e %14.3g\n", argv[k], tsg_method_name(methods[mi]),
                   st == TSG_OK ? "converged" : "not converged", 1e3 * med,
                   s->residual_max / s->residual_scale, diff);
            tsg_result_free(r);
        }
        tsg_problem_options(p)->method = own;
        tsg_result_free(ref);
        tsg_problem_free(p);
    }
    free(t);
    return 0;
}
