/* check_closedloop.c: the assembled closed loop (closedloop.c): the command
 * filter against its exact solution, the initial state of docs/model.md
 * section 5, the Jacobian against plain difference quotients, the row
 * solves' first-order values against evaluated ones, the dense solver's
 * blocks against the equations, any m and n_j,
 * and a non-finite right-hand side reported with its signal and time. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/closedloop.h"
#include "cfii/integrator.h"
#include "cfii/scenario.h"
#include "support.h"

static long state_index(const cl_model *m, const char *name)
{
    char buf[256];
    for (size_t i = 0; i < cl_size(m); i++) {
        cl_state_name(m, i, buf, sizeof buf);
        if (!strcmp(buf, name)) return (long)i;
    }
    return -1;
}

typedef struct filt {
    long idx;
    double tau, worst;
    int rows;
} filt;

static cfii_status on_row(void *ud, double t, const double *y, cfii_msg *msg)
{
    (void)msg;
    filt *f = ud;
    double tau = f->tau;
    double exact = (sin(t) - tau * cos(t) + tau * exp(-t / tau)) / (1 + tau * tau);
    double d = fabs(y[f->idx] - exact);
    if (d > f->worst) f->worst = d;
    f->rows++;
    return CFII_OK;
}

START_TEST(command_filter_exact)
{
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    cfii_msg msg;
    char *sets[] = {"solver.rtol=1e-10", "solver.atol=1e-12"};
    ck_assert_int_eq(scn_load(src_path("tests/data/filter.yaml"), sets, 2, &s, &msg), CFII_OK);
    ck_assert_int_eq(cl_build(s, &m, &msg), CFII_OK);
    filt f = {state_index(m, "s1.phif1_1"), 0.7, 0, 0};
    ck_assert_int_ge(f.idx, 0);
    integ_stats st;
    ck_assert_int_eq(integ_run(m, s, on_row, &f, &st, &msg), CFII_OK);
    ck_assert_int_eq(f.rows, 101);
    printf("command filter: largest error against the exact solution %.3g\n", f.worst);
    ck_assert_double_le(f.worst, 1e-7);
    cl_free(m);
    scn_free(s);
}
END_TEST

START_TEST(initial_state_section5)
{
    scn_scenario *s = NULL;
    cl_model *m = NULL;
    cfii_msg msg;
    ck_assert_int_eq(scn_load(src_path("scenarios/example1.yaml"), NULL, 0, &s, &msg), CFII_OK);
    ck_assert_int_eq(cl_build(s, &m, &msg), CFII_OK);
    double *y = calloc(cl_size(m), sizeof *y);
    ck_assert_int_eq(cl_initial(m, y, &msg), CFII_OK);
    struct {
        const char *name;
        double v;
    } want[] = {{"x11", 1},         {"x12", -0.5},  {"d1.eta2", 2},     {"s1.v", 0},
                {"s1.chihat", 0},   {"s1.zf1", 1},  {"s1.zf2", -0.5},   {"s1.zf3", 0},
                {"s1.xi1", 0},      {"s1.af1", 0},  {"s1.phif1_1", 1},  {"s1.thhat1_1", 0},
                {"s1.etahf2_1", 0}, {"s2.zf1", -1}, {"s2.phif2_1", -1}, {"s2.etahf1_2", 0}};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++) {
        long k = state_index(m, want[i].name);
        ck_assert_msg(k >= 0, "no state %s", want[i].name);
        ck_assert_msg(y[k] == want[i].v, "%s = %g, want %g", want[i].name, y[k], want[i].v);
    }
    /* 4 plant + 4 exosystem + 2 x (v, chihat, 3 xi, 3 zf, 2 af, 1 phif, 1 thhat, 2 etahf) */
    ck_assert_uint_eq(cl_size(m), 36);
    free(y);
    cl_free(m);
    scn_free(s);
}
END_TEST

/* The assembled Jacobian against central differences of the right-hand side
 * at random states, where the sliding layer is wide enough for differences. */
