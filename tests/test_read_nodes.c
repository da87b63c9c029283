/* SPDX-License-Identifier: MIT */
/* The node problem format (src/io/read_nodes.c): the thesis' Examples 1-3
   written as nodes, tests/nodes/example{1,2,3}_nodes.json, read and solved,
   against the thesis format's problems/example{1,2,3}.json solved the same
   way (the same structure: the thesis' strut j is nodes 2j-1 (base) and 2j
   (top); Example 2's joint moments and Example 3's turning forces as loads
   on struts):
   - every node to 1e-10 of the longest strut at every state,
   - every tie's tension, every reaction at a supported node (the thesis
     model's reaction_force at its base) and every strut's axial force to
     1e-10 of the largest force of the path; the thesis model keeps no axial
     force, so its reference is computed here from the thesis state: the
     balance of the strut's top along the strut, N = -(sum of the tie
     forces on A_j + the top's share G / L of its loads) . s (the couple of
     a joint moment is normal to the strut),
   - the same convergence, load factor, slack ties, stability class and
     index at every state, the same first slack state and class changes;
   Examples 2 and 3 in the node format against the thesis' tables (Tables
   4.8, 4.12, 4.13, eq. 4.21; Tables 4.18, 4.21, 4.22) at the tolerances of
   tests/test_thesis.c; the result's JSON (tsg_write_json) of the node
   problem carries the nodes, the struts' forces and the reactions at the
   supported nodes; bad loads on struts refused with their messages. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

/* The axial force (compression positive) of strut j of a thesis state s
   of model m, from the balance of its top A_j along the strut: the ties'
   tensions toward their other ends and the top's share of the strut's
   loads, G / L by the lever rule (the couple of a joint moment is normal
   to the strut and adds nothing along it). */
static double thesis_axial_force(const tsg_model *m, const tsg_step *s, size_t j)
{
    const double L = tsg_model_length(m, j), *E = s->E + 3 * j, *A = s->A + 3 * j;
    double f[3], u[3];
    size_t i, k;
    for (k = 0; k < 3; k++) {
        u[k] = (A[k] - E[k]) / L;
        f[k] = s->lv[TSG_LV * j + TSG_LV_G + k] / L;
    }
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        int e;
        for (e = 0; e < 2; e++) {
            const size_t sj = e ? t->strut2 : t->strut1, so = e ? t->strut1 : t->strut2;
            const tsg_end end = e ? t->end2 : t->end1, other = e ? t->end1 : t->end2;
            const double *P = (other == TSG_TOP ? s->A : s->E) + 3 * so;
            double d[3], w;
            if (sj != j || end != TSG_TOP)
                continue;
            for (k = 0; k < 3; k++)
                d[k] = P[k] - A[k];
            w = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (k = 0; k < 3; k++)
                f[k] += s->tie_tension[i] * d[k] / w;
        }
    }
    return -(f[0] * u[0] + f[1] * u[1] + f[2] * u[2]);
}

/* The thesis format's problem `thesis` and its node-format twin `nodes`
   (strut j: nodes 2j-1, 2j), solved with Newton along the load path:
   every state equal to 1e-10 (positions over the longest strut, forces
   over the largest of the path).  ftol > 0: both solved to that ftol
   instead of the default.  The node result goes to *out (the caller frees
   it) unless out is NULL. */
