/* SPDX-License-Identifier: MIT */
/* The general model of nodes and members (src/core/model_nodes.c) and its
   energy and equality constraints (src/physics/energy_bodies.c):
   - finite-difference checks of the gradient, the Hessian and the
     constraints' Jacobian and Hessian on a free-floating 3-strut prism
     (5-coordinate bodies), a class-2 structure (two struts sharing a node,
     a supported tip), a cable net with a junction node (node bodies) and a
     strut near beta = pi/2 in its own chart;
   - Pi unchanged under a rigid 3D motion of an unloaded free structure;
   - Example 1 written as nodes: the same q, Pi, gradient and Hessian as the
     thesis model at Yin's state, to round-off;
   - elastic struts and gravity: derivatives against finite differences,
     gravity's work against the struts' middles' heights;
   - the bodies built by tsg_model_finalise and its messages on bad input. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "tsg.h"

static uint64_t rng_state = 0x2545f4914f6cdd1dull; /* fixed seed */

static double urand(void) /* xorshift64*, uniform in [0, 1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}

static double urange(double lo, double hi)
{
    return lo + (hi - lo) * urand();
}

/* The scale of coordinate i of body layout: a length scale for a base
   coordinate, 1 for an angle. */
static double coord_scale(const tsg_model *m, size_t i, double L)
{
    size_t b, off, nc;
    int strut;
    for (b = 0; b < tsg_model_nbodies(m); b++) {
        tsg_model_body(m, b, &off, &nc, &strut, NULL);
        if (i >= off && i < off + nc)
            return strut && i >= off + nc - 2 ? 1.0 : L;
    }
    return L;
}

static double pi_at(const tsg_model *m, const double *lv, const double *q)
{
    double pi = NAN;
    tsg_energy(m, lv, q, &pi, NULL, NULL);
    return pi;
}

/* Gradient against central differences of Pi, Hessian against central
   differences of the gradient (step 1e-6 of each coordinate's scale; the
   truncation error is O(h^2) and the rounding O(eps/h): 1e-6 relative to
   the largest entry bounds both). */
static void fd_energy(const char *what, const tsg_model *m, const double *lv, const double *q,
                      double L)
{
    const size_t nq = tsg_model_nq(m);
    double *g = malloc(nq * sizeof *g), *H = malloc(nq * nq * sizeof *H);
    double *qq = malloc(nq * sizeof *qq), *gp = malloc(nq * sizeof *gp),
           *gm = malloc(nq * sizeof *gm);
    double pi, gerr = 0, gmax = 0, herr = 0, hmax = 0, asym = 0;
    size_t i, j;
    test_int(tsg_energy(m, lv, q, &pi, g, H), TSG_OK, "%s: tsg_energy", what);
    for (i = 0; i < nq; i++) {
        const double h = 1e-6 * coord_scale(m, i, L);
        double fp, fm;
        memcpy(qq, q, nq * sizeof *qq);
        qq[i] = q[i] + h;
        fp = pi_at(m, lv, qq);
        tsg_energy(m, lv, qq, NULL, gp, NULL);
        qq[i] = q[i] - h;
        fm = pi_at(m, lv, qq);
        tsg_energy(m, lv, qq, NULL, gm, NULL);
        gerr = fmax(gerr, fabs((fp - fm) / (2 * h) - g[i]) * coord_scale(m, i, L));
        gmax = fmax(gmax, fabs(g[i]) * coord_scale(m, i, L));
        for (j = 0; j < nq; j++) {
            const double s = coord_scale(m, i, L) * coord_scale(m, j, L);
            herr = fmax(herr, fabs((gp[j] - gm[j]) / (2 * h) - H[j * nq + i]) * s);
            hmax = fmax(hmax, fabs(H[j * nq + i]) * s);
            asym = fmax(asym, fabs(H[j * nq + i] - H[i * nq + j]) * s);
        }
    }
    test_le(gerr, 1e-6 * gmax,
            "%s: gradient against central differences of Pi (max err, "
            "in Pi's units)",
            what);
    test_le(herr, 1e-6 * hmax, "%s: Hessian against central differences of the gradient", what);
    test_le(asym, 1e-14 * hmax, "%s: Hessian symmetric", what);
    test_le(1e-9, gmax, "%s: the gradient is not zero (the check can fail)", what);
    free(g), free(H), free(qq), free(gp), free(gm);
}

