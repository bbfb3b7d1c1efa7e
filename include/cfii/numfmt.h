/*
 * numfmt.h: printf's %.*g, digit for digit, about three times as fast
 * (C++17's std::to_chars; numfmt.cc says how). The CSV writer spends most
 * of its time here.
 */
#ifndef CFII_NUMFMT_H
#define CFII_NUMFMT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Writes x as "%.*g" with precision significant digits (1 to 17) into buf,
 * which must hold NF_MAX bytes; returns the length (no terminating NUL). */
#define NF_MAX 32
size_t nf_double(char *buf, double x, int precision);

#ifdef __cplusplus
}
#endif

#endif
