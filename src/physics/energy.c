/* SPDX-License-Identifier: MIT */
/* Total potential Pi = V - W (eqs. 3.26-3.39), its gradient (the negated
   virtual-work residuals of eqs. 3.43-3.46) and its Hessian, analytic.
   Pure functions of the model, the applied loads and the coordinates: no
   I/O, no allocation. */
#include <math.h>
#include <string.h>

#include "physics/energy_impl.h"

/* Structures up to this many struts keep their frames on the stack in
   tsg_energy() (18 doubles each). */
#define TSG_ENERGY_STACK_STRUTS 64

tsg_status tsg_model_load_vector(const tsg_model *m, double lambda, const double *qref, double *lv)
{
    size_t i;
    if (m->general)
        return tsg_model_load_vector_bodies(m, lambda, qref, lv);
    memset(lv, 0, TSG_LV * m->n * sizeof *lv);
    if (m->nturning && !qref)
        return TSG_EINVAL;
    for (i = 0; i < m->nloads; i++) {
        const tsg_load *l = &m->loads[i];
        double *v = lv + TSG_LV * l->strut, F[3];
        int k;
        if (l->kind == TSG_LOAD_TURNING) {
            /* Section 4.5 with docs/model.md erratum 6: direction = polar angle of
               the reference point at the previous equilibrium + offset */
            double p[3], theta;
            tsg_model_end_point(m, qref, l->strut, l->reference, p);
            theta = atan2(p[1], p[0]) + l->offset;
            F[0] = lambda * l->magnitude * cos(theta);
            F[1] = lambda * l->magnitude * sin(theta);
            F[2] = 0;
        } else {
            for (k = 0; k < 3; k++)
                F[k] = lambda * l->force[k];
        }
        for (k = 0; k < 3; k++) {
            v[TSG_LV_F + k] += F[k];
            v[TSG_LV_G + k] += l->at * F[k];
        }
        v[TSG_LV_MEPS] += lambda * l->moment_eps;
        v[TSG_LV_MBETA] += lambda * l->moment_beta;
    }
    return TSG_OK;
}

/* External work of strut j, eqs. 3.26-3.36: W = F.E + G.s + Me eps + Mb beta. */
static double strut_work(const double *v, const double *qj, const strut_frame *f)
{
    return v[TSG_LV_F] * qj[TSG_Q_A] + v[TSG_LV_F + 1] * qj[TSG_Q_B] + dot3(v + TSG_LV_G, f->s) +
           v[TSG_LV_MEPS] * qj[TSG_Q_EPS] + v[TSG_LV_MBETA] * qj[TSG_Q_BETA];
}

size_t tsg_energy_work_size(const tsg_model *m)
{
    return tsg_model_nbodies(m) * (sizeof(strut_frame) / sizeof(double));
}

/* Frames of every strut, computed once per evaluation into fr (n frames). */
static void all_frames(const tsg_model *m, const double *q, strut_frame *fr)
{
    size_t j;
    for (j = 0; j < m->n; j++)
        frame(q[TSG_QPS * j + TSG_Q_EPS], q[TSG_QPS * j + TSG_Q_BETA], &fr[j]);
}

tsg_status tsg_energy(const tsg_model *m, const double *lv, const double *q, double *pi,
                      double *grad, double *hess)
{
    /* small structures keep their frames on the stack; larger ones compute
       each strut's frame where it is needed (tsg_energy_work avoids that) */
    strut_frame local[TSG_ENERGY_STACK_STRUTS];
    if (tsg_model_nbodies(m) <= TSG_ENERGY_STACK_STRUTS)
        return tsg_energy_work(m, lv, q, (double *)local, pi, grad, hess);
    return tsg_energy_work(m, lv, q, NULL, pi, grad, hess);
}

/* The dense sink: adds the tie's Hessian blocks (tie_hessian_block) to the
   lower triangle (row >= column) of the row-major nq x nq matrix hess over
   the coordinates of its struts; the block above the diagonal is left to
   dense_mirror.  When both ends are on one strut all four blocks fall in
   its diagonal block, whose lower triangle gets each one's. */
