/* SPDX-License-Identifier: MIT */
/* The statics module (include/tsg_statics.h) against closed forms and
   independent computations: Maxwell-Calladine counts of prisms, the
   expanded octahedron, trusses and mechanisms (hand counts); the prisms'
   self-stress against tnsgrt's analytic force densities and the expanded
   octahedron's against its derived ratio; the force density matrices'
   eigenvalues against a closed form and against the project's own
   eigenvalue code; force density form-finding against discrete harmonic
   functions; the eigenvalue approach against the closed-form densities;
   invariance under rigid motion and change of unit; prestress design
   checked by a node-by-node balance written here. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/dense.h"
#include "test.h"
#include "tsg_statics.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAXN 64  /* nodes */
#define MAXB 160 /* members */

/* A framework with its storage and the kinds of its members. */
typedef struct {
    size_t n, b;
    double xyz[3 * MAXN];
    size_t ends[2 * MAXB];
    unsigned char fixed[3 * MAXN];
    unsigned char tie[MAXB];
    int kind[MAXB];    /* builder-specific family of each member */
    double qref[MAXB]; /* closed-form force densities, where known */
} frame;

/* The last number of a message "... (member K, VALUE)": VALUE. */
static double last_number(const char *msg)
{
    const char *p = strrchr(msg, ' ');
    if (p && p[1] == '(')
        p++;
    return p ? strtod(p + 1, NULL) : NAN;
}

static tsg_framework fw_of(const frame *f)
{
    tsg_framework w;
    w.nnodes = f->n;
    w.xyz = f->xyz;
    w.nmembers = f->b;
    w.ends = f->ends;
    w.fixed = f->fixed;
    return w;
}

static void add_member(frame *f, size_t i, size_t j, int kind, int tie, double q)
{
    f->ends[2 * f->b] = i;
    f->ends[2 * f->b + 1] = j;
    f->kind[f->b] = kind;
    f->tie[f->b] = (unsigned char)tie;
    f->qref[f->b] = q;
    f->b++;
}

static void set_node(frame *f, size_t i, double x, double y, double z)
{
    f->xyz[3 * i] = x, f->xyz[3 * i + 1] = y, f->xyz[3 * i + 2] = z;
}

/* The minimal Snelson n-prism as tnsgrt builds it (tnsgrt, src/tnsgrt/
   prism.py): bottom nodes 0..n-1 at angles 2 pi i / n, radius rb, z = -h/2;
   top nodes n..2n-1 at alpha + 2 pi i / n, radius rt, z = h/2, with the
   twist alpha = pi/2 - pi/n; bottom strings (i, i+1), top strings, vertical
   strings (i, n+i), bars (i, n+i+1).  qref: tnsgrt's analytic force
   densities with the bars at -1 (rho = rt / rb):
   bottom rho cos(pi/n) / cos(alpha - pi/n), top (1/rho) cos(pi/n) /
   cos(alpha - pi/n), vertical 2 cos(alpha) cos(pi/n) / cos(alpha - pi/n).
   Kinds: 0 bottom, 1 top, 2 vertical, 3 bar. */
static void prism(frame *f, size_t n, double rb, double rt, double h)
{
    const double alpha = M_PI / 2 - M_PI / (double)n, rho = rt / rb;
    const double den = cos(alpha - M_PI / (double)n), cp = cos(M_PI / (double)n);
    size_t i;
    memset(f, 0, sizeof *f);
    f->n = 2 * n;
    for (i = 0; i < n; i++) {
        double a = 2 * M_PI * (double)i / (double)n;
        set_node(f, i, rb * cos(a), rb * sin(a), -h / 2);
        set_node(f, n + i, rt * cos(a + alpha), rt * sin(a + alpha), h / 2);
    }
    for (i = 0; i < n; i++)
        add_member(f, i, (i + 1) % n, 0, 1, rho * cp / den);
    for (i = 0; i < n; i++)
        add_member(f, n + i, n + (i + 1) % n, 1, 1, cp / (rho * den));
    for (i = 0; i < n; i++)
        add_member(f, i, n + i, 2, 1, 2 * cos(alpha) * cp / den);
    for (i = 0; i < n; i++)
        add_member(f, i, n + (i + 1) % n, 3, 0, -1);
}

/* The expanded octahedron with struts of length L: nodes at the cyclic
   permutations of (0, +-L/4, +-L/2) (the vertices of Jessen's orthogonal
   icosahedron), struts joining the nodes that differ in the sign of the
   L/2 coordinate (three parallel pairs, L/2 apart), ties between the nodes
   at distance sqrt(6) L/4 (4 per node, 24).  qref: ties 1, struts -3/2
   (docs/statics.md derives it from one node's balance).  Kinds: 0 tie,
   1 strut. */
static void octahedron(frame *f, double L)
{
    const double b = L / 4, c = L / 2;
    size_t i, j, s1, s2;
    memset(f, 0, sizeof *f);
    for (s1 = 0; s1 < 2; s1++)
        for (s2 = 0; s2 < 2; s2++) {
            double p = s1 ? -b : b, r = s2 ? -c : c;
            set_node(f, f->n++, 0, p, r);
            set_node(f, f->n++, r, 0, p);
            set_node(f, f->n++, p, r, 0);
        }
    for (i = 0; i < f->n; i++)
        for (j = i + 1; j < f->n; j++) {
            double d2 = 0, x;
            size_t c3;
            for (c3 = 0; c3 < 3; c3++) {
                x = f->xyz[3 * j + c3] - f->xyz[3 * i + c3];
                d2 += x * x;
            }
            if (fabs(d2 - L * L) < 1e-9 * L * L)
                add_member(f, i, j, 1, 0, -1.5);
            else if (fabs(d2 - 6 * b * b) < 1e-9 * L * L)
                add_member(f, i, j, 0, 1, 1);
        }
}

/* A tetrahedron (6 members; tie flags: all ties but the last member). */
static void tetrahedron(frame *f)
{
    memset(f, 0, sizeof *f);
    f->n = 4;
    set_node(f, 0, 0, 0, 0), set_node(f, 1, 1.3, 0, 0);
    set_node(f, 2, 0.4, 1.1, 0), set_node(f, 3, 0.5, 0.3, 0.9);
    add_member(f, 0, 1, 0, 1, 0), add_member(f, 0, 2, 0, 1, 0), add_member(f, 0, 3, 0, 1, 0);
    add_member(f, 1, 2, 0, 1, 0), add_member(f, 1, 3, 0, 1, 0), add_member(f, 2, 3, 0, 0, 0);
}

/* A planar square of side a with both diagonals (sides first, ties, qref
   1; diagonals, struts, qref -1: a corner's balance gives the diagonals
   -sqrt(2) times the sides' force), every z held, node 0 pinned in x and
   y, node 1 on a roller in y. */
static void braced_square(frame *f, double a)
{
    size_t i;
    memset(f, 0, sizeof *f);
    f->n = 4;
    set_node(f, 0, 0, 0, 0), set_node(f, 1, a, 0, 0);
    set_node(f, 2, a, a, 0), set_node(f, 3, 0, a, 0);
    for (i = 0; i < 4; i++)
        f->fixed[3 * i + 2] = 1;
    f->fixed[0] = f->fixed[1] = f->fixed[4] = 1;
    for (i = 0; i < 4; i++)
        add_member(f, i, (i + 1) % 4, 0, 1, 1);
    add_member(f, 0, 2, 1, 0, -1), add_member(f, 1, 3, 1, 0, -1);
}

/* Two collinear ties 0-1-2 along x (lengths 1.1 and 1.285), the end nodes
   pinned; qref 1/L (equal tensions). */
static void collinear(frame *f)
{
    size_t i;
    memset(f, 0, sizeof *f);
    f->n = 3;
    set_node(f, 0, 0, 0, 0), set_node(f, 1, 1.1, 0, 0), set_node(f, 2, 2.385, 0, 0);
    for (i = 0; i < 3; i++)
        f->fixed[i] = f->fixed[6 + i] = 1;
    add_member(f, 0, 1, 0, 1, 1 / 1.1), add_member(f, 1, 2, 0, 1, 1 / 1.285);
}

/* R (row-major 3 x 3): the rotation by th about the unit axis ax
   (Rodrigues' formula). */
static void rotation(const double ax[3], double th, double R[9])
{
    double c = cos(th), sn = sin(th), v = 1 - c;
    R[0] = c + ax[0] * ax[0] * v, R[1] = ax[0] * ax[1] * v - ax[2] * sn,
    R[2] = ax[0] * ax[2] * v + ax[1] * sn;
    R[3] = ax[1] * ax[0] * v + ax[2] * sn, R[4] = c + ax[1] * ax[1] * v,
    R[5] = ax[1] * ax[2] * v - ax[0] * sn;
    R[6] = ax[2] * ax[0] * v - ax[1] * sn, R[7] = ax[2] * ax[1] * v + ax[0] * sn,
    R[8] = c + ax[2] * ax[2] * v;
}

