/*
 * error.c: status names, message formatting, the warning list, UTF-8
 * checks, and where an output file is written and given its final name
 * (cfii_output_names, cfii_output_commit).
 */
#define _XOPEN_SOURCE 700 /* realpath */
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

/* The file an output named path goes to (cfii_output_names), or NULL. */
static char *output_target(const char *path, int in_place)
{
    struct stat lst;
    if (!in_place && lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode)) {
        char *target = realpath(path, NULL), name[4096];
        if (target) return target;
        /* A link to a file yet to be written: the name it holds, from the
         * link's folder when relative. */
        ssize_t n = readlink(path, name, sizeof name - 1);
        if (n > 0) {
            name[n] = 0;
            const char *slash = strrchr(path, '/');
            if (name[0] == '/' || !slash) return cfii_strdup(name);
            char *dir = cfii_strdup(path);
            if (!dir) return NULL;
            dir[slash - path] = 0;
            target = cfii_join(dir, "/", name);
            free(dir);
            return target;
        }
    }
    return cfii_strdup(path);
}

cfii_status cfii_output_names(const char *path, char **final, char **partial, int *in_place)
{
    struct stat st;
    const int direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode);
    char *f = output_target(path, direct),
         *p = f ? cfii_join(f, "", direct ? "" : ".partial") : NULL;
    if (!p) {
        free(f);
        return CFII_ENOMEM;
    }
    *final = f;
    *partial = p;
    *in_place = direct;
    return CFII_OK;
}

FILE *cfii_output_open(const char *partial, int in_place, char **tmp)
{
    if (in_place) {
        *tmp = NULL;
        return fopen(partial, "w");
    }
    char pid[32];
    snprintf(pid, sizeof pid, ".%ld", (long)getpid());
    char *name = cfii_join(partial, "", pid);
    if (!name) {
        errno = ENOMEM;
        return NULL;
    }
    int fd = open(name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno == EEXIST && !unlink(name))
        fd = open(name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        const int e = errno;
        if (fd >= 0) {
            close(fd);
            unlink(name);
        }
        free(name);
        errno = e;
        return NULL;
    }
    *tmp = name;
    return f;
}

cfii_status cfii_open_failed(cfii_msg *msg, const char *name)
{
    if (errno == EINTR) {
        cfii_msgf(msg, "interrupted while opening %s", name);
        return CFII_EINTR;
    }
    cfii_msgf(msg, "cannot write %s: %s", name, strerror(errno));
    return CFII_EIO;
}

int cfii_output_commit(const char *partial, const char *final)
{
    if (unlink(final) && errno != ENOENT) return -1;
    return rename(partial, final);
}

/* path's canonical name when it does not exist: its folder's real path and
 * its base name; NULL when the folder does not exist either. */
static char *canonical_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir =
        slash ? strndup(path, slash == path ? 1 : (size_t)(slash - path)) : cfii_strdup(".");
    char *real = dir ? realpath(dir, NULL) : NULL;
    char *name = real ? cfii_join(real, "/", slash ? slash + 1 : path) : NULL;
    free(real);
    free(dir);
    return name;
}

int cfii_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    const int ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
    if (ea && eb) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino && !S_ISCHR(sa.st_mode);
    if (ea || eb) return 0;
    char *ca = canonical_name(a), *cb = canonical_name(b);
    const int same = ca && cb && !strcmp(ca, cb);
    free(ca);
    free(cb);
    return same;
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
