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
const char *const tsg_doc_stab_names[TSG_DOC_NSTAB] = { "minimum", "saddle", "maximum", "singular",
                                                        "unknown" };

static void step_free(rstep *s)
{
    free(s->status);
    free(s->E);
    free(s->A);
    free(s->length);
    free(s->free_length);
    free(s->tension);
    free(s->F);
    free(s->G);
    free(s->Meps);
    free(s->Mbeta);
    free(s->R);
    free(s->axial);
    free(s->X);
    free(s->NF);
    free(s->NR);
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
    free(doc->unit_length);
    free(doc->unit_force);
    if (doc->ties)
        for (i = 0; i < doc->nties; i++)
            free(doc->ties[i].name);
    free(doc->ties);
    free(doc->strut_nodes);
    free(doc->fix);
    if (doc->steps)
        for (i = 0; i < doc->nsteps; i++)
            step_free(&doc->steps[i]);
    free(doc->steps);
    free(doc->markers);
    if (doc->entries)
        for (i = 0; i < doc->nsteps; i++) {
            free(doc->entries[i].min_tension_tie);
            free(doc->entries[i].tie_strut_tie);
        }
    free(doc->entries);
    free(doc);
}

size_t tsg_render_nsteps(const tsg_render_doc *doc)
{
    return doc ? doc->nsteps : 0;
}
size_t tsg_render_nstruts(const tsg_render_doc *doc)
{
    return doc ? doc->n : 0;
}
size_t tsg_render_nties(const tsg_render_doc *doc)
{
    return doc ? doc->nties : 0;
}
size_t tsg_render_nnodes(const tsg_render_doc *doc)
{
    return doc && doc->nodes ? doc->nnodes : 0;
}
size_t tsg_render_nmarkers(const tsg_render_doc *doc)
{
    return doc ? doc->nmarkers : 0;
}
tsg_render_kind tsg_render_doc_kind(const tsg_render_doc *doc)
{
    return !doc           ? TSG_RENDER_RESULT
           : doc->entries ? TSG_RENDER_CATALOGUE
           : doc->path    ? TSG_RENDER_PATH
                          : TSG_RENDER_RESULT;
}

static tsg_status add_marker(tsg_render_doc *doc, double from, double to, tsg_render_mark_kind kind,
                             const char *label)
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

tsg_status tsg_render_add_marker(tsg_render_doc *doc, double from, double to, const char *label)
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
    const tsg_jin_value *v =
        nullable ? tsg_jin_get(r, obj, at, key) : tsg_jin_require(r, obj, at, key);
    return r->status == TSG_OK && read_string(r, &p, v, nullable, s);
}

/* The member key of obj: a number (or, if nullable, null or absent: NaN). */
static int read_member_number(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                              const char *key, int nullable, double *x)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *v =
        nullable ? tsg_jin_get(r, obj, at, key) : tsg_jin_require(r, obj, at, key);
    if (r->status != TSG_OK)
        return 0;
    return nullable ? tsg_jin_real_or_null(r, v, &p, x) : tsg_jin_real(r, v, &p, TSG_JIN_ANY, x);
}

/* The object of tie i of state si and its name, which state 0 sets and a
   later state must repeat. */
static int read_tie_name(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *tie,
                         size_t si, rtie *rt)
{
    tsg_jin_place pn = tsg_jin_at_key(at, "name");
    char *name = NULL;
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
    return 1;
}

/* Tie i of a state: its name and ends, which must be those of steps[0]. */
static int read_tie(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *tie,
                    tsg_render_doc *doc, size_t si, size_t i, rstep *st)
{
    rtie *rt = &doc->ties[i];
    tsg_jin_place pe = tsg_jin_at_key(at, "ends");
    const tsg_jin_value *x;
    size_t strut[2];
    int top[2], k;
    if (!read_tie_name(r, at, tie, si, rt))
        return 0;
    x = tsg_jin_require(r, tie, at, "ends");
    if (!x)
        return 0;
    if (!tsg_jin_is_array(x) || tsg_jin_length(x) != 2)
        return tsg_jin_expected(r, &pe, "two strut ends such as [\"A1\", \"E2\"]", x);
    for (k = 0; k < 2; k++) {
        tsg_jin_place p = tsg_jin_at_index(&pe, (size_t)k);
        if (!tsg_jin_strut_end(r, k ? tsg_jin_next(tsg_jin_first(x)) : tsg_jin_first(x), &p, doc->n,
                               &strut[k], &top[k]))
            return 0;
    }
    if (si == 0) {
        for (k = 0; k < 2; k++)
            rt->strut[k] = strut[k], rt->top[k] = top[k];
    } else if (strut[0] != rt->strut[0] || strut[1] != rt->strut[1] || top[0] != rt->top[0] ||
               top[1] != rt->top[1]) {
        return tsg_jin_fail(r, &pe,
                            "expected [\"%c%zu\", \"%c%zu\"] as in steps[0], got "
                            "[\"%c%zu\", \"%c%zu\"]",
                            rt->top[0] ? 'A' : 'E', rt->strut[0] + 1, rt->top[1] ? 'A' : 'E',
                            rt->strut[1] + 1, top[0] ? 'A' : 'E', strut[0] + 1, top[1] ? 'A' : 'E',
                            strut[1] + 1);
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

/* An array of exactly k numbers or nulls (NaN) into x. */
static int read_nums_or_null(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                             size_t k, double *x)
{
    const tsg_jin_value *c;
    size_t i;
    if (!tsg_jin_is_array(v) || tsg_jin_length(v) != k) {
        char what[48];
        snprintf(what, sizeof what, "an array of %zu numbers or nulls", k);
        return tsg_jin_expected(r, at, what, v);
    }
    for (i = 0, c = tsg_jin_first(v); c; i++, c = tsg_jin_next(c)) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!tsg_jin_real_or_null(r, c, &p, &x[i]))
            return 0;
    }
    return 1;
}

/* A member of each per-strut object: key, its count of numbers (1: a
   number, k > 1: an array of k), where it goes (n k numbers, allocated by
   read_strut_objects), and whether it must be there (absent or null
   otherwise: NaN). */
typedef struct {
    const char *key;
    size_t k;
    double **dst;
    int required;
} strut_field;

/* The optional per-strut objects of key (a state's "loads" or
   "reactions"), their fields into the arrays of f; absent or null: every
   array stays NULL. */
