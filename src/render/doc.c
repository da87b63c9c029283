/* SPDX-License-Identifier: MIT */
/* The result document of the pictures (docs/render.md): read from the
   result JSON of docs/output.md on the JSON input toolkit (src/io/json_in.h),
   into structures of its own, so that the renderer knows nothing of the
   solver's; the markers of the plots; the document's extent (its largest
   tension, its floor). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json_in.h"
#include "io/out.h"
#include "render/render_impl.h"

#define READ_DEFAULT_NAME "<result>"
/* The largest count (struts, ties, a state's stability index) a result
   document may give. */
#define RESULT_MAX_COUNT 1000000000L

/* The stability classes of docs/output.md, in tsg_stab_class order. */
const char *const tsg_doc_stab_names[TSG_DOC_NSTAB] = { "minimum", "saddle", "maximum",
                                                        "singular", "unknown" };

static void step_free(rstep *s)
{
    free(s->status);
    free(s->E);
    free(s->A);
    free(s->length);
    free(s->free_length);
    free(s->tension);
}

void tsg_render_free(tsg_render_doc *doc)
{
    size_t i;
    if (!doc)
        return;
    free(doc->source);
    free(doc->description);
    free(doc->status);
    free(doc->message);
    free(doc->method);
    if (doc->ties)
        for (i = 0; i < doc->nties; i++)
            free(doc->ties[i].name);
    free(doc->ties);
    if (doc->steps)
        for (i = 0; i < doc->nsteps; i++)
            step_free(&doc->steps[i]);
    free(doc->steps);
    free(doc->markers);
    free(doc);
}

size_t tsg_render_nsteps(const tsg_render_doc *doc) { return doc ? doc->nsteps : 0; }
size_t tsg_render_nstruts(const tsg_render_doc *doc) { return doc ? doc->n : 0; }
size_t tsg_render_nties(const tsg_render_doc *doc) { return doc ? doc->nties : 0; }
size_t tsg_render_nmarkers(const tsg_render_doc *doc) { return doc ? doc->nmarkers : 0; }

static tsg_status add_marker(tsg_render_doc *doc, double from, double to,
                             tsg_render_mark_kind kind, const char *label)
{
    rmarker *m;
    if (doc->nmarkers == doc->capmarkers) {
        size_t cap = doc->capmarkers ? 2 * doc->capmarkers : 4;
        rmarker *grown = realloc(doc->markers, cap * sizeof *grown);
        if (!grown)
            return TSG_ENOMEM;
        doc->markers = grown, doc->capmarkers = cap;
    }
    m = &doc->markers[doc->nmarkers++];
    m->from = from, m->to = to, m->kind = kind;
    snprintf(m->label, sizeof m->label, "%s", label);
    return TSG_OK;
}

tsg_status tsg_render_add_marker(tsg_render_doc *doc, double from, double to,
                                 const char *label)
{
    if (!doc || !label || !isfinite(from) || !isfinite(to) || from > to)
        return TSG_EINVAL;
    return add_marker(doc, from, to, TSG_MARK_EVENT, label);
}

/* -------------------------------------------------------------- the reader */

/* A copy of the string v into *s (NULL for null or absent v when
   nullable). */
static int read_string(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                       int nullable, char **s)
{
    const char *text = NULL;
    *s = NULL;
    if (nullable && (!v || tsg_jin_is_null(v)))
        return 1;
    if (!tsg_jin_is_string(v))
        return tsg_jin_expected(r, at, nullable ? "a string or null" : "a string", v);
    text = tsg_jin_string(v);
    *s = malloc(strlen(text) + 1);
    if (!*s)
        return tsg_jin_nomem(r);
    strcpy(*s, text);
    return 1;
}

/* The member key of obj: a string copied into *s, required or nullable. */
static int read_member_string(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                              const char *key, int nullable, char **s)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *v = nullable ? tsg_jin_get(r, obj, at, key)
                                      : tsg_jin_require(r, obj, at, key);
    return r->status == TSG_OK && read_string(r, &p, v, nullable, s);
}

/* The member key of obj: a number (or, if nullable, null or absent: NaN). */
static int read_member_number(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                              const char *key, int nullable, double *x)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *v = nullable ? tsg_jin_get(r, obj, at, key)
                                      : tsg_jin_require(r, obj, at, key);
    if (r->status != TSG_OK)
        return 0;
    return nullable ? tsg_jin_real_or_null(r, v, &p, x) : tsg_jin_real(r, v, &p, TSG_JIN_ANY, x);
}

