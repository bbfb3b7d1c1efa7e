/*
 * sweep.c: sweep definitions and their expansion into runs (sweep.h). Random
 * draws use SplitMix64 on (seed, run, axis), so they depend on nothing else.
 */
#define _POSIX_C_SOURCE 200809L
#include "cfii/sweep.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <nettle/sha2.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void axis_clear(scn_axis *a)
{
    free(a->path);
    for (size_t j = 0; j < a->nvalues; j++)
        free(a->values[j]);
    free(a->values);
    memset(a, 0, sizeof *a);
}

static cfii_status axis_copy(const scn_axis *src, scn_axis *dst)
{
    *dst = *src;
    dst->path = cfii_strdup(src->path);
    dst->values = src->nvalues ? calloc(src->nvalues, sizeof *dst->values) : NULL;
    if (!dst->path || (src->nvalues && !dst->values)) goto fail;
    for (size_t j = 0; j < src->nvalues; j++)
        if (!(dst->values[j] = cfii_strdup(src->values[j]))) goto fail;
    return CFII_OK;
fail:
    dst->nvalues = src->nvalues;
    axis_clear(dst);
    return CFII_ENOMEM;
}

/* Splits "PATH=REST", checking PATH like --set does. */
static cfii_status split_path(const char *arg, const char *what, char **path, const char **rest,
                              cfii_msg *msg)
{
    char **parts = NULL, *value = NULL;
    size_t np = 0;
    cfii_status rc = scn_parse_set(arg, &parts, &np, &value, msg);
    if (rc) {
        cfii_msg_prefix(msg, "%s: ", what);
        return rc;
    }
    scn_free_parts(parts, np);
    free(value);
    size_t n = (size_t)(strchr(arg, '=') - arg);
    if (!(*path = malloc(n + 1))) return CFII_ENOMEM;
    memcpy(*path, arg, n);
    (*path)[n] = 0;
    *rest = arg + n + 1;
    return CFII_OK;
}

cfii_status sw_parse_grid(const char *arg, scn_axis *out, cfii_msg *msg)
{
    scn_axis a = {0};
    const char *rest;
    cfii_status rc = split_path(arg, "--grid", &a.path, &rest, msg);
    if (rc) return rc;
    size_t n = 1;
    for (const char *c = rest; *c; c++)
        n += *c == ',';
    rc = CFII_ENOMEM;
    if (!(a.values = calloc(n, sizeof *a.values))) goto out;
    for (const char *c = rest;; c++) {
        const char *e = strchr(c, ',');
        size_t len = e ? (size_t)(e - c) : strlen(c);
        if (!len) {
            cfii_msgf(msg, "--grid %s: empty value in the list", arg);
            rc = CFII_EUSAGE;
            goto out;
        }
        if (!(a.values[a.nvalues] = malloc(len + 1))) goto out;
        memcpy(a.values[a.nvalues], c, len);
        a.values[a.nvalues++][len] = 0;
        if (!e) break;
        c = e;
    }
    *out = a;
    return CFII_OK;
out:
    axis_clear(&a);
    return rc;
}

static int parse_double(const char *s, size_t len, double *out)
{
    char buf[64], *end;
    if (!len || len >= sizeof buf || isspace((unsigned char)*s)) return 0;
    memcpy(buf, s, len);
    buf[len] = 0;
    errno = 0;
    *out = strtod(buf, &end);
    return *end == 0 && end != buf && errno == 0 && isfinite(*out);
}

cfii_status sw_parse_random(const char *arg, int log, scn_axis *out, cfii_msg *msg)
{
    scn_axis a = {.random = 1, .log = log};
    const char *rest;
    cfii_status rc = split_path(arg, "--random", &a.path, &rest, msg);
    if (rc) return rc;
    const char *colon = strchr(rest, ':');
    size_t hilen = colon ? strlen(colon + 1) : 0;
    if (hilen > 4 && !strcmp(colon + 1 + hilen - 4, ":log")) {
        a.log = 1;
        hilen -= 4;
    }
    if (!colon || !parse_double(rest, (size_t)(colon - rest), &a.lo) ||
        !parse_double(colon + 1, hilen, &a.hi) || !(a.hi > a.lo)) {
        cfii_msgf(msg, "--random %s: expected PATH=LOW:HIGH or PATH=LOW:HIGH:log with LOW < HIGH",
                  arg);
        axis_clear(&a);
        return CFII_EUSAGE;
    }
    if (a.log && !(a.lo > 0)) {
        cfii_msgf(msg, "--random %s: a log-uniform range needs LOW > 0", arg);
        axis_clear(&a);
        return CFII_EUSAGE;
    }
    *out = a;
    return CFII_OK;
}

