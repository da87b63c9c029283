/* SPDX-License-Identifier: MIT */
/* Problem files: reads the JSON problem format of docs/problem-format.md into
   a tsg_problem, on the JSON input toolkit (src/io/json_in.h).  This file and
   the rewrite of explore --write-start (src/io/rewrite.c) are the only ones
   that know that format. */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tsg_energy.h"
#include "core/options_impl.h"
#include "io/json_in.h"
#include "io/read_impl.h"
#include "tsg_io.h"

/* Name used in messages when the caller gives none. */
#define READ_DEFAULT_NAME "(input)"

static const double RAD_PER_DEG = 3.14159265358979323846264338327950288 / 180.0;

/* ------------------------------------------------------------------------ */
/* The structure                                                             */

static const char *const prism_keys[] = { "n", "strut_length", "top", "bottom", "lateral" };
static const char *const family_keys[] = { "k", "free_length" };
static const char *const strut_keys[] = { "length" };
static const char *const tie_keys[] = { "name", "ends", "k", "free_length", "kind" };

/* Maps the status of a library call made while building the problem. */
static int library(tsg_jin_reader *r, const tsg_jin_place *at, tsg_status st)
{
    if (st == TSG_OK)
        return 1;
    if (st == TSG_ENOMEM)
        return tsg_jin_nomem(r);
    return tsg_jin_fail(r, at, "rejected by the model (%s)", tsg_strerror(st));
}

/* A tie model: "spring" (the thesis' linear spring) or "cable" (tension only). */
static int read_tie_kind(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         tsg_tie_kind *kind)
{
    static const char *const words[] = { "spring", "cable" };
    size_t k = 0;
    if (!tsg_jin_word(r, v, at, words, 2, &k))
        return 0;
    *kind = k ? TSG_TIE_CABLE : TSG_TIE_SPRING;
    return 1;
}

/* "units": {"length": NAME, "force": NAME}, both given.  A name is 1 to
   UNIT_MAX bytes of text without spaces, control characters, commas,
   quotes, brackets or < > &, so that it can stand in a CSV header, an axis
   label and the report as it is. */
#define UNIT_MAX 16
static const char *const unit_keys[] = { "length", "force" };

static int read_units(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_problem *problem)
{
    size_t k;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(unit_keys)))
        return 0;
    for (k = 0; k < 2; k++) {
        tsg_jin_place p = tsg_jin_at_key(at, unit_keys[k]);
        const tsg_jin_value *u = tsg_jin_require(r, v, at, unit_keys[k]);
        const char *name, *c;
        size_t len;
        if (!u || !tsg_jin_text(r, u, &p, &name))
            return 0;
        len = strlen(name);
        for (c = name;
             *c && !((unsigned char)*c <= ' ' || *c == 0x7f || strchr(",;\"'[](){}<>&\\", *c)); c++)
            ;
        if (len == 0 || len > UNIT_MAX || *c) {
            char got[TSG_JIN_VALUE_TEXT];
            tsg_jin_describe(u, got, sizeof got);
            return tsg_jin_fail(r, &p,
                                "expected a unit name such as \"%s\" (1 to %d characters, "
                                "no spaces, commas, quotes, brackets or < > &), got %s",
                                k ? "N" : "mm", UNIT_MAX, got);
        }
        if (!library(r, &p,
                     tsg_problem_set_unit(problem, k ? TSG_UNIT_FORCE : TSG_UNIT_LENGTH, name)))
            return 0;
    }
    return 1;
}

/* Stiffness and free length of one tie family of a prism. */
static int read_family(tsg_jin_reader *r, const tsg_jin_value *prism, const tsg_jin_place *at,
                       const char *key, double *k, double *w)
{
    tsg_jin_place p = tsg_jin_at_key(at, key), pk = tsg_jin_at_key(&p, "k"),
                  pw = tsg_jin_at_key(&p, "free_length");
    const tsg_jin_value *v = tsg_jin_require(r, prism, at, key), *vk, *vw;
    if (!v || !tsg_jin_object(r, v, &p) || !tsg_jin_keys(r, v, &p, TSG_JIN_KEYS(family_keys)))
        return 0;
    vk = tsg_jin_require(r, v, &p, "k");
    vw = vk ? tsg_jin_require(r, v, &p, "free_length") : NULL;
    return vw && tsg_jin_real(r, vk, &pk, TSG_JIN_POSITIVE, k) &&
           tsg_jin_real(r, vw, &pw, TSG_JIN_NONNEGATIVE, w);
}

