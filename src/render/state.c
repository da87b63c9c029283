/* SPDX-License-Identifier: MIT */
/* The drawings of a state (docs/render.md): the orthographic projection
   of every picture, the frame a view is fitted into, and the SVG drawing of
   a state in 3D or in plan with its floor, axes, struts, ties, bases,
   labels and legend. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json_in.h"
#include "io/out.h"
#include "render/render_impl.h"

#define PI_ 3.14159265358979323846

/* ------------------------------------------------------------- projection */

/* cos and sin of an angle in degrees, exact at multiples of 90. */
static double cos_deg(double d)
{
    double r = fmod(d, 360);
    if (r < 0)
        r += 360;
    if (r == 0)
        return 1;
    if (r == 90 || r == 270)
        return 0;
    if (r == 180)
        return -1;
    return cos(d * PI_ / 180);
}

static double sin_deg(double d)
{
    return cos_deg(d - 90);
}

void tsg_render_project(const tsg_render_view *view, const double p[3], double out[3])
{
    double ca = cos_deg(view->azimuth_deg), sa = sin_deg(view->azimuth_deg);
    double ce = cos_deg(view->elevation_deg), se = sin_deg(view->elevation_deg);
    double h = p[0] * ca + p[1] * sa;
    double v = -p[0] * se * sa + p[1] * se * ca + p[2] * ce;
    double d = p[0] * ce * sa - p[1] * ce * ca + p[2] * se;
    out[0] = h, out[1] = v, out[2] = d;
}

void tsg_render_view_default(tsg_render_view *view)
{
    memset(view, 0, sizeof *view);
    view->azimuth_deg = -37.5;
    view->elevation_deg = 30;
    view->width = 800;
    view->height = 600;
}

void tsg_render_view_plan(tsg_render_view *view)
{
    tsg_render_view_default(view);
    view->azimuth_deg = 0;
    view->elevation_deg = 90;
    view->plan = 1;
}

/* Where a view draws: X = ox + scale h, Y = oy - scale v. */
typedef struct {
    tsg_render_view view;
    tsg_doc_floor_rect floor;
    double scale, ox, oy;
    double left, top, right, bottom; /* the drawing area */
} frame;

/* Layout of a state drawing (px). */
#define STATE_TITLE 64   /* band for the title lines */
#define STATE_LEGEND 190 /* band on the right for the legend */
#define STATE_MARGIN 20
#define PLAN_AXIS 44 /* room for the plan view's tick labels */

static void to_screen(const frame *fr, const double p[3], double *X, double *Y, double *depth)
{
    double q[3];
    tsg_render_project(&fr->view, p, q);
    *X = fr->ox + fr->scale * q[0];
    *Y = fr->oy - fr->scale * q[1];
    if (depth)
        *depth = q[2];
}

/* ------------------------------------------------- the arrows' geometry */

#define ARROW_SHARE 0.22 /* the largest force drawn as this share of the floor */

/* World length per unit of force (moment: per unit of moment) of the
   arrows: the largest of the document is ARROW_SHARE of the floor long;
   0 if there is none. */
double tsg_arrow_scale(const tsg_doc_floor_rect *floor, double big)
{
    return big > 0 ? ARROW_SHARE * fmax(floor->x1 - floor->x0, floor->y1 - floor->y0) / big : 0;
}

/* The load arrow of strut j (kind 0) or its reaction arrow (kind 1): the
   tail and the head (the point the force acts on: for the loads, the point
   of the strut where the sum of their moment arms puts their sum, L = G . F
   / |F|^2 from the base along E-A, the point of a single force; for the
   reaction, the base).  Returns 0 if there is no such force. */
int tsg_force_arrow(const rstep *st, size_t j, int kind, double ws, double tail[3], double head[3])
{
    const double *E = st->E + 3 * j, *A = st->A + 3 * j;
    const double *F = kind ? (st->R ? st->R + 3 * j : NULL) : (st->F ? st->F + 3 * j : NULL);
    double f2, d[3], len, L;
    int k;
    if (!F || !isfinite(F[0]) || !isfinite(F[1]) || !isfinite(F[2]))
        return 0;
    f2 = F[0] * F[0] + F[1] * F[1] + F[2] * F[2];
    if (!(f2 > 0) || !(ws > 0))
        return 0;
    for (k = 0; k < 3; k++)
        d[k] = A[k] - E[k];
    len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    L = 0;
    if (!kind) {
        const double *G = st->G ? st->G + 3 * j : NULL;
        L = G && isfinite(G[0]) ? (G[0] * F[0] + G[1] * F[1] + G[2] * F[2]) / f2 : len;
    }
    for (k = 0; k < 3; k++) {
        head[k] = E[k] + (len > 0 ? L * d[k] / len : 0);
        tail[k] = head[k] - ws * F[k];
    }
    return 1;
}

/* The generalized moments of strut j's loads as one moment vector at its
   base, M = M_eps x + M_beta b, along the joint's axes: the base x axis and
   the rotated axis b = (0, cos eps, sin eps), which is perpendicular to x
   and to the strut, b = (0, u_z, -u_y) / |(0, u_z, -u_y)| for the strut's
   direction u (MODEL.md, "Loads").  Returns 0 if there is none. */
int tsg_moment_vector(const rstep *st, size_t j, double M[3])
{
    const double *E = st->E + 3 * j, *A = st->A + 3 * j;
    double me = st->Meps ? st->Meps[j] : NAN, mb = st->Mbeta ? st->Mbeta[j] : NAN;
    double uy = A[1] - E[1], uz = A[2] - E[2], nb = hypot(uy, uz);
    if (!isfinite(me))
        me = 0;
    if (!isfinite(mb))
        mb = 0;
    if (me == 0 && mb == 0)
        return 0;
    M[0] = me;
    M[1] = nb > 0 ? mb * uz / nb : 0;
    M[2] = nb > 0 ? -mb * uy / nb : 0;
    return 1;
}

double tsg_max_moment(const tsg_render_doc *doc)
{
    double m = 0, M[3];
    size_t s, j;
    for (s = 0; s < doc->nsteps; s++)
        for (j = 0; j < doc->n; j++)
            if (tsg_moment_vector(&doc->steps[s], j, M))
                m = fmax(m, sqrt(M[0] * M[0] + M[1] * M[1] + M[2] * M[2]));
    return m;
}

int tsg_node_arrow(const rstep *st, size_t node, int kind, double ws, double tail[3],
                   double head[3])
{
    const double *F = kind ? st->NR : st->NF, *x = st->X + 3 * node;
    double f2;
    int k;
    if (!F || !st->X)
        return 0;
    F += 3 * node;
    if (!isfinite(F[0]) || !isfinite(F[1]) || !isfinite(F[2]))
        return 0;
    f2 = F[0] * F[0] + F[1] * F[1] + F[2] * F[2];
    if (!(f2 > 0) || !(ws > 0))
        return 0;
    for (k = 0; k < 3; k++) {
        head[k] = x[k];
        tail[k] = x[k] - ws * F[k];
    }
    return 1;
}

/* Every point a picture of state st may draw: its bases, tops (its nodes)
   and the ends of its arrows, passed to fn. */
