/* SPDX-License-Identifier: MIT */
/* tsg_explore on structures of nodes and members (src/analysis/explore*.c,
   docs/explore.md "Structures of nodes"), each against an independent
   reference:
   - the free-floating prism squeezed along its axis (tests/nodes/free_prism.json):
     the catalogue holds tsg_solve's final state (the same node distances and
     handedness to 1e-9 of the strut length, the same Pi and class); every
     entry's Pi recomputed here from its nodes (Pi = V - W, eqs. 3.37-3.39),
     its nodal balance from its strut forces and tensions, tsg_verify_nodes at
     its state; no two entries congruent with the same handedness (the merge
     modulo rigid motion, checked by invariants, not by the alignment);
     --symmetry cyclic and mirror leave one entry per class of the full
     catalogue under the prism's turns (and mirror), counted by invariants;
   - the same catalogue with 1 and 2 threads, bit for bit;
   - a translated copy gives the same catalogue; a turned and translated copy
     the same Pi and class for every equilibrium that several starts reach;
   - Example 1 as nodes (tests/nodes/example1_nodes.json) with the thesis'
     angle draw: its starts are the thesis format's, bit for bit; every
     entry is an equilibrium of the thesis model (the thesis format's solve
     from it stays there, with the same Pi and class); every entry verified,
     also where the floor bases are collinear;
   - the class at an equilibrium of Example 1 whose floor bases are nearly
     collinear equals the thesis model's;
   - Example 3 as nodes (tests/nodes/example3_nodes.json), turning forces:
     explored as the dead loads they give at the given nodes, computed here;
     every entry verified and checked as above; every entry an equilibrium
     of the thesis model under those loads; the entries both formats' catalogues
     hold have the same Pi and class. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"
#include "tsg_verify.h"

/* ------------------------------------------------------- helpers */

static const tsg_step *last_state(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

static tsg_catalogue *explore(const tsg_problem *p, size_t starts, size_t near, int threads,
                              tsg_directions dirs, tsg_symmetry sym, const char *what)
{
    tsg_explore_options o;
    tsg_catalogue *c = NULL;
    char msg[512] = "";
    tsg_status st;
    tsg_explore_options_default(&o);
    o.starts = starts;
    o.near_starts = near;
    o.threads = threads;
    o.directions = dirs;
    o.symmetry = sym;
    st = tsg_explore(p, &o, NULL, NULL, &c, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: tsg_explore returns TSG_OK (%s)", what, msg);
    return st == TSG_OK ? c : NULL;
}

/* The largest difference of the node distances of X and Y (nn nodes),
   and of their signed volumes (x_j - x_i) . ((x_k - x_i) x (x_l - x_i))
   over lmax^2, each over lmax: zero when Y is X moved by a proper rigid
   motion; *mirror receives the same with Y's volumes negated (zero for a
   mirror image). */
static double congruence_perm(const double *X0, const double *Y, size_t nn, double lmax,
                              const size_t *perm, double *mirror);

static double congruence(const double *X, const double *Y, size_t nn, double lmax, double *mirror)
{
    return congruence_perm(X, Y, nn, lmax, NULL, mirror);
}

/* The same with X's nodes renumbered: node perm[i] of the renumbered X is
   X's node i (perm NULL: none). */
static double congruence_perm(const double *X0, const double *Y, size_t nn, double lmax,
                              const size_t *perm, double *mirror)
{
    double d = 0, dv = 0, dm = 0, *X = malloc(3 * nn * sizeof *X);
    size_t i, j, k, l, c;
    for (i = 0; i < nn; i++)
        memcpy(X + 3 * (perm ? perm[i] : i), X0 + 3 * i, 3 * sizeof *X);
    for (i = 0; i < nn; i++)
        for (j = i + 1; j < nn; j++) {
            double a = 0, b = 0;
            for (c = 0; c < 3; c++) {
                a += (X[3 * i + c] - X[3 * j + c]) * (X[3 * i + c] - X[3 * j + c]);
                b += (Y[3 * i + c] - Y[3 * j + c]) * (Y[3 * i + c] - Y[3 * j + c]);
            }
            d = fmax(d, fabs(sqrt(a) - sqrt(b)) / lmax);
        }
    for (i = 0; i + 3 < nn; i++)
        for (j = i + 1, k = i + 2, l = i + 3; l < nn; j++, k++, l++) {
            double v[2];
            const double *P[2] = { X, Y };
            for (c = 0; c < 2; c++) {
                const double *Z = P[c];
                double a[3], b[3], e[3];
                size_t r;
                for (r = 0; r < 3; r++) {
                    a[r] = Z[3 * j + r] - Z[3 * i + r];
                    b[r] = Z[3 * k + r] - Z[3 * i + r];
                    e[r] = Z[3 * l + r] - Z[3 * i + r];
                }
                v[c] = (a[0] * (b[1] * e[2] - b[2] * e[1]) - a[1] * (b[0] * e[2] - b[2] * e[0]) +
                        a[2] * (b[0] * e[1] - b[1] * e[0])) /
                       (lmax * lmax * lmax);
            }
            dv = fmax(dv, fabs(v[0] - v[1]));
            dm = fmax(dm, fabs(v[0] + v[1]));
        }
    free(X);
    *mirror = fmax(d, dm);
    return fmax(d, dv);
}

/* The classes of catalogue c's entries under the renumberings perms
   (nperm of nn each) and, if mirror, their mirror images: the entries
   less those equivalent (invariants to 1e-7) to an earlier one. */
static size_t classes(const tsg_catalogue *c, const size_t *perms, size_t nperm, int mirror)
{
    const size_t nn = tsg_model_nnodes(tsg_catalogue_model(c));
    const double lmax = tsg_model_longest(tsg_catalogue_model(c));
    size_t k, l, g, count = 0;
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        int dup = 0;
        for (l = 0; l < k && !dup; l++)
            for (g = 0; g < nperm && !dup; g++) {
                double mir, d = congruence_perm(tsg_catalogue_entry(c, k)->nodes,
                                                tsg_catalogue_entry(c, l)->nodes, nn, lmax,
                                                perms + g * nn, &mir);
                dup = d <= 1e-7 || (mirror && mir <= 1e-7);
            }
        count += !dup;
    }
    return count;
}

/* Pi = V - W at node positions x, from the model's ties, node loads and
   dead strut forces alone (eqs. 3.37-3.39; W = sum F . x, a strut's force at
   its point of application): not tsg_energy. */
static double pi_from_nodes(const tsg_model *m, const double *x)
{
    double V = 0, W = 0;
    size_t i, c, nd[2];
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        double w = 0, ext;
        tsg_model_tie_nodes(m, i, nd);
        for (c = 0; c < 3; c++)
            w += (x[3 * nd[0] + c] - x[3 * nd[1] + c]) * (x[3 * nd[0] + c] - x[3 * nd[1] + c]);
        ext = sqrt(w) - t->free_length;
        if (t->kind == TSG_TIE_CABLE && ext < 0)
            ext = 0;
        V += 0.5 * t->k * ext * ext;
    }
    for (i = 0; i < tsg_model_nnode_loads(m); i++) {
        double F[3];
        size_t node;
        tsg_model_node_load(m, i, &node, F);
        for (c = 0; c < 3; c++)
            W += F[c] * x[3 * node + c];
    }
    for (i = 0; i < tsg_model_nloads(m); i++) {
        /* a dead force on a strut, at `at` from its first node */
        const tsg_load *l = tsg_model_load(m, i);
        const double u = l->at / tsg_model_length(m, l->strut);
        tsg_model_strut_nodes(m, l->strut, nd);
        for (c = 0; c < 3; c++)
            W += l->force[c] * ((1 - u) * x[3 * nd[0] + c] + u * x[3 * nd[1] + c]);
    }
    return V - W;
}

