/* SPDX-License-Identifier: MIT */
/* Merging the equilibria of an exploration: the symmetry group of the
   model, the canonical form of a state, the distance between two states up
   to the group, and the merge of a block's records into the distinct
   entries (src/analysis/explore.c is the driver). */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "analysis/driver.h"
#include "analysis/explore_impl.h"
#include "analysis/explore_parts.h"
#include "core/status_impl.h"
#include "core/problem_impl.h" /* the problem's model and options */
#include "tsg_energy.h"
#include "tsg_verify.h"

static int close_rel(double x, double y, double scale)
{
    return fabs(x - y) <= SYM_REL * scale;
}

static size_t sym_strut(const sym_op *g, size_t j, size_t n)
{
    return g->refl ? (g->k + n - j % n) % n : (j + g->k) % n;
}

static void sym_point(const sym_op *g, size_t n, const double *p, double *o)
{
    const double th = 2 * M_PI * (double)g->k / (double)n, c = cos(th), s = sin(th);
    const double y = g->refl ? -p[1] : p[1];
    o[0] = c * p[0] - s * y;
    o[1] = s * p[0] + c * y;
    o[2] = g->zflip ? -p[2] : p[2];
}

/* Is the model invariant under g?  Lengths, ties (stiffness, free length,
   kind), fixed coordinates (a and b together, at mapped positions; no fixed
   angle), no slots, no generalized moment, forces mapped. */
int tsg_explore_symmetric_under(const tsg_explorer *ex, const sym_op *g)
{
    const tsg_model *m = ex->model;
    const size_t n = ex->n, nt = ex->nt;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    double fscale = 0;
    size_t j, i, l;
    for (j = 0; j < n; j++) {
        const double *v = ex->lv + TSG_LV * j;
        fscale = fmax(fscale, fmax(fabs(v[0]) + fabs(v[1]) + fabs(v[2]),
                                   (fabs(v[3]) + fabs(v[4]) + fabs(v[5])) / ex->lmax));
    }
    for (i = 0; i < 2 * TSG_QPS * n; i++)
        if (isfinite(i < TSG_QPS * n ? lo[i] : hi[i - TSG_QPS * n]))
            return 0;
    for (j = 0; j < n; j++) {
        const size_t jj = sym_strut(g, j, n);
        const unsigned f = tsg_model_fixed(m, j);
        const double *v = ex->lv + TSG_LV * j, *w = ex->lv + TSG_LV * jj;
        const double *a = ex->q0 + TSG_QPS * j, *b = ex->q0 + TSG_QPS * jj;
        double pa[3] = { a[TSG_Q_A], a[TSG_Q_B], 0 }, pm[3];
        if (!close_rel(tsg_model_length(m, j), tsg_model_length(m, jj), ex->lmax))
            return 0;
        if (f != tsg_model_fixed(m, jj) || (f != 0 && f != (TSG_FIX_A | TSG_FIX_B)))
            return 0;
        sym_point(g, n, pa, pm);
        if (f &&
            (!close_rel(pm[0], b[TSG_Q_A], ex->lmax) || !close_rel(pm[1], b[TSG_Q_B], ex->lmax)))
            return 0;
        if (ex->moment[j])
            return 0;
        for (i = 0; i < 2; i++) {
            const double *F = v + 3 * i, *G = w + 3 * i, sc = i ? ex->lmax : 1;
            double MF[3];
            sym_point(g, n, F, MF);
            if (!close_rel(MF[0], G[0], fscale * sc) || !close_rel(MF[1], G[1], fscale * sc) ||
                !close_rel(MF[2], G[2], fscale * sc))
                return 0;
        }
    }
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        const size_t s1 = sym_strut(g, t->strut1, n), s2 = sym_strut(g, t->strut2, n);
        int found = 0;
        for (l = 0; l < nt && !found; l++) {
            const tsg_tie *u = tsg_model_tie(m, l);
            int same =
                u->strut1 == s1 && u->end1 == t->end1 && u->strut2 == s2 && u->end2 == t->end2;
            int swapped =
                u->strut1 == s2 && u->end1 == t->end2 && u->strut2 == s1 && u->end2 == t->end1;
            found = (same || swapped) && u->kind == t->kind && close_rel(u->k, t->k, t->k) &&
                    close_rel(u->free_length, t->free_length, ex->lmax);
        }
        if (!found)
            return 0;
    }
    return 1;
}

/* Angles to (-pi, pi]; for a strut with no generalized moment and no fixed
   angle, the twin (eps + pi, pi - beta) of the same strut direction is taken
   when cos beta < 0, so that such a strut is stored in the thesis' chart
   cos beta >= 0.  (With a generalized moment the twin is a different
   load: M_beta acts along (0, cos eps, sin eps), which the twin reverses.) */
