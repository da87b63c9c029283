/* SPDX-License-Identifier: MIT */
/* Contact geometry: segment-to-segment distances between strut axes and
   between ties and struts (include/tsg_contact.h). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tsg_contact.h"

/* From this many struts on, the candidate pairs come from a tree of
   bounding capsules (below) instead of all pairs; it changes the cost,
   never the result. */
#define CONTACT_TREE_MIN 48

static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* The larger and the smaller of two numbers, without fmax's and fmin's
   treatment of NaN (the tree meets finite numbers only). */
static double max2(double x, double y)
{
    return x > y ? x : y;
}

static double min2(double x, double y)
{
    return x < y ? x : y;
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

/* The segments of a structure of nodes and members at node positions x. */
static void node_segments(const tsg_model *m, const double *x, segment *sg)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t j, nodes[2];
    for (j = 0; j < n + nt; j++) {
        if (j < n)
            tsg_model_strut_nodes(m, j, nodes);
        else
            tsg_model_tie_nodes(m, j - n, nodes);
        memcpy(sg[j].p, x + 3 * nodes[0], sizeof sg[0].p);
        memcpy(sg[j].r, x + 3 * nodes[1], sizeof sg[0].r);
        sg[j].np = nodes[0], sg[j].nr = nodes[1];
    }
}

