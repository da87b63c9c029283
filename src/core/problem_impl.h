/* SPDX-License-Identifier: MIT */
/* Private: the definition of tsg_problem. */
#ifndef TSG_PROBLEM_IMPL_H
#define TSG_PROBLEM_IMPL_H

#include "tsg_problem.h"

struct tsg_problem {
    tsg_model *model;
    size_t steps;
    tsg_start_kind start;
    double *q0;    /* TSG_START_Q / TSG_START_TOPS: 4n start coordinates */
    double *tops;  /* TSG_START_TOPS: 3n */
    double *bases; /* TSG_START_TOPS: 2n */
    char *source;
    char *description;
    char *units[2]; /* TSG_UNIT_LENGTH, TSG_UNIT_FORCE: NULL when not given */
    tsg_options options;
};

/* Whether the model is defined at the start state q (4n), which tsg_solve
   and tsg_path check before they begin: every tie of positive length (a tie
   whose ends coincide has no direction, so eqs. 3.43-3.46 are undefined),
   and the loads at load factor 1 finite in double precision (a force times
   its lever beyond 1.8e308 overflows).  TSG_OK, TSG_ENOMEM, or TSG_EINVAL
   with the message naming the tie or saying that the loads overflow. */
tsg_status tsg_problem_check_start(const tsg_problem *p, const double *q, char *msg, size_t msglen);

#endif /* TSG_PROBLEM_IMPL_H */
