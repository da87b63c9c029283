/* SPDX-License-Identifier: MIT */
/* What the statics commands (analyse, formfind, design, inverse;
   docs/statics.md, "The commands") share (src/cli/cli.h): their options,
   the problem as a framework of nodes and members, the messages that name
   members as the problem does, and the output (files all or none, then
   standard output). */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "io/out.h"

int statics_args_parse(int argc, char **argv, int write_problem, void (*usage)(FILE *),
                       statics_args *a)
{
    static const struct option options[] = { { "json", no_argument, NULL, 'j' },
                                             { "csv", required_argument, NULL, 'c' },
                                             { "write-problem", required_argument, NULL, 'w' },
                                             { "help", no_argument, NULL, 'h' },
                                             { "max-input", required_argument, NULL, 'I' },
                                             { "max-count", required_argument, NULL, 'N' },
                                             { "quiet", no_argument, NULL, 'q' },
                                             { "verbose", no_argument, NULL, 'v' },
                                             { NULL, 0, NULL, 0 } };
    const char *cmd = argv[0];
    int c, rc;
    memset(a, 0, sizeof *a);
    a->cmd = cmd;
    tsg_read_limits_default(&a->limits);
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    while ((c = getopt_long(argc, argv, "-:hqv", options, NULL)) != -1) {
        rc = 0;
        switch (c) {
        case 1:
            if (a->file)
                return usage_error(cmd, "unexpected argument '%s'", optarg);
            a->file = optarg;
            break;
        case 'j': a->json = 1; break;
        case 'q': a->quiet = 1; break;
        case 'v': a->verbose = 1; break;
        case 'I': rc = parse_limit("--max-input", optarg, &a->limits.max_bytes); break;
        case 'N': rc = parse_limit("--max-count", optarg, &a->limits.max_count); break;
        case 'c':
            if (!optarg[0])
                return usage_error(cmd, "--csv: empty prefix");
            a->csv_prefix = optarg;
            break;
        case 'w':
            if (!write_problem)
                return usage_error(cmd, "unknown option '--write-problem'");
            if (!optarg[0])
                return usage_error(cmd, "--write-problem: empty file name");
            a->write_problem = optarg;
            break;
        case 'h': usage(stdout); return EXIT_CONVERGED;
        case ':': return usage_error(cmd, "option '%s' needs a value", argv[optind - 1]);
        default: return usage_error(cmd, "unknown option '%s'", argv[optind - 1]);
        }
        if (rc)
            return rc;
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (a->file)
            return usage_error(cmd, "unexpected argument '%s'", argv[optind]);
        a->file = argv[optind];
    }
    if (!a->file)
        return usage_error(cmd, "no problem file given");
    if (out_is_stdout(a->csv_prefix) && a->json)
        return usage_error(cmd, "--csv - and --json both write to standard output");
    if (a->quiet && a->verbose)
        return usage_error(cmd, "-q and -v: choose one (no report, or the whole report)");
    return -1;
}

static const char *file_name(const char *file)
{
    return strcmp(file, "-") == 0 ? "<stdin>" : file;
}

