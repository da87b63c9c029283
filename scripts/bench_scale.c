/* SPDX-License-Identifier: MIT */
/* Scaling in n of the Newton backends (docs/scaling.md): Example 1's prism
   with n struts (rings scaled so that Yin's unloaded prism exists for every
   n; see prism() below), 10 N down at every top in 10 load steps from Yin's
   unloaded position, each step solved by the backend through the backend
   interface (src/solvers/backend.h) with the rigid-motion gauge and the default
   (secant) predictor of tsg_solve.

     bench_scale [--dense | --solve | --solve-core | --full | --contact] [--ftol X] N [REPEATS]

   Prints one line for this N: the median over REPEATS runs (default 1) of
   the time of the 10-step load path (wall clock and CPU) and of a Newton
   iteration (CPU), the iterations, the CPU time per strut per iteration, the largest residual over
   the path relative to its tolerance, and the peak resident memory of the
   process (peak_mb() of bench_util.h; run one process per N).  --dense uses the dense
   backend (src/solvers/newton.c) instead of the sparse one.  --solve times the
   whole tsg_solve() instead (Yin's prism, the 10 steps, the verification
   of every state with the output list of the default report: the class of
   every state from the sparse inertia, the last state in full -- wrench
   balance, reactions, the slack-event location -- but for the Pluecker
   coordinates and the contact check: this family keeps the ring radius of
   n = 3, so that every strut overlaps hundreds of others and the contact
   check is quadratic in n here, while in a prism whose radius grows with n
   it is not (include/tsg_contact.h)), and
   --solve-core the same with the core of the verification alone (output
   list empty), and --full with the default report's whole list, the
   contact check included.  The tsg_solve modes add two columns: the
   verification's share of tsg_solve's time (tsg_result_timing: the
   verification of every state over solving plus verifying, median over
   the repeats) and, for --full, the CPU time of one contact check of the
   last state (median of 5 after the repeats' solves).  --contact times the
   contact check alone at Yin's unloaded state (CPU, median over REPEATS)
   and prints the least strut and tie distances it found.  With BENCH_SCALE_DEBUG set in the environment, the
   tsg_solve modes also print each state and tsg_solve's own split between
   solving and verifying (tsg_result_timing) on standard error.

   The tolerance is ftol = 1e-9 (--ftol), not the default 1e-12: in this
   family the ring ties are 2 R sin(pi/n) long at a fixed radius R, so the
   round-off of the tie extensions, and with it the residual at an exact
   equilibrium, grows like n (measured at Yin's state: max |f| / fscale =
   4e-15 at n = 10, 8e-13 at 1000, 1.4e-11 at 10,000, 1.0e-10 at 100,000);
   1e-12 is out of reach of double precision above n ~ 2000. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "solvers/backend.h"
#include "tsg.h"

#define STEPS 10

/* Example 1's prism (problems/example1.json) with n struts: the free ring
   radii of n = 3 kept (ring free lengths times sin(pi/n)/sin(pi/3)) and the
   ring stiffnesses times sin(pi/3)/sin(pi/n), so that each node's radial
   pull in Yin's eqs. 3.16-3.17 is Example 1's; struts and lateral ties as
   in Example 1.  The load: 15 N down in all, 15/n N at every top (at n = 3
   half of Example 1's 10 N per top).  The prism softens as n grows (with
   10 N per top the path reaches a fold, a singular Hessian, near load
   factor 0.35 at n = 10 and n = 100), so the total rather than the load
   per strut is kept. */
#define TOTAL_LOAD 15.0

static tsg_model *prism(size_t n)
{
    const double s = sin(M_PI / 3) / sin(M_PI / (double)n);
    tsg_prism p = { n, 100, 0.5 * s, 35 / s, 0.3 * s, 52 / s, 1, 80 };
    tsg_model *m = NULL;
    size_t j;
    if (tsg_model_from_prism(&p, &m) != TSG_OK)
        return NULL;
    for (j = 0; j < n; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.force[2] = -TOTAL_LOAD / (double)n, l.at = 100;
        tsg_model_add_load(m, &l);
    }
    return m;
}

