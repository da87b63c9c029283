/* SPDX-License-Identifier: MIT */
/* tensegrity render RESULT.json --out DIR (docs/render.md): reads a result
   of solve --json and draws it into DIR, all files or none, then lists the
   files written on standard output. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static void render_usage(FILE *out)
{
    fputs("Usage: tensegrity render RESULT.json --out DIR [--all] [--labels] [--forces]\n"
          "                         [--node END [--component C]] [--overlay STATE]\n"
          "                         [--azimuth DEG] [--elevation DEG] [--stats]\n"
          "                         [--max-input BYTES] [-q | -v] [--] RESULT.json\n"
          "\n"
          "Draws a result of tensegrity solve --json, path --json or explore --json\n"
          "('-' reads standard input) into DIR, all files or none, and prints the names\n"
          "written (docs/render.md).\n"
          "\n"
          "Options:\n"
          "  --out DIR       write the pictures into DIR (created if missing): the final\n"
          "                  state's state-NNN-3d.svg and state-NNN-plan.svg, plot-*.svg,\n"
          "                  viewer.html (a catalogue: catalogue.svg)\n"
          "  --all           draw every state (every equilibrium of a catalogue), not only\n"
          "                  the final one\n"
          "  --labels        label the strut ends A1.., E1.. (the nodes 1, 2, ..)\n"
          "  --forces        label each tie's tension and each strut's axial force\n"
          "  --node END      also plot the load factor against the displacement of strut\n"
          "                  end END (A2: the top of strut 2, E2: its base; a structure\n"
          "                  of nodes: node END, such as 4)\n"
          "  --component C   the node plot's component: x, y, z (default) or total\n"
          "  --overlay STATE draw state STATE (0 = the start) faint under each state\n"
          "  --azimuth DEG   3D view direction (default -37.5; 0 looks along +y)\n"
          "  --elevation DEG 3D view elevation, -90 to 90 (default 30)\n"
          "  --stats         print the times of reading and drawing to stderr\n"
          "  --max-input BYTES  read at most BYTES of the file (default 1G)\n"
          "  -q, --quiet     do not list the files written\n"
          "  -v, --verbose   --stats\n"
          "  -h, --help      print this help and exit\n"
          "  --              end of the options (a file name that begins with '-')\n"
          "\n"
          "Exit status:\n"
          "  0  the pictures are written\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad result file (the reason is printed on stderr)\n"
          "  4  out of memory or internal error\n",
          out);
}

/* The checks of render's options.  Returns -1 to go on, or the exit code. */
static int check_args(const solve_args *a)
{
    if (a->solve_only)
        return usage_error(NULL, "render: %s is an option of solve",
                           solve_args_name(a->solve_only));
    if (!a->file)
        return usage_error(NULL, "render: no result file given (the output of solve --json)");
    if (!a->out_dir)
        return usage_error(NULL, "render: no output directory given (--out DIR)");
    if (!a->out_dir[0])
        return usage_error(NULL, "--out: empty directory name");
    return -1;
}

/* The result document of a->file ('-': standard input).  Returns -1, or the
   exit code after the message. */
static int read_result(const solve_args *a, tsg_render_doc **doc)
{
    int is_stdin = strcmp(a->file, "-") == 0;
    FILE *in = is_stdin ? stdin : fopen(a->file, "r");
    char err[TSG_MESSAGE_MAX] = "";
    tsg_status st;
    if (!in) {
        error("%s: %s", a->file, strerror(errno));
        return EXIT_USAGE;
    }
    st = tsg_render_read_limited(in, is_stdin ? "<stdin>" : a->file,
                                 a->have_max_input ? a->limits.max_bytes : TSG_RENDER_MAX_BYTES,
                                 doc, err, sizeof err);
    if (!is_stdin)
        fclose(in);
    if (st == TSG_OK)
        return -1;
    error("%s", err[0] ? err : tsg_strerror(st));
    return exit_code(st);
}

int cmd_render(int argc, char **argv)
{
    tsg_render_doc *doc = NULL;
    pictures *run = NULL;
    out_set set;
    solve_args a;
    size_t nfiles, bytes = 0;
    double t0, t1;
    int rc = solve_args_parse(argc, argv, &a);
    if (rc < 0 && a.help) {
        render_usage(stdout);
        return EXIT_CONVERGED;
    }
    if (rc < 0)
        rc = check_args(&a);
    if (rc >= 0)
        return rc;
    t0 = now_ms();
    rc = read_result(&a, &doc);
    if (rc >= 0)
        return rc;
    t1 = now_ms();
    out_init(&set);
    rc = pictures_draw(&a, a.out_dir, doc, &set, &run, &bytes);
    if (rc >= 0)
        out_abort(&set);
    else
        rc = out_commit(&set);
    nfiles = pictures_done(run, rc, !a.quiet); /* the names written, once they are all in place */
    if (rc < 0)
        rc = out_flushed(stdout);
    if (rc < 0 && a.stats)
        fprintf(stderr, "stats: read %.3f ms, render %.3f ms, %zu files, %zu bytes, %zu states\n",
                t1 - t0, now_ms() - t1, nfiles, bytes, tsg_render_nsteps(doc));
    tsg_render_free(doc);
    return rc < 0 ? EXIT_CONVERGED : rc;
}
