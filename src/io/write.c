/* SPDX-License-Identifier: MIT */
/* Results out: the readable report, the JSON document and the CSV tables of
   docs/output.md, written through the public accessors only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tsg_energy.h"
#include "io/out.h"
#include "tsg_io.h"

/* Significant digits of the readable report (JSON and CSV use %.17g). */
#define REPORT_DIGITS 6
/* Width of a number column of the report: room for "-1.23457e-05". */
#define REPORT_WIDTH 12
/* Entries of a report table smaller than this times the table's largest
   print as 0: they are round-off (the JSON keeps every digit). */
#define REPORT_ZERO 1e-10
/* Two final states whose coordinates differ by less than this (rad, or the
   problem's length unit) are reported as the same equilibrium. */
#define REPORT_SAME_STATE 1e-6
/* Eigenvalues per line of the report. */
#define REPORT_EIG_PER_LINE 6

static const double RAD_TO_DEG = 57.295779513082320876798154814105;

#define NCOLS_REP(c) (sizeof c / sizeof c[0])

static const char *const coord_names[TSG_QPS] = { "a", "b", "eps", "beta" };
static const char *const rigid_names[3] = { "x", "y", "rz" };

/* ---------------------------------------------------------------- shared */

/* Thesis names of strut ends: A_j the top, E_j the base (1-based). */
static void end_name(char *buf, size_t len, size_t strut, tsg_end end)
{
    snprintf(buf, len, "%c%zu", end == TSG_TOP ? 'A' : 'E', strut + 1);
}

/* Name of coordinate 4j + c: "a1", "eps2", ... */
static void coord_name(char *buf, size_t len, size_t index)
{
    snprintf(buf, len, "%s%zu", coord_names[index % TSG_QPS], index / TSG_QPS + 1);
}

/* Overall status word: "converged", "not converged", or the error. */
static const char *overall_status(const tsg_result *r)
{
    switch (tsg_result_status(r)) {
    case TSG_OK: return "converged";
    case TSG_ENOCONV: return "not converged";
    default: return tsg_strerror(tsg_result_status(r));
    }
}

/* Item i of a comma-separated list of names, in JSON quotes if `quoted`. */
static void list_item(FILE *out, size_t i, const char *name, int quoted)
{
    fprintf(out, quoted ? "%s\"%s\"" : "%s%s", i ? ", " : "", name);
}

/* The rigid motions of the result ("x", "y", "rz") as a list. */
static void rigid_list(FILE *out, const tsg_result *r, int quoted)
{
    unsigned mask = tsg_result_rigid_mask(r);
    size_t i, k = 0;
    for (i = 0; i < 3; i++)
        if (mask & (1u << i))
            list_item(out, k++, rigid_names[i], quoted);
}

/* The gauge coordinates held ("a1", "b1", ...) as a list. */
static void gauge_list(FILE *out, const tsg_result *r, int quoted)
{
    size_t i, ng = tsg_result_ngauge(r);
    for (i = 0; i < ng; i++) {
        char name[32];
        if (tsg_model_is_general(tsg_result_model(r)))
            snprintf(name, sizeof name, "q%zu", tsg_result_gauge(r, i) + 1);
        else
            coord_name(name, sizeof name, tsg_result_gauge(r, i));
        list_item(out, i, name, quoted);
    }
}

/* The state at which a path that did not converge stopped: the last one
   stored (tsg_result_status()), or NULL if the path converged. */
static const tsg_step *failed_step(const tsg_result *r, size_t *index)
{
    size_t n = tsg_result_nsteps(r);
    if (tsg_result_status(r) == TSG_OK || n == 0)
        return NULL;
    *index = n - 1;
    return tsg_result_step(r, n - 1);
}

/* "xyz", "z", ...: the components a support holds (text: 4 bytes or
   more). */
static void support_text(unsigned mask, char *text)
{
    size_t k = 0;
    if (mask & TSG_SUPPORT_X)
        text[k++] = 'x';
    if (mask & TSG_SUPPORT_Y)
        text[k++] = 'y';
    if (mask & TSG_SUPPORT_Z)
        text[k++] = 'z';
    text[k] = '\0';
}

/* The dead force on node i of a structure of nodes at load factor lf (the
   sum of its loads times lf, as the energy applies them) into F[3];
   0 if the node carries no load. */
static int node_load(const tsg_model *m, double lf, size_t i, double F[3])
{
    size_t l, node, nl = tsg_model_nnode_loads(m);
    int k, loaded = 0;
    F[0] = F[1] = F[2] = 0;
    for (l = 0; l < nl; l++) {
        double f[3];
        tsg_model_node_load(m, l, &node, f);
        if (node != i)
            continue;
        for (k = 0; k < 3; k++)
            F[k] += lf * f[k];
        loaded = 1;
    }
    return loaded;
}

/* The node positions the TURNING loads of state i of r take their
   direction from, as the solver applies them: x[0] for those that turn in
   steps, the state before (the equilibrium its load step started from; the
   start state, itself), x[1] for those that follow continuously, the state
   itself.  Each is NULL when no load needs it, the state is not held or out
   of memory (the direction is then unknown); free both with free(). */
static void turning_refs(const tsg_result *r, size_t i, double *x[2])
{
    const tsg_model *m = tsg_result_model(r);
    const size_t nl = tsg_model_nloads(m), nn = tsg_model_nnodes(m);
    size_t l;
    int k, need[2] = { 0, 0 };
    for (l = 0; l < nl; l++) {
        const tsg_load *ld = tsg_model_load(m, l);
        if (ld->kind == TSG_LOAD_TURNING)
            need[ld->follow == TSG_FOLLOW_CONTINUOUS] = 1;
    }
    for (k = 0; k < 2; k++) {
        const tsg_step *ref = tsg_result_step(r, k == 0 && i > 0 ? i - 1 : i);
        x[k] = NULL;
        if (!need[k] || !ref || !ref->q || !(x[k] = malloc((3 * nn + 1) * sizeof *x[k])))
            continue;
        tsg_model_node_positions(m, ref->q, x[k]);
    }
}

/* Load l on a strut of a structure of nodes at state i of r, as the
   energy applies it (tsg_model_load_vector_bodies): its force at the
   state's load factor into F[3], the direction of a TURNING force (the
   polar angle of its reference node in x of turning_refs plus the offset,
   radians; NaN for a DEAD load, or when x does not hold it: then F is NaN
   too), the joint moments into M[2].  The reference node is where its
   owner puts it (the strut's own copy agrees within the state's
   constraint_max). */
static void strut_load_at(const tsg_result *r, size_t i, size_t l, double *const x[2], double F[3],
                          double *theta, double M[2])
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_load *ld = tsg_model_load(m, l);
    const double lf = tsg_result_step(r, i)->load_factor;
    const double *xr = x[ld->follow == TSG_FOLLOW_CONTINUOUS];
    size_t nd[2];
    int k;
    *theta = NAN;
    M[0] = lf * ld->moment_eps;
    M[1] = lf * ld->moment_beta;
    if (ld->kind != TSG_LOAD_TURNING) {
        for (k = 0; k < 3; k++)
            F[k] = lf * ld->force[k];
        return;
    }
    F[0] = F[1] = F[2] = NAN;
    if (!xr)
        return;
    tsg_model_strut_nodes(m, ld->strut, nd);
    xr += 3 * nd[ld->reference == TSG_TOP ? 1 : 0];
    *theta = atan2(xr[1], xr[0]) + ld->offset;
    F[0] = lf * ld->magnitude * cos(*theta);
    F[1] = lf * ld->magnitude * sin(*theta);
    F[2] = 0;
}

/* The direction of a strut load (strut_load_at) in degrees from 0 to
   360; NaN stays NaN. */
static double direction_deg(double theta)
{
    double d = fmod(theta * RAD_TO_DEG, 360.0);
    return d < 0 ? d + 360.0 : d;
}

/* The kind of a strut load in the outputs. */
static const char *load_kind_name(const tsg_load *ld)
{
    if (ld->kind != TSG_LOAD_TURNING)
        return "dead";
    return ld->follow == TSG_FOLLOW_CONTINUOUS ? "follower" : "turning";
}

/* The node positions displacements are measured from: those of the start
   state (state 0) when it is held, else the model's start positions
   (NULL: then node i is tsg_model_node(m, i)). */
static const double *start_nodes(const tsg_result *r)
{
    const tsg_step *s0 = tsg_result_step(r, 0);
    return s0 ? s0->nodes : NULL;
}

/* Node i's position in the reference of start_nodes. */
static const double *start_node(const tsg_result *r, const double *x0, size_t i)
{
    return x0 ? x0 + 3 * i : tsg_model_node(tsg_result_model(r), i);
}

static int has_eigenvalues(const tsg_step *s)
{
    return s->eig && (s->computed & TSG_OUTPUT_EIGENVALUES);
}

/* ------------------------------------------------------------------ JSON */

/* n numbers, or n nulls when the state does not hold them (`bit` of
   TSG_OUTPUT_* not computed). */
static void json_item(FILE *out, const tsg_step *s, unsigned bit, const double *x, size_t n)
{
    static const double none[6] = { NAN, NAN, NAN, NAN, NAN, NAN };
    tsg_json_nums(out, (s->computed & bit) ? x : none, n);
}

static void json_loads(FILE *out, const tsg_step *s, size_t n)
{
    size_t j;
    if (!s->lv) {
        fputs("      \"loads\": null,\n", out);
        return;
    }
    fputs("      \"loads\": [\n", out);
    for (j = 0; j < n; j++) {
        const double *lv = s->lv + TSG_LV * j;
        fputs("        {\"force\": ", out);
        tsg_json_nums(out, lv + TSG_LV_F, 3);
        fputs(", \"moment_arm_force\": ", out);
        tsg_json_nums(out, lv + TSG_LV_G, 3);
        fputs(", \"moment_eps\": ", out);
        tsg_json_num(out, lv[TSG_LV_MEPS]);
        fputs(", \"moment_beta\": ", out);
        tsg_json_num(out, lv[TSG_LV_MBETA]);
        fputs(j + 1 < n ? "},\n" : "}\n", out);
    }
    fputs("      ],\n", out);
}

