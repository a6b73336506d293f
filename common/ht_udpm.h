/* ht_udpm: LCM's UDP-multicast transport with batched system calls, for the
 * processes that carry every sample (the filter: 16 sensors x 1 kHz in, as
 * many estimates out).
 *
 * Wire-compatible with liblcm's udpm provider (LCM's "UDP Multicast
 * Protocol"): a short message is one datagram
 *     "LC02" (u32 BE) | sequence number (u32 BE) | channel, NUL-terminated | payload
 * and a long one is fragmented ("LC03" header). liblcm, lcm-spy, lcm-logger
 * and ht-logger see these messages like any other; this module receives the
 * same datagrams from the same group and port.
 *
 * Why: liblcm 1.3-1.5 hands every datagram from a receive thread to the
 * caller through a pipe (select + recvmsg + write + select + read per
 * message). Here one recvmmsg() reads every queued datagram and one
 * sendmmsg() sends every queued estimate, in the caller's thread.
 *
 * Limits (counted, never silent): by default the receiver takes datagrams up
 * to 4 KiB (an ht_imu_t is ~100 bytes; larger ones are counted as truncated)
 * and does not reassemble LC03 fragments (counted) - what the filter needs.
 * With struct ht_udpm_rx_opts it takes any datagram (liblcm on Linux sends up
 * to 65,499 bytes as one LC02 datagram), reassembles LC03 messages up to
 * HT_UDPM_MAX_MESSAGE bytes, and reports the kernel's receive time stamp
 * (SO_TIMESTAMP, as liblcm's recv_utime) and the datagrams the kernel dropped
 * for a full socket buffer (SO_RXQ_OVFL) - what a logger needs.
 * The transmitter sends a message only if its datagram stays below 1400
 * bytes (one Ethernet frame); it refuses larger ones with HT_UDPM_ERR_SIZE,
 * for the caller to publish with liblcm.
 *
 * The parsing and encoding functions are pure (no I/O) and fuzzed. */
#ifndef HT_UDPM_H
#define HT_UDPM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    HT_UDPM_OK = 0,
    HT_UDPM_ERR_ARG,      /* NULL or out-of-range argument */
    HT_UDPM_ERR_URL,      /* not a udpm:// URL this module understands */
    HT_UDPM_ERR_SOCKET,   /* socket set-up failed (errno kept in the message) */
    HT_UDPM_ERR_SIZE,     /* message too large for one short datagram */
    HT_UDPM_ERR_IO,       /* recvmmsg/sendmmsg failed */
} ht_udpm_err;

const char *ht_udpm_strerror(ht_udpm_err e);

/* LCM's limits (lcm.h, lcm_udpm.c). */
#define HT_UDPM_MAX_CHANNEL 63
#define HT_UDPM_SHORT_MAX 1400 /* the transmitter's datagrams stay below this */
#define HT_UDPM_MAGIC_SHORT 0x4c433032u
#define HT_UDPM_MAGIC_LONG 0x4c433033u
#define HT_UDPM_MAX_MESSAGE (64u << 20) /* reassembled messages up to 64 MiB (liblcm: 256 MiB) */

/* ---- pure: URL ---- */
struct ht_udpm_url {
    uint8_t group[4]; /* IPv4 multicast group */
    uint16_t port;
    int ttl;              /* 0 = this host only */
    int recv_buf_size;    /* SO_RCVBUF request, bytes; 0 = the system default */
};
/* Parses "udpm://A.B.C.D:PORT?ttl=N&recv_buf_size=N" (LCM's defaults for what
 * is left out: 239.255.76.67:7667, ttl 0). HT_UDPM_ERR_URL with a reason in
 * msg for anything else (other providers, bad numbers, unknown options). */
ht_udpm_err ht_udpm_parse_url(const char *url, struct ht_udpm_url *out, char *msg, size_t msglen);

/* 1 (and why, in msg) if url asks for a larger receive buffer than the kernel
 * granted (ht_udpm_rx_stats.recv_buf_bytes), else 0. */
int ht_udpm_buf_short(const char *url, int granted_bytes, char *msg, size_t msglen);

/* ---- pure: datagrams ---- */
typedef enum {
    HT_UDPM_DGRAM_SHORT = 0, /* a complete message: channel and payload set */
    HT_UDPM_DGRAM_FRAGMENT,  /* an LC03 fragment (not reassembled here) */
    HT_UDPM_DGRAM_BAD,       /* not LCM, truncated, or a bad channel name */
} ht_udpm_dgram_kind;

struct ht_udpm_msg {
    const char *channel; /* points into the datagram (NUL-terminated there) */
    const uint8_t *payload;
    uint32_t payload_len;
    uint32_t seqno;
};
ht_udpm_dgram_kind ht_udpm_parse_dgram(const uint8_t *buf, size_t len, struct ht_udpm_msg *out);

