/* SPDX-License-Identifier: MIT */
/* The sparse Hessian and the sparse Newton backend (src/physics/energy_sparse.h,
   src/solvers/newton_sparse.c): the sparse Hessian against the dense one of
   tsg_energy, entry by entry; the sparse Newton path against the dense one
   on the thesis' Examples 1 and 2, step by step; the inertia of the LDL^T
   against the dense eigenvalues; a large prism. */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "solvers/backend.h"
#include "physics/energy_sparse.h"
#include "test_util.h"
#include "tsg.h"

/* Example 1's prism (problems/example1.json) with n struts, its rings scaled
   as in scripts/bench_scale.c: the free ring radii of n = 3 kept (free
   lengths times sin(pi/n)/sin(pi/3)), the ring stiffnesses times
   sin(pi/3)/sin(pi/n) so that each node's radial pull is Example 1's
   (eq. 3.16-3.17); Yin's equations have a solution for every n. */
static tsg_model *prism(size_t n)
{
    const double s = sin(M_PI / 3) / sin(M_PI / (double)n);
    tsg_prism p = { n, 100, 0.5 * s, 35 / s, 0.3 * s, 52 / s, 1, 80 };
    tsg_model *m = NULL;
    if (tsg_model_from_prism(&p, &m) != TSG_OK)
        return NULL;
    return m;
}

/* A load of every kind on strut j: a force off the top, both moments. */
static void add_loads(tsg_model *m, size_t j)
{
    tsg_load l;
    memset(&l, 0, sizeof l);
    l.strut = j;
    l.force[0] = urange(-3, 3), l.force[1] = urange(-3, 3), l.force[2] = urange(-10, 0);
    l.at = urange(20, 100);
    l.moment_eps = urange(-50, 50), l.moment_beta = urange(-50, 50);
    tsg_model_add_load(m, &l);
}

/* The largest |entry| of the dense Hessian and the largest difference of
   the sparse one from it over every entry (both triangles, inside and
   outside the pattern). */
static void compare_hessians(const tsg_model *m, const double *lv, const double *q,
                             const char *what)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    double *H = malloc(nq * nq * sizeof *H), *g = malloc(nq * sizeof *g);
    double *gs = malloc(nq * sizeof *gs), big = 0, diff = 0, gdiff = 0, pi, pis;
    tsg_sparse_hessian *h = tsg_sparse_hessian_alloc(m);
    size_t i, j;
    if (!H || !g || !gs || !h) {
        test_int(0, 1, "%s: allocation", what);
        goto out;
    }
    tsg_energy(m, lv, q, &pi, g, H);
    test_int(tsg_sparse_assemble(m, lv, q, h, &pis, gs), TSG_OK, "%s: sparse assembly", what);
    for (i = 0; i < nq; i++) {
        gdiff = fmax(gdiff, fabs(gs[i] - g[i]));
        for (j = 0; j < nq; j++) {
            big = fmax(big, fabs(H[i * nq + j]));
            diff = fmax(diff, fabs(tsg_sparse_entry(&h->lower, i, j) - H[i * nq + j]));
        }
    }
    /* the same kernels summed in another order: round-off, 1e-13 of the
       largest entry */
    test_abs(diff, 0, 1e-13 * big, "%s: sparse Hessian = dense, every entry (%zu stored)", what,
             h->lower.nnz);
    test_abs(gdiff, 0, 0, "%s: gradient of the sparse assembly = tsg_energy's", what);
    test_abs(pis, pi, 0, "%s: Pi of the sparse assembly = tsg_energy's", what);
    if (nq > 4) {
        /* an irregular state is far from equilibrium and its Hessian
           indefinite: the LDL^T's negative pivots against the eigenvalues,
           with strut 1's base held (the translations leave Pi's Hessian
           unchanged, two exactly zero eigenvalues whose signs are
           round-off) */
        unsigned char *all = malloc(nq);
        tsg_sparse_factor *f = tsg_sparse_factor_alloc(&h->lower);
        double rel_min;
        size_t neg = 0, dneg;
        if (all && f) {
            memset(all, 1, nq);
            all[TSG_Q_A] = all[TSG_Q_B] = 0;
            dneg = hessian_negative(m, lv, q, all, &rel_min);
            tsg_sparse_factorise(f, &h->lower, all, 0, NULL, NULL, NULL);
            tsg_sparse_inertia(f, 0, &neg, NULL);
            test_int((long)neg, (long)dneg,
                     "%s: negative LDL^T pivots = negative eigenvalues "
                     "(GSL) of the indefinite Hessian (least |eigenvalue| %.2g of the largest)",
                     what, rel_min);
        }
        free(all);
        tsg_sparse_factor_free(f);
    }
