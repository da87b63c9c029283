/* SPDX-License-Identifier: MIT */
/* What the minimiser backends (src/solvers/backend_nlopt.c, src/solvers/backend_ipopt.c)
   share: their scaled variables and bounds, and the sorting of the
   inequality constraints into those that move and those that must hold
   (src/solvers/backend.h). */
#include <math.h>
#include <stdio.h>

#include "core/model_impl.h"
#include "solvers/backend.h"
#include "tsg_energy.h"

size_t tsg_backend_scale(const tsg_model *m, const unsigned char *active, const double *q,
                         double lmax, double *c, long *pos, size_t *act, double *qc, double *x,
                         double *xlo, double *xhi)
{
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    const size_t nq = TSG_QPS * tsg_model_nstruts(m);
    size_t i, na = 0;
    for (i = 0; i < nq; i++) {
        c[i] = tsg_coord_scale(i, lmax);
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