static double wrap(double x)
{
    double r = remainder(x, 2 * M_PI);
    return r <= -M_PI ? r + 2 * M_PI : r;
}

void tsg_explore_canonical(const tsg_explorer *ex, double *q)
{
    size_t j;
    if (ex->general)
        return; /* its states are compared by their nodes alone */
    for (j = 0; j < ex->n; j++) {
        double *e = q + TSG_QPS * j + TSG_Q_EPS, *b = q + TSG_QPS * j + TSG_Q_BETA;
        const unsigned f = tsg_model_fixed(ex->model, j);
        if (!(f & TSG_FIX_EPS))
            *e = wrap(*e);
        if (!(f & TSG_FIX_BETA))
            *b = wrap(*b);
        if (!ex->moment[j] && !(f & (TSG_FIX_EPS | TSG_FIX_BETA)) && cos(*b) < 0) {
            *e = wrap(*e + M_PI);
            *b = wrap(M_PI - *b);
        }
    }
}

/* ------------------------------------------------------------ merging */

/* Bases and tops of q into P (6n: E then A). */
void tsg_explore_points(const tsg_explorer *ex, const double *q, double *P)
{
    if (ex->general)
        tsg_model_node_positions(ex->model, q, P);
    else
        tsg_model_points(ex->model, q, P, P + 3 * ex->n);
}

/* Distance of the candidate (points X, coordinates qx; qx may be NULL when
   no strut carries a moment) from entry y: the largest difference of a base
   or top coordinate over the longest strut after the best planar rigid motion
   of the candidate onto y (for the rigid modes there are), and of the angles
   of the struts that carry a generalized moment. */
double tsg_explore_distance(const tsg_explorer *ex, const double *X, const double *qx,
                            const entry *y)
{
    const size_t np = 2 * ex->n;
    const double *Y = y->P;
    double c = 1, s = 0, tx = 0, ty = 0, cx = 0, cy = 0, d = 0;
    size_t i, j;
    if (ex->general)
        return tsg_explore_distance_nodes(ex, X, Y);
    if (ex->rigid & 4u) {
        /* Procrustes in the plane (as tests/test_thesis.c planar_fit) */
        double rx = 0, ry = 0, sxx = 0, sxy = 0, th;
        for (i = 0; i < np; i++)
            cx += X[3 * i], cy += X[3 * i + 1], rx += Y[3 * i], ry += Y[3 * i + 1];
        cx /= (double)np, cy /= (double)np, rx /= (double)np, ry /= (double)np;
        for (i = 0; i < np; i++) {
            double x = X[3 * i] - cx, yy = X[3 * i + 1] - cy;
            double XX = Y[3 * i] - rx, YY = Y[3 * i + 1] - ry;
            sxx += x * XX + yy * YY;
            sxy += x * YY - yy * XX;
        }
        th = atan2(sxy, sxx);
        c = cos(th), s = sin(th), tx = rx, ty = ry;
    } else if (ex->rigid & 3u) {
        for (i = 0; i < np; i++) {
            if (ex->rigid & 1u)
                tx += Y[3 * i] - X[3 * i];
            if (ex->rigid & 2u)
                ty += Y[3 * i + 1] - X[3 * i + 1];
        }
        tx /= (double)np, ty /= (double)np;
    }
    for (i = 0; i < np; i++) {
        double x = X[3 * i] - cx, yy = X[3 * i + 1] - cy;
        d = fmax(d, fabs(c * x - s * yy + tx - Y[3 * i]));
        d = fmax(d, fabs(s * x + c * yy + ty - Y[3 * i + 1]));
        d = fmax(d, fabs(X[3 * i + 2] - Y[3 * i + 2]));
    }
    d /= ex->lmax;
    if (qx)
        for (j = 0; j < ex->n; j++)
            if (ex->moment[j]) {
                d = fmax(d,
                         fabs(wrap(qx[TSG_QPS * j + TSG_Q_EPS] - y->q[TSG_QPS * j + TSG_Q_EPS])));
                d = fmax(d,
                         fabs(wrap(qx[TSG_QPS * j + TSG_Q_BETA] - y->q[TSG_QPS * j + TSG_Q_BETA])));
            }
    return d;
}

/* The images of the candidate's points under the symmetry group: image g
   is strut j's point moved to strut sym_strut(g, j) and mapped by g. */
