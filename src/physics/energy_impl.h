/* SPDX-License-Identifier: MIT */
/* Private: the per-strut and per-tie kernels of the energy (src/physics/energy.c),
   shared by the dense Hessian there and the sparse one (src/physics/energy_sparse.c).
   Pure functions of the model and the coordinates: no I/O, no allocation. */
#ifndef TSG_ENERGY_IMPL_H
#define TSG_ENERGY_IMPL_H

#include <math.h>
#include <string.h>

#include "core/model_impl.h"
#include "tsg_energy.h"

/* Strut direction s (eq. 2.36) and its first and second derivatives with
   respect to eps and beta (docs/model.md). */
typedef struct {
    double s[3], se[3], sb[3], see[3], seb[3], sbb[3];
} strut_frame;

static inline void frame(double eps, double beta, strut_frame *f)
{
    double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta);
    f->s[0] = sb, f->s[1] = -se * cb, f->s[2] = ce * cb;
    f->se[0] = 0, f->se[1] = -ce * cb, f->se[2] = -se * cb;
    f->sb[0] = cb, f->sb[1] = se * sb, f->sb[2] = -ce * sb;
    f->see[0] = 0, f->see[1] = se * cb, f->see[2] = -ce * cb;
    f->seb[0] = 0, f->seb[1] = ce * sb, f->seb[2] = se * sb;
    f->sbb[0] = -sb, f->sbb[1] = se * cb, f->sbb[2] = -ce * cb;
}

static inline double dot3(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}

/* One tie at q: its ends, length, direction and the derivatives of its
   length w with respect to the coordinates of its two struts, the eight
   numbers q_a of the first end's strut (a = 0..3) then the second's
   (a = 4..7). */
typedef struct {
    size_t js[2]; /* the struts of the first and second end */
    double cs[2]; /* distance of each end from its base (0 or Ls) */
    const strut_frame *f[2];
    strut_frame fl[2]; /* frames when no cache is given */
    double w;          /* length */
    double u[3];       /* unit vector from the first end to the second */
    double v[8];       /* dw/dq = u . dd/dq, d = r - p (r the second end) */
} tie_geo;

/* Fills *g for tie t at q, with the strut frames fr (n of them) or, if fr
   is NULL, frames computed here; derivatives only if `derivs`.  The point
   at distance c along a strut has dp/da = e_x, dp/db = e_y,
   dp/deps = c s_eps, dp/dbeta = c s_beta (eqs. 2.40-2.42).  Returns 0 if
   the tie has zero length (derivatives undefined). */
static inline int tie_geometry(const tsg_model *m, const double *q, const strut_frame *fr,
                               const tsg_tie *t, int derivs, tie_geo *g)
{
    double p[2][3], d[3];
    int side, k;
    g->js[0] = t->strut1, g->js[1] = t->strut2;
    g->cs[0] = t->end1 == TSG_TOP ? m->length[t->strut1] : 0;
    g->cs[1] = t->end2 == TSG_TOP ? m->length[t->strut2] : 0;
    for (side = 0; side < 2; side++) {
        const double *qj = q + TSG_QPS * g->js[side];
        if (fr) {
            g->f[side] = &fr[g->js[side]];
        } else {
            frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &g->fl[side]);
            g->f[side] = &g->fl[side];
        }
        for (k = 0; k < 3; k++)
            p[side][k] = g->cs[side] * g->f[side]->s[k];
        p[side][0] += qj[TSG_Q_A];
        p[side][1] += qj[TSG_Q_B];
    }
    for (k = 0; k < 3; k++)
        d[k] = p[1][k] - p[0][k];
    g->w = sqrt(dot3(d, d));
    if (!derivs)
        return 1;
    if (!(g->w > 0))
        return 0;
    {
        const double inv = 1 / g->w;
        for (k = 0; k < 3; k++)
            g->u[k] = d[k] * inv;
    }
    /* -dp/dq for the first end, +dr/dq for the second; a base (c = 0)
       does not turn with eps and beta */
    g->v[0] = -g->u[0], g->v[1] = -g->u[1];
    g->v[4] = g->u[0], g->v[5] = g->u[1];
    for (side = 0; side < 2; side++) {
        const double sc = side ? g->cs[1] : -g->cs[0];
        double *v = g->v + 4 * side;
        if (sc != 0) {
            v[2] = sc * dot3(g->u, g->f[side]->se);
            v[3] = sc * dot3(g->u, g->f[side]->sb);
        } else {
            v[2] = v[3] = 0;
        }
    }
    return 1;
}

/* The 8 x 8 matrix c1 (u.dd_a)(u.dd_b) + c2 (dd_a . dd_b) + c3 u . d2d/dq_a dq_b
   over the coordinates of the tie's two struts (tie_geo's order), by its
   4 x 4 blocks: B receives rows 4 si .. 4 si + 3 and columns 4 sj .. 4 sj + 3.
   With c1 = k - t/w, c2 = t/w, c3 = t (t the tension) it is the tie's
   energy Hessian, the derivative of eqs. 3.43-3.46; with c1 = -mu/w,
   c2 = mu/w, c3 = mu it is mu times the Hessian of its length w, since
   d2w = (dd.dd - (u.dd)(u.dd))/w + u.d2d.  The third term has only the
   angle pairs of one strut: c s_ee, c s_eb, c s_bb of docs/model.md. */
