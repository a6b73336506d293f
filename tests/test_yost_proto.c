/* Yost 3-Space protocol library: table-driven tests (doc examples, framer cases). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "yost_proto.h"

static void hex(const char *s, uint8_t *out, size_t *n)
{
    *n = 0;
    while (*s) {
        while (*s == ' ' || *s == '|')
            s++;
        if (!*s)
            break;
        unsigned v;
        sscanf(s, "%2x", &v);
        out[(*n)++] = (uint8_t)v;
        s += 2;
    }
}

/* Command packets from the protocol reference (sec. 1.3, 9). */
static void test_encode_commands_match_reference(void **st)
{
    (void)st;
    struct {
        uint8_t start, lid, cmd;
        const char *params, *expect;
    } t[] = {
        {0xF8, 5, 0x6A, "02", "F8 05 6A 02 71"},
        {0xF7, 0, 0x56, "", "F7 56 56"},
        {0xF7, 0, 0x50, "25 00 FF FF FF FF FF FF", "F7 50 25 00 FF FF FF FF FF FF 6F"},
        {0xF7, 0, 0x52, "00 00 27 10 FF FF FF FF 00 00 00 00", "F7 52 00 00 27 10 FF FF FF FF 00 00 00 00 85"},
        {0xF7, 0, 0xDD, "00 00 00 03", "F7 DD 00 00 00 03 E0"},
        {0xF7, 0, 0x74, "01", "F7 74 01 75"},
        {0xF7, 0, 0x74, "13", "F7 74 13 87"},
        {0xF8, 3, 0x25, "", "F8 03 25 28"},
        {0xF9, 0, 0x25, "", "F9 25 25"},
        {0xF8, 9, 0x77, "00 00 00 00 BF 80 00 00 00 00 00 00", "F8 09 77 00 00 00 00 BF 80 00 00 00 00 00 00 BF"},
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        uint8_t p[64], e[64], out[64];
        size_t np, ne;
        hex(t[i].params, p, &np);
        hex(t[i].expect, e, &ne);
        size_t n = ht_yost_encode_command(out, sizeof out, t[i].start, t[i].lid, t[i].cmd, p, np);
        assert_int_equal(n, ne);
        assert_memory_equal(out, e, ne);
    }
    uint8_t out[4];
    assert_int_equal(ht_yost_encode_command(out, sizeof out, 0xF7, 0, 0x50, (const uint8_t *)"12345678", 8), 0);
    assert_int_equal(ht_yost_encode_command(out, sizeof out, 0x12, 0, 0x56, NULL, 0), 0); /* bad start byte */
    assert_int_equal(ht_yost_encode_command(out, sizeof out, 0xF8, 15, 0x56, NULL, 0), 0); /* lid > 14 */
}

/* The manual's header example, and every header bit. */
static void test_header_decode_every_bit(void **st)
{
    (void)st;
    uint8_t b[64];
    size_t n;
    hex("17 39 15 93 0C", b, &n);
    struct ht_yost_header h;
    assert_int_equal(ht_yost_header_decode(0x42, b, n, &h), HT_YOST_OK);
    assert_int_equal(h.timestamp_us, 389617043u);
    assert_int_equal(h.length, 12);
    /* all seven fields, in bit order */
    hex("01 | 00 98 96 80 | FF | 7A | FE | 00 01 E2 40 | 34", b, &n);
    assert_int_equal(ht_yost_header_size(0x7F), 13);
    assert_int_equal(ht_yost_header_decode(0x7F, b, n, &h), HT_YOST_OK);
    assert_int_equal(h.status, 1);
    assert_int_equal(h.timestamp_us, 10000000u);
    assert_int_equal(h.echo, 0xFF);
    assert_int_equal(h.checksum, 0x7A);
    assert_int_equal(h.lid, 0xFE);
    assert_int_equal(h.serial, 123456u);
    assert_int_equal(h.length, 0x34);
    uint8_t enc[16];
    assert_int_equal(ht_yost_header_encode(&h, enc, sizeof enc), 13);
    assert_memory_equal(enc, b, 13);
    /* each bit alone */
    const size_t sizes[7] = {1, 4, 1, 1, 1, 4, 1};
    for (int bit = 0; bit < 7; bit++)
        assert_int_equal(ht_yost_header_size(1u << bit), sizes[bit]);
    assert_int_equal(ht_yost_header_decode(0x7F, b, 12, &h), HT_YOST_ERR_PROTO); /* short */
    assert_int_equal(ht_yost_header_decode(0x80, b, n, &h), HT_YOST_ERR_ARG);
}

/* The example packet of sec. 9 (header 0x03, slots 0x25, 0x00). */
static void test_example_packet_decodes(void **st)
{
    (void)st;
    uint8_t b[128];
    size_t n;
    hex("00 00 98 96 80 | 00 00 00 00 3F 00 00 00 00 00 00 00 | 00 00 00 00 3F 80 00 00 00 00 00 00 | "
        "3E 80 00 00 00 00 00 00 BF 00 00 00 | 00 00 00 00 00 00 00 00 00 00 00 00 3F 80 00 00",
        b, &n);
    assert_int_equal(n, 57);
    struct ht_yost_header h;
    ht_yost_header_decode(0x03, b, n, &h);
    assert_int_equal(h.timestamp_us, 10000000u);
    struct ht_yost_slots s;
    memset(s.cmd, 0xFF, 8);
    s.cmd[0] = 0x25;
    s.cmd[1] = 0x00;
    assert_int_equal(ht_yost_slots_data_len(&s), 52);
    struct ht_yost_data d;
    assert_int_equal(ht_yost_decode_slots(&s, b + 5, 52, &d), HT_YOST_OK);
    assert_true(d.gyro_rad_s[1] == 0.5f && d.accel_g[1] == 1.0f && d.mag_gauss[0] == 0.25f && d.mag_gauss[2] == -0.5f);
    assert_true(d.quat_xyzw[3] == 1.0f && d.has_quat && !d.has_confidence);
    assert_int_equal(ht_yost_decode_slots(&s, b + 5, 51, &d), HT_YOST_ERR_PROTO);
    /* SI + right-handed: vectors (x, y, -z), rates (-x, -y, z), q [w, -x, -y, z] */
    double g[3], a[3], m[3], q[4];
    d.gyro_rad_s[0] = 0.1f;
    d.quat_xyzw[0] = 0.5f;
    d.quat_xyzw[2] = 0.25f;
    ht_yost_to_si_rh(&d, g, a, m, q);
    d.gyro_rad_s[2] = 0.75f;
    d.accel_g[0] = 0.5f;
    d.accel_g[2] = -0.25f;
    d.mag_gauss[1] = 0.125f;
    d.quat_xyzw[1] = -0.125f;
    ht_yost_to_si_rh(&d, g, a, m, q);
    /* every component (tests/test_yost_vectors.c checks the same on the API's vectors) */
    assert_near(g[0], -0.1, 1e-7);
    assert_near(g[1], -0.5, 1e-7);
    assert_near(g[2], 0.75, 0);
    assert_near(a[0], 0.5 * 9.80665, 1e-9);
    assert_near(a[1], 9.80665, 1e-9);
    assert_near(a[2], 0.25 * 9.80665, 1e-9);
    assert_near(m[0], 25.0, 1e-9);
    assert_near(m[1], 12.5, 1e-9);
    assert_near(m[2], 50.0, 1e-9);
    assert_near(q[0], 1.0, 0);
    assert_near(q[1], -0.5, 0);
    assert_near(q[2], 0.125, 0);
    assert_near(q[3], 0.25, 0);
}

