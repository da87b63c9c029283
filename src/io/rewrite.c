/* SPDX-License-Identifier: MIT */
/* Problem files rewritten: the problem file of explore --write-start, with
   an equilibrium of the catalogue as its start (docs/explore.md).  The text
   is parsed by the JSON input toolkit as the reader parses it, edited as a
   cJSON tree and printed by cJSON. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "core/status_impl.h"
#include "io/json_in.h"
#include "io/out.h"
#include "tsg_explore.h"

/* Replaces (keeping its place) or adds key in obj. */
static int set_key(cJSON *obj, const char *key, cJSON *item)
{
    if (!item)
        return 0;
    if (cJSON_GetObjectItemCaseSensitive(obj, key))
        return cJSON_ReplaceItemInObjectCaseSensitive(obj, key, item) ? 1 : (cJSON_Delete(item), 0);
    return cJSON_AddItemToObject(obj, key, item) ? 1 : (cJSON_Delete(item), 0);
}

/* The loads array with every "turning_force" load replaced by the dead
   loads of the catalogue's model (one per strut it acts on); a load on a
   node (a structure of nodes) is copied. */
static cJSON *dead_loads(const cJSON *loads, const tsg_model *m, int *ok)
{
    const size_t n = tsg_model_nstruts(m), nl = tsg_model_nloads(m);
    cJSON *outl = cJSON_CreateArray();
    const cJSON *l;
    size_t mi = 0;
    *ok = outl != NULL;
    cJSON_ArrayForEach(l, loads)
    {
        const cJSON *st = cJSON_GetObjectItemCaseSensitive(l, "strut");
        size_t cnt = cJSON_IsString(st) ? n : 1, r;
        if (!*ok)
            break;
        if (!cJSON_GetObjectItemCaseSensitive(l, "turning_force")) {
            *ok = cJSON_AddItemToArray(outl, cJSON_Duplicate(l, 1));
            mi += st ? cnt : 0; /* a load on a node is no strut load */
            continue;
        }
        for (r = 0; r < cnt && *ok; r++, mi++) {
            cJSON *d = cJSON_Duplicate(l, 1);
            const tsg_load *ml;
            double f[3];
            if (!d || mi >= nl) {
                cJSON_Delete(d);
                *ok = 0;
                break;
            }
            ml = tsg_model_load(m, mi);
            memcpy(f, ml->force, sizeof f);
            cJSON_DeleteItemFromObjectCaseSensitive(d, "turning_force");
            *ok = set_key(d, "strut", cJSON_CreateNumber((double)(ml->strut + 1))) &&
                  set_key(d, "force", cJSON_CreateDoubleArray(f, 3)) &&
                  cJSON_AddItemToArray(outl, d);
        }
    }
    return outl;
}

/* text (len bytes, the problem file as it was read) parsed as the problem
   reader parses it, into *root (an object; cJSON_Delete()).  TSG_EPARSE,
   with the reader's message in msg, or TSG_ENOMEM. */
static tsg_status parse_object(const char *text, size_t len, cJSON **root, char *msg, size_t msglen)
{
    char *copy = len < (size_t)-1 ? malloc(len + 1) : NULL;
    tsg_jin_place top = tsg_jin_top();
    tsg_jin_reader r;
    char err[TSG_MESSAGE_MAX] = "";
    *root = NULL;
    if (!copy) {
        tsg_say(msg, msglen, "out of memory");
        return TSG_ENOMEM;
    }
    memcpy(copy, text, len);
    copy[len] = '\0';
    r.name = "(input)", r.msg = err, r.msglen = sizeof err, r.status = TSG_OK,
    r.max_count = (size_t)-1, r.max_bytes = (size_t)-1;
    if (tsg_jin_parse(&r, copy, len, root) && !cJSON_IsObject(*root))
        tsg_jin_expected(&r, &top, "a JSON object", *root);
    free(copy);
    if (r.status == TSG_OK)
        return TSG_OK;
    cJSON_Delete(*root);
    *root = NULL;
    tsg_say(msg, msglen, "%s", r.status == TSG_ENOMEM ? "out of memory" : err);
    return r.status;
}