int statics_load(const statics_args *a, statics_problem *sp)
{
    char msg[640];
    size_t i, j, nodes[2];
    tsg_status st;
    int rc;
    memset(sp, 0, sizeof *sp);
    sp->file = file_name(a->file);
    rc = read_input(a->file, a->limits.max_bytes, &sp->text, &sp->len);
    if (rc < 0)
        rc = parse_problem(a->file, sp->text, sp->len, &a->limits, &sp->p);
    if (rc >= 0)
        return rc;
    sp->m = tsg_problem_model_const(sp->p);
    if (!tsg_model_is_general(sp->m) && a->thesis_ok) {
        /* the thesis format: its statics keys only (no framework) */
        sp->thesis = 1;
        sp->verbose = a->verbose;
        st = tsg_statics_input_read(sp->text, sp->len, file_name(a->file), sp->m, &sp->in, msg,
                                    sizeof msg);
        if (st != TSG_OK) {
            error("%s", msg[0] ? msg : tsg_strerror(st));
            return st == TSG_EPARSE ? EXIT_PROBLEM : exit_code(st);
        }
        return -1;
    }
    if (!tsg_model_is_general(sp->m)) {
        error("%s: %s reads the node format (a file with top-level \"nodes\", "
              "docs/problem-format.md), not the thesis format",
              file_name(a->file), a->cmd);
        return EXIT_PROBLEM;
    }
    st = tsg_statics_input_read(sp->text, sp->len, file_name(a->file), sp->m, &sp->in, msg,
                                sizeof msg);
    if (st != TSG_OK) {
        error("%s", msg[0] ? msg : tsg_strerror(st));
        return st == TSG_EPARSE ? EXIT_PROBLEM : exit_code(st);
    }
    sp->verbose = a->verbose;
    sp->nn = tsg_model_nnodes(sp->m);
    sp->nbars = tsg_model_nbars(sp->m);
    sp->ns = tsg_model_nstruts(sp->m) + sp->nbars;
    sp->nt = tsg_model_nties(sp->m);
    sp->nb = sp->ns + sp->nt;
    sp->xyz = malloc(3 * sp->nn * sizeof *sp->xyz);
    sp->fixed = calloc(3 * sp->nn, 1);
    sp->ends = malloc((2 * sp->nb + 1) * sizeof *sp->ends);
    sp->is_tie = calloc(sp->nb + 1, 1);
    sp->k = malloc((sp->nb + 1) * sizeof *sp->k);
    sp->w0 = malloc((sp->nb + 1) * sizeof *sp->w0);
    sp->rigid = malloc((sp->ns + 1) * sizeof *sp->rigid);
    if (!sp->xyz || !sp->fixed || !sp->ends || !sp->is_tie || !sp->k || !sp->w0 || !sp->rigid) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = 0; i < sp->nn; i++) {
        const unsigned s = tsg_model_supported(sp->m, i);
        memcpy(sp->xyz + 3 * i, tsg_model_node(sp->m, i), 3 * sizeof *sp->xyz);
        for (j = 0; j < 3; j++)
            sp->fixed[3 * i + j] = (s >> j) & 1u;
    }
    /* the struts in the file's order, rigid and elastic (their shared
       numbering, tsg_model_strut_place and tsg_model_bar_place) */
    for (j = 0; j < sp->ns - sp->nbars; j++) {
        const size_t at = tsg_model_strut_place(sp->m, j);
        tsg_model_strut_nodes(sp->m, j, nodes);
        sp->ends[2 * at] = nodes[0], sp->ends[2 * at + 1] = nodes[1];
        sp->k[at] = INFINITY;
        sp->w0[at] = NAN;
        sp->rigid[at] = j;
    }
    for (j = 0; j < sp->nbars; j++) {
        const size_t at = tsg_model_bar_place(sp->m, j);
        tsg_model_bar(sp->m, j, nodes, &sp->k[at], &sp->w0[at]);
        sp->ends[2 * at] = nodes[0], sp->ends[2 * at + 1] = nodes[1];
        sp->rigid[at] = (size_t)-1;
    }
    for (i = 0; i < sp->nt; i++) {
        tsg_model_tie_nodes(sp->m, i, nodes);
        sp->ends[2 * (sp->ns + i)] = nodes[0], sp->ends[2 * (sp->ns + i) + 1] = nodes[1];
        sp->is_tie[sp->ns + i] = 1;
        sp->k[sp->ns + i] = tsg_model_tie(sp->m, i)->k;
        sp->w0[sp->ns + i] = tsg_model_tie(sp->m, i)->free_length;
    }
    sp->fw.nnodes = sp->nn;
    sp->fw.xyz = sp->xyz;
    sp->fw.nmembers = sp->nb;
    sp->fw.ends = sp->ends;
    sp->fw.fixed = sp->fixed;
    return -1;
}

