/*
 * numfmt.cc: the one C++ file of cfii, printf's %.*g, digit for digit,
 * rounding of ties included. No equation of docs/model.md lives here.
 *
 * The fast path (fixed_digits) takes the p digits of x from one product
 * with a power of ten, x 10^k for k = 0 to 22 (exact powers): numbers from
 * 10^(p-23) to 10^p, which a CSV's are, at about a third of the cost of
 * to_chars. The next takes the shortest representation S of x from C++17's
 * std::to_chars (Ryu; the shortest decimal that reads back as x, the one
 * nearest x among those) and rounds its digits to the precision p. That
 * gives the digits of x itself rounded to p, except when S is exactly a tie
 * at digit p + 1 (its digit p + 1 is its last, and a 5): a decimal midpoint
 * M between x and S would lie inside x's rounding interval, where, for
 * p <= 15, it is either S itself or shorter than S, nearer x than S, or a
 * p-digit number's half a unit away from one, wider than the interval.
 * Ties, p > 15, zero, the subnormal (whose interval is wider) and the
 * non-finite go to to_chars with the precision (exact, about twice as slow
 * again).
 */
#include "cfii/numfmt.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace
{

size_t exact(char *buf, double x, int precision)
{
    auto r = std::to_chars(buf, buf + NF_MAX, x, std::chars_format::general, precision);
    return static_cast<size_t>(r.ptr - buf);
}

/* The p significant digits of a = |x| (normal) from one product with a
 * power of ten: N = a 10^k lies in [10^(p-1), 10^p) for k = p - 1 - e10,
 * and 10^k is exact for 0 <= k <= 22. The product hi is N rounded to a grid
 * of at most 1/8 (N < 10^15 < 2^50) on which N's integer and midpoint
 * values lie, so rounding cannot carry N across a midpoint: hi above
 * (below) r + 1/2 means N is too. hi exactly r + 1/2 (N a tie, or near
 * one) is left to the caller, as are a outside [10^(p-23), 10^p). Writes p
 * digits and e10, or returns false. */
bool fixed_digits(double a, int p, char *dig, int *e10)
{
    static const double pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                     1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                     1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    uint64_t bits;
    std::memcpy(&bits, &a, sizeof bits);
    /* floor(log10 a) is e or e + 1 for e = floor(e2 log10 2), e2 a's binary
     * exponent (78913 / 2^18 is log10 2 to 6e-7, exact for |e2| < 1700). */
    int e = ((static_cast<int>(bits >> 52) - 1023) * 78913) >> 18;
    double hi = 0;
    for (int tries = 0;; tries++) {
        const int k = p - 1 - e;
        if (k < 0 || k > 22 || tries == 3) return false;
        hi = a * pow10[k];
        if (hi >= pow10[p])
            e++;
        else if (hi < pow10[p - 1])
            e--;
        else
            break;
    }
    auto r = static_cast<uint64_t>(hi);              /* hi < 10^15: exact floor */
    const double frac = hi - static_cast<double>(r); /* exact */
    if (frac == 0.5) return false;
    if (frac > 0.5) r++;
    if (r == static_cast<uint64_t>(pow10[p])) { /* 9.99 -> 10.0 */
        r = static_cast<uint64_t>(pow10[p - 1]);
        e++;
    }
    static const char pairs[] = "00010203040506070809101112131415161718192021222324"
                                "25262728293031323334353637383940414243444546474849"
                                "50515253545556575859606162636465666768697071727374"
                                "75767778798081828384858687888990919293949596979899";
    int i = p;
    for (; i >= 2; i -= 2, r /= 100)
        std::memcpy(dig + i - 2, pairs + 2 * (r % 100), 2);
    if (i) dig[0] = static_cast<char>('0' + r);
    *e10 = e;
    return true;
}

/* The digits of x's shortest representation (to_chars) rounded to p: n of
 * them (at most p) and e10; false when that shortest form ends in a tie
 * right after digit p, which only the exact conversion decides. */
bool shortest_digits(double x, int p, char *dig, int *n, int *e10)
{
    char s[NF_MAX];
    auto r = std::to_chars(s, s + sizeof s, x, std::chars_format::scientific);
    const char *c = s, *end = r.ptr;
    if (*c == '-') c++;
    int k = 0, e = 0;
    for (; c < end && *c != 'e'; c++)
        if (*c != '.') dig[k++] = *c;
    /* x = d0.d1d2... * 10^e; to_chars writes no NUL */
    const bool eneg = c[1] == '-';
    for (c += 2; c < end; c++)
        e = 10 * e + (*c - '0');
    if (eneg) e = -e;
    if (k > p) {
        const char first = dig[p];
        if (first == '5' && k == p + 1) return false;
        k = p;
        if (first >= '5') {
            int i = k - 1;
            while (i >= 0 && dig[i] == '9')
                dig[i--] = '0';
            if (i >= 0)
                dig[i]++;
            else {
                dig[0] = '1'; /* 9.99 -> 10.0: one digit more in front */
                e++;
            }
        }
    }
    *n = k;
    *e10 = e;
    return true;
}

} // namespace

extern "C" size_t nf_double(char *buf, double x, int precision)
{
    if (precision < 1 || precision > 15 || !std::isnormal(x))
        return exact(buf, x, precision < 1 ? 1 : precision);
    const bool neg = std::signbit(x);
    char dig[20];
    int n = precision, e10 = 0;
    if (!fixed_digits(std::fabs(x), precision, dig, &e10) &&
        !shortest_digits(x, precision, dig, &n, &e10))
        return exact(buf, x, precision);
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
