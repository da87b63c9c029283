/* Benchmark (not a test): the median in-process time of the whole load path
   of each problem given (read once, solved R times), for three output lists
   (tsg_options.output): all_us verifies every state in full (what solve
   --json computes; of which solve_us in the solver and verify_us verifying),
   report_us computes what the default report of `tensegrity solve` shows
   (the last state in full but for the Pluecker coordinates, the class of the
   others), core_us only the core (residuals, ties, Pi); then the
   median whole-process time of `tensegrity solve PROBLEM` (spawned R times,
   output to /dev/null), and the median time of the continuation of
   `tensegrity path` over the same load with its events.  Usage: bench_path TENSEGRITY R PROBLEM... */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tsg.h"
#include "bench_util.h"

extern char **environ;

static int spawn_once(const char *exe, const char *problem)
{
    posix_spawn_file_actions_t fa;
    char *argv[4];
    pid_t pid;
    int status = 0;
    argv[0] = (char *)exe, argv[1] = "solve", argv[2] = (char *)problem, argv[3] = NULL;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid, exe, &fa, NULL, argv, environ) != 0)
        return -1;
    posix_spawn_file_actions_destroy(&fa);
    waitpid(pid, &status, 0);
    return status;
}

/* The median time of tsg_solve on p over reps runs (t: reps doubles of
   scratch). */
static double time_solve(const tsg_problem *p, int reps, double *t)
{
    int i;
    for (i = 0; i < reps; i++) {
        tsg_result *r = NULL;
        double t0 = now();
        tsg_solve(p, &r, NULL, 0);
        t[i] = now() - t0;
        tsg_result_free(r);
    }
    return median(t, reps);
}

int main(int argc, char **argv)
{
    int reps, i, k;
    double *t;
    if (argc < 4) {
        fprintf(stderr, "usage: bench_path TENSEGRITY REPS PROBLEM...\n");
        return 2;
    }
    reps = atoi(argv[2]);
    if (reps < 1)
        reps = 1;
    t = malloc((size_t)reps * sizeof *t);
    printf("%-26s %6s %9s %9s %9s %9s %9s %11s %10s %14s %7s\n", "problem", "steps", "all_us",
           "solve_us", "verify_us", "report_us", "core_us", "process_ms", "newton_its",
           "continuation_us", "events");
    for (k = 3; k < argc; k++) {
        FILE *f = fopen(argv[k], "r");
        tsg_problem *p = NULL;
        tsg_error err;
        tsg_result *r = NULL;
        double inproc, proc, cont, *tv = malloc((size_t)reps * sizeof *tv), *ts;
        double report_us, core_us;
        long its = 0;
        size_t s;
        if (!f || tsg_read_problem(f, argv[k], &p, &err) != TSG_OK) {
            fprintf(stderr, "bench_path: cannot read %s\n", argv[k]);
            if (f)
                fclose(f);
            continue;
        }
        fclose(f);
        ts = malloc((size_t)reps * sizeof *ts);
        tsg_problem_options(p)->output = TSG_OUTPUT_ALL & ~(unsigned)(TSG_OUTPUT_PLUCKER |
                                                                       TSG_OUTPUT_STEPS);
        report_us = 1e6 * time_solve(p, reps, t);
        tsg_problem_options(p)->output = 0;
        core_us = 1e6 * time_solve(p, reps, t);
        tsg_problem_options(p)->output = TSG_OUTPUT_ALL;
        for (i = 0; i < reps; i++) {
            double t0 = now();
            tsg_solve(p, &r, NULL, 0);
            t[i] = now() - t0;
            tsg_result_timing(r, &ts[i], &tv[i]);
            if (i < reps - 1)
                tsg_result_free(r);
        }
        inproc = median(t, reps);
        for (s = 0; s < tsg_result_nsteps(r); s++)
            its += tsg_result_step(r, s)->iterations;
        for (i = 0; i < reps; i++) {
            double t0 = now();
            spawn_once(argv[1], argv[k]);
            t[i] = now() - t0;
        }
        proc = median(t, reps);
        /* the continuation of tsg_path over the same load, events included */
        {
            tsg_path_options po;
            tsg_path_result *pr = NULL;
            size_t nev = 0;
            tsg_path_options_default(&po);
            for (i = 0; i < reps; i++) {
                double t0 = now();
                tsg_path(p, &po, &pr, NULL, 0);
                t[i] = now() - t0;
                nev = pr ? tsg_path_nevents(pr) : 0;
                tsg_path_result_free(pr);
                pr = NULL;
            }
            cont = pr ? 0 : median(t, reps);
            printf("%-26s %6zu %9.1f %9.1f %9.1f %9.1f %9.1f %11.3f %10ld %14.1f %7zu\n",
                   argv[k], tsg_problem_steps(p), 1e6 * inproc, 1e6 * median(ts, reps),
                   1e6 * median(tv, reps), report_us, core_us, 1e3 * proc, its, 1e6 * cont,
                   nev);
        }
        free(ts);
        free(tv);
        tsg_result_free(r);
        tsg_problem_free(p);
    }
    free(t);
    return 0;
}
