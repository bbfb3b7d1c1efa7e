/* check_example1.c: the paper's Example 1 (scenarios/example1.yaml) simulated
 * for real, and the claims the runner must reproduce checked on it. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "support.h"

static run_result base; /* the default run, shared by the tests */

static void setup(void)
{
    if (base.nrow) return;
    run_scenario(src_path("scenarios/example1.yaml"), NULL, 0, &base);
}

START_TEST(tracking_bound)
{
    ck_assert_msg(base.status == CFII_OK, "run failed: %s", base.msg.text);
    ck_assert_uint_eq(base.nrow, 2001);
    double e1 = run_max_abs(&base, "s1.e", 10, 20), e2 = run_max_abs(&base, "s2.e", 10, 20);
    printf("example1: max|e| on [10, 20]: s1 %.6g, s2 %.6g\n", e1, e2);
    ck_assert_double_le(e1, 0.02);
    ck_assert_double_le(e2, 0.02);
}
END_TEST

START_TEST(inputs_saturate_within_limits)
{
    const char *u[] = {"s1.u", "s2.u"}, *v[] = {"s1.v", "s2.v"};
    const double lim[] = {80, 170};
    for (int j = 0; j < 2; j++) {
        long cu = run_col(&base, u[j]), cv = run_col(&base, v[j]);
        int saturated = 0;
        for (size_t i = 0; i < base.nrow; i++) {
            double uu = run_at(&base, i, cu), vv = run_at(&base, i, cv);
            ck_assert_double_le(fabs(uu), lim[j]);
            ck_assert_double_eq(uu, fmax(-lim[j], fmin(lim[j], vv)));
            saturated |= fabs(vv) > lim[j];
        }
        /* The paper: "control saturation occurs shortly in the transient stage". */
        ck_assert_msg(saturated, "%s never saturates", u[j]);
    }
}
END_TEST

START_TEST(estimates_bounded)
{
    for (size_t c = 0; c < base.ncol; c++) {
        const char *n = base.names[c];
        if (!strstr(n, ".est") && !strstr(n, ".dhat") && !strstr(n, ".chihat")) continue;
        double mx = run_max_abs(&base, n, 0, 20);
        ck_assert_msg(isfinite(mx) && mx < 100, "%s reaches %g", n, mx);
    }
    /* The parameter estimates end near the truth theta = 1. */
    size_t last = base.nrow - 1;
    ck_assert_double_eq_tol(run_at(&base, last, run_col(&base, "s1.est1_1")), 1.0, 0.1);
    ck_assert_double_eq_tol(run_at(&base, last, run_col(&base, "s2.est2_1")), 1.0, 0.1);
}
END_TEST

START_TEST(exact_observer_model_shrinks_residual)
{
    static const char *const sets[] = {"disturbances.d1.varpi.0=0", "disturbances.d2.varpi.1=0"};
    run_result exact;
    run_scenario(src_path("scenarios/example1.yaml"), sets, 2, &exact);
    ck_assert_msg(exact.status == CFII_OK, "%s", exact.msg.text);
    const char *e[] = {"s1.e", "s2.e"};
    for (int j = 0; j < 2; j++) {
        double with = run_max_abs(&base, e[j], 15, 20), without = run_max_abs(&exact, e[j], 15, 20);
        printf("example1: max|%s| on [15, 20]: %.4g with varpi, %.4g without\n", e[j], with,
               without);
        ck_assert_double_lt(without, 0.8 * with);
    }
    run_result_free(&exact);
}
END_TEST

/* Runs Example 1 with two sets of overrides; both must complete. */
static void run_two(const char **sa, size_t na, const char **sb, size_t nb, run_result *a,
                    run_result *b)
{
    run_scenario(src_path("scenarios/example1.yaml"), sa, na, a);
    run_scenario(src_path("scenarios/example1.yaml"), sb, nb, b);
    ck_assert_msg(a->status == CFII_OK, "%s", a->msg.text);
    ck_assert_msg(b->status == CFII_OK, "%s", b->msg.text);
}

