/* Yost 3-Space 3.x protocol library: the examples of the protocol notes
 * (../shared/docs/yost-3space-v3-protocol.md sec. 2.5, 3.3, 6.1, 6.2), the
 * framer (leading garbage, split reads, bad checksums, short and over-long
 * frames), the settings frames at every truncation, the slot text. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "yost3_proto.h"

#define N(a) (sizeof(a) / sizeof((a)[0]))

static size_t unhex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = 0;
    unsigned v;
    int k;
    while (n < cap) {
        while (*s == ' ' || *s == '|')
            s++;
        if (sscanf(s, "%2x%n", &v, &k) != 1)
            break;
        out[n++] = (uint8_t)v;
        s += k;
    }
    return n;
}

/* Command packets: the notes' F7/F9 examples (sec. 1.3, 6.1, 6.2). */
static void test_commands_from_the_notes(void **st)
{
    (void)st;
    struct {
        uint8_t start, cmd;
        const char *params, *expect;
    } t[] = {
        {0xF7, 0x56, "", "F7 56 56"},
        {0xF7, 0xB5, "", "F7 B5 B5"},
        {0xF7, 0x3D, "", "F7 3D 3D"},
        {0xF9, 0x55, "", "F9 55 55"},
        {0xF9, 0x56, "", "F9 56 56"},
        {0xF9, 0x5E, "", "F9 5E 5E"},
        {0xF9, 0xAE, "", "F9 AE AE"},
        /* setTimestamp(u64 0x0102030405060708), little-endian: chk = 0x5F + 36 */
        {0xF9, 0x5F, "08 07 06 05 04 03 02 01", "F9 5F 08 07 06 05 04 03 02 01 83"},
    };
    for (size_t i = 0; i < N(t); i++) {
        uint8_t p[32], e[32], out[32];
        size_t np = unhex(t[i].params, p, sizeof p), ne = unhex(t[i].expect, e, sizeof e);
        size_t n = ht_yost3_encode_command(out, sizeof out, t[i].start, t[i].cmd, p, np);
        assert_int_equal(n, ne);
        assert_memory_equal(out, e, ne);
    }
    uint8_t out[4];
    assert_int_equal(ht_yost3_encode_command(out, sizeof out, 0xFC, 0x56, NULL, 0), 0); /* not a command start */
    assert_int_equal(ht_yost3_encode_command(out, 2, 0xF7, 0x56, NULL, 0), 0);          /* too small */
    assert_int_equal(ht_yost3_encode_command(out, sizeof out, 0xF7, 0x5F, NULL, 8), 0);  /* params NULL */
}

/* The cross-generation hazards of sec. 1.4: the parameter lengths that differ from 2.x. */
static void test_command_table_hazards(void **st)
{
    (void)st;
    assert_int_equal(ht_yost3_cmd_param_len(0x41), 1);  /* raw gyro takes a part id */
    assert_int_equal(ht_yost3_cmd_param_len(0x5F), 8);  /* setTimestamp u64 */
    assert_int_equal(ht_yost3_cmd_param_len(0xDD), 20); /* setGpsData, not set header */
    assert_int_equal(ht_yost3_cmd_param_len(0xEE), 0);  /* getLedColor */
    assert_int_equal(ht_yost3_cmd_param_len(0x61), 0);
    assert_int_equal(ht_yost3_cmd_param_len(0x3E), 7);
    assert_int_equal(ht_yost3_cmd_param_len(0xAD), -2); /* openFile: a string */
    assert_int_equal(ht_yost3_cmd_param_len(0xDF), -1); /* 2.x firmware version: not in 3.x */
    assert_int_equal(ht_yost3_cmd_param_len(0xED), -1);
    assert_int_equal(ht_yost3_cmd_out_len(94), 8);
    assert_int_equal(ht_yost3_cmd_out_len(84), -2);
    assert_true(ht_yost3_cmd_streamable(94));
    assert_true(ht_yost3_cmd_streamable(65));
    assert_false(ht_yost3_cmd_streamable(84));
    assert_false(ht_yost3_cmd_streamable(96));
}

/* sec. 2.3: every header bit, in order, little-endian; the 13-byte maximum. */
static void test_header_every_bit(void **st)
{
    (void)st;
    uint8_t b[32];
    size_t n = unhex("FE | 80 96 98 00 | 54 | 7A | 78 56 34 12 | 3C 01", b, sizeof b);
    assert_int_equal(ht_yost3_header_size(0x3F), HT_YOST3_HEADER_MAX);
    assert_int_equal(n, 13);
    struct ht_yost3_header h;
    assert_int_equal(ht_yost3_header_decode(0x3F, b, n, &h), HT_YOST3_OK);
    assert_int_equal(h.status, -2);
    assert_int_equal(h.timestamp_us, 10000000u);
    assert_int_equal(h.echo, 84);
    assert_int_equal(h.checksum, 0x7A);
    assert_int_equal(h.serial, 0x12345678u);
    assert_int_equal(h.length, 316);
    uint8_t out[16];
    assert_int_equal(ht_yost3_header_encode(&h, out, sizeof out), 13);
    assert_memory_equal(out, b, 13);
    assert_int_equal(ht_yost3_header_decode(0x3F, b, 12, &h), HT_YOST3_ERR_SHORT);
    assert_int_equal(ht_yost3_header_decode(0x40, b, n, &h), HT_YOST3_ERR_ARG); /* no bit 6 in 3.x */
    assert_int_equal(ht_yost3_header_size(0x2E), 8);
    /* one field alone lands at offset 0 */
    assert_int_equal(ht_yost3_header_decode(HT_YOST3_HDR_LENGTH, b + 11, 2, &h), HT_YOST3_OK);
    assert_int_equal(h.length, 316);
    assert_int_equal(h.echo, 0);
}

