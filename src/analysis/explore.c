/* SPDX-License-Identifier: MIT */
/* Exploring the equilibria of a loaded structure from many seeded starts
   (include/tsg_explore.h, docs/explore.md): the starts, their solves on
   worker threads, the merge of the distinct equilibria in start order, and
   the verification of each distinct one. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "analysis/driver.h"
#include "analysis/explore_impl.h"
#include "core/status_impl.h"
#include "core/problem_impl.h" /* the problem's model and options */
#include "tsg_energy.h"
#include "tsg_verify.h"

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

/* Record of one start in a block: outcome, iterations, Pi, then 4n q. */
enum { REC_OUTCOME = 0, REC_ITER = 1, REC_PI = 2, REC_Q = 3 };
/* Outcome: 0 converged, a tsg_status > 0 of the failed step, or: */
#define OUTCOME_SKIPPED (-1.0) /* not attempted (stopped) */

void tsg_explore_options_default(tsg_explore_options *o)
{
    memset(o, 0, sizeof *o);
    o->starts = 1000;
    o->seed = 1;
    o->threads = 0;
    o->eps_min = -M_PI;
    o->eps_max = M_PI;
    o->beta_min = -M_PI / 2;
    o->beta_max = M_PI / 2;
    o->near_starts = 100;
    o->near_radius = 0.1;
    o->bases = TSG_BASES_AROUND;
    o->base_radius = 0.25;
    o->method_set = 0;
    o->method = TSG_METHOD_NEWTON;
    o->max_iter = TSG_EXPLORE_MAX_ITER;
    o->tol = 1e-6;
    o->symmetry = TSG_SYMMETRY_NONE;
    o->radius = 0;
    o->stop = NULL;
    o->stop_user = NULL;
}

/* ------------------------------------------------------------ the starts */

/* SplitMix64 (Steele, Lea and Flood, 2014): the finaliser H and the
   generator x += golden; return H(x).  Start i has the stream whose state is
   H(H(seed) ^ H(i + 1)); its draws are taken in a fixed order. */
static uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t stream_state(uint64_t seed, size_t i)
{
    return mix64(mix64(seed) ^ mix64((uint64_t)i + 1));
}

/* A uniform double in [0, 1) with 53 random bits. */
static double uniform(uint64_t *x)
{
    *x += 0x9E3779B97F4A7C15ull;
    return (double)(mix64(*x) >> 11) * 0x1.0p-53;
}

/* Start i: per strut, four draws u_a, u_b, u_eps, u_beta (always all four,
   so that a strut's numbers do not depend on what is fixed), used for the
   free coordinates; the fixed ones keep q0's values. */
static void draw_random(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                        double lmax, size_t i, double *q)
{
    const size_t n = tsg_model_nstruts(m);
    const double R = o->base_radius * lmax;
    uint64_t x = stream_state(o->seed, i);
    size_t j;
    for (j = 0; j < n; j++) {
        const double *s = q0 + TSG_QPS * j;
        double *d = q + TSG_QPS * j;
        const unsigned fx = tsg_model_fixed(m, j);
        double ua = uniform(&x), ub = uniform(&x), ue = uniform(&x), uB = uniform(&x);
        memcpy(d, s, TSG_QPS * sizeof *d);
        if (o->bases == TSG_BASES_BOX) {
            if (!(fx & TSG_FIX_A))
                d[TSG_Q_A] = o->box[0] + (o->box[1] - o->box[0]) * ua;
            if (!(fx & TSG_FIX_B))
                d[TSG_Q_B] = o->box[2] + (o->box[3] - o->box[2]) * ub;
        } else if (!(fx & TSG_FIX_A) && !(fx & TSG_FIX_B)) {
            /* uniform in the disc: radius R sqrt(u), angle 2 pi u' */
            double r = R * sqrt(ua), phi = 2 * M_PI * ub;
            d[TSG_Q_A] = s[TSG_Q_A] + r * cos(phi);
            d[TSG_Q_B] = s[TSG_Q_B] + r * sin(phi);
        } else if (!(fx & TSG_FIX_A)) {
            d[TSG_Q_A] = s[TSG_Q_A] + R * (2 * ua - 1);
        } else if (!(fx & TSG_FIX_B)) {
            d[TSG_Q_B] = s[TSG_Q_B] + R * (2 * ub - 1);
        }
        /* (eps_min, eps_max] and [beta_min, beta_max) */
        if (!(fx & TSG_FIX_EPS))
            d[TSG_Q_EPS] = o->eps_max - (o->eps_max - o->eps_min) * ue;
        if (!(fx & TSG_FIX_BETA))
            d[TSG_Q_BETA] = o->beta_min + (o->beta_max - o->beta_min) * uB;
    }
}

/* Start i >= o->starts, near the problem's own states: u = i - starts even
   near q0 (the start state), odd near qL (the load path's end; q0 if qL is
   NULL); u = 0 and 1 are those states, the others move each free
   coordinate by a uniform draw in [-r, r] (r = near_radius, times lmax for
   the bases), from the stream of start i. */
static void draw_near(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                      const double *qL, double lmax, size_t i, double *q)
{
    const size_t n = tsg_model_nstruts(m), u = i - o->starts;
    const double *c = (u % 2 == 1 && qL) ? qL : q0;
    const double r = o->near_radius;
    uint64_t x = stream_state(o->seed, i);
    size_t j, k;
    memcpy(q, c, TSG_QPS * n * sizeof *q);
    if (u < 2)
        return;
    for (j = 0; j < n; j++) {
        static const unsigned fix[TSG_QPS] = { TSG_FIX_A, TSG_FIX_B, TSG_FIX_EPS, TSG_FIX_BETA };
        const unsigned fx = tsg_model_fixed(m, j);
        for (k = 0; k < TSG_QPS; k++) {
            const double d = r * (2 * uniform(&x) - 1) * (k < 2 ? lmax : 1);
            if (!(fx & fix[k]))
                q[TSG_QPS * j + k] += d;
        }
    }
}

/* Start i: random below o->starts, near the problem's states from there. */
static void draw_start(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                       const double *qL, double lmax, size_t i, double *q)
{
    if (i < o->starts)
        draw_random(m, o, q0, lmax, i, q);
    else
        draw_near(m, o, q0, qL, lmax, i, q);
}

/* The end of the load path of problem p into qL (nq), by tsg_solve: TSG_OK
   if every step converged, else a status (qL untouched). */
static tsg_status path_end(const tsg_problem *p, double *qL, size_t nq)
{
    tsg_result *r = NULL;
    tsg_status st = tsg_solve(p, &r, NULL, 0);
    if (r && st == TSG_OK && tsg_result_status(r) == TSG_OK) {
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        if (s && s->converged && s->q)
            memcpy(qL, s->q, nq * sizeof *qL);
        else
            st = TSG_ENOCONV;
    } else if (st == TSG_OK) {
        st = TSG_ENOCONV;
    }
    tsg_result_free(r);
    return st;
}

/* The problem's start state (tsg_driver_start): TSG_EINVAL if there is
   none, TSG_EDOMAIN if Yin's equations have no solution (msg says why). */
static tsg_status start_state(const tsg_problem *p, double *q, char *msg, size_t len)
{
    const tsg_status st = tsg_driver_start(p, q, NULL, msg, len);
    return st == TSG_OK || st == TSG_EINVAL ? st : TSG_EDOMAIN;
}

