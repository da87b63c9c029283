/* SPDX-License-Identifier: MIT */
/* SVG primitives of every drawing and plot (src/render/render_impl.h):
   numbers, attributes, XML text, the <svg>, <text> and <line> elements; the
   colour scales; the numbers of the axes. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_impl.h"

/* ------------------------------------------------------ output primitives */

/* Decimals of every coordinate and length of a drawing (render_impl.h). */
#define SVG_DECIMALS 3

void tsg_svg_px(FILE *out, double x)
{
    if (fabs(x) < 0.5e-3)
        x = 0.0; /* no "-0.000" */
    fprintf(out, "%.*f", SVG_DECIMALS, x);
}

void tsg_svg_attr_px(FILE *out, const char *name, double x)
{
    fprintf(out, " %s=\"", name);
    tsg_svg_px(out, x);
    fputc('"', out);
}

void tsg_svg_box(FILE *out, double x, double y, double w, double h)
{
    tsg_svg_attr_px(out, "x", x);
    tsg_svg_attr_px(out, "y", y);
    tsg_svg_attr_px(out, "width", w);
    tsg_svg_attr_px(out, "height", h);
}

void tsg_svg_attr_g17(FILE *out, const char *name, double x)
{
    fprintf(out, " %s=\"%.17g\"", name, x + 0.0);
}

size_t tsg_svg_utf8_len(const unsigned char *s)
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
    if ((n == 2 && c < 0x80) || (n == 3 && c < 0x800) || (n == 4 && c < 0x10000) || c > 0x10FFFF ||
        (c >= 0xD800 && c <= 0xDFFF))
        return 0;
    return n;
}

void tsg_svg_xml(FILE *out, const char *s)
{
    const unsigned char *p = (const unsigned char *)(s ? s : "");
    while (*p) {
        size_t n = tsg_svg_utf8_len(p);
        switch (*p) {
        case '&': fputs("&amp;", out); break;
        case '<': fputs("&lt;", out); break;
        case '>': fputs("&gt;", out); break;
        case '"': fputs("&quot;", out); break;
        case '\'': fputs("&#39;", out); break;
        default:
            if (n == 0)
                fputs("\xEF\xBF\xBD", out); /* U+FFFD */
            else if (n == 1 && *p < 0x20 && *p != '\t' && *p != '\n')
                fputc(' ', out);
            else
                fwrite(p, 1, n, out);
        }
        p += n ? n : 1;
    }
}

void tsg_svg_num(FILE *out, double x, int digits)
{
    if (!isfinite(x)) {
        fputs("n/a", out);
        return;
    }
    if (x == 0.0)
        x = 0.0;
    fprintf(out, "%.*g", digits, x + 0.0);
}

void tsg_svg_open(FILE *out, double w, double h, const char *cls)
{
    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n", out);
    fputs("<svg xmlns=\"http://www.w3.org/2000/svg\"", out);
    tsg_svg_attr_px(out, "width", w);
    tsg_svg_attr_px(out, "height", h);
    fputs(" viewBox=\"0 0 ", out);
    tsg_svg_px(out, w);
    fputc(' ', out);
    tsg_svg_px(out, h);
    fprintf(out,
            "\" class=\"%s\" font-family=\"DejaVu Sans, Liberation Sans, Arial, "
            "Helvetica, sans-serif\"",
            cls);
}

void tsg_svg_text(FILE *out, double x, double y, const char *attrs, const char *text)
{
    fputs("<text", out);
    tsg_svg_attr_px(out, "x", x);
    tsg_svg_attr_px(out, "y", y);
    fprintf(out, " %s>", attrs);
    tsg_svg_xml(out, text);
    fputs("</text>\n", out);
}

void tsg_svg_text_fit(FILE *out, double x, double y, const char *attrs, const char *text,
                      size_t max_chars)
{
    const unsigned char *p = (const unsigned char *)text;
    size_t chars = 0, bytes = 0, n;
    char *cut;
    while (p[bytes] && chars < max_chars) {
        n = tsg_svg_utf8_len(p + bytes);
        bytes += n ? n : 1;
        chars++;
    }
    if (!p[bytes] || max_chars < 2) {
        tsg_svg_text(out, x, y, attrs, text);
        return;
    }
    /* one character fewer, then the ellipsis */
    while (bytes > 0 && (p[bytes - 1] & 0xC0) == 0x80)
        bytes--;
    if (bytes > 0)
        bytes--;
    cut = malloc(bytes + 4);
    if (!cut) {
        tsg_svg_text(out, x, y, attrs, "");
        return;
    }
    memcpy(cut, text, bytes);
    memcpy(cut + bytes, "\xE2\x80\xA6", 4);
    tsg_svg_text(out, x, y, attrs, cut);
    free(cut);
}

