/* check_scenario.c: the scenario loader: the catalogue of bad files in
 * tests/data/bad (each names its expected status, message and location in
 * its first lines, and is loaded, built and run as `cfii run` would), --set
 * parsing and application, warnings. */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/closedloop.h"
#include "cfii/output.h"
#include "cfii/run.h"
#include "cfii/scenario.h"
#include "support.h"

/* Load, build and select columns, as `cfii check` does. */
static cfii_status check_file(const char *path, char *const *sets, size_t nsets, cfii_msg *msg)
{
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    size_t *idx = NULL, n = 0;
    cfii_status rc = scn_load(path, sets, nsets, &s, msg);
    if (!rc) rc = cl_build(s, &m, msg);
    if (!rc) rc = out_select(m, s, &idx, &n, msg);
    free(idx);
    cl_free(m);
    scn_free(s);
    return rc;
}

static int cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

START_TEST(bad_catalogue)
{
    const char *dir = src_path("tests/data/bad");
    DIR *d = opendir(dir);
    ck_assert_ptr_nonnull(d);
    char *names[512];
    size_t n = 0;
    for (struct dirent *e; (e = readdir(d)) && n < 512;)
        if (strstr(e->d_name, ".yaml")) names[n++] = strdup(e->d_name);
    closedir(d);
    qsort(names, n, sizeof *names, cmp);
    ck_assert_uint_ge(n, 15);
    int failures = 0;
    for (size_t i = 0; i < n; i++) {
        char path[4096], line[1024], want_msg[1024] = "", want_at[1024] = "";
        int want_status = -1;
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        FILE *f = fopen(path, "r");
        ck_assert_ptr_nonnull(f);
        while (fgets(line, sizeof line, f) && line[0] == '#') {
            line[strcspn(line, "\n")] = 0;
            sscanf(line, "# expect-status: %d", &want_status);
            if (!strncmp(line, "# expect-message: ", 18))
                snprintf(want_msg, sizeof want_msg, "%s", line + 18);
            if (!strncmp(line, "# expect-at: ", 13))
                snprintf(want_at, sizeof want_at, "%s", line + 13);
        }
        fclose(f);
        ck_assert_msg(want_status >= 0 && want_msg[0] && want_at[0], "%s: header incomplete",
                      names[i]);
        /* Load, build and run (without a CSV), as `cfii run` would. */
        run_opts ro = {NULL, NULL, "test", NULL, 0, NULL, NULL, 0};
        run_outcome res;
        run_file(path, NULL, 0, &ro, &res);
        cfii_status st = res.status;
        cfii_msg m = res.msg;
        run_outcome_clear(&res);
        char loc[sizeof path + sizeof want_at + 4];
        if (strcmp(want_at, "none"))
            snprintf(loc, sizeof loc, "%s:%s: ", path, want_at);
        else
            snprintf(loc, sizeof loc, "%s: ", path);
        int ok = (int)st == want_status && strstr(m.text, want_msg) &&
                 !strncmp(m.text, loc, strlen(loc));
        if (!ok) {
            failures++;
            printf("%s: status %d (want %d), message: %s\n  want: %s%s\n", names[i], st,
                   want_status, m.text, loc, want_msg);
        }
        free(names[i]);
    }
    ck_assert_int_eq(failures, 0);
}
END_TEST

START_TEST(missing_file_and_directory)
{
    cfii_msg m;
    ck_assert_int_eq(check_file(src_path("tests/data/no-such-file.yaml"), NULL, 0, &m), CFII_EIO);
    ck_assert_msg(strstr(m.text, "no-such-file.yaml: cannot open"), "%s", m.text);
    ck_assert_int_eq(check_file(src_path("tests/data"), NULL, 0, &m), CFII_EIO);
}
END_TEST

START_TEST(set_parsing)
{
    char **parts = NULL, *value = NULL;
    size_t n = 0;
    cfii_msg m;
    ck_assert_int_eq(scn_parse_set("controller.subsystems.1.eps=2.5", &parts, &n, &value, &m),
                     CFII_OK);
    ck_assert_uint_eq(n, 4);
    ck_assert_str_eq(parts[0], "controller");
    ck_assert_str_eq(parts[2], "1");
    ck_assert_str_eq(parts[3], "eps");
    ck_assert_str_eq(value, "2.5");
    scn_free_parts(parts, n);
    free(value);
    ck_assert_int_eq(scn_parse_set("a=b=c", &parts, &n, &value, &m), CFII_OK);
    ck_assert_str_eq(value, "b=c");
    scn_free_parts(parts, n);
    free(value);
    ck_assert_int_eq(scn_parse_set("a.b=", &parts, &n, &value, &m), CFII_OK);
    ck_assert_str_eq(value, "");
    scn_free_parts(parts, n);
    free(value);
    ck_assert_int_eq(scn_parse_set("novalue", &parts, &n, &value, &m), CFII_EUSAGE);
    ck_assert_msg(strstr(m.text, "expected PATH=VALUE"), "%s", m.text);
    ck_assert_int_eq(scn_parse_set("=3", &parts, &n, &value, &m), CFII_EUSAGE);
    ck_assert_int_eq(scn_parse_set("a..b=3", &parts, &n, &value, &m), CFII_EUSAGE);
    ck_assert_int_eq(scn_parse_set("a.=3", &parts, &n, &value, &m), CFII_EUSAGE);
}
END_TEST