/* The largest nodal imbalance of entry e from its own numbers: tensions
   along the ties, strut forces (compression positive) along the struts,
   the loads and the reactions. */
static double nodal_balance(const tsg_model *m, const tsg_equilibrium *e, double *scale)
{
    const size_t nn = tsg_model_nnodes(m);
    double *b = calloc(3 * nn, sizeof *b), worst = 0;
    size_t i, c, nd[2];
    *scale = 0;
    for (i = 0; i < tsg_model_nnode_loads(m); i++) {
        double F[3];
        size_t node;
        tsg_model_node_load(m, i, &node, F);
        for (c = 0; c < 3; c++)
            b[3 * node + c] += F[c], *scale = fmax(*scale, fabs(F[c]));
    }
    for (i = 0; i < tsg_model_nloads(m); i++) {
        /* a dead force on a strut at `at` from its first node: shared by
           its nodes by the lever rule (moments about each end) */
        const tsg_load *l = tsg_model_load(m, i);
        const double u = l->at / tsg_model_length(m, l->strut);
        tsg_model_strut_nodes(m, l->strut, nd);
        for (c = 0; c < 3; c++) {
            b[3 * nd[0] + c] += (1 - u) * l->force[c];
            b[3 * nd[1] + c] += u * l->force[c];
            *scale = fmax(*scale, fabs(l->force[c]));
        }
    }
    for (i = 0; i < tsg_model_nties(m) + tsg_model_nstruts(m); i++) {
        const int tie = i < tsg_model_nties(m);
        const size_t j = tie ? i : i - tsg_model_nties(m);
        const double f = tie ? e->tie_tension[j] : -e->strut_force[j];
        double d[3], L = 0;
        if (tie)
            tsg_model_tie_nodes(m, j, nd);
        else
            tsg_model_strut_nodes(m, j, nd);
        for (c = 0; c < 3; c++)
            d[c] = e->nodes[3 * nd[1] + c] - e->nodes[3 * nd[0] + c], L += d[c] * d[c];
        L = sqrt(L);
        for (c = 0; c < 3; c++) {
            b[3 * nd[0] + c] += f * d[c] / L;
            b[3 * nd[1] + c] -= f * d[c] / L;
        }
        *scale = fmax(*scale, fabs(f));
    }
    for (i = 0; i < nn; i++)
        for (c = 0; c < 3; c++)
            worst = fmax(worst, fabs(b[3 * i + c] + e->node_reaction[3 * i + c]));
    free(b);
    return worst;
}

