/* SPDX-License-Identifier: MIT */
/* tensegrity formfind PROBLEM.json (docs/statics.md, "The commands"): form-
   finding by force density.  With fixed nodes (every component supported),
   the free nodes' positions for the problem's "formfind" densities
   (tsg_formfind, exact and linear); with no support, the free-standing
   structure's family q(x) = q_ties + x q_struts: the values of x at which a
   configuration spanning 3D exists (tsg_formfind_family), and the shape of
   the positive semidefinite one (tsg_formfind_family_shape) as the affine
   image of its null space nearest the given nodes.  The ties' free lengths
   that hold the shape follow from their stiffness (w0 = L - q L / k), and
   --write-problem writes the problem at the shape with them. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"

static void formfind_usage(FILE *out)
{
    fputs("Usage: tensegrity formfind PROBLEM.json [--json] [--csv PREFIX]\n"
          "                           [--write-problem FILE] [-q | -v] [--max-input BYTES]\n"
          "                           [--max-count N] [--] PROBLEM.json\n"
          "\n"
          "Force density form-finding (docs/statics.md) of the problem's topology with\n"
          "the densities of its \"formfind\" ({\"ties\": q or [q...], \"struts\": q or\n"
          "[q...]}, force per length, docs/problem-format.md).  Nodes supported in x, y\n"
          "and z are fixed where \"nodes\" puts them and the others found (linear, exact).\n"
          "With no support (a free-standing structure) the struts' densities are scaled\n"
          "by the x at which a configuration spanning 3D exists (the force density\n"
          "matrix positive semidefinite with nullity 4): the candidates are listed and the\n"
          "shape is the affine image of that null space nearest the given nodes.  The\n"
          "free lengths of the ties (and elastic struts) that hold it follow from their\n"
          "k: w0 = L - q L / k.\n"
          "\n"
          "Options:\n"
          "  --json                write the result as JSON instead of the report\n"
          "  --csv PREFIX          also write PREFIX-nodes.csv and PREFIX-members.csv\n"
          "                        ('-': the tables on standard output, instead\n"
          "                        of the report)\n"
          "  --write-problem FILE  write the problem at the shape found, with those free\n"
          "                        lengths (solve reads it and stays there)\n"
          "  -q, --quiet           no report on standard output\n"
          "  -v, --verbose         the whole report (the members' force densities too)\n"
          "  --max-input BYTES     read at most BYTES of the file (default 64M)\n"
          "  --max-count N         accept counts in the file up to N (default 1000000)\n"
          "  -h, --help            print this help and exit\n"
          "  --                    end of the options\n"
          "\n"
          "Exit status:\n"
          "  0  the shape is written\n"
          "  1  no shape: the system is singular, the result does not balance, or no\n"
          "     density of the family gives a configuration spanning 3D\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file (no \"formfind\", supports in some components only, a\n"
          "     free length that would not be positive for --write-problem)\n"
          "  4  out of memory or internal error\n",
          out);
}

typedef struct {
    const statics_problem *sp;
    int family; /* 1: free-standing */
    tsg_formfind_candidate *cand;
    size_t ncand;
    double x;    /* family: the one chosen */
    double *xyz; /* 3 nn */
    double *q;   /* nb: the densities */
    double *len; /* nb */
    double *t;   /* nb: q L */
    double *w0;  /* nb: ties' free lengths */
    double imbalance;
    size_t nneg; /* fixed: negative eigenvalues of D_ff */
    int sparse;
} formfind_out;

