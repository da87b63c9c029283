/* SPDX-License-Identifier: MIT */
/* Form-finding by force density (Schek 1974): the free nodes' coordinates
   from D_ff x_f = -D_fx x_x, D = C^T diag(q) C, with the dense LDL^T of
   src/linalg/dense.c or CHOLMOD's sparse LDL^T of src/linalg/sparse_cholmod.c; and, for
   free-standing structures, the one-parameter families of force densities
   whose force density matrix has nullity d + 1 (the eigenvalue approach:
   Tibert and Pellegrino 2003, Zhang and Ohsaki 2006). */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "linalg/dense.h"
#include "linalg/sparse.h"
#include "statics/statics_impl.h"

/* Checks the force densities q (nmembers finite numbers). */
static tsg_status check_densities(size_t nmembers, const double *q, const char *name,
                                  tsg_statics_why *d)
{
    size_t k;
    if (!q && nmembers > 0) {
        tsg_statics_say(d, name, TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    for (k = 0; k < nmembers; k++)
        if (!isfinite(q[k])) {
            tsg_statics_say(d, "force density is not a finite number", k, TSG_STATICS_NONE, q[k]);
            return TSG_EINVAL;
        }
    return TSG_OK;
}

/* The dense solve: D_ff (n x n, row-major, both triangles; destroyed) times
   x = rhs (3 right-hand sides of n, direction-major), in place in rhs. */
static tsg_status solve_dense(double *D, size_t n, double *rhs, double zero_rel, size_t *nneg,
                              size_t *nzero)
{
    size_t *swap = malloc(n * sizeof *swap), i;
    unsigned char *blk = malloc(n);
    double *piv = malloc(n * sizeof *piv), dmax = 0;
    tsg_ldlt_piv p;
    tsg_status st = TSG_ENOMEM;
    if (!swap || !blk || !piv)
        goto out;
    p.swap = swap;
    p.blk = blk;
    tsg_ldlt_factor(D, n, p);
    tsg_ldlt_pivots(D, n, p, piv);
    for (i = 0; i < n; i++)
        dmax = fmax(dmax, fabs(piv[i]));
    *nneg = *nzero = 0;
    for (i = 0; i < n; i++) {
        if (!(fabs(piv[i]) > zero_rel * dmax))
            ++*nzero;
        else if (piv[i] < 0)
            ++*nneg;
    }
    st = TSG_ESINGULAR;
    if (*nzero > 0)
        goto out;
    for (i = 0; i < 3; i++)
        if (tsg_ldlt_solve(D, n, p, rhs + i * n) != 0)
            goto out;
    st = TSG_OK;
out:
    free(swap);
    free(blk);
    free(piv);
    return st;
}

/* The sparse solve: D_ff's lower triangle in compressed columns (diagonal
   first, rows increasing, duplicates merged) from the members between free
   nodes, CHOLMOD's LDL^T, three solves in place in rhs. */
static tsg_status solve_sparse(size_t nmembers, const size_t *ends, const double *q,
                               const size_t *fidx, size_t n, const double *diag, double *rhs,
                               double zero_rel, size_t *nneg, size_t *nzero)
{
    tsg_sparse_matrix h;
    tsg_sparse_factor *f = NULL;
    int *colptr = NULL, *rowind = NULL, *next = NULL;
    size_t *member = NULL, k, c, nnz = n, at;
    double *val = NULL, *x = NULL, big, pmin, pmax;
    tsg_status st = TSG_ENOMEM;
    memset(&h, 0, sizeof h);
    for (k = 0; k < nmembers; k++)
        if (fidx[ends[2 * k]] != TSG_STATICS_NONE && fidx[ends[2 * k + 1]] != TSG_STATICS_NONE)
            nnz++;
    if (n >= INT_MAX || nnz >= INT_MAX)
        return TSG_EINVAL;
    colptr = calloc(n + 1, sizeof *colptr);
    next = malloc(n * sizeof *next);
    rowind = malloc(nnz * sizeof *rowind);
    member = malloc(nnz * sizeof *member);
    val = malloc(nnz * sizeof *val);
    x = malloc(n * sizeof *x);
    if (!colptr || !next || !rowind || !member || !val || !x)
        goto out;
    /* each member between free nodes a < b goes to column a, row b: count,
       then place after each column's diagonal */
    for (k = 0; k < nmembers; k++) {
        size_t a = fidx[ends[2 * k]], b = fidx[ends[2 * k + 1]];
        if (a != TSG_STATICS_NONE && b != TSG_STATICS_NONE)
            colptr[(a < b ? a : b) + 1]++;
    }
    for (c = 0; c < n; c++)
        colptr[c + 1] += colptr[c] + 1;
    for (c = 0; c < n; c++)
        next[c] = colptr[c] + 1;
    for (k = 0; k < nmembers; k++) {
        size_t a = fidx[ends[2 * k]], b = fidx[ends[2 * k + 1]];
        if (a != TSG_STATICS_NONE && b != TSG_STATICS_NONE) {
            size_t lo = a < b ? a : b;
            rowind[next[lo]] = (int)(a < b ? b : a);
            member[next[lo]] = k;
            next[lo]++;
        }
    }
    /* sort each column's rows (insertion: a few per column), then merge
       equal rows (parallel members) into one entry, the sum of their -q */
    at = 0;
    for (c = 0; c < n; c++) {
        int lo = colptr[c] + 1, hi = colptr[c + 1], i, j;
        size_t start = at;
        for (i = lo + 1; i < hi; i++) {
            int r = rowind[i];
            size_t m = member[i];
            for (j = i; j > lo && rowind[j - 1] > r; j--) {
                rowind[j] = rowind[j - 1];
                member[j] = member[j - 1];
            }
            rowind[j] = r;
            member[j] = m;
        }
        rowind[at] = (int)c;
        val[at++] = diag[c];
        for (i = lo; i < hi; i++) {
            if (at > start + 1 && rowind[at - 1] == rowind[i])
                val[at - 1] -= q[member[i]];
            else {
                rowind[at] = rowind[i];
                val[at++] = -q[member[i]];
            }
        }
        colptr[c] = (int)start;
    }
    colptr[n] = (int)at;
    h.n = n;
    h.nnz = at;
    h.colptr = colptr;
    h.rowind = rowind;
    h.val = val;
    f = tsg_sparse_factor_alloc(&h);
    if (!f) {
        st = TSG_EBACKEND;
        goto out;
    }
    st = tsg_sparse_factorise(f, &h, NULL, 0, &big, &pmin, &pmax);
    if (st != TSG_OK)
        goto out;
    st = TSG_ESINGULAR;
    if (!(pmin > 0)) {
        *nzero = 1;
        goto out;
    }
    tsg_sparse_inertia(f, zero_rel, nneg, nzero);
    if (*nzero > 0)
        goto out;
    for (c = 0; c < 3; c++) {
        st = tsg_sparse_solve(f, rhs + c * n, x);
        if (st != TSG_OK)
            goto out;
        memcpy(rhs + c * n, x, n * sizeof *x);
    }
    st = TSG_OK;
out:
    tsg_sparse_factor_free(f);
    free(colptr);
    free(next);
    free(rowind);
    free(member);
    free(val);
    free(x);
    return st;
}

static tsg_status tsg_formfind_why(size_t nnodes, size_t nmembers, const size_t *ends,
                                   const double *q, const unsigned char *fixed_node,
                                   const tsg_statics_options *opt, double *xyz,
                                   tsg_formfind_info *info, tsg_statics_why *diag)
{
    tsg_statics_options buf;
    const tsg_statics_options *o;
    tsg_formfind_info res;
    size_t *fidx = NULL, n = 0, i, k, c;
    double *rhs = NULL, *dg = NULL, *D = NULL, *pos = NULL, *fres = NULL, scale = 0, worst = 0;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    memset(&res, 0, sizeof res);
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (nnodes == 0 || nnodes > SIZE_MAX / 24 || !xyz || !fixed_node) {
        tsg_statics_say(diag,
                        nnodes == 0   ? "no nodes"
                        : !xyz        ? "no coordinates given (xyz is NULL)"
                        : !fixed_node ? "no fixed nodes given (fixed_node is NULL)"
                                      : "too many nodes",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    st = tsg_statics_check_members(nnodes, nmembers, ends, diag);
    if (st == TSG_OK)
        st = check_densities(nmembers, q, "no force densities given (q is NULL)", diag);
    if (st != TSG_OK)
        return st;
    for (i = 0; i < nnodes; i++)
        for (c = 0; fixed_node[i] && c < 3; c++)
            if (!isfinite(xyz[3 * i + c])) {
                tsg_statics_say(diag, "fixed node's coordinate is not a finite number",
                                TSG_STATICS_NONE, i, xyz[3 * i + c]);
                return TSG_EINVAL;
            }
    st = TSG_ENOMEM;
    fidx = malloc(nnodes * sizeof *fidx);
    if (!fidx)
        goto out;
    for (i = 0; i < nnodes; i++)
        fidx[i] = fixed_node[i] ? TSG_STATICS_NONE : n++;
    res.nfree = n;
    res.sparse = n > o->dense_max;
    if (n == 0) {
        st = TSG_OK;
        goto out;
    }
    rhs = calloc(3 * n, sizeof *rhs);
    dg = calloc(n, sizeof *dg);
    pos = malloc(3 * nnodes * sizeof *pos);
    fres = malloc(3 * nnodes * sizeof *fres);
    if (!rhs || !dg || !pos || !fres)
        goto out;
    if (!res.sparse) {
        if (n > SIZE_MAX / sizeof(double) / n)
            goto out;
        D = calloc(n * n, sizeof *D);
        if (!D)
            goto out;
    }
    /* D_ff (its diagonal dg, and the dense D) and rhs = -D_fx x_x */
    for (k = 0; k < nmembers; k++) {
        size_t a = ends[2 * k], b = ends[2 * k + 1], fa = fidx[a], fb = fidx[b];
        if (fa != TSG_STATICS_NONE)
            dg[fa] += q[k];
        if (fb != TSG_STATICS_NONE)
            dg[fb] += q[k];
        if (fa != TSG_STATICS_NONE && fb != TSG_STATICS_NONE) {
            if (D) {
                D[fa * n + fb] -= q[k];
                D[fb * n + fa] -= q[k];
            }
        } else if (fa != TSG_STATICS_NONE) {
            for (c = 0; c < 3; c++)
                rhs[c * n + fa] += q[k] * xyz[3 * b + c];
        } else if (fb != TSG_STATICS_NONE) {
            for (c = 0; c < 3; c++)
                rhs[c * n + fb] += q[k] * xyz[3 * a + c];
        }
    }
    {
        double zero_rel = o->eig_eps * (double)n * DBL_EPSILON;
        if (D) {
            for (i = 0; i < n; i++)
                D[i * n + i] = dg[i];
            st = solve_dense(D, n, rhs, zero_rel, &res.nneg, &res.nzero);
        } else {
            st = solve_sparse(nmembers, ends, q, fidx, n, dg, rhs, zero_rel, &res.nneg, &res.nzero);
        }
    }
    if (st == TSG_ESINGULAR)
        tsg_statics_say(diag,
                        res.sparse
                            ? "D_ff is singular (a set of free nodes joined to no fixed node by "
                              "members of nonzero force density, or densities that cancel), or "
                              "indefinite with a zero pivot in the sparse LDL^T, which does not "
                              "pivot (a dense_max above the free nodes' number gives the dense "
                              "Bunch-Kaufman LDL^T)"
                            : "D_ff is singular: a set of free nodes is joined to no fixed node "
                              "by members of nonzero force density, or the densities cancel",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, (double)res.nzero);
    else if (st == TSG_EBACKEND)
        tsg_statics_say(diag,
                        "more free nodes than dense_max and CHOLMOD could not be loaded (or "
                        "ran out of memory)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, (double)n);
    if (st != TSG_OK)
        goto out;
    /* the verification: the nodal balance sum_k q_k (p_other - p_i) at every
       free node, over the largest member force |q_k| L_k */
    memcpy(pos, xyz, 3 * nnodes * sizeof *pos);
    for (i = 0; i < nnodes; i++)
        if (fidx[i] != TSG_STATICS_NONE)
            for (c = 0; c < 3; c++)
                pos[3 * i + c] = rhs[c * n + fidx[i]];
    memset(fres, 0, 3 * nnodes * sizeof *fres);
    for (k = 0; k < nmembers; k++) {
        size_t a = ends[2 * k], b = ends[2 * k + 1];
        double L2 = 0;
        for (c = 0; c < 3; c++) {
            double d = pos[3 * b + c] - pos[3 * a + c];
            fres[3 * a + c] += q[k] * d;
            fres[3 * b + c] -= q[k] * d;
            L2 += d * d;
        }
        if (fidx[a] != TSG_STATICS_NONE || fidx[b] != TSG_STATICS_NONE)
            scale = fmax(scale, fabs(q[k]) * sqrt(L2));
    }
    for (i = 0; i < nnodes; i++)
        if (fidx[i] != TSG_STATICS_NONE)
            for (c = 0; c < 3; c++)
                worst = fmax(worst, fabs(fres[3 * i + c]));
    res.imbalance = scale > 0 ? worst / scale : worst;
    if (!isfinite(res.imbalance) || !(res.imbalance <= o->balance_rtol)) {
        st = TSG_ESINGULAR;
        tsg_statics_say(diag,
                        res.sparse && res.nneg > 0
                            ? "the solution does not balance to balance_rtol: D_ff is indefinite "
                              "and the sparse LDL^T does not pivot (a dense_max above the free "
                              "nodes' number gives the dense Bunch-Kaufman LDL^T)"
                            : "the solution does not balance to balance_rtol (D_ff is too close "
                              "to singular for its LDL^T)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, res.imbalance);
        goto out;
    }
    memcpy(xyz, pos, 3 * nnodes * sizeof *pos);
    st = TSG_OK;
out:
    tsg_statics_say_failure(diag, st);
    if (st == TSG_EINVAL && diag && !*diag->what)
        tsg_statics_say(diag, "the sparse matrix has more entries than an int can count",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    if (info)
        *info = res;
    free(fidx);
    free(rhs);
    free(dg);
    free(D);
    free(pos);
    free(fres);
    return st;
}

tsg_status tsg_formfind(size_t nnodes, size_t nmembers, const size_t *ends, const double *q,
                        const unsigned char *fixed_node, const tsg_statics_options *opt,
                        double *xyz, tsg_formfind_info *info, char *message, size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_formfind_why(nnodes, nmembers, ends, q, fixed_node, opt, xyz, info, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}

/* ------------------------------------------------------------------ */
/* Free-standing structures: the family Omega(q0) + x Omega(q1)        */

/* d + 1 for d = 3: the nullity of the force density matrix of a
   configuration that spans 3D (the constant vector and the coordinates) */
#define NULLITY 4

/* The pencil of a family, reduced to the complement of the null space
   that Omega0 = Omega(q0) and Omega1 = Omega(q1) share:
   Y^T Omega1 Y v = mu Y^T Omega0 Y v, with Y (N x rho) orthonormal and
   K (N x kappa) the shared null space; Omega(x) is singular on Y v exactly
   where 1 + x mu = 0. */
typedef struct {
    size_t N, rho, kappa;
    double *Y;   /* N x rho, column-major */
    double *K;   /* N x kappa */
    double *mu;  /* rho, ascending */
    double *V;   /* rho x rho: the pencil's eigenvectors (columns) */
    double *tol; /* rho: the perturbation bound of each mu */
} pencil;

static void pencil_free(pencil *p)
{
    free(p->Y);
    free(p->K);
    free(p->mu);
    free(p->V);
    free(p->tol);
}

/* B = Y^T W Y (rho x rho) for the N x N W. */
static void project(const double *W, const double *Y, size_t N, size_t rho, double *tmp, double *B)
{
    size_t i, j, l;
    for (j = 0; j < rho; j++) /* tmp = W Y */
        for (i = 0; i < N; i++) {
            double s = 0;
            for (l = 0; l < N; l++)
                s += W[i + N * l] * Y[l + N * j];
            tmp[i + N * j] = s;
        }
    for (j = 0; j < rho; j++)
        for (i = 0; i < rho; i++) {
            double s = 0;
            for (l = 0; l < N; l++)
                s += Y[l + N * i] * tmp[l + N * j];
            B[i + rho * j] = s;
        }
}

static double frobenius(const double *a, size_t n)
{
    double s = 0;
    size_t i;
    for (i = 0; i < n; i++)
        s += a[i] * a[i];
    return sqrt(s);
}

static tsg_status pencil_alloc(size_t N, size_t nmembers, const size_t *ends, const double *q0,
                               const double *q1, const tsg_statics_options *o, pencil *p,
                               tsg_statics_why *d)
{
    double *W0 = NULL, *W1 = NULL, *S = NULL, *sv = NULL, *U = NULL, *VT = NULL, *tmp = NULL;
    double *A0 = NULL, *A1 = NULL, *l0 = NULL, f0, f1, lmin, lmax, n1;
    size_t i, j;
    tsg_status st;
    memset(p, 0, sizeof *p);
    p->N = N;
    if (N == 0 || N > 46340) { /* N^2 doubles, 2N x N for the SVD, in an int */
        tsg_statics_say(d, N == 0 ? "no nodes" : "too many nodes for the dense eigenproblem",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, (double)N);
        return TSG_EINVAL;
    }
    st = tsg_statics_check_members(N, nmembers, ends, d);
    if (st == TSG_OK)
        st = check_densities(nmembers, q0, "no force densities q0 given", d);
    if (st == TSG_OK)
        st = check_densities(nmembers, q1, "no force densities q1 given", d);
    if (st != TSG_OK)
        return st;
    st = TSG_ENOMEM;
    W0 = malloc(N * N * sizeof *W0);
    W1 = malloc(N * N * sizeof *W1);
    S = malloc(2 * N * N * sizeof *S);
    sv = malloc(N * sizeof *sv);
    U = malloc(4 * N * N * sizeof *U);
    VT = malloc(N * N * sizeof *VT);
    tmp = malloc(N * N * sizeof *tmp);
    if (!W0 || !W1 || !S || !sv || !U || !VT || !tmp)
        goto out;
    tsg_statics_omega(N, nmembers, ends, q0, W0);
    tsg_statics_omega(N, nmembers, ends, q1, W1);
    f0 = frobenius(W0, N * N);
    f1 = frobenius(W1, N * N);
    if (!(f0 > 0) || !(f1 > 0)) {
        st = TSG_EINVAL;
        tsg_statics_say(d, f0 > 0 ? "q1 is zero" : "q0 is zero", TSG_STATICS_NONE, TSG_STATICS_NONE,
                        NAN);
        goto out;
    }
    /* the shared null space: that of [Omega0 / f0; Omega1 / f1] */
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++) {
            S[i + 2 * N * j] = W0[i + N * j] / f0;
            S[N + i + 2 * N * j] = W1[i + N * j] / f1;
        }
    st = tsg_lapack_svd('A', 2 * N, N, S, sv, U, VT);
    if (st != TSG_OK)
        goto out;
    p->rho = tsg_svd_rank(sv, N, 2 * N, N, sv[0], o->rank_eps, NULL);
    p->kappa = N - p->rho;
    st = TSG_ENOMEM;
    p->Y = malloc((p->rho ? N * p->rho : 1) * sizeof *p->Y);
    p->K = malloc(N * p->kappa * sizeof *p->K);
    p->mu = malloc((p->rho ? p->rho : 1) * sizeof *p->mu);
    p->V = malloc((p->rho ? p->rho * p->rho : 1) * sizeof *p->V);
    p->tol = malloc((p->rho ? p->rho : 1) * sizeof *p->tol);
    A0 = malloc((p->rho ? p->rho * p->rho : 1) * sizeof *A0);
    A1 = malloc((p->rho ? p->rho * p->rho : 1) * sizeof *A1);
    l0 = malloc((p->rho ? p->rho : 1) * sizeof *l0);
    if (!p->Y || !p->K || !p->mu || !p->V || !p->tol || !A0 || !A1 || !l0)
        goto out;
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++) {
            if (i < p->rho)
                p->Y[j + N * i] = VT[i + N * j];
            else
                p->K[j + N * (i - p->rho)] = VT[i + N * j];
        }
    if (p->rho == 0) {
        st = TSG_OK;
        goto out;
    }
    /* Omega0 on the complement: positive definite, its extreme eigenvalues */
    project(W0, p->Y, N, p->rho, tmp, A0);
    memcpy(p->V, A0, p->rho * p->rho * sizeof *A0);
    st = tsg_lapack_syev(0, p->rho, p->V, l0);
    if (st != TSG_OK)
        goto out;
    lmin = l0[0];
    lmax = fmax(fabs(l0[0]), fabs(l0[p->rho - 1]));
    if (!(lmin > o->eig_eps * (double)p->rho * DBL_EPSILON * lmax)) {
        st = TSG_EINVAL;
        tsg_statics_say(d,
                        "Omega(q0) is not positive definite on the complement of the null "
                        "space it shares with Omega(q1) (give q0 > 0 on a connected set of "
                        "members, e.g. the ties)",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, lmin);
        goto out;
    }
    project(W1, p->Y, N, p->rho, tmp, A1);
    n1 = frobenius(A1, p->rho * p->rho);
    memcpy(p->V, A1, p->rho * p->rho * sizeof *A1);
    st = tsg_lapack_sygv(p->rho, p->V, A0, p->mu);
    if (st == TSG_EINVAL)
        tsg_statics_say(d, "Omega(q0) is not positive definite (LAPACK dsygv)", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, lmin);
    if (st != TSG_OK)
        goto out;
    /* the perturbation bound of a symmetric-definite pencil's eigenvalue
       (Stewart and Sun, Matrix Perturbation Theory, VI.3):
       |d mu| <~ eps (|A1| + |mu| |A0|) / lambda_min(A0) */
    for (i = 0; i < p->rho; i++)
        p->tol[i] = o->eig_eps * (double)p->rho * DBL_EPSILON * (n1 + fabs(p->mu[i]) * lmax) / lmin;
    st = TSG_OK;
out:
    tsg_statics_say_failure(d, st);
    free(W0);
    free(W1);
    free(S);
    free(sv);
    free(U);
    free(VT);
    free(tmp);
    free(A0);
    free(A1);
    free(l0);
    if (st != TSG_OK)
        pencil_free(p);
    return st;
}

/* The clusters of the ascending mu: cluster g is mu[first[g] .. first[g+1]-1]
   (consecutive values within their perturbation bounds); returns their
   number. */
static size_t clusters(const pencil *p, size_t *first)
{
    size_t i, g = 0;
    for (i = 0; i < p->rho; i++)
        if (i == 0 || p->mu[i] - p->mu[i - 1] > p->tol[i] + p->tol[i - 1])
            first[g++] = i;
    first[g] = p->rho;
    return g;
}

static double cluster_mean(const pencil *p, const size_t *first, size_t g)
{
    double s = 0;
    size_t i;
    for (i = first[g]; i < first[g + 1]; i++)
        s += p->mu[i];
    return s / (double)(first[g + 1] - first[g]);
}

/* Whether cluster g's mean is zero to its bound (x would be infinite). */
static int cluster_is_zero(const pencil *p, const size_t *first, size_t g)
{
    return fabs(cluster_mean(p, first, g)) <= p->tol[first[g]];
}

static tsg_status tsg_formfind_family_why(size_t nnodes, size_t nmembers, const size_t *ends,
                                          const double *q0, const double *q1,
                                          const tsg_statics_options *opt,
                                          tsg_formfind_candidate *cand, size_t maxcand,
                                          size_t *ncand, tsg_statics_why *diag)
{
    tsg_statics_options buf;
    const tsg_statics_options *o;
    pencil p;
    size_t *first, ng, g, nc = 0, i;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    if (ncand)
        *ncand = 0;
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (maxcand > 0 && !cand) {
        tsg_statics_say(diag, "no room for the candidates (cand is NULL)", TSG_STATICS_NONE,
                        TSG_STATICS_NONE, NAN);
        return TSG_EINVAL;
    }
    st = pencil_alloc(nnodes, nmembers, ends, q0, q1, o, &p, diag);
    if (st != TSG_OK)
        return st;
    first = malloc((p.rho + 1) * sizeof *first);
    if (!first) {
        pencil_free(&p);
        tsg_statics_say_failure(diag, TSG_ENOMEM);
        return TSG_ENOMEM;
    }
    ng = clusters(&p, first);
    /* x = -1 / mu ascends with mu over the positive mu (x < 0), then again
       over the negative mu (x > 0) */
    for (i = 0; i < 2; i++)
        for (g = 0; g < ng; g++) {
            size_t mult = first[g + 1] - first[g];
            double mu = cluster_mean(&p, first, g);
            tsg_formfind_candidate c;
            if (cluster_is_zero(&p, first, g) || (i == 0) != (mu > 0) || p.kappa + mult < NULLITY)
                continue;
            c.x = -1 / mu;
            c.nullity = p.kappa + mult;
            /* Omega(x) >= 0 iff 1 + x mu_i >= 0 for every i: the extreme
               cluster on the side of mu's sign */
            c.psd = mu < 0 ? g == 0 : g == ng - 1;
            if (nc < maxcand)
                cand[nc] = c;
            nc++;
        }
    if (ncand)
        *ncand = nc;
    free(first);
    pencil_free(&p);
    return TSG_OK;
}

tsg_status tsg_formfind_family(size_t nnodes, size_t nmembers, const size_t *ends, const double *q0,
                               const double *q1, const tsg_statics_options *opt,
                               tsg_formfind_candidate *cand, size_t maxcand, size_t *ncand,
                               char *message, size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_formfind_family_why(nnodes, nmembers, ends, q0, q1, opt, cand, maxcand, ncand, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}

static tsg_status tsg_formfind_family_shape_why(size_t nnodes, size_t nmembers, const size_t *ends,
                                                const double *q0, const double *q1, double x,
                                                const tsg_statics_options *opt, double *xyz,
                                                double *eig, tsg_statics_why *diag)
{
    tsg_statics_options buf;
    const tsg_statics_options *o;
    pencil p;
    size_t *first = NULL, ng, g, pick = TSG_STATICS_NONE, i, j, l, nul, N = nnodes;
    double *B = NULL, *sv = NULL, *U = NULL, *vt = NULL, *W = NULL, *q = NULL, best = HUGE_VAL;
    tsg_status st;
    tsg_statics_say(diag, "", TSG_STATICS_NONE, TSG_STATICS_NONE, NAN);
    o = tsg_statics_opts(opt, &buf, diag);
    if (!o)
        return TSG_EINVAL;
    if (!xyz || !isfinite(x) || x == 0) {
        tsg_statics_say(
            diag, !xyz ? "no room for the shape (xyz is NULL)" : "x is not a finite nonzero number",
            TSG_STATICS_NONE, TSG_STATICS_NONE, x);
        return TSG_EINVAL;
    }
    st = pencil_alloc(nnodes, nmembers, ends, q0, q1, o, &p, diag);
    if (st != TSG_OK)
        return st;
    st = TSG_ENOMEM;
    first = malloc((p.rho + 1) * sizeof *first);
    if (!first)
        goto out;
    ng = clusters(&p, first);
    /* the cluster at mu = -1 / x: within its bound, plus the round-off of
       the round trip mu -> -1 / mu -> -1 / x (two divisions, 2 ulps each) */
    for (g = 0; g < ng; g++) {
        double mu = cluster_mean(&p, first, g), dist = fabs(mu + 1 / x);
        if (!cluster_is_zero(&p, first, g) &&
            dist <= p.tol[first[g]] + 4 * DBL_EPSILON * fabs(mu) && dist < best) {
            best = dist;
            pick = g;
        }
    }
    st = TSG_EINVAL;
    if (pick == TSG_STATICS_NONE) {
        tsg_statics_say(diag, "x is not a value of the family where Omega(x) is singular",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, x);
        goto out;
    }
    nul = p.kappa + first[pick + 1] - first[pick];
    if (nul != NULLITY) {
        tsg_statics_say(diag,
                        "the nullity of Omega(x) is not d + 1 = 4: no unique shape up to "
                        "an affine map",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, (double)nul);
        goto out;
    }
    /* the null space: K (orthonormal; it holds the constant vector, which
       every Omega annihilates) and Y v for the cluster's v (orthogonal to
       K), each of unit length; less the constant: its SVD then has three
       singular values near 1 and one at round-off */
    st = TSG_ENOMEM;
    B = malloc(N * nul * sizeof *B);
    sv = malloc(nul * sizeof *sv);
    U = malloc(N * nul * sizeof *U);
    vt = malloc(nul * nul * sizeof *vt);
    if (!B || !sv || !U || !vt)
        goto out;
    for (j = 0; j < p.kappa; j++)
        memcpy(B + N * j, p.K + N * j, N * sizeof *B);
    for (j = 0; j < nul - p.kappa; j++) {
        const double *v = p.V + p.rho * (first[pick] + j);
        double *col = B + N * (p.kappa + j), nrm;
        for (i = 0; i < N; i++) {
            double s = 0;
            for (l = 0; l < p.rho; l++)
                s += p.Y[i + N * l] * v[l];
            col[i] = s;
        }
        nrm = frobenius(col, N);
        for (i = 0; i < N; i++)
            col[i] /= nrm;
    }
    for (j = 0; j < nul; j++) {
        double mean = 0;
        for (i = 0; i < N; i++)
            mean += B[i + N * j] / (double)N;
        for (i = 0; i < N; i++)
            B[i + N * j] -= mean;
    }
    st = tsg_lapack_svd('S', N, nul, B, sv, U, vt);
    if (st != TSG_OK)
        goto out;
    if (tsg_svd_rank(sv, nul, N, nul, sv[0], o->rank_eps, NULL) != 3) {
        st = TSG_EINVAL;
        tsg_statics_say(diag, "the null space less the constant vector is not 3-dimensional",
                        TSG_STATICS_NONE, TSG_STATICS_NONE, (double)nul);
        goto out;
    }
    if (eig) {
        st = TSG_ENOMEM;
        W = malloc(N * N * sizeof *W);
        q = malloc((nmembers ? nmembers : 1) * sizeof *q);
        if (!W || !q)
            goto out;
        for (i = 0; i < nmembers; i++)
            q[i] = q0[i] + x * q1[i];
        tsg_statics_omega(N, nmembers, ends, q, W);
        st = tsg_lapack_syev(0, N, W, eig);
        if (st != TSG_OK)
            goto out;
    }
    for (i = 0; i < N; i++)
        for (j = 0; j < 3; j++)
            xyz[3 * i + j] = U[i + N * j];
    st = TSG_OK;
out:
    tsg_statics_say_failure(diag, st);
    free(first);
    free(B);
    free(sv);
    free(U);
    free(vt);
    free(W);
    free(q);
    pencil_free(&p);
    return st;
}

tsg_status tsg_formfind_family_shape(size_t nnodes, size_t nmembers, const size_t *ends,
                                     const double *q0, const double *q1, double x,
                                     const tsg_statics_options *opt, double *xyz, double *eig,
                                     char *message, size_t msglen)
{
    tsg_statics_why d = { TSG_STATICS_NONE, TSG_STATICS_NONE, NAN, "" };
    tsg_status st;
    st = tsg_formfind_family_shape_why(nnodes, nmembers, ends, q0, q1, x, opt, xyz, eig, &d);
    tsg_statics_tell(&d, st, message, msglen);
    return st;
}
