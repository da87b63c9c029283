/* The stability class of a large structure from the inertia of its sparse
   Hessian (src/sparse.h): Sylvester's law of inertia on CHOLMOD's LDL^T,
   with the rigid motions removed by holding their gauge coordinates (at an
   equilibrium the rigid tangents are null vectors of the Hessian, so the
   held and the projected Hessians have the same inertia). */
#include "sparse.h"
#include "tsg_solve.h"
#include "tsg_verify.h"

tsg_status tsg_sparse_stability(const tsg_model *m, const double *lv, const double *q,
                                unsigned rigid, double eig_tol, tsg_sparse_hessian *h,
                                tsg_sparse_factor *f, double *T, unsigned char *mask,
                                tsg_stab_class *cls, size_t *index)
{
    const size_t n = tsg_model_nstruts(m);
    size_t gauge[3], ng = 0, nr = 0, j, c, neg = 0, zero = 0;
    double pmin = 0, pmax = 0;
    tsg_status st;
    *index = 0;
    *cls = TSG_STAB_UNKNOWN;
    if (rigid) {
        ng = tsg_rigid_gauge(m, q, rigid, T, gauge);
        if (ng == 0)
            return TSG_ESINGULAR;
    }
    for (j = 0; j < n; j++)
        for (c = 0; c < TSG_QPS; c++) {
            mask[TSG_QPS * j + c] = !(tsg_model_fixed(m, j) & (1u << c));
            nr += mask[TSG_QPS * j + c];
        }
    for (c = 0; c < ng; c++) {
        nr -= mask[gauge[c]];
        mask[gauge[c]] = 0;
    }
    if (nr == 0)
        return TSG_OK;
    st = tsg_sparse_assemble(m, lv, q, h, NULL, NULL);
    if (st == TSG_OK)
        st = tsg_sparse_factorise(f, h, mask, 0, NULL, &pmin, &pmax);
    if (st == TSG_ESINGULAR || (st == TSG_OK && !(pmin > 0))) {
        *cls = TSG_STAB_SINGULAR; /* a zero matrix, or an exactly zero pivot */
        return TSG_OK;
    }
    if (st != TSG_OK)
        return st;
    tsg_sparse_inertia(f, eig_tol, &neg, &zero);
    *index = neg;
    *cls = zero ? TSG_STAB_SINGULAR
                : neg == 0 ? TSG_STAB_MINIMUM : neg == nr ? TSG_STAB_MAXIMUM : TSG_STAB_SADDLE;
    return TSG_OK;
}