/* Strut `place` of a structure of nodes (rigid and elastic struts in their
   order of addition, *next_bar the first bar not yet passed): its nodes,
   its length in the state (a rigid strut's own, an elastic strut's at
   s->nodes, NaN without them), its axial force and whether it is elastic. */
static int strut_at_place(const tsg_model *m, const tsg_step *s, size_t place, size_t *next_bar,
                          size_t nd[2], double *length, double *force)
{
    const size_t n = tsg_model_nstruts(m);
    const size_t b = *next_bar;
    if (b < tsg_model_nbars(m) && tsg_model_bar_place(m, b) == place) {
        tsg_model_bar(m, b, nd, NULL, NULL);
        *length = NAN;
        if (s->nodes) {
            const double *p = s->nodes + 3 * nd[0], *r = s->nodes + 3 * nd[1];
            *length = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                           (r[2] - p[2]) * (r[2] - p[2]));
        }
        *force = s->strut_force[n + b];
        (*next_bar)++;
        return 1;
    }
    tsg_model_strut_nodes(m, place - b, nd);
    *length = tsg_model_length(m, place - b);
    *force = s->strut_force[place - b];
    return 0;
}

static void json_ties(FILE *out, const tsg_model *m, const tsg_step *s)
{
    size_t i, nt = tsg_model_nties(m);
    fputs("      \"ties\": [", out);
    fputs(nt ? "\n" : "", out);
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        char e1[32], e2[32];
        fputs("        {\"name\": ", out);
        tsg_json_str(out, t->name);
        if (tsg_model_is_general(m)) {
            size_t nd[2];
            tsg_model_tie_nodes(m, i, nd);
            fprintf(out, ", \"nodes\": [%zu, %zu], \"length\": ", nd[0] + 1, nd[1] + 1);
        } else {
            end_name(e1, sizeof e1, t->strut1, t->end1);
            end_name(e2, sizeof e2, t->strut2, t->end2);
            fprintf(out, ", \"ends\": [\"%s\", \"%s\"], \"length\": ", e1, e2);
        }
        tsg_json_num(out, s->tie_length[i]);
        fputs(", \"free_length\": ", out);
        tsg_json_num(out, t->free_length);
        fputs(", \"tension\": ", out);
        tsg_json_num(out, s->tie_tension[i]);
        fputs(", \"plucker\": ", out);
        json_item(out, s, TSG_OUTPUT_PLUCKER, s->plucker + 6 * i, 6);
        fprintf(out, ", \"kind\": \"%s\", \"slack\": %s, \"multiplier\": ",
                t->kind == TSG_TIE_CABLE ? "cable" : "spring", s->slack[i] ? "true" : "false");
        tsg_json_num(out, s->tie_multiplier[i]);
        fputs(i + 1 < nt ? "},\n" : "}\n", out);
    }
    fputs(nt ? "      ],\n" : "],\n", out);
}

/* The axial force of strut j: the component of its base reaction along the
   strut, from the base E to the top A, compression positive (the support
   pushes the strut towards its top); NaN when the state holds no reactions
   or no points. */
static double axial_force(const tsg_step *s, size_t j)
{
    const double *E, *A, *R;
    double d[3], len2 = 0, dot = 0;
    int k;
    if (!s->E || !s->A || !(s->computed & TSG_OUTPUT_NEWTON3))
        return NAN;
    E = s->E + 3 * j, A = s->A + 3 * j, R = s->reaction_force + 3 * j;
    for (k = 0; k < 3; k++) {
        d[k] = A[k] - E[k];
        len2 += d[k] * d[k];
        dot += R[k] * d[k];
    }
    return len2 > 0 ? dot / sqrt(len2) : NAN;
}

static void json_reactions(FILE *out, const tsg_step *s, size_t n)
{
    size_t j;
    fputs("      \"reactions\": [\n", out);
    for (j = 0; j < n; j++) {
        fputs("        {\"force\": ", out);
        json_item(out, s, TSG_OUTPUT_NEWTON3, s->reaction_force + 3 * j, 3);
        fputs(", \"moment\": ", out);
        json_item(out, s, TSG_OUTPUT_NEWTON3, s->reaction_moment + 3 * j, 3);
        fputs(", \"axial_force\": ", out);
        tsg_json_num(out, axial_force(s, j));
        fputs(", \"ground_force\": ", out);
        tsg_json_num(out, s->ground_multiplier[j]);
        fputs(", \"slot_force\": ", out);
        tsg_json_nums(out, s->slot_force + 2 * j, 2);
        fputs(j + 1 < n ? "},\n" : "}\n", out);
    }
    fputs("      ],\n", out);
}

static void json_stability(FILE *out, const tsg_step *s)
{
    fputs("      \"stability\": {\"class\": ", out);
    tsg_json_str(out, tsg_stab_class_name(s->stab_class));
    fprintf(out, ", \"index\": %zu, \"eigenvalues\": ", s->stab_index);
    if (has_eigenvalues(s))
        tsg_json_nums(out, s->eig, s->neig);
    else
        fputs("null", out);
    fprintf(out, ", \"rigid_modes\": %zu, \"line_index\": ", s->rigid_modes);
    tsg_json_num(out, s->line_index);
    fputs("}\n", out);
}

/* `"key": number,` on a line of its own. */
static void json_field(FILE *out, const char *key, double x)
{
    fprintf(out, "      \"%s\": ", key);
    tsg_json_num(out, x);
    fputs(",\n", out);
}

/* The "computed" list of a state. */
static void json_computed(FILE *out, const tsg_step *s)
{
    unsigned bit;
    int first = 1;
    fputs("      \"computed\": [", out);
    for (bit = 1; bit < TSG_OUTPUT_ALL; bit <<= 1)
        if (s->computed & bit) {
            fputs(first ? "" : ", ", out);
            tsg_json_str(out, tsg_output_name(bit));
            first = 0;
        }
    fputs("],\n", out);
}

/* A state of a structure of nodes (docs/output.md, "States of a structure
   of nodes"): its nodes, the struts' axial forces, the ties, the reactions
   at the supported nodes and the nodal verification. */
/* The contact distances of s (TSG_OUTPUT_CONTACT), with the lowest node
   when min_height (the thesis states' place for it). */
static void json_contact(FILE *out, const tsg_model *m, const tsg_step *s, int min_height)
{
    fprintf(out, "      \"contact\": {\"strut_distance\": ");
    tsg_json_num(out, s->strut_distance);
    fprintf(out, ", \"struts\": [%zu, %zu], \"tie_distance\": ", s->strut_pair[0] + 1,
            s->strut_pair[1] + 1);
    tsg_json_num(out, s->tie_distance);
    fputs(", \"tie\": ", out);
    tsg_json_str(out, tsg_model_nties(m) ? tsg_model_tie(m, s->tie_strut[0])->name : NULL);
    fprintf(out, ", \"tie_strut\": %zu, \"touching\": %s", s->tie_strut[1] + 1,
            !(s->computed & TSG_OUTPUT_CONTACT) ? "null"
            : s->touching                       ? "true"
                                                : "false");
    if (min_height) {
        fputs(", \"min_height\": ", out);
        tsg_json_num(out, s->min_height);
    }
    fputs("},\n", out);
}

/* "strut_loads": every load on a strut of a structure of nodes at state i
   (strut_load_at), in the order of the model's loads. */
static void json_strut_loads(FILE *out, const tsg_result *r, size_t i)
{
    const tsg_model *m = tsg_result_model(r);
    const size_t nl = tsg_model_nloads(m);
    size_t l;
    double *x[2];
    turning_refs(r, i, x);
    fputs(nl ? "      \"strut_loads\": [\n" : "      \"strut_loads\": [", out);
    for (l = 0; l < nl; l++) {
        const tsg_load *ld = tsg_model_load(m, l);
        double F[3], theta, M[2];
        strut_load_at(r, i, l, x, F, &theta, M);
        fprintf(out, "        {\"load\": %zu, \"strut\": %zu, \"kind\": \"%s\", \"at\": ", l + 1,
                tsg_model_strut_place(m, ld->strut) + 1, load_kind_name(ld));
        tsg_json_num(out, ld->at);
        fputs(", \"force\": ", out);
        tsg_json_nums(out, F, 3);
        fputs(", \"direction_deg\": ", out);
        tsg_json_num(out, direction_deg(theta));
        fputs(", \"moment_eps\": ", out);
        tsg_json_num(out, M[0]);
        fputs(", \"moment_beta\": ", out);
        tsg_json_num(out, M[1]);
        fputs(l + 1 < nl ? "},\n" : "}\n", out);
    }
    fputs(nl ? "      ],\n" : "],\n", out);
    free(x[0]), free(x[1]);
}

