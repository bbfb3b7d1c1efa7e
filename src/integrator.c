/*
 * integrator.c: CVODE (BDF, Newton, dense LU or KLU) on the closed loop.
 *
 * Two things make the stiff last step (docs/model.md section 3, step 6, law
 * (39)) integrable with default settings (docs/solver.md explains them):
 *  - the Jacobian comes from cl_jac: difference quotients on the structural
 *    pattern, a group of columns at a time, and the exact derivative of w in
 *    the actuator rows; it goes to SUNDIALS' dense LU (in two diagonal
 *    blocks where some states do not depend on every other), to LAPACK, or
 *    to KLU on CVODE's compressed-column matrix (a thin adapter that factors
 *    with pivoting at every setup), picked by size and density;
 *  - the nonlinear solver is CVODE's own Newton iteration (the control flow of
 *    SUNDIALS' sunnonlinsol_newton, CVODE's convergence test) with one extra
 *    step: after each Newton update every actuator row of the BDF system is
 *    solved exactly for v_j by a scalar root find, holding the other
 *    components but chihat_j, whose row is affine in it and is solved with
 *    v_j. Along v_j only g, chi, z_{n+1} and wbar change, so the scalar
 *    residual and its slope are cheap (cl_vrate_row): Newton on the row
 *    first, and where a step fails (across the layer) a bracket, cut at the
 *    sliding layer when it is many layers wide (cl_row_layer), then Illinois
 *    steps. What the row holds of the rest, af_n' in wbar, is the residual's
 *    evaluation at the previous iterate plus the Jacobian's row of af_n'
 *    times the Newton step (cl_rows_save, cl_rows_linear): no controller
 *    evaluation at each iterate, and exact where the step vanishes, at the
 *    solution. The converged point is still the BDF solution; only the path of
 *    the iteration changes, and a Newton iterate can no longer overshoot
 *    across the thin sliding layer of (39).
 * `solver.newton: stock` gives CVODE's own Newton solver instead. Where an
 * input enters or leaves saturation (|v_j| = uM_j, the kink of (3)), CVODE's
 * root finding stops the step and the BDF history restarts there. v_j's
 * error weight is relative to the input it commands, min(|v_j|, uM_j), not
 * to |v_j| (`solver.v_scale: limit`): past the limit v_j's absolute error
 * decides when the input leaves it again. The plant's and the disturbances'
 * states are integrated to solver.plant_tol (0.1) times rtol and atol.
 */
#include "cfii/integrator.h"

#include "cfii/linalg.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_dense.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "sundials_compat.h"
#ifdef CFII_HAVE_KLU
#include <klu.h>
#include <sunmatrix/sunmatrix_sparse.h>
#endif

typedef struct ud {
    cl_model *m;
    void *cvode;
    N_Vector ewt;
    double *jtmp;  /* 3*ny scratch for the Jacobian */
    double *jvals; /* its values in the pattern's order */
    size_t *pos;   /* dense matrix: where each entry goes in the Newton matrix (split order) */
    size_t *perm;  /* dense matrix: each state's row and column there */
    int sparse;    /* CVODE's matrix is compressed-column (KLU) */
    size_t nnz, ngroups;
    const size_t *colptr, *rowind;
    /* the pattern's rows (pattern_rows): row r's entries rp[r]..rp[r+1] of
     * rcol (their columns) and rent (their places in jvals) */
    size_t *rp, *rcol, *rent;
    /* with the hybrid Jacobian, the row solves from cl_rows_linear: per
     * subsystem the row of af_n', and dafd, its product with a Newton step;
     * NULL otherwise */
    size_t *afrow;
    double *dafd;
    size_t *vidx; /* per subsystem: index of v_j, and its saturation limit */
    double *uM;
    const double *rtol, *atol; /* per component, for the weights (ewt_fn) */
    int v_limit;               /* solver.v_scale: limit */
    int timing;                /* solver.timing: clock the parts below (integ_stats) */
    double t_rhs, t_jac, t_setup, t_solve, t_proj;
    long rhs_jac, projections;
    char errbuf[1024]; /* CVODE's last error message */
} ud;

/* ------------------------------------------------------------ callbacks */

/* Adds the seconds since *t0 to *acc when timing is on. */
static void clock_add(const ud *u, double t0, double *acc)
{
    if (u->timing) *acc += cfii_now() - t0;
}

static double clock_start(const ud *u)
{
    return u->timing ? cfii_now() : 0;
}

static int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void *data)
{
    ud *u = data;
    double t0 = clock_start(u);
    int rc = cl_rhs(u->m, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    clock_add(u, t0, &u->t_rhs);
    return rc;
}

/* The Jacobian's entries, in compressed columns of cfii's pattern, into vals. */
static int jac_values(ud *u, sunrealtype t, N_Vector y, N_Vector fy, double *vals)
{
    sunrealtype h = 0;
    CVodeGetCurrentStep(u->cvode, &h);
    CVodeGetErrWeights(u->cvode, u->ewt);
    u->rhs_jac += (long)u->ngroups + 1;
    double t0 = clock_start(u);
    int rc = cl_jac(u->m, t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy),
                    N_VGetArrayPointer(u->ewt), h, vals, u->jtmp);
    clock_add(u, t0, &u->t_jac);
    return rc;
}

#ifdef CFII_HAVE_KLU
/* KLU: the Jacobian into CVODE's compressed-column matrix, whose pattern is
 * cfii's as it stands; CVODE forms I - gamma J from a saved copy. */
static int jac_fn(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *data, N_Vector t1,
                  N_Vector t2, N_Vector t3)
{
    (void)t1;
    (void)t2;
    (void)t3;
    ud *u = data;
    const size_t ny = cl_size(u->m);
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    for (size_t k = 0; k <= ny; k++)
        cp[k] = (sunindextype)u->colptr[k];
    for (size_t e = 0; e < u->nnz; e++)
        ri[e] = (sunindextype)u->rowind[e];
    int rc = jac_values(u, t, y, fy, SUNSparseMatrix_Data(J));
    if (!rc) memcpy(u->jvals, SUNSparseMatrix_Data(J), u->nnz * sizeof *u->jvals);
    return rc;
}
#endif

/* Dense: the Newton matrix A = I - gamma J straight from the Jacobian's
 * entries (CVodeSetLinSysFn). J is evaluated when CVODE finds it stale
 * (!jok) and kept in compressed columns; A is its scaled scatter. This
 * replaces CVODE's copy of a saved dense J and its SUNMatScaleAddI over all
 * ny^2 entries; the entries are the same to the bit. */
static int linsys_fn(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                     sunbooleantype *jcur, sunrealtype gamma, void *data, N_Vector t1, N_Vector t2,
                     N_Vector t3)
{
    (void)t1;
    (void)t2;
    (void)t3;
    ud *u = data;
    const size_t ny = cl_size(u->m);
    *jcur = SUNFALSE;
    if (!jok) {
        int rc = jac_values(u, t, y, fy, u->jvals);
        if (rc) return rc;
        *jcur = SUNTRUE;
    }
    double *D = SUNDenseMatrix_Data(A);
    memset(D, 0, ny * ny * sizeof *D);
    for (size_t e = 0; e < u->nnz; e++)
        D[u->pos[e]] = -gamma * u->jvals[e];
    for (size_t q = 0; q < ny; q++)
        D[q * ny + q] += 1;
    return 0;
}

