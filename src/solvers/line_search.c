/* SPDX-License-Identifier: MIT */
/* The backtracking line search of src/solvers/line_search.h. */
#include <stddef.h>

#include "solvers/line_search.h"

int tsg_line_search(double t0, double shrink, double tmin, tsg_ls_trial trial, void *user,
                    double *t)
{
    double x = t0;
    for (;;) {
        const int r = trial(user, x);
        if (r != 0) {
            if (r > 0 && t)
                *t = x;
            return r > 0 ? 1 : -1;
        }
        x *= shrink;
        if (x < tmin)
            return 0;
    }
}
