/* SPDX-License-Identifier: MIT */
/* The structure: struts on universal joints, ties between strut ends, loads
   and fixed coordinates (thesis Chapter 3; docs/model.md). */
#ifndef TSG_MODEL_H
#define TSG_MODEL_H

#include <stddef.h>
#include "tsg_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Opaque structure model; defined in src/core/model.c. */
typedef struct tsg_model tsg_model;

/* Generalized coordinates of strut j sit at q[4j + TSG_Q_*]: the base
   position a, b in the floor plane and the universal-joint rotations eps
   (about the base x axis) and beta (about the rotated y axis), thesis
   Table 3.1.  (The thesis stacks all a, then all b, ...; this library keeps
   each strut's four together.) */
enum { TSG_Q_A = 0, TSG_Q_B = 1, TSG_Q_EPS = 2, TSG_Q_BETA = 3, TSG_QPS = 4 };

/* Bit masks of the coordinates of one strut, for tsg_model_fix(). */
enum {
    TSG_FIX_A = 1u << TSG_Q_A,
    TSG_FIX_B = 1u << TSG_Q_B,
    TSG_FIX_EPS = 1u << TSG_Q_EPS,
    TSG_FIX_BETA = 1u << TSG_Q_BETA,
    TSG_FIX_ALL = 15u
};

/* An end of a strut: its base E (on the floor) or its top A. */
typedef enum { TSG_BASE = 0, TSG_TOP = 1 } tsg_end;

/* How a tie resists: the thesis' linear spring, which pushes when shorter
   than its free length, or a tension-only cable, V = 1/2 k max(0, w - w0)^2. */
typedef enum { TSG_TIE_SPRING = 0, TSG_TIE_CABLE = 1 } tsg_tie_kind;

/* A tie: a linear spring between two strut ends (eqs. 3.37-3.39). */
typedef struct {
    char name[24]; /* label such as "T1", "B2", "L3" (NUL-terminated) */
    size_t strut1; /* 0-based strut of the first end */
    tsg_end end1;
    size_t strut2; /* 0-based strut of the second end */
    tsg_end end2;
    double k;           /* stiffness, > 0 */
    double free_length; /* free length w0, >= 0 */
    tsg_tie_kind kind;  /* TSG_TIE_SPRING (0, the thesis) or TSG_TIE_CABLE */
} tsg_tie;

/* Kinds of load. */
typedef enum {
    TSG_LOAD_DEAD = 0,   /* constant force and moments, scaled by the load factor */
    TSG_LOAD_TURNING = 1 /* Example 3 (Section 4.5, docs/model.md): a horizontal force
                            whose direction, set before each step, is the polar
                            angle of the reference point at the previous step's
                            equilibrium plus an offset; constant within a step */
} tsg_load_kind;

/* How a TURNING load's direction follows the structure. */
typedef enum {
    TSG_FOLLOW_STEPS = 0,     /* the thesis' Example 3: set before each load step
                                 from the previous step's equilibrium, constant
                                 within the step (conservative within a step) */
    TSG_FOLLOW_CONTINUOUS = 1 /* a true follower load: the direction is that of
                                 the current state, inside every solve.  Not
                                 conservative (no potential: Pi is not defined),
                                 so it is solved by Newton on the residuals with
                                 their non-symmetric Jacobian (tsg_follower.h).
                                 Only tsg_path() follows it; tsg_solve() and
                                 tsg_explore() do not (the CLI refuses: see
                                 tsg_model_nfollower()). */
} tsg_follow;

/* A load on one strut.  Several loads may act on the same strut. */
typedef struct {
    size_t strut; /* 0-based strut */
    tsg_load_kind kind;
    double force[3];    /* DEAD: global force components at full load */
    double at;          /* distance from the base of the point of application
                            of the force, L_F of eq. 3.28 */
    double moment_eps;  /* signed generalized moment along the base x axis */
    double moment_beta; /* signed generalized moment along the rotated y axis */
    double magnitude;   /* TURNING: horizontal force magnitude at full load */
    double offset;      /* TURNING: angle added to the polar angle, radians */
    tsg_end reference;  /* TURNING: polar angle of the top (thesis tables) or
                            of the base (thesis eq. 4.25) */
    tsg_follow follow;  /* TURNING: TSG_FOLLOW_STEPS (0, the thesis) or
                            TSG_FOLLOW_CONTINUOUS (a true follower load);
                            must be TSG_FOLLOW_STEPS for a DEAD load */
} tsg_load;

