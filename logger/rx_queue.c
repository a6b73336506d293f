/* rx_queue: the logger's receive thread and the queue to its writer (see rx_queue.h). */
#include "rx_queue.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_log.h"

/* The queue: one producer (the receive thread), one consumer (the writer),
 * a byte ring of records, head and tail counting bytes since the start
 * (index = count % cap). A record that does not fit before the end of the
 * ring starts at 0; the rest of the end is skipped (a WRAP header when there
 * is room for one, else the consumer knows from the size left). */
struct rec {
    uint32_t len;      /* payload bytes */
    uint16_t chan_len; /* without the NUL */
    uint16_t wrap;     /* 1: skip to the start of the ring */
    int64_t utime;
};
#define ALIGN8(n) (((n) + 7u) & ~(size_t)7u)

struct ht_rxq {
    struct ht_udpm_rx *rx;
    uint8_t *ring;
    size_t cap;
    _Atomic size_t head, tail;
    long batch_us;
    pthread_t thread;
    int started;
    atomic_int stop, done, failed;
    pthread_mutex_t mu; /* guards snap and the wake-up */
    pthread_cond_t cv;
    struct ht_rxq_stats snap; /* published after each read */
    /* the receive thread's own */
    int64_t received, queue_dropped;
    size_t peak;
};

static size_t rec_size(uint32_t chan_len, uint32_t len) { return ALIGN8(sizeof(struct rec) + chan_len + 1 + len); }

/* The receive thread's handler: one message into the ring, or counted as dropped. */
static void push(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    struct ht_rxq *q = user;
    q->received++;
    size_t clen = strlen(channel);
    size_t need = rec_size((uint32_t)clen, len);
    size_t head = atomic_load_explicit(&q->head, memory_order_relaxed);
    size_t tail = atomic_load_explicit(&q->tail, memory_order_acquire);
    size_t at = head % q->cap, to_end = q->cap - at;
    size_t skip = to_end < need ? to_end : 0; /* start over at 0 */
    if (need > q->cap / 2 || (head - tail) + skip + need > q->cap) {
        q->queue_dropped++;
        return;
    }
    if (skip) {
        if (to_end >= sizeof(struct rec)) {
            struct rec w = {.wrap = 1};
            memcpy(q->ring + at, &w, sizeof w);
        }
        at = 0;
    }
    struct rec r = {.len = len, .chan_len = (uint16_t)clen, .utime = recv_utime};
    uint8_t *p = q->ring + at;
    memcpy(p, &r, sizeof r);
    memcpy(p + sizeof r, channel, clen + 1);
    if (len)
        memcpy(p + sizeof r + clen + 1, data, len);
    head += skip + need;
    if (head - tail > q->peak)
        q->peak = head - tail;
    atomic_store_explicit(&q->head, head, memory_order_release);
}

static void publish_stats(struct ht_rxq *q)
{
    pthread_mutex_lock(&q->mu);
    ht_udpm_rx_stats(q->rx, &q->snap.rx);
    q->snap.received = q->received;
    q->snap.queue_dropped = q->queue_dropped;
    q->snap.queue_peak_bytes = q->peak;
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
}

