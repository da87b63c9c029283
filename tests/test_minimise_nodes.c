/* SPDX-License-Identifier: MIT */
/* The minimisers on structures of nodes and members (src/analysis/solve_nodes.c,
   src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c), each against an
   independent reference:
   - an independent second solve on every bundled general problem (every
     file of tests/nodes/ and problems/nodes/, globbed): each minimiser
     that takes the structure (SLSQP and Ipopt with its equality
     constraints, MMA, CCSAQ and L-BFGS where it has none) follows the load
     path; every state it reports passes the verification
     (tsg_verify_nodes) and is a minimum; at every load step that starts
     from an equilibrium, Newton on the KKT system from the minimiser's
     previous state at the same load, where it reaches a minimum, reaches
     the minimiser's state; and Newton's own path, at every state where it
     is a minimum, is the minimiser's.  Compared: every node within 1e-9 of
     the longest strut (a structure with gauge modes: every distance
     between two nodes, which does not depend on the gauge), every tie's
     tension, strut's force and support's reaction within 1e-9 of the
     largest of them.  SLSQP and Ipopt are compared with the Newton polish
     off as well (their own states): Ipopt to 1e-9, SLSQP to 1e-5 (NLopt's
     SLSQP stops 2e-6 of the longest strut short on Example 1, its states
     passing the verification at kkt_tol).  What a file needs apart (more
     steps, a step to another minimum, a method that reaches none) is in
     notes[] with its reason, which the output prints;
   - the methods that take no equality constraint refuse a structure with
     one (class 2) with TSG_EINVAL and a message naming the method;
   - solver.tension: the class-2 structure's tie held at its free length
     against the same structure with that tie a strut of that length (the
     multiplier its compression); the constraints' gradients and Hessian
     against finite differences;
   - the comparison with Newton (newton_comparison) by the nodes;
   - units: the same problem with lengths x1000 and forces x9.81 gives the
     same answers scaled, for a minimiser. */
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

/* The second solve runs on every file of these directories (globbed: a
   file added there is covered). */
static const char *const problem_dirs[] = { "tests/nodes", "problems/nodes" };

/* What a file needs beside its own settings, and why (the test prints it):
   the load steps of the second solve (0: the file's), the steps at which a
   minimiser goes down into another minimum than Newton reaches from the
   same start (second_solve), and the methods (bits 1 << tsg_method) that
   reach no minimum on it, which must say so (TSG_ENOCONV, the last state
   not converged) and are then not compared.  A file not listed has none;
   every file's minimiser path is compared with Newton's own path where
   Newton's states are minima, and must lie on it.
   class2.json in 16 steps rather than its 4: at 4 the minimisers
   leave the branch at load factor 0.5, from the state at 0.25 (Pi 108.35)
   for another minimum (Pi 67.27, the branch the settled start follows),
   where Newton from the same state stays on it (Pi 60.29, the state the
   path in 16 steps reaches continuously): a minimiser goes down into
   whichever basin the start lies in at the new load, and at a step of a
   quarter of the load this bistable structure has two (Ipopt lands in
   the other, Newton from its state at 0.25 in the first).  In 16 steps,
   from the minimum at 0.0625 (Pi 140.46) the minimisers went down at
   0.125 to Pi 129.66, where Newton from the same state reaches Pi 131.56;
   the check of the branch (docs/solver.md "Snap-through") now keeps them
   on the branch through 0.0625, the minimum Pi 131.56 at 0.125, to the
   fold at 0.6065 (tensegrity path's), where they snap through: no step
   goes to a lower minimum, and the snap's step is not compared.
   tower2.json: the minimum through load factor 0.8 ends in a fold at
   0.8803 (tensegrity path locates it at 0.880270457; solved in 400
   steps, its least eigenvalue is 15.1 at 0.875 and 2.87 at 0.88, and
   Newton stops at 0.8825); the last step, 0.8 to 1, crosses it, and the minimisers and Newton's own path (its predictor)
   land in the same minimum beyond it (Pi 380.60, compared), which Newton
   from the state at 0.8 with no predictor does not reach in max_iter
   (not compared).
   octahedron.json: the settled start is at the symmetric orientation
   where the squeeze does no work to first order along the two rotations
   across the loads' line (Newton from it reaches the saddle of index 2);
   MMA and CCSAQ, whose separable convex approximations follow the
   gradient, are still by that saddle after opt_maxeval evaluations (Pi
   1653.8 against the saddle's 1654.0), where SLSQP, Ipopt and L-BFGS turn the
   octahedron over to the minimum (Pi 1374.5). */
static const struct {
    const char *path;
    size_t steps, lower;
    unsigned stall;
    size_t refused;
    const char *why;
} notes[] = {
    { "tests/nodes/example2_nodes.json", 0, 0, 0, 9,
      "Newton's second solve starts from each state's nodes, where strut 3 lies within 45 "
      "degrees of the x axis: its joint moments are then refused (its chart is turned, "
      "docs/model.md); Newton's own path is compared" },
    { "tests/nodes/class2.json", 16, 0, 0, 0,
      "in 16 steps: the branch through load factor 0.0625 ends in a fold at 0.6065, where the "
      "minimisers snap through (the snap's step not compared; docs/solver.md)" },
    { "problems/nodes/class2.json", 16, 0, 0, 0,
      "in 16 steps, not its 4: at a step of a quarter of the load this bistable structure has "
      "two minima, and from one state a minimiser and Newton may each land in either; in 16, "
      "the fold of tests/nodes/class2.json (docs/solver.md)" },
    { "problems/nodes/tower2.json", 0, 0, 0, 0,
      "the last step crosses a fold at load factor 0.8803: Newton from the state at 0.8 with "
      "no predictor does not reach the minimum beyond it (Newton's own path does)" },
    { "problems/nodes/octahedron.json", 0, 0, 1u << TSG_METHOD_MMA | 1u << TSG_METHOD_CCSAQ, 0,
      "MMA and CCSAQ stay by the saddle of index 2 where the squeeze starts (the symmetric "
      "orientation) and reach no minimum in opt_maxeval evaluations" },
};

