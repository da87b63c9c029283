/* SPDX-License-Identifier: MIT */
/* The independent verification of every state a command reports, from the
   JSON document it wrote: `check_states PROBLEM.json RESULT.json` reads the
   problem and the result of `tensegrity solve --json`, `tensegrity path
   --json` or `tensegrity explore --json`, and for every state the document
   presents as an equilibrium (a converged step of solve, every point, every
   event state and every snap-through target of path, every verified
   equilibrium of explore) recomputes the virtual-work residuals of eqs.
   3.43-3.46 with tsg_residual (src/physics/verify.c, written from the tie forces,
   not from the energy's gradient the solvers use) on every free coordinate,
   those held to fix the rigid motions (the gauge) included, and checks them
   against the tolerance the solver promises: ftol times the residual's
   scale (kkt_tol for a minimiser's unpolished state, whose constraint forces
   from the document's multipliers are then added, as in tsg_solve).

   Loads: a solve's document gives each state's loads; a path's are lambda
   times the load at factor 1, with turning loads that follow in steps held
   at the directions of the state the path lists twice at a step's load
   factor s/N (docs/path.md) and follower loads at the state's own; explore's
   equilibria are at its load factor with the start's directions.

   Prints one PASS or FAIL line per document (the worst state, observed
   against the tolerance) and a FAIL line for each state beyond tolerance,
   then the summary line of tests/test.h; exits with the number of failures,
   2 if a file cannot be read. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/problem_impl.h"
#include "tsg.h"
#include "tsg_follower.h"
#include "test_util.h"

typedef struct {
    const tsg_model *m;
    const tsg_options *o;
    size_t n, nq, nt;
    double *lv, *f;
    const char *label;
    size_t checked, bad;
    double worst; /* the largest residual over its tolerance */
    char worst_at[160];
    int minimiser; /* a structure of nodes solved by a minimiser: its
                      states (unpolished) hold to kkt_tol, not ftol */
} checker;

/* Reads an array of k numbers (nested arrays flattened) into x; returns the
   count read. */
static size_t read_nums(const cJSON *a, double *x, size_t k)
{
    size_t c = 0;
    const cJSON *it;
    cJSON_ArrayForEach(it, a)
    {
        if (cJSON_IsArray(it)) {
            c += read_nums(it, x + c, k - c);
        } else if (c < k) {
            x[c++] = cJSON_IsNumber(it) ? it->valuedouble : NAN;
        }
    }
    return c;
}

/* The coordinates q of a state, point, event or equilibrium: n rows
   [a, b, eps, beta], the one shape of every document (docs/output.md,
   path.md, explore.md); another shape counts as a failure. */
static void read_q(checker *c, const cJSON *a, double *x, const char *where)
{
    const cJSON *row;
    int ok = cJSON_IsArray(a) && (size_t)cJSON_GetArraySize(a) == c->n;
    if (ok)
        cJSON_ArrayForEach(row, a) ok &= cJSON_IsArray(row) && cJSON_GetArraySize(row) == TSG_QPS;
    if (!ok) {
        printf("FAIL: %s: %s: q is not %zu rows [a, b, eps, beta]\n", c->label, where, c->n);
        c->bad++;
    }
    read_nums(a, x, c->nq);
}

