/* SPDX-License-Identifier: MIT */
/* tensegrity inverse PROBLEM.json (docs/statics.md, "The commands"): the
   inverse analysis of the thesis' future work on a structure of nodes.  The
   problem's nodes are the wanted configuration, its "inverse" the loads
   that may act (a node and a direction, or a node and any direction), its
   "loads" those that act anyway; the ties pull as their laws say at the
   wanted lengths, the rigid struts carry what they must.  The loads found
   (tsg_inverse_node_loads: exact when they exist, else least squares with
   the residual reported, the smallest among many) and, with
   --write-problem, the problem with them added, which solve holds at the
   wanted configuration. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"

static void inverse_usage(FILE *out)
{
    fputs("Usage: tensegrity inverse PROBLEM.json [--json] [--csv PREFIX]\n"
          "                          [--write-problem FILE] [-q | -v] [--max-input BYTES]\n"
          "                          [--max-count N] [--] PROBLEM.json\n"
          "\n"
          "Inverse analysis (docs/statics.md): the loads that make the problem's nodes\n"
          "(the wanted configuration, node format) an equilibrium.  \"inverse\": {\"loads\":\n"
          "[{\"node\": i, \"direction\": [dx, dy, dz]}, {\"node\": j}, ...]} says which loads\n"
          "may act (along a direction, or of any direction); the problem's \"loads\" act\n"
          "anyway.  The ties pull k (L - w0) at the wanted lengths, the struts (rigid)\n"
          "carry what they must.  Exact when such loads exist, else the least-squares\n"
          "ones with the residual reported; the smallest among many.\n"
          "\n"
          "Actuation: \"inverse\": {\"actuate\": {\"ties\": [\"T1\", 3, ...]}} gives the free\n"
          "lengths of the chosen ties (names, or numbers from 1) that hold the wanted\n"
          "configuration under the problem's loads, and the sensitivity of the shape to\n"
          "each.  Node format: the nodes are wanted (the balance is linear; exact, or\n"
          "least squares).  Thesis format: \"targets\": [{\"strut\": j, \"end\": \"top\",\n"
          "\"at\": [x, y, z]}, ...] are wanted; Newton on the free lengths from the\n"
          "problem's solved final state.  CSV: PREFIX-free_lengths.csv,\n"
          "PREFIX-sensitivity.csv (and PREFIX-members.csv for nodes).\n"
          "\n"
          "Options:\n"
          "  --json                write the result as JSON instead of the report\n"
          "  --csv PREFIX          also write PREFIX-loads.csv and PREFIX-members.csv\n"
          "                        ('-': the tables on standard output, instead\n"
          "                        of the report)\n"
          "  --write-problem FILE  write the problem with the loads found added, in one\n"
          "                        step (solve reads it and stays at the configuration)\n"
          "  -q, --quiet           no report on standard output\n"
          "  -v, --verbose         the whole report (the members' force densities too)\n"
          "  --max-input BYTES     read at most BYTES of the file (default 64M)\n"
          "  --max-count N         accept counts in the file up to N (default 1000000)\n"
          "  -h, --help            print this help and exit\n"
          "  --                    end of the options\n"
          "\n"
          "Exit status:\n"
          "  0  the loads (free lengths) found make the configuration an equilibrium\n"
          "  1  none in the slots (of the chosen ties) do: the least-squares ones are\n"
          "     written, with the residual or the distance reached (or the SVD, the\n"
          "     Newton iteration or the problem's own load path did not converge)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file (no allowed load, wanted positions that violate a strut\n"
          "     length, a chosen tie that does not exist, no tie chosen, a negative free\n"
          "     length)\n"
          "  4  out of memory or internal error\n",
          out);
}

typedef struct {
    const statics_problem *sp;
    const tsg_eqmat *e;
    const double *x; /* the slots' unknowns */
    double *load;    /* nslots x 3: each slot's force */
    size_t *node;    /* nslots: each slot's node */
    const double *t; /* member forces */
    tsg_inverse_info info;
} inverse_out;