/* Tie i of a state: its name and ends, which must be those of steps[0]. */
static int read_tie(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *tie,
                    tsg_render_doc *doc, size_t si, size_t i, rstep *st)
{
    rtie *rt = &doc->ties[i];
    tsg_jin_place pn = tsg_jin_at_key(at, "name"), pe = tsg_jin_at_key(at, "ends");
    const tsg_jin_value *x;
    char *name = NULL;
    size_t strut[2];
    int top[2], k;
    if (!tsg_jin_object(r, tie, at) || !read_member_string(r, at, tie, "name", 0, &name))
        return 0;
    if (si == 0) {
        rt->name = name;
    } else {
        int same = strcmp(name, rt->name) == 0;
        free(name);
        if (!same) {
            char got[TSG_JIN_VALUE_TEXT];
            tsg_jin_describe(tsg_jin_member(tie, "name"), got, sizeof got);
            return tsg_jin_fail(r, &pn, "expected \"%s\" as in steps[0], got %s", rt->name, got);
        }
    }
    x = tsg_jin_require(r, tie, at, "ends");
    if (!x)
        return 0;
    if (!tsg_jin_is_array(x) || tsg_jin_length(x) != 2)
        return tsg_jin_expected(r, &pe, "two strut ends such as [\"A1\", \"E2\"]", x);
    for (k = 0; k < 2; k++) {
        tsg_jin_place p = tsg_jin_at_index(&pe, (size_t)k);
        if (!tsg_jin_strut_end(r, k ? tsg_jin_next(tsg_jin_first(x)) : tsg_jin_first(x), &p,
                               doc->n, &strut[k], &top[k]))
            return 0;
    }
    if (si == 0) {
        for (k = 0; k < 2; k++)
            rt->strut[k] = strut[k], rt->top[k] = top[k];
    } else if (strut[0] != rt->strut[0] || strut[1] != rt->strut[1] || top[0] != rt->top[0]
               || top[1] != rt->top[1]) {
        return tsg_jin_fail(r, &pe, "expected [\"%c%zu\", \"%c%zu\"] as in steps[0], got "
                            "[\"%c%zu\", \"%c%zu\"]",
                            rt->top[0] ? 'A' : 'E', rt->strut[0] + 1, rt->top[1] ? 'A' : 'E',
                            rt->strut[1] + 1, top[0] ? 'A' : 'E', strut[0] + 1,
                            top[1] ? 'A' : 'E', strut[1] + 1);
    }
    return read_member_number(r, at, tie, "length", 0, &st->length[i]) &&
           read_member_number(r, at, tie, "free_length", 0, &st->free_length[i]) &&
           read_member_number(r, at, tie, "tension", 0, &st->tension[i]);
}

static int read_ties(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                     tsg_render_doc *doc, size_t si, rstep *st)
{
    const tsg_jin_value *tie;
    size_t i;
    if (!tsg_jin_is_array(v)) {
        char what[64];
        snprintf(what, sizeof what, "an array of %zu ties (ties_count)", doc->nties);
        return tsg_jin_expected(r, at, what, v);
    }
    if (tsg_jin_length(v) != doc->nties)
        return tsg_jin_fail(r, at, "expected %zu ties (ties_count), got %zu", doc->nties,
                            tsg_jin_length(v));
    for (i = 0, tie = tsg_jin_first(v); tie; i++, tie = tsg_jin_next(tie)) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!read_tie(r, &p, tie, doc, si, i, st))
            return 0;
    }
    return 1;
}

static int read_stability(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                          rstep *st)
{
    tsg_jin_place pc = tsg_jin_at_key(at, "class"), pi = tsg_jin_at_key(at, "index"),
                  pe = tsg_jin_at_key(at, "eigenvalues");
    const tsg_jin_value *x, *c;
    size_t k = 0;
    if (!tsg_jin_is_object(v))
        return tsg_jin_expected(r, at, "an object {\"class\", \"index\", \"eigenvalues\"}", v);
    x = tsg_jin_require(r, v, at, "class");
    if (!x || !tsg_jin_word(r, x, &pc, tsg_doc_stab_names, TSG_DOC_NSTAB, &k))
        return 0;
    st->stab = (int)k;
    x = tsg_jin_require(r, v, at, "index");
    if (!x || !tsg_jin_integer(r, x, &pi, 0, RESULT_MAX_COUNT, "", &st->stab_index))
        return 0;
    x = tsg_jin_get(r, v, at, "eigenvalues");
    st->min_eig = NAN;
    st->neig = 0;
    if (!x || tsg_jin_is_null(x))
        return r->status == TSG_OK;
    if (!tsg_jin_is_array(x))
        return tsg_jin_expected(r, &pe, "an array of numbers or null", x);
    for (k = 0, c = tsg_jin_first(x); c; k++, c = tsg_jin_next(c)) {
        tsg_jin_place p = tsg_jin_at_index(&pe, k);
        double ev;
        if (!tsg_jin_real_or_null(r, c, &p, &ev))
            return 0;
        if (isfinite(ev) && !(ev >= st->min_eig))
            st->min_eig = ev;
        st->neig++;
    }
    return 1;
}

