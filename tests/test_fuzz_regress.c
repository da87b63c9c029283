/* SPDX-License-Identifier: MIT */
/* Regression test of the inputs found by fuzzing the problem-file reader
   (`make fuzz`, tests/fuzz_read.c) and of hand-made hostile inputs: every
   file NAME.json of tests/fuzz-regress/ is read with tsg_read_problem_string() and
   must give the outcome listed for it in tests/fuzz-regress/expected.txt
   ("ok" or "parse", the status observed when the file was added and checked
   by hand against docs/problem-format.md), with the clean form of
   tests/fuzz_check.h -- never a crash or a sanitizer report (`make asan`).
   Run from the top of the source tree (or give that directory as argument). */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz_check.h"
#include "test_util.h"

#define DIR_NAME "tests/fuzz-regress"
#define MAX_FILES 1024

/* The expected outcome of `file` in the list, or NULL if it is not listed. */
static const char *expected(const char *list, const char *file, char *out, size_t outlen)
{
    FILE *f = fopen(list, "r");
    char line[512];
    const char *found = NULL;
    if (!f)
        return NULL;
    while (!found && fgets(line, sizeof line, f)) {
        char *tab = strchr(line, '\t');
        if (line[0] == '#' || !tab)
            continue;
        *tab = '\0';
        if (strcmp(line, file) == 0) {
            snprintf(out, outlen, "%s", tab + 1);
            out[strcspn(out, " \t\r\n")] = '\0';
            found = out;
        }
    }
    fclose(f);
    return found;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
    char *names[MAX_FILES];
    size_t n = 0, i;
    DIR *d;
    struct dirent *e;
    if (argc > 1 && chdir(argv[1]) != 0) {
        test_int(0, 1, "chdir %s", argv[1]);
        return test_summary("fuzz-regress");
    }
    d = opendir(DIR_NAME);
    if (!test_int(d != NULL, 1, "%s can be opened", DIR_NAME))
        return test_summary("fuzz-regress");
    while ((e = readdir(d)) != NULL && n < MAX_FILES) {
        size_t l = strlen(e->d_name);
        if (l > 5 && strcmp(e->d_name + l - 5, ".json") == 0)
            names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], by_name);
    /* the directory holds the hand-made inputs at least (30 when written) */
    test_int(n >= 30, 1, "%s holds at least 30 inputs (%zu)", DIR_NAME, n);
    for (i = 0; i < n; i++) {
        char path[512], want[32];
        size_t len;
        char *text;
        tsg_status st = TSG_OK;
        char err[TSG_MESSAGE_MAX] = "";
        const char *why, *got;
        snprintf(path, sizeof path, "%s/%s", DIR_NAME, names[i]);
        if (!test_int(expected(DIR_NAME "/expected.txt", names[i], want, sizeof want) != NULL, 1,
                      "%s is listed in %s/expected.txt", path, DIR_NAME)) {
            free(names[i]);
            continue;
        }
        text = slurp(path, &len);
        if (!test_int(text != NULL, 1, "%s can be read", path)) {
            free(names[i]);
            continue;
        }
        err[0] = '\0';
        why = fuzz_check(text, len, path, &st, err, sizeof err);
        got = st == TSG_OK       ? "ok"
              : st == TSG_EPARSE ? "parse"
              : st == TSG_ENOMEM ? "nomem"
                                 : "other";
        if (why)
            printf("# %s: %s: %s\n", path, why, err);
        else if (st != TSG_OK)
            printf("# %s\n", err);
        test_int(why == NULL && strcmp(got, want) == 0, 1,
                 "%s (%zu bytes): %s, clean (expected %s)", path, len, got, want);
        free(text);
        free(names[i]);
    }
    return test_summary("fuzz-regress");
}