static int read_prism(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_model **model)
{
    tsg_jin_place pn = tsg_jin_at_key(at, "n"), pl = tsg_jin_at_key(at, "strut_length");
    const tsg_jin_value *vn, *vl;
    tsg_prism prism;
    long n = 0;
    memset(&prism, 0, sizeof prism);
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(prism_keys)))
        return 0;
    if (!(vn = tsg_jin_require(r, v, at, "n")) ||
        !tsg_jin_count(r, vn, &pn, 3, " (an anti-prism has at least 3 struts)", &n))
        return 0;
    prism.n = (size_t)n;
    if (!(vl = tsg_jin_require(r, v, at, "strut_length")) ||
        !tsg_jin_real(r, vl, &pl, TSG_JIN_POSITIVE, &prism.strut_length))
        return 0;
    if (!read_family(r, v, at, "top", &prism.k_top, &prism.free_top) ||
        !read_family(r, v, at, "bottom", &prism.k_bottom, &prism.free_bottom) ||
        !read_family(r, v, at, "lateral", &prism.k_lateral, &prism.free_lateral))
        return 0;
    return library(r, at, tsg_model_from_prism(&prism, model));
}

static int read_struts(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       tsg_model **model)
{
    const tsg_jin_value *e;
    size_t n, j = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "an array of struts", v);
    n = tsg_jin_length(v);
    if (n == 0)
        return tsg_jin_fail(r, at, "expected at least one strut, got an empty list");
    if (!tsg_jin_within_count(r, v, at, "struts"))
        return 0;
    *model = tsg_model_alloc(n);
    if (!*model)
        return tsg_jin_nomem(r);
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), j++) {
        tsg_jin_place p = tsg_jin_at_index(at, j), pl = tsg_jin_at_key(&p, "length");
        const tsg_jin_value *vl;
        double length = 0;
        if (!tsg_jin_object(r, e, &p) || !tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(strut_keys)) ||
            !(vl = tsg_jin_require(r, e, &p, "length")) ||
            !tsg_jin_real(r, vl, &pl, TSG_JIN_POSITIVE, &length) ||
            !library(r, &pl, tsg_model_set_length(*model, j, length)))
            return 0;
    }
    return 1;
}

/* A strut end in the thesis' notation (tsg_jin_strut_end). */
static int read_end(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    size_t nstruts, size_t *strut, tsg_end *end)
{
    int top = 0;
    if (!tsg_jin_strut_end(r, v, at, nstruts, strut, &top))
        return 0;
    *end = top ? TSG_TOP : TSG_BASE;
    return 1;
}

/* A tie name is printed in reports and CSV files: 1 to 15 printable ASCII
   characters other than space, comma, double quote and backslash. */
static int name_char(unsigned char c)
{
    return c > ' ' && c < 0x7F && c != ',' && c != '"' && c != '\\';
}

static int read_tie_name(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         char name[16])
{
    const char *s = NULL;
    size_t i, len;
    if (!tsg_jin_text(r, v, at, &s))
        return 0;
    len = strlen(s);
    if (len == 0 || len >= 16)
        return tsg_jin_expected(r, at, "a name of 1 to 15 characters", v);
    for (i = 0; i < len; i++)
        if (!name_char((unsigned char)s[i]))
            return tsg_jin_expected(r, at,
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
static int check_tie_names(tsg_jin_reader *r, const tsg_model *m, size_t first_item,
                           const unsigned char *named, const tsg_jin_place *ties)
{
    size_t n = tsg_model_nties(m), i, dup = n, orig = 0;
    tie_name *t;
    char by[TSG_JIN_VALUE_TEXT];
    if (n < 2)
        return 1;
    t = malloc(n * sizeof *t);
    if (!t)
        return tsg_jin_nomem(r);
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
        tsg_jin_place p = tsg_jin_at_index(ties, t[dup].item), pn = tsg_jin_at_key(&p, "name");
        if (t[orig].item == (size_t)-1)
            snprintf(by, sizeof by, "a tie of the prism");
        else
            snprintf(by, sizeof by, "ties[%zu]", t[orig].item);
        if (t[dup].named)
            tsg_jin_fail(r, &pn, "the name \"%s\" is already used by %s", t[dup].name, by);
        else
            tsg_jin_fail(r, &p,
                         "the default name \"%s\" is already used by %s; give this tie a "
                         "\"name\"",
                         t[dup].name, by);
    }
    free(t);
    return dup == n;
}

static int read_ties(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     tsg_model *m, tsg_tie_kind default_kind)
{
    size_t nstruts = tsg_model_nstruts(m), first = tsg_model_nties(m), i = 0;
    const tsg_jin_value *e;
    unsigned char *named;
    int ok = 1;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "an array of ties", v);
    if (!tsg_jin_within_count(r, v, at, "ties"))
        return 0;
    named = calloc(tsg_jin_length(v) + 1, 1);
    if (!named)
        return tsg_jin_nomem(r);
    for (e = tsg_jin_first(v); e && ok; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i), pe = tsg_jin_at_key(&p, "ends"),
                      pk = tsg_jin_at_key(&p, "k"), pw = tsg_jin_at_key(&p, "free_length"),
                      pn = tsg_jin_at_key(&p, "name"), p0, p1;
        const tsg_jin_value *ends = NULL, *vk = NULL, *vw = NULL, *vn;
        tsg_tie tie;
        memset(&tie, 0, sizeof tie);
        ok = tsg_jin_object(r, e, &p) && tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(tie_keys)) &&
             (ends = tsg_jin_require(r, e, &p, "ends")) && (vk = tsg_jin_require(r, e, &p, "k")) &&
             (vw = tsg_jin_require(r, e, &p, "free_length"));
        if (!ok)
            break;
        if ((vn = tsg_jin_member(e, "name")) != NULL) {
            ok = read_tie_name(r, vn, &pn, tie.name);
            named[i] = 1;
        } else {
            snprintf(tie.name, sizeof tie.name, "tie%zu", i + 1);
        }
        if (ok && (!tsg_jin_is_array(ends) || tsg_jin_length(ends) != 2)) {
            if (tsg_jin_is_array(ends))
                ok = tsg_jin_fail(r, &pe,
                                  "expected 2 strut ends such as [\"A1\", \"E2\"], got an "
                                  "array of %zu",
                                  tsg_jin_length(ends));
            else
                ok = tsg_jin_expected(r, &pe, "2 strut ends such as [\"A1\", \"E2\"]", ends);
        }
        p0 = tsg_jin_at_index(&pe, 0), p1 = tsg_jin_at_index(&pe, 1);
        ok = ok && read_end(r, tsg_jin_first(ends), &p0, nstruts, &tie.strut1, &tie.end1) &&
             read_end(r, tsg_jin_next(tsg_jin_first(ends)), &p1, nstruts, &tie.strut2, &tie.end2);
        if (ok && tie.strut1 == tie.strut2 && tie.end1 == tie.end2)
            ok = tsg_jin_fail(r, &pe, "a tie cannot join a point (%c%zu) to itself",
                              tie.end1 == TSG_TOP ? 'A' : 'E', tie.strut1 + 1);
        tie.kind = default_kind;
        if (ok && tsg_jin_member(e, "kind")) {
            tsg_jin_place pkd = tsg_jin_at_key(&p, "kind");
            ok = read_tie_kind(r, tsg_jin_member(e, "kind"), &pkd, &tie.kind);
        }
        ok = ok && tsg_jin_real(r, vk, &pk, TSG_JIN_POSITIVE, &tie.k) &&
             tsg_jin_real(r, vw, &pw, TSG_JIN_NONNEGATIVE, &tie.free_length) &&
             library(r, &p, tsg_model_add_tie(m, &tie));
    }
    ok = ok && check_tie_names(r, m, first, named, at);
    free(named);
    return ok;
}

