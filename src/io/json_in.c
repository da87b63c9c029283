/* SPDX-License-Identifier: MIT */
/* The JSON input toolkit's values, places, messages and typed reads
   (src/io/json_in.h). */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/status_impl.h"
#include "io/json_in.h"

/* ------------------------------------------------------------------ values */

int tsg_jin_is_object(const tsg_jin_value *v)
{
    return cJSON_IsObject(v);
}
int tsg_jin_is_array(const tsg_jin_value *v)
{
    return cJSON_IsArray(v);
}
int tsg_jin_is_string(const tsg_jin_value *v)
{
    return cJSON_IsString(v);
}
int tsg_jin_is_number(const tsg_jin_value *v)
{
    return cJSON_IsNumber(v);
}
int tsg_jin_is_bool(const tsg_jin_value *v)
{
    return cJSON_IsBool(v);
}
int tsg_jin_is_null(const tsg_jin_value *v)
{
    return cJSON_IsNull(v);
}
const char *tsg_jin_string(const tsg_jin_value *v)
{
    return cJSON_IsString(v) ? v->valuestring : NULL;
}
double tsg_jin_number(const tsg_jin_value *v)
{
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}
const tsg_jin_value *tsg_jin_first(const tsg_jin_value *v)
{
    return v ? v->child : NULL;
}
const tsg_jin_value *tsg_jin_next(const tsg_jin_value *v)
{
    return v ? v->next : NULL;
}
const char *tsg_jin_key(const tsg_jin_value *member)
{
    return member->string ? member->string : "";
}

size_t tsg_jin_length(const tsg_jin_value *v)
{
    const cJSON *e;
    size_t n = 0;
    for (e = v ? v->child : NULL; e; e = e->next)
        n++;
    return n;
}

const tsg_jin_value *tsg_jin_member(const tsg_jin_value *obj, const char *key)
{
    return cJSON_GetObjectItemCaseSensitive(obj, key);
}

/* ------------------------------------------------------------------ places */

tsg_jin_place tsg_jin_at_key(const tsg_jin_place *up, const char *key)
{
    tsg_jin_place p;
    p.up = up, p.key = key, p.index = 0;
    return p;
}

tsg_jin_place tsg_jin_at_index(const tsg_jin_place *up, size_t index)
{
    tsg_jin_place p;
    p.up = up, p.key = NULL, p.index = index;
    return p;
}

tsg_jin_place tsg_jin_top(void)
{
    return tsg_jin_at_key(NULL, NULL);
}

/* Writes p as "loads[2].strut" into buf (len > 0); returns its length. */
static size_t place_write(const tsg_jin_place *p, char *buf, size_t len)
{
    size_t n;
    int k;
    if (!p->up)
        return 0;
    n = place_write(p->up, buf, len);
    if (p->key)
        k = snprintf(buf + n, len - n, "%s%s", n ? "." : "", p->key);
    else
        k = snprintf(buf + n, len - n, "[%zu]", p->index);
    if (k > 0)
        n += (size_t)k;
    return n < len ? n : len - 1;
}

/* ---------------------------------------------------------------- messages */

int tsg_jin_fail(tsg_jin_reader *r, const tsg_jin_place *at, const char *fmt, ...)
{
    char place[TSG_MESSAGE_MAX], problem[TSG_MESSAGE_MAX];
    va_list ap;
    if (r->status != TSG_OK)
        return 0;
    place[0] = '\0';
    if (place_write(at, place, sizeof place) == 0)
        snprintf(place, sizeof place, "(top level)");
    va_start(ap, fmt);
    vsnprintf(problem, sizeof problem, fmt, ap);
    va_end(ap);
    tsg_say(r->msg, r->msglen, "%s: %s: %s", r->name, place, problem);
    r->status = TSG_EPARSE;
    return 0;
}

int tsg_jin_fail_text(tsg_jin_reader *r, const char *fmt, ...)
{
    char problem[TSG_MESSAGE_MAX];
    va_list ap;
    if (r->status != TSG_OK)
        return 0;
    va_start(ap, fmt);
    vsnprintf(problem, sizeof problem, fmt, ap);
    va_end(ap);
    tsg_say(r->msg, r->msglen, "%s", problem);
    r->status = TSG_EPARSE;
    return 0;
}

