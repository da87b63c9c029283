/* SPDX-License-Identifier: MIT */
/* Messages of the status codes, and the private helpers of status_impl.h. */
#include <stdarg.h>
#include <stdio.h>
#include <time.h>

#include "core/status_impl.h"
#include "tsg_status.h"

void tsg_say(char *msg, size_t len, const char *fmt, ...)
{
    va_list ap;
    if (!msg || len == 0)
        return;
    va_start(ap, fmt);
    vsnprintf(msg, len, fmt, ap);
    va_end(ap);
}

double tsg_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

const char *tsg_strerror(tsg_status status)
{
    switch (status) {
    case TSG_OK: return "success";
    case TSG_ENOCONV: return "did not converge";
    case TSG_ESINGULAR: return "singular system";
    case TSG_EDOMAIN: return "configuration outside the model's domain";
    case TSG_EINVAL: return "invalid argument";
    case TSG_ENOMEM: return "out of memory";
    case TSG_EPARSE: return "invalid problem file";
    case TSG_EIO: return "input/output error";
    case TSG_EBACKEND: return "solver backend not built in";
    }
    return "unknown status";
}
