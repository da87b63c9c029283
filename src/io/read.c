/* Problem files: reads the JSON problem format of docs/problem-format.md into
   a tsg_problem with cJSON.  This is the only file that knows that format. */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "tsg_energy.h"
#include "core/options_impl.h"
#include "io/stream.h"
#include "tsg_io.h"

/* Most bytes of a key or string of the file quoted in a message. */
#define READ_MAX_QUOTE 40
/* Room for one value described in a message ("got ..."): the quoted bytes,
   each possibly escaped as \u00XX, plus quotes and an ellipsis. */
#define READ_VALUE_TEXT (6 * READ_MAX_QUOTE + 16)
/* Name used in messages when the caller gives none. */
#define READ_DEFAULT_NAME "(input)"

static const double RAD_PER_DEG = 3.14159265358979323846264338327950288 / 180.0;

/* ------------------------------------------------------------------------ */
/* Messages                                                                  */

/* The state of one read: where messages go, and the first failure. */
typedef struct {
    const char *name;  /* file name for messages */
    tsg_error *err;
    tsg_status status; /* TSG_OK until the first failure */
    size_t max_count;  /* tsg_read_limits.max_count */
} reader;

/* A place in the document, as a chain up to the top level (which has
   up == NULL): a member `key` of its parent, or (key == NULL) element
   `index` of its parent array. */
typedef struct path {
    const struct path *up;
    const char *key;
    size_t index;
} path;

static path at_key(const path *up, const char *key)
{
    path p;
    p.up = up, p.key = key, p.index = 0;
    return p;
}

static path at_index(const path *up, size_t index)
{
    path p;
    p.up = up, p.key = NULL, p.index = index;
    return p;
}

/* Writes p as "loads[2].strut" into buf (len > 0); returns its length. */
static size_t path_write(const path *p, char *buf, size_t len)
{
    size_t n;
    int k;
    if (!p->up)
        return 0;
    n = path_write(p->up, buf, len);
    if (p->key)
        k = snprintf(buf + n, len - n, "%s%s", n ? "." : "", p->key);
    else
        k = snprintf(buf + n, len - n, "[%zu]", p->index);
    if (k > 0)
        n += (size_t)k;
    return n < len ? n : len - 1;
}

/* Writes the one-line message of err (truncated if need be). */
/* Records "FILE: PLACE: PROBLEM" unless a failure is already recorded.
   Returns 0, so that readers can `return fail(...)`. */
