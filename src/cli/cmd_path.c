/* SPDX-License-Identifier: MIT */
/* tensegrity path PROBLEM.json (docs/path.md): follows the problem's load by
   continuation and reports the events; the CSV tables (both or neither),
   then the report or JSON on standard output.  A stop signal ends the path
   where it is, written and marked interrupted. */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static void path_usage(FILE *out)
{
    fputs("Usage: tensegrity path PROBLEM.json [--json] [--csv PREFIX] [--to LAMBDA]\n"
          "                       [--branch stay|new] [--after-fold jump|follow]\n"
          "                       [--h-max H] [--stats] [--max-input BYTES]\n"
          "                       [--max-count N]\n"
          "Follows the problem's load by pseudo-arclength continuation up to load\n"
          "factor LAMBDA (default 1) and reports the events: slack ties, tops on the\n"
          "floor, struts touching (solver.contact_radius), folds (with the\n"
          "snap-through) and bifurcations.  Follower loads (turning_force \"follow\":\n"
          "\"continuous\") are solved by Newton on the residuals with their\n"
          "non-symmetric Jacobian, with no Pi and no stability class (docs/path.md).\n"
          "Ctrl-C (or SIGTERM, SIGHUP) stops the path: the points so far are written,\n"
          "marked interrupted, with exit status 1.\n",
          out);
}

typedef struct {
    const char *problem, *csv_prefix;
    int json, stats;
    tsg_read_limits limits;
    tsg_path_options po;
} path_args;

/* One of two words: *first 1 for `one`, 0 for `other`.  Returns 0, or
   EXIT_USAGE after the message. */
static int either(const char *opt, const char *arg, const char *one, const char *other,
                  int *first)
{
    if (strcmp(arg, one) && strcmp(arg, other))
        return usage_error(NULL, "%s: expected '%s' or '%s', got '%s'", opt, one, other, arg);
    *first = strcmp(arg, one) == 0;
    return 0;
}

/* Fills *a from argv (argv[0] is "path").  Returns -1 to go on, or the exit
   code (0 after --help). */
static int parse_args(int argc, char **argv, path_args *a)
{
    static const struct option options[] = {
        { "json", no_argument, NULL, 'j' },
        { "csv", required_argument, NULL, 'c' },
        { "to", required_argument, NULL, 't' },
        { "branch", required_argument, NULL, 'b' },
        { "after-fold", required_argument, NULL, 'f' },
        { "h-max", required_argument, NULL, 'H' },
        { "stats", no_argument, NULL, 'S' },
        { "help", no_argument, NULL, 'h' },
        { "max-input", required_argument, NULL, 'I' },
        { "max-count", required_argument, NULL, 'N' },
        { NULL, 0, NULL, 0 }
    };
    static const number_spec positive = { .count = 1, .min = 0, .max = HUGE_VAL,
                                          .above_min = 1 };
    int c, rc, k = 0;
    double v = 0;
    memset(a, 0, sizeof *a);
    tsg_path_options_default(&a->po);
    tsg_read_limits_default(&a->limits);
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    while ((c = getopt_long(argc, argv, "-:h", options, NULL)) != -1) {
        rc = 0;
        switch (c) {
        case 1:
            if (a->problem)
                return usage_error(NULL, "path: unexpected argument '%s'", optarg);
            a->problem = optarg;
            break;
        case 'j': a->json = 1; break;
        case 'S': a->stats = 1; break;
        case 'I': rc = parse_limit("--max-input", optarg, &a->limits.max_bytes); break;
        case 'N': rc = parse_limit("--max-count", optarg, &a->limits.max_count); break;
        case 'c':
            if (!optarg[0])
                return usage_error(NULL, "--csv: empty prefix");
            a->csv_prefix = optarg;
            break;
        case 't':
            rc = parse_number(NULL, "--to", optarg, &positive, NULL, &a->po.lambda_end);
            break;
        case 'H':
            rc = parse_number(NULL, "--h-max", optarg, &positive, NULL, &v);
            a->po.h_max = v, a->po.h_start = fmin(a->po.h_start, v);
            break;
        case 'b':
            rc = either("--branch", optarg, "stay", "new", &k);
            a->po.branch_new = !k;
            break;
        case 'f':
            rc = either("--after-fold", optarg, "jump", "follow", &k);
            a->po.after_fold = k ? TSG_AFTER_FOLD_JUMP : TSG_AFTER_FOLD_FOLLOW;
            break;
        case 'h':
            path_usage(stdout);
            return EXIT_CONVERGED;
        case ':': return usage_error(NULL, "option '%s' needs a value", argv[optind - 1]);
        default: return usage_error(NULL, "path: unknown option '%s'", argv[optind - 1]);
        }
        if (rc)
            return rc;
    }
    if (!a->problem)
        return usage_error(NULL, "path: no problem file given");
    return -1;
}

/* The tables of --csv PREFIX, as files of the command's set. */
static tsg_status write_points(FILE *f, const void *r)
{
    return tsg_write_path_csv(f, r);
}

static tsg_status write_events(FILE *f, const void *r)
{
    return tsg_write_path_events_csv(f, r);
}

/* The tables (both or neither), then standard output.  Returns the exit
   code; st is the status of the path. */
static int write_outputs(const path_args *a, const tsg_problem *p, const tsg_path_result *r,
                         tsg_status st)
{
    out_set set;
    tsg_status ws;
    int rc;
    out_init(&set);
    if (a->csv_prefix) {
        out_write(&set, a->csv_prefix, "-path.csv", write_points, r);
        out_write(&set, a->csv_prefix, "-events.csv", write_events, r);
    }
    rc = out_commit(&set);
    if (rc >= 0)
        return rc;
    ws = a->json ? tsg_write_path_json(stdout, p, r) : tsg_write_path_report(stdout, p, r);
    if (ws != TSG_OK && ws != TSG_EIO) {
        error("cannot render the path: %s", tsg_strerror(ws));
        return exit_write_failed(ws);
    }
    rc = out_flushed(stdout);
    if (rc >= 0)
        return rc;
    if (tsg_path_interrupted(r))
        error("interrupted: the path is written up to load factor %.6g (%zu points)",
              tsg_path_point_at(r, tsg_path_npoints(r) - 1)->load_factor, tsg_path_npoints(r));
    return exit_written(st);
}

int cmd_path(int argc, char **argv)
{
    tsg_problem *p = NULL;
    tsg_path_result *r = NULL;
    stop_handlers saved;
    path_args a;
    char msg[256] = "";
    double t0, t1, t2;
    tsg_status st;
    int rc = parse_args(argc, argv, &a);
    if (rc >= 0)
        return rc;
    t0 = now_ms();
    rc = read_problem(a.problem, &a.limits, &p);
    if (rc >= 0)
        return rc;
    t1 = now_ms();
    a.po.stop = stop_requested;
    stop_signals_catch(&saved);
    st = tsg_path(p, &a.po, &r, msg, sizeof msg);
    stop_signals_restore(&saved);
    t2 = now_ms();
    if (!r) {
        error("%s: %s", a.problem, msg[0] ? msg : tsg_strerror(st));
        tsg_problem_free(p);
        return exit_code(st);
    }
    rc = write_outputs(&a, p, r, st);
    if (a.stats)
        fprintf(stderr, "stats: read %.3f ms, path %.3f ms, %zu points, %zu events\n", t1 - t0,
                t2 - t1, tsg_path_npoints(r), tsg_path_nevents(r));
    tsg_path_result_free(r);
    tsg_problem_free(p);
    return rc;
}
