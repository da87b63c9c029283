/* SPDX-License-Identifier: MIT */
/* Scaling in size of tsg_solve on a structure of nodes and members
   (docs/scaling.md "Structures of nodes and members"): the grid of
   Example 1's prisms of tests/grid_nodes.h, generated in memory, 5 N down
   at every top in 10 load steps from its start (an equilibrium), solved
   by tsg_solve whole -- Newton with the sparse step, the verification of
   every state (the nodal balance block by block), the class of every state
   from the sparse inertia -- with the default output list.
   solver.eig_max_struts is 1, so that the class comes from the sparse
   inertia at every size: with its default, 200, the grids up to 200
   struts take the dense eigenvalues of tsg_stability_nodes, O(nq^3) per
   state (about 210 million instructions, the eigenvalues, at the
   1,000-member grid's 768 coordinates).

     bench_nodes [--strip] [--ftol X] MEMBERS [REPEATS]

   The grid has nx x ny prisms, square (nx = ny) or with --strip a strip of
   2 rows (ny = 2), nx the least with at least MEMBERS members (12 per
   prism, 3 connectors per pair of neighbours).  Prints one line: the
   members, bodies and coordinates, the medians over REPEATS runs (default
   1) of the wall clock and CPU time of tsg_solve, the Newton iterations of
   the 10 steps, the CPU time per member per iteration, the split of the
   CPU time between solving and verifying (tsg_result_timing), whether every
   state converged, and the peak resident memory of the process (peak_mb()
   of scripts/bench_util.h; run one process per size).

   The tolerance is ftol = 1e-9 (--ftol), as in scripts/bench_scale.c: the
   round-off of a sum over a structure grows with its size, and the
   verification's balance of the reactions with the loads sums every node
   (docs/scaling.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../tests/grid_nodes.h"
#include "bench_util.h"
#include "tsg.h"

#define STEPS 10
#define LOAD 5.0 /* N down at every top */

int main(int argc, char **argv)
{
    double ftol = 1e-9, *wall, *cpus, *tsolve, *tverify;
    size_t members, nx, ny, s;
    int strip = 0, reps = 1, a = 1, r, iters = 0, converged = 1;
    tsg_model *probe;
    for (; a < argc && argv[a][0] == '-'; a++) {
        if (!strcmp(argv[a], "--strip"))
            strip = 1;
        else if (!strcmp(argv[a], "--ftol") && a + 1 < argc)
            ftol = atof(argv[++a]);
        else
            break;
    }
    if (a >= argc) {
        fprintf(stderr, "usage: bench_nodes [--strip] [--ftol X] MEMBERS [REPEATS]\n");
        return 2;
    }
    members = (size_t)atol(argv[a]);
    if (a + 1 < argc)
        reps = atoi(argv[a + 1]);
    if (reps < 1)
        reps = 1;
    for (nx = 1;; nx++) {
        ny = strip ? 2 : nx;
        if (grid_members(nx, ny) >= members)
            break;
    }
    wall = malloc((size_t)reps * sizeof *wall), cpus = malloc((size_t)reps * sizeof *cpus);
    tsolve = malloc((size_t)reps * sizeof *tsolve),
    tverify = malloc((size_t)reps * sizeof *tverify);
    probe = grid_model(nx, ny, LOAD);
    if (!wall || !cpus || !tsolve || !tverify || !probe ||
        tsg_model_finalise(probe, NULL, 0) != TSG_OK) {
        fprintf(stderr, "bench_nodes: out of memory\n");
        return 1;
    }
    for (r = 0; r < reps; r++) {
        tsg_problem *p = tsg_problem_alloc(grid_model(nx, ny, LOAD));
        tsg_result *res = NULL;
        char msg[512] = "";
        double t0, c0;
        tsg_status st;
        if (!p || !tsg_problem_model(p)) {
            fprintf(stderr, "bench_nodes: out of memory\n");
            return 1;
        }
        tsg_problem_set_steps(p, STEPS);
        tsg_problem_options(p)->ftol = ftol;
        tsg_problem_options(p)->eig_max_struts = 1; /* the sparse class at every size */
        t0 = now(), c0 = cpu();
        st = tsg_solve(p, &res, msg, sizeof msg);
        wall[r] = now() - t0, cpus[r] = cpu() - c0;
        if (st != TSG_OK)
            fprintf(stderr, "bench_nodes: %s\n", msg[0] ? msg : tsg_result_message(res));
        converged &= st == TSG_OK;
        iters = 0;
        for (s = 0; res && s < tsg_result_nsteps(res); s++)
            iters += tsg_result_step(res, s)->iterations;
        if (res)
            tsg_result_timing(res, &tsolve[r], &tverify[r]);
        tsg_result_free(res);
        tsg_problem_free(p);
    }
    {
        const double w = median(wall, reps), c = median(cpus, reps);
        const double ts = median(tsolve, reps), tv = median(tverify, reps);
        const size_t m = grid_members(nx, ny);
        printf("%8zu %3zux%-3zu %7zu %7zu %4d %5d %10.1f %10.1f %8.2f %9.1f %9.1f %4s %8.1f\n", m,
               nx, ny, tsg_model_nbodies(probe), tsg_model_nq(probe), reps, iters, 1e3 * w, 1e3 * c,
               1e6 * c / (double)m / (iters > 0 ? iters : 1), 1e3 * ts, 1e3 * tv,
               converged ? "yes" : "NO", peak_mb());
    }
    tsg_model_free(probe);
    free(wall), free(cpus), free(tsolve), free(tverify);
    return converged ? 0 : 1;
}
