/* SPDX-License-Identifier: MIT */
/* Writing a catalogue of equilibria: the readable table, JSON and CSV
   (docs/explore.md).  Uses only the public interface of the catalogue; the
   problem file that starts from one of them is src/io/rewrite.c's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/status_impl.h"
#include "io/out.h"
#include "tsg_explore.h"

/* Significant digits of the table (JSON and CSV use %.17g). */
#define TABLE_DIGITS 6

static double deg(double rad)
{
    return rad * 180 / M_PI;
}

/* The names of the rigid motions of tsg_catalogue_info.rigid_mask: x, y, rz
   (the thesis format), or x, y, z, rx, ry, rz (a structure of nodes). */
static const char *const rigid_thesis[3] = { "x", "y", "rz" };
static const char *const rigid_nodes[6] = { "x", "y", "z", "rx", "ry", "rz" };

static const char *rigid_names(unsigned mask, int general, char *buf, size_t len)
{
    const char *const *names = general ? rigid_nodes : rigid_thesis;
    size_t k, used = 0;
    buf[0] = '\0';
    for (k = 0; k < (general ? 6u : 3u); k++)
        if (mask & (1u << k))
            used += (size_t)snprintf(buf + used, used < len ? len - used : 0, "%s%s",
                                     used ? ", " : "", names[k]);
    if (!buf[0])
        snprintf(buf, len, "none");
    return buf;
}

/* What makes entry e not a tensegrity ("no: slack T2; strut 3 below the
   floor"), or "yes". */
static const char *why_invalid(const tsg_model *m, const tsg_equilibrium *e, char *buf, size_t len)
{
    size_t used;
    const char *sep = " ";
    if (e->valid)
        return "yes";
    used = (size_t)snprintf(buf, len, "no:");
#define WHY(...)                                                                                   \
    do {                                                                                           \
        used += (size_t)snprintf(buf + (used < len ? used : len), used < len ? len - used : 0,     \
                                 "%s", sep);                                                       \
        used += (size_t)snprintf(buf + (used < len ? used : len), used < len ? len - used : 0,     \
                                 __VA_ARGS__);                                                     \
        sep = "; ";                                                                                \
    } while (0)
    if (!e->taut)
        WHY("slack %s", tsg_model_tie(m, e->min_tension_tie)->name);
    if (!e->above_ground)
        WHY("strut %zu below the floor", e->lowest_strut + 1);
    if (e->contact.struts_touch)
        WHY("struts %zu-%zu touch", e->contact.strut_a + 1, e->contact.strut_b + 1);
    if (e->contact.tie_through)
        WHY("%s through strut %zu", tsg_model_tie(m, e->contact.tie)->name,
            e->contact.tie_strut + 1);
#undef WHY
    return buf;
}

static const char *plural(size_t k, const char *one, const char *many)
{
    return k == 1 ? one : many;
}

/* The starts that failed, per status, comma-separated: "N MESSAGE" in the
   table, "MESSAGE": N in the JSON. */
static void failed_list(FILE *out, const tsg_catalogue_info *in, int json)
{
    size_t k;
    int first = 1;
    for (k = 1; k <= TSG_EBACKEND; k++) {
        if (!in->failed[k])
            continue;
        fputs(first ? "" : ", ", out);
        if (json) {
            tsg_json_str(out, tsg_strerror((tsg_status)k));
            fprintf(out, ": %zu", in->failed[k]);
        } else {
            fprintf(out, "%zu %s", in->failed[k], tsg_strerror((tsg_status)k));
        }
        first = 0;
    }
}

static void failures(FILE *out, const tsg_catalogue_info *in)
{
    size_t nf = in->attempted - in->converged;
    fprintf(out, "%zu converged, %zu not", in->converged, nf);
    if (!nf)
        return;
    fputs(" (", out);
    failed_list(out, in, 0);
    fputs(")", out);
}

/* The head of the table; a structure of nodes shows its nodal imbalance
   where the thesis format shows Newton's third law. */
static void table_head(FILE *out, int general)
{
    fprintf(out,
            "    K               Pi  stability  index  min eigenvalue   residual  %s"
            "   starts    first  tensegrity\n",
            general ? "  nodal" : "newton3");
}

