/* SPDX-License-Identifier: MIT */
/* Contact geometry: segment-to-segment distances between strut axes and
   between ties and struts (include/tsg_contact.h). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tsg_contact.h"

/* From this many struts on, the candidate pairs come from a grid (below)
   instead of all pairs; it changes the cost, never the result. */
#define CONTACT_GRID_MIN 48

static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static double clamp01(double x)
{
    return x < 0 ? 0 : x > 1 ? 1 : x;
}

/* Ericson (2005), Section 5.1.9, ClosestPtSegmentSegment, with the
   "parallel" test relative to the segments' lengths. */
double tsg_segment_distance(const double p1[3], const double q1[3], const double p2[3],
                            const double q2[3], double *s_out, double *t_out)
{
    /* below this relative size a segment counts as a point and two
       directions as parallel; it only decides which formula picks the
       closest pair, so any value near round-off serves */
    const double tiny = 1e-14;
    double d1[3], d2[3], r[3], c1[3], c2[3], a, e, f, s, t, scale2;
    int k, point1, point2;
    for (k = 0; k < 3; k++) {
        d1[k] = q1[k] - p1[k];
        d2[k] = q2[k] - p2[k];
        r[k] = p1[k] - p2[k];
    }
    a = dot3(d1, d1);
    e = dot3(d2, d2);
    f = dot3(d2, r);
    scale2 = a + e + dot3(r, r);
    point1 = a <= tiny * tiny * scale2;
    point2 = e <= tiny * tiny * scale2;
    if (point1 && point2) {
        s = t = 0;
    } else if (point1) {
        s = 0;
        t = clamp01(f / e);
    } else {
        double c = dot3(d1, r);
        if (point2) {
            t = 0;
            s = clamp01(-c / a);
        } else {
            double b = dot3(d1, d2), denom = a * e - b * b;
            /* the closest points of the two lines, clamped to the first
               segment; parallel lines (denom ~ 0): any s, take 0 */
            s = denom > tiny * a * e ? clamp01((b * f - c * e) / denom) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = clamp01(-c / a);
            } else if (t > 1) {
                t = 1;
                s = clamp01((b - c) / a);
            }
        }
    }
    for (k = 0; k < 3; k++) {
        c1[k] = p1[k] + s * d1[k];
        c2[k] = p2[k] + t * d2[k];
        c1[k] -= c2[k];
    }
    if (s_out)
        *s_out = s;
    if (t_out)
        *t_out = t;
    return sqrt(dot3(c1, c1));
}

/* Base E and top A of strut j at q (eqs. 3.6, 3.7). */
static void strut_ends(const tsg_model *m, const double *q, size_t j, double E[3], double A[3])
{
    const double *qj = q + TSG_QPS * j;
    double s[3], L = tsg_model_length(m, j);
    int k;
    tsg_strut_direction(qj[TSG_Q_EPS], qj[TSG_Q_BETA], s);
    E[0] = qj[TSG_Q_A];
    E[1] = qj[TSG_Q_B];
    E[2] = 0;
    for (k = 0; k < 3; k++)
        A[k] = E[k] + L * s[k];
}

/* The closer of a found pair (d, a, b) and the best so far, ties broken by
   the lower pair (a, b) so that the answer does not depend on the order in
   which pairs are visited. */
static void keep(double d, size_t a, size_t b, double *best, size_t *ba, size_t *bb)
{
    if (d < *best || (d == *best && (a < *ba || (a == *ba && b < *bb)))) {
        *best = d;
        *ba = a;
        *bb = b;
    }
}

/* The segments of a state: struts 0..n-1 (first node to second: base to
   top for a thesis strut), then ties; each with its two nodes (a thesis
   strut j has base node 2j and top node 2j + 1), so that members that meet
   at a node by construction are not compared. */
typedef struct {
    double p[3], r[3];
    size_t np, nr;
} segment;

