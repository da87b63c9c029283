/* SPDX-License-Identifier: MIT */
/* Problem files (JSON) in, results (text report, JSON, CSV) out.  These are
   the only functions that know the file formats (docs/problem-format.md,
   docs/output.md).  They read and write the streams they are given; the
   library opens no file. */
#ifndef TSG_IO_H
#define TSG_IO_H

#include <stdio.h>
#include "tsg_solve.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Reads a problem from `in` (the whole stream), named `name` in messages.
   On TSG_OK *out owns a new problem (tsg_problem_free()).  On failure *out is
   NULL and message (msglen bytes; may be NULL / 0; TSG_MESSAGE_MAX
   holds any in full) names the file, the place in it (a JSON path such as
   loads[2].strut, or line:column for syntax errors) and what is wrong:
   TSG_EPARSE for any fault of the file (also one larger than the limits
   below), TSG_EIO if it cannot be read, TSG_ENOMEM (also when the JSON
   parser runs out of memory: "FILE: out of memory").  The name is quoted
   with its control characters escaped (\n, \t, \xHH), so that the
   message stays on one line.  Never prints. */
tsg_status tsg_read_problem(FILE *in, const char *name, tsg_problem **out, char *message,
                            size_t msglen);

/* Reads a problem from a string of length len (need not be NUL-terminated). */
tsg_status tsg_read_problem_string(const char *text, size_t len, const char *name,
                                   tsg_problem **out, char *message, size_t msglen);

/* What a reader accepts, against inputs that would exhaust the memory: the
   two readers above take the defaults. */
#define TSG_READ_MAX_BYTES ((size_t)64 << 20) /* 64 MiB */
#define TSG_READ_MAX_COUNT ((size_t)1000000)
typedef struct {
    size_t max_bytes; /* the largest input (default TSG_READ_MAX_BYTES); a
                         longer one is refused with TSG_EPARSE, reading no
                         more than one byte beyond it */
    size_t max_count; /* the largest count the file may ask for (default
                         TSG_READ_MAX_COUNT): a prism's n, "steps", and the
                         entries of "struts", "ties", "loads", "fixed" and
                         "slots" (and the rows of each CSV table, each of
                         which may have max_bytes too) */
} tsg_read_limits;
void tsg_read_limits_default(tsg_read_limits *limits);
/* tsg_read_problem and tsg_read_problem_string under `limits` (NULL: the
   defaults). */
tsg_status tsg_read_problem_limited(FILE *in, const char *name, const tsg_read_limits *limits,
                                    tsg_problem **out, char *message, size_t msglen);
tsg_status tsg_read_problem_string_limited(const char *text, size_t len, const char *name,
                                           const tsg_read_limits *limits, tsg_problem **out,
                                           char *message, size_t msglen);

/* The CSV tables a node-format problem names ("tables": {"nodes":
   "nodes.csv", ...}, docs/problem-format.md): the library opens no file, so
   the caller's open() gives the table at `path` (as written in the problem)
   as a stream, or NULL with its one-line reason in message (msglen bytes);
   the reader reads it to its end and hands it back to close().  arg is the
   caller's. */
typedef struct {
    FILE *(*open)(void *arg, const char *path, char *message, size_t msglen);
    void (*close)(void *arg, FILE *table);
    void *arg;
} tsg_table_opener;

/* tsg_read_problem_string_limited, with the tables the problem names opened
   by *tables (NULL: a problem that names tables is refused, TSG_EPARSE).  A
   table's fault is reported "TABLE: line N, column COL: PROBLEM" (TSG_EPARSE);
   one that cannot be opened "FILE: tables.KEY: REASON" (TSG_EIO). */
tsg_status tsg_read_problem_tables(const char *text, size_t len, const char *name,
                                   const tsg_read_limits *limits, const tsg_table_opener *tables,
                                   tsg_problem **out, char *message, size_t msglen);