typedef struct {
    double path, alloc; /* seconds: the 10 steps; the workspace (analysis) */
    double path_cpu;    /* CPU seconds of the 10 steps */
    int iterations, converged;
    double worst;             /* largest max|f_i| / (ftol * scale) over the steps */
    double solve_s, verify_s; /* tsg_result_timing */
    double contact_cpu;       /* --full: one contact check of the last state */
    char reason[sizeof(((tsg_backend_info *)0)->reason) +
                32]; /* "step S: " and the backend's reason */
} run_result;

static int run(const tsg_backend *be, size_t n, double ftol, run_result *out)
{
    const size_t nq = TSG_QPS * n;
    tsg_model *m = prism(n);
    double *q = malloc(nq * sizeof *q), *lv = malloc(TSG_LV * n * sizeof *lv);
    double *T = malloc(3 * nq * sizeof *T), *f = malloc(nq * sizeof *f), t0, c0;
    double *qprev = malloc(nq * sizeof *qprev);
    unsigned char *active = malloc(nq);
    void *ws = NULL;
    tsg_options o;
    size_t s, i, j, gauge[3], ng = 0;
    unsigned mask = 0;
    int ok = 0;
    tsg_options_default(&o);
    o.ftol = ftol;
    memset(out, 0, sizeof *out);
    out->converged = 1;
    if (!m || !q || !lv || !T || !f || !qprev || !active ||
        tsg_yin(tsg_model_prism(m), &o, q, NULL))
        goto done;
    t0 = now();
    ws = be->alloc(m);
    out->alloc = now() - t0;
    if (!ws)
        goto done;
    t0 = now();
    c0 = cpu();
    for (s = 1; s <= STEPS; s++) {
        tsg_backend_info info;
        double scale, fmx = 0;
        unsigned rigid;
        memset(&info, 0, sizeof info);
        /* as tsg_solve (src/analysis/solve.c): the loads, the rigid motions they
           leave, a gauge for them, the active mask */
        tsg_model_load_vector(m, (double)s / STEPS, q, lv);
        rigid = tsg_rigid_modes(m, lv, o.sym_tol);
        if (s == 1 || rigid != mask) {
            mask = rigid;
            ng = tsg_rigid_gauge(m, q, rigid, T, gauge);
        }
        for (j = 0; j < n; j++)
            for (i = 0; i < TSG_QPS; i++)
                active[TSG_QPS * j + i] = !(tsg_model_fixed(m, j) & (1u << i));
        for (i = 0; i < ng; i++)
            active[gauge[i]] = 0;
        /* tsg_solve's default predictor (TSG_PREDICT_SECANT): from step 2
           on, q_s ~ 2 q_{s-1} - q_{s-2}, falling back to q_{s-1} */
        if (s >= 2) {
            tsg_status st;
            for (i = 0; i < nq; i++) {
                double d = q[i] - qprev[i];
                qprev[i] = q[i];
                q[i] += d;
            }
            st = be->solve(m, lv, active, &o, ws, q, &info);
            out->iterations += info.iterations;
            if (st != TSG_OK) {
                memcpy(q, qprev, nq * sizeof *q);
                st = be->solve(m, lv, active, &o, ws, q, &info);
                out->iterations += info.iterations;
            }
            if (st != TSG_OK && out->converged) {
                out->converged = 0;
                snprintf(out->reason, sizeof out->reason, "step %zu: %s", s, info.reason);
            }
        } else {
            memcpy(qprev, q, nq * sizeof *q);
            if (be->solve(m, lv, active, &o, ws, q, &info) != TSG_OK && out->converged) {
                out->converged = 0;
                snprintf(out->reason, sizeof out->reason, "step %zu: %s", s, info.reason);
            }
            out->iterations += info.iterations;
        }
        /* the residual by the independent code of tsg_residual (untimed) */
        {
            double t1 = now(), c1 = cpu();
            tsg_residual(m, lv, q, f, &scale);
            for (i = 0; i < nq; i++)
                if (active[i])
                    fmx = fmax(fmx, fabs(f[i]));
            out->worst = fmax(out->worst, fmx / (o.ftol * scale));
            t0 += now() - t1;
            c0 += cpu() - c1;
        }
    }
    out->path = now() - t0;
    out->path_cpu = cpu() - c0;
    ok = 1;
done:
    be->free(ws);
    tsg_model_free(m);
    free(q), free(lv), free(T), free(f), free(qprev), free(active);
    return ok;
}

