/* SPDX-License-Identifier: MIT */
/* Ipopt backend: minimises Pi over the active coordinates subject to the
   bounds and to the inequalities of options->constraints, through Ipopt's C
   interface with the exact gradient, the sparse constraint Jacobian and the
   exact Hessian of the Lagrangian.

   Scaling, the same as the NLopt backends (src/solvers/backend_nlopt.c): Ipopt sees
   x_i = q_i / c_i with c_i the longest strut Lmax for a base coordinate and 1
   for an angle, the objective Pi / P with P the energy scale of
   tsg_stab_energy() at the start state, and the constraints g_k / Lmax in
   [0, +inf).  Ipopt's own scaling then has nothing left to do (every
   gradient is O(1)), and its tolerance "tol" on the scaled dual
   infeasibility |dPi/dq_i| c_i / P is options->opt_tol: relative to that
   scale, like Newton's ftol.  max_iter = options->opt_maxeval.
   bound_relax_factor = 0, so that a constraint at the end is violated by no
   more than Ipopt's primal infeasibility (Ipopt's default relaxes every bound
   by 1e-8, far more than options->active_tol).

   A structure of nodes and members (backend.h): its equality constraints
   h_k / Lmax = 0 follow the inequalities as constraints with both bounds 0,
   their multipliers mu_k = -lambda_k P / Lmax (the Lagrangian Pi - mu . h);
   the Hessian of the Lagrangian is dense there (tsg_energy and
   tsg_equality_hessian: the sparse Hessian does not take a general model),
   its lower triangle over the active coordinates.

   Ipopt prints nothing: print_level 0, the banner off ("sb"), and no
   options file read from the working directory.

   Across load steps: the workspace keeps the Ipopt problem (and with it
   Ipopt's application, options and registered options) from one solve to
   the next while the dimensions, active coordinates, live constraints,
   bounds, tol and max_iter are the same, and makes a new one when any of
   them changes; each step's loads reach the callbacks through the user
   data (the workspace), its start x from q.  min_refinement_steps = 0:
   Ipopt refines a linear solve only when its residual asks for it
   (residual_ratio_max) instead of at least once, one MUMPS solve less per
   iteration; the multipliers' warm start (warm_start_init_point) did not
   pay (docs/benchmarks.md, "Ipopt across load steps"). */
#ifdef TSG_HAVE_IPOPT

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dlfcn.h>
#include <pthread.h>

#include "IpStdCInterface.h"

/* Ipopt is loaded when first used (dlopen), not linked: it brings MUMPS,
   LAPACK, BLAS and the Fortran and C++ runtimes, whose loading would add
   several milliseconds to every run of the CLI, Ipopt or not.  The entry
   points this file calls, resolved once; the names below then refer to them. */
#ifndef TSG_IPOPT_SONAME
#define TSG_IPOPT_SONAME "libipopt.so.1"
#endif
static struct {
    void *handle;
    char error[160];
    __typeof__(CreateIpoptProblem) *create;
    __typeof__(FreeIpoptProblem) *free_problem;
    __typeof__(AddIpoptStrOption) *str_option;
    __typeof__(AddIpoptNumOption) *num_option;
    __typeof__(AddIpoptIntOption) *int_option;
    __typeof__(SetIntermediateCallback) *intermediate;
    __typeof__(IpoptSolve) *solve;
} ipopt_api;
static pthread_once_t ipopt_once = PTHREAD_ONCE_INIT;
/* One Ipopt session (CreateIpoptProblem to FreeIpoptProblem) at a time in
   the process.  Ipopt 3.11 with Debian's sequential MUMPS is not safe to run
   in several threads at once: MUMPS keeps its working state in Fortran
   module variables (DMUMPS_LOAD and others) and its MPI stubs are global,
   so two concurrent factorisations overwrite each other's arrays (heap
   corruption, SIGSEGV, "PB allocation in DMUMPS_LOAD_INIT" on stdout).  The
   callbacks run under the lock; they touch only the session's workspace.
   What this costs in tensegrity explore: docs/explore.md, "Threads". */
static pthread_mutex_t ipopt_session = PTHREAD_MUTEX_INITIALIZER;

/* In the MPI build, Ipopt's MUMPS comes with its own sequential MPI stubs
   (libmpiseq): RTLD_DEEPBIND makes Ipopt's libraries bind to those first,
   not to Open MPI's MPI_Init and friends that the program already has.
   AddressSanitizer refuses RTLD_DEEPBIND, so its MPI build goes without. */
#if defined(TSG_HAVE_MPI) && defined(RTLD_DEEPBIND) && !defined(__SANITIZE_ADDRESS__)
#define TSG_DLOPEN_FLAGS (RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND)
#else
#define TSG_DLOPEN_FLAGS (RTLD_NOW | RTLD_LOCAL)
#endif

