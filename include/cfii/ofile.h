/*
 * ofile.h: the one way cfii writes a file. Every output (a run's CSV and
 * summary JSON, `cfii check --json`, a sweep's definition, rows and
 * summary, a merge's summary) is opened with of_open and ended with
 * of_commit, of_keep or of_discard:
 *
 *  - "-" is standard output;
 *  - a device (/dev/null) or FIFO is written in place, never renamed over;
 *  - a symbolic link is written through: its target gets the output, the
 *    link stays;
 *  - anything else is written to a file of this process's own,
 *    FINAL.partial.PID, created exclusively (a link or file already at that
 *    name is removed, never followed), made durable (fsync) and only then
 *    renamed to FINAL, whose folder is made durable too. So a file under its
 *    final name is complete, also after a crash of the machine, and a
 *    process killed on the way leaves at most FINAL.partial.PID.
 */
#ifndef CFII_OFILE_H
#define CFII_OFILE_H

#include <stdio.h>

#include "cfii/error.h"

typedef struct of_file of_file;

/* Opens the output named path. CFII_EINTR when a signal interrupted the
 * wait (a FIFO nobody reads yet), CFII_EIO with the name otherwise. */
cfii_status of_open(const char *path, of_file **out, cfii_msg *msg);

/* The stream to write to. */
FILE *of_stream(const of_file *o);

/* The name the output has now: the final one once committed, else the file
 * being written (FINAL.partial.PID, or FINAL.partial after of_keep), or
 * "standard output". */
const char *of_name(const of_file *o);

/* Whether the output is complete under its final name (or was written in
 * place or to standard output without an error). */
int of_complete(const of_file *o);

/* Whether the output is standard output. */
int of_to_stdout(const of_file *o);

/* Ends a complete output: flushes, makes it durable, gives it its final
 * name and makes that durable. On failure (CFII_EIO, the name and reason in
 * msg) the temporary file is removed. */
cfii_status of_commit(of_file *o, cfii_msg *msg);

/* Ends an output that stopped short: the same, but to FINAL.partial (a link
 * there is replaced, not followed). In place or on standard output: flushed. */
cfii_status of_keep(of_file *o, cfii_msg *msg);

/* Ends an output that is not to be kept: the temporary file is removed. */
void of_discard(of_file *o);

/* Discards an output not yet ended, and frees it. NULL is accepted. */
void of_free(of_file *o);

/* Writes text (and a newline unless it ends in one) to path as one output:
 * of_open, then of_commit. */
cfii_status of_write_text(const char *path, const char *text, cfii_msg *msg);

/* The file an output named path would be written to (a link's target at
 * the end of its chain, or path itself), as a new string; NULL without
 * memory or for a loop of links. For checks that two names meet. */
char *of_target(const char *path);

/* Whether outputs named a and b would meet: the same file at the end of
 * their links, or one at the other's NAME.partial (1 also when either
 * cannot be told: a loop of links, no memory). */
int of_meet(const char *a, const char *b);

/* Whether path names the file standard output is (not /dev/null, which
 * takes any number of writers). */
int of_is_stdout(const char *path);

/* Whether the paths a and b name the same file: the same device and inode
 * when both exist (never for a character device such as /dev/null, which
 * takes any number of writers), else the same folder and name. */
int of_same_file(const char *a, const char *b);

#endif