static double num(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* Checks the state q under the loads c->lv (with the constraint forces of
   *contact, or NULL) to tol times the residual's scale; `what` names it. */
static void check(checker *c, const double *q, const tsg_constraint_forces *contact, double tol,
                  const char *what)
{
    double scale = 0, fmx = 0, ratio;
    size_t j, k;
    tsg_status st = tsg_residual_constrained(c->m, c->lv, q, contact, c->f, &scale);
    c->checked++;
    if (st == TSG_OK)
        for (j = 0; j < c->n; j++)
            for (k = 0; k < TSG_QPS; k++)
                if (!(tsg_model_fixed(c->m, j) & (1u << k)))
                    fmx = fmax(fmx, fabs(c->f[TSG_QPS * j + k]));
    ratio = st != TSG_OK || !isfinite(fmx) ? INFINITY : fmx == 0 ? 0 : fmx / (tol * scale);
    if (!(ratio <= 1)) {
        c->bad++;
        if (c->bad <= 5)
            printf("FAIL: %s: %s: residual %.3g on the free coordinates, tolerance %.3g "
                   "(relative %.3g)\n",
                   c->label, what, fmx, tol * scale, fmx / scale);
    }
    if (!(ratio <= c->worst)) {
        c->worst = ratio;
        snprintf(c->worst_at, sizeof c->worst_at, "%s", what);
    }
}

/* A solve's document: every converged step. */
static int check_solve(checker *c, const cJSON *doc, const double *q0)
{
    const cJSON *steps = cJSON_GetObjectItemCaseSensitive(doc, "steps"), *s;
    const cJSON *method = cJSON_GetObjectItemCaseSensitive(doc, "method");
    const int minimiser = !(cJSON_IsString(method) && !strcmp(method->valuestring, "newton"));
    double *q = calloc(c->nq, sizeof *q), *qprev = calloc(c->nq, sizeof *qprev);
    double *extra = calloc(c->nt + 1, sizeof *extra), *up = calloc(c->n, sizeof *up);
    double *slot = calloc(2 * c->n, sizeof *slot);
    size_t i = 0, j;
    if (!q || !qprev || !extra || !up || !slot)
        return 0;
    memcpy(qprev, q0, c->nq * sizeof *q0);
    cJSON_ArrayForEach(s, steps)
    {
        const cJSON *loads = cJSON_GetObjectItemCaseSensitive(s, "loads");
        const cJSON *ties = cJSON_GetObjectItemCaseSensitive(s, "ties");
        const cJSON *re = cJSON_GetObjectItemCaseSensitive(s, "reactions");
        const int constrained = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "constrained"));
        const int polished = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "polished"));
        const double lambda = num(s, "load_factor");
        tsg_constraint_forces contact = { extra, up, slot };
        char what[64];
        read_q(c, cJSON_GetObjectItemCaseSensitive(s, "q"), q, "a state");
        if (cJSON_IsArray(loads)) {
            const cJSON *l;
            j = 0;
            cJSON_ArrayForEach(l, loads)
            {
                double *v = c->lv + TSG_LV * j++;
                read_nums(cJSON_GetObjectItemCaseSensitive(l, "force"), v + TSG_LV_F, 3);
                read_nums(cJSON_GetObjectItemCaseSensitive(l, "moment_arm_force"), v + TSG_LV_G, 3);
                v[TSG_LV_MEPS] = num(l, "moment_eps");
                v[TSG_LV_MBETA] = num(l, "moment_beta");
            }
        } else {
            /* thin states: the loads of the step, turning ones from the
               previous equilibrium, as tsg_solve forms them */
            tsg_model_load_vector(c->m, lambda, qprev, c->lv);
        }
        if (constrained) {
            const cJSON *t, *r;
            j = 0;
            cJSON_ArrayForEach(t, ties) extra[j++] = -num(t, "multiplier");
            j = 0;
            cJSON_ArrayForEach(r, re)
            {
                up[j] = num(r, "ground_force");
                read_nums(cJSON_GetObjectItemCaseSensitive(r, "slot_force"), slot + 2 * j, 2);
                j++;
            }
        }
        snprintf(what, sizeof what, "step %zu (load factor %.10g)", i, lambda);
        if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "converged")))
            check(c, q, constrained ? &contact : NULL,
                  minimiser && !polished ? c->o->kkt_tol : c->o->ftol, what);
        memcpy(qprev, q, c->nq * sizeof *q);
        i++;
    }
    free(q), free(qprev), free(extra), free(up), free(slot);
    return 1;
}

/* The load at factor lambda for a path's state q with turning loads held
   at qref. */
static void path_load(checker *c, double lambda, const double *qref, const double *q)
{
    tsg_follower_load_vector(c->m, lambda, qref, q, c->lv);
}

/* The floor's push on each top (solver.ground) that a path's point or event
   gives as "ground_force" (n numbers), as constraint forces: contact->top_up
   points to up then; NULL without it. */
static const tsg_constraint_forces *path_floor(checker *c, const cJSON *o, double *up,
                                               tsg_constraint_forces *contact)
{
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(o, "ground_force");
    if (!cJSON_IsArray(g) || read_nums(g, up, c->n) != c->n)
        return NULL;
    memset(contact, 0, sizeof *contact);
    contact->top_up = up;
    return contact;
}

/* A held top (a push in "ground_force") is on the floor, and the floor only
   pushes: its height within 1e-9 of its strut's length of zero (eps held at
   pi/2 exactly gives round-off), its push >= 0 to the accuracy of the
   landing's location: event_tol (the load factor's, relative) times the
   residual's scale (a work) over the longest strut (a force): a top just
   landed or about to lift off has a push of zero to that. */
