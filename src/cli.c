/*
 * cli.c: `cfii run`, `cfii check`, options through getopt_long, the progress
 * bar, and the mapping of every outcome to a message and an exit status.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/cli.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cfii/closedloop.h"
#include "cfii/integrator.h"
#include "cfii/output.h"
#include "cfii/run.h"
#include "cfii/scenario.h"

#ifndef CFII_VERSION
#define CFII_VERSION "0.0.0"
#endif

static const char usage_text[] =
    "usage: cfii run SCENARIO [-o OUT.csv] [--summary OUT.json] [--set PATH=VALUE]... [--quiet]\n"
    "       cfii check SCENARIO [--set PATH=VALUE]...\n"
    "       cfii --help | --version\n"
    "\n"
    "Simulates the command-filter-based I&I adaptive controller of Han et al. (2023) in\n"
    "closed loop with the plant a scenario file describes, and writes the signals as CSV.\n"
    "\n"
    "  run                 integrate the scenario and write its CSV (default OUT: the\n"
    "                      scenario's base name with .csv, in the current directory; - for\n"
    "                      standard output)\n"
    "  check               load and validate the scenario and compile its expressions\n"
    "  -o, --output FILE   the CSV to write\n"
    "  -s, --summary FILE  also write a JSON summary (metrics, bounds, solver statistics)\n"
    "  -S, --set PATH=VAL  override a scalar of the scenario by its dotted path, e.g.\n"
    "                      --set controller.defaults.k=8 --set controller.subsystems.0.eps=2\n"
    "  -q, --quiet         no progress bar and no closing line\n"
    "  -h, --help          this text\n"
    "  -V, --version       the version\n"
    "\n"
    "Exit status: 0 ok; 1 run complete but an expect bound failed; 2 usage error;\n"
    "3 invalid scenario; 4 solver failure (partial CSV kept as OUT.partial); 5 I/O error;\n"
    "6 out of memory.\n";

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "cfii: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\nTry 'cfii --help'.\n");
    return CFII_EUSAGE;
}

typedef struct opts {
    const char *cmd, *scenario, *output, *summary;
    char **sets;
    size_t nsets;
    int quiet;
} opts;

static char *default_output(const char *scenario)
{
    const char *base = strrchr(scenario, '/');
    base = base ? base + 1 : scenario;
    size_t n = strlen(base);
    const char *dot = strrchr(base, '.');
    if (dot && dot != base) n = (size_t)(dot - base);
    char *out = malloc(n + 5);
    if (!out) return NULL;
    memcpy(out, base, n);
    memcpy(out + n, ".csv", 5);
    return out;
}

static void print_warnings(const scn_scenario *s)
{
    for (size_t i = 0; i < s->warnings.n; i++)
        fprintf(stderr, "cfii: %s\n", s->warnings.items[i]);
}

/* `cfii check`: load, build and select the columns, as a run would. */
static int cmd_check(const opts *o)
{
    cfii_msg msg = {{0}};
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    size_t *idx = NULL, n = 0;
    cfii_status rc = scn_load(o->scenario, o->sets, o->nsets, &s, &msg);
    if (!rc) {
        print_warnings(s);
        rc = cl_build(s, &m, &msg);
    }
    if (!rc) rc = out_select(m, s, &idx, &n, &msg);
    if (rc)
        fprintf(stderr, "cfii: %s\n", msg.text);
    else if (!o->quiet)
        printf("cfii: %s is valid: %zu plant states, %zu subsystems, %zu closed-loop states, %zu "
               "signals\n",
               s->path, s->nstate, s->nsub, cl_size(m), cl_ncolumns(m));
    free(idx);
    cl_free(m);
    scn_free(s);
    return (int)rc;
}

