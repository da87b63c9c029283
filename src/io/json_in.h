/* SPDX-License-Identifier: MIT */
/* Private: the JSON input toolkit, the one front of the readers of problem
   files (src/io/read.c), result files (src/render/doc.c) and the problem
   rewrite of explore --write-start (src/io/rewrite.c).  It reads the text
   of a document (a stream or a string, under a size limit), parses it and
   explains a syntax error the same way for every reader, and gives the
   readers their places ("loads[2].force"), messages ("FILE: PLACE:
   PROBLEM") and typed reads of values.  cJSON is behind it: a JSON value
   is an opaque tsg_jin_value outside src/io. */
#ifndef TSG_JSON_IN_H
#define TSG_JSON_IN_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_io.h"
#include "tsg_status.h"

/* ---------------------------------------------------- values and places */

/* A parsed JSON value; borrowed from its document. */
typedef struct cJSON tsg_jin_value;

int tsg_jin_is_object(const tsg_jin_value *v);
int tsg_jin_is_array(const tsg_jin_value *v);
int tsg_jin_is_string(const tsg_jin_value *v);
int tsg_jin_is_number(const tsg_jin_value *v); /* finite or not */
int tsg_jin_is_bool(const tsg_jin_value *v);
int tsg_jin_is_null(const tsg_jin_value *v);
/* The string of a string value, the number of a number value. */
const char *tsg_jin_string(const tsg_jin_value *v);
double tsg_jin_number(const tsg_jin_value *v);
/* The elements of an array or the members of an object in order: the
   first (NULL if none) and the one after v (NULL after the last); a
   member's key. */
const tsg_jin_value *tsg_jin_first(const tsg_jin_value *v);
const tsg_jin_value *tsg_jin_next(const tsg_jin_value *v);
const char *tsg_jin_key(const tsg_jin_value *member);
/* The elements of an array or the members of an object. */
size_t tsg_jin_length(const tsg_jin_value *v);
/* The member `key` of object obj, or NULL. */
const tsg_jin_value *tsg_jin_member(const tsg_jin_value *obj, const char *key);

/* A place in a document, as a chain up to the top level (up == NULL): a
   member `key` of its parent, or (key == NULL) element `index` of its
   parent array.  Written "loads[2].strut"; the top level is "(top level)". */
typedef struct tsg_jin_place {
    const struct tsg_jin_place *up;
    const char *key;
    size_t index;
} tsg_jin_place;

tsg_jin_place tsg_jin_at_key(const tsg_jin_place *up, const char *key);
tsg_jin_place tsg_jin_at_index(const tsg_jin_place *up, size_t index);
/* The top level of a document. */
tsg_jin_place tsg_jin_top(void);

/* --------------------------------------------------------------- messages */

/* The state of one read: where messages go, and the first failure. */
typedef struct {
    const char *name;  /* the document's name for messages */
    char *msg;         /* the caller's message buffer (may be NULL) */
    size_t msglen;     /* its size in bytes (0: no message) */
    tsg_status status; /* TSG_OK until the first failure */
    size_t max_count;  /* the largest count the document may ask for
                          (tsg_read_limits.max_count) */
    size_t max_bytes;  /* the largest document (tsg_read_limits.max_bytes;
                          the tables a problem names each have as much) */
} tsg_jin_reader;

/* Records "NAME: PLACE: PROBLEM" (TSG_EPARSE) unless a failure is already
   recorded.  These return 0, so that readers can `return tsg_jin_fail(...)`. */
