#include "ht_proc.h"

#include "ht_log.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

volatile sig_atomic_t ht_stop_requested;

static void on_stop_signal(int s)
{
    (void)s;
    ht_stop_requested = 1;
}

void ht_install_stop_handler(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

int ht_parse_double(const char *s, double lo, double hi, double *out)
{
    if (!s || !*s)
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !(v >= lo && v <= hi))
        return -1;
    *out = v;
    return 0;
}

int ht_no_extra_args(int argc, char **argv, int first)
{
    if (first >= argc)
        return 0;
    HT_ERROR("unexpected argument '%s' (try --help)", argv[first]);
    return 2;
}

int ht_ready_file(const char *path)
{
    if (!path)
        return 0;
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        HT_WARN("--ready-file %s: %s", path, strerror(errno));
        return -1;
    }
    char b[32];
    int n = snprintf(b, sizeof b, "%ld\n", (long)getpid());
    ssize_t w = write(fd, b, (size_t)n);
    close(fd);
    if (w != n) {
        HT_WARN("--ready-file %s: short write", path);
        return -1;
    }
    return 0;
}