static void compare_formats(const char *thesis, const char *nodes, const char *label, double ftol,
                            tsg_result **out)
{
    tsg_problem *pt = load(thesis), *pn = load(nodes);
    tsg_result *rt, *rn;
    if (ftol > 0 && pt && pn)
        tsg_problem_options(pt)->ftol = tsg_problem_options(pn)->ftol = ftol;
    rt = pt ? solve_checked(pt, thesis) : NULL;
    rn = pn ? solve_checked(pn, nodes) : NULL;
    if (out)
        *out = NULL;
    if (rt && rn) {
        const tsg_model *mt = tsg_result_model(rt), *mn = tsg_result_model(rn);
        const size_t ns = tsg_result_nsteps(rt), n = tsg_model_nstruts(mt),
                     nt = tsg_model_nties(mt);
        const double lmax = tsg_model_longest(mt);
        double xerr = 0, terr = 0, rerr = 0, ferr = 0, fmax_ = 0;
        int same = 1, same_class = 1;
        size_t i, j, k;
        test_int((long)tsg_result_nsteps(rn), (long)ns, "%s as nodes: as many states", label);
        test_int(tsg_model_is_general(mn), 1, "%s: read as a structure of nodes", nodes);
        test_int((long)tsg_model_nnodes(mn), (long)(2 * n), "%s as nodes: 2 nodes per strut",
                 label);
        for (i = 0; i < ns && i < tsg_result_nsteps(rn); i++) {
            const tsg_step *a = tsg_result_step(rt, i), *b = tsg_result_step(rn, i);
            for (k = 0; k < 6 * n; k++)
                xerr = fmax(xerr, fabs(a->nodes[k] - b->nodes[k]) / lmax);
            for (k = 0; k < nt; k++) {
                terr = fmax(terr, fabs(a->tie_tension[k] - b->tie_tension[k]));
                fmax_ = fmax(fmax_, fabs(a->tie_tension[k]));
            }
            for (j = 0; j < n; j++) {
                const double N = thesis_axial_force(mt, a, j);
                ferr = fmax(ferr, fabs(b->strut_force[j] - N));
                fmax_ = fmax(fmax_, fabs(N));
                for (k = 0; k < 3; k++) {
                    /* node 2j (0-based) is the base E_j; its top 2j + 1 is
                       unsupported */
                    rerr = fmax(
                        rerr, fmax(fabs(b->node_reaction[6 * j + k] - a->reaction_force[3 * j + k]),
                                   fabs(b->node_reaction[6 * j + 3 + k])));
                    fmax_ = fmax(fmax_, fabs(a->reaction_force[3 * j + k]));
                }
            }
            same &= a->converged == b->converged && a->load_factor == b->load_factor &&
                    a->nslack == b->nslack;
            same_class &= a->stab_class == b->stab_class && a->stab_index == b->stab_index;
        }
        test_le(xerr, 1e-10,
                "%s as nodes: every node of every state equals the thesis format's E_j, A_j "
                "(relative to the longest strut, %g)",
                label, lmax);
        test_le(terr, 1e-10 * fmax_,
                "%s as nodes: every tension equals the thesis format's (N; largest force %.6g)",
                label, fmax_);
        test_le(rerr, 1e-10 * fmax_,
                "%s as nodes: every reaction at a base equals the thesis model's reaction "
                "force, none at a top (N)",
                label);
        test_le(ferr, 1e-10 * fmax_,
                "%s as nodes: every strut's axial force equals the balance of the thesis "
                "state's top along the strut (N)",
                label);
        test_int(same, 1,
                 "%s as nodes: every state converged as the thesis format's, at the same "
                 "load factor with as many slack ties",
                 label);
        test_int(same_class, 1,
                 "%s as nodes: the stability class and index of every state are the thesis "
                 "format's",
                 label);
        test_int((long)tsg_result_first_slack(rn), (long)tsg_result_first_slack(rt),
                 "%s as nodes: the same first slack state", label);
        test_int((long)tsg_result_nchanges(rn), (long)tsg_result_nchanges(rt),
                 "%s as nodes: as many changes of the stability class", label);
    }
    tsg_result_free(rt);
    if (out && rn)
        *out = rn;
    else
        tsg_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

static void test_example1_nodes(void)
{
    tsg_problem *pn = load("tests/nodes/example1_nodes.json");
    tsg_result *rn = NULL;
    /* At the default ftol (1e-12) the two Newton runs stop at iterates
       2.6e-9 N apart in the reactions at 10 N, where the smallest
       eigenvalue is -66 against 1.5e4 (the class changes on the way:
       tests/test_thesis.c), an amplification of the residual's tolerance;
       ftol 1e-14 takes both to 2e-12 mm of each other. */
    compare_formats("problems/example1.json", "tests/nodes/example1_nodes.json", "Example 1", 1e-14,
                    &rn);
    if (rn) {
        /* the JSON of the node problem: nodes, strut forces, reactions */
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        test_int(f && tsg_write_json(f, pn, rn) == TSG_OK, 1,
                 "tsg_write_json of Example 1 as "
                 "nodes");
        if (f)
            fclose(f);
        test_int(text && strstr(text, "\"nodes\": [\n") != NULL, 1, "its states hold \"nodes\"");
        test_int(text && strstr(text, "{\"nodes\": [1, 2], \"length\": 100, \"force\": ") != NULL,
                 1, "its states hold each strut's nodes and force");
        test_int(text && strstr(text, "{\"node\": 5, \"fix\": [\"z\"], \"force\": [") != NULL, 1,
                 "its states hold the reaction at the supported node 5");
        test_int(text && strstr(text, "{\"node\": 2, \"fix\"") == NULL, 1,
                 "and none at the unsupported node 2");
        free(text);
    }
    tsg_result_free(rn);
    tsg_problem_free(pn);
}

/* A top of a loaded final state against the thesis' table: one unit in the
   last printed digit plus Matlab fsolve's TolX (1e-6 rad) times the strut
   length, as tests/test_thesis.c (check_solved_point) explains. */
static void check_top(double obs, const char *printed, double strut_length, const char *label,
                      size_t j, size_t c)
{
    double unit, exp = printed_value(printed, &unit), tol = unit + 1e-6 * strut_length;
    test_abs(obs, exp, tol * (1 + 1e-9), "%s: A%zu[%zu] = %s (+ fsolve TolX x Ls)", label, j + 1, c,
             printed);
}

/* Example 2 (Section 4.4) as nodes: the joint moments of Table 4.9 as loads
   on struts; every state the thesis format's, and the node format's own
   states against Tables 4.8 (start), 4.12 (final angles: the node model's
   q is [x, y, eps, beta] per strut here, the thesis' q), 4.13 (final tops)
   and the tensions of eq. 4.21, at their printed precision. */
static void test_example2_nodes(void)
{
    static const char *A0[4][3] = { { "-29.1701", "29.1701", "64.7280" },
                                    { "-29.1701", "-29.1701", "64.7280" },
                                    { "29.1701", "-29.1701", "64.7280" },
                                    { "29.1701", "29.1701", "64.7280" } };
    static const char *Q1[4][2] = { { "-0.4689", "-0.2916" },
                                    { "0.6311", "0.1598" },
                                    { "0.8140", "1.2136" },
                                    { "-1.1716", "0.5948" } };
    static const char *A1[4][3] = { { "12.5079", "43.2859", "85.4404" },
                                    { "15.9151", "-16.9992", "79.7083" },
                                    { "52.4370", "-25.4176", "24.0035" },
                                    { "56.0322", "35.0631", "32.1911" } };
    /* eq. 4.21: the tensions of A4A1, A4A3, A4E1, E4E1, E4E3, E4A3, ties
       T4, T3, L4, B4, B3, L3 */
    static const char *F421[6] = { "14.6319", "10.5692", "4.9205", "9.1702", "9.1702", "9.9022" };
    static const size_t tie[6] = { 3, 2, 11, 7, 6, 10 };
    tsg_result *r = NULL;
    size_t j, c;
    compare_formats("problems/example2.json", "tests/nodes/example2_nodes.json", "Example 2", 0,
                    &r);
    if (!r)
        return;
    {
        const tsg_step *s0 = tsg_result_step(r, 0), *s = tsg_result_step(r, 10);
        test_int((long)tsg_model_nq(tsg_result_model(r)), 16,
                 "Example 2 as nodes: 4 coordinates per strut, the thesis' q");
        for (j = 0; j < 4; j++) {
            for (c = 0; c < 3; c++) {
                check_printed(s0->nodes[6 * j + 3 + c], A0[j][c],
                              "Example 2 as nodes, Table 4.8: A%zu[%zu]", j + 1, c);
                check_top(s->nodes[6 * j + 3 + c], A1[j][c], 100, "Example 2 as nodes, Table 4.13",
                          j, c);
            }
            for (c = 0; c < 2; c++)
                check_printed(s->q[4 * j + 2 + c], Q1[j][c],
                              "Example 2 as nodes, Table 4.12: "
                              "strut %zu %s",
                              j + 1, c ? "beta" : "eps");
        }
        for (c = 0; c < 6; c++)
            check_printed(s->tie_tension[tie[c]], F421[c],
                          "Example 2 as nodes, eq. 4.21: tension of %s (N)",
                          tsg_model_tie(tsg_result_model(r), tie[c])->name);
        test_le(s->nodal_imbalance, 1e-10 * s->residual_scale / 100,
                "Example 2 as nodes: the nodal balance closes with each joint moment as its "
                "force pair (N)");
    }
    tsg_result_free(r);
}

/* Example 3 (Section 4.5) as nodes: the turning horizontal force of 16 N
   at each top as a load on each strut; every state the thesis format's,
   and the node format's own states against Tables 4.18 (start), 4.20 (the
   step-1 forces), 4.21 (final angles) and 4.22 (final tops). */
static void test_example3_nodes(void)
{
    static const char *A0[6][3] = {
        { "-13.9169", "24.1047", "54.0468" }, { "-27.83", "0", "54.0468" },
        { "-13.916", "-24.1047", "54.0468" }, { "13.9169", "-24.1047", "54.0468" },
        { "27.8338", "0", "54.0468" },        { "13.9169", "24.1047", "54.0468" }
    };
    static const char *T420[6][2] = { { "3.4641", "2" },   { "0", "4" },  { "-3.4641", "2" },
                                      { "-3.4641", "-2" }, { "0", "-4" }, { "3.4641", "-2" } };
    static const char *Q1[6][2] = { { "0.5952", "-0.7978" }, { "0.9542", "-0.0189" },
                                    { "0.6329", "0.7712" },  { "-0.5952", "0.7978" },
                                    { "-0.9542", "0.0189" }, { "-0.6329", "-0.7712" } };
    static const char *A1[6][3] = {
        { "-17.3515", "-31.3202", "46.2553" }, { "18.4484", "-30.6870", "46.2553" },
        { "35.7999", "0.6333", "46.2553" },    { "17.3515", "31.3202", "46.2553" },
        { "-18.4484", "30.6870", "46.2553" },  { "-35.7999", "-0.6333", "46.2553" }
    };
    tsg_result *r = NULL;
    size_t j, c;
    compare_formats("problems/example3.json", "tests/nodes/example3_nodes.json", "Example 3", 0,
                    &r);
    if (!r)
        return;
    {
        const tsg_step *s0 = tsg_result_step(r, 0), *s1 = tsg_result_step(r, 1),
                       *s = tsg_result_step(r, 4);
        for (j = 0; j < 6; j++) {
            for (c = 0; c < 3; c++) {
                check_printed(s0->nodes[6 * j + 3 + c], A0[j][c],
                              "Example 3 as nodes, Table 4.18: A%zu[%zu]", j + 1, c);
                check_top(s->nodes[6 * j + 3 + c], A1[j][c], 80, "Example 3 as nodes, Table 4.22",
                          j, c);
            }
            for (c = 0; c < 2; c++) {
                check_printed(s->q[4 * j + 2 + c], Q1[j][c],
                              "Example 3 as nodes, Table 4.21: "
                              "strut %zu %s",
                              j + 1, c ? "beta" : "eps");
                check_printed(s1->lv[TSG_LV * j + TSG_LV_F + c], T420[j][c],
                              "Example 3 as nodes, Table 4.20: F_%c%zu at step 1 (N)",
                              c ? 'y' : 'x', j + 1);
            }
        }
    }
    tsg_result_free(r);
}

/* Example 2 as nodes along tsg_path (pseudo-arclength continuation) with
   the default options, against the thesis format's path: the same points
   (load factors to 1e-10), every node to 1e-10 of the strut length, every
   tension to 1e-10 of the largest, the same index at every point and the
   same events (kind and load factor). */
static void test_example2_path(void)
{
    tsg_problem *pt = load("problems/example2.json"), *pn = load("tests/nodes/example2_nodes.json");
    tsg_path_options po;
    tsg_path_result *rt = NULL, *rn = NULL;
    char msg[512] = "";
    size_t i, k, np;
    double xerr = 0, lerr = 0, terr = 0, tmax = 0, xt[24], xn[24], lt[12], ln[12];
    int same_index = 1;
    tsg_path_options_default(&po);
    if (pt)
        tsg_path(pt, &po, &rt, msg, sizeof msg);
    if (pn)
        tsg_path(pn, &po, &rn, msg, sizeof msg);
    if (!test_int(rt && rn, 1, "Example 2: both paths computed (%s)", msg))
        goto out;
    test_int(tsg_path_status(rn), TSG_OK, "Example 2 as nodes: the path reaches load factor 1");
    np = tsg_path_npoints(rt);
    test_int((long)tsg_path_npoints(rn), (long)np,
             "Example 2 as nodes: as many points as the thesis format's path");
    for (i = 0; i < np && i < tsg_path_npoints(rn); i++) {
        const tsg_path_point *a = tsg_path_point_at(rt, i), *b = tsg_path_point_at(rn, i);
        const tsg_model *mt = tsg_path_model(rt), *mn = tsg_path_model(rn);
        tsg_model_node_positions(mt, a->q, xt);
        tsg_model_node_positions(mn, b->q, xn);
        for (k = 0; k < 24; k++)
            xerr = fmax(xerr, fabs(xt[k] - xn[k]) / 100);
        lerr = fmax(lerr, fabs(a->load_factor - b->load_factor));
        tsg_model_tie_lengths(mt, a->q, lt);
        tsg_model_tie_lengths(mn, b->q, ln);
        for (k = 0; k < 12; k++) {
            const double ta = tsg_tie_tension(tsg_model_tie(mt, k), lt[k]);
            terr = fmax(terr, fabs(ta - tsg_tie_tension(tsg_model_tie(mn, k), ln[k])));
            tmax = fmax(tmax, fabs(ta));
        }
        same_index &= a->index == b->index;
    }
    test_le(lerr, 1e-10, "Example 2 as nodes: every point's load factor equals the thesis path's");
    test_le(xerr, 1e-10,
            "Example 2 as nodes: every node of every point equals the thesis path's E_j, A_j "
            "(relative to the strut length)");
    test_le(terr, 1e-10 * tmax, "Example 2 as nodes: every tension equals the thesis path's (N)");
    test_int(same_index, 1, "Example 2 as nodes: every point's index equals the thesis path's");
    test_int((long)tsg_path_nevents(rn), (long)tsg_path_nevents(rt),
             "Example 2 as nodes: as many events as the thesis path");
    for (i = 0; i < tsg_path_nevents(rt) && i < tsg_path_nevents(rn); i++) {
        const tsg_event *a = tsg_path_event(rt, i), *b = tsg_path_event(rn, i);
        test_int(b->kind, a->kind, "Example 2 as nodes: event %zu's kind", i + 1);
        test_abs(b->load_factor, a->load_factor, 1e-10,
                 "Example 2 as nodes: event %zu's load "
                 "factor",
                 i + 1);
    }
out:
    tsg_path_result_free(rt);
    tsg_path_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

/* Loads on struts refused, each with its place and message: a joint moment
   on a strut whose first node is not supported in z (a free-floating
   strut), one whose base is its second node, a point beyond the strut's
   length, a strut number out of range, an elastic strut, a load at a node
   and on a strut at once, a node load with a strut's key, a strut along x
   (a turned chart), one whose first node is an earlier strut's base. */
static void test_bad_strut_loads(void)
{
    static const struct {
        const char *loads, *supports, *expect;
    } cases[] = {
        { "{\"strut\": 1, \"moment_eps\": 5}", "{\"node\": 3, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0]: the joint moments of strut 1 act about the joint at its first node "
          "1, which must be supported in z (the thesis' base); node 1 is not, and the moments of "
          "a strut whose base moves in z are not defined" },
        { "{\"strut\": 2, \"moment_beta\": 5}",
          "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}, {\"node\": 3, \"fix\": [\"z\"]}",
          "t.json: loads[0]: the joint moments of strut 2 act about its first node 1, but its "
          "base is its second node 3 (more supported, or the first is on an earlier strut): give "
          "the strut with its base first" },
        { "{\"strut\": 1, \"at\": 60.5, \"force\": [1, 0, 0]}",
          "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0].at: expected a distance from strut 1's first node 1 from 0 to 60 "
          "(the strut's length), got 60.5" },
        { "{\"strut\": 4, \"force\": [1, 0, 0]}", "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0].strut: " },
        { "{\"strut\": 3, \"force\": [1, 0, 0]}", "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0].strut: strut 3 is elastic: loads on a strut act on a rigid one; give "
          "the force at its nodes" },
        { "{\"node\": 2, \"strut\": 1, \"force\": [1, 0, 0]}",
          "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0]: a load acts at a \"node\" or on a \"strut\", not both: give two "
          "loads" },
        { "{\"node\": 2, \"moment_eps\": 1, \"force\": [1, 0, 0]}",
          "{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]}",
          "t.json: loads[0]: \"moment_eps\" belongs to a load on a \"strut\"; a load at a "
          "\"node\" is a \"force\" [fx, fy, fz] there" },
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[1024], msg[TSG_MESSAGE_MAX] = "";
        tsg_problem *p = NULL;
        tsg_status st;
        int n = snprintf(text, sizeof text,
                         "{\"nodes\": [[0, 0, 0], [0, 0, 60], [0, 20, 0], [20, 0, 50]],"
                         " \"struts\": [{\"nodes\": [1, 2]}, {\"nodes\": [1, 3]},"
                         " {\"nodes\": [3, 4], \"k\": 1, \"free_length\": 50}],"
                         " \"ties\": [{\"nodes\": [2, 4], \"k\": 1, \"free_length\": 10},"
                         " {\"nodes\": [2, 3], \"k\": 1, \"free_length\": 10}],"
                         " \"supports\": [%s], \"loads\": [%s]}",
                         cases[i].supports, cases[i].loads);
        st = tsg_read_problem_string(text, (size_t)n, "t.json", &p, msg, sizeof msg);
        test_int(st, TSG_EPARSE, "bad strut load %zu: refused", i + 1);
        test_int(strncmp(msg, cases[i].expect, strlen(cases[i].expect)) == 0, 1,
                 "bad strut load %zu: the message (%s)", i + 1, msg);
        tsg_problem_free(p);
    }
    {
        /* a strut that starts within 45 degrees of the x axis (a turned
           chart), and one whose first node is the base of an earlier strut
           and its second another's */
        static const char *const docs[2][2] = {
            { "{\"nodes\": [[0, 0, 0], [60, 0, 10], [0, 30, 0]],"
              " \"struts\": [{\"nodes\": [1, 2]}],"
              " \"ties\": [{\"nodes\": [2, 3], \"k\": 1, \"free_length\": 10}],"
              " \"supports\": [{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]},"
              " {\"node\": 3, \"fix\": [\"x\", \"y\", \"z\"]}],"
              " \"loads\": [{\"strut\": 1, \"moment_eps\": 1}]}",
              "t.json: loads[0]: strut 1 starts within 45 degrees of the x axis, where its "
              "coordinates are not the thesis' joint angles eps and beta" },
            { "{\"nodes\": [[0, 0, 0], [0, 0, 60], [30, 0, 0], [30, 0, 60]],"
              " \"struts\": [{\"nodes\": [1, 2]}, {\"nodes\": [3, 4]}, {\"nodes\": [1, 3]}],"
              " \"ties\": [{\"nodes\": [2, 4], \"k\": 1, \"free_length\": 10}],"
              " \"supports\": [{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]},"
              " {\"node\": 3, \"fix\": [\"z\"]}],"
              " \"loads\": [{\"node\": 2, \"force\": [0, 0, -1]},"
              " {\"strut\": 3, \"moment_beta\": 1}]}",
              "t.json: loads[1]: the joint moments of strut 3 act about the joint at its first "
              "node 1, which is the joint of strut 1 before it: a joint moment needs a base on "
              "no earlier strut" },
        };
        for (i = 0; i < 2; i++) {
            char msg[TSG_MESSAGE_MAX] = "";
            tsg_problem *p = NULL;
            test_int(tsg_read_problem_string(docs[i][0], strlen(docs[i][0]), "t.json", &p, msg,
                                             sizeof msg),
                     TSG_EPARSE, "bad strut load %zu: refused", i + 8);
            test_int(strncmp(msg, docs[i][1], strlen(docs[i][1])) == 0, 1,
                     "bad strut load %zu: the message (%s)", i + 8, msg);
            tsg_problem_free(p);
        }
    }
}

/* Elastic struts under gravity against an independent computation: a
   tripod of three elastic struts (k = 2, free length 50) from pinned nodes
   at radius 30 in z = 0 to the apex (0, 0, 40), the apex held in x and y,
   10 N down at the apex, each strut weighing 4 N.  The apex carries the
   load and half of each strut's weight, so at its height z (strut length
   l = sqrt(30^2 + z^2)) 3 k (50 - l) z / l = 10 + 3 * 4 / 2, solved here
   by bisection on the branch of the start (z in [20, 40]; the balance has
   a second root below, past the snap-through); each strut's compression is k (50 - l), and the supports
   carry the whole load, 10 + 3 * 4 = 22 N up. */
static void test_elastic_gravity(void)
{
    static const char text[] =
        "{\"source\": \"closed form\", \"nodes\": [[30, 0, 0], [-15, 25.98076211353316, 0],"
        " [-15, -25.98076211353316, 0], [0, 0, 40]],"
        " \"struts\": [{\"nodes\": [1, 4], \"k\": 2, \"free_length\": 50},"
        " {\"nodes\": [2, 4], \"k\": 2, \"free_length\": 50},"
        " {\"nodes\": [3, 4], \"k\": 2, \"free_length\": 50}],"
        " \"supports\": [{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 2, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 3, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 4, \"fix\": [\"x\", \"y\"]}],"
        " \"loads\": [{\"node\": 4, \"force\": [0, 0, -10]}],"
        " \"gravity\": {\"strut_weight\": 4}, \"steps\": 2}";
    char msg[TSG_MESSAGE_MAX] = "";
    tsg_problem *p = NULL;
    tsg_result *r;
    double lo = 20, hi = 40, z,
           l; /* the branch from the start: 16 - f falls from > 0 at 20 to -16 at 40 */
    int it;
    for (it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi), lm = sqrt(900 + mid * mid);
        if (6 * (50 - lm) * mid / lm - 16 > 0)
            lo = mid; /* the struts push more than the load: the apex is higher */
        else
            hi = mid;
    }
    z = 0.5 * (lo + hi), l = sqrt(900 + z * z);
    test_int(tsg_read_problem_string(text, sizeof text - 1, "tripod.json", &p, msg, sizeof msg),
             TSG_OK, "elastic struts with gravity: read (%s)", msg);
    if (!p)
        return;
    test_int((long)tsg_model_nbars(tsg_problem_model_const(p)), 3,
             "a strut with k and free_length is elastic");
    r = solve_checked(p, "elastic tripod under gravity");
    if (r) {
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        size_t j;
        test_rel(s->nodes[11], z, 1e-10, "the apex's height (bisection of the balance)");
        for (j = 0; j < 3; j++)
            test_rel(s->strut_force[j], 2 * (50 - l), 1e-10,
                     "strut %zu's compression k (50 - l) (N)", j + 1);
        test_rel(s->node_reaction[2] + s->node_reaction[5] + s->node_reaction[8], 22, 1e-12,
                 "the supports push up by 10 + 3 * 4 (N)");
        test_le(s->nodal_imbalance, 1e-10, "the nodal balance with the struts' forces");
        {
            char *out = NULL, expect[128];
            size_t len = 0;
            FILE *f = open_memstream(&out, &len);
            if (f) {
                tsg_write_json(f, p, r);
                fclose(f);
            }
            snprintf(expect, sizeof expect, "{\"nodes\": [2, 4], \"length\": ");
            test_int(out && strstr(out, expect) && strstr(out, "\"elastic\": true}") != NULL, 1,
                     "the JSON lists them as struts: length, force and \"elastic\"");
            free(out);
        }
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

/* The opener of the tests: a table's path from the folder arg. */
static FILE *open_in(void *arg, const char *path, char *msg, size_t msglen)
{
    char full[512];
    FILE *f;
    snprintf(full, sizeof full, "%s/%s", (const char *)arg, path);
    f = fopen(full, "r");
    if (!f)
        snprintf(msg, msglen, "%s: cannot open", full);
    return f;
}

static void close_in(void *arg, FILE *f)
{
    (void)arg;
    fclose(f);
}

/* Example 1 as nodes from CSV tables (tests/tables/example1.json: a nodes,
   a members, a supports and a loads table, with a comment line, CRLF line
   ends, a blank line, spaces and quoted names) solves exactly as the same
   structure from JSON (tests/nodes/example1_nodes.json): every state's
   nodes, tensions, strut forces and reactions equal, to 0 (the same model
   built in the same order).  A reader without an opener refuses the
   tables. */
static void test_tables(void)
{
    tsg_table_opener op = { open_in, close_in, (void *)"tests/tables" };
    tsg_problem *pj = load("tests/nodes/example1_nodes.json"), *pc = NULL;
    char msg[TSG_MESSAGE_MAX] = "";
    size_t len = 0;
    char *text = slurp("tests/tables/example1.json", &len);
    tsg_status st =
        text ? tsg_read_problem_tables(text, len, "example1.json", NULL, &op, &pc, msg, sizeof msg)
             : TSG_EIO;
    test_int(st, TSG_OK, "Example 1 from CSV tables: read (%s)", msg);
    if (text) {
        tsg_problem *none = NULL;
        test_int(tsg_read_problem_string(text, len, "example1.json", &none, msg, sizeof msg),
                 TSG_EPARSE, "a reader without an opener refuses the tables");
        test_int(strstr(msg, "tables: this reader opens no file") != NULL, 1, "... saying so (%s)",
                 msg);
    }
    if (pj && pc) {
        tsg_result *rj = solve_checked(pj, "Example 1 from JSON"),
                   *rc = solve_checked(pc, "Example 1 from CSV");
        if (rj && rc && tsg_result_nsteps(rj) == tsg_result_nsteps(rc)) {
            double d = 0;
            size_t i, k;
            const tsg_model *m = tsg_result_model(rj);
            for (i = 0; i < tsg_result_nsteps(rj); i++) {
                const tsg_step *a = tsg_result_step(rj, i), *b = tsg_result_step(rc, i);
                for (k = 0; k < 3 * tsg_model_nnodes(m); k++)
                    d = fmax(d, fmax(fabs(a->nodes[k] - b->nodes[k]),
                                     fabs(a->node_reaction[k] - b->node_reaction[k])));
                for (k = 0; k < tsg_model_nties(m); k++)
                    d = fmax(d, fabs(a->tie_tension[k] - b->tie_tension[k]));
                for (k = 0; k < tsg_model_nstruts(m); k++)
                    d = fmax(d, fabs(a->strut_force[k] - b->strut_force[k]));
            }
            test_abs(d, 0, 0,
                     "CSV against JSON: every node, tension, strut force and reaction of every "
                     "state the same (largest difference)");
            test_str(tsg_model_tie(tsg_result_model(rc), 8)->name, "L3",
                     "the quoted name of the members table's last tie");
        } else {
            test_int(0, 1, "both solves give states, as many");
        }
        tsg_result_free(rj);
        tsg_result_free(rc);
    }
    free(text);
    tsg_problem_free(pj);
    tsg_problem_free(pc);
}

int main(void)
{
    test_tables();
    test_example1_nodes();
    test_example2_nodes();
    test_example3_nodes();
    test_example2_path();
    test_bad_strut_loads();
    test_elastic_gravity();
    return test_summary("test_read_nodes");
}
