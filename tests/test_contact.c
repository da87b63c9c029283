/* SPDX-License-Identifier: MIT */
/* tsg_segment_distance and tsg_contact_check against distances computed by
   hand (each case says how). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "tsg.h"
#include "tsg_contact.h"
#include "core/model_impl.h" /* tsg_model_end_point */
#include "grid_nodes.h"

/* Exact in binary floating point or to round-off of a few operations. */
#define ROUNDOFF 1e-14

static void segments(void)
{
    double s, t, d;
    {
        /* the x axis from 0 to 1, and the line x = 0.5, z = 2 along y from -1
           to 1: the common perpendicular is the z axis at x = 0.5, length 2 */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 0.5, -1, 2 }, q2[3] = { 0.5, 1, 2 };
        d = tsg_segment_distance(p1, q1, p2, q2, &s, &t);
        test_abs(d, 2, ROUNDOFF, "skew segments, perpendicular 2 between interiors (hand)");
        test_abs(s, 0.5, ROUNDOFF, "skew segments: s at the middle of the first");
        test_abs(t, 0.5, ROUNDOFF, "skew segments: t at the middle of the second");
    }
    {
        /* the lines cross above the first segment's end: the closest points
           are its end (1, 0, 0) and (2, 1, 0) on the second: sqrt(2) */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 2, 1, 0 }, q2[3] = { 2, 1, 1 };
        d = tsg_segment_distance(p1, q1, p2, q2, &s, &t);
        test_abs(d, sqrt(2), ROUNDOFF, "skew segments, closest at end points: sqrt 2 (hand)");
        test_abs(s, 1, ROUNDOFF, "  s = 1 (the end of the first)");
        test_abs(t, 0, ROUNDOFF, "  t = 0 (the start of the second)");
    }
    {
        /* the second segment is (u, 1 + u, 1), u in [0, 1]; its squared
           distance from (x, 0, 0) is (x - u)^2 + (1 + u)^2 + 1 >= 2, equal at
           x = u = 0: sqrt 2, with the second clamped at its start */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 0, 1, 1 }, q2[3] = { 1, 2, 1 };
        d = tsg_segment_distance(p1, q1, p2, q2, NULL, NULL);
        test_abs(d, sqrt(2), ROUNDOFF,
                 "skew segments, the second clamped at its start: "
                 "sqrt 2 (hand)");
    }
    {
        /* parallel, overlapping in x: distance 3 */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 0.5, 3, 0 }, q2[3] = { 2, 3, 0 };
        d = tsg_segment_distance(p1, q1, p2, q2, NULL, NULL);
        test_abs(d, 3, ROUNDOFF, "parallel segments overlapping in x, 3 apart (hand)");
    }
    {
        /* parallel, not overlapping: from (1, 0, 0) to (2, 1, 0) */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 2, 1, 0 }, q2[3] = { 3, 1, 0 };
        d = tsg_segment_distance(p1, q1, p2, q2, NULL, NULL);
        test_abs(d, sqrt(2), ROUNDOFF, "parallel segments end to end: sqrt 2 (hand)");
    }
    {
        /* antiparallel collinear and overlapping: touching */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 0, 0 };
        const double p2[3] = { 1.5, 0, 0 }, q2[3] = { 0.5, 0, 0 };
        d = tsg_segment_distance(p1, q1, p2, q2, NULL, NULL);
        test_abs(d, 0, ROUNDOFF, "collinear overlapping segments touch (hand)");
    }
    {
        /* crossing at (0.25, 0.25, 0.25) of both */
        const double p1[3] = { 0, 0, 0 }, q1[3] = { 1, 1, 1 };
        const double p2[3] = { 0.5, 0, 0.5 }, q2[3] = { 0, 0.5, 0 };
        d = tsg_segment_distance(p1, q1, p2, q2, &s, &t);
        test_abs(d, 0, ROUNDOFF, "crossing segments touch (hand)");
        test_abs(s, 0.25, ROUNDOFF, "  at s = 1/4");
        test_abs(t, 0.5, ROUNDOFF, "  at t = 1/2");
    }
    {
        /* a point and a segment: (0, 3, 4) from the x axis segment: 5 */
        const double p1[3] = { 0.5, 3, 4 }, p2[3] = { 0, 0, 0 }, q2[3] = { 1, 0, 0 };
        d = tsg_segment_distance(p1, p1, p2, q2, NULL, NULL);
        test_abs(d, 5, ROUNDOFF, "a point 3-4-5 from a segment (hand)");
        d = tsg_segment_distance(p1, p1, p1, p1, NULL, NULL);
        test_abs(d, 0, 0, "a point and itself");
    }
}