/* The equality constraints' Jacobian against central differences of h, and
   sum mu_i d2h_i against central differences of J^T mu (random mu). */
static void fd_equality(const char *what, const tsg_model *m, const double *q, double L)
{
    const size_t nq = tsg_model_nq(m), ne = tsg_model_neq(m);
    double *J = calloc(ne * nq, sizeof *J), *hp = malloc(ne * sizeof *hp),
           *hm = malloc(ne * sizeof *hm), *qq = malloc(nq * sizeof *qq),
           *mu = malloc(ne * sizeof *mu), *H = calloc(nq * nq, sizeof *H),
           *jp = calloc(nq, sizeof *jp), *jm = calloc(nq, sizeof *jm);
    double jerr = 0, jmax = 0, herr = 0, hmax = 0;
    size_t i, j, k;
    for (k = 0; k < ne; k++) {
        size_t idx[TSG_EQ_NNZ];
        double val[TSG_EQ_NNZ];
        size_t nz = tsg_equality_gradient(m, q, k, idx, val);
        for (j = 0; j < nz; j++)
            J[k * nq + idx[j]] += val[j];
        mu[k] = urange(-2, 2);
    }
    test_int(tsg_equality_hessian(m, q, mu, H), TSG_OK, "%s: tsg_equality_hessian", what);
    for (i = 0; i < nq; i++) {
        const double h = 1e-6 * coord_scale(m, i, L);
        size_t a;
        memcpy(qq, q, nq * sizeof *qq);
        for (int side = 0; side < 2; side++) {
            double *jt = side ? jm : jp;
            qq[i] = q[i] + (side ? -h : h);
            tsg_equality(m, qq, side ? hm : hp);
            memset(jt, 0, nq * sizeof *jt);
            for (k = 0; k < ne; k++) {
                size_t idx[TSG_EQ_NNZ];
                double val[TSG_EQ_NNZ];
                size_t nz = tsg_equality_gradient(m, qq, k, idx, val);
                for (a = 0; a < nz; a++)
                    jt[idx[a]] += mu[k] * val[a];
            }
        }
        for (k = 0; k < ne; k++) {
            const double s = coord_scale(m, i, L) / L;
            jerr = fmax(jerr, fabs((hp[k] - hm[k]) / (2 * h) - J[k * nq + i]) * s);
            jmax = fmax(jmax, fabs(J[k * nq + i]) * s);
        }
        for (j = 0; j < nq; j++) {
            const double s = coord_scale(m, i, L) * coord_scale(m, j, L) / L;
            herr = fmax(herr, fabs((jp[j] - jm[j]) / (2 * h) - H[j * nq + i]) * s);
            hmax = fmax(hmax, fabs(H[j * nq + i]) * s);
        }
    }
    test_le(jerr, 1e-6 * jmax,
            "%s: constraint Jacobian against central differences "
            "(%zu equations)",
            what, ne);
    test_le(herr, 1e-6 * hmax, "%s: sum mu_i d2h_i against central differences of J^T mu", what);
    test_le(1e-3, hmax, "%s: the constraint Hessian is not zero (the check can fail)", what);
    free(J), free(hp), free(hm), free(qq), free(mu), free(H), free(jp), free(jm);
}

/* A state near q: each coordinate moved by up to `amp` of its scale. */
static void perturb(const tsg_model *m, double *q, double amp, double L)
{
    size_t i;
    for (i = 0; i < tsg_model_nq(m); i++)
        q[i] += amp * coord_scale(m, i, L) * urange(-1, 1);
}

/* A free-floating 3-strut prism given as nodes (no supports): bottom
   nodes 0-2, top nodes 3-5, struts i -> i + 3, ties top, bottom, lateral.
   Strut 1 leans far (|d_x| > sin(pi/4)), so it gets a rotated chart. */