/* Saturation events: g_j = |v_j| - uM_j changes sign where u_j = sat(v_j)
 * has its kink. */
static int root_fn(sunrealtype t, N_Vector y, sunrealtype *g, void *data)
{
    (void)t;
    const ud *u = data;
    const double *yy = N_VGetArrayPointer(y);
    for (size_t j = 0; j < cl_nsub(u->m); j++)
        g[j] = fabs(yy[u->vidx[j]]) - u->uM[j];
    return 0;
}

/* The error weights: CVODE's own, 1 / (rtol_i |y_i| + atol_i), with the
 * plant's and the disturbances' states at solver.plant_tol times rtol and
 * atol (their errors are what e_j measures, and while an input is saturated
 * the loop is open around them), and, with solver.v_scale: limit, v_j's
 * relative tolerance applied to min(|v_j|, uM_j), the input it commands:
 * beyond the limit the plant sees uM_j whatever v_j is, but v_j's absolute
 * error decides when the input leaves the limit again. v_j's weight is never
 * below 64 roundoffs of v_j, which CVODE would refuse as too much accuracy. */
static int ewt_fn(N_Vector y, N_Vector ewt, void *data)
{
    const ud *u = data;
    const double *yy = N_VGetArrayPointer(y);
    double *w = N_VGetArrayPointer(ewt);
    const size_t ny = cl_size(u->m);
    for (size_t i = 0; i < ny; i++)
        w[i] = 1 / (u->rtol[i] * fabs(yy[i]) + u->atol[i]);
    for (size_t j = 0; u->v_limit && j < cl_nsub(u->m); j++) {
        const size_t i = u->vidx[j];
        const double a = fabs(yy[i]);
        w[i] = 1 / fmax(u->rtol[i] * fmin(a, u->uM[j]) + u->atol[i], 64 * DBL_EPSILON * a);
    }
    return 0;
}

/* CVODE's error messages, kept for the caller (warnings are off). */
static void err_fn(CFII_ERR_HANDLER_ARGS)
{
    CFII_ERR_HANDLER_UNUSED;
    ud *u = data;
    if (code < 0) snprintf(u->errbuf, sizeof u->errbuf, "%s: %s", func, msg);
}

/* ------------------------------------------- the projected Newton solver */

typedef struct pn {
    SUNNonlinSolSysFn sys;
    SUNNonlinSolLSetupFn lsetup;
    SUNNonlinSolLSolveFn lsolve;
    SUNNonlinSolConvTestFn ctest;
    void *ctest_data;
    N_Vector delta;
    int maxiters, curiter;
    sunbooleantype jcur;
    long niters, nconvfails;
    ud *u;
} pn;

#define PN(nls) ((pn *)(nls)->content)

static SUNNonlinearSolver_Type pn_gettype(SUNNonlinearSolver nls)
{
    (void)nls;
    return SUNNONLINEARSOLVER_ROOTFIND;
}

static int pn_initialize(SUNNonlinearSolver nls)
{
    PN(nls)->niters = 0;
    PN(nls)->nconvfails = 0;
    PN(nls)->jcur = SUNFALSE;
    return CFII_NLS_SUCCESS;
}

/* Actuator row j of the BDF system at one Newton iterate: a = rl1 zn1_v,
 * vp the predicted v_j, and for chihat_j's row ach = rl1 zn1_chihat and chp
 * the predicted chihat_j. */
typedef struct row {
    const cl_model *m;
    size_t j;
    double a, gamma, vp, ach, chp;
} row;

/* The row's residual as a function of v_j's correction c, with chihat_j
 * following v_j through its own row: a + c - gamma v'(vp + c, chihat(vp +
 * c)); *chihat is that chihat_j, and *slope (unless NULL) the residual's
 * derivative in c. */
static double row_res(const row *r, double c, double *chihat, double *slope)
{
    double d, f = r->a + c -
                  r->gamma * cl_vrate_row(r->m, r->j, r->vp + c, r->gamma, r->ach, r->chp, chihat,
                                          slope ? &d : NULL);
    if (slope) *slope = 1 - r->gamma * d;
    return f;
}

/* A point of a row: v_j's correction c, the row's residual f there and the
 * chihat_j its evaluation gave. */
typedef struct rpt {
    double c, f, ch;
} rpt;

static rpt row_at(const row *r, double c)
{
    rpt q = {c, 0, 0};
    q.f = row_res(r, c, &q.ch, NULL);
    return q;
}

/* Newton on the row with its exact slope, from x0 (its slope d0 given):
 * where the residual is smooth, two or three steps take it to roundoff.
 * Returns 1 with the root in *out once a step is within 2 roundoffs of v_j;
 * 0 when a step fails (a slope that is not positive, a residual that does
 * not halve, one that is not finite), which is how a step across the
 * sliding layer shows. Every point it evaluates narrows the bracket
 * [lo, hi] (residual <= 0 at lo, >= 0 at hi; c at -inf and +inf when none). */
static int row_newton(const row *r, rpt x0, double d0, rpt *out, rpt *lo, rpt *hi)
{
    rpt x = x0;
    double d = d0, fprev = INFINITY;
    for (int it = 0; it < 8; it++) {
        if (!isfinite(x.f)) return 0;
        if (x.f <= 0 && x.c > lo->c) *lo = x;
        if (x.f >= 0 && x.c < hi->c) *hi = x;
        const double dx = -x.f / d;
        if (!(fabs(x.f) <= 0.5 * fprev) || !(d > 0) || !isfinite(dx)) return 0;
        if (x.f == 0 || fabs(dx) <= 2 * DBL_EPSILON * fabs(r->vp + x.c)) {
            *out = x;
            return 1;
        }
        if (!(x.c + dx > lo->c && x.c + dx < hi->c)) return 0;
        fprev = fabs(x.f);
        x.c += dx;
        x.f = row_res(r, x.c, &x.ch, &d);
    }
    return 0;
}

/* The row's root by bracketing: from x0 steps downhill, doubling, until the
 * residual changes sign, unless [lo, hi] brackets it already; a bracket many
 * sliding layers wide is cut at the layer; then bisection with Illinois
 * secant steps to full precision. Returns 1 with the root in *out, 0 when no
 * bracket was found (the Newton value stays). */
