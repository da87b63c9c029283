/* SPDX-License-Identifier: MIT */
/* The continuation's linear algebra for large structures (docs/path.md,
   "Large structures"): the Hessian of Pi sparse (src/physics/energy_sparse.h)
   in the scales of the moved coordinates, H~ = S H_aa S, and its LDL^T
   (src/linalg/sparse.h, CHOLMOD), once per Newton iteration; the bordered
   systems of the tangent and the corrector,

       [H~  c ] [x ]   [f ]        c = S dg/dlambda,
       [r^T d ] [dl] = [fl],       x = S^-1 dq,

   by block elimination on that factor (two solves, then the scalar Schur
   complement d - r^T H~^-1 c) with iterative refinement on the bordered
   matrix itself (Govaerts' BEC with refinement); the index from the
   inertia of the LDL^T (Sylvester's law) and the eigenvalue nearest zero by
   inverse iteration with the same factor. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/path_impl.h"
#include "core/model_impl.h"
#include "linalg/sparse.h"
#include "physics/energy_sparse.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

int tsg_path_use_sparse(const tsg_model *m, const tsg_path_options *po)
{
    return tsg_model_nfollower(m) == 0 &&
           tsg_model_nstruts(m) >= (size_t)(po->sparse_min_struts > 0 ? po->sparse_min_struts : 1);
}

void tsg_path_sparse_free(pw *w)
{
    pw_sparse *sp = &w->sp;
    tsg_sparse_factor_free(sp->f);
    tsg_sparse_hessian_free(sp->h);
    free(sp->mask);
    free(sp->s);
    free(sp->c);
    free(sp->a);
    free(sp->x);
    free(sp->y);
    free(sp->res);
    free(sp->u);
    free(sp->dx);
    free(sp->qh);
    free(sp->lvh);
    memset(sp, 0, sizeof *sp);
}

int tsg_path_sparse_alloc(pw *w)
{
    pw_sparse *sp = &w->sp;
    const size_t nq = w->nq;
    sp->on = 1;
    sp->h = tsg_sparse_hessian_alloc(w->m);
    sp->f = sp->h ? tsg_sparse_factor_alloc(&sp->h->lower) : NULL;
    sp->mask = calloc(nq, 1);
    sp->s = calloc(nq, sizeof *sp->s);
    sp->c = calloc(nq, sizeof *sp->c);
    sp->a = calloc(nq, sizeof *sp->a);
    sp->x = calloc(nq, sizeof *sp->x);
    sp->y = calloc(nq, sizeof *sp->y);
    sp->res = calloc(nq, sizeof *sp->res);
    sp->u = calloc(nq, sizeof *sp->u);
    sp->dx = calloc(nq, sizeof *sp->dx);
    sp->qh = calloc(nq, sizeof *sp->qh);
    sp->lvh = calloc(TSG_LV * w->n, sizeof *sp->lvh);
    return sp->h && sp->f && sp->mask && sp->s && sp->c && sp->a && sp->x && sp->y && sp->res &&
           sp->u && sp->dx && sp->qh && sp->lvh;
}

void tsg_path_sparse_gauge(pw *w)
{
    pw_sparse *sp = &w->sp;
    size_t i;
    if (!sp->on)
        return;
    memset(sp->mask, 0, w->nq);
    sp->held = 0; /* other scales: assembled again */
    for (i = 0; i < w->nq; i++)
        sp->s[i] = 1;
    for (i = 0; i < w->na; i++)
        sp->mask[w->vars.act[i]] = 1, sp->s[w->vars.act[i]] = w->vars.sc[i];
    sp->fact = 0;
}

tsg_status tsg_path_sparse_hessian(pw *w, const double *q)
{
    pw_sparse *sp = &w->sp;
    const size_t nlv = TSG_LV * w->n;
    tsg_status st;
    if (sp->held && memcmp(q, sp->qh, w->nq * sizeof *q) == 0 &&
        memcmp(w->load.lv, sp->lvh, nlv * sizeof *sp->lvh) == 0)
        /* the Hessian (and its factor) of this state and load already:
           the tangent, the inertia and the events of an accepted point
           ask for it again */
        return tsg_energy(w->m, w->load.lv, q, NULL, w->corr.g, NULL);
    sp->held = 0;
    st = tsg_sparse_assemble(w->m, w->load.lv, q, sp->h, NULL, w->corr.g);
    if (st == TSG_OK) {
        tsg_sparse_congruence(&sp->h->lower, sp->s);
        memcpy(sp->qh, q, w->nq * sizeof *q);
        memcpy(sp->lvh, w->load.lv, nlv * sizeof *sp->lvh);
        sp->held = 1;
    }
    sp->fact = 0;
    return st;
}

