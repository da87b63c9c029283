/* SPDX-License-Identifier: MIT */
/* Rigid motions of a structure of nodes and members in 3D (tsg_verify.h,
   docs/solver.md "Rigid motions in 3D"): the six generators (three
   translations, three rotations about the nodes' centroid) as tangents in
   q; the admissible ones, which move no held coordinate and no supported
   component of a node (the null space of those rows, by the SVD); of these
   the gauge modes, which leave W unchanged (a translation t with
   F_net . t = 0; a rotation about an axis parallel to every load force
   when no generalized moment acts); the net force along an admissible
   translation, for which no equilibrium exists; and the coordinates held
   to fix the gauge, by complete pivoting on the position rows of the
   gauge tangents. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/model_impl.h"
#include "linalg/dense.h"
#include "physics/rigid_cache.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm3(const double *a)
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* The tangent in q of the motion c = (t, w) (6 numbers, scaled: a point at
   x moves by lmax t + w x (x - centre)) at q, into dq[i * stride] for the
   tsg_model_nq coordinates i.  A base moves with its point; a strut's
   direction s = R0 s(eps, beta) turns by w x s, so that d eps =
   (R0^T (w x s)) . s_eps / cos^2 beta and d beta = (R0^T (w x s)) . s_beta
   (s_eps and s_beta are orthogonal, of lengths cos beta and 1; eq. 2.36
   differentiated). */
static void tangent(const tsg_model *m, const double *q, const double *centre, double lmax,
                    const double *c, double *dq, size_t stride)
{
    size_t b;
    size_t k;
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        double p[3], r[3], v[3];
        tsg_model_body_point(m, q, b, 0, p);
        for (k = 0; k < 3; k++)
            r[k] = p[k] - centre[k];
        cross(c + 3, r, v);
        for (k = 0; k < B->nbase; k++)
            dq[(B->off + (size_t)k) * stride] = lmax * c[k] + v[k];
        if (B->strut) {
            const double e = q[B->off + B->nbase], be = q[B->off + B->nbase + 1];
            const double *R = B->R0;
            const double cb = cos(be), sb = sin(be), ce = cos(e), se = sin(e);
            const double s_e[3] = { 0, -ce * cb, -se * cb };
            const double s_b[3] = { cb, se * sb, -ce * sb };
            double s[3], sg[3], ws[3], l[3], de;
            tsg_strut_direction(e, be, s);
            for (k = 0; k < 3; k++)
                sg[k] = R[3 * k] * s[0] + R[3 * k + 1] * s[1] + R[3 * k + 2] * s[2];
            cross(c + 3, sg, ws);
            for (k = 0; k < 3; k++) /* R0^T (w x s) */
                l[k] = R[k] * ws[0] + R[3 + k] * ws[1] + R[6 + k] * ws[2];
            de = l[0] * s_e[0] + l[1] * s_e[1] + l[2] * s_e[2];
            dq[(B->off + B->nbase) * stride] = cb * cb > DBL_EPSILON ? de / (cb * cb) : 0;
            dq[(B->off + B->nbase + 1) * stride] = l[0] * s_b[0] + l[1] * s_b[1] + l[2] * s_b[2];
        }
    }
}

void tsg_rigid_motion_tangents(const tsg_model *m, const double *q, const tsg_rigid_info *ri,
                               const double *motions, size_t k, double *T)
{
    size_t j;
    for (j = 0; j < k; j++)
        tangent(m, q, ri->centre, ri->lmax, motions + 6 * j, T + j, k);
}

/* Householder QR of the r x 6 row-major matrix C in place: its first
   min(r, 6) rows become R (upper triangular), with the singular values of
   C (Golub and Van Loan, Algorithm 5.2.1). */
