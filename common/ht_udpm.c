/* ht_udpm, the I/O part: batched LCM udpm receiver and transmitter (see ht_udpm.h). */
/* _GNU_SOURCE (recvmmsg, sendmmsg) comes from the build. */
#include "ht_udpm.h"

#include <arpa/inet.h>
#include <errno.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <regex.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define BATCH 64          /* datagrams per recvmmsg / sendmmsg */
#define MAX_ROUNDS 16     /* recvmmsg calls per drain: a flood cannot keep the caller in here */
#define RX_SLOT 4096      /* per datagram; larger ones are cut by the kernel and counted as truncated */

/* ---------------------------------------------------------------- receiver */

struct ht_udpm_rx {
    int fd;
    regex_t re;
    char prefix[HT_UDPM_MAX_CHANNEL + 1]; /* the pattern is PREFIX.* with a literal PREFIX: no regex per datagram */
    size_t prefix_len;
    int is_prefix;
    ht_udpm_handler handler;
    void *user;
    struct ht_udpm_rx_stats st;
    struct mmsghdr mm[BATCH];
    struct iovec iov[BATCH];
    uint8_t *bufs; /* BATCH x RX_SLOT */
};

static ht_udpm_err sock_fail(int fd, const char *what, char *msg, size_t msglen)
{
    if (msg && msglen)
        snprintf(msg, msglen, "%s: %s", what, strerror(errno));
    if (fd >= 0)
        close(fd);
    return HT_UDPM_ERR_SOCKET;
}

ht_udpm_err ht_udpm_rx_open(struct ht_udpm_rx **out, const char *url, const char *channel_regex,
                            ht_udpm_handler handler, void *user, char *msg, size_t msglen)
{
    if (!out || !url || !channel_regex || !handler)
        return HT_UDPM_ERR_ARG;
    *out = NULL;
    struct ht_udpm_url u;
    ht_udpm_err e = ht_udpm_parse_url(url, &u, msg, msglen);
    if (e != HT_UDPM_OK)
        return e;
    char anchored[256];
    if (snprintf(anchored, sizeof anchored, "^(%s)$", channel_regex) >= (int)sizeof anchored)
        return HT_UDPM_ERR_ARG;
    struct ht_udpm_rx *rx = calloc(1, sizeof *rx);
    if (!rx || !(rx->bufs = malloc((size_t)BATCH * RX_SLOT))) {
        free(rx);
        if (msg && msglen)
            snprintf(msg, msglen, "out of memory");
        return HT_UDPM_ERR_SOCKET;
    }
    if (regcomp(&rx->re, anchored, REG_EXTENDED | REG_NOSUB) != 0) {
        free(rx->bufs);
        free(rx);
        if (msg && msglen)
            snprintf(msg, msglen, "bad channel pattern '%s'", channel_regex);
        return HT_UDPM_ERR_ARG;
    }
    /* The socket set-up of liblcm's udpm receiver: any address, the group's
     * port, shared with the other LCM processes of this host, joined to the group. */
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    int one = 1;
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons(u.port), .sin_addr.s_addr = htonl(INADDR_ANY)};
    struct ip_mreq mr;
    memcpy(&mr.imr_multiaddr, u.group, 4);
    mr.imr_interface.s_addr = htonl(INADDR_ANY);
    if (fd < 0)
        e = sock_fail(fd, "socket", msg, msglen);
    else if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0)
        e = sock_fail(fd, "SO_REUSEADDR", msg, msglen);
    else if (u.recv_buf_size > 0 &&
             setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &u.recv_buf_size, sizeof u.recv_buf_size) != 0)
        e = sock_fail(fd, "SO_RCVBUF", msg, msglen);
    else if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0)
        e = sock_fail(fd, "bind", msg, msglen);
    else if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr) != 0)
        e = sock_fail(fd, "joining the multicast group (is there a multicast route? "
                          "ip route add 224.0.0.0/4 dev lo)", msg, msglen);
    size_t plen = strlen(channel_regex);
    if (plen >= 2 && plen - 2 <= HT_UDPM_MAX_CHANNEL && strcmp(channel_regex + plen - 2, ".*") == 0 &&
        strcspn(channel_regex, ".[]()*+?{}|^$\\") == plen - 2) {
        rx->is_prefix = 1;
        rx->prefix_len = plen - 2;
        memcpy(rx->prefix, channel_regex, rx->prefix_len);
        /* and the kernel drops the other channels (e.g. our own estimates) before they are queued */
        struct sock_filter prog[4 + 2 * HT_UDPM_MAX_CHANNEL + 2];
        int n = ht_udpm_prefix_filter(rx->prefix, prog, (int)(sizeof prog / sizeof prog[0]));
        struct sock_fprog fp = {.len = (unsigned short)n, .filter = prog};
        /* not fatal: without it the other channels are dropped here instead (counted as other) */
        rx->st.kernel_filter =
            e == HT_UDPM_OK && n > 0 && setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fp, sizeof fp) == 0;
    }
    if (e != HT_UDPM_OK) {
        regfree(&rx->re);
        free(rx->bufs);
        free(rx);
        return e;
    }
    rx->fd = fd;
    rx->handler = handler;
    rx->user = user;
    for (int i = 0; i < BATCH; i++) {
        rx->iov[i].iov_base = rx->bufs + (size_t)i * RX_SLOT;
        rx->iov[i].iov_len = RX_SLOT;
        rx->mm[i].msg_hdr.msg_iov = &rx->iov[i];
        rx->mm[i].msg_hdr.msg_iovlen = 1;
    }
    *out = rx;
    return HT_UDPM_OK;
}

