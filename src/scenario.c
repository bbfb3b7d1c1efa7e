/*
 * scenario.c: loading and validating a scenario file (libyaml's document API).
 *
 * The file is read whole, hashed (SHA-256, nettle) and parsed into a libyaml
 * document. `--set PATH=VALUE` overrides are applied to that document (a
 * missing key is added, an existing scalar replaced), remembering which nodes
 * came from which override, so that every later message can point at the
 * file's line and column or at the --set argument. The document is then
 * walked section by section into the structs of scenario.h; every mapping is
 * checked for unknown and duplicated keys, every value for its type and range,
 * and every dimension against the others (observer W, C, Gamma, initial
 * states; regressors against initial estimates). Numbers may be written as
 * expressions of the parameters. The Hurwitz conditions of docs/model.md
 * sections 1 and 3 (c_1..c_{n+1} in the sense of the paper's (48), and
 * W - Gamma C of each observer) are checked and reported as warnings.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/scenario.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <nettle/sha2.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

#include "cfii/expr.h"
#include "cfii/linalg.h"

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

#define NULLKEYS 32
#define MAX_FLOW_DEPTH 10000

/* solver.linear_solver's names, in scn_linsol's order. */
static const char *const linsols[] = {"auto", "dense", "klu", "lapack", NULL};
static const char *const vscales[] = {"limit", "state", NULL};
/* A boolean's names, false first. */
static const char *const tf[] = {"false", "true", NULL};

typedef struct rd {
    yaml_document_t doc;
    int have_doc;
    const char *file;
    cfii_msg *msg;
    scn_scenario *s;
    int *set_of; /* per node id (1-based): 1 + override index, or 0 */
    int nset_of;
    expr_symtab *pst; /* parameters, for numbers written as expressions */
    /* The keys that get_map found with a null value, the newest NULLKEYS:
     * where a required one is pointed at (no_value). */
    yaml_node_t *nullkey[NULLKEYS];
    int nnull;
    yaml_node_t *tend_node; /* time.end, for what a warning about the run's end says */
} rd;

/* A gain given as a scalar or as a list (k and c: one value per step). */
typedef struct gspec {
    int given;
    int len; /* 0: scalar */
    double v;
    double *list;
    yaml_node_t *node;
} gspec;

typedef struct gains {
    gspec k, c, eps, gamma, sigma, h, psi, Psi, vartheta, gamma_N;
} gains;

/* ---------------------------------------------------------------- helpers */

static yaml_node_t *node_at(rd *r, int id)
{
    return yaml_document_get_node(&r->doc, id);
}

static int node_id(rd *r, yaml_node_t *n)
{
    return (int)(n - r->doc.nodes.start) + 1;
}

static scn_loc loc_of(rd *r, yaml_node_t *n)
{
    scn_loc l = {0, 0, 0};
    if (!n) return l;
    int id = node_id(r, n);
    if (id >= 1 && id <= r->nset_of && r->set_of[id - 1]) {
        l.set = r->set_of[id - 1];
        return l;
    }
    l.line = (int)n->start_mark.line + 1;
    l.col = (int)n->start_mark.column + 1;
    return l;
}

const char *scn_linsol_name(scn_linsol ls)
{
    return linsols[ls];
}

const char *scn_vscale_name(scn_vscale v)
{
    return vscales[v];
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
        scn_where(r->s, loc_of(r, n), where, sizeof where);
    else
        snprintf(where, sizeof where, "%s", r->file);
    cfii_msgf(r->msg, "%s: %s", where, what);
    return CFII_ESCENARIO;
}

__attribute__((format(printf, 3, 4))) static cfii_status err(rd *r, yaml_node_t *n, const char *fmt,
                                                             ...)
{
    va_list ap;
    va_start(ap, fmt);
    cfii_status rc = errv(r, n, fmt, ap);
    va_end(ap);
    return rc;
}

__attribute__((format(printf, 3, 4))) static cfii_status warn(rd *r, yaml_node_t *n,
                                                              const char *fmt, ...)
{
    char where[1200], what[1600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    scn_where(r->s, loc_of(r, n), where, sizeof where);
    return cfii_warn(&r->s->warnings, "%s: warning: %s", where, what);
}

static const char *scalar(yaml_node_t *n)
{
    return (const char *)n->data.scalar.value;
}

/* A plain empty, "~" or "null" scalar counts as absent. */
static int is_null(yaml_node_t *n)
{
    if (!n) return 1;
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return 0;
    const char *v = scalar(n);
    return !*v || !strcmp(v, "~") || !strcmp(v, "null") || !strcmp(v, "Null") || !strcmp(v, "NULL");
}

static const char *type_name(yaml_node_t *n)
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

static size_t seq_len(yaml_node_t *n)
{
    return (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
}

static yaml_node_t *seq_item(rd *r, yaml_node_t *n, size_t i)
{
    return node_at(r, n->data.sequence.items.start[i]);
}

static size_t map_len(yaml_node_t *n)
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
 * get_map saw it without a value. */
static cfii_status no_value(rd *r, const char *what)
{
    const char *dot = strrchr(what, '.'), *key = dot ? dot + 1 : what;
    const size_t klen = strcspn(key, " ");
    for (int i = r->nnull - 1; i >= 0 && i >= r->nnull - NULLKEYS; i--) {
        yaml_node_t *k = r->nullkey[i % NULLKEYS];
        if (strlen(scalar(k)) == klen && !strncmp(scalar(k), key, klen))
            return err(r, k, "%s needs a value", what);
    }
    return err(r, NULL, "%s needs a value", what);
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
static cfii_status get_map(rd *r, yaml_node_t *n, const char *what, const char *const *keys,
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
        return err(r, n, "%s must be a mapping, not %s", what, type_name(n));
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value);
        if (k->type != YAML_SCALAR_NODE) return err(r, k, "keys of %s must be scalars", what);
        size_t i = 0;
        while (i < nk && strcmp(keys[i], scalar(k)))
            i++;
        if (i == nk) {
            char allowed[1024];
            join_keys(keys, allowed, sizeof allowed);
            return err(r, k, "unknown key '%s' in %s (allowed: %s)", scalar(k), what, allowed);
        }
        if (knodes[i]) {
            scn_loc l = loc_of(r, knodes[i]);
            return err(r, k, "duplicate key '%s' in %s (first given at line %d)", scalar(k), what,
                       l.line);
        }
        knodes[i] = k;
        vals[i] = is_null(v) ? NULL : v;
        if (!vals[i]) {
            /* A key without a value (`k:`, the way a value is lost in an
             * edit, or --set k=) is not taken for the default: only a
             * section may be empty. A required key's reader says so. */
            if (!nullable(what, keys[i]))
                return err(r, loc_of(r, v).set ? v : k,
                           "%s.%s needs a value (to use its default, leave the key out)", what,
                           keys[i]);
            r->nullkey[r->nnull++ % NULLKEYS] = k;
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
static cfii_status check_named_map(rd *r, yaml_node_t *n, const char *what)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_MAPPING_NODE)
        return err(r, n, "%s must be a mapping of names, not %s", what, type_name(n));
    size_t m = map_len(n), dup = 0, first = 0;
    for (size_t i = 0; i < m; i++) {
        yaml_node_t *k = node_at(r, n->data.mapping.pairs.start[i].key);
        if (k->type != YAML_SCALAR_NODE) return err(r, k, "names in %s must be scalars", what);
    }
    if (m < 2) return CFII_OK;
    named *v = malloc(m * sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++)
        v[i] = (named){scalar(node_at(r, n->data.mapping.pairs.start[i].key)), i};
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
    yaml_node_t *k = node_at(r, n->data.mapping.pairs.start[dup].key);
    return err(r, k, "duplicate name '%s' in %s (first given at line %d)", scalar(k), what,
               loc_of(r, node_at(r, n->data.mapping.pairs.start[first].key)).line);
}

static cfii_status get_str(rd *r, yaml_node_t *n, const char *what, char **out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return err(r, n, "%s must be a scalar, not %s", what, type_name(n));
    char *s = cfii_strdup(scalar(n));
    if (!s) return CFII_ENOMEM;
    *out = s;
    return CFII_OK;
}

static cfii_status get_expr(rd *r, yaml_node_t *n, const char *what, scn_expr *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return err(r, n, "%s must be an expression (a scalar), not %s", what, type_name(n));
    if (!*scalar(n)) return err(r, n, "%s: empty expression", what);
    char *s = cfii_strdup(scalar(n));
    if (!s) return CFII_ENOMEM;
    out->src = s;
    out->loc = loc_of(r, n);
    return CFII_OK;
}

/* A number, or an expression of the parameters evaluated now. */
static cfii_status get_num(rd *r, yaml_node_t *n, const char *what, double *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return err(r, n, "%s must be a number, not %s", what, type_name(n));
    const char *v = scalar(n);
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (end != v && *end == 0) {
        if (errno == ERANGE && fabs(x) > 1.0)
            return err(r, n, "%s: %s is out of the range of a double", what, v);
        if (!isfinite(x)) return err(r, n, "%s must be a finite number, not %s", what, v);
        *out = x;
        return CFII_OK;
    }
    if (!*v) return err(r, n, "%s must be a number", what);
    if (n->data.scalar.style == YAML_PLAIN_SCALAR_STYLE &&
        (!strcasecmp(v, ".nan") || !strcasecmp(v, ".inf") || !strcasecmp(v, "-.inf") ||
         !strcasecmp(v, "+.inf")))
        return err(r, n, "%s must be a finite number, not %s", what, v);
    expr *e = NULL;
    cfii_msg m;
    cfii_status rc = expr_compile(v, r->pst, EXPR_PARAM, &e, &m);
    if (rc == CFII_ESCENARIO)
        return err(r, n, "%s must be a number or an expression of the parameters: %s", what,
                   m.text);
    if (rc) return rc;
    x = expr_eval(e);
    expr_free(e);
    if (!isfinite(x)) return err(r, n, "%s: '%s' evaluates to %g, not a finite number", what, v, x);
    *out = x;
    return CFII_OK;
}

static cfii_status get_long(rd *r, yaml_node_t *n, const char *what, long lo, long *out)
{
    double x;
    cfii_status rc = get_num(r, n, what, &x);
    if (rc) return rc;
    if (x != floor(x) || x < (double)lo || x > 1e15)
        return err(r, n, "%s must be a whole number from %ld to 1e15", what, lo);
    *out = (long)x;
    return CFII_OK;
}

/* Requires a sequence; *len receives its length. */
static cfii_status get_seq(rd *r, yaml_node_t *n, const char *what, size_t *len)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SEQUENCE_NODE)
        return err(r, n, "%s must be a list, not %s", what, type_name(n));
    *len = seq_len(n);
    return CFII_OK;
}

