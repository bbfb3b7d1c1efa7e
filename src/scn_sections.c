/*
 * scn_sections.c: the readers of a scenario's sections (parameters, plant,
 * disturbances, signals, controller, time, solver, output, expect, sweep),
 * from the libyaml document into the structs of scenario.h, and their
 * validation.
 *
 * Every mapping is checked for unknown and duplicated keys, every value for
 * its type (the typed readers of scn_yaml.c) and range, and every dimension
 * against the others (observer W, C, Gamma, initial states; regressors
 * against initial estimates). Numbers may be written as expressions of the
 * parameters. The Hurwitz conditions of docs/model.md sections 1 and 3
 * (c_1..c_{n+1} in the sense of the paper's (48), and W - Gamma C of each
 * observer) are checked and reported as warnings.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/expr.h"
#include "cfii/linalg.h"

#include "scn_internal.h"

/* Built-in gain defaults: the values of the paper's Example 1. */
#define DEF_K 5.0
#define DEF_C 5.0
#define DEF_EPS 1.5
#define DEF_GAMMA 2.0
#define DEF_SIGMA 0.01
#define DEF_H 5.0
#define DEF_PSI 1e-4
#define DEF_PSIBIG 0.01
#define DEF_VARTHETA 0.01

/* solver.linear_solver's names, in scn_linsol's order. */
static const char *const linsols[] = {"auto", "dense", "klu", "lapack", NULL};
static const char *const vscales[] = {"limit", "state", NULL};
/* A boolean's names, false first. */
static const char *const tf[] = {"false", "true", NULL};

const char *scn_linsol_name(scn_linsol ls)
{
    return linsols[ls];
}

const char *scn_vscale_name(scn_vscale v)
{
    return vscales[v];
}

/* The range checks of a number read: positive, not negative. */
static cfii_status check_pos(rd *r, yaml_node_t *n, const char *what, double v)
{
    if (!(v > 0)) return scn_err(r, n, "%s must be positive (got %g)", what, v);
    return CFII_OK;
}

static cfii_status check_nonneg(rd *r, yaml_node_t *n, const char *what, double v)
{
    if (!(v >= 0)) return scn_err(r, n, "%s must not be negative (got %g)", what, v);
    return CFII_OK;
}

/* ------------------------------------------------------------- sections */

cfii_status scn_read_parameters(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = scn_check_named_map(r, n, "parameters");
    if (rc) return rc;
    size_t m = scn_map_len(n);
    if (!m) return CFII_OK;
    s->params = calloc(m, sizeof *s->params);
    if (!s->params) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value);
        scn_param *sp = &s->params[i];
        if (!(sp->name = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        s->nparam = i + 1;
        sp->loc = scn_loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "parameter '%s'", sp->name);
        if (scn_is_null(v)) return scn_err(r, k, "%s has no value", w);
        if ((rc = scn_get_num(r, v, w, &sp->value))) return rc;
        cfii_msg m2;
        rc = expr_symtab_add(r->pst, sp->name, &sp->value, EXPR_PARAM, &m2);
        if (rc == CFII_ESCENARIO) return scn_err(r, k, "%s", m2.text);
        if (rc) return rc;
    }
    return CFII_OK;
}

static cfii_status read_state_map(rd *r, yaml_node_t *n, const char *what, size_t *count,
                                  scn_state **out)
{
    static const char *const keys[] = {"init", "rate", NULL};
    cfii_status rc = scn_check_named_map(r, n, what);
    if (rc) return rc;
    size_t m = scn_map_len(n);
    if (!m) return scn_err(r, n, "%s must name at least one state", what);
    scn_state *st = calloc(m, sizeof *st);
    if (!st) return CFII_ENOMEM;
    *out = st;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value), *vals[2];
        if (!(st[i].name = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        *count = i + 1;
        st[i].loc = scn_loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "state '%s'", st[i].name);
        if (scn_is_null(v)) return scn_err(r, k, "%s needs init and rate", w);
        if ((rc = scn_get_map(r, v, w, keys, vals))) return rc;
        if (vals[0] && (rc = scn_get_num(r, vals[0], "init", &st[i].init))) return rc;
        if (!vals[1]) return scn_err(r, v, "%s: missing required key 'rate'", w);
        if ((rc = scn_get_expr(r, vals[1], "rate", &st[i].rate))) return rc;
    }
    return CFII_OK;
}

cfii_status scn_read_plant(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"states", "inputs", NULL};
    static const char *const ikeys[] = {"limit", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[2];
    cfii_status rc = scn_get_map(r, n, "plant", keys, vals);
    if (rc) return rc;
    if (!vals[0]) return scn_err(r, n, "plant: missing required key 'states'");
    if (!vals[1]) return scn_err(r, n, "plant: missing required key 'inputs'");
    if ((rc = read_state_map(r, vals[0], "plant.states", &s->nstate, &s->states))) return rc;
    yaml_node_t *in = vals[1];
    if ((rc = scn_check_named_map(r, in, "plant.inputs"))) return rc;
    size_t m = scn_map_len(in);
    if (!m) return scn_err(r, in, "plant.inputs must name at least one input");
    if (!(s->inputs = calloc(m, sizeof *s->inputs))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &in->data.mapping.pairs.start[i];
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value), *iv[1];
        scn_input *u = &s->inputs[i];
        if (!(u->name = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        s->ninput = i + 1;
        u->loc = scn_loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "input '%s'", u->name);
        if (scn_is_null(v)) return scn_err(r, k, "%s needs a limit", w);
        if ((rc = scn_get_map(r, v, w, ikeys, iv))) return rc;
        if (!iv[0]) return scn_err(r, v, "%s: missing required key 'limit' (the saturation uM)", w);
        if ((rc = scn_get_num(r, iv[0], "limit", &u->limit))) return rc;
        if ((rc = check_pos(r, iv[0], "limit (uM)", u->limit))) return rc;
    }
    return CFII_OK;
}

