/* SPDX-License-Identifier: MIT */
/* The spool of a document whose head comes last (src/cli/cli.h): solve's
   JSON and --steps report, written as the states come and copied out
   behind their head once the path has ended. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"

/* The bytes a spool keeps in memory before it moves to a file. */
#define SPOOL_MEMORY ((size_t)16 << 20)

int spool_open(spool *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->f = open_memstream(&sp->buf, &sp->len);
    if (!sp->f)
        error("cannot allocate the output buffer: %s", strerror(errno));
    return sp->f ? 0 : -1;
}

int spool_check(spool *sp)
{
    const char *dir = getenv("TMPDIR");
    char *name;
    FILE *f;
    int fd;
    if (sp->on_disk || fflush(sp->f) != 0 || sp->len <= SPOOL_MEMORY)
        return 0;
    if (!dir || !dir[0])
        dir = "/tmp";
    name = malloc(strlen(dir) + 32);
    if (!name)
        return error("%s", tsg_strerror(TSG_ENOMEM)), -1;
    sprintf(name, "%s/tensegrity-XXXXXX", dir);
    fd = mkstemp(name);
    if (fd >= 0)
        unlink(name);
    f = fd >= 0 ? fdopen(fd, "w+") : NULL;
    if (!f || fwrite(sp->buf, 1, sp->len, f) != sp->len) {
        error("cannot write a temporary file in %s: %s", dir, strerror(errno));
        if (f)
            fclose(f);
        else if (fd >= 0)
            close(fd);
        free(name);
        return -1;
    }
    free(name);
    fclose(sp->f);
    free(sp->buf);
    sp->buf = NULL, sp->len = 0;
    sp->f = f;
    sp->on_disk = 1;
    return 0;
}

int spool_copy(spool *sp, FILE *out)
{
    char chunk[1 << 16];
    size_t got;
    if (fflush(sp->f) != 0) {
        error("cannot write a temporary file: %s", strerror(errno));
        return -1;
    }
    if (!sp->on_disk) {
        fwrite(sp->buf, 1, sp->len, out);
        return 0;
    }
    rewind(sp->f);
    while ((got = fread(chunk, 1, sizeof chunk, sp->f)) > 0)
        if (fwrite(chunk, 1, got, out) != got)
            return 0;
    if (ferror(sp->f)) {
        error("cannot read back a temporary file: %s", strerror(errno));
        return -1;
    }
    return 0;
}

void spool_close(spool *sp)
{
    if (sp->f)
        fclose(sp->f);
    free(sp->buf);
    memset(sp, 0, sizeof *sp);
}
