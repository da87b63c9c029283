/* SPDX-License-Identifier: MIT */
/* What the minimiser backends (src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c)
   share: their scaled variables and bounds, and the sorting of the
   inequality constraints into those that move and those that must hold
   (src/solvers/backend.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/model_impl.h"
#include "solvers/backend.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

void tsg_backend_bounds(const tsg_model *m, double *lo, double *hi)
{
    const size_t nq = tsg_model_nq(m);
    size_t i;
    if (tsg_model_is_general(m)) {
        for (i = 0; i < nq; i++)
            lo[i] = -HUGE_VAL, hi[i] = HUGE_VAL;
        return;
    }
    memcpy(lo, tsg_model_lower(m), nq * sizeof *lo);
    memcpy(hi, tsg_model_upper(m), nq * sizeof *hi);
}

size_t tsg_backend_scale(const tsg_model *m, const unsigned char *active, const double *q,
                         const double *lo, const double *hi, double lmax, double *c, long *pos,
                         size_t *act, double *qc, double *x, double *xlo, double *xhi)
{
    const size_t nq = tsg_model_nq(m);
    size_t i, na = 0;
    tsg_model_coord_scales(m, lmax, c, NULL);
    for (i = 0; i < nq; i++) {
        pos[i] = -1;
        if (active[i]) {
            pos[i] = (long)na;
            act[na++] = i;
        }
    }
    for (i = 0; i < nq; i++)
        qc[i] = q[i];
    for (i = 0; i < na; i++) {
        const size_t a = act[i];
        qc[a] = fmin(fmax(qc[a], lo[a]), hi[a]);
        x[i] = qc[a] / c[a];
        /* HUGE_VAL is beyond Ipopt's default nlp_lower_bound_inf (-1e19) */
        xlo[i] = isfinite(lo[a]) ? lo[a] / c[a] : -HUGE_VAL;
        xhi[i] = isfinite(hi[a]) ? hi[a] / c[a] : HUGE_VAL;
    }
    return na;
}

int tsg_backend_constraint(const tsg_model *m, unsigned flags, const double *q, size_t k, double g,
                           const unsigned char *active, double tol, size_t *idx, double *val,
                           size_t *nnz, char *reason, size_t len)
{
    size_t e;
    int live = 0;
    *nnz = tsg_constraint_gradient(m, flags, q, k, idx, val);
    for (e = 0; e < *nnz; e++)
        live |= active[idx[e]] != 0;
    if (live)
        return 1;
    if (g < -tol) {
        snprintf(reason, len,
                 "constraint %zu is violated (%.3g) and moves with held coordinates only", k + 1,
                 g);
        return -1;
    }
    return 0;
}

int tsg_backend_equality(const tsg_model *m, const double *q, size_t i, double h,
                         const unsigned char *active, double tol, char *reason, size_t len)
{
    size_t idx[TSG_EQ_NNZ], e, nnz;
    double val[TSG_EQ_NNZ];
    nnz = tsg_equality_gradient(m, q, i, idx, val);
    for (e = 0; e < nnz; e++)
        if (active[idx[e]])
            return 1;
    if (fabs(h) > tol) {
        snprintf(reason, len,
                 "equality constraint %zu is violated (%.3g) and moves with held coordinates only",
                 i + 1, h);
        return -1;
    }
    return 0;
}

tsg_status tsg_backend_energy_scale(const tsg_model *m, const double *lv, const double *q,
                                    double *scale)
{
    if (tsg_model_is_general(m))
        return tsg_residual_nodes(m, lv, q, NULL, NULL, scale);
    return tsg_stab_energy(m, lv, q, scale);
}

tsg_status tsg_backend_residual(const tsg_model *m, const double *lv, const double *q, double *f,
                                double *scale)
{
    if (tsg_model_is_general(m))
        return tsg_residual_nodes(m, lv, q, f, scale, NULL);
    return tsg_residual(m, lv, q, f, scale);
}
