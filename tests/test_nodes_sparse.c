/* SPDX-License-Identifier: MIT */
/* The sparse path of structures of nodes and members (docs/scaling.md),
   each against the dense one as the independent reference:
   - the sparse Hessian of a general model (src/physics/energy_bodies_sparse.c)
     against the dense Hessian of tsg_energy, entry by entry, on every
     problem of tests/nodes/ at a perturbed loaded state and on a generated
     grid of prisms (tests/grid_nodes.h); the pattern holds every nonzero;
   - Newton's sparse step (src/solvers/newton_kkt_sparse.c) against the dense
     KKT Newton (src/solvers/newton_kkt.c) on a small grid: the same
     iterates, iteration by iteration, to round-off;
   - tsg_solve on a grid through the sparse and the dense path: the same
     states, tensions and reactions to round-off;
   - the block least squares of the nodal balance (src/linalg/lsq.c)
     against the dense SVD of the whole matrix, on random block matrices
     with dependent columns and on the grid's equilibrium matrix, whose
     solution the verification reports as strut forces and reactions;
   - the stability class from the sparse inertia with the gauge held
     (src/physics/verify_nodes_sparse.c) against the dense eigenvalues of
     tsg_stability_nodes, state by state, on the grid (minima) and on
     Example 1's prism as nodes under 10 N per top, whose last state is a
     saddle of index 2;
   - the balance of the reactions with the loads, a sum over every node, is
     held to the nodal balance's tolerance times tsg_node_check's
     reaction_lever (recomputed here from the nodes): a strip of 31 x 2
     prisms solved at ftol 1e-9 converges in every state (it failed at step
     3 when the sum was held to one node's tolerance). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "grid_nodes.h"
#include "linalg/lsq.h"
#include "physics/energy_sparse.h"
#include "solvers/newton_kkt.h"
#include "test.h"
#include "tsg.h"
#include "tsg_verify.h"

static uint64_t rng_state = 0x9e3779b97f4a7c15ull; /* fixed seed */

static double urand(void) /* xorshift64*, uniform in [-1, 1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ull) >> 11) * (2.0 / 9007199254740992.0) - 1;
}

static tsg_problem *load(const char *path)
{
    FILE *f = fopen(path, "r");
    tsg_problem *p = NULL;
    char msg[512] = "";
    if (f) {
        tsg_read_problem(f, path, &p, msg, sizeof msg);
        fclose(f);
    }
    test_int(p != NULL, 1, "%s read (%s)", path, msg);
    return p;
}

/* The sparse Hessian against the dense one at the start state of m
   (finalised here) moved by a random perturbation of relative size amp,
   under the full loads: every entry of the full matrix, the pattern's
   outside included.  Both come from the same kernel in the same order, so
   they agree to round-off (observed: exactly). */
static void hessian_agrees(const char *what, tsg_model *m, double amp)
{
    char msg[256] = "";
    size_t nq, i, j, outside = 0;
    double *q, *lv, *H, *g, *gs, diff = 0, gdiff = 0, big = 0, pid = 0, pis = 0;
    tsg_sparse_hessian *h;
    if (tsg_model_finalise(m, msg, sizeof msg) != TSG_OK) {
        test_int(0, 1, "%s finalised (%s)", what, msg);
        return;
    }
    nq = tsg_model_nq(m);
    q = malloc(nq * sizeof *q), lv = malloc(TSG_LV * tsg_model_nbodies(m) * sizeof *lv);
    H = malloc(nq * nq * sizeof *H), g = malloc(nq * sizeof *g), gs = malloc(nq * sizeof *gs);
    tsg_model_start_state(m, q);
    for (i = 0; i < nq; i++)
        q[i] += amp * urand() * (fabs(q[i]) > 1 ? fabs(q[i]) : 1);
    tsg_model_load_vector(m, 1.0, q, lv);
    test_int(tsg_energy(m, lv, q, &pid, g, H), TSG_OK, "%s: dense Hessian", what);
    h = tsg_sparse_hessian_alloc(m);
    test_int(h != NULL, 1, "%s: sparse pattern built", what);
    if (h) {
        test_int(tsg_sparse_assemble(m, lv, q, h, &pis, gs), TSG_OK, "%s: sparse Hessian", what);
        for (i = 0; i < nq; i++) {
            gdiff = fmax(gdiff, fabs(gs[i] - g[i]));
            for (j = 0; j < nq; j++) {
                /* the dense lower triangle, mirrored (tsg_energy fills both) */
                const double hd = i >= j ? H[i * nq + j] : H[j * nq + i];
                big = fmax(big, fabs(hd));
                diff = fmax(diff, fabs(tsg_sparse_entry(&h->lower, i, j) - hd));
            }
        }
        /* nonzeros of the dense lower triangle outside the pattern: read
           back as 0 by tsg_sparse_entry, so they show in diff too */
        for (j = 0; j < nq; j++)
            for (i = j; i < nq; i++)
                if (H[i * nq + j] != 0 && tsg_sparse_entry(&h->lower, i, j) == 0)
                    outside++;
        test_int((long)outside, 0, "%s: dense nonzeros outside the sparse pattern", what);
        test_abs(diff, 0, 1e-14 * big, "%s: max |H_sparse - H_dense| (nq %zu, nnz %zu)", what, nq,
                 h->lower.nnz);
        test_abs(gdiff, 0, 1e-14 * big, "%s: gradients", what);
        test_abs(pis, pid, 1e-14 * fabs(pid), "%s: Pi", what);
    }
    tsg_sparse_hessian_free(h);
    free(q), free(lv), free(H), free(g), free(gs);
}