static tsg_status check_options(const tsg_explore_options *o, char *msg, size_t len)
{
    if (o->starts < 1) {
        tsg_say(msg, len, "the number of starts must be at least 1");
        return TSG_EINVAL;
    }
    if (o->threads < 0 || o->threads > MAX_THREADS) {
        tsg_say(msg, len, "the number of threads must be from 1 to %d (0: the online CPUs)",
                MAX_THREADS);
        return TSG_EINVAL;
    }
    if (!isfinite(o->eps_min) || !isfinite(o->eps_max) || !(o->eps_min < o->eps_max) ||
        o->eps_max - o->eps_min > 2 * M_PI * (1 + 1e-15)) {
        tsg_say(msg, len, "the range of eps must be an interval of at most 2 pi");
        return TSG_EINVAL;
    }
    if (!isfinite(o->beta_min) || !isfinite(o->beta_max) || !(o->beta_min < o->beta_max) ||
        o->beta_max - o->beta_min > 2 * M_PI * (1 + 1e-15)) {
        tsg_say(msg, len, "the range of beta must be an interval of at most 2 pi");
        return TSG_EINVAL;
    }
    if (o->near_starts > SIZE_MAX / 2 - o->starts) {
        tsg_say(msg, len, "too many starts");
        return TSG_EINVAL;
    }
    if (!isfinite(o->near_radius) || o->near_radius < 0) {
        tsg_say(msg, len, "the radius of the starts near the problem's states must be a "
                          "number >= 0");
        return TSG_EINVAL;
    }
    if (o->bases == TSG_BASES_BOX) {
        if (!isfinite(o->box[0]) || !isfinite(o->box[1]) || !isfinite(o->box[2]) ||
            !isfinite(o->box[3]) || o->box[0] > o->box[1] || o->box[2] > o->box[3]) {
            tsg_say(msg, len, "the box of the bases must have amin <= amax and bmin <= bmax");
            return TSG_EINVAL;
        }
    } else if (o->bases != TSG_BASES_AROUND || !isfinite(o->base_radius) ||
               o->base_radius < 0) {
        tsg_say(msg, len, "the radius of the bases must be a number >= 0 (in strut lengths)");
        return TSG_EINVAL;
    }
    if (o->max_iter < 0) {
        tsg_say(msg, len, "the iteration limit must be >= 1 (0: the problem's)");
        return TSG_EINVAL;
    }
    if (!(o->tol > 0) || !isfinite(o->tol)) {
        tsg_say(msg, len, "the tolerance must be a number > 0");
        return TSG_EINVAL;
    }
    if (o->symmetry != TSG_SYMMETRY_NONE && o->symmetry != TSG_SYMMETRY_CYCLIC &&
        o->symmetry != TSG_SYMMETRY_MIRROR) {
        tsg_say(msg, len, "unknown symmetry");
        return TSG_EINVAL;
    }
    if (!(o->radius >= 0) || !isfinite(o->radius)) {
        tsg_say(msg, len, "the strut radius must be a number >= 0 (0: the default)");
        return TSG_EINVAL;
    }
    return TSG_OK;
}

size_t tsg_explore_options_size(void)
{
    return sizeof(tsg_explore_options);
}

tsg_status tsg_explore_options_set(tsg_explore_options *o, const char *name, double value,
                                   char *msg, size_t len)
{
    /* the whole-number fields and the largest value each takes */
    static const struct {
        const char *name;
        double max;
    } counts[] = { { "starts", 9007199254740992.0 }, { "seed", 9007199254740992.0 },
                   { "threads", MAX_THREADS }, { "method", TSG_METHOD_IPOPT },
                   { "max_iter", 2147483647.0 } };
    tsg_explore_options saved;
    tsg_status st;
    size_t i;
    if (!o || !name) {
        tsg_say(msg, len, "no explore options or no name given");
        return TSG_EINVAL;
    }
    for (i = 0; i < sizeof counts / sizeof counts[0]; i++)
        if (strcmp(name, counts[i].name) == 0 &&
            !(value == floor(value) && value >= 0 && value <= counts[i].max)) {
            tsg_say(msg, len, "explore option %s: expected an integer from 0 to %.17g, got %.17g",
                    name, counts[i].max, value);
            return TSG_EINVAL;
        }
    saved = *o;
    if (strcmp(name, "starts") == 0)
        o->starts = (size_t)value;
    else if (strcmp(name, "seed") == 0)
        o->seed = (uint64_t)value;
    else if (strcmp(name, "threads") == 0)
        o->threads = (int)value;
    else if (strcmp(name, "method") == 0)
        o->method = (tsg_method)value, o->method_set = 1;
    else if (strcmp(name, "max_iter") == 0)
        o->max_iter = (int)value;
    else if (strcmp(name, "tol") == 0)
        o->tol = value;
    else if (strcmp(name, "radius") == 0)
        o->radius = value;
    else if (strcmp(name, "base_radius") == 0)
        o->base_radius = value;
    else {
        tsg_say(msg, len, "explore option %.80s: no such option", name);
        return TSG_EINVAL;
    }
    st = check_options(o, msg, len);
    if (st != TSG_OK)
        *o = saved;
    return st;
}

tsg_status tsg_explore_start(const tsg_problem *p, const tsg_explore_options *o, size_t i,
                             double *q)
{
    tsg_explore_options d;
    double *q0;
    size_t nq;
    tsg_status st;
    if (!p || !q)
        return TSG_EINVAL;
    if (!o) {
        tsg_explore_options_default(&d);
        o = &d;
    }
    if (check_options(o, NULL, 0) != TSG_OK)
        return TSG_EINVAL;
    if (i >= o->starts + o->near_starts)
        return TSG_EINVAL;
    nq = TSG_QPS * tsg_model_nstruts(p->model);
    q0 = malloc(2 * nq * sizeof *q0);
    if (!q0)
        return TSG_ENOMEM;
    st = start_state(p, q0, NULL, 0);
    if (st == TSG_OK) {
        /* the load path's end only where start i needs it */
        const int need = i >= o->starts && (i - o->starts) % 2 == 1;
        const int have = need && path_end(p, q0 + nq, nq) == TSG_OK;
        draw_start(p->model, o, q0, have ? q0 + nq : NULL, tsg_model_longest(p->model), i, q);
    }
    free(q0);
    return st;
}

/* ------------------------------------------------------------- the model */

/* A copy of m through the public interface, with every TURNING load replaced
   by the dead load it gives at q0 (energy.c: the polar angle of the
   reference point plus the offset, load factor 1).  The prism is not kept:
   the copies start from explicit states. */
static tsg_status copy_model(const tsg_model *m, const double *q0, tsg_model **out)
{
    const size_t n = tsg_model_nstruts(m);
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    tsg_model *c = tsg_model_alloc(n);
    double *E = malloc(3 * n * sizeof *E), *A = malloc(3 * n * sizeof *A);
    tsg_status st = TSG_OK;
    size_t j, i;
    *out = NULL;
    if (!c || !E || !A) {
        st = TSG_ENOMEM;
        goto fail;
    }
    tsg_model_points(m, q0, E, A);
    for (j = 0; j < n && st == TSG_OK; j++) {
        const size_t a = TSG_QPS * j + TSG_Q_A, b = TSG_QPS * j + TSG_Q_B;
        st = tsg_model_set_length(c, j, tsg_model_length(m, j));
        if (st == TSG_OK && tsg_model_fixed(m, j))
            st = tsg_model_fix(c, j, tsg_model_fixed(m, j));
        if (st == TSG_OK && (isfinite(lo[a]) || isfinite(hi[a]) || isfinite(lo[b]) ||
                             isfinite(hi[b])))
            st = tsg_model_set_slot(c, j, lo[a], hi[a], lo[b], hi[b]);
    }
    for (i = 0; i < tsg_model_nties(m) && st == TSG_OK; i++)
        st = tsg_model_add_tie(c, tsg_model_tie(m, i));
    for (i = 0; i < tsg_model_nloads(m) && st == TSG_OK; i++) {
        tsg_load l = *tsg_model_load(m, i);
        if (l.kind == TSG_LOAD_TURNING) {
            const double *P = (l.reference == TSG_TOP ? A : E) + 3 * l.strut;
            double theta = atan2(P[1], P[0]) + l.offset;
            l.kind = TSG_LOAD_DEAD;
            l.force[0] = l.magnitude * cos(theta);
            l.force[1] = l.magnitude * sin(theta);
            l.force[2] = 0;
        }
        st = tsg_model_add_load(c, &l);
    }
    if (st != TSG_OK)
        goto fail;
    free(E);
    free(A);
    *out = c;
    return TSG_OK;
fail:
    free(E);
    free(A);
    tsg_model_free(c);
    return st;
}