static int read_strut_objects(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                              const char *key, size_t n, const strut_field *f, size_t nf)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *a = tsg_jin_get(r, v, at, key), *o;
    size_t j, i, c;
    if (r->status != TSG_OK)
        return 0;
    if (!a || tsg_jin_is_null(a))
        return 1;
    if (!tsg_jin_is_array(a) || tsg_jin_length(a) != n) {
        char what[64];
        snprintf(what, sizeof what, "an array of %zu objects (one per strut) or null", n);
        return tsg_jin_expected(r, &p, what, a);
    }
    for (i = 0; i < nf; i++)
        if (!(*f[i].dst = malloc(f[i].k * n * sizeof **f[i].dst)))
            return tsg_jin_nomem(r);
    for (j = 0, o = tsg_jin_first(a); o; j++, o = tsg_jin_next(o)) {
        tsg_jin_place pj = tsg_jin_at_index(&p, j);
        if (!tsg_jin_object(r, o, &pj))
            return 0;
        for (i = 0; i < nf; i++) {
            tsg_jin_place pf = tsg_jin_at_key(&pj, f[i].key);
            double *x = *f[i].dst + f[i].k * j;
            const tsg_jin_value *m = f[i].required ? tsg_jin_require(r, o, &pj, f[i].key)
                                                   : tsg_jin_get(r, o, &pj, f[i].key);
            if (r->status != TSG_OK)
                return 0;
            for (c = 0; c < f[i].k; c++)
                x[c] = NAN;
            if (!m || (!f[i].required && tsg_jin_is_null(m)))
                continue;
            if (f[i].k == 1 ? !tsg_jin_real_or_null(r, m, &pf, x)
                            : !read_nums_or_null(r, m, &pf, f[i].k, x))
                return 0;
        }
    }
    return 1;
}

/* A state's or a point's loads: the sum of the forces, of the moment arms
   times them, and the generalized moments, per strut. */
static int read_loads(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v, size_t n,
                      rstep *st)
{
    const strut_field f[] = { { "force", 3, &st->F, 1 },
                              { "moment_arm_force", 3, &st->G, 0 },
                              { "moment_eps", 1, &st->Meps, 0 },
                              { "moment_beta", 1, &st->Mbeta, 0 } };
    return read_strut_objects(r, at, v, "loads", n, f, sizeof f / sizeof f[0]);
}

static int read_reactions(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                          size_t n, rstep *st)
{
    const strut_field f[] = { { "force", 3, &st->R, 1 }, { "axial_force", 1, &st->axial, 0 } };
    return read_strut_objects(r, at, v, "reactions", n, f, sizeof f / sizeof f[0]);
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
    if (doc->nodes) {
        /* a structure of nodes: its own arrays, from its state's keys */
        if (!read_member_number(r, at, v, "load_factor", 0, &st->load_factor))
            return 0;
        x = tsg_jin_require(r, v, at, "converged");
        if (!x || !tsg_jin_bool(r, x, &pc, &st->converged))
            return 0;
        return read_member_string(r, at, v, "status", 0, &st->status) &&
               read_member_number(r, at, v, "pi", 1, &st->pi) &&
               read_member_number(r, at, v, "residual_max", 1, &st->residual_max) &&
               read_member_number(r, at, v, "newton3_max", 1, &st->newton3_max) &&
               tsg_doc_read_node_state(r, at, v, doc, si) &&
               (x = tsg_jin_require(r, v, at, "stability")) != NULL &&
               read_stability(r, &ps, x, st);
    }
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
           (x = tsg_jin_require(r, v, at, "ties")) != NULL && read_ties(r, &pt, x, doc, si, st) &&
           (x = tsg_jin_require(r, v, at, "stability")) != NULL && read_stability(r, &ps, x, st) &&
           read_loads(r, at, v, n, st) && read_reactions(r, at, v, n, st);
}

/* ------------------------------------------ a state of a structure of nodes */

/* The member "nodes" [i, j] of obj (1-based, up to nn) into nd (0-based). */
static int read_node_pair(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                          size_t nn, size_t nd[2])
{
    tsg_jin_place p = tsg_jin_at_key(at, "nodes");
    const tsg_jin_value *x = tsg_jin_require(r, obj, at, "nodes"), *c;
    size_t k;
    if (!x)
        return 0;
    if (!tsg_jin_is_array(x) || tsg_jin_length(x) != 2)
        return tsg_jin_expected(r, &p, "two node numbers [i, j]", x);
    for (k = 0, c = tsg_jin_first(x); c; k++, c = tsg_jin_next(c)) {
        tsg_jin_place pk = tsg_jin_at_index(&p, k);
        long i;
        if (!tsg_jin_integer(r, c, &pk, 1, (long)nn, " (nodes are numbered from 1)", &i))
            return 0;
        nd[k] = (size_t)i - 1;
    }
    return 1;
}

/* The member "node" of obj (1-based, up to nn) into *node (0-based). */
static int read_node_number(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                            size_t nn, size_t *node)
{
    tsg_jin_place p = tsg_jin_at_key(at, "node");
    const tsg_jin_value *x = tsg_jin_require(r, obj, at, "node");
    long i;
    if (!x || !tsg_jin_integer(r, x, &p, 1, (long)nn, " (nodes are numbered from 1)", &i))
        return 0;
    *node = (size_t)i - 1;
    return 1;
}

/* An array member key of obj, or (optional) absent or null: *a NULL. */
static int read_array(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                      const char *key, int optional, const char *what, const tsg_jin_value **a)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    *a = optional ? tsg_jin_get(r, obj, at, key) : tsg_jin_require(r, obj, at, key);
    if (r->status != TSG_OK)
        return 0;
    if (optional && (!*a || tsg_jin_is_null(*a))) {
        *a = NULL;
        return 1;
    }
    return tsg_jin_is_array(*a) ? 1 : tsg_jin_expected(r, &p, what, *a);
}

/* The count of array a at p: state 0 sets *count, a later state must have
   as many. */
static int same_count(tsg_jin_reader *r, const tsg_jin_place *p, const tsg_jin_value *a, size_t si,
                      size_t *count, const char *what)
{
    if (si == 0) {
        *count = tsg_jin_length(a);
        return 1;
    }
    if (tsg_jin_length(a) != *count)
        return tsg_jin_fail(r, p, "expected %zu %s as in steps[0], got %zu", *count, what,
                            tsg_jin_length(a));
    return 1;
}