static void jacobian_at(const char *path, char *const *sets, size_t nsets, unsigned seed)
{
    scn_scenario *s;
    cl_model *m = build_model(path, sets, nsets, &s);
    cfii_msg msg;
    size_t n = cl_size(m);
    double *y = calloc(n, sizeof *y), *fy = calloc(n, sizeof *fy), *ewt = calloc(n, sizeof *ewt);
    double *J = calloc(n * n, sizeof *J), *tmp = calloc(3 * n, sizeof *tmp);
    double *yp = calloc(n, sizeof *yp), *fp = calloc(n, sizeof *fp), *fm = calloc(n, sizeof *fm);
    size_t nnz, ng;
    const size_t *cp, *ri;
    cl_jac_pattern(m, &nnz, &cp, &ri, &ng);
    double *vals = calloc(nnz, sizeof *vals);
    ck_assert_int_eq(cl_initial(m, y, &msg), CFII_OK);
    srand(seed);
    for (int trial = 0; trial < 5; trial++) {
        random_state_near(y, yp, n);
        double t = 0.3 * trial;
        ck_assert_int_eq(cl_rhs(m, t, yp, fy), 0);
        for (size_t i = 0; i < n; i++)
            ewt[i] = 1 / (1e-7 * fabs(yp[i]) + 1e-8);
        ck_assert_int_eq(cl_jac(m, t, yp, fy, ewt, 1e-3, vals, tmp), 0);
        /* Scattered from the pattern: entries outside it are zero. */
        memset(J, 0, n * n * sizeof *J);
        for (size_t k = 0; k < n; k++)
            for (size_t e = cp[k]; e < cp[k + 1]; e++)
                J[k * n + ri[e]] = vals[e];
        double worst = 0;
        size_t wi = 0, wk = 0;
        for (size_t k = 0; k < n; k++) {
            double h = 1e-6 * (1 + fabs(yp[k])), keep = yp[k];
            yp[k] = keep + h;
            cl_rhs(m, t, yp, fp);
            yp[k] = keep - h;
            cl_rhs(m, t, yp, fm);
            yp[k] = keep;
            double scale = 0;
            for (size_t i = 0; i < n; i++)
                scale = fmax(scale, fabs((fp[i] - fm[i]) / (2 * h)));
            for (size_t i = 0; i < n; i++) {
                double d = fabs(J[k * n + i] - (fp[i] - fm[i]) / (2 * h)) / (1 + scale);
                if (d > worst) {
                    worst = d;
                    wi = i;
                    wk = k;
                }
            }
        }
        char ni[256], nk[256];
        cl_state_name(m, wi, ni, sizeof ni);
        cl_state_name(m, wk, nk, sizeof nk);
        /* Forward differences with CVODE's increments carry a rounding error of
         * about sqrt(machine epsilon) relative to the column: allow 2e-3. */
        if (trial == 0) printf("jacobian %s: largest relative difference %.3g\n", path, worst);
        ck_assert_msg(worst < 2e-3,
                      "%s trial %d: Jacobian differs by %g (relative) at d %s' / d %s", path, trial,
                      worst, ni, nk);
    }
    free(y), free(fy), free(ewt), free(J), free(tmp), free(yp), free(fp), free(fm), free(vals);
    cl_free(m);
    scn_free(s);
}

/* Column grouping against one column at a time, at random states: when the
 * structural pattern holds every dependency, a row's value never sees the
 * other columns of its group, so the two Jacobians are equal bit for bit. A
 * missed dependency shows as a difference. Returns the number of groups. */