static void dense_add_tie(const tie_geo *g, double c1, double c2, double c3, double *hess,
                          size_t nq)
{
    double B[4][4];
    int si, sj, a, b;
    for (si = 0; si < 2; si++)
        for (sj = 0; sj < 2; sj++) {
            double *blk = hess + TSG_QPS * g->js[si] * nq + TSG_QPS * g->js[sj];
            if (g->js[si] < g->js[sj])
                continue; /* above the diagonal: the transpose of (sj, si) */
            const int ni = tie_block_size(g, si), nj = tie_block_size(g, sj);
            tie_hessian_block(g, c1, c2, c3, si, sj, B);
            for (a = 0; a < ni; a++)
                for (b = 0; b < (g->js[si] == g->js[sj] && a + 1 < nj ? a + 1 : nj); b++)
                    blk[(size_t)a * nq + (size_t)b] += B[a][b];
        }
}

/* Copies the lower triangle of the row-major nq x nq matrix a over its
   upper one. */
static void dense_mirror(double *a, size_t nq)
{
    size_t i, j;
    for (i = 0; i < nq; i++)
        for (j = 0; j < i; j++)
            a[j * nq + i] = a[i * nq + j];
}

/* The dense sink: the lower triangle as it is filled, mirrored at the end. */
static void dense_clear(const hess_sink *sink)
{
    memset(sink->matrix, 0, sink->nq * sink->nq * sizeof(double));
}

static void dense_add_angles(const hess_sink *sink, size_t j, const double h[3])
{
    double *hess = sink->matrix;
    const size_t nq = sink->nq, e = TSG_QPS * j + TSG_Q_EPS, b = TSG_QPS * j + TSG_Q_BETA;
    /* the lower triangle (dense_mirror copies it up) */
    hess[e * nq + e] += h[0];
    hess[b * nq + e] += h[1];
    hess[b * nq + b] += h[2];
}

static void dense_sink_tie(const hess_sink *sink, size_t tie, const tie_geo *g, double c1,
                           double c2, double c3)
{
    (void)tie;
    dense_add_tie(g, c1, c2, c3, sink->matrix, sink->nq);
}

static void dense_finish(const hess_sink *sink)
{
    dense_mirror(sink->matrix, sink->nq);
}

static void dense_add_entries(const hess_sink *sink, size_t n, const size_t *idx, const double *H)
{
    double *hess = sink->matrix;
    size_t a, b;
    for (a = 0; a < n; a++)
        for (b = 0; b < n; b++)
            if (idx[a] >= idx[b])
                hess[idx[a] * sink->nq + idx[b]] += H[a * n + b];
}

/* The dense sink of the row-major nq x nq matrix hess. */
static hess_sink dense_sink(double *hess, size_t nq)
{
    hess_sink s = { dense_clear, dense_sink_tie,   dense_add_angles, dense_finish, hess,
                    nq,          dense_add_entries };
    return s;
}

tsg_status tsg_energy_work(const tsg_model *m, const double *lv, const double *q, double *work,
                           double *pi, double *grad, double *hess)
{
    const hess_sink sink = dense_sink(hess, tsg_model_nq(m));
    return tsg_energy_eval(m, lv, q, (strut_frame *)work, pi, grad, hess ? &sink : NULL);
}

void tsg_energy_active_ties(const tsg_model *m, const unsigned char *active, unsigned char *tie_on)
{
    size_t i;
    if (m->general) {
        memset(tie_on, 1, tsg_model_nties(m));
        return;
    }
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        const unsigned char *a1 = active + TSG_QPS * t->strut1, *a2 = active + TSG_QPS * t->strut2;
        tie_on[i] = a1[TSG_Q_A] || a1[TSG_Q_B] || a2[TSG_Q_A] || a2[TSG_Q_B] ||
                    (t->end1 == TSG_TOP && (a1[TSG_Q_EPS] || a1[TSG_Q_BETA])) ||
                    (t->end2 == TSG_TOP && (a2[TSG_Q_EPS] || a2[TSG_Q_BETA]));
    }
}

/* tsg_energy_eval of a thesis model; with tie_on (not NULL; then pi is
   NULL) the ties i with tie_on[i] == 0 are left out; `held`: fr holds the
   frames at q already. */
