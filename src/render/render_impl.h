/* SPDX-License-Identifier: MIT */
/* Private: what the parts of the renderer share (docs/architecture.md):
   the result document as read (doc.c), the SVG primitives, colours and axis
   numbers (svg.c); the state drawings (state.c), the plots (plot.c) and the
   viewer (viewer.c) are built on them. */
#ifndef TSG_RENDER_IMPL_H
#define TSG_RENDER_IMPL_H

#include <stddef.h>
#include <stdio.h>

#include "io/json_in.h"
#include "tsg_render.h"

/* ------------------------------------------------- the document (doc.c) */

#define LABEL_MAX 64 /* marker labels, with the NUL */

/* A tie: its name and ends, the same in every state. */
typedef struct {
    char *name;
    size_t strut[2]; /* 0-based */
    int top[2];      /* 1: the top A, 0: the base E */
    size_t node[2];  /* a structure of nodes: its nodes (0-based) */
} rtie;

/* The bits of a supported node's components (doc->fix), as the result's
   "fix" lists them; RFIX_GIVEN when the document lists a reaction at the
   node without saying which components are held. */
enum { RFIX_X = 1u, RFIX_Y = 2u, RFIX_Z = 4u, RFIX_GIVEN = 8u };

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
    double min_eig; /* NaN if no eigenvalue */
    /* optional: NULL when the document does not give them */
    double *F, *G;        /* 3n each: the sum of the loads on each strut and of
                        their moment arms times them (docs/output.md) */
    double *Meps, *Mbeta; /* n each: the generalized moments about the joint
                             axes (NaN when not given) */
    double *R;            /* 3n: the base reactions (NaN where not computed) */
    double *axial;        /* n: the strut axial forces, compression positive */
    /* a structure of nodes (doc->nodes): E and A are each strut's first
       and second node */
    double *X;  /* 3 nnodes: the nodes' positions */
    double *NF; /* 3 nnodes: the load at each node (NaN where none) */
    double *NR; /* 3 nnodes: the reaction at each node (NaN where none) */
} rstep;

/* What a catalogue says of an equilibrium (docs/explore.md): whether it is
   a valid tensegrity and, if not, why. */
typedef struct {
    int valid, taut, above_ground, struts_touch, tie_through;
    double min_tension, min_top_z, strut_distance, tie_distance;
    char *min_tension_tie, *tie_strut_tie; /* NULL if not given */
    long lowest_strut, strut_pair[2], tie_strut, starts;
} rentry;

typedef struct {
    double from, to;
    tsg_render_mark_kind kind;
    char label[LABEL_MAX];
} rmarker;