/* Every entry: verified; Pi recomputed from its nodes; its nodal balance;
   tsg_verify_nodes at its state within ftol of the yardsticks. */
static void check_entries(const tsg_problem *p, const tsg_catalogue *c, const char *what)
{
    const tsg_model *m = tsg_catalogue_model(c);
    const tsg_options *o = tsg_problem_options_const(p);
    const size_t nq = tsg_model_nq(m), nb = tsg_model_nbodies(m), nn = tsg_model_nnodes(m);
    const double lmax = tsg_model_longest(m);
    double *lv = calloc(TSG_LV * nb, sizeof *lv), *f = calloc(nq, sizeof *f);
    double *mu = calloc(tsg_model_neq(m) + 1, sizeof *mu), *x = calloc(3 * nn, sizeof *x);
    double *sf = calloc(tsg_model_nstruts(m) + 1, sizeof *sf), *re = calloc(3 * nn, sizeof *re);
    double dpi = 0, bal = 0, res = 0;
    size_t k, unverified = 0;
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        tsg_node_check chk;
        double pi = pi_from_nodes(m, e->nodes), scale;
        unverified += !e->verified;
        dpi = fmax(dpi, fabs(pi - e->pi) / fmax(1, fabs(pi)));
        bal = fmax(bal, nodal_balance(m, e, &scale) / (o->ftol * e->residual_scale / lmax));
        tsg_model_load_vector(m, 1.0, e->q, lv);
        if (tsg_verify_nodes(m, lv, e->q, f, mu, x, sf, re, &chk) == TSG_OK)
            res = fmax(res, chk.residual_max / (o->ftol * chk.residual_scale));
        else
            res = INFINITY;
    }
    test_int((long)unverified, 0, "%s: every one of %zu entries verified", what,
             tsg_catalogue_count(c));
    test_le(dpi, 1e-9,
            "%s: every entry's Pi equals V - W recomputed from its nodes (relative, "
            "of max(1, |Pi|))",
            what);
    test_le(bal, 1,
            "%s: every entry's nodal balance from its strut forces, tensions and reactions "
            "within ftol of its yardstick (worst, in units of it)",
            what);
    test_le(res, 1,
            "%s: tsg_verify_nodes at every entry's state: residual within ftol of its "
            "yardstick (worst, in units of it)",
            what);
    free(lv), free(f), free(mu), free(x), free(sf), free(re);
}

/* ------------------------------------------------------- the free prism */

