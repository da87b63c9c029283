/* SPDX-License-Identifier: MIT */
/* tensegrity solve PROBLEM.json (docs/output.md): reads the problem, follows
   its load path with the states written as they come (the CSV tables into
   their files, the JSON and --steps report into spools), then writes the
   files (the CSV tables and, with --render DIR, the pictures: all or none)
   and standard output. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

/* The CSV tables of --csv PREFIX: PREFIX-steps.csv, ... (docs/output.md):
   a thesis model's, and a structure of nodes' (tsg_model_is_general). */
#define NCSV 5
typedef struct {
    size_t n;
    const char *suffix[NCSV];
    tsg_format format[NCSV];
} csv_tables;
static const csv_tables thesis_tables = { 3,
                                          { "-steps.csv", "-struts.csv", "-ties.csv" },
                                          { TSG_FORMAT_CSV_STEPS, TSG_FORMAT_CSV_STRUTS,
                                            TSG_FORMAT_CSV_TIES } };
static const csv_tables node_tables = {
    5,
    { "-steps.csv", "-nodes.csv", "-members.csv", "-reactions.csv", "-strut_loads.csv" },
    { TSG_FORMAT_CSV_STEPS, TSG_FORMAT_CSV_NODES, TSG_FORMAT_CSV_MEMBERS, TSG_FORMAT_CSV_REACTIONS,
      TSG_FORMAT_CSV_STRUT_LOADS }
};

/* What solve writes as the states come, from tsg_solve_stream's callback:
   the CSV tables into their files, the JSON states (for --json and
   --render) and the report's states (for --steps) into spools. */
typedef struct {
    const tsg_problem *problem;
    out_set *files;
    const csv_tables *tables; /* the model's tables */
    FILE *csv[NCSV];
    spool csvsp[NCSV]; /* --csv -: the tables, for standard output in turn */
    spool json, report;
    progress_line progress;
    int rc; /* -1, or the exit code of a failure (said) */
} solve_out;

/* One state into a spool: TSG_OK, or TSG_EIO after saying why. */
static tsg_status spool_state(solve_out *so, spool *sp, tsg_format format, const tsg_result *r,
                              size_t i)
{
    tsg_status st;
    if (!sp->f)
        return TSG_OK;
    st = tsg_write_state(sp->f, format, r, i);
    if (st != TSG_OK) {
        error("cannot write a state of the output: %s",
              st == TSG_EIO ? strerror(errno ? errno : EIO) : tsg_strerror(st));
        so->rc = exit_write_failed(st);
        return st;
    }
    if (spool_check(sp) != 0) {
        so->rc = EXIT_USAGE;
        return TSG_EIO;
    }
    return TSG_OK;
}

static tsg_status solve_on_state(const tsg_result *r, size_t i, void *user)
{
    solve_out *so = user;
    tsg_status st = TSG_OK;
    size_t k;
    {
        const size_t n = tsg_problem_steps(so->problem);
        char what[64];
        snprintf(what, sizeof what, "state %zu of %zu", i, n);
        progress_show(&so->progress, n ? (double)i / (double)n : 1.0, what);
    }
    for (k = 0; k < so->tables->n && st == TSG_OK; k++) {
        if (!so->csv[k])
            continue;
        errno = 0;
        if (i == 0)
            st = tsg_write_head(so->csv[k], so->tables->format[k], so->problem, r);
        if (st == TSG_OK)
            st = tsg_write_state(so->csv[k], so->tables->format[k], r, i);
        if (st != TSG_OK && so->csvsp[k].f) {
            error("cannot write a state of the CSV tables: %s", tsg_strerror(st));
            so->rc = exit_write_failed(st);
            so->csv[k] = NULL;
        } else if (st != TSG_OK) {
            out_close(so->files, so->csv[k], st);
            so->csv[k] = NULL;
            so->rc = so->files->rc;
        }
    }
    if (st == TSG_OK)
        st = spool_state(so, &so->json, TSG_FORMAT_JSON, r, i);
    if (st == TSG_OK)
        st = spool_state(so, &so->report, TSG_FORMAT_REPORT, r, i);
    return st;
}

/* The whole document of `format` to out: its head, the spooled states (or
   the result's last state, sp NULL) and its tail.  Returns -1, or the exit
   code after saying why (a write error of out is left to the caller). */
