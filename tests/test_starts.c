/* SPDX-License-Identifier: MIT */
/* The starts: Yin's unloaded prism (the start of the path) on a seeded
   corpus of random prisms in five unit systems, against an independent
   solve of eqs. 3.16-3.18; and the start of each load step (the predictor),
   on random prisms where an extrapolated start once led Newton to another
   branch, against the branch followed in steps twenty times smaller. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"
#include "tsg.h"

/* ------------------------------------------------- an independent Yin */

/* The anti-prism of radii R_B, R_T built point by point (eqs. 3.20-3.21
   with errata 1-2): base E_1, E_2 and top A_1, the height H from the strut
   length (H^2 into *h2), and the lateral tie A_1 E_2's length. */
static double lateral_length(const tsg_prism *pr, double RB, double RT, double *h2)
{
    const double g = 2 * M_PI / (double)pr->n, al = M_PI / 2 - M_PI / (double)pr->n;
    const double E1[2] = { RB, 0 }, E2[2] = { RB * cos(g), RB * sin(g) };
    const double A1[2] = { RT * cos(g + al), RT * sin(g + al) };
    double dx = A1[0] - E1[0], dy = A1[1] - E1[1], H2;
    H2 = pr->strut_length * pr->strut_length - dx * dx - dy * dy;
    *h2 = H2;
    dx = A1[0] - E2[0], dy = A1[1] - E2[1];
    return sqrt(dx * dx + dy * dy + (H2 > 0 ? H2 : 0));
}

/* With the top ties at R_T >= R_T0, the bottom radius that balances them
   through eq. 3.17 and 3.16 together (kB (R_B - R_B0) R_B = kT (R_T -
   R_T0) R_T, the lateral tension eliminated), and what is left of eq.
   3.16: kL (1 - L0 / L) R_B - 2 kT (R_T - R_T0) sin(gamma/2), with L
   measured on the prism itself. */
static double residual_at(const tsg_prism *pr, double RT, double *RB_out, double *h2)
{
    const double sg = sin(M_PI / (double)pr->n);
    const double RT0 = pr->free_top / (2 * sg), RB0 = pr->free_bottom / (2 * sg);
    const double c = pr->k_top / pr->k_bottom * RT * (RT - RT0);
    const double RB = 0.5 * (RB0 + sqrt(RB0 * RB0 + 4 * c));
    const double L = lateral_length(pr, RB, RT, h2);
    *RB_out = RB;
    return pr->k_lateral * (1 - pr->free_lateral / L) * RB - 2 * pr->k_top * (RT - RT0) * sg;
}

/* Yin's prism with every tie in tension by a dense scan in R_T from R_T0
   to where the tops reach the floor, then bisection of the first sign
   change: returns the number of sign changes found (0: none), the first
   root's radii and height in y[0..3] (R_B, R_T, L, H). */
static int reference_yin(const tsg_prism *pr, double y[4])
{
    const int nscan = 4000;
    const double sg = sin(M_PI / (double)pr->n), RT0 = pr->free_top / (2 * sg);
    double lo = RT0 > 0 ? RT0 : 1e-12 * pr->strut_length, hi = lo, RB, h2, f0, fa, a, b;
    int k, roots = 0;
    /* the top radius where H^2 reaches 0: the end of the admissible range */
    residual_at(pr, lo, &RB, &h2);
    if (!(h2 > 0))
        return 0;
    do {
        hi = 2 * hi + pr->strut_length * 1e-3;
        residual_at(pr, hi, &RB, &h2);
    } while (h2 > 0);
    for (k = 0; k < 200; k++) {
        double mid = 0.5 * (lo + hi);
        residual_at(pr, mid, &RB, &h2);
        if (h2 > 0)
            lo = mid;
        else
            hi = mid;
    }
    hi = lo;
    lo = RT0 > 0 ? RT0 : 1e-12 * pr->strut_length;
    f0 = residual_at(pr, lo, &RB, &h2);
    a = lo, fa = f0, b = lo;
    for (k = 1; k <= nscan; k++) {
        double x = lo + (hi - lo) * k / nscan, fx = residual_at(pr, x, &RB, &h2);
        if ((fx > 0) != (fa > 0) || fx == 0) {
            if (roots++ == 0)
                b = x;
            else
                break;
            if (roots == 1)
                a = x - (hi - lo) / nscan;
        }
        fa = fx;
    }
    if (!roots && f0 != 0)
        return 0;
    if (f0 == 0) {
        b = a = lo, roots = roots ? roots : 1;
    } else {
        double fl = residual_at(pr, a, &RB, &h2);
        for (k = 0; k < 200; k++) {
            double mid = 0.5 * (a + b), fm = residual_at(pr, mid, &RB, &h2);
            if ((fm > 0) == (fl > 0))
                a = mid, fl = fm;
            else
                b = mid;
        }
    }
    y[1] = 0.5 * (a + b);
    residual_at(pr, y[1], &y[0], &h2);
    y[2] = lateral_length(pr, y[0], y[1], &h2);
    y[3] = sqrt(h2);
    return roots;
}