static void ipopt_load(void)
{
    void *h = dlopen(TSG_IPOPT_SONAME, TSG_DLOPEN_FLAGS);
    if (!h) {
        snprintf(ipopt_api.error, sizeof ipopt_api.error, "cannot load %s: %s", TSG_IPOPT_SONAME,
                 dlerror());
        return;
    }
    /* POSIX: a function pointer is read through dlsym's void * */
    *(void **)&ipopt_api.create = dlsym(h, "CreateIpoptProblem");
    *(void **)&ipopt_api.free_problem = dlsym(h, "FreeIpoptProblem");
    *(void **)&ipopt_api.str_option = dlsym(h, "AddIpoptStrOption");
    *(void **)&ipopt_api.num_option = dlsym(h, "AddIpoptNumOption");
    *(void **)&ipopt_api.int_option = dlsym(h, "AddIpoptIntOption");
    *(void **)&ipopt_api.intermediate = dlsym(h, "SetIntermediateCallback");
    *(void **)&ipopt_api.solve = dlsym(h, "IpoptSolve");
    if (!ipopt_api.create || !ipopt_api.free_problem || !ipopt_api.str_option ||
        !ipopt_api.num_option || !ipopt_api.int_option || !ipopt_api.intermediate ||
        !ipopt_api.solve) {
        snprintf(ipopt_api.error, sizeof ipopt_api.error, "%s lacks Ipopt's C interface",
                 TSG_IPOPT_SONAME);
        dlclose(h);
        return;
    }
    ipopt_api.handle = h;
}

#define CreateIpoptProblem ipopt_api.create
#define FreeIpoptProblem ipopt_api.free_problem
#define AddIpoptStrOption ipopt_api.str_option
#define AddIpoptNumOption ipopt_api.num_option
#define AddIpoptIntOption ipopt_api.int_option
#define SetIntermediateCallback ipopt_api.intermediate
#define IpoptSolve ipopt_api.solve

#include "solvers/backend.h"
#include "physics/energy_sparse.h"
#include "tsg_energy.h"
#include "tsg_verify.h"

typedef struct {
    size_t nq, ncon_all, neq;
    /* per solve */
    const tsg_model *model;
    const double *lv;
    unsigned flags;
    size_t na, ncon, nnz_jac;
    size_t neqa;     /* live equalities: Ipopt's constraints ncon .. ncon + neqa - 1 */
    size_t *eq;      /* neqa live equalities (indices into all of them) */
    double *h;       /* neq: equality values */
    double *eqmu;    /* neq: multipliers handed to tsg_equality_hessian */
    double *lo, *hi; /* nq: the bounds (tsg_backend_bounds) */
    double *Hd;      /* general models: the dense nq x nq Hessian */
    size_t *act;     /* na active indices into q */
    long *pos;       /* nq: position among the active ones, or -1 */
    size_t *con;     /* ncon live constraints (indices into all of them) */
    size_t *jstart;  /* ncon + 1: first Jacobian entry of each live one */
    size_t *jq;      /* nnz: the coordinate (index into q) of each entry */
    double *c;       /* nq: q_i = c_i x_i */
    double lmax, pscale;
    double *x, *xlo, *xhi, *zl, *zu; /* na */
    double *gl, *gu, *gx, *lam;      /* ncon (gx: values at the end) */
    double *q, *grad, *f, *gall;     /* nq, nq, nq, ncon_all */
    tsg_sparse_hessian *H; /* the Hessian's sparse lower triangle (src/physics/energy_sparse.h);
                              NULL on a general model (Hd) */
    size_t nnz_hess;       /* its entries in active rows and columns */
    double *cmult;         /* ncon_all: multipliers handed to tsg_constraints_hessian */
    int iterations;
    int domain_errors; /* evaluations that hit a zero-length tie */
    /* The Ipopt problem, made by the first solve and kept for the next ones
       (the load steps of a path) while their shape is the same: the
       dimensions, active coordinates, live constraints, bounds and
       options it was made with (k*). */
    IpoptProblem prob;
    size_t kna, kncon, kneqa, knnzj, knnzh;
    size_t *kact, *kcon, *keq;
    double *kxlo, *kxhi, ktol;
    int kmaxit;
} ipopt_ws;

static void ipopt_ws_free(void *p)
{
    ipopt_ws *w = p;
    if (!w)
        return;
    if (w->prob) {
        pthread_mutex_lock(&ipopt_session);
        FreeIpoptProblem(w->prob);
        pthread_mutex_unlock(&ipopt_session);
    }
    free(w->kact);
    free(w->kcon);
    free(w->keq);
    free(w->kxlo);
    free(w->kxhi);
    free(w->act);
    free(w->pos);
    free(w->con);
    free(w->jstart);
    free(w->jq);
    free(w->c);
    free(w->x);
    free(w->xlo);
    free(w->xhi);
    free(w->zl);
    free(w->zu);
    free(w->gl);
    free(w->gu);
    free(w->gx);
    free(w->lam);
    free(w->q);
    free(w->grad);
    free(w->f);
    free(w->gall);
    tsg_sparse_hessian_free(w->H);
    free(w->cmult);
    free(w->eq);
    free(w->h);
    free(w->eqmu);
    free(w->lo);
    free(w->hi);
    free(w->Hd);
    free(w);
}

