/* SPDX-License-Identifier: MIT */
/* Writing load paths: JSON, CSV series and a readable report
   (docs/path.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "io/out.h"
#include "tsg_energy.h"
#include "tsg_follower.h"
#include "tsg_path.h"
#include "tsg_verify.h"

/* Heights of the tops (a structure of nodes: of each strut's second
   node), tie lengths and tensions of state q. */
static void series(const tsg_model *m, const double *q, double *z, double *len, double *ten)
{
    size_t n = tsg_model_nstruts(m), j, i;
    const int general = tsg_model_is_general(m);
    double *A = malloc((general ? 3 * tsg_model_nnodes(m) : 3 * n) * sizeof *A + 1);
    if (A) {
        if (general)
            tsg_model_node_positions(m, q, A);
        else
            tsg_model_points(m, q, NULL, A);
        for (j = 0; j < n; j++) {
            size_t nd[2] = { j, j };
            if (general)
                tsg_model_strut_nodes(m, j, nd);
            z[j] = A[3 * nd[1] + 2];
        }
        free(A);
    }
    tsg_model_tie_lengths(m, q, len);
    for (i = 0; i < tsg_model_nties(m); i++)
        ten[i] = tsg_tie_tension(tsg_model_tie(m, i), len[i]);
}

/* What a path on a structure of nodes and members does and does not. */
static const char nodes_note[] =
    "structure of nodes and members: pseudo-arclength continuation on its coordinates and the "
    "multipliers of its equality constraints, Newton on the bordered KKT system (LU); "
    "stability from the Hessian of the Lagrangian on the constraints' tangent space; events "
    "slack, floor (a node not supported in z reaching z = 0), strut and tie contact, fold and "
    "bifurcation, and after a fold the snap-through (SLSQP or Ipopt with the equality "
    "constraints, then Newton on the KKT system); the switch to a crossing branch and the "
    "floor as a constraint (solver.ground) are the thesis format's only";

/* What a path with follower loads is and is not (tsg_path_conservative). */
static const char follower_note[] =
    "non-conservative (follower load): Newton on the residuals with their non-symmetric "
    "Jacobian (LU); no potential, so no Pi and no stability class (the eigenvalues of a "
    "non-symmetric stiffness, or of its symmetric part, are no static test of stability: "
    "that needs the structure's masses); det sign of the tangent stiffness per point";

/* A state of a structure of nodes at load factor lambda (docs/path.md):
   its nodes, each strut's axial force (compression positive), the
   reactions at the supported nodes, from the verification
   (tsg_verify_nodes, the numbers solve's states carry), its nodal
   imbalance, and q as a flat list. */
static void json_node_state(FILE *out, const tsg_model *m, const double *q, double lambda)
{
    const size_t nn = tsg_model_nnodes(m), n = tsg_model_nstruts(m), nq = tsg_model_nq(m);
    const size_t nlv = TSG_LV * tsg_model_nbodies(m), ne = tsg_model_neq(m);
    double *x = malloc((6 * nn + n + nlv + ne + 1) * sizeof *x), *R = x ? x + 3 * nn : NULL,
           *N = R ? R + 3 * nn : NULL, *lv = N ? N + n : NULL, *mu = lv ? lv + nlv : NULL;
    tsg_node_check c;
    size_t j, listed = 0;
    fputs(", \"q\": ", out);
    tsg_json_nums(out, q, nq);
    if (!x || tsg_model_load_vector(m, lambda, q, lv) != TSG_OK ||
        tsg_verify_nodes(m, lv, q, NULL, mu, x, N, R, &c) != TSG_OK) {
        fputs(", \"nodes\": null, \"struts\": null, \"reactions\": null", out);
        free(x);
        return;
    }
    fputs(", \"nodes\": ", out);
    tsg_json_matrix(out, x, nn, 3);
    fputs(", \"struts\": [", out);
    for (j = 0; j < n; j++) {
        size_t nd[2];
        tsg_model_strut_nodes(m, j, nd);
        fprintf(out, "%s{\"nodes\": [%zu, %zu], \"force\": ", j ? ", " : "", nd[0] + 1, nd[1] + 1);
        tsg_json_num(out, N[j]);
        fputc('}', out);
    }
    fputs("], \"reactions\": [", out);
    for (j = 0; j < nn; j++)
        if (tsg_model_supported(m, j)) {
            fprintf(out, "%s{\"node\": %zu, \"force\": ", listed++ ? ", " : "", j + 1);
            tsg_json_nums(out, R + 3 * j, 3);
            fputc('}', out);
        }
    fputs("], \"nodal_imbalance\": ", out);
    tsg_json_num(out, c.nodal_imbalance);
    fputs(", \"reaction_balance\": ", out);
    tsg_json_num(out, c.reaction_balance);
    fputs(", \"residual_scale\": ", out);
    tsg_json_num(out, c.residual_scale);
    free(x);
}

