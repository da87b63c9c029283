/* SPDX-License-Identifier: MIT */
/* numdiff: compares two text files token by token, numbers within a
   tolerance and everything else exactly (cf. cminpack's cmpfiles).

   Usage: numdiff [-r RELTOL] [-a ABSTOL] [-n MAXDIFF] EXPECTED ACTUAL

   Both files are split into tokens: numbers (an optional sign, digits with
   an optional point, an optional exponent) and words (runs of other
   non-blank characters).  Blanks only separate tokens, so alignment may
   change.  Words must be equal; a number x matches the expected e when
   |x - e| <= max(ABSTOL, RELTOL * |e|).  The first MAXDIFF (10) differences
   are printed with their line numbers.  Exit status: 0 the files match,
   1 they differ, 2 usage or I/O error. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEFAULT_REL 1e-8
#define DEFAULT_ABS 1e-9
#define DEFAULT_MAXDIFF 10

typedef struct {
    const char *text; /* whole file, NUL-terminated */
    const char *pos;  /* scan position */
    long line;        /* line of pos, from 1 */
    const char *name;
} scanner;

typedef struct {
    const char *start; /* NULL at the end of the file */
    size_t len;
    int is_number;
    double value;
    long line;
} token;

static int usage(void)
{
    fputs("Usage: numdiff [-r RELTOL] [-a ABSTOL] [-n MAXDIFF] EXPECTED ACTUAL\n", stderr);
    return 2;
}

/* Reads the whole of `path` ("-": standard input) into a new string. */
static char *slurp(const char *path)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    char *buf = NULL, *grown;
    size_t len = 0, cap = 0, got;

    if (!f) {
        fprintf(stderr, "numdiff: %s: %s\n", path, strerror(errno));
        return NULL;
    }
    do {
        if (cap - len < 4096) {
            cap = cap ? 2 * cap : 65536;
            grown = realloc(buf, cap + 1);
            if (!grown) {
                fprintf(stderr, "numdiff: %s: out of memory\n", path);
                free(buf);
                buf = NULL;
                break;
            }
            buf = grown;
        }
        got = fread(buf + len, 1, cap - len, f);
        len += got;
    } while (got > 0);
    if (buf && ferror(f)) {
        fprintf(stderr, "numdiff: %s: read error\n", path);
        free(buf);
        buf = NULL;
    }
    if (f != stdin)
        fclose(f);
    if (buf)
        buf[len] = '\0';
    return buf;
}

/* Length of the number starting at s, or 0 if none starts there. */
static size_t number_length(const char *s)
{
    const char *p = s;
    size_t digits = 0;
    if (*p == '+' || *p == '-')
        p++;
    for (; isdigit((unsigned char)*p); p++)
        digits++;
    if (*p == '.')
        for (p++; isdigit((unsigned char)*p); p++)
            digits++;
    if (!digits)
        return 0;
    if (*p == 'e' || *p == 'E') {
        const char *e = p + 1;
        if (*e == '+' || *e == '-')
            e++;
        if (isdigit((unsigned char)*e)) {
            while (isdigit((unsigned char)*e))
                e++;
            p = e;
        }
    }
    return (size_t)(p - s);
}

static void next_token(scanner *sc, token *t)
{
    const char *p = sc->pos;
    size_t n;

    while (*p && isspace((unsigned char)*p)) {
        if (*p == '\n')
            sc->line++;
        p++;
    }
    t->line = sc->line;
    if (!*p) {
        t->start = NULL;
        t->len = 0;
        sc->pos = p;
        return;
    }
    t->start = p;
    n = number_length(p);
    if (n) {
        char buf[512];
        size_t k = n < sizeof buf - 1 ? n : sizeof buf - 1;
        memcpy(buf, p, k);
        buf[k] = '\0';
        t->is_number = 1;
        t->value = strtod(buf, NULL);
        t->len = n;
    } else {
        const char *q = p;
        while (*q && !isspace((unsigned char)*q) && (q == p || !number_length(q)))
            q++;
        t->is_number = 0;
        t->len = (size_t)(q - p);
    }
    sc->pos = p + t->len;
}

static void print_token(const token *t)
{
    if (!t->start)
        fputs("end of file", stdout);
    else
        printf("'%.*s'", (int)(t->len > 60 ? 60 : t->len), t->start);
}

int main(int argc, char **argv)
{
    double rel = DEFAULT_REL, abs_tol = DEFAULT_ABS;
    long maxdiff = DEFAULT_MAXDIFF, ndiff = 0;
    char *text[2] = { NULL, NULL }, *end;
    scanner sc[2];
    int c, k, rc = 2;

    while ((c = getopt(argc, argv, "r:a:n:")) != -1) {
        switch (c) {
        case 'r':
            rel = strtod(optarg, &end);
            if (*end || rel < 0)
                return usage();
            break;
        case 'a':
            abs_tol = strtod(optarg, &end);
            if (*end || abs_tol < 0)
                return usage();
            break;
        case 'n':
            maxdiff = strtol(optarg, &end, 10);
            if (*end || maxdiff < 0)
                return usage();
            break;
        default: return usage();
        }
    }
    if (argc - optind != 2)
        return usage();
    for (k = 0; k < 2; k++) {
        text[k] = slurp(argv[optind + k]);
        if (!text[k])
            goto out;
        sc[k].text = sc[k].pos = text[k];
        sc[k].line = 1;
        sc[k].name = argv[optind + k];
    }
    for (;;) {
        token e, a;
        const char *why = NULL;
        double tol = 0;
        next_token(&sc[0], &e);
        next_token(&sc[1], &a);
        if (!e.start && !a.start)
            break;
        if (!e.start || !a.start) {
            why = "one file ends first";
        } else if (e.is_number && a.is_number) {
            tol = fmax(abs_tol, rel * fabs(e.value));
            if (!(fabs(a.value - e.value) <= tol))
                why = "numbers differ";
        } else if (e.is_number != a.is_number || e.len != a.len ||
                   memcmp(e.start, a.start, e.len) != 0) {
            why = "text differs";
        }
        if (!why)
            continue;
        if (ndiff++ < maxdiff) {
            printf("%s:%ld: ", sc[0].name, e.line);
            print_token(&e);
            printf(" vs %s:%ld: ", sc[1].name, a.line);
            print_token(&a);
            if (e.start && a.start && e.is_number && a.is_number)
                printf(" (%s by %.3g > tol %.3g)\n", why, fabs(a.value - e.value), tol);
            else
                printf(" (%s)\n", why);
        }
        if (!e.start || !a.start)
            break;
    }
    if (ndiff > maxdiff)
        printf("numdiff: %ld differences in all\n", ndiff);
    rc = ndiff ? 1 : 0;
out:
    free(text[0]);
    free(text[1]);
    return rc;
}
