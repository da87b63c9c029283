/* SPDX-License-Identifier: MIT */
/* The CSV tables of a node-format problem (docs/problem-format.md, "Tables
   in CSV"): a nodes table (x, y, z), a members table (kind, i, j and k,
   free_length, length, name), a supports table (node, fix) and a loads
   table (node, fx, fy, fz), each opened by the caller's tsg_table_opener
   and read here into the model with the checks of the JSON reader and
   messages "TABLE: line N, column COL: PROBLEM".  A header row names the
   columns (in any order); blank lines and lines that begin with '#' are
   passed over; a field may be double-quoted ("" inside is a quote). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/read_impl.h"
#include "tsg_model.h"

/* A parsed table: its data rows' fields, column by column of the header. */
typedef struct {
    const char *file;  /* its name in messages (the path of "tables") */
    char *text;        /* the whole table, fields cut out of it in place */
    size_t ncols;      /* columns of the header */
    char **head;       /* their names */
    int col[8];        /* per known column, its place in a row, or -1 */
    size_t nrows;      /* data rows */
    size_t *line;      /* per data row, its line in the file */
    char **cell;       /* nrows x ncols fields */
    tsg_jin_reader *r; /* where failures go */
} table;

static void table_free(table *t)
{
    free(t->text), free(t->head), free(t->line), free(t->cell);
}

/* The whole stream into t->text (at most r->max_bytes). */
static int slurp(tsg_jin_reader *r, FILE *in, const char *file, char **text, size_t *len)
{
    size_t cap = 4096, n = 0, got;
    char *buf = malloc(cap + 1);
    if (!buf)
        return tsg_jin_nomem(r);
    while ((got = fread(buf + n, 1, cap - n, in)) > 0) {
        n += got;
        if (n > r->max_bytes) {
            free(buf);
            return tsg_jin_fail_text(r,
                                     "%s: the table is larger than %zu bytes, the reader's limit",
                                     file, r->max_bytes);
        }
        if (n == cap) {
            char *nb = realloc(buf, 2 * cap + 1);
            if (!nb) {
                free(buf);
                return tsg_jin_nomem(r);
            }
            buf = nb, cap *= 2;
        }
    }
    if (ferror(in)) {
        free(buf);
        tsg_jin_fail_text(r, "%s: cannot read the table: %s", file, strerror(errno));
        r->status = TSG_EIO;
        return 0;
    }
    buf[n] = '\0';
    *text = buf, *len = n;
    return 1;
}

static int blank(char c)
{
    return c == ' ' || c == '\t';
}

/* Cuts the fields of the line s (NUL-terminated, no newline) in place:
   their starts into f (up to room), their number into *nf (which may exceed
   room: then only counted).  0 on an unterminated quote or text after a
   closing quote. */
static int split_line(tsg_jin_reader *r, const char *file, size_t lineno, char *s, char **f,
                      size_t room, size_t *nf)
{
    size_t k = 0;
    for (;;) {
        char *w, *start;
        while (blank(*s))
            s++;
        if (*s == '"') {
            start = w = ++s;
            for (;;) {
                if (*s == '\0')
                    return tsg_jin_fail_text(r,
                                             "%s: line %zu, field %zu: a quote that does not "
                                             "close on its line",
                                             file, lineno, k + 1);
                if (*s == '"' && s[1] == '"')
                    *w++ = '"', s += 2;
                else if (*s == '"')
                    break;
                else
                    *w++ = *s++;
            }
            s++;
            while (blank(*s))
                s++;
            if (*s != ',' && *s != '\0')
                return tsg_jin_fail_text(r, "%s: line %zu, field %zu: text after the closing quote",
                                         file, lineno, k + 1);
        } else {
            char *end;
            start = s;
            while (*s != ',' && *s != '\0')
                s++;
            end = s;
            while (end > start && blank(end[-1]))
                end--;
            w = end;
        }
        {
            const char sep = *s;
            *w = '\0';
            if (k < room)
                f[k] = start;
            k++;
            if (sep == '\0')
                break;
            s++;
        }
    }
    *nf = k;
    return 1;
}

/* Reads and splits the table of stream in under its header, whose columns
   must be among known[0..nknown) (each once); required: a bit per known
   column that must be there.  what: "a nodes table". */
