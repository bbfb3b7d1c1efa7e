/*
 * error.h: the one status enum of cfii, its string table and exit codes, the
 * message buffer that carries a human-readable explanation of a failure, and
 * the few string and clock helpers every module shares.
 */
#ifndef CFII_ERROR_H
#define CFII_ERROR_H

#include <stdio.h>
#include <stddef.h>

/* The value of each status is the process exit code the CLI returns for it. */
typedef enum cfii_status {
    CFII_OK = 0,        /* success */
    CFII_EBOUND = 1,    /* run complete, but an `expect` bound failed */
    CFII_EUSAGE = 2,    /* bad command line */
    CFII_ESCENARIO = 3, /* invalid scenario (YAML, keys, values, expressions) */
    CFII_ESOLVER = 4,   /* the integrator failed; partial results kept */
    CFII_EIO = 5,       /* a file could not be read or written */
    CFII_ENOMEM = 6,    /* out of memory */
    CFII_EINTR = 7,     /* interrupted by SIGINT or SIGTERM (the CLI exits 128 + signal) */
    CFII_NSTATUS
} cfii_status;

/* Short name of a status ("ok", "invalid scenario", ...). */
const char *cfii_status_str(cfii_status st);

/* A failure explanation. Functions that fail write one line into it. */
typedef struct cfii_msg {
    char text[2048];
} cfii_msg;

/* printf-style: sets the message (no-op when m is NULL). */
void cfii_msgf(cfii_msg *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Prepends a printf-style prefix to the message already there. */
void cfii_msg_prefix(cfii_msg *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* A growable list of warning lines (owned strings). */
typedef struct cfii_warnings {
    char **items;
    size_t n, cap;
} cfii_warnings;

cfii_status cfii_warn(cfii_warnings *w, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void cfii_warnings_clear(cfii_warnings *w);

/* strdup that reports failure as NULL (C11 has no strdup). */
char *cfii_strdup(const char *s);

/* a + sep + b as a new string, or NULL. */
char *cfii_join(const char *a, const char *sep, const char *b);

/* The length (1 to 4) of the UTF-8 sequence that starts at s (not at its
 * NUL), or 0 where none does: a stray or missing continuation byte, an
 * overlong form, a surrogate or a code point past U+10FFFF (RFC 3629). */
size_t cfii_utf8_len(const char *s);

/* The first byte of s that starts no UTF-8 sequence, or NULL: s is UTF-8. */
const char *cfii_utf8_bad(const char *s);

/* Seconds of a monotonic clock. */
double cfii_now(void);

#endif
