/*
 * expr.c: expressions compiled with muparser (muParserDLL.h).
 *
 * Names are resolved through muparser's variable factory, which is called
 * once per unknown name while the expression is parsed: the factory returns
 * the bound address from the symbol table, or records the name as unknown
 * (or as not visible in this context) and returns a dummy so that parsing
 * can finish and the error can be reported with the name.
 *
 * A name alone or a plain number is compiled without muparser (no instance
 * is created for it); anything else, including every error, goes through
 * muparser. Evaluation skips muparser where the answer is known: an expression without
 * names is its value; one that is a name alone reads it; one of at most
 * MEMO_VARS names keeps its last value with the bits of its names' values
 * then, and returns it while they are unchanged. About half of the
 * right-hand sides repeat the last one's t (the Jacobian's column groups and
 * the Newton iterations of a step), and a group of columns changes a few
 * states only, so references, exosystem inputs and regressors are mostly
 * unchanged. muparser is deterministic: the value is the one it would give.
 */
#include "cfii/expr.h"

#include <ctype.h>
#include <math.h>
#include <muParserDLL.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* muparser's message buffer (s_tmpOutBuf of muParserDLL.cpp), and the longest
 * expression whose message fits it: its longest message template is 88
 * characters, with one token of the expression and a position. */
#define MUP_MSG_BUF 2048
#define MUP_MSG_SAFE (MUP_MSG_BUF - 128)
/* muparser refuses an expression of MaxLenExpression characters or more
 * (muParserDef.h: 20000 in 2.3), as "too long", at position 0. */
#define MUP_MAX_LEN 20000

typedef struct sym {
    char *name;
    double *ptr;
    unsigned cls;
} sym;

/* Names in insertion order, found through an open-addressing hash table of
 * indices (1-based; 0 is empty), so that large scenarios stay linear. */
struct expr_symtab {
    sym *syms;
    size_t n, cap;
    size_t *slots;
    size_t nslots; /* a power of two, at least twice n */
};

static size_t hash_name(const char *s)
{
    size_t h = 1469598103934665603ULL;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ULL;
    return h;
}

/* The slot of name: where it is, or the empty slot where it would go. */
static size_t find_slot(const expr_symtab *st, const char *name)
{
    size_t mask = st->nslots - 1, i = hash_name(name) & mask;
    while (st->slots[i] && strcmp(st->syms[st->slots[i] - 1].name, name))
        i = (i + 1) & mask;
    return i;
}

static cfii_status grow_slots(expr_symtab *st)
{
    size_t ns = st->nslots ? 2 * st->nslots : 64;
    size_t *slots = calloc(ns, sizeof *slots);
    if (!slots) return CFII_ENOMEM;
    free(st->slots);
    st->slots = slots;
    st->nslots = ns;
    for (size_t k = 0; k < st->n; k++)
        st->slots[find_slot(st, st->syms[k].name)] = k + 1;
    return CFII_OK;
}

#define MEMO_VARS 4
enum { EK_PLAIN, EK_CONST, EK_NAME, EK_MEMO };

struct expr {
    muParserHandle_t h;
    const expr_symtab *st;
    unsigned allowed;
    char *src;
    char bad[128];   /* first unresolved name */
    unsigned badcls; /* its class, 0 when unknown */
    int nbad;
    double dummy;
    char **vars; /* the names it uses, as the factory saw them; sorted */
    int nvars, capvars, oom;
    int kind;                     /* EK_* */
    const double *key[MEMO_VARS]; /* EK_MEMO: the names' values, */
    double keyv[MEMO_VARS];       /* their bits at the last evaluation, */
    double value;                 /* and its value (EK_CONST: the value) */
    int fresh;                    /* value and keyv are set */
};

/* muparser's built-in functions and constants, plus cfii's own names. */
static const char *const reserved[] = {
    "sin",   "cos",   "tan",  "asin",  "acos", "atan", "sinh", "cosh", "tanh", "asinh",
    "acosh", "atanh", "log2", "log10", "log",  "ln",   "exp",  "sqrt", "sign", "rint",
    "abs",   "min",   "max",  "sum",   "avg",  "_pi",  "_e",   "pi",   "t",    NULL,
};

