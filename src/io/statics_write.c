/* SPDX-License-Identifier: MIT */
/* The problem file of --write-problem of the statics commands
   (src/io/statics_io.h): the original text parsed by the JSON input
   toolkit as the reader parses it, edited as a cJSON tree (new node
   positions, free lengths, loads) and printed by cJSON, as
   src/io/rewrite.c does for explore --write-start. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "io/json_in.h"
#include "io/out.h"
#include "io/statics_io.h"

/* Replaces (keeping its place) or adds key in obj. */
static int put(cJSON *obj, const char *key, cJSON *item)
{
    if (!item)
        return 0;
    if (cJSON_GetObjectItemCaseSensitive(obj, key))
        return cJSON_ReplaceItemInObjectCaseSensitive(obj, key, item) ? 1 : (cJSON_Delete(item), 0);
    return cJSON_AddItemToObject(obj, key, item) ? 1 : (cJSON_Delete(item), 0);
}

/* [x, y, z] */
static cJSON *triple(const double *x)
{
    return cJSON_CreateDoubleArray(x, 3);
}

static int edit_tree(cJSON *doc, const tsg_problem_edit *e)
{
    static const char *const statics_keys[] = { "prestress", "formfind", "inverse" };
    cJSON *item;
    size_t i, k;
    for (k = 0; k < sizeof statics_keys / sizeof statics_keys[0]; k++)
        cJSON_DeleteItemFromObjectCaseSensitive(doc, statics_keys[k]);
    if (e->source && !put(doc, "source", cJSON_CreateString(e->source)))
        return 0;
    if (e->nodes) {
        cJSON *nodes = cJSON_GetObjectItemCaseSensitive(doc, "nodes");
        const int n = cJSON_GetArraySize(nodes);
        int j;
        for (j = 0; j < n; j++) /* by index: a replaced item is freed */
            if (!cJSON_ReplaceItemInArray(nodes, j, triple(e->nodes + 3 * j)))
                return 0;
        /* each strut's length becomes its nodes' new distance */
        cJSON_ArrayForEach(item, cJSON_GetObjectItemCaseSensitive(doc, "struts"))
            cJSON_DeleteItemFromObjectCaseSensitive(item, "length");
    }
    if (e->free_length) {
        i = 0;
        cJSON_ArrayForEach(item, cJSON_GetObjectItemCaseSensitive(doc, "ties"))
        {
            if (!put(item, "free_length", cJSON_CreateNumber(e->free_length[i])))
                return 0;
            i++;
        }
    }
    if (e->strut_free_length) {
        i = 0;
        cJSON_ArrayForEach(item, cJSON_GetObjectItemCaseSensitive(doc, "struts"))
        {
            if (e->strut_free_length[i] == e->strut_free_length[i] && /* not NaN */
                !put(item, "free_length", cJSON_CreateNumber(e->strut_free_length[i])))
                return 0;
            i++;
        }
    }
    if (e->replace_loads) {
        cJSON *loads = cJSON_CreateArray();
        if (!loads)
            return 0;
        for (i = 0; i < e->nloads; i++) {
            cJSON *l = cJSON_CreateObject();
            if (!l || !cJSON_AddItemToArray(loads, l) ||
                !cJSON_AddNumberToObject(l, "node", (double)(e->load_node[i] + 1)) ||
                !put(l, "force", triple(e->load_force + 3 * i))) {
                cJSON_Delete(loads);
                return 0;
            }
        }
        if (e->nloads == 0) {
            cJSON_Delete(loads);
            cJSON_DeleteItemFromObjectCaseSensitive(doc, "loads");
        } else if (!put(doc, "loads", loads))
            return 0;
    }
    if (e->steps > 0 && !put(doc, "steps", cJSON_CreateNumber(e->steps)))
        return 0;
    return 1;
}

