/* SPDX-License-Identifier: MIT */
/* The catalogue of equilibria of `tensegrity explore` drawn as a grid of
   small 3D views (docs/render.md), from the catalogue's JSON document as the
   reader of doc.c holds it: each view with its floor and bases, on one scale
   for every cell, what lies below the floor drawn under a translucent floor
   and dashed, labelled with its stability class, index, Pi, the starts that
   reached it and, for an equilibrium that is not a valid tensegrity, why.
   The projection is tsg_render_project's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/out.h"
#include "render/render_impl.h"
#include "tsg_explore.h"
#include "tsg_io.h"

/* Cell size and margins of the grid, in SVG px. */
#define CELL_W 240.0
#define CELL_H 290.0
#define CELL_PAD 14.0
#define LABEL_H 82.0    /* the text under the view: 2 lines and 3 reasons */
#define REASON_CHARS 38 /* characters of 10 px type in a cell's width */
#define GRID_COLUMNS 4
#define FLOOR_PAD 0.12 /* the floor reaches this share of the span beyond the points */
#define BELOW_COLOUR "#c0392b"

/* The points of an equilibrium: its bases and tops, or the nodes of a
   structure of nodes; point j of them. */
static size_t entry_npoints(const tsg_render_doc *doc)
{
    return doc->nodes ? doc->nnodes : 2 * doc->n;
}
static const double *entry_point(const tsg_render_doc *doc, const rstep *st, size_t j)
{
    return doc->nodes ? st->X + 3 * j : j < doc->n ? st->E + 3 * j : st->A + 3 * (j - doc->n);
}

/* The floor of one equilibrium: the rectangle in z = 0 around its bases
   and tops, FLOOR_PAD of their span beyond them. */
static void entry_floor(const tsg_render_doc *doc, const rstep *st, double f[4])
{
    double span;
    size_t j;
    f[0] = f[2] = HUGE_VAL, f[1] = f[3] = -HUGE_VAL;
    for (j = 0; j < entry_npoints(doc); j++) {
        const double *p = entry_point(doc, st, j);
        f[0] = fmin(f[0], p[0]), f[1] = fmax(f[1], p[0]);
        f[2] = fmin(f[2], p[1]), f[3] = fmax(f[3], p[1]);
    }
    span = fmax(fmax(f[1] - f[0], f[3] - f[2]), 1e-300);
    f[0] -= FLOOR_PAD * span, f[1] += FLOOR_PAD * span;
    f[2] -= FLOOR_PAD * span, f[3] += FLOOR_PAD * span;
}

/* The projected extent [hmin, hmax, vmin, vmax] of an equilibrium and its
   floor. */
static void entry_extent(const tsg_render_view *view, const tsg_render_doc *doc, const rstep *st,
                         double ext[4])
{
    double f[4], p[3], q[3];
    const size_t np = entry_npoints(doc);
    size_t j;
    int k;
    entry_floor(doc, st, f);
    ext[0] = ext[2] = HUGE_VAL, ext[1] = ext[3] = -HUGE_VAL;
    for (j = 0; j < np + 4; j++) {
        if (j < np) {
            tsg_render_project(view, entry_point(doc, st, j), q);
        } else {
            k = (int)(j - np);
            p[0] = f[k & 1], p[1] = f[2 + (k >> 1)], p[2] = 0;
            tsg_render_project(view, p, q);
        }
        ext[0] = fmin(ext[0], q[0]), ext[1] = fmax(ext[1], q[0]);
        ext[2] = fmin(ext[2], q[1]), ext[3] = fmax(ext[3], q[1]);
    }
}

typedef struct {
    const tsg_render_view *view;
    double s, cx, cy;
} cell_frame;

static void cell_xy(const cell_frame *c, const double p[3], double *X, double *Y)
{
    double q[3];
    tsg_render_project(c->view, p, q);
    *X = c->cx + c->s * q[0];
    *Y = c->cy - c->s * q[1];
}

/* The part of segment a-b above the floor (above 1) or below it (above 0)
   into u, v; returns 0 if there is none. */