static void json_event(FILE *out, const tsg_model *m, const tsg_event *e, size_t nq,
                       int conservative)
{
    fprintf(out, "    {\"kind\": \"%s\", \"load_factor\": ", tsg_event_kind_name(e->kind));
    tsg_json_num(out, e->load_factor);
    fprintf(out, ", \"after_point\": %zu, \"located\": %s, \"arclength\": ", e->point,
            e->located ? "true" : "false");
    tsg_json_num(out, e->arclength);
    fprintf(out, ", \"branch\": %zu, \"branch_from\": ", e->branch);
    tsg_json_num(out, e->branch_from);
    if (conservative)
        fprintf(out, ", \"stability\": \"%s\", \"negative_eigenvalues\": %zu",
                tsg_stab_class_name(e->state_class), e->state_index);
    else
        fputs(", \"stability\": null, \"negative_eigenvalues\": null", out);
    if (e->kind == TSG_EVENT_SLACK)
        fprintf(out, ", \"tie\": \"%s\"", tsg_model_tie(m, e->which)->name);
    if (e->kind == TSG_EVENT_GROUND || e->kind == TSG_EVENT_LIFTOFF)
        fprintf(out, ", \"%s\": %zu", tsg_model_is_general(m) ? "node" : "strut", e->which + 1);
    if (e->kind == TSG_EVENT_STRUT_CONTACT) /* a node state has its own "struts" */
        fprintf(out, ", \"%s\": [%zu, %zu]", tsg_model_is_general(m) ? "strut_pair" : "struts",
                e->which + 1, e->other + 1);
    if (e->kind == TSG_EVENT_TIE_CONTACT)
        fprintf(out, ", \"tie\": \"%s\", \"strut\": %zu", tsg_model_tie(m, e->which)->name,
                e->other + 1);
    if (e->kind == TSG_EVENT_STRUT_CONTACT || e->kind == TSG_EVENT_TIE_CONTACT) {
        fputs(", \"threshold\": ", out);
        tsg_json_num(out, e->threshold);
    }
    fputs(", \"value\": ", out);
    tsg_json_num(out, e->value);
    fputs(", \"pi\": ", out);
    tsg_json_num(out, e->pi);
    if (tsg_model_is_general(m)) {
        const size_t nt = tsg_model_nties(m);
        double *len = malloc((2 * nt + 1) * sizeof *len), *ten = len ? len + nt : NULL;
        if (len) {
            size_t i;
            tsg_model_tie_lengths(m, e->q, len);
            for (i = 0; i < nt; i++)
                ten[i] = tsg_tie_tension(tsg_model_tie(m, i), len[i]);
            fputs(", \"tie_length\": ", out);
            tsg_json_nums(out, len, nt);
            fputs(", \"tie_tension\": ", out);
            tsg_json_nums(out, ten, nt);
            free(len);
        }
        json_node_state(out, m, e->q, e->load_factor);
        nq = tsg_model_nq(m);
    } else {
        fputs(", \"q\": ", out);
        tsg_json_matrix(out, e->q, nq / TSG_QPS, TSG_QPS);
    }
    if (e->top_up) {
        fputs(", \"ground_force\": ", out);
        tsg_json_nums(out, e->top_up, nq / TSG_QPS);
    }
    if (e->kind == TSG_EVENT_FOLD || e->kind == TSG_EVENT_BIFURCATION) {
        fputs(", \"eigenvector\": ", out);
        if (e->eigvec)
            tsg_json_nums(out, e->eigvec, nq);
        else
            fputs("null", out);
        fputs(", \"hv_residual\": ", out);
        tsg_json_num(out, e->hv_residual);
        fprintf(out, ", \"det_sign\": [%d, %d], \"index\": ", e->det_sign_before,
                e->det_sign_after);
        if (conservative)
            fprintf(out, "[%zu, %zu]", e->index_before, e->index_after);
        else
            fputs("null", out);
        fputs(", \"load_alignment\": ", out);
        tsg_json_num(out, e->load_alignment);
    }
    if (e->kind == TSG_EVENT_FOLD) {
        fputs(", \"snap\": ", out);
        if (e->snap) {
            fprintf(out, "{\"class\": \"%s\", \"pi\": ", tsg_stab_class_name(e->snap_class));
            tsg_json_num(out, e->snap_pi);
            fputs(", \"max_jump\": ", out);
            tsg_json_num(out, e->snap_max_jump);
            fprintf(out, ", \"valid\": %s, \"min_top_z\": ", e->snap_valid ? "true" : "false");
            tsg_json_num(out, e->snap_min_z);
            fprintf(out, ", \"touching\": %s", e->snap_touching ? "true" : "false");
            fputs(", \"q\": ", out);
            if (tsg_model_is_general(m)) {
                /* q flat, and the nodes there */
                const size_t nn = tsg_model_nnodes(m);
                double *x = malloc((3 * nn + 1) * sizeof *x);
                tsg_json_nums(out, e->snap_q, nq);
                if (x) {
                    tsg_model_node_positions(m, e->snap_q, x);
                    fputs(", \"nodes\": ", out);
                    tsg_json_matrix(out, x, nn, 3);
                    free(x);
                }
            } else {
                tsg_json_matrix(out, e->snap_q, nq / TSG_QPS, TSG_QPS);
            }
            fputs("}", out);
        } else {
            fputs("null", out);
        }
        fputs(", \"snap_turns\": ", out);
        if (e->snap_turns)
            tsg_json_num(out, e->snap_turn_pi);
        else
            fputs("null", out);
    }
    fputs("}", out);
}

