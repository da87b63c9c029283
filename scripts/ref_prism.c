/* SPDX-License-Identifier: MIT */
/* A specialised, hand-tuned solver of the thesis' anti-prisms (Correa 2001,
   Sections 3.4-3.5 and 4.3-4.5): Yin's unloaded position, then the load path
   in N steps, each solved by Newton's method on the virtual-work residuals
   (eqs. 3.43-3.46) with the analytic Hessian.  It does nothing else: no
   verification, no output but the final state and its timing, no general
   structures.  It is the yardstick of what the hardware allows
   (docs/benchmarks.md, "The reference solver"), written independently of the
   library (it does not link it) and checked against it by
   tests/ref_prism.sh.

     ref_prism [OPTIONS] example1 | example2 | example3 | prism N

   example1-3 are problems/example1.json .. example3.json (the numbers are
   in the table below); `prism N` is the family of scripts/bench_scale.c.
   Options:
     --steps N         load steps (default: the problem's)
     --ftol X          relative residual tolerance (default 1e-14)
     --predictor P     none | secant | quadratic | tangent | hermite | auto
                       (default auto: hermite, or tangent for a turning load)
     --solver S        auto | dense | block (default auto: by blocks, the
                       dense LDL^T standing by for small problems)
     --reps R          solve R times (Yin and the path) and print the timing
                       line instead of the state
     --problem-json    print the library's problem file for PROBLEM, exit
     --lib-ftol X      with --problem-json: its solver.ftol (the library's
                       default 1e-12 is out of reach above n ~ 2000 in the
                       prism family: scripts/bench_scale.c)
   Without --reps it prints the final state (and each step's iterations and
   residual) as JSON.  Exit status 0 converged, 1 not converged, 2 usage.

   The model (the thesis' eqs. 2.36, 3.6-3.10, 3.26-3.39, docs/model.md):
   strut j has q_j = (a, b, eps, beta), unit vector
   s = (sin b, -sin e cos b, cos e cos b), base E = (a, b, 0), top
   A = E + Ls s.  Ties T_j = A_j A_{j+1}, B_j = E_j E_{j+1}, L_j = A_j E_{j+1}
   (cyclic), linear springs t = k (w - w0).  The residual f = -dPi/dq is
   assembled node by node: G_A, G_E the tie forces on a strut's top and
   base, F, G = at F, M the loads, so that

     f_a = G_A.x + G_E.x + F.x,   f_b = G_A.y + G_E.y + F.y,
     f_eps = (Ls G_A + G) . ds/deps + M_eps,
     f_beta = (Ls G_A + G) . ds/dbeta + M_beta             (eqs. 3.43-3.46)

   and the Hessian of Pi from each node's tie stiffness
   K = k w0/w u u^T + k (1 - w0/w) I (u the tie's unit vector) through the
   node's Jacobian, plus -(Ls G_A + G) . d2s.  Strut j couples only with
   j - 1 and j + 1: the Hessian is block-cyclic tridiagonal with 4 x 4 blocks
   (2 x 2, the angles, where the bases are fixed), factorised by block
   elimination with the cyclic corner carried as a spike, in O(n); small
   problems use a dense LDL^T of the free coordinates instead. */
#define _GNU_SOURCE
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

#define NMAX_STEPS 1000000
/* --solver auto factorises by blocks at every size: measured faster than
   the dense LDL^T from n = 3 on (docs/benchmarks.md).  Up to this many
   unknowns the dense factorisation (with partial pivoting where a pivot is
   small) stands by for a block elimination that meets a singular pivot
   block. */
#define DENSE_FALLBACK_MAX 64

/* Newton: largest angle change (rad) and base move (strut lengths) per
   iteration, the sufficient-decrease constant of the line search, its
   shortest step and the iterations per load step; as the library's
   defaults (docs/solver.md). */
#define MAX_ANGLE_STEP 0.5
#define MAX_LENGTH_STEP 0.25
#define LS_ARMIJO 1e-4
#define LS_MIN 1e-10
#define MAX_ITER 100
/* A pivot of the dense LDL^T below this times the largest diagonal entry
   sends the factorisation to partial pivoting. */
#define PIVOT_TOL 1e-12

enum { PRED_NONE, PRED_SECANT, PRED_QUADRATIC, PRED_TANGENT, PRED_HERMITE, PRED_AUTO };
static const char *pred_names[] = { "none", "secant", "quadratic", "tangent", "hermite", "auto" };

/* ------------------------------------------------------------ problem */

typedef struct {
    const char *name;
    int n, steps, fixed_bases;
    double Ls, kT, T0, kB, B0, kL, L0;
    /* full-load dead loads, the same on every strut unless per_strut:
       force F at distance `at` from the base, moments Me, Mb */
    double F[3], at, Me, Mb;
    const double (*per_strut)[2]; /* Me, Mb per strut (Example 2) */
    /* Example 3: a horizontal force of magnitude turn_mag at `at`, at the
       polar angle of the strut's top at the previous equilibrium plus
       turn_off (docs/model.md erratum 6) */
    int turning;
    double turn_mag, turn_off;
    double total_load; /* prism N: the total vertical load */
} problem;

/* Example 2's joint moments, Table 4.9 (signed generalized moments, N mm) */
static const double ex2_moments[4][2] = {
    { 450, 450 }, { -900, 450 }, { 450, 450 }, { -900, 450 }
};

/* The thesis' examples as problems/example1.json .. example3.json define
   them (Tables 4.1, 4.7, 4.9, 4.17; mm, N, N mm). */
static int preset(const char *name, int n_arg, problem *p)
{
    memset(p, 0, sizeof *p);
    p->name = name;
    if (!strcmp(name, "example1")) {
        p->n = 3, p->Ls = 100, p->steps = 10;
        p->kT = 0.5, p->T0 = 35, p->kB = 0.3, p->B0 = 52, p->kL = 1, p->L0 = 80;
        p->F[2] = -10, p->at = 100;
    } else if (!strcmp(name, "example2")) {
        p->n = 4, p->Ls = 100, p->steps = 10, p->fixed_bases = 1;
        p->kT = 0.5, p->T0 = 40, p->kB = 0.5, p->B0 = 40, p->kL = 0.5, p->L0 = 40;
        p->per_strut = ex2_moments;
    } else if (!strcmp(name, "example3")) {
        p->n = 6, p->Ls = 80, p->steps = 4, p->fixed_bases = 1;
        p->kT = 0.5, p->T0 = 15, p->kB = 0.3, p->B0 = 25, p->kL = 0.3, p->L0 = 30;
        p->turning = 1, p->turn_mag = 16, p->turn_off = 270 * M_PI / 180, p->at = 80;
    } else if (!strcmp(name, "prism")) {
        /* scripts/bench_scale.c: Example 1's prism with n struts, the ring
           free lengths times sin(pi/n)/sin(pi/3) and the ring stiffnesses
           divided by it, 15 N down in all, 15/n N at every top, 10 steps */
        const double s = sin(M_PI / 3) / sin(M_PI / (double)n_arg);
        if (n_arg < 3)
            return 0;
        p->n = n_arg, p->Ls = 100, p->steps = 10;
        p->kT = 0.5 * s, p->T0 = 35 / s, p->kB = 0.3 * s, p->B0 = 52 / s;
        p->kL = 1, p->L0 = 80;
        p->total_load = 15;
        p->F[2] = -p->total_load / (double)n_arg, p->at = 100;
    } else {
        return 0;
    }
    return 1;
}

/* The library's problem file for p (tensegrity solve PROBLEM --json). */
static void write_problem_json(const problem *p, double lib_ftol, FILE *out)
{
    fprintf(out, "{\n  \"source\": \"scripts/ref_prism.c: %s, n = %d\",\n", p->name, p->n);
    fprintf(out, "  \"prism\": {\"n\": %d, \"strut_length\": %.17g,\n", p->n, p->Ls);
    fprintf(out, "    \"top\": {\"k\": %.17g, \"free_length\": %.17g},\n", p->kT, p->T0);
    fprintf(out, "    \"bottom\": {\"k\": %.17g, \"free_length\": %.17g},\n", p->kB, p->B0);
    fprintf(out, "    \"lateral\": {\"k\": %.17g, \"free_length\": %.17g}},\n", p->kL, p->L0);
    if (p->fixed_bases)
        fprintf(out, "  \"fixed\": [{\"strut\": \"all\", \"coords\": [\"a\", \"b\"]}],\n");
    fprintf(out, "  \"loads\": [\n");
    if (p->per_strut) {
        int j;
        for (j = 0; j < p->n; j++)
            fprintf(out, "    {\"strut\": %d, \"moment_eps\": %.17g, \"moment_beta\": %.17g}%s\n",
                    j + 1, p->per_strut[j][0], p->per_strut[j][1], j + 1 < p->n ? "," : "");
    } else if (p->turning) {
        fprintf(out,
                "    {\"strut\": \"all\", \"turning_force\": {\"magnitude\": %.17g, "
                "\"offset_deg\": %.17g, \"reference\": \"top\"}, \"at\": %.17g}\n",
                p->turn_mag, p->turn_off * 180 / M_PI, p->at);
    } else {
        fprintf(out, "    {\"strut\": \"all\", \"force\": [%.17g, %.17g, %.17g], \"at\": %.17g",
                p->F[0], p->F[1], p->F[2], p->at);
        if (p->Me != 0 || p->Mb != 0)
            fprintf(out, ", \"moment_eps\": %.17g, \"moment_beta\": %.17g", p->Me, p->Mb);
        fprintf(out, "}\n");
    }
    fprintf(out, "  ],\n  \"steps\": %d,\n  \"start\": \"unloaded\"", p->steps);
    if (lib_ftol > 0)
        fprintf(out, ",\n  \"solver\": {\"ftol\": %.17g}", lib_ftol);
    fprintf(out, "\n}\n");
}

