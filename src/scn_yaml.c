/*
 * scn_yaml.c: the scenario's typed readers of libyaml nodes, and the
 * messages that point at a node.
 *
 * A node's place is its line and column in the file, or the --set argument
 * that made it (scn_loc_of, scn_where); every error and warning starts with
 * it (scn_err, scn_warn). The readers take a node as a mapping with a fixed
 * set of keys (unknown and duplicated keys are errors, and so is a key
 * given without a value, but for a section that may be empty), a mapping of
 * names, a string, an expression, a number (or an expression of the
 * parameters, evaluated now), a whole number, a list of numbers or of
 * expressions, a square matrix, or one of a set of names; each checks the
 * node's type, and a number that it is finite.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cfii/expr.h"

#include "scn_internal.h"

/* ---------------------------------------------------------------- helpers */

yaml_node_t *scn_node_at(rd *r, int id)
{
    return yaml_document_get_node(&r->doc, id);
}

int scn_node_id(rd *r, yaml_node_t *n)
{
    return (int)(n - r->doc.nodes.start) + 1;
}

scn_loc scn_loc_of(rd *r, yaml_node_t *n)
{
    scn_loc l = {0, 0, 0};
    if (!n) return l;
    int id = scn_node_id(r, n);
    if (id >= 1 && id <= r->nset_of && r->set_of[id - 1]) {
        l.set = r->set_of[id - 1];
        return l;
    }
    l.line = (int)n->start_mark.line + 1;
    l.col = (int)n->start_mark.column + 1;
    return l;
}

void scn_where(const scn_scenario *s, scn_loc loc, char *buf, size_t size)
{
    if (loc.set > 0 && (size_t)loc.set <= s->nsets)
        snprintf(buf, size, "--set %s", s->sets[loc.set - 1]);
    else
        snprintf(buf, size, "%s:%d:%d", s->path, loc.line, loc.col);
}

static cfii_status errv(rd *r, yaml_node_t *n, const char *fmt, va_list ap)
{
    char where[1200], what[1600];
    vsnprintf(what, sizeof what, fmt, ap);
    if (n)
        scn_where(r->s, scn_loc_of(r, n), where, sizeof where);
    else
        snprintf(where, sizeof where, "%s", r->file);
    cfii_msgf(r->msg, "%s: %s", where, what);
    return CFII_ESCENARIO;
}

__attribute__((format(printf, 3, 4))) cfii_status scn_err(rd *r, yaml_node_t *n, const char *fmt,
                                                          ...)
{
    va_list ap;
    va_start(ap, fmt);
    cfii_status rc = errv(r, n, fmt, ap);
    va_end(ap);
    return rc;
}