static tsg_status thesis_eval(const tsg_model *m, const double *lv, const double *q,
                              strut_frame *fr, double *pi, double *grad, const hess_sink *hess,
                              const unsigned char *tie_on, int held)
{
    const size_t n = m->n, nq = TSG_QPS * n;
    double V = 0, W = 0;
    size_t i, j;

    if (grad)
        memset(grad, 0, nq * sizeof *grad);
    if (hess)
        hess->clear(hess);
    if (fr && !held)
        all_frames(m, q, fr);

    /* ties: V = sum 1/2 k (w - w0)^2 (eqs. 3.37-3.39); a slack cable stores
       nothing and has no stiffness */
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        tie_geo g;
        double ext, ten;
        int side, a;
        if (tie_on && !tie_on[i])
            continue;
        if (!tie_geometry(m, q, fr, t, grad || hess, &g))
            return TSG_EDOMAIN;
        ext = tie_extension(t, g.w);
        V += 0.5 * t->k * ext * ext;
        if ((!grad && !hess) || tie_slack(t, g.w))
            continue;
        ten = t->k * ext;
        if (grad)
            for (side = 0; side < 2; side++) {
                /* dV/dq = k (w - w0) u . dd/dq */
                double *gj = grad + TSG_QPS * g.js[side];
                for (a = 0; a < TSG_QPS; a++)
                    gj[a] += ten * g.v[4 * side + a];
            }
        if (hess) {
            const double tw = ten / g.w;
            hess->add_tie(hess, i, &g, t->k - tw, tw, ten);
        }
    }

    /* loads: Pi -= W_j, W_j = F.E + G.s + Me eps + Mb beta (eqs. 3.26-3.36) */
    for (j = 0; j < n; j++) {
        const double *v = lv + TSG_LV * j, *qj = q + TSG_QPS * j;
        const size_t base = TSG_QPS * j;
        strut_frame fl;
        const strut_frame *f = fr ? &fr[j] : &fl;
        if (!fr)
            frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &fl);
        W += strut_work(v, qj, f);
        if (grad) {
            grad[base + TSG_Q_A] -= v[TSG_LV_F];
            grad[base + TSG_Q_B] -= v[TSG_LV_F + 1];
            grad[base + TSG_Q_EPS] -= dot3(v + TSG_LV_G, f->se) + v[TSG_LV_MEPS];
            grad[base + TSG_Q_BETA] -= dot3(v + TSG_LV_G, f->sb) + v[TSG_LV_MBETA];
        }
        if (hess) {
            double h[3];
            load_hessian_angles(v, f, h);
            hess->add_angles(hess, j, h);
        }
    }
    if (hess && hess->finish)
        hess->finish(hess);
    if (pi)
        *pi = V - W;
    return TSG_OK;
}

tsg_status tsg_energy_eval(const tsg_model *m, const double *lv, const double *q, strut_frame *fr,
                           double *pi, double *grad, const hess_sink *hess)
{
    if (m->general)
        return tsg_energy_eval_bodies(m, lv, q, fr, pi, NULL, NULL, grad, hess);
    return thesis_eval(m, lv, q, fr, pi, grad, hess, NULL, 0);
}

/* The sink of tsg_energy_active: the row-major na x na matrix of the
   active coordinates, its lower triangle filled as the dense sink fills
   that of the whole matrix (the same additions in the same order, pos
   being increasing) and mirrored at the end. */
typedef struct {
    double *a;
    const size_t *pos;
    size_t na;
} active_matrix;

static void active_clear(const hess_sink *sink)
{
    const active_matrix *am = sink->matrix;
    memset(am->a, 0, am->na * am->na * sizeof *am->a);
}

static void active_add(const active_matrix *am, size_t r, size_t c, double v)
{
    const size_t pr = am->pos[r], pc = am->pos[c];
    if (pr != TSG_INACTIVE && pc != TSG_INACTIVE)
        am->a[pr * am->na + pc] += v;
}

static void active_add_angles(const hess_sink *sink, size_t j, const double h[3])
{
    const size_t e = TSG_QPS * j + TSG_Q_EPS, b = TSG_QPS * j + TSG_Q_BETA;
    active_add(sink->matrix, e, e, h[0]);
    active_add(sink->matrix, b, e, h[1]);
    active_add(sink->matrix, b, b, h[2]);
}

