/* SPDX-License-Identifier: MIT */
/* Benchmark (not a test): run time against error of every backend over a
   sweep of tolerances (docs/benchmarks.md).

   Problems: the thesis' Section 2.5 and Examples 1-3 (the files in
   problems/) and the anti-prisms of n = 6, 12 and 24 struts built from
   Example 1's (Table 4.1): its struts and lateral ties, its top and bottom
   ties with free lengths scaled by sin(pi/n) / sin(pi/3) (the rings of free
   length keep Example 1's radii), and PRISM_LOAD down at every top in 10
   steps.  Example 1's own 10 N folds these prisms before full load, and
   Yin's equations have no solution for them from n = 16 on (docs/benchmarks.md).

   Reference: Newton with the eigenvalues and the smallest ftol of
   REF_FTOL[] (round-off) at which it converges at every step; its final
   residual is checked against what it claims (stderr).

   Sweep: Newton with ftol = 1e-2 ... 1e-14; every minimiser with opt_tol =
   1e-2 ... 1e-14, the Newton polish on and off.  kkt_tol is set to 0.999 so that
   the cross-check never stops a loose minimiser's path: the errors below
   measure what it reached.  Timed runs compute no eigenvalues (no "stability" in the output list).

   Per setting: the median in-process time of tsg_solve() (the whole load path
   with the verification of every state; for a minimiser it includes the
   Newton path tsg_solve() runs to compare with) over up to REPS runs, fewer
   when they take longer than BUDGET seconds in all (at least MIN_REPS), and
   the errors of the final state:
     rel_distance  largest difference of a base or top coordinate from the
                   reference's, over the longest strut, after the planar rigid
                   motion that best aligns the two (least squares, only for
                   the rigid motions the problem has);
     rel_residual  residual_max / residual_scale of the final state.
   A final state more than DIFFERENT_DISTANCE (relative) from the reference
   whose relative residual is below DIFFERENT_RESIDUAL, or any final state
   more than FAR_DISTANCE from it, is a different equilibrium (or on its way
   to one): reported as "different", not as an error.  "stopped": the path
   did not reach full load; "refused": tsg_solve() returned no result.

   Usage: bench_pareto [REPS [METHOD]]  (CSV on stdout, the references on
   stderr); with METHOD (a minimiser's name, e.g. ipopt) Newton's sweep and
   that minimiser's alone. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tsg.h"
#include "bench_util.h"

static const double REF_FTOL[] = { 1e-14, 2e-14, 5e-14, 1e-13 };
#define MIN_REPS 3
#define BUDGET 1.0
#define DIFFERENT_DISTANCE 1e-3
#define DIFFERENT_RESIDUAL 1e-6
#define FAR_DISTANCE 0.1
#define NTOL 13        /* 1e-2 ... 1e-14 */
#define PRISM_LOAD 0.3 /* N at every top of the larger prisms */

static const char *const files[] = { "problems/section2_5.json", "problems/example1.json",
                                     "problems/example2.json", "problems/example3.json" };
static const size_t prism_n[] = { 6, 12, 24 };

/* Example 1's anti-prism (Table 4.1) with n struts, the rings scaled, and
   PRISM_LOAD at every top. */
static tsg_problem *prism_problem(size_t n)
{
    const double pi = 3.14159265358979323846, ring = sin(pi / (double)n) / sin(pi / 3);
    tsg_prism pr = { n, 100, 0.5, 35 * ring, 0.3, 52 * ring, 1, 80 };
    tsg_load load;
    tsg_model *m = NULL;
    tsg_problem *p;
    size_t j;
    if (tsg_model_from_prism(&pr, &m) != TSG_OK)
        return NULL;
    memset(&load, 0, sizeof load);
    load.kind = TSG_LOAD_DEAD;
    load.force[2] = -PRISM_LOAD;
    load.at = 100;
    for (j = 0; j < n; j++) {
        load.strut = j;
        if (tsg_model_add_load(m, &load) != TSG_OK) {
            tsg_model_free(m);
            return NULL;
        }
    }
    p = tsg_problem_alloc(m);
    if (p && tsg_problem_set_steps(p, 10) != TSG_OK) {
        tsg_problem_free(p);
        return NULL;
    }
    return p;
}

static tsg_problem *read_file(const char *path)
{
    FILE *f = fopen(path, "r");
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    if (!f)
        return NULL;
    if (tsg_read_problem(f, path, &p, err, sizeof err) != TSG_OK) {
        fprintf(stderr, "bench_pareto: %s\n", err);
        p = NULL;
    }
    fclose(f);
    return p;
}

/* Largest coordinate difference of the bases and tops of s from those of
   ref, after the planar rigid motion in `mask` (bit 0 x, bit 1 y, bit 2
   rotation about z) that best aligns s's points with ref's in least
   squares. */
