/* SPDX-License-Identifier: MIT */
/* The pictures (src/render/, docs/render.md): the thesis' Examples 1-3 are
   solved in-process, written with tsg_write_json to a memory stream and read
   back with tsg_render_read; every SVG is parsed by the small XML checker
   below, and what it draws is compared with the solver's own result (not
   with the renderer's reading of it) through the projection formula of
   docs/render.md, recomputed here.  Then bad result files, each with its
   exact message, and the viewer's embedded data. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "test_util.h"
#include "tsg.h"
#include "tsg_render.h"
#include "render/render_impl.h"
#include "tsg_energy.h"

/* Coordinates are printed with %.3f (docs/render.md): a drawn coordinate is
   within half a unit of the last digit of the exact one, plus the round-off
   of forming it (|X| < 1e4 px, so 1e-9 covers it). */
#define PX_TOL (0.5e-3 + 1e-9)
#define PI_ 3.14159265358979323846

/* ------------------------------------------------ a small XML checker */

/* Checks that a document is well-formed XML 1.0 (one root element, tags
   nested and matched, attributes quoted and not repeated, only the five
   predefined entities and character references, no '<' or stray '&' in text
   or values, valid UTF-8, comments without "--") and keeps every element's
   name, attributes (entities decoded) and text. */
#define XML_MAX_ATTRS 24
#define XML_MAX_DEPTH 64

typedef struct {
    char name[32];
    size_t nattr;
    char *attr[XML_MAX_ATTRS][2];
    char *text; /* character data directly inside, decoded */
    size_t textlen;
} xml_el;

typedef struct {
    xml_el *el;
    size_t n, cap;
    char error[200];
} xml_doc;

static void xml_free(xml_doc *d)
{
    size_t i, k;
    for (i = 0; i < d->n; i++) {
        for (k = 0; k < d->el[i].nattr; k++)
            free(d->el[i].attr[k][0]), free(d->el[i].attr[k][1]);
        free(d->el[i].text);
    }
    free(d->el);
    memset(d, 0, sizeof *d);
}

static int xml_fail(xml_doc *d, const char *text, size_t pos, const char *what)
{
    size_t line = 1, i;
    for (i = 0; i < pos && text[i]; i++)
        line += text[i] == '\n';
    if (!d->error[0])
        snprintf(d->error, sizeof d->error, "line %zu: %s", line, what);
    return 0;
}

static int name_start(int c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':';
}
static int name_char(int c)
{
    return name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}
