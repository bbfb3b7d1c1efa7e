/* fuzz_expr.c: libFuzzer target for expression compilation and evaluation
 * (expr.c over muparser), with a few bound names of every class. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/expr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static double vals[4] = {0.5, -2, 3, 1e-3};
    static const char *names[4] = {"t", "x1", "theta", "d1"};
    static const unsigned cls[4] = {EXPR_TIME, EXPR_STATE, EXPR_PARAM, EXPR_DIST};
    if (size > 4096) return 0;
    char *src = malloc(size + 1);
    if (!src) return 0;
    memcpy(src, data, size);
    src[size] = 0;
    expr_symtab *st = NULL;
    cfii_msg msg;
    if (expr_symtab_new(&st) == CFII_OK) {
        for (int i = 0; i < 4; i++)
            expr_symtab_add(st, names[i], &vals[i], cls[i], &msg);
        expr *e = NULL;
        if (expr_compile(src, st, EXPR_TIME | EXPR_STATE | EXPR_PARAM, &e, &msg) == CFII_OK) {
            (void)expr_eval(e);
            for (int i = 0; i < expr_nvars(e); i++)
                (void)expr_var_name(e, i);
            expr_free(e);
        }
        expr_symtab_free(st);
    }
    free(src);
    return 0;
}
