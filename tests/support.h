/* support.h: helpers shared by the tests: running a scenario through the
 * library and keeping every signal at every output time. */
#ifndef CFII_TEST_SUPPORT_H
#define CFII_TEST_SUPPORT_H

#include <stddef.h>

#include "cfii/closedloop.h"
#include "cfii/error.h"
#include "cfii/integrator.h"
#include "cfii/scenario.h"

typedef struct run_result {
    cfii_status status;
    cfii_msg msg;
    size_t ncol, nrow;
    char **names; /* ncol */
    double *data; /* nrow x ncol, row-major */
    integ_stats stats;
} run_result;

/* Path of a file in the source tree. */
const char *src_path(const char *rel);

/* Loads, builds and integrates a scenario with the given --set overrides. */
void run_scenario(const char *path, const char *const *sets, size_t nsets, run_result *out);
void run_result_free(run_result *r);

/* Column index by name, or -1. */
long run_col(const run_result *r, const char *name);
double run_at(const run_result *r, size_t row, long col);

/* Runs a suite without forking (no time limit; readable under valgrind);
 * returns the exit status. */
struct Suite;
int run_suite(struct Suite *s);

/* A suite of one test case, tests (NULL-ended) with the fixture setup and
 * teardown (either may be NULL; once: run them once around all the tests,
 * not around each), run by run_suite; returns its exit status. */
struct TTest;
int run_tests(const char *suite, const char *tcase, void (*setup)(void), void (*teardown)(void),
              int once, const struct TTest *const *tests);

/* Loads a scenario with overrides and builds its closed loop, asserting
 * both; *s receives the scenario (scn_free it after cl_free). */
cl_model *build_model(const char *path, char *const *sets, size_t nsets, scn_scenario **s);

/* A random state near y (rand()): each entry scaled by 1 +- 10 % and moved
 * by +- 0.025. */
void random_state_near(const double *y, double *out, size_t n);

/* Largest |column| over rows with t in [t0, t1]. */
double run_max_abs(const run_result *r, const char *name, double t0, double t1);

#endif