static void test_free_prism(void)
{
    tsg_problem *p = load("tests/nodes/free_prism.json");
    /* the prism's turns by a third: strut j's nodes to strut j + 1's */
    static const size_t cyc[18] = { 0, 1, 2, 3, 4, 5, 2, 3, 4, 5, 0, 1, 4, 5, 0, 1, 2, 3 };
    tsg_catalogue *c, *cm, *cc;
    tsg_result *r;
    size_t k, l, hit = (size_t)-1, dup = 0, nn;
    double best = INFINITY, lmax;
    if (!p)
        return;
    r = solve_checked(p, "free prism");
    c = explore(p, 300, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "free prism");
    if (!r || !c) {
        tsg_result_free(r), tsg_catalogue_free(c), tsg_problem_free(p);
        return;
    }
    nn = tsg_model_nnodes(tsg_catalogue_model(c));
    lmax = tsg_model_longest(tsg_catalogue_model(c));
    {
        const tsg_step *s = last_state(r);
        for (k = 0; k < tsg_catalogue_count(c); k++) {
            double mir, d = congruence(s->nodes, tsg_catalogue_entry(c, k)->nodes, nn, lmax, &mir);
            if (d < best)
                best = d, hit = k;
        }
        test_le(best, 1e-9,
                "free prism: the catalogue holds solve's final state (node distances and "
                "signed volumes, over the strut length)");
        if (hit != (size_t)-1) {
            const tsg_equilibrium *e = tsg_catalogue_entry(c, hit);
            test_rel(e->pi, s->pi, 1e-9, "free prism: that entry's Pi is solve's");
            test_int(e->stab_class, s->stab_class, "free prism: that entry's class is solve's");
            test_int((long)e->stab_index, (long)s->stab_index,
                     "free prism: that entry's index is solve's");
            test_int(e->path_end, 1, "free prism: that entry is marked the load path's end");
        }
    }
    test_le(2, (double)tsg_catalogue_count(c),
            "free prism: more than one equilibrium found from 320 starts (at least 2)");
    check_entries(p, c, "free prism");
    /* distinct modulo rigid motion: no pair congruent with one handedness;
       the mirror pairs counted */
    for (k = 0; k < tsg_catalogue_count(c); k++)
        for (l = k + 1; l < tsg_catalogue_count(c); l++) {
            double mir, d = congruence(tsg_catalogue_entry(c, k)->nodes,
                                       tsg_catalogue_entry(c, l)->nodes, nn, lmax, &mir);
            dup += d <= 1e-7;
        }
    test_int((long)dup, 0,
             "free prism: no two entries are the same state moved rigidly (invariants to 1e-7)");
    /* modulo the structure's symmetries: the classes of the full catalogue
       under the prism's turns by a third (node renumberings), and with
       the mirror images, counted by invariants */
    cc = explore(p, 300, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_CYCLIC, "free prism, cyclic");
    cm = explore(p, 300, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_MIRROR, "free prism, mirror");
    if (cc) {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(cc, &in);
        test_int((long)in.symmetry_order, 3,
                 "free prism: --symmetry cyclic finds its 3 renumberings (the turns by a "
                 "third; ties T and B differ, and so do the loads of tops and bases)");
        test_int((long)tsg_catalogue_count(cc), (long)classes(c, cyc, 3, 0),
                 "free prism: the cyclic catalogue has one entry per class of the full one "
                 "under the turns by a third");
        check_entries(p, cc, "free prism, cyclic");
    }
    if (cm) {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(cm, &in);
        test_int((long)in.symmetry_order, 6,
                 "free prism: --symmetry mirror finds the 3 renumberings, each also "
                 "mirrored (no load off the axis, no support)");
        test_int((long)in.mirror_order, 3, "free prism: ... 3 of them mirrored");
        test_int((long)tsg_catalogue_count(cm), (long)classes(c, cyc, 3, 1),
                 "free prism: the mirror catalogue has one entry per class of the full one "
                 "under the turns by a third and the mirror");
        check_entries(p, cm, "free prism, mirror");
    }
    tsg_catalogue_free(cc);
    tsg_catalogue_free(cm);
    tsg_catalogue_free(c);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ------------------------------------------------------- threads */

static void test_threads(void)
{
    tsg_problem *p = load("tests/nodes/free_prism.json");
    tsg_catalogue *a, *b;
    size_t k, diff = 0;
    if (!p)
        return;
    a = explore(p, 200, 10, 1, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "free prism, 1 thread");
    b = explore(p, 200, 10, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "free prism, 2 threads");
    if (a && b) {
        const size_t nn = tsg_model_nnodes(tsg_catalogue_model(a));
        test_int((long)tsg_catalogue_count(b), (long)tsg_catalogue_count(a),
                 "free prism: as many entries with 2 threads as with 1");
        for (k = 0; k < tsg_catalogue_count(a) && k < tsg_catalogue_count(b); k++) {
            const tsg_equilibrium *x = tsg_catalogue_entry(a, k), *y = tsg_catalogue_entry(b, k);
            diff += x->pi != y->pi || x->first_start != y->first_start || x->starts != y->starts ||
                    x->stab_class != y->stab_class ||
                    memcmp(x->nodes, y->nodes, 3 * nn * sizeof *x->nodes) != 0;
        }
        test_int((long)diff, 0,
                 "free prism: every entry the same bit for bit with 1 and 2 threads (Pi, "
                 "nodes, starts, first start, class)");
    }
    tsg_catalogue_free(a);
    tsg_catalogue_free(b);
    tsg_problem_free(p);
}

/* ------------------------------------------------------- rigid motion */

/* The turn by th about the unit axis a (Rodrigues), row-major. */
static void turn(const double a[3], double th, double R[9])
{
    const double co = cos(th), si = sin(th);
    size_t i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            R[3 * i + j] = (i == j ? co : 0) + (1 - co) * a[i] * a[j];
    R[1] -= si * a[2], R[2] += si * a[1], R[3] += si * a[2];
    R[5] -= si * a[0], R[6] -= si * a[1], R[7] += si * a[0];
}

/* The free prism moved by x -> R x + t (R a turn by th about the unit axis
   a), its loads turned with it. */
static tsg_problem *moved_prism(const tsg_problem *p, const double a[3], double th,
                                const double t[3])
{
    const tsg_model *m = tsg_problem_model_const(p);
    tsg_model *c = tsg_model_new();
    tsg_problem *q;
    double R[9];
    size_t i, j, k, nd[2];
    turn(a, th, R);
    for (i = 0; i < tsg_model_nnodes(m); i++) {
        const double *x = tsg_model_node(m, i);
        double y[3];
        for (k = 0; k < 3; k++)
            y[k] = t[k] + R[3 * k] * x[0] + R[3 * k + 1] * x[1] + R[3 * k + 2] * x[2];
        tsg_model_add_node(c, y, NULL);
    }
    for (j = 0; j < tsg_model_nstruts(m); j++) {
        tsg_model_strut_nodes(m, j, nd);
        tsg_model_add_strut_nodes(c, nd[0], nd[1], tsg_model_length(m, j), NULL);
    }
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *e = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nd);
        tsg_model_add_tie_nodes(c, nd[0], nd[1], e->k, e->free_length, e->kind, e->name, NULL);
    }
    for (i = 0; i < tsg_model_nnode_loads(m); i++) {
        double F[3], G[3];
        size_t node;
        tsg_model_node_load(m, i, &node, F);
        for (k = 0; k < 3; k++)
            G[k] = R[3 * k] * F[0] + R[3 * k + 1] * F[1] + R[3 * k + 2] * F[2];
        tsg_model_add_node_load(c, node, G);
    }
    tsg_model_finalise(c, NULL, 0);
    q = tsg_problem_alloc(c);
    if (q)
        tsg_problem_set_steps(q, tsg_problem_steps(p));
    return q;
}

