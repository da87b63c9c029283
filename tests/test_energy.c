/* SPDX-License-Identifier: MIT */
/* Physics checks of src/physics/energy.c, src/physics/verify.c and src/physics/yin.c:
   - gradient against central differences of Pi, Hessian against central
     differences of the gradient, at irregular states of several structures
     with forces below the tops and moments;
   - the independent residual (eqs. 3.43-3.46 from the tie forces) equal to
     minus the gradient;
   - Pi unchanged by planar rigid motions where the loads allow, and the
     rigid tangents in the Hessian's null space at an equilibrium;
   - Yin's unloaded prism an equilibrium of the full model to round-off;
   - the gradient and Hessian on the active coordinates (tsg_energy_active,
     which leaves out the ties on inactive coordinates only) the same
     numbers as tsg_energy's there. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "physics/energy_impl.h"
#include "test_util.h"
#include "tsg.h"

/* An anti-prism with extra ties, unequal strut lengths, and loads of every
   kind (forces below the tops, moments) on every strut. */
static tsg_model *irregular_prism(size_t n, int horizontal)
{
    tsg_prism pr = { n, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *m = NULL;
    size_t j;
    tsg_model_from_prism(&pr, &m);
    for (j = 0; j < n; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        tsg_model_set_length(m, j, urange(80, 120));
        l.strut = j;
        l.at = urange(10, 70);
        l.force[0] = horizontal ? urange(-5, 5) : 0;
        l.force[1] = horizontal ? urange(-5, 5) : 0;
        l.force[2] = urange(-10, 2);
        l.moment_eps = horizontal ? urange(-200, 200) : 0;
        l.moment_beta = horizontal ? urange(-200, 200) : 0;
        tsg_model_add_load(m, &l);
    }
    {
        /* a diagonal tie top-to-top across the structure, and a base-to-top
           tie on one strut's neighbour */
        tsg_tie t;
        memset(&t, 0, sizeof t);
        strcpy(t.name, "X1");
        t.strut1 = 0, t.end1 = TSG_TOP, t.strut2 = n / 2, t.end2 = TSG_TOP;
        t.k = 0.7, t.free_length = 20;
        tsg_model_add_tie(m, &t);
        strcpy(t.name, "X2");
        t.strut1 = 1, t.end1 = TSG_BASE, t.strut2 = 0, t.end2 = TSG_TOP;
        t.k = 0.2, t.free_length = 60;
        tsg_model_add_tie(m, &t);
    }
    return m;
}

static void irregular_state(const tsg_model *m, double *q)
{
    size_t j, n = tsg_model_nstruts(m);
    for (j = 0; j < n; j++) {
        double th = 2 * M_PI * (double)j / (double)n;
        q[4 * j + TSG_Q_A] = 40 * cos(th) + urange(-5, 5);
        q[4 * j + TSG_Q_B] = 40 * sin(th) + urange(-5, 5);
        q[4 * j + TSG_Q_EPS] = urange(-0.9, 0.9);
        q[4 * j + TSG_Q_BETA] = urange(-0.9, 0.9);
    }
}

/* Central differences: step h in every coordinate (angles and lengths alike:
   the states are of size 1 rad and 40 mm, so h = 1e-5 keeps truncation error
   ~h^2 |Pi'''| and round-off ~eps |Pi| / h both near 1e-7 relative). */
static void check_derivatives(const char *label, const tsg_model *m, const double *lv, double *q)
{
    const size_t nq = 4 * tsg_model_nstruts(m);
    const double h = 1e-5;
    double *g = malloc(nq * sizeof *g), *H = malloc(nq * nq * sizeof *H);
    double *gp = malloc(nq * sizeof *gp), *gm = malloc(nq * sizeof *gm);
    double *f = malloc(nq * sizeof *f);
    double gerr = 0, gscale = 0, herr = 0, hscale = 0, asym = 0, rerr = 0, scale = 0, pi;
    size_t i, k;
    tsg_energy(m, lv, q, &pi, g, H);
    for (i = 0; i < nq; i++) {
        double x = q[i], pp, pm;
        q[i] = x + h;
        tsg_energy(m, lv, q, &pp, gp, NULL);
        q[i] = x - h;
        tsg_energy(m, lv, q, &pm, gm, NULL);
        q[i] = x;
        gerr = fmax(gerr, fabs((pp - pm) / (2 * h) - g[i]));
        gscale = fmax(gscale, fabs(g[i]));
        for (k = 0; k < nq; k++) {
            herr = fmax(herr, fabs((gp[k] - gm[k]) / (2 * h) - H[k * nq + i]));
            hscale = fmax(hscale, fabs(H[k * nq + i]));
            asym = fmax(asym, fabs(H[k * nq + i] - H[i * nq + k]));
        }
    }
    /* FD accuracy ~1e-7 relative to the largest entry: allow 1e-6 */
    test_le(gerr / gscale, 1e-6, "%s: gradient vs central differences (relative)", label);
    test_le(herr / hscale, 1e-6, "%s: Hessian vs differences of the gradient (relative)", label);
    test_le(asym / hscale, 1e-14, "%s: Hessian symmetric to round-off", label);
    /* independent residual of eqs. 3.43-3.46 = -grad Pi, to round-off, in
       tsg_residual's units (the base rows, forces, times the longest strut) */
    tsg_residual(m, lv, q, f, &scale);
    for (i = 0; i < nq; i++)
        rerr = fmax(rerr, fabs(f[i] + g[i] * (i % 4 < 2 ? tsg_model_longest(m) : 1.0)));
    test_le(rerr / scale, 1e-13, "%s: residual (3.43-3.46) equals -grad Pi", label);
    free(g), free(H), free(gp), free(gm), free(f);
}

static void derivative_tests(void)
{
    size_t sizes[] = { 3, 4, 6, 9 }, i;
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        tsg_model *m = irregular_prism(sizes[i], 1);
        size_t n = tsg_model_nstruts(m);
        double *q = malloc(4 * n * sizeof *q), *lv = malloc(TSG_LV * n * sizeof *lv);
        char label[64];
        irregular_state(m, q);
        tsg_model_load_vector(m, 0.7, q, lv);
        snprintf(label, sizeof label, "n=%zu irregular, loads below tops + moments", n);
        check_derivatives(label, m, lv, q);
        free(q), free(lv);
        tsg_model_free(m);
    }
    {
        /* Section 2.5's strut: no ties, only the load */
        tsg_model *m = tsg_model_alloc(1);
        tsg_load l;
        double q[4] = { 0.01, -0.02, 0.3, -0.4 }, lv[TSG_LV];
        memset(&l, 0, sizeof l);
        tsg_model_set_length(m, 0, 0.25);
        l.force[0] = -2, l.force[2] = -2, l.at = 0.25;
        l.moment_eps = -0.15, l.moment_beta = 0.30;
        tsg_model_add_load(m, &l);
        tsg_model_load_vector(m, 1.0, q, lv);
        check_derivatives("one strut, no ties (Section 2.5)", m, lv, q);
        tsg_model_free(m);
    }
}

