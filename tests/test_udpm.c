/* ht_udpm, pure part: URLs, LC02 datagrams, LC03 fragments and their
 * reassembly, the BPF channel filter (run by the kernel's classic BPF
 * semantics, emulated here instruction by instruction). */
#include "cmocka_wrap.h"

#include <linux/filter.h>
#include <stdlib.h>
#include <string.h>

#include "ht_udpm.h"

static void test_url_defaults_and_options(void **st)
{
    (void)st;
    struct ht_udpm_url u;
    char msg[256];
    assert_int_equal(ht_udpm_parse_url("udpm://", &u, msg, sizeof msg), HT_UDPM_OK);
    assert_int_equal(u.group[0], 239);
    assert_int_equal(u.group[3], 67);
    assert_int_equal(u.port, 7667);
    assert_int_equal(u.ttl, 0);
    assert_int_equal(u.recv_buf_size, 0);
    assert_int_equal(ht_udpm_parse_url("udpm://239.1.2.3:7953?ttl=1&recv_buf_size=4194304", &u, msg, sizeof msg),
                     HT_UDPM_OK);
    assert_int_equal(u.group[1], 1);
    assert_int_equal(u.group[3], 3);
    assert_int_equal(u.port, 7953);
    assert_int_equal(u.ttl, 1);
    assert_int_equal(u.recv_buf_size, 4194304);
    assert_int_equal(ht_udpm_parse_url("udpm://:7000", &u, msg, sizeof msg), HT_UDPM_OK);
    assert_int_equal(u.port, 7000);
    assert_int_equal(u.group[0], 239);
}

