/* SPDX-License-Identifier: MIT */
/* The unloaded anti-prism from Yin's equations (thesis Section 3.4,
   eqs. 3.11-3.25, with docs/model.md errata 1-2), reduced to the root of one
   monotone function of one unknown and bracketed, so that the state is found
   whenever it exists and said not to exist only when it has been shown not
   to. */
#include <math.h>
#include <string.h>

#include "core/status_impl.h"
#include "tsg_model.h"
#include "tsg_solve.h"

/* With mu = kL (1 - L0 / L) / (2 sin(gamma/2)), the lateral ties' tension per
   unit length over 2 sin(gamma/2), eqs. 3.16-3.17 read

       mu R_B = kT (R_T - R_T0),    mu R_T = kB (R_B - R_B0),

   linear in the radii for a given mu.  On 0 <= mu < sqrt(kT kB) their
   solution (radii) has R_B >= R_B0 and R_T >= R_T0, increasing with mu:
   every tie is in tension (the lateral ones because L >= L0 there), which
   is the unloaded *tensegrity* prism, and eq. 3.22's H^2 decreases with mu.
   Eq. 3.18 then leaves the one equation phi(mu) = 0 (below), with phi
   strictly decreasing on the admissible interval [0, mu_H) (H^2 > 0): there
   is at most one root, and it exists if and only if phi(0) >= 0 and
   phi(mu_H) < 0. */
typedef struct {
    double kT, kB, kL, L0, RT0, RB0, Ls, sg2, cdiff;
} yin_params;

/* R_B, R_T at mu from eqs. 3.16-3.17 (mu^2 < kT kB). */
static void radii(const yin_params *p, double mu, double *RB, double *RT)
{
    const double den = p->kT * p->kB - mu * mu;
    *RB = p->kT * (mu * p->RT0 + p->kB * p->RB0) / den;
    *RT = p->kB * (mu * p->RB0 + p->kT * p->RT0) / den;
}

/* H^2 at mu: eq. 3.22. */
static double height2(const yin_params *p, double mu)
{
    double RB, RT;
    radii(p, mu, &RB, &RT);
    return p->Ls * p->Ls - RB * RB - RT * RT - 2 * RB * RT * p->sg2;
}

/* The lateral tie's length at mu, eq. 3.18. */
static double lateral(const yin_params *p, double mu)
{
    double RB, RT;
    radii(p, mu, &RB, &RT);
    return sqrt(p->Ls * p->Ls + 2 * RB * RT * p->cdiff);
}

/* phi(mu) = kL (1 - L0 / L(mu)) - 2 sin(gamma/2) mu: eq. 3.16 (with 3.17)
   divided by R_B, at the length L of eq. 3.18. */
static double phi(const yin_params *p, double mu)
{
    return p->kL * (1 - p->L0 / lateral(p, mu)) - 2 * p->sg2 * mu;
}

/* The root of the decreasing function f on [lo, hi] with f(lo) = flo > 0 >
   fhi = f(hi) (fhi may be -inf): regula falsi with Illinois' modification,
   bisecting where the secant leaves the bracket or is not finite, until
   the bracket holds two adjacent doubles (or f is exactly zero).  Returns
   the number of iterations, or -1 if max_iter were not enough. */
static int bracket_root(const yin_params *p, double (*f)(const yin_params *, double), double lo,
                        double flo, double hi, double fhi, int max_iter, double *root)
{
    int it, side = 0;
    for (it = 0; it < max_iter; it++) {
        double x = (lo * fhi - hi * flo) / (fhi - flo), fx;
        if (!(x > lo && x < hi))
            x = lo + 0.5 * (hi - lo);
        if (!(x > lo && x < hi)) { /* lo and hi are adjacent */
            *root = flo < -fhi ? lo : hi;
            return it;
        }
        fx = f(p, x);
        if (fx == 0) {
            *root = x;
            return it;
        }
        if (fx > 0) {
            lo = x, flo = fx;
            if (side == 1)
                fhi *= 0.5;
            side = 1;
        } else {
            hi = x, fhi = fx;
            if (side == -1)
                flo *= 0.5;
            side = -1;
        }
    }
    return -1;
}

/* The largest relative residual of eqs. 3.16-3.18 at (R_B, R_T, L), each
   equation against its largest term. */
static double yin_residual(const yin_params *p, double RB, double RT, double L)
{
    const double a = p->kL * (1 - p->L0 / L);
    double r1 = fabs(a * RB - 2 * p->kT * (RT - p->RT0) * p->sg2) /
                fmax(fabs(a * RB), 2 * p->kT * fmax(RT, p->RT0) * p->sg2);
    double r2 = fabs(a * RT - 2 * p->kB * (RB - p->RB0) * p->sg2) /
                fmax(fabs(a * RT), 2 * p->kB * fmax(RB, p->RB0) * p->sg2);
    double r3 = fabs(L - sqrt(p->Ls * p->Ls + 2 * RB * RT * p->cdiff)) / p->Ls;
    return fmax(r1 > 0 ? r1 : 0, fmax(r2 > 0 ? r2 : 0, r3));
}