/* "nodes": a row [x, y, z] per node. */
static int read_node_rows(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                          tsg_render_doc *doc, size_t si, rstep *st)
{
    tsg_jin_place p = tsg_jin_at_key(at, "nodes");
    const tsg_jin_value *a, *c;
    size_t i;
    if (!read_array(r, at, v, "nodes", 0, "an array of rows [x, y, z], one per node", &a) ||
        !same_count(r, &p, a, si, &doc->nnodes, "nodes"))
        return 0;
    if (doc->nnodes == 0)
        return tsg_jin_fail(r, &p, "expected at least one node, got an empty list");
    if (si == 0 && !(doc->fix = calloc(doc->nnodes, sizeof *doc->fix)))
        return tsg_jin_nomem(r);
    if (!(st->X = malloc(3 * doc->nnodes * sizeof *st->X)))
        return tsg_jin_nomem(r);
    for (i = 0, c = tsg_jin_first(a); c; i++, c = tsg_jin_next(c)) {
        tsg_jin_place pi = tsg_jin_at_index(&p, i);
        if (!tsg_jin_vector(r, c, &pi, 3, "[x, y, z]", st->X + 3 * i))
            return 0;
    }
    return 1;
}

/* "struts": {"nodes": [i, j], "force"} per strut; E and A from the nodes. */
static int read_node_struts(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                            tsg_render_doc *doc, size_t si, rstep *st)
{
    tsg_jin_place p = tsg_jin_at_key(at, "struts");
    const tsg_jin_value *a, *c;
    size_t j, k, n;
    if (!read_array(r, at, v, "struts", 0, "an array of struts {\"nodes\": [i, j], \"force\"}",
                    &a) ||
        !same_count(r, &p, a, si, &doc->n, "struts"))
        return 0;
    n = doc->n;
    if (si == 0 && !(doc->strut_nodes = malloc((2 * n + 1) * sizeof *doc->strut_nodes)))
        return tsg_jin_nomem(r);
    st->E = malloc((3 * n + 1) * sizeof *st->E);
    st->A = malloc((3 * n + 1) * sizeof *st->A);
    st->axial = malloc((n + 1) * sizeof *st->axial);
    if (!st->E || !st->A || !st->axial)
        return tsg_jin_nomem(r);
    for (j = 0, c = tsg_jin_first(a); c; j++, c = tsg_jin_next(c)) {
        tsg_jin_place pj = tsg_jin_at_index(&p, j), pn = tsg_jin_at_key(&pj, "nodes");
        size_t nd[2];
        if (!tsg_jin_object(r, c, &pj) || !read_node_pair(r, &pj, c, doc->nnodes, nd) ||
            !read_member_number(r, &pj, c, "force", 1, &st->axial[j]))
            return 0;
        if (si == 0)
            doc->strut_nodes[2 * j] = nd[0], doc->strut_nodes[2 * j + 1] = nd[1];
        else if (nd[0] != doc->strut_nodes[2 * j] || nd[1] != doc->strut_nodes[2 * j + 1])
            return tsg_jin_fail(r, &pn, "expected [%zu, %zu] as in steps[0], got [%zu, %zu]",
                                doc->strut_nodes[2 * j] + 1, doc->strut_nodes[2 * j + 1] + 1,
                                nd[0] + 1, nd[1] + 1);
        for (k = 0; k < 3; k++) {
            st->E[3 * j + k] = st->X[3 * nd[0] + k];
            st->A[3 * j + k] = st->X[3 * nd[1] + k];
        }
    }
    return 1;
}

/* "ties": {"name", "nodes", "length", "free_length", "tension"} per tie. */
static int read_node_ties(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                          tsg_render_doc *doc, size_t si, rstep *st)
{
    tsg_jin_place p = tsg_jin_at_key(at, "ties");
    const tsg_jin_value *a, *c;
    size_t i, nt;
    if (!read_array(r, at, v, "ties", 0, "an array of ties", &a) ||
        !same_count(r, &p, a, si, &doc->nties, "ties"))
        return 0;
    nt = doc->nties;
    if (si == 0 && !(doc->ties = calloc(nt + 1, sizeof *doc->ties)))
        return tsg_jin_nomem(r);
    st->length = malloc((nt + 1) * sizeof *st->length);
    st->free_length = malloc((nt + 1) * sizeof *st->free_length);
    st->tension = malloc((nt + 1) * sizeof *st->tension);
    if (!st->length || !st->free_length || !st->tension)
        return tsg_jin_nomem(r);
    for (i = 0, c = tsg_jin_first(a); c; i++, c = tsg_jin_next(c)) {
        tsg_jin_place pi = tsg_jin_at_index(&p, i), pe = tsg_jin_at_key(&pi, "nodes");
        rtie *t = &doc->ties[i];
        size_t nd[2];
        if (!read_tie_name(r, &pi, c, si, t) || !read_node_pair(r, &pi, c, doc->nnodes, nd))
            return 0;
        if (si == 0)
            t->node[0] = nd[0], t->node[1] = nd[1];
        else if (nd[0] != t->node[0] || nd[1] != t->node[1])
            return tsg_jin_fail(r, &pe, "expected [%zu, %zu] as in steps[0], got [%zu, %zu]",
                                t->node[0] + 1, t->node[1] + 1, nd[0] + 1, nd[1] + 1);
        if (!read_member_number(r, &pi, c, "length", 0, &st->length[i]) ||
            !read_member_number(r, &pi, c, "free_length", 0, &st->free_length[i]) ||
            !read_member_number(r, &pi, c, "tension", 0, &st->tension[i]))
            return 0;
    }
    return 1;
}

/* The components a support holds: "fix" ["x", "y", "z"] (a subset, each
   once), or RFIX_GIVEN when absent. */
static int read_fix(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                    unsigned *mask)
{
    static const char *const words[3] = { "x", "y", "z" };
    tsg_jin_place p = tsg_jin_at_key(at, "fix");
    const tsg_jin_value *a, *c;
    size_t k;
    *mask = 0;
    if (!read_array(r, at, obj, "fix", 1, "an array of components such as [\"x\", \"z\"]", &a))
        return 0;
    if (!a) {
        *mask = RFIX_GIVEN;
        return 1;
    }
    for (k = 0, c = tsg_jin_first(a); c; k++, c = tsg_jin_next(c)) {
        tsg_jin_place pk = tsg_jin_at_index(&p, k);
        size_t w;
        if (!tsg_jin_word(r, c, &pk, words, 3, &w))
            return 0;
        if (*mask & (1u << w))
            return tsg_jin_fail(r, &pk, "\"%s\" appears twice", words[w]);
        *mask |= 1u << w;
    }
    if (!*mask)
        return tsg_jin_fail(r, &p, "expected at least one component, got an empty list");
    return 1;
}