int ht_udpm_rx_fd(const struct ht_udpm_rx *rx) { return rx ? rx->fd : -1; }

int ht_udpm_rx_drain(struct ht_udpm_rx *rx)
{
    if (!rx)
        return -1;
    int delivered = 0;
    for (int round = 0; round < MAX_ROUNDS; round++) {
        int k = recvmmsg(rx->fd, rx->mm, BATCH, MSG_DONTWAIT, NULL);
        if (k < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK)
                return delivered;
            if (errno == EINTR)
                continue;
            return -1;
        }
        if (k == 0)
            return delivered;
        rx->st.reads++;
        for (int i = 0; i < k; i++) {
            uint8_t *b = rx->iov[i].iov_base;
            size_t len = rx->mm[i].msg_len;
            rx->st.datagrams++;
            const int cut = (rx->mm[i].msg_hdr.msg_flags & MSG_TRUNC) != 0;
            struct ht_udpm_msg m;
            ht_udpm_dgram_kind kind = ht_udpm_parse_dgram(b, len, &m);
            if (cut && kind != HT_UDPM_DGRAM_FRAGMENT) { /* a fragment is counted as one either way */
                rx->st.truncated++;
                continue;
            }
            switch (kind) {
            case HT_UDPM_DGRAM_SHORT:
                if (rx->is_prefix ? strncmp(m.channel, rx->prefix, rx->prefix_len) == 0
                                  : regexec(&rx->re, m.channel, 0, NULL, 0) == 0) {
                    rx->st.messages++;
                    delivered++;
                    rx->handler(m.channel, m.payload, m.payload_len, rx->user);
                } else {
                    rx->st.other++;
                }
                break;
            case HT_UDPM_DGRAM_FRAGMENT: rx->st.fragments++; break;
            default: rx->st.bad++; break;
            }
        }
        if (k < BATCH)
            return delivered;
    }
    return delivered; /* more may be queued: the caller polls again (and sees its stop flag) */
}

void ht_udpm_rx_stats(const struct ht_udpm_rx *rx, struct ht_udpm_rx_stats *out)
{
    if (rx && out)
        *out = rx->st;
}

void ht_udpm_rx_close(struct ht_udpm_rx *rx)
{
    if (!rx)
        return;
    close(rx->fd);
    regfree(&rx->re);
    free(rx->bufs);
    free(rx);
}

/* ---------------------------------------------------------------- transmitter */

