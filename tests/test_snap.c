/* SPDX-License-Identifier: MIT */
/* Snap-throughs along tsg_solve's load path (src/analysis/solve_snap.c,
   tsg_result_snap): a load step that leaves the branch of the state before
   is found, for Newton and the minimisers, on both kinds of model, and the
   fold where that branch ends is bracketed.  References:
   - the folds that `tensegrity path` locates by continuation on the same
     problems (an independent computation: pseudo-arclength continuation
     and the zero of the determinant's eigenvalue, to event_tol):
     problems/nodes/class2.json at 0.606460537, problems/nodes/tower2.json
     at 0.880270457, and problems/slack_lateral.json without its tension
     constraints (the path follows the unconstrained equilibria: the spring
     model) at 0.7277337509;
   - paths with no fold (tensegrity path reports none on them, or their
     states change smoothly): Examples 1-3 of the thesis (Example 1's
     class change at its last step is a bifurcation, not a fold), and
     cable_net, cantilever, octahedron, self_weight of problems/nodes:
     no snap-through;
   - an invariance: the class-2 structure with every length x1000 and
     every force x9.81 brackets the fold between the same load factors. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

/* The folds of `tensegrity path` on these problems (see above). */
#define FOLD_CLASS2 0.606460537
#define FOLD_TOWER2 0.880270457
#define FOLD_SLACK_LATERAL 0.7277337509

/* The result of problem p solved by method (NULL if the method is not
   built, or the solve made no result). */
static tsg_result *solve_with(tsg_problem *p, tsg_method method, tsg_status *st)
{
    tsg_result *r = NULL;
    char msg[512] = "";
    *st = TSG_EBACKEND;
    if (!p || !tsg_method_available(method))
        return NULL;
    tsg_problem_options(p)->method = method;
    *st = tsg_solve(p, &r, msg, sizeof msg);
    return r;
}

/* One snap-through on result r, at state `step` from load factor `from`
   to `to`, whose bracket holds `fold` and is no wider than the smallest
   sub-step (snap_min_step of the load step); its state a converged
   minimum marked snap_through, its jump and Pi finite. */
static void check_one_snap(const char *what, const tsg_problem *p, const tsg_result *r, size_t step,
                           double from, double to, double fold)
{
    const tsg_options *o = tsg_problem_options_const(p);
    const tsg_snap_event *e;
    const tsg_step *s;
    size_t i, marked = 0;
    test_int((int)tsg_result_nsnaps(r), 1, "%s: one snap-through", what);
    e = tsg_result_snap(r, 0);
    if (!e)
        return;
    test_int((int)e->step, (int)step, "%s: at state %zu", what, step);
    test_abs(e->from_load_factor, from, 1e-15, "%s: the load step from", what);
    test_abs(e->to_load_factor, to, 1e-15, "%s: the load step to", what);
    printf("  %s: the branch ends between %.10g and %.10g (path's fold %.10g)\n", what, e->lo,
           e->hi, fold);
    test_le(e->lo, fold, "%s: the bracket's lower end at or below the fold", what);
    test_ge(e->hi, fold, "%s: the bracket's upper end at or above the fold", what);
    test_le(e->hi - e->lo, o->snap_min_step * (to - from) * (1 + 1e-9),
            "%s: the bracket no wider than the smallest sub-step", what);
    s = tsg_result_step(r, step);
    test_int(s && s->converged && s->snap_through && s->stab_class == TSG_STAB_MINIMUM, 1,
             "%s: the state after the snap converged, a minimum, marked snap_through", what);
    test_int(isfinite(e->jump) && e->jump > 0 && isfinite(e->pi_before) && isfinite(e->pi_after), 1,
             "%s: the jump (%.4g) and Pi before and after (%.6g -> %.6g) given", what, e->jump,
             e->pi_before, e->pi_after);
    for (i = 0; i < tsg_result_nsteps(r); i++)
        marked += tsg_result_step(r, i)->snap_through != 0;
    test_int((int)marked, 1, "%s: one state marked snap_through", what);
}

/* The class-2 structure in its 4 steps: Newton keeps the branch of the
   state at 0.25 to 0.5 (where it used to go down to another minimum) and
   the branch ends at the fold between 0.5 and 0.75; Ipopt starts on the
   same branch and finds the same fold.  (SLSQP's first step from the given
   nodes, which are no equilibrium, lands on the other branch, which has no
   fold: no snap-through.) */
