/* Private: the text of the JSON readers of problems (src/read.c) and
   results (src/render.c), from a stream or a string, with their messages. */
#ifndef TSG_STREAM_H
#define TSG_STREAM_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_io.h"
#include "tsg_status.h"

/* Reads `in` to its end.  On TSG_OK *text owns the bytes (free()), followed by
   a NUL not counted in *len.  TSG_ENOMEM, or TSG_EIO with errno as fread left
   it (0 if it set none); *text is then NULL. */
tsg_status tsg_read_stream(FILE *in, char **text, size_t *len);

/* Writes the formatted message into err->message (truncated). */
void tsg_error_set(tsg_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The text a reader parses, named `name` in the messages: a NUL-terminated
   copy of text[0..len) (text may be NULL only if len is 0), or all of `in`
   (tsg_read_stream).  On TSG_OK *out owns it (free()), followed by a NUL not
   counted in len; otherwise *out is NULL and err says "NAME: ..."
   (TSG_EINVAL, TSG_ENOMEM, TSG_EIO). */
tsg_status tsg_read_text_string(const char *text, size_t len, const char *name, char **out,
                                tsg_error *err);
tsg_status tsg_read_text_stream(FILE *in, const char *name, char **out, size_t *len,
                                tsg_error *err);

/* Reads the text of one document and hands it to parse: the front of
   tsg_read_problem(_string) and tsg_render_read(_string).  The text is all
   of `in` if from_stream (tsg_read_text_stream), else text[0..len)
   (tsg_read_text_string).  parse gets it with len bytes
   and a NUL after them, the name (default_name if `name` is NULL), `out`
   and err, and returns the status.  Before that, err (a scratch one if
   NULL) is cleared, and a NULL `out` is refused: "NAME: no place for the
   WHAT" (TSG_EINVAL).  The caller sets what `out` points to beforehand. */
typedef tsg_status (*tsg_text_parser)(const char *text, size_t len, const char *name,
                                      void *out, tsg_error *err);
tsg_status tsg_read_document(int from_stream, FILE *in, const char *text, size_t len,
                             const char *name, const char *default_name, const char *what,
                             void *out, tsg_error *err, tsg_text_parser parse);

#endif /* TSG_STREAM_H */