/* Each entry of the catalogue c of the moved copy, moved back by
   x -> R^T (x - t), is an equilibrium of the original problem p: its Pi
   there recomputed from the nodes is the entry's (1e-9 relative), and p's
   one-step solve from it converges there (nodes to 1e-9 of the strut
   length) with the entry's class and index.  Returns the entries that are
   not. */
static size_t back_in_original(tsg_problem *p, const tsg_catalogue *c, const double R[9],
                               const double t[3], double *dpi, double *dx)
{
    const tsg_model *m = tsg_problem_model_const(p);
    const size_t nn = tsg_model_nnodes(m);
    double *x = calloc(3 * nn, sizeof *x), *q = calloc(tsg_model_nq(m) + 1, sizeof *q);
    size_t k, i, a, bad = 0;
    *dpi = *dx = 0;
    tsg_problem_set_steps(p, 1);
    tsg_problem_options(p)->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON;
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        tsg_result *r = NULL;
        for (i = 0; i < nn; i++)
            for (a = 0; a < 3; a++)
                x[3 * i + a] = R[a] * (e->nodes[3 * i] - t[0]) +
                               R[3 + a] * (e->nodes[3 * i + 1] - t[1]) +
                               R[6 + a] * (e->nodes[3 * i + 2] - t[2]);
        *dpi = fmax(*dpi, fabs(pi_from_nodes(m, x) - e->pi) / fmax(1, fabs(e->pi)));
        if (tsg_model_state_from_nodes(m, x, q) != TSG_OK || tsg_problem_start_q(p, q) != TSG_OK ||
            tsg_solve(p, &r, NULL, 0) != TSG_OK || !r) {
            bad++;
        } else {
            const tsg_step *s = last_state(r);
            for (i = 0; i < 3 * nn; i++)
                *dx = fmax(*dx, fabs(s->nodes[i] - x[i]) / tsg_model_longest(m));
            bad +=
                !s->converged || s->stab_class != e->stab_class || s->stab_index != e->stab_index;
        }
        tsg_result_free(r);
    }
    free(x), free(q);
    return bad;
}

static void test_moved(void)
{
    static const double ez[3] = { 0, 0, 1 }, t[3] = { 1234.5, -77.25, 310 };
    const double s3 = 1 / sqrt(3.0), diag[3] = { s3, s3, s3 };
    tsg_problem *p = load("tests/nodes/free_prism.json"), *pt, *pr;
    tsg_catalogue *c, *ct = NULL, *cr = NULL;
    double R[9], dpi, dx;
    size_t k, diff = 0, bad;
    if (!p)
        return;
    pt = moved_prism(p, ez, 0, t);
    pr = moved_prism(p, diag, 1.1, t);
    c = explore(p, 400, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "free prism");
    if (pt)
        ct = explore(pt, 400, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE,
                     "free prism translated");
    if (pr)
        cr = explore(pr, 400, 20, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE,
                     "free prism turned and translated");
    if (c && ct) {
        /* the starts move with the structure: the same catalogue */
        test_int((long)tsg_catalogue_count(ct), (long)tsg_catalogue_count(c),
                 "free prism translated by (1234.5, -77.25, 310): as many entries");
        for (k = 0; k < tsg_catalogue_count(c) && k < tsg_catalogue_count(ct); k++) {
            const tsg_equilibrium *x = tsg_catalogue_entry(c, k), *y = tsg_catalogue_entry(ct, k);
            diff += !(fabs(x->pi - y->pi) <= 1e-9 * fmax(1, fabs(x->pi))) ||
                    x->stab_class != y->stab_class || x->stab_index != y->stab_index;
        }
        test_int((long)diff, 0,
                 "free prism translated: every entry's Pi (to 1e-9 relative) and class are "
                 "the untranslated one's");
    }
    if (c && cr) {
        /* the strut directions are drawn in fixed axes, so the turned copy's
           starts are other starts, and its catalogue another sample: each of
           its equilibria, turned back, is one of the original's, with its
           Pi and class */
        check_entries(pr, cr, "free prism turned and translated");
        turn(diag, 1.1, R);
        bad = back_in_original(p, cr, R, t, &dpi, &dx);
        test_int((long)bad, 0,
                 "free prism turned by 1.1 rad about (1,1,1) and translated: each of its %zu "
                 "entries, moved back, is an equilibrium of the original with its class and "
                 "index (the original's solve from it)",
                 tsg_catalogue_count(cr));
        test_le(dpi, 1e-9, "free prism turned: ... with its Pi, recomputed in the original");
        test_le(dx, 1e-9, "free prism turned: ... and the solve stays at its nodes");
        for (k = 0; k < tsg_catalogue_count(cr); k++)
            diff += (size_t)tsg_catalogue_entry(cr, k)->path_end;
        test_int((long)diff, 1, "free prism turned: one entry is its load path's end");
        for (k = 0; k < tsg_catalogue_count(cr); k++)
            if (tsg_catalogue_entry(cr, k)->path_end) {
                size_t l;
                for (l = 0; l < tsg_catalogue_count(c); l++)
                    if (tsg_catalogue_entry(c, l)->path_end)
                        test_rel(tsg_catalogue_entry(cr, k)->pi, tsg_catalogue_entry(c, l)->pi,
                                 1e-9,
                                 "free prism turned: its load path's end has the "
                                 "original's Pi");
            }
    }
    tsg_catalogue_free(c), tsg_catalogue_free(ct), tsg_catalogue_free(cr);
    tsg_problem_free(p), tsg_problem_free(pt), tsg_problem_free(pr);
}

