/* SPDX-License-Identifier: MIT */
/* The command line (docs/output.md): the table of commands, and main(),
   which finds the command and runs it.  Each command is one file
   (src/cli/cmd_*.c); what they share is src/cli/cli.h. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#ifdef TSG_HAVE_MPI
#include "analysis/explore_mpi.h"
#endif

/* The commands, in the order of the help. */
static const struct command {
    const char *name;
    const char *synopsis; /* after "tensegrity NAME ", for the help */
    const char *file;     /* what the command reads, for "the command comes first" */
    int options_before;   /* its options may come before it (tensegrity --json solve P) */
    int (*run)(int argc, char **argv);
} commands[] = {
    { "solve",
      "PROBLEM.json [--json] [--steps] [--csv PREFIX]\n"
      "                        [--stats] [--method NAME]\n",
      "PROBLEM.json", 1, cmd_solve },
    { "path",
      "PROBLEM.json [--json] [--csv PREFIX] [--to LAMBDA] ...\n"
      "                        (continuation and its events; tensegrity path --help)\n",
      "PROBLEM.json", 0, cmd_path },
    { "explore",
      "PROBLEM.json [--starts N] [--seed S] [--threads T] ...\n"
      "                        (the other equilibria; tensegrity explore --help)\n",
      "PROBLEM.json", 0, cmd_explore },
    { "render",
      "RESULT.json --out DIR [--all] [--labels]\n"
      "                        [--overlay STATE] [--azimuth DEG] [--elevation DEG]\n",
      "RESULT.json", 1, cmd_render },
    { "analyse",
      "PROBLEM.json [--json] [--csv PREFIX]\n"
      "                        (equilibrium matrix, self-stress, mechanisms, stability)\n",
      "PROBLEM.json", 0, cmd_analyse },
    { "formfind",
      "PROBLEM.json [--json] [--csv PREFIX] [--write-problem FILE]\n"
      "                        (force density form-finding)\n",
      "PROBLEM.json", 0, cmd_formfind },
    { "design",
      "PROBLEM.json [--json] [--csv PREFIX] [--write-problem FILE]\n"
      "                        (free lengths from a geometry and a prestress)\n",
      "PROBLEM.json", 0, cmd_design },
    { "inverse",
      "PROBLEM.json [--json] [--csv PREFIX] [--write-problem FILE]\n"
      "                        (the loads that hold a wanted configuration)\n",
      "PROBLEM.json", 0, cmd_inverse },
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

static const struct command *find_command(const char *name)
{
    size_t i;
    for (i = 0; i < NCOMMANDS; i++)
        if (strcmp(name, commands[i].name) == 0)
            return &commands[i];
    return NULL;
}

/* "solve, path, explore, render" */
static const char *command_list(void)
{
    static char list[128];
    size_t i, used = 0;
    for (i = 0; i < NCOMMANDS && used < sizeof list; i++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "",
                                 commands[i].name);
    return list;
}

void cli_usage(FILE *out)
{
    size_t i;
    for (i = 0; i < NCOMMANDS; i++)
        fprintf(out, "%s tensegrity %s %s", i ? "      " : "Usage:", commands[i].name,
                commands[i].synopsis);
    fputs("       tensegrity --help | --version\n"
          "\n"
          "Static analysis of tensegrity structures (J. C. Correa, 2001): follows the\n"
          "load path of PROBLEM.json ('-' reads standard input) and writes the verified\n"
          "equilibria to standard output.\n"
          "\n"
          "Options:\n"
          "  --json          write the whole result as JSON instead of the report\n"
          "  --steps         report every state, not just the final one\n"
          "  --csv PREFIX    also write PREFIX-steps.csv, PREFIX-struts.csv, PREFIX-ties.csv\n"
          "                  (a structure of nodes: -steps, -nodes, -members, -reactions)\n"
          "  --stats         print the times of reading, solving, verifying, writing to stderr\n"
          "  --render DIR    also draw the result into DIR, as tensegrity render does\n"
          "  --output LIST   compute only these items, comma-separated (overrides the\n"
          "                  problem's \"output\"): newton3, plucker, stability,\n"
          "                  eigenvalues, contact, steps, events, comparison; or all,\n"
          "                  or none\n"
          "  --max-input BYTES  read at most BYTES of the file (default 64M; k, M, G: 1024,\n"
          "                  1024^2, 1024^3; render: 1G)\n"
          "  --max-count N   accept counts (struts, ties, loads, steps) up to N (default\n"
          "                  1000000)\n"
          "  --method NAME   override the problem's solver.method; known:",
          out);
    fprintf(out, " %s", tsg_method_list());
    fputs("\n"
          "\n"
          "Render (RESULT.json is the output of solve, path or explore --json; '-' reads\n"
          "standard input):\n"
          "  --out DIR       write the pictures into DIR (created if missing): the final\n"
          "                  state's state-NNN-3d.svg and state-NNN-plan.svg, plot-*.svg,\n"
          "                  viewer.html (a catalogue: catalogue.svg); the names written\n"
          "                  are printed\n"
          "  --all           draw every state, not only the final one\n"
          "  --labels        label the strut ends A1.., E1.. (the nodes 1, 2, ..)\n"
          "  --forces        label each tie's tension and each strut's axial force\n"
          "  --node END      also plot the load factor against the displacement of strut\n"
          "                  end END (A2: the top of strut 2, E2: its base; a structure\n"
          "                  of nodes: node END, such as 4):\n"
          "                  plot-node-END-COMPONENT.svg\n"
          "  --component C   the node plot's component: x, y, z (default) or total\n"
          "  --overlay STATE draw state STATE (0 = the start) faint under each state\n"
          "  --azimuth DEG   3D view direction (default -37.5; 0 looks along +y)\n"
          "  --elevation DEG 3D view elevation, -90 to 90 (default 30)\n"
          "  -h, --help      print this help and exit\n"
          "  -V, --version   print the version and exit\n"
          "\n"
          "Exit status:\n"
          "  0  every step converged\n"
          "  1  the solve did not converge (the result is still written, saying so)\n"
          "  2  usage error, or a file that cannot be read or written\n"
          "  3  bad problem file or result file (the reason is printed on stderr)\n"
          "  4  out of memory or internal error\n"
          "\n"
          "The output formats are described in docs/output.md, the pictures in\n"
          "docs/render.md.\n",
          out);
}

int cli_version(void)
{
    printf("tensegrity %s (library %s)\nbackends: %s\n", TSG_VERSION, tsg_version(),
           tsg_backends());
    return EXIT_CONVERGED;
}

/* The command of a command line that does not begin with one: solve's and
   render's options may come before their name (tensegrity --json solve P),
   so it is the first argument that is neither one of those options nor the
   value of one; --help and --version there are the global ones.  Returns
   its index in argv, or 0 with *rc the exit code (after the message). */
static int command_after_options(int argc, char **argv, int *rc)
{
    int c;
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    while ((c = getopt_long(argc, argv, "-:hV", solve_args_options(), NULL)) != -1) {
        switch (c) {
        case 1: return optind - 1;
        case 'h':
            cli_usage(stdout);
            *rc = EXIT_CONVERGED;
            return 0;
        case 'V': *rc = cli_version(); return 0;
        case ':': *rc = usage_error(NULL, "option '%s' needs a value", argv[optind - 1]); return 0;
        case '?':
            *rc = optopt ? usage_error(NULL, "unknown option '-%c'", optopt)
                         : usage_error(NULL, "unknown option '%s'", argv[optind - 1]);
            return 0;
        default: break; /* the command's to read */
        }
    }
    *rc = usage_error(NULL, "no command given (the commands are: %s)", command_list());
    return 0;
}

/* Finds the command and runs it with its name as argv[0] and everything
   else after it, in order.  Returns the exit code. */
static int dispatch(int argc, char **argv)
{
    const struct command *cmd;
    int k = 1, rc = EXIT_USAGE;
    char *word;
    if (argc < 2) {
        cli_usage(stderr);
        return EXIT_USAGE;
    }
    if (!find_command(argv[1]) && !(k = command_after_options(argc, argv, &rc)))
        return rc;
    cmd = find_command(argv[k]);
    if (!cmd)
        return usage_error(NULL, "unknown command '%s' (the commands are: %s)", argv[k],
                           command_list());
    if (k > 1 && !cmd->options_before)
        return usage_error(NULL, "%s: the command comes first: tensegrity %s %s [OPTIONS]",
                           cmd->name, cmd->name, cmd->file);
    /* the command word to argv[1], the options before it after it */
    word = argv[k];
    memmove(argv + 2, argv + 1, (size_t)(k - 1) * sizeof *argv);
    argv[1] = word;
    return cmd->run(argc - 1, argv + 1);
}

int main(int argc, char **argv)
{
    int rc;

#ifdef TSG_HAVE_MPI
    {
        /* build/tensegrity-mpi: only rank 0 speaks (src/analysis/explore_mpi.c) */
        int mpi_size;
        if (tsg_mpi_init(&argc, &argv, &mpi_size) != 0) {
            if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
                tsg_mpi_abort(EXIT_INTERNAL);
        }
    }
#endif
    rc = out_close_stdout(dispatch(argc, argv));
#ifdef TSG_HAVE_MPI
    tsg_mpi_finalize();
#endif
    return rc;
}
