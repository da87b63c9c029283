/* SPDX-License-Identifier: MIT */
/* tsg_path on structures of nodes and members (src/analysis/path_nodes.c),
   each against an independent reference:
   - Example 1 written as nodes (tests/nodes/example1_nodes.json) along its
     path against the thesis format's path of problems/example1.json (the
     thesis' strut j is nodes 2j-1, 2j): the same load factors, every node
     to 1e-10 of the strut length, every tension to 1e-10 of the largest,
     the smallest eigenvalue (the same metric: the displacements of every
     base and top) to 1e-8 relative, and its bifurcation at the same load
     factor to 1e-10;
   - problems/slack_lateral.json written as nodes: the thesis format's
     slack events and fold at the same load factors to 1e-10, the
     snap-through to the thesis path's state and the events after it;
   - the snap-through of the class-2 structure: a minimum by
     tsg_verify_nodes and tsg_stability_nodes, and the path on to load
     factor 1, where solve's fixed steps end (so for the two-stage tower);
   - tests/path/cable4_snap.json written as nodes: the snap target below
     the floor, and followed past the fold the thesis format's floor and
     contact events, each state at its threshold;
   - the end state of a node model's path equals tsg_solve's last state of
     the same problem to 1e-9, with the same stability index (the
     free-floating prism, the cable net, Example 1 as nodes);
   - the same problem in metres gives the same events at the same load
     factors and the nodes x 1e-3;
   - a fold of a class-2 structure with a shared node (an equality
     constraint, tests/nodes/class2.json): the located load factor against
     the vertex of the parabola through the three points of largest load
     factor of the same branch followed in short steps (a finite-difference
     estimate of the limit point, error O(h^2)); every point verified;
   - what the path does not do on a structure of nodes is refused with
     TSG_EINVAL. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

/* |D H D (v / D)| / (|D H D| |v / D|) on the free coordinates at event e:
   H the Hessian of Pi from tsg_energy (not the path's spectrum), D the
   coordinate scales (the longest strut on a position, 1 on an angle), v
   the event's critical eigenvector; zero where H v = 0. */
static double hv_ratio(const tsg_path_result *r, const tsg_event *e)
{
    const tsg_model *m = tsg_path_model(r);
    const size_t nq = tsg_model_nq(m), nb = tsg_model_nbodies(m);
    const double L = tsg_model_longest(m);
    double *H = calloc(nq * nq, sizeof *H), *lv = calloc(TSG_LV * nb, sizeof *lv);
    double *D = calloc(nq, sizeof *D), hn = 0, hv = 0, vn = 0, out = NAN;
    unsigned char *held = calloc(nq, 1);
    size_t i, j, b, off, nc, node;
    int strut;
    if (!H || !lv || !D || !held || !e->eigvec)
        goto done;
    for (b = 0; b < nb; b++) {
        tsg_model_body(m, b, &off, &nc, &strut, &node);
        for (i = 0; i < nc; i++)
            D[off + i] = strut && i + 2 >= nc ? 1 : L;
    }
    tsg_model_held(m, held);
    if (tsg_model_load_vector(m, e->load_factor, e->q, lv) != TSG_OK ||
        tsg_energy(m, lv, e->q, NULL, NULL, H) != TSG_OK)
        goto done;
    for (i = 0; i < nq; i++) {
        double sum = 0;
        if (held[i])
            continue;
        for (j = 0; j < nq; j++)
            if (!held[j]) {
                const double h = D[i] * H[i * nq + j] * D[j];
                sum += h * e->eigvec[j] / D[j];
                hn += h * h;
            }
        hv += sum * sum;
        vn += (e->eigvec[i] / D[i]) * (e->eigvec[i] / D[i]);
    }
    out = sqrt(hv) / (sqrt(hn) * sqrt(vn));
done:
    free(H), free(lv), free(D), free(held);
    return out;
}

static tsg_path_result *run_path(tsg_problem *p, const tsg_path_options *po, const char *label)
{
    tsg_path_result *r = NULL;
    char msg[512] = "";
    tsg_status st = tsg_path(p, po, &r, msg, sizeof msg);
    if (!r)
        printf("  %s: tsg_path failed: %s (%s)\n", label, tsg_strerror(st), msg);
    return r;
}