static int table_read(tsg_jin_reader *r, FILE *in, const char *file, const char *const *known,
                      size_t nknown, unsigned required, const char *what, table *t)
{
    char *s, *next;
    size_t len = 0, lineno = 0, cap = 0, k, c;
    memset(t, 0, sizeof *t);
    t->file = file, t->r = r;
    for (k = 0; k < sizeof t->col / sizeof t->col[0]; k++)
        t->col[k] = -1;
    if (!slurp(r, in, file, &t->text, &len))
        return 0;
    if (memchr(t->text, '\0', len))
        return tsg_jin_fail_text(r, "%s: a NUL byte: not a text table", file);
    for (s = t->text; s && *s; s = next) {
        size_t nf;
        char *nl = strchr(s, '\n'), *p;
        lineno++;
        next = nl ? nl + 1 : NULL;
        if (nl)
            *nl = '\0';
        if (nl && nl > s && nl[-1] == '\r')
            nl[-1] = '\0';
        for (p = s; blank(*p); p++)
            ;
        if (*p == '\0' || *p == '#')
            continue;
        if (!t->head) {
            /* the header */
            /* at most one column more than its commas */
            size_t room = 1;
            for (p = s; *p; p++)
                room += *p == ',';
            t->head = malloc(room * sizeof *t->head);
            if (!t->head)
                return tsg_jin_nomem(r);
            if (!split_line(r, file, lineno, s, t->head, room, &nf))
                return 0;
            t->ncols = nf;
            for (c = 0; c < nf; c++) {
                for (k = 0; k < nknown && strcmp(t->head[c], known[k]) != 0; k++)
                    ;
                if (k == nknown) {
                    char got[TSG_JIN_VALUE_TEXT], list[200] = "";
                    size_t i;
                    for (i = 0; i < nknown; i++)
                        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s",
                                 i ? ", " : "", known[i]);
                    tsg_jin_quote(t->head[c], got, sizeof got);
                    return tsg_jin_fail_text(r,
                                             "%s: line %zu: unknown column %s in the header (%s "
                                             "has the columns %s)",
                                             file, lineno, got, what, list);
                }
                if (t->col[k] >= 0)
                    return tsg_jin_fail_text(r, "%s: line %zu: column \"%s\" appears twice", file,
                                             lineno, known[k]);
                t->col[k] = (int)c;
            }
            for (k = 0; k < nknown; k++)
                if ((required >> k & 1u) && t->col[k] < 0)
                    return tsg_jin_fail_text(r,
                                             "%s: line %zu: the header has no column \"%s\" (%s "
                                             "needs it)",
                                             file, lineno, known[k], what);
            continue;
        }
        if (t->nrows == cap) {
            size_t *l;
            char **ce;
            cap = cap ? 2 * cap : 64;
            l = realloc(t->line, cap * sizeof *l);
            if (l)
                t->line = l;
            ce = realloc(t->cell, cap * t->ncols * sizeof *ce + 1);
            if (ce)
                t->cell = ce;
            if (!l || !ce)
                return tsg_jin_nomem(r);
        }
        if (!split_line(r, file, lineno, s, t->cell + t->nrows * t->ncols, t->ncols, &nf))
            return 0;
        if (nf != t->ncols)
            return tsg_jin_fail_text(r, "%s: line %zu: %zu field%s, the header has %zu", file,
                                     lineno, nf, nf == 1 ? "" : "s", t->ncols);
        t->line[t->nrows++] = lineno;
        if (t->nrows > r->max_count)
            return tsg_jin_fail_text(r,
                                     "%s: more than %zu rows, the reader's limit "
                                     "(tsg_read_limits.max_count; tensegrity --max-count N "
                                     "raises it)",
                                     file, r->max_count);
    }
    if (!t->head)
        return tsg_jin_fail_text(r, "%s: no header row: %s begins with a row of its column names",
                                 file, what);
    return 1;
}

/* The field of known column k in data row i, or NULL if the table has no
   such column. */
static const char *cell(const table *t, size_t i, int k)
{
    return t->col[k] < 0 ? NULL : t->cell[i * t->ncols + (size_t)t->col[k]];
}

static int cell_fail(const table *t, size_t i, const char *colname, const char *problem,
                     const char *field)
{
    char got[TSG_JIN_VALUE_TEXT];
    tsg_jin_quote(field, got, sizeof got);
    return tsg_jin_fail_text(t->r, "%s: line %zu, column %s: %s, got %s", t->file, t->line[i],
                             colname, problem, field[0] ? got : "an empty field");
}