/* The active ones among the first n coordinates of strut j: their
   numbers within the strut into loc and places into at; how many. */
static int active_of(const size_t *pos, size_t j, int n, int loc[4], size_t at[4])
{
    int a, k = 0;
    for (a = 0; a < n; a++)
        if (pos[TSG_QPS * j + (size_t)a] != TSG_INACTIVE)
            loc[k] = a, at[k++] = pos[TSG_QPS * j + (size_t)a];
    return k;
}

static void active_sink_tie(const hess_sink *sink, size_t tie, const tie_geo *g, double c1,
                            double c2, double c3)
{
    const active_matrix *am = sink->matrix;
    double B[4][4];
    int loc[2][4], nloc[2], si, sj, a, b;
    size_t at[2][4];
    (void)tie;
    for (si = 0; si < 2; si++)
        nloc[si] = active_of(am->pos, g->js[si], tie_block_size(g, si), loc[si], at[si]);
    for (si = 0; si < 2; si++)
        for (sj = 0; sj < 2; sj++) {
            const int same = g->js[si] == g->js[sj];
            if (g->js[si] < g->js[sj] || !nloc[si] || !nloc[sj])
                continue; /* above the diagonal, or on inactive coordinates only */
            tie_hessian_block(g, c1, c2, c3, si, sj, B);
            for (a = 0; a < nloc[si]; a++)
                for (b = 0; b < nloc[sj] && (!same || loc[sj][b] <= loc[si][a]); b++)
                    am->a[at[si][a] * am->na + at[sj][b]] += B[loc[si][a]][loc[sj][b]];
        }
}

static void active_add_entries(const hess_sink *sink, size_t n, const size_t *idx, const double *H)
{
    size_t a, b;
    for (a = 0; a < n; a++)
        for (b = 0; b < n; b++)
            if (idx[a] >= idx[b])
                active_add(sink->matrix, idx[a], idx[b], H[a * n + b]);
}

static void active_finish(const hess_sink *sink)
{
    const active_matrix *am = sink->matrix;
    dense_mirror(am->a, am->na);
}

tsg_status tsg_energy_active(const tsg_model *m, const double *lv, const double *q,
                             const unsigned char *tie_on, const size_t *pos, size_t na,
                             strut_frame *fr, int held, double *grad, double *hess)
{
    active_matrix am = { hess, pos, na };
    const hess_sink sink = { active_clear, active_sink_tie,   active_add_angles, active_finish, &am,
                             na,           active_add_entries };
    if (m->general)
        return tsg_energy_eval_bodies(m, lv, q, fr, NULL, NULL, NULL, grad, hess ? &sink : NULL);
    return thesis_eval(m, lv, q, fr, NULL, grad, hess ? &sink : NULL, tie_on, held);
}

/* --- inequality constraints (tsg_energy.h) --- */

size_t tsg_constraints_count(const tsg_model *m, unsigned flags)
{
    if (m->general)
        return tsg_constraints_count_bodies(m, flags);
    return ((flags & TSG_CON_TENSION) ? m->nties : 0) + ((flags & TSG_CON_GROUND) ? m->n : 0);
}

tsg_status tsg_constraints(const tsg_model *m, unsigned flags, const double *q, double *g)
{
    size_t i, k = 0;
    if (m->general)
        return tsg_constraints_bodies(m, flags, q, g);
    if (flags & TSG_CON_TENSION)
        for (i = 0; i < m->nties; i++) {
            tie_geo tg;
            tie_geometry(m, q, NULL, &m->ties[i], 0, &tg);
            g[k++] = tg.w - m->ties[i].free_length;
        }
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->n; i++) /* A_z of eq. 3.7 */
            g[k++] =
                m->length[i] * cos(q[TSG_QPS * i + TSG_Q_EPS]) * cos(q[TSG_QPS * i + TSG_Q_BETA]);
    return TSG_OK;
}

