/* SPDX-License-Identifier: MIT */
/* The stability index from the tie lines (include/tsg_inverse.h): the
   quality index of m lines against hand-computed and symbolic
   determinants (six lines along and about the axes; the octahedral 3-3
   platform, whose determinant is proportional to cos phi, singular at
   phi = 90 degrees), its invariance under rigid motion and change of units
   and its degeneration; the structure's index against an independent
   computation (tie gradients from the energy module, the metric from
   finite differences of the points), its invariance, the unloaded
   prestressed prism as a singularity of the tie lines (Knight, Duffy et
   al.: a self-stress makes the lines dependent), and slack cables. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
#include "test.h"
#include "test_problem.h"
#include "tsg.h"
#include "tsg_inverse.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void line(const double p[3], const double r[3], double *out)
{
    if (tsg_plucker(p, r, out) != TSG_OK)
        test_int(0, 1, "a line of two distinct points");
}

/* ---------------- six lines by hand ---------------- */

/* Lines along x, y, z through the origin, and along y, z, x through
   (0, 0, h), (h, 0, 0), (0, h, 0): J = [I P; 0 -(h/L) I] in blocks (P a
   permutation), so |det J| = (h/L)^3. */
static void axes(double h, double *lines)
{
    const double O[3] = { 0, 0, 0 };
    const double X[3] = { 1, 0, 0 }, Y[3] = { 0, 1, 0 }, Z[3] = { 0, 0, 1 };
    double a[3] = { 0, 0, h }, b[3] = { 0, 1, h }, c[3] = { h, 0, 0 }, d[3] = { h, 0, 1 };
    double e[3] = { 0, h, 0 }, f[3] = { 1, h, 0 };
    line(O, X, lines);
    line(O, Y, lines + 6);
    line(O, Z, lines + 12);
    line(a, b, lines + 18);
    line(c, d, lines + 24);
    line(e, f, lines + 30);
}

static void hand(void)
{
    static const double hs[3] = { 0.5, 2, 1e-3 }, Ls[2] = { 1, 3 };
    double lines[36], sv[6];
    tsg_line_index_info info;
    size_t i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 2; j++) {
            axes(hs[i], lines);
            test_int(tsg_line_index(6, lines, Ls[j], NULL, sv, &info), TSG_OK,
                     "six axis lines h = %g, L = %g: status", hs[i], Ls[j]);
            /* the SVD fixes each singular value to about DBL_EPSILON times
               the largest (sqrt 2 here): relative 1e-13 (L / h) for the
               three of size h / L */
            double tol = 1e-13 * fmax(1, Ls[j] / hs[i]);
            test_rel(info.det, pow(hs[i] / Ls[j], 3), tol,
                     "six axis lines h = %g, L = %g: det = (h/L)^3 (by hand)", hs[i], Ls[j]);
            test_int((long)info.rank, 6, "six axis lines h = %g: rank 6", hs[i]);
            test_rel(info.det_root, sqrt(hs[i] / Ls[j]), tol,
                     "six axis lines h = %g, L = %g: det_root = det^(1/6)", hs[i], Ls[j]);
        }
    /* h = 0: the last three lines coincide with the first three */
    axes(0, lines);
    tsg_line_index(6, lines, 1, NULL, sv, &info);
    test_int((long)info.rank, 3, "six axis lines, h = 0: three pairs coincide, rank 3");
    test_abs(info.det, 0, 1e-300, "six axis lines, h = 0: det = 0");
    /* six lines through one point: their moments about it vanish, rank 3 */
    {
        const double P[3] = { 1, 2, 3 };
        double r[3];
        for (i = 0; i < 6; i++) {
            r[0] = P[0] + cos(1.0 * (double)i);
            r[1] = P[1] + sin(1.0 * (double)i);
            r[2] = P[2] + 0.3 * (double)i;
            line(P, r, lines + 6 * i);
        }
        tsg_line_index(6, lines, 1, NULL, sv, &info);
        test_int((long)info.rank, 3, "six lines through one point: rank 3");
        test_le(info.sigma_min, 1e-15, "six lines through one point: sigma_min");
    }
    /* fewer than six lines: no index (det 0, sigma_min 0) */
    axes(1, lines);
    tsg_line_index(5, lines, 1, NULL, sv, &info);
    test_abs(info.det, 0, 0, "five lines: det 0");
    test_int((long)info.rank, 5, "five lines: rank 5");
    test_int(tsg_line_index(0, lines, 1, NULL, sv, &info), TSG_EINVAL, "no line: TSG_EINVAL");
    test_int(tsg_line_index(6, lines, 0, NULL, sv, &info), TSG_EINVAL, "length 0: TSG_EINVAL");
}

