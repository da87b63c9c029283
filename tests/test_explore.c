/* SPDX-License-Identifier: MIT */
/* tensegrity explore: the equilibria of Section 2.5 derived independently,
   the thesis' states of Examples 1 and 2 among those found, the same
   catalogue for any number of threads, the starts, the symmetry, the
   written start, the stop flag and the options' errors.  Starts are kept to
   a few thousand per problem. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "test_util.h"
#include "tsg.h"
#include "tsg_explore.h"

static double deg(double rad)
{
    return rad * 180 / M_PI;
}

static double wrap(double x)
{
    double r = remainder(x, 2 * M_PI);
    return r <= -M_PI ? r + 2 * M_PI : r;
}

static tsg_catalogue *explore(const tsg_problem *p, const tsg_explore_options *o, const char *label)
{
    tsg_catalogue *c = NULL;
    char msg[256] = "";
    tsg_status st = tsg_explore(p, o, NULL, NULL, &c, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: tsg_explore succeeds (%s)", label, msg);
    return c;
}

/* The catalogue as JSON, in a new string. */
static char *as_json(const tsg_problem *p, const tsg_catalogue *c, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    tsg_write_catalogue_json(f, p, c);
    fclose(f);
    return buf;
}

/* Every entry verified by tsg_solve's own verification: residual and
   Newton's third law at round-off (relative 1e-10), as tests/test_thesis.c. */
static void check_verified(const tsg_catalogue *c, const char *label)
{
    double res = 0, n3 = 0;
    size_t k, nv = 0;
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        nv += (size_t)e->verified;
        res = fmax(res, e->residual_max / e->residual_scale);
        n3 = fmax(n3, e->newton3_max / e->residual_scale);
    }
    test_int((long)nv, (long)tsg_catalogue_count(c), "%s: every equilibrium verified", label);
    test_le(res, 1e-10, "%s: largest relative residual of the equilibria", label);
    test_le(n3, 1e-10, "%s: largest relative Newton's-third-law deviation", label);
}

/* ---------------- Section 2.5 ---------------- */

/* The strut of Section 2.5 in closed form (docs/model.md; Fy = 0, the load at
   the top Ls): with se = sin eps etc.,
     f_eps  = -Fz Ls se cb + M_eps,
     f_beta = Fx Ls cb - Fz Ls ce sb + M_beta,
   and Pi = -Ls (Fx sb + Fz ce cb) - M_eps eps - M_beta beta, so that
     Pi_ee = Fz Ls ce cb, Pi_bb = Ls (Fx sb + Fz ce cb), Pi_eb = -Fz Ls se sb. */
static const double Fx = -2, Fz = -2, Ls = 0.25, Me = -0.15, Mb = 0.3;

static void residual25(double e, double b, double f[2], double J[4])
{
    const double se = sin(e), ce = cos(e), sb = sin(b), cb = cos(b);
    f[0] = -Fz * Ls * se * cb + Me;
    f[1] = Fx * Ls * cb - Fz * Ls * ce * sb + Mb;
    /* J = df/d(e, b) = -Hessian of Pi */
    J[0] = -Fz * Ls * ce * cb;
    J[1] = Fz * Ls * se * sb;
    J[2] = Fz * Ls * se * sb;
    J[3] = -Fx * Ls * sb - Fz * Ls * ce * cb;
}

typedef struct {
    double e, b;
    tsg_stab_class cls;
    long index;
} eq25;

/* Every zero of (f_eps, f_beta) on the torus: Newton from a 60 x 60 grid
   (spacing 6 degrees) with a step limit of 0.2 rad, kept when |f| < 1e-14
   and distinct to 1e-9 rad; classified by the closed-form Hessian. */
static size_t derive25(eq25 *out, size_t cap)
{
    const int N = 60;
    size_t n = 0, k;
    int i, j, it;
    for (i = 0; i < N; i++)
        for (j = 0; j < N; j++) {
            double e = -M_PI + 2 * M_PI * i / N, b = -M_PI + 2 * M_PI * j / N, f[2], J[4];
            for (it = 0; it < 100; it++) {
                double det, de, db, s;
                residual25(e, b, f, J);
                det = J[0] * J[3] - J[1] * J[2];
                if (fabs(det) < 1e-14)
                    break;
                de = (-f[0] * J[3] + f[1] * J[1]) / det;
                db = (-f[1] * J[0] + f[0] * J[2]) / det;
                s = fmin(1, 0.2 / fmax(fabs(de), fabs(db)));
                e += s * de, b += s * db;
            }
            residual25(e, b, f, J);
            if (!(fabs(f[0]) < 1e-14 && fabs(f[1]) < 1e-14))
                continue;
            e = wrap(e), b = wrap(b);
            for (k = 0; k < n; k++)
                if (fabs(wrap(e - out[k].e)) < 1e-9 && fabs(wrap(b - out[k].b)) < 1e-9)
                    break;
            if (k == n && n < cap) {
                /* Hessian of Pi = -J: eigenvalue signs from det and trace */
                double hee = -J[0], hbb = -J[3], heb = -J[1], det = hee * hbb - heb * heb;
                out[n].e = e, out[n].b = b;
                out[n].cls = det < 0         ? TSG_STAB_SADDLE
                             : hee + hbb > 0 ? TSG_STAB_MINIMUM
                                             : TSG_STAB_MAXIMUM;
                out[n].index = det < 0 ? 1 : hee + hbb > 0 ? 0 : 2;
                n++;
            }
        }
    return n;
}

static const tsg_equilibrium *find25(const tsg_catalogue *c, double e, double b, double tol)
{
    size_t k;
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *x = tsg_catalogue_entry(c, k);
        if (fabs(wrap(x->q[TSG_Q_EPS] - e)) <= tol && fabs(wrap(x->q[TSG_Q_BETA] - b)) <= tol)
            return x;
    }
    return NULL;
}