/* The axis of d that would replace word's value (PATH=VALUE): one of the
 * same path, or of a path that holds it; NULL when none. */
static const scn_axis *axis_over(const sw_def *d, const char *word)
{
    const size_t n = strcspn(word, "=");
    for (size_t i = 0; i < d->naxes; i++) {
        const size_t m = strlen(d->axes[i].path);
        if (m <= n && !strncmp(word, d->axes[i].path, m) && (m == n || word[m] == '.'))
            return &d->axes[i];
    }
    return NULL;
}

/* One line of a list file (lineno, NUL-terminated, without its line end):
 * skipped when empty or a comment, else checked and kept. The axes' paths
 * from the command line are cli; the others are the scenario's. */
static cfii_status list_line(sw_def *d, const char *path, size_t lineno, char *p,
                             const scn_axis *cli, size_t ncli, size_t *alloc, cfii_msg *msg)
{
    while (isspace((unsigned char)*p))
        p++;
    if (!*p || *p == '#') return CFII_OK;
    /* Every word must be PATH=VALUE, on a path no axis sweeps. */
    for (char *w = p; *w;) {
        const size_t len = strcspn(w, " \t");
        char *word = strndup(w, len);
        if (!word) return CFII_ENOMEM;
        char **parts = NULL, *value = NULL;
        size_t np = 0;
        cfii_status rc = scn_parse_set(word, &parts, &np, &value, msg);
        scn_free_parts(parts, np);
        free(value);
        if (rc) {
            free(word);
            cfii_msg_prefix(msg, "%s:%zu: ", path, lineno);
            return rc == CFII_ENOMEM ? rc : CFII_ESCENARIO;
        }
        const scn_axis *a = axis_over(d, word);
        if (a) {
            int from_cli = 0;
            for (size_t i = 0; i < ncli && !from_cli; i++)
                from_cli = !strcmp(cli[i].path, a->path);
            char by[64];
            snprintf(by, sizeof by, "%s%s", from_cli ? "--" : "the scenario's sweep.",
                     a->random ? "random" : "grid");
            const size_t n = strcspn(word, "=");
            if (n == strlen(a->path))
                cfii_msgf(msg,
                          "%s:%zu: %.*s is set by the list and swept by %s, whose values would "
                          "replace the list's; sweep it in one of them",
                          path, lineno, (int)n, word, by);
            else
                cfii_msgf(msg,
                          "%s:%zu: %.*s is set by the list and lies in %s, swept by %s, whose "
                          "values would replace the list's; sweep it in one of them",
                          path, lineno, (int)n, word, a->path, by);
            free(word);
            return CFII_EUSAGE;
        }
        free(word);
        w += len;
        while (*w == ' ' || *w == '\t')
            w++;
    }
    if (d->nlines == *alloc) {
        const size_t na = *alloc ? 2 * *alloc : 64;
        char **nl = realloc(d->lines, na * sizeof *nl);
        if (!nl) return CFII_ENOMEM;
        d->lines = nl;
        *alloc = na;
    }
    if (!(d->lines[d->nlines] = cfii_strdup(p))) return CFII_ENOMEM;
    d->nlines++;
    return CFII_OK;
}

/* Reads a list file: one run per non-empty line, PATH=VALUE words; '#'
 * starts a comment line. Lines end in LF, CRLF or CR alone; a NUL byte is
 * refused at its line (the list is not text). */
static cfii_status read_list(sw_def *d, const char *path, const scn_axis *cli, size_t ncli,
                             cfii_msg *msg)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        cfii_msgf(msg, "%s: cannot open the list: %s", path, strerror(errno));
        return CFII_EIO;
    }
    cfii_status rc = CFII_OK;
    char *buf = NULL;
    size_t cap = 0, lineno = 0, alloc = 0;
    ssize_t got;
    /* getline splits at LF; each piece is split again at every CR (the CR
     * of a CRLF ends the piece). */
    while (!rc && (got = getline(&buf, &cap, f)) > 0) {
        char *p = buf, *end = buf + got;
        if (end[-1] == '\n') *--end = 0;
        for (;;) {
            char *cr = memchr(p, '\r', (size_t)(end - p)), *e = cr ? cr : end;
            lineno++;
            if (memchr(p, 0, (size_t)(e - p))) {
                cfii_msgf(msg, "%s:%zu: a NUL byte: a list is text, one run per line", path,
                          lineno);
                rc = CFII_EUSAGE;
                break;
            }
            *e = 0;
            if ((rc = list_line(d, path, lineno, p, cli, ncli, &alloc, msg))) break;
            if (!cr || cr + 1 == end) break;
            p = cr + 1;
        }
    }
    if (!rc && ferror(f)) {
        cfii_msgf(msg, "%s: cannot read the list: %s", path, strerror(errno));
        rc = CFII_EIO;
    }
    if (!rc && !d->nlines) {
        cfii_msgf(msg, "%s: the list has no runs", path);
        rc = CFII_ESCENARIO;
    }
    free(buf);
    fclose(f);
    return rc;
}