static void *ipopt_ws_alloc(const tsg_model *m)
{
    ipopt_ws *w = calloc(1, sizeof *w);
    size_t nq, nc, ne;
    const int general = tsg_model_is_general(m);
    if (!w)
        return NULL;
    nq = w->nq = tsg_model_nq(m);
    nc = w->ncon_all = tsg_constraints_count(m, TSG_CON_TENSION | TSG_CON_GROUND);
    ne = w->neq = tsg_model_neq(m);
    w->act = malloc(nq * sizeof *w->act);
    w->pos = malloc(nq * sizeof *w->pos);
    w->con = malloc((nc + 1) * sizeof *w->con);
    w->jstart = malloc((nc + ne + 1) * sizeof *w->jstart);
    w->jq = malloc((nc * TSG_CON_NNZ + ne * TSG_EQ_NNZ + 1) * sizeof *w->jq);
    w->c = malloc(nq * sizeof *w->c);
    w->x = malloc(nq * sizeof *w->x);
    w->xlo = malloc(nq * sizeof *w->xlo);
    w->xhi = malloc(nq * sizeof *w->xhi);
    w->zl = malloc(nq * sizeof *w->zl);
    w->zu = malloc(nq * sizeof *w->zu);
    w->gl = malloc((nc + ne + 1) * sizeof *w->gl);
    w->gu = malloc((nc + ne + 1) * sizeof *w->gu);
    w->gx = malloc((nc + ne + 1) * sizeof *w->gx);
    w->lam = malloc((nc + ne + 1) * sizeof *w->lam);
    w->q = malloc(nq * sizeof *w->q);
    w->grad = malloc(nq * sizeof *w->grad);
    w->f = malloc(nq * sizeof *w->f);
    w->gall = malloc((nc + 1) * sizeof *w->gall);
    w->H = general ? NULL : tsg_sparse_hessian_alloc(m);
    w->Hd = general ? malloc((nq * nq + 1) * sizeof *w->Hd) : NULL;
    w->cmult = calloc(nc + 1, sizeof *w->cmult);
    w->eq = malloc((ne + 1) * sizeof *w->eq);
    w->h = malloc((ne + 1) * sizeof *w->h);
    w->eqmu = calloc(ne + 1, sizeof *w->eqmu);
    w->lo = malloc(nq * sizeof *w->lo);
    w->hi = malloc(nq * sizeof *w->hi);
    w->kact = malloc((nq + 1) * sizeof *w->kact);
    w->kcon = malloc((nc + 1) * sizeof *w->kcon);
    w->keq = malloc((ne + 1) * sizeof *w->keq);
    w->kxlo = malloc((nq + 1) * sizeof *w->kxlo);
    w->kxhi = malloc((nq + 1) * sizeof *w->kxhi);
    if (!w->kact || !w->kcon || !w->keq || !w->kxlo || !w->kxhi) {
        ipopt_ws_free(w);
        return NULL;
    }
    if ((general ? !w->Hd : !w->H) || !w->eq || !w->h || !w->eqmu || !w->lo || !w->hi || !w->act ||
        !w->pos || !w->con || !w->jstart || !w->jq || !w->c || !w->x || !w->xlo || !w->xhi ||
        !w->zl || !w->zu || !w->gl || !w->gu || !w->gx || !w->lam || !w->q || !w->grad || !w->f ||
        !w->gall || !w->cmult) {
        ipopt_ws_free(w);
        return NULL;
    }
    return w;
}

static void to_q(ipopt_ws *w, const Number *x)
{
    size_t i;
    for (i = 0; i < w->na; i++)
        w->q[w->act[i]] = w->c[w->act[i]] * x[i];
}

/* Objective Pi / P.  FALSE at a zero-length tie: Ipopt cuts its step back. */
static Bool eval_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr data)
{
    ipopt_ws *w = data;
    double pi;
    (void)n, (void)new_x;
    to_q(w, x);
    if (tsg_energy(w->model, w->lv, w->q, &pi, NULL, NULL) != TSG_OK || !isfinite(pi)) {
        w->domain_errors++;
        return FALSE;
    }
    *obj = pi / w->pscale;
    return TRUE;
}

static Bool eval_grad_f(Index n, Number *x, Bool new_x, Number *g, UserDataPtr data)
{
    ipopt_ws *w = data;
    size_t i;
    (void)n, (void)new_x;
    to_q(w, x);
    if (tsg_energy(w->model, w->lv, w->q, NULL, w->grad, NULL) != TSG_OK) {
        w->domain_errors++;
        return FALSE;
    }
    for (i = 0; i < w->na; i++)
        g[i] = w->grad[w->act[i]] * w->c[w->act[i]] / w->pscale;
    return TRUE;
}

/* Constraints g_k / Lmax of the live ones, then the live equalities
   h_k / Lmax. */
static Bool eval_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr data)
{
    ipopt_ws *w = data;
    size_t k;
    (void)n, (void)new_x, (void)m;
    if (w->ncon == 0 && w->neqa == 0)
        return TRUE;
    to_q(w, x);
    if (w->ncon > 0 && tsg_constraints(w->model, w->flags, w->q, w->gall) != TSG_OK) {
        w->domain_errors++;
        return FALSE;
    }
    for (k = 0; k < w->ncon; k++)
        g[k] = w->gall[w->con[k]] / w->lmax;
    if (w->neqa > 0)
        tsg_equality(w->model, w->q, w->h);
    for (k = 0; k < w->neqa; k++)
        g[w->ncon + k] = w->h[w->eq[k]] / w->lmax;
    return TRUE;
}

