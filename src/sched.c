/*
 * sched.c: which share of a sweep a task of a job array runs, from the
 * variables its scheduler sets, --shards and --shard-index (sched.h).
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/sched.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/sweep.h"

/* A scheduler's job-array variables (NULL: it sets none such). */
typedef struct scheduler {
    const char *name;
    const char *index, *first, *last, *step, *count;
    const char *undefined; /* a value of any of them that means unset */
    int zero_none;         /* an index of 0 means not an array job */
    long long first_default;
} scheduler;

static const scheduler schedulers[] = {
    {"SLURM", "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
     "SLURM_ARRAY_TASK_STEP", "SLURM_ARRAY_TASK_COUNT", NULL, 0, 0},
    {"PBS", "PBS_ARRAY_INDEX", NULL, NULL, NULL, NULL, NULL, 0, 0},
    {"Torque", "PBS_ARRAYID", NULL, NULL, NULL, NULL, NULL, 0, 0},
    {"Grid Engine", "SGE_TASK_ID", "SGE_TASK_FIRST", "SGE_TASK_LAST", "SGE_TASK_STEPSIZE", NULL,
     "undefined", 0, 1},
    {"LSF", "LSB_JOBINDEX", NULL, "LSB_JOBINDEX_END", "LSB_JOBINDEX_STEP", NULL, NULL, 1, 1},
    {"Flux", "FLUX_JOB_CC", NULL, NULL, NULL, NULL, NULL, 0, 0},
};
#define NSCHED (sizeof schedulers / sizeof schedulers[0])

/* --shard-index, as a scheduler that gives only the index. */
static const scheduler by_option = {
    "--shard-index", "--shard-index", NULL, NULL, NULL, NULL, NULL, 0, 0};

/* s as a whole number from 0 to max into *v: decimal digits only, not
 * empty, range-checked as read; 0 when it is not one. */
static int whole(const char *s, long long max, long long *v)
{
    if (!*s) return 0;
    for (const char *p = s; *p; p++)
        if (*p < '0' || *p > '9') return 0;
    errno = 0;
    const unsigned long long x = strtoull(s, NULL, 10);
    if (errno || x > (unsigned long long)max) return 0;
    *v = (long long)x;
    return 1;
}

/* The len characters at s as a whole number from 0 to max; -1 if not. */
static long long whole_n(const char *s, size_t len, long long max)
{
    char buf[32];
    long long v;
    if (len >= sizeof buf) {
        /* Leading zeros aside, no number up to max is this long. */
        while (len > 1 && *s == '0')
            s++, len--;
        if (len >= sizeof buf) return -1;
    }
    memcpy(buf, s, len);
    buf[len] = 0;
    return whole(buf, max, &v) ? v : -1;
}

cfii_status sched_parse_shards(const char *arg, sched_range *r, cfii_msg *msg)
{
    const char *dash = strchr(arg, '-');
    *r = (sched_range){-1, -1, -1, -1, arg};
    if (!dash) {
        long long n;
        if (whole(arg, SW_MAX_SHARDS, &n) && n >= 1) {
            r->count = n;
            return CFII_OK;
        }
    } else {
        const char *colon = strchr(dash, ':');
        const long long f = whole_n(arg, (size_t)(dash - arg), INT_MAX);
        const char *l = dash + 1;
        const long long last = whole_n(l, colon ? (size_t)(colon - l) : strlen(l), INT_MAX);
        const long long step = colon ? whole_n(colon + 1, strlen(colon + 1), INT_MAX) : 1;
        if (f >= 0 && last >= f && step >= 1) {
            const long long n = (last - f) / step + 1;
            if (n > SW_MAX_SHARDS) {
                cfii_msgf(msg, "--shards %s: %lld tasks are more shares than a sweep takes (%d)",
                          arg, n, SW_MAX_SHARDS);
                return CFII_EUSAGE;
            }
            *r = (sched_range){f, f + (n - 1) * step, step, n, arg};
            return CFII_OK;
        }
    }
    cfii_msgf(msg,
              "--shards %s: expected N (1 to %d: the indices 0 to N - 1) or FIRST-LAST[:STEP] "
              "(0 <= FIRST <= LAST <= %d, STEP >= 1)",
              arg, SW_MAX_SHARDS, INT_MAX);
    return CFII_EUSAGE;
}