/* Two states further apart than this (node_difference) are two
   equilibria, not one reached to two tolerances. */
#define OTHER_EQUILIBRIUM 1e-3

/* A copy of the general model m with the nodes at x (3 per node; NULL: m's
   own), every length times ls, every force times fs, every node load and
   the struts' weight and every load on a strut times lambda more, supports,
   elastic struts and tie
   kinds and names kept, and tie
   `as_strut` (none if out of range) made a rigid strut of its free length,
   the last strut.  NULL if out of memory. */
static tsg_model *copy_as(const tsg_model *m, const double *x, double ls, double fs, double lambda,
                          size_t as_strut)
{
    tsg_model *c = tsg_model_new();
    size_t i, nodes[2];
    int ok = c != NULL;
    for (i = 0; ok && i < tsg_model_nnodes(m); i++) {
        const double *p = x ? x + 3 * i : tsg_model_node(m, i);
        const double y[3] = { ls * p[0], ls * p[1], ls * p[2] };
        ok = tsg_model_add_node(c, y, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nnodes(m); i++)
        if (tsg_model_supported(m, i))
            ok = tsg_model_support(c, i, tsg_model_supported(m, i)) == TSG_OK;
    for (i = 0; ok && i < tsg_model_nstruts(m); i++) {
        tsg_model_strut_nodes(m, i, nodes);
        ok = tsg_model_add_strut_nodes(c, nodes[0], nodes[1], ls * tsg_model_length(m, i), NULL) ==
             TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nties(m); i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        tsg_model_tie_nodes(m, i, nodes);
        if (i == as_strut)
            ok = tsg_model_add_strut_nodes(c, nodes[0], nodes[1], ls * t->free_length, NULL) ==
                 TSG_OK;
        else
            ok = tsg_model_add_tie_nodes(c, nodes[0], nodes[1], t->k * fs / ls, t->free_length * ls,
                                         t->kind, t->name, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nbars(m); i++) {
        double k, w0;
        tsg_model_bar(m, i, nodes, &k, &w0);
        ok = tsg_model_add_bar_nodes(c, nodes[0], nodes[1], k * fs / ls, w0 * ls, NULL) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nnode_loads(m); i++) {
        size_t node;
        double f[3];
        int k;
        tsg_model_node_load(m, i, &node, f);
        for (k = 0; k < 3; k++)
            f[k] *= fs * lambda;
        ok = tsg_model_add_node_load(c, node, f) == TSG_OK;
    }
    for (i = 0; ok && i < tsg_model_nloads(m); i++) {
        /* loads on struts: a force (or turning force) at a distance along
           the strut, joint moments (force times length) */
        tsg_load l = *tsg_model_load(m, i);
        int k;
        for (k = 0; k < 3; k++)
            l.force[k] *= fs * lambda;
        l.at *= ls;
        l.moment_eps *= fs * ls * lambda;
        l.moment_beta *= fs * ls * lambda;
        l.magnitude *= fs * lambda;
        ok = tsg_model_add_load(c, &l) == TSG_OK;
    }
    if (ok && tsg_model_gravity(m) > 0)
        ok = tsg_model_set_gravity(c, tsg_model_gravity(m) * fs * lambda) == TSG_OK;
    if (!ok) {
        tsg_model_free(c);
        return NULL;
    }
    return c;
}

static tsg_model *scaled_copy(const tsg_model *m, const double *x, double ls, double fs,
                              double lambda)
{
    return copy_as(m, x, ls, fs, lambda, (size_t)-1);
}

/* How far apart the node sets a and b (3 nn numbers each) are, over lmax:
   the largest difference of a node's position, or with gauged (1: the
   structure has gauge modes, and the two may differ by a rigid motion) of
   a distance between two nodes. */
static double node_difference(const double *a, const double *b, size_t nn, double lmax, int gauged)
{
    double d = 0;
    size_t i, j, k;
    for (i = 0; i < nn; i++) {
        if (!gauged) {
            for (k = 0; k < 3; k++)
                d = fmax(d, fabs(a[3 * i + k] - b[3 * i + k]));
            continue;
        }
        for (j = 0; j < i; j++) {
            double da = 0, db = 0;
            for (k = 0; k < 3; k++) {
                da += (a[3 * i + k] - a[3 * j + k]) * (a[3 * i + k] - a[3 * j + k]);
                db += (b[3 * i + k] - b[3 * j + k]) * (b[3 * i + k] - b[3 * j + k]);
            }
            d = fmax(d, fabs(sqrt(da) - sqrt(db)));
        }
    }
    return d / lmax;
}

/* The minimiser's path r of problem p: every state after the start
   converged, passed the verification (within ftol of its yardsticks,
   kkt_tol for a state Newton did not polish) and is a minimum. */
static void check_minimiser_states(const char *what, const tsg_problem *p, const tsg_result *r)
{
    const tsg_options *o = tsg_problem_options_const(p);
    const double lmax = tsg_model_longest(tsg_result_model(r));
    size_t i, bad = 0, notmin = 0;
    double worst = 0;
    for (i = 1; i < tsg_result_nsteps(r); i++) {
        const tsg_step *s = tsg_result_step(r, i);
        const double tol = s->polished ? o->ftol : o->kkt_tol, fs = tol * s->residual_scale;
        worst = fmax(worst, s->residual_max / s->residual_scale);
        if (!s->converged || !(s->residual_max <= fs) || !(s->nodal_imbalance * lmax <= fs) ||
            !(s->reaction_balance * lmax <= fs) || !(s->constraint_max <= tol * lmax))
            bad++;
        notmin += s->stab_class != TSG_STAB_MINIMUM;
    }
    test_int((long)bad, 0, "%s: states failing the verification (worst relative residual %.3g)",
             what, worst);
    test_int((long)notmin, 0, "%s: states that are no minimum", what);
}

/* How far apart the forces of states a and b of model m are, over the
   largest of a's: every tie's tension, every strut's axial force and every
   support's reaction (each does not depend on the gauge: the gauge modes
   are motions that no support resists).  0 where a state holds none. */
static double force_difference(const tsg_step *a, const tsg_step *b, const tsg_model *m)
{
    const size_t nt = tsg_model_nties(m), ns = tsg_model_nstruts(m) + tsg_model_nbars(m),
                 nn = tsg_model_nnodes(m);
    double d = 0, big = 0;
    size_t i;
    for (i = 0; i < nt; i++) {
        d = fmax(d, fabs(a->tie_tension[i] - b->tie_tension[i]));
        big = fmax(big, fabs(a->tie_tension[i]));
    }
    for (i = 0; a->strut_force && b->strut_force && i < ns; i++) {
        d = fmax(d, fabs(a->strut_force[i] - b->strut_force[i]));
        big = fmax(big, fabs(a->strut_force[i]));
    }
    for (i = 0; a->node_reaction && b->node_reaction && i < 3 * nn; i++) {
        d = fmax(d, fabs(a->node_reaction[i] - b->node_reaction[i]));
        big = fmax(big, fabs(a->node_reaction[i]));
    }
    return big > 0 ? d / big : d;
}

/* What the comparisons of one minimiser's path found: states compared,
   the largest differences of the nodes (node_difference) and of the forces
   (force_difference), and the states not compared because the minimiser
   went down into a lower minimum (second_solve) or the two paths are on
   two branches (path_against_newton). */
typedef struct {
    size_t compared, lower, apart, refused;
    double dx, df;
} comparison;

/* States a (the minimiser's) and b (Newton's, a minimum) of model m at
   load step s: within OTHER_EQUILIBRIUM of each other (node_difference),
   the same equilibrium, compared into *c; further apart, another one,
   said (b is `whose`).  Returns their node_difference. */
static double compare_states(const tsg_step *a, const tsg_step *b, const tsg_model *m, int gauged,
                             size_t s, const char *whose, comparison *c)
{
    const double d =
        node_difference(a->nodes, b->nodes, tsg_model_nnodes(m), tsg_model_longest(m), gauged);
    if (d > OTHER_EQUILIBRIUM) {
        printf("  step %zu: the minimiser's minimum (Pi %.10g) lies %.3g longest struts from "
               "%s (Pi %.10g)%s\n",
               s, a->pi, d, whose, b->pi, a->pi < b->pi ? ", and lower" : "");
        return d;
    }
    c->dx = fmax(c->dx, d);
    c->df = fmax(c->df, force_difference(a, b, m));
    c->compared++;
    return d;
}

/* The second solve of the minimiser's path r of problem p: at every load
   step s whose start, the minimiser's state s - 1, is an equilibrium,
   Newton from that state's nodes at the load of step s (one step of the
   same structure built anew, its own gauge); where it reaches a minimum,
   its state against the minimiser's state s.  A step where the two are
   further apart than OTHER_EQUILIBRIUM and the minimiser's Pi is the lower
   is another minimum, which the minimiser went down into: counted in
   c->lower, not compared (one that is not the lower is compared, and
   fails). */
static void second_solve(const tsg_problem *p, const tsg_result *r, comparison *c)
{
    const tsg_model *m = tsg_problem_model_const(p);
    const size_t n = tsg_problem_steps(p);
    const int gauged = tsg_result_gauge_modes(r, NULL, NULL) > 0;
    size_t s;
    memset(c, 0, sizeof *c);
    for (s = 1; s < tsg_result_nsteps(r); s++) {
        const tsg_step *prev = tsg_result_step(r, s - 1), *cur = tsg_result_step(r, s);
        tsg_model *cm;
        tsg_problem *np;
        tsg_result *nr = NULL;
        char msg[TSG_MESSAGE_MAX] = "";
        if (!prev->converged)
            continue; /* the given nodes, which need not be an equilibrium */
        cm = scaled_copy(m, prev->nodes, 1, 1, (double)s / (double)n);
        np = cm ? tsg_problem_alloc(cm) : NULL;
        if (!np)
            continue;
        tsg_problem_options(np)->output = tsg_problem_options_const(p)->output;
        if (tsg_solve(np, &nr, msg, sizeof msg) == TSG_EINVAL) {
            c->refused++;
            printf("  step %zu: not compared: Newton from the same start refuses it (%s)\n", s,
                   msg);
        } else if (nr == NULL || tsg_result_status(nr) != TSG_OK) {
            printf("  step %zu: not compared: Newton from the same start does not converge (%s)\n",
                   s, nr ? tsg_result_message(nr) : msg);
        } else {
            const tsg_step *b = tsg_result_step(nr, tsg_result_nsteps(nr) - 1);
            double d;
            if (b->stab_class != TSG_STAB_MINIMUM)
                printf("  step %zu: not compared: Newton from the same start reaches a %s of index "
                       "%zu (Pi %.10g), the minimiser a minimum (Pi %.10g)\n",
                       s, tsg_stab_class_name(b->stab_class), b->stab_index, b->pi, cur->pi);
            else if ((d = compare_states(cur, b, m, gauged, s, "Newton's from the same start", c)) >
                     OTHER_EQUILIBRIUM) {
                if (cur->pi < b->pi)
                    c->lower++;
                else
                    c->dx = fmax(c->dx, d); /* another minimum, and higher: a failure */
            }
        }
        tsg_result_free(nr);
        tsg_problem_free(np);
    }
}

/* Newton's own path nr against the minimiser's path r of the same
   problem, state by state: where both converged and Newton's state is a
   minimum (a minimiser stops at no saddle), the two states compared
   (compare_states); those further apart are on two branches, counted in
   c->apart. */
static void path_against_newton(const tsg_result *nr, const tsg_result *r, comparison *c)
{
    size_t s, saddles = 0;
    memset(c, 0, sizeof *c);
    for (s = 0; s < tsg_result_nsteps(r) && s < tsg_result_nsteps(nr); s++) {
        const tsg_step *a = tsg_result_step(r, s), *b = tsg_result_step(nr, s);
        if (!a->converged || !b->converged)
            continue;
        if (b->stab_class != TSG_STAB_MINIMUM) {
            saddles++;
            continue;
        }
        if (compare_states(a, b, tsg_result_model(r), tsg_result_gauge_modes(r, NULL, NULL) > 0, s,
                           "Newton's path", c) > OTHER_EQUILIBRIUM)
            c->apart++;
    }
    if (saddles)
        printf("  %zu state(s) of Newton's path not compared: not minima (a minimiser stops at "
               "none)\n",
               saddles);
}

/* The index in notes[] of the file `path`, or -1. */
static int note_of(const char *path)
{
    size_t i;
    for (i = 0; i < sizeof notes / sizeof *notes; i++)
        if (strcmp(notes[i].path, path) == 0)
            return (int)i;
    return -1;
}

/* The file `path` in the load steps its note gives (or its own), with its
   options; NULL, and a failed check, if it cannot be read. */
static tsg_problem *load_noted(const char *path)
{
    const int note = note_of(path);
    tsg_problem *p = load(path);
    if (p && note >= 0 && notes[note].steps)
        tsg_problem_set_steps(p, notes[note].steps);
    return p;
}

/* One file with one minimiser, polished by Newton or not: the path, its
   verification, the second solve and Newton's own path nr (NULL: none). */
static void second_solve_file(const char *path, tsg_method method, int polish, const tsg_result *nr)
{
    const int note = note_of(path);
    const size_t lower = note >= 0 ? notes[note].lower : 0;
    const int stall = note >= 0 && (notes[note].stall >> method & 1u);
    /* Ipopt and the polished states to 1e-9; SLSQP alone 1e-5 (NLopt's
       SLSQP stops 2e-6 of the longest strut short on Example 1, its states
       passing the verification at kkt_tol) */
    const double tol = !polish && method == TSG_METHOD_SLSQP ? 1e-5 : 1e-9;
    tsg_problem *p = load_noted(path);
    tsg_result *r = NULL;
    char what[200], msg[512] = "";
    tsg_status st;
    size_t steps;
    comparison c, cp;
    if (!p)
        return;
    steps = tsg_problem_steps(p);
    if (tsg_model_finalise(tsg_problem_model(p), NULL, 0) == TSG_OK &&
        tsg_model_neq(tsg_problem_model_const(p)) > 0 && method != TSG_METHOD_SLSQP &&
        method != TSG_METHOD_IPOPT) {
        tsg_problem_free(p); /* test_refused */
        return;
    }
    tsg_problem_options(p)->method = method;
    tsg_problem_options(p)->polish = polish;
    snprintf(what, sizeof what, "%s in %zu steps, %s%s", path, steps, tsg_method_name(method),
             polish ? "" : " unpolished");
    if (note >= 0)
        printf("  %s: %s\n", what, notes[note].why);
    st = tsg_solve(p, &r, msg, sizeof msg);
    if (stall && st != TSG_OK) {
        const tsg_step *last = r ? tsg_result_step(r, tsg_result_nsteps(r) - 1) : NULL;
        test_int(st == TSG_ENOCONV && last && !last->converged &&
                     strstr(tsg_result_message(r), "did not converge") != NULL,
                 1, "%s: reaches no minimum, and says so (%s)", what,
                 r ? tsg_result_message(r) : msg);
        tsg_result_free(r);
        tsg_problem_free(p);
        return;
    }
    test_int(st, TSG_OK, "%s: the load path converges (%s)", what,
             st == TSG_OK ? "ok"
             : r          ? tsg_result_message(r)
                          : msg);
    if (!r) {
        tsg_problem_free(p);
        return;
    }
    check_minimiser_states(what, p, r);
    second_solve(p, r, &c);
    /* every step but the first may start from the given nodes (not an
       equilibrium) or lead Newton to a saddle (Example 1's last step, the
       squeezed free prism's first: a compressive dead pair across its
       axis), and but a snap-through (past the fold, Newton from the state
       before finds nothing nearby) */
    test_int((long)c.refused, note >= 0 ? (long)notes[note].refused : 0,
             "%s: second solves refused (a load the start's chart cannot take)", what);
    test_int(c.compared + c.lower + c.refused + 1 + tsg_result_nsnaps(r) >= steps, 1,
             "%s: steps compared with Newton from the same start (%zu of %zu)", what, c.compared,
             steps);
    test_int((long)c.lower, (long)lower,
             "%s: steps to a lower minimum than Newton's from the same start", what);
    test_le(c.dx, tol,
            "%s: the minimiser's states against Newton's from the same start (nodes over the "
            "longest strut)",
            what);
    test_le(c.df, tol,
            "%s: the minimiser's states against Newton's from the same start (tensions, strut "
            "forces and reactions over the largest)",
            what);
    if (nr) {
        path_against_newton(nr, r, &cp);
        test_int((long)cp.apart, 0,
                 "%s: states on another branch than Newton's path (%zu compared)", what,
                 cp.compared);
        test_le(cp.dx, tol,
                "%s: the minimiser's states against Newton's path (nodes over the longest strut)",
                what);
        test_le(cp.df, tol,
                "%s: the minimiser's states against Newton's path (tensions, strut forces and "
                "reactions over the largest)",
                what);
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

static void test_second_solve(void)
{
    static const tsg_method methods[] = { TSG_METHOD_SLSQP, TSG_METHOD_IPOPT, TSG_METHOD_MMA,
                                          TSG_METHOD_CCSAQ, TSG_METHOD_LBFGS };
    size_t d, f, k;
    for (d = 0; d < sizeof problem_dirs / sizeof *problem_dirs; d++) {
        char pattern[64];
        glob_t g;
        snprintf(pattern, sizeof pattern, "%s/*.json", problem_dirs[d]);
        if (glob(pattern, 0, NULL, &g) != 0) {
            test_int(0, 1, "second solve: the problems %s", pattern);
            continue;
        }
        printf("  second solve: %zu problems in %s\n", (size_t)g.gl_pathc, problem_dirs[d]);
        for (f = 0; f < g.gl_pathc; f++) {
            /* Newton's own path, once per file */
            tsg_problem *p = load_noted(g.gl_pathv[f]);
            tsg_result *nr = NULL;
            char msg[512] = "";
            if (p) {
                tsg_problem_options(p)->method = TSG_METHOD_NEWTON;
                test_int(tsg_solve(p, &nr, msg, sizeof msg), TSG_OK,
                         "%s in %zu steps: Newton's own path converges (%s)", g.gl_pathv[f],
                         tsg_problem_steps(p), nr ? tsg_result_message(nr) : msg);
            }
            for (k = 0; k < sizeof methods / sizeof *methods; k++) {
                if (!tsg_method_available(methods[k]))
                    continue;
                second_solve_file(g.gl_pathv[f], methods[k], 1, nr);
                if (methods[k] == TSG_METHOD_SLSQP || methods[k] == TSG_METHOD_IPOPT)
                    second_solve_file(g.gl_pathv[f], methods[k], 0, nr);
            }
            tsg_result_free(nr);
            tsg_problem_free(p);
        }
        globfree(&g);
    }
}

/* MMA, CCSAQ and L-BFGS take no equality constraint: the class-2
   structure (a node shared by two struts) is refused, naming the method. */
static void test_refused(void)
{
    static const tsg_method methods[] = { TSG_METHOD_MMA, TSG_METHOD_CCSAQ, TSG_METHOD_LBFGS };
    size_t k;
    for (k = 0; k < sizeof methods / sizeof *methods; k++) {
        tsg_problem *p = load("tests/nodes/class2.json");
        tsg_result *r = NULL;
        char msg[512] = "";
        tsg_status st;
        if (!p || !tsg_method_available(methods[k])) {
            tsg_problem_free(p);
            continue;
        }
        tsg_problem_options(p)->method = methods[k];
        st = tsg_solve(p, &r, msg, sizeof msg);
        test_int(st, TSG_EINVAL, "class 2 with %s: refused (%s)", tsg_method_name(methods[k]), msg);
        test_int(strstr(msg, tsg_method_name(methods[k])) != NULL &&
                     strstr(msg, "equality constraint") != NULL,
                 1, "class 2 with %s: the message names the method and the reason",
                 tsg_method_name(methods[k]));
        test_int(r == NULL, 1, "class 2 with %s: no result", tsg_method_name(methods[k]));
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

/* Units: the problem with every length x1000 (mm to um) and every force
   x9.81 (kgf to N) gives, for a minimiser, the same nodes x1000, tensions
   and strut forces x9.81, Pi x9810 and the same classes; compared over the
   longest strut, the largest tension and |Pi| (relative 1e-9). */
static void test_units(const char *path, tsg_method method)
{
    const double ls = 1000, fs = 9.81;
    tsg_problem *p = load(path), *pu = NULL;
    tsg_result *r = NULL, *ru = NULL;
    size_t i, k;
    if (!p || !tsg_method_available(method)) {
        tsg_problem_free(p);
        return;
    }
    pu = tsg_problem_alloc(scaled_copy(tsg_problem_model_const(p), NULL, ls, fs, 1));
    if (pu) {
        *tsg_problem_options(pu) = *tsg_problem_options_const(p);
        tsg_problem_set_steps(pu, tsg_problem_steps(p));
        tsg_problem_options(pu)->method = method;
    }
    tsg_problem_options(p)->method = method;
    test_int(tsg_solve(p, &r, NULL, 0), TSG_OK, "units, %s with %s: solved", path,
             tsg_method_name(method));
    test_int(pu ? tsg_solve(pu, &ru, NULL, 0) : TSG_ENOMEM, TSG_OK,
             "units, %s with %s: solved with lengths x%g, forces x%g", path,
             tsg_method_name(method), ls, fs);
    if (r && ru && tsg_result_nsteps(r) == tsg_result_nsteps(ru)) {
        const tsg_model *m = tsg_problem_model_const(p);
        const double lmax = tsg_model_longest(m);
        double xe = 0, te = 0, pe = 0, tmax = 0;
        int same = 1;
        for (i = 0; i < tsg_result_nsteps(r); i++) {
            const tsg_step *a = tsg_result_step(r, i), *b = tsg_result_step(ru, i);
            same &= a->stab_class == b->stab_class && a->stab_index == b->stab_index &&
                    a->converged == b->converged;
            for (k = 0; k < 3 * tsg_model_nnodes(m); k++)
                xe = fmax(xe, fabs(b->nodes[k] / ls - a->nodes[k]) / lmax);
            for (k = 0; k < tsg_model_nties(m); k++) {
                te = fmax(te, fabs(b->tie_tension[k] / fs - a->tie_tension[k]));
                tmax = fmax(tmax, fabs(a->tie_tension[k]));
            }
            for (k = 0; k < tsg_model_nstruts(m); k++) {
                te = fmax(te, fabs(b->strut_force[k] / fs - a->strut_force[k]));
                tmax = fmax(tmax, fabs(a->strut_force[k]));
            }
            pe = fmax(pe, fabs(b->pi / (fs * ls) - a->pi) / fabs(a->pi));
        }
        test_int(same, 1, "units, %s with %s: the same class, index and convergence at every state",
                 path, tsg_method_name(method));
        test_le(xe, 1e-9, "units, %s with %s: the same nodes, scaled (over the longest strut)",
                path, tsg_method_name(method));
        test_le(te / tmax, 1e-9,
                "units, %s with %s: the same tensions and strut forces, scaled (over the "
                "largest)",
                path, tsg_method_name(method));
        test_le(pe, 1e-9, "units, %s with %s: the same Pi, scaled (relative)", path,
                tsg_method_name(method));
    } else {
        test_int(0, 1, "units, %s with %s: both results with as many states", path,
                 tsg_method_name(method));
    }
    tsg_result_free(r);
    tsg_result_free(ru);
    tsg_problem_free(p);
    tsg_problem_free(pu);
}

/* The comparison with Newton (TSG_OUTPUT_COMPARISON) on structures of
   nodes, by the nodes: the cable net's paths end at one equilibrium (the
   second solve above: 1e-9 of the longest strut); the squeezed free prism's
   Newton path ends at a saddle of index 2 (the two rotations across the
   axis under the dead compressive pair), far from the minimiser's minimum,
   the prism turned over. */
static void test_comparison(void)
{
    static const struct {
        const char *path;
        int same;
    } cases[] = { { "tests/nodes/cable_net.json", 1 }, { "tests/nodes/free_prism.json", 0 } };
    size_t i;
    for (i = 0; i < 2; i++) {
        tsg_problem *p = load(cases[i].path);
        tsg_result *r = NULL;
        tsg_newton_comparison c;
        if (!p || !tsg_method_available(TSG_METHOD_SLSQP)) {
            tsg_problem_free(p);
            continue;
        }
        tsg_problem_options(p)->method = TSG_METHOD_SLSQP;
        test_int(tsg_solve(p, &r, NULL, 0), TSG_OK, "comparison, %s: solved by slsqp",
                 cases[i].path);
        test_int(r && tsg_result_newton_comparison(r, &c), 1,
                 "comparison, %s: the result holds the comparison with Newton", cases[i].path);
        if (r && tsg_result_newton_comparison(r, &c)) {
            test_int(c.converged, 1, "comparison, %s: Newton's path converged", cases[i].path);
            if (cases[i].same) {
                test_le(c.max_difference / tsg_model_longest(tsg_problem_model_const(p)), 1e-9,
                        "comparison, %s: the same final nodes (over the longest strut)",
                        cases[i].path);
            } else {
                test_int(c.stab_class, TSG_STAB_SADDLE, "comparison, %s: Newton's is a saddle",
                         cases[i].path);
                test_int((long)c.stab_index, 2, "comparison, %s: of index 2", cases[i].path);
                test_le(1, c.max_difference / tsg_model_longest(tsg_problem_model_const(p)),
                        "comparison, %s: a node differs by more than a longest strut "
                        "(observed: the bound)",
                        cases[i].path);
            }
        }
        tsg_result_free(r);
        tsg_problem_free(p);
    }
}

/* solver.tension on a structure of nodes: the class-2 structure in 16
   steps, whose tie a (nodes 2-4, free length 10) would push from load
   factor 0.0625 to 0.75 (a spring, tests/nodes/class2.json), with SLSQP and
   Ipopt: every state verified with the constraint forces and a minimum
   (on the tangent space of the held tie), tie a held at its free length
   with a positive multiplier at those 12 states.  Reference: a tie held at
   its free length by a compressive force is a strut of that length; the
   structure with tie a a rigid strut of length 10, solved by Newton from
   the minimiser's state before at the same load (where that one held tie a
   too), reaches the same nodes (1e-9 of the longest strut) with that
   strut's axial force (compression positive) the multiplier (1e-9 of the
   largest tension); but at 0.125, where the minimisers go down to Pi
   129.66 and Newton reaches Pi 131.62 (the fold of test_second_solve). */
static void test_tension(tsg_method method)
{
    tsg_problem *p = load("tests/nodes/class2.json");
    tsg_result *r = NULL;
    char what[96];
    size_t s, held = 0, compared = 0, lower = 0;
    double xe = 0, fe = 0, tmax = 0;
    if (!p || !tsg_method_available(method)) {
        tsg_problem_free(p);
        return;
    }
    snprintf(what, sizeof what, "tension, class2.json in 16 steps with %s",
             tsg_method_name(method));
    tsg_problem_set_steps(p, 16);
    tsg_problem_options(p)->method = method;
    tsg_problem_options(p)->constraints = TSG_CON_TENSION;
    test_int(tsg_solve(p, &r, NULL, 0), TSG_OK, "%s: solved", what);
    if (r) {
        const tsg_model *m = tsg_problem_model_const(p);
        const double lmax = tsg_model_longest(m);
        check_minimiser_states(what, p, r);
        for (s = 1; s < tsg_result_nsteps(r); s++) {
            const tsg_step *prev = tsg_result_step(r, s - 1), *cur = tsg_result_step(r, s);
            size_t i;
            for (i = 0; i < tsg_model_nties(m); i++)
                tmax = fmax(tmax, fabs(cur->tie_tension[i]));
            if (!(cur->tie_multiplier[0] > 0))
                continue;
            held++;
            if (prev->converged && prev->tie_multiplier[0] > 0) {
                tsg_model *c = copy_as(m, prev->nodes, 1, 1, (double)s / 16, 0);
                tsg_problem *np = c ? tsg_problem_alloc(c) : NULL;
                tsg_result *nr = NULL;
                if (np && tsg_solve(np, &nr, NULL, 0) == TSG_OK) {
                    const tsg_step *b = tsg_result_step(nr, tsg_result_nsteps(nr) - 1);
                    const double d =
                        node_difference(cur->nodes, b->nodes, tsg_model_nnodes(m), lmax, 0);
                    if (d > OTHER_EQUILIBRIUM && cur->pi < b->pi) {
                        printf("  step %zu: the minimiser's minimum (Pi %.10g) lies %.3g longest "
                               "struts from Newton's (Pi %.10g), and lower\n",
                               s, cur->pi, d, b->pi);
                        lower++;
                    } else {
                        xe = fmax(xe, d);
                        fe = fmax(fe, fabs(b->strut_force[tsg_model_nstruts(m)] -
                                           cur->tie_multiplier[0]));
                        compared++;
                    }
                }
                tsg_result_free(nr);
                tsg_problem_free(np);
            }
        }
        test_int((long)held, 12, "%s: states with tie a held at its free length", what);
        test_int((long)compared, 10,
                 "%s: of them compared with tie a a strut (the first starts from the given "
                 "nodes, the second goes down to a lower minimum)",
                 what);
        test_int((long)lower, 1, "%s: steps to a lower minimum than Newton's from the same start",
                 what);
        test_le(xe, 1e-9, "%s: the same nodes as with tie a a strut (over the longest strut)",
                what);
        test_le(fe / tmax, 1e-9,
                "%s: tie a's multiplier is that strut's compression (over the largest tension)",
                what);
    }
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* The general model's inequality constraints (src/physics/energy_bodies.c)
   against central differences at the free prism's start moved by seeded
   random amounts (up to 2 mm, 0.2 rad) off its symmetry: tsg_constraints'
   values differenced against tsg_constraint_gradient, and that gradient
   differenced against tsg_constraints_hessian, for a random multiplier
   per constraint (seeded); relative to the largest entry, 1e-7 (the
   differences' truncation, h = 1e-5 in the scaled coordinates). */
static void test_constraint_derivatives(void)
{
    tsg_problem *p = load("tests/nodes/free_prism.json");
    tsg_model *m = p ? tsg_problem_model(p) : NULL;
    const unsigned flags = TSG_CON_TENSION | TSG_CON_GROUND;
    double *q, *g0, *g1, *H, *mult, *gr0, *gr1, ge = 0, gmax = 0, he = 0, hmax = 0;
    size_t nq, nc, i, k, e;
    if (!m || tsg_model_finalise(m, NULL, 0) != TSG_OK) {
        test_int(0, 1, "constraint derivatives: the free prism finalised");
        tsg_problem_free(p);
        return;
    }
    nq = tsg_model_nq(m), nc = tsg_constraints_count(m, flags);
    test_int((long)nc, 9 + 6, "constraint derivatives: 9 ties and 6 nodes off the floor support");
    q = calloc(nq, sizeof *q), g0 = calloc(nc, sizeof *g0), g1 = calloc(nc, sizeof *g1);
    H = calloc(nq * nq, sizeof *H), mult = calloc(nc, sizeof *mult);
    gr0 = calloc(nq, sizeof *gr0), gr1 = calloc(nq, sizeof *gr1);
    if (!q || !g0 || !g1 || !H || !mult || !gr0 || !gr1)
        goto out;
    tsg_model_start_state(m, q);
    test_seed(14);
    for (i = 0; i < nq; i++)
        q[i] += urange(-0.2, 0.2) * (i % 5 >= 3 ? 1 : 10); /* off the symmetric start */
    for (k = 0; k < nc; k++)
        mult[k] = urange(0.5, 2);
    tsg_constraints_hessian(m, flags, q, mult, H);
    for (i = 0; i < nq; i++) {
        const double h = 1e-5;
        double save = q[i];
        q[i] = save + h;
        tsg_constraints(m, flags, q, g1);
        memset(gr1, 0, nq * sizeof *gr1);
        for (k = 0; k < nc; k++) {
            size_t idx[TSG_CON_NNZ], nnz;
            double val[TSG_CON_NNZ];
            nnz = tsg_constraint_gradient(m, flags, q, k, idx, val);
            for (e = 0; e < nnz; e++)
                gr1[idx[e]] += mult[k] * val[e];
        }
        q[i] = save - h;
        tsg_constraints(m, flags, q, g0);
        memset(gr0, 0, nq * sizeof *gr0);
        for (k = 0; k < nc; k++) {
            size_t idx[TSG_CON_NNZ], nnz;
            double val[TSG_CON_NNZ];
            nnz = tsg_constraint_gradient(m, flags, q, k, idx, val);
            for (e = 0; e < nnz; e++)
                gr0[idx[e]] += mult[k] * val[e];
        }
        q[i] = save;
        for (k = 0; k < nc; k++) {
            size_t idx[TSG_CON_NNZ], nnz;
            double val[TSG_CON_NNZ], an = 0;
            nnz = tsg_constraint_gradient(m, flags, q, k, idx, val);
            for (e = 0; e < nnz; e++)
                if (idx[e] == i)
                    an += val[e];
            ge = fmax(ge, fabs((g1[k] - g0[k]) / (2 * h) - an));
            gmax = fmax(gmax, fabs(an));
        }
        for (k = 0; k < nq; k++) {
            he = fmax(he, fabs((gr1[k] - gr0[k]) / (2 * h) - H[k * nq + i]));
            hmax = fmax(hmax, fabs(H[k * nq + i]));
        }
    }
    test_le(ge / gmax, 1e-7,
            "constraint derivatives: the gradients against differences of the values (relative)");
    test_le(he / hmax, 1e-7,
            "constraint derivatives: the Hessian against differences of the gradients (relative)");
out:
    free(q), free(g0), free(g1), free(H), free(mult), free(gr0), free(gr1);
    tsg_problem_free(p);
}

/* solver.ground on a structure of nodes: Example 1 as nodes
   (tests/nodes/example1_nodes.json) and in the thesis format
   (problems/example1.json), both with SLSQP and the floor: at 10 N the
   tops come down onto the floor (docs/solver.md, "Minima and saddles");
   the thesis model's path (its own constraints, polished by Newton on the
   active set: an independent code path) against the node model's, every
   state: the nodes (the thesis' E_j, A_j are nodes 2j - 1, 2j), over the
   longest strut, and the floor's push at each top (the node model's
   reaction in z, the thesis model's ground multiplier; at 10 N each top
   rests on the floor under its own 10 N), over the largest;
   to kkt_tol, the tolerance of the node model's unpolished constrained
   states. */
static void test_ground(void)
{
    tsg_problem *pt = load("problems/example1.json"), *pn = load("tests/nodes/example1_nodes.json");
    tsg_result *rt = NULL, *rn = NULL;
    size_t i, k, j, nfloor = 0;
    double xe = 0, fe = 0, fmx = 0;
    if (!pt || !pn || !tsg_method_available(TSG_METHOD_SLSQP)) {
        tsg_problem_free(pt), tsg_problem_free(pn);
        return;
    }
    tsg_problem_options(pt)->method = tsg_problem_options(pn)->method = TSG_METHOD_SLSQP;
    tsg_problem_options(pt)->constraints = tsg_problem_options(pn)->constraints = TSG_CON_GROUND;
    test_int(tsg_solve(pt, &rt, NULL, 0), TSG_OK, "ground, Example 1 (thesis format): solved");
    test_int(tsg_solve(pn, &rn, NULL, 0), TSG_OK, "ground, Example 1 as nodes: solved");
    if (rt && rn && tsg_result_nsteps(rt) == tsg_result_nsteps(rn)) {
        check_minimiser_states("ground, Example 1 as nodes", pn, rn);
        for (i = 0; i < tsg_result_nsteps(rt); i++) {
            const tsg_step *a = tsg_result_step(rt, i), *b = tsg_result_step(rn, i);
            for (k = 0; k < 18; k++)
                xe = fmax(xe, fabs(a->nodes[k] - b->nodes[k]) / 100);
            for (j = 0; j < 3; j++) {
                fe =
                    fmax(fe, fabs(a->ground_multiplier[j] - b->node_reaction[3 * (2 * j + 1) + 2]));
                fmx = fmax(fmx, fabs(a->ground_multiplier[j]));
                nfloor += i + 1 == tsg_result_nsteps(rt) && a->ground_multiplier[j] > 0;
            }
        }
        test_int((long)nfloor, 3, "ground, Example 1: tops on the floor at 10 N (thesis format)");
        test_le(xe, tsg_problem_options_const(pn)->kkt_tol,
                "ground, Example 1: the nodes of the two formats (over the strut length)");
        test_le(fe / fmx, tsg_problem_options_const(pn)->kkt_tol,
                "ground, Example 1: the floor's push at each top of the two formats (over the "
                "largest)");
    } else {
        test_int(0, 1, "ground, Example 1: both results with as many states");
    }
    tsg_result_free(rt), tsg_result_free(rn);
    tsg_problem_free(pt), tsg_problem_free(pn);
}

int main(void)
{
    test_constraint_derivatives();
    test_second_solve();
    test_refused();
    test_comparison();
    test_tension(TSG_METHOD_SLSQP);
    test_tension(TSG_METHOD_IPOPT);
    test_ground();
    test_units("tests/nodes/class2.json", TSG_METHOD_SLSQP);
    test_units("tests/nodes/class2.json", TSG_METHOD_IPOPT);
    test_units("tests/nodes/cable_net.json", TSG_METHOD_MMA);
    return test_summary("test_minimise_nodes");
}
