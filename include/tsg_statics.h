/* SPDX-License-Identifier: MIT */
/* Statics of pin-jointed configurations of nodes and members: the
   equilibrium matrix and its SVD (self-stress states, mechanisms, Maxwell's
   rule as extended by Calladine), the stability of a prestressed
   configuration (first-order rigidity, prestress stability, super
   stability), form-finding by force density, and prestress design.  Pure
   numerical functions over plain arrays; docs/statics.md states the
   methods, sign conventions, tolerances and references. */
#ifndef TSG_STATICS_H
#define TSG_STATICS_H

#include <stddef.h>

#include "tsg_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Conventions.  Nodes are 0-based; node i is at xyz[3i .. 3i+2].  A member
   joins ends[2k] to ends[2k+1]; its force t_k is positive in tension (a
   strut's compression is -t_k) and its force density is q_k = t_k / L_k.
   Every tolerance is relative (docs/statics.md, Tolerances), so no answer
   depends on the units of length or force. */

/* Errors.  A function that can fail returns tsg_status and takes
   `char *message, size_t msglen` last (either may be NULL / 0): on any
   status but TSG_OK it writes one line there saying why, naming the member
   and node at fault 1-based, as the problem format numbers them (not
   0-based as the arrays here), and the number at fault, for instance
   "a tie would be compressed by this prestress (member 7, -0.433013)".
   On TSG_OK it writes "". */

/* "No index": the value of the index fields of the info structs when they
   do not apply. */
#define TSG_STATICS_NONE ((size_t)-1)

/* Every tolerance and limit of this module, with defaults from
   tsg_statics_options_default() (docs/statics.md). */
typedef struct {
    double rank_eps;     /* a singular value sigma of an m x n matrix counts as
                            zero when sigma <= rank_eps * max(m, n) * DBL_EPSILON
                            * sigma_max (numpy.linalg.matrix_rank's rule is
                            rank_eps = 1); for the equilibrium matrix, which is
                            dimensionless, and every rank test of the module */
    double eig_eps;      /* an eigenvalue lambda of a symmetric n x n matrix M
                            counts as zero when |lambda| <= eig_eps * n *
                            DBL_EPSILON * |M| (|M| its largest |eigenvalue|,
                            or a bound on it where stated); likewise a pivot
                            of D_ff relative to the largest pivot */
    double balance_rtol; /* member forces balance when the largest nodal
                            imbalance (over free components) is at most
                            balance_rtol times the largest |member force|:
                            the test that a given set of forces is a
                            self-stress, and the check of every computed
                            equilibrium (force density, prestress design) */
    size_t dense_max;    /* force density form-finding: up to this many free
                            nodes the dense LDL^T (src/linalg/dense.c), above it
                            CHOLMOD's sparse LDL^T */
} tsg_statics_options;

/* Fills *options with the defaults. */
void tsg_statics_options_default(tsg_statics_options *options);

/* A configuration: node coordinates, members and supports.  The arrays are
   the caller's (read only). */
typedef struct {
    size_t nnodes;              /* j >= 1 */
    const double *xyz;          /* 3 nnodes coordinates */
    size_t nmembers;            /* b */
    const size_t *ends;         /* 2 nmembers node indices */
    const unsigned char *fixed; /* 3 nnodes: nonzero = that component is
                                   supported (held); NULL: none */
} tsg_framework;

/* ------------------------------------------------------------------ */
/* Equilibrium matrix analysis (Pellegrino and Calladine 1986)         */

/* The equilibrium matrix A (free components x members): A t = f is the
   nodal balance of the member forces t against the external loads f.  The
   column of member k = (i, j) holds the unit vector u_k = (p_j - p_i) / L_k
   in the rows of node j and -u_k in those of node i; the rows of supported
   components are left out (their balance is carried by the reactions).
   A^T is the compatibility matrix: A^T v is the members' elongation rates
   for node velocities v. */
typedef struct tsg_eqmat tsg_eqmat;

/* The counts (docs/statics.md, Maxwell's rule). */
typedef struct {
    size_t nnodes;            /* j */
    size_t nmembers;          /* b */
    size_t nsupported;        /* c: supported components */
    size_t nfree;             /* rows of A: 3 j - c */
    size_t rank;              /* rank of A, by SVD with rank_eps */
    size_t nselfstress;       /* s = b - rank: independent self-stress states */
    size_t nmechanisms;       /* m = 3 j - c - rank - r: internal mechanisms */
    size_t nrigid;            /* r: independent rigid motions that move no
                           supported component */
    long maxwell;             /* b - 3 j + c + r, which equals s - m (Maxwell's
                           rule as extended by Calladine 1978) */
    double sigma_max;         /* largest singular value of A */
    double rank_tol;          /* singular values at or below it count as zero */
    double sigma_min_nonzero; /* least singular value counted nonzero (NaN
                                 if rank = 0) */
    double sigma_max_zero;    /* largest computed singular value counted
                                 zero (0 if none): with sigma_min_nonzero,
                                 the gap that decides the rank */
    double rigid_residual;    /* largest elongation rate |A^T v| of the
                                 orthonormal rigid motions v: zero to
                                 round-off, a check of the rank decisions */
} tsg_eqmat_counts;

/* Builds A for the framework, its singular values and null spaces (LAPACK:
   dgebrd, dbdsdc, dormbr; docs/statics.md), the counts, an orthonormal
   basis of the self-stress states (null space of A) and of the mechanisms
   (null space of A^T less the rigid motions).  Dense: O((nfree + b)^2)
   memory, O(min(nfree, b)^2 max(nfree, b)) time.  opt
   NULL: the defaults.  On TSG_OK *out owns a new analysis (free with
   tsg_eqmat_free(), which accepts NULL); it holds copies of the framework's
   arrays.  TSG_EINVAL (the message names the member or node): a NULL array where
   one is needed, a node index out of range, a member joining a node to
   itself, a coordinate that is not finite, a member of zero length.
   TSG_ENOCONV if the SVD did not converge, TSG_ESINGULAR if the rank
   decisions of A and of the rigid motions contradict each other (the
   configuration is within rank_eps of a change of rank), TSG_ENOMEM. */
tsg_status tsg_eqmat_analyse(const tsg_framework *fw, const tsg_statics_options *opt,
                             tsg_eqmat **out, char *message, size_t msglen);
void tsg_eqmat_free(tsg_eqmat *e);

/* The accessors return NULL for a NULL e. */
/* The counts (owned by e). */
const tsg_eqmat_counts *tsg_eqmat_summary(const tsg_eqmat *e);
/* The framework as analysed (its arrays are e's copies; fixed never NULL). */
const tsg_framework *tsg_eqmat_framework(const tsg_eqmat *e);
/* A, nfree x nmembers, row-major (entry (r, k) at [r * nmembers + k]). */
const double *tsg_eqmat_matrix(const tsg_eqmat *e);
/* The component (3 i + d) of each row of A: nfree numbers. */
const size_t *tsg_eqmat_rows(const tsg_eqmat *e);
/* Member lengths L_k: nmembers numbers. */
const double *tsg_eqmat_lengths(const tsg_eqmat *e);
/* Singular values of A, descending: min(nfree, nmembers) numbers. */
const double *tsg_eqmat_singular_values(const tsg_eqmat *e);
/* Self-stress states: nselfstress x nmembers, row-major (state k at
   [k * nmembers]); orthonormal member forces with A t = 0, each with its
   largest |entry| positive.  NULL if nselfstress = 0. */
const double *tsg_eqmat_selfstress(const tsg_eqmat *e);
/* Mechanism modes: nmechanisms x 3 nnodes, row-major (mode k at
   [k * 3 nnodes]); node velocities with A^T v = 0, zero on supported
   components, orthonormal and orthogonal to the rigid motions, each with
   its largest |entry| positive.  NULL if nmechanisms = 0. */
const double *tsg_eqmat_mechanisms(const tsg_eqmat *e);
/* Rigid motions t + w x p that move no supported component, orthonormal:
   nrigid x 3 nnodes, row-major.  NULL if nrigid = 0. */
const double *tsg_eqmat_rigid(const tsg_eqmat *e);

/* The nodal resultant of member forces t (nmembers numbers, tension
   positive), computed node by node from the coordinates (not from the
   stored A): f (3 nnodes, may be NULL) receives A t at every component,
   supported ones included (there, the support's reaction).  *imbalance (may
   be NULL) receives the largest |f| over the free components divided by
   the largest |t_k| (0 if t is zero).  TSG_EINVAL if t is NULL or not
   finite. */
tsg_status tsg_eqmat_balance(const tsg_eqmat *e, const double *t, double *f, double *imbalance);

/* ------------------------------------------------------------------ */
/* Stability of a prestressed configuration                            */

/* Prestress stability (Connelly and Whiteley 1996): the geometric
   stiffness Omega (x) I_3 of the self-stress t, restricted to the
   mechanisms, positive definite. */
typedef struct {
    int first_order_rigid; /* 1 if m = 0: no internal mechanism */
    int prestress_stable;  /* 1: positive definite on the mechanisms (or m = 0);
                              0: an eigenvalue is negative; -1: undecided, the
                              least eigenvalue is zero to tolerance */
    size_t nmechanisms;    /* m: the number of eigenvalues */
    double eig_min;        /* the least eigenvalue (NaN if m = 0) */
    double eig_tol;        /* zero tolerance: eig_eps * 3 j * DBL_EPSILON times
                              the Gershgorin bound max_i 2 sum_k |q_k| of |Omega| */
} tsg_prestress_stability_info;

/* t: nmembers member forces, a self-stress (A t = 0 to balance_rtol).
   eig (may be NULL) receives the m eigenvalues of M^T (Omega (x) I_3) M,
   ascending, for the orthonormal mechanism modes M (units: force per
   length).  TSG_EINVAL if t is not a self-stress (the message gives the
   imbalance), TSG_ENOCONV, TSG_ENOMEM. */
tsg_status tsg_eqmat_prestress_stability(const tsg_eqmat *e, const double *t,
                                         const tsg_statics_options *opt, double *eig,
                                         tsg_prestress_stability_info *info, char *message,
                                         size_t msglen);

/* Super stability (Connelly 1982): the force density matrix
   Omega = C^T diag(q) C (nnodes x nnodes, q = t / L) of a free-standing
   self-stress positive semidefinite with nullity d + 1 = 4, the nodes
   spanning 3D affinely, and the directions of the stressed members on no
   conic at infinity. */
typedef struct {
    size_t nneg, nzero, npos; /* eigenvalues of Omega: negative, zero to
                                 tolerance, positive */
    double eig_tol;           /* eig_eps * j * DBL_EPSILON * max |eigenvalue| */
    size_t affine_rank;       /* rank of [p_i 1] (j x 4): 4 when the nodes
                                span 3D affinely */
    size_t conic_rank;        /* rank of the matrix of the stressed members'
                                u u^T (rows (ux^2, uy^2, uz^2, 2 ux uy, 2 ux uz,
                                2 uy uz)): 6 when their directions lie on no
                                conic at infinity */
    int ties_in_tension;      /* every tie carries t >= 0 (a proper stress) */
    size_t bad_tie;           /* a tie in compression, or TSG_STATICS_NONE */
    int psd;                  /* nneg = 0 */
    int super_stable;         /* psd, nzero = 4, affine_rank = 4, conic_rank = 6
                                and ties_in_tension */
} tsg_super_stability_info;

/* t: nmembers member forces in equilibrium at every node with no load and
   no reaction (supports, if any, are ignored: super stability is a property
   of the free-standing structure).  is_tie (nmembers flags, may be NULL: no
   ties) marks the members that must be in tension.  eig (may be NULL)
   receives the j eigenvalues of Omega, ascending.  TSG_EINVAL if t does not
   balance at every node (the message names the node and its
   imbalance), TSG_ENOCONV, TSG_ENOMEM. */
tsg_status tsg_eqmat_super_stability(const tsg_eqmat *e, const double *t,
                                     const unsigned char *is_tie, const tsg_statics_options *opt,
                                     double *eig, tsg_super_stability_info *info, char *message,
                                     size_t msglen);

/* ------------------------------------------------------------------ */
/* Form-finding by force density (Schek 1974)                          */

typedef struct {
    size_t nfree;     /* free nodes */
    size_t nneg;      /* negative pivots of D_ff: its negative eigenvalues
                         (Sylvester's law); 0 when D_ff is positive definite */
    size_t nzero;     /* pivots zero to tolerance (eig_eps): D_ff singular */
    int sparse;       /* 1 if CHOLMOD's LDL^T was used, 0 for the dense one */
    double imbalance; /* largest nodal imbalance of the result at the free
                         nodes over the largest member force |q_k| L_k */
} tsg_formfind_info;

/* The free nodes' coordinates for the force densities q (nmembers, any
   sign): D_ff x_f = -D_fx x_x in each direction, with D = C^T diag(q) C
   (nnodes x nnodes).  fixed_node (nnodes flags, nonzero = fixed in x, y and
   z) says which nodes are held; xyz (3 nnodes) holds the fixed nodes'
   coordinates on entry and receives the free ones' on TSG_OK (unchanged on
   any other status).  D_ff is positive definite when every q > 0 and every
   free node is joined to a fixed one through members; any other D_ff is
   solved if regular, with info->nneg saying it is indefinite.
   TSG_ESINGULAR: D_ff singular (info->nzero; a set of free nodes joined to
   no fixed node, or densities that cancel) or the result does not balance
   to balance_rtol; TSG_EINVAL (the message says which): bad indices or numbers;
   TSG_EBACKEND: more than dense_max free nodes and CHOLMOD cannot be
   loaded; TSG_ENOMEM.  info may be NULL. */
tsg_status tsg_formfind(size_t nnodes, size_t nmembers, const size_t *ends, const double *q,
                        const unsigned char *fixed_node, const tsg_statics_options *opt,
                        double *xyz, tsg_formfind_info *info, char *message, size_t msglen);

/* Free-standing structures: the one-parameter family of force densities
   q(x) = q0 + x q1 (for instance q0 = 1 on the ties and 0 on the struts,
   q1 = -1 on the struts and 0 on the ties) and the values of x at which
   Omega(x) = Omega(q0) + x Omega(q1) has nullity d + 1 = 4 or more, so that
   a configuration spanning 3D exists with those densities (the eigenvalue
   approach of the symmetric-structure literature, docs/statics.md).
   Omega(q0) must be positive definite on the complement of the null space
   that Omega(q0) and Omega(q1) share (q0 > 0 on a connected set of members
   is the usual way). */
typedef struct {
    double x;       /* the parameter */
    size_t nullity; /* dimension of the null space of Omega(x) */
    int psd;        /* 1 if Omega(x) is positive semidefinite */
} tsg_formfind_candidate;

/* Writes the candidates, x ascending, to cand (room for maxcand; may be
   NULL if maxcand = 0); *ncand receives how many there are (it may exceed
   maxcand).  TSG_EINVAL (the message says which) for bad indices or numbers, or when
   Omega(q0) is not positive definite on that complement; TSG_ENOCONV,
   TSG_ENOMEM. */
tsg_status tsg_formfind_family(size_t nnodes, size_t nmembers, const size_t *ends, const double *q0,
                               const double *q1, const tsg_statics_options *opt,
                               tsg_formfind_candidate *cand, size_t maxcand, size_t *ncand,
                               char *message, size_t msglen);

/* The configuration of the candidate x (as tsg_formfind_family gave it)
   from the null space of Omega(x): xyz (3 nnodes) receives three null
   vectors orthogonal to the constant one, orthonormal, as the x, y and z
   coordinates (the shape up to an affine map; centroid at the origin).
   eig (may be NULL) receives the nnodes eigenvalues of Omega(x), ascending.
   TSG_EINVAL if x is not a candidate or its nullity is not exactly 4 (the
   shape would not be unique up to an affine map); as tsg_formfind_family
   otherwise. */
tsg_status tsg_formfind_family_shape(size_t nnodes, size_t nmembers, const size_t *ends,
                                     const double *q0, const double *q1, double x,
                                     const tsg_statics_options *opt, double *xyz, double *eig,
                                     char *message, size_t msglen);

/* ------------------------------------------------------------------ */
/* Prestress design                                                    */

typedef enum {
    TSG_PRESTRESS_LEVEL = 0,       /* self-stress state `state`, its sign
                                      such that the ties' forces sum
                                      positive, scaled so that its largest
                                      tie tension is `level` (with no tie:
                                      its largest |force| is `level`) */
    TSG_PRESTRESS_COMBINATION = 1, /* sum_k coef[k] times state k of
                                      tsg_eqmat_selfstress */
    TSG_PRESTRESS_MATCH = 2        /* the self-stress nearest, in least
                                      squares, to target[k] on the members
                                      where target[k] is finite (the
                                      smallest such self-stress if several) */
} tsg_prestress_kind;

typedef struct {
    tsg_prestress_kind kind;
    size_t state;         /* LEVEL */
    double level;         /* LEVEL: > 0 */
    const double *coef;   /* COMBINATION: nselfstress numbers */
    const double *target; /* MATCH: nmembers wanted forces; NaN: any */
} tsg_prestress_spec;

typedef struct {
    double imbalance;      /* largest nodal imbalance of the forces at the free
                              components over the largest |t_k| */
    double match_residual; /* MATCH: RMS of t - target over the matched
                              members; 0 otherwise */
    double max_tension;    /* the largest tie tension (NaN with no tie) */
    size_t member;         /* the member at fault (0-based) when the design is
                              refused (TSG_EINVAL: a compressed tie, a free
                              length not positive, a bad stiffness), else
                              TSG_STATICS_NONE; on a refusal it is the only
                              field written */
} tsg_prestress_info;

/* Member forces t (nmembers, out) of the wanted prestress, and the free
   lengths (nmembers, out, may be NULL) that make the analysed geometry an
   equilibrium with these forces: w0 = L - t / k for every member of finite
   stiffness k > 0 (ties, elastic struts; the law t = k (L - w0)), NaN for
   rigid members (k = INFINITY).  is_tie (nmembers flags, may be NULL: none)
   marks ties, which must end in tension; k (nmembers, may be NULL when
   free_length is NULL) the stiffnesses, ties' finite.  Refuses with
   TSG_EINVAL (the message says which, with the member and the number;
   info->member the member, 0-based): a framework
   with no self-stress, a bad spec, a tie that would be compressed, a free
   length that would not be positive, a bad stiffness.  t and free_length
   are written only on TSG_OK. */
tsg_status tsg_prestress_design(const tsg_eqmat *e, const unsigned char *is_tie, const double *k,
                                const tsg_prestress_spec *spec, const tsg_statics_options *opt,
                                double *t, double *free_length, tsg_prestress_info *info,
                                char *message, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif /* TSG_STATICS_H */
