/* SPDX-License-Identifier: MIT */
/* The thesis reproduced: every number of Section 2.5, Example 1 (Section 4.3),
   Example 2 (Section 4.4) and Example 3 (Section 4.5), solved from the
   bundled problem files with Newton along the thesis' load path.

   Tolerances: a tabulated value is compared at its printed precision, one
   unit in its last printed digit (docs/model.md erratum 7: some entries are
   truncated, not rounded), unless a comment says otherwise.  Example 1 has
   free bases, so its states are compared modulo the planar rigid motion
   that best fits the thesis' points (docs/model.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"
#include "tsg.h"
#include "tsg_contact.h"

/* The thesis solved with Matlab's fsolve, whose default step tolerance
   (TolX = 1e-6) leaves its angles uncertain by about 1e-6 rad: the tops of a
   strut of length Ls carry up to 1e-6 Ls beyond the rounding of the printed
   digit.  Observed: Example 2's Table 4.13 differs from the exact equilibrium
   by up to 1.12e-4 mm at Ls = 100 mm, while its Table 4.12 angles agree to
   1e-4 rad.  Used for the tops of the loaded final states only. */
#define FSOLVE_TOLX 1e-6

static int check_solved_point(double obs, const char *printed, double strut_length, const char *fmt,
                              ...) __attribute__((format(printf, 4, 5)));
