/* SPDX-License-Identifier: MIT */
/* The checks on entry and the start state that the drivers share
   (src/analysis/driver.h). */
#include <string.h>

#include "analysis/driver.h"
#include "core/problem_impl.h"
#include "core/status_impl.h"

tsg_status tsg_driver_check(const tsg_problem *p, char *msg, size_t len)
{
    size_t j;
    if (!p) {
        tsg_say(msg, len, "no problem given");
        return TSG_EINVAL;
    }
    if (tsg_options_check(&p->options, msg, len) != TSG_OK)
        return TSG_EINVAL;
    for (j = 0; j < tsg_model_nstruts(p->model); j++)
        if (!(tsg_model_length(p->model, j) > 0)) {
            tsg_say(msg, len, "strut %zu has no length", j + 1);
            return TSG_EINVAL;
        }
    return TSG_OK;
}

tsg_status tsg_driver_start(const tsg_problem *p, double *q, double yin[4], char *msg, size_t len)
{
    if (p->start == TSG_START_UNLOADED) {
        const tsg_prism *pr = tsg_model_prism(p->model);
        char why[400];
        tsg_status st;
        if (!pr) {
            tsg_say(msg, len, "start \"unloaded\" needs a prism");
            return TSG_EINVAL;
        }
        st = tsg_yin_explain(pr, &p->options, q, yin, why, sizeof why);
        if (st != TSG_OK)
            tsg_say(msg, len, "Yin's unloaded prism (eqs. 3.16-3.18): %s",
                    why[0] ? why : tsg_strerror(st));
        return st;
    }
    if (!p->q0) {
        tsg_say(msg, len, "the problem has no start state");
        return TSG_EINVAL;
    }
    memcpy(q, p->q0, TSG_QPS * tsg_model_nstruts(p->model) * sizeof *q);
    return TSG_OK;
}