/* Entry e (K = k + 1) as a row of the table. */
static void table_row(FILE *out, const tsg_model *m, const tsg_equilibrium *e, size_t k)
{
    char why[256];
    fprintf(out, "%5zu %16.*g  %-9s  %5zu  %14.*g  %9.2e  %7.1e %8zu %8zu  %s%s%s\n", k + 1,
            TABLE_DIGITS + 3, e->pi, tsg_stab_class_name(e->stab_class), e->stab_index,
            TABLE_DIGITS, e->neig ? e->eig[0] : NAN, e->residual_max,
            e->nodes ? e->nodal_imbalance : e->newton3_max, e->starts, e->first_start,
            why_invalid(m, e, why, sizeof why), e->path_end ? " (the load path's end)" : "",
            e->verified ? "" : " (NOT VERIFIED)");
}

tsg_status tsg_write_catalogue_table(FILE *out, const tsg_problem *p, const tsg_catalogue *c)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const size_t count = tsg_catalogue_count(c);
    tsg_catalogue_info in;
    const tsg_explore_options *o;
    char buf[256];
    size_t k, j, nvalid = 0;

    const int general = tsg_model_is_general(m);
    tsg_catalogue_info_get(c, &in);
    o = &in.options;
    fputs("Tensegrity equilibria explored\n", out);
    if (p && tsg_problem_source(p))
        fprintf(out, "  problem:       %s\n", tsg_problem_source(p));
    if (general) {
        const size_t nn = tsg_model_nnodes(m), nl = tsg_model_nloads(m) + tsg_model_nnode_loads(m);
        fprintf(out,
                "  structure:     %zu %s, %zu %s, %zu %s, %zu %s; %zu coordinates, %zu "
                "constraint%s\n",
                nn, plural(nn, "node", "nodes"), n, plural(n, "strut", "struts"), nt,
                plural(nt, "tie", "ties"), nl, plural(nl, "load", "loads"), tsg_model_nq(m),
                tsg_model_neq(m), tsg_model_neq(m) == 1 ? "" : "s");
    } else {
        fprintf(out, "  structure:     %zu %s, %zu %s, %zu %s; %zu of %zu coordinates free\n", n,
                plural(n, "strut", "struts"), nt, plural(nt, "tie", "ties"), tsg_model_nloads(m),
                plural(tsg_model_nloads(m), "load", "loads"), tsg_model_nfree(m), 4 * n);
    }
    fputs("  load:          load factor 1 (the problem's full load)\n", out);
    fprintf(out, "  starts:        %zu (seed %llu), method %s: ", in.starts,
            (unsigned long long)in.seed, tsg_method_name(in.method));
    failures(out, &in);
    fputc('\n', out);
    if (in.interrupted)
        fprintf(out, "  INTERRUPTED:   %zu of %zu starts solved; the catalogue covers those\n",
                in.attempted, in.starts);
    if (o->directions == TSG_DIRECTIONS_SPHERE)
        fputs("  drawn from:    strut directions uniform on the sphere; ", out);
    else
        fprintf(out, "  drawn from:    eps uniform in (%.*g, %.*g] deg, beta in [%.*g, %.*g) deg; ",
                TABLE_DIGITS, deg(o->eps_min), TABLE_DIGITS, deg(o->eps_max), TABLE_DIGITS,
                deg(o->beta_min), TABLE_DIGITS, deg(o->beta_max));
    if (general && o->bases == TSG_BASES_BOX)
        fprintf(out, "free x in [%.*g, %.*g], y in [%.*g, %.*g], z within %.*g of the start's\n",
                TABLE_DIGITS, o->box[0], TABLE_DIGITS, o->box[1], TABLE_DIGITS, o->box[2],
                TABLE_DIGITS, o->box[3], TABLE_DIGITS, o->base_radius * in.lmax);
    else if (general)
        fprintf(out,
                "free base and node coordinates within %.*g of the start's (%.*g strut lengths)\n",
                TABLE_DIGITS, o->base_radius * in.lmax, TABLE_DIGITS, o->base_radius);
    else if (o->bases == TSG_BASES_BOX)
        fprintf(out, "free bases in a in [%.*g, %.*g], b in [%.*g, %.*g]\n", TABLE_DIGITS,
                o->box[0], TABLE_DIGITS, o->box[1], TABLE_DIGITS, o->box[2], TABLE_DIGITS,
                o->box[3]);
    else
        fprintf(out, "free bases within %.*g of the start's (%.*g strut lengths)\n", TABLE_DIGITS,
                o->base_radius * in.lmax, TABLE_DIGITS, o->base_radius);
    if (o->near_starts)
        fprintf(out,
                "                 and %zu near the problem's start state and the end of its "
                "load path%s (within %.*g rad, %.*g strut lengths)\n",
                o->near_starts,
                in.path_end_found ? "" : " (which did not converge: near the start only)",
                TABLE_DIGITS, o->near_radius, TABLE_DIGITS, o->near_radius);
    fprintf(out, "  rigid motions: %s%s\n", rigid_names(in.rigid_mask, general, buf, sizeof buf),
            general && in.rigid_mask ? " (those the supports allow: each state aligned on the "
                                       "others by the best of them)"
                                     : "");
    if (in.symmetry_requested && general)
        fprintf(out,
                "  symmetry:      %s, order %zu: %zu relabelling%s of the nodes (members, supports "
                "and loads onto their like)%s%s\n",
                o->symmetry == TSG_SYMMETRY_MIRROR ? "mirror" : "cyclic", in.symmetry_order,
                in.symmetry_order - in.mirror_order,
                in.symmetry_order - in.mirror_order == 1 ? "" : "s",
                o->symmetry != TSG_SYMMETRY_MIRROR ? ""
                : in.mirror_order                  ? ", each also mirrored"
                                  : ", no mirror (a force or support off every plane)",
                in.symmetry_cut ? " (the search stopped at its limit: some images may be apart)"
                                : "");
    else if (in.symmetry_requested && o->symmetry == TSG_SYMMETRY_MIRROR)
        fprintf(out, "  symmetry:      mirror, order %zu, %zu reflection%s%s\n", in.symmetry_order,
                in.mirror_order, in.mirror_order == 1 ? "" : "s",
                in.mirror_order == 0 ? " (the structure and loads have no mirror symmetry: "
                                       "an anti-prism is chiral, and vertical loads break the "
                                       "floor's)"
                                     : ": mirror images are one entry");
    else if (in.symmetry_requested)
        fprintf(out, "  symmetry:      cyclic, order %zu%s\n", in.symmetry_order,
                in.symmetry_order == 1 ? " (the structure and loads have no cyclic symmetry)" : "");
    fprintf(out,
            "  distinct:      %zu %s (to %.3g: lengths over the longest strut %.*g, "
            "angles in rad)\n",
            count, plural(count, "equilibrium", "equilibria"), in.tol, TABLE_DIGITS, in.lmax);
    for (k = 0; k < count; k++)
        nvalid += (size_t)tsg_catalogue_entry(c, k)->valid;
    fprintf(out,
            general ? "  valid:         %zu of %zu (ties taut, no contact for strut radius %.*g; "
                      "a structure of nodes has no floor)"
                    : "  valid:         %zu of %zu (ties taut, tops at or above the floor, no "
                      "contact for strut radius %.*g)",
            nvalid, count, TABLE_DIGITS, in.radius);
    if (o->valid_only)
        fprintf(out, "; %zu not valid left out (--valid-only)", in.dropped_invalid);
    fputc('\n', out);
    for (k = 0; k < count; k++)
        if (tsg_catalogue_entry(c, k)->path_end)
            break;
    if (k < count)
        fprintf(out, "  load path end: K = %zu, where tensegrity solve ends\n", k + 1);
    else if (in.path_end_found)
        fputs("  load path end: not in the catalogue (not a valid tensegrity: --valid-only)\n",
              out);
    if (count == 0) {
        fputs("\nNo equilibrium was found.\n", out);
        return tsg_write_status(out);
    }
    /* the valid stable ones first: what a designer looks for */
    {
        size_t nstable = 0;
        for (k = 0; k < count; k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
            nstable += e->valid && e->stab_class == TSG_STAB_MINIMUM;
        }
        if (nstable) {
            fprintf(out, "\n  Valid stable equilibria (minima that are tensegrities): %zu\n",
                    nstable);
            table_head(out, general);
            for (k = 0; k < count; k++) {
                const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
                if (e->valid && e->stab_class == TSG_STAB_MINIMUM)
                    table_row(out, m, e, k);
            }
        } else {
            fputs("\n  Valid stable equilibria (minima that are tensegrities): none found\n", out);
        }
        fputs(o->valid_only ? "\n  Every valid equilibrium found, by increasing Pi\n"
                            : "\n  Every equilibrium found, by increasing Pi\n",
              out);
    }
    table_head(out, general);
    for (k = 0; k < count; k++)
        table_row(out, m, tsg_catalogue_entry(c, k), k);
    if (general) {
        const size_t nn = tsg_model_nnodes(m);
        fputs("\n  Nodes of each equilibrium\n"
              "    K   node              x            y            z\n",
              out);
        for (k = 0; k < count; k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
            for (j = 0; j < nn; j++)
                fprintf(out, "%5zu  %5zu %14.*g %12.*g %12.*g\n", k + 1, j + 1, TABLE_DIGITS,
                        e->nodes[3 * j] + 0.0, TABLE_DIGITS, e->nodes[3 * j + 1] + 0.0,
                        TABLE_DIGITS, e->nodes[3 * j + 2] + 0.0);
        }
    } else {
        fputs("\n  Coordinates of each equilibrium\n"
              "    K  strut              a            b    eps (deg)   beta (deg)          A.z\n",
              out);
        for (k = 0; k < count; k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
            for (j = 0; j < n; j++)
                fprintf(out, "%5zu  %5zu %14.*g %12.*g %12.*g %12.*g %12.*g\n", k + 1, j + 1,
                        TABLE_DIGITS, e->q[4 * j + TSG_Q_A] + 0.0, TABLE_DIGITS,
                        e->q[4 * j + TSG_Q_B] + 0.0, TABLE_DIGITS,
                        deg(e->q[4 * j + TSG_Q_EPS]) + 0.0, TABLE_DIGITS,
                        deg(e->q[4 * j + TSG_Q_BETA]) + 0.0, TABLE_DIGITS, e->A[3 * j + 2] + 0.0);
        }
    }
    fputs("\nK numbers the equilibria by increasing Pi; 'starts' counts the starts that "
          "reached each, 'first' is the first of them (tensegrity explore --write-start K "
          "writes K as a start).\n",
          out);
    return tsg_write_status(out);
}