static const char *k_packet = /* sec. 3.3: header 0x2E, slots 38,39,40,0,94, t = 10 s */
    "80 96 98 00 | 54 | E8 | 3C 00 |"
    "00 00 00 00 00 00 00 3F 00 00 00 00 |"
    "00 00 00 00 00 00 80 3F 00 00 00 00 |"
    "00 00 80 3E 00 00 00 00 00 00 00 BF |"
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F |"
    "80 96 98 00 00 00 00 00";

static void test_worked_packet(void **st)
{
    (void)st;
    uint8_t b[128];
    size_t n = unhex(k_packet, b, sizeof b);
    assert_int_equal(n, 68);
    struct ht_yost3_slots s;
    assert_int_equal(ht_yost3_slots_parse(&s, "38,39,40,0,94"), HT_YOST3_OK);
    assert_int_equal(ht_yost3_slots_data_len(&s), 60);
    struct ht_yost3_header h;
    assert_int_equal(ht_yost3_header_decode(0x2E, b, n, &h), HT_YOST3_OK);
    assert_int_equal(h.echo, HT_YOST3_ECHO_STREAM);
    assert_int_equal(h.length, 60);
    assert_int_equal(ht_yost3_checksum(b + 8, 60), h.checksum);
    struct ht_yost3_data d;
    assert_int_equal(ht_yost3_decode_slots(&s, b + 8, 60, &d), HT_YOST3_OK);
    assert_true(d.has_gyro && d.has_accel && d.has_mag && d.has_quat && d.has_timestamp && !d.has_confidence);
    float g[3] = {0, 0.5f, 0}, a[3] = {0, 1, 0}, m[3] = {0.25f, 0, -0.5f}, q[4] = {0, 0, 0, 1};
    assert_memory_equal(d.gyro_rad_s, g, sizeof g);
    assert_memory_equal(d.accel_g, a, sizeof a);
    assert_memory_equal(d.mag_gauss, m, sizeof m);
    assert_memory_equal(d.quat_xyzw, q, sizeof q);
    assert_true(d.timestamp_us == 10000000u);
    /* and back: the emulator's encoder makes the same bytes */
    uint8_t out[64];
    assert_int_equal(ht_yost3_encode_slots(&s, &d, out, sizeof out), 60);
    assert_memory_equal(out, b + 8, 60);
    assert_int_equal(ht_yost3_encode_slots(&s, &d, out, 59), 0);
    assert_int_equal(ht_yost3_decode_slots(&s, b + 8, 59, &d), HT_YOST3_ERR_PROTO);
}

/* sec. 2.5, 6.1: the settings frames' examples, both ways. */
static void test_settings_examples(void **st)
{
    (void)st;
    uint8_t e[64], out[64];
    size_t ne, n;
    /* read requests */
    ne = unhex("FC 68 65 61 64 65 72 00 69", e, sizeof e);
    n = ht_yost3_encode_read(out, sizeof out, HT_YOST3_START_READ_ID, "header");
    assert_int_equal(n, ne);
    assert_memory_equal(out, e, ne);
    ne = unhex("FC 73 65 72 69 61 6C 5F 6E 75 6D 62 65 72 00 68", e, sizeof e);
    n = ht_yost3_encode_read(out, sizeof out, HT_YOST3_START_READ_ID, "serial_number");
    assert_int_equal(n, ne);
    assert_memory_equal(out, e, ne);
    char keys[64];
    size_t used;
    assert_int_equal(ht_yost3_parse_read(e, ne, keys, sizeof keys, &used), HT_YOST3_OK);
    assert_string_equal(keys, "serial_number");
    assert_int_equal(used, ne);
    /* the read reply for header = 0x2C */
    ne = unhex("E1 B5 95 C6 68 65 61 64 65 72 00 2C 00 95", e, sizeof e);
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, out, sizeof out, HT_YOST3_BUILD_READ_REPLY_ID);
    ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, 0x2C);
    n = ht_yost3_build_end(&b);
    assert_int_equal(n, ne);
    assert_memory_equal(out, e, ne);
    struct ht_yost3_kv kv[4];
    size_t nkv;
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_OK);
    assert_int_equal(nkv, 1);
    assert_int_equal(used, ne);
    assert_string_equal(kv[0].key, "header");
    assert_int_equal(kv[0].u, 0x2C);
    /* write header = 0x2E, write commit, write timestamp = 0 */
    const char *w[] = {"FD 68 65 61 64 65 72 00 2E 00 97", "FD 63 6F 6D 6D 69 74 00 00 89",
                       "FD 74 69 6D 65 73 74 61 6D 70 00 00 00 00 00 00 00 00 00 00 D4"};
    for (int i = 0; i < 3; i++) {
        ne = unhex(w[i], e, sizeof e);
        ht_yost3_build_begin(&b, out, sizeof out, HT_YOST3_START_WRITE_ID);
        if (i == 0)
            ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, 0x2E);
        else if (i == 1)
            ht_yost3_build_action(&b, "commit");
        else
            ht_yost3_build_u(&b, "timestamp", HT_YOST3_T_U64, 0);
        n = ht_yost3_build_end(&b);
        assert_int_equal(n, ne);
        assert_memory_equal(out, e, ne);
        assert_int_equal(ht_yost3_parse_write(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_OK);
        assert_int_equal(nkv, 1);
        assert_int_equal(used, ne);
    }
    /* the write reply, 1 key OK */
    ne = unhex("18 AE 2A 82 00 01 01", e, sizeof e);
    n = ht_yost3_encode_write_reply(out, sizeof out, 1, 0, 1);
    assert_int_equal(n, ne);
    assert_memory_equal(out, e, ne);
    uint8_t err, ok;
    assert_int_equal(ht_yost3_parse_write_reply(e, ne, 1, 1, &err, &ok, &used), HT_YOST3_OK);
    assert_int_equal(used, 7);
}

