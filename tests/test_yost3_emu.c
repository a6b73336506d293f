/* The 3.x emulator's protocol state machine (tools/yost-emulator/yost3_emu.c)
 * against frames Yost's own API made (tests/vectors/yost3_vectors.h): it
 * takes every API packet (checksums accepted, a corrupted one ignored and
 * counted), answers the API's settings reads and writes as the API accepts
 * them, answers F9 commands with the header of its `header` setting, the
 * probe line with <KEY_ERROR>, and turns its data by axis_order as Yost's
 * own math does (the notes' example xyz -> xzy). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "vectors/yost3_vectors.h"
#include "yost3_emu.h"
#include "yost3_proto.h"

#define N(a) (sizeof(a) / sizeof((a)[0]))

static size_t unhex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = 0;
    unsigned v;
    int k;
    while (n < cap && sscanf(s, " %2x%n", &v, &k) == 1) {
        out[n++] = (uint8_t)v;
        s += k;
    }
    return n;
}

static struct ht_yost3_emu g_emu;
static uint8_t g_out[8192];

static size_t feed(const uint8_t *p, size_t n)
{
    return ht_yost3_emu_input(&g_emu, p, n, 5000000, g_out, sizeof g_out);
}

static void set_header(uint8_t bits)
{
    uint8_t f[64];
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, f, sizeof f, HT_YOST3_START_WRITE_ID);
    ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, bits);
    size_t n = ht_yost3_build_end(&b);
    size_t r = feed(f, n);
    uint8_t err, ok;
    size_t used;
    assert_int_equal(ht_yost3_parse_write_reply(g_out, r, 1, 1, &err, &ok, &used), HT_YOST3_OK);
}

static void test_api_writes_and_reads(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(y3v_writes); i++) {
        ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
        uint8_t w[256];
        size_t n = unhex(y3v_writes[i].hex, w, sizeof w);
        struct ht_yost3_kv kv[8];
        size_t nkv, used;
        assert_int_equal(ht_yost3_parse_write(w, n, kv, N(kv), &nkv, &used), HT_YOST3_OK);
        size_t r = feed(w, n);
        uint8_t err, ok;
        ht_yost3_err e = ht_yost3_parse_write_reply(g_out, r, 1, (unsigned)nkv, &err, &ok, &used);
        if (e != HT_YOST3_OK)
            print_error("%s: %s (err %u, %u ok)\n", y3v_writes[i].what, ht_yost3_strerror(e), err, ok);
        assert_int_equal(e, HT_YOST3_OK);
        assert_int_equal(used, r);
        if (strstr(y3v_writes[i].what, "commit"))
            assert_int_equal(g_emu.n_commits, 1);
        /* the same frame with its checksum broken: ignored, counted, no reply */
        ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
        w[n - 1] ^= 0x21;
        assert_int_equal(feed(w, n), 0);
        assert_int_equal(g_emu.n_bad_checksum, 1);
        assert_int_equal(g_emu.n_settings_writes, 0);
    }
    /* what the writes stored reads back */
    ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
    for (size_t i = 0; i < N(y3v_writes); i++) {
        uint8_t w[256];
        size_t n = unhex(y3v_writes[i].hex, w, sizeof w);
        feed(w, n);
    }
    uint8_t q[128];
    size_t nq = ht_yost3_encode_read(q, sizeof q, HT_YOST3_START_READ_ID,
                                     "header;stream_slots;stream_interval;axis_order;debug_mode;timestamp");
    size_t r = feed(q, nq);
    struct ht_yost3_kv kv[8];
    size_t nkv, used;
    assert_int_equal(ht_yost3_parse_read_reply(g_out, r, kv, N(kv), &nkv, &used), HT_YOST3_OK);
    assert_int_equal(nkv, 6);
    assert_int_equal(kv[0].u, 0x2E);
    assert_memory_equal(kv[1].str, "38,39,40,0,94,255", 17);
    assert_int_equal(kv[2].u, 1000);
    assert_memory_equal(kv[3].str, "xzy", 4);
    assert_int_equal(kv[4].u, 0);
    assert_true(kv[5].u < 1000000); /* written 0 at t = 5 s: the clock restarted there */
    /* the API's read requests: answered with the key, or <KEY_ERROR> for what it does not store */
    for (size_t i = 0; i < N(y3v_reads); i++) {
        ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
        uint8_t req[256];
        size_t n = unhex(y3v_reads[i].request, req, sizeof req);
        r = feed(req, n);
        int stored = 1;
        for (int k = 0; k < y3v_reads[i].n; k++)
            stored &= strcmp(y3v_reads[i].v[k].key, "update_rate_sensor") != 0;
        ht_yost3_err e = ht_yost3_parse_read_reply(g_out, r, kv, N(kv), &nkv, &used);
        assert_int_equal(e, stored ? HT_YOST3_OK : HT_YOST3_ERR_KEY);
        if (stored) {
            assert_int_equal(nkv, (size_t)y3v_reads[i].n);
            assert_int_equal(used, r);
        }
        assert_int_equal(g_emu.n_bad_checksum, 0);
    }
}