int expr_name_ok(const char *name)
{
    if (!name || !(isalpha((unsigned char)name[0]) || name[0] == '_')) return 0;
    for (const char *p = name; *p; p++)
        if (!(isalnum((unsigned char)*p) || *p == '_')) return 0;
    if (strlen(name) >= 100) return 0;
    for (int i = 0; reserved[i]; i++)
        if (!strcmp(name, reserved[i])) return 0;
    return 1;
}

const char *expr_class_str(unsigned cls)
{
    switch (cls) {
    case EXPR_TIME:
        return "time";
    case EXPR_PARAM:
        return "parameter";
    case EXPR_STATE:
        return "plant state";
    case EXPR_INPUT:
        return "plant input";
    case EXPR_DIST:
        return "true disturbance";
    case EXPR_DSTATE:
        return "exosystem state";
    case EXPR_SIGNAL:
        return "signal";
    case EXPR_TSIGNAL:
        return "signal of the true disturbances";
    default:
        return "symbol";
    }
}

cfii_status expr_symtab_new(expr_symtab **out)
{
    expr_symtab *st = calloc(1, sizeof *st);
    if (!st) return CFII_ENOMEM;
    *out = st;
    return CFII_OK;
}

void expr_symtab_free(expr_symtab *st)
{
    if (!st) return;
    for (size_t i = 0; i < st->n; i++)
        free(st->syms[i].name);
    free(st->syms);
    free(st->slots);
    free(st);
}

double *expr_symtab_lookup(const expr_symtab *st, const char *name, unsigned *cls)
{
    if (!st->nslots) return NULL;
    size_t k = st->slots[find_slot(st, name)];
    if (!k) return NULL;
    if (cls) *cls = st->syms[k - 1].cls;
    return st->syms[k - 1].ptr;
}

void expr_symtab_set_class(expr_symtab *st, const char *name, unsigned cls)
{
    size_t k = st->nslots ? st->slots[find_slot(st, name)] : 0;
    if (k) st->syms[k - 1].cls = cls;
}

cfii_status expr_symtab_add(expr_symtab *st, const char *name, double *ptr, unsigned cls,
                            cfii_msg *msg)
{
    unsigned old;
    /* t is reserved for users but bound by the closed loop itself. */
    if (!(cls == EXPR_TIME && !strcmp(name, "t")) && !expr_name_ok(name)) {
        cfii_msgf(msg,
                  "'%s' cannot be used as a name (an identifier of letters, digits and _ "
                  "that is not a built-in function or constant)",
                  name);
        return CFII_ESCENARIO;
    }
    if (expr_symtab_lookup(st, name, &old)) {
        cfii_msgf(msg, "name '%s' is already used (as a %s)", name, expr_class_str(old));
        return CFII_ESCENARIO;
    }
    if (st->n == st->cap) {
        size_t cap = st->cap ? 2 * st->cap : 32;
        sym *p = realloc(st->syms, cap * sizeof *p);
        if (!p) return CFII_ENOMEM;
        st->syms = p;
        st->cap = cap;
    }
    if (2 * (st->n + 1) > st->nslots && grow_slots(st)) return CFII_ENOMEM;
    char *s = cfii_strdup(name);
    if (!s) return CFII_ENOMEM;
    st->syms[st->n++] = (sym){s, ptr, cls};
    st->slots[find_slot(st, name)] = st->n;
    return CFII_OK;
}

static muFloat_t *factory(const muChar_t *name, void *ud)
{
    expr *e = ud;
    unsigned cls = 0;
    double *p = expr_symtab_lookup(e->st, name, &cls);
    if (p && (cls & e->allowed)) {
        if (e->nvars == e->capvars) {
            int cap = e->capvars ? 2 * e->capvars : 4;
            char **v = realloc(e->vars, (size_t)cap * sizeof *v);
            if (!v) {
                e->oom = 1;
                return p;
            }
            e->vars = v;
            e->capvars = cap;
        }
        if (!(e->vars[e->nvars] = cfii_strdup(name)))
            e->oom = 1;
        else
            e->nvars++;
        return p;
    }
    if (!e->nbad++) {
        snprintf(e->bad, sizeof e->bad, "%s", name);
        e->badcls = p ? cls : 0;
    }
    return &e->dummy;
}