tsg_status tsg_write_path_json(FILE *out, const tsg_problem *problem, const tsg_path_result *r)
{
    const tsg_model *m = tsg_path_model(r);
    size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), nq = TSG_QPS * n, i;
    double *z = malloc((n + 2 * nt + 1 + 12 * n + TSG_LV * n) * sizeof *z), *len = z + n,
           *ten = len + nt, *E = ten + nt + 1, *A = E + 3 * n, *lv = A + 3 * n,
           *RF = lv + TSG_LV * n, *RM = RF + 3 * n;
    size_t j;
    if (!z)
        return TSG_ENOMEM;
    fprintf(out, "{\n  \"status\": \"%s\",\n  \"message\": ",
            tsg_path_status(r) == TSG_OK ? "complete"
            : tsg_path_interrupted(r)    ? "interrupted"
                                         : "ended early");
    tsg_json_str(out, tsg_path_message(r));
    fputs(",\n  \"source\": ", out);
    tsg_json_str(out, problem ? tsg_problem_source(problem) : NULL);
    {
        double turn;
        fputs(",\n  \"start_turn\": ", out);
        if (tsg_path_start_turn(r, &turn))
            tsg_json_num(out, turn);
        else
            fputs("null", out);
    }
    fprintf(out, ",\n  \"conservative\": %s,\n  \"solver\": ",
            tsg_path_conservative(r) ? "true" : "false");
    tsg_json_str(out, tsg_model_is_general(m) ? nodes_note
                      : tsg_path_conservative(r)
                          ? "pseudo-arclength continuation, Newton on the residuals with the "
                            "bordered Hessian of Pi (LU); stability from the Hessian's eigenvalues"
                          : follower_note);
    fputs(",\n  \"units\": ", out);
    tsg_json_units(out, problem);
    fprintf(out, ",\n  \"struts\": %zu,\n  \"ties\": [", n);
    for (i = 0; i < nt; i++) {
        fputs(i ? ", " : "", out);
        tsg_json_str(out, tsg_model_tie(m, i)->name);
    }
    fputs("],\n  ", out);
    if (tsg_model_is_general(m)) {
        /* a structure of nodes: each tie's nodes (1-based) */
        fputs("\"tie_nodes\": [", out);
        for (i = 0; i < nt; i++) {
            size_t nd[2];
            tsg_model_tie_nodes(m, i, nd);
            fprintf(out, "%s[%zu, %zu]", i ? ", " : "", nd[0] + 1, nd[1] + 1);
        }
        fputs("],\n  \"free_lengths\": [", out);
        for (i = 0; i < nt; i++) {
            fputs(i ? ", " : "", out);
            tsg_json_num(out, tsg_model_tie(m, i)->free_length);
        }
        fputc(']', out);
    } else {
        tsg_json_tie_structure(out, m);
    }
    fputs(",\n  \"events\": [\n", out);
    for (i = 0; i < tsg_path_nevents(r); i++) {
        json_event(out, m, tsg_path_event(r, i), nq, tsg_path_conservative(r));
        fputs(i + 1 < tsg_path_nevents(r) ? ",\n" : "\n", out);
    }
    fputs("  ],\n  \"points\": [\n", out);
    for (i = 0; i < tsg_path_npoints(r); i++) {
        const tsg_path_point *p = tsg_path_point_at(r, i);
        series(m, p->q, z, len, ten);
        fputs("    {\"load_factor\": ", out);
        tsg_json_num(out, p->load_factor);
        fputs(", \"arclength\": ", out);
        tsg_json_num(out, p->arclength);
        fprintf(out, ", \"branch\": %zu", p->branch);
        fputs(", \"pi\": ", out);
        tsg_json_num(out, p->pi);
        fputs(", \"min_eigenvalue\": ", out);
        tsg_json_num(out, p->min_eig);
        if (tsg_path_conservative(r))
            fprintf(out, ", \"index\": %zu", p->index);
        else
            fputs(", \"index\": null", out);
        fprintf(out, ", \"det_sign\": %d, \"residual_max\": ", p->det_sign);
        tsg_json_num(out, p->residual_max);
        fputs(", \"top_z\": ", out);
        tsg_json_nums(out, z, n);
        fputs(", \"tie_length\": ", out);
        tsg_json_nums(out, len, nt);
        fputs(", \"tie_tension\": ", out);
        tsg_json_nums(out, ten, nt);
        if (tsg_model_is_general(m)) {
            json_node_state(out, m, p->q, p->load_factor);
            fputs(i + 1 < tsg_path_npoints(r) ? "},\n" : "}\n", out);
            continue;
        }
        fputs(", \"q\": ", out);
        tsg_json_matrix(out, p->q, n, TSG_QPS);
        tsg_model_points(m, p->q, E, A);
        fputs(", \"E\": ", out);
        tsg_json_matrix(out, E, n, 3);
        fputs(", \"A\": ", out);
        tsg_json_matrix(out, A, n, 3);
        /* the loads at this point, turning ones in the point's own directions */
        fputs(", \"loads\": ", out);
        if (tsg_follower_load_vector(m, p->load_factor, p->q, p->q, lv) == TSG_OK) {
            fputc('[', out);
            for (j = 0; j < n; j++) {
                fputs(j ? ", {\"force\": " : "{\"force\": ", out);
                tsg_json_nums(out, lv + TSG_LV * j + TSG_LV_F, 3);
                fputs(", \"moment_arm_force\": ", out);
                tsg_json_nums(out, lv + TSG_LV * j + TSG_LV_G, 3);
                fputs(", \"moment_eps\": ", out);
                tsg_json_num(out, lv[TSG_LV * j + TSG_LV_MEPS]);
                fputs(", \"moment_beta\": ", out);
                tsg_json_num(out, lv[TSG_LV * j + TSG_LV_MBETA]);
                fputc('}', out);
            }
            fputc(']', out);
        } else {
            fputs("null", out);
        }
        /* the reactions at the bases from the wrench balance of each strut
           (tsg_newton3, the verification's), with the floor's push on a
           held top, and each strut's axial force: the base reaction along
           E-A, compression positive (as solve's) */
        fputs(", \"reactions\": ", out);
        {
            tsg_constraint_forces cf = { NULL, p->top_up, NULL };
            double dev;
            if (tsg_follower_load_vector(m, p->load_factor, p->q, p->q, lv) == TSG_OK &&
                tsg_newton3_constrained(m, lv, p->q, p->top_up ? &cf : NULL, &dev, RF, RM) ==
                    TSG_OK) {
                fputc('[', out);
                for (j = 0; j < n; j++) {
                    double u[3], L = 0, ax = 0;
                    size_t c;
                    for (c = 0; c < 3; c++)
                        u[c] = A[3 * j + c] - E[3 * j + c], L += u[c] * u[c];
                    L = sqrt(L);
                    for (c = 0; c < 3; c++)
                        ax += L > 0 ? RF[3 * j + c] * u[c] / L : 0;
                    fputs(j ? ", {\"force\": " : "{\"force\": ", out);
                    tsg_json_nums(out, RF + 3 * j, 3);
                    fputs(", \"axial_force\": ", out);
                    tsg_json_num(out, ax);
                    fputc('}', out);
                }
                fputc(']', out);
            } else {
                fputs("null", out);
            }
        }
        if (p->top_up) {
            /* solver.ground: the floor's push on each top it holds */
            fputs(", \"ground_force\": ", out);
            tsg_json_nums(out, p->top_up, n);
        }
        fputs(i + 1 < tsg_path_npoints(r) ? "},\n" : "}\n", out);
    }
    fputs("  ]\n}\n", out);
    free(z);
    return tsg_write_status(out);
}

