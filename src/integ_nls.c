/*
 * integ_nls.c: the projected Newton solver, cfii's SUNNonlinearSolver for
 * CVODE's BDF systems, with the actuator-row solves that make the stiff last
 * step (docs/model.md section 3, step 6, law (39)) integrable with default
 * settings (docs/solver.md explains it).
 *
 * It is CVODE's own Newton iteration (the control flow of SUNDIALS'
 * sunnonlinsol_newton, CVODE's convergence test) with one extra step: after
 * each Newton update every actuator row of the BDF system is solved exactly
 * for v_j by a scalar root find, holding the other components but chihat_j,
 * whose row is affine in it and is solved with v_j. Along v_j only g, chi,
 * z_{n+1} and wbar change, so the scalar residual and its slope are cheap
 * (cl_vrate_row): Newton on the row first, and where a step fails (across
 * the layer) a bracket, cut at the sliding layer when it is many layers wide
 * (cl_row_layer), then Illinois steps. What the row holds of the rest, af_n'
 * in wbar, is the residual's evaluation at the previous iterate plus the
 * Jacobian's row of af_n' times the Newton step (cl_rows_save,
 * cl_rows_linear): no controller evaluation at each iterate, and exact where
 * the step vanishes, at the solution. The converged point is still the BDF
 * solution; only the path of the iteration changes, and a Newton iterate can
 * no longer overshoot across the thin sliding layer of (39). integrator.c
 * sets it unless `solver.newton: stock`.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "integ_internal.h"
#include "sundials_compat.h"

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
            double t0 = integ_clock_start(p->u), tj = p->u->t_jac;
            rv = p->lsetup(jbad, &p->jcur, mem);
            integ_clock_add(p->u, t0 + (p->u->t_jac - tj), &p->u->t_setup);
            if (rv != CFII_NLS_SUCCESS) break;
        }
        p->curiter = 0;
        for (;;) {
            p->niters++;
            N_VScale(-1.0, p->delta, p->delta);
            double t0 = integ_clock_start(p->u);
            rv = p->lsolve(p->delta, mem);
            integ_clock_add(p->u, t0, &p->u->t_solve);
            if (rv != CFII_NLS_SUCCESS) break;
            N_VLinearSum(1.0, ycor, 1.0, p->delta, ycor);
            t0 = integ_clock_start(p->u);
            int prc = project(p, ycor, mem);
            integ_clock_add(p->u, t0, &p->u->t_proj);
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

SUNNonlinearSolver integ_pn_new(N_Vector y, ud *u, SUNContext ctx)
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