int tsg_jin_nomem(tsg_jin_reader *r)
{
    if (r->status != TSG_OK)
        return 0;
    tsg_say(r->msg, r->msglen, "%s: out of memory", r->name);
    r->status = TSG_ENOMEM;
    return 0;
}

void tsg_jin_number_text(double x, char *buf, size_t len)
{
    if (!isfinite(x)) {
        snprintf(buf, len, "a number too large for a double");
        return;
    }
    snprintf(buf, len, "%.15g", x);
    if (strtod(buf, NULL) != x)
        snprintf(buf, len, "%.17g", x);
}

void tsg_jin_quote(const char *s, char *buf, size_t len)
{
    size_t n = 0, i;
    buf[n++] = '"';
    for (i = 0; s[i] && n + sizeof "\\u0000\"...\"" < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (i == TSG_JIN_MAX_QUOTE) {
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

const char *tsg_jin_type_name(const tsg_jin_value *v)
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

void tsg_jin_describe(const tsg_jin_value *v, char *buf, size_t len)
{
    if (cJSON_IsNumber(v))
        tsg_jin_number_text(v->valuedouble, buf, len);
    else if (cJSON_IsString(v))
        tsg_jin_quote(v->valuestring, buf, len);
    else if (cJSON_IsTrue(v))
        snprintf(buf, len, "true");
    else if (cJSON_IsFalse(v))
        snprintf(buf, len, "false");
    else
        snprintf(buf, len, "%s", tsg_jin_type_name(v));
}

int tsg_jin_expected(tsg_jin_reader *r, const tsg_jin_place *at, const char *expected,
                     const tsg_jin_value *v)
{
    char got[TSG_JIN_VALUE_TEXT];
    tsg_jin_describe(v, got, sizeof got);
    return tsg_jin_fail(r, at, "expected %s, got %s", expected, got);
}

static const char *plural(size_t n)
{
    return n == 1 ? "" : "s";
}

/* ------------------------------------------------------------- typed reads */

static const char *key_at(const void *table, size_t stride, size_t i)
{
    return *(const char *const *)(const void *)((const char *)table + i * stride);
}

size_t tsg_jin_key_find(const char *key, const void *table, size_t n, size_t stride)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (strcmp(key, key_at(table, stride, i)) == 0)
            break;
    return i;
}

/* "key KEY appears twice" if a member before m has m's key. */
static int unique(tsg_jin_reader *r, const cJSON *obj, const cJSON *m, const tsg_jin_place *at)
{
    const cJSON *e;
    for (e = obj->child; e != m; e = e->next)
        if (strcmp(tsg_jin_key(e), tsg_jin_key(m)) == 0) {
            char got[TSG_JIN_VALUE_TEXT];
            tsg_jin_quote(tsg_jin_key(m), got, sizeof got);
            return tsg_jin_fail(r, at, "key %s appears twice", got);
        }
    return 1;
}

int tsg_jin_keys(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at,
                 const void *table, size_t n, size_t stride)
{
    const cJSON *m;
    for (m = obj->child; m; m = m->next) {
        char got[TSG_JIN_VALUE_TEXT], known[TSG_MESSAGE_MAX];
        size_t i, used = 0;
        if (tsg_jin_key_find(tsg_jin_key(m), table, n, stride) == n) {
            tsg_jin_quote(tsg_jin_key(m), got, sizeof got);
            known[0] = '\0';
            for (i = 0; i < n && used < sizeof known; i++) {
                int k = snprintf(known + used, sizeof known - used, "%s%s", i ? ", " : "",
                                 key_at(table, stride, i));
                if (k > 0)
                    used += (size_t)k;
            }
            return tsg_jin_fail(r, at, "unknown key %s (known keys: %s)", got, known);
        }
        if (!unique(r, obj, m, at))
            return 0;
    }
    return 1;
}

const tsg_jin_value *tsg_jin_get(tsg_jin_reader *r, const tsg_jin_value *obj,
                                 const tsg_jin_place *at, const char *key)
{
    const cJSON *m, *found = NULL;
    for (m = obj->child; m; m = m->next)
        if (strcmp(tsg_jin_key(m), key) == 0) {
            if (found && !unique(r, obj, m, at))
                return NULL;
            if (!found)
                found = m;
        }
    return found;
}

const tsg_jin_value *tsg_jin_require(tsg_jin_reader *r, const tsg_jin_value *obj,
                                     const tsg_jin_place *at, const char *key)
{
    const tsg_jin_value *v = tsg_jin_get(r, obj, at, key);
    if (!v)
        tsg_jin_fail(r, at, "missing \"%s\"", key);
    return v;
}

int tsg_jin_object(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at)
{
    return cJSON_IsObject(v) ? 1 : tsg_jin_expected(r, at, "an object", v);
}

int tsg_jin_real(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                 tsg_jin_range range, double *x)
{
    static const char *const expected[] = { "a number", "a number > 0", "a number >= 0",
                                            "a number > 0 and < 1" };
    if (cJSON_IsNumber(v) && isfinite(v->valuedouble)) {
        double d = v->valuedouble;
        int ok = range == TSG_JIN_ANY || (range == TSG_JIN_POSITIVE && d > 0) ||
                 (range == TSG_JIN_NONNEGATIVE && d >= 0) ||
                 (range == TSG_JIN_UNIT && d > 0 && d < 1);
        if (ok) {
            *x = d;
            return 1;
        }
    }
    return tsg_jin_expected(r, at, expected[range], v);
}

int tsg_jin_real_or_null(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         double *x)
{
    if (!v || cJSON_IsNull(v)) {
        *x = NAN;
        return 1;
    }
    if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble))
        return tsg_jin_expected(r, at, "a number or null", v);
    *x = v->valuedouble;
    return 1;
}

