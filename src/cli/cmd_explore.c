/* SPDX-License-Identifier: MIT */
/* tensegrity explore PROBLEM.json (docs/explore.md): solves the problem at
   its full load from many seeded starts (on threads, or over MPI ranks in
   build/tensegrity-mpi) and writes the catalogue of distinct equilibria:
   the files (CSV tables, the grid, a problem file that starts from one of
   them: all or none), then the table or JSON on standard output.  A stop
   signal ends the exploration with the catalogue so far. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"
#include "tsg_explore.h"
#ifdef TSG_HAVE_MPI
#include "analysis/explore_mpi.h"
#endif

static void explore_usage(FILE *out)
{
    fputs("Usage: tensegrity explore PROBLEM.json [--starts N] [--seed S] [--threads T]\n"
          "           [--method NAME] [--max-iter N] [--tol X]\n"
          "           [--symmetry none|cyclic|mirror] [--near N] [--near-radius R] [--valid-only]\n"
          "           [--radius R] [--eps-range MIN,MAX] [--beta-range MIN,MAX]\n"
          "           [--directions angles|sphere]\n"
          "           [--base-radius F | --base-box AMIN,AMAX,BMIN,BMAX]\n"
          "           [--json] [--csv PREFIX] [--write-start K FILE] [--stats] [--no-progress]\n"
          "\n"
          "Solves PROBLEM.json at its full load from N seeded random starts, and from starts\n"
          "near the problem's own states (its start and the end of its load path), and\n"
          "writes the distinct equilibria found, by increasing Pi, with their stability and\n"
          "whether each is still a tensegrity (ties taut, tops above the floor, no\n"
          "contact), the valid stable ones first.\n"
          "\n"
          "Options:\n"
          "  --starts N            number of random starts (default 1000)\n"
          "  --near N              starts near the problem's start state and the end of its\n"
          "                        load path, after the random ones (default 100; 0: none)\n"
          "  --near-radius R       how near: free angles within R rad, free bases within R\n"
          "                        times the longest strut (default 0.1)\n"
          "  --valid-only          keep only the equilibria that are valid tensegrities\n"
          "  --seed S              seed of the starts, an integer >= 0 (default 1)\n"
          "  --threads T           worker threads (default: the online CPUs); the result\n"
          "                        does not depend on it\n"
          "  --method NAME         solve each start with NAME, not the file's solver.method\n"
          "                        (newton finds equilibria of every kind, minimisers minima)\n"
          "  --max-iter N          iteration limit per start (default 30; 0: the file's\n"
          "                        solver.max_iter)\n"
          "  --tol X               equilibria within X are the same (lengths over the\n"
          "                        longest strut, angles in rad; default 1e-6)\n"
          "  --symmetry KIND       none (default); cyclic: also the same modulo strut\n"
          "                        j -> j+k with the rotation 2 pi k/n, where the\n"
          "                        structure and its loads have that symmetry; mirror:\n"
          "                        also mirror images (vertical planes, the floor) as one;\n"
          "                        a structure of nodes: mirror only, its nodes keeping\n"
          "                        their numbers\n"
          "  --radius R            strut radius of the contact check (default: the file's\n"
          "                        solver.contact_radius, 0.01, times the longest strut)\n"
          "  --eps-range MIN,MAX   eps of the starts uniform in (MIN, MAX] degrees\n"
          "                        (default -180,180)\n"
          "  --beta-range MIN,MAX  beta uniform in [MIN, MAX) degrees (default -90,90)\n"
          "  --directions KIND     angles: eps, beta of the starts uniform in those ranges\n"
          "                        (the default for the thesis format); sphere: strut\n"
          "                        directions uniform on the sphere (the default for a\n"
          "                        structure of nodes)\n"
          "  --base-radius F       free bases uniform within F times the longest strut of\n"
          "                        the start's bases (default 0.25)\n"
          "  --base-box AMIN,AMAX,BMIN,BMAX\n"
          "                        free bases uniform in this box instead\n"
          "  --json                write the catalogue as JSON instead of the table\n"
          "  --csv PREFIX          also write PREFIX-equilibria.csv, PREFIX-struts.csv and\n"
          "                        PREFIX-ties.csv ('-': the three tables on standard\n"
          "                        output, instead of the table)\n"
          "  --grid FILE           also draw the catalogue as a grid of small views (SVG)\n"
          "  --write-start K FILE  write PROBLEM.json with equilibrium K (from 1) as its\n"
          "                        start and one load step, for tensegrity solve\n"
          "  --stats               print the times and the starts per second to stderr\n"
          "  --no-progress         no progress bar (drawn on stderr when it is a terminal)\n"
          "  -q, --quiet           no table on standard output (the files, --json or\n"
          "                        --csv - still written), no progress bar\n"
          "  -v, --verbose         the progress bar even when stderr is not a terminal,\n"
          "                        and --stats\n"
          "  --                    end of the options (a file name that begins with '-')\n"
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
          "     is still written; or no start state (Yin's equations have no solution)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file\n"
          "  4  out of memory or internal error\n"
          "\n"
          "The output is described in docs/explore.md.\n",
          out);
}

typedef struct {
    tsg_read_limits limits;
    const char *problem, *csv_prefix, *start_file, *grid_file;
    size_t start_k; /* 1-based; 0: no --write-start */
    int json, stats, progress, quiet, verbose;
    tsg_explore_options o;
} explore_args;

