/* ht_udpm, the I/O part: batched LCM udpm receiver and transmitter (see ht_udpm.h). */
/* _GNU_SOURCE (recvmmsg, sendmmsg) comes from the build. */
#include "ht_udpm.h"

#include <arpa/inet.h>
#include <errno.h>
#include <ifaddrs.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <netinet/udp.h>
#include <regex.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#define BATCH 64          /* datagrams per recvmmsg / sendmmsg */
#define MAX_ROUNDS 16     /* recvmmsg calls per drain: a flood cannot keep the caller in here */
#define RX_SLOT 4096      /* per datagram by default; larger ones are cut by the kernel and counted as truncated */
#define RX_SLOT_MAX 65536 /* any UDP datagram */
#define RX_CTRL 64        /* per datagram: SCM_TIMESTAMP (16) + SO_RXQ_OVFL (4), with cmsg headers */
#define LOCAL_MAX 64       /* this host's IPv4 addresses we keep (ttl=0) */
#define REASM_BYTES ((size_t)HT_UDPM_MAX_MESSAGE * 2)

/* ---------------------------------------------------------------- receiver */

struct ht_udpm_rx {
    int fd;
    regex_t re;
    char prefix[HT_UDPM_MAX_CHANNEL + 1]; /* the pattern is PREFIX.* with a literal PREFIX: no regex per datagram */
    size_t prefix_len;
    int is_prefix;
    ht_udpm_handler handler;
    void *user;
    struct ht_udpm_rx_opts opts;
    struct ht_udpm_reasm *reasm; /* opts.reassemble */
    struct ht_udpm_rx_stats st;
    struct mmsghdr mm[BATCH];
    struct iovec iov[BATCH];
    struct sockaddr_in from[BATCH];
    uint8_t *bufs; /* BATCH x opts.max_datagram */
    uint8_t *ctrl; /* BATCH x RX_CTRL (opts.timestamps) */
    int local_only;  /* ttl=0: datagrams from other hosts are dropped */
    uint32_t local[LOCAL_MAX]; /* this host's IPv4 addresses (network order) */
    int n_local;
    struct timespec local_read; /* when local[] was read (re-read at most once a second, on a miss) */
};

/* This host's IPv4 addresses, into rx->local. */
static void read_local_addrs(struct ht_udpm_rx *rx)
{
    clock_gettime(CLOCK_MONOTONIC, &rx->local_read);
    struct ifaddrs *ifs = NULL;
    if (getifaddrs(&ifs) != 0)
        return; /* keep what we had */
    rx->n_local = 0;
    for (struct ifaddrs *i = ifs; i && rx->n_local < LOCAL_MAX; i = i->ifa_next)
        if (i->ifa_addr && i->ifa_addr->sa_family == AF_INET)
            rx->local[rx->n_local++] = ((struct sockaddr_in *)i->ifa_addr)->sin_addr.s_addr;
    freeifaddrs(ifs);
}

/* 1 if a datagram from src came from this host: 127/8; 0.0.0.0 (the source of a datagram sent through
 * a multicast route on lo, which has no address of link scope; the kernel drops a zero source from
 * outside for groups beyond 224.0.0.x); else this host's addresses, re-read (at most once a second)
 * when src is not among them - an address added since. */
static int from_this_host(struct ht_udpm_rx *rx, uint32_t src)
{
    if (src == 0 || (ntohl(src) >> 24) == 127)
        return 1;
    for (int k = 0; k < rx->n_local; k++)
        if (rx->local[k] == src)
            return 1;
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec - rx->local_read.tv_sec < 1)
        return 0;
    read_local_addrs(rx);
    for (int k = 0; k < rx->n_local; k++)
        if (rx->local[k] == src)
            return 1;
    return 0;
}

static ht_udpm_err sock_fail(int fd, const char *what, char *msg, size_t msglen)
{
    if (msg && msglen)
        snprintf(msg, msglen, "%s: %s", what, strerror(errno));
    if (fd >= 0)
        close(fd);
    return HT_UDPM_ERR_SOCKET;
}

static void rx_free(struct ht_udpm_rx *rx)
{
    ht_udpm_reasm_free(rx->reasm);
    free(rx->bufs);
    free(rx->ctrl);
    free(rx);
}

