/* SPDX-License-Identifier: MIT */
/* Inverse statics (include/tsg_inverse.h): the loads that make a
   configuration an equilibrium, the free lengths that do, the sensitivity
   of an equilibrium to the free lengths and the actuation by Newton on the
   free lengths.  References: the loads of the thesis' Examples 1-3 solved
   forward with the library (the round trip), Table 4.9 (Example 2's
   moments) from the library's final state and from the thesis' own Table
   4.12, closed forms (a force along a strut does nothing at a fixed base:
   the smallest-norm answer is the applied force less its axial part), the
   residual and the least-squares optimality checked with the energy's
   gradient (src/physics/energy.c, code independent of the residual the
   module uses), a change of units, and finite differences of the solve
   for the sensitivities. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "test.h"
#include "test_problem.h"
#include "tsg.h"
#include "tsg_inverse.h"

#define MAXQ 64 /* coordinates (4n) of the problems here */

static tsg_result *solve(tsg_problem *p, const char *label)
{
    tsg_result *r = NULL;
    char msg[256] = "";
    tsg_status st = tsg_solve(p, &r, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: the forward solve converges (%s)", label,
             r ? tsg_result_message(r) : msg);
    if (st != TSG_OK) {
        tsg_result_free(r);
        return NULL;
    }
    return r;
}