/* ------------------------------------------------------------ Yin */

/* Yin's unloaded anti-prism (eqs. 3.11-3.25, docs/model.md errata 1-2).  With
   c = kL (1 - L0/L), eqs. 3.16-3.17 are linear in R_B, R_T:
     c R_B - a R_T = -a R_T0,  -b R_B + c R_T = -b R_B0,
   a = 2 kT sin(gamma/2), b = 2 kB sin(gamma/2), so that
     R_B = -a (c R_T0 + b R_B0) / (c^2 - ab),  R_T = -b (c R_B0 + a R_T0) / (c^2 - ab),
   and eq. 3.18, with cos(alpha + gamma) - cos(alpha) = -2 sin(gamma/2), is
     phi(c) = L0 kL / (kL - c) - sqrt(Ls^2 - 4 sin(gamma/2) R_B R_T) = 0,
   one equation in c on [0, min(kL, sqrt(ab))), on which phi increases (L
   and R_B R_T grow with c): Newton's method inside a shrinking bracket,
   bisecting where Newton would leave it, until the step is at round-off.
   Fills q (Yin's state) and out = R_B, R_T, L, H; returns 0 if the
   equations have no solution (no root, or H^2 <= 0). */
static int yin(const problem *p, double *q, double out[4])
{
    const double n = p->n, gamma = 2 * M_PI / n, alpha = M_PI / 2 - M_PI / n;
    const double sg = sin(gamma / 2), a = 2 * p->kT * sg, b = 2 * p->kB * sg;
    const double RT0 = p->T0 / (2 * sg), RB0 = p->B0 / (2 * sg);
    double lo = 0, hi = fmin(p->kL, sqrt(a * b)), c = 0, RB = 0, RT = 0, L = 0, H2;
    int it, j;
    for (it = 0; it < 200; it++) {
        const double det = c * c - a * b, nb = c * RT0 + b * RB0, nt = c * RB0 + a * RT0;
        const double rb = -a * nb / det, rt = -b * nt / det;
        const double rad = p->Ls * p->Ls - 4 * sg * rb * rt;
        double phi, dphi, cn, sq, drb, drt;
        if (!(rad > 0) || !(rb > 0) || !(rt > 0) || !(c < p->kL)) {
            hi = c; /* beyond the root: no prism there */
            RB = RT = L = 0;
            c = 0.5 * (lo + hi);
            continue;
        }
        sq = sqrt(rad);
        RB = rb, RT = rt, L = p->L0 * p->kL / (p->kL - c);
        phi = L - sq;
        if (phi == 0)
            break;
        if (phi < 0)
            lo = c;
        else
            hi = c;
        drb = -a * (RT0 * det - nb * 2 * c) / (det * det);
        drt = -b * (RB0 * det - nt * 2 * c) / (det * det);
        dphi = p->L0 * p->kL / ((p->kL - c) * (p->kL - c)) + 2 * sg * (drb * rt + rb * drt) / sq;
        cn = c - phi / dphi;
        if (!(cn > lo && cn < hi))
            cn = 0.5 * (lo + hi);
        if (fabs(cn - c) <= 2 * DBL_EPSILON * c)
            break; /* the Newton step is at round-off: c is the root */
        c = cn;
    }
    if (!(RB > 0) || !(RT > 0) || !(L > 0))
        return 0;
    H2 = p->Ls * p->Ls - RB * RB - RT * RT - 2 * RB * RT * sg; /* eq. 3.22 */
    if (!(H2 > 0))
        return 0;
    {
        const double H = sqrt(H2);
        for (j = 0; j < p->n; j++) {
            double *qj = q + 4 * j, x, y, dy;
            qj[0] = RB * cos(j * gamma); /* eq. 3.20 */
            qj[1] = RB * sin(j * gamma);
            x = RT * cos((j + 1) * gamma + alpha); /* eq. 3.21, erratum 1 */
            y = RT * sin((j + 1) * gamma + alpha);
            dy = qj[1] - y;
            qj[2] = atan2(dy, H);                   /* eq. 3.23 */
            qj[3] = atan2(x - qj[0], hypot(dy, H)); /* eq. 3.24 */
        }
        out[0] = RB, out[1] = RT, out[2] = L, out[3] = H;
    }
    return 1;
}

/* ------------------------------------------------------------ workspace */

typedef struct {
    const problem *p;
    int n, B;         /* struts; unknowns per strut: 4, or 2 (bases fixed) */
    int nu;           /* unknowns B n */
    int gauge[3], ng; /* held unknowns (rigid-motion gauge, free bases) */
    int dense;        /* solve densely (na unknowns) or by blocks */
    int dense_now;    /* the factorisation held is the dense one */
    double *Dsave;    /* 2 B*B n: D, U before a block factorisation (small n) */
    int predictor;
    double ftol;
    double floor; /* round-off floor of max |f_i| (roundoff_floor) */
    /* state */
    double lam;          /* load factor */
    double *lv;          /* 8 n: full-load F (3), G = at F (3), M_eps, M_beta */
    double *q;           /* 4 n */
    double *f;           /* nu: residual over the unknowns */
    double *gl;          /* 2 n: G . ds/deps, G . ds/dbeta of the full load at q */
    double *D, *U;       /* B*B n: diagonal blocks, U_j = H(j, j+1 mod n) */
    double *Qs;          /* B*B n: the spike of the block factorisation */
    double *dx, *r, *qt; /* nu, nu, 4 n */
    double *hist[3];     /* 4 n: the last equilibria, newest first */
    double *tan[2];      /* nu: tangents at the last two equilibria */
    /* dense */
    int na, *act;       /* active unknowns */
    int *gsrc;          /* na (na + 1) / 2: where the Newton matrix's lower
                         triangle comes from in D (U follows D) */
    double *A, *A2, *v; /* na x na, its copy, na */
    int *perm;          /* na: partial pivoting of the fallback */
    int pivoted;        /* the dense factor is an LU with row exchanges */
    int hq;             /* D, U hold the Hessian at the last point evaluated */
    int fact;           /* a factorisation is held (of the Hessian at the last
                         point factorised) */
    double cq;          /* Newton's quadratic constant: |f_k+1| ~ cq |f_k|^2 */
    /* counts over a path */
    long iters, evals_h, evals_f, factors, backtracks;
} ws;

typedef struct {
    double fmax;  /* largest |f_i| over the free coordinates (gauge included) */
    double phi;   /* 1/2 |f|^2 over the unknowns less the gauge */
    double scale; /* the largest single term of the residual equations */
    int ok;       /* 0: a tie of zero length */
} ev;

/* Strut direction s and its derivatives (eq. 2.36, docs/model.md). */
typedef struct {
    double s[3], e[3], b[3]; /* s, ds/deps, ds/dbeta */
} frm;

static inline void mkframe(double eps, double beta, frm *f)
{
    const double se = sin(eps), ce = cos(eps), sb = sin(beta), cb = cos(beta);
    f->s[0] = sb, f->s[1] = -se * cb, f->s[2] = ce * cb;
    f->e[0] = 0, f->e[1] = -ce * cb, f->e[2] = -se * cb;
    f->b[0] = cb, f->b[1] = se * sb, f->b[2] = -ce * sb;
}

static inline double dot3(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}

/* K x for a symmetric 3 x 3 K stored xx, xy, xz, yy, yz, zz. */
static inline void kmul(const double *K, const double *x, double *y)
{
    y[0] = K[0] * x[0] + K[1] * x[1] + K[2] * x[2];
    y[1] = K[1] * x[0] + K[3] * x[1] + K[4] * x[2];
    y[2] = K[2] * x[0] + K[4] * x[1] + K[5] * x[2];
}

/* A tie from p to r (eqs. 3.37-3.39): F = t u, the force on p (-F on r);
   if K, its stiffness k w0/w u u^T + k (1 - w0/w) I.  Returns w. */
static inline double tie3(const double *p, const double *r, double k, double w0, double *F,
                          double *K)
{
    const double d0 = r[0] - p[0], d1 = r[1] - p[1], d2 = r[2] - p[2];
    const double w = sqrt(d0 * d0 + d1 * d1 + d2 * d2), iw = 1 / w;
    const double u0 = d0 * iw, u1 = d1 * iw, u2 = d2 * iw, t = k * (w - w0);
    F[0] = t * u0, F[1] = t * u1, F[2] = t * u2;
    if (K) {
        const double al = k * w0 * iw, be = k - al;
        K[0] = al * u0 * u0 + be, K[1] = al * u0 * u1, K[2] = al * u0 * u2;
        K[3] = al * u1 * u1 + be, K[4] = al * u1 * u2, K[5] = al * u2 * u2 + be;
    }
    return w;
}

/* The same in the floor plane (a bottom tie): K's xx, xy, yy. */
static inline double tie2(const double *p, const double *r, double k, double w0, double *F,
                          double *K)
{
    const double d0 = r[0] - p[0], d1 = r[1] - p[1];
    const double w = sqrt(d0 * d0 + d1 * d1), iw = 1 / w;
    const double u0 = d0 * iw, u1 = d1 * iw, t = k * (w - w0);
    F[0] = t * u0, F[1] = t * u1;
    if (K) {
        const double al = k * w0 * iw, be = k - al;
        K[0] = al * u0 * u0 + be, K[1] = al * u0 * u1, K[2] = al * u1 * u1 + be;
    }
    return w;
}

