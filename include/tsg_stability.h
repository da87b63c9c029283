/* SPDX-License-Identifier: MIT */
/* The stability class of an equilibrium: what the verification of a state
   (tsg_verify.h) decides, and what results, paths and catalogues report. */
#ifndef TSG_STABILITY_H
#define TSG_STABILITY_H

#ifdef __cplusplus
extern "C" {
#endif

/* Stability of an equilibrium from the eigenvalues of the Hessian of Pi on
   the free coordinates, rigid motions projected out. */
typedef enum {
    TSG_STAB_MINIMUM = 0,  /* every eigenvalue positive: stable */
    TSG_STAB_SADDLE = 1,   /* `index` negative eigenvalues, none zero */
    TSG_STAB_MAXIMUM = 2,  /* every eigenvalue negative */
    TSG_STAB_SINGULAR = 3, /* some eigenvalue zero to tolerance */
    TSG_STAB_UNKNOWN = 4   /* not computed */
} tsg_stab_class;

const char *tsg_stab_class_name(tsg_stab_class c);

#ifdef __cplusplus
}
#endif

#endif /* TSG_STABILITY_H */
