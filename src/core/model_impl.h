/* SPDX-License-Identifier: MIT */
/* Private: the definition of tsg_model, shared by the library's files. */
#ifndef TSG_MODEL_IMPL_H
#define TSG_MODEL_IMPL_H

#include "tsg_model.h"

/* A body of the general model (tsg_model_finalise, docs/model.md "The
   general model"): a rigid strut [x, y, eps, beta] on a base sliding in
   z = z0, a rigid strut [x, y, z, eps, beta], or a node [x, y, z]. */
typedef struct {
    size_t off;            /* its first coordinate in q */
    unsigned char nbase;   /* base coordinates: 2 (x, y) or 3 (x, y, z) */
    unsigned char strut;   /* 1: a rigid strut (eps, beta follow the base) */
    unsigned char rotated; /* 1: its chart R0 is not the identity */
    unsigned held;         /* bit i: its coordinate off + i is held */
    size_t node[2];        /* base node and tip node (a node body: node[0]) */
    double z0;             /* nbase 2: the plane of the base */
    double R0[9];          /* the chart, row-major: s = R0 s(eps, beta) */
} tsg_body;

/* An equality constraint record of the general model: TSG_EQ_SHARED, three
   equations p(body, tip) - p(obody, otip) = 0 (a node of several rigid
   struts); TSG_EQ_SUPPORT, one equation p(obody, otip)_comp - value = 0 (a
   supported component that is no held coordinate). */
enum { TSG_EQ_SHARED = 0, TSG_EQ_SUPPORT = 1 };
typedef struct {
    unsigned char kind, tip, otip, comp;
    size_t body, obody, node;
    double value;
} tsg_eqc;

/* An elastic strut of the general model (tsg_model_add_bar_nodes): a
   linear spring in tension and compression between two nodes; `before` is
   the number of rigid struts added before it (its place among all struts
   is before plus its own index). */
typedef struct {
    size_t node[2];
    double k, free_length;
    size_t before;
} tsg_bar;

/* A dead force at a node of the general model. */
typedef struct {
    size_t node;
    double force[3];
} tsg_node_load;

struct tsg_model {
    size_t n;        /* struts (rigid) */
    double *length;  /* n strut lengths */
    unsigned *fixed; /* n masks of TSG_FIX_* */
    double *lo, *hi; /* 4n bounds (slots), -inf / +inf by default */
    tsg_tie *ties;
    size_t nties, cap_ties;
    tsg_load *loads;
    size_t nloads, cap_loads;
    size_t nturning; /* loads of kind TSG_LOAD_TURNING */
    tsg_prism prism; /* valid if has_prism */
    int has_prism;
    /* nodes and members (every model: a thesis model has base node 2j with a
       z-support and top node 2j + 1; x0 is then unused) */
    int general; /* built by tsg_model_new(): nodes and members */
    size_t nnodes, cap_nodes, cap_struts;
    double *x0;         /* 3 per node: the start positions */
    unsigned *support;  /* per node, TSG_SUPPORT_* */
    size_t *strut_node; /* 2 per strut: its nodes in input order */
    size_t *tie_node;   /* 2 per tie (capacity cap_ties) */
    tsg_node_load *node_loads;
    size_t nnode_loads, cap_node_loads;
    tsg_bar *bars; /* elastic struts */
    size_t nbars, cap_bars;
    double strut_weight; /* gravity: each strut's weight along -z (>= 0) */
    /* built by tsg_model_finalise() (finalised = 1); any change clears it */
    int finalised;
    tsg_body *bodies; /* struts 0..n-1 are bodies 0..n-1, node bodies follow */
    size_t nbodies, nq;
    size_t *node_body;       /* per node, the body that owns it */
    unsigned char *node_tip; /* 1 if it is that body's tip */
    tsg_eqc *eqc;
    size_t neqc, neq;   /* records, equations */
    size_t bad_support; /* 1 + the first node of a support out of range, or 0 */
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
size_t tsg_model_active(const tsg_model *m, const size_t *held, size_t nheld, unsigned char *mask,
                        size_t *list);

/* The largest |v_i| over the free coordinates of v (4n numbers; NaNs are
   passed over, as fmax does). */
double tsg_model_free_max(const tsg_model *m, const double *v);

/* The point of strut `strut` at its end `end` (p[3], output). */
void tsg_model_end_point(const tsg_model *m, const double *q, size_t strut, tsg_end end,
                         double p[3]);

/* Grows the array *p of *cap items of `size` bytes to hold `need`
   (doubling); 0 if out of memory (then *p is unchanged). */
int tsg_grow(void **p, size_t *cap, size_t need, size_t size);

/* Appends tie *t with its nodes i, j (checked by the caller). */
tsg_status tsg_model_append_tie(tsg_model *m, const tsg_tie *t, size_t i, size_t j);

/* The distance of nodes a and b of a general model at their start
   positions; 0 if either is out of range. */
double tsg_model_start_distance(const tsg_model *m, size_t a, size_t b);

/* Frees what tsg_model_finalise built and clears `finalised`. */
void tsg_model_unfinalise(tsg_model *m);

/* The point (body b, tip) at q: b's base, plus its length along
   R0 s(eps, beta) at a strut's tip (a finalised general model). */
void tsg_model_body_point(const tsg_model *m, const double *q, size_t b, int tip, double p[3]);

/* The distance c of a point (body b, tip) from b's base: the strut's
   length at its tip, else 0. */
static inline double tsg_body_c(const tsg_model *m, size_t b, int tip)
{
    return tip ? m->length[b] : 0.0;
}

/* Per coordinate of q (tsg_model_nq numbers, any model): its scale wt
   (lmax for a position, 1 for an angle: the D of every scaled Newton
   matrix and residual) and, unless angle is NULL, 1 where it is an angle
   (a strut body's eps, beta; the step limit max_angle_step) and 0 where it
   is a position (max_length_step).  A finalised model. */
void tsg_model_coord_scales(const tsg_model *m, double lmax, double *wt, unsigned char *angle);

#endif /* TSG_MODEL_IMPL_H */
