/* SPDX-License-Identifier: MIT */
/* A tensegrity grid of the node format, generated in memory for the tests
   and the benchmark of the sparse path (tests/test_nodes_sparse.c,
   scripts/bench_nodes.c, docs/scaling.md): nx x ny copies of Example 1's
   prism (tests/nodes/example1_nodes.json: Yin's unloaded position, eqs.
   3.11-3.25, its bases supported in z, sliding on the floor) on a square
   lattice of spacing GRID_PITCH, each prism tied to the next along x and
   along y by three connectors (one between tops, two between bases) of stiffness GRID_K_LINK whose free length is their start
   length: the start is an equilibrium of the whole grid (each prism's own,
   the connectors at zero tension).  12 members per prism and 3
   connectors per pair of neighbours.  Loads: `load` down at every
   top node.  Class 1 (no shared node, no supported tip), so no equality
   constraints; the rigid motions x, y and the rotation about z are left to
   the gauge. */
#ifndef TSG_TEST_GRID_NODES_H
#define TSG_TEST_GRID_NODES_H

#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "tsg.h"

#define GRID_PITCH 90.0
#define GRID_K_LINK 0.5
#define GRID_LINKS 3 /* connectors per pair of neighbours */

/* Example 1's nodes at Yin's unloaded position: bases 0, 2, 4, tops 1, 3,
   5 (tests/nodes/example1_nodes.json). */
static const double grid_prism_nodes[6][3] = {
    { 33.05677759181935, 0, 0 },
    { -19.781921963836496, 11.421097970909171, 84.12865356349184 },
    { -16.528388795909667, 28.628009161767736, 0 },
    { 0, -22.84219594181834, 84.12865356349185 },
    { -16.528388795909688, -28.628009161767725, 0 },
    { 19.7819219638365, 11.421097970909177, 84.12865356349185 }
};

/* Members of a grid of nx x ny prisms. */
static inline size_t grid_members(size_t nx, size_t ny)
{
    return 12 * nx * ny + GRID_LINKS * ((nx - 1) * ny + nx * (ny - 1));
}

static inline double grid_dist(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* The grid as a model of nodes and members (not finalised); NULL if out of
   memory.  Node 6 (i + nx j) + c is corner c of prism (i, j). */
static inline tsg_model *grid_model(size_t nx, size_t ny, double load)
{
    /* the connectors, (corner of this prism, corner of the next): along x
       the tops 5 -> 1 and the bases 0 -> 2, 0 -> 4, along y the tops 1 -> 3
       and the bases 2 -> 4, 2 -> 0: three lines, not concurrent, fix the
       planar motion of one prism relative to the next */
    static const size_t link_x[GRID_LINKS][2] = { { 5, 1 }, { 0, 2 }, { 0, 4 } };
    static const size_t link_y[GRID_LINKS][2] = { { 1, 3 }, { 2, 4 }, { 2, 0 } };
    tsg_model *m = tsg_model_new();
    size_t i, j, c, e;
    double *x;
    if (!m)
        return NULL;
    x = (double *)malloc(6 * 3 * nx * ny * sizeof *x);
    if (!x) {
        tsg_model_free(m);
        return NULL;
    }
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++)
            for (c = 0; c < 6; c++) {
                double *p = x + 3 * (6 * (i + nx * j) + c);
                p[0] = grid_prism_nodes[c][0] + GRID_PITCH * (double)i;
                p[1] = grid_prism_nodes[c][1] + GRID_PITCH * (double)j;
                p[2] = grid_prism_nodes[c][2];
                if (tsg_model_add_node(m, p, NULL) != TSG_OK)
                    goto fail;
            }
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            const size_t o = 6 * (i + nx * j);
            const double down[3] = { 0, 0, -load };
            for (c = 0; c < 3; c++) {
                const size_t b = o + 2 * c, t = o + 2 * c + 1;
                const size_t b2 = o + 2 * ((c + 1) % 3), t2 = o + 2 * ((c + 1) % 3) + 1;
                if (tsg_model_add_strut_nodes(m, b, t, 100, NULL) != TSG_OK ||
                    tsg_model_support(m, b, TSG_SUPPORT_Z) != TSG_OK ||
                    tsg_model_add_tie_nodes(m, t, t2, 0.5, 35, TSG_TIE_SPRING, "T", NULL) !=
                        TSG_OK ||
                    tsg_model_add_tie_nodes(m, b, b2, 0.3, 52, TSG_TIE_SPRING, "B", NULL) !=
                        TSG_OK ||
                    tsg_model_add_tie_nodes(m, t, b2, 1, 80, TSG_TIE_SPRING, "L", NULL) != TSG_OK ||
                    (load != 0 && tsg_model_add_node_load(m, t, down) != TSG_OK))
                    goto fail;
            }
            for (e = 0; e < GRID_LINKS; e++) {
                if (i + 1 < nx) {
                    const size_t a = o + link_x[e][0], z = o + 6 + link_x[e][1];
                    if (tsg_model_add_tie_nodes(m, a, z, GRID_K_LINK,
                                                grid_dist(x + 3 * a, x + 3 * z), TSG_TIE_SPRING,
                                                "X", NULL) != TSG_OK)
                        goto fail;
                }
                if (j + 1 < ny) {
                    const size_t a = o + link_y[e][0], z = o + 6 * nx + link_y[e][1];
                    if (tsg_model_add_tie_nodes(m, a, z, GRID_K_LINK,
                                                grid_dist(x + 3 * a, x + 3 * z), TSG_TIE_SPRING,
                                                "Y", NULL) != TSG_OK)
                        goto fail;
                }
            }
        }
    free(x);
    return m;
fail:
    free(x);
    tsg_model_free(m);
    return NULL;
}

#endif /* TSG_TEST_GRID_NODES_H */