tsg_status tsg_write_path_csv(FILE *out, const tsg_path_result *r)
{
    const tsg_model *m = tsg_path_model(r);
    size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), i, k;
    double *z = malloc((n + 2 * nt + 1) * sizeof *z), *len = z + n, *ten = len + nt;
    if (!z)
        return TSG_ENOMEM;
    fputs("point,load_factor,pi,min_eigenvalue,index,det_sign,conservative,arclength,branch", out);
    for (k = 0; k < n; k++)
        fprintf(out, ",A%zu_z", k + 1);
    for (k = 0; k < nt; k++)
        fprintf(out, ",%s_length", tsg_model_tie(m, k)->name);
    for (k = 0; k < nt; k++)
        fprintf(out, ",%s_tension", tsg_model_tie(m, k)->name);
    fputc('\n', out);
    for (i = 0; i < tsg_path_npoints(r); i++) {
        const tsg_path_point *p = tsg_path_point_at(r, i);
        series(m, p->q, z, len, ten);
        fprintf(out, "%zu", i);
        tsg_csv_num(out, p->load_factor);
        tsg_csv_num(out, p->pi);
        tsg_csv_num(out, p->min_eig);
        if (tsg_path_conservative(r))
            fprintf(out, ",%zu", p->index);
        else
            fputc(',', out); /* not defined without a potential */
        fprintf(out, ",%d,%d", p->det_sign, tsg_path_conservative(r));
        tsg_csv_num(out, p->arclength);
        fprintf(out, ",%zu", p->branch);
        for (k = 0; k < n + 2 * nt; k++)
            tsg_csv_num(out, z[k]);
        fputc('\n', out);
    }
    free(z);
    return tsg_write_status(out);
}

