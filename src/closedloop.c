/*
 * closedloop.c: assembly of plant, exosystems and controller into one ODE.
 *
 * State vector: plant states (scenario order), exosystem states (each
 * disturbance in order), then one block per subsystem laid out by the
 * controller module (docs/model.md section 2). The right-hand side follows
 * docs/model.md section 1 for the plant (u = sat(v), (3); d = C eta, (2)) and
 * section 3 through ctl_rhs for each subsystem; section 5 gives the initial
 * state. The Jacobian uses difference quotients for the smooth part, on a
 * structural sparsity pattern derived from the loop's structure and the
 * variables each expression uses, one right-hand side per group of columns
 * that share no row (sparsity.c), and the exact derivative of the last-step
 * law (39) (or the Nussbaum law, section 4) by the chain rule through
 * z_{n+1}, wbar and chihat, which are smooth.
 * For the integrator's actuator-row solves it keeps each subsystem's af_n'
 * of the last right-hand side and sets the rows' values from it to first
 * order (cl_rows_save, cl_rows_linear; docs/model.md section 3, step 6).
 * Named signals are evaluated after the plant's inputs and disturbances, in
 * dependency order. With an input-inertia matrix M the last channels of all
 * subsystems are coupled as in docs/model.md section 6.
 */
#include "cfii/closedloop.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/controller.h"
#include "cfii/expr.h"
#include "cfii/sparsity.h"

#define CTL_VISIBLE (EXPR_TIME | EXPR_PARAM | EXPR_STATE | EXPR_INPUT | EXPR_SIGNAL)

typedef struct cl_dist {
    const scn_dist *sc;
    size_t off;   /* first exosystem state in y */
    expr **varpi; /* linear: r (entries may be NULL) */
    expr **rates; /* general: r */
    expr *output; /* general */
} cl_dist;

typedef struct cl_subsys {
    const scn_subsystem *sc;
    size_t off;
    ctl_sub ctl;
    ctl_work work;
    expr *yr, *yrd, **meas, **phi, **f;
    double *x, *phiv, *fv; /* ctl_in arrays */
    ctl_in in;
    double yrv, yrdv, e; /* for the columns */
    double *thhat0, *etahf0;
} cl_subsys;

typedef struct col {
    char *name;
    const double *ptr; /* value, or NULL to read y[yidx] */
    size_t yidx;
    int ctl; /* the controller's evaluation sets it (w, est, dhat) */
} col;

struct cl_model {
    const scn_scenario *s;
    size_t ny, nx, nd; /* total, plant states, exosystem states */
    expr_symtab *st;
    double t;
    double *xv, *uv, *dv, *dsv, *sv; /* bound values; sv: the signals */
    expr **sig_order;                /* the signals' expressions in dependency order */
    double **sig_ptr;                /* and where each value goes */
    unsigned char *sig_rhs;          /* 1: the right-hand side uses it; 0: output only */
    double *cp;                      /* 6 x nsub scratch of the inertia coupling */
    expr **rate;
    cl_dist *dists;
    cl_subsys *subs;
    int *input_sub; /* per input: driving subsystem or -1 */
    col *cols;
    size_t ncol;
    double *scratch; /* ny: derivative buffer for cl_signals */
    /* per subsystem, at the Jacobian's base point: z_{n+1}, wbar and the partials of w */
    double *jz, *jwb, *jdz, *jdwb, *jdch;
    double *afd_saved; /* per subsystem: af_n' at the last cl_rows_save */
    sp_pattern *pat;   /* structural pattern of the Jacobian and its column groups */
    size_t *jvsub;     /* per pattern entry: 1 + subsystem of an actuator row, else 0 */
    int bad, bad_deriv;
    size_t bad_idx;
    double bad_t;
    cfii_warnings warnings; /* what cl_build found doubtful (check_order) */
};

/* ------------------------------------------------------------ evaluation */

/* Sets t, the plant states, exosystem states, saturated inputs and disturbance
 * outputs from y. */
static void eval_env(cl_model *m, double t, const double *y)
{
    const scn_scenario *s = m->s;
    m->t = t;
    memcpy(m->xv, y, sizeof(double) * m->nx);
    memcpy(m->dsv, y + m->nx, sizeof(double) * m->nd);
    for (size_t j = 0; j < s->ninput; j++) {
        int k = m->input_sub[j];
        double uM = s->inputs[j].limit, v = k < 0 ? 0 : y[m->subs[k].off + m->subs[k].ctl.L.v];
        m->uv[j] = v > uM ? uM : v < -uM ? -uM : v;
    }
    for (size_t i = 0; i < s->ndist; i++) {
        const cl_dist *d = &m->dists[i];
        if (d->sc->kind == SCN_DIST_LINEAR) {
            double acc = 0;
            for (int a = 0; a < d->sc->r; a++)
                acc += d->sc->C[a] * y[d->off + a];
            m->dv[i] = acc;
        } else {
            m->dv[i] = expr_eval(d->output);
        }
    }
    for (size_t i = 0; i < s->nsignal; i++)
        if (m->sig_rhs[i]) *m->sig_ptr[i] = expr_eval(m->sig_order[i]);
}

/* Evaluates a subsystem's reference, measurements, regressors and known terms. */
static void eval_sub_inputs(cl_subsys *b, ctl_in *in)
{
    b->yrv = expr_eval(b->yr);
    b->yrdv = expr_eval(b->yrd);
    for (int i = 0; i < b->ctl.n; i++) {
        b->x[i] = expr_eval(b->meas[i]);
        b->fv[i] = b->f[i] ? expr_eval(b->f[i]) : 0;
    }
    for (int k = 0; k < b->ctl.nq; k++)
        b->phiv[k] = expr_eval(b->phi[k]);
    b->e = b->x[0] - b->yrv;
    *in = (ctl_in){b->yrv, b->yrdv, b->x, b->phiv, b->fv};
}

static int check_finite(cl_model *m, double t, const double *v, int deriv)
{
    for (size_t i = 0; i < m->ny; i++)
        if (!isfinite(v[i])) {
            m->bad = 1;
            m->bad_idx = i;
            m->bad_deriv = deriv;
            m->bad_t = t;
            return 1;
        }
    return 0;
}

/* out = M x for the m x m row-major M. */
static void matvec(const double *M, const double *x, double *out, size_t m)
{
    for (size_t j = 0; j < m; j++) {
        double acc = 0;
        for (size_t k = 0; k < m; k++)
            acc += M[j * m + k] * x[k];
        out[j] = acc;
    }
}

/* The controllers of all subsystems with their last channels coupled by the
 * input-inertia matrix M (docs/model.md section 6), in the four phases of
 * controller.h. */
static void coupled_rhs(cl_model *m, const double *y, double *ydot)
{
    const scn_scenario *s = m->s;
    const size_t ns = s->nsub;
    double *p = m->cp, *pd = p + ns, *mex = pd + ns, *ma = mex + ns, *q = ma + ns;
    double *tmp = q + ns;
    for (size_t j = 0; j < ns; j++) {
        cl_subsys *b = &m->subs[j];
        eval_sub_inputs(b, &b->in);
        ctl_rhs_errors(&b->ctl, &b->work, &b->in, y + b->off);
        tmp[j] = y[b->off + (size_t)(b->ctl.L.zf + b->ctl.n - 1)];
    }
    matvec(s->inertia, tmp, p, ns);
    for (size_t j = 0; j < ns; j++)
        tmp[j] = m->subs[j].work.zfd[m->subs[j].ctl.n - 1];
    matvec(s->inertia, tmp, pd, ns);
    for (size_t j = 0; j < ns; j++) {
        cl_subsys *b = &m->subs[j];
        ctl_rhs_steps(&b->ctl, &b->work, &b->in, y + b->off, ydot + b->off, p[j], pd[j]);
        tmp[j] = b->work.ex_n;
    }
    matvec(s->inertia, tmp, mex, ns);
    for (size_t j = 0; j < ns; j++)
        tmp[j] = m->subs[j].work.a_prev;
    matvec(s->inertia, tmp, ma, ns);
    for (size_t j = 0; j < ns; j++) {
        cl_subsys *b = &m->subs[j];
        ctl_rhs_last(&b->ctl, &b->work, &b->in, y + b->off, ydot + b->off, mex[j], ma[j]);
        tmp[j] = b->work.r_n;
    }
    matvec(s->inertia_inv, tmp, q, ns);
    for (size_t j = 0; j < ns; j++)
        ctl_rhs_finish(&m->subs[j].ctl, &m->subs[j].work, ydot + m->subs[j].off, q[j]);
}

