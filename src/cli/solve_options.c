/* SPDX-License-Identifier: MIT */
/* The options of solve and render (src/cli/cli.h), one set: solve draws with
   render's drawing options (solve --render DIR), both take --stats and
   --max-input, and each says which options are the other's. */
#include <getopt.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const struct option options[] = { { "json", no_argument, NULL, 'j' },
                                         { "steps", no_argument, NULL, 's' },
                                         { "csv", required_argument, NULL, 'c' },
                                         { "stats", no_argument, NULL, 'S' },
                                         { "method", required_argument, NULL, 'm' },
                                         { "output", required_argument, NULL, 'u' },
                                         { "help", no_argument, NULL, 'h' },
                                         { "version", no_argument, NULL, 'V' },
                                         { "render", required_argument, NULL, 'R' },
                                         { "out", required_argument, NULL, 'o' },
                                         { "all", no_argument, NULL, 'a' },
                                         { "labels", no_argument, NULL, 'l' },
                                         { "forces", no_argument, NULL, 'f' },
                                         { "node", required_argument, NULL, 'n' },
                                         { "component", required_argument, NULL, 'C' },
                                         { "overlay", required_argument, NULL, 'O' },
                                         { "azimuth", required_argument, NULL, 'z' },
                                         { "elevation", required_argument, NULL, 'e' },
                                         { "max-input", required_argument, NULL, 'I' },
                                         { "max-count", required_argument, NULL, 'N' },
                                         { "quiet", no_argument, NULL, 'q' },
                                         { "verbose", no_argument, NULL, 'v' },
                                         { NULL, 0, NULL, 0 } };

const struct option *solve_args_options(void)
{
    return options;
}

const char *solve_args_name(int c)
{
    static char name[32];
    size_t i;
    for (i = 0; options[i].name; i++)
        if (options[i].val == c) {
            snprintf(name, sizeof name, "--%s", options[i].name);
            return name;
        }
    return "?";
}

/* --output LIST: comma-separated output names, "all" or "none".  Returns 0,
   or EXIT_USAGE after saying what is wrong. */
static int parse_output(const char *list, unsigned *bits)
{
    const char *p = list;
    *bits = 0;
    if (strcmp(list, "all") == 0) {
        *bits = TSG_OUTPUT_ALL;
        return 0;
    }
    if (strcmp(list, "none") == 0)
        return 0;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char name[32];
        unsigned bit = 0;
        if (len > 0 && len < sizeof name) {
            memcpy(name, p, len);
            name[len] = '\0';
            bit = tsg_output_from_name(name);
        }
        if (!bit)
            return usage_error(NULL,
                               "--output: unknown item '%.*s' in '%s' (known: newton3, "
                               "plucker, stability, eigenvalues, contact, steps, events, "
                               "comparison; or all, or none)",
                               (int)(len < 64 ? len : 64), p, list);
        *bits |= bit;
        if (!comma)
            return 0;
        p = comma + 1;
    }
}

/* A drawing option's value (--overlay, --azimuth, --elevation) into *a.
   Returns 0, or EXIT_USAGE after the message. */
static int draw_option(int c, const char *arg, solve_args *a)
{
    static const number_spec state = {
        .whole = 1, .wmin = 0, .wmax = SIZE_MAX, .expected = "a state number (0 = the start)"
    };
    static const number_spec azimuth = {
        .count = 1, .min = -HUGE_VAL, .max = HUGE_VAL, .expected = "a number of degrees"
    };
    static const number_spec elevation = {
        .count = 1, .min = -90, .max = 90, .expected = "a number of degrees from -90 to 90"
    };
    unsigned long long v = 0;
    int rc;
    if (c == 'O') {
        rc = parse_number(NULL, "--overlay", arg, &state, &v, NULL);
        a->overlay = (size_t)v, a->have_overlay = 1;
        return rc;
    }
    a->have_view = 1;
    if (c == 'z')
        return parse_number(NULL, "--azimuth", arg, &azimuth, NULL, &a->azimuth);
    return parse_number(NULL, "--elevation", arg, &elevation, NULL, &a->elevation);
}

