/* SPDX-License-Identifier: MIT */
/* Problem files of the node format (docs/problem-format.md, "The node
   format"): nodes, struts and ties between nodes, supports and forces at
   nodes, into a model of tsg_model_new() and its problem, on the JSON input
   toolkit (src/io/json_in.h).  src/io/read.c dispatches a document with
   "nodes" here, and gives the pieces both formats share (src/io/read_impl.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/read_impl.h"
#include "tsg_model.h"

static const char *const node_top_keys[] = { "source", "description", "nodes", "struts", "ties",
                                             "tie_model", "supports", "loads", "gravity", "steps",
                                             "start", "solver", "output", "tables",
                                             /* the statics commands' (src/io/read_statics.c) */
                                             "prestress", "formfind", "inverse" };
static const char *const strut_keys[] = { "nodes", "length", "k", "free_length" };
static const char *const gravity_keys[] = { "strut_weight" };
static const char *const tie_keys[] = { "nodes", "k", "free_length", "name", "kind" };
static const char *const support_keys[] = { "node", "fix" };
static const char *const load_keys[] = { "node",       "force",       "strut",        "at",
                                         "moment_eps", "moment_beta", "turning_force" };

/* Keys of the thesis format and what the node format has instead; the
   last five (on_strut) are those of a load on a strut, which the node
   format's loads take too. */
static const struct {
    const char *key, *instead;
    int on_strut;
} thesis_only[] = {
    { "prism", "give every node in \"nodes\" and the members between them", 0 },
    { "fixed", "hold a node's components with \"supports\"", 0 },
    { "slots", "slots are for the thesis format only", 0 },
    { "ends", "a tie joins \"nodes\": [i, j]", 0 },
    { "strut", "a load acts at a \"node\" or on a \"strut\" in \"loads\"", 1 },
    { "at", "a load acts at a \"node\" or on a \"strut\" in \"loads\"", 1 },
    { "moment_eps", "joint moments are loads on a \"strut\" in \"loads\"", 1 },
    { "moment_beta", "joint moments are loads on a \"strut\" in \"loads\"", 1 },
    { "turning_force", "turning loads are loads on a \"strut\" in \"loads\"", 1 },
};

/* A key of the thesis format in an object of the node format: refused with
   what to write instead (a load's keys on a strut allowed if load); 1 if
   there is none. */
static int no_thesis_key_in(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at,
                            int load)
{
    size_t i;
    for (i = 0; i < sizeof thesis_only / sizeof thesis_only[0]; i++)
        if (!(load && thesis_only[i].on_strut) && tsg_jin_member(obj, thesis_only[i].key))
            return tsg_jin_fail(r, at,
                                "\"%s\" belongs to the thesis format, and this file (with "
                                "top-level \"nodes\") is in the node format: %s",
                                thesis_only[i].key, thesis_only[i].instead);
    return 1;
}

static int no_thesis_key(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at)
{
    return no_thesis_key_in(r, obj, at, 0);
}

/* An object of the node format with only the keys of its table. */
static int node_object(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                       const void *table, size_t n, size_t stride)
{
    return tsg_jin_object(r, v, at) && no_thesis_key(r, v, at) &&
           tsg_jin_keys(r, v, at, table, n, stride);
}

/* A node number (from 1) of a structure of nn nodes: *node 0-based. */
static int read_node_number(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                            size_t nn, size_t *node)
{
    char got[TSG_JIN_VALUE_TEXT];
    double d = tsg_jin_is_number(v) ? tsg_jin_number(v) : NAN;
    if (!isfinite(d) || floor(d) != d) {
        char expected[TSG_JIN_VALUE_TEXT];
        snprintf(expected, sizeof expected, "a node number (1 to %zu)", nn);
        return tsg_jin_expected(r, at, expected, v);
    }
    tsg_jin_number_text(d, got, sizeof got);
    if (d < 1)
        return tsg_jin_fail(r, at, "node %s does not exist (nodes are numbered from 1)", got);
    if (d > (double)nn)
        return tsg_jin_fail(r, at, "node %s does not exist (the structure has %zu node%s)", got, nn,
                            nn == 1 ? "" : "s");
    *node = (size_t)d - 1;
    return 1;
}

