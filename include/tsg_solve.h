/* SPDX-License-Identifier: MIT */
/* The solvers that follow a problem's load path (tsg_problem.h) and return
   its verified states (tsg_result.h).  Includes the headers of the
   options, the problem, the result, the stability class and the version,
   so that a program that includes it has them all. */
#ifndef TSG_SOLVE_H
#define TSG_SOLVE_H

#include <stddef.h>
#include "tsg_model.h"
#include "tsg_options.h"
#include "tsg_problem.h"
#include "tsg_result.h"
#include "tsg_stability.h"
#include "tsg_version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Solves the problem along its load path.  On TSG_OK or TSG_ENOCONV *out owns
   a new result (free with tsg_result_free()); on any other status *out is
   NULL and message (if not NULL, msglen > 0) receives an explanation.  A
   model with follower loads (tsg_model_nfollower) is refused with
   TSG_EINVAL: they have no potential (tsg_path follows them).
   Threads: tsg_solve may be called from several threads at once, on the
   same problem (it is only read) or on different ones, each call with its
   own result; every method gives the result it gives alone, bit for bit.
   The Ipopt sessions of all the threads run one at a time (a lock inside
   the library: Ipopt 3.11 with Debian's sequential MUMPS keeps global
   state, and concurrent solves corrupt the heap), so Ipopt solves do not
   run in parallel; Newton, the NLopt methods and the verification do. */
tsg_status tsg_solve(const tsg_problem *problem, tsg_result **out, char *message, size_t msglen);

/* tsg_solve() in constant memory, for long load paths: the same states, in
   the same order, handed to on_state (may be NULL) as they come; the
   result then holds only the start, the last two states and the first
   state with a slack tie (tsg_result_streamed), and everything tsg_result_*
   says about the whole path.  Write each state from on_state with tsg_write_state()
   (tsg_io.h), then the head and the tail from the result.  Statuses as for
   tsg_solve(), or the status on_state stopped it with (*out is then NULL). */
tsg_status tsg_solve_stream(const tsg_problem *problem, tsg_state_callback on_state, void *user,
                            tsg_result **out, char *message, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_SOLVE_H */
