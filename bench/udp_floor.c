/* udp_floor: the least a process can do with the filter's traffic. It joins
 * the LCM group, reads datagrams in batches (recvmmsg, the same batch period
 * as ht-filter's --batch-us) and sends one 150-byte datagram back per datagram
 * read (sendmmsg, another port), nothing else: no decoding, no filter. Its CPU
 * use is the kernel's share that any LCM process moving these messages pays;
 * bench/filter_cpu.sh reports ht-filter against it.
 * usage: udp_floor URL OUT_PORT BATCH_US   (runs until SIGTERM) */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_args.h"
#include "ht_udpm.h"

static volatile sig_atomic_t g_stop;
static void on_term(int sig) { (void)sig; g_stop = 1; }

static void on_dgram(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    (void)channel;
    (void)data;
    (void)len;
    (void)recv_utime;
    static const uint8_t reply[150];
    ht_udpm_tx_queue(user, "FLOOR", reply, sizeof reply);
}

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "URL OUT_PORT BATCH_US   (runs until SIGTERM)");
    if (argc != 4) {
        fprintf(stderr, "usage: %s URL OUT_PORT BATCH_US\n", argv[0]);
        return 2;
    }
    char out_url[160], msg[256];
    snprintf(out_url, sizeof out_url, "udpm://239.255.76.67:%s?ttl=0", argv[2]);
    long batch_us = atol(argv[3]);
    struct ht_udpm_tx *tx;
    struct ht_udpm_rx *rx;
    if (ht_udpm_tx_open(&tx, out_url, msg, sizeof msg) != HT_UDPM_OK ||
        ht_udpm_rx_open(&rx, argv[1], ".*", on_dgram, tx, msg, sizeof msg) != HT_UDPM_OK) {
        fprintf(stderr, "udp_floor: %s\n", msg);
        return 1;
    }
    signal(SIGTERM, on_term);
    signal(SIGINT, on_term);
    struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
    while (!g_stop) {
        if (poll(&p, 1, 200) > 0) {
            ht_udpm_rx_drain(rx);
            ht_udpm_tx_flush(tx);
            struct timespec ts = {0, batch_us * 1000L};
            if (batch_us > 0)
                nanosleep(&ts, NULL);
        }
    }
    struct ht_udpm_rx_stats s;
    ht_udpm_rx_stats(rx, &s);
    fprintf(stderr, "udp_floor: %lld datagrams in %lld reads\n", (long long)s.datagrams, (long long)s.reads);
    ht_udpm_rx_close(rx);
    ht_udpm_tx_close(tx);
    return 0;
}