static void section2_5(void)
{
    /* Table 2.1 and eq. 2.57 (eps, beta in degrees) */
    static const char *thesis[4][2] = {
        { "18.7", "20.7" }, { "107.5", "71.7" }, { "161.3", "-20.7" }, { "72.5", "-71.7" }
    };
    tsg_problem *p = load("problems/section2_5.json");
    tsg_explore_options o;
    tsg_catalogue *c, *c1;
    eq25 eq[16];
    size_t n, k, i, outside = 0;
    char *j1, *j2;
    size_t l1, l2;
    if (!p)
        return;
    n = derive25(eq, 16);
    /* counting: the torus (eps, beta) mod 2 pi is the joint's configuration
       space; (eps + pi, pi - beta) points the strut the same way but under
       the generalized moments is a different load (M_beta acts along
       (0, cos eps, sin eps)), so every zero on the torus counts once. */
    for (k = 0; k < n; k++)
        outside += cos(eq[k].b) < 0;
    test_int((long)n, 4,
             "Section 2.5: zeros of the closed-form residuals on the torus "
             "(grid + Newton in the test)");
    test_int((long)outside, 0, "Section 2.5: none has cos beta < 0 (all in the thesis' chart)");

    tsg_explore_options_default(&o);
    o.starts = 2000;
    o.threads = 2;
    c = explore(p, &o, "Section 2.5, 2000 starts, 2 threads");
    if (!c) {
        tsg_problem_free(p);
        return;
    }
    test_int((long)tsg_catalogue_count(c), (long)n,
             "Section 2.5: explore finds as many equilibria as the closed form");
    for (k = 0; k < n; k++) {
        /* Newton converges to ftol 1e-12 relative: the angles to ~1e-12 */
        const tsg_equilibrium *x = find25(c, eq[k].e, eq[k].b, 1e-9);
        test_int(x != NULL, 1,
                 "Section 2.5: closed-form zero (%.4f, %.4f) deg found (tol 1e-9 rad)",
                 deg(eq[k].e), deg(eq[k].b));
        if (!x)
            continue;
        test_int(x->stab_class, eq[k].cls, "  its class %s (closed-form Hessian: %s)",
                 tsg_stab_class_name(x->stab_class), tsg_stab_class_name(eq[k].cls));
        test_int((long)x->stab_index, eq[k].index, "  its index");
    }
    for (i = 0; i < 4; i++) {
        double e = strtod(thesis[i][0], NULL) * M_PI / 180,
               b = strtod(thesis[i][1], NULL) * M_PI / 180;
        /* within one unit of the last printed digit, 0.1 deg */
        const tsg_equilibrium *x = find25(c, e, b, 0.1 * M_PI / 180 * (1 + 1e-9));
        test_int(x != NULL, 1, "Section 2.5: the thesis' (%s, %s) deg (%s) is found", thesis[i][0],
                 thesis[i][1], i < 3 ? "Table 2.1" : "eq. 2.57");
        if (!x)
            continue;
        check_printed(deg(x->q[TSG_Q_EPS]), thesis[i][0], "  eps (deg)");
        check_printed(deg(x->q[TSG_Q_BETA]), thesis[i][1], "  beta (deg)");
    }
    {
        /* eq. 2.57 is a saddle of index 1 (test_thesis.c; docs/model.md erratum 8) */
        const tsg_equilibrium *x = find25(c, 72.5 * M_PI / 180, -71.7 * M_PI / 180, 0.002);
        if (x)
            test_int(x->stab_class, TSG_STAB_SADDLE, "Section 2.5: eq. 2.57 is a saddle");
    }
    check_verified(c, "Section 2.5");
    {
        tsg_catalogue_info in;
        size_t reached = 0;
        tsg_catalogue_info_get(c, &in);
        for (k = 0; k < tsg_catalogue_count(c); k++)
            reached += tsg_catalogue_entry(c, k)->starts;
        test_int((long)reached, (long)in.converged,
                 "Section 2.5: the starts of the entries add up to the converged starts");
        test_int((long)(in.converged + in.failed[TSG_ENOCONV] + in.failed[TSG_ESINGULAR] +
                        in.failed[TSG_EDOMAIN] + in.failed[TSG_EINVAL]),
                 (long)(o.starts + o.near_starts),
                 "Section 2.5: every start, random or near the problem's states, converged or "
                 "failed");
        test_int(in.interrupted, 0, "Section 2.5: not interrupted");
    }
    /* sorted by Pi */
    for (k = 1; k < tsg_catalogue_count(c); k++)
        if (tsg_catalogue_entry(c, k)->pi < tsg_catalogue_entry(c, k - 1)->pi)
            break;
    test_int(k >= tsg_catalogue_count(c), 1, "Section 2.5: the entries are sorted by Pi");

    /* the same catalogue with one thread: byte-identical JSON */
    o.threads = 1;
    c1 = explore(p, &o, "Section 2.5, 1 thread");
    j1 = as_json(p, c1, &l1);
    j2 = as_json(p, c, &l2);
    test_int(l1 == l2 && memcmp(j1, j2, l1) == 0, 1,
             "Section 2.5: the JSON of 1 and 2 threads is byte-identical (%zu bytes)", l1);
    free(j1);
    free(j2);
    tsg_catalogue_free(c1);

    /* --write-start: the problem file with entry 2 as start, solved again */
    {
        size_t len, blen = 0;
        char *text = slurp("problems/section2_5.json", &len), *buf = NULL, msg[256] = "";
        FILE *f = open_memstream(&buf, &blen);
        tsg_status st = tsg_write_catalogue_start(f, text, len, c, 1, msg, sizeof msg);
        tsg_problem *p2 = NULL;
        tsg_result *r = NULL;
        char err[TSG_MESSAGE_MAX] = "";
        fclose(f);
        test_int(st, TSG_OK, "Section 2.5: write the start of entry 2 (%s)", msg);
        test_int(buf && strstr(buf, "\"source\"") != NULL, 1,
                 "  the written file keeps \"source\"");
        if (tsg_read_problem_string(buf, blen, "written", &p2, err, sizeof err) == TSG_OK &&
            tsg_solve(p2, &r, NULL, 0) == TSG_OK) {
            const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
            const tsg_equilibrium *x = tsg_catalogue_entry(c, 1);
            double d = 0;
            for (i = 0; i < 4; i++)
                d = fmax(d, fabs(s->q[i] - x->q[i]));
            test_int((long)tsg_result_nsteps(r), 2, "  the written problem has one step");
            test_le(d, 1e-12, "  tensegrity solve of it stays at entry 2 (largest change)");
            test_int(s->iterations, 0, "  in 0 Newton iterations");
        } else {
            test_int(0, 1, "  the written problem reads and solves (%s)", err);
        }
        tsg_result_free(r);
        tsg_problem_free(p2);
        st = tsg_write_catalogue_start(stdout, text, len, c, 99, msg, sizeof msg);
        test_int(st, TSG_EINVAL, "  entry 100 does not exist: TSG_EINVAL (%s)", msg);
        free(buf);
        free(text);
    }
    tsg_catalogue_free(c);
    tsg_problem_free(p);
}