/* The option codes of explore (beyond the characters). */
enum {
    O_STARTS = 256,
    O_SEED,
    O_THREADS,
    O_METHOD,
    O_MAXIT,
    O_TOL,
    O_SYM,
    O_RADIUS,
    O_EPS,
    O_BETA,
    O_BRAD,
    O_BOX,
    O_JSON,
    O_CSV,
    O_WSTART,
    O_STATS,
    O_NOPROG,
    O_GRID,
    O_MAXIN,
    O_MAXCOUNT,
    O_NEAR,
    O_NEARR,
    O_VALID,
    O_QUIET,
    O_VERBOSE,
    O_DIRS
};

static const struct option options[] = { { "starts", required_argument, NULL, O_STARTS },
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
                                         { "directions", required_argument, NULL, O_DIRS },
                                         { "json", no_argument, NULL, O_JSON },
                                         { "csv", required_argument, NULL, O_CSV },
                                         { "grid", required_argument, NULL, O_GRID },
                                         { "write-start", required_argument, NULL, O_WSTART },
                                         { "stats", no_argument, NULL, O_STATS },
                                         { "no-progress", no_argument, NULL, O_NOPROG },
                                         { "max-input", required_argument, NULL, O_MAXIN },
                                         { "max-count", required_argument, NULL, O_MAXCOUNT },
                                         { "near", required_argument, NULL, O_NEAR },
                                         { "near-radius", required_argument, NULL, O_NEARR },
                                         { "valid-only", no_argument, NULL, O_VALID },
                                         { "quiet", no_argument, NULL, O_QUIET },
                                         { "verbose", no_argument, NULL, O_VERBOSE },
                                         { "help", no_argument, NULL, 'h' },
                                         { NULL, 0, NULL, 0 } };

/* A whole number from min to max of option opt into *out.  Returns 0, or
   EXIT_USAGE after the message. */
static int count(const char *opt, const char *arg, unsigned long long min, unsigned long long max,
                 unsigned long long *out)
{
    const number_spec spec = { .whole = 1, .wmin = min, .wmax = max };
    return parse_number("explore", opt, arg, &spec, out, NULL);
}

/* n finite numbers separated by commas into v; `what` names them in the
   message.  Returns 0, or EXIT_USAGE after the message. */
static int numbers(const char *opt, const char *arg, size_t n, const char *what, double *v)
{
    const number_spec spec = { .count = n, .min = -HUGE_VAL, .max = HUGE_VAL, .expected = what };
    return parse_number("explore", opt, arg, &spec, NULL, v);
}

/* A number > 0 (>= 0 if zero_ok) into *out.  Returns 0, or EXIT_USAGE. */
static int positive(const char *opt, const char *arg, int zero_ok, double *out)
{
    const number_spec spec = { .count = 1, .min = 0, .max = HUGE_VAL, .above_min = !zero_ok };
    return parse_number("explore", opt, arg, &spec, NULL, out);
}

