/*
 * cli.c: `cfii run`, `cfii check`, options through getopt_long, the progress
 * bar, and the mapping of every outcome to a message and an exit status.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/cli.h"

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cfii/batch.h"
#include "cfii/closedloop.h"
#include "cfii/integrator.h"
#include "cfii/ofile.h"
#include "cfii/output.h"
#include "cfii/run.h"
#include "cfii/scenario.h"
#include "cfii/sched.h"

#ifndef CFII_VERSION
#define CFII_VERSION "0.0.0"
#endif

static const char usage_text[] =
    "usage: cfii run SCENARIO [-o OUT.csv] [--summary OUT.json] [--set PATH=VALUE]... [--quiet]\n"
    "       cfii check SCENARIO [--json FILE] [--set PATH=VALUE]...\n"
    "       cfii sweep SCENARIO -d OUTDIR [--grid PATH=V1,V2,...]... [--random "
    "PATH=LO:HI[:log]]...\n"
    "                  [--samples N] [--seed S] [--list FILE] [--jobs N]\n"
    "                  [--shard I/N | [--shard-index I] --shards N|FIRST-LAST[:STEP]]\n"
    "                  [--keep-csv] [--fresh] [--new-lock] [--set PATH=VALUE]... [--quiet]\n"
    "       cfii merge [-o SUMMARY.csv] OUTDIR...\n"
    "       cfii --help | --version\n"
    "\n"
    "Simulates the command-filter-based I&I adaptive controller of Han et al. (2023) in\n"
    "closed loop with the plant a scenario file describes, and writes the signals as CSV.\n"
    "\n"
    "  run                 integrate the scenario and write its CSV (default OUT: the\n"
    "                      scenario's base name with .csv, in the current directory; - for\n"
    "                      standard output)\n"
    "  check               load and validate the scenario and compile its expressions\n"
    "  --json FILE         (check) write what it resolved to as JSON: time grid, columns,\n"
    "                      input limits, expect bounds (- for standard output)\n"
    "  -o, --output FILE   the CSV to write\n"
    "  -s, --summary FILE  also write a JSON summary (metrics, bounds, solver statistics)\n"
    "  -S, --set PATH=VAL  override a scalar of the scenario by its dotted path, e.g.\n"
    "                      --set controller.defaults.k=8 --set controller.subsystems.0.eps=2\n"
    "  -q, --quiet         no progress bar and no closing line\n"
    "  -h, --help          this text\n"
    "  -V, --version       the version\n"
    "\n"
    "\n"
    "  sweep               run the scenario once per point of a sweep (the scenario's sweep\n"
    "                      section and these options), N at once, into OUTDIR/summary.csv;\n"
    "                      a rerun resumes: finished runs are skipped (--fresh: rerun all)\n"
    "  --grid PATH=V1,...  a grid axis; several give the Cartesian product\n"
    "  --random PATH=LO:HI a uniform axis (LO:HI:log: log-uniform), --samples draws per grid\n"
    "                      point, from --seed\n"
    "  --list FILE         one run per line of PATH=VALUE words\n"
    "  -j, --jobs N        runs at once (default: the CPUs this process may use: its\n"
    "                      affinity, within a cgroup's CPU quota)\n"
    "  --shard I/N         only the I-th of N shares (default: from the job-array variables\n"
    "                      of SLURM, PBS, Torque, Grid Engine, LSF or Flux, if set)\n"
    "  --shards N          the array's tasks where the scheduler does not say (PBS, Torque,\n"
    "                      Flux): N for the indices 0 to N-1, or FIRST-LAST[:STEP] as given\n"
    "                      to qsub -J; the task's place among them is its share\n"
    "  --shard-index I     the task's index, for a scheduler that sets no variable\n"
    "                      (HTCondor: --shard-index $(Process) --shards N)\n"
    "  --keep-csv          keep each run's CSV in OUTDIR/runs\n"
    "  --new-lock          take up a sweep whose OUTDIR/sweep.lock was removed or replaced\n"
    "                      (only when no other cfii process works in OUTDIR)\n"
    "  merge               join the shards' runs into one summary.csv, checking that no run\n"
    "                      is missing or doubled\n"
    "\n"
    "Exit status: 0 ok; 1 run complete but an expect bound failed (sweep: a run did not\n"
    "end ok; merge: runs missing or doubled); 2 usage error; 3 invalid scenario; 4 solver\n"
    "failure (partial CSV kept as OUT.partial); 5 I/O error; 6 out of memory; 130 and 143\n"
    "interrupted by SIGINT or SIGTERM, 129 and 141 by SIGHUP and SIGPIPE (partial CSV kept).\n";

/* cfii's version and the SUNDIALS it was built with (--version, -V). */
static void print_version(void)
{
    printf("cfii %s (SUNDIALS %s)\n", CFII_VERSION, integ_sundials_version());
}

