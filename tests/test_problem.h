/* Reading a bundled problem file in a test: a failure to open or read it is
   a failed check (shared by the C tests that solve the bundled problems). */
#ifndef TSG_TEST_PROBLEM_H
#define TSG_TEST_PROBLEM_H

#include "test.h"
#include "tsg.h"

static __attribute__((unused)) tsg_problem *load(const char *path)
{
    FILE *f = fopen(path, "r");
    tsg_problem *p = NULL;
    tsg_error err;
    if (!f || tsg_read_problem(f, path, &p, &err) != TSG_OK) {
        test_int(0, 1, "read %s", path);
        p = NULL;
    }
    if (f)
        fclose(f);
    return p;
}

#endif /* TSG_TEST_PROBLEM_H */
