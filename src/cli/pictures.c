/* SPDX-License-Identifier: MIT */
/* The pictures of solve --render DIR and render RESULT --out DIR
   (docs/render.md): which files, their directory, and their drawing as
   files of the command's set (src/cli/cli.h). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli/cli.h"

/* One file of the pictures: a drawing of a state, a plot, the viewer or a
   catalogue's grid. */
struct picture {
    char name[48]; /* file name inside the directory */
    int kind;      /* 0 a drawing of a state, 1 a plot, 2 the viewer, 3 the grid,
                      4 the node plot (--node) */
    size_t step;
    tsg_render_view view;
    tsg_render_plot plot;
};

static tsg_status draw_picture(FILE *f, const tsg_render_doc *doc, const struct picture *p)
{
    switch (p->kind) {
    case 0: return tsg_render_state_svg(f, doc, p->step, &p->view);
    case 1: return tsg_render_plot_svg(f, doc, p->plot);
    case 3: return tsg_render_doc_catalogue_svg(f, doc, &p->view);
    case 4:
        return p->view.labels < 0
                   ? tsg_render_node_displacement_svg(f, doc, p->step, (int)p->plot)
                   : tsg_render_node_plot_svg(f, doc, p->step, p->view.labels, (int)p->plot);
    default: return tsg_render_html(f, doc);
    }
}

static char *copy_text(const char *s)
{
    char *c = malloc(strlen(s) + 1);
    return c ? strcpy(c, s) : NULL;
}

/* The directories make_dir created, to be removed again (if still empty)
   when the output fails. */
struct made_dirs {
    char **path;
    size_t n;
};

static void unmake_dirs(struct made_dirs *made, int remove_them)
{
    while (made->n > 0) {
        made->n--;
        if (remove_them)
            rmdir(made->path[made->n]);
        free(made->path[made->n]);
    }
    free(made->path);
    made->path = NULL;
}

/* Creates dir and its missing parents (mode 0777 less the umask), noting
   each one created in *made.  Returns 0, or -1 after printing why. */
static int make_dir(const char *dir, struct made_dirs *made)
{
    char *path = copy_text(dir), *p;
    struct stat sb;
    int rc = 0;
    if (!path || !(made->path = calloc(strlen(dir) + 1, sizeof *made->path))) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        free(path);
        return -1;
    }
    for (p = path + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char saved = *p;
            *p = '\0';
            if (mkdir(path, 0777) == 0) {
                made->path[made->n] = copy_text(path);
                made->n += made->path[made->n] != NULL;
            } else if (errno != EEXIST) {
                error("cannot create %s: %s", path, strerror(errno));
                rc = -1;
                break;
            }
            *p = saved;
            if (!saved)
                break;
        }
    }
    if (rc == 0 && stat(dir, &sb) != 0) {
        error("cannot write into %s: %s", dir, strerror(errno));
        rc = -1;
    } else if (rc == 0 && !S_ISDIR(sb.st_mode)) {
        error("cannot write into %s: %s", dir, strerror(ENOTDIR));
        rc = -1;
    }
    free(path);
    return rc;
}

/* What one run drew: its files, and the directories it created. */
struct pictures {
    struct picture *pic;
    size_t n;
    const char *dir; /* as given */
    struct made_dirs made;
};

/* The files of the pictures of doc with the options of a into run->pic.
   Returns -1, or the exit code. */