/* "nodes": [i, j] of a member: two distinct nodes. */
static int read_member_nodes(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at,
                             const char *what, size_t nn, size_t ends[2])
{
    tsg_jin_place pn = tsg_jin_at_key(at, "nodes"), p0 = tsg_jin_at_index(&pn, 0),
                  p1 = tsg_jin_at_index(&pn, 1);
    const tsg_jin_value *v = tsg_jin_require(r, obj, at, "nodes");
    if (!v)
        return 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, &pn, "2 node numbers [i, j]", v);
    if (tsg_jin_length(v) != 2)
        return tsg_jin_fail(r, &pn, "expected 2 node numbers [i, j], got an array of %zu",
                            tsg_jin_length(v));
    if (!read_node_number(r, tsg_jin_first(v), &p0, nn, &ends[0]) ||
        !read_node_number(r, tsg_jin_next(tsg_jin_first(v)), &p1, nn, &ends[1]))
        return 0;
    if (ends[0] == ends[1])
        return tsg_jin_fail(r, &pn, "a %s cannot join node %zu to itself", what, ends[0] + 1);
    return 1;
}

/* An array of entries, each read by `one`. */
typedef int (*entry_fn)(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at,
                        size_t i, tsg_model *m, void *arg);

static int read_entries(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                        const char *what, tsg_model *m, entry_fn one, void *arg)
{
    const tsg_jin_value *e;
    size_t i = 0;
    if (!tsg_jin_is_array(v)) {
        char expected[64];
        snprintf(expected, sizeof expected, "an array of %s", what);
        return tsg_jin_expected(r, at, expected, v);
    }
    if (!tsg_jin_within_count(r, v, at, what))
        return 0;
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!one(r, e, &p, i, m, arg))
            return 0;
    }
    return 1;
}

static int read_node(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at, size_t i,
                     tsg_model *m, void *arg)
{
    double x[3];
    (void)i, (void)arg;
    return tsg_jin_vector(r, e, at, 3, "[x, y, z]", x) &&
           tsg_read_library(r, at, tsg_model_add_node(m, x, NULL));
}

/* A strut between nodes ends[2] of m: none of zero length at the start. */
static int strut_not_zero(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_model *m,
                          const size_t ends[2])
{
    const double *a = tsg_model_node(m, ends[0]), *b = tsg_model_node(m, ends[1]);
    if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2])
        return tsg_jin_fail(r, at,
                            "a strut of zero length: its nodes %zu and %zu are at "
                            "the same place in \"nodes\"",
                            ends[0] + 1, ends[1] + 1);
    return 1;
}

/* A strut: rigid (its length the nodes' distance unless "length" is
   given) or, with "k" and "free_length", elastic. */
static int read_strut(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at, size_t i,
                      tsg_model *m, void *arg)
{
    tsg_jin_place pl = tsg_jin_at_key(at, "length"), pk = tsg_jin_at_key(at, "k"),
                  pw = tsg_jin_at_key(at, "free_length");
    const tsg_jin_value *vl, *vk, *vw;
    size_t ends[2];
    double length = 0, k = 0, w = 0;
    (void)i, (void)arg;
    if (!node_object(r, e, at, TSG_JIN_KEYS(strut_keys)) ||
        !read_member_nodes(r, e, at, "strut", tsg_model_nnodes(m), ends))
        return 0;
    vl = tsg_jin_member(e, "length"), vk = tsg_jin_member(e, "k");
    vw = tsg_jin_member(e, "free_length");
    if (vk || vw) {
        if (vl)
            return tsg_jin_fail(r, &pl,
                                "an elastic strut (with \"k\" and \"free_length\") has "
                                "no fixed length: give \"length\" for a rigid strut, or "
                                "\"k\" and \"free_length\"");
        if (!(vk = tsg_jin_require(r, e, at, "k")) ||
            !(vw = tsg_jin_require(r, e, at, "free_length")) ||
            !tsg_jin_real(r, vk, &pk, TSG_JIN_POSITIVE, &k) ||
            !tsg_jin_real(r, vw, &pw, TSG_JIN_NONNEGATIVE, &w) || !strut_not_zero(r, at, m, ends))
            return 0;
        return tsg_read_library(r, at, tsg_model_add_bar_nodes(m, ends[0], ends[1], k, w, NULL));
    }
    if (vl && !tsg_jin_real(r, vl, &pl, TSG_JIN_POSITIVE, &length))
        return 0;
    return strut_not_zero(r, at, m, ends) &&
           tsg_read_library(r, at, tsg_model_add_strut_nodes(m, ends[0], ends[1], length, NULL));
}

