/* SPDX-License-Identifier: MIT */
/* The primitives of every writer (src/io/out.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/out.h"

/* ------------------------------------------------------------------ JSON */

void tsg_json_num(FILE *out, double x)
{
    if (isfinite(x))
        fprintf(out, "%.17g", x + 0.0); /* + 0.0 turns -0 into 0 */
    else
        fputs("null", out);
}

void tsg_json_nums(FILE *out, const double *x, size_t n)
{
    size_t i;
    fputc('[', out);
    for (i = 0; i < n; i++) {
        if (i)
            fputs(", ", out);
        tsg_json_num(out, x[i]);
    }
    fputc(']', out);
}

void tsg_json_str(FILE *out, const char *s)
{
    if (!s) {
        fputs("null", out);
        return;
    }
    fputc('"', out);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        switch (c) {
        case '"': fputs("\\\"", out); break;
        case '\\': fputs("\\\\", out); break;
        case '\n': fputs("\\n", out); break;
        case '\r': fputs("\\r", out); break;
        case '\t': fputs("\\t", out); break;
        default:
            if (c < 0x20)
                fprintf(out, "\\u%04x", c);
            else
                fputc(c, out);
        }
    }
    fputc('"', out);
}

void tsg_json_rows(FILE *out, const char *key, const double *x, size_t n, size_t stride)
{
    size_t j;
    if (!x) {
        fprintf(out, "      \"%s\": null,\n", key);
        return;
    }
    fprintf(out, "      \"%s\": [\n", key);
    for (j = 0; j < n; j++) {
        fputs("        ", out);
        tsg_json_nums(out, x + stride * j, stride);
        fputs(j + 1 < n ? ",\n" : "\n", out);
    }
    fputs("      ],\n", out);
}

void tsg_json_matrix(FILE *out, const double *x, size_t n, size_t stride)
{
    size_t j;
    fputc('[', out);
    for (j = 0; j < n; j++) {
        fputs(j ? ", " : "", out);
        tsg_json_nums(out, x + stride * j, stride);
    }
    fputc(']', out);
}

void tsg_json_units(FILE *out, const tsg_problem *problem)
{
    const char *len = tsg_problem_unit(problem, TSG_UNIT_LENGTH),
               *force = tsg_problem_unit(problem, TSG_UNIT_FORCE);
    if (!len || !force) {
        fputs("null", out);
        return;
    }
    fputs("{\"length\": ", out);
    tsg_json_str(out, len);
    fputs(", \"force\": ", out);
    tsg_json_str(out, force);
    fputc('}', out);
}

void tsg_json_tie_structure(FILE *out, const tsg_model *m)
{
    size_t i, nt = tsg_model_nties(m);
    fputs("\"tie_ends\": [", out);
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        fprintf(out, "%s[\"%c%zu\", \"%c%zu\"]", i ? ", " : "", t->end1 == TSG_TOP ? 'A' : 'E',
                t->strut1 + 1, t->end2 == TSG_TOP ? 'A' : 'E', t->strut2 + 1);
    }
    fputs("],\n  \"free_lengths\": [", out);
    for (i = 0; i < nt; i++) {
        fputs(i ? ", " : "", out);
        tsg_json_num(out, tsg_model_tie(m, i)->free_length);
    }
    fputc(']', out);
}

void tsg_unit_text(char *buf, size_t len, const tsg_problem *problem, tsg_dim dim)
{
    const char *l = tsg_problem_unit(problem, TSG_UNIT_LENGTH),
               *f = tsg_problem_unit(problem, TSG_UNIT_FORCE);
    buf[0] = '\0';
    if (!l || !f)
        return;
    switch (dim) {
    case TSG_DIM_NONE: break;
    case TSG_DIM_LENGTH: snprintf(buf, len, "%s", l); break;
    case TSG_DIM_FORCE: snprintf(buf, len, "%s", f); break;
    case TSG_DIM_ENERGY: snprintf(buf, len, "%s %s", f, l); break;
    case TSG_DIM_ANGLE: snprintf(buf, len, "rad"); break;
    }
}

void tsg_csv_header(FILE *out, const tsg_problem *problem, const tsg_csv_column *cols, size_t n)
{
    size_t i;
    char unit[40];
    for (i = 0; i < n; i++) {
        tsg_unit_text(unit, sizeof unit, problem, cols[i].dim);
        fprintf(out, "%s%s%s%s%s", i ? "," : "", cols[i].name, unit[0] ? " [" : "", unit,
                unit[0] ? "]" : "");
    }
    fputc('\n', out);
}

/* ------------------------------------------------------------------- CSV */

void tsg_csv_num(FILE *out, double x)
{
    if (isfinite(x))
        fprintf(out, ",%.17g", x + 0.0); /* + 0.0 turns -0 into 0 */
    else
        fputc(',', out);
}

void tsg_csv_nums(FILE *out, const double *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        tsg_csv_num(out, x[i]);
}

void tsg_csv_text(FILE *out, const char *s)
{
    fputc(',', out);
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, out);
        return;
    }
    fputc('"', out);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', out);
        fputc(*s, out);
    }
    fputc('"', out);
}

/* ---------------------------------------------------------------- status */

tsg_status tsg_write_status(FILE *out)
{
    return fflush(out) != 0 || ferror(out) ? TSG_EIO : TSG_OK;
}

tsg_status tsg_write_error(FILE *out)
{
    return ferror(out) ? TSG_EIO : TSG_OK;
}

void tsg_json_strut_forces(FILE *out, const tsg_model *m, const double *force)
{
    const size_t n = tsg_model_nstruts(m);
    size_t j, nd[2];
    fputs(n ? "      \"struts\": [\n" : "      \"struts\": [", out);
    for (j = 0; j < n; j++) {
        tsg_model_strut_nodes(m, j, nd);
        fprintf(out, "        {\"nodes\": [%zu, %zu], \"length\": ", nd[0] + 1, nd[1] + 1);
        tsg_json_num(out, tsg_model_length(m, j));
        fputs(", \"force\": ", out);
        tsg_json_num(out, force[j]);
        fputs(j + 1 < n ? "},\n" : "}\n", out);
    }
    fputs(n ? "      ],\n" : "],\n", out);
}

void tsg_json_reactions(FILE *out, const tsg_model *m, const double *reaction)
{
    size_t j, listed = 0;
    fputs("      \"reactions\": [", out);
    for (j = 0; j < tsg_model_nnodes(m); j++)
        if (tsg_model_supported(m, j) || reaction[3 * j + 2] != 0) {
            const unsigned fix = tsg_model_supported(m, j);
            fprintf(out, "%s        {\"node\": %zu, \"fix\": [", listed++ ? ",\n" : "\n", j + 1);
            if (!fix)
                fputs("\"floor\"", out); /* the floor of solver.ground pushes it */
            fprintf(out, "%s%s%s%s%s", fix & TSG_SUPPORT_X ? "\"x\"" : "",
                    (fix & TSG_SUPPORT_X) && (fix & (TSG_SUPPORT_Y | TSG_SUPPORT_Z)) ? ", " : "",
                    fix & TSG_SUPPORT_Y ? "\"y\"" : "",
                    (fix & TSG_SUPPORT_Y) && (fix & TSG_SUPPORT_Z) ? ", " : "",
                    fix & TSG_SUPPORT_Z ? "\"z\"" : "");
            fputs("], \"force\": ", out);
            tsg_json_nums(out, reaction + 3 * j, 3);
            fputs("}", out);
        }
    fputs(listed ? "\n      ],\n" : "],\n", out);
}
