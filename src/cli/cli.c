/* SPDX-License-Identifier: MIT */
/* The helpers the commands share (src/cli/cli.h): the exit-code map, the
   messages, the number options, the input files and the stop signals. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"

/* ------------------------------------------------------------- exit codes */

int exit_code(tsg_status st)
{
    switch (st) {
    case TSG_OK: return EXIT_CONVERGED;
    case TSG_ENOCONV:
    case TSG_ESINGULAR:
    case TSG_EDOMAIN: return EXIT_NOCONV;
    case TSG_EIO:
    case TSG_EBACKEND: return EXIT_USAGE;
    case TSG_EINVAL:
    case TSG_EPARSE: return EXIT_PROBLEM;
    default: return EXIT_INTERNAL;
    }
}

int exit_written(tsg_status st)
{
    return st == TSG_OK ? EXIT_CONVERGED : EXIT_NOCONV;
}

int exit_write_failed(tsg_status st)
{
    return st == TSG_EIO ? EXIT_USAGE : EXIT_INTERNAL;
}

/* --------------------------------------------------------------- messages */

/* Writes the message to stderr as one line "tensegrity: [CMD: ]MESSAGE"
   without the newline: control characters in it (a newline in a file
   name) are escaped, \n as "\\n" and others as "\\xHH", so that every
   message stays on its line. */
static void say_line(const char *cmd, const char *fmt, va_list ap)
{
    char buf[4096];
    const unsigned char *c;
    vsnprintf(buf, sizeof buf, fmt, ap);
    fputs("tensegrity: ", stderr);
    if (cmd)
        fprintf(stderr, "%s: ", cmd);
    for (c = (const unsigned char *)buf; *c; c++) {
        if (*c == '\n')
            fputs("\\n", stderr);
        else if (*c == '\t')
            fputs("\\t", stderr);
        else if (*c < 0x20 || *c == 0x7F)
            fprintf(stderr, "\\x%02X", *c);
        else
            fputc(*c, stderr);
    }
}

void error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say_line(NULL, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say_line(cmd, fmt, ap);
    va_end(ap);
    if (cmd)
        fprintf(stderr, "\nTry 'tensegrity %s --help'.\n", cmd);
    else
        fputs("\nTry 'tensegrity --help'.\n", stderr);
    return EXIT_USAGE;
}

int unknown_method(const char *name)
{
    error("unknown method '%s'; known methods: %s", name, tsg_method_list());
    return EXIT_USAGE;
}

/* ---------------------------------------------------------- number options */

/* A whole number: digits only (strtoull's leading blanks aside), no sign;
   with spec->suffix a last k, M or G multiplies it by 1024, 1024^2 or
   1024^3.  0 if arg is not one in the range. */
static int read_whole(const char *arg, const number_spec *spec, unsigned long long *out)
{
    unsigned long long v, scale = 1;
    char *end;
    errno = 0;
    v = strtoull(arg, &end, 10);
    if (spec->suffix && end != arg && end[0] && !end[1]) {
        scale = end[0] == 'k'   ? 1ull << 10
                : end[0] == 'M' ? 1ull << 20
                : end[0] == 'G' ? 1ull << 30
                                : 0;
        if (scale)
            end++;
    }
    if (!arg[0] || *end || errno || arg[0] == '-' || arg[0] == '+' || !scale ||
        v > spec->wmax / scale || v * scale < spec->wmin)
        return 0;
    *out = v * scale;
    return 1;
}

/* spec->count finite numbers in [min, max] (or (min, max]), separated by
   commas.  0 if arg is not that. */
static int read_reals(const char *arg, const number_spec *spec, double *out)
{
    const char *s = arg;
    size_t k;
    for (k = 0; k < spec->count; k++) {
        char *end;
        double v = strtod(s, &end);
        if (end == s || !isfinite(v) || (k + 1 < spec->count ? *end != ',' : *end != '\0') ||
            v < spec->min || v > spec->max || (spec->above_min && v == spec->min))
            return 0;
        out[k] = v;
        s = end + 1;
    }
    return 1;
}

int parse_number(const char *cmd, const char *opt, const char *arg, const number_spec *spec,
                 unsigned long long *whole, double *real)
{
    if (spec->whole ? read_whole(arg, spec, whole) : read_reals(arg, spec, real))
        return 0;
    if (spec->expected)
        return usage_error(cmd, "%s: expected %s, got '%s'", opt, spec->expected, arg);
    if (spec->whole && spec->wmax > 1000000000000ull)
        return usage_error(cmd, "%s: expected a whole number >= %llu, got '%s'", opt, spec->wmin,
                           arg);
    if (spec->whole)
        return usage_error(cmd, "%s: expected a whole number from %llu to %llu, got '%s'", opt,
                           spec->wmin, spec->wmax, arg);
    return usage_error(cmd, "%s: expected a number %s %.17g, got '%s'", opt,
                       spec->above_min ? ">" : ">=", spec->min, arg);
}

int parse_limit(const char *opt, const char *arg, size_t *out)
{
    static const number_spec limit = {
        .whole = 1,
        .wmin = 1,
        .wmax = SIZE_MAX,
        .suffix = 1,
        .expected = "a whole number >= 1 (a suffix k, M or G multiplies it by 1024, 1024^2 or "
                    "1024^3)"
    };
    unsigned long long v = 0;
    int rc = parse_number(NULL, opt, arg, &limit, &v, NULL);
    if (rc == 0)
        *out = (size_t)v;
    return rc;
}