static int fail(reader *r, const path *at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int fail(reader *r, const path *at, const char *fmt, ...)
{
    char place[sizeof r->err->message], problem[sizeof r->err->message];
    va_list ap;
    if (r->status != TSG_OK)
        return 0;
    place[0] = '\0';
    if (path_write(at, place, sizeof place) == 0)
        snprintf(place, sizeof place, "(top level)");
    va_start(ap, fmt);
    vsnprintf(problem, sizeof problem, fmt, ap);
    va_end(ap);
    tsg_error_set(r->err, "%s: %s: %s", r->name, place, problem);
    r->status = TSG_EPARSE;
    return 0;
}

static int out_of_memory(reader *r)
{
    if (r->status != TSG_OK)
        return 0;
    tsg_error_set(r->err, "%s: out of memory", r->name);
    r->status = TSG_ENOMEM;
    return 0;
}

/* Maps the status of a library call made while building the problem. */
static int library(reader *r, const path *at, tsg_status st)
{
    if (st == TSG_OK)
        return 1;
    if (st == TSG_ENOMEM)
        return out_of_memory(r);
    return fail(r, at, "rejected by the model (%s)", tsg_strerror(st));
}

/* Shortest of %.15g and %.17g that reads back as x. */
static void format_number(double x, char *buf, size_t len)
{
    if (!isfinite(x)) {
        snprintf(buf, len, "a number too large for a double");
        return;
    }
    snprintf(buf, len, "%.15g", x);
    if (strtod(buf, NULL) != x)
        snprintf(buf, len, "%.17g", x);
}

/* s in double quotes, at most READ_MAX_QUOTE bytes of it (then "..."), with
   quotes, backslashes and control characters escaped so the message stays
   on one line.  buf has room for READ_VALUE_TEXT bytes. */
static void quote(const char *s, char *buf, size_t len)
{
    size_t n = 0, i;
    buf[n++] = '"';
    for (i = 0; s[i] && n + sizeof "\\u0000\"...\"" < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (i == READ_MAX_QUOTE) {
            if ((c & 0xC0) == 0x80) { /* do not cut a UTF-8 character */
                while (n > 1 && ((unsigned char)buf[n - 1] & 0xC0) == 0x80)
                    n--;
                if (n > 1)
                    n--;
            }
            memcpy(buf + n, "...", 3);
            n += 3;
            break;
        }
        if (c == '"' || c == '\\') {
            buf[n++] = '\\';
            buf[n++] = (char)c;
        } else if (c < 0x20 || c == 0x7F) {
            n += (size_t)snprintf(buf + n, len - n, "\\u%04x", c);
        } else {
            buf[n++] = (char)c;
        }
    }
    buf[n++] = '"';
    buf[n] = '\0';
}

static const char *type_name(const cJSON *v)
{
    if (cJSON_IsNull(v))
        return "null";
    if (cJSON_IsBool(v))
        return "a boolean";
    if (cJSON_IsNumber(v))
        return "a number";
    if (cJSON_IsString(v))
        return "a string";
    if (cJSON_IsArray(v))
        return "an array";
    if (cJSON_IsObject(v))
        return "an object";
    return "an unknown value";
}

/* What a value is, for the "got ..." part of a message. */
static void describe(const cJSON *v, char *buf, size_t len)
{
    if (cJSON_IsNumber(v))
        format_number(v->valuedouble, buf, len);
    else if (cJSON_IsString(v))
        quote(v->valuestring, buf, len);
    else if (cJSON_IsTrue(v))
        snprintf(buf, len, "true");
    else if (cJSON_IsFalse(v))
        snprintf(buf, len, "false");
    else
        snprintf(buf, len, "%s", type_name(v));
}

static int fail_expected(reader *r, const path *at, const char *expected, const cJSON *v)
{
    char got[READ_VALUE_TEXT];
    describe(v, got, sizeof got);
    return fail(r, at, "expected %s, got %s", expected, got);
}

static const char *plural(size_t n)
{
    return n == 1 ? "" : "s";
}

/* ------------------------------------------------------------------------ */
/* Syntax errors                                                             */

/* cJSON skips every byte <= ' ' between tokens. */
static int blank(unsigned char c)
{
    return c <= ' ';
}

/* What a lexical scan of the text up to some position found. */
typedef struct {
    int in_string;          /* the position is inside a string literal */
    size_t string_start;    /* where that string opened */
    int key;                /* that string (or the last one) is a key */
    size_t depth;           /* arrays and objects open at the position */
    char open[CJSON_NESTING_LIMIT]; /* '[' or '{' of each, innermost last */
    int seen;               /* a token precedes the position */
    char prev;              /* the last character of that token */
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

static int syntax_fail(reader *r, const char *text, size_t pos, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int syntax_fail(reader *r, const char *text, size_t pos, const char *fmt, ...)
{
    char problem[sizeof r->err->message];
    size_t line, column;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(problem, sizeof problem, fmt, ap);
    va_end(ap);
    line_column(text, pos, &line, &column);
    tsg_error_set(r->err, "%s:%zu:%zu: invalid JSON: %s", r->name, line, column, problem);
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
static int check_text(reader *r, const char *text, size_t len)
{
    const unsigned char *t = (const unsigned char *)text;
    size_t i = 0;
    int in_string = 0;
    while (i < len) {
        if (t[i] < 0x20 && in_string)
            return syntax_fail(r, text, i, "a raw control character (byte 0x%02X) in a "
                               "string, which JSON requires escaped (\\u%04X)", t[i], t[i]);
        if (t[i] >= 0x80) {
            size_t n = utf8_length(t + i, len - i);
            if (!n)
                return syntax_fail(r, text, i, "byte 0x%02X is not valid UTF-8 (JSON text is "
                                   "UTF-8)", t[i]);
            i += n;
            continue;
        }
        if (t[i] == '\\' && in_string) {
            if (len - i >= 6 && memcmp(text + i, "\\u0000", 6) == 0)
                return syntax_fail(r, text, i, "a string holds \\u0000 (a NUL character), "
                                   "which problem files cannot carry");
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
static int syntax_error(reader *r, const char *text, size_t len, size_t pos)
{
    static const char *const literals[] = { "true", "false", "null" };
    lex_state *s = malloc(sizeof *s);
    char what[READ_VALUE_TEXT], close;
    size_t i;
    if (!s)
        return out_of_memory(r);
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
        syntax_fail(r, text, pos, s->seen ? "unexpected %s after the end of the top-level value"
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

/* ------------------------------------------------------------------------ */
/* Values                                                                    */

/* Key tables are arrays whose elements start with the key (const char *). */
#define KEYS(table) (const void *)(table), sizeof(table) / sizeof((table)[0]), sizeof((table)[0])

static const char *key_at(const void *table, size_t stride, size_t i)
{
    return *(const char *const *)(const void *)((const char *)table + i * stride);
}

/* Index of key in the table, or n if it is not there. */
static size_t key_find(const char *key, const void *table, size_t n, size_t stride)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (strcmp(key, key_at(table, stride, i)) == 0)
            break;
    return i;
}

/* Every member of obj must be a key of the table, and appear once. */
static int check_keys(reader *r, const cJSON *obj, const path *at, const void *table,
                      size_t n, size_t stride)
{
    const cJSON *m, *e;
    for (m = obj->child; m; m = m->next) {
        char got[READ_VALUE_TEXT], known[sizeof r->err->message];
        size_t i, used = 0;
        quote(m->string ? m->string : "", got, sizeof got);
        if (key_find(m->string ? m->string : "", table, n, stride) == n) {
            known[0] = '\0';
            for (i = 0; i < n && used < sizeof known; i++) {
                int k = snprintf(known + used, sizeof known - used, "%s%s", i ? ", " : "",
                                 key_at(table, stride, i));
                if (k > 0)
                    used += (size_t)k;
            }
            return fail(r, at, "unknown key %s (known keys: %s)", got, known);
        }
        for (e = obj->child; e != m; e = e->next)
            if (strcmp(e->string, m->string) == 0)
                return fail(r, at, "key %s appears twice", got);
    }
    return 1;
}

static const cJSON *member(const cJSON *obj, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(obj, key);
}

/* The member key of obj, which must be there. */
static const cJSON *require(reader *r, const cJSON *obj, const path *at, const char *key)
{
    const cJSON *v = member(obj, key);
    if (!v)
        fail(r, at, "missing \"%s\"", key);
    return v;
}

static int expect_object(reader *r, const cJSON *v, const path *at)
{
    return cJSON_IsObject(v) ? 1 : fail_expected(r, at, "an object", v);
}

static size_t array_length(const cJSON *v)
{
    const cJSON *e;
    size_t n = 0;
    for (e = v->child; e; e = e->next)
        n++;
    return n;
}

/* Ranges of real numbers. */
typedef enum { REAL_ANY, REAL_POSITIVE, REAL_NONNEGATIVE, REAL_UNIT } real_range;

static int read_real(reader *r, const cJSON *v, const path *at, real_range range, double *x)
{
    static const char *const expected[] = { "a number", "a number > 0", "a number >= 0",
                                            "a number > 0 and < 1" };
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
        double d = v->valuedouble;
        int ok = range == REAL_ANY || (range == REAL_POSITIVE && d > 0) ||
                 (range == REAL_NONNEGATIVE && d >= 0) || (range == REAL_UNIT && d > 0 && d < 1);
        if (ok) {
            *x = d;
            return 1;
        }
    }
    return fail_expected(r, at, expected[range], v);
}

/* An integral number from min to max; why (may be "") explains min. */
static int read_integer(reader *r, const cJSON *v, const path *at, long min, long max,
                        const char *why, long *out)
{
    char got[READ_VALUE_TEXT];
    double d = cJSON_IsNumber(v) ? v->valuedouble : 0;
    describe(v, got, sizeof got);
    if (!cJSON_IsNumber(v) || !isfinite(d) || floor(d) != d || d < (double)min)
        return fail(r, at, "expected an integer >= %ld%s, got %s", min, why, got);
    if (d > (double)max)
        return fail(r, at, "expected an integer <= %ld (the largest accepted), got %s", max, got);
    *out = (long)d;
    return 1;
}

/* A count the file asks for (a prism's struts, load steps): an integer from
   min to the reader's limit on counts. */
static int read_count(reader *r, const cJSON *v, const path *at, long min, const char *why,
                      long *out)
{
    const long max = r->max_count > (size_t)LONG_MAX ? LONG_MAX : (long)r->max_count;
    char got[READ_VALUE_TEXT];
    double d = cJSON_IsNumber(v) ? v->valuedouble : 0;
    if (cJSON_IsNumber(v) && isfinite(d) && d > (double)max && floor(d) == d) {
        describe(v, got, sizeof got);
        return fail(r, at, "expected an integer <= %ld (the reader's limit on counts: "
                           "tsg_read_limits.max_count; tensegrity --max-count N raises it), "
                           "got %s", max, got);
    }
    return read_integer(r, v, at, min, max, why, out);
}

/* An array of at most the reader's limit on counts of entries. */
static int within_count(reader *r, const cJSON *v, const path *at, const char *what)
{
    size_t n = array_length(v);
    if (n <= r->max_count)
        return 1;
    return fail(r, at, "%zu %s, more than %zu (the reader's limit on counts: "
                       "tsg_read_limits.max_count; tensegrity --max-count N raises it)",
                n, what, r->max_count);
}

static int read_string(reader *r, const cJSON *v, const path *at, const char **s)
{
    if (!cJSON_IsString(v))
        return fail_expected(r, at, "a string", v);
    *s = v->valuestring;
    return 1;
}

/* An array of exactly n numbers; form names them, as in "[x, y, z]". */
static int read_vector(reader *r, const cJSON *v, const path *at, size_t n, const char *form,
                       double *out)
{
    const cJSON *e;
    size_t i = 0;
    if (!cJSON_IsArray(v) || array_length(v) != n) {
        char expected[READ_VALUE_TEXT];
        snprintf(expected, sizeof expected, "%zu numbers %s", n, form);
        if (!cJSON_IsArray(v))
            return fail_expected(r, at, expected, v);
        return fail(r, at, "expected %s, got an array of %zu", expected, array_length(v));
    }
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        if (!read_real(r, e, &p, REAL_ANY, &out[i]))
            return 0;
    }
    return 1;
}

/* An array of one row of cols numbers per strut, into a new array *out. */
static int read_rows(reader *r, const cJSON *v, const path *at, size_t rows, size_t cols,
                     const char *form, double **out)
{
    const cJSON *e;
    size_t i = 0;
    *out = NULL;
    if (!cJSON_IsArray(v) || array_length(v) != rows) {
        char expected[READ_VALUE_TEXT];
        snprintf(expected, sizeof expected, "%zu row%s %s (one per strut)", rows, plural(rows),
                 form);
        if (!cJSON_IsArray(v))
            return fail_expected(r, at, expected, v);
        return fail(r, at, "expected %s, got an array of %zu", expected, array_length(v));
    }
    *out = malloc(rows * cols * sizeof **out);
    if (!*out)
        return out_of_memory(r);
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        if (!read_vector(r, e, &p, cols, form, *out + i * cols)) {
            free(*out);
            *out = NULL;
            return 0;
        }
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* The structure                                                             */

static const char *const prism_keys[] = { "n", "strut_length", "top", "bottom", "lateral" };
static const char *const family_keys[] = { "k", "free_length" };
static const char *const strut_keys[] = { "length" };
static const char *const tie_keys[] = { "name", "ends", "k", "free_length", "kind" };

/* A tie model: "spring" (the thesis' linear spring) or "cable" (tension only). */
static int read_tie_kind(reader *r, const cJSON *v, const path *at, tsg_tie_kind *kind)
{
    if (cJSON_IsString(v) && strcmp(v->valuestring, "spring") == 0)
        *kind = TSG_TIE_SPRING;
    else if (cJSON_IsString(v) && strcmp(v->valuestring, "cable") == 0)
        *kind = TSG_TIE_CABLE;
    else
        return fail_expected(r, at, "\"spring\" or \"cable\"", v);
    return 1;
}

/* Stiffness and free length of one tie family of a prism. */
static int read_family(reader *r, const cJSON *prism, const path *at, const char *key,
                       double *k, double *w)
{
    path p = at_key(at, key), pk = at_key(&p, "k"), pw = at_key(&p, "free_length");
    const cJSON *v = require(r, prism, at, key), *vk, *vw;
    if (!v || !expect_object(r, v, &p) || !check_keys(r, v, &p, KEYS(family_keys)))
        return 0;
    vk = require(r, v, &p, "k");
    vw = vk ? require(r, v, &p, "free_length") : NULL;
    return vw && read_real(r, vk, &pk, REAL_POSITIVE, k) &&
           read_real(r, vw, &pw, REAL_NONNEGATIVE, w);
}

static int read_prism(reader *r, const cJSON *v, const path *at, tsg_model **model)
{
    path pn = at_key(at, "n"), pl = at_key(at, "strut_length");
    const cJSON *vn, *vl;
    tsg_prism prism;
    long n = 0;
    memset(&prism, 0, sizeof prism);
    if (!expect_object(r, v, at) || !check_keys(r, v, at, KEYS(prism_keys)))
        return 0;
    if (!(vn = require(r, v, at, "n")) ||
        !read_count(r, vn, &pn, 3, " (an anti-prism has at least 3 struts)", &n))
        return 0;
    prism.n = (size_t)n;
    if (!(vl = require(r, v, at, "strut_length")) ||
        !read_real(r, vl, &pl, REAL_POSITIVE, &prism.strut_length))
        return 0;
    if (!read_family(r, v, at, "top", &prism.k_top, &prism.free_top) ||
        !read_family(r, v, at, "bottom", &prism.k_bottom, &prism.free_bottom) ||
        !read_family(r, v, at, "lateral", &prism.k_lateral, &prism.free_lateral))
        return 0;
    return library(r, at, tsg_model_from_prism(&prism, model));
}

static int read_struts(reader *r, const cJSON *v, const path *at, tsg_model **model)
{
    const cJSON *e;
    size_t n, j = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of struts", v);
    n = array_length(v);
    if (n == 0)
        return fail(r, at, "expected at least one strut, got an empty list");
    if (!within_count(r, v, at, "struts"))
        return 0;
    *model = tsg_model_alloc(n);
    if (!*model)
        return out_of_memory(r);
    for (e = v->child; e; e = e->next, j++) {
        path p = at_index(at, j), pl = at_key(&p, "length");
        const cJSON *vl;
        double length = 0;
        if (!expect_object(r, e, &p) || !check_keys(r, e, &p, KEYS(strut_keys)) ||
            !(vl = require(r, e, &p, "length")) ||
            !read_real(r, vl, &pl, REAL_POSITIVE, &length) ||
            !library(r, &pl, tsg_model_set_length(*model, j, length)))
            return 0;
    }
    return 1;
}

static int fail_no_strut(reader *r, const path *at, const char *which, size_t nstruts)
{
    if (strcmp(which, "0") == 0)
        return fail(r, at, "strut 0 does not exist (struts are numbered from 1)");
    return fail(r, at, "strut %s does not exist (the structure has %zu strut%s)", which,
                nstruts, plural(nstruts));
}

/* A strut end in the thesis' notation: "A<j>" is the top of strut j, "E<j>"
   its base (j from 1, no leading zeros). */
static int read_end(reader *r, const cJSON *v, const path *at, size_t nstruts, size_t *strut,
                    tsg_end *end)
{
    static const char expected[] =
        "a strut end such as \"A1\" (top of strut 1) or \"E3\" (base of strut 3)";
    const char *s = cJSON_IsString(v) ? v->valuestring : NULL, *d;
    size_t j = 0;
    if (!s || (s[0] != 'A' && s[0] != 'E') || s[1] < '0' || s[1] > '9' ||
        (s[1] == '0' && s[2] != '\0') || strlen(s) > READ_MAX_QUOTE)
        return fail_expected(r, at, expected, v);
    for (d = s + 1; *d; d++) {
        if (*d < '0' || *d > '9')
            return fail_expected(r, at, expected, v);
        if (j <= nstruts) /* saturates above nstruts: no overflow */
            j = 10 * j + (size_t)(*d - '0');
    }
    if (j < 1 || j > nstruts)
        return fail_no_strut(r, at, s + 1, nstruts);
    *strut = j - 1;
    *end = s[0] == 'A' ? TSG_TOP : TSG_BASE;
    return 1;
}

/* A tie name is printed in reports and CSV files: 1 to 15 printable ASCII
   characters other than space, comma, double quote and backslash. */
static int name_char(unsigned char c)
{
    return c > ' ' && c < 0x7F && c != ',' && c != '"' && c != '\\';
}

static int read_tie_name(reader *r, const cJSON *v, const path *at, char name[16])
{
    const char *s = NULL;
    size_t i, len;
    if (!read_string(r, v, at, &s))
        return 0;
    len = strlen(s);
    if (len == 0 || len >= 16)
        return fail_expected(r, at, "a name of 1 to 15 characters", v);
    for (i = 0; i < len; i++)
        if (!name_char((unsigned char)s[i]))
            return fail_expected(r, at,
                                 "a name of printable ASCII characters other than space, "
                                 "comma, double quote and backslash",
                                 v);
    memcpy(name, s, len + 1);
    return 1;
}

/* One entry of the tie-name check: model tie `tie`, from the file's ties
   array at index `item` (or from the prism if item == SIZE_MAX). */
typedef struct {
    const char *name;
    size_t tie, item;
    int named; /* the name was given in the file */
} tie_name;

static int tie_name_cmp(const void *a, const void *b)
{
    const tie_name *x = a, *y = b;
    int c = strcmp(x->name, y->name);
    return c ? c : (x->tie > y->tie) - (x->tie < y->tie);
}

/* Tie names must be distinct.  Of the ties whose name an earlier tie has,
   the first in the model is reported. */
static int check_tie_names(reader *r, const tsg_model *m, size_t first_item,
                           const unsigned char *named, const path *ties)
{
    size_t n = tsg_model_nties(m), i, dup = n, orig = 0;
    tie_name *t;
    char by[READ_VALUE_TEXT];
    if (n < 2)
        return 1;
    t = malloc(n * sizeof *t);
    if (!t)
        return out_of_memory(r);
    for (i = 0; i < n; i++) {
        t[i].name = tsg_model_tie(m, i)->name;
        t[i].tie = i;
        t[i].item = i < first_item ? (size_t)-1 : i - first_item;
        t[i].named = i >= first_item && named[i - first_item];
    }
    /* sorted by name, then by position: the second of a run of equal names
       is the first tie that repeats the name of the run's first */
    qsort(t, n, sizeof *t, tie_name_cmp);
    for (i = 1; i < n; i++)
        if (strcmp(t[i].name, t[i - 1].name) == 0 &&
            (i < 2 || strcmp(t[i].name, t[i - 2].name) != 0) && (dup == n || t[i].tie < t[dup].tie))
            dup = i, orig = i - 1;
    if (dup < n) {
        path p = at_index(ties, t[dup].item), pn = at_key(&p, "name");
        if (t[orig].item == (size_t)-1)
            snprintf(by, sizeof by, "a tie of the prism");
        else
            snprintf(by, sizeof by, "ties[%zu]", t[orig].item);
        if (t[dup].named)
            fail(r, &pn, "the name \"%s\" is already used by %s", t[dup].name, by);
        else
            fail(r, &p, "the default name \"%s\" is already used by %s; give this tie a "
                        "\"name\"",
                 t[dup].name, by);
    }
    free(t);
    return dup == n;
}

static int read_ties(reader *r, const cJSON *v, const path *at, tsg_model *m,
                     tsg_tie_kind default_kind)
{
    size_t nstruts = tsg_model_nstruts(m), first = tsg_model_nties(m), i = 0;
    const cJSON *e;
    unsigned char *named;
    int ok = 1;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of ties", v);
    if (!within_count(r, v, at, "ties"))
        return 0;
    named = calloc(array_length(v) + 1, 1);
    if (!named)
        return out_of_memory(r);
    for (e = v->child; e && ok; e = e->next, i++) {
        path p = at_index(at, i), pe = at_key(&p, "ends"), pk = at_key(&p, "k"),
             pw = at_key(&p, "free_length"), pn = at_key(&p, "name"), p0, p1;
        const cJSON *ends = NULL, *vk = NULL, *vw = NULL, *vn;
        tsg_tie tie;
        memset(&tie, 0, sizeof tie);
        ok = expect_object(r, e, &p) && check_keys(r, e, &p, KEYS(tie_keys)) &&
             (ends = require(r, e, &p, "ends")) && (vk = require(r, e, &p, "k")) &&
             (vw = require(r, e, &p, "free_length"));
        if (!ok)
            break;
        if ((vn = member(e, "name")) != NULL) {
            ok = read_tie_name(r, vn, &pn, tie.name);
            named[i] = 1;
        } else {
            snprintf(tie.name, sizeof tie.name, "tie%zu", i + 1);
        }
        if (ok && (!cJSON_IsArray(ends) || array_length(ends) != 2)) {
            if (cJSON_IsArray(ends))
                ok = fail(r, &pe, "expected 2 strut ends such as [\"A1\", \"E2\"], got an "
                                  "array of %zu",
                          array_length(ends));
            else
                ok = fail_expected(r, &pe, "2 strut ends such as [\"A1\", \"E2\"]", ends);
        }
        p0 = at_index(&pe, 0), p1 = at_index(&pe, 1);
        ok = ok && read_end(r, ends->child, &p0, nstruts, &tie.strut1, &tie.end1) &&
             read_end(r, ends->child->next, &p1, nstruts, &tie.strut2, &tie.end2);
        if (ok && tie.strut1 == tie.strut2 && tie.end1 == tie.end2)
            ok = fail(r, &pe, "a tie cannot join a point (%c%zu) to itself",
                      tie.end1 == TSG_TOP ? 'A' : 'E', tie.strut1 + 1);
        tie.kind = default_kind;
        if (ok && member(e, "kind")) {
            path pkd = at_key(&p, "kind");
            ok = read_tie_kind(r, member(e, "kind"), &pkd, &tie.kind);
        }
        ok = ok && read_real(r, vk, &pk, REAL_POSITIVE, &tie.k) &&
             read_real(r, vw, &pw, REAL_NONNEGATIVE, &tie.free_length) &&
             library(r, &p, tsg_model_add_tie(m, &tie));
    }
    ok = ok && check_tie_names(r, m, first, named, at);
    free(named);
    return ok;
}

/* ------------------------------------------------------------------------ */
/* Loads and fixed coordinates                                               */

static const char *const load_keys[] = { "strut", "force", "at", "moment_eps", "moment_beta",
                                         "turning_force" };
static const char *const turning_keys[] = { "magnitude", "offset_deg", "reference", "follow" };
static const char *const fixed_keys[] = { "strut", "coords" };

static const struct {
    const char *key;
    unsigned mask;
} coord_names[] = {
    { "a", TSG_FIX_A }, { "b", TSG_FIX_B }, { "eps", TSG_FIX_EPS }, { "beta", TSG_FIX_BETA }
};

/* A strut number (from 1) or "all": the 0-based struts [*first, *last). */
static int read_struts_selected(reader *r, const cJSON *v, const path *at, size_t nstruts,
                                size_t *first, size_t *last)
{
    if (cJSON_IsString(v) && strcmp(v->valuestring, "all") == 0) {
        *first = 0, *last = nstruts;
        return 1;
    }
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble) && floor(v->valuedouble) == v->valuedouble) {
        double d = v->valuedouble;
        if (d < 1 || d > (double)nstruts) {
            char which[READ_VALUE_TEXT];
            format_number(d, which, sizeof which);
            return fail_no_strut(r, at, which, nstruts);
        }
        *first = (size_t)d - 1, *last = (size_t)d;
        return 1;
    }
    {
        char expected[READ_VALUE_TEXT];
        snprintf(expected, sizeof expected, "a strut number (1 to %zu) or \"all\"", nstruts);
        return fail_expected(r, at, expected, v);
    }
}

/* One of two words: *first = 1 for `one`, 0 for `other`; anything else is
   an error naming both. */
static int read_either(reader *r, const cJSON *v, const path *at, const char *one,
                       const char *other, int *first)
{
    char expected[READ_VALUE_TEXT];
    if (cJSON_IsString(v) && strcmp(v->valuestring, one) == 0)
        return *first = 1, 1;
    if (cJSON_IsString(v) && strcmp(v->valuestring, other) == 0)
        return *first = 0, 1;
    snprintf(expected, sizeof expected, "\"%s\" or \"%s\"", one, other);
    return fail_expected(r, at, expected, v);
}

static int read_turning(reader *r, const cJSON *v, const path *at, tsg_load *load)
{
    path pm = at_key(at, "magnitude"), po = at_key(at, "offset_deg"),
         pr = at_key(at, "reference"), pf = at_key(at, "follow");
    const cJSON *vm, *vo, *vr, *vf;
    double degrees = 0;
    if (!expect_object(r, v, at) || !check_keys(r, v, at, KEYS(turning_keys)) ||
        !(vm = require(r, v, at, "magnitude")) || !(vo = require(r, v, at, "offset_deg")) ||
        !read_real(r, vm, &pm, REAL_ANY, &load->magnitude) ||
        !read_real(r, vo, &po, REAL_ANY, &degrees))
        return 0;
    load->kind = TSG_LOAD_TURNING;
    load->offset = degrees * RAD_PER_DEG;
    load->reference = TSG_TOP;
    load->follow = TSG_FOLLOW_STEPS;
    if ((vr = member(v, "reference")) != NULL) {
        int top;
        if (!read_either(r, vr, &pr, "top", "base", &top))
            return 0;
        load->reference = top ? TSG_TOP : TSG_BASE;
    }
    if ((vf = member(v, "follow")) != NULL) {
        int steps;
        if (!read_either(r, vf, &pf, "steps", "continuous", &steps))
            return 0;
        load->follow = steps ? TSG_FOLLOW_STEPS : TSG_FOLLOW_CONTINUOUS;
    }
    return 1;
}

static int read_load(reader *r, const cJSON *v, const path *at, tsg_model *m)
{
    path ps = at_key(at, "strut"), pf = at_key(at, "force"), pa = at_key(at, "at"),
         pt = at_key(at, "turning_force"), pme = at_key(at, "moment_eps"),
         pmb = at_key(at, "moment_beta");
    const cJSON *vs, *vf, *va, *vt, *vme, *vmb;
    size_t first, last, j;
    double at_value = 0;
    tsg_load load;
    memset(&load, 0, sizeof load);
    load.kind = TSG_LOAD_DEAD;
    load.reference = TSG_TOP;
    if (!expect_object(r, v, at) || !check_keys(r, v, at, KEYS(load_keys)) ||
        !(vs = require(r, v, at, "strut")) ||
        !read_struts_selected(r, vs, &ps, tsg_model_nstruts(m), &first, &last))
        return 0;
    vf = member(v, "force"), va = member(v, "at"), vt = member(v, "turning_force");
    vme = member(v, "moment_eps"), vmb = member(v, "moment_beta");
    if (!vf && !vt && !vme && !vmb)
        return fail(r, at, "empty load: give \"force\", \"turning_force\", \"moment_eps\" "
                           "or \"moment_beta\"");
    if (vf && vt)
        return fail(r, at, "\"force\" and \"turning_force\" cannot both be given");
    if ((vf && !read_vector(r, vf, &pf, 3, "[Fx, Fy, Fz]", load.force)) ||
        (vt && !read_turning(r, vt, &pt, &load)) ||
        (va && !read_real(r, va, &pa, REAL_NONNEGATIVE, &at_value)) ||
        (vme && !read_real(r, vme, &pme, REAL_ANY, &load.moment_eps)) ||
        (vmb && !read_real(r, vmb, &pmb, REAL_ANY, &load.moment_beta)))
        return 0;
    for (j = first; j < last; j++) {
        double length = tsg_model_length(m, j);
        load.strut = j;
        load.at = va ? at_value : length;
        if (load.at > length) {
            char got[READ_VALUE_TEXT], max[READ_VALUE_TEXT];
            format_number(load.at, got, sizeof got);
            format_number(length, max, sizeof max);
            return fail(r, &pa, "expected a distance from the base from 0 to %s (the length "
                                "of strut %zu), got %s",
                        max, j + 1, got);
        }
        if (!library(r, at, tsg_model_add_load(m, &load)))
            return 0;
    }
    return 1;
}

static int read_loads(reader *r, const cJSON *v, const path *at, tsg_model *m)
{
    const cJSON *e;
    size_t i = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of loads", v);
    if (!within_count(r, v, at, "loads"))
        return 0;
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        if (!read_load(r, e, &p, m))
            return 0;
    }
    return 1;
}

static int read_coords(reader *r, const cJSON *v, const path *at, unsigned *mask)
{
    static const char expected[] = "a coordinate name (\"a\", \"b\", \"eps\" or \"beta\")";
    const cJSON *e;
    size_t i = 0, c;
    *mask = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of coordinate names (\"a\", \"b\", \"eps\", \"beta\")",
                             v);
    if (!v->child)
        return fail(r, at, "expected at least one of \"a\", \"b\", \"eps\", \"beta\", got an "
                           "empty list");
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        char got[READ_VALUE_TEXT];
        if (!cJSON_IsString(e))
            return fail_expected(r, &p, expected, e);
        c = key_find(e->valuestring, KEYS(coord_names));
        quote(e->valuestring, got, sizeof got);
        if (c == sizeof coord_names / sizeof coord_names[0])
            return fail(r, &p, "unknown coordinate %s (expected \"a\", \"b\", \"eps\" or "
                               "\"beta\")",
                        got);
        if (*mask & coord_names[c].mask)
            return fail(r, &p, "coordinate %s is listed twice", got);
        *mask |= coord_names[c].mask;
    }
    return 1;
}

static int read_fixed(reader *r, const cJSON *v, const path *at, tsg_model *m)
{
    const cJSON *e;
    size_t i = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of fixed coordinates", v);
    if (!within_count(r, v, at, "entries"))
        return 0;
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i), ps = at_key(&p, "strut"), pc = at_key(&p, "coords");
        const cJSON *vs, *vc;
        size_t first, last, j;
        unsigned mask;
        if (!expect_object(r, e, &p) || !check_keys(r, e, &p, KEYS(fixed_keys)) ||
            !(vs = require(r, e, &p, "strut")) || !(vc = require(r, e, &p, "coords")) ||
            !read_struts_selected(r, vs, &ps, tsg_model_nstruts(m), &first, &last) ||
            !read_coords(r, vc, &pc, &mask))
            return 0;
        for (j = first; j < last; j++)
            if (!library(r, &p, tsg_model_fix(m, j, mask)))
                return 0;
    }
    return 1;
}

static const char *const slot_keys[] = { "strut", "a", "b" };

/* One side pair [min, max] of a slot; null leaves a side open. */
static int read_range(reader *r, const cJSON *v, const path *at, double *lo, double *hi)
{
    const cJSON *e;
    double x[2];
    size_t i = 0;
    if (!cJSON_IsArray(v) || array_length(v) != 2)
        return fail_expected(r, at, "[min, max] (null for an open side)", v);
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        if (cJSON_IsNull(e))
            x[i] = i ? HUGE_VAL : -HUGE_VAL;
        else if (!read_real(r, e, &p, REAL_ANY, &x[i]))
            return 0;
    }
    if (x[0] > x[1])
        return fail(r, at, "the slot's min %.6g is above its max %.6g", x[0], x[1]);
    *lo = x[0], *hi = x[1];
    return 1;
}