static inline void tie_hessian_block(const tie_geo *g, double c1, double c2, double c3, int si,
                                     int sj, double B[4][4])
{
    /* dd/dq: -e_x, -e_y for the first end's base, +e_x, +e_y for the
       second's; the angle columns are -c0 s_eps, -c0 s_beta of the first
       end, +c1 s_eps, +c1 s_beta of the second.  So dd_a . dd_b is +-1 or 0
       between base columns, a signed component of an angle column between a
       base and an angle column, and a dot product between angle columns.
       A base end (c = 0) has no angle columns: those rows or columns of B
       are zero, and only the first tie_block_size() are written. */
    const double gi = si ? 1.0 : -1.0, gj = sj ? 1.0 : -1.0;
    const double ci = gi * g->cs[si], cj = gj * g->cs[sj];
    const strut_frame *fi = g->f[si], *fj = g->f[sj];
    const double *vi = g->v + 4 * si, *vj = g->v + 4 * sj;
    double G[4][4];
    int a, b;
    G[0][0] = G[1][1] = gi * gj;
    G[0][1] = G[1][0] = 0;
    if (cj != 0) {
        G[0][2] = gi * cj * fj->se[0], G[0][3] = gi * cj * fj->sb[0];
        G[1][2] = gi * cj * fj->se[1], G[1][3] = gi * cj * fj->sb[1];
    }
    if (ci != 0) {
        G[2][0] = gj * ci * fi->se[0], G[2][1] = gj * ci * fi->se[1];
        G[3][0] = gj * ci * fi->sb[0], G[3][1] = gj * ci * fi->sb[1];
    }
    if (ci != 0 && cj != 0) {
        G[2][2] = ci * cj * dot3(fi->se, fj->se), G[2][3] = ci * cj * dot3(fi->se, fj->sb);
        G[3][2] = ci * cj * dot3(fi->sb, fj->se), G[3][3] = ci * cj * dot3(fi->sb, fj->sb);
    }
    {
        const int ni = ci != 0 ? 4 : 2, nj = cj != 0 ? 4 : 2;
        for (a = 0; a < ni; a++)
            for (b = 0; b < nj; b++)
                B[a][b] = c1 * vi[a] * vj[b] + c2 * G[a][b];
    }
    if (si == sj && ci != 0) {
        const double sc = c3 * ci;
        const double heb = sc * dot3(g->u, fi->seb);
        B[2][2] += sc * dot3(g->u, fi->see);
        B[2][3] += heb;
        B[3][2] += heb;
        B[3][3] += sc * dot3(g->u, fi->sbb);
    }
}

/* The rows (or columns) of a block of tie_hessian_block that end `side`
   of the tie has: 2 at a base, 4 at a top. */
static inline int tie_block_size(const tie_geo *g, int side)
{
    return g->cs[side] != 0 ? 4 : 2;
}

/* Extension that carries tension: w - w0 for a spring; max(0, w - w0) for a
   cable, which is slack when shorter than its free length. */
static inline double tie_extension(const tsg_tie *t, double w)
{
    const double ext = w - t->free_length; /* tsg_tie_tension / k, inline */
    return t->kind == TSG_TIE_CABLE && ext < 0 ? 0 : ext;
}

/* 1 if tie t carries no stiffness at length w (a slack cable). */
static inline int tie_slack(const tsg_tie *t, double w)
{
    return t->kind == TSG_TIE_CABLE && w <= t->free_length;
}

/* The angle block of the load's Hessian on one strut, -d2(G.s)/d(eps,beta)^2
   of eqs. 3.26-3.36: h[0] the (eps, eps) entry, h[1] (eps, beta), h[2]
   (beta, beta). */
static inline void load_hessian_angles(const double *v, const strut_frame *f, double h[3])
{
    h[0] = -dot3(v + TSG_LV_G, f->see);
    h[1] = -dot3(v + TSG_LV_G, f->seb);
    h[2] = -dot3(v + TSG_LV_G, f->sbb);
}

/* The angle block of mult times the Hessian of the ground constraint
   A_z = Ls cos eps cos beta (eq. 3.7) of a strut of length Ls, as in
   load_hessian_angles. */
static inline void ground_hessian_angles(double mult, double Ls, double eps, double beta,
                                         double h[3])
{
    double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta), L = mult * Ls;
    h[0] = -L * ce * cb;
    h[1] = L * se * sb;
    h[2] = -L * ce * cb;
}

/* Where a Hessian goes: a dense row-major matrix (src/physics/energy.c) or
   the sparse lower triangle of src/physics/energy_sparse.c, each behind these
   operations, so that the energy's one loop fills either. */
