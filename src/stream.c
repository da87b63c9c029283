/* Reading a whole stream into memory (src/stream.h). */
#include <errno.h>
#include <stdlib.h>

#include "stream.h"

/* First buffer size; it doubles as needed. */
#define STREAM_CHUNK 4096

tsg_status tsg_read_stream(FILE *in, char **out, size_t *outlen)
{
    char *text = NULL;
    size_t len = 0, cap = 0;
    *out = NULL;
    *outlen = 0;
    for (;;) {
        size_t want, got;
        if (cap - len < 2) { /* room for at least one byte and the NUL */
            size_t ncap = cap ? 2 * cap : STREAM_CHUNK;
            char *grown = ncap > cap ? realloc(text, ncap) : NULL;
            if (!grown) {
                free(text);
                return TSG_ENOMEM;
            }
            text = grown, cap = ncap;
        }
        want = cap - len - 1;
        errno = 0;
        got = fread(text + len, 1, want, in);
        len += got;
        if (got < want)
            break;
    }
    if (ferror(in)) {
        int e = errno;
        free(text);
        errno = e;
        return TSG_EIO;
    }
    text[len] = '\0';
    *out = text;
    *outlen = len;
    return TSG_OK;
}