/* A model of n struts of length 1, no loads. */
static tsg_model *struts(size_t n)
{
    tsg_model *m = tsg_model_alloc(n);
    size_t j;
    for (j = 0; j < n; j++)
        tsg_model_set_length(m, j, 1);
    return m;
}

static void add_tie(tsg_model *m, size_t s1, tsg_end e1, size_t s2, tsg_end e2)
{
    tsg_tie t = { "X", s1, e1, s2, e2, 1, 0.1, TSG_TIE_SPRING };
    snprintf(t.name, sizeof t.name, "X%zu", tsg_model_nties(m) + 1);
    tsg_model_add_tie(m, &t);
}

static void check(void)
{
    tsg_contact_report r;
    /* Strut 1 vertical at the origin, (0,0,0)-(0,0,1).  Strut 2 at
       (0.3, -0.5) with eps = -pi/4: s = (0, sin pi/4, cos pi/4), so it lies
       in the plane x = 0.3 and crosses y = 0 at z = 0.5: 0.3 from strut 1.
       Strut 3 the mirror image at (-0.3, 0.5), eps = pi/4: 0.3 from strut 1
       and 0.6 from strut 2 (both cross y = 0 at z = 0.5).  Tie A2-A3 joins
       (0.3, 0.2071, 0.7071) and (-0.3, -0.2071, 0.7071): its middle
       (0, 0, 0.7071) is on strut 1's axis. */
    tsg_model *m = struts(3);
    const double q[12] = { 0, 0, 0, 0, 0.3, -0.5, -M_PI / 4, 0, -0.3, 0.5, M_PI / 4, 0 };
    add_tie(m, 1, TSG_TOP, 2, TSG_TOP);
    test_int(tsg_contact_check(m, q, 0.14, &r), TSG_OK, "contact check runs");
    test_abs(r.strut_distance, 0.3, ROUNDOFF, "closest struts 0.3 apart (hand)");
    test_int((long)r.strut_a, 0, "  strut pair: 1 (0-based 0) ...");
    test_int((long)r.strut_b, 1, "  ... and 2 (0-based 1), the first of two equal pairs");
    test_abs(r.tie_distance, 0, ROUNDOFF, "tie A2-A3 passes through strut 1's axis (hand)");
    test_int((long)r.tie, 0, "  the tie");
    test_int((long)r.tie_strut, 0, "  strut 1 (its own struts 2, 3 are not compared)");
    test_int(r.struts_touch, 0, "radius 0.14: struts 0.3 apart do not touch (0.3 >= 2 x 0.14)");
    test_int(r.tie_through, 1, "radius 0.14: the tie passes through strut 1");
    test_int(r.touching, 1, "radius 0.14: touching");
    tsg_contact_check(m, q, 0.16, &r);
    test_int(r.struts_touch, 1, "radius 0.16: struts 0.3 apart touch (0.3 < 2 x 0.16)");
    test_int(tsg_contact_check(m, q, -1, &r), TSG_EINVAL, "a negative radius is rejected");
    test_int(tsg_contact_check(m, q, NAN, &r), TSG_EINVAL, "a NaN radius is rejected");
    tsg_model_free(m);

    /* Two parallel vertical struts 0.5 apart and a tie between their tops:
       the tie meets only its own struts, so there is no tie-strut pair. */
    m = struts(2);
    {
        const double q2[8] = { 0, 0, 0, 0, 0.5, 0, 0, 0 };
        add_tie(m, 0, TSG_TOP, 1, TSG_TOP);
        tsg_contact_check(m, q2, 0.01, &r);
        test_abs(r.strut_distance, 0.5, ROUNDOFF, "parallel vertical struts 0.5 apart (hand)");
        test_int(isinf(r.tie_distance), 1,
                 "a tie between the two struts' tops: no other strut "
                 "(INFINITY)");
        test_int(r.touching, 0, "  nothing touches");
    }
    tsg_model_free(m);

    /* One strut: no pair at all. */
    m = struts(1);
    {
        const double q1[4] = { 0, 0, 0.3, 0.2 };
        tsg_contact_check(m, q1, 0.01, &r);
        test_int(isinf(r.strut_distance) && isinf(r.tie_distance), 1,
                 "one strut, no ties: both distances INFINITY");
    }
    tsg_model_free(m);
}

