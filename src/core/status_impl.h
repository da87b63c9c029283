/* SPDX-License-Identifier: MIT */
/* Private: small helpers every part of the library uses to report. */
#ifndef TSG_STATUS_IMPL_H
#define TSG_STATUS_IMPL_H

#include <stddef.h>

/* Writes the formatted message into msg (len bytes, truncated) when msg is
   not NULL and len > 0: the `message, msglen` convention of the public
   functions. */
void tsg_say(char *msg, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Monotonic wall-clock time in seconds, for the timings that results
   report. */
double tsg_seconds(void);

#endif /* TSG_STATUS_IMPL_H */