static cfii_status get_numlist(rd *r, yaml_node_t *n, const char *what, int *len, double **out)
{
    size_t m = 0;
    cfii_status rc = get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0) return err(r, n, "%s must not be empty", what);
    if (m > 100000) return err(r, n, "%s is too long (%zu items)", what, m);
    double *v = calloc(m, sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s[%zu]", what, i);
        rc = get_num(r, seq_item(r, n, i), w, &v[i]);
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
static cfii_status get_square(rd *r, yaml_node_t *n, const char *what, int *dim, double **out)
{
    size_t m = 0;
    cfii_status rc = get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0 || m > 1000)
        return err(r, n, "%s must be a non-empty square matrix of at most 1000 rows", what);
    double *a = calloc(m * m, sizeof *a);
    if (!a) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s row %zu", what, i + 1);
        double *row = NULL;
        int len = 0;
        yaml_node_t *rn = seq_item(r, n, i);
        rc = get_numlist(r, rn, w, &len, &row);
        if (!rc && (size_t)len != m)
            rc = err(r, rn, "%s has %d entries, but %s has %zu rows: it must be square", w, len,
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
static void exprs_free(scn_expr *v, size_t n)
{
    for (size_t i = 0; v && i < n; i++)
        free(v[i].src);
    free(v);
}

static cfii_status get_exprlist(rd *r, yaml_node_t *n, const char *what, int *len, scn_expr **out)
{
    size_t m = 0;
    cfii_status rc = get_seq(r, n, what, &m);
    if (rc) return rc;
    if (m == 0) return err(r, n, "%s must not be empty", what);
    if (m > 100000) return err(r, n, "%s is too long", what);
    scn_expr *v = calloc(m, sizeof *v);
    if (!v) return CFII_ENOMEM;
    for (size_t i = 0; i < m && !rc; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s[%zu]", what, i);
        rc = get_expr(r, seq_item(r, n, i), w, &v[i]);
    }
    if (rc) {
        exprs_free(v, m);
        return rc;
    }
    *len = (int)m;
    *out = v;
    return CFII_OK;
}

static cfii_status get_choice(rd *r, yaml_node_t *n, const char *what, const char *const *names,
                              int *out)
{
    if (!n) return no_value(r, what);
    if (n->type != YAML_SCALAR_NODE)
        return err(r, n, "%s must be one of its names, not %s", what, type_name(n));
    for (int i = 0; names[i]; i++)
        if (!strcmp(names[i], scalar(n))) {
            *out = i;
            return CFII_OK;
        }
    char allowed[512];
    join_keys(names, allowed, sizeof allowed);
    return err(r, n, "%s: unknown value '%s' (allowed: %s)", what, scalar(n), allowed);
}

static cfii_status check_pos(rd *r, yaml_node_t *n, const char *what, double v)
{
    if (!(v > 0)) return err(r, n, "%s must be positive (got %g)", what, v);
    return CFII_OK;
}

static cfii_status check_nonneg(rd *r, yaml_node_t *n, const char *what, double v)
{
    if (!(v >= 0)) return err(r, n, "%s must not be negative (got %g)", what, v);
    return CFII_OK;
}

/* --------------------------------------------------------------- overrides */

void scn_free_parts(char **parts, size_t n)
{
    if (!parts) return;
    for (size_t i = 0; i < n; i++)
        free(parts[i]);
    free(parts);
}

cfii_status scn_parse_set(const char *arg, char ***parts, size_t *nparts, char **value,
                          cfii_msg *msg)
{
    cfii_status rc = CFII_EUSAGE;
    char **p = NULL, *val = NULL, *path = NULL;
    size_t n = 0;
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg) {
        cfii_msgf(msg, "--set %s: expected PATH=VALUE, for example controller.tau=0.5", arg);
        goto out;
    }
    rc = CFII_ENOMEM;
    path = malloc((size_t)(eq - arg) + 1);
    val = cfii_strdup(eq + 1);
    if (!path || !val) goto out;
    memcpy(path, arg, (size_t)(eq - arg));
    path[eq - arg] = 0;
    size_t cap = 1;
    for (const char *c = path; *c; c++)
        cap += *c == '.';
    p = calloc(cap, sizeof *p);
    if (!p) goto out;
    for (char *tok = path, *dot;; tok = dot + 1) {
        dot = strchr(tok, '.');
        if (dot) *dot = 0;
        if (!*tok) {
            cfii_msgf(msg, "--set %s: empty component in the path", arg);
            rc = CFII_EUSAGE;
            goto out;
        }
        if (!(p[n++] = cfii_strdup(tok))) goto out;
        if (!dot) break;
    }
    *parts = p;
    *nparts = n;
    *value = val;
    p = NULL;
    val = NULL;
    rc = CFII_OK;
out:
    scn_free_parts(p, n);
    free(val);
    free(path);
    return rc;
}

static int add_scalar(rd *r, const char *v)
{
    return yaml_document_add_scalar(&r->doc, NULL, (yaml_char_t *)v, (int)strlen(v),
                                    YAML_PLAIN_SCALAR_STYLE);
}

static int too_deep(const unsigned char *buf, size_t len, size_t *line, size_t *col);

/* Copies node id of document from, with everything under it, into r's
 * document; the new node's id, or 0 when out of memory. */
static int copy_node(rd *r, yaml_document_t *from, int id)
{
    yaml_node_t *n = yaml_document_get_node(from, id);
    if (n->type == YAML_SCALAR_NODE)
        return yaml_document_add_scalar(&r->doc, NULL, n->data.scalar.value,
                                        (int)n->data.scalar.length, n->data.scalar.style);
    if (n->type == YAML_SEQUENCE_NODE) {
        int sid = yaml_document_add_sequence(&r->doc, NULL, YAML_FLOW_SEQUENCE_STYLE);
        for (yaml_node_item_t *it = n->data.sequence.items.start;
             sid && it < n->data.sequence.items.top; it++) {
            int c = copy_node(r, from, *it);
            if (!c || !yaml_document_append_sequence_item(&r->doc, sid, c)) return 0;
        }
        return sid;
    }
    int mid = yaml_document_add_mapping(&r->doc, NULL, YAML_FLOW_MAPPING_STYLE);
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; mid && p < n->data.mapping.pairs.top;
         p++) {
        int k = copy_node(r, from, p->key), v = k ? copy_node(r, from, p->value) : 0;
        if (!v || !yaml_document_append_mapping_pair(&r->doc, mid, k, v)) return 0;
    }
    return mid;
}

/* The node of an override's value: a list or a mapping when it is written
 * in YAML's flow form ([4, 6, 4, 1], {k: 5}), else the scalar itself. Its
 * id, or 0 with *rc and the message set. */
static int add_value(rd *r, const char *arg, const char *value, cfii_status *rc)
{
    if (value[0] != '[' && value[0] != '{') {
        int id = add_scalar(r, value);
        if (!id) *rc = CFII_ENOMEM;
        return id;
    }
    size_t dl, dc, len = strlen(value);
    if (too_deep((const unsigned char *)value, len, &dl, &dc)) {
        cfii_msgf(r->msg, "--set %s: nested deeper than %d levels", arg, MAX_FLOW_DEPTH);
        *rc = CFII_ESCENARIO;
        return 0;
    }
    yaml_parser_t p;
    yaml_document_t d;
    int id = 0;
    if (!yaml_parser_initialize(&p)) {
        *rc = CFII_ENOMEM;
        return 0;
    }
    yaml_parser_set_input_string(&p, (const unsigned char *)value, len);
    if (!yaml_parser_load(&p, &d)) {
        cfii_msgf(r->msg, "--set %s: the value is not a YAML list or mapping: %s at character %zu",
                  arg, p.problem ? p.problem : "malformed", p.problem_mark.index + 1);
        *rc = p.error == YAML_MEMORY_ERROR ? CFII_ENOMEM : CFII_ESCENARIO;
    } else {
        yaml_node_t *root = yaml_document_get_root_node(&d);
        if (root && !(id = copy_node(r, &d, (int)(root - d.nodes.start) + 1))) *rc = CFII_ENOMEM;
        yaml_document_delete(&d);
    }
    yaml_parser_delete(&p);
    return id;
}

/* How many mapping values and sequence items refer to node id: more than one
 * when the node is an anchor's, reached again through an alias. */