/* ------------------------------------------------------- Example 1 */

static void test_example1(void)
{
    tsg_problem *pt = load("problems/example1.json"), *pn = load("tests/nodes/example1_nodes.json");
    tsg_explore_options o;
    tsg_catalogue *cn = NULL, *ct = NULL;
    double qt[12], qn[12];
    size_t i, k, diff = 0, bad = 0;
    double worst = 0, dpi = 0;
    if (!pt || !pn) {
        tsg_problem_free(pt), tsg_problem_free(pn);
        return;
    }
    /* the thesis' draw: a floor strut's body draws as a thesis strut */
    tsg_explore_options_default(&o);
    o.starts = 200;
    o.near_starts = 0;
    o.directions = TSG_DIRECTIONS_ANGLES;
    for (i = 0; i < o.starts; i++) {
        tsg_explore_start(pt, &o, i, qt);
        tsg_explore_start(pn, &o, i, qn);
        for (k = 0; k < 12; k++)
            diff += qt[k] != qn[k];
    }
    test_int((long)diff, 0,
             "Example 1 as nodes, --directions angles: its 200 random starts are the thesis "
             "format's, bit for bit");
    cn = explore(pn, 2000, 100, 2, TSG_DIRECTIONS_ANGLES, TSG_SYMMETRY_NONE, "Example 1 as nodes");
    ct = explore(pt, 2000, 100, 2, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE,
                 "Example 1, thesis format");
    if (cn) {
        check_entries(pn, cn, "Example 1 as nodes");
        /* each entry is an equilibrium of the thesis model: its solve from
           the entry's q (the same coordinates: floor struts in the identity
           chart) stays there */
        tsg_problem_set_steps(pt, 1);
        tsg_problem_options(pt)->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON;
        for (k = 0; k < tsg_catalogue_count(cn); k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(cn, k);
            tsg_result *r = NULL;
            const tsg_step *s;
            tsg_problem_start_q(pt, e->q);
            if (tsg_solve(pt, &r, NULL, 0) != TSG_OK || !r) {
                bad++;
                tsg_result_free(r);
                continue;
            }
            s = last_state(r);
            for (i = 0; i < 3; i++) {
                size_t c;
                for (c = 0; c < 3; c++) {
                    worst = fmax(worst, fabs(s->E[3 * i + c] - e->nodes[6 * i + c]) / 100);
                    worst = fmax(worst, fabs(s->A[3 * i + c] - e->nodes[6 * i + 3 + c]) / 100);
                }
            }
            dpi = fmax(dpi, fabs(s->pi - e->pi) / fmax(1, fabs(e->pi)));
            bad +=
                !s->converged || s->stab_class != e->stab_class || s->stab_index != e->stab_index;
            tsg_result_free(r);
        }
        test_int((long)bad, 0,
                 "Example 1 as nodes: the thesis format's solve from each of the %zu entries "
                 "converges there with the entry's class and index",
                 tsg_catalogue_count(cn));
        test_le(worst, 1e-9,
                "Example 1 as nodes: ... and stays at its nodes (E_j, A_j over the strut "
                "length)");
        test_le(dpi, 1e-9, "Example 1 as nodes: ... with its Pi (relative)");
    }
    if (cn && ct) {
        /* the same starts, but the two Newtons (the thesis' and the KKT
           one) take other paths from far starts, and reach other samples
           of the equilibria: how many, for the record */
        size_t l, both = 0;
        for (k = 0; k < tsg_catalogue_count(cn); k++)
            for (l = 0; l < tsg_catalogue_count(ct); l++)
                if (fabs(tsg_catalogue_entry(ct, l)->pi - tsg_catalogue_entry(cn, k)->pi) <=
                    1e-9 * fmax(1, fabs(tsg_catalogue_entry(cn, k)->pi))) {
                    both++;
                    break;
                }
        printf("# Example 1, 2100 starts: %zu equilibria in the thesis format, %zu as nodes, "
               "%zu of these with a Pi of the thesis format's\n",
               tsg_catalogue_count(ct), tsg_catalogue_count(cn), both);
    }
    tsg_catalogue_free(cn), tsg_catalogue_free(ct);
    /* its relabellings are the thesis format's turns about the axis */
    cn = explore(pn, 50, 0, 1, TSG_DIRECTIONS_ANGLES, TSG_SYMMETRY_CYCLIC, "Example 1 as nodes");
    ct =
        explore(pt, 50, 0, 1, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_CYCLIC, "Example 1, thesis format");
    if (cn && ct) {
        tsg_catalogue_info a, b;
        tsg_catalogue_info_get(cn, &a);
        tsg_catalogue_info_get(ct, &b);
        test_int((long)a.symmetry_order, (long)b.symmetry_order,
                 "Example 1 as nodes, --symmetry cyclic: as many relabellings as the thesis "
                 "format's turns (%zu)",
                 b.symmetry_order);
    }
    tsg_catalogue_free(cn), tsg_catalogue_free(ct);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

/* An equilibrium of Example 1 (found by explore) whose floor bases are
   collinear to 1e-10: the turn about their line is nearly admissible.  Its
   class as a structure of nodes equals the thesis model's (which knows no
   such motion); the gauge modes were once lost there (src/physics/rigid.c). */
static void test_collinear_bases(void)
{
    static const double q[12] = { 35.847514467879165, -8.892218217168434,  -1.9472296752130522,
                                  1.2735203339274057, 57.43798302734351,   -2.7410140801067358,
                                  -0.551774300542447, 1.0729549875551132,  186.8458239638432,
                                  34.12775717474538,  -1.6673314748378218, -1.8495786072234515 };
    tsg_problem *pt = load("problems/example1.json"), *pn = load("tests/nodes/example1_nodes.json");
    tsg_problem *ps[2] = { pt, pn };
    tsg_result *r[2] = { NULL, NULL };
    int j;
    if (!pt || !pn) {
        tsg_problem_free(pt), tsg_problem_free(pn);
        return;
    }
    for (j = 0; j < 2; j++) {
        tsg_problem_set_steps(ps[j], 1);
        tsg_problem_options(ps[j])->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON;
        tsg_problem_start_q(ps[j], q);
        tsg_solve(ps[j], &r[j], NULL, 0);
    }
    if (r[0] && r[1]) {
        const tsg_step *a = last_state(r[0]), *b = last_state(r[1]);
        test_int(a->converged && b->converged, 1,
                 "collinear bases: both formats converge at the equilibrium");
        test_int(b->stab_class, a->stab_class,
                 "collinear bases: the node model's class is the thesis model's (%s)",
                 tsg_stab_class_name(a->stab_class));
        test_int((long)b->stab_index, (long)a->stab_index,
                 "collinear bases: the node model's index is the thesis model's");
        test_int((long)b->neig, (long)a->neig,
                 "collinear bases: as many eigenvalues (three rigid modes removed in both)");
    } else {
        test_int(0, 1, "collinear bases: both formats solve from the equilibrium");
    }
    tsg_result_free(r[0]), tsg_result_free(r[1]);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

/* The draw of the directions by name (tsg_explore_options_set, as a
   language binding sets it): 2 is the sphere, 3 no draw. */
static void test_options(void)
{
    tsg_explore_options o;
    tsg_explore_options_default(&o);
    test_int(o.directions, TSG_DIRECTIONS_AUTO, "explore options: directions default AUTO");
    test_int(tsg_explore_options_set(&o, "directions", 2, NULL, 0), TSG_OK,
             "explore options: \"directions\" 2 accepted");
    test_int(o.directions, TSG_DIRECTIONS_SPHERE, "explore options: ... it is the sphere");
    test_int(tsg_explore_options_set(&o, "directions", 3, NULL, 0), TSG_EINVAL,
             "explore options: \"directions\" 3 refused");
    test_int(o.directions, TSG_DIRECTIONS_SPHERE, "explore options: ... and left unchanged");
}

/* ------------------------------------------------------- Example 3 */

/* Example 3 as nodes (tests/nodes/example3_nodes.json): turning forces of
   16 N at the tops, their directions from the start (the given nodes), as
   the thesis format's explore takes them (docs/explore.md). */
static void test_example3(void)
{
    tsg_problem *pt = load("problems/example3.json"), *pn = load("tests/nodes/example3_nodes.json");
    tsg_catalogue *cn = NULL, *ct = NULL;
    tsg_problem *pd = NULL;
    size_t i, k, l, bad = 0, both = 0, agree = 0;
    double worst = 0, dpi = 0, dload = 0, dboth = 0;
    if (!pt || !pn) {
        tsg_problem_free(pt), tsg_problem_free(pn);
        return;
    }
    cn = explore(pn, 100, 20, 1, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "Example 3 as nodes");
    ct =
        explore(pt, 100, 20, 1, TSG_DIRECTIONS_AUTO, TSG_SYMMETRY_NONE, "Example 3, thesis format");
    if (cn) {
        /* the dead loads explored: 16 N at each top, at the polar angle of
           its given node plus 270 degrees (Section 4.5, docs/model.md
           erratum 6), computed here from the file's nodes */
        const tsg_model *m = tsg_catalogue_model(cn);
        const tsg_model *m0 = tsg_problem_model_const(pn);
        size_t nd[2];
        test_int((long)tsg_model_nloads(m), 6,
                 "Example 3 as nodes: the catalogue's model has 6 "
                 "strut loads");
        for (k = 0; k < tsg_model_nloads(m); k++) {
            const tsg_load *ld = tsg_model_load(m, k);
            const double *P;
            double th;
            tsg_model_strut_nodes(m0, ld->strut, nd);
            P = tsg_model_node(m0, nd[1]);
            th = atan2(P[1], P[0]) + 1.5 * M_PI;
            dload =
                fmax(dload, ld->kind != TSG_LOAD_DEAD ? INFINITY
                                                      : fmax(fabs(ld->force[0] - 16 * cos(th)),
                                                             fabs(ld->force[1] - 16 * sin(th))) /
                                                            16);
            dload = fmax(dload, fabs(ld->force[2]));
        }
        test_le(dload, 1e-12,
                "Example 3 as nodes: the catalogue's loads are dead, 16 N at the polar angle of "
                "each top's given node + 270 deg (relative)");
        test_int((long)(tsg_catalogue_count(cn) > 0), 1,
                 "Example 3 as nodes, 120 starts: some equilibrium found (%zu)",
                 tsg_catalogue_count(cn));
        check_entries(pn, cn, "Example 3 as nodes");
    }
    if (cn && ct) {
        /* each entry is an equilibrium of the thesis model under the same
           dead loads (the thesis catalogue's model): its one-step solve
           from the entry's q (the node format's bodies of struts with a
           held base take the thesis' a, b, eps, beta) stays there, with
           the entry's Pi and class */
        pd = tsg_problem_alloc(tsg_model_copy(tsg_catalogue_model(ct)));
        if (pd) {
            *tsg_problem_options(pd) = *tsg_problem_options(pt);
            tsg_problem_set_steps(pd, 1);
            tsg_problem_options(pd)->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON;
        }
        for (k = 0; pd && k < tsg_catalogue_count(cn); k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(cn, k);
            tsg_result *r = NULL;
            const tsg_step *s;
            tsg_problem_start_q(pd, e->q);
            if (tsg_solve(pd, &r, NULL, 0) != TSG_OK || !r) {
                bad++;
                tsg_result_free(r);
                continue;
            }
            s = last_state(r);
            for (i = 0; i < 6; i++) {
                size_t c;
                for (c = 0; c < 3; c++) {
                    worst = fmax(worst, fabs(s->E[3 * i + c] - e->nodes[6 * i + c]) / 80);
                    worst = fmax(worst, fabs(s->A[3 * i + c] - e->nodes[6 * i + 3 + c]) / 80);
                }
            }
            dpi = fmax(dpi, fabs(s->pi - e->pi) / fmax(1, fabs(e->pi)));
            bad +=
                !s->converged || s->stab_class != e->stab_class || s->stab_index != e->stab_index;
            tsg_result_free(r);
        }
        test_int((long)(pd ? bad : 1), 0,
                 "Example 3 as nodes: the thesis format's solve from each of the %zu entries "
                 "converges there with the entry's class and index",
                 tsg_catalogue_count(cn));
        test_le(worst, 1e-9,
                "Example 3 as nodes: ... and stays at its nodes (E_j, A_j over the strut length)");
        test_le(dpi, 1e-9, "Example 3 as nodes: ... with its Pi (relative)");
        /* the entries both catalogues hold (the same nodes to the merge's
           1e-6 of the strut length): the same Pi and class.  Other entries
           differ because the starts differ (directions on the sphere, not
           in eps and beta) and so does the Newton (the KKT one on the
           bodies), which reach other samples of the equilibria */
        for (k = 0; k < tsg_catalogue_count(cn); k++) {
            const tsg_equilibrium *e = tsg_catalogue_entry(cn, k);
            for (l = 0; l < tsg_catalogue_count(ct); l++) {
                const tsg_equilibrium *f = tsg_catalogue_entry(ct, l);
                double d = 0;
                for (i = 0; i < 6; i++) {
                    size_t c;
                    for (c = 0; c < 3; c++) {
                        d = fmax(d, fabs(f->E[3 * i + c] - e->nodes[6 * i + c]) / 80);
                        d = fmax(d, fabs(f->A[3 * i + c] - e->nodes[6 * i + 3 + c]) / 80);
                    }
                }
                if (d <= 1e-6) {
                    both++;
                    dboth = fmax(dboth, fabs(f->pi - e->pi) / fmax(1, fabs(f->pi)));
                    agree += f->stab_class == e->stab_class && f->stab_index == e->stab_index;
                    break;
                }
            }
        }
        test_int((long)(both > 0), 1,
                 "Example 3: some equilibria in both catalogues (%zu of %zu as nodes, %zu in the "
                 "thesis format)",
                 both, tsg_catalogue_count(cn), tsg_catalogue_count(ct));
        test_le(dboth, 1e-9, "Example 3: ... with the same Pi (relative)");
        test_int((long)agree, (long)both, "Example 3: ... and the same class and index");
    }
    tsg_problem_free(pd);
    tsg_catalogue_free(cn), tsg_catalogue_free(ct);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

int main(void)
{
    test_options();
    test_free_prism();
    test_threads();
    test_moved();
    test_example1();
    test_collinear_bases();
    test_example3();
    return test_summary("test_explore_nodes");
}