/* The controllers' rows of ydot, after eval_env. */
static void ctl_part(cl_model *m, const double *y, double *ydot)
{
    if (m->s->inertia)
        coupled_rhs(m, y, ydot);
    else
        for (size_t j = 0; j < m->s->nsub; j++) {
            cl_subsys *b = &m->subs[j];
            eval_sub_inputs(b, &b->in);
            ctl_rhs(&b->ctl, &b->work, &b->in, y + b->off, ydot + b->off);
        }
}

int cl_prepare_rows(cl_model *m, double t, const double *y, double *ydot)
{
    if (check_finite(m, t, y, 0)) return 1;
    eval_env(m, t, y);
    ctl_part(m, y, ydot);
    return 0;
}

int cl_rhs(cl_model *m, double t, const double *y, double *ydot)
{
    const scn_scenario *s = m->s;
    if (check_finite(m, t, y, 0)) return 1;
    eval_env(m, t, y);
    for (size_t i = 0; i < m->nx; i++)
        ydot[i] = expr_eval(m->rate[i]);
    for (size_t i = 0; i < s->ndist; i++) {
        const cl_dist *d = &m->dists[i];
        const int r = d->sc->r;
        double *dd = ydot + d->off;
        const double *eta = y + d->off;
        if (d->sc->kind == SCN_DIST_LINEAR) {
            for (int a = 0; a < r; a++) {
                double acc = d->varpi && d->varpi[a] ? expr_eval(d->varpi[a]) : 0;
                for (int b = 0; b < r; b++)
                    acc += d->sc->W[a * r + b] * eta[b];
                dd[a] = acc;
            }
        } else {
            for (int a = 0; a < r; a++)
                dd[a] = expr_eval(d->rates[a]);
        }
    }
    ctl_part(m, y, ydot);
    return check_finite(m, t, ydot, 1);
}

int cl_bad(const cl_model *m, char *buf, size_t size)
{
    if (!m->bad) return 0;
    char name[256];
    cl_state_name(m, m->bad_idx, name, sizeof name);
    snprintf(buf, size, "%s of %s is not finite at t = %.9g",
             m->bad_deriv ? "the derivative" : "the value", name, m->bad_t);
    return 1;
}

int cl_diverged(const cl_model *m, const double *y0, const double *y, char *buf, size_t size)
{
    double worst = 0, limit = 0;
    size_t at = 0;
    for (size_t i = 0; i < m->ny; i++) {
        double scale = 1000 * (1 + fabs(y0[i])), uM = 0;
        for (size_t j = 0; j < m->s->nsub; j++)
            if (i == cl_v_index(m, j)) uM = m->subs[j].ctl.uM, scale = 100 * uM;
        const double g = isfinite(y[i]) ? fabs(y[i]) / scale : INFINITY;
        if (g > worst) worst = g, at = i, limit = uM;
    }
    if (!(worst > 1)) return 0;
    char name[256], lim[64] = "";
    cl_state_name(m, at, name, sizeof name);
    if (limit > 0) snprintf(lim, sizeof lim, " (its limit is %g)", limit);
    snprintf(buf, size, "%s reached %.3g%s", name, y[at], lim);
    return 1;
}

int cl_jac(cl_model *m, double t, const double *y, const double *fy, const double *ewt, double h,
           double *J, double *tmp)
{
    const size_t ny = m->ny, nsub = m->s->nsub;
    const sp_pattern *p = m->pat;
    double *yt = tmp, *ft = tmp + ny, *inc = tmp + 2 * ny;
    /* Base point: z_{n+1}, wbar and the exact partials of w. */
    if (cl_rhs(m, t, y, ft)) return 1;
    for (size_t j = 0; j < nsub; j++) {
        const cl_subsys *b = &m->subs[j];
        m->jz[j] = b->work.z[b->ctl.n];
        m->jwb[j] = b->work.wbar;
        ctl_dw(&b->ctl, &b->work, y[b->off + b->ctl.L.chihat], &m->jdz[j], &m->jdwb[j],
               &m->jdch[j]);
    }
    /* CVODE's increments (as in its dense difference-quotient Jacobian). */
    double fnorm = 0;
    for (size_t i = 0; i < ny; i++)
        fnorm += (fy[i] * ewt[i]) * (fy[i] * ewt[i]);
    fnorm = sqrt(fnorm / (double)ny);
    const double uround = 2.220446049250313e-16, srur = sqrt(uround);
    const double min_inc = fnorm != 0 ? 1000.0 * fabs(h) * uround * (double)ny * fnorm : 1.0;
    memcpy(yt, y, sizeof(double) * ny);
    for (size_t g = 0; g < p->ngroups; g++) {
        /* The columns of a group share no row: one right-hand side for all. */
        for (size_t a = p->gptr[g]; a < p->gptr[g + 1]; a++) {
            size_t k = p->gcols[a];
            yt[k] = y[k] + fmax(srur * fabs(y[k]), min_inc / ewt[k]);
            inc[k] = yt[k] - y[k];
        }
        int rc = cl_rhs(m, t, yt, ft);
        for (size_t a = p->gptr[g]; a < p->gptr[g + 1]; a++)
            yt[p->gcols[a]] = y[p->gcols[a]];
        if (rc) return 1;
        for (size_t a = p->gptr[g]; a < p->gptr[g + 1]; a++) {
            size_t k = p->gcols[a];
            for (size_t e = p->colptr[k]; e < p->colptr[k + 1]; e++) {
                const size_t i = p->rowind[e];
                if (!m->jvsub[e]) {
                    J[e] = (ft[i] - fy[i]) / inc[k];
                    continue;
                }
                /* Actuator row: v' = -h v + w(z_{n+1}, wbar, chihat), by the chain
                 * rule; only column k of its group moves z_{n+1} and wbar. */
                const size_t j = m->jvsub[e] - 1;
                const cl_subsys *b = &m->subs[j];
                const size_t ic = b->off + b->ctl.L.chihat;
                const double dzk = (b->work.z[b->ctl.n] - m->jz[j]) / inc[k];
                const double dwk = (b->work.wbar - m->jwb[j]) / inc[k];
                J[e] = (k == i ? -b->ctl.h : 0) + m->jdz[j] * dzk + m->jdwb[j] * dwk +
                       (k == ic ? m->jdch[j] : 0);
            }
        }
    }
    return 0;
}

void cl_jac_pattern(const cl_model *m, size_t *nnz, const size_t **colptr, const size_t **rowind,
                    size_t *ngroups)
{
    *nnz = m->pat->nnz;
    *colptr = m->pat->colptr;
    *rowind = m->pat->rowind;
    *ngroups = m->pat->ngroups;
}

void cl_jac_ungroup(cl_model *m)
{
    sp_ungroup(m->pat);
}

