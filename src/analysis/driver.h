/* SPDX-License-Identifier: MIT */
/* Private: what the drivers of src/analysis share (tsg_solve, tsg_path,
   tsg_explore): the checks on entry and the start state. */
#ifndef TSG_DRIVER_H
#define TSG_DRIVER_H

#include <stddef.h>

#include "tsg_problem.h"

/* The checks every driver makes on entry: a problem is given, its options
   lie in their ranges (tsg_options_check) and every strut has a positive
   length.  TSG_OK, or TSG_EINVAL with the reason in msg (len bytes; may be
   NULL). */
tsg_status tsg_driver_check(const tsg_problem *problem, char *msg, size_t len);

/* The start state of the problem into q (4n numbers): Yin's unloaded prism
   (tsg_yin_explain; yin, may be NULL, receives its R_B, R_T, L, H) or the
   problem's given coordinates.  TSG_OK; TSG_EINVAL if an unloaded start
   has no prism (or a given start no coordinates); Yin's status if his
   equations have no solution.  msg says why. */
tsg_status tsg_driver_start(const tsg_problem *problem, double *q, double yin[4], char *msg,
                            size_t len);

#endif /* TSG_DRIVER_H */