static tsg_model *free_prism(int loaded)
{
    tsg_model *m = tsg_model_new();
    const double Rb = 30, Rt = 25, H = 80;
    size_t i;
    for (i = 0; i < 3; i++) {
        const double a = 2 * M_PI * (double)i / 3;
        const double x[3] = { Rb * cos(a), Rb * sin(a), 0 };
        tsg_model_add_node(m, x, NULL);
    }
    for (i = 0; i < 3; i++) {
        const double a = 2 * M_PI * (double)i / 3 + 5 * M_PI / 6;
        const double x[3] = { Rt * cos(a), Rt * sin(a), H };
        tsg_model_add_node(m, x, NULL);
    }
    {
        /* strut 1 leans along x */
        const double x[3] = { Rb + 95, 0, 40 };
        tsg_model_add_node(m, x, NULL);
    }
    tsg_model_add_strut_nodes(m, 0, 6, 0, NULL);
    tsg_model_add_strut_nodes(m, 1, 4, 0, NULL);
    tsg_model_add_strut_nodes(m, 2, 5, 0, NULL);
    for (i = 0; i < 3; i++) {
        tsg_model_add_tie_nodes(m, i, (i + 1) % 3, 0.3, 40, TSG_TIE_SPRING, "B", NULL);
        tsg_model_add_tie_nodes(m, 3 + i, 3 + (i + 1) % 3, 0.5, 30, TSG_TIE_SPRING, "T", NULL);
        tsg_model_add_tie_nodes(m, i, 3 + (i + 1) % 3, 1.0, 60, TSG_TIE_CABLE, "L", NULL);
    }
    tsg_model_add_tie_nodes(m, 6, 3, 0.7, 50, TSG_TIE_SPRING, "X", NULL);
    tsg_model_add_tie_nodes(m, 6, 5, 0.7, 50, TSG_TIE_SPRING, "Y", NULL);
    if (loaded) {
        /* a balanced pair of forces and a thesis load below a tip */
        const double f[3] = { 1.5, -2, -4 }, g[3] = { -1.5, 2, 4 };
        tsg_load l;
        tsg_model_add_node_load(m, 6, f);
        tsg_model_add_node_load(m, 2, g);
        memset(&l, 0, sizeof l);
        l.strut = 1, l.at = 30, l.force[0] = 2, l.force[2] = -3;
        tsg_model_add_load(m, &l);
        l.strut = 2, l.at = 50, l.force[0] = -2, l.force[2] = 3;
        tsg_model_add_load(m, &l);
    }
    return m;
}

static void test_free_prism(void)
{
    tsg_model *m = free_prism(1);
    char msg[256] = "";
    double lv[TSG_LV * 8], q[64];
    size_t b, nc, off;
    test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK, "free prism: finalise (%s)", msg);
    test_int((long)tsg_model_nbodies(m), 4, "free prism: 3 strut bodies and 1 node body");
    test_int((long)tsg_model_nq(m), 3 * 5 + 3,
             "free prism: 5 coordinates per strut, 3 per "
             "node");
    test_int((long)tsg_model_neq(m), 0, "free prism: class 1, no constraint");
    for (b = 0; b < 3; b++) {
        tsg_model_body(m, b, &off, &nc, NULL, NULL);
        test_int((long)off, (long)(5 * b), "free prism: body %zu at offset 5j", b + 1);
    }
    tsg_model_start_state(m, q);
    test_abs(q[3], 0, 1e-15, "free prism: the leaning strut 1 in its own chart starts at eps 0");
    test_abs(q[4], 0, 1e-15, "free prism: ... and beta 0 (shortest-arc chart)");
    {
        /* the start state puts every node where it was given */
        double x[3 * 7], err = 0;
        size_t i;
        tsg_model_node_positions(m, q, x);
        for (i = 0; i < 3 * tsg_model_nnodes(m); i++)
            err = fmax(err, fabs(x[i] - tsg_model_node(m, i / 3)[i % 3]));
        test_le(err, 1e-12, "free prism: the start state reproduces the given nodes");
    }
    tsg_model_load_vector(m, 1, NULL, lv);
    perturb(m, q, 0.05, 100);
    fd_energy("free prism (nodes, 5-coordinate bodies)", m, lv, q, 100);
    tsg_model_free(m);
}

/* Rigid motion of an unloaded free structure: Pi (V alone) depends on the
   nodes' distances only, so a rotation and translation of every node
   leaves it unchanged to round-off. */
