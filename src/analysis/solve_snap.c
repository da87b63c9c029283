/* SPDX-License-Identifier: MIT */
/* The branch through an equilibrium followed in sub-steps along the load
   path (src/analysis/solve_impl.h, tsg_branch_follow): the check that a
   load step whose state is suspect (it moved much further than the secant
   expected, or its stability class changed) stayed on the branch of the
   state before, and where that branch ends when it does not reach the
   step's load factor: a fold, past which the structure snaps through
   (docs/solver.md "Snap-through").  The same for the thesis' models
   (src/analysis/solve_step.c) and for structures of nodes and members
   (src/analysis/solve_nodes.c), each with its own states, Newton and
   distance. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/solve_impl.h"

/* The secant start of a sub-step to load factor t from the branch state xa
   at la, through xb at lb (have_b), into xs; the expected change, the
   distance of xs from xa, is returned (0 without xb: the start is xa). */
static double sub_start(const tsg_branch *b, const double *xa, double la, const double *xb,
                        double lb, int have_b, double t, double *xs)
{
    size_t i;
    if (!have_b) {
        memcpy(xs, xa, b->nx * sizeof *xs);
        return 0;
    }
    for (i = 0; i < b->nx; i++)
        xs[i] = xa[i] + (t - la) / (la - lb) * (xa[i] - xb[i]);
    return b->distance(b->ctx, xs, xa);
}

tsg_status tsg_branch_follow(const tsg_branch *b, const double *xbefore, double lam_before,
                             const double *x0, double lam0, double lam1, double min_step,
                             double ratio, double radius, int same_loads, double *x,
                             tsg_branch_end *end)
{
    const size_t nx = b->nx;
    const double full = lam1 - lam0, hmin = min_step * full;
    double *buf = malloc((3 * nx + 1) * sizeof *buf);
    double *xb = buf, *xs = buf + nx, *xt = buf + 2 * nx;
    double la = lam0, lb = lam_before, h = 0.5 * full;
    int have_b = xbefore != NULL;
    memset(end, 0, sizeof *end);
    if (!buf)
        return TSG_ENOMEM;
    memcpy(x, x0, nx * sizeof *x);
    if (have_b)
        memcpy(xb, xbefore, nx * sizeof *xb);
    /* the branch's own start: x0 under the loads of the sub-steps, unless
       they are x0's own (loads that turn in steps take their directions
       from x0, where x0 had them from the state before it); if that moves
       it, the state before lies on another branch of loads, and gives no
       secant */
    if (!same_loads) {
        const int rc = b->solve(b->ctx, lam0, x);
        end->solves++;
        if (rc < 0 || rc == 0) {
            free(buf);
            end->unknown = rc == 0;
            return rc < 0 ? TSG_ENOMEM : TSG_OK;
        }
        if (b->distance(b->ctx, x, x0) > radius)
            have_b = 0;
    }
    while (la < lam1) {
        /* the next sub-step, to lam1 when less than half the smallest
           would be left */
        const double t = la + h > lam1 - 0.5 * hmin ? lam1 : la + h;
        const double expected = sub_start(b, x, la, xb, lb, have_b, t, xs);
        int rc, ok;
        memcpy(xt, xs, nx * sizeof *xt);
        rc = b->solve(b->ctx, t, xt);
        end->solves++;
        if (rc < 0) {
            free(buf);
            return TSG_ENOMEM;
        }
        /* on the branch: converged, and no further from its start than
           ratio times the secant's move (or radius, the floor) */
        ok = rc == 1 && (!have_b || b->distance(b->ctx, xt, xs) <= fmax(ratio * expected, radius));
        if (ok) {
            memcpy(xb, x, nx * sizeof *xb);
            memcpy(x, xt, nx * sizeof *x);
            lb = la, la = t, have_b = 1;
        } else if (t - la <= hmin * (1 + 1e-9)) {
            /* the smallest sub-step fails: the branch ends between */
            end->ended = 1;
            end->lo = la, end->hi = t;
            break;
        } else {
            h = 0.5 * (t - la);
        }
    }
    free(buf);
    return TSG_OK;
}

int tsg_branch_class_crossed(const tsg_step *prev, const tsg_step *cur)
{
    if (prev->stab_class == TSG_STAB_UNKNOWN || cur->stab_class == TSG_STAB_UNKNOWN)
        return 0;
    if (prev->stab_class == TSG_STAB_SINGULAR || cur->stab_class == TSG_STAB_SINGULAR)
        return prev->stab_class != cur->stab_class || prev->stab_index != cur->stab_index;
    return (prev->stab_index + cur->stab_index) % 2 == 1;
}
