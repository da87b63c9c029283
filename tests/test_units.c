/* SPDX-License-Identifier: MIT */
/* Answers do not depend on the choice of units: every bundled problem
   (problems/ *.json) solved, and followed with tsg_path, in its own units
   and six others -- lengths times s and forces times f, so stiffnesses
   times f / s and moments times f s -- gives the same stability class and index at
   every state, the same slack ties and slack event, the same rigid gauge,
   the same shape scaled (tie lengths and heights times s, Pi and the
   eigenvalues of the scaled Hessian times f s), and the same path events.
   The reference is the problem in its own units (s = f = 1). */
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "test_util.h"
#include "tsg.h"

/* The unit systems besides the problem's own: (s, f).  For the mm-N
   problems: metres and newtons (stiffnesses x1e3), micrometres and newtons
   (stiffnesses x1e-3), micrometres and kilonewtons (stiffnesses x1e-6,
   moments x1), the Example 1 "scaled by 100" (lengths and forces
   x100, stiffnesses x1), and the scales where Newton failed at step 1
   (lengths x1e-6 and x1e5, forces x1). */
static const double units[][2] = { { 1e-3, 1.0 }, { 1e3, 1.0 },  { 1e3, 1e-3 },
                                   { 1e2, 1e2 },  { 1e-6, 1.0 }, { 1e5, 1.0 } };

static void scale_number(cJSON *v, double factor)
{
    if (cJSON_IsNumber(v))
        cJSON_SetNumberValue(v, v->valuedouble * factor);
}

static void scale_array(cJSON *a, double factor)
{
    cJSON *e;
    cJSON_ArrayForEach(e, a) scale_number(e, factor);
}

/* The problem of doc with lengths times s and forces times f, in place:
   every field with a unit (docs/problem-format.md, "Units and conventions"). */
static void scale_problem(cJSON *doc, double s, double f)
{
    static const char *const families[] = { "top", "bottom", "lateral" };
    cJSON *pr = cJSON_GetObjectItem(doc, "prism"), *e, *st;
    size_t i;
    if (pr) {
        scale_number(cJSON_GetObjectItem(pr, "strut_length"), s);
        for (i = 0; i < 3; i++) {
            cJSON *fam = cJSON_GetObjectItem(pr, families[i]);
            scale_number(cJSON_GetObjectItem(fam, "k"), f / s);
            scale_number(cJSON_GetObjectItem(fam, "free_length"), s);
        }
    }
    cJSON_ArrayForEach(e, cJSON_GetObjectItem(doc, "struts"))
        scale_number(cJSON_GetObjectItem(e, "length"), s);
    cJSON_ArrayForEach(e, cJSON_GetObjectItem(doc, "ties"))
    {
        scale_number(cJSON_GetObjectItem(e, "k"), f / s);
        scale_number(cJSON_GetObjectItem(e, "free_length"), s);
    }
    cJSON_ArrayForEach(e, cJSON_GetObjectItem(doc, "loads"))
    {
        scale_array(cJSON_GetObjectItem(e, "force"), f);
        scale_number(cJSON_GetObjectItem(e, "at"), s);
        scale_number(cJSON_GetObjectItem(e, "moment_eps"), f * s);
        scale_number(cJSON_GetObjectItem(e, "moment_beta"), f * s);
        scale_number(cJSON_GetObjectItem(cJSON_GetObjectItem(e, "turning_force"), "magnitude"), f);
    }
    cJSON_ArrayForEach(e, cJSON_GetObjectItem(doc, "slots"))
    {
        scale_array(cJSON_GetObjectItem(e, "a"), s);
        scale_array(cJSON_GetObjectItem(e, "b"), s);
    }
    st = cJSON_GetObjectItem(doc, "start");
    if (cJSON_IsObject(st)) {
        cJSON *row;
        cJSON_ArrayForEach(row, cJSON_GetObjectItem(st, "q"))
        {
            scale_number(cJSON_GetArrayItem(row, 0), s);
            scale_number(cJSON_GetArrayItem(row, 1), s);
        }
        cJSON_ArrayForEach(row, cJSON_GetObjectItem(st, "tops")) scale_array(row, s);
        cJSON_ArrayForEach(row, cJSON_GetObjectItem(st, "bases")) scale_array(row, s);
    }
}

