/*
 * controller.c: one subsystem of the closed loop, docs/model.md:
 *   section 1: g and chi of the smooth saturation model (4);
 *   section 2: the state layout (v, chihat, xi, zf, af, phif, thhat, etahf);
 *   section 3: steps 1-6 of the right-hand side, in that order: errors (7),
 *     command filters (6), the per-channel I&I law (14)/(30), observer
 *     (15)/(31), filtered virtual control (13)/(29) and its rate (23)/(37),
 *     the inverse filter and virtual controls (24)/(36), the auxiliary system
 *     (8) and the bounding last step (39) with the actuator filter (5);
 *   section 4: the Lyapunov adaptation and the Nussbaum last step;
 *   section 5: initial conditions;
 *   section 6: the right-hand side split in four phases, so that the closed
 *     loop can couple the last channels of all subsystems through the
 *     input-inertia matrix M between them (ctl_rhs runs them with M = I);
 *   and, for the integrator's actuator-row solves, v' of (5) along v with the
 *   rest held and its slope in v (ctl_vrate_row), where the bounding law
 *   (39) has its sliding layer along v (ctl_row_layer), and the parts of
 *   z_{n+1} (7) and wbar (39) that do not depend on v from given values
 *   (ctl_rows_rest).
 */
#include "cfii/controller.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double ctl_g(double uM, double v, double *chi)
{
    double th = tanh(v / uM);
    if (chi) *chi = 1.0 - th * th;
    return uM * th;
}

cfii_status ctl_sub_init(ctl_sub *s, int n, ctl_channel *ch, double *c, double eps)
{
    memset(s, 0, sizeof *s);
    s->n = n;
    s->ch = ch;
    s->c = c;
    s->qoff = calloc((size_t)n, sizeof *s->qoff);
    s->roff = calloc((size_t)n, sizeof *s->roff);
    s->epsp = calloc((size_t)n + 2, sizeof *s->epsp);
    if (!s->qoff || !s->roff || !s->epsp) return CFII_ENOMEM;
    s->epsp[0] = 1;
    for (int i = 1; i <= n + 1; i++)
        s->epsp[i] = s->epsp[i - 1] * eps;
    for (int i = 0; i < n; i++) {
        s->qoff[i] = s->nq;
        s->roff[i] = s->nr;
        s->nq += ch[i].q;
        s->nr += ch[i].r;
    }
    ctl_layout *L = &s->L;
    L->v = 0;
    L->chihat = 1;
    L->xi = 2;
    L->zf = L->xi + n + 1;
    L->af = L->zf + n + 1;
    L->phif = L->af + n;
    L->thhat = L->phif + s->nq;
    L->etahf = L->thhat + s->nq;
    L->size = L->etahf + s->nr;
    return CFII_OK;
}

void ctl_sub_clear(ctl_sub *s)
{
    if (!s) return;
    for (int i = 0; s->ch && i < s->n; i++) {
        free(s->ch[i].W);
        free(s->ch[i].C);
        free(s->ch[i].Gamma);
    }
    free(s->ch);
    free(s->c);
    free(s->qoff);
    free(s->roff);
    free(s->epsp);
    memset(s, 0, sizeof *s);
}

cfii_status ctl_work_new(const ctl_sub *s, ctl_work *w)
{
    int n = s->n, rmax = 1;
    for (int i = 0; i < n; i++)
        if (s->ch[i].r > rmax) rmax = s->ch[i].r;
    memset(w, 0, sizeof *w);
    /* One block for all arrays. */
    size_t total = (size_t)(2 * (n + 1) + 3 * s->nq + 3 * n + rmax);
    double *b = calloc(total ? total : 1, sizeof *b);
    if (!b) return CFII_ENOMEM;
    w->z = b;
    w->zfd = w->z + n + 1;
    w->phifd = w->zfd + n + 1;
    w->est = w->phifd + s->nq;
    w->estd = w->est + s->nq;
    w->dhat = w->estd + s->nq;
    w->alpha = w->dhat + n;
    w->afd = w->alpha + n;
    w->eta = w->afd + n;
    return CFII_OK;
}

void ctl_work_clear(ctl_work *w)
{
    if (!w) return;
    free(w->z);
    memset(w, 0, sizeof *w);
}

