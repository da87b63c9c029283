/* SPDX-License-Identifier: MIT */
/* What tsg_explore needs on a structure of nodes and members (docs/explore.md,
   "Structures of nodes"): the rigid motions the merge aligns over (the
   admissible motions of src/physics/rigid.c), the distance of two states
   after the best such alignment (Kabsch), the mirror symmetry, and the
   contact of the members.  The starts are in explore_starts.c, the merging
   in explore_merge.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/explore_parts.h"
#include "core/problem_impl.h" /* the problem's options */
#include "linalg/dense.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

/* ------------------------------------------------------- the alignment */

/* |P v|^2 for the orthogonal projector P on the span of the nadm orthonormal
   rows of 6 in A. */
static double in_span(const double *A, size_t nadm, const double v[6])
{
    double s = 0;
    size_t r, k;
    for (r = 0; r < nadm; r++) {
        double d = 0;
        for (k = 0; k < 6; k++)
            d += A[6 * r + k] * v[k];
        s += d * d;
    }
    return s;
}

/* The rank of the rotation parts of the admissible motions (3 columns of
   the nadm rows) and their first right singular vector, by the SVD. */
static tsg_status rotation_rank(const tsg_rigid_info *ri, double tol, size_t *rank, double axis[3])
{
    const size_t m = ri->nadm > 3 ? ri->nadm : 3;
    double *a = calloc(3 * m, sizeof *a), v[9], s[3], work[3];
    size_t r, k;
    if (!a)
        return TSG_ENOMEM;
    for (r = 0; r < ri->nadm; r++)
        for (k = 0; k < 3; k++)
            a[3 * r + k] = ri->admissible[6 * r + 3 + k];
    *rank = 0;
    axis[0] = axis[1] = 0, axis[2] = 1;
    if (tsg_svd(a, m, 3, v, s, work) == 0) {
        for (k = 0; k < 3; k++)
            *rank += s[k] > tol;
        for (k = 0; k < 3; k++)
            axis[k] = v[3 * k];
    }
    free(a);
    return TSG_OK;
}

tsg_status tsg_explore_nodes_setup(tsg_explorer *ex)
{
    tsg_rigid_info ri;
    size_t rank, k;
    tsg_status st = tsg_rigid_analyse(ex->model, ex->lv, ex->q0, ex->src->options.sym_tol, &ri);
    if (st != TSG_OK)
        return st;
    /* the rank and the pure motions to SYM_REL: the admissible basis is
       exact to far less, and a nearly admissible motion mixes into it by
       far more (rigid.c) */
    st = rotation_rank(&ri, SYM_REL, &rank, ex->axis);
    if (st != TSG_OK)
        return st;
    /* the smallest of: no motion, translations, the turns about one axis
       (with the translations), every rigid motion, that holds the
       admissible ones */
    ex->align = ri.nadm == 0 ? ALIGN_NONE
                : rank == 0  ? ALIGN_TRANSLATE
                : rank == 1  ? ALIGN_AXIS
                             : ALIGN_ALL;
    ex->ntrans = 0;
    ex->along_axis = 0;
    for (k = 0; k < 3; k++) {
        double v[6] = { 0 };
        v[k] = 1;
        if (in_span(ri.admissible, ri.nadm, v) > 1 - sqrt(SYM_REL))
            ex->rigid |= 1u << k;
        v[k] = 0, v[3 + k] = 1;
        if (in_span(ri.admissible, ri.nadm, v) > 1 - sqrt(SYM_REL))
            ex->rigid |= 8u << k;
    }
    if (ex->align == ALIGN_TRANSLATE) {
        /* the rows are pure translations, orthonormal */
        for (k = 0; k < ri.nadm; k++)
            memcpy(ex->trans + 3 * k, ri.admissible + 6 * k, 3 * sizeof *ex->trans);
        ex->ntrans = ri.nadm;
    } else if (ex->align == ALIGN_AXIS) {
        const double v[6] = { ex->axis[0], ex->axis[1], ex->axis[2], 0, 0, 0 };
        ex->along_axis = in_span(ri.admissible, ri.nadm, v) > 1 - sqrt(SYM_REL);
    }
    return TSG_OK;
}