/* Writing.  Flags select what goes out. */
enum {
    TSG_WRITE_ALL_STEPS = 1 /* every step, not just the final state (report) */
};

/* Readable report of the final state (or every state with
   TSG_WRITE_ALL_STEPS).  Returns TSG_EIO on a write error. */
tsg_status tsg_write_report(FILE *out, const tsg_problem *problem, const tsg_result *result,
                            unsigned flags);

/* The whole result as one JSON object {"status": ..., "steps": [...]}
   (docs/output.md).  Numbers are printed with %.17g; non-finite ones as null. */
tsg_status tsg_write_json(FILE *out, const tsg_problem *problem, const tsg_result *result);

/* CSV tables: one row per step, per step and strut, per step and tie. */
tsg_status tsg_write_csv_steps(FILE *out, const tsg_result *result);
tsg_status tsg_write_csv_struts(FILE *out, const tsg_result *result);
tsg_status tsg_write_csv_ties(FILE *out, const tsg_result *result);
/* The CSV tables of a structure of nodes (tsg_model_is_general): one row
   per step and node, per step and member (struts, then ties), per step and
   supported node.  The struts and ties tables above are a thesis model's,
   these a structure of nodes': each returns TSG_EINVAL for the other kind
   of model (the steps table is both's). */
tsg_status tsg_write_csv_nodes(FILE *out, const tsg_result *result);
tsg_status tsg_write_csv_members(FILE *out, const tsg_result *result);
tsg_status tsg_write_csv_reactions(FILE *out, const tsg_result *result);
/* One row per step and load on a strut of a structure of nodes (the
   strut by its number in the problem file, its kind, `at`, the force at
   the state's load factor, a turning force's direction, the joint
   moments); TSG_EINVAL for a thesis model. */
tsg_status tsg_write_csv_strut_loads(FILE *out, const tsg_result *result);

/* The writers above need every state of the result, and return TSG_EINVAL
   for a streamed result (tsg_solve_stream) that released some, or for a
   NULL out or result.  Each of them is the head, the states in order and
   the tail of its format, which the three functions below write one by one:
   tsg_write_state from tsg_solve_stream's callback, as each state comes,
   and the head and tail from the finished result.  Concatenated in that
   order they are byte for byte the document of the whole-result writer
   (the report with TSG_WRITE_ALL_STEPS).  The CSV heads are the header
   lines and their tails are empty.  tsg_write_state returns TSG_EINVAL if
   state i is not held, and checks the stream's error flag without flushing
   it (a failure of what is still buffered shows at the next flush); the
   head and tail flush.  problem may be NULL (the report then leaves out
   what it would take from it). */
typedef enum {
    TSG_FORMAT_REPORT = 0,         /* tsg_write_report */
    TSG_FORMAT_JSON = 1,           /* tsg_write_json */
    TSG_FORMAT_CSV_STEPS = 2,      /* tsg_write_csv_steps */
    TSG_FORMAT_CSV_STRUTS = 3,     /* tsg_write_csv_struts */
    TSG_FORMAT_CSV_TIES = 4,       /* tsg_write_csv_ties */
    TSG_FORMAT_CSV_NODES = 5,      /* tsg_write_csv_nodes */
    TSG_FORMAT_CSV_MEMBERS = 6,    /* tsg_write_csv_members */
    TSG_FORMAT_CSV_REACTIONS = 7,  /* tsg_write_csv_reactions */
    TSG_FORMAT_CSV_STRUT_LOADS = 8 /* tsg_write_csv_strut_loads */
} tsg_format;
tsg_status tsg_write_head(FILE *out, tsg_format format, const tsg_problem *problem,
                          const tsg_result *result);
tsg_status tsg_write_state(FILE *out, tsg_format format, const tsg_result *result, size_t i);
tsg_status tsg_write_tail(FILE *out, tsg_format format, const tsg_problem *problem,
                          const tsg_result *result);

#ifdef __cplusplus
}
#endif

#endif /* TSG_IO_H */
