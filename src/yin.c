/* The unloaded anti-prism from Yin's equations (thesis Section 3.4,
   eqs. 3.11-3.25, with MODEL.md errata 1-2), solved with GSL's hybridsj
   multiroot solver and the analytic Jacobian.  The only file that includes
   gsl_multiroots.h. */
#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multiroots.h>

#include "tsg_model.h"
#include "tsg_solve.h"

typedef struct {
    double kT, kB, kL, L0, RT0, RB0, Ls, sg2, cdiff;
} yin_params;

/* eqs. 3.16-3.18 in the unknowns x = (R_B, R_T, L) */
static int yin_f(const gsl_vector *x, void *data, gsl_vector *f)
{
    const yin_params *p = data;
    double RB = gsl_vector_get(x, 0), RT = gsl_vector_get(x, 1), L = gsl_vector_get(x, 2);
    double rad = p->Ls * p->Ls + 2 * RB * RT * p->cdiff;
    if (!(L > 0) || !(rad > 0))
        return GSL_EDOM;
    gsl_vector_set(f, 0, p->kL * (1 - p->L0 / L) * RB - 2 * p->kT * (RT - p->RT0) * p->sg2);
    gsl_vector_set(f, 1, p->kL * (1 - p->L0 / L) * RT - 2 * p->kB * (RB - p->RB0) * p->sg2);
    gsl_vector_set(f, 2, L - sqrt(rad));
    return GSL_SUCCESS;
}

static int yin_df(const gsl_vector *x, void *data, gsl_matrix *J)
{
    const yin_params *p = data;
    double RB = gsl_vector_get(x, 0), RT = gsl_vector_get(x, 1), L = gsl_vector_get(x, 2);
    double rad = p->Ls * p->Ls + 2 * RB * RT * p->cdiff, sq;
    if (!(L > 0) || !(rad > 0))
        return GSL_EDOM;
    sq = sqrt(rad);
    gsl_matrix_set(J, 0, 0, p->kL * (1 - p->L0 / L));
    gsl_matrix_set(J, 0, 1, -2 * p->kT * p->sg2);
    gsl_matrix_set(J, 0, 2, p->kL * p->L0 / (L * L) * RB);
    gsl_matrix_set(J, 1, 0, -2 * p->kB * p->sg2);
    gsl_matrix_set(J, 1, 1, p->kL * (1 - p->L0 / L));
    gsl_matrix_set(J, 1, 2, p->kL * p->L0 / (L * L) * RT);
    gsl_matrix_set(J, 2, 0, -RT * p->cdiff / sq);
    gsl_matrix_set(J, 2, 1, -RB * p->cdiff / sq);
    gsl_matrix_set(J, 2, 2, 1);
    return GSL_SUCCESS;
}

static int yin_fdf(const gsl_vector *x, void *data, gsl_vector *f, gsl_matrix *J)
{
    int rc = yin_f(x, data, f);
    return rc != GSL_SUCCESS ? rc : yin_df(x, data, J);
}

tsg_status tsg_yin(const tsg_prism *pr, const tsg_options *o, double *q, double yin[4])
{
    const double n = (double)pr->n;
    const double gamma = 2 * M_PI / n;          /* eq. 3.15 */
    const double alpha = M_PI / 2 - M_PI / n;   /* eq. 3.19, erratum 2 */
    yin_params p;
    gsl_multiroot_function_fdf fdf;
    gsl_multiroot_fdfsolver *s;
    gsl_vector *x;
    double RB, RT, L, H, H2, scale;
    int iter = 0, rc = GSL_CONTINUE;
    size_t j;

    if (!pr || !o || !q || pr->n < 3)
        return TSG_EINVAL;
    p.kT = pr->k_top, p.kB = pr->k_bottom, p.kL = pr->k_lateral;
    p.L0 = pr->free_lateral, p.Ls = pr->strut_length;
    p.sg2 = sin(gamma / 2);
    p.RT0 = pr->free_top / (2 * p.sg2);    /* eq. 3.11 */
    p.RB0 = pr->free_bottom / (2 * p.sg2); /* eq. 3.12 */
    p.cdiff = cos(alpha + gamma) - cos(alpha);

    fdf.f = yin_f, fdf.df = yin_df, fdf.fdf = yin_fdf, fdf.n = 3, fdf.params = &p;
    x = gsl_vector_alloc(3);
    s = gsl_multiroot_fdfsolver_alloc(gsl_multiroot_fdfsolver_hybridsj, 3);
    if (!x || !s) {
        gsl_vector_free(x);
        gsl_multiroot_fdfsolver_free(s);
        return TSG_ENOMEM;
    }
    /* start from the free radii; L from eq. 3.18 there */
    {
        double rad = p.Ls * p.Ls + 2 * p.RB0 * p.RT0 * p.cdiff;
        gsl_vector_set(x, 0, p.RB0);
        gsl_vector_set(x, 1, p.RT0);
        gsl_vector_set(x, 2, rad > 0 ? sqrt(rad) : p.Ls);
    }
    scale = fmax(p.kL * p.Ls, fmax(p.kT, p.kB) * p.Ls);
    if (gsl_multiroot_fdfsolver_set(s, &fdf, x) != GSL_SUCCESS) {
        rc = GSL_EDOM;
    } else {
        while (rc == GSL_CONTINUE && iter++ < o->yin_max_iter) {
            if (gsl_multiroot_fdfsolver_iterate(s) != GSL_SUCCESS)
                break;
            rc = gsl_multiroot_test_residual(s->f, o->yin_tol * scale);
        }
    }
    RB = gsl_vector_get(s->x, 0);
    RT = gsl_vector_get(s->x, 1);
    L = gsl_vector_get(s->x, 2);
    gsl_multiroot_fdfsolver_free(s);
    gsl_vector_free(x);
    if (rc != GSL_SUCCESS)
        return TSG_ENOCONV;
    H2 = p.Ls * p.Ls - RB * RB - RT * RT - 2 * RB * RT * p.sg2; /* eq. 3.22 */
    if (!(RB > 0) || !(RT > 0) || !(H2 > 0))
        return TSG_EDOMAIN;
    H = sqrt(H2);
    for (j = 0; j < pr->n; j++) {
        double top[3], *qj = q + TSG_QPS * j;
        double th = (double)j * gamma;
        qj[TSG_Q_A] = RB * cos(th);                   /* eq. 3.20 */
        qj[TSG_Q_B] = RB * sin(th);
        top[0] = RT * cos((double)(j + 1) * gamma + alpha); /* eq. 3.21, erratum 1 */
        top[1] = RT * sin((double)(j + 1) * gamma + alpha);
        top[2] = H;
        tsg_inverse_kinematics(qj[TSG_Q_A], qj[TSG_Q_B], top, &qj[TSG_Q_EPS],
                               &qj[TSG_Q_BETA]); /* eqs. 3.23-3.25 */
    }
    if (yin) {
        yin[0] = RB, yin[1] = RT, yin[2] = L, yin[3] = H;
    }
    return TSG_OK;
}