/* --eps-range and --beta-range MIN,MAX in degrees into [*lo, *hi] in rad.
   Returns 0, or EXIT_USAGE. */
static int angle_range(const char *opt, const char *arg, double *lo, double *hi)
{
    double r[2];
    int rc = numbers(opt, arg, 2, "MIN,MAX in degrees", r);
    if (rc)
        return rc;
    if (!(r[0] < r[1] && r[1] - r[0] <= 360))
        return usage_error("explore",
                           "%s: expected MIN < MAX at most 360 degrees apart, got "
                           "'%s'",
                           opt, arg);
    *lo = r[0] * M_PI / 180, *hi = r[1] * M_PI / 180;
    return 0;
}

/* One option of explore into *a; optind may move on (--write-start K FILE).
   Returns 0 to go on, or the exit code (0 after --help: -1 then). */
static int explore_option(int c, int argc, char **argv, explore_args *a, int *sides)
{
    unsigned long long v = 0;
    int rc = 0;
    switch (c) {
    case 1:
        if (a->problem)
            return usage_error("explore", "unexpected argument '%s'", optarg);
        a->problem = optarg;
        break;
    case O_STARTS:
        rc = count("--starts", optarg, 1, (unsigned long long)SIZE_MAX / 2, &v);
        a->o.starts = (size_t)v;
        break;
    case O_SEED:
        rc = count("--seed", optarg, 0, UINT64_MAX, &v);
        a->o.seed = (uint64_t)v;
        break;
    case O_THREADS:
        rc = count("--threads", optarg, 1, 256, &v);
        a->o.threads = (int)v;
        break;
    case O_METHOD:
        if (tsg_method_from_name(optarg, &a->o.method) != TSG_OK)
            return unknown_method(optarg);
        a->o.method_set = 1;
        break;
    case O_MAXIT:
        rc = count("--max-iter", optarg, 0, INT_MAX, &v);
        a->o.max_iter = (int)v;
        break;
    case O_TOL: rc = positive("--tol", optarg, 0, &a->o.tol); break;
    case O_SYM:
        if (strcmp(optarg, "none") == 0)
            a->o.symmetry = TSG_SYMMETRY_NONE;
        else if (strcmp(optarg, "cyclic") == 0)
            a->o.symmetry = TSG_SYMMETRY_CYCLIC;
        else if (strcmp(optarg, "mirror") == 0)
            a->o.symmetry = TSG_SYMMETRY_MIRROR;
        else
            return usage_error("explore",
                               "--symmetry: unknown symmetry '%s' (known: none, "
                               "cyclic, mirror)",
                               optarg);
        break;
    case O_DIRS:
        if (strcmp(optarg, "angles") == 0)
            a->o.directions = TSG_DIRECTIONS_ANGLES;
        else if (strcmp(optarg, "sphere") == 0)
            a->o.directions = TSG_DIRECTIONS_SPHERE;
        else
            return usage_error("explore", "--directions: unknown draw '%s' (known: angles, sphere)",
                               optarg);
        break;
    case O_NEAR:
        rc = count("--near", optarg, 0, (unsigned long long)SIZE_MAX / 4, &v);
        a->o.near_starts = (size_t)v;
        break;
    case O_NEARR: rc = positive("--near-radius", optarg, 1, &a->o.near_radius); break;
    case O_VALID: a->o.valid_only = 1; break;
    case 'q':
    case O_QUIET: a->quiet = 1, a->progress = 0; break;
    case 'v':
    case O_VERBOSE: a->verbose = 1, a->stats = 1; break;
    case O_RADIUS: rc = positive("--radius", optarg, 0, &a->o.radius); break;
    case O_EPS: rc = angle_range("--eps-range", optarg, &a->o.eps_min, &a->o.eps_max); break;
    case O_BETA: rc = angle_range("--beta-range", optarg, &a->o.beta_min, &a->o.beta_max); break;
    case O_BRAD:
        rc = positive("--base-radius", optarg, 1, &a->o.base_radius);
        *sides |= 1;
        break;
    case O_BOX:
        rc = numbers("--base-box", optarg, 4, "AMIN,AMAX,BMIN,BMAX", a->o.box);
        if (!rc && (a->o.box[0] > a->o.box[1] || a->o.box[2] > a->o.box[3]))
            return usage_error("explore",
                               "--base-box: expected AMIN <= AMAX and BMIN <= BMAX, "
                               "got '%s'",
                               optarg);
        a->o.bases = TSG_BASES_BOX;
        *sides |= 2;
        break;
    case O_JSON: a->json = 1; break;
    case O_CSV:
        if (!optarg[0])
            return usage_error("explore", "--csv: empty prefix");
        a->csv_prefix = optarg;
        break;
    case O_GRID:
        if (!optarg[0])
            return usage_error("explore", "--grid: empty file name");
        a->grid_file = optarg;
        break;
    case O_WSTART:
        rc = count("--write-start", optarg, 1, (unsigned long long)SIZE_MAX / 2, &v);
        if (rc)
            break;
        if (optind >= argc || !argv[optind][0])
            return usage_error("explore", "--write-start needs K and FILE");
        a->start_k = (size_t)v;
        a->start_file = argv[optind++];
        break;
    case O_STATS: a->stats = 1; break;
    case O_NOPROG: a->progress = 0; break;
    case O_MAXIN: rc = parse_limit("--max-input", optarg, &a->limits.max_bytes); break;
    case O_MAXCOUNT: rc = parse_limit("--max-count", optarg, &a->limits.max_count); break;
    case 'h': explore_usage(stdout); return -1;
    case ':': return usage_error("explore", "option '%s' needs a value", argv[optind - 1]);
    default:
        if (optopt)
            return usage_error("explore", "unknown option '-%c'", optopt);
        return usage_error("explore", "unknown option '%s'", argv[optind - 1]);
    }
    return rc;
}