static size_t grouping_at(const char *path, char *const *sets, size_t nsets, unsigned seed)
{
    scn_scenario *s;
    cl_model *m = build_model(path, sets, nsets, &s);
    cfii_msg msg;
    size_t n = cl_size(m), nnz, ng;
    const size_t *cp, *ri;
    cl_jac_pattern(m, &nnz, &cp, &ri, &ng);
    double *y = calloc(n, sizeof *y), *yp = calloc(n, sizeof *yp), *fy = calloc(n, sizeof *fy);
    double *ewt = calloc(n, sizeof *ewt), *tmp = calloc(3 * n, sizeof *tmp);
    double *ga = calloc(5 * nnz, sizeof *ga), *ua = calloc(5 * nnz, sizeof *ua);
    double *yt = calloc(5 * n, sizeof *yt);
    ck_assert_int_eq(cl_initial(m, y, &msg), CFII_OK);
    srand(seed);
    for (int pass = 0; pass < 2; pass++) {
        for (int trial = 0; trial < 5; trial++) {
            double *st = yt + (size_t)trial * n;
            if (pass == 0) random_state_near(y, st, n);
            memcpy(yp, st, n * sizeof *yp);
            double t = 0.3 * trial;
            ck_assert_int_eq(cl_rhs(m, t, yp, fy), 0);
            for (size_t i = 0; i < n; i++)
                ewt[i] = 1 / (1e-7 * fabs(yp[i]) + 1e-8);
            double *out = (pass == 0 ? ga : ua) + (size_t)trial * nnz;
            ck_assert_int_eq(cl_jac(m, t, yp, fy, ewt, 1e-3, out, tmp), 0);
        }
        if (pass == 0) cl_jac_ungroup(m);
    }
    for (size_t k = 0; k < n; k++)
        for (size_t e = cp[k]; e < cp[k + 1]; e++)
            for (int trial = 0; trial < 5; trial++) {
                size_t a = (size_t)trial * nnz + e;
                if (ga[a] == ua[a]) continue;
                char ni[256], nk[256];
                cl_state_name(m, ri[e], ni, sizeof ni);
                cl_state_name(m, k, nk, sizeof nk);
                ck_abort_msg("%s: grouped and single-column Jacobians differ at d %s' / d %s: "
                             "%.17g against %.17g",
                             path, ni, nk, ga[a], ua[a]);
            }
    printf("grouping %s: %zu states, %zu of %zu entries in the pattern, %zu groups\n", path, n, nnz,
           n * n, ng);
    free(y), free(yp), free(fy), free(ewt), free(tmp), free(ga), free(ua), free(yt);
    cl_free(m);
    scn_free(s);
    return ng;
}

START_TEST(grouped_jacobian_equals_column_by_column)
{
    char *nuss[] = {"controller.last_step=nussbaum", "controller.adaptation=lyapunov"};
    size_t n1 = grouping_at(src_path("scenarios/example1.yaml"), NULL, 0, 11);
    ck_assert_uint_lt(n1, 36);
    grouping_at(src_path("scenarios/example1.yaml"), nuss, 2, 12);
    grouping_at(src_path("scenarios/example2_usv.yaml"), NULL, 0, 13);
    grouping_at(src_path("tests/data/mimo3.yaml"), NULL, 0, 14);
    grouping_at(src_path("tests/data/filter.yaml"), NULL, 0, 15);
}
END_TEST

/* The rows of a run without a CSV (cl_signals_plant) against the full
 * evaluation, at random states: every column the controller does not set
 * must be the same to the bit. */
static void plant_rows_at(const char *path, char *const *sets, size_t nsets, unsigned seed)
{
    scn_scenario *s;
    cl_model *m = build_model(path, sets, nsets, &s);
    cfii_msg msg;
    size_t n = cl_size(m), nc = cl_ncolumns(m), nctl = 0;
    double *y = calloc(n, sizeof *y), *st = calloc(n, sizeof *st);
    double *full = calloc(nc, sizeof *full), *part = calloc(nc, sizeof *part);
    ck_assert_int_eq(cl_initial(m, y, &msg), CFII_OK);
    srand(seed);
    for (int trial = 0; trial < 5; trial++) {
        random_state_near(y, st, n);
        const double t = 0.7 * trial;
        ck_assert_int_eq(cl_signals(m, t, st, full), 0);
        for (size_t c = 0; c < nc; c++)
            part[c] = NAN;
        /* A different state in between, so that nothing is left over. */
        ck_assert_int_eq(cl_signals(m, t + 1, y, part), 0);
        for (size_t c = 0; c < nc; c++)
            part[c] = NAN;
        ck_assert_int_eq(cl_signals_plant(m, t, st, part), 0);
        for (size_t c = 0; c < nc; c++) {
            if (cl_column_uses_controller(m, c)) {
                nctl += trial == 0;
                continue;
            }
            ck_assert_msg(!memcmp(&full[c], &part[c], sizeof *full),
                          "%s: column %s: %.17g from the full evaluation, %.17g without the "
                          "controller",
                          path, cl_column_name(m, c), full[c], part[c]);
        }
    }
    ck_assert_uint_gt(nctl, 0);
    ck_assert_uint_lt(nctl, nc);
    free(y), free(st), free(full), free(part);
    cl_free(m);
    scn_free(s);
}

