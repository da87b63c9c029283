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

/* Elastic struts under gravity against an independent computation: a
   tripod of three elastic struts (k = 2, free length 50) from pinned nodes
   at radius 30 in z = 0 to the apex (0, 0, 40), the apex held in x and y,
   10 N down at the apex, each strut weighing 4 N.  The apex carries the
   load and half of each strut's weight, so at its height z (strut length
   l = sqrt(30^2 + z^2)) 3 k (50 - l) z / l = 10 + 3 * 4 / 2, solved here
   by bisection on the branch of the start (z in [20, 40]; the balance has
   a second root below, past the snap-through); each strut's compression is k (50 - l), and the supports
   carry the whole load, 10 + 3 * 4 = 22 N up. */
static void test_elastic_gravity(void)
{
    static const char text[] =
        "{\"source\": \"closed form\", \"nodes\": [[30, 0, 0], [-15, 25.98076211353316, 0],"
        " [-15, -25.98076211353316, 0], [0, 0, 40]],"
        " \"struts\": [{\"nodes\": [1, 4], \"k\": 2, \"free_length\": 50},"
        " {\"nodes\": [2, 4], \"k\": 2, \"free_length\": 50},"
        " {\"nodes\": [3, 4], \"k\": 2, \"free_length\": 50}],"
        " \"supports\": [{\"node\": 1, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 2, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 3, \"fix\": [\"x\", \"y\", \"z\"]},"
        " {\"node\": 4, \"fix\": [\"x\", \"y\"]}],"
        " \"loads\": [{\"node\": 4, \"force\": [0, 0, -10]}],"
        " \"gravity\": {\"strut_weight\": 4}, \"steps\": 2}";
    char msg[TSG_MESSAGE_MAX] = "";
    tsg_problem *p = NULL;
    tsg_result *r;
    double lo = 20, hi = 40, z,
           l; /* the branch from the start: 16 - f falls from > 0 at 20 to -16 at 40 */
    int it;
    for (it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi), lm = sqrt(900 + mid * mid);
        if (6 * (50 - lm) * mid / lm - 16 > 0)
            lo = mid; /* the struts push more than the load: the apex is higher */
        else
            hi = mid;
    }
    z = 0.5 * (lo + hi), l = sqrt(900 + z * z);
    test_int(tsg_read_problem_string(text, sizeof text - 1, "tripod.json", &p, msg, sizeof msg),
             TSG_OK, "elastic struts with gravity: read (%s)", msg);
    if (!p)
        return;
    test_int((long)tsg_model_nbars(tsg_problem_model_const(p)), 3,
             "a strut with k and free_length is elastic");
    r = solve_checked(p, "elastic tripod under gravity");
    if (r) {
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        size_t j;
        test_rel(s->nodes[11], z, 1e-10, "the apex's height (bisection of the balance)");
        for (j = 0; j < 3; j++)
            test_rel(s->strut_force[j], 2 * (50 - l), 1e-10,
                     "strut %zu's compression k (50 - l) (N)", j + 1);
        test_rel(s->node_reaction[2] + s->node_reaction[5] + s->node_reaction[8], 22, 1e-12,
                 "the supports push up by 10 + 3 * 4 (N)");
        test_le(s->nodal_imbalance, 1e-10, "the nodal balance with the struts' forces");
        {
            char *out = NULL, expect[128];
            size_t len = 0;
            FILE *f = open_memstream(&out, &len);
            if (f) {
                tsg_write_json(f, p, r);
                fclose(f);
            }
            snprintf(expect, sizeof expect, "{\"nodes\": [2, 4], \"length\": ");
            test_int(out && strstr(out, expect) && strstr(out, "\"elastic\": true}") != NULL, 1,
                     "the JSON lists them as struts: length, force and \"elastic\"");
            free(out);
        }
        tsg_result_free(r);
    }
    tsg_problem_free(p);
}

/* The opener of the tests: a table's path from the folder arg. */
static FILE *open_in(void *arg, const char *path, char *msg, size_t msglen)
{
    char full[512];
    FILE *f;
    snprintf(full, sizeof full, "%s/%s", (const char *)arg, path);
    f = fopen(full, "r");
    if (!f)
        snprintf(msg, msglen, "%s: cannot open", full);
    return f;
}

static void close_in(void *arg, FILE *f)
{
    (void)arg;
    fclose(f);
}

/* Example 1 as nodes from CSV tables (tests/tables/example1.json: a nodes,
   a members, a supports and a loads table, with a comment line, CRLF line
   ends, a blank line, spaces and quoted names) solves exactly as the same
   structure from JSON (tests/nodes/example1_nodes.json): every state's
   nodes, tensions, strut forces and reactions equal, to 0 (the same model
   built in the same order).  A reader without an opener refuses the
   tables. */
static void test_tables(void)
{
    tsg_table_opener op = { open_in, close_in, (void *)"tests/tables" };
    tsg_problem *pj = load("tests/nodes/example1_nodes.json"), *pc = NULL;
    char msg[TSG_MESSAGE_MAX] = "";
    size_t len = 0;
    char *text = slurp("tests/tables/example1.json", &len);
    tsg_status st =
        text ? tsg_read_problem_tables(text, len, "example1.json", NULL, &op, &pc, msg, sizeof msg)
             : TSG_EIO;
    test_int(st, TSG_OK, "Example 1 from CSV tables: read (%s)", msg);
    if (text) {
        tsg_problem *none = NULL;
        test_int(tsg_read_problem_string(text, len, "example1.json", &none, msg, sizeof msg),
                 TSG_EPARSE, "a reader without an opener refuses the tables");
        test_int(strstr(msg, "tables: this reader opens no file") != NULL, 1, "... saying so (%s)",
                 msg);
    }
    if (pj && pc) {
        tsg_result *rj = solve_checked(pj, "Example 1 from JSON"),
                   *rc = solve_checked(pc, "Example 1 from CSV");
        if (rj && rc && tsg_result_nsteps(rj) == tsg_result_nsteps(rc)) {
            double d = 0;
            size_t i, k;
            const tsg_model *m = tsg_result_model(rj);
            for (i = 0; i < tsg_result_nsteps(rj); i++) {
                const tsg_step *a = tsg_result_step(rj, i), *b = tsg_result_step(rc, i);
                for (k = 0; k < 3 * tsg_model_nnodes(m); k++)
                    d = fmax(d, fmax(fabs(a->nodes[k] - b->nodes[k]),
                                     fabs(a->node_reaction[k] - b->node_reaction[k])));
                for (k = 0; k < tsg_model_nties(m); k++)
                    d = fmax(d, fabs(a->tie_tension[k] - b->tie_tension[k]));
                for (k = 0; k < tsg_model_nstruts(m); k++)
                    d = fmax(d, fabs(a->strut_force[k] - b->strut_force[k]));
            }
            test_abs(d, 0, 0,
                     "CSV against JSON: every node, tension, strut force and reaction of every "
                     "state the same (largest difference)");
            test_str(tsg_model_tie(tsg_result_model(rc), 8)->name, "L3",
                     "the quoted name of the members table's last tie");
        } else {
            test_int(0, 1, "both solves give states, as many");
        }
        tsg_result_free(rj);
        tsg_result_free(rc);
    }
    free(text);
    tsg_problem_free(pj);
    tsg_problem_free(pc);
}

int main(void)
{
    test_tables();
    test_example1_nodes();
    test_elastic_gravity();
    return test_summary("test_read_nodes");
}
