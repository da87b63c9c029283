/* SPDX-License-Identifier: MIT */
/* The library's version and the backends built in (include/tsg_version.h). */
#include "tsg_version.h"

const char *tsg_version(void)
{
    return TSG_VERSION;
}

int tsg_version_number(void)
{
    return TSG_VERSION_NUMBER;
}

/* The build's flags decide which backends are compiled (Makefile). */
const char *tsg_backends(void)
{
    return "newton"
#ifdef TSG_HAVE_NLOPT
           ", slsqp, mma, ccsaq, lbfgs"
#endif
#ifdef TSG_HAVE_IPOPT
           ", ipopt"
#endif
        ;
}