/* Build a streamed packet with the driver's header (0x4F) for the given slots. */
static size_t make_packet(const struct ht_yost_slots *s, uint32_t ts, float k, uint8_t *out)
{
    struct ht_yost_data d = {0};
    for (int j = 0; j < 3; j++) {
        d.gyro_rad_s[j] = k + (float)j;
        d.accel_g[j] = 0.1f * (float)j;
        d.mag_gauss[j] = -0.2f * (float)j;
    }
    d.quat_xyzw[3] = 1.0f;
    d.confidence = 0.75f;
    uint8_t data[256];
    size_t dl = ht_yost_encode_slots(s, &d, data, sizeof data);
    struct ht_yost_header h = {0};
    h.bits = HT_YOST_DRIVER_HEADER;
    h.timestamp_us = ts;
    h.echo = 0xFF;
    h.checksum = ht_yost_checksum(data, dl);
    h.length = (uint8_t)dl;
    size_t hl = ht_yost_header_encode(&h, out, 64);
    memcpy(out + hl, data, dl);
    return hl + dl;
}

struct framer_case {
    const char *label;
    int garbage_before;  /* bytes of garbage before packet 1 */
    int corrupt_packet;  /* index of a packet whose data gets one bit flipped, -1 none */
    int truncate_packet; /* index of a packet cut short (its tail lost), -1 none */
    int overlong_packet; /* index whose length byte is raised, -1 none */
    size_t chunk;        /* feed size (1 = byte at a time) */
    int expect_frames;
};

static void run_framer_case(const struct framer_case *c, const struct ht_yost_slots *s)
{
    uint8_t stream[8192];
    size_t n = 0;
    for (int i = 0; i < c->garbage_before; i++)
        stream[n++] = (uint8_t)(0x37 * i + 5);
    for (int p = 0; p < 10; p++) {
        uint8_t pkt[300];
        size_t len = make_packet(s, 1000u * (uint32_t)p, (float)p, pkt);
        if (p == c->corrupt_packet)
            pkt[len - 3] ^= 0x10;
        if (p == c->overlong_packet)
            pkt[7] = (uint8_t)(pkt[7] + 9);
        if (p == c->truncate_packet)
            len -= 7;
        memcpy(stream + n, pkt, len);
        n += len;
    }
    struct ht_yost_framer f;
    int dl = ht_yost_slots_data_len(s);
    assert_int_equal(ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, dl), HT_YOST_OK);
    int frames = 0;
    uint32_t last_ts = 0;
    for (size_t off = 0; off < n;) {
        size_t k = c->chunk < n - off ? c->chunk : n - off;
        off += ht_yost_framer_feed(&f, stream + off, k);
        struct ht_yost_frame fr;
        while (ht_yost_framer_next(&f, &fr)) {
            struct ht_yost_data d;
            assert_int_equal(ht_yost_decode_slots(s, fr.data, fr.len, &d), HT_YOST_OK);
            /* a delivered frame is never a corrupted one: its values are the originals */
            uint32_t p = fr.h.timestamp_us / 1000u;
            if (d.has_gyro)
                assert_true(d.gyro_rad_s[0] == (float)p);
            if (frames > 0)
                assert_true(fr.h.timestamp_us > last_ts);
            last_ts = fr.h.timestamp_us;
            frames++;
        }
    }
    if (frames != c->expect_frames)
        print_error("case '%s': %d frames, expected %d\n", c->label, frames, c->expect_frames);
    assert_int_equal(frames, c->expect_frames);
    if (c->garbage_before || c->corrupt_packet >= 0 || c->truncate_packet >= 0 || c->overlong_packet >= 0)
        assert_true(f.resyncs >= 1 && f.bytes_dropped > 0);
    else
        assert_true(f.resyncs == 0 && f.bytes_dropped == 0);
    if (c->corrupt_packet >= 0)
        assert_true(f.checksum_errors >= 1);
}

static void test_framer_table(void **st)
{
    (void)st;
    const struct framer_case cases[] = {
        {"clean, whole", 0, -1, -1, -1, 8192, 10},
        {"clean, byte at a time", 0, -1, -1, -1, 1, 10},
        {"clean, odd splits", 0, -1, -1, -1, 13, 10},
        {"leading garbage", 23, -1, -1, -1, 7, 10},
        {"bad checksum", 0, 4, -1, -1, 5, 9},
        {"short frame", 0, -1, 3, -1, 1, 9},
        {"over-long length byte", 0, -1, -1, 6, 64, 9},
        {"garbage + bad checksum + short", 11, 2, 7, -1, 3, 8},
    };
    /* every slot combination the driver uses */
    struct ht_yost_slots combos[4];
    ht_yost_slots_driver(&combos[0]);
    memset(combos[1].cmd, 0xFF, 8);
    combos[1].cmd[0] = 0x25;
    memset(combos[2].cmd, 0xFF, 8);
    combos[2].cmd[0] = 0x26;
    combos[2].cmd[1] = 0x27;
    combos[2].cmd[2] = 0x28;
    combos[2].cmd[3] = 0x00;
    combos[2].cmd[4] = 0x2D;
    memset(combos[3].cmd, 0xFF, 8);
    combos[3].cmd[0] = 0x25;
    combos[3].cmd[1] = 0x2D;
    for (int s = 0; s < 4; s++)
        for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
            run_framer_case(&cases[i], &combos[s]);
}

/* Command responses (echo = command) frame too; failure replies have no data. */
static void test_framer_command_responses(void **st)
{
    (void)st;
    struct ht_yost_framer f;
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, -1);
    uint8_t b[64];
    size_t n;
    /* serial number reply: success, ts, echo ED, checksum, len 4, data */
    hex("00 00 00 00 10 ED 0A 04 00 00 00 0A | 01 00 00 00 20 99 00 00", b, &n);
    ht_yost_framer_feed(&f, b, n);
    struct ht_yost_frame fr;
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.echo, 0xED);
    assert_int_equal(ht_yost_be_u32(fr.data), 10u);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.status, 1); /* failure: the command was refused */
    assert_int_equal(fr.len, 0);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
    assert_int_equal(ht_yost_framer_init(&f, 0x03, -1), HT_YOST_ERR_ARG); /* header cannot frame */
}