static tsg_status segments(const tsg_model *m, const double *q, segment *sg)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t j, l, nodes[2];
    if (tsg_model_is_general(m)) {
        double *x = malloc((3 * tsg_model_nnodes(m) + 1) * sizeof *x);
        if (!x)
            return TSG_ENOMEM;
        tsg_model_node_positions(m, q, x);
        for (j = 0; j < n + nt; j++) {
            if (j < n)
                tsg_model_strut_nodes(m, j, nodes);
            else
                tsg_model_tie_nodes(m, j - n, nodes);
            memcpy(sg[j].p, x + 3 * nodes[0], sizeof sg[0].p);
            memcpy(sg[j].r, x + 3 * nodes[1], sizeof sg[0].r);
            sg[j].np = nodes[0], sg[j].nr = nodes[1];
        }
        free(x);
        return TSG_OK;
    }
    for (j = 0; j < n; j++) {
        strut_ends(m, q, j, sg[j].p, sg[j].r);
        sg[j].np = 2 * j, sg[j].nr = 2 * j + 1;
    }
    for (l = 0; l < nt; l++) {
        const tsg_tie *t = tsg_model_tie(m, l);
        memcpy(sg[n + l].p, t->end1 == TSG_TOP ? sg[t->strut1].r : sg[t->strut1].p, sizeof sg[0].p);
        memcpy(sg[n + l].r, t->end2 == TSG_TOP ? sg[t->strut2].r : sg[t->strut2].p, sizeof sg[0].r);
        sg[n + l].np = 2 * t->strut1 + (t->end1 == TSG_TOP);
        sg[n + l].nr = 2 * t->strut2 + (t->end2 == TSG_TOP);
    }
    return TSG_OK;
}

/* Whether segments a and b meet at a node by construction. */
static int share_node(const segment *a, const segment *b)
{
    return a->np == b->np || a->np == b->nr || a->nr == b->np || a->nr == b->nr;
}

/* Strut-strut pair (i, j), i < j, or tie-strut pair (tie l = i - n,
   strut j); members that share a node (the struts a tie ends on, struts
   joined at a node of a class-k structure) are not compared. */
static void visit(const tsg_model *m, const segment *sg, size_t i, size_t j,
                  tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m);
    if (i < n) {
        if (j < n && i != j && !share_node(sg + i, sg + j)) {
            size_t a = i < j ? i : j, b = i < j ? j : i;
            keep(tsg_segment_distance(sg[a].p, sg[a].r, sg[b].p, sg[b].r, NULL, NULL), a, b,
                 &rep->strut_distance, &rep->strut_a, &rep->strut_b);
        }
    } else if (j < n && !share_node(sg + i, sg + j)) {
        keep(tsg_segment_distance(sg[i].p, sg[i].r, sg[j].p, sg[j].r, NULL, NULL), i - n, j,
             &rep->tie_distance, &rep->tie, &rep->tie_strut);
    }
}

static void all_pairs(const tsg_model *m, const segment *sg, tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t i, j;
    for (i = 0; i < n + nt; i++)
        for (j = i < n ? i + 1 : 0; j < n; j++)
            visit(m, sg, i, j, rep);
}

/* One cell membership of the grid: the cell's key and the segment. */
typedef struct {
    uint64_t key;
    size_t seg;
} member;

static int member_cmp(const void *x, const void *y)
{
    const member *a = x, *b = y;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return (a->seg > b->seg) - (a->seg < b->seg);
}

/* The grid: every segment's bounding box, grown by c/2 on each side, goes
   into the cubic cells of side h it meets (at most 8, since h is at least
   the largest grown box); two segments closer than c share a cell.  Every
   pair sharing a cell is measured.  If the least distances found are both
   within c they are the least of all pairs; otherwise (or when the box is
   too large to number its cells, or out of memory) every pair is measured.
   c is the longest strut.  Returns 0 if it fell back to all pairs. */