/* The rows [x, y, z] of key, one per strut. */
static int read_points(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                       const char *key, size_t n, double *x)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *rows = tsg_jin_require(r, v, at, key);
    return rows && tsg_jin_rows(r, rows, &p, n, 3, "[x, y, z]", x);
}

static int read_step(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                     tsg_render_doc *doc, size_t si)
{
    rstep *st = &doc->steps[si];
    size_t n = doc->n, nt = doc->nties;
    tsg_jin_place pc = tsg_jin_at_key(at, "converged"), pt = tsg_jin_at_key(at, "ties"),
                  ps = tsg_jin_at_key(at, "stability");
    const tsg_jin_value *x;
    if (!tsg_jin_is_object(v))
        return tsg_jin_expected(r, at, "an object (a state)", v);
    st->E = malloc(3 * n * sizeof *st->E);
    st->A = malloc(3 * n * sizeof *st->A);
    st->length = malloc((nt ? nt : 1) * sizeof *st->length);
    st->free_length = malloc((nt ? nt : 1) * sizeof *st->free_length);
    st->tension = malloc((nt ? nt : 1) * sizeof *st->tension);
    if (!st->E || !st->A || !st->length || !st->free_length || !st->tension)
        return tsg_jin_nomem(r);
    if (!read_member_number(r, at, v, "load_factor", 0, &st->load_factor))
        return 0;
    x = tsg_jin_require(r, v, at, "converged");
    if (!x || !tsg_jin_bool(r, x, &pc, &st->converged))
        return 0;
    return read_member_string(r, at, v, "status", 0, &st->status) &&
           read_member_number(r, at, v, "pi", 1, &st->pi) &&
           read_member_number(r, at, v, "residual_max", 1, &st->residual_max) &&
           read_member_number(r, at, v, "newton3_max", 1, &st->newton3_max) &&
           read_points(r, at, v, "E", n, st->E) && read_points(r, at, v, "A", n, st->A) &&
           (x = tsg_jin_require(r, v, at, "ties")) != NULL &&
           read_ties(r, &pt, x, doc, si, st) &&
           (x = tsg_jin_require(r, v, at, "stability")) != NULL &&
           read_stability(r, &ps, x, st);
}

/* One marker per change of the stability class between consecutive states. */
static int stability_markers(tsg_jin_reader *r, tsg_render_doc *doc)
{
    size_t s;
    for (s = 1; s < doc->nsteps; s++) {
        const rstep *a = &doc->steps[s - 1], *b = &doc->steps[s];
        char label[LABEL_MAX];
        if (a->stab == b->stab)
            continue;
        snprintf(label, sizeof label, "%s \xE2\x86\x92 %s", tsg_doc_stab_names[a->stab],
                 tsg_doc_stab_names[b->stab]);
        if (add_marker(doc, a->load_factor, b->load_factor, TSG_MARK_STABILITY, label)
            != TSG_OK)
            return tsg_jin_nomem(r);
    }
    return 1;
}

/* The interpreter of tsg_jin_read: the parsed result document into
   *(tsg_render_doc **)out. */
static int read_document(tsg_jin_reader *r, const tsg_jin_value *root, const void *arg,
                         void *out)
{
    tsg_jin_place top = tsg_jin_top(), pn = tsg_jin_at_key(&top, "struts"),
                  pt = tsg_jin_at_key(&top, "ties_count"), ps = tsg_jin_at_key(&top, "steps");
    tsg_render_doc *doc;
    const tsg_jin_value *steps, *s, *x;
    long n = 0, nt = 0;
    size_t i;
    (void)arg;
    if (!tsg_jin_is_object(root))
        return tsg_jin_expected(r, &top, "a JSON object (a result of tensegrity solve --json)",
                                root);
    steps = tsg_jin_get(r, root, &top, "steps");
    if (r->status == TSG_OK && !tsg_jin_is_array(steps)
        && (tsg_jin_get(r, root, &top, "prism") || tsg_jin_get(r, root, &top, "loads")
            || tsg_jin_is_array(tsg_jin_get(r, root, &top, "struts"))))
        return tsg_jin_fail(r, &top, "this is a problem file, not a result: draw the output of "
                            "tensegrity solve FILE --json (or use solve FILE --render DIR)");
    doc = calloc(1, sizeof *doc);
    if (!doc)
        return tsg_jin_nomem(r);
    if (!read_member_string(r, &top, root, "source", 1, &doc->source)
        || !read_member_string(r, &top, root, "description", 1, &doc->description)
        || !read_member_string(r, &top, root, "status", 1, &doc->status)
        || !read_member_string(r, &top, root, "message", 1, &doc->message)
        || !read_member_string(r, &top, root, "method", 1, &doc->method))
        goto fail;
    if (!(x = tsg_jin_require(r, root, &top, "struts"))
        || !tsg_jin_integer(r, x, &pn, 1, RESULT_MAX_COUNT, "", &n)
        || !(x = tsg_jin_require(r, root, &top, "ties_count"))
        || !tsg_jin_integer(r, x, &pt, 0, RESULT_MAX_COUNT, "", &nt))
        goto fail;
    doc->n = (size_t)n, doc->nties = (size_t)nt;
    steps = tsg_jin_require(r, root, &top, "steps");
    if (!steps)
        goto fail;
    if (!tsg_jin_is_array(steps)) {
        tsg_jin_expected(r, &ps, "an array of states", steps);
        goto fail;
    }
    if (tsg_jin_length(steps) == 0) {
        tsg_jin_fail(r, &ps, "expected at least one state, got an empty list");
        goto fail;
    }
    doc->ties = calloc(doc->nties ? doc->nties : 1, sizeof *doc->ties);
    doc->steps = calloc(tsg_jin_length(steps), sizeof *doc->steps);
    if (!doc->ties || !doc->steps) {
        tsg_jin_nomem(r);
        goto fail;
    }
    for (i = 0, s = tsg_jin_first(steps); s; i++, s = tsg_jin_next(s)) {
        tsg_jin_place p = tsg_jin_at_index(&ps, i);
        doc->nsteps = i + 1; /* so that tsg_render_free() frees step i */
        if (!read_step(r, &p, s, doc, i))
            goto fail;
    }
    if (!stability_markers(r, doc))
        goto fail;
    *(tsg_render_doc **)out = doc;
    return 1;
fail:
    tsg_render_free(doc);
    return 0;
}