/* Appends printf output to a growing string. */
static cfii_status appendf(char **buf, size_t *len, size_t *cap, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static cfii_status appendf(char **buf, size_t *len, size_t *cap, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int n = vsnprintf(*buf ? *buf + *len : NULL, *buf ? *cap - *len : 0, fmt, ap);
        va_end(ap);
        if (n < 0) return CFII_ENOMEM;
        if (*buf && *len + (size_t)n < *cap) {
            *len += (size_t)n;
            return CFII_OK;
        }
        size_t nc = (*cap ? *cap : 1024) * 2 + (size_t)n;
        char *nb = realloc(*buf, nc);
        if (!nb) return CFII_ENOMEM;
        *buf = nb;
        *cap = nc;
    }
}

void sw_sha256_hex(const char *text, size_t len, char hex[65])
{
    struct sha256_ctx sha;
    uint8_t dig[SHA256_DIGEST_SIZE];
    sha256_init(&sha);
    sha256_update(&sha, len, (const uint8_t *)text);
    sha256_digest(&sha, sizeof dig, dig);
    for (size_t i = 0; i < sizeof dig; i++)
        snprintf(hex + 2 * i, 3, "%02x", dig[i]);
}

/* The canonical text of the definition (also written to sweep.json) and its hash. */
static cfii_status canonical(sw_def *d)
{
    char *b = NULL;
    size_t len = 0, cap = 0;
    cfii_status rc = appendf(&b, &len, &cap, "scenario_sha256=%s\n", d->sha256);
    for (size_t i = 0; !rc && i < d->nbase; i++)
        rc = appendf(&b, &len, &cap, "set=%s\n", d->base[i]);
    for (size_t i = 0; !rc && i < d->nlines; i++)
        rc = appendf(&b, &len, &cap, "line=%s\n", d->lines[i]);
    for (size_t i = 0; !rc && i < d->naxes; i++) {
        const scn_axis *a = &d->axes[i];
        if (a->random) {
            rc = appendf(&b, &len, &cap, "random=%s=%.17g:%.17g%s\n", a->path, a->lo, a->hi,
                         a->log ? ":log" : "");
            continue;
        }
        rc = appendf(&b, &len, &cap, "grid=%s=", a->path);
        for (size_t j = 0; !rc && j < a->nvalues; j++)
            rc = appendf(&b, &len, &cap, "%s%s", j ? "," : "", a->values[j]);
        if (!rc) rc = appendf(&b, &len, &cap, "\n");
    }
    if (!rc)
        rc = appendf(&b, &len, &cap, "samples=%ld\nseed=%llu\nruns=%zu\n", d->samples, d->seed,
                     d->nruns);
    if (rc) {
        free(b);
        return rc;
    }
    sw_sha256_hex(b, len, d->id);
    d->canonical = b;
    return CFII_OK;
}

/* The scenario's list file, relative to the scenario's folder. */
static char *relative_to(const char *scenario, const char *path)
{
    const char *slash = strrchr(scenario, '/');
    if (path[0] == '/' || !slash) return cfii_strdup(path);
    size_t n = (size_t)(slash - scenario) + 1, m = strlen(path);
    char *r = malloc(n + m + 1);
    if (!r) return NULL;
    memcpy(r, scenario, n);
    memcpy(r + n, path, m + 1);
    return r;
}