void statics_loads(const statics_problem *sp, double *f)
{
    const double w = tsg_model_gravity(sp->m);
    size_t i, c, node;
    double force[3];
    memset(f, 0, 3 * sp->nn * sizeof *f);
    for (i = 0; i < tsg_model_nnode_loads(sp->m); i++) {
        tsg_model_node_load(sp->m, i, &node, force);
        for (c = 0; c < 3; c++)
            f[3 * node + c] += force[c];
    }
    /* a strut's weight: half at each of its nodes (statically the same as
       at its middle, docs/problem-format.md) */
    for (i = 0; w > 0 && i < sp->ns; i++) {
        f[3 * sp->ends[2 * i] + 2] -= w / 2;
        f[3 * sp->ends[2 * i + 1] + 2] -= w / 2;
    }
}

void statics_free(statics_problem *sp)
{
    free(sp->text);
    tsg_problem_free(sp->p);
    tsg_statics_input_free(&sp->in);
    free(sp->xyz);
    free(sp->fixed);
    free(sp->ends);
    free(sp->is_tie);
    free(sp->k);
    free(sp->w0);
    free(sp->rigid);
    memset(sp, 0, sizeof *sp);
}

const char *statics_member(const statics_problem *sp, size_t k, char *buf, size_t len)
{
    if (k < sp->ns)
        snprintf(buf, len, "strut %zu", k + 1);
    else
        snprintf(buf, len, "tie %s", tsg_model_tie(sp->m, k - sp->ns)->name);
    return buf;
}

int statics_fail(const statics_problem *sp, const char *msg, tsg_status st)
{
    char out[640], who[48];
    const char *at = strstr(msg, "(member ");
    size_t k;
    int used = 0;
    if (at && sscanf(at, "(member %zu%n", &k, &used) == 1 && k >= 1 && k <= sp->nb)
        snprintf(out, sizeof out, "%.*s(%s%s", (int)(at - msg), msg,
                 statics_member(sp, k - 1, who, sizeof who), at + used);
    else
        snprintf(out, sizeof out, "%s", msg[0] ? msg : tsg_strerror(st));
    error("%s: %s", sp->file, out);
    return exit_code(st);
}

int statics_check_lengths(const statics_problem *sp)
{
    tsg_inverse_options o;
    size_t j, c;
    tsg_inverse_options_default(&o);
    for (j = 0; j < sp->ns; j++) {
        const double *a = sp->xyz + 3 * sp->ends[2 * j], *b = sp->xyz + 3 * sp->ends[2 * j + 1];
        double d2 = 0, dist, L;
        if (sp->rigid[j] == (size_t)-1)
            continue; /* elastic: its length is the nodes' distance */
        L = tsg_model_length(sp->m, sp->rigid[j]);
        for (c = 0; c < 3; c++)
            d2 += (b[c] - a[c]) * (b[c] - a[c]);
        dist = sqrt(d2);
        if (fabs(dist - L) > o.length_rtol * L) {
            error("%s: struts[%zu]: wanted positions violate a strut length: its nodes %zu and "
                  "%zu are %.9g apart, its \"length\" is %.9g (they must agree to %g of it)",
                  sp->file, j, sp->ends[2 * j] + 1, sp->ends[2 * j + 1] + 1, dist, L,
                  o.length_rtol);
            return EXIT_PROBLEM;
        }
    }
    return -1;
}