/* The problem in file `path` with lengths times s and forces times f, every
   item computed at every state. */
static tsg_problem *scaled_problem(const char *path, double s, double f)
{
    size_t len;
    char *text = slurp(path, &len), *out = NULL;
    cJSON *doc = text ? cJSON_Parse(text) : NULL;
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    if (doc) {
        scale_problem(doc, s, f);
        out = cJSON_PrintUnformatted(doc);
    }
    if (!out || tsg_read_problem_string(out, strlen(out), path, &p, err, sizeof err) != TSG_OK)
        p = NULL;
    if (p)
        tsg_problem_options(p)->output = TSG_OUTPUT_ALL | TSG_OUTPUT_STEPS;
    test_int(p != NULL, 1, "%s in units (x%g, x%g): read", path, s, f);
    cJSON_Delete(doc);
    free(text);
    free(out);
    return p;
}

/* Tolerance of the shape comparison, relative to the longest strut (tie
   lengths, heights), to max |Pi| terms and to the largest eigenvalue: each
   state is converged to ftol = 1e-12 of its residual scale in either unit
   system, and the two differ by the round-off of that solve divided by the
   least stiffness (Example 1's last state: least |eigenvalue| 1e-3 of the
   largest; slots: a state with a rigid null mode, whose tie lengths and
   heights are unchanged along it).  Seen: up to 3e-10. */
#define SHAPE_TOL 1e-7
/* Event load factors: located to event_tol 1e-10 along each unit system's
   own path; Example 1's double eigenvalue crossing moves by up to 3e-8 with
   the corrector's round-off (tests/test_path.c). */
#define EVENT_TOL 1e-6

static void compare_solve(const char *file, double s, double f, const tsg_result *ref,
                          const tsg_result *r)
{
    const tsg_model *m = tsg_result_model(ref);
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const double lmax = tsg_model_longest(m);
    size_t i, k, bad_class = 0, bad_slack = 0, nstates;
    double shape = 0, eig = 0, pi = 0;
    tsg_slack_event ea, eb;
    int ha, hb;
    test_int(tsg_result_status(r), tsg_result_status(ref), "%s (x%g, x%g): overall status", file, s,
             f);
    test_int((long)tsg_result_nsteps(r), (long)tsg_result_nsteps(ref),
             "%s (x%g, x%g): number of states", file, s, f);
    test_int((long)tsg_result_rigid_mask(r), (long)tsg_result_rigid_mask(ref),
             "%s (x%g, x%g): rigid motions", file, s, f);
    for (i = 0; i < tsg_result_ngauge(ref) && i < tsg_result_ngauge(r); i++)
        test_int((long)tsg_result_gauge(r, i), (long)tsg_result_gauge(ref, i),
                 "%s (x%g, x%g): gauge coordinate %zu", file, s, f, i + 1);
    nstates = tsg_result_nsteps(r) < tsg_result_nsteps(ref) ? tsg_result_nsteps(r)
                                                            : tsg_result_nsteps(ref);
    for (i = 0; i < nstates; i++) {
        const tsg_step *a = tsg_result_step(ref, i), *b = tsg_result_step(r, i);
        double emax = 0, pscale = fabs(a->residual_scale);
        if (a->converged != b->converged || a->stab_class != b->stab_class ||
            a->stab_index != b->stab_index) {
            bad_class++;
            printf("# %s (x%g, x%g) state %zu: converged %d / %d, class %s / %s, index %zu / "
                   "%zu\n",
                   file, s, f, i, a->converged, b->converged, tsg_stab_class_name(a->stab_class),
                   tsg_stab_class_name(b->stab_class), a->stab_index, b->stab_index);
        }
        if (a->nslack != b->nslack)
            bad_slack++;
        for (k = 0; k < nt; k++) {
            bad_slack += a->slack[k] != b->slack[k];
            shape = fmax(shape, fabs(b->tie_length[k] / s - a->tie_length[k]) / lmax);
        }
        for (k = 0; k < n && a->A && b->A; k++)
            shape = fmax(shape, fabs(b->A[3 * k + 2] / s - a->A[3 * k + 2]) / lmax);
        for (k = 0; k < a->neig; k++)
            emax = fmax(emax, fabs(a->eig[k]));
        if (a->neig == b->neig)
            for (k = 0; k < a->neig && emax > 0; k++)
                eig = fmax(eig, fabs(b->eig[k] / (f * s) - a->eig[k]) / emax);
        else
            eig = HUGE_VAL;
        /* Pi against the residual scale, an energy of the same problem */
        if (pscale > 0)
            pi = fmax(pi, fabs(b->pi / (f * s) - a->pi) / pscale);
    }
    test_int((long)bad_class, 0,
             "%s (x%g, x%g): the same convergence, class and index at "
             "every state",
             file, s, f);
    test_int((long)bad_slack, 0, "%s (x%g, x%g): the same slack ties at every state", file, s, f);
    test_le(shape, SHAPE_TOL,
            "%s (x%g, x%g): the same shape scaled (tie lengths, heights / "
            "s, relative to the longest strut)",
            file, s, f);
    test_le(eig, SHAPE_TOL,
            "%s (x%g, x%g): the same eigenvalues scaled (/ f s, relative to "
            "the largest)",
            file, s, f);
    test_le(pi, SHAPE_TOL,
            "%s (x%g, x%g): the same Pi scaled (/ f s, relative to the "
            "residual scale)",
            file, s, f);
    ha = tsg_result_slack_event(ref, &ea);
    hb = tsg_result_slack_event(r, &eb);
    test_int(hb, ha, "%s (x%g, x%g): a slack event or none alike", file, s, f);
    if (ha && hb) {
        test_int((long)eb.tie, (long)ea.tie, "%s (x%g, x%g): the same tie goes slack", file, s, f);
        test_int(eb.located, ea.located, "%s (x%g, x%g): located alike", file, s, f);
        test_abs(eb.load_factor, ea.load_factor, EVENT_TOL,
                 "%s (x%g, x%g): at the same load "
                 "factor",
                 file, s, f);
    }
}

