/* SPDX-License-Identifier: MIT */
/* tensegrity analyse PROBLEM.json (docs/statics.md, "The commands"): the
   equilibrium matrix of the problem's configuration (its nodes, struts and
   ties, supports), its rank, the self-stress states and the mechanisms,
   Maxwell's rule as extended by Calladine (tsg_eqmat_analyse); and, for a
   prestress (the problem's "prestress", or the first self-stress state),
   prestress stability and super stability with the eigenvalues that decide
   them (tsg_eqmat_prestress_stability, tsg_eqmat_super_stability). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"

static void analyse_usage(FILE *out)
{
    fputs("Usage: tensegrity analyse PROBLEM.json [--json] [--csv PREFIX] [-q | -v]\n"
          "                          [--max-input BYTES] [--max-count N] [--] PROBLEM.json\n"
          "\n"
          "Equilibrium matrix analysis of the problem's nodes and members (node format,\n"
          "docs/statics.md): its rank by SVD, the self-stress states s and the\n"
          "mechanisms m, Maxwell's rule as extended by Calladine (b - 3j + c + r = s - m),\n"
          "the self-stress states (member forces) and the mechanisms (node velocities).\n"
          "With a self-stress, the prestress of \"prestress\" (default: state 1 with its\n"
          "largest tie tension 1) is tested for prestress stability (the stress matrix\n"
          "on the mechanisms) and super stability (the force density matrix positive\n"
          "semidefinite with nullity 4), with the eigenvalues that decide them.\n"
          "\n"
          "Options:\n"
          "  --json             write the analysis as JSON instead of the report\n"
          "  --csv PREFIX       also write PREFIX-members.csv, PREFIX-selfstress.csv and\n"
          "                     PREFIX-mechanisms.csv ('-': the tables on standard output,\n"
          "                     instead of the report)\n"
          "  -q, --quiet        no report on standard output\n"
          "  -v, --verbose      the whole report: every singular value and eigenvalue,\n"
          "                     the members' force densities\n"
          "  --max-input BYTES  read at most BYTES of the file (default 64M)\n"
          "  --max-count N      accept counts in the file up to N (default 1000000)\n"
          "  -h, --help         print this help and exit\n"
          "  --                 end of the options\n"
          "\n"
          "Exit status:\n"
          "  0  the analysis is written\n"
          "  1  the SVD did not converge, or the rank decisions contradict each other\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file (or a \"prestress\" the configuration cannot have)\n"
          "  4  out of memory or internal error\n",
          out);
}

typedef struct {
    const statics_problem *sp;
    const tsg_eqmat *e;
    const double *t;         /* the prestress, or NULL */
    char prestress_why[640]; /* why there is none */
    tsg_prestress_stability_info ps;
    double *ps_eig; /* m */
    int have_ss;
    char ss_why[512];
    tsg_super_stability_info ss;
    double *ss_eig; /* nnodes */
} analyse_out;

static void json_rows(FILE *f, const char *key, const double *x, size_t n, size_t stride)
{
    size_t i;
    fprintf(f, ",\n  \"%s\": [", key);
    for (i = 0; i < n; i++) {
        fputs(i ? ",\n    " : "\n    ", f);
        tsg_json_nums(f, x + i * stride, stride);
    }
    fputs(n ? "\n  ]" : "]", f);
}

static const char *tristate(int v)
{
    return v == 1 ? "yes" : v == 0 ? "no" : "undecided";
}

static tsg_status analyse_json(FILE *f, const void *what)
{
    const analyse_out *d = what;
    const tsg_eqmat_counts *c = tsg_eqmat_summary(d->e);
    const size_t nsv = c->nfree < c->nmembers ? c->nfree : c->nmembers;
    statics_json_head(f, d->sp, "analyse");
    statics_json_counts(f, c);
    fputs(",\n  \"singular_values\": ", f);
    tsg_json_nums(f, tsg_eqmat_singular_values(d->e), nsv);
    statics_json_members(f, d->sp, d->t, NULL);
    json_rows(f, "selfstress", tsg_eqmat_selfstress(d->e), c->nselfstress, c->nmembers);
    json_rows(f, "mechanisms", tsg_eqmat_mechanisms(d->e), c->nmechanisms, 3 * c->nnodes);
    fputs(",\n  \"prestress\": ", f);
    if (d->t)
        tsg_json_nums(f, d->t, c->nmembers);
    else
        fputs("null", f);
    fputs(",\n  \"prestress_note\": ", f);
    tsg_json_str(f, d->t ? NULL : d->prestress_why);
    fprintf(f, ",\n  \"first_order_rigid\": %s", c->nmechanisms == 0 ? "true" : "false");
    if (d->t) {
        fprintf(f, ",\n  \"prestress_stability\": {\"stable\": \"%s\", \"eig_min\": ",
                tristate(d->ps.prestress_stable));
        tsg_json_num(f, d->ps.eig_min);
        fputs(", \"eig_tol\": ", f);
        tsg_json_num(f, d->ps.eig_tol);
        fputs(", \"eigenvalues\": ", f);
        tsg_json_nums(f, d->ps_eig, d->ps.nmechanisms);
        fputc('}', f);
    } else
        fputs(",\n  \"prestress_stability\": null", f);
    if (d->have_ss) {
        fprintf(f,
                ",\n  \"super_stability\": {\"super_stable\": %s, \"psd\": %s, \"nneg\": %zu, "
                "\"nzero\": %zu, \"npos\": %zu, \"affine_rank\": %zu, \"conic_rank\": %zu, "
                "\"ties_in_tension\": %s, \"eig_tol\": ",
                d->ss.super_stable ? "true" : "false", d->ss.psd ? "true" : "false", d->ss.nneg,
                d->ss.nzero, d->ss.npos, d->ss.affine_rank, d->ss.conic_rank,
                d->ss.ties_in_tension ? "true" : "false");
        tsg_json_num(f, d->ss.eig_tol);
        fputs(", \"eigenvalues\": ", f);
        tsg_json_nums(f, d->ss_eig, c->nnodes);
        fputs("}", f);
    } else {
        fputs(",\n  \"super_stability\": null,\n  \"super_stability_note\": ", f);
        tsg_json_str(f, d->ss_why);
    }
    fputs("\n}\n", f);
    return tsg_write_status(f);
}