static const tsg_step *last(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

static tsg_load_slot slot(tsg_slot_kind kind, size_t strut, double at, double dx, double dy,
                          double dz)
{
    tsg_load_slot s;
    s.kind = kind;
    s.strut = strut;
    s.at = at;
    s.dir[0] = dx;
    s.dir[1] = dy;
    s.dir[2] = dz;
    return s;
}

/* -dPi/dq from tsg_energy (the energy's gradient, not the residual the
   module differences) at lv: the residual of eqs. 3.43-3.46 by other code. */
static double energy_residual_max(const tsg_model *m, const double *lv, const double *q, double *f)
{
    size_t i, nq = 4 * tsg_model_nstruts(m);
    double mx = 0;
    tsg_energy(m, lv, q, NULL, f, NULL);
    for (i = 0; i < nq; i++) {
        f[i] = -f[i];
        if (!(tsg_model_fixed(m, i / 4) & (1u << (i % 4))))
            mx = fmax(mx, fabs(f[i]));
    }
    return mx;
}

/* ---------------- the round trip: loads back from the final state ---------------- */

/* Example 1 (Table 4.1, 10 N down at each top): the vertical force at each
   top, and then a full force there (three unknowns each). */
static void round_trip_example1(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r = p ? solve(p, "Example 1") : NULL;
    tsg_load_slot sl[3];
    tsg_inverse_info info;
    char d[256];
    double x[9], lv[24], f[MAXQ];
    size_t j, c;
    tsg_status st;
    const tsg_step *s;
    const tsg_model *m;
    if (!r)
        goto out;
    s = last(r);
    m = tsg_result_model(r);
    for (j = 0; j < 3; j++)
        sl[j] = slot(TSG_SLOT_FORCE_DIR, j, 100, 0, 0, 1);
    st = tsg_inverse_loads(m, s->q, 3, sl, NULL, NULL, x, lv, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 1 inverse (vertical force at each top): status (%s)", d);
    for (j = 0; j < 3; j++)
        test_rel(x[j], -10, 1e-9, "Example 1 inverse: F_z at top %zu (N, the applied load)", j + 1);
    test_int((long)info.rank, 3, "Example 1 inverse: rank 3 (each top's force acts)");
    test_int(info.exact, 1, "Example 1 inverse: exact");
    /* the tolerance: the forward solve's ftol (1e-12) of its residual scale */
    test_le(info.residual_rel, 1e-11, "Example 1 inverse: relative residual after");
    test_le(energy_residual_max(m, lv, s->q, f), 1e-11 * s->residual_scale,
            "Example 1 inverse: -dPi/dq at the loads found (tsg_energy) vanishes");
    /* three unknowns per top: the horizontal components come back zero */
    for (j = 0; j < 3; j++)
        sl[j] = slot(TSG_SLOT_FORCE, j, 100, 0, 0, 0);
    st = tsg_inverse_loads(m, s->q, 3, sl, NULL, NULL, x, NULL, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 1 inverse (full force at each top): status (%s)", d);
    test_int((long)info.rank, 9, "Example 1 inverse, full forces: rank 9 of 12 equations");
    for (j = 0; j < 3; j++)
        for (c = 0; c < 3; c++)
            test_abs(x[3 * j + c], c == 2 ? -10 : 0, 1e-9 * 10,
                     "Example 1 inverse, full forces: F[%zu] at top %zu (N)", c, j + 1);
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* Example 2: the joint moments of Table 4.9 from the final state, as
   Table 4.11's last step applies them. */
static const double TABLE_4_9[4][2] = { { 450, 450 }, { -900, 450 }, { 450, 450 }, { -900, 450 } };

static void moment_slots(tsg_load_slot *sl)
{
    size_t j;
    for (j = 0; j < 4; j++) {
        sl[2 * j] = slot(TSG_SLOT_MOMENT_EPS, j, 0, 0, 0, 0);
        sl[2 * j + 1] = slot(TSG_SLOT_MOMENT_BETA, j, 0, 0, 0, 0);
    }
}

static void round_trip_example2(void)
{
    /* Table 4.12: the final angles (eps, beta) as the thesis prints them */
    static const double T412[4][2] = {
        { -0.4689, -0.2916 }, { 0.6311, 0.1598 }, { 0.8140, 1.2136 }, { -1.1716, 0.5948 }
    };
    tsg_problem *p = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2") : NULL;
    tsg_load_slot sl[8];
    tsg_inverse_info info;
    char d[256];
    double x[8], q[16], H[256];
    size_t j, c, i;
    tsg_status st;
    const tsg_step *s;
    const tsg_model *m;
    if (!r)
        goto out;
    s = last(r);
    m = tsg_result_model(r);
    moment_slots(sl);
    st = tsg_inverse_loads(m, s->q, 8, sl, NULL, NULL, x, NULL, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 2 inverse (M_eps, M_beta of each strut): status (%s)", d);
    test_int((long)info.rank, 8, "Example 2 inverse: rank 8, a unique answer");
    test_int(info.exact, 1, "Example 2 inverse: exact");
    for (j = 0; j < 4; j++)
        for (c = 0; c < 2; c++)
            test_rel(x[2 * j + c], TABLE_4_9[j][c], 1e-9,
                     "Example 2 inverse: strut %zu %s = Table 4.9 (N mm)", j + 1,
                     c ? "M_beta" : "M_eps");
    /* From the thesis' own final angles, printed to 1e-4 rad: each moment
       then balances the ties to first order within sum_j |H_ij| 1e-4 (the
       angles truncated, docs/model.md erratum 7; H from tsg_energy at the
       printed state, under no load: the moments' work is linear). */
    memcpy(q, s->q, sizeof q);
    for (j = 0; j < 4; j++)
        for (c = 0; c < 2; c++)
            q[4 * j + 2 + c] = T412[j][c];
    st = tsg_inverse_loads(m, q, 8, sl, NULL, NULL, x, NULL, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 2 inverse from Table 4.12's angles: status (%s)", d);
    {
        double zero[32] = { 0 };
        tsg_energy(m, zero, q, NULL, NULL, H);
    }
    for (j = 0; j < 4; j++)
        for (c = 0; c < 2; c++) {
            size_t row = 4 * j + 2 + c;
            double tol = 0;
            for (i = 0; i < 16; i++)
                if (i % 4 >= 2)
                    tol += fabs(H[row * 16 + i]) * 1e-4;
            test_abs(x[2 * j + c], TABLE_4_9[j][c], tol,
                     "Example 2 from Table 4.12: strut %zu %s = Table 4.9 (N mm, to the "
                     "printed angles' digit)",
                     j + 1, c ? "M_beta" : "M_eps");
        }
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* Example 3: the forces of the last step (their directions set from the
   step before, Table 4.20's rule) from its final state. */
static void round_trip_example3(void)
{
    tsg_problem *p = load("problems/example3.json");
    tsg_result *r = p ? solve(p, "Example 3") : NULL;
    tsg_load_slot sl[12];
    tsg_inverse_info info;
    char d[256];
    double x[18], null[18 * 18], lv[48], f[MAXQ];
    size_t j, c, k, worst_k = 0;
    tsg_status st;
    const tsg_step *s;
    const tsg_model *m;
    double worst = 0;
    if (!r)
        goto out;
    s = last(r);
    m = tsg_result_model(r);
    for (j = 0; j < 6; j++) {
        sl[2 * j] = slot(TSG_SLOT_FORCE_DIR, j, 80, 1, 0, 0);
        sl[2 * j + 1] = slot(TSG_SLOT_FORCE_DIR, j, 80, 0, 1, 0);
    }
    st = tsg_inverse_loads(m, s->q, 12, sl, NULL, NULL, x, NULL, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 3 inverse (F_x, F_y at each top): status (%s)", d);
    test_int((long)info.rank, 12, "Example 3 inverse: rank 12, a unique answer");
    for (j = 0; j < 6; j++)
        for (c = 0; c < 2; c++)
            test_abs(x[2 * j + c], s->lv[TSG_LV * j + TSG_LV_F + c], 1e-9 * 16,
                     "Example 3 inverse: F_%c at top %zu = the applied load (N)", "xy"[c], j + 1);
    /* a full force at each top: 18 unknowns, 12 equations; a force along
       a strut is carried by its fixed base, so the null space is the six
       struts' axes and the smallest answer is the applied force less its
       component along the strut (all unknowns forces: the norm is the
       Euclidean one) */
    for (j = 0; j < 6; j++)
        sl[j] = slot(TSG_SLOT_FORCE, j, 80, 0, 0, 0);
    st = tsg_inverse_loads(m, s->q, 6, sl, NULL, NULL, x, lv, null, &info, d, sizeof d);
    test_int(st, TSG_OK, "Example 3 inverse (full force at each top): status (%s)", d);
    test_int((long)info.nnull, 6, "Example 3 inverse, full forces: 6 combinations do nothing");
    test_int(info.exact, 1, "Example 3 inverse, full forces: exact");
    for (j = 0; j < 6; j++) {
        double sdir[3], dot = 0;
        const double *F = s->lv + TSG_LV * j + TSG_LV_F;
        tsg_strut_direction(s->q[4 * j + 2], s->q[4 * j + 3], sdir);
        for (c = 0; c < 3; c++)
            dot += F[c] * sdir[c];
        for (c = 0; c < 3; c++)
            test_abs(x[3 * j + c], F[c] - dot * sdir[c], 1e-9 * 16,
                     "Example 3 smallest answer: top %zu F[%zu] = applied less its axial part (N)",
                     j + 1, c);
    }
    /* each null vector is a combination of forces along the struts: its
       part on each top is parallel to that strut (|v x s| = 0) */
    for (k = 0; k < info.nnull; k++)
        for (j = 0; j < 6; j++) {
            double sdir[3], *v = null + 18 * k + 3 * j, cr[3];
            tsg_strut_direction(s->q[4 * j + 2], s->q[4 * j + 3], sdir);
            cr[0] = v[1] * sdir[2] - v[2] * sdir[1];
            cr[1] = v[2] * sdir[0] - v[0] * sdir[2];
            cr[2] = v[0] * sdir[1] - v[1] * sdir[0];
            if (sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) > worst) {
                worst = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
                worst_k = k;
            }
        }
    test_le(worst, 1e-12,
            "Example 3 null space: every vector along the struts (|v x s|, "
            "worst in vector %zu)",
            worst_k);
    test_le(energy_residual_max(m, lv, s->q, f), 1e-11 * s->residual_scale,
            "Example 3 smallest answer: -dPi/dq (tsg_energy) vanishes");
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- units ---------------- */

/* Example 2's final state in metres (struts, free lengths, bases x 1e-3,
   k x 1e3: forces unchanged, moments x 1e-3), with loads that many
   combinations satisfy (the moments and a horizontal force at each top:
   12 unknowns, 8 equations): the smallest answer in the weighted norm is
   the same answer in the new units, and the weighted map's singular values
   do not change. */
static tsg_model *example2_model(double unit)
{
    tsg_prism pr = { 4,          100 * unit, 0.5 / unit, 40 * unit,
                     0.5 / unit, 40 * unit,  0.5 / unit, 40 * unit };
    tsg_model *m = NULL;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < 4; j++)
        tsg_model_fix(m, j, TSG_FIX_A | TSG_FIX_B);
    return m;
}

static void units(void)
{
    tsg_problem *p = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2 (units)") : NULL;
    tsg_model *mm = example2_model(1), *mmet = example2_model(1e-3);
    tsg_load_slot sl[12];
    tsg_inverse_info i1, i2;
    char d[256];
    double x1[12], x2[12], qm[16], n1[144], n2[144];
    size_t j, k;
    tsg_status st1, st2;
    const tsg_step *s;
    if (!r || !mm || !mmet)
        goto out;
    s = last(r);
    memcpy(qm, s->q, sizeof qm);
    for (j = 0; j < 4; j++) {
        qm[4 * j] *= 1e-3;
        qm[4 * j + 1] *= 1e-3;
    }
    moment_slots(sl);
    for (j = 0; j < 4; j++)
        sl[8 + j] = slot(TSG_SLOT_FORCE_DIR, j, 100, 1, 1, 0);
    st1 = tsg_inverse_loads(mm, s->q, 12, sl, NULL, NULL, x1, NULL, n1, &i1, d, sizeof d);
    for (j = 0; j < 4; j++)
        sl[8 + j].at = 0.1;
    st2 = tsg_inverse_loads(mmet, qm, 12, sl, NULL, NULL, x2, NULL, n2, &i2, d, sizeof d);
    test_int(st1 == TSG_OK && st2 == TSG_OK, 1, "units: both inverse problems solved (%s)", d);
    test_int((long)i1.rank, 8, "units: mm, rank 8 of 12 unknowns");
    test_int((long)i2.rank, (long)i1.rank, "units: m, the same rank");
    test_int((long)i2.nnull, 4, "units: 4 combinations do nothing");
    test_rel(i2.sigma_max, i1.sigma_max, 1e-12, "units: the weighted map's largest singular value");
    test_rel(i2.sigma_min_nonzero, i1.sigma_min_nonzero, 1e-10,
             "units: its least nonzero singular value");
    for (k = 0; k < 12; k++) {
        double unit = k < 8 ? 1e-3 : 1; /* N m from N mm; N unchanged */
        test_abs(x2[k], x1[k] * unit, 1e-10 * (k < 8 ? 900e-3 : 10),
                 "units: unknown %zu in m and N = in mm and N, converted", k);
    }
    /* the null space in both units (its basis may differ by a rotation
       within it: compare the projectors onto it) */
    {
        double worst = 0;
        size_t a, b, v;
        for (a = 0; a < 12; a++)
            for (b = 0; b < 12; b++) {
                /* the basis is orthonormal in y = D^-1 x (moments as they
                   are, forces times the longest strut) */
                double p1 = 0, p2 = 0;
                double da1 = a < 8 ? 1 : 100, db1 = b < 8 ? 1 : 100;
                double da2 = a < 8 ? 1 : 0.1, db2 = b < 8 ? 1 : 0.1;
                for (v = 0; v < 4; v++) {
                    p1 += n1[12 * v + a] * da1 * n1[12 * v + b] * db1;
                    p2 += n2[12 * v + a] * da2 * n2[12 * v + b] * db2;
                }
                worst = fmax(worst, fabs(p1 - p2));
            }
        test_le(worst, 1e-10, "units: the null space (its weighted projector) is the same");
    }
out:
    tsg_model_free(mm);
    tsg_model_free(mmet);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- a configuration no allowed load can hold ---------------- */

static void unreachable(void)
{
    tsg_problem *p = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2 (least squares)") : NULL;
    tsg_load_slot sl[2];
    tsg_inverse_info info;
    char d[256];
    double x[2], lv[32], f[MAXQ], fe[MAXQ], dot[2] = { 0, 0 }, fw = 0, colw[2] = { 0, 0 };
    size_t i, c;
    tsg_status st;
    const tsg_step *s;
    const tsg_model *m;
    if (!r)
        goto out;
    s = last(r);
    m = tsg_result_model(r);
    /* only strut 1's two moments: 2 unknowns against 8 equations */
    sl[0] = slot(TSG_SLOT_MOMENT_EPS, 0, 0, 0, 0, 0);
    sl[1] = slot(TSG_SLOT_MOMENT_BETA, 0, 0, 0, 0, 0);
    st = tsg_inverse_loads(m, s->q, 2, sl, NULL, NULL, x, lv, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "least squares: status TSG_OK with the residual reported (%s)", d);
    test_int(info.exact, 0, "least squares: not exact (no such loads hold the state)");
    test_int((long)info.rank, 2, "least squares: rank 2");
    /* strut 1's own equations are met exactly (its moments appear only
       there), so x is the tie moments of strut 1: Table 4.9's row */
    test_rel(x[0], 450, 1e-9, "least squares: strut 1 M_eps = Table 4.9 (its own rows)");
    test_rel(x[1], 450, 1e-9, "least squares: strut 1 M_beta = Table 4.9 (its own rows)");
    /* the residual reported, recomputed by the energy's gradient */
    test_rel(info.residual_max, energy_residual_max(m, lv, s->q, fe), 1e-12,
             "least squares: the residual reported = max |dPi/dq| (tsg_energy, N mm)");
    /* and it is what the other struts' missing moments leave: Table 4.9's
       largest, 900 N mm, to the forward solve's tolerance */
    test_rel(info.residual_max, 900, 1e-9,
             "least squares: residual = the largest missing "
             "moment of Table 4.9 (N mm)");
    test_rel(info.residual_rel, 900 / info.residual_scale, 1e-12,
             "least squares: relative residual = 900 N mm over its yardstick");
    /* optimality: the residual is orthogonal to each column (the energy's
       gradient under a unit moment less that under none) */
    for (i = 0; i < 16; i++)
        f[i] = fe[i];
    for (c = 0; c < 2; c++) {
        double lv1[32], g1[MAXQ];
        memcpy(lv1, lv, sizeof lv1);
        lv1[c ? TSG_LV_MBETA : TSG_LV_MEPS] += 1;
        energy_residual_max(m, lv1, s->q, g1);
        for (i = 0; i < 16; i++)
            if (i % 4 >= 2) {
                double col = g1[i] - f[i];
                dot[c] += col * f[i];
                colw[c] += col * col;
                if (c == 0)
                    fw += f[i] * f[i];
            }
        test_le(fabs(dot[c]) / sqrt(colw[c] * fw), 1e-12,
                "least squares: residual orthogonal to column %zu (cosine)", c);
    }
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- actuation ---------------- */

/* Example 2 with two free lengths changed (T1 40 -> 38 mm, L3 40 -> 42
   mm), solved forward with the thesis' moments. */
static tsg_problem *example2_changed(void)
{
    tsg_problem *p = load("problems/example2.json");
    tsg_model *m;
    if (!p)
        return NULL;
    m = tsg_problem_model(p);
    m->ties[0].free_length = 38;
    m->ties[10].free_length = 42;
    return p;
}

static void actuation_full(void)
{
    tsg_problem *p = example2_changed(), *p0 = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2, T1 and L3 changed") : NULL;
    const size_t two[2] = { 0, 10 }, top[4] = { 0, 1, 2, 3 };
    tsg_inverse_info info;
    char d[256];
    double w0[4];
    tsg_status st;
    const tsg_step *s;
    const tsg_model *m0;
    size_t c;
    if (!r || !p0)
        goto out;
    s = last(r);
    m0 = tsg_problem_model_const(p0); /* the thesis' free lengths, 40 mm */
    st = tsg_inverse_free_lengths(m0, s->q, s->lv, 2, two, NULL, w0, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "actuation: T1 and L3 from the configuration: status (%s)", d);
    test_rel(w0[0], 38, 1e-9, "actuation: T1's free length recovered (mm)");
    test_rel(w0[1], 42, 1e-9, "actuation: L3's free length recovered (mm)");
    test_int(info.exact, 1, "actuation: exact");
    test_int((long)info.rank, 2, "actuation: rank 2");
    test_le(info.residual_rel, 1e-11, "actuation: relative residual with them");
    /* the four top ties: T1 changed, T2-T4 not; L3's change left in the
       model (its free length 40 is wrong): no top free lengths hold the
       state exactly */
    st = tsg_inverse_free_lengths(m0, s->q, s->lv, 4, top, NULL, w0, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "actuation: the four top ties, L3 left wrong: status (%s)", d);
    test_int(info.exact, 0, "actuation: the four top ties alone cannot hold it (least squares)");
    test_le(1e-6, info.residual_rel, "actuation: the relative residual says so");
    {
        /* with L3 right in the model, the four top ties come back */
        tsg_model *mc = tsg_model_copy(m0);
        mc->ties[10].free_length = 42;
        st = tsg_inverse_free_lengths(mc, s->q, s->lv, 4, top, NULL, w0, NULL, &info, d, sizeof d);
        test_int(st, TSG_OK, "actuation: the four top ties, L3 right: status (%s)", d);
        for (c = 0; c < 4; c++)
            test_rel(w0[c], c == 0 ? 38 : 40, 1e-9, "actuation: T%zu's free length (mm)", c + 1);
        tsg_model_free(mc);
    }
out:
    tsg_result_free(r);
    tsg_problem_free(p);
    tsg_problem_free(p0);
}

/* The equilibrium of m (copied) from q (one load step at the full loads,
   tsg_solve) into out; 0 if it does not converge. */
static int solve_from(const tsg_model *m, const double *q, double *out, const char *label)
{
    tsg_problem *pp = tsg_problem_alloc(tsg_model_copy(m));
    tsg_result *rr = NULL;
    char msg[256] = "";
    int ok;
    tsg_problem_start_q(pp, q);
    tsg_problem_set_steps(pp, 1);
    ok = pp && tsg_solve(pp, &rr, msg, sizeof msg) == TSG_OK;
    if (ok)
        memcpy(out, last(rr)->q, 4 * tsg_model_nstruts(m) * sizeof *out);
    else
        test_int(0, 1, "%s: the solve converges (%s)", label, msg);
    tsg_result_free(rr);
    tsg_problem_free(pp);
    return ok;
}

/* dq/dw0 against central differences of the forward solve from the
   state (one load step at the full moments), step h = 1e-3 mm: the
   truncation error is O(h^2) (1e-6 of q''' ~ 1e-6 rad/mm^3 at most here),
   the solve's error 1e-12 relative over 2h: 1e-8 of the largest entry. */
static void fd_sensitivity(const tsg_model *m, const double *q, const size_t *ties, size_t nc,
                           const double *sens, const char *label)
{
    const double h = 1e-3;
    size_t c, i, n = tsg_model_nstruts(m), nq = 4 * n;
    double worst = 0, big = 0;
    for (c = 0; c < nc; c++) {
        double qp[MAXQ], qm[MAXQ];
        int sgn;
        for (sgn = 0; sgn < 2; sgn++) {
            tsg_model *mc = tsg_model_copy(m);
            mc->ties[ties[c]].free_length += sgn ? -h : h;
            solve_from(mc, q, sgn ? qm : qp, label);
            tsg_model_free(mc);
        }
        for (i = 0; i < nq; i++) {
            double fd = (qp[i] - qm[i]) / (2 * h);
            worst = fmax(worst, fabs(fd - sens[i * nc + c]));
            big = fmax(big, fabs(sens[i * nc + c]));
        }
    }
    test_le(worst, 1e-7 * big,
            "%s: dq/dw0 = central differences of the solve (largest "
            "entry %.3g rad/mm)",
            label, big);
}

static void sensitivity(void)
{
    tsg_problem *p = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2 (sensitivity)") : NULL;
    const size_t two[2] = { 0, 10 };
    double sens[16 * 2];
    size_t index = 99;
    char d[256];
    tsg_status st;
    const tsg_step *s;
    if (!r)
        goto out;
    s = last(r);
    st = tsg_inverse_sensitivity(tsg_result_model(r), s->lv, s->q, 2, two, NULL, sens, &index, d,
                                 sizeof d);
    test_int(st, TSG_OK, "sensitivity: status (%s)", d);
    test_int((long)index, 0, "sensitivity: Example 2's final state is stable (no negative pivot)");
    fd_sensitivity(tsg_result_model(r), s->q, two, 2, sens, "sensitivity at Example 2's end");
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The partial form: the tops of the changed structure wanted, from the
   thesis' structure and state; then two tops only with the four top ties. */
static void actuation_partial(void)
{
    tsg_problem *p = example2_changed(), *p0 = load("problems/example2.json");
    tsg_result *r = p ? solve(p, "Example 2, changed (wanted tops)") : NULL;
    tsg_result *r0 = p0 ? solve(p0, "Example 2 (start of the actuation)") : NULL;
    const size_t two[2] = { 0, 10 }, top[4] = { 0, 1, 2, 3 };
    tsg_point_target tg[4];
    tsg_actuate_info info;
    char d[256];
    double w0[4], q[16], sens[16 * 4], dev;
    size_t j, c;
    tsg_status st;
    const tsg_step *s, *s0;
    const tsg_model *m0;
    if (!r || !r0)
        goto out;
    s = last(r);
    s0 = last(r0);
    m0 = tsg_result_model(r0);
    for (j = 0; j < 4; j++) {
        tg[j].strut = j;
        tg[j].end = TSG_TOP;
        for (c = 0; c < 3; c++)
            tg[j].xyz[c] = s->A[3 * j + c];
    }
    st = tsg_actuate(m0, s0->lv, s0->q, 4, tg, 2, two, NULL, NULL, w0, q, sens, &info, d, sizeof d);
    test_int(st, TSG_OK, "partial actuation: status (%s)", d);
    test_int(info.reached, 1, "partial actuation: the wanted tops reached");
    test_le(info.distance_max, 1e-10 * 100, "partial actuation: largest distance left (mm)");
    /* the tops pin the state to 1e-10 of the strut, the free lengths to
       that over the sensitivity (about 1 rad per 100 mm): 1e-8 relative */
    test_rel(w0[0], 38, 1e-8, "partial actuation: T1's free length (mm)");
    test_rel(w0[1], 42, 1e-8, "partial actuation: L3's free length (mm)");
    test_int((long)info.index, 0, "partial actuation: the equilibrium reached is stable");
    test_le(info.residual_rel, 1e-12, "partial actuation: the end state's relative residual");
    printf("# partial actuation: %d iterations, %d solves\n", info.iterations, info.solves);
    dev = 0;
    for (j = 0; j < 16; j++)
        dev = fmax(dev, fabs(q[j] - s->q[j]));
    test_le(dev, 1e-8, "partial actuation: the end state is the changed structure's (rad)");
    fd_sensitivity(tsg_result_model(r), q, two, 2, sens, "partial actuation's sensitivity");
    /* two tops, four top ties: 6 equations of rank 4 (each top on its
       sphere) for 4 unknowns */
    st = tsg_actuate(m0, s0->lv, s0->q, 2, tg, 4, top, NULL, NULL, w0, q, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "partial actuation, two tops by four ties: status (%s)", d);
    test_int(info.reached, 1, "partial actuation, two tops: reached");
    {
        double A[12], worst = 0, res, scale;
        double f[MAXQ];
        tsg_model *mc = tsg_model_copy(m0);
        for (c = 0; c < 4; c++)
            mc->ties[top[c]].free_length = w0[c];
        tsg_model_points(mc, q, NULL, A);
        for (j = 0; j < 2; j++)
            for (c = 0; c < 3; c++)
                worst = fmax(worst, fabs(A[3 * j + c] - tg[j].xyz[c]));
        test_le(worst, 1e-10 * 100,
                "partial actuation, two tops: the tops at their places (mm, "
                "from the model's points)");
        res = energy_residual_max(mc, s0->lv, q, f);
        tsg_residual(mc, s0->lv, q, f, &scale);
        test_le(res, 1e-12 * scale,
                "partial actuation, two tops: an equilibrium with those free "
                "lengths (-dPi/dq, tsg_energy)");
        tsg_model_free(mc);
    }
    /* one tie, four tops: not reachable; a least-squares point */
    st = tsg_actuate(m0, s0->lv, s0->q, 4, tg, 1, two, NULL, NULL, w0, q, NULL, &info, d, sizeof d);
    test_int(st, TSG_OK, "partial actuation, T1 alone: status TSG_OK at a least-squares point (%s)",
             d);
    test_int(info.reached, 0, "partial actuation, T1 alone: not reached, and says so");
    test_le(1e-3, info.distance_max,
            "partial actuation, T1 alone: the distance left is reported "
            "(mm)");
    /* a least-squares point: T1 0.01 mm either way brings the tops no
       nearer (the sum of squared distances, from the solve) */
    {
        double base = 0, worst = HUGE_VAL, qq[16], A[12];
        int sgn;
        tsg_model *mc = tsg_model_copy(m0);
        size_t k;
        for (sgn = -1; sgn <= 1; sgn++) {
            double ss = 0;
            mc->ties[0].free_length = w0[0] + 0.01 * sgn;
            if (!solve_from(mc, q, qq, "partial actuation, T1 alone"))
                break;
            tsg_model_points(mc, qq, NULL, A);
            for (k = 0; k < 12; k++)
                ss += (A[k] - tg[k / 3].xyz[k % 3]) * (A[k] - tg[k / 3].xyz[k % 3]);
            if (sgn == 0)
                base = ss;
            else
                worst = fmin(worst, ss);
        }
        test_le(base, worst,
                "partial actuation, T1 alone: the squared distance at the answer "
                "(mm^2) is below its values 0.01 mm either side");
        tsg_model_free(mc);
    }
out:
    tsg_result_free(r);
    tsg_result_free(r0);
    tsg_problem_free(p);
    tsg_problem_free(p0);
}

/* ---------------- bad input ---------------- */

/* The status and the message: want, and the message holds text. */
static void expect(tsg_status st, tsg_status want, const char *msg, const char *text,
                   const char *label)
{
    test_int(st, want, "bad input: %s: status %s", label, tsg_strerror(want));
    test_int(strstr(msg, text) != NULL, 1, "bad input: %s: message \"%s\" (got \"%s\")", label,
             text, msg);
}

static void bad_input(void)
{
    tsg_problem *p = load("problems/example2.json"), *p1 = load("problems/example1.json");
    tsg_result *r = p ? solve(p, "Example 2 (bad input)") : NULL;
    tsg_load_slot sl[1];
    tsg_inverse_options o;
    char d[256];
    tsg_point_target tg[1];
    double x[3], w0[2], q[16], sens[32];
    const size_t one[1] = { 0 }, dup[2] = { 3, 3 }, far[1] = { 12 };
    tsg_actuate_info ai;
    const tsg_step *s;
    const tsg_model *m;
    size_t c;
    tsg_status st;
    if (!r || !p1)
        goto out;
    s = last(r);
    m = tsg_result_model(r);
    expect(tsg_inverse_loads(m, s->q, 0, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "no allowed load", "no load slot");
    sl[0] = slot(TSG_SLOT_MOMENT_EPS, 4, 0, 0, 0, 0);
    expect(tsg_inverse_loads(m, s->q, 1, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "names no strut", "slot on strut 5 of 4");
    expect(TSG_EINVAL, TSG_EINVAL, d, "(slot 1, strut 5)",
           "slot on strut 5 of 4: slot 1 and strut 5 named");
    sl[0] = slot(TSG_SLOT_FORCE_DIR, 0, 100, 0, 0, 0);
    expect(tsg_inverse_loads(m, s->q, 1, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "direction must be finite and not zero",
           "force slot with a zero direction");
    sl[0] = slot(TSG_SLOT_FORCE, 0, -1, 0, 0, 0);
    expect(tsg_inverse_loads(m, s->q, 1, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "(at) must be a finite number >= 0", "force slot at -1 mm");
    sl[0] = slot((tsg_slot_kind)7, 0, 0, 0, 0, 0);
    expect(tsg_inverse_loads(m, s->q, 1, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "unknown kind", "slot of kind 7");
    memcpy(q, s->q, sizeof q);
    q[5] = NAN;
    sl[0] = slot(TSG_SLOT_MOMENT_EPS, 0, 0, 0, 0, 0);
    expect(tsg_inverse_loads(m, q, 1, sl, NULL, NULL, x, NULL, NULL, NULL, d, sizeof d), TSG_EINVAL,
           d, "not finite", "a coordinate NaN");
    tsg_inverse_options_default(&o);
    o.exact_rtol = -1;
    expect(tsg_inverse_loads(m, s->q, 1, sl, NULL, &o, x, NULL, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "exact_rtol", "options: exact_rtol -1");
    /* free lengths */
    expect(tsg_inverse_free_lengths(m, s->q, s->lv, 0, one, NULL, w0, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "no tie chosen", "no tie chosen");
    expect(tsg_inverse_free_lengths(m, s->q, s->lv, 2, dup, NULL, w0, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "tie chosen twice", "T4 chosen twice");
    expect(tsg_inverse_free_lengths(m, s->q, s->lv, 1, far, NULL, w0, NULL, NULL, d, sizeof d),
           TSG_EINVAL, d, "does not exist", "tie 13 of 12");
    /* T1 a thousand times softer: the tension it carries at the state
       (eq. 4.21's order of 10 N) would need it stretched by 2 10^4 mm,
       beyond its 60 mm length */
    {
        tsg_model *mc = tsg_model_copy(m);
        mc->ties[0].k = 0.5e-3;
        expect(tsg_inverse_free_lengths(mc, s->q, s->lv, 1, one, NULL, w0, NULL, NULL, d, sizeof d),
               TSG_EINVAL, d, "negative free length", "T1 a thousand times softer");
        /* the number it names: w - t / k, t about 10 N at 60 mm: -2.06e4 mm */
        expect(TSG_EINVAL, TSG_EINVAL, d, "(chosen tie 1, -2",
               "T1 softer: chosen tie 1 and the negative free length named");
        tsg_model_free(mc);
    }
    /* slack_lateral.json followed by Newton (springs that push) to 14 N
       (past 15 N Newton loses the path): its final state has compressed
       ties; made a cable, the most compressed would have to push */
    {
        tsg_problem *ps = load("problems/slack_lateral.json");
        tsg_result *rs = NULL;
        if (ps) {
            tsg_problem_options(ps)->method = TSG_METHOD_NEWTON;
            tsg_problem_options(ps)->constraints = 0;
            tsg_problem_model(ps)->loads[0].force[0] = 14;
            rs = solve(ps, "slack_lateral by Newton, 14 N");
        }
        if (rs) {
            const tsg_step *ss = last(rs);
            tsg_model *mc = tsg_model_copy(tsg_result_model(rs));
            size_t worst[1] = { 0 };
            for (c = 1; c < tsg_model_nties(mc); c++)
                if (ss->tie_tension[c] < ss->tie_tension[worst[0]])
                    worst[0] = c;
            test_le(ss->tie_tension[worst[0]], -1e-3,
                    "bad input: slack_lateral's end state has a compressed spring (N)");
            mc->ties[worst[0]].kind = TSG_TIE_CABLE;
            expect(tsg_inverse_free_lengths(mc, ss->q, ss->lv, 1, worst, NULL, w0, NULL, NULL, d,
                                            sizeof d),
                   TSG_EINVAL, d, "cable would have to push",
                   "the most compressed tie of slack_lateral made a cable");
            /* as a spring it comes back: the model's own free length */
            mc->ties[worst[0]].kind = TSG_TIE_SPRING;
            st = tsg_inverse_free_lengths(mc, ss->q, ss->lv, 1, worst, NULL, w0, NULL, NULL, d,
                                          sizeof d);
            test_int(st, TSG_OK, "slack_lateral: the compressed spring's free length (%s)", d);
            test_rel(w0[0], tsg_model_tie(mc, worst[0])->free_length, 1e-9,
                     "slack_lateral: the compressed spring's free length recovered (mm)");
            tsg_model_free(mc);
        }
        tsg_result_free(rs);
        tsg_problem_free(ps);
    }
    /* sensitivity and actuation of a structure that moves rigidly */
    {
        tsg_result *r1 = solve(p1, "Example 1 (bad input)");
        if (r1) {
            const tsg_step *s1 = last(r1);
            expect(tsg_inverse_sensitivity(tsg_result_model(r1), s1->lv, s1->q, 1, one, NULL, sens,
                                           NULL, d, sizeof d),
                   TSG_EINVAL, d, "move rigidly", "sensitivity of Example 1 (free bases)");
            tg[0].strut = 0;
            tg[0].end = TSG_TOP;
            memcpy(tg[0].xyz, s1->A, sizeof tg[0].xyz);
            expect(tsg_actuate(tsg_result_model(r1), s1->lv, s1->q, 1, tg, 1, one, NULL, NULL, w0,
                               q, NULL, &ai, d, sizeof d),
                   TSG_EINVAL, d, "move rigidly", "actuation of Example 1 (free bases)");
            /* a top higher than its strut, on a free base */
            tg[0].xyz[2] = 101;
            expect(tsg_actuate(tsg_result_model(r1), s1->lv, s1->q, 1, tg, 1, one, NULL, NULL, w0,
                               q, NULL, &ai, d, sizeof d),
                   TSG_EINVAL, d, "violate a strut length", "a top 101 mm high on a 100 mm strut");
        }
        tsg_result_free(r1);
    }
    /* wanted positions that violate a strut length (fixed base) */
    tg[0].strut = 1;
    tg[0].end = TSG_TOP;
    memcpy(tg[0].xyz, s->A + 3, sizeof tg[0].xyz);
    tg[0].xyz[2] += 1;
    expect(tsg_actuate(m, s->lv, s->q, 1, tg, 1, one, NULL, NULL, w0, q, NULL, &ai, d, sizeof d),
           TSG_EINVAL, d, "violate a strut length", "top 2 raised 1 mm off its sphere");
    expect(TSG_EINVAL, TSG_EINVAL, d, "(target 1, strut 2, ",
           "the raised top: target 1 and strut 2 named");
    tg[0].end = TSG_BASE;
    memcpy(tg[0].xyz, s->E + 3, sizeof tg[0].xyz);
    tg[0].xyz[2] = 1;
    expect(tsg_actuate(m, s->lv, s->q, 1, tg, 1, one, NULL, NULL, w0, q, NULL, &ai, d, sizeof d),
           TSG_EINVAL, d, "off the floor", "base 2 wanted 1 mm above the floor");
    expect(tsg_actuate(m, s->lv, s->q, 0, tg, 1, one, NULL, NULL, w0, q, NULL, &ai, d, sizeof d),
           TSG_EINVAL, d, "no wanted position", "no wanted position");
out:
    tsg_result_free(r);
    tsg_problem_free(p);
    tsg_problem_free(p1);
}

/* tsg_inverse_node_free_lengths on a closed form: a node between two fixed
   ones on the x axis (0 -- 1 -- 2, spacing L), joined by two ties a
   (k1, chosen) and b (k2, free length wb), a force f along x at node 1.
   The balance of node 1 gives t_a = t_b + f with t_b = k2 (L - wb), so
   w_a = L - (k2 (L - wb) + f) / k1; linearised, (k1 + k2) dx1 = k1 dw_a:
   dx1/dw_a = k1 / (k1 + k2), and no motion across the axis (its geometric
   stiffness (t_a + t_b) / L is positive).  Refused: a force that needs a
   tension beyond k1 L (a negative free length), and a cable asked to
   push. */
static void node_actuation(void)
{
    const double L = 2, k1 = 3, k2 = 5, wb = 1.5, f = 0.7;
    const double xyz[9] = { 0, 0, 0, L, 0, 0, 2 * L, 0, 0 };
    const size_t ends[4] = { 0, 1, 1, 2 }, chosen[1] = { 0 };
    const unsigned char fixed[9] = { 1, 1, 1, 0, 0, 0, 1, 1, 1 };
    const double k[2] = { k1, k2 };
    const unsigned char cable[2] = { 1, 1 };
    double tg[2] = { NAN, k2 * (L - wb) }, fb[9] = { 0 }, w0[1], t[2], sens[9];
    tsg_framework fw;
    tsg_eqmat *e = NULL;
    tsg_node_actuate_info ai;
    char msg[256];
    tsg_status st;
    size_t i;
    double across = 0;
    memset(&fw, 0, sizeof fw);
    fw.nnodes = 3, fw.xyz = xyz, fw.nmembers = 2, fw.ends = ends, fw.fixed = fixed;
    if (!test_int(tsg_eqmat_analyse(&fw, NULL, &e, msg, sizeof msg), TSG_OK,
                  "node actuation: the two ties analysed"))
        return;
    fb[3] = f;
    st = tsg_inverse_node_free_lengths(e, k, tg, 1, chosen, NULL, fb, NULL, w0, t, sens, &ai, msg,
                                       sizeof msg);
    test_int(st, TSG_OK, "node actuation: status (%s)", msg);
    test_int(ai.fit.exact, 1, "node actuation: exact");
    /* closed form above */
    test_rel(w0[0], L - (k2 * (L - wb) + f) / k1, 1e-14,
             "node actuation: w_a = L - (t_b + f) / k1");
    test_rel(t[0], k2 * (L - wb) + f, 1e-14, "node actuation: t_a = t_b + f");
    test_int(ai.have_sens, 1, "node actuation: the sensitivity computed");
    test_rel(sens[3], k1 / (k1 + k2), 1e-14, "node actuation: dx1/dw_a = k1 / (k1 + k2)");
    for (i = 0; i < 9; i++)
        if (i != 3)
            across = fmax(across, fabs(sens[i]));
    test_le(across, 1e-15, "node actuation: no motion across the axis or at the supports");
    test_int((long)ai.sens_nnull, 0, "node actuation: no null mode");
    /* a force that needs t_a > k1 L: a negative free length */
    fb[3] = k1 * L;
    st = tsg_inverse_node_free_lengths(e, k, tg, 1, chosen, NULL, fb, NULL, w0, t, NULL, &ai, msg,
                                       sizeof msg);
    test_int(st, TSG_EINVAL, "node actuation: a negative free length refused");
    test_int(strstr(msg, "a chosen tie would need a negative free length (chosen tie 1") != NULL, 1,
             "node actuation: the message names it (%s)", msg);
    /* a force that makes t_a negative: a cable cannot push */
    fb[3] = -2 * k2 * (L - wb);
    st = tsg_inverse_node_free_lengths(e, k, tg, 1, chosen, cable, fb, NULL, w0, t, NULL, &ai, msg,
                                       sizeof msg);
    test_int(st, TSG_EINVAL, "node actuation: a cable that would push refused (%s)", msg);
    /* ... which a spring can: t_a = -t_b, w_a = L + t_b / k1 */
    st = tsg_inverse_node_free_lengths(e, k, tg, 1, chosen, NULL, fb, NULL, w0, t, NULL, &ai, msg,
                                       sizeof msg);
    test_rel(w0[0], L + k2 * (L - wb) / k1, 1e-14, "node actuation: a spring pushes, w_a > L");
    /* no tie chosen, a rigid member chosen */
    st = tsg_inverse_node_free_lengths(e, k, tg, 0, chosen, NULL, fb, NULL, w0, t, NULL, &ai, msg,
                                       sizeof msg);
    test_int(st, TSG_EINVAL, "node actuation: no tie chosen refused (%s)", msg);
    {
        const double kr[2] = { INFINITY, k2 };
        st = tsg_inverse_node_free_lengths(e, kr, tg, 1, chosen, NULL, fb, NULL, w0, t, NULL, &ai,
                                           msg, sizeof msg);
        test_int(st, TSG_EINVAL, "node actuation: a rigid member chosen refused (%s)", msg);
    }
    tsg_eqmat_free(e);
}

int main(void)
{
    round_trip_example1();
    round_trip_example2();
    round_trip_example3();
    units();
    unreachable();
    actuation_full();
    sensitivity();
    actuation_partial();
    bad_input();
    node_actuation();
    return test_summary("inverse");
}