START_TEST(plant_rows_equal_full_rows)
{
    char *nuss[] = {"controller.last_step=nussbaum", "controller.adaptation=lyapunov"};
    char *sig[] = {"signals.probe=3*x1 + u", "signals.probe2=probe - u"};
    plant_rows_at(src_path("scenarios/example1.yaml"), NULL, 0, 21);
    plant_rows_at(src_path("scenarios/example1.yaml"), nuss, 2, 22);
    plant_rows_at(src_path("scenarios/example2_usv.yaml"), NULL, 0, 23);
    plant_rows_at(src_path("tests/data/mimo3.yaml"), NULL, 0, 24);
    plant_rows_at(src_path("tests/data/minimal.yaml"), sig, 2, 25);
}
END_TEST

/* Signals only the output uses are left out of the right-hand side and
 * evaluated for each output row, after the rest: their columns must still be
 * their expressions, also when one uses another, and a signal that a rate
 * uses must stay in the right-hand side. */
START_TEST(output_only_signals_are_evaluated_for_the_rows)
{
    static const char *const sets[] = {"signals.probe=3*x1 + u", "signals.probe2=probe - u",
                                       "signals.used=0.1*sin(x1)",
                                       "plant.states.x2.rate=u + d1 + used"};
    static const char *const inline_rate[] = {"plant.states.x2.rate=u + d1 + 0.1*sin(x1)"};
    run_result r, ref;
    run_scenario(src_path("tests/data/minimal.yaml"), sets, 4, &r);
    run_scenario(src_path("tests/data/minimal.yaml"), inline_rate, 1, &ref);
    ck_assert_msg(r.status == CFII_OK || r.status == CFII_EBOUND, "%s", r.msg.text);
    ck_assert_msg(ref.status == r.status, "%s", ref.msg.text);
    ck_assert_uint_gt(r.nrow, 10);
    ck_assert_uint_eq(r.nrow, ref.nrow);
    long p = run_col(&r, "probe"), p2 = run_col(&r, "probe2"), x1 = run_col(&r, "x1");
    long u = run_col(&r, "s1.u"), used = run_col(&r, "used"), rx1 = run_col(&ref, "x1");
    ck_assert(p >= 0 && p2 >= 0 && x1 >= 0 && u >= 0 && used >= 0 && rx1 >= 0);
    for (size_t i = 0; i < r.nrow; i++) {
        double x = run_at(&r, i, x1), want = 3 * x + run_at(&r, i, u);
        ck_assert_double_eq_tol(run_at(&r, i, p), want, 1e-12 * (1 + fabs(want)));
        ck_assert_double_eq_tol(run_at(&r, i, p2), 3 * x, 1e-12 * (1 + fabs(want)));
        ck_assert_double_eq_tol(run_at(&r, i, used), 0.1 * sin(x), 1e-15);
        /* The rate that uses a signal gives the trajectory of the rate written out. */
        ck_assert_double_eq_tol(x, run_at(&ref, i, rx1), 1e-12);
    }
    run_result_free(&r);
    run_result_free(&ref);
}
END_TEST