/* Jacobian in triplets: the pattern of tsg_constraint_gradient and
   tsg_equality_gradient (which depends on the constraint alone) restricted
   to the active coordinates. */
static Bool eval_jac_g(Index n, Number *x, Bool new_x, Index m, Index nele, Index *irow,
                       Index *jcol, Number *val, UserDataPtr data)
{
    ipopt_ws *w = data;
    size_t k, e, s;
    (void)n, (void)new_x, (void)m, (void)nele;
    if (!val) {
        for (k = 0; k < w->ncon + w->neqa; k++)
            for (s = w->jstart[k]; s < w->jstart[k + 1]; s++) {
                irow[s] = (Index)k;
                jcol[s] = (Index)w->pos[w->jq[s]];
            }
        return TRUE;
    }
    to_q(w, x);
    for (k = 0; k < w->ncon + w->neqa; k++) {
        size_t idx[TSG_CON_NNZ];
        double v[TSG_CON_NNZ];
        size_t nnz = k < w->ncon
                         ? tsg_constraint_gradient(w->model, w->flags, w->q, w->con[k], idx, v)
                         : tsg_equality_gradient(w->model, w->q, w->eq[k - w->ncon], idx, v);
        for (s = w->jstart[k]; s < w->jstart[k + 1]; s++)
            val[s] = 0;
        for (e = 0; e < nnz; e++)
            for (s = w->jstart[k]; s < w->jstart[k + 1]; s++)
                if (w->jq[s] == idx[e]) {
                    val[s] += v[e] * w->c[idx[e]] / w->lmax;
                    break;
                }
    }
    return TRUE;
}

/* eval_h on a general model: the dense lower triangle over the active
   coordinates, row by row, of obj_factor / P d2Pi (tsg_energy) plus
   sum (lambda_k / Lmax) d2g_k over the live inequalities
   (tsg_constraints_hessian) and d2h_k over the live equalities
   (tsg_equality_hessian), in x. */
static Bool eval_h_dense(ipopt_ws *w, const Number *x, Number obj_factor, const Number *lambda,
                         Index *irow, Index *jcol, Number *val)
{
    const size_t nq = w->nq;
    size_t i, j, k, s = 0;
    if (!val) {
        for (i = 0; i < w->na; i++)
            for (j = 0; j <= i; j++) {
                irow[s] = (Index)i;
                jcol[s++] = (Index)j;
            }
        return TRUE;
    }
    to_q(w, x);
    if (tsg_energy(w->model, w->lv, w->q, NULL, NULL, w->Hd) != TSG_OK) {
        w->domain_errors++;
        return FALSE;
    }
    for (i = 0; i < nq * nq; i++)
        w->Hd[i] *= obj_factor / w->pscale;
    for (k = 0; k < w->ncon; k++)
        w->cmult[w->con[k]] = lambda[k] / w->lmax;
    memset(w->eqmu, 0, (w->neq + 1) * sizeof *w->eqmu);
    for (k = 0; k < w->neqa; k++)
        w->eqmu[w->eq[k]] = lambda[w->ncon + k] / w->lmax;
    if ((w->ncon > 0 &&
         tsg_constraints_hessian(w->model, w->flags, w->q, w->cmult, w->Hd) != TSG_OK) ||
        (w->neqa > 0 && tsg_equality_hessian(w->model, w->q, w->eqmu, w->Hd) != TSG_OK)) {
        w->domain_errors++;
        return FALSE;
    }
    for (i = 0; i < w->na; i++)
        for (j = 0; j <= i; j++)
            val[s++] = w->Hd[w->act[i] * nq + w->act[j]] * w->c[w->act[i]] * w->c[w->act[j]];
    return TRUE;
}

/* Hessian of Ipopt's Lagrangian obj_factor f + sum lambda_k c_k, in the
   sparse lower triangle of the active coordinates: the structure's pattern
   (src/linalg/sparse.h, column by column), which holds the constraint Hessians
   too, from d2Pi (tsg_sparse_assemble) and sum mult_k d2g_k
   (tsg_sparse_add_constraints) with mult_k = lambda_k / Lmax
   (c_k = g_k / Lmax). */
