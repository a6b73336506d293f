/* stall_shim: LD_PRELOAD for the logger tests. A disk that stops: while the
 * file named by $HT_STALL_FILE exists, every pwrite(2) of the process waits
 * (the writer thread blocks as on a stalled disk; the receive thread runs on). */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <stdlib.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

ssize_t pwrite(int fd, const void *buf, size_t n, off_t off)
{
    static ssize_t (*real)(int, const void *, size_t, off_t);
    if (!real)
        real = (ssize_t (*)(int, const void *, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
    const char *f = getenv("HT_STALL_FILE");
    while (f && access(f, F_OK) == 0) {
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    return real(fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void *buf, size_t n, off_t off)
{
    return pwrite(fd, buf, n, off);
}
