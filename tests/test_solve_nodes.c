/* SPDX-License-Identifier: MIT */
/* tsg_solve on structures of nodes and members (src/analysis/solve_nodes.c,
   src/solvers/newton_kkt.c, src/physics/rigid.c, src/physics/verify_nodes.c),
   each against an independent reference:
   - Example 1 written as nodes against the thesis model (the same q,
     tensions and Pi to 1e-10; Table 4.6's tops modulo the planar fit);
   - a free-floating 3-strut prism squeezed by a balanced pair of forces
     along its axis: its gauge modes (three translations and the rotation
     about the axis) and the strut forces against the nodal balance and
     src/statics' self-stress;
   - a class-2 structure (a shared node, the KKT solve) against the same
     structure with the shared node split in two joined by stiffer and
     stiffer ties, converging;
   - a cable net with fixed boundary nodes against the force density
     solution (tsg_formfind);
   - a net force along a free translation refused before solving;
   - start "settle": a perturbed prism with no load settles to its
     self-equilibrium;
   - unit invariance: the prism in mm/N and m/kN;
   - Newton's third law per strut (Pluecker coordinates) and the contact
     distances against the thesis model's;
   - every state of every solve passes the verification. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "tsg.h"
#include "tsg_statics.h"
#include "tsg_verify.h"
#include "physics/rigid_cache.h"

/* Every state converged and passed the verification, within ftol of its
   yardsticks (the solver's own decision, checked again here). */
static void check_states(const char *what, const tsg_result *r, const tsg_options *o)
{
    size_t i, bad = 0;
    double worst = 0;
    const double lmax = tsg_model_longest(tsg_result_model(r));
    for (i = 0; i < tsg_result_nsteps(r); i++) {
        const tsg_step *s = tsg_result_step(r, i);
        const double fs = o->ftol * s->residual_scale;
        if (i == 0 && !s->converged)
            continue; /* the given nodes, which need not be an equilibrium */
        worst = fmax(worst, s->residual_max / s->residual_scale);
        if (!s->converged || !(s->residual_max <= fs) || !(s->nodal_imbalance * lmax <= fs) ||
            !(s->reaction_balance * lmax <= fs) || !(s->constraint_max <= o->ftol * lmax))
            bad++;
    }
    test_int((long)bad, 0,
             "%s: states failing the verification (worst relative residual "
             "%.3g)",
             what, worst);
}

static tsg_result *solve_ok(const char *what, tsg_problem *p, int verify)
{
    tsg_result *r = NULL;
    char msg[512] = "";
    tsg_status st = tsg_solve(p, &r, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: tsg_solve (%s)", what,
             st == TSG_OK ? "ok"
             : r          ? tsg_result_message(r)
                          : msg);
    if (st != TSG_OK) {
        tsg_result_free(r);
        return NULL;
    }
    if (verify)
        check_states(what, r, tsg_problem_options_const(p));
    return r;
}

static const tsg_step *last(const tsg_result *r)
{
    return tsg_result_step(r, tsg_result_nsteps(r) - 1);
}

/* ---------------- Example 1 as nodes ---------------- */

/* Example 1 (Section 4.3): the thesis model and the same structure written
   as nodes (bases supported in z), both from Yin's state with the bases
   spread `spread` times about the origin (1: Yin's state itself), in
   `steps` load steps. */
static void example1_models(double spread, size_t steps, tsg_problem **thesis, tsg_problem **nodes)
{
    const tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *th = NULL, *m = tsg_model_new();
    tsg_options opt;
    double q[12], E[9], A[9];
    size_t j, i;
    tsg_options_default(&opt);
    tsg_model_from_prism(&pr, &th);
    tsg_yin(&pr, &opt, q, NULL);
    for (j = 0; j < 3; j++)
        q[4 * j] *= spread, q[4 * j + 1] *= spread;
    tsg_model_points(th, q, E, A);
    for (j = 0; j < 3; j++) {
        tsg_load l;
        memset(&l, 0, sizeof l);
        l.strut = j, l.at = 100, l.force[2] = -10;
        tsg_model_add_load(th, &l);
        tsg_model_add_node(m, E + 3 * j, NULL);
        tsg_model_add_node(m, A + 3 * j, NULL);
        tsg_model_support(m, 2 * j, TSG_SUPPORT_Z);
    }
    for (j = 0; j < 3; j++)
        tsg_model_add_strut_nodes(m, 2 * j, 2 * j + 1, 100, NULL);
    for (i = 0; i < tsg_model_nties(th); i++) {
        const tsg_tie *t = tsg_model_tie(th, i);
        tsg_model_add_tie_nodes(m, 2 * t->strut1 + (t->end1 == TSG_TOP),
                                2 * t->strut2 + (t->end2 == TSG_TOP), t->k, t->free_length, t->kind,
                                t->name, NULL);
    }
    for (j = 0; j < 3; j++) {
        const double f[3] = { 0, 0, -10 };
        tsg_model_add_node_load(m, 2 * j + 1, f);
    }
    *thesis = tsg_problem_alloc(th);
    tsg_problem_set_steps(*thesis, steps);
    if (spread != 1)
        tsg_problem_start_q(*thesis, q);
    *nodes = tsg_problem_alloc(m);
    tsg_problem_set_steps(*nodes, steps);
}