static Bool eval_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda,
                   Bool new_lambda, Index nele, Index *irow, Index *jcol, Number *val,
                   UserDataPtr data)
{
    ipopt_ws *w = data;
    const tsg_sparse_hessian *h = w->H;
    size_t c, k, s = 0;
    (void)n, (void)new_x, (void)m, (void)new_lambda, (void)nele;
    if (w->Hd)
        return eval_h_dense(w, x, obj_factor, lambda, irow, jcol, val);
    if (!val) {
        for (c = 0; c < w->nq; c++)
            for (k = (size_t)h->lower.colptr[c];
                 w->pos[c] >= 0 && k < (size_t)h->lower.colptr[c + 1]; k++)
                if (w->pos[h->lower.rowind[k]] >= 0) {
                    irow[s] = (Index)w->pos[h->lower.rowind[k]];
                    jcol[s++] = (Index)w->pos[c];
                }
        return TRUE;
    }
    to_q(w, x);
    if (tsg_sparse_assemble(w->model, w->lv, w->q, w->H, NULL, NULL) != TSG_OK) {
        w->domain_errors++;
        return FALSE;
    }
    for (k = 0; k < w->ncon; k++)
        w->cmult[w->con[k]] = lambda[k] / w->lmax;
    if (tsg_sparse_add_constraints(w->model, w->ncon > 0 ? w->flags : 0, w->q, w->cmult,
                                   obj_factor / w->pscale, w->H) != TSG_OK) {
        w->domain_errors++;
        return FALSE;
    }
    for (c = 0; c < w->nq; c++)
        for (k = (size_t)h->lower.colptr[c]; w->pos[c] >= 0 && k < (size_t)h->lower.colptr[c + 1];
             k++)
            if (w->pos[h->lower.rowind[k]] >= 0)
                val[s++] = h->lower.val[k] * w->c[h->lower.rowind[k]] * w->c[c];
    return TRUE;
}

static Bool count_iterations(Index alg_mod, Index iter_count, Number obj_value, Number inf_pr,
                             Number inf_du, Number mu, Number d_norm, Number regularization,
                             Number alpha_du, Number alpha_pr, Index ls_trials, UserDataPtr data)
{
    ipopt_ws *w = data;
    (void)alg_mod, (void)obj_value, (void)inf_pr, (void)inf_du, (void)mu, (void)d_norm;
    (void)regularization, (void)alpha_du, (void)alpha_pr, (void)ls_trials;
    w->iterations = iter_count;
    return TRUE;
}

/* Ipopt's name of a return status and its words for it (from the EXIT
   messages of IpIpoptApplication.cpp). */
static const char *status_words(enum ApplicationReturnStatus s)
{
    switch (s) {
    case Solve_Succeeded: return "Solve_Succeeded: Optimal Solution Found";
    case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected:
        return "Infeasible_Problem_Detected: converged to a point of local infeasibility";
    case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates: return "Diverging_Iterates: problem might be unbounded";
    case User_Requested_Stop: return "User_Requested_Stop";
    case Feasible_Point_Found: return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Restoration_Failed: return "Restoration_Failed";
    case Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Invalid_Option: return "Invalid_Option";
    case Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Unrecoverable_Exception: return "Unrecoverable_Exception";
    case NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Insufficient_Memory: return "Insufficient_Memory";
    case Internal_Error: return "Internal_Error";
    }
    return "unknown return status";
}

/* The problem Ipopt sees, for the state q (length 4n, copied into w->q
   and moved into the bounds): active coordinates and their scales, bounds,
   live constraints (those that move with an active coordinate; the others
   are constants, which must hold) and the Jacobian structure, and the
   objective's scale P.  On failure reason (len) says why. */
static tsg_status setup(ipopt_ws *w, const tsg_model *m, const double *lv,
                        const unsigned char *active, const tsg_options *o, const double *q,
                        char *reason, size_t len)
{
    const size_t nq = w->nq;
    const size_t nall = tsg_constraints_count(m, o->constraints);
    size_t i, k;
    tsg_status st;

    w->model = m, w->lv = lv, w->flags = o->constraints;
    w->iterations = 0, w->domain_errors = 0;
    w->lmax = tsg_model_longest(m);
    tsg_backend_bounds(m, w->lo, w->hi);
    w->na = tsg_backend_scale(m, active, q, w->lo, w->hi, w->lmax, w->c, w->pos, w->act, w->q, w->x,
                              w->xlo, w->xhi);
    /* live constraints and the Jacobian structure (at the start state: the
       pattern does not depend on q) */
    w->ncon = 0, w->nnz_jac = 0;
    memset(w->cmult, 0, (w->ncon_all + 1) * sizeof *w->cmult);
    if (nall > 0)
        tsg_constraints(m, o->constraints, w->q, w->gall);
    for (k = 0; k < nall; k++) {
        size_t idx[TSG_CON_NNZ], nnz, e;
        double val[TSG_CON_NNZ];
        int live = tsg_backend_constraint(m, o->constraints, w->q, k, w->gall[k], active,
                                          o->active_tol * w->lmax, idx, val, &nnz, reason, len);
        if (live < 0)
            return TSG_ENOCONV;
        if (!live)
            continue;
        w->jstart[w->ncon] = w->nnz_jac;
        for (e = 0; e < nnz; e++)
            if (active[idx[e]])
                w->jq[w->nnz_jac++] = idx[e];
        w->gl[w->ncon] = 0;
        w->gu[w->ncon] = HUGE_VAL;
        w->con[w->ncon++] = k;
    }
    /* the live equalities, after them, with both bounds 0 */
    w->neqa = 0;
    if (w->neq > 0)
        tsg_equality(m, w->q, w->h);
    for (k = 0; k < w->neq; k++) {
        size_t idx[TSG_EQ_NNZ], nnz, e;
        double val[TSG_EQ_NNZ];
        int live =
            tsg_backend_equality(m, w->q, k, w->h[k], active, o->active_tol * w->lmax, reason, len);
        if (live < 0)
            return TSG_ENOCONV;
        if (!live)
            continue;
        w->jstart[w->ncon + w->neqa] = w->nnz_jac;
        nnz = tsg_equality_gradient(m, w->q, k, idx, val);
        for (e = 0; e < nnz; e++)
            if (active[idx[e]])
                w->jq[w->nnz_jac++] = idx[e];
        w->gl[w->ncon + w->neqa] = w->gu[w->ncon + w->neqa] = 0;
        w->eq[w->neqa++] = k;
    }
    w->jstart[w->ncon + w->neqa] = w->nnz_jac;
    /* the Hessian's entries in active rows and columns */
    w->nnz_hess = 0;
    if (w->Hd)
        w->nnz_hess = w->na * (w->na + 1) / 2;
    for (i = 0; i < nq && !w->Hd; i++)
        for (k = (size_t)w->H->lower.colptr[i]; active[i] && k < (size_t)w->H->lower.colptr[i + 1];
             k++)
            w->nnz_hess += active[w->H->lower.rowind[k]] != 0;
    st = tsg_backend_energy_scale(m, lv, w->q, &w->pscale);
    if (st != TSG_OK) {
        snprintf(reason, len, "the start state is outside the model");
        return st;
    }
    if (!(w->pscale > 0) || !isfinite(w->pscale))
        w->pscale = 1;
    return TSG_OK;
}