out:
    tsg_sparse_hessian_free(h);
    free(H);
    free(g);
    free(gs);
}

/* tsg_sparse_congruence_blocks (B H B^T with a 4 x 4 block per strut, the
   metric of the motions' L^-1 in tsg_sparse_stability) against the dense
   product of the same blocks, every entry of the full matrix: random lower
   triangular blocks with a unit diagonal and entries in [-1, 1], the dense
   Hessian from tsg_energy.  The block structure keeps the pattern, so the
   entries outside it stay 0; the products sum the same terms in another
   order (round-off, 1e-13 of the largest entry). */
static void compare_congruence(const tsg_model *m, const double *lv, const double *q,
                               const char *what)
{
    const size_t n = tsg_model_nstruts(m), nq = TSG_QPS * n;
    double *H = malloc(nq * nq * sizeof *H), *B = malloc(16 * n * sizeof *B);
    double *BH = malloc(nq * nq * sizeof *BH), big = 0, diff = 0;
    tsg_sparse_hessian *h = tsg_sparse_hessian_alloc(m);
    size_t i, j, k;
    if (!H || !B || !BH || !h) {
        test_int(0, 1, "%s: allocation", what);
        goto out;
    }
    for (j = 0; j < n; j++)
        for (i = 0; i < 4; i++)
            for (k = 0; k < 4; k++)
                B[16 * j + 4 * i + k] = k < i ? urange(-1, 1) : k == i ? 1 : 0;
    tsg_energy(m, lv, q, NULL, NULL, H);
    tsg_sparse_assemble(m, lv, q, h, NULL, NULL);
    tsg_sparse_congruence_blocks(h, B);
    /* BH = B H, then (B H) B^T entry by entry, B block diagonal */
    for (i = 0; i < nq; i++)
        for (j = 0; j < nq; j++) {
            double sum = 0;
            for (k = 0; k < 4; k++)
                sum += B[16 * (i / 4) + 4 * (i % 4) + k] * H[(4 * (i / 4) + k) * nq + j];
            BH[i * nq + j] = sum;
        }
    for (i = 0; i < nq; i++)
        for (j = 0; j < nq; j++) {
            double sum = 0;
            for (k = 0; k < 4; k++)
                sum += BH[i * nq + 4 * (j / 4) + k] * B[16 * (j / 4) + 4 * (j % 4) + k];
            big = fmax(big, fabs(sum));
            diff = fmax(diff, fabs(tsg_sparse_entry(&h->lower, i, j) - sum));
        }
    test_abs(diff, 0, 1e-13 * big,
             "%s: block congruence B H B^T = the dense product, every "
             "entry",
             what);
out:
    tsg_sparse_hessian_free(h);
    free(H);
    free(B);
    free(BH);
}

/* The constraint Hessians added to the sparse pattern against
   tsg_constraints_hessian, at random multipliers. */
static void compare_constraints(const tsg_model *m, const double *lv, const double *q,
                                const char *what)
{
    const unsigned flags = TSG_CON_TENSION | TSG_CON_GROUND;
    const size_t nq = TSG_QPS * tsg_model_nstruts(m), nc = tsg_constraints_count(m, flags);
    double *H = malloc(nq * nq * sizeof *H), *mult = malloc((nc + 1) * sizeof *mult);
    double big = 0, diff = 0, factor = urange(0.5, 2);
    tsg_sparse_hessian *h = tsg_sparse_hessian_alloc(m);
    size_t i, j;
    if (!H || !mult || !h) {
        test_int(0, 1, "%s: allocation", what);
        goto out;
    }
    for (i = 0; i < nc; i++)
        mult[i] = urand() < 0.3 ? 0 : urange(0, 5);
    tsg_energy(m, lv, q, NULL, NULL, H);
    for (i = 0; i < nq * nq; i++)
        H[i] *= factor;
    tsg_constraints_hessian(m, flags, q, mult, H);
    tsg_sparse_assemble(m, lv, q, h, NULL, NULL);
    test_int(tsg_sparse_add_constraints(m, flags, q, mult, factor, h), TSG_OK,
             "%s: sparse constraint Hessians", what);
    for (i = 0; i < nq; i++)
        for (j = 0; j < nq; j++) {
            big = fmax(big, fabs(H[i * nq + j]));
            diff = fmax(diff, fabs(tsg_sparse_entry(&h->lower, i, j) - H[i * nq + j]));
        }
    test_abs(diff, 0, 1e-13 * big,
             "%s: factor d2Pi + sum mult d2g, sparse = dense (round-off, 1e-13 of the largest)",
             what);
out:
    tsg_sparse_hessian_free(h);
    free(H);
    free(mult);
}