static inline double lesser(double a, double b)
{
    return b < a ? b : a;
}

static inline double amax(double m, double x)
{
    x = fabs(x);
    return x > m ? x : m;
}

/* Tie forces and stiffnesses gathered at one strut's top (A) and base (E). */
typedef struct {
    double GA[3], GE[2], KA[6], KE[3];
} nacc;

/* ------------------------------------------------------------ the kernel */

/* One strut's residual (eqs. 3.43-3.46) and diagonal Hessian block from
   its gathered tie forces and stiffnesses, with free bases. */
static inline void finish_free(ws *w, int j, const nacc *a, const frm *fr, int hess, double *fmax,
                               double *ss, double *sc)
{
    const double Ls = w->p->Ls, lam = w->lam, *l = w->lv + 8 * j;
    const double ge1 = dot3(l + 3, fr->e), gb1 = dot3(l + 3, fr->b);
    const double Fx = lam * l[0], Fy = lam * l[1], Me = lam * l[6], Mb = lam * l[7];
    const double ge = lam * ge1, gb = lam * gb1;
    double Gt[3], *f = w->f + 4 * j;
    Gt[0] = Ls * a->GA[0] + lam * l[3];
    Gt[1] = Ls * a->GA[1] + lam * l[4];
    Gt[2] = Ls * a->GA[2] + lam * l[5];
    f[0] = a->GA[0] + a->GE[0] + Fx;
    f[1] = a->GA[1] + a->GE[1] + Fy;
    f[2] = Ls * dot3(a->GA, fr->e) + ge + Me;
    f[3] = Ls * dot3(a->GA, fr->b) + gb + Mb;
    w->gl[2 * j] = ge1, w->gl[2 * j + 1] = gb1;
    *sc = amax(amax(amax(amax(amax(amax(*sc, Fx), Fy), ge), gb), Me), Mb);
    *fmax = amax(amax(amax(amax(*fmax, f[0]), f[1]), f[2]), f[3]);
    *ss += f[0] * f[0] + f[1] * f[1] + f[2] * f[2] + f[3] * f[3];
    if (hess) {
        const double *K = a->KA;
        double ce[3], cb[3], ve[3], vb[3], *Dj = w->D + 16 * j;
        ce[0] = 0, ce[1] = Ls * fr->e[1], ce[2] = Ls * fr->e[2];
        cb[0] = Ls * fr->b[0], cb[1] = Ls * fr->b[1], cb[2] = Ls * fr->b[2];
        kmul(K, ce, ve);
        kmul(K, cb, vb);
        Dj[0] = K[0] + a->KE[0];
        Dj[1] = Dj[4] = K[1] + a->KE[1];
        Dj[2] = Dj[8] = ve[0];
        Dj[3] = Dj[12] = vb[0];
        Dj[5] = K[3] + a->KE[2];
        Dj[6] = Dj[9] = ve[1];
        Dj[7] = Dj[13] = vb[1];
        /* -(Ls G_A + G) . d2s: d2s/deps2 = (0, -s_y, -s_z),
           d2s/deps dbeta = (0, -b_z, b_y), d2s/dbeta2 = -s */
        Dj[10] = dot3(ce, ve) + Gt[1] * fr->s[1] + Gt[2] * fr->s[2];
        Dj[11] = Dj[14] = dot3(ce, vb) + Gt[1] * fr->b[2] - Gt[2] * fr->b[1];
        Dj[15] = dot3(cb, vb) + dot3(Gt, fr->s);
    }
}

/* The same with the bases fixed: the angles alone. */
static inline void finish_fixed(ws *w, int j, const nacc *a, const frm *fr, int hess, double *fmax,
                                double *ss, double *sc)
{
    const double Ls = w->p->Ls, lam = w->lam, *l = w->lv + 8 * j;
    const double ge1 = dot3(l + 3, fr->e), gb1 = dot3(l + 3, fr->b);
    const double Me = lam * l[6], Mb = lam * l[7], ge = lam * ge1, gb = lam * gb1;
    double Gt[3], *f = w->f + 2 * j;
    Gt[0] = Ls * a->GA[0] + lam * l[3];
    Gt[1] = Ls * a->GA[1] + lam * l[4];
    Gt[2] = Ls * a->GA[2] + lam * l[5];
    f[0] = Ls * dot3(a->GA, fr->e) + ge + Me;
    f[1] = Ls * dot3(a->GA, fr->b) + gb + Mb;
    w->gl[2 * j] = ge1, w->gl[2 * j + 1] = gb1;
    *sc = amax(amax(amax(amax(*sc, ge), gb), Me), Mb);
    *fmax = amax(amax(*fmax, f[0]), f[1]);
    *ss += f[0] * f[0] + f[1] * f[1];
    if (hess) {
        double ce[3], cb[3], ve[3], vb[3], *Dj = w->D + 4 * j;
        ce[0] = 0, ce[1] = Ls * fr->e[1], ce[2] = Ls * fr->e[2];
        cb[0] = Ls * fr->b[0], cb[1] = Ls * fr->b[1], cb[2] = Ls * fr->b[2];
        kmul(a->KA, ce, ve);
        kmul(a->KA, cb, vb);
        Dj[0] = dot3(ce, ve) + Gt[1] * fr->s[1] + Gt[2] * fr->s[2];
        Dj[1] = Dj[2] = dot3(ce, vb) + Gt[1] * fr->b[2] - Gt[2] * fr->b[1];
        Dj[3] = dot3(cb, vb) + dot3(Gt, fr->s);
    }
}

static inline void top_of(const double *qj, const frm *f, double Ls, double *A)
{
    A[0] = qj[0] + Ls * f->s[0];
    A[1] = qj[1] + Ls * f->s[1];
    A[2] = Ls * f->s[2];
}

/* The residual f at q over the unknowns, the stored G . ds terms, and with
   `hess` the blocks D, U of the Hessian of Pi (eqs. 3.43-3.46 and their
   derivatives): one pass over the struts, strut j's three ties T_j, B_j,
   L_j (to strut j + 1) at a time, each strut's frame computed once. */
