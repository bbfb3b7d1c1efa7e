/*
 * integrator.c: the CVODE driver on the closed loop (BDF with Newton's
 * method): the run's setup, CVODE's callbacks (right-hand side, Jacobian,
 * Newton matrix, error weights, saturation events), the loop over the output
 * times, the statistics and the messages of a failure.
 *
 * Two things make the stiff last step (docs/model.md section 3, step 6, law
 * (39)) integrable with default settings (docs/solver.md explains them):
 *  - the Jacobian comes from cl_jac: difference quotients on the structural
 *    pattern, a group of columns at a time, and the exact derivative of w in
 *    the actuator rows; it goes to SUNDIALS' dense LU (in two diagonal
 *    blocks where some states do not depend on every other, integ_dense.c),
 *    to LAPACK, or to KLU on CVODE's compressed-column matrix (integ_klu.c),
 *    picked by size and density;
 *  - the nonlinear solver is the projected Newton iteration of integ_nls.c:
 *    CVODE's own, with every actuator row of the BDF system solved exactly
 *    for v_j after each Newton update, so that an iterate can no longer
 *    overshoot across the thin sliding layer of (39).
 * `solver.newton: stock` gives CVODE's own Newton solver instead. Where an
 * input enters or leaves saturation (|v_j| = uM_j, the kink of (3)), CVODE's
 * root finding stops the step and the BDF history restarts there. v_j's
 * error weight is relative to the input it commands, min(|v_j|, uM_j), not
 * to |v_j| (`solver.v_scale: limit`): past the limit v_j's absolute error
 * decides when the input leaves it again. The plant's and the disturbances'
 * states are integrated to solver.plant_tol (0.1) times rtol and atol.
 */
#include "cfii/integrator.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integ_internal.h"
#include "sundials_compat.h"
#ifdef CFII_HAVE_KLU
#include <sunmatrix/sunmatrix_sparse.h>
#endif

/* ------------------------------------------------------------ callbacks */

/* Adds the seconds since *t0 to *acc when timing is on. */
void integ_clock_add(const ud *u, double t0, double *acc)
{
    if (u->timing) *acc += cfii_now() - t0;
}

double integ_clock_start(const ud *u)
{
    return u->timing ? cfii_now() : 0;
}

static int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void *data)
{
    ud *u = data;
    double t0 = integ_clock_start(u);
    int rc = cl_rhs(u->m, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    integ_clock_add(u, t0, &u->t_rhs);
    return rc;
}

/* The Jacobian's entries, in compressed columns of cfii's pattern, into vals. */
static int jac_values(ud *u, sunrealtype t, N_Vector y, N_Vector fy, double *vals)
{
    sunrealtype h = 0;
    CVodeGetCurrentStep(u->cvode, &h);
    CVodeGetErrWeights(u->cvode, u->ewt);
    u->rhs_jac += (long)u->ngroups + 1;
    double t0 = integ_clock_start(u);
    int rc = cl_jac(u->m, t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy),
                    N_VGetArrayPointer(u->ewt), h, vals, u->jtmp);
    integ_clock_add(u, t0, &u->t_jac);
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
    if (integ_pattern_rows(ny, u.colptr, u.rowind, &u.rp, &u.rcol, &u.rent)) goto out;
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
            !(LS = integ_klu_new(ctx)))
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
            integ_dense_order(ny, u.colptr, u.rowind, u.rp, u.rcol,
                              lsk == SCN_LS_DENSE && o->jacobian == SCN_JAC_HYBRID, u.perm, u.pos,
                              &nsplit))
            goto out;
        stats->dense_split = (long)nsplit;
        LS = integ_dense_new(lsk, ny, nsplit, u.perm, u.colptr, u.rowind, y, A, ctx);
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
        if (!(NLS = integ_pn_new(y, &u, ctx))) goto out;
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
    const long nrows = scn_grid_rows(s);
    for (long k = 1; k < nrows; k++) {
        const double tout = scn_grid_time(s, k);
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
    int chihat0_zero = 0; /* the bounding law starts at w = 0 and catches up late */
    for (size_t j = 0; j < s->nsub; j++)
        chihat0_zero |= s->subs[j].chihat0 == 0 && s->last_step == SCN_LAST_BOUNDING;
    if (cl_diverged(m, N_VGetArrayPointer(y0), N_VGetArrayPointer(y), grew, sizeof grew))
        /* Not the tolerances: the loop itself runs away. */
        cfii_msgf(msg,
                  "the closed loop diverges: %s by t = %.9g, where the solver gave up (%s)%s; "
                  "hint: the gains, not the solver: c must be Hurwitz (a warning says when it is "
                  "not), then a smaller k, eps or gamma, a larger h (a saturated input winds v "
                  "up)%s (docs/model.md section 10)",
                  grew, (double)t, fname ? fname : "?", bad, chihat0_zero ? ", chihat0: 1" : "");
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