tsg_status tsg_write_path_events_csv(FILE *out, const tsg_path_result *r)
{
    const tsg_model *m = tsg_path_model(r);
    size_t i;
    fputs("event,kind,load_factor,after_point,tie_or_strut,value,hv_residual,"
          "load_alignment,snap_max_jump,arclength,branch,stability,negative_eigenvalues\n",
          out);
    for (i = 0; i < tsg_path_nevents(r); i++) {
        const tsg_event *e = tsg_path_event(r, i);
        fprintf(out, "%zu,%s", i, tsg_event_kind_name(e->kind));
        tsg_csv_num(out, e->load_factor);
        fprintf(out, ",%zu,", e->point);
        if (e->kind == TSG_EVENT_SLACK)
            fputs(tsg_model_tie(m, e->which)->name, out);
        else if (e->kind == TSG_EVENT_GROUND)
            fprintf(out, "%zu", e->which + 1);
        else if (e->kind == TSG_EVENT_STRUT_CONTACT)
            fprintf(out, "%zu-%zu", e->which + 1, e->other + 1);
        else if (e->kind == TSG_EVENT_TIE_CONTACT)
            fprintf(out, "%s-%zu", tsg_model_tie(m, e->which)->name, e->other + 1);
        tsg_csv_num(out, e->value);
        tsg_csv_num(out, e->hv_residual);
        tsg_csv_num(out, e->load_alignment);
        tsg_csv_num(out, e->snap ? e->snap_max_jump : NAN);
        tsg_csv_num(out, e->arclength);
        if (tsg_path_conservative(r))
            fprintf(out, ",%zu,%s,%zu\n", e->branch, tsg_stab_class_name(e->state_class),
                    e->state_index);
        else
            fprintf(out, ",%zu,,\n", e->branch);
    }
    return tsg_write_status(out);
}

