/* SPDX-License-Identifier: MIT */
/* A minimiser's comparison with Newton is an output item
   (TSG_OUTPUT_COMPARISON): on by default, it equals what a separate Newton
   solve of the same load path gives (the same final class and index, the
   same largest difference of a base or top); left out of the output list,
   no comparison is made and every state is the same to the bit (the second
   solve changes nothing of the minimiser's path); Newton makes none.  The
   output list names it, in bit order. */
#include <math.h>
#include <string.h>

#include "test_problem.h"

/* Every state of a and b the same to the bit (coordinates and Pi). */
static int same_states(const tsg_result *a, const tsg_result *b)
{
    const size_t nq = 4 * tsg_model_nstruts(tsg_result_model(a));
    size_t i;
    if (tsg_result_nsteps(a) != tsg_result_nsteps(b))
        return 0;
    for (i = 0; i < tsg_result_nsteps(a); i++) {
        const tsg_step *x = tsg_result_step(a, i), *y = tsg_result_step(b, i);
        if (memcmp(x->q, y->q, nq * sizeof *x->q) != 0 || memcmp(&x->pi, &y->pi, sizeof x->pi))
            return 0;
    }
    return 1;
}

static void check(const char *path, tsg_method method)
{
    tsg_problem *p = load(path);
    tsg_options *o;
    tsg_result *with = NULL, *without = NULL, *newton = NULL;
    tsg_newton_comparison c;
    const tsg_step *a, *b;
    double diff = 0;
    size_t i;
    if (!p)
        return;
    o = tsg_problem_options(p);
    o->method = method;
    if (!tsg_method_available(method)) {
        printf("# %s: %s not built in, no checks\n", path, tsg_method_name(method));
        tsg_problem_free(p);
        return;
    }
    test_int(o->output & TSG_OUTPUT_COMPARISON, TSG_OUTPUT_COMPARISON,
             "%s: the default output list has the comparison", path);
    tsg_solve(p, &with, NULL, 0);
    o->output &= ~(unsigned)TSG_OUTPUT_COMPARISON;
    tsg_solve(p, &without, NULL, 0);
    /* the reference: Newton along the same path, without constraints */
    o->method = TSG_METHOD_NEWTON;
    o->constraints = 0;
    o->output |= TSG_OUTPUT_STABILITY;
    tsg_solve(p, &newton, NULL, 0);
    if (!with || !without || !newton) {
        test_int(0, 1, "%s: the three solves return results", path);
        goto out;
    }
    test_int(tsg_result_newton_comparison(with, &c), 1, "%s (%s): a comparison with Newton", path,
             tsg_method_name(method));
    a = tsg_result_step(with, tsg_result_nsteps(with) - 1);
    b = tsg_result_step(newton, tsg_result_nsteps(newton) - 1);
    test_int(c.converged, tsg_result_status(newton) == TSG_OK,
             "%s: it says whether Newton reached the end, as Newton's own solve does", path);
    test_int(c.stab_class, b->stab_class, "%s: Newton's final class, %s", path,
             tsg_stab_class_name(b->stab_class));
    test_int((long)c.stab_index, (long)b->stab_index, "%s: Newton's final index", path);
    for (i = 0; i < 3 * tsg_model_nstruts(tsg_problem_model_const(p)); i++)
        diff = fmax(diff, fmax(fabs(a->E[i] - b->E[i]), fabs(a->A[i] - b->A[i])));
    /* the same numbers computed the same way: equal to the bit */
    test_abs(c.max_difference, diff, 0,
             "%s: the largest difference of a base or top between the final states", path);
    test_int(tsg_result_newton_comparison(without, NULL), 0,
             "%s: without TSG_OUTPUT_COMPARISON no comparison is made", path);
    test_int(same_states(with, without), 1, "%s: and every state is the same to the bit as with it",
             path);
    test_int(tsg_result_newton_comparison(newton, NULL), 0, "%s: Newton makes none", path);
out:
    tsg_result_free(with);
    tsg_result_free(without);
    tsg_result_free(newton);
    tsg_problem_free(p);
}

int main(void)
{
    char list[256] = "";
    unsigned bit;
    check("problems/ground_strut.json", TSG_METHOD_IPOPT);
    check("problems/example1.json", TSG_METHOD_SLSQP);
    test_int((long)tsg_output_from_name("comparison"), TSG_OUTPUT_COMPARISON,
             "the output called \"comparison\" is TSG_OUTPUT_COMPARISON");
    for (bit = 1; bit < TSG_OUTPUT_ALL; bit <<= 1) {
        if (list[0])
            strcat(list, ", ");
        strcat(list, tsg_output_name(bit));
    }
    test_int(strcmp(list, tsg_output_list()), 0,
             "tsg_output_list() is every output name in bit order (\"%s\")", tsg_output_list());
    return test_summary("comparison");
}