int tsg_jin_integer(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, long min,
                    long max, const char *why, long *out)
{
    char got[TSG_JIN_VALUE_TEXT];
    double d = cJSON_IsNumber(v) ? v->valuedouble : 0;
    tsg_jin_describe(v, got, sizeof got);
    if (!cJSON_IsNumber(v) || !isfinite(d) || floor(d) != d || d < (double)min)
        return tsg_jin_fail(r, at, "expected an integer >= %ld%s, got %s", min, why, got);
    if (d > (double)max)
        return tsg_jin_fail(r, at, "expected an integer <= %ld (the largest accepted), got %s", max,
                            got);
    *out = (long)d;
    return 1;
}

int tsg_jin_count(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, long min,
                  const char *why, long *out)
{
    const long max = r->max_count > (size_t)LONG_MAX ? LONG_MAX : (long)r->max_count;
    char got[TSG_JIN_VALUE_TEXT];
    double d = cJSON_IsNumber(v) ? v->valuedouble : 0;
    if (cJSON_IsNumber(v) && isfinite(d) && d > (double)max && floor(d) == d) {
        tsg_jin_describe(v, got, sizeof got);
        return tsg_jin_fail(r, at,
                            "expected an integer <= %ld (the reader's limit on counts: "
                            "tsg_read_limits.max_count; tensegrity --max-count N raises "
                            "it), got %s",
                            max, got);
    }
    return tsg_jin_integer(r, v, at, min, max, why, out);
}

int tsg_jin_within_count(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         const char *what)
{
    size_t n = tsg_jin_length(v);
    if (n <= r->max_count)
        return 1;
    return tsg_jin_fail(r, at,
                        "%zu %s, more than %zu (the reader's limit on counts: "
                        "tsg_read_limits.max_count; tensegrity --max-count N raises it)",
                        n, what, r->max_count);
}

int tsg_jin_bool(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, int *b)
{
    if (!cJSON_IsBool(v))
        return tsg_jin_expected(r, at, "true or false", v);
    *b = cJSON_IsTrue(v) ? 1 : 0;
    return 1;
}