__attribute__((format(printf, 3, 4))) cfii_status scn_warn(rd *r, yaml_node_t *n, const char *fmt,
                                                           ...)
{
    char where[1200], what[1600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    scn_where(r->s, scn_loc_of(r, n), where, sizeof where);
    return cfii_warn(&r->s->warnings, "%s: warning: %s", where, what);
}

const char *scn_scalar(yaml_node_t *n)
{
    return (const char *)n->data.scalar.value;
}

/* A plain empty, "~" or "null" scalar counts as absent. */
int scn_is_null(yaml_node_t *n)
{
    if (!n) return 1;
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return 0;
    const char *v = scn_scalar(n);
    return !*v || !strcmp(v, "~") || !strcmp(v, "null") || !strcmp(v, "Null") || !strcmp(v, "NULL");
}

const char *scn_type_name(yaml_node_t *n)
{
    switch (n->type) {
    case YAML_SCALAR_NODE:
        return "a scalar";
    case YAML_SEQUENCE_NODE:
        return "a list";
    case YAML_MAPPING_NODE:
        return "a mapping";
    default:
        return "nothing";
    }
}

size_t scn_seq_len(yaml_node_t *n)
{
    return (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
}

yaml_node_t *scn_seq_item(rd *r, yaml_node_t *n, size_t i)
{
    return scn_node_at(r, n->data.sequence.items.start[i]);
}

size_t scn_map_len(yaml_node_t *n)
{
    return (size_t)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
}

static void join_keys(const char *const *keys, char *buf, size_t size)
{
    size_t off = 0;
    buf[0] = 0;
    for (int i = 0; keys[i] && off < size; i++)
        off += (size_t)snprintf(buf + off, size - off, "%s%s", i ? ", " : "", keys[i]);
}

/* A required value that is missing: given as null (`W:` or `W: ~`), or a
 * node the caller did not find. what ends with the key's name ("W",
 * "time.end", "output.columns item"); the message points at that key when
 * scn_get_map saw it without a value. */
static cfii_status no_value(rd *r, const char *what)
{
    const char *dot = strrchr(what, '.'), *key = dot ? dot + 1 : what;
    const size_t klen = strcspn(key, " ");
    for (int i = r->nnull - 1; i >= 0 && i >= r->nnull - SCN_NULLKEYS; i--) {
        yaml_node_t *k = r->nullkey[i % SCN_NULLKEYS];
        if (strlen(scn_scalar(k)) == klen && !strncmp(scn_scalar(k), key, klen))
            return scn_err(r, k, "%s needs a value", what);
    }
    return scn_err(r, NULL, "%s needs a value", what);
}

/* The keys whose value may be empty: a section with nothing in it yet (of
 * the scenario, and the controller's defaults). */
static int nullable(const char *what, const char *key)
{
    static const char *const sections[] = {"parameters", "disturbances", "signals", "solver",
                                           "output",     "expect",       "sweep",   NULL};
    if (!strcmp(what, "controller")) return !strcmp(key, "defaults");
    if (strcmp(what, "the scenario")) return 0;
    for (int i = 0; sections[i]; i++)
        if (!strcmp(key, sections[i])) return 1;
    return 0;
}

/* Reads a mapping with a fixed set of keys: vals[i] receives the value node of
 * keys[i] (NULL when absent or null); unknown and duplicated keys are errors. */
cfii_status scn_get_map(rd *r, yaml_node_t *n, const char *what, const char *const *keys,
                        yaml_node_t **vals)
{
    size_t nk = 0;
    while (keys[nk])
        nk++;
    yaml_node_t *knodes[64] = {0};
    for (size_t i = 0; i < nk; i++)
        vals[i] = NULL;
    if (!n) return no_value(r, what);
    if (n->type != YAML_MAPPING_NODE)
        return scn_err(r, n, "%s must be a mapping, not %s", what, scn_type_name(n));
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = scn_node_at(r, p->key), *v = scn_node_at(r, p->value);
        if (k->type != YAML_SCALAR_NODE) return scn_err(r, k, "keys of %s must be scalars", what);
        size_t i = 0;
        while (i < nk && strcmp(keys[i], scn_scalar(k)))
            i++;
        if (i == nk) {
            char allowed[1024];
            join_keys(keys, allowed, sizeof allowed);
            return scn_err(r, k, "unknown key '%s' in %s (allowed: %s)", scn_scalar(k), what,
                           allowed);
        }
        if (knodes[i]) {
            scn_loc l = scn_loc_of(r, knodes[i]);
            return scn_err(r, k, "duplicate key '%s' in %s (first given at line %d)", scn_scalar(k),
                           what, l.line);
        }
        knodes[i] = k;
        vals[i] = scn_is_null(v) ? NULL : v;
        if (!vals[i]) {
            /* A key without a value (`k:`, the way a value is lost in an
             * edit, or --set k=) is not taken for the default: only a
             * section may be empty. A required key's reader says so. */
            if (!nullable(what, keys[i]))
                return scn_err(r, scn_loc_of(r, v).set ? v : k,
                               "%s.%s needs a value (to use its default, leave the key out)", what,
                               keys[i]);
            r->nullkey[r->nnull++ % SCN_NULLKEYS] = k;
        }
    }
    return CFII_OK;
}

typedef struct named {
    const char *name;
    size_t index;
} named;

static int cmp_named(const void *a, const void *b)
{
    const named *x = a, *y = b;
    int c = strcmp(x->name, y->name);
    return c ? c : (x->index > y->index) - (x->index < y->index);
}

/* Checks that a name-keyed mapping has scalar, unique keys (sorting, so that
 * large mappings stay fast). */
cfii_status scn_check_named_map(rd *r, yaml_node_t *n, const char *what)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_MAPPING_NODE)
        return scn_err(r, n, "%s must be a mapping of names, not %s", what, scn_type_name(n));
    size_t m = scn_map_len(n), dup = 0, first = 0;
    for (size_t i = 0; i < m; i++) {
        yaml_node_t *k = scn_node_at(r, n->data.mapping.pairs.start[i].key);
        if (k->type != YAML_SCALAR_NODE) return scn_err(r, k, "names in %s must be scalars", what);
    }
    if (m < 2) return CFII_OK;
    named *v = malloc(m * sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++)
        v[i] = (named){scn_scalar(scn_node_at(r, n->data.mapping.pairs.start[i].key)), i};
    qsort(v, m, sizeof *v, cmp_named);
    /* The duplicate that comes first in the file, and its first occurrence. */
    for (size_t i = 1; i < m; i++)
        if (!strcmp(v[i].name, v[i - 1].name) && (!dup || v[i].index < dup)) {
            size_t j = i - 1;
            while (j > 0 && !strcmp(v[j - 1].name, v[i].name))
                j--;
            dup = v[i].index;
            first = v[j].index;
        }
    free(v);
    if (!dup) return CFII_OK;
    yaml_node_t *k = scn_node_at(r, n->data.mapping.pairs.start[dup].key);
    return scn_err(r, k, "duplicate name '%s' in %s (first given at line %d)", scn_scalar(k), what,
                   scn_loc_of(r, scn_node_at(r, n->data.mapping.pairs.start[first].key)).line);
}