static int segment_part(const double *a, const double *b, int above, double u[3], double v[3])
{
    int ina = above ? a[2] >= 0 : a[2] < 0, inb = above ? b[2] >= 0 : b[2] < 0, k;
    double t, m[3];
    if (!ina && !inb)
        return 0;
    if (ina && inb) {
        memcpy(u, a, 3 * sizeof *u), memcpy(v, b, 3 * sizeof *v);
        return 1;
    }
    t = a[2] / (a[2] - b[2]); /* where z = 0 */
    for (k = 0; k < 3; k++)
        m[k] = a[k] + t * (b[k] - a[k]);
    m[2] = 0;
    memcpy(u, ina ? a : m, 3 * sizeof *u);
    memcpy(v, ina ? m : b, 3 * sizeof *v);
    return 1;
}

static void line_px(FILE *out, const cell_frame *c, const double *u, const double *v)
{
    double X1, Y1, X2, Y2;
    cell_xy(c, u, &X1, &Y1);
    cell_xy(c, v, &X2, &Y2);
    tsg_svg_attr_px(out, "x1", X1);
    tsg_svg_attr_px(out, "y1", Y1);
    tsg_svg_attr_px(out, "x2", X2);
    tsg_svg_attr_px(out, "y2", Y2);
}

/* Member i (a strut for i < n, else tie i - n): its ends. */
static void member_ends(const tsg_render_doc *doc, const rstep *st, size_t i, const double **a,
                        const double **b)
{
    if (i < doc->n)
        *a = st->E + 3 * i, *b = st->A + 3 * i;
    else
        tsg_doc_tie_ends(doc, st, i - doc->n, a, b);
}

/* Member i's element: `line.strut` or `line.tie` for the part above the
   floor (or, for a member wholly below it, the whole, marked data-below),
   `line.below-floor` for a part below the floor of a member that is partly
   above it.  below: 1 draws the parts below the floor, 0 those above. */
static void draw_member(FILE *out, const tsg_render_doc *doc, const rstep *st, size_t i,
                        const cell_frame *c, int below)
{
    const double *a, *b;
    double u[3], v[3], w[3], x[3];
    int has_above, has_below, strut = i < doc->n, slack = !strut && !(st->tension[i - doc->n] > 0);
    const char *cls = strut ? "strut" : "tie";
    member_ends(doc, st, i, &a, &b);
    has_above = segment_part(a, b, 1, u, v);
    has_below = segment_part(a, b, 0, w, x);
    if (below && !has_below)
        return;
    if (!below && !has_above)
        return;
    if (below && has_above)
        fprintf(out, "<line class=\"below-floor\" data-%s=\"", cls);
    else
        fprintf(out, "<line class=\"%s\" data-%s=\"", cls, cls);
    if (strut)
        fprintf(out, "%zu\"", i + 1);
    else {
        tsg_svg_xml(out, doc->ties[i - doc->n].name);
        fputc('"', out);
    }
    if (below)
        fputs(" data-below=\"1\"", out);
    line_px(out, c, below ? w : u, below ? x : v);
    if (strut)
        fprintf(out, " stroke=\"%s\" stroke-width=\"4\" stroke-linecap=\"round\"%s/>\n",
                below ? BELOW_COLOUR : STRUT_COLOUR, below ? " stroke-dasharray=\"5 3\"" : "");
    else
        fprintf(out, " stroke=\"%s\" stroke-width=\"1.2\"%s/>\n",
                below   ? BELOW_COLOUR
                : slack ? SLACK_COLOUR
                        : "#e08a1e",
                below || slack ? " stroke-dasharray=\"4 3\"" : "");
}

/* Why an equilibrium is not a valid tensegrity, one reason per line
   (docs/explore.md: taut, above_ground, struts_touch, tie_through_strut). */