tsg_status tsg_yin_explain(const tsg_prism *pr, const tsg_options *o, double *q, double yin[4],
                           char *msg, size_t msglen)
{
    const double n = pr ? (double)pr->n : 0;
    const double gamma = 2 * M_PI / n;        /* eq. 3.15 */
    const double alpha = M_PI / 2 - M_PI / n; /* eq. 3.19, erratum 2 */
    yin_params p;
    double mu_max, mu_h, mu, f0, fh, RB, RT, L, H2, H;
    size_t j;

    if (msg && msglen > 0)
        msg[0] = '\0';
    if (!pr || !o || !q || pr->n < 3)
        return TSG_EINVAL;
    p.kT = pr->k_top, p.kB = pr->k_bottom, p.kL = pr->k_lateral;
    p.L0 = pr->free_lateral, p.Ls = pr->strut_length;
    p.sg2 = sin(gamma / 2);
    p.RT0 = pr->free_top / (2 * p.sg2);    /* eq. 3.11 */
    p.RB0 = pr->free_bottom / (2 * p.sg2); /* eq. 3.12 */
    p.cdiff = cos(alpha + gamma) - cos(alpha);
    mu_max = sqrt(p.kT * p.kB);

    /* the admissible interval [0, mu_H): the tops above the floor */
    if (!(height2(&p, 0) > 0)) {
        tsg_say(msg, msglen,
                "no unloaded state with every tie in tension: the struts (length %.6g) are too "
                "short to span the top and bottom ties at their free lengths (eq. 3.22 gives "
                "H^2 = %.3g <= 0)",
                p.Ls, height2(&p, 0));
        return TSG_EDOMAIN;
    }
    if (bracket_root(&p, height2, 0, height2(&p, 0), mu_max, -HUGE_VAL, o->yin_max_iter, &mu_h) <
        0) {
        tsg_say(msg, msglen, "the bracket of eq. 3.22's H = 0 did not close in %d iterations",
                o->yin_max_iter);
        return TSG_ENOCONV;
    }
    /* phi decreases on [0, mu_H]: a root if and only if it changes sign */
    f0 = phi(&p, 0);
    fh = phi(&p, mu_h);
    if (f0 < 0) {
        tsg_say(msg, msglen,
                "no unloaded state with every tie in tension: the lateral ties' free length "
                "%.6g exceeds their length %.6g with the top and bottom ties at their free "
                "lengths, so they cannot be taut",
                p.L0, lateral(&p, 0));
        return TSG_EDOMAIN;
    }
    if (!(fh < 0)) {
        radii(&p, mu_h, &RB, &RT);
        tsg_say(msg, msglen,
                "no unloaded state with every tie in tension: the lateral ties (free length "
                "%.6g) are still taut when the ties have pulled the tops down to the floor "
                "(H = 0 at R_T = %.6g)",
                p.L0, RT);
        return TSG_EDOMAIN;
    }
    if (f0 == 0) {
        mu = 0;
    } else if (bracket_root(&p, phi, 0, f0, mu_h, fh, o->yin_max_iter, &mu) < 0) {
        tsg_say(msg, msglen, "the bracket of eqs. 3.16-3.18 did not close in %d iterations",
                o->yin_max_iter);
        return TSG_ENOCONV;
    }
    radii(&p, mu, &RB, &RT);
    L = lateral(&p, mu);
    H2 = height2(&p, mu); /* eq. 3.22 */
    if (!(RB > 0) || !(RT > 0) || !(H2 > 0)) {
        tsg_say(msg, msglen,
                "no unloaded state with every tie in tension: the prism degenerates (R_B = %.3g, "
                "R_T = %.3g)",
                RB, RT);
        return TSG_EDOMAIN;
    }
    if (!(yin_residual(&p, RB, RT, L) <= o->yin_tol)) {
        tsg_say(msg, msglen, "eqs. 3.16-3.18 hold only to %.3g relative at the root (yin_tol %.3g)",
                yin_residual(&p, RB, RT, L), o->yin_tol);
        return TSG_ENOCONV;
    }
    H = sqrt(H2);
    for (j = 0; j < pr->n; j++) {
        double top[3], *qj = q + TSG_QPS * j;
        double th = (double)j * gamma;
        qj[TSG_Q_A] = RB * cos(th); /* eq. 3.20 */
        qj[TSG_Q_B] = RB * sin(th);
        top[0] = RT * cos((double)(j + 1) * gamma + alpha); /* eq. 3.21, erratum 1 */
        top[1] = RT * sin((double)(j + 1) * gamma + alpha);
        top[2] = H;
        tsg_inverse_kinematics(qj[TSG_Q_A], qj[TSG_Q_B], top, &qj[TSG_Q_EPS],
                               &qj[TSG_Q_BETA]); /* eqs. 3.23-3.25 */
    }
    if (yin) {
        yin[0] = RB, yin[1] = RT, yin[2] = L, yin[3] = H;
    }
    return TSG_OK;
}

tsg_status tsg_yin(const tsg_prism *pr, const tsg_options *o, double *q, double yin[4])
{
    return tsg_yin_explain(pr, o, q, yin, NULL, 0);
}