cfii_status sw_build(const scn_scenario *s, char *const *base, size_t nbase, const scn_axis *cli,
                     size_t ncli, const char *list, long samples, int seed_given,
                     unsigned long long seed, sw_def **out, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    const scn_sweep *w = &s->sweep;
    sw_def *d = calloc(1, sizeof *d);
    scn_axis *tmp = calloc(w->naxes + ncli + 1, sizeof *tmp);
    size_t nt = 0;
    char *listpath = NULL;
    if (!d || !tmp) goto out;
    if (!(d->scenario = cfii_strdup(s->path))) goto out;
    memcpy(d->sha256, s->sha256, sizeof d->sha256);
    if (nbase && !(d->base = calloc(nbase, sizeof *d->base))) goto out;
    for (; d->nbase < nbase; d->nbase++)
        if (!(d->base[d->nbase] = cfii_strdup(base[d->nbase]))) goto out;
    /* Scenario axes, replaced or extended by the command line's. */
    for (size_t i = 0; i < w->naxes; i++, nt++)
        if ((rc = axis_copy(&w->axes[i], &tmp[nt]))) goto out;
    for (size_t i = 0; i < ncli; i++) {
        size_t j = 0;
        while (j < nt && strcmp(tmp[j].path, cli[i].path))
            j++;
        if (j < nt) axis_clear(&tmp[j]);
        if ((rc = axis_copy(&cli[i], &tmp[j]))) goto out;
        if (j == nt) nt++;
    }
    rc = CFII_ENOMEM;
    if (!(d->axes = calloc(nt + 1, sizeof *d->axes))) goto out;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < nt; i++)
            if (tmp[i].random == pass) {
                d->axes[d->naxes++] = tmp[i];
                memset(&tmp[i], 0, sizeof tmp[i]);
                if (!pass) d->ngrid_axes++;
            }
    if (list)
        listpath = cfii_strdup(list);
    else if (w->list)
        listpath = relative_to(s->path, w->list);
    if ((list || w->list) && !listpath) goto out;
    if (listpath && (rc = read_list(d, listpath, cli, ncli, msg))) goto out;
    d->samples = samples > 0 ? samples : w->samples;
    d->seed = seed_given ? seed : w->seed;
    rc = CFII_EUSAGE;
    if (!d->naxes && !d->nlines) {
        cfii_msgf(msg, "the sweep has no runs: give --grid, --random or --list, or a sweep "
                       "section in the scenario");
        goto out;
    }
    if (d->naxes > d->ngrid_axes && d->samples < 1) {
        cfii_msgf(msg, "random axes need a number of samples (--samples N or sweep.samples)");
        goto out;
    }
    if (d->naxes == d->ngrid_axes && d->samples > 1) {
        cfii_msgf(msg, "--samples needs a random axis (--random PATH=LOW:HIGH)");
        goto out;
    }
    if (d->samples < 1) d->samples = 1;
    double total = d->nlines ? (double)d->nlines : 1;
    d->ngrid = 1;
    for (size_t i = 0; i < d->ngrid_axes; i++) {
        d->ngrid *= d->axes[i].nvalues;
        total *= (double)d->axes[i].nvalues;
    }
    total *= (double)d->samples;
    if (total > (double)SW_MAX_RUNS) {
        cfii_msgf(msg, "the sweep has %.3g runs; at most %lu are allowed", total, SW_MAX_RUNS);
        goto out;
    }
    d->nruns = (size_t)total;
    if ((rc = canonical(d))) goto out;
    *out = d;
    d = NULL;
    rc = CFII_OK;
out:
    for (size_t i = 0; tmp && i < nt; i++)
        axis_clear(&tmp[i]);
    free(tmp);
    free(listpath);
    sw_free(d);
    return rc;
}

void sw_free(sw_def *d)
{
    if (!d) return;
    free(d->scenario);
    for (size_t i = 0; i < d->nbase; i++)
        free(d->base[i]);
    free(d->base);
    for (size_t i = 0; i < d->naxes; i++)
        axis_clear(&d->axes[i]);
    free(d->axes);
    for (size_t i = 0; i < d->nlines; i++)
        free(d->lines[i]);
    free(d->lines);
    free(d->canonical);
    free(d);
}

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

/* Uniform in [0, 1) from (seed, run, axis) alone. */
static double draw(unsigned long long seed, size_t k, size_t axis)
{
    uint64_t h = splitmix64(splitmix64(seed) ^ splitmix64((uint64_t)k * 0x100000001B3ULL + axis));
    return (double)(h >> 11) * 0x1.0p-53;
}

/* The value of axis a in run k, formatted (buf must hold 64 chars). */
static const char *axis_value(const sw_def *d, size_t k, size_t a, char *buf)
{
    const scn_axis *x = &d->axes[a];
    if (!x->random) {
        size_t gi = (k / (size_t)d->samples) % d->ngrid;
        /* mixed radix, last grid axis fastest */
        for (size_t i = d->ngrid_axes; i-- > a + 1;)
            gi /= d->axes[i].nvalues;
        return x->values[gi % x->nvalues];
    }
    double u = draw(d->seed, k, a);
    double v =
        x->log ? exp(log(x->lo) + u * (log(x->hi) - log(x->lo))) : x->lo + u * (x->hi - x->lo);
    snprintf(buf, 64, "%.17g", v);
    return buf;
}

