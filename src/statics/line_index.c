/* SPDX-License-Identifier: MIT */
/* A stability index from the ties' lines, after the quality index of
   parallel platforms (Lee, Duffy and Hunt 1998: |det J| of the legs'
   unitized Pluecker coordinates over its largest value in the workspace):
   for m lines, the singular values of the 6 x m line matrix; for the
   structure, those of the ties' elongation rates per unit motion of the
   struts, from the reciprocal products of the ties' lines with the twists
   of the struts' coordinates (docs/statics.md, A stability index from the
   tie lines). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "statics/inverse_impl.h"
#include "statics/statics_impl.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

/* info from the descending singular values s (ns of them) of an a x b
   matrix whose index is over its dim largest. */
static void summary(const double *s, size_t ns, size_t a, size_t b, size_t dim, double rank_eps,
                    tsg_line_index_info *info)
{
    size_t i;
    double logsum = 0;
    info->rank = ns ? tsg_svd_rank(s, ns, a, b, s[0], rank_eps, &info->rank_tol) : 0;
    info->sigma_max = ns ? s[0] : 0;
    info->sigma_min = ns >= dim && dim > 0 ? s[dim - 1] : 0;
    info->det = ns >= dim ? 1 : 0;
    for (i = 0; i < dim && i < ns; i++) {
        info->det *= s[i];
        logsum += log(s[i]);
    }
    info->det_root = ns >= dim && dim > 0 && info->sigma_min > 0 ? exp(logsum / (double)dim) : 0;
}

tsg_status tsg_line_index(size_t m, const double *lines, double length,
                          const tsg_inverse_options *opt, double *sv, tsg_line_index_info *info)
{
    tsg_inverse_options obuf;
    tsg_line_index_info ibuf;
    const size_t ns = m < 6 ? m : 6;
    double *J = NULL, *s = NULL;
    size_t k;
    size_t r;
    tsg_status st;
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    if (!(opt = tsg_inverse_opts(opt, &obuf, NULL)))
        return TSG_EINVAL;
    if (m == 0 || !lines || !(length > 0) || !isfinite(length))
        return TSG_EINVAL;
    J = malloc(6 * m * sizeof *J);
    s = malloc(ns * sizeof *s);
    if (!J || !s) {
        st = TSG_ENOMEM;
        goto out;
    }
    for (k = 0; k < m; k++) {
        const double *l = lines + 6 * k;
        double n = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
        if (!(n > 0) || !isfinite(n)) {
            st = TSG_EINVAL;
            goto out;
        }
        for (r = 0; r < 6; r++) {
            if (!isfinite(l[r])) {
                st = TSG_EINVAL;
                goto out;
            }
            /* unitized, the moment over the reference length */
            J[r + 6 * k] = l[r] / (r < 3 ? n : n * length);
        }
    }
    if ((st = tsg_lapack_svd('N', 6, m, J, s, NULL, NULL)) != TSG_OK)
        goto out;
    info->nlines = m;
    info->dim = 6;
    summary(s, ns, 6, m, 6, opt->rank_eps, info);
    if (sv)
        memcpy(sv, s, ns * sizeof *sv);
out:
    free(J);
    free(s);
    return st;
}

/* The reciprocal product of the line l = (s; s0) with the twist t =
   (omega; v0): s . v0 + s0 . omega, the rate at which the twist moves any
   point of the line along it (eqs. 2.14-2.22). */
static double reciprocal(const double l[6], const double t[6])
{
    return l[0] * t[3] + l[1] * t[4] + l[2] * t[5] + l[3] * t[0] + l[4] * t[1] + l[5] * t[2];
}

