/* support.c: see support.h. */
#include "support.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *src_path(const char *rel)
{
    static char buf[4][4096];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", CFII_SOURCE_DIR, rel);
    return buf[k];
}

cl_model *build_model(const char *path, char *const *sets, size_t nsets, scn_scenario **s)
{
    cl_model *m = NULL;
    cfii_msg msg;
    *s = NULL;
    ck_assert_msg(scn_load(path, sets, nsets, s, &msg) == CFII_OK, "%s", msg.text);
    ck_assert_msg(cl_build(*s, &m, &msg) == CFII_OK, "%s", msg.text);
    return m;
}

void random_state_near(const double *y, double *out, size_t n)
{
    for (size_t i = 0; i < n; i++)
        out[i] = y[i] * (1 + 0.2 * (rand() / (double)RAND_MAX - 0.5)) +
                 0.05 * (rand() / (double)RAND_MAX - 0.5);
}

typedef struct collect {
    cl_model *m;
    run_result *r;
    size_t cap;
} collect;

static cfii_status on_row(void *ud, double t, const double *y, cfii_msg *msg)
{
    collect *c = ud;
    run_result *r = c->r;
    if (r->nrow == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 1024;
        double *d = realloc(r->data, c->cap * r->ncol * sizeof *d);
        if (!d) return CFII_ENOMEM;
        r->data = d;
    }
    if (cl_signals(c->m, t, y, r->data + r->nrow * r->ncol)) {
        cfii_msgf(msg, "non-finite signal at t = %g", t);
        return CFII_ESOLVER;
    }
    r->nrow++;
    return CFII_OK;
}

void run_scenario(const char *path, const char *const *sets, size_t nsets, run_result *out)
{
    memset(out, 0, sizeof *out);
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    out->status = scn_load(path, (char *const *)sets, nsets, &s, &out->msg);
    if (!out->status) out->status = cl_build(s, &m, &out->msg);
    if (!out->status) {
        out->ncol = cl_ncolumns(m);
        out->names = calloc(out->ncol, sizeof *out->names);
        for (size_t c = 0; c < out->ncol; c++)
            out->names[c] = cfii_strdup(cl_column_name(m, c));
        collect c = {m, out, 0};
        out->status = integ_run(m, s, on_row, &c, &out->stats, &out->msg);
    }
    cl_free(m);
    scn_free(s);
}

void run_result_free(run_result *r)
{
    for (size_t c = 0; r->names && c < r->ncol; c++)
        free(r->names[c]);
    free(r->names);
    free(r->data);
    memset(r, 0, sizeof *r);
}

long run_col(const run_result *r, const char *name)
{
    for (size_t c = 0; c < r->ncol; c++)
        if (!strcmp(r->names[c], name)) return (long)c;
    return -1;
}

double run_at(const run_result *r, size_t row, long col)
{
    return r->data[row * r->ncol + (size_t)col];
}

double run_max_abs(const run_result *r, const char *name, double t0, double t1)
{
    long c = run_col(r, name);
    if (c < 0) return NAN;
    double mx = 0;
    for (size_t i = 0; i < r->nrow; i++) {
        double t = run_at(r, i, 0);
        if (t >= t0 - 1e-12 && t <= t1 + 1e-12 && fabs(run_at(r, i, c)) > mx)
            mx = fabs(run_at(r, i, c));
    }
    return mx;
}

int run_suite(Suite *s)
{
    SRunner *sr = srunner_create(s);
    srunner_set_fork_status(sr, CK_NOFORK);
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed ? 1 : 0;
}

int run_tests(const char *suite, const char *tcase, void (*setup)(void), void (*teardown)(void),
              int once, const TTest *const *tests)
{
    Suite *s = suite_create(suite);
    TCase *tc = tcase_create(tcase);
    if (setup || teardown) {
        if (once)
            tcase_add_unchecked_fixture(tc, setup, teardown);
        else
            tcase_add_checked_fixture(tc, setup, teardown);
    }
    for (size_t i = 0; tests[i]; i++)
        tcase_add_test(tc, tests[i]);
    suite_add_tcase(s, tc);
    return run_suite(s);
}
