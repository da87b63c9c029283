/* SPDX-License-Identifier: MIT */
/* Prestress design: member forces in the span of the self-stress states
   (a level for one state, a combination of the basis, or the least-squares
   match of wanted forces), checked against the ties' tension, and the free
   lengths w0 = L - t / k that make the analysed geometry the equilibrium
   with those forces (the linear law t = k (L - w0) of the thesis' ties,
   eq. 3.37). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "statics/statics_impl.h"

/* The least-squares match: alpha minimising |S^T alpha - target| over the
   finite entries of target (the smallest such alpha: the pseudo-inverse by
   SVD with the rank rule), t = S^T alpha. */
static tsg_status match(const double *S, size_t s, size_t b, const double *target, double rank_eps,
                        double *t, double *residual, tsg_statics_why *d)
{
    size_t nsel = 0, k, i, j, r, kmin;
    double *M = NULL, *sv = NULL, *U = NULL, *vt = NULL, *y = NULL, *alpha = NULL, ss = 0;
    tsg_status st = TSG_ENOMEM;
    for (k = 0; k < b; k++)
        if (isfinite(target[k]))
            nsel++;
    if (nsel == 0) {
        tsg_statics_say(d, "MATCH: no finite target force", TSG_STATICS_NONE, TSG_STATICS_NONE,
                        NAN);
        return TSG_EINVAL;
    }
    kmin = nsel < s ? nsel : s;
    M = malloc(nsel * s * sizeof *M);
    sv = malloc(kmin * sizeof *sv);
    U = malloc(nsel * kmin * sizeof *U);
    vt = malloc(kmin * s * sizeof *vt);
    y = malloc(nsel * sizeof *y);
    alpha = calloc(s, sizeof *alpha);
    if (!M || !sv || !U || !vt || !y || !alpha)
        goto out;
    for (k = 0, i = 0; k < b; k++)
        if (isfinite(target[k])) {
            for (j = 0; j < s; j++)
                M[i + nsel * j] = S[j * b + k];
            y[i++] = target[k];
        }
    st = tsg_lapack_svd('S', nsel, s, M, sv, U, vt);
    if (st != TSG_OK)
        goto out;
    r = tsg_svd_rank(sv, kmin, nsel, s, sv[0], rank_eps, NULL);
    for (i = 0; i < r; i++) { /* alpha = V diag(1/sigma) U^T y */
        double c = 0;
        for (k = 0; k < nsel; k++)
            c += U[k + nsel * i] * y[k];
        c /= sv[i];
        for (j = 0; j < s; j++)
            alpha[j] += vt[i + kmin * j] * c;
    }
    for (k = 0; k < b; k++) {
        double v = 0;
        for (j = 0; j < s; j++)
            v += alpha[j] * S[j * b + k];
        t[k] = v;
    }
    for (k = 0, i = 0; k < b; k++)
        if (isfinite(target[k])) {
            ss += (t[k] - target[k]) * (t[k] - target[k]);
            i++;
        }
    *residual = sqrt(ss / (double)nsel);
    st = TSG_OK;
out:
    tsg_statics_say_failure(d, st);
    free(M);
    free(sv);
    free(U);
    free(vt);
    free(y);
    free(alpha);
    return st;
}

