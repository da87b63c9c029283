/* SPDX-License-Identifier: MIT */
/* Benchmark (not a test): the median in-process time of the whole load path
   of each problem given (read once, solved R times; the problems and lists
   taken in turn, round by round), for three output lists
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

/* Runs `exe solve problem`, or `exe --version` if problem is NULL (the
   start-up and exit alone), with its output to /dev/null. */
static int spawn_once(const char *exe, const char *problem)
{
    posix_spawn_file_actions_t fa;
    char *argv[4];
    pid_t pid;
    int status = 0;
    argv[0] = (char *)exe, argv[1] = "solve", argv[2] = (char *)problem, argv[3] = NULL;
    if (!problem)
        argv[1] = "--version", argv[2] = NULL;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    if (posix_spawn(&pid, exe, &fa, NULL, argv, environ) != 0)
        return -1;
    posix_spawn_file_actions_destroy(&fa);
    waitpid(pid, &status, 0);
    return status;
}

/* One timed run of tsg_solve on p with the output list `output`; *its
   receives the Newton iterations of the path, *ts and *tv (if not NULL)
   the result's own solve and verify times. */
static double solve_once(tsg_problem *p, unsigned output, long *its, double *ts, double *tv)
{
    tsg_result *r = NULL;
    double t0, t;
    size_t s;
    tsg_problem_options(p)->output = output;
    t0 = now();
    tsg_solve(p, &r, NULL, 0);
    t = now() - t0;
    if (its)
        for (*its = 0, s = 0; r && s < tsg_result_nsteps(r); s++)
            *its += tsg_result_step(r, s)->iterations;
    if (ts && tv && r)
        tsg_result_timing(r, ts, tv);
    tsg_result_free(r);
    return t;
}

/* The columns of one problem, reps samples each. */
enum { C_ALL, C_SOLVE, C_VERIFY, C_REPORT, C_CORE, C_PROC, C_CONT, NCOL };

int main(int argc, char **argv)
{
    const unsigned report = TSG_OUTPUT_ALL & ~(unsigned)(TSG_OUTPUT_PLUCKER | TSG_OUTPUT_STEPS);
    int reps, i, k, np;
    tsg_problem **pb;
    double *t, *base;
    long *its;
    size_t *nev;
    int *cont_ok;
    if (argc < 4) {
        fprintf(stderr, "usage: bench_path TENSEGRITY REPS PROBLEM...\n");
        return 2;
    }
    reps = atoi(argv[2]);
    if (reps < 1)
        reps = 1;
    np = argc - 3;
    pb = calloc((size_t)np, sizeof *pb);
    its = calloc((size_t)np, sizeof *its);
    nev = calloc((size_t)np, sizeof *nev);
    cont_ok = calloc((size_t)np, sizeof *cont_ok);
    /* t[(k * NCOL + c) * reps + i]: problem k, column c, round i */
    t = malloc((size_t)np * NCOL * (size_t)reps * sizeof *t);
    base = malloc((size_t)reps * sizeof *base);
    if (!pb || !its || !nev || !cont_ok || !t || !base)
        return 1;
    for (k = 0; k < np; k++) {
        FILE *f = fopen(argv[3 + k], "r");
        char err[TSG_MESSAGE_MAX] = "";
        if (!f || tsg_read_problem(f, argv[3 + k], &pb[k], err, sizeof err) != TSG_OK) {
            fprintf(stderr, "bench_path: cannot read %s\n", argv[3 + k]);
            pb[k] = NULL;
        }
        if (f)
            fclose(f);
        cont_ok[k] = 1;
    }
    /* round by round, every problem and output list in turn: the slow
       spells of a shared machine fall on all of them alike */
    for (i = 0; i < reps; i++) {
        double tb = now();
        spawn_once(argv[1], NULL);
        base[i] = now() - tb;
        for (k = 0; k < np; k++) {
            double *tk = t + (size_t)k * NCOL * (size_t)reps;
            if (!pb[k])
                continue;
            tsg_problem_options(pb[k])->output = TSG_OUTPUT_ALL;
            {
                double t0 = now();
                spawn_once(argv[1], argv[3 + k]);
                tk[C_PROC * reps + i] = now() - t0;
            }
            /* the continuation of tsg_path over the same load, events
               included */
            {
                tsg_path_options po;
                tsg_path_result *pr = NULL;
                double t0;
                tsg_path_options_default(&po);
                t0 = now();
                tsg_path(pb[k], &po, &pr, NULL, 0);
                tk[C_CONT * reps + i] = now() - t0;
                nev[k] = pr ? tsg_path_nevents(pr) : 0;
                cont_ok[k] &= pr != NULL;
                tsg_path_result_free(pr);
            }
            /* the solves in a warm process, as a program that solves more
               than one problem runs them: one untimed run first */
            solve_once(pb[k], report, NULL, NULL, NULL);
            tk[C_REPORT * reps + i] = solve_once(pb[k], report, NULL, NULL, NULL);
            tk[C_CORE * reps + i] = solve_once(pb[k], 0, NULL, NULL, NULL);
            tk[C_ALL * reps + i] = solve_once(pb[k], TSG_OUTPUT_ALL, &its[k],
                                              &tk[C_SOLVE * reps + i], &tk[C_VERIFY * reps + i]);
        }
    }
    printf("%-26s %6s %9s %9s %9s %9s %9s %11s %10s %14s %7s\n", "problem", "steps", "all_us",
           "solve_us", "verify_us", "report_us", "core_us", "process_ms", "newton_its",
           "continuation_us", "events");
    for (k = 0; k < np; k++) {
        double *tk = t + (size_t)k * NCOL * (size_t)reps, m[NCOL];
        int c;
        if (!pb[k])
            continue;
        for (c = 0; c < NCOL; c++)
            m[c] = median(tk + c * reps, reps);
        char cont[32] = "-"; /* "-": tsg_path refused the problem */
        if (cont_ok[k])
            snprintf(cont, sizeof cont, "%.1f", 1e6 * m[C_CONT]);
        printf("%-26s %6zu %9.1f %9.1f %9.1f %9.1f %9.1f %11.3f %10ld %14s %7zu\n", argv[3 + k],
               tsg_problem_steps(pb[k]), 1e6 * m[C_ALL], 1e6 * m[C_SOLVE], 1e6 * m[C_VERIFY],
               1e6 * m[C_REPORT], 1e6 * m[C_CORE], 1e3 * m[C_PROC], its[k], cont, nev[k]);
        tsg_problem_free(pb[k]);
    }
    printf("# the start-up and exit of the process alone (tensegrity --version): %.3f ms\n",
           1e3 * median(base, reps));
    free(base);
    free(pb);
    free(its);
    free(nev);
    free(cont_ok);
    free(t);
    return 0;
}
