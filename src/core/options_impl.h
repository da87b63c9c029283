/* SPDX-License-Identifier: MIT */
/* Private: the one table of the options of tsg_options (src/core/options.c):
   every field's name, type, range and default.  tsg_options_default() fills
   from it, tsg_options_check() checks from it, the problem reader
   (src/io/read.c) reads the keys of "solver" through it, and a test checks the
   table of docs/solver.md against it. */
#ifndef TSG_OPTIONS_IMPL_H
#define TSG_OPTIONS_IMPL_H

#include <stddef.h>

#include "tsg_options.h"

typedef enum {
    TSG_OPT_REAL,      /* double in [min, max] (bounds excluded if *_open) */
    TSG_OPT_INT,       /* int in [min, max] */
    TSG_OPT_FLAG,      /* int 0 or 1; true or false in a file */
    TSG_OPT_BIT,       /* one bit of an unsigned field; true or false in a file */
    TSG_OPT_METHOD,    /* tsg_method, by name in a file */
    TSG_OPT_PREDICTOR, /* tsg_predictor, by name in a file */
    TSG_OPT_OUTPUT     /* TSG_OUTPUT_* bits (the file's top-level "output" list) */
} tsg_opt_type;

typedef struct {
    const char *name; /* the field of tsg_options, and the key of "solver" */
    tsg_opt_type type;
    size_t offset;   /* of the field in tsg_options */
    unsigned bit;    /* TSG_OPT_BIT: its bit */
    double def;      /* the default (flags and bits 0 or 1, enums their value) */
    double min, max; /* the range (REAL, INT) */
    int min_open, max_open;
    int in_solver; /* 1: a key of the problem file's "solver" */
} tsg_option_spec;

extern const tsg_option_spec tsg_option_table[];
extern const size_t tsg_option_count;

/* The range of an option in words, as messages and docs/solver.md say it:
   "a number > 0 and < 1", "an integer >= 1", "true or false", ... */
void tsg_option_range(const tsg_option_spec *spec, char *buf, size_t len);
/* 1 if the real x (or integer) lies in the option's range. */
int tsg_option_in_range(const tsg_option_spec *spec, double x);
/* The names of the predictors, by value ("secant", "none", "quadratic"). */
const char *tsg_predictor_name(tsg_predictor p);

#endif /* TSG_OPTIONS_IMPL_H */
