/* SPDX-License-Identifier: MIT */
/* Minimal test harness in the style of gsl_test_rel: one PASS/FAIL line per
   check showing observed against expected, a summary line, and an exit status
   equal to the number of failures (capped at 255). */
#ifndef TSG_TEST_H
#define TSG_TEST_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int test_passed = 0, test_failed = 0;

static __attribute__((unused)) void test_report(int ok, const char *fmt, va_list ap)
{
    fputs(ok ? "PASS: " : "FAIL: ", stdout);
    vprintf(fmt, ap);
    if (ok)
        test_passed++;
    else
        test_failed++;
}

/* Absolute tolerance: |obs - exp| <= tol. */
static __attribute__((unused)) int test_abs(double obs, double exp, double tol, const char *fmt,
                                            ...) __attribute__((format(printf, 4, 5)));
static __attribute__((unused)) int test_abs(double obs, double exp, double tol, const char *fmt,
                                            ...)
{
    int ok = isfinite(obs) && fabs(obs - exp) <= tol;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed %.10g, expected %.10g, tol %.3g)\n", obs, exp, tol);
    return ok;
}

/* Relative tolerance: |obs - exp| <= tol * max(|exp|, tiny). */
static __attribute__((unused)) int test_rel(double obs, double exp, double tol, const char *fmt,
                                            ...) __attribute__((format(printf, 4, 5)));
static __attribute__((unused)) int test_rel(double obs, double exp, double tol, const char *fmt,
                                            ...)
{
    double ref = fabs(exp) > 1e-300 ? fabs(exp) : 1e-300;
    int ok = isfinite(obs) && fabs(obs - exp) <= tol * ref;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed %.12g, expected %.12g, rel tol %.3g)\n", obs, exp, tol);
    return ok;
}

/* Upper bound: obs <= bound (and finite). */
static __attribute__((unused)) int test_le(double obs, double bound, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static __attribute__((unused)) int test_le(double obs, double bound, const char *fmt, ...)
{
    int ok = isfinite(obs) && obs <= bound;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed %.4g, bound %.4g)\n", obs, bound);
    return ok;
}

/* Lower bound: obs >= bound (and finite): a check that something fails
   or moves when it must. */
static __attribute__((unused)) int test_ge(double obs, double bound, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static __attribute__((unused)) int test_ge(double obs, double bound, const char *fmt, ...)
{
    int ok = isfinite(obs) && obs >= bound;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed %.4g, at least %.4g)\n", obs, bound);
    return ok;
}

/* Integer or boolean equality. */
static __attribute__((unused)) int test_int(long obs, long exp, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static __attribute__((unused)) int test_int(long obs, long exp, const char *fmt, ...)
{
    int ok = obs == exp;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed %ld, expected %ld)\n", obs, exp);
    return ok;
}

/* String equality (NULL equals nothing). */
static __attribute__((unused)) int test_str(const char *obs, const char *exp, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static __attribute__((unused)) int test_str(const char *obs, const char *exp, const char *fmt, ...)
{
    int ok = obs && exp && strcmp(obs, exp) == 0;
    va_list ap;
    va_start(ap, fmt);
    test_report(ok, fmt, ap);
    va_end(ap);
    printf(" (observed \"%s\", expected \"%s\")\n", obs ? obs : "(null)", exp ? exp : "(null)");
    return ok;
}

/* The value of a number printed to some decimals, and one unit in its last
   printed digit into *unit: "73.5888" is 73.5888 with unit 1e-4. */
static __attribute__((unused)) double printed_value(const char *printed, double *unit)
{
    const char *dot = strchr(printed, '.');
    *unit = pow(10.0, -(dot ? (double)strlen(dot + 1) : 0.0));
    return strtod(printed, NULL);
}

/* A thesis number printed to some decimals: |obs - value| <= one unit in
   its last printed digit (docs/model.md erratum 7), e.g. "73.5888" to 1e-4. */
static __attribute__((unused)) int check_printed(double obs, const char *printed, const char *fmt,
                                                 ...) __attribute__((format(printf, 3, 4)));
static __attribute__((unused)) int check_printed(double obs, const char *printed, const char *fmt,
                                                 ...)
{
    double tol, exp = printed_value(printed, &tol);
    char label[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(label, sizeof label, fmt, ap);
    va_end(ap);
    return test_abs(obs, exp, tol * (1 + 1e-9), "%s = %s", label, printed);
}

/* Says that the checks WHAT cannot run in this build, and why: the line
   "SKIP: NAME: WHAT: WHY", NAME as in test_summary() (tests/run.sh lists the
   skipped checks after its summary line; WHAT holds no colon). */
static __attribute__((unused)) void test_skip(const char *name, const char *what, const char *why)
{
    printf("SKIP: %s: %s: %s\n", name, what, why);
}

/* Prints the summary line "# NAME: X passed, Y failed" that tests/run.sh
   adds up, and returns the exit status: the number of failures, capped at
   255. */
static __attribute__((unused)) int test_summary(const char *name)
{
    printf("# %s: %d passed, %d failed\n", name, test_passed, test_failed);
    return test_failed > 255 ? 255 : test_failed;
}

#endif /* TSG_TEST_H */
