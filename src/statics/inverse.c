/* SPDX-License-Identifier: MIT */
/* Inverse statics of the thesis' model: the loads in given slots that make
   a configuration an equilibrium, the free lengths of chosen ties that do,
   and the sensitivity of an equilibrium to the free lengths.  Every linear
   map is taken from the independent residual of eqs. 3.43-3.46
   (tsg_residual), which is affine in the loads and in each free length:
   the physics stays in src/physics/verify.c (docs/statics.md, Inverse
   analysis); and the module's shared helpers (inverse_impl.h). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/dense.h"
#include "statics/inverse_impl.h"
#include "statics/statics_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

void tsg_inverse_options_default(tsg_inverse_options *o)
{
    if (!o)
        return;
    o->rank_eps = 10;
    o->exact_rtol = 1e-10;
    o->length_rtol = 1e-6;
    o->target_rtol = 1e-10;
    o->max_iter = 50;
    o->step_max = 0.05;
    o->ls_shrink = 0.5;
    o->ls_min = 1e-3;
}

/* ------------------------------------------------------------------ */
/* Helpers shared by the module                                        */

void tsg_inverse_say(tsg_inverse_why *d, const char *what, size_t item, size_t strut, double value)
{
    if (!d)
        return;
    d->what = what;
    d->item = item;
    d->strut = strut;
    d->value = value;
}