/* What read_tie needs beyond the model: the default kind and which ties
   were named. */
typedef struct {
    tsg_tie_kind kind;
    unsigned char *named;
} tie_arg;

static int read_tie(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at, size_t i,
                    tsg_model *m, void *arg)
{
    tie_arg *ta = arg;
    tsg_jin_place pk = tsg_jin_at_key(at, "k"), pw = tsg_jin_at_key(at, "free_length"),
                  pn = tsg_jin_at_key(at, "name"), pkd = tsg_jin_at_key(at, "kind");
    const tsg_jin_value *vk, *vw, *vn, *vkd;
    tsg_tie_kind kind = ta->kind;
    size_t ends[2];
    double k = 0, w = 0;
    char name[16];
    if (!node_object(r, e, at, TSG_JIN_KEYS(tie_keys)) ||
        !read_member_nodes(r, e, at, "tie", tsg_model_nnodes(m), ends) ||
        !(vk = tsg_jin_require(r, e, at, "k")) ||
        !(vw = tsg_jin_require(r, e, at, "free_length")) ||
        !tsg_jin_real(r, vk, &pk, TSG_JIN_POSITIVE, &k) ||
        !tsg_jin_real(r, vw, &pw, TSG_JIN_NONNEGATIVE, &w))
        return 0;
    if ((vn = tsg_jin_member(e, "name")) != NULL) {
        if (!tsg_read_tie_name(r, vn, &pn, name))
            return 0;
        ta->named[i] = 1;
    } else {
        snprintf(name, sizeof name, "tie%zu", i + 1);
    }
    if ((vkd = tsg_jin_member(e, "kind")) != NULL && !tsg_read_tie_kind(r, vkd, &pkd, &kind))
        return 0;
    return tsg_read_library(r, at,
                            tsg_model_add_tie_nodes(m, ends[0], ends[1], k, w, kind, name, NULL));
}

/* "fix": a non-empty list of distinct "x", "y", "z". */
static int read_fix(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                    unsigned *mask)
{
    static const char *const words[3] = { "x", "y", "z" };
    static const char expected[] = "a list of the components to hold (\"x\", \"y\", \"z\")";
    const tsg_jin_value *e;
    size_t i = 0, c;
    *mask = 0;
    if (!tsg_jin_is_array(v))
        return tsg_jin_expected(r, at, expected, v);
    if (!tsg_jin_first(v))
        return tsg_jin_fail(r, at,
                            "expected at least one of \"x\", \"y\", \"z\", got an empty "
                            "list");
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!tsg_jin_word(r, e, &p, words, 3, &c))
            return 0;
        if (*mask & (1u << c))
            return tsg_jin_fail(r, &p, "component \"%s\" is listed twice", words[c]);
        *mask |= 1u << c;
    }
    return 1;
}

static int read_support(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at,
                        size_t i, tsg_model *m, void *arg)
{
    tsg_jin_place pn = tsg_jin_at_key(at, "node"), pf = tsg_jin_at_key(at, "fix");
    const tsg_jin_value *vn, *vf;
    size_t node;
    unsigned mask;
    (void)i, (void)arg;
    return node_object(r, e, at, TSG_JIN_KEYS(support_keys)) &&
           (vn = tsg_jin_require(r, e, at, "node")) && (vf = tsg_jin_require(r, e, at, "fix")) &&
           read_node_number(r, vn, &pn, tsg_model_nnodes(m), &node) &&
           read_fix(r, vf, &pf, &mask) && tsg_read_library(r, at, tsg_model_support(m, node, mask));
}

/* The file's load of each of the model's loads on struts (tsg_model_load
   i came from "loads"[from[i]]), for tsg_model_finalise's messages. */