static void check_floor(checker *c, const double *q, const double *up, const char *what)
{
    double *E = malloc(6 * c->n * sizeof *E), scale = 0, tolf;
    size_t j;
    if (!E)
        return;
    tsg_model_points(c->m, q, E, E + 3 * c->n);
    tsg_residual(c->m, c->lv, q, NULL, &scale);
    tolf = fmax(c->o->ftol, c->o->event_tol) * scale / tsg_model_longest(c->m);
    for (j = 0; j < c->n; j++) {
        const double z = E[3 * c->n + 3 * j + 2], L = tsg_model_length(c->m, j);
        if (up[j] != 0 && (!(fabs(z) <= 1e-9 * L) || !(up[j] >= -tolf))) {
            c->bad++;
            printf("FAIL: %s: %s: strut %zu held by the floor with its top at z = %.3g and a "
                   "push of %.3g\n",
                   c->label, what, j + 1, z, up[j]);
        }
    }
    free(E);
}

/* A path's document: every point, event state and snap-through target. */
static int check_path(checker *c, const cJSON *doc, const double *q0, size_t steps)
{
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(doc, "points");
    const cJSON *evs = cJSON_GetObjectItemCaseSensitive(doc, "events"), *p, *e;
    const size_t np = (size_t)cJSON_GetArraySize(pts);
    double *q = calloc(c->nq, sizeof *q), *qref = calloc(c->nq, sizeof *q);
    double **refs = calloc(np + 1, sizeof *refs), *lam = calloc(np + 1, sizeof *lam);
    double *store = calloc((np + 1) * c->nq, sizeof *store);
    double *up = calloc(c->n + 1, sizeof *up);
    tsg_constraint_forces contact;
    size_t i = 0, k, stepwise = 0;
    if (!q || !qref || !refs || !lam || !store || !up)
        return 0;
    for (k = 0; k < tsg_model_nloads(c->m); k++)
        stepwise += tsg_model_load(c->m, k)->kind == TSG_LOAD_TURNING &&
                    tsg_model_load(c->m, k)->follow == TSG_FOLLOW_STEPS;
    memcpy(qref, q0, c->nq * sizeof *q0);
    cJSON_ArrayForEach(p, pts)
    {
        char what[64];
        double *qi = store + i * c->nq;
        lam[i] = num(p, "load_factor");
        read_q(c, cJSON_GetObjectItemCaseSensitive(p, "q"), qi, "a point");
        /* a step's load factor s/N listed twice: the second point has the
           turning loads at the directions of the first */
        if (stepwise && i > 1 && lam[i] == lam[i - 1] &&
            fabs(lam[i] * (double)steps - floor(lam[i] * (double)steps + 0.5)) < 1e-9)
            memcpy(qref, store + (i - 1) * c->nq, c->nq * sizeof *qref);
        refs[i] = malloc(c->nq * sizeof *qref);
        if (!refs[i])
            return 0;
        memcpy(refs[i], qref, c->nq * sizeof *qref);
        path_load(c, lam[i], qref, qi);
        snprintf(what, sizeof what, "point %zu (load factor %.10g)", i, lam[i]);
        if (path_floor(c, p, up, &contact)) {
            check(c, qi, &contact, c->o->ftol, what);
            check_floor(c, qi, up, what);
        } else {
            check(c, qi, NULL, c->o->ftol, what);
        }
        i++;
    }
    i = 0;
    cJSON_ArrayForEach(e, evs)
    {
        const cJSON *kind = cJSON_GetObjectItemCaseSensitive(e, "kind");
        const cJSON *snap = cJSON_GetObjectItemCaseSensitive(e, "snap");
        const double le = num(e, "load_factor");
        double after = num(e, "after_point");
        const double *ref = after >= 0 && after < (double)np ? refs[(size_t)after] : q0;
        char what[96];
        read_q(c, cJSON_GetObjectItemCaseSensitive(e, "q"), q, "an event or equilibrium");
        path_load(c, le, ref, q);
        snprintf(what, sizeof what, "event %zu (%s at load factor %.10g)", i,
                 cJSON_IsString(kind) ? kind->valuestring : "?", le);
        check(c, q, path_floor(c, e, up, &contact), c->o->ftol, what);
        if (cJSON_IsObject(snap)) {
            read_q(c, cJSON_GetObjectItemCaseSensitive(snap, "q"), q, "a snap-through target");
            path_load(c, le, ref, q);
            snprintf(what, sizeof what,
                     "the snap-through target of event %zu (load factor "
                     "%.10g)",
                     i, le);
            check(c, q, NULL, c->o->ftol, what);
        }
        i++;
    }
    for (i = 0; i < np; i++)
        free(refs[i]);
    free(refs), free(lam), free(store), free(q), free(qref), free(up);
    return 1;
}

/* A constrained equilibrium without its multipliers (explore's document
   gives none): the forces of the constraints that may be active at q -- a
   tie within kkt_tol longest struts of its free length (solver.tension),
   a top as near the floor (solver.ground), a base as near a slot's wall --
   by least squares on the residual of every free coordinate, each of the
   physical sign (a tie pushes, the floor pushes up, a wall pushes inwards;
   one of the wrong sign is dropped and the fit repeated).  Fills *contact
   (extra, up, slot: nties, n, 2n) and returns the number of forces. */