static int plan_pictures(const solve_args *a, const tsg_render_doc *doc, pictures *run)
{
    /* a catalogue: its grid, and with --all a drawing of each equilibrium */
    const int catalogue = tsg_render_doc_kind(doc) == TSG_RENDER_CATALOGUE;
    size_t nsteps = tsg_render_nsteps(doc), first = a->all || catalogue ? 0 : nsteps - 1;
    size_t i, k = 0, last = catalogue && !a->all ? 0 : nsteps;
    struct picture *pic;
    if (a->have_overlay && a->overlay >= nsteps) {
        if (nsteps == 0)
            error("--overlay %zu: the catalogue has no equilibrium", a->overlay);
        else
            error("--overlay %zu: the result has states 0 to %zu", a->overlay, nsteps - 1);
        return EXIT_USAGE;
    }
    if (a->have_component && !a->have_node) {
        error("--component: give the node with --node (such as --node A2)");
        return EXIT_USAGE;
    }
    if (a->have_node && tsg_render_nnodes(doc) && a->node_top >= 0) {
        error("--node %c%zu: the result is a structure of nodes: give a node number (such as "
              "--node 2)",
              a->node_top ? 'A' : 'E', a->node_strut + 1);
        return EXIT_USAGE;
    }
    if (a->have_node && a->node_top < 0 && !tsg_render_nnodes(doc)) {
        error("--node %zu: a node number is for a structure of nodes; give a strut end (such "
              "as --node A2)",
              a->node_strut + 1);
        return EXIT_USAGE;
    }
    if (a->have_node && a->node_top < 0 && a->node_strut >= tsg_render_nnodes(doc)) {
        error("--node %zu: the result has %zu node%s", a->node_strut + 1, tsg_render_nnodes(doc),
              tsg_render_nnodes(doc) == 1 ? "" : "s");
        return EXIT_USAGE;
    }
    if (a->have_node && a->node_top >= 0 && a->node_strut >= tsg_render_nstruts(doc)) {
        error("--node %c%zu: the result has %zu strut%s", a->node_top ? 'A' : 'E',
              a->node_strut + 1, tsg_render_nstruts(doc), tsg_render_nstruts(doc) == 1 ? "" : "s");
        return EXIT_USAGE;
    }
    pic = calloc(2 * nsteps + TSG_RENDER_NPLOTS + 2, sizeof *pic);
    if (!pic) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = first; i < last; i++) {
        struct picture *p3 = &pic[k++], *pp = &pic[k++];
        p3->kind = pp->kind = 0;
        p3->step = pp->step = i;
        snprintf(p3->name, sizeof p3->name, "state-%03zu-3d.svg", i);
        snprintf(pp->name, sizeof pp->name, "state-%03zu-plan.svg", i);
        tsg_render_view_default(&p3->view);
        p3->view.azimuth_deg = a->azimuth;
        p3->view.elevation_deg = a->elevation;
        tsg_render_view_plan(&pp->view);
        p3->view.labels = pp->view.labels = a->labels;
        p3->view.forces = pp->view.forces = a->forces;
        p3->view.overlay = pp->view.overlay = a->have_overlay;
        p3->view.overlay_step = pp->view.overlay_step = a->overlay;
    }
    if (catalogue) {
        pic[k].kind = 3;
        tsg_render_view_default(&pic[k].view);
        pic[k].view.azimuth_deg = a->azimuth;
        pic[k].view.elevation_deg = a->elevation;
        snprintf(pic[k++].name, sizeof pic[0].name, "catalogue.svg");
        run->pic = pic;
        run->n = k;
        return -1;
    }
    for (i = 0; i < TSG_RENDER_NPLOTS; i++) {
        pic[k].kind = 1;
        pic[k].plot = (tsg_render_plot)i;
        snprintf(pic[k++].name, sizeof pic[0].name, "plot-%s.svg",
                 tsg_render_plot_name((tsg_render_plot)i));
    }
    if (a->have_node) {
        static const char *const comps[4] = { "x", "y", "z", "total" };
        int c = a->have_component ? a->node_component : 2;
        pic[k].kind = 4;
        pic[k].step = a->node_strut;
        pic[k].view.labels = a->node_top; /* the end: 1 the top; -1 a node */
        pic[k].plot = (tsg_render_plot)c;
        if (a->node_top < 0)
            snprintf(pic[k++].name, sizeof pic[0].name, "plot-node-%zu-%s.svg", a->node_strut + 1,
                     comps[c]);
        else
            snprintf(pic[k++].name, sizeof pic[0].name, "plot-node-%c%zu-%s.svg",
                     a->node_top ? 'A' : 'E', a->node_strut + 1, comps[c]);
    }
    pic[k].kind = 2;
    snprintf(pic[k++].name, sizeof pic[0].name, "viewer.html");
    run->pic = pic;
    run->n = k;
    return -1;
}

/* The directory without its trailing slashes: its length. */
static size_t dir_length(const char *dir)
{
    size_t dlen = strlen(dir);
    while (dlen > 1 && dir[dlen - 1] == '/')
        dlen--;
    return dlen;
}

int pictures_draw(const solve_args *a, const char *dir, const tsg_render_doc *doc, out_set *set,
                  pictures **out, size_t *bytes)
{
    size_t i, dlen = dir_length(dir);
    pictures *run = calloc(1, sizeof *run);
    char *name;
    int rc;
    *out = run;
    if (!run) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    run->dir = dir;
    rc = plan_pictures(a, doc, run);
    if (rc >= 0)
        return rc;
    if (make_dir(dir, &run->made) != 0)
        return EXIT_USAGE;
    name = malloc(dlen + sizeof run->pic[0].name + 2);
    if (!name) {
        error("%s", tsg_strerror(TSG_ENOMEM));
        return EXIT_INTERNAL;
    }
    for (i = 0; i < run->n && set->rc < 0; i++) {
        FILE *f;
        sprintf(name, "%.*s/%s", (int)dlen, dir, run->pic[i].name);
        f = out_open(set, name, NULL);
        if (f) {
            tsg_status st;
            errno = 0;
            st = draw_picture(f, doc, &run->pic[i]);
            *bytes += out_close(set, f, st);
        }
    }
    free(name);
    return set->rc;
}

size_t pictures_done(pictures *run, int rc, int list)
{
    size_t i, n;
    if (!run)
        return 0;
    unmake_dirs(&run->made, rc >= 0);
    for (i = 0; list && rc < 0 && i < run->n; i++)
        printf("%.*s/%s\n", (int)dir_length(run->dir), run->dir, run->pic[i].name);
    n = run->n;
    free(run->pic);
    free(run);
    return n;
}
