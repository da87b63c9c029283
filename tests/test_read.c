/* SPDX-License-Identifier: MIT */
/* Tests of the problem-file reader (src/io/read.c): every bad file of tests/bad
   against its expected message, the four bundled problems against the
   thesis' numbers, the options and start forms, and robustness against every
   truncation and a few thousand seeded byte mutations of the good files.
   Run from the top of the source tree (or give that directory as argument). */
#define _GNU_SOURCE /* fopencookie: a stream of zeros that counts its bytes */
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <gsl/gsl_errno.h>

#include "core/problem_impl.h" /* the start stored in a problem */
#include "fuzz_check.h"
#include "test_util.h"
#include "tsg_io.h"
#include "tsg_render.h"

/* Exit status of the CLI for a bad problem file (docs/problem-format.md). */
#define EXIT_BAD_PROBLEM 3
/* Mutated copies of each good problem, and the most edits in one copy. */
#define MUTANTS_PER_FILE 1000
#define MAX_EDITS 4
/* Coordinates and loads are stored as read: compare to round-off. */
#define TIGHT 1e-15

static const double PI = 3.14159265358979323846264338327950288;

static const char *const good_files[] = { "problems/section2_5.json", "problems/example1.json",
                                          "problems/example2.json", "problems/example3.json" };

/* What every failure must look like: one line "NAME...", nothing built. */
static int well_formed_failure(tsg_status st, const tsg_problem *p, const char *e, const char *name)
{
    size_t n = strlen(name);
    return st == TSG_EPARSE && p == NULL && strncmp(e, name, n) == 0 && e[n] == ':' &&
           strchr(e, '\n') == NULL && strlen(e) > n + 2;
}

/* e: TSG_MESSAGE_MAX bytes */
static tsg_status read_string(const char *text, tsg_problem **p, char *e)
{
    return tsg_read_problem_string(text, strlen(text), "inline.json", p, e, TSG_MESSAGE_MAX);
}

/* ------------------------------------------------------------------------ */
/* Bad files                                                                 */

static int listed(char **names, size_t n, const char *name)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (strcmp(names[i], name) == 0)
            return 1;
    return 0;
}