/* The LDL^T of H~ + mu I on the moved coordinates, mu = 0 unless shifted
   and that factorisation is singular to singular_rcond (then mu =
   sqrt(singular_rcond) times the largest entry, as the regularisation of
   Newton's methods begins).  1 if a factor is there. */
static int factorise(pw *w, int shifted)
{
    pw_sparse *sp = &w->sp;
    tsg_status st;
    if (!sp->fact || (!shifted && sp->mu != 0)) {
        sp->mu = 0;
        st =
            tsg_sparse_factorise(sp->f, &sp->h->lower, sp->mask, 0, &sp->big, &sp->pmin, &sp->pmax);
        sp->fact = 1;
        sp->fact_st = st == TSG_OK ? (sp->pmin > 0 ? 0 : 1) : -1;
    }
    if (!shifted)
        return sp->fact_st >= 0;
    if (sp->fact_st == 0 && (sp->mu > 0 || sp->pmin > w->o->singular_rcond * sp->pmax))
        return 1;
    if (sp->mu > 0 || !(sp->big > 0) || !isfinite(sp->big))
        return 0;
    sp->mu = sqrt(w->o->singular_rcond) * sp->big;
    st = tsg_sparse_factorise(sp->f, &sp->h->lower, sp->mask, sp->mu, NULL, &sp->pmin, &sp->pmax);
    sp->fact_st = st == TSG_OK && sp->pmin > 0 ? 0 : -1;
    return sp->fact_st == 0;
}

/* y = H~ x on the moved coordinates (x zero elsewhere; y zeroed there). */
static void hmul(pw *w, const double *x, double *y)
{
    size_t i;
    tsg_sparse_symv(&w->sp.h->lower, x, y);
    for (i = 0; i < w->nq; i++)
        if (!w->sp.mask[i])
            y[i] = 0;
}

/* One block elimination with the factor of H~ + mu I: x, *dl from the
   right-hand side (f, fl), a = (H~ + mu I)^-1 c given; 0 if it fails. */
static int eliminate(pw *w, const double *rt, double rl, const double *f, double fl, double *x,
                     double *dl)
{
    pw_sparse *sp = &w->sp;
    double ra = 0, rx = 0, schur;
    size_t i;
    if (tsg_sparse_solve(sp->f, f, x) != TSG_OK)
        return 0;
    for (i = 0; i < w->nq; i++)
        if (sp->mask[i])
            ra += rt[i] * sp->a[i], rx += rt[i] * x[i];
        else
            x[i] = 0;
    schur = rl - ra;
    if (!(fabs(schur) > 0) || !isfinite(schur))
        return 0;
    *dl = (fl - rx) / schur;
    for (i = 0; i < w->nq; i++)
        x[i] -= *dl * sp->a[i];
    return isfinite(*dl);
}

/* The largest |entry| of the bordered residual (f - H~ x - c dl, fl - r.x
   - rl dl) into sp->res and *resl. */
static double bordered_residual(pw *w, const double *rt, double rl, const double *f, double fl,
                                const double *x, double dl, double *resl)
{
    pw_sparse *sp = &w->sp;
    double big = 0, rx = 0;
    size_t i;
    hmul(w, x, sp->res);
    for (i = 0; i < w->nq; i++)
        if (sp->mask[i]) {
            sp->res[i] = f[i] - sp->res[i] - sp->c[i] * dl;
            rx += rt[i] * x[i];
            big = fmax(big, fabs(sp->res[i]));
        }
    *resl = fl - rx - rl * dl;
    return fmax(big, fabs(*resl));
}

