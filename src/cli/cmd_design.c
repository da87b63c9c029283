/* SPDX-License-Identifier: MIT */
/* tensegrity design PROBLEM.json (docs/statics.md, "The commands"): the
   prestress design of a geometry.  The problem's nodes are the wanted
   geometry and its "prestress" the wanted prestress (a level of one
   self-stress state, a combination of them, or tie tensions to match in
   least squares); the ties' free lengths that make the geometry the
   equilibrium with that prestress and no load come from
   tsg_prestress_design (w0 = L - t / k), and --write-problem writes the
   problem with them, which solve holds at the geometry. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"

static void design_usage(FILE *out)
{
    fputs("Usage: tensegrity design PROBLEM.json [--json] [--csv PREFIX]\n"
          "                         [--write-problem FILE] [-q | -v] [--max-input BYTES]\n"
          "                         [--max-count N] [--] PROBLEM.json\n"
          "\n"
          "Prestress design (docs/statics.md): the ties' free lengths that make the\n"
          "problem's nodes the equilibrium with no load and the wanted prestress of its\n"
          "\"prestress\" (docs/problem-format.md): {\"level\": T, \"state\": k} (state k\n"
          "scaled to a largest tie tension T), {\"combination\": [c1, ...]} or\n"
          "{\"tensions\": {\"T1\": t1, ...}} (the self-stress nearest those tensions).\n"
          "The problem must be in the node format.  Elastic struts (with \"k\" and\n"
          "\"free_length\") get the free lengths that give them their designed forces.\n"
          "\n"
          "Options:\n"
          "  --json                write the design as JSON instead of the report\n"
          "  --csv PREFIX          also write PREFIX-members.csv\n"
          "                        ('-': the tables on standard output, instead\n"
          "                        of the report)\n"
          "  --write-problem FILE  write the problem with the designed free lengths\n"
          "                        (solve reads it and stays at the geometry)\n"
          "  -q, --quiet           no report on standard output\n"
          "  -v, --verbose         the whole report (the members' force densities too)\n"
          "  --max-input BYTES     read at most BYTES of the file (default 64M)\n"
          "  --max-count N         accept counts in the file up to N (default 1000000)\n"
          "  -h, --help            print this help and exit\n"
          "  --                    end of the options\n"
          "\n"
          "Exit status:\n"
          "  0  the design is written\n"
          "  1  the designed forces do not balance to the tolerance (not written)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file, or a prestress it cannot have (no self-stress, a tie\n"
          "     that would be compressed, a free length that would not be positive,\n"
          "     wanted positions that violate a strut length)\n"
          "  4  out of memory or internal error\n",
          out);
}

int statics_prestress(const statics_problem *sp, const tsg_eqmat *e, tsg_prestress_spec *spec,
                      double **target)
{
    const tsg_statics_input *in = &sp->in;
    const size_t s = tsg_eqmat_summary(e)->nselfstress;
    size_t k;
    memset(spec, 0, sizeof *spec);
    *target = NULL;
    if (!in->have_prestress) {
        error("%s: prestress: missing: give the wanted prestress (\"level\", \"combination\" or "
              "\"tensions\", docs/problem-format.md)",
              sp->file);
        return EXIT_PROBLEM;
    }
    spec->kind = in->kind;
    if (s == 0) {
        error("%s: prestress: the configuration has no self-stress state: no prestress can hold "
              "it without load",
              sp->file);
        return EXIT_PROBLEM;
    }
    if (in->kind == TSG_PRESTRESS_LEVEL) {
        if (in->state >= s) {
            error("%s: prestress.state: state %zu does not exist (the configuration has %zu "
                  "self-stress state%s)",
                  sp->file, in->state + 1, s, s == 1 ? "" : "s");
            return EXIT_PROBLEM;
        }
        spec->state = in->state;
        spec->level = in->level;
    } else if (in->kind == TSG_PRESTRESS_COMBINATION) {
        if (in->ncoef != s) {
            error("%s: prestress.combination: expected %zu coefficient%s (one per self-stress "
                  "state), got %zu",
                  sp->file, s, s == 1 ? "" : "s", in->ncoef);
            return EXIT_PROBLEM;
        }
        spec->coef = in->coef;
    } else {
        double *t = malloc((sp->nb + 1) * sizeof *t);
        if (!t) {
            error("%s", tsg_strerror(TSG_ENOMEM));
            return EXIT_INTERNAL;
        }
        for (k = 0; k < sp->nb; k++)
            t[k] = k < sp->ns ? NAN : in->tension[k - sp->ns];
        spec->target = t;
        *target = t;
    }
    return -1;
}

typedef struct {
    const statics_problem *sp;
    const tsg_eqmat *e;
    const tsg_prestress_spec *spec;
    const double *t, *w0;
    tsg_prestress_info info;
} design_out;

static const char *spec_text(const tsg_prestress_spec *spec, char *buf, size_t len)
{
    if (spec->kind == TSG_PRESTRESS_LEVEL)
        snprintf(buf, len, "state %zu scaled to a largest tie tension of %.9g", spec->state + 1,
                 spec->level);
    else if (spec->kind == TSG_PRESTRESS_COMBINATION)
        snprintf(buf, len, "a combination of the self-stress states");
    else
        snprintf(buf, len, "the self-stress nearest the wanted tie tensions (least squares)");
    return buf;
}

static tsg_status design_json(FILE *f, const void *what)
{
    const design_out *d = what;
    char text[160];
    statics_json_head(f, d->sp, "design");
    statics_json_counts(f, tsg_eqmat_summary(d->e));
    fputs(",\n  \"prestress\": ", f);
    tsg_json_str(f, spec_text(d->spec, text, sizeof text));
    fputs(",\n  \"imbalance\": ", f);
    tsg_json_num(f, d->info.imbalance);
    fputs(",\n  \"max_tension\": ", f);
    tsg_json_num(f, d->info.max_tension);
    fputs(",\n  \"match_residual\": ", f);
    tsg_json_num(f, d->info.match_residual);
    statics_json_members(f, d->sp, d->t, d->w0);
    fputs("\n}\n", f);
    return tsg_write_status(f);
}

static tsg_status design_report(FILE *f, const void *what)
{
    const design_out *d = what;
    char text[160];
    fprintf(f, "tensegrity design: %s\n", d->sp->file);
    statics_report_counts(f, tsg_eqmat_summary(d->e));
    fprintf(f, "Prestress: %s\n", spec_text(d->spec, text, sizeof text));
    if (d->spec->kind == TSG_PRESTRESS_MATCH)
        fprintf(f, "  RMS misfit to the wanted tensions %.6g\n", d->info.match_residual);
    fprintf(f,
            "  largest tie tension %.9g; nodal imbalance %.3g of the largest force\n"
            "Free lengths that hold the geometry with no load (w0 = L - t / k; %s):\n",
            d->info.max_tension, d->info.imbalance,
            d->sp->nbars ? "elastic struts too, rigid ones none" : "struts rigid");
    statics_members_report(f, d->sp, tsg_eqmat_lengths(d->e), d->t, d->w0);
    return tsg_write_status(f);
}

static tsg_status design_csv(FILE *f, const void *what)
{
    const design_out *d = what;
    return statics_members_csv(f, d->sp, tsg_eqmat_lengths(d->e), d->t, d->w0, NULL);
}

static tsg_status design_problem(FILE *f, const void *what)
{
    const design_out *d = what;
    tsg_problem_edit ed;
    double *w = malloc((d->sp->nt + 1) * sizeof *w);
    tsg_status st;
    size_t i;
    if (!w)
        return TSG_ENOMEM;
    for (i = 0; i < d->sp->nt; i++)
        w[i] = d->w0[d->sp->ns + i];
    memset(&ed, 0, sizeof ed);
    ed.free_length = w;
    ed.strut_free_length = d->sp->nbars ? d->w0 : NULL;
    st = tsg_write_problem_edited(f, d->sp->text, d->sp->len, &ed);
    free(w);
    return st;
}

int cmd_design(int argc, char **argv)
{
    static const statics_writers w = {
        design_json, design_report, design_problem, { "-members.csv" }, { design_csv }
    };
    statics_args a;
    statics_problem sp;
    tsg_eqmat *e = NULL;
    tsg_prestress_spec spec;
    design_out d;
    double *target = NULL, *t = NULL, *w0 = NULL;
    char msg[512];
    tsg_status st;
    int rc = statics_args_parse(argc, argv, 1, design_usage, &a);
    if (rc >= 0)
        return rc;
    rc = statics_load(&a, &sp);
    if (rc < 0)
        rc = statics_check_lengths(&sp);
    if (rc >= 0)
        goto out;
    st = tsg_eqmat_analyse(&sp.fw, NULL, &e, msg, sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(&sp, msg, st);
        goto out;
    }
    if ((rc = statics_prestress(&sp, e, &spec, &target)) >= 0)
        goto out;
    t = malloc((sp.nb + 1) * sizeof *t);
    w0 = malloc((sp.nb + 1) * sizeof *w0);
    if (!t || !w0) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    memset(&d, 0, sizeof d);
    st = tsg_prestress_design(e, sp.is_tie, sp.k, &spec, NULL, t, w0, &d.info, msg, sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(&sp, msg, st);
        goto out;
    }
    d.sp = &sp, d.e = e, d.spec = &spec, d.t = t, d.w0 = w0;
    rc = statics_write(&a, &w, &d, EXIT_CONVERGED);
out:
    free(target);
    free(t);
    free(w0);
    tsg_eqmat_free(e);
    statics_free(&sp);
    return rc;
}
