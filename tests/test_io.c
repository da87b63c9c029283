/* SPDX-License-Identifier: MIT */
/* The library's promises on output, lifetimes and entry (issue 12): results
   and paths outlive their problems; tsg_solve_stream gives the states of
   tsg_solve, in order, in constant memory, and its pieces written by
   tsg_write_head/state/tail are the whole-result writers' documents byte
   for byte; a path stops when its stop function says so, keeping what it
   reached; every option is checked on entry of tsg_solve, tsg_path and
   tsg_explore from the one options table, which docs/solver.md's table
   shows row for row; the NULL and range rules of the public entry points;
   and messages that name the real cause (a zero-length tie, a load that
   overflows). */
#include <stdint.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "core/options_impl.h"
#include "test_util.h"
#include "tsg_explore.h"
#include "tsg_path.h"
#include "tsg_render.h"

static const char *const problems[] = {
    "problems/section2_5.json",        "problems/example1.json",
    "problems/example2.json",          "problems/example3.json",
    "problems/cable_slack.json",       "problems/slack_lateral.json",
    "problems/ground_strut.json",      "problems/slots.json",
    "tests/nodes/class2.json",         "tests/nodes/free_prism.json",
    "tests/nodes/example3_nodes.json",
};
#define NPROBLEMS (sizeof problems / sizeof problems[0])

/* The CSV tables of a result: the thesis' steps, struts, ties, or a
   structure of nodes' steps, nodes, members, reactions, strut loads
   (docs/output.md). */
#define NCSV 5
static size_t csv_tables(const tsg_result *r, tsg_format f[NCSV])
{
    if (!tsg_model_is_general(tsg_result_model(r))) {
        f[0] = TSG_FORMAT_CSV_STEPS, f[1] = TSG_FORMAT_CSV_STRUTS, f[2] = TSG_FORMAT_CSV_TIES;
        return 3;
    }
    f[0] = TSG_FORMAT_CSV_STEPS, f[1] = TSG_FORMAT_CSV_NODES, f[2] = TSG_FORMAT_CSV_MEMBERS;
    f[3] = TSG_FORMAT_CSV_REACTIONS, f[4] = TSG_FORMAT_CSV_STRUT_LOADS;
    return 5;
}

/* A document written into memory by `write`; NULL on failure. */
typedef tsg_status (*doc_writer)(FILE *out, const void *a, const void *b);

static char *to_memory(doc_writer write, const void *a, const void *b, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    tsg_status st;
    if (!f)
        return NULL;
    st = write(f, a, b);
    fclose(f);
    if (st != TSG_OK) {
        free(buf);
        return NULL;
    }
    return buf;
}

static tsg_status json_of(FILE *out, const void *p, const void *r)
{
    return tsg_write_json(out, p, r);
}

static tsg_status path_json_of(FILE *out, const void *p, const void *r)
{
    return tsg_write_path_json(out, p, r);
}

/* What the callback of tsg_solve_stream sees and writes. */
typedef struct {
    FILE *json, *report, *csv[NCSV];
    size_t calls, next, held_max;
    int in_order, complete;
    size_t stop_at; /* return TSG_EIO at this state (SIZE_MAX: never) */
} stream_seen;

static tsg_status on_state(const tsg_result *r, size_t i, void *user)
{
    stream_seen *s = user;
    size_t k, held = 0;
    const tsg_step *st = tsg_result_step(r, i);
    s->calls++;
    s->in_order &= i == s->next;
    s->next = i + 1;
    s->complete &= st != NULL && st->q != NULL;
    for (k = 0; k <= i; k++)
        held += tsg_result_step(r, k) != NULL;
    if (held > s->held_max)
        s->held_max = held;
    if (i == s->stop_at)
        return TSG_EIO;
    tsg_write_state(s->json, TSG_FORMAT_JSON, r, i);
    tsg_write_state(s->report, TSG_FORMAT_REPORT, r, i);
    {
        tsg_format f[NCSV];
        size_t nt = csv_tables(r, f);
        for (k = 0; k < nt; k++) {
            if (i == 0)
                tsg_write_head(s->csv[k], f[k], NULL, r);
            tsg_write_state(s->csv[k], f[k], r, i);
        }
    }
    return TSG_OK;
}