static ev eval(ws *w, const double *q, int hess)
{
    const problem *p = w->p;
    const int n = w->n, fixed = p->fixed_bases;
    const double Ls = p->Ls;
    double fmax = 0, ss = 0, sc = 0, wmin = HUGE_VAL;
    frm f0, fc, fn;
    double A0[3], Ac[3], An[3];
    nacc first, cur, nxt;
    ev out;
    int j;
    mkframe(q[2], q[3], &f0);
    top_of(q, &f0, Ls, A0);
    fc = f0;
    memcpy(Ac, A0, sizeof Ac);
    memset(&cur, 0, sizeof cur);
    memset(&first, 0, sizeof first);
    for (j = 0; j < n; j++) {
        const int jn = j + 1 < n ? j + 1 : 0;
        const double *qn = q + 4 * jn, *qc = q + 4 * j;
        const double En[3] = { qn[0], qn[1], 0 };
        double FT[3], FL[3], KT[6], KL[6];
        memset(&nxt, 0, sizeof nxt);
        if (jn) {
            mkframe(qn[2], qn[3], &fn);
            top_of(qn, &fn, Ls, An);
        } else {
            fn = f0;
            memcpy(An, A0, sizeof An);
        }
        wmin = lesser(wmin, tie3(Ac, An, p->kT, p->T0, FT, hess ? KT : NULL)); /* T_j */
        wmin = lesser(wmin, tie3(Ac, En, p->kL, p->L0, FL, hess ? KL : NULL)); /* L_j */
        cur.GA[0] += FT[0] + FL[0], cur.GA[1] += FT[1] + FL[1], cur.GA[2] += FT[2] + FL[2];
        nxt.GA[0] = -FT[0], nxt.GA[1] = -FT[1], nxt.GA[2] = -FT[2];
        /* the yardstick: each tie's generalized force on each free
           coordinate of its ends */
        sc = amax(
            amax(amax(amax(sc, Ls * dot3(FT, fc.e)), Ls * dot3(FT, fc.b)), Ls * dot3(FT, fn.e)),
            Ls * dot3(FT, fn.b));
        sc = amax(amax(sc, Ls * dot3(FL, fc.e)), Ls * dot3(FL, fc.b));
        if (!fixed) {
            double FB[2], KB[3];
            wmin = lesser(wmin, tie2(qc, qn, p->kB, p->B0, FB, hess ? KB : NULL)); /* B_j */
            cur.GE[0] += FB[0], cur.GE[1] += FB[1];
            nxt.GE[0] = -FB[0] - FL[0], nxt.GE[1] = -FB[1] - FL[1];
            sc = amax(amax(amax(amax(amax(amax(sc, FT[0]), FT[1]), FL[0]), FL[1]), FB[0]), FB[1]);
            if (hess) {
                double te[3], tb[3], cen[3], cbn[3], cec[3], cbc[3], Kc[6], *Uj = w->U + 16 * j;
                int k;
                for (k = 0; k < 6; k++) {
                    Kc[k] = KT[k] + KL[k];
                    cur.KA[k] += Kc[k];
                    nxt.KA[k] = KT[k];
                }
                cur.KE[0] += KB[0], cur.KE[1] += KB[1], cur.KE[2] += KB[2];
                nxt.KE[0] = KB[0] + KL[0], nxt.KE[1] = KB[1] + KL[1], nxt.KE[2] = KB[2] + KL[3];
                for (k = 0; k < 3; k++) {
                    cen[k] = Ls * fn.e[k], cbn[k] = Ls * fn.b[k];
                    cec[k] = Ls * fc.e[k], cbc[k] = Ls * fc.b[k];
                }
                kmul(KT, cen, te);
                kmul(KT, cbn, tb);
                /* U_j = -(J_Aj^T (K_T J_Aj+1 + K_L J_Ej+1) + J_Ej^T K_B J_Ej+1) */
                Uj[0] = -(Kc[0] + KB[0]), Uj[1] = -(Kc[1] + KB[1]), Uj[2] = -te[0], Uj[3] = -tb[0];
                Uj[4] = -(Kc[1] + KB[1]), Uj[5] = -(Kc[3] + KB[2]), Uj[6] = -te[1], Uj[7] = -tb[1];
                Uj[8] = -(cec[1] * Kc[1] + cec[2] * Kc[2]);
                Uj[9] = -(cec[1] * Kc[3] + cec[2] * Kc[4]);
                Uj[10] = -dot3(cec, te), Uj[11] = -dot3(cec, tb);
                Uj[12] = -(cbc[0] * Kc[0] + cbc[1] * Kc[1] + cbc[2] * Kc[2]);
                Uj[13] = -(cbc[0] * Kc[1] + cbc[1] * Kc[3] + cbc[2] * Kc[4]);
                Uj[14] = -dot3(cbc, te), Uj[15] = -dot3(cbc, tb);
            }
            if (j == 0)
                first = cur;
            else
                finish_free(w, j, &cur, &fc, hess, &fmax, &ss, &sc);
            if (!jn) {
                int k;
                for (k = 0; k < 3; k++)
                    nxt.GA[k] += first.GA[k];
                nxt.GE[0] += first.GE[0], nxt.GE[1] += first.GE[1];
                if (hess) {
                    for (k = 0; k < 6; k++)
                        nxt.KA[k] += first.KA[k];
                    for (k = 0; k < 3; k++)
                        nxt.KE[k] += first.KE[k];
                }
                finish_free(w, 0, &nxt, &f0, hess, &fmax, &ss, &sc);
            }
        } else {
            if (hess) {
                double te[3], tb[3], cen[3], cbn[3], cec[3], cbc[3], *Uj = w->U + 4 * j;
                int k;
                for (k = 0; k < 6; k++) {
                    cur.KA[k] += KT[k] + KL[k];
                    nxt.KA[k] = KT[k];
                }
                for (k = 0; k < 3; k++) {
                    cen[k] = Ls * fn.e[k], cbn[k] = Ls * fn.b[k];
                    cec[k] = Ls * fc.e[k], cbc[k] = Ls * fc.b[k];
                }
                kmul(KT, cen, te);
                kmul(KT, cbn, tb);
                Uj[0] = -dot3(cec, te), Uj[1] = -dot3(cec, tb);
                Uj[2] = -dot3(cbc, te), Uj[3] = -dot3(cbc, tb);
            }
            if (j == 0)
                first = cur;
            else
                finish_fixed(w, j, &cur, &fc, hess, &fmax, &ss, &sc);
            if (!jn) {
                int k;
                for (k = 0; k < 3; k++)
                    nxt.GA[k] += first.GA[k];
                if (hess)
                    for (k = 0; k < 6; k++)
                        nxt.KA[k] += first.KA[k];
                finish_fixed(w, 0, &nxt, &f0, hess, &fmax, &ss, &sc);
            }
        }
        cur = nxt;
        fc = fn;
        memcpy(Ac, An, sizeof Ac);
    }
    {
        int g;
        for (g = 0; g < w->ng; g++)
            ss -= w->f[w->gauge[g]] * w->f[w->gauge[g]];
    }
    out.fmax = fmax, out.phi = 0.5 * ss, out.scale = sc;
    out.ok = wmin > 0 && isfinite(ss);
    if (hess) {
        w->evals_h++;
        w->hq = 1;
        if (!w->dense_now)
            w->fact = 0; /* the block factors lived in D, U */
    } else {
        w->evals_f++;
        w->hq = 0;
    }
    return out;
}

/* ------------------------------------------------------------ linear algebra */

/* The dense path: the Newton matrix over the active unknowns gathered from
   the blocks, an LDL^T without pivoting (symmetric, indefinite allowed),
   and Gaussian elimination with partial pivoting if a pivot is small. */
/* Where H(r, c) is in D (U follows D), or -1 if it is zero. */
static int hsource(const ws *w, int r, int c)
{
    const int B = w->B, n = w->n, sr = r / B, cr = r % B, sc = c / B, cc = c % B;
    if (sr == sc)
        return B * B * sr + B * cr + cc;
    if (sc == (sr + 1) % n)
        return B * B * (n + sr) + B * cr + cc;
    if (sr == (sc + 1) % n)
        return B * B * (n + sc) + B * cc + cr;
    return -1;
}

static int dense_factor(ws *w)
{
    const int na = w->na;
    double *A = w->A, *v = w->v, big = 0;
    int i, k, c;
    {
        const int *src = w->gsrc;
        for (i = 0; i < na; i++)
            for (k = 0; k <= i; k++, src++)
                A[na * i + k] = *src >= 0 ? w->D[*src] : 0;
    }
    for (i = 0; i < na; i++)
        big = fmax(big, fabs(A[na * i + i]));
    w->pivoted = 0;
    memcpy(w->A2, A, (size_t)na * na * sizeof *A);
    for (k = 0; k < na; k++) {
        const double d = A[na * k + k];
        double id;
        if (!(fabs(d) > PIVOT_TOL * big))
            goto pivot;
        id = 1 / d;
        for (i = k + 1; i < na; i++) {
            v[i] = A[na * i + k];
            A[na * i + k] *= id;
        }
        for (i = k + 1; i < na; i++) {
            const double l = A[na * i + k];
            double *Ai = A + na * i;
            for (c = k + 1; c <= i; c++)
                Ai[c] -= l * v[c];
        }
    }
    return 1;
pivot:
    /* LU with partial pivoting of the whole matrix */
    memcpy(A, w->A2, (size_t)na * na * sizeof *A);
    for (i = 0; i < na; i++)
        for (k = i + 1; k < na; k++)
            A[na * i + k] = A[na * k + i];
    w->pivoted = 1;
    for (k = 0; k < na; k++) {
        int pr = k;
        for (i = k + 1; i < na; i++)
            if (fabs(A[na * i + k]) > fabs(A[na * pr + k]))
                pr = i;
        w->perm[k] = pr;
        if (!(A[na * pr + k] != 0))
            return 0;
        if (pr != k)
            for (c = 0; c < na; c++) {
                double t = A[na * k + c];
                A[na * k + c] = A[na * pr + c];
                A[na * pr + c] = t;
            }
        for (i = k + 1; i < na; i++) {
            const double l = A[na * i + k] /= A[na * k + k];
            for (c = k + 1; c < na; c++)
                A[na * i + c] -= l * A[na * k + c];
        }
    }
    return 1;
}

/* x = H^-1 r over the active unknowns (x = 0 on the gauge). */
static void dense_solve(ws *w, const double *r, double *x)
{
    const int na = w->na;
    const double *A = w->A;
    double *v = w->v;
    int i, k;
    for (i = 0; i < na; i++)
        v[i] = r[w->act[i]];
    if (!w->pivoted) {
        for (i = 0; i < na; i++) {
            double s = v[i];
            for (k = 0; k < i; k++)
                s -= A[na * i + k] * v[k];
            v[i] = s;
        }
        for (i = 0; i < na; i++)
            v[i] /= A[na * i + i];
        for (i = na - 1; i >= 0; i--) {
            double s = v[i];
            for (k = i + 1; k < na; k++)
                s -= A[na * k + i] * v[k];
            v[i] = s;
        }
    } else {
        for (k = 0; k < na; k++) {
            const int pr = w->perm[k];
            double t = v[k];
            v[k] = v[pr], v[pr] = t;
            for (i = k + 1; i < na; i++)
                v[i] -= A[na * i + k] * v[k];
        }
        for (i = na - 1; i >= 0; i--) {
            double s = v[i];
            for (k = i + 1; k < na; k++)
                s -= A[na * i + k] * v[k];
            v[i] = s / A[na * i + i];
        }
    }
    memset(x, 0, (size_t)w->nu * sizeof *x);
    for (i = 0; i < na; i++)
        x[w->act[i]] = v[i];
}

/* The block path.  B x B blocks, row-major; the helpers are inlined with B
   a constant (4 or 2). */
#define INL static inline __attribute__((always_inline))

/* Pinv = P^-1 by Gauss-Jordan with partial pivoting; 0 if singular. */
static int binv_gj(const double *P, double *Pinv, int B)
{
    double a[4][8];
    int i, k, c;
    for (i = 0; i < B; i++)
        for (k = 0; k < B; k++) {
            a[i][k] = P[B * i + k];
            a[i][B + k] = i == k;
        }
    for (k = 0; k < B; k++) {
        int pr = k;
        double id;
        for (i = k + 1; i < B; i++)
            if (fabs(a[i][k]) > fabs(a[pr][k]))
                pr = i;
        if (!(a[pr][k] != 0))
            return 0;
        if (pr != k)
            for (c = 0; c < 2 * B; c++) {
                double t = a[k][c];
                a[k][c] = a[pr][c];
                a[pr][c] = t;
            }
        id = 1 / a[k][k];
        for (c = 0; c < 2 * B; c++)
            a[k][c] *= id;
        for (i = 0; i < B; i++)
            if (i != k) {
                const double l = a[i][k];
                for (c = 0; c < 2 * B; c++)
                    a[i][c] -= l * a[k][c];
            }
    }
    /* symmetric: the mean of the computed inverse and its transpose */
    for (i = 0; i < B; i++)
        for (k = 0; k < B; k++)
            Pinv[B * i + k] = 0.5 * (a[i][B + k] + a[k][B + i]);
    return 1;
}