static int refs_to(rd *r, int id)
{
    int n = 0;
    for (yaml_node_t *m = r->doc.nodes.start; m < r->doc.nodes.top; m++) {
        if (m->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *p = m->data.mapping.pairs.start; p < m->data.mapping.pairs.top;
                 p++)
                n += p->value == id;
        } else if (m->type == YAML_SEQUENCE_NODE) {
            for (yaml_node_item_t *it = m->data.sequence.items.start;
                 it < m->data.sequence.items.top; it++)
                n += *it == id;
        }
    }
    return n;
}

/* Copy on write: when the mapping or sequence at *slot is shared through an
 * alias, *slot gets a copy of its own (of the node only, its members stay
 * shared until a later step copies them), so that an override changes the
 * path it names and no other. The copy keeps the original's place in the
 * file for messages; its id goes to *copy (0 when nothing was copied). */
static cfii_status unshare(rd *r, int *slot, int *copy)
{
    *copy = 0;
    yaml_node_t *n = node_at(r, *slot);
    if ((n->type != YAML_MAPPING_NODE && n->type != YAML_SEQUENCE_NODE) || refs_to(r, *slot) < 2)
        return CFII_OK;
    int orig = *slot, map = n->type == YAML_MAPPING_NODE;
    int id = map ? yaml_document_add_mapping(&r->doc, NULL, n->data.mapping.style)
                 : yaml_document_add_sequence(&r->doc, NULL, n->data.sequence.style);
    if (!id) return CFII_ENOMEM;
    n = node_at(r, orig); /* adding a node may have moved the array */
    size_t len = map ? map_len(n) : seq_len(n);
    for (size_t i = 0; i < len; i++) {
        n = node_at(r, orig);
        int ok =
            map ? yaml_document_append_mapping_pair(&r->doc, id, n->data.mapping.pairs.start[i].key,
                                                    n->data.mapping.pairs.start[i].value)
                : yaml_document_append_sequence_item(&r->doc, id, n->data.sequence.items.start[i]);
        if (!ok) return CFII_ENOMEM;
    }
    n = node_at(r, orig);
    node_at(r, id)->start_mark = n->start_mark;
    node_at(r, id)->end_mark = n->end_mark;
    *slot = id;
    *copy = id;
    return CFII_OK;
}

/* Applies one override to the document, adding keys that are not there. */
static cfii_status apply_set(rd *r, int which, const char *arg)
{
    char **parts = NULL, *value = NULL;
    size_t np = 0;
    int *copies = NULL; /* ids of the nodes unshare copied, at most one per step */
    size_t ncopies = 0;
    cfii_status rc = scn_parse_set(arg, &parts, &np, &value, r->msg);
    if (rc) return rc == CFII_EUSAGE ? CFII_ESCENARIO : rc;
    rc = CFII_ENOMEM;
    if (!(copies = calloc(np, sizeof *copies))) goto out;
    rc = CFII_ESCENARIO;
    yaml_node_t *root = yaml_document_get_root_node(&r->doc);
    if (!root) {
        cfii_msgf(r->msg, "--set %s: the scenario is empty", arg);
        goto out;
    }
    int cur = node_id(r, root);
    for (size_t i = 0; i < np; i++) {
        int last = i + 1 == np;
        yaml_node_t *n = node_at(r, cur);
        int *slot = NULL; /* where the id of the next node is stored */
        if (n->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top;
                 p++) {
                yaml_node_t *k = node_at(r, p->key);
                if (k->type == YAML_SCALAR_NODE && !strcmp(scalar(k), parts[i])) slot = &p->value;
            }
            if (!slot || (is_null(node_at(r, *slot)) && !last)) {
                /* Missing (or null): add a mapping, or the scalar itself. */
                int kid = add_scalar(r, parts[i]);
                int vid = !kid ? 0
                          : last
                              ? add_value(r, arg, value, &rc)
                              : yaml_document_add_mapping(&r->doc, NULL, YAML_BLOCK_MAPPING_STYLE);
                if (!kid || !vid) {
                    if (!kid || !last) rc = CFII_ENOMEM;
                    goto out;
                }
                if (slot) {
                    *slot = vid;
                } else if (!yaml_document_append_mapping_pair(&r->doc, cur, kid, vid)) {
                    rc = CFII_ENOMEM;
                    goto out;
                }
                cur = vid;
                continue;
            }
        } else if (n->type == YAML_SEQUENCE_NODE) {
            char *end;
            long idx = strtol(parts[i], &end, 10);
            size_t len = seq_len(n);
            if (*end || end == parts[i] || idx < 0 || (size_t)idx >= len) {
                cfii_msgf(r->msg, "--set %s: '%s' is not an index of a list of %zu items", arg,
                          parts[i], len);
                goto out;
            }
            slot = &n->data.sequence.items.start[idx];
        } else {
            cfii_msgf(r->msg, "--set %s: '%s' is a scalar, it has no member '%s'", arg,
                      i ? parts[i - 1] : "the scenario", parts[i]);
            goto out;
        }
        if (last) {
            /* A list or mapping is replaced by one written in brackets. */
            if (node_at(r, *slot)->type != YAML_SCALAR_NODE && value[0] != '[' && value[0] != '{') {
                cfii_msgf(r->msg,
                          "--set %s: '%s' is %s: give the new one in brackets ([...] for a "
                          "list, {...} for a mapping)",
                          arg, parts[i], type_name(node_at(r, *slot)));
                goto out;
            }
            int vid = add_value(r, arg, value, &rc);
            if (!vid) goto out;
            *slot = vid; /* slots live in the parent's own array, which adding nodes keeps */
            cur = vid;
        } else {
            if ((rc = unshare(r, slot, &copies[ncopies]))) goto out;
            ncopies += copies[ncopies] != 0;
            rc = CFII_ESCENARIO;
            cur = *slot;
        }
    }
    /* Mark every node this override created, but for the copies, which are
     * the file's own nodes. */
    {
        int total = (int)(r->doc.nodes.top - r->doc.nodes.start);
        int *so = realloc(r->set_of, sizeof(int) * (size_t)total);
        if (!so) {
            rc = CFII_ENOMEM;
            goto out;
        }
        for (int i = r->nset_of; i < total; i++)
            so[i] = which + 1;
        for (size_t i = 0; i < ncopies; i++)
            so[copies[i] - 1] = 0;
        r->set_of = so;
        r->nset_of = total;
    }
    rc = CFII_OK;
out:
    free(copies);
    scn_free_parts(parts, np);
    free(value);
    return rc;
}

/* ------------------------------------------------------------------ gains */

static cfii_status read_gspec(rd *r, yaml_node_t *n, const char *what, int listable, gspec *g)
{
    if (!n) return CFII_OK;
    cfii_status rc;
    free(g->list);
    *g = (gspec){.given = 1, .node = n};
    if (n->type == YAML_SEQUENCE_NODE && listable)
        return get_numlist(r, n, what, &g->len, &g->list);
    if ((rc = get_num(r, n, what, &g->v))) return rc;
    return CFII_OK;
}

static const char *const gain_keys[] = {"k",   "c",   "eps",      "gamma",   "sigma", "h",
                                        "psi", "Psi", "vartheta", "gamma_N", NULL};

/* Reads the gain keys present in vals (in gain_keys order) over g. */
static cfii_status read_gains(rd *r, yaml_node_t **vals, const char *where, gains *g)
{
    gspec *slots[] = {&g->k, &g->c,   &g->eps, &g->gamma,    &g->sigma,
                      &g->h, &g->psi, &g->Psi, &g->vartheta, &g->gamma_N};
    for (int i = 0; gain_keys[i]; i++) {
        char w[256];
        snprintf(w, sizeof w, "%s.%s", where, gain_keys[i]);
        cfii_status rc = read_gspec(r, vals[i], w, i <= 1, slots[i]);
        if (rc) return rc;
    }
    return CFII_OK;
}

static void gains_free(gains *g)
{
    gspec *slots[] = {&g->k, &g->c,   &g->eps, &g->gamma,    &g->sigma,
                      &g->h, &g->psi, &g->Psi, &g->vartheta, &g->gamma_N};
    for (size_t i = 0; i < sizeof slots / sizeof *slots; i++)
        free(slots[i]->list);
}

/* Copies a gain set; lists are duplicated. */
static cfii_status gains_copy(const gains *src, gains *dst)
{
    *dst = *src;
    dst->k.list = dst->c.list = NULL;
    gspec *d[] = {&dst->k, &dst->c};
    const gspec *from[] = {&src->k, &src->c};
    for (int i = 0; i < 2; i++) {
        if (!from[i]->list) continue;
        if (!(d[i]->list = malloc(sizeof(double) * (size_t)from[i]->len))) {
            gains_free(dst);
            return CFII_ENOMEM;
        }
        memcpy(d[i]->list, from[i]->list, sizeof(double) * (size_t)from[i]->len);
    }
    return CFII_OK;
}

/* Value of step i (0-based) of a gain that may be a list of n+1. */
static cfii_status gspec_at(rd *r, const gspec *g, int n1, int i, const char *what, double dflt,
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
        return err(r, g->node, "%s has %d values, but the subsystem has %d steps (n+1)", what,
                   g->len, n1);
    *out = g->list[i];
    return CFII_OK;
}

static double gscalar(const gspec *g, double dflt)
{
    return g->given ? g->v : dflt;
}

/* ------------------------------------------------------------- sections */

static cfii_status read_parameters(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = check_named_map(r, n, "parameters");
    if (rc) return rc;
    size_t m = map_len(n);
    if (!m) return CFII_OK;
    s->params = calloc(m, sizeof *s->params);
    if (!s->params) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value);
        scn_param *sp = &s->params[i];
        if (!(sp->name = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        s->nparam = i + 1;
        sp->loc = loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "parameter '%s'", sp->name);
        if (is_null(v)) return err(r, k, "%s has no value", w);
        if ((rc = get_num(r, v, w, &sp->value))) return rc;
        cfii_msg m2;
        rc = expr_symtab_add(r->pst, sp->name, &sp->value, EXPR_PARAM, &m2);
        if (rc == CFII_ESCENARIO) return err(r, k, "%s", m2.text);
        if (rc) return rc;
    }
    return CFII_OK;
}