static int write_document(FILE *out, tsg_format format, const tsg_problem *p, const tsg_result *r,
                          spool *sp)
{
    tsg_status st = tsg_write_head(out, format, p, r);
    if (st == TSG_OK && sp && spool_copy(sp, out) != 0)
        return EXIT_USAGE;
    if (st == TSG_OK && !sp)
        st = tsg_write_state(out, format, r, tsg_result_nsteps(r) - 1);
    if (st == TSG_OK)
        st = tsg_write_tail(out, format, p, r);
    if (st == TSG_EIO)
        return -1; /* the caller's check of out says it */
    if (st != TSG_OK) {
        error("cannot render the output: %s", tsg_strerror(st));
        return EXIT_INTERNAL;
    }
    return -1;
}

/* --stats: the times of reading and writing measured here, and the
   library's own split of tsg_solve into solving and verifying. */
static void print_stats(const tsg_result *r, double read_ms, double write_ms)
{
    double solve_s, verify_s;
    tsg_result_timing(r, &solve_s, &verify_s);
    fprintf(stderr,
            "stats: read %.3f ms, solve %.3f ms, verify %.3f ms, write %.3f ms, "
            "%zu states, %ld iterations\n",
            read_ms, 1e3 * solve_s, 1e3 * verify_s, write_ms, tsg_result_nsteps(r),
            tsg_result_iterations(r));
}

/* solve --render DIR: the result goes through its JSON document (the
   spooled states between its head and its tail) and the reader of
   tsg_render_read, the one path of tensegrity render. */
static int render_solved(const solve_args *a, const tsg_problem *p, const tsg_result *r,
                         spool *states, out_set *set, pictures **run)
{
    spool doc;
    tsg_render_doc *rd = NULL;
    size_t bytes = 0;
    char err[TSG_MESSAGE_MAX] = "";
    tsg_status st;
    int rc;
    if (spool_open(&doc) != 0)
        return EXIT_INTERNAL;
    rc = write_document(doc.f, TSG_FORMAT_JSON, p, r, states);
    if (rc < 0 && (fflush(doc.f) != 0 || ferror(doc.f))) {
        error("cannot write the result for its pictures: %s", strerror(errno ? errno : EIO));
        rc = EXIT_USAGE;
    }
    if (rc >= 0) {
        spool_close(&doc);
        return rc;
    }
    memset(err, 0, sizeof err);
    if (doc.on_disk) {
        rewind(doc.f);
        st = tsg_render_read(doc.f, "<result>", &rd, err, sizeof err);
    } else {
        st = tsg_render_read_string(doc.buf, doc.len, "<result>", &rd, err, sizeof err);
    }
    spool_close(&doc);
    if (st != TSG_OK) {
        error("internal error: the result does not read back: %s", err);
        return EXIT_INTERNAL;
    }
    rc = pictures_draw(a, a->render_dir, rd, set, run, &bytes);
    tsg_render_free(rd);
    return rc;
}