static void hessian_checks(void)
{
    static const size_t ns[] = { 1, 3, 5, 12 };
    size_t c;
    for (c = 0; c < sizeof ns / sizeof ns[0]; c++) {
        const size_t n = ns[c], nq = TSG_QPS * n;
        tsg_model *m = n == 1 ? tsg_model_alloc(1) : prism(n);
        double *q = malloc(nq * sizeof *q), *lv = malloc(TSG_LV * n * sizeof *lv);
        char what[64];
        size_t j, i;
        if (!m || !q || !lv) {
            test_int(0, 1, "n = %zu: model", n);
            free(q), free(lv), tsg_model_free(m);
            continue;
        }
        if (n == 1) {
            tsg_model_set_length(m, 0, 100);
        } else {
            tsg_options o;
            tsg_options_default(&o);
            test_int(tsg_yin(tsg_model_prism(m), &o, q, NULL), TSG_OK, "n = %zu: Yin's start", n);
        }
        if (n == 5) {
            /* a tie with both ends on one strut, and a slack cable */
            tsg_tie t = { "S", 2, TSG_BASE, 2, TSG_TOP, 0.7, 60, TSG_TIE_SPRING };
            tsg_model_add_tie(m, &t);
            tsg_model_set_tie_kind(m, 0, TSG_TIE_CABLE);
        }
        for (j = 0; j < n; j++)
            add_loads(m, j);
        /* an irregular state: Yin's (or zero) moved by up to 10 mm and 0.2 rad */
        for (i = 0; i < nq; i++)
            q[i] = (n == 1 ? 0 : q[i]) +
                   (i % TSG_QPS < TSG_Q_EPS ? urange(-10, 10) : urange(-0.2, 0.2));
        if (n == 5) /* the cable slack: its ends together */
            q[TSG_QPS * 1 + TSG_Q_A] = q[0] + 1, q[TSG_QPS * 1 + TSG_Q_B] = q[1];
        tsg_model_load_vector(m, 1.0, q, lv);
        snprintf(what, sizeof what, "n = %zu%s", n, n == 5 ? " (one-strut tie, slack cable)" : "");
        compare_hessians(m, lv, q, what);
        compare_congruence(m, lv, q, what);
        compare_constraints(m, lv, q, what);
        free(q);
        free(lv);
        tsg_model_free(m);
    }
}

/* The gauge and active mask of tsg_solve (src/analysis/solve.c): a gauge for the
   rigid motions at this load, chosen at step 1 and again when the motions
   change; the active coordinates are the free ones minus the gauge. */
typedef struct {
    unsigned mask;
    size_t gauge[3], ng;
} gauge_state;

static void active_mask(const tsg_model *m, const double *lv, const double *q, const tsg_options *o,
                        size_t step, gauge_state *gs, double *T, unsigned char *active)
{
    size_t i, j;
    unsigned rigid = tsg_rigid_modes(m, lv, o->sym_tol);
    if (step == 1 || rigid != gs->mask) {
        gs->mask = rigid;
        gs->ng = tsg_rigid_gauge(m, q, rigid, T, gs->gauge);
    }
    for (j = 0; j < tsg_model_nstruts(m); j++)
        for (i = 0; i < TSG_QPS; i++)
            active[TSG_QPS * j + i] = !(tsg_model_fixed(m, j) & (1u << i));
    for (i = 0; i < gs->ng; i++)
        active[gs->gauge[i]] = 0;
}

/* Both Newton backends along the problem's load path from Yin's unloaded
   state, each from its own previous equilibrium (the thesis' continuation),
   and the inertia of the sparse LDL^T at every state against the dense
   eigenvalues. */