ht_udpm_err ht_udpm_rx_open(struct ht_udpm_rx **out, const char *url, const char *channel_regex,
                            ht_udpm_handler handler, void *user, char *msg, size_t msglen)
{
    return ht_udpm_rx_open_opts(out, url, channel_regex, NULL, handler, user, msg, msglen);
}

ht_udpm_err ht_udpm_rx_open_opts(struct ht_udpm_rx **out, const char *url, const char *channel_regex,
                                 const struct ht_udpm_rx_opts *opts, ht_udpm_handler handler, void *user, char *msg,
                                 size_t msglen)
{
    if (!out || !url || !channel_regex || !handler)
        return HT_UDPM_ERR_ARG;
    *out = NULL;
    struct ht_udpm_rx_opts o = {.max_datagram = RX_SLOT};
    if (opts) {
        o = *opts;
        if (o.max_datagram == 0)
            o.max_datagram = RX_SLOT;
        if (o.max_datagram < RX_SLOT || o.max_datagram > RX_SLOT_MAX) {
            if (msg && msglen)
                snprintf(msg, msglen, "max_datagram %u is not in %d..%d bytes", o.max_datagram, RX_SLOT, RX_SLOT_MAX);
            return HT_UDPM_ERR_ARG;
        }
    }
    struct ht_udpm_url u;
    ht_udpm_err e = ht_udpm_parse_url(url, &u, msg, msglen);
    if (e != HT_UDPM_OK)
        return e;
    char anchored[256];
    if (snprintf(anchored, sizeof anchored, "^(%s)$", channel_regex) >= (int)sizeof anchored)
        return HT_UDPM_ERR_ARG;
    struct ht_udpm_rx *rx = calloc(1, sizeof *rx);
    if (!rx || !(rx->bufs = malloc((size_t)BATCH * o.max_datagram)) ||
        ((o.timestamps || o.count_drops) && !(rx->ctrl = calloc(BATCH, RX_CTRL))) ||
        (o.reassemble && !(rx->reasm = ht_udpm_reasm_new(REASM_BYTES)))) {
        if (rx)
            rx_free(rx);
        if (msg && msglen)
            snprintf(msg, msglen, "out of memory");
        return HT_UDPM_ERR_SOCKET;
    }
    rx->opts = o;
    if (regcomp(&rx->re, anchored, REG_EXTENDED | REG_NOSUB) != 0) {
        rx_free(rx);
        if (msg && msglen)
            snprintf(msg, msglen, "bad channel pattern '%s' (POSIX extended regular expression)", channel_regex);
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
    else if ((u.recv_buf_size > 0 || o.default_recv_buf > 0) &&
             setsockopt(fd, SOL_SOCKET, SO_RCVBUF, u.recv_buf_size > 0 ? &u.recv_buf_size : &o.default_recv_buf,
                        sizeof u.recv_buf_size) != 0)
        e = sock_fail(fd, "SO_RCVBUF", msg, msglen);
    else if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0)
        e = sock_fail(fd, "bind", msg, msglen);
    else if (setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr) != 0)
        e = sock_fail(fd, "joining the multicast group (is there a multicast route? "
                          "ip route add 224.0.0.0/4 dev lo)", msg, msglen);
    else if (o.timestamps && setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one) != 0)
        e = sock_fail(fd, "SO_TIMESTAMP", msg, msglen);
    else if ((o.timestamps || o.count_drops) && setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0)
        e = sock_fail(fd, "SO_RXQ_OVFL", msg, msglen);
    size_t plen = strlen(channel_regex);
    if (plen >= 2 && plen - 2 <= HT_UDPM_MAX_CHANNEL && strcmp(channel_regex + plen - 2, ".*") == 0 &&
        strcspn(channel_regex, ".[]()*+?{}|^$\\") == plen - 2) {
        rx->is_prefix = 1;
        rx->prefix_len = plen - 2;
        memcpy(rx->prefix, channel_regex, rx->prefix_len);
        /* and the kernel drops the other channels (e.g. our own estimates) before they are queued;
         * not with SO_RXQ_OVFL, whose count would then include them (sk_drops) */
        struct sock_filter prog[4 + 2 * HT_UDPM_MAX_CHANNEL + 2];
        int n = o.timestamps || o.count_drops ? -1 : ht_udpm_prefix_filter(rx->prefix, prog, (int)(sizeof prog / sizeof prog[0]));
        struct sock_fprog fp = {.len = (unsigned short)(n > 0 ? n : 0), .filter = prog};
        /* not fatal: without it the other channels are dropped here instead (counted as other) */
        rx->st.kernel_filter =
            e == HT_UDPM_OK && n > 0 && setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fp, sizeof fp) == 0;
    }
    if (e != HT_UDPM_OK) {
        regfree(&rx->re);
        rx_free(rx);
        return e;
    }
    socklen_t sl = sizeof rx->st.recv_buf_bytes;
    if (getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rx->st.recv_buf_bytes, &sl) != 0)
        rx->st.recv_buf_bytes = -1;
    rx->fd = fd;
    rx->st.drops_counted = o.timestamps || o.count_drops;
    rx->local_only = u.ttl == 0;
    if (rx->local_only)
        read_local_addrs(rx);
    rx->handler = handler;
    rx->user = user;
    for (int i = 0; i < BATCH; i++) {
        rx->iov[i].iov_base = rx->bufs + (size_t)i * o.max_datagram;
        rx->iov[i].iov_len = o.max_datagram;
        rx->mm[i].msg_hdr.msg_iov = &rx->iov[i];
        rx->mm[i].msg_hdr.msg_iovlen = 1;
        if (o.reassemble || rx->local_only) /* fragments are put together per sender; ttl=0 checks it */
            rx->mm[i].msg_hdr.msg_name = &rx->from[i];
        if (rx->ctrl)
            rx->mm[i].msg_hdr.msg_control = rx->ctrl + (size_t)i * RX_CTRL;
    }
    *out = rx;
    return HT_UDPM_OK;
}

