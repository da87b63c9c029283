/* SPDX-License-Identifier: MIT */
/* The options of the numerics: one table of names, types, ranges and
   defaults (src/core/options_impl.h), and the defaults and checks made from it. */
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "core/options_impl.h"
#include "core/status_impl.h"
#include "tsg_energy.h"
#include "tsg_path.h"

#define INTMAX ((double)INT_MAX)

/* Shorthands for the rows: a real in (0, 1), > 0, >= 0 (infinity included),
   [0, 1); an integer >= 1; a flag; a bit of an unsigned field. */
#define UNIT(f, d)                                                                                 \
    {                                                                                              \
#f, TSG_OPT_REAL, offsetof(tsg_options, f), 0, d, 0, 1, 1, 1, 1                            \
    }
#define POSITIVE(f, d)                                                                             \
    {                                                                                              \
#f, TSG_OPT_REAL, offsetof(tsg_options, f), 0, d, 0, HUGE_VAL, 1, 1, 1                     \
    }
#define NONNEG(f, d)                                                                               \
    {                                                                                              \
#f, TSG_OPT_REAL, offsetof(tsg_options, f), 0, d, 0, HUGE_VAL, 0, 0, 1                     \
    }
#define UNIT0(f, d)                                                                                \
    {                                                                                              \
#f, TSG_OPT_REAL, offsetof(tsg_options, f), 0, d, 0, 1, 0, 1, 1                            \
    }
#define COUNT(f, d)                                                                                \
    {                                                                                              \
#f, TSG_OPT_INT, offsetof(tsg_options, f), 0, d, 1, INTMAX, 0, 0, 1                        \
    }
#define FLAG(f, d)                                                                                 \
    {                                                                                              \
#f, TSG_OPT_FLAG, offsetof(tsg_options, f), 0, d, 0, 1, 0, 0, 1                            \
    }
#define BIT(key, f, b, d)                                                                          \
    {                                                                                              \
        key, TSG_OPT_BIT, offsetof(tsg_options, f), b, d, 0, 1, 0, 0, 1                            \
    }

/* Every field of tsg_options, in the order of docs/solver.md's table.
   Relative tolerances and line-search factors lie in (0, 1), step limits
   are positive, iteration limits whole numbers >= 1. */
const tsg_option_spec tsg_option_table[] = {
    { "method", TSG_OPT_METHOD, offsetof(tsg_options, method), 0, TSG_METHOD_NEWTON, 0,
      TSG_METHOD_IPOPT, 0, 0, 1 },
    { "predictor", TSG_OPT_PREDICTOR, offsetof(tsg_options, predictor), 0, TSG_PREDICT_QUADRATIC, 0,
      TSG_PREDICT_QUADRATIC, 0, 0, 1 },
    UNIT(ftol, 1e-12),
    COUNT(max_iter, 100),
    UNIT(ls_armijo, 1e-4),
    UNIT(ls_shrink, 0.5),
    UNIT(ls_min, 1e-10),
    POSITIVE(max_angle_step, 0.5),
    POSITIVE(max_length_step, 0.25),
    UNIT(singular_rcond, 1e-14),
    NONNEG(newton_reuse, 0.1),
    UNIT(yin_tol, 1e-13),
    COUNT(yin_max_iter, 200),
    UNIT(eig_tol, 1e-9),
    UNIT(sym_tol, 1e-12),
    UNIT(gauge_tol, 0.1),
    COUNT(sparse_min_struts, 8),
    COUNT(eig_max_struts, 200),
    UNIT(start_length_tol, 5e-3),
    BIT("tension", constraints, TSG_CON_TENSION, 0),
    BIT("ground", constraints, TSG_CON_GROUND, 0),
    UNIT(opt_tol, 1e-12),
    COUNT(opt_maxeval, 20000),
    UNIT(kkt_tol, 1e-6),
    UNIT(active_tol, 1e-9),
    FLAG(polish, 1),
    POSITIVE(polish_radius, 1e-4),
    UNIT(event_tol, 1e-10),
    UNIT(snap_min_step, 0.015625),
    POSITIVE(snap_ratio, 2),
    UNIT0(contact_radius, 0.01),
    { "output", TSG_OPT_OUTPUT, offsetof(tsg_options, output), 0, TSG_OUTPUT_ALL, 0, TSG_OUTPUT_ALL,
      0, 0, 0 },
};
const size_t tsg_option_count = sizeof tsg_option_table / sizeof tsg_option_table[0];