int statics_write(const statics_args *a, const statics_writers *w, const void *what, int rc_done)
{
    out_set set;
    size_t k;
    tsg_status ws;
    int rc;
    out_init(&set);
    for (k = 0; a->csv_prefix && !out_is_stdout(a->csv_prefix) && k < 3 && w->csv[k]; k++)
        out_write(&set, a->csv_prefix, w->csv_suffix[k], w->csv[k], what);
    if (a->write_problem && w->problem)
        out_write(&set, a->write_problem, NULL, w->problem, what);
    rc = out_commit(&set);
    if (rc >= 0)
        return rc;
    if (out_is_stdout(a->csv_prefix)) {
        /* --csv -: the tables in turn, each after a line with its name,
           instead of the report (as solve writes them) */
        for (k = 0; k < 3 && w->csv[k]; k++)
            if ((rc = out_table_stdout(stdout, w->csv_suffix[k] + 1, w->csv[k], what)) >= 0)
                return rc;
        return rc_done;
    }
    if (a->quiet && !a->json)
        return rc_done;
    ws = a->json ? w->json(stdout, what) : w->report(stdout, what);
    if (ws != TSG_OK && ws != TSG_EIO) {
        error("cannot write the output: %s", tsg_strerror(ws));
        return exit_write_failed(ws);
    }
    rc = out_flushed(stdout);
    return rc >= 0 ? rc : rc_done;
}

void statics_json_head(FILE *f, const statics_problem *sp, const char *command)
{
    fputs("{\n  \"command\": ", f);
    tsg_json_str(f, command);
    fputs(",\n  \"problem\": ", f);
    tsg_json_str(f, sp->file);
    fputs(",\n  \"units\": ", f);
    tsg_json_units(f, sp->p);
    fprintf(f, ",\n  \"nnodes\": %zu,\n  \"nstruts\": %zu,\n  \"nties\": %zu", sp->nn, sp->ns,
            sp->nt);
}

void statics_json_members(FILE *f, const statics_problem *sp, const double *force,
                          const double *free_length)
{
    char who[48];
    size_t k;
    fputs(",\n  \"members\": [", f);
    for (k = 0; k < sp->nb; k++) {
        fputs(k ? ",\n    {\"member\": " : "\n    {\"member\": ", f);
        tsg_json_str(f, statics_member(sp, k, who, sizeof who));
        fprintf(f, ", \"kind\": \"%s\", \"nodes\": [%zu, %zu]", sp->is_tie[k] ? "tie" : "strut",
                sp->ends[2 * k] + 1, sp->ends[2 * k + 1] + 1);
        if (force) {
            fputs(", \"force\": ", f);
            tsg_json_num(f, force[k]);
        }
        if (!sp->is_tie[k] && isfinite(sp->k[k]))
            fputs(", \"elastic\": true", f);
        if (free_length && isfinite(sp->k[k])) {
            fputs(", \"free_length\": ", f);
            tsg_json_num(f, free_length[k]);
        }
        fputc('}', f);
    }
    fputs("\n  ]", f);
}

