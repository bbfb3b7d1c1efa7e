/*
 * ofile.c: the one output path of cfii (ofile.h): where an output named by
 * the user goes (in place, through a link, or a temporary file of its own),
 * creating that file exclusively, making it durable and renaming it.
 */
#define _XOPEN_SOURCE 700 /* realpath, fsync */
#include "cfii/ofile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

struct of_file {
    FILE *f;
    int to_stdout, in_place, ended, complete;
    char *final;   /* the file the output ends as */
    char *partial; /* final + ".partial" (final itself in place) */
    char *tmp;     /* partial + "." + pid: the file written; NULL in place */
    char *now;     /* what of_name says after of_keep (partial), or NULL */
};

/* The file an output named path goes to: path itself or, for a symbolic
 * link, the file it names at the end of its chain (a link to a file yet to
 * be written: the name the last link holds, from that link's folder when
 * relative); NULL without memory, or with errno ELOOP for a loop. */
static char *output_target(const char *path, int in_place)
{
    struct stat lst;
    char *cur = cfii_strdup(path);
    for (int hops = 0; cur && !in_place && lstat(cur, &lst) == 0 && S_ISLNK(lst.st_mode); hops++) {
        char *target = realpath(cur, NULL), name[4096];
        if (target) {
            free(cur);
            return target;
        }
        ssize_t n = hops < 40 ? readlink(cur, name, sizeof name - 1) : -1;
        if (n <= 0) {
            free(cur);
            errno = ELOOP;
            return NULL;
        }
        name[n] = 0;
        const char *slash = strrchr(cur, '/');
        char *next;
        if (name[0] == '/' || !slash) {
            next = cfii_strdup(name);
        } else {
            cur[slash - cur] = 0;
            next = cfii_join(cur, "/", name);
        }
        free(cur);
        cur = next;
    }
    return cur;
}

char *of_target(const char *path)
{
    struct stat st;
    return output_target(path, stat(path, &st) == 0 && !S_ISREG(st.st_mode));
}

/* Makes the folder that holds path durable (its entries: a rename). */
static int sync_folder(const char *path)
{
    const char *slash = strrchr(path, '/');
    char *dir =
        slash ? strndup(path, slash == path ? 1 : (size_t)(slash - path)) : cfii_strdup(".");
    if (!dir) return -1;
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    free(dir);
    if (fd < 0) return -1;
    /* Some file systems cannot sync a folder (EINVAL): nothing more to do. */
    int rc = fsync(fd) && errno != EINVAL ? -1 : 0;
    close(fd);
    return rc;
}

static cfii_status open_failed(cfii_msg *msg, const char *name)
{
    if (errno == EINTR) {
        cfii_msgf(msg, "interrupted while opening %s", name);
        return CFII_EINTR;
    }
    cfii_msgf(msg, "cannot write %s: %s", name, strerror(errno));
    return CFII_EIO;
}

