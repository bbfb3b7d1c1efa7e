/*
 * sched.h: the share of a sweep that one task of a batch system's job array
 * runs, from the scheduler's own variables (SLURM, PBS Pro and OpenPBS,
 * Torque, Grid Engine, LSF, Flux) or from a task index given on the command
 * line (HTCondor's $(Process)).
 *
 * A task's share is its place among the array's indices FIRST, FIRST + STEP,
 * ..., FIRST + (COUNT - 1) STEP: the task of index FIRST runs share 1 of
 * COUNT. What a scheduler does not say (PBS, Torque and Flux give only the
 * index; LSF no first index) comes from --shards: N (the indices 0 to N - 1)
 * or FIRST-LAST[:STEP], the range as given to the scheduler.
 */
#ifndef CFII_SCHED_H
#define CFII_SCHED_H

#include "cfii/error.h"

/* An array's indices as --shards gives them; -1 where it says nothing. */
typedef struct sched_range {
    long long first, last, step, count;
    const char *arg; /* the option's value, for messages */
} sched_range;

/* Parses --shards: "N" (1 <= N <= SW_MAX_SHARDS: the indices 0 to N - 1)
 * or "FIRST-LAST[:STEP]" (0 <= FIRST <= LAST <= INT_MAX, STEP >= 1: the
 * indices FIRST, FIRST + STEP, ... up to LAST, as qsub -J and bsub -J
 * read them), decimal digits only. */
cfii_status sched_parse_shards(const char *arg, sched_range *r, cfii_msg *msg);

/* Parses --shard-index: a whole number from 0 to INT_MAX. */
cfii_status sched_parse_index(const char *arg, long long *index, cfii_msg *msg);

/* The share (1-based) *shard of *nshard that this task runs. index >= 0 is
 * --shard-index, which the environment does not override; else the index
 * comes from the variables of the one scheduler whose index variable is set
 * (unset, empty, Grid Engine's "undefined" and LSF's 0 count as not set).
 * range is --shards, or NULL. *nshard = 0 when nothing says the sweep is
 * sharded. CFII_EUSAGE, with the variables named in msg, when a variable
 * is not a whole number, the values do not describe one range with one
 * step that holds the index, the count is unknown, --shards does not match
 * the variables, or two schedulers' variables are set. */
cfii_status sched_shard(long long index, const sched_range *range, int *shard, int *nshard,
                        cfii_msg *msg);

#endif