static void qr_rows(double *C, size_t r)
{
    size_t j, i, c;
    for (j = 0; j < 6 && j < r; j++) {
        double nrm = 0, v0, beta;
        for (i = j; i < r; i++)
            nrm += C[6 * i + j] * C[6 * i + j];
        nrm = sqrt(nrm);
        if (!(nrm > 0))
            continue;
        v0 = C[6 * j + j] + (C[6 * j + j] >= 0 ? nrm : -nrm);
        /* v = (v0, C[j+1..r-1][j]); H = I - 2 v v^T / v^T v */
        beta = v0 * v0;
        for (i = j + 1; i < r; i++)
            beta += C[6 * i + j] * C[6 * i + j];
        for (c = j + 1; c < 6; c++) {
            double d = v0 * C[6 * j + c];
            for (i = j + 1; i < r; i++)
                d += C[6 * i + j] * C[6 * i + c];
            d *= 2 / beta;
            C[6 * j + c] -= d * v0;
            for (i = j + 1; i < r; i++)
                C[6 * i + c] -= d * C[6 * i + j];
        }
        C[6 * j + j] = C[6 * j + j] >= 0 ? -nrm : nrm;
        for (i = j + 1; i < r; i++)
            C[6 * i + j] = 0;
    }
}

/* The null space of the r x 6 matrix C (destroyed): the right singular
   vectors of singular values at most tol times the largest and than 1
   (its rows are dimensionless, of order one), as rows of 6 into basis;
   returns its dimension.  sv (may be NULL) receives the 6 singular values,
   decreasing. */
static size_t null_space6(double *C, size_t r, double tol, double *basis, double *sv)
{
    double a[36], v[36], s[6], work[6];
    size_t i, j, k = 0;
    qr_rows(C, r);
    memset(a, 0, sizeof a);
    memcpy(a, C, 6 * (r < 6 ? r : 6) * sizeof *C);
    if (tsg_svd(a, 6, 6, v, s, work) != 0)
        return 0;
    if (sv)
        memcpy(sv, s, sizeof s);
    for (j = 0; j < 6; j++)
        if (!(s[j] > tol * fmax(1.0, s[0]))) {
            for (i = 0; i < 6; i++)
                basis[6 * k + i] = v[6 * i + j];
            k++;
        }
    return k;
}

/* Appends a row to C (capacity cap rows), unless full. */
static void add_row(double *C, size_t *r, size_t cap, const double row[6])
{
    if (*r < cap)
        memcpy(C + 6 * (*r)++, row, 6 * sizeof *row);
}

/* The net force F_net of the loads lv into ri->net_force (added to it);
   returns the sum of the loads' force magnitudes (their 1-norms). */
static double net_force(const tsg_model *m, const double *lv, tsg_rigid_info *ri)
{
    double Fsum = 0;
    size_t b, k;
    for (b = 0; b < m->nbodies; b++)
        for (k = 0; k < 3; k++) {
            ri->net_force[k] += lv[TSG_LV * b + TSG_LV_F + k];
            Fsum += fabs(lv[TSG_LV * b + TSG_LV_F + k]);
        }
    return Fsum;
}

/* The net force F_net of the loads lv and the largest net force along an
   admissible translation (the null space of the admissibility rows C, r of
   them, with no rotation: rows e_4, e_5, e_6 added), into ri. */
static void free_translation(const tsg_model *m, const double *lv, const double *C, size_t r,
                             double tol, double *work, tsg_rigid_info *ri)
{
    static const double rot[3][6] = { { 0, 0, 0, 1, 0, 0 },
                                      { 0, 0, 0, 0, 1, 0 },
                                      { 0, 0, 0, 0, 0, 1 } };
    double tb[36], Fsum = net_force(m, lv, ri);
    size_t j, nt;
    size_t k;
    memcpy(work, C, 6 * r * sizeof *C);
    memcpy(work + 6 * r, rot, sizeof rot);
    nt = null_space6(work, r + 3, tol, tb, NULL);
    for (j = 0; j < nt; j++) {
        const double *t = tb + 6 * j;
        const double f =
            ri->net_force[0] * t[0] + ri->net_force[1] * t[1] + ri->net_force[2] * t[2];
        if (fabs(f) > fabs(ri->free_force)) {
            ri->free_force = f / norm3(t);
            for (k = 0; k < 3; k++)
                ri->free_dir[k] = t[k] / norm3(t);
        }
    }
    /* against the loads' rounding bound, or tol of their sum */
    ri->unbalanced =
        fabs(ri->free_force) > fmax(tol, (double)(m->nbodies + 1) * DBL_EPSILON) * Fsum;
}

/* The rows of the symmetries of W into S (at most 4 rows of 6):
   F_net . t = 0 where F_net is not zero; w parallel to d where every force
   (each body's F and its lever sum G, over lmax) is parallel to d and no
   generalized moment acts; w = 0 otherwise.  Returns their number. */
