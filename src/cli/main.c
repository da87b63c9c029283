/* The command-line interface: parses the arguments, reads the problem, solves
   it and writes the result, and maps every outcome to a documented exit code
   (docs/output.md). */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "tsg.h"
#include "tsg_explore.h"
#include "tsg_path.h"
#include "tsg_render.h"
#ifdef TSG_HAVE_MPI
#include "analysis/explore_mpi.h"
#endif


/* Exit codes, documented in usage() and docs/output.md. */
enum {
    EXIT_CONVERGED = 0, /* every step converged */
    EXIT_NOCONV = 1,    /* the solve did not converge (result still written) */
    EXIT_USAGE = 2,     /* usage error, or a file that cannot be read/written */
    EXIT_PROBLEM = 3,   /* bad problem file */
    EXIT_INTERNAL = 4   /* out of memory or internal error */
};

/* The CSV tables of --csv PREFIX: PREFIX-steps.csv, ... */
static const char *const csv_suffix[] = { "-steps.csv", "-struts.csv", "-ties.csv" };
static const tsg_format csv_formats[] = { TSG_FORMAT_CSV_STEPS, TSG_FORMAT_CSV_STRUTS,
                                          TSG_FORMAT_CSV_TIES };
#define NCSV (sizeof csv_suffix / sizeof csv_suffix[0])

struct cli {
    const char *problem;    /* path, or "-" for standard input */
    const char *csv_prefix; /* NULL: no CSV */
    int json, all_steps, stats;
    int have_method;
    tsg_method method;
    int have_output;        /* --output LIST given */
    unsigned output;        /* its TSG_OUTPUT_* bits */
    /* tensegrity render RESULT --out DIR, and solve --render DIR
       (docs/render.md) */
    int render_cmd;         /* the command is render; problem is the result */
    const char *render_dir; /* --out DIR or --render DIR; NULL: no pictures */
    int render_labels, render_all, have_overlay, have_view;
    size_t overlay;
    double azimuth, elevation;
    tsg_read_limits limits; /* --max-input, --max-count */
    int have_max_input;
};

