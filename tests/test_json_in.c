/* SPDX-License-Identifier: MIT */
/* Tests of the JSON input toolkit (src/io/json_in.h) through its two
   readers: a broken file gets the same message from the problem reader
   (tsg_read_problem_string, tensegrity solve) and from the result reader
   (tsg_render_read_string, tensegrity render).  The faults are those of the
   text, before any document is interpreted: emptiness, NUL bytes, syntax
   errors of every kind the explainer tells apart, invalid UTF-8, raw
   control characters and \u0000 in strings; and every truncation of a real
   result document.  Run from the top of the source tree. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "test_util.h"
#include "tsg_io.h"
#include "tsg_render.h"

/* Reads text (len bytes) with both readers as "broken.json": the status and
   message of each.  Returns 1 if both fail with TSG_EPARSE and nothing
   built. */
static int read_both(const char *text, size_t len, const char *name, char *problem,
                     char *result) /* TSG_MESSAGE_MAX bytes each */
{
    tsg_problem *p = (tsg_problem *)problem; /* must come back NULL */
    tsg_render_doc *d = (tsg_render_doc *)result;
    tsg_status sp = tsg_read_problem_string(text, len, name, &p, problem, TSG_MESSAGE_MAX);
    tsg_status sr = tsg_render_read_string(text, len, name, &d, result, TSG_MESSAGE_MAX);
    int ok = sp == TSG_EPARSE && sr == TSG_EPARSE && !p && !d;
    if (sp == TSG_OK)
        tsg_problem_free(p);
    if (sr == TSG_OK)
        tsg_render_free(d);
    return ok;
}

/* Broken texts with the message both readers must give.  The messages are
   the explainer's (src/io/json_syntax.c), the same as the problem reader
   gave before the result reader shared it (tests/bad/expected.txt has the
   same forms); positions are line:column of the fault, counted by hand. */
static void check_broken_texts(void)
{
    static const struct {
        const char *text;
        size_t len; /* 0: strlen(text) */
        const char *message;
    } cases[] = {
        { "", 0, "broken.json: (top level): the file is empty (expected a JSON object)" },
        { "  \n\t ", 0, "broken.json: (top level): the file is empty (expected a JSON object)" },
        { "{\"a\": 1,}", 0, "broken.json:1:9: invalid JSON: trailing comma before '}'" },
        { "{\"a\": [1, 2,]}", 0, "broken.json:1:13: invalid JSON: trailing comma before ']'" },
        { "{\"a\": 1, b: 2}", 0,
          "broken.json:1:10: invalid JSON: expected a key in double quotes, got character 'b'" },
        { "{\"a\": \"xyz", 0, "broken.json:1:7: invalid JSON: unterminated string" },
        { "{\"a\": \"x\\qy\"}", 0,
          "broken.json:1:9: invalid JSON: invalid escape sequence in string" },
        { "{\"a\": [1, 2,\n", 0, "broken.json:2:1: invalid JSON: unexpected end of input" },
        { "{\"a\": tru", 0, "broken.json:1:10: invalid JSON: unexpected end of input" },
        { "{} {}", 0,
          "broken.json:1:4: invalid JSON: unexpected character '{' after the end of the top-level "
          "value" },
        { "x", 0, "broken.json:1:1: invalid JSON: expected a JSON object, got character 'x'" },
        { "{\"a\" 1}", 0,
          "broken.json:1:6: invalid JSON: expected ':' after the key, got character '1'" },
        { "{\"a\": }", 0, "broken.json:1:7: invalid JSON: expected a value, got character '}'" },
        { "{\"a\": [1 2]}", 0,
          "broken.json:1:10: invalid JSON: expected ',' or ']', got character '2'" },
        { "{\"a\": 1 \"b\": 2}", 0,
          "broken.json:1:9: invalid JSON: expected ',' or '}', got character '\"'" },
        { "{\"a\": \"x\ny\"}", 0,
          "broken.json:1:9: invalid JSON: a raw control character (byte 0x0A) in a string, which "
          "JSON requires escaped (\\u000A)" },
        { "{\"a\": \"\xff\"}", 0,
          "broken.json:1:8: invalid JSON: byte 0xFF is not valid UTF-8 (JSON text is UTF-8)" },
        { "{\"a\": \"\xc3\x28\"}", 0,
          "broken.json:1:8: invalid JSON: byte 0xC3 is not valid UTF-8 (JSON text is UTF-8)" },
        { "{\"a\": \"x\\u0000\"}", 0,
          "broken.json:1:9: invalid JSON: a string holds \\u0000 (a NUL character), which "
          "tensegrity's problem and result files cannot carry" },
        { "{\"a\": 1}\0{}", 11,
          "broken.json:1:9: invalid JSON: a NUL byte (0x00), which JSON text "
          "cannot hold" },
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        size_t len = cases[i].len ? cases[i].len : strlen(cases[i].text);
        char ep[TSG_MESSAGE_MAX] = "", er[TSG_MESSAGE_MAX] = "";
        memset(ep, 0, sizeof ep);
        memset(er, 0, sizeof er);
        test_int(read_both(cases[i].text, len, "broken.json", ep, er), 1,
                 "broken text %zu: both readers fail with TSG_EPARSE and build nothing", i + 1);
        test_str(ep, cases[i].message, "broken text %zu: the problem reader's message", i + 1);
        test_str(er, cases[i].message, "broken text %zu: the result reader's message", i + 1);
    }
    {
        /* nesting deeper than the parser takes: the same message, whatever
           it is */
        char deep[2001];
        char ep[TSG_MESSAGE_MAX] = "", er[TSG_MESSAGE_MAX] = "";
        memset(deep, '[', sizeof deep - 1);
        deep[sizeof deep - 1] = '\0';
        test_int(read_both(deep, strlen(deep), "deep.json", ep, er), 1,
                 "2000 nested arrays: both readers fail with TSG_EPARSE");
        test_str(er, ep, "2000 nested arrays: the same message");
    }
}

/* A real result, Example 1's (tensegrity solve --json), cut at every 97th
   byte: each cut is a broken file, and both readers say the same of it. */
static void check_truncations(void)
{
    tsg_problem *p = load("problems/example1.json");
    tsg_result *r = NULL;
    char *json = NULL;
    size_t len = 0, cut, tried = 0, same = 0;
    FILE *m;
    if (!p || tsg_solve(p, &r, NULL, 0) != TSG_OK) {
        test_int(0, 1, "problems/example1.json is solved");
        tsg_problem_free(p);
        tsg_result_free(r);
        return;
    }
    m = open_memstream(&json, &len);
    if (m) {
        tsg_write_json(m, p, r);
        fclose(m);
    }
    for (cut = 0; json && cut + 2 < len; cut += 97) {
        char ep[TSG_MESSAGE_MAX] = "", er[TSG_MESSAGE_MAX] = "";
        tried++;
        if (read_both(json, cut, "cut.json", ep, er) && strcmp(ep, er) == 0)
            same++;
        else if (tried - same == 1)
            printf("  cut at %zu:\n    problem reader: %s\n    result reader:  %s\n", cut, ep, er);
    }
    test_int((long)same, (long)tried,
             "Example 1's result cut at every 97th byte (%zu bytes): "
             "both readers fail with the same message at each cut",
             len);
    free(json);
    tsg_result_free(r);
    tsg_problem_free(p);
}

int main(int argc, char **argv)
{
    if (argc > 1 && chdir(argv[1]) != 0) {
        perror(argv[1]);
        return 1;
    }
    check_broken_texts();
    check_truncations();
    return test_summary("json_in");
}