/* The inverse of a symmetric 2 x 2 [a b; b c] into (r0 r1; r1 r2); 0 if
   its determinant is small beside its terms (then pivot instead). */
INL int inv2(double a, double b, double c, double *r0, double *r1, double *r2)
{
    const double det = a * c - b * b;
    double id;
    if (!(fabs(det) > PIVOT_TOL * (fabs(a * c) + b * b)))
        return 0;
    id = 1 / det;
    *r0 = c * id, *r1 = -b * id, *r2 = a * id;
    return 1;
}

/* Pinv = P^-1 for a symmetric pivot block: closed form for B = 2; for
   B = 4 by its 2 x 2 blocks, P = [A X; X^T C]:
     P^-1 = [A^-1 + Z S^-1 Z^T, -Z S^-1; -S^-1 Z^T, S^-1],
     Z = A^-1 X, S = C - X^T Z;
   Gauss-Jordan with partial pivoting where a 2 x 2 pivot is small. */
INL int binv(const double *P, double *Pinv, int B)
{
    if (B == 2) {
        if (inv2(P[0], P[1], P[3], &Pinv[0], &Pinv[1], &Pinv[3])) {
            Pinv[2] = Pinv[1];
            return 1;
        }
    } else {
        double a0, a1, a2, s0, s1, s2, z00, z01, z10, z11, S0, S1, S2, w00, w01, w10, w11;
        if (inv2(P[0], P[1], P[5], &a0, &a1, &a2)) {
            /* Z = A^-1 X, X = P[0..1][2..3] */
            z00 = a0 * P[2] + a1 * P[6], z01 = a0 * P[3] + a1 * P[7];
            z10 = a1 * P[2] + a2 * P[6], z11 = a1 * P[3] + a2 * P[7];
            S0 = P[10] - (P[2] * z00 + P[6] * z10);
            S1 = P[11] - (P[2] * z01 + P[6] * z11);
            S2 = P[15] - (P[3] * z01 + P[7] * z11);
            if (inv2(S0, S1, S2, &s0, &s1, &s2)) {
                /* W = Z S^-1 */
                w00 = z00 * s0 + z01 * s1, w01 = z00 * s1 + z01 * s2;
                w10 = z10 * s0 + z11 * s1, w11 = z10 * s1 + z11 * s2;
                Pinv[0] = a0 + w00 * z00 + w01 * z01;
                Pinv[1] = Pinv[4] = a1 + w00 * z10 + w01 * z11;
                Pinv[5] = a2 + w10 * z10 + w11 * z11;
                Pinv[2] = Pinv[8] = -w00, Pinv[3] = Pinv[12] = -w01;
                Pinv[6] = Pinv[9] = -w10, Pinv[7] = Pinv[13] = -w11;
                Pinv[10] = s0, Pinv[11] = Pinv[14] = s1, Pinv[15] = s2;
                return 1;
            }
        }
    }
    return binv_gj(P, Pinv, B);
}

/* Products of B x B blocks, written so that the innermost loop runs along
   a row (the compiler vectorises it). */

/* C = A X */
INL void bmul(const double *restrict A, const double *restrict X, double *restrict C, int B)
{
    int i, k, c;
    for (i = 0; i < B; i++) {
        double r[4];
        for (c = 0; c < B; c++)
            r[c] = A[B * i] * X[c];
        for (k = 1; k < B; k++)
            for (c = 0; c < B; c++)
                r[c] += A[B * i + k] * X[B * k + c];
        for (c = 0; c < B; c++)
            C[B * i + c] = r[c];
    }
}

/* C -= A X, or C -= A^T X if `at` */
INL void bsub(const double *restrict A, const double *restrict X, double *restrict C, int B, int at)
{
    int i, k, c;
    for (i = 0; i < B; i++) {
        double r[4];
        for (c = 0; c < B; c++)
            r[c] = C[B * i + c];
        for (k = 0; k < B; k++) {
            const double a = at ? A[B * k + i] : A[B * i + k];
            for (c = 0; c < B; c++)
                r[c] -= a * X[B * k + c];
        }
        for (c = 0; c < B; c++)
            C[B * i + c] = r[c];
    }
}

/* T = A^T */
INL void btrans(const double *A, double *T, int B)
{
    int i, k;
    for (i = 0; i < B; i++)
        for (k = 0; k < B; k++)
            T[B * i + k] = A[B * k + i];
}

/* Block elimination of the block-cyclic tridiagonal H (D_j on the
   diagonal, U_j = H(j, j+1), U_{n-1} = H(n-1, 0)), the cyclic corner
   carried as the spike C_j = H(n-1, j) of the last block row:
     P_0 = D_0, C_0 = U_{n-1}, S = D_{n-1};  for j = 0 .. n-2:
       Y_j = P_j^-1 U_j, P_{j+1} = D_{j+1} - U_j^T Y_j   (j <= n-3)
       Q_j = P_j^-1 C_j^T, S -= C_j Q_j,
       C_{j+1} = [U_{n-2}^T if j+1 = n-2] - C_j Y_j      (j <= n-3)
     P_{n-1} = S.
   In place: D_j becomes P_j^-1, U_j becomes Y_j (j <= n-3); Q_j in Qs.
   O(n) work and memory.  Returns 0 if a pivot block is singular. */
INL int block_factor_b(ws *w, int B)
{
    const int n = w->n, BB = B * B;
    double P[16], C[16], Ct[16], S[16], Y[16], T[16], *D = w->D, *U = w->U, *Qs = w->Qs;
    int j, k;
    memcpy(P, D, BB * sizeof *P);
    memcpy(C, U + BB * (n - 1), BB * sizeof *C);
    memcpy(S, D + BB * (n - 1), BB * sizeof *S);
    for (j = 0; j <= n - 2; j++) {
        double *Pinv = D + BB * j, *Qj = Qs + BB * j;
        if (!binv(P, Pinv, B))
            return 0;
        btrans(C, Ct, B);
        bmul(Pinv, Ct, Qj, B);
        bsub(C, Qj, S, B, 0);
        if (j <= n - 3) {
            double *Uj = U + BB * j;
            bmul(Pinv, Uj, Y, B);
            memcpy(P, D + BB * (j + 1), BB * sizeof *P);
            bsub(Uj, Y, P, B, 1);
            memcpy(Uj, Y, BB * sizeof *Y);
            bmul(C, Y, T, B);
            if (j + 1 == n - 2) {
                const double *Un = U + BB * (n - 2);
                int i;
                for (i = 0; i < B; i++)
                    for (k = 0; k < B; k++)
                        C[B * i + k] = Un[B * k + i] - T[B * i + k];
            } else {
                for (k = 0; k < BB; k++)
                    C[k] = -T[k];
            }
        }
    }
    /* S = D_{n-1} - sum_j C_j P_j^-1 C_j^T, symmetric up to round-off */
    for (j = 0; j < B; j++)
        for (k = 0; k < j; k++)
            S[B * j + k] = S[B * k + j] = 0.5 * (S[B * j + k] + S[B * k + j]);
    return binv(S, D + BB * (n - 1), B);
}

/* x = H^-1 r with block_factor's factors:
     y_0 = r_0, y_{j+1} = r_{j+1} - Y_j^T y_j, y_{n-1} = r_{n-1} - sum_j Q_j^T y_j,
     x_{n-1} = P^-1 y_{n-1}, x_j = P_j^-1 y_j - Y_j x_{j+1} - Q_j x_{n-1}
   (no Y term for j = n-2, whose coupling to n-1 is in the spike). */
INL void block_solve_b(ws *w, const double *r, double *x, int B)
{
    const int n = w->n, BB = B * B;
    const double *D = w->D, *U = w->U, *Qs = w->Qs;
    double last[4] = { 0, 0, 0, 0 }, *xl = x + B * (n - 1);
    int j, i, k;
    memcpy(x, r, (size_t)B * n * sizeof *x);
    for (j = 0; j <= n - 2; j++) {
        const double *yj = x + B * j, *Qj = Qs + BB * j;
        for (k = 0; k < B; k++)
            for (i = 0; i < B; i++)
                last[i] += yj[k] * Qj[B * k + i];
        if (j <= n - 3) {
            const double *Yj = U + BB * j;
            double *yn = x + B * (j + 1);
            for (k = 0; k < B; k++)
                for (i = 0; i < B; i++)
                    yn[i] -= yj[k] * Yj[B * k + i];
        }
    }
    {
        double y[4];
        const double *Pinv = D + BB * (n - 1);
        for (i = 0; i < B; i++)
            y[i] = xl[i] - last[i];
        for (i = 0; i < B; i++)
            xl[i] = 0;
        for (k = 0; k < B; k++)
            for (i = 0; i < B; i++)
                xl[i] += y[k] * Pinv[B * k + i]; /* P^-1 is symmetric */
    }
    for (j = n - 2; j >= 0; j--) {
        const double *Pinv = D + BB * j, *Qj = Qs + BB * j;
        double y[4], s[4], *xj = x + B * j;
        for (i = 0; i < B; i++)
            y[i] = xj[i], s[i] = 0;
        for (k = 0; k < B; k++)
            for (i = 0; i < B; i++)
                s[i] += y[k] * Pinv[B * k + i];
        for (i = 0; i < B; i++)
            for (k = 0; k < B; k++)
                s[i] -= Qj[B * i + k] * xl[k];
        if (j <= n - 3) {
            const double *Yj = U + BB * j, *xn = x + B * (j + 1);
            for (i = 0; i < B; i++)
                for (k = 0; k < B; k++)
                    s[i] -= Yj[B * i + k] * xn[k];
        }
        for (i = 0; i < B; i++)
            xj[i] = s[i];
    }
}