/* The contact check alone at Yin's unloaded state of the prism: CPU
   seconds, median over reps, and what it found. */
static int run_contact(size_t n, int reps)
{
    tsg_model *m = prism(n);
    double *q = malloc(4 * n * sizeof *q), *t = malloc((size_t)reps * sizeof *t);
    tsg_options o;
    tsg_contact_report cr;
    int r, ok = 0;
    tsg_options_default(&o);
    if (m && q && t && !tsg_yin(tsg_model_prism(m), &o, q, NULL)) {
        for (r = 0; r < reps; r++) {
            double c0 = cpu();
            tsg_contact_check(m, q, o.contact_radius * tsg_model_longest(m), &cr);
            t[r] = cpu() - c0;
        }
        /* n repeats contact_ms (CPU) strut_distance pair tie_distance pair */
        printf("%8zu contact %3d %11.3f %.17g %zu %zu %.17g %zu %zu %8.1f\n", n, reps,
               1e3 * median(t, reps), cr.strut_distance, cr.strut_a, cr.strut_b, cr.tie_distance,
               cr.tie, cr.tie_strut, peak_mb());
        ok = 1;
    }
    tsg_model_free(m);
    free(q), free(t);
    return ok;
}

/* The whole tsg_solve() of the same prism with the output list `output`. */
static int run_solve(size_t n, double ftol, unsigned output, run_result *out)
{
    tsg_model *m = prism(n);
    tsg_problem *p = m ? tsg_problem_alloc(m) : NULL;
    tsg_result *r = NULL;
    double t0, c0;
    size_t s;
    memset(out, 0, sizeof *out);
    if (!p)
        return 0;
    tsg_problem_set_steps(p, STEPS);
    tsg_problem_options(p)->ftol = ftol;
    tsg_problem_options(p)->output = output;
    t0 = now();
    c0 = cpu();
    tsg_solve(p, &r, NULL, 0);
    out->path = now() - t0;
    out->path_cpu = cpu() - c0;
    if (!r) {
        tsg_problem_free(p);
        return 0;
    }
    out->converged = tsg_result_status(r) == TSG_OK;
    tsg_result_timing(r, &out->solve_s, &out->verify_s);
    if (getenv("BENCH_SCALE_DEBUG"))
        fprintf(stderr, "tsg_solve: solve %.3f s, verify %.3f s\n", out->solve_s, out->verify_s);
    if (output & TSG_OUTPUT_CONTACT) {
        /* the check of tsg_solve's verification (src/analysis/solve_verify.c)
           on the last state, alone */
        const tsg_step *last = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        double c[5];
        int k;
        tsg_contact_report cr;
        for (k = 0; k < 5; k++) {
            double c1 = cpu();
            tsg_contact_check(m, last->q,
                              tsg_problem_options(p)->contact_radius * tsg_model_longest(m), &cr);
            c[k] = cpu() - c1;
        }
        out->contact_cpu = median(c, 5);
    }
    if (!out->converged)
        snprintf(out->reason, sizeof out->reason, "%s", tsg_result_message(r));
    for (s = 1; s < tsg_result_nsteps(r); s++) {
        const tsg_step *st = tsg_result_step(r, s);
        if (getenv("BENCH_SCALE_DEBUG"))
            fprintf(stderr, "step %zu: %s its %d res %.3g scale %.3g class %s\n", s,
                    st->converged ? "ok" : "NO", st->iterations, st->residual_max,
                    st->residual_scale, tsg_stab_class_name(st->stab_class));
        out->iterations += st->iterations;
        out->worst = fmax(out->worst, st->residual_max / (ftol * st->residual_scale));
    }
    tsg_result_free(r);
    tsg_problem_free(p);
    return 1;
}

