/* SPDX-License-Identifier: MIT */
/* tensegrity inverse with "inverse": {"actuate": ...} (docs/statics.md,
   "Actuation from the command line"): the free lengths of chosen ties (the
   rest lengths a robot's motors set) that put the structure where it is
   wanted under the problem's loads, with the sensitivity of the shape to
   each of them.
   - A structure of nodes is wanted at its "nodes": the whole configuration
     is prescribed, so the balance A t = f is linear in the member forces
     and each free length follows from its tie's law
     (tsg_inverse_node_free_lengths): exact, or least squares with the
     residual; the sensitivity d(node positions)/d(free lengths) from the
     balance linearised.
   - The thesis format is wanted at some points (bases, tops): the
     equilibrium under the problem's loads (its load path, solved as solve
     does) is the start, and tsg_actuate runs Newton on the free lengths
     with the equilibrium solved inside; the sensitivity is dq/dw0.
   --write-problem writes the problem with the free lengths found, which
   solve takes to the wanted configuration. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"
#include "tsg_solve.h"

typedef struct {
    const statics_problem *sp;
    const tsg_eqmat *e; /* nodes */
    size_t nc;          /* chosen ties */
    const size_t *tie;  /* nc: 0-based among the ties */
    const double *w0;   /* nc: the free lengths found */
    const double *t;    /* nodes: nb member forces */
    const double *sens; /* nrows x nc, or NULL */
    size_t nrows;       /* nodes: 3 nn; thesis: 4 n */
    tsg_node_actuate_info ni;
    /* thesis */
    tsg_status status; /* of tsg_actuate */
    char why[512];     /* its message when not TSG_OK */
    tsg_actuate_info ti;
    const double *q;  /* 4n: the end state */
    const double *q0; /* 4n: the start of the problem's load path */
    double *points;   /* 3 ntargets: where the wanted points are at the end */
    int exact;        /* the answer holds the configuration */
} actuate_out;

static const char *tie_name(const actuate_out *d, size_t c)
{
    return tsg_model_tie(d->sp->m, d->tie[c])->name;
}

/* ------------------------------------------------------------ writers */

static void json_sensitivity(FILE *f, const actuate_out *d, const char *what)
{
    size_t r;
    fputs(",\n  \"sensitivity\": ", f);
    if (!d->sens) {
        fputs("null", f);
        return;
    }
    fputs("{\"of\": ", f);
    tsg_json_str(f, what);
    if (!d->sp->thesis)
        fprintf(f, ", \"rank\": %zu, \"nnull\": %zu, \"residual\": ", d->ni.sens_rank,
                d->ni.sens_nnull);
    else
        fputs(", \"residual\": null", f);
    if (!d->sp->thesis)
        tsg_json_num(f, d->ni.sens_residual);
    fputs(",\n    \"matrix\": [", f);
    for (r = 0; r < d->nrows; r++) {
        fputs(r ? ",\n      " : "\n      ", f);
        tsg_json_nums(f, d->sens + r * d->nc, d->nc);
    }
    fputs("\n    ]}", f);
}

