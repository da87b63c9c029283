/* SPDX-License-Identifier: MIT */
/* The keys of the statics commands in a problem of the node format
   (src/io/statics_io.h; docs/problem-format.md, "Keys of the statics
   commands"): "prestress", "formfind" and "inverse", read on the JSON input
   toolkit (src/io/json_in.h) after the problem itself, with the reader's
   "FILE: PLACE: PROBLEM" messages. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json_in.h"
#include "io/statics_io.h"

static const char *const prestress_keys[] = { "level", "state", "combination", "tensions" };
static const char *const formfind_keys[] = { "ties", "struts", "family" };
static const char *const family_keys[] = { "ties", "struts" };
static const char *const inverse_keys[] = { "loads", "actuate" };
static const char *const actuate_keys[] = { "ties", "targets" };
static const char *const target_keys[] = { "strut", "end", "at" };
static const char *const slot_keys[] = { "node", "direction" };

typedef struct {
    const tsg_model *m;
    tsg_statics_input *in;
} statics_arg;

/* An array of n numbers, or one number for all n, into out; a tie's must
   be > 0. */
static int read_densities(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                          size_t n, int ties, int positive, double *out)
{
    const tsg_jin_range range = positive ? TSG_JIN_NONNEGATIVE : TSG_JIN_ANY;
    const tsg_jin_value *e;
    size_t i = 0;
    if (tsg_jin_is_number(v)) {
        double q;
        if (!tsg_jin_real(r, v, at, range, &q))
            return 0;
        for (i = 0; i < n; i++)
            out[i] = q;
        return 1;
    }
    if (!tsg_jin_is_array(v) || tsg_jin_length(v) != n) {
        char expected[96];
        snprintf(expected, sizeof expected,
                 "one force density for every %s (%zu numbers) or one for all",
                 ties ? "tie" : "strut", n);
        return tsg_jin_expected(r, at, expected, v);
    }
    for (e = tsg_jin_first(v); e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(at, i);
        if (!tsg_jin_real(r, e, &p, range, &out[i]))
            return 0;
    }
    return 1;
}

/* {"ties": ..., "struts": ...}: the densities (ties' > 0 unless family)
   into qs, qt (allocated); a kind of member that exists must be given,
   unless family (then 0). */
static int read_pair(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                     const tsg_model *m, int family, double **qs, double **qt)
{
    /* the struts rigid and elastic, in the file's order */
    const size_t ns = tsg_model_nstruts(m) + tsg_model_nbars(m), nt = tsg_model_nties(m);
    tsg_jin_place pt = tsg_jin_at_key(at, "ties"), ps = tsg_jin_at_key(at, "struts");
    const tsg_jin_value *vt, *vs;
    if (!tsg_jin_object(r, v, at) ||
        !(family ? tsg_jin_keys(r, v, at, TSG_JIN_KEYS(family_keys))
                 : tsg_jin_keys(r, v, at, TSG_JIN_KEYS(formfind_keys))))
        return 0;
    *qs = calloc(ns + 1, sizeof **qs);
    *qt = calloc(nt + 1, sizeof **qt);
    if (!*qs || !*qt)
        return tsg_jin_nomem(r);
    vt = tsg_jin_get(r, v, at, "ties");
    vs = tsg_jin_get(r, v, at, "struts");
    if (!family && nt > 0 && !vt)
        return tsg_jin_fail(r, &pt,
                            "missing: the force density of the ties (one number, or one per tie)");
    if (!family && ns > 0 && !vs && !tsg_jin_member(v, "family"))
        return tsg_jin_fail(r, &ps,
                            "missing: the force density of the struts (one number, or one per "
                            "strut)");
    return (!vt || read_densities(r, vt, &pt, nt, 1, !family, *qt)) &&
           (!vs || read_densities(r, vs, &ps, ns, 0, 0, *qs));
}

static int read_formfind(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                         const tsg_model *m, tsg_statics_input *in)
{
    tsg_jin_place pf = tsg_jin_at_key(at, "family");
    const tsg_jin_value *vf;
    if (!read_pair(r, v, at, m, 0, &in->q_strut, &in->q_tie))
        return 0;
    if ((vf = tsg_jin_member(v, "family")) != NULL) {
        if (!read_pair(r, vf, &pf, m, 1, &in->f_strut, &in->f_tie))
            return 0;
        in->have_family = 1;
    }
    in->have_formfind = 1;
    return 1;
}

