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
#include <time.h>
#include <unistd.h>

#include "cfii/closedloop.h"
#include "cfii/integrator.h"
#include "cfii/output.h"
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

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct progress {
    out_run *r;
    int tty;
    double t0, tend, last;
} progress;

static cfii_status on_output(void *ud, double t, const double *y, cfii_msg *msg)
{
    progress *p = ud;
    cfii_status rc = out_row(p->r, t, y, msg);
    if (p->tty) {
        double w = now();
        if (w - p->last > 0.1 || t >= p->tend) {
            int width = 40, done = (int)(width * (t - p->t0) / (p->tend - p->t0));
            fprintf(stderr, "\r[%.*s%*s] t = %.4g / %.4g", done,
                    "########################################", width - done, "", t, p->tend);
            p->last = w;
        }
    }
    return rc;
}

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

static int cmd_run(const opts *o)
{
    cfii_msg msg = {{0}};
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    out_run *r = NULL;
    char *csv = NULL;
    integ_stats stats = {0};
    double w0 = now();
    int check_only = !strcmp(o->cmd, "check");

    cfii_status rc = scn_load(o->scenario, o->sets, o->nsets, &s, &msg);
    if (rc) goto fail;
    print_warnings(s);
    if ((rc = cl_build(s, &m, &msg))) goto fail;
    if (check_only) {
        size_t *idx = NULL, n = 0;
        if ((rc = out_select(m, s, &idx, &n, &msg))) goto fail;
        free(idx);
        if (!o->quiet)
            printf("cfii: %s is valid: %zu plant states, %zu subsystems, %zu closed-loop "
                   "states, %zu signals\n",
                   s->path, s->nstate, s->nsub, cl_size(m), cl_ncolumns(m));
        goto done;
    }
    rc = CFII_ENOMEM;
    if (!(csv = o->output ? cfii_strdup(o->output) : default_output(o->scenario))) goto fail;
    if ((rc = out_open(m, s, csv, &r, &msg))) goto fail;
    progress p = {r, !o->quiet && isatty(2), s->t0, s->tend, 0};
    rc = integ_run(m, s, on_output, &p, &stats, &msg);
    if (p.tty) fputc('\n', stderr);
    cfii_status rc_close = out_close(r,
                                     rc == CFII_OK        ? OUT_COMMIT
                                     : rc == CFII_ESOLVER ? OUT_KEEP_PARTIAL
                                                          : OUT_DISCARD,
                                     rc ? NULL : &msg);
    if (!rc) rc = rc_close;
    double wall = now() - w0;
    cfii_status rc_bound = rc ? CFII_OK : out_check_expect(r, stderr);
    if (o->summary) {
        cfii_msg smsg;
        out_meta meta = {rc ? cfii_status_str(rc) : cfii_status_str(rc_bound), wall, &stats,
                         CFII_VERSION, rc ? msg.text : NULL};
        cfii_status rs = out_summary(r, o->summary, &meta, &smsg);
        if (rs) {
            fprintf(stderr, "cfii: %s\n", smsg.text);
            if (!rc) rc = rs;
        }
    }
    if (rc == CFII_ESOLVER) {
        fprintf(stderr, "cfii: %s\n", msg.text);
        if (out_csv_name(r))
            fprintf(stderr, "cfii: the samples up to the failure are in %s\n", out_csv_name(r));
        goto done;
    }
    if (rc) goto fail;
    rc = rc_bound;
    if (!o->quiet)
        fprintf(stderr, "cfii: %s: %g s simulated in %.3g s (%ld steps)%s%s\n", s->path,
                s->tend - s->t0, wall, stats.steps, out_csv_name(r) ? ", wrote " : "",
                out_csv_name(r) ? out_csv_name(r) : "");
    goto done;
fail:
    fprintf(stderr, "cfii: %s\n", msg.text[0] ? msg.text : cfii_status_str(rc));
done:
    out_free(r);
    free(csv);
    cl_free(m);
    scn_free(s);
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
            rc = cmd_run(&o);
        }
    }
    free(o.sets);
    return rc;
}