static int read_slots(reader *r, const cJSON *v, const path *at, tsg_model *m)
{
    const cJSON *e;
    size_t i = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "an array of slots", v);
    if (!within_count(r, v, at, "slots"))
        return 0;
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i), ps = at_key(&p, "strut"), pa = at_key(&p, "a"),
             pb = at_key(&p, "b");
        const cJSON *vs, *va, *vb;
        double amin = -HUGE_VAL, amax = HUGE_VAL, bmin = -HUGE_VAL, bmax = HUGE_VAL;
        size_t first, last, j;
        if (!expect_object(r, e, &p) || !check_keys(r, e, &p, KEYS(slot_keys)) ||
            !(vs = require(r, e, &p, "strut")) ||
            !read_struts_selected(r, vs, &ps, tsg_model_nstruts(m), &first, &last))
            return 0;
        va = member(e, "a"), vb = member(e, "b");
        if (!va && !vb)
            return fail(r, &p, "a slot needs \"a\" or \"b\" (or both)");
        if ((va && !read_range(r, va, &pa, &amin, &amax)) ||
            (vb && !read_range(r, vb, &pb, &bmin, &bmax)))
            return 0;
        for (j = first; j < last; j++)
            if (!library(r, &p, tsg_model_set_slot(m, j, amin, amax, bmin, bmax)))
                return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* Solver options                                                            */