START_TEST(jacobian_matches_difference_quotients)
{
    char *wide[] = {"controller.defaults.vartheta=10"};
    char *mid[] = {"controller.defaults.vartheta=1"};
    char *nuss[] = {"controller.last_step=nussbaum", "controller.adaptation=lyapunov"};
    jacobian_at(src_path("scenarios/example1.yaml"), wide, 1, 1);
    jacobian_at(src_path("scenarios/example1.yaml"), mid, 1, 2);
    jacobian_at(src_path("scenarios/example1.yaml"), nuss, 2, 3);
    /* Third-order chains multiply 1/tau_alpha three times: a slower virtual-
     * control filter keeps the reference differences accurate there. */
    char *mimo[] = {"controller.defaults.vartheta=10", "controller.tau_alpha=0.1"};
    jacobian_at(src_path("tests/data/mimo3.yaml"), mimo, 2, 4);
}
END_TEST

/* The row solves' values from cl_rows_linear against a controller
 * evaluation at the same state (cl_prepare_rows), at random states: at the
 * point of cl_rows_save they are the same, and a step delta away, af_n'
 * corrected by the Jacobian's row times delta, v_j's rate along its row is
 * off by O(|delta|^2), far less than without the correction (O(|delta|)). */
static void rows_linear_at(const char *path, char *const *sets, size_t nsets, unsigned seed)
{
    scn_scenario *s;
    cl_model *m = build_model(path, sets, nsets, &s);
    cfii_msg msg;
    const size_t n = cl_size(m), ns = cl_nsub(m);
    size_t nnz, ng;
    const size_t *cp, *ri;
    cl_jac_pattern(m, &nnz, &cp, &ri, &ng);
    double *y = calloc(n, sizeof *y), *y0 = calloc(n, sizeof *y0), *y1 = calloc(n, sizeof *y1);
    double *f = calloc(n, sizeof *f), *ewt = calloc(n, sizeof *ewt),
           *tmp = calloc(3 * n, sizeof *tmp);
    double *vals = calloc(nnz, sizeof *vals), *dafd = calloc(ns, sizeof *dafd);
    double *zero = calloc(ns, sizeof *zero);
    ck_assert_int_eq(cl_initial(m, y, &msg), CFII_OK);
    srand(seed);
    double worst = 0;
    for (int trial = 0; trial < 5; trial++) {
        random_state_near(y, y0, n);
        const double t = 0.4 * trial, gamma = 2e-3;
        for (size_t i = 0; i < n; i++)
            ewt[i] = 1 / (1e-7 * fabs(y0[i]) + 1e-8);
        ck_assert_int_eq(cl_rhs(m, t, y0, f), 0);
        ck_assert_int_eq(cl_jac(m, t, y0, f, ewt, 1e-3, vals, tmp), 0);
        ck_assert_int_eq(cl_rhs(m, t, y0, f), 0);
        cl_rows_save(m);
        /* v_j' along row j at v (chihat from its row) for the values set last. */
        double ex[8], lin[8], stale[8], ch;
        ck_assert_uint_le(ns, 8);
        ck_assert_int_eq(cl_rows_linear(m, t, y0, zero), 0);
        for (size_t j = 0; j < ns; j++) {
            const size_t iv = cl_v_index(m, j), ich = cl_chihat_index(m, j);
            lin[j] = cl_vrate_row(m, j, y0[iv], gamma, 0, y0[ich], &ch, NULL);
        }
        ck_assert_int_eq(cl_prepare_rows(m, t, y0, f), 0);
        for (size_t j = 0; j < ns; j++) {
            const size_t iv = cl_v_index(m, j), ich = cl_chihat_index(m, j);
            ck_assert_double_eq(lin[j], cl_vrate_row(m, j, y0[iv], gamma, 0, y0[ich], &ch, NULL));
        }
        /* A step of 1e-5 relative in every component (1e-4 leaves up to 2 %
         * with the Nussbaum law, whose rows are the most curved). */
        for (size_t i = 0; i < n; i++)
            y1[i] = y0[i] + 1e-5 * (fabs(y0[i]) + 1e-2) * (rand() / (double)RAND_MAX - 0.5);
        for (size_t j = 0; j < ns; j++) {
            dafd[j] = 0;
            for (size_t k = 0; k < n; k++)
                for (size_t e = cp[k]; e < cp[k + 1]; e++)
                    if (ri[e] == cl_afn_index(m, j)) dafd[j] += vals[e] * (y1[k] - y0[k]);
        }
        ck_assert_int_eq(cl_rhs(m, t, y0, f), 0);
        cl_rows_save(m);
        double *res[2] = {lin, stale};
        const double *d[2] = {dafd, zero};
        for (int c = 0; c < 2; c++) {
            ck_assert_int_eq(cl_rows_linear(m, t, y1, d[c]), 0);
            for (size_t j = 0; j < ns; j++) {
                const size_t iv = cl_v_index(m, j), ich = cl_chihat_index(m, j);
                res[c][j] = cl_vrate_row(m, j, y1[iv], gamma, 0, y1[ich], &ch, NULL);
            }
        }
        ck_assert_int_eq(cl_prepare_rows(m, t, y1, f), 0);
        for (size_t j = 0; j < ns; j++) {
            const size_t iv = cl_v_index(m, j), ich = cl_chihat_index(m, j);
            ex[j] = cl_vrate_row(m, j, y1[iv], gamma, 0, y1[ich], &ch, NULL);
            const double el = fabs(lin[j] - ex[j]), es = fabs(stale[j] - ex[j]);
            ck_assert_msg(el <= 1e-2 * es + 1e-13 * (1 + fabs(ex[j])),
                          "%s trial %d subsystem %zu: v' %.17g exact, %.17g with af_n' to first "
                          "order, %.17g without",
                          path, trial, j, ex[j], lin[j], stale[j]);
            if (es > 0 && el / es > worst) worst = el / es;
        }
    }
    printf("rows %s: first-order af_n' leaves at most %.2g of the uncorrected error\n", path,
           worst);
    free(y), free(y0), free(y1), free(f), free(ewt), free(tmp), free(vals), free(dafd), free(zero);
    cl_free(m);
    scn_free(s);
}