static void arrow_points(const tsg_render_doc *doc, const rstep *st,
                         const tsg_doc_floor_rect *floor, void (*fn)(void *, const double *),
                         void *arg)
{
    double wf = tsg_arrow_scale(floor, tsg_doc_max_force(doc)),
           wm = tsg_arrow_scale(floor, tsg_max_moment(doc));
    double t[3], h[3], M[3];
    size_t j;
    int kind;
    size_t k;
    for (j = 0; doc->nodes && j < doc->nnodes; j++) {
        fn(arg, st->X + 3 * j);
        for (kind = 0; kind < 2; kind++)
            if (tsg_node_arrow(st, j, kind, wf, t, h))
                fn(arg, t);
    }
    for (j = 0; j < doc->n; j++) {
        for (kind = 0; kind < 2; kind++)
            if (tsg_force_arrow(st, j, kind, wf, t, h))
                fn(arg, t);
        if (tsg_moment_vector(st, j, M)) {
            for (k = 0; k < 3; k++)
                h[k] = st->E[3 * j + k] + wm * M[k];
            fn(arg, h);
        }
    }
}

typedef struct {
    const tsg_render_view *view;
    double hmin, hmax, vmin, vmax;
} extent;

static void extend(void *arg, const double *x)
{
    extent *e = arg;
    double q[3];
    tsg_render_project(e->view, x, q);
    e->hmin = fmin(e->hmin, q[0]), e->hmax = fmax(e->hmax, q[0]);
    e->vmin = fmin(e->vmin, q[1]), e->vmax = fmax(e->vmax, q[1]);
}

/* Fits every base and top of every state, the ends of their arrows and the
   floor into the drawing area. */
static void fit_frame(const tsg_render_doc *doc, const tsg_render_view *view, frame *fr)
{
    extent e = { view, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL };
    double p[3], aw, ah, hs, vs;
    size_t s, j;
    int k;
    fr->view = *view;
    tsg_doc_floor(doc, &fr->floor);
    fr->left = STATE_MARGIN + (view->plan ? PLAN_AXIS : 0);
    fr->right = view->width - STATE_LEGEND;
    fr->top = STATE_TITLE + STATE_MARGIN / 2;
    fr->bottom = view->height - STATE_MARGIN - (view->plan ? PLAN_AXIS - 10 : 0);
    for (s = 0; s < doc->nsteps; s++) {
        for (j = 0; j < doc->n; j++) {
            extend(&e, &doc->steps[s].E[3 * j]);
            extend(&e, &doc->steps[s].A[3 * j]);
        }
        arrow_points(doc, &doc->steps[s], &fr->floor, extend, &e);
    }
    for (k = 0; k < 4; k++) {
        p[0] = k & 1 ? fr->floor.x1 : fr->floor.x0;
        p[1] = k & 2 ? fr->floor.y1 : fr->floor.y0;
        p[2] = 0;
        extend(&e, p);
    }
    aw = fr->right - fr->left;
    ah = fr->bottom - fr->top;
    hs = e.hmax - e.hmin > 0 ? e.hmax - e.hmin : 1;
    vs = e.vmax - e.vmin > 0 ? e.vmax - e.vmin : 1;
    fr->scale = fmin(aw / hs, ah / vs);
    fr->ox = fr->left + 0.5 * aw - fr->scale * 0.5 * (e.hmin + e.hmax);
    fr->oy = fr->top + 0.5 * ah + fr->scale * 0.5 * (e.vmin + e.vmax);
}

/* ---------------------------------------------------------- state drawing */

/* A line of the floor's grid from a to b, at `at` along its axis: darker
   on the axis itself. */
static void floor_line(FILE *out, const frame *fr, const double a[3], const double b[3], double at)
{
    double X1, Y1, X2, Y2;
    to_screen(fr, a, &X1, &Y1, NULL);
    to_screen(fr, b, &X2, &Y2, NULL);
    tsg_svg_line(out, X1, Y1, X2, Y2,
                 fabs(at) < 1e-9 * fr->floor.grid ? "stroke=\"#a9b1b9\" stroke-width=\"1\""
                                                  : "stroke=\"#dde1e5\" stroke-width=\"0.8\"");
}

static void draw_floor(FILE *out, const frame *fr)
{
    const tsg_doc_floor_rect *f = &fr->floor;
    double p[3] = { 0, 0, 0 }, X, Y;
    size_t k;
    int i, nx = (int)lround((f->x1 - f->x0) / f->grid), ny = (int)lround((f->y1 - f->y0) / f->grid);
    fputs("<g class=\"floor\">\n<polygon points=\"", out);
    for (k = 0; k < 4; k++) {
        p[0] = (k == 1 || k == 2) ? f->x1 : f->x0;
        p[1] = k >= 2 ? f->y1 : f->y0;
        to_screen(fr, p, &X, &Y, NULL);
        if (k)
            fputc(' ', out);
        tsg_svg_px(out, X);
        fputc(',', out);
        tsg_svg_px(out, Y);
    }
    fputs("\" fill=\"#f1f3f5\" stroke=\"#b9c0c7\" stroke-width=\"1\"/>\n", out);
    for (i = 0; i <= nx; i++) {
        double a[3] = { f->x0 + i * f->grid, f->y0, 0 }, b[3] = { a[0], f->y1, 0 };
        floor_line(out, fr, a, b, a[0]);
    }
    for (i = 0; i <= ny; i++) {
        double a[3] = { f->x0, f->y0 + i * f->grid, 0 }, b[3] = { f->x1, a[1], 0 };
        floor_line(out, fr, a, b, a[1]);
    }
    fputs("</g>\n", out);
}

/* The plan view's axes: tick labels along the floor's lower and left edges. */
static void draw_plan_axes(FILE *out, const frame *fr)
{
    const tsg_doc_floor_rect *f = &fr->floor;
    int i, d = tsg_svg_step_decimals(f->grid);
    int nx = (int)lround((f->x1 - f->x0) / f->grid), ny = (int)lround((f->y1 - f->y0) / f->grid);
    double p[3] = { 0, 0, 0 }, X, Y, X0, Y0, X1, Y1;
    char buf[64];
    fputs("<g class=\"axes\" font-size=\"11\" fill=\"#4a5560\">\n", out);
    p[0] = f->x0, p[1] = f->y0;
    to_screen(fr, p, &X0, &Y0, NULL);
    p[0] = f->x1, p[1] = f->y1;
    to_screen(fr, p, &X1, &Y1, NULL);
    for (i = 0; i <= nx; i++) {
        p[0] = f->x0 + i * f->grid, p[1] = f->y0;
        to_screen(fr, p, &X, &Y, NULL);
        tsg_svg_line(out, X, Y0, X, Y0 + 5, "stroke=\"#4a5560\"");
        tsg_svg_tick_label(buf, sizeof buf, p[0], d);
        tsg_svg_text(out, X, Y0 + 17, "text-anchor=\"middle\"", buf);
    }
    for (i = 0; i <= ny; i++) {
        p[0] = f->x0, p[1] = f->y0 + i * f->grid;
        to_screen(fr, p, &X, &Y, NULL);
        tsg_svg_line(out, X0 - 5, Y, X0, Y, "stroke=\"#4a5560\"");
        tsg_svg_tick_label(buf, sizeof buf, p[1], d);
        tsg_svg_text(out, X0 - 8, Y + 4, "text-anchor=\"end\"", buf);
    }
    tsg_svg_text(out, 0.5 * (X0 + X1), Y0 + 34,
                 "text-anchor=\"middle\" font-size=\"13\" "
                 "font-style=\"italic\"",
                 "x");
    tsg_svg_text(out, X0 - 8 - 7 * (d + 3), 0.5 * (Y0 + Y1),
                 "text-anchor=\"middle\" "
                 "font-size=\"13\" font-style=\"italic\"",
                 "y");
    fputs("</g>\n", out);
}