static void test_rigid_invariance(void)
{
    tsg_model *m = free_prism(0);
    double lv[TSG_LV * 8], q[64], q2[64], x[21], y[21], R[9], pi1, pi2, x2[21], err = 0;
    const double ax[3] = { 0.3, -0.8, 0.52 }, t[3] = { 12, -7, 33 }, th = 1.1;
    size_t i;
    size_t r, c;
    tsg_model_finalise(m, NULL, 0);
    tsg_model_start_state(m, q);
    perturb(m, q, 0.05, 100);
    tsg_model_load_vector(m, 0, NULL, lv);
    tsg_model_node_positions(m, q, x);
    {
        /* Rodrigues: the rotation by th about the unit axis n */
        const double nn = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        const double n[3] = { ax[0] / nn, ax[1] / nn, ax[2] / nn }, cs = cos(th), sn = sin(th);
        for (r = 0; r < 3; r++)
            for (c = 0; c < 3; c++)
                R[3 * r + c] = (r == c ? cs : 0) + (1 - cs) * n[r] * n[c];
        R[1] -= sn * n[2], R[2] += sn * n[1], R[3] += sn * n[2];
        R[5] -= sn * n[0], R[6] -= sn * n[1], R[7] += sn * n[0];
    }
    for (i = 0; i < 7; i++)
        for (r = 0; r < 3; r++)
            y[3 * i + r] = t[r] + R[3 * r] * x[3 * i] + R[3 * r + 1] * x[3 * i + 1] +
                           R[3 * r + 2] * x[3 * i + 2];
    test_int(tsg_model_state_from_nodes(m, y, q2), TSG_OK, "rigid motion: state from nodes");
    tsg_model_node_positions(m, q2, x2);
    for (i = 0; i < 21; i++)
        err = fmax(err, fabs(x2[i] - y[i]));
    test_le(err, 1e-12, "rigid motion: the moved nodes round-trip through q");
    tsg_energy(m, lv, q, &pi1, NULL, NULL);
    tsg_energy(m, lv, q2, &pi2, NULL, NULL);
    test_rel(pi2, pi1, 1e-12,
             "rigid motion: Pi of the unloaded free prism unchanged by a 3D "
             "rotation and translation");
    test_le(1e-3, pi1, "rigid motion: Pi is not zero (the check can fail)");
    tsg_model_free(m);
}

/* Class 2: struts 0-1 and 2-1 share node 1; nodes 0 and 2 pinned; a free
   junction node 3 tied to all three; node 1 also supported in y (a
   supported tip: one more equation). */
static void test_class2(void)
{
    tsg_model *m = tsg_model_new();
    const double x[4][3] = { { 0, 0, 0 }, { 50, 5, 40 }, { 100, 0, 0 }, { 50, 30, 80 } };
    const double f[3] = { 0.5, -1, -6 };
    char msg[256] = "";
    double lv[TSG_LV * 4], q[32];
    size_t i;
    for (i = 0; i < 4; i++)
        tsg_model_add_node(m, x[i], NULL);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_add_strut_nodes(m, 1, 2, 0, NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_ALL);
    tsg_model_support(m, 2, TSG_SUPPORT_ALL);
    tsg_model_support(m, 1, TSG_SUPPORT_Y);
    tsg_model_add_tie_nodes(m, 1, 3, 0.8, 30, TSG_TIE_SPRING, "a", NULL);
    tsg_model_add_tie_nodes(m, 0, 3, 0.4, 60, TSG_TIE_SPRING, "b", NULL);
    tsg_model_add_tie_nodes(m, 2, 3, 0.4, 60, TSG_TIE_CABLE, "c", NULL);
    tsg_model_add_node_load(m, 3, f);
    test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK, "class 2: finalise (%s)", msg);
    /* strut 2's base is node 3 (fully supported, more than node 2), its tip
       node 2 is strut 1's: 3 equations; node 2's y support on strut 1's tip:
       1 more */
    test_int((long)tsg_model_neq(m), 4,
             "class 2: 3 equations for the shared node, 1 for the "
             "supported tip");
    test_int((long)tsg_model_nq(m), 4 + 4 + 3, "class 2: two floor struts and a node body");
    tsg_model_start_state(m, q);
    {
        double h[4];
        tsg_equality(m, q, h);
        test_le(fmax(fmax(fabs(h[0]), fabs(h[1])), fmax(fabs(h[2]), fabs(h[3]))), 1e-12,
                "class 2: the constraints hold at the given nodes");
    }
    tsg_model_load_vector(m, 1, NULL, lv);
    perturb(m, q, 0.05, 100);
    fd_energy("class 2 (shared node)", m, lv, q, 100);
    fd_equality("class 2 (shared node, supported tip)", m, q, 100);
    tsg_model_free(m);
}