/* An element of the symmetry group: strut j -> (k + j) mod n, or with
   refl (k - j) mod n; points mapped by M = R_z(2 pi k / n) diag(1, refl ? -1
   : 1, zflip ? -1 : 1): a rotation about z, a reflection in a vertical plane
   through z, a reflection in the floor, or their products. */
typedef struct {
    size_t k;
    int refl, zflip;
} sym_op;

/* ------------------------------------------------------------- explorer */

typedef struct {
    tsg_problem *p; /* one-step problem on a copy of the model */
    double *q;      /* the start */
    double *lv;
} worker;

/* A distinct equilibrium while merging: its first start's state. */
typedef struct {
    double *q;  /* 4n, canonical */
    double *P;  /* 6n: bases E then tops A */
    double pi;
    size_t count, first;
    int path_end; /* reached from the load path's end itself */
} entry;

struct tsg_explorer {
    tsg_explore_options o; /* resolved: threads, radius */
    const tsg_problem *src;
    tsg_model *model;      /* copy with the dead loads, for merging */
    size_t n, nq, nt, stride, nfree;
    double lmax, eref;
    double *q0;            /* the problem's start state */
    double *qL;            /* the end of its load path; NULL if not computed */
    size_t total;          /* starts: random plus near */
    double *lv;            /* the load at factor 1 */
    unsigned char *moment; /* n: strut carries a generalized moment */
    unsigned rigid;
    size_t nsym;           /* the symmetry group used (1: the identity) */
    sym_op *symk;          /* its elements (symk[0] the identity) */
    size_t nmirror;        /* of them, the reflections */
    worker *w;
    int nthreads;
    _Atomic int stop_req;
    /* merging */
    entry *ent;
    size_t nent, cap;
    size_t *order;         /* entries by increasing pi */
    size_t merged_blocks, attempted, converged;
    unsigned long long iterations;
    size_t failed[TSG_EBACKEND + 1];
    double *img;           /* nsym x 6n points of the candidate's images */
    double *cq;            /* candidate q */
    double *pw;            /* 6n points */
    tsg_explore_progress progress;
    void *user;
    double t_run0, t_merge;
};

size_t tsg_explorer_nblocks(const tsg_explorer *ex)
{
    return (ex->total + TSG_EXPLORE_BLOCK - 1) / TSG_EXPLORE_BLOCK;
}

size_t tsg_explorer_record_size(const tsg_explorer *ex)
{
    return ex->stride;
}

static size_t block_starts(const tsg_explorer *ex, size_t b)
{
    size_t first = b * TSG_EXPLORE_BLOCK;
    return ex->total - first < TSG_EXPLORE_BLOCK ? ex->total - first : TSG_EXPLORE_BLOCK;
}

size_t tsg_explorer_block_size(const tsg_explorer *ex, size_t b)
{
    return block_starts(ex, b) * ex->stride;
}

void tsg_explorer_set_progress(tsg_explorer *ex, tsg_explore_progress progress, void *user)
{
    ex->progress = progress;
    ex->user = user;
}

void tsg_explorer_stop(tsg_explorer *ex)
{
    atomic_store(&ex->stop_req, 1);
}

static int stopped(tsg_explorer *ex)
{
    return atomic_load(&ex->stop_req) || (ex->o.stop && ex->o.stop(ex->o.stop_user));
}

void tsg_explorer_free(tsg_explorer *ex)
{
    size_t i;
    int t;
    if (!ex)
        return;
    for (t = 0; t < ex->nthreads; t++) {
        tsg_problem_free(ex->w[t].p);
        free(ex->w[t].q);
        free(ex->w[t].lv);
    }
    free(ex->w);
    tsg_model_free(ex->model);
    free(ex->q0);
    free(ex->lv);
    free(ex->moment);
    free(ex->symk);
    free(ex->qL);
    for (i = 0; i < ex->nent; i++) {
        free(ex->ent[i].q);
        free(ex->ent[i].P);
    }
    free(ex->ent);
    free(ex->order);
    free(ex->img);
    free(ex->cq);
    free(ex->pw);
    free(ex);
}

/* An energy scale of the model at the full load: every tie stretched by the
   longest strut, every load through the longest strut. */
static double energy_scale(const tsg_model *m, const double *lv, double lmax)
{
    double e = 0;
    size_t i, j;
    for (i = 0; i < tsg_model_nties(m); i++)
        e += tsg_model_tie(m, i)->k * lmax * lmax;
    for (j = 0; j < tsg_model_nstruts(m); j++) {
        const double *v = lv + TSG_LV * j;
        e += lmax * (fabs(v[0]) + fabs(v[1]) + fabs(v[2])) + fabs(v[3]) + fabs(v[4]) +
             fabs(v[5]) + fabs(v[TSG_LV_MEPS]) + fabs(v[TSG_LV_MBETA]);
    }
    return e > 0 ? e : 1;
}

static int close_rel(double x, double y, double scale)
{
    return fabs(x - y) <= SYM_REL * scale;
}

static size_t sym_strut(const sym_op *g, size_t j, size_t n)
{
    return g->refl ? (g->k + n - j % n) % n : (j + g->k) % n;
}

static void sym_point(const sym_op *g, size_t n, const double *p, double *o)
{
    const double th = 2 * M_PI * (double)g->k / (double)n, c = cos(th), s = sin(th);
    const double y = g->refl ? -p[1] : p[1];
    o[0] = c * p[0] - s * y;
    o[1] = s * p[0] + c * y;
    o[2] = g->zflip ? -p[2] : p[2];
}

/* Is the model invariant under g?  Lengths, ties (stiffness, free length,
   kind), fixed coordinates (a and b together, at mapped positions; no fixed
   angle), no slots, no generalized moment, forces mapped. */
