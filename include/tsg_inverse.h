/* SPDX-License-Identifier: MIT */
/* Inverse statics of the thesis' model (the thesis' future work, Chapter
   5): the loads that make a wanted configuration an equilibrium, the tie
   free lengths that do (actuation: a fully given configuration, linear; or
   wanted positions of some points, by Newton on the free lengths with the
   equilibrium solved inside), the sensitivity of the shape to the free
   lengths, and a stability index from the ties' Pluecker lines in the
   manner of the quality index of parallel platforms.  docs/statics.md
   states the methods, weights, tolerances and what the index predicts. */
#ifndef TSG_INVERSE_H
#define TSG_INVERSE_H

#include <stddef.h>

#include "tsg_model.h"
#include "tsg_options.h"
#include "tsg_statics.h"
#include "tsg_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "No index". */
#define TSG_INVERSE_NONE ((size_t)-1)

/* Every tolerance and limit of this module, with defaults from
   tsg_inverse_options_default() (docs/statics.md, Inverse analysis). */
typedef struct {
    double rank_eps;    /* a singular value sigma of an m x n matrix counts as
                           zero when sigma <= rank_eps * max(m, n) * DBL_EPSILON
                           * sigma_max (tsg_statics_options.rank_eps's rule);
                           the matrices it is applied to are dimensionless
                           (docs/statics.md, Weights) */
    double exact_rtol;  /* an answer is called exact when its relative
                           residual (tsg_inverse_info.residual_rel) is at most
                           this */
    double length_rtol; /* wanted positions: a top must lie at its strut's
                           length from its base to length_rtol times that
                           length, a base on the floor to length_rtol times
                           its strut's length */
    double target_rtol; /* tsg_actuate: converged when every wanted point is
                           within target_rtol times the longest strut of its
                           place; and a Gauss-Newton step shorter than that is
                           the end of the iteration (a least-squares point) */
    int max_iter;       /* tsg_actuate: Newton iterations on the free lengths */
    double step_max;    /* tsg_actuate: the largest change of a free length in
                           one iteration, as a fraction of the longest strut */
    double ls_shrink;   /* tsg_actuate: a step whose equilibrium is not found
                           or that brings the points no nearer is multiplied
                           by this, in (0, 1) ... */
    double ls_min;      /* ... until it falls below this fraction of the full
                           step, in (0, 1) */
} tsg_inverse_options;

/* Fills *options with the defaults (NULL: nothing). */
void tsg_inverse_options_default(tsg_inverse_options *options);

/* Errors.  A function that can fail returns tsg_status and takes
   `char *message, size_t msglen` last (either may be NULL / 0): on any
   status but TSG_OK it writes one line there saying why, naming the slot,
   chosen tie, target or tie at fault and the strut concerned 1-based, as
   the problem files number them (the index into the caller's array plus
   one: "slot 2" is slots[1]), and the number at fault, for instance
   "a chosen tie would need a negative free length (chosen tie 1,
   -20600)".  On TSG_OK it writes "". */

/* ------------------------------------------------------------------ */
/* Loads from a configuration                                          */

/* Which loads may act: each slot is one or three unknowns. */
typedef enum {
    TSG_SLOT_FORCE_DIR = 0,  /* a force along dir at distance `at` from the
                                  base of the strut: one unknown, its signed
                                  magnitude along dir (dir normalised) */
    TSG_SLOT_FORCE = 1,      /* a force of any direction at `at`: three
                                  unknowns, its global components Fx, Fy, Fz */
    TSG_SLOT_MOMENT_EPS = 2, /* the generalized moment M_eps of the strut
                                  (about the base x axis, eq. 3.36): one
                                  unknown */
    TSG_SLOT_MOMENT_BETA = 3 /* M_beta (about the rotated y axis): one */
} tsg_slot_kind;

typedef struct {
    tsg_slot_kind kind;
    size_t strut;  /* 0-based */
    double at;     /* FORCE_DIR, FORCE: distance of the point of application
                       from the base along the strut, finite, >= 0 (L_F of
                       eq. 3.28; 0 the base, the strut's length its top);
                       ignored for moments */
    double dir[3]; /* FORCE_DIR: the direction, finite and not zero; ignored
                       otherwise */
} tsg_load_slot;

