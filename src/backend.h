/* Private: the one interface every solver backend implements.  A backend
   finds the equilibrium of one load step: it moves the active coordinates of
   q (the free ones minus those held to fix a rigid-motion gauge) and leaves
   the others as they are. */
#ifndef TSG_BACKEND_H
#define TSG_BACKEND_H

#include "tsg_model.h"
#include "tsg_solve.h"

typedef struct {
    int iterations;      /* iterations taken */
    double residual_max; /* largest |f_i| over the active coordinates at the end */
    double scale;        /* the yardstick of tsg_options.ftol at the end */
    char reason[128];    /* why it stopped without converging ("" if it did) */
} tsg_backend_info;

typedef struct {
    const char *name;
    /* workspace for the model's structure, allocated once per solve */
    void *(*alloc)(const tsg_model *model);
    void (*free)(void *ws);
    /* TSG_OK when converged to options->ftol; TSG_ENOCONV (or TSG_ESINGULAR,
       TSG_EDOMAIN) with q holding the best state reached otherwise */
    tsg_status (*solve)(const tsg_model *model, const double *lv,
                        const unsigned char *active, const tsg_options *options,
                        void *ws, double *q, tsg_backend_info *info);
} tsg_backend;

extern const tsg_backend tsg_backend_newton;

#endif /* TSG_BACKEND_H */