/* The file of this process's own, created exclusively; -1 with errno. */
static int open_own(const char *name)
{
    int fd = open(name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
    /* Left by a dead process of the same id, or planted: removed, not followed. */
    if (fd < 0 && errno == EEXIST && !unlink(name))
        fd = open(name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0666);
    return fd;
}

cfii_status of_open(const char *path, of_file **out, cfii_msg *msg)
{
    cfii_status rc = CFII_ENOMEM;
    of_file *o = calloc(1, sizeof *o);
    if (!o) goto fail;
    if (!strcmp(path, "-")) {
        o->to_stdout = o->in_place = 1;
        o->f = stdout;
        *out = o;
        return CFII_OK;
    }
    struct stat st;
    o->in_place = stat(path, &st) == 0 && !S_ISREG(st.st_mode);
    if (!(o->final = output_target(path, o->in_place))) {
        if (errno == ELOOP) {
            cfii_msgf(msg, "cannot write %s: a loop of symbolic links", path);
            rc = CFII_EIO;
        }
        goto fail;
    }
    if (!(o->partial = cfii_join(o->final, "", o->in_place ? "" : ".partial"))) goto fail;
    if (o->in_place) {
        if (!(o->f = fopen(o->partial, "w"))) {
            rc = open_failed(msg, o->partial);
            goto fail;
        }
    } else {
        char pid[32];
        snprintf(pid, sizeof pid, ".%ld", (long)getpid());
        if (!(o->tmp = cfii_join(o->partial, "", pid))) goto fail;
        int fd = open_own(o->tmp);
        if (fd < 0 || !(o->f = fdopen(fd, "w"))) {
            const int e = errno;
            if (fd >= 0) {
                close(fd);
                unlink(o->tmp);
            }
            errno = e;
            rc = open_failed(msg, o->final);
            goto fail;
        }
    }
    *out = o;
    return CFII_OK;
fail:
    if (rc == CFII_ENOMEM) cfii_msgf(msg, "out of memory");
    if (o) {
        free(o->final);
        free(o->partial);
        free(o->tmp);
        free(o);
    }
    return rc;
}

FILE *of_stream(const of_file *o)
{
    return o->f;
}

const char *of_name(const of_file *o)
{
    if (o->to_stdout) return "standard output";
    if (o->complete) return o->final;
    if (o->now) return o->now;
    return o->tmp ? o->tmp : o->partial;
}

int of_complete(const of_file *o)
{
    return o && o->complete;
}

int of_to_stdout(const of_file *o)
{
    return o && o->to_stdout;
}

/* Flushes, syncs and closes the stream (standard output: flushes); -1 with errno. */
static int finish_stream(of_file *o)
{
    FILE *f = o->f;
    o->f = NULL;
    if (o->to_stdout) return fflush(f) ? -1 : 0;
    int bad = fflush(f) != 0;
    int e = errno;
    /* A device or FIFO need not (and often cannot) be synced. */
    if (!bad && !o->in_place && fsync(fileno(f))) bad = 1, e = errno;
    if (fclose(f) && !bad) bad = 1, e = errno;
    errno = e;
    return bad ? -1 : 0;
}

/* Ends the output under name (final or partial). */
static cfii_status end_as(of_file *o, const char *name, cfii_msg *msg)
{
    o->ended = 1;
    if (finish_stream(o)) {
        cfii_msgf(msg, "cannot write %s: %s", of_name(o), strerror(errno));
        if (o->tmp) unlink(o->tmp);
        return CFII_EIO;
    }
    if (o->in_place) return CFII_OK;
    if (rename(o->tmp, name)) {
        cfii_msgf(msg, "cannot rename %s to %s: %s", o->tmp, name, strerror(errno));
        unlink(o->tmp);
        return CFII_EIO;
    }
    if (sync_folder(name)) {
        cfii_msgf(msg, "cannot make %s durable: %s", name, strerror(errno));
        return CFII_EIO;
    }
    return CFII_OK;
}

cfii_status of_commit(of_file *o, cfii_msg *msg)
{
    cfii_status rc = end_as(o, o->final, msg);
    o->complete = rc == CFII_OK;
    return rc;
}

cfii_status of_keep(of_file *o, cfii_msg *msg)
{
    cfii_status rc = end_as(o, o->partial, msg);
    if (!rc && !o->in_place) o->now = o->partial;
    return rc;
}

void of_discard(of_file *o)
{
    if (!o || o->ended) return;
    o->ended = 1;
    if (o->to_stdout) {
        fflush(o->f);
    } else if (o->f) {
        fclose(o->f);
        if (o->tmp) unlink(o->tmp);
    }
    o->f = NULL;
}

void of_free(of_file *o)
{
    if (!o) return;
    of_discard(o);
    free(o->final);
    free(o->partial);
    free(o->tmp);
    free(o);
}

cfii_status of_write_text(const char *path, const char *text, cfii_msg *msg)
{
    of_file *o = NULL;
    cfii_status rc = of_open(path, &o, msg);
    if (rc) return rc;
    const size_t n = strlen(text);
    if (fputs(text, o->f) < 0 || ((!n || text[n - 1] != '\n') && fputc('\n', o->f) == EOF)) {
        cfii_msgf(msg, "cannot write %s: %s", of_name(o), strerror(errno));
        of_free(o);
        return CFII_EIO;
    }
    rc = of_commit(o, msg);
    of_free(o);
    return rc;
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

int of_same_file(const char *a, const char *b)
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

int of_meet(const char *a, const char *b)
{
    char *ta = of_target(a), *tb = of_target(b);
    char *pa = ta ? cfii_join(ta, "", ".partial") : NULL,
         *pb = tb ? cfii_join(tb, "", ".partial") : NULL;
    const int meet = !ta || !tb || !pa || !pb || of_same_file(ta, tb) || of_same_file(pa, tb) ||
                     of_same_file(ta, pb);
    free(ta);
    free(tb);
    free(pa);
    free(pb);
    return meet;
}

int of_is_stdout(const char *path)
{
    struct stat sp, so;
    if (stat(path, &sp) || fstat(1, &so) || sp.st_dev != so.st_dev || sp.st_ino != so.st_ino)
        return 0;
    /* /dev/null takes any number of writers. */
    return !(S_ISCHR(sp.st_mode) && major(sp.st_rdev) == 1 && minor(sp.st_rdev) == 3);
}
