/* SPDX-License-Identifier: MIT */
/* Helpers shared by the C tests, on top of test.h's checks: seeded random
   numbers, reading a whole file, reading a problem file (as it is, or with
   one piece of its text replaced), solving with a check that every step
   converged, and an independent inertia of the Hessian (GSL's symmetric
   eigensolver, not the library's LDL^T).  A failure to read or solve is a
   failed check naming the file and the library's message. */
#ifndef TSG_TEST_UTIL_H
#define TSG_TEST_UTIL_H

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_eigen.h>

#include "test.h"
#include "tsg.h"

/* ------------------------------------------------------ random numbers */

/* xorshift64* (Vigna, "An experimental exploration of Marsaglia's xorshift
   generators, scrambled", 2016): the same sequence on every run from the
   seed test_seed() sets (a test that does not call it starts from the one
   below). */
static uint64_t test_rng = 0x9e3779b97f4a7c15ull;

static __attribute__((unused)) void test_seed(uint64_t seed)
{
    test_rng = seed;
}

/* Uniform in [0, 1): the top 53 bits of the scrambled state. */
static __attribute__((unused)) double urand(void)
{
    test_rng ^= test_rng >> 12;
    test_rng ^= test_rng << 25;
    test_rng ^= test_rng >> 27;
    return (double)((test_rng * 0x2545f4914f6cdd1dull) >> 11) * 0x1.0p-53;
}

/* Uniform in [lo, hi). */
static __attribute__((unused)) double urange(double lo, double hi)
{
    return lo + (hi - lo) * urand();
}

/* ---------------------------------------------------------------- files */

/* The whole of the stream f, NUL-terminated, in a new string; *len receives
   its length (without the NUL).  NULL on a read error or out of memory, with
   errno set.  Reads streams that cannot seek (pipes, /dev/stdin) too. */
static __attribute__((unused)) char *slurp_stream(FILE *f, size_t *len)
{
    char *buf = NULL, *grown;
    size_t cap = 0, got;
    *len = 0;
    do {
        if (cap - *len < 4096) {
            cap = cap ? 2 * cap : 65536;
            grown = realloc(buf, cap + 1);
            if (!grown) {
                free(buf);
                errno = ENOMEM;
                return NULL;
            }
            buf = grown;
        }
        got = fread(buf + *len, 1, cap - *len, f);
        *len += got;
    } while (got > 0);
    if (ferror(f)) {
        free(buf);
        errno = errno ? errno : EIO;
        return NULL;
    }
    buf[*len] = '\0';
    return buf;
}

/* The whole file `path` (read as bytes), as slurp_stream(); NULL if it
   cannot be opened or read (errno says why). */
static __attribute__((unused)) char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    *len = 0;
    if (!f)
        return NULL;
    buf = slurp_stream(f, len);
    fclose(f);
    return buf;
}

/* ------------------------------------------------------------- problems */

/* The problem in file `path`, read by tsg_read_problem(); NULL, and one
   failed check with the reader's message, if it cannot be opened or read. */
static __attribute__((unused)) tsg_problem *load(const char *path)
{
    FILE *f = fopen(path, "r");
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    if (!f) {
        test_int(0, 1, "open %s: %s", path, strerror(errno));
        return NULL;
    }
    if (tsg_read_problem(f, path, &p, err, sizeof err) != TSG_OK) {
        test_int(0, 1, "read %s: %s", path, err);
        p = NULL;
    }
    fclose(f);
    return p;
}

/* The problem in file `path` with the first occurrence of the text `old`
   replaced by `new`, read under the name `name`; NULL, and one failed check
   saying why, if the file cannot be read, does not hold `old`, or the
   changed text is not a problem. */
static __attribute__((unused)) tsg_problem *load_edited(const char *path, const char *old,
                                                        const char *new, const char *name)
{
    size_t len, olen = strlen(old), nlen = strlen(new);
    char *text = slurp(path, &len), *at, *changed = NULL;
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    if (!text) {
        test_int(0, 1, "read %s: %s", path, strerror(errno));
        return NULL;
    }
    if (!(at = strstr(text, old))) {
        test_int(0, 1, "%s holds the text to replace, %s", path, old);
    } else if ((changed = malloc(len - olen + nlen + 1)) != NULL) {
        size_t head = (size_t)(at - text);
        memcpy(changed, text, head);
        memcpy(changed + head, new, nlen);
        memcpy(changed + head + nlen, at + olen, len - head - olen + 1);
        if (tsg_read_problem_string(changed, len - olen + nlen, name, &p, err, sizeof err) !=
            TSG_OK) {
            test_int(0, 1, "read %s with %s in place of %s: %s", path, new, old, err);
            p = NULL;
        }
    }
    free(changed);
    free(text);
    return p;
}