static int read_prestress(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                          const tsg_model *m, tsg_statics_input *in)
{
    tsg_jin_place pl = tsg_jin_at_key(at, "level"), pst = tsg_jin_at_key(at, "state"),
                  pc = tsg_jin_at_key(at, "combination"), pt = tsg_jin_at_key(at, "tensions");
    const tsg_jin_value *vl, *vst, *vc, *vt, *e;
    const size_t nt = tsg_model_nties(m);
    size_t i;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(prestress_keys)))
        return 0;
    vl = tsg_jin_get(r, v, at, "level");
    vst = tsg_jin_get(r, v, at, "state");
    vc = tsg_jin_get(r, v, at, "combination");
    vt = tsg_jin_get(r, v, at, "tensions");
    if ((vl != NULL) + (vc != NULL) + (vt != NULL) != 1)
        return tsg_jin_fail(r, at,
                            "give exactly one of \"level\" (with \"state\"), \"combination\" "
                            "and \"tensions\"");
    if (vst && !vl)
        return tsg_jin_fail(r, &pst, "\"state\" goes with \"level\"");
    in->have_prestress = 1;
    if (vl) {
        long k = 1;
        in->kind = TSG_PRESTRESS_LEVEL;
        if (!tsg_jin_real(r, vl, &pl, TSG_JIN_POSITIVE, &in->level) ||
            (vst &&
             !tsg_jin_integer(r, vst, &pst, 1, 1000000, " (states are numbered from 1)", &k)))
            return 0;
        in->state = (size_t)k - 1;
        return 1;
    }
    if (vc) {
        in->kind = TSG_PRESTRESS_COMBINATION;
        if (!tsg_jin_is_array(vc) || !tsg_jin_first(vc))
            return tsg_jin_expected(r, &pc, "a coefficient for every self-stress state", vc);
        if (!tsg_jin_within_count(r, vc, &pc, "coefficients"))
            return 0;
        in->ncoef = tsg_jin_length(vc);
        if (!(in->coef = malloc(in->ncoef * sizeof *in->coef)))
            return tsg_jin_nomem(r);
        for (e = tsg_jin_first(vc), i = 0; e; e = tsg_jin_next(e), i++) {
            tsg_jin_place p = tsg_jin_at_index(&pc, i);
            if (!tsg_jin_real(r, e, &p, TSG_JIN_ANY, &in->coef[i]))
                return 0;
        }
        return 1;
    }
    in->kind = TSG_PRESTRESS_MATCH;
    if (!tsg_jin_object(r, vt, &pt))
        return 0;
    if (!tsg_jin_first(vt))
        return tsg_jin_fail(r, &pt, "expected at least one tie's tension, got an empty object");
    if (!(in->tension = malloc((nt + 1) * sizeof *in->tension)))
        return tsg_jin_nomem(r);
    for (i = 0; i < nt; i++)
        in->tension[i] = NAN;
    for (e = tsg_jin_first(vt); e; e = tsg_jin_next(e)) {
        const char *name = tsg_jin_key(e);
        tsg_jin_place p = tsg_jin_at_key(&pt, name);
        size_t k;
        for (k = 0; k < nt && strcmp(tsg_model_tie(m, k)->name, name) != 0; k++)
            ;
        if (k == nt) {
            char q[TSG_JIN_VALUE_TEXT];
            tsg_jin_quote(name, q, sizeof q);
            return tsg_jin_fail(r, &p, "no tie is named %s", q);
        }
        if (!isnan(in->tension[k]))
            return tsg_jin_fail(r, &p, "tie given twice");
        if (!tsg_jin_real(r, e, &p, TSG_JIN_ANY, &in->tension[k]))
            return 0;
    }
    return 1;
}

/* "actuate": {"ties": [NAME or NUMBER, ...], "targets": [...]}: the chosen
   ties (by name, or numbered from 1 among the ties) and, for the thesis
   format, the wanted points; a structure of nodes is wanted at its
   "nodes". */
