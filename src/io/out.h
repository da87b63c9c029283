/* SPDX-License-Identifier: MIT */
/* Private: the primitives of every writer (results, paths, catalogues and
   pictures): JSON values, CSV fields, and the status of a stream at the end
   of a write.  Numbers are written with %.17g, -0 as 0; a non-finite number
   is null in JSON (which has no NaN or Inf) and an empty field in CSV;
   strings are escaped per RFC 8259 (JSON) and RFC 4180 (CSV). */
#ifndef TSG_OUT_H
#define TSG_OUT_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_model.h"
#include "tsg_solve.h"
#include "tsg_status.h"

/* ------------------------------------------------------------------ JSON */

void tsg_json_num(FILE *out, double x);
/* [x0, x1, ...] */
void tsg_json_nums(FILE *out, const double *x, size_t n);
/* "text", or null for NULL */
void tsg_json_str(FILE *out, const char *s);
/* A member of a state or an entry, on lines of its own at six spaces:
   `"key": [` and n rows of `stride` numbers, one row per line, then `],`;
   or `"key": null,` for x NULL (a state that does not keep them). */
void tsg_json_rows(FILE *out, const char *key, const double *x, size_t n, size_t stride);
/* The same rows on one line: [[x0, ...], [...], ...], n rows of `stride`. */
void tsg_json_matrix(FILE *out, const double *x, size_t n, size_t stride);

/* The problem's "units" as {"length": "mm", "force": "N"}, or null when
   the problem gives none (or problem is NULL). */
void tsg_json_units(FILE *out, const tsg_problem *problem);

/* The ties' ends and free lengths of a path or a catalogue, members of the
   top level: `"tie_ends": [["A1", "A2"], ...],\n  "free_lengths": [...]`
   (without a comma after). */
void tsg_json_tie_structure(FILE *out, const tsg_model *m);

/* A structure of nodes' state, members on lines of their own at six
   spaces, each followed by a comma: "struts" with each strut's nodes
   (from 1), length and axial force (force: nstruts numbers), and
   "reactions", one {"node", "fix", "force"} per supported node ("fix"
   its held components, ["x", "z"]) and ("fix": ["floor"]) per node
   that the floor of solver.ground pushes up (reaction: 3 numbers per
   node). */
void tsg_json_strut_forces(FILE *out, const tsg_model *m, const double *force);
void tsg_json_reactions(FILE *out, const tsg_model *m, const double *reaction);

/* ------------------------------------------------------------------- CSV */

/* ",x", or "," for a non-finite x. */
void tsg_csv_num(FILE *out, double x);
/* tsg_csv_num of each of x[0..n). */
void tsg_csv_nums(FILE *out, const double *x, size_t n);
/* ",text", quoted when it holds a comma, a quote or a newline. */
void tsg_csv_text(FILE *out, const char *s);

/* What a column or a number is measured in (the problem's "units"). */
typedef enum {
    TSG_DIM_NONE = 0, /* a count, a ratio, a flag, a name */
    TSG_DIM_LENGTH,   /* units.length */
    TSG_DIM_FORCE,    /* units.force */
    TSG_DIM_ENERGY,   /* force times length: moments, Pi, residuals */
    TSG_DIM_ANGLE     /* radians */
} tsg_dim;
/* The unit of dim, "mm", "N", "N mm", "rad", into buf (len >= 40); "" when
   the problem gives no units (or dim is TSG_DIM_NONE). */
void tsg_unit_text(char *buf, size_t len, const tsg_problem *problem, tsg_dim dim);
/* A CSV header: the names, comma-separated, each followed by " [UNIT]"
   when the problem gives units, then a newline. */
typedef struct {
    const char *name;
    tsg_dim dim;
} tsg_csv_column;
void tsg_csv_header(FILE *out, const tsg_problem *problem, const tsg_csv_column *cols, size_t n);

/* ---------------------------------------------------------------- status */

/* The end of a write: TSG_EIO if anything written to out failed, after
   flushing it; TSG_OK otherwise. */
tsg_status tsg_write_status(FILE *out);
/* The same without a flush, after one part of many (a state of a result):
   an error of what the buffer still holds shows at the next flush or
   fclose. */
tsg_status tsg_write_error(FILE *out);

#endif /* TSG_OUT_H */
