/* SPDX-License-Identifier: MIT */
/* The parse of a JSON document (tsg_jin_parse, src/io/json_in.h): what
   JSON text or these files cannot hold is refused before or after cJSON's
   parse, and a syntax error is explained with its line:column and what was
   expected there, the same way for every reader. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/status_impl.h"
#include "io/json_in.h"

/* cJSON skips every byte <= ' ' between tokens. */
static int blank(unsigned char c)
{
    return c <= ' ';
}

/* What a lexical scan of the text up to some position found. */
typedef struct {
    int in_string;                  /* the position is inside a string literal */
    size_t string_start;            /* where that string opened */
    int key;                        /* that string (or the last one) is a key */
    size_t depth;                   /* arrays and objects open at the position */
    char open[CJSON_NESTING_LIMIT]; /* '[' or '{' of each, innermost last */
    int seen;                       /* a token precedes the position */
    char prev;                      /* the last character of that token */
} lex_state;

static int inner_is_object(const lex_state *s)
{
    return s->depth > 0 && s->depth <= CJSON_NESTING_LIMIT && s->open[s->depth - 1] == '{';
}

static void lex(const char *text, size_t upto, lex_state *s)
{
    size_t i;
    memset(s, 0, sizeof *s);
    for (i = 0; i < upto; i++) {
        char c = text[i];
        if (s->in_string) {
            if (c == '\\')
                i++;
            else if (c == '"')
                s->in_string = 0, s->prev = c;
            continue;
        }
        if (blank((unsigned char)c))
            continue;
        if (c == '"') {
            s->in_string = 1;
            s->string_start = i;
            s->key = inner_is_object(s) && (s->prev == '{' || s->prev == ',');
        } else if (c == '[' || c == '{') {
            if (s->depth < CJSON_NESTING_LIMIT)
                s->open[s->depth] = c;
            s->depth++;
        } else if ((c == ']' || c == '}') && s->depth > 0) {
            s->depth--;
        }
        s->seen = 1;
        s->prev = c;
    }
}

static void line_column(const char *text, size_t pos, size_t *line, size_t *column)
{
    size_t i;
    *line = 1, *column = 1;
    for (i = 0; i < pos; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\n')
            (*line)++, *column = 1;
        else if ((c & 0xC0) != 0x80) /* count characters, not UTF-8 bytes */
            (*column)++;
    }
}

static void describe_char(char c, char *buf, size_t len)
{
    unsigned char u = (unsigned char)c;
    if (u == 0)
        snprintf(buf, len, "NUL byte");
    else if (u > ' ' && u < 0x7F)
        snprintf(buf, len, "character '%c'", c);
    else
        snprintf(buf, len, "byte 0x%02X", u);
}