/* Parameters of the anti-prism of Section 3.4: n struts of one length, three
   tie families with one stiffness and free length each. */
typedef struct {
    size_t n;
    double strut_length;
    double k_top, free_top;         /* kT, T0 */
    double k_bottom, free_bottom;   /* kB, B0 */
    double k_lateral, free_lateral; /* kL, L0 */
} tsg_prism;

/* Allocates a model of nstruts struts (>= 1) with zero lengths, no ties, no
   loads and nothing fixed.  Returns NULL if nstruts is 0 or out of memory.
   Free with tsg_model_free(), which accepts NULL. */
tsg_model *tsg_model_alloc(size_t nstruts);
void tsg_model_free(tsg_model *model);
/* A new model equal to `model` in everything (struts, ties, loads, fixed
   coordinates, slots, the prism it was generated from); NULL if model is
   NULL or out of memory.  Results and paths keep such a copy of their
   problem's model (tsg_result_model, tsg_path_model). */
tsg_model *tsg_model_copy(const tsg_model *model);

/* Sets the length (> 0, finite) of strut `strut` (0-based). */
tsg_status tsg_model_set_length(tsg_model *model, size_t strut, double length);

/* Appends a copy of *tie.  TSG_EINVAL if an end names no strut, both ends are
   the same point, k <= 0 or free_length < 0 or either is not finite. */
tsg_status tsg_model_add_tie(tsg_model *model, const tsg_tie *tie);

/* Appends a copy of *load.  TSG_EINVAL if the strut does not exist, a value
   is not finite, `at` is negative, or `follow` is not a tsg_follow (or is
   TSG_FOLLOW_CONTINUOUS on a DEAD load). */
tsg_status tsg_model_add_load(tsg_model *model, const tsg_load *load);

/* Fixes the coordinates in mask coords (TSG_FIX_*) of strut `strut`; they
   keep their starting values.  Masks accumulate. */
tsg_status tsg_model_fix(tsg_model *model, size_t strut, unsigned coords);

/* Sets the kind of tie i (0-based). */
tsg_status tsg_model_set_tie_kind(tsg_model *model, size_t i, tsg_tie_kind kind);

/* Confines the base of strut `strut` to the slot amin <= a <= amax,
   bmin <= b <= bmax (infinite values leave a side open; min <= max).  The
   minimisers enforce it as bounds; Newton reports a state outside it. */
tsg_status tsg_model_set_slot(tsg_model *model, size_t strut, double amin, double amax, double bmin,
                              double bmax);
/* Bounds of every coordinate (4n each, -inf/+inf where none), borrowed. */
const double *tsg_model_lower(const tsg_model *model);
const double *tsg_model_upper(const tsg_model *model);

/* Builds the anti-prism of *prism: n struts of the given length and the 3n
   ties T_j (A_j-A_{j+1}), B_j (E_j-E_{j+1}), L_j (A_j-E_{j+1}), eqs. 3.8-3.10.
   On success *out owns a new model that remembers *prism (see
   tsg_model_prism()).  TSG_EINVAL for n < 3 (n = 1 or 2 has no anti-prism),
   non-positive lengths or stiffnesses, or negative free lengths. */
tsg_status tsg_model_from_prism(const tsg_prism *prism, tsg_model **out);

/* Accessors.  Indices are 0-based and must be in range.  nstruts counts
   the rigid struts (the elastic ones of a structure of nodes:
   tsg_model_nbars). */
size_t tsg_model_nstruts(const tsg_model *model);
size_t tsg_model_nties(const tsg_model *model);
size_t tsg_model_nloads(const tsg_model *model);
double tsg_model_length(const tsg_model *model, size_t strut);
/* The longest strut's length: the length scale of the tolerances and step
   limits.  A structure of nodes without rigid struts (a cable net): its
   longest tie or elastic strut at the nodes' start positions; 0 if it has
   none either. */
