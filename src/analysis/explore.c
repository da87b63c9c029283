/* SPDX-License-Identifier: MIT */
/* Exploring the equilibria of a loaded structure from many seeded starts
   (include/tsg_explore.h, docs/explore.md): the starts, their solves on
   worker threads, the merge of the distinct equilibria in start order, and
   the verification of each distinct one.  This file: the explorer (its
   model, workers and symmetry group), the run of the starts on the
   threads, and tsg_explore; the starts are in explore_starts.c, the
   merging in explore_merge.c, the catalogue in explore_catalogue.c
   (explore_parts.h). */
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
#include "analysis/explore_parts.h"
#include "core/status_impl.h"
#include "core/model_impl.h"   /* the loads of a structure of nodes */
#include "core/problem_impl.h" /* the problem's model and options */
#include "tsg_energy.h"
#include "tsg_verify.h"

/* ------------------------------------------------------------- the model */

/* The TURNING loads of the finalised structure of nodes c made the dead
   loads they give at q (its start state where q is NULL): the force of
   Section 4.5 with docs/model.md erratum 6, at the polar angle of the
   strut's reference node (its first node TSG_BASE, its second TSG_TOP)
   plus the offset, load factor 1, as tsg_model_load_vector computes it
   (src/physics/energy_bodies.c); c is finalised again. */
static tsg_status dead_turning_nodes(tsg_model *c, const double *q)
{
    const size_t nq = tsg_model_nq(c), nn = tsg_model_nnodes(c);
    double *qs = malloc((nq + 1) * sizeof *qs), *X = malloc((3 * nn + 1) * sizeof *X);
    tsg_status st = !qs || !X ? TSG_ENOMEM : TSG_OK;
    size_t i, nd[2];
    if (st == TSG_OK && !q) {
        st = tsg_model_start_state(c, qs);
        q = qs;
    }
    if (st == TSG_OK) {
        tsg_model_node_positions(c, q, X);
        for (i = 0; i < c->nloads; i++) {
            tsg_load *l = &c->loads[i];
            const double *P;
            double theta;
            if (l->kind != TSG_LOAD_TURNING)
                continue;
            tsg_model_strut_nodes(c, l->strut, nd);
            P = X + 3 * nd[l->reference == TSG_TOP ? 1 : 0];
            theta = atan2(P[1], P[0]) + l->offset;
            l->kind = TSG_LOAD_DEAD;
            l->follow = TSG_FOLLOW_STEPS;
            l->force[0] = l->magnitude * cos(theta);
            l->force[1] = l->magnitude * sin(theta);
            l->force[2] = 0;
            c->nturning--;
        }
        tsg_model_unfinalise(c);
        st = tsg_model_finalise(c, NULL, 0);
    }
    free(qs);
    free(X);
    return st;
}

/* A copy of m through the public interface, with every TURNING load replaced
   by the dead load it gives at q0 (energy.c: the polar angle of the
   reference point plus the offset, load factor 1).  The prism is not kept:
   the copies start from explicit states. */
