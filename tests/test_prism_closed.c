/* SPDX-License-Identifier: MIT */
/* Closed forms of the minimal n-strut prism, reached by the solver on a
   structure of nodes and members (src/analysis/solve_nodes.c, "start":
   "settle"): n = 3, 4, 5, 6, 8, rigid struts and ties of one stiffness per
   family, free-floating (every rigid motion gauged) or with the bottom
   nodes sliding in their plane (z held, the thesis' base), settled from a
   seeded perturbed start.  References:

   - Skelton and de Oliveira, Tensegrity Systems (2009), ch. 2, after
     Kenner (Geodesic Math, 1976): the minimal n-prism (a bottom and a top
     ring of ties, n vertical ties, n struts) stands with its top polygon
     turned by alpha = pi/2 - pi/n from the bottom one, whatever its radii
     and height;
   - tnsgrt's analytic force densities (tnsgrt, src/tnsgrt/prism.py, as
     tests/test_statics.c quotes them), struts at -1, rho = r_t / r_b:
     bottom rho cos(pi/n) / cos(alpha - pi/n), top (1/rho) cos(pi/n) /
     cos(alpha - pi/n), vertical 2 cos(alpha) cos(pi/n) / cos(alpha - pi/n);
     at alpha = pi/2 - pi/n, cos(alpha - pi/n) = sin(2 pi/n): bottom
     rho / (2 sin(pi/n)), top 1 / (2 rho sin(pi/n)), vertical 1.

   Derivation (checked below against the statics module's self-stress of
   the same geometry, an independent computation: the null space of the
   equilibrium matrix by SVD).  Bottom node b_0 = (r_b, 0, 0), its ring
   neighbours at angles +-2 pi/n, its vertical tie to t_0 = (r_t cos alpha,
   r_t sin alpha, h), its strut to t_1 at angle alpha + 2 pi/n.  With force
   densities q_b, q_v and the strut's q_s: z: q_v h + q_s h = 0, so
   q_s = -q_v; tangential: q_v r_t (sin alpha - sin(alpha + 2 pi/n)) = 0,
   so alpha + 2 pi/n = pi - alpha, alpha = pi/2 - pi/n; radial: 4 q_b r_b
   sin^2(pi/n) = q_v r_t (cos alpha - cos(alpha + 2 pi/n)) = 2 q_v r_t
   sin(pi/n), so q_b = q_v rho / (2 sin(pi/n)) (the top node likewise:
   q_t = q_v / (2 rho sin(pi/n))).  In tensions, with the ring ties
   2 r sin(pi/n) long:

       t_bottom / t_vertical = r_t / l_v,   t_top / t_vertical = r_b / l_v,
       f_strut / t_vertical = l_s / l_v,

   l_v^2 = h^2 + r_b^2 + r_t^2 - 2 r_b r_t sin(pi/n) (the vertical tie),
   l_s^2 = l_v^2 + 4 r_b r_t sin(pi/n) (the strut, at angle pi/2 + pi/n).

   What is exact: the prism is designed (radii, height, the twist, a
   vertical tension), each tie family given one stiffness k and the free
   length l0 = l - t / k that carries the family's tension t at the
   designed length l; that geometry is then an equilibrium, and it is the
   one the settle reaches (isolated but for rigid motions: the minimal
   prism is super stable, Connelly and Terrell 1995, tests/test_statics.c).
   And with free lengths off the design (not known to be an equilibrium
   anywhere in particular), the closed forms hold in whatever geometry the
   settle reaches: the twist, every node of a ring at one radius, tnsgrt's
   densities and the tensions' ratios in that state's radii and lengths;
   near the start by Newton, some 30% away from it by SLSQP and Ipopt
   (free-floating and sliding, two structures that settle alike).
   Asserted, at every state: the twist of every top node to 1e-10 rad; the
   radii, the height and the vertical ties' length to 1e-10 relative (the
   design's, or one radius per ring); the force densities over the struts'
   against tnsgrt's and the tensions' and struts' ratios against the closed
   forms to 1e-9; every tie taut; the reactions of the sliding supports
   zero to 1e-9 of the largest tension; every state verified and a
   minimum; and that the start was off the twist by more than 1e-3 rad. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

#define NMAX 8

/* One designed prism: n struts, radii, height, the vertical ties' tension
   (N), and the closed forms derived above. */
typedef struct {
    size_t n;
    double rb, rt, h, tv;
    double alpha, lv, ls, ring_b, ring_t; /* twist; vertical tie, strut, ring ties */
    double tb, tt, fs;                    /* tensions of the rings, strut compression */
} design;