/* Applies x -> s R x + d to every node, R the rotation by th about ax. */
static void move(frame *f, const double ax[3], double th, double s, const double d[3])
{
    double R[9];
    size_t i, r;
    rotation(ax, th, R);
    for (i = 0; i < f->n; i++) {
        double p[3];
        for (r = 0; r < 3; r++)
            p[r] = f->xyz[3 * i + r];
        for (r = 0; r < 3; r++)
            f->xyz[3 * i + r] =
                s * (R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2]) + d[r];
    }
}

static double member_length(const frame *f, size_t k)
{
    const double *p = f->xyz + 3 * f->ends[2 * k], *r = f->xyz + 3 * f->ends[2 * k + 1];
    return sqrt((r[0] - p[0]) * (r[0] - p[0]) + (r[1] - p[1]) * (r[1] - p[1]) +
                (r[2] - p[2]) * (r[2] - p[2]));
}

/* The closed-form member forces q L, scaled to unit norm and to the sign of
   the computed t; returns max |t - ref|. */
static double selfstress_error(const frame *f, const double *t)
{
    double ref[MAXB], nrm = 0, dot = 0, err = 0;
    size_t k;
    for (k = 0; k < f->b; k++) {
        ref[k] = f->qref[k] * member_length(f, k);
        nrm += ref[k] * ref[k];
        dot += ref[k] * t[k];
    }
    nrm = sqrt(nrm) * (dot < 0 ? -1 : 1);
    for (k = 0; k < f->b; k++)
        err = fmax(err, fabs(t[k] - ref[k] / nrm));
    return err;
}

/* Analyses f (expects TSG_OK) and checks the counts (s, m, r). */
static tsg_eqmat *counts(const frame *f, size_t s, size_t m, size_t r, const char *what)
{
    tsg_framework w = fw_of(f);
    tsg_eqmat *e = NULL;
    char d[256];
    tsg_status st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    const tsg_eqmat_counts *c;
    if (!test_int(st, TSG_OK, "%s: tsg_eqmat_analyse", what))
        return NULL;
    c = tsg_eqmat_summary(e);
    test_int((long)c->nselfstress, (long)s, "%s: self-stress states s", what);
    test_int((long)c->nmechanisms, (long)m, "%s: mechanisms m", what);
    test_int((long)c->nrigid, (long)r, "%s: rigid motions r", what);
    test_int(c->maxwell, (long)s - (long)m,
             "%s: Maxwell-Calladine b - 3j + c + r = s - m (b %zu, j %zu, c %zu)", what,
             c->nmembers, c->nnodes, c->nsupported);
    test_le(c->rigid_residual, 64 * DBL_EPSILON,
            "%s: rigid motions have zero elongation rate (|A^T v|)", what);
    printf("    %s: rank %zu, sigma_max %.3g, least nonzero %.3g, largest zero %.3g, "
           "tol %.3g\n",
           what, c->rank, c->sigma_max, c->sigma_min_nonzero, c->sigma_max_zero, c->rank_tol);
    return e;
}

/* ------------------------------------------------------------------ */

static void test_prisms(void)
{
    size_t n;
    for (n = 3; n <= 8; n++) {
        frame f;
        tsg_eqmat *e;
        char what[64];
        /* free-standing: j = 2n, b = 4n, c = 0, r = 6: b - 3j + 6 = 6 - 2n
           = s - m; s = 1 (tnsgrt: the minimal prism's unique self-stress)
           so m = 2n - 5 */
        prism(&f, n, 1.37, 1.37, 2.385);
        snprintf(what, sizeof what, "%zu-prism", n);
        e = counts(&f, 1, 2 * n - 5, 6, what);
        if (!e)
            continue;
        test_le(selfstress_error(&f, tsg_eqmat_selfstress(e)), 1e-13,
                "%s: self-stress = tnsgrt's analytic force densities times lengths "
                "(unit norm)",
                what);
        tsg_eqmat_free(e);
    }
    {
        /* unequal radii: tnsgrt's rho terms */
        frame f;
        tsg_eqmat *e;
        prism(&f, 5, 1.1, 1.65, 0.9);
        e = counts(&f, 1, 5, 6, "5-prism, top radius 1.5 x bottom");
        if (e)
            test_le(selfstress_error(&f, tsg_eqmat_selfstress(e)), 1e-13,
                    "5-prism, rho = 1.5: self-stress = tnsgrt's analytic densities");
        tsg_eqmat_free(e);
    }
}

/* A prism whose top is turned 1e-7 rad off the equilibrium twist has no
   exact self-stress: its least singular value is of that order and counts
   as nonzero, so s = 0 and, by b - 3j + 6 = 0 for n = 3, m = 0; with a
   rank_eps that puts the threshold above it (rank_eps max(m, n) eps
   sigma_max ~ 1e-5), the state and the mechanism are counted again.  The
   gap is reported either way. */
static void test_near_singular(void)
{
    frame f;
    tsg_framework w;
    tsg_eqmat *e = NULL;
    tsg_statics_options o;
    char d[256];
    const tsg_eqmat_counts *c;
    size_t i;
    prism(&f, 3, 1.37, 1.37, 2.385);
    for (i = 3; i < 6; i++) {
        double x = f.xyz[3 * i], y = f.xyz[3 * i + 1], th = 1e-7;
        f.xyz[3 * i] = cos(th) * x - sin(th) * y;
        f.xyz[3 * i + 1] = sin(th) * x + cos(th) * y;
    }
    w = fw_of(&f);
    if (tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d) == TSG_OK) {
        c = tsg_eqmat_summary(e);
        test_int((long)(c->nselfstress * 10 + c->nmechanisms), 0,
                 "3-prism 1e-7 rad off its twist: s = 0, m = 0 (s %zu, m %zu)", c->nselfstress,
                 c->nmechanisms);
        test_int(c->sigma_min_nonzero > 1e-9 && c->sigma_min_nonzero < 1e-6, 1,
                 "its least singular value %.3g is reported (of the order of the 1e-7 turn)",
                 c->sigma_min_nonzero);
    }
    tsg_eqmat_free(e);
    tsg_statics_options_default(&o);
    o.rank_eps = 1e9;
    if (tsg_eqmat_analyse(&w, &o, &e, d, sizeof d) == TSG_OK) {
        c = tsg_eqmat_summary(e);
        test_int((long)(c->nselfstress * 10 + c->nmechanisms), 11,
                 "with rank_eps = 1e9 (threshold %.3g) it counts as zero: s = 1, m = 1",
                 c->rank_tol);
    }
    tsg_eqmat_free(e);
}

static void test_octahedron(void)
{
    frame f;
    tsg_eqmat *e;
    octahedron(&f, 2.385);
    test_int((long)f.b, 30, "expanded octahedron: 6 struts + 24 ties");
    /* j = 12, b = 30, c = 0, r = 6: b - 3j + 6 = 0 = s - m; s = 1, m = 1 */
    e = counts(&f, 1, 1, 6, "expanded octahedron");
    if (!e)
        return;
    test_le(selfstress_error(&f, tsg_eqmat_selfstress(e)), 1e-13,
            "expanded octahedron: self-stress = (ties q, struts -3/2 q) times lengths");
    tsg_eqmat_free(e);
}

/* The invariants of an analysis, checked with loops written here: each
   self-stress state has A t = 0 at the free components and unit norm, the
   states are orthogonal; each mechanism and rigid motion has zero
   elongation rate, is zero on the supported components and has unit norm;
   mechanisms are orthogonal to each other and to the rigid motions. */