static size_t fit_contact(checker *c, const double *q, tsg_constraint_forces *contact,
                          double *extra, double *up, double *slot)
{
    const double near = c->o->kkt_tol * tsg_model_longest(c->m);
    const double *lo = tsg_model_lower(c->m), *hi = tsg_model_upper(c->m);
    size_t nc = 0, i, j, k, a, b, *what = malloc((c->nt + 3 * c->n + 1) * sizeof *what);
    double *len = calloc(c->nt + 1, sizeof *len), *A = calloc(6 * c->n, sizeof *A);
    double *f0 = calloc(c->nq, sizeof *f0), *cols = NULL, *N = NULL, *rhs = NULL, *mu = NULL;
    double scale;
    int again = 1;
    memset(extra, 0, c->nt * sizeof *extra);
    memset(up, 0, c->n * sizeof *up);
    memset(slot, 0, 2 * c->n * sizeof *slot);
    contact->tie_extra = extra, contact->top_up = up, contact->base_force = slot;
    if (!what || !len || !A || !f0)
        goto out;
    tsg_model_tie_lengths(c->m, q, len);
    tsg_model_points(c->m, q, A, A + 3 * c->n);
    /* candidates: 0..nt-1 ties, nt..nt+n-1 tops, then 2 per base (a, b) */
    if (c->o->constraints & TSG_CON_TENSION)
        for (i = 0; i < c->nt; i++)
            if (len[i] - tsg_model_tie(c->m, i)->free_length <= near)
                what[nc++] = i;
    if (c->o->constraints & TSG_CON_GROUND)
        for (j = 0; j < c->n; j++)
            if (A[3 * c->n + 3 * j + 2] <= near)
                what[nc++] = c->nt + j;
    for (j = 0; j < c->n; j++)
        for (k = 0; k < 2; k++) {
            size_t qi = TSG_QPS * j + k;
            if (q[qi] - lo[qi] <= near || hi[qi] - q[qi] <= near)
                what[nc++] = c->nt + c->n + 2 * j + k;
        }
    if (nc == 0)
        goto out;
    cols = calloc(nc * c->nq, sizeof *cols);
    N = calloc(nc * nc, sizeof *N), rhs = calloc(nc, sizeof *rhs), mu = calloc(nc, sizeof *mu);
    if (!cols || !N || !rhs || !mu)
        goto out;
    tsg_residual(c->m, c->lv, q, f0, &scale);
    /* each force's column: the residual it adds per unit */
    for (a = 0; a < nc; a++) {
        size_t w = what[a];
        if (w < c->nt)
            extra[w] = 1;
        else if (w < c->nt + c->n)
            up[w - c->nt] = 1;
        else
            slot[w - c->nt - c->n] = 1;
        tsg_residual_constrained(c->m, c->lv, q, contact, cols + a * c->nq, &scale);
        for (i = 0; i < c->nq; i++)
            cols[a * c->nq + i] -= f0[i];
        memset(extra, 0, c->nt * sizeof *extra);
        memset(up, 0, c->n * sizeof *up);
        memset(slot, 0, 2 * c->n * sizeof *slot);
    }
    while (again && nc > 0) {
        /* normal equations on the free coordinates, Gaussian elimination */
        again = 0;
        for (a = 0; a < nc; a++) {
            rhs[a] = 0;
            for (b = 0; b < nc; b++)
                N[a * nc + b] = 0;
            for (i = 0; i < c->nq; i++) {
                if (tsg_model_fixed(c->m, i / TSG_QPS) & (1u << (i % TSG_QPS)))
                    continue;
                rhs[a] -= cols[a * c->nq + i] * f0[i];
                for (b = 0; b < nc; b++)
                    N[a * nc + b] += cols[a * c->nq + i] * cols[b * c->nq + i];
            }
        }
        for (a = 0; a < nc; a++) {
            size_t piv = a;
            for (b = a + 1; b < nc; b++)
                if (fabs(N[b * nc + a]) > fabs(N[piv * nc + a]))
                    piv = b;
            for (b = 0; b < nc; b++) {
                double t = N[a * nc + b];
                N[a * nc + b] = N[piv * nc + b], N[piv * nc + b] = t;
            }
            {
                double t = rhs[a];
                rhs[a] = rhs[piv], rhs[piv] = t;
            }
            if (!(fabs(N[a * nc + a]) > 0))
                continue;
            for (b = a + 1; b < nc; b++) {
                double fct = N[b * nc + a] / N[a * nc + a];
                size_t cc;
                for (cc = a; cc < nc; cc++)
                    N[b * nc + cc] -= fct * N[a * nc + cc];
                rhs[b] -= fct * rhs[a];
            }
        }
        for (a = nc; a-- > 0;) {
            mu[a] = rhs[a];
            for (b = a + 1; b < nc; b++)
                mu[a] -= N[a * nc + b] * mu[b];
            mu[a] = fabs(N[a * nc + a]) > 0 ? mu[a] / N[a * nc + a] : 0;
        }
        /* the physical sign: a tie at its free length can only push (extra
           tension <= 0), the floor only push up, a wall only push inwards */
        for (a = 0; a < nc; a++) {
            size_t w = what[a], qi = 0;
            int bad;
            if (w < c->nt)
                bad = mu[a] > 0;
            else if (w < c->nt + c->n)
                bad = mu[a] < 0;
            else {
                qi = TSG_QPS * ((w - c->nt - c->n) / 2) + (w - c->nt - c->n) % 2;
                bad = q[qi] - lo[qi] <= near ? mu[a] < 0 : mu[a] > 0;
            }
            if (bad) {
                what[a] = what[nc - 1];
                memmove(cols + a * c->nq, cols + (nc - 1) * c->nq, c->nq * sizeof *cols);
                nc--;
                again = 1;
                break;
            }
        }
    }
    for (a = 0; a < nc; a++) {
        size_t w = what[a];
        if (w < c->nt)
            extra[w] = mu[a];
        else if (w < c->nt + c->n)
            up[w - c->nt] = mu[a];
        else
            slot[w - c->nt - c->n] = mu[a];
    }
out:
    free(what), free(len), free(A), free(f0), free(cols), free(N), free(rhs), free(mu);
    return nc;
}