/* "reactions" ({"node", "fix", "force"} per supported node) or "loads"
   ({"node", "force"} per loaded node), optional, into F (3 nnodes, NaN
   where none; several entries of one node add up).  The reactions of
   state 0 set the supports; a later state's must be at supported nodes. */
static int read_node_forces(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                            const char *key, tsg_render_doc *doc, size_t si, double **F)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const int reactions = strcmp(key, "reactions") == 0;
    const tsg_jin_value *a, *c;
    size_t i, k, nn = doc->nnodes;
    if (!read_array(r, at, v, key, 1, "an array of {\"node\", \"force\"} or null", &a))
        return 0;
    if (!(*F = malloc(3 * nn * sizeof **F)))
        return tsg_jin_nomem(r);
    for (i = 0; i < 3 * nn; i++)
        (*F)[i] = NAN;
    for (i = 0, c = a ? tsg_jin_first(a) : NULL; c; i++, c = tsg_jin_next(c)) {
        tsg_jin_place pi = tsg_jin_at_index(&p, i), pf = tsg_jin_at_key(&pi, "force");
        const tsg_jin_value *f;
        double x[3];
        size_t node;
        if (!tsg_jin_object(r, c, &pi) || !read_node_number(r, &pi, c, nn, &node) ||
            !(f = tsg_jin_require(r, c, &pi, "force")) || !read_nums_or_null(r, f, &pf, 3, x))
            return 0;
        if (reactions && si == 0) {
            unsigned mask;
            if (!read_fix(r, &pi, c, &mask))
                return 0;
            doc->fix[node] |= mask;
        } else if (reactions && !doc->fix[node]) {
            tsg_jin_place pn = tsg_jin_at_key(&pi, "node");
            return tsg_jin_fail(r, &pn, "node %zu has no support in steps[0]", node + 1);
        }
        for (k = 0; k < 3; k++)
            (*F)[3 * node + k] = isnan((*F)[3 * node + k]) ? x[k] : (*F)[3 * node + k] + x[k];
    }
    return 1;
}

int tsg_doc_read_node_state(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                            tsg_render_doc *doc, size_t si)
{
    rstep *st = &doc->steps[si];
    doc->nodes = 1;
    return read_node_rows(r, at, v, doc, si, st) && read_node_struts(r, at, v, doc, si, st) &&
           read_node_ties(r, at, v, doc, si, st) &&
           read_node_forces(r, at, v, "reactions", doc, si, &st->NR) &&
           read_node_forces(r, at, v, "loads", doc, si, &st->NF);
}

void tsg_doc_tie_ends(const tsg_render_doc *doc, const rstep *st, size_t i, const double **p,
                      const double **q)
{
    const rtie *t = &doc->ties[i];
    if (doc->nodes) {
        *p = st->X + 3 * t->node[0], *q = st->X + 3 * t->node[1];
        return;
    }
    *p = t->top[0] ? &st->A[3 * t->strut[0]] : &st->E[3 * t->strut[0]];
    *q = t->top[1] ? &st->A[3 * t->strut[1]] : &st->E[3 * t->strut[1]];
}

/* ----------------------------------------------------- a path document */

int tsg_doc_read_ties(tsg_jin_reader *r, const tsg_jin_value *root, const char *names_key,
                      tsg_render_doc *doc, double **w0)
{
    tsg_jin_place top = tsg_jin_top(), pt = tsg_jin_at_key(&top, names_key),
                  pe = tsg_jin_at_key(&top, "tie_ends"), pw = tsg_jin_at_key(&top, "free_lengths");
    const tsg_jin_value *names = tsg_jin_require(r, root, &top, names_key), *ends, *w, *c, *e;
    size_t i;
    *w0 = NULL;
    if (!names)
        return 0;
    if (!tsg_jin_is_array(names))
        return tsg_jin_expected(r, &pt, "an array of tie names", names);
    doc->nties = tsg_jin_length(names);
    doc->ties = calloc(doc->nties ? doc->nties : 1, sizeof *doc->ties);
    *w0 = malloc((doc->nties ? doc->nties : 1) * sizeof **w0);
    if (!doc->ties || !*w0)
        return tsg_jin_nomem(r);
    if (!tsg_jin_get(r, root, &top, "tie_ends") && r->status == TSG_OK)
        return tsg_jin_fail(r, &top,
                            "missing \"tie_ends\": draw the output of this version's "
                            "tensegrity, which gives the ties' ends");
    ends = tsg_jin_require(r, root, &top, "tie_ends");
    w = ends ? tsg_jin_require(r, root, &top, "free_lengths") : NULL;
    if (!w)
        return 0;
    if (!tsg_jin_is_array(ends) || tsg_jin_length(ends) != doc->nties)
        return tsg_jin_expected(r, &pe, "one pair of strut ends per tie", ends);
    if (!tsg_jin_vector(r, w, &pw, doc->nties, "[free length per tie]", *w0))
        return 0;
    for (i = 0, c = tsg_jin_first(names), e = tsg_jin_first(ends); c;
         i++, c = tsg_jin_next(c), e = tsg_jin_next(e)) {
        tsg_jin_place pn = tsg_jin_at_index(&pt, i), pi = tsg_jin_at_index(&pe, i);
        int k;
        if (!read_string(r, &pn, c, 0, &doc->ties[i].name))
            return 0;
        if (!tsg_jin_is_array(e) || tsg_jin_length(e) != 2)
            return tsg_jin_expected(r, &pi, "two strut ends such as [\"A1\", \"E2\"]", e);
        for (k = 0; k < 2; k++) {
            tsg_jin_place pk = tsg_jin_at_index(&pi, (size_t)k);
            if (!tsg_jin_strut_end(r, k ? tsg_jin_next(tsg_jin_first(e)) : tsg_jin_first(e), &pk,
                                   doc->n, &doc->ties[i].strut[k], &doc->ties[i].top[k]))
                return 0;
        }
    }
    return 1;
}

/* The arrays a state, a point or an equilibrium needs, allocated. */
static int alloc_step(tsg_jin_reader *r, rstep *st, size_t n, size_t nt)
{
    st->E = malloc(3 * n * sizeof *st->E);
    st->A = malloc(3 * n * sizeof *st->A);
    st->length = malloc((nt ? nt : 1) * sizeof *st->length);
    st->free_length = malloc((nt ? nt : 1) * sizeof *st->free_length);
    st->tension = malloc((nt ? nt : 1) * sizeof *st->tension);
    st->status = malloc(sizeof "success");
    if (!st->E || !st->A || !st->length || !st->free_length || !st->tension || !st->status)
        return tsg_jin_nomem(r);
    strcpy(st->status, "success");
    return 1;
}