typedef struct hess_sink hess_sink;
struct hess_sink {
    /* sets every value to zero */
    void (*clear)(const hess_sink *sink);
    /* adds the Hessian blocks of tie_hessian_block with c1, c2, c3 for tie
       `tie` with geometry *g */
    void (*add_tie)(const hess_sink *sink, size_t tie, const tie_geo *g, double c1, double c2,
                    double c3);
    /* adds the angle block h (eps-eps, eps-beta, beta-beta) of strut `strut` */
    void (*add_angles)(const hess_sink *sink, size_t strut, const double h[3]);
    /* after the last addition (NULL: nothing to do) */
    void (*finish)(const hess_sink *sink);
    void *matrix; /* the sink's own: the dense array, or the sparse Hessian */
    size_t nq;    /* order of the matrix (4n; tsg_model_nq) */
    /* adds the symmetric n x n matrix H (row-major) at the coordinates
       idx[0..n-1], which may repeat: H[a][b] goes to entry (idx[a], idx[b])
       when idx[a] >= idx[b] (the lower triangle; a repeated coordinate's
       pairs all land on its own entries).  The general model's kernel uses
       only this (NULL: the sink takes thesis models only). */
    void (*add_entries)(const hess_sink *sink, size_t n, const size_t *idx, const double *H);
};

/* The add_entries of the sparse sink (src/physics/energy_bodies_sparse.c):
   each entry found in the pattern of the tsg_sparse_hessian sink->matrix by
   a binary search of its column. */
void tsg_sparse_add_entries(const hess_sink *sink, size_t n, const size_t *idx, const double *H);

/* Pi, its gradient and its Hessian into *sink (each may be NULL), with the
   frames of every strut computed into fr (n frames) or, if fr is NULL, where
   they are needed: the one loop behind tsg_energy_work and the sparse
   assembly.  The sink is cleared first.  TSG_EDOMAIN at a zero-length tie. */
tsg_status tsg_energy_eval(const tsg_model *m, const double *lv, const double *q, strut_frame *fr,
                           double *pi, double *grad, const hess_sink *sink);

/* The place in the active coordinates of a coordinate that is not one
   (tsg_energy_active). */
#define TSG_INACTIVE ((size_t)-1)

/* For Newton's method on the active coordinates (pos[i] the place of
   coordinate i among them, in increasing order, or TSG_INACTIVE; na of
   them): the gradient into grad (nq numbers, exact on the active
   coordinates; on the others without the ties left out) and, unless hess
   is NULL, the Hessian on the active coordinates into hess (row-major
   na x na, whole), the same numbers as tsg_energy's there.  The ties i
   with tie_on[i] == 0 are left out (tsg_energy_active_ties).  fr (not
   NULL) receives the frames at q, or holds them already if `held` (a
   thesis model; a general one computes them anew). */
tsg_status tsg_energy_active(const tsg_model *m, const double *lv, const double *q,
                             const unsigned char *tie_on, const size_t *pos, size_t na,
                             strut_frame *fr, int held, double *grad, double *hess);
/* tie_on[i] (tsg_model_nties of them) = 0 where tie i of a thesis model
   has no active coordinate (active[i] != 0 for coordinate i): a or b of a
   base end, any of a top end's; such a tie (a bottom tie with the bases
   fixed) adds to the gradient and Hessian on inactive coordinates only.
   1 for every tie of a general model. */
void tsg_energy_active_ties(const tsg_model *m, const unsigned char *active, unsigned char *tie_on);
/* The same for a general model (src/physics/energy_bodies.c): fr holds
   tsg_model_nbodies frames or is NULL; V and W apart into vout, wout unless
   NULL.  TSG_EINVAL if the model is not finalised or the sink has no
   add_entries. */
tsg_status tsg_energy_eval_bodies(const tsg_model *m, const double *lv, const double *q,
                                  strut_frame *fr, double *pi, double *vout, double *wout,
                                  double *grad, const hess_sink *sink);

/* tsg_model_load_vector of a general model (TSG_LV per body). */
tsg_status tsg_model_load_vector_bodies(const tsg_model *m, double lambda, const double *qref,
                                        double *lv);

/* Adds sum_i mu[i] d2h_i/dq2 (tsg_equality_hessian) into *sink (not
   cleared). */
tsg_status tsg_equality_hessian_sink(const tsg_model *m, const double *q, const double *mu,
                                     const hess_sink *sink);

/* Adds sum_k mult[k] d2g_k/dq2 (tsg_constraints_hessian) into *sink
   (not cleared). */
tsg_status tsg_constraints_hessian_sink(const tsg_model *m, unsigned flags, const double *q,
                                        const double *mult, const hess_sink *sink);

/* The inequality constraints of a general model (src/physics/energy_bodies.c;
   tsg_constraints_count, tsg_constraints, tsg_constraint_gradient and
   tsg_constraints_hessian_sink on one). */
size_t tsg_constraints_count_bodies(const tsg_model *m, unsigned flags);
tsg_status tsg_constraints_bodies(const tsg_model *m, unsigned flags, const double *q, double *g);
size_t tsg_constraint_gradient_bodies(const tsg_model *m, unsigned flags, const double *q, size_t k,
                                      size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ]);
tsg_status tsg_constraints_hessian_bodies(const tsg_model *m, unsigned flags, const double *q,
                                          const double *mult, const hess_sink *sink);

#endif /* TSG_ENERGY_IMPL_H */
