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
    /* flipped upwards by 2^14 us: ahead of the host clock by more than the slack */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + iv + 16384, host + iv), HT_YOST_REJ_TIME_AHEAD);
    /* by 2^13: within the slack, not told from jitter (documented limit) */
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 2 * iv + 8192, host + 2 * iv), HT_YOST_REJ_NONE);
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
    /* the first samples all 50 ms late, then on time: the first on time looks ahead, the next confirms it */
    ht_yost_check_init(&c, 200.0);
    t = 0;
    for (int i = 0; i < 3; i++, t += iv)
        assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 50000), HT_YOST_REJ_NONE);
    assert_int_equal(ht_yost_check_sample(&c, &d, t, t), HT_YOST_REJ_TIME_AHEAD);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t, t + 300), HT_YOST_REJ_NONE);
    t += iv;
    assert_int_equal(ht_yost_check_sample(&c, &d, t + 16384, t), HT_YOST_REJ_TIME_AHEAD); /* from the new minimum */
    assert_int_equal(c.rejected[HT_YOST_REJ_TIME_AHEAD], 3);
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
    };
    return cmocka_run_group_tests_name("yost_proto", tests, NULL, NULL);
}