int tsg_jin_fail(tsg_jin_reader *r, const tsg_jin_place *at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Records the message as it is (TSG_EPARSE; no NAME or PLACE before it):
   a problem's other files, its CSV tables, name their own places. */
int tsg_jin_fail_text(tsg_jin_reader *r, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* "expected EXPECTED, got VALUE" (tsg_jin_describe). */
int tsg_jin_expected(tsg_jin_reader *r, const tsg_jin_place *at, const char *expected,
                     const tsg_jin_value *v);
/* "NAME: out of memory" (TSG_ENOMEM). */
int tsg_jin_nomem(tsg_jin_reader *r);

/* Most bytes of a key or string of a document quoted in a message. */
#define TSG_JIN_MAX_QUOTE 40
/* Room for one value described in a message ("got ..."): the quoted bytes,
   each possibly escaped as \u00XX, plus quotes and an ellipsis. */
#define TSG_JIN_VALUE_TEXT (6 * TSG_JIN_MAX_QUOTE + 16)

/* What a value is, for "got ...": its number, its string quoted, true,
   false, null, "an array", "an object".  buf has TSG_JIN_VALUE_TEXT bytes. */
void tsg_jin_describe(const tsg_jin_value *v, char *buf, size_t len);
/* s in double quotes, at most TSG_JIN_MAX_QUOTE bytes of it (then "..."),
   with quotes, backslashes and control characters escaped so that the
   message stays on one line. */
void tsg_jin_quote(const char *s, char *buf, size_t len);
/* The shortest of %.15g and %.17g that reads back as x ("a number too
   large for a double" if it is not finite). */
void tsg_jin_number_text(double x, char *buf, size_t len);
/* "a number", "an array", ... */
const char *tsg_jin_type_name(const tsg_jin_value *v);

/* ------------------------------------------------------------ typed reads */

/* Each returns 1 on success, else 0 with the failure recorded. */

/* Key tables are arrays whose elements start with the key (const char *):
   tsg_jin_keys(r, obj, at, TSG_JIN_KEYS(table)). */
#define TSG_JIN_KEYS(table)                                                                        \
    (const void *)(table), sizeof(table) / sizeof((table)[0]), sizeof((table)[0])
/* Index of key in such a table of n entries of `stride` bytes, or n. */
size_t tsg_jin_key_find(const char *key, const void *table, size_t n, size_t stride);
/* Every member of obj is a key of the table, and appears once. */
int tsg_jin_keys(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at,
                 const void *table, size_t n, size_t stride);
/* The member key of obj (at place at), or NULL if it is absent; a key that
   appears twice fails. */
const tsg_jin_value *tsg_jin_get(tsg_jin_reader *r, const tsg_jin_value *obj,
                                 const tsg_jin_place *at, const char *key);
/* The same, failing ("missing \"KEY\"") when it is absent. */
const tsg_jin_value *tsg_jin_require(tsg_jin_reader *r, const tsg_jin_value *obj,
                                     const tsg_jin_place *at, const char *key);
int tsg_jin_object(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at);

/* Ranges of real numbers. */
typedef enum {
    TSG_JIN_ANY,         /* a number */
    TSG_JIN_POSITIVE,    /* a number > 0 */
    TSG_JIN_NONNEGATIVE, /* a number >= 0 */
    TSG_JIN_UNIT         /* a number > 0 and < 1 */
} tsg_jin_range;
/* A finite number in the range. */
int tsg_jin_real(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                 tsg_jin_range range, double *x);
/* A finite number, or null or absent (v NULL): NaN.  The writers' encoding
   of a value that is not finite. */
int tsg_jin_real_or_null(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         double *x);
/* An integral number from min to max; why (may be "") explains min. */
int tsg_jin_integer(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, long min,
                    long max, const char *why, long *out);
/* A count the document asks for: an integer from min to r->max_count. */
int tsg_jin_count(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, long min,
                  const char *why, long *out);
/* An array of at most r->max_count entries; `what` names them ("ties"). */
int tsg_jin_within_count(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         const char *what);
/* true or false: *b 1 or 0. */
int tsg_jin_bool(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, int *b);
/* A string: *s borrows it from the document. */
int tsg_jin_text(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                 const char **s);
/* One of n words (n >= 2): *which is its index.  "expected \"a\", \"b\" or
   \"c\", got ..." otherwise. */
int tsg_jin_word(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                 const char *const *words, size_t n, size_t *which);
/* An array of exactly n numbers into out; form names them, as in
   "[x, y, z]". */
int tsg_jin_vector(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, size_t n,
                   const char *form, double *out);
/* An array of `rows` rows of `cols` numbers, one row per strut, into out
   (rows * cols). */
int tsg_jin_rows(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, size_t rows,
                 size_t cols, const char *form, double *out);
/* A strut end in the thesis' notation: "A<j>" is the top of strut j, "E<j>"
   its base (j from 1 to nstruts, no leading zeros): *strut = j - 1, *top 1
   for A, 0 for E. */
int tsg_jin_strut_end(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      size_t nstruts, size_t *strut, int *top);
/* "strut WHICH does not exist (...)": a strut number beyond the nstruts
   struts, or 0. */
int tsg_jin_no_strut(tsg_jin_reader *r, const tsg_jin_place *at, const char *which, size_t nstruts);

/* ------------------------------------------------------------ documents */

/* Where a document comes from, and what it is called in messages. */
typedef struct {
    int from_stream; /* 1: all of `in` (NULL is refused, TSG_EINVAL) */
    FILE *in;
    const char *text; /* 0: text[0..len) (need not end in a NUL; may
                               be NULL if len is 0) */
    size_t len;
    const char *name; /* NULL: default_name */
    const char *default_name;
    const char *what; /* "problem", for "no place for the problem" */
    size_t max_bytes; /* the largest text (SIZE_MAX: none) */
    size_t max_count; /* tsg_jin_reader.max_count */
} tsg_jin_source;

/* Interprets the parsed document `root` (a JSON value of any type) into
   out, with failures recorded in r; returns 1 on success. */
typedef int (*tsg_jin_interpret)(tsg_jin_reader *r, const tsg_jin_value *root, const void *arg,
                                 void *out);

/* Reads one document: its text (more than max_bytes is refused,
   TSG_EPARSE, "NAME: the input is larger than ..."), the checks of the
   text and the parse (tsg_jin_parse), then interpret(r, root, arg, out).
   Before that msg (may be NULL, msglen 0) is cleared, and a NULL `out` is
   refused: "NAME: no place for the WHAT" (TSG_EINVAL).  NAME is the name
   with its control characters escaped, so that every message stays on one
   line.  The caller sets what `out` points to beforehand.  Returns TSG_OK
   or the status of the first failure: TSG_EPARSE (any fault of the
   document), TSG_EIO (the stream cannot be read), TSG_ENOMEM, TSG_EINVAL. */
tsg_status tsg_jin_read(const tsg_jin_source *src, tsg_jin_interpret interpret, const void *arg,
                        void *out, char *msg, size_t msglen);

/* The parse of text (len bytes and a NUL after them) into *root (free with
   tsg_jin_free), refusing what JSON text or these files cannot hold: an
   empty text, a NUL byte, a syntax error (explained with line:column and
   what was expected), invalid UTF-8, a raw control character or \u0000 in
   a string.  The failure is recorded in r (TSG_EPARSE, or TSG_ENOMEM when
   the parser runs out of memory); returns 1 on success. */
int tsg_jin_parse(tsg_jin_reader *r, const char *text, size_t len, tsg_jin_value **root);
void tsg_jin_free(tsg_jin_value *root);

#endif /* TSG_JSON_IN_H */
