/* SPDX-License-Identifier: MIT */
/* The path of a large structure (src/analysis/path_sparse.c: the sparse
   Hessian, block elimination on its LDL^T with refinement, the index from
   its inertia) against the dense path (tsg_path_options.sparse_min_struts
   forcing each) on the same problems: the same points (load factors and
   states to 1e-9), the same index and sign of det at every point, the same
   events (kind, load factor to 1e-9, the index and det sign on either
   side); and the sparse fold's eigenvector checked against tsg_energy's
   dense Hessian (H v = 0), independently of the path's own matrices. */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "test_util.h"
#include "tsg.h"

/* Example 1's prism with n struts, its rings scaled as in
   scripts/bench_scale.c and scripts/path_prism.sh (free lengths times
   sin(pi/n)/sin(pi/3), stiffnesses divided by it), `total` newtons down
   shared among the tops, bases free on the floor; no contact events. */
static tsg_problem *prism_problem(size_t n, double total)
{
    const double s = sin(M_PI / 3) / sin(M_PI / (double)n);
    tsg_prism pr = { n, 100, 0.5 * s, 35 / s, 0.3 * s, 52 / s, 1, 80 };
    tsg_model *m = NULL;
    tsg_problem *p;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < n; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.force[2] = -total / (double)n, l.at = 100;
        tsg_model_add_load(m, &l);
    }
    p = tsg_problem_alloc(m);
    if (p) {
        tsg_problem_options(p)->contact_radius = 0;
        tsg_problem_options(p)->ftol = 1e-10;
    }
    return p;
}

static tsg_path_result *run(tsg_problem *p, int sparse, tsg_after_fold af, double to)
{
    tsg_path_options po;
    tsg_path_result *r = NULL;
    char msg[256] = "";
    tsg_path_options_default(&po);
    po.sparse_min_struts = sparse ? 1 : INT_MAX;
    po.after_fold = af;
    po.lambda_end = to;
    tsg_path(p, &po, &r, msg, sizeof msg);
    return r;
}

/* The largest difference of two states, angles in radians and base
   coordinates over the longest strut. */
static double state_diff(const tsg_model *m, const double *a, const double *b)
{
    const size_t nq = 4 * tsg_model_nstruts(m);
    const double L = tsg_model_longest(m);
    double d = 0;
    size_t i;
    for (i = 0; i < nq; i++)
        d = fmax(d, fabs(a[i] - b[i]) / (i % 4 < 2 ? L : 1));
    return d;
}

/* Dense and sparse paths of p compared point by point and event by event;
   up to `upto` events when the dense path snaps through past a fold (the
   sparse one ends there). */
static void compare(tsg_problem *p, tsg_after_fold af, double to, const char *label)
{
    const tsg_model *m = tsg_problem_model_const(p);
    tsg_path_result *rd = run(p, 0, af, to), *rs = run(p, 1, af, to);
    size_t i, np, ne, bad_index = 0;
    double dl = 0, dq = 0, de = 0;
    if (!rd || !rs) {
        test_int(0, 1, "%s: both paths run", label);
        tsg_path_result_free(rd), tsg_path_result_free(rs);
        return;
    }
    np = tsg_path_npoints(rd);
    ne = tsg_path_nevents(rd);
    if (af == TSG_AFTER_FOLD_JUMP)
        /* the dense path goes on from a snap-through the sparse one does
           not compute: compare up to the first fold */
        for (i = 0; i < ne; i++)
            if (tsg_path_event(rd, i)->kind == TSG_EVENT_FOLD) {
                np = tsg_path_event(rd, i)->point + 2, ne = i + 1;
                break;
            }
    if (np > tsg_path_npoints(rd))
        np = tsg_path_npoints(rd);
    test_int((int)tsg_path_npoints(rs), (int)np, "%s: the same number of points (%zu dense)", label,
             tsg_path_npoints(rd));
    test_int((int)tsg_path_nevents(rs), (int)ne, "%s: the same number of events", label);
    for (i = 0; i < np && i < tsg_path_npoints(rs); i++) {
        const tsg_path_point *a = tsg_path_point_at(rd, i), *b = tsg_path_point_at(rs, i);
        dl = fmax(dl, fabs(a->load_factor - b->load_factor));
        dq = fmax(dq, state_diff(m, a->q, b->q));
        bad_index += a->index != b->index || a->det_sign != b->det_sign;
    }
    test_le(dl, 1e-9, "%s: load factors of the points, dense against sparse", label);
    test_le(dq, 1e-9, "%s: states of the points (rad, longest struts)", label);
    test_int((int)bad_index, 0, "%s: points whose index or sign of det differ", label);
    for (i = 0; i < ne && i < tsg_path_nevents(rs); i++) {
        const tsg_event *a = tsg_path_event(rd, i), *b = tsg_path_event(rs, i);
        test_int(b->kind, a->kind, "%s: event %zu's kind", label, i + 1);
        de = fabs(a->load_factor - b->load_factor);
        test_le(de, 1e-9, "%s: event %zu (%s) load factor %.12g, dense %.12g", label, i + 1,
                tsg_event_kind_name(a->kind), b->load_factor, a->load_factor);
        test_int((int)(b->index_before * 10 + b->index_after),
                 (int)(a->index_before * 10 + a->index_after),
                 "%s: event %zu's index before and after (10 before + after)", label, i + 1);
        test_int(b->det_sign_before * 10 + b->det_sign_after,
                 a->det_sign_before * 10 + a->det_sign_after,
                 "%s: event %zu's det signs before and after", label, i + 1);
        test_int((int)b->state_index, (int)a->state_index, "%s: event %zu's state index", label,
                 i + 1);
    }
    tsg_path_result_free(rd);
    tsg_path_result_free(rs);
}