static int row_bracket(const row *r, rpt x0, rpt lo, rpt hi, rpt *out)
{
    if (!(isfinite(lo.c) && isfinite(hi.c) && lo.c < hi.c)) {
        lo = hi = x0;
        /* Bracket: step away from c0 in the downhill direction, doubling. */
        double step =
            fmax(1e-8 * fmax(fabs(r->vp + x0.c), 1.0), fabs(x0.f) / (1.0 + r->gamma * 1e3));
        int ok = 0;
        for (int it = 0; it < 200; it++) {
            if (lo.f > 0) {
                hi = lo;
                lo = row_at(r, hi.c - step);
            } else {
                lo = hi;
                hi = row_at(r, lo.c + step);
            }
            if (!isfinite(lo.f) || !isfinite(hi.f)) break;
            if ((lo.f <= 0 && hi.f >= 0)) {
                ok = 1;
                break;
            }
            step *= 2;
        }
        if (!ok) return 0;
    }
    /* A bracket much wider than the sliding layer is cut at the layer's
     * middle and its edges, where w of (39) turns over: the residual is a
     * step there, on which secant steps gain little more than a bit each
     * (up to 39 steps a row were seen); on either side of the cuts
     * it is smooth. */
    double vk, dvk;
    if (cl_row_layer(r->m, r->j, r->gamma, r->ach, r->chp, r->vp + lo.c, r->vp + hi.c, &vk, &dvk) &&
        hi.c - lo.c > 8 * dvk) {
        const double cut[3] = {vk - r->vp, vk - r->vp - dvk, vk - r->vp + dvk};
        for (int q = 0; q < 3; q++) {
            if (!(cut[q] > lo.c && cut[q] < hi.c)) continue;
            const rpt x = row_at(r, cut[q]);
            if (x.f <= 0)
                lo = x;
            else
                hi = x;
        }
    }
    /* Bisection with an Illinois secant step, to full precision: the
     * row's residual, not just v_j, must vanish, or the next linear solve
     * (with a Jacobian whose slope in this row is stale) spreads it over
     * the other components. glo and ghi are the residuals the secant
     * uses: lo's and hi's, the one of an end kept twice halved. The end
     * kept is the one of smaller true residual, with the chihat_j its
     * evaluation gave. */
    int side = 0;
    double glo = lo.f, ghi = hi.f;
    for (int it = 0;
         it < 200 && hi.c - lo.c > 4e-16 * fmax(fabs(r->vp + lo.c), fabs(r->vp + hi.c)) + 1e-300;
         it++) {
        double c = (lo.c * ghi - hi.c * glo) / (ghi - glo);
        if (!(c > lo.c && c < hi.c)) c = 0.5 * (lo.c + hi.c);
        const rpt x = row_at(r, c);
        if (x.f == 0) {
            lo = hi = x;
            break;
        }
        if (x.f < 0) {
            lo = x;
            glo = x.f;
            if (side == -1) ghi *= 0.5;
            side = -1;
        } else {
            hi = x;
            ghi = x.f;
            if (side == 1) glo *= 0.5;
            side = 1;
        }
    }
    *out = fabs(lo.f) < fabs(hi.f) ? lo : hi;
    return 1;
}

/* Solves every actuator row exactly for its correction, the rest held; adds
 * the change to delta. Returns 0, or >0 when the right-hand side failed. */
static int project(pn *p, N_Vector ycor, void *cvode)
{
    sunrealtype tcur, gamma, rl1;
    N_Vector ypred, yn, fn, zn1;
    void *udp;
    CVodeGetNonlinearSystemData(cvode, &tcur, &ypred, &yn, &fn, &gamma, &rl1, &zn1, &udp);
    cl_model *m = p->u->m;
    double *yc = N_VGetArrayPointer(ycor), *yp = N_VGetArrayPointer(ypred);
    double *z1 = N_VGetArrayPointer(zn1), *dl = N_VGetArrayPointer(p->delta);
    double *y = N_VGetArrayPointer(yn); /* CVODE's scratch for the current iterate */
    size_t ny = cl_size(m);
    for (size_t i = 0; i < ny; i++)
        y[i] = yp[i] + yc[i];
    if (p->u->afrow) {
        /* af_n' to first order from the residual's evaluation, which
         * cl_rows_save kept: the Newton step delta times the Jacobian's row. */
        const ud *u = p->u;
        for (size_t j = 0; j < cl_nsub(m); j++) {
            double acc = 0;
            for (size_t e = u->rp[u->afrow[j]]; e < u->rp[u->afrow[j] + 1]; e++)
                acc += u->jvals[u->rent[e]] * dl[u->rcol[e]];
            u->dafd[j] = acc;
        }
        if (cl_rows_linear(m, tcur, y, u->dafd) != 0) return 1;
    } else if (cl_prepare_rows(m, tcur, y, N_VGetArrayPointer(fn)) != 0) {
        /* Only the controllers' values: fn is CVODE's scratch here too,
         * rewritten by its next residual before any use. */
        return 1;
    }
    for (size_t j = 0; j < cl_nsub(m); j++) {
        const size_t iv = cl_v_index(m, j), ich = cl_chihat_index(m, j);
        const row r = {m, j, rl1 * z1[iv], gamma, yp[iv], rl1 * z1[ich], yp[ich]};
        const double c0 = yc[iv];
        double d0;
        rpt x0 = {c0, 0, 0}, lo = {-INFINITY, 0, 0}, hi = {INFINITY, 0, 0}, x;
        x0.f = row_res(&r, c0, &x0.ch, &d0);
        if (x0.f == 0) continue;
        if (!row_newton(&r, x0, d0, &x, &lo, &hi) && !row_bracket(&r, x0, lo, hi, &x))
            continue; /* leave the Newton value */
        dl[iv] += x.c - c0;
        yc[iv] = x.c;
        /* chihat_j from its own row at the new v_j. */
        const double cch = x.ch - r.chp;
        dl[ich] += cch - yc[ich];
        yc[ich] = cch;
        p->u->projections++;
    }
    return 0;
}

static int pn_solve(SUNNonlinearSolver nls, N_Vector y0, N_Vector ycor, N_Vector w, sunrealtype tol,
                    sunbooleantype call_lsetup, void *mem)
{
    (void)y0; /* the predictor; ycor holds the initial correction */
    pn *p = PN(nls);
    sunbooleantype jbad = SUNFALSE;
    int rv;
    p->niters = 0; /* CVODE adds the counts of each solve to its totals */
    p->nconvfails = 0;
    for (;;) {
        rv = p->sys(ycor, p->delta, mem);
        if (rv != CFII_NLS_SUCCESS) break;
        if (p->u->afrow) cl_rows_save(p->u->m);
        if (call_lsetup) {
            /* The setup's own time is the Newton matrix and its factors;
             * the Jacobian inside it is clocked on its own. */
            double t0 = clock_start(p->u), tj = p->u->t_jac;
            rv = p->lsetup(jbad, &p->jcur, mem);
            clock_add(p->u, t0 + (p->u->t_jac - tj), &p->u->t_setup);
            if (rv != CFII_NLS_SUCCESS) break;
        }
        p->curiter = 0;
        for (;;) {
            p->niters++;
            N_VScale(-1.0, p->delta, p->delta);
            double t0 = clock_start(p->u);
            rv = p->lsolve(p->delta, mem);
            clock_add(p->u, t0, &p->u->t_solve);
            if (rv != CFII_NLS_SUCCESS) break;
            N_VLinearSum(1.0, ycor, 1.0, p->delta, ycor);
            t0 = clock_start(p->u);
            int prc = project(p, ycor, mem);
            clock_add(p->u, t0, &p->u->t_proj);
            if (prc) {
                rv = SUN_NLS_CONV_RECVR;
                break;
            }
            rv = p->ctest(nls, ycor, p->delta, tol, w, p->ctest_data);
            if (rv == CFII_NLS_SUCCESS) {
                p->jcur = SUNFALSE;
                return CFII_NLS_SUCCESS;
            }
            if (rv != SUN_NLS_CONTINUE) break;
            if (++p->curiter >= p->maxiters) {
                rv = SUN_NLS_CONV_RECVR;
                break;
            }
            rv = p->sys(ycor, p->delta, mem);
            if (rv != CFII_NLS_SUCCESS) break;
            if (p->u->afrow) cl_rows_save(p->u->m);
        }
        if (rv > 0 && !p->jcur && p->lsetup) {
            p->nconvfails++;
            call_lsetup = SUNTRUE;
            jbad = SUNTRUE;
            N_VConst(0.0, ycor);
            continue;
        }
        break;
    }
    p->nconvfails++;
    return rv;
}

