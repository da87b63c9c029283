/* The sparse symmetric-indefinite factorisation of src/sparse.h with
   CHOLMOD (SuiteSparse): AMD ordering and symbolic analysis once, simplicial
   LDL^T per factorisation, and the inertia from the signs of D.  The only
   file that includes cholmod.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <suitesparse/cholmod.h>

#include "sparse.h"

struct tsg_sparse_factor {
    cholmod_common c;
    int started;
    size_t nq;
    cholmod_sparse *A;     /* the lower triangle handed to CHOLMOD */
    cholmod_factor *L;     /* symbolic, then numeric LDL^T */
    cholmod_dense *B, *X, *Y, *E; /* right-hand side, solution, workspaces */
    unsigned char *active; /* nq: the mask of the last factorisation */
    int zero_pivot;        /* the last factorisation met D(k,k) = 0 */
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
    free(f->active);
    free(f);
}

tsg_sparse_factor *tsg_sparse_factor_alloc(const tsg_sparse_hessian *h)
{
    tsg_sparse_factor *f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->nq = h->nq;
    f->active = malloc(h->nq ? h->nq : 1);
    if (!f->active || !cholmod_start(&f->c)) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    f->started = 1;
    /* the library prints nothing: CHOLMOD reports through c.status */
    f->c.print = 0;
    f->c.error_handler = NULL;
    /* LDL^T (not LL^T, which needs a positive definite matrix), simplicial
       (CHOLMOD's supernodal factorisation is LL^T only), one AMD ordering */
    f->c.supernodal = CHOLMOD_SIMPLICIAL;
    f->c.final_ll = 0;
    f->c.nmethods = 1;
    f->c.method[0].ordering = CHOLMOD_AMD;
    f->c.postorder = 1;
    f->A = cholmod_allocate_sparse(h->nq, h->nq, h->nnz, 1, 1, -1, CHOLMOD_REAL, &f->c);
    f->B = cholmod_zeros(h->nq, 1, CHOLMOD_REAL, &f->c);
    if (!f->A || !f->B) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    memcpy(f->A->p, h->colptr, (h->nq + 1) * sizeof *h->colptr);
    memcpy(f->A->i, h->rowind, h->nnz * sizeof *h->rowind);
    f->L = cholmod_analyze(f->A, &f->c);
    if (!f->L || f->c.status < CHOLMOD_OK) {
        tsg_sparse_factor_free(f);
        return NULL;
    }
    return f;
}

tsg_status tsg_sparse_factorise(tsg_sparse_factor *f, const tsg_sparse_hessian *h,
                                const unsigned char *active, double shift, double *big_out,
                                double *pmin_out, double *pmax_out)
{
    const int *cp = h->colptr, *ri = h->rowind;
    double *ax = f->A->x, big = 0, pmin = HUGE_VAL, pmax = 0;
    const double *lx;
    const int *lp, *perm;
    size_t c, k;
    for (c = 0; c < h->nq; c++)
        f->active[c] = !active || active[c];
    /* A's values (inactive rows and columns zero), then the diagonal of the
       inactive coordinates once the largest |entry| is known */
    for (c = 0; c < h->nq; c++)
        for (k = (size_t)cp[c]; k < (size_t)cp[c + 1]; k++) {
            double v = 0, a;
            if (f->active[c] && f->active[ri[k]])
                v = h->val[k] + (k == (size_t)cp[c] ? shift : 0);
            ax[k] = v;
            a = fabs(v);
            if (a > big || a != a) /* a NaN propagates to big */
                big = a;
        }
    if (big_out)
        *big_out = big;
    if (!(big > 0) || !isfinite(big))
        return TSG_ESINGULAR;
    for (c = 0; c < h->nq; c++)
        if (!f->active[c])
            ax[cp[c]] = big; /* an inactive coordinate stays put */
    f->c.status = CHOLMOD_OK;
    if (!cholmod_factorize(f->A, f->L, &f->c) && f->c.status == CHOLMOD_OUT_OF_MEMORY)
        return TSG_ENOMEM;
    if (f->c.status < CHOLMOD_OK)
        return f->c.status == CHOLMOD_OUT_OF_MEMORY ? TSG_ENOMEM : TSG_ESINGULAR;
    /* simplicial LDL^T: D(k,k) is the first entry of column k of L, and row k
       of the permuted matrix is row Perm[k] of A */
    f->zero_pivot = f->L->minor < f->L->n;
    lp = f->L->p, lx = f->L->x, perm = f->L->Perm;
    for (k = 0; k < h->nq; k++)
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
    size_t i;
    memcpy(f->B->x, b, f->nq * sizeof *b);
    if (f->zero_pivot)
        return TSG_ESINGULAR;
    if (!cholmod_solve2(CHOLMOD_A, f->L, f->B, NULL, &f->X, NULL, &f->Y, &f->E, &f->c))
        return f->c.status == CHOLMOD_OUT_OF_MEMORY ? TSG_ENOMEM : TSG_ESINGULAR;
    xx = f->X->x;
    for (i = 0; i < f->nq; i++) {
        if (!isfinite(xx[i]))
            return TSG_ESINGULAR;
        x[i] = xx[i];
    }
    return TSG_OK;
}

void tsg_sparse_inertia(const tsg_sparse_factor *f, double zero_tol, size_t *neg,
                        size_t *zero)
{
    const int *lp = f->L->p, *perm = f->L->Perm;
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