/* ------------------------------------------------------------------------ */
/* Loads and fixed coordinates                                               */

static const char *const load_keys[] = { "strut",      "force",       "at",
                                         "moment_eps", "moment_beta", "turning_force" };
static const char *const turning_keys[] = { "magnitude", "offset_deg", "reference", "follow" };
static const char *const fixed_keys[] = { "strut", "coords" };

static const struct {
    const char *key;
    unsigned mask;
} coord_names[] = {
    { "a", TSG_FIX_A }, { "b", TSG_FIX_B }, { "eps", TSG_FIX_EPS }, { "beta", TSG_FIX_BETA }
};

/* A strut number (from 1) or "all": the 0-based struts [*first, *last). */
static int read_struts_selected(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                                size_t nstruts, size_t *first, size_t *last)
{
    if (tsg_jin_is_string(v) && strcmp(tsg_jin_string(v), "all") == 0) {
        *first = 0, *last = nstruts;
        return 1;
    }
    if (tsg_jin_is_number(v) && isfinite(tsg_jin_number(v)) &&
        floor(tsg_jin_number(v)) == tsg_jin_number(v)) {
        double d = tsg_jin_number(v);
        if (d < 1 || d > (double)nstruts) {
            char which[TSG_JIN_VALUE_TEXT];
            tsg_jin_number_text(d, which, sizeof which);
            return tsg_jin_no_strut(r, at, which, nstruts);
        }
        *first = (size_t)d - 1, *last = (size_t)d;
        return 1;
    }
    {
        char expected[TSG_JIN_VALUE_TEXT];
        snprintf(expected, sizeof expected, "a strut number (1 to %zu) or \"all\"", nstruts);
        return tsg_jin_expected(r, at, expected, v);
    }
}

/* One of two words: *first = 1 for `one`, 0 for `other`; anything else is
   an error naming both. */
static int read_either(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       const char *one, const char *other, int *first)
{
    const char *const words[2] = { one, other };
    size_t k = 0;
    if (!tsg_jin_word(r, v, at, words, 2, &k))
        return 0;
    *first = k == 0;
    return 1;
}