cfii_status sched_parse_index(const char *arg, long long *index, cfii_msg *msg)
{
    if (whole(arg, INT_MAX, index)) return CFII_OK;
    cfii_msgf(msg, "--shard-index %s: expected a whole number from 0 to %d", arg, INT_MAX);
    return CFII_EUSAGE;
}

/* The value of a scheduler's variable, or NULL when it is unset, empty or
 * the scheduler's word for unset. */
static const char *value(const scheduler *sc, const char *name)
{
    const char *s = name ? getenv(name) : NULL;
    if (!s || !*s || (sc->undefined && !strcmp(s, sc->undefined))) return NULL;
    return s;
}

/* Whether this task is in an array of the scheduler sc. */
static int present(const scheduler *sc)
{
    const char *s = value(sc, sc->index);
    long long v;
    return s && !(sc->zero_none && whole(s, INT_MAX, &v) && v == 0);
}

/* One quantity of the array, and whether anything said it. */
typedef struct field {
    long long v;
    int set;
} field;

/* The variable name as a whole number into f; -1, with the reason in msg,
 * when it is set and not one. */
static int read_var(const scheduler *sc, const char *name, field *f, cfii_msg *msg)
{
    const char *s = value(sc, name);
    if (!s) return 0;
    if (!whole(s, INT_MAX, &f->v)) {
        cfii_msgf(msg, "%s=%s is not a whole number from 0 to %d", name, s, INT_MAX);
        return -1;
    }
    f->set = 1;
    return 1;
}

/* ", NAME=V" (the first without the comma) at the end of ctx, if f is set. */
static void add_ctx(char *ctx, size_t size, const char *name, const field *f)
{
    const size_t len = strlen(ctx);
    if (name && f->set) snprintf(ctx + len, size - len, "%s%s=%lld", len ? ", " : "", name, f->v);
}

/* --shards's value v of the array's what into f, which the scheduler may
 * have set already: then the two must agree. */
static int merge(field *f, long long v, const char *name, const char *what, const sched_range *r,
                 const char *ctx, cfii_msg *msg)
{
    if (v < 0) return 0;
    if (f->set && f->v != v) {
        cfii_msgf(msg, "%s: --shards %s says the array's %s is %lld, %s says %lld", ctx, r->arg,
                  what, v, name, f->v);
        return -1;
    }
    f->v = v;
    f->set = 1;
    return 0;
}