static void invariance_tests(void)
{
    /* vertical loads only: Pi invariant under any planar rigid motion */
    tsg_model *m = irregular_prism(5, 0);
    size_t n = 5, nq = 20;
    double q[20], q2[20], lv[TSG_LV * 5], pi1, pi2, v1;
    unsigned modes;
    irregular_state(m, q);
    tsg_model_load_vector(m, 1.0, q, lv);
    tsg_energy(m, lv, q, &pi1, NULL, NULL);
    tsg_energy_parts(m, lv, q, &v1, NULL);
    tsg_model_rigid_motion(m, q, 0.7, 12.5, -3.25, q2);
    tsg_energy(m, lv, q2, &pi2, NULL, NULL);
    test_le(fabs(pi2 - pi1) / fabs(v1), 1e-13,
            "Pi unchanged by rotation 0.7 rad + translation (vertical loads)");
    modes = tsg_rigid_modes(m, lv, 1e-12);
    test_int((long)modes, 7, "vertical loads, free bases: x, y and rotation detected");
    /* rigid tangents match the derivative of the rigid motion */
    {
        double T[20 * 3], qp[20], qm[20], err = 0;
        size_t i, c;
        const double h = 1e-6;
        tsg_rigid_tangents(m, q, 7, T);
        for (c = 0; c < 3; c++) {
            double th = c == 2 ? h : 0, tx = c == 0 ? h : 0, ty = c == 1 ? h : 0;
            tsg_model_rigid_motion(m, q, th, tx, ty, qp);
            tsg_model_rigid_motion(m, q, -th, -tx, -ty, qm);
            for (i = 0; i < nq; i++)
                err = fmax(err, fabs((qp[i] - qm[i]) / (2 * h) - T[i * 3 + c]));
        }
        test_le(err, 1e-6, "rigid tangents equal the derivative of the rigid motion");
    }
    tsg_model_free(m);

    /* horizontal forces that cancel: translations only */
    m = irregular_prism(4, 0);
    {
        tsg_load l;
        double q4[16], q5[16], lv4[TSG_LV * 4], a, b;
        memset(&l, 0, sizeof l);
        l.strut = 0, l.at = 50, l.force[0] = 3, l.force[1] = -1;
        tsg_model_add_load(m, &l);
        l.strut = 2, l.at = 20, l.force[0] = -3, l.force[1] = 1;
        tsg_model_add_load(m, &l);
        irregular_state(m, q4);
        tsg_model_load_vector(m, 1.0, q4, lv4);
        test_int((long)tsg_rigid_modes(m, lv4, 1e-12), 3,
                 "cancelling horizontal forces: translations only");
        tsg_energy(m, lv4, q4, &a, NULL, NULL);
        tsg_model_rigid_motion(m, q4, 0, 7, -11, q5);
        tsg_energy(m, lv4, q5, &b, NULL, NULL);
        test_le(fabs(a - b) / fabs(a), 1e-13, "Pi unchanged by translation (net force zero)");
        tsg_model_rigid_motion(m, q4, 0.3, 0, 0, q5);
        tsg_energy(m, lv4, q5, &b, NULL, NULL);
        test_le(1e-6, fabs(a - b) / fabs(a),
                "Pi changed by rotation when horizontal forces act (rotation not a symmetry)");
        /* fixing one base removes the translations */
        tsg_model_fix(m, 1, TSG_FIX_A);
        test_int((long)tsg_rigid_modes(m, lv4, 1e-12), 2, "a fixed base coordinate kills x");
    }
    (void)n;
    tsg_model_free(m);
}

