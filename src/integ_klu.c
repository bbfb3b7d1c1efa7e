/*
 * integ_klu.c: the KLU adapter, a SUNLinearSolver over SuiteSparse's KLU on
 * CVODE's compressed-column matrix (docs/solver.md), for the large sparse
 * Jacobians; compiled in with CFII_HAVE_KLU.
 */
#include <stdlib.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>

#include "integ_internal.h"
#include "sundials_compat.h"

#ifdef CFII_HAVE_KLU
#include <klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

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

SUNLinearSolver integ_klu_new(SUNContext ctx)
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
    integ_direct_ops(ls, klu_setup, klu_solve_fn, klu_free_fn);
    return ls;
}
#endif
