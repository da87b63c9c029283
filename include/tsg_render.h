/* SPDX-License-Identifier: MIT */
/* Pictures of a result: SVG drawings of a state (3D and plan views), SVG
   plots of the load path and a self-contained HTML viewer, all made from a
   result JSON document (docs/output.md) and described in docs/render.md.
   This module reads the document itself and knows nothing of the solver's
   internals; it writes to the streams it is given and never prints, exits
   or aborts. */
#ifndef TSG_RENDER_H
#define TSG_RENDER_H

#include <stddef.h>
#include <stdio.h>
#include "tsg_io.h"
#include "tsg_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A result document as read for drawing; opaque, defined in src/render/render_impl.h. */
typedef struct tsg_render_doc tsg_render_doc;

/* Reads a result JSON document (docs/output.md) from `in` (the whole stream,
   borrowed, not closed), named `name` in messages (NULL: "<result>").
   On TSG_OK *out owns a new document (free with tsg_render_free()).  On
   failure *out is NULL and message (msglen bytes; may be NULL / 0)
   receives one line
   "FILE: PLACE: PROBLEM" (PLACE a JSON path such as steps[3].A, or
   "FILE:LINE:COLUMN: invalid JSON: PROBLEM" for a syntax error), and the
   status is TSG_EPARSE for any fault of the document, TSG_EIO if the stream
   cannot be read, TSG_ENOMEM, or TSG_EINVAL if in or out is NULL.
   Keys the renderer does not use are ignored; every key it uses is checked
   (types, row lengths, strut ends, tie lists that agree between states). */
tsg_status tsg_render_read(FILE *in, const char *name, tsg_render_doc **out, char *message,
                           size_t msglen);
/* The largest document tsg_render_read() reads, in bytes (about 200,000
   states of a 3-strut structure); a longer stream is refused with
   TSG_EPARSE, reading one byte beyond it.  tsg_render_read_limited() takes
   another limit (SIZE_MAX: none). */
#define TSG_RENDER_MAX_BYTES ((size_t)1 << 30)
tsg_status tsg_render_read_limited(FILE *in, const char *name, size_t max_bytes,
                                   tsg_render_doc **out, char *message, size_t msglen);

/* As tsg_render_read(), from the len bytes at text (need not be
   NUL-terminated; copied). */
tsg_status tsg_render_read_string(const char *text, size_t len, const char *name,
                                  tsg_render_doc **out, char *message, size_t msglen);

/* Frees a document; accepts NULL. */
void tsg_render_free(tsg_render_doc *doc);

/* Number of states (steps[] of the document, state 0 first; >= 1), struts
   (>= 1; a structure of nodes >= 0) and ties (>= 0). */
size_t tsg_render_nsteps(const tsg_render_doc *doc);
size_t tsg_render_nstruts(const tsg_render_doc *doc);
size_t tsg_render_nties(const tsg_render_doc *doc);
/* Number of nodes of a structure of nodes (docs/output.md, "States of a
   structure of nodes": its states give "nodes"; it may have no strut), 0
   for a document of the thesis' model. */
size_t tsg_render_nnodes(const tsg_render_doc *doc);
/* What the document is: a result of solve (its states), a path of path
   (its points are the states) or a catalogue of explore (its equilibria are
   the states, drawn by tsg_render_doc_catalogue_svg). */
typedef enum {
    TSG_RENDER_RESULT = 0,
    TSG_RENDER_PATH = 1,
    TSG_RENDER_CATALOGUE = 2
} tsg_render_kind;
tsg_render_kind tsg_render_doc_kind(const tsg_render_doc *doc);

/* Event markers of the load-path plots: an interval of load factor
   [from, to] (from == to for a point event) with a short label, drawn on
   every plot as a shaded band (or a line) with the label at the top.  The
   reader adds one marker for each state whose stability class differs from
   the previous state's, from the previous load factor to this one, labelled
   "minimum -> saddle" and so on.  Later features (path following) add their
   own with tsg_render_add_marker(). */
