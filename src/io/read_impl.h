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
/* "solver" and "output" into the problem's options. */
int tsg_read_solver(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o);
int tsg_read_output(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o);

/* ----------------------------------------- from src/io/read_nodes.c */

/* A document is in the node format when its top-level object has
   "nodes". */
int tsg_read_is_node_format(const tsg_jin_value *doc);
/* The node format's document into *out. */
int tsg_read_node_document(tsg_jin_reader *r, const tsg_jin_value *doc, tsg_problem **out);
/* A document of the thesis format (no "nodes") that uses a key of the
   node format is refused with a message that says so. */
int tsg_read_no_node_keys(tsg_jin_reader *r, const tsg_jin_value *doc);

#endif /* TSG_READ_IMPL_H */
