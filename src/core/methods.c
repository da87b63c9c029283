/* SPDX-License-Identifier: MIT */
/* The names of the library's enumerations, the one list of each: the
   methods (with whether this build has their backend; the backends
   themselves are the solvers layer's, src/solvers/backend.c) and the output
   items of the verification.  The problem reader and the writers take
   their names from here. */
#include <string.h>

#include "tsg_options.h"

/* Every known method: the only list of them. */
static const struct {
    tsg_method method;
    const char *name;
    int built_in; /* 0: its library was missing at build time */
} methods[] = {
    { TSG_METHOD_NEWTON, "newton", 1 },
#ifdef TSG_HAVE_NLOPT
    { TSG_METHOD_SLSQP, "slsqp", 1 },   { TSG_METHOD_MMA, "mma", 1 },
    { TSG_METHOD_CCSAQ, "ccsaq", 1 },   { TSG_METHOD_LBFGS, "lbfgs", 1 },
#else
    { TSG_METHOD_SLSQP, "slsqp", 0 },   { TSG_METHOD_MMA, "mma", 0 },
    { TSG_METHOD_CCSAQ, "ccsaq", 0 },   { TSG_METHOD_LBFGS, "lbfgs", 0 },
#endif
#ifdef TSG_HAVE_IPOPT
    { TSG_METHOD_IPOPT, "ipopt", 1 },
#else
    { TSG_METHOD_IPOPT, "ipopt", 0 },
#endif
};
#define NMETHODS (sizeof methods / sizeof methods[0])

const char *tsg_method_name(tsg_method method)
{
    size_t i;
    for (i = 0; i < NMETHODS; i++)
        if (methods[i].method == method)
            return methods[i].name;
    return "unknown";
}

tsg_status tsg_method_from_name(const char *name, tsg_method *method)
{
    size_t i;
    if (!name || !method)
        return TSG_EINVAL;
    for (i = 0; i < NMETHODS; i++)
        if (strcmp(name, methods[i].name) == 0) {
            *method = methods[i].method;
            return TSG_OK;
        }
    return TSG_EINVAL;
}

const char *tsg_method_list(void)
{
    return "newton, slsqp, mma, ccsaq, lbfgs, ipopt";
}

int tsg_method_available(tsg_method method)
{
    size_t i;
    for (i = 0; i < NMETHODS; i++)
        if (methods[i].method == method)
            return methods[i].built_in;
    return 0;
}

/* The output items, bit i named output_names[i] (TSG_OUTPUT_ALL's bits);
   OUTPUT_LIST is the same names as one string, for messages. */
#define OUTPUT_0 "newton3"
#define OUTPUT_1 "plucker"
#define OUTPUT_2 "stability"
#define OUTPUT_3 "eigenvalues"
#define OUTPUT_4 "contact"
#define OUTPUT_5 "steps"
#define OUTPUT_6 "events"
#define OUTPUT_7 "comparison"
static const char *const output_names[] = { OUTPUT_0, OUTPUT_1, OUTPUT_2, OUTPUT_3,
                                            OUTPUT_4, OUTPUT_5, OUTPUT_6, OUTPUT_7 };
#define OUTPUT_LIST                                                                                \
    OUTPUT_0 ", " OUTPUT_1 ", " OUTPUT_2 ", " OUTPUT_3 ", " OUTPUT_4 ", " OUTPUT_5 ", " OUTPUT_6   \
             ", " OUTPUT_7

const char *tsg_output_name(unsigned bit)
{
    size_t i;
    for (i = 0; i < sizeof output_names / sizeof output_names[0]; i++)
        if (bit == 1u << i)
            return output_names[i];
    return NULL;
}

const char *tsg_output_list(void)
{
    return OUTPUT_LIST;
}

unsigned tsg_output_from_name(const char *name)
{
    size_t i;
    if (!name)
        return 0;
    for (i = 0; i < sizeof output_names / sizeof output_names[0]; i++)
        if (strcmp(name, output_names[i]) == 0)
            return 1u << i;
    return 0;
}
