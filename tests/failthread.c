/* failthread.c: an LD_PRELOAD shim for tests/nomem.sh. malloc and calloc
 * fail (ENOMEM) in every thread but the process's first, so that the CSV
 * writer's thread runs out of memory while the run's thread does not. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stddef.h>
#include <sys/syscall.h>
#include <unistd.h>

static int other_thread(void)
{
    return syscall(SYS_gettid) != getpid();
}

void *malloc(size_t n)
{
    static void *(*next)(size_t);
    if (!next) next = (void *(*)(size_t))dlsym(RTLD_NEXT, "malloc");
    if (other_thread()) {
        errno = ENOMEM;
        return NULL;
    }
    return next(n);
}

void *calloc(size_t n, size_t size)
{
    static void *(*next)(size_t, size_t);
    static char early[4096]; /* for dlsym's own calloc, before next is known */
    static int resolving;
    if (!next) {
        if (resolving) return early;
        resolving = 1;
        next = (void *(*)(size_t, size_t))dlsym(RTLD_NEXT, "calloc");
        resolving = 0;
    }
    if (other_thread()) {
        errno = ENOMEM;
        return NULL;
    }
    return next(n, size);
}