/* The 3D view's axis triad in the lower left corner. */
static void draw_triad(FILE *out, const frame *fr)
{
    static const char *const names[3] = { "x", "y", "z" };
    double cx = fr->left + 34, cy = fr->bottom - 34, len = 30, q[3];
    int k;
    fputs("<g class=\"triad\" font-size=\"12\" font-style=\"italic\" fill=\"#4a5560\">\n", out);
    for (k = 0; k < 3; k++) {
        double e[3] = { 0, 0, 0 }, X, Y, n;
        e[k] = 1;
        tsg_render_project(&fr->view, e, q);
        n = hypot(q[0], q[1]);
        X = cx + len * q[0];
        Y = cy - len * q[1];
        tsg_svg_line(out, cx, cy, X, Y, "stroke=\"#4a5560\" stroke-width=\"1.5\"");
        if (n > 0.15)
            tsg_svg_text(out, cx + (len + 9) * q[0] / n * fmax(n, 0.5) - 3,
                         cy - (len + 9) * q[1] / n * fmax(n, 0.5) + 4, "", names[k]);
    }
    fputs("</g>\n", out);
}

/* A strut, a tie or a top, in drawing order. */
typedef struct {
    int kind; /* 0 strut, 1 tie */
    size_t index;
    double depth;
} item;