static void test_api_commands(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(y3v_commands); i++) {
        ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
        set_header(HT_YOST3_DRIVER_HEADER);
        uint8_t v[64];
        size_t n = unhex(y3v_commands[i].hex, v, sizeof v);
        uint64_t before = g_emu.n_commands;
        size_t r = feed(v, n);
        assert_int_equal(g_emu.n_bad_checksum, 0);
        assert_int_equal(g_emu.n_commands, before + 1);
        if (v[0] == HT_YOST3_START_CMD) {
            int out = ht_yost3_cmd_out_len(v[1]);
            assert_true(r == 0 || (int)r == out); /* data only */
            continue;
        }
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, HT_YOST3_DRIVER_HEADER, -1);
        ht_yost3_framer_feed(&f, g_out, r);
        struct ht_yost3_frame fr;
        assert_int_equal(ht_yost3_framer_next(&f, &fr), 1);
        assert_int_equal(fr.h.echo, v[1]);
        if (v[1] != HT_YOST3_CMD_SET_TIMESTAMP) /* (which moves the clock before it answers) */
            assert_int_equal(fr.h.timestamp_us, 5000000u);
        if (fr.h.status == 0 && ht_yost3_cmd_out_len(v[1]) >= 0)
            assert_int_equal(fr.len, ht_yost3_cmd_out_len(v[1]));
        if (fr.h.status != 0)
            assert_int_equal(fr.len, 0);
        assert_int_equal(f.n, fr.len + f.hdr); /* one reply, nothing else */
    }
    /* unknown command numbers cannot be framed: dropped a byte at a time, then the next command is answered */
    ht_yost3_emu_init(&g_emu, 1);
    set_header(HT_YOST3_HDR_REQUIRED);
    const uint8_t junk[] = {0xF9, 0xDF, 0xDF, 0xF9, 0xED, 0xED, 'U', 'U', 'U', 0xF9, 0x5E, 0x5E};
    size_t r = feed(junk, sizeof junk);
    assert_int_equal(r, 4 + 8);
    assert_int_equal(g_out[0], 94);
    assert_int_equal(g_emu.n_dropped, 9);
}

static void test_probe_and_ascii(void **st)
{
    (void)st;
    ht_yost3_emu_init(&g_emu, 0x1100000012345678ull);
    size_t r = feed((const uint8_t *)HT_YOST3_PROBE, strlen(HT_YOST3_PROBE));
    assert_int_equal(r, 13);
    assert_memory_equal(g_out, "<KEY_ERROR>\r\n", 13);
    assert_int_equal(ht_yost3_classify_line((const char *)g_out, r), HT_YOST3_LINE_FIRMWARE);
    const char *w = "!stream_hz=250;header=46\n";
    r = feed((const uint8_t *)w, strlen(w));
    assert_int_equal(r, 5);
    assert_memory_equal(g_out, "0,2\r\n", 5);
    const char *q = "?stream_interval;header;nope\n";
    r = feed((const uint8_t *)q, strlen(q));
    g_out[r] = 0;
    assert_string_equal((char *)g_out, "stream_interval=4000;header=46;<KEY_ERROR>\r\n");
    const char *bad = "!header=64;stream_hz=100\n"; /* bit 6 does not exist: refused, the rest not applied */
    r = feed((const uint8_t *)bad, strlen(bad));
    assert_memory_equal(g_out, "1,0\r\n", 5);
    assert_int_equal(g_emu.header, 46);
    assert_int_equal(g_emu.interval_us, 4000);
}

