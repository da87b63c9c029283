/* Load paths (src/path.c): pseudo-arclength continuation and its events,
   each confirmed by code independent of the path's own: the eigenvalues of
   the Hessian with the rigid motions projected out (tsg_stability), H v from
   tsg_energy's Hessian, tie lengths from the model, and fixed-step Newton
   (tsg_solve) for the states between events. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_problem.h"
#include "tsg.h"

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
    test_le(sqrt(hv / hn), 1e-6, "%s: critical eigenvector satisfies H v = 0 (|Hv|/|H|)",
            label);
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
    tsg_stability(m, lv, pt->q, tsg_rigid_modes(m, lv, 1e-12), 1e-9, ws, eig, &nev, &cls,
                  &index);
    tsg_stab_ws_free(ws);
    free(lv), free(eig);
    return index;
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
    test_int(e != NULL, 1, "example1: a bifurcation before 12 N (the thesis' 10 N state is a "
                           "saddle, tests/test_thesis.c)");
    if (e) {
        size_t before = index_at(p, tsg_path_point_at(r, e->point));
        size_t after = index_at(p, tsg_path_point_at(r, e->point + 1));
        test_le(0.9, e->load_factor, "example1: the bifurcation lies between 9 N ...");
        test_le(e->load_factor, 1.0, "example1: ... and 10 N (thesis: a minimum at 9 N, a "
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

static void example2_fold(void)
{
    /* Example 2's loads up to 1.5 times: a fold just past the thesis' final
       load, with the snap-through; never a silent wrong state */
    tsg_problem *p = load("problems/example2.json");
    tsg_path_result *r;
    const tsg_event *e;
    if (!p || !(r = follow(p, 1.5, "example2 x1.5"))) {
        tsg_problem_free(p);
        return;
    }
    check_points(r, "example2 x1.5");
    e = find_event(r, TSG_EVENT_FOLD, 0);
    test_int(e != NULL, 1, "example2 x1.5: a fold is reported");
    if (e) {
        size_t before = index_at(p, tsg_path_point_at(r, e->point));
        size_t after = index_at(p, tsg_path_point_at(r, e->point + 1));
        test_le(1.0, e->load_factor, "example2: the fold lies past the thesis' final load ...");
        test_le(e->load_factor, 1.5, "example2: ... and before 1.5 times it");
        check_eigen_event(p, e, "example2 fold");
        test_int((long)after - (long)before, 1,
                 "example2: one eigenvalue crosses (projected index before %zu, after %zu)",
                 before, after);
        test_int(e->det_sign_before * e->det_sign_after, -1,
                 "example2: the determinant of the reduced Hessian changes sign");
        test_le(0.1, e->load_alignment, "example2: dg/dlambda . v != 0 at a fold");
        test_int(e->snap, 1, "example2: a stable state to snap to was found");
        test_int(e->snap_class, TSG_STAB_MINIMUM, "example2: it is a minimum");
        test_le(e->snap_pi, e->pi, "example2: the snap lowers Pi");
        test_le(1e-3, e->snap_max_jump, "example2: the snap is a jump (largest coordinate)");
    }
    tsg_path_result_free(r);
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
    p = load("problems/section2_5.json");
    if (p) {
        tsg_path_options_default(&po);
        test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_ESINGULAR,
                 "section 2.5: no stiffness at zero load: the path cannot start (%s)", msg);
        tsg_problem_free(p);
    }
}

int main(void)
{
    example1_bifurcation();
    example2_fold();
    slack_event();
    adaptive_vs_fixed();
    bad_options();
    return test_summary("path");
}
