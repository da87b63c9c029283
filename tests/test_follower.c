/* SPDX-License-Identifier: MIT */
/* True follower loads (src/physics/follower.c, tsg_path with follow "continuous"):
   the Jacobian of the residuals against central differences, the residuals
   against verify.c's independent virtual-work residuals, a converged path,
   the limit point of Example 3's follower load, and the stepwise turning
   load of the thesis (tsg_solve) approaching the follower as its steps
   shrink. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "tsg.h"
#include "test_util.h"
#include "tsg_follower.h"

/* Example 3 (problems/example3.json, Table 4.17): six struts of 80 mm, bases
   fixed, at each top a horizontal force of 16 lambda N at the polar angle of
   the top plus 270 degrees, following in steps (the thesis, tsg_solve with
   `steps` steps) or continuously. */
static tsg_problem *example3_at(double lambda, size_t steps, tsg_follow follow)
{
    tsg_prism pr = { 6, 80, 0.5, 15, 0.3, 25, 0.3, 30 };
    tsg_model *m = NULL;
    tsg_problem *p;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < 6; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.kind = TSG_LOAD_TURNING, l.at = 80, l.reference = TSG_TOP;
        l.magnitude = 16 * lambda, l.offset = 1.5 * M_PI, l.follow = follow;
        tsg_model_add_load(m, &l);
        tsg_model_fix(m, j, TSG_FIX_A | TSG_FIX_B);
    }
    p = tsg_problem_alloc(m);
    if (p)
        tsg_problem_set_steps(p, steps);
    return p;
}

/* A state away from every symmetry: Yin's unloaded prism with each
   coordinate moved by 0.1 sin(2.385 i + 1) ("high entropy", not 1). */
static void scrambled(const tsg_problem *p, double *q0, double *q)
{
    const tsg_model *m = tsg_problem_model_const(p);
    size_t i;
    tsg_yin(tsg_model_prism(m), tsg_problem_options_const(p), q0, NULL);
    for (i = 0; i < 4 * tsg_model_nstruts(m); i++)
        q[i] = q0[i] + 0.1 * sin(2.385 * (double)i + 1);
}

static void jacobian_fd(void)
{
    tsg_problem *p = example3_at(1.0, 1, TSG_FOLLOW_CONTINUOUS);
    const tsg_model *m;
    enum { NQ = 24 };
    double q0[NQ], q[NQ], qq[NQ], lv[48], lv2[48], f[NQ], fp[NQ], fm[NQ], J[NQ * NQ];
    double K[NQ * NQ], Kfd_err = 0, Kbig = 0, err = 0, big = 0, asym = 0, fv[NQ], scale, ferr = 0;
    size_t i, k;
    const double lambda = 0.7, h = 1e-6;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_int((long)tsg_model_nfollower(m), 6, "six follower loads");
    scrambled(p, q0, q);
    test_int(tsg_follower_residual(m, lambda, q0, q, lv, f, J), TSG_OK,
             "residual and Jacobian evaluated");
    /* J against central differences of f (h = 1e-6: truncation h^2 |f'''|
       and round-off eps |f| / h both near 1e-10 of |J|) */
    for (k = 0; k < NQ; k++) {
        memcpy(qq, q, sizeof q);
        qq[k] += h;
        tsg_follower_residual(m, lambda, q0, qq, lv2, fp, NULL);
        memcpy(qq, q, sizeof q);
        qq[k] -= h;
        tsg_follower_residual(m, lambda, q0, qq, lv2, fm, NULL);
        for (i = 0; i < NQ; i++) {
            double d = (fp[i] - fm[i]) / (2 * h);
            err = fmax(err, fabs(d - J[i * NQ + k]));
            big = fmax(big, fabs(J[i * NQ + k]));
        }
    }
    test_le(err / big, 1e-7,
            "J = df/dq against central differences (largest error / "
            "largest entry)");
    /* the load stiffness alone: column k of K is the change of the
       generalized load Q through the direction alone -- the load vector
       differenced in q_k while tsg_energy evaluates it at the unmoved q (so
       the tie part and the point of application stay put) */
    memset(K, 0, sizeof K);
    tsg_follower_load_stiffness(m, lambda, q, K);
    for (k = 0; k < NQ; k++) {
        double gp[NQ], gm[NQ], zero[48];
        memset(zero, 0, sizeof zero);
        memcpy(qq, q, sizeof q);
        qq[k] += h;
        tsg_follower_load_vector(m, lambda, q0, qq, lv2);
        tsg_energy(m, lv2, q, NULL, gp, NULL);
        memcpy(qq, q, sizeof q);
        qq[k] -= h;
        tsg_follower_load_vector(m, lambda, q0, qq, lv2);
        tsg_energy(m, lv2, q, NULL, gm, NULL);
        for (i = 0; i < NQ; i++) {
            /* Q = -(grad Pi - grad V): with q held, the change of -grad Pi
               is the change of Q */
            double d = -(gp[i] - gm[i]) / (2 * h);
            Kfd_err = fmax(Kfd_err, fabs(d - K[i * NQ + k]));
            Kbig = fmax(Kbig, fabs(K[i * NQ + k]));
        }
    }
    test_le(Kfd_err / Kbig, 1e-7,
            "load stiffness K against differences of the load vector "
            "through the direction alone");
    /* not symmetric: the load has no potential */
    for (i = 0; i < NQ; i++)
        for (k = 0; k < NQ; k++)
            asym = fmax(asym, fabs(J[i * NQ + k] - J[k * NQ + i]));
    test_le(1e-3, asym / big, "J is not symmetric (largest |J - J^T| / largest |J|)");
    /* f against verify.c's virtual-work residuals at the same loads
       (eqs. 3.43-3.46 written independently of energy.c); with every load a
       follower, tsg_model_load_vector from q itself gives the same lv */
    tsg_model_load_vector(m, lambda, q, lv2);
    tsg_residual(m, lv2, q, fv, &scale);
    for (i = 0; i < NQ; i++) /* tsg_residual's base rows are forces times Lmax */
        ferr = fmax(ferr, fabs(fv[i] - f[i] * (i % 4 < 2 ? tsg_model_longest(m) : 1.0)));
    test_le(ferr / scale, 1e-12,
            "f = -dV/dq + Q(q) equals the virtual-work residuals of "
            "verify.c (relative to their scale)");
    tsg_problem_free(p);
}