static int symmetric_under(const tsg_explorer *ex, const sym_op *g)
{
    const tsg_model *m = ex->model;
    const size_t n = ex->n, nt = ex->nt;
    const double *lo = tsg_model_lower(m), *hi = tsg_model_upper(m);
    double fscale = 0;
    size_t j, i, l;
    for (j = 0; j < n; j++) {
        const double *v = ex->lv + TSG_LV * j;
        fscale = fmax(fscale, fmax(fabs(v[0]) + fabs(v[1]) + fabs(v[2]),
                                   (fabs(v[3]) + fabs(v[4]) + fabs(v[5])) / ex->lmax));
    }
    for (i = 0; i < 2 * TSG_QPS * n; i++)
        if (isfinite(i < TSG_QPS * n ? lo[i] : hi[i - TSG_QPS * n]))
            return 0;
    for (j = 0; j < n; j++) {
        const size_t jj = sym_strut(g, j, n);
        const unsigned f = tsg_model_fixed(m, j);
        const double *v = ex->lv + TSG_LV * j, *w = ex->lv + TSG_LV * jj;
        const double *a = ex->q0 + TSG_QPS * j, *b = ex->q0 + TSG_QPS * jj;
        double pa[3] = { a[TSG_Q_A], a[TSG_Q_B], 0 }, pm[3];
        if (!close_rel(tsg_model_length(m, j), tsg_model_length(m, jj), ex->lmax))
            return 0;
        if (f != tsg_model_fixed(m, jj) || (f != 0 && f != (TSG_FIX_A | TSG_FIX_B)))
            return 0;
        sym_point(g, n, pa, pm);
        if (f && (!close_rel(pm[0], b[TSG_Q_A], ex->lmax) ||
                  !close_rel(pm[1], b[TSG_Q_B], ex->lmax)))
            return 0;
        if (ex->moment[j])
            return 0;
        for (i = 0; i < 2; i++) {
            const double *F = v + 3 * i, *G = w + 3 * i, sc = i ? ex->lmax : 1;
            double MF[3];
            sym_point(g, n, F, MF);
            if (!close_rel(MF[0], G[0], fscale * sc) || !close_rel(MF[1], G[1], fscale * sc) ||
                !close_rel(MF[2], G[2], fscale * sc))
                return 0;
        }
    }
    for (i = 0; i < nt; i++) {
        const tsg_tie *t = tsg_model_tie(m, i);
        const size_t s1 = sym_strut(g, t->strut1, n), s2 = sym_strut(g, t->strut2, n);
        int found = 0;
        for (l = 0; l < nt && !found; l++) {
            const tsg_tie *u = tsg_model_tie(m, l);
            int same = u->strut1 == s1 && u->end1 == t->end1 && u->strut2 == s2 &&
                       u->end2 == t->end2;
            int swapped = u->strut1 == s2 && u->end1 == t->end2 && u->strut2 == s1 &&
                          u->end2 == t->end1;
            found = (same || swapped) && u->kind == t->kind && close_rel(u->k, t->k, t->k) &&
                    close_rel(u->free_length, t->free_length, ex->lmax);
        }
        if (!found)
            return 0;
    }
    return 1;
}

static tsg_status make_worker(tsg_explorer *ex, const tsg_problem *src, worker *w)
{
    tsg_model *m;
    tsg_options *po;
    tsg_status st = copy_model(src->model, ex->q0, &m);
    if (st != TSG_OK)
        return st;
    w->p = tsg_problem_alloc(m); /* takes m, frees it on failure */
    w->q = malloc(ex->nq * sizeof *w->q);
    w->lv = malloc(TSG_LV * ex->n * sizeof *w->lv);
    if (!w->p || !w->q || !w->lv)
        return TSG_ENOMEM;
    po = tsg_problem_options(w->p);
    *po = src->options;
    if (ex->o.method_set)
        po->method = ex->o.method;
    if (ex->o.max_iter > 0)
        po->max_iter = ex->o.max_iter;
    /* the class, the wrench balance and the contacts of each distinct
       equilibrium are computed once, when it is verified
       (tsg_explorer_finish), not for every start: a start computes only the
       core (the residual that says it converged), and a minimiser's start
       no comparison with Newton (TSG_OUTPUT_COMPARISON) */
    po->output = 0;
    /* fresh Newton steps only: a start far from any equilibrium gains
       nothing from chord steps (docs/solver.md), and near one they would
       spend the iteration limit sooner and change which starts converge
       (docs/explore.md) */
    po->newton_reuse = 0;
    tsg_problem_set_steps(w->p, 1);
    return tsg_problem_start_q(w->p, ex->q0);
}

tsg_status tsg_explorer_alloc(const tsg_problem *p, const tsg_explore_options *opt,
                              tsg_explorer **out, char *msg, size_t msglen)
{
    tsg_explorer *ex;
    tsg_explore_options d;
    tsg_status st;
    tsg_options defaults;
    size_t j;
    int t;

    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    if (!p) {
        tsg_say(msg, msglen, "no problem given");
        return TSG_EINVAL;
    }
    if (!opt) {
        tsg_explore_options_default(&d);
        opt = &d;
    }
    st = check_options(opt, msg, msglen);
    if (st == TSG_OK)
        st = tsg_driver_check(p, msg, msglen);
    if (st != TSG_OK)
        return st;
    tsg_options_default(&defaults);
    ex = calloc(1, sizeof *ex);
    if (!ex)
        goto oom;
    ex->o = *opt;
    ex->src = p;
    ex->n = tsg_model_nstruts(p->model);
    ex->nq = TSG_QPS * ex->n;
    ex->nt = tsg_model_nties(p->model);
    ex->nfree = tsg_model_nfree(p->model);
    ex->stride = REC_Q + ex->nq;
    ex->lmax = tsg_model_longest(p->model);
    if (ex->o.radius == 0) /* the file's solver.contact_radius, or its default */
        ex->o.radius = (p->options.contact_radius > 0 ? p->options.contact_radius
                                                      : defaults.contact_radius) *
                       ex->lmax;
    if (ex->o.threads == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        ex->o.threads = c < 1 ? 1 : c > MAX_THREADS ? MAX_THREADS : (int)c;
    }
    atomic_init(&ex->stop_req, 0);
    ex->q0 = malloc(ex->nq * sizeof *ex->q0);
    ex->lv = malloc(TSG_LV * ex->n * sizeof *ex->lv);
    ex->moment = calloc(ex->n, 1);
    ex->cq = malloc(ex->nq * sizeof *ex->cq);
    ex->pw = malloc(6 * ex->n * sizeof *ex->pw);
    if (!ex->q0 || !ex->lv || !ex->moment || !ex->cq || !ex->pw)
        goto oom;
    st = start_state(p, ex->q0, msg, msglen);
    if (st != TSG_OK) {
        tsg_explorer_free(ex);
        return st;
    }
    ex->total = ex->o.starts + ex->o.near_starts;
    if (ex->o.near_starts >= 2) {
        /* the load path's end, for the starts near it (none converged: the
           start state stands in) */
        ex->qL = malloc(ex->nq * sizeof *ex->qL);
        if (!ex->qL)
            goto oom;
        if (path_end(p, ex->qL, ex->nq) != TSG_OK) {
            free(ex->qL);
            ex->qL = NULL;
        }
    }
    st = copy_model(p->model, ex->q0, &ex->model);
    if (st == TSG_OK)
        st = tsg_model_load_vector(ex->model, 1.0, ex->q0, ex->lv);
    if (st != TSG_OK) {
        tsg_explorer_free(ex);
        tsg_say(msg, msglen, "%s", tsg_strerror(st));
        return st;
    }
    ex->rigid = tsg_rigid_modes(ex->model, ex->lv, p->options.sym_tol);
    {
        double big = 0;
        size_t k;
        for (k = 0; k < TSG_LV * ex->n; k++)
            big = fmax(big, fabs(ex->lv[k]));
        for (j = 0; j < ex->n; j++)
            ex->moment[j] =
                fabs(ex->lv[TSG_LV * j + TSG_LV_MEPS]) > p->options.sym_tol * big ||
                fabs(ex->lv[TSG_LV * j + TSG_LV_MBETA]) > p->options.sym_tol * big;
    }
    ex->eref = energy_scale(ex->model, ex->lv, ex->lmax);
    ex->symk = malloc(4 * ex->n * sizeof *ex->symk);
    if (!ex->symk)
        goto oom;
    ex->symk[0] = (sym_op){ 0, 0, 0 };
    ex->nsym = 1;
    if (ex->o.symmetry != TSG_SYMMETRY_NONE) {
        /* the rotations; with TSG_SYMMETRY_MIRROR also the reflections and
           the products with the floor's reflection */
        const int mirror = ex->o.symmetry == TSG_SYMMETRY_MIRROR;
        int refl, zflip;
        for (zflip = 0; zflip <= mirror; zflip++)
            for (refl = 0; refl <= mirror; refl++)
                for (j = 0; j < ex->n; j++) {
                    const sym_op g = { j, refl, zflip };
                    if ((j || refl || zflip) && symmetric_under(ex, &g)) {
                        ex->symk[ex->nsym++] = g;
                        ex->nmirror += (size_t)((refl + zflip) % 2);
                    }
                }
    }
    ex->img = malloc(ex->nsym * 6 * ex->n * sizeof *ex->img);
    ex->w = calloc((size_t)ex->o.threads, sizeof *ex->w);
    if (!ex->img || !ex->w)
        goto oom;
    ex->nthreads = ex->o.threads;
    for (t = 0; t < ex->nthreads; t++) {
        st = make_worker(ex, p, &ex->w[t]);
        if (st != TSG_OK) {
            tsg_explorer_free(ex);
            tsg_say(msg, msglen, "%s", tsg_strerror(st));
            return st;
        }
    }
    /* one solve from the start state finds what tsg_solve() rejects (a
       method built out, constraints Newton cannot enforce) before any work */
    {
        tsg_result *r = NULL;
        char m2[256] = "";
        st = tsg_solve(ex->w[0].p, &r, m2, sizeof m2);
        if (r) {
            tsg_result_free(r);
        } else if (st != TSG_ENOCONV && st != TSG_ESINGULAR && st != TSG_EDOMAIN) {
            tsg_say(msg, msglen, "%s", m2[0] ? m2 : tsg_strerror(st));
            tsg_explorer_free(ex);
            return st;
        }
    }
    *out = ex;
    return TSG_OK;
oom:
    tsg_explorer_free(ex);
    tsg_say(msg, msglen, "out of memory");
    return TSG_ENOMEM;
}