/* Several keys, every type, and each truncation of the frame is SHORT, never a value. */
static void test_settings_multi_and_truncated(void **st)
{
    (void)st;
    uint8_t f[256];
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, f, sizeof f, HT_YOST3_BUILD_READ_REPLY_ID);
    ht_yost3_build_u(&b, "serial_number", HT_YOST3_T_U64, 0x1100A0B0C0D0E0F1ull);
    ht_yost3_build_str(&b, "stream_slots", "38,39,40,0,94");
    ht_yost3_build_f32(&b, "stream_hz", 1000.0f);
    ht_yost3_build_u(&b, "odr_gyro", HT_YOST3_T_U32, 1000);
    ht_yost3_build_u(&b, "stream_interval", HT_YOST3_T_U64, 0); /* zeros inside values: not terminators */
    size_t n = ht_yost3_build_end(&b);
    assert_true(n > 0);
    struct ht_yost3_kv kv[8];
    size_t nkv, used;
    assert_int_equal(ht_yost3_parse_read_reply(f, n, kv, N(kv), &nkv, &used), HT_YOST3_OK);
    assert_int_equal(nkv, 5);
    assert_true(kv[0].u == 0x1100A0B0C0D0E0F1ull);
    assert_int_equal(kv[1].str_len, 13);
    assert_memory_equal(kv[1].str, "38,39,40,0,94", 13);
    assert_true(kv[2].f == 1000.0f);
    assert_int_equal(kv[3].u, 1000);
    assert_int_equal(kv[4].u, 0);
    for (size_t k = 0; k < n; k++)
        assert_int_equal(ht_yost3_parse_read_reply(f, k, kv, N(kv), &nkv, &used), HT_YOST3_ERR_SHORT);
    /* trailing bytes are not part of it */
    f[n] = 0xF9;
    assert_int_equal(ht_yost3_parse_read_reply(f, n + 1, kv, N(kv), &nkv, &used), HT_YOST3_OK);
    assert_int_equal(used, n);
    /* too many entries for the caller's array */
    assert_int_equal(ht_yost3_parse_read_reply(f, n, kv, 4, &nkv, &used), HT_YOST3_ERR_PROTO);
    /* every single bit flip of the body is caught (checksum, separator, key or length) */
    for (size_t i = 4; i < n; i++) {
        for (int bit = 0; bit < 8; bit++) {
            uint8_t g[256];
            memcpy(g, f, n);
            g[i] ^= (uint8_t)(1u << bit);
            ht_yost3_err e = ht_yost3_parse_read_reply(g, n, kv, N(kv), &nkv, &used);
            assert_int_not_equal(e, HT_YOST3_OK);
        }
    }
}