/* rc, or CFII_EIO with the error when what was printed on standard output
 * could not all be written (a full disk, a closed descriptor). */
static int stdout_status(int rc)
{
    errno = 0;
    if (!fflush(stdout) && !ferror(stdout)) return rc;
    fprintf(stderr, "cfii: cannot write standard output: %s\n", strerror(errno ? errno : EIO));
    return CFII_EIO;
}

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "cfii: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\nTry 'cfii --help'.\n");
    return CFII_EUSAGE;
}

/* The usage error of getopt_long's ':' (missing value) or '?' (unknown option). */
static int option_error(int c, char **av)
{
    return usage_error(c == ':' ? "option %s needs a value" : "unknown option '%s'",
                       av[optind - 1]);
}

typedef struct opts {
    const char *cmd, *scenario, *output, *summary, *json;
    char **sets;
    size_t nsets;
    int quiet;
} opts;

/* SIGINT, SIGTERM, SIGHUP (a closed terminal or ssh session) and, with
 * pipe, SIGPIPE: set the flag the runs poll, so that a run stops after a
 * complete row; the CLI exits 128 + signal. Without pipe (a CSV on standard
 * output), SIGPIPE ends the process at once, as for any filter whose reader
 * has gone (`cfii run S -o - | head`): no partial file is involved. */
static volatile int interrupted;

static void on_signal(int sig)
{
    interrupted = sig;
}

static void catch_signals(int pipe)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    if (pipe) sigaction(SIGPIPE, &sa, NULL);
}

static int exit_status(cfii_status rc)
{
    return rc == CFII_EINTR ? 128 + (interrupted ? interrupted : SIGINT) : (int)rc;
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

static void print_warnings(const cfii_warnings *w)
{
    for (size_t i = 0; i < w->n; i++)
        fprintf(stderr, "cfii: %s\n", w->items[i]);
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
        print_warnings(&s->warnings);
        rc = cl_build(s, &m, &msg);
        if (!rc) print_warnings(cl_warnings(m));
    }
    if (!rc) rc = out_select(m, s, &idx, &n, &msg);
    /* The initial state, as a run computes it: an input that is not finite
     * at the start fails here as it would there. */
    double *y0 = !rc ? malloc(sizeof *y0 * cl_size(m)) : NULL;
    if (!rc && !y0) {
        rc = CFII_ENOMEM;
        cfii_msgf(&msg, "%s", cfii_status_str(rc));
    }
    if (!rc) rc = cl_initial(m, y0, &msg);
    free(y0);
    if (!rc && o->json) rc = out_resolved(m, s, o->json, CFII_VERSION, &msg);
    if (rc)
        fprintf(stderr, "cfii: %s\n", msg.text);
    else if (!o->quiet && !(o->json && !strcmp(o->json, "-")))
        printf("cfii: %s is valid: %zu plant state%s, %zu subsystem%s, %zu closed-loop states, "
               "%zu CSV columns\n",
               s->path, s->nstate, s->nstate == 1 ? "" : "s", s->nsub, s->nsub == 1 ? "" : "s",
               cl_size(m), cl_ncolumns(m));
    free(idx);
    cl_free(m);
    scn_free(s);
    return stdout_status((int)rc);
}