/* The first 8 numbers of x (all of them with -v). */
static void report_eigs(FILE *f, const double *x, size_t n, int verbose)
{
    size_t i;
    for (i = 0; i < n && (verbose || i < 8); i++)
        fprintf(f, " %.6g", x[i]);
    if (n > 8 && !verbose)
        fprintf(f, " ... (%zu in all)", n);
    fputc('\n', f);
}

static tsg_status analyse_report(FILE *f, const void *what)
{
    const analyse_out *d = what;
    const tsg_eqmat_counts *c = tsg_eqmat_summary(d->e);
    char who[48];
    size_t i, k;
    fprintf(f, "tensegrity analyse: %s\n", d->sp->file);
    statics_report_counts(f, c);
    if (d->sp->verbose) {
        fputs("  every singular value:", f);
        report_eigs(f, tsg_eqmat_singular_values(d->e),
                    c->nfree < c->nmembers ? c->nfree : c->nmembers, 1);
    }
    for (i = 0; i < c->nselfstress; i++) {
        const double *s = tsg_eqmat_selfstress(d->e) + i * c->nmembers;
        fprintf(f, "Self-stress state %zu (orthonormal; tension positive):\n", i + 1);
        for (k = 0; k < c->nmembers; k++)
            fprintf(f, "  %-14s %14.9g\n", statics_member(d->sp, k, who, sizeof who), s[k]);
    }
    for (i = 0; i < c->nmechanisms; i++) {
        const double *v = tsg_eqmat_mechanisms(d->e) + i * 3 * c->nnodes;
        fprintf(f, "Mechanism %zu (orthonormal node velocities):\n", i + 1);
        for (k = 0; k < c->nnodes; k++)
            fprintf(f, "  node %-4zu %14.6g %14.6g %14.6g\n", k + 1, v[3 * k], v[3 * k + 1],
                    v[3 * k + 2]);
    }
    fprintf(f, "First-order rigid: %s\n", c->nmechanisms == 0 ? "yes (no mechanism)" : "no");
    if (!d->t) {
        fprintf(f, "Prestress: none (%s)\n", d->prestress_why);
        return tsg_write_status(f);
    }
    fprintf(f, "Prestress stable: %s", tristate(d->ps.prestress_stable));
    if (d->ps.nmechanisms) {
        fprintf(f,
                " (least eigenvalue of the stress matrix on the mechanisms %.6g, zero "
                "tolerance %.3g)\n  eigenvalues:",
                d->ps.eig_min, d->ps.eig_tol);
        report_eigs(f, d->ps_eig, d->ps.nmechanisms, d->sp->verbose);
    } else
        fputs(" (no mechanism to test)\n", f);
    if (d->have_ss) {
        fprintf(f,
                "Super stable: %s (force density matrix: %zu negative, %zu zero, %zu positive "
                "eigenvalues, tolerance %.3g; affine rank %zu of 4, conic rank %zu of 6; ties %s)\n"
                "  eigenvalues:",
                d->ss.super_stable ? "yes" : "no", d->ss.nneg, d->ss.nzero, d->ss.npos,
                d->ss.eig_tol, d->ss.affine_rank, d->ss.conic_rank,
                d->ss.ties_in_tension ? "in tension" : "not all in tension");
        report_eigs(f, d->ss_eig, c->nnodes, d->sp->verbose);
    } else
        fprintf(f, "Super stability: not decided (%s)\n", d->ss_why);
    fputs("Prestress (member forces, tension positive):\n", f);
    statics_members_report(f, d->sp, tsg_eqmat_lengths(d->e), d->t, NULL);
    return tsg_write_status(f);
}