/* The gauge in the blocks: a held unknown's row and column become the
   identity's, so that it stays where it is and the matrix is regular. */
static void block_gauge(ws *w)
{
    const int B = w->B, BB = B * B, n = w->n;
    int g, k;
    for (g = 0; g < w->ng; g++) {
        const int j = w->gauge[g] / B, c = w->gauge[g] % B, jp = (j + n - 1) % n;
        double *Dj = w->D + BB * j, *Uj = w->U + BB * j, *Up = w->U + BB * jp;
        for (k = 0; k < B; k++) {
            Dj[B * c + k] = Dj[B * k + c] = 0;
            Uj[B * c + k] = 0; /* row c of H(j, j+1) */
            Up[B * k + c] = 0; /* column c of H(j-1, j) */
        }
        Dj[B * c + c] = 1;
    }
}

static int block_factor4(ws *w)
{
    return block_factor_b(w, 4);
}
static int block_factor2(ws *w)
{
    return block_factor_b(w, 2);
}
static void block_solve4(ws *w, const double *r, double *x)
{
    block_solve_b(w, r, x, 4);
}
static void block_solve2(ws *w, const double *r, double *x)
{
    block_solve_b(w, r, x, 2);
}

/* Factorises the Hessian held in D, U; returns 0 if it is singular. */
static int factor(ws *w)
{
    const size_t nb = 2 * (size_t)w->B * w->B * w->n;
    w->factors++;
    w->dense_now = w->dense;
    if (w->dense)
        return w->fact = dense_factor(w);
    if (w->Dsave)
        memcpy(w->Dsave, w->D, nb * sizeof *w->D);
    block_gauge(w);
    w->hq = 0;
    w->fact = w->B == 4 ? block_factor4(w) : block_factor2(w);
    if (!w->fact && w->Dsave) {
        /* a singular pivot block: pivot across the whole matrix */
        memcpy(w->D, w->Dsave, nb * sizeof *w->D);
        w->hq = 1;
        w->dense_now = 1;
        w->fact = dense_factor(w);
    }
    return w->fact;
}

/* x = H^-1 r (r is zeroed on the gauge first). */
static void solve(ws *w, double *r, double *x)
{
    int g;
    for (g = 0; g < w->ng; g++)
        r[w->gauge[g]] = 0;
    if (w->dense_now)
        dense_solve(w, r, x);
    else if (w->B == 4)
        block_solve4(w, r, x);
    else
        block_solve2(w, r, x);
}

/* ------------------------------------------------------------ Newton */

/* q (4 n) plus t dx (over the unknowns) into out. */
static void q_step(const ws *w, const double *q, double t, const double *dx, double *out)
{
    int j;
    if (w->B == 4) {
        for (j = 0; j < 4 * w->n; j++)
            out[j] = q[j] + t * dx[j];
    } else {
        for (j = 0; j < w->n; j++) {
            out[4 * j] = q[4 * j], out[4 * j + 1] = q[4 * j + 1];
            out[4 * j + 2] = q[4 * j + 2] + t * dx[2 * j];
            out[4 * j + 3] = q[4 * j + 3] + t * dx[2 * j + 1];
        }
    }
}

/* The loads of the step at load factor lam (applied as lam times lv):
   Example 3's turning forces from the tops of the equilibrium q. */
static void set_loads(ws *w, const double *q, double lam)
{
    const problem *p = w->p;
    int j;
    w->lam = lam;
    for (j = 0; j < w->n; j++) {
        double *l = w->lv + 8 * j, F[3] = { p->F[0], p->F[1], p->F[2] };
        if (p->turning) {
            frm fr;
            double A[3], th;
            mkframe(q[4 * j + 2], q[4 * j + 3], &fr);
            top_of(q + 4 * j, &fr, p->Ls, A);
            th = atan2(A[1], A[0]) + p->turn_off;
            F[0] = p->turn_mag * cos(th), F[1] = p->turn_mag * sin(th), F[2] = 0;
        }
        l[0] = F[0], l[1] = F[1], l[2] = F[2];
        l[3] = p->at * F[0], l[4] = p->at * F[1], l[5] = p->at * F[2];
        l[6] = p->per_strut ? p->per_strut[j][0] : p->Me;
        l[7] = p->per_strut ? p->per_strut[j][1] : p->Mb;
    }
}

/* The round-off floor of the residual at q: how far max |f_i| moves when
   every coordinate of every strut end moves by a relative DBL_EPSILON,
   which is as close as a state in double precision comes to an
   equilibrium.  A tie's tension t = k (w - w0) then moves by up to
   k eps (|p| + |r|), and a strut's angle residual by Ls times the sum over
   the ties at its top (T_{j-1}, T_j, L_j).  In the prisms of bench_scale
   the ring ties are 2 R sin(pi/n) long at a fixed R, so this grows like n
   (scripts/bench_scale.c). */
static double roundoff_floor(const ws *w, const double *q)
{
    const problem *p = w->p;
    const int n = w->n;
    double worst = 0, *nrm = w->qt; /* |A_j| then |E_j|, scratch */
    int j;
    for (j = 0; j < n; j++) {
        frm fr;
        double A[3];
        mkframe(q[4 * j + 2], q[4 * j + 3], &fr);
        top_of(q + 4 * j, &fr, p->Ls, A);
        nrm[2 * j] = sqrt(dot3(A, A));
        nrm[2 * j + 1] = hypot(q[4 * j], q[4 * j + 1]);
    }
    for (j = 0; j < n; j++) {
        const int jn = (j + 1) % n, jp = (j + n - 1) % n;
        const double top = p->kT * (nrm[2 * jp] + 2 * nrm[2 * j] + nrm[2 * jn]) +
                           p->kL * (nrm[2 * j] + nrm[2 * jn + 1]);
        worst = fmax(worst, p->Ls * top);
    }
    return DBL_EPSILON * worst;
}

typedef struct {
    int iterations, converged;
    double fmax, scale; /* at the final state of the step */
} step_info;

/* Newton's method on f(q) = 0 over the unknowns at the current loads, from
   q: a full step, cut to the step limit and then halved until the merit
   1/2 |f|^2 falls by the Armijo test.  Converged when max |f_i| over the
   free coordinates (the held gauge ones included) is at most ftol times
   the yardstick, or at most the round-off floor where that is larger
   (large prisms: roundoff_floor).  At the end D, U (or A) hold the Hessian at
   the final q, not factorised. */
static step_info newton(ws *w, double *q)
{
    step_info si = { 0, 0, 0, 0 };
    ev e;
    w->fact = 0; /* a factorisation of the step before is stale */
    e = eval(w, q, 1);
    const double lmax = MAX_LENGTH_STEP * w->p->Ls;
    int it;
    for (it = 0;; it++) {
        const double tol = fmax(w->ftol * e.scale, w->floor);
        double t = 1, lim = 1;
        int i;
        si.fmax = e.fmax, si.scale = e.scale, si.iterations = it;
        if (!e.ok)
            return si;
        if (e.fmax <= tol) {
            si.converged = 1;
            return si;
        }
        if (it >= MAX_ITER)
            return si;
        if (!w->hq)
            e = eval(w, q, 1);
        if (!factor(w))
            return si;
        memcpy(w->r, w->f, (size_t)w->nu * sizeof *w->r);
        solve(w, w->r, w->dx);
        w->iters++;
        for (i = 0; i < w->nu; i++) {
            const double cap = (w->B == 2 || i % 4 >= 2) ? MAX_ANGLE_STEP : lmax;
            const double d = fabs(w->dx[i]);
            if (!isfinite(d))
                return si;
            if (d * lim > cap)
                lim = cap / d;
        }
        for (;;) {
            /* a trial that quadratic convergence says will converge is
               evaluated without the Hessian: it will not be needed there,
               and the factorisation held serves the next tangent */
            const int hess = !(t * lim == 1 && w->cq > 0 && w->cq * e.fmax * e.fmax <= tol);
            ev et;
            q_step(w, q, t * lim, w->dx, w->qt);
            et = eval(w, w->qt, hess);
            if (et.ok && et.phi <= (1 - 2 * LS_ARMIJO * t * lim) * e.phi) {
                /* (at the round-off floor the ratio overstates the
                   constant, which errs towards evaluating the Hessian) */
                if (t * lim == 1)
                    w->cq = et.fmax / (e.fmax * e.fmax);
                memcpy(q, w->qt, 4 * (size_t)w->n * sizeof *q);
                e = et;
                break;
            }
            w->backtracks++;
            t *= 0.5;
            if (t < LS_MIN) {
                /* the merit cannot fall: at the round-off floor, or lost */
                si.iterations = it + 1;
                return si;
            }
        }
    }
}

/* ------------------------------------------------------------ the path */

/* The tangent of the path at the equilibrium q of the current step,
   towards the next step's loads (load factor lam_next): the Newton step
   dq = H^-1 f(q; next loads) from q, divided by the load increment, into
   tan.  For dead loads f(q; next) = f(q) + (lam_next - lam) g(q), g the
   generalized full load at q (kept by eval); a turning load changes its
   direction and is evaluated anew.  Returns 0 if H is singular. */
