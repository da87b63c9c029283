/* SPDX-License-Identifier: MIT */
/* What tsg_explore needs on a structure of nodes and members (docs/explore.md,
   "Structures of nodes"): the rigid motions the merge aligns over (the
   admissible motions of src/physics/rigid.c), the distance of two states
   after the best such alignment (Kabsch), the mirror symmetry, and the
   contact of the members.  The starts are in explore_starts.c, the merging
   in explore_merge.c. */
#include <math.h>
#include <stdint.h>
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
   the strut's chart) or no such plane exists.  Returns whether there is
   one (n, c into ex), or -1 if out of memory. */
static int find_mirror(tsg_explorer *ex)
{
    const tsg_model *m = ex->model;
    const size_t nn = tsg_model_nnodes(m), nb = tsg_model_nbodies(m);
    const size_t cap = 2 * nb + 4 * nn + 3;
    double *a = calloc(3 * cap, sizeof *a), V[9], s[3], work[3];
    const double *fixed0 = NULL;
    size_t rows = 0, b, i, k;
    int ok = 1, found = 0;
    if (!a)
        return -1;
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
    if (ok && tsg_svd(a, rows > 3 ? rows : 3, 3, V, s, work) == 0 &&
        !(s[2] > SYM_REL * sqrt(3.0))) {
        for (k = 0; k < 3; k++)
            ex->mirror_n[k] = V[3 * k + 2];
        if (fixed0)
            memcpy(ex->mirror_c, fixed0, sizeof ex->mirror_c);
        else
            centroid(tsg_model_node(m, 0), nn, ex->mirror_c);
        found = 1;
    }
    free(a);
    return found;
}

/* ------------------------------------------------------- relabellings */

/* The members at each node, with the class of each member (struts of one
   length, ties of one stiffness, free length and kind: one class) and the
   class of each node (its supports, the start values they hold, its load),
   for the search of the relabellings. */
typedef struct {
    size_t nn, nm;
    size_t *first;  /* nn + 1: node i's members are at[first[i] .. first[i+1]) */
    size_t *other;  /* 2 nm: the member's other node */
    size_t *mclass; /* 2 nm: the member's class */
    size_t *nclass; /* nn */
    size_t *order;  /* nn: the order of the search (breadth first) */
    size_t *parent; /* nn: the node of order[k]'s member found first, or SIZE_MAX */
    size_t *sigma, *inv;
    size_t *found; /* up to SYM_MAX_ORDER permutations of nn */
    size_t nfound;
    unsigned long steps;
} relabel;

/* Node i of model m: its load (the sum of its node loads) into F. */
static void node_force(const tsg_model *m, size_t i, double F[3])
{
    size_t l, node, k;
    double f[3];
    F[0] = F[1] = F[2] = 0;
    for (l = 0; l < tsg_model_nnode_loads(m); l++) {
        tsg_model_node_load(m, l, &node, f);
        if (node == i)
            for (k = 0; k < 3; k++)
                F[k] += f[k];
    }
}

static int same(double a, double b, double scale)
{
    return fabs(a - b) <= SYM_REL * scale;
}

/* Whether (a, b) is a member of class c; its slot's index if so. */
static int has_member(const relabel *R, size_t a, size_t b, size_t c)
{
    size_t k;
    for (k = R->first[a]; k < R->first[a + 1]; k++)
        if (R->other[k] == b && R->mclass[k] == c)
            return 1;
    return 0;
}

/* Whether node v may go to a, given the nodes mapped before it. */
static int fits(const relabel *R, size_t v, size_t a)
{
    size_t k;
    if (R->inv[a] != SIZE_MAX || R->nclass[a] != R->nclass[v] ||
        R->first[a + 1] - R->first[a] != R->first[v + 1] - R->first[v])
        return 0;
    for (k = R->first[v]; k < R->first[v + 1]; k++) {
        const size_t u = R->other[k];
        if (R->sigma[u] != SIZE_MAX && !has_member(R, a, R->sigma[u], R->mclass[k]))
            return 0;
    }
    return 1;
}

/* Depth-first over the search order from position pos: every relabelling
   is stored until SYM_MAX_ORDER of them, or SYM_MAX_STEPS nodes tried. */