/* Below an event that is not a fold or a bifurcation: the piece of the path
   it lies on and the stability there, unless it is on the first piece and
   stable. */
static void branch_line(FILE *out, const tsg_path_result *r, const tsg_event *e)
{
    const int conservative = tsg_path_conservative(r);
    if (e->kind == TSG_EVENT_FOLD || e->kind == TSG_EVENT_BIFURCATION ||
        (e->branch == 0 && (!conservative || e->state_class == TSG_STAB_MINIMUM)))
        return;
    fputs("                 ", out);
    if (e->branch) {
        /* what began the piece: a fold (followed or snapped from) or a
           bifurcation (switched at) */
        const char *what = "fold";
        size_t k;
        for (k = 0; k < tsg_path_nevents(r); k++) {
            const tsg_event *f = tsg_path_event(r, k);
            if (f->branch + 1 == e->branch &&
                (f->kind == TSG_EVENT_FOLD || f->kind == TSG_EVENT_BIFURCATION) &&
                f->load_factor == e->branch_from)
                what = f->kind == TSG_EVENT_FOLD ? "fold" : "bifurcation";
        }
        fprintf(out, "on branch %zu, from the %s at load factor %.10g", e->branch, what,
                e->branch_from);
    } else
        fputs("on the branch from the start", out);
    if (conservative)
        fprintf(out, "; %s (%zu negative eigenvalue%s)",
                e->state_class == TSG_STAB_MINIMUM    ? "stable"
                : e->state_class == TSG_STAB_SINGULAR ? "singular"
                                                      : "unstable",
                e->state_index, e->state_index == 1 ? "" : "s");
    fputc('\n', out);
}