void ctl_initial(const ctl_sub *s, const ctl_in *in, const double *thhat0, const double *etahf0,
                 double chihat0, double *y)
{
    const ctl_layout *L = &s->L;
    int n = s->n;
    memset(y, 0, sizeof(double) * (size_t)L->size);
    y[L->chihat] = chihat0;
    /* zf(0) = z(0) with af = 0, xi = 0 and v = 0 (g(0) = 0). */
    y[L->zf] = in->x[0] - in->yr;
    for (int i = 1; i < n; i++)
        y[L->zf + i] = in->x[i];
    y[L->zf + n] = 0;
    for (int k = 0; k < s->nq; k++) {
        y[L->phif + k] = in->phi[k];
        y[L->thhat + k] = thhat0 ? thhat0[k] : 0;
    }
    for (int k = 0; k < s->nr; k++)
        y[L->etahf + k] = etahf0 ? etahf0[k] : 0;
}

/* The gain of wbar z in chihat': psi in (39), gamma_N in the Nussbaum law. */
static double chihat_gain(const ctl_sub *s)
{
    return s->last_step == CTL_NUSSBAUM ? s->gamma_N : s->psi;
}

/* The coefficient of chihat in chihat': -psi Psi in (39), 0 in the Nussbaum law. */
static double chihat_decay(const ctl_sub *s)
{
    return s->last_step == CTL_NUSSBAUM ? 0 : -(s->psi * s->Psi);
}

/* chihat' = a + b chihat from z = z_{n+1} and wbar: (39), or X' of the
 * Nussbaum law (section 4). */
static void chihat_rate(const ctl_sub *s, double z, double wbar, double *a, double *b)
{
    *a = chihat_gain(s) * wbar * z;
    *b = chihat_decay(s);
}

/* wbar of the last step from z = z_{n+1}, chi = g'(v) and v, with the part
 * that does not depend on v (w->wbar_rest). */
static double last_wbar(const ctl_sub *s, const ctl_work *w, double z, double chi, double v)
{
    return s->k_last * z - chi * s->h * v + w->wbar_rest;
}

/* w of the last step from z = z_{n+1}, wbar and the chihat slot. */
static double last_w(const ctl_sub *s, double z, double wbar, double chihat)
{
    if (s->last_step == CTL_NUSSBAUM) return chihat * chihat * cos(chihat) * wbar;
    double a = chihat * wbar, az = a * z;
    return -a * az / sqrt(az * az + s->vartheta * s->vartheta);
}

/* The part of z_{n+1} that does not depend on v (7). */
static double z_rest_at(const ctl_sub *s, const double *y)
{
    return -y[s->L.af + s->n - 1] - y[s->L.xi + s->n];
}

/* The part of wbar that does not depend on v (39), from af_n' = afd_n. */
static double wbar_rest_at(const ctl_sub *s, const double *y, double afd_n)
{
    return -afd_n + s->epsp[s->n + 1] * s->c[s->n] * y[s->L.xi];
}

void ctl_rows_rest(const ctl_sub *s, ctl_work *w, const double *y, double afd_n)
{
    w->z_rest = z_rest_at(s, y);
    w->wbar_rest = wbar_rest_at(s, y, afd_n);
}

void ctl_rhs_errors(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y)
{
    const ctl_layout *L = &s->L;
    const int n = s->n;
    const double *xi = y + L->xi, *zf = y + L->zf, *af = y + L->af, *phif = y + L->phif;
    /* 1-2. saturation model and errors (7). */
    w->g = ctl_g(s->uM, y[L->v], &w->chi);
    w->z[0] = in->x[0] - in->yr - xi[0];
    for (int i = 1; i < n; i++)
        w->z[i] = in->x[i] - af[i - 1] - xi[i];
    w->z_rest = z_rest_at(s, y);
    w->z[n] = w->g + w->z_rest;
    /* 3. command filters (6). */
    for (int i = 0; i <= n; i++)
        w->zfd[i] = (w->z[i] - zf[i]) / s->tau;
    for (int k = 0; k < s->nq; k++)
        w->phifd[k] = (in->phi[k] - phif[k]) / s->tau;
}