static void json_step_nodes(FILE *out, const tsg_result *r, size_t i)
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *s = tsg_result_step(r, i);
    const size_t n = tsg_model_nstruts(m) + tsg_model_nbars(m), nn = tsg_model_nnodes(m);
    size_t j, listed = 0, bar = 0;
    tsg_json_rows(out, "nodes", s->nodes, nn, 3);
    fputs(n ? "      \"struts\": [\n" : "      \"struts\": [", out);
    for (j = 0; j < n; j++) {
        size_t nd[2];
        double length, force;
        const int elastic = strut_at_place(m, s, j, &bar, nd, &length, &force);
        fprintf(out, "        {\"nodes\": [%zu, %zu], \"length\": ", nd[0] + 1, nd[1] + 1);
        tsg_json_num(out, length);
        fputs(", \"force\": ", out);
        tsg_json_num(out, force);
        fputs(elastic ? ", \"elastic\": true" : "", out);
        fputs(j + 1 < n ? "},\n" : "}\n", out);
    }
    fputs(n ? "      ],\n" : "],\n", out);
    json_ties(out, m, s);
    tsg_json_reactions(out, m, s->node_reaction);
    fputs("      \"loads\": [", out);
    for (j = 0; j < nn; j++) {
        double F[3];
        if (!node_load(m, s->load_factor, j, F))
            continue;
        fprintf(out, "%s        {\"node\": %zu, \"force\": ", listed++ ? ",\n" : "\n", j + 1);
        tsg_json_nums(out, F, 3);
        fputs("}", out);
    }
    fputs(listed ? "\n      ],\n" : "],\n", out);
    json_strut_loads(out, r, i);
    json_field(out, "residual_max", s->residual_max);
    json_field(out, "residual_scale", s->residual_scale);
    json_field(out, "nodal_imbalance", s->nodal_imbalance);
    json_field(out, "reaction_balance", s->reaction_balance);
    json_field(out, "constraint_max", s->constraint_max);
    json_field(out, "newton3_max", s->newton3_max);
    fprintf(out, "      \"slack_ties\": %zu,\n", s->nslack);
    json_computed(out, s);
    json_field(out, "min_height", s->min_height);
    json_contact(out, m, s, 0);
    json_stability(out, s);
}

/* One element of "steps", without the comma or newline that follow it. */
static void json_step(FILE *out, const tsg_result *r, size_t i)
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *s = tsg_result_step(r, i);
    size_t n = tsg_model_nstruts(m);
    fputs("    {\n", out);
    json_field(out, "load_factor", s->load_factor);
    fprintf(out, "      \"converged\": %s,\n", s->converged ? "true" : "false");
    fputs("      \"status\": ", out);
    tsg_json_str(out, tsg_strerror(s->status));
    fprintf(out, ",\n      \"iterations\": %d,\n", s->iterations);
    json_field(out, "pi", s->pi);
    fprintf(out, "      \"snap_through\": %s,\n", s->snap_through ? "true" : "false");
    if (tsg_model_is_general(m)) {
        json_step_nodes(out, r, i);
        fputs("    }", out);
        return;
    }
    tsg_json_rows(out, "q", s->q, n, TSG_QPS);
    tsg_json_rows(out, "E", s->E, n, 3);
    tsg_json_rows(out, "A", s->A, n, 3);
    json_loads(out, s, n);
    json_ties(out, m, s);
    json_reactions(out, s, n);
    json_field(out, "residual_max", s->residual_max);
    json_field(out, "residual_scale", s->residual_scale);
    json_field(out, "newton3_max", s->newton3_max);
    fprintf(out,
            "      \"slack_ties\": %zu,\n      \"constrained\": %s,\n"
            "      \"active_constraints\": %zu,\n      \"polished\": %s,\n",
            s->nslack, s->constrained ? "true" : "false", s->nactive,
            s->polished ? "true" : "false");
    json_computed(out, s);
    json_contact(out, m, s, 1);
    json_field(out, "complementarity", s->complementarity);
    json_field(out, "infeasibility", s->infeasibility);
    json_stability(out, s);
    fputs("    }", out);
}

/* The JSON document up to the opening of "steps". */
static void json_head(FILE *out, const tsg_problem *problem, const tsg_result *result)
{
    const tsg_model *m = tsg_result_model(result);
    size_t ns = tsg_result_nsteps(result);
    double yin[4];

    fputs("{\n  \"status\": ", out);
    tsg_json_str(out, overall_status(result));
    fputs(",\n  \"message\": ", out);
    tsg_json_str(out, tsg_result_message(result));
    fputs(",\n  \"method\": ", out);
    tsg_json_str(out, tsg_method_name(tsg_result_method(result)));
    fputs(",\n  \"source\": ", out);
    tsg_json_str(out, problem ? tsg_problem_source(problem) : NULL);
    fputs(",\n  \"description\": ", out);
    tsg_json_str(out, problem ? tsg_problem_description(problem) : NULL);
    fputs(",\n  \"units\": ", out);
    tsg_json_units(out, problem);
    fprintf(out, ",\n  \"struts\": %zu,\n  \"ties_count\": %zu,\n  \"rigid_motions\": [",
            tsg_model_nstruts(m), tsg_model_nties(m));
    rigid_list(out, result, 1);
    fputs("],\n  \"gauge\": [", out);
    gauge_list(out, result, 1);
    fputs("],\n  \"yin\": ", out);
    if (tsg_result_yin(result, yin)) {
        fputs("{\"R_B\": ", out);
        tsg_json_num(out, yin[0]);
        fputs(", \"R_T\": ", out);
        tsg_json_num(out, yin[1]);
        fputs(", \"L\": ", out);
        tsg_json_num(out, yin[2]);
        fputs(", \"H\": ", out);
        tsg_json_num(out, yin[3]);
        fputs("}", out);
    } else {
        fputs("null", out);
    }
    fputs(",\n  \"first_slack\": ", out);
    {
        size_t first = tsg_result_first_slack(result);
        if (first < ns) {
            const tsg_step *s = tsg_result_step(result, first);
            size_t k, nt = tsg_model_nties(m), listed = 0;
            fprintf(out, "{\"step\": %zu, \"load_factor\": ", first);
            tsg_json_num(out, s->load_factor);
            fputs(", \"ties\": [", out);
            for (k = 0; k < nt; k++)
                if (s->slack[k]) {
                    fputs(listed++ ? ", " : "", out);
                    tsg_json_str(out, tsg_model_tie(m, k)->name);
                }
            fputs("]}", out);
        } else {
            fputs("null", out);
        }
    }
    fputs(",\n  \"slack_event\": ", out);
    {
        tsg_slack_event ev;
        if (tsg_result_slack_event(result, &ev)) {
            fprintf(out, "{\"step\": %zu, \"tie\": ", ev.step);
            tsg_json_str(out, tsg_model_tie(m, ev.tie)->name);
            fputs(", \"load_factor\": ", out);
            tsg_json_num(out, ev.load_factor);
            fprintf(out, ", \"located\": %s}", ev.located ? "true" : "false");
        } else {
            fputs("null", out);
        }
    }
    fputs(",\n  \"snap_throughs\": [", out);
    {
        size_t k;
        for (k = 0; k < tsg_result_nsnaps(result); k++) {
            const tsg_snap_event *e = tsg_result_snap(result, k);
            fprintf(out, "%s{\"step\": %zu, \"from_load_factor\": ", k ? ", " : "", e->step);
            tsg_json_num(out, e->from_load_factor);
            fputs(", \"to_load_factor\": ", out);
            tsg_json_num(out, e->to_load_factor);
            fputs(", \"branch_ends\": [", out);
            tsg_json_num(out, e->lo);
            fputs(", ", out);
            tsg_json_num(out, e->hi);
            fputs("], \"jump\": ", out);
            tsg_json_num(out, e->jump);
            fputs(", \"pi_before\": ", out);
            tsg_json_num(out, e->pi_before);
            fputs(", \"pi_after\": ", out);
            tsg_json_num(out, e->pi_after);
            fputs(", \"class\": ", out);
            tsg_json_str(out, tsg_stab_class_name(e->to_class));
            fprintf(out, ", \"index\": %zu}", e->to_index);
        }
    }
    fputs("]", out);
    fputs(",\n  \"newton_comparison\": ", out);
    {
        tsg_newton_comparison c;
        if (tsg_result_newton_comparison(result, &c)) {
            fprintf(out, "{\"converged\": %s, \"class\": ", c.converged ? "true" : "false");
            tsg_json_str(out, tsg_stab_class_name(c.stab_class));
            fprintf(out, ", \"index\": %zu, \"load_factor\": ", c.stab_index);
            tsg_json_num(out, c.load_factor);
            fputs(", \"max_difference\": ", out);
            tsg_json_num(out, c.max_difference);
            fputs("}", out);
        } else {
            fputs("null", out);
        }
    }
    fputs(",\n  \"steps\": [\n", out);
}

/* ---------------------------------------------------------------- report */

static const char *plural(long n)
{
    return n == 1 ? "" : "s";
}

/* A number of a report table; entries within `zero` of 0 (round-off relative
   to the table, REPORT_ZERO) print as 0. */
static void rep_num(FILE *out, double x, double zero)
{
    if (fabs(x) <= zero)
        x = 0; /* also turns -0 into 0 */
    fprintf(out, " %*.*g", REPORT_WIDTH, REPORT_DIGITS, x);
}

/* Largest |x[i]| times REPORT_ZERO: the round-off level of a table. */
static double zero_level(const double *x, size_t n, size_t stride)
{
    double big = 0;
    size_t i;
    for (i = 0; i < n; i++)
        big = fmax(big, fabs(x[i * stride]));
    return REPORT_ZERO * big;
}

static void rep_heading(FILE *out, const char *const *labels, const char *const *cols, size_t n)
{
    size_t i;
    fprintf(out, "  %-7s", labels[0]);
    if (labels[1])
        fprintf(out, " %-7s", labels[1]);
    for (i = 0; i < n; i++)
        fprintf(out, " %*s", REPORT_WIDTH, cols[i]);
    fputc('\n', out);
}

/* Fills row (ncols numbers) for strut j of state s. */
typedef void (*row_fn)(const tsg_step *s, size_t j, double *row);

#define MAX_COLS 7

/* A table with one row per strut: a pass for the round-off level, then the
   rows. */