/* Angles to (-pi, pi]; for a strut with no generalized moment and no fixed
   angle, the twin (eps + pi, pi - beta) of the same strut direction is taken
   when cos beta < 0, so that such a strut is stored in the thesis' chart
   cos beta >= 0.  (With a generalized moment the twin is a different
   load: M_beta acts along (0, cos eps, sin eps), which the twin reverses.) */
static double wrap(double x)
{
    double r = remainder(x, 2 * M_PI);
    return r <= -M_PI ? r + 2 * M_PI : r;
}

static void canonical(const tsg_explorer *ex, double *q)
{
    size_t j;
    for (j = 0; j < ex->n; j++) {
        double *e = q + TSG_QPS * j + TSG_Q_EPS, *b = q + TSG_QPS * j + TSG_Q_BETA;
        const unsigned f = tsg_model_fixed(ex->model, j);
        if (!(f & TSG_FIX_EPS))
            *e = wrap(*e);
        if (!(f & TSG_FIX_BETA))
            *b = wrap(*b);
        if (!ex->moment[j] && !(f & (TSG_FIX_EPS | TSG_FIX_BETA)) && cos(*b) < 0) {
            *e = wrap(*e + M_PI);
            *b = wrap(M_PI - *b);
        }
    }
}

/* Solves start i with worker w into record rec.  Returns TSG_ENOMEM or
   TSG_OK. */
static tsg_status solve_start(tsg_explorer *ex, worker *w, size_t i, double *rec)
{
    tsg_result *r = NULL;
    tsg_status st;
    memset(rec, 0, ex->stride * sizeof *rec);
    draw_start(ex->model, &ex->o, ex->q0, ex->qL, ex->lmax, i, w->q);
    st = tsg_problem_start_q(w->p, w->q);
    if (st == TSG_OK)
        st = tsg_solve(w->p, &r, NULL, 0);
    if (st == TSG_ENOMEM)
        return st;
    if (!r) {
        rec[REC_OUTCOME] = st == TSG_OK ? TSG_EINVAL : st;
        return TSG_OK;
    }
    {
        const tsg_step *s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        rec[REC_ITER] = s->iterations;
        if (tsg_result_status(r) == TSG_OK && tsg_result_nsteps(r) == 2 && s->converged) {
            double *q = rec + REC_Q;
            memcpy(q, s->q, ex->nq * sizeof *q);
            canonical(ex, q);
            if (tsg_energy(tsg_problem_model_const(w->p), ex->lv, q, &rec[REC_PI], NULL, NULL) ==
                    TSG_OK &&
                isfinite(rec[REC_PI]))
                rec[REC_OUTCOME] = 0;
            else
                rec[REC_OUTCOME] = TSG_EDOMAIN;
        } else {
            st = s->status != TSG_OK ? s->status : TSG_ENOCONV;
            rec[REC_OUTCOME] = st;
        }
    }
    tsg_result_free(r);
    return TSG_OK;
}

/* ------------------------------------------------------------ the run */

typedef struct {
    tsg_explorer *ex;
    size_t first, stride, nmine; /* my blocks: first + k stride, k < nmine */
    size_t total;                /* starts in my blocks */
    size_t ring;
    double **buf;
    size_t *done;                /* per ring slot: records written */
    size_t next;                 /* next of my starts to hand out (0..total) */
    size_t released;             /* my blocks consumed */
    size_t inflight;             /* chunks being solved */
    tsg_status err;
    pthread_mutex_t mu;
    pthread_cond_t cv;
} run_state;

typedef struct {
    run_state *rs;
    worker *w;
} thread_arg;

/* My start number u (0..total) -> (my block ordinal, offset). */
static void locate(const run_state *rs, size_t u, size_t *k, size_t *off)
{
    (void)rs;
    *k = u / TSG_EXPLORE_BLOCK;
    *off = u % TSG_EXPLORE_BLOCK;
}

static size_t my_block_starts(const run_state *rs, size_t k)
{
    return block_starts(rs->ex, rs->first + k * rs->stride);
}

static void *work(void *arg)
{
    thread_arg *ta = arg;
    run_state *rs = ta->rs;
    tsg_explorer *ex = rs->ex;
    pthread_mutex_lock(&rs->mu);
    for (;;) {
        size_t k, off, nb, cnt, c, slot;
        tsg_status st = TSG_OK;
        if (rs->err != TSG_OK || rs->next >= rs->total || stopped(ex))
            break;
        locate(rs, rs->next, &k, &off);
        if (k >= rs->released + rs->ring) {
            pthread_cond_wait(&rs->cv, &rs->mu);
            continue;
        }
        nb = my_block_starts(rs, k);
        cnt = nb - off < CHUNK ? nb - off : CHUNK;
        /* only the last of my blocks can be short, so my start u is at
           (u / BLOCK, u % BLOCK) */
        rs->next += cnt;
        rs->inflight++;
        slot = k % rs->ring;
        pthread_mutex_unlock(&rs->mu);
        for (c = 0; c < cnt; c++) {
            size_t start = (rs->first + k * rs->stride) * TSG_EXPLORE_BLOCK + off + c;
            double *rec = rs->buf[slot] + (off + c) * ex->stride;
            if (st == TSG_OK && !stopped(ex))
                st = solve_start(ex, ta->w, start, rec);
            else
                rec[REC_OUTCOME] = OUTCOME_SKIPPED; /* the rest is not read */
        }
        pthread_mutex_lock(&rs->mu);
        if (st != TSG_OK && rs->err == TSG_OK)
            rs->err = st;
        rs->done[slot] += cnt;
        rs->inflight--;
        pthread_cond_broadcast(&rs->cv);
    }
    pthread_mutex_unlock(&rs->mu);
    return NULL;
}