static void test_settings_errors(void **st)
{
    (void)st;
    uint8_t e[64];
    struct ht_yost3_kv kv[4];
    size_t nkv, used, ne;
    /* <KEY_ERROR> (the answer to an unknown key) */
    uint8_t f[64];
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, f, sizeof f, HT_YOST3_BUILD_READ_REPLY_ID);
    ht_yost3_build_key_error(&b);
    size_t n = ht_yost3_build_end(&b);
    assert_int_equal(ht_yost3_parse_read_reply(f, n, kv, N(kv), &nkv, &used), HT_YOST3_ERR_KEY);
    /* a key this table does not know cannot be sized: in a reply, damage (the device answers an
     * unknown key with <KEY_ERROR>), not a refusal; in a write request (emulator side), a key the
     * device does not store */
    ne = unhex("E1 B5 95 C6 66 6F 6F 00 01 00 D1", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    ne = unhex("FD 66 6F 6F 00 01 00 D1", e, sizeof e);
    assert_int_equal(ht_yost3_parse_write(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_KEY);
    /* wrong id, bad checksum, bad separator */
    ne = unhex("E1 B5 95 C7 68 65 61 64 65 72 00 2C 00 95", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    ne = unhex("E1 B5 95 C6 68 65 61 64 65 72 00 2C 00 96", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_CHECKSUM);
    ne = unhex("E1 B5 95 C6 68 65 61 64 65 72 00 2C 2C 95", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    /* a key with binary bytes, and an over-long key, are no keys */
    ne = unhex("E1 B5 95 C6 68 01 61 00 2C 00 95", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read_reply(e, ne, kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    uint8_t lk[80] = {0xE1, 0xB5, 0x95, 0xC6};
    memset(lk + 4, 'a', 60);
    assert_int_equal(ht_yost3_parse_read_reply(lk, sizeof lk, kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    /* read request: checksum, non-text, incomplete */
    ne = unhex("FC 68 65 61 64 65 72 00 6A", e, sizeof e);
    char keys[32];
    assert_int_equal(ht_yost3_parse_read(e, ne, keys, sizeof keys, &used), HT_YOST3_ERR_CHECKSUM);
    assert_int_equal(ht_yost3_parse_read(e, ne - 1, keys, sizeof keys, &used), HT_YOST3_ERR_SHORT);
    ne = unhex("FC 68 F7 00 5F", e, sizeof e);
    assert_int_equal(ht_yost3_parse_read(e, ne, keys, sizeof keys, &used), HT_YOST3_ERR_PROTO);
    assert_int_equal(ht_yost3_parse_read(e, ne, keys, 1, &used), HT_YOST3_ERR_ARG);
    /* write replies: the API's acceptance rule */
    uint8_t err, ok, w[8];
    ht_yost3_encode_write_reply(w, sizeof w, 1, 0, 2);
    assert_int_equal(ht_yost3_parse_write_reply(w, 7, 1, 2, &err, &ok, &used), HT_YOST3_OK);
    assert_int_equal(ht_yost3_parse_write_reply(w, 7, 1, 3, &err, &ok, &used), HT_YOST3_ERR_PROTO);
    assert_int_equal(ht_yost3_parse_write_reply(w, 6, 1, 2, &err, &ok, &used), HT_YOST3_ERR_SHORT);
    ht_yost3_encode_write_reply(w, sizeof w, 1, 8, 1); /* COMMIT_FS_LOCKED after one key */
    assert_int_equal(ht_yost3_parse_write_reply(w, 7, 1, 2, &err, &ok, &used), HT_YOST3_ERR_REFUSED);
    assert_int_equal(err, 8);
    assert_int_equal(ht_yost3_parse_write_reply(w, 7, 1, 1, &err, &ok, &used), HT_YOST3_ERR_PROTO);
    w[6] ^= 1;
    assert_int_equal(ht_yost3_parse_write_reply(w, 7, 1, 2, &err, &ok, &used), HT_YOST3_ERR_CHECKSUM);
    ht_yost3_encode_write_reply(w, sizeof w, 0, 0, 1); /* FB: no id */
    assert_int_equal(ht_yost3_parse_write_reply(w, 3, 0, 1, &err, &ok, &used), HT_YOST3_OK);
    assert_int_equal(used, 3);
    /* builder refusals */
    uint8_t o[16];
    ht_yost3_build_begin(&b, o, sizeof o, HT_YOST3_START_WRITE_ID);
    ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, 256); /* does not fit a u8 */
    assert_int_equal(ht_yost3_build_end(&b), 0);
    ht_yost3_build_begin(&b, o, sizeof o, HT_YOST3_START_WRITE_ID);
    ht_yost3_build_str(&b, "stream_slots", "38,39,40,0,94"); /* does not fit 16 bytes */
    assert_int_equal(ht_yost3_build_end(&b), 0);
    ht_yost3_build_begin(&b, o, sizeof o, HT_YOST3_START_WRITE_ID);
    ht_yost3_build_u(&b, "a;b", HT_YOST3_T_U8, 1);
    assert_int_equal(ht_yost3_build_end(&b), 0);
    ht_yost3_build_begin(&b, o, sizeof o, HT_YOST3_START_WRITE_ID);
    assert_int_equal(ht_yost3_build_end(&b), 0); /* no key */
}

/* A reply damaged in a key is damage, never the device's refusal (review s10, finding 1: one bit
 * flipped in a key, serial_number -> rerial_number, read as <KEY_ERROR> and configuration stopped):
 * every single bit flip of every key byte of the driver's identification reply, of the reply from
 * Yost's API (tests/vectors: serial_number) and of a <KEY_ERROR> entry is PROTO or CHECKSUM; KEY
 * only for an intact frame with <KEY_ERROR>, and a damaged checksum is seen behind <KEY_ERROR>. */
static void test_settings_key_damage(void **st)
{
    (void)st;
    uint8_t f[3][256];
    size_t n[3];
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, f[0], sizeof f[0], HT_YOST3_BUILD_READ_REPLY_ID);
    ht_yost3_build_u(&b, "serial_number", HT_YOST3_T_U64, 0x1100000012345678ull);
    ht_yost3_build_str(&b, "version_firmware", "handtrack emulator 3.x");
    ht_yost3_build_str(&b, "valid_commands", "0,6,37,38,39,40,84,85,86,94,95,96");
    ht_yost3_build_str(&b, "axis_order", "xzy");
    n[0] = ht_yost3_build_end(&b);
    assert_true(n[0] > 0);
    n[1] = unhex("E1 B5 95 C6 73 65 72 69 61 6C 5F 6E 75 6D 62 65 72 00 F1 E0 D0 C0 B0 A0 00 11 00 2A", f[1],
                 sizeof f[1]);
    ht_yost3_build_begin(&b, f[2], sizeof f[2], HT_YOST3_BUILD_READ_REPLY_ID);
    ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, 0x2C);
    ht_yost3_build_key_error(&b);
    n[2] = ht_yost3_build_end(&b);
    struct ht_yost3_kv kv[8];
    size_t nkv = 0, used = 0;
    assert_int_equal(ht_yost3_parse_read_reply(f[0], n[0], kv, N(kv), &nkv, &used), HT_YOST3_OK);
    assert_int_equal(nkv, 4);
    assert_int_equal(ht_yost3_parse_read_reply(f[1], n[1], kv, N(kv), &nkv, &used), HT_YOST3_OK);
    static const char *const keys[3][4] = {{"serial_number", "version_firmware", "valid_commands", "axis_order"},
                                            {"serial_number"},
                                            {"header", "<KEY_ERROR>"}};
    int n_flips = 0;
    for (int r = 0; r < 3; r++) {
        size_t at = 4; /* each key after the previous one */
        for (int j = 0; j < 4 && keys[r][j]; j++) {
            size_t kl = strlen(keys[r][j]);
            while (at + kl <= n[r] && memcmp(f[r] + at, keys[r][j], kl + 1) != 0)
                at++;
            assert_true(at + kl <= n[r]);
            for (size_t i = at; i < at + kl; i++) {
                for (int bit = 0; bit < 8; bit++) {
                    uint8_t g[256];
                    memcpy(g, f[r], n[r]);
                    g[i] ^= (uint8_t)(1u << bit);
                    ht_yost3_err e = ht_yost3_parse_read_reply(g, n[r], kv, N(kv), &nkv, &used);
                    if (e != HT_YOST3_ERR_PROTO && e != HT_YOST3_ERR_CHECKSUM)
                        print_error("reply %d, key %s, byte %zu bit %d: %s\n", r, keys[r][j], i - at, bit,
                                    ht_yost3_strerror(e));
                    assert_true(e == HT_YOST3_ERR_PROTO || e == HT_YOST3_ERR_CHECKSUM);
                    n_flips++;
                }
            }
            at += kl;
        }
    }
    /* 13 + 16 + 14 + 10 key bytes, 13, 6 + 11 */
    assert_int_equal(n_flips, 8 * (53 + 13 + 17));
    /* intact, <KEY_ERROR> is the device's answer (the frame's length known); behind it, a bad checksum or
     * a bad separator are damage */
    assert_int_equal(ht_yost3_parse_read_reply(f[2], n[2], kv, N(kv), &nkv, &used), HT_YOST3_ERR_KEY);
    assert_int_equal(used, n[2]);
    for (int bit = 0; bit < 8; bit++) {
        uint8_t g[256];
        memcpy(g, f[2], n[2]);
        g[n[2] - 1] ^= (uint8_t)(1u << bit);
        assert_int_equal(ht_yost3_parse_read_reply(g, n[2], kv, N(kv), &nkv, &used), HT_YOST3_ERR_CHECKSUM);
    }
    uint8_t g[256];
    memcpy(g, f[2], n[2]);
    g[n[2] - 2] = ',';
    assert_int_equal(ht_yost3_parse_read_reply(g, n[2], kv, N(kv), &nkv, &used), HT_YOST3_ERR_PROTO);
    for (size_t k = 0; k < n[2]; k++) /* and <KEY_ERROR> waits for its whole frame */
        assert_int_equal(ht_yost3_parse_read_reply(f[2], k, kv, N(kv), &nkv, &used), HT_YOST3_ERR_SHORT);
}

static void test_slots_text(void **st)
{
    (void)st;
    struct ht_yost3_slots s;
    char out[128];
    assert_int_equal(ht_yost3_slots_parse(&s, "38,39,40,45,0,94"), HT_YOST3_OK);
    size_t n = ht_yost3_slots_format(&s, out, sizeof out);
    assert_string_equal(out, "38,39,40,45,0,94,255,255,255,255,255,255,255,255,255,255");
    assert_int_equal(n, strlen(out));
    struct ht_yost3_slots d;
    ht_yost3_slots_driver(&d);
    assert_int_equal(ht_yost3_slots_data_len(&d), 64);
    assert_memory_equal(s.cmd, d.cmd, sizeof d.cmd);
    assert_int_equal(ht_yost3_slots_parse(&d, out), HT_YOST3_OK); /* the padded read-back parses back */
    assert_memory_equal(s.cmd, d.cmd, sizeof d.cmd);
    assert_int_equal(ht_yost3_slots_parse(&s, "65:0,255,45"), HT_YOST3_OK);
    assert_int_equal(s.cmd[0], 65);
    assert_int_equal(s.param[0], 0);
    assert_int_equal(s.param[2], -1);
    assert_int_equal(ht_yost3_slots_data_len(&s), 16);
    ht_yost3_slots_format(&s, out, sizeof out);
    assert_true(strncmp(out, "65:0,255,45,255", 15) == 0);
    const char *bad[] = {"", "38,", ",38", "38,,39", "abc", "256", "38;39", "1234", "65", "38:1", "84", "96",
                         "255:1", "65:256", "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0", "38 39"};
    for (size_t i = 0; i < N(bad); i++) {
        ht_yost3_slots_driver(&s);
        if (ht_yost3_slots_parse(&s, bad[i]) != HT_YOST3_ERR_PROTO)
            print_error("accepted '%s'\n", bad[i]);
        assert_int_equal(ht_yost3_slots_parse(&s, bad[i]), HT_YOST3_ERR_PROTO);
        assert_memory_equal(s.cmd, d.cmd, sizeof d.cmd); /* untouched */
    }
    assert_int_equal(ht_yost3_slots_format(&d, out, 20), 0); /* does not fit */
    /* variable-length outputs have no fixed packet length */
    assert_int_equal(ht_yost3_slots_parse(&s, "93"), HT_YOST3_OK);
    assert_int_equal(ht_yost3_slots_data_len(&s), -1);
}

/* ---- framer ---- */
static size_t make_frame(uint8_t bits, int8_t status, uint8_t echo, const uint8_t *data, size_t n, uint8_t *out)
{
    struct ht_yost3_header h = {.bits = bits, .status = status, .timestamp_us = 1234567, .echo = echo,
                                .checksum = ht_yost3_checksum(data, n), .serial = 0xCAFE, .length = (uint16_t)n};
    size_t k = ht_yost3_header_encode(&h, out, 64);
    if (n)
        memcpy(out + k, data, n);
    return k + n;
}

/* feed all bytes in chunks of `chunk`; collect the frames' echo and first data byte */
static int run_framer(struct ht_yost3_framer *f, const uint8_t *p, size_t n, size_t chunk, int *echo, int *first,
                      int max)
{
    int got = 0;
    size_t i = 0;
    while (i < n) {
        size_t k = n - i < chunk ? n - i : chunk;
        size_t a = ht_yost3_framer_feed(f, p + i, k);
        i += a;
        struct ht_yost3_frame fr;
        while (ht_yost3_framer_next(f, &fr)) {
            if (fr.h.echo == 176) /* the over-long frame of the test below: never framed */
                fail_msg("an over-long frame was returned (length %u)", fr.h.length);
            echo[got % max] = fr.h.echo; /* the last max frames */
            first[got % max] = fr.len ? fr.data[0] : -1;
            got++;
        }
    }
    return got;
}

static void test_framer_cases(void **st)
{
    (void)st;
    uint8_t pkt[128], reply[64], buf[1024];
    uint8_t data[60];
    for (int i = 0; i < 60; i++)
        data[i] = (uint8_t)(i * 7 + 1);
    const uint8_t bits = HT_YOST3_DRIVER_HEADER; /* 0x2F: 10 bytes */
    size_t np = make_frame(bits, 0, 84, data, 60, pkt);
    size_t nr = make_frame(bits, 0, 85, NULL, 0, reply);
    int echo[16], first[16];
    for (size_t chunk = 1; chunk <= 70; chunk += 23) { /* split reads: 1, 24, 47, 70 bytes a time */
        struct ht_yost3_framer f;
        assert_int_equal(ht_yost3_framer_init(&f, bits, 60), HT_YOST3_OK);
        /* garbage first, then start reply, two packets */
        size_t n = 0;
        const uint8_t garbage[] = {0x54, 0x3C, 0x00, 0xFF, 0x00, 0x54, 0x12};
        memcpy(buf, garbage, sizeof garbage);
        n += sizeof garbage;
        memcpy(buf + n, reply, nr);
        n += nr;
        memcpy(buf + n, pkt, np);
        n += np;
        memcpy(buf + n, pkt, np);
        n += np;
        int got = run_framer(&f, buf, n, chunk, echo, first, 16);
        assert_int_equal(got, 3);
        assert_int_equal(echo[0], 85);
        assert_int_equal(echo[1], 84);
        assert_int_equal(first[1], 1);
        assert_int_equal(f.bytes_dropped, sizeof garbage);
        assert_int_equal(f.resyncs, 1);
    }
    /* bad checksum: the packet is refused, the next one found */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        memcpy(buf, pkt, np);
        buf[20] ^= 0x10;
        memcpy(buf + np, pkt, np);
        int got = run_framer(&f, buf, 2 * np, 7, echo, first, 16);
        assert_int_equal(got, 1);
        assert_true(f.checksum_errors >= 1);
        assert_int_equal(f.bytes_dropped, np);
    }
    /* short: a truncated packet waits; its rest completes it */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        struct ht_yost3_frame fr;
        ht_yost3_framer_feed(&f, pkt, np - 1);
        assert_int_equal(ht_yost3_framer_next(&f, &fr), 0);
        ht_yost3_framer_feed(&f, pkt + np - 1, 1);
        assert_int_equal(ht_yost3_framer_next(&f, &fr), 1);
        assert_int_equal(fr.len, 60);
        assert_memory_equal(fr.data, data, 60);
        assert_int_equal(fr.h.timestamp_us, 1234567);
    }
    /* a packet with one byte dropped inside: refused (length, then checksum), the next one found */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        memcpy(buf, pkt, 30);
        memcpy(buf + 30, pkt + 31, np - 31);
        memcpy(buf + np - 1, pkt, np);
        memcpy(buf + 2 * np - 1, pkt, np);
        int got = run_framer(&f, buf, 3 * np - 1, 64, echo, first, 16);
        assert_int_equal(got, 2);
        assert_int_equal(first[0], 1);
    }
    /* over-long: a stream packet of another length, and any frame beyond HT_YOST3_FRAME_MAX */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        size_t nl = make_frame(bits, 0, 84, data, 59, buf);
        memcpy(buf + nl, pkt, np);
        int got = run_framer(&f, buf, nl + np, 5, echo, first, 16);
        assert_int_equal(got, 1);
        assert_true(f.length_errors >= 1);

        /* not streaming: any echo, any length up to the max; a complete frame beyond it, with a
         * good checksum, is still refused */
        ht_yost3_framer_init(&f, bits, -1);
        static uint8_t big[4096];
        size_t k = make_frame(bits, 0, 176, NULL, 0, big);
        memset(big + k, 0xFF, HT_YOST3_FRAME_MAX + 1);
        ht_yost3_put_u16(big + k - 2, HT_YOST3_FRAME_MAX + 1);
        big[k - 3] = ht_yost3_checksum(big + k, HT_YOST3_FRAME_MAX + 1);
        k += HT_YOST3_FRAME_MAX + 1;
        for (int i = 0; i < 40; i++) { /* enough bytes behind it to settle every candidate inside it */
            memcpy(big + k, reply, nr);
            k += nr;
        }
        int lens[16];
        got = run_framer(&f, big, k, 100, echo, lens, 16);
        assert_true(got >= 1);
        assert_int_equal(echo[(got - 1) % 16], 85);
        assert_true(f.length_errors >= 1);
    }
    /* while streaming, a reply to another command is refused; a failed packet (status != 0, outside
     * the checksum) is framed by its length, for the caller to count, as 2.x's framer does (before, it
     * was slid byte by byte: a resync and its bytes dropped, never counted as a rejection: review s10,
     * finding 8); a failed reply (status != 0) is framed when not streaming, for the caller to see */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        size_t n = make_frame(bits, 0, 94, data, 8, buf);
        n += make_frame(bits, -1, 84, data, 60, buf + n);
        memcpy(buf + n, pkt, np);
        n += np;
        int got = run_framer(&f, buf, n, 9, echo, first, 16);
        assert_int_equal(got, 2);
        assert_int_equal(echo[0], 84);
        assert_int_equal(echo[1], 84);
        assert_int_equal(f.bytes_dropped, f.hdr + 8); /* the reply to 94 only */
        ht_yost3_framer_init(&f, bits, 60);
        n = make_frame(bits, -1, 84, data, 60, buf);
        memcpy(buf + n, pkt, np);
        n += np;
        struct ht_yost3_frame fs;
        ht_yost3_framer_feed(&f, buf, n);
        assert_int_equal(ht_yost3_framer_next(&f, &fs), 1);
        assert_true(fs.h.status == -1 && fs.len == 60);
        assert_int_equal(ht_yost3_framer_next(&f, &fs), 1);
        assert_true(fs.h.status == 0 && fs.len == 60);
        assert_true(f.resyncs == 0 && f.bytes_dropped == 0 && f.frames == 2);
        ht_yost3_framer_init(&f, bits, -1);
        n = make_frame(bits, 1, 94, NULL, 0, buf);
        struct ht_yost3_frame fr;
        ht_yost3_framer_feed(&f, buf, n);
        assert_int_equal(ht_yost3_framer_next(&f, &fr), 1);
        assert_int_equal(fr.h.status, 1);
    }
    /* a full buffer takes no more bytes until drained */
    {
        struct ht_yost3_framer f;
        ht_yost3_framer_init(&f, bits, 60);
        uint8_t z[4096];
        memset(z, 0x55, sizeof z);
        size_t a = ht_yost3_framer_feed(&f, z, sizeof z);
        assert_int_equal(a, sizeof f.buf);
        struct ht_yost3_frame fr;
        assert_int_equal(ht_yost3_framer_next(&f, &fr), 0);
        assert_true(f.n < f.hdr);
    }
    struct ht_yost3_framer f;
    assert_int_equal(ht_yost3_framer_init(&f, 0x2B, 60), HT_YOST3_ERR_ARG); /* no echo */
    assert_int_equal(ht_yost3_framer_init(&f, 0x6C, 60), HT_YOST3_ERR_ARG); /* bit 6 */
    assert_int_equal(ht_yost3_framer_init(&f, HT_YOST3_HDR_REQUIRED, 60), HT_YOST3_OK);
    assert_int_equal(f.hdr, 4);
}

