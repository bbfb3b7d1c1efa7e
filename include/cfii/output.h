/*
 * output.h: what a run writes: the CSV of the selected signals (to a
 * temporary name, renamed only when the run completes), the per-subsystem
 * metrics and the `expect` bound checks computed from the output samples, and
 * the summary JSON.
 */
#ifndef CFII_OUTPUT_H
#define CFII_OUTPUT_H

#include <stdio.h>

#include "cfii/closedloop.h"
#include "cfii/error.h"
#include "cfii/integrator.h"
#include "cfii/ofile.h"
#include "cfii/scenario.h"

typedef struct out_run out_run;

/* Resolves output.columns (names or shell patterns such as "s1.*") into
 * column indices; "t" always comes first. For `cfii check` too. */
cfii_status out_select(const cl_model *m, const scn_scenario *s, size_t **idx, size_t *n,
                       cfii_msg *msg);

/* Starts a run's output. csv_path NULL writes no CSV; "-" writes to stdout.
 * A file is written as csv_path + ".partial" until out_close commits it. */
cfii_status out_open(cl_model *m, const scn_scenario *s, const char *csv_path, out_run **out,
                     cfii_msg *msg);

/* One output sample (the integrator's callback; ud is the out_run). With a
 * CSV the row is taken by the writer thread, and a row whose signals are not
 * finite is reported (CFII_ESOLVER) at a later call or by out_close. */
cfii_status out_row(void *ud, double t, const double *y, cfii_msg *msg);

/* How a run ended: commit renames the CSV to its final name; keep leaves the
 * partial file (solver failure); discard removes it. A row the writer found
 * not finite makes it CFII_ESOLVER, with its message, and keeps the partial
 * file: that row came before whatever else ended the run. */
typedef enum out_end { OUT_COMMIT, OUT_KEEP_PARTIAL, OUT_DISCARD } out_end;
cfii_status out_close(out_run *r, out_end how, cfii_msg *msg);

/* The name the CSV has now (final or partial), or NULL. */
const char *out_csv_name(const out_run *r);
/* Whether the CSV is complete under its final name (out_close committed it). */
int out_csv_complete(const out_run *r);

/* Checks every expect bound; prints each failure to err (if not NULL),
 * writes them into msg (if not NULL; "bound failed: |s1.e| reaches ... (by
 * ...)", joined by "; ") and returns CFII_EBOUND if any failed. */
cfii_status out_check_expect(const out_run *r, FILE *err, cfii_msg *msg);

typedef struct out_meta {
    const char *status;
    double wall_time;
    const integ_stats *stats;
    const char *version;
    const char *message; /* failure message, or NULL */
    FILE *diag;          /* the warning that a field was not UTF-8 goes here; NULL: none */
} out_meta;

/* Writes the summary JSON into o (opened with of_open) and commits it, in
 * UTF-8: bytes of a text (the scenario's file name, say) that are not are
 * written as U+FFFD, with a warning to meta->diag naming the fields. */
cfii_status out_summary(const out_run *r, of_file *o, const out_meta *meta, cfii_msg *msg);

/* `cfii check --json`: what the scenario resolved to, as JSON (for the plot
 * scripts, which read no scenario themselves): the time grid, the settle
 * time, the CSV's columns, each subsystem's input and limit, the limits by
 * column (S.u and S.v) and the expect bounds with their windows. */
cfii_status out_resolved(const cl_model *m, const scn_scenario *s, const char *path,
                         const char *version, cfii_msg *msg);

/* The metrics of subsystem j so far (docs/model.md has none; these are the
 * runner's: max |e| overall and after the settle time, IAE, ISE, RMS of e
 * after the settle time, time with |v| >= uM, control energy). */
typedef struct out_submetrics {
    double max_e, max_e_settle, iae, ise, rms_settle, sat_time, energy;
} out_submetrics;
void out_metrics(const out_run *r, size_t j, out_submetrics *m);

/* The last output time written (the start time before any row). */
double out_t_reached(const out_run *r);

void out_free(out_run *r);

#endif