static int grid_pairs(const tsg_model *m, const segment *sg, tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m), ns = n + tsg_model_nties(m);
    double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
    const double c = tsg_model_longest(m);
    double e = 0, h;
    size_t i, k, nm = 0, a, b;
    member *mb;
    for (i = 0; i < ns; i++)
        for (k = 0; k < 3; k++) {
            double mn = fmin(sg[i].p[k], sg[i].r[k]), mx = fmax(sg[i].p[k], sg[i].r[k]);
            lo[k] = fmin(lo[k], mn);
            hi[k] = fmax(hi[k], mx);
            e = fmax(e, mx - mn);
        }
    h = e + c;
    for (k = 0; k < 3; k++)
        if (!(h > 0) || !isfinite(lo[k]) || !isfinite(hi[k]) ||
            (hi[k] - lo[k] + c) / h >= (double)(1u << 20))
            return 0; /* cells numbered in 20 bits per axis */
                      /* the cells of segment i's grown box: [min - lo, max - lo + c] once
       shifted by lo - c/2 */
#define CELL_RANGE(i, k, c0, c1)                                                                   \
    do {                                                                                           \
        c0 = (uint64_t)((fmin(sg[i].p[k], sg[i].r[k]) - lo[k]) / h);                               \
        c1 = (uint64_t)((fmax(sg[i].p[k], sg[i].r[k]) - lo[k] + c) / h);                           \
    } while (0)
    for (i = 0; i < ns; i++) {
        size_t cells = 1;
        for (k = 0; k < 3; k++) {
            uint64_t c0, c1;
            CELL_RANGE(i, k, c0, c1);
            cells *= (size_t)(c1 - c0 + 1);
        }
        nm += cells;
    }
    mb = malloc(nm * sizeof *mb);
    if (!mb)
        return 0;
    nm = 0;
    for (i = 0; i < ns; i++) {
        uint64_t c0[3], c1[3], x, y, z;
        for (k = 0; k < 3; k++)
            CELL_RANGE(i, k, c0[k], c1[k]);
        for (x = c0[0]; x <= c1[0]; x++)
            for (y = c0[1]; y <= c1[1]; y++)
                for (z = c0[2]; z <= c1[2]; z++) {
                    mb[nm].key = (x << 42) | (y << 21) | z;
                    mb[nm++].seg = i;
                }
    }
#undef CELL_RANGE
    qsort(mb, nm, sizeof *mb, member_cmp);
    for (a = 0; a < nm; a = b) {
        size_t u, v;
        for (b = a + 1; b < nm && mb[b].key == mb[a].key; b++)
            ;
        for (u = a; u < b; u++)
            for (v = u + 1; v < b; v++) {
                /* members of a cell are sorted by segment: struts first */
                size_t si = mb[u].seg, sj = mb[v].seg;
                if (sj < n)
                    visit(m, sg, si, sj, rep); /* two struts */
                else if (si < n)
                    visit(m, sg, sj, si, rep); /* a tie and a strut */
            }
    }
    free(mb);
    /* from CONTACT_GRID_MIN struts on, every tie has struts it does not end
       on, so both least distances exist */
    return rep->strut_distance <= c && (tsg_model_nties(m) == 0 || rep->tie_distance <= c);
}

tsg_status tsg_contact_check(const tsg_model *m, const double *q, double radius,
                             tsg_contact_report *rep)
{
    size_t n, nt;
    segment local[2 * CONTACT_GRID_MIN], *sg;
    if (!m || !q || !rep || !(radius >= 0) || !isfinite(radius))
        return TSG_EINVAL;
    memset(rep, 0, sizeof *rep);
    rep->strut_distance = INFINITY;
    rep->tie_distance = INFINITY;
    n = tsg_model_nstruts(m);
    nt = tsg_model_nties(m);
    sg = n + nt <= sizeof local / sizeof local[0] ? local : malloc((n + nt) * sizeof *sg);
    if (!sg)
        return TSG_ENOMEM;
    if (segments(m, q, sg) != TSG_OK) {
        if (sg != local)
            free(sg);
        return TSG_ENOMEM;
    }
    if (n < CONTACT_GRID_MIN || !grid_pairs(m, sg, rep)) {
        memset(rep, 0, sizeof *rep);
        rep->strut_distance = INFINITY;
        rep->tie_distance = INFINITY;
        all_pairs(m, sg, rep);
    }
    if (sg != local)
        free(sg);
    rep->struts_touch = rep->strut_distance < 2 * radius;
    rep->tie_through = rep->tie_distance < radius;
    rep->touching = rep->struts_touch || rep->tie_through;
    return TSG_OK;
}