static cfii_status read_state_map(rd *r, yaml_node_t *n, const char *what, size_t *count,
                                  scn_state **out)
{
    static const char *const keys[] = {"init", "rate", NULL};
    cfii_status rc = check_named_map(r, n, what);
    if (rc) return rc;
    size_t m = map_len(n);
    if (!m) return err(r, n, "%s must name at least one state", what);
    scn_state *st = calloc(m, sizeof *st);
    if (!st) return CFII_ENOMEM;
    *out = st;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value), *vals[2];
        if (!(st[i].name = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        *count = i + 1;
        st[i].loc = loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "state '%s'", st[i].name);
        if (is_null(v)) return err(r, k, "%s needs init and rate", w);
        if ((rc = get_map(r, v, w, keys, vals))) return rc;
        if (vals[0] && (rc = get_num(r, vals[0], "init", &st[i].init))) return rc;
        if (!vals[1]) return err(r, v, "%s: missing required key 'rate'", w);
        if ((rc = get_expr(r, vals[1], "rate", &st[i].rate))) return rc;
    }
    return CFII_OK;
}

static cfii_status read_plant(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"states", "inputs", NULL};
    static const char *const ikeys[] = {"limit", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[2];
    cfii_status rc = get_map(r, n, "plant", keys, vals);
    if (rc) return rc;
    if (!vals[0]) return err(r, n, "plant: missing required key 'states'");
    if (!vals[1]) return err(r, n, "plant: missing required key 'inputs'");
    if ((rc = read_state_map(r, vals[0], "plant.states", &s->nstate, &s->states))) return rc;
    yaml_node_t *in = vals[1];
    if ((rc = check_named_map(r, in, "plant.inputs"))) return rc;
    size_t m = map_len(in);
    if (!m) return err(r, in, "plant.inputs must name at least one input");
    if (!(s->inputs = calloc(m, sizeof *s->inputs))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &in->data.mapping.pairs.start[i];
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value), *iv[1];
        scn_input *u = &s->inputs[i];
        if (!(u->name = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        s->ninput = i + 1;
        u->loc = loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "input '%s'", u->name);
        if (is_null(v)) return err(r, k, "%s needs a limit", w);
        if ((rc = get_map(r, v, w, ikeys, iv))) return rc;
        if (!iv[0]) return err(r, v, "%s: missing required key 'limit' (the saturation uM)", w);
        if ((rc = get_num(r, iv[0], "limit", &u->limit))) return rc;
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
    if (is_null(v) || v->type != YAML_MAPPING_NODE)
        return err(r, is_null(v) ? k : v,
                   "%s must be a mapping (linear: W, C, init, varpi; "
                   "general: states, output)",
                   w);
    int linear = 0, general = 0;
    for (yaml_node_pair_t *p = v->data.mapping.pairs.start; p < v->data.mapping.pairs.top; p++) {
        const char *key = scalar(node_at(r, p->key));
        linear |= !strcmp(key, "W");
        general |= !strcmp(key, "states");
    }
    if (linear == general)
        return err(r, v, "%s: give either W (a linear exosystem) or states (a general one)", w);
    if (linear) {
        yaml_node_t *vals[4];
        d->kind = SCN_DIST_LINEAR;
        if ((rc = get_map(r, v, w, lkeys, vals))) return rc;
        if ((rc = get_square(r, vals[0], "W", &d->r, &d->W))) return rc;
        if (!vals[1]) return err(r, v, "%s: missing required key 'C'", w);
        int len;
        if ((rc = get_numlist(r, vals[1], "C", &len, &d->C))) return rc;
        if (len != d->r)
            return err(r, vals[1], "C has %d entries, but W is %dx%d", len, d->r, d->r);
        if (vals[2]) {
            if ((rc = get_numlist(r, vals[2], "init", &len, &d->init))) return rc;
            if (len != d->r)
                return err(r, vals[2], "init has %d entries, but W is %dx%d", len, d->r, d->r);
        } else if (!(d->init = calloc((size_t)d->r, sizeof *d->init))) {
            return CFII_ENOMEM;
        }
        if (vals[3]) {
            /* Kept only at the right length: dist_free frees r entries. */
            scn_expr *varpi = NULL;
            if ((rc = get_exprlist(r, vals[3], "varpi", &len, &varpi))) return rc;
            if (len != d->r) {
                exprs_free(varpi, (size_t)len);
                return err(r, vals[3], "varpi has %d entries, but W is %dx%d", len, d->r, d->r);
            }
            d->varpi = varpi;
        }
        return CFII_OK;
    }
    yaml_node_t *vals[2];
    d->kind = SCN_DIST_GENERAL;
    if ((rc = get_map(r, v, w, gkeys, vals))) return rc;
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
    if (!vals[1]) return err(r, v, "%s: missing required key 'output' (an expression)", w);
    return get_expr(r, vals[1], "output", &d->output);
}

static cfii_status read_disturbances(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = check_named_map(r, n, "disturbances");
    if (rc) return rc;
    size_t m = map_len(n);
    if (!m) return CFII_OK;
    if (!(s->dists = calloc(m, sizeof *s->dists))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = node_at(r, p->key);
        scn_dist *d = &s->dists[i];
        if (!(d->name = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        s->ndist = i + 1;
        d->loc = loc_of(r, k);
        if ((rc = read_dist(r, k, node_at(r, p->value), d))) return rc;
    }
    return CFII_OK;
}

static cfii_status read_signals(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    cfii_status rc = check_named_map(r, n, "signals");
    if (rc) return rc;
    size_t m = map_len(n);
    if (!m) return CFII_OK;
    if (!(s->signals = calloc(m, sizeof *s->signals))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value);
        scn_signal *g = &s->signals[i];
        if (!(g->name = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        s->nsignal = i + 1;
        g->loc = loc_of(r, k);
        char w[256];
        snprintf(w, sizeof w, "signal '%.200s'", g->name);
        if (is_null(v)) return err(r, k, "%s has no expression", w);
        if ((rc = get_expr(r, v, w, &g->expr))) return rc;
    }
    return CFII_OK;
}

/* controller.inertia: the m x m input-inertia matrix of docs/model.md section 6. */
static cfii_status read_inertia(rd *r, yaml_node_t *n)
{
    scn_scenario *s = r->s;
    int dim = 0;
    cfii_status rc = get_square(r, n, "controller.inertia", &dim, &s->inertia);
    if (rc) return rc;
    if ((size_t)dim != s->nsub)
        return err(r, n, "controller.inertia is %dx%d, but there are %zu subsystems", dim, dim,
                   s->nsub);
    double mx = 0;
    for (int i = 0; i < dim * dim; i++)
        mx = fmax(mx, fabs(s->inertia[i]));
    for (int i = 0; i < dim; i++)
        for (int j = 0; j < i; j++)
            if (fabs(s->inertia[i * dim + j] - s->inertia[j * dim + i]) > 1e-12 * mx)
                return err(
                    r, n, "controller.inertia must be symmetric: M[%d][%d] = %g but M[%d][%d] = %g",
                    i + 1, j + 1, s->inertia[i * dim + j], j + 1, i + 1, s->inertia[j * dim + i]);
    if (!(s->inertia_inv = malloc(sizeof(double) * (size_t)(dim * dim)))) return CFII_ENOMEM;
    rc = la_spd_inverse(s->inertia, dim, s->inertia_inv);
    if (rc == CFII_ESCENARIO)
        return err(r, n,
                   "controller.inertia must be positive definite (its Cholesky "
                   "factorisation fails)");
    return rc;
}

static cfii_status hurwitz_warn(rd *r, yaml_node_t *at, const double *A, int dim, const char *what)
{
    double mr;
    cfii_status rc = la_max_real_eig(A, dim, &mr);
    if (rc == CFII_ESCENARIO) return warn(r, at, "%s: eigenvalues could not be computed", what);
    if (rc) return rc;
    if (mr >= 0)
        return warn(r, at, "%s is not Hurwitz (largest real part of its eigenvalues: %g)", what,
                    mr);
    return CFII_OK;
}

static cfii_status read_observer(rd *r, yaml_node_t *n, const char *where, scn_channel *c)
{
    static const char *const keys[] = {"W", "C", "Gamma", "etahf0", NULL};
    yaml_node_t *vals[4];
    char w[300];
    snprintf(w, sizeof w, "%.250s.disturbance", where);
    cfii_status rc = get_map(r, n, w, keys, vals);
    if (rc) return rc;
    if (!vals[0]) return err(r, n, "%s: missing required key 'W'", w);
    if (!vals[1]) return err(r, n, "%s: missing required key 'C'", w);
    if (!vals[2]) return err(r, n, "%s: missing required key 'Gamma'", w);
    int len;
    if ((rc = get_square(r, vals[0], "W", &c->r, &c->W))) return rc;
    if ((rc = get_numlist(r, vals[1], "C", &len, &c->C))) return rc;
    if (len != c->r) return err(r, vals[1], "C has %d entries, but W is %dx%d", len, c->r, c->r);
    if ((rc = get_numlist(r, vals[2], "Gamma", &len, &c->Gamma))) return rc;
    if (len != c->r)
        return err(r, vals[2], "Gamma has %d entries, but W is %dx%d", len, c->r, c->r);
    if (vals[3]) {
        if ((rc = get_numlist(r, vals[3], "etahf0", &len, &c->etahf0))) return rc;
        if (len != c->r)
            return err(r, vals[3], "etahf0 has %d entries, but W is %dx%d", len, c->r, c->r);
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
    rc = hurwitz_warn(r, n, A, c->r, what);
    free(A);
    return rc;
}

static cfii_status read_channel(rd *r, yaml_node_t *n, const char *where, const gains *g,
                                scn_channel *c, int i, int n1)
{
    static const char *const keys[] = {"state", "phi",   "thhat0", "f", "disturbance",
                                       "k",     "gamma", "sigma",  NULL};
    yaml_node_t *vals[8];
    cfii_status rc = get_map(r, n, where, keys, vals);
    if (rc) return rc;
    c->loc = loc_of(r, n);
    if (!vals[0]) return err(r, n, "%s: missing required key 'state' (the measured x)", where);
    if ((rc = get_expr(r, vals[0], "state", &c->state))) return rc;
    if (vals[1] && (rc = get_exprlist(r, vals[1], "phi", &c->q, &c->phi))) return rc;
    if (vals[2]) {
        int len;
        if ((rc = get_numlist(r, vals[2], "thhat0", &len, &c->thhat0))) return rc;
        if (len != c->q)
            return err(r, vals[2],
                       "thhat0 has %d entries, but phi has %d (one estimate per "
                       "regressor entry)",
                       len, c->q);
    } else if (c->q && !(c->thhat0 = calloc((size_t)c->q, sizeof *c->thhat0))) {
        return CFII_ENOMEM;
    }
    if (vals[3] && (rc = get_expr(r, vals[3], "f", &c->f))) return rc;
    if (vals[4] && (rc = read_observer(r, vals[4], where, c))) return rc;
    char w[300];
    snprintf(w, sizeof w, "%.250s.k", where);
    if ((rc = gspec_at(r, &g->k, n1, i, w, DEF_K, &c->k))) return rc;
    c->gamma = gscalar(&g->gamma, DEF_GAMMA);
    c->sigma = gscalar(&g->sigma, DEF_SIGMA);
    if (vals[5] && (rc = get_num(r, vals[5], "k", &c->k))) return rc;
    if (vals[6] && (rc = get_num(r, vals[6], "gamma", &c->gamma))) return rc;
    if (vals[7] && (rc = get_num(r, vals[7], "sigma", &c->sigma))) return rc;
    yaml_node_t *at = vals[5] ? vals[5] : g->k.node ? g->k.node : n;
    if ((rc = check_pos(r, at, "k", c->k))) return rc;
    at = vals[6] ? vals[6] : g->gamma.node ? g->gamma.node : n;
    if ((rc = check_pos(r, at, "gamma", c->gamma))) return rc;
    at = vals[7] ? vals[7] : g->sigma.node ? g->sigma.node : n;
    return check_nonneg(r, at, "sigma", c->sigma);
}

static cfii_status read_subsystem(rd *r, yaml_node_t *n, size_t idx, const gains *defaults)
{
    /* The subsystem keys, then the gain keys (same order as gain_keys). */
    static const char *const keys[] = {
        "name",  "input", "yr", "yr_dot", "channels", "chihat0",  "k",       "c", "eps",
        "gamma", "sigma", "h",  "psi",    "Psi",      "vartheta", "gamma_N", NULL};
    scn_scenario *s = r->s;
    scn_subsystem *sub = &s->subs[idx];
    yaml_node_t *vals[16];
    char where[256];
    snprintf(where, sizeof where, "controller.subsystems[%zu]", idx);
    cfii_status rc = get_map(r, n, where, keys, vals);
    if (rc) return rc;
    sub->loc = loc_of(r, n);
    if (!vals[0]) return err(r, n, "%s: missing required key 'name'", where);
    if ((rc = get_str(r, vals[0], "name", &sub->name))) return rc;
    if (!expr_name_ok(sub->name))
        return err(r, vals[0], "subsystem name '%s' must be an identifier (letters, digits, _)",
                   sub->name);
    for (size_t j = 0; j < idx; j++)
        if (!strcmp(s->subs[j].name, sub->name))
            return err(r, vals[0], "duplicate subsystem name '%s'", sub->name);
    snprintf(where, sizeof where, "subsystem '%s'", sub->name);
    if (!vals[1]) return err(r, n, "%s: missing required key 'input'", where);
    sub->input = -1;
    if (vals[1]->type == YAML_SCALAR_NODE)
        for (size_t j = 0; j < s->ninput; j++)
            if (!strcmp(s->inputs[j].name, scalar(vals[1]))) sub->input = (int)j;
    if (sub->input < 0)
        return err(r, vals[1], "%s: '%s' is not a plant input", where,
                   vals[1]->type == YAML_SCALAR_NODE ? scalar(vals[1]) : "?");
    for (size_t j = 0; j < idx; j++)
        if (s->subs[j].input == sub->input)
            return err(r, vals[1], "%s: input '%s' is already driven by subsystem '%s'", where,
                       s->inputs[sub->input].name, s->subs[j].name);
    if (!vals[2]) return err(r, n, "%s: missing required key 'yr' (the reference)", where);
    if (!vals[3]) return err(r, n, "%s: missing required key 'yr_dot' (its derivative)", where);
    if ((rc = get_expr(r, vals[2], "yr", &sub->yr))) return rc;
    if ((rc = get_expr(r, vals[3], "yr_dot", &sub->yr_dot))) return rc;
    if (!vals[4]) return err(r, n, "%s: missing required key 'channels'", where);
    size_t nch = 0;
    if ((rc = get_seq(r, vals[4], "channels", &nch))) return rc;
    if (nch == 0 || nch > 1000)
        return err(r, vals[4], "%s: channels must list 1 to 1000 channels", where);
    sub->n = (int)nch;
    if (vals[5] && (rc = get_num(r, vals[5], "chihat0", &sub->chihat0))) return rc;

    gains g;
    if ((rc = gains_copy(defaults, &g))) return rc;
    rc = read_gains(r, vals + 6, where, &g);
    int n1 = sub->n + 1;
    if (!rc && !(sub->c = calloc((size_t)n1, sizeof *sub->c))) rc = CFII_ENOMEM;
    if (!rc && !(sub->ch = calloc(nch, sizeof *sub->ch))) rc = CFII_ENOMEM;
    char w[300];
    snprintf(w, sizeof w, "%s: c", where);
    for (int i = 0; i < n1 && !rc; i++)
        rc = gspec_at(r, &g.c, n1, i, w, DEF_C, &sub->c[i]);
    snprintf(w, sizeof w, "%s: k", where);
    if (!rc) rc = gspec_at(r, &g.k, n1, sub->n, w, DEF_K, &sub->k_last);
    for (size_t i = 0; i < nch && !rc; i++) {
        char cw[300];
        snprintf(cw, sizeof cw, "%s channel %zu", where, i + 1);
        rc = read_channel(r, seq_item(r, vals[4], i), cw, &g, &sub->ch[i], (int)i, n1);
    }
    if (!rc) {
        sub->eps = gscalar(&g.eps, DEF_EPS);
        sub->h = gscalar(&g.h, DEF_H);
        sub->psi = gscalar(&g.psi, DEF_PSI);
        sub->Psi = gscalar(&g.Psi, DEF_PSIBIG);
        sub->vartheta = gscalar(&g.vartheta, DEF_VARTHETA);
        sub->gamma_N = gscalar(&g.gamma_N, sub->psi);
        yaml_node_t *at;
#define AT(x) ((x).node ? (x).node : n)
        at = AT(g.eps);
        if (!(sub->eps > 1)) rc = err(r, at, "%s: eps must be > 1 (got %g)", where, sub->eps);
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
                snprintf(w, sizeof w, "%s: c_1..c_%d (the matrix A of (48))", where, n1);
                rc = hurwitz_warn(r, AT(g.c), A, n1, w);
                free(A);
            }
        }
#undef AT
    }
    gains_free(&g);
    return rc;
}

static cfii_status read_controller(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"adaptation", "last_step",  "tau",     "tau_alpha",
                                       "defaults",   "subsystems", "inertia", NULL};
    static const char *const adapt[] = {"ii", "lyapunov", NULL};
    static const char *const last[] = {"bounding", "nussbaum", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[7];
    cfii_status rc = get_map(r, n, "controller", keys, vals);
    if (rc) return rc;
    int v = 0;
    if (vals[0]) {
        if ((rc = get_choice(r, vals[0], "controller.adaptation", adapt, &v))) return rc;
        s->adaptation = (scn_adaptation)v;
    }
    if (vals[1]) {
        if ((rc = get_choice(r, vals[1], "controller.last_step", last, &v))) return rc;
        s->last_step = (scn_last_step)v;
    }
    s->tau = 1.0;
    s->tau_alpha = 0.01;
    if (vals[2] && (rc = get_num(r, vals[2], "controller.tau", &s->tau))) return rc;
    if (vals[2] && (rc = check_pos(r, vals[2], "controller.tau", s->tau))) return rc;
    if (vals[3] && (rc = get_num(r, vals[3], "controller.tau_alpha", &s->tau_alpha))) return rc;
    if (vals[3] && (rc = check_pos(r, vals[3], "controller.tau_alpha", s->tau_alpha))) return rc;
    gains g = {0};
    if (vals[4]) {
        yaml_node_t *gv[11];
        if ((rc = get_map(r, vals[4], "controller.defaults", gain_keys, gv))) return rc;
        rc = read_gains(r, gv, "controller.defaults", &g);
    }
    if (!rc && !vals[5]) rc = err(r, n, "controller: missing required key 'subsystems'");
    size_t m = 0;
    if (!rc) rc = get_seq(r, vals[5], "controller.subsystems", &m);
    if (!rc && (m == 0 || m > 10000))
        rc = err(r, vals[5], "controller.subsystems must list 1 to 10000 subsystems");
    if (!rc && !(s->subs = calloc(m, sizeof *s->subs))) rc = CFII_ENOMEM;
    for (size_t i = 0; i < m && !rc; i++) {
        s->nsub = i + 1;
        rc = read_subsystem(r, seq_item(r, vals[5], i), i, &g);
    }
    gains_free(&g);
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

static cfii_status read_time(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"start", "end", "step", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[3];
    cfii_status rc = get_map(r, n, "time", keys, vals);
    if (rc) return rc;
    s->t0 = 0;
    s->dt = 0.01;
    if (vals[0] && (rc = get_num(r, vals[0], "time.start", &s->t0))) return rc;
    if (!vals[1]) return err(r, n, "time: missing required key 'end'");
    if ((rc = get_num(r, vals[1], "time.end", &s->tend))) return rc;
    r->tend_node = vals[1];
    if (!(s->tend > s->t0))
        return err(r, vals[1], "time.end (%g) must be after time.start (%g)", s->tend, s->t0);
    if (vals[2] && (rc = get_num(r, vals[2], "time.step", &s->dt))) return rc;
    if ((rc = check_pos(r, vals[2] ? vals[2] : n, "time.step", s->dt))) return rc;
    s->settle = s->t0 + 0.5 * (s->tend - s->t0);
    if ((s->tend - s->t0) / s->dt > 1e8)
        return err(r, vals[2] ? vals[2] : n, "time.step %g gives more than 1e8 output rows", s->dt);
    return CFII_OK;
}

static cfii_status read_solver(rd *r, yaml_node_t *n)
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
    cfii_status rc = get_map(r, n, "solver", keys, vals);
    if (rc) return rc;
    double *dbl[] = {&o->rtol, &o->atol, &o->atol_v};
    const char *dn[] = {"solver.rtol", "solver.atol", "solver.atol_v"};
    for (int i = 0; i < 3; i++)
        if (vals[i]) {
            if ((rc = get_num(r, vals[i], dn[i], dbl[i]))) return rc;
            /* atol_v 0 means atol */
            if ((rc = (i == 2 ? check_nonneg : check_pos)(r, vals[i], dn[i], *dbl[i]))) return rc;
        }
    if (vals[0] && o->rtol > 0.1)
        return err(r, vals[0], "solver.rtol %g is too loose (> 0.1)", o->rtol);
    if (vals[0] && o->rtol < 1e-14)
        return err(r, vals[0], "solver.rtol %g is below what double precision resolves", o->rtol);
    if (vals[3] && (rc = get_long(r, vals[3], "solver.max_steps", 1, &o->max_steps))) return rc;
    if (vals[4] && (rc = get_num(r, vals[4], "solver.initial_step", &o->initial_step))) return rc;
    if (vals[4] && (rc = check_nonneg(r, vals[4], "solver.initial_step", o->initial_step)))
        return rc;
    if (vals[5] && (rc = get_num(r, vals[5], "solver.max_step", &o->max_step))) return rc;
    if (vals[5] && (rc = check_nonneg(r, vals[5], "solver.max_step", o->max_step))) return rc;
    long l;
    if (vals[6]) {
        if ((rc = get_long(r, vals[6], "solver.max_order", 1, &l))) return rc;
        if (l > 5) return err(r, vals[6], "solver.max_order must be 1 to 5 (BDF)");
        o->max_order = (int)l;
    }
    if (vals[7] && (rc = get_num(r, vals[7], "solver.nonlin_conv_coef", &o->nonlin_conv_coef)))
        return rc;
    if (vals[7] && (rc = check_pos(r, vals[7], "solver.nonlin_conv_coef", o->nonlin_conv_coef)))
        return rc;
    if (vals[8]) {
        if ((rc = get_long(r, vals[8], "solver.max_nonlin_iters", 1, &l))) return rc;
        if (l > 100) return err(r, vals[8], "solver.max_nonlin_iters must be 1 to 100");
        o->max_nonlin_iters = (int)l;
    }
    int v = 0;
    if (vals[9]) {
        if ((rc = get_choice(r, vals[9], "solver.jacobian", jacs, &v))) return rc;
        o->jacobian = (scn_jacobian)v;
    }
    if (vals[10]) {
        if ((rc = get_choice(r, vals[10], "solver.newton", newtons, &v))) return rc;
        o->newton = (scn_newton)v;
    }
    if (vals[11]) {
        if ((rc = get_choice(r, vals[11], "solver.linear_solver", linsols, &v))) return rc;
        o->linear_solver = (scn_linsol)v;
    }
    if (o->jacobian == SCN_JAC_DQ && o->linear_solver == SCN_LS_KLU)
        return err(r, vals[11] ? vals[11] : vals[9],
                   "solver.jacobian: dq needs a dense linear solver (CVODE has no sparse "
                   "difference quotients); use linear_solver: dense or jacobian: hybrid");
    if (vals[12] && (rc = get_num(r, vals[12], "solver.lsetup_dgamma", &o->lsetup_dgamma)))
        return rc;
    if (vals[12] && (rc = check_pos(r, vals[12], "solver.lsetup_dgamma", o->lsetup_dgamma)))
        return rc;
    if (vals[13] &&
        (rc = get_long(r, vals[13], "solver.lsetup_frequency", 1, &o->lsetup_frequency)))
        return rc;
    if (vals[14] &&
        (rc = get_choice(r, vals[14], "solver.saturation_restart", tf, &o->saturation_restart)))
        return rc;
    if (vals[15] && (rc = get_choice(r, vals[15], "solver.timing", tf, &o->timing))) return rc;
    if (vals[16]) {
        if ((rc = get_choice(r, vals[16], "solver.v_scale", vscales, &v))) return rc;
        o->v_scale = (scn_vscale)v;
    }
    if (vals[17]) {
        if ((rc = get_num(r, vals[17], "solver.plant_tol", &o->plant_tol))) return rc;
        if (!(o->plant_tol > 0 && o->plant_tol <= 1))
            return err(r, vals[17], "solver.plant_tol must be in (0, 1], not %g", o->plant_tol);
    }
    if ((vals[0] || vals[17]) && o->rtol * o->plant_tol < 1e-14)
        return err(r, vals[17] ? vals[17] : vals[0],
                   "solver.rtol %g times solver.plant_tol %g is below what double precision "
                   "resolves (1e-14)",
                   o->rtol, o->plant_tol);
    return CFII_OK;
}

/* " (time.end from --set time.end=5)" when an override gave the run's end. */
static void end_from_set(rd *r, char *buf, size_t size)
{
    scn_loc l = loc_of(r, r->tend_node);
    buf[0] = 0;
    if (l.set > 0 && (size_t)l.set <= r->s->nsets)
        snprintf(buf, size, " (time.end from --set %.1200s)", r->s->sets[l.set - 1]);
}

static cfii_status read_output(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"columns", "precision", "settle", NULL};
    scn_scenario *s = r->s;
    yaml_node_t *vals[3];
    cfii_status rc = get_map(r, n, "output", keys, vals);
    if (rc) return rc;
    if (vals[0]) {
        size_t m = 0;
        if ((rc = get_seq(r, vals[0], "output.columns", &m))) return rc;
        if (!m) return err(r, vals[0], "output.columns must not be empty (omit it for all)");
        if (!(s->columns = calloc(m, sizeof *s->columns))) return CFII_ENOMEM;
        for (size_t i = 0; i < m; i++) {
            s->ncolumns = i + 1;
            if ((rc = get_str(r, seq_item(r, vals[0], i), "output.columns item", &s->columns[i])))
                return rc;
        }
    }
    if (vals[1]) {
        long p;
        if ((rc = get_long(r, vals[1], "output.precision", 1, &p))) return rc;
        if (p > 17) return err(r, vals[1], "output.precision must be 1 to 17 digits");
        s->precision = (int)p;
    }
    if (vals[2]) {
        /* Outside the run (a --set time.end shortened it, say), as for an
         * expect window: a warning; before the start it is the start, after
         * the end the metrics after it have no value. */
        if ((rc = get_num(r, vals[2], "output.settle", &s->settle))) return rc;
        char why[1300];
        end_from_set(r, why, sizeof why);
        if (s->settle < s->t0) {
            if ((rc = warn(r, vals[2],
                           "output.settle (%g) is before the run's start (%g); the "
                           "metrics after it are taken over the whole run",
                           s->settle, s->t0)))
                return rc;
            s->settle = s->t0;
        } else if (s->settle > s->tend &&
                   (rc = warn(r, vals[2],
                              "output.settle (%g) is after the run's end (%g)%s; the metrics "
                              "after it have no value",
                              s->settle, s->tend, why)))
            return rc;
    }
    return CFII_OK;
}

static cfii_status read_expect(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"signal", "after", "before", "max_abs", NULL};
    scn_scenario *s = r->s;
    size_t m = 0;
    cfii_status rc = get_seq(r, n, "expect", &m);
    if (rc) return rc;
    if (!m) return CFII_OK;
    if (!(s->expects = calloc(m, sizeof *s->expects))) return CFII_ENOMEM;
    for (size_t i = 0; i < m; i++) {
        yaml_node_t *it = seq_item(r, n, i), *vals[4];
        scn_expect *e = &s->expects[i];
        s->nexpect = i + 1;
        char w[64];
        snprintf(w, sizeof w, "expect[%zu]", i);
        if ((rc = get_map(r, it, w, keys, vals))) return rc;
        e->loc = loc_of(r, it);
        if (!vals[0]) return err(r, it, "%s: missing required key 'signal'", w);
        if (!vals[3]) return err(r, it, "%s: missing required key 'max_abs'", w);
        if ((rc = get_str(r, vals[0], "signal", &e->signal))) return rc;
        e->after = s->t0;
        e->before = s->tend;
        if (vals[1] && (rc = get_num(r, vals[1], "after", &e->after))) return rc;
        if (vals[2] && (rc = get_num(r, vals[2], "before", &e->before))) return rc;
        if ((rc = get_num(r, vals[3], "max_abs", &e->max_abs))) return rc;
        if ((rc = check_nonneg(r, vals[3], "max_abs", e->max_abs))) return rc;
        if (vals[2] && e->before < e->after)
            return err(r, vals[2], "%s: before (%g) is earlier than after (%g)", w, e->before,
                       e->after);
        if (e->after > s->tend || e->before < s->t0) {
            char why[1300];
            end_from_set(r, why, sizeof why);
            e->skip = 1;
            if ((rc = warn(r, it,
                           "%s: its window [%g, %g] lies outside the run [%g, %g]%s; it is "
                           "not checked",
                           w, e->after, e->before, s->t0, s->tend, why)))
                return rc;
        }
    }
    return CFII_OK;
}

static cfii_status read_sweep(rd *r, yaml_node_t *n)
{
    static const char *const keys[] = {"grid", "random", "samples", "seed", "list", NULL};
    static const char *const rkeys[] = {"low", "high", "log", NULL};
    scn_sweep *w = &r->s->sweep;
    yaml_node_t *vals[5];
    cfii_status rc = get_map(r, n, "sweep", keys, vals);
    if (rc) return rc;
    size_t ng = 0, nr = 0;
    if (vals[0] && (rc = check_named_map(r, vals[0], "sweep.grid"))) return rc;
    if (vals[1] && (rc = check_named_map(r, vals[1], "sweep.random"))) return rc;
    ng = vals[0] ? map_len(vals[0]) : 0;
    nr = vals[1] ? map_len(vals[1]) : 0;
    if (ng + nr && !(w->axes = calloc(ng + nr, sizeof *w->axes))) return CFII_ENOMEM;
    for (size_t i = 0; i < ng + nr; i++) {
        yaml_node_t *map = i < ng ? vals[0] : vals[1];
        yaml_node_pair_t *p = &map->data.mapping.pairs.start[i < ng ? i : i - ng];
        yaml_node_t *k = node_at(r, p->key), *v = node_at(r, p->value);
        scn_axis *a = &w->axes[i];
        w->naxes = i + 1;
        a->loc = loc_of(r, k);
        if (!(a->path = cfii_strdup(scalar(k)))) return CFII_ENOMEM;
        char what[300];
        snprintf(what, sizeof what, "sweep axis '%.250s'", a->path);
        if (i < ng) {
            size_t m = 0;
            if ((rc = get_seq(r, v, what, &m))) return rc;
            if (!m) return err(r, v, "%s has no values", what);
            if (!(a->values = calloc(m, sizeof *a->values))) return CFII_ENOMEM;
            for (size_t j = 0; j < m; j++) {
                a->nvalues = j + 1;
                if ((rc = get_str(r, seq_item(r, v, j), what, &a->values[j]))) return rc;
            }
            continue;
        }
        yaml_node_t *rv[3];
        a->random = 1;
        if ((rc = get_map(r, v, what, rkeys, rv))) return rc;
        if (!rv[0] || !rv[1]) return err(r, v, "%s needs low and high", what);
        if ((rc = get_num(r, rv[0], "low", &a->lo))) return rc;
        if ((rc = get_num(r, rv[1], "high", &a->hi))) return rc;
        if (!(a->hi > a->lo)) return err(r, rv[1], "%s: high must be above low", what);
        if (rv[2]) {
            int lg = 0;
            if ((rc = get_choice(r, rv[2], "log", tf, &lg))) return rc;
            a->log = lg;
            if (a->log && !(a->lo > 0))
                return err(r, rv[0], "%s: a log-uniform range needs low > 0", what);
        }
    }
    long l;
    if (vals[2]) {
        if ((rc = get_long(r, vals[2], "sweep.samples", 1, &l))) return rc;
        w->samples = l;
    }
    if (vals[3]) {
        if ((rc = get_long(r, vals[3], "sweep.seed", 0, &l))) return rc;
        w->seed = (unsigned long long)l;
        w->seed_given = 1;
    }
    if (vals[4] && (rc = get_str(r, vals[4], "sweep.list", &w->list))) return rc;
    return CFII_OK;
}

static cfii_status read_root(rd *r, yaml_node_t *root)
{
    static const char *const keys[] = {
        "name",   "description", "parameters", "plant",   "disturbances", "controller", "time",
        "solver", "output",      "expect",     "signals", "sweep",        NULL};
    yaml_node_t *vals[12];
    cfii_status rc = get_map(r, root, "the scenario", keys, vals);
    if (rc) return rc;
    if (vals[0] && (rc = get_str(r, vals[0], "name", &r->s->name))) return rc;
    if (vals[1] && vals[1]->type != YAML_SCALAR_NODE)
        return err(r, vals[1], "description must be text");
    if (vals[2] && (rc = read_parameters(r, vals[2]))) return rc;
    if (!vals[3]) return err(r, root, "missing required section 'plant'");
    if ((rc = read_plant(r, vals[3]))) return rc;
    if (vals[4] && (rc = read_disturbances(r, vals[4]))) return rc;
    if (vals[10] && (rc = read_signals(r, vals[10]))) return rc;
    if (!vals[6]) return err(r, root, "missing required section 'time'");
    if ((rc = read_time(r, vals[6]))) return rc;
    if (!vals[5]) return err(r, root, "missing required section 'controller'");
    if ((rc = read_controller(r, vals[5]))) return rc;
    if (vals[7] && (rc = read_solver(r, vals[7]))) return rc;
    if (vals[8] && (rc = read_output(r, vals[8]))) return rc;
    if (vals[9] && (rc = read_expect(r, vals[9]))) return rc;
    if (vals[11] && (rc = read_sweep(r, vals[11]))) return rc;
    return CFII_OK;
}

/* ------------------------------------------------------------------ load */

/* Reads the whole file, at most SCN_MAX_BYTES of it (a device such as
 * /dev/zero, or a file that is no scenario, must not fill the memory). A
 * signal while opening or reading (a FIFO nobody writes) ends the wait:
 * CFII_EINTR, for the CLI's 128 + signal. */
static cfii_status read_file(const char *path, unsigned char **buf, size_t *len, cfii_msg *msg)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == EINTR) {
            cfii_msgf(msg, "%s: interrupted while opening", path);
            return CFII_EINTR;
        }
        cfii_msgf(msg, "%s: cannot open: %s", path, strerror(errno));
        return CFII_EIO;
    }
    cfii_status rc = CFII_ESCENARIO;
    size_t cap = 65536, n = 0;
    unsigned char *b = NULL, *nb;
    struct stat st;
    if (!fstat(fd, &st) && S_ISREG(st.st_mode) && st.st_size > SCN_MAX_BYTES) {
        cfii_msgf(msg, "%s: larger than %d MiB, the most a scenario may hold (is it a scenario?)",
                  path, SCN_MAX_BYTES >> 20);
        goto out;
    }
    rc = CFII_ENOMEM;
    if (!(b = malloc(cap))) goto out;
    for (;;) {
        if (n == cap) {
            if (cap > SCN_MAX_BYTES) {
                cfii_msgf(msg,
                          "%s: larger than %d MiB, the most a scenario may hold (is it a "
                          "scenario?)",
                          path, SCN_MAX_BYTES >> 20);
                rc = CFII_ESCENARIO;
                goto out;
            }
            if (!(nb = realloc(b, cap *= 2))) goto out;
            b = nb;
        }
        ssize_t got = read(fd, b + n, cap - n);
        if (got < 0) {
            rc = errno == EINTR ? CFII_EINTR : CFII_EIO;
            cfii_msgf(msg,
                      rc == CFII_EINTR ? "%s: interrupted while reading%s" : "%s: cannot read: %s",
                      path, rc == CFII_EINTR ? "" : strerror(errno));
            goto out;
        }
        if (got == 0) break;
        n += (size_t)got;
    }
    if (n > SCN_MAX_BYTES) {
        cfii_msgf(msg, "%s: larger than %d MiB, the most a scenario may hold (is it a scenario?)",
                  path, SCN_MAX_BYTES >> 20);
        rc = CFII_ESCENARIO;
        goto out;
    }
    *buf = b;
    *len = n;
    b = NULL;
    rc = CFII_OK;