/* A packet with a 0x00 byte dropped passes the 8-bit sum (the framer completes it with the next
 * packet's 0x00 status byte); rejected by the checks, the framer must still find the next packet. */
static void test_framer_reject_finds_next(void **st)
{
    (void)st;
    struct ht_yost_slots s;
    ht_yost_slots_driver(&s);
    uint8_t stream[512];
    size_t n = 0;
    for (int p = 0; p < 3; p++) {
        uint8_t pkt[128];
        size_t len = make_packet(&s, 1000u * (uint32_t)(p + 1), (float)p, pkt);
        if (p == 1) { /* data: conf 4, gyro 12, accel x (0.0f) at data offset 16 = packet offset 24 */
            assert_int_equal(pkt[25], 0x00);
            memmove(pkt + 25, pkt + 26, len - 26);
            len--;
        }
        memcpy(stream + n, pkt, len);
        n += len;
    }
    for (int reject = 0; reject < 2; reject++) {
        struct ht_yost_framer f;
        ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, ht_yost_slots_data_len(&s));
        ht_yost_framer_feed(&f, stream, n);
        struct ht_yost_frame fr;
        uint32_t seen[4] = {0};
        int k = 0;
        while (k < 4 && ht_yost_framer_next(&f, &fr)) {
            struct ht_yost_data d;
            ht_yost_decode_slots(&s, fr.data, fr.len, &d);
            seen[k++] = fr.h.timestamp_us;
            if (reject && fr.h.timestamp_us == 2000) {
                assert_int_not_equal(ht_yost_data_check(&d), HT_YOST_REJ_NONE); /* the shifted packet */
                ht_yost_framer_reject(&f);
            }
        }
        assert_int_equal(seen[0], 1000);
        assert_int_equal(seen[1], 2000); /* the damaged packet passes the checksum */
        if (reject) {
            assert_int_equal(k, 3);
            assert_int_equal(seen[2], 3000); /* found after the rejection */
            assert_int_equal(f.frames, 2);
        } else {
            assert_int_equal(k, 2); /* without: the next packet is lost (its first byte was taken) */
        }
    }
}

static void test_unwrap_and_plausible(void **st)
{
    (void)st;
    struct ht_yost_unwrap u = {0};
    assert_true(ht_yost_unwrap_push(&u, 0xFFFFFF00u) == 0xFFFFFF00LL);
    assert_true(ht_yost_unwrap_push(&u, 0x00000100u) == 0x100000100LL);
    assert_true(ht_yost_unwrap_push(&u, 0x00000050u) == 0x100000050LL); /* small step back: no wrap */
    struct ht_yost_data d = {0};
    d.has_gyro = d.has_quat = d.has_confidence = 1;
    d.quat_xyzw[3] = 1;
    d.confidence = 1;
    assert_true(ht_yost_data_plausible(&d));
    d.gyro_rad_s[1] = NAN;
    assert_false(ht_yost_data_plausible(&d));
    d.gyro_rad_s[1] = 0;
    d.quat_xyzw[3] = 0.5f;
    assert_false(ht_yost_data_plausible(&d));
    d.quat_xyzw[3] = 1;
    d.confidence = 1.5f;
    assert_false(ht_yost_data_plausible(&d));
}

/* A plausible sample at rest-ish, in natural axes and sensor units. */
static struct ht_yost_data sample(void)
{
    struct ht_yost_data d = {0};
    d.has_gyro = d.has_accel = d.has_mag = d.has_quat = d.has_confidence = 1;
    d.gyro_rad_s[0] = 0.1f;
    d.accel_g[1] = 1.0f;
    d.mag_gauss[0] = 0.2f;
    d.mag_gauss[2] = 0.4f;
    d.quat_xyzw[0] = 0.6f;
    d.quat_xyzw[3] = 0.8f;
    d.confidence = 0.5f;
    return d;
}

/* Each reason, alone, and its boundary: what a real sensor can send passes. */
static void test_check_value_reasons(void **st)
{
    (void)st;
    struct ht_yost_data d = sample();
    assert_int_equal(ht_yost_data_check(&d), HT_YOST_REJ_NONE);
    struct {
        const char *what;
        float *field;
        float value;
        int expect;
    } t[] = {
        {"gyro NaN", &d.gyro_rad_s[1], NAN, HT_YOST_REJ_NONFINITE},
        {"mag inf", &d.mag_gauss[2], INFINITY, HT_YOST_REJ_NONFINITE},
        {"confidence NaN", &d.confidence, NAN, HT_YOST_REJ_NONFINITE},
        {"gyro at 2000 deg/s", &d.gyro_rad_s[2], -34.9f, HT_YOST_REJ_NONE},
        {"gyro 2000 deg/s + 20 %", &d.gyro_rad_s[2], 41.8f, HT_YOST_REJ_NONE},
        {"gyro beyond", &d.gyro_rad_s[2], 42.0f, HT_YOST_REJ_RANGE},
        {"accel at 8 g", &d.accel_g[0], -8.0f, HT_YOST_REJ_NONE},
        {"accel beyond 9.6 g", &d.accel_g[0], -9.7f, HT_YOST_REJ_RANGE},
        {"compass 8.1 G", &d.mag_gauss[1], 8.1f, HT_YOST_REJ_NONE},
        {"compass beyond 9.72 G", &d.mag_gauss[1], 9.8f, HT_YOST_REJ_RANGE},
        {"gyro 0 exactly", &d.gyro_rad_s[0], 0.0f, HT_YOST_REJ_NONE},
        {"gyro 1e-6 rad/s", &d.gyro_rad_s[0], 1e-6f, HT_YOST_REJ_NONE},
        {"gyro 1e-10 rad/s", &d.gyro_rad_s[0], -1e-10f, HT_YOST_REJ_TINY},
        {"accel 2e-12 g", &d.accel_g[1], 2e-12f, HT_YOST_REJ_TINY},
        {"compass 1.2e-6 G", &d.mag_gauss[2], 1.2e-6f, HT_YOST_REJ_NONE},
        {"compass 3e-20 G", &d.mag_gauss[2], 3e-20f, HT_YOST_REJ_TINY},
        {"|q| 1 + 8e-6", &d.quat_xyzw[3], 0.8f + 1e-5f, HT_YOST_REJ_NONE},
        {"|q| 1 + 3e-5", &d.quat_xyzw[3], 0.8f + 4e-5f, HT_YOST_REJ_QUAT},
        {"|q| 1 - 3e-5", &d.quat_xyzw[0], 0.6f - 5e-5f, HT_YOST_REJ_QUAT},
        {"confidence 1", &d.confidence, 1.0f, HT_YOST_REJ_NONE},
        {"confidence 0", &d.confidence, 0.0f, HT_YOST_REJ_NONE},
        {"confidence > 1", &d.confidence, 1.0001f, HT_YOST_REJ_CONFIDENCE},
        {"confidence < 0", &d.confidence, -0.001f, HT_YOST_REJ_CONFIDENCE},
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        d = sample();
        *t[i].field = t[i].value; /* a field of d */
        int r = ht_yost_data_check(&d);
        if (r != t[i].expect)
            print_error("%s: %s, expected %s\n", t[i].what, ht_yost_reject_name(r), ht_yost_reject_name(t[i].expect));
        assert_int_equal(r, t[i].expect);
        assert_int_equal(ht_yost_data_plausible(&d), t[i].expect == HT_YOST_REJ_NONE);
    }
    /* a slot that is absent is not checked */
    d = sample();
    d.has_gyro = 0;
    d.gyro_rad_s[0] = NAN;
    assert_int_equal(ht_yost_data_check(&d), HT_YOST_REJ_NONE);
}