static int item_cmp(const void *a, const void *b)
{
    const item *x = a, *y = b;
    if (x->depth != y->depth)
        return x->depth < y->depth ? -1 : 1;
    if (x->kind != y->kind) /* at equal depth, struts over ties */
        return x->kind > y->kind ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

/* "(x, y, z)" of a point for a tooltip. */
static void point_text(FILE *out, const double *p)
{
    fputc('(', out);
    tsg_svg_num(out, p[0], 6), fputs(", ", out), tsg_svg_num(out, p[1], 6), fputs(", ", out);
    tsg_svg_num(out, p[2], 6);
    fputc(')', out);
}

/* A strut from its base E to its top A, the top as a joint; a strut of a
   structure of nodes from its first node to its second (the nodes are drawn
   by draw_nodes), its nodes and axial force in the tooltip. */
static void draw_strut(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st,
                       size_t j, int faint)
{
    const double *e = &st->E[3 * j], *a = &st->A[3 * j];
    double X1, Y1, X2, Y2;
    to_screen(fr, e, &X1, &Y1, NULL);
    to_screen(fr, a, &X2, &Y2, NULL);
    fprintf(out, "<line class=\"%s\" data-strut=\"%zu\"", faint ? "overlay-strut" : "strut", j + 1);
    if (doc->nodes)
        fprintf(out, " data-nodes=\"%zu %zu\"", doc->strut_nodes[2 * j] + 1,
                doc->strut_nodes[2 * j + 1] + 1);
    tsg_svg_attr_px(out, "x1", X1);
    tsg_svg_attr_px(out, "y1", Y1);
    tsg_svg_attr_px(out, "x2", X2);
    tsg_svg_attr_px(out, "y2", Y2);
    if (faint) {
        fputs(" stroke=\"" OVERLAY_COLOUR "\" stroke-width=\"5\" stroke-linecap=\"round\"/>\n",
              out);
        return;
    }
    fputs(" stroke=\"" STRUT_COLOUR "\" stroke-width=\"7\" stroke-linecap=\"round\">", out);
    if (doc->nodes) {
        fprintf(out, "<title>strut %zu: node %zu ", j + 1, doc->strut_nodes[2 * j] + 1);
        point_text(out, e);
        fprintf(out, " to node %zu ", doc->strut_nodes[2 * j + 1] + 1);
        point_text(out, a);
        if (st->axial && isfinite(st->axial[j])) {
            fputs(", axial force ", out);
            tsg_svg_num(out, st->axial[j], 6);
            if (doc->unit_force) {
                fputc(' ', out);
                tsg_svg_xml(out, doc->unit_force);
            }
            fputs(" (compression positive)", out);
        }
        fputs("</title></line>\n", out);
        return;
    }
    fprintf(out, "<title>strut %zu: base E%zu (", j + 1, j + 1);
    tsg_svg_num(out, e[0], 6), fputs(", ", out), tsg_svg_num(out, e[1], 6), fputs(", ", out);
    tsg_svg_num(out, e[2], 6);
    fprintf(out, ") to top A%zu (", j + 1);
    tsg_svg_num(out, a[0], 6), fputs(", ", out), tsg_svg_num(out, a[1], 6), fputs(", ", out);
    tsg_svg_num(out, a[2], 6);
    fputs(")</title></line>\n", out);
    /* the top as a joint */
    fprintf(out, "<circle class=\"top\" data-strut=\"%zu\"", j + 1);
    tsg_svg_attr_px(out, "cx", X2);
    tsg_svg_attr_px(out, "cy", Y2);
    fputs(" r=\"4.5\" fill=\"#ffffff\" stroke=\"" STRUT_COLOUR "\" stroke-width=\"2\"/>\n", out);
}

static void draw_tie(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st,
                     size_t i, double tmax, int faint)
{
    const rtie *t = &doc->ties[i];
    const double *p, *r;
    double X1, Y1, X2, Y2, tension = st->tension[i];
    char colour[8];
    int slack = !(tension > 0);
    char ends[64];
    tsg_doc_tie_ends(doc, st, i, &p, &r);
    to_screen(fr, p, &X1, &Y1, NULL);
    to_screen(fr, r, &X2, &Y2, NULL);
    if (faint)
        fputs("<line class=\"overlay-tie\"", out);
    else
        fprintf(out, "<line class=\"tie%s\"", slack ? " slack" : "");
    fputs(" data-tie=\"", out);
    tsg_svg_xml(out, t->name);
    if (doc->nodes) {
        fprintf(out, "\" data-nodes=\"%zu %zu\"", t->node[0] + 1, t->node[1] + 1);
        snprintf(ends, sizeof ends, "nodes %zu-%zu", t->node[0] + 1, t->node[1] + 1);
    } else {
        fprintf(out, "\" data-ends=\"%c%zu %c%zu\"", t->top[0] ? 'A' : 'E', t->strut[0] + 1,
                t->top[1] ? 'A' : 'E', t->strut[1] + 1);
        snprintf(ends, sizeof ends, "%c%zu-%c%zu", t->top[0] ? 'A' : 'E', t->strut[0] + 1,
                 t->top[1] ? 'A' : 'E', t->strut[1] + 1);
    }
    fprintf(out, " data-tension=\"%.6g\"", tension + 0.0);
    tsg_svg_attr_px(out, "x1", X1);
    tsg_svg_attr_px(out, "y1", Y1);
    tsg_svg_attr_px(out, "x2", X2);
    tsg_svg_attr_px(out, "y2", Y2);
    if (faint) {
        fputs(" stroke=\"" OVERLAY_COLOUR "\" stroke-width=\"1.2\"", out);
        fputs(slack ? " stroke-dasharray=\"" SLACK_DASH "\"/>\n" : "/>\n", out);
        return;
    }
    if (slack)
        fputs(" stroke=\"" SLACK_COLOUR "\" stroke-width=\"2\" stroke-dasharray=\"" SLACK_DASH
              "\">",
              out);
    else {
        tsg_svg_tension_colour(tension, tmax, colour);
        fprintf(out, " stroke=\"%s\" stroke-width=\"2.5\">", colour);
    }
    fputs("<title>", out);
    tsg_svg_xml(out, t->name);
    fprintf(out, " (%s): tension ", ends);
    tsg_svg_num(out, tension, 6);
    fputs(slack ? " (slack)" : "", out);
    fputs(", length ", out);
    tsg_svg_num(out, st->length[i], 6);
    fputs(", free length ", out);
    tsg_svg_num(out, st->free_length[i], 6);
    fputs("</title></line>\n", out);
}

static void draw_bases(FILE *out, const frame *fr, const rstep *st, size_t n)
{
    size_t j;
    double X, Y;
    fputs("<g class=\"bases\">\n", out);
    for (j = 0; j < n; j++) {
        to_screen(fr, &st->E[3 * j], &X, &Y, NULL);
        fprintf(out, "<path class=\"base\" data-strut=\"%zu\" d=\"M", j + 1);
        if (fr->view.plan) {
            tsg_svg_px(out, X - 5), fputc(' ', out), tsg_svg_px(out, Y - 5);
            fputs(" h10 v10 h-10 z\"", out);
        } else {
            tsg_svg_px(out, X), fputc(' ', out), tsg_svg_px(out, Y);
            fputs(" l-7 11 h14 z\"", out);
        }
        fputs(" fill=\"#c7ced5\" stroke=\"" STRUT_COLOUR "\" stroke-width=\"1.2\"/>\n", out);
    }
    fputs("</g>\n", out);
}

/* The support symbol of a node held in `fix` (RFIX_*) at screen point
   (X, Y), below the node: a hatched triangle for a node held in x, y and z
   (a pin), a triangle on two rollers for one held in z alone (sliding in
   its horizontal plane, the thesis' base), a square with the letters of
   the components held for any other set. */
static void support_symbol(FILE *out, double X, double Y, unsigned fix)
{
#define SUPPORT_LINE "stroke=\"" STRUT_COLOUR "\" stroke-width=\"1.2\""
    const char *fill = "fill=\"#c7ced5\" " SUPPORT_LINE;
    if (fix == (RFIX_X | RFIX_Y | RFIX_Z) || fix == RFIX_Z) {
        fputs("<path d=\"M", out);
        tsg_svg_px(out, X), fputc(' ', out), tsg_svg_px(out, Y);
        fprintf(out, " l-8 13 h16 z\" %s/>\n", fill);
        if (fix == RFIX_Z) {
            int k;
            for (k = -1; k <= 1; k += 2) {
                fputs("<circle", out);
                tsg_svg_attr_px(out, "cx", X + 4.5 * k);
                tsg_svg_attr_px(out, "cy", Y + 16);
                fprintf(out, " r=\"2.6\" %s/>\n", fill);
            }
            tsg_svg_line(out, X - 11, Y + 19.5, X + 11, Y + 19.5, SUPPORT_LINE);
        } else {
            int k;
            tsg_svg_line(out, X - 11, Y + 13, X + 11, Y + 13,
                         "stroke=\"" STRUT_COLOUR "\" stroke-width=\"1.5\"");
            for (k = 0; k < 4; k++)
                tsg_svg_line(out, X - 9 + 6 * k, Y + 13, X - 13 + 6 * k, Y + 18,
                             "stroke=\"" STRUT_COLOUR "\" stroke-width=\"1\"");
        }
        return;
    }
    {
        char letters[8];
        size_t k = 0;
        if (fix & RFIX_X)
            letters[k++] = 'x';
        if (fix & RFIX_Y)
            letters[k++] = 'y';
        if (fix & RFIX_Z)
            letters[k++] = 'z';
        if (!k)
            letters[k++] = '?'; /* a reaction without its components */
        letters[k] = '\0';
        fputs("<rect", out);
        tsg_svg_box(out, X - 6, Y - 6, 12, 12);
        fputs(" fill=\"none\" " SUPPORT_LINE "/>\n", out);
        tsg_svg_text(out, X + 8, Y + 14, "font-size=\"10\" fill=\"" STRUT_COLOUR "\"", letters);
    }
}

/* The supports of a structure of nodes: one <g class="support"> per
   supported node, with the components it holds. */
static void draw_supports(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st)
{
    size_t i;
    double X, Y;
    fputs("<g class=\"supports\">\n", out);
    for (i = 0; i < doc->nnodes; i++) {
        const unsigned f = doc->fix[i];
        if (!f)
            continue;
        to_screen(fr, st->X + 3 * i, &X, &Y, NULL);
        fprintf(out, "<g class=\"support\" data-node=\"%zu\" data-fix=\"%s%s%s%s\">", i + 1,
                f & RFIX_X ? "x" : "", f & RFIX_Y ? "y" : "", f & RFIX_Z ? "z" : "",
                f & (RFIX_X | RFIX_Y | RFIX_Z) ? "" : "?");
        fprintf(out, "<title>node %zu: support holding %s%s%s%s</title>\n", i + 1,
                f & RFIX_X ? "x" : "", f & RFIX_Y ? "y" : "", f & RFIX_Z ? "z" : "",
                f & (RFIX_X | RFIX_Y | RFIX_Z) ? "" : "(components not given)");
        support_symbol(out, X, Y, f);
        fputs("</g>\n", out);
    }
    fputs("</g>\n", out);
}

/* The nodes of a structure of nodes as small circles, over the members. */
static void draw_nodes(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st)
{
    size_t i;
    double X, Y;
    fputs("<g class=\"nodes\">\n", out);
    for (i = 0; i < doc->nnodes; i++) {
        to_screen(fr, st->X + 3 * i, &X, &Y, NULL);
        fprintf(out, "<circle class=\"node\" data-node=\"%zu\"", i + 1);
        tsg_svg_attr_px(out, "cx", X);
        tsg_svg_attr_px(out, "cy", Y);
        fprintf(out,
                " r=\"3.5\" fill=\"#ffffff\" stroke=\"" STRUT_COLOUR
                "\" stroke-width=\"1.8\"><title>node %zu ",
                i + 1);
        point_text(out, st->X + 3 * i);
        fputs("</title></circle>\n", out);
    }
    fputs("</g>\n", out);
}

/* ------------------------------------------------------ loads, reactions */

#define ARROW_HEAD 9 /* px */

/* An arrow from world point tail to world point head, drawn as a line and
   a head in screen space; a force seen end-on (shorter than a head) as a
   circle with a dot. */
static void draw_arrow(FILE *out, const frame *fr, const double tail[3], const double head[3],
                       const char *colour)
{
    double X1, Y1, X2, Y2, dx, dy, len;
    char attrs[96];
    to_screen(fr, tail, &X1, &Y1, NULL);
    to_screen(fr, head, &X2, &Y2, NULL);
    dx = X2 - X1, dy = Y2 - Y1, len = hypot(dx, dy);
    if (len < ARROW_HEAD) {
        fputs("<circle", out);
        tsg_svg_attr_px(out, "cx", X2);
        tsg_svg_attr_px(out, "cy", Y2);
        fprintf(out, " r=\"6\" fill=\"none\" stroke=\"%s\" stroke-width=\"2\"/>\n", colour);
        fputs("<circle", out);
        tsg_svg_attr_px(out, "cx", X2);
        tsg_svg_attr_px(out, "cy", Y2);
        fprintf(out, " r=\"1.8\" fill=\"%s\"/>\n", colour);
        return;
    }
    dx /= len, dy /= len;
    snprintf(attrs, sizeof attrs, "stroke=\"%s\" stroke-width=\"2.2\"", colour);
    tsg_svg_line(out, X1, Y1, X2 - dx * ARROW_HEAD, Y2 - dy * ARROW_HEAD, attrs);
    fputs("<path d=\"M", out);
    tsg_svg_px(out, X2), fputc(' ', out), tsg_svg_px(out, Y2);
    fputs(" L", out);
    tsg_svg_px(out, X2 - dx * ARROW_HEAD - dy * 4.5), fputc(' ', out);
    tsg_svg_px(out, Y2 - dy * ARROW_HEAD + dx * 4.5);
    fputs(" L", out);
    tsg_svg_px(out, X2 - dx * ARROW_HEAD + dy * 4.5), fputc(' ', out);
    tsg_svg_px(out, Y2 - dy * ARROW_HEAD - dx * 4.5);
    fprintf(out, " Z\" fill=\"%s\"/>\n", colour);
}

/* "(x, y, z) UNIT" of a force for a tooltip. */
static void force_text(FILE *out, const double *F, const char *unit)
{
    fputc('(', out);
    tsg_svg_num(out, F[0], 6), fputs(", ", out), tsg_svg_num(out, F[1], 6), fputs(", ", out);
    tsg_svg_num(out, F[2], 6);
    fputc(')', out);
    if (unit) {
        fputc(' ', out);
        tsg_svg_xml(out, unit);
    }
}

/* The loads on each strut (force_arrow) and the base reactions, as arrows
   pointing at the point they act on, on one scale for the document. */
static void draw_forces(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st)
{
    double ws = tsg_arrow_scale(&fr->floor, tsg_doc_max_force(doc)), T[3], P[3];
    size_t j;
    int kind;
    for (kind = 0; kind < 2 && doc->nodes; kind++)
        for (j = 0; j < doc->nnodes; j++) {
            /* a structure of nodes: the load at each node, the reaction at
               each supported node */
            const double *F = (kind ? st->NR : st->NF) + 3 * j;
            if (!tsg_node_arrow(st, j, kind, ws, T, P))
                continue;
            fprintf(out, "<g class=\"%s\" data-node=\"%zu\"",
                    kind ? "reaction-arrow" : "load-arrow", j + 1);
            tsg_svg_attr_g17(out, "data-fx", F[0]);
            tsg_svg_attr_g17(out, "data-fy", F[1]);
            tsg_svg_attr_g17(out, "data-fz", F[2]);
            fprintf(out, "><title>%s node %zu: ", kind ? "reaction at" : "load on", j + 1);
            force_text(out, F, doc->unit_force);
            fputs("</title>\n", out);
            draw_arrow(out, fr, T, P, kind ? REACTION_COLOUR : LOAD_COLOUR);
            fputs("</g>\n", out);
        }
    for (kind = 0; kind < 2 && !doc->nodes; kind++)
        for (j = 0; j < doc->n; j++) {
            const double *F;
            if (!tsg_force_arrow(st, j, kind, ws, T, P))
                continue;
            F = kind ? st->R + 3 * j : st->F + 3 * j;
            fprintf(out, "<g class=\"%s\" data-strut=\"%zu\"",
                    kind ? "reaction-arrow" : "load-arrow", j + 1);
            tsg_svg_attr_g17(out, "data-fx", F[0]);
            tsg_svg_attr_g17(out, "data-fy", F[1]);
            tsg_svg_attr_g17(out, "data-fz", F[2]);
            if (kind && st->axial)
                tsg_svg_attr_g17(out, "data-axial", st->axial[j]);
            if (kind)
                fprintf(out, "><title>reaction at E%zu: ", j + 1);
            else
                fprintf(out, "><title>load on strut %zu: ", j + 1);
            force_text(out, F, doc->unit_force);
            if (kind && st->axial && isfinite(st->axial[j])) {
                fputs("; axial force ", out);
                tsg_svg_num(out, st->axial[j], 6);
                if (doc->unit_force) {
                    fputc(' ', out);
                    tsg_svg_xml(out, doc->unit_force);
                }
                fputs(" (compression positive)", out);
            }
            fputs("</title>\n", out);
            draw_arrow(out, fr, T, P, kind ? REACTION_COLOUR : LOAD_COLOUR);
            fputs("</g>\n", out);
        }
}

/* The moments of the loads as double-headed arrows (the right-hand rule's
   vector) from each base, the largest of the document ARROW_SHARE of the
   floor long. */
static void draw_moments(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st)
{
    double ws = tsg_arrow_scale(&fr->floor, tsg_max_moment(doc)), M[3], H[3], H2[3];
    size_t j;
    int k;
    if (!(ws > 0))
        return;
    for (j = 0; j < doc->n; j++) {
        const double *E = st->E + 3 * j;
        if (!tsg_moment_vector(st, j, M))
            continue;
        for (k = 0; k < 3; k++) {
            H[k] = E[k] + ws * M[k];
            H2[k] = E[k] + (ws * M[k]) * 0.82;
        }
        fprintf(out, "<g class=\"moment-arrow\" data-strut=\"%zu\"", j + 1);
        tsg_svg_attr_g17(out, "data-moment-eps", st->Meps ? st->Meps[j] : NAN);
        tsg_svg_attr_g17(out, "data-moment-beta", st->Mbeta ? st->Mbeta[j] : NAN);
        fprintf(out, "><title>moment of the loads on strut %zu: M_eps ", j + 1);
        tsg_svg_num(out, st->Meps ? st->Meps[j] : 0, 6);
        fputs(", M_beta ", out);
        tsg_svg_num(out, st->Mbeta ? st->Mbeta[j] : 0, 6);
        if (doc->unit_force && doc->unit_length) {
            fputc(' ', out);
            tsg_svg_xml(out, doc->unit_force);
            fputc(' ', out);
            tsg_svg_xml(out, doc->unit_length);
        }
        fputs("</title>\n", out);
        draw_arrow(out, fr, E, H, MOMENT_COLOUR);
        draw_arrow(out, fr, E, H2, MOMENT_COLOUR);
        fputs("</g>\n", out);
    }
}

#define FORCE_FONT 10
#define NODE_FONT 12 /* the node numbers of --labels */

/* Where the number of each node of a structure of nodes goes with
   --labels: the first of the four corners beside the node (upper right,
   upper left, lower right, lower left) clear of the numbers placed before
   it, else the upper right.  boxes (nnodes) receives each number's box,
   XY (2 nnodes) its position (text-anchor start). */
static void place_node_labels(const frame *fr, const tsg_render_doc *doc, const rstep *st,
                              tsg_svg_rect *boxes, double *XY)
{
    size_t i;
    int c;
    char buf[32];
    for (i = 0; i < doc->nnodes; i++) {
        double X, Y, w;
        to_screen(fr, st->X + 3 * i, &X, &Y, NULL);
        snprintf(buf, sizeof buf, "%zu", i + 1);
        w = tsg_svg_text_width(buf, NODE_FONT);
        for (c = 0; c < 4; c++) {
            XY[2 * i] = c % 2 ? X - 7 - w : X + 7;
            XY[2 * i + 1] = c < 2 ? Y - 7 : Y + 7 + NODE_FONT;
            boxes[i] = tsg_svg_text_box(buf, NODE_FONT, XY[2 * i], XY[2 * i + 1], 's');
            if (tsg_svg_rect_clear(boxes, i, &boxes[i]))
                break;
        }
        if (c == 4) {
            XY[2 * i] = X + 7, XY[2 * i + 1] = Y - 7;
            boxes[i] = tsg_svg_text_box(buf, NODE_FONT, XY[2 * i], XY[2 * i + 1], 's');
        }
    }
}

/* The member forces on request: each tie's tension and each strut's axial
   force (when the document gives it) beside the member, at the first of
   the points along it (its middle, then further out) where the label is
   clear of every label placed before and inside the drawing area. */
static void draw_force_labels(FILE *out, const frame *fr, const tsg_render_doc *doc,
                              const rstep *st)
{
    static const double along[] = { 0.5, 0.38, 0.62, 0.28, 0.72, 0.2, 0.8, 0.12, 0.88 };
    const size_t nalong = sizeof along / sizeof along[0];
    const char *u = doc->unit_force ? doc->unit_force : "";
    const size_t nn = doc->nodes && fr->view.labels ? doc->nnodes : 0;
    tsg_svg_rect *placed = malloc((doc->n + doc->nties + nn + 1) * sizeof *placed);
    double *XY = malloc((2 * nn + 1) * sizeof *XY);
    size_t i, k, nplaced = 0;
    char buf[64], num[32];
    if (!placed || !XY) {
        free(placed), free(XY);
        return; /* the labels are an extra: a drawing without them */
    }
    /* a structure of nodes with --labels: clear of the node numbers */
    place_node_labels(fr, doc, st, placed, XY);
    nplaced = nn;
    free(XY);
    fputs("<g class=\"force-labels\" font-size=\"10\" fill=\"#1d252c\" stroke=\"#ffffff\" "
          "stroke-width=\"3\" paint-order=\"stroke\" text-anchor=\"middle\">\n",
          out);
    for (i = 0; i < doc->nties + doc->n; i++) {
        const double *p, *q;
        double X1, Y1, X2, Y2, X = 0, Y = 0, lift;
        tsg_svg_rect box;
        int strut = i >= doc->nties;
        size_t j = strut ? i - doc->nties : i;
        if (strut) {
            if (!st->axial || !isfinite(st->axial[j]))
                continue;
            p = st->E + 3 * j, q = st->A + 3 * j;
            snprintf(num, sizeof num, "%.4g", st->axial[j]);
        } else {
            tsg_doc_tie_ends(doc, st, j, &p, &q);
            snprintf(num, sizeof num, "%.4g", st->tension[j]);
        }
        snprintf(buf, sizeof buf, "%s%s%.16s%s", num, u[0] ? " " : "", u, strut ? " axial" : "");
        to_screen(fr, p, &X1, &Y1, NULL);
        to_screen(fr, q, &X2, &Y2, NULL);
        for (lift = 0;; lift += FORCE_FONT + 2) {
            for (k = 0; k < nalong; k++) {
                X = X1 + along[k] * (X2 - X1);
                Y = Y1 + along[k] * (Y2 - Y1) - 3 - lift;
                box = tsg_svg_text_box(buf, FORCE_FONT, X, Y, 'm');
                if (tsg_svg_rect_clear(placed, nplaced, &box) && box.x0 >= 0 &&
                    box.x1 <= fr->view.width - STATE_LEGEND && box.y0 >= STATE_TITLE)
                    break;
            }
            if (k < nalong || lift > fr->view.height)
                break;
        }
        placed[nplaced++] = box;
        fprintf(out, "<text class=\"force-label\" data-%s=\"", strut ? "strut" : "tie");
        if (strut)
            fprintf(out, "%zu\"", j + 1);
        else {
            tsg_svg_xml(out, doc->ties[j].name);
            fputc('"', out);
        }
        tsg_svg_attr_px(out, "x", X);
        tsg_svg_attr_px(out, "y", Y);
        fputc('>', out);
        tsg_svg_xml(out, buf);
        fputs("</text>\n", out);
    }
    fputs("</g>\n", out);
    free(placed);
}

static void draw_labels(FILE *out, const frame *fr, const tsg_render_doc *doc, const rstep *st)
{
    size_t j, n = doc->n;
    double X, Y;
    char buf[32];
    fputs("<g class=\"labels\" font-size=\"12\" font-weight=\"bold\" fill=\"#1d252c\" "
          "stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" "
          "stroke-linejoin=\"round\">\n",
          out);
    if (doc->nodes) {
        /* a structure of nodes: the node numbers, where the force labels
           leave room for them */
        tsg_svg_rect *boxes = malloc((doc->nnodes + 1) * sizeof *boxes);
        double *XY = malloc((2 * doc->nnodes + 1) * sizeof *XY);
        if (boxes && XY) {
            place_node_labels(fr, doc, st, boxes, XY);
            for (j = 0; j < doc->nnodes; j++) {
                snprintf(buf, sizeof buf, "%zu", j + 1);
                tsg_svg_text(out, XY[2 * j], XY[2 * j + 1], "class=\"label node-label\"", buf);
            }
        }
        free(boxes), free(XY);
    }
    for (j = 0; !doc->nodes && j < n; j++) {
        to_screen(fr, &st->A[3 * j], &X, &Y, NULL);
        snprintf(buf, sizeof buf, "A%zu", j + 1);
        tsg_svg_text(out, X + 7, Y - 7, "class=\"label\"", buf);
        to_screen(fr, &st->E[3 * j], &X, &Y, NULL);
        snprintf(buf, sizeof buf, "E%zu", j + 1);
        tsg_svg_text(out, X + 9, Y + (fr->view.plan ? 16 : 20), "class=\"label\"", buf);
    }
    fputs("</g>\n", out);
}

/* The legend of a state drawing: the tension scale and the symbols. */
static void draw_state_legend(FILE *out, const tsg_render_doc *doc, const frame *fr, double tmax,
                              int overlay, size_t overlay_step)
{
    double x = fr->view.width - STATE_LEGEND + 24, y = STATE_TITLE + 4, h = 150, w = 16;
    double a, b, step, t;
    int d;
    size_t k;
    char buf[96], colour[8];
    fputs("<g class=\"legend\" font-size=\"11\" fill=\"#1d252c\">\n", out);
    if (doc->nties > 0) {
        tsg_svg_text(out, x, y, "font-weight=\"bold\"", "tie tension");
        y += 10;
        fputs("<defs><linearGradient id=\"tension-scale\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">\n",
              out);
        for (k = 0; k < TSG_SVG_NSTOPS; k++) {
            tsg_svg_tension_colour(tsg_svg_tension_stops[k].at * tmax, tmax, colour);
            fprintf(out, "<stop offset=\"%.3f\" stop-color=\"%s\"/>\n", tsg_svg_tension_stops[k].at,
                    colour);
        }
        fputs("</linearGradient></defs>\n", out);
        fputs("<rect class=\"colour-scale\"", out);
        tsg_svg_box(out, x, y, w, h);
        fputs(" fill=\"url(#tension-scale)\" stroke=\"#6b7680\" stroke-width=\"0.8\"/>\n", out);
        tsg_svg_nice_range(0, tmax, &a, &b, &step);
        d = tsg_svg_step_decimals(step);
        for (t = 0; t <= tmax * (1 + 1e-9); t += step) {
            double Y = y + h * (1 - t / tmax);
            tsg_svg_line(out, x + w, Y, x + w + 4, Y, "stroke=\"#6b7680\"");
            tsg_svg_tick_label(buf, sizeof buf, t, d);
            tsg_svg_text(out, x + w + 7, Y + 4, "", buf);
        }
        snprintf(buf, sizeof buf, "largest: %.4g", tmax);
        tsg_svg_text(out, x, y + h + 16, "fill=\"#4a5560\"", buf);
        y += h + 40;
    }
    tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                 "stroke=\"" STRUT_COLOUR "\" stroke-width=\"7\" "
                 "stroke-linecap=\"round\"");
    tsg_svg_text(out, x + 38, y, "", "strut");
    y += 22;
    if (doc->nties > 0) {
        tsg_svg_tension_colour(0.6 * tmax, tmax, colour);
        snprintf(buf, sizeof buf, "stroke=\"%s\" stroke-width=\"2.5\"", colour);
        tsg_svg_line(out, x, y - 4, x + 28, y - 4, buf);
        tsg_svg_text(out, x + 38, y, "", "tie in tension");
        y += 22;
        tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                     "stroke=\"" SLACK_COLOUR "\" stroke-width=\"2\" "
                     "stroke-dasharray=\"" SLACK_DASH "\"");
        tsg_svg_text(out, x + 38, y, "", "slack tie");
        tsg_svg_text(out, x + 38, y + 13, "fill=\"#4a5560\"", "(tension \xE2\x89\xA4 0)");
        y += 36;
    }
    if (doc->nodes) {
        /* a structure of nodes: each kind of support it has, once */
        static const unsigned kinds[3] = { RFIX_X | RFIX_Y | RFIX_Z, RFIX_Z, 0 };
        static const char *const names[3] = { "support (x, y, z held)",
                                              "support sliding in its plane (z held)",
                                              "support (the components held)" };
        int m;
        for (m = 0; m < 3; m++) {
            unsigned other = 0;
            for (k = 0; k < doc->nnodes; k++)
                if (doc->fix[k] && (m < 2 ? doc->fix[k] == kinds[m]
                                          : doc->fix[k] != kinds[0] && doc->fix[k] != kinds[1]))
                    other = doc->fix[k];
            if (!other)
                continue;
            support_symbol(out, x + 14, y - 12, m < 2 ? kinds[m] : other);
            tsg_svg_text(out, x + 38, y, "", names[m]);
            y += 28;
        }
    } else if (fr->view.plan) {
        fputs("<path", out);
        fputs(" d=\"M", out);
        tsg_svg_px(out, x + 9), fputc(' ', out), tsg_svg_px(out, y - 9);
        fputs(" h10 v10 h-10 z\"", out);
    } else {
        fputs("<path d=\"M", out);
        tsg_svg_px(out, x + 14), fputc(' ', out), tsg_svg_px(out, y - 11);
        fputs(" l-7 11 h14 z\"", out);
    }
    if (!doc->nodes) {
        fputs(" fill=\"#c7ced5\" stroke=\"" STRUT_COLOUR "\" stroke-width=\"1.2\"/>\n", out);
        tsg_svg_text(out, x + 38, y, "", "base");
        y += 22;
    }
    if (overlay) {
        tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                     "stroke=\"" OVERLAY_COLOUR "\" stroke-width=\"5\" "
                     "stroke-linecap=\"round\" opacity=\"0.45\"");
        snprintf(buf, sizeof buf, "state %zu (faint)", overlay_step);
        tsg_svg_text(out, x + 38, y, "", buf);
        snprintf(buf, sizeof buf, "load factor %.6g", doc->steps[overlay_step].load_factor);
        tsg_svg_text(out, x + 38, y + 13, "fill=\"#4a5560\"", buf);
        y += 36;
    }
    {
        /* the arrows, each kind once if the document has it, with the
           force (moment) that the longest arrow stands for */
        const char *fu = doc->unit_force ? doc->unit_force : "";
        double fbig = tsg_doc_max_force(doc), mbig = tsg_max_moment(doc);
        double wf = tsg_arrow_scale(&fr->floor, fbig), t3[3], h3[3];
        int loads = 0, reactions = 0;
        size_t j;
        for (k = 0; k < doc->nsteps; k++) {
            for (j = 0; j < doc->n; j++) {
                loads |= tsg_force_arrow(&doc->steps[k], j, 0, wf, t3, h3);
                reactions |= tsg_force_arrow(&doc->steps[k], j, 1, wf, t3, h3);
            }
            for (j = 0; doc->nodes && j < doc->nnodes; j++) {
                loads |= tsg_node_arrow(&doc->steps[k], j, 0, wf, t3, h3);
                reactions |= tsg_node_arrow(&doc->steps[k], j, 1, wf, t3, h3);
            }
        }
        if (fbig > 0 && loads) {
            tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                         "stroke=\"" LOAD_COLOUR "\" stroke-width=\"2.2\"");
            tsg_svg_text(out, x + 38, y, "", "load");
            y += 22;
        }
        if (fbig > 0 && reactions) {
            tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                         "stroke=\"" REACTION_COLOUR "\" stroke-width=\"2.2\"");
            tsg_svg_text(out, x + 38, y, "", doc->nodes ? "reaction" : "base reaction");
            y += 22;
        }
        if (fbig > 0 && (loads || reactions)) {
            snprintf(buf, sizeof buf, "longest arrow %.4g%s%.16s", fbig, fu[0] ? " " : "", fu);
            tsg_svg_text(out, x, y, "fill=\"#4a5560\"", buf);
            y += 18;
        }
        if (mbig > 0) {
            tsg_svg_line(out, x, y - 4, x + 28, y - 4,
                         "stroke=\"" MOMENT_COLOUR "\" stroke-width=\"2.2\"");
            tsg_svg_text(out, x + 38, y, "", "load moment");
            y += 16;
            snprintf(buf, sizeof buf, "longest %.4g%s%.16s%s%.16s", mbig, fu[0] ? " " : "", fu,
                     doc->unit_length ? " " : "", doc->unit_length ? doc->unit_length : "");
            tsg_svg_text(out, x + 38, y, "fill=\"#4a5560\"", buf);
            y += 22;
        }
    }
    snprintf(buf, sizeof buf, "floor grid: %.6g%s%.16s", fr->floor.grid,
             doc->unit_length ? " " : "", doc->unit_length ? doc->unit_length : "");
    tsg_svg_text(out, x, y + 4, "fill=\"#4a5560\"", buf);
    fputs("</g>\n", out);
}

