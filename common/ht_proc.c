#include "ht_proc.h"

#include "ht_log.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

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
