/* The command-line interface: parses the arguments, reads the problem, solves
   it and writes the result, and maps every outcome to a documented exit code
   (docs/output.md). */
#include <errno.h>
#include <getopt.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "tsg.h"


/* Exit codes, documented in usage() and docs/output.md. */
enum {
    EXIT_CONVERGED = 0, /* every step converged */
    EXIT_NOCONV = 1,    /* the solve did not converge (result still written) */
    EXIT_USAGE = 2,     /* usage error, or a file that cannot be read/written */
    EXIT_PROBLEM = 3,   /* bad problem file */
    EXIT_INTERNAL = 4   /* out of memory or internal error */
};

/* The CSV tables of --csv PREFIX: PREFIX-steps.csv, ... */
static const struct {
    const char *suffix;
    tsg_status (*write)(FILE *out, const tsg_result *result);
} csv_tables[] = {
    { "-steps.csv", tsg_write_csv_steps },
    { "-struts.csv", tsg_write_csv_struts },
    { "-ties.csv", tsg_write_csv_ties },
};
#define NCSV (sizeof csv_tables / sizeof csv_tables[0])

struct cli {
    const char *problem;    /* path, or "-" for standard input */
    const char *csv_prefix; /* NULL: no CSV */
    int json, all_steps, stats;
    int have_method;
    tsg_method method;
};