static int xml_space(int c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static size_t utf8_valid(const unsigned char *s)
{
    size_t n, i;
    uint32_t c;
    if (s[0] < 0x80)
        return 1;
    if ((s[0] & 0xE0) == 0xC0)
        n = 2, c = s[0] & 0x1F;
    else if ((s[0] & 0xF0) == 0xE0)
        n = 3, c = s[0] & 0x0F;
    else if ((s[0] & 0xF8) == 0xF0)
        n = 4, c = s[0] & 0x07;
    else
        return 0;
    for (i = 1; i < n; i++) {
        if ((s[i] & 0xC0) != 0x80)
            return 0;
        c = (c << 6) | (s[i] & 0x3F);
    }
    if ((n == 2 && c < 0x80) || (n == 3 && c < 0x800) || (n == 4 && c < 0x10000) || c > 0x10FFFF)
        return 0;
    return n;
}

/* Appends the decoded characters text[a..b) to *out (grown); checks
   entities.  Returns 0 on a fault. */
static int xml_decode(xml_doc *d, const char *text, size_t a, size_t b, int in_attr, char **out,
                      size_t *outlen)
{
    char *buf = realloc(*out, *outlen + (b - a) + 1);
    size_t i = a, o = *outlen;
    if (!buf)
        return xml_fail(d, text, a, "out of memory");
    *out = buf;
    while (i < b) {
        unsigned char c = (unsigned char)text[i];
        if (c == '<')
            return xml_fail(d, text, i, "'<' in character data or an attribute value");
        if (c < 0x20 && !xml_space(c))
            return xml_fail(d, text, i, "control character");
        if (c == '&') {
            static const struct {
                const char *ref;
                char ch;
            } ents[] = { { "&amp;", '&' },
                         { "&lt;", '<' },
                         { "&gt;", '>' },
                         { "&quot;", '"' },
                         { "&apos;", '\'' } };
            size_t k, len = 0;
            for (k = 0; k < 5; k++) {
                len = strlen(ents[k].ref);
                if (i + len <= b && strncmp(text + i, ents[k].ref, len) == 0)
                    break;
            }
            if (k < 5) {
                buf[o++] = ents[k].ch;
                i += len;
                continue;
            }
            if (i + 2 < b && text[i + 1] == '#') {
                char *end;
                int hex = text[i + 2] == 'x';
                unsigned long v = strtoul(text + i + 2 + hex, &end, hex ? 16 : 10);
                if (end == text + i + 2 + hex || *end != ';' || (size_t)(end - text) >= b ||
                    v == 0 || v > 0x10FFFF)
                    return xml_fail(d, text, i, "bad character reference");
                if (v < 0x80) {
                    buf[o++] = (char)v;
                } else { /* the test only needs to know something is there */
                    buf[o++] = '?';
                }
                i = (size_t)(end - text) + 1;
                continue;
            }
            return xml_fail(d, text, i, "'&' that does not start an entity");
        }
        if (c == '>' && !in_attr && i >= a + 2 && text[i - 1] == ']' && text[i - 2] == ']')
            return xml_fail(d, text, i, "']]>' in character data");
        {
            size_t n = utf8_valid((const unsigned char *)text + i);
            if (n == 0 || i + n > b)
                return xml_fail(d, text, i, "invalid UTF-8");
            memcpy(buf + o, text + i, n);
            o += n, i += n;
        }
    }
    buf[o] = '\0';
    *outlen = o;
    return 1;
}

static int xml_parse(const char *text, xml_doc *d)
{
    size_t pos = 0, len = strlen(text), depth = 0, stack[XML_MAX_DEPTH];
    int root_seen = 0;
    memset(d, 0, sizeof *d);
    if (strncmp(text, "<?xml", 5) == 0) {
        const char *e = strstr(text, "?>");
        if (!e)
            return xml_fail(d, text, 0, "unterminated XML declaration");
        pos = (size_t)(e - text) + 2;
    }
    while (pos < len) {
        if (text[pos] != '<') {
            size_t a = pos;
            while (pos < len && text[pos] != '<')
                pos++;
            if (depth == 0) {
                size_t i;
                for (i = a; i < pos; i++)
                    if (!xml_space(text[i]))
                        return xml_fail(d, text, i, "text outside the root element");
            } else {
                xml_el *e = &d->el[stack[depth - 1]];
                if (!xml_decode(d, text, a, pos, 0, &e->text, &e->textlen))
                    return 0;
            }
            continue;
        }
        if (strncmp(text + pos, "<!--", 4) == 0) {
            const char *e = strstr(text + pos + 4, "--");
            if (!e || e[2] != '>')
                return xml_fail(d, text, pos, "bad comment (unterminated, or \"--\" inside)");
            pos = (size_t)(e - text) + 3;
            continue;
        }
        if (text[pos + 1] == '?' || text[pos + 1] == '!')
            return xml_fail(d, text, pos, "unexpected declaration or processing instruction");
        if (text[pos + 1] == '/') {
            size_t a = pos + 2, b = a;
            while (b < len && name_char(text[b]))
                b++;
            if (depth == 0)
                return xml_fail(d, text, pos, "end tag without a start tag");
            if (strlen(d->el[stack[depth - 1]].name) != b - a ||
                strncmp(d->el[stack[depth - 1]].name, text + a, b - a) != 0)
                return xml_fail(d, text, pos, "end tag does not match the open element");
            while (b < len && xml_space(text[b]))
                b++;
            if (text[b] != '>')
                return xml_fail(d, text, b, "expected '>' after the end tag's name");
            depth--;
            pos = b + 1;
            continue;
        }
        {
            xml_el *e;
            size_t a = pos + 1, b = a;
            if (!name_start(text[a]))
                return xml_fail(d, text, a, "bad element name");
            while (b < len && name_char(text[b]))
                b++;
            if (b - a >= sizeof e->name)
                return xml_fail(d, text, a, "element name too long for the checker");
            if (depth == 0 && root_seen)
                return xml_fail(d, text, pos, "a second root element");
            if (d->n == d->cap) {
                size_t cap = d->cap ? 2 * d->cap : 64;
                xml_el *g = realloc(d->el, cap * sizeof *g);
                if (!g)
                    return xml_fail(d, text, pos, "out of memory");
                d->el = g, d->cap = cap;
            }
            e = &d->el[d->n++];
            memset(e, 0, sizeof *e);
            memcpy(e->name, text + a, b - a);
            pos = b;
            for (;;) {
                size_t na, nb, va, vb, k, dummy = 0;
                char q, *value = NULL;
                int sp = 0;
                while (pos < len && xml_space(text[pos]))
                    pos++, sp = 1;
                if (text[pos] == '/' && text[pos + 1] == '>') {
                    pos += 2;
                    break;
                }
                if (text[pos] == '>') {
                    pos++;
                    if (depth == XML_MAX_DEPTH)
                        return xml_fail(d, text, pos, "nested too deep for the checker");
                    stack[depth++] = d->n - 1;
                    break;
                }
                if (!sp || !name_start(text[pos]))
                    return xml_fail(d, text, pos, "expected an attribute, '>' or '/>'");
                na = nb = pos;
                while (nb < len && name_char(text[nb]))
                    nb++;
                pos = nb;
                while (pos < len && xml_space(text[pos]))
                    pos++;
                if (text[pos] != '=')
                    return xml_fail(d, text, pos, "expected '=' after an attribute name");
                pos++;
                while (pos < len && xml_space(text[pos]))
                    pos++;
                q = text[pos];
                if (q != '"' && q != '\'')
                    return xml_fail(d, text, pos, "attribute value not quoted");
                va = vb = pos + 1;
                while (vb < len && text[vb] != q)
                    vb++;
                if (vb >= len)
                    return xml_fail(d, text, pos, "unterminated attribute value");
                for (k = 0; k < e->nattr; k++)
                    if (strlen(e->attr[k][0]) == nb - na &&
                        strncmp(e->attr[k][0], text + na, nb - na) == 0)
                        return xml_fail(d, text, na, "attribute given twice");
                if (e->nattr == XML_MAX_ATTRS)
                    return xml_fail(d, text, na, "too many attributes for the checker");
                if (!xml_decode(d, text, va, vb, 1, &value, &dummy))
                    return 0;
                e->attr[e->nattr][0] = malloc(nb - na + 1);
                if (!e->attr[e->nattr][0]) {
                    free(value);
                    return xml_fail(d, text, na, "out of memory");
                }
                memcpy(e->attr[e->nattr][0], text + na, nb - na);
                e->attr[e->nattr][0][nb - na] = '\0';
                e->attr[e->nattr++][1] = value;
                pos = vb + 1;
            }
            root_seen = 1;
        }
    }
    if (depth > 0)
        return xml_fail(d, text, len, "the document ends inside an element");
    if (!root_seen)
        return xml_fail(d, text, len, "no root element");
    return 1;
}

static const char *xml_attr(const xml_el *e, const char *name)
{
    size_t k;
    for (k = 0; k < e->nattr; k++)
        if (strcmp(e->attr[k][0], name) == 0)
            return e->attr[k][1];
    return NULL;
}

static double attr_num(const xml_el *e, const char *name)
{
    const char *v = xml_attr(e, name);
    char *end;
    double x;
    if (!v)
        return NAN;
    x = strtod(v, &end);
    return *end ? NAN : x;
}

/* Whether the class attribute of e holds the token cls. */
static int has_class(const xml_el *e, const char *cls)
{
    const char *c = xml_attr(e, "class");
    size_t n = strlen(cls);
    while (c && *c) {
        while (*c == ' ')
            c++;
        if (strncmp(c, cls, n) == 0 && (c[n] == ' ' || c[n] == '\0'))
            return 1;
        while (*c && *c != ' ')
            c++;
    }
    return 0;
}

static size_t count_class(const xml_doc *d, const char *tag, const char *cls)
{
    size_t i, n = 0;
    for (i = 0; i < d->n; i++)
        n += strcmp(d->el[i].name, tag) == 0 && has_class(&d->el[i], cls);
    return n;
}

/* The first element with the tag and class. */
static const xml_el *find_class(const xml_doc *d, const char *tag, const char *cls)
{
    size_t i;
    for (i = 0; i < d->n; i++)
        if (strcmp(d->el[i].name, tag) == 0 && (!cls || has_class(&d->el[i], cls)))
            return &d->el[i];
    return NULL;
}

/* ------------------------------------------------------------ helpers */

/* Renders into a new string (free()) with a memory stream. */
typedef struct {
    const tsg_render_doc *doc;
    size_t step;
    const tsg_render_view *view;
    tsg_render_plot plot;
    int kind; /* 0 state, 1 plot, 2 html */
} job;

static char *render_text(const job *j, tsg_status *st)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) {
        *st = TSG_ENOMEM;
        return NULL;
    }
    *st = j->kind == 0   ? tsg_render_state_svg(f, j->doc, j->step, j->view)
          : j->kind == 1 ? tsg_render_plot_svg(f, j->doc, j->plot)
                         : tsg_render_html(f, j->doc);
    fclose(f);
    return buf;
}

/* Renders and parses an SVG; one check that it is well-formed. */
static int render_svg(const job *j, xml_doc *x, const char *label)
{
    tsg_status st;
    char *text = render_text(j, &st);
    int ok = text && st == TSG_OK && xml_parse(text, x);
    test_int(ok, 1, "%s: rendered (%s) and well-formed XML (%s)", label, tsg_strerror(st),
             x->error[0] ? x->error : "no fault");
    free(text);
    return ok;
}

/* The result JSON of a solved problem, as `tensegrity solve --json` writes it. */
static char *result_json(const tsg_problem *p, const tsg_result *r, size_t *len)
{
    char *buf = NULL;
    FILE *f = open_memstream(&buf, len);
    if (!f)
        return NULL;
    if (tsg_write_json(f, p, r) != TSG_OK) {
        fclose(f);
        free(buf);
        return NULL;
    }
    fclose(f);
    return buf;
}

/* docs/render.md: h = x cos az + y sin az, v = -x sin el sin az + y sin el
   cos az + z cos el; X = offset_x + scale h, Y = offset_y - scale v.  Written
   out here from the documented formula, not taken from src/render/state.c. */
static void doc_projection(double az_deg, double el_deg, const double p[3], double *h, double *v)
{
    double az = az_deg * PI_ / 180, el = el_deg * PI_ / 180;
    *h = p[0] * cos(az) + p[1] * sin(az);
    *v = -p[0] * sin(el) * sin(az) + p[1] * sin(el) * cos(az) + p[2] * cos(el);
}

/* The tension colour scale of docs/render.md: tension / (the largest tension
   of any tie in any state), clamped to [0, 1], linear in sRGB between the
   stops #0d0887 (0), #6a00a8 (0.25), #b12a90 (0.5), #e16462 (0.75) and
   #fca636 (1).  Returns the largest channel difference from the colour
   "#rrggbb" (1 allows the rounding to integers). */