static void test_url_rejects(void **st)
{
    (void)st;
    static const struct {
        const char *url, *why;
    } bad[] = {
        {"file:///tmp/x.lcm", "not a udpm"},
        {"memq://", "not a udpm"},
        {"udpm://239.255.76.67:0", "bad port"},
        {"udpm://239.255.76.67:70000", "bad port"},
        {"udpm://239.255.76.67:76x", "bad port"},
        {"udpm://10.0.0.1:7667", "not a multicast"},
        {"udpm://239.255.76:7667", "bad IPv4"},
        {"udpm://239.255.76.67:7667?ttl=300", "ttl must be"},
        {"udpm://239.255.76.67:7667?ttl", "without a value"},
        {"udpm://239.255.76.67:7667?tll=1", "unknown option 'tll'"},
        {"udpm://239.255.76.67:7667?recv_buf_size=-1", "recv_buf_size must be"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct ht_udpm_url u;
        char msg[256] = "";
        assert_int_equal(ht_udpm_parse_url(bad[i].url, &u, msg, sizeof msg), HT_UDPM_ERR_URL);
        if (!strstr(msg, bad[i].why))
            fail_msg("%s: message '%s' lacks '%s'", bad[i].url, msg, bad[i].why);
    }
    assert_int_equal(ht_udpm_parse_url(NULL, NULL, NULL, 0), HT_UDPM_ERR_ARG);
}

/* The bytes liblcm puts on the wire for a short message (lcm_udpm.c, LCM's
 * UDP multicast protocol): magic, sequence number, channel, NUL, payload. */
static void test_encode_matches_lcm_layout_and_round_trips(void **st)
{
    (void)st;
    uint8_t buf[HT_UDPM_SHORT_MAX];
    const uint8_t payload[5] = {1, 2, 3, 4, 5};
    int n = ht_udpm_encode_short(buf, sizeof buf, 0x01020304u, "IMU_HAND", payload, sizeof payload);
    assert_int_equal(n, 8 + 9 + 5);
    static const uint8_t want[] = {'L', 'C', '0', '2', 1, 2, 3, 4, 'I', 'M', 'U', '_', 'H', 'A', 'N', 'D', 0,
                                   1, 2, 3, 4, 5};
    assert_memory_equal(buf, want, sizeof want);
    struct ht_udpm_msg m;
    assert_int_equal(ht_udpm_parse_dgram(buf, (size_t)n, &m), HT_UDPM_DGRAM_SHORT);
    assert_string_equal(m.channel, "IMU_HAND");
    assert_int_equal(m.seqno, 0x01020304u);
    assert_int_equal(m.payload_len, 5);
    assert_memory_equal(m.payload, payload, 5);
    /* an empty payload is a message too */
    n = ht_udpm_encode_short(buf, sizeof buf, 7, "X", NULL, 0);
    assert_int_equal(ht_udpm_parse_dgram(buf, (size_t)n, &m), HT_UDPM_DGRAM_SHORT);
    assert_int_equal(m.payload_len, 0);
}

static void test_encode_limits(void **st)
{
    (void)st;
    uint8_t buf[2048], big[2048] = {0};
    char ch64[65];
    memset(ch64, 'A', 64);
    ch64[64] = '\0';
    assert_int_equal(ht_udpm_encode_short(buf, sizeof buf, 0, ch64, big, 1), -1); /* channel > 63 */
    ch64[63] = '\0';
    assert_true(ht_udpm_encode_short(buf, sizeof buf, 0, ch64, big, 1) > 0); /* 63 is fine */
    assert_int_equal(ht_udpm_encode_short(buf, sizeof buf, 0, "", big, 1), -1);
    /* datagrams stay below 1400 bytes in all: 8 + 2 + payload */
    assert_int_equal(ht_udpm_encode_short(buf, sizeof buf, 0, "C", big, 1389), 1399);
    assert_int_equal(ht_udpm_encode_short(buf, sizeof buf, 0, "C", big, 1390), -1);
    assert_int_equal(ht_udpm_encode_short(buf, 100, 0, "C", big, 100), -1); /* does not fit */
}

static void test_parse_rejects_malformed(void **st)
{
    (void)st;
    struct ht_udpm_msg m;
    uint8_t b[80];
    int n = ht_udpm_encode_short(b, sizeof b, 1, "IMU_A", "xyzwvutsrq", 10); /* 25 bytes */
    assert_int_equal(ht_udpm_parse_dgram(b, 7, &m), HT_UDPM_DGRAM_BAD);          /* shorter than the header */
    assert_int_equal(ht_udpm_parse_dgram(b, 8 + 5, &m), HT_UDPM_DGRAM_BAD);      /* channel cut before its NUL */
    assert_int_equal(ht_udpm_parse_dgram(b, (size_t)n, &m), HT_UDPM_DGRAM_SHORT);
    b[0] = 'X';
    assert_int_equal(ht_udpm_parse_dgram(b, (size_t)n, &m), HT_UDPM_DGRAM_BAD);  /* not LCM */
    b[0] = 'L';
    b[3] = '3';
    assert_int_equal(ht_udpm_parse_dgram(b, (size_t)n, &m), HT_UDPM_DGRAM_FRAGMENT);
    assert_int_equal(ht_udpm_parse_dgram(b, 12, &m), HT_UDPM_DGRAM_BAD);         /* LC03 header cut */
    b[3] = '2';
    b[8] = '\0';
    assert_int_equal(ht_udpm_parse_dgram(b, (size_t)n, &m), HT_UDPM_DGRAM_BAD);  /* empty channel */
    memset(b, 'A', sizeof b);                                                   /* channel of 72 chars */
    memcpy(b, "LC02\0\0\0\1", 8);
    b[79] = '\0';
    assert_int_equal(ht_udpm_parse_dgram(b, sizeof b, &m), HT_UDPM_DGRAM_BAD);
}

/* A classic-BPF interpreter for the instructions the filter uses (LD LEN,
 * LD W/B ABS, JEQ/JGE K, RET K), with the kernel's rule that a load past the
 * end drops the packet. */
static unsigned run_bpf(const struct sock_filter *p, int n, const uint8_t *pkt, size_t len)
{
    uint32_t A = 0;
    for (int pc = 0; pc < n; pc++) {
        const struct sock_filter *f = &p[pc];
        switch (f->code) {
        case BPF_LD | BPF_W | BPF_ABS:
            if (f->k + 4 > len)
                return 0;
            A = (uint32_t)pkt[f->k] << 24 | (uint32_t)pkt[f->k + 1] << 16 | (uint32_t)pkt[f->k + 2] << 8 | pkt[f->k + 3];
            break;
        case BPF_LD | BPF_B | BPF_ABS:
            if (f->k + 1 > len)
                return 0;
            A = pkt[f->k];
            break;
        case BPF_LD | BPF_W | BPF_LEN: A = (uint32_t)len; break;
        case BPF_JMP | BPF_JEQ | BPF_K: pc += A == f->k ? f->jt : f->jf; break;
        case BPF_JMP | BPF_JGE | BPF_K: pc += A >= f->k ? f->jt : f->jf; break;
        case BPF_RET | BPF_K: return f->k;
        default: fail_msg("unexpected BPF opcode 0x%x", f->code);
        }
    }
    fail_msg("BPF program ran off its end");
    return 0;
}

static unsigned filter_dgram(const char *prefix, const uint8_t *dgram, size_t len)
{
    struct sock_filter prog[4 + 2 * 63 + 2];
    int n = ht_udpm_prefix_filter(prefix, prog, (int)(sizeof prog / sizeof prog[0]));
    assert_true(n > 0);
    uint8_t pkt[2048] = {0}; /* the kernel runs it from the UDP header: 8 bytes before the datagram */
    memcpy(pkt + 8, dgram, len);
    return run_bpf(prog, n, pkt, len + 8);
}

static void test_bpf_prefix_filter(void **st)
{
    (void)st;
    static const char *prefixes[] = {"IMU_", "IMU_H", "I", "IMU_HAND_", "ORIENT_"};
    static const char *channels[] = {"IMU_HAND", "IMU_INDEX", "ORIENT_HAND", "IMU", "I", "IMU_HAND_X", "XIMU_", "IMU_H"};
    for (size_t p = 0; p < sizeof prefixes / sizeof prefixes[0]; p++) {
        for (size_t c = 0; c < sizeof channels / sizeof channels[0]; c++) {
            uint8_t d[256];
            int n = ht_udpm_encode_short(d, sizeof d, 9, channels[c], "payload", 7);
            int want = strncmp(channels[c], prefixes[p], strlen(prefixes[p])) == 0;
            if ((filter_dgram(prefixes[p], d, (size_t)n) != 0) != want)
                fail_msg("prefix %s, channel %s: filter says %s", prefixes[p], channels[c], want ? "drop" : "keep");
        }
    }
    /* not LC02: kept, so that user space counts it */
    uint8_t junk[32] = "hello, not lcm at all";
    assert_true(filter_dgram("IMU_", junk, sizeof junk) != 0);
    uint8_t frag[40] = "LC03";
    assert_true(filter_dgram("IMU_", frag, sizeof frag) != 0);
    /* too short to hold the prefix: kept (bad or another channel for user space), never a load past the end */
    assert_true(filter_dgram("IMU_", (const uint8_t *)"LC02", 4) != 0);
    assert_true(filter_dgram("IMU_", (const uint8_t *)"", 0) != 0);
    assert_true(filter_dgram("IMU_HAND_", (const uint8_t *)"LC02\0\0\0\1IMU_H", 14) != 0);
    assert_int_equal(ht_udpm_prefix_filter("", NULL, 0), -1);
    struct sock_filter small[7];
    assert_int_equal(ht_udpm_prefix_filter("IMU_", small, 7), -1); /* needs 8 */
    assert_int_equal(ht_udpm_prefix_filter("IMU_", NULL, 100), -1);
}

/* An LC03 datagram as liblcm builds it: fragment no of count, carrying
 * payload[offset, offset + n) of a message of size bytes. */
static size_t make_frag(uint8_t *out, uint32_t seqno, uint32_t size, uint32_t offset, uint16_t no, uint16_t count,
                        const char *channel, const uint8_t *payload, size_t n)
{
    const uint32_t w[4] = {HT_UDPM_MAGIC_LONG, seqno, size, offset};
    for (int i = 0; i < 4; i++)
        for (int b = 0; b < 4; b++)
            out[4 * i + b] = (uint8_t)(w[i] >> (24 - 8 * b));
    out[16] = (uint8_t)(no >> 8), out[17] = (uint8_t)no, out[18] = (uint8_t)(count >> 8), out[19] = (uint8_t)count;
    size_t at = 20;
    if (no == 0) {
        memcpy(out + at, channel, strlen(channel) + 1);
        at += strlen(channel) + 1;
    }
    memcpy(out + at, payload + offset, n);
    return at + n;
}

static void test_fragment_parse(void **st)
{
    (void)st;
    uint8_t payload[100], d[256];
    for (int i = 0; i < 100; i++)
        payload[i] = (uint8_t)i;
    struct ht_udpm_frag f;
    size_t n = make_frag(d, 7, 100, 0, 0, 3, "BIG", payload, 40);
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_FRAGMENT);
    assert_int_equal(f.seqno, 7);
    assert_int_equal(f.msg_size, 100);
    assert_int_equal(f.count, 3);
    assert_string_equal(f.channel, "BIG");
    assert_int_equal(f.data_len, 40);
    assert_memory_equal(f.data, payload, 40);
    n = make_frag(d, 7, 100, 40, 1, 3, NULL, payload, 40);
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_FRAGMENT);
    assert_null(f.channel);
    assert_int_equal(f.offset, 40);
    /* what a sender cannot mean */
    n = make_frag(d, 7, 100, 80, 2, 3, NULL, payload, 20);
    d[19] = 2; /* fragment 2 of 2 */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    d[19] = 0; /* of 0 */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    n = make_frag(d, 7, 90, 80, 2, 3, NULL, payload, 20); /* past the end of the message */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    n = make_frag(d, 7, 100, 0, 0, 3, "", payload, 10); /* empty channel */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    n = make_frag(d, 7, 100, 0, 0, 3, "BIG", payload, 10);
    d[12 + 3] = 1; /* fragment 0 not at offset 0 */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    n = make_frag(d, 7, HT_UDPM_MAX_MESSAGE + 1, 40, 1, 3, NULL, payload, 10); /* too large to take */
    assert_int_equal(ht_udpm_parse_fragment(d, n, &f), HT_UDPM_DGRAM_BAD);
    uint8_t unterminated[20 + 70];
    make_frag(unterminated, 1, 100, 0, 0, 2, "", payload, 0);
    memset(unterminated + 20, 'A', 70);
    assert_int_equal(ht_udpm_parse_fragment(unterminated, sizeof unterminated, &f), HT_UDPM_DGRAM_BAD);
    assert_int_equal(ht_udpm_parse_fragment(d, 19, &f), HT_UDPM_DGRAM_BAD);
    assert_int_equal(ht_udpm_parse_dgram(d, 19, &(struct ht_udpm_msg){0}), HT_UDPM_DGRAM_BAD);
}