static tsg_status tsg_tie_line_index_why(const tsg_model *m, const double *q,
                                         const tsg_inverse_options *opt, double *sv,
                                         tsg_line_index_info *info, tsg_inverse_why *diag)
{
    tsg_inverse_options obuf;
    tsg_line_index_info ibuf;
    const size_t nq = m ? TSG_QPS * m->n : 0;
    size_t nf = 0, nr = 0, rr = 0, nl = 0, k, ns, i, a, b, c, j;
    size_t *idx = NULL;
    long *pos = NULL;
    unsigned rigid;
    double *lvz = NULL, *T = NULL, *G = NULL, *Tq = NULL, *U = NULL, *X = NULL, *C = NULL;
    double *Ch = NULL, *s = NULL, *E = NULL, *A = NULL, (*tw)[4][6] = NULL, lmax, vt[9];
    tsg_status st;
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    tsg_inverse_say(diag, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!m) {
        tsg_inverse_say(diag, "no model (NULL)", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, diag)))
        return TSG_EINVAL;
    if ((st = tsg_inverse_check_state(m, q, NULL, diag)) != TSG_OK)
        return st;
    if (m->nties == 0) {
        tsg_inverse_say(diag, "the structure has no tie: no line to index", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    lmax = tsg_model_longest(m);
    st = TSG_ENOMEM;
    idx = malloc(nq * sizeof *idx);
    pos = malloc(nq * sizeof *pos);
    lvz = calloc(TSG_LV * m->n, sizeof *lvz);
    E = malloc(3 * m->n * sizeof *E);
    A = malloc(3 * m->n * sizeof *A);
    tw = malloc(m->n * sizeof *tw);
    if (!idx || !pos || !lvz || !E || !A || !tw)
        goto out;
    nf = tsg_model_active(m, NULL, 0, NULL, idx);
    for (i = 0; i < nq; i++)
        pos[i] = -1;
    for (i = 0; i < nf; i++)
        pos[idx[i]] = (long)i;
    /* the rigid motions the supports allow (at zero load Pi's test is the
       kinematic one) */
    rigid = tsg_rigid_modes(m, lvz, 0);
    for (i = 0; i < 3; i++)
        nr += (rigid >> i) & 1u;
    G = calloc(tsg_inverse_room(nf * nf), sizeof *G);
    T = malloc(tsg_inverse_room(nq * nr) * sizeof *T);
    Tq = malloc(tsg_inverse_room(nf * nr) * sizeof *Tq);
    U = malloc(tsg_inverse_room(nf * nf) * sizeof *U);
    X = malloc(tsg_inverse_room(nf * nf) * sizeof *X);
    C = calloc(tsg_inverse_room(m->nties * nf), sizeof *C);
    if (!G || !T || !Tq || !U || !X || !C)
        goto out;
    tsg_model_points(m, q, E, A);
    for (j = 0; j < m->n; j++)
        tsg_inverse_twists(m, q, j, tw[j]);
    /* C: dw_i/dq_c from the tie's line and the twists of its ends'
       struts, for the ties that have stiffness at q: every spring, and the
       cables that are taut (a slack cable holds nothing) */
    for (i = 0; i < m->nties; i++) {
        const tsg_tie *t = &m->ties[i];
        const double *p1 = (t->end1 == TSG_TOP ? A : E) + 3 * t->strut1;
        const double *p2 = (t->end2 == TSG_TOP ? A : E) + 3 * t->strut2;
        double line[6], *row = C + nl * nf;
        if (tsg_plucker(p1, p2, line) != TSG_OK) {
            tsg_inverse_say(diag, "a tie has zero length at the configuration", i, TSG_INVERSE_NONE,
                            0);
            st = TSG_EDOMAIN;
            goto out;
        }
        if (t->kind == TSG_TIE_CABLE &&
            !(hypot(hypot(p2[0] - p1[0], p2[1] - p1[1]), p2[2] - p1[2]) > t->free_length))
            continue;
        for (c = 0; c < TSG_QPS; c++) {
            long p2c = pos[TSG_QPS * t->strut2 + c], p1c = pos[TSG_QPS * t->strut1 + c];
            if (p2c >= 0)
                row[p2c] += reciprocal(line, tw[t->strut2][c]);
            if (p1c >= 0)
                row[p1c] -= reciprocal(line, tw[t->strut1][c]);
        }
        nl++;
    }
    /* the metric of the displacements of every base and top over lmax^2,
       block diagonal by strut, and its Cholesky factor L (lower, in G) */
    for (a = 0; a < nf; a++)
        for (b = 0; b < nf; b++) {
            size_t ja = idx[a] / TSG_QPS, jb = idx[b] / TSG_QPS, e;
            double sum = 0;
            if (ja != jb)
                continue;
            for (e = 0; e < 2; e++) {
                const double *P = (e ? A : E) + 3 * ja;
                double va[3], vb[3];
                tsg_inverse_twist_velocity(tw[ja][idx[a] % TSG_QPS], P, va);
                tsg_inverse_twist_velocity(tw[ja][idx[b] % TSG_QPS], P, vb);
                sum += va[0] * vb[0] + va[1] * vb[1] + va[2] * vb[2];
            }
            G[a * nf + b] = sum / (lmax * lmax);
        }
    for (a = 0; a < nf; a++) {
        for (b = 0; b <= a; b++) {
            double sum = G[a * nf + b];
            for (c = 0; c < b; c++)
                sum -= G[a * nf + c] * G[b * nf + c];
            if (a == b) {
                /* a coordinate that moves nothing the others do not */
                if (!(sum > opt->rank_eps * DBL_EPSILON * G[a * nf + a])) {
                    tsg_inverse_say(diag,
                                    "a strut's coordinates move nothing along one of "
                                    "them (the pole of its angles, cos beta = 0)",
                                    TSG_INVERSE_NONE, idx[a] / TSG_QPS, sum);
                    st = TSG_EDOMAIN;
                    goto out;
                }
                G[a * nf + a] = sqrt(sum);
            } else {
                G[a * nf + b] = sum / G[b * nf + b];
            }
        }
        for (b = a + 1; b < nf; b++)
            G[a * nf + b] = 0;
    }
    /* the rigid motions in the metric's coordinates, L^T T, and an
       orthonormal basis of their complement: U's columns rr.. */
    if (nr > 0) {
        double *Tfull = T;
        tsg_rigid_tangents(m, q, rigid, Tfull);
        for (a = 0; a < nf; a++)
            for (c = 0; c < nr; c++) {
                double sum = 0;
                for (b = a; b < nf; b++)
                    sum += G[b * nf + a] * Tfull[idx[b] * nr + c];
                Tq[a + nf * c] = sum;
            }
        s = malloc(nr * sizeof *s);
        if (!s)
            goto out;
        if ((st = tsg_lapack_svd('A', nf, nr, Tq, s, U, vt)) != TSG_OK)
            goto out;
        rr = tsg_svd_rank(s, nf < nr ? nf : nr, nf, nr, s[0], opt->rank_eps, NULL);
        free(s);
        s = NULL;
    } else {
        for (a = 0; a < nf; a++)
            for (b = 0; b < nf; b++)
                U[a + nf * b] = a == b;
    }
    k = nf - rr;
    if (k == 0) {
        tsg_inverse_say(diag,
                        "the structure has no motion to index (every coordinate fixed "
                        "or rigid)",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        st = TSG_EINVAL;
        goto out;
    }
    /* X = L^-T Z (back substitution on L^T, upper triangular), column by
       column of Z */
    for (c = 0; c < k; c++)
        for (a = nf; a-- > 0;) {
            double sum = U[a + nf * (rr + c)];
            for (b = a + 1; b < nf; b++)
                sum -= G[b * nf + a] * X[b + nf * c];
            X[a + nf * c] = sum / G[a * nf + a];
        }
    /* C_hat = C X / lmax, nl x k column-major */
    info->nlines = nl;
    info->dim = k;
    info->nrigid = rr;
    ns = nl < k ? nl : k;
    Ch = malloc(tsg_inverse_room(nl * k) * sizeof *Ch);
    s = malloc(tsg_inverse_room(ns) * sizeof *s);
    if (!Ch || !s) {
        st = TSG_ENOMEM;
        goto out;
    }
    for (i = 0; i < nl; i++)
        for (c = 0; c < k; c++) {
            double sum = 0;
            for (a = 0; a < nf; a++)
                sum += C[i * nf + a] * X[a + nf * c];
            Ch[i + nl * c] = sum / lmax;
        }
    if (nl > 0 && (st = tsg_lapack_svd('N', nl, k, Ch, s, NULL, NULL)) != TSG_OK)
        goto out;
    summary(s, ns, nl, k, k, opt->rank_eps, info);
    if (sv)
        memcpy(sv, s, ns * sizeof *sv);
    st = TSG_OK;
out:
    tsg_inverse_say_failure(diag, st);
    free(idx);
    free(pos);
    free(lvz);
    free(E);
    free(A);
    free(tw);
    free(T);
    free(G);
    free(Tq);
    free(U);
    free(X);
    free(C);
    free(Ch);
    free(s);
    return st;
}

tsg_status tsg_tie_line_index(const tsg_model *m, const double *q, const tsg_inverse_options *opt,
                              double *sv, tsg_line_index_info *info, char *message, size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "tie";
    st = tsg_tie_line_index_why(m, q, opt, sv, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}