static void test_class2(void)
{
    static const tsg_method methods[] = { TSG_METHOD_NEWTON, TSG_METHOD_IPOPT };
    size_t k;
    for (k = 0; k < sizeof methods / sizeof methods[0]; k++) {
        tsg_problem *p = load("problems/nodes/class2.json");
        tsg_status st;
        tsg_result *r = solve_with(p, methods[k], &st);
        char what[64];
        snprintf(what, sizeof what, "class2, %s", tsg_method_name(methods[k]));
        if (st == TSG_EBACKEND) {
            test_skip("test_snap", what, "the method is not built");
        } else {
            test_int(st, TSG_OK, "%s: every step converged", what);
            if (r)
                check_one_snap(what, p, r, 3, 0.5, 0.75, FOLD_CLASS2);
        }
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

/* The two-stage tower: its fold at 0.880 between the steps at 0.8 and 1. */
static void test_tower2(void)
{
    static const tsg_method methods[] = { TSG_METHOD_NEWTON, TSG_METHOD_SLSQP };
    size_t k;
    for (k = 0; k < sizeof methods / sizeof methods[0]; k++) {
        tsg_problem *p = load("problems/nodes/tower2.json");
        tsg_status st;
        tsg_result *r = solve_with(p, methods[k], &st);
        char what[64];
        snprintf(what, sizeof what, "tower2, %s", tsg_method_name(methods[k]));
        if (st != TSG_EBACKEND && r) {
            const size_t n = tsg_result_load_steps(r);
            test_int(st, TSG_OK, "%s: every step converged", what);
            check_one_snap(what, p, r, n, (double)(n - 1) / (double)n, 1, FOLD_TOWER2);
        }
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

/* Example 1's prism with pinned bases pushed sideways, without its tension
   constraints (the spring model that tensegrity path follows): the fold at
   0.7277 between the steps at 0.7 and 0.75, for the minimisers (which go
   on to the minimum past it) and for Newton (which finds no equilibrium
   at 0.75 past the fold: the path stops there, not converged, the event
   still reported, with no state after it). */
static void test_slack_lateral(void)
{
    static const tsg_method methods[] = { TSG_METHOD_SLSQP, TSG_METHOD_IPOPT, TSG_METHOD_NEWTON };
    size_t k;
    for (k = 0; k < sizeof methods / sizeof methods[0]; k++) {
        tsg_problem *p = load_edited("problems/slack_lateral.json", "\"tension\": true",
                                     "\"tension\": false", "slack_lateral (spring)");
        tsg_status st;
        tsg_result *r = solve_with(p, methods[k], &st);
        char what[64];
        snprintf(what, sizeof what, "slack_lateral spring, %s", tsg_method_name(methods[k]));
        if (st != TSG_EBACKEND && r && methods[k] != TSG_METHOD_NEWTON) {
            test_int(st, TSG_OK, "%s: every step converged", what);
            check_one_snap(what, p, r, 15, 0.7, 0.75, FOLD_SLACK_LATERAL);
        } else if (r) {
            const tsg_snap_event *e = tsg_result_snap(r, 0);
            test_int((int)tsg_result_nsnaps(r), 1, "%s: one snap-through", what);
            if (e) {
                test_le(e->lo, FOLD_SLACK_LATERAL,
                        "%s: the bracket's lower end at or below the fold", what);
                test_ge(e->hi, FOLD_SLACK_LATERAL,
                        "%s: the bracket's upper end at or above the fold", what);
            }
        }
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

/* Paths with no fold: no snap-through, with Newton and SLSQP. */
static void test_no_fold(void)
{
    static const char *const paths[] = {
        "problems/example1.json",         "problems/example2.json",
        "problems/example3.json",         "problems/nodes/cable_net.json",
        "problems/nodes/cantilever.json", "problems/nodes/octahedron.json",
        "problems/nodes/self_weight.json"
    };
    static const tsg_method methods[] = { TSG_METHOD_NEWTON, TSG_METHOD_SLSQP };
    size_t i, k;
    for (i = 0; i < sizeof paths / sizeof paths[0]; i++)
        for (k = 0; k < sizeof methods / sizeof methods[0]; k++) {
            tsg_problem *p = load(paths[i]);
            tsg_status st;
            tsg_result *r = solve_with(p, methods[k], &st);
            if (r)
                test_int((int)tsg_result_nsnaps(r), 0, "%s, %s: no snap-through", paths[i],
                         tsg_method_name(methods[k]));
            tsg_result_free(r);
            tsg_problem_free(p);
        }
}

/* A copy of the general model m with every length times ls and every force
   times fs (nodes, strut lengths, tie stiffness and free lengths, node
   loads). */
static tsg_model *scaled(const tsg_model *m, double ls, double fs)
{
    tsg_model *c = tsg_model_new();
    size_t i, nodes[2];
    int ok = c != NULL;
    for (i = 0; ok && i < tsg_model_nnodes(m); i++) {
        const double *x = tsg_model_node(m, i);
        const double y[3] = { ls * x[0], ls * x[1], ls * x[2] };
        ok = tsg_model_add_node(c, y, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nnodes(m); i++)
        if (tsg_model_supported(m, i))
            ok = tsg_model_support(c, i, tsg_model_supported(m, i)) == TSG_OK;
    for (i = 0; ok && i < tsg_model_nstruts(m); i++) {
        tsg_model_strut_nodes(m, i, nodes);
        ok = tsg_model_add_strut_nodes(c, nodes[0], nodes[1], ls * tsg_model_length(m, i), NULL) ==
             TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nodes);
        ok = tsg_model_add_tie_nodes(c, nodes[0], nodes[1], t->k * fs / ls, t->free_length * ls,
                                     t->kind, t->name, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nnode_loads(m); i++) {
        size_t node;
        double f[3];
        tsg_model_node_load(m, i, &node, f);
        f[0] *= fs, f[1] *= fs, f[2] *= fs;
        ok = tsg_model_add_node_load(c, node, f) == TSG_OK;
    }
    if (!ok) {
        tsg_model_free(c);
        return NULL;
    }
    return c;
}

/* Units: class2 with lengths x1000 and forces x9.81 brackets the fold
   between the same load factors (the sub-steps are the same binary
   fractions of the load step, so to round-off), its jump x1000 and Pi
   x9810. */
static void test_units(void)
{
    const double ls = 1000, fs = 9.81;
    tsg_problem *p = load("problems/nodes/class2.json"), *pu = NULL;
    tsg_result *r = NULL, *ru = NULL;
    if (!p)
        return;
    pu = tsg_problem_alloc(scaled(tsg_problem_model_const(p), ls, fs));
    if (pu) {
        *tsg_problem_options(pu) = *tsg_problem_options_const(p);
        tsg_problem_set_steps(pu, tsg_problem_steps(p));
    }
    test_int(tsg_solve(p, &r, NULL, 0), TSG_OK, "units: class2 solved");
    test_int(pu ? tsg_solve(pu, &ru, NULL, 0) : TSG_ENOMEM, TSG_OK,
             "units: class2 solved with lengths x%g, forces x%g", ls, fs);
    if (r && ru && tsg_result_nsnaps(r) == 1 && tsg_result_nsnaps(ru) == 1) {
        const tsg_snap_event *a = tsg_result_snap(r, 0), *b = tsg_result_snap(ru, 0);
        test_int((int)b->step, (int)a->step, "units: the snap at the same state");
        test_abs(b->lo, a->lo, 1e-12, "units: the same lower end of the bracket");
        test_abs(b->hi, a->hi, 1e-12, "units: the same upper end of the bracket");
        test_rel(b->jump / ls, a->jump, 1e-9, "units: the jump, x%g", ls);
        test_rel(b->pi_before / (ls * fs), a->pi_before, 1e-9, "units: Pi before, x%g", ls * fs);
        test_rel(b->pi_after / (ls * fs), a->pi_after, 1e-9, "units: Pi after, x%g", ls * fs);
    } else {
        test_int(0, 1, "units: one snap-through in both results");
    }
    tsg_result_free(r);
    tsg_result_free(ru);
    tsg_problem_free(p);
    tsg_problem_free(pu);
}

int main(void)
{
    test_class2();
    test_tower2();
    test_slack_lateral();
    test_no_fold();
    test_units();
    return test_summary("test_snap");
}
