/* The 3.x protocol library against vectors that do not come from it:
 * tests/vectors/yost3_vectors.h, generated from Yost's own 3.x Python API
 * (yostlabs 2026.8.26; tests/vectors/gen_yost3_vectors.py says what each
 * table comes from). Checked here: the command table (every command's
 * parameter and output sizes and whether it streams), the command encoder
 * byte for byte, the header sizes of all 64 bit fields and the decoding of
 * every field, the settings read request encoder and parser, the read reply
 * parser (values equal to what the API decoded) and builder (bytes equal),
 * the write request parser and builder (bytes equal to what the API wrote),
 * the framer and the slot decoder on streamed packets behind garbage (the
 * same packets the API's own stream parser found, the same values). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "vectors/yost3_vectors.h"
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

static void test_command_table(void **st)
{
    (void)st;
    int in_api[256] = {0};
    for (size_t i = 0; i < N(y3v_cmd_table); i++) {
        uint8_t c = (uint8_t)y3v_cmd_table[i].num;
        in_api[c] = 1;
        if (ht_yost3_cmd_param_len(c) != y3v_cmd_table[i].in || ht_yost3_cmd_out_len(c) != y3v_cmd_table[i].out ||
            ht_yost3_cmd_streamable(c) != y3v_cmd_table[i].stream)
            print_error("command %d %s: ours (%d, %d, %d), the API's (%d, %d, %d)\n", c, y3v_cmd_table[i].name,
                        ht_yost3_cmd_param_len(c), ht_yost3_cmd_out_len(c), ht_yost3_cmd_streamable(c),
                        y3v_cmd_table[i].in, y3v_cmd_table[i].out, y3v_cmd_table[i].stream);
        assert_int_equal(ht_yost3_cmd_param_len(c), y3v_cmd_table[i].in);
        assert_int_equal(ht_yost3_cmd_out_len(c), y3v_cmd_table[i].out);
        assert_int_equal(ht_yost3_cmd_streamable(c), y3v_cmd_table[i].stream);
    }
    for (int c = 0; c < 256; c++) /* nothing the API does not know */
        if (!in_api[c]) {
            assert_int_equal(ht_yost3_cmd_param_len((uint8_t)c), -1);
            assert_int_equal(ht_yost3_cmd_out_len((uint8_t)c), -1);
        }
}

static void test_commands(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(y3v_commands); i++) {
        uint8_t v[64], out[64];
        size_t n = unhex(y3v_commands[i].hex, v, sizeof v);
        assert_true(n >= 3);
        assert_int_equal(ht_yost3_cmd_param_len(v[1]), (int)n - 3); /* the table frames the API's packet */
        size_t k = ht_yost3_encode_command(out, sizeof out, v[0], v[1], v + 2, n - 3);
        if (k != n || memcmp(out, v, n) != 0)
            print_error("%s: the encoder differs from the API\n", y3v_commands[i].what);
        assert_int_equal(k, n);
        assert_memory_equal(out, v, n);
    }
}

static void test_headers(void **st)
{
    (void)st;
    for (int b = 0; b < 64; b++)
        assert_int_equal(ht_yost3_header_size((uint8_t)b), y3v_header_size[b]);
    uint8_t v[16];
    size_t n = unhex(y3v_header_all.hex, v, sizeof v);
    struct ht_yost3_header h;
    assert_int_equal(ht_yost3_header_decode(0x3F, v, n, &h), HT_YOST3_OK);
    assert_int_equal(h.status, y3v_header_all.status);
    assert_int_equal(h.timestamp_us, y3v_header_all.timestamp);
    assert_int_equal(h.echo, y3v_header_all.echo);
    assert_int_equal(h.checksum, y3v_header_all.checksum);
    assert_int_equal(h.serial, y3v_header_all.serial);
    assert_int_equal(h.length, y3v_header_all.length);
}

static void check_value(const struct ht_yost3_kv *kv, const struct y3v_value *want)
{
    assert_string_equal(kv->key, want->key);
    switch (kv->type) {
    case HT_YOST3_T_STR:
        assert_non_null(want->s);
        assert_int_equal(kv->str_len, strlen(want->s));
        assert_memory_equal(kv->str, want->s, kv->str_len);
        break;
    case HT_YOST3_T_F32: assert_true((double)kv->f == want->f); break;
    default: assert_true(kv->u == want->u); break;
    }
}

/* rebuild a key/value frame from what was parsed */
static size_t rebuild(int start, const struct ht_yost3_kv *kv, size_t n, uint8_t *out, size_t cap)
{
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, out, cap, start);
    for (size_t i = 0; i < n; i++) {
        switch (kv[i].type) {
        case HT_YOST3_T_STR: {
            char s[HT_YOST3_STR_MAX + 1];
            memcpy(s, kv[i].str, kv[i].str_len);
            s[kv[i].str_len] = 0;
            ht_yost3_build_str(&b, kv[i].key, s);
            break;
        }
        case HT_YOST3_T_F32: ht_yost3_build_f32(&b, kv[i].key, kv[i].f); break;
        case HT_YOST3_T_ACTION: ht_yost3_build_action(&b, kv[i].key); break;
        default: ht_yost3_build_u(&b, kv[i].key, kv[i].type, kv[i].u); break;
        }
    }
    return ht_yost3_build_end(&b);
}