static int cmd_run(const opts *o)
{
    char *csv = o->output ? cfii_strdup(o->output) : default_output(o->scenario);
    if (!csv) {
        fprintf(stderr, "cfii: out of memory\n");
        return CFII_ENOMEM;
    }
    /* Nothing the user gave is overwritten: not the scenario by an output,
     * nor one output by the other. */
    cfii_msg clash = {{0}};
    if (strcmp(csv, "-") && of_same_file(csv, o->scenario))
        cfii_msgf(&clash,
                  o->output ? "-o %s is the scenario itself, which the CSV would replace"
                            : "the CSV's default name, %s, is the scenario itself, which the "
                              "CSV would replace (give -o)",
                  csv);
    else if (o->summary && !strcmp(o->summary, "-") && !strcmp(csv, "-"))
        cfii_msgf(&clash, "%s", "the CSV and the summary cannot both go to standard output (-)");
    else if (o->summary && of_same_file(o->summary, o->scenario))
        cfii_msgf(&clash, "--summary %s is the scenario itself, which the summary would replace",
                  o->summary);
    else if (o->summary && strcmp(csv, "-") && strcmp(o->summary, "-") && of_meet(o->summary, csv))
        cfii_msgf(&clash,
                  "--summary %s and the CSV %s meet (the same file, through links, or one the "
                  "other's NAME.partial)",
                  o->summary, csv);
    else if (o->summary && !strcmp(csv, "-") && of_is_stdout(o->summary))
        cfii_msgf(&clash, "--summary %s is standard output, where the CSV goes (-o -)", o->summary);
    else if (o->summary && !strcmp(o->summary, "-") && strcmp(csv, "-") && of_is_stdout(csv))
        cfii_msgf(&clash, "-o %s is standard output, where the summary goes (--summary -)", csv);
    if (clash.text[0]) {
        free(csv);
        return usage_error("%s", clash.text);
    }
    catch_signals(strcmp(csv, "-") != 0);
    run_opts ro = {csv,  o->summary, CFII_VERSION, stderr, !o->quiet && isatty(2), &interrupted,
                   NULL, 0};
    run_outcome res;
    run_file(o->scenario, o->sets, o->nsets, &ro, &res);
    cfii_status rc = res.status;
    if (rc == CFII_ESOLVER || rc == CFII_EINTR) {
        fprintf(stderr, "cfii: %s\n", res.msg.text);
        if (res.csv_complete)
            fprintf(stderr, "cfii: the CSV was complete before that: %s\n", res.csv_name);
        else if (res.csv_name)
            fprintf(stderr, "cfii: the samples up to %s are in %s\n",
                    rc == CFII_EINTR ? "the interruption" : "the failure", res.csv_name);
    } else if (rc && rc != CFII_EBOUND) {
        fprintf(stderr, "cfii: %s\n", res.msg.text[0] ? res.msg.text : cfii_status_str(rc));
        /* The summary failed after the CSV was written: it is whole. */
        if (res.csv_complete) fprintf(stderr, "cfii: the CSV is complete: %s\n", res.csv_name);
    } else if (!o->quiet) {
        char bounds[80] = "";
        if (res.nexpect && rc == CFII_OK)
            snprintf(bounds, sizeof bounds, ", %s hold%s",
                     res.nexpect == 1 ? "the expect bound" : "all expect bounds",
                     res.nexpect == 1 ? "s" : "");
        fprintf(stderr, "cfii: %s: %g s simulated in %.3g s (%ld steps)%s%s%s\n", o->scenario,
                res.t_reached, res.wall_time, res.stats.steps, bounds,
                res.csv_name ? ", wrote " : "", res.csv_name ? res.csv_name : "");
    }
    run_outcome_clear(&res);
    free(csv);
    return exit_status(rc);
}

/* Adds an override to a NULL-terminated argument list, checking its syntax. */
static int add_set(char **sets, size_t *n, char *arg)
{
    char **parts = NULL, *value = NULL;
    size_t np = 0;
    cfii_msg m;
    if (scn_parse_set(arg, &parts, &np, &value, &m)) {
        fprintf(stderr, "cfii: %s\nTry 'cfii --help'.\n", m.text);
        return CFII_EUSAGE;
    }
    scn_free_parts(parts, np);
    free(value);
    sets[(*n)++] = arg;
    return 0;
}

/* s as a whole number from lo to hi into *v: decimal digits only (no sign,
 * space or anything else, and not empty), range-checked as read, before
 * any narrowing; 0 when it is not one. */
static int parse_whole(const char *s, unsigned long long lo, unsigned long long hi,
                       unsigned long long *v)
{
    if (!*s) return 0;
    for (const char *p = s; *p; p++)
        if (*p < '0' || *p > '9') return 0;
    errno = 0;
    const unsigned long long x = strtoull(s, NULL, 10);
    if (errno || x < lo || x > hi) return 0;
    *v = x;
    return 1;
}