/* The options of a path (include/tsg_path.h), with their defaults, checked
   the same way; max_points, a size_t, is the one field outside the table
   (PATH_MAX_POINTS), and stop, progress and their arguments default to
   NULL. */
#define PATH_MAX_POINTS 2000
#define P_REAL(f, d, lo, hi, lo_open, hi_open)                                                     \
    {                                                                                              \
#f, TSG_OPT_REAL, offsetof(tsg_path_options, f), 0, d, lo, hi, lo_open, hi_open, 0         \
    }
#define P_INT(f, d, lo, hi)                                                                        \
    {                                                                                              \
#f, TSG_OPT_INT, offsetof(tsg_path_options, f), 0, d, lo, hi, 0, 0, 0                      \
    }
static const tsg_option_spec path_table[] = {
    P_REAL(lambda_end, 1, 0, HUGE_VAL, 1, 1),
    P_REAL(h_start, 0.05, 0, HUGE_VAL, 1, 1),
    P_REAL(h_min, 1e-7, 0, HUGE_VAL, 1, 1),
    P_REAL(h_max, 0.25, 0, HUGE_VAL, 1, 1),
    P_REAL(grow, 1.5, 1, HUGE_VAL, 1, 1),
    P_INT(easy_iter, 3, 0, INTMAX),
    P_INT(max_corrector, 8, 1, INTMAX),
    P_REAL(max_change, 0.3, 0, HUGE_VAL, 1, 1),
    /* 0: the problem's solver.event_tol, the one tolerance of events */
    P_REAL(event_tol, 0, 0, 1, 0, 1),
    P_REAL(nudge, 1e-3, 0, HUGE_VAL, 1, 1),
    P_REAL(snap_overload, 1e-3, 0, HUGE_VAL, 1, 1),
    { "branch_new", TSG_OPT_FLAG, offsetof(tsg_path_options, branch_new), 0, 0, 0, 1, 0, 0, 0 },
    P_INT(after_fold, TSG_AFTER_FOLD_JUMP, TSG_AFTER_FOLD_JUMP, TSG_AFTER_FOLD_FOLLOW),
    P_INT(snap_max_iter, 500, 1, INTMAX),
    P_INT(sparse_min_struts, 20, 1, INTMAX),
    P_INT(refine_max, 4, 1, INTMAX),
    P_INT(inverse_iter, 50, 1, INTMAX),
};
#define NPATH (sizeof path_table / sizeof path_table[0])

const char *tsg_predictor_name(tsg_predictor p)
{
    switch (p) {
    case TSG_PREDICT_SECANT: return "secant";
    case TSG_PREDICT_NONE: return "none";
    case TSG_PREDICT_QUADRATIC: return "quadratic";
    }
    return "unknown";
}

/* A bound as the messages print it: 1, 0.5, 2147483647. */
static void bound(double x, char *buf, size_t len)
{
    snprintf(buf, len, "%.15g", x);
}

void tsg_option_range(const tsg_option_spec *o, char *buf, size_t len)
{
    char lo[32], hi[32];
    bound(o->min, lo, sizeof lo);
    bound(o->max, hi, sizeof hi);
    switch (o->type) {
    case TSG_OPT_REAL:
        if (isinf(o->max))
            snprintf(buf, len, "a number %s %s", o->min_open ? ">" : ">=", lo);
        else
            snprintf(buf, len, "a number %s %s and %s %s", o->min_open ? ">" : ">=", lo,
                     o->max_open ? "<" : "<=", hi);
        break;
    case TSG_OPT_INT:
        if (o->max >= INTMAX)
            snprintf(buf, len, "an integer >= %s", lo);
        else
            snprintf(buf, len, "an integer from %s to %s", lo, hi);
        break;
    case TSG_OPT_FLAG:
    case TSG_OPT_BIT: snprintf(buf, len, "true or false"); break;
    case TSG_OPT_METHOD: snprintf(buf, len, "a method: %s", tsg_method_list()); break;
    case TSG_OPT_PREDICTOR: snprintf(buf, len, "\"quadratic\", \"secant\" or \"none\""); break;
    case TSG_OPT_OUTPUT:
        snprintf(buf, len, "a list of output names (%s)", tsg_output_list());
        break;
    }
}