static void usage(FILE *out)
{
    fputs("Usage: tensegrity solve PROBLEM.json [--json] [--steps] [--csv PREFIX]\n"
          "                        [--stats] [--method NAME]\n"
          "       tensegrity render RESULT.json --out DIR [--all] [--labels]\n"
          "                        [--overlay STATE] [--azimuth DEG] [--elevation DEG]\n"
          "       tensegrity explore PROBLEM.json [--starts N] [--seed S] [--threads T] ...\n"
          "                        (the other equilibria; tensegrity explore --help)\n"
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
          "  --output LIST   compute only these items, comma-separated (overrides the\n"
          "                  problem's \"output\"): newton3, plucker, stability,\n"
          "                  eigenvalues, contact, steps, events, comparison; or all,\n"
          "                  or none\n"
          "  --max-input BYTES  read at most BYTES of the file (default 64M; k, M, G: 1024,\n"
          "                  1024^2, 1024^3; render: 1G)\n"
          "  --max-count N   accept counts (struts, ties, loads, steps) up to N (default\n"
          "                  1000000)\n"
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

/* Writes the message to stderr as one line "tensegrity: MESSAGE": control
   characters in it (a newline in a file name) are escaped, \n as "\\n" and
   others as "\\xHH", so that every message stays on its line. */
static void say_line(const char *fmt, va_list ap)
{
    char buf[4096];
    const unsigned char *c;
    vsnprintf(buf, sizeof buf, fmt, ap);
    fputs("tensegrity: ", stderr);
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

static void error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say_line(fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static int usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int usage_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say_line(fmt, ap);
    va_end(ap);
    fputs("\nTry 'tensegrity --help'.\n", stderr);
    return EXIT_USAGE;
}

/* ------------------------------------------------ output (docs/output.md) */

/* The files one command writes, all or none: each is written to a
   temporary file beside its target and renamed onto it by out_commit only
   when every file of the set is complete; after any failure every temporary
   file is removed and no target has changed.  A target that exists and is
   not a regular file (a device such as /dev/null, a FIFO, /dev/stdout)
   cannot be replaced: it is written in place, as it is opened, and its
   bytes cannot be taken back.  A symbolic link to a regular file is
   followed: the file it names is replaced, the link stays. */
struct out_file {
    char *name;   /* the target as given, for messages */
    char *target; /* what is replaced: name, or the file its link names */
    char *tmp;    /* the temporary file; NULL: written in place */
    FILE *f;      /* open while it is written */
};

struct out_set {
    struct out_file *file;
    size_t n, cap;
    int rc;       /* -1, or the exit code of the first failure (said) */
};

static void out_init(struct out_set *s)
{
    memset(s, 0, sizeof *s);
    s->rc = -1;
}

/* Records a failure (the first one is said); returns NULL. */
static FILE *out_fail(struct out_set *s, int rc, const char *name, int err)
{
    if (s->rc < 0) {
        if (rc == EXIT_INTERNAL)
            error("%s: %s", name, tsg_strerror(TSG_ENOMEM));
        else
            error("cannot write %s: %s", name, strerror(err ? err : EIO));
        s->rc = rc;
    }
    return NULL;
}

static char *copy_text(const char *s)
{
    char *c = malloc(strlen(s) + 1);
    return c ? strcpy(c, s) : NULL;
}

/* Opens the next file of the set; NULL after a failure (said, or earlier). */
static FILE *out_open(struct out_set *s, const char *name)
{
    struct out_file *of;
    struct stat sb;
    mode_t mask;
    int fd;
    if (s->rc >= 0)
        return NULL;
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 8;
        struct out_file *grown = realloc(s->file, cap * sizeof *grown);
        if (!grown)
            return out_fail(s, EXIT_INTERNAL, name, 0);
        s->file = grown, s->cap = cap;
    }
    of = &s->file[s->n];
    memset(of, 0, sizeof *of);
    if (!(of->name = copy_text(name)))
        return out_fail(s, EXIT_INTERNAL, name, 0);
    s->n++;
    if (stat(name, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        /* a device, a FIFO, a directory (then fopen says why not) */
        of->f = fopen(name, "w");
        return of->f ? of->f : out_fail(s, EXIT_USAGE, name, errno);
    }
    if (lstat(name, &sb) == 0 && S_ISLNK(sb.st_mode))
        of->target = realpath(name, NULL); /* NULL for a dangling link */
    if (!of->target)
        of->target = copy_text(name);
    if (!of->target)
        return out_fail(s, EXIT_INTERNAL, name, 0);
    of->tmp = malloc(strlen(of->target) + 8);
    if (!of->tmp)
        return out_fail(s, EXIT_INTERNAL, name, 0);
    sprintf(of->tmp, "%s.XXXXXX", of->target);
    fd = mkstemp(of->tmp);
    if (fd < 0) {
        int e = errno;
        free(of->tmp);
        of->tmp = NULL;
        return out_fail(s, EXIT_USAGE, name, e);
    }
    mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0 || !(of->f = fdopen(fd, "w"))) {
        out_fail(s, EXIT_USAGE, name, errno);
        close(fd);
        return NULL;
    }
    return of->f;
}

/* The file f of the set is written, `st` the status of its writer (errno
   as the writer left it on TSG_EIO): closes it and records any failure.
   Returns f's size in bytes (0 on failure). */
static size_t out_close(struct out_set *s, FILE *f, tsg_status st)
{
    int e = errno;
    long size;
    size_t i;
    for (i = 0; i < s->n && s->file[i].f != f; i++)
        ;
    if (!f || i == s->n)
        return 0;
    size = ftell(f);
    s->file[i].f = NULL;
    if (fclose(f) != 0 && st == TSG_OK)
        st = TSG_EIO, e = errno;
    if (st == TSG_EIO)
        out_fail(s, EXIT_USAGE, s->file[i].name, e);
    else if (st == TSG_ENOMEM)
        out_fail(s, EXIT_INTERNAL, s->file[i].name, 0);
    else if (st != TSG_OK && s->rc < 0) {
        error("cannot render %s: %s", s->file[i].name, tsg_strerror(st));
        s->rc = EXIT_INTERNAL;
    }
    return st == TSG_OK && size > 0 ? (size_t)size : 0;
}

/* Ends the set: renames every temporary file onto its target if nothing
   failed, else removes them all.  Returns -1, or the exit code of the
   failure (said).  A rename that fails after others succeeded (the
   directory changed under us) leaves those renamed. */
static int out_commit(struct out_set *s)
{
    size_t i;
    int rc;
    for (i = 0; i < s->n; i++)
        if (s->file[i].f)
            out_close(s, s->file[i].f, TSG_OK);
    for (i = 0; i < s->n; i++) {
        struct out_file *of = &s->file[i];
        if (of->tmp && s->rc < 0 && rename(of->tmp, of->target) != 0)
            out_fail(s, EXIT_USAGE, of->name, errno);
        else if (of->tmp && s->rc < 0)
            of->tmp[0] = '\0';
    }
    for (i = 0; i < s->n; i++) {
        struct out_file *of = &s->file[i];
        if (of->tmp && of->tmp[0])
            remove(of->tmp);
        free(of->tmp);
        free(of->target);
        free(of->name);
    }
    free(s->file);
    rc = s->rc;
    out_init(s);
    return rc;
}

/* Ends the set after a failure said elsewhere: removes every temporary
   file. */
static void out_abort(struct out_set *s)
{
    if (s->rc < 0)
        s->rc = EXIT_USAGE;
    out_commit(s);
}

/* Set once a write error on standard output is said (said once). */
static int stdout_failed = 0;

/* Standard output (stdout, or the stream explore writes its results to) at
   the end: -1, or the exit code after saying why. */
static int output_flushed(FILE *out)
{
    if (fflush(out) != 0 || ferror(out)) {
        if (!stdout_failed)
            error("write error on standard output: %s", strerror(errno ? errno : EIO));
        stdout_failed = 1;
        return EXIT_USAGE;
    }
    return -1;
}

static int stdout_flushed(void)
{
    return output_flushed(stdout);
}

/* A document assembled while it is computed, whose head comes last: the
   states are spooled, in memory up to SPOOL_MEMORY bytes and then in an
   unlinked temporary file in $TMPDIR (or /tmp), so that a long load path
   needs the memory of one state, not of all of them. */
#define SPOOL_MEMORY ((size_t)16 << 20)

struct spool {
    FILE *f;    /* NULL: not in use */
    char *buf;  /* in memory: the bytes so far */
    size_t len;
    int on_disk;
};

static int spool_open(struct spool *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->f = open_memstream(&sp->buf, &sp->len);
    if (!sp->f)
        error("cannot allocate the output buffer: %s", strerror(errno));
    return sp->f ? 0 : -1;
}

/* After each state: moves a spool that outgrew SPOOL_MEMORY to disk.
   Returns 0, or -1 after saying why. */
static int spool_check(struct spool *sp)
{
    const char *dir = getenv("TMPDIR");
    char *name;
    FILE *f;
    int fd;
    if (sp->on_disk || fflush(sp->f) != 0 || sp->len <= SPOOL_MEMORY)
        return 0;
    if (!dir || !dir[0])
        dir = "/tmp";
    name = malloc(strlen(dir) + 32);
    if (!name)
        return error("%s", tsg_strerror(TSG_ENOMEM)), -1;
    sprintf(name, "%s/tensegrity-XXXXXX", dir);
    fd = mkstemp(name);
    if (fd >= 0)
        unlink(name);
    f = fd >= 0 ? fdopen(fd, "w+") : NULL;
    if (!f || fwrite(sp->buf, 1, sp->len, f) != sp->len) {
        error("cannot write a temporary file in %s: %s", dir, strerror(errno));
        if (f)
            fclose(f);
        else if (fd >= 0)
            close(fd);
        free(name);
        return -1;
    }
    free(name);
    fclose(sp->f);
    free(sp->buf);
    sp->buf = NULL, sp->len = 0;
    sp->f = f;
    sp->on_disk = 1;
    return 0;
}

/* Copies the spooled bytes to out.  Returns 0, or -1 after saying why (a
   write error on out is left to its caller's check). */
static int spool_copy(struct spool *sp, FILE *out)
{
    char chunk[1 << 16];
    size_t got;
    if (fflush(sp->f) != 0) {
        error("cannot write a temporary file: %s", strerror(errno));
        return -1;
    }
    if (!sp->on_disk) {
        fwrite(sp->buf, 1, sp->len, out);
        return 0;
    }
    rewind(sp->f);
    while ((got = fread(chunk, 1, sizeof chunk, sp->f)) > 0)
        if (fwrite(chunk, 1, got, out) != got)
            return 0;
    if (ferror(sp->f)) {
        error("cannot read back a temporary file: %s", strerror(errno));
        return -1;
    }
    return 0;
}

static void spool_close(struct spool *sp)
{
    if (sp->f)
        fclose(sp->f);
    free(sp->buf);
    memset(sp, 0, sizeof *sp);
}

/* --------------------------------------------- stopping (SIGINT, SIGTERM) */

/* Set by SIGINT, SIGTERM or SIGHUP (what a terminal, a batch scheduler or a
   closed session sends), and SIGUSR1 (which mpirun forwards to every rank,
   SIGINT it does not): explore and path stop at the next start or step and
   write what they reached, saying so (exit 1).  A second signal ends the
   program. */
static volatile sig_atomic_t interrupted = 0;

static void on_stop_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

static const int stop_signals[] = { SIGINT, SIGTERM, SIGHUP, SIGUSR1 };
#define NSTOP (sizeof stop_signals / sizeof stop_signals[0])

/* Installs (old != NULL: saving the handlers into old) or restores them. */
static void catch_stop_signals(struct sigaction *old, const struct sigaction *restore)
{
    struct sigaction sa;
    size_t k;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND; /* the second one ends the program */
    for (k = 0; k < NSTOP; k++) {
        if (restore)
            sigaction(stop_signals[k], &restore[k], NULL);
        else
            sigaction(stop_signals[k], &sa, &old[k]);
    }
    if (!restore)
        interrupted = 0;
}

/* tsg_path_options.stop */
static int stop_requested(void *user)
{
    (void)user;
    return interrupted != 0;
}

/* --max-input BYTES, --max-count N: a whole number >= 1 with an optional
   suffix k, M or G (powers of 1024) into *out.  Returns -1, or the exit
   code after the message. */
static int parse_limit(const char *opt, const char *arg, size_t *out)
{
    unsigned long long v, scale = 1;
    char *end;
    errno = 0;
    v = strtoull(arg, &end, 10);
    if (end != arg && end[0] && !end[1])
        scale = end[0] == 'k' ? 1ull << 10 : end[0] == 'M' ? 1ull << 20
                : end[0] == 'G' ? 1ull << 30 : 0, end += scale != 0;
    if (!arg[0] || *end || errno || arg[0] == '-' || arg[0] == '+' || v < 1 || !scale ||
        v > (unsigned long long)SIZE_MAX / scale)
        return usage_error("%s: expected a whole number >= 1 (a suffix k, M or G multiplies "
                           "it by 1024, 1024^2 or 1024^3), got '%s'", opt, arg);
    *out = (size_t)(v * scale);
    return -1;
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
                          { 'R', "--render" }, { 'm', "--method" }, { 'u', "--output" },
                          { 'N', "--max-count" } };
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

/* --output LIST: comma-separated output names, "all" or "none".  Returns 0,
   or -1 after saying what is wrong. */
static int parse_output(const char *list, unsigned *bits)
{
    const char *p = list;
    *bits = 0;
    if (strcmp(list, "all") == 0) {
        *bits = TSG_OUTPUT_ALL;
        return 0;
    }
    if (strcmp(list, "none") == 0)
        return 0;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char name[32];
        unsigned bit = 0;
        if (len > 0 && len < sizeof name) {
            memcpy(name, p, len);
            name[len] = '\0';
            bit = tsg_output_from_name(name);
        }
        if (!bit) {
            usage_error("--output: unknown item '%.*s' in '%s' (known: newton3, plucker, "
                        "stability, eigenvalues, contact, steps, events, comparison; or all, "
                        "or none)",
                        (int)(len < 64 ? len : 64), p, list);
            return -1;
        }
        *bits |= bit;
        if (!comma)
            return 0;
        p = comma + 1;
    }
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
        { "output", required_argument, NULL, 'u' },
        { "help", no_argument, NULL, 'h' },
        { "version", no_argument, NULL, 'V' },
        { "render", required_argument, NULL, 'R' },
        { "out", required_argument, NULL, 'o' },
        { "all", no_argument, NULL, 'a' },
        { "labels", no_argument, NULL, 'l' },
        { "overlay", required_argument, NULL, 'O' },
        { "azimuth", required_argument, NULL, 'z' },
        { "elevation", required_argument, NULL, 'e' },
        { "max-input", required_argument, NULL, 'I' },
        { "max-count", required_argument, NULL, 'N' },
        { NULL, 0, NULL, 0 }
    };
    const char *command = NULL, *out_dir = NULL;
    int c, solve_only = 0, render_only = 0;
    char *end;

    memset(cli, 0, sizeof *cli);
    tsg_read_limits_default(&cli->limits);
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
        case 'I':
            if (parse_limit("--max-input", optarg, &cli->limits.max_bytes) >= 0)
                return EXIT_USAGE;
            cli->have_max_input = 1;
            break;
        case 'N':
            if (parse_limit("--max-count", optarg, &cli->limits.max_count) >= 0)
                return EXIT_USAGE;
            solve_only = 'N';
            break;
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
        case 'u':
            if (parse_output(optarg, &cli->output) != 0)
                return EXIT_USAGE;
            cli->have_output = 1, solve_only = 'u';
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
    if (strcmp(command, "explore") == 0)
        return usage_error("explore: the command comes first: tensegrity explore PROBLEM.json "
                           "[OPTIONS]");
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

/* The whole of `path` ('-': standard input) into *text, *len (free()), or
   of it max_bytes + 1 bytes, so that the reader refuses it as too long
   without this reading on (tensegrity solve /dev/zero).  Returns -1, or
   the exit code after the message. */
static int read_input(const char *path, size_t max_bytes, char **text, size_t *len)
{
    int is_stdin = strcmp(path, "-") == 0;
    FILE *in = is_stdin ? stdin : fopen(path, "rb");
    size_t cap = 1 << 16, n = 0, got, most = max_bytes < SIZE_MAX - 1 ? max_bytes + 1 : SIZE_MAX - 1;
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

/* Reads the problem from text (its file `path`).  Returns -1 on success, or
   the exit code after printing why. */
static int parse_problem(const char *path, const char *text, size_t len,
                         const tsg_read_limits *limits, tsg_problem **out)
{
    tsg_error err;
    tsg_status st;
    memset(&err, 0, sizeof err);
    st = tsg_read_problem_string_limited(text, len, strcmp(path, "-") == 0 ? "<stdin>" : path,
                                         limits, out, &err);
    if (st == TSG_OK)
        return -1;
    error("%s", err.message[0] ? err.message : tsg_strerror(st));
    switch (st) {
    case TSG_EIO: return EXIT_USAGE;
    case TSG_ENOMEM: return EXIT_INTERNAL;
    default: return EXIT_PROBLEM;
    }
}

/* Reads the problem file (or standard input for "-").  Returns -1 on
   success, or the exit code after printing why. */
static int read_problem(const char *path, const tsg_read_limits *limits, tsg_problem **out)
{
    char *text;
    size_t len;
    int rc = read_input(path, limits->max_bytes, &text, &len);
    if (rc < 0)
        rc = parse_problem(path, text, len, limits, out);
    free(text);
    return rc;
}

/* Refuses a problem with follower loads, which only `tensegrity path`
   solves (they have no potential).  Returns -1, or EXIT_USAGE with the
   message written. */
static int refuse_follower(const char *file, const tsg_problem *p, const char *command)
{
    if (tsg_model_nfollower(tsg_problem_model_const(p)) == 0)
        return -1;
    error("%s: %s cannot solve a follower load (turning_force \"follow\": \"continuous\"): "
          "it has no potential; use tensegrity path", file, command);
    return EXIT_USAGE;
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

/* What solve writes as the states come, from tsg_solve_stream's callback:
   the CSV tables into their files, the JSON states (for --json and
   --render) and the report's states (for --steps) into spools. */
struct solve_out {
    const tsg_problem *problem;
    struct out_set *files;
    FILE *csv[NCSV];
    struct spool json, report;
    int rc; /* -1, or the exit code of a failure (said) */
};

/* One state into a spool: TSG_OK, or TSG_EIO after saying why. */
static tsg_status spool_state(struct solve_out *so, struct spool *sp, tsg_format format,
                              const tsg_result *r, size_t i)
{
    tsg_status st;
    if (!sp->f)
        return TSG_OK;
    st = tsg_write_state(sp->f, format, r, i);
    if (st != TSG_OK) {
        error("cannot write a state of the output: %s",
              st == TSG_EIO ? strerror(errno ? errno : EIO) : tsg_strerror(st));
        so->rc = st == TSG_EIO ? EXIT_USAGE : EXIT_INTERNAL;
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
    struct solve_out *so = user;
    tsg_status st = TSG_OK;
    size_t k;
    for (k = 0; k < NCSV && st == TSG_OK; k++) {
        if (!so->csv[k])
            continue;
        errno = 0;
        if (i == 0)
            st = tsg_write_head(so->csv[k], csv_formats[k], so->problem, r);
        if (st == TSG_OK)
            st = tsg_write_state(so->csv[k], csv_formats[k], r, i);
        if (st != TSG_OK) {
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
static int write_document(FILE *out, tsg_format format, const tsg_problem *p,
                          const tsg_result *r, struct spool *sp)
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
    fprintf(stderr, "stats: read %.3f ms, solve %.3f ms, verify %.3f ms, write %.3f ms, "
            "%zu states, %ld iterations\n", read_ms, 1e3 * solve_s, 1e3 * verify_s, write_ms,
            tsg_result_nsteps(r), tsg_result_iterations(r));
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

/* The directories make_dir created, to be removed again (if still empty)
   when the output fails. */
struct made_dirs {
    char **path;
    size_t n;
};

static void unmake_dirs(struct made_dirs *made, int remove_them)
{
    while (made->n > 0) {
        made->n--;
        if (remove_them)
            rmdir(made->path[made->n]);
        free(made->path[made->n]);
    }
    free(made->path);
    made->path = NULL;
}

/* Creates dir and its missing parents (mode 0777 less the umask), noting
   each one created in *made.  Returns 0, or -1 after printing why. */
static int make_dir(const char *dir, struct made_dirs *made)
{
    char *path = copy_text(dir), *p;
    struct stat sb;
    int rc = 0;
    if (!path || !(made->path = calloc(strlen(dir) + 1, sizeof *made->path))) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        free(path);
        return -1;
    }
    for (p = path + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (mkdir(path, 0777) == 0) {
                made->path[made->n] = copy_text(path);
                made->n += made->path[made->n] != NULL;
            } else if (errno != EEXIST) {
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

/* The pictures of doc in cli->render_dir: the final state (every state with
   --all) in 3D and in plan, the plots, the viewer, into *pics (free()).
   Returns -1, or the exit code. */
static int plan_pictures(const struct cli *cli, const tsg_render_doc *doc,
                         struct picture **pics, size_t *npics)
{
    size_t nsteps = tsg_render_nsteps(doc), first = cli->render_all ? 0 : nsteps - 1;
    size_t i, k = 0;
    struct picture *pic;
    *pics = NULL;
    *npics = 0;
    if (cli->have_overlay && cli->overlay >= nsteps) {
        error("--overlay %zu: the result has states 0 to %zu", cli->overlay, nsteps - 1);
        return EXIT_USAGE;
    }
    pic = calloc(2 * (nsteps - first) + TSG_RENDER_NPLOTS + 1, sizeof *pic);
    if (!pic) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = first; i < nsteps; i++) {
        struct picture *p3 = &pic[k++], *pp = &pic[k++];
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
        pic[k].kind = 1;
        pic[k].plot = (tsg_render_plot)i;
        snprintf(pic[k++].name, sizeof pic[0].name, "plot-%s.svg",
                 tsg_render_plot_name((tsg_render_plot)i));
    }
    pic[k].kind = 2;
    snprintf(pic[k++].name, sizeof pic[0].name, "viewer.html");
    *pics = pic;
    *npics = k;
    return -1;
}

/* The render directory without its trailing slashes: its length. */
static size_t dir_length(const char *dir)
{
    size_t dlen = strlen(dir);
    while (dlen > 1 && dir[dlen - 1] == '/')
        dlen--;
    return dlen;
}

/* Draws the pictures of doc into cli->render_dir as files of the set
   (creating the directory, noted in *made), adding up their sizes in
   *bytes.  Returns -1, or the exit code.  *pics (free()) lists them. */
static int render_pictures(const struct cli *cli, const tsg_render_doc *doc,
                           struct out_set *set, struct made_dirs *made, struct picture **pics,
                           size_t *npics, size_t *bytes)
{
    size_t i, dlen = dir_length(cli->render_dir);
    char *name;
    int rc = plan_pictures(cli, doc, pics, npics);
    if (rc >= 0)
        return rc;
    if (make_dir(cli->render_dir, made) != 0)
        return EXIT_USAGE;
    name = malloc(dlen + sizeof (*pics)->name + 2);
    if (!name) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = 0; i < *npics && set->rc < 0; i++) {
        FILE *f;
        sprintf(name, "%.*s/%s", (int)dlen, cli->render_dir, (*pics)[i].name);
        f = out_open(set, name);
        if (f) {
            tsg_status st;
            errno = 0;
            st = draw_picture(f, doc, &(*pics)[i]);
            *bytes += out_close(set, f, st);
        }
    }
    free(name);
    return set->rc;
}

/* solve --render DIR: the result goes through its JSON document (the
   spooled states between its head and its tail) and the reader of
   tsg_render_read, the one path of tensegrity render. */
static int render_solved(const struct cli *cli, const tsg_problem *p, const tsg_result *r,
                         struct spool *states, struct out_set *set, struct made_dirs *made)
{
    struct spool doc;
    tsg_render_doc *rd = NULL;
    struct picture *pics = NULL;
    size_t npics = 0, bytes = 0;
    tsg_error err;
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
    memset(&err, 0, sizeof err);
    if (doc.on_disk) {
        rewind(doc.f);
        st = tsg_render_read(doc.f, "<result>", &rd, &err);
    } else {
        st = tsg_render_read_string(doc.buf, doc.len, "<result>", &rd, &err);
    }
    spool_close(&doc);
    if (st != TSG_OK) {
        error("internal error: the result does not read back: %s", err.message);
        return st == TSG_ENOMEM ? EXIT_INTERNAL : EXIT_INTERNAL;
    }
    rc = render_pictures(cli, rd, set, made, &pics, &npics, &bytes);
    free(pics);
    tsg_render_free(rd);
    return rc;
}

/* tensegrity render RESULT --out DIR.  Returns the exit code. */
static int run_render(const struct cli *cli)
{
    int is_stdin = strcmp(cli->problem, "-") == 0;
    FILE *in;
    tsg_render_doc *doc = NULL;
    struct out_set set;
    struct made_dirs made = { NULL, 0 };
    struct picture *pics = NULL;
    tsg_error err;
    tsg_status st;
    size_t npics = 0, bytes = 0, i, dlen = dir_length(cli->render_dir);
    double t0 = now_ms(), t1;
    int rc;

    in = is_stdin ? stdin : fopen(cli->problem, "r");
    if (!in) {
        error("%s: %s", cli->problem, strerror(errno));
        return EXIT_USAGE;
    }
    st = tsg_render_read_limited(in, is_stdin ? "<stdin>" : cli->problem,
                                 cli->have_max_input ? cli->limits.max_bytes
                                                     : TSG_RENDER_MAX_BYTES,
                                 &doc, &err);
    if (!is_stdin)
        fclose(in);
    if (st != TSG_OK) {
        error("%s", err.message[0] ? err.message : tsg_strerror(st));
        return st == TSG_EIO ? EXIT_USAGE : st == TSG_ENOMEM ? EXIT_INTERNAL : EXIT_PROBLEM;
    }
    t1 = now_ms();
    out_init(&set);
    rc = render_pictures(cli, doc, &set, &made, &pics, &npics, &bytes);
    if (rc >= 0)
        out_abort(&set);
    else
        rc = out_commit(&set);
    unmake_dirs(&made, rc >= 0);
    /* the names written, once they are all in place */
    for (i = 0; rc < 0 && i < npics; i++)
        printf("%.*s/%s\n", (int)dlen, cli->render_dir, pics[i].name);
    if (rc < 0)
        rc = stdout_flushed();
    if (rc < 0 && cli->stats)
        fprintf(stderr, "stats: read %.3f ms, render %.3f ms, %zu files, %zu bytes, %zu states\n",
                t1 - t0, now_ms() - t1, npics, bytes, tsg_render_nsteps(doc));
    free(pics);
    tsg_render_free(doc);
    return rc < 0 ? EXIT_CONVERGED : rc;
}

/* tensegrity solve: read, solve (the states written as they come), then
   the files (CSV tables and pictures, all or none) and standard output.
   Returns the exit code. */
static int run_solve(const struct cli *cli)
{
    tsg_problem *problem = NULL;
    tsg_result *result = NULL;
    struct out_set files;
    struct made_dirs made = { NULL, 0 };
    struct solve_out so;
    char message[512] = "";
    double t0, t_read, t_solve, t_write;
    tsg_status st;
    size_t k;
    int rc;

    memset(&so, 0, sizeof so);
    so.rc = -1;
    out_init(&files);
    so.files = &files;
    t0 = now_ms();
    rc = read_problem(cli->problem, &cli->limits, &problem);
    if (rc < 0)
        rc = refuse_follower(cli->problem, problem, "solve");
    if (rc >= 0)
        goto out;
    if (cli->have_method)
        tsg_problem_options(problem)->method = cli->method;
    {
        /* compute what is asked (the problem's "output", or --output) and
           what this output shows: the report leaves out the Pluecker
           coordinates, and the states before the last unless --steps */
        tsg_options *o = tsg_problem_options(problem);
        unsigned shows = TSG_OUTPUT_ALL;
        if (cli->have_output)
            o->output = cli->output;
        if (!cli->json && !cli->csv_prefix && !cli->render_dir)
            shows &= ~(unsigned)(TSG_OUTPUT_PLUCKER | (cli->all_steps ? 0 : TSG_OUTPUT_STEPS));
        o->output &= shows;
    }
    t_read = now_ms();
    so.problem = problem;
    for (k = 0; cli->csv_prefix && k < NCSV; k++) {
        char *name = malloc(strlen(cli->csv_prefix) + strlen(csv_suffix[k]) + 1);
        if (!name) {
            error("%s", tsg_strerror(TSG_ENOMEM));
            rc = EXIT_INTERNAL;
            goto out;
        }
        sprintf(name, "%s%s", cli->csv_prefix, csv_suffix[k]);
        so.csv[k] = out_open(&files, name);
        free(name);
        if (!so.csv[k]) {
            rc = files.rc;
            goto out;
        }
    }
    if (((cli->json || cli->render_dir) && spool_open(&so.json) != 0) ||
        (!cli->json && cli->all_steps && spool_open(&so.report) != 0)) {
        rc = EXIT_INTERNAL;
        goto out;
    }

    st = tsg_solve_stream(problem, solve_on_state, &so, &result, message, sizeof message);
    t_solve = now_ms();
    if (!result) {
        if (so.rc >= 0) {
            rc = so.rc; /* a write failed, and said so */
        } else {
            error("%s: %s", cli->problem, message[0] ? message : tsg_strerror(st));
            rc = solve_failure(st);
        }
        goto out;
    }
    for (k = 0; k < NCSV; k++)
        if (so.csv[k]) {
            errno = 0;
            out_close(&files, so.csv[k], tsg_write_tail(so.csv[k], csv_formats[k], problem,
                                                        result));
            so.csv[k] = NULL;
        }
    if (cli->render_dir && files.rc < 0)
        rc = render_solved(cli, problem, result, &so.json, &files, &made);
    if (rc >= 0)
        goto out;
    rc = out_commit(&files);
    unmake_dirs(&made, rc >= 0);
    if (rc >= 0)
        goto out;
    rc = write_document(stdout, cli->json ? TSG_FORMAT_JSON : TSG_FORMAT_REPORT, problem,
                        result, cli->json ? &so.json : cli->all_steps ? &so.report : NULL);
    if (rc < 0)
        rc = stdout_flushed();
    if (rc >= 0)
        goto out;
    t_write = now_ms();
    rc = tsg_result_status(result) == TSG_OK ? EXIT_CONVERGED : EXIT_NOCONV;
    if (cli->stats)
        print_stats(result, t_read - t0, t_write - t_solve);
out:
    if (files.n)
        out_abort(&files); /* a failure before the files were complete: none of them */
    unmake_dirs(&made, 1);
    spool_close(&so.json);
    spool_close(&so.report);
    tsg_result_free(result);
    tsg_problem_free(problem);
    return rc;
}


/* ------------------------------------------------------------- path */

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
        { "max-input", required_argument, NULL, 'I' },
        { "max-count", required_argument, NULL, 'N' },
        { NULL, 0, NULL, 0 }
    };
    tsg_read_limits limits;
    tsg_path_options po;
    const char *problem_file = NULL, *csv = NULL;
    int c, json = 0, stats = 0, rc;
    tsg_problem *p = NULL;
    tsg_path_result *r = NULL;
    struct sigaction old[NSTOP];
    struct out_set set;
    char msg[256] = "", *end;
    size_t i;
    double t0, t1, t2;
    tsg_status st;

    tsg_path_options_default(&po);
    tsg_read_limits_default(&limits);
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
        case 'I':
        case 'N':
            if (parse_limit(c == 'I' ? "--max-input" : "--max-count", optarg,
                            c == 'I' ? &limits.max_bytes : &limits.max_count) >= 0)
                return EXIT_USAGE;
            break;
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
    rc = read_problem(problem_file, &limits, &p);
    if (rc >= 0)
        return rc;
    t1 = now_ms();
    po.stop = stop_requested;
    catch_stop_signals(old, NULL);
    st = tsg_path(p, &po, &r, msg, sizeof msg);
    catch_stop_signals(NULL, old);
    t2 = now_ms();
    if (!r) {
        error("%s: %s", problem_file, msg[0] ? msg : tsg_strerror(st));
        tsg_problem_free(p);
        return solve_failure(st);
    }
    /* the tables (both or neither), then standard output */
    out_init(&set);
    for (i = 0; csv && i < 2; i++) {
        char *name = malloc(strlen(csv) + 16);
        FILE *f;
        if (!name) {
            out_fail(&set, EXIT_INTERNAL, csv, 0);
            break;
        }
        sprintf(name, "%s%s", csv, i ? "-events.csv" : "-path.csv");
        f = out_open(&set, name);
        free(name);
        if (f) {
            errno = 0;
            out_close(&set, f, i ? tsg_write_path_events_csv(f, r) : tsg_write_path_csv(f, r));
        }
    }
    rc = out_commit(&set);
    if (rc < 0) {
        tsg_status ws = json ? tsg_write_path_json(stdout, p, r) : tsg_write_path_report(stdout, p, r);
        if (ws != TSG_OK && ws != TSG_EIO) {
            error("cannot render the path: %s", tsg_strerror(ws));
            rc = EXIT_INTERNAL;
        } else {
            rc = stdout_flushed();
        }
    }
    if (rc < 0) {
        rc = st == TSG_OK ? EXIT_CONVERGED : EXIT_NOCONV;
        if (tsg_path_interrupted(r))
            error("interrupted: the path is written up to load factor %.6g (%zu points)",
                  tsg_path_point_at(r, tsg_path_npoints(r) - 1)->load_factor,
                  tsg_path_npoints(r));
    }
    if (stats)
        fprintf(stderr, "stats: read %.3f ms, path %.3f ms, %zu points, %zu events\n", t1 - t0,
                t2 - t1, tsg_path_npoints(r), tsg_path_nevents(r));
    tsg_path_result_free(r);
    tsg_problem_free(p);
    return rc;
}

/* ------------------------------------------- explore (docs/explore.md) */

static void explore_usage(FILE *out)
{
    fputs("Usage: tensegrity explore PROBLEM.json [--starts N] [--seed S] [--threads T]\n"
          "           [--method NAME] [--max-iter N] [--tol X] [--symmetry none|cyclic]\n"
          "           [--radius R] [--eps-range MIN,MAX] [--beta-range MIN,MAX]\n"
          "           [--base-radius F | --base-box AMIN,AMAX,BMIN,BMAX]\n"
          "           [--json] [--csv PREFIX] [--write-start K FILE] [--stats] [--no-progress]\n"
          "\n"
          "Solves PROBLEM.json at its full load from N seeded random starts and writes the\n"
          "distinct equilibria found, by increasing Pi, with their stability and whether\n"
          "each is still a tensegrity (ties taut, tops above the floor, no contact).\n"
          "\n"
          "Options:\n"
          "  --starts N            number of starts (default 1000)\n"
          "  --seed S              seed of the starts, an integer >= 0 (default 1)\n"
          "  --threads T           worker threads (default: the online CPUs); the result\n"
          "                        does not depend on it\n"
          "  --method NAME         solve each start with NAME, not the file's solver.method\n"
          "                        (newton finds equilibria of every kind, minimisers minima)\n"
          "  --max-iter N          iteration limit per start (default 30; 0: the file's\n"
          "                        solver.max_iter)\n"
          "  --tol X               equilibria within X are the same (lengths over the\n"
          "                        longest strut, angles in rad; default 1e-6)\n"
          "  --symmetry KIND       none (default), or cyclic: also the same modulo strut\n"
          "                        j -> j+k with the rotation 2 pi k/n, where the\n"
          "                        structure and its loads have that symmetry\n"
          "  --radius R            strut radius of the contact check (default: the file's\n"
          "                        solver.contact_radius, 0.01, times the longest strut)\n"
          "  --eps-range MIN,MAX   eps of the starts uniform in (MIN, MAX] degrees\n"
          "                        (default -180,180)\n"
          "  --beta-range MIN,MAX  beta uniform in [MIN, MAX) degrees (default -90,90)\n"
          "  --base-radius F       free bases uniform within F times the longest strut of\n"
          "                        the start's bases (default 0.25)\n"
          "  --base-box AMIN,AMAX,BMIN,BMAX\n"
          "                        free bases uniform in this box instead\n"
          "  --json                write the catalogue as JSON instead of the table\n"
          "  --csv PREFIX          also write PREFIX-equilibria.csv, PREFIX-struts.csv and\n"
          "                        PREFIX-ties.csv\n"
          "  --grid FILE           also draw the catalogue as a grid of small views (SVG)\n"
          "  --write-start K FILE  write PROBLEM.json with equilibrium K (from 1) as its\n"
          "                        start and one load step, for tensegrity solve\n"
          "  --stats               print the times and the starts per second to stderr\n"
          "  --no-progress         no progress bar (drawn on stderr when it is a terminal)\n"
          "  --max-input BYTES     read at most BYTES of the file (default 64M)\n"
          "  --max-count N         accept counts in the file up to N (default 1000000)\n"
          "  -h, --help            print this help and exit\n"
          "\n"
          "Ctrl-C (or SIGTERM, SIGHUP) stops the exploration; the equilibria found so far\n"
          "are written, saying so.\n"
          "\n"
          "Exit status:\n"
          "  0  every start was solved (whether or not it reached an equilibrium)\n"
          "  1  stopped early (Ctrl-C, SIGTERM, SIGHUP): the catalogue of the starts solved\n"
          "     is still written\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file\n"
          "  4  out of memory or internal error\n"
          "\n"
          "The output is described in docs/explore.md.\n",
          out);
}

static int explore_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int explore_usage_error(const char *fmt, ...)
{
    va_list ap;
    fputs("tensegrity: explore: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\nTry 'tensegrity explore --help'.\n", stderr);
    return EXIT_USAGE;
}

/* A whole number >= min (at most max) into *out; 0, or the exit code after
   the message. */
static int explore_count(const char *opt, const char *arg, unsigned long long min,
                         unsigned long long max, unsigned long long *out)
{
    char *end;
    unsigned long long v;
    errno = 0;
    v = strtoull(arg, &end, 10);
    if (!arg[0] || *end || errno || arg[0] == '-' || arg[0] == '+' || v < min || v > max) {
        if (max > 1000000000000ull)
            return explore_usage_error("%s: expected a whole number >= %llu, got '%s'", opt, min,
                                       arg);
        return explore_usage_error("%s: expected a whole number from %llu to %llu, got '%s'",
                                   opt, min, max, arg);
    }
    *out = v;
    return 0;
}

/* n numbers separated by commas into v; 0, or the exit code. */
static int explore_numbers(const char *opt, const char *arg, double *v, int n,
                           const char *what)
{
    const char *s = arg;
    int k;
    for (k = 0; k < n; k++) {
        char *end;
        v[k] = strtod(s, &end);
        if (end == s || !isfinite(v[k]) || (k < n - 1 ? *end != ',' : *end != '\0'))
            return explore_usage_error("%s: expected %s, got '%s'", opt, what, arg);
        s = end + 1;
    }
    return 0;
}

/* A number > 0 (>= 0 if zero_ok) into *out; 0, or the exit code. */
static int explore_positive(const char *opt, const char *arg, int zero_ok, double *out)
{
    char *end;
    double v = strtod(arg, &end);
    if (!arg[0] || *end || !isfinite(v) || v < 0 || (!zero_ok && v == 0))
        return explore_usage_error("%s: expected a number %s 0, got '%s'", opt,
                                   zero_ok ? ">=" : ">", arg);
    *out = v;
    return 0;
}

struct explore_cli {
    tsg_read_limits limits;
    const char *problem, *csv_prefix, *start_file, *grid_file;
    size_t start_k; /* 1-based; 0: no --write-start */
    int json, stats, progress;
    tsg_explore_options o;
};

/* Fills *cli from argv (argv[0] is "explore").  Returns -1 to go on, or the
   exit code (0 after --help). */
static int explore_args(int argc, char **argv, struct explore_cli *cli)
{
    enum { O_STARTS = 256, O_SEED, O_THREADS, O_METHOD, O_MAXIT, O_TOL, O_SYM, O_RADIUS,
           O_EPS, O_BETA, O_BRAD, O_BOX, O_JSON, O_CSV, O_WSTART, O_STATS, O_NOPROG, O_GRID,
           O_MAXIN, O_MAXCOUNT };
    static const struct option longopts[] = {
        { "starts", required_argument, NULL, O_STARTS },
        { "seed", required_argument, NULL, O_SEED },
        { "threads", required_argument, NULL, O_THREADS },
        { "method", required_argument, NULL, O_METHOD },
        { "max-iter", required_argument, NULL, O_MAXIT },
        { "tol", required_argument, NULL, O_TOL },
        { "symmetry", required_argument, NULL, O_SYM },
        { "radius", required_argument, NULL, O_RADIUS },
        { "eps-range", required_argument, NULL, O_EPS },
        { "beta-range", required_argument, NULL, O_BETA },
        { "base-radius", required_argument, NULL, O_BRAD },
        { "base-box", required_argument, NULL, O_BOX },
        { "json", no_argument, NULL, O_JSON },
        { "csv", required_argument, NULL, O_CSV },
        { "grid", required_argument, NULL, O_GRID },
        { "write-start", required_argument, NULL, O_WSTART },
        { "stats", no_argument, NULL, O_STATS },
        { "no-progress", no_argument, NULL, O_NOPROG },
        { "max-input", required_argument, NULL, O_MAXIN },
        { "max-count", required_argument, NULL, O_MAXCOUNT },
        { "help", no_argument, NULL, 'h' },
        { NULL, 0, NULL, 0 }
    };
    unsigned long long v;
    double r[4];
    int c, rc, have_radius = 0, have_box = 0;

    memset(cli, 0, sizeof *cli);
    tsg_read_limits_default(&cli->limits);
    tsg_explore_options_default(&cli->o);
    cli->progress = 1;
    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, "-:h", longopts, NULL)) != -1) {
        rc = 0;
        switch (c) {
        case 1:
            if (cli->problem)
                return explore_usage_error("unexpected argument '%s'", optarg);
            cli->problem = optarg;
            break;
        case O_STARTS:
            rc = explore_count("--starts", optarg, 1, (unsigned long long)SIZE_MAX / 2, &v);
            cli->o.starts = (size_t)v;
            break;
        case O_SEED:
            rc = explore_count("--seed", optarg, 0, UINT64_MAX, &v);
            cli->o.seed = (uint64_t)v;
            break;
        case O_THREADS:
            rc = explore_count("--threads", optarg, 1, 256, &v);
            cli->o.threads = (int)v;
            break;
        case O_METHOD:
            if (tsg_method_from_name(optarg, &cli->o.method) != TSG_OK)
                return unknown_method(optarg);
            cli->o.method_set = 1;
            break;
        case O_MAXIT:
            rc = explore_count("--max-iter", optarg, 0, INT_MAX, &v);
            cli->o.max_iter = (int)v;
            break;
        case O_TOL:
            rc = explore_positive("--tol", optarg, 0, &cli->o.tol);
            break;
        case O_SYM:
            if (strcmp(optarg, "none") == 0)
                cli->o.symmetry = TSG_SYMMETRY_NONE;
            else if (strcmp(optarg, "cyclic") == 0)
                cli->o.symmetry = TSG_SYMMETRY_CYCLIC;
            else
                return explore_usage_error("--symmetry: unknown symmetry '%s' (known: none, "
                                           "cyclic)", optarg);
            break;
        case O_RADIUS:
            rc = explore_positive("--radius", optarg, 0, &cli->o.radius);
            break;
        case O_EPS:
        case O_BETA: {
            const char *opt = c == O_EPS ? "--eps-range" : "--beta-range";
            rc = explore_numbers(opt, optarg, r, 2, "MIN,MAX in degrees");
            if (!rc && !(r[0] < r[1] && r[1] - r[0] <= 360))
                return explore_usage_error("%s: expected MIN < MAX at most 360 degrees apart, "
                                           "got '%s'", opt, optarg);
            if (c == O_EPS)
                cli->o.eps_min = r[0] * M_PI / 180, cli->o.eps_max = r[1] * M_PI / 180;
            else
                cli->o.beta_min = r[0] * M_PI / 180, cli->o.beta_max = r[1] * M_PI / 180;
            break;
        }
        case O_BRAD:
            rc = explore_positive("--base-radius", optarg, 1, &cli->o.base_radius);
            have_radius = 1;
            break;
        case O_BOX:
            rc = explore_numbers("--base-box", optarg, cli->o.box, 4, "AMIN,AMAX,BMIN,BMAX");
            if (!rc && (cli->o.box[0] > cli->o.box[1] || cli->o.box[2] > cli->o.box[3]))
                return explore_usage_error("--base-box: expected AMIN <= AMAX and BMIN <= BMAX, "
                                           "got '%s'", optarg);
            cli->o.bases = TSG_BASES_BOX;
            have_box = 1;
            break;
        case O_JSON: cli->json = 1; break;
        case O_CSV:
            if (!optarg[0])
                return explore_usage_error("--csv: empty prefix");
            cli->csv_prefix = optarg;
            break;
        case O_GRID:
            if (!optarg[0])
                return explore_usage_error("--grid: empty file name");
            cli->grid_file = optarg;
            break;
        case O_WSTART:
            rc = explore_count("--write-start", optarg, 1, (unsigned long long)SIZE_MAX / 2, &v);
            if (rc)
                break;
            if (optind >= argc || !argv[optind][0])
                return explore_usage_error("--write-start needs K and FILE");
            cli->start_k = (size_t)v;
            cli->start_file = argv[optind++];
            break;
        case O_STATS: cli->stats = 1; break;
        case O_NOPROG: cli->progress = 0; break;
        case O_MAXIN:
        case O_MAXCOUNT:
            if (parse_limit(c == O_MAXIN ? "--max-input" : "--max-count", optarg,
                            c == O_MAXIN ? &cli->limits.max_bytes : &cli->limits.max_count) >= 0)
                return EXIT_USAGE;
            break;
        case 'h':
            explore_usage(stdout);
            return EXIT_CONVERGED;
        case ':':
            return explore_usage_error("option '%s' needs a value", argv[optind - 1]);
        default:
            if (optopt)
                return explore_usage_error("unknown option '-%c'", optopt);
            return explore_usage_error("unknown option '%s'", argv[optind - 1]);
        }
        if (rc)
            return rc;
    }
    if (!cli->problem)
        return explore_usage_error("no problem file given");
    if (have_radius && have_box)
        return explore_usage_error("--base-radius and --base-box cannot both be given");
    return -1;
}

struct explore_bar {
    int on;
    double t0, last; /* ms */
};

/* The progress bar on stderr, redrawn at most ten times a second. */
static int explore_progress(size_t done, size_t total, size_t found, void *user)
{
    struct explore_bar *bar = user;
    const int width = 30;
    double t = now_ms();
    int k, fill;
    if (!bar->on || (done < total && t - bar->last < 100))
        return 0;
    bar->last = t;
    fill = (int)((double)width * (double)done / (double)total);
    fputs("\rexplore [", stderr);
    for (k = 0; k < width; k++)
        fputc(k < fill ? '#' : '-', stderr);
    fprintf(stderr, "] %3d%% %zu/%zu starts, %zu equilibria, %.1f s\033[K",
            (int)(100.0 * (double)done / (double)total), done, total, found,
            (t - bar->t0) / 1e3);
    fflush(stderr);
    return 0;
}

/* The stream for explore's results: a duplicate of file descriptor 1, which
   is itself pointed at standard error for the rest of the run, so that what
   a library writes there behind the tool's back cannot mix with the results
   (MUMPS, inside Ipopt, writes some of its errors with Fortran's WRITE(*,*),
   and gfortran may hold them in its buffer until the program exits).
   stdout itself if the descriptors cannot be moved. */
static FILE *results_stream(void)
{
    FILE *f;
    int fd;
    if (fflush(stdout) != 0 || (fd = dup(STDOUT_FILENO)) < 0)
        return stdout;
    if (!(f = fdopen(fd, "w"))) {
        close(fd);
        return stdout;
    }
    if (dup2(STDERR_FILENO, STDOUT_FILENO) < 0) {
        fclose(f);
        return stdout;
    }
    return f;
}

/* tensegrity explore (argv[0] is "explore").  Returns the exit code. */
static int explore_main(int argc, char **argv)
{
    static const struct {
        const char *suffix;
        tsg_status (*write)(FILE *, const tsg_catalogue *);
    } tables[] = { { "-equilibria.csv", tsg_write_catalogue_csv_equilibria },
                   { "-struts.csv", tsg_write_catalogue_csv_struts },
                   { "-ties.csv", tsg_write_catalogue_csv_ties } };
    struct explore_cli cli;
    struct explore_bar bar;
    struct sigaction old[NSTOP];
    struct out_set set;
    tsg_problem *problem = NULL;
    tsg_catalogue *cat = NULL;
    tsg_catalogue_info info;
    char *text = NULL, *buf = NULL, message[512] = "";
    size_t len = 0, blen = 0, i;
    double t0, t1, t2, c0, c1;
    struct timespec cpu;
    tsg_status st;
    int rc, rank = 0;
    FILE *mem, *results = stdout;

    rc = explore_args(argc, argv, &cli);
    if (rc >= 0)
        return rc;
#ifdef TSG_HAVE_MPI
    rank = tsg_mpi_rank();
#endif
    t0 = now_ms();
    if (rank == 0)
        rc = read_input(cli.problem, cli.limits.max_bytes, &text, &len);
#ifdef TSG_HAVE_MPI
    rc = tsg_mpi_bcast_int(rc);
    if (rc >= 0)
        len = (size_t)-1;
    if (tsg_mpi_share_text(&text, &len) != TSG_OK)
        rc = EXIT_INTERNAL;
#endif
    if (rc >= 0)
        goto out;
    rc = parse_problem(cli.problem, text, len, &cli.limits, &problem);
    if (rc < 0)
        rc = refuse_follower(cli.problem, problem, "explore");
    if (rc >= 0)
        goto out;
    t1 = now_ms();
    bar.on = cli.progress && rank == 0 && isatty(STDERR_FILENO);
    bar.t0 = bar.last = t1;
    cli.o.stop = stop_requested;
    catch_stop_signals(old, NULL);
    results = results_stream();
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    c0 = (double)cpu.tv_sec + 1e-9 * (double)cpu.tv_nsec;
#ifdef TSG_HAVE_MPI
    st = tsg_explore_mpi(problem, &cli.o, explore_progress, &bar, &cat, message, sizeof message);
#else
    st = tsg_explore(problem, &cli.o, explore_progress, &bar, &cat, message, sizeof message);
#endif
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    c1 = (double)cpu.tv_sec + 1e-9 * (double)cpu.tv_nsec;
    catch_stop_signals(NULL, old);
    if (bar.on)
        fputs("\r\033[K", stderr);
    t2 = now_ms();
    if (st != TSG_OK) {
        error("%s: %s", cli.problem, message[0] ? message : tsg_strerror(st));
        rc = st == TSG_EBACKEND ? EXIT_USAGE
             : st == TSG_ENOMEM ? EXIT_INTERNAL
                                : EXIT_PROBLEM;
        goto out;
    }
    if (!cat) { /* an MPI rank other than 0: its part is done */
        rc = EXIT_CONVERGED;
        goto out;
    }
    tsg_catalogue_info_get(cat, &info);
    mem = open_memstream(&buf, &blen);
    if (!mem) {
        error("cannot allocate the output buffer: %s", strerror(errno));
        rc = EXIT_INTERNAL;
        goto out;
    }
    st = cli.json ? tsg_write_catalogue_json(mem, problem, cat)
                  : tsg_write_catalogue_table(mem, problem, cat);
    if (fclose(mem) != 0 || st != TSG_OK) {
        error("cannot render the output: %s", tsg_strerror(st == TSG_OK ? TSG_ENOMEM : st));
        rc = EXIT_INTERNAL;
        goto out;
    }
    if (cli.start_k && cli.start_k > tsg_catalogue_count(cat)) {
        error("--write-start %zu: the catalogue has %zu equilibri%s", cli.start_k,
              tsg_catalogue_count(cat), tsg_catalogue_count(cat) == 1 ? "um" : "a");
        rc = EXIT_USAGE;
        goto out;
    }
    /* the files (all or none), then standard output */
    out_init(&set);
    for (i = 0; cli.csv_prefix && i < sizeof tables / sizeof tables[0]; i++) {
        char *name = malloc(strlen(cli.csv_prefix) + 32);
        FILE *f;
        if (!name) {
            out_fail(&set, EXIT_INTERNAL, cli.csv_prefix, 0);
            break;
        }
        sprintf(name, "%s%s", cli.csv_prefix, tables[i].suffix);
        f = out_open(&set, name);
        free(name);
        if (f) {
            errno = 0;
            out_close(&set, f, tables[i].write(f, cat));
        }
    }
    if (cli.grid_file && (mem = out_open(&set, cli.grid_file)) != NULL) {
        errno = 0;
        out_close(&set, mem, tsg_render_catalogue_svg(mem, cat, NULL));
    }
    if (cli.start_k && (mem = out_open(&set, cli.start_file)) != NULL) {
        errno = 0;
        st = tsg_write_catalogue_start(mem, text, len, cat, cli.start_k - 1, message,
                                       sizeof message);
        if (st != TSG_OK && st != TSG_EIO) {
            error("%s: %s", cli.start_file, message[0] ? message : tsg_strerror(st));
            set.rc = st == TSG_EINVAL ? EXIT_USAGE : EXIT_INTERNAL; /* said */
            out_close(&set, mem, TSG_OK);
        } else {
            out_close(&set, mem, st);
        }
    }
    rc = out_commit(&set);
    if (rc >= 0)
        goto out;
    fwrite(buf, 1, blen, results);
    rc = output_flushed(results);
    if (rc >= 0)
        goto out;
    rc = EXIT_CONVERGED;
    if (info.interrupted) {
        error("interrupted: the catalogue covers the %zu of %zu starts solved", info.attempted,
              info.starts);
        rc = EXIT_NOCONV;
    }
    if (cli.stats) {
        double ts, tm, tv, cpu_s = c1 - c0, wall = (t2 - t1) / 1e3;
        tsg_catalogue_timing(cat, &ts, &tm, &tv);
        fprintf(stderr,
                "stats: read %.3f ms, explore %.3f ms (solves %.3f ms, merge %.3f ms, verify "
                "%.3f ms), %zu starts, %.0f starts/s, cpu %.3f s, %.0f starts per cpu second, "
                "%d threads, %llu iterations\n",
                t1 - t0, t2 - t1, 1e3 * ts, 1e3 * tm, 1e3 * tv, info.attempted,
                wall > 0 ? (double)info.attempted / wall : 0, cpu_s,
                cpu_s > 0 ? (double)info.attempted / cpu_s : 0, info.options.threads,
                info.iterations);
    }
out:
    if (results != stdout && fclose(results) != 0 && (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)) {
        error("write error on standard output: %s", strerror(errno));
        rc = EXIT_USAGE;
    }
#ifdef TSG_HAVE_MPI
    rc = tsg_mpi_bcast_int(rc);
#endif
    free(buf);
    free(text);
    tsg_catalogue_free(cat);
    tsg_problem_free(problem);
    return rc;
}

int main(int argc, char **argv)
{
    struct cli cli;
    int rc;

#ifdef TSG_HAVE_MPI
    {
        /* build/tensegrity-mpi: only rank 0 speaks (src/analysis/explore_mpi.c) */
        int mpi_size;
        if (tsg_mpi_init(&argc, &argv, &mpi_size) != 0) {
            if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
                tsg_mpi_abort(EXIT_INTERNAL);
        }
    }
#endif
    if (argc >= 2 && strcmp(argv[1], "path") == 0)
        rc = path_main(argc - 1, argv + 1);
    else if (argc >= 2 && strcmp(argv[1], "explore") == 0)
        rc = explore_main(argc - 1, argv + 1);
    else
        rc = parse_args(argc, argv, &cli);
    if (rc < 0)
        rc = cli.render_cmd ? run_render(&cli) : run_solve(&cli);
    /* (path_main returns an exit code, never -1) */
    if ((ferror(stdout) || fclose(stdout) != 0) && !stdout_failed) {
        error("write error on standard output: %s", strerror(errno ? errno : EIO));
        if (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)
            rc = EXIT_USAGE;
    }
#ifdef TSG_HAVE_MPI
    tsg_mpi_finalize();
#endif
    return rc;
}
