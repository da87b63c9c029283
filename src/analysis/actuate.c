/* SPDX-License-Identifier: MIT */
/* Actuation by Newton on the free lengths: the free lengths of chosen ties
   (the rest lengths a robot's motors set) that bring given points of the
   structure to wanted places under given loads.  Gauss-Newton on the free
   lengths, with the equilibrium solved inside by the library's Newton
   backend from the current state and the points' Jacobian from the
   sensitivity dq/dw0 = -H^-1 dg/dw0 (tsg_inverse_sensitivity,
   docs/statics.md, Actuation). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solvers/backend.h"
#include "statics/inverse_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

typedef struct {
    tsg_model *mc; /* the model's copy whose free lengths move */
    const double *lv;
    const tsg_options *so;
    unsigned char *active; /* nq: the free coordinates */
    void *ws;              /* the Newton backend's workspace */
    size_t nq, nf, nt, nc;
    size_t *idx; /* nf free coordinates */
    const tsg_point_target *tg;
    const size_t *ties;
    double *f; /* nq residual scratch */
    int solves;
} act_ws;

/* The equilibrium of w->mc under w->lv from q (in/out): the Newton
   backend, verified on every free coordinate by the independent residual
   to the solver's ftol.  TSG_OK, or the backend's status (q is then what
   it reached). */
static tsg_status equilibrium(act_ws *w, double *q, double *rel)
{
    tsg_backend_info bi;
    double scale = 0, fmx = 0;
    size_t i;
    tsg_status st;
    memset(&bi, 0, sizeof bi);
    w->solves++;
    st = tsg_backend_newton.solve(w->mc, w->lv, w->active, w->so, w->ws, q, &bi);
    if (st != TSG_OK)
        return st == TSG_EINVAL || st == TSG_ENOMEM ? st : TSG_ENOCONV;
    if ((st = tsg_residual(w->mc, w->lv, q, w->f, &scale)) != TSG_OK)
        return st;
    for (i = 0; i < w->nf; i++)
        fmx = fmax(fmx, fabs(w->f[w->idx[i]]));
    if (rel)
        *rel = scale > 0 ? fmx / scale : 0;
    return fmx <= w->so->ftol * scale ? TSG_OK : TSG_ENOCONV;
}

/* The points' offsets from their wanted places (3 nt into r); returns the
   sum of their squares, and the largest distance in *dmax. */
static double offsets(const act_ws *w, const double *q, double *r, double *dmax)
{
    double ss = 0, dm = 0;
    size_t t, k;
    for (t = 0; t < w->nt; t++) {
        double p[3], d2 = 0;
        tsg_model_end_point(w->mc, q, w->tg[t].strut, w->tg[t].end, p);
        for (k = 0; k < 3; k++) {
            r[3 * t + k] = p[k] - w->tg[t].xyz[k];
            d2 += r[3 * t + k] * r[3 * t + k];
        }
        ss += d2;
        dm = fmax(dm, sqrt(d2));
    }
    *dmax = dm;
    return ss;
}

/* J = d(points)/dw0 (3 nt x nc, column-major) = dP/dq dq/dw0, with dP/dq
   the twists' velocities at the points and sens = dq/dw0 (nq x nc). */
static void points_jacobian(const act_ws *w, const double *q, const double *sens, double *J)
{
    const size_t m = 3 * w->nt;
    size_t t, c, b;
    int k;
    for (t = 0; t < w->nt; t++) {
        const size_t j = w->tg[t].strut;
        double tw[4][6], p[3], v[4][3];
        tsg_inverse_twists(w->mc, q, j, tw);
        tsg_model_end_point(w->mc, q, j, w->tg[t].end, p);
        for (b = 0; b < TSG_QPS; b++)
            tsg_inverse_twist_velocity(tw[b], p, v[b]);
        for (c = 0; c < w->nc; c++)
            for (k = 0; k < 3; k++) {
                double sum = 0;
                for (b = 0; b < TSG_QPS; b++)
                    sum += v[b][k] * sens[(TSG_QPS * j + b) * w->nc + c];
                J[3 * t + (size_t)k + m * c] = sum;
            }
    }
}

/* Refuses wanted positions that no state can take: a base off the floor
   or away from its fixed place, a top not at its strut's length from a
   known base (fixed or wanted) or higher than that length, a point wanted
   twice. */