/* Fills *a from argv (argv[0] is "explore").  Returns -1 to go on, or the
   exit code (0 after --help). */
static int parse_args(int argc, char **argv, explore_args *a)
{
    int c, rc, sides = 0;
    memset(a, 0, sizeof *a);
    tsg_read_limits_default(&a->limits);
    tsg_explore_options_default(&a->o);
    a->progress = 1;
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    while ((c = getopt_long(argc, argv, "-:hqv", options, NULL)) != -1) {
        rc = explore_option(c, argc, argv, a, &sides);
        if (rc)
            return rc < 0 ? EXIT_CONVERGED : rc;
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (a->problem)
            return usage_error("explore", "unexpected argument '%s'", argv[optind]);
        a->problem = argv[optind];
    }
    if (!a->problem)
        return usage_error("explore", "no problem file given");
    if (a->quiet && a->verbose)
        return usage_error("explore", "-q and -v cannot both be given");
    if (out_is_stdout(a->csv_prefix) && a->json)
        return usage_error("explore", "--csv - and --json both write to standard output");
    if (sides == 3)
        return usage_error("explore", "--base-radius and --base-box cannot both be given");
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
            (int)(100.0 * (double)done / (double)total), done, total, found, (t - bar->t0) / 1e3);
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

static double cpu_seconds(void)
{
    struct timespec cpu;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu);
    return (double)cpu.tv_sec + 1e-9 * (double)cpu.tv_nsec;
}

/* What one run measured, for --stats. */
typedef struct {
    double t0, t1, t2; /* ms: start, read, explored */
    double c0, c1;     /* cpu seconds around the exploration */
} explore_times;

/* The problem's text (kept for --write-start) and the problem, read on rank
   0 and shared with the other ranks under MPI.  Returns -1, or the exit
   code after the message. */
static int read_shared(const explore_args *a, char **text, size_t *len, tsg_problem **problem)
{
    int rc = -1, rank = 0;
#ifdef TSG_HAVE_MPI
    rank = tsg_mpi_rank();
#endif
    if (rank == 0)
        rc = read_input(a->problem, a->limits.max_bytes, text, len);
#ifdef TSG_HAVE_MPI
    rc = tsg_mpi_bcast_int(rc);
    if (rc >= 0)
        *len = (size_t)-1;
    if (tsg_mpi_share_text(text, len) != TSG_OK)
        rc = EXIT_INTERNAL;
#endif
    if (rc >= 0)
        return rc;
    rc = parse_problem(a->problem, *text, *len, &a->limits, problem);
    if (rc < 0)
        rc = refuse_follower(a->problem, *problem, "explore");
    return rc;
}