static void solve_usage(FILE *out)
{
    fputs("Usage: tensegrity solve PROBLEM.json [--json] [--steps] [--csv PREFIX]\n"
          "                        [--stats] [--method NAME] [--output LIST]\n"
          "                        [--render DIR [--all] [--labels] [--overlay STATE]\n"
          "                        [--azimuth DEG] [--elevation DEG]] [--max-input BYTES]\n"
          "                        [--max-count N] [-q | -v] [--] PROBLEM.json\n"
          "\n"
          "Follows the load path of PROBLEM.json ('-' reads standard input) in its load\n"
          "steps and writes the verified equilibria: the final state (every state with\n"
          "--steps) as a report, or the whole result as JSON.\n"
          "\n"
          "Options:\n"
          "  --json          write the whole result as JSON instead of the report\n"
          "  --steps         report every state, not just the final one\n"
          "  --csv PREFIX    also write PREFIX-steps.csv, PREFIX-struts.csv, PREFIX-ties.csv\n"
          "                  (a structure of nodes: PREFIX-steps.csv, PREFIX-nodes.csv,\n"
          "                  PREFIX-members.csv, PREFIX-reactions.csv,\n"
          "                  PREFIX-strut_loads.csv; '-': the tables on\n"
          "                  standard output, instead of the report)\n"
          "  --stats         print the times of reading, solving, verifying, writing to\n"
          "                  stderr\n"
          "  --method NAME   override the problem's solver.method; known:",
          out);
    fprintf(out, " %s\n", tsg_method_list());
    fputs("  --output LIST   compute only these items, comma-separated (overrides the\n"
          "                  problem's \"output\"): newton3, plucker, stability,\n"
          "                  eigenvalues, contact, steps, events, comparison; or all, or\n"
          "                  none\n"
          "  --render DIR    also draw the result into DIR, as tensegrity render does,\n"
          "                  with its drawing options (tensegrity --help)\n"
          "  --max-input BYTES  read at most BYTES of the file (default 64M)\n"
          "  --max-count N   accept counts (struts, ties, loads, steps) up to N (default\n"
          "                  1000000)\n"
          "  -q, --quiet     no report on standard output (the files, --json or --csv -\n"
          "                  still written), no progress line\n"
          "  -v, --verbose   the progress line (steps, time left) even when standard\n"
          "                  error is not a terminal, and --stats\n"
          "  -h, --help      print this help and exit\n"
          "  --              end of the options (a file name that begins with '-')\n"
          "\n"
          "Exit status:\n"
          "  0  every step converged\n"
          "  1  the solve did not converge (the result is still written, saying so)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file (the reason is printed on stderr)\n"
          "  4  out of memory or internal error\n"
          "\n"
          "The output formats are described in docs/output.md.\n",
          out);
}

/* The checks of solve's options.  Returns -1 to go on, or the exit code. */
static int check_args(const solve_args *a)
{
    if (!a->file)
        return usage_error(NULL, "solve: no problem file given");
    if (a->render_only)
        return usage_error(NULL, "solve: --out is an option of render (solve draws with "
                                 "--render DIR)");
    if (!a->render_dir && (a->all || a->labels || a->forces || a->have_node || a->have_component ||
                           a->have_overlay || a->have_view))
        return usage_error(NULL, "solve: the drawing options need --render DIR");
    if (a->render_dir && !a->render_dir[0])
        return usage_error(NULL, "--render: empty directory name");
    if (a->csv_prefix && !a->csv_prefix[0])
        return usage_error(NULL, "--csv: empty prefix");
    if (out_is_stdout(a->csv_prefix) && a->json)
        return usage_error(NULL, "solve: --csv - and --json both write to standard output");
    return -1;
}

/* --method and --output into the problem's options: what is computed (the
   problem's "output", or --output) is what this output shows: the report
   leaves out the Pluecker coordinates, and the states before the last
   unless --steps. */
static void apply_args(const solve_args *a, tsg_problem *problem)
{
    tsg_options *o = tsg_problem_options(problem);
    unsigned shows = TSG_OUTPUT_ALL;
    if (a->have_method)
        o->method = a->method;
    if (a->have_output)
        o->output = a->output;
    if (!a->json && !a->csv_prefix && !a->render_dir)
        shows &= ~(unsigned)(TSG_OUTPUT_PLUCKER | (a->all_steps ? 0 : TSG_OUTPUT_STEPS));
    o->output &= shows;
}

/* Opens what the states are written to as they come: the CSV tables (as
   files of the set) and the spools.  Returns -1, or the exit code. */
static int open_outputs(const solve_args *a, solve_out *so)
{
    size_t k;
    so->tables =
        tsg_model_is_general(tsg_problem_model_const(so->problem)) ? &node_tables : &thesis_tables;
    for (k = 0; out_is_stdout(a->csv_prefix) && k < so->tables->n; k++) {
        if (spool_open(&so->csvsp[k]) != 0)
            return EXIT_INTERNAL;
        so->csv[k] = so->csvsp[k].f;
    }
    for (k = 0; a->csv_prefix && !out_is_stdout(a->csv_prefix) && k < so->tables->n; k++)
        if (!(so->csv[k] = out_open(so->files, a->csv_prefix, so->tables->suffix[k])))
            return so->files->rc;
    if (((a->json || a->render_dir) && spool_open(&so->json) != 0) ||
        (!a->json && a->all_steps && spool_open(&so->report) != 0))
        return EXIT_INTERNAL;
    return -1;
}

/* The files of a finished solve (the tails of the CSV tables, the
   pictures) and standard output.  Returns the exit code. */