/* The load factor of the first point of path r where the Hessian is
   singular (det_sign 0: an eigenvalue zero by the class's test), +inf if
   none: from there on the equilibrium is not isolated (a mechanism, such as
   slack cables or bases free in their slots), and where the path goes is
   not decided by the problem alone. */
static double first_singular(const tsg_path_result *r)
{
    size_t i;
    for (i = 0; i < tsg_path_npoints(r); i++)
        if (tsg_path_point_at(r, i)->det_sign == 0)
            return tsg_path_point_at(r, i)->load_factor;
    return HUGE_VAL;
}

/* The index along the path before load factor lc: its changes, in order,
   into idx (at most cap), their number returned. */
static size_t index_changes(const tsg_path_result *r, double lc, size_t *idx, size_t cap)
{
    size_t i, k = 0;
    for (i = 0; i < tsg_path_npoints(r) && tsg_path_point_at(r, i)->load_factor < lc; i++) {
        size_t v = tsg_path_point_at(r, i)->index;
        if (k == 0 || idx[k - 1] != v) {
            if (k == cap)
                break;
            idx[k++] = v;
        }
    }
    return k;
}

/* Whether events a and b are the same: kind, struts or tie, located alike,
   and at the same load factor when located. */
static int same_event(const tsg_event *a, const tsg_event *b)
{
    return a->kind == b->kind && a->which == b->which && a->other == b->other &&
           a->located == b->located &&
           (!a->located || fabs(a->load_factor - b->load_factor) <= EVENT_TOL);
}

/* The events of r before load factor lc, each matched to one of ref's
   (events at one load factor may come in either order); returns the number
   without a match, either way. */