/* ---------------- Example 1 at 10 N ---------------- */

/* The largest deviation of the n bases E and tops A (xyz rows) from RE and
   RA after the planar rigid motion that best fits them (planar_fit(), as
   tests/test_thesis.c compares Example 1). */
static double fit_deviation(const double *E, const double *A, const double *RE, const double *RA,
                            size_t n)
{
    double th, tx, ty, c, s, d = 0;
    size_t j, k;
    planar_fit(E, A, RE, RA, n, &th, &tx, &ty);
    c = cos(th), s = sin(th);
    for (j = 0; j < n; j++)
        for (k = 0; k < 2; k++) {
            const double *P = k ? A : E, *R = k ? RA : RE;
            d = fmax(d, fabs(c * P[3 * j] - s * P[3 * j + 1] + tx - R[3 * j]));
            d = fmax(d, fabs(s * P[3 * j] + c * P[3 * j + 1] + ty - R[3 * j + 1]));
            d = fmax(d, fabs(P[3 * j + 2] - R[3 * j + 2]));
        }
    return d;
}

/* Least distance between segments by golden-section search on the first
   segment of the distance to the second (itself minimised in closed form
   along a line, clamped): independent of src/physics/contact.c. */
static double point_segment(const double *x, const double *p, const double *q)
{
    double d[3], w[3], t, dd = 0, r = 0;
    int k;
    for (k = 0; k < 3; k++)
        d[k] = q[k] - p[k], w[k] = x[k] - p[k], dd += d[k] * d[k];
    t = (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    for (k = 0; k < 3; k++)
        r += (w[k] - t * d[k]) * (w[k] - t * d[k]);
    return sqrt(r);
}

static double segment_distance_search(const double *p1, const double *q1, const double *p2,
                                      const double *q2)
{
    /* the distance from a point moving along the first segment to the
       second is convex in the parameter: golden-section search */
    double a = 0, b = 1, g = (sqrt(5) - 1) / 2;
    int it;
    for (it = 0; it < 200; it++) {
        double s1 = b - g * (b - a), s2 = a + g * (b - a), x1[3], x2[3];
        int k;
        for (k = 0; k < 3; k++)
            x1[k] = p1[k] + s1 * (q1[k] - p1[k]), x2[k] = p1[k] + s2 * (q1[k] - p1[k]);
        if (point_segment(x1, p2, q2) < point_segment(x2, p2, q2))
            b = s2;
        else
            a = s1;
    }
    {
        double x[3];
        int k;
        for (k = 0; k < 3; k++)
            x[k] = p1[k] + 0.5 * (a + b) * (q1[k] - p1[k]);
        return point_segment(x, p2, q2);
    }
}

static void example1(void)
{
    /* Table 4.6 (final state, 10 N): tops; bases from Table 4.5 */
    static const double A1[3][3] = { { -26.8241, 1.9750, 73.5888 },
                                     { 11.7016, -24.2179, 73.5888 },
                                     { 15.1224, 22.2429, 73.5888 } };
    static const double E1[3][3] = { { 40.8573, -0.0053, 0 },
                                     { -20.4241, 35.3861, 0 },
                                     { -20.4332, -35.3808, 0 } };
    tsg_problem *p = load("problems/example1.json");
    tsg_explore_options o;
    tsg_catalogue *c, *cs;
    const tsg_equilibrium *hit = NULL;
    size_t k, found = 0;
    double best = HUGE_VAL;
    if (!p)
        return;
    tsg_explore_options_default(&o);
    /* starts near the upright prism: angles within 45 deg, bases within 10 mm */
    o.starts = 1500;
    o.eps_min = o.beta_min = -M_PI / 4;
    o.eps_max = o.beta_max = M_PI / 4;
    o.base_radius = 0.1;
    c = explore(p, &o, "Example 1, 1500 starts");
    if (!c) {
        tsg_problem_free(p);
        return;
    }
    {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(c, &in);
        test_int(in.rigid_mask, 7, "Example 1: the rigid motions x, y, rz are found");
    }
    for (k = 0; k < tsg_catalogue_count(c); k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        double d = fit_deviation(e->E, e->A, &E1[0][0], &A1[0][0], 3);
        if (d < best)
            best = d, hit = e;
        found += d <= 1e-4 * (1 + 1e-9);
    }
    /* the thesis prints its coordinates to 1e-4 mm */
    test_le(best, 1e-4,
            "Example 1 at 10 N: Table 4.6 is among the equilibria found, modulo "
            "planar rigid motion (largest deviation, mm)");
    test_int((long)found, 1, "Example 1: exactly one entry matches it");
    if (hit) {
        double d;
        test_int(hit->stab_class, TSG_STAB_SADDLE,
                 "Example 1: the thesis' state is a saddle "
                 "(test_thesis.c)");
        test_int((long)hit->stab_index, 2, "  of index 2");
        test_int(hit->taut && hit->above_ground, 1,
                 "  its ties are taut, its tops above the floor");
        /* struts 1 and 2 of Table 4.6 pass 1.87 mm apart: touching for the
           default radius 0.01 x 100 mm (diameter 2 mm) */
        d = segment_distance_search(hit->E, hit->A, hit->E + 3, hit->A + 3);
        test_abs(hit->contact.strut_distance, d, 1e-9,
                 "  closest struts: contact.c against a golden-section search (mm)");
        /* the three pairs are equally close by the 3-fold symmetry, so the
           pair reported is round-off's choice: its own distance is the one
           reported */
        {
            const size_t a = hit->contact.strut_a, b = hit->contact.strut_b;
            test_abs(segment_distance_search(hit->E + 3 * a, hit->A + 3 * a, hit->E + 3 * b,
                                             hit->A + 3 * b),
                     hit->contact.strut_distance, 1e-9,
                     "  the reported pair (%zu, %zu) is that far apart (mm)", a + 1, b + 1);
        }
        test_int(hit->contact.struts_touch, 1, "  which touch for the default strut radius 1 mm");
        test_int(hit->valid, 0, "  so that it is flagged as no tensegrity at radius 1 mm");
    }
    check_verified(c, "Example 1");
    /* modulo the cyclic symmetry (equal vertical loads: order 3) */
    o.symmetry = TSG_SYMMETRY_CYCLIC;
    cs = explore(p, &o, "Example 1, --symmetry cyclic");
    if (cs) {
        tsg_catalogue_info in, in0;
        size_t sum = 0;
        tsg_catalogue_info_get(cs, &in);
        tsg_catalogue_info_get(c, &in0);
        test_int((long)in.symmetry_order, 3, "Example 1: cyclic symmetry of order 3");
        test_int(tsg_catalogue_count(cs) <= tsg_catalogue_count(c) &&
                     3 * tsg_catalogue_count(cs) >= tsg_catalogue_count(c),
                 1, "Example 1: %zu classes modulo symmetry for %zu equilibria (between 1/3 and 1)",
                 tsg_catalogue_count(cs), tsg_catalogue_count(c));
        for (k = 0; k < tsg_catalogue_count(cs); k++)
            sum += tsg_catalogue_entry(cs, k)->starts;
        test_int((long)sum, (long)in0.converged,
                 "Example 1: the classes' starts add up to the "
                 "converged starts");
        tsg_catalogue_free(cs);
    }
    tsg_catalogue_free(c);
    tsg_problem_free(p);
}

/* ---------------- Ipopt on several threads ---------------- */

/* The catalogue of an Ipopt exploration on 1 and on 4 threads, as JSON.
   Ipopt with Debian's sequential MUMPS corrupted the heap when two threads
   solved at once (SIGSEGV, SIGABRT); its sessions are now serialised
   (src/solvers/backend_ipopt.c), and the catalogue must not depend on the number
   of threads, byte for byte. */
static void ipopt_threads_one(const char *path, int set_method, size_t starts, const char *label)
{
    tsg_problem *p = load(path);
    tsg_explore_options o;
    tsg_catalogue *c1, *c4;
    if (!p)
        return;
    tsg_explore_options_default(&o);
    o.starts = starts;
    o.method_set = set_method;
    o.method = TSG_METHOD_IPOPT;
    o.threads = 1;
    c1 = explore(p, &o, label);
    o.threads = 4;
    c4 = explore(p, &o, label);
    if (c1 && c4) {
        size_t l1, l4;
        char *j1 = as_json(p, c1, &l1), *j4 = as_json(p, c4, &l4);
        tsg_catalogue_info in;
        tsg_catalogue_info_get(c4, &in);
        test_int(in.method, TSG_METHOD_IPOPT, "%s: solved with ipopt", label);
        test_int(in.options.threads, 4, "%s: on 4 threads", label);
        test_int(tsg_catalogue_count(c4) > 0, 1, "%s: %zu equilibria found", label,
                 tsg_catalogue_count(c4));
        test_int(l1 == l4 && memcmp(j1, j4, l1) == 0, 1,
                 "%s: the JSON of 1 and 4 threads is byte-identical (%zu and %zu bytes)", label, l1,
                 l4);
        check_verified(c4, label);
        if (strstr(path, "ground_strut")) {
            /* the file's own answer: the strut lies on the floor along -y
               (eps = 90 deg, beta = 0), Pi = -F.A = -(0, -1, -1).(0, -1, 0)
               = -1 N m, the least Pi of any state with A_z >= 0 */
            const tsg_equilibrium *e = tsg_catalogue_entry(c4, 0);
            test_abs(e->q[TSG_Q_EPS], M_PI / 2, 1e-6,
                     "%s: the least Pi lies on the floor, eps "
                     "(rad)",
                     label);
            test_abs(e->q[TSG_Q_BETA], 0, 1e-6, "%s:   beta (rad)", label);
            test_abs(e->pi, -1, 1e-9, "%s:   Pi (N m)", label);
        }
        free(j1);
        free(j4);
    }
    tsg_catalogue_free(c1);
    tsg_catalogue_free(c4);
    tsg_problem_free(p);
}

static void ipopt_threads(void)
{
    if (!tsg_method_available(TSG_METHOD_IPOPT)) {
        test_skip(
            "test_explore", "Ipopt's explore checks",
            "built out (Ipopt not found: apt-get install coinor-libipopt-dev; or NO_IPOPT=1)");
        return;
    }
    /* its file sets solver.method ipopt and solver.ground */
    ipopt_threads_one("problems/ground_strut.json", 0, 200, "ground_strut, ipopt, 200 starts");
    ipopt_threads_one("problems/example1.json", 1, 64, "Example 1, --method ipopt, 64 starts");
}

/* ---------------- Example 2 at its final load ---------------- */

static void example2(void)
{
    /* Table 4.12: eps, beta of the final state (bases fixed) */
    static const char *Q1[4][2] = { { "-0.4689", "-0.2916" },
                                    { "0.6311", "0.1598" },
                                    { "0.8140", "1.2136" },
                                    { "-1.1716", "0.5948" } };
    tsg_problem *p = load("problems/example2.json");
    tsg_explore_options o;
    tsg_catalogue *c;
    const tsg_equilibrium *hit = NULL;
    size_t k, j;
    if (!p)
        return;
    tsg_explore_options_default(&o);
    o.starts = 1500;
    c = explore(p, &o, "Example 2, 1500 starts");
    if (!c) {
        tsg_problem_free(p);
        return;
    }
    for (k = 0; k < tsg_catalogue_count(c) && !hit; k++) {
        const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
        int ok = 1;
        for (j = 0; j < 4; j++)
            ok =
                ok &&
                fabs(wrap(e->q[4 * j + TSG_Q_EPS] - strtod(Q1[j][0], NULL))) <= 1e-4 * (1 + 1e-9) &&
                fabs(wrap(e->q[4 * j + TSG_Q_BETA] - strtod(Q1[j][1], NULL))) <= 1e-4 * (1 + 1e-9);
        if (ok)
            hit = e;
    }
    test_int(hit != NULL, 1,
             "Example 2 at its final load: Table 4.12 is among the %zu "
             "equilibria found (each angle within 1e-4 rad, its printed precision)",
             tsg_catalogue_count(c));
    if (hit) {
        for (j = 0; j < 4; j++) {
            check_printed(hit->q[4 * j + TSG_Q_EPS], Q1[j][0], "  Table 4.12 strut %zu eps", j + 1);
            check_printed(hit->q[4 * j + TSG_Q_BETA], Q1[j][1], "  Table 4.12 strut %zu beta",
                          j + 1);
        }
        test_int(hit->stab_class, TSG_STAB_MINIMUM, "  a minimum (test_thesis.c)");
    }
    check_verified(c, "Example 2");
    {
        tsg_catalogue_info in;
        tsg_explore_options os = o;
        tsg_catalogue *cs;
        os.symmetry = TSG_SYMMETRY_CYCLIC;
        os.starts = 300;
        cs = explore(p, &os, "Example 2, --symmetry cyclic");
        if (cs) {
            tsg_catalogue_info_get(cs, &in);
            test_int((long)in.symmetry_order, 1,
                     "Example 2: the generalized moments break the "
                     "cyclic symmetry (order 1)");
            tsg_catalogue_free(cs);
        }
    }
    tsg_catalogue_free(c);
    tsg_problem_free(p);
}

/* ---------------- Example 3: turning loads, written start ---------------- */

static void example3(void)
{
    tsg_problem *p = load("problems/example3.json");
    tsg_explore_options o;
    tsg_catalogue *c;
    size_t len, blen = 0, i;
    char *text, *buf = NULL, msg[256] = "";
    if (!p)
        return;
    tsg_explore_options_default(&o);
    o.starts = 200;
    o.eps_min = o.beta_min = -M_PI / 3;
    o.eps_max = o.beta_max = M_PI / 3;
    c = explore(p, &o, "Example 3, 200 starts");
    text = slurp("problems/example3.json", &len);
    if (c && tsg_catalogue_count(c) > 0 && text) {
        FILE *f = open_memstream(&buf, &blen);
        tsg_problem *p2 = NULL;
        tsg_result *r = NULL;
        char err[TSG_MESSAGE_MAX] = "";
        tsg_write_catalogue_start(f, text, len, c, 0, msg, sizeof msg);
        fclose(f);
        test_int(buf && strstr(buf, "turning_force") == NULL, 1,
                 "Example 3: the written start has the turning loads as dead forces");
        if (tsg_read_problem_string(buf, blen, "written", &p2, err, sizeof err) == TSG_OK &&
            tsg_solve(p2, &r, NULL, 0) == TSG_OK) {
            const tsg_step *s = tsg_result_step(r, 1);
            const tsg_equilibrium *x = tsg_catalogue_entry(c, 0);
            double d = 0;
            for (i = 0; i < 24; i++)
                d = fmax(d, fabs(s->q[i] - x->q[i]));
            test_le(d, 1e-9, "Example 3: tensegrity solve of the written start stays at entry 1");
        } else {
            test_int(0, 1, "Example 3: the written start reads and solves (%s)", err);
        }
        tsg_result_free(r);
        tsg_problem_free(p2);
    } else {
        test_int(0, 1, "Example 3: some equilibrium found");
    }
    if (c) {
        tsg_catalogue_info in;
        tsg_explore_options os = o;
        tsg_catalogue *cs;
        os.symmetry = TSG_SYMMETRY_CYCLIC;
        os.starts = 50;
        cs = explore(p, &os, "Example 3, --symmetry cyclic");
        if (cs) {
            tsg_catalogue_info_get(cs, &in);
            test_int((long)in.symmetry_order, 6,
                     "Example 3: fixed bases and turning forces of "
                     "the symmetric start: order 6");
            tsg_catalogue_free(cs);
        }
    }
    free(buf);
    free(text);
    tsg_catalogue_free(c);
    tsg_problem_free(p);
}

/* ---------------- starts, stopping, options ---------------- */

/* tsg_explore_options.stop that stops before the first start. */
static int stop_at_once(void *user)
{
    (void)user;
    return 1;
}

static int stop_after_first(size_t done, size_t total, size_t found, void *user)
{
    (void)done, (void)total, (void)found;
    ++*(int *)user;
    return 1;
}

static void starts_and_options(void)
{
    tsg_problem *p = load("problems/example1.json"), *p25 = load("problems/section2_5.json");
    tsg_explore_options o;
    tsg_catalogue *c = NULL;
    double q[12], q2[12], q0[12];
    char msg[256];
    size_t i, j;
    int ok = 1, calls = 0;
    tsg_result *r = NULL;
    if (!p || !p25)
        goto out;
    tsg_explore_options_default(&o);
    /* the setter by name (for bindings that do not see the struct): writes
       the field, refuses what tsg_explore refuses, leaves the options
       unchanged then */
    test_int(tsg_explore_options_size() == sizeof o, 1, "tsg_explore_options_size is sizeof");
    test_int(
        tsg_explore_options_set(&o, "starts", 40, msg, sizeof msg) == TSG_OK &&
            tsg_explore_options_set(&o, "seed", 9007199254740992.0, msg, sizeof msg) == TSG_OK &&
            tsg_explore_options_set(&o, "threads", 2, msg, sizeof msg) == TSG_OK &&
            tsg_explore_options_set(&o, "method", TSG_METHOD_SLSQP, msg, sizeof msg) == TSG_OK &&
            tsg_explore_options_set(&o, "tol", 1e-7, msg, sizeof msg) == TSG_OK,
        1, "set starts, seed, threads, method, tol");
    test_int(o.starts == 40 && o.seed == 9007199254740992ull && o.threads == 2 &&
                 o.method_set == 1 && o.method == TSG_METHOD_SLSQP && o.tol == 1e-7,
             1, "... the fields hold 40, 2^53, 2, slsqp (method_set 1), 1e-7");
    test_int(tsg_explore_options_set(&o, "starts", 0, msg, sizeof msg), TSG_EINVAL,
             "starts 0: refused (%s)", msg);
    test_int(o.starts == 40, 1, "... and starts unchanged");
    test_int(tsg_explore_options_set(&o, "threads", 1.5, msg, sizeof msg), TSG_EINVAL,
             "threads 1.5: refused (%s)", msg);
    test_int(tsg_explore_options_set(&o, "tol", -1, msg, sizeof msg), TSG_EINVAL,
             "tol -1: refused (%s)", msg);
    test_int(tsg_explore_options_set(&o, "colour", 1, msg, sizeof msg), TSG_EINVAL,
             "an unknown name: refused (%s)", msg);
    tsg_explore_options_default(&o);
    /* the unloaded prism, the center of the bases' discs */
    tsg_problem_set_steps(p, 1);
    tsg_solve(p, &r, NULL, 0);
    memcpy(q0, tsg_result_step(r, 0)->q, sizeof q0);
    tsg_result_free(r);
    for (i = 0; i < 1000 && ok; i++) {
        tsg_explore_start(p, &o, i, q);
        tsg_explore_start(p, &o, i, q2);
        ok = memcmp(q, q2, sizeof q) == 0;
        for (j = 0; j < 3 && ok; j++) {
            double da = q[4 * j] - q0[4 * j], db = q[4 * j + 1] - q0[4 * j + 1];
            ok = q[4 * j + 2] > -M_PI && q[4 * j + 2] <= M_PI && q[4 * j + 3] >= -M_PI / 2 &&
                 q[4 * j + 3] < M_PI / 2 && hypot(da, db) <= 0.25 * 100;
        }
    }
    test_int(ok, 1,
             "1000 starts of Example 1: the same twice, eps in (-pi, pi], beta in "
             "[-pi/2, pi/2), bases within 25 mm of the unloaded prism's");
    tsg_explore_start(p, &o, 0, q);
    o.seed = 2;
    tsg_explore_start(p, &o, 0, q2);
    test_int(memcmp(q, q2, sizeof q) != 0, 1, "another seed, other starts");
    tsg_explore_options_default(&o);
    tsg_explore_start(p25, &o, 7, q);
    test_int(q[0] == 0 && q[1] == 0, 1, "Section 2.5: the fixed base stays at the origin");

    /* stopping */
    o.starts = 100;
    o.stop = stop_at_once;
    test_int(tsg_explore(p25, &o, NULL, NULL, &c, msg, sizeof msg), TSG_OK,
             "stop function true before the start: still a catalogue");
    if (c) {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(c, &in);
        test_int(in.interrupted, 1, "  marked interrupted");
        test_int((long)in.attempted, 0, "  no start solved");
        tsg_catalogue_free(c);
        c = NULL;
    }
    o.stop = NULL;
    o.starts = 4000;
    o.threads = 1;
    tsg_explore(p25, &o, stop_after_first, &calls, &c, msg, sizeof msg);
    if (c) {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(c, &in);
        test_int(in.interrupted, 1, "a progress callback that asks to stop: interrupted");
        test_int(in.attempted >= 256 && in.attempted < 4000, 1,
                 "  after the first block (%zu of 4000 solved)", in.attempted);
        test_int(calls >= 1, 1, "  the callback was called (%d times)", calls);
        tsg_catalogue_free(c);
        c = NULL;
    }

    /* bad options: TSG_EINVAL with a message, no catalogue */
    {
        static const struct {
            const char *what;
            int field;
        } bad[] = { { "0 starts", 0 },
                    { "-1 threads", 1 },
                    { "eps range reversed", 2 },
                    { "tolerance 0", 3 },
                    { "negative radius", 4 },
                    { "box amin > amax", 5 },
                    { "negative base radius", 6 } };
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            tsg_status st;
            tsg_explore_options_default(&o);
            switch (bad[i].field) {
            case 0: o.starts = 0; break;
            case 1: o.threads = -1; break;
            case 2: o.eps_min = 1, o.eps_max = -1; break;
            case 3: o.tol = 0; break;
            case 4: o.radius = -1; break;
            case 5: o.bases = TSG_BASES_BOX, o.box[0] = 1, o.box[1] = 0; break;
            default: o.base_radius = -1; break;
            }
            msg[0] = '\0';
            st = tsg_explore(p25, &o, NULL, NULL, &c, msg, sizeof msg);
            test_int(st == TSG_EINVAL && !c && msg[0], 1, "%s: TSG_EINVAL, \"%s\"", bad[i].what,
                     msg);
            tsg_catalogue_free(c);
            c = NULL;
        }
    }
    /* the strut radius follows the file's solver.contact_radius */
    tsg_explore_options_default(&o);
    o.starts = 10;
    tsg_problem_options(p25)->contact_radius = 0.02;
    if (tsg_explore(p25, &o, NULL, NULL, &c, msg, sizeof msg) == TSG_OK) {
        tsg_catalogue_info in;
        tsg_catalogue_info_get(c, &in);
        test_abs(in.radius, 0.02 * 0.25, 1e-15,
                 "solver.contact_radius 0.02 of the 0.25 m strut "
                 "is the default strut radius (m)");
    }
    tsg_catalogue_free(c);
    c = NULL;
    tsg_catalogue_free(NULL); /* NULL-safe */
out:
    tsg_problem_free(p);
    tsg_problem_free(p25);
}