/* explore's document: every verified equilibrium, at its load factor with
   the start's directions; a minimiser's to kkt_tol (its promise for a state
   it did not polish), with the constraint forces fitted (fit_contact). */
static int check_explore(checker *c, const cJSON *doc, const double *q0)
{
    const cJSON *eqs = cJSON_GetObjectItemCaseSensitive(doc, "equilibria"), *e;
    const cJSON *method = cJSON_GetObjectItemCaseSensitive(doc, "method");
    const int minimiser = !(cJSON_IsString(method) && !strcmp(method->valuestring, "newton"));
    const double lambda = num(doc, "load_factor");
    double *q = calloc(c->nq, sizeof *q), *extra = calloc(c->nt + 1, sizeof *extra);
    double *up = calloc(c->n, sizeof *up), *slot = calloc(2 * c->n, sizeof *slot);
    if (!q || !extra || !up || !slot)
        return 0;
    tsg_model_load_vector(c->m, lambda, q0, c->lv);
    cJSON_ArrayForEach(e, eqs)
    {
        char what[64];
        tsg_constraint_forces contact;
        size_t nforces;
        if (!cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(e, "verified")))
            continue;
        read_q(c, cJSON_GetObjectItemCaseSensitive(e, "q"), q, "an event or equilibrium");
        nforces = minimiser ? fit_contact(c, q, &contact, extra, up, slot) : 0;
        snprintf(what, sizeof what, "equilibrium %.0f%s", num(e, "index"),
                 nforces ? " (constraint forces fitted)" : "");
        check(c, q, nforces ? &contact : NULL, minimiser ? c->o->kkt_tol : c->o->ftol, what);
    }
    free(q), free(extra), free(up), free(slot);
    return 1;
}

/* The loads on the rigid struts (tsg_model_load) of a structure of nodes at
   its nodes, from the problem and the node positions x alone, into b: a
   force at `at` from the strut's first node split by the lever rule (at / L
   of it to the second node, the rest to the first); a turning force's
   direction the polar angle of its reference node (the second node for
   "top") at xref, the positions its directions are set at, plus the
   offset (Section 4.5, docs/model.md erratum 6); the joint moments M_eps,
   M_beta as the pair of forces P at the second node and -P at the first
   with L P . s_eps = M_eps, L P . s_beta = M_beta, P . s = 0 (docs/model.md
   "Loads on struts"), with eps and beta the state's own where the document
   gives its q (qs, tsg_model_nq numbers; a strut with a joint moment is a
   body [x, y, eps, beta] in the thesis' chart), else from the strut's
   direction by eqs. 2.37-2.39 (cos beta >= 0: the branch of a state whose
   |beta| stays below pi/2). */
