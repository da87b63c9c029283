/* SPDX-License-Identifier: MIT */
/* Private: what the parts of the renderer share (docs/architecture.md):
   the result document as read (doc.c), the SVG primitives, colours and axis
   numbers (svg.c); the state drawings (state.c), the plots (plot.c) and the
   viewer (viewer.c) are built on them. */
#ifndef TSG_RENDER_IMPL_H
#define TSG_RENDER_IMPL_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_render.h"

/* ------------------------------------------------- the document (doc.c) */

#define LABEL_MAX 64 /* marker labels, with the NUL */

/* A tie: its name and ends, the same in every state. */
typedef struct {
    char *name;
    size_t strut[2]; /* 0-based */
    int top[2];      /* 1: the top A, 0: the base E */
} rtie;

/* One state of the path, as much of it as the pictures use. */
typedef struct {
    double load_factor;
    int converged;
    char *status;
    double pi, residual_max, newton3_max;   /* NaN when null or absent */
    double *E, *A;                          /* 3n each */
    double *length, *free_length, *tension; /* nties each */
    int stab;                               /* index into tsg_doc_stab_names */
    long stab_index;
    size_t neig;
    double min_eig;                         /* NaN if no eigenvalue */
} rstep;

typedef struct {
    double from, to;
    tsg_render_mark_kind kind;
    char label[LABEL_MAX];
} rmarker;

struct tsg_render_doc {
    char *source, *description, *status, *message, *method; /* NULL if absent */
    size_t n, nties, nsteps;
    rtie *ties;
    rstep *steps;
    rmarker *markers;
    size_t nmarkers, capmarkers;
};

/* The stability classes of docs/output.md, in tsg_stab_class order. */
#define TSG_DOC_NSTAB 5
#define TSG_DOC_STAB_UNKNOWN 4
extern const char *const tsg_doc_stab_names[TSG_DOC_NSTAB];

/* The largest tension of any tie in any state (1 if none is positive). */
double tsg_doc_max_tension(const tsg_render_doc *doc);

/* The floor: a rectangle in z = 0 around every base and top of every state,
   on a grid of nice spacing. */
typedef struct {
    double x0, x1, y0, y1, grid;
} tsg_doc_floor_rect;
void tsg_doc_floor(const tsg_render_doc *doc, tsg_doc_floor_rect *f);

/* ------------------------------------------------- SVG primitives (svg.c) */

/* Every coordinate and length of a drawing is printed with SVG_DECIMALS
   decimals in SVG user units (px): %.3f, without "-0.000".  Data attributes
   that a reader may want to recompute from (data-scale, data-x-min, ...)
   get %.17g. */
void tsg_svg_px(FILE *out, double x);
/* ` name="%.3f"` and ` name="%.17g"` */
void tsg_svg_attr_px(FILE *out, const char *name, double x);
void tsg_svg_attr_g17(FILE *out, const char *name, double x);
/* ` x="" y="" width="" height=""` of a rectangle, in px */
void tsg_svg_box(FILE *out, double x, double y, double w, double h);
/* The length of the valid UTF-8 sequence at s (1 to 4), or 0 if invalid. */
size_t tsg_svg_utf8_len(const unsigned char *s);
/* Text for XML content or attribute values: & < > " ' escaped, control
   characters (not allowed in XML 1.0) and invalid UTF-8 replaced. */
void tsg_svg_xml(FILE *out, const char *s);
/* A number for text: %.*g, without "-0"; "n/a" if it is not finite. */
void tsg_svg_num(FILE *out, double x, int digits);
/* The XML declaration and the open <svg> tag (attributes may follow). */
void tsg_svg_open(FILE *out, double w, double h, const char *cls);
/* <text ...>TEXT</text> with the given attributes before the content. */
void tsg_svg_text(FILE *out, double x, double y, const char *attrs, const char *text);
/* tsg_svg_text() of at most max_chars characters: a longer text is cut at a
   character boundary and ends with an ellipsis. */
void tsg_svg_text_fit(FILE *out, double x, double y, const char *attrs, const char *text,
                      size_t max_chars);
void tsg_svg_line(FILE *out, double x1, double y1, double x2, double y2, const char *attrs);

/* The tension colour scale: tension / (largest tension of the document),
   clamped to [0, 1], interpolated linearly in sRGB between these stops
   (matplotlib's "plasma" at 0, 0.25, 0.5, 0.75 and 0.9: dark blue for a
   tie barely in tension, orange for the most loaded). */
typedef struct {
    double at;
    unsigned char rgb[3];
} tsg_svg_stop;
#define TSG_SVG_NSTOPS 5
extern const tsg_svg_stop tsg_svg_tension_stops[TSG_SVG_NSTOPS];
/* "#rrggbb" of tension t on the scale up to tmax. */
void tsg_svg_tension_colour(double t, double tmax, char buf[8]);
#define SLACK_COLOUR "#8c8c8c" /* a tie with tension <= 0, dashed */
#define SLACK_DASH "6 4"
#define STRUT_COLOUR "#2f3b45"
#define OVERLAY_COLOUR "#9aa3ab"
/* Colours of the stability classes, in tsg_doc_stab_names order. */
extern const char *const tsg_svg_stab_colours[TSG_DOC_NSTAB];

/* 1, 2, 2.5 or 5 times a power of ten, near span / target. */
double tsg_svg_nice_step(double span, int target);
/* An axis over [lo, hi] widened to multiples of a nice step. */
void tsg_svg_nice_range(double lo, double hi, double *a, double *b, double *step);
/* Decimals to print the multiples of step. */
int tsg_svg_step_decimals(double step);
/* A tick label of x with that many decimals, without "-0". */
void tsg_svg_tick_label(char *buf, size_t len, double x, int decimals);

#endif /* TSG_RENDER_IMPL_H */