static cfii_status read_dist(rd *r, yaml_node_t *k, yaml_node_t *v, scn_dist *d)
{
    static const char *const lkeys[] = {"W", "C", "init", "varpi", NULL};
    static const char *const gkeys[] = {"states", "output", NULL};
    cfii_status rc;
    char w[256];
    snprintf(w, sizeof w, "disturbance '%s'", d->name);
    if (scn_is_null(v) || v->type != YAML_MAPPING_NODE)
        return scn_err(r, scn_is_null(v) ? k : v,
                       "%s must be a mapping (linear: W, C, init, varpi; "
                       "general: states, output)",
                       w);
    int linear = 0, general = 0;
    for (yaml_node_pair_t *p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        const char *key = scn_scalar(scn_node_at(r, p->key));
        linear |= !strcmp(key, "W");
        general |= !strcmp(key, "states");
    }
    if (linear == general)
        return scn_err(r, v, "%s: give either W (a linear exosystem) or states (a general one)", w);
    if (linear) {
        yaml_node_t *vals[4];
        d->kind = SCN_DIST_LINEAR;
        if ((rc = scn_get_map(r, v, w, lkeys, vals))) return rc;
        if ((rc = scn_get_square(r, vals[0], "W", &d->r, &d->W))) return rc;
        if (!vals[1]) return scn_err(r, v, "%s: missing required key 'C'", w);
        int len;
        if ((rc = scn_get_numlist(r, vals[1], "C", &len, &d->C))) return rc;
        if (len != d->r)
            return scn_err(r, vals[1], "C has %d entries, but W is %dx%d", len, d->r, d->r);
        if (vals[2]) {
            if ((rc = scn_get_numlist(r, vals[2], "init", &len, &d->init))) return rc;
            if (len != d->r)
                return scn_err(r, vals[2], "init has %d entries, but W is %dx%d", len, d->r, d->r);
        } else if (!(d->init = calloc((size_t)d->r, sizeof *d->init))) {
            return CFII_ENOMEM;
        }
        if (vals[3]) {
            /* Kept only at the right length: dist_free frees r entries. */
            scn_expr *varpi = NULL;
            if ((rc = scn_get_exprlist(r, vals[3], "varpi", &len, &varpi))) return rc;
            if (len != d->r) {
                scn_exprs_free(varpi, (size_t)len);
                return scn_err(r, vals[3], "varpi has %d entries, but W is %dx%d", len, d->r, d->r);
            }
            d->varpi = varpi;
        }
        return CFII_OK;
    }
    yaml_node_t *vals[2];
    d->kind = SCN_DIST_GENERAL;
    if ((rc = scn_get_map(r, v, w, gkeys, vals))) return rc;
    scn_state *st = NULL;
    size_t m = 0;
    rc = read_state_map(r, vals[0], "states", &m, &st);
    d->r = (int)m;
    if (m) {
        d->snames = calloc(m, sizeof *d->snames);
        d->rates = calloc(m, sizeof *d->rates);
        d->init = calloc(m, sizeof *d->init);
        if (!d->snames || !d->rates || !d->init) rc = rc ? rc : CFII_ENOMEM;
    }
    for (size_t i = 0; i < m; i++) {
        if (d->snames) {
            d->snames[i] = st[i].name;
            d->rates[i] = st[i].rate;
            d->init[i] = st[i].init;
        } else {
            free(st[i].name);
            free(st[i].rate.src);
        }
    }
    free(st);
    if (rc) return rc;
    if (!vals[1]) return scn_err(r, v, "%s: missing required key 'output' (an expression)", w);
    return scn_get_expr(r, vals[1], "output", &d->output);
}