/* The stream checks: time order and confirmation, time ahead of the host, jumps. */
static void test_check_stream_reasons(void **st)
{
    (void)st;
    struct ht_yost_check c;
    memset(&c, 0, sizeof c);
    ht_yost_check_init(&c, 200.0);
    struct ht_yost_data d = sample();
    int64_t t = 1000000, host = 5000000; /* host - device = 4 s, delivered at once */
    const int64_t iv = 5000;             /* 200 Hz */
    assert_int_equal(ht_yost_check_sample(&c, &d, t, host), HT_YOST_REJ_NONE);
    for (int i = 0; i < 10; i++) {
        t += iv;
        host += iv;
        assert_int_equal(ht_yost_check_sample(&c, &d, t, host + (i % 3) * 30000), HT_YOST_REJ_NONE); /* late: fine */
    }
    /* a time stamp flipped downwards past the previous one: rejected; the next good one passes */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + iv - 8192, host + iv), HT_YOST_REJ_TIME_ORDER);
    t += 2 * iv;
    host += 2 * iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, host), HT_YOST_REJ_NONE);
    /* equal time stamp: rejected */
    assert_int_equal(ht_yost_check_sample(&c, &d, t, host + iv), HT_YOST_REJ_TIME_ORDER);
    /* flipped upwards by 2^24 us (> 1 s): rejected */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + iv + (1 << 24), host + iv), HT_YOST_REJ_TIME_ORDER);
    t += 2 * iv;
    host += 2 * iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, host), HT_YOST_REJ_NONE);
    /* flipped upwards by 2^14 us: ahead of the host clock by more than the slack: held, and rejected
     * when the next sample does not confirm it (never published) */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + iv + 16384, host + iv), HT_YOST_HELD);
    struct ht_yost_data hd;
    int64_t hdev;
    int nrej;
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 0);
    /* by 2^13: within the slack, not told from jitter (documented limit) */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 2 * iv + 8192, host + 2 * iv), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    t += 3 * iv + 8192;
    host += 3 * iv;
    /* a real clock reset (0x5F): the first packet after it is rejected, the second confirms */
    assert_int_equal(ht_yost_check_sample(&c, &d, 100, host + iv), HT_YOST_REJ_TIME_ORDER);
    assert_int_equal(ht_yost_check_sample(&c, &d, 100 + iv, host + 2 * iv), HT_YOST_REJ_NONE);
    t = 100 + iv;
    host += 2 * iv;
    /* after the reset the host offset is measured afresh: on time is not "ahead" */
    t += iv;
    host += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, host), HT_YOST_REJ_NONE);
    /* a device clock 200 ppm fast over 100 s is followed, not rejected */
    for (int i = 0; i < 20000; i++) {
        t += iv + 1;
        host += iv;
        assert_int_equal(ht_yost_check_sample(&c, &d, t, host), HT_YOST_REJ_NONE);
    }
    /* gyro jump: 5000 rad/s^2 * 5 ms = 25 rad/s per sample */
    struct ht_yost_data j = d;
    j.gyro_rad_s[1] = d.gyro_rad_s[1] + 24.0f;
    t += iv;
    host += iv;
    assert_int_equal(ht_yost_check_sample(&c, &j, t, host), HT_YOST_REJ_NONE);
    j.gyro_rad_s[1] = d.gyro_rad_s[1] + 24.0f - 26.0f; /* back and beyond: 26 rad/s in 5 ms */
    t += iv;
    host += iv;
    assert_int_equal(ht_yost_check_sample(&c, &j, t, host), HT_YOST_REJ_JUMP);
    assert_int_equal(ht_yost_check_sample(&c, &d, t + iv, host + iv), HT_YOST_REJ_NONE); /* vs the last accepted */
    t += iv;
    host += iv;
    /* time stamps 1 us apart (jitter, a burst): the step is judged over one configured interval, 5 ms */
    j = d;
    j.gyro_rad_s[0] = d.gyro_rad_s[0] + 3.0f;
    assert_int_equal(ht_yost_check_sample(&c, &j, t + 1, host + 1), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 2, host + 2), HT_YOST_REJ_NONE);
    t += iv;
    host += iv;
    /* field magnitude: 44.7 uT -> 174.8 uT in 5 ms (the flip of the issue): rejected; 100 uT passes */
    j = d;
    j.mag_gauss[1] = 1.748f;
    t += iv;
    host += iv;
    assert_int_equal(ht_yost_check_sample(&c, &j, t, host), HT_YOST_REJ_JUMP);
    j.mag_gauss[1] = 0.9f; /* |m| 44.7 -> 100.6 uT */
    assert_int_equal(ht_yost_check_sample(&c, &j, t + iv, host + iv), HT_YOST_REJ_NONE);
    t += iv;
    host += iv;
    /* a real step the limit does not allow (the sensor moved onto a magnet) is confirmed by the next */
    j.mag_gauss[1] = 3.0f;
    assert_int_equal(ht_yost_check_sample(&c, &j, t + iv, host + iv), HT_YOST_REJ_JUMP);
    assert_int_equal(ht_yost_check_sample(&c, &j, t + 2 * iv, host + 2 * iv), HT_YOST_REJ_NONE);
    /* value checks come first, and everything is counted by reason */
    struct ht_yost_data n = d;
    n.accel_g[2] = NAN;
    assert_int_equal(ht_yost_check_sample(&c, &n, t + 3 * iv, host + 3 * iv), HT_YOST_REJ_NONFINITE);
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_ORDER], 4);
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], 1);
    assert_int_equal(c.rejected[HT_YOST_REJ_JUMP], 3);
    assert_int_equal(c.rejected[HT_YOST_REJ_NONFINITE], 1);
    assert_string_equal(ht_yost_reject_name(HT_YOST_REJ_TIME_AHEAD), "time ahead");
    /* a new stream forgets the history (a time stamp far back is fine), keeps the counts */
    ht_yost_check_init(&c, 200.0);
    assert_int_equal(ht_yost_check_sample(&c, &d, 5, 0), HT_YOST_REJ_NONE);
    assert_int_equal(c.rejected[HT_YOST_REJ_JUMP], 3);
    /* the first samples all 50 ms late (a loaded host's burst), then on time: the first on time looks
     * ahead and is held; the next confirms it, and it is handed back to be published before that one:
     * no genuine sample lost, nothing counted (a stress run lost one this way before) */
    ht_yost_check_init(&c, 200.0);
    t = 0;
    for (int i = 0; i < 3; i++, t += iv)
        assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 50000), HT_YOST_REJ_NONE);
    struct ht_yost_data on_time = d;
    on_time.gyro_rad_s[0] += 0.01f; /* told apart from the others */
    int64_t t_on = t;
    assert_int_equal(ht_yost_check_sample(&c, &on_time, t, t), HT_YOST_HELD);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    /* a repeat of the held sample (a stream faster than the sensor's filter) is a repeat, not a fault */
    assert_int_equal(ht_yost_check_repeat(&c, &on_time, t), 1);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 300), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 1);
    assert_int_equal(nrej, 0);
    assert_int_equal(hdev, t_on);
    assert_memory_equal(&hd, &on_time, sizeof hd);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0); /* handed back once */
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], 1);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 16384, t), HT_YOST_HELD); /* from the new minimum */
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 300), HT_YOST_REJ_NONE); /* on time: not confirmed */
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], 2);
    /* a held sample when a new stream begins is rejected, and said at the next take */
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 16384, t), HT_YOST_HELD);
    ht_yost_check_init(&c, 200.0);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], 3);
    /* a confirmed sample that jumps from the last accepted one is not handed back */
    t = 0;
    for (int i = 0; i < 3; i++, t += iv)
        assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 50000), HT_YOST_REJ_NONE);
    struct ht_yost_data jumpy = d;
    jumpy.gyro_rad_s[2] += 30.0f; /* 30 rad/s in 5 ms */
    assert_int_equal(ht_yost_check_sample(&c, &jumpy, t, t), HT_YOST_HELD);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 300), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    /* a held sample followed by another one ahead that does not confirm it: the first rejected, the
     * second held in its place */
    uint64_t ahead0 = c.rejected[HT_YOST_REJ_TIME_AHEAD];
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 16384, t), HT_YOST_HELD);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 40000, t), HT_YOST_HELD); /* 23.6 ms further ahead */
    assert_int_equal(ht_yost_check_take_held(&c, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    /* the stream ends with a sample held: ht_yost_check_end counts it (a stop, a re-configuration) */
    assert_int_equal(ht_yost_check_end(&c), 1);
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], ahead0 + 2);
    assert_int_equal(ht_yost_check_end(&c), 0);
    /* at 20 Hz a stamp flipped upwards by 2^14 us after a late start is not confirmed by the next
     * sample, whose offset is within the slack of its own (6 ms of jitter): the time stamps are not an
     * interval apart (the reviewer's case: it was published 16.4 ms wrong) */
    struct ht_yost_check c20;
    memset(&c20, 0, sizeof c20);
    ht_yost_check_init(&c20, 20.0);
    for (int64_t k = 0; k < 3; k++)
        assert_int_equal(ht_yost_check_sample(&c20, &d, k * 50000, k * 50000 + 50000), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_sample(&c20, &d, 150000 + 16384, 158000), HT_YOST_HELD);
    assert_int_equal(ht_yost_check_sample(&c20, &d, 200000, 200000), HT_YOST_HELD); /* held in its place */
    assert_int_equal(ht_yost_check_take_held(&c20, &hd, &hdev, &nrej), 0);
    assert_int_equal(nrej, 1);
    assert_int_equal(ht_yost_check_sample(&c20, &d, 250000, 250300), HT_YOST_REJ_NONE); /* confirms that one */
    assert_int_equal(ht_yost_check_take_held(&c20, &hd, &hdev, &nrej), 1);
    assert_int_equal(hdev, 200000);
    assert_int_equal(nrej, 0);
    /* ... while a genuine one an interval before is confirmed at 20 Hz too */
    ht_yost_check_init(&c20, 20.0);
    for (int64_t k = 0; k < 3; k++)
        assert_int_equal(ht_yost_check_sample(&c20, &d, k * 50000, k * 50000 + 50000), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_sample(&c20, &d, 150000, 151000), HT_YOST_HELD);
    assert_int_equal(ht_yost_check_sample(&c20, &d, 200000, 200500), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_take_held(&c20, &hd, &hdev, &nrej), 1);
    assert_int_equal(hdev, 150000);
}