static void rep_strut_table(FILE *out, const char *title, const char *const *cols, size_t ncols,
                            const tsg_step *s, size_t n, row_fn fill)
{
    static const char *const labels[2] = { "strut", NULL };
    double row[MAX_COLS], zero = 0;
    size_t i, j;
    for (j = 0; j < n; j++) {
        fill(s, j, row);
        zero = fmax(zero, zero_level(row, ncols, 1));
    }
    fprintf(out, "\n  %s\n", title);
    rep_heading(out, labels, cols, ncols);
    for (j = 0; j < n; j++) {
        fill(s, j, row);
        fprintf(out, "  %-7zu", j + 1);
        for (i = 0; i < ncols; i++)
            rep_num(out, row[i], zero);
        fputc('\n', out);
    }
}

static void coordinate_row(const tsg_step *s, size_t j, double *row)
{
    const double *q = s->q + TSG_QPS * j;
    row[0] = q[TSG_Q_A];
    row[1] = q[TSG_Q_B];
    row[2] = q[TSG_Q_EPS];
    row[3] = q[TSG_Q_BETA];
    row[4] = q[TSG_Q_EPS] * RAD_TO_DEG;
    row[5] = q[TSG_Q_BETA] * RAD_TO_DEG;
}

static void pair_row(const double *u, const double *v, size_t j, double *row)
{
    memcpy(row, u + 3 * j, 3 * sizeof *row);
    memcpy(row + 3, v + 3 * j, 3 * sizeof *row);
}

static void point_row(const tsg_step *s, size_t j, double *row)
{
    pair_row(s->E, s->A, j, row);
}

static void reaction_row(const tsg_step *s, size_t j, double *row)
{
    pair_row(s->reaction_force, s->reaction_moment, j, row);
    row[6] = axial_force(s, j);
}

static void load_row(const tsg_step *s, size_t j, double *row)
{
    const double *lv = s->lv + TSG_LV * j;
    memcpy(row, lv + TSG_LV_F, 3 * sizeof *row);
    row[3] = lv[TSG_LV_MEPS];
    row[4] = lv[TSG_LV_MBETA];
}

/* "step 7 of 10 (load factor 0.7)" or "the start state (load factor 0)". */
static void rep_step_name(FILE *out, size_t index, size_t nsteps, double load_factor)
{
    if (index == 0)
        fputs("the start state (load factor 0)", out);
    else
        fprintf(out, "step %zu of %zu (load factor %.*g)", index, nsteps, REPORT_DIGITS,
                load_factor);
}

/* Whether a spring tie of state s carries a compression (a negative
   tension): a valid state of the spring model's equations that no cable
   structure has. */
static int compressed_spring(const tsg_model *m, const tsg_step *s, size_t i)
{
    /* a tie held at its free length by solver.tension (a multiplier) is
       slack, not pushing; a tension that prints as zero is round-off */
    const size_t nt = tsg_model_nties(m);
    return s->slack[i] && tsg_model_tie(m, i)->kind == TSG_TIE_SPRING &&
           !(s->tie_multiplier && s->tie_multiplier[i] > 0) &&
           s->tie_tension[i] < -zero_level(s->tie_tension, nt, 1);
}

static int compressed_springs(const tsg_model *m, const tsg_step *s)
{
    size_t i, nt = tsg_model_nties(m);
    for (i = 0; i < nt; i++)
        if (compressed_spring(m, s, i))
            return 1;
    return 0;
}

/* The plain statement of a failed path, used at the top and at the end. */
static void rep_failure(FILE *out, const tsg_problem *p, const tsg_result *r)
{
    size_t index = 0;
    const tsg_step *s = failed_step(r, &index);
    fputs("NOT CONVERGED: ", out);
    if (!s) {
        fprintf(out, "%s\n", tsg_result_message(r));
        return;
    }
    rep_step_name(out, index, tsg_result_load_steps(r), s->load_factor);
    fprintf(out, " failed after %d iteration%s (%s);\n  it reached residual max %.4g",
            s->iterations, plural(s->iterations), tsg_strerror(s->status), s->residual_max);
    if (p) {
        /* a minimiser's state that was not polished answers to kkt_tol */
        const tsg_options *o = tsg_problem_options_const(p);
        const int kkt = tsg_result_method(r) != TSG_METHOD_NEWTON && !s->polished;
        fprintf(out, " against a tolerance of %.4g (%s)",
                (kkt ? o->kkt_tol : o->ftol) * s->residual_scale, kkt ? "kkt_tol" : "ftol");
    }
    fputs(".\n", out);
    if (index > 1)
        fprintf(out,
                "  Steps 1 to %zu converged; the state shown last is what step %zu "
                "reached.\n",
                index - 1, index);
    else
        fputs("  No load step converged; the state shown last is what step 1 reached.\n", out);
    fprintf(out, "  Solver: %s\n", tsg_result_message(r));
}

/* The snap-through event of state `index`, or NULL. */
static const tsg_snap_event *snap_of(const tsg_result *r, size_t index)
{
    size_t k;
    for (k = 0; k < tsg_result_nsnaps(r); k++)
        if (tsg_result_snap(r, k)->step == index)
            return tsg_result_snap(r, k);
    return NULL;
}

/* What a snap-through event says, after its first words. */
static void rep_snap_text(FILE *out, const tsg_model *m, const tsg_snap_event *e)
{
    fprintf(out,
            "the branch of the state before ends between load factors %.*g and %.*g (a fold); "
            "the structure snaps through to a %s (index %zu), %s moving by up to %.4g, "
            "Pi %.*g -> %.*g\n",
            REPORT_DIGITS, e->lo, REPORT_DIGITS, e->hi, tsg_stab_class_name(e->to_class),
            e->to_index, tsg_model_is_general(m) ? "a node" : "a base or top", e->jump,
            REPORT_DIGITS, e->pi_before, REPORT_DIGITS, e->pi_after);
}

/* The report's "snap-through:" lines: each load step whose branch ended
   within it. */
static void rep_snaps(FILE *out, const tsg_result *r)
{
    const tsg_model *m = tsg_result_model(r);
    size_t k;
    for (k = 0; k < tsg_result_nsnaps(r); k++) {
        const tsg_snap_event *e = tsg_result_snap(r, k);
        fprintf(out, "%sbetween load factors %.*g and %.*g (the branch ends near %.4g): ",
                k ? "                 " : "  snap-through:  ", REPORT_DIGITS, e->from_load_factor,
                REPORT_DIGITS, e->to_load_factor, 0.5 * (e->lo + e->hi));
        rep_snap_text(out, m, e);
    }
}

/* The report's "tensegrity:" line: the first state with a slack tie, and
   where the first tie reaches its free length. */
static void rep_tensegrity(FILE *out, const tsg_result *r)
{
    const tsg_model *m = tsg_result_model(r);
    const size_t nsteps = tsg_result_load_steps(r);
    size_t first = tsg_result_first_slack(r), k, nt2 = tsg_model_nties(m), listed = 0;
    if (first < tsg_result_nsteps(r)) {
        const tsg_step *s = tsg_result_step(r, first);
        fputs("  tensegrity:    LOST at ", out);
        rep_step_name(out, first, nsteps, s->load_factor);
        fputs(": slack ", out);
        for (k = 0; k < nt2; k++)
            if (s->slack[k])
                fprintf(out, "%s%s", listed++ ? ", " : "", tsg_model_tie(m, k)->name);
        fputc('\n', out);
        if (compressed_springs(m, s))
            fputs("                 spring ties IN COMPRESSION in that state: the spring "
                  "model lets a tie push, which no cable can (\"tie_model\": \"cable\" "
                  "is the physical model: docs/problem-format.md)\n",
                  out);
        {
            tsg_slack_event ev;
            if (tsg_result_slack_event(r, &ev) && ev.located)
                fprintf(out,
                        "                 %s reaches its free length first, at load "
                        "factor %.10g (located along Newton's path)\n",
                        tsg_model_tie(m, ev.tie)->name, ev.load_factor);
        }
    } else if (nt2) {
        fputs("  tensegrity:    every tie taut in every state\n", out);
    }
}

/* The report's "stability:" lines: the events between the fixed steps,
   changes of the stability class, and whether tensegrity path can locate
   them: it follows the unconstrained equilibria from the start, and cannot
   begin where the start is singular (no stiffness holds it). */
static void rep_stability_changes(FILE *out, const tsg_result *r)
{
    size_t k, nc = tsg_result_nchanges(r);
    const tsg_step *s0 = tsg_result_step(r, 0);
    for (k = 0; k < nc; k++) {
        const tsg_stab_change *c = tsg_result_change(r, k);
        const int from0 = c->from_class == TSG_STAB_SINGULAR;
        const int to0 = c->to_class == TSG_STAB_SINGULAR;
        fputs(k ? "                 " : "  stability:     ", out);
        fprintf(out,
                "%s (index %zu) at load factor %.*g, %s (index %zu) at %.*g: an "
                "eigenvalue %s between them",
                tsg_stab_class_name(c->from_class), c->from_index, REPORT_DIGITS,
                c->from_load_factor, tsg_stab_class_name(c->to_class), c->to_index, REPORT_DIGITS,
                c->to_load_factor,
                from0 && to0 ? "changed at zero"
                : from0      ? "left zero"
                : to0        ? "reached zero"
                             : "crossed zero");
        if (tsg_model_is_general(tsg_result_model(r)))
            fputs(" (tensegrity path does not follow structures of nodes yet)\n", out);
        else if (c->constrained)
            fputs(" (constrained states: tensegrity path follows the unconstrained "
                  "equilibria)\n",
                  out);
        else if (s0 && s0->stab_class == TSG_STAB_SINGULAR)
            fputs(" (tensegrity path cannot locate it: the start state is singular, no "
                  "stiffness holds it)\n",
                  out);
        else if (s0 && s0->stab_class != TSG_STAB_UNKNOWN)
            fputs(" (tensegrity path locates it)\n", out);
        else
            fputc('\n', out);
    }
}

/* The report's "vs Newton:" line: a minimiser's path against Newton's
   along the same load path. */