cfii_status sched_shard(long long index, const sched_range *range, int *shard, int *nshard,
                        cfii_msg *msg)
{
    const scheduler *sc = NULL;
    field id = {index, index >= 0};
    *nshard = 0;
    if (index >= 0) {
        sc = &by_option;
    } else {
        for (size_t k = 0; k < NSCHED; k++) {
            if (!present(&schedulers[k])) continue;
            if (sc) {
                cfii_msgf(msg,
                          "%s=%.40s (%s) and %s=%.40s (%s) are both set: whose array this task "
                          "is in cannot be told; give --shard I/N, or --shard-index I and "
                          "--shards",
                          sc->index, getenv(sc->index), sc->name, schedulers[k].index,
                          getenv(schedulers[k].index), schedulers[k].name);
                return CFII_EUSAGE;
            }
            sc = &schedulers[k];
        }
        if (!sc) {
            if (!range) return CFII_OK;
            cfii_msgf(msg,
                      "--shards %s needs the task's index, and none of SLURM_ARRAY_TASK_ID, "
                      "PBS_ARRAY_INDEX, PBS_ARRAYID, SGE_TASK_ID, LSB_JOBINDEX, FLUX_JOB_CC is "
                      "set: give --shard-index I",
                      range->arg);
            return CFII_EUSAGE;
        }
        if (read_var(sc, sc->index, &id, msg) < 0) return CFII_EUSAGE;
    }
    field first = {0, 0}, last = {0, 0}, step = {0, 0}, count = {0, 0};
    if (read_var(sc, sc->first, &first, msg) < 0 || read_var(sc, sc->last, &last, msg) < 0 ||
        read_var(sc, sc->step, &step, msg) < 0 || read_var(sc, sc->count, &count, msg) < 0)
        return CFII_EUSAGE;
    /* What the task was told, for the messages. */
    char ctx[512] = "";
    if (sc == &by_option)
        snprintf(ctx, sizeof ctx, "--shard-index %lld", id.v);
    else
        add_ctx(ctx, sizeof ctx, sc->index, &id);
    add_ctx(ctx, sizeof ctx, sc->first, &first);
    add_ctx(ctx, sizeof ctx, sc->last, &last);
    add_ctx(ctx, sizeof ctx, sc->step, &step);
    add_ctx(ctx, sizeof ctx, sc->count, &count);
    if (range) {
        const size_t len = strlen(ctx);
        snprintf(ctx + len, sizeof ctx - len, ", --shards %s", range->arg);
    }
    if (step.set && step.v < 1) {
        cfii_msgf(msg, "%s=%lld is not a step", sc->step, step.v);
        return CFII_EUSAGE;
    }
    if (count.set && count.v < 1) {
        cfii_msgf(msg, "%s=%lld is not a number of tasks", sc->count, count.v);
        return CFII_EUSAGE;
    }
    /* --shards fills in what the scheduler does not say; where both say
     * something, they must agree (its last index follows from the rest). */
    if (range && (merge(&first, range->first, sc->first, "first index", range, ctx, msg) < 0 ||
                  merge(&step, range->step, sc->step, "step", range, ctx, msg) < 0 ||
                  merge(&count, range->count, sc->count, "number of tasks", range, ctx, msg) < 0))
        return CFII_EUSAGE;
    const long long s = step.set ? step.v : 1;
    if (!first.set) {
        /* LSF gives the last index and the step, not the first. */
        first.v = sc->first_default;
        if (!sc->first && last.set && count.set) {
            first.v = last.v - (count.v - 1) * s;
            if (first.v < 0) {
                cfii_msgf(msg, "%s: the array cannot have %lld tasks %lld apart up to %lld", ctx,
                          count.v, s, last.v);
                return CFII_EUSAGE;
            }
        }
    }
    if (!count.set) {
        if (!last.set) {
            if (sc->count && sc->last)
                cfii_msgf(msg, "%s: neither %s nor %s says how many tasks there are; give --shards",
                          ctx, sc->count, sc->last);
            else if (sc->last)
                cfii_msgf(msg,
                          "%s: %s is not set, so how many tasks there are is unknown; give "
                          "--shards",
                          ctx, sc->last);
            else
                cfii_msgf(msg,
                          "%s: %s does not say how many tasks its array has; give --shards N "
                          "(the indices 0 to N - 1) or --shards FIRST-LAST[:STEP] (the array's "
                          "range)",
                          ctx, sc->name);
            return CFII_EUSAGE;
        }
        if (last.v < first.v) {
            cfii_msgf(msg, "%s: the last index %lld is below the first, %lld", ctx, last.v,
                      first.v);
            return CFII_EUSAGE;
        }
        count.v = (last.v - first.v) / s + 1;
    }
    const long long n = count.v;
    if (n > SW_MAX_SHARDS) {
        cfii_msgf(msg, "the array's %lld tasks are more shares than --shard takes (%d)", n,
                  SW_MAX_SHARDS);
        return CFII_EUSAGE;
    }
    /* A last index given by the scheduler must be the last task's (or lie
     * before the next step: qsub -J 1-14:2 ends at 13). */
    const long long end = first.v + (n - 1) * s;
    if (last.set && (last.v < end || last.v > end + s - 1)) {
        cfii_msgf(msg,
                  "%s: the array's indices %lld to %lld are not %lld tasks %lld apart (an array "
                  "of a list, such as --array=1,2,5?): its tasks cannot be mapped to shares; "
                  "use one range with one step, or --shard",
                  ctx, first.v, last.v, n, s);
        return CFII_EUSAGE;
    }
    if (id.v < first.v || (id.v - first.v) % s || (id.v - first.v) / s >= n) {
        /* --shards N for an array 1-N: the usual slip. */
        char hint[96] = "";
        if (range && range->first < 0 && !sc->first && id.v == n)
            snprintf(hint, sizeof hint, "; for the indices 1 to %lld give --shards 1-%lld", n, n);
        cfii_msgf(
            msg, "%s: %s%s%lld is not one of the array's indices %lld, %lld, ... (%lld tasks)%s",
            ctx, sc->index, sc == &by_option ? " " : "=", id.v, first.v, first.v + s, n, hint);
        return CFII_EUSAGE;
    }
    *shard = (int)((id.v - first.v) / s + 1);
    *nshard = (int)n;
    return CFII_OK;
}