static void test_hessian(void)
{
    static const char *files[] = { "tests/nodes/example1_nodes.json", "tests/nodes/free_prism.json",
                                   "tests/nodes/class2.json", "tests/nodes/cable_net.json" };
    size_t i;
    for (i = 0; i < sizeof files / sizeof *files; i++) {
        tsg_problem *p = load(files[i]);
        if (p)
            hessian_agrees(files[i], tsg_problem_model(p), 0.05);
        tsg_problem_free(p);
    }
    {
        tsg_model *m = grid_model(4, 3, 10);
        test_int((long)tsg_model_nstruts(m) + (long)tsg_model_nties(m), (long)grid_members(4, 3),
                 "grid 4 x 3: members");
        hessian_agrees("grid 4 x 3", m, 0.02);
        tsg_model_free(m);
    }
}

/* Newton from the start of a 3 x 2 grid at half its load, limited to k =
   1, 2, ... iterations, with the dense and the sparse step: the iterates
   agree to round-off (the two factorisations solve the same linear system;
   neither regularises here). */
static void test_newton_iterates(void)
{
    tsg_model *m = grid_model(3, 2, 5);
    tsg_options o, os;
    tsg_rigid_info ri;
    char msg[256] = "";
    size_t nq, i, gauge[6], ng;
    double *q0, *qd, *qs, *lv, *wt, quality = 0;
    unsigned char *held, *active;
    tsg_newton_kkt_ws *wd, *ws;
    int k, conv_d = -1, conv_s = -1;
    tsg_options_default(&o);
    os = o;
    tsg_model_finalise(m, msg, sizeof msg);
    nq = tsg_model_nq(m);
    q0 = malloc(nq * sizeof *q0), qd = malloc(nq * sizeof *qd), qs = malloc(nq * sizeof *qs);
    lv = malloc(TSG_LV * tsg_model_nbodies(m) * sizeof *lv);
    held = malloc(nq), active = malloc(nq), wt = malloc(nq * sizeof *wt);
    tsg_model_coord_scales(m, tsg_model_longest(m), wt, NULL); /* lmax, or 1 on an angle */
    tsg_model_start_state(m, q0);
    tsg_model_load_vector(m, 0.5, q0, lv);
    tsg_model_held(m, held);
    tsg_rigid_analyse(m, lv, q0, o.sym_tol, &ri);
    ng = tsg_rigid_gauge_nodes(m, q0, &ri, o.sym_tol, gauge, &quality, NULL, 0);
    test_int((long)ng, 3, "grid 3 x 2: gauge modes (x, y, rotation about z)");
    for (i = 0; i < nq; i++)
        active[i] = !held[i];
    for (i = 0; i < ng; i++)
        active[gauge[i]] = 0;
    wd = tsg_newton_kkt_alloc(m);
    ws = tsg_newton_kkt_alloc_for(m, &os);
    test_int(tsg_newton_kkt_sparse(m, &os), 1, "grid 3 x 2: the sparse step chosen");
    o.sparse_min_struts = (int)tsg_model_nbodies(m) + 1;
    test_int(tsg_newton_kkt_sparse(m, &o), 0,
             "grid 3 x 2 (%zu bodies, sparse_min_struts %d): the dense step chosen",
             tsg_model_nbodies(m), o.sparse_min_struts);
    os.sparse_min_struts = (int)tsg_model_nbodies(m);
    for (k = 1; k <= 8 && wd && ws; k++) {
        tsg_backend_info id, is;
        double diff = 0, step = 0, mu = 0;
        tsg_status sd, ss;
        memset(&id, 0, sizeof id), memset(&is, 0, sizeof is);
        memcpy(qd, q0, nq * sizeof *qd), memcpy(qs, q0, nq * sizeof *qs);
        o.max_iter = os.max_iter = k;
        sd = tsg_newton_kkt(m, lv, active, &o, wd, qd, &mu, &id);
        ss = tsg_newton_kkt(m, lv, active, &os, ws, qs, &mu, &is);
        for (i = 0; i < nq; i++) {
            diff = fmax(diff, fabs(qs[i] - qd[i]) / wt[i]);
            step = fmax(step, fabs(qd[i] - q0[i]) / wt[i]);
        }
        test_int(ss, sd, "at most %d iterations: status of the sparse step as the dense (%s)", k,
                 is.reason);
        test_int(is.iterations, id.iterations, "at most %d iterations: iterations taken", k);
        /* round-off of the two factorisations' solves, amplified over the
           iterations (observed up to 5e-12) */
        test_abs(diff, 0, 1e-11 * (step > 1 ? step : 1),
                 "at most %d iterations: max |q_sparse - q_dense| (scaled; moved %.3g)", k, step);
        if (sd == TSG_OK && conv_d < 0)
            conv_d = id.iterations;
        if (ss == TSG_OK && conv_s < 0)
            conv_s = is.iterations;
    }
    test_int(conv_s, conv_d, "grid 3 x 2: converged at the same iteration");
    test_int(conv_d > 1, 1, "grid 3 x 2: Newton took more than one iteration (%d)", conv_d);
    tsg_newton_kkt_free(wd), tsg_newton_kkt_free(ws);
    free(q0), free(qd), free(qs), free(lv), free(held), free(active), free(wt);
    tsg_model_free(m);
}