static tsg_status segments(const tsg_model *m, const double *q, segment *sg)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t j, l;
    if (tsg_model_is_general(m)) {
        double *x = malloc((3 * tsg_model_nnodes(m) + 1) * sizeof *x);
        if (!x)
            return TSG_ENOMEM;
        tsg_model_node_positions(m, q, x);
        node_segments(m, x, sg);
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

/* ------------------------------------------------- the bounding tree

   Large structures: a binary tree of capsules over the struts and another
   over the ties, each node a segment (its core) and a radius such that
   every segment below the node lies within that distance of the core.
   The segments of two nodes are at least the gap between the two
   capsules' projections on any unit vector apart, so a pair of nodes
   whose gap exceeds the least distance found so far holds no closer pair
   and is skipped; every pair not skipped is measured by visit(), as
   all_pairs() measures it.  The least distances and their pairs are
   therefore all_pairs()'s, bit for bit.

   Why not a uniform grid: in a prism of n struts on a ring of fixed radius
   (scripts/bench_scale.c) the struts are 2 pi R / n apart and each is
   about R long, so any grid whose cells separate neighbours puts a strut in
   O(n) cells and the grid costs O(n^2); a capsule of k neighbouring, nearly
   parallel struts is as thin as they are far apart, and the tree prunes.
   Cost: building the trees, O(n log n) (a median split per level); the
   search visits, per node, the nodes within a few of its widths: O(n log n)
   pairs of nodes for structures whose parts are local or nearly parallel
   to their neighbours, O(n^2) at worst (every segment through one point). */

/* Segments per leaf (a cost, not a result). */
#ifndef TREE_LEAF
#define TREE_LEAF 4
#endif

typedef struct {
    double c0[3], c1[3]; /* the core, from c0 to c1 */
    double rho;          /* every segment below lies within rho of the core */
    size_t lo, hi;       /* its segments: idx[lo..hi) */
    size_t left, right;  /* its children; 0 for a leaf (node 0 is a root) */
} tnode;

typedef struct {
    const tsg_model *m;
    const segment *sg;
    size_t *idx;   /* segment indices, each node's contiguous */
    double *mid;   /* 3 per segment: its midpoint */
    tnode *nd;     /* the nodes */
    size_t nnd;    /* nodes in use */
    double margin; /* round-off allowance (tsg_contact_check) */
    tsg_contact_report *rep;
} tree;

/* The capsule of idx[lo..hi): the core from the mean of the segments'
   first ends to the mean of their second ends, each segment turned to
   point along the longest one; rho the largest distance of an end from the
   core (a capsule is convex: both ends inside, the whole segment inside),
   grown by the round-off allowance. */
static void capsule(const tree *t, tnode *nd)
{
    const segment *sg = t->sg;
    double ref[3] = { 0, 0, 0 }, best = -1, rho = 0, w = 1.0 / (double)(nd->hi - nd->lo);
    size_t i;
    int k;
    for (i = nd->lo; i < nd->hi; i++) {
        const segment *s = sg + t->idx[i];
        double d[3], l2;
        for (k = 0; k < 3; k++)
            d[k] = s->r[k] - s->p[k];
        l2 = dot3(d, d);
        if (l2 > best) {
            best = l2;
            memcpy(ref, d, sizeof ref);
        }
    }
    memset(nd->c0, 0, sizeof nd->c0);
    memset(nd->c1, 0, sizeof nd->c1);
    for (i = nd->lo; i < nd->hi; i++) {
        const segment *s = sg + t->idx[i];
        double d[3];
        int flip;
        for (k = 0; k < 3; k++)
            d[k] = s->r[k] - s->p[k];
        flip = dot3(d, ref) < 0;
        for (k = 0; k < 3; k++) {
            nd->c0[k] += w * (flip ? s->r[k] : s->p[k]);
            nd->c1[k] += w * (flip ? s->p[k] : s->r[k]);
        }
    }
    for (i = nd->lo; i < nd->hi; i++) {
        const segment *s = sg + t->idx[i];
        rho = max2(rho, tsg_segment_distance(s->p, s->p, nd->c0, nd->c1, NULL, NULL));
        rho = max2(rho, tsg_segment_distance(s->r, s->r, nd->c0, nd->c1, NULL, NULL));
    }
    nd->rho = rho + t->margin;
}

/* Orders idx[lo..hi) so that the entry at k has the k-th smallest midpoint
   coordinate `axis`, none before it a larger one and none after it a
   smaller one (Hoare's selection, the middle entry as pivot). */
static void select_kth(const tree *t, size_t lo, size_t hi, size_t k, int axis)
{
    size_t *ix = t->idx;
#define KEY(i) t->mid[3 * ix[i] + (size_t)axis]
    while (hi - lo > 1) {
        const double piv = KEY(lo + (hi - lo) / 2);
        size_t i = lo, j = hi - 1;
        for (;;) {
            while (KEY(i) < piv)
                i++;
            while (KEY(j) > piv)
                j--;
            if (i >= j)
                break;
            {
                size_t s = ix[i];
                ix[i] = ix[j];
                ix[j] = s;
            }
            i++;
            j--;
        }
        if (i == j) { /* ix[i] == piv, none before larger, none after smaller */
            if (k == i)
                break;
            if (k < i)
                hi = i;
            else
                lo = i + 1;
        } else { /* j < i: ix[lo..j] <= piv <= ix[i..hi), any between == piv */
            if (k <= j)
                hi = j + 1;
            else if (k >= i)
                lo = i;
            else
                break;
        }
    }
#undef KEY
}

/* The node over idx[lo..hi) and its subtree: above TREE_LEAF segments,
   split at the median of the midpoints along the axis where they spread
   most.  Returns the node's index. */
static size_t build(tree *t, size_t lo, size_t hi)
{
    const size_t me = t->nnd++;
    t->nd[me].lo = lo, t->nd[me].hi = hi;
    capsule(t, t->nd + me);
    t->nd[me].left = t->nd[me].right = 0;
    if (hi - lo > TREE_LEAF) {
        double a[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, b[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
        const size_t half = lo + (hi - lo) / 2;
        size_t i, l;
        int k, axis = 0;
        for (i = lo; i < hi; i++)
            for (k = 0; k < 3; k++) {
                a[k] = min2(a[k], t->mid[3 * t->idx[i] + (size_t)k]);
                b[k] = max2(b[k], t->mid[3 * t->idx[i] + (size_t)k]);
            }
        for (k = 1; k < 3; k++)
            if (b[k] - a[k] > b[axis] - a[axis])
                axis = k;
        select_kth(t, lo, hi, half, axis);
        l = build(t, lo, half);
        t->nd[me].left = l;
        l = build(t, half, hi);
        t->nd[me].right = l;
    }
    return me;
}

/* The gap between the projections of capsules a and b on u (|u| = 1):
   no point of one is closer than that to a point of the other. */
static double gap_along(const tnode *a, const tnode *b, const double u[3])
{
    const double a0 = dot3(a->c0, u), a1 = dot3(a->c1, u), b0 = dot3(b->c0, u), b1 = dot3(b->c1, u);
    const double alo = min2(a0, a1) - a->rho, ahi = max2(a0, a1) + a->rho;
    const double blo = min2(b0, b1) - b->rho, bhi = max2(b0, b1) + b->rho;
    return max2(blo - ahi, alo - bhi);
}

/* A lower bound of the distance between any segment of node a and any of
   node b: the largest gap along four directions, the common normal of the
   cores, the line between their middles, and that line less its component
   along either core (the normal between parallel cores).  Each is a valid
   bound whatever the direction, so round-off in the directions costs
   sharpness only. */
static double lower_bound(const tnode *a, const tnode *b)
{
    double da[3], db[3], w[3], u[3], g = -HUGE_VAL, l;
    int k, c;
    for (k = 0; k < 3; k++) {
        da[k] = a->c1[k] - a->c0[k];
        db[k] = b->c1[k] - b->c0[k];
        w[k] = 0.5 * (b->c0[k] + b->c1[k] - a->c0[k] - a->c1[k]);
    }
    for (c = 0; c < 4; c++) {
        if (c == 0) { /* the common normal */
            u[0] = da[1] * db[2] - da[2] * db[1];
            u[1] = da[2] * db[0] - da[0] * db[2];
            u[2] = da[0] * db[1] - da[1] * db[0];
        } else { /* w, then w less its component along a's core, b's */
            const double *d = c == 2 ? da : db;
            const double dd = dot3(d, d);
            if (c > 1 && !(dd > 0))
                continue;
            l = c > 1 ? dot3(w, d) / dd : 0;
            for (k = 0; k < 3; k++)
                u[k] = w[k] - l * d[k];
        }
        l = sqrt(dot3(u, u));
        if (!(l > 0))
            continue;
        for (k = 0; k < 3; k++)
            u[k] /= l;
        g = max2(g, gap_along(a, b, u));
    }
    return g;
}

/* Every pair within leaf a (self) or between leaves a and b: visit()'s
   order of arguments, the strut or the tie first. */
static void leaf_pairs(const tree *t, const tnode *a, const tnode *b)
{
    size_t u, v;
    if (!b) {
        for (u = a->lo; u < a->hi; u++)
            for (v = u + 1; v < a->hi; v++)
                visit(t->m, t->sg, t->idx[u], t->idx[v], t->rep);
        return;
    }
    for (u = a->lo; u < a->hi; u++)
        for (v = b->lo; v < b->hi; v++)
            visit(t->m, t->sg, t->idx[u], t->idx[v], t->rep);
}

/* The pairs between nodes a and b (a of the tie tree when `ties`, then
   b of the strut tree) that may be closer than the best so far; lb is
   lower_bound(a, b). */
static void cross(const tree *t, size_t a, size_t b, double lb, int ties)
{
    const tnode *na = t->nd + a, *nb = t->nd + b;
    const double *best = ties ? &t->rep->tie_distance : &t->rep->strut_distance;
    size_t x[2], y[2];
    double l0, l1;
    if (lb > *best + t->margin)
        return;
    if (!na->left && !nb->left) {
        leaf_pairs(t, na, nb);
        return;
    }
    /* split the wider node (the one that has children) */
    if (!nb->left || (na->left && na->rho >= nb->rho)) {
        x[0] = na->left, x[1] = na->right, y[0] = y[1] = b;
    } else {
        x[0] = x[1] = a, y[0] = nb->left, y[1] = nb->right;
    }
    /* the nearer pair first: it lowers the best sooner */
    l0 = lower_bound(t->nd + x[0], t->nd + y[0]);
    l1 = lower_bound(t->nd + x[1], t->nd + y[1]);
    if (l1 < l0) {
        cross(t, x[1], y[1], l1, ties);
        cross(t, x[0], y[0], l0, ties);
    } else {
        cross(t, x[0], y[0], l0, ties);
        cross(t, x[1], y[1], l1, ties);
    }
}

/* Every pair of struts below node a that may be closer than the best. */
static void self(const tree *t, size_t a)
{
    const tnode *na = t->nd + a;
    if (!na->left) {
        leaf_pairs(t, na, NULL);
        return;
    }
    self(t, na->left);
    self(t, na->right);
    cross(t, na->left, na->right, lower_bound(t->nd + na->left, t->nd + na->right), 0);
}

/* The least distances through the trees.  Returns 0 (nothing done) when
   out of memory. */
static int tree_pairs(const tsg_model *m, const segment *sg, double margin, tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m), ns = n + tsg_model_nties(m);
    tree t;
    size_t i, ts = 0;
    int k;
    memset(&t, 0, sizeof t);
    t.m = m, t.sg = sg, t.margin = margin, t.rep = rep;
    t.idx = malloc(ns * sizeof *t.idx);
    t.mid = malloc(3 * ns * sizeof *t.mid);
    t.nd = malloc(2 * ns * sizeof *t.nd);
    if (!t.idx || !t.mid || !t.nd) {
        free(t.idx), free(t.mid), free(t.nd);
        return 0;
    }
    for (i = 0; i < ns; i++) {
        t.idx[i] = i;
        for (k = 0; k < 3; k++)
            t.mid[3 * i + (size_t)k] = 0.5 * (sg[i].p[k] + sg[i].r[k]);
    }
    (void)build(&t, 0, n); /* node 0: the struts */
    if (ns > n)
        ts = build(&t, n, ns); /* the ties */
    self(&t, 0);
    if (ns > n)
        cross(&t, ts, 0, lower_bound(t.nd + ts, t.nd), 1);
    free(t.idx), free(t.mid), free(t.nd);
    return 1;
}

/* The contact check of segments sg (n struts, then the ties), into *rep. */
static tsg_status check_segments(const tsg_model *m, const segment *sg, double radius,
                                 tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m), ns = n + tsg_model_nties(m);
    double scale = 0;
    size_t i;
    int k;
    memset(rep, 0, sizeof *rep);
    rep->strut_distance = INFINITY;
    rep->tie_distance = INFINITY;
    for (i = 0; i < ns; i++)
        for (k = 0; k < 3; k++)
            scale = max2(scale, max2(fabs(sg[i].p[k]), fabs(sg[i].r[k])));
    /* The tree's round-off allowance: a distance, a projection or a mean
       of end points is computed to a few units of round-off of the largest
       coordinate; 64 of them bound the error of the capsules' gaps and of
       the measured distances together, so that no pair the tree skips can
       come out at or below the best (a smaller allowance would risk it, a
       larger one costs time only).  A coordinate that is not finite (no
       gap can be trusted) takes every pair. */
    if (n < CONTACT_TREE_MIN || !isfinite(scale) ||
        !tree_pairs(m, sg, 64 * DBL_EPSILON * scale, rep)) {
        memset(rep, 0, sizeof *rep);
        rep->strut_distance = INFINITY;
        rep->tie_distance = INFINITY;
        all_pairs(m, sg, rep);
    }
    rep->struts_touch = rep->strut_distance < 2 * radius;
    rep->tie_through = rep->tie_distance < radius;
    rep->touching = rep->struts_touch || rep->tie_through;
    return TSG_OK;
}

tsg_status tsg_contact_check(const tsg_model *m, const double *q, double radius,
                             tsg_contact_report *rep)
{
    size_t n, nt;
    segment local[2 * CONTACT_TREE_MIN], *sg;
    tsg_status st;
    if (!m || !q || !rep || !(radius >= 0) || !isfinite(radius))
        return TSG_EINVAL;
    n = tsg_model_nstruts(m);
    nt = tsg_model_nties(m);
    sg = n + nt <= sizeof local / sizeof local[0] ? local : malloc((n + nt) * sizeof *sg);
    if (!sg)
        return TSG_ENOMEM;
    st = segments(m, q, sg);
    if (st == TSG_OK)
        st = check_segments(m, sg, radius, rep);
    if (sg != local)
        free(sg);
    return st;
}

tsg_status tsg_contact_check_nodes(const tsg_model *m, const double *x, double radius,
                                   tsg_contact_report *rep)
{
    size_t n, nt;
    segment local[2 * CONTACT_TREE_MIN], *sg;
    tsg_status st;
    if (!m || !x || !rep || !(radius >= 0) || !isfinite(radius) || !tsg_model_is_general(m))
        return TSG_EINVAL;
    n = tsg_model_nstruts(m);
    nt = tsg_model_nties(m);
    sg = n + nt <= sizeof local / sizeof local[0] ? local : malloc((n + nt) * sizeof *sg);
    if (!sg)
        return TSG_ENOMEM;
    node_segments(m, x, sg);
    st = check_segments(m, sg, radius, rep);
    if (sg != local)
        free(sg);
    return st;
}