cfii_status scn_get_str(rd *r, yaml_node_t *n, const char *what, char **out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return scn_err(r, n, "%s must be a scalar, not %s", what, scn_type_name(n));
    char *s = cfii_strdup(scn_scalar(n));
    if (!s) return CFII_ENOMEM;
    *out = s;
    return CFII_OK;
}

cfii_status scn_get_expr(rd *r, yaml_node_t *n, const char *what, scn_expr *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return scn_err(r, n, "%s must be an expression (a scalar), not %s", what, scn_type_name(n));
    if (!*scn_scalar(n)) return scn_err(r, n, "%s: empty expression", what);
    char *s = cfii_strdup(scn_scalar(n));
    if (!s) return CFII_ENOMEM;
    out->src = s;
    out->loc = scn_loc_of(r, n);
    return CFII_OK;
}

/* A number, or an expression of the parameters evaluated now. */
cfii_status scn_get_num(rd *r, yaml_node_t *n, const char *what, double *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return scn_err(r, n, "%s must be a number, not %s", what, scn_type_name(n));
    const char *v = scn_scalar(n);
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (end != v && *end == 0) {
        if (errno == ERANGE && fabs(x) > 1.0)
            return scn_err(r, n, "%s: %s is out of the range of a double", what, v);
        if (!isfinite(x)) return scn_err(r, n, "%s must be a finite number, not %s", what, v);
        *out = x;
        return CFII_OK;
    }
    if (!*v) return scn_err(r, n, "%s must be a number", what);
    if (n->data.scalar.style == YAML_PLAIN_SCALAR_STYLE &&
        (!strcasecmp(v, ".nan") || !strcasecmp(v, ".inf") || !strcasecmp(v, "-.inf") ||
         !strcasecmp(v, "+.inf")))
        return scn_err(r, n, "%s must be a finite number, not %s", what, v);
    expr *e = NULL;
    cfii_msg m;
    cfii_status rc = expr_compile(v, r->pst, EXPR_PARAM, &e, &m);
    if (rc == CFII_ESCENARIO)
        return scn_err(r, n, "%s must be a number or an expression of the parameters: %s", what,
                       m.text);
    if (rc) return rc;
    x = expr_eval(e);
    expr_free(e);
    if (!isfinite(x))
        return scn_err(r, n, "%s: '%s' evaluates to %g, not a finite number", what, v, x);
    *out = x;
    return CFII_OK;
}