static void test_settings_reads(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(y3v_reads); i++) {
        uint8_t req[256], rep[256], out[256];
        size_t nq = unhex(y3v_reads[i].request, req, sizeof req), nr = unhex(y3v_reads[i].reply, rep, sizeof rep);
        char keys[256] = "";
        for (int k = 0; k < y3v_reads[i].n; k++) {
            if (k)
                strcat(keys, ";");
            strcat(keys, y3v_reads[i].v[k].key);
        }
        size_t k = ht_yost3_encode_read(out, sizeof out, HT_YOST3_START_READ_ID, keys);
        assert_int_equal(k, nq);
        assert_memory_equal(out, req, nq);
        char parsed[256];
        size_t used;
        assert_int_equal(ht_yost3_parse_read(req, nq, parsed, sizeof parsed, &used), HT_YOST3_OK);
        assert_string_equal(parsed, keys);
        assert_int_equal(used, nq);
        struct ht_yost3_kv kv[8];
        size_t nkv;
        assert_int_equal(ht_yost3_parse_read_reply(rep, nr, kv, N(kv), &nkv, &used), HT_YOST3_OK);
        assert_int_equal(used, nr);
        assert_int_equal(nkv, (size_t)y3v_reads[i].n);
        for (size_t j = 0; j < nkv; j++)
            check_value(&kv[j], &y3v_reads[i].v[j]);
        k = rebuild(HT_YOST3_BUILD_READ_REPLY_ID, kv, nkv, out, sizeof out);
        assert_int_equal(k, nr);
        assert_memory_equal(out, rep, nr);
    }
    uint8_t v[64];
    struct ht_yost3_kv kv[4];
    size_t nkv, used;
    size_t n = unhex(y3v_read_refused[0], v, sizeof v);
    assert_int_equal(ht_yost3_parse_read_reply(v, n, kv, N(kv), &nkv, &used), HT_YOST3_ERR_CHECKSUM);
    n = unhex(y3v_read_refused[1], v, sizeof v);
    assert_int_equal(ht_yost3_parse_read_reply(v, n, kv, N(kv), &nkv, &used), HT_YOST3_ERR_KEY);
}

static void test_settings_writes(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(y3v_writes); i++) {
        uint8_t w[256], out[256];
        size_t n = unhex(y3v_writes[i].hex, w, sizeof w);
        struct ht_yost3_kv kv[8];
        size_t nkv, used;
        ht_yost3_err e = ht_yost3_parse_write(w, n, kv, N(kv), &nkv, &used);
        if (e != HT_YOST3_OK)
            print_error("%s: %s\n", y3v_writes[i].what, ht_yost3_strerror(e));
        assert_int_equal(e, HT_YOST3_OK);
        assert_int_equal(used, n);
        size_t k = rebuild(w[0], kv, nkv, out, sizeof out);
        if (k != n || memcmp(out, w, n) != 0)
            print_error("%s: the builder differs from the API\n", y3v_writes[i].what);
        assert_int_equal(k, n);
        assert_memory_equal(out, w, n);
    }
    uint8_t r[8], err, ok;
    size_t n = unhex(y3v_write_reply_ok, r, sizeof r), used;
    assert_int_equal(ht_yost3_parse_write_reply(r, n, 1, 1, &err, &ok, &used), HT_YOST3_OK);
    uint8_t out[8];
    assert_int_equal(ht_yost3_encode_write_reply(out, sizeof out, 1, 0, 1), n);
    assert_memory_equal(out, r, n);
}

static void test_stream(void **st)
{
    (void)st;
    struct ht_yost3_slots s;
    assert_int_equal(ht_yost3_slots_parse(&s, "38,39,40,0,94"), HT_YOST3_OK);
    for (size_t i = 0; i < N(y3v_stream); i++) {
        uint8_t v[256];
        size_t n = unhex(y3v_stream[i].hex, v, sizeof v);
        for (size_t chunk = 1; chunk <= n; chunk += 31) {
            struct ht_yost3_framer f;
            assert_int_equal(ht_yost3_framer_init(&f, (uint8_t)y3v_stream[i].hdr, ht_yost3_slots_data_len(&s)),
                             HT_YOST3_OK);
            int found = 0;
            for (size_t p = 0; p < n; p += chunk) {
                size_t k = n - p < chunk ? n - p : chunk;
                assert_int_equal(ht_yost3_framer_feed(&f, v + p, k), k);
                struct ht_yost3_frame fr;
                while (ht_yost3_framer_next(&f, &fr)) {
                    found++;
                    assert_int_equal(fr.h.echo, HT_YOST3_ECHO_STREAM);
                    struct ht_yost3_data d;
                    assert_int_equal(ht_yost3_decode_slots(&s, fr.data, fr.len, &d), HT_YOST3_OK);
                    const double *w = y3v_stream[i].v;
                    for (int j = 0; j < 3; j++) {
                        assert_true((double)d.gyro_rad_s[j] == w[j]);
                        assert_true((double)d.accel_g[j] == w[3 + j]);
                        assert_true((double)d.mag_gauss[j] == w[6 + j]);
                    }
                    for (int j = 0; j < 4; j++)
                        assert_true((double)d.quat_xyzw[j] == w[9 + j]);
                    assert_true(d.timestamp_us == y3v_stream[i].t);
                    if (y3v_stream[i].hdr & HT_YOST3_HDR_TIMESTAMP)
                        assert_int_equal(fr.h.timestamp_us, y3v_stream[i].header_ts);
                    /* and the emulator's encoder makes the same data bytes */
                    uint8_t enc[64];
                    assert_int_equal(ht_yost3_encode_slots(&s, &d, enc, sizeof enc), fr.len);
                    assert_memory_equal(enc, fr.data, fr.len);
                }
            }
            assert_int_equal(found, y3v_stream[i].found);
            assert_int_equal(f.bytes_dropped, (uint64_t)y3v_stream[i].garbage);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_command_table), cmocka_unit_test(test_commands),
        cmocka_unit_test(test_headers),       cmocka_unit_test(test_settings_reads),
        cmocka_unit_test(test_settings_writes), cmocka_unit_test(test_stream),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
