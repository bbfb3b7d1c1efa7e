/* check_controller.c: the controller numerics (controller.c) against
 * docs/model.md: the saturation model, one evaluation of section 3 worked by
 * hand for n = 1, the Lyapunov and Nussbaum variants of section 4, the exact
 * derivatives of the last-step law, the sliding layer of the actuator row,
 * and the initial state of section 5. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/controller.h"
#include "support.h"

/* One subsystem, n = 1, one regressor entry, no observer. */
static ctl_sub S;
static ctl_work W;

static void make(ctl_adaptation ad, ctl_last_step ls, double vartheta)
{
    ctl_channel *ch = calloc(1, sizeof *ch);
    double *c = malloc(2 * sizeof *c);
    ch[0] = (ctl_channel){.q = 1, .r = 0, .k = 3, .gamma = 2, .sigma = 0.1};
    c[0] = 4;
    c[1] = 6;
    ck_assert_int_eq(ctl_sub_init(&S, 1, ch, c, 1.5), CFII_OK);
    S.k_last = 7;
    S.h = 5;
    S.psi = 0.01;
    S.Psi = 0.2;
    S.vartheta = vartheta;
    S.gamma_N = 0.3;
    S.uM = 10;
    S.tau = 0.8;
    S.tau_a = 0.05;
    S.adaptation = ad;
    S.last_step = ls;
    ck_assert_int_eq(ctl_work_new(&S, &W), CFII_OK);
}

static void teardown(void)
{
    ctl_work_clear(&W);
    ctl_sub_clear(&S);
}

/* v, chihat, xi1, xi2, zf1, zf2, af1, phif, thhat */
static const double Y[] = {3.0, 1.7, 0.02, -0.03, 0.4, -0.2, 0.6, 0.9, 0.3};

static ctl_in input(double *x, double *phi, double *f)
{
    x[0] = 0.5;
    phi[0] = 1.2;
    f[0] = 0.25;
    return (ctl_in){.yr = 0.1, .yr_dot = 0.7, .x = x, .phi = phi, .f = f};
}

START_TEST(saturation_model)
{
    for (double uM = 5; uM <= 80; uM *= 4)
        for (double v = -300; v <= 300; v += 7.3) {
            double chi, g = ctl_g(uM, v, &chi), h = 1e-5;
            ck_assert_double_le(fabs(g), uM);
            ck_assert_double_eq_tol(g, uM * tanh(v / uM), 1e-12);
            double num = (ctl_g(uM, v + h, NULL) - ctl_g(uM, v - h, NULL)) / (2 * h);
            ck_assert_double_eq_tol(chi, num, 1e-7);
            ck_assert_double_ge(chi, 0);
        }
    double chi;
    ck_assert_double_eq(ctl_g(10, 0, &chi), 0);
    ck_assert_double_eq(chi, 1);
}
END_TEST

START_TEST(section3_by_hand)
{
    make(CTL_II, CTL_BOUNDING, 0.01);
    double x[1], phi[1], f[1], yd[9];
    ctl_in in = input(x, phi, f);
    ctl_rhs(&S, &W, &in, Y, yd);
    const double v = Y[0], chih = Y[1], xi1 = Y[2], xi2 = Y[3], zf1 = Y[4], zf2 = Y[5];
    const double af1 = Y[6], phif = Y[7], thhat = Y[8];
    const double k = 3, gam = 2, sig = 0.1, eps = 1.5, c1 = 4, c2 = 6, tau = 0.8, ta = 0.05;
    double chi, g = ctl_g(10, v, &chi);
    double z1 = x[0] - in.yr - xi1, z2 = g - af1 - xi2;
    double zfd1 = (z1 - zf1) / tau, zfd2 = (z2 - zf2) / tau, phifd = (phi[0] - phif) / tau;
    double Sg = -k * zf1 + zf2;
    double est = thhat + gam * phif * zf1;
    double thd = -gam * phif * Sg - gam * phifd * zf1 - gam * sig * est;
    double estd = thd + gam * (phifd * zf1 + phif * zfd1);
    double abf = -k * zf1 - est * phif, abfd = -k * zfd1 - estd * phif - est * phifd;
    double alpha = tau * abfd + abf - eps * c1 * xi1 - f[0] + in.yr_dot;
    double afd = (alpha - af1) / ta;
    double wbar = 7 * z2 - chi * 5 * v - afd + eps * eps * c2 * xi1;
    double a = chih * wbar, w = -a * a * z2 / sqrt(a * a * z2 * z2 + 1e-4);
    const double want[9] = {-5 * v + w,
                            0.01 * wbar * z2 - 0.01 * 0.2 * chih,
                            -eps * c1 * xi1 + xi2 + af1 - alpha,
                            -eps * eps * c2 * xi1,
                            zfd1,
                            zfd2,
                            afd,
                            phifd,
                            thd};
    for (int i = 0; i < 9; i++)
        ck_assert_msg(fabs(yd[i] - want[i]) <= 1e-12 * (1 + fabs(want[i])),
                      "component %d: %.17g vs %.17g", i, yd[i], want[i]);
    ck_assert_double_eq_tol(W.est[0], est, 1e-15);
    ck_assert_double_eq_tol(W.wbar, wbar, 1e-9);
    teardown();
}
END_TEST