typedef struct {
    size_t *from;
    size_t n, cap;
} load_origins;

/* A force at a node: {"node": i, "force": [fx, fy, fz]}. */
static int read_node_load(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at,
                          tsg_model *m)
{
    static const char *const strut_only[] = { "at", "moment_eps", "moment_beta", "turning_force" };
    tsg_jin_place pn = tsg_jin_at_key(at, "node"), pf = tsg_jin_at_key(at, "force");
    const tsg_jin_value *vn = tsg_jin_member(e, "node"), *vf;
    size_t node, k;
    double f[3];
    for (k = 0; k < sizeof strut_only / sizeof strut_only[0]; k++)
        if (tsg_jin_member(e, strut_only[k]))
            return tsg_jin_fail(r, at,
                                "\"%s\" belongs to a load on a \"strut\"; a load at a "
                                "\"node\" is a \"force\" [fx, fy, fz] there",
                                strut_only[k]);
    return (vf = tsg_jin_require(r, e, at, "force")) &&
           read_node_number(r, vn, &pn, tsg_model_nnodes(m), &node) &&
           tsg_jin_vector(r, vf, &pf, 3, "[Fx, Fy, Fz]", f) &&
           tsg_read_library(r, at, tsg_model_add_node_load(m, node, f));
}

/* The rigid strut at place `place` (0-based, among all struts in the
   file's order) into *j; 0 if that strut is elastic. */
static int rigid_at_place(const tsg_model *m, size_t place, size_t *j)
{
    size_t lo = 0, hi = tsg_model_nstruts(m);
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (tsg_model_strut_place(m, mid) < place)
            lo = mid + 1;
        else
            hi = mid;
    }
    *j = lo;
    return lo < tsg_model_nstruts(m) && tsg_model_strut_place(m, lo) == place;
}

/* The length of rigid strut j: its "length", else its nodes' distance in
   "nodes" (as tsg_model_finalise computes it). */
static double strut_length(const tsg_model *m, size_t j)
{
    size_t nd[2];
    const double *p, *q;
    if (tsg_model_length(m, j) > 0)
        return tsg_model_length(m, j);
    tsg_model_strut_nodes(m, j, nd);
    p = tsg_model_node(m, nd[0]), q = tsg_model_node(m, nd[1]);
    return sqrt((q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) +
                (q[2] - p[2]) * (q[2] - p[2]));
}

/* A load on a strut, as in the thesis format's "loads": "strut" (a number
   from 1 in "struts", or "all": every rigid strut), "force" at "at" from
   its first node (default: its second node), "moment_eps", "moment_beta"
   (about the joint at its first node, tsg_model_finalise checks where),
   "turning_force". */