/* The same state written as nodes and members (node 2j the base of strut j,
   2j + 1 its top, the ties between the same ends; tsg_model_new): the
   general model's contact check takes its segments from the node
   positions, which the chart's angles reproduce to round-off, and must
   report the thesis model's distances (to 1e-12 of the ring's radius) and,
   in a disturbed state, where every distance differs, the same pairs. */
static void general_twin(const tsg_model *m, const double *q, const tsg_contact_report *thesis,
                         int disturbed)
{
    const size_t n = tsg_model_nstruts(m);
    tsg_model *g = tsg_model_new();
    double *qg = NULL, scale = 0;
    size_t j, l;
    tsg_contact_report r;
    for (j = 0; j < n && g; j++) {
        double E[3], A[3];
        tsg_model_end_point(m, q, j, TSG_BASE, E);
        tsg_model_end_point(m, q, j, TSG_TOP, A);
        tsg_model_add_node(g, E, NULL);
        tsg_model_add_node(g, A, NULL);
        tsg_model_support(g, 2 * j, TSG_SUPPORT_Z);
        tsg_model_add_strut_nodes(g, 2 * j, 2 * j + 1, 0, NULL);
        scale = fmax(scale, hypot(E[0], E[1]));
    }
    for (l = 0; g && l < tsg_model_nties(m); l++) {
        const tsg_tie *t = tsg_model_tie(m, l);
        tsg_model_add_tie_nodes(g, 2 * t->strut1 + (t->end1 == TSG_TOP),
                                2 * t->strut2 + (t->end2 == TSG_TOP), t->k, t->free_length, t->kind,
                                t->name, NULL);
    }
    if (!g || tsg_model_finalise(g, NULL, 0) != TSG_OK ||
        !(qg = malloc(tsg_model_nq(g) * sizeof *qg)) || tsg_model_start_state(g, qg) != TSG_OK ||
        tsg_contact_check(g, qg, 1, &r) != TSG_OK) {
        test_int(0, 1, "n = %zu as nodes: the model and its contact check", n);
    } else {
        test_abs(r.strut_distance, thesis->strut_distance, 1e-12 * scale,
                 "n = %zu%s as nodes: least strut distance = the thesis model's", n,
                 disturbed ? " disturbed" : "");
        test_abs(r.tie_distance, thesis->tie_distance, 1e-12 * scale,
                 "n = %zu%s as nodes: least tie distance = the thesis model's", n,
                 disturbed ? " disturbed" : "");
        if (disturbed) {
            test_int((long)(r.strut_a * 100000 + r.strut_b),
                     (long)(thesis->strut_a * 100000 + thesis->strut_b),
                     "n = %zu disturbed as nodes: the same closest struts", n);
            test_int((long)(r.tie * 100000 + r.tie_strut),
                     (long)(thesis->tie * 100000 + thesis->tie_strut),
                     "n = %zu disturbed as nodes: the same tie and strut", n);
        }
    }
    free(qg);
    tsg_model_free(g);
}

/* Large structures take their candidate pairs from a grid: the same report
   as measuring every pair (computed here with tsg_segment_distance), on
   prisms from 48 to 400 struts in Yin-like and in randomly disturbed
   states (seeded: rand_r). */