void ctl_rhs_steps(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot,
                   double p, double pd)
{
    const ctl_layout *L = &s->L;
    const int n = s->n;
    const double *xi = y + L->xi, *zf = y + L->zf, *af = y + L->af;
    const double *phif = y + L->phif, *thhat = y + L->thhat, *etahf = y + L->etahf;
    const double *zfd = w->zfd;
    double *thd = ydot + L->thhat, *ethd = ydot + L->etahf;
    /* 4. steps 1..n; the estimator and observer of step n use p = (M zf_n)_j
     * and its rate (section 6; zf_n itself without an inertia matrix). */
    for (int i = 0; i < n; i++) {
        const ctl_channel *c = &s->ch[i];
        const int qo = s->qoff[i], ro = s->roff[i];
        const double zprev = i ? zf[i - 1] : 0, zdprev = i ? zfd[i - 1] : 0;
        const double S = -zprev - c->k * zf[i] + zf[i + 1];
        const double q = i == n - 1 ? p : zf[i], qd = i == n - 1 ? pd : zfd[i];
        double estphi = 0, rate = 0; /* est . phif and (d/dt est) . phif + est . phif' */
        for (int k = 0; k < c->q; k++) {
            const double pf = phif[qo + k], pfd = w->phifd[qo + k];
            double est, estd;
            if (s->adaptation == CTL_II) {
                const double beta = c->gamma * pf * q;
                est = thhat[qo + k] + beta;
                thd[qo + k] = -c->gamma * pf * S - c->gamma * pfd * q - c->gamma * c->sigma * est;
                estd = thd[qo + k] + c->gamma * (pfd * q + pf * qd);
            } else {
                est = thhat[qo + k];
                thd[qo + k] = c->gamma * pf * zf[i] - c->gamma * c->sigma * est;
                estd = thd[qo + k];
            }
            w->est[qo + k] = est;
            w->estd[qo + k] = estd;
            estphi += est * pf;
            rate += estd * pf + est * pfd;
        }
        double dhat = 0, dhatd = 0;
        if (c->r) {
            const int r = c->r;
            for (int a = 0; a < r; a++)
                w->eta[a] = etahf[ro + a] + c->Gamma[a] * q;
            for (int a = 0; a < r; a++) {
                double acc = 0;
                for (int b = 0; b < r; b++)
                    acc += c->W[a * r + b] * w->eta[b];
                ethd[ro + a] = acc - c->Gamma[a] * S;
                dhat += c->C[a] * w->eta[a];
                dhatd += c->C[a] * (ethd[ro + a] + c->Gamma[a] * qd);
            }
        }
        w->dhat[i] = dhat;
        const double abf = -zprev - c->k * zf[i] - estphi - dhat;
        const double abfd = -zdprev - c->k * zfd[i] - rate - dhatd;
        const double abar = s->tau * abfd + abf;
        const double prev_rate = i ? w->afd[i - 1] : in->yr_dot;
        const double ex = s->epsp[i + 1] * s->c[i] * xi[0];
        if (i == n - 1) { /* recovered in ctl_rhs_last, where M may enter */
            w->abar_n = abar;
            w->ex_n = ex;
            w->a_prev = prev_rate;
            break;
        }
        w->alpha[i] = abar - ex - in->f[i] + prev_rate;
        w->afd[i] = (w->alpha[i] - af[i]) / s->tau_a;
    }
}

void ctl_rhs_last(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot,
                  double mex, double ma)
{
    const ctl_layout *L = &s->L;
    const int n = s->n;
    const double *xi = y + L->xi, *af = y + L->af;
    double *xid = ydot + L->xi;
    const double v = y[L->v], chihat = y[L->chihat];
    /* Virtual control n (24)/(36), or its vector form of section 6. */
    w->alpha[n - 1] = w->abar_n - mex - in->f[n - 1] + ma;
    w->afd[n - 1] = (w->alpha[n - 1] - af[n - 1]) / s->tau_a;
    /* 5. auxiliary system (8); xi_n is finished by ctl_rhs_finish. */
    for (int i = 0; i < n - 1; i++)
        xid[i] = -s->epsp[i + 1] * s->c[i] * xi[0] + ((xi[i + 1] + af[i]) - w->alpha[i]);
    w->r_n = (xi[n] + af[n - 1]) - w->alpha[n - 1];
    xid[n] = -s->epsp[n + 1] * s->c[n] * xi[0];

    /* 6. last step (39) or Nussbaum, and the actuator filter (5). */
    const double z = w->z[n];
    w->wbar_rest = wbar_rest_at(s, y, w->afd[n - 1]);
    w->wbar = last_wbar(s, w, z, w->chi, v);
    w->w = last_w(s, z, w->wbar, chihat);
    double ca, cb;
    chihat_rate(s, z, w->wbar, &ca, &cb);
    ydot[L->chihat] = ca + cb * chihat;
    ydot[L->v] = -s->h * v + w->w;

    memcpy(ydot + L->zf, w->zfd, sizeof(double) * (size_t)(n + 1));
    memcpy(ydot + L->af, w->afd, sizeof(double) * (size_t)n);
    memcpy(ydot + L->phif, w->phifd, sizeof(double) * (size_t)s->nq);
}

void ctl_rhs_finish(const ctl_sub *s, const ctl_work *w, double *ydot, double q)
{
    ydot[s->L.xi + s->n - 1] = -w->ex_n + q;
}