static void *run(void *arg)
{
    struct ht_rxq *q = arg;
    struct pollfd p = {.fd = ht_udpm_rx_fd(q->rx), .events = POLLIN};
    while (!atomic_load(&q->stop)) {
        int r = poll(&p, 1, 100);
        if (r < 0 && errno != EINTR) {
            HT_ERROR("logger receive: poll: %s", strerror(errno));
            atomic_store(&q->failed, 1);
            break;
        }
        if (r <= 0)
            continue;
        if (ht_udpm_rx_drain(q->rx) < 0) {
            HT_ERROR("logger receive: %s", strerror(errno));
            atomic_store(&q->failed, 1);
            break;
        }
        publish_stats(q);
        /* let the next messages gather in the socket buffer (see rx_queue.h) */
        struct timespec ts = {q->batch_us / 1000000, (q->batch_us % 1000000) * 1000L};
        nanosleep(&ts, NULL);
    }
    /* what the socket holds at the stop request is still logged */
    int64_t before;
    int rounds = 0; /* bounded: a sender that never stops cannot hold the stop */
    do {
        before = q->received;
        if (ht_udpm_rx_drain(q->rx) < 0)
            break;
    } while (q->received != before && ++rounds < 64);
    publish_stats(q);
    atomic_store(&q->done, 1);
    pthread_mutex_lock(&q->mu);
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

ht_udpm_err ht_rxq_start(struct ht_rxq **out, const struct ht_rxq_cfg *cfg, char *msg, size_t msglen)
{
    if (!out || !cfg || !cfg->url || !cfg->channels)
        return HT_UDPM_ERR_ARG;
    *out = NULL;
    struct ht_rxq *q = calloc(1, sizeof *q);
    if (!q)
        return HT_UDPM_ERR_SOCKET;
    q->cap = ALIGN8(cfg->queue_bytes ? cfg->queue_bytes : (size_t)64 << 20);
    q->batch_us = cfg->batch_us > 0 ? cfg->batch_us : 1000;
    if (q->cap < 4096 || !(q->ring = malloc(q->cap))) {
        if (msg && msglen)
            snprintf(msg, msglen, "cannot allocate a %zu-byte queue", q->cap);
        free(q);
        return HT_UDPM_ERR_ARG;
    }
    const struct ht_udpm_rx_opts o = {.max_datagram = 65536, .reassemble = 1, .timestamps = 1,
                                      .default_recv_buf = HT_UDPM_PROCESS_RECV_BUF};
    ht_udpm_err e = ht_udpm_rx_open_opts(&q->rx, cfg->url, cfg->channels, &o, push, q, msg, msglen);
    if (e != HT_UDPM_OK) {
        free(q->ring);
        free(q);
        return e;
    }
    ht_udpm_rx_stats(q->rx, &q->snap.rx); /* the socket's set-up, before anything is read */
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->cv, NULL);
    /* the thread blocks every signal: SIGINT/SIGTERM reach the writer, whose waits they cut short */
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    int rc = pthread_create(&q->thread, NULL, run, q);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (rc != 0) {
        if (msg && msglen)
            snprintf(msg, msglen, "cannot start the receive thread");
        ht_rxq_free(q);
        return HT_UDPM_ERR_SOCKET;
    }
    q->started = 1;
    *out = q;
    return HT_UDPM_OK;
}

int ht_rxq_pop(struct ht_rxq *q, ht_rxq_fn fn, void *user, int timeout_ms)
{
    size_t tail = atomic_load_explicit(&q->tail, memory_order_relaxed);
    size_t head = atomic_load_explicit(&q->head, memory_order_acquire);
    if (head == tail && timeout_ms > 0 && !atomic_load(&q->done)) {
        struct timespec until;
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
        until.tv_sec += timeout_ms / 1000 + until.tv_nsec / 1000000000L;
        until.tv_nsec %= 1000000000L;
        pthread_mutex_lock(&q->mu);
        while (atomic_load_explicit(&q->head, memory_order_acquire) == tail && !atomic_load(&q->done))
            if (pthread_cond_timedwait(&q->cv, &q->mu, &until) == ETIMEDOUT)
                break;
        pthread_mutex_unlock(&q->mu);
        head = atomic_load_explicit(&q->head, memory_order_acquire);
    }
    int n = 0;
    while (tail != head) {
        size_t at = tail % q->cap, to_end = q->cap - at;
        struct rec r;
        if (to_end < sizeof r) {
            tail += to_end;
            continue;
        }
        memcpy(&r, q->ring + at, sizeof r);
        if (r.wrap) {
            tail += to_end;
            continue;
        }
        const uint8_t *p = q->ring + at + sizeof r;
        fn((const char *)p, p + r.chan_len + 1, r.len, r.utime, user);
        tail += rec_size(r.chan_len, r.len);
        n++;
        /* hand the space back as we go: the receive thread may be waiting for it */
        atomic_store_explicit(&q->tail, tail, memory_order_release);
    }
    atomic_store_explicit(&q->tail, tail, memory_order_release);
    return n;
}

void ht_rxq_stop(struct ht_rxq *q)
{
    if (q)
        atomic_store(&q->stop, 1);
}

int ht_rxq_finished(struct ht_rxq *q) { return q ? atomic_load(&q->done) : 1; }

int ht_rxq_failed(struct ht_rxq *q) { return q ? atomic_load(&q->failed) : 0; }

void ht_rxq_stats(struct ht_rxq *q, struct ht_rxq_stats *out)
{
    if (!q || !out)
        return;
    pthread_mutex_lock(&q->mu);
    *out = q->snap;
    pthread_mutex_unlock(&q->mu);
}

void ht_rxq_free(struct ht_rxq *q)
{
    if (!q)
        return;
    if (q->started) {
        ht_rxq_stop(q);
        pthread_join(q->thread, NULL);
    }
    ht_udpm_rx_close(q->rx);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->cv);
    free(q->ring);
    free(q);
}