tsg_status tsg_explore_copy_model(const tsg_model *m, const double *q0, tsg_model **out)
{
    const size_t n = tsg_model_nstruts(m);
    const double *lo, *hi;
    tsg_model *c;
    double *E, *A;
    tsg_status st = TSG_OK;
    size_t j, i;
    *out = NULL;
    if (tsg_model_is_general(m)) {
        /* a structure of nodes: a finalised copy, its TURNING loads made
           dead at q0 (the given nodes where q0 is NULL) */
        c = tsg_model_copy(m);
        st = !c ? TSG_ENOMEM : tsg_model_finalise(c, NULL, 0);
        if (st == TSG_OK && c->nturning > 0)
            st = dead_turning_nodes(c, q0);
        if (st != TSG_OK) {
            tsg_model_free(c);
            return st;
        }
        *out = c;
        return TSG_OK;
    }
    lo = tsg_model_lower(m), hi = tsg_model_upper(m);
    c = tsg_model_alloc(n);
    E = malloc(3 * n * sizeof *E), A = malloc(3 * n * sizeof *A);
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
        if (st == TSG_OK &&
            (isfinite(lo[a]) || isfinite(hi[a]) || isfinite(lo[b]) || isfinite(hi[b])))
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

/* ------------------------------------------------------------- explorer */

size_t tsg_explorer_nblocks(const tsg_explorer *ex)
{
    return (ex->total + TSG_EXPLORE_BLOCK - 1) / TSG_EXPLORE_BLOCK;
}

size_t tsg_explorer_record_size(const tsg_explorer *ex)
{
    return ex->stride;
}

size_t tsg_explorer_block_starts(const tsg_explorer *ex, size_t b)
{
    size_t first = b * TSG_EXPLORE_BLOCK;
    return ex->total - first < TSG_EXPLORE_BLOCK ? ex->total - first : TSG_EXPLORE_BLOCK;
}

size_t tsg_explorer_block_size(const tsg_explorer *ex, size_t b)
{
    return tsg_explorer_block_starts(ex, b) * ex->stride;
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
    free(ex->perm);
    free(ex->pmirror);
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
   longest strut, every load through the longest strut (per body). */
static double energy_scale(const tsg_model *m, const double *lv, double lmax)
{
    double e = 0;
    size_t i, j;
    for (i = 0; i < tsg_model_nties(m); i++)
        e += tsg_model_tie(m, i)->k * lmax * lmax;
    for (j = 0; j < tsg_model_nbodies(m); j++) {
        const double *v = lv + TSG_LV * j;
        e += lmax * (fabs(v[0]) + fabs(v[1]) + fabs(v[2])) + fabs(v[3]) + fabs(v[4]) + fabs(v[5]) +
             fabs(v[TSG_LV_MEPS]) + fabs(v[TSG_LV_MBETA]);
    }
    return e > 0 ? e : 1;
}

static tsg_status make_worker(tsg_explorer *ex, const tsg_problem *src, worker *w)
{
    tsg_model *m;
    tsg_options *po;
    tsg_status st = tsg_explore_copy_model(src->model, ex->q0, &m);
    if (st != TSG_OK)
        return st;
    w->p = tsg_problem_alloc(m); /* takes m, frees it on failure */
    w->q = malloc(ex->nq * sizeof *w->q);
    w->lv = malloc(TSG_LV * ex->nb * sizeof *w->lv);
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
    st = tsg_explore_check_options(opt, msg, msglen);
    if (st == TSG_OK && p->model && tsg_model_is_general(p->model))
        st = tsg_options_check(&p->options, msg, msglen) == TSG_OK ? TSG_OK : TSG_EINVAL;
    else if (st == TSG_OK)
        st = tsg_driver_check(p, msg, msglen);
    if (st != TSG_OK)
        return st;
    tsg_options_default(&defaults);
    ex = calloc(1, sizeof *ex);
    if (!ex)
        goto oom;
    ex->o = *opt;
    ex->src = p;
    ex->general = tsg_model_is_general(p->model);
    if (ex->general) {
        /* the finalised copy first: it gives the coordinates */
        tsg_model *c = tsg_model_copy(p->model);
        if (!c)
            goto oom;
        ex->model = c;
        if (tsg_model_finalise(c, msg, msglen) != TSG_OK) {
            tsg_explorer_free(ex);
            return TSG_EINVAL;
        }
    }
    ex->n = tsg_model_nstruts(p->model);
    ex->nq = ex->general ? tsg_model_nq(ex->model) : TSG_QPS * ex->n;
    ex->nb = ex->general ? tsg_model_nbodies(ex->model) : ex->n;
    ex->np = ex->general ? tsg_model_nnodes(ex->model) : 2 * ex->n;
    ex->nt = tsg_model_nties(p->model);
    ex->nfree = tsg_model_nfree(p->model);
    ex->stride = REC_Q + ex->nq;
    ex->lmax = tsg_model_longest(ex->general ? ex->model : p->model);
    if (!(ex->lmax > 0))
        ex->lmax = 1;      /* no member has a length: lengths unscaled */
    if (ex->o.radius == 0) /* the file's solver.contact_radius, or its default */
        ex->o.radius =
            (p->options.contact_radius > 0 ? p->options.contact_radius : defaults.contact_radius) *
            ex->lmax;
    if (ex->o.threads == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        ex->o.threads = c < 1 ? 1 : c > MAX_THREADS ? MAX_THREADS : (int)c;
    }
    atomic_init(&ex->stop_req, 0);
    ex->q0 = malloc((ex->nq + 1) * sizeof *ex->q0);
    ex->lv = malloc((TSG_LV * ex->nb + 1) * sizeof *ex->lv);
    ex->moment = calloc(ex->n + 1, 1);
    ex->cq = malloc((ex->nq + 1) * sizeof *ex->cq);
    ex->pw = malloc((3 * ex->np + 1) * sizeof *ex->pw);
    if (!ex->q0 || !ex->lv || !ex->moment || !ex->cq || !ex->pw)
        goto oom;
    /* a structure of nodes starts from its given nodes */
    st = ex->general ? tsg_model_start_state(ex->model, ex->q0)
                     : tsg_explore_start_state(p, ex->q0, msg, msglen);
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
        if (tsg_explore_path_end(p, ex->qL, ex->nq) != TSG_OK) {
            free(ex->qL);
            ex->qL = NULL;
        }
    }
    if (!ex->general) {
        st = tsg_explore_copy_model(p->model, ex->q0, &ex->model);
    } else if (ex->model->nturning > 0) {
        /* its turning loads dead at the start, as every start's */
        tsg_model *c = NULL;
        st = tsg_explore_copy_model(ex->model, ex->q0, &c);
        if (st == TSG_OK) {
            tsg_model_free(ex->model);
            ex->model = c;
        }
    }
    if (st == TSG_OK)
        st = tsg_model_load_vector(ex->model, 1.0, ex->q0, ex->lv);
    if (st == TSG_OK && ex->general)
        st = tsg_explore_nodes_setup(ex);
    if (st == TSG_OK && ex->general && ex->o.symmetry != TSG_SYMMETRY_NONE)
        st = tsg_explore_nodes_symmetry(ex);
    if (st != TSG_OK) {
        tsg_explorer_free(ex);
        tsg_say(msg, msglen, "%s", tsg_strerror(st));
        return st;
    }
    if (!ex->general)
        ex->rigid = tsg_rigid_modes(ex->model, ex->lv, p->options.sym_tol);
    {
        double big = 0;
        size_t k;
        for (k = 0; k < TSG_LV * ex->n; k++)
            big = fmax(big, fabs(ex->lv[k]));
        for (j = 0; j < ex->n; j++)
            ex->moment[j] = fabs(ex->lv[TSG_LV * j + TSG_LV_MEPS]) > p->options.sym_tol * big ||
                            fabs(ex->lv[TSG_LV * j + TSG_LV_MBETA]) > p->options.sym_tol * big;
    }
    ex->eref = energy_scale(ex->model, ex->lv, ex->lmax);
    ex->symk = malloc(4 * (ex->n + 1) * sizeof *ex->symk);
    if (!ex->symk)
        goto oom;
    ex->symk[0] = (sym_op){ 0, 0, 0 };
    if (ex->nsym == 0)
        ex->nsym = 1;
    /* a structure of nodes: its relabellings and mirror
       (tsg_explore_nodes_symmetry) */
    if (ex->o.symmetry != TSG_SYMMETRY_NONE && !ex->general) {
        /* the rotations; with TSG_SYMMETRY_MIRROR also the reflections and
           the products with the floor's reflection */
        const int mirror = ex->o.symmetry == TSG_SYMMETRY_MIRROR;
        int refl, zflip;
        for (zflip = 0; zflip <= mirror; zflip++)
            for (refl = 0; refl <= mirror; refl++)
                for (j = 0; j < ex->n; j++) {
                    const sym_op g = { j, refl, zflip };
                    if ((j || refl || zflip) && tsg_explore_symmetric_under(ex, &g)) {
                        ex->symk[ex->nsym++] = g;
                        ex->nmirror += (size_t)((refl + zflip) % 2);
                    }
                }
    }
    ex->img = malloc((ex->nsym * 3 * ex->np + 1) * sizeof *ex->img);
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

/* Solves start i with worker w into record rec.  Returns TSG_ENOMEM or
   TSG_OK. */
static tsg_status solve_start(tsg_explorer *ex, worker *w, size_t i, double *rec)
{
    tsg_result *r = NULL;
    tsg_status st;
    memset(rec, 0, ex->stride * sizeof *rec);
    tsg_explore_draw_start(ex->model, &ex->o, ex->q0, ex->qL, ex->lmax, i, w->q);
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
            tsg_explore_canonical(ex, q);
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
    size_t *done;    /* per ring slot: records written */
    size_t next;     /* next of my starts to hand out (0..total) */
    size_t released; /* my blocks consumed */
    size_t inflight; /* chunks being solved */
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
    return tsg_explorer_block_starts(rs->ex, rs->first + k * rs->stride);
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

/* ------------------------------------------------------------ one process */

static tsg_status merge_consumer(tsg_explorer *ex, size_t block, const double *rec, void *user)
{
    (void)user;
    return tsg_explorer_merge(ex, block, rec);
}

tsg_status tsg_explore(const tsg_problem *p, const tsg_explore_options *o,
                       tsg_explore_progress progress, void *user, tsg_catalogue **out, char *msg,
                       size_t msglen)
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