/* Node positions of every point (3 nnodes) of a path result. */
static void nodes_at(const tsg_path_result *r, const double *q, double *x)
{
    tsg_model_node_positions(tsg_path_model(r), q, x);
}

static void test_example1(void)
{
    tsg_problem *pt = load("problems/example1.json"), *pn = load("tests/nodes/example1_nodes.json");
    tsg_path_options po;
    tsg_path_result *rt, *rn;
    size_t i, k, np, nbif_t = 0, nbif_n = 0;
    double xerr = 0, lerr = 0, terr = 0, tmax = 0, eerr = 0, xt[18], xn[18];
    tsg_path_options_default(&po);
    rt = pt ? run_path(pt, &po, "example1") : NULL;
    rn = pn ? run_path(pn, &po, "example1_nodes") : NULL;
    if (!rt || !rn) {
        test_int(0, 1, "Example 1: both paths computed");
        goto out;
    }
    np = tsg_path_npoints(rt);
    test_int(tsg_path_status(rn), TSG_OK, "Example 1 as nodes: the path reaches load factor 1");
    test_int((long)tsg_path_npoints(rn), (long)np,
             "Example 1 as nodes: as many points as the thesis format's path (the same steps)");
    for (i = 0; i < np && i < tsg_path_npoints(rn); i++) {
        const tsg_path_point *a = tsg_path_point_at(rt, i), *b = tsg_path_point_at(rn, i);
        const tsg_model *mt = tsg_path_model(rt), *mn = tsg_path_model(rn);
        double lt[9], ln[9];
        nodes_at(rt, a->q, xt);
        nodes_at(rn, b->q, xn);
        for (k = 0; k < 18; k++)
            xerr = fmax(xerr, fabs(xt[k] - xn[k]) / 100);
        lerr = fmax(lerr, fabs(a->load_factor - b->load_factor));
        tsg_model_tie_lengths(mt, a->q, lt);
        tsg_model_tie_lengths(mn, b->q, ln);
        for (k = 0; k < 9; k++) {
            double ta = tsg_tie_tension(tsg_model_tie(mt, k), lt[k]);
            double tb = tsg_tie_tension(tsg_model_tie(mn, k), ln[k]);
            terr = fmax(terr, fabs(ta - tb));
            tmax = fmax(tmax, fabs(ta));
        }
        eerr = fmax(eerr, fabs(a->min_eig - b->min_eig) / fabs(a->min_eig));
        test_int((long)b->index, (long)a->index, "Example 1 as nodes: point %zu's index", i);
    }
    test_le(lerr, 1e-10, "Example 1 as nodes: every point's load factor equals the thesis path's");
    test_le(xerr, 1e-10,
            "Example 1 as nodes: every node of every point equals the thesis path's E_j, A_j "
            "(relative to the strut length)");
    test_le(terr, 1e-10 * tmax, "Example 1 as nodes: every tension equals the thesis path's (N)");
    test_le(eerr, 1e-8,
            "Example 1 as nodes: the smallest eigenvalue (the metric of the node "
            "displacements) equals the thesis path's, relative");
    for (i = 0; i < tsg_path_nevents(rt); i++) {
        const tsg_event *a = tsg_path_event(rt, i);
        if (a->kind != TSG_EVENT_BIFURCATION)
            continue;
        nbif_t++;
        for (k = 0; k < tsg_path_nevents(rn); k++) {
            const tsg_event *b = tsg_path_event(rn, k);
            if (b->kind != TSG_EVENT_BIFURCATION)
                continue;
            nbif_n++;
            test_rel(b->load_factor, a->load_factor, 1e-10,
                     "Example 1 as nodes: the bifurcation's load factor is the thesis path's");
            test_int(b->located, 1, "Example 1 as nodes: the bifurcation is located");
            test_le(hv_ratio(rn, b), 1e-6,
                    "Example 1 as nodes: H v = 0 at the bifurcation (H from tsg_energy, v its "
                    "critical eigenvector; relative, scaled coordinates)");
            test_int((long)b->index_after, (long)a->index_after,
                     "Example 1 as nodes: negative eigenvalues past the bifurcation");
            nodes_at(rt, a->q, xt);
            nodes_at(rn, b->q, xn);
            xerr = 0;
            for (k = 0; k < 18; k++)
                xerr = fmax(xerr, fabs(xt[k] - xn[k]) / 100);
            /* at a bifurcation the Hessian is singular in the crossing's
               directions: a state known to ftol of its residual is known
               there only to ftol over the crossing eigenvalue, which is
               zero to event_tol; the load factor is the event's answer,
               the state agrees to about 1e-8 of the strut length */
            test_le(xerr, 1e-7,
                    "Example 1 as nodes: the state at the bifurcation is the thesis "
                    "path's (relative to the strut length; ill-conditioned there)");
            break;
        }
    }
    test_int((long)nbif_n, (long)nbif_t,
             "Example 1 as nodes: as many bifurcations as the thesis path (its contact events "
             "are the thesis format's only)");
out:
    tsg_path_result_free(rt), tsg_path_result_free(rn);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

/* slack_lateral as nodes against the thesis format's path of the same
   problem (the thesis path and its snap-through, src/analysis/path_fold.c,
   are the reference: another model, another minimiser): every event, the
   fold's snap-through (Pi, the state, a minimum) and the path after it. */
static void test_slack_fold(void)
{
    tsg_problem *pt = load("problems/slack_lateral.json"),
                *pn = load("tests/path/nodes/slack_lateral_nodes.json");
    tsg_path_options po;
    tsg_path_result *rt, *rn;
    size_t i, k;
    double xt[18], xn[18], xerr;
    tsg_path_options_default(&po);
    rt = pt ? run_path(pt, &po, "slack_lateral") : NULL;
    rn = pn ? run_path(pn, &po, "slack_lateral_nodes") : NULL;
    if (!rt || !rn) {
        test_int(0, 1, "slack_lateral: both paths computed");
        goto out;
    }
    test_int(tsg_path_status(rn), TSG_OK,
             "slack_lateral as nodes: the path snaps through at its fold and reaches load "
             "factor 1, as the thesis format's");
    test_int((long)tsg_path_nevents(rn), (long)tsg_path_nevents(rt),
             "slack_lateral as nodes: as many events as the thesis path (slack x 3, the fold, "
             "slack x 2 after the snap-through)");
    for (i = 0; i < tsg_path_nevents(rt) && i < tsg_path_nevents(rn); i++) {
        const tsg_event *a = tsg_path_event(rt, i), *b = tsg_path_event(rn, i);
        test_int(b->kind, a->kind, "slack_lateral as nodes: event %zu is a %s", i,
                 tsg_event_kind_name(a->kind));
        test_rel(b->load_factor, a->load_factor, 1e-10,
                 "slack_lateral as nodes: event %zu (%s) at the thesis path's load factor", i,
                 tsg_event_kind_name(a->kind));
        test_int((long)b->branch, (long)a->branch, "slack_lateral as nodes: event %zu's branch", i);
        if (a->kind == TSG_EVENT_SLACK)
            test_int((long)b->which, (long)a->which, "slack_lateral as nodes: event %zu's tie", i);
        if (a->kind != TSG_EVENT_FOLD)
            continue;
        test_le(hv_ratio(rn, b), 1e-6,
                "slack_lateral as nodes: H v = 0 at the fold (H from tsg_energy, v its "
                "critical eigenvector; relative, scaled coordinates)");
        test_rel(b->load_alignment, a->load_alignment, 1e-6,
                 "slack_lateral as nodes: the fold's load alignment is the thesis path's "
                 "(the same metric)");
        test_int(b->snap && a->snap, 1,
                 "slack_lateral as nodes: both paths snap through from the fold");
        if (!b->snap || !a->snap)
            continue;
        test_int(b->snap_class, TSG_STAB_MINIMUM,
                 "slack_lateral as nodes: the snap-through reaches a minimum");
        test_int(b->snap_valid, 1, "slack_lateral as nodes: ... physically valid");
        /* Pi at a minimum is stationary: the two minimisers' states agree
           to ftol, Pi to its square */
        test_rel(b->snap_pi, a->snap_pi, 1e-10,
                 "slack_lateral as nodes: Pi after the snap-through is the thesis path's "
                 "(the thesis model's descent-Newton, path_fold.c)");
        test_le(b->snap_pi - b->pi, -1,
                "slack_lateral as nodes: Pi drops in the snap-through (N mm)");
        nodes_at(rt, a->snap_q, xt);
        nodes_at(rn, b->snap_q, xn);
        xerr = 0;
        for (k = 0; k < 18; k++)
            xerr = fmax(xerr, fabs(xt[k] - xn[k]) / 100);
        test_le(xerr, 1e-9,
                "slack_lateral as nodes: the state it snaps to is the thesis path's (every "
                "node, relative to the strut length)");
        /* the largest node displacement of the jump against the nodes */
        xerr = 0;
        nodes_at(rn, b->q, xt);
        for (k = 0; k < 6; k++)
            xerr =
                fmax(xerr, sqrt((xt[3 * k] - xn[3 * k]) * (xt[3 * k] - xn[3 * k]) +
                                (xt[3 * k + 1] - xn[3 * k + 1]) * (xt[3 * k + 1] - xn[3 * k + 1]) +
                                (xt[3 * k + 2] - xn[3 * k + 2]) * (xt[3 * k + 2] - xn[3 * k + 2])));
        test_rel(b->snap_max_jump, xerr, 1e-12,
                 "slack_lateral as nodes: the snap's largest jump is its largest node "
                 "displacement (mm)");
    }
    {
        const tsg_path_point *a = tsg_path_point_at(rt, tsg_path_npoints(rt) - 1),
                             *b = tsg_path_point_at(rn, tsg_path_npoints(rn) - 1);
        nodes_at(rt, a->q, xt);
        nodes_at(rn, b->q, xn);
        xerr = 0;
        for (k = 0; k < 18; k++)
            xerr = fmax(xerr, fabs(xt[k] - xn[k]) / 100);
        test_abs(b->load_factor, 1, 0, "slack_lateral as nodes: the last load factor");
        test_le(xerr, 1e-9,
                "slack_lateral as nodes: the last state after the snap-through is the thesis "
                "path's (every node, relative to the strut length)");
    }
out:
    tsg_path_result_free(rt), tsg_path_result_free(rn);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

/* The unit of length: the same problem in metres (lengths x 1e-3, spring
   constants x 1e3) gives the same events at the same load factors, the
   same tensions and the nodes x 1e-3 (BRIEF: answers do not depend on the
   choice of units). */
static void test_units(void)
{
    tsg_problem *pa = load("tests/path/nodes/slack_lateral_nodes.json"),
                *pb = load("tests/path/nodes/slack_lateral_nodes_m.json");
    tsg_path_options po;
    tsg_path_result *ra, *rb;
    size_t i, k;
    double lerr = 0, xerr = 0, xa[18], xb[18];
    tsg_path_options_default(&po);
    ra = pa ? run_path(pa, &po, "mm") : NULL;
    rb = pb ? run_path(pb, &po, "m") : NULL;
    if (!ra || !rb) {
        test_int(0, 1, "units: both paths computed");
        goto out;
    }
    test_int((long)tsg_path_nevents(rb), (long)tsg_path_nevents(ra),
             "units: in metres as many events as in millimetres");
    for (i = 0; i < tsg_path_nevents(ra) && i < tsg_path_nevents(rb); i++) {
        const tsg_event *a = tsg_path_event(ra, i), *b = tsg_path_event(rb, i);
        test_int(b->kind, a->kind, "units: event %zu is a %s in both", i,
                 tsg_event_kind_name(a->kind));
        lerr = fmax(lerr, fabs(a->load_factor - b->load_factor));
        nodes_at(ra, a->q, xa);
        nodes_at(rb, b->q, xb);
        for (k = 0; k < 18; k++)
            xerr = fmax(xerr, fabs(xa[k] * 1e-3 - xb[k]) / 0.1);
    }
    test_le(lerr, 1e-10, "units: every event at the same load factor in metres");
    test_le(xerr, 1e-9,
            "units: every event's nodes in metres are those in millimetres x 1e-3 "
            "(relative to the strut length)");
out:
    tsg_path_result_free(ra), tsg_path_result_free(rb);
    tsg_problem_free(pa), tsg_problem_free(pb);
}

static void test_end_equals_solve(const char *file)
{
    tsg_problem *p = load(file);
    tsg_path_options po;
    tsg_path_result *r;
    tsg_result *s;
    double x[3 * 64], err = 0;
    size_t k, nn;
    if (!p)
        return;
    tsg_path_options_default(&po);
    r = run_path(p, &po, file);
    s = solve_checked(p, file);
    if (r && s) {
        const tsg_path_point *e = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
        const tsg_step *last = tsg_result_step(s, tsg_result_nsteps(s) - 1);
        const double L = tsg_model_longest(tsg_path_model(r));
        nn = tsg_model_nnodes(tsg_path_model(r));
        test_int(tsg_path_status(r), TSG_OK, "%s: the path reaches load factor 1", file);
        test_abs(e->load_factor, 1, 0, "%s: the path's last load factor", file);
        /* the class by another code and metric: tsg_stability_nodes (the
           scaled coordinates), solve's; the inertia does not depend on it */
        test_int((long)e->index, (long)last->stab_index,
                 "%s: the path's last index equals solve's stability index", file);
        if (nn <= 64) {
            nodes_at(r, e->q, x);
            for (k = 0; k < 3 * nn; k++)
                err = fmax(err, fabs(x[k] - last->nodes[k]) / L);
            test_le(err, 1e-9,
                    "%s: the path's end equals solve's last state (every node, relative to "
                    "the longest strut)",
                    file);
        }
    } else {
        test_int(0, 1, "%s: path and solve computed", file);
    }
    tsg_path_result_free(r);
    tsg_result_free(s);
    tsg_problem_free(p);
}

static void test_fold_class2(void)
{
    tsg_problem *p = load("tests/nodes/class2.json");
    tsg_path_options po;
    tsg_path_result *r0, *r1;
    size_t i, best = 0;
    double fold = NAN, worst = 0;
    if (!p)
        return;
    tsg_path_options_default(&po);
    r0 = run_path(p, &po, "class2");
    po.after_fold = TSG_AFTER_FOLD_FOLLOW;
    po.h_max = 5e-4;
    po.max_points = 2000; /* past the fold, not the whole branch */
    r1 = run_path(p, &po, "class2, followed in short steps");
    if (!r0 || !r1) {
        test_int(0, 1, "class2: both paths computed");
        goto out;
    }
    test_int(tsg_path_nevents(r0) >= 1 && tsg_path_event(r0, 0)->kind == TSG_EVENT_FOLD, 1,
             "class2: the path meets a fold");
    if (tsg_path_nevents(r0) >= 1)
        fold = tsg_path_event(r0, 0)->load_factor;
    for (i = 0; i < tsg_path_npoints(r1); i++) {
        const tsg_path_point *pt = tsg_path_point_at(r1, i);
        worst = fmax(worst, pt->residual_max / pt->residual_scale);
        if (pt->branch == 0 && pt->load_factor > tsg_path_point_at(r1, best)->load_factor)
            best = i;
    }
    test_le(worst, p ? tsg_problem_options_const(p)->ftol : 0,
            "class2: every point's verified residual within ftol of its yardstick");
    if (best > 0 && best + 1 < tsg_path_npoints(r1)) {
        /* the parabola lambda(s) through the three points of largest load
           factor (arclength s), its vertex */
        const tsg_path_point *a = tsg_path_point_at(r1, best - 1), *b = tsg_path_point_at(r1, best),
                             *c = tsg_path_point_at(r1, best + 1);
        const double s0 = a->arclength, s1 = b->arclength, s2 = c->arclength;
        const double d1 = (b->load_factor - a->load_factor) / (s1 - s0);
        const double d2 = (c->load_factor - b->load_factor) / (s2 - s1);
        const double c2 = (d2 - d1) / (s2 - s0), c1 = d1 - c2 * (s0 + s1);
        const double sv = -c1 / (2 * c2);
        const double vertex = a->load_factor + d1 * (sv - s0) + c2 * (sv - s0) * (sv - s1);
        /* steps of 5e-4 in arclength; the parabola's error in the vertex
           is of the order of the step squared times the change of the
           curvature: 7e-7 relative with steps of 2e-3, so 1e-7 at 5e-4 */
        test_rel(fold, vertex, 1e-7,
                 "class2: the fold's load factor against the vertex of the parabola through "
                 "the three highest points of the followed branch");
        test_le(b->load_factor, fold * (1 + 1e-10),
                "class2: no point of the followed branch lies beyond the fold's load factor");
    } else {
        test_int(0, 1, "class2: the followed branch turns back");
    }
out:
    tsg_path_result_free(r0), tsg_path_result_free(r1);
    tsg_problem_free(p);
}

/* The snap-through of the class-2 structure at its fold: a minimum by
   tsg_verify_nodes and tsg_stability_nodes (solve's stability class, not
   the path's spectrum), Pi lower than at the fold, and the path on to load
   factor 1 (its end against tsg_solve's fixed steps, whose step from 0.5
   to 0.75 lands on the branch it snaps to: test_end_equals_solve). */
static void test_snap_class2(void)
{
    tsg_problem *p = load("tests/nodes/class2.json");
    tsg_path_options po;
    tsg_path_result *r;
    const tsg_event *e;
    if (!p)
        return;
    tsg_path_options_default(&po);
    r = run_path(p, &po, "class2");
    if (!r || tsg_path_nevents(r) < 1) {
        test_int(0, 1, "class2: the path and its fold computed");
        goto out;
    }
    e = tsg_path_event(r, 0);
    test_int(tsg_path_status(r), TSG_OK,
             "class2: the path snaps through at its fold and reaches load factor 1");
    test_int(e->kind, TSG_EVENT_FOLD, "class2: the first event is the fold");
    test_int(e->snap, 1, "class2: a stable state to snap to is found");
    if (e->snap) {
        const tsg_model *m = tsg_path_model(r);
        const size_t nq = tsg_model_nq(m), nn = tsg_model_nnodes(m);
        const size_t nb = tsg_model_nbodies(m), ns = tsg_model_nstruts(m);
        double *lv = calloc(TSG_LV * nb + 1, sizeof *lv), *f = calloc(nq + 1, sizeof *f);
        double *mu = calloc(tsg_model_neq(m) + 1, sizeof *mu), *x = calloc(3 * nn, sizeof *x);
        double *sf = calloc(ns + 1, sizeof *sf), *rf = calloc(3 * nn, sizeof *rf);
        double *eig = calloc(nq + 1, sizeof *eig);
        tsg_node_check c;
        tsg_stab_class cls = TSG_STAB_UNKNOWN;
        size_t neig = 0, index = 99, k;
        const tsg_path_point *after = NULL;
        test_int(e->snap_class, TSG_STAB_MINIMUM, "class2: the path says it snaps to a minimum");
        test_int(e->snap_valid, 1,
                 "class2: the state it snaps to is physically valid (no node below the floor, "
                 "no contact)");
        test_le(e->snap_pi - e->pi, -1, "class2: Pi drops in the snap-through");
        if (lv && f && mu && x && sf && rf && eig &&
            tsg_model_load_vector(m, e->load_factor, e->snap_q, lv) == TSG_OK &&
            tsg_verify_nodes(m, lv, e->snap_q, f, mu, x, sf, rf, &c) == TSG_OK) {
            test_le(c.residual_max, tsg_problem_options_const(p)->ftol * c.residual_scale,
                    "class2: the state it snaps to is an equilibrium at the fold's load "
                    "(tsg_verify_nodes, every free coordinate)");
            test_le(c.constraint_max, 1e-9 * tsg_model_longest(m),
                    "class2: ... its struts keep their lengths and share node 2");
            test_int(tsg_stability_nodes(m, lv, e->snap_q, mu, NULL, 0, 1e-12,
                                         tsg_problem_options_const(p)->eig_tol, eig, &neig, &cls,
                                         &index),
                     TSG_OK, "class2: tsg_stability_nodes at the state it snaps to");
            test_int(cls, TSG_STAB_MINIMUM,
                     "class2: the state it snaps to is a minimum by tsg_stability_nodes");
            test_int((long)index, 0, "class2: ... index 0");
        } else {
            test_int(0, 1, "class2: the state it snaps to verified");
        }
        for (k = 0; k < tsg_path_npoints(r); k++)
            if (tsg_path_point_at(r, k)->branch == 1) {
                after = tsg_path_point_at(r, k);
                break;
            }
        test_int(after != NULL, 1, "class2: the path goes on past the fold (branch 1)");
        if (after) {
            double d = 0;
            for (k = 0; k < nq; k++)
                d = fmax(d, fabs(after->q[k] - e->snap_q[k]));
            test_abs(after->load_factor, e->load_factor, 0,
                     "class2: the first point past the fold is at the fold's load factor");
            test_abs(d, 0, 0, "class2: ... and is the state it snaps to");
        }
        free(lv), free(f), free(mu), free(x), free(sf), free(rf), free(eig);
    }
out:
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* The node index of a thesis event's member in the node format (strut j
   is nodes 2j, 2j + 1, 0-based): the top of strut j for a ground event. */
static size_t thesis_node(const tsg_event *e)
{
    return e->kind == TSG_EVENT_GROUND ? 2 * e->which + 1 : e->which;
}

/* tests/path/cable4_snap.json as nodes against the thesis format's path:
   the fold and its snap-through target below the floor (not physically
   valid: the path ends there), and followed past the fold every contact
   and floor event of the thesis path, the same members at the same load
   factor (to 1e-10), each state at its threshold (the distance recomputed
   by tsg_segment_distance from the nodes; a node's z), and
   tsg_contact_check finding the contact for a radius 1e-6 larger and not
   for one 1e-6 smaller. */
static void test_floor_contact(void)
{
    tsg_problem *pt = load("tests/path/cable4_snap.json"),
                *pn = load("tests/path/nodes/cable4_snap_nodes.json");
    tsg_path_options po;
    tsg_path_result *rt = NULL, *rn = NULL, *ft = NULL, *fn = NULL;
    size_t i, k, matched = 0, nfloor = 0, ncontact = 0;
    double x[24];
    if (!pt || !pn)
        goto out;
    tsg_path_options_default(&po);
    rt = run_path(pt, &po, "cable4_snap");
    rn = run_path(pn, &po, "cable4_snap_nodes");
    po.after_fold = TSG_AFTER_FOLD_FOLLOW;
    ft = run_path(pt, &po, "cable4_snap, followed");
    fn = run_path(pn, &po, "cable4_snap_nodes, followed");
    if (!rt || !rn || !ft || !fn || tsg_path_nevents(rt) < 1 || tsg_path_nevents(rn) < 1) {
        test_int(0, 1, "cable4: the four paths computed, with their fold");
        goto out;
    }
    {
        const tsg_event *a = tsg_path_event(rt, 0), *b = tsg_path_event(rn, 0);
        test_int(b->kind, TSG_EVENT_FOLD, "cable4 as nodes: the first event is the fold");
        test_rel(b->load_factor, a->load_factor, 1e-10,
                 "cable4 as nodes: the fold at the thesis path's load factor");
        test_int(b->snap && !b->snap_valid, 1,
                 "cable4 as nodes: a minimum to snap to, not physically valid");
        test_rel(b->snap_pi, a->snap_pi, 1e-10,
                 "cable4 as nodes: Pi of the snap target is the thesis path's");
        test_rel(b->snap_min_z, a->snap_min_z, 1e-9,
                 "cable4 as nodes: its lowest node is the thesis path's lowest top (mm, below "
                 "the floor)");
        test_int(tsg_path_status(rn), TSG_ENOCONV,
                 "cable4 as nodes: the path ends at the fold, as the thesis path");
    }
    for (i = 0; i < tsg_path_nevents(ft); i++) {
        const tsg_event *a = tsg_path_event(ft, i);
        if (a->kind != TSG_EVENT_GROUND && a->kind != TSG_EVENT_STRUT_CONTACT &&
            a->kind != TSG_EVENT_TIE_CONTACT)
            continue;
        for (k = 0; k < tsg_path_nevents(fn); k++) {
            const tsg_event *b = tsg_path_event(fn, k);
            if (b->kind == a->kind && b->which == thesis_node(a) && b->other == a->other &&
                fabs(b->load_factor - a->load_factor) <= 1e-10 * fmax(1, fabs(a->load_factor)))
                break;
        }
        test_int(k < tsg_path_nevents(fn), 1,
                 "cable4 as nodes, followed: the thesis path's %s of %zu (and %zu) at load "
                 "factor %.10g is there, at the same load factor to 1e-10",
                 tsg_event_kind_name(a->kind), a->which + 1, a->other + 1, a->load_factor);
        matched += k < tsg_path_nevents(fn);
    }
    for (k = 0; k < tsg_path_nevents(fn); k++) {
        const tsg_event *b = tsg_path_event(fn, k);
        const tsg_model *m = tsg_path_model(fn);
        const double L = tsg_model_longest(m);
        tsg_contact_report lo, hi;
        size_t na[2], nb[2];
        if (b->kind != TSG_EVENT_GROUND && b->kind != TSG_EVENT_STRUT_CONTACT &&
            b->kind != TSG_EVENT_TIE_CONTACT)
            continue;
        tsg_model_node_positions(m, b->q, x);
        if (b->kind == TSG_EVENT_GROUND) {
            nfloor++;
            test_le(fabs(x[3 * b->which + 2]), 1e-9 * L,
                    "cable4 as nodes: at ground event %zu node %zu is on the floor (|z|, mm)", k,
                    b->which + 1);
            continue;
        }
        ncontact++;
        if (b->kind == TSG_EVENT_STRUT_CONTACT)
            tsg_model_strut_nodes(m, b->which, na);
        else
            tsg_model_tie_nodes(m, b->which, na);
        tsg_model_strut_nodes(m, b->other, nb);
        test_abs(tsg_segment_distance(x + 3 * na[0], x + 3 * na[1], x + 3 * nb[0], x + 3 * nb[1],
                                      NULL, NULL),
                 b->threshold, 1e-9 * L,
                 "cable4 as nodes: at %s event %zu the axes' distance (tsg_segment_distance) "
                 "is the threshold (mm)",
                 tsg_event_kind_name(b->kind), k);
        {
            const double r = b->threshold / (b->kind == TSG_EVENT_STRUT_CONTACT ? 2 : 1);
            const int st = b->kind == TSG_EVENT_STRUT_CONTACT;
            test_int(tsg_contact_check(m, b->q, r * (1 + 1e-6), &hi) == TSG_OK &&
                         (st ? hi.struts_touch : hi.tie_through) &&
                         tsg_contact_check(m, b->q, r * (1 - 1e-6), &lo) == TSG_OK &&
                         !(st ? lo.struts_touch : lo.tie_through),
                     1,
                     "cable4 as nodes: tsg_contact_check finds the contact of event %zu (%s) "
                     "for a radius 1e-6 larger, not for one 1e-6 smaller",
                     k, st ? "struts touch" : "a tie through a strut");
        }
    }
    test_int((long)(nfloor + ncontact), (long)matched,
             "cable4 as nodes, followed: its floor and contact events are the thesis path's, "
             "and no other");
    test_ge((double)nfloor, 4, "cable4 as nodes, followed: the four tops reach the floor");
out:
    tsg_path_result_free(rt), tsg_path_result_free(rn);
    tsg_path_result_free(ft), tsg_path_result_free(fn);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

static void test_refusals(void)
{
    tsg_problem *p = load("tests/nodes/free_prism.json");
    tsg_path_options po;
    tsg_path_result *r = NULL;
    char msg[512] = "";
    if (!p)
        return;
    tsg_path_options_default(&po);
    po.branch_new = 1;
    test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
             "a node model's path refuses branch_new (the switch of branch is the thesis "
             "format's): %s",
             msg);
    test_int(r == NULL, 1, "no result on a refusal");
    tsg_problem_free(p);
}

int main(void)
{
    test_example1();
    test_slack_fold();
    test_units();
    test_end_equals_solve("tests/nodes/free_prism.json");
    test_end_equals_solve("tests/nodes/cable_net.json");
    test_end_equals_solve("tests/nodes/example1_nodes.json");
    test_fold_class2();
    test_snap_class2();
    test_floor_contact();
    test_end_equals_solve("tests/nodes/class2.json");
    /* its fold at 0.88 snapped through, the rest of the path against solve's
       fixed steps (which jump over the fold onto the same branch) */
    test_end_equals_solve("problems/nodes/tower2.json");
    test_refusals();
    return test_summary("test_path_nodes");
}
