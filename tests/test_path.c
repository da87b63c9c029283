/* SPDX-License-Identifier: MIT */
/* Load paths (src/analysis/path.c): pseudo-arclength continuation and its events,
   each confirmed by code independent of the path's own: the eigenvalues of
   the Hessian with the rigid motions projected out (tsg_stability), H v from
   tsg_energy's Hessian, tie lengths from the model, and fixed-step Newton
   (tsg_solve) for the states between events. */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"
#include "tsg.h"
#include "tsg_contact.h"

static tsg_path_result *follow(tsg_problem *p, double to, const char *label)
{
    tsg_path_options po;
    tsg_path_result *r = NULL;
    char msg[256] = "";
    tsg_status st;
    tsg_path_options_default(&po);
    po.lambda_end = to;
    st = tsg_path(p, &po, &r, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: the path reaches load factor %g (%s)", label, to,
             r ? tsg_path_message(r) : msg);
    return r;
}

static const tsg_event *find_event(const tsg_path_result *r, tsg_event_kind kind, size_t nth)
{
    size_t i;
    for (i = 0; i < tsg_path_nevents(r); i++)
        if (tsg_path_event(r, i)->kind == kind && nth-- == 0)
            return tsg_path_event(r, i);
    return NULL;
}

/* Every point of the path verified: residual at round-off (relative). */
static void check_points(const tsg_path_result *r, const char *label)
{
    double worst = 0;
    size_t i;
    for (i = 0; i < tsg_path_npoints(r); i++) {
        const tsg_path_point *p = tsg_path_point_at(r, i);
        worst = fmax(worst, p->residual_max / p->residual_scale);
    }
    test_le(worst, 1e-10, "%s: largest relative residual over the path's points", label);
}

/* Independent checks of an eigenvalue event at state q, load factor l:
   H v = 0 on the free coordinates, with H from tsg_energy (the path's v is
   zero on the coordinates its gauge holds; with H's rigid null vectors that
   makes it a null vector of the whole free block); and the projected Hessian (tsg_stability) has an eigenvalue
   zero to 1e-6 of the largest. */
static void check_eigen_event(const tsg_problem *p, const tsg_event *e, const char *label)
{
    const tsg_model *m = tsg_problem_model_const(p);
    size_t n = tsg_model_nstruts(m), nq = 4 * n, i, j, ng, gauge[3], nev = 0;
    double *lv = calloc(TSG_LV * n, sizeof *lv), *H = calloc(nq * nq, sizeof *H);
    double *T = calloc(3 * nq, sizeof *T), *eig = calloc(nq, sizeof *eig);
    double hv = 0, hn = 0, small = HUGE_VAL, big = 0;
    unsigned char *active = calloc(nq, 1);
    unsigned rigid;
    tsg_stab_ws *ws = tsg_stab_ws_alloc(m);
    tsg_stab_class cls;
    size_t index;
    tsg_model_load_vector(m, e->load_factor, e->q, lv);
    rigid = tsg_rigid_modes(m, lv, 1e-12);
    ng = tsg_rigid_gauge(m, e->q, rigid, T, gauge);
    for (i = 0; i < nq; i++)
        active[i] = !(tsg_model_fixed(m, i / 4) & (1u << (i % 4)));
    (void)ng;
    tsg_energy(m, lv, e->q, NULL, NULL, H);
    for (i = 0; i < nq; i++) {
        double s = 0;
        if (!active[i])
            continue;
        for (j = 0; j < nq; j++)
            if (active[j]) {
                s += H[i * nq + j] * e->eigvec[j];
                hn += H[i * nq + j] * H[i * nq + j];
            }
        hv += s * s;
    }
    test_le(sqrt(hv / hn), 1e-6, "%s: critical eigenvector satisfies H v = 0 (|Hv|/|H|)", label);
    tsg_stability(m, lv, e->q, rigid, 1e-15, ws, eig, &nev, &cls, &index);
    for (i = 0; i < nev; i++) {
        small = fmin(small, fabs(eig[i]));
        big = fmax(big, fabs(eig[i]));
    }
    test_le(small / big, 1e-6,
            "%s: the projected Hessian (tsg_stability) is singular there (|eig|min/|eig|max)",
            label);
    tsg_stab_ws_free(ws);
    free(lv), free(H), free(T), free(eig), free(active);
}

/* The number of negative eigenvalues of the projected Hessian at a point. */
static size_t index_at(const tsg_problem *p, const tsg_path_point *pt)
{
    const tsg_model *m = tsg_problem_model_const(p);
    size_t n = tsg_model_nstruts(m), nev = 0, index = 0;
    double *lv = calloc(TSG_LV * n, sizeof *lv), *eig = calloc(4 * n, sizeof *eig);
    tsg_stab_ws *ws = tsg_stab_ws_alloc(m);
    tsg_stab_class cls;
    tsg_model_load_vector(m, pt->load_factor, pt->q, lv);
    tsg_stability(m, lv, pt->q, tsg_rigid_modes(m, lv, 1e-12), 1e-9, ws, eig, &nev, &cls, &index);
    tsg_stab_ws_free(ws);
    free(lv), free(eig);
    return index;
}

/* One metric for the path and tsg_solve: at every point of Example 1's
   path to 1.2 (a minimum, the symmetric pair crossing at the bifurcation,
   a saddle of index 2) the point's least eigenvalue and index are those of
   tsg_stability, the class of tsg_solve's states (the eigenvalues of the
   Hessian in the metric of the motions, the rigid motions projected out in
   it; tsg_verify.h), to round-off: 1e-9 of the largest eigenvalue, the
   states being converged to ftol 1e-12 and the two computations ordering
   their sums differently. */