static void test_example1(void)
{
    /* Table 4.6: the tops at 10 N, modulo a planar rigid motion */
    static const double A1[3][3] = { { -26.8241, 1.9750, 73.5888 },
                                     { 11.7016, -24.2179, 73.5888 },
                                     { 15.1224, 22.2429, 73.5888 } };
    tsg_problem *pt, *pn;
    tsg_result *rt, *rn;
    size_t i, k;
    example1_models(1, 10, &pt, &pn);
    rt = solve_ok("Example 1 (thesis model)", pt, 0);
    rn = solve_ok("Example 1 as nodes", pn, 1);
    if (rt && rn) {
        double qerr = 0, terr = 0, tmax = 0;
        test_int((long)tsg_result_nsteps(rn), 11, "Example 1 as nodes: the start and 10 steps");
        test_int((long)tsg_result_gauge_modes(rn, NULL, NULL), 3,
                 "Example 1 as nodes: gauge modes x, y and the rotation about z (vertical "
                 "loads, bases sliding in z)");
        for (i = 0; i < tsg_result_nsteps(rn); i++) {
            const tsg_step *a = tsg_result_step(rt, i), *b = tsg_result_step(rn, i);
            {
                /* the two states both meet ftol; they differ by at most
                   their residuals over the least curvature (a first-order
                   bound in the scaled coordinates: positions over Ls,
                   angles; sqrt(12) from the max norm to the 2-norm), plus
                   the round-off of q */
                double qe = 0, te = 0, emin = HUGE_VAL, bound, kmax = 0;
                for (k = 0; k < b->neig; k++)
                    emin = fmin(emin, fabs(b->eig[k]));
                bound = sqrt(12.0) * (a->residual_max + b->residual_max) / emin + 4e-16;
                for (k = 0; k < 12; k++)
                    qe = fmax(qe, fabs(a->q[k] - b->q[k]) / (k % 4 < 2 ? 100 : 1));
                for (k = 0; k < 9; k++) {
                    te = fmax(te, fabs(a->tie_tension[k] - b->tie_tension[k]));
                    kmax = fmax(kmax, tsg_model_tie(tsg_result_model(rn), k)->k);
                }
                test_le(qe, bound,
                        "Example 1 as nodes, state %zu: q equals the thesis "
                        "model's within the tolerance's bound",
                        i);
                /* a tie end moves by at most 2 Ls times the scaled bound */
                test_le(te, kmax * 2 * 2 * 100 * bound,
                        "Example 1 as nodes, state %zu: tie "
                        "tensions equal the thesis model's within that bound",
                        i);
                qerr = fmax(qerr, qe);
                terr = fmax(terr, te);
            }
            test_rel(b->pi, a->pi, 1e-10,
                     "Example 1 as nodes, state %zu: Pi equals the "
                     "thesis model's",
                     i);
            test_int(b->stab_class, a->stab_class,
                     "Example 1 as nodes, state %zu: the "
                     "stability class of the thesis model",
                     i);
            test_int((long)b->stab_index, (long)a->stab_index,
                     "Example 1 as nodes, state %zu: the same index", i);
        }
        /* the last state, a saddle near the bifurcation, differs most: the
           thesis model's is polished (residual 1.4e-14 relative), the node
           model's stops at ftol (1e-12), over a least curvature that leaves
           1.3e-10 (the per-state bound above holds) */
        test_le(qerr, 1e-9,
                "Example 1 as nodes: q equals the thesis model's at every state "
                "(positions over Ls, angles in rad)");
        for (k = 0; k < 9; k++)
            tmax = fmax(tmax, fabs(last(rt)->tie_tension[k]));
        test_le(terr, 1e-9 * tmax,
                "Example 1 as nodes: tie tensions equal the thesis model's "
                "(N; the last state, a saddle near the bifurcation, "
                "differs most)");
        {
            /* Table 4.6 modulo the planar fit: tie lengths and heights are
               invariant; the heights are printed to 1e-4 */
            const tsg_step *s = last(rn);
            for (k = 0; k < 3; k++)
                test_abs(s->nodes[3 * (2 * k + 1) + 2], A1[k][2], 1e-4,
                         "Example 1 as nodes: Table 4.6 height of top %zu (mm)", k + 1);
            /* the distances between the tops, from Table 4.6 */
            for (k = 0; k < 3; k++) {
                const size_t a = 2 * k + 1, b = 2 * ((k + 1) % 3) + 1;
                const double *P = s->nodes + 3 * a, *Q = s->nodes + 3 * b;
                const double d = hypot(hypot(P[0] - Q[0], P[1] - Q[1]), P[2] - Q[2]);
                const double *R = A1[k], *U = A1[(k + 1) % 3];
                const double dr = hypot(hypot(R[0] - U[0], R[1] - U[1]), R[2] - U[2]);
                test_abs(d, dr, 3e-4,
                         "Example 1 as nodes: Table 4.6 distance of tops %zu "
                         "and %zu (mm; printed to 1e-4 each)",
                         k + 1, (k + 1) % 3 + 1);
            }
            /* the strut forces: the thesis model's struts carry no joint
               moment, so each is a two-force member whose force is the
               projection of the ties' pull at its top onto its axis */
            for (k = 0; k < 3; k++) {
                const double *E = s->nodes + 6 * k, *A = s->nodes + 6 * k + 3;
                double u[3], F[3] = { 0, 0, -10 }, Ncheck;
                size_t t, c;
                const tsg_model *m = tsg_result_model(rn);
                for (c = 0; c < 3; c++)
                    u[c] = (A[c] - E[c]) / 100;
                for (t = 0; t < tsg_model_nties(m); t++) {
                    size_t nd[2];
                    tsg_model_tie_nodes(m, t, nd);
                    for (int e = 0; e < 2; e++)
                        if (nd[e] == 2 * k + 1) {
                            const double *P = s->nodes + 3 * nd[e], *Q = s->nodes + 3 * nd[1 - e];
                            for (c = 0; c < 3; c++)
                                F[c] += s->tie_tension[t] * (Q[c] - P[c]) / s->tie_length[t];
                        }
                }
                /* at the top: F + N u = 0 along u (compression pushes the
                   top out along u) */
                Ncheck = -(F[0] * u[0] + F[1] * u[1] + F[2] * u[2]);
                test_rel(s->strut_force[k], Ncheck, 1e-9,
                         "Example 1 as nodes: strut %zu's "
                         "force from its top's balance (N)",
                         k + 1);
                test_rel(s->node_reaction[6 * k + 2],
                         tsg_result_step(rt, 10)->reaction_force[3 * k + 2], 1e-9,
                         "Example 1 as nodes: base %zu's vertical reaction equals the thesis "
                         "model's (N)",
                         k + 1);
            }
        }
    }
    tsg_result_free(rt);
    tsg_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

/* ---------------- a free-floating prism ---------------- */

/* The 3-strut prism of Example 1's ties at Yin's state, every node free
   (no support), lengths times ls and forces times fs (stiffnesses times
   fs / ls); with `load`, the tops pushed down and the bases up by f each
   along the axis (a balanced pair of forces along one line's direction). */
static tsg_problem *free_prism(double ls, double fs, double f, size_t steps)
{
    const tsg_prism pr = { 3, 100, 0.5, 35, 0.3, 52, 1.0, 80 };
    tsg_model *th = NULL, *m = tsg_model_new();
    tsg_options opt;
    tsg_problem *p;
    double q[12], E[9], A[9];
    size_t j, i;
    tsg_options_default(&opt);
    tsg_model_from_prism(&pr, &th);
    tsg_yin(&pr, &opt, q, NULL);
    tsg_model_points(th, q, E, A);
    for (j = 0; j < 3; j++) {
        double e[3], a[3];
        for (i = 0; i < 3; i++)
            e[i] = E[3 * j + i] * ls, a[i] = A[3 * j + i] * ls;
        tsg_model_add_node(m, e, NULL);
        tsg_model_add_node(m, a, NULL);
    }
    for (j = 0; j < 3; j++)
        tsg_model_add_strut_nodes(m, 2 * j, 2 * j + 1, 0, NULL);
    for (i = 0; i < tsg_model_nties(th); i++) {
        const tsg_tie *t = tsg_model_tie(th, i);
        tsg_model_add_tie_nodes(m, 2 * t->strut1 + (t->end1 == TSG_TOP),
                                2 * t->strut2 + (t->end2 == TSG_TOP), t->k * fs / ls,
                                t->free_length * ls, t->kind, t->name, NULL);
    }
    for (j = 0; f != 0 && j < 3; j++) {
        const double down[3] = { 0, 0, -f * fs }, up[3] = { 0, 0, f * fs };
        tsg_model_add_node_load(m, 2 * j + 1, down);
        tsg_model_add_node_load(m, 2 * j, up);
    }
    tsg_model_free(th);
    p = tsg_problem_alloc(m);
    tsg_problem_set_steps(p, steps);
    return p;
}

/* |P u| for the orthonormal rows `modes` (k of 6) and the unit vector u =
   e_c: 1 when e_c lies in their span. */
static double in_span(const double *modes, size_t k, size_t c)
{
    double s = 0;
    size_t i;
    for (i = 0; i < k; i++)
        s += modes[6 * i + c] * modes[6 * i + c];
    return sqrt(s);
}

/* The self-stress of the prism's framework (struts and ties as members,
   no support) by the equilibrium matrix (src/statics), scaled to the ties'
   tensions of state s: the struts' forces it implies (compression
   positive). */
static void selfstress_struts(const tsg_model *m, const tsg_step *s, double N[3], size_t *ns)
{
    size_t ends[2 * 12], i, k = 0;
    tsg_framework fw;
    tsg_eqmat *e = NULL;
    const double *ss;
    double alpha = 0, den = 0;
    for (i = 0; i < 3; i++)
        tsg_model_strut_nodes(m, i, ends + 2 * k++);
    for (i = 0; i < 9; i++)
        tsg_model_tie_nodes(m, i, ends + 2 * k++);
    fw.nnodes = 6, fw.xyz = s->nodes, fw.nmembers = 12, fw.ends = ends, fw.fixed = NULL;
    *ns = 0;
    if (tsg_eqmat_analyse(&fw, NULL, &e, NULL, 0) != TSG_OK)
        return;
    *ns = tsg_eqmat_summary(e)->nselfstress;
    ss = tsg_eqmat_selfstress(e);
    if (ss && *ns == 1) {
        /* least squares: alpha ss_ties ~ the ties' tensions */
        for (i = 0; i < 9; i++) {
            alpha += ss[3 + i] * s->tie_tension[i];
            den += ss[3 + i] * ss[3 + i];
        }
        alpha /= den;
        for (i = 0; i < 3; i++)
            N[i] = -alpha * ss[i];
    }
    tsg_eqmat_free(e);
}

static void test_free_prism(void)
{
    tsg_problem *p = free_prism(1, 1, 4, 4);
    tsg_result *r = solve_ok("free prism, a balanced pair along its axis", p, 1);
    if (r) {
        double modes[36], N[3], imb = 0, f[18];
        size_t k, ns = 0, c;
        const tsg_step *s0 = tsg_result_step(r, 0), *s = last(r);
        const size_t ng = tsg_result_gauge_modes(r, modes, NULL);
        test_int((long)ng, 4,
                 "free prism under the pair: 4 gauge modes (3 translations, the "
                 "rotation about the axis)");
        for (c = 0; c < 3; c++)
            test_abs(in_span(modes, ng, c), 1, 1e-12,
                     "free prism: the translation along axis "
                     "%zu is a gauge mode",
                     c);
        test_abs(in_span(modes, ng, 5), 1, 1e-12,
                 "free prism: the rotation about z is a gauge "
                 "mode");
        test_abs(in_span(modes, ng, 3), 0, 1e-12,
                 "free prism: the rotation about x is not "
                 "(moment balance fixes it)");
        test_int((long)tsg_result_ngauge(r), 4, "free prism: 4 coordinates hold the gauge");
        test_int((long)s0->rigid_modes, 6,
                 "free prism, no load at the start: all 6 rigid "
                 "motions are gauge modes");
        /* the start (Yin's state, no load) is a self-stress: the strut
           forces are src/statics' self-stress scaled to the ties' tensions */
        selfstress_struts(tsg_result_model(r), s0, N, &ns);
        test_int((long)ns, 1, "free prism: one self-stress state (src/statics)");
        for (k = 0; k < 3; k++)
            test_rel(s0->strut_force[k], N[k], 1e-9,
                     "free prism at no load: strut %zu's force "
                     "equals the self-stress' (N)",
                     k + 1);
        test_le(0, s0->strut_force[0], "free prism at no load: the struts are in compression");
        /* the loaded state: member forces (ties in tension, struts -N) give
           the loads at the nodes through the equilibrium matrix of
           src/statics (A t = f) */
        {
            size_t ends[24], i, kk = 0;
            double t[12];
            tsg_framework fw;
            tsg_eqmat *e = NULL;
            const tsg_model *m = tsg_result_model(r);
            for (i = 0; i < 3; i++) {
                tsg_model_strut_nodes(m, i, ends + 2 * kk);
                t[kk++] = -s->strut_force[i];
            }
            for (i = 0; i < 9; i++) {
                tsg_model_tie_nodes(m, i, ends + 2 * kk);
                t[kk++] = s->tie_tension[i];
            }
            fw.nnodes = 6, fw.xyz = s->nodes, fw.nmembers = 12, fw.ends = ends, fw.fixed = NULL;
            if (tsg_eqmat_analyse(&fw, NULL, &e, NULL, 0) == TSG_OK &&
                tsg_eqmat_balance(e, t, f, NULL) == TSG_OK)
                for (i = 0; i < 6; i++)
                    for (c = 0; c < 3; c++)
                        imb = fmax(imb, fabs(f[3 * i + c] - (c == 2 ? (i % 2 ? -4 : 4) : 0)));
            else
                imb = HUGE_VAL;
            tsg_eqmat_free(e);
            test_le(imb, 1e-10,
                    "free prism under the pair: src/statics' A t equals the loads "
                    "(N; t the strut forces of the nodal balance and the ties' "
                    "tensions)");
        }
        test_le(1e-3, fabs(s->nodes[5] - s0->nodes[5]),
                "free prism: the top moved under the squeeze (mm)");
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The same structure in other units: lengths times ls, forces times fs;
   the same classes and iterations, the answers scaled. */
static void test_units(void)
{
    static const double sc[2][2] = { { 1e-3, 1e-3 }, { 1e3, 1 } }; /* m/kN; um, N */
    tsg_problem *p = free_prism(1, 1, 4, 4);
    tsg_result *r = solve_ok("units: mm and N", p, 1);
    int u;
    for (u = 0; u < 2 && r; u++) {
        const double ls = sc[u][0], fs = sc[u][1];
        tsg_problem *pu = free_prism(ls, fs, 4, 4);
        tsg_result *ru = solve_ok("units: scaled", pu, 1);
        size_t i, k;
        double xe = 0, te = 0, ne = 0, pe = 0;
        int same = 1;
        if (ru) {
            for (i = 0; i < tsg_result_nsteps(r); i++) {
                const tsg_step *a = tsg_result_step(r, i), *b = tsg_result_step(ru, i);
                same &= a->stab_class == b->stab_class && a->stab_index == b->stab_index &&
                        a->converged == b->converged && a->rigid_modes == b->rigid_modes;
                for (k = 0; k < 18; k++)
                    xe = fmax(xe, fabs(b->nodes[k] / ls - a->nodes[k]) / 100);
                for (k = 0; k < 9; k++)
                    te = fmax(te, fabs(b->tie_tension[k] / fs - a->tie_tension[k]));
                for (k = 0; k < 3; k++)
                    ne = fmax(ne, fabs(b->strut_force[k] / fs - a->strut_force[k]));
                pe = fmax(pe, fabs(b->pi / (fs * ls) - a->pi) / fabs(a->pi));
            }
            test_int(same, 1,
                     "units x%g length, x%g force: the same class, index, gauge and "
                     "convergence at every state",
                     ls, fs);
            test_le(xe, 1e-9, "units x%g, x%g: the same nodes, scaled (over Ls)", ls, fs);
            test_le(te, 1e-9, "units x%g, x%g: the same tie tensions, scaled (N)", ls, fs);
            test_le(ne, 1e-9, "units x%g, x%g: the same strut forces, scaled (N)", ls, fs);
            test_le(pe, 1e-9, "units x%g, x%g: the same Pi, scaled (relative)", ls, fs);
        }
        tsg_result_free(ru);
        tsg_problem_free(pu);
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* A copy of the general model m (struts of length 100) with every node x
   moved to t + R x, each load force turned by R (R, t may be NULL: the
   identity, no translation), and node `node` moved by dx more (dx may be
   NULL). */
static tsg_model *moved_copy(const tsg_model *m, const double *R, const double *t, size_t node,
                             const double *dx)
{
    static const double I[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, zero[3] = { 0, 0, 0 };
    tsg_model *m2 = tsg_model_new();
    size_t i, nd[2];
    int a;
    R = R ? R : I, t = t ? t : zero;
    for (i = 0; i < tsg_model_nnodes(m); i++) {
        const double *x = tsg_model_node(m, i);
        double y[3];
        for (a = 0; a < 3; a++)
            y[a] = t[a] + R[3 * a] * x[0] + R[3 * a + 1] * x[1] + R[3 * a + 2] * x[2] +
                   (dx && i == node ? dx[a] : 0);
        tsg_model_add_node(m2, y, NULL);
    }
    for (i = 0; i < tsg_model_nstruts(m); i++) {
        tsg_model_strut_nodes(m, i, nd);
        tsg_model_add_strut_nodes(m2, nd[0], nd[1], 100, NULL);
    }
    for (i = 0; i < tsg_model_nties(m); i++) {
        const tsg_tie *tt = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nd);
        tsg_model_add_tie_nodes(m2, nd[0], nd[1], tt->k, tt->free_length, tt->kind, tt->name, NULL);
    }
    for (i = 0; i < tsg_model_nnode_loads(m); i++) {
        double f[3], g[3];
        tsg_model_node_load(m, i, nd, f);
        for (a = 0; a < 3; a++)
            g[a] = R[3 * a] * f[0] + R[3 * a + 1] * f[1] + R[3 * a + 2] * f[2];
        tsg_model_add_node_load(m2, nd[0], g);
    }
    return m2;
}

/* Start "settle": the free prism from its nodes moved off Yin's state, no
   load: Newton with every rigid motion held reaches a self-equilibrium. */
static void test_settle(void)
{
    tsg_problem *p = free_prism(1, 1, 0, 1);
    tsg_model *m = tsg_problem_model(p);
    tsg_problem *p2;
    const double dx[3] = { 3, -2, 0 };
    tsg_model *m2;
    tsg_result *r;
    /* a copy with node 2 (strut 1's top) moved by 3 and -2 mm */
    m2 = moved_copy(m, NULL, NULL, 1, dx);
    p2 = tsg_problem_alloc(m2);
    test_int(tsg_problem_start_settle(p2), TSG_OK, "settle: start kind set");
    r = solve_ok("settle: the perturbed free prism", p2, 1);
    if (r) {
        const tsg_step *s0 = tsg_result_step(r, 0);
        double N[3];
        size_t ns = 0, k;
        test_int(s0->converged, 1, "settle: the start state is an equilibrium at no load");
        test_le(1, (double)s0->iterations, "settle: Newton took iterations to settle");
        test_int((long)s0->rigid_modes, 6, "settle: all six rigid motions held");
        selfstress_struts(tsg_result_model(r), s0, N, &ns);
        for (k = 0; k < 3 && ns == 1; k++)
            test_rel(s0->strut_force[k], N[k], 1e-9,
                     "settle: strut %zu's force is the "
                     "self-stress' (src/statics)",
                     k + 1);
    }
    tsg_result_free(r);
    tsg_problem_free(p);
    tsg_problem_free(p2);
}

/* Loads with a net force on a structure free to translate: refused
   before solving, naming the force and the direction. */
static void test_unbalanced(void)
{
    tsg_problem *p = free_prism(1, 1, 0, 1);
    tsg_result *r = NULL;
    char msg[512] = "";
    const double f[3] = { 0.5, 0, -2 };
    tsg_status st;
    tsg_model_add_node_load(tsg_problem_model(p), 1, f);
    st = tsg_solve(p, &r, msg, sizeof msg);
    test_int(st, TSG_EINVAL, "unbalanced loads on the free prism: refused (%s)", msg);
    test_int(r == NULL, 1, "unbalanced loads: no result");
    test_int(strstr(msg, "net force") != NULL && strstr(msg, "along x") != NULL, 1,
             "unbalanced loads: the message names the net force and its free direction");
    {
        /* the rigid-motion analysis itself: the net force along an
           admissible translation, with the node supported in x only so
           that the free direction is in the y-z plane */
        tsg_model *m = tsg_model_copy(tsg_problem_model(p));
        tsg_rigid_info ri;
        double q[32], lv[TSG_LV * 8];
        tsg_model_support(m, 0, TSG_SUPPORT_X);
        test_int(tsg_model_finalise(m, NULL, 0), TSG_EINVAL,
                 "x held: finalise still refuses "
                 "the z force");
        tsg_model_free(m);
        m = tsg_model_copy(tsg_problem_model(p));
        tsg_model_support(m, 0, TSG_SUPPORT_X | TSG_SUPPORT_Z);
        test_int(tsg_model_finalise(m, msg, sizeof msg), TSG_OK,
                 "x and z held: the loads' net force has no free component (%s)", msg);
        tsg_model_start_state(m, q);
        tsg_model_load_vector(m, 1, q, lv);
        lv[TSG_LV * 1 + TSG_LV_F + 1] += 0.25; /* a y force on body 2 */
        tsg_rigid_analyse(m, lv, q, 1e-12, &ri);
        test_int(ri.unbalanced, 1, "a y force added: tsg_rigid_analyse finds it unbalanced");
        test_abs(fabs(ri.free_dir[1]), 1, 1e-12, "... along the free translation y");
        test_abs(fabs(ri.free_force), 0.25, 1e-12, "... of 0.25 N");
        tsg_model_free(m);
    }
    tsg_problem_free(p);
}

/* ---------------- class 2: a shared node ---------------- */

/* Two struts 0-1 and 1-2 share node 1; nodes 0, 2 and the anchors 4, 5
   pinned; a junction node 3 tied to 0, 1, 2 and lifted; node 1 tied to the
   anchors on both sides and loaded down.  With split (x: 7 node positions),
   node 1 is split in two, strut 2 running 6-2 and a tie of stiffness K and
   free length 0 joining nodes 1 and 6, every node starting at x. */
static tsg_problem *class2(double K, const double *x, size_t steps)
{
    const double x0[7][3] = { { 0, 0, 0 },    { 50, 5, 40 }, { 100, 0, 0 }, { 50, 30, 80 },
                              { 50, -60, 0 }, { 50, 60, 0 }, { 50, 5, 40 } };
    const double f3[3] = { 0.5, -1, 6 }, f1[3] = { 0, 0, -2 };
    tsg_model *m = tsg_model_new();
    tsg_problem *p;
    size_t i;
    for (i = 0; i < (K > 0 ? 7u : 6u); i++)
        tsg_model_add_node(m, x ? x + 3 * i : x0[i], NULL);
    tsg_model_add_strut_nodes(m, 0, 1, 0, NULL);
    /* strut 2 of the length of nodes 1-2 at the start */
    tsg_model_add_strut_nodes(m, K > 0 ? 6 : 1, 2, sqrt(50 * 50 + 5 * 5 + 40 * 40), NULL);
    tsg_model_support(m, 0, TSG_SUPPORT_ALL);
    tsg_model_support(m, 2, TSG_SUPPORT_ALL);
    tsg_model_support(m, 4, TSG_SUPPORT_ALL);
    tsg_model_support(m, 5, TSG_SUPPORT_ALL);
    tsg_model_add_tie_nodes(m, 1, 3, 0.8, 30, TSG_TIE_SPRING, "a", NULL);
    tsg_model_add_tie_nodes(m, 0, 3, 0.4, 60, TSG_TIE_SPRING, "b", NULL);
    tsg_model_add_tie_nodes(m, 2, 3, 0.4, 60, TSG_TIE_SPRING, "c", NULL);
    tsg_model_add_tie_nodes(m, 1, 4, 0.3, 50, TSG_TIE_SPRING, "d", NULL);
    tsg_model_add_tie_nodes(m, 1, 5, 0.3, 50, TSG_TIE_SPRING, "e", NULL);
    if (K > 0)
        tsg_model_add_tie_nodes(m, 1, 6, K, 0, TSG_TIE_SPRING, "joint", NULL);
    tsg_model_add_node_load(m, 3, f3);
    tsg_model_add_node_load(m, 1, f1);
    p = tsg_problem_alloc(m);
    tsg_problem_set_steps(p, steps);
    return p;
}

static void test_class2(void)
{
    tsg_problem *p = class2(0, NULL, 4);
    tsg_result *r = solve_ok("class 2 (shared node, KKT)", p, 1);
    double prev = HUGE_VAL, d = 0, gap = 0;
    int e;
    if (!r) {
        tsg_problem_free(p);
        return;
    }
    test_int((long)tsg_model_neq(tsg_result_model(r)), 3,
             "class 2: 3 equations for the shared "
             "node");
    test_le(1e-3,
            fabs(last(r)->multiplier[0]) + fabs(last(r)->multiplier[1]) +
                fabs(last(r)->multiplier[2]),
            "class 2: the shared node carries a force (the multipliers, N)");
    /* the split model, started at the KKT solution (its node 6 a hundredth
       of a mm off node 1, so that the joint has a direction), converges to
       it as the joint's stiffness grows: the gap is the joint force over K,
       so each decade of K takes a decade off the difference */
    for (e = 2; e <= 4; e++) {
        const double K = pow(10, e);
        double x[21];
        tsg_problem *ps;
        tsg_result *rs;
        memcpy(x, last(r)->nodes, 18 * sizeof *x);
        memcpy(x + 18, last(r)->nodes + 3, 3 * sizeof *x);
        x[19] += 0.01;
        ps = class2(K, x, 1);
        /* the stiff joint's tension k w, with w a hundredth of the nodes'
           coordinates, carries their round-off times K: the reference is
           solved to 1e-10 */
        tsg_problem_options(ps)->ftol = 1e-10;
        rs = solve_ok("class 2 split by a stiff tie", ps, 1);
        if (rs) {
            const tsg_step *a = last(r), *b = last(rs);
            size_t k;
            d = 0;
            for (k = 0; k < 18; k++)
                d = fmax(d, fabs(a->nodes[k] - b->nodes[k]));
            for (k = 0; k < 2; k++)
                d = fmax(d, fabs(a->strut_force[k] - b->strut_force[k]) * 100 /
                                fabs(a->strut_force[k]));
            gap = b->tie_length[5];
            test_le(d, prev * 0.15,
                    "class 2: the split model (K = 1e%d) converges to the "
                    "KKT solve (nodes in mm, strut forces relative x 100)",
                    e);
            test_le(d, 10 * gap, "class 2: ... within ten times the joint's gap (mm)");
            prev = d;
        }
        tsg_result_free(rs);
        tsg_problem_free(ps);
    }
    test_le(d, 1e-3,
            "class 2: at K = 1e4 the split model agrees with the KKT solve to 1e-3 "
            "(mm; the gap is the joint force over K)");
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- a cable net against force density ---------------- */

static void test_cable_net(void)
{
    const double x[6][3] = { { 0, 0, 0 },    { 100, 0, 10 }, { 100, 100, 0 },
                             { 0, 100, 10 }, { 45, 55, -5 }, { 60, 40, -8 } };
    tsg_model *m = tsg_model_new();
    tsg_problem *p;
    tsg_result *r;
    size_t i;
    for (i = 0; i < 6; i++)
        tsg_model_add_node(m, x[i], NULL);
    for (i = 0; i < 4; i++) {
        tsg_model_support(m, i, TSG_SUPPORT_ALL);
        tsg_model_add_tie_nodes(m, i, 4 + i % 2, 0.6, 50, TSG_TIE_CABLE, "c", NULL);
        tsg_model_add_tie_nodes(m, i, 5 - i % 2, 0.2, 60, TSG_TIE_CABLE, "d", NULL);
    }
    tsg_model_add_tie_nodes(m, 4, 5, 1.2, 5, TSG_TIE_CABLE, "j", NULL);
    p = tsg_problem_alloc(m);
    r = solve_ok("cable net (no load, prestressed)", p, 1);
    if (r) {
        /* force density (Schek): q_k = t_k / w_k of the solved state; the
           free nodes from D_ff x_f = -D_fx x_x must be the solved ones */
        const tsg_step *s = last(r);
        const tsg_model *mr = tsg_result_model(r);
        const size_t nt = tsg_model_nties(mr);
        size_t ends[18];
        double q[9], xyz[18], err = 0, tmin = HUGE_VAL;
        unsigned char fixed[6] = { 1, 1, 1, 1, 0, 0 };
        tsg_formfind_info info;
        for (i = 0; i < nt; i++) {
            tsg_model_tie_nodes(mr, i, ends + 2 * i);
            q[i] = s->tie_tension[i] / s->tie_length[i];
            tmin = fmin(tmin, s->tie_tension[i]);
        }
        memcpy(xyz, s->nodes, sizeof xyz);
        for (i = 12; i < 18; i++)
            xyz[i] = 0; /* the free nodes come from the solve */
        test_le(1e-3, tmin, "cable net: every cable taut at the solution (N)");
        test_int(tsg_formfind(6, nt, ends, q, fixed, NULL, xyz, &info, NULL, 0), TSG_OK,
                 "cable net: tsg_formfind with the solution's force densities");
        for (i = 12; i < 18; i++)
            err = fmax(err, fabs(xyz[i] - s->nodes[i]));
        test_le(err, 1e-9, "cable net: the force density solution is the solved state (mm)");
        test_le(1e-2, fabs(s->nodes[12] - x[4][0]) + fabs(s->nodes[14] - x[4][2]),
                "cable net: the junction moved from its start (mm; the check can fail)");
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ---------------- the class does not depend on the gauge ---------------- */

/* The free prism under its pair with the gauge held at two other sets of
   coordinates (by moving the structure so that complete pivoting picks
   others): the same eigenvalues and class. */
static void test_gauge_independence(void)
{
    tsg_problem *p = free_prism(1, 1, 4, 2);
    tsg_result *r = solve_ok("gauge: the free prism", p, 1);
    if (r) {
        const tsg_step *s = last(r);
        const tsg_model *m = tsg_result_model(r);
        tsg_rigid_info ri;
        const size_t nq = tsg_model_nq(m);
        double *T = malloc(6 * nq * sizeof *T), eig[64], eig2[64], err = 0, big = 0;
        size_t g[6], ng, k, neig = 0, neig2 = 0, idx = 0, idx2 = 0, i;
        tsg_stab_class c1 = TSG_STAB_UNKNOWN, c2 = TSG_STAB_UNKNOWN;
        tsg_rigid_analyse(m, s->lv, s->q, 1e-12, &ri);
        ng = tsg_rigid_gauge_nodes(m, s->q, &ri, 1e-12, g, NULL, NULL, 0);
        test_int((long)ng, 4, "gauge: 4 coordinates chosen");
        tsg_rigid_motion_tangents(m, s->q, &ri, ri.gauge, ri.ngauge, T);
        tsg_stability_nodes(m, s->lv, s->q, NULL, T, ri.ngauge, 1e-12, 1e-9, eig, &neig, &c1, &idx);
        /* another basis of the same gauge modes (a rotation of the rows)
           gives another Z; the eigenvalues are those of the same operator */
        {
            double rot[36];
            const double c = cos(0.7), sn = sin(0.7);
            memcpy(rot, ri.gauge, sizeof rot);
            for (k = 0; k < 6; k++) {
                rot[k] = c * ri.gauge[k] + sn * ri.gauge[18 + k];
                rot[18 + k] = -sn * ri.gauge[k] + c * ri.gauge[18 + k];
            }
            tsg_rigid_motion_tangents(m, s->q, &ri, rot, ri.ngauge, T);
        }
        tsg_stability_nodes(m, s->lv, s->q, NULL, T, ri.ngauge, 1e-12, 1e-9, eig2, &neig2, &c2,
                            &idx2);
        test_int((long)neig2, (long)neig, "gauge: the same number of eigenvalues");
        for (i = 0; i < neig && i < neig2; i++) {
            err = fmax(err, fabs(eig[i] - eig2[i]));
            big = fmax(big, fabs(eig[i]));
        }
        test_le(err, 1e-12 * big,
                "gauge: the eigenvalues do not depend on the basis of the "
                "gauge modes");
        test_int(c2, c1, "gauge: the same class");
        test_int(c1, s->stab_class, "gauge: the class tsg_solve reported");
        test_int((long)neig, (long)(nq - 4),
                 "gauge: nq - 4 eigenvalues (no held coordinate, "
                 "4 gauge modes)");
        free(T);
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The free prism and its loads turned by a rotation about an oblique axis
   and moved: the same Pi, tensions, strut forces and classes at every state
   (invariance under a rigid motion), whichever coordinates hold the gauge
   in each (complete pivoting picks them from the moved tangents). */
static void test_rigid_motion_invariance(void)
{
    tsg_problem *p = free_prism(1, 1, 4, 4), *p2;
    tsg_model *m = tsg_problem_model(p), *m2;
    const double ax[3] = { 0.3, -0.8, 0.52 }, t[3] = { 12, -7, 33 }, th = 1.1;
    double R[9], n[3], nn = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    tsg_result *r, *r2;
    size_t i, k;
    int a, b;
    for (a = 0; a < 3; a++)
        n[a] = ax[a] / nn;
    for (a = 0; a < 3; a++) /* Rodrigues */
        for (b = 0; b < 3; b++)
            R[3 * a + b] = (a == b ? cos(th) : 0) + (1 - cos(th)) * n[a] * n[b];
    R[1] -= sin(th) * n[2], R[2] += sin(th) * n[1], R[3] += sin(th) * n[2];
    R[5] -= sin(th) * n[0], R[6] -= sin(th) * n[1], R[7] += sin(th) * n[0];
    m2 = moved_copy(m, R, t, 0, NULL);
    p2 = tsg_problem_alloc(m2);
    tsg_problem_set_steps(p2, 4);
    r = solve_ok("rigid motion: the free prism", p, 1);
    r2 = solve_ok("rigid motion: the free prism turned and moved", p2, 1);
    if (r && r2) {
        double pe = 0, te = 0, ne = 0;
        int same = 1, other_gauge = 0;
        for (i = 0; i < tsg_result_nsteps(r); i++) {
            const tsg_step *x = tsg_result_step(r, i), *y = tsg_result_step(r2, i);
            same &= x->stab_class == y->stab_class && x->stab_index == y->stab_index;
            pe = fmax(pe, fabs(x->pi - y->pi) / fabs(x->pi));
            for (k = 0; k < 9; k++)
                te = fmax(te, fabs(x->tie_tension[k] - y->tie_tension[k]));
            for (k = 0; k < 3; k++)
                ne = fmax(ne, fabs(x->strut_force[k] - y->strut_force[k]));
        }
        for (k = 0; k < tsg_result_ngauge(r); k++)
            other_gauge |= tsg_result_gauge(r, k) != tsg_result_gauge(r2, k);
        test_int(other_gauge, 1, "rigid motion: the gauge holds other coordinates");
        test_int(same, 1, "rigid motion: the same class and index at every state");
        test_le(pe, 1e-12,
                "rigid motion: the same Pi (relative; the loads turn with the "
                "structure and the pair balances, so W is invariant)");
        test_le(te, 1e-10, "rigid motion: the same tie tensions (N)");
        test_le(ne, 1e-10, "rigid motion: the same strut forces (N)");
    }
    tsg_result_free(r);
    tsg_result_free(r2);
    tsg_problem_free(p);
    tsg_problem_free(p2);
}

/* Example 1 as nodes solved in one step from its unloaded state with the
   bases spread 2.6 times about the origin (tests/test_gauge.c's trap for
   the thesis model): the gauge chosen at the start holds coordinates whose
   held values no equilibrium has, so Newton stops with their residuals
   unbalanced; held anew where it went, the step converges.  Reference: the
   independent verification of the state, and the tie lengths of the
   thesis model's solve from the same start (one of the three asymmetric
   equilibria the prism's symmetry maps onto each other). */
static void test_regauge(void)
{
    tsg_problem *pt, *pn;
    tsg_result *rt, *rn;
    example1_models(2.6, 1, &pt, &pn);
    rt = solve_ok("bases spread 2.6x (thesis model)", pt, 0);
    rn = solve_ok("bases spread 2.6x (nodes): the gauge chosen again", pn, 1);
    if (rt && rn) {
        double d = 0, w1[9], w2[9];
        size_t k;
        for (k = 0; k < 9; k++) {
            w1[k] = last(rt)->tie_length[k];
            w2[k] = last(rn)->tie_length[k];
        }
        /* the same equilibrium up to the prism's symmetry: the sorted tie
           lengths of each family */
        for (k = 0; k < 3; k++) {
            double *a = w1 + 3 * k, *b = w2 + 3 * k, t;
            int x, y;
            for (x = 0; x < 3; x++)
                for (y = x + 1; y < 3; y++) {
                    if (a[y] < a[x])
                        t = a[x], a[x] = a[y], a[y] = t;
                    if (b[y] < b[x])
                        t = b[x], b[x] = b[y], b[y] = t;
                }
        }
        for (k = 0; k < 9; k++)
            d = fmax(d, fabs(w1[k] - w2[k]));
        test_le(d, 1e-8,
                "bases spread 2.6x: the tie lengths of the thesis model's solve, up to "
                "the symmetry (mm)");
    }
    tsg_result_free(rt);
    tsg_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

/* ---------------- Newton's third law per strut and contact ---------------- */

/* The strut wrench balance (tsg_newton3_nodes) and the contact distances of
   node states: Example 1 as nodes against the thesis model's contact check
   (which computes the struts' ends from q by eqs. 3.6-3.7, not from the
   nodes), the balance at every state against its yardstick, a perturbed
   state against the balance (the check fails), and the class-2 structure's
   shared node. */
static void test_newton3_contact(void)
{
    tsg_problem *pt, *pn, *pc = class2(0, NULL, 4);
    tsg_result *rt, *rn, *rc;
    size_t i;
    example1_models(1, 10, &pt, &pn);
    rt = solve_ok("Example 1 (thesis model)", pt, 0);
    rn = solve_ok("Example 1 as nodes", pn, 1);
    rc = solve_ok("class 2", pc, 1);
    if (rt && rn) {
        double dd = 0, dt = 0, n3 = 0;
        for (i = 0; i < tsg_result_nsteps(rn); i++) {
            const tsg_step *a = tsg_result_step(rt, i), *b = tsg_result_step(rn, i);
            /* the two states agree to 1e-10 Ls in q (test_example1): the
               distances to that times a few Ls */
            dd = fmax(dd, fabs(a->strut_distance - b->strut_distance));
            dt = fmax(dt, fabs(a->tie_distance - b->tie_distance));
            n3 = fmax(n3, b->newton3_max / b->residual_scale);
            test_int(b->touching, a->touching,
                     "Example 1 as nodes, state %zu: touching as the thesis model", i);
        }
        test_le(dd, 1e-7,
                "Example 1 as nodes: least strut-strut distance equals the thesis model's at "
                "every state (mm)");
        test_le(dt, 1e-7,
                "Example 1 as nodes: least tie-strut distance equals the thesis model's at "
                "every state (mm)");
        test_le(n3, 1e-10,
                "Example 1 as nodes: every strut's wrench balance in Pluecker coordinates, "
                "relative to the residual's yardstick (ftol 1e-12)");
        {
            /* node 2 (strut 1's top) moved 1 mm along x, the strut forces
               and reactions kept: the ties at it pull differently and the
               balance fails by about k x 1 mm x Ls */
            const tsg_step *s = last(rn);
            const tsg_model *m = tsg_result_model(rn);
            double x[18], dev = NAN, dev0 = NAN;
            memcpy(x, s->nodes, sizeof x);
            tsg_newton3_nodes(m, s->lv, x, s->strut_force, s->node_reaction, NULL, &dev0);
            x[3] += 1;
            test_int(tsg_newton3_nodes(m, s->lv, x, s->strut_force, s->node_reaction, NULL, &dev),
                     TSG_OK, "tsg_newton3_nodes on a perturbed state: TSG_OK");
            test_ge(dev, 1e-4 * s->residual_scale,
                    "a top moved by 1 mm: the wrench balance fails (relative deviation "
                    "above 1e-4)");
            test_ge(dev, 1e4 * dev0, "... by more than 1e4 times the equilibrium's");
            test_int(tsg_newton3_nodes(tsg_result_model(rt), s->lv, x, s->strut_force,
                                       s->node_reaction, NULL, &dev),
                     TSG_EINVAL, "tsg_newton3_nodes refuses a thesis model");
        }
    }
    if (rc) {
        const tsg_step *s = last(rc);
        test_le(s->newton3_max, 1e-10 * s->residual_scale,
                "class 2: the wrench balance of both struts, the other's force at the shared "
                "node included");
        test_int(isinf(s->strut_distance) != 0, 1,
                 "class 2: struts joined at a node are not compared (no strut pair left)");
    }
    tsg_result_free(rt);
    tsg_result_free(rn);
    tsg_result_free(rc);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
    tsg_problem_free(pc);
}

/* ---------------- the gauge modes along a load path ---------------- */

/* The largest distance of the k orthonormal rows a (of 6) from the span of
   the k orthonormal rows b: |a_i - sum_j (a_i . b_j) b_j|. */
static double span_distance(const double *a, const double *b, size_t k)
{
    double worst = 0;
    size_t i, j, l;
    for (i = 0; i < k; i++) {
        double r[6], n = 0;
        memcpy(r, a + 6 * i, sizeof r);
        for (j = 0; j < k; j++) {
            double d = 0;
            for (l = 0; l < 6; l++)
                d += a[6 * i + l] * b[6 * j + l];
            for (l = 0; l < 6; l++)
                r[l] -= d * b[6 * j + l];
        }
        for (l = 0; l < 6; l++)
            n += r[l] * r[l];
        worst = fmax(worst, sqrt(n));
    }
    return worst;
}

/* tsg_rigid_gauge_cached along Example 1 as nodes (src/physics/rigid_cache.h)
   against tsg_rigid_analyse at every state: the same number of gauge modes
   and the same span (to 1e-12: sym_tol, the null space's own tolerance), the
   SVD skipped from the second loaded state on (the loads' lines, vertical,
   and the bases' sliding plane do not change: the rotation about z stays a
   gauge mode exactly), a fresh call the very modes of tsg_rigid_analyse
   (the same SVD, bit for bit), and a new SVD when a lateral force turns the
   loads' lines (1 mode left: the translation normal to the net force in
   the floor's plane). */
static void test_rigid_cache(void)
{
    tsg_problem *pt, *pn;
    tsg_result *rn;
    example1_models(1, 10, &pt, &pn);
    rn = solve_ok("gauge cache: Example 1 as nodes", pn, 0);
    if (rn) {
        const tsg_model *m = tsg_result_model(rn);
        tsg_rigid_cache *c = tsg_rigid_cache_alloc(m);
        tsg_rigid_info ri, rc;
        double dist = 0, lv[TSG_LV * 3];
        size_t i, nsvd = 0, nmodes_bad = 0;
        int reused = 0, same = 1;
        test_int(c != NULL, 1, "gauge cache: allocated");
        for (i = 0; c && i < tsg_result_nsteps(rn); i++) {
            const tsg_step *s = tsg_result_step(rn, i);
            tsg_rigid_analyse(m, s->lv, s->q, 1e-12, &ri);
            tsg_rigid_gauge_cached(m, s->lv, s->q, 1e-12, 0, c, &rc, &reused);
            nsvd += !reused;
            nmodes_bad += rc.ngauge != ri.ngauge;
            if (rc.ngauge == ri.ngauge)
                dist = fmax(dist, span_distance(rc.gauge, ri.gauge, ri.ngauge));
        }
        test_int((long)nmodes_bad, 0,
                 "gauge cache: the number of gauge modes of tsg_rigid_analyse at every state");
        test_le(dist, 1e-12, "gauge cache: the modes span those of tsg_rigid_analyse");
        test_int((long)nsvd, 2,
                 "gauge cache: 2 SVDs in the 11 states (the start with no load, the first "
                 "loaded state), the other 9 reuse them");
        if (c) {
            const tsg_step *s = last(rn);
            tsg_rigid_analyse(m, s->lv, s->q, 1e-12, &ri);
            tsg_rigid_gauge_cached(m, s->lv, s->q, 1e-12, 1, c, &rc, &reused);
            test_int(reused, 0, "gauge cache: fresh: the SVD done");
            same = rc.ngauge == ri.ngauge && memcmp(rc.gauge, ri.gauge, sizeof ri.gauge) == 0 &&
                   memcmp(rc.centre, ri.centre, sizeof ri.centre) == 0;
            test_int(same, 1, "gauge cache: fresh: the modes of tsg_rigid_analyse bit for bit");
            memcpy(lv, s->lv, sizeof lv);
            lv[TSG_LV * 1 + TSG_LV_F + 0] += 2; /* 2 N along x on strut 2 */
            tsg_rigid_analyse(m, lv, s->q, 1e-12, &ri);
            tsg_rigid_gauge_cached(m, lv, s->q, 1e-12, 0, c, &rc, &reused);
            test_int(reused, 0, "gauge cache: a lateral force: a new SVD");
            test_int((long)rc.ngauge, 1,
                     "gauge cache: a lateral force: 1 gauge mode (y, normal to the net force)");
            test_int((long)ri.ngauge, 1, "gauge cache: tsg_rigid_analyse agrees: 1 mode");
        }
        tsg_rigid_cache_free(c);
    }
    tsg_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

int main(void)
{
    test_example1();
    test_free_prism();
    test_units();
    test_settle();
    test_unbalanced();
    test_class2();
    test_cable_net();
    test_gauge_independence();
    test_rigid_motion_invariance();
    test_regauge();
    test_rigid_cache();
    test_newton3_contact();
    return test_summary("test_solve_nodes");
}