/* The nodal balance of a grid state by the dense SVD of its whole
   equilibrium matrix (3 nnodes rows; a column per strut, u / l at its first
   node and -u / l at its second, and per supported z of a base node), b the
   tie forces and loads at the nodes: its least-norm solution against the
   strut forces and reactions the verification reported (computed block by
   block). */
static void nodal_balance_dense(const tsg_model *m, const tsg_step *s)
{
    const size_t nn = tsg_model_nnodes(m), ns = tsg_model_nstruts(m), nc = nn / 2;
    const size_t rows = 3 * nn, cols = ns + nc;
    double *A = calloc(rows * cols, sizeof *A), *b = calloc(rows, sizeof *b);
    double *x = malloc(cols * sizeof *x), dn = 0, dr = 0, big = 0;
    size_t i, j, k, nodes[2];
    for (j = 0; j < ns; j++) {
        double u[3], l;
        tsg_model_strut_nodes(m, j, nodes);
        for (k = 0; k < 3; k++)
            u[k] = s->nodes[3 * nodes[0] + k] - s->nodes[3 * nodes[1] + k];
        l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (k = 0; k < 3; k++) {
            A[(3 * nodes[0] + k) * cols + j] = u[k] / l;
            A[(3 * nodes[1] + k) * cols + j] = -u[k] / l;
        }
    }
    for (i = 0; i < nc; i++) /* the bases: even nodes of each prism */
        A[(3 * (2 * i) + 2) * cols + ns + i] = 1;
    for (i = 0; i < tsg_model_nties(m); i++) {
        double u[3], w;
        tsg_model_tie_nodes(m, i, nodes);
        for (k = 0; k < 3; k++)
            u[k] = s->nodes[3 * nodes[1] + k] - s->nodes[3 * nodes[0] + k];
        w = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (k = 0; k < 3; k++) {
            b[3 * nodes[0] + k] -= s->tie_tension[i] * u[k] / w;
            b[3 * nodes[1] + k] += s->tie_tension[i] * u[k] / w;
        }
    }
    for (i = 1; i < nn; i += 2) /* the loads at the tops */
        b[3 * i + 2] -= -5 * s->load_factor;
    test_int(tsg_lsq_dense(A, rows, cols, b, (double)rows * 2.220446049250313e-16, x), 0,
             "grid: dense least squares of the nodal balance");
    for (j = 0; j < ns; j++) {
        dn = fmax(dn, fabs(x[j] - s->strut_force[j]));
        big = fmax(big, fabs(x[j]));
    }
    for (i = 0; i < nc; i++)
        dr = fmax(dr, fabs(x[ns + i] - s->node_reaction[3 * (2 * i) + 2]));
    test_abs(dn, 0, 1e-12 * big, "grid: strut forces, blocks against the dense SVD (largest %.4g)",
             big);
    test_abs(dr, 0, 1e-12 * big, "grid: reactions, blocks against the dense SVD");
    free(A), free(b), free(x);
}