/* The number of unknowns of the slots (1 per slot, 3 per FORCE slot);
   0 for nslots = 0 or slots NULL; an unknown kind counts 1. */
size_t tsg_inverse_unknowns(size_t nslots, const tsg_load_slot *slots);

/* What a solve of the inverse problems reports. */
typedef struct {
    size_t nunknowns;           /* n: the loads' unknowns, or the chosen ties */
    size_t nequations;          /* the free coordinates: one equation each (the
                            fixed ones are carried by the supports) */
    size_t rank;                /* of the weighted linear map, by SVD with rank_eps */
    size_t nnull;               /* n - rank: independent combinations that do nothing */
    int exact;                  /* 1 if residual_rel <= exact_rtol: the configuration
                            is an equilibrium with the answer; 0: the answer
                            is the least-squares one, residual_rel says how
                            far from an equilibrium */
    double residual_max;        /* the largest |f_i| of the residual (eqs.
                            3.43-3.46, tsg_residual) over the free
                            coordinates with the answer applied, recomputed
                            from the answer (not from the linear map): force
                            units on base coordinates, moment units on angles */
    double residual_rel;        /* the largest weighted |f_i| (rows of base
                            coordinates times the longest strut) over
                            residual_scale */
    double residual_scale;      /* the yardstick: the largest |tension| or |applied
                            force| times the longest strut, or |applied
                            moment|, with the answer applied (0 if none:
                            then residual_rel is 0) */
    double residual_rel_before; /* residual_rel with no unknown applied (the
                            slots' loads zero, the chosen ties at the model's
                            free lengths), on the scale of before */
    double sigma_max;           /* the largest singular value of the weighted map */
    double rank_tol;            /* singular values at or below it count as zero */
    double sigma_min_nonzero;   /* the least counted nonzero (NaN if rank 0) */
    double sigma_max_zero;      /* the largest computed one counted zero (0 if
                                 none): with sigma_min_nonzero, the gap that
                                 decided the rank */
} tsg_inverse_info;

/* The loads in the slots that make q an equilibrium of the model's ties
   together with the loads lv_base that act anyway.  The residual f(q, lv)
   of eqs. 3.43-3.46 (tsg_residual) is affine in the load vector, so the
   unknowns x solve the linear least-squares problem
       min | W (f(q, lv_base) + A x) |,   A's columns from tsg_residual of
                                          each slot's unit load,
   W weighting the rows of base coordinates by the longest strut (so that
   every row is a moment), in the smallest norm | D^-1 x | among its
   solutions (D: the longest strut's inverse for force unknowns, 1 for
   moments), by SVD with the rank rule: exact when an equilibrium exists,
   least squares otherwise, the answer independent of the units of length
   and force (docs/statics.md, Inverse analysis).
     model   the structure (geometry, ties, fixed coordinates); its own loads
             are not used.  Borrowed for the call.
     q       4n coordinates of the wanted configuration (input).
     nslots, slots  the allowed loads (input, nslots >= 1).
     lv_base TSG_LV * n loads that act anyway (tsg_energy.h's layout; input;
             NULL: none).
     options NULL: the defaults.
     x       out: tsg_inverse_unknowns() numbers, in slot order (FORCE: Fx,
             Fy, Fz).  Written only on TSG_OK.
     lv      out (may be NULL): TSG_LV * n, lv_base plus the loads found,
             the load vector for tsg_residual, tsg_energy and tsg_newton3.
     null    out (may be NULL; written only on TSG_OK): room for n x n
             numbers; receives info->nnull rows of n (row-major, row k at
             null[k n]): a basis of the load combinations that do nothing
             at q, orthonormal in the weighted norm | D^-1 x |, each with
             its largest |entry| positive.
     info    out (may be NULL).
     message, msglen  out (may be NULL / 0): why it refused.
   TSG_EINVAL (the message names the slot and strut): no slot (nslots = 0: "no
   allowed load"), a NULL array, a strut out of range, an unknown kind, a bad
   `at` or dir, a coordinate or base load that is not finite, bad options.
   TSG_EDOMAIN: a tie has zero length at q.  TSG_ENOCONV: the SVD did not
   converge.  TSG_ENOMEM. */
