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
          "                       [--max-count N] [-q | -v] [--] PROBLEM.json\n"
          "\n"
          "Follows the problem's load by pseudo-arclength continuation up to load\n"
          "factor LAMBDA (default 1) and reports the events: slack ties, tops on the\n"
          "floor, struts touching (solver.contact_radius), folds (with the\n"
          "snap-through) and bifurcations.  Follower loads (turning_force \"follow\":\n"
          "\"continuous\") are solved by Newton on the residuals with their\n"
          "non-symmetric Jacobian, with no Pi and no stability class (docs/path.md).\n"
          "Ctrl-C (or SIGTERM, SIGHUP) stops the path: the points so far are written,\n"
          "marked interrupted, with exit status 1.\n"
          "\n"
          "Options:\n"
          "  --json            write the path as JSON instead of the report\n"
          "  --csv PREFIX      also write PREFIX-path.csv and PREFIX-events.csv ('-': the\n"
          "                    two tables on standard output, instead of the report)\n"
          "  --to LAMBDA       follow the load up to load factor LAMBDA (default 1)\n"
          "  --branch stay|new at a bifurcation, stay on the branch (default) or follow\n"
          "                    the crossing one\n"
          "  --after-fold jump|follow  at a fold, snap through to the stable state\n"
          "                    (default) or follow the branch past it\n"
          "  --h-max H         longest arclength step (scaled units)\n"
          "  --stats           print the times of reading and following to stderr\n"
          "  --max-input BYTES read at most BYTES of the file (default 64M)\n"
          "  --max-count N     accept counts in the file up to N (default 1000000)\n"
          "  -q, --quiet       no report on standard output (the files, --json or\n"
          "                    --csv - still written), no progress line\n"
          "  -v, --verbose     the progress line (load factor, time left) even when\n"
          "                    standard error is not a terminal, and --stats\n"
          "  -h, --help        print this help and exit\n"
          "  --                end of the options (a file name that begins with '-')\n"
          "\n"
          "Exit status:\n"
          "  0  the path reached LAMBDA\n"
          "  1  it ended early (an event it cannot go on from, no convergence, Ctrl-C):\n"
          "     the path so far is still written, saying why\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file\n"
          "  4  out of memory or internal error\n",
          out);
}

typedef struct {
    const char *problem, *csv_prefix;
    int json, stats, quiet, verbose;
    progress_line *progress;
    tsg_read_limits limits;
    tsg_path_options po;
} path_args;

/* One of two words: *first 1 for `one`, 0 for `other`.  Returns 0, or
   EXIT_USAGE after the message. */
static int either(const char *opt, const char *arg, const char *one, const char *other, int *first)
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
    static const struct option options[] = { { "json", no_argument, NULL, 'j' },
                                             { "csv", required_argument, NULL, 'c' },
                                             { "to", required_argument, NULL, 't' },
                                             { "branch", required_argument, NULL, 'b' },
                                             { "after-fold", required_argument, NULL, 'f' },
                                             { "h-max", required_argument, NULL, 'H' },
                                             { "stats", no_argument, NULL, 'S' },
                                             { "help", no_argument, NULL, 'h' },
                                             { "max-input", required_argument, NULL, 'I' },
                                             { "max-count", required_argument, NULL, 'N' },
                                             { "quiet", no_argument, NULL, 'q' },
                                             { "verbose", no_argument, NULL, 'v' },
                                             { NULL, 0, NULL, 0 } };
    static const number_spec positive = { .count = 1, .min = 0, .max = HUGE_VAL, .above_min = 1 };
    int c, rc, k = 0;
    double v = 0;
    memset(a, 0, sizeof *a);
    tsg_path_options_default(&a->po);
    tsg_read_limits_default(&a->limits);
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    while ((c = getopt_long(argc, argv, "-:hqv", options, NULL)) != -1) {
        rc = 0;
        switch (c) {
        case 1:
            if (a->problem)
                return usage_error(NULL, "path: unexpected argument '%s'", optarg);
            a->problem = optarg;
            break;
        case 'j': a->json = 1; break;
        case 'S': a->stats = 1; break;
        case 'q': a->quiet = 1; break;
        case 'v': a->verbose = 1, a->stats = 1; break;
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
        case 'h': path_usage(stdout); return EXIT_CONVERGED;
        case ':': return usage_error(NULL, "option '%s' needs a value", argv[optind - 1]);
        default: return usage_error(NULL, "path: unknown option '%s'", argv[optind - 1]);
        }
        if (rc)
            return rc;
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (a->problem)
            return usage_error(NULL, "path: unexpected argument '%s'", argv[optind]);
        a->problem = argv[optind];
    }
    if (!a->problem)
        return usage_error(NULL, "path: no problem file given");
    if (a->quiet && a->verbose)
        return usage_error(NULL, "path: -q and -v cannot both be given");
    if (out_is_stdout(a->csv_prefix) && a->json)
        return usage_error(NULL, "path: --csv - and --json both write to standard output");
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
    if (a->csv_prefix && !out_is_stdout(a->csv_prefix)) {
        out_write(&set, a->csv_prefix, "-path.csv", write_points, r);
        out_write(&set, a->csv_prefix, "-events.csv", write_events, r);
    }
    rc = out_commit(&set);
    if (rc >= 0)
        return rc;
    if (out_is_stdout(a->csv_prefix)) {
        rc = out_table_stdout(stdout, "path.csv", write_points, r);
        if (rc < 0)
            rc = out_table_stdout(stdout, "events.csv", write_events, r);
        return rc >= 0 ? rc : exit_written(st);
    }
    if (a->quiet && !a->json)
        return exit_written(st);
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

/* The progress line of a path: the load factor against the end. */
static void path_progress(double lambda, size_t npoints, void *user)
{
    const path_args *a = user;
    char what[96];
    snprintf(what, sizeof what, "load factor %.4g of %.4g, %zu points", lambda, a->po.lambda_end,
             npoints);
    progress_show(a->progress, fmin(1.0, fmax(0.0, lambda / a->po.lambda_end)), what);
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
    {
        progress_line pl;
        progress_begin(&pl, a.verbose, a.quiet);
        a.progress = &pl;
        a.po.progress = path_progress, a.po.progress_user = &a;
        stop_signals_catch(&saved);
        st = tsg_path(p, &a.po, &r, msg, sizeof msg);
        stop_signals_restore(&saved);
        progress_end(&pl);
        a.progress = NULL;
    }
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