/* ------------------------------------------------------------- naming */

void cl_state_name(const cl_model *m, size_t i, char *buf, size_t size)
{
    const scn_scenario *s = m->s;
    if (i < m->nx) {
        snprintf(buf, size, "%s", s->states[i].name);
        return;
    }
    for (size_t k = 0; k < s->ndist; k++) {
        const cl_dist *d = &m->dists[k];
        if (i >= d->off && i < d->off + (size_t)d->sc->r) {
            if (d->sc->kind == SCN_DIST_GENERAL)
                snprintf(buf, size, "%s", d->sc->snames[i - d->off]);
            else
                snprintf(buf, size, "%s.eta%zu", d->sc->name, i - d->off + 1);
            return;
        }
    }
    for (size_t j = 0; j < s->nsub; j++) {
        const cl_subsys *b = &m->subs[j];
        const ctl_layout *L = &b->ctl.L;
        if (i < b->off || i >= b->off + (size_t)L->size) continue;
        int o = (int)(i - b->off);
        const char *nm = b->sc->name;
        if (o == L->v) {
            snprintf(buf, size, "%s.v", nm);
        } else if (o == L->chihat) {
            snprintf(buf, size, "%s.%s", nm,
                     b->ctl.last_step == CTL_NUSSBAUM ? "nussbaum_X" : "chihat");
        } else if (o < L->zf) {
            snprintf(buf, size, "%s.xi%d", nm, o - L->xi + 1);
        } else if (o < L->af) {
            snprintf(buf, size, "%s.zf%d", nm, o - L->zf + 1);
        } else if (o < L->phif) {
            snprintf(buf, size, "%s.af%d", nm, o - L->af + 1);
        } else {
            /* phif, thhat or etahf of channel ch, component k */
            int base = o < L->thhat ? L->phif : o < L->etahf ? L->thhat : L->etahf;
            const int *offs = base == L->etahf ? b->ctl.roff : b->ctl.qoff;
            int rel = o - base, ch = 0;
            while (ch + 1 < b->ctl.n && offs[ch + 1] <= rel)
                ch++;
            snprintf(buf, size, "%s.%s%d_%d", nm,
                     base == L->phif    ? "phif"
                     : base == L->thhat ? "thhat"
                                        : "etahf",
                     ch + 1, rel - offs[ch] + 1);
        }
        return;
    }
    snprintf(buf, size, "state %zu", i);
}

size_t cl_size(const cl_model *m)
{
    return m->ny;
}

size_t cl_nplant(const cl_model *m)
{
    return m->nx + m->nd;
}

size_t cl_nsub(const cl_model *m)
{
    return m->s->nsub;
}

size_t cl_v_index(const cl_model *m, size_t j)
{
    return m->subs[j].off + (size_t)m->subs[j].ctl.L.v;
}

double cl_vrate_row(const cl_model *m, size_t j, double v, double gamma, double ach, double chp,
                    double *chihat, double *slope)
{
    const cl_subsys *b = &m->subs[j];
    return ctl_vrate_row(&b->ctl, &b->work, v, gamma, ach, chp, chihat, slope);
}

int cl_row_layer(const cl_model *m, size_t j, double gamma, double ach, double chp, double vlo,
                 double vhi, double *v, double *dv)
{
    return ctl_row_layer(&m->subs[j].ctl, &m->subs[j].work, gamma, ach, chp, vlo, vhi, v, dv);
}

void cl_rows_save(cl_model *m)
{
    for (size_t j = 0; j < m->s->nsub; j++)
        m->afd_saved[j] = m->subs[j].work.afd[m->subs[j].ctl.n - 1];
}

size_t cl_afn_index(const cl_model *m, size_t j)
{
    const cl_subsys *b = &m->subs[j];
    return b->off + (size_t)(b->ctl.L.af + b->ctl.n - 1);
}

int cl_rows_linear(cl_model *m, double t, const double *y, const double *dafd)
{
    if (check_finite(m, t, y, 0)) return 1;
    for (size_t j = 0; j < m->s->nsub; j++) {
        cl_subsys *b = &m->subs[j];
        ctl_rows_rest(&b->ctl, &b->work, y + b->off, m->afd_saved[j] + dafd[j]);
    }
    return 0;
}

size_t cl_chihat_index(const cl_model *m, size_t j)
{
    return m->subs[j].off + (size_t)m->subs[j].ctl.L.chihat;
}

size_t cl_ncolumns(const cl_model *m)
{
    return m->ncol;
}

const char *cl_column_name(const cl_model *m, size_t c)
{
    return m->cols[c].name;
}

long cl_column_index(const cl_model *m, const char *name)
{
    for (size_t c = 0; c < m->ncol; c++)
        if (!strcmp(m->cols[c].name, name)) return (long)c;
    return -1;
}

int cl_column_uses_controller(const cl_model *m, size_t c)
{
    return m->cols[c].ctl;
}

/* After an evaluation at y: the signals only the output uses, in
 * dependency order after the rest, then every column into row. */
static void fill_row(cl_model *m, const double *y, double *row)
{
    for (size_t i = 0; i < m->s->nsignal; i++)
        if (!m->sig_rhs[i]) *m->sig_ptr[i] = expr_eval(m->sig_order[i]);
    for (size_t c = 0; c < m->ncol; c++)
        row[c] = m->cols[c].ptr ? *m->cols[c].ptr : y[m->cols[c].yidx];
}

int cl_signals(cl_model *m, double t, const double *y, double *row)
{
    /* The values need the controllers' part only; the rates, which no
     * column shows, are evaluated when a value is not finite, to name the
     * culprit as cl_rhs does. */
    if (cl_prepare_rows(m, t, y, m->scratch)) return 1;
    fill_row(m, y, row);
    for (size_t c = 0; c < m->ncol; c++)
        if (!isfinite(row[c])) {
            if (cl_rhs(m, t, y, m->scratch)) return 1;
            fill_row(m, y, row);
            break;
        }
    return 0;
}

int cl_signals_plant(cl_model *m, double t, const double *y, double *row)
{
    if (check_finite(m, t, y, 0)) return 1;
    eval_env(m, t, y);
    for (size_t j = 0; j < m->s->nsub; j++)
        eval_sub_inputs(&m->subs[j], &m->subs[j].in);
    fill_row(m, y, row);
    /* Not finite: the whole evaluation names the culprit. */
    for (size_t c = 0; c < m->ncol; c++)
        if (!m->cols[c].ctl && !isfinite(row[c])) return cl_signals(m, t, y, row);
    return 0;
}

void cl_subsystem(const cl_model *m, size_t j, cl_subinfo *info)
{
    char name[300];
    const cl_subsys *b = &m->subs[j];
    info->name = b->sc->name;
    info->uM = m->s->inputs[b->sc->input].limit;
    snprintf(name, sizeof name, "%s.e", b->sc->name);
    info->col_e = (size_t)cl_column_index(m, name);
    snprintf(name, sizeof name, "%s.v", b->sc->name);
    info->col_v = (size_t)cl_column_index(m, name);
    snprintf(name, sizeof name, "%s.u", b->sc->name);
    info->col_u = (size_t)cl_column_index(m, name);
}

/* -------------------------------------------------------------- building */

static cfii_status compile(cl_model *m, const scn_expr *e, unsigned allowed, expr **out,
                           cfii_msg *msg)
{
    cfii_status rc = expr_compile(e->src, m->st, allowed, out, msg);
    if (rc == CFII_ESCENARIO) {
        char where[1200];
        scn_where(m->s, e->loc, where, sizeof where);
        cfii_msg_prefix(msg, "%s: ", where);
    }
    return rc;
}

