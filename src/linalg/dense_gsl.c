/* SPDX-License-Identifier: MIT */
/* The dense linear algebra of src/linalg/dense.h that GSL does: LU, QR, the
   SVD and the symmetric eigenproblem with vectors.  The only file that
   includes GSL's headers, and the one place where GSL's aborting error
   handler is turned off. */
#include <pthread.h>
#include <stdlib.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "linalg/dense.h"

/* GSL's default error handler prints and aborts; the library never does
   either, so it is turned off before the first call into GSL, once (the
   handler is a global of the process). */
static pthread_once_t handler_once = PTHREAD_ONCE_INIT;

static void handler_off(void)
{
    gsl_set_error_handler_off();
}

static void gsl_ready(void)
{
    pthread_once(&handler_once, handler_off);
}

int tsg_lu_factor(double *a, size_t n, size_t *perm, int *sign)
{
    gsl_matrix_view A = gsl_matrix_view_array(a, n, n);
    gsl_permutation p = { n, perm };
    gsl_ready();
    return gsl_linalg_LU_decomp(&A.matrix, &p, sign) == GSL_SUCCESS ? 0 : -1;
}

int tsg_lu_solve(const double *a, size_t n, const size_t *perm, const double *b, double *x)
{
    gsl_matrix_const_view A = gsl_matrix_const_view_array(a, n, n);
    gsl_permutation p = { n, (size_t *)perm }; /* read only */
    gsl_vector_const_view bv = gsl_vector_const_view_array(b, n);
    gsl_vector_view xv = gsl_vector_view_array(x, n);
    gsl_ready();
    return gsl_linalg_LU_solve(&A.matrix, &p, &bv.vector, &xv.vector) == GSL_SUCCESS ? 0 : -1;
}

int tsg_qr(double *t, size_t m, size_t k, double *tau, double *q, double *r)
{
    gsl_matrix_view T = gsl_matrix_view_array(t, m, k);
    gsl_matrix_view Q = gsl_matrix_view_array(q, m, m);
    gsl_matrix_view R = gsl_matrix_view_array(r, m, k);
    gsl_vector_view tv = gsl_vector_view_array(tau, m < k ? m : k);
    gsl_ready();
    return gsl_linalg_QR_decomp(&T.matrix, &tv.vector) == GSL_SUCCESS &&
                   gsl_linalg_QR_unpack(&T.matrix, &tv.vector, &Q.matrix, &R.matrix) == GSL_SUCCESS
               ? 0
               : -1;
}

int tsg_svd(double *a, size_t m, size_t n, double *v, double *s, double *work)
{
    gsl_matrix_view U = gsl_matrix_view_array(a, m, n);
    gsl_matrix_view V = gsl_matrix_view_array(v, n, n);
    gsl_vector_view S = gsl_vector_view_array(s, n);
    gsl_vector_view W = gsl_vector_view_array(work, n);
    gsl_ready();
    return gsl_linalg_SV_decomp(&U.matrix, &V.matrix, &S.vector, &W.vector) == GSL_SUCCESS ? 0 : -1;
}

struct tsg_eigen_ws {
    gsl_eigen_symmv_workspace *w;
};

tsg_eigen_ws *tsg_eigen_ws_alloc(size_t n)
{
    tsg_eigen_ws *ws = malloc(sizeof *ws);
    gsl_ready();
    if (!ws)
        return NULL;
    ws->w = gsl_eigen_symmv_alloc(n);
    if (!ws->w) {
        free(ws);
        return NULL;
    }
    return ws;
}

void tsg_eigen_ws_free(tsg_eigen_ws *ws)
{
    if (!ws)
        return;
    gsl_eigen_symmv_free(ws->w);
    free(ws);
}

int tsg_symm_eigen(double *a, size_t n, double *eval, double *evec, tsg_eigen_ws *ws)
{
    gsl_matrix_view A = gsl_matrix_view_array(a, n, n);
    gsl_matrix_view V = gsl_matrix_view_array(evec, n, n);
    gsl_vector_view e = gsl_vector_view_array(eval, n);
    gsl_ready();
    if (gsl_eigen_symmv(&A.matrix, &e.vector, &V.matrix, ws->w) != GSL_SUCCESS)
        return -1;
    gsl_eigen_symmv_sort(&e.vector, &V.matrix, GSL_EIGEN_SORT_VAL_ASC);
    return 0;
}