/* Centroid of np points. */
static void centroid(const double *X, size_t np, double c[3])
{
    size_t i, k;
    c[0] = c[1] = c[2] = 0;
    for (i = 0; i < np; i++)
        for (k = 0; k < 3; k++)
            c[k] += X[3 * i + k] / (double)np;
}

/* The rotation R (row-major) that best turns the centred X onto the centred
   Y (Kabsch 1976: H = sum x y^T = U S V^T, R = V diag(1, 1, d) U^T with
   d = sign det(V U^T)); the identity if the SVD fails. */
static void kabsch(const double *X, const double *Y, size_t np, const double cx[3],
                   const double cy[3], double R[9])
{
    double H[9] = { 0 }, V[9], s[3], work[3], d;
    size_t i, a, b;
    for (i = 0; i < np; i++)
        for (a = 0; a < 3; a++)
            for (b = 0; b < 3; b++)
                H[3 * a + b] += (X[3 * i + a] - cx[a]) * (Y[3 * i + b] - cy[b]);
    memset(R, 0, 9 * sizeof *R);
    R[0] = R[4] = R[8] = 1;
    if (tsg_svd(H, 3, 3, V, s, work) != 0)
        return;
    /* H now holds U */
    d = (V[0] * (V[4] * V[8] - V[5] * V[7]) - V[1] * (V[3] * V[8] - V[5] * V[6]) +
         V[2] * (V[3] * V[7] - V[4] * V[6])) *
        (H[0] * (H[4] * H[8] - H[5] * H[7]) - H[1] * (H[3] * H[8] - H[5] * H[6]) +
         H[2] * (H[3] * H[7] - H[4] * H[6]));
    for (a = 0; a < 3; a++)
        for (b = 0; b < 3; b++)
            R[3 * a + b] = V[3 * a] * H[3 * b] + V[3 * a + 1] * H[3 * b + 1] +
                           (d < 0 ? -1 : 1) * V[3 * a + 2] * H[3 * b + 2];
}

/* The turn about the unit axis a that best turns the centred X onto the
   centred Y (Procrustes in the plane normal to a), as a rotation matrix. */
static void axis_turn(const double *X, const double *Y, size_t np, const double cx[3],
                      const double cy[3], const double a[3], double R[9])
{
    double sc = 0, ss = 0, th, c, s;
    size_t i, k, l;
    for (i = 0; i < np; i++) {
        double x[3], y[3], cr[3], xa = 0, ya = 0, cra = 0, dot = 0;
        for (k = 0; k < 3; k++)
            x[k] = X[3 * i + k] - cx[k], y[k] = Y[3 * i + k] - cy[k];
        cr[0] = x[1] * y[2] - x[2] * y[1];
        cr[1] = x[2] * y[0] - x[0] * y[2];
        cr[2] = x[0] * y[1] - x[1] * y[0];
        for (k = 0; k < 3; k++)
            xa += x[k] * a[k], ya += y[k] * a[k], cra += cr[k] * a[k], dot += x[k] * y[k];
        sc += dot - xa * ya; /* the in-plane parts' dot product */
        ss += cra;           /* and their cross product along a */
    }
    th = atan2(ss, sc);
    c = cos(th), s = sin(th);
    /* Rodrigues: R = c I + s [a]x + (1 - c) a a^T */
    for (k = 0; k < 3; k++)
        for (l = 0; l < 3; l++)
            R[3 * k + l] = (k == l ? c : 0) + (1 - c) * a[k] * a[l];
    R[1] -= s * a[2], R[2] += s * a[1];
    R[3] += s * a[2], R[5] -= s * a[0];
    R[6] -= s * a[1], R[7] += s * a[0];
}

