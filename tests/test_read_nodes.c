/* SPDX-License-Identifier: MIT */
/* The node problem format (src/io/read_nodes.c): Example 1 written as nodes,
   tests/nodes/example1_nodes.json, read and solved, against the thesis format's
   problems/example1.json solved the same way (the same structure: the
   thesis' strut j is nodes 2j-1 (base, supported in z) and 2j (top)):
   - every node to 1e-9 of the strut length (100 mm) at every state,
   - every tie's tension to 1e-9 of the largest,
   - the same stability class and index at every state;
   and the result's JSON (tsg_write_json) of the node problem carries the
   nodes, the struts' forces and the reactions at the supported nodes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_util.h"
#include "tsg.h"

static void test_example1_nodes(void)
{
    tsg_problem *pt = load("problems/example1.json"), *pn = load("tests/nodes/example1_nodes.json");
    tsg_result *rt = pt ? solve_checked(pt, "Example 1 (thesis format)") : NULL;
    tsg_result *rn = pn ? solve_checked(pn, "Example 1 (node format)") : NULL;
    size_t i, k;
    if (rt && rn) {
        const size_t ns = tsg_result_nsteps(rt);
        double xerr = 0, terr = 0, tmax = 0;
        int same_class = 1;
        test_int((long)tsg_result_nsteps(rn), (long)ns, "Example 1 as nodes: as many states");
        test_int(tsg_model_is_general(tsg_result_model(rn)), 1,
                 "example1_nodes.json is read as a structure of nodes");
        for (i = 0; i < ns && i < tsg_result_nsteps(rn); i++) {
            const tsg_step *a = tsg_result_step(rt, i), *b = tsg_result_step(rn, i);
            for (k = 0; k < 18; k++)
                xerr = fmax(xerr, fabs(a->nodes[k] - b->nodes[k]) / 100);
            for (k = 0; k < 9; k++) {
                terr = fmax(terr, fabs(a->tie_tension[k] - b->tie_tension[k]));
                tmax = fmax(tmax, fabs(a->tie_tension[k]));
            }
            same_class &= a->stab_class == b->stab_class && a->stab_index == b->stab_index;
        }
        test_le(xerr, 1e-9,
                "Example 1 as nodes: every node of every state equals the thesis "
                "format's E_j, A_j (relative to the strut length)");
        test_le(terr, 1e-9 * tmax,
                "Example 1 as nodes: every tension equals the thesis "
                "format's (N; largest tension %.6g)",
                tmax);
        test_int(same_class, 1,
                 "Example 1 as nodes: the stability class and index of every "
                 "state are the thesis format's");
        {
            /* the bases' vertical reactions: the thesis model's reaction
               forces at its bases (Newton's third law per strut) */
            const tsg_step *a = tsg_result_step(rt, ns - 1), *b = tsg_result_step(rn, ns - 1);
            for (k = 0; k < 3; k++)
                test_rel(b->node_reaction[6 * k + 2], a->reaction_force[3 * k + 2], 1e-9,
                         "Example 1 as nodes: base %zu's reaction equals the thesis "
                         "format's (N)",
                         k + 1);
        }
    }
    if (rn) {
        /* the JSON of the node problem: nodes, strut forces, reactions */
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        test_int(f && tsg_write_json(f, pn, rn) == TSG_OK, 1,
                 "tsg_write_json of Example 1 as "
                 "nodes");
        if (f)
            fclose(f);
        test_int(text && strstr(text, "\"nodes\": [\n") != NULL, 1, "its states hold \"nodes\"");
        test_int(text && strstr(text, "{\"nodes\": [1, 2], \"length\": 100, \"force\": ") != NULL,
                 1, "its states hold each strut's nodes and force");
        test_int(text && strstr(text, "{\"node\": 5, \"fix\": [\"z\"], \"force\": [") != NULL, 1,
                 "its states hold the reaction at the supported node 5");
        test_int(text && strstr(text, "{\"node\": 2, \"fix\"") == NULL, 1,
                 "and none at the unsupported node 2");
        free(text);
    }
    tsg_result_free(rt);
    tsg_result_free(rn);
    tsg_problem_free(pt);
    tsg_problem_free(pn);
}

int main(void)
{
    test_example1_nodes();
    return test_summary("test_read_nodes");
}
