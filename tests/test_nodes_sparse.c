/* SPDX-License-Identifier: MIT */
/* The sparse path of structures of nodes and members (docs/scaling.md),
   each against the dense one as the independent reference:
   - the sparse Hessian of a general model (src/physics/energy_bodies_sparse.c)
     against the dense Hessian of tsg_energy, entry by entry, on every
     problem of tests/nodes/ at a perturbed loaded state and on a generated
     grid of prisms (tests/grid_nodes.h); the pattern holds every nonzero. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grid_nodes.h"
#include "physics/energy_sparse.h"
#include "test.h"
#include "tsg.h"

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

int main(void)
{
    test_hessian();
    return test_summary("test_nodes_sparse");
}