static void grid(void)
{
    static const size_t sizes[] = { 48, 60, 200, 400 };
    size_t si;
    unsigned seed = 20261213;
    for (si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        const size_t n = sizes[si];
        tsg_prism pr = { n, 100, 0.5, 35, 0.3, 52, 1, 80 };
        tsg_model *m = NULL;
        double *q = malloc(4 * n * sizeof *q), best = INFINITY, tbest = INFINITY;
        double R = 52 / (2 * sin(M_PI / (double)n));
        size_t j, i, l, ba = 0, bb = 0, tl = 0, ts = 0;
        int pass;
        tsg_contact_report r;
        if (!q || tsg_model_from_prism(&pr, &m) != TSG_OK) {
            test_int(0, 1, "prism of %zu struts", n);
            free(q);
            continue;
        }
        for (pass = 0; pass < 2; pass++) {
            /* bases on a circle of radius R (the bottom ties near their free
               length); pass 1 disturbs every coordinate */
            for (j = 0; j < n; j++) {
                double th = 2 * M_PI * (double)j / (double)n;
                double d = pass ? 1.0 : 0.0;
                q[4 * j] = R * cos(th) + d * 20 * ((double)rand_r(&seed) / RAND_MAX - 0.5);
                q[4 * j + 1] = R * sin(th) + d * 20 * ((double)rand_r(&seed) / RAND_MAX - 0.5);
                q[4 * j + 2] = 0.3 + d * ((double)rand_r(&seed) / RAND_MAX - 0.5);
                q[4 * j + 3] = -0.6 + d * ((double)rand_r(&seed) / RAND_MAX - 0.5);
            }
            best = tbest = INFINITY;
            for (i = 0; i < n; i++) {
                double Ei[3], Ai[3];
                tsg_model_end_point(m, q, i, TSG_BASE, Ei);
                tsg_model_end_point(m, q, i, TSG_TOP, Ai);
                for (j = i + 1; j < n; j++) {
                    double Ej[3], Aj[3], d;
                    tsg_model_end_point(m, q, j, TSG_BASE, Ej);
                    tsg_model_end_point(m, q, j, TSG_TOP, Aj);
                    d = tsg_segment_distance(Ei, Ai, Ej, Aj, NULL, NULL);
                    if (d < best)
                        best = d, ba = i, bb = j;
                }
            }
            for (l = 0; l < tsg_model_nties(m); l++) {
                const tsg_tie *t = tsg_model_tie(m, l);
                double P[3], Q[3];
                tsg_model_end_point(m, q, t->strut1, t->end1, P);
                tsg_model_end_point(m, q, t->strut2, t->end2, Q);
                for (j = 0; j < n; j++) {
                    double Ej[3], Aj[3], d;
                    if (j == t->strut1 || j == t->strut2)
                        continue;
                    tsg_model_end_point(m, q, j, TSG_BASE, Ej);
                    tsg_model_end_point(m, q, j, TSG_TOP, Aj);
                    d = tsg_segment_distance(P, Q, Ej, Aj, NULL, NULL);
                    if (d < tbest)
                        tbest = d, tl = l, ts = j;
                }
            }
            test_int(tsg_contact_check(m, q, 1, &r), TSG_OK, "n = %zu%s: contact check", n,
                     pass ? " disturbed" : "");
            /* the same segment pair through the same function: bit for bit */
            test_abs(r.strut_distance, best, 0, "n = %zu%s: least strut distance = all pairs'", n,
                     pass ? " disturbed" : "");
            test_int((long)(r.strut_a * 100000 + r.strut_b), (long)(ba * 100000 + bb),
                     "n = %zu%s: the same closest struts", n, pass ? " disturbed" : "");
            test_abs(r.tie_distance, tbest, 0, "n = %zu%s: least tie distance = all pairs'", n,
                     pass ? " disturbed" : "");
            test_int((long)(r.tie * 100000 + r.tie_strut), (long)(tl * 100000 + ts),
                     "n = %zu%s: the same tie and strut", n, pass ? " disturbed" : "");
            general_twin(m, q, &r, pass);
        }
        tsg_model_free(m);
        free(q);
    }
}

/* Every pair of a structure of nodes and members at node positions x,
   measured here with tsg_segment_distance (struts i < j, then each tie
   against each strut; members on a common node skipped), the lowest pair
   kept among equal distances: the reference of the tree's search. */
