/* SPDX-License-Identifier: MIT */
/* The sparse symmetric-indefinite factorisation of src/linalg/sparse.h with
   CHOLMOD (SuiteSparse): AMD ordering and symbolic analysis once, simplicial
   LDL^T per factorisation, and the inertia from the signs of D.  The only
   file that includes cholmod.h. */
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include <suitesparse/cholmod.h>

#include "linalg/sparse.h"

/* CHOLMOD is loaded when first used (dlopen), not linked: it brings
   LAPACK, BLAS, METIS and the Fortran and OpenMP runtimes, whose loading
   would double the start-up time of every run of the CLI, while only
   structures of solver.sparse_min_struts struts or more use it.  The entry
   points this file calls, resolved once; the names below then refer to
   them. */
#ifndef TSG_CHOLMOD_SONAME
#define TSG_CHOLMOD_SONAME "libcholmod.so.3"
#endif
static struct {
    int ok;
    __typeof__(cholmod_start) *start;
    __typeof__(cholmod_finish) *finish;
    __typeof__(cholmod_allocate_sparse) *allocate_sparse;
    __typeof__(cholmod_free_sparse) *free_sparse;
    __typeof__(cholmod_analyze) *analyze;
    __typeof__(cholmod_factorize) *factorize;
    __typeof__(cholmod_free_factor) *free_factor;
    __typeof__(cholmod_zeros) *zeros;
    __typeof__(cholmod_free_dense) *free_dense;
    __typeof__(cholmod_solve2) *solve2;
} cm;
static pthread_once_t cm_once = PTHREAD_ONCE_INIT;