static void path_checks(const char *file, size_t *mins, size_t *saddles)
{
    tsg_problem *p = load(file);
    const tsg_model *m;
    const tsg_options *o;
    size_t n, nq, s, steps, i;
    double *qd, *qs, *lv, *T, *eig, lmax = 0;
    unsigned char *active;
    gauge_state gs = { 0, { 0, 0, 0 }, 0 };
    tsg_stab_ws *sw;
    void *wd, *ws;
    tsg_sparse_hessian *h;
    tsg_sparse_factor *f;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    o = tsg_problem_options_const(p);
    n = tsg_model_nstruts(m), nq = TSG_QPS * n, steps = tsg_problem_steps(p);
    for (i = 0; i < n; i++)
        lmax = fmax(lmax, tsg_model_length(m, i));
    qd = malloc(nq * sizeof *qd), qs = malloc(nq * sizeof *qs);
    lv = malloc(TSG_LV * n * sizeof *lv), T = malloc(3 * nq * sizeof *T);
    active = malloc(nq);
    eig = malloc(nq * sizeof *eig);
    sw = tsg_stab_ws_alloc(m);
    wd = tsg_backend_newton.alloc(m), ws = tsg_backend_newton_sparse.alloc(m);
    h = tsg_sparse_hessian_alloc(m);
    f = h ? tsg_sparse_factor_alloc(&h->lower) : NULL;
    if (!qd || !qs || !lv || !T || !active || !wd || !ws || !f) {
        test_int(0, 1, "%s: allocation", file);
        goto out;
    }
    tsg_yin(tsg_model_prism(m), o, qd, NULL);
    memcpy(qs, qd, nq * sizeof *qs);
    for (s = 1; s <= steps; s++) {
        tsg_backend_info id, is;
        tsg_status sd, ss;
        double dq = 0, rel_min, fmax_ = 0, scale, *fr = malloc(nq * sizeof *fr);
        size_t neg_dense, neg, zero;
        memset(&id, 0, sizeof id), memset(&is, 0, sizeof is);
        tsg_model_load_vector(m, (double)s / (double)steps, qd, lv);
        active_mask(m, lv, qd, o, s, &gs, T, active);
        sd = tsg_backend_newton.solve(m, lv, active, o, wd, qd, &id);
        ss = tsg_backend_newton_sparse.solve(m, lv, active, o, ws, qs, &is);
        test_int(ss, sd, "%s step %zu: sparse Newton's status = dense Newton's", file, s);
        test_int(is.iterations, id.iterations, "%s step %zu: the same number of iterations", file,
                 s);
        for (i = 0; i < nq; i++)
            dq = fmax(dq, fabs(qs[i] - qd[i]) * (i % TSG_QPS < TSG_Q_EPS ? 1 / lmax : 1));
        /* the same iteration on the same equations, the linear solves
           differing by round-off: the converged states agree far inside the
           tolerance ftol (relative to the forces) */
        test_abs(dq, 0, 1e-9, "%s step %zu: states agree (angles rad, bases / strut length)", file,
                 s);
        if (fr && tsg_residual(m, lv, qs, fr, &scale) == TSG_OK) {
            for (i = 0; i < nq; i++)
                if (active[i])
                    fmax_ = fmax(fmax_, fabs(fr[i]));
            test_le(fmax_, o->ftol * scale,
                    "%s step %zu: sparse residual (tsg_residual) within "
                    "ftol x scale",
                    file, s);
        }
        free(fr);
        /* inertia of the sparse LDL^T at the sparse equilibrium */
        neg_dense = hessian_negative(m, lv, qs, active, &rel_min);
        tsg_sparse_assemble(m, lv, qs, h, NULL, NULL);
        if (tsg_sparse_factorise(f, &h->lower, active, 0, NULL, NULL, NULL) == TSG_OK) {
            tsg_sparse_inertia(f, o->eig_tol, &neg, &zero);
            test_int((long)neg, (long)neg_dense,
                     "%s step %zu: negative pivots = negative dense eigenvalues (GSL)", file, s);
            if (sw && eig) {
                /* the index of tsg_stability, which projects the rigid
                   motions out instead of holding a gauge */
                size_t neig, index;
                tsg_stab_class cls;
                tsg_stability(m, lv, qs, gs.mask, o->eig_tol, sw, eig, &neig, &cls, &index);
                test_int((long)neg, (long)index,
                         "%s step %zu: negative pivots = "
                         "tsg_stability's index",
                         file, s);
            }
            if (rel_min > o->eig_tol)
                test_int((long)zero, 0,
                         "%s step %zu: no zero pivot (least |eigenvalue| %.3g "
                         "of the largest)",
                         file, s, rel_min);
            if (neg_dense == 0)
                ++*mins;
            else
                ++*saddles;
        } else {
            test_int(0, 1, "%s step %zu: sparse factorisation", file, s);
        }
    }
out:
    tsg_sparse_factor_free(f);
    tsg_sparse_hessian_free(h);
    tsg_backend_newton.free(wd);
    tsg_backend_newton_sparse.free(ws);
    free(qd), free(qs), free(lv), free(T), free(active), free(eig);
    tsg_stab_ws_free(sw);
    tsg_problem_free(p);
}