START_TEST(set_application)
{
    char *sets[] = {"controller.tau=0.5",             /* replaces a scalar */
                    "solver.rtol=1e-8",               /* adds a section */
                    "controller.subsystems.0.eps=2",  /* list index */
                    "controller.adaptation=lyapunov", /* adds a key */
                    "disturbances.d1.init.1=0.25",    /* item of a number list */
                    "controller.defaults.k=2*a+1"};   /* typed as the key: an expression */
    scn_scenario *s = NULL;
    cfii_msg m;
    ck_assert_int_eq(scn_load(src_path("tests/data/minimal.yaml"), sets, 6, &s, &m), CFII_OK);
    ck_assert_double_eq(s->tau, 0.5);
    ck_assert_double_eq(s->solver.rtol, 1e-8);
    ck_assert_double_eq(s->subs[0].eps, 2);
    ck_assert_int_eq(s->adaptation, SCN_ADAPT_LYAPUNOV);
    ck_assert_double_eq(s->dists[0].init[1], 0.25);
    ck_assert_double_eq(s->subs[0].ch[0].k, 2.0);
    ck_assert_double_eq(s->subs[0].k_last, 2.0);
    scn_free(s);
}
END_TEST

START_TEST(set_errors_point_at_the_override)
{
    struct {
        char *set;
        const char *msg;
    } cases[] = {
        {"controller.tau=abc", "--set controller.tau=abc: controller.tau must be a number"},
        {"controller.taux=1", "--set controller.taux=1: unknown key 'taux' in controller"},
        {"controller.subsystems.3.eps=2",
         "'3' is not an index of subsystems, a list of 1 items (from 0)"},
        {"controller.subsystems=2",
         "--set controller.subsystems=2: controller.subsystems must be a list"},
        {"controller.tau.x=1", "'tau' is a scalar, it has no member 'x'"},
        {"controller.tau=-1", "--set controller.tau=-1: controller.tau must be positive"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        cfii_msg m = {{0}};
        char *sets[] = {cases[i].set};
        ck_assert_int_eq(check_file(src_path("tests/data/minimal.yaml"), sets, 1, &m),
                         CFII_ESCENARIO);
        ck_assert_msg(strstr(m.text, cases[i].msg), "%s: %s", cases[i].set, m.text);
    }
}
END_TEST

START_TEST(hurwitz_warnings)
{
    char *sets[] = {"controller.defaults.c=-1",
                    "controller.subsystems.0.channels.1.disturbance.Gamma.0=-3"};
    scn_scenario *s = NULL;
    cfii_msg m;
    ck_assert_int_eq(scn_load(src_path("tests/data/minimal.yaml"), sets, 2, &s, &m), CFII_OK);
    int aux = 0, obs = 0;
    for (size_t i = 0; i < s->warnings.n; i++) {
        aux |= strstr(s->warnings.items[i], "(the matrix A of the paper's (48)) is not Hurwitz") !=
               NULL;
        obs |= strstr(s->warnings.items[i], "W - Gamma C is not Hurwitz") != NULL;
    }
    ck_assert_msg(aux && obs, "warnings: %zu", s->warnings.n);
    scn_free(s);
    /* The valid file warns about nothing. */
    ck_assert_int_eq(scn_load(src_path("tests/data/minimal.yaml"), NULL, 0, &s, &m), CFII_OK);
    ck_assert_uint_eq(s->warnings.n, 0);
    ck_assert_str_eq(s->sha256 + 64, "");
    scn_free(s);
}
END_TEST

START_TEST(defaults_and_gain_lists)
{
    char *sets[] = {"controller.subsystems.0.k.0=1"};
    scn_scenario *s = NULL;
    cfii_msg m;
    /* k given per step as a list in the subsystem (through a file with a list). */
    ck_assert_int_eq(scn_load(src_path("scenarios/example1.yaml"), NULL, 0, &s, &m), CFII_OK);
    ck_assert_double_eq(s->tau_alpha, 0.01);
    ck_assert_double_eq(s->subs[1].psi, 1e-4);
    ck_assert_double_eq(s->subs[1].gamma_N, 1e-4); /* defaults to psi */
    ck_assert_double_eq(s->solver.rtol, 1e-6);
    ck_assert_int_eq(s->solver.v_scale, SCN_VSCALE_LIMIT);
    ck_assert_double_eq(s->solver.plant_tol, 0.1);
    ck_assert_double_eq(s->settle, 10);
    scn_free(s);
    /* A path through a missing list is an error, not a silent no-op. */
    ck_assert_int_eq(check_file(src_path("tests/data/minimal.yaml"), sets, 1, &m), CFII_ESCENARIO);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {bad_catalogue,
                                  missing_file_and_directory,
                                  set_parsing,
                                  set_application,
                                  set_errors_point_at_the_override,
                                  hurwitz_warnings,
                                  defaults_and_gain_lists,
                                  NULL};
    return run_tests("scenario", "core", NULL, NULL, 0, tests);
}
