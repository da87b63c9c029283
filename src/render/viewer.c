/* SPDX-License-Identifier: MIT */
/* The viewer (docs/render.md): one self-contained HTML page, the page of
   src/render/viewer.html with the document's data written into it. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/json_in.h"
#include "io/out.h"
#include "render/render_impl.h"

/* ----------------------------------------------------------------- viewer */

/* src/viewer.html as a C string, made by the Makefile. */
static const char viewer_page[] =
#include "viewer_html.h"
    ;
#define DATA_LINE "/*@TSG_DATA@*/"
#define VIEWER_DIGITS 10 /* significant digits of the numbers in the page */

/* A JSON string that is safe inside <script>: besides the JSON escapes,
   < > & are \u003c \u003e \u0026 (so no "</script" or "<!--" can appear),
   U+2028 and U+2029 are escaped, invalid UTF-8 becomes U+FFFD. */
static void js_str(FILE *out, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    if (!s) {
        fputs("null", out);
        return;
    }
    fputc('"', out);
    while (*p) {
        size_t n = tsg_svg_utf8_len(p);
        if (n == 0) {
            fputs("\\ufffd", out);
            p++;
            continue;
        }
        if (n == 3 && p[0] == 0xE2 && p[1] == 0x80 && (p[2] == 0xA8 || p[2] == 0xA9)) {
            fprintf(out, "\\u%04x", p[2] == 0xA8 ? 0x2028 : 0x2029);
        } else if (n > 1) {
            fwrite(p, 1, n, out);
        } else if (*p == '"' || *p == '\\') {
            fputc('\\', out), fputc(*p, out);
        } else if (*p < 0x20 || *p == '<' || *p == '>' || *p == '&') {
            fprintf(out, "\\u%04x", *p);
        } else {
            fputc(*p, out);
        }
        p += n;
    }
    fputc('"', out);
}

static void js_num(FILE *out, double x)
{
    if (isfinite(x))
        fprintf(out, "%.*g", VIEWER_DIGITS, x + 0.0);
    else
        fputs("null", out);
}

static void js_points(FILE *out, const double *x, size_t n)
{
    size_t j;
    fputc('[', out);
    for (j = 0; j < n; j++) {
        fputs(j ? ",[" : "[", out);
        js_num(out, x[3 * j]), fputc(',', out);
        js_num(out, x[3 * j + 1]), fputc(',', out);
        js_num(out, x[3 * j + 2]);
        fputc(']', out);
    }
    fputc(']', out);
}

static void js_nums(FILE *out, const double *x, size_t n)
{
    size_t i;
    fputc('[', out);
    for (i = 0; i < n; i++) {
        if (i)
            fputc(',', out);
        js_num(out, x[i]);
    }
    fputc(']', out);
}

/* The data's document part: its texts and ties. */
static void data_document(FILE *out, const tsg_render_doc *doc)
{
    size_t i, k;
    fputs("var TSG_DATA = {\n\"source\": ", out);
    js_str(out, doc->source);
    fputs(",\n\"description\": ", out);
    js_str(out, doc->description);
    fputs(",\n\"status\": ", out);
    js_str(out, doc->status ? doc->status : "unknown");
    fputs(",\n\"message\": ", out);
    js_str(out, doc->message);
    fputs(",\n\"method\": ", out);
    js_str(out, doc->method);
    fputs(",\n\"units\": ", out);
    if (doc->unit_length && doc->unit_force) {
        fputs("{\"length\": ", out);
        js_str(out, doc->unit_length);
        fputs(", \"force\": ", out);
        js_str(out, doc->unit_force);
        fputc('}', out);
    } else {
        fputs("null", out);
    }
    fprintf(out, ",\n\"struts\": %zu,\n\"ties\": [", doc->n);
    for (i = 0; i < doc->nties; i++) {
        const rtie *t = &doc->ties[i];
        fputs(i ? ",\n{\"name\": " : "\n{\"name\": ", out);
        js_str(out, t->name);
        if (doc->nodes) /* a structure of nodes: the tie's nodes (0-based) */
            fprintf(out, ", \"n\": [%zu,%zu]}", t->node[0], t->node[1]);
        else
            fprintf(out, ", \"e\": [[%zu,%d],[%zu,%d]]}", t->strut[0], t->top[0], t->strut[1],
                    t->top[1]);
    }
    fputs("],\n", out);
    if (doc->nodes) {
        /* its nodes, and the supports: [node (0-based), "xyz"] */
        fprintf(out, "\"nodes\": %zu,\n\"supports\": [", doc->nnodes);
        for (i = 0, k = 0; i < doc->nnodes; i++)
            if (doc->fix[i])
                fprintf(out, "%s[%zu,\"%s%s%s\"]", k++ ? "," : "", i,
                        doc->fix[i] & RFIX_X ? "x" : "", doc->fix[i] & RFIX_Y ? "y" : "",
                        doc->fix[i] & RFIX_Z ? "z" : "");
        fputs("],\n", out);
    }
}

