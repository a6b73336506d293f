/* ht_udpm, pure part: URLs, LC02 datagrams, the BPF channel filter (run by
 * the kernel's classic BPF semantics, emulated here instruction by instruction). */
#include "cmocka_wrap.h"

#include <linux/filter.h>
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_url_defaults_and_options),
        cmocka_unit_test(test_url_rejects),
        cmocka_unit_test(test_encode_matches_lcm_layout_and_round_trips),
        cmocka_unit_test(test_encode_limits),
        cmocka_unit_test(test_parse_rejects_malformed),
        cmocka_unit_test(test_bpf_prefix_filter),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