static void rep_vs_newton(FILE *out, const tsg_result *r)
{
    tsg_newton_comparison c;
    const char *what = tsg_model_is_general(tsg_result_model(r)) ? "nodes" : "bases and tops";
    if (tsg_result_newton_comparison(r, &c)) {
        if (!c.converged)
            fprintf(out,
                    "  vs Newton:     Newton along the same load path did not converge "
                    "(its last equilibrium: %s, index %zu, at load factor %.*g)\n",
                    tsg_stab_class_name(c.stab_class), c.stab_index, REPORT_DIGITS, c.load_factor);
        else if (isnan(c.max_difference))
            fprintf(out,
                    "  vs Newton:     not compared: the last states are at different "
                    "load factors (Newton's, a %s of index %zu, at %.*g)\n",
                    tsg_stab_class_name(c.stab_class), c.stab_index, REPORT_DIGITS, c.load_factor);
        else if (c.max_difference <= REPORT_SAME_STATE)
            fprintf(out,
                    "  vs Newton:     the same equilibrium as Newton along the same "
                    "load path (%s within %.3g)\n",
                    what, c.max_difference);
        else
            fprintf(out,
                    "  vs Newton:     NOT the equilibrium Newton reaches along the same "
                    "load path: Newton's is a %s (index %zu); %s differs by %.4g\n",
                    tsg_stab_class_name(c.stab_class), c.stab_index,
                    tsg_model_is_general(tsg_result_model(r)) ? "a node" : "a base or top",
                    c.max_difference);
    }
}

/* The structure line of a structure of nodes. */
static void rep_structure_nodes(FILE *out, const tsg_model *m)
{
    const size_t nn = tsg_model_nnodes(m), nb = tsg_model_nbars(m), n = tsg_model_nstruts(m) + nb,
                 nt = tsg_model_nties(m), nl = tsg_model_nnode_loads(m), neq = tsg_model_neq(m);
    size_t i, ns = 0;
    char elastic[48] = "", gravity[64] = "";
    for (i = 0; i < nn; i++)
        ns += tsg_model_supported(m, i) != 0;
    if (nb)
        snprintf(elastic, sizeof elastic, " (%zu elastic)", nb);
    if (tsg_model_gravity(m) > 0)
        snprintf(gravity, sizeof gravity, ", each strut's weight %.*g", REPORT_DIGITS,
                 tsg_model_gravity(m));
    fprintf(out,
            "  structure:     %zu node%s (%zu supported), %zu strut%s%s, %zu tie%s, %zu load%s "
            "at nodes%s; %zu coordinates, %zu constraint%s\n",
            nn, plural((long)nn), ns, n, plural((long)n), elastic, nt, plural((long)nt), nl,
            plural((long)nl), gravity, tsg_model_nq(m), neq, plural((long)neq));
}

static void rep_header(FILE *out, const tsg_problem *p, const tsg_result *r)
{
    const tsg_model *m = tsg_result_model(r);
    size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), nl = tsg_model_nloads(m);
    size_t nsteps = tsg_result_load_steps(r);
    const char *source = p ? tsg_problem_source(p) : NULL;
    double yin[4];

    fputs("Tensegrity static analysis\n", out);
    fprintf(out, "  problem:       %s\n", source ? source : "(no source given)");
    if (p && tsg_problem_description(p))
        fprintf(out, "  description:   %s\n", tsg_problem_description(p));
    if (tsg_model_is_general(m))
        rep_structure_nodes(out, m);
    else
        fprintf(out,
                "  structure:     %zu strut%s, %zu tie%s, %zu load%s; %zu of %zu coordinates "
                "free\n",
                n, plural((long)n), nt, plural((long)nt), nl, plural((long)nl), tsg_model_nfree(m),
                TSG_QPS * n);
    fprintf(out, "  load path:     %zu step%s to load factor 1, method %s\n", nsteps,
            plural((long)nsteps), tsg_method_name(tsg_result_method(r)));
    fputs("  rigid motions: ", out);
    if (tsg_model_is_general(m)) {
        /* a structure of nodes: its gauge modes in 3D (translations and
           rotations that leave Pi unchanged) */
        const size_t nm = tsg_result_gauge_modes(r, NULL, NULL);
        if (nm)
            fprintf(out, "%zu (translations and rotations that leave Pi unchanged)", nm);
        else
            fputs("none", out);
    } else {
        if (!tsg_result_rigid_mask(r))
            fputs("none", out);
        rigid_list(out, r, 0);
    }
    if (tsg_result_ngauge(r)) {
        fputs("; gauge held: ", out);
        gauge_list(out, r, 0);
    }
    fputc('\n', out);
    if (tsg_result_yin(r, yin))
        fprintf(out, "  unloaded prism (Yin): R_B = %.*g, R_T = %.*g, L = %.*g, H = %.*g\n",
                REPORT_DIGITS, yin[0], REPORT_DIGITS, yin[1], REPORT_DIGITS, yin[2], REPORT_DIGITS,
                yin[3]);
    if (tsg_problem_unit(p, TSG_UNIT_LENGTH))
        fprintf(out, "  units:         length %s, force %s (moments and energies %s %s)\n",
                tsg_problem_unit(p, TSG_UNIT_LENGTH), tsg_problem_unit(p, TSG_UNIT_FORCE),
                tsg_problem_unit(p, TSG_UNIT_FORCE), tsg_problem_unit(p, TSG_UNIT_LENGTH));
    else
        fputs("  units:         those of the problem file\n", out);
    rep_tensegrity(out, r);
    rep_snaps(out, r);
    rep_stability_changes(out, r);
    rep_vs_newton(out, r);
    if (tsg_result_status(r) == TSG_OK && tsg_result_nsnaps(r)) {
        fprintf(out,
                "  status:        converged at every step, with %zu snap-through%s (the "
                "structure leaves its branch)\n",
                tsg_result_nsnaps(r), plural((long)tsg_result_nsnaps(r)));
    } else if (tsg_result_status(r) == TSG_OK) {
        fputs("  status:        converged at every step\n", out);
    } else {
        fprintf(out, "  status:        %s\n\n", overall_status(r));
        rep_failure(out, p, r);
    }
}

static void rep_ties(FILE *out, const tsg_model *m, const tsg_step *s)
{
    static const char *const labels[2] = { "tie", "ends" };
    static const char *const cols[3] = { "length", "free length", "tension" };
    size_t i, nt = tsg_model_nties(m), slack = 0;
    double zero;
    if (!nt)
        return;
    zero = fmax(zero_level(s->tie_length, nt, 1), zero_level(s->tie_tension, nt, 1));
    fputs("\n  Ties\n", out);
    rep_heading(out, labels, cols, 3);
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        char e1[32], e2[32], ends[80];
        if (tsg_model_is_general(m)) {
            size_t nd[2];
            tsg_model_tie_nodes(m, i, nd);
            snprintf(ends, sizeof ends, "%zu-%zu", nd[0] + 1, nd[1] + 1);
        } else {
            end_name(e1, sizeof e1, t->strut1, t->end1);
            end_name(e2, sizeof e2, t->strut2, t->end2);
            snprintf(ends, sizeof ends, "%s-%s", e1, e2);
        }
        fprintf(out, "  %-7s %-7s", t->name, ends);
        rep_num(out, s->tie_length[i], zero);
        rep_num(out, t->free_length, zero);
        rep_num(out, s->tie_tension[i], zero);
        if (compressed_spring(m, s, i)) {
            /* a spring tie shorter than its free length pushes: a cable
               cannot, so the state is not a tensegrity's */
            fputs("  IN COMPRESSION: a cable cannot push (\"tie_model\": \"cable\" is the "
                  "physical model)",
                  out);
            slack++;
        } else if (s->slack[i]) {
            fputs("  SLACK", out);
            if (s->tie_multiplier[i] > 0)
                fprintf(out,
                        " (held at its free length; it would have to carry a "
                        "compression of %.*g)",
                        REPORT_DIGITS, s->tie_multiplier[i]);
            slack++;
        }
        fputc('\n', out);
    }
    if (slack)
        fprintf(out,
                "  %zu tie%s SLACK (at or below the free length)%s: not a tensegrity in "
                "this state\n",
                slack, plural((long)slack),
                compressed_springs(m, s)
                    ? ", the spring ties among them IN COMPRESSION, pushing as no cable can"
                    : "");
}

static void rep_stability(FILE *out, const tsg_step *s)
{
    size_t i;
    double zero;
    if (s->stab_class == TSG_STAB_UNKNOWN && !has_eigenvalues(s)) {
        fputs("  stability:     not computed\n", out);
        return;
    }
    fprintf(out,
            "  stability:     %s, index %zu (negative eigenvalues), %zu rigid mode%s "
            "projected out\n",
            tsg_stab_class_name(s->stab_class), s->stab_index, s->rigid_modes,
            plural((long)s->rigid_modes));
    if (isfinite(s->line_index))
        fprintf(out,
                "  tie-line index: %.6g (least singular value of the ties' elongations per "
                "unit motion)\n",
                s->line_index);
    if (!has_eigenvalues(s))
        return;
    /* 0 for exactly the eigenvalues the class counts as zero */
    zero = isfinite(s->eig_zero) ? s->eig_zero : zero_level(s->eig, s->neig, 1);
    if (isfinite(s->eig_zero))
        fprintf(out, "  eigenvalues (%zu; zero within %.3g):", s->neig, s->eig_zero);
    else
        fprintf(out, "  eigenvalues (%zu):", s->neig);
    for (i = 0; i < s->neig; i++) {
        if (i % REPORT_EIG_PER_LINE == 0)
            fputs("\n   ", out);
        rep_num(out, s->eig[i], zero);
    }
    fputc('\n', out);
}

/* A table of rows of ncols numbers (x, row after row), the first column
   the label's number (ids, 1-based) and a text (texts, may be NULL). */
