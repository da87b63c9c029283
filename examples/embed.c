/* SPDX-License-Identifier: MIT */
/* A program that embeds the library: solves a problem file and prints its
   final state.  Build against an installed library with
     cc embed.c $(pkg-config --cflags --libs tensegrity) -o embed
   (docs/library.md; tests/install.sh builds and runs it). */
#include <stdio.h>
#include "tsg.h"

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "problems/example1.json";
    FILE *in = fopen(path, "r");
    tsg_problem *problem = NULL;
    tsg_result *result = NULL;
    char err[TSG_MESSAGE_MAX] = "";
    char msg[256];
    size_t j, last;
    if (!in || tsg_read_problem(in, path, &problem, err, sizeof err) != TSG_OK) {
        fprintf(stderr, "embed: %s\n", in ? err : "cannot open the problem file");
        if (in)
            fclose(in);
        return 2;
    }
    fclose(in);
    tsg_status st = tsg_solve(problem, &result, msg, sizeof msg);
    if (!result) {
        fprintf(stderr, "embed: %s: %s\n", tsg_strerror(st), msg);
        tsg_problem_free(problem);
        return 1;
    }
    last = tsg_result_nsteps(result) - 1;
    const tsg_step *s = tsg_result_step(result, last);
    printf("library %s, status %s, state %zu, Pi %.17g\n", tsg_version(),
           tsg_strerror(tsg_result_status(result)), last, s->pi);
    for (j = 0; j < tsg_model_nstruts(tsg_result_model(result)); j++)
        printf("top %zu: %.17g %.17g %.17g\n", j + 1, s->A[3 * j], s->A[3 * j + 1],
               s->A[3 * j + 2]);
    tsg_result_free(result);
    tsg_problem_free(problem);
    return st == TSG_OK ? 0 : 1;
}
