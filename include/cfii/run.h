/*
 * run.h: one complete run of a scenario: load with overrides, build the
 * closed loop, integrate, write the CSV and summary, check the bounds. The
 * CLI's `cfii run` and every run of a sweep go through run_file.
 */
#ifndef CFII_RUN_H
#define CFII_RUN_H

#include <stdio.h>

#include "cfii/error.h"
#include "cfii/integrator.h"
#include "cfii/output.h"

typedef struct run_opts {
    const char *csv;     /* the CSV to write ("-": stdout), or NULL for none */
    const char *summary; /* the summary JSON, or NULL */
    const char *version; /* cfii's version, for the summary */
    FILE *diag;          /* warnings, bound failures and a progress bar go here; NULL: silent */
    int progress;        /* draw a progress bar on diag */
    const volatile int *stop;  /* when it becomes non-zero the run stops (CFII_EINTR), its
                                  CSV kept under the partial name; NULL: never */
    const unsigned char *data; /* the scenario's bytes, read already (a sweep's), or NULL:
                                  read the file */
    size_t len;
} run_opts;

typedef struct run_outcome {
    cfii_status status; /* CFII_OK, CFII_EBOUND, or the failure */
    cfii_msg msg;       /* the failure, when status is neither */
    double wall_time, t_reached;
    integ_stats stats;
    size_t nsub;
    char **subnames;         /* nsub */
    out_submetrics *metrics; /* nsub, when the run started */
    char *csv_name;          /* where the CSV is now (final or partial), or NULL */
    int csv_complete;        /* csv_name is the final name, the CSV complete */
    size_t nexpect;          /* the expect bounds checked (their windows within the run) */
} run_outcome;

/* Runs a scenario; *out is always filled (clear it with run_outcome_clear). */
void run_file(const char *scenario, char *const *sets, size_t nsets, const run_opts *o,
              run_outcome *out);
void run_outcome_clear(run_outcome *out);

#endif