/* Waits (rs->mu held) until block k of mine is complete, or, once stopped,
   until no chunk is in flight; then marks its starts nobody took as not
   attempted.  Returns 0 if the block has none taken (stopped before it). */
static int wait_block(run_state *rs, size_t k)
{
    const size_t slot = k % rs->ring, nb = my_block_starts(rs, k), u0 = k * TSG_EXPLORE_BLOCK;
    size_t off;
    while (rs->done[slot] < nb && rs->err == TSG_OK) {
        struct timespec until;
        if (stopped(rs->ex) && rs->inflight == 0)
            break;
        /* the stop function may read a flag that a signal handler sets,
           which wakes nobody: look again every 50 ms */
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += 50000000L;
        if (until.tv_nsec >= 1000000000L)
            until.tv_sec++, until.tv_nsec -= 1000000000L;
        pthread_cond_timedwait(&rs->cv, &rs->mu, &until);
    }
    if (rs->err != TSG_OK || rs->done[slot] == nb)
        return 1;
    if (rs->next <= u0)
        return 0;
    for (off = rs->next - u0; off < nb; off++)
        rs->buf[slot][off * rs->ex->stride + REC_OUTCOME] = OUTCOME_SKIPPED;
    rs->done[slot] = nb;
    return 1;
}

tsg_status tsg_explorer_run(tsg_explorer *ex, size_t first, size_t stride,
                            tsg_explorer_consume consume, void *user)
{
    const size_t nblocks = tsg_explorer_nblocks(ex);
    run_state rs;
    thread_arg *ta = NULL;
    pthread_t *th = NULL;
    int t, started = 0;
    size_t k, s;
    tsg_status st = TSG_OK;

    if (stride < 1)
        return TSG_EINVAL;
    memset(&rs, 0, sizeof rs);
    rs.ex = ex;
    rs.first = first;
    rs.stride = stride;
    rs.nmine = first < nblocks ? (nblocks - first + stride - 1) / stride : 0;
    if (rs.nmine == 0)
        return TSG_OK;
    /* my starts, counted as full blocks but the last */
    rs.total = (rs.nmine - 1) * TSG_EXPLORE_BLOCK + my_block_starts(&rs, rs.nmine - 1);
    rs.ring = 2 * (size_t)ex->nthreads + 2;
    rs.buf = calloc(rs.ring, sizeof *rs.buf);
    rs.done = calloc(rs.ring, sizeof *rs.done);
    ta = calloc((size_t)ex->nthreads, sizeof *ta);
    th = calloc((size_t)ex->nthreads, sizeof *th);
    if (!rs.buf || !rs.done || !ta || !th) {
        st = TSG_ENOMEM;
        goto out;
    }
    for (s = 0; s < rs.ring; s++)
        if (!(rs.buf[s] = calloc(TSG_EXPLORE_BLOCK * ex->stride, sizeof **rs.buf))) {
            st = TSG_ENOMEM;
            goto out;
        }
    pthread_mutex_init(&rs.mu, NULL);
    pthread_cond_init(&rs.cv, NULL);
    ex->t_run0 = tsg_seconds();
    for (t = 0; t < ex->nthreads; t++) {
        ta[t].rs = &rs;
        ta[t].w = &ex->w[t];
        if (pthread_create(&th[t], NULL, work, &ta[t]) != 0)
            break;
        started++;
    }
    if (started == 0)
        st = TSG_ENOMEM;
    for (k = 0; k < rs.nmine && st == TSG_OK; k++) {
        const size_t slot = k % rs.ring;
        int any;
        pthread_mutex_lock(&rs.mu);
        any = wait_block(&rs, k);
        st = rs.err;
        pthread_mutex_unlock(&rs.mu);
        if (st != TSG_OK || !any)
            break; /* stopped: the blocks from here on were not started */
        st = consume(ex, first + k * stride, rs.buf[slot], user);
        pthread_mutex_lock(&rs.mu);
        if (st != TSG_OK && rs.err == TSG_OK)
            rs.err = st;
        rs.done[slot] = 0;
        rs.released++;
        pthread_cond_broadcast(&rs.cv);
        pthread_mutex_unlock(&rs.mu);
    }
    for (t = 0; t < started; t++)
        pthread_join(th[t], NULL);
    pthread_mutex_destroy(&rs.mu);
    pthread_cond_destroy(&rs.cv);
out:
    if (rs.buf)
        for (s = 0; s < rs.ring; s++)
            free(rs.buf[s]);
    free(rs.buf);
    free(rs.done);
    free(ta);
    free(th);
    return st;
}

/* ------------------------------------------------------------ merging */

/* Bases and tops of q into P (6n: E then A). */
static void points(const tsg_explorer *ex, const double *q, double *P)
{
    tsg_model_points(ex->model, q, P, P + 3 * ex->n);
}

/* Distance of the candidate (points X, coordinates qx; qx may be NULL when
   no strut carries a moment) from entry y: the largest difference of a base
   or top coordinate over the longest strut after the best planar rigid motion
   of the candidate onto y (for the rigid modes there are), and of the angles
   of the struts that carry a generalized moment. */
static double distance(const tsg_explorer *ex, const double *X, const double *qx,
                       const entry *y)
{
    const size_t np = 2 * ex->n;
    const double *Y = y->P;
    double c = 1, s = 0, tx = 0, ty = 0, cx = 0, cy = 0, d = 0;
    size_t i, j;
    if (ex->rigid & 4u) {
        /* Procrustes in the plane (as tests/test_thesis.c planar_fit) */
        double rx = 0, ry = 0, sxx = 0, sxy = 0, th;
        for (i = 0; i < np; i++)
            cx += X[3 * i], cy += X[3 * i + 1], rx += Y[3 * i], ry += Y[3 * i + 1];
        cx /= (double)np, cy /= (double)np, rx /= (double)np, ry /= (double)np;
        for (i = 0; i < np; i++) {
            double x = X[3 * i] - cx, yy = X[3 * i + 1] - cy;
            double XX = Y[3 * i] - rx, YY = Y[3 * i + 1] - ry;
            sxx += x * XX + yy * YY;
            sxy += x * YY - yy * XX;
        }
        th = atan2(sxy, sxx);
        c = cos(th), s = sin(th), tx = rx, ty = ry;
    } else if (ex->rigid & 3u) {
        for (i = 0; i < np; i++) {
            if (ex->rigid & 1u)
                tx += Y[3 * i] - X[3 * i];
            if (ex->rigid & 2u)
                ty += Y[3 * i + 1] - X[3 * i + 1];
        }
        tx /= (double)np, ty /= (double)np;
    }
    for (i = 0; i < np; i++) {
        double x = X[3 * i] - cx, yy = X[3 * i + 1] - cy;
        d = fmax(d, fabs(c * x - s * yy + tx - Y[3 * i]));
        d = fmax(d, fabs(s * x + c * yy + ty - Y[3 * i + 1]));
        d = fmax(d, fabs(X[3 * i + 2] - Y[3 * i + 2]));
    }
    d /= ex->lmax;
    if (qx)
        for (j = 0; j < ex->n; j++)
            if (ex->moment[j]) {
                d = fmax(d, fabs(wrap(qx[TSG_QPS * j + TSG_Q_EPS] - y->q[TSG_QPS * j + TSG_Q_EPS])));
                d = fmax(d, fabs(wrap(qx[TSG_QPS * j + TSG_Q_BETA] -
                                      y->q[TSG_QPS * j + TSG_Q_BETA])));
            }
    return d;
}