static int pn_free(SUNNonlinearSolver nls)
{
    if (!nls) return CFII_NLS_SUCCESS;
    if (nls->content) {
        if (PN(nls)->delta) N_VDestroy(PN(nls)->delta);
        free(nls->content);
        nls->content = NULL;
    }
    SUNNonlinSolFreeEmpty(nls);
    return CFII_NLS_SUCCESS;
}

static int pn_setsys(SUNNonlinearSolver nls, SUNNonlinSolSysFn f)
{
    PN(nls)->sys = f;
    return CFII_NLS_SUCCESS;
}

static int pn_setlsetup(SUNNonlinearSolver nls, SUNNonlinSolLSetupFn f)
{
    PN(nls)->lsetup = f;
    return CFII_NLS_SUCCESS;
}

static int pn_setlsolve(SUNNonlinearSolver nls, SUNNonlinSolLSolveFn f)
{
    PN(nls)->lsolve = f;
    return CFII_NLS_SUCCESS;
}

static int pn_setctest(SUNNonlinearSolver nls, SUNNonlinSolConvTestFn f, void *data)
{
    PN(nls)->ctest = f;
    PN(nls)->ctest_data = data;
    return CFII_NLS_SUCCESS;
}

static int pn_setmaxiters(SUNNonlinearSolver nls, int maxiters)
{
    if (maxiters < 1) return CFII_NLS_ILL_INPUT;
    PN(nls)->maxiters = maxiters;
    return CFII_NLS_SUCCESS;
}

static int pn_getnumiters(SUNNonlinearSolver nls, long *n)
{
    *n = PN(nls)->niters;
    return CFII_NLS_SUCCESS;
}

static int pn_getcuriter(SUNNonlinearSolver nls, int *iter)
{
    *iter = PN(nls)->curiter;
    return CFII_NLS_SUCCESS;
}

static int pn_getnumconvfails(SUNNonlinearSolver nls, long *n)
{
    *n = PN(nls)->nconvfails;
    return CFII_NLS_SUCCESS;
}

static SUNNonlinearSolver pn_new(N_Vector y, ud *u, SUNContext ctx)
{
    SUNNonlinearSolver nls = SUNNonlinSolNewEmpty(ctx);
    if (!nls) return NULL;
    pn *p = calloc(1, sizeof *p);
    nls->content = p;
    if (!p || !(p->delta = N_VClone(y))) {
        pn_free(nls);
        return NULL;
    }
    p->maxiters = 3;
    p->u = u;
    nls->ops->gettype = pn_gettype;
    nls->ops->initialize = pn_initialize;
    nls->ops->solve = pn_solve;
    nls->ops->free = pn_free;
    nls->ops->setsysfn = pn_setsys;
    nls->ops->setlsetupfn = pn_setlsetup;
    nls->ops->setlsolvefn = pn_setlsolve;
    nls->ops->setctestfn = pn_setctest;
    nls->ops->setmaxiters = pn_setmaxiters;
    nls->ops->getnumiters = pn_getnumiters;
    nls->ops->getcuriter = pn_getcuriter;
    nls->ops->getnumconvfails = pn_getnumconvfails;
    return nls;
}

/* ------------------------------- cfii's own direct linear solvers: common */

static SUNLinearSolver_Type direct_gettype(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID direct_getid(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_CUSTOM;
}

static int direct_initialize(SUNLinearSolver ls)
{
    (void)ls;
    return CFII_LS_SUCCESS;
}

/* The last flag of a direct solver, whose content starts with it. */
static sunindextype direct_lastflag(SUNLinearSolver ls)
{
    return (sunindextype)(*(const long *)ls->content);
}

/* The operations of a direct solver: the common four and its own three. */
static void direct_ops(SUNLinearSolver ls, int (*setup)(SUNLinearSolver, SUNMatrix),
                       int (*solve)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector, sunrealtype),
                       int (*freefn)(SUNLinearSolver))
{
    ls->ops->gettype = direct_gettype;
    ls->ops->getid = direct_getid;
    ls->ops->initialize = direct_initialize;
    ls->ops->setup = setup;
    ls->ops->solve = solve;
    ls->ops->lastflag = direct_lastflag;
    ls->ops->free = freefn;
}

/* ---------------------------------------- LAPACK as CVODE's linear solver */

/* A SUNLinearSolver over LAPACK's dgetrf/dgetrs (the one cfii is linked
 * with), on CVODE's dense matrix, in place. */
typedef struct lapls {
    long lastflag; /* first: direct_lastflag reads it */
    int n;
    int *piv;
} lapls;

#define LAP(ls) ((lapls *)(ls)->content)

static int lap_setup(SUNLinearSolver ls, SUNMatrix A)
{
    lapls *l = LAP(ls);
    int info = la_lu_factor(SUNDenseMatrix_Data(A), l->n, l->piv);
    l->lastflag = info;
    return info > 0 ? SUNLS_LUFACT_FAIL : info < 0 ? CFII_LS_FAIL_UNREC : CFII_LS_SUCCESS;
}

static int lap_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    lapls *l = LAP(ls);
    N_VScale(1.0, b, x);
    int info = la_lu_solve(SUNDenseMatrix_Data(A), l->n, l->piv, N_VGetArrayPointer(x));
    l->lastflag = info;
    return info ? CFII_LS_FAIL_UNREC : CFII_LS_SUCCESS;
}

static int lap_free(SUNLinearSolver ls)
{
    if (!ls) return CFII_LS_SUCCESS;
    if (ls->content) {
        free(LAP(ls)->piv);
        free(ls->content);
        ls->content = NULL;
    }
    SUNLinSolFreeEmpty(ls);
    return CFII_LS_SUCCESS;
}

static SUNLinearSolver lap_new(int n, SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    if (!ls) return NULL;
    lapls *l = calloc(1, sizeof *l);
    ls->content = l;
    if (!l || !(l->piv = calloc((size_t)n, sizeof *l->piv))) {
        lap_free(ls);
        return NULL;
    }
    l->n = n;
    direct_ops(ls, lap_setup, lap_solve, lap_free);
    return ls;
}

/* ------------- dense LU in two blocks: the autonomous states split off */

/* With the states ordered so that the autonomous ones come last (S: those
 * that do not depend on every other state, such as the exosystems', or a
 * subsystem that the others feed but that sees none of them), the Newton
 * matrix I - gamma J is block upper triangular, [A_RR A_RS; 0 A_SS]:
 * linsys_fn scatters it in that order, each diagonal block is factored in
 * place by SUNDIALS' dense LU, and a solve is A_SS x_S = b_S, then
 * A_RR x_R = b_R - A_RS x_S. */