static double distance(const tsg_step *s, const tsg_step *ref, size_t n, unsigned mask)
{
    const double *P[2] = { s->E, s->A }, *Q[2] = { ref->E, ref->A };
    double cp[2] = { 0, 0 }, cq[2] = { 0, 0 }, sc = 0, ss = 0, c = 1, sn = 0, d = 0;
    size_t j, e;
    if (mask) {
        for (e = 0; e < 2; e++)
            for (j = 0; j < n; j++) {
                cp[0] += P[e][3 * j] / (2.0 * (double)n);
                cp[1] += P[e][3 * j + 1] / (2.0 * (double)n);
                cq[0] += Q[e][3 * j] / (2.0 * (double)n);
                cq[1] += Q[e][3 * j + 1] / (2.0 * (double)n);
            }
        if (!(mask & 1u))
            cq[0] = cp[0];
        if (!(mask & 2u))
            cq[1] = cp[1];
    }
    if (mask & 4u) {
        for (e = 0; e < 2; e++)
            for (j = 0; j < n; j++) {
                double px = P[e][3 * j] - cp[0], py = P[e][3 * j + 1] - cp[1];
                double qx = Q[e][3 * j] - cq[0], qy = Q[e][3 * j + 1] - cq[1];
                sc += px * qx + py * qy;
                ss += px * qy - py * qx;
            }
        if (sc != 0 || ss != 0) {
            double th = atan2(ss, sc);
            c = cos(th), sn = sin(th);
        }
    }
    for (e = 0; e < 2; e++)
        for (j = 0; j < n; j++) {
            double px = P[e][3 * j] - cp[0], py = P[e][3 * j + 1] - cp[1];
            double x = c * px - sn * py + cq[0], y = sn * px + c * py + cq[1];
            d = fmax(d, fmax(fabs(x - Q[e][3 * j]), fabs(y - Q[e][3 * j + 1])));
            d = fmax(d, fabs(P[e][3 * j + 2] - Q[e][3 * j + 2]));
        }
    return d;
}

/* The reference: Newton with the eigenvalues at the first ftol of REF_FTOL[]
   at which it converges, or NULL.  Checks the residual it claims and prints
   it on stderr. */
static tsg_result *reference(tsg_problem *p, const char *name)
{
    tsg_options *o = tsg_problem_options(p), saved = *o;
    tsg_result *r = NULL;
    tsg_status st = TSG_OK;
    size_t k;
    o->method = TSG_METHOD_NEWTON;
    o->constraints = 0;
    o->output |= TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES;
    for (k = 0; k < sizeof REF_FTOL / sizeof REF_FTOL[0]; k++) {
        const tsg_step *s;
        double res;
        o->ftol = REF_FTOL[k];
        tsg_result_free(r);
        r = NULL;
        st = tsg_solve(p, &r, NULL, 0);
        if (!r) {
            fprintf(stderr, "# %s: reference: tsg_solve refused (%s)\n", name, tsg_strerror(st));
            break;
        }
        s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        res = s->residual_max / s->residual_scale;
        fprintf(stderr,
                "# %s: reference Newton ftol %.0e: %s at load factor %g, relative residual "
                "%.2e (%s the claimed %.0e), %s index %zu, %zu rigid modes\n",
                name, o->ftol, st == TSG_OK ? "converged" : "NOT converged", s->load_factor, res,
                res <= o->ftol ? "within" : "ABOVE", o->ftol, tsg_stab_class_name(s->stab_class),
                s->stab_index, s->rigid_modes);
        if (st == TSG_OK && res <= o->ftol)
            break;
    }
    *o = saved;
    if (st != TSG_OK) {
        tsg_result_free(r);
        return NULL;
    }
    return r;
}

/* Times the problem with its current options (up to reps runs) and prints
   one CSV row. */
