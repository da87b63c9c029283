/* SPDX-License-Identifier: MIT */
/* Private: the definition of tsg_result, filled by src/analysis/solve.c. */
#ifndef TSG_RESULT_IMPL_H
#define TSG_RESULT_IMPL_H

#include "tsg_result.h"

/* States a streamed result holds at once: the start, the last two (the
   slack event is located from the one before the last) and the first with
   a slack tie. */
#define TSG_RESULT_WINDOW 4

struct tsg_result {
    tsg_model *model; /* a copy of the problem's model, owned */
    tsg_method method;
    tsg_status status;
    char message[512];
    tsg_step *steps;
    size_t nsteps, cap;
    unsigned rigid_mask;
    size_t gauge[6]; /* thesis models up to 3, general ones up to 6 */
    size_t ngauge;
    size_t ngauge_modes; /* a general model's gauge modes (tsg_rigid_info) */
    double gauge_modes[36], gauge_centre[3];
    int has_yin;
    double yin[4];
    double t_solve, t_verify; /* seconds */
    int has_slack_event;
    tsg_slack_event slack_event;
    int has_comparison;
    tsg_newton_comparison comparison;
    /* the states: state i at steps[i] (nsteps of them, room for cap); a
       streamed result has TSG_RESULT_WINDOW slots, slot k holding state
       held[k] (SIZE_MAX: free), and releases the states that the start,
       the last two and the first slack one are not */
    int streamed;
    size_t held[TSG_RESULT_WINDOW];
    size_t load_steps; /* the problem's steps N */
    /* what every state leaves behind, kept when it is released */
    size_t first_slack; /* the first state with a slack tie; SIZE_MAX: none */
    long iterations;    /* of every state */
    tsg_stab_change *changes;
    size_t nchanges, capchanges;
    tsg_snap_event *snaps; /* the snap-throughs along the path */
    size_t nsnaps, capsnaps;
};

/* Allocates an empty result for a copy of model with room for cap states,
   or (streamed) for the window that tsg_solve_stream keeps. */
tsg_result *tsg_result_alloc(const tsg_model *model, size_t cap, int streamed);
/* Appends a state with every array allocated (eig with room for nfree
   numbers); returns it, or NULL when out of memory or full.  A streamed
   result first releases the states it no longer needs. */
tsg_step *tsg_result_push(tsg_result *r);
/* The same without E, A and lv (NULL): a state before the last when the
   output list leaves out TSG_OUTPUT_STEPS. */
tsg_step *tsg_result_push_thin(tsg_result *r);
/* Removes the last state, one not yet finished (tsg_result_finish_state):
   a step to be tried again from another start. */
void tsg_result_pop(tsg_result *r);
/* Gives the last state its E, A and lv (zeroed) after all, if it has none:
   TSG_OK or TSG_ENOMEM (the state then stays as it was). */
tsg_status tsg_result_thicken_last(tsg_result *r);
/* Appends a snap-through event: TSG_OK or TSG_ENOMEM. */
tsg_status tsg_result_add_snap(tsg_result *r, const tsg_snap_event *e);
/* The last stored state (NULL if none), writable. */
tsg_step *tsg_result_last(tsg_result *r);
/* The last state is complete: adds it to the summary (first slack state,
   iterations, stability changes), then hands it to on_state (may be NULL),
   whose status it returns. */
tsg_status tsg_result_finish_state(tsg_result *r, tsg_state_callback on_state, void *user);

#endif /* TSG_RESULT_IMPL_H */