out:
    free(b);
    close(fd);
    return rc;
}

static void dist_free(scn_dist *d)
{
    free(d->name);
    free(d->init);
    free(d->W);
    free(d->C);
    for (int i = 0; i < d->r; i++) {
        if (d->varpi) free(d->varpi[i].src);
        if (d->snames) free(d->snames[i]);
        if (d->rates) free(d->rates[i].src);
    }
    free(d->varpi);
    free(d->snames);
    free(d->rates);
    free(d->output.src);
}

static void sub_free(scn_subsystem *b)
{
    free(b->name);
    free(b->yr.src);
    free(b->yr_dot.src);
    free(b->c);
    for (int i = 0; b->ch && i < b->n; i++) {
        scn_channel *c = &b->ch[i];
        free(c->state.src);
        for (int k = 0; c->phi && k < c->q; k++)
            free(c->phi[k].src);
        free(c->phi);
        free(c->thhat0);
        free(c->f.src);
        free(c->W);
        free(c->C);
        free(c->Gamma);
        free(c->etahf0);
    }
    free(b->ch);
}

void scn_sweep_clear(scn_sweep *w)
{
    if (!w) return;
    for (size_t i = 0; i < w->naxes; i++) {
        free(w->axes[i].path);
        for (size_t j = 0; j < w->axes[i].nvalues; j++)
            free(w->axes[i].values[j]);
        free(w->axes[i].values);
    }
    free(w->axes);
    free(w->list);
    memset(w, 0, sizeof *w);
}

