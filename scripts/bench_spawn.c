/* SPDX-License-Identifier: MIT */
/* Benchmark helper (not a test): whole-process times of two commands in
   interleaved pairs, A B A B ..., so that a drift of the shared machine's
   speed falls on both alike.  Each run is started with posix_spawn, its
   output sent to /dev/null; its wall time is the monotonic clock around
   spawn and wait, its CPU time (user + system) and peak resident memory the
   kernel's accounting of the finished child (wait4).  Prints, per command,
   the median, minimum and maximum of each, and the median and range of the
   pairwise ratio A/B of wall and CPU times.

     bench_spawn RUNS WARMUP LABEL -- COMMAND_A ... -- COMMAND_B ...

   One line: LABEL, then for A and for B wall median/min/max (ms), CPU
   median (ms), peak median (MB), then the wall ratio median/min/max and
   the CPU ratio median. */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench_util.h"

extern char **environ;

/* One run of argv: wall, CPU seconds, peak MB; returns its exit status or
   -1 if it could not be started. */
static int run(char **argv, double *wall, double *cpu_s, double *peak)
{
    posix_spawn_file_actions_t fa;
    struct rusage ru;
    pid_t pid;
    int status = 0;
    double t0;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    t0 = now();
    if (posix_spawn(&pid, argv[0], &fa, NULL, argv, environ) != 0) {
        posix_spawn_file_actions_destroy(&fa);
        return -1;
    }
    posix_spawn_file_actions_destroy(&fa);
    if (wait4(pid, &status, 0, &ru) != pid)
        return -1;
    *wall = now() - t0;
    *cpu_s = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
             (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    *peak = (double)ru.ru_maxrss / 1024;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

int main(int argc, char **argv)
{
    char **cmd[2] = { NULL, NULL };
    double *v[2][3], *ratio, *cratio, lo, hi, mid;
    int runs, warm, i, k, a, bad = 0;
    if (argc < 7 || strcmp(argv[4], "--")) {
        fprintf(stderr, "usage: bench_spawn RUNS WARMUP LABEL -- COMMAND_A ... -- COMMAND_B ...\n");
        return 2;
    }
    runs = atoi(argv[1]), warm = atoi(argv[2]);
    if (runs < 1)
        runs = 1;
    cmd[0] = argv + 5;
    for (a = 5; a < argc; a++)
        if (!strcmp(argv[a], "--")) {
            argv[a] = NULL;
            cmd[1] = argv + a + 1;
            break;
        }
    if (!cmd[1] || !cmd[1][0] || !cmd[0][0]) {
        fprintf(stderr, "bench_spawn: two commands are needed\n");
        return 2;
    }
    for (k = 0; k < 2; k++)
        for (i = 0; i < 3; i++)
            v[k][i] = malloc((size_t)runs * sizeof(double));
    ratio = malloc((size_t)runs * sizeof *ratio);
    cratio = malloc((size_t)runs * sizeof *cratio);
    if (!ratio || !cratio)
        return 2;
    for (i = -warm; i < runs; i++)
        for (k = 0; k < 2; k++) {
            double w = 0, c = 0, p = 0;
            int rc = run(cmd[k], &w, &c, &p);
            if (rc < 0 || rc >= 2)
                bad = 1; /* 0 converged, 1 not converged: both measured */
            if (i >= 0)
                v[k][0][i] = w, v[k][1][i] = c, v[k][2][i] = p;
        }
    for (i = 0; i < runs; i++) {
        ratio[i] = v[0][0][i] / v[1][0][i];
        cratio[i] = v[0][1][i] / v[1][1][i];
    }
    printf("%s", argv[3]);
    for (k = 0; k < 2; k++) {
        double mn, mx, med = median_range(v[k][0], runs, &mn, &mx);
        printf("  %.3f %.3f %.3f %.3f %.1f", 1e3 * med, 1e3 * mn, 1e3 * mx,
               1e3 * median(v[k][1], runs), median(v[k][2], runs));
    }
    mid = median_range(ratio, runs, &lo, &hi);
    printf("  %.2f %.2f %.2f %.2f%s\n", mid, lo, hi, median(cratio, runs),
           bad ? "  (a run failed)" : "");
    return bad;
}