/* Point si of a path document: a converged state on the path. */
static int read_point(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                      tsg_render_doc *doc, size_t si, const double *w0)
{
    rstep *st = &doc->steps[si];
    size_t n = doc->n, nt = doc->nties;
    tsg_jin_place pl = tsg_jin_at_key(at, "tie_length"), pt = tsg_jin_at_key(at, "tie_tension"),
                  pi = tsg_jin_at_key(at, "index");
    const tsg_jin_value *x;
    long index = -1;
    if (!tsg_jin_is_object(v))
        return tsg_jin_expected(r, at, "an object (a point of the path)", v);
    if (doc->nodes) {
        /* a structure of nodes: the point's node state (its arrays) */
        if (!(st->status = malloc(sizeof "success")))
            return tsg_jin_nomem(r);
        strcpy(st->status, "success");
    } else if (!alloc_step(r, st, n, nt))
        return 0;
    st->converged = 1; /* the path keeps converged points only */
    st->newton3_max = NAN;
    if (!doc->nodes)
        memcpy(st->free_length, w0, nt * sizeof *w0);
    if (!read_member_number(r, at, v, "load_factor", 0, &st->load_factor) ||
        !read_member_number(r, at, v, "pi", 1, &st->pi) ||
        !read_member_number(r, at, v, "residual_max", 1, &st->residual_max) ||
        !read_member_number(r, at, v, "min_eigenvalue", 1, &st->min_eig))
        return 0;
    if (doc->nodes) {
        if (!tsg_doc_read_node_state(r, at, v, doc, si))
            return 0;
    } else {
        if (!tsg_jin_get(r, v, at, "E") && r->status == TSG_OK)
            return tsg_jin_fail(r, at,
                                "missing \"E\": draw the output of this version's "
                                "tensegrity path --json, which gives each point's bases and tops");
        if (!read_points(r, at, v, "E", n, st->E) || !read_points(r, at, v, "A", n, st->A) ||
            !(x = tsg_jin_require(r, v, at, "tie_length")) ||
            !tsg_jin_vector(r, x, &pl, nt, "[length per tie]", st->length) ||
            !(x = tsg_jin_require(r, v, at, "tie_tension")) ||
            !tsg_jin_vector(r, x, &pt, nt, "[tension per tie]", st->tension))
            return 0;
    }
    /* the stability class from the count of negative eigenvalues (null:
       a follower load, no potential) */
    x = tsg_jin_get(r, v, at, "index");
    if (r->status != TSG_OK)
        return 0;
    if (x && !tsg_jin_is_null(x) && !tsg_jin_integer(r, x, &pi, 0, RESULT_MAX_COUNT, "", &index))
        return 0;
    st->stab_index = index < 0 ? 0 : index;
    st->stab = index < 0 ? TSG_DOC_STAB_UNKNOWN : index == 0 ? 0 : 1;
    st->neig = isfinite(st->min_eig) ? 1 : 0;
    return doc->nodes || (read_loads(r, at, v, n, st) && read_reactions(r, at, v, n, st));
}

/* The events of a path as markers at their load factors; events at the
   same load factor (to 1e-9 of the path's span) share one marker, whose
   label names each kind once with its count ("strut contact x3"). */
static int event_markers(tsg_jin_reader *r, const tsg_jin_value *events, tsg_render_doc *doc)
{
    const tsg_jin_value *e, *f;
    double lo = HUGE_VAL, hi = -HUGE_VAL, tol;
    size_t i, k, ne;
    char *done;
    for (i = 0; i < doc->nsteps; i++)
        lo = fmin(lo, doc->steps[i].load_factor), hi = fmax(hi, doc->steps[i].load_factor);
    tol = 1e-9 * fmax(hi - lo, 1e-300);
    if (!events || !tsg_jin_is_array(events))
        return 1;
    ne = tsg_jin_length(events);
    done = calloc(ne ? ne : 1, 1);
    if (!done)
        return tsg_jin_nomem(r);
    for (i = 0, e = tsg_jin_first(events); e; i++, e = tsg_jin_next(e)) {
        const tsg_jin_value *kv = tsg_jin_member(e, "kind"), *lv = tsg_jin_member(e, "load_factor");
        char label[LABEL_MAX];
        size_t used = 0;
        double at;
        if (done[i] || !tsg_jin_is_string(kv) || !tsg_jin_is_number(lv))
            continue;
        at = tsg_jin_number(lv);
        label[0] = '\0';
        /* each kind at this load factor once, in the order of the path */
        for (k = i, f = e; f; k++, f = tsg_jin_next(f)) {
            const tsg_jin_value *kf = tsg_jin_member(f, "kind"),
                                *lf = tsg_jin_member(f, "load_factor");
            size_t count = 0, m;
            const tsg_jin_value *g;
            if (done[k] || !tsg_jin_is_string(kf) || !tsg_jin_is_number(lf) ||
                fabs(tsg_jin_number(lf) - at) > tol)
                continue;
            for (m = k, g = f; g; m++, g = tsg_jin_next(g)) {
                const tsg_jin_value *kg = tsg_jin_member(g, "kind"),
                                    *lg = tsg_jin_member(g, "load_factor");
                if (!done[m] && tsg_jin_is_string(kg) && tsg_jin_is_number(lg) &&
                    fabs(tsg_jin_number(lg) - at) <= tol &&
                    strcmp(tsg_jin_string(kg), tsg_jin_string(kf)) == 0) {
                    done[m] = 1;
                    count++;
                }
            }
            if (used < sizeof label) {
                int w = count > 1 ? snprintf(label + used, sizeof label - used, "%s%s \xC3\x97%zu",
                                             used ? ", " : "", tsg_jin_string(kf), count)
                                  : snprintf(label + used, sizeof label - used, "%s%s",
                                             used ? ", " : "", tsg_jin_string(kf));
                if (w > 0)
                    used += (size_t)w;
            }
        }
        if (add_marker(doc, at, at, TSG_MARK_EVENT, label) != TSG_OK) {
            free(done);
            return tsg_jin_nomem(r);
        }
    }
    free(done);
    return 1;
}