static size_t symmetry_rows(const tsg_model *m, const double *lv, double tol,
                            const tsg_rigid_info *ri, double *S)
{
    double big = 0, dir[3] = { 0, 0, 1 }, Fsum = 0;
    size_t b, ns = 0;
    size_t k, c;
    int parallel = 1, moments = 0, any = 0;
    for (b = 0; b < m->nbodies; b++) {
        const double *v = lv + TSG_LV * b;
        if (v[TSG_LV_MEPS] != 0 || v[TSG_LV_MBETA] != 0)
            moments = 1;
        for (k = 0; k < 2; k++) {
            const double *f = v + (k ? TSG_LV_G : TSG_LV_F);
            const double nf = norm3(f) / (k ? ri->lmax : 1);
            Fsum += k ? 0 : fabs(f[0]) + fabs(f[1]) + fabs(f[2]);
            if (nf > big) {
                big = nf;
                for (c = 0; c < 3; c++)
                    dir[c] = f[c] / norm3(f);
            }
        }
    }
    for (b = 0; b < m->nbodies && big > 0; b++)
        for (k = 0; k < 2; k++) {
            const double *f = lv + TSG_LV * b + (k ? TSG_LV_G : TSG_LV_F);
            double cr[3];
            cross(f, dir, cr);
            any |= norm3(f) > 0;
            if (norm3(cr) / (k ? ri->lmax : 1) > tol * big)
                parallel = 0;
        }
    memset(S, 0, 24 * sizeof *S);
    if (norm3(ri->net_force) > tol * Fsum) {
        for (k = 0; k < 3; k++)
            S[k] = ri->net_force[k] / norm3(ri->net_force);
        ns++;
    }
    if (moments || !parallel) {
        for (k = 0; k < 3; k++)
            S[6 * ns++ + 3 + k] = 1;
    } else if (any) {
        /* w normal to two axes normal to dir */
        double a[3] = { 0, 0, 0 }, e1[3], e2[3], n1;
        a[fabs(dir[0]) < 0.6 ? 0 : fabs(dir[1]) < 0.6 ? 1 : 2] = 1;
        cross(dir, a, e1);
        n1 = norm3(e1);
        for (k = 0; k < 3; k++)
            e1[k] /= n1;
        cross(dir, e1, e2);
        for (k = 0; k < 3; k++) {
            S[6 * ns + 3 + k] = e1[k];
            S[6 * (ns + 1) + 3 + k] = e2[k];
        }
        ns += 2;
    }
    return ns;
}

/* The node positions at q into x, their centroid into ri->centre
   (ri->lmax set), and the admissibility rows into C (capacity nq + 3 nn
   rows), dimensionless: each held coordinate's tangent row over its scale,
   each supported node component's velocity over lmax, v_k = lmax t_k +
   w . (r x e_k).  Returns their number.  held, wt (nq), T (6 nq) are
   scratch. */
static size_t admissibility_rows(const tsg_model *m, const double *q, tsg_rigid_info *ri,
                                 unsigned char *held, double *wt, double *T, double *x, double *C)
{
    static const double unit[36] = { 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0,
                                     0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1 };
    const size_t nq = m->nq, nn = m->nnodes, cap = nq + 3 * nn;
    size_t r = 0, i, k;
    tsg_model_node_positions(m, q, x);
    memset(ri->centre, 0, sizeof ri->centre);
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            ri->centre[k] += x[3 * i + k] / (double)nn;
    tsg_model_coord_scales(m, ri->lmax, wt, NULL);
    tsg_model_held(m, held);
    for (i = 0; i < nq && !held[i]; i++)
        ;
    if (i < nq) /* the tangents, for the held coordinates' rows */
        tsg_rigid_motion_tangents(m, q, ri, unit, 6, T);
    for (i = 0; i < nq; i++)
        if (held[i]) {
            double row[6];
            for (k = 0; k < 6; k++)
                row[k] = T[6 * i + k] / wt[i];
            add_row(C, &r, cap, row);
        }
    for (i = 0; i < nn; i++)
        for (k = 0; k < 3; k++)
            if (m->support[i] & (1u << k)) {
                double row[6] = { 0, 0, 0, 0, 0, 0 }, rr[3], e[3] = { 0, 0, 0 }, rx[3];
                size_t c;
                for (c = 0; c < 3; c++)
                    rr[c] = x[3 * i + c] - ri->centre[c];
                e[k] = 1;
                cross(rr, e, rx);
                row[k] = 1;
                for (c = 0; c < 3; c++)
                    row[3 + c] = rx[c] / ri->lmax;
                add_row(C, &r, cap, row);
            }
    return r;
}