cfii_status scn_get_long(rd *r, yaml_node_t *n, const char *what, long lo, long *out)
{
    double x;
    cfii_status rc = scn_get_num(r, n, what, &x);
    if (rc) return rc;
    if (x != floor(x) || x < (double)lo || x > 1e15)
        return scn_err(r, n, "%s must be a whole number from %ld to 1e15", what, lo);
    *out = (long)x;
    return CFII_OK;
}

/* Requires a sequence; *len receives its length. */
cfii_status scn_get_seq(rd *r, yaml_node_t *n, const char *what, size_t *len)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SEQUENCE_NODE)
        return scn_err(r, n, "%s must be a list, not %s", what, scn_type_name(n));
    *len = scn_seq_len(n);
    return CFII_OK;
}

cfii_status scn_get_numlist(rd *r, yaml_node_t *n, const char *what, int *len, double **out)
{
    size_t m = 0;
    cfii_status rc = scn_get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0) return scn_err(r, n, "%s must not be empty", what);
    if (m > 100000) return scn_err(r, n, "%s is too long (%zu items)", what, m);
    double *v = calloc(m, sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s[%zu]", what, i);
        rc = scn_get_num(r, scn_seq_item(r, n, i), w, &v[i]);
        if (rc) {
            free(v);
            return rc;
        }
    }
    *len = (int)m;
    *out = v;
    return CFII_OK;
}

/* A square matrix as a list of rows; *dim receives its order. */
cfii_status scn_get_square(rd *r, yaml_node_t *n, const char *what, int *dim, double **out)
{
    size_t m = 0;
    cfii_status rc = scn_get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0 || m > 1000)
        return scn_err(r, n, "%s must be a non-empty square matrix of at most 1000 rows", what);
    double *a = calloc(m * m, sizeof *a);
    if (!a) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s row %zu", what, i + 1);
        double *row = NULL;
        int len = 0;
        yaml_node_t *rn = scn_seq_item(r, n, i);
        rc = scn_get_numlist(r, rn, w, &len, &row);
        if (!rc && (size_t)len != m)
            rc = scn_err(r, rn, "%s has %d entries, but %s has %zu rows: it must be square", w, len,
                         what, m);
        if (rc) {
            free(row);
            free(a);
            return rc;
        }
        memcpy(a + i * m, row, m * sizeof *a);
        free(row);
    }
    *dim = (int)m;
    *out = a;
    return CFII_OK;
}

/* Frees n expressions and their array. */
void scn_exprs_free(scn_expr *v, size_t n)
{
    for (size_t i = 0; v && i < n; i++)
        free(v[i].src);
    free(v);
}

cfii_status scn_get_exprlist(rd *r, yaml_node_t *n, const char *what, int *len, scn_expr **out)
{
    size_t m = 0;
    cfii_status rc = scn_get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0) return scn_err(r, n, "%s must not be empty", what);
    if (m > 100000) return scn_err(r, n, "%s is too long", what);
    scn_expr *v = calloc(m, sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m && !rc; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s[%zu]", what, i);
        rc = scn_get_expr(r, scn_seq_item(r, n, i), w, &v[i]);
    }
    if (rc) {
        scn_exprs_free(v, m);
        return rc;
    }
    *len = (int)m;
    *out = v;
    return CFII_OK;
}

cfii_status scn_get_choice(rd *r, yaml_node_t *n, const char *what, const char *const *names,
                           int *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return scn_err(r, n, "%s must be one of its names, not %s", what, scn_type_name(n));
    for (int i = 0; names[i]; i++)
        if (!strcmp(names[i], scn_scalar(n))) {
            *out = i;
            return CFII_OK;
        }
    char allowed[512];
    join_keys(names, allowed, sizeof allowed);
    return scn_err(r, n, "%s: unknown value '%s' (allowed: %s)", what, scn_scalar(n), allowed);
}