static void rep_table(FILE *out, const char *title, const char *const labels[2],
                      const char *const *cols, size_t ncols, const double *x, size_t nrows,
                      const size_t *ids, char (*texts)[24])
{
    double zero = 0;
    size_t i, j;
    for (j = 0; j < nrows; j++)
        zero = fmax(zero, zero_level(x + ncols * j, ncols, 1));
    fprintf(out, "\n  %s\n", title);
    rep_heading(out, labels, cols, ncols);
    for (j = 0; j < nrows; j++) {
        fprintf(out, "  %-7zu", ids[j] + 1);
        if (texts)
            fprintf(out, " %-7s", texts[j]);
        for (i = 0; i < ncols; i++)
            rep_num(out, x[ncols * j + i], zero);
        fputc('\n', out);
    }
}

/* The report's table of the loads on struts of a structure of nodes at
   state i (strut_load_at): one row per load, the strut by its number in
   the problem file; "-" for the direction of a dead load. */
static void rep_strut_loads(FILE *out, const tsg_result *r, size_t i)
{
    static const char *const labels[2] = { "strut", "kind" };
    static const char *const cols[] = { "at", "F.x", "F.y", "F.z", "dir(deg)", "M_eps", "M_beta" };
    const tsg_model *m = tsg_result_model(r);
    const size_t nl = tsg_model_nloads(m);
    double zero = 0, *x[2];
    size_t l, k;
    turning_refs(r, i, x);
    for (l = 0; l < nl; l++) {
        double F[3], theta, M[2];
        strut_load_at(r, i, l, x, F, &theta, M);
        for (k = 0; k < 3; k++)
            zero = fmax(zero, fabs(F[k]) * REPORT_ZERO);
    }
    fputs("\n  Applied loads on struts (at: from the strut's first node; dir: the turning "
          "force's)\n",
          out);
    rep_heading(out, labels, cols, NCOLS_REP(cols));
    for (l = 0; l < nl; l++) {
        const tsg_load *ld = tsg_model_load(m, l);
        double F[3], theta, M[2];
        strut_load_at(r, i, l, x, F, &theta, M);
        fprintf(out, "  %-7zu %-7s", tsg_model_strut_place(m, ld->strut) + 1, load_kind_name(ld));
        rep_num(out, ld->at, 0);
        for (k = 0; k < 3; k++)
            rep_num(out, F[k], zero);
        if (isnan(theta))
            fprintf(out, " %*s", REPORT_WIDTH, "-");
        else
            rep_num(out, direction_deg(theta), 0);
        rep_num(out, M[0], 0);
        rep_num(out, M[1], 0);
        fputc('\n', out);
    }
    free(x[0]), free(x[1]);
}

/* The tables of a state of a structure of nodes: nodes with their
   displacements from the start state, struts with their axial forces, ties,
   the loads at the nodes, the reactions at the supported nodes, and the
   nodal verification. */
static void rep_state_nodes(FILE *out, const tsg_result *r, size_t index)
{
    const tsg_step *s = tsg_result_step(r, index);
    static const char *const node_labels[2] = { "node", NULL };
    static const char *const strut_labels[2] = { "strut", "nodes" };
    static const char *const react_labels[2] = { "node", "fix" };
    static const char *const node_cols[] = { "x", "y", "z", "dx", "dy", "dz" };
    static const char *const strut_cols[] = { "length", "force" };
    static const char *const load_cols[] = { "F.x", "F.y", "F.z" };
    static const char *const react_cols[] = { "force.x", "force.y", "force.z" };
    const tsg_model *m = tsg_result_model(r);
    const size_t nn = tsg_model_nnodes(m), n = tsg_model_nstruts(m) + tsg_model_nbars(m);
    size_t *ids = malloc((nn + n + 1) * sizeof *ids), bar = 0;
    double *x = malloc((6 * nn + 2 * n + 1) * sizeof *x);
    char(*texts)[24] = malloc((nn + n + 1) * sizeof *texts);
    const double *x0 = start_nodes(r);
    size_t i, k;
    if (!ids || !x || !texts) {
        fputs("\n  (out of memory for the tables of this state)\n", out);
        free(ids), free(x), free(texts);
        return;
    }
    if (s->nodes) {
        for (i = 0; i < nn; i++) {
            ids[i] = i;
            for (k = 0; k < 3; k++) {
                x[6 * i + k] = s->nodes[3 * i + k];
                x[6 * i + 3 + k] = s->nodes[3 * i + k] - start_node(r, x0, i)[k];
            }
        }
        rep_table(out, "Nodes (d: the displacement from the start state)", node_labels, node_cols,
                  6, x, nn, ids, NULL);
    } else
        fputs("\n  Nodes: not kept for this state (output list without \"steps\")\n", out);
    if (n) {
        for (i = 0; i < n; i++) {
            size_t nd[2];
            const int elastic = strut_at_place(m, s, i, &bar, nd, x + 2 * i, x + 2 * i + 1);
            ids[i] = i;
            snprintf(texts[i], sizeof texts[i], "%zu-%zu%s", nd[0] + 1, nd[1] + 1,
                     elastic ? " (el.)" : "");
        }
        rep_table(out, "Struts (axial force, compression positive)", strut_labels, strut_cols, 2, x,
                  n, ids, texts);
    }
    rep_ties(out, m, s);
    for (i = 0, k = 0; i < nn; i++)
        if (node_load(m, s->load_factor, i, x + 3 * k))
            ids[k++] = i;
    if (k)
        rep_table(out, "Applied loads at the nodes", node_labels, load_cols, 3, x, k, ids, NULL);
    if (tsg_model_nloads(m))
        rep_strut_loads(out, r, index);
    for (i = 0, k = 0; i < nn; i++)
        if (tsg_model_supported(m, i) || s->node_reaction[3 * i + 2] != 0) {
            /* a node on the floor of solver.ground: its push */
            ids[k] = i;
            if (tsg_model_supported(m, i))
                support_text(tsg_model_supported(m, i), texts[k]);
            else
                snprintf(texts[k], sizeof texts[k], "floor");
            memcpy(x + 3 * k, s->node_reaction + 3 * i, 3 * sizeof *x);
            k++;
        }
    if (k)
        rep_table(out, "Reactions at the supported nodes (the force the support exerts)",
                  react_labels, react_cols, 3, x, k, ids, texts);
    fprintf(out,
            "\n  verification:  residual max %.4g (scale %.4g); nodal imbalance %.4g; "
            "reactions against the loads %.4g; constraints %.4g\n",
            s->residual_max, s->residual_scale, s->nodal_imbalance, s->reaction_balance,
            s->constraint_max);
    free(ids), free(x), free(texts);
}

static void rep_state(FILE *out, const tsg_result *r, size_t index)
{
    static const char *const coord_cols[] = { "a",          "b",         "eps (rad)",
                                              "beta (rad)", "eps (deg)", "beta (deg)" };
    static const char *const point_cols[] = { "E.x", "E.y", "E.z", "A.x", "A.y", "A.z" };
    static const char *const load_cols[] = { "F.x", "F.y", "F.z", "M_eps", "M_beta" };
    static const char *const react_cols[] = { "force.x",  "force.y",  "force.z", "moment.x",
                                              "moment.y", "moment.z", "axial" };
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *s = tsg_result_step(r, index);
    size_t n = tsg_model_nstruts(m);

    fputs("\n== ", out);
    rep_step_name(out, index, tsg_result_load_steps(r), s->load_factor);
    fputs(" ==\n", out);
    if (index == 0)
        fputs(s->converged ? "  an equilibrium of the unloaded structure"
                           : "  not an equilibrium (where the path begins)",
              out);
    else if (s->converged)
        fprintf(out, "  converged in %d iteration%s", s->iterations, plural(s->iterations));
    else
        fprintf(out, "  NOT CONVERGED after %d iteration%s (%s)", s->iterations,
                plural(s->iterations), tsg_strerror(s->status));
    fprintf(out, "; total potential Pi = %.*g\n", REPORT_DIGITS, s->pi);
    if (s->snap_through && snap_of(r, index)) {
        fputs("  SNAP-THROUGH:  ", out);
        rep_snap_text(out, m, snap_of(r, index));
    }
    if (tsg_model_is_general(m)) {
        rep_state_nodes(out, r, index);
        rep_stability(out, s);
        return;
    }
    rep_strut_table(out, "Coordinates", coord_cols, 6, s, n, coordinate_row);
    if (s->E)
        rep_strut_table(out, "Bases E and tops A", point_cols, 6, s, n, point_row);
    else
        fputs("\n  Bases E and tops A: not kept for this state (output list without "
              "\"steps\")\n",
              out);
    if (tsg_model_nloads(m) && s->lv)
        rep_strut_table(out, "Applied loads (F: sum of forces; M: generalized moments)", load_cols,
                        5, s, n, load_row);
    rep_ties(out, m, s);
    if (s->computed & TSG_OUTPUT_NEWTON3) {
        rep_strut_table(out,
                        "Reactions at the bases (global frame; moment about the base); "
                        "axial: strut force along E-A, compression positive",
                        react_cols, 7, s, n, reaction_row);
        fprintf(out,
                "\n  verification:  residual max %.4g (scale %.4g); Newton's third law "
                "max deviation %.4g\n",
                s->residual_max, s->residual_scale, s->newton3_max);
    } else
        fprintf(out,
                "\n  verification:  residual max %.4g (scale %.4g); Newton's third law "
                "and reactions not computed (output list)\n",
                s->residual_max, s->residual_scale);
    fputs("  contact:       ", out);
    if (!(s->computed & TSG_OUTPUT_CONTACT))
        fputs("not computed (output list)\n", out);
    else {
        if (isfinite(s->strut_distance))
            fprintf(out, "struts %zu and %zu %.4g apart", s->strut_pair[0] + 1,
                    s->strut_pair[1] + 1, s->strut_distance);
        if (isfinite(s->tie_distance))
            fprintf(out, "%stie %s %.4g from strut %zu", isfinite(s->strut_distance) ? "; " : "",
                    tsg_model_tie(m, s->tie_strut[0])->name, s->tie_distance, s->tie_strut[1] + 1);
        if (!isfinite(s->strut_distance) && !isfinite(s->tie_distance))
            fputs("nothing to compare", out);
        fputs(s->touching ? ": TOUCHING (closer than the strut radius): not a valid tensegrity\n"
                          : "\n",
              out);
    }
    if (s->min_height < 0)
        fprintf(out,
                "  floor:         a top is %.4g BELOW the floor: the strut passes through "
                "it\n",
                -s->min_height);
    if (s->constrained)
        fprintf(out,
                "  constraints:   %zu active; the residual and Newton's third law include "
                "their forces (KKT stationarity); complementarity %.4g, infeasibility %.4g\n",
                s->nactive, s->complementarity, s->infeasibility);
    else if (s->polished)
        fputs("  constraints:   none active; the minimiser's result polished by Newton\n", out);
    rep_stability(out, s);
}

