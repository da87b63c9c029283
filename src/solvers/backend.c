/* SPDX-License-Identifier: MIT */
/* The backend of each method (src/solvers/backend.h): the solvers' side of
   the method table, whose names and availability are src/core/methods.c. */
#include <stddef.h>

#include "solvers/backend.h"

const tsg_backend *tsg_backend_for(tsg_method method)
{
    switch (method) {
    case TSG_METHOD_NEWTON: return &tsg_backend_newton;
#ifdef TSG_HAVE_NLOPT
    case TSG_METHOD_SLSQP: return &tsg_backend_slsqp;
    case TSG_METHOD_MMA: return &tsg_backend_mma;
    case TSG_METHOD_CCSAQ: return &tsg_backend_ccsaq;
    case TSG_METHOD_LBFGS: return &tsg_backend_lbfgs;
#endif
#ifdef TSG_HAVE_IPOPT
    case TSG_METHOD_IPOPT: return &tsg_backend_ipopt;
#endif
    default: return NULL;
    }
}