/* A large prism under the load of scripts/bench_scale.c (15 N down in all,
   15/n N at every top, 10 steps): every step converges, its residual checked
   by tsg_residual.  The tolerance is ftol = 1e-10: the round-off of the
   residual grows like n in this family (its ring ties are 2 R sin(pi/n) long
   at a fixed radius), max |f| / fscale at Yin's exact state being 8e-13 at
   n = 1000 and 2.7e-12 at n = 3000 (docs/scaling.md), above the default
   1e-12. */
static void large_prism(size_t n)
{
    tsg_model *m = prism(n);
    const size_t nq = TSG_QPS * n;
    double *q = malloc(nq * sizeof *q), *lv = malloc(TSG_LV * n * sizeof *lv);
    double *T = malloc(3 * nq * sizeof *T), *fr = malloc(nq * sizeof *fr), worst = 0;
    unsigned char *active = malloc(nq);
    tsg_options o;
    gauge_state gs = { 0, { 0, 0, 0 }, 0 };
    void *ws = NULL;
    size_t s, j, i, failed = 0;
    tsg_options_default(&o);
    o.ftol = 1e-10;
    if (m)
        ws = tsg_backend_newton_sparse.alloc(m);
    if (!m || !q || !lv || !T || !fr || !active || !ws ||
        tsg_yin(tsg_model_prism(m), &o, q, NULL) != TSG_OK) {
        test_int(0, 1, "n = %zu: set up", n);
        goto out;
    }
    for (j = 0; j < n; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.force[2] = -15.0 / (double)n, l.at = 100;
        tsg_model_add_load(m, &l);
    }
    for (s = 1; s <= 10; s++) {
        tsg_backend_info info;
        double scale, fmx = 0;
        memset(&info, 0, sizeof info);
        tsg_model_load_vector(m, (double)s / 10.0, q, lv);
        active_mask(m, lv, q, &o, s, &gs, T, active);
        failed += tsg_backend_newton_sparse.solve(m, lv, active, &o, ws, q, &info) != TSG_OK;
        tsg_residual(m, lv, q, fr, &scale);
        for (i = 0; i < nq; i++)
            if (active[i])
                fmx = fmax(fmx, fabs(fr[i]) / (o.ftol * scale));
        worst = fmax(worst, fmx);
    }
    test_int((long)failed, 0, "n = %zu: every one of 10 load steps converges (sparse Newton)", n);
    test_le(worst, 1, "n = %zu: largest residual (tsg_residual) / (ftol x scale) over the path", n);
out:
    tsg_backend_newton_sparse.free(ws);
    tsg_model_free(m);
    free(q), free(lv), free(T), free(fr), free(active);
}

/* Example 1's first load step with every coordinate active: the Newton
   matrix has the three rigid motions in its null space, so the
   factorisation must be regularised (options.singular_rcond) as in
   src/solvers/newton.c (the LDL^T's pivot ratio there is 6e-20, below the default
   1e-14); both backends then reach an equilibrium (tsg_residual). */