/* Solves p with its options; one check that tsg_solve() returns TSG_OK
   (every step converged and passed the verification), with the result's
   message.  Returns the result (NULL if tsg_solve made none). */
static __attribute__((unused)) tsg_result *solve_checked(tsg_problem *p, const char *label)
{
    tsg_result *r = NULL;
    char msg[256] = "";
    tsg_status st = tsg_solve(p, &r, msg, sizeof msg);
    test_int(st, TSG_OK, "%s: TSG_OK, every step converged and passed its checks (%s)", label,
             r ? tsg_result_message(r) : msg);
    return r;
}

/* ------------------------------------------------------------ geometry */

/* The planar rigid motion (a turn theta about z, then the shift (tx, ty))
   that best takes the n bases E and n tops A (xyz rows) onto RE and RA in
   least squares (Kabsch in the plane: the turn of the centred points'
   cross-covariance): a state with free bases is compared with a reference
   modulo that motion.  Moves a point (x, y) to (c x - s y + tx, s x + c y +
   ty), c = cos theta, s = sin theta. */
static __attribute__((unused)) void planar_fit(const double *E, const double *A, const double *RE,
                                               const double *RA, size_t n, double *theta,
                                               double *tx, double *ty)
{
    double cx = 0, cy = 0, rx = 0, ry = 0, sxx = 0, sxy = 0;
    size_t j, k;
    for (j = 0; j < n; j++)
        for (k = 0; k < 2; k++) {
            const double *P = k ? A : E, *R = k ? RA : RE;
            cx += P[3 * j], cy += P[3 * j + 1], rx += R[3 * j], ry += R[3 * j + 1];
        }
    cx /= 2.0 * (double)n, cy /= 2.0 * (double)n, rx /= 2.0 * (double)n, ry /= 2.0 * (double)n;
    for (j = 0; j < n; j++)
        for (k = 0; k < 2; k++) {
            const double *P = k ? A : E, *R = k ? RA : RE;
            double x = P[3 * j] - cx, y = P[3 * j + 1] - cy;
            double X = R[3 * j] - rx, Y = R[3 * j + 1] - ry;
            sxx += x * X + y * Y;
            sxy += x * Y - y * X;
        }
    *theta = atan2(sxy, sxx);
    *tx = rx - (cos(*theta) * cx - sin(*theta) * cy);
    *ty = ry - (sin(*theta) * cx + cos(*theta) * cy);
}

/* ------------------------------------------------------------ stability */

/* The number of negative eigenvalues of the Hessian of Pi (tsg_energy(),
   dense) at q under the load vector lv, restricted to the coordinates i with
   active[i] != 0 (Sylvester: the index of the stability class), from GSL's
   symmetric eigensolver; *rel_min receives the least |eigenvalue| over the
   largest.  0 with *rel_min = NaN if there is no active coordinate or no
   memory. */
static __attribute__((unused)) size_t hessian_negative(const tsg_model *m, const double *lv,
                                                       const double *q, const unsigned char *active,
                                                       double *rel_min)
{
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    double *H = malloc(nq * nq * sizeof *H), *A = malloc(nq * nq * sizeof *A), mx = 0,
           mn = HUGE_VAL;
    size_t na = 0, i, j, k, neg = 0;
    gsl_eigen_symm_workspace *ew = NULL;
    gsl_vector *ev = NULL;
    *rel_min = NAN;
    for (i = 0; i < nq; i++)
        na += active[i] != 0;
    if (H && A && na > 0 && (ew = gsl_eigen_symm_alloc(na)) && (ev = gsl_vector_alloc(na))) {
        gsl_matrix_view Av = gsl_matrix_view_array(A, na, na);
        tsg_energy(m, lv, q, NULL, NULL, H);
        for (i = 0, k = 0; i < nq; i++)
            if (active[i])
                for (j = 0; j < nq; j++)
                    if (active[j])
                        A[k++] = H[i * nq + j];
        gsl_eigen_symm(&Av.matrix, ev, ew);
        for (i = 0; i < na; i++) {
            double v = gsl_vector_get(ev, i);
            neg += v < 0;
            mx = fmax(mx, fabs(v));
            mn = fmin(mn, fabs(v));
        }
        *rel_min = mn / mx;
    }
    if (ew)
        gsl_eigen_symm_free(ew);
    if (ev)
        gsl_vector_free(ev);
    free(H);
    free(A);
    return neg;
}

#endif /* TSG_TEST_UTIL_H */