/* The rest of a fold's or bifurcation's line in the report: the signs and
   index of the stiffness across it, and after a fold the snap-through. */
static void rep_fold(FILE *out, const tsg_path_result *r, const tsg_event *e)
{
    if (!tsg_path_conservative(r)) {
        fprintf(out, ": %s (det sign %+d -> %+d); |Jv|/|J| = %.2g%s\n",
                e->kind == TSG_EVENT_FOLD
                    ? "the load factor turns back (a limit point of the follower load)"
                    : "the tangent stiffness is singular with the load going on",
                e->det_sign_before, e->det_sign_after, e->hv_residual,
                e->kind == TSG_EVENT_FOLD ? "; no snap-through without a potential" : "");
        return;
    }
    if (e->index_before == e->index_after && e->kind == TSG_EVENT_FOLD)
        fprintf(out,
                ": the load factor turns back, an eigenvalue touching zero "
                "without changing sign (negative ones %zu, det sign %+d)",
                e->index_before, e->det_sign_before);
    else
        fprintf(out,
                ": an eigenvalue crosses zero (negative ones %zu -> %zu, det sign "
                "%+d -> %+d)",
                e->index_before, e->index_after, e->det_sign_before, e->det_sign_after);
    if (isfinite(e->hv_residual)) /* not computed on a structure of nodes */
        fprintf(out, "; |Hv|/|H| = %.2g, load alignment %.2g", e->hv_residual, e->load_alignment);
    fputc('\n', out);
    if (e->kind == TSG_EVENT_FOLD && tsg_model_is_general(tsg_path_model(r)) && !e->snap_q)
        return; /* no snap-through tried (followed past): the path's message says so */
    if (e->kind == TSG_EVENT_FOLD) {
        if (e->snap)
            fprintf(out,
                    "                 snap-through to a %s, Pi %.6g -> %.6g, largest "
                    "%s %.4g%s\n",
                    tsg_stab_class_name(e->snap_class), e->pi, e->snap_pi,
                    tsg_model_is_general(tsg_path_model(r)) ? "node displacement"
                                                            : "coordinate jump",
                    e->snap_max_jump, e->snap_valid ? "" : "; NOT PHYSICALLY VALID:");
        else if (e->snap_turns)
            fprintf(out,
                    "                 no stable state to snap to: struts turn through "
                    "full turns back to this shape, Pi lower by %.6g each time\n",
                    -e->snap_turn_pi);
        else
            fputs("                 no stable state found to snap to\n", out);
        if (e->snap && !e->snap_valid) {
            fputs("                 ", out);
            if (e->snap_min_z < 0)
                fprintf(out, "its lowest %s is below the floor, at z = %.6g%s",
                        tsg_model_is_general(tsg_path_model(r)) ? "node" : "top", e->snap_min_z,
                        e->snap_touching ? "; " : "");
            if (e->snap_touching)
                fputs("struts touch or a tie passes through a strut", out);
            fputc('\n', out);
        }
    }
}

