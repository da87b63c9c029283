/* SPDX-License-Identifier: MIT */
/* libFuzzer harness for the problem-file reader: every input must give
   TSG_OK (a problem, freed) or a clean TSG_EPARSE (tests/fuzz_check.h);
   anything else aborts, and so does any sanitizer report.  Built and run by
   `make fuzz` (docs/testing.md); the inputs it finds go to tests/fuzz-regress/,
   which tests/test_fuzz_regress.c reads in every `make check`. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    tsg_status st;
    char err[TSG_MESSAGE_MAX] = "";
    const char *why = fuzz_check((const char *)data, size, "fuzz.json", &st, err, sizeof err);
    if (why) {
        fprintf(stderr, "fuzz_read: %s (status %d, message \"%s\")\n", why, (int)st,
                st == TSG_OK ? "" : err);
        abort();
    }
    return 0;
}