/* Yost's API reads a failure reply like any other: any non-zero status byte is a failure, and the
 * data that follows is the length the header gives (threespace 2.0.2.3 _readDataWiredProHeader). */
static void test_framer_failure_replies(void **st)
{
    (void)st;
    struct ht_yost_framer f;
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, -1);
    uint8_t b[64];
    size_t n;
    /* status 0x02 (failure, above 1), no data; a failure with 3 data bytes (F9 ED 00 = sum 0xE6, and
     * bytes that would parse as a header start); then the serial number reply */
    hex("02 00 00 00 10 8F 00 00 | 01 00 00 00 20 74 E6 03 F9 ED 00 | 00 00 00 00 30 ED 0A 04 00 00 00 0A", b, &n);
    ht_yost_framer_feed(&f, b, n);
    struct ht_yost_frame fr;
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.status, 2);
    assert_int_equal(fr.h.echo, 0x8F);
    assert_int_equal(fr.len, 0);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.status, 1);
    assert_int_equal(fr.h.echo, 0x74);
    assert_int_equal(fr.len, 3); /* the length given, read (and checksummed) */
    assert_memory_equal(fr.data, "\xF9\xED\x00", 3);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1); /* the failure's data was not taken for a frame */
    assert_int_equal(fr.h.status, 0);
    assert_int_equal(fr.h.echo, 0xED);
    assert_int_equal(ht_yost_be_u32(fr.data), 10u);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
    assert_true(f.frames == 3 && f.resyncs == 0 && f.bytes_dropped == 0);
    /* a failure whose data fails the checksum is no frame */
    ht_yost_framer_reset(&f);
    hex("01 00 00 00 20 74 E5 03 F9 ED 00", b, &n);
    ht_yost_framer_feed(&f, b, n);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
    assert_true(f.checksum_errors == 1);
}

/* A transaction (nothing streamed) knows the reply's length: a candidate header giving more is no frame
 * (Yost's "header length <= expected size"). One stray byte before the GET_HEADER reply makes a header
 * whose length is the reply's checksum byte (0x4F = 79): without the bound the framer waits for 87
 * bytes that never come and the reply is lost (review s10, finding 3). */
