/* SPDX-License-Identifier: MIT */
/* The public headers stand apart (include/): tsg_verify.h and
   tsg_contact.h bring no solver; tsg_stability.h, tsg_options.h,
   tsg_problem.h and tsg_result.h each compile on their own; and
   tsg_solve.h still brings every type it held before they were split, so
   that programs written against it compile unchanged.  The first checks are
   made by the preprocessor (a failure stops the build); the rest compare
   what the headers declare with the library's values. */
#include "tsg_verify.h"
#include "tsg_contact.h"
#if defined(TSG_SOLVE_H) || defined(TSG_OPTIONS_H) || defined(TSG_PROBLEM_H) ||                    \
    defined(TSG_RESULT_H)
#error "tsg_verify.h or tsg_contact.h includes the solver's headers"
#endif
#include "tsg_stability.h"
#include "tsg_options.h"
#ifdef TSG_PROBLEM_H
#error "tsg_options.h includes the problem"
#endif
#include "tsg_problem.h"
#ifdef TSG_RESULT_H
#error "tsg_problem.h includes the result"
#endif
#include "tsg_result.h"
#ifdef TSG_SOLVE_H
#error "tsg_result.h includes the solver"
#endif
#include "tsg_solve.h"
#ifndef TSG_VERSION
#error "tsg_solve.h no longer gives TSG_VERSION"
#endif

#include <string.h>

#include "test.h"

int main(void)
{
    tsg_options o;
    /* the constraint forces and the contact geometry have distinct names:
       both declared in one program (a clash would stop the build) */
    tsg_constraint_forces forces = { NULL, NULL, NULL };
    tsg_contact_report report;
    (void)forces, (void)report;
    /* the stability class from its own header */
    test_int(strcmp(tsg_stab_class_name(TSG_STAB_SADDLE), "saddle"), 0,
             "tsg_stability.h: the class TSG_STAB_SADDLE is called \"saddle\"");
    /* the options from theirs: the default method is Newton
       (docs/solver.md's table) */
    tsg_options_default(&o);
    test_int(o.method, TSG_METHOD_NEWTON, "tsg_options.h: the default method is newton");
    test_int(strcmp(tsg_method_name(TSG_METHOD_IPOPT), "ipopt"), 0,
             "tsg_options.h: the method table names TSG_METHOD_IPOPT \"ipopt\"");
    return test_summary("headers");
}
