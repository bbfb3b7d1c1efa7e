/*
 * scn_gains.c: the controller's gains as a scenario gives them
 * (docs/model.md section 9.2, the gains of section 3): k, c, eps, gamma,
 * sigma, h, psi, Psi, vartheta and gamma_N, each a number or, for k and c, a
 * list of one value per step (n+1); the set of controller.defaults, which
 * each subsystem copies and reads its own keys over.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scn_internal.h"

/* ------------------------------------------------------------------ gains */

static cfii_status read_gspec(rd *r, yaml_node_t *n, const char *what, int listable, gspec *g)
{
    if (!n) return CFII_OK;
    cfii_status rc;
    free(g->list);
    *g = (gspec){.given = 1, .node = n};
    if (n->type == YAML_SEQUENCE_NODE && listable)
        return scn_get_numlist(r, n, what, &g->len, &g->list);
    if ((rc = scn_get_num(r, n, what, &g->v))) return rc;
    return CFII_OK;
}

const char *const scn_gain_keys[] = {"k",   "c",   "eps",      "gamma",   "sigma", "h",
                                     "psi", "Psi", "vartheta", "gamma_N", NULL};

/* Reads the gain keys present in vals (in scn_gain_keys order) over g. */
cfii_status scn_read_gains(rd *r, yaml_node_t **vals, const char *where, gains *g)
{
    gspec *slots[] = {&g->k, &g->c,   &g->eps, &g->gamma,    &g->sigma,
                      &g->h, &g->psi, &g->Psi, &g->vartheta, &g->gamma_N};
    for (int i = 0; scn_gain_keys[i]; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s.%s", where, scn_gain_keys[i]);
        cfii_status rc = read_gspec(r, vals[i], w, i <= 1, slots[i]);
        if (rc) return rc;
    }
    return CFII_OK;
}

void scn_gains_free(gains *g)
{
    gspec *slots[] = {&g->k, &g->c,   &g->eps, &g->gamma,    &g->sigma,
                      &g->h, &g->psi, &g->Psi, &g->vartheta, &g->gamma_N};
    for (size_t i = 0; i < sizeof slots / sizeof *slots; i++)
        free(slots[i]->list);
}

/* Copies a gain set; lists are duplicated. */
cfii_status scn_gains_copy(const gains *src, gains *dst)
{
    *dst = *src;
    dst->k.list = dst->c.list = NULL;
    gspec *d[] = {&dst->k, &dst->c};
    const gspec *from[] = {&src->k, &src->c};
    for (int i = 0; i < 2; i++) {
        if (!from[i]->list) continue;
        if (!(d[i]->list = malloc(sizeof(double) * (size_t)from[i]->len))) {
            scn_gains_free(dst);
            return CFII_ENOMEM;
        }
        memcpy(d[i]->list, from[i]->list, sizeof(double) * (size_t)from[i]->len);
    }
    return CFII_OK;
}

/* Value of step i (0-based) of a gain that may be a list of n+1. */
cfii_status scn_gspec_at(rd *r, const gspec *g, int n1, int i, const char *what, double dflt,
                         double *out)
{
    if (!g->given) {
        *out = dflt;
        return CFII_OK;
    }
    if (g->len == 0) {
        *out = g->v;
        return CFII_OK;
    }
    if (g->len != n1)
        return scn_err(r, g->node, "%s has %d values, but the subsystem has %d steps (n+1)", what,
                       g->len, n1);
    *out = g->list[i];
    return CFII_OK;
}

double scn_gscalar(const gspec *g, double dflt)
{
    return g->given ? g->v : dflt;
}