/* tsg_solve of an nx x ny grid under 10 load steps, the sparse path
   (sparse_min_struts 1, eig_max_struts 1) against the dense one: every
   state's nodes, tensions, strut forces and reactions agree to round-off,
   every state converged, and the classes agree: on a 1 x 1 grid (Example 1
   as nodes) at 10 N per top the dense eigenvalues make the last state a
   saddle (index 2), the others minima. */
static void test_solve_paths(size_t nx, size_t ny, double load)
{
    tsg_result *r[2] = { NULL, NULL };
    int path;
    for (path = 0; path < 2; path++) {
        tsg_problem *p = tsg_problem_alloc(grid_model(nx, ny, load));
        char msg[512] = "";
        /* the sparse path: Newton and the class (eig_max_struts 1) */
        tsg_problem_options(p)->sparse_min_struts = path ? 1 : 1000000;
        if (path)
            tsg_problem_options(p)->eig_max_struts = 1;
        tsg_problem_set_steps(p, 10);
        test_int(tsg_solve(p, &r[path], msg, sizeof msg), TSG_OK,
                 "grid %zu x %zu, %g per top, %s path: solved (%s)", nx, ny, load,
                 path ? "sparse" : "dense", msg);
        tsg_problem_free(p);
    }
    if (r[0] && r[1]) {
        const tsg_model *m = tsg_result_model(r[0]);
        const size_t nn = tsg_model_nnodes(m), nt = tsg_model_nties(m), ns = tsg_model_nstruts(m);
        size_t i, k, bad = 0, cls = 0, saddles = 0;
        double dx = 0, dt = 0, dn = 0, dr = 0, moved = 0;
        test_int((long)tsg_result_nsteps(r[1]), (long)tsg_result_nsteps(r[0]), "states");
        for (i = 0; i < tsg_result_nsteps(r[0]) && i < tsg_result_nsteps(r[1]); i++) {
            const tsg_step *a = tsg_result_step(r[0], i), *b = tsg_result_step(r[1], i);
            bad += !a->converged || !b->converged;
            cls += a->stab_class != b->stab_class || a->stab_index != b->stab_index ||
                   !(b->computed & TSG_OUTPUT_STABILITY) || b->neig != 0;
            saddles += a->stab_class == TSG_STAB_SADDLE;
            for (k = 0; k < 3 * nn; k++) {
                dx = fmax(dx, fabs(a->nodes[k] - b->nodes[k]));
                moved = fmax(moved, fabs(a->nodes[k] - tsg_result_step(r[0], 0)->nodes[k]));
                dr = fmax(dr, fabs(a->node_reaction[k] - b->node_reaction[k]));
            }
            for (k = 0; k < nt; k++)
                dt = fmax(dt, fabs(a->tie_tension[k] - b->tie_tension[k]));
            for (k = 0; k < ns; k++)
                dn = fmax(dn, fabs(a->strut_force[k] - b->strut_force[k]));
        }
        test_int((long)bad, 0, "states not converged on either path");
        test_int((long)cls, 0,
                 "states whose sparse class (inertia) differs from the dense one (eigenvalues)");
        test_int((long)saddles, nx == 1 ? 1 : 0, "saddles among the dense classes");
        test_le(moved, 1e9, "the nodes moved (largest %.3g) under the load", moved);
        /* both converged to ftol 1e-12 of the residual's yardstick along
           the same iterates: they differ by round-off (observed 7e-13) */
        test_abs(dx, 0, 1e-10, "largest node difference (strut length 100)");
        test_abs(dt, 0, 1e-10, "largest tension difference (tensions ~10)");
        test_abs(dn, 0, 1e-10, "largest strut force difference");
        test_abs(dr, 0, 1e-10, "largest reaction difference");
        if (nx > 1)
            nodal_balance_dense(tsg_result_model(r[1]),
                                tsg_result_step(r[1], tsg_result_nsteps(r[1]) - 1));
    }
    tsg_result_free(r[0]), tsg_result_free(r[1]);
}

/* tsg_lsq_blocks against tsg_lsq_dense on the assembled matrix: 8 blocks
   of 5 rows, 30 columns of 1 to 4 entries each in one block (rows may
   repeat), some columns duplicated (the least-norm solution splits their
   share), one empty; the least-norm solutions agree to round-off. */