static void all_pairs_nodes(const tsg_model *g, const double *x, tsg_contact_report *r)
{
    const size_t n = tsg_model_nstruts(g), nt = tsg_model_nties(g);
    size_t i, j, a[2], b[2];
    r->strut_distance = r->tie_distance = INFINITY;
    r->strut_a = r->strut_b = r->tie = r->tie_strut = 0;
    for (i = 0; i < n + nt; i++) {
        if (i < n)
            tsg_model_strut_nodes(g, i, a);
        else
            tsg_model_tie_nodes(g, i - n, a);
        for (j = i < n ? i + 1 : 0; j < n; j++) {
            double d;
            tsg_model_strut_nodes(g, j, b);
            if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
                continue;
            d = tsg_segment_distance(x + 3 * a[0], x + 3 * a[1], x + 3 * b[0], x + 3 * b[1], NULL,
                                     NULL);
            if (i < n && d < r->strut_distance)
                r->strut_distance = d, r->strut_a = i, r->strut_b = j;
            else if (i >= n && d < r->tie_distance)
                r->tie_distance = d, r->tie = i - n, r->tie_strut = j;
        }
    }
}

/* tsg_contact_check (from the state) and tsg_contact_check_nodes (from
   the node positions of that state) against all_pairs_nodes: the same
   segment pairs through the same function, so equal bit for bit. */
static void compare_nodes(tsg_model *g, const char *what)
{
    double *q = malloc(tsg_model_nq(g) * sizeof *q);
    double *x = malloc(3 * tsg_model_nnodes(g) * sizeof *x);
    tsg_contact_report ref, r, rx;
    if (!q || !x || tsg_model_start_state(g, q) != TSG_OK) {
        test_int(0, 1, "%s: the start state", what);
        free(q), free(x);
        return;
    }
    tsg_model_node_positions(g, q, x);
    all_pairs_nodes(g, x, &ref);
    test_int(tsg_contact_check(g, q, 1, &r), TSG_OK, "%s: tsg_contact_check", what);
    test_int(tsg_contact_check_nodes(g, x, 1, &rx), TSG_OK, "%s: tsg_contact_check_nodes", what);
    test_abs(r.strut_distance, ref.strut_distance, 0, "%s: least strut distance = all pairs'",
             what);
    test_int((long)(r.strut_a * 100000 + r.strut_b), (long)(ref.strut_a * 100000 + ref.strut_b),
             "%s: the same closest struts", what);
    test_abs(r.tie_distance, ref.tie_distance, 0, "%s: least tie distance = all pairs'", what);
    test_int((long)(r.tie * 100000 + r.tie_strut), (long)(ref.tie * 100000 + ref.tie_strut),
             "%s: the same tie and strut", what);
    test_abs(rx.strut_distance, r.strut_distance, 0, "%s: from node positions, the same", what);
    test_abs(rx.tie_distance, r.tie_distance, 0, "%s: from node positions, the same tie distance",
             what);
    free(q), free(x);
}

static double urand(unsigned *seed)
{
    return (double)rand_r(seed) / RAND_MAX;
}

/* Random structures of nodes and members (seeded), thousands of struts,
   against every pair: (a) struts of random direction and length up to
   100 in a cube of side 1000, every 7th strut starting at the previous
   one's end (members on a common node), ties between random nodes near in
   number, some up to 2000 nodes apart (long ties across the cube); (b) the
   dense ring of scripts/bench_scale.c as nodes: 2000 struts 100 long on
   rings of radius 30 (2 pi 30 / 2000 = 0.094 apart, nearly parallel),
   ring and lateral ties, every node moved at random by up to 0.05; (c) a
   grid of 12 x 12 prisms (tests/grid_nodes.h) with every node moved by up
   to 5. */