static void usage(FILE *out)
{
    fputs("Usage: tensegrity solve PROBLEM.json [--json] [--steps] [--csv PREFIX]\n"
          "                        [--stats] [--method NAME]\n"
          "       tensegrity --help | --version\n"
          "\n"
          "Static analysis of tensegrity structures (J. C. Correa, 2001): follows the\n"
          "load path of PROBLEM.json ('-' reads standard input) and writes the verified\n"
          "equilibria to standard output.\n"
          "\n"
          "Options:\n"
          "  --json          write the whole result as JSON instead of the report\n"
          "  --steps         report every state, not just the final one\n"
          "  --csv PREFIX    also write PREFIX-steps.csv, PREFIX-struts.csv, PREFIX-ties.csv\n"
          "  --stats         print the times of reading, solving, verifying, writing to stderr\n"
          "  --method NAME   override the problem's solver.method; known:",
          out);
    fprintf(out, " %s", tsg_method_list());
    fputs("\n"
          "  -h, --help      print this help and exit\n"
          "  -V, --version   print the version and exit\n"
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

static void error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void error(const char *fmt, ...)
{
    va_list ap;
    fputs("tensegrity: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int usage_error(const char *fmt, ...)
{
    va_list ap;
    fputs("tensegrity: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nTry 'tensegrity --help'.\n", stderr);
    return EXIT_USAGE;
}

static int unknown_method(const char *name)
{
    fprintf(stderr, "tensegrity: unknown method '%s'; known methods: %s\n", name,
            tsg_method_list());
    return EXIT_USAGE;
}

/* Fills *cli.  Returns -1 to go on, or the exit code (0 after --help or
   --version). */
static int parse_args(int argc, char **argv, struct cli *cli)
{
    static const struct option longopts[] = {
        { "json", no_argument, NULL, 'j' },
        { "steps", no_argument, NULL, 's' },
        { "csv", required_argument, NULL, 'c' },
        { "stats", no_argument, NULL, 'S' },
        { "method", required_argument, NULL, 'm' },
        { "help", no_argument, NULL, 'h' },
        { "version", no_argument, NULL, 'V' },
        { NULL, 0, NULL, 0 }
    };
    const char *command = NULL;
    int c;

    memset(cli, 0, sizeof *cli);
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    opterr = 0;
    /* "-": positional arguments come back in order as 1, so options may
       follow them even under POSIXLY_CORRECT; ":": report missing values. */
    while ((c = getopt_long(argc, argv, "-:hV", longopts, NULL)) != -1) {
        switch (c) {
        case 1:
            if (!command)
                command = optarg;
            else if (!cli->problem)
                cli->problem = optarg;
            else
                return usage_error("unexpected argument '%s'", optarg);
            break;
        case 'j': cli->json = 1; break;
        case 's': cli->all_steps = 1; break;
        case 'c': cli->csv_prefix = optarg; break;
        case 'S': cli->stats = 1; break;
        case 'm':
            if (tsg_method_from_name(optarg, &cli->method) != TSG_OK)
                return unknown_method(optarg);
            cli->have_method = 1;
            break;
        case 'h':
            usage(stdout);
            return EXIT_CONVERGED;
        case 'V':
            printf("tensegrity %s\n", TSG_VERSION);
            return EXIT_CONVERGED;
        case ':':
            return usage_error("option '%s' needs a value", argv[optind - 1]);
        default:
            if (optopt)
                return usage_error("unknown option '-%c'", optopt);
            return usage_error("unknown option '%s'", argv[optind - 1]);
        }
    }
    if (!command)
        return usage_error("no command given (the command is: solve)");
    if (strcmp(command, "solve") != 0)
        return usage_error("unknown command '%s' (the command is: solve)", command);
    if (!cli->problem)
        return usage_error("solve: no problem file given");
    if (cli->csv_prefix && !cli->csv_prefix[0])
        return usage_error("--csv: empty prefix");
    return -1;
}

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

/* Reads the problem file (or standard input for "-").  Returns -1 on
   success, or the exit code after printing why. */
static int read_problem(const char *path, tsg_problem **out)
{
    int is_stdin = strcmp(path, "-") == 0;
    FILE *in = is_stdin ? stdin : fopen(path, "r");
    tsg_error err;
    tsg_status st;

    if (!in) {
        error("%s: %s", path, strerror(errno));
        return EXIT_USAGE;
    }
    memset(&err, 0, sizeof err);
    st = tsg_read_problem(in, is_stdin ? "<stdin>" : path, out, &err);
    if (!is_stdin)
        fclose(in);
    if (st == TSG_OK)
        return -1;
    error("%s", err.message[0] ? err.message : tsg_strerror(st));
    switch (st) {
    case TSG_EIO: return EXIT_USAGE;
    case TSG_ENOMEM: return EXIT_INTERNAL;
    default: return EXIT_PROBLEM;
    }
}

/* Exit code of a solve that returned no result. */
static int solve_failure(tsg_status st)
{
    switch (st) {
    case TSG_EINVAL:
    case TSG_EPARSE: return EXIT_PROBLEM;
    case TSG_EBACKEND: return EXIT_USAGE;
    case TSG_ENOCONV:
    case TSG_ESINGULAR:
    case TSG_EDOMAIN: return EXIT_NOCONV;
    default: return EXIT_INTERNAL;
    }
}

/* Renders the report or the JSON into a new buffer (*buf, *len; free()). */
static int render(const struct cli *cli, const tsg_problem *p, const tsg_result *r,
                  char **buf, size_t *len)
{
    FILE *mem = open_memstream(buf, len);
    tsg_status st;
    if (!mem) {
        error("cannot allocate the output buffer: %s", strerror(errno));
        return EXIT_INTERNAL;
    }
    st = cli->json ? tsg_write_json(mem, p, r)
                   : tsg_write_report(mem, p, r, cli->all_steps ? TSG_WRITE_ALL_STEPS : 0);
    if (fclose(mem) != 0 || st != TSG_OK) {
        error("cannot render the output: %s", tsg_strerror(st == TSG_OK ? TSG_ENOMEM : st));
        return EXIT_INTERNAL;
    }
    return -1;
}

/* Writes one CSV table to a new temporary file beside its final name
   (tmp receives that name).  Returns 0, or -1 after printing why. */
static int write_csv_temp(const char *final, char *tmp, size_t tmplen,
                          tsg_status (*write)(FILE *, const tsg_result *),
                          const tsg_result *r, mode_t mode)
{
    FILE *f;
    int fd, failed = 0;
    snprintf(tmp, tmplen, "%s.XXXXXX", final);
    fd = mkstemp(tmp);
    if (fd < 0) {
        error("cannot write %s: %s", final, strerror(errno));
        tmp[0] = '\0';
        return -1;
    }
    if (fchmod(fd, mode) != 0 || !(f = fdopen(fd, "w"))) {
        error("cannot write %s: %s", final, strerror(errno));
        close(fd);
        return -1;
    }
    errno = 0;
    if (write(f, r) != TSG_OK)
        failed = errno ? errno : EIO;
    if (fclose(f) != 0 && !failed)
        failed = errno ? errno : EIO;
    if (failed) {
        error("cannot write %s: %s", final, strerror(failed));
        return -1;
    }
    return 0;
}

/* --csv PREFIX: all three tables, or none of them.  Returns -1 on success,
   or the exit code. */
static int write_csv(const char *prefix, const tsg_result *r)
{
    size_t plen = strlen(prefix), i, namelen = plen + 32;
    char *final[NCSV] = { NULL }, *tmp[NCSV] = { NULL };
    mode_t mask = umask(0);
    int rc = -1;

    umask(mask);
    for (i = 0; i < NCSV; i++) {
        final[i] = malloc(namelen);
        tmp[i] = calloc(1, namelen);
        if (!final[i] || !tmp[i]) {
            error("%s", tsg_strerror(TSG_ENOMEM));
            rc = EXIT_INTERNAL;
            goto out;
        }
        snprintf(final[i], namelen, "%s%s", prefix, csv_tables[i].suffix);
    }
    for (i = 0; i < NCSV && rc < 0; i++)
        if (write_csv_temp(final[i], tmp[i], namelen, csv_tables[i].write, r,
                           0666 & ~mask) != 0)
            rc = EXIT_USAGE;
    for (i = 0; i < NCSV && rc < 0; i++) {
        if (rename(tmp[i], final[i]) != 0) {
            error("cannot write %s: %s", final[i], strerror(errno));
            rc = EXIT_USAGE;
        } else {
            tmp[i][0] = '\0';
        }
    }
out:
    for (i = 0; i < NCSV; i++) {
        if (tmp[i] && tmp[i][0])
            remove(tmp[i]);
        free(final[i]);
        free(tmp[i]);
    }
    return rc;
}

static int total_iterations(const tsg_result *r)
{
    size_t i, n = tsg_result_nsteps(r);
    int total = 0;
    for (i = 0; i < n; i++)
        total += tsg_result_step(r, i)->iterations;
    return total;
}

/* --stats: the times of reading and writing measured here, and the
   library's own split of tsg_solve into solving and verifying. */
static void print_stats(const tsg_result *r, double read_ms, double write_ms)
{
    double solve_s, verify_s;
    tsg_result_timing(r, &solve_s, &verify_s);
    fprintf(stderr, "stats: read %.3f ms, solve %.3f ms, verify %.3f ms, write %.3f ms, "
            "%zu states, %d iterations\n", read_ms, 1e3 * solve_s, 1e3 * verify_s, write_ms,
            tsg_result_nsteps(r), total_iterations(r));
}

/* tensegrity solve: read, solve, render, write.  Returns the exit code. */
static int run_solve(const struct cli *cli)
{
    tsg_problem *problem = NULL;
    tsg_result *result = NULL;
    char message[512] = "", *buf = NULL;
    size_t len = 0;
    double t0, t_read, t_solve, t_write;
    tsg_status st;
    int rc;

    t0 = now_ms();
    rc = read_problem(cli->problem, &problem);
    if (rc >= 0)
        goto out;
    if (cli->have_method)
        tsg_problem_options(problem)->method = cli->method;
    t_read = now_ms();

    st = tsg_solve(problem, &result, message, sizeof message);
    t_solve = now_ms();
    if (!result) {
        error("%s: %s", cli->problem, message[0] ? message : tsg_strerror(st));
        rc = solve_failure(st);
        goto out;
    }

    rc = render(cli, problem, result, &buf, &len);
    if (rc >= 0)
        goto out;
    if (cli->csv_prefix) {
        rc = write_csv(cli->csv_prefix, result);
        if (rc >= 0)
            goto out;
    }
    if (fwrite(buf, 1, len, stdout) != len || fflush(stdout) != 0) {
        error("write error on standard output: %s", strerror(errno));
        rc = EXIT_USAGE;
        goto out;
    }
    t_write = now_ms();
    rc = tsg_result_status(result) == TSG_OK ? EXIT_CONVERGED : EXIT_NOCONV;
    if (cli->stats)
        print_stats(result, t_read - t0, t_write - t_solve);
out:
    free(buf);
    tsg_result_free(result);
    tsg_problem_free(problem);
    return rc;
}

int main(int argc, char **argv)
{
    struct cli cli;
    int rc;

    gsl_set_error_handler_off();
    rc = parse_args(argc, argv, &cli);
    if (rc < 0)
        rc = run_solve(&cli);
    if (fclose(stdout) != 0) {
        error("write error on standard output: %s", strerror(errno));
        if (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)
            rc = EXIT_USAGE;
    }
    return rc;
}
