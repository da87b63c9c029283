/* SPDX-License-Identifier: MIT */
/* The rigid-motion gauge (src/physics/verify.c): how well held coordinates fix the
   planar rigid motions (tsg_rigid_gauge_quality), and tsg_solve choosing
   them again where they stop doing so.  References: determinants of the
   rigid tangents written out by hand, invariance under rigid motions and
   units, and the independent residual on every free coordinate. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"
#include "tsg.h"

/* The largest residual (tsg_residual) over every free coordinate of q under
   the loads at factor 1, relative to its yardstick. */
static double relative_residual(const tsg_model *m, const double *q)
{
    size_t n = tsg_model_nstruts(m), i;
    double *lv = calloc(TSG_LV * n, sizeof *lv), *f = calloc(4 * n, sizeof *f), scale = 0;
    double mx = 0;
    tsg_model_load_vector(m, 1.0, q, lv);
    tsg_residual(m, lv, q, f, &scale);
    for (i = 0; i < 4 * n; i++)
        if (!(tsg_model_fixed(m, i / 4) & (1u << (i % 4))))
            mx = fmax(mx, fabs(f[i]));
    free(lv), free(f);
    return mx / scale;
}

static void quality(void)
{
    /* Example 1's prism at rest (Yin): the bases at radius R_B = 33.06 mm,
       120 degrees apart, E1 on the x axis */
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1, 80 };
    tsg_options o;
    tsg_model *m = NULL;
    double q[12], q2[12], T[36], yin[4];
    size_t g[3], held[3] = { 0, 1, 9 }; /* a1, b1, b3 */
    tsg_options_default(&o);
    if (tsg_model_from_prism(&pr, &m) != TSG_OK || tsg_yin(&pr, &o, q, yin) != TSG_OK) {
        test_int(0, 1, "Example 1's prism and its unloaded state");
        tsg_model_free(m);
        return;
    }
    test_int((long)tsg_rigid_gauge(m, q, 7u, T, g), 3,
             "three rigid motions, three held "
             "coordinates");
    test_rel(tsg_rigid_gauge_quality(m, q, 7u, g, 3, T), 1.0, 1e-15,
             "the chosen gauge is the best choice there (quality 1)");
    /* a1, b1, b3: the tangents' rows (1, 0, -b1), (0, 1, a1), (0, 1, a3) have
       determinant a3 - a1 = -1.5 R_B; the best choice's is as large (a1, b1,
       b2 give a2 - a1 too), so the quality is 1 by symmetry */
    test_rel(tsg_rigid_gauge_quality(m, q, 7u, held, 3, T), 1.0, 1e-12,
             "a1, b1, b3 at rest: |a3 - a1| over the best determinant");
    /* base 3 moved to the x of base 1: b3 no longer fixes the rotation about
       base 1 (determinant a3 - a1 = 0) while a3 would (|b3 - b1| = 28.6) */
    memcpy(q2, q, sizeof q);
    q2[8] = q2[0];
    test_le(tsg_rigid_gauge_quality(m, q2, 7u, held, 3, T), 1e-15,
            "a1, b1, b3 with a3 = a1: the held coordinates do not fix the rotation");
    /* a ratio of pivots, free of the origin and of the unit of length:
       unchanged by a translation of the state and by lengths in um; near
       degenerate at a3 - a1 = 1e-3 |b3 - b1| */
    memcpy(q2, q, sizeof q);
    q2[8] = q2[0] + 1e-3 * fabs(q2[9] - q2[1]);
    {
        double ref = tsg_rigid_gauge_quality(m, q2, 7u, held, 3, T), q3[12];
        size_t j;
        test_le(ref, 2e-3, "a3 - a1 = 1e-3 |b3 - b1|: near degenerate (quality %.3g)", ref);
        tsg_model_rigid_motion(m, q2, 0, 1e3, -2e3, q3);
        test_rel(tsg_rigid_gauge_quality(m, q3, 7u, held, 3, T), ref, 1e-9,
                 "... the same after a translation by (1e3, -2e3) mm");
        tsg_prism um = { 3, 1e5, 0.5e-3, 35e3, 0.3e-3, 52e3, 1e-3, 80e3 };
        tsg_model *mu = NULL;
        for (j = 0; j < 3; j++)
            q3[4 * j] = 1e3 * q2[4 * j], q3[4 * j + 1] = 1e3 * q2[4 * j + 1];
        if (tsg_model_from_prism(&um, &mu) == TSG_OK)
            test_rel(tsg_rigid_gauge_quality(mu, q3, 7u, held, 3, T), ref, 1e-12,
                     "... and with the prism in um instead of mm");
        tsg_model_free(mu);
    }
    test_int((long)tsg_rigid_gauge_quality(m, q, 7u, held, 2, T), 0,
             "two held coordinates cannot fix three motions (quality 0)");
    /* every base at one point: no choice fixes the rotation (a pivot within
       round-off of zero is zero) */
    memcpy(q2, q, sizeof q);
    q2[4] = q2[8] = q2[0], q2[5] = q2[9] = q2[1];
    test_int((long)tsg_rigid_gauge(m, q2, 7u, T, g), 0,
             "every base at one point: no gauge fixes the rotation");
    tsg_model_free(m);
}

