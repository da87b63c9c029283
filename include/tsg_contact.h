/* SPDX-License-Identifier: MIT */
/* Contact geometry of a state: the closest pair of struts and the closest
   tie-strut pair, by segment-to-segment distances between their axes, and
   whether they touch for a given strut radius.  Pure functions of (model, q):
   no I/O; tsg_contact_check allocates a workspace for large structures. */
#ifndef TSG_CONTACT_H
#define TSG_CONTACT_H

#include <stddef.h>
#include "tsg_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Least distance between the segments p1-q1 and p2-q2 (3 numbers each,
   input; a segment may be a single point).  If s and t are not NULL they
   receive the parameters in [0, 1] of a closest pair of points,
   p1 + s (q1 - p1) and p2 + t (q2 - p2); for parallel segments one such pair
   among many.  Closest points of segments as in C. Ericson, Real-Time
   Collision Detection (2005), Section 5.1.9. */
double tsg_segment_distance(const double p1[3], const double q1[3], const double p2[3],
                            const double q2[3], double *s, double *t);

/* What tsg_contact_check() found.  Strut and tie indices are 0-based. */
typedef struct {
    /* Struts: each is the segment from its base E_j to its top A_j. */
    double strut_distance;   /* least distance between two strut axes; INFINITY
                              when the model has fewer than two struts */
    size_t strut_a, strut_b; /* the closest pair, strut_a < strut_b (0, 0 if
                                none) */
    /* Ties: each is the segment between its two ends.  A tie is not compared
       with the struts it ends on: it meets them at its end points by
       construction (distance 0), and two straight segments that share an end
       point meet nowhere else unless they are collinear. */
    double tie_distance;   /* least distance between a tie and a strut it does
                              not end on; INFINITY when there is no such pair */
    size_t tie, tie_strut; /* the closest such pair (0, 0 if none) */
    /* Flags for the radius r of every strut (ties are lines of no thickness):
       two struts touch when their axes come closer than 2 r; a tie passes
       through a strut when it comes closer than r to the strut's axis. */
    int struts_touch; /* strut_distance < 2 r */
    int tie_through;  /* tie_distance < r */
    int touching;     /* struts_touch || tie_through */
} tsg_contact_report;

/* Checks state q (tsg_model_nq numbers, input; 4n for a thesis model) of
   model (a thesis model, or one of nodes and members: its segments from
   the node positions, members that share a node not compared) for
   contacts with strut radius `radius` (>= 0, finite) and fills *report
   (output).  Returns TSG_OK, or
   TSG_EINVAL if an argument is NULL or radius is negative or not finite,
   TSG_ENOMEM if a large structure's workspace cannot be allocated.  Cost:
   O(n^2 + nties n) segment distances below 48 struts (no allocation for a
   thesis model); from 48 on, the pairs that a tree of bounding capsules
   cannot rule out (src/physics/contact.c): O(n log n) for structures
   whose parts are local or nearly parallel to their neighbours (a prism of
   any radius, a grid, a tower), with the same result as every pair, bit
   for bit. */
tsg_status tsg_contact_check(const tsg_model *model, const double *q, double radius,
                             tsg_contact_report *report);

/* The same for a structure of nodes and members (tsg_model_is_general)
   at node positions x (3 tsg_model_nnodes numbers, input) instead of a
   state.  Returns TSG_OK, TSG_EINVAL as above or if the model is a thesis
   model, TSG_ENOMEM. */
tsg_status tsg_contact_check_nodes(const tsg_model *model, const double *x, double radius,
                                   tsg_contact_report *report);

#ifdef __cplusplus
}
#endif

#endif /* TSG_CONTACT_H */
