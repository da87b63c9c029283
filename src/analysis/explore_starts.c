/* SPDX-License-Identifier: MIT */
/* The starts of an exploration: its options (defaults, checks, setting by
   name), the seeded random and near starts, the problem's start and the
   end of its load path (src/analysis/explore.c is the driver). */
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
#include "core/model_impl.h" /* a structure's bodies and charts */
#include "core/status_impl.h"
#include "core/problem_impl.h" /* the problem's model and options */
#include "tsg_energy.h"
#include "tsg_verify.h"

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
    o->directions = TSG_DIRECTIONS_AUTO;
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

/* A strut direction from two draws: eps, beta uniform in their ranges
   ((eps_min, eps_max] and [beta_min, beta_max)), or, with sphere, the unit
   vector of height 2 u - 1 and azimuth 2 pi u' (uniform on the sphere,
   Archimedes) in the chart R0 (row-major; NULL: the identity) by eqs.
   2.37-2.39 on R0^T d. */
static void draw_direction(const tsg_explore_options *o, int sphere, const double *R0, double ue,
                           double uB, double *eps, double *beta)
{
    if (!sphere) {
        *eps = o->eps_max - (o->eps_max - o->eps_min) * ue;
        *beta = o->beta_min + (o->beta_max - o->beta_min) * uB;
    } else {
        const double z = 2 * ue - 1, r = sqrt(fmax(0, 1 - z * z)), phi = 2 * M_PI * uB;
        const double d[3] = { r * cos(phi), r * sin(phi), z };
        double l[3];
        int k;
        for (k = 0; k < 3; k++)
            l[k] = R0 ? R0[k] * d[0] + R0[3 + k] * d[1] + R0[6 + k] * d[2] : d[k];
        *eps = atan2(-l[1], l[2]);
        *beta = atan2(l[0], hypot(l[1], l[2]));
    }
}

/* Whether the starts of model m draw directions on the sphere. */
static int sphere_draw(const tsg_model *m, const tsg_explore_options *o)
{
    return o->directions == TSG_DIRECTIONS_SPHERE ||
           (o->directions == TSG_DIRECTIONS_AUTO && tsg_model_is_general(m));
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
        {
            double eps, beta;
            draw_direction(o, sphere_draw(m, o), NULL, ue, uB, &eps, &beta);
            if (!(fx & TSG_FIX_EPS))
                d[TSG_Q_EPS] = eps;
            if (!(fx & TSG_FIX_BETA))
                d[TSG_Q_BETA] = beta;
        }
    }
}

/* Start i of a structure of nodes: per body, in order, the draws of its
   base or node, u_x, u_y and (a base off the floor, a node) u_z, then for a
   strut u_eps, u_beta -- always all of them, so that a body's numbers do
   not depend on what is held -- used for the free coordinates: x, y as the
   thesis' bases (around: the disc of radius base_radius times the longest
   strut about the start's, or an interval where one is held; box: the
   box), z uniform within that radius of the start's; the direction by
   draw_direction in the strut's chart.  Held coordinates keep q0's values.
   A thesis strut's body draws as draw_random does. */
static void draw_random_nodes(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                              double lmax, size_t i, double *q)
{
    const double R = o->base_radius * lmax;
    const int sphere = sphere_draw(m, o);
    uint64_t x = stream_state(o->seed, i);
    size_t b;
    memcpy(q, q0, m->nq * sizeof *q);
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const double *s = q0 + B->off;
        double *d = q + B->off;
        const unsigned hx = B->held & 1u, hy = B->held & 2u;
        double ua = uniform(&x), ub = uniform(&x);
        double uz = B->nbase == 3 ? uniform(&x) : 0;
        if (o->bases == TSG_BASES_BOX) {
            if (!hx)
                d[0] = o->box[0] + (o->box[1] - o->box[0]) * ua;
            if (!hy)
                d[1] = o->box[2] + (o->box[3] - o->box[2]) * ub;
        } else if (!hx && !hy) {
            double r = R * sqrt(ua), phi = 2 * M_PI * ub;
            d[0] = s[0] + r * cos(phi);
            d[1] = s[1] + r * sin(phi);
        } else if (!hx) {
            d[0] = s[0] + R * (2 * ua - 1);
        } else if (!hy) {
            d[1] = s[1] + R * (2 * ub - 1);
        }
        if (B->nbase == 3 && !(B->held & 4u))
            d[2] = s[2] + R * (2 * uz - 1);
        if (B->strut) {
            double ue = uniform(&x), uB = uniform(&x), eps, beta;
            draw_direction(o, sphere, B->rotated ? B->R0 : NULL, ue, uB, &eps, &beta);
            if (!(B->held & (1u << B->nbase)))
                d[B->nbase] = eps;
            if (!(B->held & (2u << B->nbase)))
                d[B->nbase + 1] = beta;
        }
    }
}

/* Start u >= 2 near c of a structure of nodes: every free coordinate moved
   by a uniform draw in [-r, r] (times lmax for a position), one draw per
   coordinate in order, as draw_near does. */