/* One key of "solver", read into its field of tsg_options as its row of
   the options table (src/core/options.c) says: type, range, names. */
static int read_option(reader *r, const tsg_option_spec *o, const cJSON *v, const path *at,
                       tsg_options *opts)
{
    char *field = (char *)opts + o->offset, got[READ_VALUE_TEXT], range[READ_VALUE_TEXT];
    switch (o->type) {
    case TSG_OPT_REAL:
        if (cJSON_IsNumber(v) && isfinite(v->valuedouble) &&
            tsg_option_in_range(o, v->valuedouble)) {
            *(double *)(void *)field = v->valuedouble;
            return 1;
        }
        tsg_option_range(o, range, sizeof range);
        return fail_expected(r, at, range, v);
    case TSG_OPT_INT: {
        long n = 0;
        if (!read_integer(r, v, at, (long)o->min, (long)o->max, "", &n))
            return 0;
        *(int *)(void *)field = (int)n;
        return 1;
    }
    case TSG_OPT_FLAG:
    case TSG_OPT_BIT:
        if (!cJSON_IsBool(v))
            return fail_expected(r, at, "true or false", v);
        if (o->type == TSG_OPT_FLAG)
            *(int *)(void *)field = cJSON_IsTrue(v) ? 1 : 0;
        else if (cJSON_IsTrue(v))
            *(unsigned *)(void *)field |= o->bit;
        else
            *(unsigned *)(void *)field &= ~o->bit;
        return 1;
    case TSG_OPT_METHOD:
        if (cJSON_IsString(v) &&
            tsg_method_from_name(v->valuestring, (tsg_method *)(void *)field) == TSG_OK)
            return 1;
        describe(v, got, sizeof got);
        if (cJSON_IsString(v))
            return fail(r, at, "unknown method %s (known methods: %s)", got, tsg_method_list());
        return fail(r, at, "expected a method name (known methods: %s), got %s",
                    tsg_method_list(), got);
    case TSG_OPT_PREDICTOR: {
        tsg_predictor p;
        for (p = TSG_PREDICT_SECANT; p <= TSG_PREDICT_QUADRATIC; p++)
            if (cJSON_IsString(v) && strcmp(v->valuestring, tsg_predictor_name(p)) == 0) {
                *(tsg_predictor *)(void *)field = p;
                return 1;
            }
        tsg_option_range(o, range, sizeof range);
        return fail_expected(r, at, range, v);
    }
    case TSG_OPT_OUTPUT: break; /* the top-level "output" (read_output) */
    }
    return fail(r, at, "not a key of \"solver\"");
}

