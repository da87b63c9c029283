/* SPDX-License-Identifier: MIT */
/* Private: the helpers that src/statics/eqmat.c, src/statics/eqstab.c,
   src/statics/formfind.c and src/statics/prestress.c share.  Their dense
   linear algebra is LAPACK's, through src/linalg/lapack.h. */
#ifndef TSG_STATICS_IMPL_H
#define TSG_STATICS_IMPL_H

#include <stddef.h>

#include "linalg/lapack.h"
#include "tsg_statics.h"

/* Why a function refused, while it runs: which member or node (0-based,
   TSG_STATICS_NONE if none), the number at fault (NaN if none) and a
   static text ("" until a cause is said).  The public functions turn it
   into their one-line message with tsg_statics_tell. */
typedef struct {
    size_t member;
    size_t node;
    double value;
    const char *what;
} tsg_statics_why;

/* Sets *d (if not NULL) to what, member, node, value. */
void tsg_statics_say(tsg_statics_why *d, const char *what, size_t member, size_t node,
                     double value);

/* The message of a failure that is not the input's: "out of memory" for
   TSG_ENOMEM, LAPACK's iteration for TSG_ENOCONV; nothing otherwise. */
void tsg_statics_say_failure(tsg_statics_why *d, tsg_status st);

/* The one-line message of status st into message (msglen bytes; either
   may be NULL / 0): "" on TSG_OK, else d's text (tsg_strerror(st) if it
   has none) followed by what it names, 1-based as the problem format
   numbers them: "TEXT (member K, node N, VALUE)". */
void tsg_statics_tell(const tsg_statics_why *d, tsg_status st, char *message, size_t msglen);

/* The line of both: "" on TSG_OK, else what (tsg_strerror(st) if empty)
   and, in parentheses, "NAME1 I1+1", "NAME2 I2+1" (each left out when
   TSG_STATICS_NONE) and value (left out when NaN). */
void tsg_statics_line(char *message, size_t msglen, tsg_status st, const char *what,
                      const char *name1, size_t i1, const char *name2, size_t i2, double value);

/* Checks members against nnodes: ends non-NULL when nmembers > 0, every
   index below nnodes, no member joining a node to itself.  TSG_EINVAL with
   *d set, or TSG_OK. */
tsg_status tsg_statics_check_members(size_t nnodes, size_t nmembers, const size_t *ends,
                                     tsg_statics_why *d);

/* Checks the options (NULL: the defaults, into *buf) and returns the ones
   to use, or NULL with *d set when a field is out of range. */
const tsg_statics_options *tsg_statics_opts(const tsg_statics_options *opt,
                                            tsg_statics_options *buf, tsg_statics_why *d);

/* The nodal resultant f = A t (3 nnodes, out) of the member forces t at
   every component, node by node from the coordinates (members of zero
   length contribute nothing); returns the largest |f| over the components
   not marked in fixed (3 nnodes flags, NULL: none) divided by the largest
   |t| (0 if t = 0). */
double tsg_statics_balance(size_t nnodes, const double *xyz, size_t nmembers, const size_t *ends,
                           const double *t, const unsigned char *fixed, double *f);

/* The force density matrix Omega = C^T diag(q) C of nnodes x nnodes,
   column-major, into w (zeroed first): Omega_ii += q_k, Omega_jj += q_k,
   Omega_ij = Omega_ji -= q_k for member k = (i, j). */
void tsg_statics_omega(size_t nnodes, size_t nmembers, const size_t *ends, const double *q,
                       double *w);

/* Flips the sign of the vector v of length n so that its largest |entry|
   (the first such) is positive. */
void tsg_statics_sign(double *v, size_t n);

#endif /* TSG_STATICS_IMPL_H */