double tsg_model_longest(const tsg_model *model);
const tsg_tie *tsg_model_tie(const tsg_model *model, size_t i);
const tsg_load *tsg_model_load(const tsg_model *model, size_t i);
unsigned tsg_model_fixed(const tsg_model *model, size_t strut);
/* Number of TURNING loads with follow = TSG_FOLLOW_CONTINUOUS: true follower
   loads, which only tsg_path() solves. */
size_t tsg_model_nfollower(const tsg_model *model);
/* Number of free coordinates: 4n minus the fixed ones. */
size_t tsg_model_nfree(const tsg_model *model);
/* The prism this model was built from, or NULL (borrowed from the model). */
const tsg_prism *tsg_model_prism(const tsg_model *model);

/* --- Structures from nodes and members (the general model, docs/model.md
   "The general model") ---

   A model from tsg_model_new() is given as nodes (start positions), rigid
   struts and ties between nodes, supports per node and forces at nodes; the
   thesis' calls above work on it too (tsg_model_add_tie's strut ends are a
   strut's first (TSG_BASE) and second (TSG_TOP) node, tsg_model_add_load's
   distance `at` runs from the first node, tsg_model_fix holds a strut
   body's coordinates; slots are for thesis models only).  Indices are
   0-based.  The add functions check their numbers (finite, positive where
   stated) and return TSG_EINVAL at once; the topology (node indices, a member
   on one node, zero lengths, supports, loads against rigid motions) is checked
   by tsg_model_finalise(), with a message.  Any change after
   tsg_model_finalise() undoes it; call it again.

   A thesis model (tsg_model_alloc, tsg_model_from_prism) is the case of
   struts whose base slides on the floor: strut j has base node 2j, supported
   in z, and top node 2j + 1; its q is the thesis' (4 coordinates per strut,
   q[4j + TSG_Q_*]). */

/* Bits of a node's support mask: the components held at their start value. */
enum { TSG_SUPPORT_X = 1u, TSG_SUPPORT_Y = 2u, TSG_SUPPORT_Z = 4u, TSG_SUPPORT_ALL = 7u };

/* The strut fields of a tie given by nodes (tsg_model_add_tie_nodes). */
#define TSG_NO_STRUT ((size_t)-1)

/* A new, empty model of nodes and members; NULL if out of memory.  Free
   with tsg_model_free(). */
tsg_model *tsg_model_new(void);

/* Appends a node at start position x[3] (finite); its index goes to *index
   unless index is NULL.  TSG_EINVAL on a thesis model. */
tsg_status tsg_model_add_node(tsg_model *model, const double x[3], size_t *index);

/* Appends a rigid strut between nodes i and j.  length > 0 is its length;
   length 0 means the distance of the two nodes' start positions (fixed at
   tsg_model_finalise).  TSG_EINVAL if length is negative or not finite, or on
   a thesis model.  Several struts may share a node (class k). */
tsg_status tsg_model_add_strut_nodes(tsg_model *model, size_t i, size_t j, double length,
                                     size_t *index);

/* Appends a tie between nodes i and j: stiffness k > 0, free length >= 0,
   kind TSG_TIE_SPRING or TSG_TIE_CABLE, a name (copied, truncated to 23
   characters; NULL: none).  Its tsg_tie (tsg_model_tie) has strut1 = strut2
   = TSG_NO_STRUT.  TSG_EINVAL for bad numbers or on a thesis model. */
tsg_status tsg_model_add_tie_nodes(tsg_model *model, size_t i, size_t j, double k,
                                   double free_length, tsg_tie_kind kind, const char *name,
                                   size_t *index);

/* Appends an elastic strut (a "bar") between nodes i and j: a linear
   spring of stiffness k > 0 and free length >= 0 that takes tension and
   compression alike, V = k (w - free_length)^2 / 2 at length w.  It is no
   body: its nodes are node bodies [x, y, z] unless a rigid strut holds
   them.  Rigid and elastic struts share one numbering, their order of
   addition (tsg_model_strut_place, tsg_model_bar_place), which the
   messages of tsg_model_finalise and the results use; *index (unless NULL)
   receives the bar's own index b.  TSG_EINVAL for bad numbers or on a
   thesis model. */
