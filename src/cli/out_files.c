/* SPDX-License-Identifier: MIT */
/* The output of a command (src/cli/cli.h): its files, written all or none
   through temporary files renamed into place, and standard output checked
   at the end (docs/output.md). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"

struct out_file {
    char *name;   /* the target as given, for messages */
    char *target; /* what is replaced: name, or the file its link names */
    char *tmp;    /* the temporary file; NULL: written in place */
    FILE *f;      /* open while it is written */
};

void out_init(out_set *s)
{
    memset(s, 0, sizeof *s);
    s->rc = -1;
}

/* Records a failure (the first one is said); returns NULL. */
static FILE *out_fail(out_set *s, int rc, const char *name, int err)
{
    if (s->rc < 0) {
        if (rc == EXIT_INTERNAL)
            error("%s: %s", name, tsg_strerror(TSG_ENOMEM));
        else
            error("cannot write %s: %s", name, strerror(err ? err : EIO));
        s->rc = rc;
    }
    return NULL;
}

void out_failed(out_set *s, int rc)
{
    if (s->rc < 0)
        s->rc = rc;
}

static char *copy_text(const char *a, const char *b)
{
    char *c = malloc(strlen(a) + strlen(b) + 1);
    return c ? strcat(strcpy(c, a), b) : NULL;
}

/* Opens the file `name` of the set. */
static FILE *open_named(out_set *s, struct out_file *of, const char *name)
{
    struct stat sb;
    mode_t mask;
    int fd;
    if (stat(name, &sb) == 0 && !S_ISREG(sb.st_mode)) {
        /* a device, a FIFO, a directory (then fopen says why not) */
        of->f = fopen(name, "w");
        return of->f ? of->f : out_fail(s, EXIT_USAGE, name, errno);
    }
    if (lstat(name, &sb) == 0 && S_ISLNK(sb.st_mode))
        of->target = realpath(name, NULL); /* NULL for a dangling link */
    if (!of->target)
        of->target = copy_text(name, "");
    if (!of->target)
        return out_fail(s, EXIT_INTERNAL, name, 0);
    of->tmp = copy_text(of->target, ".XXXXXX");
    if (!of->tmp)
        return out_fail(s, EXIT_INTERNAL, name, 0);
    fd = mkstemp(of->tmp);
    if (fd < 0) {
        int e = errno;
        free(of->tmp);
        of->tmp = NULL;
        return out_fail(s, EXIT_USAGE, name, e);
    }
    mask = umask(0);
    umask(mask);
    if (fchmod(fd, 0666 & ~mask) != 0 || !(of->f = fdopen(fd, "w"))) {
        out_fail(s, EXIT_USAGE, name, errno);
        close(fd);
        return NULL;
    }
    return of->f;
}

FILE *out_open(out_set *s, const char *prefix, const char *suffix)
{
    struct out_file *of;
    char *name;
    if (s->rc >= 0)
        return NULL;
    name = copy_text(prefix, suffix ? suffix : "");
    if (!name)
        return out_fail(s, EXIT_INTERNAL, prefix, 0);
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 8;
        struct out_file *grown = realloc(s->file, cap * sizeof *grown);
        if (!grown) {
            out_fail(s, EXIT_INTERNAL, name, 0);
            free(name);
            return NULL;
        }
        s->file = grown, s->cap = cap;
    }
    of = &s->file[s->n++];
    memset(of, 0, sizeof *of);
    of->name = name;
    return open_named(s, of, name);
}

size_t out_close(out_set *s, FILE *f, tsg_status st)
{
    int e = errno;
    long size;
    size_t i;
    for (i = 0; i < s->n && s->file[i].f != f; i++)
        ;
    if (!f || i == s->n)
        return 0;
    size = ftell(f);
    s->file[i].f = NULL;
    if (fclose(f) != 0 && st == TSG_OK)
        st = TSG_EIO, e = errno;
    if (st == TSG_EIO || st == TSG_ENOMEM)
        out_fail(s, exit_write_failed(st), s->file[i].name, e);
    else if (st != TSG_OK && s->rc < 0) {
        error("cannot render %s: %s", s->file[i].name, tsg_strerror(st));
        s->rc = exit_write_failed(st);
    }
    return st == TSG_OK && size > 0 ? (size_t)size : 0;
}

size_t out_write(out_set *s, const char *prefix, const char *suffix, out_writer write,
                 const void *what)
{
    FILE *f = out_open(s, prefix, suffix);
    if (!f)
        return 0;
    errno = 0;
    return out_close(s, f, write(f, what));
}

int out_is_stdout(const char *prefix)
{
    return prefix && strcmp(prefix, "-") == 0;
}

int out_table_stdout(FILE *out, const char *name, out_writer write, const void *what)
{
    tsg_status st;
    fprintf(out, "# %s\n", name);
    errno = 0;
    st = write(out, what);
    if (st != TSG_OK && st != TSG_EIO) {
        error("cannot render %s: %s", name, tsg_strerror(st));
        return exit_write_failed(st);
    }
    fputc('\n', out);
    return out_flushed(out);
}

int out_commit(out_set *s)
{
    size_t i;
    int rc;
    for (i = 0; i < s->n; i++)
        if (s->file[i].f)
            out_close(s, s->file[i].f, TSG_OK);
    for (i = 0; i < s->n; i++) {
        struct out_file *of = &s->file[i];
        if (of->tmp && s->rc < 0 && rename(of->tmp, of->target) != 0)
            out_fail(s, EXIT_USAGE, of->name, errno);
        else if (of->tmp && s->rc < 0)
            of->tmp[0] = '\0';
    }
    for (i = 0; i < s->n; i++) {
        struct out_file *of = &s->file[i];
        if (of->tmp && of->tmp[0])
            remove(of->tmp);
        free(of->tmp);
        free(of->target);
        free(of->name);
    }
    free(s->file);
    rc = s->rc;
    out_init(s);
    return rc;
}

void out_abort(out_set *s)
{
    out_failed(s, EXIT_USAGE);
    out_commit(s);
}

/* ---------------------------------------------------------- standard output */

/* Set once a write error on standard output is said (said once). */
static int stdout_failed = 0;

int out_flushed(FILE *out)
{
    if (fflush(out) != 0 || ferror(out)) {
        if (!stdout_failed)
            error("write error on standard output: %s", strerror(errno ? errno : EIO));
        stdout_failed = 1;
        return EXIT_USAGE;
    }
    return -1;
}

int out_close_stdout(int rc)
{
    if ((ferror(stdout) || fclose(stdout) != 0) && !stdout_failed) {
        error("write error on standard output: %s", strerror(errno ? errno : EIO));
        if (rc == EXIT_CONVERGED || rc == EXIT_NOCONV)
            rc = EXIT_USAGE;
    }
    return rc;
}
