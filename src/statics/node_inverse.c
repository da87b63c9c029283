/* SPDX-License-Identifier: MIT */
/* Inverse analysis of a configuration of nodes and members: the loads in
   given slots (a force along a direction at a node, or of any direction)
   and the forces of the members whose force is not given (rigid struts)
   that balance the given member forces (the ties', from their laws at the
   configuration) at every free component: A_u t_u - S x = f - A_g t_g
   (A t = f: tsg_statics.h's balance of the member forces against the
   external loads),
   the equilibrium matrix's balance (Pellegrino and Calladine 1986), by the
   minimum-norm least squares of src/statics/inverse.c (docs/statics.md,
   Inverse analysis of node structures). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "statics/inverse_impl.h"
#include "statics/statics_impl.h"

size_t tsg_node_slot_unknowns(size_t nslots, const tsg_node_slot *slots)
{
    size_t i, n = 0;
    for (i = 0; slots && i < nslots; i++)
        n += slots[i].dir[0] == 0 && slots[i].dir[1] == 0 && slots[i].dir[2] == 0 ? 3 : 1;
    return n;
}

/* The balance's least squares; slots may be none when allow_none (the
   actuation: the unknowns are member forces only). */
static tsg_status node_loads(const tsg_eqmat *e, const double *t_given, size_t nslots,
                             const tsg_node_slot *slots, const double *f_base,
                             const tsg_inverse_options *opt, int allow_none, double *x, double *t,
                             tsg_inverse_info *info, tsg_inverse_why *d)
{
    tsg_inverse_options obuf;
    tsg_inverse_info ibuf;
    const tsg_framework *fw = tsg_eqmat_framework(e);
    const size_t *rows = tsg_eqmat_rows(e);
    const double *A = tsg_eqmat_matrix(e);
    size_t nf, b, n3, nu = 0, nx, ny, i, k, r, c;
    size_t *ucol = NULL, *rowof = NULL;
    double *B = NULL, *rhs = NULL, *y = NULL, *tt = NULL, *f = NULL, scale = 0, worst = 0,
           before = 0;
    tsg_status st;
    if (!info)
        info = &ibuf;
    memset(info, 0, sizeof *info);
    tsg_inverse_say(d, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!e || !t_given || !x || !t) {
        tsg_inverse_say(d, "no analysis, no member forces or no room for the answer (NULL)",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, d)))
        return TSG_EINVAL;
    if (!allow_none && (nslots == 0 || !slots)) {
        tsg_inverse_say(d, "no allowed load: give at least one load slot", TSG_INVERSE_NONE,
                        TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    b = fw->nmembers;
    n3 = 3 * fw->nnodes;
    nf = tsg_eqmat_summary(e)->nfree;
    for (i = 0; i < nslots; i++) {
        for (k = 0; k < 3; k++)
            if (!isfinite(slots[i].dir[k])) {
                tsg_inverse_say(d, "load slot: its direction is not finite", i, TSG_INVERSE_NONE,
                                slots[i].dir[k]);
                return TSG_EINVAL;
            }
        if (slots[i].node >= fw->nnodes) {
            tsg_inverse_say(d, "load slot names no node (index out of range)", i, TSG_INVERSE_NONE,
                            (double)slots[i].node + 1);
            return TSG_EINVAL;
        }
    }
    for (k = 0; k < b; k++)
        if (isnan(t_given[k]))
            nu++;
        else if (!isfinite(t_given[k])) {
            tsg_inverse_say(d, "a given member force is not finite", TSG_INVERSE_NONE,
                            TSG_INVERSE_NONE, t_given[k]);
            return TSG_EINVAL;
        }
    for (c = 0; f_base && c < n3; c++)
        if (!isfinite(f_base[c])) {
            tsg_inverse_say(d, "a given load is not finite", TSG_INVERSE_NONE, TSG_INVERSE_NONE,
                            f_base[c]);
            return TSG_EINVAL;
        }
    nx = tsg_node_slot_unknowns(nslots, slots);
    ny = nu + nx;
    st = TSG_ENOMEM;
    ucol = malloc(tsg_inverse_room(nu) * sizeof *ucol);
    rowof = malloc(tsg_inverse_room(n3) * sizeof *rowof);
    B = calloc(tsg_inverse_room(nf * ny), sizeof *B);
    rhs = calloc(tsg_inverse_room(nf), sizeof *rhs);
    y = malloc(tsg_inverse_room(ny) * sizeof *y);
    tt = malloc(tsg_inverse_room(b) * sizeof *tt);
    f = malloc(tsg_inverse_room(n3) * sizeof *f);
    if (!ucol || !rowof || !B || !rhs || !y || !tt || !f)
        goto out;
    for (c = 0; c < n3; c++)
        rowof[c] = (size_t)-1;
    for (r = 0; r < nf; r++)
        rowof[rows[r]] = r;
    /* B = [A_u | -S] column-major (nf x ny); rhs = f_base - A_g t_g */
    for (k = 0, i = 0; k < b; k++) {
        if (isnan(t_given[k])) {
            ucol[i] = k;
            for (r = 0; r < nf; r++)
                B[r + nf * i] = A[r * b + k];
            i++;
        } else {
            for (r = 0; r < nf; r++)
                rhs[r] -= A[r * b + k] * t_given[k];
            scale = fmax(scale, fabs(t_given[k]));
        }
    }
    for (r = 0; f_base && r < nf; r++) {
        rhs[r] += f_base[rows[r]];
        scale = fmax(scale, fabs(f_base[rows[r]]));
    }
    for (i = 0, c = nu; i < nslots; i++) {
        const double *dv = slots[i].dir;
        const double n = sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
        const size_t base = 3 * slots[i].node;
        for (k = 0; k < 3; k++) {
            if (n > 0) {
                if (rowof[base + k] != (size_t)-1)
                    B[rowof[base + k] + nf * c] = -dv[k] / n;
            } else {
                if (rowof[base + k] != (size_t)-1)
                    B[rowof[base + k] + nf * (c + k)] = -1;
            }
        }
        c += n > 0 ? 1 : 3;
    }
    for (r = 0; r < nf; r++)
        before = fmax(before, fabs(rhs[r]));
    if ((st = tsg_inverse_lstsq(nf, ny, B, rhs, opt->rank_eps, y, NULL, info)) != TSG_OK)
        goto out;
    /* the answer's residual, recomputed node by node (tsg_eqmat_balance) */
    memcpy(tt, t_given, b * sizeof *tt);
    for (i = 0; i < nu; i++)
        tt[ucol[i]] = y[i];
    memcpy(x, y + nu, nx * sizeof *x);
    if ((st = tsg_eqmat_balance(e, tt, f, NULL)) != TSG_OK)
        goto out;
    for (k = 0; k < b; k++)
        scale = fmax(scale, fabs(tt[k]));
    for (i = 0, c = 0; i < nslots; i++) {
        const double *dv = slots[i].dir;
        const double n = sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
        for (k = 0; k < 3; k++)
            f[3 * slots[i].node + k] -= n > 0 ? x[c] * dv[k] / n : x[c + k];
        for (k = 0; k < (n > 0 ? 1u : 3u); k++)
            scale = fmax(scale, fabs(x[c + k]));
        c += n > 0 ? 1 : 3;
    }
    for (r = 0; r < nf; r++)
        worst = fmax(worst, fabs(f[rows[r]] - (f_base ? f_base[rows[r]] : 0)));
    memcpy(t, tt, b * sizeof *t);
    info->nunknowns = ny;
    info->nequations = nf;
    info->residual_max = worst;
    info->residual_scale = scale;
    info->residual_rel = scale > 0 ? worst / scale : 0;
    info->residual_rel_before = scale > 0 ? before / scale : 0;
    info->exact = info->residual_rel <= opt->exact_rtol;
    st = TSG_OK;
out:
    tsg_inverse_say_failure(d, st);
    free(ucol);
    free(rowof);
    free(B);
    free(rhs);
    free(y);
    free(tt);
    free(f);
    return st;
}

tsg_status tsg_inverse_node_loads(const tsg_eqmat *e, const double *t_given, size_t nslots,
                                  const tsg_node_slot *slots, const double *f_base,
                                  const tsg_inverse_options *opt, double *x, double *t,
                                  tsg_inverse_info *info, char *message, size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_status st;
    d.item_name = "slot";
    st = node_loads(e, t_given, nslots, slots, f_base, opt, 0, x, t, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}

/* The sensitivity of the configuration of nodes to the chosen members'
   free lengths at an equilibrium (t the member forces, k the stiffnesses,
   INFINITY for the rigid members): the balance A(x) t = f linearised, with
   the rigid members' forces tau as unknowns and their lengths held,
       K dx + A_R dtau = sum_c k_c A_c dw_c,   A_R^T dx = 0,
   K = sum_m [k_m u u^T + (t_m / L_m)(I - u u^T)] on each member's end
   differences (the material stiffness of the elastic members and the
   geometric stiffness of every member; Guest 2006), on the free
   components.  The symmetric system [K, s A_R; s A_R^T, 0] (s the largest
   diagonal of K, so that every block is a stiffness and the rank rule is
   free of units) is solved in the minimum-norm least squares: with rigid
   motions (or mechanisms the prestress does not stiffen) in its null space,
   the sensitivity orthogonal to them. */
static tsg_status node_sensitivity(const tsg_eqmat *e, const double *k, const double *t, size_t nc,
                                   const size_t *chosen, const tsg_inverse_options *opt,
                                   double *sens, tsg_node_actuate_info *ai)
{
    const tsg_framework *fw = tsg_eqmat_framework(e);
    const size_t *rows = tsg_eqmat_rows(e);
    const double *A = tsg_eqmat_matrix(e), *len = tsg_eqmat_lengths(e);
    const size_t nf = tsg_eqmat_summary(e)->nfree, b = fw->nmembers, n3 = 3 * fw->nnodes;
    size_t nr = 0, n, m, r, c, a, q, i, j, *rowof = NULL, *rcol = NULL;
    double *M = NULL, *Mc = NULL, *rhs = NULL, *y = NULL, s = 0, worst = 0;
    tsg_inverse_info li;
    tsg_status st = TSG_ENOMEM;
    for (m = 0; m < b; m++)
        nr += isfinite(k[m]) ? 0u : 1u;
    n = nf + nr;
    rowof = malloc(tsg_inverse_room(n3) * sizeof *rowof);
    rcol = malloc(tsg_inverse_room(nr) * sizeof *rcol);
    M = calloc(tsg_inverse_room(n * n), sizeof *M);
    Mc = malloc(tsg_inverse_room(n * n) * sizeof *Mc);
    rhs = malloc(tsg_inverse_room(n) * sizeof *rhs);
    y = malloc(tsg_inverse_room(n) * sizeof *y);
    if (!rowof || !rcol || !M || !Mc || !rhs || !y)
        goto out;
    for (c = 0; c < n3; c++)
        rowof[c] = (size_t)-1;
    for (r = 0; r < nf; r++)
        rowof[rows[r]] = r;
    /* K, column-major n x n (symmetric) */
    for (m = 0; m < b; m++) {
        const double *pi = fw->xyz + 3 * fw->ends[2 * m], *pj = fw->xyz + 3 * fw->ends[2 * m + 1];
        const double km = isfinite(k[m]) ? k[m] : 0, g = t[m] / len[m];
        double u[3], Km[9];
        for (a = 0; a < 3; a++)
            u[a] = (pj[a] - pi[a]) / len[m];
        for (a = 0; a < 3; a++)
            for (q = 0; q < 3; q++)
                Km[3 * a + q] = km * u[a] * u[q] + g * ((a == q ? 1.0 : 0.0) - u[a] * u[q]);
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++)
                for (a = 0; a < 3; a++)
                    for (q = 0; q < 3; q++) {
                        const size_t ra = rowof[3 * fw->ends[2 * m + i] + a],
                                     cq = rowof[3 * fw->ends[2 * m + j] + q];
                        if (ra != (size_t)-1 && cq != (size_t)-1)
                            M[ra + n * cq] += (i == j ? 1.0 : -1.0) * Km[3 * a + q];
                    }
    }
    for (r = 0; r < nf; r++)
        s = fmax(s, fabs(M[r + n * r]));
    if (!(s > 0))
        s = 1;
    for (m = 0, c = 0; m < b; m++)
        if (!isfinite(k[m])) {
            rcol[c] = m;
            for (r = 0; r < nf; r++)
                M[r + n * (nf + c)] = M[(nf + c) + n * r] = s * A[r * b + m];
            c++;
        }
    for (i = 0; i < n3 * nc; i++)
        sens[i] = 0;
    ai->sens_rank = n, ai->sens_nnull = 0, ai->sens_residual = 0;
    for (c = 0; c < nc; c++) {
        double big = 0, res = 0;
        memcpy(Mc, M, n * n * sizeof *Mc);
        for (r = 0; r < n; r++)
            rhs[r] = r < nf ? k[chosen[c]] * A[r * b + chosen[c]] : 0;
        if ((st = tsg_inverse_lstsq(n, n, Mc, rhs, opt->rank_eps, y, NULL, &li)) != TSG_OK)
            goto out;
        ai->sens_rank = li.rank, ai->sens_nnull = li.nnull;
        /* the residual of the linear system: 0 unless the change of the
           free length is not in its range (a fold, an unstiffened mechanism) */
        for (r = 0; r < n; r++) {
            double row = -rhs[r];
            for (q = 0; q < n; q++)
                row += M[r + n * q] * y[q];
            res = fmax(res, fabs(row));
            big = fmax(big, fabs(rhs[r]));
        }
        worst = fmax(worst, big > 0 ? res / big : 0);
        for (r = 0; r < nf; r++)
            sens[rows[r] * nc + c] = y[r];
    }
    ai->sens_residual = worst;
    st = TSG_OK;
out:
    free(rowof);
    free(rcol);
    free(M);
    free(Mc);
    free(rhs);
    free(y);
    return st;
}

static tsg_status node_free_lengths(const tsg_eqmat *e, const double *k, const double *t_given,
                                    size_t nc, const size_t *chosen, const unsigned char *cable,
                                    const double *f_base, const tsg_inverse_options *opt,
                                    double *w0, double *t, double *sens, tsg_node_actuate_info *ai,
                                    tsg_inverse_why *d)
{
    tsg_inverse_options obuf;
    const tsg_framework *fw;
    const double *len;
    double *tg = NULL, dummy = 0;
    size_t b, c, u, m;
    tsg_status st;
    memset(ai, 0, sizeof *ai);
    tsg_inverse_say(d, "", TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
    if (!e || !k || !t_given || !w0 || !t) {
        tsg_inverse_say(d, "no analysis, stiffnesses, member forces or room for the answer (NULL)",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    if (!(opt = tsg_inverse_opts(opt, &obuf, d)))
        return TSG_EINVAL;
    fw = tsg_eqmat_framework(e);
    len = tsg_eqmat_lengths(e);
    b = fw->nmembers;
    if (nc == 0 || !chosen) {
        tsg_inverse_say(d, "no tie chosen: give the ties whose free lengths may change",
                        TSG_INVERSE_NONE, TSG_INVERSE_NONE, NAN);
        return TSG_EINVAL;
    }
    for (c = 0; c < nc; c++) {
        if (chosen[c] >= b) {
            tsg_inverse_say(d, "chosen member out of range", c, TSG_INVERSE_NONE,
                            (double)chosen[c] + 1);
            return TSG_EINVAL;
        }
        if (!(k[chosen[c]] > 0) || !isfinite(k[chosen[c]])) {
            tsg_inverse_say(d, "a chosen member has no finite stiffness (a rigid strut)", c,
                            TSG_INVERSE_NONE, k[chosen[c]]);
            return TSG_EINVAL;
        }
        for (u = 0; u < c; u++)
            if (chosen[u] == chosen[c]) {
                tsg_inverse_say(d, "a member chosen twice", c, TSG_INVERSE_NONE,
                                (double)chosen[c] + 1);
                return TSG_EINVAL;
            }
    }
    if (!(tg = malloc(tsg_inverse_room(b) * sizeof *tg))) {
        st = TSG_ENOMEM;
        goto out;
    }
    memcpy(tg, t_given, b * sizeof *tg);
    for (c = 0; c < nc; c++)
        tg[chosen[c]] = NAN;
    st = node_loads(e, tg, 0, NULL, f_base, opt, 1, &dummy, t, &ai->fit, d);
    if (st != TSG_OK)
        goto out;
    for (c = 0; c < nc; c++) {
        m = chosen[c];
        w0[c] = len[m] - t[m] / k[m];
        if (cable && cable[m] && t[m] < -opt->exact_rtol * ai->fit.residual_scale) {
            tsg_inverse_say(d, "a cable would have to push", c, TSG_INVERSE_NONE, t[m]);
            st = TSG_EINVAL;
            goto out;
        }
        if (w0[c] < 0) {
            tsg_inverse_say(d, "a chosen tie would need a negative free length", c,
                            TSG_INVERSE_NONE, w0[c]);
            st = TSG_EINVAL;
            goto out;
        }
    }
    /* the sensitivity of an equilibrium: where the configuration is one */
    if (sens && ai->fit.exact) {
        if ((st = node_sensitivity(e, k, t, nc, chosen, opt, sens, ai)) != TSG_OK)
            goto out;
        ai->have_sens = 1;
    }
    st = TSG_OK;
out:
    tsg_inverse_say_failure(d, st);
    free(tg);
    return st;
}

tsg_status tsg_inverse_node_free_lengths(const tsg_eqmat *e, const double *k, const double *t_given,
                                         size_t nchosen, const size_t *chosen,
                                         const unsigned char *cable, const double *f_base,
                                         const tsg_inverse_options *opt, double *w0, double *t,
                                         double *sens, tsg_node_actuate_info *info, char *message,
                                         size_t msglen)
{
    tsg_inverse_why d = { TSG_INVERSE_NONE, NULL, TSG_INVERSE_NONE, NAN, "" };
    tsg_node_actuate_info ibuf;
    tsg_status st;
    d.item_name = "chosen tie";
    st = node_free_lengths(e, k, t_given, nchosen, chosen, cable, f_base, opt, w0, t, sens,
                           info ? info : &ibuf, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}