tsg_status tsg_model_add_bar_nodes(tsg_model *model, size_t i, size_t j, double k,
                                   double free_length, size_t *index);
size_t tsg_model_nbars(const tsg_model *model);
/* Bar b: its nodes into nodes[2], its stiffness and free length (outputs
   may be NULL). */
void tsg_model_bar(const tsg_model *model, size_t b, size_t nodes[2], double *k,
                   double *free_length);
/* The place (0-based) of rigid strut j, and of bar b, among all struts in
   their order of addition. */
size_t tsg_model_strut_place(const tsg_model *model, size_t j);
size_t tsg_model_bar_place(const tsg_model *model, size_t b);
/* The axial force of bar b (compression positive) with its nodes at
   positions x (3 nnodes): -k (w - free_length). */
double tsg_model_bar_force(const tsg_model *model, size_t b, const double *x);

/* Gravity: every strut, rigid or elastic, weighs strut_weight (>= 0, finite)
   along -z, a dead force at its middle (for a rigid strut statically the
   same as half at each end; an elastic strut's half at each of its nodes is
   exact), which grows with the load factor like the node loads.  TSG_EINVAL
   on a thesis model. */
tsg_status tsg_model_set_gravity(tsg_model *model, double strut_weight);
double tsg_model_gravity(const tsg_model *model);

/* Holds the components `mask` (TSG_SUPPORT_*) of node `node` at their start
   values; masks accumulate.  z alone is the thesis' base, sliding in its
   horizontal plane.  TSG_EINVAL for a bad mask or on a thesis model. */
tsg_status tsg_model_support(tsg_model *model, size_t node, unsigned mask);

/* Appends a dead force force[3] (finite, at full load) at node `node`.
   TSG_EINVAL on a thesis model (its loads are on struts). */
tsg_status tsg_model_add_node_load(tsg_model *model, size_t node, const double force[3]);

/* Builds the bodies and the equality constraints of a model (idempotent;
   the readers and the drivers call it).  A rigid strut is a body of 4
   coordinates [x, y, eps, beta] when its base has a z-support, else 5
   [x, y, z, eps, beta]; a node on no rigid strut is a body [x, y, z].  The
   base is the strut's node with a z-support, else the one with more
   supported components, else its first node, but the other one when the
   chosen one already belongs to an earlier strut and the other does not.
   Each node is owned by the first strut that contains it (or its own body);
   each other strut on it adds 3 equations, and a supported component that
   is no held coordinate (the tip of a strut) 1.  Supported components of a
   base or node body are held coordinates.  A strut's chart R0 is the
   identity unless its start direction d has |d_x| > sin(pi/4): then it is
   the shortest-arc rotation taking e_z to d.  TSG_EINVAL, with message
   (msglen bytes, may be NULL; 1-based numbers as in the problem format)
   naming the member and the node, for: a node index out of range, a member
   joining a node to itself, a strut of zero length, a strut whose two nodes
   are both fully supported, a support or a load on a node that does not
   exist, a node that belongs to no member (no strut and no tie: nothing
   holds it), dead forces with a net component along a translation no support
   prevents (the structure has no equilibrium), a load on a strut
   (tsg_model_add_load; message "strut load K: ...", K its 1-based index
   among tsg_model_load) whose `at` exceeds the strut's length, or whose
   joint moments (moment_eps, moment_beta) are not about the thesis' joint:
   they need the strut's first node to be its own base, supported in z (a
   body [x, y, eps, beta]), and its chart the identity (docs/model.md
   "Loads on struts").  TSG_ENOMEM. */
tsg_status tsg_model_finalise(tsg_model *model, char *message, size_t msglen);

/* 1 for a model of tsg_model_new(), 0 for a thesis model. */
int tsg_model_is_general(const tsg_model *model);
size_t tsg_model_nnodes(const tsg_model *model);
/* Start position of node i (3 numbers, borrowed; zeros for a thesis model). */
const double *tsg_model_node(const tsg_model *model, size_t i);
unsigned tsg_model_supported(const tsg_model *model, size_t node);
/* The two nodes of strut j, and of tie i, into nodes[2]. */
void tsg_model_strut_nodes(const tsg_model *model, size_t j, size_t nodes[2]);
void tsg_model_tie_nodes(const tsg_model *model, size_t i, size_t nodes[2]);
size_t tsg_model_nnode_loads(const tsg_model *model);
/* Node load i: its node into *node, its force into force[3]. */
void tsg_model_node_load(const tsg_model *model, size_t i, size_t *node, double force[3]);