static cfii_status bind(cl_model *m, const char *name, double *ptr, unsigned cls, scn_loc loc,
                        cfii_msg *msg)
{
    cfii_status rc = expr_symtab_add(m->st, name, ptr, cls, msg);
    if (rc == CFII_ESCENARIO) {
        char where[1200];
        scn_where(m->s, loc, where, sizeof where);
        cfii_msg_prefix(msg, "%s: ", where);
    }
    return rc;
}

static cfii_status add_col(cl_model *m, size_t *cap, const double *ptr, size_t yidx, int ctl,
                           const char *fmt, ...) __attribute__((format(printf, 6, 7)));

static cfii_status add_col(cl_model *m, size_t *cap, const double *ptr, size_t yidx, int ctl,
                           const char *fmt, ...)
{
    if (m->ncol == *cap) {
        size_t nc = *cap ? 2 * *cap : 64;
        col *p = realloc(m->cols, nc * sizeof *p);
        if (!p) return CFII_ENOMEM;
        m->cols = p;
        *cap = nc;
    }
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char *name = cfii_strdup(buf);
    if (!name) return CFII_ENOMEM;
    m->cols[m->ncol++] = (col){name, ptr, yidx, ctl};
    return CFII_OK;
}

/* Binds and compiles the named signals, orders them by their dependencies
 * (rejecting cycles), and marks those that use the true disturbances, which
 * the controller may not see. */
static cfii_status build_signals(cl_model *m, cfii_msg *msg)
{
    const scn_scenario *s = m->s;
    const size_t n = s->nsignal;
    cfii_status rc;
    if (!n) return CFII_OK;
    for (size_t i = 0; i < n; i++)
        if ((rc = bind(m, s->signals[i].name, &m->sv[i], EXPR_SIGNAL, s->signals[i].loc, msg)))
            return rc;
    expr **e = calloc(n, sizeof *e);
    int *state = calloc(n, sizeof *state); /* 0 new, 1 on the stack, 2 placed */
    size_t *stack = calloc(n, sizeof *stack), *next = calloc(n, sizeof *next), placed = 0;
    int *truth = calloc(n, sizeof *truth);
    rc = CFII_ENOMEM;
    if (!e || !state || !stack || !next || !truth) goto out;
    for (size_t i = 0; i < n; i++)
        if ((rc = compile(m, &s->signals[i].expr, EXPR_ALL, &e[i], msg))) goto out;
    /* Depth-first topological order over the signals each signal uses. */
    for (size_t root = 0; root < n; root++) {
        if (state[root]) continue;
        size_t sp = 0;
        stack[sp++] = root;
        state[root] = 1;
        while (sp) {
            size_t u = stack[sp - 1];
            const expr *eu = e[u];
            if (next[u] < (size_t)expr_nvars(eu)) {
                unsigned cls = 0;
                double *ptr = expr_symtab_lookup(m->st, expr_var_name(eu, (int)next[u]++), &cls);
                if (cls & (EXPR_DIST | EXPR_DSTATE)) truth[u] = 1;
                if (!(cls & (EXPR_SIGNAL | EXPR_TSIGNAL))) continue;
                size_t v = (size_t)(ptr - m->sv);
                if (state[v] == 1) {
                    char where[1200];
                    scn_where(s, s->signals[u].loc, where, sizeof where);
                    cfii_msgf(msg,
                              "%s: signal '%s' uses '%s', which depends on '%s': signals cannot "
                              "form a cycle",
                              where, s->signals[u].name, s->signals[v].name, s->signals[u].name);
                    rc = CFII_ESCENARIO;
                    goto out;
                }
                if (!state[v]) {
                    state[v] = 1;
                    stack[sp++] = v;
                }
                continue;
            }
            /* Every signal u uses is placed: u follows, and is truth-only if
             * any of them is. */
            for (int k = 0; k < expr_nvars(eu); k++) {
                unsigned cls = 0;
                double *ptr = expr_symtab_lookup(m->st, expr_var_name(eu, k), &cls);
                if (cls & (EXPR_SIGNAL | EXPR_TSIGNAL)) truth[u] |= truth[ptr - m->sv];
            }
            state[u] = 2;
            m->sig_order[placed] = e[u];
            m->sig_ptr[placed++] = &m->sv[u];
            e[u] = NULL;
            sp--;
        }
    }
    for (size_t i = 0; i < n; i++)
        if (truth[i]) expr_symtab_set_class(m->st, s->signals[i].name, EXPR_TSIGNAL);
    rc = CFII_OK;
out:
    for (size_t i = 0; e && i < n; i++)
        expr_free(e[i]);
    free(e);
    free(state);
    free(stack);
    free(next);
    free(truth);
    return rc;
}

static cfii_status build_sub(cl_model *m, size_t j, cfii_msg *msg)
{
    const scn_scenario *s = m->s;
    const scn_subsystem *sc = &s->subs[j];
    cl_subsys *b = &m->subs[j];
    cfii_status rc = CFII_ENOMEM;
    b->sc = sc;
    int n = sc->n;
    ctl_channel *ch = calloc((size_t)n, sizeof *ch);
    double *c = malloc(sizeof(double) * (size_t)(n + 1));
    if (!ch || !c) {
        free(ch);
        free(c);
        return CFII_ENOMEM;
    }
    memcpy(c, sc->c, sizeof(double) * (size_t)(n + 1));
    for (int i = 0; i < n; i++) {
        const scn_channel *sch = &sc->ch[i];
        ctl_channel *cc = &ch[i];
        *cc = (ctl_channel){
            .q = sch->q, .r = sch->r, .k = sch->k, .gamma = sch->gamma, .sigma = sch->sigma};
        if (sch->r) {
            size_t r = (size_t)sch->r;
            cc->W = malloc(sizeof(double) * r * r);
            cc->C = malloc(sizeof(double) * r);
            cc->Gamma = malloc(sizeof(double) * r);
            if (cc->W) memcpy(cc->W, sch->W, sizeof(double) * r * r);
            if (cc->C) memcpy(cc->C, sch->C, sizeof(double) * r);
            if (cc->Gamma) memcpy(cc->Gamma, sch->Gamma, sizeof(double) * r);
        }
    }
    /* ctl_sub_init owns ch and c from here on, even on failure. */
    if ((rc = ctl_sub_init(&b->ctl, n, ch, c, sc->eps))) return rc;
    for (int i = 0; i < n; i++)
        if (ch[i].r && (!ch[i].W || !ch[i].C || !ch[i].Gamma)) return CFII_ENOMEM;
    ctl_sub *cs = &b->ctl;
    cs->k_last = sc->k_last;
    cs->h = sc->h;
    cs->psi = sc->psi;
    cs->Psi = sc->Psi;
    cs->vartheta = sc->vartheta;
    cs->gamma_N = sc->gamma_N;
    cs->uM = s->inputs[sc->input].limit;
    cs->tau = s->tau;
    cs->tau_a = s->tau_alpha;
    cs->adaptation = s->adaptation == SCN_ADAPT_II ? CTL_II : CTL_LYAPUNOV;
    cs->last_step = s->last_step == SCN_LAST_BOUNDING ? CTL_BOUNDING : CTL_NUSSBAUM;
    if ((rc = ctl_work_new(cs, &b->work))) return rc;
    rc = CFII_ENOMEM;
    size_t nq = (size_t)cs->nq, nr = (size_t)cs->nr;
    b->meas = calloc((size_t)n, sizeof *b->meas);
    b->f = calloc((size_t)n, sizeof *b->f);
    b->phi = calloc(nq + 1, sizeof *b->phi);
    b->x = calloc((size_t)n, sizeof *b->x);
    b->fv = calloc((size_t)n, sizeof *b->fv);
    b->phiv = calloc(nq + 1, sizeof *b->phiv);
    b->thhat0 = calloc(nq + 1, sizeof *b->thhat0);
    b->etahf0 = calloc(nr + 1, sizeof *b->etahf0);
    if (!b->meas || !b->f || !b->phi || !b->x || !b->fv || !b->phiv || !b->thhat0 || !b->etahf0)
        return rc;
    if ((rc = compile(m, &sc->yr, CTL_VISIBLE, &b->yr, msg))) return rc;
    if ((rc = compile(m, &sc->yr_dot, CTL_VISIBLE, &b->yrd, msg))) return rc;
    for (int i = 0; i < n; i++) {
        const scn_channel *sch = &sc->ch[i];
        if ((rc = compile(m, &sch->state, CTL_VISIBLE, &b->meas[i], msg))) return rc;
        if (sch->f.src && (rc = compile(m, &sch->f, CTL_VISIBLE, &b->f[i], msg))) return rc;
        for (int k = 0; k < sch->q; k++) {
            if ((rc = compile(m, &sch->phi[k], CTL_VISIBLE, &b->phi[cs->qoff[i] + k], msg)))
                return rc;
            b->thhat0[cs->qoff[i] + k] = sch->thhat0[k];
        }
        for (int a = 0; a < sch->r; a++)
            b->etahf0[cs->roff[i] + a] = sch->etahf0[a];
    }
    return CFII_OK;
}