/* The images of the candidate's points under the symmetry group: image g
   is strut j's point moved to strut sym_strut(g, j) and mapped by g. */
static void images(tsg_explorer *ex)
{
    const size_t n = ex->n;
    size_t g, j, e;
    for (g = 1; g < ex->nsym; g++) {
        double *I = ex->img + g * 6 * n;
        for (e = 0; e < 2; e++)
            for (j = 0; j < n; j++)
                sym_point(&ex->symk[g], n, ex->img + 3 * (e * n + j),
                          I + 3 * (e * n + sym_strut(&ex->symk[g], j, n)));
    }
}

/* First index in order[] with pi >= x. */
static size_t lower_bound(const tsg_explorer *ex, double x)
{
    size_t lo = 0, hi = ex->nent;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (ex->ent[ex->order[mid]].pi < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static tsg_status merge_one(tsg_explorer *ex, size_t start, const double *rec)
{
    const double pi = rec[REC_PI];
    const double *q = rec + REC_Q;
    double best = HUGE_VAL, win;
    size_t k, g, pos, hit = 0;
    points(ex, q, ex->img);
    images(ex);
    for (k = lower_bound(ex, pi - PI_WINDOW * (2 * fabs(pi) + ex->eref)); k < ex->nent; k++) {
        const entry *y = &ex->ent[ex->order[k]];
        win = PI_WINDOW * (fabs(pi) + fabs(y->pi) + ex->eref);
        if (y->pi > pi + win)
            break;
        if (fabs(y->pi - pi) > win)
            continue;
        for (g = 0; g < ex->nsym; g++) {
            double d = distance(ex, ex->img + g * 6 * ex->n, g == 0 ? q : NULL, y);
            /* the closest; between equally close ones the first found */
            if (d < best || (d == best && ex->order[k] < hit)) {
                best = d;
                hit = ex->order[k];
            }
        }
    }
    /* the start that is the load path's end itself marks its entry */
    const int from_end = ex->qL && start == ex->o.starts + 1;
    if (best <= ex->o.tol) {
        ex->ent[hit].count++;
        ex->ent[hit].path_end |= from_end;
        return TSG_OK;
    }
    if (ex->nent == ex->cap) {
        size_t nc = ex->cap ? 2 * ex->cap : 16;
        entry *ne = realloc(ex->ent, nc * sizeof *ne);
        size_t *no;
        if (!ne)
            return TSG_ENOMEM;
        ex->ent = ne;
        no = realloc(ex->order, nc * sizeof *no);
        if (!no)
            return TSG_ENOMEM;
        ex->order = no;
        ex->cap = nc;
    }
    {
        entry *e = &ex->ent[ex->nent];
        e->q = malloc(ex->nq * sizeof *e->q);
        e->P = malloc(6 * ex->n * sizeof *e->P);
        if (!e->q || !e->P) {
            free(e->q);
            free(e->P);
            return TSG_ENOMEM;
        }
        memcpy(e->q, q, ex->nq * sizeof *e->q);
        memcpy(e->P, ex->img, 6 * ex->n * sizeof *e->P);
        e->pi = pi;
        e->count = 1;
        e->first = start;
        e->path_end = from_end;
    }
    pos = lower_bound(ex, pi);
    memmove(ex->order + pos + 1, ex->order + pos, (ex->nent - pos) * sizeof *ex->order);
    ex->order[pos] = ex->nent;
    ex->nent++;
    return TSG_OK;
}

tsg_status tsg_explorer_merge(tsg_explorer *ex, size_t b, const double *rec)
{
    const size_t nb = block_starts(ex, b);
    double t0 = tsg_seconds();
    size_t i;
    /* blocks may be left out (never started after a stop), not repeated */
    if (b < ex->merged_blocks)
        return TSG_EINVAL;
    for (i = 0; i < nb; i++) {
        const double *r = rec + i * ex->stride;
        const double out = r[REC_OUTCOME];
        if (out == OUTCOME_SKIPPED)
            continue;
        ex->attempted++;
        ex->iterations += (unsigned long long)r[REC_ITER];
        if (out == 0) {
            tsg_status st;
            ex->converged++;
            st = merge_one(ex, b * TSG_EXPLORE_BLOCK + i, r);
            if (st != TSG_OK)
                return st;
        } else {
            int code = (int)out;
            if (code < 0 || code > TSG_EBACKEND)
                code = TSG_EINVAL;
            ex->failed[code]++;
        }
    }
    ex->merged_blocks = b + 1;
    ex->t_merge += tsg_seconds() - t0;
    if (ex->progress &&
        ex->progress(ex->merged_blocks == tsg_explorer_nblocks(ex) ? ex->total
                                                                   : ex->merged_blocks *
                                                                         TSG_EXPLORE_BLOCK,
                     ex->total, ex->nent, ex->user))
        tsg_explorer_stop(ex);
    return TSG_OK;
}

/* ------------------------------------------------------------ catalogue */

struct tsg_catalogue {
    tsg_model *model;
    size_t count;
    size_t dropped; /* entries left out by valid_only */
    tsg_equilibrium *eq;
    double **data; /* per entry, the arrays of eq[k] */
    tsg_catalogue_info info;
    double t_solve, t_merge, t_verify;
};

void tsg_catalogue_free(tsg_catalogue *c)
{
    size_t k;
    if (!c)
        return;
    if (c->data)
        for (k = 0; k < c->count; k++)
            free(c->data[k]);
    free(c->data);
    free(c->eq);
    tsg_model_free(c->model);
    free(c);
}

size_t tsg_catalogue_count(const tsg_catalogue *c) { return c ? c->count : 0; }

const tsg_equilibrium *tsg_catalogue_entry(const tsg_catalogue *c, size_t k)
{
    return c && k < c->count ? &c->eq[k] : NULL;
}

void tsg_catalogue_info_get(const tsg_catalogue *c, tsg_catalogue_info *info)
{
    *info = c->info;
}

const tsg_model *tsg_catalogue_model(const tsg_catalogue *c) { return c->model; }

void tsg_catalogue_timing(const tsg_catalogue *c, double *solve, double *merge, double *verify)
{
    if (solve)
        *solve = c->t_solve;
    if (merge)
        *merge = c->t_merge;
    if (verify)
        *verify = c->t_verify;
}

static int by_pi(const void *a, const void *b)
{
    const tsg_equilibrium *x = a, *y = b;
    if (x->pi < y->pi)
        return -1;
    if (x->pi > y->pi)
        return 1;
    return (x->first_start > y->first_start) - (x->first_start < y->first_start);
}

/* Verifies entry e with a one-step solve from its state (stability on) and
   fills *eq, whose arrays live in data. */
static tsg_status verify_entry(tsg_explorer *ex, const entry *e, tsg_equilibrium *eq,
                               double *data)
{
    const size_t n = ex->n, nq = ex->nq, nt = ex->nt;
    tsg_problem *p = ex->w[0].p;
    tsg_options *po = tsg_problem_options(p);
    double *q = data, *E = q + nq, *A = E + 3 * n, *tl = A + 3 * n, *tt = tl + nt;
    double *eig = tt + nt, *sq = eig + nq;
    tsg_result *r = NULL;
    const tsg_step *s;
    tsg_status st;
    size_t i, j;
    memset(eq, 0, sizeof *eq);
    eq->q = q, eq->E = E, eq->A = A, eq->tie_length = tl, eq->tie_tension = tt;
    eq->eig = eig, eq->start_q = sq;
    eq->starts = e->count;
    eq->first_start = e->first;
    draw_start(ex->model, &ex->o, ex->q0, ex->qL, ex->lmax, e->first, sq);
    eq->path_end = e->path_end;
    memcpy(q, e->q, nq * sizeof *q);
    eq->pi = e->pi;
    eq->stab_class = TSG_STAB_UNKNOWN;
    eq->residual_max = eq->residual_scale = eq->newton3_max = NAN;
    po->output = TSG_OUTPUT_ALL & ~(unsigned)TSG_OUTPUT_COMPARISON; /* not catalogued */
    st = tsg_problem_start_q(p, q);
    if (st == TSG_OK)
        st = tsg_solve(p, &r, NULL, 0);
    po->output = 0;
    if (st == TSG_ENOMEM)
        return st;
    if (r) {
        s = tsg_result_step(r, tsg_result_nsteps(r) - 1);
        memcpy(ex->cq, s->q, nq * sizeof *ex->cq);
        canonical(ex, ex->cq);
        points(ex, ex->cq, ex->pw);
        eq->verified = tsg_result_status(r) == TSG_OK && tsg_result_nsteps(r) == 2 &&
                       s->converged && distance(ex, ex->pw, ex->cq, e) <= ex->o.tol;
        if (eq->verified) {
            memcpy(q, ex->cq, nq * sizeof *q);
            tsg_energy(ex->model, ex->lv, q, &eq->pi, NULL, NULL);
        }
        eq->residual_max = s->residual_max;
        eq->residual_scale = s->residual_scale;
        eq->newton3_max = s->newton3_max;
        eq->stab_class = s->stab_class;
        eq->stab_index = s->stab_index;
        eq->neig = s->neig;
        if (s->eig)
            memcpy(eig, s->eig, s->neig * sizeof *eig);
        tsg_result_free(r);
    }
    tsg_model_points(ex->model, q, E, A);
    tsg_model_tie_lengths(ex->model, q, tl);
    eq->min_tension = INFINITY;
    for (i = 0; i < nt; i++) {
        tt[i] = tsg_tie_tension(tsg_model_tie(ex->model, i), tl[i]);
        if (tt[i] < eq->min_tension) {
            eq->min_tension = tt[i];
            eq->min_tension_tie = i;
        }
    }
    eq->taut = !(eq->min_tension <= 0);
    eq->min_top_z = INFINITY;
    for (j = 0; j < n; j++)
        if (A[3 * j + 2] < eq->min_top_z) {
            eq->min_top_z = A[3 * j + 2];
            eq->lowest_strut = j;
        }
    eq->above_ground = eq->min_top_z >= 0;
    st = tsg_contact_check(ex->model, q, ex->o.radius, &eq->contact);
    if (st != TSG_OK)
        return st;
    eq->valid = eq->taut && eq->above_ground && !eq->contact.touching;
    return TSG_OK;
}

tsg_status tsg_explorer_finish(tsg_explorer *ex, tsg_catalogue **out, char *msg,
                               size_t msglen)
{
    tsg_catalogue *c = calloc(1, sizeof *c);
    const size_t per = ex->nq + 6 * ex->n + 2 * ex->nt + ex->nq + ex->nq;
    double t0 = tsg_seconds();
    tsg_status st = TSG_OK;
    size_t k;
    *out = NULL;
    if (!c)
        goto oom;
    c->t_solve = ex->t_run0 > 0 ? t0 - ex->t_run0 : 0;
    c->t_merge = ex->t_merge;
    c->eq = calloc(ex->nent ? ex->nent : 1, sizeof *c->eq);
    c->data = calloc(ex->nent ? ex->nent : 1, sizeof *c->data);
    if (!c->eq || !c->data)
        goto oom;
    st = copy_model(ex->model, ex->q0, &c->model);
    if (st != TSG_OK)
        goto fail;
    for (k = 0; k < ex->nent; k++) {
        c->data[k] = malloc(per * sizeof **c->data);
        if (!c->data[k])
            goto oom;
        c->count = k + 1;
        st = verify_entry(ex, &ex->ent[k], &c->eq[k], c->data[k]);
        if (st != TSG_OK)
            goto fail;
    }
    /* valid_only: the entries that are not valid tensegrities go */
    if (ex->o.valid_only) {
        size_t kept = 0;
        for (k = 0; k < c->count; k++) {
            if (c->eq[k].valid) {
                c->eq[kept] = c->eq[k];
                c->data[kept++] = c->data[k];
            } else {
                free(c->data[k]);
                c->dropped++;
            }
        }
        c->count = kept;
    }
    /* sort the entries and their data together */
    {
        struct pair {
            tsg_equilibrium eq;
            double *data;
        } *pr = malloc((c->count ? c->count : 1) * sizeof *pr);
        if (!pr)
            goto oom;
        for (k = 0; k < c->count; k++)
            pr[k].eq = c->eq[k], pr[k].data = c->data[k];
        qsort(pr, c->count, sizeof *pr, by_pi); /* eq is the first member */
        for (k = 0; k < c->count; k++)
            c->eq[k] = pr[k].eq, c->data[k] = pr[k].data;
        free(pr);
    }
    c->info.starts = ex->total;
    c->info.dropped_invalid = c->dropped;
    c->info.path_end_found = ex->qL != NULL;
    c->info.attempted = ex->attempted;
    c->info.converged = ex->converged;
    memcpy(c->info.failed, ex->failed, sizeof ex->failed);
    c->info.interrupted = ex->attempted < ex->total;
    c->info.iterations = ex->iterations;
    c->info.seed = ex->o.seed;
    c->info.method = tsg_problem_options_const(ex->w[0].p)->method;
    c->info.rigid_mask = ex->rigid;
    c->info.symmetry_order = ex->nsym;
    c->info.symmetry_requested = ex->o.symmetry != TSG_SYMMETRY_NONE;
    c->info.mirror_order = ex->nmirror;
    c->info.tol = ex->o.tol;
    c->info.radius = ex->o.radius;
    c->info.lmax = ex->lmax;
    c->info.options = ex->o;
    c->info.options.stop = NULL;
    c->info.options.stop_user = NULL;
    c->t_verify = tsg_seconds() - t0;
    *out = c;
    return TSG_OK;
oom:
    st = TSG_ENOMEM;
fail:
    tsg_say(msg, msglen, "%s", tsg_strerror(st));
    tsg_catalogue_free(c);
    return st;
}

/* ------------------------------------------------------------ one process */

static tsg_status merge_consumer(tsg_explorer *ex, size_t block, const double *rec, void *user)
{
    (void)user;
    return tsg_explorer_merge(ex, block, rec);
}

tsg_status tsg_explore(const tsg_problem *p, const tsg_explore_options *o,
                       tsg_explore_progress progress, void *user, tsg_catalogue **out,
                       char *msg, size_t msglen)
{
    tsg_explorer *ex = NULL;
    tsg_status st;
    if (!out)
        return TSG_EINVAL;
    *out = NULL;
    st = tsg_explorer_alloc(p, o, &ex, msg, msglen);
    if (st != TSG_OK)
        return st;
    tsg_explorer_set_progress(ex, progress, user);
    st = tsg_explorer_run(ex, 0, 1, merge_consumer, NULL);
    if (st != TSG_OK)
        tsg_say(msg, msglen, "%s", tsg_strerror(st));
    else
        st = tsg_explorer_finish(ex, out, msg, msglen);
    tsg_explorer_free(ex);
    return st;
}