static void stability_text(const rstep *st, char *buf, size_t len)
{
    if (st->stab == 1 || st->stab == 2)
        snprintf(buf, len, "%s (index %ld)", tsg_doc_stab_names[st->stab], st->stab_index);
    else if (st->stab == TSG_DOC_STAB_UNKNOWN)
        snprintf(buf, len, "stability not computed");
    else
        snprintf(buf, len, "%s", tsg_doc_stab_names[st->stab]);
}

static int view_ok(const tsg_render_view *v)
{
    return isfinite(v->azimuth_deg) && isfinite(v->elevation_deg) && v->elevation_deg >= -90 &&
           v->elevation_deg <= 90 && isfinite(v->width) && isfinite(v->height) &&
           v->width >= 2 * STATE_LEGEND && v->height >= 2 * STATE_TITLE && v->width <= 1e5 &&
           v->height <= 1e5;
}

/* The <svg> element of a state drawing, its title and description, the
   background and the title lines. */
static void state_head(FILE *out, const tsg_render_doc *doc, const rstep *st, size_t step,
                       const tsg_render_view *view, const frame *fr, double tmax)
{
    char buf[256], stab[64];
    tsg_svg_open(out, view->width, view->height, "tsg-state");
    fprintf(out, " data-view=\"%s\" data-step=\"%zu\"", view->plan ? "plan" : "3d", step);
    tsg_svg_attr_g17(out, "data-azimuth", view->azimuth_deg);
    tsg_svg_attr_g17(out, "data-elevation", view->elevation_deg);
    tsg_svg_attr_g17(out, "data-scale", fr->scale);
    tsg_svg_attr_g17(out, "data-offset-x", fr->ox);
    tsg_svg_attr_g17(out, "data-offset-y", fr->oy);
    tsg_svg_attr_g17(out, "data-tension-max", tmax);
    fputs(">\n<title>", out);
    snprintf(buf, sizeof buf, "State %zu, load factor %.6g", step, st->load_factor);
    tsg_svg_xml(out, buf);
    if (doc->source) {
        fputs(": ", out);
        tsg_svg_xml(out, doc->source);
    }
    fputs("</title>\n<desc>Drawn by tensegrity render (docs/render.md). Orthographic "
          "projection: h = x cos(az) + y sin(az), v = -x sin(el) sin(az) + y sin(el) cos(az) "
          "+ z cos(el); X = data-offset-x + data-scale h, Y = data-offset-y - data-scale v."
          "</desc>\n",
          out);
    fputs("<rect class=\"background\" x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" "
          "fill=\"#ffffff\"/>\n",
          out);

    /* title lines */
    fputs("<g class=\"title\" fill=\"#1d252c\">\n", out);
    snprintf(buf, sizeof buf, "State %zu \xC2\xB7 load factor %.6g", step, st->load_factor);
    tsg_svg_text(out, 16, 24, "font-size=\"17\" font-weight=\"bold\"", buf);
    stability_text(st, stab, sizeof stab);
    if (view->plan)
        snprintf(buf, sizeof buf, "plan view (x right, y up) \xC2\xB7 %s \xC2\xB7 %s",
                 st->converged ? "converged" : "NOT CONVERGED", stab);
    else
        snprintf(buf, sizeof buf,
                 "3D view, azimuth %.4g\xC2\xB0, elevation %.4g\xC2\xB0 "
                 "\xC2\xB7 %s \xC2\xB7 %s",
                 view->azimuth_deg, view->elevation_deg,
                 st->converged ? "converged" : "NOT CONVERGED", stab);
    tsg_svg_text(out, 16, 42,
                 st->converged ? "font-size=\"12\"" : "font-size=\"12\" fill=\"#b00020\"", buf);
    if (doc->source) /* 11 px type: about 6.2 px a character */
        tsg_svg_text_fit(out, 16, 57, "font-size=\"11\" fill=\"#6b7680\"", doc->source,
                         (size_t)((view->width - STATE_LEGEND) / 6.2));
    fputs("</g>\n", out);
}