cfii_status scn_read_disturbances(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = scn_check_named_map(r, n, "disturbances");
    if (rc) return rc;
    size_t m = scn_map_len(n);
    if (!m) return CFII_OK;
    if (!(s->dists = calloc(m, sizeof *s->dists))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = scn_node_at(r, p->key);
        scn_dist *d = &s->dists[i];
        if (!(d->name = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        s->ndist = i + 1;
        d->loc = scn_loc_of(r, k);
        if ((rc = read_dist(r, k, scn_node_at(r, p->value), d))) return rc;
    }
    return CFII_OK;
}

cfii_status scn_read_signals(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = scn_check_named_map(r, n, "signals");
    if (rc) return rc;
    size_t m = scn_map_len(n);
    if (!m) return CFII_OK;
    if (!(s->signals = calloc(m, sizeof *s->signals))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value);
        scn_signal *g = &s->signals[i];
        if (!(g->name = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        s->nsignal = i + 1;
        g->loc = scn_loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "signal '%.200s'", g->name);
        if (scn_is_null(v)) return scn_err(r, k, "%s has no expression", w);
        if ((rc = scn_get_expr(r, v, w, &g->expr))) return rc;
    }
    return CFII_OK;
}

/* controller.inertia: the m x m input-inertia matrix of docs/model.md section 6. */
static cfii_status read_inertia(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    int dim = 0;
    cfii_status rc = scn_get_square(r, n, "controller.inertia", &dim, &s->inertia);
    if (rc) return rc;
    if ((size_t)dim != s->nsub)
        return scn_err(r, n, "controller.inertia is %dx%d, but there are %zu subsystems", dim, dim,
                       s->nsub);
    double mx = 0;
    for (int i = 0; i < dim * dim; i++)
        mx = fmax(mx, fabs(s->inertia[i]));
    for (int i = 0; i < dim; i++)
        for (int j = 0; j < i; j++)
            if (fabs(s->inertia[i * dim + j] - s->inertia[j * dim + i]) > 1e-12 * mx)
                return scn_err(
                    r, n, "controller.inertia must be symmetric: M[%d][%d] = %g but M[%d][%d] = %g",
                    i + 1, j + 1, s->inertia[i * dim + j], j + 1, i + 1, s->inertia[j * dim + i]);
    if (!(s->inertia_inv = malloc(sizeof(double) * (size_t)(dim * dim)))) return CFII_ENOMEM;
    rc = la_spd_inverse(s->inertia, dim, s->inertia_inv);
    if (rc == CFII_ESCENARIO)
        return scn_err(r, n,
                       "controller.inertia must be positive definite (its Cholesky "
                       "factorisation fails)");
    return rc;
}

/* Warns at `at` when A is not Hurwitz: "<what> is not Hurwitz (...)<then>". */
static cfii_status hurwitz_warn(rd *r, yaml_node_t *at, const double *A, int dim, const char *what,
                                const char *then)
{
    double mr;
    cfii_status rc = la_max_real_eig(A, dim, &mr);
    if (rc == CFII_ESCENARIO) return scn_warn(r, at, "%s: eigenvalues could not be computed", what);
    if (rc) return rc;
    if (mr >= 0)
        return scn_warn(r, at, "%s is not Hurwitz (largest real part of its eigenvalues: %g)%s",
                        what, mr, then);
    return CFII_OK;
}

/* The first node at or under n that an override gave (a whole list, or one
 * item of it), or NULL: where a warning about values that came from the
 * command line should point. */
static yaml_node_t *given_by_set(rd *r, yaml_node_t *n)
{
    if (!n) return NULL;
    if (scn_loc_of(r, n).set) return n;
    if (n->type == YAML_SEQUENCE_NODE)
        for (size_t i = 0; i < scn_seq_len(n); i++) {
            yaml_node_t *g = given_by_set(r, scn_seq_item(r, n, i));
            if (g) return g;
        }
    return NULL;
}

static cfii_status read_observer(rd *r, yaml_node_t *n, const char *where, scn_channel *c)
{
    static const char *const keys[] = {"W", "C", "Gamma", "etahf0", NULL};
    yaml_node_t *vals[4];
    char w[300];
    snprintf(w, sizeof w, "%.250s.disturbance", where);
    cfii_status rc = scn_get_map(r, n, w, keys, vals);
    if (rc) return rc;
    if (!vals[0]) return scn_err(r, n, "%s: missing required key 'W'", w);
    if (!vals[1]) return scn_err(r, n, "%s: missing required key 'C'", w);
    if (!vals[2]) return scn_err(r, n, "%s: missing required key 'Gamma'", w);
    int len;
    if ((rc = scn_get_square(r, vals[0], "W", &c->r, &c->W))) return rc;
    if ((rc = scn_get_numlist(r, vals[1], "C", &len, &c->C))) return rc;
    if (len != c->r)
        return scn_err(r, vals[1], "C has %d entries, but W is %dx%d", len, c->r, c->r);
    if ((rc = scn_get_numlist(r, vals[2], "Gamma", &len, &c->Gamma))) return rc;
    if (len != c->r)
        return scn_err(r, vals[2], "Gamma has %d entries, but W is %dx%d", len, c->r, c->r);
    if (vals[3]) {
        if ((rc = scn_get_numlist(r, vals[3], "etahf0", &len, &c->etahf0))) return rc;
        if (len != c->r)
            return scn_err(r, vals[3], "etahf0 has %d entries, but W is %dx%d", len, c->r, c->r);
    } else if (!(c->etahf0 = calloc((size_t)c->r, sizeof *c->etahf0))) {
        return CFII_ENOMEM;
    }
    double *A = malloc(sizeof(double) * (size_t)(c->r * c->r));
    if (!A) return CFII_ENOMEM;
    for (int i = 0; i < c->r; i++)
        for (int j = 0; j < c->r; j++)
            A[i * c->r + j] = c->W[i * c->r + j] - c->Gamma[i] * c->C[j];
    char what[400];
    snprintf(what, sizeof what, "%s: the observer matrix W - Gamma C", w);
    yaml_node_t *at = NULL;
    for (int k = 0; k < 3 && !at; k++)
        at = given_by_set(r, vals[k]);
    rc = hurwitz_warn(r, at ? at : n, A, c->r, what,
                      ": the observer's error does not decay; choose Gamma so that it is");
    free(A);
    return rc;
}

static cfii_status read_channel(rd *r, yaml_node_t *n, const char *where, const gains *g,
                                scn_channel *c, int i, int n1)
{
    static const char *const keys[] = {"state", "phi",   "thhat0", "f", "disturbance",
                                       "k",     "gamma", "sigma",  NULL};
    yaml_node_t *vals[8];
    cfii_status rc = scn_get_map(r, n, where, keys, vals);
    if (rc) return rc;
    c->loc = scn_loc_of(r, n);
    if (!vals[0]) return scn_err(r, n, "%s: missing required key 'state' (the measured x)", where);
    if ((rc = scn_get_expr(r, vals[0], "state", &c->state))) return rc;
    if (vals[1] && (rc = scn_get_exprlist(r, vals[1], "phi", &c->q, &c->phi))) return rc;
    if (vals[2]) {
        int len;
        if ((rc = scn_get_numlist(r, vals[2], "thhat0", &len, &c->thhat0))) return rc;
        if (len != c->q)
            return scn_err(r, vals[2],
                           "thhat0 has %d entries, but phi has %d (one estimate per "
                           "regressor entry)",
                           len, c->q);
    } else if (c->q && !(c->thhat0 = calloc((size_t)c->q, sizeof *c->thhat0))) {
        return CFII_ENOMEM;
    }
    if (vals[3] && (rc = scn_get_expr(r, vals[3], "f", &c->f))) return rc;
    if (vals[4] && (rc = read_observer(r, vals[4], where, c))) return rc;
    char w[300];
    snprintf(w, sizeof w, "%.250s.k", where);
    if ((rc = scn_gspec_at(r, &g->k, n1, i, w, DEF_K, &c->k))) return rc;
    c->gamma = scn_gscalar(&g->gamma, DEF_GAMMA);
    c->sigma = scn_gscalar(&g->sigma, DEF_SIGMA);
    if (vals[5] && (rc = scn_get_num(r, vals[5], "k", &c->k))) return rc;
    if (vals[6] && (rc = scn_get_num(r, vals[6], "gamma", &c->gamma))) return rc;
    if (vals[7] && (rc = scn_get_num(r, vals[7], "sigma", &c->sigma))) return rc;
    yaml_node_t *at = vals[5] ? vals[5] : g->k.node ? g->k.node : n;
    if ((rc = check_pos(r, at, "k", c->k))) return rc;
    at = vals[6] ? vals[6] : g->gamma.node ? g->gamma.node : n;
    if ((rc = check_pos(r, at, "gamma", c->gamma))) return rc;
    at = vals[7] ? vals[7] : g->sigma.node ? g->sigma.node : n;
    return check_nonneg(r, at, "sigma", c->sigma);
}

static cfii_status read_subsystem(rd *r, yaml_node_t *n, size_t idx, const gains *defaults)
{
    /* The subsystem keys, then the gain keys (same order as scn_gain_keys). */
    static const char *const keys[] = {
        "name",  "input", "yr", "yr_dot", "channels", "chihat0",  "k",       "c", "eps",
        "gamma", "sigma", "h",  "psi",    "Psi",      "vartheta", "gamma_N", NULL};
    scn_scenario *s = r->s;
    scn_subsystem *sub = &s->subs[idx];
    yaml_node_t *vals[16];
    char where[256];
    snprintf(where, sizeof where, "controller.subsystems[%zu]", idx);
    cfii_status rc = scn_get_map(r, n, where, keys, vals);
    if (rc) return rc;
    sub->loc = scn_loc_of(r, n);
    if (!vals[0]) return scn_err(r, n, "%s: missing required key 'name'", where);
    if ((rc = scn_get_str(r, vals[0], "name", &sub->name))) return rc;
    if (!expr_name_ok(sub->name))
        return scn_err(r, vals[0], "subsystem name '%s' must be an identifier (letters, digits, _)",
                       sub->name);
    for (size_t j = 0; j < idx; j++)
        if (!strcmp(s->subs[j].name, sub->name))
            return scn_err(r, vals[0], "duplicate subsystem name '%s'", sub->name);
    snprintf(where, sizeof where, "subsystem '%s'", sub->name);
    if (!vals[1]) return scn_err(r, n, "%s: missing required key 'input'", where);
    sub->input = -1;
    if (vals[1]->type == YAML_SCALAR_NODE)
        for (size_t j = 0; j < s->ninput; j++)
            if (!strcmp(s->inputs[j].name, scn_scalar(vals[1]))) sub->input = (int)j;
    if (sub->input < 0)
        return scn_err(r, vals[1], "%s: '%s' is not a plant input", where,
                       vals[1]->type == YAML_SCALAR_NODE ? scn_scalar(vals[1]) : "?");
    for (size_t j = 0; j < idx; j++)
        if (s->subs[j].input == sub->input)
            return scn_err(r, vals[1], "%s: input '%s' is already driven by subsystem '%s'", where,
                           s->inputs[sub->input].name, s->subs[j].name);
    if (!vals[2]) return scn_err(r, n, "%s: missing required key 'yr' (the reference)", where);
    if (!vals[3]) return scn_err(r, n, "%s: missing required key 'yr_dot' (its derivative)", where);
    if ((rc = scn_get_expr(r, vals[2], "yr", &sub->yr))) return rc;
    if ((rc = scn_get_expr(r, vals[3], "yr_dot", &sub->yr_dot))) return rc;
    if (!vals[4]) return scn_err(r, n, "%s: missing required key 'channels'", where);
    size_t nch = 0;
    if ((rc = scn_get_seq(r, vals[4], "channels", &nch))) return rc;
    if (nch == 0 || nch > 1000)
        return scn_err(r, vals[4], "%s: channels must list 1 to 1000 channels", where);
    sub->n = (int)nch;
    if (vals[5] && (rc = scn_get_num(r, vals[5], "chihat0", &sub->chihat0))) return rc;

    gains g;
    if ((rc = scn_gains_copy(defaults, &g))) return rc;
    rc = scn_read_gains(r, vals + 6, where, &g);
    int n1 = sub->n + 1;
    if (!rc && !(sub->c = calloc((size_t)n1, sizeof *sub->c))) rc = CFII_ENOMEM;
    if (!rc && !(sub->ch = calloc(nch, sizeof *sub->ch))) rc = CFII_ENOMEM;
    char w[300];
    snprintf(w, sizeof w, "%s: c", where);
    for (int i = 0; i < n1 && !rc; i++)
        rc = scn_gspec_at(r, &g.c, n1, i, w, DEF_C, &sub->c[i]);
    snprintf(w, sizeof w, "%s: k", where);
    if (!rc) rc = scn_gspec_at(r, &g.k, n1, sub->n, w, DEF_K, &sub->k_last);
    for (size_t i = 0; i < nch && !rc; i++) {
        char cw[300];
        snprintf(cw, sizeof cw, "%s channel %zu", where, i + 1);
        rc = read_channel(r, scn_seq_item(r, vals[4], i), cw, &g, &sub->ch[i], (int)i, n1);
    }
    if (!rc) {
        sub->eps = scn_gscalar(&g.eps, DEF_EPS);
        sub->h = scn_gscalar(&g.h, DEF_H);
        sub->psi = scn_gscalar(&g.psi, DEF_PSI);
        sub->Psi = scn_gscalar(&g.Psi, DEF_PSIBIG);
        sub->vartheta = scn_gscalar(&g.vartheta, DEF_VARTHETA);
        sub->gamma_N = scn_gscalar(&g.gamma_N, sub->psi);
        yaml_node_t *at;
#define AT(x) ((x).node ? (x).node : n)
        at = AT(g.eps);
        if (!(sub->eps > 1)) rc = scn_err(r, at, "%s: eps must be > 1 (got %g)", where, sub->eps);
        if (!rc) rc = check_pos(r, AT(g.h), "h", sub->h);
        if (!rc) rc = check_pos(r, AT(g.psi), "psi", sub->psi);
        if (!rc) rc = check_nonneg(r, AT(g.Psi), "Psi", sub->Psi);
        if (!rc) rc = check_pos(r, AT(g.vartheta), "vartheta", sub->vartheta);
        if (!rc) rc = check_pos(r, AT(g.gamma_N), "gamma_N", sub->gamma_N);
        if (!rc) rc = check_pos(r, AT(g.k), "k", sub->k_last);
        if (!rc) {
            double *A = malloc(sizeof(double) * (size_t)(n1 * n1));
            if (!A) {
                rc = CFII_ENOMEM;
            } else {
                la_companion(sub->c, n1, A);
                /* Named by its polynomial, s^(n+1) + c_1 s^n + ... + c_(n+1), and
                 * with the remedy: the auxiliary system xi would grow. */
                char poly[600] = "", wc[1200], then[200];
                size_t used = (size_t)snprintf(poly, sizeof poly, "s^%d", n1);
                for (int i = 0; i < n1 && used < sizeof poly; i++) {
                    const int p = n1 - 1 - i;
                    used += (size_t)snprintf(poly + used, sizeof poly - used, " %c %g%s%.0d",
                                             sub->c[i] < 0 ? '-' : '+', fabs(sub->c[i]),
                                             p ? (p > 1 ? " s^" : " s") : "", p > 1 ? p : 0);
                }
                snprintf(wc, sizeof wc,
                         "%s: the polynomial %s of c_1..c_%d (the matrix A of the paper's (48))",
                         where, poly, n1);
                snprintf(then, sizeof then,
                         ": the auxiliary system xi grows without bound; take c from (s + 1)^%d, "
                         "the binomial coefficients (docs/model.md section 10)",
                         n1);
                rc = hurwitz_warn(r, AT(g.c), A, n1, wc, then);
                free(A);
            }
        }
#undef AT
    }
    scn_gains_free(&g);
    return rc;
}

cfii_status scn_read_controller(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"adaptation", "last_step",  "tau",     "tau_alpha",
                                       "defaults",   "subsystems", "inertia", NULL};
    static const char *const adapt[] = {"ii", "lyapunov", NULL};
    static const char *const last[] = {"bounding", "nussbaum", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[7];
    cfii_status rc = scn_get_map(r, n, "controller", keys, vals);
    if (rc) return rc;
    int v = 0;
    if (vals[0]) {
        if ((rc = scn_get_choice(r, vals[0], "controller.adaptation", adapt, &v))) return rc;
        s->adaptation = (scn_adaptation)v;
    }
    if (vals[1]) {
        if ((rc = scn_get_choice(r, vals[1], "controller.last_step", last, &v))) return rc;
        s->last_step = (scn_last_step)v;
    }
    s->tau = 1.0;
    s->tau_alpha = 0.01;
    if (vals[2] && (rc = scn_get_num(r, vals[2], "controller.tau", &s->tau))) return rc;
    if (vals[2] && (rc = check_pos(r, vals[2], "controller.tau", s->tau))) return rc;
    if (vals[3] && (rc = scn_get_num(r, vals[3], "controller.tau_alpha", &s->tau_alpha))) return rc;
    if (vals[3] && (rc = check_pos(r, vals[3], "controller.tau_alpha", s->tau_alpha))) return rc;
    gains g = {0};
    if (vals[4]) {
        yaml_node_t *gv[11];
        if ((rc = scn_get_map(r, vals[4], "controller.defaults", scn_gain_keys, gv))) return rc;
        rc = scn_read_gains(r, gv, "controller.defaults", &g);
    }
    if (!rc && !vals[5]) rc = scn_err(r, n, "controller: missing required key 'subsystems'");
    size_t m = 0;
    if (!rc) rc = scn_get_seq(r, vals[5], "controller.subsystems", &m);
    if (!rc && (m == 0 || m > 10000))
        rc = scn_err(r, vals[5], "controller.subsystems must list 1 to 10000 subsystems");
    if (!rc && !(s->subs = calloc(m, sizeof *s->subs))) rc = CFII_ENOMEM;
    for (size_t i = 0; i < m && !rc; i++) {
        s->nsub = i + 1;
        rc = read_subsystem(r, scn_seq_item(r, vals[5], i), i, &g);
    }
    scn_gains_free(&g);
    if (rc) return rc;
    if (vals[6] && (rc = read_inertia(r, vals[6]))) return rc;
    for (size_t j = 0; j < s->ninput; j++) {
        int driven = 0;
        for (size_t i = 0; i < s->nsub; i++)
            driven |= s->subs[i].input == (int)j;
        if (!driven && (rc = cfii_warn(&s->warnings,
                                       "%s: warning: input '%s' is driven by no subsystem; it "
                                       "stays 0",
                                       s->path, s->inputs[j].name)))
            return rc;
    }
    return CFII_OK;
}

cfii_status scn_read_time(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"start", "end", "step", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[3];
    cfii_status rc = scn_get_map(r, n, "time", keys, vals);
    if (rc) return rc;
    s->t0 = 0;
    s->dt = 0.01;
    if (vals[0] && (rc = scn_get_num(r, vals[0], "time.start", &s->t0))) return rc;
    if (!vals[1]) return scn_err(r, n, "time: missing required key 'end'");
    if ((rc = scn_get_num(r, vals[1], "time.end", &s->tend))) return rc;
    r->tend_node = vals[1];
    if (!(s->tend > s->t0))
        return scn_err(r, vals[1], "time.end (%g) must be after time.start (%g)", s->tend, s->t0);
    if (vals[2] && (rc = scn_get_num(r, vals[2], "time.step", &s->dt))) return rc;
    if ((rc = check_pos(r, vals[2] ? vals[2] : n, "time.step", s->dt))) return rc;
    s->settle = s->t0 + 0.5 * (s->tend - s->t0);
    /* Consecutive output times must be distinct doubles, and tell apart in
     * the CSV: a step below the resolution of t there is refused. */
    const double big = fmax(fabs(s->t0), fabs(s->tend)), res = SCN_TIME_RES * big;
    if (s->dt < res)
        return scn_err(r, vals[2] ? vals[2] : vals[1],
                       "time.step (%g) is below the resolution of t near %g: output times "
                       "there differ in their first 12 significant digits only with a step of "
                       "%g or more",
                       s->dt, big, res);
    if (s->tend - s->t0 < res)
        return scn_err(r, vals[1],
                       "time.end - time.start (%g) is below the resolution of t near %g: the "
                       "run must span %g or more",
                       s->tend - s->t0, big, res);
    if ((s->tend - s->t0) / s->dt > 1e8)
        return scn_err(r, vals[2] ? vals[2] : n, "time.step %g gives more than 1e8 output rows",
                       s->dt);
    return CFII_OK;
}

cfii_status scn_read_solver(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"rtol",
                                       "atol",
                                       "atol_v",
                                       "max_steps",
                                       "initial_step",
                                       "max_step",
                                       "max_order",
                                       "nonlin_conv_coef",
                                       "max_nonlin_iters",
                                       "jacobian",
                                       "newton",
                                       "linear_solver",
                                       "lsetup_dgamma",
                                       "lsetup_frequency",
                                       "saturation_restart",
                                       "timing",
                                       "v_scale",
                                       "plant_tol",
                                       NULL};
    static const char *const jacs[] = {"hybrid", "dq", NULL};
    static const char *const newtons[] = {"projected", "stock", NULL};
    scn_solver *o = &r->s->solver;
    yaml_node_t *vals[18];
    cfii_status rc = scn_get_map(r, n, "solver", keys, vals);
    if (rc) return rc;
    double *dbl[] = {&o->rtol, &o->atol, &o->atol_v};
    const char *dn[] = {"solver.rtol", "solver.atol", "solver.atol_v"};
    for (int i = 0; i < 3; i++)
        if (vals[i]) {
            if ((rc = scn_get_num(r, vals[i], dn[i], dbl[i]))) return rc;
            /* atol_v 0 means atol */
            if ((rc = (i == 2 ? check_nonneg : check_pos)(r, vals[i], dn[i], *dbl[i]))) return rc;
        }
    if (vals[0] && o->rtol > 0.1)
        return scn_err(r, vals[0], "solver.rtol %g is too loose (> 0.1)", o->rtol);
    if (vals[0] && o->rtol < 1e-14)
        return scn_err(r, vals[0], "solver.rtol %g is below what double precision resolves",
                       o->rtol);
    if (vals[3] && (rc = scn_get_long(r, vals[3], "solver.max_steps", 1, &o->max_steps))) return rc;
    if (vals[4] && (rc = scn_get_num(r, vals[4], "solver.initial_step", &o->initial_step)))
        return rc;
    if (vals[4] && (rc = check_nonneg(r, vals[4], "solver.initial_step", o->initial_step)))
        return rc;
    if (vals[5] && (rc = scn_get_num(r, vals[5], "solver.max_step", &o->max_step))) return rc;
    if (vals[5] && (rc = check_nonneg(r, vals[5], "solver.max_step", o->max_step))) return rc;
    long l;
    if (vals[6]) {
        if ((rc = scn_get_long(r, vals[6], "solver.max_order", 1, &l))) return rc;
        if (l > 5) return scn_err(r, vals[6], "solver.max_order must be 1 to 5 (BDF)");
        o->max_order = (int)l;
    }
    if (vals[7] && (rc = scn_get_num(r, vals[7], "solver.nonlin_conv_coef", &o->nonlin_conv_coef)))
        return rc;
    if (vals[7] && (rc = check_pos(r, vals[7], "solver.nonlin_conv_coef", o->nonlin_conv_coef)))
        return rc;
    if (vals[8]) {
        if ((rc = scn_get_long(r, vals[8], "solver.max_nonlin_iters", 1, &l))) return rc;
        if (l > 100) return scn_err(r, vals[8], "solver.max_nonlin_iters must be 1 to 100");
        o->max_nonlin_iters = (int)l;
    }
    int v = 0;
    if (vals[9]) {
        if ((rc = scn_get_choice(r, vals[9], "solver.jacobian", jacs, &v))) return rc;
        o->jacobian = (scn_jacobian)v;
    }
    if (vals[10]) {
        if ((rc = scn_get_choice(r, vals[10], "solver.newton", newtons, &v))) return rc;
        o->newton = (scn_newton)v;
    }
    if (vals[11]) {
        if ((rc = scn_get_choice(r, vals[11], "solver.linear_solver", linsols, &v))) return rc;
        o->linear_solver = (scn_linsol)v;
    }
    if (o->jacobian == SCN_JAC_DQ && o->linear_solver == SCN_LS_KLU)
        return scn_err(r, vals[11] ? vals[11] : vals[9],
                       "solver.jacobian: dq needs a dense linear solver (CVODE has no sparse "
                       "difference quotients); use linear_solver: dense or jacobian: hybrid");
    if (vals[12] && (rc = scn_get_num(r, vals[12], "solver.lsetup_dgamma", &o->lsetup_dgamma)))
        return rc;
    if (vals[12] && (rc = check_pos(r, vals[12], "solver.lsetup_dgamma", o->lsetup_dgamma)))
        return rc;
    if (vals[13] &&
        (rc = scn_get_long(r, vals[13], "solver.lsetup_frequency", 1, &o->lsetup_frequency)))
        return rc;
    if (vals[14] &&
        (rc = scn_get_choice(r, vals[14], "solver.saturation_restart", tf, &o->saturation_restart)))
        return rc;
    if (vals[15] && (rc = scn_get_choice(r, vals[15], "solver.timing", tf, &o->timing))) return rc;
    if (vals[16]) {
        if ((rc = scn_get_choice(r, vals[16], "solver.v_scale", vscales, &v))) return rc;
        o->v_scale = (scn_vscale)v;
    }
    if (vals[17]) {
        if ((rc = scn_get_num(r, vals[17], "solver.plant_tol", &o->plant_tol))) return rc;
        if (!(o->plant_tol > 0 && o->plant_tol <= 1))
            return scn_err(r, vals[17], "solver.plant_tol must be in (0, 1], not %g", o->plant_tol);
    }
    if ((vals[0] || vals[17]) && o->rtol * o->plant_tol < 1e-14)
        return scn_err(r, vals[17] ? vals[17] : vals[0],
                       "solver.rtol %g times solver.plant_tol %g is below what double precision "
                       "resolves (1e-14)",
                       o->rtol, o->plant_tol);
    return CFII_OK;
}

/* " (time.end from --set time.end=5)" when an override gave the run's end. */
static void end_from_set(rd *r, char *buf, size_t size)
{
    scn_loc l = scn_loc_of(r, r->tend_node);
    buf[0] = 0;
    if (l.set > 0 && (size_t)l.set <= r->s->nsets)
        snprintf(buf, size, " (time.end from --set %.1200s)", r->s->sets[l.set - 1]);
}

cfii_status scn_read_output(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"columns", "precision", "settle", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[3];
    cfii_status rc = scn_get_map(r, n, "output", keys, vals);
    if (rc) return rc;
    if (vals[0]) {
        size_t m = 0;
        if ((rc = scn_get_seq(r, vals[0], "output.columns", &m))) return rc;
        if (!m) return scn_err(r, vals[0], "output.columns must not be empty (omit it for all)");
        if (!(s->columns = calloc(m, sizeof *s->columns))) return CFII_ENOMEM;
        for (size_t i = 0; i < m; i++) {
            s->ncolumns = i + 1;
            if ((rc = scn_get_str(r, scn_seq_item(r, vals[0], i), "output.columns item",
                                  &s->columns[i])))
                return rc;
        }
    }
    if (vals[1]) {
        long p;
        if ((rc = scn_get_long(r, vals[1], "output.precision", 1, &p))) return rc;
        if (p > 17) return scn_err(r, vals[1], "output.precision must be 1 to 17 digits");
        s->precision = (int)p;
    }
    if (vals[2]) {
        /* Outside the run (a --set time.end shortened it, say), as for an
         * expect window: a warning; before the start it is the start, after
         * the end the metrics after it have no value. */
        if ((rc = scn_get_num(r, vals[2], "output.settle", &s->settle))) return rc;
        char why[1300];
        end_from_set(r, why, sizeof why);
        if (s->settle < s->t0) {
            if ((rc = scn_warn(r, vals[2],
                               "output.settle (%g) is before the run's start (%g); the "
                               "metrics after it are taken over the whole run",
                               s->settle, s->t0)))
                return rc;
            s->settle = s->t0;
        } else if (s->settle > s->tend &&
                   (rc = scn_warn(r, vals[2],
                                  "output.settle (%g) is after the run's end (%g)%s; the metrics "
                                  "after it have no value",
                                  s->settle, s->tend, why)))
            return rc;
    }
    return CFII_OK;
}

cfii_status scn_read_expect(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"signal", "after", "before", "max_abs", NULL};
    scn_scenario *s = r->s;
    size_t m = 0;
    cfii_status rc = scn_get_seq(r, n, "expect", &m);
    if (rc) return rc;
    if (!m) return CFII_OK;
    if (!(s->expects = calloc(m, sizeof *s->expects))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_t *it = scn_seq_item(r, n, i), *vals[4];
        scn_expect *e = &s->expects[i];
        s->nexpect = i + 1;
        char w[64];
        snprintf(w, sizeof w, "expect[%zu]", i);
        if ((rc = scn_get_map(r, it, w, keys, vals))) return rc;
        e->loc = scn_loc_of(r, it);
        if (!vals[0]) return scn_err(r, it, "%s: missing required key 'signal'", w);
        if (!vals[3]) return scn_err(r, it, "%s: missing required key 'max_abs'", w);
        if ((rc = scn_get_str(r, vals[0], "signal", &e->signal))) return rc;
        e->after = s->t0;
        e->before = s->tend;
        if (vals[1] && (rc = scn_get_num(r, vals[1], "after", &e->after))) return rc;
        if (vals[2] && (rc = scn_get_num(r, vals[2], "before", &e->before))) return rc;
        if ((rc = scn_get_num(r, vals[3], "max_abs", &e->max_abs))) return rc;
        if ((rc = check_nonneg(r, vals[3], "max_abs", e->max_abs))) return rc;
        if (vals[2] && e->before < e->after)
            return scn_err(r, vals[2], "%s: before (%g) is earlier than after (%g)", w, e->before,
                           e->after);
        if (e->after > s->tend || e->before < s->t0) {
            char why[1300];
            end_from_set(r, why, sizeof why);
            e->skip = 1;
            if ((rc = scn_warn(r, it,
                               "%s: its window [%g, %g] lies outside the run [%g, %g]%s; it is "
                               "not checked",
                               w, e->after, e->before, s->t0, s->tend, why)))
                return rc;
        }
    }
    return CFII_OK;
}