static void draw_near_nodes(const tsg_model *m, double r, double lmax, uint64_t x, double *q)
{
    size_t b, k;
    for (b = 0; b < m->nbodies; b++) {
        const tsg_body *B = &m->bodies[b];
        const size_t nc = (size_t)B->nbase + (B->strut ? 2 : 0);
        for (k = 0; k < nc; k++) {
            const double d = r * (2 * uniform(&x) - 1) * (k < B->nbase ? lmax : 1);
            if (!(B->held & (1u << k)))
                q[B->off + k] += d;
        }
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
    memcpy(q, c, tsg_model_nq(m) * sizeof *q);
    if (u < 2)
        return;
    if (tsg_model_is_general(m)) {
        draw_near_nodes(m, r, lmax, x, q);
        return;
    }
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
void tsg_explore_draw_start(const tsg_model *m, const tsg_explore_options *o, const double *q0,
                            const double *qL, double lmax, size_t i, double *q)
{
    if (i < o->starts && tsg_model_is_general(m))
        draw_random_nodes(m, o, q0, lmax, i, q);
    else if (i < o->starts)
        draw_random(m, o, q0, lmax, i, q);
    else
        draw_near(m, o, q0, qL, lmax, i, q);
}

/* The end of the load path of problem p into qL (nq), by tsg_solve: TSG_OK
   if every step converged, else a status (qL untouched). */
tsg_status tsg_explore_path_end(const tsg_problem *p, double *qL, size_t nq)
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
tsg_status tsg_explore_start_state(const tsg_problem *p, double *q, char *msg, size_t len)
{
    const tsg_status st = tsg_driver_start(p, q, NULL, msg, len);
    return st == TSG_OK || st == TSG_EINVAL ? st : TSG_EDOMAIN;
}

tsg_status tsg_explore_check_options(const tsg_explore_options *o, char *msg, size_t len)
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
        tsg_say(msg, len,
                "the radius of the starts near the problem's states must be a "
                "number >= 0");
        return TSG_EINVAL;
    }
    if (o->bases == TSG_BASES_BOX) {
        if (!isfinite(o->box[0]) || !isfinite(o->box[1]) || !isfinite(o->box[2]) ||
            !isfinite(o->box[3]) || o->box[0] > o->box[1] || o->box[2] > o->box[3]) {
            tsg_say(msg, len, "the box of the bases must have amin <= amax and bmin <= bmax");
            return TSG_EINVAL;
        }
    } else if (o->bases != TSG_BASES_AROUND || !isfinite(o->base_radius) || o->base_radius < 0) {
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
    if (o->directions != TSG_DIRECTIONS_AUTO && o->directions != TSG_DIRECTIONS_ANGLES &&
        o->directions != TSG_DIRECTIONS_SPHERE) {
        tsg_say(msg, len, "unknown draw of the strut directions");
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
    } counts[] = { { "starts", 9007199254740992.0 },
                   { "seed", 9007199254740992.0 },
                   { "threads", MAX_THREADS },
                   { "method", TSG_METHOD_IPOPT },
                   { "directions", TSG_DIRECTIONS_SPHERE },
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
    else if (strcmp(name, "directions") == 0)
        o->directions = (tsg_directions)value;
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
    st = tsg_explore_check_options(o, msg, len);
    if (st != TSG_OK)
        *o = saved;
    return st;
}

tsg_status tsg_explore_start(const tsg_problem *p, const tsg_explore_options *o, size_t i,
                             double *q)
{
    tsg_explore_options d;
    tsg_model *m = NULL;
    double *q0;
    size_t nq;
    tsg_status st;
    if (!p || !q)
        return TSG_EINVAL;
    if (!o) {
        tsg_explore_options_default(&d);
        o = &d;
    }
    if (tsg_explore_check_options(o, NULL, 0) != TSG_OK)
        return TSG_EINVAL;
    if (i >= o->starts + o->near_starts)
        return TSG_EINVAL;
    if (tsg_model_is_general(p->model)) {
        /* the finalised copy gives the coordinates; the start: the nodes */
        st = tsg_explore_copy_model(p->model, NULL, &m);
        if (st != TSG_OK)
            return st == TSG_ENOMEM ? st : TSG_EINVAL;
    }
    nq = tsg_model_nq(m ? m : p->model);
    q0 = malloc((2 * nq + 1) * sizeof *q0);
    if (!q0) {
        tsg_model_free(m);
        return TSG_ENOMEM;
    }
    st = m ? tsg_model_start_state(m, q0) : tsg_explore_start_state(p, q0, NULL, 0);
    if (st == TSG_OK) {
        /* the load path's end only where start i needs it */
        const int need = i >= o->starts && (i - o->starts) % 2 == 1;
        const int have = need && tsg_explore_path_end(p, q0 + nq, nq) == TSG_OK;
        tsg_explore_draw_start(m ? m : p->model, o, q0, have ? q0 + nq : NULL,
                               tsg_model_longest(m ? m : p->model), i, q);
    }
    tsg_model_free(m);
    free(q0);
    return st;
}