tsg_status tsg_inverse_loads(const tsg_model *model, const double *q, size_t nslots,
                             const tsg_load_slot *slots, const double *lv_base,
                             const tsg_inverse_options *options, double *x, double *lv,
                             double *null, tsg_inverse_info *info, char *message, size_t msglen);

/* ------------------------------------------------------------------ */
/* Loads from a configuration of nodes and members                     */

/* A load that may act on a structure of nodes: at `node` (0-based) along
   dir (not zero: one unknown, its signed magnitude along dir normalised),
   or, with dir = (0, 0, 0), of any direction (three unknowns, Fx, Fy, Fz).
   A component that a support holds adds nothing (its reaction carries
   it). */
typedef struct {
    size_t node;
    double dir[3];
} tsg_node_slot;

/* The number of unknowns of the slots (1 per directed slot, 3 per free
   one); 0 for nslots = 0 or slots NULL. */
size_t tsg_node_slot_unknowns(size_t nslots, const tsg_node_slot *slots);

/* The loads in the slots, and the forces of the members whose force is not
   given, that make the analysed configuration e (tsg_eqmat_analyse) an
   equilibrium with the given member forces and the loads f_base that act
   anyway: the balance A t = f at every free component (tsg_statics.h's A,
   tension positive, f the external loads) is linear in the unknowns
   y = (t_u, x), so they solve min | A_u t_u - S x + A_g t_g - f_base | by SVD with the rank rule
   (rank_eps), the smallest | y | among many (every unknown is a force: the
   answer does not depend on the units).  Exact when an equilibrium exists
   (info->exact: residual_rel <= exact_rtol), least squares otherwise.
     t_given  nmembers forces: a number for the members whose force is known
              (the ties', from their laws at the configuration), NaN for
              the unknown ones (rigid struts).
     f_base   3 nnodes loads that act anyway (NULL: none).
     x        out: tsg_node_slot_unknowns() numbers, in slot order.
     t        out: nmembers, t_given with the unknown forces filled in.
     info     out (may be NULL): the counts, the rank and the residual
              recomputed node by node (tsg_eqmat_balance) with the answer
              applied, over the largest force (given, found or applied).
   x and t are written only on TSG_OK.  TSG_EINVAL (the message names the
   slot, 1-based): no slot ("no allowed load"), a slot on no node, a
   direction or a number that is not finite, bad options.  TSG_ENOCONV,
   TSG_ENOMEM. */
tsg_status tsg_inverse_node_loads(const tsg_eqmat *e, const double *t_given, size_t nslots,
                                  const tsg_node_slot *slots, const double *f_base,
                                  const tsg_inverse_options *options, double *x, double *t,
                                  tsg_inverse_info *info, char *message, size_t msglen);

/* What tsg_inverse_node_free_lengths reports. */
typedef struct {
    tsg_inverse_info fit; /* the balance's least squares, as
                             tsg_inverse_node_loads reports it: exact when the
                             chosen free lengths make the configuration an
                             equilibrium, else residual_rel says how far */
    int have_sens;        /* 1 if sens was computed (asked for, and exact) */
    size_t sens_rank;     /* rank of the linearised system (free components
                             plus rigid members) */
    size_t sens_nnull;    /* its null space: rigid motions the supports
                             leave, mechanisms the prestress does not stiffen;
                             the sensitivity given is orthogonal to it */
    double sens_residual; /* the relative residual of the linearised system
                             (0 to round-off unless a change of free length
                             excites a null mode: a fold) */
} tsg_node_actuate_info;

