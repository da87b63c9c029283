/* SPDX-License-Identifier: MIT */
/* Private: what the two problem formats' readers share.  src/io/read.c
   reads the thesis format (prism or struts with lengths, ties between
   strut ends) and dispatches a document with "nodes" to src/io/read_nodes.c,
   the node format (docs/problem-format.md, "The node format"); each gives
   the other the pieces both formats have. */
#ifndef TSG_READ_IMPL_H
#define TSG_READ_IMPL_H

#include "io/json_in.h"
#include "tsg_problem.h"

/* ---------------------------------------------- from src/io/read.c */

/* The status of a library call made while building the problem, as a
   read's result (TSG_ENOMEM: out of memory; others: "rejected by the
   model"). */
int tsg_read_library(tsg_jin_reader *r, const tsg_jin_place *at, tsg_status st);
/* "spring" or "cable". */
int tsg_read_tie_kind(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_tie_kind *kind);
/* A tie's name: 1 to 15 printable ASCII characters other than space,
   comma, double quote and backslash, into name[16]. */
int tsg_read_tie_name(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      char name[16]);
/* The ties' names are distinct; named[i] says whether the file's tie i
   (model tie first + i) was given its name; ties is their array's place. */
int tsg_read_tie_names_distinct(tsg_jin_reader *r, const tsg_model *m, size_t first,
                                const unsigned char *named, const tsg_jin_place *ties);
/* "turning_force": {"magnitude", "offset_deg", "reference"?, "follow"?}
   into *load (kind TSG_LOAD_TURNING, its offset in radians). */
int tsg_read_turning(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     tsg_load *load);
/* The fields of a load on a strut beside the strut it names, in both
   formats: "force" or "turning_force", "at", "moment_eps", "moment_beta"
   of the object v (at place at) into *load, "at" into *at_value with
   *has_at 1 (0 when it is absent).  1, or 0 with the reader's error (an
   empty load, force and turning force both given, a field of the wrong
   type). */
int tsg_read_strut_load_fields(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                               tsg_load *load, int *has_at, double *at_value);
/* "solver" and "output" into the problem's options. */
int tsg_read_solver(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o);
int tsg_read_output(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o);

/* ----------------------------------------- from src/io/read_nodes.c */

/* A document is in the node format when its top-level object has
   "nodes" or "tables". */
int tsg_read_is_node_format(const tsg_jin_value *doc);
/* The node format's document into *out; tables (may be NULL) opens the CSV
   tables it names. */
int tsg_read_node_document(tsg_jin_reader *r, const tsg_jin_value *doc,
                           const tsg_table_opener *tables, tsg_problem **out);
/* A document of the thesis format (no "nodes") that uses a key of the
   node format is refused with a message that says so. */
int tsg_read_no_node_keys(tsg_jin_reader *r, const tsg_jin_value *doc);

/* ---------------------------------------- from src/io/read_tables.c */

/* Where the entries of a node-format problem came from, for the messages of
   tsg_model_finalise that name one ("strut 3: ..."): a CSV table (file
   non-NULL; line[c][i] the line of entry i + 1) or the JSON (file NULL). */
enum { TSG_FROM_NODES, TSG_FROM_STRUTS, TSG_FROM_TIES, TSG_FROM_LOADS, TSG_FROM_N };
typedef struct {
    const char *file[TSG_FROM_N];
    size_t *line[TSG_FROM_N];
    size_t n[TSG_FROM_N], cap[TSG_FROM_N];
} tsg_table_origins;

/* The table `key` of "tables" ("nodes", "members", "supports" or "loads";
   path its string, at its place) opened by op, into m (kind: the ties' kind
   of "tie_model"); the lines of its entries into o. */
int tsg_read_table(tsg_jin_reader *r, const char *key, const char *path, const tsg_jin_place *at,
                   const tsg_table_opener *op, tsg_tie_kind kind, tsg_model *m,
                   tsg_table_origins *o);
void tsg_table_origins_free(tsg_table_origins *o);

#endif /* TSG_READ_IMPL_H */
