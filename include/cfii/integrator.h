/*
 * integrator.h: time integration of a closed loop with CVODE (BDF, Newton,
 * dense or sparse direct linear solver). The only module that sees SUNDIALS
 * and KLU.
 */
#ifndef CFII_INTEGRATOR_H
#define CFII_INTEGRATOR_H

#include "cfii/closedloop.h"
#include "cfii/error.h"
#include "cfii/scenario.h"

typedef struct integ_stats {
    long steps, rhs_evals, jac_evals, lin_setups, nonlin_iters, nonlin_fails, err_fails;
    long rhs_evals_jac; /* right-hand sides spent on the Jacobian */
    long projections;   /* actuator-row scalar solves (projected Newton) */
    long restarts;      /* BDF restarts at saturation events */
    /* Seconds (with solver.timing; else only the total): right-hand sides
     * that CVODE asks for, Jacobians, Newton-matrix setups (forming and
     * factoring I - gamma J), linear solves, the actuator-row solves (with
     * their right-hand side), and all of integ_run (output included). */
    double time_rhs, time_jac, time_setup, time_solve, time_projection, time_total;
    double t_reached, last_step;
    int order;
    scn_linsol linear_solver; /* the one used (never auto) */
    long jac_nnz, jac_groups; /* the Jacobian's pattern: entries, column groups */
    long dense_split;         /* dense LU: the autonomous states split off (0: none) */
} integ_stats;

/* solver.linear_solver: auto takes KLU (when built with it) for a Jacobian
 * of at least this size whose pattern is at most this dense. */
#define INTEG_KLU_MIN_SIZE 100
#define INTEG_KLU_MAX_DENSITY 0.2

/* Called at each output time with the state there; a non-zero return stops
 * the run with that status (it should have set the message). */
typedef cfii_status (*integ_output_fn)(void *ud, double t, const double *y, cfii_msg *msg);

/* Integrates from s->t0 to s->tend, calling out() at t0 and at every output
 * step (CVODE's interpolation, CV_NORMAL). On a solver failure returns
 * CFII_ESOLVER with the time reached, CVODE's reason and a hint. */
cfii_status integ_run(cl_model *m, const scn_scenario *s, integ_output_fn out, void *ud,
                      integ_stats *stats, cfii_msg *msg);

/* For tests: solves a x = b (a: ny x ny, column-major, whose entries outside
 * the pattern colptr/rowind and its diagonal are zero) with the dense solver
 * integ_run uses for that pattern: in two diagonal blocks when some states
 * depend on only some of the others (their number to *split), else one. */
cfii_status integ_dense_solve(size_t ny, const size_t *colptr, const size_t *rowind,
                              const double *a, const double *b, double *x, size_t *split);

/* SUNDIALS version string, for the summary. */
const char *integ_sundials_version(void);

#endif