static int colour_error(double t, double tmax, const char *colour)
{
    static const double at[5] = { 0, 0.25, 0.5, 0.75, 1 };
    static const int rgb[5][3] = { { 0x0d, 0x08, 0x87 },
                                   { 0x6a, 0x00, 0xa8 },
                                   { 0xb1, 0x2a, 0x90 },
                                   { 0xe1, 0x64, 0x62 },
                                   { 0xfc, 0xa6, 0x36 } };
    double f = t / tmax;
    unsigned c[3];
    int k, i, err = 0;
    if (!colour || sscanf(colour, "#%02x%02x%02x", &c[0], &c[1], &c[2]) != 3)
        return 999;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    for (i = 1; i < 4 && f > at[i]; i++)
        ;
    for (k = 0; k < 3; k++) {
        double w = (f - at[i - 1]) / (at[i] - at[i - 1]);
        double want = (1 - w) * rgb[i - 1][k] + w * rgb[i][k];
        int e = (int)ceil(fabs(want - c[k]) - 0.5);
        err = e > err ? e : err;
    }
    return err;
}

static double max_dev(double dev, double a, double b)
{
    double d = fabs(a - b);
    return isnan(d) || d > dev ? (isnan(d) ? HUGE_VAL : d) : dev;
}

/* --------------------------------------------------------- the drawings */

/* Struts and ties of a 3D (or plan) drawing against the result's E, A. */
static void check_state(const char *name, const tsg_result *r, const tsg_render_doc *doc, size_t s,
                        double az, double el, int plan)
{
    const tsg_model *m = tsg_result_model(r);
    const tsg_step *st = tsg_result_step(r, s);
    size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), i, j, nslack = 0, ndashed = 0;
    tsg_render_view view;
    xml_doc x;
    job jb;
    char label[160];
    double scale, ox, oy, dev = 0, tdev = 0, tmax = 0;
    const xml_el *root;
    int cerr = 0;

    if (plan)
        tsg_render_view_plan(&view);
    else {
        tsg_render_view_default(&view);
        view.azimuth_deg = az, view.elevation_deg = el;
    }
    snprintf(label, sizeof label, "%s state %zu, %s view (azimuth %g, elevation %g)", name, s,
             plan ? "plan" : "3D", view.azimuth_deg, view.elevation_deg);
    jb.doc = doc, jb.step = s, jb.view = &view, jb.kind = 0;
    if (!render_svg(&jb, &x, label))
        return;
    root = &x.el[0];
    scale = attr_num(root, "data-scale");
    ox = attr_num(root, "data-offset-x");
    oy = attr_num(root, "data-offset-y");
    test_int(strcmp(root->name, "svg") == 0 && scale > 0 && isfinite(ox) && isfinite(oy), 1,
             "%s: <svg> carries data-scale %g, data-offset-x %g, data-offset-y %g", label, scale,
             ox, oy);
    test_int((long)count_class(&x, "line", "strut"), (long)n,
             "%s: one <line class=\"strut\"> per strut (the result has %zu)", label, n);
    test_int((long)count_class(&x, "line", "tie"), (long)nt,
             "%s: one <line class=\"tie\"> per tie (the result has %zu)", label, nt);

    /* the struts: E to A through the documented projection */
    for (i = 0; i < x.n; i++) {
        const xml_el *e = &x.el[i];
        double h, v;
        long k;
        if (strcmp(e->name, "line") != 0 || !has_class(e, "strut"))
            continue;
        k = (long)attr_num(e, "data-strut") - 1;
        if (k < 0 || (size_t)k >= n) {
            dev = HUGE_VAL;
            continue;
        }
        if (plan) { /* the plan view: x, y directly */
            dev = max_dev(dev, attr_num(e, "x1"), ox + scale * st->E[3 * k]);
            dev = max_dev(dev, attr_num(e, "y1"), oy - scale * st->E[3 * k + 1]);
            dev = max_dev(dev, attr_num(e, "x2"), ox + scale * st->A[3 * k]);
            dev = max_dev(dev, attr_num(e, "y2"), oy - scale * st->A[3 * k + 1]);
        } else {
            doc_projection(az, el, &st->E[3 * k], &h, &v);
            dev = max_dev(dev, attr_num(e, "x1"), ox + scale * h);
            dev = max_dev(dev, attr_num(e, "y1"), oy - scale * v);
            doc_projection(az, el, &st->A[3 * k], &h, &v);
            dev = max_dev(dev, attr_num(e, "x2"), ox + scale * h);
            dev = max_dev(dev, attr_num(e, "y2"), oy - scale * v);
        }
    }
    test_abs(dev, 0, PX_TOL,
             plan ? "%s: strut ends at (offset + scale A.x, offset - scale A.y), "
                    "max deviation in px (tol: %%.3f printing)"
                  : "%s: strut ends at the projection of "
                    "E and A of the result, max deviation in px (tol: %%.3f printing)",
             label);

    /* the ties: the named tie between its two ends, its tension, dashed if slack */
    for (i = 0; i < tsg_result_nsteps(r); i++)
        for (j = 0; j < nt; j++)
            tmax = fmax(tmax, tsg_result_step(r, i)->tie_tension[j]);
    dev = 0;
    for (i = 0; i < x.n; i++) {
        const xml_el *e = &x.el[i];
        const char *tname = xml_attr(e, "data-tie");
        double h, v;
        if (strcmp(e->name, "line") != 0 || !has_class(e, "tie"))
            continue;
        for (j = 0; j < nt && (!tname || strcmp(tsg_model_tie(m, j)->name, tname) != 0); j++)
            ;
        if (j == nt) {
            dev = HUGE_VAL;
            continue;
        }
        {
            const tsg_tie *t = tsg_model_tie(m, j);
            const double *p1 = t->end1 == TSG_TOP ? &st->A[3 * t->strut1] : &st->E[3 * t->strut1];
            const double *p2 = t->end2 == TSG_TOP ? &st->A[3 * t->strut2] : &st->E[3 * t->strut2];
            doc_projection(view.azimuth_deg, view.elevation_deg, p1, &h, &v);
            dev = max_dev(dev, attr_num(e, "x1"), ox + scale * h);
            dev = max_dev(dev, attr_num(e, "y1"), oy - scale * v);
            doc_projection(view.azimuth_deg, view.elevation_deg, p2, &h, &v);
            dev = max_dev(dev, attr_num(e, "x2"), ox + scale * h);
            dev = max_dev(dev, attr_num(e, "y2"), oy - scale * v);
        }
        /* data-tension is %.6g: relative 5e-6 */
        tdev = fmax(tdev, fabs(attr_num(e, "data-tension") - st->tie_tension[j]) /
                              fmax(fabs(st->tie_tension[j]), 1e-300));
        if (!(st->tie_tension[j] > 0))
            nslack++;
        if (xml_attr(e, "stroke-dasharray"))
            ndashed +=
                !(st->tie_tension[j] > 0) ? 1 : 1000; /* a dashed tie in tension counts big */
        if (st->tie_tension[j] > 0) {
            int ce = colour_error(st->tie_tension[j], tmax, xml_attr(e, "stroke"));
            cerr = ce > cerr ? ce : cerr;
        }
    }
    if (nt > 0) {
        test_abs(dev, 0, PX_TOL,
                 "%s: tie ends at the projection of their strut ends, max "
                 "deviation in px (tol: %%.3f printing)",
                 label);
        test_le(tdev, 5e-6,
                "%s: data-tension against the result's tensions, max relative "
                "deviation (%%.6g printing)",
                label);
        test_int((long)ndashed, (long)nslack, "%s: dashed ties = slack ties (tension <= 0)", label);
        test_le(cerr, 1,
                "%s: tie colours against the scale of docs/render.md (largest tension "
                "%.6g of the path), largest channel error",
                label, tmax);
    }
    xml_free(&x);
}

