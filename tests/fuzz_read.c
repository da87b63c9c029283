/* libFuzzer harness for the problem-file reader: every input must give
   TSG_OK (a problem, freed here) or TSG_EPARSE with a one-line message that
   names the file, and nothing built.  Not part of `make`; the build command
   is in docs/problem-format.md ("Fuzzing the reader"). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tsg_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char name[] = "fuzz.json";
    tsg_problem *problem = NULL;
    tsg_error err;
    tsg_status st = tsg_read_problem_string((const char *)data, size, name, &problem, &err);
    if (st == TSG_OK) {
        if (!problem)
            abort();
        tsg_problem_free(problem);
        return 0;
    }
    /* out of memory is allowed; anything else must be a clean parse error */
    if (st != TSG_ENOMEM &&
        (st != TSG_EPARSE || problem != NULL ||
         strncmp(err.message, name, sizeof name - 1) != 0 || strchr(err.message, '\n')))
        abort();
    return 0;
}
