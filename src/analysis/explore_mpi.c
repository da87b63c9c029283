/* SPDX-License-Identifier: MIT */
/* tensegrity explore across processes with MPI (src/analysis/explore_mpi.h): block b
   of starts is solved by rank b mod size, with that rank's threads; rank 0
   receives the blocks and merges them in block order with its own.  Only
   this file includes mpi.h; it is compiled only into the MPI build. */
#ifdef TSG_HAVE_MPI
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mpi.h>

#include "core/status_impl.h"
#include "analysis/explore_impl.h"
#include "analysis/explore_mpi.h"

/* Tags: the block messages, and the empty message that ends a rank's
   blocks (after its last, or after a stop).  Messages between two ranks
   arrive in the order sent, so one tag serves every block. */
enum { TAG_BLOCK = 1, TAG_END = 2 };

int tsg_mpi_init(int *argc, char ***argv, int *size)
{
    int rank = 0;
    *size = 1;
    if (MPI_Init(argc, argv) != MPI_SUCCESS)
        return 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return rank;
}

void tsg_mpi_finalize(void)
{
    MPI_Finalize();
}

void tsg_mpi_abort(int code)
{
    MPI_Abort(MPI_COMM_WORLD, code);
}

int tsg_mpi_min(int code)
{
    int out = code;
    MPI_Allreduce(&code, &out, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return out;
}

int tsg_mpi_bcast_int(int v)
{
    MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return v;
}

int tsg_mpi_rank(void)
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank;
}

tsg_status tsg_mpi_share_text(char **text, size_t *len)
{
    int rank;
    unsigned long long l = *len;
    int ok = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Bcast(&l, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    *len = (size_t)l;
    if (l == (unsigned long long)-1)
        return TSG_OK;
    if (rank != 0) {
        *text = malloc((size_t)l + 1);
        ok = *text != NULL;
    }
    ok = tsg_mpi_min(ok);
    if (!ok)
        return TSG_ENOMEM;
    /* in pieces of at most INT_MAX bytes */
    {
        size_t done = 0;
        while (done < (size_t)l) {
            size_t piece = (size_t)l - done > (1u << 30) ? (1u << 30) : (size_t)l - done;
            MPI_Bcast(*text + done, (int)piece, MPI_CHAR, 0, MPI_COMM_WORLD);
            done += piece;
        }
        (*text)[l] = '\0';
    }
    return TSG_OK;
}

/* Rank 0: the blocks before `upto` not yet merged come from the other
   ranks, each until its end message. */
typedef struct {
    int size;
    size_t next;          /* the next block to merge */
    double *buf;          /* one block */
    unsigned char *ended; /* per rank: its end message has come */
} root_state;

static tsg_status receive_upto(tsg_explorer *ex, root_state *rs, size_t upto)
{
    for (; rs->next < upto; rs->next++) {
        const int from = (int)(rs->next % (size_t)rs->size);
        const size_t cnt = tsg_explorer_block_size(ex, rs->next);
        MPI_Status ms;
        tsg_status st;
        if (from == 0 || rs->ended[from])
            continue; /* not started, after a stop */
        if (MPI_Probe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &ms) != MPI_SUCCESS)
            return TSG_EIO;
        if (ms.MPI_TAG == TAG_END) {
            if (MPI_Recv(NULL, 0, MPI_DOUBLE, from, TAG_END, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
                MPI_SUCCESS)
                return TSG_EIO;
            rs->ended[from] = 1; /* stopped: its later blocks were not begun */
            continue;
        }
        if (MPI_Recv(rs->buf, (int)cnt, MPI_DOUBLE, from, TAG_BLOCK, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE) != MPI_SUCCESS)
            return TSG_EIO;
        st = tsg_explorer_merge(ex, rs->next, rs->buf);
        if (st != TSG_OK)
            return st;
    }
    return TSG_OK;
}

/* Rank 0, after every block: the end messages not received yet. */
static tsg_status receive_ends(root_state *rs)
{
    int r;
    for (r = 1; r < rs->size; r++)
        if (!rs->ended[r]) {
            if (MPI_Recv(NULL, 0, MPI_DOUBLE, r, TAG_END, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
                MPI_SUCCESS)
                return TSG_EIO;
            rs->ended[r] = 1;
        }
    return TSG_OK;
}

static tsg_status root_consume(tsg_explorer *ex, size_t block, const double *rec, void *user)
{
    root_state *rs = user;
    tsg_status st = receive_upto(ex, rs, block);
    if (st != TSG_OK)
        return st;
    st = tsg_explorer_merge(ex, block, rec);
    rs->next = block + 1;
    return st;
}

static tsg_status send_consume(tsg_explorer *ex, size_t block, const double *rec, void *user)
{
    (void)user;
    return MPI_Send((void *)rec, (int)tsg_explorer_block_size(ex, block), MPI_DOUBLE, 0, TAG_BLOCK,
                    MPI_COMM_WORLD) == MPI_SUCCESS
               ? TSG_OK
               : TSG_EIO;
}

tsg_status tsg_explore_mpi(const tsg_problem *p, const tsg_explore_options *o,
                           tsg_explore_progress progress, void *user, tsg_catalogue **out,
                           char *msg, size_t msglen)
{
    tsg_explorer *ex = NULL;
    tsg_status st;
    int rank, size, ok;
    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    st = tsg_explorer_alloc(p, o, &ex, msg, msglen);
    /* every rank reads the same problem and options, so they agree; a rank
       that ran out of memory stops them all */
    ok = tsg_mpi_min(st == TSG_OK);
    if (!ok) {
        tsg_explorer_free(ex);
        return st != TSG_OK ? st : TSG_ENOMEM;
    }
    if (rank == 0) {
        root_state rs;
        rs.size = size;
        rs.next = 0;
        rs.buf = malloc(TSG_EXPLORE_BLOCK * tsg_explorer_record_size(ex) * sizeof *rs.buf);
        rs.ended = calloc((size_t)size, 1);
        if (!rs.buf || !rs.ended) {
            free(rs.buf);
            free(rs.ended);
            tsg_explorer_free(ex);
            tsg_mpi_abort(4);
            return TSG_ENOMEM;
        }
        tsg_explorer_set_progress(ex, progress, user);
        st = tsg_explorer_run(ex, 0, (size_t)size, root_consume, &rs);
        if (st == TSG_OK)
            st = receive_upto(ex, &rs, tsg_explorer_nblocks(ex));
        if (st == TSG_OK)
            st = receive_ends(&rs);
        free(rs.buf);
        free(rs.ended);
        if (st != TSG_OK) {
            tsg_say(msg, msglen, "%s", tsg_strerror(st));
            tsg_explorer_free(ex);
            tsg_mpi_abort(4);
            return st;
        }
        st = tsg_explorer_finish(ex, out, msg, msglen);
    } else {
        (void)progress;
        (void)user;
        st = tsg_explorer_run(ex, (size_t)rank, (size_t)size, send_consume, NULL);
        if (st == TSG_OK &&
            MPI_Send(NULL, 0, MPI_DOUBLE, 0, TAG_END, MPI_COMM_WORLD) != MPI_SUCCESS)
            st = TSG_EIO;
        if (st != TSG_OK) {
            tsg_explorer_free(ex);
            tsg_mpi_abort(4);
            return st;
        }
    }
    tsg_explorer_free(ex);
    return st;
}
#endif /* TSG_HAVE_MPI */