/* Whether w->prob was made for the problem that setup() has just described
   and for o's tolerance and iteration limit: Ipopt fixes the dimensions,
   bounds and options of a problem when it is made. */
static int same_problem(const ipopt_ws *w, const tsg_options *o)
{
    return w->prob && w->kna == w->na && w->kncon == w->ncon && w->kneqa == w->neqa &&
           w->knnzj == w->nnz_jac && w->knnzh == w->nnz_hess && w->ktol == o->opt_tol &&
           w->kmaxit == o->opt_maxeval && !memcmp(w->kact, w->act, w->na * sizeof *w->act) &&
           !memcmp(w->kcon, w->con, w->ncon * sizeof *w->con) &&
           !memcmp(w->keq, w->eq, w->neqa * sizeof *w->eq) &&
           !memcmp(w->kxlo, w->xlo, w->na * sizeof *w->xlo) &&
           !memcmp(w->kxhi, w->xhi, w->na * sizeof *w->xhi);
}

/* Makes w->prob for the problem setup() has described, with its options,
   and records what it was made for.  Under ipopt_session. */
static tsg_status new_problem(ipopt_ws *w, const tsg_options *o, char *reason, size_t len)
{
    int ok;
    w->prob = CreateIpoptProblem((Index)w->na, w->xlo, w->xhi, (Index)(w->ncon + w->neqa), w->gl,
                                 w->gu, (Index)w->nnz_jac, (Index)w->nnz_hess, 0, eval_f, eval_g,
                                 eval_grad_f, eval_jac_g, eval_h);
    if (!w->prob) {
        snprintf(reason, len, "Ipopt rejected the problem (CreateIpoptProblem)");
        return TSG_EBACKEND;
    }
    ok = AddIpoptStrOption(w->prob, "option_file_name", "") &&
         AddIpoptIntOption(w->prob, "print_level", 0) && AddIpoptStrOption(w->prob, "sb", "yes") &&
         AddIpoptStrOption(w->prob, "hessian_approximation", "exact") &&
         AddIpoptNumOption(w->prob, "tol", o->opt_tol) &&
         AddIpoptIntOption(w->prob, "max_iter", o->opt_maxeval) &&
         AddIpoptNumOption(w->prob, "bound_relax_factor", 0.0) &&
         AddIpoptIntOption(w->prob, "min_refinement_steps", 0);
    SetIntermediateCallback(w->prob, count_iterations);
    if (!ok) {
        FreeIpoptProblem(w->prob);
        w->prob = NULL;
        snprintf(reason, len, "Ipopt rejected an option");
        return TSG_EBACKEND;
    }
    w->kna = w->na, w->kncon = w->ncon, w->kneqa = w->neqa;
    w->knnzj = w->nnz_jac, w->knnzh = w->nnz_hess;
    w->ktol = o->opt_tol, w->kmaxit = o->opt_maxeval;
    memcpy(w->kact, w->act, w->na * sizeof *w->act);
    memcpy(w->kcon, w->con, w->ncon * sizeof *w->con);
    memcpy(w->keq, w->eq, w->neqa * sizeof *w->eq);
    memcpy(w->kxlo, w->xlo, w->na * sizeof *w->xlo);
    memcpy(w->kxhi, w->xhi, w->na * sizeof *w->xhi);
    return TSG_OK;
}