void tsg_svg_line(FILE *out, double x1, double y1, double x2, double y2, const char *attrs)
{
    fputs("<line", out);
    tsg_svg_attr_px(out, "x1", x1);
    tsg_svg_attr_px(out, "y1", y1);
    tsg_svg_attr_px(out, "x2", x2);
    tsg_svg_attr_px(out, "y2", y2);
    fprintf(out, " %s/>\n", attrs);
}

/* --------------------------------------------------- colours and numbers */

const tsg_svg_stop tsg_svg_tension_stops[TSG_SVG_NSTOPS] = {
    { 0.00, { 0x0d, 0x08, 0x87 } }, { 0.25, { 0x6a, 0x00, 0xa8 } }, { 0.50, { 0xb1, 0x2a, 0x90 } },
    { 0.75, { 0xe1, 0x64, 0x62 } }, { 1.00, { 0xfc, 0xa6, 0x36 } },
};

/* Colours of the stability classes, in tsg_doc_stab_names order. */
const char *const tsg_svg_stab_colours[TSG_DOC_NSTAB] = { "#2e8b57", "#d62728", "#9467bd",
                                                          "#ff7f0e", "#8c8c8c" };

void tsg_svg_tension_colour(double t, double tmax, char buf[8])
{
    const tsg_svg_stop *s = tsg_svg_tension_stops;
    double f = tmax > 0 ? t / tmax : 0;
    size_t i;
    double w;
    int c[3], k;
    if (!(f > 0))
        f = 0;
    if (f > 1)
        f = 1;
    for (i = 1; i + 1 < TSG_SVG_NSTOPS && f > s[i].at; i++)
        ;
    w = (f - s[i - 1].at) / (s[i].at - s[i - 1].at);
    for (k = 0; k < 3; k++)
        c[k] = (int)lround((1 - w) * s[i - 1].rgb[k] + w * s[i].rgb[k]);
    snprintf(buf, 8, "#%02x%02x%02x", c[0], c[1], c[2]);
}

double tsg_svg_nice_step(double span, int target)
{
    double raw = span / target, mag, f;
    if (!(raw > 0) || !isfinite(raw))
        return 1;
    mag = pow(10, floor(log10(raw)));
    f = raw / mag;
    return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * mag;
}

void tsg_svg_nice_range(double lo, double hi, double *a, double *b, double *step)
{
    if (!isfinite(lo) || !isfinite(hi)) {
        lo = 0, hi = 1;
    } else if (!(hi > lo)) {
        double d = fabs(lo) > 0 ? 0.05 * fabs(lo) : 0.5;
        lo -= d, hi += d;
    }
    *step = tsg_svg_nice_step(hi - lo, 5);
    *a = floor(lo / *step + 1e-9) * *step;
    *b = ceil(hi / *step - 1e-9) * *step;
    if (!(*b > *a))
        *b = *a + *step;
}

int tsg_svg_step_decimals(double step)
{
    int d = (int)-floor(log10(step) + 1e-9);
    double m = step / pow(10, -d);
    if (fabs(m - 2.5) < 1e-6 || fabs(m - 25) < 1e-6)
        d++;
    return d > 0 ? d : 0;
}

void tsg_svg_tick_label(char *buf, size_t len, double x, int decimals)
{
    if (fabs(x) < 1e-12)
        x = 0;
    snprintf(buf, len, "%.*f", decimals, x + 0.0);
}

/* ---------------------------------------------------------- label boxes */

double tsg_svg_text_width(const char *s, double font_px)
{
    size_t chars = 0;
    for (; *s; s++)
        chars += ((unsigned char)*s & 0xC0) != 0x80;
    return 0.6 * font_px * (double)chars;
}

tsg_svg_rect tsg_svg_text_box(const char *s, double font_px, double x, double y, char anchor)
{
    tsg_svg_rect r;
    double w = tsg_svg_text_width(s, font_px);
    r.x0 = anchor == 'e' ? x - w : anchor == 's' ? x : x - 0.5 * w;
    r.x1 = r.x0 + w;
    r.y0 = y - font_px;
    r.y1 = y + 0.25 * font_px;
    return r;
}

int tsg_svg_rect_clear(const tsg_svg_rect *placed, size_t n, const tsg_svg_rect *r)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (r->x0 < placed[k].x1 && placed[k].x0 < r->x1 && r->y0 < placed[k].y1 &&
            placed[k].y0 < r->y1)
            return 0;
    return 1;
}
