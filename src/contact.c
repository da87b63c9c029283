/* Contact geometry: segment-to-segment distances between strut axes and
   between ties and struts (include/tsg_contact.h). */
#include <math.h>
#include <string.h>

#include "tsg_contact.h"

static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static double clamp01(double x)
{
    return x < 0 ? 0 : x > 1 ? 1 : x;
}

/* Ericson (2005), Section 5.1.9, ClosestPtSegmentSegment, with the
   "parallel" test relative to the segments' lengths. */
double tsg_segment_distance(const double p1[3], const double q1[3], const double p2[3],
                            const double q2[3], double *s_out, double *t_out)
{
    /* below this relative size a segment counts as a point and two
       directions as parallel; it only decides which formula picks the
       closest pair, so any value near round-off serves */
    const double tiny = 1e-14;
    double d1[3], d2[3], r[3], c1[3], c2[3], a, e, f, s, t, scale2;
    int k, point1, point2;
    for (k = 0; k < 3; k++) {
        d1[k] = q1[k] - p1[k];
        d2[k] = q2[k] - p2[k];
        r[k] = p1[k] - p2[k];
    }
    a = dot3(d1, d1);
    e = dot3(d2, d2);
    f = dot3(d2, r);
    scale2 = a + e + dot3(r, r);
    point1 = a <= tiny * tiny * scale2;
    point2 = e <= tiny * tiny * scale2;
    if (point1 && point2) {
        s = t = 0;
    } else if (point1) {
        s = 0;
        t = clamp01(f / e);
    } else {
        double c = dot3(d1, r);
        if (point2) {
            t = 0;
            s = clamp01(-c / a);
        } else {
            double b = dot3(d1, d2), denom = a * e - b * b;
            /* the closest points of the two lines, clamped to the first
               segment; parallel lines (denom ~ 0): any s, take 0 */
            s = denom > tiny * a * e ? clamp01((b * f - c * e) / denom) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = clamp01(-c / a);
            } else if (t > 1) {
                t = 1;
                s = clamp01((b - c) / a);
            }
        }
    }
    for (k = 0; k < 3; k++) {
        c1[k] = p1[k] + s * d1[k];
        c2[k] = p2[k] + t * d2[k];
        c1[k] -= c2[k];
    }
    if (s_out)
        *s_out = s;
    if (t_out)
        *t_out = t;
    return sqrt(dot3(c1, c1));
}

/* Base E and top A of strut j at q (eqs. 3.6, 3.7). */
static void strut_ends(const tsg_model *m, const double *q, size_t j, double E[3], double A[3])
{
    const double *qj = q + TSG_QPS * j;
    double s[3], L = tsg_model_length(m, j);
    int k;
    tsg_strut_direction(qj[TSG_Q_EPS], qj[TSG_Q_BETA], s);
    E[0] = qj[TSG_Q_A];
    E[1] = qj[TSG_Q_B];
    E[2] = 0;
    for (k = 0; k < 3; k++)
        A[k] = E[k] + L * s[k];
}

tsg_status tsg_contact_check(const tsg_model *m, const double *q, double radius,
                             tsg_contact_report *rep)
{
    size_t n, nt, i, j, l;
    if (!m || !q || !rep || !(radius >= 0) || !isfinite(radius))
        return TSG_EINVAL;
    memset(rep, 0, sizeof *rep);
    rep->strut_distance = INFINITY;
    rep->tie_distance = INFINITY;
    n = tsg_model_nstruts(m);
    nt = tsg_model_nties(m);
    for (i = 0; i < n; i++) {
        double Ei[3], Ai[3];
        strut_ends(m, q, i, Ei, Ai);
        for (j = i + 1; j < n; j++) {
            double Ej[3], Aj[3], d;
            strut_ends(m, q, j, Ej, Aj);
            d = tsg_segment_distance(Ei, Ai, Ej, Aj, NULL, NULL);
            if (d < rep->strut_distance) {
                rep->strut_distance = d;
                rep->strut_a = i;
                rep->strut_b = j;
            }
        }
    }
    for (l = 0; l < nt; l++) {
        const tsg_tie *t = tsg_model_tie(m, l);
        double E1[3], A1[3], E2[3], A2[3];
        const double *p, *r;
        strut_ends(m, q, t->strut1, E1, A1);
        strut_ends(m, q, t->strut2, E2, A2);
        p = t->end1 == TSG_TOP ? A1 : E1;
        r = t->end2 == TSG_TOP ? A2 : E2;
        for (j = 0; j < n; j++) {
            double Ej[3], Aj[3], d;
            if (j == t->strut1 || j == t->strut2)
                continue; /* the struts the tie ends on */
            strut_ends(m, q, j, Ej, Aj);
            d = tsg_segment_distance(p, r, Ej, Aj, NULL, NULL);
            if (d < rep->tie_distance) {
                rep->tie_distance = d;
                rep->tie = l;
                rep->tie_strut = j;
            }
        }
    }
    rep->struts_touch = rep->strut_distance < 2 * radius;
    rep->tie_through = rep->tie_distance < radius;
    rep->touching = rep->struts_touch || rep->tie_through;
    return TSG_OK;
}