/* The kernel's receive time and drop counter from one datagram's control messages. */
static int64_t read_cmsgs(struct ht_udpm_rx *rx, struct msghdr *h)
{
    int64_t t = 0;
    for (struct cmsghdr *c = CMSG_FIRSTHDR(h); c; c = CMSG_NXTHDR(h, c)) {
        if (c->cmsg_level != SOL_SOCKET)
            continue;
        if (c->cmsg_type == SCM_TIMESTAMP && c->cmsg_len >= CMSG_LEN(sizeof(struct timeval))) {
            struct timeval tv;
            memcpy(&tv, CMSG_DATA(c), sizeof tv);
            t = (int64_t)tv.tv_sec * 1000000 + tv.tv_usec;
        } else if (c->cmsg_type == SO_RXQ_OVFL && c->cmsg_len >= CMSG_LEN(sizeof(uint32_t))) {
            uint32_t drops;
            memcpy(&drops, CMSG_DATA(c), sizeof drops);
            rx->st.kernel_dropped = drops; /* the socket's running count */
        }
    }
    return t;
}

static void deliver(struct ht_udpm_rx *rx, const struct ht_udpm_msg *m, int64_t t, int *delivered)
{
    if (rx->is_prefix ? strncmp(m->channel, rx->prefix, rx->prefix_len) == 0
                      : regexec(&rx->re, m->channel, 0, NULL, 0) == 0) {
        rx->st.messages++;
        (*delivered)++;
        rx->handler(m->channel, m->payload, m->payload_len, t, rx->user);
    } else {
        rx->st.other++;
    }
}

static void on_fragment(struct ht_udpm_rx *rx, int i, const uint8_t *b, size_t len, int64_t t, int *delivered)
{
    rx->st.fragments++;
    if (!rx->reasm)
        return;
    struct ht_udpm_frag f;
    struct ht_udpm_msg m;
    if (ht_udpm_parse_fragment(b, len, &f) != HT_UDPM_DGRAM_FRAGMENT) {
        rx->st.bad++;
        return;
    }
    uint64_t sender = (uint64_t)rx->from[i].sin_addr.s_addr << 16 | rx->from[i].sin_port;
    if (ht_udpm_reasm_add(rx->reasm, sender, &f, &m) == 1)
        deliver(rx, &m, t, delivered);
    ht_udpm_reasm_stats(rx->reasm, &rx->st.reasm);
}

int ht_udpm_rx_fd(const struct ht_udpm_rx *rx) { return rx ? rx->fd : -1; }

/* One non-blocking recvmmsg into the slots (the kernel shortens msg_controllen and msg_namelen: reset
 * first). */
