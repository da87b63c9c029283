/* SPDX-License-Identifier: MIT */
/* Private: the one Newton iteration of src/solvers/newton.c, shared by the dense
   backend there and the sparse one (src/solvers/newton_sparse.c), which differ only
   in how they build and solve the Newton system. */
#ifndef TSG_NEWTON_IMPL_H
#define TSG_NEWTON_IMPL_H

#include "solvers/backend.h"

typedef struct newton_core newton_core;

/* The linear algebra of one Newton backend. */
typedef struct {
    /* dPi/dq at q into g (length nq); TSG_OK or TSG_EDOMAIN */
    tsg_status (*gradient)(newton_core *c, const tsg_model *model, const double *lv,
                           const double *q, double *g);
    /* At q: the gradient into c->g, then the Newton step c->dx (na numbers)
       solving H_aa dx = c->r with the Hessian H restricted to the active
       coordinates c->act and c->r = -g over them (filled here): as
       (D H D)_aa y = D r, dx = D y with D = c->wt, regularised on D H D as
       options->singular_rcond says.  TSG_ESINGULAR if singular even so;
       TSG_EDOMAIN, TSG_ENOMEM passed on. */
    tsg_status (*step)(newton_core *c, const tsg_model *model, const double *lv, const double *q,
                       const unsigned char *active, const tsg_options *options);
    /* The step c->dx for the current c->r (filled by the caller) from the
       factorisation of the last call of step(): the chord step.  TSG_OK, or
       TSG_ESINGULAR. */
    tsg_status (*resolve)(newton_core *c);
} newton_linear;

struct newton_core {
    const newton_linear *la;
    void *ctx; /* the backend's own workspace */
    size_t nq, na;
    double *wt;            /* nq: the longest strut for a base coordinate, 1 for
                           an angle: D of D H D and
                           the weights of the residual (tsg_residual) */
    size_t *act;           /* na active indices into q */
    size_t *pos;           /* nq: each coordinate's place in act, or TSG_INACTIVE */
    unsigned char *tie_on; /* per tie: 1 if one of its coordinates is active */
    double *g;             /* nq: gradient */
    double *r, *dx;        /* active residual and step (nq each, na used) */
    double *qtrial, *f;    /* trial state, residual scratch (nq each) */
};

/* Allocates the arrays of *c for the model's 4n coordinates (0 if out of
   memory; then tsg_newton_core_release still applies) and releases them. */
int tsg_newton_core_init(newton_core *c, const newton_linear *la, void *ctx,
                         const tsg_model *model);
void tsg_newton_core_release(newton_core *c);

/* Newton on the virtual-work residuals f = -dPi/dq (eqs. 3.43-3.47) over the
   active coordinates, with a step limit and a backtracking line search on
   1/2 |D f|^2 (the residual in units of energy, tsg_residual): the solve()
   of tsg_backend.  Near the solution, where the last
   step contracted the residual by options->newton_reuse or more, the next
   step reuses the last factorisation (a chord step) if that step alone
   passes the line search's test. */
tsg_status tsg_newton_iterate(newton_core *c, const tsg_model *model, const double *lv,
                              const unsigned char *active, const tsg_options *options, double *q,
                              tsg_backend_info *info);

#endif /* TSG_NEWTON_IMPL_H */
