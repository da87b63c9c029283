/* SPDX-License-Identifier: MIT */
/* The property the reader must keep for any input, shared by the libFuzzer
   harness (tests/fuzz_read.c) and the regression test of the inputs it found
   (tests/test_fuzz_regress.c): tsg_read_problem_string() returns TSG_OK with a
   problem, or TSG_EPARSE (or TSG_ENOMEM) with nothing built and a one-line
   message that starts with the file's name and a colon ("NAME: PLACE:" or
   "NAME:LINE:COLUMN:", docs/problem-format.md). */
#ifndef TSG_FUZZ_CHECK_H
#define TSG_FUZZ_CHECK_H

#include <stddef.h>
#include <string.h>

#include "tsg_io.h"

/* Reads text (len bytes, not NUL-terminated) as the file `name`.  Returns NULL
   if the outcome is clean, else what is wrong (static string).  *status
   receives the reader's status and err (errlen bytes) the message; the problem, if any, is
   freed here. */
static __attribute__((unused)) const char *fuzz_check(const char *text, size_t len,
                                                      const char *name, tsg_status *status,
                                                      char *err, size_t errlen)
{
    /* a sentinel: the reader must set *out on success and on failure */
    tsg_problem *problem = (tsg_problem *)&problem;
    size_t nlen = strlen(name);
    *status = tsg_read_problem_string(text, len, name, &problem, err, errlen);
    if (*status == TSG_OK) {
        int empty;
        if (problem == (tsg_problem *)&problem)
            return "TSG_OK without setting the problem";
        /* a thesis problem has a strut at least; a structure of nodes may
           have none (a cable net), but then nodes */
        empty = !problem || (tsg_model_is_general(tsg_problem_model_const(problem))
                                 ? tsg_model_nnodes(tsg_problem_model_const(problem)) < 1
                                 : tsg_model_nstruts(tsg_problem_model_const(problem)) < 1);
        tsg_problem_free(problem);
        return empty ? "TSG_OK without a problem of at least one strut (or, of nodes, one node)"
                     : NULL;
    }
    if (problem)
        return "the problem not set to NULL on failure";
    if (*status == TSG_ENOMEM)
        return NULL;
    if (*status != TSG_EPARSE)
        return "a status other than TSG_OK, TSG_EPARSE and TSG_ENOMEM";
    if (strncmp(err, name, nlen) != 0 || err[nlen] != ':')
        return "a message that does not start with the file's name and a colon";
    if (strlen(err) <= nlen + 2)
        return "a message with nothing after the file's name";
    if (strchr(err, '\n'))
        return "a message of more than one line";
    return NULL;
}

#endif /* TSG_FUZZ_CHECK_H */