/* ------------------------------------------------------------ JSON */

static const char *tf(int b)
{
    return b ? "true" : "false";
}

/* The keys of a state of a structure of nodes, as tensegrity solve writes
   them (src/io/write.c, docs/output.md): nodes, struts with their axial
   forces, ties with their tensions, the reactions at the supported nodes,
   and tsg_verify_nodes' checks; each with its leading comma. */
static void json_nodes(FILE *out, const tsg_model *m, const tsg_equilibrium *e)
{
    const size_t nt = tsg_model_nties(m);
    size_t j, nd[2];
    fputs(",\n", out);
    tsg_json_rows(out, "nodes", e->nodes, tsg_model_nnodes(m), 3);
    tsg_json_strut_forces(out, m, e->strut_force);
    fputs(nt ? "      \"ties\": [\n" : "      \"ties\": [", out);
    for (j = 0; j < nt; j++) {
        const tsg_tie *t = tsg_model_tie(m, j);
        tsg_model_tie_nodes(m, j, nd);
        fputs("        {\"name\": ", out);
        tsg_json_str(out, t->name);
        fprintf(out, ", \"nodes\": [%zu, %zu], \"length\": ", nd[0] + 1, nd[1] + 1);
        tsg_json_num(out, e->tie_length[j]);
        fputs(", \"free_length\": ", out);
        tsg_json_num(out, t->free_length);
        fputs(", \"tension\": ", out);
        tsg_json_num(out, e->tie_tension[j]);
        fprintf(out, ", \"kind\": \"%s\"}%s\n", t->kind == TSG_TIE_CABLE ? "cable" : "spring",
                j + 1 < nt ? "," : "");
    }
    fputs(nt ? "      ],\n" : "],\n", out);
    tsg_json_reactions(out, m, e->node_reaction);
    fputs("      \"nodal_imbalance\": ", out);
    tsg_json_num(out, e->nodal_imbalance);
    fputs(",\n      \"reaction_balance\": ", out);
    tsg_json_num(out, e->reaction_balance);
    fputs(",\n      \"constraint_max\": ", out);
    tsg_json_num(out, e->constraint_max);
}

