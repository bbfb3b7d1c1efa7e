/*
 * scenario.h: one experiment, loaded from a YAML scenario file.
 *
 * scn_load reads the file with libyaml, applies `--set PATH=VALUE` overrides,
 * checks every key, type, dimension and range, and fills these plain structs.
 * Expressions stay as source text with their location; the closed-loop
 * module compiles them. Locations are reported as file:line:column, or as the
 * --set argument a value came from.
 */
#ifndef CFII_SCENARIO_H
#define CFII_SCENARIO_H

#include <stddef.h>

#include "cfii/error.h"

typedef struct scn_loc {
    int line, col; /* 1-based; 0 when the value came from --set */
    int set;       /* 1 + index of the --set override, or 0 */
} scn_loc;

typedef struct scn_expr {
    char *src; /* NULL when absent */
    scn_loc loc;
} scn_expr;

typedef struct scn_param {
    char *name;
    double value;
    scn_loc loc;
} scn_param;

typedef struct scn_state {
    char *name;
    double init;
    scn_expr rate;
    scn_loc loc;
} scn_state;

typedef struct scn_input {
    char *name;
    double limit; /* uM > 0 */
    scn_loc loc;
} scn_input;

/* A named signal: an expression of the plant, the parameters, t and other
 * signals, evaluated in dependency order and written as a CSV column. */
typedef struct scn_signal {
    char *name;
    scn_expr expr;
    scn_loc loc;
} scn_signal;

typedef enum scn_dist_kind { SCN_DIST_LINEAR, SCN_DIST_GENERAL } scn_dist_kind;

/* An exosystem generating one scalar disturbance d(t). */
typedef struct scn_dist {
    char *name;
    scn_loc loc;
    scn_dist_kind kind;
    int r;           /* exosystem order */
    double *init;    /* r */
    double *W;       /* linear: r x r, row-major */
    double *C;       /* linear: r (d = C eta) */
    scn_expr *varpi; /* linear: r modelling-error components */
    char **snames;   /* general: r state names */
    scn_expr *rates; /* general: r */
    scn_expr output; /* general */
} scn_dist;

/* One backstepping channel x_{j,i} of a subsystem. */
typedef struct scn_channel {
    scn_loc loc;
    scn_expr state;                 /* the measured x_{j,i} */
    int q;                          /* regressor length (0: none) */
    scn_expr *phi;                  /* q */
    double *thhat0;                 /* q */
    scn_expr f;                     /* known term; src NULL means 0 */
    int r;                          /* observer model order (0: no disturbance model) */
    double *W, *C, *Gamma, *etahf0; /* r*r, r, r, r */
    double k, gamma, sigma;
} scn_channel;

typedef struct scn_subsystem {
    char *name;
    scn_loc loc;
    int input; /* index into inputs */
    scn_expr yr, yr_dot;
    int n;
    scn_channel *ch; /* n */
    double *c;       /* c_1..c_{n+1} */
    double k_last;   /* k_{n+1} */
    double eps, h, psi, Psi, vartheta, gamma_N, chihat0;
} scn_subsystem;

typedef enum scn_adaptation { SCN_ADAPT_II, SCN_ADAPT_LYAPUNOV } scn_adaptation;
typedef enum scn_last_step { SCN_LAST_BOUNDING, SCN_LAST_NUSSBAUM } scn_last_step;
typedef enum scn_jacobian { SCN_JAC_HYBRID, SCN_JAC_DQ } scn_jacobian;
typedef enum scn_newton { SCN_NEWTON_PROJECTED, SCN_NEWTON_STOCK } scn_newton;
/* The linear solver of the Newton iteration; auto picks dense or KLU by the
 * size and density of the Jacobian's pattern (docs/solver.md). */
typedef enum scn_linsol { SCN_LS_AUTO, SCN_LS_DENSE, SCN_LS_KLU, SCN_LS_LAPACK } scn_linsol;
/* The scale that v_j's relative tolerance applies to: min(|v_j|, uM_j), the
 * input it commands (limit), or |v_j| as CVODE has it (state). */
typedef enum scn_vscale { SCN_VSCALE_LIMIT, SCN_VSCALE_STATE } scn_vscale;

typedef struct scn_solver {
    double rtol, atol;
    double atol_v;       /* absolute tolerance of the actuator states v_j */
    double plant_tol;    /* the plant's and disturbances' states: this times rtol and atol */
    long max_steps;      /* per output interval */
    double initial_step; /* 0: CVODE's own estimate */
    double max_step;     /* 0: unlimited */
    int max_order;
    double nonlin_conv_coef;
    int max_nonlin_iters;
    scn_jacobian jacobian;
    scn_newton newton;
    scn_linsol linear_solver;
    double lsetup_dgamma;   /* refactor when gamma changes by more than this (CVODE's dgmax) */
    long lsetup_frequency;  /* and at least every this many steps (CVODE's msbp) */
    int saturation_restart; /* restart BDF where an input enters or leaves saturation */
    int timing;             /* clock the parts of the integration (summary) */
    scn_vscale v_scale;
} scn_solver;