START_TEST(lyapunov_and_nussbaum)
{
    make(CTL_LYAPUNOV, CTL_NUSSBAUM, 0.01);
    double x[1], phi[1], f[1], yd[9];
    ctl_in in = input(x, phi, f);
    ctl_rhs(&S, &W, &in, Y, yd);
    /* beta = 0, est = thhat, thhat' = gamma phif zf - gamma sigma thhat */
    ck_assert_double_eq(W.est[0], Y[8]);
    ck_assert_double_eq_tol(yd[8], 2 * Y[7] * Y[4] - 2 * 0.1 * Y[8], 1e-15);
    /* w = X^2 cos(X) wbar, X' = gamma_N wbar z */
    double X = Y[1], z = W.z[1];
    ck_assert_double_eq_tol(W.w, X * X * cos(X) * W.wbar, 1e-9);
    ck_assert_double_eq_tol(yd[1], 0.3 * W.wbar * z, 1e-12);
    teardown();
}
END_TEST

/* The partials of w: against central differences of three perturbations
 * (v through ctl_vrate, chihat, and xi_{n+1}) in a layer wide enough for
 * differences to be accurate. */
static void check_dw(ctl_last_step ls)
{
    make(CTL_II, ls, 2.0);
    double x[1], phi[1], f[1], yd[9], y[9];
    ctl_in in = input(x, phi, f);
    memcpy(y, Y, sizeof y);
    y[1] = 0.05; /* chihat: keeps chihat*wbar*z near vartheta */
    ctl_rhs(&S, &W, &in, y, yd);
    double dz, dwb, dch;
    ctl_dw(&S, &W, y[1], &dz, &dwb, &dch);
    const double v = y[0], h = 1e-6, k = 7, hh = 5;
    double chi, th = tanh(v / 10);
    ctl_g(10, v, &chi);
    double dchi = -2 * th * chi / 10;
    double dvrate = (ctl_vrate(&S, &W, v + h, y[1]) - ctl_vrate(&S, &W, v - h, y[1])) / (2 * h);
    ck_assert_double_eq_tol(dvrate, -hh + dz * chi + dwb * (k * chi - hh * (chi + v * dchi)),
                            1e-5 * (1 + fabs(dvrate)));
    double yp[9], ym[9], wp, wm;
    memcpy(yp, y, sizeof y);
    memcpy(ym, y, sizeof y);
    yp[1] += h;
    ym[1] -= h;
    ctl_rhs(&S, &W, &in, yp, yd);
    wp = W.w;
    ctl_rhs(&S, &W, &in, ym, yd);
    wm = W.w;
    ck_assert_double_eq_tol((wp - wm) / (2 * h), dch, 1e-5 * (1 + fabs(dch)));
    memcpy(yp, y, sizeof y);
    memcpy(ym, y, sizeof y);
    yp[3] += h; /* xi_{n+1}: z -> z - h, wbar -> wbar - k h */
    ym[3] -= h;
    ctl_rhs(&S, &W, &in, yp, yd);
    wp = W.w;
    ctl_rhs(&S, &W, &in, ym, yd);
    wm = W.w;
    ck_assert_double_eq_tol((wp - wm) / (2 * h), -(dz + k * dwb), 1e-5 * (1 + fabs(dz + k * dwb)));
    teardown();
}

START_TEST(exact_last_step_derivatives)
{
    check_dw(CTL_BOUNDING);
    check_dw(CTL_NUSSBAUM);
}
END_TEST

/* The slope of the actuator row's v' in v, chihat following through its own
 * row, against central differences, for both last steps, at points across
 * the layer (v where z_{n+1} = 0, +-1 and +-3 half-widths) and away from it. */
