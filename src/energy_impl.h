/* Private: the per-strut and per-tie kernels of the energy (src/energy.c),
   shared by the dense Hessian there and the sparse one (src/energy_sparse.c).
   Pure functions of the model and the coordinates: no I/O, no allocation. */
#ifndef TSG_ENERGY_IMPL_H
#define TSG_ENERGY_IMPL_H

#include <math.h>
#include <string.h>

#include "model_impl.h"
#include "tsg_energy.h"

/* Strut direction s (eq. 2.36) and its first and second derivatives with
   respect to eps and beta (MODEL.md). */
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

/* One tie at q: its ends, length, direction and the derivatives of
   d = r - p (r its second end, p its first) with respect to the coordinates
   of its two struts. */
typedef struct {
    size_t js[2];          /* the struts of the first and second end */
    double cs[2];          /* distance of each end from its base (0 or Ls) */
    const strut_frame *f[2];
    strut_frame fl[2];     /* frames when no cache is given */
    double w;              /* length */
    double u[3];           /* unit vector from the first end to the second */
    double col[2][4][3];   /* dp/dq of each end's point (unsigned) */
    double uc[2][4];       /* u . dd/dq: -u.dp/dq for the first end, +u.dr/dq */
} tie_geo;

/* Columns of dp/dq for the point at distance c along a strut with frame f:
   d/da = e_x, d/db = e_y, d/deps = c s_eps, d/dbeta = c s_beta (eq. 2.40-2.42). */
static inline void point_jacobian(const strut_frame *f, double c, double J[][3])
{
    int k;
    memset(J, 0, 4 * sizeof J[0]);
    J[0][0] = 1;
    J[1][1] = 1;
    for (k = 0; k < 3; k++) {
        J[2][k] = c * f->se[k];
        J[3][k] = c * f->sb[k];
    }
}

/* Fills *g for tie t at q, with the strut frames fr (n of them) or, if fr
   is NULL, frames computed here; derivatives only if `derivs`.  Returns 0 if
   the tie has zero length (derivatives undefined). */
static inline int tie_geometry(const tsg_model *m, const double *q, const strut_frame *fr,
                               const tsg_tie *t, int derivs, tie_geo *g)
{
    double p[2][3], d[3];
    int side, k, a;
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
    for (k = 0; k < 3; k++)
        g->u[k] = d[k] / g->w;
    for (side = 0; side < 2; side++) {
        const double sg = side ? 1.0 : -1.0;
        point_jacobian(g->f[side], g->cs[side], g->col[side]);
        /* the base (c = 0) does not turn with eps and beta */
        g->uc[side][0] = sg * g->u[0];
        g->uc[side][1] = sg * g->u[1];
        for (a = 2; a < TSG_QPS; a++)
            g->uc[side][a] = g->cs[side] != 0 ? sg * dot3(g->u, g->col[side][a]) : 0.0;
    }
    return 1;
}

/* The blocks of c1 (u.dd_a)(u.dd_b) + c2 (dd_a . dd_b) + c3 u . d2d/dq_a dq_b
   over the coordinates of the tie's two struts.  B receives the first two
   terms: B[0] the 4x4 block of the first end's strut with itself, B[1] the
   first end's strut (rows) against the second's (columns), B[2] the second
   with itself; row-major, the diagonal blocks both triangles.  ang[side]
   receives the third, which has only the angle pairs of one strut: the
   (eps, eps), (eps, beta) and (beta, beta) entries of the strut of end
   `side` (added after B, in the order side 0, side 1, so that the dense sum
   is rounded as it always was).  With c1 = k - t/w, c2 = t/w, c3 = t (t the
   tension) this is the tie's energy Hessian; with c1 = -mu/w, c2 = mu/w,
   c3 = mu it is mu times the Hessian of its length w, since
   d2w = (dd.dd - (u.dd)(u.dd))/w + u.d2d. */