/* The same frame for every state of the path, overlay and labels. */
static void check_frame_overlay_labels(const char *name, const tsg_result *r,
                                       const tsg_render_doc *doc)
{
    size_t ns = tsg_result_nsteps(r), n = tsg_model_nstruts(tsg_result_model(r)), i, k;
    const tsg_step *s0 = tsg_result_step(r, 0);
    tsg_render_view view;
    xml_doc a, b;
    job jb;
    char label[128];
    double dev = 0, scale, ox, oy;
    int seen[64] = { 0 };

    tsg_render_view_default(&view);
    view.overlay = 1, view.overlay_step = 0, view.labels = 1;
    jb.doc = doc, jb.view = &view, jb.kind = 0;
    jb.step = 0;
    snprintf(label, sizeof label, "%s state 0", name);
    if (!render_svg(&jb, &a, label))
        return;
    jb.step = ns - 1;
    snprintf(label, sizeof label, "%s state %zu with --overlay 0 --labels", name, ns - 1);
    if (!render_svg(&jb, &b, label)) {
        xml_free(&a);
        return;
    }
    scale = attr_num(&b.el[0], "data-scale");
    ox = attr_num(&b.el[0], "data-offset-x");
    oy = attr_num(&b.el[0], "data-offset-y");
    test_int(scale == attr_num(&a.el[0], "data-scale") &&
                 ox == attr_num(&a.el[0], "data-offset-x") &&
                 oy == attr_num(&a.el[0], "data-offset-y"),
             1, "%s: states 0 and %zu are drawn in the same frame (scale %.6g, offsets %.6g, %.6g)",
             name, ns - 1, scale, ox, oy);
    test_int((long)count_class(&b, "line", "overlay-strut"), (long)n,
             "%s: the overlay draws the %zu struts of state 0", label, n);
    for (i = 0; i < b.n; i++) {
        const xml_el *e = &b.el[i];
        double h, v;
        long j;
        if (strcmp(e->name, "line") != 0 || !has_class(e, "overlay-strut"))
            continue;
        j = (long)attr_num(e, "data-strut") - 1;
        if (j < 0 || (size_t)j >= n) {
            dev = HUGE_VAL;
            continue;
        }
        doc_projection(view.azimuth_deg, view.elevation_deg, &s0->A[3 * j], &h, &v);
        dev = max_dev(dev, attr_num(e, "x2"), ox + scale * h);
        dev = max_dev(dev, attr_num(e, "y2"), oy - scale * v);
    }
    test_abs(dev, 0, PX_TOL, "%s: overlay struts end at the tops of state 0 (px)", label);
    for (i = 0; i < b.n; i++) {
        const xml_el *e = &b.el[i];
        unsigned long j;
        if (strcmp(e->name, "text") != 0 || !has_class(e, "label") || !e->text)
            continue;
        j = strtoul(e->text + 1, NULL, 10);
        if ((e->text[0] == 'A' || e->text[0] == 'E') && j >= 1 && j <= n && j < 32)
            seen[(e->text[0] == 'A' ? 0 : 32) + (int)j]++;
    }
    for (k = 1, i = 0; k <= n && k < 32; k++)
        i += seen[k] == 1 && seen[32 + k] == 1;
    test_int((long)i, (long)n, "%s: one label Aj and one Ej per strut", label);
    xml_free(&a);
    xml_free(&b);
}

/* ------------------------------------------------------------ the plots */

/* Parses "X,Y X,Y ..." into xs, ys (at most max); returns the count. */
static size_t parse_points(const char *s, double *xs, double *ys, size_t max)
{
    size_t n = 0;
    char *end;
    while (s && *s) {
        double X = strtod(s, &end), Y;
        if (end == s || *end != ',')
            return (size_t)-1;
        s = end + 1;
        Y = strtod(s, &end);
        if (end == s)
            return (size_t)-1;
        if (n < max)
            xs[n] = X, ys[n] = Y;
        n++;
        s = end;
        while (*s == ' ')
            s++;
    }
    return n;
}

static void check_plot(const char *name, const tsg_result *r, const tsg_render_doc *doc,
                       tsg_render_plot which)
{
    const tsg_model *m = tsg_result_model(r);
    size_t ns = tsg_result_nsteps(r), n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t want = which == TSG_PLOT_HEIGHTS                              ? 3
                  : which == TSG_PLOT_TIES || which == TSG_PLOT_TENSIONS ? nt
                  : which == TSG_PLOT_Z                                  ? n
                                                                         : 1;
    size_t i, k, series = 0, bad_count = 0;
    double *xs = malloc(ns * sizeof *xs), *ys = malloc(ns * sizeof *ys), dev = 0;
    double left, top, w, h, x0, x1, y0, y1;
    const xml_el *area;
    xml_doc x;
    job jb;
    char label[128];

    snprintf(label, sizeof label, "%s plot-%s.svg", name, tsg_render_plot_name(which));
    jb.doc = doc, jb.kind = 1, jb.plot = which;
    if (!xs || !ys || !render_svg(&jb, &x, label)) {
        free(xs);
        free(ys);
        return;
    }
    area = find_class(&x, "g", "plot-area");
    left = area ? attr_num(area, "data-left") : NAN;
    top = area ? attr_num(area, "data-top") : NAN;
    w = area ? attr_num(area, "data-width") : NAN;
    h = area ? attr_num(area, "data-height") : NAN;
    x0 = area ? attr_num(area, "data-x-min") : NAN;
    x1 = area ? attr_num(area, "data-x-max") : NAN;
    y0 = area ? attr_num(area, "data-y-min") : NAN;
    y1 = area ? attr_num(area, "data-y-max") : NAN;
    test_int(area && w > 0 && h > 0 && x1 > x0 && y1 > y0, 1,
             "%s: <g class=\"plot-area\"> gives the axes: x %g to %g, y %g to %g", label, x0, x1,
             y0, y1);
    for (i = 0; i < x.n; i++) {
        const xml_el *e = &x.el[i];
        const char *sname = xml_attr(e, "data-series");
        size_t got;
        if (strcmp(e->name, "polyline") != 0 || !has_class(e, "series"))
            continue;
        got = parse_points(xml_attr(e, "points"), xs, ys, ns);
        if (got != ns) {
            bad_count++;
            series++;
            continue;
        }
        for (k = 0; k < ns; k++) {
            const tsg_step *st = tsg_result_step(r, k);
            double value = NAN, hi = -HUGE_VAL, lo = HUGE_VAL, sum = 0;
            size_t j;
            for (j = 0; j < n; j++) {
                double z = st->A[3 * j + 2];
                hi = fmax(hi, z), lo = fmin(lo, z), sum += z;
            }
            switch (which) {
            case TSG_PLOT_HEIGHTS:
                value = series == 0 ? hi : series == 1 ? sum / (double)n : lo;
                break;
            case TSG_PLOT_TIES: /* the series is named after its tie */
                for (j = 0; j < nt && strcmp(tsg_model_tie(m, j)->name, sname ? sname : "") != 0;
                     j++)
                    ;
                value = j < nt ? st->tie_length[j] : NAN;
                break;
            case TSG_PLOT_Z: value = st->A[3 * series + 2]; break;
            case TSG_PLOT_EIGEN:
                value = st->eig && st->neig ? st->eig[0] : NAN; /* ascending */
                break;
            case TSG_PLOT_TENSIONS: /* the series is named after its tie */
                for (j = 0; j < nt && strcmp(tsg_model_tie(m, j)->name, sname ? sname : "") != 0;
                     j++)
                    ;
                value = j < nt ? st->tie_tension[j] : NAN;
                break;
            }
            dev = max_dev(dev, xs[k], left + w * (st->load_factor - x0) / (x1 - x0));
            dev = max_dev(dev, ys[k], top + h * (y1 - value) / (y1 - y0));
        }
        series++;
    }
    test_int((long)series, (long)want, "%s: one <polyline class=\"series\"> per series", label);
    test_int((long)bad_count, 0, "%s: series with other than one point per state (%zu states)",
             label, ns);
    test_abs(dev, 0, PX_TOL,
             "%s: points at (load factor, value) of the result through the "
             "axes, max deviation in px (tol: %%.3f printing)",
             label);
    if (which == TSG_PLOT_EIGEN) {
        /* a marker per change of the stability class, over the two load factors */
        size_t changes = 0, markers = 0, placed = 0;
        for (k = 1; k < ns; k++) {
            const tsg_step *a = tsg_result_step(r, k - 1), *b = tsg_result_step(r, k);
            if (a->stab_class == b->stab_class)
                continue;
            changes++;
            for (i = 0; i < x.n; i++)
                if (strcmp(x.el[i].name, "g") == 0 && has_class(&x.el[i], "marker") &&
                    attr_num(&x.el[i], "data-from") == a->load_factor &&
                    attr_num(&x.el[i], "data-to") == b->load_factor)
                    placed++;
        }
        markers = count_class(&x, "g", "marker");
        test_int((long)markers, (long)changes,
                 "%s: one marker per change of the stability "
                 "class between consecutive states",
                 label);
        test_int((long)placed, (long)changes,
                 "%s: each marker spans the two load factors of "
                 "its change",
                 label);
    }
    xml_free(&x);
    free(xs);
    free(ys);
}