/* 1 when src is name with blanks around it at most. */
static int is_name_alone(const char *src, const char *name)
{
    while (isspace((unsigned char)*src))
        src++;
    size_t n = strlen(name);
    if (strncmp(src, name, n)) return 0;
    for (src += n; *src; src++)
        if (!isspace((unsigned char)*src)) return 0;
    return 1;
}

/* An expression that is a visible name alone, or an unsigned decimal
 * number alone (blanks around it at most), needs no muparser instance,
 * whose creation registers all of muparser's built-ins (about 55000
 * instructions, a quarter of a start-up). Returns 1 when e is such an
 * expression and is now compiled, 0 when it is not (muparser compiles it,
 * and words any error), -1 when out of memory. */
static int compile_plain(expr *e, const char *src)
{
    while (isspace((unsigned char)*src))
        src++;
    const char *end = src;
    if (isdigit((unsigned char)*src)) {
        /* digits [. digits] [e [+-] digits]: what muparser reads as a number */
        while (isdigit((unsigned char)*end))
            end++;
        if (*end == '.')
            for (end++; isdigit((unsigned char)*end);)
                end++;
        if (*end == 'e' || *end == 'E') {
            const char *x = end + 1 + (end[1] == '+' || end[1] == '-');
            if (!isdigit((unsigned char)*x)) return 0;
            for (end = x; isdigit((unsigned char)*end);)
                end++;
        }
        const char *rest = end;
        while (isspace((unsigned char)*rest))
            rest++;
        if (*rest) return 0;
        const double v = strtod(src, NULL);
        if (!isfinite(v)) return 0;
        e->kind = EK_CONST;
        e->value = v;
        return 1;
    }
    if (!(isalpha((unsigned char)*src) || *src == '_')) return 0;
    while (isalnum((unsigned char)*end) || *end == '_')
        end++;
    char name[128];
    const size_t n = (size_t)(end - src);
    if (n >= sizeof name) return 0;
    memcpy(name, src, n);
    name[n] = 0;
    if (!is_name_alone(src, name)) return 0;
    unsigned cls = 0;
    double *ptr = expr_symtab_lookup(e->st, name, &cls);
    if (!ptr || !(cls & e->allowed)) return 0;
    if (!(e->vars = malloc(sizeof *e->vars)) || !(e->vars[0] = cfii_strdup(name))) return -1;
    e->nvars = e->capvars = 1;
    e->key[0] = ptr;
    e->kind = EK_NAME;
    return 1;
}

/* Where src assigns (muparser's =, +=, -=, *=, /=, which write to the
 * variable on their left when evaluated): the offset of the operator, its
 * length in *len, or -1. A = that is part of ==, <=, >= or != compares;
 * muparser's string literals ("...") are skipped. */
static long assignment_at(const char *src, int *len)
{
    for (const char *p = src; *p; p++) {
        if (*p == '"') {
            while (p[1] && p[1] != '"')
                p++;
            if (!p[1]) break;
            p++;
            continue;
        }
        if (*p != '=') continue;
        if (p[1] == '=') {
            p++; /* == */
            continue;
        }
        const char prev = p > src ? p[-1] : 0;
        if (prev == '<' || prev == '>' || prev == '!') continue;
        const int compound = prev == '+' || prev == '-' || prev == '*' || prev == '/';
        *len = compound ? 2 : 1;
        return (long)(p - src) - compound;
    }
    return -1;
}

static int cmp_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