static tsg_status check_target_list(const tsg_model *m, const double *q0, size_t nt,
                                    const tsg_point_target *tg, double rtol, tsg_inverse_why *d)
{
    size_t t, u;
    int k;
    if (nt == 0 || !tg) {
        tsg_inverse_say(d, "no wanted position given", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    for (t = 0; t < nt; t++) {
        const size_t j = tg[t].strut;
        double L, base[3], dist = 0;
        int known;
        if (j >= m->n || (tg[t].end != TSG_BASE && tg[t].end != TSG_TOP)) {
            tsg_inverse_say(d, "wanted position names no strut end (index or end out of range)", t,
                            j, (double)j);
            return TSG_EINVAL;
        }
        for (k = 0; k < 3; k++)
            if (!isfinite(tg[t].xyz[k])) {
                tsg_inverse_say(d, "wanted position is not finite", t, j, tg[t].xyz[k]);
                return TSG_EINVAL;
            }
        for (u = 0; u < t; u++)
            if (tg[u].strut == j && tg[u].end == tg[t].end) {
                tsg_inverse_say(d, "point wanted twice", t, j, NAN);
                return TSG_EINVAL;
            }
        L = m->length[j];
        /* the base of strut j where it is known: fixed, or wanted */
        known = (m->fixed[j] & (TSG_FIX_A | TSG_FIX_B)) == (TSG_FIX_A | TSG_FIX_B);
        base[0] = q0[TSG_QPS * j + TSG_Q_A];
        base[1] = q0[TSG_QPS * j + TSG_Q_B];
        base[2] = 0;
        if (tg[t].end == TSG_BASE) {
            if (fabs(tg[t].xyz[2]) > rtol * L) {
                tsg_inverse_say(d, "wanted base is off the floor (z must be 0)", t, j,
                                tg[t].xyz[2]);
                return TSG_EINVAL;
            }
            if (known && hypot(tg[t].xyz[0] - base[0], tg[t].xyz[1] - base[1]) > rtol * L) {
                tsg_inverse_say(d, "wanted base is not where its fixed coordinates hold it", t, j,
                                hypot(tg[t].xyz[0] - base[0], tg[t].xyz[1] - base[1]));
                return TSG_EINVAL;
            }
            continue;
        }
        for (u = 0; u < nt; u++)
            if (tg[u].strut == j && tg[u].end == TSG_BASE) {
                known = 1;
                base[0] = tg[u].xyz[0];
                base[1] = tg[u].xyz[1];
            }
        if (known) {
            for (k = 0; k < 3; k++)
                dist += (tg[t].xyz[k] - base[k]) * (tg[t].xyz[k] - base[k]);
            dist = sqrt(dist);
            if (fabs(dist - L) > rtol * L) {
                tsg_inverse_say(d,
                                "wanted positions violate a strut length (the top is not "
                                "at the strut's length from its base)",
                                t, j, dist);
                return TSG_EINVAL;
            }
        } else if (fabs(tg[t].xyz[2]) > L * (1 + rtol)) {
            tsg_inverse_say(d,
                            "wanted positions violate a strut length (the top is higher "
                            "than the strut is long)",
                            t, j, tg[t].xyz[2]);
            return TSG_EINVAL;
        }
    }
    return TSG_OK;
}

/* check_target_list, its refusal naming the target. */
static tsg_status check_targets(const tsg_model *m, const double *q0, size_t nt,
                                const tsg_point_target *tg, double rtol, tsg_inverse_why *d)
{
    tsg_status st = check_target_list(m, q0, nt, tg, rtol, d);
    if (st != TSG_OK)
        d->item_name = "target";
    return st;
}

static tsg_status tsg_actuate_why(const tsg_model *m, const double *lv, const double *q0, size_t nt,
                                  const tsg_point_target *tg, size_t nc, const size_t *ties,
                                  const tsg_options *solver, const tsg_inverse_options *opt,
                                  double *w0, double *q, double *sens, tsg_actuate_info *info,
                                  tsg_inverse_why *diag)
{
    tsg_inverse_options obuf;
    tsg_options sbuf;
    tsg_actuate_info ibuf;
    tsg_inverse_info li;
    act_ws w;
    const size_t nq = m ? TSG_QPS * m->n : 0;
    double *lvz = NULL, *qc = NULL, *qt = NULL, *r = NULL, *J = NULL, *Jc = NULL, *S = NULL;
    double *dw = NULL;
    double *wc = NULL, *wt = NULL, lmax, ss, dmax, rel = 0;
    size_t c, i;
    int it = 0;
    tsg_status st;
    char msg[160];
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    memset(&w, 0, sizeof w);
    tsg_inverse_say(diag, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!m || !w0 || !q) {
        tsg_inverse_say(diag, "no model, or no room for the free lengths or the state (NULL)",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, diag)))
        return TSG_EINVAL;
    if (!solver) {
        tsg_options_default(&sbuf);
        solver = &sbuf;
    } else if (tsg_options_check(solver, msg, sizeof msg) != TSG_OK) {
        tsg_inverse_say(diag, "solver options out of range (tsg_options_check)", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if ((st = tsg_inverse_check_ties(m, nc, ties, diag)) != TSG_OK ||
        (st = tsg_inverse_check_state(m, q0, lv, diag)) != TSG_OK ||
        (st = check_targets(m, q0, nt, tg, opt->length_rtol, diag)) != TSG_OK)
        return st;
    lmax = tsg_model_longest(m);
    st = TSG_ENOMEM;
    lvz = lv ? NULL : calloc(TSG_LV * m->n, sizeof *lvz);
    if (!lv && !lvz)
        goto out;
    w.lv = lv ? lv : lvz;
    w.so = solver;
    w.nq = nq;
    w.nt = nt;
    w.nc = nc;
    w.tg = tg;
    w.ties = ties;
    if (tsg_rigid_modes(m, w.lv, opt->rank_eps * (double)nq * DBL_EPSILON) != 0) {
        tsg_inverse_say(diag,
                        "the structure can move rigidly under this load (free bases): "
                        "wanted positions fix no placement; fix base coordinates first",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        st = TSG_EINVAL;
        goto out;
    }
    w.mc = tsg_model_copy(m);
    w.active = calloc(nq, 1);
    w.idx = malloc(nq * sizeof *w.idx);
    w.f = malloc(nq * sizeof *w.f);
    w.ws = tsg_backend_newton.alloc(m);
    qc = malloc(nq * sizeof *qc);
    qt = malloc(nq * sizeof *qt);
    r = malloc(3 * nt * sizeof *r);
    J = malloc(3 * nt * nc * sizeof *J);
    Jc = malloc(3 * nt * nc * sizeof *Jc);
    S = malloc(nq * nc * sizeof *S);
    dw = malloc(nc * sizeof *dw);
    wc = malloc(nc * sizeof *wc);
    wt = malloc(nc * sizeof *wt);
    if (!w.mc || !w.active || !w.idx || !w.f || !w.ws || !qc || !qt || !r || !J || !Jc || !S ||
        !dw || !wc || !wt)
        goto out;
    w.nf = tsg_model_active(m, NULL, 0, w.active, w.idx);
    for (c = 0; c < nc; c++)
        wc[c] = m->ties[ties[c]].free_length;
    memcpy(qc, q0, nq * sizeof *qc);
    if ((st = equilibrium(&w, qc, &rel)) != TSG_OK) {
        tsg_inverse_say(diag, "no equilibrium found from the start at the model's free lengths",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, rel);
        st = st == TSG_ENOMEM ? st : TSG_ENOCONV;
        goto done;
    }
    ss = offsets(&w, qc, r, &dmax);
    for (;;) {
        double step = 0, move = 0, scale = 1, tmax = 1, t, ss_new = 0, dnew = 0;
        if (dmax <= opt->target_rtol * lmax) {
            info->reached = 1;
            break;
        }
        if (it >= opt->max_iter) {
            tsg_inverse_say(diag,
                            "the wanted positions were not reached within max_iter "
                            "iterations",
                            TSG_INVERSE_NONE, TSG_INVERSE_NONE, dmax);
            st = TSG_ENOCONV;
            goto done;
        }
        /* the Gauss-Newton step: J dw = -r in least squares, the smallest */
        if ((st = tsg_inverse_sensitivity_why(w.mc, w.lv, qc, nc, ties, opt, S, NULL, diag)) !=
            TSG_OK)
            goto done;
        points_jacobian(&w, qc, S, J);
        memcpy(Jc, J, 3 * nt * nc * sizeof *Jc);
        for (i = 0; i < 3 * nt; i++)
            r[i] = -r[i];
        if ((st = tsg_inverse_lstsq(3 * nt, nc, J, r, opt->rank_eps, dw, NULL, &li)) != TSG_OK)
            goto done;
        info->rank = li.rank;
        /* a least-squares point: the step would move no point by more than
           the tolerance */
        for (i = 0; i < 3 * nt; i++) {
            double mv = 0;
            for (c = 0; c < nc; c++)
                mv += Jc[i + 3 * nt * c] * dw[c];
            move = fmax(move, fabs(mv));
        }
        if (move <= opt->target_rtol * lmax)
            break;
        for (c = 0; c < nc; c++)
            step = fmax(step, fabs(dw[c]));
        if (step > opt->step_max * lmax)
            scale = opt->step_max * lmax / step;
        for (c = 0; c < nc; c++) {
            dw[c] *= scale;
            if (dw[c] < 0)
                tmax = fmin(tmax, wc[c] / -dw[c]);
        }
        if (tmax < opt->ls_min) {
            for (c = 0; c < nc; c++)
                if (dw[c] < 0 && wc[c] / -dw[c] == tmax)
                    tsg_inverse_say(diag, "a chosen tie would need a negative free length", c,
                                    TSG_INVERSE_NONE, wc[c] + dw[c]);
            st = TSG_EINVAL;
            goto done;
        }
        /* shortened until the equilibrium is found and the points come nearer */
        for (t = tmax;; t *= opt->ls_shrink) {
            if (t < opt->ls_min) {
                for (c = 0; c < nc; c++)
                    w.mc->ties[ties[c]].free_length = wc[c];
                tsg_inverse_say(diag,
                                "no step on the free lengths brings the points nearer "
                                "(an equilibrium lost, or a fold, on the way)",
                                TSG_INVERSE_NONE, TSG_INVERSE_NONE, dmax);
                st = TSG_ENOCONV;
                goto done;
            }
            for (c = 0; c < nc; c++) {
                wt[c] = wc[c] + t * dw[c];
                w.mc->ties[ties[c]].free_length = wt[c];
            }
            memcpy(qt, qc, nq * sizeof *qt);
            st = equilibrium(&w, qt, NULL);
            if (st == TSG_ENOMEM)
                goto done;
            /* nearer, up to what positions to the tolerance resolve of
               the squared distance */
            if (st == TSG_OK &&
                (ss_new = offsets(&w, qt, r, &dnew)) < ss + 2 * sqrt(ss) * opt->target_rtol * lmax)
                break;
        }
        memcpy(wc, wt, nc * sizeof *wc);
        memcpy(qc, qt, nq * sizeof *qc);
        ss = ss_new;
        dmax = dnew;
        it++;
    }
    /* the end state: its sensitivity, stability and verification */
    if ((st = tsg_inverse_sensitivity_why(w.mc, w.lv, qc, nc, ties, opt, S, &info->index, diag)) !=
        TSG_OK)
        goto done;
    points_jacobian(&w, qc, S, J);
    if ((st = tsg_inverse_lstsq(3 * nt, nc, J, r, opt->rank_eps, dw, NULL, &li)) != TSG_OK)
        goto done;
    info->rank = li.rank;
    if (sens)
        memcpy(sens, S, nq * nc * sizeof *sens);
    st = TSG_OK;
done:
    if (st != TSG_ENOMEM) {
        /* the last accepted state, also when it is not the answer */
        double fs = 0;
        memcpy(w0, wc, nc * sizeof *w0);
        memcpy(q, qc, nq * sizeof *q);
        for (c = 0; c < nc; c++)
            w.mc->ties[ties[c]].free_length = wc[c];
        offsets(&w, qc, r, &info->distance_max);
        if (tsg_residual(w.mc, w.lv, qc, w.f, &fs) == TSG_OK) {
            double fm = 0;
            for (i = 0; i < w.nf; i++)
                fm = fmax(fm, fabs(w.f[w.idx[i]]));
            info->residual_rel = fs > 0 ? fm / fs : 0;
        }
    }
    info->iterations = it;
    info->solves = w.solves;
out:
    tsg_inverse_say_failure(diag, st);
    if (w.ws)
        tsg_backend_newton.free(w.ws);
    tsg_model_free(w.mc);
    free(w.active);
    free(w.idx);
    free(w.f);
    free(lvz);
    free(qc);
    free(qt);
    free(r);
    free(J);
    free(Jc);
    free(S);
    free(dw);
    free(wc);
    free(wt);
    return st;
}

tsg_status tsg_actuate(const tsg_model *m, const double *lv, const double *q0, size_t nt,
                       const tsg_point_target *tg, size_t nc, const size_t *ties,
                       const tsg_options *solver, const tsg_inverse_options *opt, double *w0,
                       double *q, double *sens, tsg_actuate_info *info, char *message,
                       size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "chosen tie";
    st = tsg_actuate_why(m, lv, q0, nt, tg, nc, ties, solver, opt, w0, q, sens, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}
