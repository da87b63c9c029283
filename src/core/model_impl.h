/* Private: the definition of tsg_model, shared by the library's files. */
#ifndef TSG_MODEL_IMPL_H
#define TSG_MODEL_IMPL_H

#include "tsg_model.h"

struct tsg_model {
    size_t n;           /* struts */
    double *length;     /* n strut lengths */
    unsigned *fixed;    /* n masks of TSG_FIX_* */
    double *lo, *hi;    /* 4n bounds (slots), -inf / +inf by default */
    tsg_tie *ties;
    size_t nties, cap_ties;
    tsg_load *loads;
    size_t nloads, cap_loads;
    size_t nturning;    /* loads of kind TSG_LOAD_TURNING */
    tsg_prism prism;    /* valid if has_prism */
    int has_prism;
};

/* The scale of coordinate i (4j + TSG_Q_*) in the units of every
   tolerance and step limit: the longest strut lmax for a base coordinate
   (a, b), 1 for an angle (rad).  A base coordinate over it, or a force on
   it times it, is measured as an angle, or a moment. */
static inline double tsg_coord_scale(size_t i, double lmax)
{
    return (i % TSG_QPS) <= TSG_Q_B ? lmax : 1.0;
}

/* 1 if coordinate i of q (4j + TSG_Q_*) is free, 0 if fixed. */
static inline int tsg_model_coord_free(const tsg_model *m, size_t i)
{
    return !(m->fixed[i / TSG_QPS] & (1u << (i % TSG_QPS)));
}

/* The coordinates a solver moves: the free ones less the nheld of `held`
   (the gauge that fixes the rigid motions, tsg_rigid_gauge; NULL when
   nheld is 0).  mask (4n flags) and list (their indices, increasing) each
   receive them unless NULL.  Returns their number. */
size_t tsg_model_active(const tsg_model *m, const size_t *held, size_t nheld,
                        unsigned char *mask, size_t *list);

/* The largest |v_i| over the free coordinates of v (4n numbers; NaNs are
   passed over, as fmax does). */
double tsg_model_free_max(const tsg_model *m, const double *v);

/* The point of strut `strut` at its end `end` (p[3], output). */
void tsg_model_end_point(const tsg_model *m, const double *q, size_t strut,
                         tsg_end end, double p[3]);

#endif /* TSG_MODEL_IMPL_H */