/* Random prisms in the range of the issue's corpus: 3 to 8 struts of
   length 50 to 150, stiffnesses 0.1 to 1, free lengths a fraction of the
   strut. */
static void random_prism(tsg_prism *pr)
{
    pr->n = 3 + (size_t)(urand() * 6);
    pr->strut_length = 50 + 100 * urand();
    pr->k_top = 0.1 + 0.9 * urand(), pr->free_top = (0.1 + 0.5 * urand()) * pr->strut_length;
    pr->k_bottom = 0.1 + 0.9 * urand(), pr->free_bottom = (0.1 + 0.5 * urand()) * pr->strut_length;
    pr->k_lateral = 0.1 + 0.9 * urand(),
    pr->free_lateral = (0.3 + 0.7 * urand()) * pr->strut_length;
}

/* The prism with lengths times s and forces times f (stiffnesses f / s). */
static tsg_prism scaled(const tsg_prism *pr, double s, double f)
{
    tsg_prism q = *pr;
    q.strut_length *= s;
    q.free_top *= s, q.free_bottom *= s, q.free_lateral *= s;
    q.k_top *= f / s, q.k_bottom *= f / s, q.k_lateral *= f / s;
    return q;
}

/* Whether the unloaded prism is an equilibrium by the tool's own test:
   state 0 of a solve with no load "converged" (its residual within ftol of
   its scale, every coordinate free). */
static int start_converged(const tsg_prism *pr, double *rel)
{
    tsg_model *m = NULL;
    tsg_problem *p;
    tsg_result *r = NULL;
    int ok = 0;
    *rel = NAN;
    if (tsg_model_from_prism(pr, &m) != TSG_OK)
        return 0;
    p = tsg_problem_alloc(m);
    tsg_problem_set_steps(p, 1);
    if (tsg_solve(p, &r, NULL, 0) == TSG_OK || r) {
        const tsg_step *s = tsg_result_step(r, 0);
        *rel = s->residual_max / s->residual_scale;
        ok = s->converged;
    }
    tsg_result_free(r);
    tsg_problem_free(p);
    return ok;
}

static void yin_corpus(void)
{
    /* five unit systems (s, f): the corpus' own, metres and kilonewtons of
       a mm-N problem, micrometres, and the extremes 1e-6, 1e6 */
    static const double units[5][2] = {
        { 1, 1 }, { 1e-3, 1e-3 }, { 1e3, 1 }, { 1e-6, 1 }, { 1e6, 1e3 }
    };
    const size_t nprisms = 140;
    size_t i, u, exist = 0, found = 0, missed = 0, false_found = 0, off = 0, unconverged = 0;
    size_t multiple = 0, no_reason = 0;
    double worst = 0, worst_res = 0;
    tsg_options o;
    tsg_options_default(&o);
    for (i = 0; i < nprisms; i++) {
        tsg_prism base;
        double ref[4];
        int roots;
        random_prism(&base);
        roots = reference_yin(&base, ref);
        exist += roots > 0;
        multiple += roots > 1;
        for (u = 0; u < 5; u++) {
            const double s = units[u][0], f = units[u][1];
            tsg_prism pr = scaled(&base, s, f);
            double *q = malloc(4 * pr.n * sizeof *q), y[4], rel;
            char why[400] = "";
            tsg_status st = tsg_yin_explain(&pr, &o, q, y, why, sizeof why);
            if (st == TSG_OK && roots) {
                size_t k;
                double d = 0;
                found++;
                for (k = 0; k < 4; k++)
                    d = fmax(d, fabs(y[k] / s - ref[k]) / base.strut_length);
                worst = fmax(worst, d);
                /* the reference's bisection leaves 1e-12 of a strut */
                if (d > 1e-9) {
                    off++;
                    printf("# prism %zu (x%g, x%g): R_B %.12g R_T %.12g against the reference's "
                           "%.12g %.12g\n",
                           i, s, f, y[0] / s, y[1] / s, ref[0], ref[1]);
                }
                if (!start_converged(&pr, &rel)) {
                    unconverged++;
                    printf("# prism %zu (x%g, x%g): the unloaded state fails the convergence "
                           "test (relative residual %.3g)\n",
                           i, s, f, rel);
                }
                worst_res = fmax(worst_res, rel);
            } else if (st == TSG_OK) {
                false_found++;
                printf("# prism %zu (x%g, x%g): Yin's state found where the reference finds "
                       "none\n",
                       i, s, f);
            } else if (roots) {
                missed++;
                printf("# prism %zu (x%g, x%g): no state found (%s) where the reference finds R_B "
                       "%.6g R_T %.6g\n",
                       i, s, f, why, ref[0] * s, ref[1] * s);
            } else if (!why[0] || st != TSG_EDOMAIN) {
                no_reason++;
            }
            free(q);
        }
    }
    printf("# Yin corpus: %zu prisms, %zu with an unloaded tensegrity state (reference), "
           "found in %zu of %zu runs over 5 unit systems\n",
           nprisms, exist, found, 5 * exist);
    test_le(10, (double)exist,
            "Yin corpus: prisms with an unloaded state (%zu of %zu: the "
            "corpus has both kinds)",
            exist, nprisms);
    test_le(10, (double)(nprisms - exist), "Yin corpus: prisms without one");
    test_int((long)multiple, 0,
             "Yin corpus: the reference's scan meets at most one root "
             "(eqs. 3.16-3.18 reduce to one decreasing function)");
    test_int((long)missed, 0, "Yin corpus: found wherever the reference finds a state");
    test_int((long)false_found, 0, "Yin corpus: found nowhere else");
    test_int((long)no_reason, 0, "Yin corpus: every refusal says why (TSG_EDOMAIN)");
    test_le(worst, 1e-9,
            "Yin corpus: R_B, R_T, L, H against the reference's (relative to the "
            "strut; %zu off)",
            off);
    test_int((long)unconverged, 0,
             "Yin corpus: every unloaded state passes the tool's "
             "convergence test at state 0 (ftol 1e-12; worst %.3g)",
             worst_res);
}