START_TEST(rows_linear_match_evaluated_rows)
{
    char *nuss[] = {"controller.last_step=nussbaum", "controller.adaptation=lyapunov"};
    rows_linear_at(src_path("scenarios/example1.yaml"), NULL, 0, 31);
    rows_linear_at(src_path("scenarios/example1.yaml"), nuss, 2, 32);
    rows_linear_at(src_path("scenarios/example2_usv.yaml"), NULL, 0, 33);
    rows_linear_at(src_path("tests/data/mimo3.yaml"), NULL, 0, 34);
}
END_TEST

/* The dense solver against the equations it solves: Newton matrices
 * I - gamma J with random J on the loop's pattern, and random right-hand
 * sides. Returns how many states it split off. */
static size_t dense_solve_at(const char *path, char *const *sets, size_t nsets, unsigned seed)
{
    scn_scenario *s;
    cl_model *m = build_model(path, sets, nsets, &s);
    size_t n = cl_size(m), nnz, ng, split = 0;
    const size_t *cp, *ri;
    cl_jac_pattern(m, &nnz, &cp, &ri, &ng);
    double *a = calloc(n * n, sizeof *a), *b = calloc(n, sizeof *b), *x = calloc(n, sizeof *x);
    srand(seed);
    for (int trial = 0; trial < 5; trial++) {
        memset(a, 0, n * n * sizeof *a);
        const double gamma = trial < 2 ? 0.05 : 5e-3;
        for (size_t c = 0; c < n; c++) {
            for (size_t e = cp[c]; e < cp[c + 1]; e++)
                a[c * n + ri[e]] = -gamma * 20 * (rand() / (double)RAND_MAX - 0.5);
            a[c * n + c] += 1;
            b[c] = rand() / (double)RAND_MAX - 0.5;
        }
        size_t sp = 99;
        ck_assert_int_eq(integ_dense_solve(n, cp, ri, a, b, x, &sp), CFII_OK);
        ck_assert(trial == 0 || sp == split);
        split = sp;
        double worst = 0, amax = 0, xmax = 0;
        for (size_t i = 0; i < n; i++)
            xmax = fmax(xmax, fabs(x[i]));
        for (size_t r = 0; r < n; r++) {
            double acc = -b[r];
            for (size_t c = 0; c < n; c++) {
                acc += a[c * n + r] * x[c];
                amax = fmax(amax, fabs(a[c * n + r]));
            }
            worst = fmax(worst, fabs(acc));
        }
        ck_assert_msg(worst <= 1e-13 * (n * amax * xmax + 1), "%s trial %d: residual %g", path,
                      trial, worst);
    }
    printf("dense solver %s: %zu states, %zu split off\n", path, n, split);
    free(a), free(b), free(x);
    cl_free(m);
    scn_free(s);
    return split;
}