static size_t reasons(const tsg_render_doc *doc, const rentry *en, char lines[4][96])
{
    size_t k = 0;
    char num[32];
    const char *u = doc->unit_force ? doc->unit_force : "",
               *l = doc->unit_length ? doc->unit_length : "";
    if (!en->taut) {
        snprintf(num, sizeof num, "%.4g", en->min_tension);
        snprintf(lines[k++], 96, "tie %.24s pushes: tension %s%s%.16s",
                 en->min_tension_tie ? en->min_tension_tie : "?", num, u[0] ? " " : "", u);
    }
    if (!en->above_ground) {
        snprintf(num, sizeof num, "%.4g", en->min_top_z);
        snprintf(lines[k++], 96, "top A%ld below the floor: z = %s%s%.16s", en->lowest_strut, num,
                 l[0] ? " " : "", l);
    }
    if (en->struts_touch) {
        snprintf(num, sizeof num, "%.4g", en->strut_distance);
        snprintf(lines[k++], 96, "struts %ld and %ld touch (%s apart)", en->strut_pair[0],
                 en->strut_pair[1], num);
    }
    if (en->tie_through && k < 4)
        snprintf(lines[k++], 96, "tie %.24s through strut %ld",
                 en->tie_strut_tie ? en->tie_strut_tie : "?", en->tie_strut);
    if (!en->valid && k == 0)
        snprintf(lines[k++], 96, "not a valid tensegrity");
    return k;
}