void scn_free(scn_scenario *s)
{
    if (!s) return;
    for (size_t i = 0; i < s->nsets; i++)
        free(s->sets[i]);
    free(s->sets);
    for (size_t i = 0; i < s->nparam; i++)
        free(s->params[i].name);
    free(s->params);
    for (size_t i = 0; i < s->nstate; i++) {
        free(s->states[i].name);
        free(s->states[i].rate.src);
    }
    free(s->states);
    for (size_t i = 0; i < s->ninput; i++)
        free(s->inputs[i].name);
    free(s->inputs);
    for (size_t i = 0; i < s->ndist; i++)
        dist_free(&s->dists[i]);
    free(s->dists);
    for (size_t i = 0; i < s->nsub; i++)
        sub_free(&s->subs[i]);
    free(s->subs);
    for (size_t i = 0; i < s->nsignal; i++) {
        free(s->signals[i].name);
        free(s->signals[i].expr.src);
    }
    free(s->signals);
    free(s->inertia);
    free(s->inertia_inv);
    scn_sweep_clear(&s->sweep);
    for (size_t i = 0; i < s->ncolumns; i++)
        free(s->columns[i]);
    free(s->columns);
    for (size_t i = 0; i < s->nexpect; i++)
        free(s->expects[i].signal);
    free(s->expects);
    cfii_warnings_clear(&s->warnings);
    free(s->name);
    free(s->path);
    free(s);
}

