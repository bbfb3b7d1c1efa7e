/*
 * numfmt.cc: the one C++ file of cfii, a C entry point to {fmt}'s floating
 * point formatting (Dragonbox and Grisu with an exact fallback), which gives
 * the digits of glibc's printf %.*g, rounding of ties included, in about half
 * the time. No equation of controller.md lives here.
 */
#include "cfii/numfmt.h"

#include <fmt/format.h>

extern "C" size_t nf_double(char *buf, double x, int precision)
{
    auto r = fmt::format_to_n(buf, NF_MAX, "{:.{}g}", x, precision);
    return r.size < NF_MAX ? r.size : NF_MAX;
}