static void strut_loads(const tsg_model *m, double lambda, const double *x, const double *xref,
                        const double *qs, double *b)
{
    size_t i, k, nd[2];
    for (i = 0; i < tsg_model_nloads(m); i++) {
        const tsg_load *l = tsg_model_load(m, i);
        const double L = tsg_model_length(m, l->strut);
        double F[3], d[3], w;
        tsg_model_strut_nodes(m, l->strut, nd);
        for (k = 0; k < 3; k++)
            F[k] = lambda * l->force[k];
        if (l->kind == TSG_LOAD_TURNING) {
            const double *r = xref + 3 * nd[l->reference == TSG_TOP ? 1 : 0];
            const double th = atan2(r[1], r[0]) + l->offset;
            F[0] = lambda * l->magnitude * cos(th), F[1] = lambda * l->magnitude * sin(th);
            F[2] = 0;
        }
        for (k = 0; k < 3; k++) {
            b[3 * nd[1] + k] += F[k] * l->at / L;
            b[3 * nd[0] + k] += F[k] * (1 - l->at / L);
            d[k] = x[3 * nd[1] + k] - x[3 * nd[0] + k];
        }
        w = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (l->moment_eps != 0 || l->moment_beta != 0) {
            size_t off = 0, nc = 0;
            double eps = atan2(-d[1], d[2]), beta = atan2(d[0], hypot(d[1], d[2]));
            tsg_model_body(m, l->strut, &off, &nc, NULL, NULL);
            if (qs && nc == 4)
                eps = qs[off + 2], beta = qs[off + 3];
            const double ce = cos(eps), se = sin(eps), cb = cos(beta), sb = sin(beta);
            const double s_e[3] = { 0, -ce * cb, -se * cb }, s_b[3] = { cb, se * sb, -ce * sb };
            for (k = 0; k < 3; k++) {
                const double P =
                    lambda * (l->moment_eps * s_e[k] / (cb * cb) + l->moment_beta * s_b[k]) / w;
                b[3 * nd[1] + k] += P;
                b[3 * nd[0] + k] -= P;
            }
        }
    }
}

/* The balance of every node of one state s of a structure of nodes from
   the document alone -- its ties' tensions along the ties (solve: "ties"
   [{"tension"}], path: "tie_tension" [...]), its struts' axial forces
   (compression positive) along the struts, the loads of the problem times
   the load factor (and half of each strut's weight at each end under
   gravity), and the reactions at the supported nodes (and the floor's
   push where a minimiser's solver.ground holds a node) -- checked
   against the solver's promise on the nodal balance, ftol times the
   residual's scale over the longest strut (a force; docs/solver.md), or
   kkt_tol for a minimiser's solve (a state Newton did not polish holds to
   that). */