cfii_status scn_load(const char *path, char *const *sets, size_t nsets, scn_scenario **out,
                     cfii_msg *msg)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    cfii_status rc = read_file(path, &buf, &len, msg);
    if (!rc) rc = scn_load_buffer(path, buf, len, sets, nsets, out, msg);
    free(buf);
    return rc;
}

/* libyaml's scanner slows down quadratically with the depth of flow
 * collections ([ and {); a scenario never needs more than a few levels, so
 * deeper nesting is rejected before parsing. Quotes and comments are skipped. */

static int too_deep(const unsigned char *buf, size_t len, size_t *line, size_t *col)
{
    size_t depth = 0, ln = 1, c = 0;
    char quote = 0, last = 0; /* last: the line's last character but blanks, 0 at its start */
    for (size_t i = 0; i < len; i++) {
        unsigned char ch = buf[i];
        c++;
        if (ch == '\n') {
            ln++;
            c = 0;
            last = 0;
            if (quote == '#') quote = 0;
            continue;
        }
        if (quote) {
            if (quote == '"' && ch == '\\')
                i++, c++;
            else if (ch == (unsigned char)quote)
                quote = 0, last = (char)ch;
            continue;
        }
        if (ch == ' ' || ch == '\t') continue;
        /* A quote opens a quoted scalar only where a node starts (after
         * the line's indentation, ':', ',', '[', '{', '-' or '?'): in a
         * plain scalar (don't) it is a character like any other. A '#'
         * opens a comment at the start of a line or after a blank. */
        if ((ch == '"' || ch == '\'') && (!last || strchr(":,[{-?", last)))
            quote = (char)ch;
        else if (ch == '#' && (i == 0 || strchr(" \t\n", buf[i - 1])))
            quote = '#';
        else if (ch == '[' || ch == '{') {
            if (++depth > MAX_FLOW_DEPTH) {
                *line = ln;
                *col = c;
                return 1;
            }
        } else if ((ch == ']' || ch == '}') && depth) {
            depth--;
        }
        last = (char)ch;
    }
    return 0;
}