int tsg_read_turning(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     tsg_load *load)
{
    tsg_jin_place pm = tsg_jin_at_key(at, "magnitude"), po = tsg_jin_at_key(at, "offset_deg"),
                  pr = tsg_jin_at_key(at, "reference"), pf = tsg_jin_at_key(at, "follow");
    const tsg_jin_value *vm, *vo, *vr, *vf;
    double degrees = 0;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(turning_keys)) ||
        !(vm = tsg_jin_require(r, v, at, "magnitude")) ||
        !(vo = tsg_jin_require(r, v, at, "offset_deg")) ||
        !tsg_jin_real(r, vm, &pm, TSG_JIN_ANY, &load->magnitude) ||
        !tsg_jin_real(r, vo, &po, TSG_JIN_ANY, &degrees))
        return 0;
    load->kind = TSG_LOAD_TURNING;
    load->offset = degrees * RAD_PER_DEG;
    load->reference = TSG_TOP;
    load->follow = TSG_FOLLOW_STEPS;
    if ((vr = tsg_jin_member(v, "reference")) != NULL) {
        int top;
        if (!read_either(r, vr, &pr, "top", "base", &top))
            return 0;
        load->reference = top ? TSG_TOP : TSG_BASE;
    }
    if ((vf = tsg_jin_member(v, "follow")) != NULL) {
        int steps;
        if (!read_either(r, vf, &pf, "steps", "continuous", &steps))
            return 0;
        load->follow = steps ? TSG_FOLLOW_STEPS : TSG_FOLLOW_CONTINUOUS;
    }
    return 1;
}

int tsg_read_strut_load_fields(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                               tsg_load *load, int *has_at, double *at_value)
{
    tsg_jin_place pf = tsg_jin_at_key(at, "force"), pa = tsg_jin_at_key(at, "at"),
                  pt = tsg_jin_at_key(at, "turning_force"), pme = tsg_jin_at_key(at, "moment_eps"),
                  pmb = tsg_jin_at_key(at, "moment_beta");
    const tsg_jin_value *vf = tsg_jin_member(v, "force"), *va = tsg_jin_member(v, "at"),
                        *vt = tsg_jin_member(v, "turning_force"),
                        *vme = tsg_jin_member(v, "moment_eps"),
                        *vmb = tsg_jin_member(v, "moment_beta");
    *has_at = va != NULL;
    if (!vf && !vt && !vme && !vmb)
        return tsg_jin_fail(r, at,
                            "empty load: give \"force\", \"turning_force\", \"moment_eps\" "
                            "or \"moment_beta\"");
    if (vf && vt)
        return tsg_jin_fail(r, at, "\"force\" and \"turning_force\" cannot both be given");
    if ((vf && !tsg_jin_vector(r, vf, &pf, 3, "[Fx, Fy, Fz]", load->force)) ||
        (vt && !tsg_read_turning(r, vt, &pt, load)) ||
        (va && !tsg_jin_real(r, va, &pa, TSG_JIN_NONNEGATIVE, at_value)) ||
        (vme && !tsg_jin_real(r, vme, &pme, TSG_JIN_ANY, &load->moment_eps)) ||
        (vmb && !tsg_jin_real(r, vmb, &pmb, TSG_JIN_ANY, &load->moment_beta)))
        return 0;
    return 1;
}

static int read_load(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     tsg_model *m)
{
    tsg_jin_place ps = tsg_jin_at_key(at, "strut"), pa = tsg_jin_at_key(at, "at");
    const tsg_jin_value *vs;
    size_t first, last, j;
    double at_value = 0;
    int has_at;
    tsg_load load;
    memset(&load, 0, sizeof load);
    load.kind = TSG_LOAD_DEAD;
    load.reference = TSG_TOP;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(load_keys)) ||
        !(vs = tsg_jin_require(r, v, at, "strut")) ||
        !read_struts_selected(r, vs, &ps, tsg_model_nstruts(m), &first, &last))
        return 0;
    if (!tsg_read_strut_load_fields(r, v, at, &load, &has_at, &at_value))
        return 0;
    for (j = first; j < last; j++) {
        double length = tsg_model_length(m, j);
        load.strut = j;
        load.at = has_at ? at_value : length;
        if (load.at > length) {
            char got[TSG_JIN_VALUE_TEXT], max[TSG_JIN_VALUE_TEXT];
            tsg_jin_number_text(load.at, got, sizeof got);
            tsg_jin_number_text(length, max, sizeof max);
            return tsg_jin_fail(r, &pa,
                                "expected a distance from the base from 0 to %s (the length "
                                "of strut %zu), got %s",
                                max, j + 1, got);
        }
        if (!library(r, at, tsg_model_add_load(m, &load)))
            return 0;
    }
    return 1;
}

static int read_loads(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_model *m)
{
    const tsg_jin_value *e;
    size_t i = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "an array of loads", v);
    if (!tsg_jin_within_count(r, v, at, "loads"))
        return 0;
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!read_load(r, e, &p, m))
            return 0;
    }
    return 1;
}