void ctl_rhs(const ctl_sub *s, ctl_work *w, const ctl_in *in, const double *y, double *ydot)
{
    ctl_rhs_errors(s, w, in, y);
    ctl_rhs_steps(s, w, in, y, ydot, y[s->L.zf + s->n - 1], w->zfd[s->n - 1]);
    ctl_rhs_last(s, w, in, y, ydot, w->ex_n, w->a_prev);
    ctl_rhs_finish(s, w, ydot, w->r_n);
}

/* The partials of w at z = z_{n+1}, wbar and chihat. */
static void dw_at(const ctl_sub *s, double z, double wbar, double chihat, double *dz, double *dwbar,
                  double *dchihat)
{
    if (s->last_step == CTL_NUSSBAUM) {
        const double X = chihat;
        *dz = 0;
        *dwbar = X * X * cos(X);
        *dchihat = (2 * X * cos(X) - X * X * sin(X)) * wbar;
        return;
    }
    const double a = chihat * wbar, th2 = s->vartheta * s->vartheta;
    const double q = a * a * z * z, sq = sqrt(q + th2), s3 = sq * sq * sq;
    const double da = -a * z * (q + 2 * th2) / s3;
    *dz = -a * a * th2 / s3;
    *dwbar = da * chihat;
    *dchihat = da * wbar;
}

void ctl_dw(const ctl_sub *s, const ctl_work *w, double chihat, double *dz, double *dwbar,
            double *dchihat)
{
    dw_at(s, w->z[s->n], w->wbar, chihat, dz, dwbar, dchihat);
}

/* z_{n+1} at v, wbar into *wbar and g'(v) into *chi, the rest held at the
 * last evaluation. */
static double last_terms(const ctl_sub *s, const ctl_work *w, double v, double *wbar, double *chi)
{
    double z = ctl_g(s->uM, v, chi) + w->z_rest;
    *wbar = last_wbar(s, w, z, *chi, v);
    return z;
}

/* chihat from its own row of the BDF system, ach + (chihat - chp) - gamma
 * chihat' = 0, which is affine in chihat, at z = z_{n+1} and wbar. */
static double row_chihat(const ctl_sub *s, double z, double wbar, double gamma, double ach,
                         double chp)
{
    double a, b;
    chihat_rate(s, z, wbar, &a, &b);
    return chp + (gamma * (a + b * chp) - ach) / (1 - gamma * b);
}

double ctl_vrate_row(const ctl_sub *s, const ctl_work *w, double v, double gamma, double ach,
                     double chp, double *chihat, double *slope)
{
    double wbar, chi, z = last_terms(s, w, v, &wbar, &chi);
    *chihat = row_chihat(s, z, wbar, gamma, ach, chp);
    if (slope) {
        /* Along v: z' = chi = g'(v); chi' = -2 tanh(v/uM) chi / uM, with
         * tanh(v/uM) = (z - z_rest) / uM; wbar' from last_wbar; and chihat'
         * from its row, in which chihat' = (psi or gamma_N) wbar z + b chihat. */
        double wz, wwb, wch;
        const double dchi = -2 * (z - w->z_rest) * chi / (s->uM * s->uM);
        const double dwbar = s->k_last * chi - s->h * (chi + v * dchi);
        const double dch =
            gamma * chihat_gain(s) * (dwbar * z + wbar * chi) / (1 - gamma * chihat_decay(s));
        dw_at(s, z, wbar, *chihat, &wz, &wwb, &wch);
        *slope = -s->h + wz * chi + wwb * dwbar + wch * dch;
    }
    return -s->h * v + last_w(s, z, wbar, *chihat);
}

int ctl_row_layer(const ctl_sub *s, const ctl_work *w, double gamma, double ach, double chp,
                  double vlo, double vhi, double *v, double *dv)
{
    if (s->last_step == CTL_NUSSBAUM || !(fabs(w->z_rest) < s->uM)) return 0;
    const double r = -w->z_rest / s->uM, vk = s->uM * atanh(r);
    if (!(vk > vlo && vk < vhi)) return 0;
    const double chi = 1 - r * r; /* g'(vk), as tanh(vk / uM) = r */
    const double wbar = last_wbar(s, w, 0, chi, vk);
    const double chihat = row_chihat(s, 0, wbar, gamma, ach, chp);
    const double slope = fabs(chihat * wbar) * chi; /* of chihat wbar z_{n+1} in v */
    if (!(slope > 0)) return 0;
    *v = vk;
    *dv = s->vartheta / slope;
    return 1;
}

double ctl_vrate(const ctl_sub *s, const ctl_work *w, double v, double chihat)
{
    double wbar, chi, z = last_terms(s, w, v, &wbar, &chi);
    return -s->h * v + last_w(s, z, wbar, chihat);
}