int tsg_path_sparse_bordered(pw *w, const double *row, const double *rhs, double *dy)
{
    pw_sparse *sp = &w->sp;
    const size_t na = w->na, nq = w->nq;
    /* scratch: the scaled right-hand side in y, the row's scaled entries in
       u (the inverse iteration's vector is made again each time) */
    double *f = sp->y, *rt = sp->u, *x = sp->x, dl, best, resl;
    size_t i;
    int k;
    if (!factorise(w, 1))
        return 0;
    memset(f, 0, nq * sizeof *f);
    memset(rt, 0, nq * sizeof *rt);
    for (i = 0; i < na; i++) {
        const size_t c = w->vars.act[i];
        f[c] = w->vars.sc[i] * rhs[i];
        rt[c] = w->vars.sc[i] * row[i];
        sp->c[c] = w->vars.sc[i] * w->corr.g1[c];
    }
    for (i = 0; i < nq; i++)
        if (!sp->mask[i])
            sp->c[i] = 0;
    if (tsg_sparse_solve(sp->f, sp->c, sp->a) != TSG_OK)
        return 0;
    for (i = 0; i < nq; i++)
        if (!sp->mask[i])
            sp->a[i] = 0;
    if (!eliminate(w, rt, row[na], f, rhs[na], x, &dl))
        return 0;
    /* iterative refinement on the bordered matrix (with H~, not H~ + mu I):
       near a fold H~ is nearly singular, a and x are large and their
       difference loses digits, which the refinement recovers; it stops
       when the residual no longer falls (round-off) or after refine_max */
    best = bordered_residual(w, rt, row[na], f, rhs[na], x, dl, &resl);
    for (k = 0; k < w->po->refine_max && best > 0; k++) {
        double ddl, r;
        if (!eliminate(w, rt, row[na], sp->res, resl, sp->dx, &ddl))
            break;
        for (i = 0; i < nq; i++)
            sp->dx[i] += x[i];
        r = bordered_residual(w, rt, row[na], f, rhs[na], sp->dx, dl + ddl, &resl);
        if (!(r < best))
            break;
        memcpy(x, sp->dx, nq * sizeof *x);
        dl += ddl, best = r;
    }
    for (i = 0; i < na; i++)
        dy[i] = w->vars.sc[i] * x[w->vars.act[i]];
    dy[na] = dl;
    for (i = 0; i <= na; i++)
        if (!isfinite(dy[i]))
            return 0;
    return 1;
}

int tsg_path_sparse_spectrum(pw *w, const double *q, double lambda, size_t *index, int *det_sign)
{
    pw_sparse *sp = &w->sp;
    tsg_stab_class cls = TSG_STAB_UNKNOWN;
    double escale = 0;
    size_t idx = 0;
    if (w->na == 0 || tsg_path_evaluate(w, q, lambda, 1) != TSG_OK)
        return 0;
    if (!factorise(w, 0) || tsg_stab_energy(w->m, w->load.lv, q, &escale) != TSG_OK)
        return 0;
    if (tsg_sparse_class(sp->f, TSG_OK, sp->fact_st == 0 ? sp->pmin : 0, sp->pmax, w->o->eig_tol,
                         escale, w->na, &cls, &idx) != TSG_OK)
        return 0;
    *index = idx;
    *det_sign = cls == TSG_STAB_SINGULAR ? 0 : (idx % 2 ? -1 : 1);
    return 1;
}

/* v = H~^-1 u on the moved coordinates; 0 if the solve fails. */
static int hsolve(pw *w, const double *u, double *v)
{
    size_t i;
    if (tsg_sparse_solve(w->sp.f, u, v) != TSG_OK)
        return 0;
    for (i = 0; i < w->nq; i++)
        if (!w->sp.mask[i])
            v[i] = 0;
    return 1;
}

/* Makes v unit and, with k = 2, the second orthogonal to the first
   (Gram-Schmidt); 0 if one is zero or not finite. */
static int orthonormal(size_t nq, double *v0, double *v1, size_t k)
{
    double n0 = 0, n1 = 0, d = 0;
    size_t i;
    for (i = 0; i < nq; i++)
        n0 += v0[i] * v0[i];
    n0 = sqrt(n0);
    if (!(n0 > 0) || !isfinite(n0))
        return 0;
    for (i = 0; i < nq; i++)
        v0[i] /= n0;
    if (k < 2)
        return 1;
    for (i = 0; i < nq; i++)
        d += v0[i] * v1[i];
    for (i = 0; i < nq; i++)
        v1[i] -= d * v0[i], n1 += v1[i] * v1[i];
    n1 = sqrt(n1);
    if (!(n1 > 0) || !isfinite(n1))
        return 0;
    for (i = 0; i < nq; i++)
        v1[i] /= n1;
    return 1;
}