/* The sparse path's fold on the prism of n struts: its eigenvector v is a
   null vector of the Hessian that tsg_energy assembles densely at the
   fold's state, |H v| / (|H|_F |v|) on the free coordinates, and the
   fold's load factor is past every point before it. */
static void fold_null_vector(size_t n)
{
    tsg_problem *p = prism_problem(n, 40);
    const tsg_model *m = p ? tsg_problem_model_const(p) : NULL;
    tsg_path_result *r = p ? run(p, 1, TSG_AFTER_FOLD_JUMP, 1) : NULL;
    const tsg_event *e = NULL;
    size_t i, j, nq = 4 * n, nf = 0;
    double *H = NULL, *lv = NULL, hv = 0, hn = 0, vn = 0, lmax = 0;
    unsigned char *fr = NULL;
    for (i = 0; r && i < tsg_path_nevents(r); i++)
        if (tsg_path_event(r, i)->kind == TSG_EVENT_FOLD)
            e = tsg_path_event(r, i);
    test_int(e != NULL, 1, "prism of %zu struts, sparse: a fold on the path (%s)", n,
             r ? tsg_path_message(r) : "no result");
    if (!e || !e->eigvec)
        goto done;
    H = calloc(nq * nq, sizeof *H);
    lv = calloc(TSG_LV * n, sizeof *lv);
    fr = calloc(nq, 1);
    if (!H || !lv || !fr)
        goto done;
    tsg_model_load_vector(m, e->load_factor, e->q, lv);
    tsg_energy(m, lv, e->q, NULL, NULL, H);
    tsg_model_active(m, NULL, 0, fr, NULL);
    for (i = 0; i < nq; i++) {
        double s = 0;
        if (!fr[i])
            continue;
        nf++;
        for (j = 0; j < nq; j++)
            if (fr[j]) {
                s += H[i * nq + j] * e->eigvec[j];
                hn += H[i * nq + j] * H[i * nq + j];
            }
        hv += s * s;
        vn += e->eigvec[i] * e->eigvec[i];
    }
    test_le(sqrt(hv) / (sqrt(hn) * sqrt(vn)), 1e-6,
            "prism of %zu struts, sparse fold at %.10g: |H v| / (|H| |v|), H from tsg_energy on "
            "the %zu free coordinates",
            n, e->load_factor, nf);
    for (i = 0; i + 1 < tsg_path_npoints(r); i++)
        lmax = fmax(lmax, tsg_path_point_at(r, i)->load_factor);
    test_le(lmax, e->load_factor + 1e-9, "prism of %zu struts: no point before the fold above it",
            n);
    test_int(tsg_path_status(r), TSG_ENOCONV,
             "prism of %zu struts, sparse: the path ends at the fold (no snap-through)", n);
done:
    free(H), free(lv), free(fr);
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* A problem of problems/ with contact events off (the sparse path has
   none) compared in both modes.  Not cable_slack.json: once its cables
   slacken the Hessian is singular along the path (a mechanism, the least
   eigenvalue 1e-11) and neither path converges there, each regularised in
   its own way. */
static void bundled(const char *path, tsg_after_fold af, double to)
{
    tsg_problem *p = load(path);
    if (!p)
        return;
    tsg_problem_options(p)->contact_radius = 0;
    compare(p, af, to, path);
    tsg_problem_free(p);
}

/* Example 1's symmetric bifurcation, where a pair of eigenvalues (D3)
   crosses zero together: the sparse path's Hessian holds the gauge, which
   splits the pair, and locates the first pivot that turns negative, not
   the pair's mean (docs/path.md, "Large structures"): the load factor to
   1e-6 of the symmetric model's 0.9594760667248 (tests/test_path.c, to
   1e-10 there), the index from 0 to 2 across it. */
static void example1_pair(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_result *r;
    const tsg_event *e = NULL;
    size_t i;
    if (!p)
        return;
    tsg_problem_options(p)->contact_radius = 0;
    r = run(p, 1, TSG_AFTER_FOLD_JUMP, 1.2);
    for (i = 0; r && i < tsg_path_nevents(r) && !e; i++)
        if (tsg_path_event(r, i)->kind == TSG_EVENT_BIFURCATION)
            e = tsg_path_event(r, i);
    test_int(e != NULL, 1, "example 1, sparse: a bifurcation on the path");
    if (e) {
        test_abs(e->load_factor, 0.9594760667248, 1e-6,
                 "example 1, sparse: the symmetric bifurcation's load factor");
        test_int((int)(e->index_before * 10 + e->index_after), 2,
                 "example 1, sparse: index 0 before, 2 after (10 before + after)");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

int main(void)
{
    size_t sizes[] = { 24, 40 }, k;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        char label[64];
        tsg_problem *p = prism_problem(sizes[k], 40);
        snprintf(label, sizeof label, "prism of %zu struts, 40 N", sizes[k]);
        if (p)
            compare(p, TSG_AFTER_FOLD_JUMP, 1, label);
        tsg_problem_free(p);
    }
    fold_null_vector(24);
    example1_pair();
    bundled("problems/example2.json", TSG_AFTER_FOLD_JUMP, 1.1);
    bundled("problems/slack_lateral.json", TSG_AFTER_FOLD_JUMP, 1);
    return test_summary("path_sparse");
}
