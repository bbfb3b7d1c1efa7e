/*
 * expr.h: compiled expressions (muparser through its C API).
 *
 * A symbol table maps names to the addresses of doubles. Each expression is
 * compiled once, against a table and a set of symbol classes it may see;
 * variables are bound by pointer, so evaluation is a bytecode run with no
 * name lookup. Only the names an expression uses are bound (muparser's
 * variable factory), and they can be listed afterwards.
 */
#ifndef CFII_EXPR_H
#define CFII_EXPR_H

#include "cfii/error.h"

/* Symbol classes; an expression is compiled with a mask of the ones it may use. */
enum {
    EXPR_TIME = 1u << 0,    /* t */
    EXPR_PARAM = 1u << 1,   /* scenario parameters */
    EXPR_STATE = 1u << 2,   /* plant states */
    EXPR_INPUT = 1u << 3,   /* saturated plant inputs u */
    EXPR_DIST = 1u << 4,    /* true disturbance outputs d */
    EXPR_DSTATE = 1u << 5,  /* states of general exosystems */
    EXPR_SIGNAL = 1u << 6,  /* named signals of controller-visible quantities */
    EXPR_TSIGNAL = 1u << 7, /* named signals that use the true disturbances */
    EXPR_ALL = 0xffu,
};

typedef struct expr_symtab expr_symtab;
typedef struct expr expr;

cfii_status expr_symtab_new(expr_symtab **out);
void expr_symtab_free(expr_symtab *st);

/* Adds a name bound to *ptr. Fails with CFII_ESCENARIO (message set) when the
 * name is taken, reserved, or not an identifier. */
cfii_status expr_symtab_add(expr_symtab *st, const char *name, double *ptr, unsigned cls,
                            cfii_msg *msg);

/* Address bound to name, or NULL; *cls (if given) receives its class. */
double *expr_symtab_lookup(const expr_symtab *st, const char *name, unsigned *cls);

/* Changes the class of a bound name (no-op when it is not bound). */
void expr_symtab_set_class(expr_symtab *st, const char *name, unsigned cls);

/* 1 when the name is a valid identifier that is not reserved. */
int expr_name_ok(const char *name);

/* Human name of a symbol class ("plant state", ...). */
const char *expr_class_str(unsigned cls);

/* Compiles src. On failure (CFII_ESCENARIO) the message names the expression
 * and the offending symbol or muparser's syntax error. */
cfii_status expr_compile(const char *src, const expr_symtab *st, unsigned allowed, expr **out,
                         cfii_msg *msg);

double expr_eval(const expr *e);

/* The names the expression uses, in strcmp order (muparser's). */
int expr_nvars(const expr *e);
const char *expr_var_name(const expr *e, int i);
const char *expr_source(const expr *e);

void expr_free(expr *e);

#endif
