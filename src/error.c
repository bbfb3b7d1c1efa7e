/*
 * error.c: status names, message formatting, the warning list, UTF-8
 * checks, and the string and clock helpers.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/error.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static const char *const status_names[CFII_NSTATUS] = {
    [CFII_OK] = "ok",
    [CFII_EBOUND] = "bound failed",
    [CFII_EUSAGE] = "usage error",
    [CFII_ESCENARIO] = "invalid scenario",
    [CFII_ESOLVER] = "solver failure",
    [CFII_EIO] = "I/O error",
    [CFII_ENOMEM] = "out of memory",
    [CFII_EINTR] = "interrupted",
};

const char *cfii_status_str(cfii_status st)
{
    if ((int)st < 0 || st >= CFII_NSTATUS) return "unknown status";
    return status_names[st];
}

void cfii_msgf(cfii_msg *m, const char *fmt, ...)
{
    if (!m) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m->text, sizeof m->text, fmt, ap);
    va_end(ap);
}

void cfii_msg_prefix(cfii_msg *m, const char *fmt, ...)
{
    if (!m) return;
    char pre[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    size_t np = strlen(pre), old = strnlen(m->text, sizeof m->text - 1);
    if (np + old > sizeof m->text - 1) old = sizeof m->text - 1 - np;
    memmove(m->text + np, m->text, old);
    memcpy(m->text, pre, np);
    m->text[np + old] = 0;
}

char *cfii_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

size_t cfii_utf8_len(const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    size_t n;
    unsigned char lo = 0x80, hi = 0xbf; /* the second byte's range */
    if (p[0] < 0x80) return 1;
    if (p[0] < 0xc2) return 0; /* a continuation byte, or an overlong 2-byte form */
    if (p[0] < 0xe0)
        n = 2;
    else if (p[0] < 0xf0) {
        n = 3;
        if (p[0] == 0xe0) lo = 0xa0; /* overlong */
        if (p[0] == 0xed) hi = 0x9f; /* surrogates */
    } else if (p[0] < 0xf5) {
        n = 4;
        if (p[0] == 0xf0) lo = 0x90; /* overlong */
        if (p[0] == 0xf4) hi = 0x8f; /* past U+10FFFF */
    } else
        return 0;
    if (p[1] < lo || p[1] > hi) return 0;
    for (size_t k = 2; k < n; k++)
        if (p[k] < 0x80 || p[k] > 0xbf) return 0;
    return n;
}

const char *cfii_utf8_bad(const char *s)
{
    for (size_t n; *s; s += n)
        if (!(n = cfii_utf8_len(s))) return s;
    return NULL;
}

char *cfii_join(const char *a, const char *sep, const char *b)
{
    size_t la = strlen(a), ls = strlen(sep), lb = strlen(b);
    char *r = malloc(la + ls + lb + 1);
    if (!r) return NULL;
    memcpy(r, a, la);
    memcpy(r + la, sep, ls);
    memcpy(r + la + ls, b, lb + 1);
    return r;
}

double cfii_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

cfii_status cfii_warn(cfii_warnings *w, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (w->n == w->cap) {
        size_t cap = w->cap ? 2 * w->cap : 8;
        char **p = realloc(w->items, cap * sizeof *p);
        if (!p) return CFII_ENOMEM;
        w->items = p;
        w->cap = cap;
    }
    char *s = cfii_strdup(buf);
    if (!s) return CFII_ENOMEM;
    w->items[w->n++] = s;
    return CFII_OK;
}

void cfii_warnings_clear(cfii_warnings *w)
{
    if (!w) return;
    for (size_t i = 0; i < w->n; i++)
        free(w->items[i]);
    free(w->items);
    w->items = NULL;
    w->n = w->cap = 0;
}