/* The struts and ties of state st by the painter's algorithm: far first,
   by the depth of the midpoint; items has room for all of them. */
static void draw_structure(FILE *out, const tsg_render_doc *doc, const rstep *st, const frame *fr,
                           double tmax, item *items)
{
    size_t i, nitems = 0;
    for (i = 0; i < doc->n; i++) {
        double q1[3], q2[3];
        tsg_render_project(&fr->view, &st->E[3 * i], q1);
        tsg_render_project(&fr->view, &st->A[3 * i], q2);
        items[nitems].kind = 0, items[nitems].index = i;
        items[nitems++].depth = 0.5 * (q1[2] + q2[2]);
    }
    for (i = 0; i < doc->nties; i++) {
        const double *p, *r;
        double q1[3], q2[3];
        tsg_doc_tie_ends(doc, st, i, &p, &r);
        tsg_render_project(&fr->view, p, q1);
        tsg_render_project(&fr->view, r, q2);
        items[nitems].kind = 1, items[nitems].index = i;
        items[nitems++].depth = 0.5 * (q1[2] + q2[2]);
    }
    qsort(items, nitems, sizeof *items, item_cmp);
    fputs("<g class=\"structure\">\n", out);
    for (i = 0; i < nitems; i++) {
        if (items[i].kind == 0)
            draw_strut(out, fr, doc, st, items[i].index, 0);
        else
            draw_tie(out, fr, doc, st, items[i].index, tmax, 0);
    }
    fputs("</g>\n", out);
}