typedef struct splitls {
    long lastflag;       /* first: direct_lastflag reads it */
    sunindextype n, nr;  /* all states, and those of R (S is the rest) */
    size_t *iperm;       /* the state of each row and column of the matrix */
    double **cr, **cs;   /* column pointers of A_RR and A_SS into the matrix */
    sunindextype *piv;   /* pivots: R's, then S's */
    size_t ncoup, *coup; /* A_RS's entries: (row, column) in the matrix */
    double *tmp;
} splitls;

#define SPL(ls) ((splitls *)(ls)->content)

static int split_setup(SUNLinearSolver ls, SUNMatrix A)
{
    splitls *p = SPL(ls);
    double *D = SUNDenseMatrix_Data(A);
    const sunindextype n = p->n, nr = p->nr, ns = n - nr;
    for (sunindextype j = 0; j < nr; j++)
        p->cr[j] = D + j * n;
    for (sunindextype j = 0; j < ns; j++)
        p->cs[j] = D + (nr + j) * n + nr;
    sunindextype f = SUNDlsMat_denseGETRF(p->cr, nr, nr, p->piv);
    if (!f && (f = SUNDlsMat_denseGETRF(p->cs, ns, ns, p->piv + nr))) f += nr;
    p->lastflag = (long)f;
    return f ? SUNLS_LUFACT_FAIL : CFII_LS_SUCCESS;
}

static int split_solve(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)tol;
    splitls *p = SPL(ls);
    const double *D = SUNDenseMatrix_Data(A), *in = N_VGetArrayPointer(b);
    double *out = N_VGetArrayPointer(x), *w = p->tmp;
    const sunindextype n = p->n, nr = p->nr;
    for (sunindextype q = 0; q < n; q++)
        w[q] = in[p->iperm[q]];
    SUNDlsMat_denseGETRS(p->cs, n - nr, p->piv + nr, w + nr);
    for (size_t k = 0; k < p->ncoup; k++) {
        const size_t r = p->coup[2 * k], c = p->coup[2 * k + 1];
        w[r] -= D[c * (size_t)n + r] * w[c];
    }
    SUNDlsMat_denseGETRS(p->cr, nr, p->piv, w);
    for (sunindextype q = 0; q < n; q++)
        out[p->iperm[q]] = w[q];
    p->lastflag = 0;
    return CFII_LS_SUCCESS;
}

static int split_free(SUNLinearSolver ls)
{
    if (!ls) return CFII_LS_SUCCESS;
    splitls *p = ls->content;
    if (p) {
        free(p->iperm);
        free(p->cr);
        free(p->piv);
        free(p->coup);
        free(p->tmp);
        free(p);
        ls->content = NULL;
    }
    SUNLinSolFreeEmpty(ls);
    return CFII_LS_SUCCESS;
}

/* The rows of the pattern (ny x ny, compressed columns, nnz = colptr[ny]
 * entries), its transpose: row r's entries are rp[r]..rp[r+1] of rcol,
 * their columns in ascending order, and of rent, their places in the
 * compressed columns. Returns 0, or 1 when out of memory (nothing set). */
static int pattern_rows(size_t ny, const size_t *colptr, const size_t *rowind, size_t **rp,
                        size_t **rcol, size_t **rent)
{
    const size_t nnz = colptr[ny];
    size_t *p = calloc(ny + 2, sizeof *p), *c = malloc((nnz + 1) * sizeof *c);
    size_t *e = malloc((nnz + 1) * sizeof *e);
    if (!p || !c || !e) {
        free(p), free(c), free(e);
        return 1;
    }
    /* Counts into p[r + 2], starts into p[r + 1] as rows fill, then p[r]. */
    for (size_t k = 0; k < nnz; k++)
        p[rowind[k] + 2]++;
    for (size_t r = 0; r < ny; r++)
        p[r + 2] += p[r + 1];
    for (size_t col = 0; col < ny; col++)
        for (size_t k = colptr[col]; k < colptr[col + 1]; k++) {
            const size_t q = p[rowind[k] + 1]++;
            c[q] = col;
            e[q] = k;
        }
    *rp = p, *rcol = c, *rent = e;
    return 0;
}

/* Marks in inS the autonomous states of the pattern, given by its rows:
 * those that do not depend, through any chain of entries, on every state.
 * Together they are closed: their rows have entries in their own columns
 * only. Returns how many, or -1 when out of memory. */
static long autonomous_states(size_t ny, const size_t *rp, const size_t *rcol, unsigned char *inS)
{
    /* A depth-first search from each state over the columns of the rows it
     * reaches. */
    long k = -1;
    size_t *stack = malloc((ny + 1) * sizeof *stack);
    unsigned char *seen = malloc(ny + 1);
    if (!stack || !seen) goto out;
    k = 0;
    for (size_t i = 0; i < ny; i++) {
        memset(seen, 0, ny);
        size_t top = 0, nseen = 1;
        seen[i] = 1;
        stack[top++] = i;
        while (top && nseen < ny) {
            const size_t r = stack[--top];
            for (size_t e = rp[r]; e < rp[r + 1]; e++)
                if (!seen[rcol[e]]) {
                    seen[rcol[e]] = 1;
                    nseen++;
                    stack[top++] = rcol[e];
                }
        }
        inS[i] = nseen < ny;
        k += inS[i];
    }
out:
    free(stack);
    free(seen);
    return k;
}

/* The split solver over perm (the autonomous states last, ns of them) for
 * the pattern, or NULL when out of memory. */
static SUNLinearSolver split_new(size_t ny, size_t ns, const size_t *perm, const size_t *colptr,
                                 const size_t *rowind, SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    if (!ls) return NULL;
    splitls *p = calloc(1, sizeof *p);
    ls->content = p;
    const size_t nr = ny - ns;
    size_t ncoup = 0;
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            ncoup += perm[c] >= nr && perm[rowind[e]] < nr;
    if (!p || !(p->iperm = malloc(ny * sizeof *p->iperm)) ||
        !(p->cr = malloc(ny * sizeof *p->cr)) || !(p->piv = malloc(ny * sizeof *p->piv)) ||
        !(p->coup = malloc((2 * ncoup + 1) * sizeof *p->coup)) ||
        !(p->tmp = malloc(ny * sizeof *p->tmp))) {
        split_free(ls);
        return NULL;
    }
    p->n = (sunindextype)ny;
    p->nr = (sunindextype)nr;
    p->cs = p->cr + nr;
    for (size_t i = 0; i < ny; i++)
        p->iperm[perm[i]] = i;
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            if (perm[c] >= nr && perm[rowind[e]] < nr) {
                p->coup[2 * p->ncoup] = perm[rowind[e]];
                p->coup[2 * p->ncoup + 1] = perm[c];
                p->ncoup++;
            }
    direct_ops(ls, split_setup, split_solve, split_free);
    return ls;
}

/* The order of the dense Newton matrix for the pattern (its columns and,
 * from pattern_rows, its rows): with split, the autonomous states last, *ns
 * of them (0 when none are, or all), else the states' own; perm (ny) takes
 * each state to its row and column there, pos (nnz) each entry of the
 * pattern to its place in the column-major matrix. Returns 0, or 1 when out
 * of memory. */
