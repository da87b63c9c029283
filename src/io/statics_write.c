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
