/* The command-line interface: parses the arguments, reads the problem, solves
   it and writes the result, and maps every outcome to a documented exit code
   (docs/output.md). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "tsg.h"
#include "tsg_path.h"
#include "tsg_render.h"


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
    /* tensegrity render RESULT --out DIR, and solve --render DIR
       (docs/render.md) */
    int render_cmd;         /* the command is render; problem is the result */
    const char *render_dir; /* --out DIR or --render DIR; NULL: no pictures */
    int render_labels, render_all, have_overlay, have_view;
    size_t overlay;
    double azimuth, elevation;
};

static void usage(FILE *out)
{
    fputs("Usage: tensegrity solve PROBLEM.json [--json] [--steps] [--csv PREFIX]\n"
          "                        [--stats] [--method NAME]\n"
          "       tensegrity render RESULT.json --out DIR [--all] [--labels]\n"
          "                        [--overlay STATE] [--azimuth DEG] [--elevation DEG]\n"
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
          "  --render DIR    also draw the result into DIR, as tensegrity render does\n"
          "  --method NAME   override the problem's solver.method; known:",
          out);
    fprintf(out, " %s", tsg_method_list());
    fputs("\n"
          "\n"
          "Render (RESULT.json is the output of solve --json; '-' reads standard input):\n"
          "  --out DIR       write the pictures into DIR (created if missing): the final\n"
          "                  state's state-NNN-3d.svg and state-NNN-plan.svg, plot-*.svg,\n"
          "                  viewer.html; the names written are printed\n"
          "  --all           draw every state, not only the final one\n"
          "  --labels        label the strut ends A1.., E1..\n"
          "  --overlay STATE draw state STATE (0 = the start) faint under each state\n"
          "  --azimuth DEG   3D view direction (default -37.5; 0 looks along +y)\n"
          "  --elevation DEG 3D view elevation, -90 to 90 (default 30)\n"
          "  -h, --help      print this help and exit\n"
          "  -V, --version   print the version and exit\n"
          "\n"
          "Exit status:\n"
          "  0  every step converged\n"
          "  1  the solve did not converge (the result is still written, saying so)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file or result file (the reason is printed on stderr)\n"
          "  4  out of memory or internal error\n"
          "\n"
          "The output formats are described in docs/output.md, the pictures in\n"
          "docs/render.md.\n",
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

/* The checks of `tensegrity render`.  Returns -1 to go on, or the exit code. */
static int render_args(struct cli *cli, const char *out_dir, int solve_only)
{
    static const struct {
        int c;
        const char *name;
    } solve_options[] = { { 'j', "--json" }, { 's', "--steps" }, { 'c', "--csv" },
                          { 'R', "--render" }, { 'm', "--method" } };
    size_t i;
    cli->render_cmd = 1;
    for (i = 0; i < sizeof solve_options / sizeof solve_options[0]; i++)
        if (solve_only == solve_options[i].c)
            return usage_error("render: %s is an option of solve", solve_options[i].name);
    if (!cli->problem)
        return usage_error("render: no result file given (the output of solve --json)");
    if (!out_dir)
        return usage_error("render: no output directory given (--out DIR)");
    if (!out_dir[0])
        return usage_error("--out: empty directory name");
    cli->render_dir = out_dir;
    return -1;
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
        { "render", required_argument, NULL, 'R' },
        { "out", required_argument, NULL, 'o' },
        { "all", no_argument, NULL, 'a' },
        { "labels", no_argument, NULL, 'l' },
        { "overlay", required_argument, NULL, 'O' },
        { "azimuth", required_argument, NULL, 'z' },
        { "elevation", required_argument, NULL, 'e' },
        { NULL, 0, NULL, 0 }
    };
    const char *command = NULL, *out_dir = NULL;
    int c, solve_only = 0, render_only = 0;
    char *end;

    memset(cli, 0, sizeof *cli);
    {
        tsg_render_view v;
        tsg_render_view_default(&v);
        cli->azimuth = v.azimuth_deg, cli->elevation = v.elevation_deg;
    }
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
        case 'j': cli->json = 1, solve_only = 'j'; break;
        case 's': cli->all_steps = 1, solve_only = 's'; break;
        case 'c': cli->csv_prefix = optarg, solve_only = 'c'; break;
        case 'S': cli->stats = 1; break;
        case 'R': cli->render_dir = optarg, solve_only = 'R'; break;
        case 'o': out_dir = optarg, render_only = 'o'; break;
        case 'a': cli->render_all = 1; break;
        case 'l': cli->render_labels = 1; break;
        case 'O': {
            unsigned long v;
            errno = 0;
            v = strtoul(optarg, &end, 10);
            if (!optarg[0] || *end || errno || optarg[0] == '-')
                return usage_error("--overlay: expected a state number (0 = the start), got '%s'",
                                   optarg);
            cli->overlay = v, cli->have_overlay = 1;
            break;
        }
        case 'z':
        case 'e': {
            double v = strtod(optarg, &end);
            int ok = optarg[0] && !*end && isfinite(v);
            if (c == 'z' && !ok)
                return usage_error("--azimuth: expected a number of degrees, got '%s'", optarg);
            if (c == 'e' && (!ok || v < -90 || v > 90))
                return usage_error("--elevation: expected a number of degrees from -90 to 90, "
                                   "got '%s'", optarg);
            *(c == 'z' ? &cli->azimuth : &cli->elevation) = v;
            cli->have_view = 1;
            break;
        }
        case 'm':
            if (tsg_method_from_name(optarg, &cli->method) != TSG_OK)
                return unknown_method(optarg);
            cli->have_method = 1, solve_only = 'm';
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
        return usage_error("no command given (the commands are: solve, render)");
    if (strcmp(command, "render") == 0)
        return render_args(cli, out_dir, solve_only);
    if (strcmp(command, "solve") != 0)
        return usage_error("unknown command '%s' (the commands are: solve, render)", command);
    if (!cli->problem)
        return usage_error("solve: no problem file given");
    if (render_only)
        return usage_error("solve: --out is an option of render (solve draws with --render DIR)");
    if (!cli->render_dir && (cli->render_all || cli->render_labels || cli->have_overlay
                             || cli->have_view))
        return usage_error("solve: the drawing options need --render DIR");
    if (cli->render_dir && !cli->render_dir[0])
        return usage_error("--render: empty directory name");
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

/* ------------------------------------------- pictures (docs/render.md) */

/* One file of the pictures: a drawing of a state, a plot or the viewer. */
struct picture {
    char name[48]; /* file name inside the directory */
    int kind;      /* 0 a drawing of a state, 1 a plot, 2 the viewer */
    size_t step;
    tsg_render_view view;
    tsg_render_plot plot;
};

static tsg_status draw_picture(FILE *f, const tsg_render_doc *doc, const struct picture *p)
{
    switch (p->kind) {
    case 0: return tsg_render_state_svg(f, doc, p->step, &p->view);
    case 1: return tsg_render_plot_svg(f, doc, p->plot);
    default: return tsg_render_html(f, doc);
    }
}

/* Creates dir and its missing parents (mode 0777 less the umask).  Returns
   0, or -1 after printing why. */
static int make_dir(const char *dir)
{
    char *path = malloc(strlen(dir) + 1), *p;
    struct stat sb;
    int rc = 0;
    if (!path) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return -1;
    }
    strcpy(path, dir);
    for (p = path + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) {
                error("cannot create %s: %s", path, strerror(errno));
                rc = -1;
                break;
            }
            *p = saved;
            if (!saved)
                break;
        }
    }
    if (rc == 0 && stat(dir, &sb) != 0) {
        error("cannot write into %s: %s", dir, strerror(errno));
        rc = -1;
    } else if (rc == 0 && !S_ISDIR(sb.st_mode)) {
        error("cannot write into %s: %s", dir, strerror(ENOTDIR));
        rc = -1;
    }
    free(path);
    return rc;
}