static int read_path_document(tsg_jin_reader *r, const tsg_jin_value *root, tsg_render_doc *doc)
{
    tsg_jin_place top = tsg_jin_top(), pn = tsg_jin_at_key(&top, "struts"),
                  pp = tsg_jin_at_key(&top, "points");
    const tsg_jin_value *points = tsg_jin_member(root, "points"), *s, *x;
    double *w0;
    long n = 0;
    size_t i;
    int ok;
    doc->path = 1;
    if (!(x = tsg_jin_get(r, root, &top, "struts")) && r->status == TSG_OK)
        return tsg_jin_fail(r, &top,
                            "missing \"struts\": draw the output of this version's "
                            "tensegrity path --json, which gives the structure");
    /* a structure of nodes: its points carry the node state's keys, which
       give the structure (tsg_doc_read_node_state); it may have no strut */
    doc->nodes = tsg_jin_is_array(points) && tsg_jin_is_object(tsg_jin_first(points)) &&
                 tsg_jin_member(tsg_jin_first(points), "nodes") != NULL;
    if (!x || !tsg_jin_integer(r, x, &pn, doc->nodes ? 0 : 1, RESULT_MAX_COUNT, "", &n))
        return 0;
    doc->n = (size_t)n;
    if (!tsg_jin_is_array(points) || tsg_jin_length(points) == 0)
        return tsg_jin_expected(r, &pp, "a non-empty array of points", points);
    w0 = NULL;
    ok = doc->nodes ? 1 : tsg_doc_read_ties(r, root, "ties", doc, &w0);
    if (ok) {
        doc->steps = calloc(tsg_jin_length(points), sizeof *doc->steps);
        ok = doc->steps ? 1 : tsg_jin_nomem(r);
    }
    for (i = 0, s = ok ? tsg_jin_first(points) : NULL; s && ok; i++, s = tsg_jin_next(s)) {
        tsg_jin_place p = tsg_jin_at_index(&pp, i);
        doc->nsteps = i + 1;
        ok = read_point(r, &p, s, doc, i, w0);
    }
    free(w0);
    if (ok && doc->nodes && doc->n != (size_t)n)
        return tsg_jin_fail(r, &pn, "expected the points' %zu struts, got %ld", doc->n, n);
    return ok && event_markers(r, tsg_jin_member(root, "events"), doc);
}

/* ------------------------------------------------ a catalogue document */

/* A boolean member key of obj (absent: def). */
static int read_flag(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                     const char *key, int def, int *b)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *v = tsg_jin_get(r, obj, at, key);
    *b = def;
    return r->status == TSG_OK && (!v || tsg_jin_bool(r, v, &p, b));
}

/* A whole number member key of obj (absent or null: def). */
static int read_whole(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *obj,
                      const char *key, long def, long *x)
{
    tsg_jin_place p = tsg_jin_at_key(at, key);
    const tsg_jin_value *v = tsg_jin_get(r, obj, at, key);
    *x = def;
    return r->status == TSG_OK &&
           (!v || tsg_jin_is_null(v) || tsg_jin_integer(r, v, &p, 0, RESULT_MAX_COUNT, "", x));
}

/* Equilibrium si of a catalogue: a state at the catalogue's load factor,
   with what the catalogue says of its validity. */
static int read_equilibrium(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                            tsg_render_doc *doc, size_t si, const double *w0, double lf)
{
    rstep *st = &doc->steps[si];
    rentry *en = &doc->entries[si];
    size_t n = doc->n, nt = doc->nties, k = 0;
    tsg_jin_place pl = tsg_jin_at_key(at, "tie_length"), pt = tsg_jin_at_key(at, "tie_tension"),
                  ps = tsg_jin_at_key(at, "stability"), pp = tsg_jin_at_key(at, "strut_pair"),
                  pq = tsg_jin_at_key(at, "tie_strut_pair");
    const tsg_jin_value *x;
    if (!tsg_jin_is_object(v))
        return tsg_jin_expected(r, at, "an object (an equilibrium)", v);
    if (doc->nodes) {
        /* a structure of nodes: the entry's node state (its arrays) */
        if (!(st->status = malloc(sizeof "success")))
            return tsg_jin_nomem(r);
        strcpy(st->status, "success");
    } else if (!alloc_step(r, st, n, nt))
        return 0;
    st->converged = 1;
    st->load_factor = lf;
    st->newton3_max = NAN;
    if (!doc->nodes)
        memcpy(st->free_length, w0, nt * sizeof *w0);
    st->min_eig = NAN;
    if (!read_member_number(r, at, v, "pi", 1, &st->pi) ||
        !read_member_number(r, at, v, "residual_max", 1, &st->residual_max) ||
        !read_member_number(r, at, v, "newton3_max", 1, &st->newton3_max))
        return 0;
    if (doc->nodes
            ? !tsg_doc_read_node_state(r, at, v, doc, si)
            : !read_points(r, at, v, "E", n, st->E) || !read_points(r, at, v, "A", n, st->A) ||
                  !(x = tsg_jin_require(r, v, at, "tie_length")) ||
                  !tsg_jin_vector(r, x, &pl, nt, "[length per tie]", st->length) ||
                  !(x = tsg_jin_require(r, v, at, "tie_tension")) ||
                  !tsg_jin_vector(r, x, &pt, nt, "[tension per tie]", st->tension))
        return 0;
    if (!(x = tsg_jin_require(r, v, at, "stability")) ||
        !tsg_jin_word(r, x, &ps, tsg_doc_stab_names, TSG_DOC_NSTAB, &k) ||
        !read_whole(r, at, v, "negative_eigenvalues", 0, &st->stab_index))
        return 0;
    st->stab = (int)k;
    en->strut_pair[0] = en->strut_pair[1] = 0;
    if (!read_flag(r, at, v, "valid", 1, &en->valid) ||
        !read_flag(r, at, v, "taut", 1, &en->taut) ||
        !read_flag(r, at, v, "above_ground", 1, &en->above_ground) ||
        !read_flag(r, at, v, "struts_touch", 0, &en->struts_touch) ||
        !read_flag(r, at, v, "tie_through_strut", 0, &en->tie_through) ||
        !read_member_number(r, at, v, "min_tension", 1, &en->min_tension) ||
        !read_member_number(r, at, v, "min_top_z", 1, &en->min_top_z) ||
        !read_member_number(r, at, v, "strut_distance", 1, &en->strut_distance) ||
        !read_member_number(r, at, v, "tie_distance", 1, &en->tie_distance) ||
        !read_whole(r, at, v, "lowest_strut", 0, &en->lowest_strut) ||
        !read_whole(r, at, v, "starts", 0, &en->starts))
        return 0;
    x = tsg_jin_get(r, v, at, "min_tension_tie");
    if (r->status != TSG_OK || (x && !read_string(r, &pt, x, 1, &en->min_tension_tie)))
        return 0;
    x = tsg_jin_get(r, v, at, "strut_pair");
    if (r->status != TSG_OK)
        return 0;
    if (x && tsg_jin_is_array(x) && tsg_jin_length(x) == 2) {
        tsg_jin_place p0 = tsg_jin_at_index(&pp, 0), p1 = tsg_jin_at_index(&pp, 1);
        if (!tsg_jin_integer(r, tsg_jin_first(x), &p0, 1, RESULT_MAX_COUNT, "",
                             &en->strut_pair[0]) ||
            !tsg_jin_integer(r, tsg_jin_next(tsg_jin_first(x)), &p1, 1, RESULT_MAX_COUNT, "",
                             &en->strut_pair[1]))
            return 0;
    }
    x = tsg_jin_get(r, v, at, "tie_strut_pair");
    if (r->status != TSG_OK)
        return 0;
    en->tie_strut = 0;
    if (x && tsg_jin_is_array(x) && tsg_jin_length(x) == 2) {
        tsg_jin_place p0 = tsg_jin_at_index(&pq, 0), p1 = tsg_jin_at_index(&pq, 1);
        if (!read_string(r, &p0, tsg_jin_first(x), 1, &en->tie_strut_tie) ||
            !tsg_jin_integer(r, tsg_jin_next(tsg_jin_first(x)), &p1, 1, RESULT_MAX_COUNT, "",
                             &en->tie_strut))
            return 0;
    }
    return 1;
}