static void yin_tests(void)
{
    /* thesis Examples 1-3 and other prisms: Yin's state is an equilibrium of
       the full model (docs/model.md): residual at round-off */
    tsg_prism prisms[] = {
        { 3, 100, 0.5, 35, 0.3, 52, 1, 80 },       { 4, 100, 0.5, 40, 0.5, 40, 0.5, 40 },
        { 6, 80, 0.5, 15, 0.3, 25, 0.3, 30 },      { 5, 1.0, 2.0, 0.3, 1.0, 0.5, 3.0, 0.8 },
        { 12, 250, 0.05, 40, 0.08, 60, 0.2, 200 },
    };
    size_t i;
    tsg_options o;
    tsg_options_default(&o);
    for (i = 0; i < sizeof prisms / sizeof prisms[0]; i++) {
        tsg_model *m = NULL;
        size_t n = prisms[i].n, j;
        double *q = malloc(4 * n * sizeof *q), *f = malloc(4 * n * sizeof *f);
        double *lv = calloc(TSG_LV * n, sizeof *lv), *A = malloc(3 * n * sizeof *A);
        double yin[4], scale, fmx = 0, lerr = 0, dev;
        tsg_status st;
        tsg_model_from_prism(&prisms[i], &m);
        st = tsg_yin(&prisms[i], &o, q, yin);
        test_int(st, TSG_OK, "n=%zu: Yin's equations solved", n);
        tsg_residual(m, lv, q, f, &scale);
        for (j = 0; j < 4 * n; j++)
            fmx = fmax(fmx, fabs(f[j]));
        test_le(fmx / scale, 1e-12, "n=%zu: Yin's state is an equilibrium (relative residual)", n);
        tsg_newton3(m, lv, q, &dev, NULL, NULL);
        test_le(dev / scale, 1e-12, "n=%zu: Yin's state passes Newton's third law", n);
        tsg_model_points(m, q, NULL, A);
        for (j = 0; j < n; j++) {
            double r = hypot(A[3 * j], A[3 * j + 1]);
            lerr = fmax(lerr, fabs(r - yin[1]) + fabs(A[3 * j + 2] - yin[3]));
        }
        test_le(lerr, 1e-12 * prisms[i].strut_length,
                "n=%zu: tops on the circle R_T at height H (eqs. 3.21-3.22)", n);
        free(q), free(f), free(lv), free(A);
        tsg_model_free(m);
    }
}