static void test_axis_order_and_stream(void **st)
{
    (void)st;
    ht_yost3_emu_init(&g_emu, 1);
    struct ht_yost_data d = {.gyro_rad_s = {0.1f, 0.2f, 0.3f}, .accel_g = {0.01f, -0.98f, 0.05f},
                             .mag_gauss = {0.2f, -0.3f, 0.4f}, .quat_xyzw = {0.1f, 0.2f, 0.3f, 0.9273618f},
                             .confidence = 0.5f};
    ht_yost3_emu_set_sample(&g_emu, &d);
    const char *w = "!header=44;axis_order=xzy;stream_slots=38,39,40,6,94\n";
    assert_int_equal(feed((const uint8_t *)w, strlen(w)), 5);
    assert_memory_equal(g_out, "0,3\r\n", 5);
    uint8_t start[] = {0xF9, 0x55, 0x55};
    size_t r = feed(start, 3);
    assert_int_equal(r, 4);
    assert_true(g_emu.streaming);
    uint8_t pkt[256];
    size_t n = ht_yost3_emu_packet(&g_emu, &d, 6000000, pkt, sizeof pkt);
    assert_int_equal(n, 4 + 60);
    struct ht_yost3_slots s;
    ht_yost3_slots_parse(&s, "38,39,40,6,94");
    s.cmd[3] = 0; /* untared = tared here (no tare): decode the untared slot as a quaternion */
    struct ht_yost3_data o;
    assert_int_equal(ht_yost3_decode_slots(&s, pkt + 4, 60, &o), HT_YOST3_OK);
    /* xyz -> xzy (ENU), the notes sec. 4: v' = (vx, vz, vy); w' = -(wx, wz, wy); q' = (-qx, -qz, -qy, qw) */
    float g[3] = {-0.1f, -0.3f, -0.2f}, a[3] = {0.01f, 0.05f, -0.98f}, m[3] = {0.2f, 0.4f, -0.3f};
    float q[4] = {-0.1f, -0.3f, -0.2f, 0.9273618f};
    assert_memory_equal(o.gyro_rad_s, g, sizeof g);
    assert_memory_equal(o.accel_g, a, sizeof a);
    assert_memory_equal(o.mag_gauss, m, sizeof m);
    assert_memory_equal(o.quat_xyzw, q, sizeof q);
    assert_true(o.timestamp_us == 6000000);
    /* count mode: two packets, then the stream ends by itself */
    uint8_t stop[] = {0xF9, 0x56, 0x56};
    feed(stop, 3);
    const char *cnt = "!stream_mode=1;stream_count=2;axis_order=-x-y-z\n";
    feed((const uint8_t *)cnt, strlen(cnt));
    assert_memory_equal(g_out, "0,3\r\n", 5);
    feed(start, 3);
    assert_true(ht_yost3_emu_packet(&g_emu, &d, 7000000, pkt, sizeof pkt) > 0);
    assert_int_equal(ht_yost3_decode_slots(&s, pkt + 4, 60, &o), HT_YOST3_OK);
    float g2[3] = {0.1f, 0.2f, 0.3f}, a2[3] = {-0.01f, 0.98f, -0.05f}; /* det -1: the rate keeps its sign */
    assert_memory_equal(o.gyro_rad_s, g2, sizeof g2);
    assert_memory_equal(o.accel_g, a2, sizeof a2);
    assert_true(ht_yost3_emu_packet(&g_emu, &d, 7001000, pkt, sizeof pkt) > 0);
    assert_int_equal(ht_yost3_emu_packet(&g_emu, &d, 7002000, pkt, sizeof pkt), 0);
    assert_false(g_emu.streaming);
    /* refused axis orders and slots leave the setting as it was */
    const char *badw[] = {"!axis_order=xxy\n", "!axis_order=xy\n", "!stream_slots=54:1\n", "!stream_slots=1\n",
                          "!stream_hz=0\n", "!stream_hz=nan\n", "!header=1x\n"};
    for (size_t i = 0; i < N(badw); i++) {
        r = feed((const uint8_t *)badw[i], strlen(badw[i]));
        assert_memory_equal(g_out, "1,0\r\n", 5);
    }
    assert_string_equal(g_emu.axis_order, "-x-y-z");
}

/* Hostile bytes (seeded): every parser of yost3_proto and the emulator's input take arbitrary data
 * without reading out of bounds (the ASan build) and without a result that breaks its own rules. */