/* Equilibrium k (from 0) of the catalogue's "equilibria" in the JSON, with
   its leading comma after the first. */
static void json_equilibrium(FILE *out, const tsg_catalogue *c, size_t k)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
    fprintf(out, "%s\n    {\n      \"index\": %zu,\n      \"pi\": ", k ? "," : "", k + 1);
    tsg_json_num(out, e->pi);
    fprintf(out, ",\n      \"verified\": %s,\n      \"residual_max\": ", tf(e->verified));
    tsg_json_num(out, e->residual_max);
    fputs(",\n      \"residual_scale\": ", out);
    tsg_json_num(out, e->residual_scale);
    fputs(",\n      \"newton3_max\": ", out);
    tsg_json_num(out, e->newton3_max);
    fprintf(out,
            ",\n      \"stability\": \"%s\",\n      \"negative_eigenvalues\": %zu,\n"
            "      \"eigenvalues\": ",
            tsg_stab_class_name(e->stab_class), e->stab_index);
    tsg_json_nums(out, e->eig, e->neig);
    fprintf(out,
            ",\n      \"valid\": %s,\n      \"taut\": %s,\n      \"min_tension\": ", tf(e->valid),
            tf(e->taut));
    tsg_json_num(out, e->min_tension);
    fputs(",\n      \"min_tension_tie\": ", out);
    tsg_json_str(out, nt ? tsg_model_tie(m, e->min_tension_tie)->name : NULL);
    fprintf(out, ",\n      \"above_ground\": %s,\n      \"min_top_z\": ", tf(e->above_ground));
    tsg_json_num(out, e->min_top_z);
    fprintf(out,
            ",\n      \"lowest_strut\": %zu,\n      \"strut_distance\": ", e->lowest_strut + 1);
    tsg_json_num(out, e->contact.strut_distance);
    fputs(",\n      \"strut_pair\": ", out);
    if (isfinite(e->contact.strut_distance))
        fprintf(out, "[%zu, %zu]", e->contact.strut_a + 1, e->contact.strut_b + 1);
    else
        fputs("null", out);
    fputs(",\n      \"tie_distance\": ", out);
    tsg_json_num(out, e->contact.tie_distance);
    fputs(",\n      \"tie_strut_pair\": ", out);
    if (isfinite(e->contact.tie_distance)) {
        fputc('[', out);
        tsg_json_str(out, tsg_model_tie(m, e->contact.tie)->name);
        fprintf(out, ", %zu]", e->contact.tie_strut + 1);
    } else {
        fputs("null", out);
    }
    fprintf(out, ",\n      \"struts_touch\": %s,\n      \"tie_through_strut\": %s,\n",
            tf(e->contact.struts_touch), tf(e->contact.tie_through));
    fprintf(out, "      \"starts\": %zu,\n      \"first_start\": %zu,\n      \"path_end\": %s,\n",
            e->starts, e->first_start, tf(e->path_end));
    if (e->nodes) {
        /* a structure of nodes: its coordinates, as many as the model has */
        fputs("      \"start_q\": ", out);
        tsg_json_nums(out, e->start_q, e->nq);
        fputs(",\n      \"q\": ", out);
        tsg_json_nums(out, e->q, e->nq);
        fputs(",\n", out);
    } else {
        tsg_json_rows(out, "start_q", e->start_q, n, 4);
        tsg_json_rows(out, "q", e->q, n, 4);
    }
    tsg_json_rows(out, "E", e->E, n, 3);
    tsg_json_rows(out, "A", e->A, n, 3);
    fputs("      \"tie_length\": ", out);
    tsg_json_nums(out, e->tie_length, nt);
    fputs(",\n      \"tie_tension\": ", out);
    tsg_json_nums(out, e->tie_tension, nt);
    if (e->nodes)
        json_nodes(out, m, e);
    fputs("\n    }", out);
}

