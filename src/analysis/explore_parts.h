/* SPDX-License-Identifier: MIT */
/* Private: what the parts of tsg_explore share -- the explorer, its
   workers and entries, the record of a start, and the functions each part
   gives the others.  The explorer and the run are in
   src/analysis/explore.c, the starts in explore_starts.c, the symmetry
   group and the merging in explore_merge.c, the catalogue in
   explore_catalogue.c. */
#ifndef TSG_EXPLORE_PARTS_H
#define TSG_EXPLORE_PARTS_H

#include <stdatomic.h>
#include <stddef.h>

#include "analysis/explore_impl.h"
#include "tsg_explore.h"
#include "tsg_model.h"
#include "tsg_problem.h"

/* Largest number of worker threads. */
#define MAX_THREADS 256
/* Starts a worker takes at a time. */
#define CHUNK 8
/* Relative tolerance of the symmetry test of the model (lengths, stiffness,
   free lengths, fixed bases and loads of strut j against those of strut
   j + k rotated): far above the round-off of one rotation, far below any
   physical difference. */
#define SYM_REL 1e-9
/* Two equilibria can only be the same if their Pi agree to PI_WINDOW times
   (|Pi_1| + |Pi_2| + E_ref), with E_ref an energy scale of the model (see
   energy_scale).  States within the coordinate tolerance differ in Pi by far
   less (Pi is stationary there); this only spares most coordinate
   comparisons. */
#define PI_WINDOW 1e-8
/* The relabellings of a structure of nodes (explore_nodes.c): at most
   SYM_MAX_ORDER of them kept (each costs an alignment per comparison), the
   search stopped after SYM_MAX_STEPS nodes tried (a structure with many
   interchangeable parts has more relabellings than can be listed), and not
   made on more than SYM_MAX_NODES nodes (its classes take a time quadratic
   in the nodes and members).  Past any of them the catalogue may keep some
   relabelled images apart, which the report says. */
#define SYM_MAX_ORDER 64
#define SYM_MAX_STEPS 1000000ul
#define SYM_MAX_NODES 500

/* Record of one start in a block: outcome, iterations, Pi, then 4n q. */
enum { REC_OUTCOME = 0, REC_ITER = 1, REC_PI = 2, REC_Q = 3 };
/* Outcome: 0 converged, a tsg_status > 0 of the failed step, or: */
#define OUTCOME_SKIPPED (-1.0) /* not attempted (stopped) */

/* An element of the symmetry group: strut j -> (k + j) mod n, or with
   refl (k - j) mod n; points mapped by M = R_z(2 pi k / n) diag(1, refl ? -1
   : 1, zflip ? -1 : 1): a rotation about z, a reflection in a vertical plane
   through z, a reflection in the floor, or their products. */
typedef struct {
    size_t k;
    int refl, zflip;
} sym_op;

typedef struct {
    tsg_problem *p; /* one-step problem on a copy of the model */
    double *q;      /* the start */
    double *lv;
} worker;

/* The rigid motions that the merge of a structure of nodes aligns over
   (explore_nodes.c). */
enum { ALIGN_NONE, ALIGN_TRANSLATE, ALIGN_AXIS, ALIGN_ALL };

/* A distinct equilibrium while merging: its first start's state. */
typedef struct {
    double *q; /* nq, canonical */
    double *P; /* 3 np: bases E then tops A (a structure of nodes: its nodes) */
    double pi;
    size_t count, first;
    int path_end; /* reached from the load path's end itself */
} entry;