/* tsg_energy_active against tsg_energy on the same states: the bases fixed
   (the bottom ties, base to base, then lie on inactive coordinates only and
   are left out) and a random further mask.  It makes the same additions in
   the same order, so the numbers are equal, not close: tolerance 0. */
static void active_tests(void)
{
    size_t sizes[] = { 3, 4, 6 }, i, a, b;
    for (i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        int pass;
        for (pass = 0; pass < 2; pass++) {
            tsg_model *m = irregular_prism(sizes[i], 1);
            const size_t n = tsg_model_nstruts(m), nq = 4 * n;
            double *q = malloc(nq * sizeof *q), *lv = malloc(TSG_LV * n * sizeof *lv);
            double *g = malloc(nq * sizeof *g), *H = malloc(nq * nq * sizeof *H);
            double *ga = malloc(nq * sizeof *ga), *Ha = malloc(nq * nq * sizeof *Ha);
            strut_frame *fr = malloc(n * sizeof *fr);
            unsigned char *active = malloc(nq);
            unsigned char *tie_on = malloc(tsg_model_nties(m));
            size_t *pos = malloc(nq * sizeof *pos), *act = malloc(nq * sizeof *act), na = 0;
            double gd = 0, hd = 0, gs = 0;
            irregular_state(m, q);
            tsg_model_load_vector(m, 0.7, q, lv);
            for (a = 0; a < nq; a++) {
                active[a] = a % 4 >= 2 && (pass == 0 || urange(0, 1) < 0.7);
                pos[a] = active[a] ? na : TSG_INACTIVE;
                if (active[a])
                    act[na++] = a;
            }
            tsg_energy(m, lv, q, NULL, g, H);
            tsg_energy_active_ties(m, active, tie_on);
            tsg_energy_active(m, lv, q, tie_on, pos, na, fr, 0, ga, NULL);
            for (a = 0; a < na; a++) {
                gd = fmax(gd, fabs(ga[act[a]] - g[act[a]]));
                gs = fmax(gs, fabs(g[act[a]]));
            }
            tsg_energy_active(m, lv, q, tie_on, pos, na, fr, 1, ga, Ha); /* fr at q */
            for (a = 0; a < na; a++) {
                gd = fmax(gd, fabs(ga[act[a]] - g[act[a]]));
                for (b = 0; b < na; b++)
                    hd = fmax(hd, fabs(Ha[a * na + b] - H[act[a] * nq + act[b]]));
            }
            test_le(gd, 0.0, "n=%zu, %s: active gradient (largest %.3g) equals tsg_energy's", n,
                    pass ? "random mask" : "bases fixed", gs);
            test_le(hd, 0.0, "n=%zu, %s: active Hessian (%zu x %zu) equals tsg_energy's", n,
                    pass ? "random mask" : "bases fixed", na, na);
            free(q), free(lv), free(g), free(H), free(ga), free(Ha), free(fr), free(active);
            free(pos), free(act), free(tie_on);
            tsg_model_free(m);
        }
    }
}

int main(void)
{
    test_seed(0x9e3779b97f4a7c15ull);
    derivative_tests();
    invariance_tests();
    yin_tests();
    active_tests();
    return test_summary("energy");
}