/* The issue's prism: an unloaded state exists with R_B about 40.33 and R_T
   about 46.91 (an independent solve, printed to four digits). */
static void yin_issue_example(void)
{
    tsg_prism pr = { 4, 95.42, 0.2262, 23.942, 0.4514, 32.312, 0.8681, 44.482 };
    double q[16], y[4], ref[4];
    tsg_options o;
    tsg_options_default(&o);
    test_int(tsg_yin(&pr, &o, q, y), TSG_OK, "issue prism: Yin's state found");
    test_abs(y[0], 40.33, 0.005, "issue prism: R_B (independent solve, 4 digits)");
    test_abs(y[1], 46.91, 0.005, "issue prism: R_T (independent solve, 4 digits)");
    test_int(reference_yin(&pr, ref), 1, "issue prism: the reference finds one root");
    test_rel(y[0], ref[0], 1e-11, "issue prism: R_B against the reference");
}

/* --------------------------------------------------- the predictor */

/* Prisms of a seeded random search (random prisms of 3 to 6 struts, a
   force on one top or on every top, bases pinned or free, 10 steps) on
   which the quadratic predictor's start once led Newton to a saddle off
   the branch that the previous equilibrium, and steps twenty times
   smaller, follow: at step 2 (0.15 and 0.33 strut lengths away), step 4
   (8.6e-4, a saddle of index 1 for another) and step 10 (0.18). */
static const struct {
    const char *text;
    size_t jump; /* the step where the start led to another branch */
} predictor_cases[] = {
    { "{\"prism\": {\"n\": 6, \"strut_length\": 131.63, \"top\": {\"k\": 0.9844, \"free_length\": "
      "45.988}, \"bottom\": {\"k\": 0.3561, \"free_length\": 70.293}, \"lateral\": {\"k\": 0.1592, "
      "\"free_length\": 101.509}}, \"steps\": 10, \"start\": \"unloaded\", \"loads\": [{\"strut\": "
      "\"all\", \"force\": [0, 0, -3.514], \"at\": 131.63}]}",
      2 },
    { "{\"prism\": {\"n\": 3, \"strut_length\": 72.25, \"top\": {\"k\": 0.2108, \"free_length\": "
      "10.821}, \"bottom\": {\"k\": 0.4704, \"free_length\": 32.042}, \"lateral\": {\"k\": 0.4649, "
      "\"free_length\": 38.082}}, \"steps\": 10, \"start\": \"unloaded\", \"loads\": [{\"strut\": "
      "\"all\", \"force\": [0, 0, -12.283], \"at\": 72.25}]}",
      4 },
    { "{\"prism\": {\"n\": 4, \"strut_length\": 73.12, \"top\": {\"k\": 0.9082, \"free_length\": "
      "22.135}, \"bottom\": {\"k\": 0.5573, \"free_length\": 17.84}, \"lateral\": {\"k\": 0.1272, "
      "\"free_length\": 25.852}}, \"steps\": 10, \"start\": \"unloaded\", \"loads\": [{\"strut\": "
      "1, "
      "\"force\": [10.293, -9.723, -0.198], \"at\": 73.12}], \"fixed\": [{\"strut\": \"all\", "
      "\"coords\": [\"a\", \"b\"]}]}",
      2 },
    { "{\"prism\": {\"n\": 6, \"strut_length\": 95.39, \"top\": {\"k\": 0.5114, \"free_length\": "
      "31.527}, \"bottom\": {\"k\": 0.3567, \"free_length\": 21.617}, \"lateral\": {\"k\": 0.9355, "
      "\"free_length\": 71.198}}, \"steps\": 10, \"start\": \"unloaded\", \"loads\": [{\"strut\": "
      "1, "
      "\"force\": [4.234, -13.994, -12.613], \"at\": 95.39}], \"fixed\": [{\"strut\": \"all\", "
      "\"coords\": [\"a\", \"b\"]}]}",
      10 },
};