/* The exploration, with the progress bar and the stop signals; results
   becomes the stream for the results.  *cat is NULL on MPI ranks other
   than 0.  Returns -1, or the exit code after the message. */
static int run(explore_args *a, const tsg_problem *problem, FILE **results, tsg_catalogue **cat,
               explore_times *t)
{
    struct explore_bar bar;
    stop_handlers saved;
    char message[512] = "";
    tsg_status st;
    int rank = 0;
#ifdef TSG_HAVE_MPI
    rank = tsg_mpi_rank();
#endif
    t->t1 = now_ms();
    bar.on = a->progress && rank == 0 && (a->verbose || isatty(STDERR_FILENO));
    bar.t0 = bar.last = t->t1;
    a->o.stop = stop_requested;
    stop_signals_catch(&saved);
    *results = results_stream();
    t->c0 = cpu_seconds();
#ifdef TSG_HAVE_MPI
    st = tsg_explore_mpi(problem, &a->o, explore_progress, &bar, cat, message, sizeof message);
#else
    st = tsg_explore(problem, &a->o, explore_progress, &bar, cat, message, sizeof message);
#endif
    t->c1 = cpu_seconds();
    stop_signals_restore(&saved);
    if (bar.on && isatty(STDERR_FILENO))
        fputs("\r\033[K", stderr); /* the bar erased */
    else if (bar.on)
        fputc('\n', stderr); /* -v into a file: the bar's last line kept */
    t->t2 = now_ms();
    if (st == TSG_OK)
        return -1;
    error("%s: %s", a->problem, message[0] ? message : tsg_strerror(st));
    return exit_code(st);
}

/* The catalogue's table or JSON into memory (*buf, *blen; free()), so that
   the files can fail before standard output is written.  Returns -1, or
   the exit code after the message. */
static int render_output(const explore_args *a, const tsg_problem *problem,
                         const tsg_catalogue *cat, char **buf, size_t *blen)
{
    FILE *mem = open_memstream(buf, blen);
    tsg_status st;
    if (!mem) {
        error("cannot allocate the output buffer: %s", strerror(errno));
        return EXIT_INTERNAL;
    }
    st = a->json ? tsg_write_catalogue_json(mem, problem, cat)
                 : tsg_write_catalogue_table(mem, problem, cat);
    if (fclose(mem) != 0 || st != TSG_OK) {
        error("cannot render the output: %s", tsg_strerror(st == TSG_OK ? TSG_ENOMEM : st));
        return EXIT_INTERNAL;
    }
    return -1;
}

/* The files of the catalogue (as files of one set). */
static tsg_status write_equilibria(FILE *f, const void *cat)
{
    return tsg_write_catalogue_csv_equilibria(f, cat);
}

static tsg_status write_struts(FILE *f, const void *cat)
{
    return tsg_write_catalogue_csv_struts(f, cat);
}

static tsg_status write_ties(FILE *f, const void *cat)
{
    return tsg_write_catalogue_csv_ties(f, cat);
}

static tsg_status write_grid(FILE *f, const void *cat)
{
    return tsg_render_catalogue_svg(f, cat, NULL);
}

/* --write-start K FILE: the problem file with equilibrium K as its start,
   into the set. */
static void write_start(const explore_args *a, const char *text, size_t len,
                        const tsg_catalogue *cat, out_set *set)
{
    char message[512] = "";
    FILE *f = out_open(set, a->start_file, NULL);
    tsg_status st;
    if (!f)
        return;
    errno = 0;
    st = tsg_write_catalogue_start(f, text, len, cat, a->start_k - 1, message, sizeof message);
    if (st != TSG_OK && st != TSG_EIO) {
        error("%s: %s", a->start_file, message[0] ? message : tsg_strerror(st));
        out_failed(set, exit_write_failed(st));
        st = TSG_OK; /* said */
    }
    out_close(set, f, st);
}