static void check_bases(const frame *f, const tsg_eqmat *e, const char *what)
{
    const tsg_eqmat_counts *c = tsg_eqmat_summary(e);
    const double *S = tsg_eqmat_selfstress(e), *M = tsg_eqmat_mechanisms(e),
                 *R = tsg_eqmat_rigid(e);
    const size_t n3 = 3 * f->n, b = f->b;
    double worst_bal = 0, worst_orth = 0, worst_rate = 0, worst_fix = 0;
    size_t a, a2, k, i, cc;
    for (a = 0; a < c->nselfstress; a++) {
        double g[3 * MAXN];
        memset(g, 0, sizeof g);
        for (k = 0; k < b; k++) {
            double L = member_length(f, k);
            for (cc = 0; cc < 3; cc++) {
                double u =
                    (f->xyz[3 * f->ends[2 * k + 1] + cc] - f->xyz[3 * f->ends[2 * k] + cc]) / L;
                g[3 * f->ends[2 * k + 1] + cc] += S[a * b + k] * u;
                g[3 * f->ends[2 * k] + cc] -= S[a * b + k] * u;
            }
        }
        for (i = 0; i < n3; i++)
            if (!f->fixed[i])
                worst_bal = fmax(worst_bal, fabs(g[i]));
        for (a2 = 0; a2 <= a; a2++) {
            double d = 0;
            for (k = 0; k < b; k++)
                d += S[a * b + k] * S[a2 * b + k];
            worst_orth = fmax(worst_orth, fabs(d - (a == a2)));
        }
    }
    for (a = 0; a < c->nmechanisms + c->nrigid; a++) {
        const double *v = a < c->nmechanisms ? M + a * n3 : R + (a - c->nmechanisms) * n3;
        for (k = 0; k < b; k++) {
            double L = member_length(f, k), rate = 0;
            for (cc = 0; cc < 3; cc++)
                rate += (f->xyz[3 * f->ends[2 * k + 1] + cc] - f->xyz[3 * f->ends[2 * k] + cc]) /
                        L * (v[3 * f->ends[2 * k + 1] + cc] - v[3 * f->ends[2 * k] + cc]);
            worst_rate = fmax(worst_rate, fabs(rate));
        }
        for (i = 0; i < n3; i++)
            if (f->fixed[i])
                worst_fix = fmax(worst_fix, fabs(v[i]));
        for (a2 = 0; a2 <= a; a2++) {
            const double *w = a2 < c->nmechanisms ? M + a2 * n3 : R + (a2 - c->nmechanisms) * n3;
            double d = 0;
            for (i = 0; i < n3; i++)
                d += v[i] * w[i];
            worst_orth = fmax(worst_orth, fabs(d - (a == a2)));
        }
    }
    /* all of these are round-off of orthonormal SVD vectors: a few tens of
       eps for these sizes */
    test_le(worst_bal, 1e-14, "%s: every self-stress state balances (|A t|, a loop here)", what);
    test_le(worst_rate, 1e-14,
            "%s: every mechanism and rigid motion has zero elongation rate (|A^T v|)", what);
    test_int(worst_fix == 0, 1, "%s: mechanisms and rigid motions are zero at the supports", what);
    test_le(worst_orth, 1e-14,
            "%s: the bases are orthonormal, mechanisms orthogonal to rigid motions", what);
}

/* Trusses and mechanisms whose counts are known by hand (Calladine 1978;
   Pellegrino and Calladine 1986's examples are of this kind). */
static void test_trusses(void)
{
    frame f;
    tsg_eqmat *e;
    const double a = 2.385;
    size_t i;
    /* a free tetrahedron: j = 4, b = 6, b - 3j + 6 = 0, statically and
       kinematically determinate */
    tetrahedron(&f);
    e = counts(&f, 0, 0, 6, "free tetrahedron");
    if (e)
        check_bases(&f, e, "free tetrahedron");
    tsg_eqmat_free(e);

    /* a planar square with both diagonals, every z held, node 0 pinned in
       x and y, node 1 on a roller in y: c = 7, 3j - c = 5, b = 6, the
       in-plane rigid motions removed (r = 0): s - m = 1, and the square
       with both diagonals has one self-stress (sides t, diagonals
       -sqrt(2) t from a corner's balance), m = 0 */
    braced_square(&f, a);
    e = counts(&f, 1, 0, 0, "braced square (planar, supported)");
    if (e) {
        check_bases(&f, e, "braced square");
        test_le(selfstress_error(&f, tsg_eqmat_selfstress(e)), 1e-14,
                "braced square: self-stress sides t, diagonals -sqrt(2) t");
    }
    tsg_eqmat_free(e);
    /* one diagonal: b = 5 = 3j - c, determinate */
    f.b = 5;
    e = counts(&f, 0, 0, 0, "square with one diagonal");
    tsg_eqmat_free(e);
    /* no diagonal: b = 4, s - m = -1: the shear mechanism, in which nodes 2
       and 3 move together along x (bars 0-1, 1-2 and 3-0 hold node 1 and
       the y of nodes 2 and 3): the mode (v2x, v3x) = (1, 1) / sqrt(2) */
    f.b = 4;
    e = counts(&f, 0, 1, 0, "square without diagonals");
    if (e) {
        const double *v = tsg_eqmat_mechanisms(e);
        double err = 0;
        for (i = 0; i < 12; i++)
            err = fmax(err, fabs(v[i] - ((i == 6 || i == 9) ? 1 / sqrt(2.0) : 0)));
        check_bases(&f, e, "square mechanism");
        test_le(err, 1e-15, "square without diagonals: the shear mode v2x = v3x = 1/sqrt(2)");
    }
    tsg_eqmat_free(e);

    /* two collinear bars between pinned ends (Calladine 1978's example of
       Maxwell's rule failing): j = 3, b = 2, c = 6, r = 0 (the rotation
       about the line moves no node); b - 3j + c = -1 = s - m, yet s = 1
       (equal tensions) and m = 2 (the middle node's y and z) */
    collinear(&f);
    e = counts(&f, 1, 2, 0, "two collinear bars, ends pinned");
    if (e) {
        const double *v = tsg_eqmat_mechanisms(e);
        double err = 0, p;
        check_bases(&f, e, "collinear bars");
        test_le(selfstress_error(&f, tsg_eqmat_selfstress(e)), 1e-15,
                "collinear bars: the self-stress is equal tensions");
        /* the modes span the middle node's y and z: the projector onto them */
        for (i = 0; i < 9; i++) {
            size_t j;
            for (j = 0; j < 9; j++) {
                p = v[i] * v[j] + v[9 + i] * v[9 + j];
                err = fmax(err, fabs(p - ((i == j && (i == 4 || i == 5)) ? 1 : 0)));
            }
        }
        test_le(err, 1e-15, "collinear bars: the mechanisms span the middle node's y and z");
    }
    tsg_eqmat_free(e);
    /* in the plane (the middle node's z held too): m = 1 */
    f.fixed[5] = 1;
    e = counts(&f, 1, 1, 0, "two collinear bars in the plane");
    tsg_eqmat_free(e);
    /* free in space: no self-stress (equal tensions would need the
       supports), the rigid motions number 5 (a rotation about the line
       moves nothing), m = 2: b - 3j + r = 2 - 9 + 5 = -2 = s - m */
    memset(f.fixed, 0, sizeof f.fixed);
    e = counts(&f, 0, 2, 5, "two collinear bars, free");
    if (e)
        check_bases(&f, e, "free collinear bars");
    tsg_eqmat_free(e);
}

/* The rigid motions that supports leave: r = 6 - (motions they stop). */
static void test_supports(void)
{
    frame f;
    tsg_eqmat *e;
    size_t i;
    /* a 3-prism on the floor (the bottom nodes' z held): x and y
       translations and the rotation about z remain (r = 3); c = 3, so
       b - 3j + c + r = 12 - 18 + 6 = 0 = s - m with s = m = 1 */
    prism(&f, 3, 1.37, 1.37, 2.385);
    for (i = 0; i < 3; i++)
        f.fixed[3 * i + 2] = 1;
    e = counts(&f, 1, 1, 3, "3-prism on the floor (bottom z held)");
    if (e)
        check_bases(&f, e, "3-prism on the floor");
    tsg_eqmat_free(e);
    /* one node pinned: the three rotations about it remain */
    memset(f.fixed, 0, sizeof f.fixed);
    f.fixed[0] = f.fixed[1] = f.fixed[2] = 1;
    e = counts(&f, 1, 1, 3, "3-prism, node 0 pinned");
    tsg_eqmat_free(e);
    /* two nodes pinned: the rotation about the line through them remains
       (r = 1); the ring tie between the two pinned nodes has a zero column
       in A (both its ends held), a self-stress state on its own carried by
       the reactions: s = 2, and b - 3j + c + r = 12 - 18 + 6 + 1 = 1 =
       s - m gives m = 1 (the prism's mechanism) */
    f.fixed[3] = f.fixed[4] = f.fixed[5] = 1;
    e = counts(&f, 2, 1, 1, "3-prism, nodes 0 and 1 pinned");
    if (e)
        check_bases(&f, e, "3-prism, two pins");
    tsg_eqmat_free(e);
    /* the three bottom nodes pinned (not collinear): r = 0, c = 9; the
       three bottom ties have zero columns (three states), and the prism's
       own self-stress restricted to the top nodes, with reactions in place
       of the bottom ties, is a fourth: s = 4; b - 3j + c + r = 3 = s - m
       gives m = 1 (the prism's twist needs no motion of the bottom) */
    f.fixed[6] = f.fixed[7] = f.fixed[8] = 1;
    e = counts(&f, 4, 1, 0, "3-prism, the three bottom nodes pinned");
    if (e)
        check_bases(&f, e, "3-prism, bottom pinned");
    tsg_eqmat_free(e);
}

/* ------------------------------------------------------------------ */
/* Stability */

/* sum_k q_k |v_j - v_i|^2: the stress matrix's quadratic form, here. */
static double stress_form(const frame *f, const double *t, const double *v)
{
    double s = 0;
    size_t k, c;
    for (k = 0; k < f->b; k++) {
        double d2 = 0;
        for (c = 0; c < 3; c++) {
            double d = v[3 * f->ends[2 * k + 1] + c] - v[3 * f->ends[2 * k] + c];
            d2 += d * d;
        }
        s += t[k] / member_length(f, k) * d2;
    }
    return s;
}