/* ---------------- the octahedral platform ---------------- */

/* The 3-3 platform: base points at radius rb, angles 0, 120, 240 degrees;
   platform points at radius rp, height h, angles 60 + 120 i + phi; top i
   joined to bases i and i + 1.  A symbolic determinant of the unnormalised
   lines (direction v = P - B, moment B x v), with c = cos phi, s = sin phi
   and s^2 = 1 - c^2 (sympy 1.14):
       rows = [list(v) + list(B.cross(v)) for each leg]
       factor(expand(Matrix(rows).T.det(method='berkowitz')))
   gives det = (81 sqrt(3) / 4) cos(phi) h^3 rb^3 rp^3, so for unit lines
   with moments over L, |det J| = that / (prod l_k L^3). */
static void octahedral(double rb, double rp, double h, double phi, double *lines, double *expect)
{
    double prod = 1;
    size_t i, e, k = 0;
    for (i = 0; i < 3; i++) {
        double ap = (60 + 120 * (double)i) * M_PI / 180 + phi;
        double P[3] = { rp * cos(ap), rp * sin(ap), h };
        for (e = 0; e < 2; e++) {
            double ab = 120 * (double)((i + e) % 3) * M_PI / 180;
            double B[3] = { rb * cos(ab), rb * sin(ab), 0 };
            prod *= sqrt((P[0] - B[0]) * (P[0] - B[0]) + (P[1] - B[1]) * (P[1] - B[1]) + h * h);
            line(B, P, lines + 6 * k++);
        }
    }
    *expect = 81 * sqrt(3) / 4 * fabs(cos(phi)) * pow(h * rb * rp, 3) / prod;
}

static void platform(void)
{
    static const double deg[7] = { 0, 20, 45, 70, 89, 120, -150 };
    double lines[36], moved[36], sv[6], exp_det, L = 1.7;
    tsg_line_index_info info, i2;
    size_t i, k;
    for (i = 0; i < 7; i++) {
        octahedral(1.3, 0.8, 1.1, deg[i] * M_PI / 180, lines, &exp_det);
        tsg_line_index(6, lines, L, NULL, sv, &info);
        test_rel(info.det, exp_det / (L * L * L), 1e-12,
                 "octahedral platform, phi = %g deg: det = symbolic closed form", deg[i]);
    }
    octahedral(1.3, 0.8, 1.1, M_PI / 2, lines, &exp_det);
    tsg_line_index(6, lines, L, NULL, sv, &info);
    test_int((long)info.rank, 5, "octahedral platform turned 90 deg: singular, rank 5");
    test_le(info.sigma_min, 1e-14, "octahedral platform turned 90 deg: sigma_min");
    /* rigid motion: a rotation (axis (1, 2, 2)/3, 0.9 rad) and a
       translation (5, -3, 7) of every line keep det (the adjoint map has
       det 1) */
    octahedral(1.3, 0.8, 1.1, 0.4, lines, &exp_det);
    tsg_line_index(6, lines, L, NULL, sv, &info);
    {
        const double ax[3] = { 1.0 / 3, 2.0 / 3, 2.0 / 3 }, th = 0.9, t[3] = { 5, -3, 7 };
        double R[3][3], c = cos(th), s = sin(th);
        int a, b;
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                R[a][b] = (a == b ? c : 0) + (1 - c) * ax[a] * ax[b];
        R[0][1] -= s * ax[2], R[0][2] += s * ax[1], R[1][0] += s * ax[2];
        R[1][2] -= s * ax[0], R[2][0] -= s * ax[1], R[2][1] += s * ax[0];
        for (k = 0; k < 6; k++) {
            double *l = lines + 6 * k, *o = moved + 6 * k;
            for (a = 0; a < 3; a++) {
                o[a] = R[a][0] * l[0] + R[a][1] * l[1] + R[a][2] * l[2];
                o[3 + a] = R[a][0] * l[3] + R[a][1] * l[4] + R[a][2] * l[5];
            }
            /* s0' = R s0 + t x R s */
            o[3] += t[1] * o[2] - t[2] * o[1];
            o[4] += t[2] * o[0] - t[0] * o[2];
            o[5] += t[0] * o[1] - t[1] * o[0];
        }
        tsg_line_index(6, moved, L, NULL, sv, &i2);
        test_rel(i2.det, info.det, 1e-12, "octahedral platform moved rigidly: det unchanged");
        test_int((long)i2.rank, 6, "octahedral platform moved rigidly: rank 6");
        test_le(1e-3, fabs(i2.sigma_min / info.sigma_min - 1),
                "octahedral platform moved rigidly: sigma_min depends on the origin (as "
                "documented)");
    }
    /* units: every length x 1000, the reference length too */
    for (k = 0; k < 6; k++) {
        size_t a;
        for (a = 0; a < 6; a++)
            moved[6 * k + a] = lines[6 * k + a] * (a < 3 ? 1 : 1000);
    }
    tsg_line_index(6, moved, L * 1000, NULL, sv, &i2);
    test_rel(i2.det, info.det, 1e-12, "octahedral platform in mm: det unchanged");
    test_rel(i2.sigma_min, info.sigma_min, 1e-12, "octahedral platform in mm: sigma_min unchanged");
}

