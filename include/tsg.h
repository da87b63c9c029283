/* SPDX-License-Identifier: MIT */
/* Umbrella header of the tensegrity library: includes every public header.

   Thread safety.  The library keeps no global state of its own: every
   function may be called from several threads at once on distinct objects,
   and an object a function borrows read only (a const pointer: a problem
   given to tsg_solve, tsg_path or tsg_explore, a result being written) may
   be shared by threads that only read it.  An object being modified (a
   model being built, a result being freed) must not be used by another
   thread at the same time.  Two exceptions are handled inside: Ipopt
   solves are serialised by a lock (Debian's Ipopt and MUMPS keep global
   state), and the first use of CHOLMOD or Ipopt loads it once for all
   threads.  tsg_explore runs its own worker threads.  The library never
   prints, exits or aborts: GSL's error handler is turned off before GSL is
   called, and failures come back as a tsg_status with a message.

   Linking: pkg-config --cflags --libs tensegrity (docs/library.md). */
#ifndef TSG_H
#define TSG_H

#include "tsg_version.h"
#include "tsg_status.h"
#include "tsg_model.h"
#include "tsg_energy.h"
#include "tsg_options.h"
#include "tsg_problem.h"
#include "tsg_stability.h"
#include "tsg_result.h"
#include "tsg_solve.h"
#include "tsg_verify.h"
#include "tsg_io.h"
#include "tsg_path.h"
#include "tsg_follower.h"
#include "tsg_contact.h"
#include "tsg_explore.h"
#include "tsg_render.h"
#include "tsg_statics.h"
#include "tsg_inverse.h"

#endif /* TSG_H */