double tsg_explore_distance_nodes(const tsg_explorer *ex, const double *X, const double *Y)
{
    const size_t np = ex->np;
    double R[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, cx[3] = { 0, 0, 0 }, t[3] = { 0, 0, 0 }, d = 0;
    size_t i, k, l;
    if (ex->align != ALIGN_NONE) {
        double cy[3], dc[3];
        centroid(X, np, cx);
        centroid(Y, np, cy);
        for (k = 0; k < 3; k++)
            dc[k] = cy[k] - cx[k];
        if (ex->align == ALIGN_TRANSLATE) {
            /* x + t, t the centroids' difference along the admissible
               translations */
            for (l = 0; l < ex->ntrans; l++) {
                const double *e = ex->trans + 3 * l;
                const double p = e[0] * dc[0] + e[1] * dc[1] + e[2] * dc[2];
                for (k = 0; k < 3; k++)
                    t[k] += p * e[k];
            }
            for (k = 0; k < 3; k++)
                t[k] += cx[k];
        } else {
            /* R (x - cx) + cy, less the move along the axis where the
               supports hold it */
            if (ex->align == ALIGN_AXIS)
                axis_turn(X, Y, np, cx, cy, ex->axis, R);
            else
                kabsch(X, Y, np, cx, cy, R);
            memcpy(t, cy, sizeof t);
            if (ex->align == ALIGN_AXIS && !ex->along_axis) {
                const double p = ex->axis[0] * dc[0] + ex->axis[1] * dc[1] + ex->axis[2] * dc[2];
                for (k = 0; k < 3; k++)
                    t[k] -= p * ex->axis[k];
            }
        }
    }
    for (i = 0; i < np; i++) {
        const double *x = X + 3 * i;
        for (k = 0; k < 3; k++) {
            double v = t[k];
            if (ex->align == ALIGN_TRANSLATE)
                v += x[k] - cx[k];
            else
                for (l = 0; l < 3; l++)
                    v += R[3 * k + l] * (x[l] - cx[l]);
            d = fmax(d, fabs(v - Y[3 * i + k]));
        }
    }
    return d / ex->lmax;
}

/* ------------------------------------------------------- the mirror */

/* The mirror of a structure of nodes, with every node keeping its number:
   the reflection x -> x - 2 ((x - c) . n) n in a plane that holds every
   force (n normal to each F and G of the load vector), keeps every
   supported component (n normal to each held axis) and passes through every
   fully supported node.  It maps each member onto itself, a state onto a
   state of the same Pi, and an equilibrium onto an equilibrium; any other
   such reflection differs from it by an admissible rigid motion, which the
   alignment takes.  None where a generalized moment acts (it turns with
   the strut's chart) or no such plane exists. */
tsg_status tsg_explore_nodes_mirror(tsg_explorer *ex)
{
    const tsg_model *m = ex->model;
    const size_t nn = tsg_model_nnodes(m), nb = tsg_model_nbodies(m);
    const size_t cap = 2 * nb + 4 * nn + 3;
    double *a = calloc(3 * cap, sizeof *a), V[9], s[3], work[3];
    const double *fixed0 = NULL;
    size_t rows = 0, b, i, k;
    int ok = 1;
    if (!a)
        return TSG_ENOMEM;
#define ROW(v0, v1, v2)                                                                            \
    do {                                                                                           \
        const double r_[3] = { (v0), (v1), (v2) },                                                 \
                     nr_ = sqrt(r_[0] * r_[0] + r_[1] * r_[1] + r_[2] * r_[2]);                    \
        if (nr_ > 0) {                                                                             \
            for (k = 0; k < 3; k++)                                                                \
                a[3 * rows + k] = r_[k] / nr_;                                                     \
            rows++;                                                                                \
        }                                                                                          \
    } while (0)
    for (b = 0; b < nb; b++) {
        const double *v = ex->lv + TSG_LV * b;
        ok = ok && v[TSG_LV_MEPS] == 0 && v[TSG_LV_MBETA] == 0;
        ROW(v[TSG_LV_F], v[TSG_LV_F + 1], v[TSG_LV_F + 2]);
        ROW(v[TSG_LV_G], v[TSG_LV_G + 1], v[TSG_LV_G + 2]);
    }
    for (i = 0; i < nn; i++) {
        const unsigned sp = tsg_model_supported(m, i);
        const double *x = tsg_model_node(m, i);
        for (k = 0; k < 3; k++)
            if (sp & (1u << k))
                ROW(k == 0, k == 1, k == 2);
        if (sp == TSG_SUPPORT_ALL) {
            if (fixed0)
                ROW(x[0] - fixed0[0], x[1] - fixed0[1], x[2] - fixed0[2]);
            else
                fixed0 = x;
        }
    }
#undef ROW
    ex->nsym = 1;
    if (ok && tsg_svd(a, rows > 3 ? rows : 3, 3, V, s, work) == 0 &&
        !(s[2] > SYM_REL * sqrt(3.0))) {
        for (k = 0; k < 3; k++)
            ex->mirror_n[k] = V[3 * k + 2];
        if (fixed0)
            memcpy(ex->mirror_c, fixed0, sizeof ex->mirror_c);
        else
            centroid(tsg_model_node(m, 0), nn, ex->mirror_c);
        ex->nsym = 2;
        ex->nmirror = 1;
    }
    free(a);
    return TSG_OK;
}

void tsg_explore_images_nodes(tsg_explorer *ex)
{
    const double *n = ex->mirror_n, *c = ex->mirror_c;
    double *I = ex->img + 3 * ex->np;
    size_t i, k;
    if (ex->nsym < 2)
        return;
    for (i = 0; i < ex->np; i++) {
        const double *x = ex->img + 3 * i;
        const double p = (x[0] - c[0]) * n[0] + (x[1] - c[1]) * n[1] + (x[2] - c[2]) * n[2];
        for (k = 0; k < 3; k++)
            I[3 * i + k] = x[k] - 2 * p * n[k];
    }
}

/* ------------------------------------------------------- contact */

void tsg_explore_contact_nodes(const tsg_model *m, const double *x, double radius,
                               tsg_contact_report *rep)
{
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    size_t i, j, a[2], b[2];
    memset(rep, 0, sizeof *rep);
    rep->strut_distance = rep->tie_distance = INFINITY;
    for (i = 0; i < n; i++) {
        tsg_model_strut_nodes(m, i, a);
        for (j = i + 1; j < n; j++) {
            double d;
            tsg_model_strut_nodes(m, j, b);
            if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
                continue; /* struts on a common node meet there */
            d = tsg_segment_distance(x + 3 * a[0], x + 3 * a[1], x + 3 * b[0], x + 3 * b[1], NULL,
                                     NULL);
            if (d < rep->strut_distance)
                rep->strut_distance = d, rep->strut_a = i, rep->strut_b = j;
        }
    }
    for (i = 0; i < nt; i++) {
        tsg_model_tie_nodes(m, i, a);
        for (j = 0; j < n; j++) {
            double d;
            tsg_model_strut_nodes(m, j, b);
            if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
                continue; /* the tie ends on the strut */
            d = tsg_segment_distance(x + 3 * a[0], x + 3 * a[1], x + 3 * b[0], x + 3 * b[1], NULL,
                                     NULL);
            if (d < rep->tie_distance)
                rep->tie_distance = d, rep->tie = i, rep->tie_strut = j;
        }
    }
    rep->struts_touch = rep->strut_distance < 2 * radius;
    rep->tie_through = rep->tie_distance < radius;
    rep->touching = rep->struts_touch || rep->tie_through;
}