/* ----------------------------------------------------------- the viewer */

static size_t count_str(const char *s, const char *what)
{
    size_t n = 0, len = strlen(what);
    const char *p = s;
    while ((p = strstr(p, what)) != NULL)
        n++, p += len;
    return n;
}

/* The data of the page: the JSON between "var TSG_DATA = " and ";\n". */
static cJSON *viewer_data(const char *html)
{
    const char *a = strstr(html, "var TSG_DATA = "), *b;
    if (!a)
        return NULL;
    a += strlen("var TSG_DATA = ");
    b = strstr(a, "\n};\n");
    if (!b)
        return NULL;
    return cJSON_ParseWithLength(a, (size_t)(b - a) + 2);
}

static void check_viewer(const char *name, const tsg_result *r, const tsg_render_doc *doc)
{
    size_t ns = tsg_result_nsteps(r), n = tsg_model_nstruts(tsg_result_model(r)), j, k;
    const tsg_step *last = tsg_result_step(r, ns - 1);
    tsg_status st;
    job jb;
    char *html;
    cJSON *data, *steps, *A;
    double dev = 0;
    jb.doc = doc, jb.kind = 2;
    html = render_text(&jb, &st);
    test_int(st, TSG_OK, "%s viewer.html: rendered", name);
    if (!html)
        return;
    test_int(strncmp(html, "<!DOCTYPE html>", 15) == 0, 1,
             "%s viewer.html starts with "
             "<!DOCTYPE html>",
             name);
    test_int((long)count_str(html, "<script"), (long)count_str(html, "</script>"),
             "%s viewer.html: as many <script as </script> (%zu)", name,
             count_str(html, "</script>"));
    test_int((long)(count_str(html, "http://") + count_str(html, "https://") -
                    count_str(html, "http://www.w3.org/2000/svg")),
             0, "%s viewer.html: no URL but the SVG namespace (nothing is loaded)", name);
    data = viewer_data(html);
    test_int(data != NULL, 1, "%s viewer.html: the TSG_DATA literal parses as JSON", name);
    steps = cJSON_GetObjectItem(data, "steps");
    test_int(cJSON_GetArraySize(steps), (long)ns, "%s viewer.html: one state per state", name);
    A = cJSON_GetObjectItem(cJSON_GetArrayItem(steps, (int)ns - 1), "A");
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++) {
            cJSON *c = cJSON_GetArrayItem(cJSON_GetArrayItem(A, (int)j), (int)k);
            double ref = last->A[3 * j + k];
            dev = fmax(dev, c ? fabs(c->valuedouble - ref) / fmax(fabs(ref), 1) : HUGE_VAL);
        }
    /* 10 significant digits (docs/render.md) */
    test_le(dev, 1e-9,
            "%s viewer.html: the final tops against the result (relative, "
            "10 digits)",
            name);
    cJSON_Delete(data);
    free(html);
}

/* ----------------------------------------------------------- the examples */

/* ------------------------------------------------ loads and reactions */

/* The screen point an arrow points at: the first point of the path of its
   head ("M X Y ..."), or the centre of the circle of a force seen end on. */
static int arrow_head(const xml_doc *x, size_t g, double *X, double *Y)
{
    size_t i;
    for (i = g + 1; i < x->n; i++) {
        const char *d = xml_attr(&x->el[i], "d");
        if (strcmp(x->el[i].name, "path") == 0 && d)
            return sscanf(d, "M%lf %lf", X, Y) == 2;
        if (strcmp(x->el[i].name, "circle") == 0) {
            *X = attr_num(&x->el[i], "cx"), *Y = attr_num(&x->el[i], "cy");
            return 1;
        }
        if (strcmp(x->el[i].name, "g") == 0)
            return 0;
    }
    return 0;
}

/* The last state's 3D drawing against the solver's result: one load arrow
   per strut whose loads have a force, pointing at E + L u (L = G . F / |F|^2
   of the step's load vector, the point of a single force; u the strut's
   unit vector; written out here from docs/render.md), one reaction arrow per
   strut pointing at its base E, their data-f* the result's forces, and
   data-axial the component of the reaction along E-A (docs/output.md). */
static void check_arrows(const char *name, const tsg_result *r, const tsg_render_doc *doc)
{
    const tsg_model *m = tsg_result_model(r);
    size_t ns = tsg_result_nsteps(r), n = tsg_model_nstruts(m), i, j, nload = 0, nreact = 0;
    const tsg_step *st = tsg_result_step(r, ns - 1);
    size_t want_load = 0, want_react = 0;
    double dev = 0, fdev = 0, adev = 0, scale, ox, oy;
    tsg_render_view view;
    xml_doc x;
    job jb;
    char label[96];
    snprintf(label, sizeof label, "%s arrows of state %zu", name, ns - 1);
    tsg_render_view_default(&view);
    jb.doc = doc, jb.step = ns - 1, jb.view = &view, jb.kind = 0;
    if (!render_svg(&jb, &x, label))
        return;
    scale = attr_num(&x.el[0], "data-scale");
    ox = attr_num(&x.el[0], "data-offset-x");
    oy = attr_num(&x.el[0], "data-offset-y");
    for (j = 0; j < n; j++) {
        const double *F = st->lv + TSG_LV * j + TSG_LV_F, *R = st->reaction_force + 3 * j;
        want_load += F[0] != 0 || F[1] != 0 || F[2] != 0;
        want_react += R[0] != 0 || R[1] != 0 || R[2] != 0;
    }
    for (i = 0; i < x.n; i++) {
        int load = has_class(&x.el[i], "load-arrow"), react = has_class(&x.el[i], "reaction-arrow");
        double X, Y, h, v, p[3], d[3], len = 0, L, f2 = 0, fg = 0, ax = 0;
        const double *E, *A, *F, *G, *R;
        int k;
        if (strcmp(x.el[i].name, "g") != 0 || (!load && !react))
            continue;
        j = (size_t)attr_num(&x.el[i], "data-strut") - 1;
        if (j >= n || !arrow_head(&x, i, &X, &Y)) {
            dev = HUGE_VAL;
            continue;
        }
        E = st->E + 3 * j, A = st->A + 3 * j;
        F = st->lv + TSG_LV * j + TSG_LV_F, G = st->lv + TSG_LV * j + TSG_LV_G;
        R = st->reaction_force + 3 * j;
        for (k = 0; k < 3; k++) {
            d[k] = A[k] - E[k];
            len += d[k] * d[k];
            f2 += F[k] * F[k];
            fg += F[k] * G[k];
            ax += R[k] * d[k];
        }
        len = sqrt(len);
        L = load ? fg / f2 : 0;
        for (k = 0; k < 3; k++)
            p[k] = E[k] + L * d[k] / len;
        doc_projection(view.azimuth_deg, view.elevation_deg, p, &h, &v);
        dev = max_dev(dev, X, ox + scale * h);
        dev = max_dev(dev, Y, oy - scale * v);
        fdev = fmax(fdev, fabs(attr_num(&x.el[i], "data-fz") - (load ? F[2] : R[2])));
        fdev = fmax(fdev, fabs(attr_num(&x.el[i], "data-fx") - (load ? F[0] : R[0])));
        if (react)
            adev = fmax(adev, fabs(attr_num(&x.el[i], "data-axial") - ax / len));
        nload += (size_t)load, nreact += (size_t)react;
    }
    test_int((long)nload, (long)want_load, "%s: one load arrow per strut with a force", label);
    test_int((long)nreact, (long)want_react, "%s: one reaction arrow per strut with a reaction",
             label);
    test_abs(dev, 0, PX_TOL, "%s: load arrows at E + (G.F/|F|^2) u, reactions at E (px)", label);
    test_abs(fdev, 0, 0, "%s: data-fx, data-fz the result's forces (%%.17g)", label);
    test_abs(adev, 0, 1e-12 * 100, "%s: data-axial = R . (A - E) / |A - E|", label);
    xml_free(&x);
}