static tsg_status ipopt_solve(const tsg_model *m, const double *lv, const unsigned char *active,
                              const tsg_options *o, void *ws, double *q, tsg_backend_info *info)
{
    ipopt_ws *w = ws;
    const double *lo = w->lo, *hi = w->hi;
    const size_t nq = w->nq;
    const size_t nall = tsg_constraints_count(m, o->constraints);
    double *mult = info->mult, *lmult = info->lower_mult, *umult = info->upper_mult;
    double *eqmult = info->eq_mult;
    enum ApplicationReturnStatus res = Solve_Succeeded;
    size_t i, k;
    double scale, fmx = 0, obj;
    tsg_status st;

    memset(info, 0, sizeof *info);
    info->mult = mult, info->lower_mult = lmult, info->upper_mult = umult;
    info->eq_mult = eqmult;
    if (eqmult)
        memset(eqmult, 0, w->neq * sizeof *eqmult);
    if (mult)
        memset(mult, 0, nall * sizeof *mult);
    if (lmult)
        memset(lmult, 0, nq * sizeof *lmult);
    if (umult)
        memset(umult, 0, nq * sizeof *umult);
    pthread_once(&ipopt_once, ipopt_load);
    if (!ipopt_api.handle) {
        snprintf(info->reason, sizeof info->reason, "Ipopt is not available: %.90s",
                 ipopt_api.error);
        return TSG_EBACKEND;
    }
    st = setup(w, m, lv, active, o, q, info->reason, sizeof info->reason);
    if (st != TSG_OK)
        return st;

    if (w->na > 0) {
        pthread_mutex_lock(&ipopt_session);
        if (!same_problem(w, o)) {
            if (w->prob)
                FreeIpoptProblem(w->prob);
            w->prob = NULL;
            st = new_problem(w, o, info->reason, sizeof info->reason);
            if (st != TSG_OK) {
                pthread_mutex_unlock(&ipopt_session);
                return st;
            }
        }
        res = IpoptSolve(w->prob, w->x, w->gx, &obj, w->lam, w->zl, w->zu, w);
        pthread_mutex_unlock(&ipopt_session);
    }
    info->iterations = w->iterations;
    to_q(w, w->x);
    st = tsg_energy(m, lv, w->q, NULL, w->grad, NULL);
    if (st == TSG_OK)
        st = tsg_backend_residual(m, lv, w->q, w->f, &scale);
    if (st != TSG_OK) {
        snprintf(info->reason, sizeof info->reason,
                 "Ipopt: %s; the final state is outside the model", status_words(res));
        return st;
    }
    memcpy(q, w->q, nq * sizeof *q);
    info->scale = scale;

    /* multipliers in the caller's signs (backend.h): Ipopt's stationarity
       grad f + J^T lambda - z_L + z_U = 0 in x is, times P / c_i,
       grad Pi + sum (lambda_k P / Lmax) grad g_k - (z_L P / c_i) + (z_U P / c_i) = 0,
       so mult_k = -lambda_k P / Lmax, lower_i = z_L,i P / c_i, upper_i = z_U,i P / c_i.
       Those of constraints and bounds not active to active_tol are set to 0
       (an interior point leaves them at mu / slack). */
    if (nall > 0)
        tsg_constraints(m, o->constraints, w->q, w->gall);
    for (k = 0; k < w->ncon && w->na > 0; k++) {
        size_t ck = w->con[k];
        if (mult && w->gall[ck] <= o->active_tol * w->lmax)
            mult[ck] = fmax(0.0, -w->lam[k] * w->pscale / w->lmax);
    }
    for (k = 0; k < w->neqa && w->na > 0; k++)
        if (eqmult)
            eqmult[w->eq[k]] = -w->lam[w->ncon + k] * w->pscale / w->lmax;
    for (i = 0; i < w->na; i++) {
        size_t a = w->act[i];
        int at_bound = 0;
        if (isfinite(lo[a]) && w->q[a] - lo[a] <= o->active_tol * w->c[a]) {
            at_bound = 1;
            if (lmult)
                lmult[a] = fmax(0.0, w->zl[i] * w->pscale / w->c[a]);
        }
        if (isfinite(hi[a]) && hi[a] - w->q[a] <= o->active_tol * w->c[a]) {
            at_bound = 1;
            if (umult)
                umult[a] = fmax(0.0, w->zu[i] * w->pscale / w->c[a]);
        }
        if (!at_bound)
            fmx = fmax(fmx, fabs(w->grad[a]));
    }
    info->residual_max = fmx;

    switch (res) {
    case Solve_Succeeded: return TSG_OK;
    case Solved_To_Acceptable_Level:
        snprintf(info->reason, sizeof info->reason,
                 "Ipopt: Solved_To_Acceptable_Level (not to tol %.3g)", o->opt_tol);
        return TSG_OK;
    case Insufficient_Memory:
        snprintf(info->reason, sizeof info->reason, "Ipopt: %s", status_words(res));
        return TSG_ENOMEM;
    default:
        if (w->domain_errors > 0) {
            snprintf(info->reason, sizeof info->reason,
                     "Ipopt: %s; %d evaluations hit a zero-length tie", status_words(res),
                     w->domain_errors);
            return TSG_EDOMAIN;
        }
        snprintf(info->reason, sizeof info->reason, "Ipopt: %s", status_words(res));
        return TSG_ENOCONV;
    }
}

