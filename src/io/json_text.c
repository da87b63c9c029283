/* SPDX-License-Identifier: MIT */
/* The text of a JSON document, from a stream or a string under a size
   limit, and the front of every reader: tsg_jin_read (src/io/json_in.h). */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/status_impl.h"
#include "io/json_in.h"

/* First buffer size; it doubles as needed. */
#define STREAM_CHUNK 4096

/* Reads `in` to its end, at most max_bytes of it (SIZE_MAX: no limit).  On
   TSG_OK *out owns the bytes (free()), followed by a NUL not counted in
   *outlen.  TSG_EPARSE if `in` holds more than max_bytes, TSG_ENOMEM, or
   TSG_EIO with errno as fread left it (0 if it set none); *out is then
   NULL. */
static tsg_status read_stream(FILE *in, size_t max_bytes, char **out, size_t *outlen)
{
    char *text = NULL;
    size_t len = 0, cap = 0;
    *out = NULL;
    *outlen = 0;
    for (;;) {
        size_t want, got;
        if (len > max_bytes) {
            free(text);
            return TSG_EPARSE;
        }
        if (cap - len < 2) { /* room for at least one byte and the NUL */
            size_t ncap = cap ? 2 * cap : STREAM_CHUNK;
            char *grown;
            if (max_bytes < SIZE_MAX - 2 && ncap > max_bytes + 2)
                ncap = max_bytes + 2; /* one byte beyond the limit tells */
            grown = ncap > cap ? realloc(text, ncap) : NULL;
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
    if (len > max_bytes) {
        free(text);
        return TSG_EPARSE;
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

/* A NUL-terminated copy of text[0..len) (text may be NULL only if len is
   0) into *out (free()); TSG_EINVAL or TSG_ENOMEM with the message. */
static tsg_status text_string(const char *text, size_t len, const char *name, char **out, char *msg,
                              size_t msglen)
{
    char *copy;
    *out = NULL;
    if (!text && len > 0) {
        tsg_say(msg, msglen, "%s: no text", name);
        return TSG_EINVAL;
    }
    copy = len < SIZE_MAX ? malloc(len + 1) : NULL;
    if (!copy) {
        tsg_say(msg, msglen, "%s: out of memory", name);
        return TSG_ENOMEM;
    }
    if (len > 0)
        memcpy(copy, text, len);
    copy[len] = '\0';
    *out = copy;
    return TSG_OK;
}

/* The message of an input over the limit. */
static void too_large(char *msg, size_t msglen, const char *name, size_t max_bytes)
{
    tsg_say(msg, msglen,
            "%s: the input is larger than %zu bytes, the reader's limit "
            "(tsg_read_limits.max_bytes; tensegrity --max-input BYTES raises it)",
            name, max_bytes);
}

/* All of `in` (read_stream, at most max_bytes) into *out (free()) and
   *len; TSG_EINVAL, TSG_ENOMEM, TSG_EIO or TSG_EPARSE (over the limit)
   with the message. */
static tsg_status text_stream(FILE *in, const char *name, size_t max_bytes, char **out, size_t *len,
                              char *msg, size_t msglen)
{
    tsg_status st;
    *out = NULL;
    if (!in) {
        tsg_say(msg, msglen, "%s: no input stream", name);
        return TSG_EINVAL;
    }
    st = read_stream(in, max_bytes, out, len);
    if (st == TSG_ENOMEM)
        tsg_say(msg, msglen, "%s: out of memory", name);
    else if (st == TSG_EPARSE)
        too_large(msg, msglen, name, max_bytes);
    else if (st != TSG_OK) {
        int e = errno;
        tsg_say(msg, msglen, "%s: cannot read the file: %s", name, e ? strerror(e) : "read error");
    }
    return st;
}

/* `name` for one-line messages: control characters (a newline in a file
   name) escaped as \n, \t or \xHH, a backslash as \\; NULL if out of
   memory. */
static char *escaped_name(const char *name)
{
    size_t n = 0, i;
    char *e;
    for (i = 0; name[i]; i++)
        n += (unsigned char)name[i] < 0x20 || name[i] == 0x7F ? 4 : name[i] == '\\' ? 2 : 1;
    e = malloc(n + 1);
    if (!e)
        return NULL;
    for (i = 0, n = 0; name[i]; i++) {
        unsigned char c = (unsigned char)name[i];
        if (c == '\n' || c == '\t' || c == '\\') {
            e[n++] = '\\';
            e[n++] = c == '\n' ? 'n' : c == '\t' ? 't' : '\\';
        } else if (c < 0x20 || c == 0x7F) {
            n += (size_t)sprintf(e + n, "\\x%02X", c);
        } else {
            e[n++] = (char)c;
        }
    }
    e[n] = '\0';
    return e;
}

tsg_status tsg_jin_read(const tsg_jin_source *src, tsg_jin_interpret interpret, const void *arg,
                        void *out, char *msg, size_t msglen)
{
    tsg_jin_reader r;
    tsg_jin_value *root = NULL;
    char *copy = NULL, *shown;
    size_t len = src->len;
    tsg_status st;
    if (msg && msglen)
        msg[0] = '\0';
    shown = escaped_name(src->name ? src->name : src->default_name);
    if (!shown) {
        tsg_say(msg, msglen, "%s: out of memory", src->default_name);
        return TSG_ENOMEM;
    }
    if (!out) {
        tsg_say(msg, msglen, "%s: no place for the %s", shown, src->what);
        free(shown);
        return TSG_EINVAL;
    }
    if (src->from_stream) {
        st = text_stream(src->in, shown, src->max_bytes, &copy, &len, msg, msglen);
    } else if (len > src->max_bytes) {
        too_large(msg, msglen, shown, src->max_bytes);
        st = TSG_EPARSE;
    } else {
        st = text_string(src->text, len, shown, &copy, msg, msglen);
    }
    if (st == TSG_OK) {
        r.name = shown, r.msg = msg, r.msglen = msglen, r.status = TSG_OK,
        r.max_count = src->max_count, r.max_bytes = src->max_bytes;
        if (tsg_jin_parse(&r, copy, len, &root))
            interpret(&r, root, arg, out);
        tsg_jin_free(root);
        st = r.status;
    }
    free(copy);
    free(shown);
    return st;
}