static int read_strut_load(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at,
                           size_t i, tsg_model *m, load_origins *lo)
{
    tsg_jin_place ps = tsg_jin_at_key(at, "strut"), pa = tsg_jin_at_key(at, "at");
    const tsg_jin_value *vs = tsg_jin_member(e, "strut");
    int has_at;
    const size_t nall = tsg_model_nstruts(m) + tsg_model_nbars(m);
    size_t first = 0, last = tsg_model_nstruts(m), j;
    double at_value = 0;
    tsg_load load;
    memset(&load, 0, sizeof load);
    load.kind = TSG_LOAD_DEAD;
    load.reference = TSG_TOP;
    if (tsg_jin_is_string(vs) && strcmp(tsg_jin_string(vs), "all") == 0) {
        if (last == 0)
            return tsg_jin_fail(r, &ps, "\"all\" names the rigid struts, and there is none");
    } else {
        double d = tsg_jin_is_number(vs) ? tsg_jin_number(vs) : NAN;
        char got[TSG_JIN_VALUE_TEXT];
        if (!isfinite(d) || floor(d) != d) {
            char expected[TSG_JIN_VALUE_TEXT];
            snprintf(expected, sizeof expected, "a strut number (1 to %zu) or \"all\"", nall);
            return tsg_jin_expected(r, &ps, expected, vs);
        }
        tsg_jin_number_text(d, got, sizeof got);
        if (d < 1 || d > (double)nall)
            return tsg_jin_no_strut(r, &ps, got, nall);
        if (!rigid_at_place(m, (size_t)d - 1, &first))
            return tsg_jin_fail(r, &ps,
                                "strut %s is elastic: loads on a strut act on a rigid one; give "
                                "the force at its nodes",
                                got);
        last = first + 1;
    }
    if (!tsg_read_strut_load_fields(r, e, at, &load, &has_at, &at_value))
        return 0;
    for (j = first; j < last; j++) {
        const double length = strut_length(m, j);
        load.strut = j;
        load.at = has_at ? at_value : length;
        if (load.at > length) {
            char got[TSG_JIN_VALUE_TEXT], max[TSG_JIN_VALUE_TEXT];
            size_t nd[2];
            tsg_model_strut_nodes(m, j, nd);
            tsg_jin_number_text(load.at, got, sizeof got);
            tsg_jin_number_text(length, max, sizeof max);
            return tsg_jin_fail(r, &pa,
                                "expected a distance from strut %zu's first node %zu from 0 to "
                                "%s (the strut's length), got %s",
                                tsg_model_strut_place(m, j) + 1, nd[0] + 1, max, got);
        }
        if (lo->n == lo->cap) {
            const size_t cap = lo->cap ? 2 * lo->cap : 16;
            size_t *f = realloc(lo->from, cap * sizeof *f);
            if (!f)
                return tsg_jin_nomem(r);
            lo->from = f, lo->cap = cap;
        }
        lo->from[lo->n++] = i;
        if (!tsg_read_library(r, at, tsg_model_add_load(m, &load)))
            return 0;
    }
    return 1;
}

static int read_load(tsg_jin_reader *r, const tsg_jin_value *e, const tsg_jin_place *at, size_t i,
                     tsg_model *m, void *arg)
{
    const int node = e && tsg_jin_is_object(e) && tsg_jin_member(e, "node") != NULL;
    const int strut = e && tsg_jin_is_object(e) && tsg_jin_member(e, "strut") != NULL;
    if (!tsg_jin_object(r, e, at) || !no_thesis_key_in(r, e, at, 1) ||
        !tsg_jin_keys(r, e, at, TSG_JIN_KEYS(load_keys)))
        return 0;
    if (node && strut)
        return tsg_jin_fail(r, at,
                            "a load acts at a \"node\" or on a \"strut\", not both: give two "
                            "loads");
    if (!node && !strut)
        return tsg_jin_fail(r, at,
                            "missing \"node\" (a force at a node) or \"strut\" (a load on a "
                            "strut)");
    return node ? read_node_load(r, e, at, m) : read_strut_load(r, e, at, i, m, arg);
}

/* tsg_model_finalise's refusal as a message of the file: its text begins
   with the entry it names ("strut 2: ...", "tie 1: ...", "load 3: ...",
   "node 4: ...", "loads: ..."), which becomes the place: its element of
   the JSON, or its line of the CSV table it came from (o). */