static void cm_load(void)
{
    void *h = dlopen(TSG_CHOLMOD_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (!h)
        return;
    /* POSIX: a function pointer is read through dlsym's void * */
    *(void **)&cm.start = dlsym(h, "cholmod_start");
    *(void **)&cm.finish = dlsym(h, "cholmod_finish");
    *(void **)&cm.allocate_sparse = dlsym(h, "cholmod_allocate_sparse");
    *(void **)&cm.free_sparse = dlsym(h, "cholmod_free_sparse");
    *(void **)&cm.analyze = dlsym(h, "cholmod_analyze");
    *(void **)&cm.factorize = dlsym(h, "cholmod_factorize");
    *(void **)&cm.free_factor = dlsym(h, "cholmod_free_factor");
    *(void **)&cm.zeros = dlsym(h, "cholmod_zeros");
    *(void **)&cm.free_dense = dlsym(h, "cholmod_free_dense");
    *(void **)&cm.solve2 = dlsym(h, "cholmod_solve2");
    cm.ok = cm.start && cm.finish && cm.allocate_sparse && cm.free_sparse && cm.analyze &&
            cm.factorize && cm.free_factor && cm.zeros && cm.free_dense && cm.solve2;
    /* the handle stays open for the life of the process */
}

#define cholmod_start (*cm.start)
#define cholmod_finish (*cm.finish)
#define cholmod_allocate_sparse (*cm.allocate_sparse)
#define cholmod_free_sparse (*cm.free_sparse)
#define cholmod_analyze (*cm.analyze)
#define cholmod_factorize (*cm.factorize)
#define cholmod_free_factor (*cm.free_factor)
#define cholmod_zeros (*cm.zeros)
#define cholmod_free_dense (*cm.free_dense)
#define cholmod_solve2 (*cm.solve2)

/* CHOLMOD factorises P A P^T.  The ordering P is found once (AMD on the
   pattern); the matrix handed to CHOLMOD at every factorisation is then
   P A P^T itself, in upper-triangular storage, with the natural ordering:
   so CHOLMOD need not permute and transpose A at every factorisation (its
   row-oriented LDL^T reads the upper triangle as rows). */
struct tsg_sparse_factor {
    cholmod_common c;
    int started;
    size_t nq;
    int *perm;                    /* nq: row k of P A P^T is row perm[k] of A */
    int *map;                     /* nnz: where entry k of h's lower triangle goes in A */
    cholmod_sparse *A;            /* P A P^T, upper triangle */
    cholmod_factor *L;            /* symbolic, then numeric LDL^T of P A P^T */
    cholmod_dense *B, *X, *Y, *E; /* right-hand side, solution, workspaces */
    unsigned char *active;        /* nq: the mask of the last factorisation */
    int zero_pivot;               /* the last factorisation met D(k,k) = 0 */
};

void tsg_sparse_factor_free(tsg_sparse_factor *f)
{
    if (!f)
        return;
    if (f->started) {
        cholmod_free_sparse(&f->A, &f->c);
        cholmod_free_factor(&f->L, &f->c);
        cholmod_free_dense(&f->B, &f->c);
        cholmod_free_dense(&f->X, &f->c);
        cholmod_free_dense(&f->Y, &f->c);
        cholmod_free_dense(&f->E, &f->c);
        cholmod_finish(&f->c);
    }
    free(f->perm);
    free(f->map);
    free(f->active);
    free(f);
}

/* The AMD ordering of h's pattern (with CHOLMOD's postorder of the
   elimination tree) into f->perm. */
static int find_ordering(tsg_sparse_factor *f, const tsg_sparse_matrix *h)
{
    cholmod_sparse *A =
        cholmod_allocate_sparse(h->n, h->n, h->nnz, 1, 1, -1, CHOLMOD_PATTERN, &f->c);
    cholmod_factor *L;
    if (!A)
        return 0;
    memcpy(A->p, h->colptr, (h->n + 1) * sizeof *h->colptr);
    memcpy(A->i, h->rowind, h->nnz * sizeof *h->rowind);
    f->c.nmethods = 1;
    f->c.method[0].ordering = CHOLMOD_AMD;
    f->c.postorder = 1;
    L = cholmod_analyze(A, &f->c);
    cholmod_free_sparse(&A, &f->c);
    if (!L || f->c.status < CHOLMOD_OK) {
        cholmod_free_factor(&L, &f->c);
        return 0;
    }
    memcpy(f->perm, L->Perm, h->n * sizeof *f->perm);
    cholmod_free_factor(&L, &f->c);
    return 1;
}

/* P A P^T's upper-triangular pattern (rows sorted in each column) into f->A
   and the map from h's entries to it. */
static int permuted_pattern(tsg_sparse_factor *f, const tsg_sparse_matrix *h)
{
    const size_t nq = h->n;
    int *pinv = malloc((nq ? nq : 1) * sizeof *pinv), *ap, *ai;
    size_t c, k;
    f->A = cholmod_allocate_sparse(nq, nq, h->nnz, 1, 1, 1, CHOLMOD_REAL, &f->c);
    if (!pinv || !f->A) {
        free(pinv);
        return 0;
    }
    ap = f->A->p, ai = f->A->i;
    for (k = 0; k < nq; k++)
        pinv[f->perm[k]] = (int)k;
    memset(ap, 0, (nq + 1) * sizeof *ap);
    for (c = 0; c < nq; c++) /* count the entries of each column */
        for (k = (size_t)h->colptr[c]; k < (size_t)h->colptr[c + 1]; k++) {
            int pr = pinv[h->rowind[k]], pc = pinv[c];
            ap[(pr > pc ? pr : pc) + 1]++;
        }
    for (c = 0; c < nq; c++)
        ap[c + 1] += ap[c];
    for (c = 0; c < nq; c++) /* place them, then sort each column's rows */
        for (k = (size_t)h->colptr[c]; k < (size_t)h->colptr[c + 1]; k++) {
            int pr = pinv[h->rowind[k]], pc = pinv[c];
            int col = pr > pc ? pr : pc, row = pr > pc ? pc : pr, at = ap[col]++;
            ai[at] = row;
            f->map[k] = at;
        }
    for (c = nq; c > 0; c--)
        ap[c] = ap[c - 1];
    ap[0] = 0;
    free(pinv);
    /* insertion sort within the columns (a few entries each), carrying the
       map along through the inverse map in pinv's place */
    {
        int *back = malloc((h->nnz ? h->nnz : 1) * sizeof *back);
        if (!back)
            return 0;
        for (k = 0; k < h->nnz; k++)
            back[f->map[k]] = (int)k;
        for (c = 0; c < nq; c++) {
            int i, j;
            for (i = ap[c] + 1; i < ap[c + 1]; i++) {
                int row = ai[i], from = back[i];
                for (j = i; j > ap[c] && ai[j - 1] > row; j--) {
                    ai[j] = ai[j - 1];
                    back[j] = back[j - 1];
                }
                ai[j] = row;
                back[j] = from;
            }
        }
        for (k = 0; k < h->nnz; k++)
            f->map[back[k]] = (int)k;
        free(back);
    }
    return 1;
}

tsg_sparse_factor *tsg_sparse_factor_alloc(const tsg_sparse_matrix *h)
{
    tsg_sparse_factor *f;
    pthread_once(&cm_once, cm_load);
    if (!cm.ok)
        return NULL; /* CHOLMOD cannot be loaded */
    f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->nq = h->n;
    f->active = malloc(h->n ? h->n : 1);
    f->perm = malloc((h->n ? h->n : 1) * sizeof *f->perm);
    f->map = malloc((h->nnz ? h->nnz : 1) * sizeof *f->map);
    if (!f->active || !f->perm || !f->map || !cholmod_start(&f->c)) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    f->started = 1;
    /* the library prints nothing: CHOLMOD reports through c.status */
    f->c.print = 0;
    f->c.error_handler = NULL;
    /* LDL^T (not LL^T, which needs a positive definite matrix), simplicial
       (CHOLMOD's supernodal factorisation is LL^T only) */
    f->c.supernodal = CHOLMOD_SIMPLICIAL;
    f->c.final_ll = 0;
    if (!find_ordering(f, h) || !permuted_pattern(f, h)) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    /* the symbolic analysis of P A P^T as it stands */
    f->c.nmethods = 1;
    f->c.method[0].ordering = CHOLMOD_NATURAL;
    f->c.postorder = 0;
    f->L = cholmod_analyze(f->A, &f->c);
    f->B = cholmod_zeros(h->n, 1, CHOLMOD_REAL, &f->c);
    if (!f->L || !f->B || f->c.status < CHOLMOD_OK) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    return f;
}

tsg_status tsg_sparse_factorise(tsg_sparse_factor *f, const tsg_sparse_matrix *h,
                                const unsigned char *active, double shift, double *big_out,
                                double *pmin_out, double *pmax_out)
{
    const int *cp = h->colptr, *ri = h->rowind;
    double *ax = f->A->x, big = 0, pmin = HUGE_VAL, pmax = 0;
    const double *lx;
    const int *lp, *perm;
    size_t c, k;
    for (c = 0; c < h->n; c++)
        f->active[c] = !active || active[c];
    /* A's values (inactive rows and columns zero), then the diagonal of the
       inactive coordinates once the largest |entry| is known */
    for (c = 0; c < h->n; c++) {
        if (!f->active[c]) {
            for (k = (size_t)cp[c]; k < (size_t)cp[c + 1]; k++)
                ax[f->map[k]] = 0;
            continue;
        }
        ax[f->map[cp[c]]] = h->val[cp[c]] + shift;
        for (k = (size_t)cp[c] + 1; k < (size_t)cp[c + 1]; k++)
            ax[f->map[k]] = f->active[ri[k]] ? h->val[k] : 0;
    }
    for (k = 0; k < h->nnz; k++) {
        double a = fabs(ax[k]);
        if (a > big || a != a) /* a NaN propagates to big */
            big = a;
    }
    if (big_out)
        *big_out = big;
    if (!(big > 0) || !isfinite(big))
        return TSG_ESINGULAR;
    for (c = 0; c < h->n; c++)
        if (!f->active[c])
            ax[f->map[cp[c]]] = big; /* an inactive coordinate stays put */
    f->c.status = CHOLMOD_OK;
    if (!cholmod_factorize(f->A, f->L, &f->c) && f->c.status == CHOLMOD_OUT_OF_MEMORY)
        return TSG_ENOMEM;
    if (f->c.status < CHOLMOD_OK)
        return f->c.status == CHOLMOD_OUT_OF_MEMORY ? TSG_ENOMEM : TSG_ESINGULAR;
    /* simplicial LDL^T: D(k,k) is the first entry of column k of L, and row k
       of the permuted matrix is row perm[k] of A */
    f->zero_pivot = f->L->minor < f->L->n;
    lp = f->L->p, lx = f->L->x, perm = f->perm;
    for (k = 0; k < h->n; k++)
        if (f->active[perm[k]]) {
            double d = fabs(lx[lp[k]]);
            if (!isfinite(d))
                return TSG_ESINGULAR;
            if (d < pmin)
                pmin = d;
            if (d > pmax)
                pmax = d;
        }
    if (f->zero_pivot)
        pmin = 0;
    if (pmin_out)
        *pmin_out = pmin;
    if (pmax_out)
        *pmax_out = pmax;
    return TSG_OK;
}

tsg_status tsg_sparse_solve(tsg_sparse_factor *f, const double *b, double *x)
{
    const double *xx;
    double *bb = f->B->x;
    size_t i;
    for (i = 0; i < f->nq; i++)
        bb[i] = b[f->perm[i]];
    if (f->zero_pivot)
        return TSG_ESINGULAR;
    if (!cholmod_solve2(CHOLMOD_A, f->L, f->B, NULL, &f->X, NULL, &f->Y, &f->E, &f->c))
        return f->c.status == CHOLMOD_OUT_OF_MEMORY ? TSG_ENOMEM : TSG_ESINGULAR;
    xx = f->X->x;
    for (i = 0; i < f->nq; i++) {
        if (!isfinite(xx[i]))
            return TSG_ESINGULAR;
        x[f->perm[i]] = xx[i];
    }
    return TSG_OK;
}

void tsg_sparse_inertia(const tsg_sparse_factor *f, double zero_tol, size_t *neg, size_t *zero)
{
    const int *lp = f->L->p, *perm = f->perm;
    const double *lx = f->L->x;
    double dmax = 0;
    size_t k, nn = 0, nz = 0;
    for (k = 0; k < f->nq; k++)
        if (f->active[perm[k]])
            dmax = fmax(dmax, fabs(lx[lp[k]]));
    for (k = 0; k < f->nq; k++)
        if (f->active[perm[k]]) {
            double d = lx[lp[k]];
            if (fabs(d) <= zero_tol * dmax)
                nz++;
            else if (d < 0)
                nn++;
        }
    if (neg)
        *neg = nn;
    if (zero)
        *zero = nz;
}

size_t tsg_sparse_factor_nnz(const tsg_sparse_factor *f)
{
    return (size_t)f->c.lnz;
}
