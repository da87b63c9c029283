/* SPDX-License-Identifier: MIT */
/* Equilibrium matrix analysis of a pin-jointed framework (Pellegrino and
   Calladine 1986; Pellegrino 1993): the equilibrium matrix A, its rank by
   SVD, the self-stress states (null space of A), the rigid motions left by
   the supports, the mechanisms (null space of A^T less the rigid motions)
   and Maxwell's rule as extended by Calladine (1978); and the module's
   shared helpers (src/statics/statics_impl.h). */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "statics/statics_impl.h"

struct tsg_eqmat {
    tsg_framework fw;     /* points at the copies below */
    double *xyz;          /* 3 j */
    size_t *ends;         /* 2 b */
    unsigned char *fixed; /* 3 j */
    tsg_eqmat_counts c;
    double *A;          /* nfree x b, row-major */
    size_t *rows;       /* nfree */
    double *len;        /* b */
    double *sv;         /* min(nfree, b) */
    double *selfstress; /* s x b */
    double *mech;       /* m x 3j */
    double *rigid;      /* r x 3j */
};

void tsg_statics_options_default(tsg_statics_options *o)
{
    if (!o)
        return;
    o->rank_eps = 10;
    o->eig_eps = 100;
    o->balance_rtol = 1e-10;
    o->dense_max = 64;
}

/* ------------------------------------------------------------------ */
/* Helpers shared by the module                                        */

void tsg_statics_say(tsg_statics_why *d, const char *what, size_t member, size_t node, double value)
{
    if (!d)
        return;
    d->what = what;
    d->member = member;
    d->node = node;
    d->value = value;
}

