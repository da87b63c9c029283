/* SPDX-License-Identifier: MIT */
/* The GSL half of src/linalg/dense.h (src/linalg/dense_gsl.c): the library
   turns GSL's aborting error handler off itself, so that this program,
   which never calls gsl_set_error_handler_off(), gets a status back from
   a GSL error instead of an abort; and LU, QR, SVD and the symmetric
   eigenproblem against values computed by hand. */
#include <math.h>
#include <string.h>

#include "linalg/dense.h"
#include "test.h"

/* Round-off of these 2 x 2 and 3 x 3 computations: a few ulps of 1. */
#define TOL 1e-14

/* A singular system: GSL's LU solve reports "matrix is singular" to its
   error handler, whose default prints and aborts the program. */
static void singular_reported(void)
{
    double a[4] = { 1, 2, 2, 4 }, b[2] = { 1, 1 }, x[2];
    size_t perm[2];
    int sign = 0;
    test_int(tsg_lu_factor(a, 2, perm, &sign), 0,
             "LU of the singular [1 2; 2 4] factorises (U has a zero pivot)");
    test_int(tsg_lu_solve(a, 2, perm, b, x), -1,
             "its solve returns -1, GSL's error handler being off (the program did not abort)");
}

/* [2 1; 1 3] x = [3; 5] by hand: x = (4/5, 7/5); det = 5, the LU's
   sign times its diagonal's product. */
static void lu_by_hand(void)
{
    double a[4] = { 2, 1, 1, 3 }, b[2] = { 3, 5 }, x[2];
    size_t perm[2];
    int sign = 0;
    test_int(tsg_lu_factor(a, 2, perm, &sign), 0, "LU of [2 1; 1 3]");
    test_abs(sign * a[0] * a[3], 5, TOL, "det [2 1; 1 3] from the LU");
    test_int(tsg_lu_solve(a, 2, perm, b, x), 0, "LU solve");
    test_abs(x[0], 0.8, TOL, "x1 of [2 1; 1 3] x = [3; 5]");
    test_abs(x[1], 1.4, TOL, "x2");
}

/* QR of the 3 x 1 column (3, 0, 4): R = (+-5, 0, 0), Q orthogonal with
   its first column +-(3, 0, 4)/5. */
static void qr_by_hand(void)
{
    double t[3] = { 3, 0, 4 }, tau[1], q[9], r[3], orth = 0;
    size_t i, j, k;
    test_int(tsg_qr(t, 3, 1, tau, q, r), 0, "QR of (3, 0, 4)");
    test_abs(fabs(r[0]), 5, TOL, "|R_11| = |(3, 0, 4)| = 5");
    test_abs(fabs(r[1]) + fabs(r[2]), 0, TOL, "R below its diagonal is zero");
    test_abs(q[0] * r[0], 3, TOL, "Q_11 R_11 = 3");
    test_abs(q[6] * r[0], 4, TOL, "Q_31 R_11 = 4");
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            double d = 0;
            for (k = 0; k < 3; k++)
                d += q[k * 3 + i] * q[k * 3 + j];
            orth = fmax(orth, fabs(d - (i == j)));
        }
    test_abs(orth, 0, TOL, "Q^T Q = I");
}

/* SVD of [3 0; 4 5]: A^T A = [25 20; 20 25], eigenvalues 45 and 5, so the
   singular values are 3 sqrt 5 and sqrt 5, descending; U S V^T = A. */
static void svd_by_hand(void)
{
    const double a0[4] = { 3, 0, 4, 5 };
    double a[4], v[4], s[2], work[2], err = 0;
    size_t i, j;
    memcpy(a, a0, sizeof a);
    test_int(tsg_svd(a, 2, 2, v, s, work), 0, "SVD of [3 0; 4 5]");
    test_abs(s[0], 3 * sqrt(5.0), 10 * TOL, "largest singular value 3 sqrt 5");
    test_abs(s[1], sqrt(5.0), 10 * TOL, "least singular value sqrt 5");
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++)
            err = fmax(err, fabs(a[i * 2] * s[0] * v[j * 2] + a[i * 2 + 1] * s[1] * v[j * 2 + 1] -
                                 a0[i * 2 + j]));
    test_abs(err, 0, 10 * TOL, "U S V^T = A");
}

/* [2 1; 1 2]: eigenvalues 1 and 3, ascending, eigenvectors (1, -1)/sqrt 2
   and (1, 1)/sqrt 2 up to sign. */
static void eigen_by_hand(void)
{
    double a[4] = { 2, 1, 1, 2 }, e[2], v[4];
    tsg_eigen_ws *ws = tsg_eigen_ws_alloc(2);
    test_int(ws != NULL, 1, "eigen workspace of order 2");
    if (!ws)
        return;
    test_int(tsg_symm_eigen(a, 2, e, v, ws), 0, "eigenproblem of [2 1; 1 2]");
    test_abs(e[0], 1, TOL, "least eigenvalue 1");
    test_abs(e[1], 3, TOL, "largest eigenvalue 3");
    test_abs(v[0] * v[2], -0.5, TOL, "its first eigenvector: v1 v2 = -1/2, (1, -1)/sqrt 2");
    test_abs(v[1] * v[3], 0.5, TOL, "the second: (1, 1)/sqrt 2");
    tsg_eigen_ws_free(ws);
    tsg_eigen_ws_free(NULL);
}

int main(void)
{
    singular_reported();
    lu_by_hand();
    qr_by_hand();
    svd_by_hand();
    eigen_by_hand();
    return test_summary("gsl");
}
