/* SPDX-License-Identifier: MIT */
/* Private: the one backtracking line search of the library (src/solvers/
   line_search.c), shared by Newton's method (src/solvers/newton.c), the
   path's corrector and its snap-through descent (src/analysis/path_*.c) and
   the step off a saddle of a stalled minimiser (src/analysis/
   solve_minimiser.c).  Each caller says what a trial step is and when it
   is accepted; the search says which fractions of the step are tried:
   t0, t0 shrink, t0 shrink^2, ... down to tmin, the options' ls_shrink and
   ls_min (docs/solver.md). */
#ifndef TSG_LINE_SEARCH_H
#define TSG_LINE_SEARCH_H

/* A trial of the step fraction t: 1 accepts it, 0 rejects it (the search
   goes on with a shorter one), -1 ends the search. */
typedef int (*tsg_ls_trial)(void *user, double t);

/* Backtracking: trial(user, t) for t = t0 (always tried), then t times
   shrink while t >= tmin.  Returns 1 with *t (may be NULL) the accepted
   fraction, 0 if every fraction down to tmin was rejected, -1 if a trial
   ended the search. */
int tsg_line_search(double t0, double shrink, double tmin, tsg_ls_trial trial, void *user,
                    double *t);

#endif /* TSG_LINE_SEARCH_H */