int solve_args_parse(int argc, char **argv, solve_args *a)
{
    tsg_render_view view;
    int c, rc;

    memset(a, 0, sizeof *a);
    tsg_read_limits_default(&a->limits);
    tsg_render_view_default(&view);
    a->azimuth = view.azimuth_deg, a->elevation = view.elevation_deg;
    opterr = 0;
    optind = 0; /* glibc: start afresh */
    /* "-": positional arguments come back in order as 1, so options may
       follow them even under POSIXLY_CORRECT; ":": report missing values. */
    while ((c = getopt_long(argc, argv, "-:hVqv", options, NULL)) != -1) {
        rc = 0;
        switch (c) {
        case 1:
            if (a->file)
                return usage_error(NULL, "unexpected argument '%s'", optarg);
            a->file = optarg;
            break;
        case 'j': a->json = 1, a->solve_only = 'j'; break;
        case 's': a->all_steps = 1, a->solve_only = 's'; break;
        case 'c': a->csv_prefix = optarg, a->solve_only = 'c'; break;
        case 'S': a->stats = 1; break;
        case 'R': a->render_dir = optarg, a->solve_only = 'R'; break;
        case 'o': a->out_dir = optarg, a->render_only = 'o'; break;
        case 'I':
            rc = parse_limit("--max-input", optarg, &a->limits.max_bytes);
            a->have_max_input = 1;
            break;
        case 'N':
            rc = parse_limit("--max-count", optarg, &a->limits.max_count);
            a->solve_only = 'N';
            break;
        case 'a': a->all = 1; break;
        case 'l': a->labels = 1; break;
        case 'f': a->forces = 1; break;
        case 'n': {
            /* a strut end, A3 or E3, or a node of a structure of nodes, 3
               (node_top -1) */
            char *end = NULL;
            unsigned long j = 0;
            const int number = optarg[0] >= '1' && optarg[0] <= '9';
            if ((optarg[0] == 'A' || optarg[0] == 'E') && optarg[1] >= '1' && optarg[1] <= '9')
                j = strtoul(optarg + 1, &end, 10);
            else if (number)
                j = strtoul(optarg, &end, 10);
            if (!end || *end || j == 0 || j > SIZE_MAX / 2)
                return usage_error(NULL,
                                   "--node: expected a strut end such as A2 (the top of "
                                   "strut 2) or E2 (its base), got '%s'",
                                   optarg);
            a->have_node = 1, a->node_top = number ? -1 : optarg[0] == 'A';
            a->node_strut = (size_t)j - 1;
            break;
        }
        case 'C': {
            static const char *const comps[4] = { "x", "y", "z", "total" };
            int k;
            for (k = 0; k < 4 && strcmp(optarg, comps[k]) != 0; k++)
                ;
            if (k == 4)
                return usage_error(NULL, "--component: expected x, y, z or total, got '%s'",
                                   optarg);
            a->node_component = k, a->have_component = 1;
            break;
        }
        case 'O':
        case 'z':
        case 'e': rc = draw_option(c, optarg, a); break;
        case 'm':
            if (tsg_method_from_name(optarg, &a->method) != TSG_OK)
                return unknown_method(optarg);
            a->have_method = 1, a->solve_only = 'm';
            break;
        case 'u':
            rc = parse_output(optarg, &a->output);
            a->have_output = 1, a->solve_only = 'u';
            break;
        case 'h': a->help = 1; return -1;
        case 'q': a->quiet = 1; break;
        case 'v': a->verbose = 1, a->stats = 1; break;
        case 'V': return cli_version();
        case ':': return usage_error(NULL, "option '%s' needs a value", argv[optind - 1]);
        default:
            if (optopt)
                return usage_error(NULL, "unknown option '-%c'", optopt);
            return usage_error(NULL, "unknown option '%s'", argv[optind - 1]);
        }
        if (rc)
            return rc;
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (a->file)
            return usage_error(NULL, "unexpected argument '%s'", argv[optind]);
        a->file = argv[optind];
    }
    if (a->quiet && a->verbose)
        return usage_error(NULL, "-q and -v cannot both be given");
    return -1;
}