START_TEST(dense_solver_solves_in_blocks)
{
    /* Subsystem 1 of Example 1 does not see subsystem 2: its 14 states,
     * x11, x12 and both exosystems (4) depend on none of the other 16. In
     * the USV every subsystem sees every other; its van der Pol
     * disturbances (3 x 2) see nothing else. */
    char *nuss[] = {"controller.last_step=nussbaum", "controller.adaptation=lyapunov"};
    ck_assert_uint_eq(dense_solve_at(src_path("scenarios/example1.yaml"), NULL, 0, 41), 20);
    ck_assert_uint_eq(dense_solve_at(src_path("scenarios/example1.yaml"), nuss, 2, 42), 20);
    ck_assert_uint_eq(dense_solve_at(src_path("scenarios/example2_usv.yaml"), NULL, 0, 43), 6);
    dense_solve_at(src_path("tests/data/mimo3.yaml"), NULL, 0, 44);
    dense_solve_at(src_path("tests/data/minimal.yaml"), NULL, 0, 45);
}
END_TEST

START_TEST(any_orders_and_sizes)
{
    run_result r;
    run_scenario(src_path("tests/data/mimo3.yaml"), NULL, 0, &r);
    ck_assert_msg(r.status == CFII_OK, "%s", r.msg.text);
    ck_assert_uint_eq(r.nrow, 1001);
    /* One estimate column per regressor entry, one dhat per observed channel. */
    ck_assert_int_ge(run_col(&r, "A.est1_2"), 0);
    ck_assert_int_ge(run_col(&r, "C.est2_1"), 0);
    ck_assert_int_ge(run_col(&r, "B.dhat1"), 0);
    ck_assert_int_ge(run_col(&r, "C.dhat3"), 0);
    ck_assert_int_lt(run_col(&r, "B.dhat2"), 0);
    ck_assert_int_ge(run_col(&r, "dc"), 0);
    const char *e[] = {"A.e", "B.e", "C.e"};
    for (int j = 0; j < 3; j++) {
        double late = run_max_abs(&r, e[j], 5, 10);
        printf("mimo3: max|%s| on [5, 10] = %.4g\n", e[j], late);
        ck_assert_double_le(late, 0.05);
    }
    run_result_free(&r);
}
END_TEST

START_TEST(non_finite_rate_is_reported)
{
    run_result r;
    run_scenario(src_path("tests/data/blowup.yaml"), NULL, 0, &r);
    ck_assert_int_eq(r.status, CFII_ESOLVER);
    ck_assert_msg(strstr(r.msg.text, "solver failure at t = 0.3"), "%s", r.msg.text);
    ck_assert_msg(strstr(r.msg.text, "the derivative of x1 is not finite"), "%s", r.msg.text);
    ck_assert_msg(strstr(r.msg.text, "division by zero"), "%s", r.msg.text);
    ck_assert_uint_eq(r.nrow, 31); /* t = 0 .. 0.30 */
    run_result_free(&r);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {command_filter_exact,
                                  initial_state_section5,
                                  jacobian_matches_difference_quotients,
                                  grouped_jacobian_equals_column_by_column,
                                  output_only_signals_are_evaluated_for_the_rows,
                                  plant_rows_equal_full_rows,
                                  rows_linear_match_evaluated_rows,
                                  dense_solver_solves_in_blocks,
                                  any_orders_and_sizes,
                                  non_finite_rate_is_reported,
                                  NULL};
    return run_tests("closedloop", "core", NULL, NULL, 0, tests);
}