/* The files (all or none), then standard output.  Returns -1, or the exit
   code. */
static int write_outputs(const explore_args *a, const char *text, size_t len,
                         const tsg_catalogue *cat, const char *buf, size_t blen, FILE *results)
{
    out_set set;
    int rc;
    if (a->start_k && a->start_k > tsg_catalogue_count(cat)) {
        error("--write-start %zu: the catalogue has %zu equilibri%s", a->start_k,
              tsg_catalogue_count(cat), tsg_catalogue_count(cat) == 1 ? "um" : "a");
        return EXIT_USAGE;
    }
    out_init(&set);
    if (a->csv_prefix && !out_is_stdout(a->csv_prefix)) {
        out_write(&set, a->csv_prefix, "-equilibria.csv", write_equilibria, cat);
        out_write(&set, a->csv_prefix, "-struts.csv", write_struts, cat);
        out_write(&set, a->csv_prefix, "-ties.csv", write_ties, cat);
    }
    if (a->grid_file)
        out_write(&set, a->grid_file, NULL, write_grid, cat);
    if (a->start_k)
        write_start(a, text, len, cat, &set);
    rc = out_commit(&set);
    if (rc >= 0)
        return rc;
    if (out_is_stdout(a->csv_prefix)) {
        rc = out_table_stdout(results, "equilibria.csv", write_equilibria, cat);
        if (rc < 0)
            rc = out_table_stdout(results, "struts.csv", write_struts, cat);
        if (rc < 0)
            rc = out_table_stdout(results, "ties.csv", write_ties, cat);
        return rc;
    }
    if (a->quiet && !a->json)
        return -1;
    fwrite(buf, 1, blen, results);
    return out_flushed(results);
}

/* --stats: the times and the rate of starts. */
static void print_stats(const tsg_catalogue *cat, const tsg_catalogue_info *info,
                        const explore_times *t)
{
    double ts, tm, tv, cpu_s = t->c1 - t->c0, wall = (t->t2 - t->t1) / 1e3;
    tsg_catalogue_timing(cat, &ts, &tm, &tv);
    fprintf(stderr,
            "stats: read %.3f ms, explore %.3f ms (solves %.3f ms, merge %.3f ms, verify "
            "%.3f ms), %zu starts, %.0f starts/s, cpu %.3f s, %.0f starts per cpu second, "
            "%d threads, %llu iterations\n",
            t->t1 - t->t0, t->t2 - t->t1, 1e3 * ts, 1e3 * tm, 1e3 * tv, info->attempted,
            wall > 0 ? (double)info->attempted / wall : 0, cpu_s,
            cpu_s > 0 ? (double)info->attempted / cpu_s : 0, info->options.threads,
            info->iterations);
}

int cmd_explore(int argc, char **argv)
{
    explore_args a;
    explore_times t;
    tsg_problem *problem = NULL;
    tsg_catalogue *cat = NULL;
    tsg_catalogue_info info;
    char *text = NULL, *buf = NULL;
    size_t len = 0, blen = 0;
    FILE *results = stdout;
    int rc = parse_args(argc, argv, &a);
    if (rc >= 0)
        return rc;
    t.t0 = now_ms();
    rc = read_shared(&a, &text, &len, &problem);
    if (rc < 0)
        rc = run(&a, problem, &results, &cat, &t);
    if (rc < 0 && !cat)
        rc = EXIT_CONVERGED; /* an MPI rank other than 0: its part is done */
    if (rc < 0)
        rc = render_output(&a, problem, cat, &buf, &blen);
    if (rc < 0)
        rc = write_outputs(&a, text, len, cat, buf, blen, results);
    if (rc < 0) {
        tsg_catalogue_info_get(cat, &info);
        rc = EXIT_CONVERGED;
        if (info.interrupted) {
            error("interrupted: the catalogue covers the %zu of %zu starts solved", info.attempted,
                  info.starts);
            rc = EXIT_NOCONV;
        }
        if (a.stats)
            print_stats(cat, &info, &t);
    }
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