static int cmd_sweep(int ac, char **av)
{
    static const struct option lo[] = {{"dir", required_argument, NULL, 'd'},
                                       {"grid", required_argument, NULL, 'g'},
                                       {"random", required_argument, NULL, 'r'},
                                       {"samples", required_argument, NULL, 'n'},
                                       {"seed", required_argument, NULL, 'e'},
                                       {"list", required_argument, NULL, 'l'},
                                       {"jobs", required_argument, NULL, 'j'},
                                       {"shard", required_argument, NULL, 'h'},
                                       {"shards", required_argument, NULL, 'H'},
                                       {"shard-index", required_argument, NULL, 'I'},
                                       {"keep-csv", no_argument, NULL, 'k'},
                                       {"fresh", no_argument, NULL, 'f'},
                                       {"resume", no_argument, NULL, 'R'},
                                       {"set", required_argument, NULL, 'S'},
                                       {"quiet", no_argument, NULL, 'q'},
                                       {"new-lock", no_argument, NULL, 'L'},
                                       {NULL, 0, NULL, 0}};
    int rc = -1, c, shard = 0, nshard = 0, seed_given = 0, quiet = 0;
    long long shard_index = -1;
    sched_range shards, *shards_given = NULL;
    long samples = 0;
    unsigned long long seed = 0;
    const char *dir = NULL, *list = NULL;
    bt_opts bo = {.jobs = bt_default_jobs(), .version = CFII_VERSION};
    char **sets = calloc((size_t)ac + 1, sizeof *sets);
    scn_axis *axes = calloc((size_t)ac + 1, sizeof *axes);
    size_t nsets = 0, naxes = 0;
    scn_scenario *s = NULL;
    sw_def *d = NULL;
    cfii_msg msg = {{0}};
    unsigned char *data = NULL;
    size_t len = 0;
    /* A signal ends the sweep at any stage, also while millions of runs are
     * being set up (the stages poll the flag). */
    catch_signals(1);
    bo.stop = &interrupted;
    if (!sets || !axes) {
        rc = CFII_ENOMEM;
        goto out;
    }
    optind = 1;
    opterr = 0;
    while (rc < 0 && (c = getopt_long(ac, av, ":d:j:S:q", lo, NULL)) != -1) {
        unsigned long long x;
        switch (c) {
        case 'd':
            dir = optarg;
            if (!*dir) rc = usage_error("%s", "-d needs a folder name, and it is empty");
            break;
        case 'l':
            list = optarg;
            break;
        case 'k':
            bo.keep_csv = 1;
            break;
        case 'f':
            bo.fresh = 1;
            break;
        case 'R':
            bo.fresh = 0;
            break;
        case 'L':
            bo.new_lock = 1;
            break;
        case 'q':
            quiet = 1;
            break;
        case 'S':
            rc = add_set(sets, &nsets, optarg) ? CFII_EUSAGE : -1;
            break;
        case 'g':
        case 'r':
            if ((c == 'g' ? sw_parse_grid(optarg, &axes[naxes], &msg)
                          : sw_parse_random(optarg, 0, &axes[naxes], &msg))) {
                fprintf(stderr, "cfii: %s\nTry 'cfii --help'.\n", msg.text);
                rc = CFII_EUSAGE;
            } else {
                naxes++;
                /* One axis per path: a second would replace the first. */
                for (size_t k = 0; k + 1 < naxes && rc < 0; k++)
                    if (!strcmp(axes[k].path, axes[naxes - 1].path))
                        rc = usage_error("%s is swept twice on the command line (--grid or "
                                         "--random); give its values in one axis",
                                         axes[k].path);
            }
            break;
        case 'n':
            if (parse_whole(optarg, 1, SW_MAX_RUNS, &x))
                samples = (long)x;
            else
                rc = usage_error("--samples %s: expected a whole number from 1 to " SW_MAX_RUNS_S,
                                 optarg);
            break;
        case 'e':
            seed_given = 1;
            if (!parse_whole(optarg, 0, ULLONG_MAX, &seed))
                rc = usage_error("--seed %s: expected a whole number from 0 to "
                                 "18446744073709551615",
                                 optarg);
            break;
        case 'j':
            if (parse_whole(optarg, 1, 4096, &x))
                bo.jobs = (int)x;
            else
                rc = usage_error("--jobs %s: expected 1 to 4096", optarg);
            break;
        case 'h':
            if (sw_parse_shard(optarg, &shard, &nshard, &msg)) rc = usage_error("%s", msg.text);
            break;
        case 'H':
            if (sched_parse_shards(optarg, &shards, &msg))
                rc = usage_error("%s", msg.text);
            else
                shards_given = &shards;
            break;
        case 'I':
            if (sched_parse_index(optarg, &shard_index, &msg)) rc = usage_error("%s", msg.text);
            break;
        default:
            rc = option_error(c, av);
            break;
        }
    }
    if (rc >= 0) goto out;
    if (ac - optind != 1) {
        rc = usage_error("%s", ac - optind < 1 ? "no scenario file given"
                                               : "only one scenario file may be given");
        goto out;
    }
    if (!dir) {
        rc = usage_error("%s", "sweep needs an output directory (-d OUTDIR)");
        goto out;
    }
    if (nshard && (shards_given || shard_index >= 0)) {
        rc = usage_error("%s", "--shard I/N is the share itself: give it without --shards and "
                               "--shard-index");
        goto out;
    }
    if (shard_index >= 0 && !shards_given) {
        rc = usage_error("%s", "--shard-index needs --shards (N, or the array's range "
                               "FIRST-LAST[:STEP])");
        goto out;
    }
    /* Else the scheduler's job-array variables (or --shard-index) and
     * --shards choose; nothing: the whole sweep. */
    if (!nshard) {
        cfii_msg why = {{0}};
        if (sched_shard(shard_index, shards_given, &shard, &nshard, &why)) {
            rc = usage_error("%s", why.text);
            goto out;
        }
        if (!nshard) shard = nshard = 1;
    }
    bo.shard = shard;
    bo.nshard = nshard;
    /* Nothing given is overwritten: not the scenario, nor the list file. */
    if (bt_check_input(dir, &bo, "scenario", av[optind], &msg) ||
        (list && bt_check_input(dir, &bo, "list file", list, &msg))) {
        rc = usage_error("%s", msg.text);
        goto out;
    }
    bo.progress = !quiet && isatty(2);
    const char *scenario = av[optind];
    /* The scenario is read once: every run of this sweep is run from these
     * bytes, whatever happens to the file meanwhile; another process (a
     * resume, a shard) whose file differs is refused (batch.c). */
    if ((rc = scn_read_file(scenario, &data, &len, &msg))) goto fail;
    bo.scenario_data = data;
    bo.scenario_len = len;
    if ((rc = scn_load_buffer(scenario, data, len, sets, nsets, &s, &msg))) goto fail;
    print_warnings(&s->warnings);
    rc = sw_build(s, sets, nsets, axes, naxes, list, samples, seed_given, seed, &d, &msg);
    if (rc == CFII_EUSAGE) {
        rc = usage_error("%s", msg.text);
        goto out;
    }
    if (rc) goto fail;
    /* Run 0 must load and build: this checks every axis's path. */
    {
        char **rs = NULL;
        size_t nrs = 0;
        scn_scenario *s0 = NULL;
        cl_model *m0 = NULL;
        if ((rc = sw_run_sets(d, 0, &rs, &nrs))) goto fail;
        rc = scn_load_buffer(scenario, data, len, rs, nrs, &s0, &msg);
        if (!rc) rc = cl_build(s0, &m0, &msg);
        if (!rc) print_warnings(cl_warnings(m0));
        cl_free(m0);
        scn_free(s0);
        sw_free_sets(rs, nrs);
        if (rc) {
            cfii_msg_prefix(&msg, "the sweep's first run: ");
            goto fail;
        }
    }
    char **names = calloc(s->nsub + 1, sizeof *names);
    if (!names) {
        rc = CFII_ENOMEM;
        goto fail;
    }
    for (size_t j = 0; j < s->nsub; j++)
        names[j] = s->subs[j].name;
    bt_result res;
    if (interrupted) {
        free(names);
        rc = CFII_EINTR;
        cfii_msgf(&msg, "interrupted before the runs started");
        goto fail;
    }
    rc = bt_sweep(d, dir, names, s->nsub, &bo, &res, &msg);
    free(names);
    if (rc) goto fail;
    if (!quiet)
        fprintf(stderr,
                "cfii: sweep of %zu runs%s: %zu in this share, %zu ran now, %zu were done "
                "already, %zu not ok; %.3g s; summary in %s\n",
                d->nruns, nshard > 1 ? " (sharded)" : "", res.total, res.ran, res.skipped,
                res.failed, res.wall_time, res.summary);
    rc = res.failed ? CFII_EBOUND : CFII_OK;
    goto out;
fail:
    fprintf(stderr, "cfii: %s\n", msg.text[0] ? msg.text : cfii_status_str(rc));
out:
    free(data);
    sw_free(d);
    scn_free(s);
    for (size_t i = 0; axes && i < naxes; i++) {
        free(axes[i].path);
        for (size_t j = 0; j < axes[i].nvalues; j++)
            free(axes[i].values[j]);
        free(axes[i].values);
    }
    free(axes);
    free(sets);
    return exit_status(rc);
}

