/* SPDX-License-Identifier: MIT */
/* Private: the stages of tsg_explore() (src/analysis/explore.c), so that the MPI
   driver (src/analysis/explore_mpi.c) can spread the blocks of starts over processes
   and merge them on one.  The starts are cut into blocks of
   TSG_EXPLORE_BLOCK; a block's records are plain doubles, so that they can
   be sent as they are. */
#ifndef TSG_EXPLORE_IMPL_H
#define TSG_EXPLORE_IMPL_H

#include "tsg_explore.h"

/* Starts per block: the unit of work handed to the threads, merged in
   order, and sent between processes.  The catalogue does not depend on it. */
#define TSG_EXPLORE_BLOCK 256

typedef struct tsg_explorer tsg_explorer;

/* Prepares an exploration: checks the options, copies the model once per
   thread.  On TSG_OK *out owns it (tsg_explorer_free()). */
tsg_status tsg_explorer_alloc(const tsg_problem *problem, const tsg_explore_options *options,
                              tsg_explorer **out, char *message, size_t msglen);
void tsg_explorer_free(tsg_explorer *ex);

size_t tsg_explorer_nblocks(const tsg_explorer *ex);
/* Number of doubles in the record of one start. */
size_t tsg_explorer_record_size(const tsg_explorer *ex);
/* Number of doubles in the records of block b. */
size_t tsg_explorer_block_size(const tsg_explorer *ex, size_t b);

/* Called by tsg_explorer_run() for every block it computed, in increasing
   block order, from the calling thread: rec holds the block's records
   (tsg_explorer_block_size doubles, valid during the call).  A non-zero
   return stops the run with that status. */
typedef tsg_status (*tsg_explorer_consume)(tsg_explorer *ex, size_t block, const double *rec,
                                           void *user);

/* Computes blocks first, first + stride, first + 2 stride, ... with the
   threads.  Stops early when options.stop or progress asks: the starts
   being solved are finished, the rest of their blocks marked "not
   attempted", and the blocks not begun are not handed to consume. */
tsg_status tsg_explorer_run(tsg_explorer *ex, size_t first, size_t stride,
                            tsg_explorer_consume consume, void *user);

/* Merges block b's records into the catalogue being built.  Blocks must be
   merged in increasing order, each at most once (a block left out counts as
   not attempted).  Calls the progress callback. */
tsg_status tsg_explorer_merge(tsg_explorer *ex, size_t b, const double *rec);

/* Sets the callback that tsg_explorer_merge() calls. */
void tsg_explorer_set_progress(tsg_explorer *ex, tsg_explore_progress progress, void *user);

/* After every block is merged: verifies and sorts the entries.  On TSG_OK
   *out owns the catalogue. */
tsg_status tsg_explorer_finish(tsg_explorer *ex, tsg_catalogue **out, char *message, size_t msglen);

/* Asks the run to stop (as options->stop does). */
void tsg_explorer_stop(tsg_explorer *ex);

#endif /* TSG_EXPLORE_IMPL_H */