static tsg_status formfind_json(FILE *f, const void *what)
{
    const formfind_out *d = what;
    size_t i;
    statics_json_head(f, d->sp, "formfind");
    fprintf(f, ",\n  \"method\": \"%s\"", d->family ? "free-standing family" : "fixed nodes");
    if (d->family) {
        fputs(",\n  \"candidates\": [", f);
        for (i = 0; i < d->ncand; i++) {
            fputs(i ? ", {\"x\": " : "{\"x\": ", f);
            tsg_json_num(f, d->cand[i].x);
            fprintf(f, ", \"nullity\": %zu, \"psd\": %s}", d->cand[i].nullity,
                    d->cand[i].psd ? "true" : "false");
        }
        fputs("],\n  \"x\": ", f);
        tsg_json_num(f, d->x);
    } else
        fprintf(f, ",\n  \"negative_pivots\": %zu, \"sparse\": %s", d->nneg,
                d->sparse ? "true" : "false");
    fputs(",\n  \"imbalance\": ", f);
    tsg_json_num(f, d->imbalance);
    fputs(",\n  \"nodes\": ", f);
    tsg_json_matrix(f, d->xyz, d->sp->nn, 3);
    fputs(",\n  \"force_densities\": ", f);
    tsg_json_nums(f, d->q, d->sp->nb);
    fputs(",\n  \"lengths\": ", f);
    tsg_json_nums(f, d->len, d->sp->nb);
    statics_json_members(f, d->sp, d->t, d->w0);
    fputs("\n}\n", f);
    return tsg_write_status(f);
}

static tsg_status formfind_report(FILE *f, const void *what)
{
    const formfind_out *d = what;
    size_t i;
    fprintf(f, "tensegrity formfind: %s\n", d->sp->file);
    if (d->family) {
        fputs("Free-standing: densities q + x q1 (\"formfind\" and its \"family\", or the "
              "struts'\n  densities scaled by x); the x with a configuration spanning 3D:\n",
              f);
        for (i = 0; i < d->ncand; i++)
            fprintf(f, "  x = %.12g  nullity %zu%s\n", d->cand[i].x, d->cand[i].nullity,
                    d->cand[i].psd ? "  positive semidefinite (super stable candidate)" : "");
        fprintf(f,
                "Shape at x = %.12g (the affine image of the null space nearest the given "
                "nodes)\n",
                d->x);
    } else
        fprintf(f, "Fixed nodes: D_ff solved (%s LDL^T), %zu negative pivot%s\n",
                d->sparse ? "sparse" : "dense", d->nneg, d->nneg == 1 ? "" : "s");
    fprintf(f, "  nodal imbalance %.3g of the largest member force\nNodes:\n", d->imbalance);
    statics_vectors_report(f, d->sp->nn, NULL, d->xyz);
    fputs("Members (force = q L; free length w0 = L - q L / k):\n", f);
    statics_members_report(f, d->sp, d->len, d->t, d->w0);
    return tsg_write_status(f);
}

static tsg_status formfind_nodes_csv(FILE *f, const void *what)
{
    static const char *const names[3] = { "x", "y", "z" };
    const formfind_out *d = what;
    return statics_vectors_csv(f, d->sp, names, TSG_DIM_LENGTH, d->sp->nn, NULL, d->xyz);
}

static tsg_status formfind_members_csv(FILE *f, const void *what)
{
    const formfind_out *d = what;
    return statics_members_csv(f, d->sp, d->len, d->t, d->w0, d->q);
}

static tsg_status formfind_problem(FILE *f, const void *what)
{
    const formfind_out *d = what;
    tsg_problem_edit ed;
    tsg_status st;
    memset(&ed, 0, sizeof ed);
    ed.nodes = d->xyz;
    ed.free_length = d->w0 + d->sp->ns;
    ed.strut_free_length = d->sp->nbars ? d->w0 : NULL;
    st = tsg_write_problem_edited(f, d->sp->text, d->sp->len, &ed);
    return st;
}

/* The shape Y (3 orthonormal columns orthogonal to the constant, node i at
   Y[3i..]) mapped affinely nearest the given nodes X: as [Y 1]^T [Y 1] =
   diag(1, 1, 1, n), the least-squares map is M = Y^T X and the centroid;
   when X does not span 3D (|det M| at round-off of |M|^3), Y scaled to
   X's RMS radius (1 if none) about X's centroid. */
