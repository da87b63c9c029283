/* SPDX-License-Identifier: MIT */
/* The version of the library and the CLI: at compile time (the macros) and
   at run time (the functions, which report the library actually loaded). */
#ifndef TSG_VERSION_H
#define TSG_VERSION_H

#ifdef __cplusplus
extern "C" {
#endif

#define TSG_VERSION_MAJOR 0
#define TSG_VERSION_MINOR 1
#define TSG_VERSION_PATCH 0
#define TSG_VERSION "0.1.0"
/* MAJOR * 1000000 + MINOR * 1000 + PATCH: 1000 for 0.1.0, for tests such as
   #if TSG_VERSION_NUMBER >= 1000 */
#define TSG_VERSION_NUMBER                                                                         \
    (TSG_VERSION_MAJOR * 1000000 + TSG_VERSION_MINOR * 1000 + TSG_VERSION_PATCH)

/* The version string of the library loaded ("0.1.0"; static string). */
const char *tsg_version(void);
/* TSG_VERSION_NUMBER of the library loaded: compared with the macro, it tells
   a program built against one version and run against another. */
int tsg_version_number(void);
/* The solver methods built into this library, in the order of
   tsg_method_list(), comma-separated ("newton, slsqp, mma, ccsaq, lbfgs,
   ipopt"; static string).  A method built in may still be unavailable at run
   time (Ipopt is loaded when first used): tsg_method_available() says. */
const char *tsg_backends(void);

#ifdef __cplusplus
}
#endif

#endif /* TSG_VERSION_H */