static int cmp_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

static void test_stability(void)
{
    frame f;
    tsg_eqmat *e;
    tsg_prestress_stability_info pi;
    tsg_super_stability_info si;
    char d[256];
    double t[MAXB], eig[3 * MAXN];
    size_t n, k;
    for (n = 3; n <= 8; n++) {
        const size_t m = 2 * n - 5;
        double trace = 0, sum = 0, ref[2 * MAXN], big = 0, err = 0, s1 = sin(M_PI / (double)n);
        size_t a;
        prism(&f, n, 1.37, 1.37, 2.385);
        e = counts(&f, 1, m, 6, "prism");
        if (!e)
            continue;
        for (k = 0; k < f.b; k++)
            t[k] = f.qref[k] * member_length(&f, k);
        test_int(tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d), TSG_OK,
                 "%zu-prism: prestress stability of tnsgrt's self-stress", n);
        test_int(pi.prestress_stable, 1, "%zu-prism: prestress stable (least eigenvalue %.6g)", n,
                 pi.eig_min);
        /* the trace of M^T K M: the sum of the quadratic forms of the modes */
        for (a = 0; a < m; a++) {
            trace += eig[a];
            sum += stress_form(&f, t, tsg_eqmat_mechanisms(e) + a * 6 * n);
        }
        test_rel(trace, sum, 1e-13,
                 "%zu-prism: sum of the eigenvalues = sum of q |dv|^2 over the modes", n);
        /* super stability: Omega's eigenvalues in closed form.  Omega is
           block-circulant; Fourier mode k (s_k = |sin(pi k / n)|) gives the
           2 x 2 block [4 qr s_k^2, qv (1 - w^k); conj, 4 qr s_k^2] (the
           vertical and bar densities cancel on the diagonal), eigenvalues
           4 qr s_k^2 +- 2 qv s_k, with tnsgrt's qr = 1 / (2 s_1), qv = 1:
           (2 s_k / s_1) (s_k +- s_1): four zeros (k = 0 twice, k = 1 and
           n - 1 once), the rest positive */
        test_int(tsg_eqmat_super_stability(e, t, f.tie, NULL, eig, &si, d, sizeof d), TSG_OK,
                 "%zu-prism: super stability", n);
        for (k = 0; k < n; k++) {
            double sk = fabs(sin(M_PI * (double)k / (double)n));
            ref[2 * k] = 2 * sk / s1 * (sk + s1);
            ref[2 * k + 1] = 2 * sk / s1 * (sk - s1);
        }
        qsort(ref, 2 * n, sizeof *ref, cmp_double);
        for (k = 0; k < 2 * n; k++)
            big = fmax(big, fabs(ref[k]));
        for (k = 0; k < 2 * n; k++)
            err = fmax(err, fabs(eig[k] - ref[k]));
        test_le(err / big, 1e-13,
                "%zu-prism: eigenvalues of Omega = (2 s_k / s_1)(s_k +- s_1) (relative)", n);
        printf("    %zu-prism: Omega's four least |eigenvalues| up to %.3g, the next %.3g, zero "
               "tolerance %.3g\n",
               n, fmax(fmax(fabs(eig[0]), fabs(eig[1])), fmax(fabs(eig[2]), fabs(eig[3]))), eig[4],
               si.eig_tol);
        test_int((long)si.nzero, 4, "%zu-prism: Omega has nullity d + 1 = 4", n);
        test_int((long)si.nneg, 0, "%zu-prism: Omega is positive semidefinite", n);
        test_int((long)si.affine_rank, 4, "%zu-prism: the nodes span 3D affinely", n);
        test_int((long)si.conic_rank, 6, "%zu-prism: member directions on no conic at infinity", n);
        test_int(si.super_stable, 1,
                 "%zu-prism: super stable (Connelly and Terrell 1995: every minimal prism)", n);
        /* the stress reversed: ties compressed, Omega negative semidefinite */
        for (k = 0; k < f.b; k++)
            t[k] = -t[k];
        tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d);
        test_int(pi.prestress_stable, 0,
                 "%zu-prism, stress reversed: not prestress stable (least %.6g)", n, pi.eig_min);
        tsg_eqmat_super_stability(e, t, f.tie, NULL, NULL, &si, d, sizeof d);
        test_int(si.super_stable == 0 && si.ties_in_tension == 0 && si.nneg == 2 * n - 4, 1,
                 "%zu-prism, stress reversed: not super stable (%zu negative eigenvalues, a tie "
                 "compressed)",
                 n, si.nneg);
        tsg_eqmat_free(e);
    }

    /* the expanded octahedron: Omega's eigenvalues by LAPACK against the
       project's own QR iteration (src/linalg/dense.c); super stable */
    octahedron(&f, 2.385);
    e = counts(&f, 1, 1, 6, "expanded octahedron");
    if (e) {
        double W[MAXN * MAXN], work[3 * MAXN], mine[MAXN], big = 0, err = 0;
        size_t i;
        for (k = 0; k < f.b; k++)
            t[k] = f.qref[k] * member_length(&f, k);
        test_int(tsg_eqmat_super_stability(e, t, f.tie, NULL, eig, &si, d, sizeof d), TSG_OK,
                 "expanded octahedron: super stability");
        memset(W, 0, sizeof W);
        for (k = 0; k < f.b; k++) {
            size_t p = f.ends[2 * k], r = f.ends[2 * k + 1];
            double q = f.qref[k];
            W[p * f.n + p] += q, W[r * f.n + r] += q, W[p * f.n + r] -= q, W[r * f.n + p] -= q;
        }
        tsg_symm_eigenvalues(W, f.n, work, mine);
        qsort(mine, f.n, sizeof *mine, cmp_double);
        for (i = 0; i < f.n; i++)
            big = fmax(big, fabs(mine[i]));
        for (i = 0; i < f.n; i++)
            err = fmax(err, fabs(mine[i] - eig[i]));
        test_le(
            err / big, 1e-13,
            "expanded octahedron: eigenvalues of Omega, LAPACK = src/linalg/dense.c (relative)");
        test_int((long)si.nzero, 4, "expanded octahedron: nullity of Omega 4");
        test_int(si.super_stable, 1,
                 "expanded octahedron: super stable (psd %d, affine %zu, "
                 "conic %zu)",
                 si.psd, si.affine_rank, si.conic_rank);
        test_int(tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d), TSG_OK,
                 "expanded octahedron: prestress stability");
        test_rel(eig[0], stress_form(&f, t, tsg_eqmat_mechanisms(e)), 1e-13,
                 "expanded octahedron: the mechanism's eigenvalue = sum q |dv|^2");
        test_int(pi.prestress_stable, 1, "expanded octahedron: prestress stable");
    }
    tsg_eqmat_free(e);

    /* the collinear bars in tension t: the two modes are the middle node's
       y and z, each stiffened by t / L1 + t / L2 (a pretensioned string) */
    collinear(&f);
    e = counts(&f, 1, 2, 0, "collinear bars");
    if (e) {
        t[0] = t[1] = 7.5;
        tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d);
        test_rel(eig[0], 7.5 / 1.1 + 7.5 / 1.285, 1e-14, "pretensioned string: eigenvalue 1");
        test_rel(eig[1], 7.5 / 1.1 + 7.5 / 1.285, 1e-14, "pretensioned string: eigenvalue 2");
        test_int(pi.prestress_stable == 1 && pi.first_order_rigid == 0, 1,
                 "pretensioned string: prestress stable, not first-order rigid");
        t[0] = t[1] = -7.5;
        tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d);
        test_int(pi.prestress_stable, 0, "compressed pair of collinear bars: unstable");
        t[0] = 7.5;
        t[1] = 7;
        test_int(tsg_eqmat_prestress_stability(e, t, NULL, eig, &pi, d, sizeof d), TSG_EINVAL,
                 "unequal forces on the collinear bars are refused: not a self-stress");
        /* the message ends with the imbalance |7.5 - 7| / 7.5, to its 6 digits */
        test_rel(last_number(d), 0.5 / 7.5, 1e-6, "the refusal reports the imbalance (%s)", d);
        /* a supported self-stress is not free-standing: super stability refuses */
        t[0] = t[1] = 7.5;
        test_int(tsg_eqmat_super_stability(e, t, NULL, NULL, NULL, &si, d, sizeof d), TSG_EINVAL,
                 "super stability refuses a self-stress carried by reactions");
    }
    tsg_eqmat_free(e);

    /* the braced square: m = 0, first-order rigid; free in the plane of
       space its Omega has nullity 3 and its nodes span a plane */
    braced_square(&f, 2);
    e = counts(&f, 1, 0, 0, "braced square");
    if (e) {
        for (k = 0; k < f.b; k++)
            t[k] = f.qref[k] * member_length(&f, k);
        tsg_eqmat_prestress_stability(e, t, NULL, NULL, &pi, d, sizeof d);
        test_int(pi.first_order_rigid == 1 && pi.prestress_stable == 1, 1,
                 "braced square: first-order rigid");
        tsg_eqmat_super_stability(e, t, f.tie, NULL, NULL, &si, d, sizeof d);
        test_int(si.nzero == 3 && si.affine_rank == 3 && !si.super_stable, 1,
                 "braced square: Omega nullity %zu (d + 1 in the plane), affine rank %zu: not "
                 "super stable in 3D",
                 si.nzero, si.affine_rank);
    }
    tsg_eqmat_free(e);
}

