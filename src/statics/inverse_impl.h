/* SPDX-License-Identifier: MIT */
/* Private: the helpers that the inverse statics (src/statics/inverse.c),
   the tie-line index (src/statics/line_index.c) and the actuation by
   Newton on the free lengths (src/analysis/actuate.c) share: the options
   check, messages, the free coordinates and their weights, the twists of
   the struts' coordinates, the residual's derivative in a free length, and
   the weighted least squares by SVD. */
#ifndef TSG_INVERSE_IMPL_H
#define TSG_INVERSE_IMPL_H

#include <stddef.h>

#include "core/model_impl.h"
#include "tsg_inverse.h"

/* An allocation's count: n, or 1 for n = 0 (so that malloc's NULL means
   out of memory). */
static inline size_t tsg_inverse_room(size_t n)
{
    return n ? n : 1;
}

/* Why a function refused, while it runs: the slot, tie, target or line at
   fault (0-based index into the caller's array, TSG_INVERSE_NONE if none)
   and what it is called (item_name: "slot", "chosen tie", ...), the strut
   concerned (0-based, TSG_INVERSE_NONE if none), the number at fault (NaN
   if none) and a static text ("" until a cause is said).  The public
   functions turn it into their one-line message with tsg_inverse_tell. */
typedef struct {
    size_t item;
    const char *item_name;
    size_t strut;
    double value;
    const char *what;
} tsg_inverse_why;

/* Sets *d (if not NULL) to what, item, strut, value (not item_name). */
void tsg_inverse_say(tsg_inverse_why *d, const char *what, size_t item, size_t strut, double value);

/* The message of a failure that is not the input's (TSG_ENOMEM,
   TSG_ENOCONV of LAPACK, TSG_EDOMAIN of a tie of zero length) unless *d
   already says why; nothing otherwise. */
void tsg_inverse_say_failure(tsg_inverse_why *d, tsg_status st);

/* The one-line message of status st into message (msglen bytes; either
   may be NULL / 0): "" on TSG_OK, else d's text (tsg_strerror(st) if it
   has none) followed by what it names, 1-based as the problem format
   numbers them: "TEXT (slot K, strut S, VALUE)". */
void tsg_inverse_tell(const tsg_inverse_why *d, tsg_status st, char *message, size_t msglen);

/* Checks the options (NULL: the defaults, into *buf) and returns the ones
   to use, or NULL with *d set when a field is out of range. */
const tsg_inverse_options *tsg_inverse_opts(const tsg_inverse_options *opt,
                                            tsg_inverse_options *buf, tsg_inverse_why *d);

/* TSG_EINVAL with *d set unless the 4n coordinates q and, if not NULL, the
   TSG_LV n loads lv are finite (a NULL q is refused too). */
tsg_status tsg_inverse_check_state(const tsg_model *m, const double *q, const double *lv,
                                   tsg_inverse_why *d);

/* TSG_EINVAL with *d set unless the nchosen tie indices are in range and
   distinct (nchosen >= 1, ties not NULL). */
tsg_status tsg_inverse_check_ties(const tsg_model *m, size_t nchosen, const size_t *ties,
                                  tsg_inverse_why *d);

/* The yardstick of the relative residual: tsg_residual's scale at q under
   lv (NULL: no load), the one the solver's ftol is relative to (lmax is
   not used).  TSG_EDOMAIN if a tie has zero length. */
tsg_status tsg_inverse_yardstick(const tsg_model *m, const double *q, const double *lv, double lmax,
                                 double *scale);

/* The twists of the four coordinates of strut j at q (thesis Section 2.4):
   tw[c] = (omega, v0), so that a point r of the strut moves by v0 + omega x
   r per unit of q[4j + c]: a and b translate along x and y; eps turns
   about the base's x axis and beta about the rotated y axis (0, cos eps,
   sin eps), both through the base (the universal joint's axes, eqs.
   2.45-2.46), which reproduces dA/dq of eq. 3.7. */
void tsg_inverse_twists(const tsg_model *m, const double *q, size_t j, double tw[4][6]);

/* The velocity v0 + omega x r of the point r under the twist tw. */
void tsg_inverse_twist_velocity(const double tw[6], const double r[3], double v[3]);

/* The derivative of the residual f (tsg_residual, 4n numbers into df) in
   the free length of tie `tie` at q under lv, from the residual itself:
   the tension k (w - w0) is affine in w0 for 0 <= w0 <= w for springs and
   cables alike, so df/dw0 = (f(w0 = w) - f(w0 = 0)) / w exactly there.
   With `local` set, a cable that is slack at q (w <= w0) gives zero (its
   tension does not change with w0 there); without, the taut branch's
   derivative (for a solve on that branch).  mc is a copy of the model
   whose free lengths this sets and restores; f1 scratch of 4n.
   TSG_EDOMAIN if a tie has zero length at q. */
tsg_status tsg_inverse_dfree(tsg_model *mc, size_t tie, const double *lv, const double *q,
                             int local, double *df, double *f1);

/* The minimum-norm least-squares solution y = B^+ b of the m x n
   column-major B (destroyed) by SVD (tsg_lapack_svd) with the rank rule
   (rank_eps): y (n) receives it; null (may be NULL, room for n x n)
   receives the n - rank right null vectors as rows (row k at null[k n]);
   info's rank, nnull, sigma and rank fields are set (may be NULL).
   TSG_ENOCONV, TSG_ENOMEM. */
tsg_status tsg_inverse_lstsq(size_t m, size_t n, double *B, const double *b, double rank_eps,
                             double *y, double *null, tsg_inverse_info *info);

/* tsg_inverse_sensitivity with its refusal in *d (for tsg_actuate, whose
   message it becomes). */
tsg_status tsg_inverse_sensitivity_why(const tsg_model *m, const double *lv, const double *q,
                                       size_t nc, const size_t *ties,
                                       const tsg_inverse_options *opt, double *sens, size_t *index,
                                       tsg_inverse_why *diag);

#endif /* TSG_INVERSE_IMPL_H */