static int cmd_merge(int ac, char **av)
{
    static const struct option lo[] = {{"output", required_argument, NULL, 'o'},
                                       {"quiet", no_argument, NULL, 'q'},
                                       {NULL, 0, NULL, 0}};
    const char *out = NULL;
    int c, quiet = 0;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(ac, av, ":o:q", lo, NULL)) != -1) {
        if (c == 'o')
            out = optarg;
        else if (c == 'q')
            quiet = 1;
        else
            return option_error(c, av);
    }
    if (optind >= ac) return usage_error("%s", "merge needs at least one sweep directory");
    cfii_msg msg = {{0}};
    size_t n = 0;
    cfii_status rc = bt_merge(av + optind, (size_t)(ac - optind), out, &n, &msg);
    if (rc)
        fprintf(stderr, "cfii: %s\n", msg.text);
    else if (!quiet)
        fprintf(stderr, "cfii: merged %zu runs into %s\n", n, msg.text);
    return (int)rc;
}

int cli_main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"summary", required_argument, NULL, 's'},
        {"set", required_argument, NULL, 'S'},    {"quiet", no_argument, NULL, 'q'},
        {"json", required_argument, NULL, 'J'},   {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},      {NULL, 0, NULL, 0}};
    opts o = {0};
    int rc;
    if (argc < 2) return usage_error("%s", "no command given");
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(usage_text, stdout);
        return stdout_status(0);
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        print_version();
        return stdout_status(0);
    }
    o.cmd = argv[1];
    if (!strcmp(o.cmd, "sweep")) return cmd_sweep(argc - 1, argv + 1);
    if (!strcmp(o.cmd, "merge")) return cmd_merge(argc - 1, argv + 1);
    if (strcmp(o.cmd, "run") && strcmp(o.cmd, "check"))
        return usage_error("unknown command '%s' (commands: run, check, sweep, merge)", o.cmd);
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
            if (!*optarg)
                rc = usage_error(
                    "%s", "-o needs a file name (or - for standard output), and it is empty");
            break;
        case 's':
            o.summary = optarg;
            if (!*optarg)
                rc = usage_error(
                    "%s",
                    "--summary needs a file name (or - for standard output), and it is empty");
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
        case 'J':
            o.json = optarg;
            if (!*optarg)
                rc = usage_error(
                    "%s", "--json needs a file name (or - for standard output), and it is empty");
            break;
        case 'h':
            fputs(usage_text, stdout);
            rc = stdout_status(0);
            break;
        case 'V':
            print_version();
            rc = stdout_status(0);
            break;
        default:
            rc = option_error(c, av);
            break;
        }
    }
    if (rc < 0) {
        if (ac - optind != 1)
            rc = usage_error("%s", ac - optind < 1 ? "no scenario file given"
                                                   : "only one scenario file may be given");
        else if (!strcmp(o.cmd, "check") && (o.output || o.summary))
            rc = usage_error("%s", "check takes no --output or --summary (--json FILE writes "
                                   "what the scenario resolved to)");
        else if (!strcmp(o.cmd, "run") && o.json)
            rc = usage_error("%s", "run takes no --json (--summary FILE writes the run's JSON)");
        else if (o.json && of_same_file(o.json, av[optind]))
            rc = usage_error("--json %s is the scenario itself, which it would replace", o.json);
        else {
            o.scenario = av[optind];
            rc = !strcmp(o.cmd, "check") ? cmd_check(&o) : cmd_run(&o);
        }
    }
    free(o.sets);
    return rc;
}