/* One event's lines in the report. */
static void rep_event(FILE *out, const tsg_path_result *r, const tsg_event *e)
{
    const tsg_model *m = tsg_path_model(r);
    fprintf(out, "  %-14s %s load factor %.10g", tsg_event_kind_name(e->kind),
            e->located || e->kind == TSG_EVENT_NO_CONVERGENCE ? "at" : "before", e->load_factor);
    switch (e->kind) {
    case TSG_EVENT_SLACK:
        fprintf(out, ": tie %s reaches its free length (extension %.3g)\n",
                tsg_model_tie(m, e->which)->name, e->value);
        break;
    case TSG_EVENT_GROUND: {
        /* with solver.ground the floor holds it: the points after it say
           the floor's push */
        const tsg_path_point *next = tsg_path_point_at(r, e->point + 1);
        fprintf(out, ": %s %zu reaches the floor (height %.3g)%s\n",
                tsg_model_is_general(m) ? "node" : "the top of strut", e->which + 1, e->value,
                next && next->top_up && next->load_factor == e->load_factor
                    ? "; the floor holds it from here (solver.ground)"
                    : "");
        break;
    }
    case TSG_EVENT_LIFTOFF:
        fprintf(out,
                ": the top of strut %zu leaves the floor (the floor's push reaches "
                "zero: %.3g)\n",
                e->which + 1, e->value);
        break;
    case TSG_EVENT_FOLD:
    case TSG_EVENT_BIFURCATION: rep_fold(out, r, e); break;
    case TSG_EVENT_NO_CONVERGENCE: fputs(": the path ends here\n", out); break;
    case TSG_EVENT_STRUT_CONTACT:
        fprintf(out, ": struts %zu and %zu touch (axes %.6g apart, two radii; off by %.3g)\n",
                e->which + 1, e->other + 1, e->threshold + e->value, e->value);
        break;
    case TSG_EVENT_TIE_CONTACT:
        fprintf(out,
                ": tie %s touches strut %zu (%.6g from its axis, one radius; off by "
                "%.3g)\n",
                tsg_model_tie(m, e->which)->name, e->other + 1, e->threshold + e->value, e->value);
        break;
    }
    branch_line(out, r, e);
}

tsg_status tsg_write_path_report(FILE *out, const tsg_problem *problem, const tsg_path_result *r)
{
    size_t i, np = tsg_path_npoints(r), ne = tsg_path_nevents(r);
    fputs("Tensegrity load path\n", out);
    if (problem && tsg_problem_source(problem))
        fprintf(out, "  problem:  %s\n", tsg_problem_source(problem));
    fprintf(out, "  points:   %zu, from load factor %.6g to %.6g\n", np,
            np ? tsg_path_point_at(r, 0)->load_factor : 0,
            np ? tsg_path_point_at(r, np - 1)->load_factor : 0);
    fprintf(out, "  status:   %s\n",
            tsg_path_status(r) == TSG_OK ? "complete" : tsg_path_message(r));
    if (!tsg_path_conservative(r))
        fprintf(out, "  load:     %s\n", follower_note);
    if (tsg_model_is_general(tsg_path_model(r)))
        fprintf(out, "  solver:   %s\n", nodes_note);
    {
        double turn;
        if (tsg_path_start_turn(r, &turn) && turn != 0)
            fprintf(out,
                    "  start:    free to turn about z at zero load, not under the load: "
                    "turned by %.6g deg about z, where the load's moment about z vanishes\n",
                    turn * 180 / M_PI);
        else if (tsg_path_start_turn(r, &turn))
            fputs("  start:    free to turn about z at zero load, not under the load: as given "
                  "(the load's moment about z vanishes there)\n",
                  out);
    }
    fprintf(out, "\n  Events (%zu)\n", ne);
    for (i = 0; i < ne; i++)
        rep_event(out, r, tsg_path_event(r, i));
    if (!tsg_path_conservative(r)) {
        fputs("\n  point  load factor  det sign  residual max  corrector  step\n", out);
        for (i = 0; i < np; i++) {
            const tsg_path_point *p = tsg_path_point_at(r, i);
            fprintf(out, "  %5zu  %11.6g  %8d  %12.3g  %9d  %.3g\n", i, p->load_factor, p->det_sign,
                    p->residual_max, p->corrector_iter, p->h);
        }
        return tsg_write_status(out);
    }
    fputs("\n  point  load factor           Pi   min eigenvalue  index  corrector  step\n", out);
    for (i = 0; i < np; i++) {
        const tsg_path_point *p = tsg_path_point_at(r, i);
        fprintf(out, "  %5zu  %11.6g  %11.6g  %15.6g  %5zu  %9d  %.3g\n", i, p->load_factor, p->pi,
                p->min_eig, p->index, p->corrector_iter, p->h);
    }
    return tsg_write_status(out);
}
