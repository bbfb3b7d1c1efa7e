/* check_expr.c: expression compilation and binding (expr.c). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfii/expr.h"
#include "support.h"

static expr_symtab *st;
static double x, y, p, t;

static void setup(void)
{
    cfii_msg m;
    ck_assert_int_eq(expr_symtab_new(&st), CFII_OK);
    ck_assert_int_eq(expr_symtab_add(st, "t", &t, EXPR_TIME, &m), CFII_OK);
    ck_assert_int_eq(expr_symtab_add(st, "x", &x, EXPR_STATE, &m), CFII_OK);
    ck_assert_int_eq(expr_symtab_add(st, "y", &y, EXPR_DIST, &m), CFII_OK);
    ck_assert_int_eq(expr_symtab_add(st, "p", &p, EXPR_PARAM, &m), CFII_OK);
}

static void teardown(void)
{
    expr_symtab_free(st);
    st = NULL;
}

START_TEST(binds_by_pointer)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("x^2 + p*sin(t)", st, EXPR_ALL, &e, &m), CFII_OK);
    x = 3;
    p = 2;
    t = 0.5;
    ck_assert_double_eq_tol(expr_eval(e), 9 + 2 * sin(0.5), 1e-15);
    x = -1; /* no recompilation: the new value is seen */
    ck_assert_double_eq_tol(expr_eval(e), 1 + 2 * sin(0.5), 1e-15);
    ck_assert_int_eq(expr_nvars(e), 3);
    expr_free(e);
}
END_TEST

START_TEST(lists_only_used_names)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("2*x + pi", st, EXPR_ALL, &e, &m), CFII_OK);
    ck_assert_int_eq(expr_nvars(e), 1);
    ck_assert_str_eq(expr_var_name(e, 0), "x");
    expr_free(e);
}
END_TEST

START_TEST(lists_each_name_once_in_order)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("y*x + t*sin(x) - p/y + x^2", st, EXPR_ALL, &e, &m), CFII_OK);
    ck_assert_int_eq(expr_nvars(e), 4);
    const char *want[] = {"p", "t", "x", "y"};
    for (int i = 0; i < 4; i++)
        ck_assert_str_eq(expr_var_name(e, i), want[i]);
    expr_free(e);
}
END_TEST

START_TEST(unknown_name_is_named)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("x + velocity*2", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_ptr_null(e);
    ck_assert_msg(strstr(m.text, "unknown name 'velocity'"), "%s", m.text);
    ck_assert_msg(strstr(m.text, "x + velocity*2"), "%s", m.text);
}
END_TEST