static size_t unmatched(const tsg_path_result *ref, const tsg_path_result *r, double lc,
                        const char *what)
{
    size_t i, j, bad = 0;
    unsigned char used[256] = { 0 };
    for (i = 0; i < tsg_path_nevents(r); i++) {
        const tsg_event *b = tsg_path_event(r, i);
        int found = 0;
        if (b->load_factor >= lc)
            continue;
        for (j = 0; j < tsg_path_nevents(ref) && j < sizeof used && !found; j++)
            if (!used[j] && same_event(tsg_path_event(ref, j), b))
                used[j] = 1, found = 1;
        if (!found) {
            bad++;
            printf("# %s: path event %s at load factor %.10g (located %d, which %zu) has no "
                   "match\n",
                   what, tsg_event_kind_name(b->kind), b->load_factor, b->located, b->which);
        }
    }
    return bad;
}

static void compare_path(const char *file, double s, double f, const tsg_path_result *ref,
                         const tsg_path_result *r)
{
    const double lc = fmin(first_singular(ref), first_singular(r));
    size_t i, ia[64], ib[64], na, nb;
    int same;
    char what[256];
    snprintf(what, sizeof what, "%s (x%g, x%g)", file, s, f);
    if (isfinite(lc))
        printf("# %s: the paths are compared before load factor %.6g, where the Hessian is "
               "first singular\n",
               what, lc);
    else
        test_int(tsg_path_status(r), tsg_path_status(ref), "%s: path status", what);
    test_int((long)(unmatched(ref, r, lc, what) + unmatched(r, ref, lc, what)), 0,
             "%s: the same path events (kind, tie or strut, located, load factor to %g)", what,
             EVENT_TOL);
    na = index_changes(ref, lc, ia, 64);
    nb = index_changes(r, lc, ib, 64);
    same = na == nb;
    for (i = 0; same && i < na; i++)
        same = ia[i] == ib[i];
    test_int(same, 1, "%s: the path's index changes alike (%zu values)", what, na);
}

static void check_file(const char *path)
{
    tsg_problem *p0 = scaled_problem(path, 1, 1);
    tsg_result *r0 = NULL;
    tsg_path_result *w0 = NULL;
    tsg_path_options po;
    size_t u;
    if (!p0)
        return;
    tsg_path_options_default(&po);
    tsg_solve(p0, &r0, NULL, 0);
    if (tsg_model_nfollower(tsg_problem_model_const(p0)) == 0)
        tsg_path(p0, &po, &w0, NULL, 0);
    test_int(r0 != NULL, 1, "%s: solved in its own units", path);
    for (u = 0; r0 && u < sizeof units / sizeof units[0]; u++) {
        const double s = units[u][0], f = units[u][1];
        tsg_problem *p = scaled_problem(path, s, f);
        tsg_result *r = NULL;
        tsg_path_result *w = NULL;
        char msg[512] = "";
        if (!p)
            continue;
        tsg_solve(p, &r, msg, sizeof msg);
        test_int(r != NULL, 1, "%s (x%g, x%g): solved (%s)", path, s, f, msg);
        if (r)
            compare_solve(path, s, f, r0, r);
        if (w0) {
            tsg_path(p, &po, &w, msg, sizeof msg);
            test_int(w != NULL, 1, "%s (x%g, x%g): path followed (%s)", path, s, f, msg);
            if (w)
                compare_path(path, s, f, w0, w);
        }
        tsg_path_result_free(w);
        tsg_result_free(r);
        tsg_problem_free(p);
    }
    tsg_path_result_free(w0);
    tsg_result_free(r0);
    tsg_problem_free(p0);
}

/* The number of negative eigenvalues of the Hessian of Pi (tsg_energy,
   GSL's symmetric eigensolver) on the free coordinates less the gauge of
   result r at state s (Sylvester: the index of the class), and the least
   |eigenvalue| over the largest into *rel. */
static size_t gsl_index(const tsg_result *r, const tsg_step *s, double *rel)
{
    const tsg_model *m = tsg_result_model(r);
    const size_t nq = 4 * tsg_model_nstruts(m);
    unsigned char *active = malloc(nq);
    size_t i, neg = 0;
    *rel = NAN;
    if (active) {
        for (i = 0; i < nq; i++)
            active[i] = !(tsg_model_fixed(m, i / 4) & (1u << (i % 4)));
        for (i = 0; i < tsg_result_ngauge(r); i++)
            if (tsg_result_gauge(r, i) < nq)
                active[tsg_result_gauge(r, i)] = 0;
        neg = hessian_negative(m, s->lv, s->q, active, rel);
    }
    free(active);
    return neg;
}