/* The report's last lines: the overall outcome. */
static void rep_tail(FILE *out, const tsg_problem *problem, const tsg_result *result)
{
    size_t nsteps = tsg_result_load_steps(result);
    fputc('\n', out);
    if (tsg_result_status(result) == TSG_OK)
        fprintf(out, "Every step converged (%zu load step%s).\n", nsteps, plural((long)nsteps));
    else
        rep_failure(out, problem, result);
}

/* ------------------------------------------------------------------- CSV */

/* The two leading columns of every table: step, load_factor. */
static void csv_row_start(FILE *out, size_t index, const tsg_step *s)
{
    fprintf(out, "%zu", index);
    tsg_csv_num(out, s->load_factor);
}

#define L_ TSG_DIM_LENGTH
#define F_ TSG_DIM_FORCE
#define W_ TSG_DIM_ENERGY
#define N_ TSG_DIM_NONE
static const tsg_csv_column csv_steps_cols[] = {
    { "step", N_ },  { "load_factor", N_ },    { "converged", N_ },   { "iterations", N_ },
    { "pi", W_ },    { "residual_max", W_ },   { "newton3_max", W_ }, { "stability", N_ },
    { "index", N_ }, { "min_eigenvalue", W_ }, { "snap_through", N_ }
};
static const tsg_csv_column csv_struts_cols[] = { { "step", N_ },
                                                  { "load_factor", N_ },
                                                  { "strut", N_ },
                                                  { "a", L_ },
                                                  { "b", L_ },
                                                  { "eps", TSG_DIM_ANGLE },
                                                  { "beta", TSG_DIM_ANGLE },
                                                  { "Ex", L_ },
                                                  { "Ey", L_ },
                                                  { "Ez", L_ },
                                                  { "Ax", L_ },
                                                  { "Ay", L_ },
                                                  { "Az", L_ },
                                                  { "reaction_fx", F_ },
                                                  { "reaction_fy", F_ },
                                                  { "reaction_fz", F_ },
                                                  { "reaction_mx", W_ },
                                                  { "reaction_my", W_ },
                                                  { "reaction_mz", W_ },
                                                  { "axial_force", F_ } };
static const tsg_csv_column csv_ties_cols[] = {
    { "step", N_ }, { "load_factor", N_ }, { "tie", N_ },         { "name", N_ },    { "end1", N_ },
    { "end2", N_ }, { "length", L_ },      { "free_length", L_ }, { "tension", F_ }, { "s0", N_ },
    { "s1", N_ },   { "s2", N_ },          { "s3", L_ },          { "s4", L_ },      { "s5", L_ }
};
/* The tables of a structure of nodes (docs/output.md, "The CSV tables of
   a structure of nodes"): steps with the nodal verification after
   Newton's third law, nodes, members, reactions. */
static const tsg_csv_column csv_steps_nodes_cols[] = { { "step", N_ },
                                                       { "load_factor", N_ },
                                                       { "converged", N_ },
                                                       { "iterations", N_ },
                                                       { "pi", W_ },
                                                       { "residual_max", W_ },
                                                       { "newton3_max", W_ },
                                                       { "nodal_imbalance", F_ },
                                                       { "reaction_balance", F_ },
                                                       { "constraint_max", L_ },
                                                       { "stability", N_ },
                                                       { "index", N_ },
                                                       { "min_eigenvalue", W_ },
                                                       { "snap_through", N_ } };
static const tsg_csv_column csv_nodes_cols[] = {
    { "step", N_ }, { "load_factor", N_ }, { "node", N_ }, { "x", L_ }, { "y", L_ },
    { "z", L_ },    { "dx", L_ },          { "dy", L_ },   { "dz", L_ }
};
static const tsg_csv_column csv_members_cols[] = {
    { "step", N_ },        { "load_factor", N_ }, { "kind", N_ },    { "member", N_ },
    { "name", N_ },        { "node1", N_ },       { "node2", N_ },   { "length", L_ },
    { "free_length", L_ }, { "force", F_ },       { "tension", F_ }, { "slack", N_ }
};
static const tsg_csv_column csv_reactions_cols[] = { { "step", N_ }, { "load_factor", N_ },
                                                     { "node", N_ }, { "fix", N_ },
                                                     { "fx", F_ },   { "fy", F_ },
                                                     { "fz", F_ } };
static const tsg_csv_column csv_strut_loads_cols[] = {
    { "step", N_ },       { "load_factor", N_ },
    { "load", N_ },       { "strut", N_ },
    { "kind", N_ },       { "at", L_ },
    { "fx", F_ },         { "fy", F_ },
    { "fz", F_ },         { "direction_deg", N_ },
    { "moment_eps", W_ }, { "moment_beta", W_ }
};
#undef L_
#undef F_
#undef W_
#undef N_

#define NCOLS(c) (sizeof c / sizeof c[0])

/* Whether a table of `format` is one of the model's: the thesis' struts and
   ties tables for a thesis model, the nodes, members and reactions tables
   for a structure of nodes; the steps table for both. */
static int csv_fits(tsg_format format, const tsg_model *m)
{
    const int nodes = format == TSG_FORMAT_CSV_NODES || format == TSG_FORMAT_CSV_MEMBERS ||
                      format == TSG_FORMAT_CSV_REACTIONS || format == TSG_FORMAT_CSV_STRUT_LOADS;
    const int thesis = format == TSG_FORMAT_CSV_STRUTS || format == TSG_FORMAT_CSV_TIES;
    return tsg_model_is_general(m) ? !thesis : !nodes;
}

static void csv_head(FILE *out, tsg_format format, const tsg_problem *problem, const tsg_model *m)
{
    switch (format) {
    case TSG_FORMAT_CSV_STEPS:
        if (tsg_model_is_general(m))
            tsg_csv_header(out, problem, csv_steps_nodes_cols, NCOLS(csv_steps_nodes_cols));
        else
            tsg_csv_header(out, problem, csv_steps_cols, NCOLS(csv_steps_cols));
        break;
    case TSG_FORMAT_CSV_STRUTS:
        tsg_csv_header(out, problem, csv_struts_cols, NCOLS(csv_struts_cols));
        break;
    case TSG_FORMAT_CSV_TIES:
        tsg_csv_header(out, problem, csv_ties_cols, NCOLS(csv_ties_cols));
        break;
    case TSG_FORMAT_CSV_NODES:
        tsg_csv_header(out, problem, csv_nodes_cols, NCOLS(csv_nodes_cols));
        break;
    case TSG_FORMAT_CSV_MEMBERS:
        tsg_csv_header(out, problem, csv_members_cols, NCOLS(csv_members_cols));
        break;
    case TSG_FORMAT_CSV_STRUT_LOADS:
        tsg_csv_header(out, problem, csv_strut_loads_cols, NCOLS(csv_strut_loads_cols));
        break;
    default: tsg_csv_header(out, problem, csv_reactions_cols, NCOLS(csv_reactions_cols)); break;
    }
}

static void csv_steps_rows(FILE *out, const tsg_result *result, size_t i)
{
    {
        const tsg_step *s = tsg_result_step(result, i);
        csv_row_start(out, i, s);
        fprintf(out, ",%d,%d", s->converged ? 1 : 0, s->iterations);
        tsg_csv_num(out, s->pi);
        tsg_csv_num(out, s->residual_max);
        tsg_csv_num(out, s->newton3_max);
        if (tsg_model_is_general(tsg_result_model(result))) {
            tsg_csv_num(out, s->nodal_imbalance);
            tsg_csv_num(out, s->reaction_balance);
            tsg_csv_num(out, s->constraint_max);
        }
        fprintf(out, ",%s,%zu", tsg_stab_class_name(s->stab_class), s->stab_index);
        if (s->eig && s->neig > 0)
            tsg_csv_num(out, s->eig[0]);
        else
            fputc(',', out);
        fprintf(out, ",%d\n", s->snap_through ? 1 : 0);
    }
}

static void csv_struts_rows(FILE *out, const tsg_result *result, size_t i)
{
    size_t j, n = tsg_model_nstruts(tsg_result_model(result));
    {
        const tsg_step *s = tsg_result_step(result, i);
        for (j = 0; j < n; j++) {
            csv_row_start(out, i, s);
            fprintf(out, ",%zu", j + 1);
            tsg_csv_nums(out, s->q + TSG_QPS * j, TSG_QPS);
            if (s->E) {
                tsg_csv_nums(out, s->E + 3 * j, 3);
                tsg_csv_nums(out, s->A + 3 * j, 3);
            } else
                fputs(",,,,,,", out);
            if (s->computed & TSG_OUTPUT_NEWTON3) {
                tsg_csv_nums(out, s->reaction_force + 3 * j, 3);
                tsg_csv_nums(out, s->reaction_moment + 3 * j, 3);
            } else
                fputs(",,,,,,", out);
            tsg_csv_num(out, axial_force(s, j));
            fputc('\n', out);
        }
    }
}