/* Actuation of a configuration of nodes: the free lengths of the chosen
   members (ties, or elastic struts) that make the analysed configuration e
   (tsg_eqmat_analyse, every node where it is wanted) an equilibrium under
   the loads f_base.  The configuration is prescribed, so the balance A t =
   f is linear in the member forces: the chosen members' forces and the
   rigid struts' are the unknowns (the smallest in least squares among
   many, as tsg_inverse_node_loads), the others are given, and each free
   length follows from its law, w0 = L - t / k (eq. 3.37).  Exact when
   the chosen free lengths can hold the configuration (info->fit.exact),
   least squares with the residual reported otherwise.
     k        nmembers stiffnesses: finite for the ties and elastic struts,
              INFINITY for the rigid struts.
     t_given  nmembers forces of the members that are not chosen (the
              ties' and elastic struts' from their laws at the
              configuration), NaN for the rigid struts; the chosen
              members' entries are not read.
     nchosen, chosen  the chosen members (0-based, finite k, no repeats).
     cable    nmembers flags (NULL: none): a cable cannot push.
     f_base   3 nnodes loads that act (NULL: none).
     w0       out: nchosen free lengths.
     t        out: nmembers forces.
     sens     out (may be NULL): 3 nnodes x nchosen row-major, entry
              (3i + a, c) at [(3i + a) nchosen + c]: d(node i's component
              a)/d(free length c) at the equilibrium (the balance linearised
              with the rigid struts' lengths held: material and geometric
              stiffness, Guest 2006), zero on supported components; written
              when the configuration is an equilibrium (info->have_sens).
     info     out (may be NULL).
   TSG_EINVAL (the message names the chosen tie by its place in chosen,
   1-based): no member chosen ("no tie chosen"), one out of range, rigid or
   repeated, bad numbers or options; a chosen tie that would need a negative
   free length (its tension beyond k L); a cable that would have to push.
   TSG_ENOCONV (the SVD), TSG_ENOMEM. */
tsg_status tsg_inverse_node_free_lengths(const tsg_eqmat *e, const double *k, const double *t_given,
                                         size_t nchosen, const size_t *chosen,
                                         const unsigned char *cable, const double *f_base,
                                         const tsg_inverse_options *options, double *w0, double *t,
                                         double *sens, tsg_node_actuate_info *info, char *message,
                                         size_t msglen);

/* ------------------------------------------------------------------ */
/* Actuation: free lengths from a configuration                        */

/* The free lengths of the chosen ties that make q an equilibrium under the
   loads lv.  A tie's tension k (w - w0) is affine in its free length (for a
   cable while it is taut), so, as for tsg_inverse_loads, they solve a
   weighted linear least-squares problem in the change from the model's free
   lengths (from its length, for a cable slack at q), the smallest change
   among many; every other tie keeps its free length.
     model   borrowed.
     q       4n (input).
     lv      TSG_LV * n (input; NULL: no load).
     nchosen, ties  nchosen >= 1 tie indices (0-based, no repeats).
     options NULL: the defaults.
     w0      out: nchosen free lengths.
     null    out (may be NULL): room for nchosen^2; info->nnull rows of
             free-length changes that do nothing (orthonormal).
     info    out (may be NULL).
   w0 and null are written only on TSG_OK.  Refuses with TSG_EINVAL (the
   message names the chosen tie, its place in ties, and the number): no tie chosen, a tie index out of
   range or repeated, bad numbers or options; and when the answer needs a
   negative free length ("a chosen tie would need a negative free length")
   or a cable's free length beyond its length, that is a push ("a cable
   would have to push").  TSG_EDOMAIN: a tie of zero length at q.
   TSG_ENOCONV, TSG_ENOMEM. */
tsg_status tsg_inverse_free_lengths(const tsg_model *model, const double *q, const double *lv,
                                    size_t nchosen, const size_t *ties,
                                    const tsg_inverse_options *options, double *w0, double *null,
                                    tsg_inverse_info *info, char *message, size_t msglen);

/* The sensitivity of the equilibrium q (under lv) to the free lengths of
   the chosen ties: dq/dw0 = -H^-1 dg/dw0, g = dPi/dq = -f (f the residual
   of tsg_residual, affine in each w0) and H = d2Pi/dq2 (tsg_energy), both
   on the free coordinates (implicit function theorem at g(q, w0) = 0).
   model: borrowed.  q: 4n, an equilibrium (input; not checked: the caller
   has verified it).  lv: TSG_LV * n (NULL: no load).  ties: nchosen
   indices.  sens: out, 4n x nchosen row-major (entry (i, c) at
   [i nchosen + c], zero on fixed coordinates; written only on TSG_OK).
   *index (may be NULL)
   receives the number of negative eigenvalues of H (Sylvester's law from
   its LDL^T): 0 at a stable equilibrium.  TSG_EINVAL (the message says which): bad ties, or
   the structure moves rigidly under lv (tsg_rigid_modes: the shape's
   sensitivity is then defined only up to that motion; fix a gauge first).
   TSG_ESINGULAR: H is singular on the free coordinates (a pivot within
   rank_eps * nfree * DBL_EPSILON of the largest: a fold or bifurcation).
   TSG_EDOMAIN, TSG_ENOMEM. */