/* Example 1 (10 N at each top) solved in one step from its unloaded state
   with the bases spread by `spread` about the origin, the start then
   rotated by theta about z: the result, or NULL. */
static tsg_result *spread_start(const char *label, double spread, double theta, tsg_problem **pout)
{
    tsg_problem *p = load("problems/example1.json");
    const tsg_model *m;
    double q[12], yin[4];
    tsg_result *r = NULL;
    size_t j;
    *pout = p;
    if (!p)
        return NULL;
    m = tsg_problem_model_const(p);
    tsg_yin(tsg_model_prism(m), tsg_problem_options_const(p), q, yin);
    for (j = 0; j < 3; j++)
        q[4 * j] *= spread, q[4 * j + 1] *= spread;
    tsg_model_rigid_motion(m, q, theta, 0, 0, q);
    tsg_problem_start_q(p, q);
    tsg_problem_set_steps(p, 1);
    test_int(tsg_solve(p, &r, NULL, 0), TSG_OK, "%s: tsg_solve converges", label);
    return r;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

static void solve_regauge(void)
{
    /* From the start with the bases spread 2.6 times, complete pivoting
       holds a1, b1, b3 with b3 - b1 = -74.4 mm; the equilibrium's bases are
       only 70.96 mm apart (R_B = 40.97 mm), so no state with those held
       values is an equilibrium: with that gauge kept, Newton stops with the
       residual of b3 unbalanced (did not converge).  Held anew where Newton
       went, it converges.  The same start turned by 90 degrees holds a1, b1,
       a3 with a3 - a1 = 74.4 mm: the same trap, by symmetry.  An invariance
       checks the answers: the start's orientation must not matter, so both
       reach one of the three asymmetric equilibria that the prism's
       three-fold symmetry maps onto each other. */
    tsg_problem *p1 = NULL, *p2 = NULL;
    tsg_result *r1 = spread_start("bases spread 2.6x", 2.6, 0, &p1);
    tsg_result *r2 = spread_start("bases spread 2.6x, turned 90 deg", 2.6, 0.5 * M_PI, &p2);
    if (r1 && r2) {
        const tsg_model *m = tsg_problem_model_const(p1);
        const tsg_step *a = tsg_result_step(r1, tsg_result_nsteps(r1) - 1);
        const tsg_step *b = tsg_result_step(r2, tsg_result_nsteps(r2) - 1);
        double d = 0;
        size_t i;
        test_le(relative_residual(m, a->q), 1e-12,
                "bases spread 2.6x: the independent "
                "residual on every free coordinate (gauge included), relative");
        /* the same tie lengths, up to their order */
        double la[9], lb[9];
        memcpy(la, a->tie_length, sizeof la);
        memcpy(lb, b->tie_length, sizeof lb);
        qsort(la, 9, sizeof *la, cmp_double);
        qsort(lb, 9, sizeof *lb, cmp_double);
        for (i = 0; i < 9; i++)
            d = fmax(d, fabs(la[i] - lb[i]));
        test_le(d, 1e-8,
                "bases spread 2.6x: the same tie lengths as from the turned start "
                "(largest difference of the sorted lengths, mm)");
        test_rel(a->pi, b->pi, 1e-12,
                 "bases spread 2.6x: the same Pi as from the turned "
                 "start");
    }
    tsg_result_free(r1);
    tsg_result_free(r2);
    tsg_problem_free(p1);
    tsg_problem_free(p2);
}

int main(void)
{
    quality();
    solve_regauge();
    return test_summary("gauge");
}