static void test_framer_reply_bound(void **st)
{
    (void)st;
    uint8_t b[128];
    size_t n;
    /* 00, then status 0, time stamp 0x10, echo DE, checksum 4F, length 4, data 00 00 00 4F (header 0x4F) */
    hex("00 | 00 00 00 00 10 DE 4F 04 00 00 00 4F", b, &n);
    struct ht_yost_framer f;
    struct ht_yost_frame fr;
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, -1); /* no bound (any frame): the reply waits behind */
    ht_yost_framer_feed(&f, b, n);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, -1);
    f.max_len = 4; /* what the driver's transaction sets: the data it wants */
    ht_yost_framer_feed(&f, b, n);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.echo, HT_YOST_CMD_GET_HEADER);
    assert_int_equal(fr.len, 4);
    assert_int_equal(ht_yost_be_u32(fr.data), HT_YOST_DRIVER_HEADER);
    assert_true(f.bytes_dropped == 1 && f.length_errors == 1 && f.resyncs == 1);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
    /* a reply of exactly the bound, and a failure reply (no data), still frame */
    hex("00 00 00 00 11 DE 4F 04 00 00 00 4F | 01 00 00 00 12 DE 00 00", b, &n);
    ht_yost_framer_feed(&f, b, n);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.timestamp_us, 0x11);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_int_equal(fr.h.status, 1);
    /* a dongle's transaction while packets stream: the packets (their length), then a reply behind a stray
     * byte; a packet of another length is no frame */
    struct ht_yost_slots s;
    ht_yost_slots_driver(&s);
    int sl = ht_yost_slots_data_len(&s);
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, sl);
    f.max_len = 4;
    size_t k = make_packet(&s, 1000, 0.0f, b);
    b[k++] = 0x00;
    size_t m;
    hex("00 00 00 00 13 ED 0A 04 00 00 00 0A", b + k, &m);
    k += m;
    ht_yost_framer_feed(&f, b, k);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_true(fr.h.echo == 0xFF && (int)fr.len == sl);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    assert_true(fr.h.echo == HT_YOST_CMD_SERIAL && ht_yost_be_u32(fr.data) == 10u);
    assert_int_equal(f.bytes_dropped, 1);
    /* streaming (no bound): a reply other than the bare start/stop is refused, as before */
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, sl);
    hex("00 00 00 00 13 ED 0A 04 00 00 00 0A", b, &n);
    ht_yost_framer_feed(&f, b, n);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 0);
}

/* At --rate 1 the interval is the old fixed 1 s time-order limit: jitter upwards made genuine samples
 * time-order faults (review s10, finding 5). The largest gap is max(1 s, 2 intervals + 10 ms). */
static void test_check_low_rate_gap(void **st)
{
    (void)st;
    struct ht_yost_check c = {0};
    struct ht_yost_data d = sample();
    ht_yost_check_init(&c, 1.0);
    const int64_t t[] = {0, 1000050, 2000020, 3000090, 5000100 /* one sample lost, +10 us */};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        d.gyro_rad_s[0] = 0.1f + 0.001f * (float)i;
        assert_int_equal(ht_yost_check_sample(&c, &d, t[i], t[i] + 20000), HT_YOST_REJ_NONE);
    }
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_ORDER], 0);
    assert_true(c.max_gap_us == 2010000);
    /* beyond the gap it is still a time-order fault (until the next sample confirms the jump) */
    assert_int_equal(ht_yost_check_sample(&c, &d, 7100000, 7120000), HT_YOST_REJ_TIME_ORDER);
    /* at the usual rates the limit stays 1 s */
    ht_yost_check_init(&c, 100.0);
    assert_true(c.max_gap_us == HT_YOST_TIME_MAX_GAP_US);
    ht_yost_check_init(&c, 2.0);
    assert_true(c.max_gap_us == HT_YOST_TIME_MAX_GAP_US + 10000);
}

/* The driver keeps the time-stamp unwrap across a stall's re-initialisation (only the checks start
 * afresh): past the sensor's 32-bit wrap, device time goes on increasing (review s10, finding 4; the
 * driver's side is pty_framing_wrap) */
static void test_unwrap_across_reinit(void **st)
{
    (void)st;
    struct ht_yost_unwrap u = {0};
    struct ht_yost_check c = {0};
    struct ht_yost_data d = sample();
    ht_yost_check_init(&c, 100.0);
    int64_t last = -1;
    uint32_t ts = 0xFFFFF000u;
    for (int i = 0; i < 20; i++, ts += 10000u) { /* across the wrap */
        int64_t dev = ht_yost_unwrap_push(&u, ts);
        assert_true(dev > last);
        assert_int_equal(ht_yost_check_sample(&c, &d, dev, dev + 5000), HT_YOST_REJ_NONE);
        last = dev;
    }
    assert_true(last > (int64_t)1 << 32);
    /* the stall: 2.5 s without data, the stream re-initialised (check_end + check_init, the unwrap kept) */
    ht_yost_check_end(&c);
    ht_yost_check_init(&c, 100.0);
    ts += 2500000u;
    int64_t dev = ht_yost_unwrap_push(&u, ts);
    assert_true(dev > last && dev - last < 3000000);
    assert_int_equal(ht_yost_check_sample(&c, &d, dev, dev + 5000), HT_YOST_REJ_NONE);
    /* a fresh unwrap (what the driver did) would have given a time 2^32 us earlier */
    struct ht_yost_unwrap fresh = {0};
    assert_true(ht_yost_unwrap_push(&fresh, ts) == dev - ((int64_t)1 << 32));
}

/* The reasons that make the framer rescan a checked frame (misframing) and those it consumes (a fault in
 * the content of a packet framed right: no resync, no byte dropped; review s10, finding 9) */
static void test_reject_misframed(void **st)
{
    (void)st;
    const int rescan[] = {HT_YOST_REJ_DECODE, HT_YOST_REJ_NONFINITE, HT_YOST_REJ_RANGE, HT_YOST_REJ_TINY,
                          HT_YOST_REJ_QUAT};
    const int consume[] = {HT_YOST_REJ_NONE, HT_YOST_REJ_CONFIDENCE, HT_YOST_REJ_JUMP, HT_YOST_REJ_TIME_ORDER,
                           HT_YOST_REJ_TIME_AHEAD, HT_YOST_REJ_STATUS, HT_YOST_HELD};
    for (size_t i = 0; i < sizeof rescan / sizeof rescan[0]; i++)
        assert_int_equal(ht_yost_reject_misframed(rescan[i]), 1);
    for (size_t i = 0; i < sizeof consume / sizeof consume[0]; i++)
        assert_int_equal(ht_yost_reject_misframed(consume[i]), 0);
}