static cfii_status build_columns(cl_model *m)
{
    const scn_scenario *s = m->s;
    size_t cap = 0;
    cfii_status rc;
    if ((rc = add_col(m, &cap, &m->t, 0, 0, "t"))) return rc;
    for (size_t i = 0; i < m->nx; i++)
        if ((rc = add_col(m, &cap, &m->xv[i], 0, 0, "%s", s->states[i].name))) return rc;
    for (size_t i = 0; i < s->ndist; i++)
        if ((rc = add_col(m, &cap, &m->dv[i], 0, 0, "%s", s->dists[i].name))) return rc;
    for (size_t i = 0; i < s->nsignal; i++)
        if ((rc = add_col(m, &cap, &m->sv[i], 0, 0, "%s", s->signals[i].name))) return rc;
    for (size_t j = 0; j < s->nsub; j++) {
        cl_subsys *b = &m->subs[j];
        const char *nm = b->sc->name;
        const ctl_layout *L = &b->ctl.L;
        if ((rc = add_col(m, &cap, &b->yrv, 0, 0, "%s.yr", nm))) return rc;
        if ((rc = add_col(m, &cap, &b->x[0], 0, 0, "%s.y", nm))) return rc;
        if ((rc = add_col(m, &cap, &b->e, 0, 0, "%s.e", nm))) return rc;
        if ((rc = add_col(m, &cap, NULL, b->off + (size_t)L->v, 0, "%s.v", nm))) return rc;
        if ((rc = add_col(m, &cap, &m->uv[b->sc->input], 0, 0, "%s.u", nm))) return rc;
        if ((rc = add_col(m, &cap, &b->work.w, 0, 1, "%s.w", nm))) return rc;
        if ((rc = add_col(m, &cap, NULL, b->off + (size_t)L->chihat, 0, "%s.%s", nm,
                          b->ctl.last_step == CTL_NUSSBAUM ? "nussbaum_X" : "chihat")))
            return rc;
        for (int i = 0; i < b->ctl.n; i++)
            for (int k = 0; k < b->ctl.ch[i].q; k++)
                if ((rc = add_col(m, &cap, &b->work.est[b->ctl.qoff[i] + k], 0, 1, "%s.est%d_%d",
                                  nm, i + 1, k + 1)))
                    return rc;
        for (int i = 0; i < b->ctl.n; i++)
            if (b->ctl.ch[i].r &&
                (rc = add_col(m, &cap, &b->work.dhat[i], 0, 1, "%s.dhat%d", nm, i + 1)))
                return rc;
    }
    return CFII_OK;
}

/* --------------------------------------- signals the right-hand side uses */

/* Marks the signals an expression uses (need is indexed like sv). */
static void mark_signals(const cl_model *m, const expr *e, unsigned char *need)
{
    for (int k = 0; e && k < expr_nvars(e); k++) {
        unsigned cls = 0;
        const double *ptr = expr_symtab_lookup(m->st, expr_var_name(e, k), &cls);
        if (cls & (EXPR_SIGNAL | EXPR_TSIGNAL)) need[ptr - m->sv] = 1;
    }
}

/* Calls fn on each expression a subsystem's controller reads (its ctl_in):
 * the reference and its rate, the measurements, known terms and regressors;
 * stops at the first non-zero return, and returns it. */
static int each_sub_input(const cl_subsys *b, int (*fn)(const expr *e, void *ctx), void *ctx)
{
    int rc = fn(b->yr, ctx);
    if (!rc) rc = fn(b->yrd, ctx);
    for (int i = 0; !rc && i < b->ctl.n; i++)
        if (!(rc = fn(b->meas[i], ctx))) rc = fn(b->f[i], ctx);
    for (int q = 0; !rc && q < b->ctl.nq; q++)
        rc = fn(b->phi[q], ctx);
    return rc;
}

typedef struct markctx {
    const cl_model *m;
    unsigned char *need;
} markctx;

static int mark_input(const expr *e, void *ctx)
{
    const markctx *c = ctx;
    mark_signals(c->m, e, c->need);
    return 0;
}

/* Which signals the right-hand side needs: those its plant, exosystem and
 * controller-input expressions use, and what those use in turn. The others
 * are evaluated for the output rows only (cl_signals). */
static cfii_status mark_rhs_signals(cl_model *m)
{
    const scn_scenario *s = m->s;
    unsigned char *need = calloc(s->nsignal + 1, 1);
    if (!need || !(m->sig_rhs = calloc(s->nsignal + 1, 1))) {
        free(need);
        return CFII_ENOMEM;
    }
    for (size_t i = 0; i < m->nx; i++)
        mark_signals(m, m->rate[i], need);
    for (size_t i = 0; i < s->ndist; i++) {
        const cl_dist *d = &m->dists[i];
        mark_signals(m, d->output, need);
        for (int a = 0; a < d->sc->r; a++) {
            if (d->varpi) mark_signals(m, d->varpi[a], need);
            if (d->rates) mark_signals(m, d->rates[a], need);
        }
    }
    markctx mc = {m, need};
    for (size_t j = 0; j < s->nsub; j++)
        each_sub_input(&m->subs[j], mark_input, &mc);
    /* Backwards through the dependency order: what a signal uses comes before it. */
    for (size_t i = s->nsignal; i-- > 0;) {
        size_t u = (size_t)(m->sig_ptr[i] - m->sv);
        m->sig_rhs[i] = need[u];
        if (need[u]) mark_signals(m, m->sig_order[i], need);
    }
    free(need);
    return CFII_OK;
}

/* ---------------------------------------------------- Jacobian pattern */

/* A set of state indices under construction: mark[i] == stamp when i is in. */
typedef struct depset {
    size_t *mark, stamp;
    size_t *idx, n, cap;
} depset;

static int ds_add(depset *d, size_t i)
{
    if (d->mark[i] == d->stamp) return 0;
    if (d->n == d->cap) {
        size_t cap = d->cap ? 2 * d->cap : 64;
        size_t *p = realloc(d->idx, cap * sizeof *p);
        if (!p) return -1;
        d->idx = p, d->cap = cap;
    }
    d->mark[i] = d->stamp;
    d->idx[d->n++] = i;
    return 0;
}

/* A dependency list: the state indices a quantity depends on. */
typedef struct deplist {
    size_t *idx, n;
} deplist;