/* ---------------- the prism as a platform (Knight, Duffy et al.) ---------------- */

/* The three struts and the three lateral ties of Example 1, the legs
   between the top and bottom triangles: at an unloaded equilibrium the top
   triangle is balanced by the six legs' forces alone (the struts'
   compressions, the laterals' tensions), so the six lines are dependent:
   det J = 0.  Under the tops' load they need not be. */
static void prism_platform(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r = NULL;
    char msg[256];
    size_t k, i;
    if (!p || tsg_solve(p, &r, msg, sizeof msg) != TSG_OK) {
        test_int(0, 1, "Example 1 solves (%s)", msg);
        goto out;
    }
    for (k = 0; k < 2; k++) {
        const tsg_step *s = tsg_result_step(r, k ? tsg_result_nsteps(r) - 1 : 0);
        const tsg_model *m = tsg_result_model(r);
        double lines[36], sv[6];
        tsg_line_index_info info;
        for (i = 0; i < 3; i++) {
            const tsg_tie *t = tsg_model_tie(m, 6 + i); /* L1-L3 */
            double p1[3], p2[3];
            line(s->E + 3 * i, s->A + 3 * i, lines + 6 * i);
            memcpy(p1, (t->end1 == TSG_TOP ? s->A : s->E) + 3 * t->strut1, sizeof p1);
            memcpy(p2, (t->end2 == TSG_TOP ? s->A : s->E) + 3 * t->strut2, sizeof p2);
            line(p1, p2, lines + 18 + 6 * i);
        }
        tsg_line_index(6, lines, 100, NULL, sv, &info);
        if (k == 0) {
            test_int((long)info.rank, 5,
                     "Example 1 unloaded: struts and laterals dependent, "
                     "rank 5");
            test_le(info.sigma_min, 1e-13, "Example 1 unloaded: sigma_min of the six legs");
        } else {
            test_int((long)info.rank, 6, "Example 1 at 10 N: the six legs independent");
            test_le(1e-2, info.det, "Example 1 at 10 N: det of the six legs");
        }
    }
out:
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- the structure's index ---------------- */

/* tsg_tie_line_index with its status checked against want. */
static void index_of(const tsg_model *m, const double *q, double *sv, tsg_line_index_info *info,
                     char *d, size_t dlen, tsg_status want, const char *label)
{
    tsg_status st = tsg_tie_line_index(m, q, NULL, sv, info, d, dlen);
    test_int(st, want, "%s: status %s (%s)", label, tsg_strerror(want), d);
}

static tsg_result *solve_file(const char *path, size_t steps)
{
    tsg_problem *p = load(path);
    tsg_result *r = NULL;
    char msg[256] = "";
    if (p && steps)
        tsg_problem_set_steps(p, steps);
    if (!p || tsg_solve(p, &r, msg, sizeof msg) != TSG_OK)
        test_int(0, 1, "%s solves (%s)", path, msg);
    tsg_problem_free(p);
    return r;
}

/* The index of Example 2's final state (no rigid motion) by other code:
   dw/dq from tsg_constraint_gradient (the energy module), the metric of
   the points' displacements from central differences of tsg_model_points
   (step 1e-5: error 1e-10 relative), sigma^2 as the eigenvalues of
   L^-1 C^T C L^-T / lmax^2 (tsg_symm_eigenvalues); and the ties' elastic
   stiffness in that metric, every k = 0.5: lambda_min = k lmax^2 sigma_min^2. */
static void independent(void)
{
    tsg_result *r = solve_file("problems/example2.json", 0);
    const tsg_step *s;
    const tsg_model *m;
    double C[12 * 8], G[64], Lc[64], Li[64], M[64], work[24], eig[8], sv[8], lmax = 100;
    size_t free_[8], nf = 0, i, a, b, c;
    tsg_line_index_info info;
    char d[256];
    if (!r)
        return;
    s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
    m = tsg_result_model(r);
    index_of(m, s->q, sv, &info, d, sizeof d, TSG_OK, "Example 2 index");
    for (i = 0; i < 16; i++)
        if (!(tsg_model_fixed(m, i / 4) & (1u << (i % 4))))
            free_[nf++] = i;
    memset(C, 0, sizeof C);
    for (i = 0; i < 12; i++) {
        size_t idx[TSG_CON_NNZ], nnz, k;
        double val[TSG_CON_NNZ];
        nnz = tsg_constraint_gradient(m, TSG_CON_TENSION, s->q, i, idx, val);
        for (k = 0; k < nnz; k++)
            for (a = 0; a < nf; a++)
                if (free_[a] == idx[k])
                    C[i * nf + a] = val[k];
    }
    {
        const double h = 1e-5;
        double dP[8][24];
        for (a = 0; a < nf; a++) {
            double qp[16], qm[16], Ep[12], Ap[12], Em[12], Am[12];
            memcpy(qp, s->q, sizeof qp);
            memcpy(qm, s->q, sizeof qm);
            qp[free_[a]] += h;
            qm[free_[a]] -= h;
            tsg_model_points(m, qp, Ep, Ap);
            tsg_model_points(m, qm, Em, Am);
            for (c = 0; c < 12; c++) {
                dP[a][c] = (Ep[c] - Em[c]) / (2 * h);
                dP[a][12 + c] = (Ap[c] - Am[c]) / (2 * h);
            }
        }
        for (a = 0; a < nf; a++)
            for (b = 0; b < nf; b++) {
                double sum = 0;
                for (c = 0; c < 24; c++)
                    sum += dP[a][c] * dP[b][c];
                G[a * nf + b] = sum / (lmax * lmax);
            }
    }
    /* Cholesky G = L L^T and L^-1 */
    memset(Lc, 0, sizeof Lc);
    for (a = 0; a < nf; a++)
        for (b = 0; b <= a; b++) {
            double sum = G[a * nf + b];
            for (c = 0; c < b; c++)
                sum -= Lc[a * nf + c] * Lc[b * nf + c];
            Lc[a * nf + b] = a == b ? sqrt(sum) : sum / Lc[b * nf + b];
        }
    memset(Li, 0, sizeof Li);
    for (b = 0; b < nf; b++)
        for (a = b; a < nf; a++) {
            double sum = a == b ? 1 : 0;
            for (c = b; c < a; c++)
                sum -= Lc[a * nf + c] * Li[c * nf + b];
            Li[a * nf + b] = sum / Lc[a * nf + a];
        }
    /* M = L^-1 (C^T C) L^-T / lmax^2 */
    for (a = 0; a < nf; a++)
        for (b = 0; b < nf; b++) {
            double sum = 0;
            size_t u, v;
            for (u = 0; u < nf; u++)
                for (v = 0; v < nf; v++) {
                    double ctc = 0;
                    for (i = 0; i < 12; i++)
                        ctc += C[i * nf + u] * C[i * nf + v];
                    sum += Li[a * nf + u] * ctc * Li[b * nf + v];
                }
            M[a * nf + b] = sum / (lmax * lmax);
        }
    tsg_symm_eigenvalues(M, nf, work, eig);
    for (a = 0; a < nf; a++) /* sort descending */
        for (b = a + 1; b < nf; b++)
            if (eig[b] > eig[a]) {
                double t = eig[a];
                eig[a] = eig[b];
                eig[b] = t;
            }
    for (a = 0; a < nf; a++)
        test_rel(sv[a] * sv[a], eig[a], 1e-8,
                 "Example 2 index: sigma_%zu^2 = eigenvalue of the independent C^T C in the "
                 "metric",
                 a + 1);
    /* the elastic stiffness sum k grad w grad w^T, k = 0.5: its least
       eigenvalue in the metric (energy per squared motion, as
       tsg_path_point.min_eig) is k lmax^2 sigma_min^2 */
    test_rel(0.5 * eig[nf - 1] * lmax * lmax, 0.5 * lmax * lmax * info.sigma_min * info.sigma_min,
             1e-8,
             "Example 2: least eigenvalue of the ties' elastic stiffness = k L^2 "
             "sigma_min^2 (N mm)");
    tsg_result_free(r);
}

static void structure(void)
{
    tsg_result *r = solve_file("problems/example1.json", 0);
    tsg_model *mm = NULL;
    tsg_line_index_info i0, i1, i2, i3;
    char d[256];
    double sv0[12], sv1[12], sv2[12], sv3[12], qm[12], qs[12];
    size_t k;
    if (!r)
        return;
    {
        const tsg_step *s0 = tsg_result_step(r, 0);
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        const tsg_model *m = tsg_result_model(r);
        /* unloaded: the self-stress makes the 9 x 9 tie matrix singular
           (C^T t = 0 with every tension positive) */
        index_of(m, s0->q, sv0, &i0, d, sizeof d, TSG_OK, "Example 1 unloaded index");
        test_int((long)i0.nrigid, 3, "Example 1 index: the 3 planar rigid motions projected out");
        test_int((long)i0.dim, 9, "Example 1 index: 12 free coordinates less 3: 9 motions");
        test_int((long)i0.nlines, 9, "Example 1 index: 9 lines");
        test_int((long)i0.rank, 8,
                 "Example 1 unloaded: rank 8: a first-order mechanism, held by "
                 "the prestress");
        test_le(i0.sigma_min, 1e-14, "Example 1 unloaded: sigma_min");
        index_of(m, s->q, sv1, &i1, d, sizeof d, TSG_OK, "Example 1 at 10 N index");
        test_int((long)i1.rank, 9, "Example 1 at 10 N: rank 9");
        /* a planar rigid motion of the state */
        tsg_model_rigid_motion(m, s->q, 0.7, 13, -5, qm);
        tsg_tie_line_index(m, qm, NULL, sv2, &i2, d, sizeof d);
        for (k = 0; k < 9; k++)
            test_rel(sv2[k], sv1[k], 1e-12,
                     "Example 1 at 10 N turned 0.7 rad and moved: "
                     "sigma_%zu unchanged",
                     k + 1);
        /* in metres */
        {
            tsg_prism pr = { 3, 0.1, 0.5e3, 0.035, 0.3e3, 0.052, 1e3, 0.08 };
            if (tsg_model_from_prism(&pr, &mm) == TSG_OK) {
                memcpy(qs, s->q, sizeof qs);
                for (k = 0; k < 3; k++) {
                    qs[4 * k] *= 1e-3;
                    qs[4 * k + 1] *= 1e-3;
                }
                tsg_tie_line_index(mm, qs, NULL, sv3, &i3, d, sizeof d);
                for (k = 0; k < 9; k++)
                    test_rel(sv3[k], sv1[k], 1e-12,
                             "Example 1 at 10 N in metres: sigma_%zu "
                             "unchanged",
                             k + 1);
                test_rel(i3.det, i1.det, 1e-11, "Example 1 at 10 N in metres: det unchanged");
            }
        }
    }
    tsg_model_free(mm);
    tsg_result_free(r);
}

/* Slack cables hold nothing: cable_slack.json at 20 N has slack cables,
   and the index counts only the taut ones. */
static void slack(void)
{
    tsg_result *r = solve_file("problems/cable_slack.json", 0);
    const tsg_step *s;
    tsg_line_index_info info;
    char d[256];
    double sv[12];
    if (!r)
        return;
    s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
    test_le(1, (double)s->nslack, "cable_slack at 20 N: slack cables");
    index_of(tsg_result_model(r), s->q, sv, &info, d, sizeof d, TSG_OK, "cable_slack index");
    test_int((long)info.nlines, 9 - (long)s->nslack, "cable_slack: lines = the taut cables");
    tsg_result_free(r);
}

static void bad(void)
{
    tsg_model *m = tsg_model_alloc(2);
    char d[256];
    tsg_line_index_info info;
    double q[8] = { 0, 0, 0.1, 0.2, 10, 0, -0.1, 0.3 };
    tsg_model_set_length(m, 0, 1);
    tsg_model_set_length(m, 1, 1);
    index_of(m, q, NULL, &info, d, sizeof d, TSG_EINVAL, "index of a structure with no tie");
    test_int(strstr(d, "no tie") != NULL, 1, "no tie: message (%s)", d);
    q[2] = NAN;
    index_of(m, q, NULL, &info, d, sizeof d, TSG_EINVAL, "index at a NaN coordinate");
    tsg_model_free(m);
}

/* The index as a field of every state of tsg_solve (tsg_step.line_index)
   against tsg_tie_line_index called here on the state's q: the same
   number wherever the stability class was computed (every state with
   "output": all, Example 2's steps; the states between Example 1's are
   the start and the steps), NaN where it was not; and NaN for a model of
   nodes, whose coordinates the index does not know (the free prism). */
static void state_field(void)
{
    static const char *const files[] = { "problems/example1.json", "problems/example2.json" };
    size_t f, i, nchecked = 0;
    for (f = 0; f < 2; f++) {
        tsg_result *r = solve_file(files[f], 0);
        double worst = 0;
        int nan_ok = 1;
        if (!r)
            continue;
        for (i = 0; i < tsg_result_nsteps(r); i++) {
            const tsg_step *s = tsg_result_step(r, i);
            tsg_line_index_info info;
            if (!(s->computed & TSG_OUTPUT_STABILITY)) {
                nan_ok &= isnan(s->line_index);
                continue;
            }
            if (tsg_tie_line_index(tsg_result_model(r), s->q, NULL, NULL, &info, NULL, 0) !=
                TSG_OK) {
                nan_ok &= isnan(s->line_index);
                continue;
            }
            worst =
                fmax(worst, fabs(s->line_index - info.sigma_min) / fmax(info.sigma_min, DBL_MIN));
            nchecked++;
        }
        test_le(worst, 1e-14, "%s: tsg_step.line_index against tsg_tie_line_index at each state",
                files[f]);
        test_int(nan_ok, 1, "%s: line_index NaN where the class was not computed", files[f]);
        tsg_result_free(r);
    }
    test_int(nchecked >= 2, 1, "states with the index checked: %zu", nchecked);
    {
        tsg_result *r = solve_file("tests/nodes/free_prism.json", 0);
        if (r) {
            test_int(isnan(tsg_result_step(r, tsg_result_nsteps(r) - 1)->line_index), 1,
                     "a model of nodes: line_index NaN (the index is of the thesis' model)");
            tsg_result_free(r);
        }
    }
}

int main(void)
{
    state_field();
    hand();
    platform();
    prism_platform();
    independent();
    structure();
    slack();
    bad();
    return test_summary("line_index");
}
