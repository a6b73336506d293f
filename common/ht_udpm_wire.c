/* ht_udpm, the pure part: URLs, LCM datagrams, the kernel channel filter.
 * No I/O (fuzzed: tests/fuzz/fuzz_udpm.c). */
#include <arpa/inet.h>
#include <errno.h>
#include <linux/filter.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_udpm.h"

const char *ht_udpm_strerror(ht_udpm_err e)
{
    switch (e) {
    case HT_UDPM_OK: return "ok";
    case HT_UDPM_ERR_ARG: return "bad argument";
    case HT_UDPM_ERR_URL: return "unsupported URL";
    case HT_UDPM_ERR_SOCKET: return "socket set-up failed";
    case HT_UDPM_ERR_SIZE: return "message too large for one datagram";
    case HT_UDPM_ERR_IO: return "socket I/O failed";
    }
    return "unknown error";
}

/* ---------------------------------------------------------------- URL */

static int parse_int(const char *s, size_t n, long lo, long hi, long *out)
{
    char buf[32];
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, s, n);
    buf[n] = '\0';
    char *end;
    errno = 0;
    long v = strtol(buf, &end, 10);
    if (*end || errno || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

ht_udpm_err ht_udpm_parse_url(const char *url, struct ht_udpm_url *out, char *msg, size_t msglen)
{
#define FAIL(...)                                                                                                     \
    do {                                                                                                              \
        if (msg && msglen)                                                                                            \
            snprintf(msg, msglen, __VA_ARGS__);                                                                       \
        return HT_UDPM_ERR_URL;                                                                                       \
    } while (0)
    if (!url || !out)
        return HT_UDPM_ERR_ARG;
    static const uint8_t def_group[4] = {239, 255, 76, 67};
    memcpy(out->group, def_group, 4);
    out->port = 7667;
    out->ttl = 0;
    out->recv_buf_size = 0;
    if (strncmp(url, "udpm://", 7) != 0)
        FAIL("'%s' is not a udpm:// URL", url);
    const char *p = url + 7;
    const char *q = strchr(p, '?');
    size_t hostlen = q ? (size_t)(q - p) : strlen(p);
    if (hostlen > 0) {
        char host[64];
        if (hostlen >= sizeof host)
            FAIL("address too long in '%s'", url);
        memcpy(host, p, hostlen);
        host[hostlen] = '\0';
        char *colon = strchr(host, ':');
        if (colon) {
            long port;
            *colon = '\0';
            if (parse_int(colon + 1, strlen(colon + 1), 1, 65535, &port) != 0)
                FAIL("bad port '%s' in '%s'", colon + 1, url);
            out->port = (uint16_t)port;
        }
        if (*host) {
            struct in_addr a;
            if (inet_pton(AF_INET, host, &a) != 1)
                FAIL("bad IPv4 address '%s' in '%s'", host, url);
            memcpy(out->group, &a, 4);
            if ((out->group[0] & 0xF0) != 0xE0)
                FAIL("'%s' is not a multicast address (224.0.0.0/4) in '%s'", host, url);
        }
    }
    for (const char *opt = q ? q + 1 : NULL; opt && *opt;) {
        const char *amp = strchr(opt, '&');
        size_t n = amp ? (size_t)(amp - opt) : strlen(opt);
        const char *eq = memchr(opt, '=', n);
        if (!eq)
            FAIL("option without a value in '%s'", url);
        size_t klen = (size_t)(eq - opt), vlen = n - klen - 1;
        long v;
        if (klen == 3 && strncmp(opt, "ttl", 3) == 0) {
            if (parse_int(eq + 1, vlen, 0, 255, &v) != 0)
                FAIL("ttl must be 0..255 in '%s'", url);
            out->ttl = (int)v;
        } else if (klen == 13 && strncmp(opt, "recv_buf_size", 13) == 0) {
            if (parse_int(eq + 1, vlen, 0, 1L << 30, &v) != 0)
                FAIL("recv_buf_size must be 0..2^30 bytes in '%s'", url);
            out->recv_buf_size = (int)v;
        } else {
            FAIL("unknown option '%.*s' in '%s' (known: ttl, recv_buf_size)", (int)klen, opt, url);
        }
        opt = amp ? amp + 1 : NULL;
    }
    return HT_UDPM_OK;
#undef FAIL
}

int ht_udpm_buf_short(const char *url, int granted_bytes, char *msg, size_t msglen)
{
    struct ht_udpm_url u;
    if (!url || ht_udpm_parse_url(url, &u, NULL, 0) != HT_UDPM_OK || u.recv_buf_size <= 0 ||
        granted_bytes >= u.recv_buf_size)
        return 0;
    if (msg && msglen)
        snprintf(msg, msglen,
                 "the socket receive buffer is %d bytes, the URL asks for %d: the kernel caps it at "
                 "net.core.rmem_max (sysctl -w net.core.rmem_max=%d)",
                 granted_bytes, u.recv_buf_size, u.recv_buf_size);
    return 1;
}

/* ---------------------------------------------------------------- datagrams */

static uint32_t get_be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static void put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

ht_udpm_dgram_kind ht_udpm_parse_dgram(const uint8_t *buf, size_t len, struct ht_udpm_msg *out)
{
    if (!buf || !out || len < 8)
        return HT_UDPM_DGRAM_BAD;
    uint32_t magic = get_be32(buf);
    if (magic == HT_UDPM_MAGIC_LONG)
        return len >= 20 ? HT_UDPM_DGRAM_FRAGMENT : HT_UDPM_DGRAM_BAD;
    if (magic != HT_UDPM_MAGIC_SHORT)
        return HT_UDPM_DGRAM_BAD;
    const uint8_t *ch = buf + 8;
    size_t room = len - 8;
    const uint8_t *nul = memchr(ch, '\0', room < HT_UDPM_MAX_CHANNEL + 1 ? room : HT_UDPM_MAX_CHANNEL + 1);
    if (!nul || nul == ch)
        return HT_UDPM_DGRAM_BAD; /* unterminated, longer than LCM allows, or empty */
    out->seqno = get_be32(buf + 4);
    out->channel = (const char *)ch;
    out->payload = nul + 1;
    out->payload_len = (uint32_t)(len - (size_t)(nul + 1 - buf));
    return HT_UDPM_DGRAM_SHORT;
}

static uint16_t get_be16(const uint8_t *p) { return (uint16_t)(p[0] << 8 | p[1]); }

ht_udpm_dgram_kind ht_udpm_parse_fragment(const uint8_t *buf, size_t len, struct ht_udpm_frag *out)
{
    if (!buf || !out || len < 20 || get_be32(buf) != HT_UDPM_MAGIC_LONG)
        return HT_UDPM_DGRAM_BAD;
    struct ht_udpm_frag f = {
        .seqno = get_be32(buf + 4),
        .msg_size = get_be32(buf + 8),
        .offset = get_be32(buf + 12),
        .no = get_be16(buf + 16),
        .count = get_be16(buf + 18),
        .data = buf + 20,
        .data_len = (uint32_t)(len - 20),
    };
    if (f.count == 0 || f.no >= f.count || f.msg_size > HT_UDPM_MAX_MESSAGE)
        return HT_UDPM_DGRAM_BAD;
    if (f.no == 0) {
        size_t room = len - 20;
        const uint8_t *nul = memchr(f.data, '\0', room < HT_UDPM_MAX_CHANNEL + 1 ? room : HT_UDPM_MAX_CHANNEL + 1);
        if (!nul || nul == f.data || f.offset != 0)
            return HT_UDPM_DGRAM_BAD;
        f.channel = (const char *)f.data;
        f.data_len -= (uint32_t)(nul + 1 - f.data);
        f.data = nul + 1;
    }
    if ((uint64_t)f.offset + f.data_len > f.msg_size)
        return HT_UDPM_DGRAM_BAD;
    *out = f;
    return HT_UDPM_DGRAM_FRAGMENT;
}

/* ---------------------------------------------------------------- reassembly */

#define REASM_SLOTS 16 /* senders with an unfinished message at once */

struct reasm_entry {
    int used;
    uint64_t sender, last_use;
    uint32_t seqno, msg_size, bytes;
    uint16_t count, received;
    char channel[HT_UDPM_MAX_CHANNEL + 1];
    uint8_t *data, *seen; /* payload; one bit per fragment */
};

struct ht_udpm_reasm {
    size_t max_bytes, in_use;
    uint64_t clock;
    struct reasm_entry e[REASM_SLOTS];
    struct reasm_entry done; /* the message handed out last, freed at the next call */
    struct ht_udpm_reasm_stats st;
};

static size_t entry_bytes(const struct reasm_entry *e) { return (size_t)e->msg_size + (e->count + 7u) / 8u; }

static void entry_free(struct ht_udpm_reasm *r, struct reasm_entry *e)
{
    if (!e->used)
        return;
    r->in_use -= entry_bytes(e);
    free(e->data);
    free(e->seen);
    memset(e, 0, sizeof *e);
}

struct ht_udpm_reasm *ht_udpm_reasm_new(size_t max_bytes)
{
    struct ht_udpm_reasm *r = calloc(1, sizeof *r);
    if (r)
        r->max_bytes = max_bytes;
    return r;
}

void ht_udpm_reasm_free(struct ht_udpm_reasm *r)
{
    if (!r)
        return;
    for (int i = 0; i < REASM_SLOTS; i++)
        entry_free(r, &r->e[i]);
    entry_free(r, &r->done);
    free(r);
}

void ht_udpm_reasm_stats(const struct ht_udpm_reasm *r, struct ht_udpm_reasm_stats *out)
{
    if (r && out)
        *out = r->st;
}

/* A slot for a new message of need bytes: a free one, else the least recently
 * used unfinished one; then older ones go until the memory bound holds. */
static struct reasm_entry *entry_new(struct ht_udpm_reasm *r, size_t need)
{
    if (need > r->max_bytes)
        return NULL;
    for (;;) {
        struct reasm_entry *free_slot = NULL, *oldest = NULL;
        for (int i = 0; i < REASM_SLOTS; i++) {
            struct reasm_entry *e = &r->e[i];
            if (!e->used) {
                if (!free_slot)
                    free_slot = e;
            } else if (!oldest || e->last_use < oldest->last_use) {
                oldest = e;
            }
        }
        if (free_slot && r->in_use + need <= r->max_bytes)
            return free_slot;
        if (!oldest)
            return NULL;
        entry_free(r, oldest);
        r->st.abandoned++;
    }
}

int ht_udpm_reasm_add(struct ht_udpm_reasm *r, uint64_t sender, const struct ht_udpm_frag *f, struct ht_udpm_msg *out)
{
    if (!r || !f || !out)
        return -1;
    entry_free(r, &r->done);
    struct reasm_entry *e = NULL;
    for (int i = 0; i < REASM_SLOTS && !e; i++)
        if (r->e[i].used && r->e[i].sender == sender)
            e = &r->e[i];
    if (e && (e->seqno != f->seqno || e->msg_size != f->msg_size || e->count != f->count)) {
        if (e->seqno == f->seqno) { /* the same message with another shape: a corrupt fragment */
            r->st.rejected++;
            return -1;
        }
        entry_free(r, e); /* the sender moved on: liblcm gives up the unfinished one too */
        r->st.abandoned++;
        e = NULL;
    }
    if (!e) {
        size_t need = (size_t)f->msg_size + (f->count + 7u) / 8u;
        e = entry_new(r, need);
        uint8_t *data = e ? calloc(f->msg_size ? f->msg_size : 1, 1) : NULL; /* zeroed: parts may overlap */
        uint8_t *seen = data ? calloc((f->count + 7u) / 8u, 1) : NULL;
        if (!seen) {
            free(data);
            r->st.rejected++;
            return -1;
        }
        *e = (struct reasm_entry){.used = 1, .sender = sender, .seqno = f->seqno, .msg_size = f->msg_size,
                                  .count = f->count, .data = data, .seen = seen};
        r->in_use += need;
    }
    e->last_use = ++r->clock;
    uint8_t bit = (uint8_t)(1u << (f->no & 7));
    if (e->seen[f->no / 8] & bit) {
        r->st.duplicates++;
        return 0;
    }
    if ((uint64_t)e->bytes + f->data_len > e->msg_size) {
        r->st.rejected++;
        return -1;
    }
    e->seen[f->no / 8] |= bit;
    e->received++;
    e->bytes += f->data_len;
    if (f->data_len)
        memcpy(e->data + f->offset, f->data, f->data_len);
    if (f->channel)
        snprintf(e->channel, sizeof e->channel, "%s", f->channel);
    if (e->received < e->count)
        return 0;
    if (e->bytes != e->msg_size || !e->channel[0]) { /* every part came but they do not cover the message */
        entry_free(r, e);
        r->st.rejected++;
        return -1;
    }
    r->done = *e; /* handed out until the next call */
    memset(e, 0, sizeof *e);
    r->st.completed++;
    out->channel = r->done.channel;
    out->payload = r->done.data;
    out->payload_len = r->done.msg_size;
    out->seqno = r->done.seqno;
    return 1;
}

int ht_udpm_encode_short(uint8_t *out, size_t cap, uint32_t seqno, const char *channel, const void *payload,
                         size_t payload_len)
{
    if (!out || !channel || (!payload && payload_len))
        return -1;
    size_t clen = strnlen(channel, HT_UDPM_MAX_CHANNEL + 1);
    if (clen == 0 || clen > HT_UDPM_MAX_CHANNEL)
        return -1;
    size_t total = 8 + clen + 1 + payload_len;
    if (total >= HT_UDPM_SHORT_MAX || total > cap)
        return -1;
    put_be32(out, HT_UDPM_MAGIC_SHORT);
    put_be32(out + 4, seqno);
    memcpy(out + 8, channel, clen + 1);
    if (payload_len)
        memcpy(out + 8 + clen + 1, payload, payload_len);
    return (int)total;
}

/* ---------------------------------------------------------------- BPF */

int ht_udpm_prefix_filter(const char *prefix, struct sock_filter *prog, int cap)
{
    /* Classic BPF on a UDP socket sees the datagram from its UDP header:
     * the LCM magic is at byte 8, the channel at byte 16. Keep whatever is
     * too short to hold the prefix or is not LC02 (user space counts it as
     * bad, a fragment or another channel); of the rest, keep an LC02 datagram
     * only if its channel starts with prefix. Every load is in bounds. */
    size_t n = prefix ? strlen(prefix) : 0;
    if (n == 0 || n > HT_UDPM_MAX_CHANNEL)
        return -1;
    int words = (int)(n / 4), bytes = (int)(n % 4);
    int len = 4 + 2 * (words + bytes) + 2;
    if (!prog || len > cap)
        return -1;
    int i = 0;
    const int accept = len - 2, drop = len - 1;
    prog[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_W | BPF_LEN, 0);
    prog[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JGE | BPF_K, (uint32_t)(16 + n), 0, 0);
    prog[i].jf = (uint8_t)(accept - i - 1);
    i++;
    prog[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_W | BPF_ABS, 8);
    prog[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, HT_UDPM_MAGIC_SHORT, 0, 0);
    prog[i].jf = (uint8_t)(accept - i - 1);
    i++;
    for (int w = 0; w < words; w++) {
        const unsigned char *c = (const unsigned char *)prefix + 4 * w;
        prog[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_W | BPF_ABS, (uint32_t)(16 + 4 * w));
        prog[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K,
                                               (uint32_t)c[0] << 24 | (uint32_t)c[1] << 16 | (uint32_t)c[2] << 8 | c[3],
                                               0, 0);
        prog[i].jf = (uint8_t)(drop - i - 1);
        i++;
    }
    for (int b = 0; b < bytes; b++) {
        prog[i++] = (struct sock_filter)BPF_STMT(BPF_LD | BPF_B | BPF_ABS, (uint32_t)(16 + 4 * words + b));
        prog[i] = (struct sock_filter)BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, (unsigned char)prefix[4 * words + b], 0, 0);
        prog[i].jf = (uint8_t)(drop - i - 1);
        i++;
    }
    prog[i++] = (struct sock_filter)BPF_STMT(BPF_RET | BPF_K, 0xFFFFFFFFu); /* keep, whole datagram */
    prog[i++] = (struct sock_filter)BPF_STMT(BPF_RET | BPF_K, 0);           /* drop */
    return i;
}