/* The starts near the problem's own states and --valid-only (issue: explore
   for a newcomer).  References: the load path's end is tsg_solve's final
   state of the same problem (an independent run of the load path); the
   catalogue without near starts is the one of the random starts alone, so
   near starts can only add entries; valid_only keeps exactly the entries the
   full catalogue calls valid. */
static void near_and_valid(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_explore_options o;
    tsg_catalogue *c, *c0, *cv;
    tsg_catalogue_info in, in0, inv;
    tsg_result *r = NULL;
    const tsg_step *last;
    const tsg_equilibrium *end = NULL;
    double *q;
    size_t k, nend = 0, nvalid = 0, nq;
    if (!p)
        return;
    nq = 4 * tsg_model_nstruts(tsg_problem_model_const(p));
    if (tsg_solve(p, &r, NULL, 0) != TSG_OK || !r) {
        test_int(1, 0, "Example 1: the load path solves");
        tsg_problem_free(p);
        return;
    }
    last = tsg_result_step(r, tsg_result_nsteps(r) - 1);
    tsg_explore_options_default(&o);
    test_int((long)o.near_starts, 100, "default near starts");
    o.starts = 20; /* few random starts: the near ones must find the path's end */
    o.threads = 2;
    c = explore(p, &o, "Example 1, 20 random starts and 100 near");
    o.near_starts = 0;
    c0 = explore(p, &o, "Example 1, 20 random starts alone");
    cv = NULL;
    {
        /* valid_only on Example 2, whose catalogue has valid entries: 3 of
           57 from 200 starts (tensegrity explore, measured) */
        tsg_problem *p2 = load("problems/example2.json");
        tsg_catalogue *call;
        if (p2) {
            o.near_starts = 100;
            o.starts = 200;
            call = explore(p2, &o, "Example 2, every entry");
            o.valid_only = 1;
            cv = explore(p2, &o, "Example 2, valid only");
            if (call && cv) {
                size_t all_valid = 0;
                tsg_catalogue_info_get(cv, &inv);
                for (k = 0; k < tsg_catalogue_count(call); k++)
                    all_valid += (size_t)tsg_catalogue_entry(call, k)->valid;
                test_int((long)tsg_catalogue_count(cv), (long)all_valid,
                         "valid_only keeps the valid entries of the full catalogue");
                test_int(all_valid > 0, 1, "Example 2 has valid entries to keep");
                test_int((long)(inv.dropped_invalid + tsg_catalogue_count(cv)),
                         (long)tsg_catalogue_count(call), "kept plus dropped: every entry");
            }
            tsg_catalogue_free(call);
            tsg_problem_free(p2);
        }
    }
    if (c && c0 && cv) {
        tsg_catalogue_info_get(cv, &inv);
        tsg_catalogue_info_get(c, &in);
        tsg_catalogue_info_get(c0, &in0);
        test_int((long)in.starts, 120, "starts reported: random plus near");
        test_int(in.path_end_found, 1, "the load path's end was computed");
        for (k = 0; k < tsg_catalogue_count(c); k++)
            if (tsg_catalogue_entry(c, k)->path_end)
                end = tsg_catalogue_entry(c, k), nend++;
        test_int((long)nend, 1, "one entry is the load path's end");
        if (end) {
            double dq = 0;
            size_t i;
            test_rel(end->pi, last->pi, 1e-12, "its Pi against tsg_solve's final state");
            /* the catalogue stores the state up to a planar rigid motion:
               compare what does not depend on it, the tie lengths */
            for (i = 0; i < 9; i++)
                dq = fmax(dq, fabs(end->tie_length[i] - last->tie_length[i]));
            test_le(dq / 100, 1e-9, "its tie lengths against tsg_solve's, over the strut length");
            test_int(end->stab_class, TSG_STAB_SADDLE,
                     "its class: saddle (Table 4.6, docs/model.md)");
        }
        test_le((double)tsg_catalogue_count(c0), (double)tsg_catalogue_count(c),
                "near starts add entries to the random starts' catalogue, never remove");
        test_int(in0.path_end_found, 0, "without near starts the path's end is not computed");
        for (k = 0; k < tsg_catalogue_count(cv); k++)
            nvalid += (size_t)tsg_catalogue_entry(cv, k)->valid;
        test_int((long)nvalid, (long)tsg_catalogue_count(cv), "valid_only: every entry valid");
        test_int(inv.converged > 0, 1, "valid_only: starts converged");
    }
    /* tsg_explore_start of the near starts: the start state, then the path's end */
    q = malloc(nq * sizeof *q);
    if (q) {
        double d0 = 0, d1 = 0;
        size_t i;
        tsg_explore_options_default(&o);
        o.starts = 5;
        if (tsg_explore_start(p, &o, 6, q) == TSG_OK) {
            for (i = 0; i < nq; i++)
                d1 = fmax(d1, fabs(q[i] - last->q[i]));
            test_abs(d1, 0, 0, "start starts + 1 is the load path's end, to the bit");
        }
        if (tsg_explore_start(p, &o, 5, q) == TSG_OK) {
            const tsg_step *s0 = tsg_result_step(r, 0);
            for (i = 0; i < nq; i++)
                d0 = fmax(d0, fabs(q[i] - s0->q[i]));
            test_abs(d0, 0, 0, "start `starts` is the problem's start state, to the bit");
        }
        test_int(tsg_explore_start(p, &o, 105, q), TSG_EINVAL,
                 "a start beyond starts + near_starts is refused");
        free(q);
    }
    tsg_catalogue_free(c);
    tsg_catalogue_free(c0);
    tsg_catalogue_free(cv);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* Mirror images folded (TSG_SYMMETRY_MIRROR).  References: group theory
   and the model's invariances.  Unloaded, Example 1's prism is invariant
   under its 3 rotations and, with no force, under the floor's reflection
   z -> -z (V depends on the tie lengths only): a group of order 6 with 3
   reflections; the anti-prism's twisted lateral ties are chiral, so no
   vertical mirror.  Loaded by vertical forces, no reflection is a symmetry.
   Folding only merges entries: the mirror catalogue is no larger than the
   cyclic one, every Pi of the full catalogue is in it (images have the same
   Pi), and its entries are entries of the full one. */
static void mirror(void)
{
    static const char unloaded[] =
        "{\"prism\": {\"n\": 3, \"strut_length\": 100, \"top\": {\"k\": 0.5, \"free_length\": 35},"
        " \"bottom\": {\"k\": 0.3, \"free_length\": 52}, \"lateral\": {\"k\": 1, \"free_length\": "
        "80}},"
        " \"steps\": 1}";
    tsg_problem *p = NULL, *pl = load("problems/example1.json");
    char err[TSG_MESSAGE_MAX] = "";
    tsg_explore_options o;
    tsg_catalogue *cn, *cc, *cm, *cl;
    tsg_catalogue_info in;
    size_t k, l, missing = 0, foreign = 0;
    if (tsg_read_problem_string(unloaded, sizeof unloaded - 1, "unloaded", &p, err, sizeof err) !=
        TSG_OK) {
        test_int(1, 0, "the unloaded prism reads (%s)", err);
        tsg_problem_free(pl);
        return;
    }
    tsg_explore_options_default(&o);
    o.starts = 400;
    o.threads = 2;
    cn = explore(p, &o, "unloaded prism, no symmetry");
    o.symmetry = TSG_SYMMETRY_CYCLIC;
    cc = explore(p, &o, "unloaded prism, cyclic");
    o.symmetry = TSG_SYMMETRY_MIRROR;
    cm = explore(p, &o, "unloaded prism, mirror");
    cl = pl ? explore(pl, &o, "Example 1 loaded, mirror") : NULL;
    if (cn && cc && cm) {
        tsg_catalogue_info_get(cm, &in);
        test_int((long)in.symmetry_order, 6, "unloaded: the group's order (3 rotations x floor)");
        test_int((long)in.mirror_order, 3, "unloaded: its reflections (the floor's, rotated)");
        test_le((double)tsg_catalogue_count(cm), (double)tsg_catalogue_count(cc),
                "mirror folds at least what cyclic folds");
        test_le((double)tsg_catalogue_count(cm) + 1, (double)tsg_catalogue_count(cn),
                "mirror folds something on the unloaded prism");
        for (k = 0; k < tsg_catalogue_count(cn); k++) {
            const double pk = tsg_catalogue_entry(cn, k)->pi;
            int found = 0;
            for (l = 0; l < tsg_catalogue_count(cm) && !found; l++)
                found = fabs(tsg_catalogue_entry(cm, l)->pi - pk) <= 1e-9 * (1 + fabs(pk));
            missing += !found;
        }
        test_int((long)missing, 0, "every Pi of the full catalogue is in the mirror one");
        for (l = 0; l < tsg_catalogue_count(cm); l++) {
            const double pl2 = tsg_catalogue_entry(cm, l)->pi;
            int found = 0;
            for (k = 0; k < tsg_catalogue_count(cn) && !found; k++)
                found = fabs(tsg_catalogue_entry(cn, k)->pi - pl2) <= 1e-9 * (1 + fabs(pl2));
            foreign += !found;
        }
        test_int((long)foreign, 0, "every entry of the mirror catalogue is one of the full one");
    }
    if (cl) {
        tsg_catalogue_info_get(cl, &in);
        test_int((long)in.mirror_order, 0,
                 "Example 1 loaded: chiral and vertical loads, no mirror");
    }
    tsg_catalogue_free(cn);
    tsg_catalogue_free(cc);
    tsg_catalogue_free(cm);
    tsg_catalogue_free(cl);
    tsg_problem_free(p);
    tsg_problem_free(pl);
}

int main(void)
{
    gsl_set_error_handler_off();
    section2_5();
    example1();
    example2();
    example3();
    ipopt_threads();
    starts_and_options();
    near_and_valid();
    mirror();
    return test_summary("test_explore");
}