/* Test hook (tests/test_backends.c declares it too; not part of backend.h):
   what this backend hands Ipopt at the state q, for checking against finite
   differences.  Sets up the problem as ipopt_solve does (with the
   objective's scale P = *scale if that is > 0, else from q; *scale receives
   the P used, so that differences can keep it fixed), then at x = q / c
   over the active coordinates (na of them, *na; c receives their scales
   c_i) evaluates Ipopt's Lagrangian L = obj_factor f + sum lambda_k c_k
   (lambda indexed by every constraint of options->constraints; those that
   move with no active coordinate are left out), its gradient from
   eval_grad_f and the eval_jac_g triplets (grad, na), and its Hessian from
   the eval_h triplets, both triangles filled and zero outside the sparse
   pattern (hess, na x na row-major).
   Any output may be NULL.  TSG_ENOMEM, or the status of an evaluation. */
tsg_status tsg_ipopt_lagrangian(const tsg_model *m, const double *lv, const unsigned char *active,
                                const tsg_options *o, const double *q, double obj_factor,
                                const double *lambda, double *scale, size_t *na, double *c,
                                double *lag, double *grad, double *hess);
tsg_status tsg_ipopt_lagrangian(const tsg_model *m, const double *lv, const unsigned char *active,
                                const tsg_options *o, const double *q, double obj_factor,
                                const double *lambda, double *scale, size_t *na, double *c,
                                double *lag, double *grad, double *hess)
{
    ipopt_ws *w = ipopt_ws_alloc(m);
    char reason[128];
    Index *irow = NULL, *jcol = NULL;
    double *val = NULL, *lam = NULL, *gv = NULL, f, L;
    size_t i, k, nh, nj;
    tsg_status st;
    if (!w)
        return TSG_ENOMEM;
    st = setup(w, m, lv, active, o, q, reason, sizeof reason);
    if (st != TSG_OK) {
        ipopt_ws_free(w);
        return st;
    }
    if (*scale > 0)
        w->pscale = *scale;
    *scale = w->pscale;
    nh = w->nnz_hess;
    nj = w->nnz_jac;
    irow = malloc((nh + nj + 1) * sizeof *irow);
    jcol = malloc((nh + nj + 1) * sizeof *jcol);
    val = malloc((nh + nj + 1) * sizeof *val);
    lam = calloc(w->ncon + w->neqa + 1, sizeof *lam);
    gv = malloc((w->ncon + w->neqa + w->na + 1) * sizeof *gv);
    if (!irow || !jcol || !val || !lam || !gv) {
        st = TSG_ENOMEM;
        goto out;
    }
    for (k = 0; k < w->ncon; k++)
        lam[k] = lambda[w->con[k]];
    st = TSG_EDOMAIN;
    if (!eval_f((Index)w->na, w->x, TRUE, &f, w) ||
        !eval_g((Index)w->na, w->x, TRUE, (Index)(w->ncon + w->neqa), gv, w))
        goto out;
    L = obj_factor * f;
    for (k = 0; k < w->ncon; k++)
        L += lam[k] * gv[k];
    if (lag)
        *lag = L;
    if (grad) {
        if (!eval_grad_f((Index)w->na, w->x, TRUE, grad, w))
            goto out;
        for (i = 0; i < w->na; i++)
            grad[i] *= obj_factor;
        eval_jac_g((Index)w->na, w->x, TRUE, (Index)w->ncon, (Index)nj, irow, jcol, NULL, w);
        if (!eval_jac_g((Index)w->na, w->x, TRUE, (Index)w->ncon, (Index)nj, NULL, NULL, val, w))
            goto out;
        for (k = 0; k < nj; k++)
            grad[jcol[k]] += lam[irow[k]] * val[k];
    }
    if (hess) {
        eval_h((Index)w->na, w->x, TRUE, obj_factor, (Index)w->ncon, lam, TRUE, (Index)nh, irow,
               jcol, NULL, w);
        if (!eval_h((Index)w->na, w->x, TRUE, obj_factor, (Index)w->ncon, lam, TRUE, (Index)nh,
                    NULL, NULL, val, w))
            goto out;
        memset(hess, 0, w->na * w->na * sizeof *hess); /* zero outside the pattern */
        for (k = 0; k < nh; k++) {
            hess[(size_t)irow[k] * w->na + (size_t)jcol[k]] = val[k];
            hess[(size_t)jcol[k] * w->na + (size_t)irow[k]] = val[k];
        }
    }
    if (na)
        *na = w->na;
    if (c)
        for (i = 0; i < w->na; i++)
            c[i] = w->c[w->act[i]];
    st = TSG_OK;
out:
    free(irow);
    free(jcol);
    free(val);
    free(lam);
    free(gv);
    ipopt_ws_free(w);
    return st;
}

const tsg_backend tsg_backend_ipopt = { "ipopt", ipopt_ws_alloc, ipopt_ws_free, ipopt_solve };

#else

typedef int tsg_backend_ipopt_unused; /* Ipopt left out: an empty unit */

#endif /* TSG_HAVE_IPOPT */