static void check_node_state(checker *c, const cJSON *s, double lambda, const double *xref,
                             const char *what, double *x, double *b)
{
    const tsg_model *m = c->m;
    const size_t nn = tsg_model_nnodes(m), n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const double lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    const double tol =
        (c->minimiser ? c->o->kkt_tol : c->o->ftol) * num(s, "residual_scale") / lmax;
    const cJSON *e, *tt = cJSON_GetObjectItemCaseSensitive(s, "tie_tension");
    const cJSON *ties = tt ? tt : cJSON_GetObjectItemCaseSensitive(s, "ties");
    double worst = 0;
    size_t i, k, nd[2], comp;
    memset(b, 0, 3 * nn * sizeof *b);
    read_nums(cJSON_GetObjectItemCaseSensitive(s, "nodes"), x, 3 * nn);
    for (i = 0; i < tsg_model_nnode_loads(m); i++) {
        double F[3];
        tsg_model_node_load(m, i, &k, F);
        for (comp = 0; comp < 3; comp++)
            b[3 * k + comp] += lambda * F[comp];
    }
    if (tsg_model_nloads(m)) {
        /* the state's q, where the document gives it */
        const cJSON *qj = cJSON_GetObjectItemCaseSensitive(s, "q");
        const size_t nq = tsg_model_nq(m);
        double *qs = qj ? malloc((nq + 1) * sizeof *qs) : NULL;
        if (qs && read_nums(qj, qs, nq) != nq)
            free(qs), qs = NULL;
        strut_loads(m, lambda, x, xref ? xref : x, qs, b);
        free(qs);
    }
    i = 0;
    cJSON_ArrayForEach(e, ties)
    {
        /* a tie a minimiser holds at its free length (solver.tension)
           carries minus its multiplier */
        const cJSON *mu = tt ? NULL : cJSON_GetObjectItemCaseSensitive(e, "multiplier");
        const double t =
            (tt ? e->valuedouble : num(e, "tension")) - (cJSON_IsNumber(mu) ? mu->valuedouble : 0);
        double d[3], w;
        if (i >= nt)
            break;
        tsg_model_tie_nodes(m, i++, nd);
        for (comp = 0; comp < 3; comp++)
            d[comp] = x[3 * nd[1] + comp] - x[3 * nd[0] + comp];
        w = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (comp = 0; comp < 3; comp++) {
            b[3 * nd[0] + comp] += t * d[comp] / w;
            b[3 * nd[1] + comp] -= t * d[comp] / w;
        }
    }
    i = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(s, "struts"))
    {
        /* rigid and elastic struts alike, by the nodes the document gives
           (else the model's i-th rigid strut's); gravity: half of each
           strut's weight at each end */
        const double N = num(e, "force"), wg = lambda * tsg_model_gravity(m);
        const cJSON *en = cJSON_GetObjectItemCaseSensitive(e, "nodes");
        double d[3], L, ends[2] = { 0, 0 };
        if (i >= n + tsg_model_nbars(m))
            break;
        if (en) {
            read_nums(en, ends, 2);
            if (!(ends[0] >= 1 && ends[0] <= (double)nn && ends[1] >= 1 && ends[1] <= (double)nn))
                continue;
            nd[0] = (size_t)ends[0] - 1, nd[1] = (size_t)ends[1] - 1;
            i++;
        } else if (i < n) {
            tsg_model_strut_nodes(m, i++, nd);
        } else {
            break;
        }
        b[3 * nd[0] + 2] -= 0.5 * wg, b[3 * nd[1] + 2] -= 0.5 * wg;
        for (comp = 0; comp < 3; comp++)
            d[comp] = x[3 * nd[1] + comp] - x[3 * nd[0] + comp];
        L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (comp = 0; comp < 3; comp++) { /* compression pushes the ends apart */
            b[3 * nd[0] + comp] -= N * d[comp] / L;
            b[3 * nd[1] + comp] += N * d[comp] / L;
        }
    }
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(s, "reactions"))
    {
        double R[3] = { 0, 0, 0 };
        const double node = num(e, "node");
        if (!(node >= 1 && node <= (double)nn))
            continue;
        read_nums(cJSON_GetObjectItemCaseSensitive(e, "force"), R, 3);
        for (comp = 0; comp < 3; comp++)
            b[3 * ((size_t)node - 1) + comp] += R[comp];
    }
    for (i = 0; i < 3 * nn; i++)
        worst = fmax(worst, fabs(b[i]));
    c->checked++;
    if (!(worst <= tol)) {
        c->bad++;
        printf("FAIL: %s: %s: nodal imbalance %.3g beyond %.3g\n", c->label, what, worst, tol);
    }
    if (tol > 0 && worst / tol >= c->worst) {
        c->worst = worst / tol;
        snprintf(c->worst_at, sizeof c->worst_at, "%s", what);
    }
}

/* A structure of nodes: every converged state of a solve's document,
   every point and every located event state of a path's (each verified
   by the path), or every verified equilibrium of explore's catalogue (at
   load factor 1), by check_node_state. */
static int check_nodes(checker *c, const cJSON *doc)
{
    const size_t nn = tsg_model_nnodes(c->m);
    double *x = calloc(3 * nn + 1, sizeof *x), *b = calloc(3 * nn + 1, sizeof *b),
           *xprev = calloc(3 * nn + 1, sizeof *xprev);
    const cJSON *points = cJSON_GetObjectItemCaseSensitive(doc, "points"), *s;
    const cJSON *cat = cJSON_GetObjectItemCaseSensitive(doc, "equilibria");
    size_t idx = 0;
    char what[64];
    if (!x || !b || !xprev)
        return free(x), free(b), free(xprev), 0;
    /* the turning loads' directions: a solve's from the state before
       (tsg_solve's previous equilibrium), explore's from the start; a
       path's at the point itself (tsg_path follows no turning load of a
       structure of nodes) */
    memcpy(xprev, tsg_model_node(c->m, 0), 3 * nn * sizeof *xprev);
    if (points) {
        cJSON_ArrayForEach(s, points)
        {
            snprintf(what, sizeof what, "point %zu", idx++);
            check_node_state(c, s, num(s, "load_factor"), NULL, what, x, b);
        }
        idx = 0;
        cJSON_ArrayForEach(s, cJSON_GetObjectItemCaseSensitive(doc, "events"))
        {
            idx++;
            if (!cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "located")) ||
                !cJSON_GetObjectItemCaseSensitive(s, "nodes"))
                continue;
            snprintf(what, sizeof what, "event %zu", idx - 1);
            check_node_state(c, s, num(s, "load_factor"), NULL, what, x, b);
        }
    } else if (cat) {
        /* explore's verified equilibria, at load factor 1 */
        cJSON_ArrayForEach(s, cat)
        {
            idx++;
            if (!cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "verified")))
                continue;
            snprintf(what, sizeof what, "equilibrium %zu", idx);
            check_node_state(c, s, 1, xprev, what, x, b);
        }
    } else {
        const cJSON *method = cJSON_GetObjectItemCaseSensitive(doc, "method");
        c->minimiser = cJSON_IsString(method) && strcmp(method->valuestring, "newton") != 0;
        cJSON_ArrayForEach(s, cJSON_GetObjectItemCaseSensitive(doc, "steps"))
        {
            idx++;
            if (cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "converged"))) {
                snprintf(what, sizeof what, "state %zu", idx - 1);
                check_node_state(c, s, num(s, "load_factor"), xprev, what, x, b);
            } else {
                read_nums(cJSON_GetObjectItemCaseSensitive(s, "nodes"), x, 3 * nn);
            }
            memcpy(xprev, x, 3 * nn * sizeof *x);
        }
    }
    free(x), free(b), free(xprev);
    return 1;
}