/* A finite number in column k of row i into *x; range as for the JSON. */
static int cell_number(const table *t, size_t i, int k, const char *colname, tsg_jin_range range,
                       double *x)
{
    const char *f = cell(t, i, k);
    char *end;
    static const char *const expected[] = { "expected a number", "expected a number > 0",
                                            "expected a number >= 0",
                                            "expected a number in (0, 1)" };
    errno = 0;
    *x = f && f[0] ? strtod(f, &end) : NAN;
    if (!f || !f[0] || *end != '\0' || !isfinite(*x) || (range == TSG_JIN_POSITIVE && !(*x > 0)) ||
        (range == TSG_JIN_NONNEGATIVE && !(*x >= 0)))
        return cell_fail(t, i, colname, expected[range], f ? f : "");
    return 1;
}

/* A node number (from 1) of nn nodes in column k of row i: *node 0-based. */
static int cell_node(const table *t, size_t i, int k, const char *colname, size_t nn, size_t *node)
{
    const char *f = cell(t, i, k);
    char *end;
    double d = f && f[0] ? strtod(f, &end) : NAN;
    char expected[64];
    if (!f || !f[0] || *end != '\0' || !isfinite(d) || floor(d) != d) {
        snprintf(expected, sizeof expected, "expected a node number (1 to %zu)", nn);
        return cell_fail(t, i, colname, expected, f ? f : "");
    }
    if (d < 1 || d > (double)nn)
        return tsg_jin_fail_text(t->r,
                                 "%s: line %zu, column %s: node %s does not exist (the structure "
                                 "has %zu node%s, numbered from 1)",
                                 t->file, t->line[i], colname, f, nn, nn == 1 ? "" : "s");
    *node = (size_t)d - 1;
    return 1;
}

/* The status of a library call for row i: 1 if TSG_OK. */
static int row_library(const table *t, size_t i, tsg_status st)
{
    if (st == TSG_OK)
        return 1;
    if (st == TSG_ENOMEM)
        return tsg_jin_nomem(t->r);
    return tsg_jin_fail_text(t->r, "%s: line %zu: rejected by the model (%s)", t->file, t->line[i],
                             tsg_strerror(st));
}

/* A tie's name and its line, for the check that the names are distinct. */
typedef struct {
    const char *name;
    size_t line;
} named_line;

static int named_cmp(const void *a, const void *b)
{
    const named_line *x = a, *y = b;
    const int c = strcmp(x->name, y->name);
    return c ? c : (x->line > y->line) - (x->line < y->line);
}

/* The ties first..nties-1 of m (from the table, their lines in o) have
   distinct names. */
static int names_distinct(const table *t, const tsg_model *m, size_t first,
                          const tsg_table_origins *o)
{
    const size_t n = tsg_model_nties(m) - first;
    named_line *v = malloc((n + 1) * sizeof *v);
    size_t i;
    int ok = 1;
    if (!v)
        return tsg_jin_nomem(t->r);
    for (i = 0; i < n; i++)
        v[i].name = tsg_model_tie(m, first + i)->name, v[i].line = o->line[TSG_FROM_TIES][i];
    qsort(v, n, sizeof *v, named_cmp);
    for (i = 1; i < n && ok; i++)
        if (strcmp(v[i].name, v[i - 1].name) == 0)
            ok = tsg_jin_fail_text(t->r,
                                   "%s: line %zu, column name: tie name \"%s\" is taken by the "
                                   "tie of line %zu (a tie without a name is tieN, N its number)",
                                   t->file, v[i].line, v[i].name, v[i - 1].line);
    free(v);
    return ok;
}

/* Appends the line of a table entry to the origins of category c. */
static int origin_add(tsg_jin_reader *r, tsg_table_origins *o, int c, size_t line)
{
    if (o->n[c] == o->cap[c]) {
        size_t cap = o->cap[c] ? 2 * o->cap[c] : 64;
        size_t *l = realloc(o->line[c], cap * sizeof *l);
        if (!l)
            return tsg_jin_nomem(r);
        o->line[c] = l, o->cap[c] = cap;
    }
    o->line[c][o->n[c]++] = line;
    return 1;
}

static int read_nodes_table(table *t, tsg_model *m, tsg_table_origins *o)
{
    size_t i;
    for (i = 0; i < t->nrows; i++) {
        double x[3];
        if (!cell_number(t, i, 0, "x", TSG_JIN_ANY, &x[0]) ||
            !cell_number(t, i, 1, "y", TSG_JIN_ANY, &x[1]) ||
            !cell_number(t, i, 2, "z", TSG_JIN_ANY, &x[2]))
            return 0;
        if (t->col[3] >= 0) {
            /* "node": the row's number, checked */
            size_t node;
            if (!cell_node(t, i, 3, "node", t->nrows, &node))
                return 0;
            if (node != i)
                return tsg_jin_fail_text(t->r,
                                         "%s: line %zu, column node: node %zu in row %zu: the "
                                         "nodes are numbered by their rows, from 1",
                                         t->file, t->line[i], node + 1, i + 1);
        }
        if (!origin_add(t->r, o, TSG_FROM_NODES, t->line[i]) ||
            !row_library(t, i, tsg_model_add_node(m, x, NULL)))
            return 0;
    }
    if (!t->nrows)
        return tsg_jin_fail_text(t->r, "%s: no node: the table has a header and no row", t->file);
    return 1;
}