/* Example 1's prism unloaded (Yin's state, an exact equilibrium for any
   stiffness) with top ties two million and two billion times stiffer: the
   largest eigenvalue grows with them while the soft ones stay those of the
   other ties and the prestress, so that a zero test relative to the largest
   eigenvalue called the state singular; relative to the state's energy
   scale it is a minimum, as with the thesis' ties, and the index is GSL's
   count of negative eigenvalues of the gauged Hessian.  (Loaded, Newton
   does not converge from it with such ties in 10 steps: the stiff ties make
   the residual strongly nonlinear along its steps.) */
static void stiff_ties(void)
{
    static const double ks[] = { 1e6, 1e9 }; /* the thesis' 0.5 times 2e6, 2e9 */
    size_t i, k;
    for (i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        size_t len;
        char *text = slurp("problems/example1.json", &len), *out = NULL;
        cJSON *doc = text ? cJSON_Parse(text) : NULL;
        tsg_problem *p = NULL;
        tsg_result *r = NULL;
        char err[TSG_MESSAGE_MAX] = "";
        size_t singular = 0, wrong = 0, nstates = 0;
        double least = HUGE_VAL;
        if (doc) {
            cJSON *top = cJSON_GetObjectItem(cJSON_GetObjectItem(doc, "prism"), "top");
            cJSON_SetNumberValue(cJSON_GetObjectItem(top, "k"), ks[i]);
            cJSON_DeleteItemFromObject(doc, "loads");
            cJSON_SetNumberValue(cJSON_GetObjectItem(doc, "steps"), 1);
            out = cJSON_PrintUnformatted(doc);
        }
        if (out &&
            tsg_read_problem_string(out, strlen(out), "stiff", &p, err, sizeof err) == TSG_OK) {
            tsg_problem_options(p)->output = TSG_OUTPUT_ALL | TSG_OUTPUT_STEPS;
            tsg_solve(p, &r, NULL, 0);
        }
        test_int(r != NULL && tsg_result_status(r) == TSG_OK, 1,
                 "example1 unloaded with top ties k = %g: solved", ks[i]);
        for (k = 0; r && k < tsg_result_nsteps(r); k++) {
            const tsg_step *s = tsg_result_step(r, k);
            double rel;
            size_t neg = gsl_index(r, s, &rel);
            nstates++;
            singular += s->stab_class != TSG_STAB_MINIMUM;
            wrong += neg != s->stab_index;
            least = fmin(least, rel);
        }
        test_int((long)singular, 0,
                 "example1 unloaded with top ties k = %g: a minimum, not "
                 "singular (%zu states; GSL's least |eigenvalue| %.2g of the largest)",
                 ks[i], nstates, least);
        test_int((long)wrong, 0,
                 "example1 unloaded with top ties k = %g: the index is GSL's count of "
                 "negative eigenvalues at every state",
                 ks[i]);
        tsg_result_free(r);
        tsg_problem_free(p);
        cJSON_Delete(doc);
        free(text);
        free(out);
    }
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(void)
{
    DIR *d = opendir("problems");
    struct dirent *e;
    char *names[64];
    size_t n = 0, i;
    test_int(d != NULL, 1, "the bundled problems (problems/)");
    while (d && (e = readdir(d)) != NULL && n < 64) {
        size_t len = strlen(e->d_name);
        if (len > 5 && strcmp(e->d_name + len - 5, ".json") == 0) {
            names[n] = malloc(len + sizeof "problems/");
            if (names[n])
                sprintf(names[n++], "problems/%s", e->d_name);
        }
    }
    if (d)
        closedir(d);
    qsort(names, n, sizeof *names, by_name);
    test_le(8, (double)n, "bundled problems found (%zu)", n);
    for (i = 0; i < n; i++) {
        check_file(names[i]);
        free(names[i]);
    }
    stiff_ties();
    return test_summary("units");
}