/* An LC03 fragment: "LC03" | message seqno | message payload size |
 * fragment offset (u32 BE each) | fragment number | fragments in the message
 * (u16 BE each) | data; fragment 0's data starts with the channel,
 * NUL-terminated. */
struct ht_udpm_frag {
    uint32_t seqno, msg_size, offset;
    uint16_t no, count;
    const char *channel; /* fragment 0 only, else NULL */
    const uint8_t *data; /* this fragment's part of the payload, at offset */
    uint32_t data_len;
};
/* HT_UDPM_DGRAM_FRAGMENT with out set, or HT_UDPM_DGRAM_BAD (not LC03, a bad
 * channel, a part outside the message, more than HT_UDPM_MAX_MESSAGE bytes). */
ht_udpm_dgram_kind ht_udpm_parse_fragment(const uint8_t *buf, size_t len, struct ht_udpm_frag *out);

/* Reassembly of fragmented messages, one in progress per sender (as liblcm:
 * a new message from a sender abandons its unfinished one). Fragments may
 * come in any order; duplicates are ignored. Memory stays below max_bytes
 * (the least recently used unfinished message is abandoned for a new one). */
struct ht_udpm_reasm;
struct ht_udpm_reasm_stats {
    int64_t completed; /* messages put together */
    int64_t abandoned; /* unfinished messages given up (a newer one from the sender, or memory) */
    int64_t rejected;  /* fragments that contradict their message, or do not fit in memory */
    int64_t duplicates;
};
struct ht_udpm_reasm *ht_udpm_reasm_new(size_t max_bytes);
/* Returns 1 when f completes a message (out set, valid until the next call),
 * 0 while it is unfinished, -1 if f was rejected. sender: any key unique per
 * sending socket (address and port). */
int ht_udpm_reasm_add(struct ht_udpm_reasm *r, uint64_t sender, const struct ht_udpm_frag *f, struct ht_udpm_msg *out);
void ht_udpm_reasm_stats(const struct ht_udpm_reasm *r, struct ht_udpm_reasm_stats *out);
void ht_udpm_reasm_free(struct ht_udpm_reasm *r);

/* Encodes an LC02 datagram into out (capacity cap). Returns its length, or
 * -1 if the channel is empty or too long, or the datagram would not be
 * below HT_UDPM_SHORT_MAX or not fit in cap. */
int ht_udpm_encode_short(uint8_t *out, size_t cap, uint32_t seqno, const char *channel, const void *payload,
                         size_t payload_len);

/* A classic BPF program (for SO_ATTACH_FILTER on a UDP socket) that keeps
 * the LC02 datagrams whose channel starts with prefix, and every datagram
 * that is not LC02 or too short to tell (user space counts those). Returns
 * its length, or -1 (prefix empty or too long, or cap too small:
 * 4 + 2 * strlen(prefix) + 2 instructions suffice). */
struct sock_filter;
int ht_udpm_prefix_filter(const char *prefix, struct sock_filter *prog, int cap);

/* ---- I/O: receiver ---- */
struct ht_udpm_rx;
/* Called once per complete message on a subscribed channel. data is valid
 * during the call only. recv_utime: the kernel's receive time (us since the
 * epoch, of the last fragment) with opts.timestamps, else 0. */
typedef void (*ht_udpm_handler)(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime,
                                void *user);

/* The receive buffer the filter and the logger ask for when the URL names none: seconds of samples at
 * the glove's rates (~4,000 datagrams), so that a process kept off the CPU by a loaded machine loses
 * nothing (the system's 208 KiB overflowed under a loaded suite). */
#define HT_UDPM_PROCESS_RECV_BUF (4 << 20)

struct ht_udpm_rx_opts {
    uint32_t max_datagram; /* receive slot, bytes: 4096 (default) .. 65536 */
    int reassemble;        /* put LC03 fragments together (else counted as fragments) */
    int timestamps;        /* SO_TIMESTAMP for recv_utime, and SO_RXQ_OVFL for kernel_dropped */
    int count_drops;       /* SO_RXQ_OVFL for kernel_dropped, without the time stamps (ht-hand) */
    int default_recv_buf;  /* SO_RCVBUF request, bytes, when the URL has no recv_buf_size (0: the system
                            * default); the kernel caps it at net.core.rmem_max without a warning */
};

