/* check_paper.c: the paper's comparisons, simulated for real: the Nussbaum
 * last step on Example 1 (Fig. 4), the input-inertia generalisation of
 * docs/model.md section 6, and Example 2 (CyberShip II) with Controller 1
 * (Lyapunov adaptation) and Controller 2 (I&I). */
#define _POSIX_C_SOURCE 200809L
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "support.h"

/* Every column finite, and |x| below the bound for the named prefixes. */
static void assert_bounded(const run_result *r, double bound)
{
    for (size_t c = 0; c < r->ncol; c++) {
        double mx = run_max_abs(r, r->names[c], -1e300, 1e300);
        ck_assert_msg(isfinite(mx), "%s is not finite", r->names[c]);
        if (strstr(r->names[c], ".w") || strstr(r->names[c], ".v") || strstr(r->names[c], ".u") ||
            strstr(r->names[c], ".chihat"))
            continue; /* the actuator signals and chihat have their own scales and checks */
        ck_assert_msg(mx < bound, "%s reaches %g", r->names[c], mx);
    }
}

START_TEST(nussbaum_example1)
{
    run_result r;
    run_scenario(src_path("scenarios/example1_nussbaum.yaml"), NULL, 0, &r);
    ck_assert_msg(r.status == CFII_OK, "%s", r.msg.text);
    ck_assert_uint_eq(r.nrow, 2001);
    ck_assert_int_ge(run_col(&r, "s1.nussbaum_X"), 0);
    ck_assert_int_lt(run_col(&r, "s1.chihat"), 0);
    assert_bounded(&r, 100);
    ck_assert_double_le(run_max_abs(&r, "s1.u", 0, 20), 80);
    ck_assert_double_le(run_max_abs(&r, "s2.u", 0, 20), 170);
    double e1 = run_max_abs(&r, "s1.e", 10, 20), e2 = run_max_abs(&r, "s2.e", 10, 20);
    printf("nussbaum: max|e| on [10, 20]: s1 %.4g, s2 %.4g\n", e1, e2);
    /* The paper's claim (Fig. 4): the Nussbaum law does worse than the
     * bounding law's 0.02. How far it is (0.128 and 0.087) is not asserted
     * here from cfii's own runs: the whole run is compared with the
     * independent reference in check_reference (example1_nussbaum). */
    ck_assert_double_gt(e1, 0.02);
    ck_assert_double_gt(e2, 0.02);
    run_result_free(&r);
}
END_TEST

/* Writes a copy of a scenario with `inertia: ROWS` added to its controller. */
static void with_inertia(const char *src, const char *rows, char *out, size_t size)
{
    FILE *f = fopen(src, "r");
    ck_assert_ptr_nonnull(f);
    snprintf(out, size, "/tmp/cfii-inertia-XXXXXX");
    int fd = mkstemp(out);
    ck_assert_int_ge(fd, 0);
    FILE *o = fdopen(fd, "w");
    char line[4096];
    while (fgets(line, sizeof line, f)) {
        fputs(line, o);
        if (!strcmp(line, "controller:\n")) fprintf(o, "  inertia: %s\n", rows);
    }
    fclose(f);
    fclose(o);
}

START_TEST(identity_inertia_is_bit_for_bit)
{
    char path[256];
    with_inertia(src_path("scenarios/example1.yaml"), "[[1, 0], [0, 1]]", path, sizeof path);
    /* LAPACK's LU on the states' own order: the dense solver would split
     * the plain loop's matrix in two (subsystem 1 does not see subsystem
     * 2), which M couples, and a different factorisation differs in bits. */
    static const char *const short_run[] = {"time.end=5", "solver.linear_solver=lapack"};
    run_result plain, coupled;
    run_scenario(src_path("scenarios/example1.yaml"), short_run, 2, &plain);
    run_scenario(path, short_run, 2, &coupled);
    unlink(path);
    ck_assert_msg(plain.status == CFII_OK && coupled.status == CFII_OK, "%s %s", plain.msg.text,
                  coupled.msg.text);
    ck_assert_uint_eq(plain.nrow, coupled.nrow);
    ck_assert_uint_eq(plain.ncol, coupled.ncol);
    ck_assert_int_eq(plain.stats.steps, coupled.stats.steps);
    ck_assert_msg(!memcmp(plain.data, coupled.data, plain.nrow * plain.ncol * sizeof(double)),
                  "M = I differs from the plain controller");
    run_result_free(&plain);
    run_result_free(&coupled);
}
END_TEST