static int dense_order(size_t ny, const size_t *colptr, const size_t *rowind, const size_t *rp,
                       const size_t *rcol, int split, size_t *perm, size_t *pos, size_t *ns)
{
    unsigned char *inS = calloc(ny + 1, 1);
    if (!inS) return 1;
    long k = split ? autonomous_states(ny, rp, rcol, inS) : 0;
    if (k < 0) {
        free(inS);
        return 1;
    }
    *ns = k > 0 && (size_t)k < ny ? (size_t)k : 0;
    for (size_t i = 0, kr = 0, ks = ny - *ns; i < ny; i++)
        perm[i] = *ns && inS[i] ? ks++ : kr++;
    free(inS);
    for (size_t c = 0; c < ny; c++)
        for (size_t e = colptr[c]; e < colptr[c + 1]; e++)
            pos[e] = perm[c] * ny + perm[rowind[e]];
    return 0;
}

/* The dense linear solver on A in the order of dense_order: split in two
 * when ns > 0, else LAPACK's or SUNDIALS' LU. NULL when out of memory. */
static SUNLinearSolver dense_new(scn_linsol lsk, size_t ny, size_t ns, const size_t *perm,
                                 const size_t *colptr, const size_t *rowind, N_Vector y,
                                 SUNMatrix A, SUNContext ctx)
{
    if (ns) return split_new(ny, ns, perm, colptr, rowind, ctx);
    return lsk == SCN_LS_LAPACK ? lap_new((int)ny, ctx) : SUNLinSol_Dense(y, A, ctx);
}

cfii_status integ_dense_solve(size_t ny, const size_t *colptr, const size_t *rowind,
                              const double *a, const double *b, double *x, size_t *split)
{
    cfii_status rc = CFII_ENOMEM;
    SUNContext ctx = NULL;
    N_Vector vb = NULL, vx = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    const size_t nnz = colptr[ny];
    size_t *perm = malloc((ny + 1) * sizeof *perm), *pos = malloc((nnz + 1) * sizeof *pos), ns;
    size_t *rp = NULL, *rcol = NULL, *rent = NULL;
    if (!perm || !pos || pattern_rows(ny, colptr, rowind, &rp, &rcol, &rent) ||
        SUNContext_Create(CFII_COMM_NULL, &ctx))
        goto out;
    if (!(vb = N_VNew_Serial((sunindextype)ny, ctx)) || !(vx = N_VClone(vb)) ||
        !(A = SUNDenseMatrix((sunindextype)ny, (sunindextype)ny, ctx)))
        goto out;
    if (dense_order(ny, colptr, rowind, rp, rcol, 1, perm, pos, &ns)) goto out;
    double *D = SUNDenseMatrix_Data(A);
    for (size_t c = 0; c < ny; c++)
        for (size_t r = 0; r < ny; r++)
            D[perm[c] * ny + perm[r]] = a[c * ny + r];
    memcpy(N_VGetArrayPointer(vb), b, ny * sizeof *b);
    if (!(LS = dense_new(SCN_LS_DENSE, ny, ns, perm, colptr, rowind, vb, A, ctx))) goto out;
    rc = CFII_ESOLVER;
    if (SUNLinSolInitialize(LS) || SUNLinSolSetup(LS, A) || SUNLinSolSolve(LS, A, vx, vb, 0))
        goto out;
    memcpy(x, N_VGetArrayPointer(vx), ny * sizeof *x);
    *split = ns;
    rc = CFII_OK;
out:
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (vx) N_VDestroy(vx);
    if (vb) N_VDestroy(vb);
    if (ctx) SUNContext_Free(&ctx);
    free(perm);
    free(pos);
    free(rp);
    free(rcol);
    free(rent);
    return rc;
}

#ifdef CFII_HAVE_KLU
/* ------------------------------------------ KLU as CVODE's linear solver */

/* A SUNLinearSolver over SuiteSparse's KLU on CVODE's compressed-column
 * matrix. The fill-reducing ordering is computed once (the pattern is
 * fixed), and every setup factors again with partial pivoting: the Newton
 * matrix I - gamma J has entries of 1e14 in the actuator rows that come and
 * go with the sliding layer, and the pivots of an earlier factorisation
 * (what SUNDIALS' own KLU module keeps, with klu_refactor) can be useless
 * for it. */
/* KLU's int or its SuiteSparse_long interface, whichever matches
 * sunindextype: SUNDIALS' index size is a build option (64 bits by default,
 * 32 in Debian 13's libsundials). */
#ifdef SUNDIALS_INT32_T
typedef int klu_idx;
typedef klu_common klu_cmn;
typedef klu_symbolic klu_sym;
typedef klu_numeric klu_num;
#define KLU(name) klu_##name
#else
typedef SuiteSparse_long klu_idx;
typedef klu_l_common klu_cmn;
typedef klu_l_symbolic klu_sym;
typedef klu_l_numeric klu_num;
#define KLU(name) klu_l_##name
#endif
_Static_assert(sizeof(sunindextype) == sizeof(klu_idx), "KLU and SUNDIALS indices");

typedef struct kluls {
    long lastflag; /* first: direct_lastflag reads it */
    klu_cmn common;
    klu_sym *sym;
    klu_num *num;
} kluls;

#define KLS(ls) ((kluls *)(ls)->content)

static int klu_setup(SUNLinearSolver ls, SUNMatrix A)
{
    kluls *k = KLS(ls);
    klu_idx n = (klu_idx)SUNSparseMatrix_NP(A);
    klu_idx *Ap = (klu_idx *)SUNSparseMatrix_IndexPointers(A);
    klu_idx *Ai = (klu_idx *)SUNSparseMatrix_IndexValues(A);
    if (!k->sym && !(k->sym = KLU(analyze)(n, Ap, Ai, &k->common))) {
        k->lastflag = k->common.status;
        return CFII_LS_FAIL_UNREC;
    }
    if (k->num) KLU(free_numeric)(&k->num, &k->common);
    k->num = KLU(factor)(Ap, Ai, SUNSparseMatrix_Data(A), k->sym, &k->common);
    k->lastflag = k->common.status;
    if (!k->num) return k->common.status == KLU_SINGULAR ? SUNLS_LUFACT_FAIL : CFII_LS_FAIL_UNREC;
    return CFII_LS_SUCCESS;
}

static int klu_solve_fn(SUNLinearSolver ls, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)A;
    (void)tol;
    kluls *k = KLS(ls);
    N_VScale(1.0, b, x);
    klu_idx n = (klu_idx)N_VGetLength(x);
    int ok = (int)KLU(solve)(k->sym, k->num, n, 1, N_VGetArrayPointer(x), &k->common);
    k->lastflag = k->common.status;
    return ok ? CFII_LS_SUCCESS : CFII_LS_FAIL_UNREC;
}

static int klu_free_fn(SUNLinearSolver ls)
{
    if (!ls) return CFII_LS_SUCCESS;
    kluls *k = ls->content;
    if (k) {
        if (k->num) KLU(free_numeric)(&k->num, &k->common);
        if (k->sym) KLU(free_symbolic)(&k->sym, &k->common);
        free(k);
        ls->content = NULL;
    }
    SUNLinSolFreeEmpty(ls);
    return CFII_LS_SUCCESS;
}

