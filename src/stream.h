/* Private: reading a whole stream into memory, for the JSON readers of
   problems (src/read.c) and results (src/render.c). */
#ifndef TSG_STREAM_H
#define TSG_STREAM_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_status.h"

/* Reads `in` to its end.  On TSG_OK *text owns the bytes (free()), followed by
   a NUL not counted in *len.  TSG_ENOMEM, or TSG_EIO with errno as fread left
   it (0 if it set none); *text is then NULL. */
tsg_status tsg_read_stream(FILE *in, char **text, size_t *len);

#endif /* TSG_STREAM_H */