START_TEST(random_spd_inertia_tracks)
{
    FILE *f = fopen(src_path("tests/data/inertia_linear.yaml.in"), "r");
    ck_assert_ptr_nonnull(f);
    char tmpl[8192];
    size_t len = fread(tmpl, 1, sizeof tmpl - 1, f);
    tmpl[len] = 0;
    fclose(f);
    srand(7);
    for (int draw = 0; draw < 4; draw++) {
        /* M = A A^T + I/2 with A uniform in [-1, 1]. */
        double a[4];
        for (int i = 0; i < 4; i++)
            a[i] = 2 * (rand() / (double)RAND_MAX) - 1;
        double m11 = a[0] * a[0] + a[1] * a[1] + 0.5, m12 = a[0] * a[2] + a[1] * a[3];
        double m22 = a[2] * a[2] + a[3] * a[3] + 0.5;
        char text[9000], path[64] = "/tmp/cfii-spd-XXXXXX", num[3][32];
        snprintf(num[0], sizeof num[0], "%.17g", m11);
        snprintf(num[1], sizeof num[1], "%.17g", m12);
        snprintf(num[2], sizeof num[2], "%.17g", m22);
        const char *keys[3] = {"@M11@", "@M12@", "@M22@"};
        size_t o = 0;
        for (const char *p = tmpl; *p && o < sizeof text - 40;) {
            int hit = -1;
            for (int k = 0; k < 3; k++)
                if (!strncmp(p, keys[k], 5)) hit = k;
            if (hit >= 0) {
                o += (size_t)snprintf(text + o, sizeof text - o, "%s", num[hit]);
                p += 5;
            } else {
                text[o++] = *p++;
            }
        }
        text[o] = 0;
        int fd = mkstemp(path);
        ck_assert_int_ge(fd, 0);
        ck_assert_int_eq(write(fd, text, o), (long)o);
        close(fd);
        run_result r;
        run_scenario(path, NULL, 0, &r);
        unlink(path);
        ck_assert_msg(r.status == CFII_OK, "%s", r.msg.text);
        double ea = run_max_abs(&r, "a.e", 5, 10), eb = run_max_abs(&r, "b.e", 5, 10);
        printf("inertia M = [[%.3f, %.3f], [%.3f, %.3f]]: max|e| on [5, 10]: a %.3g, b %.3g\n", m11,
               m12, m12, m22, ea, eb);
        ck_assert_double_lt(ea, 0.01);
        ck_assert_double_lt(eb, 0.01);
        run_result_free(&r);
    }
}
END_TEST

static void usv(const char *adaptation)
{
    char set[64];
    snprintf(set, sizeof set, "controller.adaptation=%s", adaptation);
    const char *sets[] = {set};
    run_result r;
    run_scenario(src_path("scenarios/example2_usv.yaml"), sets, 1, &r);
    ck_assert_msg(r.status == CFII_OK, "%s: %s", adaptation, r.msg.text);
    ck_assert_uint_eq(r.nrow, 3001);
    assert_bounded(&r, 1e4);
    const char *u[] = {"surge.u", "sway.u", "yaw.u"};
    const double lim[] = {60, 60, 5};
    for (int j = 0; j < 3; j++)
        ck_assert_double_le(run_max_abs(&r, u[j], 0, 30), lim[j]);
    double ex = run_max_abs(&r, "ex", 20, 30), ey = run_max_abs(&r, "ey", 20, 30);
    double ep = run_max_abs(&r, "epsi", 20, 30);
    printf("usv, %s: max|ex|, |ey|, |epsi| on [20, 30]: %.4g %.4g %.4g (%ld steps)\n", adaptation,
           ex, ey, ep, r.stats.steps);
    /* A sanity check that the ship follows the path, with margins (the x
     * error stays near 0.23 m as the paper's tiny psi_1 freezes the surge
     * bound; docs/results.md): the trajectories themselves are compared
     * with the independent reference in check_reference (usv_ii,
     * usv_lyapunov), to 1e-8 at rtol 1e-10. */
    ck_assert_double_lt(ex, 0.5);
    ck_assert_double_lt(ey, 0.2);
    ck_assert_double_lt(ep, 0.02);
    run_result_free(&r);
}

START_TEST(usv_controller2_ii)
{
    usv("ii");
}
END_TEST

START_TEST(usv_controller1_lyapunov)
{
    usv("lyapunov");
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {nussbaum_example1,         identity_inertia_is_bit_for_bit,
                                  random_spd_inertia_tracks, usv_controller2_ii,
                                  usv_controller1_lyapunov,  NULL};
    return run_tests("paper", "comparisons", NULL, NULL, 0, tests);
}