static void csv_ties_rows(FILE *out, const tsg_result *result, size_t i)
{
    const tsg_model *m = tsg_result_model(result);
    size_t k, nt = tsg_model_nties(m);
    {
        const tsg_step *s = tsg_result_step(result, i);
        for (k = 0; k < nt; k++) {
            const tsg_tie *t = tsg_model_tie(m, k);
            char e1[32], e2[32];
            end_name(e1, sizeof e1, t->strut1, t->end1);
            end_name(e2, sizeof e2, t->strut2, t->end2);
            csv_row_start(out, i, s);
            fprintf(out, ",%zu", k + 1);
            tsg_csv_text(out, t->name);
            fprintf(out, ",%s,%s", e1, e2);
            tsg_csv_num(out, s->tie_length[k]);
            tsg_csv_num(out, t->free_length);
            tsg_csv_num(out, s->tie_tension[k]);
            if (s->computed & TSG_OUTPUT_PLUCKER)
                tsg_csv_nums(out, s->plucker + 6 * k, 6);
            else
                fputs(",,,,,,", out);
            fputc('\n', out);
        }
    }
}

/* One row per node: its position and its displacement from the start
   state (empty for a state that keeps no nodes). */
static void csv_nodes_rows(FILE *out, const tsg_result *result, size_t i)
{
    const tsg_step *s = tsg_result_step(result, i);
    const double *x0 = start_nodes(result);
    size_t j, k, nn = tsg_model_nnodes(tsg_result_model(result));
    for (j = 0; j < nn; j++) {
        csv_row_start(out, i, s);
        fprintf(out, ",%zu", j + 1);
        if (!s->nodes) {
            fputs(",,,,,,\n", out);
            continue;
        }
        tsg_csv_nums(out, s->nodes + 3 * j, 3);
        for (k = 0; k < 3; k++)
            tsg_csv_num(out, s->nodes[3 * j + k] - start_node(result, x0, j)[k]);
        fputc('\n', out);
    }
}

/* One row per member, the struts first: kind, its number among its kind,
   name (ties), nodes, length, free length (ties), force (struts,
   compression positive) or tension (ties), slack (ties: 1 or 0). */
static void csv_members_rows(FILE *out, const tsg_result *result, size_t i)
{
    const tsg_model *m = tsg_result_model(result);
    const tsg_step *s = tsg_result_step(result, i);
    size_t j, nd[2], n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    for (j = 0; j < n; j++) {
        tsg_model_strut_nodes(m, j, nd);
        csv_row_start(out, i, s);
        fprintf(out, ",strut,%zu,,%zu,%zu", j + 1, nd[0] + 1, nd[1] + 1);
        tsg_csv_num(out, tsg_model_length(m, j));
        fputc(',', out);
        tsg_csv_num(out, s->strut_force[j]);
        fputs(",,\n", out);
    }
    for (j = 0; j < nt; j++) {
        tsg_model_tie_nodes(m, j, nd);
        csv_row_start(out, i, s);
        fprintf(out, ",tie,%zu", j + 1);
        tsg_csv_text(out, tsg_model_tie(m, j)->name);
        fprintf(out, ",%zu,%zu", nd[0] + 1, nd[1] + 1);
        tsg_csv_num(out, s->tie_length[j]);
        tsg_csv_num(out, tsg_model_tie(m, j)->free_length);
        fputc(',', out);
        tsg_csv_num(out, s->tie_tension[j]);
        fprintf(out, ",%d\n", s->slack[j] ? 1 : 0);
    }
}

/* One row per supported node: the components held and the force the
   support exerts. */
static void csv_reactions_rows(FILE *out, const tsg_result *result, size_t i)
{
    const tsg_model *m = tsg_result_model(result);
    const tsg_step *s = tsg_result_step(result, i);
    size_t j, nn = tsg_model_nnodes(m);
    for (j = 0; j < nn; j++) {
        char fix[4];
        if (!tsg_model_supported(m, j))
            continue;
        support_text(tsg_model_supported(m, j), fix);
        csv_row_start(out, i, s);
        fprintf(out, ",%zu,%s", j + 1, fix);
        tsg_csv_nums(out, s->node_reaction + 3 * j, 3);
        fputc('\n', out);
    }
}

/* One row per load on a strut (strut_load_at), in the order of the
   model's loads, as the JSON's "strut_loads". */
static void csv_strut_loads_rows(FILE *out, const tsg_result *result, size_t i)
{
    const tsg_model *m = tsg_result_model(result);
    const tsg_step *s = tsg_result_step(result, i);
    size_t l, nl = tsg_model_nloads(m);
    double *x[2];
    turning_refs(result, i, x);
    for (l = 0; l < nl; l++) {
        const tsg_load *ld = tsg_model_load(m, l);
        double F[3], theta, M[2];
        strut_load_at(result, i, l, x, F, &theta, M);
        csv_row_start(out, i, s);
        fprintf(out, ",%zu,%zu,%s", l + 1, tsg_model_strut_place(m, ld->strut) + 1,
                load_kind_name(ld));
        tsg_csv_num(out, ld->at);
        tsg_csv_nums(out, F, 3);
        tsg_csv_num(out, direction_deg(theta));
        tsg_csv_nums(out, M, 2);
        fputc('\n', out);
    }
    free(x[0]), free(x[1]);
}

/* ------------------------------------------------------ the front ends */

tsg_status tsg_write_head(FILE *out, tsg_format format, const tsg_problem *problem,
                          const tsg_result *result)
{
    if (!out || !result || (unsigned)format > TSG_FORMAT_CSV_STRUT_LOADS ||
        !csv_fits(format, tsg_result_model(result)))
        return TSG_EINVAL;
    switch (format) {
    case TSG_FORMAT_REPORT: rep_header(out, problem, result); break;
    case TSG_FORMAT_JSON: json_head(out, problem, result); break;
    default: csv_head(out, format, problem, tsg_result_model(result)); break;
    }
    return tsg_write_status(out);
}

tsg_status tsg_write_state(FILE *out, tsg_format format, const tsg_result *result, size_t i)
{
    if (!out || !result || (unsigned)format > TSG_FORMAT_CSV_STRUT_LOADS ||
        !csv_fits(format, tsg_result_model(result)) || !tsg_result_step(result, i))
        return TSG_EINVAL;
    switch (format) {
    case TSG_FORMAT_REPORT: rep_state(out, result, i); break;
    case TSG_FORMAT_JSON:
        /* the separator before every element but the first: the elements
           need not know which is the last */
        if (i)
            fputs(",\n", out);
        json_step(out, result, i);
        break;
    case TSG_FORMAT_CSV_STEPS: csv_steps_rows(out, result, i); break;
    case TSG_FORMAT_CSV_STRUTS: csv_struts_rows(out, result, i); break;
    case TSG_FORMAT_CSV_TIES: csv_ties_rows(out, result, i); break;
    case TSG_FORMAT_CSV_NODES: csv_nodes_rows(out, result, i); break;
    case TSG_FORMAT_CSV_MEMBERS: csv_members_rows(out, result, i); break;
    case TSG_FORMAT_CSV_REACTIONS: csv_reactions_rows(out, result, i); break;
    case TSG_FORMAT_CSV_STRUT_LOADS: csv_strut_loads_rows(out, result, i); break;
    }
    return tsg_write_error(out);
}

tsg_status tsg_write_tail(FILE *out, tsg_format format, const tsg_problem *problem,
                          const tsg_result *result)
{
    if (!out || !result || (unsigned)format > TSG_FORMAT_CSV_STRUT_LOADS ||
        !csv_fits(format, tsg_result_model(result)))
        return TSG_EINVAL;
    if (format == TSG_FORMAT_REPORT)
        rep_tail(out, problem, result);
    else if (format == TSG_FORMAT_JSON)
        fputs("\n  ]\n}\n", out);
    return tsg_write_status(out);
}

/* Head, the states from `first` on, tail; TSG_EINVAL if one was released. */
static tsg_status write_whole(FILE *out, tsg_format format, const tsg_problem *problem,
                              const tsg_result *result, size_t first)
{
    size_t i, ns;
    tsg_status st;
    if (!out || !result)
        return TSG_EINVAL;
    ns = tsg_result_nsteps(result);
    for (i = first; i < ns; i++)
        if (!tsg_result_step(result, i))
            return TSG_EINVAL;
    st = tsg_write_head(out, format, problem, result);
    for (i = first; i < ns && st == TSG_OK; i++)
        st = tsg_write_state(out, format, result, i);
    return st == TSG_OK ? tsg_write_tail(out, format, problem, result) : st;
}

tsg_status tsg_write_report(FILE *out, const tsg_problem *problem, const tsg_result *result,
                            unsigned flags)
{
    size_t ns = result ? tsg_result_nsteps(result) : 0;
    return write_whole(out, TSG_FORMAT_REPORT, problem, result,
                       (flags & TSG_WRITE_ALL_STEPS) || ns == 0 ? 0 : ns - 1);
}

tsg_status tsg_write_json(FILE *out, const tsg_problem *problem, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_JSON, problem, result, 0);
}

tsg_status tsg_write_csv_steps(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_STEPS, NULL, result, 0);
}

tsg_status tsg_write_csv_struts(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_STRUTS, NULL, result, 0);
}

tsg_status tsg_write_csv_ties(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_TIES, NULL, result, 0);
}

tsg_status tsg_write_csv_nodes(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_NODES, NULL, result, 0);
}

tsg_status tsg_write_csv_members(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_MEMBERS, NULL, result, 0);
}

tsg_status tsg_write_csv_reactions(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_REACTIONS, NULL, result, 0);
}

tsg_status tsg_write_csv_strut_loads(FILE *out, const tsg_result *result)
{
    return write_whole(out, TSG_FORMAT_CSV_STRUT_LOADS, NULL, result, 0);
}