START_TEST(syntax_error_is_reported)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("x + (2*", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "x + (2*"), "%s", m.text);
    ck_assert_int_eq(expr_compile("", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_int_eq(expr_compile("sin(x, x)", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    /* Longer than muparser's message buffer (2048): the code and the
     * position, not muparser's message, which would overrun that buffer. */
    char *src = malloc(3002);
    ck_assert_ptr_nonnull(src);
    for (int i = 0; i < 1500; i++)
        memcpy(src + 2 * i, "x+", 2);
    strcpy(src + 3000, "*");
    ck_assert_int_eq(expr_compile(src, st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "(3001 characters): syntax error at position"), "%s", m.text);
    src[1800] = 0; /* x+x+...x+ : ends in an operator */
    ck_assert_int_eq(expr_compile(src, st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(!strstr(m.text, "characters)") && strstr(m.text, "in expression 'x+x+"), "%s",
                  m.text);
    free(src);
}
END_TEST

/* muparser's length limit: 19999 characters compile and evaluate; 20000
 * are refused with the limit named, not as a syntax error at position 0. */
START_TEST(longest_expression)
{
    expr *e = NULL;
    cfii_msg m;
    char *src = malloc(20001);
    ck_assert_ptr_nonnull(src);
    for (int i = 0; i < 10000; i++)
        memcpy(src + 2 * i, "x+", 2);
    src[19998] = 'x'; /* x+x+...+x, 10000 terms: 19999 characters */
    src[19999] = 0;
    ck_assert_int_eq(expr_compile(src, st, EXPR_ALL, &e, &m), CFII_OK);
    x = 0.5;
    ck_assert_double_eq_tol(expr_eval(e), 5000, 1e-9);
    expr_free(e);
    e = NULL;
    memcpy(src + 19998, "10", 3); /* x+...+x+10: 20000 characters, valid */
    ck_assert_int_eq(expr_compile(src, st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_ptr_null(e);
    ck_assert_msg(strstr(m.text, "20000 characters, where muparser reads at most 19999"), "%s",
                  m.text);
    free(src);
}
END_TEST

START_TEST(invisible_class_is_refused)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("x + y", st, EXPR_STATE | EXPR_TIME, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "'y' is a true disturbance"), "%s", m.text);
}
END_TEST

START_TEST(names_are_checked)
{
    cfii_msg m;
    double z;
    ck_assert_int_eq(expr_symtab_add(st, "x", &z, EXPR_STATE, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "already used"), "%s", m.text);
    ck_assert_int_eq(expr_symtab_add(st, "sin", &z, EXPR_STATE, &m), CFII_ESCENARIO);
    ck_assert_int_eq(expr_symtab_add(st, "2x", &z, EXPR_STATE, &m), CFII_ESCENARIO);
    ck_assert_int_eq(expr_symtab_add(st, "a.b", &z, EXPR_STATE, &m), CFII_ESCENARIO);
    ck_assert(expr_name_ok("x_1"));
    ck_assert(!expr_name_ok("t"));
}
END_TEST

START_TEST(evaluation_follows_every_change)
{
    /* A constant, a name alone, a remembered value (at most four names) and
     * plain muparser: each must see every change of its names' values. */
    const char *src[] = {"2*pi", " x ", "1/x + 0*t", "x + y + p + t + 1/x"};
    expr *e[4] = {NULL};
    cfii_msg m;
    for (int i = 0; i < 4; i++)
        ck_assert_int_eq(expr_compile(src[i], st, EXPR_ALL, &e[i], &m), CFII_OK);
    const double xs[] = {3, 3, 0.0, -0.0, 2, 2, 0.5};
    y = 1;
    p = 2;
    t = 0;
    for (size_t k = 0; k < sizeof xs / sizeof *xs; k++) {
        x = xs[k];
        t = k == 5 ? 1 : t; /* a change of t alone */
        ck_assert_double_eq(expr_eval(e[0]), 2 * 3.14159265358979323846);
        ck_assert(memcmp(&(double){expr_eval(e[1])}, &x, sizeof x) == 0);
        const double inv = 1 / x, want3 = inv + 0 * t, want4 = x + y + p + t + inv;
        /* 1/0 and 1/-0 differ in sign only: the memo compares bits. */
        ck_assert(memcmp(&(double){expr_eval(e[2])}, &want3, sizeof want3) == 0);
        ck_assert(isinf(want4) ? expr_eval(e[3]) == want4
                               : fabs(expr_eval(e[3]) - want4) <= 1e-15 * fabs(want4));
    }
    for (int i = 0; i < 4; i++)
        expr_free(e[i]);
}
END_TEST

/* Names alone and plain numbers (compiled without muparser) against what
 * muparser gives for the same value written as an expression, and the
 * near misses, which muparser compiles or refuses with its own message. */
START_TEST(plain_names_and_numbers)
{
    const char *src[] = {"x", "  t ", "0", "2.5", "1.", "7e-3", "6.02E+23", "0.1"};
    const char *same[] = {"x*1", "t*1", "0*1", "2.5*1", "1.*1", "7e-3*1", "6.02E+23*1", "0.1*1"};
    cfii_msg m;
    x = -3.25;
    t = 0.125;
    for (size_t i = 0; i < sizeof src / sizeof *src; i++) {
        expr *a = NULL, *b = NULL;
        ck_assert_int_eq(expr_compile(src[i], st, EXPR_ALL, &a, &m), CFII_OK);
        ck_assert_int_eq(expr_compile(same[i], st, EXPR_ALL, &b, &m), CFII_OK);
        ck_assert_msg(expr_eval(a) == expr_eval(b), "%s: %.17g, muparser %.17g", src[i],
                      expr_eval(a), expr_eval(b));
        ck_assert_int_eq(expr_nvars(a), expr_nvars(b));
        if (expr_nvars(a)) ck_assert_str_eq(expr_var_name(a, 0), expr_var_name(b, 0));
        expr_free(a);
        expr_free(b);
    }
    x = 4;
    expr *e = NULL;
    ck_assert_int_eq(expr_compile("x", st, EXPR_ALL, &e, &m), CFII_OK);
    ck_assert_double_eq(expr_eval(e), 4); /* bound, not copied */
    expr_free(e);
    /* Not plain: muparser's value or its message. */
    ck_assert_int_eq(expr_compile("1e", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_int_eq(expr_compile("2 x", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_int_eq(expr_compile("velocity", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "unknown name 'velocity'"), "%s", m.text);
    ck_assert_int_eq(expr_compile(" y ", st, EXPR_STATE, &e, &m), CFII_ESCENARIO);
    ck_assert_msg(strstr(m.text, "'y' is a true disturbance"), "%s", m.text);
    ck_assert_int_eq(expr_compile("pi", st, EXPR_ALL, &e, &m), CFII_OK);
    ck_assert_double_eq(expr_eval(e), 3.14159265358979323846);
    expr_free(e);
    /* Out of range: muparser refuses it, and so does cfii. */
    ck_assert_int_eq(expr_compile("1e999", st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
}
END_TEST

START_TEST(division_by_zero_is_not_finite)
{
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("1/x", st, EXPR_ALL, &e, &m), CFII_OK);
    x = 0;
    ck_assert(!isfinite(expr_eval(e)));
    expr_free(e);
}
END_TEST

/* muparser's assignment operators would write to the bound variable when the
 * expression is evaluated, at compile time already: refused before, with the
 * operator named, and the variable untouched. Comparisons stay. */
START_TEST(assignment_is_refused)
{
    const char *src[] = {"p = 3",  "0.5*sin(t = 0)", "x + 0*(p = 0)", "p += 1",
                         "p -= 1", "p *= 2",         "p /= 2"};
    const char *op[] = {"'='", "'='", "'='", "'+='", "'-='", "'*='", "'/='"};
    for (size_t i = 0; i < sizeof src / sizeof *src; i++) {
        expr *e = NULL;
        cfii_msg m;
        p = 7;
        t = 0.25;
        ck_assert_int_eq(expr_compile(src[i], st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
        ck_assert_ptr_null(e);
        ck_assert_msg(strstr(m.text, "assignment") && strstr(m.text, op[i]), "%s: %s", src[i],
                      m.text);
        ck_assert_double_eq(p, 7);
        ck_assert_double_eq(t, 0.25);
    }
    const char *cmp[] = {"p == 7", "p <= 7", "p >= 7", "p != 6"};
    for (size_t i = 0; i < sizeof cmp / sizeof *cmp; i++) {
        expr *e = NULL;
        cfii_msg m;
        p = 7;
        ck_assert_int_eq(expr_compile(cmp[i], st, EXPR_ALL, &e, &m), CFII_OK);
        ck_assert_double_eq(expr_eval(e), 1);
        expr_free(e);
    }
}
END_TEST

/* muparser takes "4, 6, 4, 1" as four results and returns the last: refused,
 * with the count; commas between a function's arguments stay. */
START_TEST(several_results_are_refused)
{
    const char *src[] = {"4, 6, 4, 1", "0,2", "x, p"};
    const int n[] = {4, 2, 2};
    for (size_t i = 0; i < sizeof src / sizeof *src; i++) {
        expr *e = NULL;
        cfii_msg m;
        char want[64];
        snprintf(want, sizeof want, "%d values separated by commas", n[i]);
        ck_assert_int_eq(expr_compile(src[i], st, EXPR_ALL, &e, &m), CFII_ESCENARIO);
        ck_assert_ptr_null(e);
        ck_assert_msg(strstr(m.text, want), "%s: %s", src[i], m.text);
    }
    expr *e = NULL;
    cfii_msg m;
    ck_assert_int_eq(expr_compile("max(x, p) + min(1, 2)", st, EXPR_ALL, &e, &m), CFII_OK);
    x = 3;
    p = 5;
    ck_assert_double_eq(expr_eval(e), 6);
    expr_free(e);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {binds_by_pointer,
                                  lists_only_used_names,
                                  lists_each_name_once_in_order,
                                  unknown_name_is_named,
                                  syntax_error_is_reported,
                                  longest_expression,
                                  invisible_class_is_refused,
                                  names_are_checked,
                                  evaluation_follows_every_change,
                                  plain_names_and_numbers,
                                  division_by_zero_is_not_finite,
                                  assignment_is_refused,
                                  several_results_are_refused,
                                  NULL};
    return run_tests("expr", "core", setup, teardown, 0, tests);
}