tsg_status tsg_write_catalogue_json(FILE *out, const tsg_problem *p, const tsg_catalogue *c)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const size_t count = tsg_catalogue_count(c);
    tsg_catalogue_info in;
    const tsg_explore_options *o;
    size_t k, i;
    const int general = tsg_model_is_general(m);
    int first;

    tsg_catalogue_info_get(c, &in);
    o = &in.options;
    fputs("{\n  \"source\": ", out);
    tsg_json_str(out, p ? tsg_problem_source(p) : NULL);
    fputs(",\n  \"units\": ", out);
    tsg_json_units(out, p);
    fprintf(out, ",\n  \"method\": \"%s\",\n", tsg_method_name(in.method));
    fprintf(out, "  \"struts\": %zu,\n  \"ties_count\": %zu,\n", n, nt);
    if (general)
        fprintf(out, "  \"nodes_count\": %zu,\n  \"coordinates\": %zu,\n", tsg_model_nnodes(m),
                tsg_model_nq(m));
    fprintf(out, "  \"load_factor\": 1,\n  \"seed\": %llu,\n", (unsigned long long)in.seed);
    fprintf(out, "  \"starts\": %zu,\n  \"attempted\": %zu,\n  \"converged\": %zu,\n", in.starts,
            in.attempted, in.converged);
    fputs("  \"failed\": {", out);
    failed_list(out, &in, 1);
    fprintf(out, "},\n  \"interrupted\": %s,\n", tf(in.interrupted));
    fputs("  \"distribution\": {", out);
    if (o->directions == TSG_DIRECTIONS_SPHERE)
        fputs("\"directions\": \"sphere\", ", out);
    else if (general)
        fputs("\"directions\": \"angles\", ", out);
    fputs("\"eps\": ", out);
    tsg_json_nums(out, &o->eps_min, 2);
    fputs(", \"beta\": ", out);
    tsg_json_nums(out, &o->beta_min, 2);
    if (o->bases == TSG_BASES_BOX) {
        fputs(", \"bases\": \"box\", \"box\": ", out);
        tsg_json_nums(out, o->box, 4);
    } else {
        fputs(", \"bases\": \"around\", \"base_radius\": ", out);
        tsg_json_num(out, o->base_radius * in.lmax);
    }
    fprintf(out, ", \"random_starts\": %zu, \"near_starts\": %zu, \"near_radius\": ", o->starts,
            o->near_starts);
    tsg_json_num(out, o->near_radius);
    fprintf(out, ", \"path_end_found\": %s},\n", tf(in.path_end_found));
    fprintf(out, "  \"valid_only\": %s,\n  \"dropped_invalid\": %zu,\n", tf(o->valid_only),
            in.dropped_invalid);
    fprintf(out, "  \"max_iter\": %d,\n  \"tolerance\": ", o->max_iter);
    tsg_json_num(out, in.tol);
    fputs(",\n  \"rigid_motions\": [", out);
    for (k = 0, first = 1; k < (general ? 6u : 3u); k++)
        if (in.rigid_mask & (1u << k)) {
            fprintf(out, "%s\"%s\"", first ? "" : ", ", (general ? rigid_nodes : rigid_thesis)[k]);
            first = 0;
        }
    fprintf(out, "],\n  \"symmetry\": \"%s\",\n  \"symmetry_order\": %zu,\n",
            in.options.symmetry == TSG_SYMMETRY_MIRROR ? "mirror"
            : in.symmetry_requested                    ? "cyclic"
                                                       : "none",
            in.symmetry_order);
    fputs("  \"radius\": ", out);
    tsg_json_num(out, in.radius);
    fputs(",\n  \"longest_strut\": ", out);
    tsg_json_num(out, in.lmax);
    fprintf(out, ",\n  \"count\": %zu,\n  \"equilibria\": [", count);
    for (k = 0; k < count; k++)
        json_equilibrium(out, c, k);
    fputs(count ? "\n  ],\n" : "],\n", out);
    fputs("  \"tie_names\": [", out);
    for (i = 0; i < nt; i++) {
        if (i)
            fputs(", ", out);
        tsg_json_str(out, tsg_model_tie(m, i)->name);
    }
    fputs("],\n  ", out);
    tsg_json_tie_structure(out, m);
    fputs("\n}\n", out);
    return tsg_write_status(out);
}