/* Writes one picture to a temporary file beside DIR/NAME and renames it
   when complete.  Adds its size to *bytes; prints its name if list.
   Returns -1, or the exit code after printing why. */
static int write_picture(const char *dir, size_t dlen, const struct picture *pic,
                         const tsg_render_doc *doc, mode_t mode, size_t *bytes, int list)
{
    size_t len = dlen + strlen(pic->name) + 16;
    char *final = malloc(len), *tmp = malloc(len);
    FILE *f = NULL;
    int fd, failed = 0, rc = -1;
    long size = 0;
    tsg_status st;
    if (!final || !tmp) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    snprintf(final, len, "%.*s/%s", (int)dlen, dir, pic->name);
    snprintf(tmp, len, "%s.XXXXXX", final);
    fd = mkstemp(tmp);
    if (fd < 0) {
        error("cannot write %s: %s", final, strerror(errno));
        tmp[0] = '\0';
        rc = EXIT_USAGE;
        goto out;
    }
    if (fchmod(fd, mode) != 0 || !(f = fdopen(fd, "w"))) {
        error("cannot write %s: %s", final, strerror(errno));
        close(fd);
        rc = EXIT_USAGE;
        goto out;
    }
    errno = 0;
    st = draw_picture(f, doc, pic);
    if (st == TSG_EIO)
        failed = errno ? errno : EIO;
    size = ftell(f);
    if (fclose(f) != 0 && !failed)
        failed = errno ? errno : EIO;
    if (st != TSG_OK && st != TSG_EIO) {
        error("cannot draw %s: %s", final, tsg_strerror(st));
        rc = EXIT_INTERNAL;
        goto out;
    }
    if (failed) {
        error("cannot write %s: %s", final, strerror(failed));
        rc = EXIT_USAGE;
        goto out;
    }
    if (rename(tmp, final) != 0) {
        error("cannot write %s: %s", final, strerror(errno));
        rc = EXIT_USAGE;
        goto out;
    }
    tmp[0] = '\0';
    *bytes += size > 0 ? (size_t)size : 0;
    if (list)
        printf("%s\n", final);
out:
    if (tmp && tmp[0])
        remove(tmp);
    free(final);
    free(tmp);
    return rc;
}