/* Repeats: a stream faster than the sensor's filter carries the last sample again (same time stamp,
 * same values). Not a fault: counted apart, and only a bit-identical sample at the same time is one. */
static void test_check_repeat(void **st)
{
    (void)st;
    struct ht_yost_check c;
    memset(&c, 0, sizeof c);
    ht_yost_check_init(&c, 500.0);
    struct ht_yost_data d = sample();
    assert_int_equal(ht_yost_check_repeat(&c, &d, 1000), 0); /* nothing accepted yet */
    assert_int_equal(ht_yost_check_sample(&c, &d, 1000, 9000), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_repeat(&c, &d, 1000), 1);
    assert_int_equal(c.repeated, 1);
    struct ht_yost_data e = d;
    e.gyro_rad_s[2] = 0.001f; /* same time, other values: no repeat, and a fault */
    assert_int_equal(ht_yost_check_repeat(&c, &e, 1000), 0);
    assert_int_equal(ht_yost_check_sample(&c, &e, 1000, 9100), HT_YOST_REJ_TIME_ORDER);
    assert_int_equal(ht_yost_check_repeat(&c, &d, 1001), 0); /* same values, later: a new sample */
    /* 500 Hz streamed, 250 Hz filtered: every second packet repeats; none is a fault */
    ht_yost_check_init(&c, 500.0);
    memset(c.rejected, 0, sizeof c.rejected);
    c.repeated = 0;
    int published = 0;
    for (int k = 0; k < 400; k++) {
        int64_t host = 2000000 + 2000 * k;
        int64_t dev = 4000 * (k / 2); /* the time of the most recent sample */
        struct ht_yost_data x = d;
        x.gyro_rad_s[1] = 0.01f * (float)(k / 2);
        if (ht_yost_check_repeat(&c, &x, dev))
            continue;
        assert_int_equal(ht_yost_check_sample(&c, &x, dev, host), HT_YOST_REJ_NONE);
        published++;
    }
    assert_int_equal(published, 200);
    assert_int_equal(c.repeated, 200);
    for (int r = 0; r < HT_YOST_REJ_N; r++)
        assert_int_equal(c.rejected[r], 0);
}

/* ---- axis directions (0x74 / 0x8F): all 48 configurations ---- */

/* The protocol notes' table (5.2), in words: what each data axis is, per order code. */
static const char *const k_axis_words[6][3] = {
    {"right", "up", "forward"}, {"right", "forward", "up"}, {"up", "right", "forward"},
    {"forward", "right", "up"}, {"up", "forward", "right"}, {"forward", "up", "right"},
};

static int natural_index(const char *w)
{
    return strcmp(w, "right") == 0 ? 0 : strcmp(w, "up") == 0 ? 1 : 2; /* natural X right, Y up, Z forward */
}

/* A of the byte from the table and the masks (0x20 -X, 0x10 -Y, 0x08 -Z): data = A natural */
static void axis_matrix_from_words(uint8_t axis, double a[3][3])
{
    memset(a, 0, 9 * sizeof a[0][0]);
    const uint8_t neg[3] = {0x20, 0x10, 0x08};
    for (int i = 0; i < 3; i++)
        a[i][natural_index(k_axis_words[axis & 7][i])] = axis & neg[i] ? -1.0 : 1.0;
}

static void quat_to_matrix(const double q[4] /* x y z w */, double r[3][3])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    r[0][0] = 1 - 2 * (y * y + z * z); r[0][1] = 2 * (x * y - z * w);     r[0][2] = 2 * (x * z + y * w);
    r[1][0] = 2 * (x * y + z * w);     r[1][1] = 1 - 2 * (x * x + z * z); r[1][2] = 2 * (y * z - x * w);
    r[2][0] = 2 * (x * z - y * w);     r[2][1] = 2 * (y * z + x * w);     r[2][2] = 1 - 2 * (x * x + y * y);
}

/* the proper rotation's quaternion (x y z w) with w of the given sign (Shepperd: the largest
 * component from the diagonal, the others from the off-diagonal terms, so small ones stay exact) */
static void matrix_to_quat(double r[3][3], double wsign, double q[4])
{
    double t[4] = {1 + r[0][0] - r[1][1] - r[2][2], 1 - r[0][0] + r[1][1] - r[2][2], 1 - r[0][0] - r[1][1] + r[2][2],
                   1 + r[0][0] + r[1][1] + r[2][2]}; /* 4x^2, 4y^2, 4z^2, 4w^2 */
    int k = 0;
    for (int i = 1; i < 4; i++)
        if (t[i] > t[k])
            k = i;
    double h = 0.5 * sqrt(t[k]), f = 0.25 / h;
    double x, y, z, w;
    switch (k) {
    case 0: x = h; y = (r[0][1] + r[1][0]) * f; z = (r[0][2] + r[2][0]) * f; w = (r[2][1] - r[1][2]) * f; break;
    case 1: y = h; x = (r[0][1] + r[1][0]) * f; z = (r[1][2] + r[2][1]) * f; w = (r[0][2] - r[2][0]) * f; break;
    case 2: z = h; x = (r[0][2] + r[2][0]) * f; y = (r[1][2] + r[2][1]) * f; w = (r[1][0] - r[0][1]) * f; break;
    default: w = h; x = (r[2][1] - r[1][2]) * f; y = (r[0][2] - r[2][0]) * f; z = (r[1][0] - r[0][1]) * f; break;
    }
    double s = (w < 0) == (wsign < 0) ? 1.0 : -1.0;
    q[0] = s * x, q[1] = s * y, q[2] = s * z, q[3] = s * w;
}

/* m' = A m A^T */
static void conjugate(double a[3][3], double m[3][3], double out[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double v = 0;
            for (int k = 0; k < 3; k++)
                for (int l = 0; l < 3; l++)
                    v += a[i][k] * m[k][l] * a[j][l];
            out[i][j] = v;
        }
}

static double lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* What a sensor with axis directions A sends for the physical state n (natural axes), derived from
 * geometry alone: vectors A v; the rotation (as a matrix, and the rate as its skew matrix) conjugated,
 * A R A^T: the sensor's formulas, applied in its data axes. */
