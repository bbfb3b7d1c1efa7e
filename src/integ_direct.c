/*
 * integ_direct.c: what cfii's own direct linear solvers for CVODE share as
 * SUNLinearSolvers (LAPACK's and the split dense LU of integ_dense.c, the
 * KLU adapter of integ_klu.c): their type, id, initialisation and last flag.
 */
#include <sundials/sundials_linearsolver.h>

#include "integ_internal.h"
#include "sundials_compat.h"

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
void integ_direct_ops(SUNLinearSolver ls, int (*setup)(SUNLinearSolver, SUNMatrix),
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