/* A structure of nodes: "nodes" replaced by the equilibrium's, every strut
   given its model length (so that it stays the same whatever the nodes),
   "start" the nodes and "steps" 1.  0 if out of memory. */
static int nodes_start(cJSON *root, const tsg_model *m, const tsg_equilibrium *e)
{
    const size_t nn = tsg_model_nnodes(m);
    cJSON *rows = cJSON_CreateArray(), *struts = cJSON_GetObjectItemCaseSensitive(root, "struts");
    size_t i;
    int ok = rows != NULL;
    for (i = 0; i < nn && ok; i++)
        ok = cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(e->nodes + 3 * i, 3));
    if (!ok) {
        cJSON_Delete(rows);
        return 0;
    }
    ok = set_key(root, "nodes", rows);
    for (i = 0; ok && cJSON_IsArray(struts) && i < tsg_model_nstruts(m); i++) {
        cJSON *s = cJSON_GetArrayItem(struts, (int)i);
        if (cJSON_IsObject(s))
            ok = set_key(s, "length", cJSON_CreateNumber(tsg_model_length(m, i)));
    }
    if (ok)
        ok = set_key(root, "start", cJSON_CreateString("nodes"));
    if (ok)
        ok = set_key(root, "steps", cJSON_CreateNumber(1));
    return ok;
}

tsg_status tsg_write_catalogue_start(FILE *out, const char *text, size_t len,
                                     const tsg_catalogue *c, size_t k, char *msg, size_t msglen)
{
    const tsg_equilibrium *e = tsg_catalogue_entry(c, k);
    const tsg_model *m;
    cJSON *root, *start = NULL, *rows = NULL, *loads;
    char *printed;
    size_t n, j;
    tsg_status st;
    int ok = 1;
    if (!e) {
        tsg_say(msg, msglen, "there is no equilibrium %zu (the catalogue has %zu)", k + 1,
                tsg_catalogue_count(c));
        return TSG_EINVAL;
    }
    m = tsg_catalogue_model(c);
    n = tsg_model_nstruts(m);
    st = parse_object(text, len, &root, msg, msglen);
    if (st != TSG_OK)
        return st;
    if (e->nodes) {
        ok = nodes_start(root, m, e);
        loads = cJSON_GetObjectItemCaseSensitive(root, "loads");
        if (ok && cJSON_IsArray(loads)) {
            cJSON *d = dead_loads(loads, m, &ok);
            if (ok)
                ok = set_key(root, "loads", d);
            else
                cJSON_Delete(d);
        }
        goto print;
    }
    start = cJSON_CreateObject();
    rows = cJSON_CreateArray();
    ok = start && rows;
    for (j = 0; j < n && ok; j++)
        ok = cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(e->q + 4 * j, 4));
    if (ok) {
        ok = cJSON_AddItemToObject(start, "q", rows);
        rows = NULL;
    }
    if (ok) {
        ok = set_key(root, "start", start);
        start = NULL;
    }
    if (ok)
        ok = set_key(root, "steps", cJSON_CreateNumber(1));
    loads = cJSON_GetObjectItemCaseSensitive(root, "loads");
    if (ok && cJSON_IsArray(loads)) {
        cJSON *d = dead_loads(loads, m, &ok);
        if (ok)
            ok = set_key(root, "loads", d);
        else
            cJSON_Delete(d);
    }
    cJSON_Delete(rows);
    cJSON_Delete(start);
print:
    printed = ok ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!printed) {
        tsg_say(msg, msglen, "out of memory");
        return TSG_ENOMEM;
    }
    fputs(printed, out);
    fputc('\n', out);
    cJSON_free(printed);
    return tsg_write_status(out);
}
