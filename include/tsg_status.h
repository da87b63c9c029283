/* SPDX-License-Identifier: MIT */
/* Status codes returned by every tensegrity library function. */
#ifndef TSG_STATUS_H
#define TSG_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/* One status enum for the whole library.  TSG_OK is zero.  Codes below
   TSG_EINVAL are results, not errors of input: the computation ran and did
   not reach what was asked (a solver that did not converge, a singular
   system).  Codes from TSG_EINVAL on are errors: bad arguments, bad problem
   files, out of memory, a backend that was built out.
   The library never prints, exits or aborts: GSL's error handler, which
   aborts by default, is turned off before the library's first call into
   GSL (gsl_set_error_handler_off, once per process), so that a caller need
   not do it. */
typedef enum {
    TSG_OK = 0,
    TSG_ENOCONV,   /* did not converge within the iteration limit */
    TSG_ESINGULAR, /* a linear system was singular where it had to be solved */
    TSG_EDOMAIN,   /* configuration undefined (a tie of zero length, a strut
                      lying in the floor plane); recoverable: try a shorter step */
    TSG_EINVAL,    /* invalid argument or model */
    TSG_ENOMEM,    /* out of memory */
    TSG_EPARSE,    /* problem or result file not valid */
    TSG_EIO,       /* a file could not be read or written */
    TSG_EBACKEND   /* the requested solver backend is not built in */
} tsg_status;

/* Why a call failed.  Every function that can fail for a reason a user
   must read takes `char *message, size_t msglen` as its last two
   arguments (either may be NULL / 0: no message): on every error status it
   writes one line there, NUL-terminated, no newline, truncated to msglen.
   A buffer of TSG_MESSAGE_MAX bytes holds every message in full. */
#define TSG_MESSAGE_MAX 512

/* Static, human-readable description of a status (never NULL, never to be
   freed). */
const char *tsg_strerror(tsg_status status);

#ifdef __cplusplus
}
#endif

#endif /* TSG_STATUS_H */