/* ------------------------------------------------------- a path result */

/* Example 1's path (tsg_path, to load factor 1), written by
   tsg_write_path_json and read back: one state per point, its bases and
   tops those of the model at the point's q (tsg_model_points, to 1e-12), the
   tensions those of the path; one marker per load factor of its events
   (docs/path.md: a bifurcation near 0.9595 and three strut contacts at one
   load factor near 0.98846), the three contacts sharing one label. */
static void check_path(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_path_options po;
    tsg_path_result *pr = NULL;
    tsg_render_doc *doc = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    char msg[256] = "", *buf = NULL;
    size_t len = 0, i, k, n, nt;
    double dev = 0, tdev = 0, *E, *A;
    FILE *f;
    if (!p)
        return;
    tsg_path_options_default(&po);
    tsg_path(p, &po, &pr, msg, sizeof msg);
    test_int(pr != NULL, 1, "example1 path: followed (%s)", pr ? tsg_path_message(pr) : msg);
    if (!pr) {
        tsg_problem_free(p);
        return;
    }
    f = open_memstream(&buf, &len);
    test_int(f && tsg_write_path_json(f, p, pr) == TSG_OK, 1, "example1 path: JSON written");
    if (f)
        fclose(f);
    err[0] = '\0';
    if (buf)
        tsg_render_read_string(buf, len, "path.json", &doc, err, sizeof err);
    test_int(doc != NULL, 1, "example1 path: read back as a picture document (%s)",
             doc ? "ok" : err);
    if (doc) {
        const tsg_model *m = tsg_path_model(pr);
        n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
        E = malloc(6 * n * sizeof *E), A = E + 3 * n;
        test_int(tsg_render_doc_kind(doc), TSG_RENDER_PATH, "example1 path: a path document");
        test_int((long)tsg_render_nsteps(doc), (long)tsg_path_npoints(pr),
                 "example1 path: one state per point");
        for (i = 0; E && i < tsg_path_npoints(pr) && i < doc->nsteps; i++) {
            const tsg_path_point *pt = tsg_path_point_at(pr, i);
            tsg_model_points(m, pt->q, E, A);
            for (k = 0; k < 3 * n; k++) {
                dev = fmax(dev, fabs(doc->steps[i].E[k] - E[k]));
                dev = fmax(dev, fabs(doc->steps[i].A[k] - A[k]));
            }
            tsg_model_tie_lengths(m, pt->q, E); /* nt <= 3n here: 9 ties, 3 struts */
            for (k = 0; k < nt && k < 3 * n; k++)
                tdev = fmax(tdev, fabs(doc->steps[i].length[k] - E[k]));
        }
        free(E);
        test_abs(dev, 0, 1e-12 * 100,
                 "example1 path: bases and tops of every point (mm, "
                 "1e-12 of the strut length)");
        test_abs(tdev, 0, 1e-12 * 100, "example1 path: tie lengths of every point (mm)");
        {
            /* the event markers come first, then the stability changes */
            const rmarker *ev[4] = { NULL, NULL, NULL, NULL };
            size_t nev = 0, nstab = 0;
            for (k = 0; k < doc->nmarkers; k++) {
                if (doc->markers[k].kind == TSG_MARK_EVENT && nev < 4)
                    ev[nev++] = &doc->markers[k];
                nstab += doc->markers[k].kind == TSG_MARK_STABILITY;
            }
            test_int((long)nev, 2,
                     "example1 path: one event marker per load factor of its "
                     "4 events");
            test_int(nev == 2 && strcmp(ev[1]->label, "strut contact \xC3\x97"
                                                      "3") == 0,
                     1,
                     "example1 path: the three contacts share the label \"strut contact x3\" "
                     "(observed \"%s\")",
                     nev > 1 ? ev[1]->label : "");
            test_int(nev == 2 && fabs(ev[0]->from - 0.9594760667) < 1e-9 &&
                         strcmp(ev[0]->label, "bifurcation") == 0,
                     1,
                     "example1 path: the first marker the bifurcation at 0.9594760667 "
                     "(docs/path.md)");
            test_int((long)nstab, 1,
                     "example1 path: one stability marker (minimum to saddle "
                     "between two points)");
        }
        {
            FILE *null = fopen("/dev/null", "w");
            if (null) {
                test_int(tsg_render_node_plot_svg(null, doc, 1, 1, 2), TSG_OK,
                         "example1 path: the node plot of A2 along z");
                test_int(tsg_render_node_plot_svg(null, doc, 3, 1, 2), TSG_EINVAL,
                         "example1 path: a node plot of strut 4 of 3: TSG_EINVAL");
                test_int(tsg_render_node_plot_svg(null, doc, 1, 1, 4), TSG_EINVAL,
                         "example1 path: a node plot of component 4: TSG_EINVAL");
                fclose(null);
            }
        }
    }
    tsg_render_free(doc);
    free(buf);
    tsg_path_result_free(pr);
    tsg_problem_free(p);
}