/* ------------------------------------------------------------------ */
/* Force density form-finding */

/* The k x k square net of spacing h, members along x of density qx and
   along y of density qy, the boundary fixed on z = c (qy x^2 - qx y^2) +
   c2 x y: with uniform densities per direction the balance of an interior
   node is qx (second difference in x) + qy (second difference in y) = 0,
   which x, y (linear) and that z satisfy exactly (the second differences
   of x^2 and y^2 are 2 h^2, of x y zero): the interior takes those values
   too (a discrete harmonic function).  Returns the largest error relative
   to the largest |z|; *st the status, *info the info. */
static double net_error(size_t k, double h, double qx, double qy, size_t dense_max,
                        const double shift[3], tsg_status *st, tsg_formfind_info *info)
{
    const size_t n = k * k, b = 2 * k * (k - 1);
    const double c = 0.37, c2 = -0.21;
    double *xyz = malloc(3 * n * sizeof *xyz), *q = malloc(b * sizeof *q), err = 0, zmax = 0;
    size_t *ends = malloc(2 * b * sizeof *ends), i, j, m = 0;
    unsigned char *fix = malloc(n);
    tsg_statics_options o;
    char d[256];
    tsg_statics_options_default(&o);
    o.dense_max = dense_max;
    for (j = 0; j < k; j++)
        for (i = 0; i < k; i++) {
            size_t p = j * k + i;
            double x = h * (double)i - 0.5, y = h * (double)j + 0.25;
            fix[p] = i == 0 || j == 0 || i == k - 1 || j == k - 1;
            xyz[3 * p] = fix[p] ? x + shift[0] : NAN;
            xyz[3 * p + 1] = fix[p] ? y + shift[1] : NAN;
            xyz[3 * p + 2] = fix[p] ? c * (qy * x * x - qx * y * y) + c2 * x * y + shift[2] : NAN;
            if (i + 1 < k)
                ends[2 * m] = p, ends[2 * m + 1] = p + 1, q[m++] = qx;
            if (j + 1 < k)
                ends[2 * m] = p, ends[2 * m + 1] = p + k, q[m++] = qy;
        }
    *st = tsg_formfind(n, b, ends, q, fix, &o, xyz, info, d, sizeof d);
    for (j = 0; j < k; j++)
        for (i = 0; i < k; i++) {
            size_t p = j * k + i;
            double x = h * (double)i - 0.5, y = h * (double)j + 0.25;
            double z = c * (qy * x * x - qx * y * y) + c2 * x * y;
            zmax = fmax(zmax, fabs(z));
            err = fmax(err, fabs(xyz[3 * p] - shift[0] - x));
            err = fmax(err, fabs(xyz[3 * p + 1] - shift[1] - y));
            err = fmax(err, fabs(xyz[3 * p + 2] - shift[2] - z));
        }
    free(xyz);
    free(q);
    free(ends);
    free(fix);
    return err / zmax;
}

static void test_formfind(void)
{
    tsg_formfind_info info;
    char d[256];
    tsg_status st;
    const double none[3] = { 0, 0, 0 }, far[3] = { 1234.5, -678.25, 91.125 };
    double err;
    {
        /* one free node joined to four fixed ones: the weighted mean
           x = sum q_k x_k / sum q_k */
        double xyz[15] = { NAN, NAN, NAN, 1.2,  -0.4, 2.0,  -0.7, 1.9,
                           0.3, 2.6, 2.2, -1.1, 0.1,  -1.5, -0.8 };
        const double q[4] = { 1.3, 0.7, 2.1, 0.4 };
        const size_t ends[8] = { 0, 1, 2, 0, 0, 3, 4, 0 };
        const unsigned char fix[5] = { 0, 1, 1, 1, 1 };
        double ref[3] = { 0, 0, 0 }, sq = 4.5, worst = 0;
        size_t c, k2;
        for (c = 0; c < 3; c++) {
            for (k2 = 0; k2 < 4; k2++)
                ref[c] += q[k2] * xyz[3 * (k2 + 1) + c];
            ref[c] /= sq;
        }
        st = tsg_formfind(5, 4, ends, q, fix, NULL, xyz, &info, d, sizeof d);
        for (c = 0; c < 3; c++)
            worst = fmax(worst, fabs(xyz[c] - ref[c]));
        test_int(st, TSG_OK, "force density, one free node: TSG_OK");
        test_le(worst, 4 * DBL_EPSILON * 3, "one free node: the weighted mean of its neighbours");
    }
    err = net_error(9, 0.37, 1.7, 0.6, 2000, none, &st, &info);
    test_int(st == TSG_OK && !info.sparse && info.nneg == 0, 1,
             "9 x 9 net, dense: TSG_OK, positive definite");
    test_le(err, 1e-14,
            "9 x 9 net (dense LDL^T): the discrete harmonic z = c (qy x^2 - qx y^2) + "
            "c2 x y, relative");
    test_le(info.imbalance, 1e-13, "9 x 9 net: the result balances (relative imbalance)");
    err = net_error(41, 0.07, 1.7, 0.6, 100, none, &st, &info);
    test_int(st == TSG_OK && info.sparse && info.nneg == 0, 1,
             "41 x 41 net, sparse (CHOLMOD): TSG_OK, positive definite");
    test_le(err, 1e-13, "41 x 41 net (CHOLMOD): the discrete harmonic solution, relative");
    err = net_error(41, 0.07, 1.7, 0.6, 100, far, &st, &info);
    test_le(err, 1e-11,
            "41 x 41 net moved by (1234.5, -678.25, 91.125): the same shape moved "
            "(relative to z, which the offsets exceed by 10^5)");
    {
        /* a chain fixed - a - b - fixed with densities (1, -3, 1): D_ff =
           [[-2, 3], [3, -2]] (eigenvalues 1 and -5), indefinite: solved, by
           Cramer's rule here */
        double xyz[12] = { NAN, NAN, NAN, NAN, NAN, NAN, 0, 0, 0, 3, 1, -2 };
        const double q[3] = { 1, -3, 1 };
        const size_t ends[6] = { 2, 0, 0, 1, 1, 3 };
        const unsigned char fix[4] = { 0, 0, 1, 1 };
        double worst = 0;
        size_t c;
        st = tsg_formfind(4, 3, ends, q, fix, NULL, xyz, &info, d, sizeof d);
        test_int(st == TSG_OK && info.nneg == 1, 1,
                 "indefinite D_ff: solved, one negative pivot reported");
        for (c = 0; c < 3; c++) {
            /* -2 a + 3 b = q x2 = x2, 3 a - 2 b = x3 (the fixed ends' terms) */
            double r1 = xyz[6 + c], r2 = xyz[9 + c], det = 4 - 9;
            double a = (r1 * -2 - 3 * r2) / det, bb = (-2 * r2 - 3 * r1) / det;
            worst = fmax(worst, fmax(fabs(xyz[c] - a), fabs(xyz[3 + c] - bb)));
        }
        test_le(worst, 1e-15, "indefinite D_ff: the solution of the 2 x 2 system");
    }
    {
        /* an indefinite D_ff on a 12 x 12 net (every fifth member at -0.8):
           the dense Bunch-Kaufman LDL^T and CHOLMOD's LDL^T without pivoting
           give the same coordinates and the same inertia (Sylvester's law) */
        const size_t k = 12, n = k * k, b = 2 * k * (k - 1);
        double xyz[2][3 * 144], q[264], worst = 0, big = 0;
        size_t ends[2 * 264], m = 0, i, j, pass, nneg[2] = { 0, 0 };
        unsigned char fix[144];
        tsg_status sts[2];
        for (j = 0; j < k; j++)
            for (i = 0; i < k; i++) {
                size_t p = j * k + i;
                fix[p] = i == 0 || j == 0 || i == k - 1 || j == k - 1;
                if (i + 1 < k)
                    ends[2 * m] = p, ends[2 * m + 1] = p + 1, m++;
                if (j + 1 < k)
                    ends[2 * m] = p, ends[2 * m + 1] = p + k, m++;
            }
        for (m = 0; m < b; m++)
            q[m] = m % 5 == 0 ? -0.8 : 1 + 0.01 * (double)(m % 7);
        for (pass = 0; pass < 2; pass++) {
            tsg_statics_options o;
            tsg_statics_options_default(&o);
            o.dense_max = pass ? 0 : n;
            for (j = 0; j < k; j++)
                for (i = 0; i < k; i++) {
                    size_t p = j * k + i;
                    xyz[pass][3 * p] = (double)i, xyz[pass][3 * p + 1] = (double)j;
                    xyz[pass][3 * p + 2] = fix[p] ? sin((double)(i + 2 * j)) : 0;
                }
            sts[pass] = tsg_formfind(n, b, ends, q, fix, &o, xyz[pass], &info, d, sizeof d);
            nneg[pass] = info.nneg;
        }
        for (i = 0; i < 3 * n; i++) {
            worst = fmax(worst, fabs(xyz[0][i] - xyz[1][i]));
            big = fmax(big, fabs(xyz[0][i]));
        }
        test_int(sts[0] == TSG_OK && sts[1] == TSG_OK && nneg[0] > 0 && nneg[0] == nneg[1], 1,
                 "indefinite 12 x 12 net: dense and CHOLMOD both solve it, %zu and %zu negative "
                 "pivots",
                 nneg[0], nneg[1]);
        /* two solves of one system differ by about cond(D_ff) eps */
        test_le(worst / big, 1e-12, "indefinite net: dense and CHOLMOD agree (relative)");
    }
    {
        /* densities that cancel at the free node: D_ff = 0 */
        double xyz[9] = { 5, 5, 5, 1, 0, 0, 0, 1, 0 };
        const double q[2] = { 1, -1 };
        const size_t ends[4] = { 0, 1, 0, 2 };
        const unsigned char fix[3] = { 0, 1, 1 };
        st = tsg_formfind(3, 2, ends, q, fix, NULL, xyz, &info, d, sizeof d);
        test_int(st == TSG_ESINGULAR && xyz[0] == 5 && info.nzero == 1, 1,
                 "cancelling densities: TSG_ESINGULAR, the coordinates left as they were");
    }
    {
        /* two free nodes joined only to each other: no fixed node holds them */
        double xyz[12] = { 0, 0, 0, 1, 1, 1, 2, 0, 0, 3, 0, 0 };
        const double q[2] = { 1, 1 };
        const size_t ends[4] = { 0, 1, 2, 3 };
        const unsigned char fix[4] = { 0, 0, 1, 1 };
        size_t k2;
        for (k2 = 0; k2 < 2; k2++) {
            tsg_statics_options o;
            tsg_statics_options_default(&o);
            o.dense_max = k2 ? 0 : 10;
            st = tsg_formfind(4, 2, ends, q, fix, &o, xyz, &info, d, sizeof d);
            test_int(st, TSG_ESINGULAR, "a free pair joined to no fixed node (%s): singular",
                     k2 ? "CHOLMOD" : "dense");
        }
    }
    {
        const size_t bad[2] = { 0, 7 };
        const double q[1] = { 1 };
        double xyz[6] = { 0, 0, 0, 1, 1, 1 };
        const unsigned char fix[2] = { 0, 1 };
        st = tsg_formfind(2, 1, bad, q, fix, NULL, xyz, &info, d, sizeof d);
        test_int(st == TSG_EINVAL && strstr(d, "(member 1, node 8)") != NULL, 1,
                 "force density: a member end out of range is refused, member 1 and node 8 "
                 "named (%s)",
                 d);
    }
}