tsg_status tsg_write_problem_edited(FILE *out, const char *text, size_t len,
                                    const tsg_problem_edit *edit)
{
    cJSON *doc = cJSON_ParseWithLength(text, len);
    char *printed;
    if (!doc)
        return cJSON_GetErrorPtr() ? TSG_EPARSE : TSG_ENOMEM;
    if (!edit_tree(doc, edit)) {
        cJSON_Delete(doc);
        return TSG_ENOMEM;
    }
    printed = cJSON_Print(doc);
    cJSON_Delete(doc);
    if (!printed)
        return TSG_ENOMEM;
    fputs(printed, out);
    fputc('\n', out);
    cJSON_free(printed);
    return tsg_write_status(out);
}

tsg_status tsg_write_thesis_edited(FILE *out, const char *text, size_t len, const tsg_model *m,
                                   const double *free_length, const double *q_start)
{
    static const char *const gone[] = { "prestress", "formfind", "inverse", "prism",
                                        "struts",    "ties",     "start" };
    const size_t n = tsg_model_nstruts(m), nt = tsg_model_nties(m);
    cJSON *doc = cJSON_ParseWithLength(text, len), *struts, *ties, *start, *q;
    char *printed;
    size_t i;
    int ok;
    if (!doc)
        return cJSON_GetErrorPtr() ? TSG_EPARSE : TSG_ENOMEM;
    for (i = 0; i < sizeof gone / sizeof gone[0]; i++)
        cJSON_DeleteItemFromObjectCaseSensitive(doc, gone[i]);
    struts = cJSON_CreateArray();
    ties = cJSON_CreateArray();
    start = cJSON_CreateObject();
    q = cJSON_CreateArray();
    if (start && q && cJSON_AddItemToObject(start, "q", q))
        q = cJSON_GetObjectItemCaseSensitive(start, "q"); /* owned by start */
    else {
        cJSON_Delete(q);
        q = NULL;
    }
    ok = struts && ties && start && q;
    for (i = 0; ok && i < n; i++) {
        cJSON *s = cJSON_CreateObject(), *row = cJSON_CreateDoubleArray(q_start + 4 * i, 4);
        if (!row || !cJSON_AddItemToArray(q, row)) {
            cJSON_Delete(row);
            ok = 0;
        }
        if (!s || !cJSON_AddItemToArray(struts, s)) {
            cJSON_Delete(s);
            ok = 0;
        }
        ok = ok && cJSON_AddNumberToObject(s, "length", tsg_model_length(m, i));
    }
    for (i = 0; ok && i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        cJSON *o = cJSON_CreateObject(), *ends = cJSON_CreateArray();
        char e1[32], e2[32];
        snprintf(e1, sizeof e1, "%c%zu", t->end1 == TSG_TOP ? 'A' : 'E', t->strut1 + 1);
        snprintf(e2, sizeof e2, "%c%zu", t->end2 == TSG_TOP ? 'A' : 'E', t->strut2 + 1);
        ok = o && ends && cJSON_AddItemToArray(ties, o) &&
             cJSON_AddStringToObject(o, "name", t->name) && cJSON_AddItemToObject(o, "ends", ends);
        if (!ok) {
            if (ends)
                cJSON_Delete(ends);
            break;
        }
        ok = cJSON_AddItemToArray(ends, cJSON_CreateString(e1)) &&
             cJSON_AddItemToArray(ends, cJSON_CreateString(e2)) &&
             cJSON_AddNumberToObject(o, "k", t->k) &&
             cJSON_AddNumberToObject(o, "free_length", free_length[i]) &&
             cJSON_AddStringToObject(o, "kind", t->kind == TSG_TIE_CABLE ? "cable" : "spring");
    }
    if (!ok) {
        cJSON_Delete(struts);
        cJSON_Delete(ties);
        cJSON_Delete(start);
        cJSON_Delete(doc);
        return TSG_ENOMEM;
    }
    if (!put(doc, "struts", struts) || !put(doc, "ties", ties) || !put(doc, "start", start)) {
        cJSON_Delete(doc);
        return TSG_ENOMEM;
    }
    printed = cJSON_Print(doc);
    cJSON_Delete(doc);
    if (!printed)
        return TSG_ENOMEM;
    fputs(printed, out);
    fputc('\n', out);
    cJSON_free(printed);
    return tsg_write_status(out);
}