static void random_nodes(void)
{
    unsigned seed = 20261217;
    size_t j, k;
    {
        const size_t n = 2000, nt = 2000;
        tsg_model *g = tsg_model_new();
        size_t prev = 0;
        for (j = 0; j < n && g; j++) {
            double p[3], r[3], u[3], l = 1 + 99 * urand(&seed), un = 0;
            size_t a, b;
            for (k = 0; k < 3; k++) {
                u[k] = urand(&seed) - 0.5;
                un += u[k] * u[k];
            }
            un = sqrt(un);
            for (k = 0; k < 3; k++)
                p[k] = 1000 * urand(&seed);
            if (j % 7 == 6)
                memcpy(p, tsg_model_node(g, prev), sizeof p);
            for (k = 0; k < 3; k++)
                r[k] = p[k] + l * u[k] / un;
            if (j % 7 == 6)
                a = prev;
            else
                tsg_model_add_node(g, p, &a);
            tsg_model_add_node(g, r, &b);
            tsg_model_add_strut_nodes(g, a, b, 0, NULL);
            prev = b;
        }
        for (j = 0; g && j < nt; j++) {
            const size_t nn = tsg_model_nnodes(g);
            const size_t a = (size_t)rand_r(&seed) % nn;
            const size_t span = j % 10 == 0 ? 2000 : 12;
            const size_t b = (a + 1 + (size_t)rand_r(&seed) % span) % nn;
            tsg_model_add_tie_nodes(g, a, b, 1, 1, TSG_TIE_SPRING, NULL, NULL);
        }
        if (!g || tsg_model_finalise(g, NULL, 0) != TSG_OK)
            test_int(0, 1, "random segments: the model");
        else
            compare_nodes(g, "2000 random struts, 2000 ties");
        tsg_model_free(g);
    }
    {
        const size_t n = 2000;
        const double R = 30, L = 100, tw = M_PI / 2 - M_PI / (double)n;
        const double h = sqrt(L * L - 4 * R * R * sin(tw / 2) * sin(tw / 2));
        tsg_model *g = tsg_model_new();
        for (j = 0; j < n && g; j++) {
            const double th = 2 * M_PI * (double)j / (double)n;
            double p[3] = { R * cos(th), R * sin(th), 0 };
            double r[3] = { R * cos(th + tw), R * sin(th + tw), h };
            for (k = 0; k < 3; k++) {
                p[k] += 0.1 * (urand(&seed) - 0.5);
                r[k] += 0.1 * (urand(&seed) - 0.5);
            }
            tsg_model_add_node(g, p, NULL); /* node 2j */
            tsg_model_add_node(g, r, NULL); /* node 2j + 1 */
            tsg_model_add_strut_nodes(g, 2 * j, 2 * j + 1, 0, NULL);
        }
        for (j = 0; j < n && g; j++) {
            const size_t j1 = (j + 1) % n;
            tsg_model_add_tie_nodes(g, 2 * j, 2 * j1, 1, 1, TSG_TIE_SPRING, NULL, NULL);
            tsg_model_add_tie_nodes(g, 2 * j + 1, 2 * j1 + 1, 1, 1, TSG_TIE_SPRING, NULL, NULL);
            tsg_model_add_tie_nodes(g, 2 * j + 1, 2 * j1, 1, 1, TSG_TIE_SPRING, NULL, NULL);
        }
        if (!g || tsg_model_finalise(g, NULL, 0) != TSG_OK)
            test_int(0, 1, "dense ring: the model");
        else
            compare_nodes(g, "dense ring of 2000 struts, disturbed");
        tsg_model_free(g);
    }
    {
        tsg_model *g = grid_model(12, 12, 0), *h = tsg_model_new();
        /* the same members on moved nodes */
        for (j = 0; g && h && j < tsg_model_nnodes(g); j++) {
            double p[3];
            for (k = 0; k < 3; k++)
                p[k] = tsg_model_node(g, j)[k] + 10 * (urand(&seed) - 0.5);
            tsg_model_add_node(h, p, NULL);
        }
        for (j = 0; g && h && j < tsg_model_nstruts(g); j++) {
            size_t nd[2];
            tsg_model_strut_nodes(g, j, nd);
            tsg_model_add_strut_nodes(h, nd[0], nd[1], 0, NULL);
        }
        for (j = 0; g && h && j < tsg_model_nties(g); j++) {
            size_t nd[2];
            tsg_model_tie_nodes(g, j, nd);
            tsg_model_add_tie_nodes(h, nd[0], nd[1], 1, 1, TSG_TIE_SPRING, NULL, NULL);
        }
        if (!g || !h || tsg_model_finalise(g, NULL, 0) != TSG_OK ||
            tsg_model_finalise(h, NULL, 0) != TSG_OK) {
            test_int(0, 1, "grid of prisms: the models");
        } else {
            compare_nodes(g, "grid of 12 x 12 prisms (tests/grid_nodes.h)");
            compare_nodes(h, "grid of 12 x 12 prisms, disturbed");
        }
        tsg_model_free(g);
        tsg_model_free(h);
    }
}