/* Draws doc into cli->render_dir: the final state (every state with --all)
   in 3D and in plan, the plots, the viewer.  Returns -1, or the exit code. */
static int render_pictures(const struct cli *cli, const tsg_render_doc *doc, int list,
                           size_t *nfiles, size_t *bytes)
{
    size_t nsteps = tsg_render_nsteps(doc), first = cli->render_all ? 0 : nsteps - 1;
    size_t npics = 2 * (nsteps - first) + TSG_RENDER_NPLOTS + 1, i, k = 0;
    size_t dlen = strlen(cli->render_dir);
    struct picture *pics;
    mode_t mask = umask(0);
    int rc = -1;

    umask(mask);
    if (cli->have_overlay && cli->overlay >= nsteps) {
        error("--overlay %zu: the result has states 0 to %zu", cli->overlay, nsteps - 1);
        return EXIT_USAGE;
    }
    while (dlen > 1 && cli->render_dir[dlen - 1] == '/')
        dlen--;
    pics = calloc(npics, sizeof *pics);
    if (!pics) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = first; i < nsteps; i++) {
        struct picture *p3 = &pics[k++], *pp = &pics[k++];
        p3->kind = pp->kind = 0;
        p3->step = pp->step = i;
        snprintf(p3->name, sizeof p3->name, "state-%03zu-3d.svg", i);
        snprintf(pp->name, sizeof pp->name, "state-%03zu-plan.svg", i);
        tsg_render_view_default(&p3->view);
        p3->view.azimuth_deg = cli->azimuth;
        p3->view.elevation_deg = cli->elevation;
        tsg_render_view_plan(&pp->view);
        p3->view.labels = pp->view.labels = cli->render_labels;
        p3->view.overlay = pp->view.overlay = cli->have_overlay;
        p3->view.overlay_step = pp->view.overlay_step = cli->overlay;
    }
    for (i = 0; i < TSG_RENDER_NPLOTS; i++) {
        pics[k].kind = 1;
        pics[k].plot = (tsg_render_plot)i;
        snprintf(pics[k++].name, sizeof pics[0].name, "plot-%s.svg",
                 tsg_render_plot_name((tsg_render_plot)i));
    }
    pics[k].kind = 2;
    snprintf(pics[k++].name, sizeof pics[0].name, "viewer.html");

    if (make_dir(cli->render_dir) != 0)
        rc = EXIT_USAGE;
    for (i = 0; i < k && rc < 0; i++)
        rc = write_picture(cli->render_dir, dlen, &pics[i], doc, 0666 & ~mask, bytes, list);
    *nfiles = rc < 0 ? k : i;
    free(pics);
    return rc;
}