enum { M_KIND, M_I, M_J, M_K, M_W, M_LENGTH, M_NAME };

/* The strut of row i between nodes a and b does not start of zero length. */
static int strut_not_zero(const table *t, size_t i, const tsg_model *m, size_t a, size_t b)
{
    const double *p = tsg_model_node(m, a), *r = tsg_model_node(m, b);
    if (p[0] == r[0] && p[1] == r[1] && p[2] == r[2])
        return tsg_jin_fail_text(t->r,
                                 "%s: line %zu: a strut of zero length: its nodes %zu and %zu are "
                                 "at the same place",
                                 t->file, t->line[i], a + 1, b + 1);
    return 1;
}

static int read_members_table(table *t, tsg_tie_kind dflt, tsg_model *m, tsg_table_origins *o)
{
    static const char *const kinds[] = { "strut", "tie", "cable", "spring" };
    const size_t nn = tsg_model_nnodes(m), first = tsg_model_nties(m);
    size_t i, ntie = 0;
    for (i = 0; i < t->nrows; i++) {
        const char *kind = cell(t, i, M_KIND), *kc = cell(t, i, M_K), *wc = cell(t, i, M_W),
                   *lc = cell(t, i, M_LENGTH), *nc = cell(t, i, M_NAME);
        const int has_k = kc && kc[0], has_w = wc && wc[0], has_l = lc && lc[0];
        size_t a, b, kd;
        double k = 0, w = 0, length = 0;
        for (kd = 0; kd < 4 && strcmp(kind, kinds[kd]) != 0; kd++)
            ;
        if (kd == 4)
            return cell_fail(t, i, "kind", "expected strut, tie, cable or spring", kind);
        if (!cell_node(t, i, M_I, "i", nn, &a) || !cell_node(t, i, M_J, "j", nn, &b))
            return 0;
        if (a == b)
            return tsg_jin_fail_text(t->r,
                                     "%s: line %zu, column j: a %s cannot join node %zu to itself",
                                     t->file, t->line[i], kd ? "tie" : "strut", a + 1);
        if (kd == 0 && !has_k && !has_w) {
            /* a rigid strut */
            if ((has_l && !cell_number(t, i, M_LENGTH, "length", TSG_JIN_POSITIVE, &length)) ||
                !strut_not_zero(t, i, m, a, b))
                return 0;
            if (!origin_add(t->r, o, TSG_FROM_STRUTS, t->line[i]) ||
                !row_library(t, i, tsg_model_add_strut_nodes(m, a, b, length, NULL)))
                return 0;
            continue;
        }
        if (!has_k || !has_w)
            return tsg_jin_fail_text(t->r,
                                     "%s: line %zu, column %s: missing: %s needs both k and "
                                     "free_length",
                                     t->file, t->line[i], has_k ? "free_length" : "k",
                                     kd ? "a tie" : "an elastic strut");
        if (has_l)
            return tsg_jin_fail_text(t->r,
                                     "%s: line %zu, column length: only a rigid strut (no k, no "
                                     "free_length) has a fixed length",
                                     t->file, t->line[i]);
        if (!cell_number(t, i, M_K, "k", TSG_JIN_POSITIVE, &k) ||
            !cell_number(t, i, M_W, "free_length", TSG_JIN_NONNEGATIVE, &w))
            return 0;
        if (kd == 0) {
            if (!strut_not_zero(t, i, m, a, b) ||
                !origin_add(t->r, o, TSG_FROM_STRUTS, t->line[i]) ||
                !row_library(t, i, tsg_model_add_bar_nodes(m, a, b, k, w, NULL)))
                return 0;
            continue;
        }
        {
            char name[24];
            const tsg_tie_kind tk = kd == 1 ? dflt : kd == 2 ? TSG_TIE_CABLE : TSG_TIE_SPRING;
            ntie++;
            if (nc && nc[0]) {
                if (strlen(nc) > 15 || strpbrk(nc, " ,\"\\"))
                    return cell_fail(t, i, "name",
                                     "expected a tie name of 1 to 15 characters, none of them a "
                                     "space, comma, quote or backslash",
                                     nc);
                snprintf(name, sizeof name, "%s", nc);
            } else {
                snprintf(name, sizeof name, "tie%zu", ntie);
            }
            if (!origin_add(t->r, o, TSG_FROM_TIES, t->line[i]) ||
                !row_library(t, i, tsg_model_add_tie_nodes(m, a, b, k, w, tk, name, NULL)))
                return 0;
        }
    }
    return names_distinct(t, m, first, o);
}