/* Reads a result document from all of `in` (from_stream) or text[0..len). */
static tsg_status read_result(int from_stream, FILE *in, const char *text, size_t len,
                              const char *name, size_t max_bytes, tsg_render_doc **out,
                              tsg_error *err)
{
    tsg_jin_source src;
    if (out)
        *out = NULL;
    memset(&src, 0, sizeof src);
    src.from_stream = from_stream, src.in = in, src.text = text, src.len = len;
    src.name = name, src.default_name = READ_DEFAULT_NAME, src.what = "document";
    src.max_bytes = max_bytes, src.max_count = RESULT_MAX_COUNT;
    return tsg_jin_read(&src, read_document, NULL, out, err);
}

tsg_status tsg_render_read_string(const char *text, size_t len, const char *name,
                                  tsg_render_doc **out, tsg_error *err)
{
    return read_result(0, NULL, text, len, name, SIZE_MAX, out, err);
}

tsg_status tsg_render_read_limited(FILE *in, const char *name, size_t max_bytes,
                                   tsg_render_doc **out, tsg_error *err)
{
    return read_result(1, in, NULL, 0, name, max_bytes, out, err);
}

tsg_status tsg_render_read(FILE *in, const char *name, tsg_render_doc **out, tsg_error *err)
{
    return tsg_render_read_limited(in, name, TSG_RENDER_MAX_BYTES, out, err);
}

/* ------------------------------------------------------------- extent */

double tsg_doc_max_tension(const tsg_render_doc *doc)
{
    double m = 0;
    size_t s, i;
    for (s = 0; s < doc->nsteps; s++)
        for (i = 0; i < doc->nties; i++)
            if (doc->steps[s].tension[i] > m)
                m = doc->steps[s].tension[i];
    return m > 0 ? m : 1;
}

void tsg_doc_floor(const tsg_render_doc *doc, tsg_doc_floor_rect *f)
{
    double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL, span, pad;
    size_t s, j;
    for (s = 0; s < doc->nsteps; s++)
        for (j = 0; j < doc->n; j++) {
            const double *e = &doc->steps[s].E[3 * j], *a = &doc->steps[s].A[3 * j];
            xmin = fmin(xmin, fmin(e[0], a[0]));
            xmax = fmax(xmax, fmax(e[0], a[0]));
            ymin = fmin(ymin, fmin(e[1], a[1]));
            ymax = fmax(ymax, fmax(e[1], a[1]));
        }
    span = fmax(xmax - xmin, ymax - ymin);
    if (!(span > 0)) {
        /* one point: use the strut's height as the size */
        double z = fabs(doc->steps[0].A[2]) + fabs(doc->steps[0].E[2]);
        span = z > 0 ? z : 1;
    }
    pad = 0.12 * span;
    f->grid = tsg_svg_nice_step(span + 2 * pad, 6);
    f->x0 = floor((xmin - pad) / f->grid) * f->grid;
    f->x1 = ceil((xmax + pad) / f->grid) * f->grid;
    f->y0 = floor((ymin - pad) / f->grid) * f->grid;
    f->y1 = ceil((ymax + pad) / f->grid) * f->grid;
}