int tsg_jin_text(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, const char **s)
{
    if (!cJSON_IsString(v))
        return tsg_jin_expected(r, at, "a string", v);
    *s = v->valuestring;
    return 1;
}

int tsg_jin_word(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                 const char *const *words, size_t n, size_t *which)
{
    char expected[TSG_MESSAGE_MAX];
    size_t i, used = 0;
    for (i = 0; cJSON_IsString(v) && i < n; i++)
        if (strcmp(v->valuestring, words[i]) == 0) {
            *which = i;
            return 1;
        }
    expected[0] = '\0';
    for (i = 0; i < n && used < sizeof expected; i++) {
        int k = snprintf(expected + used, sizeof expected - used, "%s\"%s\"",
                         i == 0      ? ""
                         : i + 1 < n ? ", "
                                     : " or ",
                         words[i]);
        if (k > 0)
            used += (size_t)k;
    }
    return tsg_jin_expected(r, at, expected, v);
}

/* v is an array of n entries; else "expected EXPECTED, got ..." with the
   length of an array of another length. */
static int array_of(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, size_t n,
                    const char *expected)
{
    if (cJSON_IsArray(v) && tsg_jin_length(v) == n)
        return 1;
    if (!cJSON_IsArray(v))
        return tsg_jin_expected(r, at, expected, v);
    return tsg_jin_fail(r, at, "expected %s, got an array of %zu", expected, tsg_jin_length(v));
}

int tsg_jin_vector(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, size_t n,
                   const char *form, double *out)
{
    char expected[TSG_JIN_VALUE_TEXT];
    const cJSON *e;
    size_t i = 0;
    snprintf(expected, sizeof expected, "%zu numbers %s", n, form);
    if (!array_of(r, v, at, n, expected))
        return 0;
    for (e = v->child; e; e = e->next, i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!tsg_jin_real(r, e, &p, TSG_JIN_ANY, &out[i]))
            return 0;
    }
    return 1;
}

int tsg_jin_rows(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at, size_t rows,
                 size_t cols, const char *form, double *out)
{
    char expected[TSG_JIN_VALUE_TEXT];
    const cJSON *e;
    size_t i = 0;
    snprintf(expected, sizeof expected, "%zu row%s %s (one per strut)", rows, plural(rows), form);
    if (!array_of(r, v, at, rows, expected))
        return 0;
    for (e = v->child; e; e = e->next, i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!tsg_jin_vector(r, e, &p, cols, form, out + i * cols))
            return 0;
    }
    return 1;
}

int tsg_jin_no_strut(tsg_jin_reader *r, const tsg_jin_place *at, const char *which, size_t nstruts)
{
    if (strcmp(which, "0") == 0)
        return tsg_jin_fail(r, at, "strut 0 does not exist (struts are numbered from 1)");
    return tsg_jin_fail(r, at, "strut %s does not exist (the structure has %zu strut%s)", which,
                        nstruts, plural(nstruts));
}

int tsg_jin_strut_end(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      size_t nstruts, size_t *strut, int *top)
{
    static const char expected[] =
        "a strut end such as \"A1\" (top of strut 1) or \"E3\" (base of strut 3)";
    const char *s = cJSON_IsString(v) ? v->valuestring : NULL, *d;
    size_t j = 0;
    if (!s || (s[0] != 'A' && s[0] != 'E') || s[1] < '0' || s[1] > '9' ||
        (s[1] == '0' && s[2] != '\0') || strlen(s) > TSG_JIN_MAX_QUOTE)
        return tsg_jin_expected(r, at, expected, v);
    for (d = s + 1; *d; d++) {
        if (*d < '0' || *d > '9')
            return tsg_jin_expected(r, at, expected, v);
        if (j <= nstruts) /* saturates above nstruts: no overflow */
            j = 10 * j + (size_t)(*d - '0');
    }
    if (j < 1 || j > nstruts)
        return tsg_jin_no_strut(r, at, s + 1, nstruts);
    *strut = j - 1;
    *top = s[0] == 'A';
    return 1;
}