static int read_coords(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       unsigned *mask)
{
    static const char expected[] = "a coordinate name (\"a\", \"b\", \"eps\" or \"beta\")";
    const tsg_jin_value *e;
    size_t i = 0, c;
    *mask = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(
            r, at, "an array of coordinate names (\"a\", \"b\", \"eps\", \"beta\")", v);
    if (!tsg_jin_first(v))
        return tsg_jin_fail(r, at,
                            "expected at least one of \"a\", \"b\", \"eps\", \"beta\", got an "
                            "empty list");
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        char got[TSG_JIN_VALUE_TEXT];
        if (!tsg_jin_is_string(e))
            return tsg_jin_expected(r, &p, expected, e);
        c = tsg_jin_key_find(tsg_jin_string(e), TSG_JIN_KEYS(coord_names));
        tsg_jin_quote(tsg_jin_string(e), got, sizeof got);
        if (c == sizeof coord_names / sizeof coord_names[0])
            return tsg_jin_fail(r, &p,
                                "unknown coordinate %s (expected \"a\", \"b\", \"eps\" or "
                                "\"beta\")",
                                got);
        if (*mask & coord_names[c].mask)
            return tsg_jin_fail(r, &p, "coordinate %s is listed twice", got);
        *mask |= coord_names[c].mask;
    }
    return 1;
}

static int read_fixed(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_model *m)
{
    const tsg_jin_value *e;
    size_t i = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "an array of fixed coordinates", v);
    if (!tsg_jin_within_count(r, v, at, "entries"))
        return 0;
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i), ps = tsg_jin_at_key(&p, "strut"),
                      pc = tsg_jin_at_key(&p, "coords");
        const tsg_jin_value *vs, *vc;
        size_t first, last, j;
        unsigned mask;
        if (!tsg_jin_object(r, e, &p) || !tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(fixed_keys)) ||
            !(vs = tsg_jin_require(r, e, &p, "strut")) ||
            !(vc = tsg_jin_require(r, e, &p, "coords")) ||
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
static int read_range(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      double *lo, double *hi)
{
    const tsg_jin_value *e;
    double x[2];
    size_t i = 0;
    if (!tsg_jin_is_array(v) || tsg_jin_length(v) != 2)
        return tsg_jin_expected(r, at, "[min, max] (null for an open side)", v);
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (tsg_jin_is_null(e))
            x[i] = i ? HUGE_VAL : -HUGE_VAL;
        else if (!tsg_jin_real(r, e, &p, TSG_JIN_ANY, &x[i]))
            return 0;
    }
    if (x[0] > x[1])
        return tsg_jin_fail(r, at, "the slot's min %.6g is above its max %.6g", x[0], x[1]);
    *lo = x[0], *hi = x[1];
    return 1;
}

static int read_slots(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_model *m)
{
    const tsg_jin_value *e;
    size_t i = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "an array of slots", v);
    if (!tsg_jin_within_count(r, v, at, "slots"))
        return 0;
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i), ps = tsg_jin_at_key(&p, "strut"),
                      pa = tsg_jin_at_key(&p, "a"), pb = tsg_jin_at_key(&p, "b");
        const tsg_jin_value *vs, *va, *vb;
        double amin = -HUGE_VAL, amax = HUGE_VAL, bmin = -HUGE_VAL, bmax = HUGE_VAL;
        size_t first, last, j;
        if (!tsg_jin_object(r, e, &p) || !tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(slot_keys)) ||
            !(vs = tsg_jin_require(r, e, &p, "strut")) ||
            !read_struts_selected(r, vs, &ps, tsg_model_nstruts(m), &first, &last))
            return 0;
        va = tsg_jin_member(e, "a"), vb = tsg_jin_member(e, "b");
        if (!va && !vb)
            return tsg_jin_fail(r, &p, "a slot needs \"a\" or \"b\" (or both)");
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
static int read_option(tsg_jin_reader *r, const tsg_option_spec *o, const tsg_jin_value *v,
                       const tsg_jin_place *at, tsg_options *opts)
{
    char *field = (char *)opts + o->offset, got[TSG_JIN_VALUE_TEXT], range[TSG_JIN_VALUE_TEXT];
    switch (o->type) {
    case TSG_OPT_REAL:
        if (tsg_jin_is_number(v) && isfinite(tsg_jin_number(v)) &&
            tsg_option_in_range(o, tsg_jin_number(v))) {
            *(double *)(void *)field = tsg_jin_number(v);
            return 1;
        }
        tsg_option_range(o, range, sizeof range);
        return tsg_jin_expected(r, at, range, v);
    case TSG_OPT_INT: {
        long n = 0;
        if (!tsg_jin_integer(r, v, at, (long)o->min, (long)o->max, "", &n))
            return 0;
        *(int *)(void *)field = (int)n;
        return 1;
    }
    case TSG_OPT_FLAG:
    case TSG_OPT_BIT: {
        int b = 0;
        if (!tsg_jin_bool(r, v, at, &b))
            return 0;
        if (o->type == TSG_OPT_FLAG)
            *(int *)(void *)field = b;
        else if (b)
            *(unsigned *)(void *)field |= o->bit;
        else
            *(unsigned *)(void *)field &= ~o->bit;
        return 1;
    }
    case TSG_OPT_METHOD:
        if (tsg_jin_is_string(v) &&
            tsg_method_from_name(tsg_jin_string(v), (tsg_method *)(void *)field) == TSG_OK)
            return 1;
        tsg_jin_describe(v, got, sizeof got);
        if (tsg_jin_is_string(v))
            return tsg_jin_fail(r, at, "unknown method %s (known methods: %s)", got,
                                tsg_method_list());
        return tsg_jin_fail(r, at, "expected a method name (known methods: %s), got %s",
                            tsg_method_list(), got);
    case TSG_OPT_PREDICTOR: {
        tsg_predictor p;
        for (p = TSG_PREDICT_SECANT; p <= TSG_PREDICT_QUADRATIC; p++)
            if (tsg_jin_is_string(v) && strcmp(tsg_jin_string(v), tsg_predictor_name(p)) == 0) {
                *(tsg_predictor *)(void *)field = p;
                return 1;
            }
        tsg_option_range(o, range, sizeof range);
        return tsg_jin_expected(r, at, range, v);
    }
    case TSG_OPT_OUTPUT: break; /* the top-level "output" (read_output) */
    }
    return tsg_jin_fail(r, at, "not a key of \"solver\"");
}