/* Feeds fragment numbers in the order given; returns the result of the last add. */
static int feed(struct ht_udpm_reasm *r, uint64_t sender, uint32_t seqno, const uint8_t *payload, uint32_t size,
                uint16_t count, const int *order, int n, struct ht_udpm_msg *out)
{
    const uint32_t part = (size + count - 1) / count;
    int rc = -2;
    for (int i = 0; i < n; i++) {
        uint16_t no = (uint16_t)order[i];
        uint32_t off = no * part, len = off + part > size ? size - off : part;
        uint8_t d[4096];
        size_t dl = make_frag(d, seqno, size, off, no, count, "BIG_MSG", payload, len);
        struct ht_udpm_frag f;
        assert_int_equal(ht_udpm_parse_fragment(d, dl, &f), HT_UDPM_DGRAM_FRAGMENT);
        rc = ht_udpm_reasm_add(r, sender, &f, out);
        if (rc == 1 && i != n - 1)
            fail_msg("message complete after %d of %d fragments", i + 1, n);
    }
    return rc;
}

static void test_reassembly(void **st)
{
    (void)st;
    static uint8_t payload[10000];
    for (size_t i = 0; i < sizeof payload; i++)
        payload[i] = (uint8_t)(i * 7 + 3);
    struct ht_udpm_reasm *r = ht_udpm_reasm_new(1 << 20);
    assert_non_null(r);
    struct ht_udpm_msg m;
    struct ht_udpm_reasm_stats s;
    /* in order; in reverse; shuffled with a duplicate */
    static const int fwd[] = {0, 1, 2, 3, 4}, rev[] = {4, 3, 2, 1, 0}, dup[] = {2, 0, 2, 4, 1, 3};
    assert_int_equal(feed(r, 1, 10, payload, 10000, 5, fwd, 5, &m), 1);
    assert_string_equal(m.channel, "BIG_MSG");
    assert_int_equal(m.payload_len, 10000);
    assert_memory_equal(m.payload, payload, 10000);
    assert_int_equal(feed(r, 1, 11, payload, 10000, 5, rev, 5, &m), 1);
    assert_memory_equal(m.payload, payload, 10000);
    assert_int_equal(feed(r, 1, 12, payload, 9999, 5, dup, 6, &m), 1);
    assert_int_equal(m.payload_len, 9999);
    assert_memory_equal(m.payload, payload, 9999);
    ht_udpm_reasm_stats(r, &s);
    assert_int_equal(s.completed, 3);
    assert_int_equal(s.duplicates, 1);
    /* two senders interleaved, each completes */
    static const int first3[] = {0, 1, 2}, last2[] = {3, 4};
    assert_int_equal(feed(r, 1, 20, payload, 10000, 5, first3, 3, &m), 0);
    assert_int_equal(feed(r, 2, 20, payload, 8000, 5, first3, 3, &m), 0);
    assert_int_equal(feed(r, 1, 20, payload, 10000, 5, last2, 2, &m), 1);
    assert_int_equal(m.payload_len, 10000);
    assert_int_equal(feed(r, 2, 20, payload, 8000, 5, last2, 2, &m), 1);
    assert_int_equal(m.payload_len, 8000);
    assert_memory_equal(m.payload, payload, 8000);
    /* a sender that moves on to its next message abandons the unfinished one */
    assert_int_equal(feed(r, 3, 30, payload, 10000, 5, first3, 3, &m), 0);
    assert_int_equal(feed(r, 3, 31, payload, 10000, 5, fwd, 5, &m), 1);
    ht_udpm_reasm_stats(r, &s);
    assert_int_equal(s.abandoned, 1);
    assert_int_equal(feed(r, 3, 30, payload, 10000, 5, last2, 2, &m), 0); /* a late tail: never completes */
    assert_int_equal(feed(r, 3, 32, payload, 10000, 5, fwd, 5, &m), 1);
    ht_udpm_reasm_stats(r, &s);
    assert_int_equal(s.abandoned, 2);
    /* the same seqno with another size: a corrupt fragment, rejected; the message still completes */
    assert_int_equal(feed(r, 4, 40, payload, 10000, 5, first3, 3, &m), 0);
    assert_int_equal(feed(r, 4, 40, payload, 9000, 5, last2, 1, &m), -1);
    assert_int_equal(feed(r, 4, 40, payload, 10000, 5, last2, 2, &m), 1);
    assert_memory_equal(m.payload, payload, 10000);
    ht_udpm_reasm_free(r);
}

