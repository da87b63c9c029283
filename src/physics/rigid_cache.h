/* SPDX-License-Identifier: MIT */
/* The gauge modes of a structure of nodes and members along a load path,
   from the SVD of tsg_rigid_analyse only where they could have changed
   (src/physics/rigid.c; docs/solver.md "Rigid motions in 3D"). */
#ifndef TSG_PHYSICS_RIGID_CACHE_H
#define TSG_PHYSICS_RIGID_CACHE_H

#include "tsg_verify.h"

typedef struct tsg_rigid_cache tsg_rigid_cache;

/* A cache for the finalised general model (its sizes only; it keeps no
   pointer to it); NULL for a thesis model or out of memory.  Free with
   tsg_rigid_cache_free (accepts NULL). */
tsg_rigid_cache *tsg_rigid_cache_alloc(const tsg_model *model);
void tsg_rigid_cache_free(tsg_rigid_cache *cache);

/* The gauge modes of tsg_rigid_analyse at q under lv (tol: sym_tol) into
   info: its lmax, centre, net_force, ngauge and gauge; the admissible
   motions and the free translation are not computed (nadm 0: call
   tsg_rigid_analyse for them).  The SVD of the rows A = [admissibility;
   symmetries of W] is skipped, and *reused set to 1, unless fresh is set
   or there was none yet, when the modes of the last SVD (moved to the new
   centroid, orthonormalised) are provably what it would give to its own
   tolerance: A has as many rows as then, its change d (Frobenius norm)
   leaves the smallest nonzero singular value of then above the zero
   threshold (Weyl's inequality: no new mode), and |A G|_F <= tol
   max(1, s_max - d) (the modes are null vectors of A to the threshold).
   Then the modes span the null space found by an SVD to its tolerance;
   their basis within it differs (the gauge's coordinates chosen by
   complete pivoting on it can differ: choose them from a fresh call).
   TSG_EINVAL for a thesis model, one not finalised or a NULL cache. */
tsg_status tsg_rigid_gauge_cached(const tsg_model *model, const double *lv, const double *q,
                                  double tol, int fresh, tsg_rigid_cache *cache,
                                  tsg_rigid_info *info, int *reused);

#endif