/* The least-squares affine map from the shape s (n x 3) to p (n x 3), by
   the normal equations of [s 1] solved here by Gaussian elimination;
   returns the largest residual relative to the largest |p - mean p|. */
static double affine_fit(const double *s, const double *p, size_t n)
{
    double G[4][4] = { { 0 } }, R[4][3] = { { 0 } }, mean[3] = { 0, 0, 0 }, big = 0, err = 0;
    size_t i, j, l, c;
    for (i = 0; i < n; i++) {
        double a[4] = { s[3 * i], s[3 * i + 1], s[3 * i + 2], 1 };
        for (j = 0; j < 4; j++) {
            for (l = 0; l < 4; l++)
                G[j][l] += a[j] * a[l];
            for (c = 0; c < 3; c++)
                R[j][c] += a[j] * p[3 * i + c];
        }
        for (c = 0; c < 3; c++)
            mean[c] += p[3 * i + c] / (double)n;
    }
    for (j = 0; j < 4; j++) /* Gauss-Jordan without pivoting: G is SPD */
        for (l = 0; l < 4; l++)
            if (l != j) {
                double f = G[l][j] / G[j][j];
                for (i = 0; i < 4; i++)
                    G[l][i] -= f * G[j][i];
                for (c = 0; c < 3; c++)
                    R[l][c] -= f * R[j][c];
            }
    for (i = 0; i < n; i++)
        for (c = 0; c < 3; c++) {
            double v = R[3][c] / G[3][3];
            for (j = 0; j < 3; j++)
                v += s[3 * i + j] * R[j][c] / G[j][j];
            err = fmax(err, fabs(v - p[3 * i + c]));
            big = fmax(big, fabs(p[3 * i + c] - mean[c]));
        }
    return err / big;
}

static void test_family(void)
{
    tsg_formfind_candidate cand[32];
    char d[256];
    double q0[MAXB], q1[MAXB], shape[3 * MAXN], eig[MAXN];
    size_t n, k, nc;
    frame f;
    tsg_status st;
    for (n = 3; n <= 8; n++) {
        /* the family: rings 1, verticals x, bars -x (the bars' and verticals'
           densities cancel in the z balance).  Omega's Fourier block for
           mode k has eigenvalues 4 s_k^2 +- 2 |x| s_k (test_stability), zero
           at x = +-2 s_k: the candidates are x = +-2 sin(pi k / n) for
           1 <= k < n / 2 (a 2-dimensional eigenspace, with the shared null
           space {1, z} nullity 4); positive semidefinite at k = 1 only, where
           x = 2 sin(pi / n) is tnsgrt's vertical / ring ratio (and -x its
           mirror image) */
        size_t want = 0, npsd = 0, ok = 1;
        prism(&f, n, 1.37, 1.37, 2.385);
        for (k = 0; k < f.b; k++) {
            q0[k] = f.kind[k] < 2 ? 1 : 0;
            q1[k] = f.kind[k] == 2 ? 1 : f.kind[k] == 3 ? -1 : 0;
        }
        st = tsg_formfind_family(f.n, f.b, f.ends, q0, q1, NULL, cand, 32, &nc, d, sizeof d);
        test_int(st, TSG_OK, "%zu-prism family: TSG_OK", n);
        for (k = 1; 2 * k < n; k++)
            want += 2;
        test_int((long)nc, (long)want,
                 "%zu-prism family: candidates x = +-2 sin(pi k / n), "
                 "1 <= k < n/2",
                 n);
        for (k = 0; k < nc && k < 32; k++) {
            size_t kk = k < nc / 2 ? nc / 2 - k : k - nc / 2 + 1;
            double ref = (k < nc / 2 ? -2 : 2) * sin(M_PI * (double)kk / (double)n);
            ok = ok && fabs(cand[k].x - ref) <= 1e-12 && cand[k].nullity == 4 &&
                 cand[k].psd == (kk == 1);
            npsd += (size_t)cand[k].psd;
        }
        test_int(ok && npsd == 2, 1,
                 "%zu-prism family: every x to 1e-12, nullity 4, psd exactly at +-2 sin(pi/n)", n);
        for (k = 0; k < nc && !(cand[k].psd && cand[k].x > 0); k++)
            ;
        if (k < nc) {
            test_rel(cand[k].x, 2 * sin(M_PI / (double)n), 1e-13,
                     "%zu-prism: super stable densities vertical / ring = 2 sin(pi/n) (tnsgrt)", n);
            st = tsg_formfind_family_shape(f.n, f.b, f.ends, q0, q1, cand[k].x, NULL, shape, eig, d,
                                           sizeof d);
            test_int(st, TSG_OK, "%zu-prism: the shape from the null space", n);
            test_le(affine_fit(shape, f.xyz, f.n), 1e-12,
                    "%zu-prism: the shape is an affine image of tnsgrt's prism (twist pi/2 - "
                    "pi/n)",
                    n);
            test_le(fabs(eig[3]), 1e-13 * fabs(eig[f.n - 1]),
                    "%zu-prism: Omega(x) has four zero eigenvalues", n);
        }
    }
    /* the expanded octahedron: ties 1, struts -x; x = 3/2 */
    octahedron(&f, 2.385);
    for (k = 0; k < f.b; k++) {
        q0[k] = f.tie[k] ? 1 : 0;
        q1[k] = f.tie[k] ? 0 : -1;
    }
    st = tsg_formfind_family(f.n, f.b, f.ends, q0, q1, NULL, cand, 32, &nc, d, sizeof d);
    test_int(st, TSG_OK, "expanded octahedron family: TSG_OK");
    {
        size_t npsd = 0, at = 0;
        for (k = 0; k < nc && k < 32; k++)
            if (cand[k].psd)
                npsd++, at = k;
        test_int((long)npsd, 1, "expanded octahedron family: one positive semidefinite candidate");
        test_rel(cand[at].x, 1.5, 1e-13, "expanded octahedron: struts -3/2 the ties' density");
        test_int((long)cand[at].nullity, 4, "expanded octahedron: nullity 4");
        st = tsg_formfind_family_shape(f.n, f.b, f.ends, q0, q1, cand[at].x, NULL, shape, eig, d,
                                       sizeof d);
        test_int(st, TSG_OK, "expanded octahedron: the shape (%s)", d);
        test_le(affine_fit(shape, f.xyz, f.n), 1e-12,
                "expanded octahedron: an affine image of the struts L/2 apart configuration");
        st =
            tsg_formfind_family_shape(f.n, f.b, f.ends, q0, q1, 1.4, NULL, shape, eig, d, sizeof d);
        test_int(st, TSG_EINVAL, "x = 1.4 is not a candidate: refused (%s)", d);
    }
    /* q0 on the struts only: not definite */
    st = tsg_formfind_family(f.n, f.b, f.ends, q1, q0, NULL, cand, 32, &nc, d, sizeof d);
    test_int(st, TSG_EINVAL, "family with q0 negative semidefinite: refused (%s)", d);
}