static void fit_shape(size_t n, const double *X, double rank_eps, double *Y)
{
    double M[9] = { 0 }, c[3] = { 0 }, det, fro = 0, rms = 0;
    size_t i, a, b;
    for (i = 0; i < n; i++)
        for (a = 0; a < 3; a++) {
            c[a] += X[3 * i + a] / (double)n;
            for (b = 0; b < 3; b++)
                M[3 * a + b] += Y[3 * i + a] * X[3 * i + b];
        }
    for (a = 0; a < 9; a++)
        fro += M[a] * M[a];
    fro = sqrt(fro);
    det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
          M[2] * (M[3] * M[7] - M[4] * M[6]);
    if (!(fabs(det) > rank_eps * 9 * DBL_EPSILON * fro * fro * fro)) {
        for (i = 0; i < n; i++)
            for (a = 0; a < 3; a++)
                rms += (X[3 * i + a] - c[a]) * (X[3 * i + a] - c[a]) / (double)n;
        rms = rms > 0 ? sqrt(rms) : 1;
        for (i = 0; i < 9; i++)
            M[i] = (i % 4 == 0) ? rms * sqrt((double)n / 3) : 0;
    }
    for (i = 0; i < n; i++) {
        double y[3] = { Y[3 * i], Y[3 * i + 1], Y[3 * i + 2] };
        for (b = 0; b < 3; b++)
            Y[3 * i + b] = c[b] + y[0] * M[b] + y[1] * M[3 + b] + y[2] * M[6 + b];
    }
}