static void check_row_slope(ctl_last_step ls)
{
    make(CTL_II, ls, 2.0);
    double x[1], phi[1], f[1], yd[9], y[9];
    ctl_in in = input(x, phi, f);
    memcpy(y, Y, sizeof y);
    y[1] = 0.05;
    y[3] = -8.6; /* z_rest = 8: g'(v) = 0.36 where z_{n+1} = 0 */
    ctl_rhs(&S, &W, &in, y, yd);
    const double gamma = 0.02, ach = 0.003, chp = y[1];
    const double vk = 10 * atanh(-W.z_rest / 10);
    const double at[] = {vk, vk - 0.4, vk + 0.4, vk - 1.2, vk + 1.2, 3.0, -25.0, 40.0};
    for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
        const double v = at[i], h = 1e-6 * (1 + fabs(v));
        double ch, slope, chp1, chm1;
        const double f0 = ctl_vrate_row(&S, &W, v, gamma, ach, chp, &ch, &slope);
        const double fp = ctl_vrate_row(&S, &W, v + h, gamma, ach, chp, &chp1, NULL);
        const double fm = ctl_vrate_row(&S, &W, v - h, gamma, ach, chp, &chm1, NULL);
        ck_assert(isfinite(f0));
        ck_assert_double_eq_tol(slope, (fp - fm) / (2 * h), 1e-6 * (1 + fabs(slope)));
    }
    teardown();
}

START_TEST(row_slope)
{
    check_row_slope(CTL_BOUNDING);
    check_row_slope(CTL_NUSSBAUM);
}
END_TEST

/* The layer of the actuator row: z_{n+1} = 0 at its middle, w = -a x /
 * sqrt(x^2 + 1) with |x| = 1 at its edges (a = chihat wbar barely changes
 * across a layer this thin), and none for Nussbaum or where |z_rest| >= uM. */
START_TEST(row_layer)
{
    make(CTL_II, CTL_BOUNDING, 0.01);
    double x[1], phi[1], f[1], yd[9], y[9];
    ctl_in in = input(x, phi, f);
    memcpy(y, Y, sizeof y);
    y[3] = -8.6; /* xi_{n+1}: z_rest = 8, so that g'(v) = 0.36 in the layer */
    ctl_rhs(&S, &W, &in, y, yd);
    const double gamma = 0.02, ach = 0.003, chp = y[1];
    double vk, dv, ch;
    ck_assert_int_eq(ctl_row_layer(&S, &W, gamma, ach, chp, -INFINITY, INFINITY, &vk, &dv), 1);
    ck_assert_double_eq_tol(ctl_g(10, vk, NULL) + W.z_rest, 0, 1e-14);
    ck_assert(dv > 0 && dv < 1e-2);
    /* outside the bracket given: none */
    double vk2, dv2;
    ck_assert_int_eq(ctl_row_layer(&S, &W, gamma, ach, chp, vk + dv, INFINITY, &vk2, &dv2), 0);
    ck_assert_int_eq(ctl_row_layer(&S, &W, gamma, ach, chp, -INFINITY, vk - dv, &vk2, &dv2), 0);
    const double w0 = ctl_vrate_row(&S, &W, vk, gamma, ach, chp, &ch, NULL) + 5 * vk;
    ck_assert_double_eq_tol(w0, 0, 1e-9);
    for (int side = -1; side <= 1; side += 2) {
        const double v1 = vk + side * dv, v30 = vk + side * 30 * dv;
        const double w1 = ctl_vrate_row(&S, &W, v1, gamma, ach, chp, &ch, NULL) + 5 * v1;
        const double w30 = ctl_vrate_row(&S, &W, v30, gamma, ach, chp, &ch, NULL) + 5 * v30;
        /* x / sqrt(x^2 + 1) at 1 and at 30 */
        ck_assert_double_eq_tol(w1 / w30, (1 / sqrt(2)) / (30 / sqrt(901)), 0.01);
    }
    y[3] = -20; /* xi_{n+1}: z_rest = 19.4 > uM, no v gives z_{n+1} = 0 */
    ctl_rhs(&S, &W, &in, y, yd);
    ck_assert_int_eq(ctl_row_layer(&S, &W, gamma, ach, chp, -INFINITY, INFINITY, &vk, &dv), 0);
    teardown();
    make(CTL_II, CTL_NUSSBAUM, 0.01);
    memcpy(y, Y, sizeof y);
    ctl_rhs(&S, &W, &in, y, yd);
    ck_assert_int_eq(ctl_row_layer(&S, &W, gamma, ach, chp, -INFINITY, INFINITY, &vk, &dv), 0);
    teardown();
}
END_TEST

START_TEST(initial_state)
{
    make(CTL_II, CTL_BOUNDING, 0.01);
    double x[1], phi[1], f[1], y[9];
    ctl_in in = input(x, phi, f);
    double th0 = 0.4;
    ctl_initial(&S, &in, &th0, NULL, 0.3, y);
    const double want[9] = {0, 0.3, 0, 0, x[0] - in.yr, 0, 0, phi[0], 0.4};
    for (int i = 0; i < 9; i++)
        ck_assert_double_eq(y[i], want[i]);
    teardown();
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {
        saturation_model, section3_by_hand, lyapunov_and_nussbaum, exact_last_step_derivatives,
        row_slope,        row_layer,        initial_state,         NULL};
    return run_tests("controller", "core", NULL, NULL, 0, tests);
}