struct tsg_explorer {
    tsg_explore_options o; /* resolved: threads, radius */
    const tsg_problem *src;
    tsg_model *model; /* copy with the dead loads, for merging */
    size_t n, nq, nt, stride, nfree;
    int general;     /* a structure of nodes (tsg_model_is_general) */
    size_t nb;       /* bodies (n for the thesis format) */
    size_t np;       /* points compared per state: 2n (E, A) or the nodes */
    int align;       /* a structure of nodes: ALIGN_* */
    double axis[3];  /* ALIGN_AXIS: the axis of the turns */
    int along_axis;  /* ALIGN_AXIS: the supports allow moving along it */
    double trans[9]; /* ALIGN_TRANSLATE: the translations, orthonormal */
    size_t ntrans;
    double mirror_n[3], mirror_c[3]; /* the mirror plane */
    size_t *perm;                    /* nsym x np: element g maps node i to perm[g np + i] */
    unsigned char *pmirror;          /* nsym: element g also mirrors */
    size_t nrelabel;                 /* the relabellings found (the identity included) */
    int relabel_cut;                 /* their search stopped at a limit */
    double lmax, eref;
    double *q0;            /* the problem's start state */
    double *qL;            /* the end of its load path; NULL if not computed */
    size_t total;          /* starts: random plus near */
    double *lv;            /* the load at factor 1 */
    unsigned char *moment; /* n: strut carries a generalized moment */
    unsigned rigid;
    size_t nsym;    /* the symmetry group used (1: the identity) */
    sym_op *symk;   /* its elements (symk[0] the identity) */
    size_t nmirror; /* of them, the reflections */
    worker *w;
    int nthreads;
    _Atomic int stop_req;
    /* merging */
    entry *ent;
    size_t nent, cap;
    size_t *order; /* entries by increasing pi */
    size_t merged_blocks, attempted, converged;
    unsigned long long iterations;
    size_t failed[TSG_EBACKEND + 1];
    double *img; /* nsym x 3 np coordinates of the candidate's images */
    double *cq;  /* candidate q */
    double *pw;  /* 3 np coordinates */
    tsg_explore_progress progress;
    void *user;
    double t_run0, t_merge;
};

/* Start i of the exploration into q (explore_starts.c). */
void tsg_explore_draw_start(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                            const double *qL, double lmax, size_t i, double *q);

/* The end of the problem's load path into qL (explore_starts.c). */
tsg_status tsg_explore_path_end(const tsg_problem *p, double *qL, size_t nq);

/* The problem's start state into q (explore_starts.c). */
tsg_status tsg_explore_start_state(const tsg_problem *p, double *q, char *msg, size_t len);

/* The options checked, msg saying what is wrong (explore_starts.c). */
tsg_status tsg_explore_check_options(const tsg_explore_options *o, char *msg, size_t len);

/* A copy of model m for one worker or for merging (explore.c). */
tsg_status tsg_explore_copy_model(const tsg_model *m, const double *q0, tsg_model **out);

/* The number of starts in block b (explore.c). */
size_t tsg_explorer_block_starts(const tsg_explorer *ex, size_t b);

/* Whether the model is symmetric under g (explore_merge.c). */
int tsg_explore_symmetric_under(const tsg_explorer *ex, const sym_op *g);

/* q in its canonical form: angles in (-pi, pi], a strut free of moments
   in the chart cos beta >= 0 (explore_merge.c). */
void tsg_explore_canonical(const tsg_explorer *ex, double *q);

/* The bases and tops of q, 6n (explore_merge.c). */
void tsg_explore_points(const tsg_explorer *ex, const double *q, double *P);

/* The distance of two states up to the symmetry group (explore_merge.c). */
double tsg_explore_distance(const tsg_explorer *ex, const double *X, const double *qx,
                            const entry *y);

/* A structure of nodes (explore_nodes.c): the admissible rigid motions at
   the start state under the full load, the alignment and the mask of
   tsg_catalogue_info.rigid_mask; */
tsg_status tsg_explore_nodes_setup(tsg_explorer *ex);
/* the symmetry group: the relabellings of the nodes (TSG_SYMMETRY_CYCLIC
   and _MIRROR) and, with TSG_SYMMETRY_MIRROR, the mirror if the structure
   has one, each relabelling with and without it (nsym, perm, pmirror); */
tsg_status tsg_explore_nodes_symmetry(tsg_explorer *ex);
/* the images of the candidate's nodes (img) under the group, after it; */
void tsg_explore_images_nodes(tsg_explorer *ex);
/* the largest difference of a node coordinate of X and Y (np nodes each)
   over the longest strut after the best alignment of X onto Y; */
double tsg_explore_distance_nodes(const tsg_explorer *ex, const double *X, const double *Y);
/* the contact of the struts and ties at node positions x. */
void tsg_explore_contact_nodes(const tsg_model *m, const double *x, double radius,
                               tsg_contact_report *rep);

#endif /* TSG_EXPLORE_PARTS_H */