/* ------------------------------------------------------------ CSV */

tsg_status tsg_write_catalogue_csv_equilibria(FILE *out, const tsg_catalogue *c)
{
    size_t k;
    fputs("index,pi,verified,residual_max,residual_scale,newton3_max,stability,"
          "negative_eigenvalues,min_eigenvalue,valid,taut,min_tension,above_ground,"
          "min_top_z,strut_distance,tie_distance,touching,starts,first_start\n",
          out);
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        fprintf(out, "%zu", k + 1);
        tsg_csv_num(out, e->pi);
        fprintf(out, ",%d", e->verified);
        tsg_csv_num(out, e->residual_max);
        tsg_csv_num(out, e->residual_scale);
        tsg_csv_num(out, e->newton3_max);
        fprintf(out, ",%s,%zu", tsg_stab_class_name(e->stab_class), e->stab_index);
        tsg_csv_num(out, e->neig ? e->eig[0] : NAN);
        fprintf(out, ",%d,%d", e->valid, e->taut);
        tsg_csv_num(out, e->min_tension);
        fprintf(out, ",%d", e->above_ground);
        tsg_csv_num(out, e->min_top_z);
        tsg_csv_num(out, e->contact.strut_distance);
        tsg_csv_num(out, e->contact.tie_distance);
        fprintf(out, ",%d,%zu,%zu\n", e->contact.touching, e->starts, e->first_start);
    }
    return tsg_write_status(out);
}