tsg_status tsg_rigid_analyse(const tsg_model *m, const double *lv, const double *q, double tol,
                             tsg_rigid_info *ri)
{
    size_t nq, nn, cap, r;
    unsigned char *held = NULL;
    double *C = NULL, *W = NULL, *T = NULL, *x = NULL, *wt = NULL;
    tsg_status st = TSG_ENOMEM;
    memset(ri, 0, sizeof *ri);
    if (!m || !m->general || !m->finalised)
        return TSG_EINVAL;
    nq = m->nq, nn = m->nnodes;
    ri->lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    cap = nq + 3 * nn;
    held = malloc(nq ? nq : 1);
    C = malloc((6 * cap + 6) * sizeof *C);
    W = malloc((6 * cap + 60) * sizeof *W);
    T = malloc((6 * nq + 1) * sizeof *T);
    x = malloc((3 * nn + 1) * sizeof *x);
    wt = malloc((nq + 1) * sizeof *wt);
    if (!held || !C || !W || !T || !x || !wt)
        goto out;
    r = admissibility_rows(m, q, ri, held, wt, T, x, C);
    free_translation(m, lv, C, r, tol, W, ri);
    memcpy(W, C, 6 * r * sizeof *C);
    ri->nadm = null_space6(W, r, tol, ri->admissible, NULL);
    /* the gauge modes: the admissible motions that are symmetries of W,
       the null space of the admissibility rows stacked on the symmetry
       rows (not of the admissible basis' complement: where a motion is
       nearly admissible -- floor bases nearly collinear, the turn about
       their line -- that basis mixes it into the others, and the
       intersection would lose a mode the symmetry rows alone exclude) */
    memcpy(W, C, 6 * r * sizeof *C);
    ri->ngauge = null_space6(W, r + symmetry_rows(m, lv, tol, ri, W + 6 * r), tol, ri->gauge, NULL);
    st = TSG_OK;
out:
    free(held), free(C), free(W), free(T), free(x), free(wt);
    return st;
}

/* The gauge modes along a load path (src/physics/rigid_cache.h). */
struct tsg_rigid_cache {
    size_t cap;          /* rows of A, A0, W */
    unsigned char *held; /* nq */
    double *wt, *T, *x;  /* nq, 6 nq, 3 nn */
    double *A, *A0, *W;  /* the rows [C; S] now, at the last SVD, scratch */
    size_t r0;           /* the rows of A0; 0 if there was no SVD yet */
    double sv0[6];       /* A0's singular values, decreasing */
    size_t k0;           /* its null space: k0 modes ... */
    double gauge0[36];   /* ... (rows of 6, about centre0) */
    double centre0[3];
};

tsg_rigid_cache *tsg_rigid_cache_alloc(const tsg_model *m)
{
    tsg_rigid_cache *c;
    size_t nq, nn;
    if (!m || !m->general || !m->finalised)
        return NULL;
    nq = m->nq, nn = m->nnodes;
    c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->cap = nq + 3 * nn + 4; /* the admissibility rows and at most 4 symmetry rows */
    c->held = malloc(nq + 1);
    c->wt = malloc((nq + 1) * sizeof *c->wt);
    c->T = malloc((6 * nq + 1) * sizeof *c->T);
    c->x = malloc((3 * nn + 1) * sizeof *c->x);
    c->A = malloc(6 * c->cap * sizeof *c->A);
    c->A0 = malloc(6 * c->cap * sizeof *c->A0);
    c->W = malloc(6 * c->cap * sizeof *c->W);
    if (!c->held || !c->wt || !c->T || !c->x || !c->A || !c->A0 || !c->W) {
        tsg_rigid_cache_free(c);
        return NULL;
    }
    return c;
}

