/* SPDX-License-Identifier: MIT */
/* Measuring helpers shared by the benchmarks in scripts/ (not part of the
   library, and free of it: scripts/ref_prism.c includes it too): the wall
   clock and the process's CPU time, the median (and range) of repeated
   runs, and the peak resident memory of the process. */
#ifndef TSG_BENCH_UTIL_H
#define TSG_BENCH_UTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

/* Seconds on the monotonic clock (wall time). */
static __attribute__((unused)) double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Seconds of CPU time of the process (every thread).  On a shared machine
   the fairer figure: it leaves out the time the process waited for a
   core. */
static __attribute__((unused)) double cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* qsort() order of doubles, ascending. */
static __attribute__((unused)) int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of v[0..n) (n >= 1); sorts v. */
static __attribute__((unused)) double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Median of v[0..n) (n >= 1), its least and its largest value into *lo and
   *hi; sorts v. */
static __attribute__((unused)) double median_range(double *v, int n, double *lo, double *hi)
{
    double m = median(v, n);
    *lo = v[0], *hi = v[n - 1];
    return m;
}

/* Peak resident memory of this process so far, MB: VmHWM of
   /proc/self/status, or getrusage's ru_maxrss where that is absent. */
static __attribute__((unused)) double peak_mb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = -1;
    if (f) {
        while (fgets(line, sizeof line, f))
            if (sscanf(line, "VmHWM: %lf", &kb) == 1)
                break;
        fclose(f);
    }
    if (kb < 0) {
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        kb = (double)ru.ru_maxrss;
    }
    return kb / 1024;
}

#endif /* TSG_BENCH_UTIL_H */