/* The colour scales, the floor and the default view, with the projection
   of the last state's first top by tsg_render_project() at three views,
   which the page's self-test compares with its own. */
static void data_scales(FILE *out, const tsg_render_doc *doc, double tmax)
{
    static const double check_views[][2] = { { -37.5, 30 }, { 123.4, -20.5 }, { 0, 90 } };
    /* a structure of nodes, which may have no strut: its first node */
    const double *p = doc->nodes ? doc->steps[doc->nsteps - 1].X : doc->steps[doc->nsteps - 1].A;
    tsg_render_view view;
    tsg_doc_floor_rect f;
    double q[3];
    char colour[8];
    size_t k;
    tsg_render_view_default(&view);
    tsg_doc_floor(doc, &f);
    fputs("\"tension_max\": ", out);
    js_num(out, tmax);
    fputs(",\n\"colour_stops\": [", out);
    for (k = 0; k < TSG_SVG_NSTOPS; k++) {
        tsg_svg_tension_colour(tsg_svg_tension_stops[k].at * tmax, tmax, colour);
        fprintf(out, "%s[%.3f,\"%s\"]", k ? "," : "", tsg_svg_tension_stops[k].at, colour);
    }
    fputs("],\n\"slack_colour\": \"" SLACK_COLOUR "\", \"slack_dash\": \"" SLACK_DASH "\",\n", out);
    fputs("\"arrow_colours\": {\"load\": \"" LOAD_COLOUR "\", \"reaction\": \"" REACTION_COLOUR
          "\", \"moment\": \"" MOMENT_COLOUR "\"},\n",
          out);
    fputs("\"stab_colours\": {", out);
    for (k = 0; k < TSG_DOC_NSTAB; k++)
        fprintf(out, "%s\"%s\": \"%s\"", k ? ", " : "", tsg_doc_stab_names[k],
                tsg_svg_stab_colours[k]);
    fputs("},\n\"floor\": {\"x0\": ", out);
    js_num(out, f.x0), fputs(", \"x1\": ", out), js_num(out, f.x1);
    fputs(", \"y0\": ", out), js_num(out, f.y0), fputs(", \"y1\": ", out), js_num(out, f.y1);
    fputs(", \"grid\": ", out), js_num(out, f.grid);
    fputs("},\n\"view\": {\"azimuth\": ", out);
    js_num(out, view.azimuth_deg);
    fputs(", \"elevation\": ", out);
    js_num(out, view.elevation_deg);
    fputs("},\n\"checks\": [", out);
    for (k = 0; k < sizeof check_views / sizeof check_views[0]; k++) {
        view.azimuth_deg = check_views[k][0], view.elevation_deg = check_views[k][1];
        tsg_render_project(&view, p, q);
        fprintf(out,
                "%s\n{\"azimuth\": %.17g, \"elevation\": %.17g, \"p\": [%.17g,%.17g,%.17g], "
                "\"q\": [%.17g,%.17g,%.17g]}",
                k ? "," : "", view.azimuth_deg, view.elevation_deg, p[0], p[1], p[2], q[0], q[1],
                q[2]);
    }
    fputs("],\n", out);
}

/* One arrow of the data, the count-th: its kind, what it acts on (key
   "strut" or "node", index), tail, head and value. */
static void js_arrow(FILE *out, size_t count, const char *kind, const char *key, size_t index,
                     const double *t, const double *h, const double *value)
{
    fprintf(out, "%s{\"kind\": \"%s\", \"%s\": %zu, \"tail\": ", count ? "," : "", kind, key,
            index);
    js_nums(out, t, 3);
    fputs(", \"head\": ", out);
    js_nums(out, h, 3);
    fputs(", \"value\": ", out);
    js_nums(out, value, 3);
    fputc('}', out);
}

/* The arrows of state st (docs/render.md): per load, reaction and moment
   its kind, strut, tail, head and value, on the drawings' scales. */
