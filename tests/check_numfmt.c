/* check_numfmt.c: the CSV's numbers (numfmt.cc) against the C library's
 * printf %.*g, byte for byte, on random doubles of every magnitude and of
 * the usual ones with their rounding boundaries, on decimal values with few
 * digits (shortest representations that end in a tie), on ties themselves
 * and on the special values. */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "cfii/numfmt.h"
#include "support.h"

static uint64_t rng = 88172645463325252ULL;

static uint64_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

/* Returns 1 when nf_double and snprintf agree; prints the first mismatch. */
static int same(double x, int prec)
{
    char want[64], got[NF_MAX + 1];
    snprintf(want, sizeof want, "%.*g", prec, x);
    size_t n = nf_double(got, x, prec);
    got[n] = 0;
    if (!strcmp(want, got)) return 1;
    fprintf(stderr, "check_numfmt: %.17g at precision %d: printf '%s', nf_double '%s'\n", x, prec,
            want, got);
    return 0;
}

START_TEST(random_bit_patterns)
{
    long bad = 0;
    for (int i = 0; i < 300000 && bad < 5; i++) {
        uint64_t b = next();
        double x;
        memcpy(&x, &b, sizeof x);
        bad += !same(x, 1 + (int)(next() % 17));
        bad += !same(x, 10);
    }
    ck_assert_int_eq(bad, 0);
}
END_TEST

START_TEST(csv_magnitudes)
{
    /* Random mantissas at binary exponents -60 to 60 (1e-18 to 1e18), where
     * a CSV's numbers lie and nf_double takes its exact product with 10^k,
     * and the neighbours of p-digit numbers and of their midpoints there. */
    long bad = 0;
    for (int i = 0; i < 400000 && bad < 5; i++) {
        double x = ldexp(1.0 + (double)(next() >> 12) * 0x1p-52, (int)(next() % 121) - 60);
        if (next() & 1) x = -x;
        int prec = 1 + (int)(next() % 15);
        bad += !same(x, prec);
        bad += !same(x, 10);
        /* m / 10^d and m.5 / 10^d rounded to a double: a p-digit number and a
         * midpoint, each within an ulp of x's rounding boundary. */
        double m = (double)(next() % 1000000000000000ULL);
        int d = (int)(next() % 30) - 10;
        for (int half = 0; half < 2; half++) {
            double y = (m + 0.5 * half) / pow(10.0, d);
            for (int s = -1; s <= 1; s++)
                bad += !same(s ? nextafter(y, s * INFINITY) : y, 1 + (int)(next() % 15));
        }
    }
    ck_assert_int_eq(bad, 0);
}
END_TEST

START_TEST(short_decimals_and_ties)
{
    /* k / 10^d and their neighbours: shortest forms of few digits, many of
     * them ending in 5 right after the precision (the exact fallback). */
    long bad = 0;
    for (int i = 0; i < 200000 && bad < 5; i++) {
        double k = (double)(next() % 100000000000ULL);
        int d = (int)(next() % 30) - 12;
        double x = k * pow(10.0, -d);
        if (next() & 1) x = -x;
        for (int s = -1; s <= 1; s++) {
            double y = s ? nextafter(x, s * INFINITY) : x;
            for (int prec = 1; prec <= 16; prec++)
                bad += !same(y, prec);
        }
    }
    const double ties[] = {0.5,
                           1.5,
                           2.5,
                           0.125,
                           0.375,
                           1e15 + 0.5,
                           12345.5,
                           2.5e-5,
                           9.5,
                           99.5,
                           9999999999.5,
                           0.00015,
                           1e-5,
                           1e-4,
                           123456789.0,
                           1e300,
                           4.9406564584124654e-324,
                           -0.0,
                           0.0,
                           1.0 / 3.0,
                           2e-308,
                           1.7976931348623157e308};
    for (size_t i = 0; i < sizeof ties / sizeof *ties; i++)
        for (int prec = 1; prec <= 17; prec++)
            bad += !same(ties[i], prec);
    ck_assert_int_eq(bad, 0);
}
END_TEST

START_TEST(special_values)
{
    long bad = 0;
    bad += !same(INFINITY, 10);
    bad += !same(-INFINITY, 10);
    bad += !same(NAN, 10);
    bad += !same(-NAN, 10);
    ck_assert_int_eq(bad, 0);
}
END_TEST

int main(void)
{
    const TTest *const tests[] = {random_bit_patterns, csv_magnitudes, short_decimals_and_ties,
                                  special_values, NULL};
    return run_tests("numfmt", "core", NULL, NULL, 0, tests);
}
