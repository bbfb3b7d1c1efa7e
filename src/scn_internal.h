/*
 * scn_internal.h: what the scenario module's files share, private to them:
 * the reader of a scenario's libyaml document (struct rd), the gains as a
 * scenario gives them, and the prototypes of the shared readers and
 * helpers. Only the scenario's files include it (it brings <yaml.h>).
 */
#ifndef CFII_SCN_INTERNAL_H
#define CFII_SCN_INTERNAL_H

#include "cfii/scenario.h"

#include "cfii/expr.h"

#include <stddef.h>
#include <yaml.h>

/* How many keys given without a value the reader remembers (rd.nullkey). */
#define SCN_NULLKEYS 32
/* The deepest nesting of flow collections ([ and {) read (scn_too_deep). */
#define SCN_MAX_FLOW_DEPTH 10000

/* The reader of one scenario's document. */
typedef struct rd {
    yaml_document_t doc;
    int have_doc;
    const char *file;
    cfii_msg *msg;
    scn_scenario *s;
    int *set_of; /* per node id (1-based): 1 + override index, or 0 */
    int nset_of;
    expr_symtab *pst; /* parameters, for numbers written as expressions */
    /* The keys that scn_get_map found with a null value, the newest
     * SCN_NULLKEYS: where a required one is pointed at (no_value). */
    yaml_node_t *nullkey[SCN_NULLKEYS];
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

/* ------------------------------------------------------------ scenario.c */

/* Whether buf nests flow collections deeper than SCN_MAX_FLOW_DEPTH; 1 with
 * the line and column of the first bracket too deep. */
int scn_too_deep(const unsigned char *buf, size_t len, size_t *line, size_t *col);

/* ------------------------------------------------------------ scn_yaml.c */

/* Nodes by id (1-based) and ids of nodes; a node's place in the file or the
 * --set argument that made it. */
yaml_node_t *scn_node_at(rd *r, int id);
int scn_node_id(rd *r, yaml_node_t *n);
scn_loc scn_loc_of(rd *r, yaml_node_t *n);

/* An error at node n (NULL: the file) into r's message: CFII_ESCENARIO. A
 * warning at n into the scenario's warnings: 0, or CFII_ENOMEM. */
__attribute__((format(printf, 3, 4))) cfii_status scn_err(rd *r, yaml_node_t *n, const char *fmt,
                                                          ...);
__attribute__((format(printf, 3, 4))) cfii_status scn_warn(rd *r, yaml_node_t *n, const char *fmt,
                                                           ...);

/* A scalar's text; whether a node is absent or null; what kind of node it
 * is, for messages; the length and items of a sequence, of a mapping. */
const char *scn_scalar(yaml_node_t *n);
int scn_is_null(yaml_node_t *n);
const char *scn_type_name(yaml_node_t *n);
size_t scn_seq_len(yaml_node_t *n);
yaml_node_t *scn_seq_item(rd *r, yaml_node_t *n, size_t i);
size_t scn_map_len(yaml_node_t *n);

/* The typed readers: n's value, of type and range checked, into *out;
 * what names it in messages. scn_get_map: vals[i] receives the value of
 * keys[i] (NULL when absent or null); unknown and duplicated keys are
 * errors. scn_check_named_map: a mapping with scalar, unique keys. */
cfii_status scn_get_map(rd *r, yaml_node_t *n, const char *what, const char *const *keys,
                        yaml_node_t **vals);
cfii_status scn_check_named_map(rd *r, yaml_node_t *n, const char *what);
cfii_status scn_get_str(rd *r, yaml_node_t *n, const char *what, char **out);
cfii_status scn_get_expr(rd *r, yaml_node_t *n, const char *what, scn_expr *out);
cfii_status scn_get_num(rd *r, yaml_node_t *n, const char *what, double *out);
cfii_status scn_get_long(rd *r, yaml_node_t *n, const char *what, long lo, long *out);
cfii_status scn_get_seq(rd *r, yaml_node_t *n, const char *what, size_t *len);
cfii_status scn_get_numlist(rd *r, yaml_node_t *n, const char *what, int *len, double **out);
cfii_status scn_get_square(rd *r, yaml_node_t *n, const char *what, int *dim, double **out);
void scn_exprs_free(scn_expr *v, size_t n);
cfii_status scn_get_exprlist(rd *r, yaml_node_t *n, const char *what, int *len, scn_expr **out);
cfii_status scn_get_choice(rd *r, yaml_node_t *n, const char *what, const char *const *names,
                           int *out);

/* ------------------------------------------------------------- scn_set.c */

/* Applies override number which, arg (PATH=VALUE), to r's document. */
cfii_status scn_apply_set(rd *r, int which, const char *arg);

/* ----------------------------------------------------------- scn_gains.c */

/* The gain keys, in the order of the gains struct's members. */
extern const char *const scn_gain_keys[];
cfii_status scn_read_gains(rd *r, yaml_node_t **vals, const char *where, gains *g);
void scn_gains_free(gains *g);
cfii_status scn_gains_copy(const gains *src, gains *dst);
cfii_status scn_gspec_at(rd *r, const gspec *g, int n1, int i, const char *what, double dflt,
                         double *out);
double scn_gscalar(const gspec *g, double dflt);

/* -------------------------------------------------------- scn_sections.c */

/* The readers of the sections, in the order read_root calls them. */
cfii_status scn_read_parameters(rd *r, yaml_node_t *n);
cfii_status scn_read_plant(rd *r, yaml_node_t *n);
cfii_status scn_read_disturbances(rd *r, yaml_node_t *n);
cfii_status scn_read_signals(rd *r, yaml_node_t *n);
cfii_status scn_read_time(rd *r, yaml_node_t *n);
cfii_status scn_read_controller(rd *r, yaml_node_t *n);
cfii_status scn_read_solver(rd *r, yaml_node_t *n);
cfii_status scn_read_output(rd *r, yaml_node_t *n);
cfii_status scn_read_expect(rd *r, yaml_node_t *n);
cfii_status scn_read_sweep(rd *r, yaml_node_t *n);

#endif