/* The streamed pieces of one format against the whole-result writer. */
static void same_document(const char *what, const char *name, tsg_format format, tsg_problem *p,
                          const tsg_result *whole, const tsg_result *streamed, const char *states,
                          size_t slen)
{
    char *a = NULL, *b = NULL;
    size_t alen = 0, blen = 0;
    FILE *fa = open_memstream(&a, &alen), *fb = open_memstream(&b, &blen);
    tsg_status st = TSG_EINVAL;
    if (fa && fb) {
        switch (format) {
        case TSG_FORMAT_REPORT: st = tsg_write_report(fa, p, whole, TSG_WRITE_ALL_STEPS); break;
        case TSG_FORMAT_JSON: st = tsg_write_json(fa, p, whole); break;
        case TSG_FORMAT_CSV_STEPS: st = tsg_write_csv_steps(fa, whole); break;
        case TSG_FORMAT_CSV_STRUTS: st = tsg_write_csv_struts(fa, whole); break;
        case TSG_FORMAT_CSV_TIES: st = tsg_write_csv_ties(fa, whole); break;
        case TSG_FORMAT_CSV_NODES: st = tsg_write_csv_nodes(fa, whole); break;
        case TSG_FORMAT_CSV_MEMBERS: st = tsg_write_csv_members(fa, whole); break;
        case TSG_FORMAT_CSV_REACTIONS: st = tsg_write_csv_reactions(fa, whole); break;
        case TSG_FORMAT_CSV_STRUT_LOADS: st = tsg_write_csv_strut_loads(fa, whole); break;
        }
        if (format == TSG_FORMAT_REPORT || format == TSG_FORMAT_JSON)
            tsg_write_head(fb, format, p, streamed);
        fwrite(states, 1, slen, fb);
        tsg_write_tail(fb, format, p, streamed);
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    test_int(st == TSG_OK && alen == blen && memcmp(a, b, alen) == 0, 1,
             "%s: the streamed %s is the whole result's, byte for byte (%zu and %zu bytes)", name,
             what, alen, blen);
    free(a);
    free(b);
}

static void streaming(void)
{
    size_t k, j;
    for (k = 0; k < NPROBLEMS; k++) {
        tsg_problem *p = load(problems[k]);
        tsg_result *whole = NULL, *streamed = NULL;
        char *buf[2 + NCSV] = { NULL };
        size_t len[2 + NCSV] = { 0 };
        stream_seen seen;
        tsg_status s1, s2;
        if (!p)
            continue;
        memset(&seen, 0, sizeof seen);
        seen.in_order = seen.complete = 1;
        seen.stop_at = SIZE_MAX;
        seen.json = open_memstream(&buf[0], &len[0]);
        seen.report = open_memstream(&buf[1], &len[1]);
        for (j = 0; j < NCSV; j++)
            seen.csv[j] = open_memstream(&buf[2 + j], &len[2 + j]);
        s1 = tsg_solve(p, &whole, NULL, 0);
        s2 = tsg_solve_stream(p, on_state, &seen, &streamed, NULL, 0);
        fclose(seen.json);
        fclose(seen.report);
        for (j = 0; j < NCSV; j++)
            fclose(seen.csv[j]);
        test_int(s2, s1, "%s: tsg_solve_stream's status is tsg_solve's", problems[k]);
        if (whole && streamed) {
            const size_t ns = tsg_result_nsteps(whole);
            test_int((long)tsg_result_nsteps(streamed), (long)ns, "%s: as many states streamed",
                     problems[k]);
            test_int((long)seen.calls, (long)ns, "%s: one call per state", problems[k]);
            test_int(seen.in_order && seen.complete, 1,
                     "%s: the calls in order, each with its state complete", problems[k]);
            /* the window: the start, the last two states and the first
               slack one */
            test_int(seen.held_max <= 4, 1, "%s: at most 4 states held at once (held %zu)",
                     problems[k], seen.held_max);
            test_int(tsg_result_streamed(streamed) && !tsg_result_streamed(whole), 1,
                     "%s: tsg_result_streamed says which is which", problems[k]);
            test_int((long)tsg_result_first_slack(streamed), (long)tsg_result_first_slack(whole),
                     "%s: the same first slack state", problems[k]);
            test_int(tsg_result_iterations(streamed), tsg_result_iterations(whole),
                     "%s: the same iterations", problems[k]);
            same_document("JSON", problems[k], TSG_FORMAT_JSON, p, whole, streamed, buf[0], len[0]);
            same_document("report", problems[k], TSG_FORMAT_REPORT, p, whole, streamed, buf[1],
                          len[1]);
            {
                tsg_format f[NCSV], other = tsg_model_is_general(tsg_result_model(whole))
                                                ? TSG_FORMAT_CSV_STRUTS
                                                : TSG_FORMAT_CSV_NODES;
                size_t nt = csv_tables(whole, f);
                FILE *sink = fopen("/dev/null", "w");
                for (j = 0; j < nt; j++)
                    same_document("CSV table", problems[k], f[j], p, whole, streamed, buf[2 + j],
                                  len[2 + j]);
                /* the thesis' struts table of a structure of nodes (it
                   has no a, b, eps, beta) and the nodes table of a thesis
                   model are refused */
                test_int(sink ? tsg_write_head(sink, other, p, whole) : TSG_EIO, TSG_EINVAL,
                         "%s: the other kind of model's CSV table: TSG_EINVAL", problems[k]);
                if (sink)
                    fclose(sink);
            }
            if (ns > 3) {
                char *doc = NULL;
                size_t dlen = 0;
                FILE *f = open_memstream(&doc, &dlen);
                test_int(tsg_write_json(f, p, streamed), TSG_EINVAL,
                         "%s: tsg_write_json of a streamed result that released states: "
                         "TSG_EINVAL",
                         problems[k]);
                fclose(f);
                free(doc);
            }
        }
        for (j = 0; j < 2 + NCSV; j++)
            free(buf[j]);
        tsg_result_free(whole);
        tsg_result_free(streamed);
        tsg_problem_free(p);
    }
    {
        /* a callback that fails stops the solve with its status */
        tsg_problem *p = load("problems/example1.json");
        tsg_result *r = (tsg_result *)&r;
        stream_seen seen;
        char msg[256] = "";
        memset(&seen, 0, sizeof seen);
        seen.in_order = seen.complete = 1;
        seen.stop_at = 3;
        seen.json = seen.report = fopen("/dev/null", "w");
        for (j = 0; j < 3; j++)
            seen.csv[j] = seen.json;
        if (p && seen.json) {
            test_int(tsg_solve_stream(p, on_state, &seen, &r, msg, sizeof msg), TSG_EIO,
                     "a callback returning TSG_EIO at state 3 stops the solve with it");
            test_int(r == NULL && seen.calls == 4, 1, "  no result, and no call after it");
            test_int(strstr(msg, "state 3") != NULL, 1, "  the message names the state: %s", msg);
        }
        if (seen.json)
            fclose(seen.json);
        tsg_problem_free(p);
    }
    {
        /* a long path in the window: 20000 steps of Example 1 hold at most
           4 states, and the last is the 10-step path's (the same load) */
        tsg_problem *p = load("problems/example1.json");
        tsg_result *r = NULL, *ref = NULL;
        stream_seen seen;
        memset(&seen, 0, sizeof seen);
        seen.in_order = seen.complete = 1;
        seen.stop_at = SIZE_MAX;
        seen.json = seen.report = fopen("/dev/null", "w");
        for (j = 0; j < 3; j++)
            seen.csv[j] = seen.json;
        if (p && seen.json) {
            tsg_solve(p, &ref, NULL, 0);
            tsg_problem_set_steps(p, 20000);
            tsg_problem_options(p)->output = TSG_OUTPUT_STABILITY;
            test_int(tsg_solve_stream(p, on_state, &seen, &r, NULL, 0), TSG_OK,
                     "Example 1 in 20000 steps, streamed: converged");
        }
        if (r && ref) {
            const tsg_step *a = tsg_result_step(r, 20000);
            const tsg_step *b = tsg_result_step(ref, tsg_result_nsteps(ref) - 1);
            double d = 0;
            for (j = 0; j < 12; j++)
                if (j % 4 >= 2) /* the angles: the gauge may drift the bases */
                    d = fmax(d, fabs(a->q[j] - b->q[j]));
            test_int(seen.held_max <= 4, 1, "  at most 4 states held (%zu)", seen.held_max);
            test_int(tsg_result_step(r, 100) == NULL, 1, "  state 100 released");
            test_abs(d, 0, 1e-9,
                     "  its last state's angles = the 10-step path's (same "
                     "equilibrium, rad)");
        }
        if (seen.json)
            fclose(seen.json);
        tsg_result_free(r);
        tsg_result_free(ref);
        tsg_problem_free(p);
    }
}

/* The two documents are the same bytes (freed). */
static void same_bytes(char *before, size_t blen, char *after, size_t alen, const char *what)
{
    test_int(before && after && alen == blen && memcmp(before, after, alen) == 0, 1,
             "%s written after tsg_problem_free is the same (%zu bytes)", what, alen);
    free(before);
    free(after);
}

/* A result and a path outlive their problem: written after
   tsg_problem_free(), the same bytes as before (and no use after free
   under AddressSanitizer). */
static void lifetimes(void)
{
    size_t k;
    for (k = 0; k < NPROBLEMS; k++) {
        tsg_problem *p = load(problems[k]);
        tsg_result *r = NULL;
        char *before = NULL, *after = NULL;
        size_t blen = 0, alen = 0;
        if (!p)
            continue;
        tsg_solve(p, &r, NULL, 0);
        if (r)
            before = to_memory(json_of, NULL, r, &blen);
        tsg_problem_free(p);
        if (r)
            after = to_memory(json_of, NULL, r, &alen);
        {
            char what[128];
            snprintf(what, sizeof what, "%s: the result", problems[k]);
            same_bytes(before, blen, after, alen, what);
        }
        tsg_result_free(r);
    }
    {
        tsg_problem *p = load("problems/example1.json");
        tsg_path_options po;
        tsg_path_result *r = NULL;
        char *before = NULL, *after = NULL;
        size_t blen = 0, alen = 0;
        tsg_path_options_default(&po);
        if (p)
            tsg_path(p, &po, &r, NULL, 0);
        if (r)
            before = to_memory(path_json_of, NULL, r, &blen);
        tsg_problem_free(p);
        if (r)
            after = to_memory(path_json_of, NULL, r, &alen);
        same_bytes(before, blen, after, alen, "example1's path");
        tsg_path_result_free(r);
    }
}

/* tsg_path_options.stop: the path ends where it says, keeping the points. */
typedef struct {
    int calls, stop_after;
} stopper;

static int stop_after(void *user)
{
    stopper *s = user;
    return ++s->calls > s->stop_after;
}

static void path_stop(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_options po;
    tsg_path_result *r = NULL, *full = NULL;
    stopper s = { 0, 5 };
    size_t i;
    double d = 0;
    if (!p)
        return;
    tsg_path_options_default(&po);
    test_int(po.stop == NULL && po.stop_user == NULL, 1, "the default path has no stop");
    tsg_path(p, &po, &full, NULL, 0);
    po.stop = stop_after;
    po.stop_user = &s;
    test_int(tsg_path(p, &po, &r, NULL, 0), TSG_ENOCONV,
             "a path whose stop says yes at its 6th step: TSG_ENOCONV");
    if (r && full) {
        test_int(tsg_path_interrupted(r) && !tsg_path_interrupted(full), 1,
                 "  tsg_path_interrupted says it was stopped (and the full path was not)");
        /* the start and one point per step before the stop */
        test_int((long)tsg_path_npoints(r), 6, "  the start and the points of 5 steps");
        test_int(strstr(tsg_path_message(r), "INTERRUPTED") != NULL, 1, "  the message: %s",
                 tsg_path_message(r));
        for (i = 0; i < tsg_path_npoints(r) && i < tsg_path_npoints(full); i++)
            d = fmax(d, fabs(tsg_path_point_at(r, i)->load_factor -
                             tsg_path_point_at(full, i)->load_factor));
        test_abs(d, 0, 0, "  its points are the full path's first ones (load factors)");
    }
    tsg_path_result_free(r);
    tsg_path_result_free(full);
    tsg_problem_free(p);
}

/* A value out of the option's range: above an open or closed upper bound,
   or below the lower one. */
static double out_of_range(const tsg_option_spec *o)
{
    if (o->type == TSG_OPT_REAL)
        return isinf(o->max) ? o->min - 1 : o->max + (o->max_open ? 0 : 1);
    if (o->type == TSG_OPT_INT)
        return o->min - 6; /* max_iter -5 */
    return o->max + 9;     /* flags 2 and up, method 14, predictor 11 */
}

static void set_field(const tsg_option_spec *o, void *base, double x)
{
    char *f = (char *)base + o->offset;
    switch (o->type) {
    case TSG_OPT_REAL: *(double *)(void *)f = x; break;
    case TSG_OPT_INT:
    case TSG_OPT_FLAG: *(int *)(void *)f = (int)x; break;
    case TSG_OPT_METHOD: *(tsg_method *)(void *)f = (tsg_method)(int)x; break;
    case TSG_OPT_PREDICTOR: *(tsg_predictor *)(void *)f = (tsg_predictor)(int)x; break;
    case TSG_OPT_BIT:
    case TSG_OPT_OUTPUT: *(unsigned *)(void *)f |= 1u << 20; break;
    }
}

/* Every option is checked on entry of tsg_solve, tsg_path and tsg_explore,
   from the one table that the defaults come from. */
static void options(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_options d;
    size_t i;
    char msg[256];
    tsg_options_default(&d);
    test_int(tsg_options_check(&d, msg, sizeof msg), TSG_OK, "the defaults pass tsg_options_check");
    test_int(tsg_options_check(NULL, msg, sizeof msg), TSG_EINVAL, "NULL options: TSG_EINVAL");
    if (!p)
        return;
    for (i = 0; i < tsg_option_count; i++) {
        const tsg_option_spec *o = &tsg_option_table[i];
        tsg_options *po = tsg_problem_options(p);
        tsg_result *r = (tsg_result *)&r;
        tsg_path_result *pr = (tsg_path_result *)&pr;
        tsg_catalogue *cat = (tsg_catalogue *)&cat;
        tsg_explore_options eo;
        char want[64];
        tsg_status s1, s2, s3;
        *po = d;
        set_field(o, po, out_of_range(o));
        snprintf(want, sizeof want,
                 "option %s: ", o->type == TSG_OPT_BIT ? "constraints" : o->name);
        msg[0] = '\0';
        s1 = tsg_solve(p, &r, msg, sizeof msg);
        test_int(s1 == TSG_EINVAL && r == NULL && strncmp(msg, want, strlen(want)) == 0, 1,
                 "%s out of range: tsg_solve says TSG_EINVAL, no result: %s", o->name, msg);
        {
            tsg_path_options pop;
            tsg_path_options_default(&pop);
            s2 = tsg_path(p, &pop, &pr, msg, sizeof msg);
        }
        tsg_explore_options_default(&eo);
        eo.starts = 2;
        eo.threads = 1;
        s3 = tsg_explore(p, &eo, NULL, NULL, &cat, msg, sizeof msg);
        test_int(s2 == TSG_EINVAL && pr == NULL && s3 == TSG_EINVAL && cat == NULL, 1,
                 "  and tsg_path, tsg_explore too");
    }
    {
        /* the cases: a line search that never ends, and values the
           reader refuses but the library took */
        static const struct {
            const char *what;
            size_t field;
            double value;
            const char *message;
        } cases[] = {
            { "ls_shrink 1.5", offsetof(tsg_options, ls_shrink), 1.5,
              "option ls_shrink: expected a number > 0 and < 1, got 1.5" },
            { "ftol -1", offsetof(tsg_options, ftol), -1,
              "option ftol: expected a number > 0 and < 1, got -1" },
        };
        for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            tsg_options *po = tsg_problem_options(p);
            tsg_result *r = NULL;
            *po = d;
            po->max_angle_step = 1e-3; /* a step limit that binds */
            *(double *)(void *)((char *)po + cases[i].field) = cases[i].value;
            test_int(tsg_solve(p, &r, msg, sizeof msg), TSG_EINVAL, "%s: TSG_EINVAL",
                     cases[i].what);
            test_str(msg, cases[i].message, "  the message");
            tsg_result_free(r);
        }
        *tsg_problem_options(p) = d;
        tsg_problem_options(p)->max_iter = -5;
        test_int(tsg_options_check(tsg_problem_options(p), msg, sizeof msg), TSG_EINVAL,
                 "max_iter -5: TSG_EINVAL");
        test_str(msg, "option max_iter: expected an integer >= 1, got -5", "  the message");
        *tsg_problem_options(p) = d;
        tsg_problem_options(p)->predictor = (tsg_predictor)9;
        test_int(tsg_options_check(tsg_problem_options(p), msg, sizeof msg), TSG_EINVAL,
                 "predictor 9: TSG_EINVAL");
        test_int(strstr(msg, "option predictor: 9 is no predictor") == msg, 1, "  %s", msg);
        *tsg_problem_options(p) = d;
        tsg_problem_options(p)->method = (tsg_method)9;
        test_int(tsg_options_check(tsg_problem_options(p), msg, sizeof msg), TSG_EINVAL,
                 "method 9: TSG_EINVAL, not a method left out of the build");
        test_int(strstr(msg, "option method: 9 is no method (0 to 5: newton,") == msg &&
                     !strstr(msg, "left out"),
                 1, "  %s", msg);
    }
    {
        /* the path's own options, each out of range */
        static const struct {
            const char *name;
            size_t offset;
            int is_int;
            double value;
        } bad[] = {
            { "lambda_end", offsetof(tsg_path_options, lambda_end), 0, 0 },
            { "h_start", offsetof(tsg_path_options, h_start), 0, -1 },
            { "h_min", offsetof(tsg_path_options, h_min), 0, 0 },
            { "grow", offsetof(tsg_path_options, grow), 0, 1 },
            { "easy_iter", offsetof(tsg_path_options, easy_iter), 1, -1 },
            { "max_corrector", offsetof(tsg_path_options, max_corrector), 1, 0 },
            { "max_change", offsetof(tsg_path_options, max_change), 0, NAN },
            { "event_tol", offsetof(tsg_path_options, event_tol), 0, -1e-9 },
            { "nudge", offsetof(tsg_path_options, nudge), 0, 0 },
            { "snap_overload", offsetof(tsg_path_options, snap_overload), 0, -1 },
            { "branch_new", offsetof(tsg_path_options, branch_new), 1, 2 },
            { "after_fold", offsetof(tsg_path_options, after_fold), 1, 7 },
            { "snap_max_iter", offsetof(tsg_path_options, snap_max_iter), 1, 0 },
        };
        *tsg_problem_options(p) = d;
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            tsg_path_options po;
            tsg_path_result *r = (tsg_path_result *)&r;
            char want[64];
            tsg_path_options_default(&po);
            if (bad[i].is_int)
                *(int *)(void *)((char *)&po + bad[i].offset) = (int)bad[i].value;
            else
                *(double *)(void *)((char *)&po + bad[i].offset) = bad[i].value;
            snprintf(want, sizeof want, "path option %s: ", bad[i].name);
            test_int(tsg_path(p, &po, &r, msg, sizeof msg) == TSG_EINVAL && r == NULL &&
                         strncmp(msg, want, strlen(want)) == 0,
                     1, "path option %s out of range: TSG_EINVAL, no result: %s", bad[i].name, msg);
        }
        {
            tsg_path_options po;
            tsg_path_result *r = NULL;
            tsg_path_options_default(&po);
            po.h_max = po.h_min / 2;
            test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
                     "path options h_max < h_min: TSG_EINVAL: %s", msg);
            tsg_path_options_default(&po);
            po.max_points = 0;
            test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
                     "path option max_points 0: TSG_EINVAL: %s", msg);
            test_int(tsg_path(p, NULL, &r, msg, sizeof msg) == TSG_EINVAL && r == NULL, 1,
                     "path options NULL: TSG_EINVAL: %s", msg);
        }
    }
    tsg_problem_free(p);
}