/* ------------------------------------------------------------------ */
/* Invariance under rotation, translation and change of length unit */

static void test_invariance(void)
{
    const double ax[3] = { 1 / sqrt(14.0), 2 / sqrt(14.0), 3 / sqrt(14.0) };
    const double d[3] = { 12.3, -4.5, 7.8 };
    size_t which;
    for (which = 0; which < 2; which++) {
        frame f, g;
        tsg_eqmat *e, *e2;
        const tsg_eqmat_counts *c, *c2;
        tsg_super_stability_info si;
        char dg[256];
        const char *name = which ? "expanded octahedron" : "4-prism on the floor";
        double err = 0, t[MAXB], eig[MAXN], eig2[MAXN], P[3 * MAXN * 3 * MAXN], R[9];
        size_t k, i, j, a, n3;
        if (which)
            octahedron(&f, 2.385);
        else {
            prism(&f, 4, 1.37, 1.37, 2.385);
            for (k = 0; k < 4; k++)
                f.fixed[3 * k + 2] = 1;
        }
        g = f;
        /* metres to millimetres, rotated, moved; the supports are held in
           the rotated frame's components (the same components held) only
           for the free-standing case: a floor support is not rotated */
        move(&g, which ? ax : (const double[3]){ 0, 0, 1 }, 0.7, 1000, d);
        /* on the floor: c = 4, r = 3, b - 3j + c + r = 16 - 24 + 7 = -1 = s - m */
        e = counts(&f, 1, which ? 1 : 2, which ? 6 : 3, name);
        e2 = counts(&g, 1, which ? 1 : 2, which ? 6 : 3, "moved, mm");
        if (!e || !e2) {
            tsg_eqmat_free(e);
            tsg_eqmat_free(e2);
            continue;
        }
        c = tsg_eqmat_summary(e);
        c2 = tsg_eqmat_summary(e2);
        test_int(c->rank == c2->rank && c->nmechanisms == c2->nmechanisms, 1,
                 "%s: rank and counts unchanged by rotation, translation and unit", name);
        for (k = 0; k < c->rank; k++)
            err =
                fmax(err, fabs(tsg_eqmat_singular_values(e)[k] - tsg_eqmat_singular_values(e2)[k]));
        test_le(err, 1e-14, "%s: singular values of A unchanged (A is dimensionless)", name);
        err = 0;
        for (k = 0; k < f.b; k++)
            err = fmax(err, fabs(tsg_eqmat_selfstress(e)[k] - tsg_eqmat_selfstress(e2)[k]));
        test_le(err, 1e-14, "%s: the self-stress state unchanged", name);
        /* the mechanisms turn with the structure: the projector onto the
           rotated modes equals that of the moved structure's modes */
        rotation(which ? ax : (const double[3]){ 0, 0, 1 }, 0.7, R);
        n3 = 3 * f.n;
        memset(P, 0, n3 * n3 * sizeof *P);
        for (a = 0; a < c->nmechanisms; a++) {
            double v[3 * MAXN];
            const double *m = tsg_eqmat_mechanisms(e) + a * n3,
                         *m2 = tsg_eqmat_mechanisms(e2) + a * n3;
            for (i = 0; i < f.n; i++)
                for (j = 0; j < 3; j++)
                    v[3 * i + j] = R[3 * j] * m[3 * i] + R[3 * j + 1] * m[3 * i + 1] +
                                   R[3 * j + 2] * m[3 * i + 2];
            for (i = 0; i < n3; i++)
                for (j = 0; j < n3; j++)
                    P[i * n3 + j] += v[i] * v[j] - m2[i] * m2[j];
        }
        err = 0;
        for (i = 0; i < n3 * n3; i++)
            err = fmax(err, fabs(P[i]));
        test_le(err, 1e-13, "%s: the mechanism modes turn with the structure (projectors)", name);
        /* force densities scale as 1/unit: Omega's eigenvalues by 1/1000 */
        if (which) {
            for (k = 0; k < f.b; k++)
                t[k] = f.qref[k] * member_length(&f, k);
            tsg_eqmat_super_stability(e, t, f.tie, NULL, eig, &si, dg, sizeof dg);
            tsg_eqmat_super_stability(e2, t, f.tie, NULL, eig2, &si, dg, sizeof dg);
            err = 0;
            for (i = 0; i < f.n; i++)
                err = fmax(err, fabs(1000 * eig2[i] - eig[i]));
            test_le(err, 1e-13 * fabs(eig[f.n - 1]),
                    "%s: the same forces in mm: Omega's eigenvalues / 1000", name);
            test_int(si.super_stable, 1, "%s in mm: super stable", name);
        }
        tsg_eqmat_free(e);
        tsg_eqmat_free(e2);
    }
}

/* ------------------------------------------------------------------ */
/* Prestress design */

/* The check of a design written here: the tensions that the free lengths
   give, k (L - w0), and at each node of a prism (one bar per node) the
   tie resultant F must be along the bar (the bar's force balances it);
   returns the largest component of F across the bar over the largest
   tension, and the largest |k (L - w0) - t| over tie tensions into *dt. */
static double design_check(const frame *f, const double *t, const double *w0, const double *kk,
                           double *dt)
{
    double F[3 * MAXN], tmax = 0, worst = 0;
    size_t k, i, c;
    memset(F, 0, sizeof F);
    *dt = 0;
    for (k = 0; k < f->b; k++) {
        double L = member_length(f, k), tk;
        if (!f->tie[k])
            continue;
        tk = kk[k] * (L - w0[k]);
        *dt = fmax(*dt, fabs(tk - t[k]));
        tmax = fmax(tmax, fabs(tk));
        for (c = 0; c < 3; c++) {
            double u = (f->xyz[3 * f->ends[2 * k + 1] + c] - f->xyz[3 * f->ends[2 * k] + c]) / L;
            F[3 * f->ends[2 * k] + c] += tk * u; /* a tie pulls its ends together */
            F[3 * f->ends[2 * k + 1] + c] -= tk * u;
        }
    }
    for (k = 0; k < f->b; k++) {
        double u[3], L = member_length(f, k);
        if (f->tie[k])
            continue;
        for (c = 0; c < 3; c++)
            u[c] = (f->xyz[3 * f->ends[2 * k + 1] + c] - f->xyz[3 * f->ends[2 * k] + c]) / L;
        for (i = 0; i < 2; i++) {
            const double *Fi = F + 3 * f->ends[2 * k + i];
            double along = Fi[0] * u[0] + Fi[1] * u[1] + Fi[2] * u[2];
            for (c = 0; c < 3; c++)
                worst = fmax(worst, fabs(Fi[c] - along * u[c]));
        }
    }
    *dt /= tmax;
    return worst / tmax;
}