static void test_lsq_random(void)
{
    enum { R = 40, C = 30, NB = 8 };
    size_t colptr[C + 1], rowind[4 * C], i, j, k, e = 0, trial;
    double val[4 * C], A[R * C], b[R], xs[C], xd[C];
    for (trial = 0; trial < 5; trial++) {
        double diff = 0, size = 0;
        e = 0;
        memset(A, 0, sizeof A);
        for (j = 0; j < C; j++) {
            const size_t blk = (size_t)((urand() + 1) * 0.5 * NB) % NB;
            const size_t ne = j == 7 ? 0 : 1 + (size_t)((urand() + 1) * 2) % 4;
            colptr[j] = e;
            if (j % 6 == 5) { /* a copy of the column before */
                for (k = colptr[j - 1]; k < colptr[j]; k++)
                    rowind[e] = rowind[k], val[e++] = val[k];
                continue;
            }
            for (k = 0; k < ne; k++) {
                rowind[e] = 5 * blk + (size_t)((urand() + 1) * 2.5) % 5;
                val[e++] = urand();
            }
        }
        colptr[C] = e;
        for (j = 0; j < C; j++)
            for (k = colptr[j]; k < colptr[j + 1]; k++)
                A[rowind[k] * C + j] += val[k];
        for (i = 0; i < R; i++)
            b[i] = urand();
        test_int(tsg_lsq_blocks(R, C, colptr, rowind, val, b, 1e-13, xs), 0,
                 "random %zu: blocks solved", trial);
        test_int(tsg_lsq_dense(A, R, C, b, 1e-13, xd), 0, "random %zu: dense solved", trial);
        for (j = 0; j < C; j++) {
            diff = fmax(diff, fabs(xs[j] - xd[j]));
            size = fmax(size, fabs(xd[j]));
        }
        test_abs(diff, 0, 1e-10 * fmax(size, 1),
                 "random %zu: least-norm solutions, blocks against dense (largest |x| %.3g)", trial,
                 size);
    }
}

/* The strip of 31 x 2 prisms at ftol 1e-9: every state converged, and the
   last state's reaction lever is sqrt(3) max(nnodes, sum |x_i - c| / 100)
   over its nodes (c their centroid, 100 the strut length). */
static void test_reaction_lever(void)
{
    tsg_problem *p = tsg_problem_alloc(grid_model(31, 2, 5));
    tsg_result *r = NULL;
    char msg[512] = "";
    size_t i, k, bad = 0;
    tsg_problem_options(p)->ftol = 1e-9;
    tsg_problem_set_steps(p, 10);
    test_int(tsg_solve(p, &r, msg, sizeof msg), TSG_OK, "strip 31 x 2 at ftol 1e-9: solved (%s)",
             msg);
    for (i = 0; r && i < tsg_result_nsteps(r); i++)
        bad += !tsg_result_step(r, i)->converged;
    test_int((long)bad, 0, "strip 31 x 2 at ftol 1e-9: states not converged");
    if (r) {
        const tsg_model *m = tsg_result_model(r);
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        const size_t nn = tsg_model_nnodes(m);
        double c[3] = { 0, 0, 0 }, arm = 0, lv[TSG_LV * 1000], f[4 * 1000], mu[1];
        tsg_node_check chk;
        for (i = 0; i < nn; i++)
            for (k = 0; k < 3; k++)
                c[k] += s->nodes[3 * i + k] / (double)nn;
        for (i = 0; i < nn; i++) {
            double d2 = 0;
            for (k = 0; k < 3; k++)
                d2 += (s->nodes[3 * i + k] - c[k]) * (s->nodes[3 * i + k] - c[k]);
            arm += sqrt(d2);
        }
        tsg_model_load_vector(m, 1.0, s->q, lv);
        test_int(tsg_verify_nodes(m, lv, s->q, f, mu, NULL, NULL, NULL, &chk), TSG_OK,
                 "strip: verified");
        test_rel(chk.reaction_lever, sqrt(3.0) * fmax((double)nn, arm / 100), 1e-12,
                 "strip: reaction lever (nnodes %zu, sum of arms over the strut %.4g)", nn,
                 arm / 100);
        test_le(chk.reaction_balance, 1e-9 * s->residual_scale / 100 * chk.reaction_lever,
                "strip: reaction balance within its tolerance");
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

int main(void)
{
    test_reaction_lever();
    test_lsq_random();
    test_hessian();
    test_newton_iterates();
    test_solve_paths(3, 3, 5);
    test_solve_paths(1, 1, 10); /* Example 1: a saddle at the last step */
    return test_summary("test_nodes_sparse");
}
