/* SPDX-License-Identifier: MIT */
/* Exploring the equilibria of a loaded structure from many starting points:
   seeded random starts, each solved at the problem's full load, the distinct
   equilibria catalogued with their stability and their validity as
   tensegrities (docs/explore.md). */
#ifndef TSG_EXPLORE_H
#define TSG_EXPLORE_H

#include <stdint.h>
#include <stdio.h>

#include "tsg_contact.h"
#include "tsg_solve.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Default iteration limit per start.  Newton from a random start either
   converges within about 30 iterations or wanders: on Example 1 (n = 3,
   4000 starts) the limit 100 of solver.max_iter gives 363 converged starts
   and 90 distinct equilibria, 30 gives 359 and 89 in half the time
   (docs/explore.md). */
#define TSG_EXPLORE_MAX_ITER 30

/* Symmetry that deduplication works modulo. */
typedef enum {
    TSG_SYMMETRY_NONE = 0,   /* distinct up to planar rigid motion only */
    TSG_SYMMETRY_CYCLIC = 1, /* also modulo the cyclic relabelling of an n-fold
                               structure: strut j -> j + k with the rotation by
                               2 pi k / n about the z axis, for every k under
                               which the struts, ties, fixed coordinates and
                               loads are invariant */
    TSG_SYMMETRY_MIRROR = 2  /* also modulo mirror images: the reflections in
                               the vertical planes through the z axis (with
                               strut j -> k - j) and in the floor (z -> -z),
                               and their products with the rotations, under
                               which the structure and its loads are
                               invariant.  An anti-prism with twisted lateral
                               ties is chiral (no vertical mirror), and
                               vertical loads break the floor's: such a
                               structure folds nothing more */
} tsg_symmetry;

/* How the bases of the starts are drawn (free base coordinates only; fixed
   ones keep the problem's start values). */
typedef enum {
    TSG_BASES_AROUND = 0, /* uniform in the disc of radius base_radius times the
                             longest strut around the base of the problem's
                             start (an interval when only a or only b is free) */
    TSG_BASES_BOX = 1     /* a uniform in [box[0], box[1]], b in [box[2], box[3]] */
} tsg_bases_draw;

/* How the directions of the struts of the starts are drawn (free angles
   only; fixed ones keep the problem's start values). */
typedef enum {
    TSG_DIRECTIONS_AUTO = 0,   /* the thesis format: TSG_DIRECTIONS_ANGLES; a
                                  structure of nodes: TSG_DIRECTIONS_SPHERE */
    TSG_DIRECTIONS_ANGLES = 1, /* eps, beta uniform in their ranges (eps_min ..
                                  beta_max), in each strut's chart: the
                                  thesis' draw, denser towards the chart's
                                  poles beta = +-pi/2 */
    TSG_DIRECTIONS_SPHERE = 2  /* uniform on the unit sphere, given as the
                                  chart's angles (eqs. 2.37-2.39 on R0^T d);
                                  the angle ranges are not used */
} tsg_directions;

/* Everything tsg_explore() takes besides the problem; defaults from
   tsg_explore_options_default().  Angles are in radians, lengths in the
   problem's units. */