static tsg_status actuate_json(FILE *f, const void *what)
{
    const actuate_out *d = what;
    const statics_problem *sp = d->sp;
    size_t c, i;
    fputs("{\n  \"command\": \"inverse\",\n  \"problem\": ", f);
    tsg_json_str(f, sp->file);
    fputs(",\n  \"units\": ", f);
    tsg_json_units(f, sp->p);
    fprintf(f, ",\n  \"actuate\": \"%s\",\n  \"exact\": %s",
            sp->thesis ? "points, Newton on the free lengths" : "nodes, linear",
            d->exact ? "true" : "false");
    if (!sp->thesis) {
        fprintf(f, ",\n  \"unknowns\": %zu, \"equations\": %zu, \"rank\": %zu, \"nnull\": %zu",
                d->ni.fit.nunknowns, d->ni.fit.nequations, d->ni.fit.rank, d->ni.fit.nnull);
        fputs(",\n  \"residual_max\": ", f);
        tsg_json_num(f, d->ni.fit.residual_max);
        fputs(", \"residual_rel\": ", f);
        tsg_json_num(f, d->ni.fit.residual_rel);
        fputs(", \"residual_rel_before\": ", f);
        tsg_json_num(f, d->ni.fit.residual_rel_before);
    } else {
        fprintf(f,
                ",\n  \"status\": \"%s\", \"reached\": %s, \"iterations\": %d, \"solves\": %d, "
                "\"rank\": %zu, \"index\": %zu,\n  \"distance_max\": ",
                tsg_strerror(d->status), d->ti.reached ? "true" : "false", d->ti.iterations,
                d->ti.solves, d->ti.rank, d->ti.index);
        tsg_json_num(f, d->ti.distance_max);
        fputs(", \"residual_rel\": ", f);
        tsg_json_num(f, d->ti.residual_rel);
        fputs(", \"message\": ", f);
        tsg_json_str(f, d->status == TSG_OK ? NULL : d->why);
    }
    fputs(",\n  \"free_lengths\": [", f);
    for (c = 0; c < d->nc; c++) {
        fputs(c ? ",\n    {\"tie\": " : "\n    {\"tie\": ", f);
        tsg_json_str(f, tie_name(d, c));
        fputs(", \"free_length\": ", f);
        tsg_json_num(f, d->w0[c]);
        fputs(", \"was\": ", f);
        tsg_json_num(f, tsg_model_tie(sp->m, d->tie[c])->free_length);
        fputc('}', f);
    }
    fputs("\n  ]", f);
    if (sp->thesis) {
        fputs(",\n  \"points\": [", f);
        for (i = 0; i < sp->in.ntargets; i++) {
            const tsg_point_target *g = &sp->in.targets[i];
            fprintf(f, "%s\n    {\"strut\": %zu, \"end\": \"%s\", \"wanted\": ", i ? "," : "",
                    g->strut + 1, g->end == TSG_TOP ? "top" : "base");
            tsg_json_nums(f, g->xyz, 3);
            fputs(", \"at\": ", f);
            tsg_json_nums(f, d->points + 3 * i, 3);
            fputc('}', f);
        }
        fputs("\n  ],\n  \"q\": ", f);
        tsg_json_matrix(f, d->q, tsg_model_nstruts(sp->m), 4);
        json_sensitivity(f, d, "q = [a, b, eps, beta] per strut (rows), per chosen tie (columns)");
    } else {
        json_sensitivity(f, d, "node positions x, y, z per node (rows), per chosen tie (columns)");
        statics_json_members(f, sp, d->t, NULL);
    }
    fputs("\n}\n", f);
    return tsg_write_status(f);
}

static const char *row_name(const actuate_out *d, size_t r, char *buf, size_t len)
{
    static const char *const qn[4] = { "a", "b", "eps", "beta" };
    if (d->sp->thesis)
        snprintf(buf, len, "strut %zu %s", r / 4 + 1, qn[r % 4]);
    else
        snprintf(buf, len, "node %zu %c", r / 3 + 1, "xyz"[r % 3]);
    return buf;
}

static void report_sensitivity(FILE *f, const actuate_out *d)
{
    char name[48];
    size_t r, c;
    if (!d->sens) {
        fputs("Sensitivity: not computed (the configuration is not an equilibrium with these "
              "free lengths)\n",
              f);
        return;
    }
    if (d->sp->thesis)
        fputs("Sensitivity dq/dw0 (a, b per length; eps, beta in rad per length):\n", f);
    else
        fprintf(f,
                "Sensitivity d(node positions)/d(free lengths) (rank %zu, %zu null mode%s%s; "
                "residual %.3g):\n",
                d->ni.sens_rank, d->ni.sens_nnull, d->ni.sens_nnull == 1 ? "" : "s",
                d->ni.sens_nnull ? ", the sensitivity orthogonal to them" : "",
                d->ni.sens_residual);
    if (d->sp->verbose) { /* the whole matrix */
        fprintf(f, "  %-16s", "");
        for (c = 0; c < d->nc; c++)
            fprintf(f, " %14s", tie_name(d, c));
        fputc('\n', f);
        for (r = 0; r < d->nrows; r++) {
            fprintf(f, "  %-16s", row_name(d, r, name, sizeof name));
            for (c = 0; c < d->nc; c++)
                fprintf(f, " %14.6g", d->sens[r * d->nc + c]);
            fputc('\n', f);
        }
        return;
    }
    for (c = 0; c < d->nc; c++) { /* the largest entry of each column */
        size_t best = 0;
        for (r = 1; r < d->nrows; r++)
            if (fabs(d->sens[r * d->nc + c]) > fabs(d->sens[best * d->nc + c]))
                best = r;
        fprintf(f, "  %-10s largest %.6g at %s (-v: the whole matrix)\n", tie_name(d, c),
                d->sens[best * d->nc + c], row_name(d, best, name, sizeof name));
    }
}

