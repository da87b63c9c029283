/* SPDX-License-Identifier: MIT */
/* Private: what the statics commands (analyse, formfind, design, inverse;
   src/cli/cmd_*.c) read from a problem of the node format beyond the
   structure, its keys "prestress", "formfind" and "inverse"
   (docs/problem-format.md, "Keys of the statics commands"), and the problem
   file they write back (--write-problem), edited from the original text. */
#ifndef TSG_STATICS_IO_H
#define TSG_STATICS_IO_H

#include <stddef.h>
#include <stdio.h>

#include "tsg_inverse.h"
#include "tsg_model.h"
#include "tsg_statics.h"

typedef struct {
    /* "prestress" (analyse, design) */
    int have_prestress;
    tsg_prestress_kind kind;
    size_t state; /* LEVEL: 0-based */
    double level; /* LEVEL */
    double *coef; /* COMBINATION: ncoef numbers */
    size_t ncoef;
    double *tension; /* MATCH: nties wanted tensions, NaN where none */
    /* "formfind" */
    int have_formfind;
    double *q_strut; /* nstruts force densities */
    double *q_tie;   /* nties */
    int have_family; /* "formfind"."family": q1 of the free-standing family */
    double *f_strut; /* nstruts */
    double *f_tie;   /* nties */
    /* "inverse" */
    int have_inverse;
    tsg_node_slot *slots;
    size_t nslots;
    /* "inverse"."actuate" (instead of "loads") */
    int have_actuate;
    size_t *act_ties; /* nact chosen ties, 0-based among the ties */
    size_t nact;
    tsg_point_target *targets; /* the thesis format: ntargets wanted points */
    size_t ntargets;
} tsg_statics_input;

/* Reads the keys of text (len bytes, the file `name`, already read as the
   problem of model m) into *in (freed with tsg_statics_input_free).  A
   fault is "NAME: PLACE: PROBLEM" in message (TSG_EPARSE), as the reader
   says them; TSG_ENOMEM. */
tsg_status tsg_statics_input_read(const char *text, size_t len, const char *name,
                                  const tsg_model *m, tsg_statics_input *in, char *message,
                                  size_t msglen);
void tsg_statics_input_free(tsg_statics_input *in);

/* What --write-problem changes in the original problem text. */
typedef struct {
    const double *nodes;             /* 3 nnodes new positions, or NULL: keep */
    const double *free_length;       /* nties new free lengths, or NULL: keep */
    const double *strut_free_length; /* nstruts (rigid and elastic, in the file's
                                        order) new free lengths of the elastic
                                        ones, NaN where none (a rigid strut), or
                                        NULL: keep */
    size_t nloads;                   /* loads to write instead of the file's ... */
    const size_t *load_node;         /* ... at these nodes (0-based) ... */
    const double *load_force;        /* ... with these forces (3 each); */
    int replace_loads;               /* 1: write those loads (0 of them: none) */
    int steps;                       /* > 0: "steps" becomes this */
    const char *source;              /* the new "source" line, or NULL: keep */
} tsg_problem_edit;

/* The problem file of text (len bytes, node format) with the edits and
   without the keys "prestress", "formfind", "inverse" (solve does not read
   them), to out.  TSG_EPARSE if the text does not parse (it has been read
   already: not expected), TSG_ENOMEM, TSG_EIO. */
tsg_status tsg_write_problem_edited(FILE *out, const char *text, size_t len,
                                    const tsg_problem_edit *edit);

/* The thesis-format problem of text (len bytes, model m as read from it)
   with every tie's free length from free_length (nties): the structure
   written as explicit "struts" and "ties" (the prism's families cannot
   give their ties different free lengths), the start as {"q": q_start}
   (4 n: the start the original problem's path took), the statics keys
   left out; the loads, steps and solver settings as they were.
   TSG_EPARSE, TSG_ENOMEM, TSG_EIO. */
tsg_status tsg_write_thesis_edited(FILE *out, const char *text, size_t len, const tsg_model *m,
                                   const double *free_length, const double *q_start);

#endif /* TSG_STATICS_IO_H */