int cmd_formfind(int argc, char **argv)
{
    static const statics_writers w = { formfind_json,
                                       formfind_report,
                                       formfind_problem,
                                       { "-nodes.csv", "-members.csv" },
                                       { formfind_nodes_csv, formfind_members_csv } };
    statics_args a;
    statics_problem sp;
    formfind_out d;
    tsg_statics_options so;
    unsigned char *fixed_node = NULL;
    double *q1 = NULL;
    tsg_eqmat *e = NULL;
    char msg[512], who[48];
    size_t i, k, nfixed = 0, npartial = 0;
    tsg_status st;
    int rc = statics_args_parse(argc, argv, 1, formfind_usage, &a);
    if (rc >= 0)
        return rc;
    memset(&d, 0, sizeof d);
    tsg_statics_options_default(&so);
    rc = statics_load(&a, &sp);
    if (rc >= 0)
        goto out;
    if (!sp.in.have_formfind) {
        error("%s: formfind: missing: give the force densities, \"formfind\": {\"ties\": q, "
              "\"struts\": q} (docs/problem-format.md)",
              sp.file);
        rc = EXIT_PROBLEM;
        goto out;
    }
    d.sp = &sp;
    fixed_node = calloc(sp.nn + 1, 1);
    d.xyz = malloc(3 * sp.nn * sizeof *d.xyz);
    d.q = malloc((sp.nb + 1) * sizeof *d.q);
    q1 = calloc(sp.nb + 1, sizeof *q1);
    d.len = malloc((sp.nb + 1) * sizeof *d.len);
    d.t = malloc((sp.nb + 1) * sizeof *d.t);
    d.w0 = malloc((sp.nb + 1) * sizeof *d.w0);
    d.cand = malloc(64 * sizeof *d.cand);
    if (!fixed_node || !d.xyz || !d.q || !q1 || !d.len || !d.t || !d.w0 || !d.cand) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    for (i = 0; i < sp.nn; i++) {
        const unsigned s = tsg_model_supported(sp.m, i);
        fixed_node[i] = s == TSG_SUPPORT_ALL;
        nfixed += fixed_node[i];
        npartial += s && s != TSG_SUPPORT_ALL;
    }
    if (npartial) {
        error("%s: supports: form-finding holds a node in all of x, y and z or in none "
              "(%zu node%s held in some components only)",
              sp.file, npartial, npartial == 1 ? "" : "s");
        rc = EXIT_PROBLEM;
        goto out;
    }
    for (k = 0; k < sp.nb; k++)
        d.q[k] = k < sp.ns ? sp.in.q_strut[k] : sp.in.q_tie[k - sp.ns];
    memcpy(d.xyz, sp.xyz, 3 * sp.nn * sizeof *d.xyz);
    if (nfixed) {
        tsg_formfind_info fi;
        st = tsg_formfind(sp.nn, sp.nb, sp.ends, d.q, fixed_node, &so, d.xyz, &fi, msg, sizeof msg);
        if (st != TSG_OK) {
            rc = statics_fail(&sp, msg, st);
            goto out;
        }
        d.imbalance = fi.imbalance, d.nneg = fi.nneg, d.sparse = fi.sparse;
    } else {
        size_t best = (size_t)-1;
        int best_pulls = 0;
        d.family = 1;
        for (k = 0; k < sp.nb; k++) {
            if (sp.in.have_family) /* q0 as given, q1 the family's */
                q1[k] = k < sp.ns ? sp.in.f_strut[k] : sp.in.f_tie[k - sp.ns];
            else if (k < sp.ns) /* the struts' densities scale with x */
                q1[k] = d.q[k], d.q[k] = 0;
        }
        st = tsg_formfind_family(sp.nn, sp.nb, sp.ends, d.q, q1, &so, d.cand, 64, &d.ncand, msg,
                                 sizeof msg);
        if (st != TSG_OK) {
            rc = statics_fail(&sp, msg, st);
            goto out;
        }
        if (d.ncand > 64)
            d.ncand = 64;
        /* the positive semidefinite candidate of nullity 4, with every tie in
           tension if there is one (the mirror image of a prism is one too) */
        for (i = 0; i < d.ncand; i++) {
            int pulls = 1;
            if (!d.cand[i].psd || d.cand[i].nullity != 4)
                continue;
            for (k = sp.ns; k < sp.nb; k++)
                pulls &= d.q[k] + d.cand[i].x * q1[k] >= 0;
            if (best == (size_t)-1 || (pulls && !best_pulls))
                best = i, best_pulls = pulls;
        }
        if (best == (size_t)-1) {
            error("%s: formfind: no x of the family q + x q1 makes the force density "
                  "matrix positive semidefinite with nullity 4 (%zu candidate%s): no "
                  "free-standing configuration spanning 3D with these densities",
                  sp.file, d.ncand, d.ncand == 1 ? "" : "s");
            rc = EXIT_NOCONV;
            goto out;
        }
        d.x = d.cand[best].x;
        st = tsg_formfind_family_shape(sp.nn, sp.nb, sp.ends, d.q, q1, d.x, &so, d.xyz, NULL, msg,
                                       sizeof msg);
        if (st != TSG_OK) {
            rc = statics_fail(&sp, msg, st);
            goto out;
        }
        fit_shape(sp.nn, sp.xyz, so.rank_eps, d.xyz);
        for (k = 0; k < sp.nb; k++)
            d.q[k] += d.x * q1[k];
    }
    for (k = 0; k < sp.nb; k++) {
        const double *p = d.xyz + 3 * sp.ends[2 * k], *r = d.xyz + 3 * sp.ends[2 * k + 1];
        d.len[k] = sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                        (r[2] - p[2]) * (r[2] - p[2]));
        d.t[k] = d.q[k] * d.len[k];
        d.w0[k] = isfinite(sp.k[k]) ? d.len[k] - d.t[k] / sp.k[k] : NAN;
    }
    if (d.family) { /* the check of the shape: its balance, node by node */
        tsg_framework fw = sp.fw;
        fw.xyz = d.xyz;
        st = tsg_eqmat_analyse(&fw, &so, &e, msg, sizeof msg);
        if (st == TSG_OK)
            st = tsg_eqmat_balance(e, d.t, NULL, &d.imbalance);
        if (st != TSG_OK) {
            rc = statics_fail(&sp, msg, st);
            goto out;
        }
        if (!(d.imbalance <= so.balance_rtol)) {
            error("%s: formfind: the shape found does not balance: imbalance %.3g of the largest "
                  "force (tolerance %.3g)",
                  sp.file, d.imbalance, so.balance_rtol);
            rc = EXIT_NOCONV;
            goto out;
        }
    }
    for (k = 0; a.write_problem && k < sp.nb; k++)
        if (isfinite(sp.k[k]) && !(d.w0[k] > 0)) {
            error("%s: formfind: %s: its free length would be %.9g, not positive (its force "
                  "density %.9g is not below its stiffness %.9g): no problem file to write",
                  sp.file, statics_member(&sp, k, who, sizeof who), d.w0[k], d.q[k], sp.k[k]);
            rc = EXIT_PROBLEM;
            goto out;
        }
    rc = statics_write(&a, &w, &d, EXIT_CONVERGED);
out:
    free(fixed_node);
    free(q1);
    free(d.xyz);
    free(d.q);
    free(d.len);
    free(d.t);
    free(d.w0);
    free(d.cand);
    tsg_eqmat_free(e);
    statics_free(&sp);
    return rc;
}