static int syntax_fail(tsg_jin_reader *r, const char *text, size_t pos, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int syntax_fail(tsg_jin_reader *r, const char *text, size_t pos, const char *fmt, ...)
{
    char problem[TSG_MESSAGE_MAX];
    size_t line, column;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(problem, sizeof problem, fmt, ap);
    va_end(ap);
    line_column(text, pos, &line, &column);
    tsg_say(r->msg, r->msglen, "%s:%zu:%zu: invalid JSON: %s", r->name, line, column, problem);
    r->status = TSG_EPARSE;
    return 0;
}

/* The length of the UTF-8 sequence at s (n bytes left), 0 if it is not a
   valid one (RFC 3629: no overlong forms, no surrogates, at most
   U+10FFFF). */
static size_t utf8_length(const unsigned char *s, size_t n)
{
    size_t len, k;
    unsigned char lo = 0x80, hi = 0xBF;
    if (s[0] >= 0xC2 && s[0] <= 0xDF)
        len = 2;
    else if (s[0] >= 0xE0 && s[0] <= 0xEF)
        len = 3, lo = s[0] == 0xE0 ? 0xA0 : 0x80, hi = s[0] == 0xED ? 0x9F : 0xBF;
    else if (s[0] >= 0xF0 && s[0] <= 0xF4)
        len = 4, lo = s[0] == 0xF0 ? 0x90 : 0x80, hi = s[0] == 0xF4 ? 0x8F : 0xBF;
    else
        return 0;
    if (n < len || s[1] < lo || s[1] > hi)
        return 0;
    for (k = 2; k < len; k++)
        if ((s[k] & 0xC0) != 0x80)
            return 0;
    return len;
}

/* What cJSON would take without a word: JSON text must be UTF-8 (RFC 8259),
   cJSON ends a string at an escaped NUL (\u0000) without saying so, and
   takes raw control characters in strings, which RFC 8259 forbids (they
   would break the one-line fields of the report).  Returns 1 if text (len
   bytes) has none of these, else fails with the place. */
static int check_text(tsg_jin_reader *r, const char *text, size_t len)
{
    const unsigned char *t = (const unsigned char *)text;
    size_t i = 0;
    int in_string = 0;
    while (i < len) {
        if (t[i] < 0x20 && in_string)
            return syntax_fail(r, text, i,
                               "a raw control character (byte 0x%02X) in a "
                               "string, which JSON requires escaped (\\u%04X)",
                               t[i], t[i]);
        if (t[i] >= 0x80) {
            size_t n = utf8_length(t + i, len - i);
            if (!n)
                return syntax_fail(r, text, i,
                                   "byte 0x%02X is not valid UTF-8 (JSON text is "
                                   "UTF-8)",
                                   t[i]);
            i += n;
            continue;
        }
        if (t[i] == '\\' && in_string) {
            if (len - i >= 6 && memcmp(text + i, "\\u0000", 6) == 0)
                return syntax_fail(r, text, i,
                                   "a string holds \\u0000 (a NUL character), "
                                   "which tensegrity's problem and result files cannot "
                                   "carry");
            i += 2;
            continue;
        }
        if (t[i] == '"')
            in_string = !in_string;
        i++;
    }
    return 1;
}

/* Explains the failure cJSON reported at text + pos (text has len bytes and
   a NUL after them).  cJSON stops where its parse failed, except that a key
   that does not start with '"' is reported one byte late; the lexical state
   at the position tells the common cases apart. */
static int syntax_error(tsg_jin_reader *r, const char *text, size_t len, size_t pos)
{
    static const char *const literals[] = { "true", "false", "null" };
    lex_state *s = malloc(sizeof *s);
    char what[TSG_JIN_VALUE_TEXT], close;
    size_t i;
    if (!s)
        return tsg_jin_nomem(r);
    if (pos > len)
        pos = len;
    if (pos > 0 && !blank((unsigned char)text[pos - 1]) && text[pos - 1] != '"') {
        lex(text, pos - 1, s);
        if (!s->in_string && inner_is_object(s) && (s->prev == '{' || s->prev == ',')) {
            char c = text[pos - 1];
            if (c == '}' && s->prev == ',') {
                syntax_fail(r, text, pos - 1, "trailing comma before '}'");
            } else {
                describe_char(c, what, sizeof what);
                syntax_fail(r, text, pos - 1, "expected a key in double quotes, got %s", what);
            }
            goto done;
        }
    }
    lex(text, pos, s);
    if (s->in_string) {
        for (i = pos; i < len && text[i] != '"'; i++)
            if (text[i] == '\\')
                i++;
        if (i >= len)
            syntax_fail(r, text, s->string_start, "unterminated string");
        else
            syntax_fail(r, text, pos, "invalid escape sequence in string");
        goto done;
    }
    for (i = 0; i < sizeof literals / sizeof literals[0]; i++)
        if (len - pos < strlen(literals[i]) && len > pos &&
            memcmp(text + pos, literals[i], len - pos) == 0)
            pos = len;
    if (pos >= len) {
        syntax_fail(r, text, len, "unexpected end of input");
        goto done;
    }
    describe_char(text[pos], what, sizeof what);
    close = inner_is_object(s) ? '}' : ']';
    if ((text[pos] == '[' || text[pos] == '{') && s->depth >= CJSON_NESTING_LIMIT)
        syntax_fail(r, text, pos, "arrays and objects nested deeper than %d levels",
                    CJSON_NESTING_LIMIT);
    else if (s->depth == 0)
        syntax_fail(r, text, pos,
                    s->seen ? "unexpected %s after the end of the top-level value"
                            : "expected a JSON object, got %s",
                    what);
    else if (s->prev == ',' && (text[pos] == ']' || text[pos] == '}'))
        syntax_fail(r, text, pos, "trailing comma before '%c'", text[pos]);
    else if (s->prev == '"' && s->key)
        syntax_fail(r, text, pos, "expected ':' after the key, got %s", what);
    else if (s->prev == ':' || s->prev == '[' || s->prev == ',')
        syntax_fail(r, text, pos, "expected a value, got %s", what);
    else
        syntax_fail(r, text, pos, "expected ',' or '%c', got %s", close, what);
done:
    free(s);
    return 0;
}

/* cJSON_ParseWithLengthOpts(text, len + 1, end, 1) for text of len bytes
   and a NUL, which tells apart its two failures: *oom is 1 if an
   allocation failed (out of memory, not the text's fault), 0 after a
   syntax error (at *end) or on success. */
static cJSON *parse(const char *text, size_t len, const char **end, int *oom)
{
    cJSON *doc;
    *end = NULL;
    errno = 0;
    doc = cJSON_ParseWithLengthOpts(text, len + 1, end, 1);
    /* cJSON returns NULL both on a syntax error and when an allocation
       fails; malloc sets errno to ENOMEM when it fails (POSIX), and nothing
       else in the parse does */
    *oom = !doc && errno == ENOMEM;
    return doc;
}

int tsg_jin_parse(tsg_jin_reader *r, const char *text, size_t len, tsg_jin_value **root)
{
    const char *end = NULL, *nul;
    size_t i;
    int oom;
    *root = NULL;
    for (i = 0; i < len && text[i] != '\0' && strchr(" \t\r\n", text[i]); i++)
        ;
    if (i == len) {
        tsg_jin_place top = tsg_jin_top();
        return tsg_jin_fail(r, &top, "the file is empty (expected a JSON object)");
    }
    /* a raw NUL byte: cJSON skips it between tokens and ends a string at
       it, but JSON text cannot hold one ("newton\0xyz" is not "newton") */
    nul = memchr(text, '\0', len);
    if (nul)
        return syntax_fail(r, text, (size_t)(nul - text),
                           "a NUL byte (0x00), which JSON text "
                           "cannot hold");
    *root = parse(text, len, &end, &oom);
    if (!*root && oom)
        return tsg_jin_nomem(r);
    if (!*root)
        return syntax_error(r, text, len, end && end >= text ? (size_t)(end - text) : 0);
    if (!check_text(r, text, len)) {
        tsg_jin_free(*root);
        *root = NULL;
        return 0;
    }
    return 1;
}

void tsg_jin_free(tsg_jin_value *root)
{
    cJSON_Delete(root);
}