static int check_solved_point(double obs, const char *printed, double strut_length, const char *fmt,
                              ...)
{
    double unit, exp = printed_value(printed, &unit), tol = unit + FSOLVE_TOLX * strut_length;
    char label[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(label, sizeof label, fmt, ap);
    va_end(ap);
    return test_abs(obs, exp, tol * (1 + 1e-9), "%s = %s (+ fsolve TolX x Ls)", label, printed);
}

static const tsg_step *last(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

static double deg(double rad)
{
    return rad * 180 / M_PI;
}

/* Every stored state verified: residual and Newton's third law at round-off
   (relative 1e-10; the thesis reports its own below 1e-4). */
static void check_verified(const tsg_result *r, const char *label)
{
    double worst_res = 0, worst_n3 = 0;
    size_t i;
    for (i = 0; i < tsg_result_nsteps(r); i++) {
        const tsg_step *s = tsg_result_step(r, i);
        worst_res = fmax(worst_res, s->residual_max / s->residual_scale);
        worst_n3 = fmax(worst_n3, s->newton3_max / s->residual_scale);
    }
    test_le(worst_res, 1e-10, "%s: largest relative residual over the path", label);
    test_le(worst_n3, 1e-10, "%s: largest relative Newton's-third-law deviation", label);
}

/* ---------------- Section 2.5 ---------------- */

static void section2_5(void)
{
    tsg_problem *p = load("problems/section2_5.json");
    tsg_result *r;
    const tsg_step *s;
    if (!p)
        return;
    r = solve_checked(p, "Section 2.5");
    if (r) {
        s = last(r);
        /* eq. 2.57 */
        check_printed(deg(s->q[TSG_Q_EPS]), "72.5", "Section 2.5 eq. 2.57: eps (deg)");
        check_printed(deg(s->q[TSG_Q_BETA]), "-71.7", "Section 2.5 eq. 2.57: beta (deg)");
        /* eq. 2.47 at the answer, docs/model.md erratum 5 */
        check_printed(s->A[0], "-0.2373", "Section 2.5 top x (m, erratum 5)");
        check_printed(s->A[1], "-0.0750", "Section 2.5 top y (m, erratum 5)");
        check_printed(s->A[2], "0.0236", "Section 2.5 top z (m, erratum 5)");
        /* reactions (after eq. 2.72) */
        check_printed(s->reaction_force[0], "2", "Section 2.5 reaction Rx (N)");
        check_printed(s->reaction_force[1], "0", "Section 2.5 reaction Ry (N)");
        check_printed(s->reaction_force[2], "2", "Section 2.5 reaction Rz (N)");
        check_printed(s->reaction_moment[0], "0", "Section 2.5 reaction RMx (N m)");
        check_printed(s->reaction_moment[1], "0.432", "Section 2.5 reaction RMy (N m)");
        check_printed(s->reaction_moment[2], "-0.136", "Section 2.5 reaction RMz (N m)");
        /* eqs. 2.83-2.84: g1 = g2 = 0 is the Newton's-third-law check, to
           the solver's tolerance: ftol (1e-12, the default) times the
           residual's scale (0.71 N m here: |F| Ls) */
        test_le(s->newton3_max, 1e-12 * s->residual_scale,
                "Section 2.5 eqs. 2.83-2.84: g1, g2 vanish (N m)");
        /* closed form for this strut (Fy = 0): Pi = -Ls (Fx sin b + Fz cos e cos b)
           - Me e - Mb b, so Pi_ee = Fz Ls ce cb, Pi_bb = Ls (Fx sb + Fz ce cb),
           Pi_eb = -Fz Ls se sb; eq. 2.57 has det < 0: a saddle of index 1
           (docs/model.md erratum 8) */
        {
            const double Ls = 0.25, Fx = -2, Fz = -2, e = s->q[TSG_Q_EPS], b = s->q[TSG_Q_BETA];
            double hee = Fz * Ls * cos(e) * cos(b), hbb = Ls * (Fx * sin(b) + Fz * cos(e) * cos(b));
            double heb = -Fz * Ls * sin(e) * sin(b), det = hee * hbb - heb * heb;
            test_le(det, -1e-3,
                    "Section 2.5: closed-form Hessian determinant at eq. 2.57 (N^2 m^2)");
            test_int(s->stab_class, TSG_STAB_SADDLE, "Section 2.5: eq. 2.57 is a saddle");
            test_int((long)s->stab_index, 1, "Section 2.5: of index 1");
            /* the eigenvalues are those of D H D, D = diag(1 / cos beta, 1)
               on the angles (tsg_verify.h): their product is det / cos^2 beta */
            test_abs(s->eig[0] * s->eig[1], det / (cos(b) * cos(b)), 1e-12,
                     "Section 2.5: product of the eigenvalues equals the closed-form det "
                     "of D H D");
        }
        check_verified(r, "Section 2.5");
        tsg_result_free(r);
    }
    /* Table 2.1: other starts reach other equilibria */
    {
        static const char *table[3][4] = { { "35", "-20", "18.7", "20.7" },
                                           { "125", "30", "107.5", "71.7" },
                                           { "135", "15", "161.3", "-20.7" } };
        size_t i;
        for (i = 0; i < 3; i++) {
            double q[4] = { 0, 0, strtod(table[i][0], NULL) * M_PI / 180,
                            strtod(table[i][1], NULL) * M_PI / 180 };
            tsg_problem_start_q(p, q);
            r = solve_checked(p, "Section 2.5, Table 2.1");
            if (!r)
                continue;
            s = last(r);
            check_printed(deg(s->q[TSG_Q_EPS]), table[i][2], "Table 2.1 start (%s, %s): eps (deg)",
                          table[i][0], table[i][1]);
            check_printed(deg(s->q[TSG_Q_BETA]), table[i][3],
                          "Table 2.1 start (%s, %s): beta (deg)", table[i][0], table[i][1]);
            tsg_result_free(r);
        }
    }
    tsg_problem_free(p);
}

/* ---------------- Example 1 ---------------- */

/* Best planar rigid motion (theta, tx, ty) taking the points of s (bases and
   tops, x and y) onto the thesis' points ref (6 per strut: E then A). */
static void example1(void)
{
    /* Table 4.2 (unloaded) and Table 4.6 (final), columns struts 1-3 */
    static const char *E0[3][3] = { { "33.0568", "0", "0" },
                                    { "-16.5284", "28.6280", "0" },
                                    { "-16.5284", "-28.6280", "0" } };
    static const char *A0[3][3] = { { "-19.7819", "11.4211", "84.1287" },
                                    { "0", "-22.8422", "84.1287" },
                                    { "19.7819", "11.4211", "84.1287" } };
    static const char *Q0[3][4] = { { "33.0568", "0", "-0.1349", "-0.5567" },
                                    { "-16.5284", "28.6280", "0.5491", "0.1660" },
                                    { "-16.5284", "-28.6280", "-0.4443", "0.3716" } };
    static const char *Q1[3][4] = { { "40.8573", "-0.0053", "-0.0269", "-0.7434" },
                                    { "-20.4241", "35.3861", "0.6808", "0.3271" },
                                    { "-20.4332", "-35.3808", "-0.6643", "0.3635" } };
    static const char *A1[3][3] = { { "-26.8241", "1.9750", "73.5888" },
                                    { "11.7016", "-24.2179", "73.5888" },
                                    { "15.1224", "22.2429", "73.5888" } };
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r;
    const tsg_step *s0, *s;
    double yin[4], refE[9], refA[9], th, tx, ty, qf[12], Ef[9], Af[9], fit = 0;
    size_t j, c, i;
    if (!p || !(r = solve_checked(p, "Example 1"))) {
        tsg_problem_free(p);
        return;
    }
    test_int(tsg_result_rigid_mask(r), 7,
             "Example 1: free bases, vertical loads: x, y, rotation are rigid motions");
    test_int((long)tsg_result_ngauge(r), 3, "Example 1: three gauge coordinates held");
    tsg_result_yin(r, yin);
    check_printed(yin[0], "33.0568", "Example 1 Section 4.3.1: R_B (mm)");
    check_printed(yin[1], "22.8422", "Example 1 Section 4.3.1: R_T (mm)");
    check_printed(yin[3], "84.1287", "Example 1 Section 4.3.1: H (mm)");
    s0 = tsg_result_step(r, 0);
    for (j = 0; j < 3; j++)
        for (c = 0; c < 3; c++) {
            check_printed(s0->E[3 * j + c], E0[j][c], "Example 1 Table 4.2: E%zu[%zu]", j + 1, c);
            check_printed(s0->A[3 * j + c], A0[j][c], "Example 1 Table 4.2: A%zu[%zu]", j + 1, c);
        }
    for (j = 0; j < 3; j++)
        for (c = 0; c < 4; c++)
            check_printed(s0->q[4 * j + c], Q0[j][c], "Example 1 Table 4.4: strut %zu q[%zu]",
                          j + 1, c);
    /* final state, modulo the planar rigid motion that best fits Table 4.6 */
    s = last(r);
    for (j = 0; j < 3; j++)
        for (c = 0; c < 3; c++) {
            refE[3 * j + c] = c == 2 ? 0 : strtod(Q1[j][c], NULL);
            refA[3 * j + c] = strtod(A1[j][c], NULL);
        }
    planar_fit(s->E, s->A, refE, refA, 3, &th, &tx, &ty);
    tsg_model_rigid_motion(tsg_problem_model(p), s->q, th, tx, ty, qf);
    tsg_model_points(tsg_problem_model(p), qf, Ef, Af);
    for (i = 0; i < 9; i++)
        fit = fmax(fit, fmax(fabs(Ef[i] - refE[i]), fabs(Af[i] - refA[i])));
    /* the thesis' coordinates are printed to 1e-4 mm */
    test_le(fit, 1e-4, "Example 1 Table 4.6: largest point deviation after the planar fit (mm)");
    for (j = 0; j < 3; j++)
        for (c = 0; c < 4; c++)
            check_printed(qf[4 * j + c], Q1[j][c], "Example 1 Table 4.5 (fitted): strut %zu q[%zu]",
                          j + 1, c);
    for (j = 0; j < 3; j++)
        for (c = 0; c < 3; c++)
            check_printed(Af[3 * j + c], A1[j][c], "Example 1 Table 4.6 (fitted): A%zu[%zu]", j + 1,
                          c);
    /* Section 4.3.2, strut 2 in the last position (tie order T1-T3, B1-B3, L1-L3) */
    {
        const double *w = s->tie_length, *t = s->tie_tension;
        double r2[3], FT2[3], FT1[3], FL2[3], F2[3] = { 0, 0, -10 }, sum[3] = { 0 };
        double lines[3][3], mom[4][3];
        static const char *S_T2[3] = { "0.0734", "0.9973", "0" };
        static const char *S_T1[3] = { "0.8270", "-0.5622", "0" };
        static const char *S_L2[3] = { "-0.3964", "-0.1377", "-0.9077" };
        static const char *vFT2[3] = { "0.4254", "5.7776", "0" };
        static const char *vFT1[3] = { "4.7908", "-3.2572", "0" };
        static const char *vFL2[3] = { "-0.4247", "-0.1475", "-0.9725" };
        static const char *vr[3] = { "32.1257", "-59.6039", "73.5888" };
        static const char *m_F[3] = { "596.0394", "321.2574", "0" };
        static const char *m_T2[3] = { "-425.1663", "31.3041", "210.9646" };
        static const char *m_T1[3] = { "239.6931", "352.5526", "180.9136" };
        static const char *m_L2[3] = { "68.82", "-0.0089", "-30.0510" };
        check_printed(w[1], "46.5865", "Example 1 Section 4.3.2: T2 (mm)");
        check_printed(t[1], "5.7932", "Example 1 eq. 4.6: |F_T2| (N)");
        check_printed(w[0], "46.5865", "Example 1 Section 4.3.2: T1 (mm)");
        check_printed(t[0], "5.7932", "Example 1 eq. 4.11: |F_T1| (N)");
        check_printed(w[7], "81.0714", "Example 1 Section 4.3.2: L2 (mm)");
        check_printed(t[7], "1.0714", "Example 1 eq. 4.16: |F_L2| (N)");
        /* lines in the thesis' frame: A2->A3, A1->A2, A2->E3 */
        for (c = 0; c < 3; c++) {
            r2[c] = Af[3 + c] - Ef[3 + c];
            lines[0][c] = (Af[6 + c] - Af[3 + c]) / w[1];
            lines[1][c] = (Af[3 + c] - Af[c]) / w[0];
            lines[2][c] = (Ef[6 + c] - Af[3 + c]) / w[7];
            FT2[c] = t[1] * lines[0][c];
            FT1[c] = t[0] * lines[1][c];
            FL2[c] = t[7] * lines[2][c];
        }
        for (c = 0; c < 3; c++) {
            check_printed(r2[c], vr[c], "Example 1 eq. 4.2: r[%zu] (mm)", c);
            check_printed(lines[0][c], S_T2[c], "Example 1 eq. 4.7: S_A2A3[%zu]", c);
            check_printed(lines[1][c], S_T1[c], "Example 1 eq. 4.12: S_A1A2[%zu]", c);
            check_printed(lines[2][c], S_L2[c], "Example 1 eq. 4.17: S_A2E3[%zu]", c);
            check_printed(FT2[c], vFT2[c], "Example 1 eq. 4.8: F_T2[%zu] (N)", c);
            check_printed(FT1[c], vFT1[c], "Example 1 eq. 4.13: F_T1[%zu] (N)", c);
            check_printed(FL2[c], vFL2[c], "Example 1 eq. 4.18: F_L2[%zu] (N)", c);
        }
        /* the moments about E2 of eq. 4.1: the thesis multiplied factors
           rounded to 1e-4 (|r| ~ 100 mm, |F| ~ 10 N), so each product carries
           up to 100 * 5e-5 + 10 * 5e-5 = 5.5e-3 N mm of rounding: tolerance 1e-2 */
        {
            const double *Fs[4] = { F2, FT2, FT1, FL2 };
            const char **refs[4] = { m_F, m_T2, m_T1, m_L2 };
            const char *names[4] = { "r x F", "r x F_T2", "r x F_T1", "r x F_L2" };
            size_t k;
            for (k = 0; k < 4; k++) {
                mom[k][0] = r2[1] * Fs[k][2] - r2[2] * Fs[k][1];
                mom[k][1] = r2[2] * Fs[k][0] - r2[0] * Fs[k][2];
                mom[k][2] = r2[0] * Fs[k][1] - r2[1] * Fs[k][0];
                for (c = 0; c < 3; c++)
                    test_abs(mom[k][c], strtod(refs[k][c], NULL), 1e-2,
                             "Example 1 eq. 4.1: %s [%zu] (N mm) = %s", names[k], c, refs[k][c]);
            }
            /* the balance vanishes to the solver's tolerance: the residual
               is within ftol (1e-12) of its scale, and this sum is a moment
               of the same forces */
            for (c = 0; c < 3; c++) {
                sum[c] = mom[0][c] + mom[1][c] - mom[2][c] + mom[3][c];
                test_abs(sum[c], 0, 1e-12 * s->residual_scale,
                         "Example 1 eq. 4.1: sum of moments about E2 [%zu]", c);
            }
        }
    }
    /* the thesis' final equilibrium is a saddle (docs/model.md erratum 8): along
       the path the symmetric branch loses stability between 9 N and 10 N */
    test_int(tsg_result_step(r, 9)->stab_class, TSG_STAB_MINIMUM,
             "Example 1 at 9 N: the symmetric state is a minimum");
    test_int(s->stab_class, TSG_STAB_SADDLE, "Example 1 at 10 N: the thesis' state is a saddle");
    test_int((long)s->stab_index, 2,
             "Example 1 at 10 N: two descent directions (a pair, by the 3-fold symmetry)");
    test_int((long)s->rigid_modes, 3, "Example 1: rigid modes counted apart");
    /* contact: the thesis' own Table 4.6 puts the axes of struts 1 and 2
       1.8720 mm apart at 10 N (closest points of the two segments, computed
       from the printed coordinates; rigid motion does not change it): any
       strut thicker than that would pass through its neighbour */
    test_abs(s->strut_distance, 1.8720, 2e-3,
             "Example 1 at 10 N: least distance between strut axes (mm, from Table 4.6)");
    /* the three pairs are equally close by the 3-fold symmetry, so which
       one is reported is round-off: struts 1 and 2 are as close as the
       reported pair, to 1e-9 relative (segment distance from the state's
       points) */
    test_abs(tsg_segment_distance(s->E, s->A, s->E + 3, s->A + 3, NULL, NULL) / s->strut_distance,
             1, 1e-9,
             "Example 1 at 10 N: struts 1 and 2 are among the closest (pair %zu-%zu "
             "reported)",
             s->strut_pair[0] + 1, s->strut_pair[1] + 1);
    test_int(s->touching, 1, "Example 1 at 10 N: flagged as touching for a 1 mm strut radius");
    check_verified(r, "Example 1");
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- Example 2 ---------------- */

static void example2(void)
{
    static const char *A0[4][3] = { { "-29.1701", "29.1701", "64.7280" },
                                    { "-29.1701", "-29.1701", "64.7280" },
                                    { "29.1701", "-29.1701", "64.7280" },
                                    { "29.1701", "29.1701", "64.7280" } };
    static const char *E0[4][2] = {
        { "41.2528", "0" }, { "0", "41.2528" }, { "-41.2528", "0" }, { "0", "-41.2528" }
    };
    static const char *Q0[4][2] = { { "-0.4234", "-0.7813" },
                                    { "0.8275", "-0.2960" },
                                    { "0.4234", "0.7813" },
                                    { "-0.8275", "0.2960" } };
    static const char *Q1[4][2] = { { "-0.4689", "-0.2916" },
                                    { "0.6311", "0.1598" },
                                    { "0.8140", "1.2136" },
                                    { "-1.1716", "0.5948" } };
    static const char *A1[4][3] = { { "12.5079", "43.2859", "85.4404" },
                                    { "15.9151", "-16.9992", "79.7083" },
                                    { "52.4370", "-25.4176", "24.0035" },
                                    { "56.0322", "35.0631", "32.1911" } };
    /* Table 4.14, columns A4A1 A4A3 A4E1 E4E1 E4E3 E4A3 (global frame) */
    static const char *T414[6][6] = {
        { "-0.6284", "0.1187", "0.7688", "23.135", "-63.305", "28.685" },
        { "-0.0588", "-0.9892", "-0.1339", "27.1493", "5.6108", "-53.3677" },
        { "-0.297", "-0.704", "-0.646", "0", "26.6442", "-29.0214" },
        { "0.7071", "0.7071", "0", "0", "0", "29.1701" },
        { "-0.7071", "0.7071", "0", "0", "0", "-29.1701" },
        { "0.8768", "0.2648", "0.4014", "-16.5576", "0", "36.1708" }
    };
    /* Table 4.15, the same lines in the joint frame C of strut 4 */
    static const char *T415[6][6] = {
        { "-0.628", "-0.662", "0.408", "54.8493", "-74.918", "-37.105" },
        { "-0.0588", "-0.2611", "-0.9635", "21.6248", "49.118", "-14.629" },
        { "-0.2965", "0.3217", "-0.8992", "-26.644", "25.824", "18.025" },
        { "0.7071", "0.2748", "0.6515", "0", "0", "0" },
        { "-0.7071", "0.2748", "0.6515", "0", "0", "0" },
        { "0.8768", "-0.2669", "0.4", "0", "0", "0" }
    };
    /* eq. 4.21 tensions, same order */
    static const char *F421[6] = { "14.6319", "10.5692", "4.9205", "9.1702", "9.1702", "9.9022" };
    /* ties of strut 4 in the model's order (T1-T4, B1-B4, L1-L4) and the sign
       that turns the tie's own line (first end to second) into the thesis' one */
    static const size_t tie[6] = { 3, 2, 11, 7, 6, 10 };
    static const double sign[6] = { 1, -1, 1, 1, -1, -1 };
    tsg_problem *p = load("problems/example2.json");
    tsg_result *r;
    const tsg_step *s0, *s;
    double yin[4];
    size_t j, c, k;
    if (!p || !(r = solve_checked(p, "Example 2"))) {
        tsg_problem_free(p);
        return;
    }
    test_int(tsg_result_rigid_mask(r), 0, "Example 2: fixed bases, no rigid motion");
    tsg_result_yin(r, yin);
    check_printed(yin[0], "41.2528", "Example 2 Section 4.4.1: R_B (mm)");
    check_printed(yin[1], "41.2528", "Example 2 Section 4.4.1: R_T (mm)");
    check_printed(yin[3], "64.7280", "Example 2 Section 4.4.1: H (mm)");
    s0 = tsg_result_step(r, 0);
    s = last(r);
    for (j = 0; j < 4; j++) {
        for (c = 0; c < 2; c++) {
            check_printed(s0->E[3 * j + c], E0[j][c], "Example 2 Table 4.8: E%zu[%zu]", j + 1, c);
            check_printed(s->E[3 * j + c], E0[j][c], "Example 2 Table 4.13: E%zu[%zu]", j + 1, c);
            check_printed(s0->q[4 * j + 2 + c], Q0[j][c], "Example 2 Table 4.10: strut %zu %s",
                          j + 1, c ? "beta" : "eps");
            check_printed(s->q[4 * j + 2 + c], Q1[j][c], "Example 2 Table 4.12: strut %zu %s",
                          j + 1, c ? "beta" : "eps");
        }
        for (c = 0; c < 3; c++) {
            check_printed(s0->A[3 * j + c], A0[j][c], "Example 2 Table 4.8: A%zu[%zu]", j + 1, c);
            check_solved_point(s->A[3 * j + c], A1[j][c], 100, "Example 2 Table 4.13: A%zu[%zu]",
                               j + 1, c);
        }
    }
    /* Table 4.11: the moments at each step are s/10 of Table 4.9 */
    for (k = 1; k <= 10; k++) {
        const tsg_step *sk = tsg_result_step(r, k);
        test_abs(sk->lv[TSG_LV * 1 + TSG_LV_MEPS], -90.0 * (double)k, 1e-9,
                 "Example 2 Table 4.11: strut 2 M_eps at step %zu (N mm)", k);
        test_abs(sk->lv[TSG_LV * 0 + TSG_LV_MBETA], 45.0 * (double)k, 1e-9,
                 "Example 2 Table 4.11: strut 1 M_beta at step %zu (N mm)", k);
    }
    /* Tables 4.14, 4.15 and eq. 4.21 for strut 4 */
    for (k = 0; k < 6; k++) {
        double line[6], cline[6];
        for (c = 0; c < 6; c++)
            line[c] = sign[k] * s->plucker[6 * tie[k] + c];
        tsg_plucker_to_joint(line, s->E + 9, s->q[4 * 3 + TSG_Q_EPS], cline);
        check_printed(s->tie_tension[tie[k]], F421[k], "Example 2 eq. 4.21: tension %zu (N)", k);
        for (c = 0; c < 6; c++) {
            check_printed(line[c], T414[k][c], "Example 2 Table 4.14: line %zu [%zu]", k, c);
            check_printed(cline[c], T415[k][c], "Example 2 Table 4.15: line %zu [%zu]", k, c);
        }
    }
    /* eqs. 4.23-4.24: RM_x = RM_y = 0 for strut 4, i.e. rows 4 and 5 of the
       C-frame balance vanish; our Newton's-third-law figure is their maximum */
    test_le(s->newton3_max, 1e-9, "Example 2 eqs. 4.23-4.24: RM_x = RM_y = 0 (N mm)");
    test_int(s->stab_class, TSG_STAB_MINIMUM, "Example 2: the final state is a minimum");
    check_verified(r, "Example 2");
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- Example 3 ---------------- */

static void example3(void)
{
    static const char *E0[6][2] = { { "39.9154", "0" },         { "19.9577", "34.5677" },
                                    { "-19.9577", "34.5677" },  { "-39.9154", "0" },
                                    { "-19.9577", "-34.5677" }, { "19.9577", "-34.5677" } };
    static const char *A0[6][3] = {
        { "-13.9169", "24.1047", "54.0468" }, { "-27.83", "0", "54.0468" },
        { "-13.916", "-24.1047", "54.0468" }, { "13.9169", "-24.1047", "54.0468" },
        { "27.8338", "0", "54.0468" },        { "13.9169", "24.1047", "54.0468" }
    };
    static const char *Q0[6][2] = { { "-0.4195", "-0.7381" }, { "0.5690", "-0.6402" },
                                    { "0.8264", "0.0756" },   { "0.4195", "0.7381" },
                                    { "-0.5690", "0.6402" },  { "-0.8264", "-0.0756" } };
    static const char *T420[6][3] = {
        { "2.0944", "3.4641", "2" },    { "3.1416", "0", "4" }, { "-2.0944", "-3.4641", "2" },
        { "-1.0472", "-3.4641", "-2" }, { "0", "0", "-4" },     { "1.0472", "3.4641", "-2" }
    };
    static const char *Q1[6][2] = { { "0.5952", "-0.7978" }, { "0.9542", "-0.0189" },
                                    { "0.6329", "0.7712" },  { "-0.5952", "0.7978" },
                                    { "-0.9542", "0.0189" }, { "-0.6329", "-0.7712" } };
    static const char *A1[6][3] = {
        { "-17.3515", "-31.3202", "46.2553" }, { "18.4484", "-30.6870", "46.2553" },
        { "35.7999", "0.6333", "46.2553" },    { "17.3515", "31.3202", "46.2553" },
        { "-18.4484", "30.6870", "46.2553" },  { "-35.7999", "-0.6333", "46.2553" }
    };
    tsg_problem *p = load("problems/example3.json");
    tsg_result *r;
    const tsg_step *s0, *s1, *s;
    double yin[4];
    size_t j, c;
    if (!p || !(r = solve_checked(p, "Example 3"))) {
        tsg_problem_free(p);
        return;
    }
    tsg_result_yin(r, yin);
    check_printed(yin[0], "39.9154", "Example 3 Section 4.5.1: R_B (mm)");
    check_printed(yin[1], "27.8338", "Example 3 Section 4.5.1: R_T (mm)");
    check_printed(yin[3], "54.0468", "Example 3 Table 4.18: H (mm, erratum 4)");
    s0 = tsg_result_step(r, 0);
    s1 = tsg_result_step(r, 1);
    s = last(r);
    for (j = 0; j < 6; j++) {
        double theta = atan2(s0->A[3 * j + 1], s0->A[3 * j]);
        for (c = 0; c < 2; c++) {
            check_printed(s0->E[3 * j + c], E0[j][c], "Example 3 Table 4.18: E%zu[%zu]", j + 1, c);
            check_printed(s->E[3 * j + c], E0[j][c], "Example 3 Table 4.22: E%zu[%zu]", j + 1, c);
            check_printed(s0->q[4 * j + 2 + c], Q0[j][c], "Example 3 Table 4.19: strut %zu %s",
                          j + 1, c ? "beta" : "eps");
            check_printed(s->q[4 * j + 2 + c], Q1[j][c], "Example 3 Table 4.21: strut %zu %s",
                          j + 1, c ? "beta" : "eps");
        }
        for (c = 0; c < 3; c++) {
            check_printed(s0->A[3 * j + c], A0[j][c], "Example 3 Table 4.18: A%zu[%zu]", j + 1, c);
            check_solved_point(s->A[3 * j + c], A1[j][c], 80, "Example 3 Table 4.22: A%zu[%zu]",
                               j + 1, c);
        }
        /* Table 4.20: theta_i of the unloaded tops (erratum 6), and the
           step-1 force components of magnitude 16 N / 4 */
        check_printed(theta, T420[j][0], "Example 3 Table 4.20: theta_%zu (rad)", j + 1);
        check_printed(s1->lv[TSG_LV * j + TSG_LV_F], T420[j][1], "Example 3 Table 4.20: F_x%zu (N)",
                      j + 1);
        check_printed(s1->lv[TSG_LV * j + TSG_LV_F + 1], T420[j][2],
                      "Example 3 Table 4.20: F_y%zu (N)", j + 1);
        check_printed(s1->lv[TSG_LV * j + TSG_LV_F + 2], "0", "Example 3 Table 4.20: F_z%zu (N)",
                      j + 1);
    }
    test_int(s->stab_class, TSG_STAB_MINIMUM, "Example 3: the final state is a minimum");
    check_verified(r, "Example 3");
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The thesis started each step from the previous equilibrium with fresh
   Newton steps; the default quadratic predictor, the secant one and the
   chord steps (newton_reuse) must reach the same states (the same branch),
   to 1e-9 relative in every coordinate. */
static void predictor_invariance(void)
{
    static const char *files[] = { "problems/example1.json", "problems/example2.json",
                                   "problems/example3.json" };
    static const struct {
        tsg_predictor predictor;
        double reuse;
        const char *name;
    } runs[] = { { TSG_PREDICT_QUADRATIC, 0.1, "quadratic predictor with chord steps" },
                 { TSG_PREDICT_SECANT, 0.1, "secant predictor with chord steps" },
                 { TSG_PREDICT_QUADRATIC, 0, "quadratic predictor, fresh Newton steps" },
                 /* a chord step whenever one passes, from the first step on
                    (which must still be fresh: no factorisation yet) */
                 { TSG_PREDICT_QUADRATIC, HUGE_VAL, "chord steps whenever one passes" } };
    size_t f, i, k, run;
    for (f = 0; f < 3; f++) {
        tsg_problem *p = load(files[f]);
        tsg_result *ref;
        if (!p)
            continue;
        tsg_problem_options(p)->predictor = TSG_PREDICT_NONE;
        tsg_problem_options(p)->newton_reuse = 0;
        ref = solve_checked(p, files[f]);
        for (run = 0; run < sizeof runs / sizeof runs[0]; run++) {
            tsg_result *r;
            double worst = 0;
            tsg_problem_options(p)->predictor = runs[run].predictor;
            tsg_problem_options(p)->newton_reuse = runs[run].reuse;
            r = solve_checked(p, files[f]);
            if (r && ref && tsg_result_nsteps(r) == tsg_result_nsteps(ref)) {
                size_t nq = 4 * tsg_model_nstruts(tsg_problem_model(p));
                for (k = 0; k < tsg_result_nsteps(r); k++)
                    for (i = 0; i < nq; i++) {
                        double a = tsg_result_step(r, k)->q[i], b = tsg_result_step(ref, k)->q[i];
                        worst = fmax(worst, fabs(a - b) / fmax(1, fabs(a)));
                    }
            } else {
                worst = HUGE_VAL;
            }
            test_le(worst, 1e-9,
                    "%s: %s and the thesis' start (previous state, fresh steps) agree at "
                    "every step",
                    files[f], runs[run].name);
            tsg_result_free(r);
        }
        tsg_result_free(ref);
        tsg_problem_free(p);
    }
}

/* The last state of each example's path, with the default options, at a
   relative residual within 10x of round-off (issue 17's target: 1e-13;
   scripts/ref_prism.c, a solver of the thesis' equations alone, reaches
   2e-16 to 8e-15 there, docs/benchmarks.md): Newton polishes the last
   state with one more step from its factorisation.  At the default ftol
   alone Example 1 stopped at 3.7e-13. */
static void final_residual(void)
{
    static const char *files[] = { "problems/example1.json", "problems/example2.json",
                                   "problems/example3.json" };
    size_t f;
    for (f = 0; f < 3; f++) {
        tsg_problem *p = load(files[f]);
        tsg_result *r = p ? solve_checked(p, files[f]) : NULL;
        const tsg_step *s = r ? last(r) : NULL;
        test_le(s ? s->residual_max / s->residual_scale : HUGE_VAL, 1e-13,
                "%s: the last state's relative residual within 10x of round-off", files[f]);
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

int main(void)
{
    final_residual();
    predictor_invariance();
    section2_5();
    example1();
    example2();
    example3();
    return test_summary("thesis");
}