static int rx_recv(struct ht_udpm_rx *rx)
{
    for (int i = 0; (rx->ctrl || rx->reasm || rx->local_only) && i < BATCH; i++) {
        rx->mm[i].msg_hdr.msg_controllen = rx->ctrl ? RX_CTRL : 0;
        rx->mm[i].msg_hdr.msg_namelen = rx->reasm || rx->local_only ? sizeof rx->from[i] : 0;
    }
    return recvmmsg(rx->fd, rx->mm, BATCH, MSG_DONTWAIT, NULL);
}

int ht_udpm_rx_drain(struct ht_udpm_rx *rx)
{
    if (!rx)
        return -1;
    int delivered = 0;
    for (int round = 0; round < MAX_ROUNDS; round++) {
        int k = rx_recv(rx);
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
            const int64_t t = rx->ctrl ? read_cmsgs(rx, &rx->mm[i].msg_hdr) : 0;
            if (rx->local_only && !from_this_host(rx, rx->from[i].sin_addr.s_addr)) {
                rx->st.foreign++; /* ttl=0: another host sending to the group */
                continue;
            }
            struct ht_udpm_msg m;
            ht_udpm_dgram_kind kind = ht_udpm_parse_dgram(b, len, &m);
            if (cut) { /* without the reassembler a fragment is counted as one either way */
                if (kind == HT_UDPM_DGRAM_FRAGMENT && !rx->reasm)
                    rx->st.fragments++;
                else
                    rx->st.truncated++;
                continue;
            }
            switch (kind) {
            case HT_UDPM_DGRAM_SHORT: deliver(rx, &m, t, &delivered); break;
            case HT_UDPM_DGRAM_FRAGMENT: on_fragment(rx, i, b, len, t, &delivered); break;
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

int64_t ht_udpm_rx_discard(struct ht_udpm_rx *rx)
{
    if (!rx)
        return 0;
    int64_t n = 0;
    for (;;) {
        int k = rx_recv(rx);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            break;
        n += k;
    }
    rx->st.discarded += n;
    return n;
}

void ht_udpm_rx_close(struct ht_udpm_rx *rx)
{
    if (!rx)
        return;
    close(rx->fd);
    regfree(&rx->re);
    rx_free(rx);
}

/* ---------------------------------------------------------------- transmitter */

/* Generic segmentation offload (UDP_SEGMENT, Linux 4.18): datagrams of one
 * size go to the kernel as one buffer that it cuts into those datagrams - one
 * route lookup, one skb through the IP stack and the loopback device instead
 * of one per datagram; each receiving socket gets the datagrams one by one,
 * as if sent separately. The estimates of one batch have few sizes (they
 * differ by the sensor's name), so a batch is a few such sends. */
#define GSO_MAX_SEGS 64 /* UDP_MAX_SEGMENTS is 64 on older kernels, 128 on newer */

struct ht_udpm_tx {
    int fd;
    struct sockaddr_in dest;
    uint32_t seqno;
    int n; /* queued */
    int gso; /* 1 until the kernel refuses UDP_SEGMENT */
    struct ht_udpm_tx_stats st;
    struct mmsghdr mm[BATCH];
    struct iovec iov[BATCH];
    uint8_t buf[BATCH][HT_UDPM_SHORT_MAX];
    /* the same datagrams grouped by size for UDP_SEGMENT */
    struct mmsghdr gm[BATCH];
    struct iovec giov[BATCH];
    int gsegs[BATCH]; /* datagrams per group */
    union {
        char b[CMSG_SPACE(sizeof(uint16_t))];
        struct cmsghdr align;
    } gctl[BATCH];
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
    tx->gso = 1;
    for (int i = 0; i < BATCH; i++) {
        tx->iov[i].iov_base = tx->buf[i];
        tx->mm[i].msg_hdr.msg_iov = &tx->iov[i];
        tx->mm[i].msg_hdr.msg_iovlen = 1;
    }
    *out = tx;
    return HT_UDPM_OK;
}

/* Sends n messages of hdrs, segs[i] datagrams in message i (NULL: one each),
 * in as few sendmmsg calls as the kernel allows. A refused message is counted
 * and skipped, except a segmented one refused for the segmentation itself:
 * then *gso_refused is set and the rest is left to the caller (returns the
 * index where it stopped). */
static int send_all(struct ht_udpm_tx *tx, struct mmsghdr *hdrs, const int *segs, int n, ht_udpm_err *e,
                    int *gso_refused)
{
    int done = 0;
    while (done < n) {
        int k = sendmmsg(tx->fd, hdrs + done, (unsigned)(n - done), 0);
        tx->st.writes++;
        if (k < 0) {
            if (errno == EINTR)
                continue;
            const int seg = segs ? segs[done] : 1;
            if (seg > 1 && (errno == EIO || errno == EINVAL || errno == ENOPROTOOPT || errno == EOPNOTSUPP)) {
                *gso_refused = 1; /* e.g. a device without checksum offload: EIO */
                return done;
            }
            /* refused (e.g. ENOBUFS): count it, go on with the rest */
            tx->st.failed += seg;
            done++;
            *e = HT_UDPM_ERR_IO;
            continue;
        }
        for (int i = 0; i < k; i++) {
            const int seg = segs ? segs[done + i] : 1;
            tx->st.sent += seg;
            tx->st.gso_writes += seg > 1; /* a group of one is an ordinary send */
        }
        done += k;
    }
    return done;
}

/* Groups the queued datagrams by size (stable: a channel's messages keep
 * their order) into tx->gm; returns the number of groups. */
static int group_by_size(struct ht_udpm_tx *tx)
{
    int ng = 0, taken[BATCH] = {0}, gi = 0;
    for (int i = 0; i < tx->n; i++) {
        if (taken[i])
            continue;
        const size_t len = tx->iov[i].iov_len;
        struct iovec *first = &tx->giov[gi];
        int segs = 0;
        for (int j = i; j < tx->n && segs < GSO_MAX_SEGS && (size_t)(segs + 1) * len <= 65000; j++) {
            if (taken[j] || tx->iov[j].iov_len != len)
                continue;
            taken[j] = 1;
            tx->giov[gi++] = tx->iov[j];
            segs++;
        }
        struct msghdr *h = &tx->gm[ng].msg_hdr;
        memset(h, 0, sizeof *h);
        h->msg_iov = first;
        h->msg_iovlen = (size_t)segs;
        if (segs > 1) {
            h->msg_control = tx->gctl[ng].b;
            h->msg_controllen = sizeof tx->gctl[ng].b;
            struct cmsghdr *c = CMSG_FIRSTHDR(h);
            c->cmsg_level = SOL_UDP;
            c->cmsg_type = UDP_SEGMENT;
            c->cmsg_len = CMSG_LEN(sizeof(uint16_t));
            const uint16_t gso_size = (uint16_t)len;
            memcpy(CMSG_DATA(c), &gso_size, sizeof gso_size);
        }
        tx->gsegs[ng++] = segs;
    }
    return ng;
}

ht_udpm_err ht_udpm_tx_flush(struct ht_udpm_tx *tx)
{
    if (!tx)
        return HT_UDPM_ERR_ARG;
    ht_udpm_err e = HT_UDPM_OK;
    int ng;
    if (tx->gso && tx->n > 1 && (ng = group_by_size(tx)) < tx->n) {
        int refused = 0;
        int done = send_all(tx, tx->gm, tx->gsegs, ng, &e, &refused);
        if (!refused) {
            tx->n = 0;
            return e;
        }
        tx->gso = 0; /* from now on one datagram per message; the groups not sent go that way */
        tx->st.gso_refused = 1;
        int first = 0;
        for (int g = 0; g < done; g++)
            first += tx->gsegs[g];
        /* the unsent datagrams, in group order, as single messages (the queue's own mm/iov stay as
         * they are: the next batch is queued into them) */
        for (int i = first; i < tx->n; i++) {
            struct msghdr *h = &tx->gm[i - first].msg_hdr;
            memset(h, 0, sizeof *h);
            h->msg_iov = &tx->giov[i];
            h->msg_iovlen = 1;
        }
        send_all(tx, tx->gm, NULL, tx->n - first, &e, &refused);
        tx->n = 0;
        return e;
    }
    int refused = 0;
    send_all(tx, tx->mm, NULL, tx->n, &e, &refused);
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

int ht_udpm_tx_fd(const struct ht_udpm_tx *tx) { return tx ? tx->fd : -1; }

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
