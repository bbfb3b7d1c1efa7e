/*
 * numfmt.cc: the one C++ file of cfii, printf's %.*g from the C++17
 * std::to_chars of libstdc++ (Ryu), digit for digit, rounding of ties
 * included. No equation of controller.md lives here.
 *
 * The fast path takes the shortest representation S of x (the shortest
 * decimal that reads back as x; to_chars picks the one nearest x among
 * those) and rounds its digits to the precision p. That gives the digits of
 * x itself rounded to p, except when S is exactly a tie at digit p + 1 (its
 * digit p + 1 is its last, and a 5): a decimal midpoint M between x and S
 * would lie inside x's rounding interval, where, for p <= 15, it is either S
 * itself or shorter than S, nearer x than S, or a p-digit number's half a
 * unit away from one, wider than the interval. Ties, p > 15, zero, the
 * subnormal (whose interval is wider) and the non-finite go to to_chars with
 * the precision (exact, about twice as slow).
 */
#include "cfii/numfmt.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace
{

size_t exact(char *buf, double x, int precision)
{
    auto r = std::to_chars(buf, buf + NF_MAX, x, std::chars_format::general, precision);
    return static_cast<size_t>(r.ptr - buf);
}

} // namespace

extern "C" size_t nf_double(char *buf, double x, int precision)
{
    if (precision < 1 || precision > 15 || !std::isnormal(x))
        return exact(buf, x, precision < 1 ? 1 : precision);
    char s[NF_MAX];
    auto r = std::to_chars(s, s + sizeof s, x, std::chars_format::scientific);
    const char *p = s, *end = r.ptr;
    const bool neg = *p == '-';
    if (neg) p++;
    char dig[20];
    int n = 0;
    for (; p < end && *p != 'e'; p++)
        if (*p != '.') dig[n++] = *p;
    int e10 = 0; /* x = d0.d1d2... * 10^e10; to_chars writes no NUL */
    const bool eneg = p[1] == '-';
    for (p += 2; p < end; p++)
        e10 = 10 * e10 + (*p - '0');
    if (eneg) e10 = -e10;
    if (n > precision) {
        const char first = dig[precision];
        if (first == '5' && n == precision + 1) return exact(buf, x, precision);
        n = precision;
        if (first >= '5') {
            int k = n - 1;
            while (k >= 0 && dig[k] == '9')
                dig[k--] = '0';
            if (k >= 0)
                dig[k]++;
            else {
                dig[0] = '1'; /* 9.99 -> 10.0: one digit more in front */
                e10++;
            }
        }
    }
    while (n > 1 && dig[n - 1] == '0')
        n--;
    char *o = buf;
    if (neg) *o++ = '-';
    if (e10 < -4 || e10 >= precision) {
        *o++ = dig[0];
        if (n > 1) {
            *o++ = '.';
            std::memcpy(o, dig + 1, static_cast<size_t>(n - 1));
            o += n - 1;
        }
        *o++ = 'e';
        *o++ = e10 < 0 ? '-' : '+';
        int a = e10 < 0 ? -e10 : e10;
        if (a >= 100) *o++ = static_cast<char>('0' + a / 100);
        *o++ = static_cast<char>('0' + a / 10 % 10);
        *o++ = static_cast<char>('0' + a % 10);
    } else if (e10 < 0) {
        *o++ = '0';
        *o++ = '.';
        for (int k = -1; k > e10; k--)
            *o++ = '0';
        std::memcpy(o, dig, static_cast<size_t>(n));
        o += n;
    } else {
        for (int k = 0; k <= e10; k++)
            *o++ = k < n ? dig[k] : '0';
        if (n > e10 + 1) {
            *o++ = '.';
            std::memcpy(o, dig + e10 + 1, static_cast<size_t>(n - e10 - 1));
            o += n - e10 - 1;
        }
    }
    return static_cast<size_t>(o - buf);
}