tsg_status tsg_write_catalogue_csv_struts(FILE *out, const tsg_catalogue *c)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const size_t n = tsg_model_nstruts(m);
    size_t k, j, nd[2];
    if (tsg_model_is_general(m)) {
        /* a structure of nodes: each strut's nodes, axial force and ends */
        fputs("index,strut,node1,node2,force,x1,y1,z1,x2,y2,z2\n", out);
        for (k = 0; k < tsg_catalogue_count(c); k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
            for (j = 0; j < n; j++) {
                tsg_model_strut_nodes(m, j, nd);
                fprintf(out, "%zu,%zu,%zu,%zu", k + 1, j + 1, nd[0] + 1, nd[1] + 1);
                tsg_csv_num(out, e->strut_force[j]);
                tsg_csv_nums(out, e->E + 3 * j, 3);
                tsg_csv_nums(out, e->A + 3 * j, 3);
                fputc('\n', out);
            }
        }
        return tsg_write_status(out);
    }
    fputs("index,strut,a,b,eps,beta,Ax,Ay,Az,start_a,start_b,start_eps,start_beta\n", out);
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        for (j = 0; j < n; j++) {
            fprintf(out, "%zu,%zu", k + 1, j + 1);
            tsg_csv_nums(out, e->q + 4 * j, 4);
            tsg_csv_nums(out, e->A + 3 * j, 3);
            tsg_csv_nums(out, e->start_q + 4 * j, 4);
            fputc('\n', out);
        }
    }
    return tsg_write_status(out);
}

tsg_status tsg_write_catalogue_csv_ties(FILE *out, const tsg_catalogue *c)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const size_t nt = tsg_model_nties(m);
    size_t k, i;
    fputs("index,tie,name,length,free_length,tension\n", out);
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        for (i = 0; i < nt; i++) {
            const tsg_tie *t = tsg_model_tie(m, i);
            fprintf(out, "%zu,%zu,%s", k + 1, i + 1, t->name);
            tsg_csv_num(out, e->tie_length[i]);
            tsg_csv_num(out, t->free_length);
            tsg_csv_num(out, e->tie_tension[i]);
            fputc('\n', out);
        }
    }
    return tsg_write_status(out);
}