size_t tsg_constraint_gradient(const tsg_model *m, unsigned flags, const double *q, size_t i,
                               size_t idx[TSG_CON_NNZ], double val[TSG_CON_NNZ])
{
    size_t nt = (flags & TSG_CON_TENSION) ? m->nties : 0, nnz = 0, c;
    int side, a;
    if (m->general)
        return tsg_constraint_gradient_bodies(m, flags, q, i, idx, val);
    if (i < nt) {
        tie_geo g;
        if (!tie_geometry(m, q, NULL, &m->ties[i], 1, &g)) {
            /* zero length: the direction is undefined; report zeros */
            memset(g.v, 0, sizeof g.v);
        }
        for (side = 0; side < 2; side++)
            for (a = 0; a < TSG_QPS; a++) {
                size_t at = TSG_QPS * g.js[side] + (size_t)a;
                for (c = 0; c < nnz && idx[c] != at; c++)
                    ;
                if (c == nnz)
                    idx[nnz] = at, val[nnz++] = 0;
                val[c] += g.v[4 * side + a]; /* dw/dq = u . dd/dq */
            }
        return nnz;
    }
    i -= nt;
    if ((flags & TSG_CON_GROUND) && i < m->n) {
        double e = q[TSG_QPS * i + TSG_Q_EPS], b = q[TSG_QPS * i + TSG_Q_BETA];
        idx[0] = TSG_QPS * i + TSG_Q_EPS, val[0] = -m->length[i] * sin(e) * cos(b);
        idx[1] = TSG_QPS * i + TSG_Q_BETA, val[1] = -m->length[i] * cos(e) * sin(b);
        return 2;
    }
    return 0;
}

tsg_status tsg_constraints_hessian(const tsg_model *m, unsigned flags, const double *q,
                                   const double *mult, double *hess)
{
    const hess_sink sink = dense_sink(hess, tsg_model_nq(m));
    return tsg_constraints_hessian_sink(m, flags, q, mult, &sink);
}

tsg_status tsg_constraints_hessian_sink(const tsg_model *m, unsigned flags, const double *q,
                                        const double *mult, const hess_sink *sink)
{
    size_t i, k = 0;
    if (m->general)
        return tsg_constraints_hessian_bodies(m, flags, q, mult, sink);
    if (flags & TSG_CON_TENSION)
        for (i = 0; i < m->nties; i++, k++) {
            tie_geo g;
            if (mult[k] == 0)
                continue;
            if (!tie_geometry(m, q, NULL, &m->ties[i], 1, &g))
                return TSG_EDOMAIN;
            sink->add_tie(sink, i, &g, -mult[k] / g.w, mult[k] / g.w, mult[k]);
        }
    if (flags & TSG_CON_GROUND)
        for (i = 0; i < m->n; i++, k++) {
            double h[3];
            ground_hessian_angles(mult[k], m->length[i], q[TSG_QPS * i + TSG_Q_EPS],
                                  q[TSG_QPS * i + TSG_Q_BETA], h);
            sink->add_angles(sink, i, h);
        }
    if (sink->finish)
        sink->finish(sink);
    return TSG_OK;
}

tsg_status tsg_energy_parts(const tsg_model *m, const double *lv, const double *q, double *vout,
                            double *wout)
{
    double V = 0, W = 0;
    size_t i, j;
    if (m->general)
        return tsg_energy_eval_bodies(m, lv, q, NULL, NULL, vout, wout, NULL, NULL);
    for (i = 0; i < m->nties; i++) {
        tie_geo g;
        double ext;
        tie_geometry(m, q, NULL, &m->ties[i], 0, &g);
        ext = tie_extension(&m->ties[i], g.w);
        V += 0.5 * m->ties[i].k * ext * ext; /* eq. 3.37 */
    }
    for (j = 0; j < m->n; j++) {
        strut_frame f;
        const double *qj = q + TSG_QPS * j;
        frame(qj[TSG_Q_EPS], qj[TSG_Q_BETA], &f);
        W += strut_work(lv + TSG_LV * j, qj, &f);
    }
    if (vout)
        *vout = V;
    if (wout)
        *wout = W;
    return TSG_OK;
}

tsg_status tsg_equality_hessian(const tsg_model *m, const double *q, const double *mu, double *hess)
{
    const hess_sink sink = dense_sink(hess, tsg_model_nq(m));
    return tsg_equality_hessian_sink(m, q, mu, &sink);
}