static int cmd_run(const opts *o)
{
    char *csv = o->output ? cfii_strdup(o->output) : default_output(o->scenario);
    if (!csv) {
        fprintf(stderr, "cfii: out of memory\n");
        return CFII_ENOMEM;
    }
    run_opts ro = {csv, o->summary, CFII_VERSION, stderr, !o->quiet && isatty(2)};
    run_outcome res;
    run_file(o->scenario, o->sets, o->nsets, &ro, &res);
    cfii_status rc = res.status;
    if (rc == CFII_ESOLVER) {
        fprintf(stderr, "cfii: %s\n", res.msg.text);
        if (res.csv_name)
            fprintf(stderr, "cfii: the samples up to the failure are in %s\n", res.csv_name);
    } else if (rc && rc != CFII_EBOUND) {
        fprintf(stderr, "cfii: %s\n", res.msg.text[0] ? res.msg.text : cfii_status_str(rc));
    } else if (!o->quiet) {
        fprintf(stderr, "cfii: %s: %g s simulated in %.3g s (%ld steps)%s%s\n", o->scenario,
                res.t_reached, res.wall_time, res.stats.steps, res.csv_name ? ", wrote " : "",
                res.csv_name ? res.csv_name : "");
    }
    run_outcome_clear(&res);
    free(csv);
    return (int)rc;
}

int cli_main(int argc, char **argv)
{
    static const struct option longopts[] = {{"output", required_argument, NULL, 'o'},
                                             {"summary", required_argument, NULL, 's'},
                                             {"set", required_argument, NULL, 'S'},
                                             {"quiet", no_argument, NULL, 'q'},
                                             {"help", no_argument, NULL, 'h'},
                                             {"version", no_argument, NULL, 'V'},
                                             {NULL, 0, NULL, 0}};
    opts o = {0};
    int rc;
    if (argc < 2) return usage_error("%s", "no command given");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        printf("cfii %s (SUNDIALS %s)\n", CFII_VERSION, integ_sundials_version());
        return 0;
    }
    o.cmd = argv[1];
    if (strcmp(o.cmd, "run") && strcmp(o.cmd, "check"))
        return usage_error("unknown command '%s' (commands: run, check)", o.cmd);
    o.sets = calloc((size_t)argc, sizeof *o.sets);
    if (!o.sets) {
        fprintf(stderr, "cfii: out of memory\n");
        return CFII_ENOMEM;
    }
    char **av = argv + 1;
    int ac = argc - 1;
    optind = 1;
    opterr = 0;
    int c;
    rc = -1;
    while (rc < 0 && (c = getopt_long(ac, av, ":o:s:S:qhV", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            o.output = optarg;
            break;
        case 's':
            o.summary = optarg;
            break;
        case 'S': {
            char **parts = NULL, *value = NULL;
            size_t np = 0;
            cfii_msg m;
            if (scn_parse_set(optarg, &parts, &np, &value, &m)) {
                fprintf(stderr, "cfii: %s\nTry 'cfii --help'.\n", m.text);
                rc = CFII_EUSAGE;
                break;
            }
            scn_free_parts(parts, np);
            free(value);
            o.sets[o.nsets++] = optarg;
            break;
        }
        case 'q':
            o.quiet = 1;
            break;
        case 'h':
            fputs(usage_text, stdout);
            rc = 0;
            break;
        case 'V':
            printf("cfii %s\n", CFII_VERSION);
            rc = 0;
            break;
        case ':':
            rc = usage_error("option %s needs a value", av[optind - 1]);
            break;
        default:
            rc = usage_error("unknown option '%s'", av[optind - 1]);
            break;
        }
    }
    if (rc < 0) {
        if (ac - optind != 1)
            rc = usage_error("%s", ac - optind < 1 ? "no scenario file given"
                                                   : "only one scenario file may be given");
        else if (!strcmp(o.cmd, "check") && (o.output || o.summary))
            rc = usage_error("%s", "check takes no --output or --summary");
        else {
            o.scenario = av[optind];
            rc = !strcmp(o.cmd, "check") ? cmd_check(&o) : cmd_run(&o);
        }
    }
    free(o.sets);
    return rc;
}
