/*
 * closedloop.h: the closed loop assembled from a scenario: one state vector
 * (plant states, exosystem states, then each subsystem's actuator and
 * controller states), its right-hand side, a Jacobian that is exact in the
 * stiff last-step terms, and the named signals written as CSV columns.
 */
#ifndef CFII_CLOSEDLOOP_H
#define CFII_CLOSEDLOOP_H

#include <stddef.h>

#include "cfii/error.h"
#include "cfii/scenario.h"

typedef struct cl_model cl_model;

/* Compiles every expression of the scenario and lays out the state. The
 * scenario must outlive the model. */
cfii_status cl_build(const scn_scenario *s, cl_model **out, cfii_msg *msg);
void cl_free(cl_model *m);

/* What cl_build found doubtful but not wrong (a channel list that is not in
 * the strict-feedback order), as "FILE:LINE:COL: warning: ..." lines. */
const cfii_warnings *cl_warnings(const cl_model *m);

size_t cl_size(const cl_model *m);
/* The plant's and the disturbances' exosystem states, which come first. */
size_t cl_nplant(const cl_model *m);

/* Initial state at the scenario's start time (docs/model.md section 5). */
cfii_status cl_initial(cl_model *m, double *y0, cfii_msg *msg);

/* Right-hand side. Returns 0, or 1 when a state or a derivative is not finite
 * (recorded: see cl_bad). Never allocates, never prints. */
int cl_rhs(cl_model *m, double t, const double *y, double *ydot);

/* The controllers' part of cl_rhs only (their slots of ydot, and the values
 * cl_vrate_row, cl_row_layer and the signals hold): for the actuator-row
 * solves and the output rows, which need no plant or disturbance rate.
 * Returns 1 when y is not finite. */
int cl_prepare_rows(cl_model *m, double t, const double *y, double *ydot);

/* Whether the state went from y0 to y the way a diverging closed loop does:
 * an actuator state v_j past 100 times its limit uM_j, or another state
 * past 1000 times (1 + its initial magnitude), or not finite. Describes
 * the one that grew most ("s1.v reached -1.1e+19 (its limit is 80)"). */
int cl_diverged(const cl_model *m, const double *y0, const double *y, char *buf, size_t size);

/* Describes the last non-finite value cl_rhs met ("derivative of s1.v at t = ..."). */
int cl_bad(const cl_model *m, char *buf, size_t size);

/* Jacobian, as the values of the structural pattern of cl_jac_pattern in
 * its compressed-column order: difference quotients for the smooth part, one
 * right-hand side per group of columns that share no row (Curtis-Powell-Reid;
 * CVODE's increments, from the error weights ewt, the step h and f(t, y) in
 * fy), and the exact derivative of w in each actuator row by the chain rule.
 * tmp must hold 3*ny doubles. Returns like cl_rhs. */
int cl_jac(cl_model *m, double t, const double *y, const double *fy, const double *ewt, double h,
           double *J, double *tmp);

/* The pattern (with the diagonal): nnz entries, column pointers (ny + 1) and
 * row indices ascending in each column; and the number of column groups, so
 * that cl_jac costs ngroups + 1 right-hand sides. */
void cl_jac_pattern(const cl_model *m, size_t *nnz, const size_t **colptr, const size_t **rowind,
                    size_t *ngroups);

/* Puts every column in a group of its own (the plain difference quotient). */
void cl_jac_ungroup(cl_model *m);

/* Name of state component i ("x11", "d1.eta1", "s1.v", "s1.zf2", ...). */
void cl_state_name(const cl_model *m, size_t i, char *buf, size_t size);

/* Indices of the actuator states v_j, one per subsystem. */
size_t cl_nsub(const cl_model *m);
size_t cl_v_index(const cl_model *m, size_t j);

/* For the projected Newton iteration: v_j' at v_j with chihat_j from its own
 * row of the BDF system, the rest held at the last evaluation, and its slope
 * in v_j unless slope is NULL (ctl_vrate_row). */
double cl_vrate_row(const cl_model *m, size_t j, double v, double gamma, double ach, double chp,
                    double *chihat, double *slope);
/* The sliding layer of actuator row j along v_j (ctl_row_layer). */
int cl_row_layer(const cl_model *m, size_t j, double gamma, double ach, double chp, double vlo,
                 double vhi, double *v, double *dv);
size_t cl_chihat_index(const cl_model *m, size_t j);

/* The row solves without a controller evaluation at each Newton iterate:
 * cl_rows_save keeps every subsystem's af_n' of the last cl_rhs (its
 * slot cl_afn_index of ydot); cl_rows_linear then sets the values the row
 * solves read at y, with af_n' = the saved value + dafd[j], its change
 * from the saved point to y to first order (J times the step). Returns 1
 * when y is not finite. */
void cl_rows_save(cl_model *m);
size_t cl_afn_index(const cl_model *m, size_t j);
int cl_rows_linear(cl_model *m, double t, const double *y, const double *dafd);

/* Signals, in CSV order: t, plant states, disturbances, then per subsystem
 * S.yr, S.y, S.e, S.v, S.u, S.w, S.chihat (S.nussbaum_X), S.est<i>_<k>, S.dhat<i>. */
size_t cl_ncolumns(const cl_model *m);
const char *cl_column_name(const cl_model *m, size_t c);
long cl_column_index(const cl_model *m, const char *name);

/* Evaluates every signal at (t, y) into row (cl_ncolumns values). Returns like cl_rhs. */
int cl_signals(cl_model *m, double t, const double *y, double *row);

/* 1 when column c is set by the controller's evaluation (S.w, S.est*, S.dhat*). */
int cl_column_uses_controller(const cl_model *m, size_t c);

/* cl_signals without the controller and the rates: the columns for which
 * cl_column_uses_controller is 0 get the values cl_signals gives them, the
 * others keep what they had. For runs that write no CSV (a sweep's). */
int cl_signals_plant(cl_model *m, double t, const double *y, double *row);

/* Per subsystem: its name, saturation limit, and the columns of e, v and u. */
typedef struct cl_subinfo {
    const char *name;
    double uM;
    size_t col_e, col_v, col_u;
} cl_subinfo;
void cl_subsystem(const cl_model *m, size_t j, cl_subinfo *info);

#endif