static int read_solver(reader *r, const cJSON *v, const path *at, tsg_options *o)
{
    const char *keys[64];
    size_t nkeys = 0, i;
    const cJSON *e;
    for (i = 0; i < tsg_option_count && nkeys < sizeof keys / sizeof keys[0]; i++)
        if (tsg_option_table[i].in_solver)
            keys[nkeys++] = tsg_option_table[i].name;
    if (!expect_object(r, v, at) || !check_keys(r, v, at, keys, nkeys, sizeof keys[0]))
        return 0;
    for (e = v->child; e; e = e->next) {
        path p = at_key(at, e->string);
        for (i = 0; i < tsg_option_count; i++)
            if (tsg_option_table[i].in_solver && strcmp(e->string, tsg_option_table[i].name) == 0)
                break;
        if (!read_option(r, &tsg_option_table[i], e, &p, o))
            return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* Start                                                                     */

static const char *const start_keys[] = { "q", "tops", "bases" };

/* Explains tsg_problem_start_tops()'s TSG_EDOMAIN for strut j. */
static int fail_top(reader *r, const path *at, const tsg_problem *problem, size_t j,
                    const double *tops, const double *bases)
{
    const tsg_model *m = tsg_problem_model_const(problem);
    double tol = tsg_problem_options_const(problem)->start_length_tol;
    double L = tsg_model_length(m, j);
    double d[3] = { tops[3 * j] - (bases ? bases[2 * j] : 0),
                    tops[3 * j + 1] - (bases ? bases[2 * j + 1] : 0), tops[3 * j + 2] };
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    path p = at_index(at, j);
    return fail(r, &p, "the top is %.6g from its base, but strut %zu has length %.6g "
                       "(allowed difference %.3g: solver.start_length_tol %.3g times "
                       "the length)",
                len, j + 1, L, tol * L, tol);
}

static int read_start(reader *r, const cJSON *v, const path *at, const path *root,
                      tsg_problem *problem)
{
    size_t n = tsg_model_nstruts(tsg_problem_model_const(problem));
    path pq = at_key(at, "q"), pt = at_key(at, "tops"), pb = at_key(at, "bases");
    const cJSON *vq, *vt, *vb;
    double *q = NULL, *tops = NULL, *bases = NULL;
    tsg_status st;
    int ok;
    if (!v || (cJSON_IsString(v) && strcmp(v->valuestring, "unloaded") == 0)) {
        if (!tsg_model_prism(tsg_problem_model_const(problem)))
            return fail(r, v ? at : root, "start \"unloaded\" needs a prism; give \"start\" "
                                          "with \"q\" or \"tops\"");
        tsg_problem_start_unloaded(problem);
        return 1;
    }
    if (!cJSON_IsObject(v))
        return fail_expected(r, at, "\"unloaded\" or an object with \"q\" or \"tops\"", v);
    if (!check_keys(r, v, at, KEYS(start_keys)))
        return 0;
    vq = member(v, "q"), vt = member(v, "tops"), vb = member(v, "bases");
    if (vq && vt)
        return fail(r, at, "\"q\" and \"tops\" cannot both be given");
    if (vq && vb)
        return fail(r, at, "\"bases\" goes with \"tops\", not with \"q\"");
    if (!vq && !vt)
        return fail(r, at, "missing \"q\" or \"tops\"");
    if (vq) {
        ok = read_rows(r, vq, &pq, n, TSG_QPS, "[a, b, eps, beta]", &q) &&
             library(r, &pq, tsg_problem_start_q(problem, q));
        free(q);
        return ok;
    }
    ok = read_rows(r, vt, &pt, n, 3, "[x, y, z]", &tops) &&
         (!vb || read_rows(r, vb, &pb, n, 2, "[a, b]", &bases));
    if (ok) {
        size_t bad = 0;
        st = tsg_problem_start_tops(problem, tops, bases, &bad);
        if (st == TSG_EDOMAIN)
            ok = fail_top(r, &pt, problem, bad, tops, bases);
        else
            ok = library(r, &pt, st);
    }
    free(tops);
    free(bases);
    return ok;
}

/* ------------------------------------------------------------------------ */
/* Output list                                                               */

#define OUTPUT_NAMES "newton3, plucker, stability, eigenvalues, contact, steps, events, comparison"

/* "output": the TSG_OUTPUT_* items to compute, by name, each at most once. */
static int read_output(reader *r, const cJSON *v, const path *at, tsg_options *o)
{
    const cJSON *e;
    size_t i = 0;
    unsigned bits = 0;
    if (!cJSON_IsArray(v))
        return fail_expected(r, at, "a list of output names (" OUTPUT_NAMES ")", v);
    for (e = v->child; e; e = e->next, i++) {
        path p = at_index(at, i);
        char got[READ_VALUE_TEXT];
        unsigned bit;
        if (!cJSON_IsString(e))
            return fail_expected(r, &p, "an output name (" OUTPUT_NAMES ")", e);
        describe(e, got, sizeof got);
        bit = tsg_output_from_name(e->valuestring);
        if (!bit)
            return fail(r, &p, "unknown output %s (known: " OUTPUT_NAMES ")", got);
        if (bits & bit)
            return fail(r, &p, "output %s is listed twice", got);
        bits |= bit;
    }
    o->output = bits;
    return 1;
}

/* ------------------------------------------------------------------------ */
/* The document                                                              */

static const char *const top_keys[] = { "source", "description", "prism", "struts",
                                        "tie_model", "ties", "loads", "fixed", "slots",
                                        "steps", "start", "solver", "output" };

static int read_document(reader *r, const cJSON *doc, tsg_problem **out)
{
    path root = at_key(NULL, NULL);
    path pso = at_key(&root, "source"), pde = at_key(&root, "description"),
         ppr = at_key(&root, "prism"), pst = at_key(&root, "struts"),
         pti = at_key(&root, "ties"), plo = at_key(&root, "loads"),
         pfi = at_key(&root, "fixed"), psp = at_key(&root, "steps"),
         psa = at_key(&root, "start"), psv = at_key(&root, "solver"),
         ptm = at_key(&root, "tie_model"), psl = at_key(&root, "slots"),
         pou = at_key(&root, "output");
    const cJSON *vso, *vde, *vpr, *vst, *vti, *vlo, *vfi, *vsp, *vsa, *vsv, *vtm, *vsl, *vou;
    tsg_tie_kind kind = TSG_TIE_SPRING;
    const char *source = NULL, *description = NULL;
    tsg_model *model = NULL;
    tsg_problem *problem = NULL;
    long steps = 1;
    int ok;

    if (!cJSON_IsObject(doc))
        return fail(r, &root, "expected a JSON object, got %s", type_name(doc));
    if (!check_keys(r, doc, &root, KEYS(top_keys)))
        return 0;
    vso = member(doc, "source"), vde = member(doc, "description");
    vpr = member(doc, "prism"), vst = member(doc, "struts"), vti = member(doc, "ties");
    vlo = member(doc, "loads"), vfi = member(doc, "fixed"), vsp = member(doc, "steps");
    vsa = member(doc, "start"), vsv = member(doc, "solver");
    vtm = member(doc, "tie_model"), vsl = member(doc, "slots"), vou = member(doc, "output");
    if ((vso && !read_string(r, vso, &pso, &source)) ||
        (vde && !read_string(r, vde, &pde, &description)) ||
        (vtm && !read_tie_kind(r, vtm, &ptm, &kind)))
        return 0;
    if (vpr && vst)
        return fail(r, &root, "\"prism\" and \"struts\" cannot both be given");
    if (!vpr && !vst)
        return fail(r, &root, "missing \"prism\" or \"struts\"");

    ok = vpr ? read_prism(r, vpr, &ppr, &model) : read_struts(r, vst, &pst, &model);
    if (ok) {
        size_t i;
        for (i = 0; i < tsg_model_nties(model) && ok; i++)
            ok = library(r, &ptm, tsg_model_set_tie_kind(model, i, kind));
    }
    ok = ok && (!vti || read_ties(r, vti, &pti, model, kind)) &&
         (!vlo || read_loads(r, vlo, &plo, model)) &&
         (!vfi || read_fixed(r, vfi, &pfi, model)) &&
         (!vsl || read_slots(r, vsl, &psl, model)) &&
         (!vsp || read_count(r, vsp, &psp, 1, "", &steps));
    if (ok) {
        problem = tsg_problem_alloc(model); /* owns the model, or freed it */
        model = NULL;
        ok = problem ? 1 : out_of_memory(r);
    }
    ok = ok && library(r, &pso, tsg_problem_set_source(problem, source)) &&
         library(r, &pde, tsg_problem_set_description(problem, description)) &&
         library(r, &psp, tsg_problem_set_steps(problem, (size_t)steps)) &&
         (!vsv || read_solver(r, vsv, &psv, tsg_problem_options(problem))) &&
         (!vou || read_output(r, vou, &pou, tsg_problem_options(problem))) &&
         read_start(r, vsa, &psa, &root, problem);
    if (!ok) {
        tsg_model_free(model);
        tsg_problem_free(problem);
        return 0;
    }
    *out = problem;
    return 1;
}

/* Reads text (len bytes followed by a NUL, which cJSON needs to detect
   trailing garbage) into *(tsg_problem **)out under the limits parse_arg:
   the parser of tsg_read_document. */
static tsg_status read_text(const char *text, size_t len, const char *name,
                            const void *parse_arg, void *out, tsg_error *err)
{
    const tsg_read_limits *limits = parse_arg;
    reader r;
    const char *end = NULL;
    cJSON *doc;
    size_t i;
    int oom;
    r.name = name, r.err = err, r.status = TSG_OK, r.max_count = limits->max_count;
    for (i = 0; i < len && text[i] != '\0' && strchr(" \t\r\n", text[i]); i++)
        ;
    if (i == len) {
        path root = at_key(NULL, NULL);
        fail(&r, &root, "the file is empty (expected a JSON object)");
        return r.status;
    }
    {
        /* a raw NUL byte: cJSON skips it between tokens and ends a string
           at it, but JSON text cannot hold one ("newton\0xyz" is not
           "newton") */
        const char *nul = memchr(text, '\0', len);
        if (nul) {
            syntax_fail(&r, text, (size_t)(nul - text), "a NUL byte (0x00), which JSON text "
                        "cannot hold");
            return r.status;
        }
    }
    doc = tsg_json_parse(text, len, &end, &oom);
    if (!doc && oom) {
        out_of_memory(&r);
        return r.status;
    }
    if (!doc) {
        syntax_error(&r, text, len, end && end >= text ? (size_t)(end - text) : 0);
        return r.status;
    }
    if (!check_text(&r, text, len)) {
        cJSON_Delete(doc);
        return r.status;
    }
    read_document(&r, doc, out);
    cJSON_Delete(doc);
    return r.status;
}

void tsg_read_limits_default(tsg_read_limits *limits)
{
    limits->max_bytes = TSG_READ_MAX_BYTES;
    limits->max_count = TSG_READ_MAX_COUNT;
}

/* The limits given, or the defaults for NULL. */
static const tsg_read_limits *limits_or_default(const tsg_read_limits *given,
                                                tsg_read_limits *def)
{
    tsg_read_limits_default(def);
    return given ? given : def;
}

tsg_status tsg_read_problem_string_limited(const char *text, size_t len, const char *name,
                                           const tsg_read_limits *limits, tsg_problem **out,
                                           tsg_error *err)
{
    tsg_read_limits def;
    limits = limits_or_default(limits, &def);
    if (out)
        *out = NULL;
    return tsg_read_document(0, NULL, text, len, name, READ_DEFAULT_NAME, "problem",
                             limits->max_bytes, out, err, read_text, limits);
}

tsg_status tsg_read_problem_limited(FILE *in, const char *name, const tsg_read_limits *limits,
                                    tsg_problem **out, tsg_error *err)
{
    tsg_read_limits def;
    limits = limits_or_default(limits, &def);
    if (out)
        *out = NULL;
    return tsg_read_document(1, in, NULL, 0, name, READ_DEFAULT_NAME, "problem",
                             limits->max_bytes, out, err, read_text, limits);
}

tsg_status tsg_read_problem_string(const char *text, size_t len, const char *name,
                                   tsg_problem **out, tsg_error *err)
{
    return tsg_read_problem_string_limited(text, len, name, NULL, out, err);
}

tsg_status tsg_read_problem(FILE *in, const char *name, tsg_problem **out, tsg_error *err)
{
    return tsg_read_problem_limited(in, name, NULL, out, err);
}