/* A cable net: four anchors and a junction node, all node bodies. */
static void test_cable_net(void)
{
    tsg_model *m = tsg_model_new();
    const double x[6][3] = { { 0, 0, 0 },    { 100, 0, 10 }, { 100, 100, 0 },
                             { 0, 100, 10 }, { 45, 55, -5 }, { 60, 40, -8 } };
    const double f[3] = { 0, 0, -3 };
    char msg[256] = "";
    double lv[TSG_LV * 6], q[32];
    size_t i;
    for (i = 0; i < 6; i++)
        tsg_model_add_node(m, x[i], NULL);
    for (i = 0; i < 4; i++) {
        tsg_model_support(m, i, TSG_SUPPORT_ALL);
        tsg_model_add_tie_nodes(m, i, 4 + i % 2, 0.6, 50, TSG_TIE_CABLE, "c", NULL);
    }
    tsg_model_add_tie_nodes(m, 4, 5, 1.2, 10, TSG_TIE_CABLE, "j", NULL);
    tsg_model_add_node_load(m, 4, f);
    tsg_model_add_node_load(m, 5, f);
    test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK, "cable net: finalise (%s)", msg);
    test_int((long)tsg_model_nbodies(m), 6, "cable net: 6 node bodies");
    {
        unsigned char held[18];
        size_t nh = 0;
        tsg_model_held(m, held);
        for (i = 0; i < 18; i++)
            nh += held[i];
        test_int((long)nh, 12, "cable net: the anchors' 12 coordinates held");
    }
    tsg_model_start_state(m, q);
    tsg_model_load_vector(m, 1, NULL, lv);
    perturb(m, q, 0.02, 100);
    fd_energy("cable net (junction nodes)", m, lv, q, 100);
    tsg_model_free(m);
}

/* One free strut lying along x (its chart rotated: start angles 0, 0),
   tied to four pinned nodes, evaluated at beta = pi/2 - 0.01 in its own
   chart, where the identity chart's angles would be singular nowhere near
   but the chart's own s(eps, beta) is nearly singular. */
static void test_near_pole(void)
{
    tsg_model *m = tsg_model_new();
    const double x[6][3] = { { 0, 0, 0 },       { 100, 0, 0 },    { -20, 30, 10 },
                             { -20, -30, -10 }, { 120, 30, -10 }, { 120, -30, 10 } };
    const double f[3] = { 0.3, 1, -2 };
    double lv[TSG_LV * 5], q[17];
    size_t i;
    for (i = 0; i < 6; i++)
        tsg_model_add_node(m, x[i], NULL);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    for (i = 2; i < 6; i++) {
        tsg_model_support(m, i, TSG_SUPPORT_ALL);
        tsg_model_add_tie_nodes(m, i < 4 ? 0 : 1, i, 0.5, 20, TSG_TIE_SPRING, "t", NULL);
    }
    tsg_model_add_node_load(m, 1, f);
    test_int(tsg_model_finalise(m, NULL, 0), TSG_OK, "near the pole: finalise");
    tsg_model_start_state(m, q);
    test_abs(fabs(q[3]) + fabs(q[4]), 0, 1e-15,
             "near the pole: start angles 0, 0 in the "
             "strut's chart");
    tsg_model_load_vector(m, 1, NULL, lv);
    fd_energy("strut at its chart's origin", m, lv, q, 100);
    q[3] = 0.3, q[4] = M_PI / 2 - 0.01;
    fd_energy("strut at beta = pi/2 - 0.01 in its own chart", m, lv, q, 100);
    tsg_model_free(m);
}

/* Example 1 (Section 4.3, Table 4.1) as nodes at Yin's state against the
   thesis model: the same body layout and q, and Pi, gradient and Hessian
   equal to round-off. */