tsg_status tsg_inverse_sensitivity(const tsg_model *model, const double *lv, const double *q,
                                   size_t nchosen, const size_t *ties,
                                   const tsg_inverse_options *options, double *sens, size_t *index,
                                   char *message, size_t msglen);

/* A wanted position of one point: the base or the top of a strut. */
typedef struct {
    size_t strut;  /* 0-based */
    tsg_end end;   /* TSG_BASE or TSG_TOP */
    double xyz[3]; /* where it is wanted (global frame) */
} tsg_point_target;

typedef struct {
    int reached;         /* 1 if every point is within target_rtol times the
                           longest strut of its place; 0 if the iteration
                           stopped at a least-squares point (the wanted
                           positions are not reachable with these ties:
                           distance_max says how far) or did not converge */
    int iterations;      /* Newton iterations on the free lengths */
    int solves;          /* equilibria solved (every trial step) */
    double distance_max; /* the largest distance of a point from its wanted
                           place at the end (length units) */
    size_t rank;         /* rank of d(points)/dw0 at the end */
    size_t index;        /* negative eigenvalues of the Hessian at the end: 0
                           if the equilibrium reached is stable */
    double residual_rel; /* largest |f_i| of the end state over the free
                           coordinates, over the residual's scale (the
                           verification of tsg_solve's states) */
} tsg_actuate_info;

/* The free lengths of the chosen ties that bring the given points to their
   wanted places under the loads lv: Gauss-Newton on the free lengths, the
   step -J^+ r by SVD with the rank rule (r the points' offsets, J =
   d(points)/dq dq/dw0 from tsg_inverse_sensitivity), limited to step_max
   and shortened by ls_shrink until the equilibrium at the trial free
   lengths is found (the library's Newton backend from the current state,
   verified by tsg_residual to solver->ftol) and the points come nearer.
     model   borrowed; its own loads are not used.
     lv      TSG_LV * n (NULL: no load).
     q0      4n: the start, near the wanted equilibrium (an equilibrium at
             the model's free lengths, for instance).
     ntargets >= 1 wanted points `targets`; nchosen >= 1 ties `ties`.
     solver  the equilibrium's tolerances (tsg_options; NULL: defaults).
     options NULL: the defaults.
     w0      out: nchosen free lengths at the end (also when not reached).
     q       out: 4n, the equilibrium at the end (may equal q0).
     sens    out (may be NULL): 4n x nchosen, dq/dw0 at the end, as
             tsg_inverse_sensitivity.
     info    out (may be NULL).
   TSG_OK when reached or at a least-squares point (info->reached says
   which); TSG_ENOCONV when the iteration limit or the step's shortening
   ended it, or no equilibrium was found at the start.  Once the iteration
   has started, w0 and q hold its last accepted state whatever the status
   (on TSG_ENOMEM they may not).  Refuses with TSG_EINVAL (the message names the target or chosen
   tie and the strut): no target or
   no tie, bad indices or numbers, a wanted base off the floor, a wanted top
   farther from its base than its strut's length ("wanted positions violate
   a strut length": with a fixed base or a wanted base, |top - base| must be
   the strut's length; with a free base the top's height at most that), a
   structure that moves rigidly under lv (as tsg_inverse_sensitivity), a
   free length that would have to go negative.  TSG_ESINGULAR (an
   equilibrium where H is singular), TSG_EDOMAIN, TSG_ENOMEM. */
tsg_status tsg_actuate(const tsg_model *model, const double *lv, const double *q0, size_t ntargets,
                       const tsg_point_target *targets, size_t nchosen, const size_t *ties,
                       const tsg_options *solver, const tsg_inverse_options *options, double *w0,
                       double *q, double *sens, tsg_actuate_info *info, char *message,
                       size_t msglen);