/* After tsg_model_finalise (a thesis model needs none): the length of q (4n
   for a thesis model), the number of bodies (struts first, in order, then
   the nodes on no strut) and the number of equality constraints
   (tsg_equality, tsg_energy.h; 0 for a thesis model). */
size_t tsg_model_nq(const tsg_model *model);
size_t tsg_model_nbodies(const tsg_model *model);
size_t tsg_model_neq(const tsg_model *model);

/* Body b: its first coordinate in q, its number of coordinates (3, 4 or 5),
   whether it is a rigid strut (then b is the strut's index), and its base
   node (a node body: its node); any output may be NULL. */
void tsg_model_body(const tsg_model *model, size_t b, size_t *offset, size_t *ncoords, int *strut,
                    size_t *node);

/* held (tsg_model_nq flags, output): 1 where a coordinate is held (a
   support, a fixed coordinate), 0 where it is free. */
void tsg_model_held(const tsg_model *model, unsigned char *held);

/* The state of a finalised general model at its nodes' start positions (q:
   tsg_model_nq numbers): each base at its node, each strut along its
   start direction in its chart (eqs. 2.37-2.39 on R0^T d), each node body at
   its node.  TSG_EINVAL for a thesis model or before tsg_model_finalise. */
tsg_status tsg_model_start_state(const tsg_model *model, double *q);

/* The same from node positions x (3 tsg_model_nnodes numbers) instead of the
   start positions: the inverse of tsg_model_node_positions where the
   positions keep each strut's length (a strut takes its base's position and
   the direction to its tip; the nodes' other copies are not read). */
tsg_status tsg_model_state_from_nodes(const tsg_model *model, const double *x, double *q);

/* Positions of every node at q (x: 3 tsg_model_nnodes numbers): as its
   owner places it (a thesis model: bases E_j at node 2j, tops A_j at
   2j + 1, eqs. 3.6-3.7).  A node shared by several struts is where its
   owner puts it (the others agree at a solution of tsg_equality). */
void tsg_model_node_positions(const tsg_model *model, const double *q, double *x);

/* --- Geometry: pure functions of the model and the coordinates --- */

/* Unit vector along a strut, s(eps, beta), eq. 2.36 (output s[3]). */
void tsg_strut_direction(double eps, double beta, double s[3]);

/* Bases E and tops A (eqs. 3.6, 3.7) of every strut at q (length 4n).
   E and A receive 3n numbers each; either may be NULL. */
void tsg_model_points(const tsg_model *model, const double *q, double *E, double *A);

/* Lengths of every tie at q (w receives nties numbers; a general model:
   finalised, each tie between its nodes where their owners put them). */
void tsg_model_tie_lengths(const tsg_model *model, const double *q, double *w);

/* Tension of tie `tie` at length w: k (w - w0) for a spring (eq. 3.38;
   negative when compressed), k max(0, w - w0) for a cable. */
double tsg_tie_tension(const tsg_tie *tie, double w);

/* Inverse kinematics (eqs. 2.37-2.39): the angles of a strut with base
   (a, b, 0) and top `top` (3 numbers): eps = atan2(b - y, z),
   beta = atan2(x - a, z / cos eps).  TSG_EDOMAIN if top equals the base. */
tsg_status tsg_inverse_kinematics(double a, double b, const double top[3], double *eps,
                                  double *beta);

/* Applies the planar rigid motion "rotate by theta about the z axis, then
   translate by (tx, ty)" to state q, writing the new coordinates to qout
   (length 4n; may equal q).  Ties, and loads that allow it, are unchanged. */
void tsg_model_rigid_motion(const tsg_model *model, const double *q, double theta, double tx,
                            double ty, double *qout);

#ifdef __cplusplus
}
#endif

#endif /* TSG_MODEL_H */