static void js_arrows(FILE *out, const tsg_render_doc *doc, const rstep *st, double wf, double wm)
{
    static const char *const kinds[3] = { "load", "reaction", "moment" };
    double t[3], h[3], M[3];
    size_t j, count = 0;
    int kind;
    size_t k;
    fputs(",\n \"arrows\": [", out);
    for (kind = 0; kind < 2 && doc->nodes; kind++)
        for (j = 0; j < doc->nnodes; j++)
            /* a structure of nodes: the load and the reaction at a node */
            if (tsg_node_arrow(st, j, kind, wf, t, h))
                js_arrow(out, count++, kinds[kind], "node", j, t, h,
                         (kind ? st->NR : st->NF) + 3 * j);
    for (kind = 0; kind < 3; kind++)
        for (j = 0; j < doc->n; j++) {
            const double *value;
            if (kind < 2 && !tsg_force_arrow(st, j, kind, wf, t, h))
                continue;
            if (kind == 2) {
                if (!(wm > 0) || !tsg_moment_vector(st, j, M))
                    continue;
                for (k = 0; k < 3; k++)
                    t[k] = st->E[3 * j + k], h[k] = t[k] + wm * M[k];
            }
            value = kind == 0 ? st->F + 3 * j : kind == 1 ? st->R + 3 * j : M;
            js_arrow(out, count++, kinds[kind], "strut", j, t, h, value);
        }
    fputs("], \"axial\": ", out);
    if (st->axial)
        js_nums(out, st->axial, doc->n);
    else
        fputs("null", out);
}

/* The markers and the states. */
static void data_states(FILE *out, const tsg_render_doc *doc, double tmax)
{
    char colour[8];
    size_t i, s, k;
    tsg_doc_floor_rect floor;
    double wf, wm;
    tsg_doc_floor(doc, &floor);
    wf = tsg_arrow_scale(&floor, tsg_doc_max_force(doc));
    wm = tsg_arrow_scale(&floor, tsg_max_moment(doc));
    fputs("\"markers\": [", out);
    for (k = 0; k < doc->nmarkers; k++) {
        const rmarker *m = &doc->markers[k];
        fputs(k ? ",\n{\"from\": " : "\n{\"from\": ", out);
        js_num(out, m->from);
        fputs(", \"to\": ", out);
        js_num(out, m->to);
        fprintf(out, ", \"kind\": \"%s\", \"label\": ",
                m->kind == TSG_MARK_STABILITY ? "stability" : "event");
        js_str(out, m->label);
        fputc('}', out);
    }
    fputs("],\n\"steps\": [", out);
    for (s = 0; s < doc->nsteps; s++) {
        const rstep *st = &doc->steps[s];
        fputs(s ? ",\n{\"load_factor\": " : "\n{\"load_factor\": ", out);
        js_num(out, st->load_factor);
        fprintf(out, ", \"converged\": %s, \"status\": ", st->converged ? "true" : "false");
        js_str(out, st->status);
        fputs(", \"pi\": ", out);
        js_num(out, st->pi);
        fputs(", \"residual_max\": ", out);
        js_num(out, st->residual_max);
        fputs(", \"newton3_max\": ", out);
        js_num(out, st->newton3_max);
        fprintf(out, ", \"stability\": \"%s\", \"index\": %ld, \"min_eig\": ",
                tsg_doc_stab_names[st->stab], st->stab_index);
        js_num(out, st->min_eig);
        fputs(",\n \"E\": ", out);
        js_points(out, st->E, doc->n);
        fputs(",\n \"A\": ", out);
        js_points(out, st->A, doc->n);
        if (doc->nodes) {
            fputs(",\n \"N\": ", out);
            js_points(out, st->X, doc->nnodes);
        }
        fputs(",\n \"length\": ", out);
        js_nums(out, st->length, doc->nties);
        fputs(", \"free_length\": ", out);
        js_nums(out, st->free_length, doc->nties);
        fputs(", \"tension\": ", out);
        js_nums(out, st->tension, doc->nties);
        fputs(",\n \"colour\": [", out);
        for (i = 0; i < doc->nties; i++) {
            tsg_svg_tension_colour(st->tension[i], tmax, colour);
            fprintf(out, "%s\"%s\"", i ? "," : "", colour);
        }
        fputc(']', out);
        js_arrows(out, doc, st, wf, wm);
        fputc('}', out);
    }
    fputs("]\n};\n", out);
}

/* The data of the page: one JSON object (docs/render.md). */
static void viewer_data(FILE *out, const tsg_render_doc *doc)
{
    double tmax = tsg_doc_max_tension(doc);
    data_document(out, doc);
    data_scales(out, doc, tmax);
    data_states(out, doc, tmax);
}

tsg_status tsg_render_html(FILE *out, const tsg_render_doc *doc)
{
    const char *at;
    if (!out || !doc || doc->nsteps == 0)
        return TSG_EINVAL;
    at = strstr(viewer_page, DATA_LINE);
    if (!at)
        return TSG_EINVAL; /* not reached: the page has the line */
    fwrite(viewer_page, 1, (size_t)(at - viewer_page), out);
    viewer_data(out, doc);
    fputs(at + strlen(DATA_LINE), out);
    return tsg_write_status(out);
}
