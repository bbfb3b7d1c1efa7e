/*
 * error.c: status names, message formatting, the warning list, and the
 * string and clock helpers.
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
