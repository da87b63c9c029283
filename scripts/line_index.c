/* SPDX-License-Identifier: MIT */
/* The stability index from the tie lines along the thesis' load paths
   (docs/statics.md, A stability index from the tie lines): not a test.

   For Examples 1-3 and problems/cable_slack.json, at every state of
   tsg_solve (the problem's steps) and at every point of tsg_path (steps of
   at most H_MAX[], 0 for the default, up to the load factor of TO[]), with
   the library:
     ties_smin, ties_root  tsg_tie_line_index: the least singular value and
                           the geometric mean of the singular values of the
                           ties' elongations per unit motion of the struts;
     legs_det              tsg_line_index of the prism's 2n "legs" between
                           its top and bottom rings (struts and lateral
                           ties, the platform view): the product of the six
                           singular values of their 6 x 2n line matrix
                           (|det J| for the 3-prism), over the strut length;
     min_eig, neg          the path points' least eigenvalue of the Hessian
                           in the metric of the motions, and the number of
                           negative ones (empty for tsg_solve's states).
   and the path's events, with the first slack tie of tsg_solve's path
   (tsg_result_slack_event).  CSV on stdout:
     problem,source,load_factor,ties_smin,ties_root,legs_det,min_eig,neg,lines
     problem,event,load_factor,kind
   scripts/line_index_svg.py draws them (make line-index).

   Usage: line_index  (run from the repository's top directory) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tsg.h"
#include "tsg_inverse.h"

static const char *const files[] = { "problems/example1.json", "problems/example2.json",
                                     "problems/example3.json", "problems/cable_slack.json" };
static const char *const names[] = { "example1", "example2", "example3", "cable_slack" };
static const double TO[] = { 1.5, 1.05, 1, 1 };
/* cable_slack: the default step; with steps of 0.1 or less the path stops
   at 0.46275, where its cables slacken (the corrector does not converge
   there) */
static const double H_MAX[] = { 0.02, 0.02, 0.02, 0 };

static tsg_problem *load(const char *path)
{
    FILE *f = fopen(path, "r");
    tsg_problem *p = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    if (!f) {
        fprintf(stderr, "line_index: cannot open %s\n", path);
        return NULL;
    }
    if (tsg_read_problem(f, path, &p, err, sizeof err) != TSG_OK)
        fprintf(stderr, "line_index: %s\n", err);
    fclose(f);
    return p;
}

/* legs_det at q: the struts (base to top) and the lateral ties (names
   L...) as lines, moments over the longest strut. */
static double legs_det(const tsg_model *m, const double *q)
{
    size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m), k = 0, i;
    double *E = malloc(3 * n * sizeof *E), *A = malloc(3 * n * sizeof *A);
    double *lines = malloc(6 * (n + nt) * sizeof *lines), det = NAN;
    tsg_line_index_info info;
    if (!E || !A || !lines)
        goto out;
    tsg_model_points(m, q, E, A);
    for (i = 0; i < n; i++)
        if (tsg_plucker(E + 3 * i, A + 3 * i, lines + 6 * k) == TSG_OK)
            k++;
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        if (t->name[0] != 'L')
            continue;
        if (tsg_plucker((t->end1 == TSG_TOP ? A : E) + 3 * t->strut1,
                        (t->end2 == TSG_TOP ? A : E) + 3 * t->strut2, lines + 6 * k) == TSG_OK)
            k++;
    }
    if (tsg_line_index(k, lines, tsg_model_longest(m), NULL, NULL, &info) == TSG_OK)
        det = info.det;
out:
    free(E);
    free(A);
    free(lines);
    return det;
}

static void row(const char *name, const char *source, const tsg_model *m, double lambda,
                const double *q, double min_eig, long neg)
{
    tsg_line_index_info info;
    char d[256];
    if (tsg_tie_line_index(m, q, NULL, NULL, &info, d, sizeof d) != TSG_OK) {
        fprintf(stderr, "line_index: %s at %g: %s\n", name, lambda, d);
        return;
    }
    printf("%s,%s,%.10g,%.10g,%.10g,%.10g,", name, source, lambda, info.sigma_min, info.det_root,
           legs_det(m, q));
    if (isnan(min_eig))
        printf(",,%zu\n", info.nlines);
    else
        printf("%.10g,%ld,%zu\n", min_eig, neg, info.nlines);
}

int main(void)
{
    size_t f, i;
    printf("problem,source,load_factor,ties_smin,ties_root,legs_det,min_eig,neg,lines\n");
    for (f = 0; f < sizeof files / sizeof files[0]; f++) {
        tsg_problem *p = load(files[f]);
        tsg_result *r = NULL;
        tsg_path_result *pr = NULL;
        tsg_path_options po;
        char msg[512] = "";
        if (!p)
            return 2;
        if (tsg_solve(p, &r, msg, sizeof msg) == TSG_OK || r) {
            tsg_slack_event se;
            for (i = 0; i < tsg_result_nsteps(r); i++) {
                const tsg_step *s = tsg_result_step(r, i);
                if (s->converged)
                    row(names[f], "solve", tsg_result_model(r), s->load_factor, s->q, NAN, 0);
            }
            if (tsg_result_slack_event(r, &se) && se.located)
                printf("%s,event,%.10g,slack\n", names[f], se.load_factor);
        } else
            fprintf(stderr, "line_index: %s: %s\n", files[f], msg);
        tsg_path_options_default(&po);
        po.lambda_end = TO[f];
        if (H_MAX[f] > 0)
            po.h_max = H_MAX[f];
        if (tsg_path(p, &po, &pr, msg, sizeof msg) == TSG_OK || pr) {
            const tsg_model *m = tsg_path_model(pr);
            for (i = 0; i < tsg_path_npoints(pr); i++) {
                const tsg_path_point *pt = tsg_path_point_at(pr, i);
                row(names[f], "path", m, pt->load_factor, pt->q, pt->min_eig, (long)pt->index);
            }
            for (i = 0; i < tsg_path_nevents(pr); i++) {
                const tsg_event *e = tsg_path_event(pr, i);
                printf("%s,event,%.10g,%s\n", names[f], e->load_factor,
                       tsg_event_kind_name(e->kind));
            }
            fprintf(stderr, "line_index: %s: path %s\n", files[f], tsg_path_message(pr));
        } else {
            fprintf(stderr, "line_index: %s: path: %s\n", files[f], msg);
        }
        tsg_path_result_free(pr);
        tsg_result_free(r);
        tsg_problem_free(p);
    }
    return 0;
}