typedef enum {
    TSG_MARK_STABILITY = 0, /* the stability class changed (added by the reader) */
    TSG_MARK_EVENT = 1      /* any other event (tsg_render_add_marker) */
} tsg_render_mark_kind;

/* Adds a marker of kind TSG_MARK_EVENT over [from, to] (finite, from <= to)
   with `label` (copied; NUL-terminated, at most 63 bytes are kept).
   Returns TSG_OK, TSG_EINVAL (bad interval, NULL doc or label) or
   TSG_ENOMEM. */
tsg_status tsg_render_add_marker(tsg_render_doc *doc, double from, double to, const char *label);
/* Number of markers, reader's and added ones. */
size_t tsg_render_nmarkers(const tsg_render_doc *doc);

/* How a state is drawn. */
typedef struct {
    double azimuth_deg;   /* view direction, degrees: 0 looks along +y (from
                             the -y side, x to the right); positive turns the
                             viewpoint counterclockwise about z, seen from above
                             (Matlab's view(az, el) convention) */
    double elevation_deg; /* angle of the viewpoint above the floor plane,
                             -90 to 90; 90 is the plan view (x right, y up) */
    int plan;             /* 1: a plan view (the caller should set azimuth 0,
                             elevation 90, as tsg_render_view_plan() does):
                             coordinate axes with ticks instead of the 3D
                             axis triad */
    int labels;           /* 1: label the strut ends A1.., E1.. */
    int forces;           /* 1: label each tie with its tension and each
                             strut with its axial force (when the result
                             gives them) */
    int overlay;          /* 1: draw state overlay_step faint under the state */
    size_t overlay_step;  /* the state drawn faint when overlay is 1 */
    double width, height; /* size of the drawing in SVG user units (px) */
} tsg_render_view;

/* Defaults of a 3D view: azimuth -37.5, elevation 30 (Matlab's view(3), as
   in the thesis' figures), no labels, no overlay, 800 x 600. */
void tsg_render_view_default(tsg_render_view *view);
/* Defaults of the plan view (thesis Fig. 4.6): azimuth 0, elevation 90,
   plan 1, otherwise as tsg_render_view_default(). */
void tsg_render_view_plan(tsg_render_view *view);

/* The orthographic projection of every drawing (docs/render.md), the one
   place it is computed.  With az, el the view's angles in radians, p = (x,
   y, z) (3 numbers, input) maps to out (3 numbers, output):
       out[0] = h =  x cos az + y sin az                          (to the right)
       out[1] = v = -x sin el sin az + y sin el cos az + z cos el  (up)
       out[2] = d =  x cos el sin az - y cos el cos az + z sin el  (towards the viewer)
   in the units of the document.  Sines and cosines of multiples of 90 degrees
   are exact, so the plan view maps (x, y, z) to (x, y, z).  A drawing then
   places h, v at X = offset_x + scale h, Y = offset_y - scale v (SVG y grows
   downwards), with scale and offsets written on the <svg> element as
   data-scale, data-offset-x, data-offset-y. */
void tsg_render_project(const tsg_render_view *view, const double p[3], double out[3]);

/* Writes an SVG drawing of state `step` (0 to tsg_render_nsteps() - 1) to out
   with the view (NULL: tsg_render_view_default()).  The frame (scale,
   offsets, floor) is fitted to every state of the document, so drawings of
   different states with the same view line up.  Returns TSG_OK, TSG_EINVAL
   (NULL doc or out, step or overlay_step out of range, a view whose width,
   height or angles are not usable) or TSG_EIO on a write error. */
tsg_status tsg_render_state_svg(FILE *out, const tsg_render_doc *doc, size_t step,
                                const tsg_render_view *view);

/* The load-path plots, each against the load factor. */
typedef enum {
    TSG_PLOT_HEIGHTS = 0, /* height of the structure: the highest, mean and
                             lowest top z (thesis Fig. 4.7) */
    TSG_PLOT_TIES = 1,    /* length of every tie, free lengths dotted (Fig. 4.8) */
    TSG_PLOT_Z = 2,       /* z of each strut's top (Fig. 4.13) */
    TSG_PLOT_EIGEN = 3,   /* smallest eigenvalue of the Hessian of Pi, points
                             coloured by stability class */
    TSG_PLOT_TENSIONS = 4 /* tension of every tie, zero marked (slack) */
} tsg_render_plot;
#define TSG_RENDER_NPLOTS 5