static design make_design(size_t n, double rb, double rt, double h, double tv)
{
    design d;
    const double sn = sin(M_PI / (double)n);
    d.n = n, d.rb = rb, d.rt = rt, d.h = h, d.tv = tv;
    d.alpha = M_PI / 2 - M_PI / (double)n;
    d.lv = sqrt(h * h + rb * rb + rt * rt - 2 * rb * rt * sn);
    d.ls = sqrt(d.lv * d.lv + 4 * rb * rt * sn);
    d.ring_b = 2 * rb * sn, d.ring_t = 2 * rt * sn;
    d.tb = tv * rt / d.lv, d.tt = tv * rb / d.lv, d.fs = tv * d.ls / d.lv;
    return d;
}

/* The designed nodes: bottom i at angle 2 pi i / n, radius r_b, z = 0; top
   i at 2 pi i / n + alpha, radius r_t, z = h (x: 6n numbers). */
static void design_nodes(const design *d, double *x)
{
    size_t i;
    for (i = 0; i < d->n; i++) {
        const double a = 2 * M_PI * (double)i / (double)d->n;
        x[3 * i] = d->rb * cos(a), x[3 * i + 1] = d->rb * sin(a), x[3 * i + 2] = 0;
        x[3 * (d->n + i)] = d->rt * cos(a + d->alpha);
        x[3 * (d->n + i) + 1] = d->rt * sin(a + d->alpha);
        x[3 * (d->n + i) + 2] = d->h;
    }
}

/* The members in the model's order: ties bottom ring (i, i+1), top ring
   (n+i, n+i+1), verticals (i, n+i); then the struts (i, n+i+1). */
static void members(size_t n, size_t *ends)
{
    size_t i;
    for (i = 0; i < n; i++) {
        ends[2 * i] = i, ends[2 * i + 1] = (i + 1) % n;
        ends[2 * (n + i)] = n + i, ends[2 * (n + i) + 1] = n + (i + 1) % n;
        ends[2 * (2 * n + i)] = i, ends[2 * (2 * n + i) + 1] = n + i;
        ends[2 * (3 * n + i)] = i, ends[2 * (3 * n + i) + 1] = n + (i + 1) % n;
    }
}

/* The derivation against the statics module: the designed geometry's
   equilibrium matrix (free-standing) has one self-stress, whose tensions
   are in the closed forms' ratios (struts compressed). */
static void check_derivation(const design *d, const char *what)
{
    const size_t n = d->n;
    double x[6 * NMAX], t[4 * NMAX];
    size_t ends[8 * NMAX], i;
    tsg_framework fw;
    tsg_eqmat *e = NULL;
    char msg[256] = "";
    double err = 0;
    design_nodes(d, x);
    members(n, ends);
    fw.nnodes = 2 * n, fw.xyz = x, fw.nmembers = 4 * n, fw.ends = ends, fw.fixed = NULL;
    if (tsg_eqmat_analyse(&fw, NULL, &e, msg, sizeof msg) != TSG_OK) {
        test_int(0, 1, "%s: the statics module analyses the design (%s)", what, msg);
        return;
    }
    test_int((long)tsg_eqmat_summary(e)->nselfstress, 1,
             "%s: the design has one self-stress (statics module)", what);
    if (tsg_eqmat_summary(e)->nselfstress == 1) {
        const double *s = tsg_eqmat_selfstress(e), v = s[2 * n];
        for (i = 0; i < n; i++) {
            t[i] = d->tb, t[n + i] = d->tt, t[2 * n + i] = d->tv, t[3 * n + i] = -d->fs;
        }
        for (i = 0; i < 4 * n; i++)
            err = fmax(err, fabs(s[i] / v - t[i] / d->tv));
        test_le(err, 1e-12,
                "%s: the self-stress over a vertical tie's is the closed forms' (r_t / l_v, "
                "r_b / l_v, -l_s / l_v)",
                what);
    }
    tsg_eqmat_free(e);
}

/* The twist of top node i over bottom node i about the axis from the
   bottom polygon's centroid to the top's (x: 6n numbers), signed by the
   right hand about that axis. */