struct ht_udpm_rx_stats {
    int64_t datagrams;    /* read from the socket */
    int64_t messages;     /* delivered to the handler */
    int64_t other;        /* complete messages on channels not subscribed */
    int64_t fragments;    /* LC03 fragments received (reassembled only with opts.reassemble) */
    int64_t bad;          /* not LCM, or a malformed header */
    int64_t truncated;    /* datagrams over the receive slot, cut by the kernel */
    int64_t reads;        /* recvmmsg calls that returned data */
    int64_t kernel_dropped; /* datagrams the kernel dropped for a full socket buffer (opts.timestamps or
                             * opts.count_drops; as of the last datagram read) */
    int64_t foreign;      /* ttl=0: datagrams from another host (a source address not of this host), dropped */
    int64_t discarded;    /* read and thrown away unprocessed (ht_udpm_rx_discard) */
    struct ht_udpm_reasm_stats reasm; /* opts.reassemble */
    int kernel_filter;    /* 1: the kernel drops the other channels (SO_ATTACH_FILTER took) */
    int drops_counted;    /* 1: kernel_dropped is counted (opts.timestamps or opts.count_drops) */
    int recv_buf_bytes;   /* the socket buffer the kernel granted (SO_RCVBUF, read back; it caps a
                           * request at net.core.rmem_max and counts bookkeeping in it) */
};

/* Joins the URL's group and port. With ttl=0 ("this host only") only datagrams sent from this host are
 * taken: those whose source address is not one of this host's (another
 * machine of the network sending to the group) are dropped and counted as
 * foreign. (Joining on lo alone would not do: the local copy of a ttl=0
 * datagram sent through the multicast route's interface arrives on that
 * interface; and a datagram from outside with a forged local source address
 * is dropped by the kernel as a martian, rp_filter or not.) channel_regex is matched against the whole
 * channel name (POSIX extended, anchored like LCM's subscriptions). A pattern
 * of the form LITERAL.* is matched by prefix, and the kernel drops the other
 * channels before they reach the socket (then "other" stays 0; stats say
 * whether the kernel took the filter) - except with opts.timestamps or
 * opts.count_drops, where the kernel's drop count must mean lost datagrams only. */
ht_udpm_err ht_udpm_rx_open(struct ht_udpm_rx **out, const char *url, const char *channel_regex,
                            ht_udpm_handler handler, void *user, char *msg, size_t msglen);
/* The same with options (NULL: the defaults above). */
ht_udpm_err ht_udpm_rx_open_opts(struct ht_udpm_rx **out, const char *url, const char *channel_regex,
                                 const struct ht_udpm_rx_opts *opts, ht_udpm_handler handler, void *user, char *msg,
                                 size_t msglen);
/* The socket, for poll(). */
int ht_udpm_rx_fd(const struct ht_udpm_rx *rx);
/* Reads the datagrams queued now (non-blocking; at most 1024 per call, so
 * that a flood cannot hold the caller) and dispatches them.
 * Returns the number delivered (>= 0) or -1 (HT_UDPM_ERR_IO; errno set). */
int ht_udpm_rx_drain(struct ht_udpm_rx *rx);
void ht_udpm_rx_stats(const struct ht_udpm_rx *rx, struct ht_udpm_rx_stats *out);
/* Reads every datagram queued now without looking at it (a process stopping with a backlog: what it
 * will not process is counted, in stats.discarded, instead of vanishing with the socket). Returns how
 * many. */
int64_t ht_udpm_rx_discard(struct ht_udpm_rx *rx);
void ht_udpm_rx_close(struct ht_udpm_rx *rx);

/* ---- I/O: transmitter ---- */
struct ht_udpm_tx;
struct ht_udpm_tx_stats {
    int64_t sent;       /* datagrams the kernel accepted */
    int64_t failed;     /* datagrams sendmmsg refused (counted, dropped) */
    int64_t writes;     /* sendmmsg calls */
    int64_t gso_writes; /* messages of datagrams of one size the kernel cut up (UDP_SEGMENT) */
    int gso_refused;    /* 1: the kernel refused UDP_SEGMENT once; one datagram per message since */
};
ht_udpm_err ht_udpm_tx_open(struct ht_udpm_tx **out, const char *url, char *msg, size_t msglen);
/* Queues one message (copied); sends the queue first when it is full. */
ht_udpm_err ht_udpm_tx_queue(struct ht_udpm_tx *tx, const char *channel, const void *payload, size_t len);
/* Sends everything queued, in one sendmmsg() where the kernel allows; the
 * datagrams of one size as one segmented send (UDP_SEGMENT) where it can. */
ht_udpm_err ht_udpm_tx_flush(struct ht_udpm_tx *tx);
void ht_udpm_tx_stats(const struct ht_udpm_tx *tx, struct ht_udpm_tx_stats *out);
/* The socket, for options of the caller's (the tests make the kernel refuse UDP_SEGMENT with SO_NO_CHECK). */
int ht_udpm_tx_fd(const struct ht_udpm_tx *tx);
void ht_udpm_tx_close(struct ht_udpm_tx *tx); /* flushes first */

#ifdef __cplusplus
}
#endif
#endif