/* The prism family of scripts/bench_scale.c (thesis model, ring radius
   kept at n = 3's while n grows: every strut within a few widths of
   hundreds of others) at 2000 struts in Yin's state and disturbed, against
   every pair as in grid() (the same function, bit for bit). */
static void dense_prism(void)
{
    const size_t n = 2000;
    const double s = sin(M_PI / 3) / sin(M_PI / (double)n);
    tsg_prism pr = { n, 100, 0.5 * s, 35 / s, 0.3 * s, 52 / s, 1, 80 };
    tsg_model *m = NULL;
    tsg_options o;
    double *q = malloc(4 * n * sizeof *q);
    unsigned seed = 17;
    int pass;
    size_t j, i, l;
    tsg_options_default(&o);
    if (!q || tsg_model_from_prism(&pr, &m) != TSG_OK || tsg_yin(tsg_model_prism(m), &o, q, NULL)) {
        test_int(0, 1, "dense prism of %zu struts and Yin's state", n);
        free(q);
        tsg_model_free(m);
        return;
    }
    for (pass = 0; pass < 2; pass++) {
        tsg_contact_report r, ref;
        if (pass)
            for (j = 0; j < 4 * n; j++)
                q[j] += (j % 4 < 2 ? 0.05 : 1e-4) * (urand(&seed) - 0.5);
        ref.strut_distance = ref.tie_distance = INFINITY;
        ref.strut_a = ref.strut_b = ref.tie = ref.tie_strut = 0;
        for (i = 0; i < n; i++) {
            double Ei[3], Ai[3];
            tsg_model_end_point(m, q, i, TSG_BASE, Ei);
            tsg_model_end_point(m, q, i, TSG_TOP, Ai);
            for (j = i + 1; j < n; j++) {
                double Ej[3], Aj[3], d;
                tsg_model_end_point(m, q, j, TSG_BASE, Ej);
                tsg_model_end_point(m, q, j, TSG_TOP, Aj);
                d = tsg_segment_distance(Ei, Ai, Ej, Aj, NULL, NULL);
                if (d < ref.strut_distance)
                    ref.strut_distance = d, ref.strut_a = i, ref.strut_b = j;
            }
        }
        for (l = 0; l < tsg_model_nties(m); l++) {
            const tsg_tie *t = tsg_model_tie(m, l);
            double P[3], Q[3];
            tsg_model_end_point(m, q, t->strut1, t->end1, P);
            tsg_model_end_point(m, q, t->strut2, t->end2, Q);
            for (j = 0; j < n; j++) {
                double Ej[3], Aj[3], d;
                if (j == t->strut1 || j == t->strut2)
                    continue;
                tsg_model_end_point(m, q, j, TSG_BASE, Ej);
                tsg_model_end_point(m, q, j, TSG_TOP, Aj);
                d = tsg_segment_distance(P, Q, Ej, Aj, NULL, NULL);
                if (d < ref.tie_distance)
                    ref.tie_distance = d, ref.tie = l, ref.tie_strut = j;
            }
        }
        test_int(tsg_contact_check(m, q, 1, &r), TSG_OK, "dense prism %zu%s: contact check", n,
                 pass ? " disturbed" : "");
        test_abs(r.strut_distance, ref.strut_distance, 0,
                 "dense prism %zu%s: least strut distance = all pairs'", n,
                 pass ? " disturbed" : "");
        test_int((long)(r.strut_a * 100000 + r.strut_b), (long)(ref.strut_a * 100000 + ref.strut_b),
                 "dense prism %zu%s: the same struts", n, pass ? " disturbed" : "");
        test_abs(r.tie_distance, ref.tie_distance, 0,
                 "dense prism %zu%s: least tie distance = all pairs'", n, pass ? " disturbed" : "");
        test_int((long)(r.tie * 100000 + r.tie_strut), (long)(ref.tie * 100000 + ref.tie_strut),
                 "dense prism %zu%s: the same tie and strut", n, pass ? " disturbed" : "");
    }
    free(q);
    tsg_model_free(m);
}

int main(void)
{
    segments();
    check();
    grid();
    random_nodes();
    dense_prism();
    return test_summary("test_contact");
}
