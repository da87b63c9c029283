/* Timing helpers shared by the benchmarks in scripts/ (not part of the
   library): a monotonic clock and the median of repeated runs. */
#ifndef TSG_BENCH_UTIL_H
#define TSG_BENCH_UTIL_H

#include <stdlib.h>
#include <time.h>

/* Seconds on the monotonic clock. */
static __attribute__((unused)) double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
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

#endif /* TSG_BENCH_UTIL_H */