tsg_status statics_members_csv(FILE *f, const statics_problem *sp, const double *length,
                               const double *force, const double *free_length, const double *q)
{
    static const tsg_csv_column cols[] = {
        { "member", TSG_DIM_NONE },        { "kind", TSG_DIM_NONE },
        { "node1", TSG_DIM_NONE },         { "node2", TSG_DIM_NONE },
        { "length", TSG_DIM_LENGTH },      { "force", TSG_DIM_FORCE },
        { "free_length", TSG_DIM_LENGTH }, { "force_density", TSG_DIM_NONE }
    };
    char who[48];
    size_t k;
    tsg_csv_header(f, sp->p, cols, sizeof cols / sizeof cols[0]);
    for (k = 0; k < sp->nb; k++) {
        fputs(statics_member(sp, k, who, sizeof who), f);
        fprintf(f, ",%s,%zu,%zu", sp->is_tie[k] ? "tie" : "strut", sp->ends[2 * k] + 1,
                sp->ends[2 * k + 1] + 1);
        tsg_csv_num(f, length ? length[k] : NAN);
        tsg_csv_num(f, force ? force[k] : NAN);
        tsg_csv_num(f, free_length && isfinite(sp->k[k]) ? free_length[k] : NAN);
        tsg_csv_num(f, q ? q[k] : NAN);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

void statics_members_report(FILE *f, const statics_problem *sp, const double *length,
                            const double *force, const double *free_length)
{
    char who[48], nodes[32];
    size_t k;
    const int density = sp->verbose && force;
    fprintf(f, "  %-14s %-9s %14s", "member", "nodes", "length");
    if (force)
        fprintf(f, " %14s", "force");
    if (density)
        fprintf(f, " %14s", "force density");
    if (free_length)
        fprintf(f, " %14s", "free length");
    fputc('\n', f);
    for (k = 0; k < sp->nb; k++) {
        snprintf(nodes, sizeof nodes, "%zu-%zu", sp->ends[2 * k] + 1, sp->ends[2 * k + 1] + 1);
        fprintf(f, "  %-14s %-9s %14.9g", statics_member(sp, k, who, sizeof who), nodes, length[k]);
        if (force)
            fprintf(f, " %14.9g", force[k]);
        if (density)
            fprintf(f, " %14.9g", force[k] / length[k]);
        if (free_length && isfinite(sp->k[k]))
            fprintf(f, " %14.9g", free_length[k]);
        fputc('\n', f);
    }
}

void statics_json_counts(FILE *f, const tsg_eqmat_counts *c)
{
    fprintf(f,
            ",\n  \"counts\": {\"nodes\": %zu, \"members\": %zu, \"supported\": %zu, "
            "\"free\": %zu, \"rank\": %zu, \"selfstress\": %zu, \"mechanisms\": %zu, "
            "\"rigid\": %zu, \"maxwell\": %ld, \"sigma_max\": ",
            c->nnodes, c->nmembers, c->nsupported, c->nfree, c->rank, c->nselfstress,
            c->nmechanisms, c->nrigid, c->maxwell);
    tsg_json_num(f, c->sigma_max);
    fputs(", \"rank_tol\": ", f);
    tsg_json_num(f, c->rank_tol);
    fputs(", \"sigma_min_nonzero\": ", f);
    tsg_json_num(f, c->sigma_min_nonzero);
    fputs(", \"sigma_max_zero\": ", f);
    tsg_json_num(f, c->sigma_max_zero);
    fputs(", \"rigid_residual\": ", f);
    tsg_json_num(f, c->rigid_residual);
    fputc('}', f);
}

void statics_report_counts(FILE *f, const tsg_eqmat_counts *c)
{
    fprintf(f,
            "Equilibrium matrix: %zu free components x %zu members (j = %zu nodes, c = %zu "
            "supported)\n"
            "  rank %zu; self-stress states s = %zu; mechanisms m = %zu; rigid motions r = %zu\n"
            "  Maxwell-Calladine: b - 3j + c + r = %ld = s - m (%s)\n"
            "  singular values: largest %.6g, least nonzero %.6g, largest zero %.3g (tolerance "
            "%.3g)\n",
            c->nfree, c->nmembers, c->nnodes, c->nsupported, c->rank, c->nselfstress,
            c->nmechanisms, c->nrigid, c->maxwell,
            c->maxwell == (long)c->nselfstress - (long)c->nmechanisms ? "holds" : "FAILS",
            c->sigma_max, c->sigma_min_nonzero, c->sigma_max_zero, c->rank_tol);
}

tsg_status statics_vectors_csv(FILE *f, const statics_problem *sp, const char *const names[3],
                               tsg_dim dim, size_t n, const size_t *node, const double *v)
{
    const tsg_csv_column cols[4] = {
        { "node", TSG_DIM_NONE }, { names[0], dim }, { names[1], dim }, { names[2], dim }
    };
    size_t i;
    tsg_csv_header(f, sp->p, cols, 4);
    for (i = 0; i < n; i++) {
        fprintf(f, "%zu", (node ? node[i] : i) + 1);
        tsg_csv_nums(f, v + 3 * i, 3);
        fputc('\n', f);
    }
    return tsg_write_status(f);
}

void statics_vectors_report(FILE *f, size_t n, const size_t *node, const double *v)
{
    size_t i;
    for (i = 0; i < n; i++)
        fprintf(f, "  node %-4zu %16.9g %16.9g %16.9g\n", (node ? node[i] : i) + 1, v[3 * i],
                v[3 * i + 1], v[3 * i + 2]);
}