static void search(relabel *R, size_t pos)
{
    size_t v, a, k;
    if (R->nfound >= SYM_MAX_ORDER || R->steps >= SYM_MAX_STEPS)
        return;
    if (pos == R->nn) {
        /* the identity is found[0] already */
        for (k = 0; k < R->nn && R->sigma[k] == k; k++)
            ;
        if (k < R->nn)
            memcpy(R->found + R->nfound++ * R->nn, R->sigma, R->nn * sizeof *R->sigma);
        return;
    }
    v = R->order[pos];
    /* a node met through a member goes where that member goes; a new
       component's first node anywhere its class allows */
    for (k = 0; k < (R->parent[v] == SIZE_MAX
                         ? R->nn
                         : R->first[R->sigma[R->parent[v]] + 1] - R->first[R->sigma[R->parent[v]]]);
         k++) {
        a = R->parent[v] == SIZE_MAX ? k : R->other[R->first[R->sigma[R->parent[v]]] + k];
        R->steps++;
        if (!fits(R, v, a))
            continue;
        R->sigma[v] = a, R->inv[a] = v;
        search(R, pos + 1);
        R->sigma[v] = SIZE_MAX, R->inv[a] = SIZE_MAX;
        if (R->nfound >= SYM_MAX_ORDER || R->steps >= SYM_MAX_STEPS)
            return;
    }
}

/* The relabellings of the nodes that map every member onto a member of its
   class and every node onto one of its class: with the same state moved to
   the new numbers, a state of the same Pi, an equilibrium onto an
   equilibrium.  Only where every load is a node load (a strut's load or
   moment would need its strut's image) and the structure has at most
   SYM_MAX_NODES nodes.  Into R->found (the identity first). */
static tsg_status find_relabellings(const tsg_explorer *ex, relabel *R)
{
    const tsg_model *m = ex->model;
    const size_t nn = tsg_model_nnodes(m), n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    const size_t nm = n + nt;
    double *F = NULL, fscale = 0;
    size_t i, j, k, c, nd[2], head = 0, tail = 0;
    memset(R, 0, sizeof *R);
    R->nn = nn, R->nm = nm;
    R->found = malloc((SYM_MAX_ORDER * nn + 1) * sizeof *R->found);
    if (!R->found)
        return TSG_ENOMEM;
    for (i = 0; i < nn; i++)
        R->found[i] = i;
    R->nfound = 1;
    if (tsg_model_nloads(m) > 0 || nn > SYM_MAX_NODES || nm > 4 * SYM_MAX_NODES || nn == 0)
        return TSG_OK;
    R->first = calloc(nn + 1, sizeof *R->first);
    R->other = malloc((2 * nm + 1) * sizeof *R->other);
    R->mclass = malloc((2 * nm + 1) * sizeof *R->mclass);
    R->nclass = malloc(nn * sizeof *R->nclass);
    R->order = malloc(nn * sizeof *R->order);
    R->parent = malloc(nn * sizeof *R->parent);
    R->sigma = malloc(nn * sizeof *R->sigma);
    R->inv = malloc(nn * sizeof *R->inv);
    F = malloc(3 * nn * sizeof *F);
    if (!R->first || !R->other || !R->mclass || !R->nclass || !R->order || !R->parent ||
        !R->sigma || !R->inv || !F) {
        free(F);
        return TSG_ENOMEM;
    }
    /* the members at each node (counting sort by node) */
    for (j = 0; j < nm; j++) {
        if (j < n)
            tsg_model_strut_nodes(m, j, nd);
        else
            tsg_model_tie_nodes(m, j - n, nd);
        R->first[nd[0] + 1]++, R->first[nd[1] + 1]++;
    }
    for (i = 0; i < nn; i++)
        R->first[i + 1] += R->first[i];
    for (i = 0; i < nn; i++)
        R->sigma[i] = R->first[i]; /* fill pointers */
    for (j = 0; j < nm; j++) {
        size_t cls = j;
        if (j < n)
            tsg_model_strut_nodes(m, j, nd);
        else
            tsg_model_tie_nodes(m, j - n, nd);
        /* the class: the first member of the same kind and numbers */
        for (k = 0; k < j; k++) {
            if ((k < n) != (j < n))
                continue;
            if (j < n ? same(tsg_model_length(m, k), tsg_model_length(m, j), ex->lmax)
                      : (tsg_model_tie(m, k - n)->kind == tsg_model_tie(m, j - n)->kind &&
                         same(tsg_model_tie(m, k - n)->k, tsg_model_tie(m, j - n)->k,
                              tsg_model_tie(m, j - n)->k) &&
                         same(tsg_model_tie(m, k - n)->free_length,
                              tsg_model_tie(m, j - n)->free_length, ex->lmax))) {
                cls = k;
                break;
            }
        }
        for (c = 0; c < 2; c++) {
            const size_t at = R->sigma[nd[c]]++;
            R->other[at] = nd[1 - c];
            R->mclass[at] = cls;
        }
    }
    /* the class of each node: its supports, their start values, its load */
    for (i = 0; i < nn; i++) {
        node_force(m, i, F + 3 * i);
        for (k = 0; k < 3; k++)
            fscale = fmax(fscale, fabs(F[3 * i + k]));
    }
    for (i = 0; i < nn; i++) {
        const unsigned sp = tsg_model_supported(m, i);
        R->nclass[i] = i;
        for (j = 0; j < i; j++) {
            int eq = tsg_model_supported(m, j) == sp;
            for (k = 0; k < 3 && eq; k++)
                eq = same(F[3 * i + k], F[3 * j + k], fscale) &&
                     (!(sp & (1u << k)) ||
                      same(tsg_model_node(m, i)[k], tsg_model_node(m, j)[k], ex->lmax));
            if (eq) {
                R->nclass[i] = j;
                break;
            }
        }
    }
    free(F);
    /* breadth first, each node after a neighbour where it has one */
    for (i = 0; i < nn; i++)
        R->sigma[i] = R->inv[i] = R->parent[i] = SIZE_MAX;
    for (i = 0; i < nn; i++) {
        if (R->inv[i] != SIZE_MAX)
            continue;
        R->inv[i] = 1, R->order[tail++] = i;
        while (head < tail) {
            const size_t v = R->order[head++];
            for (k = R->first[v]; k < R->first[v + 1]; k++)
                if (R->inv[R->other[k]] == SIZE_MAX) {
                    R->inv[R->other[k]] = 1;
                    R->parent[R->other[k]] = v;
                    R->order[tail++] = R->other[k];
                }
        }
    }
    for (i = 0; i < nn; i++)
        R->inv[i] = SIZE_MAX;
    search(R, 0);
    return TSG_OK;
}