void tsg_statics_say_failure(tsg_statics_why *d, tsg_status st)
{
    if (st == TSG_ENOMEM)
        tsg_statics_say(d, "out of memory", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    else if (st == TSG_ENOCONV)
        tsg_statics_say(d, "LAPACK's SVD or eigenvalue iteration did not converge",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
}

void tsg_statics_line(char *message, size_t msglen, tsg_status st, const char *what,
                      const char *name1, size_t i1, const char *name2, size_t i2, double value)
{
    char parts[160] = "";
    size_t at;
    if (!message || msglen == 0)
        return;
    if (st == TSG_OK) {
        message[0] = '\0';
        return;
    }
    if (i1 != TSG_STATICS_NONE)
        snprintf(parts, sizeof parts, "%s %zu", name1, i1 + 1);
    at = strlen(parts);
    if (i2 != TSG_STATICS_NONE)
        snprintf(parts + at, sizeof parts - at, "%s%s %zu", at ? ", " : "", name2, i2 + 1);
    at = strlen(parts);
    if (!isnan(value))
        snprintf(parts + at, sizeof parts - at, "%s%.6g", at ? ", " : "", value);
    snprintf(message, msglen, "%s%s%s%s", what && what[0] ? what : tsg_strerror(st),
             parts[0] ? " (" : "", parts, parts[0] ? ")" : "");
}

void tsg_statics_tell(const tsg_statics_why *d, tsg_status st, char *message, size_t msglen)
{
    tsg_statics_line(message, msglen, st, d->what, "member", d->member, "node", d->node, d->value);
}

tsg_status tsg_statics_check_members(size_t nnodes, size_t nmembers, const size_t *ends,
                                     tsg_statics_why *d)
{
    size_t k;
    if (nmembers > 0 && !ends) {
        tsg_statics_say(d, "no member ends given (ends is NULL)", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    if (nmembers > SIZE_MAX / 6) {
        tsg_statics_say(d, "too many members", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    for (k = 0; k < nmembers; k++) {
        size_t i = ends[2 * k], j = ends[2 * k + 1];
        if (i >= nnodes || j >= nnodes) {
            tsg_statics_say(d, "member end is not a node (index out of range)", k,
                            i >= nnodes ? i : j, NAN);
            return TSG_EINVAL;
        }
        if (i == j) {
            tsg_statics_say(d, "member joins a node to itself", k, i, NAN);
            return TSG_EINVAL;
        }
    }
    return TSG_OK;
}

const tsg_statics_options *tsg_statics_opts(const tsg_statics_options *opt,
                                            tsg_statics_options *buf, tsg_statics_why *d)
{
    if (!opt) {
        tsg_statics_options_default(buf);
        return buf;
    }
    if (!(opt->rank_eps >= 0) || !isfinite(opt->rank_eps)) {
        tsg_statics_say(d, "options: rank_eps must be a finite number >= 0", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, opt->rank_eps);
        return NULL;
    }
    if (!(opt->eig_eps >= 0) || !isfinite(opt->eig_eps)) {
        tsg_statics_say(d, "options: eig_eps must be a finite number >= 0", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, opt->eig_eps);
        return NULL;
    }
    if (!(opt->balance_rtol > 0) || !isfinite(opt->balance_rtol)) {
        tsg_statics_say(d, "options: balance_rtol must be a finite number > 0", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, opt->balance_rtol);
        return NULL;
    }
    return opt;
}

double tsg_statics_balance(size_t nnodes, const double *xyz, size_t nmembers, const size_t *ends,
                           const double *t, const unsigned char *fixed, double *f)
{
    double tmax = 0, worst = 0;
    size_t k, c;
    memset(f, 0, 3 * nnodes * sizeof *f);
    for (k = 0; k < nmembers; k++) {
        const double *pi = xyz + 3 * ends[2 * k], *pj = xyz + 3 * ends[2 * k + 1];
        double d[3] = { pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2] };
        double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        tmax = fmax(tmax, fabs(t[k]));
        if (L > 0)
            for (c = 0; c < 3; c++) {
                double g = t[k] * d[c] / L;
                f[3 * ends[2 * k + 1] + c] += g; /* +u at node j */
                f[3 * ends[2 * k] + c] -= g;     /* -u at node i */
            }
    }
    for (c = 0; c < 3 * nnodes; c++)
        if (!fixed || !fixed[c])
            worst = fmax(worst, fabs(f[c]));
    return tmax > 0 ? worst / tmax : worst;
}

void tsg_statics_omega(size_t nnodes, size_t nmembers, const size_t *ends, const double *q,
                       double *w)
{
    size_t k;
    memset(w, 0, nnodes * nnodes * sizeof *w);
    for (k = 0; k < nmembers; k++) {
        size_t i = ends[2 * k], j = ends[2 * k + 1];
        w[i + nnodes * i] += q[k];
        w[j + nnodes * j] += q[k];
        w[i + nnodes * j] -= q[k];
        w[j + nnodes * i] -= q[k];
    }
}

void tsg_statics_sign(double *v, size_t n)
{
    size_t i, at = 0;
    for (i = 1; i < n; i++)
        if (fabs(v[i]) > fabs(v[at]))
            at = i;
    if (n > 0 && v[at] < 0)
        for (i = 0; i < n; i++)
            v[i] = -v[i];
}

/* ------------------------------------------------------------------ */
/* The analysis                                                        */

void tsg_eqmat_free(tsg_eqmat *e)
{
    if (!e)
        return;
    free(e->xyz);
    free(e->ends);
    free(e->fixed);
    free(e->A);
    free(e->rows);
    free(e->len);
    free(e->sv);
    free(e->selfstress);
    free(e->mech);
    free(e->rigid);
    free(e);
}

/* Copies the framework into e and checks it. */
static tsg_status copy_framework(tsg_eqmat *e, const tsg_framework *fw, tsg_statics_why *d)
{
    const size_t N = fw->nnodes, b = fw->nmembers;
    size_t i, k;
    tsg_status st;
    if (N == 0) {
        tsg_statics_say(d, "no nodes", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!fw->xyz) {
        tsg_statics_say(d, "no coordinates given (xyz is NULL)", TSG_STATICS_NONE, TSG_STATICS_NONE,
                        NAN);
        return TSG_EINVAL;
    }
    if (N > SIZE_MAX / 24) {
        tsg_statics_say(d, "too many nodes", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    st = tsg_statics_check_members(N, b, fw->ends, d);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < 3 * N; i++)
        if (!isfinite(fw->xyz[i])) {
            tsg_statics_say(d, "node coordinate is not a finite number", TSG_STATICS_NONE, i / 3,
                            fw->xyz[i]);
            return TSG_EINVAL;
        }
    e->xyz = malloc(3 * N * sizeof *e->xyz);
    e->ends = malloc((b ? 2 * b : 1) * sizeof *e->ends);
    e->fixed = calloc(3 * N, 1);
    e->len = malloc((b ? b : 1) * sizeof *e->len);
    if (!e->xyz || !e->ends || !e->fixed || !e->len)
        return TSG_ENOMEM;
    memcpy(e->xyz, fw->xyz, 3 * N * sizeof *e->xyz);
    if (b)
        memcpy(e->ends, fw->ends, 2 * b * sizeof *e->ends);
    for (i = 0; fw->fixed && i < 3 * N; i++)
        e->fixed[i] = fw->fixed[i] != 0;
    for (k = 0; k < b; k++) {
        const double *pi = e->xyz + 3 * e->ends[2 * k], *pj = e->xyz + 3 * e->ends[2 * k + 1];
        double d0 = pj[0] - pi[0], d1 = pj[1] - pi[1], d2 = pj[2] - pi[2];
        e->len[k] = sqrt(d0 * d0 + d1 * d1 + d2 * d2);
        if (!(e->len[k] > 0) || !isfinite(e->len[k])) {
            tsg_statics_say(d, "member of zero length (its nodes coincide)", k, e->ends[2 * k],
                            e->len[k]);
            return TSG_EINVAL;
        }
    }
    e->fw.nnodes = N;
    e->fw.xyz = e->xyz;
    e->fw.nmembers = b;
    e->fw.ends = e->ends;
    e->fw.fixed = e->fixed;
    return TSG_OK;
}

/* A (nfree x b, row-major) and the rows' components. */
static tsg_status build_matrix(tsg_eqmat *e)
{
    const size_t N = e->fw.nnodes, b = e->fw.nmembers;
    size_t i, k, nf = 0, *rowof = malloc(3 * N * sizeof *rowof);
    if (!rowof)
        return TSG_ENOMEM;
    for (i = 0; i < 3 * N; i++)
        rowof[i] = e->fixed[i] ? TSG_STATICS_NONE : nf++;
    e->c.nfree = nf;
    e->c.nsupported = 3 * N - nf;
    e->rows = malloc((nf ? nf : 1) * sizeof *e->rows);
    if (!(nf && b > SIZE_MAX / sizeof(double) / nf))
        e->A = calloc(nf * b > 0 ? nf * b : 1, sizeof *e->A);
    if (!e->rows || !e->A) {
        free(rowof);
        return TSG_ENOMEM;
    }
    for (i = 0; i < 3 * N; i++)
        if (rowof[i] != TSG_STATICS_NONE)
            e->rows[rowof[i]] = i;
    for (k = 0; k < b; k++) {
        size_t ni = e->ends[2 * k], nj = e->ends[2 * k + 1], c;
        for (c = 0; c < 3; c++) {
            double u = (e->xyz[3 * nj + c] - e->xyz[3 * ni + c]) / e->len[k];
            if (rowof[3 * nj + c] != TSG_STATICS_NONE)
                e->A[rowof[3 * nj + c] * b + k] += u;
            if (rowof[3 * ni + c] != TSG_STATICS_NONE)
                e->A[rowof[3 * ni + c] * b + k] -= u;
        }
    }
    free(rowof);
    return TSG_OK;
}

/* The SVD of A: singular values, rank, the self-stress basis, and the null
   space of A^T (nfree x k0, column-major, into *w0).  The row-major A is
   the column-major b x nfree matrix A^T; tsg_lapack_nullspaces wants at
   least as many rows as columns, so it gets A^T when b >= nfree and a
   transposed copy, A, otherwise; its left and right null spaces are then
   null(A) and null(A^T), or the other way round. */
static tsg_status decompose(tsg_eqmat *e, const tsg_statics_options *o, double **w0_out,
                            size_t *k0_out)
{
    const size_t b = e->fw.nmembers, nf = e->c.nfree, kmin = b < nf ? b : nf;
    size_t rank = 0, s, k0, i, r;
    double *a = NULL, *left = NULL, *right = NULL, *w0 = NULL, *ns = NULL;
    tsg_status st = TSG_ENOMEM;
    e->sv = malloc((kmin ? kmin : 1) * sizeof *e->sv);
    if (!e->sv)
        return TSG_ENOMEM;
    e->c.sigma_max = 0;
    e->c.rank_tol = 0;
    if (kmin > 0) {
        a = malloc(b * nf * sizeof *a);
        if (!a)
            goto out;
        if (b >= nf)
            memcpy(a, e->A, b * nf * sizeof *a);
        else
            for (r = 0; r < nf; r++)
                for (i = 0; i < b; i++)
                    a[r + nf * i] = e->A[r * b + i];
        st = b >= nf ? tsg_lapack_nullspaces(b, nf, a, o->rank_eps, e->sv, &rank, &e->c.rank_tol,
                                             &left, &right)
                     : tsg_lapack_nullspaces(nf, b, a, o->rank_eps, e->sv, &rank, &e->c.rank_tol,
                                             &left, &right);
        if (st != TSG_OK)
            goto out;
        e->c.sigma_max = e->sv[0];
        ns = b >= nf ? left : right; /* null(A): b x s */
        w0 = b >= nf ? right : left; /* null(A^T): nf x k0 */
    }
    e->c.rank = rank;
    e->c.sigma_min_nonzero = rank > 0 ? e->sv[rank - 1] : NAN;
    e->c.sigma_max_zero = rank < kmin ? e->sv[rank] : 0;
    s = b - rank;
    k0 = nf - rank;
    e->c.nselfstress = s;
    st = TSG_ENOMEM;
    e->selfstress = s ? malloc(s * b * sizeof *e->selfstress) : NULL;
    if (s && !e->selfstress)
        goto out;
    if (kmin == 0) { /* A has no row or no column */
        free(w0);
        w0 = malloc((k0 ? k0 * nf : 1) * sizeof *w0);
        if (!w0)
            goto out;
        for (i = 0; i < k0; i++) /* no member: every velocity */
            for (r = 0; r < nf; r++)
                w0[r + nf * i] = r == i;
    }
    for (i = 0; i < s; i++) {
        double *t = e->selfstress + i * b;
        if (kmin > 0)
            memcpy(t, ns + i * b, b * sizeof *t);
        else { /* no free component: every force is a self-stress */
            memset(t, 0, b * sizeof *t);
            t[i] = 1;
        }
        tsg_statics_sign(t, b);
    }
    *w0_out = w0;
    *k0_out = k0;
    w0 = NULL;
    st = TSG_OK;
out:
    free(a);
    free(ns);
    free(w0);
    return st;
}

/* The rigid motions that move no supported component: the span of the six
   generators (translations, rotations about the centroid scaled by the RMS
   radius, so that the columns are dimensionless and of comparable size)
   restricted to the null space of their supported rows.  *q_out receives
   an orthonormal basis on the free rows (nfree x r, column-major). */
static tsg_status rigid_motions(tsg_eqmat *e, const tsg_statics_options *o, double **q_out,
                                size_t *r_out)
{
    const size_t N = e->fw.nnodes, n3 = 3 * N, nf = e->c.nfree, nc = e->c.nsupported;
    double cen[3] = { 0, 0, 0 }, ell = 0, smaxR, sv6[6];
    double *R = malloc(n3 * 6 * sizeof *R), *Rc = NULL, *Z = NULL, *RZ = NULL, *U = NULL;
    double *sv = NULL, VT6[36];
    size_t i, c, col, nz, rc, r = 0, kz;
    tsg_status st = TSG_ENOMEM;
    *q_out = NULL;
    *r_out = 0;
    if (!R)
        return TSG_ENOMEM;
    for (i = 0; i < N; i++)
        for (c = 0; c < 3; c++)
            cen[c] += e->xyz[3 * i + c] / (double)N;
    for (i = 0; i < N; i++)
        for (c = 0; c < 3; c++)
            ell += (e->xyz[3 * i + c] - cen[c]) * (e->xyz[3 * i + c] - cen[c]) / (double)N;
    ell = ell > 0 ? sqrt(ell) : 1;
    for (i = 0; i < N; i++) {
        double p[3], s = 1 / sqrt((double)N);
        for (c = 0; c < 3; c++)
            p[c] = (e->xyz[3 * i + c] - cen[c]) / ell;
        for (col = 0; col < 6; col++)
            for (c = 0; c < 3; c++)
                R[3 * i + c + n3 * col] = 0;
        for (c = 0; c < 3; c++)
            R[3 * i + c + n3 * c] = s;
        /* e_x x p = (0, -pz, py), e_y x p = (pz, 0, -px), e_z x p = (-py, px, 0) */
        R[3 * i + 1 + n3 * 3] = -p[2] * s, R[3 * i + 2 + n3 * 3] = p[1] * s;
        R[3 * i + 0 + n3 * 4] = p[2] * s, R[3 * i + 2 + n3 * 4] = -p[0] * s;
        R[3 * i + 0 + n3 * 5] = -p[1] * s, R[3 * i + 1 + n3 * 5] = p[0] * s;
    }
    /* the scale: the largest singular value of R */
    {
        double *Rt = malloc(n3 * 6 * sizeof *Rt);
        if (!Rt)
            goto out;
        memcpy(Rt, R, n3 * 6 * sizeof *Rt);
        st = tsg_lapack_svd('N', n3, 6, Rt, sv6, NULL, NULL);
        free(Rt);
        if (st != TSG_OK)
            goto out;
        smaxR = sv6[0];
    }
    st = TSG_ENOMEM;
    /* Z: the null space of the supported rows (6 x nz, column-major) */
    Z = malloc(36 * sizeof *Z);
    if (!Z)
        goto out;
    if (nc > 0) {
        double svc[6];
        size_t row = 0, kc = nc < 6 ? nc : 6;
        /* all of VT (6 x 6) is wanted: the thin SVD gives it when nc >= 6 */
        const char job = nc >= 6 ? 'S' : 'A';
        Rc = malloc(nc * 6 * sizeof *Rc);
        U = malloc(nc * kc * sizeof *U);
        if (!Rc || !U)
            goto out;
        for (i = 0; i < n3; i++)
            if (e->fixed[i]) {
                for (col = 0; col < 6; col++)
                    Rc[row + nc * col] = R[i + n3 * col];
                row++;
            }
        st = tsg_lapack_svd(job, nc, 6, Rc, svc, U, VT6);
        if (st != TSG_OK)
            goto out;
        rc = tsg_svd_rank(svc, kc, n3, 6, smaxR, o->rank_eps, NULL);
        nz = 6 - rc;
        for (i = 0; i < nz; i++)
            for (col = 0; col < 6; col++)
                Z[col + 6 * i] = VT6[(rc + i) + 6 * col];
        free(U);
        U = NULL;
    } else {
        nz = 6;
        for (i = 0; i < 36; i++)
            Z[i] = (i % 7) == 0;
    }
    st = TSG_ENOMEM;
    kz = nz < nf ? nz : nf;
    if (kz == 0) {
        st = TSG_OK;
        goto out;
    }
    /* R Z on the free rows, and its orthonormal range */
    RZ = calloc(nf * nz, sizeof *RZ);
    U = malloc(nf * kz * sizeof *U);
    sv = malloc(kz * sizeof *sv);
    if (!RZ || !U || !sv)
        goto out;
    for (i = 0; i < nf; i++)
        for (c = 0; c < nz; c++)
            for (col = 0; col < 6; col++)
                RZ[i + nf * c] += R[e->rows[i] + n3 * col] * Z[col + 6 * c];
    {
        double *vt = malloc(kz * nz * sizeof *vt);
        if (!vt)
            goto out;
        st = tsg_lapack_svd('S', nf, nz, RZ, sv, U, vt);
        free(vt);
        if (st != TSG_OK)
            goto out;
    }
    r = tsg_svd_rank(sv, kz, n3, 6, smaxR, o->rank_eps, NULL);
    *q_out = U;
    *r_out = r;
    U = NULL;
    st = TSG_OK;
out:
    free(R);
    free(Rc);
    free(Z);
    free(RZ);
    free(U);
    free(sv);
    return st;
}

/* A full-length (3 j) vector from one on the free rows. */
static void expand(const tsg_eqmat *e, const double *vf, double *v)
{
    size_t i;
    memset(v, 0, 3 * e->fw.nnodes * sizeof *v);
    for (i = 0; i < e->c.nfree; i++)
        v[e->rows[i]] = vf[i];
}

/* The mechanisms: the complement, within null(A^T) (w0, nfree x k0), of
   the rigid motions qr (nfree x r).  With C = W0^T Qr (k0 x r), the left
   singular vectors of C beyond its first r span the part of null(A^T)
   orthogonal to the rigid motions. */
static tsg_status mechanisms(tsg_eqmat *e, const tsg_statics_options *o, const double *w0,
                             size_t k0, const double *qr, size_t r)
{
    const size_t nf = e->c.nfree, n3 = 3 * e->fw.nnodes;
    size_t m, i, j, l;
    double *C = NULL, *U = NULL, *vt = NULL, *sv = NULL, *mf = NULL;
    tsg_status st = TSG_ENOMEM;
    (void)o;
    if (r > k0)
        return TSG_ESINGULAR;
    m = k0 - r;
    e->c.nmechanisms = m;
    if (m == 0)
        return TSG_OK;
    e->mech = malloc(m * n3 * sizeof *e->mech);
    mf = malloc(nf * sizeof *mf);
    if (!e->mech || !mf)
        goto out;
    if (r == 0) {
        for (i = 0; i < m; i++)
            expand(e, w0 + nf * i, e->mech + i * n3);
    } else {
        C = calloc(k0 * r, sizeof *C);
        U = malloc(k0 * k0 * sizeof *U);
        vt = malloc(r * r * sizeof *vt);
        sv = malloc(r * sizeof *sv);
        if (!C || !U || !vt || !sv)
            goto out;
        for (i = 0; i < k0; i++)
            for (j = 0; j < r; j++)
                for (l = 0; l < nf; l++)
                    C[i + k0 * j] += w0[l + nf * i] * qr[l + nf * j];
        st = tsg_lapack_svd('A', k0, r, C, sv, U, vt);
        if (st != TSG_OK)
            goto out;
        for (i = 0; i < m; i++) {
            const double *y = U + k0 * (r + i);
            for (l = 0; l < nf; l++) {
                double v = 0;
                for (j = 0; j < k0; j++)
                    v += w0[l + nf * j] * y[j];
                mf[l] = v;
            }
            expand(e, mf, e->mech + i * n3);
        }
    }
    for (i = 0; i < m; i++)
        tsg_statics_sign(e->mech + i * n3, n3);
    st = TSG_OK;
out:
    free(C);
    free(U);
    free(vt);
    free(sv);
    free(mf);
    return st;
}

/* The largest elongation rate |u_k . (v_j - v_i)| of the rigid motions. */
static double rigid_residual(const tsg_eqmat *e)
{
    const size_t n3 = 3 * e->fw.nnodes;
    double worst = 0;
    size_t a, k, c;
    for (a = 0; a < e->c.nrigid; a++) {
        const double *v = e->rigid + a * n3;
        for (k = 0; k < e->fw.nmembers; k++) {
            size_t i = e->ends[2 * k], j = e->ends[2 * k + 1];
            double rate = 0;
            for (c = 0; c < 3; c++)
                rate += (e->xyz[3 * j + c] - e->xyz[3 * i + c]) / e->len[k] *
                        (v[3 * j + c] - v[3 * i + c]);
            worst = fmax(worst, fabs(rate));
        }
    }
    return worst;
}

static tsg_status tsg_eqmat_analyse_why(const tsg_framework *fw, const tsg_statics_options *opt,
                                        tsg_eqmat **out, tsg_statics_why *diag)
{
    tsg_statics_options buf;
    const tsg_statics_options *o;
    tsg_eqmat *e;
    double *w0 = NULL, *qr = NULL;
    size_t k0 = 0, r = 0, i;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    if (!fw) {
        tsg_statics_say(diag, "no framework given", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    e = calloc(1, sizeof *e);
    if (!e)
        return TSG_ENOMEM;
    e->c.nnodes = fw->nnodes;
    e->c.nmembers = fw->nmembers;
    st = copy_framework(e, fw, diag);
    if (st == TSG_OK)
        st = build_matrix(e);
    if (st == TSG_OK)
        st = decompose(e, o, &w0, &k0);
    if (st == TSG_OK)
        st = rigid_motions(e, o, &qr, &r);
    if (st == TSG_OK) {
        const size_t n3 = 3 * fw->nnodes;
        e->c.nrigid = r;
        e->rigid = r ? malloc(r * n3 * sizeof *e->rigid) : NULL;
        if (r && !e->rigid)
            st = TSG_ENOMEM;
        for (i = 0; st == TSG_OK && i < r; i++) {
            expand(e, qr + e->c.nfree * i, e->rigid + i * n3);
            tsg_statics_sign(e->rigid + i * n3, n3);
        }
    }
    if (st == TSG_OK) {
        st = mechanisms(e, o, w0, k0, qr, r);
        if (st == TSG_ESINGULAR)
            tsg_statics_say(diag,
                            "the rank of A leaves fewer null vectors of A^T than there "
                            "are rigid motions (a rank decision within rank_eps of changing)",
                            TSG_STATICS_NONE, TSG_STATICS_NONE, (double)k0);
    }
    free(w0);
    free(qr);
    if (st != TSG_OK) {
        tsg_statics_say_failure(diag, st);
        tsg_eqmat_free(e);
        return st;
    }
    e->c.maxwell =
        (long)fw->nmembers - 3 * (long)fw->nnodes + (long)e->c.nsupported + (long)e->c.nrigid;
    e->c.rigid_residual = rigid_residual(e);
    *out = e;
    return TSG_OK;
}

tsg_status tsg_eqmat_analyse(const tsg_framework *fw, const tsg_statics_options *opt,
                             tsg_eqmat **out, char *message, size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_eqmat_analyse_why(fw, opt, out, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}

const tsg_eqmat_counts *tsg_eqmat_summary(const tsg_eqmat *e)
{
    return e ? &e->c : NULL;
}

const tsg_framework *tsg_eqmat_framework(const tsg_eqmat *e)
{
    return e ? &e->fw : NULL;
}

const double *tsg_eqmat_matrix(const tsg_eqmat *e)
{
    return e ? e->A : NULL;
}

const size_t *tsg_eqmat_rows(const tsg_eqmat *e)
{
    return e ? e->rows : NULL;
}

const double *tsg_eqmat_lengths(const tsg_eqmat *e)
{
    return e ? e->len : NULL;
}

const double *tsg_eqmat_singular_values(const tsg_eqmat *e)
{
    return e ? e->sv : NULL;
}

const double *tsg_eqmat_selfstress(const tsg_eqmat *e)
{
    return e ? e->selfstress : NULL;
}

const double *tsg_eqmat_mechanisms(const tsg_eqmat *e)
{
    return e ? e->mech : NULL;
}

const double *tsg_eqmat_rigid(const tsg_eqmat *e)
{
    return e ? e->rigid : NULL;
}

tsg_status tsg_eqmat_balance(const tsg_eqmat *e, const double *t, double *f, double *imbalance)
{
    double *g = f, imb;
    size_t k, b, n3;
    if (!e)
        return TSG_EINVAL;
    b = e->fw.nmembers, n3 = 3 * e->fw.nnodes;
    if (!t && b > 0)
        return TSG_EINVAL;
    for (k = 0; k < b; k++)
        if (!isfinite(t[k]))
            return TSG_EINVAL;
    if (!g) {
        g = malloc(n3 * sizeof *g);
        if (!g)
            return TSG_ENOMEM;
    }
    imb = tsg_statics_balance(e->fw.nnodes, e->xyz, b, e->ends, t, e->fixed, g);
    if (imbalance)
        *imbalance = imb;
    if (g != f)
        free(g);
    return TSG_OK;
}