static void test_probe_lines_and_usb(void **st)
{
    (void)st;
    struct {
        const char *s;
        enum ht_yost3_line want;
    } t[] = {
        {"<KEY_ERROR>\r\n", HT_YOST3_LINE_FIRMWARE},
        {"header=44\r\n", HT_YOST3_LINE_FIRMWARE},
        {"header=44;<KEY_ERROR>;axis_order=xyz\r\n", HT_YOST3_LINE_FIRMWARE},
        {"OK", HT_YOST3_LINE_BOOTLOADER},
        {"1234567 Level:INFO boot\r\n", HT_YOST3_LINE_DEBUG},
        {"08Jan2013K25", HT_YOST3_LINE_OTHER}, /* a 2.x firmware date */
        {"", HT_YOST3_LINE_OTHER},
        {"=1", HT_YOST3_LINE_OTHER},
        {"a b=1", HT_YOST3_LINE_OTHER},
        {"header=44;", HT_YOST3_LINE_OTHER},
        {"\xF9\x55", HT_YOST3_LINE_OTHER},
    };
    for (size_t i = 0; i < N(t); i++)
        assert_int_equal(ht_yost3_classify_line(t[i].s, strlen(t[i].s)), t[i].want);
    assert_int_equal(strlen(HT_YOST3_PROBE), 8);
    for (const char *c = HT_YOST3_PROBE; *c; c++) /* no 2.x start byte */
        assert_true(strchr(":;>]", *c) == NULL && (unsigned char)*c < 0xF7);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x3010), 3);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x3180), 3);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x1010), 2);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x1100), 2);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x1000), 0);
    assert_int_equal(ht_yost3_usb_generation(0x2476, 0x2000), -1);
    assert_int_equal(ht_yost3_usb_generation(0x0483, 0x3010), -1);
    assert_true(ht_yost3_usb_serial_is_v3("1100ABCD00012345"));
    assert_true(ht_yost3_usb_serial_is_v3("1100abcd00012345"));
    assert_false(ht_yost3_usb_serial_is_v3("1234ABCD"));          /* a 2.x serial */
    assert_false(ht_yost3_usb_serial_is_v3("1100ABCD0001234"));   /* 15 */
    assert_false(ht_yost3_usb_serial_is_v3("1100ABCD000123456")); /* 17 */
    assert_false(ht_yost3_usb_serial_is_v3("1100ABCD-0012345"));
    assert_false(ht_yost3_usb_serial_is_v3(NULL));
    assert_int_equal(ht_yost3_usb_port_generation(0x2476, 0x3040, ""), 3);
    assert_int_equal(ht_yost3_usb_port_generation(0x2476, 0x1040, "1234ABCD"), 2);
    assert_int_equal(ht_yost3_usb_port_generation(0x2476, 0x1000, "1100ABCD00012345"), 3); /* bootloader, 3.x serial */
    assert_int_equal(ht_yost3_usb_port_generation(0x2476, 0x1000, "1234ABCD"), 0);         /* bootloader: probe */
    assert_int_equal(ht_yost3_usb_port_generation(0x2476, 0x2000, "1100ABCD00012345"), 0); /* unknown id: probe */
    assert_int_equal(ht_yost3_usb_port_generation(0x1234, 0x3010, ""), 0);
}