static int tangent(ws *w, double *q, double lam_next, double *tan)
{
    const double h = lam_next - w->lam;
    int j;
    /* the factorisation of the last Newton step, at the iterate before q,
       serves (the tangent's error is of the order of that last step);
       else the Hessian at q */
    if (!w->fact) {
        if (!w->hq)
            eval(w, q, 1);
        if (!factor(w))
            return 0;
    }
    if (w->p->turning) {
        set_loads(w, q, lam_next);
        eval(w, q, 0);
        memcpy(w->r, w->f, (size_t)w->nu * sizeof *w->r);
    } else {
        for (j = 0; j < w->n; j++) {
            const double *l = w->lv + 8 * j, *g = w->gl + 2 * j;
            double *r = w->r + w->B * j;
            const double *f = w->f + w->B * j;
            if (w->B == 4) {
                r[0] = f[0] + h * l[0];
                r[1] = f[1] + h * l[1];
                r[2] = f[2] + h * (g[0] + l[6]);
                r[3] = f[3] + h * (g[1] + l[7]);
            } else {
                r[0] = f[0] + h * (g[0] + l[6]);
                r[1] = f[1] + h * (g[1] + l[7]);
            }
        }
    }
    solve(w, w->r, tan);
    for (j = 0; j < w->nu; j++)
        tan[j] /= h;
    return 1;
}

/* The start of step s (s >= 1) from the equilibria before it (hist[0] =
   q_{s-1}, hist[1] = q_{s-2}, ...) and the tangents tan[0] at q_{s-1},
   tan[1] at q_{s-2}, load increment h:
     none       q_{s-1}
     secant     2 q_{s-1} - q_{s-2}
     quadratic  3 q_{s-1} - 3 q_{s-2} + q_{s-3}
     tangent    q_{s-1} + h t_{s-1}                        (Euler)
     hermite    5 q_{s-2} + 2h t_{s-2} - 4 q_{s-1} + 4h t_{s-1}
                (the cubic through both equilibria with both tangents,
                error O(h^4); at step 1 the tangent's)
   each falling back to the lower orders while the history is short.  Only
   the unknowns move: a fixed or held coordinate keeps its value exactly
   (extrapolated, its round-off would grow, by 5 a step for hermite). */
static void predict(ws *w, int s, double h, double *q)
{
    const double *q1 = w->hist[0], *q2 = w->hist[1], *q3 = w->hist[2];
    const double *t1 = w->tan[0], *t2 = w->tan[1];
    int i, g, pr = w->predictor;
    if (pr == PRED_QUADRATIC && s < 3)
        pr = PRED_SECANT;
    if (pr == PRED_SECANT && s < 2)
        pr = PRED_NONE;
    if (pr == PRED_HERMITE && s < 2)
        pr = PRED_TANGENT;
    memcpy(q, q1, 4 * (size_t)w->n * sizeof *q);
    if (pr == PRED_NONE)
        return;
    for (i = 0; i < w->nu; i++) {
        const int k = w->B == 4 ? i : 4 * (i / 2) + 2 + i % 2;
        for (g = 0; g < w->ng && w->gauge[g] != i; g++)
            ;
        if (g < w->ng)
            continue;
        if (pr == PRED_SECANT)
            q[k] = 2 * q1[k] - q2[k];
        else if (pr == PRED_QUADRATIC)
            q[k] = 3 * q1[k] - 3 * q2[k] + q3[k];
        else if (pr == PRED_TANGENT)
            q[k] = q1[k] + h * t1[i];
        else
            q[k] = 5 * q2[k] - 4 * q1[k] + h * (2 * t2[i] + 4 * t1[i]);
    }
}

typedef struct {
    double yin[4];
    double yin_wall, yin_cpu; /* seconds spent in Yin's solve */
    int converged, failed_step;
    double worst_rel, final_rel; /* max |f| / scale: the largest over the path, the last */
} path_result;

/* Yin's state, then the load path in p->steps steps; q ends at the final
   state; per-step records into steps (may be NULL). */
static path_result run_path(ws *w, double *q, step_info *steps)
{
    const problem *p = w->p;
    const int N = p->steps, nq = 4 * w->n;
    const int use_tan = w->predictor == PRED_TANGENT || w->predictor == PRED_HERMITE;
    path_result pr;
    int s;
    double t0 = now(), c0 = cpu();
    memset(&pr, 0, sizeof pr);
    pr.converged = 1;
    if (!yin(p, q, pr.yin)) {
        pr.converged = 0;
        return pr;
    }
    pr.yin_wall = now() - t0, pr.yin_cpu = cpu() - c0;
    w->floor = roundoff_floor(w, q);
    w->hq = w->fact = 0;
    w->cq = 0;
    set_loads(w, q, 0);
    if (use_tan) {
        /* the tangent at Yin's state: its Hessian */
        eval(w, q, 1);
        if (!tangent(w, q, 1.0 / N, w->tan[0])) {
            pr.converged = 0;
            return pr;
        }
    }
    for (s = 1; s <= N; s++) {
        const double lam = (double)s / N;
        step_info si;
        double *t;
        /* history: hist[0] = q_{s-1} */
        t = w->hist[2], w->hist[2] = w->hist[1], w->hist[1] = w->hist[0], w->hist[0] = t;
        memcpy(w->hist[0], q, nq * sizeof *q);
        set_loads(w, q, lam);
        predict(w, s, 1.0 / N, q);
        si = newton(w, q);
        if (steps)
            steps[s - 1] = si;
        pr.final_rel = si.fmax / si.scale;
        pr.worst_rel = fmax(pr.worst_rel, pr.final_rel);
        if (!si.converged) {
            pr.converged = 0;
            pr.failed_step = s;
            return pr;
        }
        if (use_tan && s < N) {
            t = w->tan[1], w->tan[1] = w->tan[0], w->tan[0] = t;
            if (!tangent(w, q, (double)(s + 1) / N, w->tan[0])) {
                pr.converged = 0;
                pr.failed_step = s;
                return pr;
            }
        }
    }
    return pr;
}

/* ------------------------------------------------------------ driver */

static void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p) {
        fprintf(stderr, "ref_prism: out of memory\n");
        exit(2);
    }
    return p;
}

/* Allocates everything the path needs: nothing is allocated inside it. */
static void ws_init(ws *w, const problem *p, int solver, int predictor, double ftol)
{
    const int n = p->n;
    int i, k;
    memset(w, 0, sizeof *w);
    w->p = p, w->n = n, w->B = p->fixed_bases ? 2 : 4, w->nu = w->B * n;
    w->predictor = predictor, w->ftol = ftol;
    if (!p->fixed_bases) {
        /* free bases, loads without net horizontal force or moment about
           z: the planar rigid motions are held by a_1, b_1 (translation)
           and b of the strut opposite (rotation about the first base) */
        w->ng = 3;
        w->gauge[0] = 0, w->gauge[1] = 1, w->gauge[2] = 4 * (n / 2) + 1;
    }
    w->na = w->nu - w->ng;
    w->dense = solver == 1;
    w->lv = xcalloc(8 * (size_t)n, sizeof *w->lv);
    w->q = xcalloc(4 * (size_t)n, sizeof *w->q);
    w->f = xcalloc((size_t)w->nu, sizeof *w->f);
    w->gl = xcalloc(2 * (size_t)n, sizeof *w->gl);
    w->D = xcalloc(2 * (size_t)w->B * w->B * n, sizeof *w->D);
    w->U = w->D + (size_t)w->B * w->B * n;
    w->dx = xcalloc((size_t)w->nu, sizeof *w->dx);
    w->r = xcalloc((size_t)w->nu, sizeof *w->r);
    w->qt = xcalloc(4 * (size_t)n, sizeof *w->qt);
    for (i = 0; i < 3; i++)
        w->hist[i] = xcalloc(4 * (size_t)n, sizeof *w->hist[i]);
    for (i = 0; i < 2; i++)
        w->tan[i] = xcalloc((size_t)w->nu, sizeof *w->tan[i]);
    if (w->dense || (solver == 0 && w->na <= DENSE_FALLBACK_MAX)) {
        if (!w->dense)
            w->Dsave = xcalloc(2 * (size_t)w->B * w->B * n, sizeof *w->Dsave);
        w->act = xcalloc((size_t)w->na, sizeof *w->act);
        for (i = 0, k = 0; i < w->nu; i++) {
            int g, held = 0;
            for (g = 0; g < w->ng; g++)
                held |= w->gauge[g] == i;
            if (!held)
                w->act[k++] = i;
        }
        w->gsrc = xcalloc((size_t)w->na * (w->na + 1) / 2, sizeof *w->gsrc);
        for (i = 0, k = 0; i < w->na; i++) {
            int c;
            for (c = 0; c <= i; c++)
                w->gsrc[k++] = hsource(w, w->act[i], w->act[c]);
        }
        w->A = xcalloc((size_t)w->na * w->na, sizeof *w->A);
        w->A2 = xcalloc((size_t)w->na * w->na, sizeof *w->A2);
        w->v = xcalloc((size_t)w->na, sizeof *w->v);
        w->perm = xcalloc((size_t)w->na, sizeof *w->perm);
    }
    if (!w->dense)
        w->Qs = xcalloc((size_t)w->B * w->B * n, sizeof *w->Qs);
}

static void ws_free(ws *w)
{
    int i;
    free(w->lv), free(w->q), free(w->f), free(w->gl), free(w->D), free(w->gsrc);
    free(w->dx), free(w->r), free(w->qt), free(w->Qs);
    for (i = 0; i < 3; i++)
        free(w->hist[i]);
    for (i = 0; i < 2; i++)
        free(w->tan[i]);
    free(w->act), free(w->A), free(w->A2), free(w->v), free(w->perm), free(w->Dsave);
}