static void run(tsg_problem *p, const char *name, const tsg_result *ref, int reps, double *t,
                double *ts, int polish, double tol)
{
    const tsg_options *o = tsg_problem_options_const(p);
    const tsg_model *m = tsg_problem_model_const(p);
    tsg_result *r = NULL;
    tsg_status st = TSG_OK;
    const tsg_step *s, *b = tsg_result_step(ref, tsg_result_nsteps(ref) - 1);
    double t_all = 0, dist = NAN, res = NAN;
    const char *what;
    char msg[256] = "";
    int i;
    for (i = 0; i < reps && (i < MIN_REPS || t_all < BUDGET); i++) {
        double t0 = now(), solve_s = 0;
        tsg_result_free(r);
        r = NULL;
        st = tsg_solve(p, &r, msg, sizeof msg);
        t[i] = now() - t0;
        t_all += t[i];
        if (r) /* a refused problem has no result (and no timing) */
            tsg_result_timing(r, &solve_s, NULL);
        ts[i] = solve_s;
    }
    reps = i;
    if (!r) {
        what = "refused";
        fprintf(stderr, "# %s: %s refused: %s\n", name, tsg_method_name(o->method), msg);
    } else {
        s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        res = s->residual_max / s->residual_scale;
        if (s->load_factor != b->load_factor) {
            what = "stopped";
        } else {
            dist = distance(s, b, tsg_model_nstruts(m), tsg_result_rigid_mask(ref)) /
                   tsg_model_longest(m);
            what = (dist > DIFFERENT_DISTANCE && res < DIFFERENT_RESIDUAL) || dist > FAR_DISTANCE
                       ? "different"
                   : st == TSG_OK ? "same"
                                  : "not converged";
        }
    }
    printf("%s,%zu,%s,%d,%.0e,%d,%s,%.6g,%.6g,%.3e,%.3e\n", name, tsg_model_nstruts(m),
           tsg_method_name(o->method), polish, tol, reps, what, 1e3 * median(t, reps),
           1e3 * median(ts, reps), dist, res);
    fflush(stdout);
    tsg_result_free(r);
}

/* The one minimiser to sweep (bench_pareto's METHOD), or every one. */
static int only_one;
static tsg_method only_method;

static void bench(tsg_problem *p, const char *name, int reps, double *t, double *ts)
{
    static const tsg_method minimisers[] = { TSG_METHOD_SLSQP, TSG_METHOD_MMA, TSG_METHOD_CCSAQ,
                                             TSG_METHOD_LBFGS, TSG_METHOD_IPOPT };
    tsg_options *o = tsg_problem_options(p), saved = *o;
    tsg_result *ref = reference(p, name);
    size_t mi;
    int k, polish;
    if (!ref)
        return;
    o->output &= ~(unsigned)(TSG_OUTPUT_STABILITY | TSG_OUTPUT_EIGENVALUES);
    o->constraints = 0;
    o->method = TSG_METHOD_NEWTON;
    for (k = 0; k < NTOL; k++) {
        o->ftol = pow(10.0, -2 - k);
        run(p, name, ref, reps, t, ts, 0, o->ftol);
    }
    o->ftol = saved.ftol;
    o->kkt_tol = 0.999; /* the largest it takes (it must be < 1): never stops a path */
    for (mi = 0; mi < sizeof minimisers / sizeof minimisers[0]; mi++) {
        if (!tsg_method_available(minimisers[mi]) || (only_one && minimisers[mi] != only_method))
            continue;
        o->method = minimisers[mi];
        for (polish = 0; polish <= 1; polish++) {
            o->polish = polish;
            for (k = 0; k < NTOL; k++) {
                o->opt_tol = pow(10.0, -2 - k);
                run(p, name, ref, reps, t, ts, polish, o->opt_tol);
            }
        }
    }
    *o = saved;
    tsg_result_free(ref);
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 21;
    double *t, *ts;
    size_t i;
    if (reps < 1)
        reps = 1;
    if (argc > 2) {
        if (tsg_method_from_name(argv[2], &only_method) != TSG_OK) {
            fprintf(stderr, "bench_pareto: unknown method %s\n", argv[2]);
            return 2;
        }
        only_one = 1;
    }
    t = malloc((size_t)reps * sizeof *t);
    ts = malloc((size_t)reps * sizeof *ts);
    if (!t || !ts) {
        fprintf(stderr, "bench_pareto: out of memory\n");
        return 4;
    }
    printf("problem,struts,backend,polish,tol,reps,equilibrium,median_ms,median_solve_ms,"
           "rel_distance,rel_residual\n");
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        char name[64];
        tsg_problem *p = read_file(files[i]);
        const char *base = strrchr(files[i], '/');
        snprintf(name, sizeof name, "%s", base ? base + 1 : files[i]);
        name[strcspn(name, ".")] = '\0';
        if (!p) {
            fprintf(stderr, "bench_pareto: cannot read %s\n", files[i]);
            continue;
        }
        bench(p, name, reps, t, ts);
        tsg_problem_free(p);
    }
    for (i = 0; i < sizeof prism_n / sizeof prism_n[0]; i++) {
        char name[64];
        tsg_problem *p = prism_problem(prism_n[i]);
        snprintf(name, sizeof name, "prism%zu", prism_n[i]);
        if (!p) {
            fprintf(stderr, "bench_pareto: cannot build %s\n", name);
            continue;
        }
        bench(p, name, reps, t, ts);
        tsg_problem_free(p);
    }
    free(t);
    free(ts);
    return 0;
}