/* What the closed-loop quantities depend on: the signals (by index in sv)
 * and the disturbance outputs. */
typedef struct depctx {
    cl_model *m;
    deplist *sig, *dist;
} depctx;

static int ds_add_list(depset *d, const deplist *l)
{
    for (size_t a = 0; a < l->n; a++)
        if (ds_add(d, l->idx[a])) return -1;
    return 0;
}

/* Adds the states an expression depends on, through the symbols it uses. */
static int ds_add_expr(depset *d, const depctx *c, const expr *e)
{
    const cl_model *m = c->m;
    for (int k = 0; e && k < expr_nvars(e); k++) {
        unsigned cls = 0;
        const double *ptr = expr_symtab_lookup(m->st, expr_var_name(e, k), &cls);
        int rc = 0;
        if (cls & EXPR_STATE) {
            rc = ds_add(d, (size_t)(ptr - m->xv));
        } else if (cls & EXPR_DSTATE) {
            rc = ds_add(d, m->nx + (size_t)(ptr - m->dsv));
        } else if (cls & EXPR_INPUT) {
            int j = m->input_sub[ptr - m->uv];
            if (j >= 0) rc = ds_add(d, m->subs[j].off + (size_t)m->subs[j].ctl.L.v);
        } else if (cls & EXPR_DIST) {
            rc = ds_add_list(d, &c->dist[ptr - m->dv]);
        } else if (cls & (EXPR_SIGNAL | EXPR_TSIGNAL)) {
            rc = ds_add_list(d, &c->sig[ptr - m->sv]);
        }
        if (rc) return -1;
    }
    return 0;
}

/* ds_add_expr for each_sub_input. */
typedef struct depadd {
    depset *d;
    const depctx *c;
} depadd;

static int add_input(const expr *e, void *ctx)
{
    const depadd *a = ctx;
    return ds_add_expr(a->d, a->c, e);
}

/* Empties the set (returns 0, to chain with the calls that fill it). */
static int ds_reset(depset *d)
{
    d->n = 0;
    d->stamp++;
    return 0;
}

/* Moves the set into a list and empties it. */
static int ds_take(depset *d, deplist *l)
{
    l->n = d->n;
    if (!(l->idx = malloc((d->n + 1) * sizeof *l->idx))) return -1;
    if (d->n) memcpy(l->idx, d->idx, d->n * sizeof *l->idx);
    return ds_reset(d);
}

/* Appends the current set as the next row(s) of a compressed-row pattern. */
typedef struct rows {
    size_t *ptr, *ind, n, nnz, cap;
} rows;

static int rows_push(rows *r, const depset *d, size_t times)
{
    while (r->nnz + d->n * times > r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 1024;
        size_t *p = realloc(r->ind, cap * sizeof *p);
        if (!p) return -1;
        r->ind = p, r->cap = cap;
    }
    for (size_t t = 0; t < times; t++) {
        if (d->n) memcpy(r->ind + r->nnz, d->idx, d->n * sizeof *r->ind);
        r->nnz += d->n;
        r->ptr[++r->n] = r->nnz;
    }
    return 0;
}

/* The structural sparsity of the Jacobian (docs/solver.md): each plant and
 * exosystem row depends on the states its expression uses (through inputs,
 * disturbance outputs and signals); each subsystem's controller rows on the
 * whole subsystem block and on what its reference, measurements, known terms
 * and regressors use, all subsystems together when an inertia matrix couples
 * them. General disturbance outputs that read signals are taken as dense. */
static cfii_status build_pattern(cl_model *m)
{
    const scn_scenario *s = m->s;
    const size_t ny = m->ny;
    cfii_status rc = CFII_ENOMEM;
    depset d = {0};
    rows r = {0};
    depctx c = {m, calloc(s->nsignal + 1, sizeof *c.sig), calloc(s->ndist + 1, sizeof *c.dist)};
    deplist *sub = calloc(s->nsub + 1, sizeof *sub);
    if (!c.sig || !c.dist || !sub || !(d.mark = malloc(ny * sizeof *d.mark)) ||
        !(r.ptr = malloc((ny + 1) * sizeof *r.ptr)))
        goto out;
    for (size_t i = 0; i < ny; i++)
        d.mark[i] = 0;
    d.stamp = 1;
    r.ptr[0] = 0;
    for (size_t i = 0; i < s->ndist; i++) {
        const cl_dist *cd = &m->dists[i];
        int dense = 0;
        if (cd->sc->kind == SCN_DIST_LINEAR) {
            for (int a = 0; a < cd->sc->r; a++)
                if (cd->sc->C[a] != 0 && ds_add(&d, cd->off + (size_t)a)) goto out;
        } else {
            for (int k = 0; k < expr_nvars(cd->output); k++) {
                unsigned cls = 0;
                expr_symtab_lookup(m->st, expr_var_name(cd->output, k), &cls);
                dense |= (cls & (EXPR_SIGNAL | EXPR_TSIGNAL | EXPR_DIST)) != 0;
            }
            for (size_t a = 0; dense && a < ny; a++)
                if (ds_add(&d, a)) goto out;
            if (!dense && ds_add_expr(&d, &c, cd->output)) goto out;
        }
        if (ds_take(&d, &c.dist[i])) goto out;
    }
    for (size_t i = 0; i < s->nsignal; i++) {
        size_t u = (size_t)(m->sig_ptr[i] - m->sv);
        if (ds_add_expr(&d, &c, m->sig_order[i]) || ds_take(&d, &c.sig[u])) goto out;
    }
    /* What each subsystem's controller rows depend on. */
    for (size_t j = 0; j < s->nsub; j++) {
        const cl_subsys *b = &m->subs[j];
        for (int a = 0; a < b->ctl.L.size; a++)
            if (ds_add(&d, b->off + (size_t)a)) goto out;
        depadd da = {&d, &c};
        if (each_sub_input(b, add_input, &da)) goto out;
        if (s->inertia) continue; /* one set for all subsystems */
        if (ds_take(&d, &sub[j])) goto out;
    }
    if (s->inertia && ds_take(&d, &sub[0])) goto out;
    /* The rows. */
    for (size_t i = 0; i < m->nx; i++)
        if (ds_add_expr(&d, &c, m->rate[i]) || rows_push(&r, &d, 1) || ds_reset(&d)) goto out;
    for (size_t i = 0; i < s->ndist; i++) {
        const cl_dist *cd = &m->dists[i];
        const int rr = cd->sc->r;
        for (int a = 0; a < rr; a++) {
            int fail = 0;
            if (cd->sc->kind == SCN_DIST_LINEAR) {
                for (int k = 0; k < rr; k++)
                    if (cd->sc->W[a * rr + k] != 0) fail |= ds_add(&d, cd->off + (size_t)k);
                if (cd->varpi) fail |= ds_add_expr(&d, &c, cd->varpi[a]);
            } else {
                fail |= ds_add_expr(&d, &c, cd->rates[a]);
            }
            if (fail || rows_push(&r, &d, 1) || ds_reset(&d)) goto out;
        }
    }
    for (size_t j = 0; j < s->nsub; j++) {
        const deplist *l = &sub[s->inertia ? 0 : j];
        if (ds_add_list(&d, l) || rows_push(&r, &d, (size_t)m->subs[j].ctl.L.size) || ds_reset(&d))
            goto out;
    }
    if ((rc = sp_from_rows(ny, r.ptr, r.ind, &m->pat))) goto out;
    /* Mark the entries of the actuator rows. */
    rc = CFII_ENOMEM;
    if (!(m->jvsub = calloc(m->pat->nnz + 1, sizeof *m->jvsub))) goto out;
    for (size_t i = 0; i < ny; i++)
        d.mark[i] = 0;
    for (size_t j = 0; j < s->nsub; j++)
        d.mark[cl_v_index(m, j)] = j + 1;
    for (size_t e = 0; e < m->pat->nnz; e++)
        m->jvsub[e] = d.mark[m->pat->rowind[e]];
    rc = CFII_OK;
out:
    for (size_t i = 0; c.sig && i < s->nsignal; i++)
        free(c.sig[i].idx);
    for (size_t i = 0; c.dist && i < s->ndist; i++)
        free(c.dist[i].idx);
    for (size_t j = 0; sub && j < s->nsub; j++)
        free(sub[j].idx);
    free(sub);
    free(c.dist);
    free(c.sig);
    free(r.ind);
    free(r.ptr);
    free(d.idx);
    free(d.mark);
    return rc;
}