tsg_status tsg_render_doc_catalogue_svg(FILE *out, const tsg_render_doc *doc,
                                        const tsg_render_view *view_in)
{
    const size_t count = doc ? doc->nsteps : 0;
    const size_t cols = count < GRID_COLUMNS ? (count ? count : 1) : GRID_COLUMNS;
    const size_t rows = count ? (count + cols - 1) / cols : 1;
    const double area_w = CELL_W - 2 * CELL_PAD, area_h = CELL_H - 2 * CELL_PAD - LABEL_H;
    tsg_render_view view;
    double s = HUGE_VAL, ext[4];
    size_t k, j, i;
    char buf[160];
    if (!out || !doc || !doc->entries)
        return TSG_EINVAL;
    if (view_in)
        view = *view_in;
    else
        tsg_render_view_default(&view);
    /* one scale for every cell: the largest that fits each equilibrium and
       its floor into its cell */
    for (k = 0; k < count; k++) {
        entry_extent(&view, doc, &doc->steps[k], ext);
        s = fmin(s, fmin(area_w / fmax(ext[1] - ext[0], 1e-300),
                         area_h / fmax(ext[3] - ext[2], 1e-300)));
    }
    if (!isfinite(s))
        s = 1;
    tsg_svg_open(out, (double)cols * CELL_W, (double)rows * CELL_H, "catalogue");
    tsg_svg_attr_g17(out, "data-scale", s);
    fputs(">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n", out);
    if (count == 0)
        tsg_svg_text(out, CELL_W / 2, CELL_H / 2, "font-size=\"13\" text-anchor=\"middle\"",
                     "no equilibrium in the catalogue");
    for (k = 0; k < count; k++) {
        const rstep *st = &doc->steps[k];
        const rentry *en = &doc->entries[k];
        double x0 = (double)(k % cols) * CELL_W, y0 = (double)(k / cols) * CELL_H, f[4], p[3];
        char lines[4][96];
        size_t nr;
        cell_frame c;
        entry_extent(&view, doc, st, ext);
        c.view = &view, c.s = s;
        c.cx = x0 + CELL_W / 2 - s * (ext[0] + ext[1]) / 2;
        c.cy = y0 + CELL_PAD + area_h / 2 + s * (ext[2] + ext[3]) / 2;
        fprintf(out, "<g class=\"equilibrium\" data-index=\"%zu\" data-class=\"%s\"", k + 1,
                tsg_doc_stab_names[st->stab]);
        tsg_svg_attr_g17(out, "data-pi", st->pi);
        fprintf(out, " data-valid=\"%d\">\n", en->valid);
        fputs("<rect class=\"cell\"", out);
        tsg_svg_box(out, x0 + 2, y0 + 2, CELL_W - 4, CELL_H - 4);
        fprintf(out, " fill=\"%s\" stroke=\"#cccccc\"/>\n", en->valid ? "#f4fbf4" : "#fbf4f4");
        /* below the floor first, then the floor over it, then the rest */
        for (i = 0; i < doc->n + doc->nties; i++)
            draw_member(out, doc, st, i, &c, 1);
        entry_floor(doc, st, f);
        fputs("<path class=\"floor\" d=\"", out);
        for (j = 0; j < 4; j++) {
            static const int corner[4][2] = { { 0, 2 }, { 1, 2 }, { 1, 3 }, { 0, 3 } };
            double X, Y;
            p[0] = f[corner[j][0]], p[1] = f[corner[j][1]], p[2] = 0;
            cell_xy(&c, p, &X, &Y);
            fputc(j ? 'L' : 'M', out);
            tsg_svg_px(out, X), fputc(' ', out), tsg_svg_px(out, Y);
        }
        fputs("Z\" fill=\"#e9edf0\" fill-opacity=\"0.8\" stroke=\"#b8c0c8\"/>\n", out);
        for (j = 0; doc->nodes && j < doc->nnodes; j++) {
            /* a structure of nodes: its supported nodes */
            double X, Y;
            if (!doc->fix[j])
                continue;
            cell_xy(&c, st->X + 3 * j, &X, &Y);
            fprintf(out, "<path class=\"support\" data-node=\"%zu\" d=\"M", j + 1);
            tsg_svg_px(out, X), fputc(' ', out), tsg_svg_px(out, Y);
            fputs(" l-4 7 h8 z\" fill=\"#c7ced5\" stroke=\"" STRUT_COLOUR "\"/>\n", out);
        }
        for (j = 0; !doc->nodes && j < doc->n; j++) {
            double X, Y;
            cell_xy(&c, st->E + 3 * j, &X, &Y);
            fprintf(out, "<path class=\"base\" data-strut=\"%zu\" d=\"M", j + 1);
            tsg_svg_px(out, X), fputc(' ', out), tsg_svg_px(out, Y);
            fputs(" l-4 7 h8 z\" fill=\"#c7ced5\" stroke=\"" STRUT_COLOUR "\"/>\n", out);
        }
        for (i = doc->n; i < doc->n + doc->nties; i++)
            draw_member(out, doc, st, i, &c, 0);
        for (i = 0; i < doc->n; i++)
            draw_member(out, doc, st, i, &c, 0);
        /* the text: class and index, Pi and starts, and the reasons */
        snprintf(buf, sizeof buf, "#%zu %s (index %ld)", k + 1, tsg_doc_stab_names[st->stab],
                 st->stab_index);
        tsg_svg_text(out, x0 + CELL_W / 2, y0 + CELL_H - CELL_PAD - LABEL_H + 16,
                     "class=\"cell-label\" font-size=\"13\" text-anchor=\"middle\"", buf);
        snprintf(buf, sizeof buf, "Pi = %.6g, %ld start%s, %s", st->pi, en->starts,
                 en->starts == 1 ? "" : "s", en->valid ? "valid" : "NOT VALID");
        tsg_svg_text(out, x0 + CELL_W / 2, y0 + CELL_H - CELL_PAD - LABEL_H + 32,
                     "class=\"cell-label\" font-size=\"11\" text-anchor=\"middle\" "
                     "fill=\"#555555\"",
                     buf);
        nr = en->valid ? 0 : reasons(doc, en, lines);
        for (j = 0; j < nr && j < 3; j++)
            tsg_svg_text_fit(out, x0 + CELL_W / 2,
                             y0 + CELL_H - CELL_PAD - LABEL_H + 48 + 14 * (double)j,
                             "class=\"cell-label reason\" font-size=\"10\" text-anchor=\"middle\" "
                             "fill=\"" BELOW_COLOUR "\"",
                             lines[j], REASON_CHARS);
        fputs("</g>\n", out);
    }
    fputs("</svg>\n", out);
    return tsg_write_status(out);
}

tsg_status tsg_render_catalogue_svg(FILE *out, const tsg_catalogue *cat,
                                    const tsg_render_view *view)
{
    /* one code path: the catalogue's JSON document, read back and drawn */
    char *text = NULL;
    size_t len = 0;
    tsg_render_doc *doc = NULL;
    tsg_status st;
    FILE *mem;
    if (!out || !cat)
        return TSG_EINVAL;
    mem = open_memstream(&text, &len);
    if (!mem)
        return TSG_ENOMEM;
    st = tsg_write_catalogue_json(mem, NULL, cat);
    if (fclose(mem) != 0 && st == TSG_OK)
        st = TSG_ENOMEM;
    if (st == TSG_OK)
        st = tsg_render_read_string(text, len, "<catalogue>", &doc, NULL, 0);
    free(text);
    if (st == TSG_OK)
        st = tsg_render_doc_catalogue_svg(out, doc, view);
    tsg_render_free(doc);
    return st;
}