static void test_bad_files(void)
{
    char *table, *line, *save = NULL, *names[256];
    size_t len, nnames = 0;
    DIR *dir;
    struct dirent *d;
    table = slurp("tests/bad/expected.txt", &len);
    if (!test_int(table != NULL, 1, "tests/bad/expected.txt can be read"))
        return;
    for (line = strtok_r(table, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        char *file = line, *code, *msg, path[512];
        tsg_problem *p = (tsg_problem *)&path; /* must be set to NULL */
        char e[TSG_MESSAGE_MAX] = "";
        tsg_status st;
        FILE *f;
        if (line[0] == '#' || line[0] == '\0')
            continue;
        code = strchr(file, '\t');
        msg = code ? strchr(code + 1, '\t') : NULL;
        if (!test_int(msg != NULL, 1, "expected.txt line \"%.40s\" has FILE, EXIT, MESSAGE", line))
            continue;
        *code++ = '\0';
        *msg++ = '\0';
        if (nnames < sizeof names / sizeof names[0])
            names[nnames++] = file;
        test_int(atol(code), EXIT_BAD_PROBLEM, "%s: expected exit status", file);
        snprintf(path, sizeof path, "tests/bad/%s", file);
        f = fopen(path, "rb");
        if (!test_int(f != NULL, 1, "%s can be opened", path))
            continue;
        st = tsg_read_problem(f, path, &p, e, sizeof e);
        fclose(f);
        test_int(st, TSG_EPARSE, "%s: status TSG_EPARSE", file);
        test_int(p == NULL, 1, "%s: *out is NULL", file);
        test_str(st == TSG_OK ? "" : e, msg, "%s: message", file);
        if (st == TSG_OK)
            tsg_problem_free(p);
    }
    /* every bad file has its line */
    dir = opendir("tests/bad");
    if (test_int(dir != NULL, 1, "tests/bad can be listed")) {
        size_t nfiles = 0, missing = 0;
        while ((d = readdir(dir)) != NULL) {
            size_t n = strlen(d->d_name);
            if (n > 5 && strcmp(d->d_name + n - 5, ".json") == 0) {
                nfiles++;
                if (!listed(names, nnames, d->d_name)) {
                    missing++;
                    printf("# %s has no line in expected.txt\n", d->d_name);
                }
            }
        }
        closedir(dir);
        test_int((long)missing, 0, "every tests/bad/*.json is in expected.txt (%zu files)", nfiles);
        test_int((long)nfiles, (long)nnames, "every line of expected.txt has its file");
    }
    free(table);
}

/* ------------------------------------------------------------------------ */
/* The bundled problems                                                      */

static tsg_problem *read_good(const char *path)
{
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    FILE *f = fopen(path, "rb");
    tsg_status st = f ? tsg_read_problem(f, path, &p, e, sizeof e) : TSG_EIO;
    if (f)
        fclose(f);
    if (!test_int(st, TSG_OK, "%s reads", path))
        printf("# %s\n", st == TSG_EIO && !f ? "cannot open" : e);
    return st == TSG_OK ? p : NULL;
}

/* Ties of a prism: family f (0 top, 1 bottom, 2 lateral) of strut j, with
   the ends of eqs. 3.8-3.10. */
static void check_prism_ties(const char *file, const tsg_model *m, size_t n, const double k[3],
                             const double w[3])
{
    static const char family[3] = { 'T', 'B', 'L' };
    static const tsg_end end1[3] = { TSG_TOP, TSG_BASE, TSG_TOP };
    static const tsg_end end2[3] = { TSG_TOP, TSG_BASE, TSG_BASE };
    size_t f, j, bad = 0;
    test_int((long)tsg_model_nties(m), (long)(3 * n), "%s: 3n ties", file);
    for (f = 0; f < 3; f++)
        for (j = 0; j < n && f * n + j < tsg_model_nties(m); j++) {
            const tsg_tie *t = tsg_model_tie(m, f * n + j);
            char name[32];
            snprintf(name, sizeof name, "%c%zu", family[f], j + 1);
            if (strcmp(t->name, name) != 0 || t->strut1 != j || t->end1 != end1[f] ||
                t->strut2 != (j + 1) % n || t->end2 != end2[f] || t->k != k[f] ||
                t->free_length != w[f]) {
                printf("# %s: tie %s is %s %zu-%zu k %g w %g\n", file, name, t->name, t->strut1,
                       t->strut2, t->k, t->free_length);
                bad++;
            }
        }
    test_int((long)bad, 0, "%s: ties T, B, L with k (%g, %g, %g) and free lengths (%g, %g, %g)",
             file, k[0], k[1], k[2], w[0], w[1], w[2]);
}

static void check_fixed(const char *file, const tsg_model *m, unsigned mask)
{
    size_t j;
    for (j = 0; j < tsg_model_nstruts(m); j++)
        test_int((long)tsg_model_fixed(m, j), (long)mask, "%s: fixed mask of strut %zu", file,
                 j + 1);
}

static void test_section2_5(void)
{
    const char *file = good_files[0];
    tsg_problem *p = read_good(file);
    const tsg_model *m;
    const tsg_load *l;
    double eps, beta;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_str(tsg_problem_source(p), "Correa (2001), Section 2.5, eq. 2.57 and Table 2.1",
             "%s: source", file);
    test_int((long)tsg_model_nstruts(m), 1, "%s: one strut", file);
    test_rel(tsg_model_length(m, 0), 0.25, TIGHT, "%s: strut length 0.25 m", file);
    test_int((long)tsg_model_nties(m), 0, "%s: no ties", file);
    test_int(tsg_model_prism(m) == NULL, 1, "%s: not a prism", file);
    check_fixed(file, m, TSG_FIX_A | TSG_FIX_B);
    test_int((long)tsg_model_nloads(m), 1, "%s: one load", file);
    if (tsg_model_nloads(m) == 1) {
        l = tsg_model_load(m, 0);
        test_int((long)l->strut, 0, "%s: load on strut 1", file);
        test_int(l->kind, TSG_LOAD_DEAD, "%s: dead load", file);
        test_rel(l->force[0], -2, TIGHT, "%s: Fx = -2 N", file);
        test_abs(l->force[1], 0, 0, "%s: Fy = 0", file);
        test_rel(l->force[2], -2, TIGHT, "%s: Fz = -2 N", file);
        test_rel(l->at, 0.25, TIGHT, "%s: force at the top, 0.25 m", file);
        test_rel(l->moment_eps, -0.15, TIGHT, "%s: M_eps = -0.15 N m (erratum 5)", file);
        test_rel(l->moment_beta, 0.30, TIGHT, "%s: M_beta = 0.30 N m", file);
    }
    test_int((long)tsg_problem_steps(p), 1, "%s: 1 step", file);
    test_int(tsg_problem_start_kind(p), TSG_START_TOPS, "%s: start from the top point", file);
    if (p->tops && p->bases && p->q0) {
        test_rel(p->tops[0], -0.148, TIGHT, "%s: start top x", file);
        test_rel(p->tops[1], -0.150, TIGHT, "%s: start top y", file);
        test_rel(p->tops[2], 0.134, TIGHT, "%s: start top z", file);
        test_abs(p->bases[0], 0, 0, "%s: start base a", file);
        test_abs(p->bases[1], 0, 0, "%s: start base b", file);
        /* inverse kinematics, eqs. 2.37-2.39 */
        eps = atan2(0 - -0.150, 0.134);
        beta = atan2(-0.148 - 0, 0.134 / cos(eps));
        test_rel(p->q0[TSG_Q_EPS], eps, 1e-12, "%s: start eps by eq. 2.38", file);
        test_rel(p->q0[TSG_Q_BETA], beta, 1e-12, "%s: start beta by eq. 2.39", file);
    } else {
        test_int(0, 1, "%s: the start tops, bases and q are stored", file);
    }
    tsg_problem_free(p);
}

static void test_example1(void)
{
    static const double k[3] = { 0.5, 0.3, 1 }, w[3] = { 35, 52, 80 };
    const char *file = good_files[1];
    tsg_problem *p = read_good(file);
    const tsg_model *m;
    const tsg_prism *pr;
    size_t j;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_str(tsg_problem_source(p), "Correa (2001), Section 4.3, Tables 4.1-4.6", "%s: source",
             file);
    pr = tsg_model_prism(m);
    test_int(pr != NULL, 1, "%s: a prism", file);
    test_int((long)tsg_model_nstruts(m), 3, "%s: 3 struts", file);
    if (pr) {
        test_rel(pr->strut_length, 100, TIGHT, "%s: strut length 100 mm", file);
        test_rel(pr->k_top, 0.5, TIGHT, "%s: kT", file);
        test_rel(pr->free_bottom, 52, TIGHT, "%s: B0", file);
    }
    check_prism_ties(file, m, 3, k, w);
    check_fixed(file, m, 0);
    test_int((long)tsg_model_nfree(m), 12, "%s: all 12 coordinates free", file);
    test_int((long)tsg_model_nloads(m), 3, "%s: \"all\" gives one load per strut", file);
    for (j = 0; j < tsg_model_nloads(m) && j < 3; j++) {
        const tsg_load *l = tsg_model_load(m, j);
        test_int((long)l->strut, (long)j, "%s: load %zu on strut %zu", file, j + 1, j + 1);
        test_int(l->kind, TSG_LOAD_DEAD, "%s: load %zu is dead", file, j + 1);
        test_int(l->force[0] == 0 && l->force[1] == 0, 1, "%s: load %zu vertical", file, j + 1);
        test_rel(l->force[2], -10, TIGHT, "%s: load %zu Fz = -10 N", file, j + 1);
        test_rel(l->at, 100, TIGHT, "%s: load %zu at the top", file, j + 1);
        test_int(l->moment_eps == 0 && l->moment_beta == 0, 1, "%s: load %zu no moments", file,
                 j + 1);
    }
    test_int((long)tsg_problem_steps(p), 10, "%s: 10 steps of 1 N", file);
    test_int(tsg_problem_start_kind(p), TSG_START_UNLOADED, "%s: start unloaded", file);
    tsg_problem_free(p);
}

static void test_example2(void)
{
    static const double k[3] = { 0.5, 0.5, 0.5 }, w[3] = { 40, 40, 40 };
    /* Table 4.9: signed generalized moments, N mm */
    static const double m_eps[4] = { 450, -900, 450, -900 }, m_beta[4] = { 450, 450, 450, 450 };
    const char *file = good_files[2];
    tsg_problem *p = read_good(file);
    const tsg_model *m;
    size_t j;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_str(tsg_problem_source(p), "Correa (2001), Section 4.4, Tables 4.7-4.16", "%s: source",
             file);
    test_int(tsg_model_prism(m) != NULL, 1, "%s: a prism", file);
    test_int((long)tsg_model_nstruts(m), 4, "%s: 4 struts", file);
    test_rel(tsg_model_length(m, 3), 100, TIGHT, "%s: strut length 100 mm", file);
    check_prism_ties(file, m, 4, k, w);
    check_fixed(file, m, TSG_FIX_A | TSG_FIX_B);
    test_int((long)tsg_model_nloads(m), 4, "%s: 4 loads", file);
    for (j = 0; j < tsg_model_nloads(m) && j < 4; j++) {
        const tsg_load *l = tsg_model_load(m, j);
        test_int((long)l->strut, (long)j, "%s: load %zu on strut %zu", file, j + 1, j + 1);
        test_int(l->force[0] == 0 && l->force[1] == 0 && l->force[2] == 0, 1,
                 "%s: load %zu has no force", file, j + 1);
        test_rel(l->moment_eps, m_eps[j], TIGHT, "%s: M_eps of strut %zu", file, j + 1);
        test_rel(l->moment_beta, m_beta[j], TIGHT, "%s: M_beta of strut %zu", file, j + 1);
    }
    test_int((long)tsg_problem_steps(p), 10, "%s: 10 steps (Table 4.11)", file);
    test_int(tsg_problem_start_kind(p), TSG_START_UNLOADED, "%s: start unloaded", file);
    tsg_problem_free(p);
}

static void test_example3(void)
{
    static const double k[3] = { 0.5, 0.3, 0.3 }, w[3] = { 15, 25, 30 };
    const char *file = good_files[3];
    tsg_problem *p = read_good(file);
    const tsg_model *m;
    size_t j;
    if (!p)
        return;
    m = tsg_problem_model_const(p);
    test_str(tsg_problem_source(p), "Correa (2001), Section 4.5, Tables 4.17-4.22", "%s: source",
             file);
    test_int(tsg_model_prism(m) != NULL, 1, "%s: a prism", file);
    test_int((long)tsg_model_nstruts(m), 6, "%s: 6 struts", file);
    test_rel(tsg_model_length(m, 5), 80, TIGHT, "%s: strut length 80 mm", file);
    check_prism_ties(file, m, 6, k, w);
    check_fixed(file, m, TSG_FIX_A | TSG_FIX_B);
    test_int((long)tsg_model_nloads(m), 6, "%s: 6 loads", file);
    for (j = 0; j < tsg_model_nloads(m) && j < 6; j++) {
        const tsg_load *l = tsg_model_load(m, j);
        test_int((long)l->strut, (long)j, "%s: load %zu on strut %zu", file, j + 1, j + 1);
        test_int(l->kind, TSG_LOAD_TURNING, "%s: load %zu turns with the top", file, j + 1);
        test_int(l->reference, TSG_TOP, "%s: load %zu reference top", file, j + 1);
        test_rel(l->magnitude, 16, TIGHT, "%s: load %zu magnitude 16 N", file, j + 1);
        test_rel(l->offset, 3 * PI / 2, TIGHT, "%s: load %zu offset 270 deg = 3 pi / 2", file,
                 j + 1);
        test_rel(l->at, 80, TIGHT, "%s: load %zu at the top", file, j + 1);
    }
    test_int((long)tsg_problem_steps(p), 4, "%s: 4 steps of 4 N", file);
    test_int(tsg_problem_start_kind(p), TSG_START_UNLOADED, "%s: start unloaded", file);
    tsg_problem_free(p);
}

/* ------------------------------------------------------------------------ */
/* Inline problems: the forms the bundled files do not use                   */

static void test_struts_ties_q_solver(void)
{
    static const char text[] =
        "{\"struts\": [{\"length\": 2}, {\"length\": 3}],"
        " \"ties\": [{\"ends\": [\"A1\", \"E2\"], \"k\": 2, \"free_length\": 1},"
        "            {\"name\": \"diag\", \"ends\": [\"E1\", \"A2\"], \"k\": 3, \"free_length\": "
        "0}],"
        " \"fixed\": [{\"strut\": 2, \"coords\": [\"eps\"]}, {\"strut\": 2, \"coords\": [\"beta\", "
        "\"a\"]}],"
        " \"loads\": [{\"strut\": \"all\", \"moment_beta\": 1.5},"
        "             {\"strut\": 2, \"turning_force\": {\"magnitude\": -4, \"offset_deg\": -90,"
        "              \"reference\": \"base\"}, \"at\": 1}],"
        " \"start\": {\"q\": [[0, 0, 0.1, 0.2], [1, 0.5, 0.3, 0.4]]},"
        " \"solver\": {\"ftol\": 1e-9, \"max_iter\": 7, \"polish\": false, \"method\": \"newton\","
        "            \"max_length_step\": 2, \"yin_max_iter\": 12, \"ls_shrink\": 0.25}}";
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    const tsg_model *m;
    const tsg_options *o;
    tsg_status st = read_string(text, &p, e);
    if (!test_int(st, TSG_OK, "struts, ties, q start and solver options read")) {
        printf("# %s\n", e);
        return;
    }
    m = tsg_problem_model_const(p);
    o = tsg_problem_options_const(p);
    test_int((long)tsg_model_nstruts(m), 2, "inline: 2 struts");
    test_rel(tsg_model_length(m, 1), 3, TIGHT, "inline: length of strut 2");
    test_int((long)tsg_model_nties(m), 2, "inline: 2 ties");
    test_str(tsg_model_tie(m, 0)->name, "tie1", "inline: default tie name");
    test_str(tsg_model_tie(m, 1)->name, "diag", "inline: given tie name");
    test_int(tsg_model_tie(m, 0)->end1 == TSG_TOP && tsg_model_tie(m, 0)->strut1 == 0 &&
                 tsg_model_tie(m, 0)->end2 == TSG_BASE && tsg_model_tie(m, 0)->strut2 == 1,
             1, "inline: A1-E2 is the top of strut 1 and the base of strut 2");
    test_rel(tsg_model_tie(m, 1)->k, 3, TIGHT, "inline: tie k");
    test_abs(tsg_model_tie(m, 1)->free_length, 0, 0, "inline: free length 0 allowed");
    test_int((long)tsg_model_fixed(m, 0), 0, "inline: strut 1 free");
    test_int((long)tsg_model_fixed(m, 1), TSG_FIX_EPS | TSG_FIX_BETA | TSG_FIX_A,
             "inline: fixed masks accumulate");
    test_int((long)tsg_model_nloads(m), 3, "inline: 2 + 1 loads");
    if (tsg_model_nloads(m) == 3) {
        test_rel(tsg_model_load(m, 0)->at, 2, TIGHT, "inline: at defaults to strut 1's length");
        test_rel(tsg_model_load(m, 1)->at, 3, TIGHT, "inline: at defaults to strut 2's length");
        test_rel(tsg_model_load(m, 1)->moment_beta, 1.5, TIGHT, "inline: moment only");
        test_int(tsg_model_load(m, 2)->reference, TSG_BASE, "inline: turning reference base");
        test_rel(tsg_model_load(m, 2)->offset, -PI / 2, TIGHT, "inline: -90 deg in radians");
        test_rel(tsg_model_load(m, 2)->magnitude, -4, TIGHT, "inline: signed magnitude");
        test_rel(tsg_model_load(m, 2)->at, 1, TIGHT, "inline: turning force at 1");
    }
    test_int(tsg_problem_start_kind(p), TSG_START_Q, "inline: start q");
    test_rel(p->q0[TSG_QPS + TSG_Q_B], 0.5, TIGHT, "inline: q b of strut 2");
    test_rel(p->q0[TSG_QPS + TSG_Q_BETA], 0.4, TIGHT, "inline: q beta of strut 2");
    test_int((long)tsg_problem_steps(p), 1, "inline: steps default to 1");
    test_int(tsg_problem_source(p) == NULL, 1, "inline: no source");
    test_rel(o->ftol, 1e-9, TIGHT, "inline: solver.ftol");
    test_int(o->max_iter, 7, "inline: solver.max_iter");
    test_int(o->polish, 0, "inline: solver.polish false");
    test_int(o->method, TSG_METHOD_NEWTON, "inline: solver.method");
    test_rel(o->max_length_step, 2, TIGHT, "inline: solver.max_length_step");
    test_int(o->yin_max_iter, 12, "inline: solver.yin_max_iter");
    test_rel(o->ls_shrink, 0.25, TIGHT, "inline: solver.ls_shrink");
    {
        tsg_options d;
        tsg_options_default(&d);
        test_rel(o->yin_tol, d.yin_tol, 0, "inline: options not given keep their defaults");
    }
    tsg_problem_free(p);
}

static void test_prism_extra_tie(void)
{
    static const char text[] =
        "{\"prism\": {\"n\": 3, \"strut_length\": 100, \"top\": {\"k\": 0.5, \"free_length\": 35},"
        " \"bottom\": {\"k\": 0.3, \"free_length\": 52}, \"lateral\": {\"k\": 1, \"free_length\": "
        "80}},"
        " \"ties\": [{\"ends\": [\"A1\", \"E1\"], \"k\": 4, \"free_length\": 90}]}";
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    const tsg_model *m;
    if (!test_int(read_string(text, &p, e), TSG_OK, "prism with an extra tie reads")) {
        printf("# %s\n", e);
        return;
    }
    m = tsg_problem_model_const(p);
    test_int((long)tsg_model_nties(m), 10, "prism + ties: 9 + 1 ties");
    test_str(tsg_model_tie(m, 9)->name, "tie1", "prism + ties: the extra tie comes last");
    test_rel(tsg_model_tie(m, 9)->k, 4, TIGHT, "prism + ties: its k");
    test_str(tsg_model_tie(m, 8)->name, "L3", "prism + ties: prism ties first");
    tsg_problem_free(p);
}

/* solver.start_length_tol applies before the tops are checked. */
static void test_tops_tolerance(void)
{
    static const char strict[] =
        "{\"struts\": [{\"length\": 0.25}], \"start\": {\"tops\": [[0, 0, 0.26]]}}";
    static const char loose[] =
        "{\"struts\": [{\"length\": 0.25}], \"start\": {\"tops\": [[0, 0, 0.26]]},"
        " \"solver\": {\"start_length_tol\": 0.05}}";
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    tsg_status st = read_string(strict, &p, e);
    test_int(well_formed_failure(st, p, e, "inline.json"), 1,
             "a top 4%% off the strut length is rejected by default");
    test_str(e,
             "inline.json: start.tops[0]: the top is 0.26 from its base, but strut 1 has "
             "length 0.25 (allowed difference 0.00125: solver.start_length_tol 0.005 times the "
             "length)",
             "its message names the strut");
    st = read_string(loose, &p, e);
    test_int(st, TSG_OK, "and accepted with solver.start_length_tol 0.05");
    if (st == TSG_OK) {
        test_int(tsg_problem_start_kind(p), TSG_START_TOPS, "tops start without bases");
        test_abs(p->bases[0] + p->bases[1], 0, 0, "bases default to the origin");
        tsg_problem_free(p);
    } else {
        printf("# %s\n", e);
    }
}

/* Messages for faults that the bad files do not show. */
static void test_inline_errors(void)
{
    static const struct {
        const char *text, *message;
    } cases[] = {
        { "{\"lo\\nads\": 1}",
          "inline.json: (top level): unknown key \"lo\\u000aads\" (known keys: source, "
          "description, prism, struts, tie_model, ties, loads, fixed, slots, steps, start, solver, "
          "output, units, inverse)" },
        { "{\"struts\": [{\"length\": 1}, {\"length\": 1}], \"start\": {\"q\": "
          "[[0,0,0,0],[1,0,0,0]]},"
          " \"ties\": [{\"name\": \"tie2\", \"ends\": [\"A1\", \"A2\"], \"k\": 1, \"free_length\": "
          "0},"
          " {\"ends\": [\"E1\", \"E2\"], \"k\": 1, \"free_length\": 0}]}",
          "inline.json: ties[1]: the default name \"tie2\" is already used by ties[0]; give this "
          "tie a \"name\"" },
        { "{\"struts\": [{\"length\": 1}], \"ties\": [{\"ends\": [\"A0\", \"E1\"], \"k\": 1,"
          " \"free_length\": 0}]}",
          "inline.json: ties[0].ends[0]: strut 0 does not exist (struts are numbered from 1)" },
        { "{\"struts\": [{\"length\": 1}], \"loads\": [{\"strut\": 2, \"force\": [0, 0, 1]}]}",
          "inline.json: loads[0].strut: strut 2 does not exist (the structure has 1 strut)" },
        { "{\"struts\": [{\"length\": 1}], \"start\": {\"tops\": [[0, 0, 1]], \"bases\": [[0]]}}",
          "inline.json: start.bases[0]: expected 2 numbers [a, b], got an array of 1" },
        { "{\"struts\": [{\"length\": 1}], \"steps\": 1e7}",
          "inline.json: steps: expected an integer <= 1000000 (the reader's limit on counts: "
          "tsg_read_limits.max_count; tensegrity --max-count N raises it), got 10000000" },
        { "{\"Source\": \"x\"}",
          "inline.json: (top level): unknown key \"Source\" (known keys: source, description, "
          "prism, struts, tie_model, ties, loads, fixed, slots, steps, start, solver, output, "
          "units, inverse)" },
        { "{\"struts\": [{\"length\": 1}], \"solver\": {\"method\": 1}}",
          "inline.json: solver.method: expected a method name (known methods: newton, slsqp, mma, "
          "ccsaq, lbfgs, ipopt), got 1" },
        { "{\"struts\": [{\"length\": 1}], \"start\": {}}",
          "inline.json: start: missing \"q\" or \"tops\"" },
        { "{\n  \"a\": [1, 2,\n", "inline.json:3:1: invalid JSON: unexpected end of input" },
        { "{\"struts\": [{\"length\": 1}], \"ties\": [{\"name\": \"a b\", \"ends\": [\"A1\", "
          "\"E1\"],"
          " \"k\": 1, \"free_length\": 0}]}",
          "inline.json: ties[0].name: expected a name of printable ASCII characters other than "
          "space, comma, double quote and backslash, got \"a b\"" },
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        tsg_problem *p = NULL;
        char e[TSG_MESSAGE_MAX] = "";
        tsg_status st = read_string(cases[i].text, &p, e);
        test_int(well_formed_failure(st, p, e, "inline.json"), 1, "inline error %zu fails cleanly",
                 i + 1);
        test_str(st == TSG_OK ? "" : e, cases[i].message, "inline error %zu message", i + 1);
        if (st == TSG_OK)
            tsg_problem_free(p);
    }
    {
        /* a long key is cut in the message */
        char text[2048], key[1024];
        tsg_problem *p = NULL;
        char e[TSG_MESSAGE_MAX] = "";
        memset(key, 'x', sizeof key - 1);
        key[sizeof key - 1] = '\0';
        snprintf(text, sizeof text, "{\"%s\": 1}", key);
        test_int(well_formed_failure(read_string(text, &p, e), p, e, "inline.json"), 1,
                 "a 1023-character unknown key fails cleanly");
        test_le((double)strlen(e), 256, "and its message stays short");
    }
}

/* The API's own edges: NULL arguments, unterminated text, unreadable streams. */
static void test_api(void)
{
    static const char bad[] = "{\"steps\": 0}";
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    size_t len;
    char *text = slurp(good_files[1], &len), *exact;
    FILE *f;
    if (!test_int(text != NULL, 1, "%s can be read", good_files[1]))
        return;
    /* the text need not be NUL-terminated: give exactly len bytes */
    exact = malloc(len);
    if (exact) {
        memcpy(exact, text, len);
        test_int(tsg_read_problem_string(exact, len, "exact", &p, e, sizeof e), TSG_OK,
                 "text of exactly len bytes, no NUL after it");
        tsg_problem_free(p);
        free(exact);
    }
    test_int(tsg_read_problem_string(bad, strlen(bad), "x", &p, NULL, 0), TSG_EPARSE,
             "the message may be NULL");
    test_int(p == NULL, 1, "and *out is NULL");
    test_int(tsg_read_problem_string(bad, strlen(bad), NULL, &p, e, sizeof e), TSG_EPARSE,
             "name may be NULL");
    test_str(e, "(input): (top level): missing \"prism\" or \"struts\"",
             "messages then name \"(input)\"");
    test_int(tsg_read_problem_string(bad, strlen(bad), "x", NULL, e, sizeof e), TSG_EINVAL,
             "out NULL is TSG_EINVAL");
    test_int(tsg_read_problem(NULL, "x", &p, e, sizeof e), TSG_EINVAL, "stream NULL is TSG_EINVAL");
    test_int(tsg_read_problem_string(NULL, 0, "none", &p, e, sizeof e), TSG_EPARSE,
             "NULL text of length 0 is an empty file");
    /* a stream that cannot be read */
    f = fopen("/dev/null", "w");
    if (f) {
        p = (tsg_problem *)e;
        test_int(tsg_read_problem(f, "write-only", &p, e, sizeof e), TSG_EIO,
                 "a write-only stream gives TSG_EIO");
        test_int(p == NULL, 1, "and *out is NULL");
        test_int(strncmp(e, "write-only: cannot read", 23) == 0, 1, "and the message says so: %s",
                 e);
        fclose(f);
    }
    /* a stream from memory (the CLI's "-" reads stdin the same way) */
    f = fmemopen(text, len, "r");
    if (f) {
        test_int(tsg_read_problem(f, "memory", &p, e, sizeof e), TSG_OK, "a memory stream reads");
        tsg_problem_free(p);
        fclose(f);
    }
    free(text);
}

/* ------------------------------------------------------------------------ */
/* Out of memory, limits and names                                           */

/* cJSON's allocator (cJSON_InitHooks) failing at its call number fail_at
   and after, as malloc fails: NULL with errno ENOMEM. */
static long hook_calls, hook_fail_at = -1;

static void *failing_malloc(size_t n)
{
    if (hook_fail_at >= 0 && hook_calls++ >= hook_fail_at) {
        errno = ENOMEM;
        return NULL;
    }
    return malloc(n);
}

/* Reads text (len bytes) as a problem (render 0) or a result document
   (render 1) with the parser's allocation number k failing (k < 0: none). */
static tsg_status read_failing_at(long k, int render, const char *text, size_t len,
                                  char *e) /* TSG_MESSAGE_MAX bytes */
{
    tsg_status st;
    hook_calls = 0, hook_fail_at = k;
    if (render) {
        tsg_render_doc *d = NULL;
        st = tsg_render_read_string(text, len, "doc.json", &d, e, TSG_MESSAGE_MAX);
        tsg_render_free(d);
    } else {
        tsg_problem *p = NULL;
        st = tsg_read_problem_string(text, len, "doc.json", &p, e, TSG_MESSAGE_MAX);
        tsg_problem_free(p);
    }
    hook_fail_at = -1;
    return st;
}

/* Every allocation of the parse failed in turn, until one read needs no
   more: each time the reader says "out of memory" (TSG_ENOMEM), never
   "invalid JSON" (cJSON returns NULL for both). */
static void every_allocation_fails(const char *what, int render, const char *text, size_t len)
{
    long k, enomem = 0, other = 0, total = -1;
    for (k = 0; text && total < 0 && k < 100000; k++) {
        char e[TSG_MESSAGE_MAX] = "";
        tsg_status st = read_failing_at(k, render, text, len, e);
        if (st == TSG_OK)
            total = k; /* no allocation failed: every one has been tried */
        else if (st == TSG_ENOMEM && strcmp(e, "doc.json: out of memory") == 0)
            enomem++;
        else if (other++ == 0)
            printf("  allocation %ld failed: status %d, %s\n", k, (int)st, e);
    }
    test_int(total > 0 && other == 0, 1,
             "%s: each of the parse's %ld allocations failed in "
             "turn says \"doc.json: out of memory\" (%ld times)",
             what, total, enomem);
}

static void test_parser_out_of_memory(void)
{
    cJSON_Hooks hooks = { failing_malloc, free };
    size_t len, rlen = 0;
    char *problem = slurp(good_files[1], &len), *result = NULL;
    tsg_problem *p = read_good(good_files[0]);
    tsg_result *r = NULL;
    FILE *m = open_memstream(&result, &rlen);
    /* a result document: Section 2.5's, as tensegrity solve --json writes it */
    if (p)
        tsg_solve(p, &r, NULL, 0);
    if (m && r)
        tsg_write_json(m, p, r);
    if (m)
        fclose(m);
    tsg_result_free(r);
    tsg_problem_free(p);
    cJSON_InitHooks(&hooks);
    every_allocation_fails("the problem reader (Example 1)", 0, problem, len);
    every_allocation_fails("the result reader (Section 2.5's result)", 1, result, rlen);
    cJSON_InitHooks(NULL);
    free(problem);
    free(result);
}

/* A stream of zero bytes that never ends, as /dev/zero, counting them. */
static ssize_t zeros_read(void *cookie, char *buf, size_t size)
{
    *(size_t *)cookie += size;
    memset(buf, 0, size);
    return (ssize_t)size;
}

/* A stream that never ends (/dev/zero) is refused at the limit, having read
   no more than one byte past it (buffered: the stream's own buffer); counts
   above the limit are refused, below it read. */
static void test_limits(void)
{
    static const char many_steps[] =
        "{\"prism\": {\"n\": 3, \"strut_length\": 100, \"top\": {\"k\": 0.5, "
        "\"free_length\": 35}, \"bottom\": {\"k\": 0.3, \"free_length\": 52}, \"lateral\": "
        "{\"k\": 1, \"free_length\": 80}}, \"steps\": 2000}";
    tsg_read_limits lim;
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    size_t served = 0;
    cookie_io_functions_t zeros = { zeros_read, NULL, NULL, NULL };
    FILE *f = fopencookie(&served, "r", zeros);
    tsg_read_limits_default(&lim);
    test_int(lim.max_bytes == TSG_READ_MAX_BYTES && lim.max_count == TSG_READ_MAX_COUNT, 1,
             "tsg_read_limits_default: %zu bytes, counts to %zu", lim.max_bytes, lim.max_count);
    lim.max_bytes = 1000;
    if (f) {
        setvbuf(f, NULL, _IONBF, 0); /* every byte read is asked of zeros_read */
        test_int(tsg_read_problem_limited(f, "zeros", &lim, &p, e, sizeof e), TSG_EPARSE,
                 "an endless stream of zeros with a limit of 1000 bytes: TSG_EPARSE");
        test_int((long)served, 1001, "  having read 1001 bytes of it");
        test_str(e,
                 "zeros: the input is larger than 1000 bytes, the reader's limit "
                 "(tsg_read_limits.max_bytes; tensegrity --max-input BYTES raises it)",
                 "  the message names the limit");
        served = 0;
        test_int(tsg_read_problem(f, "zeros", &p, e, sizeof e), TSG_EPARSE,
                 "  with the default limit: TSG_EPARSE");
        test_int((long)served, (long)TSG_READ_MAX_BYTES + 1,
                 "  having read the limit and one byte");
        fclose(f);
    }
    lim.max_bytes = sizeof many_steps - 2;
    test_int(tsg_read_problem_string_limited(many_steps, sizeof many_steps - 1, "s", &lim, &p, e,
                                             sizeof e),
             TSG_EPARSE, "a string one byte over max_bytes: TSG_EPARSE");
    lim.max_bytes = sizeof many_steps - 1;
    lim.max_count = 1999;
    test_int(tsg_read_problem_string_limited(many_steps, sizeof many_steps - 1, "s", &lim, &p, e,
                                             sizeof e),
             TSG_EPARSE, "steps 2000 with max_count 1999: TSG_EPARSE");
    test_str(e,
             "s: steps: expected an integer <= 1999 (the reader's limit on counts: "
             "tsg_read_limits.max_count; tensegrity --max-count N raises it), got 2000",
             "  the message names the limit");
    lim.max_count = 2000;
    test_int(tsg_read_problem_string_limited(many_steps, sizeof many_steps - 1, "s", &lim, &p, e,
                                             sizeof e),
             TSG_OK, "  and with max_count 2000 (and max_bytes its length): read");
    test_int(p ? (long)tsg_problem_steps(p) : 0, 2000, "  with its 2000 steps");
    tsg_problem_free(p);
}

/* A file name with control characters stays on the message's one line. */
static void test_name_escaped(void)
{
    static const char bad[] = "{\"steps\": 0}";
    tsg_problem *p = NULL;
    char e[TSG_MESSAGE_MAX] = "";
    tsg_read_problem_string(bad, strlen(bad), "a\nb\tc\\d\x01.json", &p, e, sizeof e);
    test_str(e, "a\\nb\\tc\\\\d\\x01.json: (top level): missing \"prism\" or \"struts\"",
             "a name with a newline, a tab, a backslash and 0x01, escaped");
    test_int(strchr(e, '\n') == NULL, 1, "  no newline in the message");
}

/* ------------------------------------------------------------------------ */
/* Robustness                                                                */

/* xorshift64 (Marsaglia 2003), fixed seed: the same mutants every run. */
static uint64_t xorshift64(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return *s = x;
}

/* Reads text[0..len) and checks the outcome: fuzz_check()'s property
   (tests/fuzz_check.h), and no TSG_ENOMEM, which an input this small must not
   cause; returns 1 if it holds (*accepted says whether the text was read). */
static int read_cleanly(const char *text, size_t len, const char *name, int *accepted)
{
    tsg_status st;
    char e[TSG_MESSAGE_MAX] = "";
    const char *wrong = fuzz_check(text, len, name, &st, e, sizeof e);
    *accepted = st == TSG_OK;
    if (wrong || st == TSG_ENOMEM) {
        printf("# %s: status %d (%s), message \"%s\"\n", name, (int)st,
               wrong ? wrong : "out of memory", st == TSG_OK ? "" : e);
        return 0;
    }
    return 1;
}

static void test_truncations(const char *file)
{
    size_t len, k, bad = 0, accepted = 0;
    char *text = slurp(file, &len);
    if (!test_int(text != NULL, 1, "%s can be read", file))
        return;
    for (k = 0; k < len; k++) {
        int acc;
        bad += !read_cleanly(text, k, file, &acc);
        accepted += (size_t)acc;
    }
    test_int((long)bad, 0, "%s: all %zu proper prefixes give TSG_EPARSE with a message, or TSG_OK",
             file, len);
    /* only the file without its final newline is complete */
    test_int((long)accepted, 1, "%s: prefixes accepted", file);
    free(text);
}

static void test_mutations(const char *file, uint64_t *seed)
{
    static const char interesting[] = "\"{}[],:0123456789-+.eE\\ \n\tatrufnl\x00\xff\xc3";
    size_t len, i, bad = 0, accepted = 0;
    char *text = slurp(file, &len), *buf;
    if (!test_int(text != NULL, 1, "%s can be read", file))
        return;
    buf = malloc(len + MAX_EDITS + 1);
    if (!buf) {
        free(text);
        return;
    }
    for (i = 0; i < MUTANTS_PER_FILE; i++) {
        size_t n = len, edits = 1 + xorshift64(seed) % MAX_EDITS, k;
        int acc;
        memcpy(buf, text, len);
        for (k = 0; k < edits && n > 0; k++) {
            size_t at = xorshift64(seed) % n;
            char c = interesting[xorshift64(seed) % (sizeof interesting - 1)];
            switch (xorshift64(seed) % 4) {
            case 0: /* any byte */ buf[at] = (char)(xorshift64(seed) & 0xFF); break;
            case 1: /* a byte that matters to JSON */ buf[at] = c; break;
            case 2: /* delete */
                memmove(buf + at, buf + at + 1, n - at - 1);
                n--;
                break;
            default: /* insert */
                memmove(buf + at + 1, buf + at, n - at);
                buf[at] = c;
                n++;
                break;
            }
        }
        bad += !read_cleanly(buf, n, file, &acc);
        accepted += (size_t)acc;
    }
    test_int((long)bad, 0,
             "%s: %d seeded mutants give TSG_EPARSE with a message, or TSG_OK "
             "(%zu accepted)",
             file, MUTANTS_PER_FILE, accepted);
    free(buf);
    free(text);
}

int main(int argc, char **argv)
{
    uint64_t seed = 0x9E3779B97F4A7C15u;
    size_t i;
    if (argc > 1 && chdir(argv[1]) != 0) {
        perror(argv[1]);
        return 1;
    }
    gsl_set_error_handler_off();
    test_bad_files();
    test_section2_5();
    test_example1();
    test_example2();
    test_example3();
    test_struts_ties_q_solver();
    test_prism_extra_tie();
    test_tops_tolerance();
    test_inline_errors();
    test_api();
    test_parser_out_of_memory();
    test_limits();
    test_name_escaped();
    for (i = 0; i < sizeof good_files / sizeof good_files[0]; i++) {
        test_truncations(good_files[i]);
        test_mutations(good_files[i], &seed);
    }
    return test_summary("read");
}