static inline void tie_hessian_blocks(const tie_geo *g, double c1, double c2, double c3,
                                      double B[3][16], double ang[2][3])
{
    static const int blk[2][2] = { { 0, 1 }, { -1, 2 } };
    /* a base end (c = 0) has no angle columns: its rows and columns of the
       blocks are zero past (a, b) */
    const int na[2] = { g->cs[0] != 0 ? TSG_QPS : 2, g->cs[1] != 0 ? TSG_QPS : 2 };
    int si, sj, a, b, side;
    if (na[0] < TSG_QPS || na[1] < TSG_QPS)
        memset(B, 0, 3 * sizeof B[0]);
    for (si = 0; si < 2; si++)
        for (sj = si; sj < 2; sj++) {
            const double sg = si == sj ? 1.0 : -1.0;
            double *h = B[blk[si][sj]];
            for (a = 0; a < na[si]; a++)
                for (b = (si == sj ? a : 0); b < na[sj]; b++) {
                    /* dot of the Jacobian columns: e_x, e_y are unit */
                    double gg = a < 2 ? g->col[sj][b][a]
                                      : b < 2 ? g->col[si][a][b]
                                              : dot3(g->col[si][a], g->col[sj][b]);
                    h[a * 4 + b] = c1 * g->uc[si][a] * g->uc[sj][b] + sg * c2 * gg;
                    if (si == sj)
                        h[b * 4 + a] = h[a * 4 + b];
                }
        }
    for (side = 0; side < 2; side++) {
        const double sg = side ? g->cs[1] : -g->cs[0];
        const strut_frame *f = g->f[side];
        ang[side][0] = c3 * sg * dot3(g->u, f->see);
        ang[side][1] = c3 * sg * dot3(g->u, f->seb);
        ang[side][2] = c3 * sg * dot3(g->u, f->sbb);
    }
}

/* Extension that carries tension: w - w0 for a spring; max(0, w - w0) for a
   cable, which is slack when shorter than its free length. */
static inline double tie_extension(const tsg_tie *t, double w)
{
    return tsg_tie_tension(t, w) / t->k;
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

/* Where a Hessian goes: the dense row-major nq x nq matrix `dense`, or the
   sparse lower triangle `sparse` (src/sparse.h); exactly one is not NULL. */
struct tsg_sparse_hessian;
typedef struct {
    double *dense;
    size_t nq;
    struct tsg_sparse_hessian *sparse;
} hess_sink;

/* Pi, its gradient and its Hessian into *sink (each may be NULL), with the
   frames of every strut computed into fr (n frames) or, if fr is NULL, where
   they are needed: the one loop behind tsg_energy_work and the sparse
   assembly.  The sink is zeroed first.  TSG_EDOMAIN at a zero-length tie. */
tsg_status tsg_energy_eval(const tsg_model *m, const double *lv, const double *q,
                           strut_frame *fr, double *pi, double *grad, const hess_sink *sink);

/* Adds sum_k mult[k] d2g_k/dq2 (tsg_constraints_hessian) into *sink
   (not zeroed). */
tsg_status tsg_constraints_hessian_sink(const tsg_model *m, unsigned flags, const double *q,
                                        const double *mult, const hess_sink *sink);

/* The sparse sink (src/energy_sparse.c): adds the blocks B of
   tie_hessian_blocks (without its angle terms) for tie `tie` with geometry
   *g, or the angle block h of strut `strut`, into the values of the sparse
   lower triangle. */
void tsg_sparse_add_tie(struct tsg_sparse_hessian *sp, size_t tie, const tie_geo *g,
                        const double B[3][16]);
void tsg_sparse_add_angles(struct tsg_sparse_hessian *sp, size_t strut, const double h[3]);
/* Sets every value of the sparse lower triangle to zero. */
void tsg_sparse_clear(struct tsg_sparse_hessian *sp);

#endif /* TSG_ENERGY_IMPL_H */