static int read_catalogue_document(tsg_jin_reader *r, const tsg_jin_value *root,
                                   tsg_render_doc *doc)
{
    tsg_jin_place top = tsg_jin_top(), pn = tsg_jin_at_key(&top, "struts"),
                  pe = tsg_jin_at_key(&top, "equilibria");
    const tsg_jin_value *eq = tsg_jin_member(root, "equilibria"), *s, *x;
    double *w0 = NULL, lf = 1;
    long n = 0;
    size_t i, count;
    int ok;
    /* a structure of nodes: its equilibria carry the node state's keys,
       which give the structure (tsg_doc_read_node_state) */
    doc->nodes =
        tsg_jin_is_object(tsg_jin_first(eq)) && tsg_jin_member(tsg_jin_first(eq), "nodes") != NULL;
    if (!(x = tsg_jin_require(r, root, &top, "struts")) ||
        !tsg_jin_integer(r, x, &pn, doc->nodes ? 0 : 1, RESULT_MAX_COUNT, "", &n) ||
        !read_member_number(r, &top, root, "load_factor", 1, &lf))
        return 0;
    if (!isfinite(lf))
        lf = 1;
    doc->n = (size_t)n;
    count = tsg_jin_length(eq);
    ok = doc->nodes ? 1 : tsg_doc_read_ties(r, root, "tie_names", doc, &w0);
    if (ok) {
        doc->steps = calloc(count ? count : 1, sizeof *doc->steps);
        doc->entries = calloc(count ? count : 1, sizeof *doc->entries);
        ok = doc->steps && doc->entries ? 1 : tsg_jin_nomem(r);
    }
    for (i = 0, s = ok ? tsg_jin_first(eq) : NULL; s && ok; i++, s = tsg_jin_next(s)) {
        tsg_jin_place p = tsg_jin_at_index(&pe, i);
        doc->nsteps = i + 1;
        ok = read_equilibrium(r, &p, s, doc, i, w0, lf);
    }
    free(w0);
    if (ok && doc->nodes && doc->n != (size_t)n)
        return tsg_jin_fail(r, &pn, "expected the equilibria's %zu struts, got %ld", doc->n, n);
    return ok;
}

/* The result's "units" {"length", "force"}, if given, into the document. */
static int read_units(tsg_jin_reader *r, const tsg_jin_value *root, tsg_render_doc *doc)
{
    tsg_jin_place top = tsg_jin_top(), pu = tsg_jin_at_key(&top, "units");
    const tsg_jin_value *u = tsg_jin_get(r, root, &top, "units");
    if (r->status != TSG_OK)
        return 0;
    if (!u || tsg_jin_is_null(u))
        return 1;
    if (!tsg_jin_is_object(u))
        return tsg_jin_expected(r, &pu, "an object {\"length\", \"force\"} or null", u);
    return read_member_string(r, &pu, u, "length", 0, &doc->unit_length) &&
           read_member_string(r, &pu, u, "force", 0, &doc->unit_force);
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
        if (add_marker(doc, a->load_factor, b->load_factor, TSG_MARK_STABILITY, label) != TSG_OK)
            return tsg_jin_nomem(r);
    }
    return 1;
}

/* The interpreter of tsg_jin_read: the parsed result document into
   *(tsg_render_doc **)out. */