static tsg_status inverse_json(FILE *f, const void *what)
{
    const inverse_out *d = what;
    const tsg_statics_input *in = &d->sp->in;
    size_t i;
    statics_json_head(f, d->sp, "inverse");
    fprintf(f,
            ",\n  \"unknowns\": %zu, \"equations\": %zu, \"rank\": %zu, \"nnull\": %zu,\n"
            "  \"exact\": %s, \"residual_max\": ",
            d->info.nunknowns, d->info.nequations, d->info.rank, d->info.nnull,
            d->info.exact ? "true" : "false");
    tsg_json_num(f, d->info.residual_max);
    fputs(", \"residual_rel\": ", f);
    tsg_json_num(f, d->info.residual_rel);
    fputs(", \"residual_rel_before\": ", f);
    tsg_json_num(f, d->info.residual_rel_before);
    fputs(",\n  \"loads\": [", f);
    for (i = 0; i < in->nslots; i++) {
        fprintf(f, "%s\n    {\"node\": %zu, \"force\": ", i ? "," : "", in->slots[i].node + 1);
        tsg_json_nums(f, d->load + 3 * i, 3);
        fputc('}', f);
    }
    fputs("\n  ]", f);
    statics_json_members(f, d->sp, d->t, NULL);
    fputs("\n}\n", f);
    return tsg_write_status(f);
}

static tsg_status inverse_report(FILE *f, const void *what)
{
    const inverse_out *d = what;
    const tsg_statics_input *in = &d->sp->in;
    fprintf(f, "tensegrity inverse: %s\n", d->sp->file);
    fprintf(f,
            "%zu unknowns (strut forces and loads) on %zu equations, rank %zu, %zu combinations "
            "that do nothing\n",
            d->info.nunknowns, d->info.nequations, d->info.rank, d->info.nnull);
    if (d->info.exact)
        fprintf(f,
                "Exact: the configuration is an equilibrium with these loads (residual %.3g "
                "of the largest force)\n",
                d->info.residual_rel);
    else
        fprintf(f,
                "NOT exact: no loads in these slots make the configuration an equilibrium; the "
                "least-squares ones leave a residual of %.6g (%.3g of the largest force; %.3g "
                "with no load in the slots)\n",
                d->info.residual_max, d->info.residual_rel, d->info.residual_rel_before);
    fputs("Loads found:\n", f);
    statics_vectors_report(f, in->nslots, d->node, d->load);
    fputs("Member forces (tension positive):\n", f);
    statics_members_report(f, d->sp, tsg_eqmat_lengths(d->e), d->t, NULL);
    return tsg_write_status(f);
}

static tsg_status inverse_loads_csv(FILE *f, const void *what)
{
    static const char *const names[3] = { "fx", "fy", "fz" };
    const inverse_out *d = what;
    return statics_vectors_csv(f, d->sp, names, TSG_DIM_FORCE, d->sp->in.nslots, d->node, d->load);
}

static tsg_status inverse_members_csv(FILE *f, const void *what)
{
    const inverse_out *d = what;
    return statics_members_csv(f, d->sp, tsg_eqmat_lengths(d->e), d->t, NULL, NULL);
}

static tsg_status inverse_problem(FILE *f, const void *what)
{
    const inverse_out *d = what;
    const statics_problem *sp = d->sp;
    const size_t nl = tsg_model_nnode_loads(sp->m), n = nl + sp->in.nslots;
    size_t *node = malloc((n + 1) * sizeof *node), i;
    double *force = malloc((3 * n + 1) * sizeof *force);
    tsg_problem_edit ed;
    tsg_status st = TSG_ENOMEM;
    if (node && force) {
        for (i = 0; i < nl; i++)
            tsg_model_node_load(sp->m, i, &node[i], force + 3 * i);
        for (i = 0; i < sp->in.nslots; i++) {
            node[nl + i] = sp->in.slots[i].node;
            memcpy(force + 3 * (nl + i), d->load + 3 * i, 3 * sizeof *force);
        }
        memset(&ed, 0, sizeof ed);
        ed.replace_loads = 1, ed.nloads = n, ed.load_node = node, ed.load_force = force;
        ed.steps = 1;
        st = tsg_write_problem_edited(f, sp->text, sp->len, &ed);
    }
    free(node);
    free(force);
    return st;
}