static tsg_status analyse_members_csv(FILE *f, const void *what)
{
    const analyse_out *d = what;
    return statics_members_csv(f, d->sp, tsg_eqmat_lengths(d->e), d->t, NULL, NULL);
}

static tsg_status analyse_selfstress_csv(FILE *f, const void *what)
{
    const analyse_out *d = what;
    const tsg_eqmat_counts *c = tsg_eqmat_summary(d->e);
    char who[48];
    size_t i, k;
    fputs("member", f);
    for (i = 0; i < c->nselfstress; i++)
        fprintf(f, ",state%zu", i + 1);
    fputc('\n', f);
    for (k = 0; k < c->nmembers; k++) {
        fputs(statics_member(d->sp, k, who, sizeof who), f);
        for (i = 0; i < c->nselfstress; i++)
            tsg_csv_num(f, tsg_eqmat_selfstress(d->e)[i * c->nmembers + k]);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

static tsg_status analyse_mechanisms_csv(FILE *f, const void *what)
{
    const analyse_out *d = what;
    const tsg_eqmat_counts *c = tsg_eqmat_summary(d->e);
    size_t i, k;
    fputs("node,component", f);
    for (i = 0; i < c->nmechanisms; i++)
        fprintf(f, ",mode%zu", i + 1);
    fputc('\n', f);
    for (k = 0; k < 3 * c->nnodes; k++) {
        fprintf(f, "%zu,%c", k / 3 + 1, "xyz"[k % 3]);
        for (i = 0; i < c->nmechanisms; i++)
            tsg_csv_num(f, tsg_eqmat_mechanisms(d->e)[i * 3 * c->nnodes + k]);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

int cmd_analyse(int argc, char **argv)
{
    static const statics_writers w = { analyse_json,
                                       analyse_report,
                                       NULL,
                                       { "-members.csv", "-selfstress.csv", "-mechanisms.csv" },
                                       { analyse_members_csv, analyse_selfstress_csv,
                                         analyse_mechanisms_csv } };
    statics_args a;
    statics_problem sp;
    tsg_eqmat *e = NULL;
    tsg_prestress_spec spec;
    analyse_out d;
    double *target = NULL, *t = NULL;
    char msg[512];
    tsg_status st;
    int rc = statics_args_parse(argc, argv, 0, analyse_usage, &a);
    if (rc >= 0)
        return rc;
    memset(&d, 0, sizeof d);
    rc = statics_load(&a, &sp);
    if (rc >= 0)
        goto out;
    st = tsg_eqmat_analyse(&sp.fw, NULL, &e, msg, sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(&sp, msg, st);
        goto out;
    }
    d.sp = &sp, d.e = e;
    t = malloc((sp.nb + 1) * sizeof *t);
    d.ps_eig = malloc((tsg_eqmat_summary(e)->nmechanisms + 1) * sizeof *d.ps_eig);
    d.ss_eig = malloc((sp.nn + 1) * sizeof *d.ss_eig);
    if (!t || !d.ps_eig || !d.ss_eig) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    if (tsg_eqmat_summary(e)->nselfstress == 0) {
        snprintf(d.prestress_why, sizeof d.prestress_why,
                 "the configuration has no self-stress state");
        snprintf(d.ss_why, sizeof d.ss_why, "no self-stress");
    } else {
        if (sp.in.have_prestress) {
            if ((rc = statics_prestress(&sp, e, &spec, &target)) >= 0)
                goto out;
        } else {
            memset(&spec, 0, sizeof spec);
            spec.kind = TSG_PRESTRESS_LEVEL, spec.state = 0, spec.level = 1;
        }
        st = tsg_prestress_design(e, sp.is_tie, NULL, &spec, NULL, t, NULL, NULL, msg, sizeof msg);
        if (st != TSG_OK) {
            if (sp.in.have_prestress) {
                rc = statics_fail(&sp, msg, st);
                goto out;
            }
            snprintf(d.prestress_why, sizeof d.prestress_why, "state 1 is no prestress: %s", msg);
            snprintf(d.ss_why, sizeof d.ss_why, "no prestress");
        } else {
            d.t = t;
            st = tsg_eqmat_prestress_stability(e, t, NULL, d.ps_eig, &d.ps, msg, sizeof msg);
            if (st != TSG_OK) {
                rc = statics_fail(&sp, msg, st);
                goto out;
            }
            st = tsg_eqmat_super_stability(e, t, sp.is_tie, NULL, d.ss_eig, &d.ss, msg, sizeof msg);
            if (st == TSG_OK)
                d.have_ss = 1;
            else
                snprintf(d.ss_why, sizeof d.ss_why, "%s", msg);
        }
    }
    rc = statics_write(&a, &w, &d, EXIT_CONVERGED);
out:
    free(target);
    free(t);
    free(d.ps_eig);
    free(d.ss_eig);
    tsg_eqmat_free(e);
    statics_free(&sp);
    return rc;
}
