/* SPDX-License-Identifier: MIT */
/* Private: tensegrity explore across processes with MPI (src/analysis/explore_mpi.c,
   compiled only into build/tensegrity-mpi with -DTSG_HAVE_MPI).  The blocks
   of starts go round-robin to the ranks; rank 0 merges them in start order,
   so that its catalogue is the one a single process makes. */
#ifndef TSG_EXPLORE_MPI_H
#define TSG_EXPLORE_MPI_H

#include "tsg_explore.h"

/* MPI_Init; returns this process's rank (0 on failure to initialise, with
   *size 1). */
int tsg_mpi_init(int *argc, char ***argv, int *size);
void tsg_mpi_finalize(void);
/* Ends every process of the job with exit code `code`. */
void tsg_mpi_abort(int code);

/* Rank 0's *text (len bytes, or *len == (size_t)-1 if it has none) to every
   rank: on the other ranks *text becomes a new buffer (free()).  Returns
   TSG_OK or TSG_ENOMEM. */
tsg_status tsg_mpi_share_text(char **text, size_t *len);
/* The smallest of code over the ranks (agreement on whether to go on). */
int tsg_mpi_min(int code);
/* Rank 0's value of v, on every rank. */
int tsg_mpi_bcast_int(int v);
/* This process's rank. */
int tsg_mpi_rank(void);

/* tsg_explore() over every rank of MPI_COMM_WORLD: every rank must call it
   with the same problem and options.  On rank 0 *out receives the catalogue
   (as tsg_explore()); on the others *out is NULL and the status is TSG_OK
   when their part was done. */
tsg_status tsg_explore_mpi(const tsg_problem *problem, const tsg_explore_options *options,
                           tsg_explore_progress progress, void *user, tsg_catalogue **out,
                           char *message, size_t msglen);

#endif /* TSG_EXPLORE_MPI_H */