/* docs/solver.md's table of options is the options table: a row per
   option, in the table's order, with its default and its range. */
static void options_documented(void)
{
    size_t len = 0, i = 0, rows = 0;
    char *doc = slurp("docs/solver.md", &len), *line, *save = NULL;
    int in_table = 0, ok = 1;
    if (!test_int(doc != NULL, 1, "docs/solver.md can be read"))
        return;
    for (line = strtok_r(doc, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        char name[64], def[64], range[256], want[256];
        const tsg_option_spec *o;
        if (strncmp(line, "| option | default | range | meaning |", 39) == 0) {
            in_table = 1;
            continue;
        }
        if (!in_table || strncmp(line, "| `", 3) != 0)
            continue;
        rows++;
        if (sscanf(line, "| `%63[^`]` | %63[^|]| %255[^|]|", name, def, range) != 3 ||
            i >= tsg_option_count) {
            printf("  cannot read the row: %s\n", line);
            ok = 0;
            continue;
        }
        o = &tsg_option_table[i++];
        def[strcspn(def, " ")] = '\0';
        range[strlen(range) - 1] = '\0'; /* the space before the bar */
        tsg_option_range(o, want, sizeof want);
        if (strcmp(name, o->name) != 0 || strcmp(range, want) != 0) {
            printf("  row %s: range \"%s\"; the table: %s, \"%s\"\n", name, range, o->name, want);
            ok = 0;
        }
        switch (o->type) {
        case TSG_OPT_REAL:
        case TSG_OPT_INT:
            if (strtod(def, NULL) != o->def) {
                printf("  row %s: default %s; the table: %.17g\n", name, def, o->def);
                ok = 0;
            }
            break;
        case TSG_OPT_FLAG:
        case TSG_OPT_BIT:
            if (strcmp(def, o->def != 0 ? "true" : "false") != 0) {
                printf("  row %s: default %s\n", name, def);
                ok = 0;
            }
            break;
        case TSG_OPT_METHOD:
        case TSG_OPT_PREDICTOR: {
            char w[64];
            snprintf(w, sizeof w, "`%s`",
                     o->type == TSG_OPT_METHOD ? tsg_method_name((tsg_method)o->def)
                                               : tsg_predictor_name((tsg_predictor)o->def));
            if (strcmp(def, w) != 0) {
                printf("  row %s: default %s, the table's %s\n", name, def, w);
                ok = 0;
            }
            break;
        }
        case TSG_OPT_OUTPUT:
            if (strcmp(def, "all") != 0 || o->def != TSG_OUTPUT_ALL) {
                printf("  row %s: default %s\n", name, def);
                ok = 0;
            }
            break;
        }
    }
    test_int(ok && rows == tsg_option_count && i == tsg_option_count, 1,
             "docs/solver.md's table: %zu rows, each the options table's name, default and range "
             "(%zu options)",
             rows, tsg_option_count);
    free(doc);
}

/* The NULL and range rules of the public entry points, as their header
   comments state them: one check per rule. */
static void api_rules(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r = NULL, *rr;
    tsg_path_result *pr = NULL, *pp;
    tsg_path_options po;
    tsg_method m = TSG_METHOD_SLSQP;
    char msg[256], *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    tsg_status st;
    if (!p || !out)
        return;
    /* tsg_solve.h */
    test_int(tsg_method_from_name(NULL, &m), TSG_EINVAL, "tsg_method_from_name(NULL): TSG_EINVAL");
    test_int(tsg_method_from_name("bfgs", &m), TSG_EINVAL, "  an unknown name: TSG_EINVAL");
    test_int(tsg_method_from_name("mma", NULL), TSG_EINVAL, "  method NULL: TSG_EINVAL");
    test_str(tsg_method_name((tsg_method)99), "unknown", "tsg_method_name(99)");
    test_int(tsg_method_available((tsg_method)99), 0, "tsg_method_available(99): 0");
    test_int((long)tsg_output_from_name(NULL), 0, "tsg_output_from_name(NULL): 0");
    test_int(tsg_problem_alloc(NULL) == NULL, 1, "tsg_problem_alloc(NULL): NULL");
    test_int(tsg_problem_set_steps(p, 0), TSG_EINVAL, "tsg_problem_set_steps(p, 0): TSG_EINVAL");
    test_int(tsg_problem_start_q(p, NULL), TSG_EINVAL, "tsg_problem_start_q(p, NULL): TSG_EINVAL");
    test_int(tsg_problem_set_description(p, "d") == TSG_OK &&
                 tsg_problem_set_description(p, NULL) == TSG_OK &&
                 tsg_problem_description(p) == NULL,
             1, "tsg_problem_set_description(p, NULL) clears, the getter then NULL");
    tsg_result_free(NULL);
    test_int(tsg_solve(p, NULL, msg, sizeof msg), TSG_EINVAL, "tsg_solve(p, NULL): TSG_EINVAL");
    rr = (tsg_result *)&rr;
    test_int(tsg_solve(NULL, &rr, msg, sizeof msg) == TSG_EINVAL && rr == NULL, 1,
             "tsg_solve(NULL, &out): TSG_EINVAL, *out NULL");
    rr = (tsg_result *)&rr;
    test_int(tsg_solve_stream(NULL, NULL, NULL, &rr, NULL, 0) == TSG_EINVAL && rr == NULL, 1,
             "tsg_solve_stream(NULL, ..., &out, NULL, 0): TSG_EINVAL, *out NULL, no message "
             "needed");
    st = tsg_solve(p, &r, NULL, 0);
    test_int(st == TSG_OK && r, 1, "tsg_solve(p, &out, NULL, 0): message may be NULL");
    if (r) {
        size_t ns = tsg_result_nsteps(r);
        double a = -1;
        test_int(tsg_result_step(r, ns) == NULL, 1, "tsg_result_step(r, nsteps): NULL");
        test_int(tsg_result_gauge(r, tsg_result_ngauge(r)) == SIZE_MAX &&
                     tsg_result_gauge(r, 99) == SIZE_MAX,
                 1, "tsg_result_gauge(r, i >= ngauge): SIZE_MAX (it read past the array)");
        test_int(tsg_result_gauge(r, 0) < 12, 1, "  tsg_result_gauge(r, 0) a coordinate");
        test_int(tsg_result_change(r, tsg_result_nchanges(r)) == NULL, 1,
                 "tsg_result_change(r, nchanges): NULL");
        tsg_result_timing(r, NULL, &a);
        test_int(a >= 0, 1, "tsg_result_timing: either pointer may be NULL");
        test_int((long)tsg_result_load_steps(r), 10, "tsg_result_load_steps: Example 1's 10");
        /* tsg_io.h */
        test_int(tsg_write_json(NULL, p, r), TSG_EINVAL, "tsg_write_json(NULL out): TSG_EINVAL");
        test_int(tsg_write_json(out, p, NULL), TSG_EINVAL,
                 "tsg_write_json(NULL result): TSG_EINVAL");
        test_int(tsg_write_report(out, NULL, r, 0), TSG_OK,
                 "tsg_write_report: problem may be NULL");
        test_int(tsg_write_state(out, TSG_FORMAT_JSON, r, ns), TSG_EINVAL,
                 "tsg_write_state(state nsteps): TSG_EINVAL");
        test_int(tsg_write_head(out, (tsg_format)9, p, r), TSG_EINVAL,
                 "tsg_write_head(format 9): TSG_EINVAL");
        test_int(tsg_write_tail(out, TSG_FORMAT_JSON, p, NULL), TSG_EINVAL,
                 "tsg_write_tail(NULL result): TSG_EINVAL");
    }
    /* tsg_path.h */
    tsg_path_options_default(&po);
    pp = (tsg_path_result *)&pp;
    test_int(tsg_path(NULL, &po, &pp, msg, sizeof msg) == TSG_EINVAL && pp == NULL, 1,
             "tsg_path(NULL, ...): TSG_EINVAL and *out NULL");
    pp = (tsg_path_result *)&pp;
    test_int(tsg_path(p, NULL, &pp, msg, sizeof msg) == TSG_EINVAL && pp == NULL, 1,
             "tsg_path(p, NULL options): TSG_EINVAL and *out NULL");
    test_int(tsg_path(p, &po, NULL, msg, sizeof msg), TSG_EINVAL, "tsg_path(out NULL): TSG_EINVAL");
    tsg_path_result_free(NULL);
    if (tsg_path(p, &po, &pr, NULL, 0) == TSG_OK && pr) {
        test_int(tsg_path_point_at(pr, tsg_path_npoints(pr)) == NULL &&
                     tsg_path_event(pr, tsg_path_nevents(pr)) == NULL,
                 1, "tsg_path_point_at, tsg_path_event past the end: NULL");
        test_int(tsg_path_interrupted(pr), 0, "tsg_path_interrupted of a whole path: 0");
    }
    /* tsg_render.h */
    {
        tsg_render_doc *d = (tsg_render_doc *)&d;
        char e[TSG_MESSAGE_MAX] = "";
        test_int(tsg_render_read(NULL, "x", &d, e, sizeof e) == TSG_EINVAL && d == NULL, 1,
                 "tsg_render_read(NULL stream): TSG_EINVAL and *out NULL");
        test_int(tsg_render_read_string("{}", 2, "x", NULL, e, sizeof e), TSG_EINVAL,
                 "tsg_render_read_string(out NULL): TSG_EINVAL");
        tsg_render_free(NULL);
        test_str(tsg_render_plot_name((tsg_render_plot)99), "unknown", "tsg_render_plot_name(99)");
        if (r) {
            char *doc = NULL;
            size_t dlen = 0;
            FILE *f = open_memstream(&doc, &dlen);
            tsg_render_view v;
            tsg_write_json(f, p, r);
            fclose(f);
            d = NULL;
            if (tsg_render_read_string(doc, dlen, NULL, &d, e, sizeof e) == TSG_OK) {
                tsg_render_view_default(&v);
                test_int(tsg_render_state_svg(out, d, tsg_render_nsteps(d), NULL), TSG_EINVAL,
                         "tsg_render_state_svg(step nsteps): TSG_EINVAL");
                v.overlay = 1, v.overlay_step = tsg_render_nsteps(d);
                test_int(tsg_render_state_svg(out, d, 0, &v), TSG_EINVAL,
                         "  overlay_step out of range: TSG_EINVAL");
                test_int(tsg_render_state_svg(NULL, d, 0, NULL), TSG_EINVAL,
                         "  NULL out: TSG_EINVAL");
                test_int(tsg_render_plot_svg(out, d, (tsg_render_plot)9), TSG_EINVAL,
                         "tsg_render_plot_svg(plot 9): TSG_EINVAL");
                test_int(tsg_render_add_marker(d, 1, 0, "x"), TSG_EINVAL,
                         "tsg_render_add_marker(from > to): TSG_EINVAL");
                test_int(tsg_render_add_marker(d, 0, 1, NULL), TSG_EINVAL,
                         "  NULL label: TSG_EINVAL");
                test_int(tsg_render_html(out, NULL), TSG_EINVAL,
                         "tsg_render_html(NULL doc): TSG_EINVAL");
            }
            tsg_render_free(d);
            free(doc);
        }
    }
    /* tsg_explore.h */
    {
        tsg_explore_options eo;
        tsg_catalogue *c = (tsg_catalogue *)&c;
        double q[12];
        tsg_explore_options_default(&eo);
        eo.starts = 20, eo.threads = 1;
        tsg_catalogue_free(NULL);
        test_int(tsg_explore_start(NULL, &eo, 0, q), TSG_EINVAL,
                 "tsg_explore_start(NULL): TSG_EINVAL");
        test_int(tsg_explore(NULL, &eo, NULL, NULL, &c, NULL, 0) == TSG_EINVAL && c == NULL, 1,
                 "tsg_explore(NULL problem): TSG_EINVAL and *out NULL");
        if (tsg_explore(p, &eo, NULL, NULL, &c, NULL, 0) == TSG_OK && c) {
            test_int(tsg_catalogue_entry(c, tsg_catalogue_count(c)) == NULL, 1,
                     "tsg_catalogue_entry(count): NULL");
            test_int(tsg_write_catalogue_start(out, "{}", 2, c, tsg_catalogue_count(c), NULL, 0),
                     TSG_EINVAL,
                     "tsg_write_catalogue_start(k = count): TSG_EINVAL, message "
                     "may be NULL");
            tsg_catalogue_free(c);
        }
    }
    /* tsg_model.h, tsg_status.h */
    test_int(tsg_model_alloc(0) == NULL, 1, "tsg_model_alloc(0): NULL");
    test_int(tsg_model_copy(NULL) == NULL, 1, "tsg_model_copy(NULL): NULL");
    tsg_model_free(NULL);
    test_int(tsg_model_set_length(tsg_problem_model(p), 3, 1), TSG_EINVAL,
             "tsg_model_set_length(strut 3 of 3): TSG_EINVAL");
    test_int(tsg_strerror((tsg_status)999) != NULL, 1, "tsg_strerror(999): never NULL");
    fclose(out);
    free(buf);
    tsg_path_result_free(pr);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* Example 1 with every load's force replaced by `force` (JSON text). */
static tsg_problem *with_force(const char *force)
{
    return load_edited("problems/example1.json", "[0, 0, -10]", force, "example1.json");
}

/* Each message names the real cause: a zero-length tie in the start, a load
   that overflows; a load of 1e200 is no reason to refuse the path, whose
   events then scale with it (the load factor times the load is the same). */
static void causes(void)
{
    static const char zero_tie[] =
        "{\"struts\": [{\"length\": 1}, {\"length\": 1}],"
        " \"ties\": [{\"ends\": [\"E1\", \"E2\"], \"k\": 1, \"free_length\": 0.5},"
        "            {\"ends\": [\"A1\", \"E2\"], \"k\": 1, \"free_length\": 0.5}],"
        " \"loads\": [{\"strut\": 1, \"force\": [0, 0, -1]}],"
        " \"fixed\": [{\"strut\": 1, \"coords\": [\"a\", \"b\"]}],"
        " \"start\": {\"q\": [[0, 0, 0.1, 0], [0, 0, -0.1, 0]]}, \"steps\": 2}";
    tsg_problem *p = NULL;
    tsg_result *r = NULL;
    tsg_path_options po;
    tsg_path_result *a = NULL, *b = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    char msg[256] = "";
    tsg_path_options_default(&po);
    if (tsg_read_problem_string(zero_tie, sizeof zero_tie - 1, "z", &p, e, sizeof e) == TSG_OK) {
        test_int(tsg_solve(p, &r, msg, sizeof msg) == TSG_EINVAL && !r, 1,
                 "a tie of zero length in the start: tsg_solve TSG_EINVAL");
        test_int(strstr(msg, "tie tie1 (E1-E2) has length 0 there") != NULL && !strstr(msg, "nan"),
                 1, "  naming the tie: %s", msg);
        test_int(tsg_path(p, &po, &a, msg, sizeof msg) == TSG_EINVAL && !a, 1, "  tsg_path too: %s",
                 msg);
        tsg_problem_free(p);
    }
    {
        /* the same structure under loads 1e200 and 1e308 times Example 1's
           10 N: the path's events at load factors 1e-200 times Example 1's;
           the load vector of 1e308 N overflows */
        tsg_problem *small = with_force("[0, 0, -10]"), *big = with_force("[0, 0, -1e201]");
        tsg_problem *huge = with_force("[0, 0, -1e308]");
        if (small)
            tsg_path(small, &po, &a, NULL, 0);
        msg[0] = '\0';
        if (big) {
            tsg_status st = tsg_path(big, &po, &b, msg, sizeof msg);
            test_int(st <= TSG_ENOCONV && b, 1,
                     "Example 1's loads times 1e200: the path starts (it says: %s)",
                     b ? tsg_path_message(b) : msg);
        }
        if (a && b && tsg_path_nevents(a) && tsg_path_nevents(b)) {
            const tsg_event *ea = tsg_path_event(a, 0), *eb = tsg_path_event(b, 0);
            test_int(ea->kind == TSG_EVENT_BIFURCATION && eb->kind == ea->kind, 1,
                     "  its first event is Example 1's bifurcation");
            /* both located to event_tol (1e-8); the bifurcation is known to
               move by 2e-8 with the path's steps (docs/path.md) */
            test_rel(eb->load_factor * 1e200, ea->load_factor, 1e-7,
                     "  at 1e-200 times Example 1's load factor");
        }
        if (huge) {
            tsg_path_result *c = NULL;
            test_int(tsg_solve(huge, &r, msg, sizeof msg), TSG_EINVAL,
                     "a force of 1e308 (its moment about the base overflows): tsg_solve "
                     "TSG_EINVAL");
            test_int(strstr(msg, "overflow double precision") != NULL, 1, "  saying so: %s", msg);
            test_int(tsg_path(huge, &po, &c, msg, sizeof msg) == TSG_EINVAL && !c, 1,
                     "  and tsg_path: %s", msg);
        }
        tsg_problem_free(small);
        tsg_problem_free(big);
        tsg_problem_free(huge);
    }
    tsg_path_result_free(a);
    tsg_path_result_free(b);
    tsg_result_free(r);
}

int main(void)
{
    gsl_set_error_handler_off();
    streaming();
    lifetimes();
    path_stop();
    options();
    options_documented();
    api_rules();
    causes();
    return test_summary("io");
}