static struct ht_yost_data in_data_axes(uint8_t axis, const struct ht_yost_data *n)
{
    double a[3][3];
    axis_matrix_from_words(axis, a);
    struct ht_yost_data d = *n;
    for (int i = 0; i < 3; i++) {
        double acc = 0, mag = 0;
        for (int k = 0; k < 3; k++) {
            acc += a[i][k] * n->accel_g[k];
            mag += a[i][k] * n->mag_gauss[k];
        }
        d.accel_g[i] = (float)acc;
        d.mag_gauss[i] = (float)mag;
    }
    const float *w = n->gyro_rad_s;
    double om[3][3] = {{0, -w[2], w[1]}, {w[2], 0, -w[0]}, {-w[1], w[0], 0}}, omd[3][3];
    conjugate(a, om, omd);
    d.gyro_rad_s[0] = (float)omd[2][1];
    d.gyro_rad_s[1] = (float)omd[0][2];
    d.gyro_rad_s[2] = (float)omd[1][0];
    double q[4] = {n->quat_xyzw[0], n->quat_xyzw[1], n->quat_xyzw[2], n->quat_xyzw[3]}, r[3][3], rd[3][3], qd[4];
    quat_to_matrix(q, r);
    conjugate(a, r, rd);
    matrix_to_quat(rd, q[3], qd);
    for (int j = 0; j < 4; j++)
        d.quat_xyzw[j] = (float)qd[j];
    return d;
}

static void test_axes_all_48(void **st)
{
    (void)st;
    int n_valid = 0;
    for (int b = 0; b < 256; b++) {
        int valid = (b & 0xC0) == 0 && (b & 7) <= 5;
        assert_int_equal(ht_yost_axis_valid((uint8_t)b), valid);
        n_valid += valid;
        if (!valid) {
            struct ht_yost_data x = sample();
            double g[3], acc[3], m[3], q[4];
            int am[3][3];
            assert_int_equal(ht_yost_axis_matrix((uint8_t)b, am), HT_YOST_ERR_ARG);
            assert_int_equal(ht_yost_axes_to_natural((uint8_t)b, &x), HT_YOST_ERR_ARG);
            assert_int_equal(ht_yost_to_si_rh_axes((uint8_t)b, &x, g, acc, m, q), HT_YOST_ERR_ARG);
        }
    }
    assert_int_equal(n_valid, 48);
    /* the protocol notes' examples: 0x01 = X right, Y forward, Z up; 0x13 = X forward, Y left, Z up */
    struct ht_yost_data up = {0};
    up.accel_g[1] = 1.0f; /* gravity reaction along natural up */
    up.mag_gauss[0] = 0.5f; /* along natural right */
    ht_yost_axes_from_natural(0x01, &up);
    assert_true(up.accel_g[2] == 1.0f && up.accel_g[0] == 0 && up.accel_g[1] == 0 && up.mag_gauss[0] == 0.5f);
    up = (struct ht_yost_data){0};
    up.mag_gauss[0] = 0.5f;
    ht_yost_axes_from_natural(0x13, &up);
    assert_true(up.mag_gauss[1] == -0.5f && up.mag_gauss[0] == 0 && up.mag_gauss[2] == 0); /* right = -left */

    uint64_t seed = 99;
    int distinct_checked = 0;
    for (int b = 0; b < 64; b++) {
        uint8_t axis = (uint8_t)b;
        if (!ht_yost_axis_valid(axis))
            continue;
        double aw[3][3];
        int am[3][3];
        axis_matrix_from_words(axis, aw);
        assert_int_equal(ht_yost_axis_matrix(axis, am), HT_YOST_OK);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                assert_true(am[i][j] == (int)aw[i][j]);
        for (int trial = 0; trial < 50; trial++) {
            /* a physical state: rates, field, gravity, any orientation (w of either sign) */
            struct ht_yost_data n = sample();
            double q[4], qn = 0;
            for (int j = 0; j < 3; j++) {
                n.gyro_rad_s[j] = (float)(5.0 * lcg(&seed));
                n.accel_g[j] = (float)(2.0 * lcg(&seed));
                n.mag_gauss[j] = (float)(0.6 * lcg(&seed));
            }
            for (int j = 0; j < 4; j++) {
                q[j] = lcg(&seed);
                qn += q[j] * q[j];
            }
            for (int j = 0; j < 4; j++)
                n.quat_xyzw[j] = (float)(q[j] / sqrt(qn));
            n.confidence = (float)fabs(lcg(&seed));
            struct ht_yost_data d = in_data_axes(axis, &n);
            if (trial == 0 && axis != 0) { /* each configuration changes what the sensor sends */
                int same = memcmp(&d, &n, sizeof d) == 0;
                assert_false(same);
                distinct_checked++;
            }
            /* published = the default configuration's for the same motion */
            double g0[3], a0[3], m0[3], q0[4], g1[3], a1[3], m1[3], q1[4];
            ht_yost_to_si_rh(&n, g0, a0, m0, q0);
            assert_int_equal(ht_yost_to_si_rh_axes(axis, &d, g1, a1, m1, q1), HT_YOST_OK);
            for (int j = 0; j < 3; j++) {
                assert_true(g1[j] == g0[j]); /* exact: sign changes and permutations only */
                assert_true(a1[j] == a0[j]);
                assert_true(m1[j] == m0[j]);
            }
            for (int j = 0; j < 4; j++)
                if (fabs(q1[j] - q0[j]) > 1e-6) {
                    print_error("axis 0x%02X: quaternion component %d %.9f != %.9f\n", axis, j, q1[j], q0[j]);
                    fail();
                }
            /* the emulator's direction is the exact inverse, and agrees with the geometry */
            struct ht_yost_data e = n;
            assert_int_equal(ht_yost_axes_from_natural(axis, &e), HT_YOST_OK);
            for (int j = 0; j < 3; j++)
                assert_true(e.accel_g[j] == d.accel_g[j] && e.mag_gauss[j] == d.mag_gauss[j] &&
                            e.gyro_rad_s[j] == d.gyro_rad_s[j]);
            for (int j = 0; j < 4; j++)
                assert_true(fabs((double)e.quat_xyzw[j] - d.quat_xyzw[j]) <= 1e-6);
            assert_int_equal(ht_yost_axes_to_natural(axis, &e), HT_YOST_OK);
            assert_memory_equal(&e, &n, sizeof e);
        }
    }
    assert_int_equal(distinct_checked, 47);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_encode_commands_match_reference),
        cmocka_unit_test(test_header_decode_every_bit),
        cmocka_unit_test(test_example_packet_decodes),
        cmocka_unit_test(test_framer_table),
        cmocka_unit_test(test_framer_command_responses),
        cmocka_unit_test(test_framer_reject_finds_next),
        cmocka_unit_test(test_unwrap_and_plausible),
        cmocka_unit_test(test_check_value_reasons),
        cmocka_unit_test(test_check_stream_reasons),
        cmocka_unit_test(test_framer_failure_replies),
        cmocka_unit_test(test_check_repeat),
        cmocka_unit_test(test_framer_reply_bound),
        cmocka_unit_test(test_check_low_rate_gap),
        cmocka_unit_test(test_unwrap_across_reinit),
        cmocka_unit_test(test_reject_misframed),
        cmocka_unit_test(test_axes_all_48),
    };
    return cmocka_run_group_tests_name("yost_proto", tests, NULL, NULL);
}