static void test_design(void)
{
    frame f;
    tsg_eqmat *e;
    tsg_prestress_spec spec;
    tsg_prestress_info info;
    char d[256];
    char want[64];
    double t[MAXB], w0[MAXB], kk[MAXB], bal, dt, tmax;
    size_t k;
    tsg_status st;
    size_t unit;
    double w0m[MAXB];
    for (unit = 0; unit < 2; unit++) {
        /* the 3-prism in m (k in N/m) and in mm (k in N/mm): the same forces,
           free lengths in proportion */
        const double s = unit ? 1000 : 1, zero[3] = { 0, 0, 0 };
        prism(&f, 3, 1.37, 1.37, 2.385);
        if (unit)
            move(&f, (const double[3]){ 0, 0, 1 }, 0, s, zero);
        e = counts(&f, 1, 1, 6, unit ? "3-prism in mm" : "3-prism in m");
        if (!e)
            continue;
        for (k = 0; k < f.b; k++)
            kk[k] = f.tie[k] ? 5000 / s : INFINITY;
        memset(&spec, 0, sizeof spec);
        spec.kind = TSG_PRESTRESS_LEVEL;
        spec.state = 0;
        spec.level = 100;
        st = tsg_prestress_design(e, f.tie, kk, &spec, NULL, t, w0, &info, d, sizeof d);
        test_int(st, TSG_OK, "%s: LEVEL 100 N", unit ? "mm" : "m");
        tmax = 0;
        for (k = 0; k < f.b; k++)
            if (f.tie[k])
                tmax = fmax(tmax, t[k]);
        test_rel(tmax, 100, 1e-15, "%s: the largest tie tension is the level", unit ? "mm" : "m");
        test_le(info.imbalance, 1e-14, "%s: the forces balance (A t = 0, relative)",
                unit ? "mm" : "m");
        bal = design_check(&f, t, w0, kk, &dt);
        test_le(bal, 1e-13,
                "%s: with the free lengths, every node's tie resultant lies along its bar "
                "(checked here)",
                unit ? "mm" : "m");
        test_le(dt, 1e-12, "%s: k (L - w0) reproduces the tie tensions (relative)",
                unit ? "mm" : "m");
        for (k = 0; k < f.b; k++)
            if (!f.tie[k])
                test_int(isnan(w0[k]), 1, "%s: rigid bar %zu has no free length", unit ? "mm" : "m",
                         k);
        if (!unit)
            memcpy(w0m, w0, sizeof w0m);
        else {
            double err = 0;
            for (k = 0; k < f.b; k++)
                if (f.tie[k])
                    err = fmax(err, fabs(w0[k] / 1000 - w0m[k]) / w0m[k]);
            test_le(err, 1e-13, "the free lengths in mm are 1000 times those in m");
        }
        tsg_eqmat_free(e);
    }

    /* elastic bars: free length L - t / k > L for a compressed bar */
    prism(&f, 4, 1.37, 1.37, 2.385);
    e = counts(&f, 1, 3, 6, "4-prism");
    if (e) {
        for (k = 0; k < f.b; k++)
            kk[k] = f.tie[k] ? 5000 : 2e5;
        spec.kind = TSG_PRESTRESS_LEVEL;
        spec.level = 250;
        st = tsg_prestress_design(e, f.tie, kk, &spec, NULL, t, w0, &info, d, sizeof d);
        test_int(st, TSG_OK, "4-prism with elastic bars: LEVEL 250");
        for (k = 0; k < f.b; k++)
            if (!f.tie[k])
                /* k (L - w0) cancels: its round-off is a few eps k L */
                test_abs(kk[k] * (member_length(&f, k) - w0[k]), t[k],
                         8 * DBL_EPSILON * kk[k] * member_length(&f, k),
                         "elastic bar %zu: k (L - w0) = its force %.6g (compression)", k, t[k]);
        /* MATCH: the closed-form tie forces times 3 as targets (bars free):
           the self-stress space holds them exactly */
        {
            double target[MAXB], ref = 0, scale = 0;
            for (k = 0; k < f.b; k++)
                target[k] = f.tie[k] ? 3 * f.qref[k] * member_length(&f, k) : NAN;
            spec.kind = TSG_PRESTRESS_MATCH;
            spec.target = target;
            st = tsg_prestress_design(e, f.tie, NULL, &spec, NULL, t, NULL, &info, d, sizeof d);
            test_int(st, TSG_OK, "4-prism: MATCH closed-form tie forces");
            for (k = 0; k < f.b; k++) {
                ref = fmax(ref, fabs(t[k] - 3 * f.qref[k] * member_length(&f, k)));
                scale = fmax(scale, fabs(t[k]));
            }
            test_le(ref / scale, 1e-14, "MATCH: the bars' forces follow (-3 L per bar)");
            test_le(info.match_residual / scale, 1e-14, "MATCH: zero residual");
        }
        /* refusals: a bar called a tie is compressed (the ties' forces sum
           positive: the real ties pull); a stiffness too low */
        f.tie[f.b - 1] = 1;
        spec.kind = TSG_PRESTRESS_LEVEL;
        st = tsg_prestress_design(e, f.tie, NULL, &spec, NULL, t, NULL, &info, d, sizeof d);
        snprintf(want, sizeof want, "(member %zu, -", f.b);
        test_int(st == TSG_EINVAL && info.member == f.b - 1 && strstr(d, want) != NULL, 1,
                 "a tie that the self-stress compresses is refused and named: info.member %zu, "
                 "message holds \"%s\" (%s)",
                 info.member, want, d);
        f.tie[f.b - 1] = 0;
        for (k = 0; k < f.b; k++)
            kk[k] = f.tie[k] ? 1 : INFINITY;
        st = tsg_prestress_design(e, f.tie, kk, &spec, NULL, t, w0, &info, d, sizeof d);
        snprintf(want, sizeof want, "(member %zu, -", info.member + 1);
        test_int(st == TSG_EINVAL && info.member < f.b && f.tie[info.member] &&
                     strstr(d, want) != NULL,
                 1,
                 "k = 1 N/m and 250 N: a free length below zero is refused (info.member %zu, "
                 "message holds \"%s\": %s)",
                 info.member, want, d);
        tsg_eqmat_free(e);
    }

    /* COMBINATION with two states: the 3-prism with one ring tie doubled
       (the pair carries t and -t: a second state) */
    prism(&f, 3, 1.37, 1.37, 2.385);
    add_member(&f, 0, 1, 0, 1, 0);
    e = counts(&f, 2, 1, 6, "3-prism with a doubled tie");
    if (e) {
        const double coef[2] = { 0.3, -0.7 };
        const double *S = tsg_eqmat_selfstress(e);
        double err = 0;
        spec.kind = TSG_PRESTRESS_COMBINATION;
        spec.coef = coef;
        st = tsg_prestress_design(e, NULL, NULL, &spec, NULL, t, NULL, &info, d, sizeof d);
        for (k = 0; k < f.b; k++)
            err = fmax(err, fabs(t[k] - 0.3 * S[k] + 0.7 * S[f.b + k]));
        test_int(st, TSG_OK, "COMBINATION of two states");
        test_le(err + info.imbalance, 1e-14, "COMBINATION: 0.3 S0 - 0.7 S1, balanced");
        tsg_eqmat_free(e);
    }

    /* no self-stress: the tetrahedron */
    tetrahedron(&f);
    e = counts(&f, 0, 0, 6, "tetrahedron");
    if (e) {
        spec.kind = TSG_PRESTRESS_LEVEL;
        st = tsg_prestress_design(e, f.tie, NULL, &spec, NULL, t, NULL, &info, d, sizeof d);
        test_int(st == TSG_EINVAL && strstr(d, "no self-stress") != NULL, 1,
                 "a configuration with no self-stress is refused (%s)", d);
    }
    tsg_eqmat_free(e);
}

/* ------------------------------------------------------------------ */
/* Bad input */

static void test_bad_input(void)
{
    frame f;
    tsg_framework w;
    tsg_eqmat *e = (tsg_eqmat *)&f;
    char d[256];
    tsg_statics_options o;
    tsg_status st;
    prism(&f, 3, 1.37, 1.37, 2.385);
    w = fw_of(&f);
    f.ends[7] = f.ends[6];
    st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    test_int(st == TSG_EINVAL && e == NULL && strstr(d, "(member 4, node ") != NULL, 1,
             "a member joining a node to itself: refused, member 4 and its node named (%s)", d);
    prism(&f, 3, 1.37, 1.37, 2.385);
    f.ends[9] = 6;
    st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    test_int(st == TSG_EINVAL && strstr(d, "(member 5, node 7)") != NULL, 1,
             "a node index out of range: refused, member 5 and node 7 named (%s)", d);
    prism(&f, 3, 1.37, 1.37, 2.385);
    memcpy(f.xyz + 3, f.xyz, 3 * sizeof *f.xyz);
    st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    test_int(st == TSG_EINVAL && strstr(d, "(member 1") != NULL, 1,
             "a member of zero length: refused, member 1 named (%s)", d);
    prism(&f, 3, 1.37, 1.37, 2.385);
    f.xyz[4] = NAN;
    st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    test_int(st == TSG_EINVAL && strstr(d, "node 2") != NULL, 1,
             "a NaN coordinate: refused, node 2 named (%s)", d);
    f.xyz[4] = 0;
    tsg_statics_options_default(&o);
    o.rank_eps = -1;
    st = tsg_eqmat_analyse(&w, &o, &e, d, sizeof d);
    test_int(st, TSG_EINVAL, "a negative rank_eps: refused (%s)", d);
    st = tsg_eqmat_analyse(NULL, NULL, &e, d, sizeof d);
    test_int(st, TSG_EINVAL, "no framework: refused (%s)", d);
    w.nnodes = 0;
    st = tsg_eqmat_analyse(&w, NULL, &e, d, sizeof d);
    test_int(st, TSG_EINVAL, "no nodes: refused (%s)", d);
    tsg_eqmat_free(NULL); /* accepts NULL */
}

int main(void)
{
    test_prisms();
    test_octahedron();
    test_near_singular();
    test_trusses();
    test_supports();
    test_stability();
    test_formfind();
    test_family();
    test_invariance();
    test_design();
    test_bad_input();
    return test_summary("statics");
}