static uint64_t g_rng = 0x9E3779B97F4A7C15ull;
static uint8_t rnd(void)
{
    g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
    return (uint8_t)(g_rng >> 56);
}

static void test_hostile_bytes(void **st)
{
    (void)st;
    /* biased towards the bytes that start frames and separate fields */
    static const uint8_t special[] = {0xF7, 0xF9, 0xFA, 0xFB, 0xFC, 0xFD, 0x00, ';', '?', '!', '\n', 84, 85, 86, 0x2F};
    struct ht_yost3_framer f;
    ht_yost3_framer_init(&f, HT_YOST3_DRIVER_HEADER, 64);
    struct ht_yost3_framer g;
    ht_yost3_framer_init(&g, HT_YOST3_HDR_REQUIRED, -1);
    ht_yost3_emu_init(&g_emu, 7);
    struct ht_yost_data d = {.quat_xyzw = {0, 0, 0, 1}};
    for (int it = 0; it < 20000; it++) {
        uint8_t b[300];
        size_t n = 1 + rnd() % sizeof b;
        for (size_t i = 0; i < n; i++)
            b[i] = rnd() < 64 ? special[rnd() % sizeof special] : rnd();
        ht_yost3_framer_feed(&f, b, n);
        ht_yost3_framer_feed(&g, b, n);
        struct ht_yost3_frame fr;
        while (ht_yost3_framer_next(&f, &fr)) {
            assert_true(fr.h.echo == 84 ? fr.len == 64 : fr.len == 0);
            assert_int_equal(ht_yost3_checksum(fr.data, fr.len), fr.h.checksum);
        }
        while (ht_yost3_framer_next(&g, &fr))
            assert_true(fr.len <= HT_YOST3_FRAME_MAX);
        struct ht_yost3_kv kv[8];
        size_t nkv, used;
        if (ht_yost3_parse_kv(b, n, kv, 8, &nkv, &used) == HT_YOST3_OK) {
            assert_true(used <= n && nkv >= 1 && nkv <= 8);
            for (size_t k = 0; k < nkv; k++)
                if (kv[k].type == HT_YOST3_T_STR)
                    assert_true(kv[k].str >= (const char *)b && kv[k].str + kv[k].str_len < (const char *)b + n);
        }
        char keys[64];
        if (ht_yost3_parse_read(b, n, keys, sizeof keys, &used) == HT_YOST3_OK)
            assert_true(used <= n && strlen(keys) < sizeof keys);
        uint8_t err, ok;
        ht_yost3_parse_write_reply(b, n, rnd() & 1, rnd() % 4, &err, &ok, &used);
        char text[301];
        memcpy(text, b, n);
        text[n] = 0;
        struct ht_yost3_slots sl;
        if (ht_yost3_slots_parse(&sl, text) == HT_YOST3_OK)
            assert_true(ht_yost3_slots_data_len(&sl) >= 0 || ht_yost3_slots_data_len(&sl) == -1);
        ht_yost3_classify_line(text, n);
        struct ht_yost3_axes ax;
        ht_yost3_axes_parse(text, &ax);
        ht_yost3_emu_input(&g_emu, b, n, (uint64_t)it * 1000, g_out, sizeof g_out);
        uint8_t pkt[2200];
        ht_yost3_emu_packet(&g_emu, &d, (uint64_t)it * 1000, pkt, sizeof pkt);
    }
    /* after all that, it still answers a well-formed command (the buffer drains to a frame start) */
    uint8_t fill[64];
    memset(fill, 'U', sizeof fill); /* ends any partial frame: 'U' starts none */
    for (int i = 0; i < 80; i++)
        ht_yost3_emu_input(&g_emu, fill, sizeof fill, 0, g_out, sizeof g_out);
    const char *q = "?serial_number\n";
    size_t r = ht_yost3_emu_input(&g_emu, (const uint8_t *)q, strlen(q), 0, g_out, sizeof g_out);
    assert_true(r > 0 && g_out[r - 1] == '\n');
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_api_writes_and_reads),
        cmocka_unit_test(test_api_commands),
        cmocka_unit_test(test_probe_and_ascii),
        cmocka_unit_test(test_axis_order_and_stream),
        cmocka_unit_test(test_hostile_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