/* Steps of the reference per step of the problem. */
#define FINE 20

/* The problem of text solved with predictor pred in `steps` steps; *pp
   receives the problem, which the result borrows (NULL if unreadable). */
static tsg_result *solve_text(const char *text, tsg_predictor pred, size_t steps, tsg_problem **pp)
{
    tsg_result *r = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    *pp = NULL;
    if (tsg_read_problem_string(text, strlen(text), "predictor case", pp, err, sizeof err) !=
        TSG_OK)
        return NULL;
    tsg_problem_options(*pp)->predictor = pred;
    tsg_problem_options(*pp)->output |= TSG_OUTPUT_STEPS;
    tsg_problem_set_steps(*pp, steps);
    tsg_solve(*pp, &r, NULL, 0);
    return r;
}

static void predictor_branches(void)
{
    size_t c;
    for (c = 0; c < sizeof predictor_cases / sizeof predictor_cases[0]; c++) {
        tsg_problem *pa, *pr;
        tsg_result *a = solve_text(predictor_cases[c].text, TSG_PREDICT_QUADRATIC, 10, &pa);
        tsg_result *ref = solve_text(predictor_cases[c].text, TSG_PREDICT_NONE, 10 * FINE, &pr);
        size_t k, i, n, bad_class = 0, last = 0;
        double d = 0, ls;
        if (!a || !ref) {
            test_int(0, 1, "predictor case %zu: solved", c + 1);
            tsg_result_free(a);
            tsg_result_free(ref);
            tsg_problem_free(pa);
            tsg_problem_free(pr);
            continue;
        }
        n = tsg_model_nstruts(tsg_result_model(a));
        ls = tsg_model_longest(tsg_result_model(a));
        for (k = 0; k < tsg_result_nsteps(a) && FINE * k < tsg_result_nsteps(ref); k++) {
            const tsg_step *sa = tsg_result_step(a, k), *sr = tsg_result_step(ref, FINE * k);
            if (!sa->converged || !sr->converged)
                break;
            last = k;
            for (i = 0; i < 3 * n; i++)
                d = fmax(d, fmax(fabs(sa->E[i] - sr->E[i]), fabs(sa->A[i] - sr->A[i])) / ls);
            bad_class += sa->stab_class != sr->stab_class || sa->stab_index != sr->stab_index;
        }
        /* the first two turn back before the last step (a fold: neither
           converges beyond it) */
        test_le((double)predictor_cases[c].jump, (double)last,
                "predictor case %zu: both "
                "converge up to step %zu, where the start once led off the branch, or beyond "
                "(to step %zu)",
                c + 1, predictor_cases[c].jump, last);
        /* both converged to ftol; the same equilibrium agrees to 1e-10 of a
           strut here, a branch jump is 1e-3 or more */
        test_le(d, 1e-6,
                "predictor case %zu: the default predictor's states are those of the "
                "branch followed in %d times smaller steps (bases and tops / strut)",
                c + 1, FINE);
        test_int((long)bad_class, 0, "predictor case %zu: with the same class and index", c + 1);
        tsg_result_free(a);
        tsg_result_free(ref);
        tsg_problem_free(pa);
        tsg_problem_free(pr);
    }
}

int main(void)
{
    test_seed(0x9e3779b97f4a7c15ull);
    yin_issue_example();
    yin_corpus();
    predictor_branches();
    return test_summary("starts");
}