/* Largest coordinate difference of two states (24 coordinates). */
static double qdiff(const double *a, const double *b)
{
    double d = 0;
    size_t i;
    for (i = 0; i < 24; i++)
        d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* problems/example3.json with its turning force made a true follower load
   ("follow": "continuous" added to its turning_force), read as a problem. */
static tsg_problem *example3_follower(void)
{
    return load_edited("problems/example3.json", "\"reference\": \"top\" }",
                       "\"reference\": \"top\", \"follow\": \"continuous\" }", "example3 follower");
}

static void follower_path(void)
{
    /* below the follower's limit point (about 0.468, below): a complete path
       to a quarter of Example 3's load (4 N per top), where the thesis' own
       first step ends */
    const double L = 0.25;
    tsg_problem *p = example3_follower();
    tsg_path_options po;
    tsg_path_result *r = NULL;
    const tsg_path_point *last;
    char msg[256] = "";
    double worst = 0, worst_ind = 0, d[4];
    size_t i, N[4] = { 4, 16, 64, 256 };
    const tsg_model *m;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_int((long)tsg_model_nfollower(m), 6, "example3 follower: six follower loads");
    tsg_path_options_default(&po);
    po.lambda_end = L;
    test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_OK,
             "example3 follower: the path reaches load factor %g (%s)", L,
             r ? tsg_path_message(r) : msg);
    if (!r) {
        tsg_problem_free(p);
        return;
    }
    test_int(tsg_path_conservative(r), 0,
             "example3 follower: the path says it is not "
             "conservative");
    for (i = 0; i < tsg_path_npoints(r); i++) {
        const tsg_path_point *pt = tsg_path_point_at(r, i);
        double lv[48], f[24], scale, fm = 0;
        size_t k;
        worst = fmax(worst, pt->residual_max / pt->residual_scale);
        /* independently: verify.c's residuals with the loads pointing from
           the point's own tops (tsg_model_load_vector with qref = q) */
        tsg_model_load_vector(m, pt->load_factor, pt->q, lv);
        tsg_residual(m, lv, pt->q, f, &scale);
        for (k = 0; k < 24; k++)
            if (k % 4 >= 2) /* the free coordinates: eps, beta */
                fm = fmax(fm, fabs(f[k]));
        worst_ind = fmax(worst_ind, fm / scale);
        if (!isnan(pt->pi) || !isnan(pt->min_eig))
            worst = HUGE_VAL; /* no Pi and no eigenvalue may be reported */
    }
    test_le(worst, tsg_problem_options_const(p)->ftol,
            "example3 follower: every point's "
            "relative residual within ftol (and no Pi or eigenvalue reported)");
    test_le(worst_ind, tsg_problem_options_const(p)->ftol,
            "example3 follower: the same "
            "from verify.c's residuals at each point's own load directions");
    last = tsg_path_point_at(r, tsg_path_npoints(r) - 1);
    test_abs(last->load_factor, L, 1e-12, "example3 follower: the path ends at %g", L);
    /* the thesis' stepwise turning load (problems/example3.json, direction
       from the previous step's tops), solved by tsg_solve in N steps, at its
       step N / 4 (load factor 1/4): it approaches the follower as the steps
       shrink; the direction lags one step, so the difference is O(1/N) */
    for (i = 0; i < 4; i++) {
        tsg_problem *ps = load("problems/example3.json");
        tsg_result *s = NULL;
        d[i] = NAN;
        if (ps && tsg_problem_set_steps(ps, N[i]) == TSG_OK &&
            tsg_solve(ps, &s, NULL, 0) == TSG_OK && tsg_result_nsteps(s) > N[i] / 4) {
            const tsg_step *st = tsg_result_step(s, N[i] / 4);
            if (fabs(st->load_factor - L) < 1e-15)
                d[i] = qdiff(st->q, last->q);
        }
        tsg_result_free(s);
        tsg_problem_free(ps);
        printf("# example3 at load factor %g: %3zu steps, largest angle difference from the "
               "follower %.6g rad, times N %.6g\n",
               L, N[i], d[i], d[i] * (double)N[i]);
    }
    for (i = 1; i < 4; i++)
        test_rel(d[i] * (double)N[i], d[i - 1] * (double)N[i - 1], 0.1,
                 "example3: N x difference steady from %zu to %zu steps (first order in 1/N)",
                 N[i - 1], N[i]);
    test_le(d[3], d[0] / 32,
            "example3: 64 times the steps bring the stepwise state more "
            "than 32 times closer to the follower (rad)");
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

/* J v = 0 at event e (state e->q, load factor e->load_factor, vector
   e->eigvec) by differences of the residuals along v, not the analytic
   Jacobian, on the free coordinates (eps, beta; Example 3's bases are
   fixed): |f(q + h v) - f(q - h v)| / (2 h) against the largest
   |df_i/dq_k|; h = 1e-6 leaves truncation and round-off near 1e-10 of it. */
static void check_null_vector(const tsg_model *m, const double *q0, const tsg_event *e,
                              const char *label)
{
    double qp[24], qm[24], lv[48], fp[24], fm[24], f0[24], jv = 0, fs = 0, h = 1e-6;
    size_t k, i;
    for (k = 0; k < 24; k++)
        qp[k] = e->q[k] + h * e->eigvec[k], qm[k] = e->q[k] - h * e->eigvec[k];
    tsg_follower_residual(m, e->load_factor, q0, qp, lv, fp, NULL);
    tsg_follower_residual(m, e->load_factor, q0, qm, lv, fm, NULL);
    tsg_follower_residual(m, e->load_factor, q0, e->q, lv, f0, NULL);
    for (k = 0; k < 24; k++) {
        double qq[24], g[24];
        if (k % 4 < 2)
            continue;
        jv = fmax(jv, fabs(fp[k] - fm[k]) / (2 * h));
        memcpy(qq, e->q, sizeof qq);
        qq[k] += h;
        tsg_follower_residual(m, e->load_factor, q0, qq, lv, g, NULL);
        for (i = 0; i < 24; i++)
            if (i % 4 >= 2)
                fs = fmax(fs, fabs(g[i] - f0[i]) / h);
    }
    test_le(jv / fs, 1e-6,
            "%s: J v = 0 by differences of the residuals (|Jv| / largest "
            "|J_ik|)",
            label);
}

static void follower_fold(void)
{
    /* Example 3's follower load to the thesis' 16 N: the load factor turns
       back first -- a limit point of the non-conservative load -- and the
       path stops there (no potential, nothing to snap to) */
    tsg_problem *p = example3_follower();
    tsg_path_options po;
    tsg_path_result *r = NULL;
    const tsg_event *e = NULL;
    char msg[256] = "";
    size_t i;
    if (!p)
        return;
    tsg_path_options_default(&po);
    test_int(tsg_path(p, &po, &r, msg, sizeof msg), TSG_ENOCONV,
             "example3 follower to 16 N: the path ends early (%s)", r ? tsg_path_message(r) : msg);
    for (i = 0; r && i < tsg_path_nevents(r); i++)
        if (tsg_path_event(r, i)->kind == TSG_EVENT_FOLD)
            e = tsg_path_event(r, i);
    test_int(e != NULL, 1, "example3 follower: a fold is reported");
    if (e) {
        const tsg_model *m = tsg_problem_model_const(p);
        const double *q0 = tsg_path_point_at(r, 0)->q;
        const tsg_path_point *a = tsg_path_point_at(r, e->point);
        const tsg_path_point *b = tsg_path_point_at(r, e->point + 1);
        test_int(e->located, 1, "example3 follower fold: located");
        test_le(e->load_factor, 1.0, "example3 follower fold: before the thesis' 16 N ...");
        test_le(fmax(a->load_factor, b->load_factor), e->load_factor,
                "... above the points on either side (the load factor turns back)");
        test_le(fabs(e->value), 1e-8,
                "example3 follower fold: the tangent's load component "
                "is zero there");
        check_null_vector(m, q0, e, "example3 follower fold");
        test_int(e->snap, 0, "example3 follower fold: no snap-through without a potential");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void follower_bifurcation(void)
{
    /* with steps of at most 0.05 the tangent stiffness is seen to turn
       singular with the load still rising, just before the fold: a
       bifurcation of the non-conservative problem */
    tsg_problem *p = example3_follower();
    tsg_path_options po;
    tsg_path_result *r = NULL;
    const tsg_event *e = NULL, *fold = NULL;
    char msg[256] = "";
    size_t i;
    if (!p)
        return;
    tsg_path_options_default(&po);
    po.h_max = 0.05;
    tsg_path(p, &po, &r, msg, sizeof msg);
    for (i = 0; r && i < tsg_path_nevents(r); i++) {
        if (tsg_path_event(r, i)->kind == TSG_EVENT_BIFURCATION && !e)
            e = tsg_path_event(r, i);
        if (tsg_path_event(r, i)->kind == TSG_EVENT_FOLD && !fold)
            fold = tsg_path_event(r, i);
    }
    test_int(e != NULL, 1, "example3 follower, h_max 0.05: a bifurcation is reported");
    if (e) {
        test_int(e->located, 1, "example3 follower bifurcation: located");
        test_le(fabs(e->value), 1e-8,
                "example3 follower bifurcation: the scaled determinant "
                "is zero there");
        test_int(e->det_sign_before * e->det_sign_after, -1,
                 "example3 follower bifurcation: "
                 "det of the tangent stiffness changes sign");
        if (fold)
            test_le(e->load_factor, fold->load_factor,
                    "example3 follower bifurcation: below "
                    "the fold");
        check_null_vector(tsg_problem_model_const(p), tsg_path_point_at(r, 0)->q, e,
                          "example3 follower bifurcation");
    }
    tsg_path_result_free(r);
    tsg_problem_free(p);
}

static void refusals(void)
{
    tsg_model *m = NULL;
    tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1, 80 };
    tsg_load l;
    memset(&l, 0, sizeof l);
    l.kind = TSG_LOAD_DEAD, l.at = 100, l.force[2] = -10, l.follow = TSG_FOLLOW_CONTINUOUS;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return;
    test_int(tsg_model_add_load(m, &l), TSG_EINVAL, "a dead load cannot follow");
    l.kind = TSG_LOAD_TURNING, l.follow = (tsg_follow)7;
    test_int(tsg_model_add_load(m, &l), TSG_EINVAL, "an unknown follow is refused");
    tsg_model_free(m);
}

int main(void)
{
    jacobian_fd();
    follower_path();
    follower_fold();
    follower_bifurcation();
    refusals();
    return test_summary("follower");
}