/* The forces of the spec into t (nmembers). */
static tsg_status forces(const tsg_eqmat *e, const unsigned char *is_tie,
                         const tsg_prestress_spec *spec, const tsg_statics_options *o, double *t,
                         double *residual, tsg_statics_why *d)
{
    const tsg_eqmat_counts *c = tsg_eqmat_summary(e);
    const double *S = tsg_eqmat_selfstress(e);
    const size_t b = c->nmembers, s = c->nselfstress;
    size_t k, j, at = TSG_STATICS_NONE;
    *residual = 0;
    switch (spec->kind) {
    case TSG_PRESTRESS_LEVEL: {
        const double *v;
        double sum = 0, sign, big;
        if (spec->state >= s) {
            tsg_statics_say(d, "LEVEL: no self-stress state of that index", TSG_STATICS_NONE,
                            TSG_STATICS_NONE, (double)spec->state);
            return TSG_EINVAL;
        }
        if (!(spec->level > 0) || !isfinite(spec->level)) {
            tsg_statics_say(d, "LEVEL: the level must be a finite number > 0", TSG_STATICS_NONE,
                            TSG_STATICS_NONE, spec->level);
            return TSG_EINVAL;
        }
        v = S + spec->state * b;
        /* the sign: the ties' forces summing positive (no tie: the largest
           |force| positive, as the basis has it) */
        for (k = 0; is_tie && k < b; k++)
            if (is_tie[k]) {
                sum += v[k];
                at = k;
            }
        sign = sum < 0 ? -1 : 1;
        big = 0;
        for (k = 0; k < b; k++)
            if (at == TSG_STATICS_NONE ? fabs(v[k]) > big : is_tie[k] && sign * v[k] > big)
                big = at == TSG_STATICS_NONE ? fabs(v[k]) : sign * v[k];
        if (!(big > 0)) {
            tsg_statics_say(d, "LEVEL: the state puts no tie in tension", TSG_STATICS_NONE,
                            TSG_STATICS_NONE, 0);
            return TSG_EINVAL;
        }
        for (k = 0; k < b; k++)
            t[k] = sign * v[k] * spec->level / big;
        return TSG_OK;
    }
    case TSG_PRESTRESS_COMBINATION:
        if (!spec->coef) {
            tsg_statics_say(d, "COMBINATION: no coefficients given (coef is NULL)",
                            TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
            return TSG_EINVAL;
        }
        for (j = 0; j < s; j++)
            if (!isfinite(spec->coef[j])) {
                tsg_statics_say(d, "COMBINATION: a coefficient is not a finite number",
                                TSG_STATICS_NONE, TSG_STATICS_NONE, spec->coef[j]);
                return TSG_EINVAL;
            }
        for (k = 0; k < b; k++) {
            double v = 0;
            for (j = 0; j < s; j++)
                v += spec->coef[j] * S[j * b + k];
            t[k] = v;
        }
        return TSG_OK;
    case TSG_PRESTRESS_MATCH:
        if (!spec->target) {
            tsg_statics_say(d, "MATCH: no target forces given (target is NULL)", TSG_STATICS_NONE,
                            TSG_STATICS_NONE, NAN);
            return TSG_EINVAL;
        }
        return match(S, s, b, spec->target, o->rank_eps, t, residual, d);
    }
    tsg_statics_say(d, "unknown kind of prestress", TSG_STATICS_NONE, TSG_STATICS_NONE,
                    (double)spec->kind);
    return TSG_EINVAL;
}

static tsg_status tsg_prestress_design_why(const tsg_eqmat *e, const unsigned char *is_tie,
                                           const double *k, const tsg_prestress_spec *spec,
                                           const tsg_statics_options *opt, double *t,
                                           double *free_length, tsg_prestress_info *info,
                                           tsg_statics_why *diag)
{
    const tsg_framework *fw;
    const tsg_eqmat_counts *c;
    const double *len;
    tsg_statics_options buf;
    const tsg_statics_options *o;
    tsg_prestress_info res;
    double *tt = NULL, *w0 = NULL, *f = NULL, tmax = 0;
    size_t b, m;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (!e || !spec || !t) {
        tsg_statics_say(diag,
                        !e      ? "no analysis given"
                        : !spec ? "no prestress spec given"
                                : "no room for the forces (t is NULL)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    fw = tsg_eqmat_framework(e);
    c = tsg_eqmat_summary(e);
    len = tsg_eqmat_lengths(e);
    b = fw->nmembers;
    if (c->nselfstress == 0) {
        tsg_statics_say(diag,
                        "the configuration has no self-stress state: no prestress can hold "
                        "it without load",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, 0);
        return TSG_EINVAL;
    }
    if (free_length && !k) {
        tsg_statics_say(diag, "free lengths asked for but no stiffnesses given (k is NULL)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    st = TSG_ENOMEM;
    tt = malloc(b * sizeof *tt);
    w0 = malloc(b * sizeof *w0);
    f = malloc(3 * fw->nnodes * sizeof *f);
    if (!tt || !w0 || !f)
        goto out;
    st = forces(e, is_tie, spec, o, tt, &res.match_residual, diag);
    if (st != TSG_OK)
        goto out;
    for (m = 0; m < b; m++)
        tmax = fmax(tmax, fabs(tt[m]));
    res.max_tension = NAN;
    res.member = TSG_STATICS_NONE;
    st = TSG_EINVAL;
    for (m = 0; is_tie && m < b; m++) {
        if (!is_tie[m])
            continue;
        if (tt[m] < -o->balance_rtol * tmax) {
            tsg_statics_say(diag, "a tie would be compressed by this prestress", m,
                            TSG_STATICS_NONE, tt[m]);
            goto out;
        }
        if (!(res.max_tension >= tt[m]))
            res.max_tension = tt[m];
    }
    res.imbalance = tsg_statics_balance(fw->nnodes, fw->xyz, b, fw->ends, tt, fw->fixed, f);
    if (!(res.imbalance <= o->balance_rtol)) {
        st = TSG_ESINGULAR;
        tsg_statics_say(diag, "the designed forces do not balance to balance_rtol",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, res.imbalance);
        goto out;
    }
    for (m = 0; free_length && m < b; m++) {
        if (k[m] == INFINITY && !(is_tie && is_tie[m])) {
            w0[m] = NAN; /* a rigid member: no free length */
            continue;
        }
        if (!(k[m] > 0) || !isfinite(k[m])) {
            tsg_statics_say(diag,
                            is_tie && is_tie[m]
                                ? "a tie's stiffness must be a finite number > 0"
                                : "a stiffness must be a finite number > 0, or INFINITY "
                                  "for a rigid member",
                            m, TSG_STATICS_NONE, k[m]);
            goto out;
        }
        w0[m] = len[m] - tt[m] / k[m];
        if (!(w0[m] > 0)) {
            tsg_statics_say(diag,
                            "the free length would not be positive (the tension exceeds k "
                            "times the length)",
                            m, TSG_STATICS_NONE, w0[m]);
            goto out;
        }
    }
    memcpy(t, tt, b * sizeof *t);
    if (free_length)
        memcpy(free_length, w0, b * sizeof *free_length);
    if (info)
        *info = res;
    st = TSG_OK;
out:
    tsg_statics_say_failure(diag, st);
    free(tt);
    free(w0);
    free(f);
    return st;
}

tsg_status tsg_prestress_design(const tsg_eqmat *e, const unsigned char *is_tie, const double *k,
                                const tsg_prestress_spec *spec, const tsg_statics_options *opt,
                                double *t, double *free_length, tsg_prestress_info *info,
                                char *message, size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_prestress_design_why(e, is_tie, k, spec, opt, t, free_length, info, &d);
    if (info && st != TSG_OK)
        info->member = d.member;
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}