struct tsg_render_doc {
    char *source, *description, *status, *message, *method; /* NULL if absent */
    char *unit_length, *unit_force;                         /* the result's "units", NULL if none */
    int path;  /* 1: read from a path document (points) */
    int nodes; /* 1: a structure of nodes (docs/output.md, "States of a
                        structure of nodes"): n struts (maybe 0) between
                        nodes, ties between nodes, supports at nodes */
    size_t nnodes;
    size_t *strut_nodes; /* 2n: each strut's nodes (0-based) */
    unsigned *fix;       /* nnodes: RFIX_* of each node's support, 0 if none */
    rentry *entries;     /* a catalogue (equilibria): one per step */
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

/* The names, ends and free lengths of the ties of a path or a catalogue
   document (names under names_key) into doc->ties and *w0 (nties). */
int tsg_doc_read_ties(tsg_jin_reader *r, const tsg_jin_value *root, const char *names_key,
                      tsg_render_doc *doc, double **w0);

/* The keys of a state of a structure of nodes (docs/output.md, "States of
   a structure of nodes") in the object v at `at` -- a state of solve, and
   so a point of a path or an equilibrium of a catalogue that carries the
   same keys -- into doc->steps[si] (allocated, zeroed, doc->nsteps > si):
   "nodes", "struts" (nodes, force), "ties" (name, nodes, length,
   free_length, tension), the optional "reactions" (node, fix, force) and
   "loads" (node, force); E and A of each strut from its nodes.  State 0
   sets the structure (doc->nnodes, n, nties, the members' nodes, the
   supports); a later state must agree with it.  Sets doc->nodes.  Returns
   1, or 0 with the failure recorded. */
int tsg_doc_read_node_state(tsg_jin_reader *r, const tsg_jin_place *at, const tsg_jin_value *v,
                            tsg_render_doc *doc, size_t si);

/* The two ends of tie i in state st: its nodes, or its strut ends. */
void tsg_doc_tie_ends(const tsg_render_doc *doc, const rstep *st, size_t i, const double **p,
                      const double **q);

/* The largest |force| of any load or reaction of any state (0 if none). */
double tsg_doc_max_force(const tsg_render_doc *doc);
/* "LABEL [UNIT]" of a quantity measured in length (dim 1), force (2) or
   force times length (3), or LABEL alone when the document has no units. */
void tsg_doc_axis_label(const tsg_render_doc *doc, char *buf, size_t len, const char *label,
                        int dim);

/* The largest tension of any tie in any state (1 if none is positive). */
double tsg_doc_max_tension(const tsg_render_doc *doc);

/* The floor: a rectangle in z = 0 around every base and top of every state,
   on a grid of nice spacing. */
typedef struct {
    double x0, x1, y0, y1, grid;
} tsg_doc_floor_rect;
void tsg_doc_floor(const tsg_render_doc *doc, tsg_doc_floor_rect *f);

/* The arrows of the loads, moments and reactions (state.c), shared by the
   drawings and the viewer.  World length per unit of force (or moment) so
   that the largest, big, is a fixed share of the floor; 0 if big is not
   positive. */
double tsg_arrow_scale(const tsg_doc_floor_rect *floor, double big);
/* The load arrow of strut j (kind 0: the sum of its forces, its head at the
   point of the strut where the sum of their moment arms puts it, L = G . F
   / |F|^2 from the base) or its reaction arrow (kind 1, its head at the
   base), ws world length per unit of force.  0 if there is no such force. */
int tsg_force_arrow(const rstep *st, size_t j, int kind, double ws, double tail[3], double head[3]);
/* The load arrow (kind 0) or reaction arrow (kind 1) of node `node` of a
   structure of nodes, its head at the node, ws world length per unit of
   force; 0 if there is no such force. */
int tsg_node_arrow(const rstep *st, size_t node, int kind, double ws, double tail[3],
                   double head[3]);
/* The drawing of tsg_render_state_svg() of any state st of the document's
   structure: one of doc->steps, or a state read by
   tsg_doc_read_node_state() from another document's point or entry (a
   path, a catalogue), numbered `step` in its title; the frame is fitted
   to the document's states (the overlay is one of them). */
tsg_status tsg_render_rstep_svg(FILE *out, const tsg_render_doc *doc, const rstep *st, size_t step,
                                const tsg_render_view *view);
/* The moment vector of strut j's loads, M_eps along x plus M_beta along the
   joint's second axis; 0 if there is none.  tsg_max_moment: the largest
   |M| of the document. */
int tsg_moment_vector(const rstep *st, size_t j, double M[3]);
double tsg_max_moment(const tsg_render_doc *doc);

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

/* Label placement: a text's box, and whether a box is clear of others.
   The width is an upper bound for the sans-serif faces of browsers: 0.6
   times the font size per character (UTF-8 characters, not bytes). */
typedef struct {
    double x0, x1, y0, y1;
} tsg_svg_rect;
double tsg_svg_text_width(const char *s, double font_px);
/* The box of a text of that font at (x, y) with SVG's text-anchor
   (anchor 'e' end, 's' start, 'm' middle): from the baseline up a font
   size, down a quarter of it. */
tsg_svg_rect tsg_svg_text_box(const char *s, double font_px, double x, double y, char anchor);
/* 1 if r overlaps none of placed[0..n). */
int tsg_svg_rect_clear(const tsg_svg_rect *placed, size_t n, const tsg_svg_rect *r);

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
#define LOAD_COLOUR "#2ca02c"     /* load arrows */
#define REACTION_COLOUR "#1f77b4" /* base reaction arrows */
#define MOMENT_COLOUR "#9467bd"   /* moment arrows (double head) */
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