typedef struct {
    size_t starts; /* number of starts N >= 1 (default 1000) */
    uint64_t seed; /* start i is drawn from its own stream, seeded
                               from (seed, i) (default 1) */
    int threads;   /* worker threads >= 1; 0: the number of online
                               CPUs (default 0).  The catalogue does not
                               depend on it.  With Ipopt the starts' Ipopt
                               sessions run one at a time (tsg_solve), so
                               more threads do not make it faster
                               (docs/explore.md, "Threads"). */
    /* the starts: free angles uniform in (eps_min, eps_max] x [beta_min,
       beta_max] (default the thesis' ranges (-pi, pi] x [-pi/2, pi/2]);
       free bases by `bases` */
    double eps_min, eps_max;
    double beta_min, beta_max;
    /* the starts near the problem's own states, after the random ones:
       near_starts more starts (default 100; 0: none), numbered from
       `starts` on, alternately near the problem's start state (Yin's
       unloaded prism or the given start) and near the end of its load
       path (tsg_solve of the problem as given; its start state again if
       that does not converge).  The first two are those states exactly;
       the others move every free coordinate by a uniform draw in
       [-near_radius, near_radius] (angles in rad, bases in longest struts;
       default 0.1) */
    size_t near_starts;
    double near_radius;
    tsg_bases_draw bases;      /* default TSG_BASES_AROUND; a structure of nodes:
                               every free base or node coordinate, z within
                               base_radius times the longest strut of the
                               start's (TSG_BASES_BOX: x, y in the box) */
    double base_radius;        /* TSG_BASES_AROUND: in units of the longest strut
                               (default 0.25) */
    double box[4];             /* TSG_BASES_BOX: amin, amax, bmin, bmax */
    tsg_directions directions; /* default TSG_DIRECTIONS_AUTO */
    /* the solve of each start */
    int method_set; /* 1: use `method`; 0: the problem's solver.method */
    tsg_method method;
    int max_iter; /* iteration limit per start (Newton's, or the
                               polish of a minimiser); 0: the problem's
                               solver.max_iter (default TSG_EXPLORE_MAX_ITER) */
    /* deduplication */
    double tol;            /* two equilibria are the same when, after the best
                               planar rigid motion (where there are rigid
                               modes) and symmetry, every base and top agree
                               to tol times the longest strut and every angle
                               of a strut carrying a generalized moment to tol
                               rad (default 1e-6) */
    tsg_symmetry symmetry; /* default TSG_SYMMETRY_NONE */
    /* validity */
    double radius;  /* strut radius of the contact check; 0: the
                               problem's solver.contact_radius (default 0.01)
                               times the longest strut (default 0) */
    int valid_only; /* 1: the catalogue keeps only the equilibria
                               that are valid tensegrities (tsg_equilibrium
                               .valid); the others are counted in
                               tsg_catalogue_info.dropped_invalid (default 0) */
    /* stopping early: the workers call stop(stop_user) before each start
       (stop NULL: never), and a non-zero return stops them taking starts,
       as tsg_path_options.stop does; the function may read a flag that a
       signal handler sets.  It is called from the worker threads at once:
       it must be safe to call so (reading a volatile sig_atomic_t is) */
    int (*stop)(void *stop_user);
    void *stop_user;
} tsg_explore_options;

/* Fills *options with the defaults above. */
void tsg_explore_options_default(tsg_explore_options *options);
/* For callers that do not see this struct's layout (a language binding):
   its size in bytes, and the field called `name` set to value: "starts",
   "seed" (a whole number up to 2^53), "threads", "method" (a tsg_method;
   sets method_set), "directions" (a tsg_directions), "max_iter", "tol",
   "radius" or "base_radius".
   TSG_EINVAL for an unknown name, a fraction for a count or a value out of
   range (as tsg_explore would refuse it), with *options unchanged and
   message saying which. */
size_t tsg_explore_options_size(void);
tsg_status tsg_explore_options_set(tsg_explore_options *options, const char *name, double value,
                                   char *message, size_t msglen);

/* The start q (length 4n, output; a structure of nodes: tsg_model_nq of its
   finalised model) that tsg_explore() draws as start i
   (0-based, below starts + near_starts) of `problem` under `options`: the
   same numbers whatever the number of threads or processes (a start near
   the load path's end solves the load path first).  TSG_EINVAL for invalid options,
   TSG_EDOMAIN if the problem's start state cannot be computed (Yin's
   equations have no solution). */
tsg_status tsg_explore_start(const tsg_problem *problem, const tsg_explore_options *options,
                             size_t i, double *q);

/* Opaque catalogue of distinct equilibria, sorted by Pi; defined in
   src/analysis/explore.c. */
typedef struct tsg_catalogue tsg_catalogue;
void tsg_catalogue_free(tsg_catalogue *catalogue); /* accepts NULL */