static void singular_checks(void)
{
    tsg_problem *p = load("problems/example1.json");
    const tsg_backend *be[2] = { &tsg_backend_newton, &tsg_backend_newton_sparse };
    int b;
    if (!p)
        return;
    for (b = 0; b < 2; b++) {
        const tsg_model *m = tsg_problem_model_const(p);
        const tsg_options *o = tsg_problem_options_const(p);
        double q[12], lv[24], f[12], scale, fmx = 0;
        unsigned char active[12];
        tsg_backend_info info;
        void *ws = be[b]->alloc(m);
        tsg_status st;
        size_t i;
        memset(&info, 0, sizeof info);
        memset(active, 1, sizeof active);
        tsg_yin(tsg_model_prism(m), o, q, NULL);
        tsg_model_load_vector(m, 0.1, q, lv);
        st = ws ? be[b]->solve(m, lv, active, o, ws, q, &info) : TSG_ENOMEM;
        test_int(st, TSG_OK, "%s without a gauge (singular Newton matrix): converges", be[b]->name);
        tsg_residual(m, lv, q, f, &scale);
        for (i = 0; i < 12; i++)
            fmx = fmax(fmx, fabs(f[i]));
        test_le(fmx, o->ftol * scale,
                "%s without a gauge: residual (tsg_residual) within "
                "ftol x scale",
                be[b]->name);
        be[b]->free(ws);
    }
    tsg_problem_free(p);
}

/* tsg_solve with sparse matrices (solver.sparse_min_struts = 1) against
   dense ones on a bundled problem: the same states to round-off of the
   solve's tolerance, the same status, and the same class and index at
   every state (the sparse ones from CHOLMOD's inertia, the dense ones from
   the eigenvalues at the last state and the LDL^T inertia before it). */
static void solve_sparse_vs_dense(const char *file)
{
    tsg_problem *p = load(file);
    tsg_result *rd = NULL, *rs = NULL;
    size_t i, k, ns, nq;
    double dq = 0;
    int same_class = 1;
    if (!p)
        return;
    nq = TSG_QPS * tsg_model_nstruts(tsg_problem_model_const(p));
    tsg_problem_options(p)->sparse_min_struts = INT_MAX;
    tsg_solve(p, &rd, NULL, 0);
    tsg_problem_options(p)->sparse_min_struts = 1;
    tsg_solve(p, &rs, NULL, 0);
    if (!rd || !rs) {
        test_int(0, 1, "%s: solved dense and sparse", file);
        goto out;
    }
    ns = tsg_result_nsteps(rd);
    test_int((long)tsg_result_nsteps(rs), (long)ns, "%s: as many states sparse as dense", file);
    test_int(tsg_result_status(rs), tsg_result_status(rd), "%s: the same status", file);
    for (i = 0; i < ns && i < tsg_result_nsteps(rs); i++) {
        const tsg_step *a = tsg_result_step(rd, i), *b = tsg_result_step(rs, i);
        for (k = 0; k < nq; k++)
            dq = fmax(dq, fabs(a->q[k] - b->q[k]));
        if (a->stab_class != b->stab_class || a->stab_index != b->stab_index) {
            same_class = 0;
            printf("  state %zu: dense %s %zu, sparse %s %zu\n", i,
                   tsg_stab_class_name(a->stab_class), a->stab_index,
                   tsg_stab_class_name(b->stab_class), b->stab_index);
        }
    }
    /* two factorisations of the same Newton systems: the iterates differ by
       round-off amplified by the conditioning, far below the 1e-12 relative
       residual tolerance's effect on the state (mm and rad here) */
    test_le(dq, 1e-9, "%s: largest coordinate difference sparse - dense", file);
    test_int(same_class, 1, "%s: the same class and index at every state", file);
out:
    tsg_result_free(rd);
    tsg_result_free(rs);
    tsg_problem_free(p);
}

int main(void)
{
    test_seed(0x2545f4914f6cdd1dull);
    solve_sparse_vs_dense("problems/example1.json");
    solve_sparse_vs_dense("problems/example2.json");
    solve_sparse_vs_dense("problems/example3.json");
    solve_sparse_vs_dense("problems/cable_slack.json");
    solve_sparse_vs_dense("problems/section2_5.json");
    size_t mins = 0, saddles = 0;
    hessian_checks();
    path_checks("problems/example1.json", &mins, &saddles);
    path_checks("problems/example2.json", &mins, &saddles);
    /* Example 1's last state is a saddle of index 2 (tsg_solve's report,
       tests/cli/example1.out): the inertia was checked at minima and at
       saddles */
    test_le(1, (double)mins, "inertia checked at a minimum (%zu minima)", mins);
    test_le(1, (double)saddles, "inertia checked at a saddle (%zu saddles)", saddles);
    singular_checks();
    large_prism(2000);
    return test_summary("sparse");
}