/* ------------------------------------------------------------------ */
/* A stability index from the ties' lines                              */

typedef struct {
    size_t nlines; /* m: the lines (tsg_tie_line_index: the ties that have
                          stiffness at q, every spring and the taut cables) */
    size_t dim;    /* k: 6 (tsg_line_index), or the motions of the
                          structure (tsg_tie_line_index: free coordinates
                          less nrigid) */
    size_t nrigid; /* tsg_tie_line_index: rigid motions projected out */
    size_t rank;   /* of the matrix, by SVD with rank_eps */
    double rank_tol;
    double sigma_max; /* its largest singular value */
    double sigma_min; /* its k-th singular value: 0 if m < k */
    double det;       /* the product of its k largest singular values (0 if
                          m < k): |det J| for m = k, sqrt(det(J J^T)) for a
                          6 x m line matrix J (Lee, Duffy et al.'s quality
                          index before its normalisation by the largest
                          value over the workspace) */
    double det_root;  /* det^(1/k), the singular values' geometric mean */
} tsg_line_index_info;

/* The quality index of m lines: their unitized Pluecker coordinates
   (lines: 6 m numbers, line k at lines[6k], (s; s0) as tsg_plucker gives
   them; input) form the 6 x m matrix J with columns (s; s0 / length);
   info (may be NULL) receives its singular values' summary, and sv (may be
   NULL; min(6, m) numbers) the singular values, descending.  For six legs, det = |det J|;
   Lee, Duffy and Hunt's index is det over its largest value over the
   workspace.  det and rank do not change under a rigid motion of the lines
   (det of the adjoint map is 1) nor under a change of unit (length scales
   with s0); sigma_min and sigma_max depend on the frame's origin.
   Each line is unitized here (divided by |s|).  length > 0: the reference
   length (the strut length).  options: NULL for the defaults (rank_eps).
   TSG_EINVAL (a NULL array, m = 0, a line with s = 0 or an entry not
   finite, length not positive or not finite, bad options), TSG_ENOCONV,
   TSG_ENOMEM. */
tsg_status tsg_line_index(size_t nlines, const double *lines, double length,
                          const tsg_inverse_options *options, double *sv,
                          tsg_line_index_info *info);

/* The index of the structure at q: the ties' unit lines (tsg_plucker, from
   each tie's first end to its second) against the motions of the struts
   they join.  C_ic = dw_i/dq_c is the sum over the tie's two ends of the
   reciprocal product of the tie's line (from the other end toward this
   one) with the twist of coordinate c of this end's strut (a, b translate
   the strut, eps and beta turn it about its joint's axes through the base);
   the motions are the free coordinates, orthonormalised in the metric of
   the displacements of every base and top over the longest strut L (the
   metric of tsg_path_point.min_eig), with the rigid motions that the
   supports allow projected out.  The index matrix is C_hat = C M / L (m x
   k, M that orthonormal basis): the ties' elongations over L per unit
   motion; sigma_min = 0 exactly when the ties have a first-order mechanism
   (a motion that stretches no tie), and lambda_min of the ties' elastic
   stiffness sum k_i grad w_i grad w_i^T in that metric is at least
   min k_i L^2 sigma_min^2.  A cable that is slack at q (w <= w0) holds
   nothing and is left out (with no line left the index is 0).  Invariant
   under the planar rigid motions of the model and under a change of
   units.  model: borrowed.  q: 4n (input).  options: NULL for the
   defaults.  sv (may be NULL): min(m, k) singular values, descending.
   info (may be NULL): the summary; message: why it refused.  TSG_EINVAL:
   no tie, bad numbers; TSG_EDOMAIN: a tie of zero length, or a strut whose
   coordinates move nothing along one of them (the pole of its angles, cos
   beta = 0); TSG_ENOCONV, TSG_ENOMEM. */
tsg_status tsg_tie_line_index(const tsg_model *model, const double *q,
                              const tsg_inverse_options *options, double *sv,
                              tsg_line_index_info *info, char *message, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_INVERSE_H */
