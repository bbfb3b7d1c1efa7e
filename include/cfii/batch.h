/*
 * batch.h: running a sweep on this machine's cores, sharded for a cluster,
 * resumable, and merging the shards.
 *
 * OUTDIR/sweep.def   the sweep's definition and id, the cfii and SUNDIALS
 *                    versions and the lock file's identity (a rerun must
 *                    match all of them, and so the scenario's SHA-256)
 * OUTDIR/runs/ID.row one finished run's summary row, written through
 *                    ofile.h (durable, then renamed), so a crash or a kill
 *                    loses no finished run and leaves no half row
 * OUTDIR/runs/ID.csv the run's CSV, with keep_csv
 * OUTDIR/sweep.lock  record locks: byte 1 + k is held by the process that
 *                    runs run k, byte 0 while sweep.def is read or written,
 *                    so that shards and sweeps can share OUTDIR at once
 * OUTDIR/summary.csv (or summary-shard-I-of-N.csv) the rows of this sweep
 *                    (or shard) in run order, written when it ends
 */
#ifndef CFII_BATCH_H
#define CFII_BATCH_H

#include "cfii/error.h"
#include "cfii/sweep.h"

typedef struct bt_opts {
    int jobs;          /* runs at once (processes) */
    int shard, nshard; /* this share (1-based) of nshard; nshard <= 1: all */
    int keep_csv;      /* keep each run's CSV */
    int fresh;         /* forget the runs already finished (default: resume) */
    int progress;      /* a progress line on stderr */
    int new_lock;      /* take up a sweep whose sweep.lock was removed or replaced */
    const char *version;
    const volatile int *stop; /* non-zero: stop (running runs are ended, CFII_EINTR) */
    /* The scenario's bytes as read when the sweep started: every run of
     * this process is run from them, not from the file again. */
    const unsigned char *scenario_data;
    size_t scenario_len;
} bt_opts;

typedef struct bt_result {
    size_t total;       /* runs in this shard */
    size_t skipped;     /* already finished (before, or by another process) */
    size_t ran, failed; /* run now; not ok (all of this shard, old and new) */
    double wall_time;
    char summary[4096]; /* the summary file written */
} bt_result;

/* The default of --jobs: the CPUs this process may run on (its affinity
 * mask, as taskset, a batch system's cpuset or `nproc` set it), and no more
 * than a cgroup's CPU quota allows (cpu.max, or cpu.cfs_quota_us over
 * cpu.cfs_period_us, rounded up), at least 1. */
int bt_default_jobs(void);

/* Runs the runs of a sweep (those of the shard) that are not finished yet.
 * subnames are the subsystems, for the metric columns. */
cfii_status bt_sweep(const sw_def *d, const char *outdir, char *const *subnames, size_t nsub,
                     const bt_opts *o, bt_result *res, cfii_msg *msg);

/* Refuses (CFII_EUSAGE, with a message) an input of the sweep (what: "scenario",
 * "list file") that is one of the files the sweep writes in outdir. */
cfii_status bt_check_input(const char *outdir, const bt_opts *o, const char *what, const char *path,
                           cfii_msg *msg);

/* Joins the runs of one sweep found in dirs into one summary (out, or
 * dirs[0]/summary.csv). Missing or doubled runs, or a run that ended in an I/O error, make it fail
 * (CFII_EBOUND, the message lists them) and write nothing. */
cfii_status bt_merge(char *const *dirs, size_t ndirs, const char *out, size_t *nruns,
                     cfii_msg *msg);

#endif
