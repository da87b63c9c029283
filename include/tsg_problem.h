/* SPDX-License-Identifier: MIT */
/* Problems: a model, its start state, the load steps and the options; and
   Yin's unloaded prism, the start of a prism with no explicit start. */
#ifndef TSG_PROBLEM_H
#define TSG_PROBLEM_H

#include <stddef.h>
#include "tsg_model.h"
#include "tsg_options.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How the first state is obtained. */
typedef enum {
    TSG_START_UNLOADED = 0, /* Yin's unloaded prism (needs a prism model) */
    TSG_START_Q = 1,        /* explicit coordinates */
    TSG_START_TOPS = 2,     /* explicit tops and bases, by inverse kinematics */
    TSG_START_NODES = 3,    /* a structure of nodes: the given nodes
                               (tsg_model_start_state) */
    TSG_START_SETTLE = 4    /* a structure of nodes: the self-equilibrium
                               nearest the given nodes with no load (Newton
                               from them with every gauge mode held), then
                               the load path from there */
} tsg_start_kind;

/* Opaque problem: owns a model, a start, the number of load steps and the
   options.  Defined in src/core/problem.c. */
typedef struct tsg_problem tsg_problem;

/* Allocates a problem that takes ownership of model (freed with the
   problem).  Defaults: start unloaded, 1 step, tsg_options_default().
   Returns NULL if model is NULL or out of memory (then model is freed). */
tsg_problem *tsg_problem_alloc(tsg_model *model);
void tsg_problem_free(tsg_problem *problem);

tsg_model *tsg_problem_model(tsg_problem *problem);
const tsg_model *tsg_problem_model_const(const tsg_problem *problem);
tsg_options *tsg_problem_options(tsg_problem *problem);
const tsg_options *tsg_problem_options_const(const tsg_problem *problem);
/* Number of load steps N >= 1: step s applies the load factor s / N. */
tsg_status tsg_problem_set_steps(tsg_problem *problem, size_t steps);
size_t tsg_problem_steps(const tsg_problem *problem);
/* Start from Yin's unloaded position. */
void tsg_problem_start_unloaded(tsg_problem *problem);
/* Start from q (length 4n, copied; a structure of nodes: tsg_model_nq of
   its finalised model, the state of those coordinates). */
tsg_status tsg_problem_start_q(tsg_problem *problem, const double *q);
/* Start from the tops (3n numbers) and bases (2n numbers, a_j b_j; NULL puts
   every base at the origin), both copied; the angles follow by inverse
   kinematics.  TSG_EDOMAIN if a top is not at the strut's length from its
   base to options.start_length_tol; then *bad_strut (if not NULL) receives
   the first such strut (0-based). */
tsg_status tsg_problem_start_tops(tsg_problem *problem, const double *tops, const double *bases,
                                  size_t *bad_strut);
/* A structure of nodes and members (tsg_model_new) starts from its given
   nodes (also what TSG_START_UNLOADED, the default, means for one) or
   settles from them first (TSG_START_SETTLE).  TSG_EINVAL for a thesis
   model. */
tsg_status tsg_problem_start_nodes(tsg_problem *problem);
tsg_status tsg_problem_start_settle(tsg_problem *problem);
tsg_start_kind tsg_problem_start_kind(const tsg_problem *problem);
/* Free-form texts: where the problem comes from (thesis section) and what it
   is; copied; NULL clears.  The getters return NULL when unset. */
tsg_status tsg_problem_set_source(tsg_problem *problem, const char *source);
const char *tsg_problem_source(const tsg_problem *problem);
tsg_status tsg_problem_set_description(tsg_problem *problem, const char *description);
const char *tsg_problem_description(const tsg_problem *problem);
/* The units of the problem's numbers (the file's "units"), names for the
   outputs only: nothing is converted, and no answer depends on them.  The
   name is copied; NULL clears; the getter returns NULL when unset. */
typedef enum { TSG_UNIT_LENGTH = 0, TSG_UNIT_FORCE = 1 } tsg_unit;
tsg_status tsg_problem_set_unit(tsg_problem *problem, tsg_unit which, const char *name);
const char *tsg_problem_unit(const tsg_problem *problem, tsg_unit which);

/* Yin's unloaded prism (eqs. 3.11-3.25, docs/model.md with errata 1-2), the
   prestressed one, every tie in tension: eqs. 3.16-3.18 reduce to one
   decreasing function of the lateral ties' tension per length, whose root
   is bracketed and found to the last bit (src/physics/yin.c); then q (length 4n)
   from eqs. 3.20-3.25.  yin (may be NULL) receives R_B, R_T, L, H.
   TSG_EDOMAIN if no such state exists (shown, not guessed: the function
   does not change sign on the interval where every tie is taut and the
   tops are above the floor), TSG_ENOCONV if the bracket did not close in
   options->yin_max_iter iterations or eqs. 3.16-3.18 hold only to more than
   options->yin_tol relative, TSG_EINVAL for a prism of fewer than 3
   struts. */
tsg_status tsg_yin(const tsg_prism *prism, const tsg_options *options, double *q, double yin[4]);
/* The same, with the reason of a failure in msg (msglen bytes; may be
   NULL): which condition fails, with its numbers. */
tsg_status tsg_yin_explain(const tsg_prism *prism, const tsg_options *options, double *q,
                           double yin[4], char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_PROBLEM_H */