tsg_status tsg_render_state_svg(FILE *out, const tsg_render_doc *doc, size_t step,
                                const tsg_render_view *view)
{
    if (!doc || step >= doc->nsteps)
        return TSG_EINVAL;
    return tsg_render_rstep_svg(out, doc, &doc->steps[step], step, view);
}

tsg_status tsg_render_rstep_svg(FILE *out, const tsg_render_doc *doc, const rstep *st, size_t step,
                                const tsg_render_view *view)
{
    tsg_render_view def;
    frame fr;
    item *items;
    size_t i;
    double tmax;
    if (!view) {
        tsg_render_view_default(&def);
        view = &def;
    }
    if (!out || !doc || !st || doc->nsteps == 0 || !view_ok(view) ||
        (view->overlay && view->overlay_step >= doc->nsteps))
        return TSG_EINVAL;
    items = malloc((doc->n + doc->nties + 1) * sizeof *items);
    if (!items)
        return TSG_ENOMEM;
    fit_frame(doc, view, &fr);
    tmax = tsg_doc_max_tension(doc);
    state_head(out, doc, st, step, view, &fr, tmax);
    draw_floor(out, &fr);
    if (view->plan)
        draw_plan_axes(out, &fr);
    if (view->overlay && view->overlay_step != step) {
        const rstep *ov = &doc->steps[view->overlay_step];
        fprintf(out, "<g class=\"overlay\" data-step=\"%zu\" opacity=\"0.45\">\n",
                view->overlay_step);
        for (i = 0; i < doc->nties; i++)
            draw_tie(out, &fr, doc, ov, i, tmax, 1);
        for (i = 0; i < doc->n; i++)
            draw_strut(out, &fr, doc, ov, i, 1);
        fputs("</g>\n", out);
    }
    if (doc->nodes)
        draw_supports(out, &fr, doc, st);
    else
        draw_bases(out, &fr, st, doc->n);
    draw_structure(out, doc, st, &fr, tmax, items);
    free(items);
    if (doc->nodes)
        draw_nodes(out, &fr, doc, st);
    draw_forces(out, &fr, doc, st);
    draw_moments(out, &fr, doc, st);
    if (view->forces)
        draw_force_labels(out, &fr, doc, st);
    if (view->labels)
        draw_labels(out, &fr, doc, st);
    if (!view->plan)
        draw_triad(out, &fr);
    draw_state_legend(out, doc, &fr, tmax, view->overlay && view->overlay_step != step,
                      view->overlay_step);
    fputs("</svg>\n", out);
    return tsg_write_status(out);
}
