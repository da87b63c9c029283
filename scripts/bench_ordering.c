/* SPDX-License-Identifier: MIT */
/* The fill-reducing ordering of the sparse LDL^T on the grids of
   scripts/bench_nodes.c (docs/scaling.md "Orderings"): the Hessian of the
   grid of tests/grid_nodes.h at its start under half its load (5 N down at
   every top), shifted by 1e-3 of its largest |entry| so that it is
   positive definite and LL^T exists too, analysed and factorised by
   CHOLMOD with AMD (the library's choice, src/linalg/sparse_cholmod.c),
   METIS' nested dissection and CHOLMOD's NESDIS, each simplicial (LDL^T,
   the library's) and supernodal (LL^T).

     bench_ordering [--strip] NX [REPEATS]

   A square grid NX x NX, or with --strip NX x 2.  Prints one line per
   ordering and factorisation: nnz(L) per coordinate, the CPU time of the
   symbolic analysis and the median over REPEATS (default 3) of the numeric
   factorisation's. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <suitesparse/cholmod.h>

#include "../tests/grid_nodes.h"
#include "bench_util.h"
#include "physics/energy_sparse.h"
#include "tsg.h"

int main(int argc, char **argv)
{
    static const int orders[3] = { CHOLMOD_AMD, CHOLMOD_METIS, CHOLMOD_NESDIS };
    static const char *names[3] = { "amd", "metis", "nesdis" };
    size_t nx, ny, nq, k, c;
    int strip = 0, a = 1, reps = 3, o, sup, r;
    tsg_model *m;
    tsg_sparse_hessian *h;
    double *q, *lv, *g, big = 0, *t;
    if (a < argc && !strcmp(argv[a], "--strip"))
        strip = 1, a++;
    if (a >= argc) {
        fprintf(stderr, "usage: bench_ordering [--strip] NX [REPEATS]\n");
        return 2;
    }
    nx = (size_t)atol(argv[a]);
    ny = strip ? 2 : nx;
    if (a + 1 < argc && atoi(argv[a + 1]) > 0)
        reps = atoi(argv[a + 1]);
    m = grid_model(nx, ny, 5.0);
    if (!m || tsg_model_finalise(m, NULL, 0) != TSG_OK)
        return 1;
    nq = tsg_model_nq(m);
    q = calloc(nq + 1, sizeof *q), g = calloc(nq + 1, sizeof *g);
    lv = calloc(TSG_LV * tsg_model_nbodies(m) + 1, sizeof *lv);
    t = calloc((size_t)reps, sizeof *t);
    h = tsg_sparse_hessian_alloc(m);
    if (!q || !g || !lv || !t || !h || tsg_model_start_state(m, q) != TSG_OK ||
        tsg_model_load_vector(m, 0.5, q, lv) != TSG_OK ||
        tsg_sparse_assemble(m, lv, q, h, NULL, g) != TSG_OK)
        return 1;
    for (k = 0; k < h->lower.nnz; k++)
        big = fmax(big, fabs(h->lower.val[k]));
    printf("# grid %zux%zu, %zu members, %zu coordinates, nnz(tril H) %zu\n", nx, ny,
           grid_members(nx, ny), nq, h->lower.nnz);
    printf("# ordering factorisation nnz(L)/coord analyse_s factorise_s status\n");
    for (o = 0; o < 3; o++)
        for (sup = 0; sup < 2; sup++) {
            cholmod_common cc;
            cholmod_sparse *A;
            cholmod_factor *L;
            double t0;
            cholmod_start(&cc);
            cc.print = 0;
            A = cholmod_allocate_sparse(nq, nq, h->lower.nnz, 1, 1, -1, CHOLMOD_REAL, &cc);
            if (!A)
                return 1;
            memcpy(A->p, h->lower.colptr, (nq + 1) * sizeof *h->lower.colptr);
            memcpy(A->i, h->lower.rowind, h->lower.nnz * sizeof *h->lower.rowind);
            memcpy(A->x, h->lower.val, h->lower.nnz * sizeof *h->lower.val);
            for (c = 0; c < nq; c++)
                ((double *)A->x)[h->lower.colptr[c]] += 1e-3 * big;
            cc.nmethods = 1;
            cc.method[0].ordering = orders[o];
            cc.postorder = 1;
            cc.supernodal = sup ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
            cc.final_ll = sup;
            t0 = cpu();
            L = cholmod_analyze(A, &cc);
            t0 = cpu() - t0;
            for (r = 0; L && r < reps; r++) {
                double t1 = cpu();
                cholmod_factorize(A, L, &cc);
                t[r] = cpu() - t1;
            }
            printf("%-8s %-11s %8.1f %9.3f %11.4f %s\n", names[o],
                   sup ? "supernodal" : "simplicial", L ? cc.lnz / (double)nq : 0, t0,
                   L ? median(t, reps) : 0,
                   L && cc.status == CHOLMOD_OK && L->minor == nq ? "ok" : "FAILED");
            cholmod_free_factor(&L, &cc);
            cholmod_free_sparse(&A, &cc);
            cholmod_finish(&cc);
        }
    tsg_sparse_hessian_free(h);
    tsg_model_free(m);
    free(q), free(g), free(lv), free(t);
    return 0;
}
