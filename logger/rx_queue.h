/* rx_queue: ht-logger's receive thread. It reads the LCM udpm group in
 * batches (common/ht_udpm: recvmmsg, the kernel's receive time stamps, LC03
 * reassembly, any datagram size) and queues every message for the writer
 * thread, so that the socket is still read while the writer waits for the
 * disk.
 *
 * Why a batch period: every process waiting on a socket of the group is
 * woken for each datagram, and the sender pays for the wake-up in its own
 * system call. A logger that reads every batch_us instead of waiting on the
 * socket costs the filter and the drivers nothing per message; its time
 * stamps are the kernel's, taken when each datagram arrived, as liblcm's.
 *
 * Loss is counted, never silent: a full queue drops the new message
 * (queue_dropped), a full socket buffer is reported by the kernel
 * (rx.kernel_dropped). */
#ifndef HT_RX_QUEUE_H
#define HT_RX_QUEUE_H

#include <stddef.h>
#include <stdint.h>

#include "ht_udpm.h"

#ifdef __cplusplus
extern "C" {
#endif

struct ht_rxq_cfg {
    const char *url;      /* udpm:// */
    const char *channels; /* POSIX extended regular expression, anchored */
    size_t queue_bytes;   /* the queue between the threads; default 64 MiB */
    long batch_us;        /* the read period when messages keep coming; default 1000 */
};

struct ht_rxq_stats {
    int64_t received;      /* messages read from the socket (queued + queue_dropped) */
    int64_t queue_dropped; /* messages dropped because the queue was full */
    size_t queue_peak_bytes;
    struct ht_udpm_rx_stats rx; /* rx.kernel_dropped: datagrams the kernel dropped for a full socket buffer */
};

struct ht_rxq;
/* Opens the socket (errors in msg) and starts the thread. */
ht_udpm_err ht_rxq_start(struct ht_rxq **out, const struct ht_rxq_cfg *cfg, char *msg, size_t msglen);
/* Hands the queued messages, in arrival order, to fn in the caller's thread
 * (data valid during the call); waits up to timeout_ms for one if the queue
 * is empty. Returns how many. */
typedef void (*ht_rxq_fn)(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user);
int ht_rxq_pop(struct ht_rxq *q, ht_rxq_fn fn, void *user, int timeout_ms);
/* Asks the thread to stop: it reads what the socket holds, then ends
 * (ht_rxq_finished); keep popping until then, and once more after. */
void ht_rxq_stop(struct ht_rxq *q);
int ht_rxq_finished(struct ht_rxq *q);
/* 1 if the thread ended on a socket error (already logged). */
int ht_rxq_failed(struct ht_rxq *q);
void ht_rxq_stats(struct ht_rxq *q, struct ht_rxq_stats *out);
void ht_rxq_free(struct ht_rxq *q); /* stops the thread and waits for it */

#ifdef __cplusplus
}
#endif
#endif