static SUNLinearSolver klu_new(SUNContext ctx)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(ctx);
    if (!ls) return NULL;
    kluls *k = calloc(1, sizeof *k);
    ls->content = k;
    if (!k) {
        klu_free_fn(ls);
        return NULL;
    }
    KLU(defaults)(&k->common);
    direct_ops(ls, klu_setup, klu_solve_fn, klu_free_fn);
    return ls;
}
#endif

/* ------------------------------------------------------------------ run */

/* The linear solver for a pattern of nnz entries in an ny x ny matrix: the
 * scenario's choice, or for auto KLU when the matrix is large and sparse
 * enough for its sparse LU to beat the dense one (docs/solver.md). */
static scn_linsol pick_linsol(const scn_solver *o, size_t ny, size_t nnz)
{
    if (o->linear_solver != SCN_LS_AUTO) return o->linear_solver;
#ifdef CFII_HAVE_KLU
    if (o->jacobian == SCN_JAC_HYBRID && ny >= INTEG_KLU_MIN_SIZE &&
        (double)nnz <= INTEG_KLU_MAX_DENSITY * (double)ny * (double)ny)
        return SCN_LS_KLU;
#else
    (void)ny;
    (void)nnz;
#endif
    return SCN_LS_DENSE;
}

const char *integ_sundials_version(void)
{
    return SUNDIALS_VERSION;
}

static const char *hint_for(int flag)
{
    switch (flag) {
    case CV_TOO_MUCH_WORK:
        return "raise solver.max_steps, or loosen solver.rtol";
    case CV_TOO_MUCH_ACC:
        return "loosen solver.rtol and solver.atol";
    case CV_ERR_FAILURE:
    case CV_CONV_FAILURE:
        return "try solver.newton: projected with solver.jacobian: hybrid (the defaults), a "
               "smaller solver.nonlin_conv_coef, or solver.max_order: 2";
    case CV_RHSFUNC_FAIL:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR:
    case CV_FIRST_RHSFUNC_ERR:
        return "the closed loop produced a non-finite value: check the expressions (a division "
               "by zero, the root or logarithm of a negative number) and the gains";
    default:
        return "see docs/solver.md";
    }
}

/* Adds CVODE's counters to stats (CVodeReInit sets them to zero). */
static void add_counts(void *cv, integ_stats *st)
{
    long v;
    CVodeGetNumSteps(cv, &v), st->steps += v;
    CVodeGetNumRhsEvals(cv, &v), st->rhs_evals += v;
    CVodeGetNumJacEvals(cv, &v), st->jac_evals += v;
    CVodeGetNumLinSolvSetups(cv, &v), st->lin_setups += v;
    CVodeGetNumNonlinSolvIters(cv, &v), st->nonlin_iters += v;
    CVodeGetNumNonlinSolvConvFails(cv, &v), st->nonlin_fails += v;
    CVodeGetNumErrTestFails(cv, &v), st->err_fails += v;
}

#define CK(call)                                                                                   \
    do {                                                                                           \
        if ((flag = (call)) < 0) goto cvfail;                                                      \
    } while (0)