typedef struct scn_expect {
    char *signal;
    double after, before, max_abs;
    int skip; /* window outside the run: not checked */
    scn_loc loc;
} scn_expect;

/* One axis of a sweep: a scalar's dotted path and its values (a grid axis),
 * or a uniform (or log-uniform) range to draw from (a random axis). */
typedef struct scn_axis {
    char *path;
    size_t nvalues;
    char **values; /* grid: the values, verbatim */
    int random;
    double lo, hi;
    int log;
    scn_loc loc;
} scn_axis;

/* The `sweep:` section: runs = list lines x grid product x samples draws. */
typedef struct scn_sweep {
    size_t naxes;
    scn_axis *axes;
    long samples; /* draws per grid point (random axes); 0: none given */
    unsigned long long seed;
    int seed_given;
    char *list; /* a file of --set lines, one run per line, or NULL */
} scn_sweep;

typedef struct scn_scenario {
    char *path;
    char sha256[65];
    char *name;
    char **sets; /* the --set arguments, for locations */
    size_t nsets;

    size_t nparam, nstate, ninput, ndist, nsub, nexpect, ncolumns, nsignal;
    scn_param *params;
    scn_state *states;
    scn_input *inputs;
    scn_dist *dists;
    scn_signal *signals;

    scn_adaptation adaptation;
    scn_last_step last_step;
    double tau, tau_alpha;
    double *inertia;     /* nsub x nsub, row-major; NULL: none (the plain controller) */
    double *inertia_inv; /* its inverse */
    scn_subsystem *subs;

    double t0, tend, dt;
    scn_solver solver;
    char **columns; /* patterns of the columns to write; NULL: all */
    int precision;
    double settle; /* metrics "after settle" start here */
    scn_expect *expects;
    scn_sweep sweep;

    cfii_warnings warnings;
} scn_scenario;

/* The largest scenario file scn_load reads (bytes): larger is refused. */
#define SCN_MAX_BYTES (256 << 20)

/* Loads and validates a scenario. sets holds "PATH=VALUE" overrides. A
 * signal that interrupts opening or reading the file (a FIFO) gives
 * CFII_EINTR. */
cfii_status scn_load(const char *path, char *const *sets, size_t nsets, scn_scenario **out,
                     cfii_msg *msg);

/* Reads a scenario file's bytes as scn_load does (at most SCN_MAX_BYTES;
 * CFII_EINTR when a signal interrupts the wait on a FIFO). */
cfii_status scn_read_file(const char *path, unsigned char **buf, size_t *len, cfii_msg *msg);

/* The same from a buffer; name stands for the file in messages. */
cfii_status scn_load_buffer(const char *name, const unsigned char *data, size_t len,
                            char *const *sets, size_t nsets, scn_scenario **out, cfii_msg *msg);

void scn_free(scn_scenario *s);
void scn_sweep_clear(scn_sweep *w);

/* The smallest output step and span at times of magnitude T: SCN_TIME_RES
 * T, about 4500 times the resolution of a double there, so that consecutive
 * output times are distinct and differ in their first 12 significant
 * digits. A scenario with a smaller time.step (or time.end - time.start) is
 * refused. */
#define SCN_TIME_RES 1e-12

/* The output times, strictly increasing: row k = 0 .. scn_grid_rows(s) - 1
 * at t0 + k dt, the last of those moved onto tend when it lies within
 * 1e-9 dt (or SCN_TIME_RES |t|) of it, else tend added as a row of its own. */
long scn_grid_rows(const scn_scenario *s);
double scn_grid_time(const scn_scenario *s, long k);

/* The significant digits the CSV writes t with: s->precision, or more (at
 * most 17) where consecutive output times need them to differ. */
int scn_grid_digits(const scn_scenario *s);

/* Writes "file:line:col" or "--set PATH=VALUE" for loc into buf. */
void scn_where(const scn_scenario *s, scn_loc loc, char *buf, size_t size);

/* A linear solver's name as solver.linear_solver writes it ("dense", ...). */
const char *scn_linsol_name(scn_linsol ls);

/* solver.v_scale's name for v ("limit" or "state"). */
const char *scn_vscale_name(scn_vscale v);

/* Splits "a.b.0.c=value" into its path components and value; for tests and
 * the CLI's early usage check. Returns CFII_EUSAGE with a message if malformed. */
cfii_status scn_parse_set(const char *arg, char ***parts, size_t *nparts, char **value,
                          cfii_msg *msg);
void scn_free_parts(char **parts, size_t n);

#endif