static int read_supports_table(table *t, tsg_model *m)
{
    const size_t nn = tsg_model_nnodes(m);
    size_t i;
    for (i = 0; i < t->nrows; i++) {
        const char *f = cell(t, i, 1), *c;
        unsigned mask = 0;
        size_t node;
        if (!cell_node(t, i, 0, "node", nn, &node))
            return 0;
        for (c = f; *c; c++) {
            const unsigned bit = *c == 'x' ? 1u : *c == 'y' ? 2u : *c == 'z' ? 4u : 0u;
            if (blank(*c))
                continue;
            if (!bit || (mask & bit))
                return cell_fail(t, i, "fix",
                                 bit ? "each of x, y, z at most once"
                                     : "expected the components to hold, some of x, y, z (as "
                                       "xyz or z)",
                                 f);
            mask |= bit;
        }
        if (!mask)
            return cell_fail(t, i, "fix", "expected the components to hold, some of x, y, z", f);
        if (!row_library(t, i, tsg_model_support(m, node, mask)))
            return 0;
    }
    return 1;
}

static int read_loads_table(table *t, tsg_model *m, tsg_table_origins *o)
{
    const size_t nn = tsg_model_nnodes(m);
    size_t i, node;
    for (i = 0; i < t->nrows; i++) {
        double f[3];
        if (!cell_node(t, i, 0, "node", nn, &node) ||
            !cell_number(t, i, 1, "fx", TSG_JIN_ANY, &f[0]) ||
            !cell_number(t, i, 2, "fy", TSG_JIN_ANY, &f[1]) ||
            !cell_number(t, i, 3, "fz", TSG_JIN_ANY, &f[2]) ||
            !origin_add(t->r, o, TSG_FROM_LOADS, t->line[i]) ||
            !row_library(t, i, tsg_model_add_node_load(m, node, f)))
            return 0;
    }
    return 1;
}

int tsg_read_table(tsg_jin_reader *r, const char *key, const char *path, const tsg_jin_place *at,
                   const tsg_table_opener *op, tsg_tie_kind kind, tsg_model *m,
                   tsg_table_origins *o)
{
    static const char *const nodes_cols[] = { "x", "y", "z", "node" };
    static const char *const members_cols[] = { "kind",        "i",      "j",   "k",
                                                "free_length", "length", "name" };
    static const char *const supports_cols[] = { "node", "fix" };
    static const char *const loads_cols[] = { "node", "fx", "fy", "fz" };
    char why[TSG_MESSAGE_MAX] = "";
    FILE *in = op->open(op->arg, path, why, sizeof why);
    table t;
    int ok;
    if (!in) {
        tsg_jin_fail(r, at, "cannot open the table %s: %s", path, why[0] ? why : "no reason given");
        r->status = TSG_EIO;
        return 0;
    }
    if (strcmp(key, "nodes") == 0) {
        ok = table_read(r, in, path, nodes_cols, 4, 7u, "a nodes table", &t) &&
             read_nodes_table(&t, m, o);
        o->file[TSG_FROM_NODES] = path;
    } else if (strcmp(key, "members") == 0) {
        ok = table_read(r, in, path, members_cols, 7, 7u, "a members table", &t) &&
             read_members_table(&t, kind, m, o);
        o->file[TSG_FROM_STRUTS] = o->file[TSG_FROM_TIES] = path;
    } else if (strcmp(key, "supports") == 0) {
        ok = table_read(r, in, path, supports_cols, 2, 3u, "a supports table", &t) &&
             read_supports_table(&t, m);
    } else {
        ok = table_read(r, in, path, loads_cols, 4, 15u, "a loads table", &t) &&
             read_loads_table(&t, m, o);
        o->file[TSG_FROM_LOADS] = path;
    }
    op->close(op->arg, in);
    table_free(&t);
    return ok;
}

void tsg_table_origins_free(tsg_table_origins *o)
{
    int c;
    for (c = 0; c < TSG_FROM_N; c++)
        free(o->line[c]);
}