void tsg_rigid_cache_free(tsg_rigid_cache *c)
{
    if (!c)
        return;
    free(c->held), free(c->wt), free(c->T), free(c->x), free(c->A), free(c->A0), free(c->W);
    free(c);
}

/* Whether the modes of the last SVD (c->gauge0 about c->centre0), moved to
   the centre ri->centre and made orthonormal (Gram-Schmidt) into ri->gauge,
   are the null space of the r rows c->A to the tolerance of null_space6
   (see tsg_rigid_gauge_cached).  1 if so. */
static int cached_modes_hold(tsg_rigid_cache *c, size_t r, double tol, tsg_rigid_info *ri)
{
    const size_t k = c->k0;
    double d2 = 0, d, res2 = 0, dc[3], n;
    size_t i, j, l;
    if (r != c->r0)
        return 0;
    for (i = 0; i < 6 * r; i++)
        d2 += (c->A[i] - c->A0[i]) * (c->A[i] - c->A0[i]);
    d = sqrt(d2);
    /* Weyl: every singular value of A is within d of A0's; A0's nonzero
       ones stay above the zero threshold */
    if (k < 6 && !(c->sv0[5 - k] - d > tol * fmax(1.0, c->sv0[0] + d)))
        return 0;
    /* a point x moves by lmax t + w x (x - c0) = lmax t' + w x (x - c) with
       t' = t + w x (c - c0) / lmax */
    for (l = 0; l < 3; l++)
        dc[l] = (ri->centre[l] - c->centre0[l]) / ri->lmax;
    for (j = 0; j < k; j++) {
        double *g = ri->gauge + 6 * j, wx[3];
        memcpy(g, c->gauge0 + 6 * j, 6 * sizeof *g);
        cross(g + 3, dc, wx);
        for (l = 0; l < 3; l++)
            g[l] += wx[l];
        for (i = 0; i < j; i++) {
            const double *h = ri->gauge + 6 * i;
            double p = 0;
            for (l = 0; l < 6; l++)
                p += g[l] * h[l];
            for (l = 0; l < 6; l++)
                g[l] -= p * h[l];
        }
        n = 0;
        for (l = 0; l < 6; l++)
            n += g[l] * g[l];
        n = sqrt(n);
        if (!(n > 0)) /* the move made the modes dependent */
            return 0;
        for (l = 0; l < 6; l++)
            g[l] /= n;
    }
    /* the modes are null vectors of A: ||A G||_F bounds its k smallest
       singular values, so that null_space6 would count k zeros */
    for (i = 0; i < r; i++)
        for (j = 0; j < k; j++) {
            double v = 0;
            for (l = 0; l < 6; l++)
                v += c->A[6 * i + l] * ri->gauge[6 * j + l];
            res2 += v * v;
        }
    return sqrt(res2) <= tol * fmax(1.0, c->sv0[0] - d);
}

tsg_status tsg_rigid_gauge_cached(const tsg_model *m, const double *lv, const double *q, double tol,
                                  int fresh, tsg_rigid_cache *c, tsg_rigid_info *ri, int *reused)
{
    size_t r;
    *reused = 0;
    memset(ri, 0, sizeof *ri);
    if (!m || !m->general || !m->finalised || !c)
        return TSG_EINVAL;
    ri->lmax = tsg_model_longest(m) > 0 ? tsg_model_longest(m) : 1;
    r = admissibility_rows(m, q, ri, c->held, c->wt, c->T, c->x, c->A);
    (void)net_force(m, lv, ri);
    r += symmetry_rows(m, lv, tol, ri, c->A + 6 * r);
    if (!fresh && c->r0 > 0 && cached_modes_hold(c, r, tol, ri)) {
        ri->ngauge = c->k0;
        *reused = 1;
        return TSG_OK;
    }
    /* the SVD, as in tsg_rigid_analyse */
    memcpy(c->A0, c->A, 6 * r * sizeof *c->A);
    memcpy(c->W, c->A, 6 * r * sizeof *c->A);
    memset(ri->gauge, 0, sizeof ri->gauge);
    ri->ngauge = null_space6(c->W, r, tol, ri->gauge, c->sv0);
    c->r0 = r, c->k0 = ri->ngauge;
    memcpy(c->gauge0, ri->gauge, sizeof ri->gauge);
    memcpy(c->centre0, ri->centre, sizeof ri->centre);
    return TSG_OK;
}