/* One distinct equilibrium.  Arrays are owned by the catalogue. */
typedef struct {
    const double *q;           /* 4n (a structure of nodes: nq, below), strut-major
                              [a, b, eps, beta]; angles reduced
                              to (-pi, pi], and for a strut with no generalized
                              moment and no fixed angle to the thesis' chart
                              cos beta >= 0 (docs/explore.md) */
    const double *E, *A;       /* 3n bases and 3n tops */
    const double *tie_length;  /* nties */
    const double *tie_tension; /* nties, k (w - w0) (cables: k max(0, w - w0)) */
    double pi;                 /* total potential Pi = V - W at q */
    /* the verification of tsg_solve() at q (a one-step solve from q) */
    int verified;          /* 1 if that solve converged and stayed at q */
    double residual_max;   /* largest |f_i| of eqs. 3.43-3.46 */
    double residual_scale; /* its yardstick (tsg_options.ftol) */
    double newton3_max;    /* largest Newton's-third-law deviation */
    tsg_stab_class stab_class;
    size_t stab_index; /* number of negative eigenvalues */
    size_t neig;
    const double *eig; /* neig eigenvalues of the Hessian, ascending, with
                              the rigid modes projected out */
    /* validity as a tensegrity */
    int valid;                  /* taut && above_ground && !contact.touching */
    int taut;                   /* every tie's tension > 0 */
    double min_tension;         /* the least tension (INFINITY without ties) */
    size_t min_tension_tie;     /* which tie (0-based) */
    int above_ground;           /* every top A_z >= 0 (the bases are on the floor) */
    double min_top_z;           /* the lowest top's height */
    size_t lowest_strut;        /* which strut (0-based) */
    tsg_contact_report contact; /* closest strut pair and tie-strut pair */
    /* how it was reached */
    size_t starts;         /* number of starts that reached it (with its
                              symmetric images, under TSG_SYMMETRY_CYCLIC) */
    size_t first_start;    /* the first start (0-based) that reached it */
    int path_end;          /* 1 if it is the end of the problem's load path
                              (reached from that state itself: start
                              `starts` + 1) */
    const double *start_q; /* that start's q (4n), see tsg_explore_start() */
    /* a structure of nodes (tsg_model_is_general; docs/explore.md): q and
       start_q have nq numbers (tsg_model_nq), E and A are each strut's first
       and second node, and these hold what tsg_solve's states hold; NULL (nq
       4n) for the thesis format */
    size_t nq;
    const double *nodes;         /* 3 nnodes: [x, y, z] per node, input order */
    const double *strut_force;   /* nstruts: axial force, compression positive */
    const double *node_reaction; /* 3 nnodes: the support's force (0 where none) */
    double nodal_imbalance;      /* tsg_verify_nodes' checks at the verified */
    double reaction_balance;     /* state (NaN for the thesis format, whose */
    double constraint_max;       /* newton3_max is NaN for a structure of nodes) */
} tsg_equilibrium;

/* The bits of tsg_catalogue_info.rigid_mask of a structure of nodes: the
   translations and the rotations (about the nodes' centroid) that the
   supports allow. */
enum {
    TSG_MOTION_X = 1u,
    TSG_MOTION_Y = 2u,
    TSG_MOTION_Z = 4u,
    TSG_MOTION_RX = 8u,
    TSG_MOTION_RY = 16u,
    TSG_MOTION_RZ = 32u
};

/* Summary of an exploration. */
typedef struct {
    size_t starts;                   /* requested: the random starts plus the
                              near_starts near the problem's own states */
    size_t dropped_invalid;          /* equilibria found but left out as not valid
                              (options.valid_only) */
    int path_end_found;              /* the end of the problem's load path was
                              computed (it converged), and is the entry
                              whose path_end is 1 */
    size_t attempted;                /* solved (fewer than requested if stopped) */
    size_t converged;                /* reached an equilibrium */
    size_t failed[TSG_EBACKEND + 1]; /* by the status of the failed step:
                              failed[TSG_ENOCONV], [TSG_ESINGULAR],
                              [TSG_EDOMAIN], ... */
    int interrupted;                 /* 1 if stopped before every start was solved */
    unsigned long long iterations;   /* iterations of all the starts solved */
    uint64_t seed;
    tsg_method method;
    unsigned rigid_mask;    /* rigid motions at the full load (bits: x, y, rz);
                              a structure of nodes: the admissible motions
                              the merge aligns over (bits x, y, z, rx, ry,
                              rz: TSG_MOTION_*; docs/explore.md) */
    size_t symmetry_order;  /* order of the symmetry group used (1: none) */
    size_t mirror_order;    /* of its elements, the reflections (0 without
                              TSG_SYMMETRY_MIRROR or a mirror symmetry) */
    int symmetry_requested; /* 1 if TSG_SYMMETRY_CYCLIC or _MIRROR was asked
                              for */
    double tol;
    double radius;               /* strut radius used */
    double lmax;                 /* longest strut */
    int symmetry_cut;            /* a structure of nodes: the search of its
                                    relabellings stopped at a limit (some
                                    images may be kept apart;
                                    docs/explore.md) */
    tsg_explore_options options; /* as given, with defaults resolved
                                    (radius, threads) and stop, stop_user
                                    NULL */
} tsg_catalogue_info;