static int read_actuate(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                        const tsg_model *m, tsg_statics_input *in)
{
    tsg_jin_place pt = tsg_jin_at_key(at, "ties"), pg = tsg_jin_at_key(at, "targets");
    const tsg_jin_value *vt, *vg, *e;
    const size_t nt = tsg_model_nties(m), n = tsg_model_nstruts(m);
    const int general = tsg_model_is_general(m);
    size_t i, u;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(actuate_keys)) ||
        !(vt = tsg_jin_require(r, v, at, "ties")))
        return 0;
    if (!tsg_jin_is_array(vt))
        return tsg_jin_expected(r, &pt, "an array of the chosen ties (names or numbers)", vt);
    if (!tsg_jin_first(vt))
        return tsg_jin_fail(r, &pt,
                            "no tie chosen: give the ties whose free lengths may change, by "
                            "name or number");
    if (!tsg_jin_within_count(r, vt, &pt, "ties"))
        return 0;
    in->nact = tsg_jin_length(vt);
    if (!(in->act_ties = calloc(in->nact, sizeof *in->act_ties)))
        return tsg_jin_nomem(r);
    for (e = tsg_jin_first(vt), i = 0; e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(&pt, i);
        size_t k;
        if (tsg_jin_is_string(e)) {
            const char *name = tsg_jin_string(e);
            for (k = 0; k < nt && strcmp(tsg_model_tie(m, k)->name, name) != 0; k++)
                ;
            if (k == nt) {
                char q[TSG_JIN_VALUE_TEXT];
                tsg_jin_quote(name, q, sizeof q);
                return tsg_jin_fail(r, &p, "no tie is named %s", q);
            }
        } else {
            long num;
            if (!tsg_jin_integer(r, e, &p, 1, 2147483647L,
                                 " (a tie's name, or its number among the ties from 1)", &num))
                return 0;
            if ((size_t)num > nt)
                return tsg_jin_fail(r, &p, "tie %ld does not exist (the structure has %zu tie%s)",
                                    num, nt, nt == 1 ? "" : "s");
            k = (size_t)num - 1;
        }
        for (u = 0; u < i; u++)
            if (in->act_ties[u] == k)
                return tsg_jin_fail(r, &p, "tie %s chosen twice", tsg_model_tie(m, k)->name);
        in->act_ties[i] = k;
    }
    vg = tsg_jin_get(r, v, at, "targets");
    if (general) {
        if (vg)
            return tsg_jin_fail(r, &pg,
                                "a structure of nodes is wanted at its \"nodes\": leave "
                                "\"targets\" out (they are for the thesis format)");
        in->have_actuate = 1;
        return 1;
    }
    if (!vg)
        return tsg_jin_fail(r, at,
                            "missing: \"targets\", the wanted points [{\"strut\": j, \"end\": "
                            "\"top\", \"at\": [x, y, z]}, ...]");
    if (!tsg_jin_is_array(vg) || !tsg_jin_first(vg))
        return tsg_jin_expected(r, &pg, "an array of at least one wanted point", vg);
    if (!tsg_jin_within_count(r, vg, &pg, "targets"))
        return 0;
    in->ntargets = tsg_jin_length(vg);
    if (!(in->targets = calloc(in->ntargets, sizeof *in->targets)))
        return tsg_jin_nomem(r);
    for (e = tsg_jin_first(vg), i = 0; e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(&pg, i), ps = tsg_jin_at_key(&p, "strut"),
                      pe = tsg_jin_at_key(&p, "end"), pa = tsg_jin_at_key(&p, "at");
        const tsg_jin_value *vs, *ve, *va;
        long j;
        if (!tsg_jin_object(r, e, &p) || !tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(target_keys)) ||
            !(vs = tsg_jin_require(r, e, &p, "strut")) || !(va = tsg_jin_require(r, e, &p, "at")) ||
            !tsg_jin_integer(r, vs, &ps, 1, 2147483647L, " (struts are numbered from 1)", &j))
            return 0;
        if ((size_t)j > n)
            return tsg_jin_fail(r, &ps, "strut %ld does not exist (the structure has %zu strut%s)",
                                j, n, n == 1 ? "" : "s");
        in->targets[i].strut = (size_t)j - 1;
        in->targets[i].end = TSG_TOP;
        if ((ve = tsg_jin_get(r, e, &p, "end")) != NULL) {
            const char *end = tsg_jin_is_string(ve) ? tsg_jin_string(ve) : "";
            if (strcmp(end, "top") == 0)
                in->targets[i].end = TSG_TOP;
            else if (strcmp(end, "base") == 0)
                in->targets[i].end = TSG_BASE;
            else
                return tsg_jin_expected(r, &pe, "\"top\" or \"base\"", ve);
        }
        if (!tsg_jin_vector(r, va, &pa, 3, "[x, y, z]", in->targets[i].xyz))
            return 0;
    }
    in->have_actuate = 1;
    return 1;
}