int cmd_inverse(int argc, char **argv)
{
    static const statics_writers w = { inverse_json,
                                       inverse_report,
                                       inverse_problem,
                                       { "-loads.csv", "-members.csv" },
                                       { inverse_loads_csv, inverse_members_csv } };
    statics_args a;
    statics_problem sp;
    tsg_eqmat *e = NULL;
    inverse_out d;
    double *tg = NULL, *fb = NULL, *x = NULL, *t = NULL;
    char msg[512];
    size_t i, k, c;
    tsg_status st;
    int rc = statics_args_parse(argc, argv, 1, inverse_usage, &a);
    if (rc >= 0)
        return rc;
    memset(&d, 0, sizeof d);
    a.thesis_ok = 1;
    rc = statics_load(&a, &sp);
    if (rc < 0 && sp.thesis) {
        if (sp.in.have_actuate)
            rc = actuate_thesis(&a, &sp);
        else {
            error("%s: inverse: the thesis format takes \"inverse\": {\"actuate\": {\"ties\": "
                  "[...], \"targets\": [...]}} (the loads that hold a configuration are for the "
                  "node format, docs/statics.md)",
                  sp.file);
            rc = EXIT_PROBLEM;
        }
        goto out;
    }
    if (rc < 0)
        rc = statics_check_lengths(&sp);
    if (rc >= 0)
        goto out;
    if (sp.in.have_actuate) {
        rc = actuate_nodes(&a, &sp);
        goto out;
    }
    if (!sp.in.have_inverse) {
        error("%s: inverse: missing: no allowed load; give the loads that may act, "
              "\"inverse\": {\"loads\": [{\"node\": i}, ...]} (docs/problem-format.md)",
              sp.file);
        rc = EXIT_PROBLEM;
        goto out;
    }
    st = tsg_eqmat_analyse(&sp.fw, NULL, &e, msg, sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(&sp, msg, st);
        goto out;
    }
    tg = malloc((sp.nb + 1) * sizeof *tg);
    fb = calloc(3 * sp.nn, sizeof *fb);
    x = malloc((3 * sp.in.nslots + 1) * sizeof *x);
    t = malloc((sp.nb + 1) * sizeof *t);
    d.load = calloc(3 * sp.in.nslots + 1, sizeof *d.load);
    d.node = malloc((sp.in.nslots + 1) * sizeof *d.node);
    if (!tg || !fb || !x || !t || !d.load || !d.node) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        rc = EXIT_INTERNAL;
        goto out;
    }
    for (k = 0; k < sp.nb; k++) /* elastic struts: k (L - w0), tension or compression */
        tg[k] = k >= sp.ns
                    ? tsg_tie_tension(tsg_model_tie(sp.m, k - sp.ns), tsg_eqmat_lengths(e)[k])
                : isfinite(sp.k[k]) ? sp.k[k] * (tsg_eqmat_lengths(e)[k] - sp.w0[k])
                                    : NAN;
    statics_loads(&sp, fb);
    st = tsg_inverse_node_loads(e, tg, sp.in.nslots, sp.in.slots, fb, NULL, x, t, &d.info, msg,
                                sizeof msg);
    if (st != TSG_OK) {
        rc = statics_fail(&sp, msg, st);
        goto out;
    }
    for (i = 0, k = 0; i < sp.in.nslots; i++) {
        const double *dv = sp.in.slots[i].dir;
        d.node[i] = sp.in.slots[i].node;
        const double n = sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
        for (c = 0; c < 3; c++)
            d.load[3 * i + c] = (n > 0 ? x[k] * dv[c] / n : x[k + c]) + 0.0; /* no -0 */
        k += n > 0 ? 1 : 3;
    }
    d.sp = &sp, d.e = e, d.x = x, d.t = t;
    rc = statics_write(&a, &w, &d, d.info.exact ? EXIT_CONVERGED : EXIT_NOCONV);
out:
    free(tg);
    free(fb);
    free(x);
    free(t);
    free(d.load);
    free(d.node);
    tsg_eqmat_free(e);
    statics_free(&sp);
    return rc;
}