int main(int argc, char **argv)
{
    const tsg_backend *be = &tsg_backend_newton_sparse;
    const char *mode = NULL;
    unsigned output = 0;
    int a = 1, reps = 1, r;
    size_t n;
    double ftol = 1e-9, *path, *pcpu, *iter, *vshare, *ccpu, alloc = 0, worst = 0;
    run_result res;
    for (; a < argc && argv[a][0] == '-'; a++)
        if (!strcmp(argv[a], "--dense"))
            be = &tsg_backend_newton;
        else if (!strcmp(argv[a], "--solve"))
            mode = "solve",
            output = TSG_OUTPUT_ALL &
                     ~(unsigned)(TSG_OUTPUT_PLUCKER | TSG_OUTPUT_STEPS | TSG_OUTPUT_CONTACT);
        else if (!strcmp(argv[a], "--solve-core"))
            mode = "solve-core", output = 0;
        else if (!strcmp(argv[a], "--full"))
            mode = "full", output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_STEPS;
        else if (!strcmp(argv[a], "--contact"))
            mode = "contact";
        else if (!strcmp(argv[a], "--ftol") && a + 1 < argc &&
                 sscanf(argv[a + 1], "%lf", &ftol) == 1 && ftol > 0)
            a++;
        else
            break;
    if (a >= argc || sscanf(argv[a], "%zu", &n) != 1 || n < 3) {
        fprintf(stderr,
                "usage: bench_scale [--dense | --solve | --solve-core | --full | --contact] "
                "[--ftol X] N "
                "[REPEATS]  (N >= 3)\n");
        return 2;
    }
    if (a + 1 < argc)
        reps = atoi(argv[a + 1]);
    if (reps < 1)
        reps = 1;
    if (mode && !strcmp(mode, "contact"))
        return run_contact(n, reps) ? 0 : 1;
    path = malloc((size_t)reps * sizeof *path);
    iter = malloc((size_t)reps * sizeof *iter);
    pcpu = malloc((size_t)reps * sizeof *pcpu);
    vshare = malloc((size_t)reps * sizeof *vshare);
    ccpu = malloc((size_t)reps * sizeof *ccpu);
    if (!path || !iter || !pcpu || !vshare || !ccpu)
        return 2;
    for (r = 0; r < reps; r++) {
        if (mode ? !run_solve(n, ftol, output, &res) : !run(be, n, ftol, &res)) {
            fprintf(stderr, "bench_scale: n = %zu: set-up failed (Yin or memory)\n", n);
            return 1;
        }
        path[r] = res.path;
        pcpu[r] = res.path_cpu;
        iter[r] = res.path_cpu / (res.iterations ? res.iterations : 1);
        alloc = r ? fmin(alloc, res.alloc) : res.alloc;
        vshare[r] = res.verify_s / fmax(res.solve_s + res.verify_s, 1e-300);
        ccpu[r] = res.contact_cpu;
        worst = fmax(worst, res.worst);
        if (!res.converged)
            fprintf(stderr, "bench_scale: n = %zu: not converged: %s\n", n, res.reason);
    }
    /* n backend repeats iterations path_ms (wall) path_ms (CPU) iter_ms (CPU)
       ns/strut/iter (CPU) setup_ms worst_residual/tol peak_MB; the times are
       medians over the repeats */
    {
        const double mpath = median(path, reps), mcpu = median(pcpu, reps),
                     miter = median(iter, reps);
        printf("%8zu %-13s %3d %5d %11.3f %11.3f %9.4f %9.0f %9.3f %9.2g %8.1f%s\n", n,
               mode ? mode : be->name, reps, res.iterations, 1e3 * mpath, 1e3 * mcpu, 1e3 * miter,
               1e9 * miter / (double)n, 1e3 * alloc, worst, peak_mb(),
               res.converged ? "" : "  NOT CONVERGED");
        if (mode) /* verify / (solve + verify); the contact check's CPU ms */
            printf("%8zu %-13s verify share %.3f  contact %.3f ms\n", n, mode, median(vshare, reps),
                   1e3 * median(ccpu, reps));
    }
    free(path);
    free(pcpu);
    free(vshare);
    free(ccpu);
    free(iter);
    return res.converged ? 0 : 1;
}