int tsg_path_sparse_eigs(pw *w, size_t k, double *rho)
{
    pw_sparse *sp = &w->sp;
    const size_t nq = w->nq;
    double *u0 = sp->u, *u1 = sp->dx, *v0 = sp->x, *v1 = sp->y, prev[2] = { NAN, NAN };
    unsigned long seed = 12345u; /* a fixed start: the same state, the same values */
    size_t i;
    int it;
    if (k < 1 || k > 2 || !sp->fact || sp->fact_st < 0 || sp->mu != 0)
        return 0;
    if (sp->fact_st == 1) { /* an exactly zero pivot: singular */
        rho[0] = 0, rho[k - 1] = 0;
        return 1;
    }
    /* a start with every mode in it (a symmetric one would miss the modes
       that break the symmetry): a linear congruential sequence */
    for (i = 0; i < nq; i++) {
        seed = (seed * 1103515245u + 12345u) & 0x7fffffffu;
        u0[i] = sp->mask[i] ? (double)seed / 2147483648.0 - 0.5 : 0;
        seed = (seed * 1103515245u + 12345u) & 0x7fffffffu;
        u1[i] = sp->mask[i] ? (double)seed / 2147483648.0 - 0.5 : 0;
    }
    if (!orthonormal(nq, u0, u1, k))
        return 0;
    for (it = 0; it < w->po->inverse_iter; it++) {
        double a00 = 0, a01 = 0, a11 = 0, done = 1;
        if (!hsolve(w, u0, v0) || (k == 2 && !hsolve(w, u1, v1)))
            return 0;
        if (!orthonormal(nq, v0, v1, k)) { /* singular to round-off */
            rho[0] = 0, rho[k - 1] = 0;
            return 1;
        }
        memcpy(u0, v0, nq * sizeof *u0);
        if (k == 2)
            memcpy(u1, v1, nq * sizeof *u1);
        /* Rayleigh-Ritz on span(u0, u1): the eigenvalues of U^T H~ U */
        hmul(w, u0, sp->res);
        for (i = 0; i < nq; i++)
            a00 += u0[i] * sp->res[i], a01 += k == 2 ? u1[i] * sp->res[i] : 0;
        if (k == 2) {
            double mid, rad, c, sn, t;
            hmul(w, u1, sp->res);
            for (i = 0; i < nq; i++)
                a11 += u1[i] * sp->res[i];
            mid = 0.5 * (a00 + a11), rad = hypot(0.5 * (a00 - a11), a01);
            rho[0] = mid - rad, rho[1] = mid + rad;
            /* the Ritz vectors: u0 that of the eigenvalue nearest zero */
            t = fabs(rho[0]) <= fabs(rho[1]) ? rho[0] : rho[1];
            c = a01, sn = t - a00;
            if (!(hypot(c, sn) > 0))
                c = 1, sn = 0;
            t = hypot(c, sn), c /= t, sn /= t;
            for (i = 0; i < nq; i++) {
                const double x0 = c * u0[i] + sn * u1[i], x1 = -sn * u0[i] + c * u1[i];
                u0[i] = x0, u1[i] = x1;
            }
        } else {
            rho[0] = a00;
        }
        for (i = 0; i < k; i++)
            done = done && fabs(rho[i] - prev[i]) <= w->po->event_tol * fabs(rho[i]);
        if (done)
            break;
        prev[0] = rho[0], prev[1] = rho[k - 1];
    }
    return 1;
}

double tsg_path_sparse_eig(pw *w, double *vec, double *hv, double *align)
{
    pw_sparse *sp = &w->sp;
    const size_t nq = w->nq;
    double *u = sp->u, *v = sp->x, rho = NAN;
    size_t i;
    if (!tsg_path_sparse_eigs(w, 1, &rho))
        return NAN;
    if (vec) {
        memset(vec, 0, nq * sizeof *vec);
        for (i = 0; i < nq; i++)
            vec[i] = sp->mask[i] ? sp->s[i] * u[i] : 0;
    }
    if (hv) {
        double hn = 0, hu = 0;
        int kk;
        hmul(w, u, v);
        for (i = 0; i < nq; i++)
            hu += v[i] * v[i];
        for (i = 0; i < nq; i++)
            if (sp->mask[i])
                for (kk = sp->h->lower.colptr[i]; kk < sp->h->lower.colptr[i + 1]; kk++) {
                    const size_t r = (size_t)sp->h->lower.rowind[kk];
                    const double e = sp->h->lower.val[kk];
                    if (sp->mask[r])
                        hn += (r == i ? 1 : 2) * e * e;
                }
        *hv = hn > 0 ? sqrt(hu / hn) : NAN;
    }
    if (align) {
        double cu = 0, cn = 0;
        for (i = 0; i < w->na; i++) {
            const size_t c = w->vars.act[i];
            const double ci = w->vars.sc[i] * w->corr.g1[c];
            cu += ci * u[c], cn += ci * ci;
        }
        *align = cn > 0 ? fabs(cu) / sqrt(cn) : 0;
    }
    return rho;
}