static cfii_status check_order(cl_model *m);

cfii_status cl_build(const scn_scenario *s, cl_model **out, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    cl_model *m = calloc(1, sizeof *m);
    if (!m) goto out;
    m->s = s;
    m->nx = s->nstate;
    for (size_t i = 0; i < s->ndist; i++)
        m->nd += (size_t)s->dists[i].r;
    m->xv = calloc(m->nx + 1, sizeof *m->xv);
    m->uv = calloc(s->ninput + 1, sizeof *m->uv);
    m->dv = calloc(s->ndist + 1, sizeof *m->dv);
    m->dsv = calloc(m->nd + 1, sizeof *m->dsv);
    m->rate = calloc(m->nx + 1, sizeof *m->rate);
    m->dists = calloc(s->ndist + 1, sizeof *m->dists);
    m->subs = calloc(s->nsub, sizeof *m->subs);
    m->input_sub = calloc(s->ninput + 1, sizeof *m->input_sub);
    m->jz = calloc(6 * s->nsub, sizeof *m->jz);
    m->cp = calloc(6 * s->nsub, sizeof *m->cp);
    m->sv = calloc(s->nsignal + 1, sizeof *m->sv);
    m->sig_order = calloc(s->nsignal + 1, sizeof *m->sig_order);
    m->sig_ptr = calloc(s->nsignal + 1, sizeof *m->sig_ptr);
    if (!m->xv || !m->uv || !m->dv || !m->dsv || !m->rate || !m->dists || !m->subs ||
        !m->input_sub || !m->jz || !m->cp || !m->sv || !m->sig_order || !m->sig_ptr)
        goto out;
    m->jwb = m->jz + s->nsub;
    m->jdz = m->jwb + s->nsub;
    m->jdwb = m->jdz + s->nsub;
    m->jdch = m->jdwb + s->nsub;
    m->afd_saved = m->jdch + s->nsub;
    if ((rc = expr_symtab_new(&m->st))) goto out;

    /* Names. */
    scn_loc none = {0, 0, 0};
    if ((rc = bind(m, "t", &m->t, EXPR_TIME, none, msg))) goto out;
    for (size_t i = 0; i < s->nparam; i++)
        if ((rc = bind(m, s->params[i].name, (double *)&s->params[i].value, EXPR_PARAM,
                       s->params[i].loc, msg)))
            goto out;
    for (size_t i = 0; i < m->nx; i++)
        if ((rc = bind(m, s->states[i].name, &m->xv[i], EXPR_STATE, s->states[i].loc, msg)))
            goto out;
    for (size_t i = 0; i < s->ninput; i++)
        if ((rc = bind(m, s->inputs[i].name, &m->uv[i], EXPR_INPUT, s->inputs[i].loc, msg)))
            goto out;
    size_t off = m->nx;
    for (size_t i = 0; i < s->ndist; i++) {
        const scn_dist *d = &s->dists[i];
        m->dists[i].sc = d;
        m->dists[i].off = off;
        if ((rc = bind(m, d->name, &m->dv[i], EXPR_DIST, d->loc, msg))) goto out;
        for (int a = 0; d->kind == SCN_DIST_GENERAL && a < d->r; a++)
            if ((rc = bind(m, d->snames[a], &m->dsv[off - m->nx + (size_t)a], EXPR_DSTATE, d->loc,
                           msg)))
                goto out;
        off += (size_t)d->r;
    }

    if ((rc = build_signals(m, msg))) goto out;

    /* Expressions of the plant and exosystems. */
    for (size_t i = 0; i < m->nx; i++)
        if ((rc = compile(m, &s->states[i].rate, EXPR_ALL, &m->rate[i], msg))) goto out;
    for (size_t i = 0; i < s->ndist; i++) {
        const scn_dist *d = &s->dists[i];
        cl_dist *cd = &m->dists[i];
        rc = CFII_ENOMEM;
        if (d->kind == SCN_DIST_LINEAR && d->varpi) {
            if (!(cd->varpi = calloc((size_t)d->r, sizeof *cd->varpi))) goto out;
            for (int a = 0; a < d->r; a++)
                if ((rc = compile(m, &d->varpi[a], EXPR_ALL, &cd->varpi[a], msg))) goto out;
        } else if (d->kind == SCN_DIST_GENERAL) {
            if (!(cd->rates = calloc((size_t)d->r, sizeof *cd->rates))) goto out;
            for (int a = 0; a < d->r; a++)
                if ((rc = compile(m, &d->rates[a], EXPR_ALL, &cd->rates[a], msg))) goto out;
            if ((rc = compile(m, &d->output, EXPR_ALL, &cd->output, msg))) goto out;
        }
    }

    /* Subsystems. */
    for (size_t i = 0; i < s->ninput; i++)
        m->input_sub[i] = -1;
    for (size_t j = 0; j < s->nsub; j++) {
        m->subs[j].off = off;
        m->input_sub[s->subs[j].input] = (int)j;
        if ((rc = build_sub(m, j, msg))) goto out;
        off += (size_t)m->subs[j].ctl.L.size;
    }
    m->ny = off;
    rc = CFII_ENOMEM;
    if (!(m->scratch = calloc(m->ny, sizeof *m->scratch))) goto out;
    if ((rc = build_columns(m))) goto out;
    if ((rc = mark_rhs_signals(m)) || (rc = build_pattern(m))) goto out;
    if ((rc = check_order(m))) goto out;

    /* Names used by expect and output.columns must exist. */
    rc = CFII_ESCENARIO;
    for (size_t i = 0; i < s->nexpect; i++)
        if (cl_column_index(m, s->expects[i].signal) < 0) {
            char where[1200];
            scn_where(s, s->expects[i].loc, where, sizeof where);
            cfii_msgf(msg,
                      "%s: expect: unknown signal '%s' (signals are the CSV columns, e.g. %s.e)",
                      where, s->expects[i].signal, s->subs[0].name);
            goto out;
        }
    *out = m;
    m = NULL;
    rc = CFII_OK;
out:
    cl_free(m);
    return rc;
}

const cfii_warnings *cl_warnings(const cl_model *m)
{
    return &m->warnings;
}

/* Whether expression e uses the name. */
static int uses(const expr *e, const char *name)
{
    for (int i = 0; i < expr_nvars(e); i++)
        if (!strcmp(expr_var_name(e, i), name)) return 1;
    return 0;
}

/* Whether e uses a named signal, through which it may use anything. */
static int uses_signal(const cl_model *m, const expr *e)
{
    for (int i = 0; i < expr_nvars(e); i++) {
        unsigned cls = 0;
        if (expr_symtab_lookup(m->st, expr_var_name(e, i), &cls) &&
            (cls & (EXPR_SIGNAL | EXPR_TSIGNAL)))
            return 1;
    }
    return 0;
}

/* The plant state a channel measures when its expression is that state's
 * name, else -1. */