static int read_inverse(tsg_jin_reader *r, const tsg_jin_value *v, const tsg_jin_place *at,
                        const tsg_model *m, tsg_statics_input *in)
{
    tsg_jin_place pl = tsg_jin_at_key(at, "loads"), pa = tsg_jin_at_key(at, "actuate");
    const tsg_jin_value *vl, *va, *e;
    const size_t nn = tsg_model_nnodes(m);
    size_t i;
    if (!tsg_jin_object(r, v, at) || !tsg_jin_keys(r, v, at, TSG_JIN_KEYS(inverse_keys)))
        return 0;
    va = tsg_jin_get(r, v, at, "actuate");
    vl = tsg_jin_get(r, v, at, "loads");
    if (va && vl)
        return tsg_jin_fail(r, at,
                            "give \"loads\" (the loads that hold the configuration) or "
                            "\"actuate\" (the free lengths that do), not both");
    if (va)
        return read_actuate(r, va, &pa, m, in);
    if (!(vl = tsg_jin_require(r, v, at, "loads")))
        return 0;
    if (!tsg_jin_is_array(vl))
        return tsg_jin_expected(r, &pl, "an array of the loads that may act", vl);
    if (!tsg_jin_first(vl))
        return tsg_jin_fail(r, &pl,
                            "no allowed load: give at least one {\"node\": i} or {\"node\": i, "
                            "\"direction\": [dx, dy, dz]}");
    if (!tsg_jin_within_count(r, vl, &pl, "loads"))
        return 0;
    in->nslots = tsg_jin_length(vl);
    if (!(in->slots = calloc(in->nslots, sizeof *in->slots)))
        return tsg_jin_nomem(r);
    for (e = tsg_jin_first(vl), i = 0; e; e = tsg_jin_next(e), i++) {
        tsg_jin_place p = tsg_jin_at_index(&pl, i), pn = tsg_jin_at_key(&p, "node"),
                      pd = tsg_jin_at_key(&p, "direction");
        const tsg_jin_value *vn, *vd;
        long node;
        if (!tsg_jin_object(r, e, &p) || !tsg_jin_keys(r, e, &p, TSG_JIN_KEYS(slot_keys)) ||
            !(vn = tsg_jin_require(r, e, &p, "node")))
            return 0;
        if (!tsg_jin_integer(r, vn, &pn, 1, 2147483647L, " (nodes are numbered from 1)", &node))
            return 0;
        if ((size_t)node > nn)
            return tsg_jin_fail(r, &pn, "node %ld does not exist (the structure has %zu node%s)",
                                node, nn, nn == 1 ? "" : "s");
        in->slots[i].node = (size_t)node - 1;
        if ((vd = tsg_jin_get(r, e, &p, "direction")) != NULL) {
            double *d = in->slots[i].dir;
            if (!tsg_jin_vector(r, vd, &pd, 3, "[dx, dy, dz]", d))
                return 0;
            if (d[0] == 0 && d[1] == 0 && d[2] == 0)
                return tsg_jin_fail(r, &pd,
                                    "a direction cannot be zero (leave \"direction\" out for a "
                                    "load of any direction)");
        }
    }
    in->have_inverse = 1;
    return 1;
}

static int interpret(tsg_jin_reader *r, const tsg_jin_value *root, const void *arg, void *out)
{
    const statics_arg *a = arg;
    tsg_jin_place top = tsg_jin_top(), pp = tsg_jin_at_key(&top, "prestress"),
                  pf = tsg_jin_at_key(&top, "formfind"), pi = tsg_jin_at_key(&top, "inverse");
    const tsg_jin_value *v;
    (void)out;
    if ((v = tsg_jin_member(root, "prestress")) != NULL && !read_prestress(r, v, &pp, a->m, a->in))
        return 0;
    if ((v = tsg_jin_member(root, "formfind")) != NULL && !read_formfind(r, v, &pf, a->m, a->in))
        return 0;
    if ((v = tsg_jin_member(root, "inverse")) != NULL && !read_inverse(r, v, &pi, a->m, a->in))
        return 0;
    return 1;
}

tsg_status tsg_statics_input_read(const char *text, size_t len, const char *name,
                                  const tsg_model *m, tsg_statics_input *in, char *message,
                                  size_t msglen)
{
    tsg_jin_source src;
    statics_arg a;
    int dummy = 0;
    tsg_status st;
    memset(in, 0, sizeof *in);
    memset(&src, 0, sizeof src);
    src.text = text, src.len = len, src.name = name, src.default_name = "<stdin>";
    src.what = "problem", src.max_bytes = (size_t)-1, src.max_count = (size_t)-1;
    a.m = m, a.in = in;
    st = tsg_jin_read(&src, interpret, &a, &dummy, message, msglen);
    if (st == TSG_OK && message && msglen)
        message[0] = '\0';
    return st;
}

void tsg_statics_input_free(tsg_statics_input *in)
{
    if (!in)
        return;
    free(in->coef);
    free(in->tension);
    free(in->q_strut);
    free(in->q_tie);
    free(in->f_strut);
    free(in->f_tie);
    free(in->slots);
    free(in->act_ties);
    free(in->targets);
    memset(in, 0, sizeof *in);
}
