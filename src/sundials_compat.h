/*
 * sundials_compat.h: the differences between SUNDIALS 6.x and 7.x that
 * the integrator's files (integrator.c, integ_*.c) meet, in one place;
 * private to the integrator (the only module that includes SUNDIALS'
 * headers). Chosen at compile time from SUNDIALS_VERSION_MAJOR
 * (sundials_config.h); CMakeLists.txt accepts 6.2 and later 6.x, and 7.x.
 *
 * What changed in 7.0 that cfii uses:
 *  - SUNContext_Create takes a SUNComm: SUN_COMM_NULL, not a NULL pointer;
 *  - the module-specific success and failure codes of the nonlinear and
 *    linear solver interfaces (SUN_NLS_SUCCESS, SUN_NLS_ILL_INPUT,
 *    SUNLS_SUCCESS, SUNLS_PACKAGE_FAIL_UNREC) are gone: they return
 *    SUN_SUCCESS and the SUNErrCode values of sundials_errors.h. The
 *    recoverable codes (SUN_NLS_CONTINUE, SUN_NLS_CONV_RECVR,
 *    SUNLS_LUFACT_FAIL) are the same in both;
 *  - errors go to the context's error handlers (SUNContext_PushErrHandler,
 *    a handler with the SUNErrCode signature), not to CVodeSetErrHandlerFn;
 *    warnings go to the context's logger, which writes them to standard
 *    output by default: integrator.c turns CVODE's two warnings off
 *    (CVodeSetMaxHnilWarns, CVodeSetNoInactiveRootWarn) so that nothing
 *    reaches a CSV written to standard output.
 */
#ifndef CFII_SUNDIALS_COMPAT_H
#define CFII_SUNDIALS_COMPAT_H

#include <cvode/cvode.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nonlinearsolver.h>

/* 6.2 added CVodeSetDeltaGammaMaxLSetup, which integrator.c sets. */
#if SUNDIALS_VERSION_MAJOR >= 8 || SUNDIALS_VERSION_MAJOR < 6 ||                                   \
    (SUNDIALS_VERSION_MAJOR == 6 && SUNDIALS_VERSION_MINOR < 2)
#error "cfii builds with SUNDIALS 6 (6.2 or later) or 7"
#endif

#if SUNDIALS_VERSION_MAJOR >= 7
#include <sundials/sundials_errors.h>
#define CFII_COMM_NULL SUN_COMM_NULL
#define CFII_NLS_SUCCESS SUN_SUCCESS
#define CFII_NLS_ILL_INPUT SUN_ERR_ARG_OUTOFRANGE
#define CFII_LS_SUCCESS SUN_SUCCESS
#define CFII_LS_FAIL_UNREC SUN_ERR_EXT_FAIL
/* The error handler's parameters (SUNErrHandlerFn). */
#define CFII_ERR_HANDLER_ARGS                                                                      \
    int line, const char *func, const char *file, const char *msg, SUNErrCode code, void *data,    \
        SUNContext ctx
#else
#define CFII_COMM_NULL NULL
#define CFII_NLS_SUCCESS SUN_NLS_SUCCESS
#define CFII_NLS_ILL_INPUT SUN_NLS_ILL_INPUT
#define CFII_LS_SUCCESS SUNLS_SUCCESS
#define CFII_LS_FAIL_UNREC SUNLS_PACKAGE_FAIL_UNREC
/* The error handler's parameters (CVErrHandlerFn). */
#define CFII_ERR_HANDLER_ARGS int code, const char *module, const char *func, char *msg, void *data
#endif

/* Makes fn CVODE's error handler, in place of the one that prints. */
#if SUNDIALS_VERSION_MAJOR >= 7
#define CFII_ERR_HANDLER_UNUSED ((void)line, (void)file, (void)ctx)
static inline int cfii_set_err_handler(SUNContext ctx, void *cvode, SUNErrHandlerFn fn, void *data)
{
    (void)cvode;
    return SUNContext_ClearErrHandlers(ctx) || SUNContext_PushErrHandler(ctx, fn, data) ? -1 : 0;
}
#else
#define CFII_ERR_HANDLER_UNUSED ((void)module)
static inline int cfii_set_err_handler(SUNContext ctx, void *cvode, CVErrHandlerFn fn, void *data)
{
    (void)ctx;
    return CVodeSetErrHandlerFn(cvode, fn, data);
}
#endif

/* The compressed-column format of SUNSparseMatrix: CSC_MAT in both. */
#define CFII_CSC CSC_MAT

#endif