/* axis_order: the notes' examples (sec. 4), every one of the 48 signed permutations round-trips, bad text refused */
static void test_axis_order(void **st)
{
    (void)st;
    struct ht_yost3_axes a;
    const float v[3] = {0.1f, 0.2f, 0.3f};
    float o[3], b[3];
    assert_int_equal(ht_yost3_axes_parse("xyz", &a), HT_YOST3_OK);
    assert_int_equal(a.det, 1);
    assert_int_equal(ht_yost3_axes_parse("xzy", &a), HT_YOST3_OK); /* ENU: right-handed */
    assert_int_equal(a.det, -1);
    ht_yost3_axes_from_natural(&a, v, 0, o);
    assert_true(o[0] == 0.1f && o[1] == 0.3f && o[2] == 0.2f);
    ht_yost3_axes_from_natural(&a, v, 1, o);
    assert_true(o[0] == -0.1f && o[1] == -0.3f && o[2] == -0.2f);
    assert_int_equal(ht_yost3_axes_parse("zx-y", &a), HT_YOST3_OK); /* ned: right-handed */
    assert_int_equal(a.det, -1);
    assert_int_equal(ht_yost3_axes_parse("z-xy", &a), HT_YOST3_OK); /* nwu: right-handed */
    assert_int_equal(a.det, -1);
    int n = 0;
    const char *axes = "xyz";
    for (int p = 0; p < 6; p++) {
        static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
        for (int sg = 0; sg < 8; sg++) {
            char txt[8];
            int k = 0;
            for (int i = 0; i < 3; i++) {
                if (sg & (1 << i))
                    txt[k++] = '-';
                txt[k++] = axes[perm[p][i]];
            }
            txt[k] = 0;
            assert_int_equal(ht_yost3_axes_parse(txt, &a), HT_YOST3_OK);
            for (int pseudo = 0; pseudo < 2; pseudo++) {
                ht_yost3_axes_from_natural(&a, v, pseudo, o);
                ht_yost3_axes_to_natural(&a, o, pseudo, b);
                assert_memory_equal(b, v, sizeof v);
            }
            n++;
        }
    }
    assert_int_equal(n, 48);
    const char *bad[] = {"", "xy", "xyzx", "xxy", "x-y", "--xyz", "abc", "x y", "-x-y-", "xyz "};
    for (size_t i = 0; i < N(bad); i++)
        assert_int_equal(ht_yost3_axes_parse(bad[i], &a), HT_YOST3_ERR_PROTO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commands_from_the_notes),
        cmocka_unit_test(test_command_table_hazards),
        cmocka_unit_test(test_header_every_bit),
        cmocka_unit_test(test_worked_packet),
        cmocka_unit_test(test_settings_examples),
        cmocka_unit_test(test_settings_multi_and_truncated),
        cmocka_unit_test(test_settings_errors),
        cmocka_unit_test(test_settings_key_damage),
        cmocka_unit_test(test_slots_text),
        cmocka_unit_test(test_framer_cases),
        cmocka_unit_test(test_probe_lines_and_usb),
        cmocka_unit_test(test_axis_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