static int write_outputs(const solve_args *a, const tsg_problem *problem, const tsg_result *result,
                         solve_out *so, pictures **run)
{
    size_t k;
    int rc = -1;
    for (k = 0; k < so->tables->n; k++)
        if (so->csv[k] && so->csvsp[k].f) {
            if (tsg_write_tail(so->csv[k], so->tables->format[k], problem, result) != TSG_OK ||
                spool_check(&so->csvsp[k]) != 0)
                return EXIT_USAGE;
            so->csv[k] = NULL;
        } else if (so->csv[k]) {
            errno = 0;
            out_close(so->files, so->csv[k],
                      tsg_write_tail(so->csv[k], so->tables->format[k], problem, result));
            so->csv[k] = NULL;
        }
    if (a->render_dir && so->files->rc < 0)
        rc = render_solved(a, problem, result, &so->json, so->files, run);
    if (rc >= 0)
        return rc;
    rc = out_commit(so->files);
    pictures_done(*run, rc, 0);
    *run = NULL;
    if (rc >= 0)
        return rc;
    if (out_is_stdout(a->csv_prefix)) {
        /* --csv -: the tables in turn, each after a line with its name */
        for (k = 0; k < so->tables->n && rc < 0; k++) {
            printf("# %s\n", so->tables->suffix[k] + 1);
            if (spool_copy(&so->csvsp[k], stdout) != 0)
                rc = EXIT_USAGE;
            else
                putchar('\n');
        }
        if (rc < 0)
            rc = out_flushed(stdout);
        return rc >= 0 ? rc : exit_written(tsg_result_status(result));
    }
    if (a->quiet && !a->json)
        return exit_written(tsg_result_status(result));
    rc = write_document(stdout, a->json ? TSG_FORMAT_JSON : TSG_FORMAT_REPORT, problem, result,
                        a->json        ? &so->json
                        : a->all_steps ? &so->report
                                       : NULL);
    if (rc < 0)
        rc = out_flushed(stdout);
    return rc >= 0 ? rc : exit_written(tsg_result_status(result));
}

int cmd_solve(int argc, char **argv)
{
    tsg_problem *problem = NULL;
    tsg_result *result = NULL;
    pictures *run = NULL;
    out_set files;
    solve_out so;
    solve_args a;
    char message[512] = "";
    double t0, t_read, t_solve;
    tsg_status st;
    int rc = solve_args_parse(argc, argv, &a);
    if (rc < 0 && a.help) {
        solve_usage(stdout);
        return EXIT_CONVERGED;
    }
    if (rc < 0)
        rc = check_args(&a);
    if (rc >= 0)
        return rc;
    memset(&so, 0, sizeof so);
    so.rc = -1;
    out_init(&files);
    so.files = &files;
    t0 = now_ms();
    rc = read_problem(a.file, &a.limits, &problem);
    if (rc < 0)
        rc = refuse_follower(a.file, problem, "solve");
    if (rc >= 0)
        goto out;
    apply_args(&a, problem);
    t_read = now_ms();
    so.problem = problem;
    rc = open_outputs(&a, &so);
    if (rc >= 0)
        goto out;
    progress_begin(&so.progress, a.verbose, a.quiet);
    st = tsg_solve_stream(problem, solve_on_state, &so, &result, message, sizeof message);
    progress_end(&so.progress);
    t_solve = now_ms();
    if (!result) {
        if (so.rc >= 0) {
            rc = so.rc; /* a write failed, and said so */
        } else {
            error("%s: %s", a.file, message[0] ? message : tsg_strerror(st));
            rc = exit_code(st);
        }
        goto out;
    }
    rc = write_outputs(&a, problem, result, &so, &run);
    if (a.stats && rc <= EXIT_NOCONV)
        print_stats(result, t_read - t0, now_ms() - t_solve);
out:
    if (files.n)
        out_abort(&files); /* a failure before the files were complete: none of them */
    pictures_done(run, EXIT_USAGE, 0);
    spool_close(&so.json);
    spool_close(&so.report);
    {
        size_t k;
        for (k = 0; k < NCSV; k++)
            spool_close(&so.csvsp[k]);
    }
    tsg_result_free(result);
    tsg_problem_free(problem);
    return rc;
}