cfii_status scn_load_buffer(const char *path, const unsigned char *buf, size_t len,
                            char *const *sets, size_t nsets, scn_scenario **out, cfii_msg *msg)
{
    size_t dline, dcol;
    if (too_deep(buf, len, &dline, &dcol)) {
        cfii_msgf(msg, "%s:%zu:%zu: YAML nested deeper than %d levels of [ and {", path, dline,
                  dcol, MAX_FLOW_DEPTH);
        return CFII_ESCENARIO;
    }
    cfii_status rc = CFII_ENOMEM;
    yaml_parser_t parser;
    int have_parser = 0;
    rd r = {.file = path, .msg = msg};
    scn_scenario *s = calloc(1, sizeof *s);
    if (!s) goto out;
    r.s = s;
    if (!(s->path = cfii_strdup(path))) goto out;
    if (nsets) {
        if (!(s->sets = calloc(nsets, sizeof *s->sets))) goto out;
        for (; s->nsets < nsets; s->nsets++)
            if (!(s->sets[s->nsets] = cfii_strdup(sets[s->nsets]))) goto out;
    }
    s->solver = (scn_solver){.rtol = 1e-6,
                             .atol = 1e-8,
                             .atol_v = 0,
                             .plant_tol = 0.1,
                             .max_steps = 50000,
                             .max_order = 5,
                             .nonlin_conv_coef = 0.1,
                             .max_nonlin_iters = 3,
                             .jacobian = SCN_JAC_HYBRID,
                             .newton = SCN_NEWTON_PROJECTED,
                             .linear_solver = SCN_LS_AUTO,
                             .lsetup_dgamma = 0.3,
                             .lsetup_frequency = 20,
                             .saturation_restart = 1,
                             .v_scale = SCN_VSCALE_LIMIT};
    s->precision = 10;

    struct sha256_ctx sha;
    uint8_t dig[SHA256_DIGEST_SIZE];
    sha256_init(&sha);
    sha256_update(&sha, len, buf);
    sha256_digest(&sha, sizeof dig, dig);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(s->sha256 + 2 * i, 3, "%02x", dig[i]);

    rc = CFII_ENOMEM;
    if (!yaml_parser_initialize(&parser)) goto out;
    have_parser = 1;
    yaml_parser_set_input_string(&parser, buf, len);
    rc = CFII_ESCENARIO;
    if (!yaml_parser_load(&parser, &r.doc)) {
        if (parser.error == YAML_MEMORY_ERROR) {
            rc = CFII_ENOMEM;
            cfii_msgf(msg, "%s: out of memory while parsing", path);
        } else {
            size_t line = parser.problem_mark.line + 1, col = parser.problem_mark.column + 1;
            if (parser.error == YAML_READER_ERROR) {
                /* Encoding errors come with a byte offset, not a mark. */
                line = 1;
                col = 1;
                for (size_t i = 0; i < parser.problem_offset && i < len; i++, col++)
                    if (buf[i] == '\n') {
                        line++;
                        col = 0;
                    }
            }
            const size_t at = parser.problem_mark.index;
            if (parser.error == YAML_SCANNER_ERROR && parser.context &&
                !strcmp(parser.context, "while scanning a simple key") &&
                at - parser.context_mark.index > 1024)
                /* YAML's limit on a key written without '?' (1.2, 7.4.2). */
                cfii_msgf(msg,
                          "%s:%zu:%zu: a key longer than 1024 characters, which YAML does not "
                          "allow (or a line without its ':')",
                          path, parser.context_mark.line + 1, parser.context_mark.column + 1);
            else
                cfii_msgf(msg, "%s:%zu:%zu: YAML syntax error: %s%s%s%s", path, line, col,
                          parser.problem ? parser.problem : "malformed", parser.context ? " " : "",
                          parser.context ? parser.context : "",
                          parser.error == YAML_SCANNER_ERROR && at < len && buf[at] == '\t'
                              ? " (a tab: YAML indents with spaces only)"
                              : "");
        }
        goto out;
    }
    r.have_doc = 1;
    yaml_node_t *root = yaml_document_get_root_node(&r.doc);
    if (!root) {
        cfii_msgf(msg, "%s: the scenario is empty", path);
        goto out;
    }
    {
        yaml_document_t next;
        if (!yaml_parser_load(&parser, &next)) {
            cfii_msgf(msg, "%s:%zu:%zu: YAML syntax error: %s", path, parser.problem_mark.line + 1,
                      parser.problem_mark.column + 1,
                      parser.problem ? parser.problem : "malformed");
            goto out;
        }
        int more = yaml_document_get_root_node(&next) != NULL;
        size_t line = next.start_mark.line + 1;
        yaml_document_delete(&next);
        if (more) {
            cfii_msgf(msg, "%s:%zu:1: a scenario is one YAML document; a second one starts here",
                      path, line);
            goto out;
        }
    }
    r.nset_of = (int)(r.doc.nodes.top - r.doc.nodes.start);
    rc = CFII_ENOMEM;
    if (!(r.set_of = calloc((size_t)r.nset_of + 1, sizeof *r.set_of))) goto out;
    for (size_t i = 0; i < nsets; i++)
        if ((rc = apply_set(&r, (int)i, sets[i]))) goto out;
    if ((rc = expr_symtab_new(&r.pst))) goto out;
    root = yaml_document_get_root_node(&r.doc);
    if ((rc = read_root(&r, root))) goto out;
    *out = s;
    s = NULL;
    rc = CFII_OK;
out:
    expr_symtab_free(r.pst);
    free(r.set_of);
    if (r.have_doc) yaml_document_delete(&r.doc);
    if (have_parser) yaml_parser_delete(&parser);
    scn_free(s);
    return rc;
}
