/*
 * controller.h: the command-filter-based I&I adaptive controller of one
 * subsystem (docs/model.md sections 2-5), as plain numerics: no expressions,
 * no plant. The caller supplies the measured x_{j,i}, the regressors phi_i(x),
 * the known terms f_i and the reference; ctl_rhs returns the derivatives of
 * the subsystem's controller states and of its actuator state v_j.
 */
#ifndef CFII_CONTROLLER_H
#define CFII_CONTROLLER_H

#include "cfii/error.h"

typedef enum ctl_adaptation { CTL_II, CTL_LYAPUNOV } ctl_adaptation;
typedef enum ctl_last_step { CTL_BOUNDING, CTL_NUSSBAUM } ctl_last_step;

typedef struct ctl_channel {
    int q; /* regressor length */
    int r; /* observer order (0: no disturbance model) */
    double k, gamma, sigma;
    double *W, *C, *Gamma; /* r*r row-major, r, r */
} ctl_channel;

/* Offsets of the state blocks inside a subsystem's slice of the state vector. */
typedef struct ctl_layout {
    int v, chihat, xi, zf, af, phif, thhat, etahf, size;
} ctl_layout;

typedef struct ctl_sub {
    int n;
    ctl_channel *ch; /* n */
    int *qoff;       /* n: offset of channel i in the phi/phif/thhat blocks */
    int *roff;       /* n: offset of channel i in the etahf block */
    int nq, nr;      /* total regressor and observer sizes */
    double *c;       /* c_1..c_{n+1} */
    double *epsp;    /* eps^0..eps^{n+1} */
    double k_last, h, psi, Psi, vartheta, gamma_N, uM, tau, tau_a;
    ctl_adaptation adaptation;
    ctl_last_step last_step;
    ctl_layout L;
} ctl_sub;

/* What one evaluation needs from outside. */
typedef struct ctl_in {
    double yr, yr_dot;
    const double *x;   /* n measured states */
    const double *phi; /* nq regressor values */
    const double *f;   /* n known terms */
} ctl_in;

/* Intermediate values of the last evaluation (for output and the Jacobian). */
typedef struct ctl_work {
    double *z;   /* n+1 errors (7) */
    double *zfd; /* n+1 filtered error rates */
    double *phifd;
    double *est;  /* nq: thhat + beta */
    double *estd; /* nq */
    double *dhat; /* n (0 without a model) */
    double *alpha;
    double *afd; /* n */
    double *eta; /* scratch: r of the largest observer */
    double g, chi, wbar, w;
    double z_rest, wbar_rest;    /* the parts of z_{n+1} and wbar that do not depend on v */
    double abar_n, ex_n, a_prev; /* step n before recovery: abar_n, eps^n c_n xi_1, af_{n-1}' */
    double r_n;                  /* xi_{n+1} + af_n - alpha_n */
} ctl_work;

/* Builds a subsystem: takes ownership of ch (and its arrays) and c. */
cfii_status ctl_sub_init(ctl_sub *s, int n, ctl_channel *ch, double *c, double eps);
void ctl_sub_clear(ctl_sub *s);

cfii_status ctl_work_new(const ctl_sub *s, ctl_work *w);
void ctl_work_clear(ctl_work *w);

/* Initial controller state (docs/model.md section 5); thhat0 (nq), etahf0
 * (nr) and chihat0 give the initial estimates. */
void ctl_initial(const ctl_sub *s, const ctl_in *in, const double *thhat0, const double *etahf0,
                 double chihat0, double *y);

/* Derivatives of the subsystem's slice y (layout s->L) into ydot (section 3). */
void ctl_rhs(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot);

/* The same in four phases, for subsystems coupled by the input-inertia matrix
 * M (section 6); ctl_rhs is these four with M = I.
 * 1. errors (7) and filter rates (6): leaves z and zf' in w;
 * 2. steps 1..n, the estimator and observer of step n driven by
 *    p = (M zf_n)_j and pd = (M zf_n')_j: leaves abar_n, ex_n and a_prev;
 * 3. alpha_n = abar_n - mex - f_n + ma with mex = (M (eps^n c_n xi_1))_j and
 *    ma = (M af_{n-1}')_j (yr' when n = 1), the auxiliary system but xi_n,
 *    and the last step: leaves r_n;
 * 4. xi_n' = -eps^n c_n xi_1 + q with q = (M^{-1} r)_j. */
void ctl_rhs_errors(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y);
void ctl_rhs_steps(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot,
                   double p, double pd);
void ctl_rhs_last(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot,
                  double mex, double ma);
void ctl_rhs_finish(const ctl_sub *s, const ctl_work *w, double *ydot, double q);

/* The smooth saturation model g(v) = uM tanh(v/uM) and chi = dg/dv (4). */
double ctl_g(double uM, double v, double *chi);

/* Partial derivatives of w with respect to z_{n+1}, wbar and the chihat slot,
 * at the last evaluation (exact: this is where the loop is stiff). */
void ctl_dw(const ctl_sub *s, const ctl_work *w, double chihat, double *dz, double *dwbar,
            double *dchihat);

/* For the projected Newton iteration, everything but v and chihat held at
 * the last evaluation: v' at v, with chihat from its own row of the BDF
 * system, ach + (chihat - chp) - gamma chihat' = 0, which is affine in chihat
 * ((39), or X' of the Nussbaum law); ach = rl1 zn1 and chp = the predicted
 * chihat. The chihat found goes to *chihat, and, unless slope is NULL, the
 * derivative of this v' in v (chihat following) to *slope. */
double ctl_vrate_row(const ctl_sub *s, const ctl_work *w, double v, double gamma, double ach,
                     double chp, double *chihat, double *slope);

/* Where the row of ctl_vrate_row turns over: w of (39) is
 * -a x / sqrt(x^2 + 1) with a = chihat wbar and x = a z_{n+1} / vartheta, a
 * step of height 2|a| and width vartheta / |a| in z_{n+1} about z_{n+1} = 0.
 * Returns 1 with *v the v where z_{n+1} = 0 (the rest held at the last
 * evaluation) and *dv the layer's half-width in v there, when that v lies
 * in (vlo, vhi); 0 when it does not, when there is no such v, or no layer
 * (the Nussbaum law). */
int ctl_row_layer(const ctl_sub *s, const ctl_work *w, double gamma, double ach, double chp,
                  double vlo, double vhi, double *v, double *dv);

/* Sets the parts of z_{n+1} and wbar that do not depend on v (w->z_rest,
 * w->wbar_rest) from the slice y and af_n' = afd_n, the rest of w kept: for
 * the row solves at a point where only those two are known. */
void ctl_rows_rest(const ctl_sub *s, ctl_work *w, const double *y, double afd_n);

/* v' as a function of v and chihat, everything else held at the last evaluation. */
double ctl_vrate(const ctl_sub *s, const ctl_work *w, double v, double chihat);

#endif
