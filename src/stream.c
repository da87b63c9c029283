/* The text of the JSON readers (src/stream.h). */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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

void tsg_error_set(tsg_error *err, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}

tsg_status tsg_read_text_string(const char *text, size_t len, const char *name, char **out,
                                tsg_error *err)
{
    char *copy;
    *out = NULL;
    if (!text && len > 0) {
        tsg_error_set(err, "%s: no text", name);
        return TSG_EINVAL;
    }
    copy = len < SIZE_MAX ? malloc(len + 1) : NULL;
    if (!copy) {
        tsg_error_set(err, "%s: out of memory", name);
        return TSG_ENOMEM;
    }
    if (len > 0)
        memcpy(copy, text, len);
    copy[len] = '\0';
    *out = copy;
    return TSG_OK;
}

tsg_status tsg_read_text_stream(FILE *in, const char *name, char **out, size_t *len,
                                tsg_error *err)
{
    tsg_status st;
    *out = NULL;
    if (!in) {
        tsg_error_set(err, "%s: no input stream", name);
        return TSG_EINVAL;
    }
    st = tsg_read_stream(in, out, len);
    if (st == TSG_ENOMEM)
        tsg_error_set(err, "%s: out of memory", name);
    else if (st != TSG_OK) {
        int e = errno;
        tsg_error_set(err, "%s: cannot read the file: %s", name,
                      e ? strerror(e) : "read error");
    }
    return st;
}

tsg_status tsg_read_document(int from_stream, FILE *in, const char *text, size_t len,
                             const char *name, const char *default_name, const char *what,
                             void *out, tsg_error *err, tsg_text_parser parse)
{
    tsg_error scratch;
    char *copy = NULL;
    tsg_status st;
    if (!err)
        err = &scratch;
    err->message[0] = '\0';
    if (!name)
        name = default_name;
    if (!out) {
        tsg_error_set(err, "%s: no place for the %s", name, what);
        return TSG_EINVAL;
    }
    st = from_stream ? tsg_read_text_stream(in, name, &copy, &len, err)
                     : tsg_read_text_string(text, len, name, &copy, err);
    if (st == TSG_OK)
        st = parse(copy, len, name, out, err);
    free(copy);
    return st;
}