static tsg_status actuate_report(FILE *f, const void *what)
{
    const actuate_out *d = what;
    const statics_problem *sp = d->sp;
    size_t c, i;
    fprintf(f, "tensegrity inverse (actuate): %s\n", sp->file);
    if (!sp->thesis) {
        fprintf(f,
                "The nodes prescribed: %zu unknowns (the chosen ties' and the rigid struts' "
                "forces) on %zu equations, rank %zu\n",
                d->ni.fit.nunknowns, d->ni.fit.nequations, d->ni.fit.rank);
        if (d->exact)
            fprintf(f,
                    "Exact: these free lengths make the nodes an equilibrium (residual %.3g of "
                    "the largest force)\n",
                    d->ni.fit.residual_rel);
        else
            fprintf(f,
                    "NOT reached: no free lengths of these ties make the nodes an equilibrium; "
                    "the least-squares ones leave a residual of %.6g (%.3g of the largest force; "
                    "%.3g before)\n",
                    d->ni.fit.residual_max, d->ni.fit.residual_rel, d->ni.fit.residual_rel_before);
    } else if (d->ti.reached)
        fprintf(f,
                "Reached in %d iteration%s (%d equilibria solved): every point within %.3g of its "
                "place; end state %s (%zu negative eigenvalue%s), relative residual %.3g\n",
                d->ti.iterations, d->ti.iterations == 1 ? "" : "s", d->ti.solves,
                d->ti.distance_max, d->ti.index == 0 ? "stable" : "NOT stable", d->ti.index,
                d->ti.index == 1 ? "" : "s", d->ti.residual_rel);
    else
        fprintf(f, "NOT reached after %d iteration%s: the points come no nearer than %.6g (%s)\n",
                d->ti.iterations, d->ti.iterations == 1 ? "" : "s", d->ti.distance_max,
                d->status == TSG_OK ? "a least-squares point: not reachable with these ties"
                                    : d->why);
    fputs("Free lengths:\n", f);
    for (c = 0; c < d->nc; c++)
        fprintf(f, "  tie %-10s %16.9g (was %.9g)\n", tie_name(d, c), d->w0[c],
                tsg_model_tie(sp->m, d->tie[c])->free_length);
    if (sp->thesis) {
        fputs("Points (wanted, reached):\n", f);
        for (i = 0; i < sp->in.ntargets; i++) {
            const tsg_point_target *g = &sp->in.targets[i];
            fprintf(f, "  strut %zu %-4s %14.9g %14.9g %14.9g   %14.9g %14.9g %14.9g\n",
                    g->strut + 1, g->end == TSG_TOP ? "top" : "base", g->xyz[0], g->xyz[1],
                    g->xyz[2], d->points[3 * i], d->points[3 * i + 1], d->points[3 * i + 2]);
        }
    }
    report_sensitivity(f, d);
    if (!sp->thesis) {
        fputs("Member forces (tension positive):\n", f);
        statics_members_report(f, sp, tsg_eqmat_lengths(d->e), d->t, NULL);
    }
    return tsg_write_status(f);
}

