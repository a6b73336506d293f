/* "udpm_rx_probe URL SECONDS READYFILE": receives every channel with the batched
 * transport (ht_udpm) for SECONDS, creating READYFILE once joined, then prints
 * one JSON line: messages per channel prefix (LOCAL, FOREIGN) and the stats. */
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_args.h"
#include "ht_udpm.h"

static long g_local, g_foreign, g_other;

static void on_msg(const char *ch, const uint8_t *d, uint32_t len, int64_t t, void *u)
{
    (void)d, (void)len, (void)t, (void)u;
    if (strncmp(ch, "LOCAL", 5) == 0)
        g_local++;
    else if (strncmp(ch, "FOREIGN", 7) == 0)
        g_foreign++;
    else
        g_other++;
}

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "URL SECONDS READYFILE");
    if (argc != 4) {
        fprintf(stderr, "usage: %s URL SECONDS READYFILE\n", argv[0]);
        return 2;
    }
    char msg[256];
    struct ht_udpm_rx *rx;
    ht_udpm_err e = ht_udpm_rx_open(&rx, argv[1], ".*", on_msg, NULL, msg, sizeof msg);
    if (e != HT_UDPM_OK) {
        fprintf(stderr, "udpm_rx_probe: %s: %s\n", ht_udpm_strerror(e), msg);
        return 1;
    }
    FILE *f = fopen(argv[3], "w");
    if (f)
        fclose(f);
    struct timespec t0, t;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    const double secs = atof(argv[2]);
    do {
        struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
        if (poll(&p, 1, 50) > 0 && ht_udpm_rx_drain(rx) < 0) {
            perror("udpm_rx_probe: recvmmsg");
            return 1;
        }
        clock_gettime(CLOCK_MONOTONIC, &t);
    } while ((double)(t.tv_sec - t0.tv_sec) + (double)(t.tv_nsec - t0.tv_nsec) * 1e-9 < secs);
    struct ht_udpm_rx_stats s;
    ht_udpm_rx_stats(rx, &s);
    printf("{\"local\": %ld, \"foreign_delivered\": %ld, \"other\": %ld, \"datagrams\": %lld, \"foreign_dropped\": %lld, "
           "\"bad\": %lld}\n", g_local, g_foreign, g_other, (long long)s.datagrams, (long long)s.foreign, (long long)s.bad);
    ht_udpm_rx_close(rx);
    return 0;
}
