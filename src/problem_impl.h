/* Private: the definition of tsg_problem. */
#ifndef TSG_PROBLEM_IMPL_H
#define TSG_PROBLEM_IMPL_H

#include "tsg_solve.h"

struct tsg_problem {
    tsg_model *model;
    size_t steps;
    tsg_start_kind start;
    double *q0;     /* TSG_START_Q / TSG_START_TOPS: 4n start coordinates */
    double *tops;   /* TSG_START_TOPS: 3n */
    double *bases;  /* TSG_START_TOPS: 2n */
    char *source;
    char *description;
    tsg_options options;
};

#endif /* TSG_PROBLEM_IMPL_H */