static void check_example(const char *path, const char *name)
{
    tsg_problem *p = load(path);
    tsg_result *r = NULL;
    tsg_render_doc *doc = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    char msg[256] = "", *json;
    size_t len = 0, ns, w;
    if (!p)
        return; /* load() counted the failure */
    tsg_solve(p, &r, msg, sizeof msg);
    if (!r) {
        test_int(0, 1, "solve %s (%s)", path, msg);
        tsg_problem_free(p);
        return;
    }
    json = result_json(p, r, &len);
    test_int(json && tsg_render_read_string(json, len, name, &doc, err, sizeof err) == TSG_OK, 1,
             "%s: the result JSON reads back (%s)", name, doc ? "ok" : err);
    if (doc) {
        ns = tsg_result_nsteps(r);
        test_int((long)tsg_render_nsteps(doc), (long)ns, "%s: states read", name);
        check_state(name, r, doc, ns - 1, -37.5, 30, 0);
        check_state(name, r, doc, ns - 1, 60, 15, 0);
        check_state(name, r, doc, ns - 1, 0, 90, 1);
        check_frame_overlay_labels(name, r, doc);
        for (w = 0; w < TSG_RENDER_NPLOTS; w++)
            check_plot(name, r, doc, (tsg_render_plot)w);
        check_viewer(name, r, doc);
        check_arrows(name, r, doc);
        if (strcmp(name, "example1") == 0) {
            /* README: a minimum up to 9 N, a saddle at 10 N */
            test_int((long)tsg_render_nmarkers(doc), 1,
                     "example1: one stability marker "
                     "(minimum up to 0.9, saddle at 1: README, tests/test_thesis.c)");
        }
    }
    tsg_render_free(doc);
    free(json);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* ------------------------------------------------ hand-made result files */

/* A result of 3 struts and 3 ties, one state; %s is the ties' tensions and
   the rest is fixed.  T1 pulls, T2 is compressed, T3 is exactly at its free
   length: T2 and T3 are slack (tension <= 0). */
static const char slack_doc[] =
    "{\"status\": \"converged\", \"source\": \"</script><script>alert(1)</script> & <!--\",\n"
    " \"struts\": 3, \"ties_count\": 3, \"steps\": [\n"
    "  {\"load_factor\": 0, \"converged\": true, \"status\": \"success\", \"pi\": 1,\n"
    "   \"E\": [[10, 0, 0], [-5, 8.66, 0], [-5, -8.66, 0]],\n"
    "   \"A\": [[0, 10, 50], [-8.66, -5, 50], [8.66, -5, 50]],\n"
    "   \"ties\": [\n"
    "    {\"name\": \"T1\", \"ends\": [\"A1\", \"A2\"], \"length\": 17.3, \"free_length\": 15, "
    "\"tension\": 2},\n"
    "    {\"name\": \"T2\", \"ends\": [\"A2\", \"A3\"], \"length\": 17.3, \"free_length\": 18, "
    "\"tension\": -0.5},\n"
    "    {\"name\": \"T<3>\", \"ends\": [\"A3\", \"E1\"], \"length\": 17.3, \"free_length\": 17.3, "
    "\"tension\": 0}],\n"
    "   \"stability\": {\"class\": \"minimum\", \"index\": 0, \"eigenvalues\": [1, 2]}}]}\n";

static void check_slack(void)
{
    tsg_render_doc *doc = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    tsg_render_view view;
    xml_doc x;
    job jb;
    size_t i, dashed = 0, plain = 0, slack_ok = 0;
    char *html;
    tsg_status st;
    test_int(
        tsg_render_read_string(slack_doc, strlen(slack_doc), "slack.json", &doc, err, sizeof err),
        TSG_OK, "slack.json (hand-made, tensions 2, -0.5, 0) reads (%s)", err);
    if (!doc)
        return;
    tsg_render_view_default(&view);
    jb.doc = doc, jb.step = 0, jb.view = &view, jb.kind = 0;
    if (render_svg(&jb, &x, "slack.json state 0")) {
        for (i = 0; i < x.n; i++) {
            const xml_el *e = &x.el[i];
            const char *tn = xml_attr(e, "data-tie");
            if (strcmp(e->name, "line") != 0 || !has_class(e, "tie") || !tn)
                continue;
            if (xml_attr(e, "stroke-dasharray"))
                dashed++;
            else
                plain++;
            if (strcmp(tn, "T1") == 0)
                slack_ok += !has_class(e, "slack") && !xml_attr(e, "stroke-dasharray");
            else if (strcmp(tn, "T2") == 0 || strcmp(tn, "T<3>") == 0) /* entity-decoded */
                slack_ok += has_class(e, "slack") && xml_attr(e, "stroke-dasharray") != NULL;
        }
        test_int((long)dashed, 2, "slack.json: the two ties with tension <= 0 are dashed");
        test_int((long)plain, 1, "slack.json: the tie in tension is solid");
        test_int((long)slack_ok, 3,
                 "slack.json: T1 solid; T2 (-0.5) and T<3> (0) class "
                 "\"tie slack\" and dashed");
        xml_free(&x);
    }
    jb.kind = 2;
    html = render_text(&jb, &st);
    if (html) {
        /* the template's own: the data script, the error catcher, the start check */
        test_int((long)count_str(html, "</script>"), 3,
                 "slack.json viewer: a source holding "
                 "</script> does not add a script end tag");
        test_int(strstr(html, "alert(1)</") == NULL && strstr(html, "<!--\"") == NULL, 1,
                 "slack.json viewer: no '</' or '<!--' of the source reaches the page");
        {
            cJSON *data = viewer_data(html), *src = cJSON_GetObjectItem(data, "source");
            test_int(cJSON_IsString(src) &&
                         strcmp(src->valuestring, "</script><script>"
                                                  "alert(1)</script> & <!--") == 0,
                     1,
                     "slack.json viewer: the escaped "
                     "source reads back unchanged");
            cJSON_Delete(data);
        }
        free(html);
    }
    /* a marker added by a later feature is drawn on every plot */
    test_int(tsg_render_add_marker(doc, 0, 0, "limit point"), TSG_OK, "add a point marker");
    test_int(tsg_render_add_marker(doc, 1, 0, "bad"), TSG_EINVAL,
             "a marker with from > to is "
             "TSG_EINVAL");
    jb.kind = 1, jb.plot = TSG_PLOT_Z;
    if (render_svg(&jb, &x, "slack.json plot-z.svg with a marker")) {
        const xml_el *mk = find_class(&x, "g", "marker");
        test_int(mk && strcmp(xml_attr(mk, "data-kind"), "event") == 0, 1,
                 "slack.json plot-z.svg: the added marker is drawn (data-kind \"event\")");
        xml_free(&x);
    }
    tsg_render_free(doc);
}

/* Bad result files: each with its exact message (the faults of the text get
   the JSON input toolkit's, the problem reader's: tests/test_json_in.c). */
static void check_bad(void)
{
    static const struct {
        const char *text, *message;
    } cases[] = {
        { "", "bad.json: (top level): the file is empty (expected a JSON object)" },
        { "[1, 2]", "bad.json: (top level): expected a JSON object (a result of tensegrity solve "
                    "--json), got an array" },
        { "{\n  \"struts\": 3,\n  \"steps\": [\n    {\"load_factor\": 0",
          "bad.json:4:22: invalid JSON: unexpected end of input" },
        { "{\"struts\": 3, \"ties_count\": 0, \"steps\": []} x",
          "bad.json:1:45: invalid JSON: unexpected character 'x' after the end of the "
          "top-level value" },
        { "{\"struts\": 3, \"ties_count\": 0}", "bad.json: (top level): missing \"steps\"" },
        { "{\"struts\": 3, \"ties_count\": 0, \"steps\": []}",
          "bad.json: steps: expected at least one state, got an empty list" },
        { "{\"struts\": 0, \"ties_count\": 0, \"steps\": []}",
          "bad.json: struts: expected an integer >= 1, got 0" },
        { "{\"struts\": 2, \"ties_count\": 0, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0, 0, 0], [1, 0]]}]}",
          "bad.json: steps[0].E[1]: expected 3 numbers [x, y, z], got an array of 2" },
        { "{\"struts\": 4, \"ties_count\": 0, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "
          "\"A\": [[0,0,1],[1,0,1],[2,0,1]]}]}",
          "bad.json: steps[0].A: expected 4 rows [x, y, z] (one per strut), got an array of 3" },
        { "{\"struts\": 1, \"ties_count\": 0, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0,0,0]], \"A\": [[0,null,1]]}]}",
          "bad.json: steps[0].A[0][1]: expected a number, got null" },
        { "{\"struts\": 1, \"ties_count\": 1, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0,0,0]], \"A\": [[0,0,1]], \"ties\": [{\"name\": "
          "\"T1\", "
          "\"ends\": [\"A1\", \"E5\"]}]}]}",
          "bad.json: steps[0].ties[0].ends[1]: strut 5 does not exist (the structure has 1 "
          "strut)" },
        { "{\"struts\": 1, \"ties_count\": 2, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0,0,0]], \"A\": [[0,0,1]], \"ties\": []}]}",
          "bad.json: steps[0].ties: expected 2 ties (ties_count), got 0" },
        { "{\"struts\": 1, \"ties_count\": 0, \"steps\": [{\"load_factor\": 0, \"converged\": "
          "true, "
          "\"status\": \"success\", \"E\": [[0,0,0]], \"A\": [[0,0,1]], \"ties\": [], "
          "\"stability\": {\"class\": \"stable\", \"index\": 0}}]}",
          "bad.json: steps[0].stability.class: expected \"minimum\", \"saddle\", \"maximum\", "
          "\"singular\" or \"unknown\", got \"stable\"" },
        { "{\"struts\": 1, \"ties_count\": 1, \"steps\": ["
          "{\"load_factor\": 0, \"converged\": true, \"status\": \"success\", \"E\": [[0,0,0]], "
          "\"A\": [[0,0,1]], \"ties\": [{\"name\": \"T1\", \"ends\": [\"A1\", \"E1\"], \"length\": "
          "1, "
          "\"free_length\": 1, \"tension\": 0}], \"stability\": {\"class\": \"minimum\", "
          "\"index\": 0}},"
          "{\"load_factor\": 1, \"converged\": true, \"status\": \"success\", \"E\": [[0,0,0]], "
          "\"A\": [[0,0,1]], \"ties\": [{\"name\": \"X1\", \"ends\": [\"A1\", \"E1\"], \"length\": "
          "1, "
          "\"free_length\": 1, \"tension\": 0}], \"stability\": {\"class\": \"minimum\", "
          "\"index\": 0}}]}",
          "bad.json: steps[1].ties[0].name: expected \"T1\" as in steps[0], got \"X1\"" },
        { "{\"struts\": 1, \"struts\": 2}", "bad.json: (top level): key \"struts\" appears twice" },
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        tsg_render_doc *doc = (tsg_render_doc *)&doc; /* must come back NULL */
        char err[TSG_MESSAGE_MAX] = "";
        tsg_status st = tsg_render_read_string(cases[i].text, strlen(cases[i].text), "bad.json",
                                               &doc, err, sizeof err);
        int ok = st == TSG_EPARSE && doc == NULL && strcmp(err, cases[i].message) == 0;
        test_int(ok, 1,
                 "bad result %zu: TSG_EPARSE and the message\n"
                 "      got:      %s\n      expected: %s\n     ",
                 i, err, cases[i].message);
        tsg_render_free(doc);
    }
}

/* Every truncation of a real result is rejected with a message naming the
   file. */
static void check_truncations(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r = NULL;
    char *json, msg[128];
    size_t len = 0, cut, tried = 0, rejected = 0;
    if (!p || tsg_solve(p, &r, msg, sizeof msg) != TSG_OK || !r) {
        test_int(0, 1, "solve problems/example1.json for the truncations");
        tsg_result_free(r);
        tsg_problem_free(p);
        return;
    }
    json = result_json(p, r, &len);
    for (cut = 0; json && cut + 2 < len; cut += 211) {
        tsg_render_doc *doc = NULL;
        char err[TSG_MESSAGE_MAX] = "";
        tried++;
        if (tsg_render_read_string(json, cut, "cut.json", &doc, err, sizeof err) == TSG_EPARSE &&
            !doc && strncmp(err, "cut.json", 8) == 0)
            rejected++;
        tsg_render_free(doc);
    }
    test_int((long)rejected, (long)tried,
             "example1 result cut at every 211th byte: each "
             "rejected with TSG_EPARSE and a message naming the file");
    free(json);
    tsg_result_free(r);
    tsg_problem_free(p);
}

/* Arguments and streams. */
static void check_api(void)
{
    tsg_render_doc *doc = NULL;
    tsg_render_view view;
    char err[TSG_MESSAGE_MAX] = "";
    FILE *ro;
    double p[3] = { 1.5, -2.25, 3.125 }, q[3], h, v;
    double views[][2] = { { -37.5, 30 }, { 0, 0 }, { 90, 45 }, { 200.5, -60 }, { -720, 89 } };
    double dev = 0;
    size_t i;
    job jb;
    char *text;
    tsg_status st;

    /* tsg_render_project is the documented formula */
    for (i = 0; i < sizeof views / sizeof views[0]; i++) {
        tsg_render_view_default(&view);
        view.azimuth_deg = views[i][0], view.elevation_deg = views[i][1];
        tsg_render_project(&view, p, q);
        doc_projection(views[i][0], views[i][1], p, &h, &v);
        dev = fmax(dev, fmax(fabs(q[0] - h), fabs(q[1] - v)));
        {
            double az = views[i][0] * PI_ / 180, el = views[i][1] * PI_ / 180;
            double d = p[0] * cos(el) * sin(az) - p[1] * cos(el) * cos(az) + p[2] * sin(el);
            dev = fmax(dev, fabs(q[2] - d));
        }
    }
    test_abs(dev, 0, 1e-12, "tsg_render_project against the formula of docs/render.md at 5 views");
    tsg_render_view_plan(&view);
    tsg_render_project(&view, p, q);
    test_int(q[0] == p[0] && q[1] == p[1] && q[2] == p[2], 1,
             "the plan view maps (x, y, z) to (x, y, z) exactly (%.17g, %.17g, %.17g)", q[0], q[1],
             q[2]);

    test_int(tsg_render_read_string(slack_doc, strlen(slack_doc), NULL, NULL, err, sizeof err),
             TSG_EINVAL, "no place for the document: TSG_EINVAL");
    test_int(tsg_render_read(NULL, "x", &doc, err, sizeof err), TSG_EINVAL,
             "no stream: TSG_EINVAL");
    ro = fopen("/dev/null", "w");
    if (ro) {
        test_int(tsg_render_read(ro, "write-only", &doc, err, sizeof err), TSG_EIO,
                 "a stream that cannot be read: TSG_EIO (%s)", err);
        fclose(ro);
    }
    if (tsg_render_read_string(slack_doc, strlen(slack_doc), "slack.json", &doc, err, sizeof err) !=
        TSG_OK)
        return;
    tsg_render_view_default(&view);
    jb.doc = doc, jb.view = &view, jb.kind = 0, jb.step = 1;
    text = render_text(&jb, &st);
    test_int(st, TSG_EINVAL, "a state beyond the last: TSG_EINVAL");
    free(text);
    jb.step = 0;
    view.elevation_deg = 100;
    text = render_text(&jb, &st);
    test_int(st, TSG_EINVAL, "elevation 100: TSG_EINVAL");
    free(text);
    view.elevation_deg = 30;
    view.overlay = 1, view.overlay_step = 5;
    text = render_text(&jb, &st);
    test_int(st, TSG_EINVAL, "an overlay state beyond the last: TSG_EINVAL");
    free(text);
    jb.kind = 1, jb.plot = (tsg_render_plot)7;
    text = render_text(&jb, &st);
    test_int(st, TSG_EINVAL, "an unknown plot: TSG_EINVAL");
    free(text);
    ro = fopen("/dev/null", "r");
    if (ro) {
        test_int(tsg_render_html(ro, doc), TSG_EIO, "a stream that cannot be written: TSG_EIO");
        fclose(ro);
    }
    tsg_render_free(doc);
    tsg_render_free(NULL);
}

int main(void)
{
    check_api();
    check_bad();
    check_slack();
    check_truncations();
    check_example("problems/example1.json", "example1");
    check_example("problems/example2.json", "example2");
    check_example("problems/example3.json", "example3");
    check_example("problems/section2_5.json", "section2_5");
    check_path();
    return test_summary("test_render");
}