/* solve --render DIR: the result goes through its JSON document and the
   reader of tsg_render_read, the one path of tensegrity render. */
static int render_solved(const struct cli *cli, const tsg_problem *p, const tsg_result *r)
{
    char *buf = NULL;
    size_t len = 0, nfiles = 0, bytes = 0;
    FILE *mem = open_memstream(&buf, &len);
    tsg_render_doc *doc = NULL;
    tsg_error err;
    tsg_status st;
    int rc;
    if (!mem) {
        error("cannot allocate the output buffer: %s", strerror(errno));
        return EXIT_INTERNAL;
    }
    st = tsg_write_json(mem, p, r);
    if (fclose(mem) != 0 || st != TSG_OK) {
        error("cannot render the result: %s", tsg_strerror(st == TSG_OK ? TSG_ENOMEM : st));
        free(buf);
        return EXIT_INTERNAL;
    }
    st = tsg_render_read_string(buf, len, "<result>", &doc, &err);
    free(buf);
    if (st != TSG_OK) {
        error("internal error: the result does not read back: %s", err.message);
        return EXIT_INTERNAL;
    }
    rc = render_pictures(cli, doc, 0, &nfiles, &bytes);
    tsg_render_free(doc);
    return rc;
}

/* tensegrity render RESULT --out DIR.  Returns the exit code. */
static int run_render(const struct cli *cli)
{
    int is_stdin = strcmp(cli->problem, "-") == 0;
    FILE *in;
    tsg_render_doc *doc = NULL;
    tsg_error err;
    tsg_status st;
    size_t nfiles = 0, bytes = 0;
    double t0 = now_ms(), t1;
    int rc;

    in = is_stdin ? stdin : fopen(cli->problem, "r");
    if (!in) {
        error("%s: %s", cli->problem, strerror(errno));
        return EXIT_USAGE;
    }
    st = tsg_render_read(in, is_stdin ? "<stdin>" : cli->problem, &doc, &err);
    if (!is_stdin)
        fclose(in);
    if (st != TSG_OK) {
        error("%s", err.message[0] ? err.message : tsg_strerror(st));
        return st == TSG_EIO ? EXIT_USAGE : st == TSG_ENOMEM ? EXIT_INTERNAL : EXIT_PROBLEM;
    }
    t1 = now_ms();
    rc = render_pictures(cli, doc, 1, &nfiles, &bytes);
    if (rc < 0 && fflush(stdout) != 0) {
        error("write error on standard output: %s", strerror(errno));
        rc = EXIT_USAGE;
    }
    if (rc < 0 && cli->stats)
        fprintf(stderr, "stats: read %.3f ms, render %.3f ms, %zu files, %zu bytes, %zu states\n",
                t1 - t0, now_ms() - t1, nfiles, bytes, tsg_render_nsteps(doc));
    tsg_render_free(doc);
    return rc < 0 ? EXIT_CONVERGED : rc;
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
    if (cli->render_dir) {
        rc = render_solved(cli, problem, result);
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


/* ------------------------------------------------------------- path */

/* Writes the bytes buf[0..len) to `final` through a temporary file renamed
   into place.  Returns -1 on success, or the exit code after saying why. */
static int write_whole_file(const char *final, const char *buf, size_t len)
{
    size_t n = strlen(final) + 16;
    char *tmp = malloc(n);
    FILE *f;
    int fd, failed = 0;
    if (!tmp) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    snprintf(tmp, n, "%s.XXXXXX", final);
    fd = mkstemp(tmp);
    if (fd < 0 || !(f = fdopen(fd, "w"))) {
        error("cannot write %s: %s", final, strerror(errno));
        if (fd >= 0)
            close(fd), remove(tmp);
        free(tmp);
        return EXIT_USAGE;
    }
    {
        mode_t mask = umask(0);
        umask(mask);
        if (fchmod(fd, 0666 & ~mask) != 0)
            failed = errno;
    }
    if (fwrite(buf, 1, len, f) != len)
        failed = errno ? errno : EIO;
    if (fclose(f) != 0 && !failed)
        failed = errno ? errno : EIO;
    if (!failed && rename(tmp, final) != 0)
        failed = errno;
    if (failed) {
        error("cannot write %s: %s", final, strerror(failed));
        remove(tmp);
        free(tmp);
        return EXIT_USAGE;
    }
    free(tmp);
    return -1;
}

/* `tensegrity path PROBLEM.json [--json] [--csv PREFIX] [--to LAMBDA]
   [--branch stay|new] [--after-fold jump|follow] [--h-max H] [--stats]` */
static int path_main(int argc, char **argv)
{
    static const struct option longopts[] = {
        { "json", no_argument, NULL, 'j' },
        { "csv", required_argument, NULL, 'c' },
        { "to", required_argument, NULL, 't' },
        { "branch", required_argument, NULL, 'b' },
        { "after-fold", required_argument, NULL, 'f' },
        { "h-max", required_argument, NULL, 'H' },
        { "stats", no_argument, NULL, 'S' },
        { "help", no_argument, NULL, 'h' },
        { NULL, 0, NULL, 0 }
    };
    tsg_path_options po;
    const char *problem_file = NULL, *csv = NULL;
    int c, json = 0, stats = 0, rc;
    tsg_problem *p = NULL;
    tsg_path_result *r = NULL;
    char msg[256] = "", *buf = NULL, *end;
    size_t len = 0;
    double t0, t1, t2;
    tsg_status st;

    tsg_path_options_default(&po);
    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "-:h", longopts, NULL)) != -1) {
        switch (c) {
        case 1:
            if (problem_file)
                return usage_error("path: unexpected argument '%s'", optarg);
            problem_file = optarg;
            break;
        case 'j': json = 1; break;
        case 'S': stats = 1; break;
        case 'c':
            if (!optarg[0])
                return usage_error("--csv: empty prefix");
            csv = optarg;
            break;
        case 't':
        case 'H': {
            double v = strtod(optarg, &end);
            if (!optarg[0] || *end || !isfinite(v) || v <= 0)
                return usage_error("%s: expected a number > 0, got '%s'",
                                   c == 't' ? "--to" : "--h-max", optarg);
            if (c == 't')
                po.lambda_end = v;
            else
                po.h_max = v, po.h_start = fmin(po.h_start, v);
            break;
        }
        case 'b':
            if (strcmp(optarg, "stay") && strcmp(optarg, "new"))
                return usage_error("--branch: expected 'stay' or 'new', got '%s'", optarg);
            po.branch_new = strcmp(optarg, "new") == 0;
            break;
        case 'f':
            if (strcmp(optarg, "jump") && strcmp(optarg, "follow"))
                return usage_error("--after-fold: expected 'jump' or 'follow', got '%s'", optarg);
            po.after_fold = strcmp(optarg, "jump") == 0 ? TSG_AFTER_FOLD_JUMP
                                                        : TSG_AFTER_FOLD_FOLLOW;
            break;
        case 'h':
            fputs("Usage: tensegrity path PROBLEM.json [--json] [--csv PREFIX] [--to LAMBDA]\n"
                  "                       [--branch stay|new] [--after-fold jump|follow]\n"
                  "                       [--h-max H] [--stats]\n"
                  "Follows the problem's load by pseudo-arclength continuation up to load\n"
                  "factor LAMBDA (default 1) and reports the events: slack ties, tops on the\n"
                  "floor, folds (with the snap-through) and bifurcations (docs/path.md).\n",
                  stdout);
            return EXIT_CONVERGED;
        case ':':
            return usage_error("option '%s' needs a value", argv[optind - 1]);
        default:
            return usage_error("path: unknown option '%s'", argv[optind - 1]);
        }
    }
    if (!problem_file)
        return usage_error("path: no problem file given");
    t0 = now_ms();
    rc = read_problem(problem_file, &p);
    if (rc >= 0)
        return rc;
    t1 = now_ms();
    st = tsg_path(p, &po, &r, msg, sizeof msg);
    t2 = now_ms();
    if (!r) {
        error("%s: %s", problem_file, msg[0] ? msg : tsg_strerror(st));
        tsg_problem_free(p);
        return solve_failure(st);
    }
    {
        FILE *mem = open_memstream(&buf, &len);
        tsg_status ws = TSG_EIO;
        if (mem) {
            ws = json ? tsg_write_path_json(mem, p, r) : tsg_write_path_report(mem, p, r);
            if (fclose(mem) != 0)
                ws = TSG_EIO;
        }
        if (ws != TSG_OK) {
            error("cannot render the path: %s", tsg_strerror(ws));
            free(buf);
            tsg_path_result_free(r);
            tsg_problem_free(p);
            return EXIT_INTERNAL;
        }
    }
    rc = st == TSG_OK ? EXIT_CONVERGED : EXIT_NOCONV;
    if (csv) {
        static const char *const suffix[2] = { "-path.csv", "-events.csv" };
        char *cbuf[2] = { NULL, NULL };
        size_t clen[2] = { 0, 0 }, i, n = strlen(csv) + 16;
        char *name = malloc(n);
        for (i = 0; i < 2 && name; i++) {
            FILE *mem = open_memstream(&cbuf[i], &clen[i]);
            tsg_status ws = TSG_EIO;
            if (mem) {
                ws = i ? tsg_write_path_events_csv(mem, r) : tsg_write_path_csv(mem, r);
                if (fclose(mem) != 0)
                    ws = TSG_EIO;
            }
            if (ws != TSG_OK)
                rc = EXIT_INTERNAL;
        }
        for (i = 0; i < 2 && name && rc != EXIT_INTERNAL; i++) {
            int w;
            snprintf(name, n, "%s%s", csv, suffix[i]);
            w = write_whole_file(name, cbuf[i], clen[i]);
            if (w >= 0)
                rc = w;
        }
        if (!name)
            rc = EXIT_INTERNAL;
        free(name);
        free(cbuf[0]);
        free(cbuf[1]);
    }
    if (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)
        fwrite(buf, 1, len, stdout);
    if (stats)
        fprintf(stderr, "stats: read %.3f ms, path %.3f ms, %zu points, %zu events\n", t1 - t0,
                t2 - t1, tsg_path_npoints(r), tsg_path_nevents(r));
    free(buf);
    tsg_path_result_free(r);
    tsg_problem_free(p);
    return rc;
}

int main(int argc, char **argv)
{
    struct cli cli;
    int rc;

    gsl_set_error_handler_off();
    if (argc >= 2 && strcmp(argv[1], "path") == 0)
        rc = path_main(argc - 1, argv + 1);
    else
        rc = parse_args(argc, argv, &cli);
    if (rc < 0)
        rc = cli.render_cmd ? run_render(&cli) : run_solve(&cli);
    /* (path_main returns an exit code, never -1) */
    if (fclose(stdout) != 0) {
        error("write error on standard output: %s", strerror(errno));
        if (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)
            rc = EXIT_USAGE;
    }
    return rc;
}