/* Largest |e_j(a) - e_j(b)| over both subsystems and all samples. */
static double e_deviation(const run_result *a, const run_result *b)
{
    double worst = 0;
    for (int j = 0; j < 2; j++) {
        long ca = run_col(a, j ? "s2.e" : "s1.e"), cb = run_col(b, j ? "s2.e" : "s1.e");
        for (size_t i = 0; i < a->nrow; i++) {
            double d = fabs(run_at(a, i, ca) - run_at(b, i, cb));
            if (d > worst) worst = d;
        }
    }
    return worst;
}

START_TEST(default_tolerance_matches_tight_run)
{
    /* cfii's defaults (rtol 1e-6, v_j's tolerance relative to its input,
     * the plant's and disturbances' states at a tenth of it) within 1e-4 of
     * a tight run, for the paper's initial state and five others near it:
     * the transient's error amplification varies with the state. v_scale:
     * state fails this at two of the first four, and solver.plant_tol: 1 at
     * 0.975 and 0.985 (6.3e-4 and 2.1e-4). */
    static const char *const x0[] = {"1", "0.992", "0.998", "1.006", "0.975", "0.985"};
    for (int k = 0; k < 6; k++) {
        char init[64];
        snprintf(init, sizeof init, "plant.states.x11.init=%s", x0[k]);
        const char *dflt[] = {init}, *tight[] = {init, "solver.rtol=1e-11", "solver.atol=1e-13",
                                                 "solver.max_steps=10000000"};
        run_result a, b;
        run_two(dflt, 1, tight, 4, &a, &b);
        ck_assert_uint_eq(a.nrow, b.nrow);
        double worst = e_deviation(&a, &b);
        printf("example1, x11(0) = %s: largest |e(default) - e(rtol 1e-11)| = %.3g\n", x0[k],
               worst);
        ck_assert_double_le(worst, 1e-4);
        run_result_free(&a);
        run_result_free(&b);
    }
}
END_TEST

START_TEST(stock_newton_agrees_where_it_finishes)
{
    /* With the layer made wide the loop is not stiff, and CVODE's own Newton
     * solver must give the same trajectory as the projected one. */
    const char *wide[] = {"controller.defaults.vartheta=10", "time.end=5", "solver.rtol=1e-9",
                          "solver.atol=1e-11"};
    const char *stock[] = {"controller.defaults.vartheta=10", "time.end=5", "solver.rtol=1e-9",
                           "solver.atol=1e-11", "solver.newton=stock"};
    run_result a, b;
    run_two(wide, 4, stock, 5, &a, &b);
    ck_assert_int_gt(a.stats.projections, 0);
    ck_assert_int_eq(b.stats.projections, 0);
    double worst = 0;
    /* Every signal but w: w amplifies a difference in z_{n+1} by dw/dz, which
     * is large even with this layer, so it is compared through v instead. */
    for (size_t c = 1; c < a.ncol; c++)
        for (size_t i = 0; i < a.nrow && !strstr(a.names[c], ".w"); i++) {
            double x = run_at(&a, i, (long)c), y = run_at(&b, i, (long)c);
            double d = fabs(x - y) / (1 + fabs(y));
            if (d > worst) worst = d;
        }
    printf("example1, vartheta = 10: projected vs stock Newton, largest relative difference %.3g\n",
           worst);
    ck_assert_double_le(worst, 1e-5);
    run_result_free(&a);
    run_result_free(&b);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {tracking_bound,
                                  inputs_saturate_within_limits,
                                  estimates_bounded,
                                  exact_observer_model_shrinks_residual,
                                  default_tolerance_matches_tight_run,
                                  stock_newton_agrees_where_it_finishes,
                                  NULL};
    int rc = run_tests("example1", "paper", setup, NULL, 1, tests);
    run_result_free(&base);
    return rc;
}