void tsg_inverse_say_failure(tsg_inverse_why *d, tsg_status st)
{
    if (d && d->what && d->what[0])
        return; /* the first cause said stays */
    if (st == TSG_ENOMEM)
        tsg_inverse_say(d, "out of memory", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    else if (st == TSG_ENOCONV)
        tsg_inverse_say(d, "LAPACK's SVD did not converge", TSG_INVERSE_NONE, TSG_INVERSE_NONE,
                        NAN);
    else if (st == TSG_EDOMAIN)
        tsg_inverse_say(d, "a tie has zero length at the configuration", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
}

void tsg_inverse_tell(const tsg_inverse_why *d, tsg_status st, char *message, size_t msglen)
{
    tsg_statics_line(message, msglen, st, d->what, d->item_name ? d->item_name : "item", d->item,
                     "strut", d->strut, d->value);
}

static int in_open_unit(double v)
{
    return v > 0 && v < 1;
}

const tsg_inverse_options *tsg_inverse_opts(const tsg_inverse_options *opt,
                                            tsg_inverse_options *buf, tsg_inverse_why *d)
{
    const char *bad = NULL;
    double v = NAN;
    if (!opt) {
        tsg_inverse_options_default(buf);
        return buf;
    }
    if (!(opt->rank_eps >= 0) || !isfinite(opt->rank_eps))
        bad = "options: rank_eps must be a finite number >= 0", v = opt->rank_eps;
    else if (!(opt->exact_rtol > 0) || !isfinite(opt->exact_rtol))
        bad = "options: exact_rtol must be a finite number > 0", v = opt->exact_rtol;
    else if (!(opt->length_rtol > 0) || !isfinite(opt->length_rtol))
        bad = "options: length_rtol must be a finite number > 0", v = opt->length_rtol;
    else if (!(opt->target_rtol > 0) || !isfinite(opt->target_rtol))
        bad = "options: target_rtol must be a finite number > 0", v = opt->target_rtol;
    else if (opt->max_iter < 1)
        bad = "options: max_iter must be >= 1", v = opt->max_iter;
    else if (!(opt->step_max > 0) || !isfinite(opt->step_max))
        bad = "options: step_max must be a finite number > 0", v = opt->step_max;
    else if (!in_open_unit(opt->ls_shrink))
        bad = "options: ls_shrink must lie in (0, 1)", v = opt->ls_shrink;
    else if (!in_open_unit(opt->ls_min))
        bad = "options: ls_min must lie in (0, 1)", v = opt->ls_min;
    if (bad) {
        tsg_inverse_say(d, bad, TSG_INVERSE_NONE, TSG_INVERSE_NONE, v);
        return NULL;
    }
    return opt;
}

tsg_status tsg_inverse_check_state(const tsg_model *m, const double *q, const double *lv,
                                   tsg_inverse_why *d)
{
    size_t i;
    if (!q) {
        tsg_inverse_say(d, "no configuration given (q is NULL)", TSG_INVERSE_NONE, TSG_INVERSE_NONE,
                        NAN);
        return TSG_EINVAL;
    }
    for (i = 0; i < TSG_QPS * m->n; i++)
        if (!isfinite(q[i])) {
            tsg_inverse_say(d, "a coordinate of the configuration is not finite", TSG_INVERSE_NONE,
                            i / TSG_QPS, q[i]);
            return TSG_EINVAL;
        }
    for (i = 0; lv && i < TSG_LV * m->n; i++)
        if (!isfinite(lv[i])) {
            tsg_inverse_say(d, "a given load is not finite", TSG_INVERSE_NONE, i / TSG_LV, lv[i]);
            return TSG_EINVAL;
        }
    return TSG_OK;
}

tsg_status tsg_inverse_check_ties(const tsg_model *m, size_t nchosen, const size_t *ties,
                                  tsg_inverse_why *d)
{
    size_t c, e;
    if (nchosen == 0 || !ties) {
        tsg_inverse_say(d, "no tie chosen: give at least one tie whose free length may change",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    for (c = 0; c < nchosen; c++) {
        if (ties[c] >= m->nties) {
            tsg_inverse_say(d, "chosen tie does not exist (index out of range)", c,
                            TSG_INVERSE_NONE, (double)ties[c] + 1);
            return TSG_EINVAL;
        }
        for (e = 0; e < c; e++)
            if (ties[e] == ties[c]) {
                tsg_inverse_say(d, "tie chosen twice", c, TSG_INVERSE_NONE, (double)ties[c] + 1);
                return TSG_EINVAL;
            }
    }
    return TSG_OK;
}

/* col (nf) = scale f on the free coordinates idx: a column of the map
   from a residual's change f (4n; tsg_residual's rows are energies, the
   base equations weighed by the longest strut, docs/statics.md, Weights),
   or with scale -1 the right-hand side from the residual itself. */
static void weighted_column(const double *f, const size_t *idx, size_t nf, double scale,
                            double *col)
{
    size_t r;
    for (r = 0; r < nf; r++)
        col[r] = scale * f[idx[r]];
}

tsg_status tsg_inverse_yardstick(const tsg_model *m, const double *q, const double *lv, double lmax,
                                 double *scale)
{
    /* the solver's own yardstick (tsg_residual's scale), so that a state
       the solver calls converged reads as an exact equilibrium here */
    const size_t nlv = TSG_LV * m->n;
    double *zero = lv ? NULL : calloc(nlv, sizeof *zero);
    tsg_status st;
    (void)lmax;
    if (!lv && !zero)
        return TSG_ENOMEM;
    st = tsg_residual(m, lv ? lv : zero, q, NULL, scale);
    free(zero);
    return st;
}

void tsg_inverse_twists(const tsg_model *m, const double *q, size_t j, double tw[4][6])
{
    const double *qj = q + TSG_QPS * j;
    const double E[3] = { qj[TSG_Q_A], qj[TSG_Q_B], 0 };
    const double ce = cos(qj[TSG_Q_EPS]), se = sin(qj[TSG_Q_EPS]);
    const double axis[2][3] = { { 1, 0, 0 }, { 0, ce, se } };
    int c, k;
    (void)m;
    memset(tw, 0, 4 * sizeof tw[0]);
    tw[TSG_Q_A][3] = 1; /* translations: no rotation, v0 along x or y */
    tw[TSG_Q_B][4] = 1;
    for (c = 0; c < 2; c++) { /* a turn about an axis through E: v0 = E x omega */
        double *t = tw[TSG_Q_EPS + c];
        for (k = 0; k < 3; k++)
            t[k] = axis[c][k];
        t[3] = E[1] * t[2] - E[2] * t[1];
        t[4] = E[2] * t[0] - E[0] * t[2];
        t[5] = E[0] * t[1] - E[1] * t[0];
    }
}

void tsg_inverse_twist_velocity(const double tw[6], const double r[3], double v[3])
{
    v[0] = tw[3] + tw[1] * r[2] - tw[2] * r[1];
    v[1] = tw[4] + tw[2] * r[0] - tw[0] * r[2];
    v[2] = tw[5] + tw[0] * r[1] - tw[1] * r[0];
}

tsg_status tsg_inverse_dfree(tsg_model *mc, size_t tie, const double *lv, const double *q,
                             int local, double *df, double *f1)
{
    tsg_tie *t = &mc->ties[tie];
    const double keep = t->free_length;
    double p1[3], p2[3], w;
    size_t i, nq = TSG_QPS * mc->n;
    tsg_status st;
    tsg_model_end_point(mc, q, t->strut1, t->end1, p1);
    tsg_model_end_point(mc, q, t->strut2, t->end2, p2);
    w = sqrt((p2[0] - p1[0]) * (p2[0] - p1[0]) + (p2[1] - p1[1]) * (p2[1] - p1[1]) +
             (p2[2] - p1[2]) * (p2[2] - p1[2]));
    if (!(w > 0))
        return TSG_EDOMAIN;
    if (local && t->kind == TSG_TIE_CABLE && w <= keep) {
        memset(df, 0, nq * sizeof *df);
        return TSG_OK;
    }
    t->free_length = w; /* tension zero */
    st = tsg_residual(mc, lv, q, f1, NULL);
    t->free_length = 0; /* tension k w */
    if (st == TSG_OK)
        st = tsg_residual(mc, lv, q, df, NULL);
    t->free_length = keep;
    if (st != TSG_OK)
        return st;
    for (i = 0; i < nq; i++)
        df[i] = (f1[i] - df[i]) / w;
    return TSG_OK;
}

tsg_status tsg_inverse_lstsq(size_t m, size_t n, double *B, const double *b, double rank_eps,
                             double *y, double *null, tsg_inverse_info *info)
{
    const size_t k = m < n ? m : n;
    const char jobz = n <= m ? 'S' : 'A';
    double *s = NULL, *U = NULL, *VT = NULL;
    size_t r = 0, i, j, l;
    double tol = 0;
    tsg_status st = TSG_ENOMEM;
    memset(y, 0, n * sizeof *y);
    s = malloc(tsg_inverse_room(k) * sizeof *s);
    U = malloc(tsg_inverse_room(m * k) * sizeof *U);
    VT = malloc(tsg_inverse_room(n * n) * sizeof *VT);
    if (!s || !U || !VT)
        goto out;
    if (k > 0) {
        st = tsg_lapack_svd(jobz, m, n, B, s, U, VT);
        if (st != TSG_OK)
            goto out;
        r = tsg_svd_rank(s, k, m, n, s[0], rank_eps, &tol);
    } else {
        /* no equation (or no unknown): every unknown does nothing */
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                VT[i + n * j] = i == j;
    }
    /* VT is n x n (ldvt n) either way: 'S' with n <= m gives min(m, n) = n
       rows, 'A' all n */
    for (i = 0; i < r; i++) {
        double c = 0;
        for (l = 0; l < m; l++)
            c += U[l + m * i] * b[l];
        c /= s[i];
        for (j = 0; j < n; j++)
            y[j] += VT[i + n * j] * c;
    }
    if (null)
        for (i = r; i < n; i++) {
            double *row = null + (i - r) * n;
            for (j = 0; j < n; j++)
                row[j] = VT[i + n * j];
        }
    if (info) {
        info->rank = r;
        info->nnull = n - r;
        info->sigma_max = k ? s[0] : 0;
        info->rank_tol = tol;
        info->sigma_min_nonzero = r ? s[r - 1] : NAN;
        info->sigma_max_zero = r < k ? s[r] : 0;
    }
    st = TSG_OK;
out:
    free(s);
    free(U);
    free(VT);
    return st;
}

/* The largest |f_i| over the free coordinates idx (nf). */
static double weighted_max(const double *f, const size_t *idx, size_t nf)
{
    double wm = 0;
    size_t r;
    for (r = 0; r < nf; r++)
        wm = tsg_max(wm, fabs(f[idx[r]]));
    return wm;
}

/* The residual of the answer, recomputed: info's residual fields. */
static tsg_status residual_after(const tsg_model *m, const double *lv, const double *q,
                                 const size_t *idx, size_t nf, double lmax, double *f,
                                 double exact_rtol, tsg_inverse_info *info)
{
    double scale, wm;
    tsg_status st = tsg_residual(m, lv, q, f, NULL);
    if (st == TSG_OK)
        st = tsg_inverse_yardstick(m, q, lv, lmax, &scale);
    if (st != TSG_OK)
        return st;
    wm = info->residual_max = weighted_max(f, idx, nf);
    info->residual_scale = scale;
    info->residual_rel = scale > 0 ? wm / scale : 0;
    info->exact = info->residual_rel <= exact_rtol;
    return TSG_OK;
}

/* ------------------------------------------------------------------ */
/* Loads from a configuration                                          */

size_t tsg_inverse_unknowns(size_t nslots, const tsg_load_slot *slots)
{
    size_t i, n = 0;
    for (i = 0; slots && i < nslots; i++)
        n += slots[i].kind == TSG_SLOT_FORCE ? 3 : 1;
    return n;
}

static int slot_is_force(tsg_slot_kind kind)
{
    return kind == TSG_SLOT_FORCE_DIR || kind == TSG_SLOT_FORCE;
}

static tsg_status check_slots(const tsg_model *m, size_t nslots, const tsg_load_slot *slots,
                              tsg_inverse_why *d)
{
    size_t i;
    if (nslots == 0 || !slots) {
        tsg_inverse_say(d, "no allowed load: give at least one load slot", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    for (i = 0; i < nslots; i++) {
        const tsg_load_slot *s = &slots[i];
        if (s->strut >= m->n) {
            tsg_inverse_say(d, "load slot names no strut (index out of range)", i, s->strut, NAN);
            return TSG_EINVAL;
        }
        if (s->kind != TSG_SLOT_FORCE_DIR && s->kind != TSG_SLOT_FORCE &&
            s->kind != TSG_SLOT_MOMENT_EPS && s->kind != TSG_SLOT_MOMENT_BETA) {
            tsg_inverse_say(d, "load slot of unknown kind", i, s->strut, (double)s->kind);
            return TSG_EINVAL;
        }
        if (s->kind == TSG_SLOT_FORCE_DIR) {
            double n2 = s->dir[0] * s->dir[0] + s->dir[1] * s->dir[1] + s->dir[2] * s->dir[2];
            if (!isfinite(n2) || !(n2 > 0)) {
                tsg_inverse_say(d, "force slot: its direction must be finite and not zero", i,
                                s->strut, n2);
                return TSG_EINVAL;
            }
        }
        if (slot_is_force(s->kind) && (!(s->at >= 0) || !isfinite(s->at))) {
            tsg_inverse_say(d,
                            "force slot: its distance from the base (at) must be a finite "
                            "number >= 0",
                            i, s->strut, s->at);
            return TSG_EINVAL;
        }
    }
    return TSG_OK;
}

/* The unit load of slot s (component comp of a FORCE slot) added p times
   to lv (TSG_LV n). */
static void add_unit_load(const tsg_load_slot *s, int comp, double p, double *lv)
{
    double *v = lv + TSG_LV * s->strut;
    double d[3] = { 0, 0, 0 };
    int k;
    switch (s->kind) {
    case TSG_SLOT_MOMENT_EPS: v[TSG_LV_MEPS] += p; return;
    case TSG_SLOT_MOMENT_BETA: v[TSG_LV_MBETA] += p; return;
    case TSG_SLOT_FORCE_DIR: {
        double n = sqrt(s->dir[0] * s->dir[0] + s->dir[1] * s->dir[1] + s->dir[2] * s->dir[2]);
        for (k = 0; k < 3; k++)
            d[k] = s->dir[k] / n;
        break;
    }
    default: /* TSG_SLOT_FORCE */ d[comp] = 1; break;
    }
    /* a force F at distance at: F and its arm G = at F (tsg_energy.h) */
    for (k = 0; k < 3; k++) {
        v[TSG_LV_F + k] += p * d[k];
        v[TSG_LV_G + k] += p * s->at * d[k];
    }
}

static tsg_status tsg_inverse_loads_why(const tsg_model *m, const double *q, size_t nslots,
                                        const tsg_load_slot *slots, const double *lv_base,
                                        const tsg_inverse_options *opt, double *x, double *lv,
                                        double *null, tsg_inverse_info *info, tsg_inverse_why *diag)
{
    tsg_inverse_options obuf;
    tsg_inverse_info ibuf;
    const size_t nq = m ? TSG_QPS * m->n : 0, nlv = m ? TSG_LV * m->n : 0;
    size_t nx, nf, i, u, r;
    size_t *idx = NULL;
    double *lvb = NULL, *lvp = NULL, *f0 = NULL, *f1 = NULL, *B = NULL, *rhs = NULL;
    double *y = NULL, *dsc = NULL, *nul = NULL, lmax, s0;
    tsg_status st;
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    tsg_inverse_say(diag, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!m || !x) {
        tsg_inverse_say(diag, "no model or no room for the loads (NULL)", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, diag)))
        return TSG_EINVAL;
    if ((st = check_slots(m, nslots, slots, diag)) != TSG_OK ||
        (st = tsg_inverse_check_state(m, q, lv_base, diag)) != TSG_OK)
        return st;
    nx = tsg_inverse_unknowns(nslots, slots);
    lmax = tsg_model_longest(m);
    st = TSG_ENOMEM;
    idx = malloc(nq * sizeof *idx);
    lvb = calloc(nlv, sizeof *lvb);
    lvp = malloc(nlv * sizeof *lvp);
    f0 = malloc(nq * sizeof *f0);
    f1 = malloc(nq * sizeof *f1);
    y = malloc(nx * sizeof *y);
    dsc = malloc(nx * sizeof *dsc);
    if (!idx || !lvb || !lvp || !f0 || !f1 || !y || !dsc)
        goto out;
    nf = tsg_model_active(m, NULL, 0, NULL, idx);
    B = malloc(tsg_inverse_room(nf * nx) * sizeof *B);
    rhs = calloc(tsg_inverse_room(nf), sizeof *rhs);
    if (!B || !rhs || (null && !(nul = malloc(nx * nx * sizeof *nul))))
        goto out;
    if (lv_base)
        memcpy(lvb, lv_base, nlv * sizeof *lvb);
    if ((st = tsg_residual(m, lvb, q, f0, NULL)) != TSG_OK ||
        (st = tsg_inverse_yardstick(m, q, lvb, lmax, &s0)) != TSG_OK)
        goto out;
    info->nunknowns = nx;
    info->nequations = nf;
    info->residual_rel_before = s0 > 0 ? weighted_max(f0, idx, nf) / s0 : 0;
    /* the columns: each unknown's unit load, probed at the size of the
       residual's own terms (s0, or 1 when nothing acts) so that the
       difference rounds relative to them */
    for (i = 0, u = 0; i < nslots; i++) {
        int comp, ncomp = slots[i].kind == TSG_SLOT_FORCE ? 3 : 1;
        for (comp = 0; comp < ncomp; comp++, u++) {
            const int force = slot_is_force(slots[i].kind);
            const double p = s0 > 0 ? (force ? s0 / lmax : s0) : 1;
            memcpy(lvp, lvb, nlv * sizeof *lvp);
            add_unit_load(&slots[i], comp, p, lvp);
            if ((st = tsg_residual(m, lvp, q, f1, NULL)) != TSG_OK)
                goto out;
            for (r = 0; r < nq; r++)
                f1[r] -= f0[r];
            dsc[u] = force ? 1 / lmax : 1; /* x = D y, y in moment units */
            weighted_column(f1, idx, nf, dsc[u] / p, B + nf * u);
        }
    }
    weighted_column(f0, idx, nf, -1, rhs);
    if ((st = tsg_inverse_lstsq(nf, nx, B, rhs, opt->rank_eps, y, nul, info)) != TSG_OK)
        goto out;
    /* the loads found, applied, and the residual recomputed from them */
    memcpy(lvp, lvb, nlv * sizeof *lvp);
    for (i = 0, u = 0; i < nslots; i++) {
        int comp, ncomp = slots[i].kind == TSG_SLOT_FORCE ? 3 : 1;
        for (comp = 0; comp < ncomp; comp++, u++) {
            y[u] *= dsc[u];
            add_unit_load(&slots[i], comp, y[u], lvp);
        }
    }
    if ((st = residual_after(m, lvp, q, idx, nf, lmax, f1, opt->exact_rtol, info)) != TSG_OK)
        goto out;
    memcpy(x, y, nx * sizeof *x);
    if (lv)
        memcpy(lv, lvp, nlv * sizeof *lv);
    if (null)
        for (i = 0; i < info->nnull; i++) {
            for (u = 0; u < nx; u++)
                null[i * nx + u] = nul[i * nx + u] * dsc[u];
            tsg_statics_sign(null + i * nx, nx);
        }
    st = TSG_OK;
out:
    tsg_inverse_say_failure(diag, st);
    free(idx);
    free(lvb);
    free(lvp);
    free(f0);
    free(f1);
    free(B);
    free(rhs);
    free(y);
    free(dsc);
    free(nul);
    return st;
}

tsg_status tsg_inverse_loads(const tsg_model *m, const double *q, size_t nslots,
                             const tsg_load_slot *slots, const double *lv_base,
                             const tsg_inverse_options *opt, double *x, double *lv, double *null,
                             tsg_inverse_info *info, char *message, size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "slot";
    st = tsg_inverse_loads_why(m, q, nslots, slots, lv_base, opt, x, lv, null, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}

/* ------------------------------------------------------------------ */
/* Actuation: free lengths from a configuration                        */

static tsg_status tsg_inverse_free_lengths_why(const tsg_model *m, const double *q,
                                               const double *lv, size_t nc, const size_t *ties,
                                               const tsg_inverse_options *opt, double *w0,
                                               double *null, tsg_inverse_info *info,
                                               tsg_inverse_why *diag)
{
    tsg_inverse_options obuf;
    tsg_inverse_info ibuf;
    const size_t nq = m ? TSG_QPS * m->n : 0;
    size_t nf, c;
    size_t *idx = NULL;
    double *lvz = NULL, *f0 = NULL, *f1 = NULL, *df = NULL, *B = NULL, *rhs = NULL;
    double *dw = NULL, *wl = NULL, *wnew = NULL, *nul = NULL, lmax, s0;
    tsg_model *mc = NULL;
    tsg_status st;
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    tsg_inverse_say(diag, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!m || !w0) {
        tsg_inverse_say(diag, "no model or no room for the free lengths (NULL)", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, diag)))
        return TSG_EINVAL;
    if ((st = tsg_inverse_check_ties(m, nc, ties, diag)) != TSG_OK ||
        (st = tsg_inverse_check_state(m, q, lv, diag)) != TSG_OK)
        return st;
    lmax = tsg_model_longest(m);
    st = TSG_ENOMEM;
    mc = tsg_model_copy(m);
    idx = malloc(nq * sizeof *idx);
    lvz = lv ? NULL : calloc(TSG_LV * m->n, sizeof *lvz);
    f0 = malloc(nq * sizeof *f0);
    f1 = malloc(nq * sizeof *f1);
    df = malloc(nq * sizeof *df);
    dw = malloc(nc * sizeof *dw);
    wnew = malloc(nc * sizeof *wnew);
    wl = malloc(tsg_inverse_room(m->nties) * sizeof *wl);
    nul = null ? malloc(nc * nc * sizeof *nul) : NULL;
    if (!mc || !idx || (!lv && !lvz) || !f0 || !f1 || !df || !dw || !wnew || !wl || (null && !nul))
        goto out;
    if (!lv)
        lv = lvz;
    nf = tsg_model_active(m, NULL, 0, NULL, idx);
    B = malloc(tsg_inverse_room(nf * nc) * sizeof *B);
    rhs = calloc(tsg_inverse_room(nf), sizeof *rhs);
    if (!B || !rhs)
        goto out;
    /* the base of the linearisation: the model's free lengths, or for a
       cable slack at q its length (the same residual: no tension either
       way), so that every chosen tie is on its affine branch */
    tsg_model_tie_lengths(mc, q, wl);
    for (c = 0; c < nc; c++) {
        tsg_tie *t = &mc->ties[ties[c]];
        if (t->kind == TSG_TIE_CABLE && t->free_length > wl[ties[c]])
            t->free_length = wl[ties[c]];
    }
    if ((st = tsg_residual(mc, lv, q, f0, NULL)) != TSG_OK ||
        (st = tsg_inverse_yardstick(mc, q, lv, lmax, &s0)) != TSG_OK)
        goto out;
    info->nunknowns = nc;
    info->nequations = nf;
    info->residual_rel_before = s0 > 0 ? weighted_max(f0, idx, nf) / s0 : 0;
    for (c = 0; c < nc; c++) {
        if ((st = tsg_inverse_dfree(mc, ties[c], lv, q, 0, df, f1)) != TSG_OK)
            goto out;
        /* the change of free length in units of the longest strut: every
           column in moment units, as the rows */
        weighted_column(df, idx, nf, lmax, B + nf * c);
    }
    weighted_column(f0, idx, nf, -1, rhs);
    if ((st = tsg_inverse_lstsq(nf, nc, B, rhs, opt->rank_eps, dw, nul, info)) != TSG_OK)
        goto out;
    for (c = 0; c < nc; c++) {
        const tsg_tie *t = &mc->ties[ties[c]];
        wnew[c] = t->free_length + dw[c] * lmax;
        if (!(wnew[c] >= 0)) {
            tsg_inverse_say(diag, "a chosen tie would need a negative free length", c,
                            TSG_INVERSE_NONE, wnew[c]);
            st = TSG_EINVAL;
            goto out;
        }
        /* a cable pulls or is slack: the tension the equations need,
           k (w - w0), may not be a push beyond the equilibrium's tolerance */
        if (t->kind == TSG_TIE_CABLE &&
            t->k * (wnew[c] - wl[ties[c]]) * lmax > opt->exact_rtol * s0) {
            tsg_inverse_say(diag,
                            "a cable would have to push (its free length would exceed "
                            "its length)",
                            c, TSG_INVERSE_NONE, wnew[c]);
            st = TSG_EINVAL;
            goto out;
        }
    }
    for (c = 0; c < nc; c++)
        mc->ties[ties[c]].free_length = wnew[c];
    if ((st = residual_after(mc, lv, q, idx, nf, lmax, f1, opt->exact_rtol, info)) != TSG_OK)
        goto out;
    memcpy(w0, wnew, nc * sizeof *w0);
    if (null)
        for (c = 0; c < info->nnull; c++) {
            memcpy(null + c * nc, nul + c * nc, nc * sizeof *null);
            tsg_statics_sign(null + c * nc, nc);
        }
    st = TSG_OK;
out:
    tsg_inverse_say_failure(diag, st);
    tsg_model_free(mc);
    free(idx);
    free(lvz);
    free(f0);
    free(f1);
    free(df);
    free(B);
    free(rhs);
    free(dw);
    free(wl);
    free(wnew);
    free(nul);
    return st;
}

tsg_status tsg_inverse_free_lengths(const tsg_model *m, const double *q, const double *lv,
                                    size_t nc, const size_t *ties, const tsg_inverse_options *opt,
                                    double *w0, double *null, tsg_inverse_info *info, char *message,
                                    size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "chosen tie";
    st = tsg_inverse_free_lengths_why(m, q, lv, nc, ties, opt, w0, null, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}

/* ------------------------------------------------------------------ */
/* Sensitivity of an equilibrium to the free lengths                   */

tsg_status tsg_inverse_sensitivity_why(const tsg_model *m, const double *lv, const double *q,
                                       size_t nc, const size_t *ties,
                                       const tsg_inverse_options *opt, double *sens, size_t *index,
                                       tsg_inverse_why *diag)
{
    tsg_inverse_options obuf;
    const size_t nq = m ? TSG_QPS * m->n : 0;
    size_t nf, c, a, b, neg = 0;
    size_t *idx = NULL;
    double *lvz = NULL, *H = NULL, *Hf = NULL, *piv = NULL, *df = NULL, *f1 = NULL;
    double *rhs = NULL, *S = NULL, dmax = 0, dmin = HUGE_VAL;
    tsg_ldlt_piv P = { NULL, NULL };
    tsg_model *mc = NULL;
    tsg_status st;
    tsg_inverse_say(diag, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!m || !sens) {
        tsg_inverse_say(diag, "no model or no room for the sensitivities (NULL)", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, diag)))
        return TSG_EINVAL;
    if ((st = tsg_inverse_check_ties(m, nc, ties, diag)) != TSG_OK ||
        (st = tsg_inverse_check_state(m, q, lv, diag)) != TSG_OK)
        return st;
    st = TSG_ENOMEM;
    lvz = lv ? NULL : calloc(TSG_LV * m->n, sizeof *lvz);
    if (!lv && !lvz)
        goto out;
    if (!lv)
        lv = lvz;
    /* rigid motions that leave Pi unchanged make H singular: the net load
       components below round-off of the largest count as zero */
    if (tsg_rigid_modes(m, lv, opt->rank_eps * (double)nq * DBL_EPSILON) != 0) {
        tsg_inverse_say(diag,
                        "the structure can move rigidly under this load (free bases): "
                        "its shape's sensitivity is defined only up to that motion; "
                        "fix base coordinates first",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        st = TSG_EINVAL;
        goto out;
    }
    mc = tsg_model_copy(m);
    idx = malloc(nq * sizeof *idx);
    H = malloc(nq * nq * sizeof *H);
    df = malloc(nq * sizeof *df);
    f1 = malloc(nq * sizeof *f1);
    S = malloc(tsg_inverse_room(nq * nc) * sizeof *S);
    if (!mc || !idx || !H || !df || !f1 || !S)
        goto out;
    nf = tsg_model_active(m, NULL, 0, NULL, idx);
    Hf = malloc(tsg_inverse_room(nf * nf) * sizeof *Hf);
    piv = malloc(tsg_inverse_room(nf) * sizeof *piv);
    rhs = calloc(tsg_inverse_room(nf), sizeof *rhs);
    P.swap = malloc(tsg_inverse_room(nf) * sizeof *P.swap);
    P.blk = malloc(tsg_inverse_room(nf));
    if (!Hf || !piv || !rhs || !P.swap || !P.blk)
        goto out;
    /* H = d2Pi/dq2 (eqs. 3.43-3.46 differentiated, tsg_energy), on the free
       coordinates; its LDL^T gives the inertia (Sylvester's law) */
    if ((st = tsg_energy(m, lv, q, NULL, NULL, H)) != TSG_OK)
        goto out;
    for (a = 0; a < nf; a++)
        for (b = 0; b < nf; b++)
            Hf[a * nf + b] = H[idx[a] * nq + idx[b]];
    tsg_ldlt_factor(Hf, nf, P);
    tsg_ldlt_pivots(Hf, nf, P, piv);
    for (a = 0; a < nf; a++) {
        dmax = tsg_max(dmax, fabs(piv[a]));
        dmin = fmin(dmin, fabs(piv[a]));
        neg += piv[a] < 0;
    }
    if (nf > 0 && !(dmin > opt->rank_eps * (double)nf * DBL_EPSILON * dmax)) {
        tsg_inverse_say(diag,
                        "the Hessian is singular at the configuration (a fold or a "
                        "bifurcation): the sensitivity does not exist there",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, dmax > 0 ? dmin / dmax : 0);
        st = TSG_ESINGULAR;
        goto out;
    }
    if (index)
        *index = neg;
    memset(S, 0, nq * nc * sizeof *S);
    for (c = 0; c < nc; c++) {
        /* H dq = df/dw0 (= -dg/dw0) */
        if ((st = tsg_inverse_dfree(mc, ties[c], lv, q, 1, df, f1)) != TSG_OK)
            goto out;
        for (a = 0; a < nf; a++)
            rhs[a] = df[idx[a]];
        if (tsg_ldlt_solve(Hf, nf, P, rhs) != 0) {
            st = TSG_ESINGULAR;
            tsg_inverse_say(diag, "the Hessian is singular at the configuration", TSG_INVERSE_NONE,
                            TSG_INVERSE_NONE, 0);
            goto out;
        }
        for (a = 0; a < nf; a++)
            S[idx[a] * nc + c] = rhs[a];
    }
    memcpy(sens, S, nq * nc * sizeof *sens);
    st = TSG_OK;
out:
    tsg_inverse_say_failure(diag, st);
    tsg_model_free(mc);
    free(lvz);
    free(idx);
    free(H);
    free(Hf);
    free(piv);
    free(df);
    free(f1);
    free(rhs);
    free(S);
    free(P.swap);
    free(P.blk);
    return st;
}

tsg_status tsg_inverse_sensitivity(const tsg_model *m, const double *lv, const double *q, size_t nc,
                                   const size_t *ties, const tsg_inverse_options *opt, double *sens,
                                   size_t *index, char *message, size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "chosen tie";
    st = tsg_inverse_sensitivity_why(m, lv, q, nc, ties, opt, sens, index, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}