static int read_solver(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       tsg_options *o)
{
    const char *keys[64];
    size_t nkeys = 0, i;
    const tsg_jin_value *e;
    for (i = 0; i < tsg_option_count && nkeys < sizeof keys / sizeof keys[0]; i++)
        if (tsg_option_table[i].in_solver)
            keys[nkeys++] = tsg_option_table[i].name;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, keys, nkeys, sizeof keys[0]))
        return 0;
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e)) {
        tsg_jin_place p = tsg_jin_at_key(at, tsg_jin_key(e));
        for (i = 0; i < tsg_option_count; i++)
            if (tsg_option_table[i].in_solver &&
                strcmp(tsg_jin_key(e), tsg_option_table[i].name) == 0)
                break;
        if (!read_option(r, &tsg_option_table[i], e, &p, o))
            return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* Start                                                                     */

static const char *const start_keys[] = { "q", "tops", "bases" };

/* An array of one row of cols numbers per strut (tsg_jin_rows) into a new
   array *out (free()). */
static int read_rows(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     size_t rows, size_t cols, const char *form, double **out)
{
    *out = malloc(rows * cols * sizeof **out);
    if (!*out)
        return tsg_jin_nomem(r);
    if (tsg_jin_rows(r, v, at, rows, cols, form, *out))
        return 1;
    free(*out);
    *out = NULL;
    return 0;
}

/* Explains tsg_problem_start_tops()'s TSG_EDOMAIN for strut j. */
static int fail_top(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_problem *problem,
                    size_t j, const double *tops, const double *bases)
{
    const tsg_model *m = tsg_problem_model_const(problem);
    double tol = tsg_problem_options_const(problem)->start_length_tol;
    double L = tsg_model_length(m, j);
    double d[3] = { tops[3 * j] - (bases ? bases[2 * j] : 0),
                    tops[3 * j + 1] - (bases ? bases[2 * j + 1] : 0), tops[3 * j + 2] };
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    tsg_jin_place p = tsg_jin_at_index(at, j);
    return tsg_jin_fail(r, &p,
                        "the top is %.6g from its base, but strut %zu has length %.6g "
                        "(allowed difference %.3g: solver.start_length_tol %.3g times "
                        "the length)",
                        len, j + 1, L, tol * L, tol);
}

static int read_start(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      const tsg_jin_place *root, tsg_problem *problem)
{
    size_t n = tsg_model_nstruts(tsg_problem_model_const(problem));
    tsg_jin_place pq = tsg_jin_at_key(at, "q"), pt = tsg_jin_at_key(at, "tops"),
                  pb = tsg_jin_at_key(at, "bases");
    const tsg_jin_value *vq, *vt, *vb;
    double *q = NULL, *tops = NULL, *bases = NULL;
    tsg_status st;
    int ok;
    if (!v || (tsg_jin_is_string(v) && strcmp(tsg_jin_string(v), "unloaded") == 0)) {
        if (!tsg_model_prism(tsg_problem_model_const(problem)))
            return tsg_jin_fail(r, v ? at : root,
                                "start \"unloaded\" needs a prism; give \"start\" "
                                "with \"q\" or \"tops\"");
        tsg_problem_start_unloaded(problem);
        return 1;
    }
    if (!tsg_jin_is_object(v))
        return tsg_jin_expected(r, at, "\"unloaded\" or an object with \"q\" or \"tops\"", v);
    if (!tsg_jin_keys(r, v, at, TSG_JIN_KEYS(start_keys)))
        return 0;
    vq = tsg_jin_member(v, "q"), vt = tsg_jin_member(v, "tops"), vb = tsg_jin_member(v, "bases");
    if (vq && vt)
        return tsg_jin_fail(r, at, "\"q\" and \"tops\" cannot both be given");
    if (vq && vb)
        return tsg_jin_fail(r, at, "\"bases\" goes with \"tops\", not with \"q\"");
    if (!vq && !vt)
        return tsg_jin_fail(r, at, "missing \"q\" or \"tops\"");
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
static int read_output(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       tsg_options *o)
{
    const tsg_jin_value *e;
    size_t i = 0;
    unsigned bits = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, "a list of output names (" OUTPUT_NAMES ")", v);
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        char got[TSG_JIN_VALUE_TEXT];
        unsigned bit;
        if (!tsg_jin_is_string(e))
            return tsg_jin_expected(r, &p, "an output name (" OUTPUT_NAMES ")", e);
        tsg_jin_describe(e, got, sizeof got);
        bit = tsg_output_from_name(tsg_jin_string(e));
        if (!bit)
            return tsg_jin_fail(r, &p, "unknown output %s (known: " OUTPUT_NAMES ")", got);
        if (bits & bit)
            return tsg_jin_fail(r, &p, "output %s is listed twice", got);
        bits |= bit;
    }
    o->output = bits;
    return 1;
}