/* Complete pivoting on rows `rows` (nr of them) of the nq x k matrix T
   (copied into A, nr x k): the chosen rows into pick (their indices into
   q), the pivots' product into *det.  Returns the number of pivots above
   tol times the largest entry. */
static size_t pivot(const double *T, size_t k, const size_t *rows, size_t nr, double tol,
                    size_t *pick, double *A, double *det)
{
    double big = 0;
    size_t g, i, j;
    unsigned char *used = (unsigned char *)(A + nr * k);
    for (i = 0; i < nr; i++) {
        used[i] = 0;
        for (j = 0; j < k; j++) {
            A[i * k + j] = T[rows[i] * k + j];
            big = fmax(big, fabs(A[i * k + j]));
        }
    }
    *det = 1;
    for (g = 0; g < k; g++) {
        double best = 0;
        size_t bi = 0, bj = 0, c;
        for (i = 0; i < nr; i++)
            if (!used[i])
                for (j = g; j < k; j++)
                    if (fabs(A[i * k + j]) > best)
                        best = fabs(A[i * k + j]), bi = i, bj = j;
        if (!(best > tol * big))
            return g;
        /* the column to position g */
        for (i = 0; i < nr; i++) {
            double t = A[i * k + g];
            A[i * k + g] = A[i * k + bj];
            A[i * k + bj] = t;
        }
        used[bi] = 1;
        pick[g] = rows[bi];
        *det *= A[bi * k + g];
        for (i = 0; i < nr; i++)
            if (!used[i]) {
                const double f = A[i * k + g] / A[bi * k + g];
                for (c = g; c < k; c++)
                    A[i * k + c] -= f * A[bi * k + c];
            }
    }
    return k;
}

/* The free position coordinates' rows of the gauge tangents, scaled. */
static size_t gauge_rows(const tsg_model *m, size_t nq, double lmax, double *wt,
                         unsigned char *angle, unsigned char *held, size_t *rows)
{
    size_t i, nr = 0;
    tsg_model_coord_scales(m, lmax, wt, angle);
    tsg_model_held(m, held);
    for (i = 0; i < nq; i++)
        if (!held[i] && !angle[i])
            rows[nr++] = i;
    return nr;
}

size_t tsg_rigid_gauge_nodes(const tsg_model *m, const double *q, const tsg_rigid_info *ri,
                             double tol, size_t *gauge, double *quality, const size_t *current,
                             size_t ncurrent)
{
    const size_t nq = tsg_model_nq(m), k = ri->ngauge;
    double *T = malloc((nq * k + 1) * sizeof *T);
    double *A = malloc((nq * k + nq + 1) * sizeof *A), *wt = malloc((nq ? nq : 1) * sizeof *wt);
    unsigned char *angle = malloc(nq ? nq : 1), *held = malloc(nq ? nq : 1);
    size_t *rows = malloc((nq ? nq : 1) * sizeof *rows), ng = 0, nr, i, j, tmp[6];
    double det = 0, detc = 0;
    if (quality)
        *quality = 0;
    if (!T || !A || !wt || !angle || !held || !rows || k == 0) {
        if (quality && k == 0)
            *quality = 1;
        goto out;
    }
    tsg_rigid_motion_tangents(m, q, ri, ri->gauge, k, T);
    nr = gauge_rows(m, nq, ri->lmax, wt, angle, held, rows);
    for (i = 0; i < nq; i++)
        for (j = 0; j < k; j++)
            T[i * k + j] /= wt[i];
    ng = pivot(T, k, rows, nr, tol, gauge, A, &det);
    if (ng < k) {
        ng = 0;
        goto out;
    }
    if (current && ncurrent == k) {
        if (pivot(T, k, current, k, 0, tmp, A, &detc) < k)
            detc = 0;
        if (quality)
            *quality = fabs(det) > 0 ? fmin(1.0, fabs(detc) / fabs(det)) : 0;
    }
    /* increasing order */
    for (i = 1; i < ng; i++)
        for (j = i; j > 0 && gauge[j - 1] > gauge[j]; j--) {
            size_t t = gauge[j];
            gauge[j] = gauge[j - 1];
            gauge[j - 1] = t;
        }
out:
    free(T), free(A), free(wt), free(angle), free(held), free(rows);
    return ng;
}