cfii_status expr_compile(const char *src, const expr_symtab *st, unsigned allowed, expr **out,
                         cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    expr *e = calloc(1, sizeof *e);
    if (!e) goto out;
    e->st = st;
    e->allowed = allowed;
    e->src = cfii_strdup(src);
    if (!e->src) goto out;
    const int plain = compile_plain(e, src);
    if (plain < 0) goto out;
    if (plain) goto done;
    /* Before muparser evaluates it, which would carry out the assignment. */
    int alen = 0;
    const long at = assignment_at(src, &alen);
    if (at >= 0) {
        rc = CFII_ESCENARIO;
        cfii_msgf(msg,
                  "in expression '%s': assignment '%.*s' at position %ld: an expression computes "
                  "a value and cannot change a variable (== compares)",
                  src, alen, src + at, at + 1);
        goto out;
    }
    const size_t len = strlen(src);
    if (len >= MUP_MAX_LEN) {
        rc = CFII_ESCENARIO;
        cfii_msgf(msg,
                  "in expression '%.60s...': %zu characters, where muparser reads at most %d: "
                  "write parts of it as the scenario's signals and use their names",
                  src, len, MUP_MAX_LEN - 1);
        goto out;
    }
    e->h = mupCreate(muBASETYPE_FLOAT);
    if (!e->h) goto out;
    mupDefineConst(e->h, "pi", 3.14159265358979323846);
    mupSetVarFactory(e->h, factory, e);
    mupSetExpr(e->h, src);
    int nresults = 0;
    (void)mupEvalMulti(e->h, &nresults); /* parses and builds the bytecode */
    if (e->oom) goto out;
    rc = CFII_ESCENARIO;
    if (e->nbad) {
        if (e->badcls)
            cfii_msgf(msg, "in expression '%s': '%s' is a %s and cannot be used here", src, e->bad,
                      expr_class_str(e->badcls));
        else
            cfii_msgf(msg, "in expression '%s': unknown name '%s'", src, e->bad);
        goto out;
    }
    if (mupError(e->h)) {
        /* mupGetErrorMsg copies the message, which quotes a token of the
         * expression, into a static buffer of MUP_MSG_BUF characters without
         * a bound: a longer expression gets muparser's error code and position
         * instead, or it would overwrite muparser's memory. */
        if (strlen(src) <= MUP_MSG_SAFE) {
            const char *m = mupGetErrorMsg(e->h);
            cfii_msgf(msg, "in expression '%s': %s", src, m && *m ? m : "syntax error");
        } else {
            cfii_msgf(msg,
                      "in expression '%.60s...' (%zu characters): syntax error at position %d "
                      "(muparser error %d)",
                      src, strlen(src), (int)mupGetErrorPos(e->h), (int)mupGetErrorCode(e->h));
        }
        goto out;
    }
    /* muparser takes "a, b" as two results and returns the last: a list
     * written without brackets, or a decimal comma. */
    if (nresults > 1) {
        cfii_msgf(msg,
                  "in expression '%s': %d values separated by commas, where one is wanted (a list "
                  "is written in brackets, [4, 6, 4, 1]; a decimal number with a point, 0.2)",
                  src, nresults);
        goto out;
    }
    /* muparser's own list (mupGetExprVar) is in name order and parses the
     * expression again at every call; this one is kept. */
    if (e->nvars > 1) qsort(e->vars, (size_t)e->nvars, sizeof *e->vars, cmp_name);
    if (e->nvars == 0) {
        e->kind = EK_CONST;
        e->value = mupEval(e->h);
    } else if (e->nvars <= MEMO_VARS) {
        unsigned cls;
        for (int i = 0; i < e->nvars; i++)
            e->key[i] = expr_symtab_lookup(st, e->vars[i], &cls);
        e->kind = e->nvars == 1 && is_name_alone(src, e->vars[0]) ? EK_NAME : EK_MEMO;
    }
done:
    *out = e;
    e = NULL;
    rc = CFII_OK;
out:
    expr_free(e);
    return rc;
}

double expr_eval(const expr *ce)
{
    expr *e = (expr *)ce; /* the memo is not part of the expression's value */
    switch (e->kind) {
    case EK_CONST:
        return e->value;
    case EK_NAME:
        return *e->key[0];
    case EK_MEMO: {
        int same = e->fresh;
        for (int i = 0; i < e->nvars; i++)
            if (memcmp(e->key[i], &e->keyv[i], sizeof(double))) {
                same = 0;
                e->keyv[i] = *e->key[i];
            }
        if (!same) {
            e->value = mupEval(e->h);
            e->fresh = 1;
        }
        return e->value;
    }
    default:
        return mupEval(e->h);
    }
}

int expr_nvars(const expr *e)
{
    return e->nvars;
}

const char *expr_var_name(const expr *e, int i)
{
    return e->vars[i];
}

const char *expr_source(const expr *e)
{
    return e->src;
}

void expr_free(expr *e)
{
    if (!e) return;
    if (e->h) mupRelease(e->h);
    for (int i = 0; i < e->nvars; i++)
        free(e->vars[i]);
    free(e->vars);
    free(e->src);
    free(e);
}