static void relabel_free(relabel *R)
{
    free(R->first), free(R->other), free(R->mclass), free(R->nclass), free(R->order);
    free(R->parent), free(R->sigma), free(R->inv), free(R->found);
}

tsg_status tsg_explore_nodes_symmetry(tsg_explorer *ex)
{
    const size_t nn = ex->np;
    relabel R;
    tsg_status st;
    size_t g;
    int mirror = 0;
    if (ex->o.symmetry == TSG_SYMMETRY_MIRROR && (mirror = find_mirror(ex)) < 0)
        return TSG_ENOMEM;
    st = find_relabellings(ex, &R);
    if (st != TSG_OK) {
        relabel_free(&R);
        return st;
    }
    /* the identity first, each relabelling, and with the mirror each of
       them mirrored */
    ex->nsym = R.nfound * (mirror ? 2 : 1);
    ex->perm = malloc((ex->nsym * nn + 1) * sizeof *ex->perm);
    ex->pmirror = calloc(ex->nsym + 1, 1);
    if (!ex->perm || !ex->pmirror) {
        relabel_free(&R);
        return TSG_ENOMEM;
    }
    for (g = 0; g < ex->nsym; g++) {
        memcpy(ex->perm + g * nn, R.found + (g % R.nfound) * nn, nn * sizeof *ex->perm);
        ex->pmirror[g] = g >= R.nfound;
        ex->nmirror += ex->pmirror[g];
    }
    ex->nrelabel = R.nfound;
    ex->relabel_cut = R.nfound >= SYM_MAX_ORDER || R.steps >= SYM_MAX_STEPS;
    relabel_free(&R);
    return TSG_OK;
}

void tsg_explore_images_nodes(tsg_explorer *ex)
{
    const double *n = ex->mirror_n, *c = ex->mirror_c;
    const double *X = ex->img;
    size_t g, i, k;
    for (g = 1; g < ex->nsym; g++) {
        double *I = ex->img + g * 3 * ex->np;
        const size_t *s = ex->perm + g * ex->np;
        for (i = 0; i < ex->np; i++) {
            const double *x = X + 3 * i;
            double *y = I + 3 * s[i];
            const double p =
                ex->pmirror[g] ? (x[0] - c[0]) * n[0] + (x[1] - c[1]) * n[1] + (x[2] - c[2]) * n[2]
                               : 0;
            for (k = 0; k < 3; k++)
                y[k] = x[k] - 2 * p * n[k];
        }
    }
}

/* ------------------------------------------------------- contact */

void tsg_explore_contact_nodes(const tsg_model *m, const double *x, double radius,
                               tsg_contact_report *rep)
{
    /* tsg_contact_check_nodes fails only for want of memory (m is a
       structure of nodes, radius valid): the contact is then unknown, and
       the state is not taken as free of it */
    if (tsg_contact_check_nodes(m, x, radius, rep) != TSG_OK) {
        memset(rep, 0, sizeof *rep);
        rep->strut_distance = rep->tie_distance = NAN;
        rep->touching = 1;
    }
}