static void test_example1_nodes(void)
{
    const tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *th = NULL, *m = tsg_model_new();
    tsg_options opt;
    double q[12], qn[12], E[9], A[9], lt[24], ln[24], pt, pn, gt[12], gn[12], Ht[144], Hn[144],
        err = 0, gerr = 0, gmax = 0, herr = 0, hmax = 0;
    size_t j, i;
    char msg[256] = "";
    tsg_options_default(&opt);
    tsg_model_from_prism(&pr, &th);
    test_int(tsg_yin(&pr, &opt, q, NULL), TSG_OK, "Example 1: Yin's state");
    tsg_model_points(th, q, E, A);
    for (j = 0; j < 3; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.at = 100, l.force[2] = -10;
        tsg_model_add_load(th, &l);
        tsg_model_add_node(m, E + 3 * j, NULL);
        tsg_model_add_node(m, A + 3 * j, NULL);
        tsg_model_support(m, 2 * j, TSG_SUPPORT_Z);
    }
    for (j = 0; j < 3; j++)
        tsg_model_add_strut_nodes(m, 2 * j, 2 * j + 1, 100, NULL);
    for (i = 0; i < tsg_model_nties(th); i++) {
        const tsg_tie *t = tsg_model_tie(th, i);
        tsg_model_add_tie_nodes(m, 2 * t->strut1 + (t->end1 == TSG_TOP),
                                2 * t->strut2 + (t->end2 == TSG_TOP), t->k, t->free_length, t->kind,
                                t->name, NULL);
    }
    for (j = 0; j < 3; j++) {
        const double f[3] = { 0, 0, -10 };
        tsg_model_add_node_load(m, 2 * j + 1, f);
    }
    test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK,
             "Example 1 as nodes: finalise "
             "(%s)",
             msg);
    test_int((long)tsg_model_nq(m), 12,
             "Example 1 as nodes: 4 coordinates per strut (the "
             "thesis' q)");
    tsg_model_start_state(m, qn);
    for (i = 0; i < 12; i++)
        err = fmax(err, fabs(qn[i] - q[i]) / (i % 4 < 2 ? 100 : 1));
    test_le(err, 1e-14, "Example 1 as nodes: the start state is Yin's q (relative to Ls)");
    tsg_model_load_vector(th, 1, NULL, lt);
    tsg_model_load_vector(m, 1, NULL, ln);
    tsg_energy(th, lt, q, &pt, gt, Ht);
    tsg_energy(m, ln, q, &pn, gn, Hn);
    test_rel(pn, pt, 1e-13, "Example 1 as nodes: Pi equals the thesis model's");
    for (i = 0; i < 12; i++) {
        gerr = fmax(gerr, fabs(gn[i] - gt[i]));
        gmax = fmax(gmax, fabs(gt[i]));
    }
    for (i = 0; i < 144; i++) {
        herr = fmax(herr, fabs(Hn[i] - Ht[i]));
        hmax = fmax(hmax, fabs(Ht[i]));
    }
    test_le(gerr, 1e-13 * gmax, "Example 1 as nodes: gradient equals the thesis model's");
    test_le(herr, 1e-13 * hmax, "Example 1 as nodes: Hessian equals the thesis model's");
    test_le(1, gmax, "Example 1 as nodes: the gradient is not zero under the load");
    tsg_model_free(th);
    tsg_model_free(m);
}