int main(int argc, char **argv)
{
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    checker c;
    cJSON *doc;
    char *text, label[512];
    size_t len = 0;
    double *q0, yin[4];
    FILE *f;
    int ok;
    if (argc != 3) {
        fprintf(stderr, "usage: check_states PROBLEM.json RESULT.json\n");
        return 2;
    }
    f = fopen(argv[1], "r");
    if (!f || tsg_read_problem(f, argv[1], &p, err, sizeof err) != TSG_OK) {
        fprintf(stderr, "check_states: cannot read the problem %s\n", argv[1]);
        return 2;
    }
    fclose(f);
    text = slurp(argv[2], &len);
    doc = text ? cJSON_ParseWithLength(text, len) : NULL;
    free(text);
    if (!doc) {
        fprintf(stderr, "check_states: %s is not a JSON document\n", argv[2]);
        tsg_problem_free(p);
        return 2;
    }
    memset(&c, 0, sizeof c);
    c.m = tsg_problem_model_const(p);
    c.o = tsg_problem_options_const(p);
    snprintf(label, sizeof label, "%s (%s)", argv[2], argv[1]);
    c.label = label;
    if (tsg_model_is_general(c.m)) {
        /* a structure of nodes: the nodal balance of a solve's states, of
           a path's points and events and of explore's equilibria */
        if (!check_nodes(&c, doc)) {
            fprintf(stderr, "check_states: out of memory\n");
            return 2;
        }
        printf("%s: %s: %zu states, the nodal balance of each within tolerance (largest "
               "%.3g of it, at %s)\n",
               c.bad ? "FAIL" : "PASS", label, c.checked, c.worst, c.checked ? c.worst_at : "none");
        if (c.bad)
            test_failed++;
        else
            test_passed++;
        cJSON_Delete(doc);
        tsg_problem_free(p);
        return test_summary("check_states");
    }
    c.n = tsg_model_nstruts(c.m);
    c.nq = TSG_QPS * c.n;
    c.nt = tsg_model_nties(c.m);
    c.lv = calloc(TSG_LV * c.n, sizeof *c.lv);
    c.f = calloc(c.nq, sizeof *c.f);
    q0 = calloc(c.nq, sizeof *q0);
    snprintf(label, sizeof label, "%s (%s)", argv[2], argv[1]);
    c.label = label;
    if (!c.lv || !c.f || !q0)
        return 2;
    /* the start: where loads that turn in steps take their first directions */
    if (tsg_problem_start_kind(p) == TSG_START_UNLOADED) {
        if (tsg_yin(tsg_model_prism(c.m), c.o, q0, yin) != TSG_OK) {
            fprintf(stderr, "check_states: no unloaded start for %s\n", argv[1]);
            return 2;
        }
    } else {
        memcpy(q0, p->q0, c.nq * sizeof *q0);
    }
    if (cJSON_GetObjectItemCaseSensitive(doc, "points"))
        ok = check_path(&c, doc, q0, tsg_problem_steps(p));
    else if (cJSON_GetObjectItemCaseSensitive(doc, "equilibria"))
        ok = check_explore(&c, doc, q0);
    else
        ok = check_solve(&c, doc, q0);
    if (!ok) {
        fprintf(stderr, "check_states: out of memory\n");
        return 2;
    }
    if (c.bad == 0)
        printf("PASS: %s: %zu states, every residual on every free coordinate within "
               "tolerance (largest %.3g of it, at %s)\n",
               label, c.checked, c.worst, c.checked ? c.worst_at : "none");
    else
        printf("FAIL: %s: %zu of %zu states beyond tolerance (the worst %.3g times it, at "
               "%s)\n",
               label, c.bad, c.checked, c.worst, c.worst_at);
    if (c.bad)
        test_failed++;
    else
        test_passed++;
    cJSON_Delete(doc);
    free(c.lv), free(c.f), free(q0);
    tsg_problem_free(p);
    return test_summary("check_states");
}