static double twist(const double *x, size_t n, size_t i)
{
    double cb[3] = { 0, 0, 0 }, ct[3] = { 0, 0, 0 }, e[3], u[3], w[3], c[3], len = 0, ue = 0,
           we = 0;
    size_t j, k;
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++)
            cb[k] += x[3 * j + k] / (double)n, ct[k] += x[3 * (n + j) + k] / (double)n;
    for (k = 0; k < 3; k++)
        e[k] = ct[k] - cb[k], len += e[k] * e[k];
    for (k = 0; k < 3; k++) {
        e[k] /= sqrt(len);
        u[k] = x[3 * i + k] - cb[k], w[k] = x[3 * (n + i) + k] - ct[k];
        ue += u[k] * e[k], we += w[k] * e[k];
    }
    for (k = 0; k < 3; k++)
        u[k] -= ue * e[k], w[k] -= we * e[k];
    c[0] = u[1] * w[2] - u[2] * w[1], c[1] = u[2] * w[0] - u[0] * w[2],
    c[2] = u[0] * w[1] - u[1] * w[0];
    return atan2(c[0] * e[0] + c[1] * e[1] + c[2] * e[2], u[0] * w[0] + u[1] * w[1] + u[2] * w[2]);
}

/* The radius of node i about that axis, and the height of the top
   polygon's plane over the bottom's (the centroids' distance). */
static void radius_height(const double *x, size_t n, size_t i, double *r, double *h)
{
    double cb[3] = { 0, 0, 0 }, ct[3] = { 0, 0, 0 }, e[3], u[3], len = 0, ue = 0, ur = 0;
    const size_t bottom = i < n;
    size_t j, k;
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++)
            cb[k] += x[3 * j + k] / (double)n, ct[k] += x[3 * (n + j) + k] / (double)n;
    for (k = 0; k < 3; k++)
        e[k] = ct[k] - cb[k], len += e[k] * e[k];
    *h = sqrt(len);
    for (k = 0; k < 3; k++)
        e[k] /= *h, u[k] = x[3 * i + k] - (bottom ? cb[k] : ct[k]), ue += u[k] * e[k];
    for (k = 0; k < 3; k++)
        ur += (u[k] - ue * e[k]) * (u[k] - ue * e[k]);
    *r = sqrt(ur);
}

/* The designed prism d as a structure of nodes: the nodes at the design
   moved by seeded random amounts up to `perturb` strut lengths on every
   coordinate, the struts rigid of the designed length, the tie families
   (bottom ring, top ring, verticals) of stiffness k[f] and free length
   l0[f], `kind` ties, the bottom nodes held in z if `sliding`. */
static tsg_model *build(const design *d, double perturb, int sliding, tsg_tie_kind kind,
                        const double k[3], const double l0[3])
{
    const size_t n = d->n;
    tsg_model *m = tsg_model_new();
    double x[6 * NMAX];
    size_t ends[8 * NMAX], i;
    int ok = m != NULL;
    design_nodes(d, x);
    members(n, ends);
    for (i = 0; ok && i < 2 * n; i++) {
        double y[3];
        size_t c;
        for (c = 0; c < 3; c++)
            y[c] = x[3 * i + c] + urange(-perturb, perturb) * d->ls;
        if (sliding && i < n)
            y[2] = 0; /* the sliding plane z = 0 of the design */
        ok = tsg_model_add_node(m, y, NULL) == TSG_OK;
        if (ok && sliding && i < n)
            ok = tsg_model_support(m, i, TSG_SUPPORT_Z) == TSG_OK;
    }
    for (i = 0; ok && i < 3 * n; i++) {
        char name[8];
        snprintf(name, sizeof name, "%c%zu", "BTV"[i / n], i % n + 1);
        ok = tsg_model_add_tie_nodes(m, ends[2 * i], ends[2 * i + 1], k[i / n], l0[i / n], kind,
                                     name, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < n; i++)
        ok = tsg_model_add_strut_nodes(m, ends[2 * (3 * n + i)], ends[2 * (3 * n + i) + 1], d->ls,
                                       NULL) == TSG_OK;
    if (!ok) {
        tsg_model_free(m);
        return NULL;
    }
    return m;
}

/* The node-format text (docs/problem-format.md) of the prism model m with
   ties of `kind`, settled ("start": "settle") in one step, into buf (len
   bytes); 0 if it does not fit. */
static int to_json(const tsg_model *m, tsg_tie_kind kind, char *buf, size_t len)
{
    size_t at = 0, i, nodes[2];
    const char *sep;
    int w;
#define PUT(...)                                                                                   \
    do {                                                                                           \
        w = snprintf(buf + at, len - at, __VA_ARGS__);                                             \
        if (w < 0 || (size_t)w >= len - at)                                                        \
            return 0;                                                                              \
        at += (size_t)w;                                                                           \
    } while (0)
    PUT("{\"source\": \"tests/test_prism_closed.c\", \"start\": \"settle\", \"steps\": 1, "
        "\"tie_model\": \"%s\",\n \"nodes\": [",
        kind == TSG_TIE_CABLE ? "cable" : "spring");
    for (i = 0; i < tsg_model_nnodes(m); i++) {
        const double *x = tsg_model_node(m, i);
        PUT("%s[%.17g, %.17g, %.17g]", i ? ", " : "", x[0], x[1], x[2]);
    }
    PUT("],\n \"struts\": [");
    for (i = 0; i < tsg_model_nstruts(m); i++) {
        tsg_model_strut_nodes(m, i, nodes);
        PUT("%s{\"nodes\": [%zu, %zu], \"length\": %.17g}", i ? ", " : "", nodes[0] + 1,
            nodes[1] + 1, tsg_model_length(m, i));
    }
    PUT("],\n \"ties\": [");
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nodes);
        PUT("%s{\"name\": \"%s\", \"nodes\": [%zu, %zu], \"k\": %.17g, \"free_length\": "
            "%.17g}",
            i ? ", " : "", t->name, nodes[0] + 1, nodes[1] + 1, t->k, t->free_length);
    }
    PUT("],\n \"supports\": [");
    for (i = 0, sep = ""; i < tsg_model_nnodes(m); i++)
        if (tsg_model_supported(m, i)) {
            PUT("%s{\"node\": %zu, \"fix\": [\"z\"]}", sep, i + 1);
            sep = ", ";
        }
    PUT("]}\n");