/* A thesis model's bodies are the thesis' struts: offsets 4j, no equation. */
static void test_thesis_layout(void)
{
    const tsg_prism pr = { 4, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *th = NULL;
    size_t j, off, nc, node;
    int ok = 1;
    tsg_model_from_prism(&pr, &th);
    tsg_model_fix(th, 1, TSG_FIX_A | TSG_FIX_BETA);
    test_int(tsg_model_finalise(th, NULL, 0), TSG_OK, "thesis model: finalise");
    test_int((long)tsg_model_nq(th), 16, "thesis model: nq = 4n");
    test_int((long)tsg_model_neq(th), 0, "thesis model: no equation");
    for (j = 0; j < 4; j++) {
        tsg_model_body(th, j, &off, &nc, NULL, &node);
        ok &= off == 4 * j && nc == 4 && node == 2 * j;
    }
    test_int(ok, 1, "thesis model: body j at offset 4j, 4 coordinates, base node 2j");
    {
        unsigned char held[16];
        tsg_model_held(th, held);
        test_int(held[4] + 2 * held[7] + 4 * (held[5] + held[6]), 3,
                 "thesis model: strut 2's a and beta held");
    }
    tsg_model_free(th);
}

/* Elastic struts and gravity: the free prism with two elastic struts
   between strut tips (nodes 1-5, compressed at the start) and a cable
   junction (node 8, on elastic struts only: a node body), each strut's
   weight 0.8 along -z, the bottom nodes held in z against it.
   - gradient and Hessian against finite differences at a perturbed state;
   - gravity's work independently: W(q1) - W(q2) = -w sum over the 5
     struts of the change of their middles' heights (z_i + z_j) / 2, from
     the node positions. */
static void test_bars_gravity(void)
{
    tsg_model *m = free_prism(0);
    const double x8[3] = { 10, -40, 60 };
    const double w = 0.8;
    char msg[256] = "";
    double lv[TSG_LV * 8], q[64], q2[64], X1[3 * 8], X2[3 * 8], W1 = 0, W2 = 0, expect = 0;
    size_t i, b, node[2];
    tsg_model_add_node(m, x8, NULL);
    test_int(tsg_model_add_bar_nodes(m, 0, 4, 2.0, 90, NULL), TSG_OK, "an elastic strut 1-5");
    test_int(tsg_model_add_bar_nodes(m, 7, 3, 1.5, 30, NULL), TSG_OK, "an elastic strut 8-4");
    test_int(tsg_model_add_bar_nodes(m, 7, 5, 1.5, 30, NULL), TSG_OK, "an elastic strut 8-6");
    test_int(tsg_model_set_gravity(m, w), TSG_OK, "gravity 0.8 per strut");
    for (i = 0; i < 3; i++)
        tsg_model_support(m, i, TSG_SUPPORT_Z);
    test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK, "bars and gravity: finalise (%s)",
             msg);
    test_int((long)tsg_model_nq(m), 3 * 4 + 3 + 3,
             "bars and gravity: 3 floor struts (4 coordinates), node 7 and the junction node 8 "
             "(3 each)");
    test_int((long)tsg_model_bar_place(m, 0), 3, "the first elastic strut is strut 4");
    test_int((long)tsg_model_strut_place(m, 2), 2, "the third rigid strut is strut 3");
    tsg_model_start_state(m, q);
    tsg_model_load_vector(m, 1, NULL, lv);
    perturb(m, q, 0.05, 100);
    fd_energy("elastic struts and gravity", m, lv, q, 100);
    memcpy(q2, q, sizeof q2);
    perturb(m, q2, 0.05, 100);
    tsg_model_node_positions(m, q, X1);
    tsg_model_node_positions(m, q2, X2);
    tsg_energy_parts(m, lv, q, NULL, &W1);
    tsg_energy_parts(m, lv, q2, NULL, &W2);
    for (b = 0; b < tsg_model_nstruts(m) + tsg_model_nbars(m); b++) {
        if (b < tsg_model_nstruts(m))
            tsg_model_strut_nodes(m, b, node);
        else
            tsg_model_bar(m, b - tsg_model_nstruts(m), node, NULL, NULL);
        expect += -w * 0.5 *
                  ((X1[3 * node[0] + 2] + X1[3 * node[1] + 2]) -
                   (X2[3 * node[0] + 2] + X2[3 * node[1] + 2]));
    }
    test_rel(W1 - W2, expect, 1e-10,
             "gravity's work between two states: -w times the change of the struts' middles' "
             "heights");
    {
        /* the elastic strut's force: -k (w - free length) at the nodes */
        const double *p = X1, *r = X1 + 12;
        const double len = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                                (r[2] - p[2]) * (r[2] - p[2]));
        test_rel(tsg_model_bar_force(m, 0, X1), -2.0 * (len - 90), 1e-14,
                 "tsg_model_bar_force: -k (w - free length)");
    }
    tsg_model_free(m);
}

/* Bad input: each with its message. */
static void expect_bad(tsg_model *m, const char *what, const char *needle)
{
    char msg[256] = "";
    tsg_status st = tsg_model_finalise(m, msg, sizeof msg);
    test_int(st, TSG_EINVAL, "%s: refused", what);
    test_int(strstr(msg, needle) != NULL, 1, "%s: message '%s' names '%s'", what, msg, needle);
    tsg_model_free(m);
}

