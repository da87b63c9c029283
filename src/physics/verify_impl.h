/* SPDX-License-Identifier: MIT */
/* Private: what the verification of thesis models (src/physics/verify.c)
   shares with that of structures of nodes (src/physics/verify_nodes.c,
   src/physics/verify_nodes_sparse.c). */
#ifndef TSG_VERIFY_IMPL_H
#define TSG_VERIFY_IMPL_H

#include <stddef.h>

#include "tsg_stability.h"

/* Class and index from the counts of negative and zero values among nr
   eigenvalues or pivots (in units of energy), zero as tsg_stab_zero says
   with the energy scale escale; the zero count into *nzero if not NULL. */
tsg_stab_class tsg_stab_classify(const double *v, size_t nr, double eig_tol, double escale,
                                 size_t *index, size_t *nzero);

/* The class of nneg negative and nzero zero values among nr. */
tsg_stab_class tsg_stab_class_of(size_t nneg, size_t nzero, size_t nr);

#endif /* TSG_VERIFY_IMPL_H */
