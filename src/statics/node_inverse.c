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

static tsg_status node_loads(const tsg_eqmat *e, const double *t_given, size_t nslots,
                             const tsg_node_slot *slots, const double *f_base,
                             const tsg_inverse_options *opt, double *x, double *t,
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
    if (nslots == 0 || !slots) {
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
    st = node_loads(e, t_given, nslots, slots, f_base, opt, x, t, info, &d);
    tsg_inverse_tell(&d, st, message, msglen);
    return st;
}