size_t tsg_catalogue_count(const tsg_catalogue *catalogue);
/* Entry k (0-based, k < count), in increasing Pi; NULL if out of range. */
const tsg_equilibrium *tsg_catalogue_entry(const tsg_catalogue *catalogue, size_t k);
void tsg_catalogue_info_get(const tsg_catalogue *catalogue, tsg_catalogue_info *info);
/* The model the catalogue describes (borrowed from the catalogue; its turning
   loads, if any, are replaced by the dead loads they give at the problem's
   start state). */
const tsg_model *tsg_catalogue_model(const tsg_catalogue *catalogue);
/* In-process wall time of the solves, the merging and the verification of
   the entries (seconds; any pointer may be NULL). */
void tsg_catalogue_timing(const tsg_catalogue *catalogue, double *solve_seconds,
                          double *merge_seconds, double *verify_seconds);

/* Progress: called from the calling thread after each block of starts is
   merged, with the number of starts merged, the total and the distinct
   equilibria so far.  A non-zero return stops the exploration as
   options.stop does. */
typedef int (*tsg_explore_progress)(size_t done, size_t total, size_t found, void *user);

/* Explores `problem` (borrowed, read only) from options->starts starts
   (options NULL: the defaults).  Each start is solved at load factor 1 (a
   TURNING load takes its direction from the problem's start state) by the
   problem's method (Newton on the residuals unless options->method_set),
   as a one-step problem with tsg_solve(); the distinct equilibria are
   merged in start order, so that the catalogue does not depend on the number
   of threads, then verified and sorted by Pi.  progress may be NULL.
   On TSG_OK *out owns a new catalogue (tsg_catalogue_free()), complete or,
   if stopped, of the starts solved so far (tsg_catalogue_info.interrupted).
   Otherwise *out is NULL and message (if not NULL, msglen > 0) says why:
   TSG_EINVAL (bad options or problem), TSG_EBACKEND (method not built in),
   TSG_EDOMAIN (the start state cannot be computed), TSG_ENOMEM.
   Several explorations may run at once in one program, each
   with its own threads, as tsg_solve() calls may (include/tsg_solve.h). */
tsg_status tsg_explore(const tsg_problem *problem, const tsg_explore_options *options,
                       tsg_explore_progress progress, void *user, tsg_catalogue **out,
                       char *message, size_t msglen);

/* --- Writing (src/io/explore_write.c; formats in docs/explore.md) --- */

/* Readable table of the catalogue.  problem (may be NULL) names the source.
   Returns TSG_EIO on a write error. */
tsg_status tsg_write_catalogue_table(FILE *out, const tsg_problem *problem,
                                     const tsg_catalogue *catalogue);
/* The whole catalogue as one JSON object; numbers with %.17g, non-finite
   ones as null.  Byte-identical for the same problem, options and seed. */
tsg_status tsg_write_catalogue_json(FILE *out, const tsg_problem *problem,
                                    const tsg_catalogue *catalogue);
/* CSV tables: one row per equilibrium; per equilibrium and strut; per
   equilibrium and tie. */
tsg_status tsg_write_catalogue_csv_equilibria(FILE *out, const tsg_catalogue *catalogue);
tsg_status tsg_write_catalogue_csv_struts(FILE *out, const tsg_catalogue *catalogue);
tsg_status tsg_write_catalogue_csv_ties(FILE *out, const tsg_catalogue *catalogue);

/* Writes the problem file `text` (len bytes, the JSON the problem was read
   from) with "start" replaced by {"q": ...} of entry k (0-based) and "steps"
   by 1, every other key kept (re-printed by cJSON).  Loads with a
   "turning_force" are written as the dead forces the exploration used (one
   load per strut), so that tensegrity solve reaches entry k.  Returns
   TSG_EINVAL (k out of range), TSG_EPARSE (text is not a JSON object),
   TSG_ENOMEM or TSG_EIO; message (may be NULL) says why. */
tsg_status tsg_write_catalogue_start(FILE *out, const char *text, size_t len,
                                     const tsg_catalogue *catalogue, size_t k, char *message,
                                     size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_EXPLORE_H */