#undef PUT
    return 1;
}

/* The prism d built with the tie families k, l0 (build) settled from a
   perturbed start, every state against the closed forms: the twist of
   every top node pi/2 - pi/n, and the ratios of the tensions in the
   geometry the state has (its radii r_b, r_t about the axis, its vertical
   ties' length l_v, the struts' l_s); with `designed` (l0 = l - t / k at
   the design), that geometry the design's. */
static void check_settled(const design *d, int sliding, tsg_tie_kind kind, const double k[3],
                          const double l0[3], int designed, int json, tsg_method method)
{
    const size_t n = d->n;
    const double perturb = 0.02;
    tsg_model *m = build(d, perturb, sliding, kind, k, l0);
    tsg_problem *p = NULL;
    tsg_result *r = NULL;
    char what[200], text[16384], msg[TSG_MESSAGE_MAX] = "";
    size_t s, i;
    snprintf(what, sizeof what, "%zu-prism, %s, %s, %s ties%s, %s", n,
             designed ? (d->rt == d->rb ? "designed, rho 1" : "designed, rho 1.5")
                      : "free lengths not designed",
             sliding ? "bottom sliding in z = 0" : "free-floating",
             kind == TSG_TIE_CABLE ? "cable" : "spring", json ? ", read as a node-format file" : "",
             tsg_method_name(method));
    if (!tsg_method_available(method)) {
        test_skip("test_prism_closed", what, "the method is not built in");
        tsg_model_free(m);
        return;
    }
    if (m && json) {
        /* through the reader: the text of the same model, "start": "settle" */
        if (!to_json(m, kind, text, sizeof text) ||
            tsg_read_problem_string(text, strlen(text), what, &p, msg, sizeof msg) != TSG_OK)
            test_int(0, 1, "%s: read (%s)", what, msg);
        tsg_model_free(m);
    } else if (m) {
        p = tsg_problem_alloc(m);
        if (p)
            tsg_problem_start_settle(p), tsg_problem_set_steps(p, 1);
    }
    if (!p) {
        test_int(0, 1, "%s: built", what);
        return;
    }
    test_int(tsg_problem_start_kind(p), TSG_START_SETTLE, "%s: starts by settling", what);
    tsg_problem_options(p)->method = method;
    {
        /* the start is off the closed form: its twist */
        double x0[6 * NMAX], e0 = 0;
        for (i = 0; i < 2 * n; i++)
            memcpy(x0 + 3 * i, tsg_model_node(tsg_problem_model_const(p), i), 3 * sizeof *x0);
        for (i = 0; i < n; i++)
            e0 = fmax(e0, fabs(twist(x0, n, i) - d->alpha));
        test_ge(e0, 1e-3, "%s: the start's twist is off pi/2 - pi/n (rad)", what);
    }
    r = solve_checked(p, what);
    if (r) {
        const tsg_model *rm = tsg_result_model(r);
        const tsg_options *o = tsg_problem_options_const(p);
        test_int((long)tsg_result_gauge_modes(r, NULL, NULL), sliding ? 3 : 6,
                 "%s: gauge modes (the rigid motions no support resists)", what);
        for (s = 0; s < tsg_result_nsteps(r); s++) {
            const tsg_step *st = tsg_result_step(r, s);
            double et = 0, eg = 0, eq = 0, etb = 0, ett = 0, efs = 0, ereac = 0, big = 0,
                   tmin = HUGE_VAL;
            double rb = 0, rt = 0, h = 0, ri;
            test_int(st->converged && st->residual_max <= o->ftol * st->residual_scale &&
                         st->nodal_imbalance * tsg_model_longest(rm) <=
                             o->ftol * st->residual_scale &&
                         st->constraint_max <= o->ftol * tsg_model_longest(rm),
                     1, "%s, state %zu: converged and verified (residual %.3g of %.3g)", what, s,
                     st->residual_max, o->ftol * st->residual_scale);
            test_int(st->stab_class, TSG_STAB_MINIMUM, "%s, state %zu: a minimum (index %zu)", what,
                     s, st->stab_index);
            /* the state's radii (the means; each node's against the design
               or the mean below) and height */
            for (i = 0; i < n; i++) {
                radius_height(st->nodes, n, i, &ri, &h);
                rb += ri / (double)n;
                radius_height(st->nodes, n, n + i, &ri, &h);
                rt += ri / (double)n;
            }
            for (i = 0; i < n; i++) {
                double rbi, rti;
                const double tv = st->tie_tension[2 * n + i], lv = st->tie_length[2 * n + i];
                et = fmax(et, fabs(twist(st->nodes, n, i) - d->alpha));
                radius_height(st->nodes, n, i, &rbi, &h);
                radius_height(st->nodes, n, n + i, &rti, &h);
                if (designed)
                    eg = fmax(eg, fmax(fmax(fabs(rbi - d->rb) / d->rb, fabs(rti - d->rt) / d->rt),
                                       fmax(fabs(h - d->h) / d->h, fabs(lv - d->lv) / d->lv)));
                else
                    eg = fmax(eg, fmax(fabs(rbi - rb) / rb, fabs(rti - rt) / rt));
                /* tnsgrt's densities (struts at -1) against the state's,
                   over its struts' */
                const double qs = st->strut_force[i] / d->ls,
                             den = cos(d->alpha - M_PI / (double)n), cp = cos(M_PI / (double)n),
                             rho = rt / rb;
                eq = fmax(eq, fabs(st->tie_tension[i] / st->tie_length[i] / qs - rho * cp / den));
                eq = fmax(eq, fabs(st->tie_tension[n + i] / st->tie_length[n + i] / qs -
                                   cp / (rho * den)));
                eq = fmax(eq, fabs(tv / lv / qs - 2 * cos(d->alpha) * cp / den));
                etb = fmax(etb, fabs(st->tie_tension[i] / tv - rt / lv));
                ett = fmax(ett, fabs(st->tie_tension[n + i] / tv - rb / lv));
                efs = fmax(efs, fabs(st->strut_force[i] / tv - d->ls / lv));
            }
            for (i = 0; i < 3 * n; i++) {
                big = fmax(big, fabs(st->tie_tension[i]));
                tmin = fmin(tmin, st->tie_tension[i]);
            }
            for (i = 0; i < 3 * 2 * n; i++)
                ereac = fmax(ereac, fabs(st->node_reaction[i]));
            test_le(et, 1e-10, "%s, state %zu: every top's twist is pi/2 - pi/n = %.12g (rad)",
                    what, s, d->alpha);
            if (designed)
                test_le(eg, 1e-10,
                        "%s, state %zu: the design's radii %g, %g, height %g and vertical ties "
                        "%.10g (relative)",
                        what, s, d->rb, d->rt, d->h, d->lv);
            else
                test_le(eg, 1e-10,
                        "%s, state %zu: every node at one radius in its ring, r_b %.10g, r_t "
                        "%.10g, height %.10g (relative)",
                        what, s, rb, rt, h);
            test_ge(tmin / big, 1e-3, "%s, state %zu: every tie taut (least tension over largest)",
                    what, s);
            test_le(eq, 1e-9,
                    "%s, state %zu: force densities over the struts' = tnsgrt's rho cos(pi/n) / "
                    "cos(alpha - pi/n), cos(pi/n) / (rho cos(alpha - pi/n)), 2 cos(alpha) "
                    "cos(pi/n) / cos(alpha - pi/n)",
                    what, s);
            test_le(etb, 1e-9, "%s, state %zu: t_bottom / t_vertical = r_t / l_v", what, s);
            test_le(ett, 1e-9, "%s, state %zu: t_top / t_vertical = r_b / l_v", what, s);
            test_le(efs, 1e-9,
                    "%s, state %zu: strut compression / t_vertical = l_s / l_v (q_strut = "
                    "-q_vertical)",
                    what, s);
            test_le(ereac / big, 1e-9,
                    "%s, state %zu: no reaction (self-equilibrium), over the largest tension", what,
                    s);
            if (s + 1 == tsg_result_nsteps(r))
                printf("    %s: r_b %.10g, r_t %.10g, h %.10g, l_v %.10g; t_b / t_v %.12g, t_t / "
                       "t_v %.12g, f_s / t_v %.12g\n",
                       what, rb, rt, h, st->tie_length[2 * n],
                       st->tie_tension[0] / st->tie_tension[2 * n],
                       st->tie_tension[n] / st->tie_tension[2 * n],
                       st->strut_force[0] / st->tie_tension[2 * n]);
        }
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The tie families of design d that carry its tensions at its lengths:
   stiffness k = 5 t / l, free length l0 = l - t / k = 0.8 l. */
static void designed_ties(const design *d, double k[3], double l0[3])
{
    const double t[3] = { d->tb, d->tt, d->tv }, l[3] = { d->ring_b, d->ring_t, d->lv };
    size_t f;
    for (f = 0; f < 3; f++)
        k[f] = 5 * t[f] / l[f], l0[f] = l[f] - t[f] / k[f];
}

int main(void)
{
    static const size_t ns[] = { 3, 4, 5, 6, 8 };
    size_t i;
    test_seed(2009);
    for (i = 0; i < sizeof ns / sizeof *ns; i++) {
        /* lengths in mm, tensions in N: the bottom radius 40, the height
           80, 2 N in each vertical tie; equal radii, and a top 1.5 times
           the bottom (tnsgrt's rho terms) */
        const design eq = make_design(ns[i], 40, 40, 80, 2),
                     wide = make_design(ns[i], 40, 60, 80, 2);
        /* families not designed: the wide design's stiffnesses with the
           free lengths 1.04 (bottom ring), 0.96 (top ring) and 1.02
           (verticals) times the design's; the settled geometry is not
           known beforehand, the closed forms are checked in the one it
           has */
        double ku[3], lu[3];
        const double kf[3] = { 0.1, 0.1, 0.05 },
                     lf[3] = { 0.6 * wide.ring_b, 0.5 * wide.ring_t, 0.75 * wide.lv };
        double k[3], l0[3];
        char what[64];
        snprintf(what, sizeof what, "%zu-prism, rho 1", ns[i]);
        check_derivation(&eq, what);
        snprintf(what, sizeof what, "%zu-prism, rho 1.5", ns[i]);
        check_derivation(&wide, what);
        designed_ties(&wide, ku, lu);
        lu[0] *= 1.04, lu[1] *= 0.96, lu[2] *= 1.02;
        designed_ties(&eq, k, l0);
        check_settled(&eq, 0, TSG_TIE_SPRING, k, l0, 1, 0, TSG_METHOD_NEWTON);
        designed_ties(&wide, k, l0);
        check_settled(&wide, 1, TSG_TIE_CABLE, k, l0, 1, 0, TSG_METHOD_NEWTON);
        check_settled(&wide, 0, TSG_TIE_CABLE, ku, lu, 0, 0, TSG_METHOD_NEWTON);
        check_settled(&wide, 1, TSG_TIE_SPRING, ku, lu, 0, 1, TSG_METHOD_NEWTON);
        /* far from the start: free lengths 0.6 (bottom ring), 0.5 (top
           ring) and 0.75 (verticals) of the wide design's, stiffnesses
           0.1, 0.1 and 0.05 N/mm; the settled radii and height some 30%
           off the start's.  Settled by the minimisers (Newton's line
           search on the residual, from so far, stops short on some of
           these starts, and says so) */
        check_settled(&wide, 0, TSG_TIE_CABLE, kf, lf, 0, 0, TSG_METHOD_SLSQP);
        check_settled(&wide, 1, TSG_TIE_SPRING, kf, lf, 0, 0, TSG_METHOD_IPOPT);
    }
    return test_summary("test_prism_closed");
}
