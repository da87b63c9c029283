/* SPDX-License-Identifier: MIT */
/* The plots of the load path (docs/render.md): series of every state
   against the load factor, with their axes, the markers of the events and
   a legend that groups the curves that coincide. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json_in.h"
#include "io/out.h"
#include "render/render_impl.h"

/* ------------------------------------------------------------------ plots */

/* Layout of a plot (px): the plot area, and the legend to its right. */
#define PLOT_WIDTH 780
#define PLOT_HEIGHT 480
#define PLOT_LEFT 78
#define PLOT_TOP 62
#define PLOT_AREA_W 470
#define PLOT_AREA_H 350
#define PLOT_LEGEND_X (PLOT_LEFT + PLOT_AREA_W + 24)
#define LEGEND_LINE 17
#define LEGEND_CHARS 26   /* characters of 11 px type in a line of the legend */
#define LEGEND_NAMES 6    /* names of coinciding series listed */
#define COINCIDE_REL 1e-9 /* series this close (relative to the axis) are one curve */

/* Categorical colours (Tableau 10). */
static const char *const palette[] = { "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                       "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac" };
#define NPALETTE (sizeof palette / sizeof palette[0])
static const char *const dashes[] = { "", "7 3", "2 3", "9 3 2 3" };

typedef struct {
    char label[64];
    double *y;    /* nsteps values; NaN: missing */
    size_t group; /* the first series that coincides with this one */
} series;

typedef struct {
    double value;
    char label[64];
} reference;

typedef struct {
    double xmin, xmax, xstep, ymin, ymax, ystep;
    const double *xs; /* the x of each state; NULL: its load factor */
    int load_on_y;    /* the load factor is the y axis: markers are horizontal */
} axes;

/* The x of state k on the plot. */
static double state_x(const axes *ax, const tsg_render_doc *doc, size_t k)
{
    return ax->xs ? ax->xs[k] : doc->steps[k].load_factor;
}

static double plot_X(const axes *ax, double x)
{
    return PLOT_LEFT + PLOT_AREA_W * (x - ax->xmin) / (ax->xmax - ax->xmin);
}

static double plot_Y(const axes *ax, double y)
{
    return PLOT_TOP + PLOT_AREA_H * (ax->ymax - y) / (ax->ymax - ax->ymin);
}

static void draw_axes(FILE *out, const axes *ax, const char *xlabel, const char *ylabel)
{
    double t;
    int dx = tsg_svg_step_decimals(ax->xstep), dy = tsg_svg_step_decimals(ax->ystep);
    char buf[64];
    /* grid */
    fputs("<g class=\"grid\" stroke=\"#e3e6e9\" stroke-width=\"1\">\n", out);
    for (t = ax->xmin; t <= ax->xmax + 1e-9 * ax->xstep; t += ax->xstep)
        tsg_svg_line(out, plot_X(ax, t), PLOT_TOP, plot_X(ax, t), PLOT_TOP + PLOT_AREA_H, "");
    for (t = ax->ymin; t <= ax->ymax + 1e-9 * ax->ystep; t += ax->ystep)
        tsg_svg_line(out, PLOT_LEFT, plot_Y(ax, t), PLOT_LEFT + PLOT_AREA_W, plot_Y(ax, t), "");
    fputs("</g>\n", out);
    if (ax->ymin < 0 && ax->ymax > 0)
        tsg_svg_line(out, PLOT_LEFT, plot_Y(ax, 0), PLOT_LEFT + PLOT_AREA_W, plot_Y(ax, 0),
                     "class=\"zero-line\" stroke=\"#6b7680\" stroke-width=\"1.2\"");
    /* frame, ticks, labels */
    fputs("<g class=\"axes\" font-size=\"11\" fill=\"#3a444d\">\n", out);
    fputs("<rect", out);
    tsg_svg_box(out, PLOT_LEFT, PLOT_TOP, PLOT_AREA_W, PLOT_AREA_H);
    fputs(" fill=\"none\" stroke=\"#3a444d\" stroke-width=\"1\"/>\n", out);
    for (t = ax->xmin; t <= ax->xmax + 1e-9 * ax->xstep; t += ax->xstep) {
        double X = plot_X(ax, t);
        tsg_svg_line(out, X, PLOT_TOP + PLOT_AREA_H, X, PLOT_TOP + PLOT_AREA_H + 5,
                     "stroke=\"#3a444d\"");
        tsg_svg_tick_label(buf, sizeof buf, t, dx);
        tsg_svg_text(out, X, PLOT_TOP + PLOT_AREA_H + 18, "class=\"tick\" text-anchor=\"middle\"",
                     buf);
    }
    for (t = ax->ymin; t <= ax->ymax + 1e-9 * ax->ystep; t += ax->ystep) {
        double Y = plot_Y(ax, t);
        tsg_svg_line(out, PLOT_LEFT - 5, Y, PLOT_LEFT, Y, "stroke=\"#3a444d\"");
        tsg_svg_tick_label(buf, sizeof buf, t, dy);
        tsg_svg_text(out, PLOT_LEFT - 8, Y + 4, "class=\"tick\" text-anchor=\"end\"", buf);
    }
    tsg_svg_text(out, PLOT_LEFT + 0.5 * PLOT_AREA_W, PLOT_TOP + PLOT_AREA_H + 40,
                 "class=\"axis-label\" font-size=\"13\" text-anchor=\"middle\"", xlabel);
    fputs("<text class=\"axis-label\" font-size=\"13\" text-anchor=\"middle\" transform=\""
          "translate(",
          out);
    tsg_svg_px(out, 20);
    fputc(' ', out);
    tsg_svg_px(out, PLOT_TOP + 0.5 * PLOT_AREA_H);
    fputs(") rotate(-90)\" x=\"0\" y=\"0\">", out);
    tsg_svg_xml(out, ylabel);
    fputs("</text>\n</g>\n", out);
}

#define MARK_LINE 14 /* px between stacked marker labels */
#define MARK_FONT 11

/* The markers: a shaded band over [from, to] (a line if from == to) with
   its label at the top of the plot area.  A label that would overprint an
   earlier one goes one line lower, until it is clear of every one. */
static void draw_markers(FILE *out, const tsg_render_doc *doc, const axes *ax)
{
    tsg_svg_rect *placed = malloc((doc->nmarkers ? doc->nmarkers : 1) * sizeof *placed);
    size_t k, nplaced = 0;
    /* the stability bands first, so that they do not cover the events'
       lines and labels; in each pass the markers in document order (k
       counts the markers of both passes) */
    for (k = 0; k < 2 * doc->nmarkers; k++) {
        const rmarker *mk = &doc->markers[k % doc->nmarkers];
        const int stab = mk->kind == TSG_MARK_STABILITY, across = ax->load_on_y;
        const char *fill = stab ? "#f9d5d3" : "#d6e4f5", *edge = stab ? "#d62728" : "#4e79a7";
        double a, b, mid, X, Y;
        char attrs[128], anchor;
        tsg_svg_rect box;
        if (stab != (k < doc->nmarkers))
            continue;
        /* [a, b]: the band along the load factor's axis, clipped to the plot
           area (the load factor across the plot for a node plot, where it is
           the y axis: a horizontal band) */
        if (across) {
            a = plot_Y(ax, mk->to), b = plot_Y(ax, mk->from);
            mid = 0.5 * (a + b);
            a = fmax(a, PLOT_TOP), b = fmin(b, PLOT_TOP + PLOT_AREA_H);
        } else {
            a = plot_X(ax, mk->from), b = plot_X(ax, mk->to);
            mid = 0.5 * (a + b);
            a = fmax(a, PLOT_LEFT), b = fmin(b, PLOT_LEFT + PLOT_AREA_W);
        }
        fprintf(out, "<g class=\"marker\" data-kind=\"%s\"", stab ? "stability" : "event");
        tsg_svg_attr_g17(out, "data-from", mk->from);
        tsg_svg_attr_g17(out, "data-to", mk->to);
        fputs(">\n", out);
        if (b - a >= 1) {
            fputs("<rect", out);
            if (across)
                tsg_svg_box(out, PLOT_LEFT, a, PLOT_AREA_W, b - a);
            else
                tsg_svg_box(out, a, PLOT_TOP, b - a, PLOT_AREA_H);
            fprintf(out, " fill=\"%s\" opacity=\"0.7\"/>\n", fill);
        } else {
            snprintf(attrs, sizeof attrs,
                     "stroke=\"%s\" stroke-width=\"1.5\" "
                     "stroke-dasharray=\"5 3\"",
                     edge);
            if (across)
                tsg_svg_line(out, PLOT_LEFT, mid, PLOT_LEFT + PLOT_AREA_W, mid, attrs);
            else
                tsg_svg_line(out, mid, PLOT_TOP, mid, PLOT_TOP + PLOT_AREA_H, attrs);
        }
        /* the label: across, at the left edge above the band (below it at
           the top), moved right past the labels it would meet; along, at
           the top, left of a band near the right edge, right of one near the
           left edge, else centred on it, moved down past the labels it
           would meet */
        if (across) {
            anchor = 's', X = PLOT_LEFT + 4;
            Y = a - 3 < PLOT_TOP + MARK_FONT ? b + MARK_FONT + 2 : a - 3;
        } else {
            const int right = mid > PLOT_LEFT + 0.75 * PLOT_AREA_W;
            const int left = !right && mid < PLOT_LEFT + 0.25 * PLOT_AREA_W;
            anchor = right ? 'e' : left ? 's' : 'm';
            X = right ? a - 4 : left ? b + 4 : mid, Y = PLOT_TOP + 15;
        }
        box = tsg_svg_text_box(mk->label, MARK_FONT, X, Y, anchor);
        while (placed && !tsg_svg_rect_clear(placed, nplaced, &box)) {
            if (across)
                X += 12;
            else
                Y += MARK_LINE;
            box = tsg_svg_text_box(mk->label, MARK_FONT, X, Y, anchor);
        }
        if (placed)
            placed[nplaced++] = box;
        snprintf(attrs, sizeof attrs,
                 "class=\"marker-label\" font-size=\"11\" fill=\"%s\" "
                 "text-anchor=\"%s\"",
                 edge,
                 anchor == 'e'   ? "end"
                 : anchor == 's' ? "start"
                                 : "middle");
        tsg_svg_text(out, X, Y, attrs, mk->label);
        fputs("</g>\n", out);
    }
    free(placed);
}

/* Whether segment (x1, y1)-(x2, y2) meets box b (Liang-Barsky clipping). */
static int segment_meets(const tsg_svg_rect *b, double x1, double y1, double x2, double y2)
{
    double t0 = 0, t1 = 1, dx = x2 - x1, dy = y2 - y1;
    double p[4] = { -dx, dx, -dy, dy }, q[4] = { x1 - b->x0, b->x1 - x1, y1 - b->y0, b->y1 - y1 };
    int k;
    for (k = 0; k < 4; k++) {
        if (p[k] == 0) {
            if (q[k] < 0)
                return 0;
        } else {
            double t = q[k] / p[k];
            if (p[k] < 0)
                t0 = fmax(t0, t);
            else
                t1 = fmin(t1, t);
            if (t0 > t1)
                return 0;
        }
    }
    return 1;
}

/* Whether box b meets any curve of the plot (the polylines of draw_series
   through the points of each series), or a dot of them. */
static int box_meets_curves(const tsg_render_doc *doc, const axes *ax, const series *s, size_t ns,
                            const tsg_svg_rect *b)
{
    size_t i, k;
    for (i = 0; i < ns; i++)
        for (k = 0; k < doc->nsteps; k++) {
            double X = plot_X(ax, state_x(ax, doc, k)), Y = plot_Y(ax, s[i].y[k]);
            tsg_svg_rect dot = { X - 3, X + 3, Y - 3, Y + 3 };
            if (!isfinite(s[i].y[k]))
                continue;
            if (!tsg_svg_rect_clear(&dot, 1, b))
                return 1;
            if (k + 1 < doc->nsteps && isfinite(s[i].y[k + 1]) &&
                segment_meets(b, X, Y, plot_X(ax, state_x(ax, doc, k + 1)),
                              plot_Y(ax, s[i].y[k + 1])))
                return 1;
        }
    return 0;
}

/* Groups the series that coincide (within COINCIDE_REL of the axis span). */
static void group_series(series *s, size_t ns, size_t nsteps, double span)
{
    size_t i, j, k;
    for (i = 0; i < ns; i++) {
        s[i].group = i;
        for (j = 0; j < i && s[i].group == i; j++) {
            int same = 1;
            if (s[j].group != j)
                continue;
            for (k = 0; k < nsteps && same; k++) {
                double a = s[i].y[k], b = s[j].y[k];
                if (isnan(a) != isnan(b) || (!isnan(a) && fabs(a - b) > COINCIDE_REL * span))
                    same = 0;
            }
            if (same)
                s[i].group = j;
        }
    }
}

/* The colour and dash of group g (the rank of g among the groups). */
static void series_style(const series *s, size_t i, const char **colour, const char **dash)
{
    size_t rank = 0, j, g = s[i].group;
    for (j = 0; j < g; j++)
        if (s[j].group == j)
            rank++;
    *colour = palette[rank % NPALETTE];
    *dash = dashes[(rank / NPALETTE) % (sizeof dashes / sizeof dashes[0])];
}

/* One polyline per series and run of finite values, and a dot per value. */
static void draw_series(FILE *out, const tsg_render_doc *doc, const axes *ax, const series *s,
                        size_t ns, int class_points)
{
    size_t i, k;
    for (i = 0; i < ns; i++) {
        const char *colour, *dash;
        int open = 0;
        series_style(s, i, &colour, &dash);
        for (k = 0; k <= doc->nsteps; k++) {
            int have = k < doc->nsteps && isfinite(s[i].y[k]);
            if (have && !open) {
                fputs("<polyline class=\"series\" data-series=\"", out);
                tsg_svg_xml(out, s[i].label);
                fprintf(out,
                        "\" fill=\"none\" stroke=\"%s\" stroke-width=\"2\" "
                        "stroke-linejoin=\"round\"%s%s%s points=\"",
                        colour, dash[0] ? " stroke-dasharray=\"" : "", dash, dash[0] ? "\"" : "");
                open = 1;
            } else if (have) {
                fputc(' ', out);
            }
            if (have) {
                tsg_svg_px(out, plot_X(ax, state_x(ax, doc, k)));
                fputc(',', out);
                tsg_svg_px(out, plot_Y(ax, s[i].y[k]));
            } else if (open) {
                fputs("\"/>\n", out);
                open = 0;
            }
        }
        fputs("<g class=\"points\">", out);
        for (k = 0; k < doc->nsteps; k++) {
            if (!isfinite(s[i].y[k]))
                continue;
            fputs("<circle", out);
            tsg_svg_attr_px(out, "cx", plot_X(ax, state_x(ax, doc, k)));
            tsg_svg_attr_px(out, "cy", plot_Y(ax, s[i].y[k]));
            if (class_points)
                fprintf(out,
                        " r=\"4\" fill=\"%s\" stroke=\"#ffffff\" stroke-width=\"1\" "
                        "data-class=\"%s\"/>",
                        tsg_svg_stab_colours[doc->steps[k].stab],
                        tsg_doc_stab_names[doc->steps[k].stab]);
            else
                fprintf(out, " r=\"2.6\" fill=\"%s\"/>", colour);
        }
        fputs("</g>\n", out);
    }
}

/* The legend: one entry per group of coinciding series, the reference
   lines, the stability classes of the points, the markers.  Returns the
   bottom of the legend. */
static double draw_plot_legend(FILE *out, const tsg_render_doc *doc, const series *s, size_t ns,
                               size_t nrefs, int class_points)
{
    double x = PLOT_LEGEND_X, y = PLOT_TOP + 4;
    size_t i, j, k;
    char buf[LEGEND_CHARS + 64], attrs[128];
    fputs("<g class=\"legend\" font-size=\"11\" fill=\"#1d252c\">\n", out);
    for (i = 0; i < ns; i++) {
        const char *colour, *dash;
        size_t count = 0, used;
        if (s[i].group != i)
            continue;
        series_style(s, i, &colour, &dash);
        snprintf(attrs, sizeof attrs, "stroke=\"%s\" stroke-width=\"2.5\"%s%s%s", colour,
                 dash[0] ? " stroke-dasharray=\"" : "", dash, dash[0] ? "\"" : "");
        tsg_svg_line(out, x, y - 4, x + 24, y - 4, attrs);
        for (j = i; j < ns; j++)
            count += s[j].group == i;
        /* the names of the group, LEGEND_CHARS to a line, breaking after a
           comma; at most LEGEND_NAMES names */
        used = 0;
        buf[0] = '\0';
        for (j = i, k = 0; j < ns; j++) {
            size_t add;
            if (s[j].group != i)
                continue;
            if (k == LEGEND_NAMES) {
                snprintf(buf + used, sizeof buf - used, " and %zu more", count - k);
                break;
            }
            add = strlen(s[j].label) + (k ? 2 : 0);
            if (k && used + add > LEGEND_CHARS) {
                snprintf(buf + used, sizeof buf - used, ",");
                tsg_svg_text(out, x + 32, y, "", buf);
                y += LEGEND_LINE - 3;
                used = 0;
                snprintf(buf, sizeof buf, "%s", s[j].label);
                used = strlen(buf);
            } else {
                used += (size_t)snprintf(buf + used, sizeof buf - used, "%s%s", k ? ", " : "",
                                         s[j].label);
            }
            if (used >= sizeof buf)
                used = sizeof buf - 1;
            k++;
        }
        tsg_svg_text(out, x + 32, y, "", buf);
        y += LEGEND_LINE;
        if (count > 1) {
            snprintf(buf, sizeof buf, "(%zu curves coincide)", count);
            tsg_svg_text(out, x + 32, y - 3, "fill=\"#6b7680\" font-size=\"10\"", buf);
            y += LEGEND_LINE - 3;
        }
    }
    if (nrefs > 0) {
        y += 4;
        tsg_svg_line(out, x, y - 4, x + 24, y - 4,
                     "stroke=\"#6b7680\" stroke-width=\"1.2\" "
                     "stroke-dasharray=\"2 3\"");
        tsg_svg_text(out, x + 32, y, "", "free length");
        y += LEGEND_LINE;
    }
    if (class_points) {
        int present[TSG_DOC_NSTAB] = { 0 };
        y += 4;
        for (k = 0; k < doc->nsteps; k++)
            present[doc->steps[k].stab] = 1;
        for (k = 0; k < TSG_DOC_NSTAB; k++) {
            if (!present[k])
                continue;
            fputs("<circle", out);
            tsg_svg_attr_px(out, "cx", x + 12);
            tsg_svg_attr_px(out, "cy", y - 4);
            fprintf(out, " r=\"4\" fill=\"%s\"/>\n", tsg_svg_stab_colours[k]);
            tsg_svg_text(out, x + 32, y, "", tsg_doc_stab_names[k]);
            y += LEGEND_LINE;
        }
    }
    if (doc->nmarkers > 0) {
        int have[2] = { 0, 0 };
        for (k = 0; k < doc->nmarkers; k++)
            have[doc->markers[k].kind == TSG_MARK_STABILITY ? 0 : 1] = 1;
        y += 4;
        for (k = 0; k < 2; k++) {
            if (!have[k])
                continue;
            fputs("<rect", out);
            tsg_svg_attr_px(out, "x", x);
            tsg_svg_attr_px(out, "y", y - 11);
            fprintf(out, " width=\"24\" height=\"12\" fill=\"%s\" opacity=\"0.7\"/>\n",
                    k == 0 ? "#f9d5d3" : "#d6e4f5");
            tsg_svg_text(out, x + 32, y, "", k == 0 ? "stability class changes" : "event");
            y += LEGEND_LINE;
        }
    }
    fputs("</g>\n", out);
    return y;
}

/* Everything of one plot but the data, which the caller fills in. */
typedef struct {
    const char *title, *ylabel;
    series *s;
    size_t ns;
    reference *refs;
    size_t nrefs;
    int class_points, include_zero;
    const char *empty;  /* text when there is no series */
    const double *xs;   /* the x of each state (NULL: the load factor) */
    const char *xlabel; /* NULL: "load factor" */
    int load_on_y;      /* the series are the load factor (node plots) */
} plot_spec;

static tsg_status write_plot(FILE *out, const tsg_render_doc *doc, tsg_render_plot which,
                             plot_spec *p)
{
    axes ax;
    double ylo = HUGE_VAL, yhi = -HUGE_VAL, xlo = HUGE_VAL, xhi = -HUGE_VAL, height, bottom;
    size_t i, k, legend_len = 0, nplaced = 0;
    char *legend = NULL;
    FILE *legend_mem;
    tsg_svg_rect *placed;
    ax.xs = p->xs, ax.load_on_y = p->load_on_y;
    for (k = 0; k < doc->nsteps; k++) {
        xlo = fmin(xlo, state_x(&ax, doc, k));
        xhi = fmax(xhi, state_x(&ax, doc, k));
        for (i = 0; i < p->ns; i++)
            if (isfinite(p->s[i].y[k]))
                ylo = fmin(ylo, p->s[i].y[k]), yhi = fmax(yhi, p->s[i].y[k]);
    }
    for (i = 0; i < p->nrefs; i++)
        ylo = fmin(ylo, p->refs[i].value), yhi = fmax(yhi, p->refs[i].value);
    if (p->include_zero && ylo <= yhi)
        ylo = fmin(ylo, 0), yhi = fmax(yhi, 0);
    if (!(ylo <= yhi))
        ylo = 0, yhi = 1;
    for (k = 0; k < doc->nmarkers; k++) {
        if (p->load_on_y)
            ylo = fmin(ylo, doc->markers[k].from), yhi = fmax(yhi, doc->markers[k].to);
        else
            xlo = fmin(xlo, doc->markers[k].from), xhi = fmax(xhi, doc->markers[k].to);
    }
    if (!(xlo < xhi))
        xlo -= 1, xhi += 1; /* a node that does not move */
    tsg_svg_nice_range(xlo, xhi, &ax.xmin, &ax.xmax, &ax.xstep);
    tsg_svg_nice_range(ylo, yhi, &ax.ymin, &ax.ymax, &ax.ystep);
    group_series(p->s, p->ns, doc->nsteps, ax.ymax - ax.ymin);

    /* the legend, drawn first into memory: its length sets the height */
    legend_mem = open_memstream(&legend, &legend_len);
    if (!legend_mem)
        return TSG_ENOMEM;
    bottom = draw_plot_legend(legend_mem, doc, p->s, p->ns, p->nrefs, p->class_points);
    if (fclose(legend_mem) != 0 || !legend) {
        free(legend);
        return TSG_ENOMEM;
    }
    height = fmax(PLOT_HEIGHT, bottom + 16);
    tsg_svg_open(out, PLOT_WIDTH, height, "tsg-plot");
    fprintf(out, " data-plot=\"%s\">\n<title>",
            p->load_on_y ? "node" : tsg_render_plot_name(which));
    tsg_svg_xml(out, p->title);
    fputs("</title>\n", out);
    fputs("<desc>Drawn by tensegrity render (docs/render.md). X = data-left + data-width "
          "(x - data-x-min) / (data-x-max - data-x-min), Y = data-top + data-height "
          "(data-y-max - y) / (data-y-max - data-y-min).</desc>\n",
          out);
    fputs("<rect class=\"background\" x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" "
          "fill=\"#ffffff\"/>\n",
          out);
    fputs("<g class=\"title\" fill=\"#1d252c\">\n", out);
    tsg_svg_text(out, 16, 24, "font-size=\"17\" font-weight=\"bold\"", p->title);
    if (doc->source)
        tsg_svg_text_fit(out, 16, 42, "font-size=\"11\" fill=\"#6b7680\"", doc->source,
                         (size_t)((PLOT_WIDTH - 32) / 6.2));
    fputs("</g>\n", out);

    fputs("<g class=\"plot-area\"", out);
    tsg_svg_attr_g17(out, "data-left", PLOT_LEFT);
    tsg_svg_attr_g17(out, "data-top", PLOT_TOP);
    tsg_svg_attr_g17(out, "data-width", PLOT_AREA_W);
    tsg_svg_attr_g17(out, "data-height", PLOT_AREA_H);
    tsg_svg_attr_g17(out, "data-x-min", ax.xmin);
    tsg_svg_attr_g17(out, "data-x-max", ax.xmax);
    tsg_svg_attr_g17(out, "data-y-min", ax.ymin);
    tsg_svg_attr_g17(out, "data-y-max", ax.ymax);
    fputs(">\n", out);
    draw_markers(out, doc, &ax);
    draw_axes(out, &ax, p->xlabel ? p->xlabel : "load factor", p->ylabel);
    placed = malloc((p->nrefs + 1) * sizeof *placed);
    for (i = 0; i < p->nrefs; i++) {
        /* the label above or below its line, at the right end, the left end
           or the middle: the first place clear of every curve and of the
           labels placed before (else the first place) */
        static const double where[6][2] = { { 1, -4 }, { 1, 13 },   { 0, -4 },
                                            { 0, 13 }, { 0.5, -4 }, { 0.5, 13 } };
        double Y = plot_Y(&ax, p->refs[i].value), LX = 0, LY = 0;
        char anchor = 'e';
        int w;
        for (w = 0; w < 6; w++) {
            double x = where[w][0];
            tsg_svg_rect box;
            anchor = x == 1 ? 'e' : x == 0 ? 's' : 'm';
            LX = x == 1   ? PLOT_LEFT + PLOT_AREA_W - 4
                 : x == 0 ? PLOT_LEFT + 4
                          : PLOT_LEFT + 0.5 * PLOT_AREA_W;
            LY = Y + where[w][1];
            box = tsg_svg_text_box(p->refs[i].label, 10, LX, LY, anchor);
            if (box.y0 >= PLOT_TOP && box.y1 <= PLOT_TOP + PLOT_AREA_H &&
                !box_meets_curves(doc, &ax, p->s, p->ns, &box) &&
                (!placed || tsg_svg_rect_clear(placed, nplaced, &box))) {
                if (placed)
                    placed[nplaced++] = box;
                break;
            }
        }
        if (w == 6) {
            anchor = 'e', LX = PLOT_LEFT + PLOT_AREA_W - 4, LY = Y - 4;
            if (placed)
                placed[nplaced++] = tsg_svg_text_box(p->refs[i].label, 10, LX, LY, anchor);
        }
        fputs("<g class=\"free-length\"", out);
        tsg_svg_attr_g17(out, "data-value", p->refs[i].value);
        fputs(">\n", out);
        tsg_svg_line(out, PLOT_LEFT, Y, PLOT_LEFT + PLOT_AREA_W, Y,
                     "stroke=\"#6b7680\" stroke-width=\"1.2\" stroke-dasharray=\"2 3\"");
        tsg_svg_text(out, LX, LY,
                     anchor == 'e'   ? "class=\"free-length-label\" font-size=\"10\" "
                                       "fill=\"#4a5560\" text-anchor=\"end\""
                     : anchor == 's' ? "class=\"free-length-label\" font-size=\"10\" "
                                       "fill=\"#4a5560\" text-anchor=\"start\""
                                     : "class=\"free-length-label\" font-size=\"10\" "
                                       "fill=\"#4a5560\" text-anchor=\"middle\"",
                     p->refs[i].label);
        fputs("</g>\n", out);
    }
    free(placed);
    draw_series(out, doc, &ax, p->s, p->ns, p->class_points);
    if (p->ns == 0 && p->empty)
        tsg_svg_text(out, PLOT_LEFT + 0.5 * PLOT_AREA_W, PLOT_TOP + 0.5 * PLOT_AREA_H,
                     "font-size=\"14\" fill=\"#6b7680\" text-anchor=\"middle\"", p->empty);
    fputs("</g>\n", out);
    fwrite(legend, 1, legend_len, out);
    free(legend);
    fputs("</svg>\n", out);
    return tsg_write_status(out);
}

const char *tsg_render_plot_name(tsg_render_plot which)
{
    switch (which) {
    case TSG_PLOT_HEIGHTS: return "heights";
    case TSG_PLOT_TIES: return "ties";
    case TSG_PLOT_Z: return "z";
    case TSG_PLOT_EIGEN: return "eigen";
    case TSG_PLOT_TENSIONS: return "tensions";
    }
    return "unknown";
}

tsg_status tsg_render_plot_svg(FILE *out, const tsg_render_doc *doc, tsg_render_plot which)
{
    plot_spec p;
    series *s = NULL;
    reference *refs = NULL;
    double *y = NULL;
    size_t ns = 0, nrefs = 0, i, j, k, N;
    tsg_status st;
    char ylabel[96];
    if (!out || !doc || (unsigned)which >= TSG_RENDER_NPLOTS || doc->nsteps == 0)
        return TSG_EINVAL;
    N = doc->nsteps;
    memset(&p, 0, sizeof p);
    switch (which) {
    case TSG_PLOT_HEIGHTS: ns = 3; break;
    case TSG_PLOT_TIES: ns = doc->nties; break;
    case TSG_PLOT_Z: ns = doc->nodes ? doc->nnodes : doc->n; break;
    case TSG_PLOT_EIGEN: ns = 1; break;
    case TSG_PLOT_TENSIONS: ns = doc->nties; break;
    }
    s = calloc(ns ? ns : 1, sizeof *s);
    y = malloc((ns ? ns : 1) * N * sizeof *y);
    refs = calloc(doc->nties ? doc->nties : 1, sizeof *refs);
    if (!s || !y || !refs) {
        st = TSG_ENOMEM;
        goto out;
    }
    for (i = 0; i < ns; i++)
        s[i].y = y + i * N;
    switch (which) {
    case TSG_PLOT_HEIGHTS:
        p.title = "Height of the structure against the load factor";
        /* the struts' tops; a structure of nodes: its nodes */
        tsg_doc_axis_label(doc, ylabel, sizeof ylabel,
                           doc->nodes ? "height of the nodes (z)" : "height of the tops (z)", 1);
        snprintf(s[0].label, sizeof s[0].label, doc->nodes ? "highest node" : "highest top");
        snprintf(s[1].label, sizeof s[1].label,
                 doc->nodes ? "mean of the nodes" : "mean of the tops");
        snprintf(s[2].label, sizeof s[2].label, doc->nodes ? "lowest node" : "lowest top");
        for (k = 0; k < N; k++) {
            const size_t np = doc->nodes ? doc->nnodes : doc->n;
            const double *z = doc->nodes ? doc->steps[k].X : doc->steps[k].A;
            double hi = -HUGE_VAL, lo = HUGE_VAL, sum = 0;
            for (j = 0; j < np; j++) {
                hi = fmax(hi, z[3 * j + 2]), lo = fmin(lo, z[3 * j + 2]), sum += z[3 * j + 2];
            }
            s[0].y[k] = hi, s[1].y[k] = sum / (double)np, s[2].y[k] = lo;
        }
        break;
    case TSG_PLOT_TIES:
        p.title = "Tie lengths against the load factor";
        tsg_doc_axis_label(doc, ylabel, sizeof ylabel, "tie length", 1);
        p.empty = "the structure has no ties";
        for (i = 0; i < ns; i++) {
            snprintf(s[i].label, sizeof s[i].label, "%.40s", doc->ties[i].name);
            for (k = 0; k < N; k++)
                s[i].y[k] = doc->steps[k].length[i];
        }
        /* the free lengths of the last state, each value once */
        for (i = 0; i < doc->nties; i++) {
            double w0 = doc->steps[N - 1].free_length[i];
            for (j = 0; j < nrefs && fabs(refs[j].value - w0) > 1e-12 * fabs(w0); j++)
                ;
            if (j == nrefs) {
                refs[nrefs].value = w0;
                snprintf(refs[nrefs].label, sizeof refs[nrefs].label, "free length %.6g", w0);
                nrefs++;
            }
        }
        break;
    case TSG_PLOT_Z:
        if (doc->nodes) {
            p.title = "Height z of each node against the load factor";
            tsg_doc_axis_label(doc, ylabel, sizeof ylabel, "z of the node", 1);
            for (i = 0; i < ns; i++) {
                snprintf(s[i].label, sizeof s[i].label, "node %zu", i + 1);
                for (k = 0; k < N; k++)
                    s[i].y[k] = doc->steps[k].X[3 * i + 2];
            }
            break;
        }
        p.title = "Height z of each strut's top against the load factor";
        tsg_doc_axis_label(doc, ylabel, sizeof ylabel, "z of the top", 1);
        for (i = 0; i < ns; i++) {
            snprintf(s[i].label, sizeof s[i].label, "A%zu (strut %zu)", i + 1, i + 1);
            for (k = 0; k < N; k++)
                s[i].y[k] = doc->steps[k].A[3 * i + 2];
        }
        break;
    case TSG_PLOT_EIGEN:
        p.title = "Smallest eigenvalue of the Hessian of Pi";
        tsg_doc_axis_label(doc, ylabel, sizeof ylabel, "smallest eigenvalue", 3);
        p.class_points = 1;
        p.include_zero = 1;
        p.empty = "no eigenvalues were computed";
        snprintf(s[0].label, sizeof s[0].label, "smallest eigenvalue");
        for (k = 0; k < N; k++)
            s[0].y[k] = doc->steps[k].min_eig;
        for (k = 0; k < N && !isfinite(s[0].y[k]); k++)
            ;
        if (k == N)
            ns = 0;
        break;
    case TSG_PLOT_TENSIONS:
        p.title = "Tie tensions against the load factor";
        tsg_doc_axis_label(doc, ylabel, sizeof ylabel, "tie tension", 2);
        p.include_zero = 1; /* the zero line: a tie at or below it is slack */
        p.empty = "the structure has no ties";
        for (i = 0; i < ns; i++) {
            snprintf(s[i].label, sizeof s[i].label, "%.40s", doc->ties[i].name);
            for (k = 0; k < N; k++)
                s[i].y[k] = doc->steps[k].tension[i];
        }
        break;
    }
    p.ylabel = ylabel;
    p.s = s, p.ns = ns, p.refs = refs, p.nrefs = nrefs;
    st = write_plot(out, doc, which, &p);
out:
    free(s);
    free(y);
    free(refs);
    return st;
}

/* The load factor against the displacement of one point from the first
   state: the base or top of a strut (node NULL), or a node of a structure
   of nodes (*node). */
static tsg_status point_plot(FILE *out, const tsg_render_doc *doc, size_t strut, int top,
                             const size_t *node, int component)
{
    static const char *const comp[4] = { "x", "y", "z", "total" };
    plot_spec p;
    series s;
    double *y, *x;
    char title[96], xlabel[96], what[64], name[32];
    size_t k;
    tsg_status st;
    y = malloc(2 * doc->nsteps * sizeof *y);
    if (!y)
        return TSG_ENOMEM;
    x = y + doc->nsteps;
    /* the displacement from the first state, one component or its length */
    for (k = 0; k < doc->nsteps; k++) {
        const double *p0 = node ? doc->steps[0].X + 3 * *node
                                : (top ? doc->steps[0].A : doc->steps[0].E) + 3 * strut;
        const double *pk = node ? doc->steps[k].X + 3 * *node
                                : (top ? doc->steps[k].A : doc->steps[k].E) + 3 * strut;
        double d[3] = { pk[0] - p0[0], pk[1] - p0[1], pk[2] - p0[2] };
        x[k] = component < 3 ? d[component] : sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        y[k] = doc->steps[k].load_factor;
    }
    memset(&p, 0, sizeof p);
    memset(&s, 0, sizeof s);
    if (node)
        snprintf(name, sizeof name, "node %zu", *node + 1);
    else
        snprintf(name, sizeof name, "%c%zu", top ? 'A' : 'E', strut + 1);
    snprintf(s.label, sizeof s.label, "%s", name);
    s.y = y;
    snprintf(title, sizeof title, "Load factor against the displacement of %s (%s)", name,
             comp[component]);
    snprintf(what, sizeof what,
             component < 3 ? "displacement of %s along %s" : "displacement of %s (length)", name,
             comp[component]);
    tsg_doc_axis_label(doc, xlabel, sizeof xlabel, what, 1);
    p.title = title, p.ylabel = "load factor", p.xlabel = xlabel;
    p.s = &s, p.ns = 1, p.xs = x, p.load_on_y = 1, p.class_points = 1;
    st = write_plot(out, doc, TSG_PLOT_HEIGHTS, &p);
    free(y);
    return st;
}

tsg_status tsg_render_node_plot_svg(FILE *out, const tsg_render_doc *doc, size_t strut, int top,
                                    int component)
{
    if (!out || !doc || doc->nsteps == 0 || doc->nodes || strut >= doc->n || component < 0 ||
        component > 3)
        return TSG_EINVAL;
    return point_plot(out, doc, strut, top, NULL, component);
}

tsg_status tsg_render_node_displacement_svg(FILE *out, const tsg_render_doc *doc, size_t node,
                                            int component)
{
    if (!out || !doc || doc->nsteps == 0 || !doc->nodes || node >= doc->nnodes || component < 0 ||
        component > 3)
        return TSG_EINVAL;
    return point_plot(out, doc, 0, 0, &node, component);
}