cfii_status scn_read_sweep(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"grid", "random", "samples", "seed", "list", NULL};
    static const char *const rkeys[] = {"low", "high", "log", NULL};
    scn_sweep *w = &r->s->sweep;
    yaml_node_t *vals[5];
    cfii_status rc = scn_get_map(r, n, "sweep", keys, vals);
    if (rc) return rc;
    size_t ng = 0, nr = 0;
    if (vals[0] && (rc = scn_check_named_map(r, vals[0], "sweep.grid"))) return rc;
    if (vals[1] && (rc = scn_check_named_map(r, vals[1], "sweep.random"))) return rc;
    ng = vals[0] ? scn_map_len(vals[0]) : 0;
    nr = vals[1] ? scn_map_len(vals[1]) : 0;
    if (ng + nr && !(w->axes = calloc(ng + nr, sizeof *w->axes))) return CFII_ENOMEM;
    for (size_t i = 0; i < ng + nr; i++) {
        yaml_node_t *map = i < ng ? vals[0] : vals[1];
        yaml_node_pair_t *p = &map->data.mapping.pairs.start[i < ng ? i : i - ng];
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value);
        scn_axis *a = &w->axes[i];
        w->naxes = i + 1;
        a->loc = scn_loc_of(r, k);
        if (!(a->path = cfii_strdup(scn_scalar(k)))) return CFII_ENOMEM;
        char what[300];
        snprintf(what, sizeof what, "sweep axis '%.250s'", a->path);
        if (i < ng) {
            size_t m = 0;
            if ((rc = scn_get_seq(r, v, what, &m))) return rc;
            if (!m) return scn_err(r, v, "%s has no values", what);
            if (!(a->values = calloc(m, sizeof *a->values))) return CFII_ENOMEM;
            for (size_t j = 0; j < m; j++) {
                a->nvalues = j + 1;
                if ((rc = scn_get_str(r, scn_seq_item(r, v, j), what, &a->values[j]))) return rc;
            }
            continue;
        }
        yaml_node_t *rv[3];
        a->random = 1;
        if ((rc = scn_get_map(r, v, what, rkeys, rv))) return rc;
        if (!rv[0] || !rv[1]) return scn_err(r, v, "%s needs low and high", what);
        if ((rc = scn_get_num(r, rv[0], "low", &a->lo))) return rc;
        if ((rc = scn_get_num(r, rv[1], "high", &a->hi))) return rc;
        if (!(a->hi > a->lo)) return scn_err(r, rv[1], "%s: high must be above low", what);
        if (rv[2]) {
            int lg = 0;
            if ((rc = scn_get_choice(r, rv[2], "log", tf, &lg))) return rc;
            a->log = lg;
            if (a->log && !(a->lo > 0))
                return scn_err(r, rv[0], "%s: a log-uniform range needs low > 0", what);
        }
    }
    long l;
    if (vals[2]) {
        if ((rc = scn_get_long(r, vals[2], "sweep.samples", 1, &l))) return rc;
        w->samples = l;
    }
    if (vals[3]) {
        if ((rc = scn_get_long(r, vals[3], "sweep.seed", 0, &l))) return rc;
        w->seed = (unsigned long long)l;
        w->seed_given = 1;
    }
    if (vals[4] && (rc = scn_get_str(r, vals[4], "sweep.list", &w->list))) return rc;
    return CFII_OK;
}