static void test_reassembly_memory_bound(void **st)
{
    (void)st;
    static uint8_t payload[10000];
    struct ht_udpm_reasm *r = ht_udpm_reasm_new(25000); /* two unfinished 10 kB messages, not three */
    struct ht_udpm_msg m;
    struct ht_udpm_reasm_stats s;
    static const int first[] = {0}, rest[] = {1, 2, 3, 4}, all[] = {0, 1, 2, 3, 4};
    assert_int_equal(feed(r, 1, 1, payload, 10000, 5, first, 1, &m), 0);
    assert_int_equal(feed(r, 2, 1, payload, 10000, 5, first, 1, &m), 0);
    assert_int_equal(feed(r, 3, 1, payload, 10000, 5, first, 1, &m), 0); /* sender 1's goes (least recent) */
    ht_udpm_reasm_stats(r, &s);
    assert_int_equal(s.abandoned, 1);
    assert_int_equal(feed(r, 2, 1, payload, 10000, 5, rest, 4, &m), 1);
    assert_int_equal(feed(r, 3, 1, payload, 10000, 5, rest, 4, &m), 1);
    assert_int_equal(feed(r, 1, 1, payload, 10000, 5, rest, 4, &m), 0); /* started over, without fragment 0 */
    ht_udpm_reasm_free(r);
    /* a message larger than the bound is rejected at once */
    r = ht_udpm_reasm_new(5000);
    assert_int_equal(feed(r, 1, 1, payload, 10000, 5, all, 1, &m), -1);
    ht_udpm_reasm_stats(r, &s);
    assert_int_equal(s.rejected, 1);
    ht_udpm_reasm_free(r);
}

static void test_buf_short(void **st)
{
    (void)st;
    char msg[256] = "";
    assert_int_equal(ht_udpm_buf_short("udpm://239.255.76.67:7667?recv_buf_size=4194304", 425984, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "425984 bytes, the URL asks for 4194304"));
    assert_int_equal(ht_udpm_buf_short("udpm://239.255.76.67:7667?recv_buf_size=4194304", 8388608, msg, sizeof msg), 0);
    assert_int_equal(ht_udpm_buf_short("udpm://239.255.76.67:7667", 212992, msg, sizeof msg), 0); /* no request */
    assert_int_equal(ht_udpm_buf_short("tcpq://x", 0, msg, sizeof msg), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_url_defaults_and_options),
        cmocka_unit_test(test_url_rejects),
        cmocka_unit_test(test_encode_matches_lcm_layout_and_round_trips),
        cmocka_unit_test(test_encode_limits),
        cmocka_unit_test(test_parse_rejects_malformed),
        cmocka_unit_test(test_bpf_prefix_filter),
        cmocka_unit_test(test_fragment_parse),
        cmocka_unit_test(test_reassembly),
        cmocka_unit_test(test_reassembly_memory_bound),
        cmocka_unit_test(test_buf_short),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