static const char *line_of(const sw_def *d, size_t k)
{
    return d->nlines ? d->lines[k / ((size_t)d->samples * d->ngrid)] : NULL;
}

void sw_free_sets(char **sets, size_t n)
{
    scn_free_parts(sets, n);
}

cfii_status sw_run_sets(const sw_def *d, size_t k, char ***sets, size_t *n)
{
    const char *line = line_of(d, k);
    size_t words = 0;
    for (const char *p = line; p && *p;) {
        p += strspn(p, " \t");
        if (!*p) break;
        words++;
        p += strcspn(p, " \t");
    }
    size_t total = d->nbase + words + d->naxes, m = 0;
    char **out = calloc(total + 1, sizeof *out);
    if (!out) return CFII_ENOMEM;
    for (size_t i = 0; i < d->nbase; i++)
        if (!(out[m++] = cfii_strdup(d->base[i]))) goto fail;
    for (const char *p = line; p && *p;) {
        p += strspn(p, " \t");
        if (!*p) break;
        size_t len = strcspn(p, " \t");
        if (!(out[m] = malloc(len + 1))) goto fail;
        memcpy(out[m], p, len);
        out[m++][len] = 0;
        p += len;
    }
    for (size_t a = 0; a < d->naxes; a++) {
        char buf[64];
        const char *v = axis_value(d, k, a, buf);
        size_t lp = strlen(d->axes[a].path), lv = strlen(v);
        if (!(out[m] = malloc(lp + lv + 2))) goto fail;
        memcpy(out[m], d->axes[a].path, lp);
        out[m][lp] = '=';
        memcpy(out[m++] + lp + 1, v, lv + 1);
    }
    *sets = out;
    *n = m;
    return CFII_OK;
fail:
    sw_free_sets(out, m);
    return CFII_ENOMEM;
}

size_t sw_ncolumns(const sw_def *d)
{
    return (d->nlines ? 1 : 0) + d->naxes;
}

const char *sw_column(const sw_def *d, size_t i)
{
    if (d->nlines) {
        if (i == 0) return "list";
        i--;
    }
    return d->axes[i].path;
}

cfii_status sw_run_values(const sw_def *d, size_t k, char ***vals, size_t *n)
{
    size_t nc = sw_ncolumns(d), m = 0;
    char **out = calloc(nc + 1, sizeof *out);
    if (!out) return CFII_ENOMEM;
    if (d->nlines && !(out[m++] = cfii_strdup(line_of(d, k)))) goto fail;
    for (size_t a = 0; a < d->naxes; a++) {
        char buf[64];
        if (!(out[m++] = cfii_strdup(axis_value(d, k, a, buf)))) goto fail;
    }
    *vals = out;
    *n = m;
    return CFII_OK;
fail:
    scn_free_parts(out, m);
    return CFII_ENOMEM;
}

void sw_run_id(const sw_def *d, size_t k, char *buf, size_t size)
{
    int width = 4;
    for (size_t n = d->nruns ? d->nruns - 1 : 0; n >= 10000; n /= 10)
        width++;
    snprintf(buf, size, "r%0*zu", width, k);
}

int sw_in_shard(size_t k, int i, int n)
{
    return n <= 1 || (int)(k % (size_t)n) == i - 1;
}

/* The len digits at s as a number up to max; -1 when they are not (none,
 * or anything but a digit, or more than max). */
static long digits(const char *s, size_t len, long max)
{
    long v = 0;
    if (!len) return -1;
    for (size_t k = 0; k < len; k++) {
        if (s[k] < '0' || s[k] > '9') return -1;
        v = 10 * v + (s[k] - '0');
        if (v > max) return -1;
    }
    return v;
}

cfii_status sw_parse_shard(const char *arg, int *i, int *n, cfii_msg *msg)
{
    const char *slash = strchr(arg, '/');
    const long a = slash ? digits(arg, (size_t)(slash - arg), SW_MAX_SHARDS) : -1;
    const long b = slash ? digits(slash + 1, strlen(slash + 1), SW_MAX_SHARDS) : -1;
    if (a < 1 || b < 1 || a > b) {
        cfii_msgf(msg, "--shard %s: expected I/N with 1 <= I <= N <= %d", arg, SW_MAX_SHARDS);
        return CFII_EUSAGE;
    }
    *i = (int)a;
    *n = (int)b;
    return CFII_OK;
}