static long plain_state(const cl_model *m, const expr *meas)
{
    if (expr_nvars(meas) != 1 || strcmp(expr_source(meas), expr_var_name(meas, 0))) return -1;
    for (size_t k = 0; k < m->nx; k++)
        if (!strcmp(m->s->states[k].name, expr_source(meas))) return (long)k;
    return -1;
}

/* The strict-feedback order (docs/model.md section 1): channel i's rate
 * contains channel i+1's state, the last channel's the subsystem's input.
 * A channel list in another order is accepted by everything else and
 * controls badly: a warning at the channel. Channels that measure an
 * expression, or rates that use a signal, are not judged. */
static cfii_status check_order(cl_model *m)
{
    const scn_scenario *s = m->s;
    for (size_t j = 0; j < s->nsub; j++) {
        const cl_subsys *b = &m->subs[j];
        const scn_subsystem *sc = b->sc;
        for (int i = 0; i < b->ctl.n; i++) {
            long k = plain_state(m, b->meas[i]);
            if (k < 0 || uses_signal(m, m->rate[k])) continue;
            const char *want = NULL;
            long next = i + 1 < b->ctl.n ? plain_state(m, b->meas[i + 1]) : -1;
            if (i + 1 < b->ctl.n && next >= 0)
                want = s->states[next].name;
            else if (i + 1 == b->ctl.n)
                want = s->inputs[sc->input].name;
            if (!want || uses(m->rate[k], want)) continue;
            /* At the --set that named a channel's state, if one did. */
            scn_loc at = sc->ch[i].loc;
            if (sc->ch[i].state.loc.set)
                at = sc->ch[i].state.loc;
            else if (i + 1 < b->ctl.n && sc->ch[i + 1].state.loc.set)
                at = sc->ch[i + 1].state.loc;
            char where[1200];
            scn_where(s, at, where, sizeof where);
            cfii_status rc = cfii_warn(
                &m->warnings,
                "%s: warning: subsystem '%s', channel %d: the rate of %s does not use %s, %s: the "
                "controller assumes the strict-feedback order, each channel's rate driven by the "
                "next channel's state and the last one's by the input (docs/model.md section 1)",
                where, sc->name, i + 1, s->states[k].name, want,
                i + 1 < b->ctl.n ? "the state of the next channel" : "the subsystem's input");
            if (rc) return rc;
        }
    }
    return CFII_OK;
}

/* An input of subsystem b's controller that is not finite at the start
 * (a reference 1/t at t = 0, a regressor 1/x at x = 0) gives the initial
 * filter states their non-finite values: named by its place in the file. */
static cfii_status check_inputs(const cl_model *m, const cl_subsys *b, cfii_msg *msg)
{
    const scn_subsystem *sc = b->sc;
    const scn_expr *bad = NULL;
    char what[96] = "";
    double v = 0;
    if (!isfinite(b->yrv)) {
        bad = &sc->yr, v = b->yrv;
        snprintf(what, sizeof what, "yr");
    } else if (!isfinite(b->yrdv)) {
        bad = &sc->yr_dot, v = b->yrdv;
        snprintf(what, sizeof what, "yr_dot");
    }
    for (int i = 0; !bad && i < b->ctl.n; i++) {
        const scn_channel *ch = &sc->ch[i];
        if (!isfinite(b->x[i])) {
            bad = &ch->state, v = b->x[i];
            snprintf(what, sizeof what, "channels[%d].state", i);
        } else if (!isfinite(b->fv[i])) {
            bad = &ch->f, v = b->fv[i];
            snprintf(what, sizeof what, "channels[%d].f", i);
        }
        for (int k = 0; !bad && k < ch->q; k++)
            if (!isfinite(b->phiv[b->ctl.qoff[i] + k])) {
                bad = &ch->phi[k], v = b->phiv[b->ctl.qoff[i] + k];
                snprintf(what, sizeof what, "channels[%d].phi[%d]", i, k);
            }
    }
    if (!bad) return CFII_OK;
    char where[1200];
    scn_where(m->s, bad->loc, where, sizeof where);
    cfii_msgf(msg,
              "%s: subsystem %s: %s = '%s' is %s at the start (t = %g), so the controller's "
              "initial state is not finite",
              where, sc->name, what, bad->src,
              isnan(v) ? "nan"
              : v > 0  ? "inf"
                       : "-inf",
              m->s->t0);
    return CFII_ESCENARIO;
}

cfii_status cl_initial(cl_model *m, double *y0, cfii_msg *msg)
{
    const scn_scenario *s = m->s;
    memset(y0, 0, sizeof(double) * m->ny);
    for (size_t i = 0; i < m->nx; i++)
        y0[i] = s->states[i].init;
    for (size_t i = 0; i < s->ndist; i++)
        memcpy(y0 + m->dists[i].off, s->dists[i].init, sizeof(double) * (size_t)s->dists[i].r);
    eval_env(m, s->t0, y0); /* v = 0 */
    for (size_t j = 0; j < s->nsub; j++) {
        cl_subsys *b = &m->subs[j];
        ctl_in in;
        eval_sub_inputs(b, &in);
        cfii_status rc = check_inputs(m, b, msg);
        if (rc) return rc;
        ctl_initial(&b->ctl, &in, b->thhat0, b->etahf0, b->sc->chihat0, y0 + b->off);
    }
    if (check_finite(m, s->t0, y0, 0)) {
        char buf[512];
        cl_bad(m, buf, sizeof buf);
        cfii_msgf(msg, "the initial state is not finite: %s", buf);
        return CFII_ESCENARIO;
    }
    return CFII_OK;
}

void cl_free(cl_model *m)
{
    if (!m) return;
    const scn_scenario *s = m->s;
    cfii_warnings_clear(&m->warnings);
    for (size_t c = 0; c < m->ncol; c++)
        free(m->cols[c].name);
    free(m->cols);
    free(m->scratch);
    for (size_t j = 0; m->subs && j < s->nsub; j++) {
        cl_subsys *b = &m->subs[j];
        expr_free(b->yr);
        expr_free(b->yrd);
        for (int i = 0; b->meas && i < b->ctl.n; i++)
            expr_free(b->meas[i]);
        for (int i = 0; b->f && i < b->ctl.n; i++)
            expr_free(b->f[i]);
        for (int k = 0; b->phi && k < b->ctl.nq; k++)
            expr_free(b->phi[k]);
        free(b->meas);
        free(b->f);
        free(b->phi);
        free(b->x);
        free(b->fv);
        free(b->phiv);
        free(b->thhat0);
        free(b->etahf0);
        ctl_work_clear(&b->work);
        ctl_sub_clear(&b->ctl);
    }
    free(m->subs);
    for (size_t i = 0; m->dists && i < s->ndist; i++) {
        cl_dist *d = &m->dists[i];
        for (int a = 0; a < s->dists[i].r; a++) {
            if (d->varpi) expr_free(d->varpi[a]);
            if (d->rates) expr_free(d->rates[a]);
        }
        free(d->varpi);
        free(d->rates);
        expr_free(d->output);
    }
    free(m->dists);
    for (size_t i = 0; m->rate && i < m->nx; i++)
        expr_free(m->rate[i]);
    free(m->rate);
    for (size_t i = 0; m->sig_order && i < s->nsignal; i++)
        expr_free(m->sig_order[i]);
    free(m->sig_order);
    free(m->sig_ptr);
    free(m->sig_rhs);
    free(m->sv);
    free(m->cp);
    free(m->input_sub);
    free(m->jz);
    free(m->jvsub);
    sp_free(m->pat);
    free(m->xv);
    free(m->uv);
    free(m->dv);
    free(m->dsv);
    expr_symtab_free(m->st);
    free(m);
}