static int finalise(tsg_jin_reader *r, tsg_model *m, const tsg_jin_place *root,
                    const tsg_table_origins *o, const load_origins *lo)
{
    static const struct {
        const char *word, *key;
        int from;
    } members[] = { { "strut", "struts", TSG_FROM_STRUTS },
                    { "tie", "ties", TSG_FROM_TIES },
                    { "load", "loads", TSG_FROM_LOADS },
                    { "node", "nodes", TSG_FROM_NODES } };
    char msg[400] = "";
    const char *rest = msg;
    tsg_jin_place pk, pi;
    const tsg_jin_place *at = root;
    size_t k, n = 0;
    int used = 0;
    tsg_status st = tsg_model_finalise(m, msg, sizeof msg);
    if (st == TSG_OK)
        return 1;
    if (st == TSG_ENOMEM)
        return tsg_jin_nomem(r);
    if (sscanf(msg, "strut load %zu: %n", &n, &used) == 1 && used > 0 && n >= 1 && n <= lo->n) {
        /* a load on a strut: its element of "loads" (never a table's) */
        pk = tsg_jin_at_key(root, "loads"), pi = tsg_jin_at_index(&pk, lo->from[n - 1]);
        return tsg_jin_fail(r, &pi, "%s", msg + used);
    }
    if (strncmp(msg, "loads: ", 7) == 0) {
        if (o->file[TSG_FROM_LOADS])
            return tsg_jin_fail_text(r, "%s: %s", o->file[TSG_FROM_LOADS], msg + 7);
        pk = tsg_jin_at_key(root, "loads"), at = &pk, rest = msg + 7;
    } else {
        for (k = 0; k < sizeof members / sizeof members[0]; k++) {
            const size_t len = strlen(members[k].word);
            const int c = members[k].from;
            if (strncmp(msg, members[k].word, len) == 0 &&
                sscanf(msg + len, " %zu: %n", &n, &used) == 1 && used > 0 && n >= 1) {
                rest = msg + len + used;
                if (o->file[c] && n <= o->n[c])
                    return tsg_jin_fail_text(r, "%s: line %zu: %s %zu: %s", o->file[c],
                                             o->line[c][n - 1], members[k].word, n, rest);
                pk = tsg_jin_at_key(root, members[k].key), pi = tsg_jin_at_index(&pk, n - 1);
                at = &pi;
                if (c == TSG_FROM_NODES)
                    /* the node's own message names it: "node 3 belongs ..." */
                    return tsg_jin_fail(r, at, "node %zu %s", n, rest);
                break;
            }
        }
    }
    return tsg_jin_fail(r, at, "%s", rest);
}

/* "gravity": {"strut_weight": w}, w >= 0. */
static int read_gravity(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                        tsg_model *m)
{
    tsg_jin_place pw = tsg_jin_at_key(at, "strut_weight");
    const tsg_jin_value *vw;
    double w;
    return node_object(r, v, at, TSG_JIN_KEYS(gravity_keys)) &&
           (vw = tsg_jin_require(r, v, at, "strut_weight")) &&
           tsg_jin_real(r, vw, &pw, TSG_JIN_NONNEGATIVE, &w) &&
           tsg_read_library(r, at, tsg_model_set_gravity(m, w));
}

/* "start": "nodes" (the given nodes, the default) or "settle". */
static int read_start(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                      tsg_problem *p)
{
    static const char *const words[2] = { "nodes", "settle" };
    size_t k = 0;
    if (v && !tsg_jin_word(r, v, at, words, 2, &k))
        return 0;
    return tsg_read_library(r, at, k ? tsg_problem_start_settle(p) : tsg_problem_start_nodes(p));
}

int tsg_read_is_node_format(const tsg_jin_value *doc)
{
    return tsg_jin_is_object(doc) &&
           (tsg_jin_member(doc, "nodes") != NULL || tsg_jin_member(doc, "tables") != NULL);
}

static const char *const table_keys[] = { "nodes", "members", "supports", "loads" };

/* The paths of "tables" (v, may be NULL) into path[4] (NULL where absent),
   in the order of table_keys; none may come from the JSON as well. */
static int read_table_paths(tsg_jin_reader *r, const tsg_jin_value *doc, const tsg_jin_value *v,
                            const tsg_jin_place *at, const tsg_table_opener *op,
                            const char *path[4])
{
    static const char *const json_keys[4][2] = {
        { "nodes", NULL }, { "struts", "ties" }, { "supports", NULL }, { "loads", NULL }
    };
    size_t k, j;
    memset(path, 0, 4 * sizeof *path);
    if (!v)
        return 1;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(table_keys)))
        return 0;
    for (k = 0; k < 4; k++) {
        tsg_jin_place pk = tsg_jin_at_key(at, table_keys[k]);
        const tsg_jin_value *e = tsg_jin_member(v, table_keys[k]);
        if (!e)
            continue;
        if (!tsg_jin_text(r, e, &pk, &path[k]))
            return 0;
        for (j = 0; j < 2; j++)
            if (json_keys[k][j] && tsg_jin_member(doc, json_keys[k][j]))
                return tsg_jin_fail(r, &pk,
                                    "the %s come from one place: the table, or \"%s\" in "
                                    "this file, not both",
                                    table_keys[k], json_keys[k][j]);
    }
    if (!op)
        return tsg_jin_fail(r, at,
                            "this reader opens no file: a problem with CSV tables is read by "
                            "tsg_read_problem_tables (the tensegrity command opens them, "
                            "relative to the problem file)");
    return 1;
}

