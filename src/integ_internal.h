/*
 * integ_internal.h: what the integrator's files share, private to them: the
 * data of a run that CVODE hands to every callback (struct ud), the clock of
 * solver.timing, and the constructors of cfii's own nonlinear and linear
 * solvers. Only the integrator's files include it (it brings SUNDIALS'
 * headers and src/sundials_compat.h).
 */
#ifndef CFII_INTEG_INTERNAL_H
#define CFII_INTEG_INTERNAL_H

#include "cfii/integrator.h"

#include <stddef.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "sundials_compat.h"

/* The run's data, CVODE's user data (integ_run owns it). */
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
    /* the pattern's rows (integ_pattern_rows): row r's entries
     * rp[r]..rp[r+1] of rcol (their columns) and rent (their places in
     * jvals) */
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

/* ----------------------------------------------------------- integrator.c */

/* solver.timing's clock: the time now (0 when timing is off), and the
 * seconds since it added to *acc (nothing when off). */
double integ_clock_start(const ud *u);
void integ_clock_add(const ud *u, double t0, double *acc);

/* ------------------------------------------------------------ integ_nls.c */

/* The projected Newton solver for CVODE's nonlinear systems on vectors like
 * y, with the run's data u; NULL when out of memory. */
SUNNonlinearSolver integ_pn_new(N_Vector y, ud *u, SUNContext ctx);

/* --------------------------------------------------------- integ_direct.c */

/* Sets the operations of one of cfii's direct linear solvers, whose content
 * starts with its last flag (a long): the common four and its own three. */
void integ_direct_ops(SUNLinearSolver ls, int (*setup)(SUNLinearSolver, SUNMatrix),
                      int (*solve)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector, sunrealtype),
                      int (*freefn)(SUNLinearSolver));

/* ---------------------------------------------------------- integ_dense.c */

/* The rows of a compressed-column pattern, its transpose (integ_dense.c
 * says how); 0, or 1 when out of memory (nothing set). */
int integ_pattern_rows(size_t ny, const size_t *colptr, const size_t *rowind, size_t **rp,
                       size_t **rcol, size_t **rent);

/* The order of the dense Newton matrix for the pattern, the autonomous
 * states last with split (their number to *ns): perm and pos; 0, or 1 when
 * out of memory. */
int integ_dense_order(size_t ny, const size_t *colptr, const size_t *rowind, const size_t *rp,
                      const size_t *rcol, int split, size_t *perm, size_t *pos, size_t *ns);

/* The dense linear solver on A in the order of integ_dense_order: split in
 * two when ns > 0, else LAPACK's or SUNDIALS' LU. NULL when out of memory. */
SUNLinearSolver integ_dense_new(scn_linsol lsk, size_t ny, size_t ns, const size_t *perm,
                                const size_t *colptr, const size_t *rowind, N_Vector y, SUNMatrix A,
                                SUNContext ctx);

/* ------------------------------------------------------------ integ_klu.c */

#ifdef CFII_HAVE_KLU
/* The KLU solver on CVODE's compressed-column matrix; NULL when out of
 * memory. */
SUNLinearSolver integ_klu_new(SUNContext ctx);
#endif

#endif