/* The final state as JSON: per step the iterations and the residual, then
   q, the bases, tops, tie lengths and tensions (the library's tie order:
   T_1..T_n, B_1..B_n, L_1..L_n). */
static void print_state(const ws *w, const path_result *pr, const step_info *st, const double *q)
{
    const problem *p = w->p;
    const int n = p->n;
    int j, s, fam;
    printf("{\n  \"problem\": \"%s\",\n  \"n\": %d,\n  \"steps\": %d,\n", p->name, n, p->steps);
    printf("  \"predictor\": \"%s\",\n  \"solver\": \"%s\",\n  \"ftol\": %.3g,\n",
           pred_names[w->predictor], w->dense ? "dense" : "block", w->ftol);
    printf("  \"converged\": %s,\n  \"roundoff_floor\": %.3g,\n", pr->converged ? "true" : "false",
           w->floor);
    printf("  \"yin\": {\"R_B\": %.17g, \"R_T\": %.17g, \"L\": %.17g, \"H\": %.17g},\n", pr->yin[0],
           pr->yin[1], pr->yin[2], pr->yin[3]);
    printf("  \"path\": [\n");
    for (s = 0; s < p->steps && (pr->converged || s < pr->failed_step); s++)
        printf("    {\"load_factor\": %.17g, \"iterations\": %d, \"converged\": %s, "
               "\"residual_max\": %.6g, \"residual_scale\": %.17g, \"relative\": %.3g}%s\n",
               (double)(s + 1) / p->steps, st[s].iterations, st[s].converged ? "true" : "false",
               st[s].fmax, st[s].scale, st[s].fmax / st[s].scale,
               s + 1 < p->steps && (pr->converged || s + 1 < pr->failed_step) ? "," : "");
    printf("  ],\n  \"q\": [\n");
    for (j = 0; j < n; j++)
        printf("    [%.17g, %.17g, %.17g, %.17g]%s\n", q[4 * j], q[4 * j + 1], q[4 * j + 2],
               q[4 * j + 3], j + 1 < n ? "," : "");
    printf("  ],\n  \"E\": [\n");
    for (j = 0; j < n; j++)
        printf("    [%.17g, %.17g, 0]%s\n", q[4 * j], q[4 * j + 1], j + 1 < n ? "," : "");
    printf("  ],\n  \"A\": [\n");
    for (j = 0; j < n; j++) {
        frm fr;
        double A[3];
        mkframe(q[4 * j + 2], q[4 * j + 3], &fr);
        top_of(q + 4 * j, &fr, p->Ls, A);
        printf("    [%.17g, %.17g, %.17g]%s\n", A[0], A[1], A[2], j + 1 < n ? "," : "");
    }
    printf("  ],\n  \"ties\": [\n");
    for (fam = 0; fam < 3; fam++)
        for (j = 0; j < n; j++) {
            const int jn = (j + 1) % n;
            frm fa, fb;
            double Aj[3], An[3], En[3] = { q[4 * jn], q[4 * jn + 1], 0 }, F[3], len, k, w0;
            const double Ej[3] = { q[4 * j], q[4 * j + 1], 0 };
            const double *x, *y;
            mkframe(q[4 * j + 2], q[4 * j + 3], &fa);
            mkframe(q[4 * jn + 2], q[4 * jn + 3], &fb);
            top_of(q + 4 * j, &fa, p->Ls, Aj);
            top_of(q + 4 * jn, &fb, p->Ls, An);
            if (fam == 0)
                x = Aj, y = An, k = p->kT, w0 = p->T0;
            else if (fam == 1)
                x = Ej, y = En, k = p->kB, w0 = p->B0;
            else
                x = Aj, y = En, k = p->kL, w0 = p->L0;
            len = tie3(x, y, k, w0, F, NULL);
            printf("    {\"name\": \"%c%d\", \"length\": %.17g, \"tension\": %.17g}%s\n",
                   "TBL"[fam], j + 1, len, k * (len - w0), fam == 2 && j + 1 == n ? "" : ",");
        }
    printf("  ]\n}\n");
}

static void usage(FILE *out)
{
    fprintf(out, "usage: ref_prism [--steps N] [--ftol X] [--predictor none|secant|quadratic|"
                 "tangent|hermite|auto]\n"
                 "                 [--solver auto|dense|block] [--reps R] [--problem-json "
                 "[--lib-ftol X]]\n"
                 "                 example1 | example2 | example3 | prism N\n");
}

int main(int argc, char **argv)
{
    problem p;
    ws w;
    int a = 1, reps = 0, solver = 0, predictor = PRED_AUTO, steps = 0, as_json = 0, n_arg = 0;
    double ftol = 1e-14, lib_ftol = 0;
    const char *name;
    for (; a < argc && !strncmp(argv[a], "--", 2); a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(o, "--problem-json")) {
            as_json = 1;
        } else if (!v) {
            usage(stderr);
            return 2;
        } else if (!strcmp(o, "--steps") && (steps = atoi(v)) >= 1 && steps <= NMAX_STEPS) {
            a++;
        } else if (!strcmp(o, "--ftol") && sscanf(v, "%lf", &ftol) == 1 && ftol > 0) {
            a++;
        } else if (!strcmp(o, "--lib-ftol") && sscanf(v, "%lf", &lib_ftol) == 1 && lib_ftol > 0) {
            a++;
        } else if (!strcmp(o, "--reps") && (reps = atoi(v)) >= 1) {
            a++;
        } else if (!strcmp(o, "--solver") &&
                   (!strcmp(v, "auto") || !strcmp(v, "dense") || !strcmp(v, "block"))) {
            solver = !strcmp(v, "dense") ? 1 : !strcmp(v, "block") ? 2 : 0;
            a++;
        } else if (!strcmp(o, "--predictor")) {
            for (predictor = 0; predictor < 6 && strcmp(v, pred_names[predictor]); predictor++)
                ;
            if (predictor == 6) {
                usage(stderr);
                return 2;
            }
            a++;
        } else {
            usage(stderr);
            return 2;
        }
    }
    if (a >= argc) {
        usage(stderr);
        return 2;
    }
    name = argv[a];
    if (!strcmp(name, "prism") && (a + 1 >= argc || (n_arg = atoi(argv[a + 1])) < 3)) {
        usage(stderr);
        return 2;
    }
    if (!preset(name, n_arg, &p)) {
        usage(stderr);
        return 2;
    }
    if (steps)
        p.steps = steps;
    if (as_json) {
        write_problem_json(&p, lib_ftol, stdout);
        return 0;
    }
    if (predictor == PRED_AUTO)
        /* measured (docs/benchmarks.md): the cubic through the last two
           equilibria and their tangents for dead loads; Example 3's turning
           load is set from the previous step's tops, so that the tangents of
           two steps belong to different loads, and there the cubic lands
           on another equilibrium: the tangent alone */
        predictor = p.turning ? PRED_TANGENT : PRED_HERMITE;
    ws_init(&w, &p, solver, predictor, ftol);
    {
        step_info *st = xcalloc((size_t)p.steps, sizeof *st);
        const int R = reps ? reps : 1;
        double *tw = xcalloc((size_t)R, sizeof *tw), *tc = xcalloc((size_t)R, sizeof *tc);
        double *pc = xcalloc((size_t)R, sizeof *pc), *yc = xcalloc((size_t)R, sizeof *yc);
        path_result pr;
        int r;
        memset(&pr, 0, sizeof pr);
        for (r = 0; r < R; r++) {
            double t0, c0;
            w.iters = w.evals_h = w.evals_f = w.factors = w.backtracks = 0;
            t0 = now(), c0 = cpu();
            pr = run_path(&w, w.q, st);
            tw[r] = now() - t0, tc[r] = cpu() - c0;
            yc[r] = pr.yin_cpu, pc[r] = tc[r] - pr.yin_cpu;
        }
        if (!reps) {
            print_state(&w, &pr, st, w.q);
        } else {
            /* one line; the times are medians over the R runs (microseconds) */
            double wmin, wmax, wmed, cmed, pmed, ymed;
            wmed = median_range(tw, R, &wmin, &wmax);
            cmed = median(tc, R), pmed = median(pc, R), ymed = median(yc, R);
            printf("# problem n steps predictor solver iterations evals_hess evals_grad "
                   "factorisations wall_us wall_min_us wall_max_us cpu_us path_cpu_us "
                   "yin_cpu_us ns_per_strut_iter final_rel worst_rel floor_rel peak_MB\n");
            printf("%s %d %d %s %s %ld %ld %ld %ld %.3f %.3f %.3f %.3f %.3f %.3f %.1f %.3g %.3g "
                   "%.3g %.1f%s\n",
                   p.name, p.n, p.steps, pred_names[w.predictor], w.dense ? "dense" : "block",
                   w.iters, w.evals_h, w.evals_f, w.factors, 1e6 * wmed, 1e6 * wmin, 1e6 * wmax,
                   1e6 * cmed, 1e6 * pmed, 1e6 * ymed,
                   1e9 * pmed / (double)(w.iters ? w.iters : 1) / p.n, pr.final_rel, pr.worst_rel,
                   st[p.steps - 1].scale > 0 ? w.floor / st[p.steps - 1].scale : 0, peak_mb(),
                   pr.converged ? "" : " NOT-CONVERGED");
        }
        if (!pr.converged)
            fprintf(stderr, "ref_prism: %s: %s at step %d (relative residual %.3g)\n", p.name,
                    pr.failed_step ? "not converged" : "Yin's equations have no solution",
                    pr.failed_step, pr.final_rel);
        free(st), free(tw), free(tc), free(pc), free(yc);
        ws_free(&w);
        return pr.converged ? 0 : 1;
    }
}