/* Short name of a plot ("heights", "ties", "z", "eigen", "tensions"; static), the
   CLI's file name plot-NAME.svg; "unknown" for a bad value. */
const char *tsg_render_plot_name(tsg_render_plot which);

/* Writes one SVG plot to out: one <polyline class="series"> per series with
   one point per state (a state whose value is missing, such as eigenvalues
   that were not computed, breaks the line into several polylines of the
   same series), the markers, axes with ticks and labels, and a legend.
   Returns TSG_OK, TSG_EINVAL (NULL argument, unknown plot) or TSG_EIO. */
tsg_status tsg_render_plot_svg(FILE *out, const tsg_render_doc *doc, tsg_render_plot which);

/* The plot people publish of a load path: the load factor (y) against the
   displacement (x) of one strut end since the first state: strut (0-based),
   top 1 for its top A, 0 for its base E; component 0, 1, 2 for x, y, z, 3
   for the length of the displacement.  Points coloured by stability class,
   the markers as horizontal bands at their load factors, the x axis in the
   document's length unit.  TSG_EINVAL for a strut or component out of
   range or an empty document. */
tsg_status tsg_render_node_plot_svg(FILE *out, const tsg_render_doc *doc, size_t strut, int top,
                                    int component);
/* The same plot for node `node` (0-based) of a structure of nodes
   (tsg_render_nnodes() > 0), whose points are its nodes; the plot above is
   a thesis model's, each refuses the other's document with TSG_EINVAL, as
   a node or component out of range. */
tsg_status tsg_render_node_displacement_svg(FILE *out, const tsg_render_doc *doc, size_t node,
                                            int component);

/* Writes the viewer: one self-contained HTML file (inline CSS and
   JavaScript, no external resource, works offline) with the structure in 3D
   (drag to rotate, wheel to zoom), a slider and a play button over the
   states, tie tensions on hover and the list of states.  The data is a JSON
   literal in the page in which every <, > and & is escaped, so no text of
   the document can close the script element.  Returns TSG_OK, TSG_EINVAL or
   TSG_EIO. */
tsg_status tsg_render_html(FILE *out, const tsg_render_doc *doc);

/* A catalogue document (the output of `tensegrity explore --json`,
   tsg_render_doc_kind() TSG_RENDER_CATALOGUE) as one SVG grid of small 3D
   views (view NULL: tsg_render_view_default()), in catalogue order (by Pi),
   all on one scale (the <svg>'s data-scale), each with its floor and bases;
   what lies below the floor is drawn dashed in red under a translucent
   floor.  Each cell is labelled with its class, index, Pi, the number of
   starts that reached it and, when it is not a valid tensegrity, why (a tie
   that pushes, a top below the floor, struts that touch, a tie through a
   strut).  Ties orange when taut, grey dashed when slack.  Elements: one
   <g class="equilibrium" data-index data-class data-pi data-valid> per
   entry, holding one line.strut per strut and one line.tie per tie (the
   part above the floor; line.below-floor the rest).  TSG_EINVAL for a
   document that is not a catalogue. */
tsg_status tsg_render_doc_catalogue_svg(FILE *out, const tsg_render_doc *doc,
                                        const tsg_render_view *view);

/* The same grid from the library's catalogue (include/tsg_explore.h): its
   JSON document (tsg_write_catalogue_json) read back and drawn, so that
   `explore --grid` and `render CATALOGUE.json` draw the same picture. */
struct tsg_catalogue;
tsg_status tsg_render_catalogue_svg(FILE *out, const struct tsg_catalogue *catalogue,
                                    const tsg_render_view *view);

#ifdef __cplusplus
}
#endif

#endif /* TSG_RENDER_H */