int tsg_option_in_range(const tsg_option_spec *o, double x)
{
    if (isnan(x) || (isinf(x) && (x != o->max || o->max_open)))
        return 0; /* infinity only where the range closes there */
    if (o->min_open ? !(x > o->min) : !(x >= o->min))
        return 0;
    return o->max_open ? x < o->max : x <= o->max;
}

/* Fills the fields of `base` that the table describes with their
   defaults (base zeroed first: the bits of a field start clear). */
static void fill_defaults(const tsg_option_spec *table, size_t n, void *base, size_t size)
{
    size_t i;
    memset(base, 0, size);
    for (i = 0; i < n; i++) {
        const tsg_option_spec *o = &table[i];
        char *f = (char *)base + o->offset;
        switch (o->type) {
        case TSG_OPT_REAL: *(double *)(void *)f = o->def; break;
        case TSG_OPT_INT:
        case TSG_OPT_FLAG: *(int *)(void *)f = (int)o->def; break;
        case TSG_OPT_BIT:
            if (o->def != 0)
                *(unsigned *)(void *)f |= o->bit;
            break;
        case TSG_OPT_METHOD: *(tsg_method *)(void *)f = (tsg_method)o->def; break;
        case TSG_OPT_PREDICTOR: *(tsg_predictor *)(void *)f = (tsg_predictor)o->def; break;
        case TSG_OPT_OUTPUT: *(unsigned *)(void *)f = (unsigned)o->def; break;
        }
    }
}

void tsg_options_default(tsg_options *options)
{
    fill_defaults(tsg_option_table, tsg_option_count, options, sizeof *options);
}

void tsg_path_options_default(tsg_path_options *options)
{
    fill_defaults(path_table, NPATH, options, sizeof *options);
    options->max_points = PATH_MAX_POINTS;
}

/* Checks the fields of `base` that the table describes; `what` names the
   struct in the message ("option", "path option"). */
static tsg_status check_table(const tsg_option_spec *table, size_t n, const void *base,
                              const char *what, char *msg, size_t len)
{
    unsigned bits = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        const tsg_option_spec *o = &table[i];
        const char *f = (const char *)base + o->offset;
        char range[160], got[40];
        double x = 0;
        int ok = 1;
        switch (o->type) {
        case TSG_OPT_REAL: x = *(const double *)(const void *)f; break;
        case TSG_OPT_INT:
        case TSG_OPT_FLAG: x = *(const int *)(const void *)f; break;
        case TSG_OPT_BIT:
            /* the bits of one field are consecutive rows: the field is
               checked at its last, against all of them */
            bits |= o->bit;
            if (i + 1 < n && table[i + 1].type == TSG_OPT_BIT && table[i + 1].offset == o->offset)
                continue;
            if (*(const unsigned *)(const void *)f & ~bits) {
                tsg_say(msg, len,
                        "%s constraints: bits 0x%x set, of which only 0x%x "
                        "(TSG_CON_TENSION, TSG_CON_GROUND) are known",
                        what, *(const unsigned *)(const void *)f, bits);
                return TSG_EINVAL;
            }
            bits = 0;
            continue;
        case TSG_OPT_METHOD: x = (double)*(const tsg_method *)(const void *)f; break;
        case TSG_OPT_PREDICTOR: x = (double)*(const tsg_predictor *)(const void *)f; break;
        case TSG_OPT_OUTPUT:
            if (*(const unsigned *)(const void *)f & ~(unsigned)TSG_OUTPUT_ALL) {
                tsg_say(msg, len,
                        "%s output: bits 0x%x set, of which only 0x%x are known "
                        "(TSG_OUTPUT_*)",
                        what, *(const unsigned *)(const void *)f, (unsigned)TSG_OUTPUT_ALL);
                return TSG_EINVAL;
            }
            continue;
        }
        if (o->type == TSG_OPT_FLAG)
            ok = x == 0 || x == 1;
        else if (o->type == TSG_OPT_METHOD || o->type == TSG_OPT_PREDICTOR)
            ok = x >= o->min && x <= o->max;
        else
            ok = tsg_option_in_range(o, x);
        if (ok)
            continue;
        snprintf(got, sizeof got, "%.17g", x);
        if (o->type == TSG_OPT_METHOD)
            tsg_say(msg, len, "%s method: %s is no method (0 to %d: %s)", what, got, (int)o->max,
                    tsg_method_list());
        else if (o->type == TSG_OPT_PREDICTOR)
            tsg_say(msg, len,
                    "%s predictor: %s is no predictor (0 secant, 1 none, "
                    "2 quadratic)",
                    what, got);
        else if (o->type == TSG_OPT_FLAG)
            tsg_say(msg, len, "%s %s: expected 0 or 1, got %s", what, o->name, got);
        else {
            tsg_option_range(o, range, sizeof range);
            tsg_say(msg, len, "%s %s: expected %s, got %s", what, o->name, range, got);
        }
        return TSG_EINVAL;
    }
    return TSG_OK;
}

