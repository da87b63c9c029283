/* SPDX-License-Identifier: MIT */
/* The catalogue of equilibria of `tensegrity explore` drawn as a grid of
   small 3D views (docs/render.md), each labelled with its stability class,
   index, Pi and validity.  The projection is tsg_render_project's. */
#include <math.h>
#include <stdio.h>

#include "io/out.h"
#include "tsg_explore.h"
#include "tsg_render.h"

/* Cell size and margins of the grid, in SVG px. */
#define CELL_W 220.0
#define CELL_H 230.0
#define CELL_PAD 16.0
#define LABEL_H 40.0
#define GRID_COLUMNS 4

tsg_status tsg_render_catalogue_svg(FILE *out, const tsg_catalogue *cat,
                                    const tsg_render_view *view_in)
{
    const tsg_model *m = tsg_catalogue_model(cat);
    const size_t count = tsg_catalogue_count(cat), n = tsg_model_nstruts(m);
    const size_t nt = tsg_model_nties(m);
    const size_t cols = count < GRID_COLUMNS ? (count ? count : 1) : GRID_COLUMNS;
    const size_t rows = (count + cols - 1) / cols;
    tsg_render_view view;
    size_t k, j, i;
    if (!out || !cat)
        return TSG_EINVAL;
    if (view_in)
        view = *view_in;
    else
        tsg_render_view_default(&view);
    fprintf(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                 "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                 "viewBox=\"0 0 %.0f %.0f\" class=\"catalogue\">\n"
                 "<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n",
            cols * CELL_W, rows * CELL_H + 0.0, cols * CELL_W, rows * CELL_H + 0.0);
    for (k = 0; k < count; k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(cat, k);
        double x0 = (double)(k % cols) * CELL_W, y0 = (double)(k / cols) * CELL_H;
        double lo[2] = { HUGE_VAL, HUGE_VAL }, hi[2] = { -HUGE_VAL, -HUGE_VAL }, s, cx, cy;
        double p[3];
        /* fit this equilibrium's projected points into its cell */
        for (j = 0; j < 2 * n; j++) {
            tsg_render_project(&view, j < n ? e->E + 3 * j : e->A + 3 * (j - n), p);
            for (i = 0; i < 2; i++)
                lo[i] = fmin(lo[i], p[i]), hi[i] = fmax(hi[i], p[i]);
        }
        s = fmin((CELL_W - 2 * CELL_PAD) / fmax(hi[0] - lo[0], 1e-300),
                 (CELL_H - 2 * CELL_PAD - LABEL_H) / fmax(hi[1] - lo[1], 1e-300));
        cx = x0 + CELL_W / 2 - s * (lo[0] + hi[0]) / 2;
        cy = y0 + CELL_PAD + (CELL_H - 2 * CELL_PAD - LABEL_H) / 2 + s * (lo[1] + hi[1]) / 2;
        fprintf(out, "<g class=\"equilibrium\" data-index=\"%zu\" data-class=\"%s\" "
                     "data-pi=\"%.17g\" data-valid=\"%d\">\n",
                k + 1, tsg_stab_class_name(e->stab_class), e->pi, e->valid);
        fprintf(out, "<rect x=\"%.3f\" y=\"%.3f\" width=\"%.3f\" height=\"%.3f\" fill=\"%s\" "
                     "stroke=\"#cccccc\"/>\n",
                x0 + 2, y0 + 2, CELL_W - 4, CELL_H - 4, e->valid ? "#f4fbf4" : "#fbf4f4");
        for (i = 0; i < nt; i++) {
            const tsg_tie *t = tsg_model_tie(m, i);
            double a[3], b[3];
            tsg_render_project(&view, (t->end1 == TSG_TOP ? e->A : e->E) + 3 * t->strut1, a);
            tsg_render_project(&view, (t->end2 == TSG_TOP ? e->A : e->E) + 3 * t->strut2, b);
            fprintf(out, "<line class=\"tie\" data-tie=\"%s\" x1=\"%.3f\" y1=\"%.3f\" x2=\"%.3f\" "
                         "y2=\"%.3f\" stroke=\"%s\" stroke-width=\"1.2\"%s/>\n",
                    t->name, cx + s * a[0], cy - s * a[1], cx + s * b[0], cy - s * b[1],
                    e->tie_tension[i] > 0 ? "#e08a1e" : "#999999",
                    e->tie_tension[i] > 0 ? "" : " stroke-dasharray=\"4 3\"");
        }
        for (j = 0; j < n; j++) {
            double a[3], b[3];
            tsg_render_project(&view, e->E + 3 * j, a);
            tsg_render_project(&view, e->A + 3 * j, b);
            fprintf(out, "<line class=\"strut\" data-strut=\"%zu\" x1=\"%.3f\" y1=\"%.3f\" "
                         "x2=\"%.3f\" y2=\"%.3f\" stroke=\"#2f3b45\" stroke-width=\"4\" "
                         "stroke-linecap=\"round\"/>\n",
                    j + 1, cx + s * a[0], cy - s * a[1], cx + s * b[0], cy - s * b[1]);
        }
        fprintf(out, "<text x=\"%.3f\" y=\"%.3f\" font-family=\"sans-serif\" font-size=\"13\" "
                     "text-anchor=\"middle\">#%zu %s (index %zu)</text>\n",
                x0 + CELL_W / 2, y0 + CELL_H - CELL_PAD - 16, k + 1,
                tsg_stab_class_name(e->stab_class), e->stab_index);
        fprintf(out, "<text x=\"%.3f\" y=\"%.3f\" font-family=\"sans-serif\" font-size=\"11\" "
                     "text-anchor=\"middle\" fill=\"#555555\">Pi = %.6g, %s, %zu start%s</text>\n",
                x0 + CELL_W / 2, y0 + CELL_H - CELL_PAD, e->pi,
                e->valid ? "a valid tensegrity" : "not valid", e->starts,
                e->starts == 1 ? "" : "s");
        fputs("</g>\n", out);
    }
    fputs("</svg>\n", out);
    return tsg_write_status(out);
}