/* ------------------------------------------------------------------------ */
/* The document                                                              */

static const char *const top_keys[] = { "source", "description", "prism",  "struts", "tie_model",
                                        "ties",   "loads",       "fixed",  "slots",  "steps",
                                        "start",  "solver",      "output", "units",  "inverse" };

static int read_document(tsg_jin_reader *r, const tsg_jin_value *doc,
                         const tsg_table_opener *tables, tsg_problem **out)
{
    tsg_jin_place root = tsg_jin_top();
    tsg_jin_place pso = tsg_jin_at_key(&root, "source"), pde = tsg_jin_at_key(&root, "description"),
                  ppr = tsg_jin_at_key(&root, "prism"), pst = tsg_jin_at_key(&root, "struts"),
                  pti = tsg_jin_at_key(&root, "ties"), plo = tsg_jin_at_key(&root, "loads"),
                  pfi = tsg_jin_at_key(&root, "fixed"), psp = tsg_jin_at_key(&root, "steps"),
                  psa = tsg_jin_at_key(&root, "start"), psv = tsg_jin_at_key(&root, "solver"),
                  ptm = tsg_jin_at_key(&root, "tie_model"), psl = tsg_jin_at_key(&root, "slots"),
                  pou = tsg_jin_at_key(&root, "output"), pun = tsg_jin_at_key(&root, "units");
    const tsg_jin_value *vso, *vde, *vpr, *vst, *vti, *vlo, *vfi, *vsp, *vsa, *vsv, *vtm, *vsl,
        *vou;
    tsg_tie_kind kind = TSG_TIE_SPRING;
    const char *source = NULL, *description = NULL;
    tsg_model *model = NULL;
    tsg_problem *problem = NULL;
    long steps = 1;
    int ok;

    if (!tsg_jin_is_object(doc))
        return tsg_jin_fail(r, &root, "expected a JSON object, got %s", tsg_jin_type_name(doc));
    /* the node format (src/io/read_nodes.c): a document with "nodes" */
    if (tsg_read_is_node_format(doc))
        return tsg_read_node_document(r, doc, tables, out);
    if (!tsg_read_no_node_keys(r, doc))
        return 0;
    if (!tsg_jin_keys(r, doc, &root, TSG_JIN_KEYS(top_keys)))
        return 0;
    vso = tsg_jin_member(doc, "source"), vde = tsg_jin_member(doc, "description");
    vpr = tsg_jin_member(doc, "prism"), vst = tsg_jin_member(doc, "struts"),
    vti = tsg_jin_member(doc, "ties");
    vlo = tsg_jin_member(doc, "loads"), vfi = tsg_jin_member(doc, "fixed"),
    vsp = tsg_jin_member(doc, "steps");
    vsa = tsg_jin_member(doc, "start"), vsv = tsg_jin_member(doc, "solver");
    vtm = tsg_jin_member(doc, "tie_model"), vsl = tsg_jin_member(doc, "slots"),
    vou = tsg_jin_member(doc, "output");
    if ((vso && !tsg_jin_text(r, vso, &pso, &source)) ||
        (vde && !tsg_jin_text(r, vde, &pde, &description)) ||
        (vtm && !read_tie_kind(r, vtm, &ptm, &kind)))
        return 0;
    if (vpr && vst)
        return tsg_jin_fail(r, &root, "\"prism\" and \"struts\" cannot both be given");
    if (!vpr && !vst)
        return tsg_jin_fail(r, &root, "missing \"prism\" or \"struts\"");

    ok = vpr ? read_prism(r, vpr, &ppr, &model) : read_struts(r, vst, &pst, &model);
    if (ok) {
        size_t i;
        for (i = 0; i < tsg_model_nties(model) && ok; i++)
            ok = library(r, &ptm, tsg_model_set_tie_kind(model, i, kind));
    }
    ok = ok && (!vti || read_ties(r, vti, &pti, model, kind)) &&
         (!vlo || read_loads(r, vlo, &plo, model)) && (!vfi || read_fixed(r, vfi, &pfi, model)) &&
         (!vsl || read_slots(r, vsl, &psl, model)) &&
         (!vsp || tsg_jin_count(r, vsp, &psp, 1, "", &steps));
    if (ok) {
        problem = tsg_problem_alloc(model); /* owns the model, or freed it */
        model = NULL;
        ok = problem ? 1 : tsg_jin_nomem(r);
    }
    ok = ok && library(r, &pso, tsg_problem_set_source(problem, source)) &&
         library(r, &pde, tsg_problem_set_description(problem, description)) &&
         library(r, &psp, tsg_problem_set_steps(problem, (size_t)steps)) &&
         (!vsv || read_solver(r, vsv, &psv, tsg_problem_options(problem))) &&
         (!vou || read_output(r, vou, &pou, tsg_problem_options(problem))) &&
         (!tsg_jin_member(doc, "units") ||
          read_units(r, tsg_jin_member(doc, "units"), &pun, problem)) &&
         read_start(r, vsa, &psa, &root, problem);
    if (!ok) {
        tsg_model_free(model);
        tsg_problem_free(problem);
        return 0;
    }
    *out = problem;
    return 1;
}