struct ht_udpm_tx {
    int fd;
    struct sockaddr_in dest;
    uint32_t seqno;
    int n; /* queued */
    struct ht_udpm_tx_stats st;
    struct mmsghdr mm[BATCH];
    struct iovec iov[BATCH];
    uint8_t buf[BATCH][HT_UDPM_SHORT_MAX];
};

ht_udpm_err ht_udpm_tx_open(struct ht_udpm_tx **out, const char *url, char *msg, size_t msglen)
{
    if (!out || !url)
        return HT_UDPM_ERR_ARG;
    *out = NULL;
    struct ht_udpm_url u;
    ht_udpm_err e = ht_udpm_parse_url(url, &u, msg, msglen);
    if (e != HT_UDPM_OK)
        return e;
    struct ht_udpm_tx *tx = calloc(1, sizeof *tx);
    if (!tx) {
        if (msg && msglen)
            snprintf(msg, msglen, "out of memory");
        return HT_UDPM_ERR_SOCKET;
    }
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    unsigned char ttl = (unsigned char)u.ttl, loop = 1;
    if (fd < 0)
        e = sock_fail(fd, "socket", msg, msglen);
    else if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl) != 0)
        e = sock_fail(fd, "IP_MULTICAST_TTL", msg, msglen);
    else if (setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop) != 0)
        e = sock_fail(fd, "IP_MULTICAST_LOOP", msg, msglen);
    tx->dest.sin_family = AF_INET;
    tx->dest.sin_port = htons(u.port);
    memcpy(&tx->dest.sin_addr, u.group, 4);
    /* connected: the route is looked up once, not per datagram */
    if (e == HT_UDPM_OK && connect(fd, (struct sockaddr *)&tx->dest, sizeof tx->dest) != 0)
        e = sock_fail(fd, "connecting to the multicast group (is there a multicast route? "
                          "ip route add 224.0.0.0/4 dev lo)", msg, msglen);
    if (e != HT_UDPM_OK) {
        free(tx);
        return e;
    }
    tx->fd = fd;
    for (int i = 0; i < BATCH; i++) {
        tx->iov[i].iov_base = tx->buf[i];
        tx->mm[i].msg_hdr.msg_iov = &tx->iov[i];
        tx->mm[i].msg_hdr.msg_iovlen = 1;
    }
    *out = tx;
    return HT_UDPM_OK;
}

ht_udpm_err ht_udpm_tx_flush(struct ht_udpm_tx *tx)
{
    if (!tx)
        return HT_UDPM_ERR_ARG;
    ht_udpm_err e = HT_UDPM_OK;
    int done = 0;
    while (done < tx->n) {
        int k = sendmmsg(tx->fd, tx->mm + done, (unsigned)(tx->n - done), 0);
        tx->st.writes++;
        if (k < 0) {
            if (errno == EINTR)
                continue;
            /* the first datagram was refused (e.g. ENOBUFS): count it, go on with the rest */
            tx->st.failed++;
            done++;
            e = HT_UDPM_ERR_IO;
            continue;
        }
        tx->st.sent += k;
        done += k;
    }
    tx->n = 0;
    return e;
}

ht_udpm_err ht_udpm_tx_queue(struct ht_udpm_tx *tx, const char *channel, const void *payload, size_t len)
{
    if (!tx || !channel)
        return HT_UDPM_ERR_ARG;
    ht_udpm_err e = HT_UDPM_OK;
    if (tx->n == BATCH)
        e = ht_udpm_tx_flush(tx);
    int total = ht_udpm_encode_short(tx->buf[tx->n], sizeof tx->buf[tx->n], tx->seqno, channel, payload, len);
    if (total < 0)
        return HT_UDPM_ERR_SIZE;
    tx->seqno++;
    tx->iov[tx->n].iov_len = (size_t)total;
    tx->n++;
    return e;
}

void ht_udpm_tx_stats(const struct ht_udpm_tx *tx, struct ht_udpm_tx_stats *out)
{
    if (tx && out)
        *out = tx->st;
}

void ht_udpm_tx_close(struct ht_udpm_tx *tx)
{
    if (!tx)
        return;
    ht_udpm_tx_flush(tx);
    close(tx->fd);
    free(tx);
}