static int read_document(tsg_jin_reader *r, const tsg_jin_value *root, const void *arg, void *out)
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
    if (r->status == TSG_OK && !tsg_jin_is_array(steps) &&
        (tsg_jin_get(r, root, &top, "prism") || tsg_jin_get(r, root, &top, "loads") ||
         tsg_jin_is_array(tsg_jin_get(r, root, &top, "struts"))))
        return tsg_jin_fail(r, &top,
                            "this is a problem file, not a result: draw the output of "
                            "tensegrity solve FILE --json (or use solve FILE --render DIR)");
    doc = calloc(1, sizeof *doc);
    if (!doc)
        return tsg_jin_nomem(r);
    if (!read_units(r, root, doc))
        goto fail;
    if (!steps && tsg_jin_is_array(tsg_jin_member(root, "equilibria"))) {
        if (!read_member_string(r, &top, root, "source", 1, &doc->source) ||
            !read_member_string(r, &top, root, "method", 1, &doc->method) ||
            !read_catalogue_document(r, root, doc))
            goto fail;
        *(tsg_render_doc **)out = doc;
        return 1;
    }
    if (!steps && tsg_jin_is_array(tsg_jin_member(root, "points"))) {
        if (!read_member_string(r, &top, root, "source", 1, &doc->source) ||
            !read_member_string(r, &top, root, "status", 1, &doc->status) ||
            !read_member_string(r, &top, root, "message", 1, &doc->message) ||
            !read_path_document(r, root, doc) || !stability_markers(r, doc))
            goto fail;
        *(tsg_render_doc **)out = doc;
        return 1;
    }
    if (!read_member_string(r, &top, root, "source", 1, &doc->source) ||
        !read_member_string(r, &top, root, "description", 1, &doc->description) ||
        !read_member_string(r, &top, root, "status", 1, &doc->status) ||
        !read_member_string(r, &top, root, "message", 1, &doc->message) ||
        !read_member_string(r, &top, root, "method", 1, &doc->method))
        goto fail;
    /* a structure of nodes: its states give its nodes (docs/output.md),
       and it may have no strut */
    doc->nodes = tsg_jin_is_array(steps) && tsg_jin_is_object(tsg_jin_first(steps)) &&
                 tsg_jin_member(tsg_jin_first(steps), "nodes") != NULL;
    if (!(x = tsg_jin_require(r, root, &top, "struts")) ||
        !tsg_jin_integer(r, x, &pn, doc->nodes ? 0 : 1, RESULT_MAX_COUNT, "", &n) ||
        !(x = tsg_jin_require(r, root, &top, "ties_count")) ||
        !tsg_jin_integer(r, x, &pt, 0, RESULT_MAX_COUNT, "", &nt))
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
    /* a structure of nodes: the ties of state 0 (tsg_doc_read_node_state) */
    doc->ties = doc->nodes ? NULL : calloc(doc->nties ? doc->nties : 1, sizeof *doc->ties);
    doc->steps = calloc(tsg_jin_length(steps), sizeof *doc->steps);
    if ((!doc->nodes && !doc->ties) || !doc->steps) {
        tsg_jin_nomem(r);
        goto fail;
    }
    for (i = 0, s = tsg_jin_first(steps); s; i++, s = tsg_jin_next(s)) {
        tsg_jin_place p = tsg_jin_at_index(&ps, i);
        doc->nsteps = i + 1; /* so that tsg_render_free() frees step i */
        if (!read_step(r, &p, s, doc, i))
            goto fail;
    }
    if (doc->nodes && (doc->n != (size_t)n || doc->nties != (size_t)nt)) {
        tsg_jin_fail(r, &top,
                     "\"struts\" %ld and \"ties_count\" %ld, but the states have %zu "
                     "struts and %zu ties",
                     n, nt, doc->n, doc->nties);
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
                              char *message, size_t msglen)
{
    tsg_jin_source src;
    if (out)
        *out = NULL;
    memset(&src, 0, sizeof src);
    src.from_stream = from_stream, src.in = in, src.text = text, src.len = len;
    src.name = name, src.default_name = READ_DEFAULT_NAME, src.what = "document";
    src.max_bytes = max_bytes, src.max_count = RESULT_MAX_COUNT;
    return tsg_jin_read(&src, read_document, NULL, out, message, msglen);
}

tsg_status tsg_render_read_string(const char *text, size_t len, const char *name,
                                  tsg_render_doc **out, char *message, size_t msglen)
{
    return read_result(0, NULL, text, len, name, SIZE_MAX, out, message, msglen);
}

tsg_status tsg_render_read_limited(FILE *in, const char *name, size_t max_bytes,
                                   tsg_render_doc **out, char *message, size_t msglen)
{
    return read_result(1, in, NULL, 0, name, max_bytes, out, message, msglen);
}

tsg_status tsg_render_read(FILE *in, const char *name, tsg_render_doc **out, char *message,
                           size_t msglen)
{
    return tsg_render_read_limited(in, name, TSG_RENDER_MAX_BYTES, out, message, msglen);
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

double tsg_doc_max_force(const tsg_render_doc *doc)
{
    double m = 0;
    size_t s, j;
    for (s = 0; s < doc->nsteps && doc->nodes; s++)
        for (j = 0; j < doc->nnodes; j++) {
            const rstep *st = &doc->steps[s];
            if (isfinite(st->NF[3 * j]))
                m = fmax(m, hypot(hypot(st->NF[3 * j], st->NF[3 * j + 1]), st->NF[3 * j + 2]));
            if (isfinite(st->NR[3 * j]))
                m = fmax(m, hypot(hypot(st->NR[3 * j], st->NR[3 * j + 1]), st->NR[3 * j + 2]));
        }
    for (s = 0; s < doc->nsteps && !doc->nodes; s++)
        for (j = 0; j < doc->n; j++) {
            const rstep *st = &doc->steps[s];
            if (st->F)
                m = fmax(m, hypot(hypot(st->F[3 * j], st->F[3 * j + 1]), st->F[3 * j + 2]));
            if (st->R && isfinite(st->R[3 * j]))
                m = fmax(m, hypot(hypot(st->R[3 * j], st->R[3 * j + 1]), st->R[3 * j + 2]));
        }
    return m;
}

void tsg_doc_axis_label(const tsg_render_doc *doc, char *buf, size_t len, const char *label,
                        int dim)
{
    if (!doc->unit_length || !doc->unit_force || dim < 1 || dim > 3)
        snprintf(buf, len, "%s", label);
    else if (dim == 1)
        snprintf(buf, len, "%s [%s]", label, doc->unit_length);
    else if (dim == 2)
        snprintf(buf, len, "%s [%s]", label, doc->unit_force);
    else
        snprintf(buf, len, "%s [%s %s]", label, doc->unit_force, doc->unit_length);
}

void tsg_doc_floor(const tsg_render_doc *doc, tsg_doc_floor_rect *f)
{
    double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL, span, pad;
    size_t s, j;
    double zmin = HUGE_VAL, zmax = -HUGE_VAL;
    for (s = 0; s < doc->nsteps; s++) {
        /* every base and top, or every node of a structure of nodes */
        const size_t np = doc->nodes ? doc->nnodes : 2 * doc->n;
        for (j = 0; j < np; j++) {
            const double *e = doc->nodes ? &doc->steps[s].X[3 * j]
                              : j % 2    ? &doc->steps[s].A[3 * (j / 2)]
                                         : &doc->steps[s].E[3 * (j / 2)];
            xmin = fmin(xmin, e[0]), xmax = fmax(xmax, e[0]);
            ymin = fmin(ymin, e[1]), ymax = fmax(ymax, e[1]);
            zmin = fmin(zmin, e[2]), zmax = fmax(zmax, e[2]);
        }
    }
    span = fmax(xmax - xmin, ymax - ymin);
    if (!(span > 0)) {
        /* one point, or points on a vertical line: use the height and
           the distance from the floor as the size */
        double z = doc->nodes ? fmax(zmax - zmin, fmax(fabs(zmin), fabs(zmax)))
                              : fabs(doc->steps[0].A[2]) + fabs(doc->steps[0].E[2]);
        span = z > 0 ? z : 1;
    }
    pad = 0.12 * span;
    f->grid = tsg_svg_nice_step(span + 2 * pad, 6);
    f->x0 = floor((xmin - pad) / f->grid) * f->grid;
    f->x1 = ceil((xmax + pad) / f->grid) * f->grid;
    f->y0 = floor((ymin - pad) / f->grid) * f->grid;
    f->y1 = ceil((ymax + pad) / f->grid) * f->grid;
}