/* The structure of a node-format document into m: each part from the JSON
   or from its CSV table (tables). */
static int read_structure(tsg_jin_reader *r, const tsg_jin_value *doc, const tsg_jin_place *root,
                          tsg_tie_kind kind, const tsg_table_opener *op, tsg_model *m,
                          tsg_table_origins *o, load_origins *lo)
{
    tsg_jin_place pn = tsg_jin_at_key(root, "nodes"), pst = tsg_jin_at_key(root, "struts"),
                  pti = tsg_jin_at_key(root, "ties"), psu = tsg_jin_at_key(root, "supports"),
                  plo = tsg_jin_at_key(root, "loads"), pgr = tsg_jin_at_key(root, "gravity"),
                  pta = tsg_jin_at_key(root, "tables"), pt[4];
    const tsg_jin_value *vn = tsg_jin_member(doc, "nodes"), *vst = tsg_jin_member(doc, "struts"),
                        *vti = tsg_jin_member(doc, "ties"), *vsu = tsg_jin_member(doc, "supports"),
                        *vlo = tsg_jin_member(doc, "loads"), *vgr = tsg_jin_member(doc, "gravity");
    const char *path[4];
    tie_arg ta;
    size_t k;
    int ok;
    if (!read_table_paths(r, doc, tsg_jin_member(doc, "tables"), &pta, op, path))
        return 0;
    for (k = 0; k < 4; k++)
        pt[k] = tsg_jin_at_key(&pta, table_keys[k]);
    if (path[0]) {
        if (!tsg_read_table(r, "nodes", path[0], &pt[0], op, kind, m, o))
            return 0;
    } else {
        if (!vn)
            return tsg_jin_fail(r, root, "missing \"nodes\" (or a nodes table in \"tables\")");
        if (!read_entries(r, vn, &pn, "nodes", m, read_node, NULL))
            return 0;
        if (!tsg_jin_first(vn))
            return tsg_jin_fail(r, &pn, "expected at least one node [x, y, z], got an empty list");
    }
    if (path[1] && !tsg_read_table(r, "members", path[1], &pt[1], op, kind, m, o))
        return 0;
    if (vst && !read_entries(r, vst, &pst, "struts", m, read_strut, NULL))
        return 0;
    ta.kind = kind;
    ta.named = calloc(vti && tsg_jin_is_array(vti) ? tsg_jin_length(vti) + 1 : 1, 1);
    if (!ta.named)
        return tsg_jin_nomem(r);
    ok = !vti || (read_entries(r, vti, &pti, "ties", m, read_tie, &ta) &&
                  tsg_read_tie_names_distinct(r, m, 0, ta.named, &pti));
    free(ta.named);
    return ok && (!path[2] || tsg_read_table(r, "supports", path[2], &pt[2], op, kind, m, o)) &&
           (!vsu || read_entries(r, vsu, &psu, "supports", m, read_support, NULL)) &&
           (!path[3] || tsg_read_table(r, "loads", path[3], &pt[3], op, kind, m, o)) &&
           (!vlo || read_entries(r, vlo, &plo, "loads", m, read_load, lo)) &&
           (!vgr || read_gravity(r, vgr, &pgr, m)) && finalise(r, m, root, o, lo);
}

