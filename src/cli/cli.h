/* SPDX-License-Identifier: MIT */
/* Private: what the commands of the command line share (docs/architecture.md):
   the exit codes and the one map from a status to them, the messages and the
   usage error, the number options, the input files, the atomic output of a
   command's files and standard output, the spool of solve's documents, the
   stop signals, and the pictures of solve --render and render.  Each
   command is one file (cmd_*.c) with one entry point, listed in the command
   table of main.c. */
#ifndef TSG_CLI_H
#define TSG_CLI_H

#include <getopt.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "io/out.h"
#include "io/statics_io.h"
#include "tsg.h"
#include "tsg_inverse.h"
#include "tsg_render.h"

/* ---------------------------------------------------- commands (cmd_*.c) */

/* A command's entry point: argv[0] is the command's name, the options and
   arguments follow in any order.  Returns the exit code. */
int cmd_solve(int argc, char **argv);
int cmd_path(int argc, char **argv);
int cmd_explore(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_analyse(int argc, char **argv);
int cmd_formfind(int argc, char **argv);
int cmd_design(int argc, char **argv);
int cmd_inverse(int argc, char **argv);

/* The global help (main.c): the synopsis of every command, solve's and
   render's options, the exit codes. */
void cli_usage(FILE *out);
/* "tensegrity VERSION" on standard output; returns EXIT_CONVERGED. */
int cli_version(void);

/* ------------------------------------------------------ exit codes (cli.c) */

/* Exit codes, documented in cli_usage() and docs/output.md. */
enum {
    EXIT_CONVERGED = 0, /* every step converged */
    EXIT_NOCONV = 1,    /* the solve did not converge (result still written) */
    EXIT_USAGE = 2,     /* usage error, or a file that cannot be read/written */
    EXIT_PROBLEM = 3,   /* bad problem file */
    EXIT_INTERNAL = 4   /* out of memory or internal error */
};

/* The exit code of a command that ends with status st and has written no
   result: 0 for TSG_OK; 1 for a computation that did not get there
   (TSG_ENOCONV, TSG_ESINGULAR, TSG_EDOMAIN: Yin's equations without a
   solution, a path that cannot start); 2 for a stream that cannot be read
   or written (TSG_EIO) or a method that is not built in (TSG_EBACKEND); 3
   for bad input (TSG_EPARSE, TSG_EINVAL); 4 for out of memory (TSG_ENOMEM)
   and anything else. */
int exit_code(tsg_status st);
/* The exit code of a command whose result is written and says how it
   ended: 0 for TSG_OK, 1 otherwise. */
int exit_written(tsg_status st);
/* The exit code of a writer's failure st: 2 for the stream's (TSG_EIO),
   else 4 (out of memory, or arguments the writer refuses: the command's
   own error). */
int exit_write_failed(tsg_status st);

/* ------------------------------------------------------- messages (cli.c) */

/* "tensegrity: MESSAGE" on one line of stderr: control characters in it (a
   newline in a file name) are escaped, \n as "\\n" and others as
   "\\xHH". */
void error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A usage error of command cmd (NULL: of the command line as a whole):
   "tensegrity: [CMD: ]MESSAGE" and "Try 'tensegrity [CMD ]--help'.".
   Returns EXIT_USAGE. */
int usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* "unknown method 'NAME'; known methods: ..."; returns EXIT_USAGE. */
int unknown_method(const char *name);

/* -------------------------------------------------- number options (cli.c) */

/* How the value of a number option is read. */
typedef struct {
    int whole;                     /* 1: a whole number, digits only */
    unsigned long long wmin, wmax; /* whole: its range */
    int suffix;                    /* whole: k, M or G multiply it by 1024^1..3 */
    size_t count;                  /* real: this many numbers, comma-separated */
    double min, max;               /* real: the range of each */
    int above_min;                 /* real: min itself is out (> min) */
    const char *expected;          /* "expected EXPECTED, got 'ARG'"; NULL: said
                                         from the range */
} number_spec;

/* Reads the value arg of option opt (for command cmd's usage error, NULL:
   the global one) into *whole or real[0..count).  Returns 0, or EXIT_USAGE
   after the message. */
int parse_number(const char *cmd, const char *opt, const char *arg, const number_spec *spec,
                 unsigned long long *whole, double *real);
/* --max-input BYTES and --max-count N: a whole number >= 1 with an optional
   suffix k, M or G, into *out.  Returns 0, or EXIT_USAGE. */
int parse_limit(const char *opt, const char *arg, size_t *out);

/* ---------------------------------------------------------- input (cli.c) */

/* The whole of `path` ('-': standard input) into *text, *len (free()), or
   of it max_bytes + 1 bytes, so that the reader refuses it as too long
   without reading on.  Returns -1, or the exit code after the message. */
int read_input(const char *path, size_t max_bytes, char **text, size_t *len);
/* The problem from text (its file `path`).  Returns -1, or the exit code
   after the message. */
int parse_problem(const char *path, const char *text, size_t len, const tsg_read_limits *limits,
                  tsg_problem **out);
/* read_input and parse_problem. */
int read_problem(const char *path, const tsg_read_limits *limits, tsg_problem **out);
/* Refuses a problem with follower loads, which only `tensegrity path`
   solves (they have no potential).  Returns -1, or EXIT_USAGE after the
   message. */
int refuse_follower(const char *file, const tsg_problem *p, const char *command);

/* Milliseconds of CLOCK_MONOTONIC. */
double now_ms(void);

/* A progress line on standard error for a long run: shown once the run has
   taken a second, when standard error is a terminal or with -v, with the
   time so far and an estimate of the time left from the fraction done. */
typedef struct {
    double t0; /* when the run began (now_ms) */
    int on;    /* shown at all */
    int shown; /* a line is on the screen */
} progress_line;
void progress_begin(progress_line *p, int verbose, int quiet);
/* fraction in [0, 1] of the run done; what: "step 3 of 10" and the like. */
void progress_show(progress_line *p, double fraction, const char *what);
/* Ends the line if one was shown. */
void progress_end(progress_line *p);

/* ---------------------------------------------------- stop signals (cli.c) */

/* SIGINT, SIGTERM, SIGHUP (what a terminal, a batch scheduler or a closed
   session sends) and SIGUSR1 (which mpirun forwards to every rank, SIGINT
   it does not): path and explore stop at the next step or start and write
   what they reached, saying so (exit 1).  A second signal ends the
   program. */
typedef struct {
    struct sigaction old[4];
} stop_handlers;
/* Catches the stop signals (clearing the flag), saving the handlers. */
void stop_signals_catch(stop_handlers *saved);
void stop_signals_restore(const stop_handlers *saved);
/* Whether a stop signal came (user unused): tsg_path_options.stop and
   tsg_explore_options.stop. */
int stop_requested(void *user);

/* -------------------------------------------------- output (out_files.c) */

/* The files one command writes, all or none: each is written to a
   temporary file beside its target and renamed onto it by out_commit only
   when every file of the set is complete; after any failure every temporary
   file is removed and no target has changed.  A target that exists and is
   not a regular file (a device such as /dev/null, a FIFO, /dev/stdout)
   cannot be replaced: it is written in place, as it is opened, and its
   bytes cannot be taken back.  A symbolic link to a regular file is
   followed: the file it names is replaced, the link stays. */
struct out_file;
typedef struct {
    struct out_file *file;
    size_t n, cap;
    int rc; /* -1, or the exit code of the first failure (said) */
} out_set;

void out_init(out_set *s);
/* Opens the next file of the set, PREFIX followed by suffix (NULL: none);
   NULL after a failure (said, now or earlier). */
FILE *out_open(out_set *s, const char *prefix, const char *suffix);
/* The file f of the set is written, `st` the status of its writer (errno
   as the writer left it on TSG_EIO): closes it and records any failure.
   Returns f's size in bytes (0 on failure). */
size_t out_close(out_set *s, FILE *f, tsg_status st);
/* A writer of one whole file from `what`. */
typedef tsg_status (*out_writer)(FILE *f, const void *what);
/* out_open, write(f, what) and out_close: the whole file PREFIX+suffix.
   Returns its size in bytes (0 on failure). */
size_t out_write(out_set *s, const char *prefix, const char *suffix, out_writer write,
                 const void *what);
/* `--csv -`: the table of write(what) on out (standard output, or the
   descriptor explore keeps for it), after a line
   "# NAME" (the file's name without the prefix) and before an empty line,
   so that the tables of one command follow one another there.  Returns -1,
   or the exit code after saying why. */
int out_table_stdout(FILE *out, const char *name, out_writer write, const void *what);
/* Whether a --csv PREFIX means standard output ("-"). */
int out_is_stdout(const char *prefix);

/* Records a failure of the set said elsewhere (the first one counts):
   exit code rc. */
void out_failed(out_set *s, int rc);
/* Ends the set: renames every temporary file onto its target if nothing
   failed, else removes them all.  Returns -1, or the exit code of the
   failure (said).  A rename that fails after others succeeded (the
   directory changed under us) leaves those renamed. */
int out_commit(out_set *s);
/* Ends the set after a failure said elsewhere: removes every temporary
   file. */
void out_abort(out_set *s);

/* Standard output (or the stream explore writes its results to) at the
   end: -1, or EXIT_USAGE after saying why (once). */
int out_flushed(FILE *out);
/* The end of main: closes standard output, saying a write error that was
   not said, which turns the exit code rc of a run that wrote its result
   into EXIT_USAGE.  Returns the exit code. */
int out_close_stdout(int rc);

/* ------------------------------------------------------- spool (spool.c) */

/* A document assembled while it is computed, whose head comes last: the
   states are spooled, in memory up to 16 MiB (SPOOL_MEMORY) and then in an
   unlinked temporary file in $TMPDIR (or /tmp), so that a long load path
   needs the memory of one state, not of all of them. */
typedef struct {
    FILE *f;   /* NULL: not in use */
    char *buf; /* in memory: the bytes so far */
    size_t len;
    int on_disk;
} spool;

/* 0, or -1 after saying why. */
int spool_open(spool *sp);
/* After each state: moves a spool that outgrew its memory to disk.
   Returns 0, or -1 after saying why. */
int spool_check(spool *sp);
/* Copies the spooled bytes to out.  Returns 0, or -1 after saying why (a
   write error on out is left to its caller's check). */
int spool_copy(spool *sp, FILE *out);
void spool_close(spool *sp);

/* ------------------------------------------- options of solve and render */

/* The options of solve and render (solve_options.c), parsed as one set:
   they share --stats, --max-input and the drawing options, and each names
   the other's options when it refuses them. */
typedef struct {
    const char *file; /* the problem (solve) or the result (render) */
    /* solve */
    int json, all_steps, have_method, have_output;
    tsg_method method;      /* --method */
    unsigned output;        /* --output LIST: its TSG_OUTPUT_* bits */
    const char *csv_prefix; /* --csv PREFIX; NULL: no CSV */
    const char *render_dir; /* --render DIR; NULL: no pictures */
    int solve_only;         /* the last option of solve only (its letter) */
    /* render */
    const char *out_dir; /* --out DIR */
    int render_only;     /* --out was given */
    /* both */
    int stats;
    int help;               /* --help was given: the command prints its help */
    int quiet, verbose;     /* -q: no report on standard output, no progress;
                                  -v: the progress line always, and --stats */
    tsg_read_limits limits; /* --max-input, --max-count */
    int have_max_input;
    /* the drawing options */
    int all, labels, forces, have_overlay, have_view;
    int have_node, node_top, node_component, have_component; /* --node, --component;
                                                                node_top -1: node_strut is
                                                                a node's index */
    size_t node_strut;
    size_t overlay;
    double azimuth, elevation;
} solve_args;

/* Fills *a from argv (argv[0] is the command).  Returns -1 to go on, or the
   exit code (0 after --help or --version). */
int solve_args_parse(int argc, char **argv, solve_args *a);
/* The options of solve and render, for getopt_long. */
const struct option *solve_args_options(void);
/* The name of the option of letter c ("--json"), for the messages. */
const char *solve_args_name(int c);

/* ---------------------------------------------------- pictures (pictures.c) */

/* The pictures of doc in directory a->render_dir (created with its missing
   parents): the final state (every state with --all) in 3D and in plan,
   the plots and the viewer, as files of the set, with the drawing options
   of a.  *bytes adds up their sizes.  Returns -1, or the exit code; then
   pictures_done ends the run. */
typedef struct pictures pictures;
int pictures_draw(const solve_args *a, const char *dir, const tsg_render_doc *doc, out_set *set,
                  pictures **run, size_t *bytes);
/* After the set's out_commit (rc its result, -1 for success): removes the
   directories pictures_draw made if the set failed, else prints the names
   written if `list`; frees run (NULL is a no-op).  Returns the number of
   files. */
size_t pictures_done(pictures *run, int rc, int list);

/* ------------------------------ the statics commands (statics_common.c) */

/* The options every statics command (analyse, formfind, design, inverse)
   takes. */
typedef struct {
    const char *cmd;  /* the command's name */
    const char *file; /* the problem */
    /* csv_prefix "-": the tables on standard output, instead of the report */
    const char *csv_prefix, *write_problem;
    /* -v: the whole report (every singular value and eigenvalue, the
       members' force densities, the whole sensitivity) */
    int json, quiet, verbose;
    /* the command reads the thesis format too (statics_load then reads
       its statics keys only) */
    int thesis_ok;
    tsg_read_limits limits;
} statics_args;

/* Fills *a from argv (argv[0] is the command); --write-problem only when
   write_problem is set; usage prints the command's help.  Returns -1 to go
   on, or the exit code (0 after --help). */
int statics_args_parse(int argc, char **argv, int write_problem, void (*usage)(FILE *),
                       statics_args *a);

/* A problem of the node format as a framework of the statics module:
   members are the struts (first, rigid and elastic in the file's order)
   and then the ties. */
typedef struct {
    const char *file; /* its name in messages */
    char *text;       /* the file's text, for --write-problem */
    size_t len;
    tsg_problem *p;
    const tsg_model *m;
    tsg_statics_input in;  /* the keys "prestress", "formfind", "inverse" */
    int verbose;           /* -v */
    int thesis;            /* a thesis-format problem (thesis_ok): file, text,
                              len, p, m, in only */
    size_t nn, ns, nt, nb; /* nodes, struts (rigid and elastic), ties, members */
    size_t nbars;          /* the elastic struts among the ns */
    size_t *rigid;         /* ns: strut k's index among the rigid struts
                              (tsg_model_length), (size_t)-1 if elastic */
    double *xyz;           /* 3 nn: the nodes */
    size_t *ends;          /* 2 nb */
    unsigned char *fixed;  /* 3 nn: supported components */
    unsigned char *is_tie; /* nb */
    double *k;             /* nb: the stiffness of the ties and elastic struts,
                              INFINITY for the rigid struts */
    double *w0;            /* nb: their free lengths, NaN for the rigid struts */
    tsg_framework fw;
} statics_problem;

/* Reads a->file (node format only) and its statics keys into *sp.
   Returns -1, or the exit code after the message. */
int statics_load(const statics_args *a, statics_problem *sp);
void statics_free(statics_problem *sp);
/* The loads that act at full load (3 nn into f): the node loads and each
   strut's weight, half at each of its nodes. */
void statics_loads(const statics_problem *sp, double *f);
/* inverse's "actuate" (src/cli/cmd_actuate.c): the free lengths of the
   chosen ties, on a structure of nodes (the configuration prescribed: the
   linear balance) and on the thesis format (the wanted points: Newton on
   the free lengths).  Return the exit code. */
int actuate_nodes(const statics_args *a, const statics_problem *sp);
int actuate_thesis(const statics_args *a, const statics_problem *sp);
/* "strut 2" or "tie T1" for member k, into buf (>= 48 bytes). */
const char *statics_member(const statics_problem *sp, size_t k, char *buf, size_t len);
/* The library's message msg with "member K" said as the problem names it
   ("strut 2", "tie T1"): "tensegrity: FILE: MESSAGE".  Returns exit_code(st). */
int statics_fail(const statics_problem *sp, const char *msg, tsg_status st);
/* The struts' lengths against their nodes' distance (design, inverse: the
   geometry is wanted as given): -1, or EXIT_PROBLEM after
   "FILE: struts[j]: wanted positions violate a strut length ...". */
int statics_check_lengths(const statics_problem *sp);

/* What a statics command writes: the JSON document and the report
   (standard output), the CSV tables (PREFIX-SUFFIX) and the problem file
   of --write-problem (NULL: none). */
typedef struct {
    out_writer json, report, problem;
    const char *csv_suffix[3];
    out_writer csv[3];
} statics_writers;

/* The files (the CSV tables and the problem: all or none), then the JSON
   or the report on standard output.  Returns the exit code: rc_done (0, or
   1 for an answer that is not exact) when everything is written. */
int statics_write(const statics_args *a, const statics_writers *w, const void *what, int rc_done);

/* JSON and report helpers: the problem file's name and the command as the
   document's first members; the members' table. */
void statics_json_head(FILE *f, const statics_problem *sp, const char *command);
void statics_json_members(FILE *f, const statics_problem *sp, const double *force,
                          const double *free_length);
/* The members' table, as CSV (a header and a row per member: member, kind,
   node1, node2, length, force, free_length, force_density; a NULL column
   is left empty) or as the report's lines. */
tsg_status statics_members_csv(FILE *f, const statics_problem *sp, const double *length,
                               const double *force, const double *free_length, const double *q);
void statics_members_report(FILE *f, const statics_problem *sp, const double *length,
                            const double *force, const double *free_length);
/* The wanted prestress of the problem's "prestress" (design, analyse) as
   a spec for the analysis e; *target (free()) holds MATCH's member forces.
   Returns -1, or EXIT_PROBLEM after "FILE: prestress...: PROBLEM". */
int statics_prestress(const statics_problem *sp, const tsg_eqmat *e, tsg_prestress_spec *spec,
                      double **target);

/* n vectors v (3 each) at nodes (0-based; NULL: node i for row i), as the
   CSV table "node,NAME1,NAME2,NAME3" (names[0..3) measured in dim) or as
   the report's lines "  node K  X  Y  Z". */
tsg_status statics_vectors_csv(FILE *f, const statics_problem *sp, const char *const names[3],
                               tsg_dim dim, size_t n, const size_t *node, const double *v);
void statics_vectors_report(FILE *f, size_t n, const size_t *node, const double *v);

/* The counts of the equilibrium matrix as JSON members ("counts": {...})
   and as the report's lines. */
void statics_json_counts(FILE *f, const tsg_eqmat_counts *c);
void statics_report_counts(FILE *f, const tsg_eqmat_counts *c);

#endif /* TSG_CLI_H */