/* ------------------------------------------------------------------- input */

double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

int read_input(const char *path, size_t max_bytes, char **text, size_t *len)
{
    int is_stdin = strcmp(path, "-") == 0;
    FILE *in = is_stdin ? stdin : fopen(path, "rb");
    size_t cap = 1 << 16, n = 0, got;
    size_t most = max_bytes < SIZE_MAX - 1 ? max_bytes + 1 : SIZE_MAX - 1;
    char *buf;
    *text = NULL;
    *len = 0;
    if (!in) {
        error("%s: %s", path, strerror(errno));
        return EXIT_USAGE;
    }
    buf = malloc(cap + 1);
    while (buf && n < most && (got = fread(buf + n, 1, (cap < most ? cap : most) - n, in)) > 0) {
        n += got;
        if (n == cap && cap < most) {
            char *nb = cap <= SIZE_MAX / 2 - 1 ? realloc(buf, 2 * cap + 1) : NULL;
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    if (buf && ferror(in)) {
        error("%s: cannot read the file: %s", path, strerror(errno));
        free(buf);
        if (!is_stdin)
            fclose(in);
        return EXIT_USAGE;
    }
    if (!is_stdin)
        fclose(in);
    if (!buf) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return -1;
}

/* A CSV table a problem names (tsg_table_opener; arg: the problem's path):
   a relative path is taken from the problem file's folder (the working
   folder for standard input), an absolute one as it is. */
static FILE *open_table(void *arg, const char *path, char *msg, size_t msglen)
{
    const char *problem = arg, *slash = strrchr(problem, '/');
    const size_t dir =
        path[0] != '/' && slash && strcmp(problem, "-") != 0 ? (size_t)(slash - problem) + 1 : 0;
    char *full = malloc(dir + strlen(path) + 1);
    FILE *f;
    if (!full) {
        snprintf(msg, msglen, "%s", tsg_strerror(TSG_ENOMEM));
        return NULL;
    }
    memcpy(full, problem, dir);
    strcpy(full + dir, path);
    f = fopen(full, "r");
    if (!f)
        snprintf(msg, msglen, "%s: %s", full, strerror(errno));
    free(full);
    return f;
}

static void close_table(void *arg, FILE *table)
{
    (void)arg;
    fclose(table);
}

int parse_problem(const char *path, const char *text, size_t len, const tsg_read_limits *limits,
                  tsg_problem **out)
{
    char err[TSG_MESSAGE_MAX] = "";
    tsg_table_opener tables;
    tsg_status st;
    memset(err, 0, sizeof err);
    tables.open = open_table, tables.close = close_table, tables.arg = (void *)path;
    st = tsg_read_problem_tables(text, len, strcmp(path, "-") == 0 ? "<stdin>" : path, limits,
                                 &tables, out, err, sizeof err);
    if (st == TSG_OK)
        return -1;
    error("%s", err[0] ? err : tsg_strerror(st));
    return exit_code(st);
}

int read_problem(const char *path, const tsg_read_limits *limits, tsg_problem **out)
{
    char *text;
    size_t len;
    int rc = read_input(path, limits->max_bytes, &text, &len);
    if (rc < 0)
        rc = parse_problem(path, text, len, limits, out);
    free(text);
    return rc;
}

int refuse_follower(const char *file, const tsg_problem *p, const char *command)
{
    if (tsg_model_nfollower(tsg_problem_model_const(p)) == 0)
        return -1;
    error("%s: %s cannot solve a follower load (turning_force \"follow\": \"continuous\"): "
          "it has no potential; use tensegrity path",
          file, command);
    return EXIT_USAGE;
}

/* ------------------------------------------------------------ stop signals */

static volatile sig_atomic_t interrupted = 0;

static void on_stop_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

static const int stop_signals[] = { SIGINT, SIGTERM, SIGHUP, SIGUSR1 };
#define NSTOP (sizeof stop_signals / sizeof stop_signals[0])

void stop_signals_catch(stop_handlers *saved)
{
    struct sigaction sa;
    size_t k;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = (int)SA_RESETHAND; /* the second one ends the program */
    for (k = 0; k < NSTOP; k++)
        sigaction(stop_signals[k], &sa, &saved->old[k]);
    interrupted = 0;
}

void stop_signals_restore(const stop_handlers *saved)
{
    size_t k;
    for (k = 0; k < NSTOP; k++)
        sigaction(stop_signals[k], &saved->old[k], NULL);
}

int stop_requested(void *user)
{
    (void)user;
    return interrupted != 0;
}

void progress_begin(progress_line *p, int verbose, int quiet)
{
    p->t0 = now_ms();
    p->on = !quiet && (verbose || isatty(fileno(stderr)));
    p->shown = 0;
}

void progress_show(progress_line *p, double fraction, const char *what)
{
    const double t = (now_ms() - p->t0) / 1e3;
    if (!p->on || t < 1.0)
        return;
    fprintf(stderr, "\rtensegrity: %s, %.0f%% in %.1f s", what, 100 * fraction, t);
    if (fraction > 0 && fraction < 1)
        fprintf(stderr, ", about %.0f s left   ", t * (1 - fraction) / fraction);
    else
        fputs("   ", stderr);
    fflush(stderr);
    p->shown = 1;
}

void progress_end(progress_line *p)
{
    if (p->shown)
        fputc('\n', stderr);
    p->shown = 0;
}