cfii_status integ_run(cl_model *m, const scn_scenario *s, integ_output_fn out, void *udata,
                      integ_stats *stats, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    SUNContext ctx = NULL;
    N_Vector y = NULL, y0 = NULL, atol = NULL, rtol = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    SUNNonlinearSolver NLS = NULL;
    void *cv = NULL;
    ud u = {.m = m};
    int flag = 0;
    const scn_solver *o = &s->solver;
    const size_t ny = cl_size(m);
    sunrealtype t = s->t0;
    const double t_begin = cfii_now();
    memset(stats, 0, sizeof *stats);
    u.timing = o->timing;

    if (SUNContext_Create(CFII_COMM_NULL, &ctx)) goto out;
    if (!(y = N_VNew_Serial((sunindextype)ny, ctx))) goto out;
    /* CVODE clones its vectors from y: one pass for its linear combinations
     * (prediction, history updates) instead of one per term. */
    N_VEnableFusedOps_Serial(y, SUNTRUE);
    if (!(atol = N_VClone(y)) || !(rtol = N_VClone(y)) || !(u.ewt = N_VClone(y))) goto out;
    cl_jac_pattern(m, &u.nnz, &u.colptr, &u.rowind, &u.ngroups);
    const scn_linsol lsk = pick_linsol(o, ny, u.nnz);
    stats->linear_solver = lsk;
    stats->jac_nnz = (long)u.nnz;
    stats->jac_groups = (long)u.ngroups;
    u.sparse = lsk == SCN_LS_KLU;
    if (!(u.jtmp = malloc(3 * ny * sizeof *u.jtmp))) goto out;
    if (!(u.jvals = malloc((u.nnz + 1) * sizeof *u.jvals))) goto out;
    if ((rc = cl_initial(m, N_VGetArrayPointer(y), msg))) goto out;
    if (!(y0 = N_VClone(y))) goto out;
    N_VScale(1, y, y0); /* for the diagnosis of a failure: how far the state went */
    rc = CFII_ESOLVER;
    N_VConst(o->atol, atol);
    N_VConst(o->rtol, rtol);
    if (o->atol_v > 0)
        for (size_t j = 0; j < cl_nsub(m); j++)
            N_VGetArrayPointer(atol)[cl_v_index(m, j)] = o->atol_v;
    for (size_t i = 0; i < cl_nplant(m); i++) {
        N_VGetArrayPointer(rtol)[i] *= o->plant_tol;
        N_VGetArrayPointer(atol)[i] *= o->plant_tol;
    }

    if (!(cv = CVodeCreate(CV_BDF, ctx))) goto out;
    u.cvode = cv;
    CK(cfii_set_err_handler(ctx, cv, err_fn, &u));
    CK(CVodeInit(cv, rhs_fn, s->t0, y));
    /* No warnings (h below roundoff): SUNDIALS 7 would print them. */
    CK(CVodeSetMaxHnilWarns(cv, -1));
    CK(CVodeSetUserData(cv, &u));
    rc = CFII_ENOMEM;
    const size_t ns = cl_nsub(m);
    if (!(u.vidx = malloc((ns + 1) * sizeof *u.vidx)) || !(u.uM = malloc((ns + 1) * sizeof *u.uM)))
        goto out;
    for (size_t j = 0; j < ns; j++) {
        cl_subinfo info;
        cl_subsystem(m, j, &info);
        u.vidx[j] = cl_v_index(m, j);
        u.uM[j] = info.uM;
    }
    if (pattern_rows(ny, u.colptr, u.rowind, &u.rp, &u.rcol, &u.rent)) goto out;
    if (o->jacobian == SCN_JAC_HYBRID) {
        /* The rows of af_n', for the row solves. */
        if (!(u.afrow = malloc((ns + 1) * sizeof *u.afrow)) ||
            !(u.dafd = calloc(ns + 1, sizeof *u.dafd)))
            goto out;
        for (size_t j = 0; j < ns; j++)
            u.afrow[j] = cl_afn_index(m, j);
    }
    rc = CFII_ESOLVER;
    u.rtol = N_VGetArrayPointer(rtol);
    u.atol = N_VGetArrayPointer(atol);
    u.v_limit = o->v_scale == SCN_VSCALE_LIMIT;
    CK(CVodeWFtolerances(cv, ewt_fn));
    rc = CFII_ENOMEM;
    if (u.sparse) {
#ifdef CFII_HAVE_KLU
        if (!(A = SUNSparseMatrix((sunindextype)ny, (sunindextype)ny, (sunindextype)u.nnz, CFII_CSC,
                                  ctx)) ||
            !(LS = klu_new(ctx)))
            goto out;
#else
        cfii_msgf(msg, "solver.linear_solver: klu: this cfii was built without KLU (SUNDIALS "
                       "with SuiteSparse; scripts/build-sundials.sh)");
        rc = CFII_ESCENARIO;
        goto out;
#endif
    } else {
        if (!(A = SUNDenseMatrix((sunindextype)ny, (sunindextype)ny, ctx))) goto out;
        /* The Newton matrix's order: the autonomous states last for the
         * split solver, else the states'. */
        size_t nsplit = 0;
        if (!(u.perm = malloc((ny + 1) * sizeof *u.perm)) ||
            !(u.pos = malloc((u.nnz + 1) * sizeof *u.pos)) ||
            dense_order(ny, u.colptr, u.rowind, u.rp, u.rcol,
                        lsk == SCN_LS_DENSE && o->jacobian == SCN_JAC_HYBRID, u.perm, u.pos,
                        &nsplit))
            goto out;
        stats->dense_split = (long)nsplit;
        LS = dense_new(lsk, ny, nsplit, u.perm, u.colptr, u.rowind, y, A, ctx);
        if (!LS) goto out;
    }
    rc = CFII_ESOLVER;
    CK(CVodeSetLinearSolver(cv, LS, A));
    if (o->jacobian == SCN_JAC_HYBRID) {
#ifdef CFII_HAVE_KLU
        if (u.sparse)
            CK(CVodeSetJacFn(cv, jac_fn));
        else
#endif
            CK(CVodeSetLinSysFn(cv, linsys_fn));
    }
    if (o->newton == SCN_NEWTON_PROJECTED) {
        rc = CFII_ENOMEM;
        if (!(NLS = pn_new(y, &u, ctx))) goto out;
        rc = CFII_ESOLVER;
        CK(CVodeSetNonlinearSolver(cv, NLS));
    }
    CK(CVodeSetMaxNumSteps(cv, o->max_steps));
    CK(CVodeSetMaxOrd(cv, o->max_order));
    CK(CVodeSetNonlinConvCoef(cv, o->nonlin_conv_coef));
    CK(CVodeSetMaxNonlinIters(cv, o->max_nonlin_iters));
    if (o->initial_step > 0) CK(CVodeSetInitStep(cv, o->initial_step));
    if (o->max_step > 0) CK(CVodeSetMaxStep(cv, o->max_step));
    CK(CVodeSetDeltaGammaMaxLSetup(cv, o->lsetup_dgamma));
    CK(CVodeSetLSetupFrequency(cv, o->lsetup_frequency));
    CK(CVodeSetStopTime(cv, s->tend));
    if (o->saturation_restart) {
        CK(CVodeRootInit(cv, (int)ns, root_fn));
        CK(CVodeSetNoInactiveRootWarn(cv));
    }

    if ((rc = out(udata, t, N_VGetArrayPointer(y), msg))) goto out;
    long nout = (long)floor((s->tend - s->t0) / s->dt + 1e-9);
    int extra = s->t0 + (double)nout * s->dt < s->tend * (1 - 1e-12) - 1e-300;
    for (long k = 1; k <= nout + extra; k++) {
        double tout = k <= nout ? s->t0 + (double)k * s->dt : s->tend;
        if (tout > s->tend) tout = s->tend;
        while ((flag = CVode(cv, tout, y, &t, CV_NORMAL)) == CV_ROOT_RETURN) {
            /* An input enters or leaves saturation: restart the BDF history
             * there, so that no step straddles the kink of sat(v). */
            add_counts(cv, stats);
            stats->restarts++;
            CK(CVodeReInit(cv, t, y));
            CK(CVodeSetStopTime(cv, s->tend));
        }
        if (flag < 0) goto cvfail;
        if ((rc = out(udata, tout, N_VGetArrayPointer(y), msg))) goto stats;
    }
    rc = CFII_OK;
    goto stats;

cvfail : {
    sunrealtype tc = t;
    char bad[512] = "";
    CVodeGetCurrentTime(cv, &tc);
    t = tc;
    if (cl_bad(m, bad, sizeof bad)) {
        char tmp[600];
        snprintf(tmp, sizeof tmp, "; %s", bad);
        memcpy(bad, tmp, sizeof bad - 1);
        bad[sizeof bad - 1] = 0;
    }
    char *fname = CVodeGetReturnFlagName(flag); /* malloc'd by SUNDIALS */
    char grew[512];
    if (cl_diverged(m, N_VGetArrayPointer(y0), N_VGetArrayPointer(y), grew, sizeof grew))
        /* Not the tolerances: the loop itself runs away. */
        cfii_msgf(msg,
                  "the closed loop diverges: %s by t = %.9g, where the solver gave up (%s)%s; "
                  "hint: the gains, not the solver: c must be Hurwitz (a warning says when it is "
                  "not), then a smaller k, eps or gamma, chihat0: 1 (docs/model.md section 10)",
                  grew, (double)t, fname ? fname : "?", bad);
    else
        cfii_msgf(msg, "solver failure at t = %.9g: %s (%s)%s; hint: %s", (double)tc,
                  fname ? fname : "?", u.errbuf[0] ? u.errbuf : "no detail", bad,
                  bad[0] ? hint_for(CV_RHSFUNC_FAIL) : hint_for(flag));
    free(fname);
    rc = CFII_ESOLVER;
}
stats:
    if (cv) {
        add_counts(cv, stats);
        int q;
        sunrealtype h;
        CVodeGetLastOrder(cv, &q), stats->order = q;
        CVodeGetLastStep(cv, &h), stats->last_step = h;
        stats->rhs_evals_jac = u.rhs_jac;
        stats->projections = u.projections;
        stats->time_rhs = u.t_rhs;
        stats->time_jac = u.t_jac;
        stats->time_setup = u.t_setup;
        stats->time_solve = u.t_solve;
        stats->time_projection = u.t_proj;
        stats->time_total = cfii_now() - t_begin;
        stats->t_reached = t;
    }
out:
    CVodeFree(&cv);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (u.ewt) N_VDestroy(u.ewt);
    if (rtol) N_VDestroy(rtol);
    if (atol) N_VDestroy(atol);
    if (y0) N_VDestroy(y0);
    if (y) N_VDestroy(y);
    free(u.jtmp);
    free(u.jvals);
    free(u.pos);
    free(u.perm);
    free(u.rp);
    free(u.rcol);
    free(u.rent);
    free(u.afrow);
    free(u.dafd);
    free(u.vidx);
    free(u.uM);
    if (ctx) SUNContext_Free(&ctx);
    return rc;
}