int tsg_read_node_document(tsg_jin_reader *r, const tsg_jin_value *doc,
                           const tsg_table_opener *tables, tsg_problem **out)
{
    tsg_jin_place root = tsg_jin_top();
    tsg_jin_place pso = tsg_jin_at_key(&root, "source"), pde = tsg_jin_at_key(&root, "description"),
                  ptm = tsg_jin_at_key(&root, "tie_model"), psp = tsg_jin_at_key(&root, "steps"),
                  psa = tsg_jin_at_key(&root, "start"), psv = tsg_jin_at_key(&root, "solver"),
                  pou = tsg_jin_at_key(&root, "output");
    const tsg_jin_value *vso = tsg_jin_member(doc, "source"),
                        *vde = tsg_jin_member(doc, "description"),
                        *vtm = tsg_jin_member(doc, "tie_model"),
                        *vsp = tsg_jin_member(doc, "steps"), *vsa = tsg_jin_member(doc, "start"),
                        *vsv = tsg_jin_member(doc, "solver"), *vou = tsg_jin_member(doc, "output");
    const char *source = NULL, *description = NULL;
    tsg_tie_kind kind = TSG_TIE_SPRING;
    tsg_model *m;
    tsg_problem *p;
    long steps = 1;
    if (!no_thesis_key(r, doc, &root) || !tsg_jin_keys(r, doc, &root, TSG_JIN_KEYS(node_top_keys)))
        return 0;
    if ((vso && !tsg_jin_text(r, vso, &pso, &source)) ||
        (vde && !tsg_jin_text(r, vde, &pde, &description)) ||
        (vtm && !tsg_read_tie_kind(r, vtm, &ptm, &kind)) ||
        (vsp && !tsg_jin_count(r, vsp, &psp, 1, "", &steps)))
        return 0;
    if (!(m = tsg_model_new()))
        return tsg_jin_nomem(r);
    {
        tsg_table_origins o;
        load_origins lo = { NULL, 0, 0 };
        int ok;
        memset(&o, 0, sizeof o);
        ok = read_structure(r, doc, &root, kind, tables, m, &o, &lo);
        tsg_table_origins_free(&o);
        free(lo.from);
        if (!ok) {
            tsg_model_free(m);
            return 0;
        }
    }
    if (!(p = tsg_problem_alloc(m))) /* owns the model, or freed it */
        return tsg_jin_nomem(r);
    if (!tsg_read_library(r, &pso, tsg_problem_set_source(p, source)) ||
        !tsg_read_library(r, &pde, tsg_problem_set_description(p, description)) ||
        !tsg_read_library(r, &psp, tsg_problem_set_steps(p, (size_t)steps)) ||
        (vsv && !tsg_read_solver(r, vsv, &psv, tsg_problem_options(p))) ||
        (vou && !tsg_read_output(r, vou, &pou, tsg_problem_options(p))) ||
        !read_start(r, vsa, &psa, p)) {
        tsg_problem_free(p);
        return 0;
    }
    *out = p;
    return 1;
}

/* Keys of the node format and what the thesis format has instead. */
static const struct {
    const char *key, *instead;
} node_only[] = {
    { "supports", "the thesis format holds coordinates with \"fixed\"" },
    { "node", "a load of the thesis format acts on a \"strut\"" },
    { "nodes", "the thesis format joins strut ends, \"ends\": [\"A1\", \"E2\"]" },
};

/* A key of the node format in obj, part of a thesis-format document. */
static int no_node_key(tsg_jin_reader *r, const tsg_jin_value *obj, const tsg_jin_place *at)
{
    size_t i;
    for (i = 0; tsg_jin_is_object(obj) && i < sizeof node_only / sizeof node_only[0]; i++)
        if (tsg_jin_member(obj, node_only[i].key))
            return tsg_jin_fail(r, at,
                                "\"%s\" belongs to the node format, which a file without "
                                "top-level \"nodes\" (the node positions) is not in: %s",
                                node_only[i].key, node_only[i].instead);
    return 1;
}

int tsg_read_no_node_keys(tsg_jin_reader *r, const tsg_jin_value *doc)
{
    static const char *const lists[] = { "struts", "ties", "loads" };
    tsg_jin_place root = tsg_jin_top();
    size_t k, i;
    if (!tsg_jin_is_object(doc))
        return 1;
    if (!no_node_key(r, doc, &root))
        return 0;
    for (k = 0; k < sizeof lists / sizeof lists[0]; k++) {
        const tsg_jin_value *v = tsg_jin_member(doc, lists[k]), *e;
        tsg_jin_place pl = tsg_jin_at_key(&root, lists[k]);
        if (!v || !tsg_jin_is_array(v))
            continue;
        for (e = tsg_jin_first(v), i = 0; e; e = tsg_jin_next(e), i++) {
            tsg_jin_place p = tsg_jin_at_index(&pl, i);
            if (!no_node_key(r, e, &p))
                return 0;
        }
    }
    return 1;
}