static tsg_model *two_nodes(double x1)
{
    tsg_model *m = tsg_model_new();
    const double a[3] = { 0, 0, 0 }, b[3] = { x1, 0, 50 };
    tsg_model_add_node(m, a, NULL);
    tsg_model_add_node(m, b, NULL);
    return m;
}

static void test_bad_input(void)
{
    tsg_model *m;
    const double f[3] = { 1, 0, 0 };
    m = two_nodes(0);
    tsg_model_add_strut_nodes(m, 0, 0, 0, NULL);
    expect_bad(m, "a strut on one node", "strut 1: joins node 1 to itself");
    m = two_nodes(0);
    tsg_model_add_strut_nodes(m, 0, 2, 0, NULL);
    expect_bad(m, "a strut to a missing node", "strut 1: node 3 out of range");
    m = two_nodes(0);
    tsg_model_add_tie_nodes(m, 1, 1, 1, 1, TSG_TIE_SPRING, NULL, NULL);
    expect_bad(m, "a tie on one node", "tie 1: joins node 2 to itself");
    m = tsg_model_new();
    {
        const double a[3] = { 1, 2, 3 };
        tsg_model_add_node(m, a, NULL);
        tsg_model_add_node(m, a, NULL);
    }
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    expect_bad(m, "a strut of zero length", "strut 1: zero length");
    m = two_nodes(0);
    tsg_model_support(m, 5, TSG_SUPPORT_Z);
    expect_bad(m, "a support on a missing node", "support on node 6: no such node");
    m = two_nodes(0);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_ALL);
    tsg_model_support(m, 1, TSG_SUPPORT_ALL);
    expect_bad(m, "a strut between two pinned nodes", "both its nodes 1 and 2 fully supported");
    m = two_nodes(10);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_Y | TSG_SUPPORT_Z);
    tsg_model_add_node_load(m, 1, f);
    expect_bad(m, "an unbalanced force along a free translation", "net force 1 along x");
    m = two_nodes(0);
    tsg_model_add_node_load(m, 7, f);
    expect_bad(m, "a load on a missing node", "load 1: node 8 out of range");
    m = two_nodes(10);
    {
        const double c[3] = { 5, 5, 5 };
        tsg_model_add_node(m, c, NULL);
    }
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    expect_bad(m, "a node on no member", "node 3: belongs to no strut and no tie");
    m = two_nodes(10);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_add_bar_nodes(m, 1, 1, 1, 10, NULL);
    expect_bad(m, "an elastic strut on one node", "strut 2: joins node 2 to itself");
    m = two_nodes(10);
    tsg_model_add_bar_nodes(m, 0, 2, 1, 10, NULL);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    expect_bad(m, "an elastic strut to a missing node", "strut 1: node 3 out of range");
    m = two_nodes(10);
    tsg_model_add_bar_nodes(m, 0, 1, 1, 10, NULL);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_ALL);
    tsg_model_support(m, 1, TSG_SUPPORT_ALL);
    expect_bad(m, "a rigid strut after an elastic one, both nodes pinned",
               "strut 2: both its nodes 1 and 2 fully supported");
    m = two_nodes(10);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_X | TSG_SUPPORT_Y);
    tsg_model_set_gravity(m, 2);
    expect_bad(m, "gravity on a structure free along z", "net force -2 along z");
    m = two_nodes(0);
    test_int(tsg_model_set_gravity(m, -1), TSG_EINVAL, "a negative strut weight: refused at once");
    test_int(tsg_model_add_bar_nodes(m, 0, 1, 0, 1, NULL), TSG_EINVAL,
             "an elastic strut of zero stiffness: refused at once");
    tsg_model_free(m);
    m = two_nodes(0);
    test_int(tsg_model_add_strut_nodes(m, 0, 1, -1, NULL), TSG_EINVAL,
             "a negative strut length: refused at once");
    test_int(tsg_model_add_tie_nodes(m, 0, 1, 0, 1, TSG_TIE_SPRING, NULL, NULL), TSG_EINVAL,
             "a tie of zero stiffness: refused at once");
    tsg_model_free(m);
}

int main(void)
{
    test_thesis_layout();
    test_free_prism();
    test_rigid_invariance();
    test_class2();
    test_cable_net();
    test_near_pole();
    test_example1_nodes();
    test_bars_gravity();
    test_bad_input();
    return test_summary("nodes");
}