static void one_metric(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_result *r;
    const tsg_model *m;
    tsg_stab_ws *ws;
    double *lv, *eig, worst = 0;
    size_t k, bad_index = 0;
    if (!p || !(r = follow(p, 1.2, "example1 (one metric)"))) {
        tsg_problem_free(p);
        return;
    }
    m = tsg_problem_model_const(p);
    ws = tsg_stab_ws_alloc(m);
    lv = calloc(TSG_LV * tsg_model_nstruts(m), sizeof *lv);
    eig = calloc(4 * tsg_model_nstruts(m), sizeof *eig);
    for (k = 0; ws && lv && eig && k < tsg_path_npoints(r); k++) {
        const tsg_path_point *pt = tsg_path_point_at(r, k);
        size_t nev = 0, index = 0, i;
        tsg_stab_class cls;
        double big = 0;
        tsg_model_load_vector(m, pt->load_factor, pt->q, lv);
        tsg_stability(m, lv, pt->q, tsg_rigid_modes(m, lv, 1e-12), 1e-9, ws, eig, &nev, &cls,
                      &index);
        for (i = 0; i < nev; i++)
            big = fmax(big, fabs(eig[i]));
        worst = fmax(worst, fabs(pt->min_eig - eig[0]) / big);
        bad_index += index != pt->index;
    }
    test_le(worst, 1e-9,
            "example1: every point's least eigenvalue is tsg_stability's (%zu "
            "points; relative to the largest)",
            tsg_path_npoints(r));
    test_int((long)bad_index, 0, "example1: every point's index is tsg_stability's");
    tsg_stab_ws_free(ws);
    free(lv), free(eig);
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void example1_bifurcation(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = follow(p, 1.2, "example1"))) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example1");
    e = find_event(r, TSG_EVENT_BIFURCATION, 0);
    test_int(e != NULL, 1,
             "example1: a bifurcation before 12 N (the thesis' 10 N state is a "
             "saddle, tests/test_thesis.c)");
    if (e) {
        size_t before = index_at(p, tsg_path_point_at(r, e->point));
        size_t after = index_at(p, tsg_path_point_at(r, e->point + 1));
        test_le(0.9, e->load_factor, "example1: the bifurcation lies between 9 N ...");
        test_le(e->load_factor, 1.0,
                "example1: ... and 10 N (thesis: a minimum at 9 N, a "
                "saddle at 10 N)");
        check_eigen_event(p, e, "example1 bifurcation");
        /* a pair crosses (the structure's 3-fold symmetry): the index goes
           0 -> 2, so det does not change sign; the load does not turn and
           the critical vectors are orthogonal to dg/dlambda */
        test_int((long)before, 0, "example1: projected index before the bifurcation");
        test_int((long)after, 2, "example1: projected index after (a symmetric pair)");
        test_le(e->load_alignment, 1e-6, "example1: dg/dlambda . v = 0 (symmetric bifurcation)");
        test_int(e->located, 1, "example1: located to event_tol");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static double axes_distance(const tsg_model *m, const double *q, size_t i, size_t j);

/* A path of p to load factor `to` with the default options but after_fold
   (the result; NULL if tsg_path refused it). */
static tsg_path_result *path_to(tsg_problem *p, double to, tsg_after_fold after)
{
    tsg_path_options po;
    tsg_path_result *r = NULL;
    char msg[256] = "";
    tsg_path_options_default(&po);
    po.lambda_end = to;
    po.after_fold = after;
    tsg_path(p, &po, &r, msg, sizeof msg);
    if (!r)
        test_int(0, 1, "a path to %g (%s)", to, msg);
    return r;
}

/* The number of negative eigenvalues of the projected Hessian at state q,
   load factor lambda (tsg_stability). */
static size_t index_of(const tsg_problem *p, const double *q, double lambda)
{
    const tsg_model *m = tsg_problem_model_const(p);
    size_t n = tsg_model_nstruts(m), nev = 0, index = 0;
    double *lv = calloc(TSG_LV * n, sizeof *lv), *eig = calloc(4 * n, sizeof *eig);
    tsg_stab_ws *ws = tsg_stab_ws_alloc(m);
    tsg_stab_class cls;
    tsg_model_load_vector(m, lambda, q, lv);
    tsg_stability(m, lv, q, tsg_rigid_modes(m, lv, 1e-12), 1e-9, ws, eig, &nev, &cls, &index);
    tsg_stab_ws_free(ws);
    free(lv), free(eig);
    return index;
}

static void example2_fold(void)
{
    /* Example 2's loads up to 1.5 times: a fold just past the thesis' final
       load.  The structure snaps through there, but settles nowhere: the
       descent from the fold turns strut 1 or 3 (M_eps = 450 N mm) through a
       full turn back to the fold's shape, the moment having done 2 pi x 450
       x lambda N mm of work, and the descent would go on turning.  So the
       path ends at the fold (it used to jump to a state the descent of the
       time stopped at), and never reports a silent wrong state */
    tsg_problem *p = load("problems/example2.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = path_to(p, 1.5, TSG_AFTER_FOLD_JUMP))) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example2 x1.5");
    test_int(tsg_path_status(r), TSG_ENOCONV, "example2 x1.5: the path ends at the fold (%s)",
             tsg_path_message(r));
    e = find_event(r, TSG_EVENT_FOLD, 0);
    test_int(e != NULL, 1, "example2 x1.5: a fold is reported");
    if (e) {
        size_t before = index_at(p, tsg_path_point_at(r, e->point));
        size_t after = index_at(p, tsg_path_point_at(r, e->point + 1));
        test_le(1.0, e->load_factor, "example2: the fold lies past the thesis' final load ...");
        test_le(e->load_factor, 1.5, "example2: ... and before 1.5 times it");
        check_eigen_event(p, e, "example2 fold");
        test_int((long)after - (long)before, 1,
                 "example2: one eigenvalue crosses (projected index before %zu, after %zu)", before,
                 after);
        test_int(e->det_sign_before * e->det_sign_after, -1,
                 "example2: the determinant of the reduced Hessian changes sign");
        test_le(0.1, e->load_alignment, "example2: dg/dlambda . v != 0 at a fold");
        test_int(e->snap, 0, "example2: no stable state to snap to");
        test_int(e->snap_turns, 1,
                 "example2: the descent turned struts back to the fold's "
                 "shape");
        test_rel(e->snap_turn_pi, -2 * M_PI * 450 * e->load_factor, 1e-6,
                 "example2: Pi lower by the work of a 450 lambda N mm moment over one turn");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void events_in_path_order(void)
{
    /* Example 2 to 1.1 times its moments (issue 12 item 4): struts 3 and 4
       touch at 1.009006604, on the unstable branch past the fold at
       1.009121322; the path listed the contact first.  Followed past the
       fold, the events come in the order of their arclength, the contact
       after the fold, on branch 1, where tsg_stability counts one negative
       eigenvalue; at the fold the two axes are still more than two radii
       (2 mm) apart.  Snapping from the fold (the default), the contact is
       on the branch the structure leaves and is not listed. */
    tsg_problem *p = load("problems/example2.json");
    tsg_path_result *r;
    size_t k, fold = 99, contact = 99;
    int ordered = 1;
    if (!p || !(r = path_to(p, 1.1, TSG_AFTER_FOLD_FOLLOW))) {
        tsg_problem_free(p);
        return;
    }
    for (k = 0; k < tsg_path_nevents(r); k++) {
        const tsg_event *e = tsg_path_event(r, k);
        if (k > 0 && e->arclength < tsg_path_event(r, k - 1)->arclength)
            ordered = 0;
        if (e->kind == TSG_EVENT_FOLD && fold == 99)
            fold = k;
        if (e->kind == TSG_EVENT_STRUT_CONTACT && e->which == 2 && e->other == 3 && contact == 99)
            contact = k;
    }
    test_int(ordered, 1,
             "example2 --to 1.1 --after-fold follow: the %zu events in arclength "
             "order",
             tsg_path_nevents(r));
    test_int(fold < contact && contact < 99, 1,
             "example2: the contact of struts 3 and 4 "
             "(event %zu) comes after the fold (event %zu)",
             contact, fold);
    if (fold < contact && contact < 99) {
        const tsg_event *f = tsg_path_event(r, fold), *c = tsg_path_event(r, contact);
        const tsg_model *m = tsg_problem_model_const(p);
        test_int((long)c->branch, 1, "example2: the contact lies on branch 1, past the fold");
        test_int((long)index_of(p, c->q, c->load_factor), 1,
                 "example2: its state has one "
                 "negative eigenvalue (tsg_stability): unstable");
        test_int((long)c->state_index, 1, "example2: the event says so");
        test_le(c->load_factor, f->load_factor,
                "example2: the contact's load factor lies "
                "below the fold's");
        test_le(2.0, axes_distance(m, f->q, 2, 3),
                "example2: at the fold the axes of struts "
                "3 and 4 are more than two radii (mm) apart");
    }
    tsg_path_result_free(r);
    if ((r = path_to(p, 1.1, TSG_AFTER_FOLD_JUMP))) {
        for (k = 0, contact = 0; k < tsg_path_nevents(r); k++)
            contact += tsg_path_event(r, k)->kind == TSG_EVENT_STRUT_CONTACT;
        test_int((long)contact, 0,
                 "example2 --to 1.1: the contact beyond the fold is not "
                 "listed when the path does not follow that branch");
        tsg_path_result_free(r);
    }
    tsg_problem_free(p);
}

static void fold_without_sign_change(void)
{
    /* Example 3 with its last step's forces held as dead loads
       (tests/path/example3_dead.json, issue 12 item 3): the prism flattens
       and its load factor turns back at the flat state, where the least
       eigenvalue touches zero without changing sign (by the mirror symmetry
       z -> -z of the flat state both sides are alike).  The path used to
       end with "the path turned back" and no fold.  The fold is found by the
       tangent's load component (the limit-point test of AUTO and MATCONT)
       and located; independent checks: no path point has a larger load
       factor, the projected Hessian is singular there (tsg_stability), the
       six tops are on the floor (the flat state), and every event before it
       is located.  How near the floor: the path crosses the branch of flat
       states there, so dg/dlambda is orthogonal to the critical vector (load
       alignment 1e-8) and the extended Jacobian [H, dg/dlambda] is singular
       at the fold; the tangent that locates it then carries round-off
       growing as 1 / |s - s*| (its load component jumps by 1e-8 between
       trials 1e-9 apart, against a slope of 0.12), so the fold is located to
       a few times sqrt(DBL_EPSILON) in the scaled arclength, not to
       event_tol, whatever the corrector's tolerance (a thousand times
       tighter changes nothing).  A top moves at most the longest strut per
       unit of that arclength: the bound is 4 sqrt(DBL_EPSILON) Lmax (4.8e-6
       mm; seen 3e-7 and 1.1e-6 with two rounding histories of the same
       path). */
    tsg_problem *p = load("tests/path/example3_dead.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = path_to(p, 3, TSG_AFTER_FOLD_JUMP))) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example3 dead loads");
    e = find_event(r, TSG_EVENT_FOLD, 0);
    test_int(e != NULL, 1, "example3 dead loads: a fold is reported");
    if (e) {
        const tsg_model *m = tsg_problem_model_const(p);
        double top = 0, A[18], E[18];
        size_t k, unlocated = 0, j;
        for (k = 0; k < tsg_path_npoints(r); k++)
            top = fmax(top, tsg_path_point_at(r, k)->load_factor);
        test_int(e->located, 1, "example3 dead loads: the fold is located");
        test_int((long)e->index_before, (long)e->index_after,
                 "example3 dead loads: no "
                 "eigenvalue changes sign across it (index %zu)",
                 e->index_before);
        test_le(top, e->load_factor * (1 + 1e-12),
                "example3 dead loads: no point of the "
                "path has a larger load factor than the fold (%.10g)",
                e->load_factor);
        check_eigen_event(p, e, "example3 dead loads fold");
        tsg_model_points(m, e->q, E, A);
        for (j = 0, top = 0; j < 6; j++)
            top = fmax(top, fabs(A[3 * j + 2]));
        test_le(e->load_alignment, 1e-6,
                "example3 dead loads: dg/dlambda . v = 0 at the fold "
                "(the extended Jacobian is singular)");
        test_le(top, 4 * sqrt(DBL_EPSILON) * tsg_model_longest(m),
                "example3 dead loads: the tops are on the floor at the fold (mm)");
        for (k = 0; k < tsg_path_nevents(r); k++)
            unlocated += !tsg_path_event(r, k)->located;
        test_int((long)unlocated, 0, "example3 dead loads: every event is located");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void snap_targets(void)
{
    /* tests/path/cable4_snap.json (issue 12 item 5): the prism of cables
       snaps through from its fold near 0.648 to a stable state of Pi with
       its tops below the floor; the path used to go on from it and say
       "complete".  It says the target is not physically valid and ends at
       the fold; the lowest top of the target, from the model's points (not
       the path's), agrees with what it reports. */
    tsg_problem *p = load("tests/path/cable4_snap.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p)
        return;
    if ((r = path_to(p, 3, TSG_AFTER_FOLD_JUMP))) {
        test_int(tsg_path_status(r), TSG_ENOCONV, "cable4: the path ends at the fold (%s)",
                 tsg_path_message(r));
        e = find_event(r, TSG_EVENT_FOLD, 0);
        test_int(e != NULL && e->snap, 1, "cable4: a fold and a stable state it snaps to");
        if (e && e->snap) {
            double E[12], A[12], low = HUGE_VAL;
            size_t j;
            tsg_model_points(tsg_problem_model_const(p), e->snap_q, E, A);
            for (j = 0; j < 4; j++)
                low = fmin(low, A[3 * j + 2]);
            test_int(e->snap_valid, 0, "cable4: the target is said not to be physically valid");
            test_le(low, -50, "cable4: its lowest top is below the floor (mm)");
            test_rel(e->snap_min_z, low, 1e-12, "cable4: the reported lowest top");
            test_int(strstr(tsg_path_message(r), "not physically valid") != NULL, 1,
                     "cable4: the message says so");
        }
        tsg_path_result_free(r);
    }
    tsg_problem_free(p);
    /* with solver.ground the floor is a constraint along the path
       (Example 2 followed past its fold: the top of strut 3 reaches the
       floor at 0.66939): it holds that top from there, the path goes on
       along the constrained branch to 1.1, and its last state is the one a
       minimiser with the floor as a constraint (SLSQP, tsg_solve) keeps
       from there: the same state, the same push of the floor (its
       multiplier), the same least eigenvalue.  Without solver.ground the
       path goes on through the floor */
    p = load("problems/example2.json");
    if (p && (r = path_to(p, 1.1, TSG_AFTER_FOLD_FOLLOW))) {
        const tsg_event *g0 = find_event(r, TSG_EVENT_GROUND, 0);
        tsg_event gs, *g = g0 ? &gs : NULL;
        if (g0)
            gs = *g0;
        test_int(g0 != NULL && g0 != tsg_path_event(r, tsg_path_nevents(r) - 1), 1,
                 "example2 followed past the fold: a top reaches the floor, and the path goes "
                 "on");
        tsg_path_result_free(r);
        tsg_problem_options(p)->constraints = TSG_CON_GROUND;
        if ((r = path_to(p, 1.1, TSG_AFTER_FOLD_FOLLOW))) {
            const tsg_event *e2 = find_event(r, TSG_EVENT_GROUND, 0);
            const tsg_path_point *last = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
            size_t k, held = 0, bad = 0;
            test_int(tsg_path_status(r), TSG_OK,
                     "example2 with solver.ground: the path "
                     "completes (%s)",
                     tsg_path_message(r));
            test_int(e2 && g && e2->which == g->which, 1,
                     "example2 with solver.ground: the same ground event");
            if (e2 && g)
                test_rel(e2->load_factor, g->load_factor, 1e-12,
                         "example2 with solver.ground: "
                         "at the same load factor");
            for (k = 0; k < tsg_path_npoints(r); k++) {
                const tsg_path_point *pt = tsg_path_point_at(r, k);
                if (!pt->top_up)
                    continue;
                held++;
                bad += !(pt->top_up[2] >= 0) || pt->top_up[0] != 0 ||
                       !(pt->residual_max <= tsg_problem_options(p)->ftol * pt->residual_scale);
            }
            test_int(held >= 5, 1, "example2 with solver.ground: points on the floor (%zu)", held);
            test_int((long)bad, 0, "... each with the floor pushing up on top 3 only, verified");
            test_int(last && last->load_factor == 1.1 && last->top_up != NULL, 1,
                     "... to load factor 1.1, the top still held");
            if (last && last->top_up) {
                /* the minimiser from the path's last state, at its load */
                tsg_problem *pm = load("problems/example2.json");
                tsg_result *sr = NULL;
                char m2[256] = "";
                if (pm) {
                    tsg_options *om = tsg_problem_options(pm);
                    tsg_model *mm = tsg_problem_model(pm);
                    size_t l;
                    om->constraints = TSG_CON_GROUND;
                    om->method = TSG_METHOD_SLSQP;
                    tsg_problem_set_steps(pm, 1);
                    for (l = 0; l < tsg_model_nloads(mm); l++) {
                        /* the load at factor 1.1: the model's own loads scaled */
                        tsg_load *ld = (tsg_load *)tsg_model_load(mm, l);
                        ld->moment_eps *= 1.1, ld->moment_beta *= 1.1;
                    }
                    tsg_problem_start_q(pm, last->q);
                    if (tsg_method_available(TSG_METHOD_SLSQP) &&
                        tsg_solve(pm, &sr, m2, sizeof m2) == TSG_OK && sr) {
                        const tsg_step *s = tsg_result_step(sr, tsg_result_nsteps(sr) - 1);
                        double dq = 0;
                        for (l = 0; l < 16; l++)
                            dq = fmax(dq, fabs(s->q[l] - last->q[l]) * (l % 4 < 2 ? 0.01 : 1));
                        test_le(dq, 1e-9,
                                "SLSQP with the floor stays at the path's last state "
                                "(bases over the strut length, angles in rad)");
                        test_rel(s->ground_multiplier ? s->ground_multiplier[2] : NAN,
                                 last->top_up[2], 1e-9,
                                 "... with the floor's push on top 3 (its multiplier)");
                        test_rel(s->eig ? s->eig[0] : NAN, last->min_eig, 1e-6,
                                 "... and the least eigenvalue (the constrained Hessian)");
                    } else {
                        test_int(0, 1, "SLSQP with the floor from the path's last state (%s)", m2);
                    }
                    tsg_result_free(sr);
                    tsg_problem_free(pm);
                }
            }
            tsg_path_result_free(r);
        }
    }
    tsg_problem_free(p);
}

static void slack_event(void)
{
    tsg_problem *p = load("problems/slack_lateral.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = follow(p, 0.6, "slack_lateral"))) {
        tsg_problem_free(p);
        return;
    }
    e = find_event(r, TSG_EVENT_SLACK, 0);
    test_int(e != NULL, 1, "slack_lateral: a slack event");
    if (e) {
        const tsg_model *m = tsg_problem_model_const(p);
        double *w = calloc(tsg_model_nties(m), sizeof *w);
        tsg_model_tie_lengths(m, e->q, w);
        test_abs(w[e->which], tsg_model_tie(m, e->which)->free_length, 1e-8,
                 "slack_lateral: at the event tie %s is at its free length (mm)",
                 tsg_model_tie(m, e->which)->name);
        free(w);
        /* the same load factor as solve's slack event (bisection along
           Newton's path, tests/test_minimise.c): 0.4627504536 */
        test_abs(e->load_factor, 0.4627504536, 1e-8,
                 "slack_lateral: load factor as located by tsg_solve");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void adaptive_vs_fixed(void)
{
    /* Example 2 to its final load (no event on the way): the adaptive path
       ends where 200 fixed Newton steps do, to 1e-8 */
    tsg_problem *p = load("problems/example2.json");
    tsg_path_result *r;
    tsg_result *s = NULL;
    if (!p || !(r = follow(p, 1.0, "example2"))) {
        tsg_problem_free(p);
        return;
    }
    test_int((long)tsg_path_nevents(r), 0, "example2: no event up to the thesis' load");
    tsg_problem_set_steps(p, 200);
    if (tsg_solve(p, &s, NULL, 0) == TSG_OK) {
        const tsg_path_point *a = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
        const tsg_step *b = tsg_result_step(s, tsg_result_nsteps(s) - 1);
        double d = 0;
        size_t i;
        for (i = 0; i < 16; i++)
            d = fmax(d, fabs(a->q[i] - b->q[i]));
        test_abs(a->load_factor, 1, 1e-12, "example2: the path ends at load factor 1");
        test_le(d, 1e-8, "example2: adaptive path and 200 fixed steps reach the same state");
        test_le((double)tsg_path_npoints(r), 50, "example2: in few points (adaptive steps)");
    }
    tsg_result_free(s);
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* Example 1 (problems/example1.json, Table 4.1) with the vertical force
   10 lambda N at each top, applied in `steps` Newton steps, and strut radius
   `radius` times the longest strut: built through the public interface, so
   that tsg_solve can be run at any load factor. */
static tsg_problem *example1_at(double lambda, size_t steps, double radius)
{
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1, 80 };
    tsg_model *m = NULL;
    tsg_problem *p;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < 3; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.kind = TSG_LOAD_DEAD, l.at = 100, l.reference = TSG_TOP;
        l.force[2] = -10 * lambda;
        tsg_model_add_load(m, &l);
    }
    p = tsg_problem_alloc(m);
    if (p) {
        tsg_problem_set_steps(p, steps);
        tsg_problem_options(p)->contact_radius = radius;
    }
    return p;
}

/* Least distance of the axes of struts i and j at q (tsg_segment_distance on
   the ends from tsg_model_points: the contact geometry, not the path). */
static double axes_distance(const tsg_model *m, const double *q, size_t i, size_t j)
{
    size_t n = tsg_model_nstruts(m);
    double *E = calloc(6 * n, sizeof *E), *A = E + 3 * n, d;
    tsg_model_points(m, q, E, A);
    d = tsg_segment_distance(E + 3 * i, A + 3 * i, E + 3 * j, A + 3 * j, NULL, NULL);
    free(E);
    return d;
}

/* Distance of struts 1 and 2 minus two radii at Newton's state for load
   factor lambda (tsg_solve, 10 fixed steps from the unloaded prism). */
static double example1_gap(double lambda, double radius, int *ok)
{
    tsg_problem *p = example1_at(lambda, 10, radius);
    tsg_result *s = NULL;
    double gap = NAN;
    if (p && tsg_solve(p, &s, NULL, 0) == TSG_OK) {
        const tsg_step *st = tsg_result_step(s, tsg_result_nsteps(s) - 1);
        gap = axes_distance(tsg_problem_model_const(p), st->q, 0, 1) - 2 * radius * 100;
    } else {
        *ok = 0;
    }
    tsg_result_free(s);
    tsg_problem_free(p);
    return gap;
}

static void example1_contact(void)
{
    /* At 10 N the axes of struts 1 and 2 pass 1.872 mm apart (README, the
       thesis' Table 4.6): with a strut radius of 0.94 mm (0.0094 of the 100 mm
       strut; two radii 1.88 mm) they touch just before the thesis' load */
    const double radius = 0.0094;
    tsg_problem *p = example1_at(1.0, 10, radius);
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = follow(p, 1.0, "example1 r = 0.94 mm"))) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example1 r = 0.94 mm");
    e = find_event(r, TSG_EVENT_STRUT_CONTACT, 0);
    test_int(e != NULL, 1, "example1 r = 0.94 mm: a strut contact event before 10 N");
    if (e) {
        const tsg_model *m = tsg_problem_model_const(p);
        size_t k, npair = 0;
        double lo = 0.9, hi = 1.0, d;
        int ok = 1, it;
        test_int(e->located, 1, "example1 contact: located to event_tol");
        test_abs(e->threshold, 2 * radius * 100, 1e-12,
                 "example1 contact: the threshold is "
                 "two radii (mm)");
        /* confirmed at the located state by the contact geometry itself:
           the axes are two radii apart, to event_tol (1e-8 in lambda) times
           the distance's slope, about 11 mm per unit load factor (1.88 mm at
           0.99928, 1.872 mm at 1): 1.1e-7 mm, bound 2e-7 */
        d = axes_distance(m, e->q, e->which, e->other);
        test_abs(d, 2 * radius * 100, 2e-7,
                 "example1 contact: struts %zu and %zu are two "
                 "radii apart at the event (mm)",
                 e->which + 1, e->other + 1);
        {
            tsg_contact_report cr;
            tsg_contact_check(m, e->q, radius * 100 * (1 + 1e-6), &cr);
            test_int(cr.struts_touch, 1,
                     "example1 contact: tsg_contact_check finds them "
                     "touching for a radius 1e-6 larger");
            tsg_contact_check(m, e->q, radius * 100 * (1 - 1e-6), &cr);
            test_int(cr.struts_touch, 0,
                     "example1 contact: ... and apart for one 1e-6 "
                     "smaller");
        }
        /* by the three-fold symmetry all three pairs touch at once */
        for (k = 0; k < tsg_path_nevents(r); k++) {
            const tsg_event *f = tsg_path_event(r, k);
            if (f->kind == TSG_EVENT_STRUT_CONTACT &&
                fabs(f->load_factor - e->load_factor) <= 1e-8 * e->load_factor)
                npair++;
        }
        test_int((long)npair, 3,
                 "example1 contact: the three strut pairs touch at one load "
                 "factor (three-fold symmetry)");
        /* an independent location: bisection in lambda of the gap of struts
           1 and 2 at tsg_solve's fixed-step Newton states (the symmetric
           branch, as the path's) */
        if (example1_gap(lo, radius, &ok) > 0 && example1_gap(hi, radius, &ok) < 0) {
            for (it = 0; it < 40 && ok; it++) {
                double mid = 0.5 * (lo + hi);
                if (example1_gap(mid, radius, &ok) > 0)
                    lo = mid;
                else
                    hi = mid;
            }
            test_abs(e->load_factor, 0.5 * (lo + hi), 1e-8,
                     "example1 contact: the load "
                     "factor of a bisection along tsg_solve's states");
        } else {
            test_int(0, 1, "example1 contact: tsg_solve brackets the contact in [0.9, 1]");
        }
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void example1_tie_contact(void)
{
    /* At 10 N tie L1 passes 29.43 mm from the axis of strut 3 (README): with
       a radius of 30 mm (0.3) the lateral ties touch the struts on the way */
    const double radius = 0.3;
    tsg_problem *p = example1_at(1.0, 10, radius);
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = follow(p, 1.0, "example1 r = 30 mm"))) {
        tsg_problem_free(p);
        return;
    }
    e = find_event(r, TSG_EVENT_TIE_CONTACT, 0);
    test_int(e != NULL, 1, "example1 r = 30 mm: a tie contact event before 10 N");
    if (e) {
        const tsg_model *m = tsg_problem_model_const(p);
        const tsg_tie *t = tsg_model_tie(m, e->which);
        double E[9], A[9], d;
        tsg_model_points(m, e->q, E, A);
        d = tsg_segment_distance((t->end1 == TSG_TOP ? A : E) + 3 * t->strut1,
                                 (t->end2 == TSG_TOP ? A : E) + 3 * t->strut2, E + 3 * e->other,
                                 A + 3 * e->other, NULL, NULL);
        test_int(e->located, 1, "example1 tie contact: located to event_tol");
        test_int(e->other != t->strut1 && e->other != t->strut2, 1,
                 "example1 tie contact: tie %s and strut %zu (one it does not end on)", t->name,
                 e->other + 1);
        /* to event_tol (1e-8) times the distance's slope, about 3 mm per
           unit load factor (30 mm at 0.809, 29.43 mm at 1): bound 1e-7 mm */
        test_abs(d, radius * 100, 1e-7,
                 "example1 tie contact: tie %s is one radius from the "
                 "axis of strut %zu at the event (mm)",
                 t->name, e->other + 1);
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* The eigenvalues (ascending) of the projected Hessian (tsg_stability) at
   state q, load factor lambda: into eig (4n), their number returned. */
static size_t eigenvalues_at(const tsg_model *m, double lambda, const double *q, double *eig,
                             size_t *index)
{
    size_t n = tsg_model_nstruts(m), nev = 0;
    double *lv = calloc(TSG_LV * n, sizeof *lv);
    tsg_stab_ws *ws = tsg_stab_ws_alloc(m);
    tsg_stab_class cls;
    tsg_model_load_vector(m, lambda, q, lv);
    tsg_stability(m, lv, q, tsg_rigid_modes(m, lv, 1e-12), 1e-9, ws, eig, &nev, &cls, index);
    tsg_stab_ws_free(ws);
    free(lv);
    return nev;
}

/* Example 1's symmetric branch by a model of its own (Table 4.1 ties,
   Ls = 100 mm, 10 lambda N down at each top): a state with the prism's
   three-fold symmetry is fixed by R_B, R_T and the turn psi of each top
   from its base, with H = sqrt(Ls^2 - |A_j - E_j|^2 + H^2...) from the
   strut's length; tie lengths T = 2 R_T sin(gamma/2), B = 2 R_B
   sin(gamma/2), L^2 = R_B^2 + R_T^2 - 2 R_B R_T cos(psi - gamma) + H^2
   (gamma = 120 deg), and Pi = 3 (1/2 k (w - w0)^2 per family) + 30 lambda H.
   Its stationary points are equilibria of the whole model (symmetric
   criticality), found by Newton with gradients by complex steps (exact to
   round-off: Im Pi(x + i h) / h, h = 1e-30) and the Jacobian by central
   differences of them. */
static double complex sym_pi(const double complex x[3], double lambda)
{
    const double g = 2 * M_PI / 3, Ls = 100;
    const double complex RB = x[0], RT = x[1], ps = x[2];
    const double complex H = csqrt(Ls * Ls - RB * RB - RT * RT + 2 * RB * RT * ccos(ps));
    const double complex T = 2 * RT * sin(g / 2), B = 2 * RB * sin(g / 2);
    const double complex L = csqrt(RB * RB + RT * RT - 2 * RB * RT * ccos(ps - g) + H * H);
    return 3 * (0.25 * (T - 35) * (T - 35) + 0.15 * (B - 52) * (B - 52) +
                0.5 * (L - 80) * (L - 80)) +
           30 * lambda * H;
}

static void sym_gradient(const double x[3], double lambda, double g[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        double complex xc[3] = { x[0], x[1], x[2] };
        xc[i] += 1e-30 * I;
        g[i] = cimag(sym_pi(xc, lambda)) / 1e-30;
    }
}

/* The symmetric state at lambda from x (in/out) as q (12 numbers); returns
   its largest gradient component after the Newton iterations. */
static double sym_state(double lambda, double x[3], double *q)
{
    double g[3], J[9], d[3], gmax = 0;
    int it, i, j;
    for (it = 0; it < 50; it++) {
        sym_gradient(x, lambda, g);
        for (j = 0; j < 3; j++) {
            double xp[3] = { x[0], x[1], x[2] }, xm[3] = { x[0], x[1], x[2] }, gp[3], gm[3];
            const double h = j < 2 ? 1e-6 : 1e-8;
            xp[j] += h, xm[j] -= h;
            sym_gradient(xp, lambda, gp);
            sym_gradient(xm, lambda, gm);
            for (i = 0; i < 3; i++)
                J[i * 3 + j] = (gp[i] - gm[i]) / (2 * h);
        }
        /* Gaussian elimination on J d = -g (3 x 3, partial pivoting) */
        for (i = 0; i < 3; i++)
            d[i] = -g[i];
        for (j = 0; j < 3; j++) {
            int piv = j, r;
            for (r = j + 1; r < 3; r++)
                if (fabs(J[r * 3 + j]) > fabs(J[piv * 3 + j]))
                    piv = r;
            for (r = 0; r < 3; r++) {
                double t = J[j * 3 + r];
                J[j * 3 + r] = J[piv * 3 + r], J[piv * 3 + r] = t;
            }
            {
                double t = d[j];
                d[j] = d[piv], d[piv] = t;
            }
            for (r = j + 1; r < 3; r++) {
                double f = J[r * 3 + j] / J[j * 3 + j];
                int c;
                for (c = j; c < 3; c++)
                    J[r * 3 + c] -= f * J[j * 3 + c];
                d[r] -= f * d[j];
            }
        }
        for (j = 2; j >= 0; j--) {
            for (i = j + 1; i < 3; i++)
                d[j] -= J[j * 3 + i] * d[i];
            d[j] /= J[j * 3 + j];
        }
        for (i = 0; i < 3; i++)
            x[i] += d[i];
        if (fabs(d[0]) + fabs(d[1]) + fabs(d[2]) < 1e-14)
            break;
    }
    sym_gradient(x, lambda, g);
    for (i = 0; i < 3; i++)
        gmax = fmax(gmax, fabs(g[i]));
    {
        const double gam = 2 * M_PI / 3;
        const double H = sqrt(1e4 - x[0] * x[0] - x[1] * x[1] + 2 * x[0] * x[1] * cos(x[2]));
        for (j = 0; j < 3; j++) {
            double top[3] = { x[1] * cos(j * gam + x[2]), x[1] * sin(j * gam + x[2]), H };
            q[4 * j] = x[0] * cos(j * gam), q[4 * j + 1] = x[0] * sin(j * gam);
            tsg_inverse_kinematics(q[4 * j], q[4 * j + 1], top, &q[4 * j + 2], &q[4 * j + 3]);
        }
    }
    return gmax;
}

/* The mean of the crossing pair (the two least eigenvalues of tsg_stability,
   rigid motions projected out) at the symmetric state at lambda: equal to
   round-off there, zero together at the bifurcation. */
static double sym_pair(tsg_problem *p, double lambda, double x[3], double *spread)
{
    const tsg_model *m = tsg_problem_model_const(p);
    double q[12], lv[24], eig[12];
    size_t nev = 0, index, j;
    tsg_stab_ws *ws = tsg_stab_ws_alloc(m);
    tsg_stab_class cls;
    sym_state(lambda, x, q);
    tsg_model_load_vector(m, 1.0, q, lv);
    for (j = 0; j < 24; j++)
        lv[j] *= lambda;
    tsg_stability(m, lv, q, 7u, 1e-15, ws, eig, &nev, &cls, &index);
    tsg_stab_ws_free(ws);
    *spread = eig[1] - eig[0];
    return 0.5 * (eig[0] + eig[1]);
}

static void bifurcation_accuracy(void)
{
    /* Issue 12 item 6: Example 1's bifurcation came out 0.9594760621 with
       --to 1 and 0.9594760442 with --to 1.5.  The reference: the zero of
       the pair's mean along the symmetric branch of the model above,
       independent of the path and of tsg_solve, by the secant method; the
       previous reference, a bisection along tsg_solve's fixed-step states,
       was 0.959476067, which it confirms to its digits.  The path now
       takes the mean of the pair in a metric the symmetry keeps (so that
       the corrector's symmetry-breaking errors cancel to first order) and
       locates it to event_tol (1e-10): seen within 2e-11 of the
       reference for every end tried. */
    tsg_problem *p = load("problems/example1.json");
    double x[3] = { 33.0568, 22.8422, 5 * M_PI / 6 }, a = 0.95, b = 0.97, fa, fb, ref = NAN;
    double spread = 0, q[12];
    const double ends[3] = { 1, 1.2, 1.5 };
    int it;
    size_t k;
    if (!p)
        return;
    fa = sym_pair(p, a, x, &spread);
    fb = sym_pair(p, b, x, &spread);
    for (it = 0; it < 40; it++) {
        double c = b - fb * (b - a) / (fb - fa), fc = sym_pair(p, c, x, &spread);
        a = b, fa = fb, b = c, fb = fc;
        if (fabs(b - a) <= 1e-15 || fc == 0)
            break;
    }
    ref = b;
    test_le(sym_state(ref, x, q) / 642, 1e-13,
            "symmetric model: its state at the reference "
            "is stationary (largest gradient over the residual's scale, 642 N mm)");
    {
        /* the state is an equilibrium of the whole model too */
        const tsg_model *m = tsg_problem_model_const(p);
        double lv[24], f[12], sc, mx = 0;
        size_t j;
        tsg_model_load_vector(m, ref, q, lv);
        tsg_residual(m, lv, q, f, &sc);
        for (j = 0; j < 12; j++)
            mx = fmax(mx, fabs(f[j]));
        test_le(mx / sc, 1e-13,
                "symmetric model: its state is an equilibrium of the whole "
                "model (tsg_residual, relative)");
    }
    test_le(spread, 1e-9, "symmetric model: the crossing pair is equal there (spread)");
    test_abs(ref, 0.959476067, 5e-10,
             "symmetric model: the bifurcation %.13f confirms the "
             "bisection along tsg_solve's states",
             ref);
    for (k = 0; k < 3; k++) {
        tsg_path_result *r = path_to(p, ends[k], TSG_AFTER_FOLD_JUMP);
        const tsg_event *e = r ? find_event(r, TSG_EVENT_BIFURCATION, 0) : NULL;
        test_int(e != NULL && e->located, 1, "example1 --to %g: the bifurcation, located", ends[k]);
        if (e)
            test_abs(e->load_factor, ref, 1e-10,
                     "example1 --to %g: the bifurcation's load "
                     "factor",
                     ends[k]);
        tsg_path_result_free(r);
    }
    tsg_problem_free(p);
    /* the same in other units of length: lengths and forces times s (the
       stiffness in N/mm unchanged); the eigenvalues are free of the unit,
       so the pair is seen and located alike (the path used to miss it at
       s = 100 and 1000, and not locate it at s = 0.001) */
    {
        const double s[3] = { 1e-3, 100, 1e3 };
        for (k = 0; k < 3; k++) {
            tsg_prism pr = { 3, 100 * s[k], 0.5, 35 * s[k], 0.3, 52 * s[k], 1, 80 * s[k] };
            tsg_model *m = NULL;
            tsg_path_result *r = NULL;
            const tsg_event *e;
            size_t j;
            if (tsg_model_from_prism(&pr, &m) != TSG_OK)
                continue;
            for (j = 0; j < 3; j++) {
                tsg_load l;
                memset(&l, 0, sizeof l);
                l.strut = j, l.kind = TSG_LOAD_DEAD, l.at = 100 * s[k];
                l.reference = TSG_TOP, l.force[2] = -10 * s[k];
                tsg_model_add_load(m, &l);
            }
            p = tsg_problem_alloc(m);
            if (p && (r = path_to(p, 1.2, TSG_AFTER_FOLD_JUMP))) {
                e = find_event(r, TSG_EVENT_BIFURCATION, 0);
                test_int(e != NULL && e->located, 1,
                         "example1 in units of %g mm: the "
                         "bifurcation, located",
                         1 / s[k]);
                if (e)
                    test_abs(e->load_factor, ref, 1e-10,
                             "example1 in units of %g mm: its "
                             "load factor",
                             1 / s[k]);
            }
            tsg_path_result_free(r);
            tsg_problem_free(p);
        }
    }
}

static void example1_new_branch(void)
{
    /* --branch new at Example 1's symmetry-breaking bifurcation (9.5948 N):
       a pair of eigenvalues crosses zero there (index 0 -> 2 on the
       symmetric branch).  For a pair crossing with the three-fold symmetry
       (D3) the reduced potential is mu |z|^2 / 2 + (a / 3) Re z^3, with mu
       the pair's eigenvalue on the symmetric branch (Golubitsky, Stewart and
       Schaeffer, Singularities and Groups in Bifurcation Theory II (1988),
       Ch. XV): its branches are transcritical, and on them the pair's
       eigenvalues are -mu and 3 mu to leading order -- one negative on either
       side, so the new branch has index 1, and the ratio of the pair is -3
       past the bifurcation (-1/3 before it).  A short switch step (5e-4)
       keeps the first point of the new branch close to it. */
    tsg_problem *p = load("problems/example1.json");
    tsg_path_options po;
    tsg_path_result *r = NULL;
    const tsg_event *e;
    char msg[256] = "";
    if (!p)
        return;
    tsg_path_options_default(&po);
    po.lambda_end = 1.2;
    po.branch_new = 1;
    po.h_start = 5e-4;
    test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_OK,
             "example1 --branch new: the path reaches 1.2 (%s)", r ? tsg_path_message(r) : msg);
    if (!r) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example1 --branch new");
    e = find_event(r, TSG_EVENT_BIFURCATION, 0);
    test_int(e != NULL, 1, "example1 --branch new: the bifurcation");
    if (e && e->point + 2 < tsg_path_npoints(r)) {
        const tsg_model *m = tsg_problem_model_const(p);
        /* the first point of the new branch follows the point after the
           bifurcation */
        const tsg_path_point *b = tsg_path_point_at(r, e->point + 2), *last;
        double A[9], eig[12], spread = 0, ratio, want;
        size_t index = 99, i;
        tsg_result *s = NULL;
        tsg_problem *ps;
        /* where the pair's mean vanishes on the symmetric branch of a model
           of its own (bifurcation_accuracy()): 0.9594760667248 */
        test_abs(e->load_factor, 0.9594760667248, 1e-10,
                 "example1 --branch new: the "
                 "bifurcation is where the symmetric branch has it (docs/path.md)");
        test_le(fabs(b->load_factor - e->load_factor), 0.01,
                "example1 --branch new: the new "
                "branch starts next to it (load factor %.8g)",
                b->load_factor);
        /* a different equilibrium: the symmetric branch has three equal
           heights (to round-off, 1e-10 mm), the new one does not */
        tsg_model_points(m, b->q, NULL, A);
        for (i = 0; i < 3; i++)
            spread = fmax(spread, fabs(A[3 * i + 2] - A[3 * ((i + 1) % 3) + 2]));
        test_le(1e-3, spread,
                "example1 --branch new: the tops' heights differ (mm): the "
                "symmetry is broken");
        test_le(b->residual_max / b->residual_scale, 1e-10,
                "example1 --branch new: its "
                "relative residual (an equilibrium)");
        eigenvalues_at(m, b->load_factor, b->q, eig, &index);
        test_int((long)index, 1,
                 "example1 --branch new: index 1 (tsg_stability): one of the "
                 "crossing pair negative, as the D3 normal form says");
        ratio = eig[0] / eig[1];
        want = b->load_factor > e->load_factor ? -3.0 : -1.0 / 3.0;
        /* leading order: the correction is of the order of the branch's
           amplitude, (load factor - 0.9595) / 0.9595 = 2e-3 here */
        test_rel(ratio, want, 0.05,
                 "example1 --branch new: the pair's eigenvalues are -mu "
                 "and 3 mu (ratio, leading order)");
        /* mu itself: the pair's eigenvalue on the symmetric branch at the
           same load, from tsg_solve's fixed-step Newton state */
        ps = example1_at(b->load_factor, 10, 0.01);
        if (ps && tsg_solve(ps, &s, NULL, 0) == TSG_OK) {
            const tsg_step *st = tsg_result_step(s, tsg_result_nsteps(s) - 1);
            double mu = 0.5 * (st->eig[0] + st->eig[1]);
            test_rel(eig[0] + eig[1], 2 * mu, 0.05,
                     "example1 --branch new: their sum is "
                     "2 mu, mu = %.4g the symmetric branch's pair at that load",
                     mu);
        } else {
            test_int(0, 1, "example1 --branch new: tsg_solve's symmetric state at that load");
        }
        tsg_result_free(s);
        tsg_problem_free(ps);
        /* followed to 12 N, still the new branch: asymmetric, index 1 */
        last = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
        tsg_model_points(m, last->q, NULL, A);
        spread = 0;
        for (i = 0; i < 3; i++)
            spread = fmax(spread, fabs(A[3 * i + 2] - A[3 * ((i + 1) % 3) + 2]));
        test_le(1e-3, spread, "example1 --branch new: at 12 N still asymmetric (mm)");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static tsg_problem *pair_problem(double size, int aligned);

static void bad_options(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_options po;
    tsg_path_result *r = NULL;
    char msg[128] = "";
    if (!p)
        return;
    tsg_path_options_default(&po);
    po.lambda_end = -1;
    test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
             "a negative end load factor is refused (%s)", msg);
    test_int(r == NULL, 1, "no result when refused");
    tsg_problem_free(p);
    /* a net horizontal force on a structure free to slide: no equilibrium
       under any load, which the path says instead of starting */
    p = pair_problem(5, 1);
    if (p) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = 2, l.kind = TSG_LOAD_DEAD, l.at = 100, l.reference = TSG_TOP;
        l.force[0] = 1;
        tsg_model_add_load(tsg_problem_model(p), &l);
        tsg_path_options_default(&po);
        test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
                 "a net force along x on free bases is refused (%s)", msg);
        test_int(strstr(msg, "net force along x") != NULL, 1, "... and the message says why");
        tsg_problem_free(p);
    }
    /* the setter by name (for bindings that do not see the struct):
       writes the field, refuses what tsg_path_options_check refuses and
       leaves the options unchanged then */
    tsg_path_options_default(&po);
    test_int(tsg_path_options_size() == sizeof po, 1, "tsg_path_options_size is sizeof");
    test_int(tsg_path_options_set(&po, "lambda_end", 1.5, msg, sizeof msg), TSG_OK,
             "set lambda_end 1.5");
    test_rel(po.lambda_end, 1.5, 0, "lambda_end after the setter");
    test_int(tsg_path_options_set(&po, "lambda_end", -1, msg, sizeof msg), TSG_EINVAL,
             "set lambda_end -1: refused (%s)", msg);
    test_str(msg, "path option lambda_end: expected a number > 0, got -1",
             "... with the checker's message");
    test_rel(po.lambda_end, 1.5, 0, "... and lambda_end unchanged");
    test_int(tsg_path_options_set(&po, "snap_max_iter", 2.5, msg, sizeof msg), TSG_EINVAL,
             "an integer field set to 2.5: refused (%s)", msg);
    test_int(tsg_path_options_set(&po, "branch_new", 1, msg, sizeof msg), TSG_OK,
             "set branch_new 1");
    test_int(po.branch_new, 1, "branch_new after the setter");
    test_int(tsg_path_options_set(&po, "lambda", 1, msg, sizeof msg), TSG_EINVAL,
             "an unknown name: refused (%s)", msg);
    /* a strut of no length (a model made by hand, its lengths never set):
       the path refuses it on entry with tsg_solve's message, the drivers'
       one check (src/analysis/driver.c) */
    {
        tsg_model *m = tsg_model_alloc(3);
        double q[12] = { 0 };
        char smsg[128] = "";
        tsg_result *sr = NULL;
        p = m ? tsg_problem_alloc(m) : NULL;
        if (p && tsg_problem_start_q(p, q) == TSG_OK) {
            tsg_path_options_default(&po);
            test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_EINVAL,
                     "a strut of no length is refused (%s)", msg);
            test_int(tsg_solve(p, &sr, smsg, sizeof smsg), TSG_EINVAL,
                     "... as tsg_solve refuses it (%s)", smsg);
            test_int(strcmp(msg, smsg) == 0 && strstr(msg, "no length") != NULL, 1,
                     "... with the same message");
            test_int(r == NULL, 1, "... and no result");
        } else {
            test_int(0, 1, "a model of 3 struts and a given start");
            if (!p)
                tsg_model_free(m);
        }
        tsg_problem_free(p);
    }
    p = load("problems/section2_5.json");
    if (p) {
        tsg_path_options_default(&po);
        test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_ESINGULAR,
                 "section 2.5: no stiffness at zero load: the path cannot start (%s)", msg);
        tsg_problem_free(p);
    }
}

/* Example 3's load turns in steps (the thesis' 4 steps, docs/model.md erratum
   6): the path updates the directions at each step's load factor s/4 from
   the state there, so that its last point before each update is
   tsg_solve's step s (an independent computation: Newton's fixed steps),
   to the tolerance of the two solves, and it ends on the thesis' state. */
static void example3_stepwise(void)
{
    tsg_problem *p = load("problems/example3.json");
    tsg_path_result *r;
    tsg_result *s = NULL;
    size_t i, k, matched = 0;
    double worst = 0;
    if (!p || !(r = follow(p, 1.0, "example3 (stepwise turning loads)"))) {
        tsg_problem_free(p);
        return;
    }
    if (tsg_solve(p, &s, NULL, 0) == TSG_OK) {
        for (k = 1; k < tsg_result_nsteps(s); k++) {
            const tsg_step *b = tsg_result_step(s, k);
            /* the first path point at this load factor: before the update */
            for (i = 0; i < tsg_path_npoints(r); i++) {
                const tsg_path_point *a = tsg_path_point_at(r, i);
                if (fabs(a->load_factor - b->load_factor) <= 1e-12) {
                    size_t c;
                    for (c = 0; c < 24; c++)
                        worst = fmax(worst, fabs(a->q[c] - b->q[c]));
                    matched++;
                    break;
                }
            }
        }
        test_int((long)matched, 4, "example3: a path point at each of the 4 steps' load factors");
        /* both solves stop at a relative residual of 1e-12: states agree to
           about 1e-9 in mm and rad */
        test_le(worst, 1e-8, "example3: the path's state at each step = tsg_solve's (max |dq|)");
    } else
        test_int(0, 1, "example3: tsg_solve converges");
    tsg_result_free(s);
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* The independent verification of every state a path reports (its points,
   its events' states, its snap-through targets): the virtual-work residuals
   of tsg_residual (src/physics/verify.c, from the tie forces) on every free
   coordinate, those the gauge holds included, relative to their yardstick,
   under the dead load at each state's load factor.  Returns the worst. */
static double worst_residual(const tsg_problem *p, const tsg_path_result *r)
{
    const tsg_model *m = tsg_problem_model_const(p);
    size_t n = tsg_model_nstruts(m), i, k;
    double *lv = calloc(TSG_LV * n, sizeof *lv), *f = calloc(4 * n, sizeof *f), worst = 0;
    for (k = 0; k < tsg_path_npoints(r) + 2 * tsg_path_nevents(r); k++) {
        const double *q = NULL;
        double lambda = 0, scale = 0, mx = 0;
        if (k < tsg_path_npoints(r)) {
            q = tsg_path_point_at(r, k)->q;
            lambda = tsg_path_point_at(r, k)->load_factor;
        } else {
            const tsg_event *e = tsg_path_event(r, (k - tsg_path_npoints(r)) / 2);
            q = (k - tsg_path_npoints(r)) % 2 ? (e->snap ? e->snap_q : NULL) : e->q;
            lambda = e->load_factor;
        }
        if (!q)
            continue;
        tsg_model_load_vector(m, lambda, q, lv);
        tsg_residual(m, lv, q, f, &scale);
        for (i = 0; i < 4 * n; i++)
            if (!(tsg_model_fixed(m, i / 4) & (1u << (i % 4))))
                mx = fmax(mx, fabs(f[i]));
        worst = fmax(worst, mx / scale);
    }
    free(lv), free(f);
    return worst;
}

static void gauge_paths(void)
{
    /* Issue 12's two cases (tests/path/): with free bases the path holds
       three base coordinates against the planar rigid motions.  Its points
       passed a residual on the other coordinates only, and the held ones
       carried up to 4.5e-4 (strut 1 loaded alone: strut 2 lying flat on
       the unstable branch) and 0.47 (tiny bottom ties: the snap-through's
       target has bases 1 and 3 at one x, where a1, b1, b3 do not fix the
       rotation) of the residual's yardstick.  Verified on every free
       coordinate, every reported state is an equilibrium to ftol (1e-12)
       of the yardstick; 1e-11 allows for the load vector's round-off. */
    const char *files[] = { "tests/path/strut1_load.json", "tests/path/tiny_bottom.json" };
    size_t i;
    for (i = 0; i < 2; i++) {
        tsg_problem *p = load(files[i]);
        tsg_path_options po;
        tsg_path_result *r = NULL;
        char msg[256] = "";
        if (!p)
            continue;
        tsg_path_options_default(&po);
        tsg_path(p, &po, &r, msg, sizeof msg);
        test_int(r != NULL, 1, "%s: a path (%s)", files[i], r ? tsg_path_message(r) : msg);
        if (r)
            test_le(worst_residual(p, r), 1e-11,
                    "%s: the worst independent residual of its "
                    "%zu points and %zu events' states, every free coordinate, relative",
                    files[i], tsg_path_npoints(r), tsg_path_nevents(r));
        tsg_path_result_free(r);
        tsg_problem_free(p);
    }
}

/* Example 1's prism (Table 4.1), every base free, with no vertical load
   but two opposite horizontal forces of `size` N on tops 1 and 2: along the
   line that joins them at rest, pulling them apart (aligned), or along x. */
static tsg_problem *pair_problem(double size, int aligned)
{
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1, 80 };
    tsg_model *m = NULL;
    tsg_problem *p;
    /* tops at rest at polar angles 150 and 270 degrees (eq. 3.21 with
       erratum 1): A2 - A1 points at -60 degrees */
    const double d[2] = { aligned ? 0.5 : 1, aligned ? -sqrt(0.75) : 0 };
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < 2; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.kind = TSG_LOAD_DEAD, l.at = 100, l.reference = TSG_TOP;
        l.force[0] = (j ? 1 : -1) * size * d[0];
        l.force[1] = (j ? 1 : -1) * size * d[1];
        if (!aligned)
            l.force[0] = -l.force[0];
        tsg_model_add_load(m, &l);
    }
    p = tsg_problem_alloc(m);
    if (p)
        tsg_problem_set_steps(p, 10);
    return p;
}

/* The largest difference of the tie lengths of the path's last point and
   of tsg_solve's last state from q0 (NULL: the unloaded start), over the
   longest strut; NaN if the solve does not converge. */
static double solve_difference(tsg_problem *p, const tsg_path_result *r, const double *q0)
{
    const tsg_model *m = tsg_problem_model_const(p);
    const tsg_path_point *a = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
    size_t nt = tsg_model_nties(m), i;
    double *w = calloc(nt, sizeof *w), d = NAN;
    tsg_result *s = NULL;
    if (q0)
        tsg_problem_start_q(p, q0);
    if (tsg_solve(p, &s, NULL, 0) == TSG_OK) {
        const tsg_step *b = tsg_result_step(s, tsg_result_nsteps(s) - 1);
        tsg_model_tie_lengths(m, a->q, w);
        d = 0;
        for (i = 0; i < nt; i++)
            d = fmax(d, fabs(w[i] - b->tie_length[i]) / tsg_model_longest(m));
    }
    tsg_result_free(s);
    free(w);
    return d;
}

static void balanced_pairs(void)
{
    /* With every base free, the unloaded prism turns freely about z, and
       the pair's moment about z takes that away.  The path used to take its
       first tangent at the start, where the bordered matrix is singular
       along the turn: it went off along the turn with the load factor
       -2e-17 and "turned back to zero load" (seen for the aligned pair at
       1e3 N, and the pair along x at every size; tsg_solve converges on the
       aligned ones).  References: tsg_solve's 10 fixed Newton steps reach
       the same end state (tie lengths, 1e-8 of the longest strut; both
       solve to 1e-12 of the residual's yardstick), and the moment about z
       of the load at the turned start vanishes (the work's derivative along
       the turn, by central differences). */
    const double sizes[3] = { 1e-3, 5, 5e3 };
    size_t k;
    for (k = 0; k < 3; k++) {
        tsg_problem *p = pair_problem(sizes[k], 1);
        tsg_path_options po;
        tsg_path_result *r = NULL;
        char msg[256] = "";
        if (!p)
            continue;
        tsg_path_options_default(&po);
        tsg_path(p, &po, &r, msg, sizeof msg);
        test_int(r != NULL && tsg_path_npoints(r) > 1, 1, "pair of %g N apart: a path (%s)",
                 sizes[k], r ? tsg_path_message(r) : msg);
        if (r && tsg_path_npoints(r) > 1) {
            test_int(tsg_path_point_at(r, 1)->load_factor > 0, 1,
                     "pair of %g N apart: the "
                     "first step goes along the load (load factor %.3g)",
                     sizes[k], tsg_path_point_at(r, 1)->load_factor);
            test_le(worst_residual(p, r), 1e-11,
                    "pair of %g N apart: every state verified "
                    "(relative residual, every free coordinate)",
                    sizes[k]);
            if (k < 2) {
                test_int(tsg_path_status(r), TSG_OK,
                         "pair of %g N apart: the path reaches "
                         "load factor 1 (%s)",
                         sizes[k], tsg_path_message(r));
                test_le(solve_difference(p, r, NULL), 1e-8,
                        "pair of %g N apart: the end state "
                        "is tsg_solve's (tie lengths over the longest strut)",
                        sizes[k]);
            }
        }
        tsg_path_result_free(r);
        tsg_problem_free(p);
    }
    {
        /* the pair along x: the start turns by 240 degrees (A2 - A1 from -60
           to 180 degrees), where the forces pull the tops apart */
        tsg_problem *p = pair_problem(5, 0);
        tsg_path_options po;
        tsg_path_result *r = NULL;
        char msg[256] = "";
        double turn = 0;
        if (!p)
            return;
        tsg_path_options_default(&po);
        tsg_path(p, &po, &r, msg, sizeof msg);
        test_int(r ? tsg_path_status(r) : TSG_EINVAL, TSG_OK,
                 "pair of 5 N along x: the path reaches load factor 1 (%s)",
                 r ? tsg_path_message(r) : msg);
        if (r) {
            const tsg_model *m = tsg_problem_model_const(p);
            const double *q0 = tsg_path_point_at(r, 0)->q;
            double lv[24], zero[24] = { 0 }, qt[12], w[3], pa, pb, h = 1e-5;
            int i;
            test_int(tsg_path_start_turn(r, &turn), 1,
                     "pair along x: the start is free to "
                     "turn at zero load, not under the load");
            test_abs(fmod(turn + 2 * M_PI, 2 * M_PI) * 180 / M_PI, 240, 1e-6,
                     "pair along x: the start turns to where the pair pulls the tops apart "
                     "(deg)");
            tsg_model_load_vector(m, 1.0, q0, lv);
            for (i = -1; i <= 1; i++) {
                tsg_model_rigid_motion(m, q0, i * h, 0, 0, qt);
                tsg_energy(m, zero, qt, &pa, NULL, NULL);
                tsg_energy(m, lv, qt, &pb, NULL, NULL);
                w[i + 1] = pa - pb;
            }
            /* the work is 5 N x 39.56 mm x cos of the turn (198 N mm at
               most): its derivative at the maximum is zero to the central
               differences' error, h^2 x 198 N mm = 2e-8 N mm, and the
               round-off of the work over h, 1e-13 x 198 / 1e-5 = 2e-6 */
            test_abs((w[2] - w[0]) / (2 * h), 0, 1e-5,
                     "pair along x: the load's moment "
                     "about z at the turned start (N mm)");
            test_le(w[0], w[1], "pair along x: the turned start is where the work is largest");
            test_le(worst_residual(p, r), 1e-11, "pair along x: every state verified");
            test_le(solve_difference(p, r, q0), 1e-8,
                    "pair along x: the end state is "
                    "tsg_solve's from the turned start (tie lengths over the longest strut)");
        }
        tsg_path_result_free(r);
        tsg_problem_free(p);
    }
}

int main(void)
{
    gauge_paths();
    balanced_pairs();
    events_in_path_order();
    bifurcation_accuracy();
    one_metric();
    fold_without_sign_change();
    snap_targets();
    example3_stepwise();
    example1_bifurcation();
    example2_fold();
    slack_event();
    adaptive_vs_fixed();
    example1_contact();
    example1_tie_contact();
    example1_new_branch();
    bad_options();
    return test_summary("path");
}