/* The interpreter of tsg_jin_read: the parsed problem file into
   *(tsg_problem **)out. */
static int interpret(tsg_jin_reader *r, const tsg_jin_value *root, const void *arg, void *out)
{
    return read_document(r, root, arg, out);
}

/* What the node format's reader (src/io/read_nodes.c) shares with this one
   (src/io/read_impl.h). */
int tsg_read_library(tsg_jin_reader *r, const tsg_jin_place *at, tsg_status st)
{
    return library(r, at, st);
}

int tsg_read_tie_kind(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_tie_kind *kind)
{
    return read_tie_kind(r, v, at, kind);
}

int tsg_read_tie_name(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      char name[16])
{
    return read_tie_name(r, v, at, name);
}

int tsg_read_tie_names_distinct(tsg_jin_reader *r, const tsg_model *m, size_t first,
                                const unsigned char *named, const tsg_jin_place *ties)
{
    return check_tie_names(r, m, first, named, ties);
}

int tsg_read_solver(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o)
{
    return read_solver(r, v, at, o);
}

int tsg_read_output(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    tsg_options *o)
{
    return read_output(r, v, at, o);
}

void tsg_read_limits_default(tsg_read_limits *limits)
{
    limits->max_bytes = TSG_READ_MAX_BYTES;
    limits->max_count = TSG_READ_MAX_COUNT;
}

/* The limits given, or the defaults for NULL. */
static const tsg_read_limits *limits_or_default(const tsg_read_limits *given, tsg_read_limits *def)
{
    tsg_read_limits_default(def);
    return given ? given : def;
}

/* Reads the problem from all of `in` (from_stream) or from text[0..len). */
static tsg_status read_problem(int from_stream, FILE *in, const char *text, size_t len,
                               const char *name, const tsg_read_limits *limits,
                               const tsg_table_opener *tables, tsg_problem **out, char *message,
                               size_t msglen)
{
    tsg_read_limits def;
    tsg_jin_source src;
    limits = limits_or_default(limits, &def);
    if (out)
        *out = NULL;
    memset(&src, 0, sizeof src);
    src.from_stream = from_stream, src.in = in, src.text = text, src.len = len;
    src.name = name, src.default_name = READ_DEFAULT_NAME, src.what = "problem";
    src.max_bytes = limits->max_bytes, src.max_count = limits->max_count;
    return tsg_jin_read(&src, interpret, tables, out, message, msglen);
}

tsg_status tsg_read_problem_string_limited(const char *text, size_t len, const char *name,
                                           const tsg_read_limits *limits, tsg_problem **out,
                                           char *message, size_t msglen)
{
    return read_problem(0, NULL, text, len, name, limits, NULL, out, message, msglen);
}

tsg_status tsg_read_problem_tables(const char *text, size_t len, const char *name,
                                   const tsg_read_limits *limits, const tsg_table_opener *tables,
                                   tsg_problem **out, char *message, size_t msglen)
{
    return read_problem(0, NULL, text, len, name, limits, tables, out, message, msglen);
}

tsg_status tsg_read_problem_limited(FILE *in, const char *name, const tsg_read_limits *limits,
                                    tsg_problem **out, char *message, size_t msglen)
{
    return read_problem(1, in, NULL, 0, name, limits, NULL, out, message, msglen);
}

tsg_status tsg_read_problem_string(const char *text, size_t len, const char *name,
                                   tsg_problem **out, char *message, size_t msglen)
{
    return tsg_read_problem_string_limited(text, len, name, NULL, out, message, msglen);
}

tsg_status tsg_read_problem(FILE *in, const char *name, tsg_problem **out, char *message,
                            size_t msglen)
{
    return tsg_read_problem_limited(in, name, NULL, out, message, msglen);
}
