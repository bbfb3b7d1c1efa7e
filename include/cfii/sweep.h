/*
 * sweep.h: a sweep's definition and its expansion into runs.
 *
 * A sweep is a base scenario, the --set overrides every run shares, and its
 * axes: the lines of a list file (each line the overrides of one run), grid
 * axes (a path and its values; several give the Cartesian product) and
 * random axes (a path and a uniform or log-uniform range, drawn `samples`
 * times per grid point). Runs = list lines x grid points x samples, in that
 * order with the last grid axis fastest. Run k's overrides are computed from
 * k alone, and random draws from (seed, k, axis) alone, so the same sweep
 * gives the same run ids and the same values on every machine and shard.
 */
#ifndef CFII_SWEEP_H
#define CFII_SWEEP_H

#include <stddef.h>

#include "cfii/error.h"
#include "cfii/scenario.h"

/* The most runs a sweep may have, and shares a sweep may be split into. */
#define SW_MAX_RUNS 100000000UL
#define SW_MAX_RUNS_S "100000000"
#define SW_MAX_SHARDS 1000000

typedef struct sw_def {
    char *scenario;
    char sha256[65]; /* of the scenario file */
    char **base;     /* overrides of every run */
    size_t nbase;
    scn_axis *axes; /* grid axes first, then random axes, each in given order */
    size_t naxes, ngrid_axes;
    char **lines; /* list file lines (each: PATH=VALUE words) */
    size_t nlines;
    long samples;
    unsigned long long seed;
    size_t ngrid; /* grid points */
    size_t nruns; /* lines x grid points x samples */
    char id[65];  /* SHA-256 of the canonical definition */
    char *canonical;
} sw_def;

/* Command-line axes: "PATH=v1,v2,..." (grid) and "PATH=lo:hi" or
 * "PATH=lo:hi:log" (random, uniform or log-uniform; log also when log != 0). */
cfii_status sw_parse_grid(const char *arg, scn_axis *out, cfii_msg *msg);
cfii_status sw_parse_random(const char *arg, int log, scn_axis *out, cfii_msg *msg);

/* Builds the definition from the scenario's `sweep:` section and the
 * command line's axes (which replace a scenario axis of the same path),
 * list file and samples/seed (0 / NULL: the scenario's). */
cfii_status sw_build(const scn_scenario *s, char *const *base, size_t nbase, const scn_axis *cli,
                     size_t ncli, const char *list, long samples, int seed_given,
                     unsigned long long seed, sw_def **out, cfii_msg *msg);
void sw_free(sw_def *d);

/* The overrides of run k (base first), as owned strings. */
cfii_status sw_run_sets(const sw_def *d, size_t k, char ***sets, size_t *n);
void sw_free_sets(char **sets, size_t n);

/* The value of every axis for run k ("" for the list column when there is no
 * list), in the order of sw_columns. */
cfii_status sw_run_values(const sw_def *d, size_t k, char ***vals, size_t *n);

/* The names of the swept columns: "list" (when there is a list) and each axis path. */
size_t sw_ncolumns(const sw_def *d);
const char *sw_column(const sw_def *d, size_t i);

/* The SHA-256 of text's len bytes as 64 hex digits and a NUL. */
void sw_sha256_hex(const char *text, size_t len, char hex[65]);

/* "r0042": the stable id of run k. */
void sw_run_id(const sw_def *d, size_t k, char *buf, size_t size);

/* Run k belongs to shard i of n (1-based i). */
int sw_in_shard(size_t k, int i, int n);

/* Parses "I/N" (1 <= I <= N <= SW_MAX_SHARDS, decimal digits only). */
cfii_status sw_parse_shard(const char *arg, int *i, int *n, cfii_msg *msg);

#endif