static void images(tsg_explorer *ex)
{
    const size_t n = ex->n;
    size_t g, j, e;
    if (ex->general) {
        tsg_explore_images_nodes(ex);
        return;
    }
    for (g = 1; g < ex->nsym; g++) {
        double *I = ex->img + g * 6 * n;
        for (e = 0; e < 2; e++)
            for (j = 0; j < n; j++)
                sym_point(&ex->symk[g], n, ex->img + 3 * (e * n + j),
                          I + 3 * (e * n + sym_strut(&ex->symk[g], j, n)));
    }
}

/* First index in order[] with pi >= x. */
static size_t lower_bound(const tsg_explorer *ex, double x)
{
    size_t lo = 0, hi = ex->nent;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (ex->ent[ex->order[mid]].pi < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static tsg_status merge_one(tsg_explorer *ex, size_t start, const double *rec)
{
    const double pi = rec[REC_PI];
    const double *q = rec + REC_Q;
    double best = HUGE_VAL, win;
    size_t k, g, pos, hit = 0;
    tsg_explore_points(ex, q, ex->img);
    images(ex);
    for (k = lower_bound(ex, pi - PI_WINDOW * (2 * fabs(pi) + ex->eref)); k < ex->nent; k++) {
        const entry *y = &ex->ent[ex->order[k]];
        win = PI_WINDOW * (fabs(pi) + fabs(y->pi) + ex->eref);
        if (y->pi > pi + win)
            break;
        if (fabs(y->pi - pi) > win)
            continue;
        for (g = 0; g < ex->nsym; g++) {
            double d = tsg_explore_distance(ex, ex->img + g * 3 * ex->np, g == 0 ? q : NULL, y);
            /* the closest; between equally close ones the first found */
            if (d < best || (d == best && ex->order[k] < hit)) {
                best = d;
                hit = ex->order[k];
            }
        }
    }
    /* the start that is the load path's end itself marks its entry */
    const int from_end = ex->qL && start == ex->o.starts + 1;
    if (best <= ex->o.tol) {
        ex->ent[hit].count++;
        ex->ent[hit].path_end |= from_end;
        return TSG_OK;
    }
    if (ex->nent == ex->cap) {
        size_t nc = ex->cap ? 2 * ex->cap : 16;
        entry *ne = realloc(ex->ent, nc * sizeof *ne);
        size_t *no;
        if (!ne)
            return TSG_ENOMEM;
        ex->ent = ne;
        no = realloc(ex->order, nc * sizeof *no);
        if (!no)
            return TSG_ENOMEM;
        ex->order = no;
        ex->cap = nc;
    }
    {
        entry *e = &ex->ent[ex->nent];
        e->q = malloc(ex->nq * sizeof *e->q);
        e->P = malloc(3 * ex->np * sizeof *e->P);
        if (!e->q || !e->P) {
            free(e->q);
            free(e->P);
            return TSG_ENOMEM;
        }
        memcpy(e->q, q, ex->nq * sizeof *e->q);
        memcpy(e->P, ex->img, 3 * ex->np * sizeof *e->P);
        e->pi = pi;
        e->count = 1;
        e->first = start;
        e->path_end = from_end;
    }
    pos = lower_bound(ex, pi);
    memmove(ex->order + pos + 1, ex->order + pos, (ex->nent - pos) * sizeof *ex->order);
    ex->order[pos] = ex->nent;
    ex->nent++;
    return TSG_OK;
}

tsg_status tsg_explorer_merge(tsg_explorer *ex, size_t b, const double *rec)
{
    const size_t nb = tsg_explorer_block_starts(ex, b);
    double t0 = tsg_seconds();
    size_t i;
    /* blocks may be left out (never started after a stop), not repeated */
    if (b < ex->merged_blocks)
        return TSG_EINVAL;
    for (i = 0; i < nb; i++) {
        const double *r = rec + i * ex->stride;
        const double out = r[REC_OUTCOME];
        if (out == OUTCOME_SKIPPED)
            continue;
        ex->attempted++;
        ex->iterations += (unsigned long long)r[REC_ITER];
        if (out == 0) {
            tsg_status st;
            ex->converged++;
            st = merge_one(ex, b * TSG_EXPLORE_BLOCK + i, r);
            if (st != TSG_OK)
                return st;
        } else {
            int code = (int)out;
            if (code < 0 || code > TSG_EBACKEND)
                code = TSG_EINVAL;
            ex->failed[code]++;
        }
    }
    ex->merged_blocks = b + 1;
    ex->t_merge += tsg_seconds() - t0;
    if (ex->progress && ex->progress(ex->merged_blocks == tsg_explorer_nblocks(ex)
                                         ? ex->total
                                         : ex->merged_blocks * TSG_EXPLORE_BLOCK,
                                     ex->total, ex->nent, ex->user))
        tsg_explorer_stop(ex);
    return TSG_OK;
}