static tsg_status actuate_lengths_csv(FILE *f, const void *what)
{
    static const tsg_csv_column cols[] = { { "tie", TSG_DIM_NONE },
                                           { "free_length", TSG_DIM_LENGTH },
                                           { "was", TSG_DIM_LENGTH } };
    const actuate_out *d = what;
    size_t c;
    tsg_csv_header(f, d->sp->p, cols, 3);
    for (c = 0; c < d->nc; c++) {
        fputs(tie_name(d, c), f);
        tsg_csv_num(f, d->w0[c]);
        tsg_csv_num(f, tsg_model_tie(d->sp->m, d->tie[c])->free_length);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

static tsg_status actuate_sens_csv(FILE *f, const void *what)
{
    const actuate_out *d = what;
    size_t r, c;
    fputs(d->sp->thesis ? "strut,coordinate" : "node,component", f);
    for (c = 0; c < d->nc; c++)
        fprintf(f, ",%s", tie_name(d, c));
    fputc('\n', f);
    for (r = 0; d->sens && r < d->nrows; r++) {
        if (d->sp->thesis)
            fprintf(f, "%zu,%s", r / 4 + 1,
                    (const char *const[]){ "a", "b", "eps", "beta" }[r % 4]);
        else
            fprintf(f, "%zu,%c", r / 3 + 1, "xyz"[r % 3]);
        tsg_csv_nums(f, d->sens + r * d->nc, d->nc);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

static tsg_status actuate_members_csv(FILE *f, const void *what)
{
    const actuate_out *d = what;
    return statics_members_csv(f, d->sp, tsg_eqmat_lengths(d->e), d->t, NULL, NULL);
}

/* Every tie's free length: the model's, the chosen ones changed (nt + 1). */
static double *all_free_lengths(const actuate_out *d)
{
    const size_t nt = tsg_model_nties(d->sp->m);
    double *w = malloc((nt + 1) * sizeof *w);
    size_t i;
    if (!w)
        return NULL;
    for (i = 0; i < nt; i++)
        w[i] = tsg_model_tie(d->sp->m, i)->free_length;
    for (i = 0; i < d->nc; i++)
        w[d->tie[i]] = d->w0[i];
    return w;
}

static tsg_status actuate_problem(FILE *f, const void *what)
{
    const actuate_out *d = what;
    double *w = all_free_lengths(d);
    tsg_status st;
    if (!w)
        return TSG_ENOMEM;
    if (d->sp->thesis)
        st = tsg_write_thesis_edited(f, d->sp->text, d->sp->len, d->sp->m, w, d->q0);
    else {
        tsg_problem_edit ed;
        memset(&ed, 0, sizeof ed);
        ed.free_length = w;
        ed.steps = 1; /* from the wanted nodes, at the full load at once */
        st = tsg_write_problem_edited(f, d->sp->text, d->sp->len, &ed);
    }
    free(w);
    return st;
}

/* ------------------------------------------------------- the two forms */

int actuate_nodes(const statics_args *a, const statics_problem *sp)
{
    static const statics_writers w = { actuate_json,
                                       actuate_report,
                                       actuate_problem,
                                       { "-free_lengths.csv", "-sensitivity.csv", "-members.csv" },
                                       { actuate_lengths_csv, actuate_sens_csv,
                                         actuate_members_csv } };
    tsg_eqmat *e = NULL;
    actuate_out d;
    double *tg = NULL, *fb = NULL, *t = NULL, *w0 = NULL, *sens = NULL;
    size_t *chosen = NULL, k, c;
    unsigned char *cable = NULL;
    char msg[512];
    tsg_status st;
    int rc;
    memset(&d, 0, sizeof d);
    st = tsg_eqmat_analyse(&sp->fw, NULL, &e, msg, sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(sp, msg, st);
        goto out;
    }
    tg = malloc((sp->nb + 1) * sizeof *tg);
    fb = malloc((3 * sp->nn + 1) * sizeof *fb);
    t = malloc((sp->nb + 1) * sizeof *t);
    w0 = malloc((sp->in.nact + 1) * sizeof *w0);
    sens = malloc((3 * sp->nn * sp->in.nact + 1) * sizeof *sens);
    chosen = malloc((sp->in.nact + 1) * sizeof *chosen);
    cable = calloc(sp->nb + 1, 1);
    if (!tg || !fb || !t || !w0 || !sens || !chosen || !cable) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    for (k = 0; k < sp->nb; k++) { /* the laws at the wanted lengths */
        const double L = tsg_eqmat_lengths(e)[k];
        if (k >= sp->ns) {
            const tsg_tie *tie = tsg_model_tie(sp->m, k - sp->ns);
            tg[k] = tsg_tie_tension(tie, L);
            cable[k] = tie->kind == TSG_TIE_CABLE;
        } else
            tg[k] = isfinite(sp->k[k]) ? sp->k[k] * (L - sp->w0[k]) : NAN;
    }
    for (c = 0; c < sp->in.nact; c++)
        chosen[c] = sp->ns + sp->in.act_ties[c];
    statics_loads(sp, fb);
    st = tsg_inverse_node_free_lengths(e, sp->k, tg, sp->in.nact, chosen, cable, fb, NULL, w0, t,
                                       sens, &d.ni, msg, sizeof msg);
    if (st != TSG_OK) {
        /* "chosen tie K" is the K-th of "actuate"."ties" */
        error("%s: inverse.actuate: %s", sp->file, msg);
        rc = exit_code(st);
        goto out;
    }
    d.sp = sp, d.e = e, d.nc = sp->in.nact, d.tie = sp->in.act_ties, d.w0 = w0, d.t = t;
    d.sens = d.ni.have_sens ? sens : NULL;
    d.nrows = 3 * sp->nn;
    d.exact = d.ni.fit.exact;
    rc = statics_write(a, &w, &d, d.exact ? EXIT_CONVERGED : EXIT_NOCONV);
out:
    free(tg);
    free(fb);
    free(t);
    free(w0);
    free(sens);
    free(chosen);
    free(cable);
    tsg_eqmat_free(e);
    return rc;
}

int actuate_thesis(const statics_args *a, const statics_problem *sp)
{
    static const statics_writers w = { actuate_json,
                                       actuate_report,
                                       actuate_problem,
                                       { "-free_lengths.csv", "-sensitivity.csv" },
                                       { actuate_lengths_csv, actuate_sens_csv } };
    const tsg_model *m = sp->m;
    const size_t n = tsg_model_nstruts(m), nq = 4 * n, nc = sp->in.nact;
    tsg_result *res = NULL;
    const tsg_step *last;
    actuate_out d;
    double *w0 = NULL, *q = NULL, *sens = NULL, *pts = NULL, *E = NULL, *A = NULL;
    char msg[512];
    size_t i;
    tsg_status st;
    int rc;
    memset(&d, 0, sizeof d);
    if ((rc = refuse_follower(sp->file, sp->p, "inverse")) >= 0)
        return rc;
    /* the start: the equilibrium under the problem's loads, on its path */
    st = tsg_solve(sp->p, &res, msg, sizeof msg);
    if (st != TSG_OK || !res || tsg_result_status(res) != TSG_OK) {
        error("%s: inverse.actuate: the problem's own load path did not converge, so there is "
              "no equilibrium under its loads to start from (%s)",
              sp->file, st != TSG_OK ? msg : tsg_result_message(res));
        rc = st == TSG_OK || st == TSG_ENOCONV ? EXIT_NOCONV : exit_code(st);
        goto out;
    }
    last = tsg_result_step(res, tsg_result_nsteps(res) - 1);
    w0 = malloc((nc + 1) * sizeof *w0);
    q = malloc((nq + 1) * sizeof *q);
    sens = malloc((nq * nc + 1) * sizeof *sens);
    pts = malloc((3 * sp->in.ntargets + 1) * sizeof *pts);
    E = malloc((3 * n + 1) * sizeof *E);
    A = malloc((3 * n + 1) * sizeof *A);
    if (!w0 || !q || !sens || !pts || !E || !A) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    memcpy(q, last->q, nq * sizeof *q);
    st = tsg_actuate(m, last->lv, last->q, sp->in.ntargets, sp->in.targets, nc, sp->in.act_ties,
                     tsg_problem_options_const(sp->p), NULL, w0, q, sens, &d.ti, msg, sizeof msg);
    if (st != TSG_OK && st != TSG_ENOCONV) {
        error("%s: inverse.actuate: %s", sp->file, msg);
        rc = exit_code(st);
        goto out;
    }
    if (st == TSG_ENOCONV && d.ti.iterations == 0 && d.ti.solves <= 1) {
        error("%s: inverse.actuate: %s", sp->file, msg);
        rc = EXIT_NOCONV;
        goto out;
    }
    d.status = st;
    snprintf(d.why, sizeof d.why, "%s", msg);
    tsg_model_points(m, q, E, A);
    for (i = 0; i < sp->in.ntargets; i++)
        memcpy(pts + 3 * i,
               (sp->in.targets[i].end == TSG_TOP ? A : E) + 3 * sp->in.targets[i].strut,
               3 * sizeof *pts);
    d.sp = sp, d.nc = nc, d.tie = sp->in.act_ties, d.w0 = w0, d.q = q, d.points = pts;
    d.q0 = tsg_result_step(res, 0)->q;
    d.sens = st == TSG_OK ? sens : NULL;
    d.nrows = nq;
    d.exact = st == TSG_OK && d.ti.reached;
    rc = statics_write(a, &w, &d, d.exact ? EXIT_CONVERGED : EXIT_NOCONV);
out:
    tsg_result_free(res);
    free(w0);
    free(q);
    free(sens);
    free(pts);
    free(E);
    free(A);
    return rc;
}