tsg_status tsg_options_check(const tsg_options *options, char *msg, size_t len)
{
    if (!options) {
        tsg_say(msg, len, "no options given");
        return TSG_EINVAL;
    }
    return check_table(tsg_option_table, tsg_option_count, options, "option", msg, len);
}

tsg_status tsg_path_options_check(const tsg_path_options *options, char *msg, size_t len)
{
    tsg_status st;
    if (!options) {
        tsg_say(msg, len, "no path options given");
        return TSG_EINVAL;
    }
    st = check_table(path_table, NPATH, options, "path option", msg, len);
    if (st == TSG_OK && !(options->h_max >= options->h_min)) {
        tsg_say(msg, len, "path options h_min %.17g and h_max %.17g: expected h_min <= h_max",
                options->h_min, options->h_max);
        st = TSG_EINVAL;
    }
    if (st == TSG_OK && options->max_points < 1) {
        tsg_say(msg, len, "path option max_points: expected an integer >= 1, got 0");
        st = TSG_EINVAL;
    }
    return st;
}

size_t tsg_path_options_size(void)
{
    return sizeof(tsg_path_options);
}

tsg_status tsg_path_options_set(tsg_path_options *options, const char *name, double value,
                                char *msg, size_t len)
{
    const size_t n = sizeof path_table / sizeof path_table[0];
    size_t i;
    if (!options || !name) {
        tsg_say(msg, len, "no path options or no name given");
        return TSG_EINVAL;
    }
    for (i = 0; i < n && strcmp(path_table[i].name, name) != 0; i++)
        ;
    if (i == n) {
        tsg_say(msg, len, "path option %.80s: no such option", name);
        return TSG_EINVAL;
    }
    {
        const tsg_option_spec *o = &path_table[i];
        char *f = (char *)options + o->offset, saved[sizeof(double)];
        size_t size = o->type == TSG_OPT_REAL ? sizeof(double) : sizeof(int);
        tsg_status st;
        if (o->type != TSG_OPT_REAL && !(value == floor(value) && fabs(value) <= INTMAX)) {
            tsg_say(msg, len, "path option %s: expected an integer, got %.17g", o->name, value);
            return TSG_EINVAL;
        }
        memcpy(saved, f, size);
        if (o->type == TSG_OPT_REAL)
            *(double *)(void *)f = value;
        else
            *(int *)(void *)f = (int)value;
        st = check_table(o, 1, options, "path option", msg, len);
        if (st != TSG_OK)
            memcpy(f, saved, size); /* the options stay as they were */
        return st;
    }
}
