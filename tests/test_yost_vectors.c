/* The Yost protocol against vectors that do not come from yost_proto:
 * tests/vectors/yost_vectors.h, generated from Yost's own 2.x Python API
 * (threespace 2.0.2.3; see tests/vectors/gen_yost_vectors.py for what each
 * vector comes from). Checked here: the command encoder, the emulator's
 * command parser (it must accept every packet: its checksum check), the
 * header decoder, the framer, the slot decoder, the emulator's packet
 * encoder (byte for byte), and the conversion to the right-handed frame,
 * every component of every vector and quaternion, against the documented
 * rule and, independently, against the geometry: a mirrored rotation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "vectors/yost_vectors.h"
#include "yost_emu.h"
#include "yost_proto.h"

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

static void test_commands(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(yv_commands); i++) {
        uint8_t v[64], out[64];
        size_t n = unhex(yv_commands[i].hex, v, sizeof v);
        int wl = v[0] == HT_YOST_START_WL || v[0] == HT_YOST_START_WL_HDR;
        size_t head = 2 + (size_t)wl;
        size_t k = ht_yost_encode_command(out, sizeof out, v[0], wl ? v[1] : 0, v[head - 1], v + head, n - head - 1);
        if (k != n || memcmp(out, v, n) != 0)
            print_error("%s: encoder differs from the API\n", yv_commands[i].what);
        assert_int_equal(k, n);
        assert_memory_equal(out, v, n);
        /* the emulator takes the API's packet as a sensor does: checksum accepted */
        struct ht_yost_emu e;
        ht_yost_emu_init(&e, 0x12345678u);
        uint8_t reply[512];
        ht_yost_emu_input(&e, v, n, 0, reply, sizeof reply);
        if (e.n_bad_checksum)
            print_error("%s: the emulator refuses the API's checksum\n", yv_commands[i].what);
        assert_int_equal(e.n_bad_checksum, 0);
        assert_int_equal(e.n_commands, wl ? 0 : 1); /* wireless packets are for a dongle: ignored */
        /* the same packet with a wrong checksum: ignored, as the sensor does, and counted */
        ht_yost_emu_init(&e, 0x12345678u);
        v[n - 1] ^= 0x5A;
        size_t nr = ht_yost_emu_input(&e, v, n, 0, reply, sizeof reply);
        assert_true(e.n_bad_checksum >= 1);
        assert_int_equal(e.n_commands, 0);
        assert_int_equal(nr, 0);
    }
}

static void test_replies(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(yv_replies); i++) {
        uint8_t v[8];
        size_t n = unhex(yv_replies[i].hex, v, sizeof v);
        unsigned long long got = n == 4 ? ht_yost_be_u32(v) : v[0];
        assert_true(got == yv_replies[i].value);
    }
}

static void nat_of(const double *nat, struct ht_yost_data *d)
{
    memset(d, 0, sizeof *d);
    d->confidence = (float)nat[0];
    for (int j = 0; j < 3; j++) {
        d->gyro_rad_s[j] = (float)nat[1 + j];
        d->accel_g[j] = (float)nat[4 + j];
        d->mag_gauss[j] = (float)nat[7 + j];
    }
    for (int j = 0; j < 4; j++)
        d->quat_xyzw[j] = (float)nat[10 + j];
    d->has_gyro = d->has_accel = d->has_mag = d->has_quat = d->has_confidence = 1;
}

static void assert_decoded(const struct ht_yost_data *d, const double *nat)
{
    const float got[14] = {d->confidence, d->gyro_rad_s[0], d->gyro_rad_s[1], d->gyro_rad_s[2], d->accel_g[0],
                           d->accel_g[1], d->accel_g[2], d->mag_gauss[0], d->mag_gauss[1], d->mag_gauss[2],
                           d->quat_xyzw[0], d->quat_xyzw[1], d->quat_xyzw[2], d->quat_xyzw[3]};
    for (int j = 0; j < 14; j++) {
        if (got[j] != (float)nat[j])
            print_error("value %d: %.9g, the API decodes %.9g\n", j, (double)got[j], nat[j]);
        assert_true(got[j] == (float)nat[j]);
    }
    assert_true(d->has_gyro && d->has_accel && d->has_mag && d->has_quat && d->has_confidence);
}

static void test_stream_decode(void **st)
{
    (void)st;
    struct ht_yost_slots s;
    ht_yost_slots_driver(&s);
    int len = ht_yost_slots_data_len(&s);
    assert_int_equal(len, 56);
    for (size_t i = 0; i < N(yv_stream); i++) {
        uint8_t p[256];
        /* header 0x47: the API's own reader decoded these bytes */
        size_t n = unhex(yv_stream[i].hdr47, p, sizeof p);
        struct ht_yost_header h;
        assert_int_equal(ht_yost_header_size(0x47), 7);
        assert_int_equal(ht_yost_header_decode(0x47, p, n, &h), HT_YOST_OK);
        assert_int_equal(h.status, 0);
        assert_int_equal(h.timestamp_us, yv_stream[i].timestamp);
        assert_int_equal(h.echo, 0xFF);
        assert_int_equal(h.length, len);
        assert_int_equal(n, 7 + (size_t)len);
        struct ht_yost_data d;
        assert_int_equal(ht_yost_decode_slots(&s, p + 7, (size_t)len, &d), HT_YOST_OK);
        assert_decoded(&d, yv_stream[i].nat);
        /* header 0x4F through the framer, whole and byte by byte, after garbage */
        n = unhex(yv_stream[i].hdr4f, p, sizeof p);
        for (size_t chunk = 1; chunk <= n; chunk = chunk == 1 ? n : n + 1) {
            struct ht_yost_framer f;
            assert_int_equal(ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, len), HT_YOST_OK);
            const uint8_t junk[3] = {0x37, 0x00, 0xFF};
            ht_yost_framer_feed(&f, junk, sizeof junk);
            int frames = 0;
            struct ht_yost_frame fr;
            for (size_t off = 0; off < n; off += chunk) {
                ht_yost_framer_feed(&f, p + off, chunk < n - off ? chunk : n - off);
                while (ht_yost_framer_next(&f, &fr)) {
                    frames++;
                    assert_int_equal(fr.h.timestamp_us, yv_stream[i].timestamp);
                    assert_int_equal(fr.h.echo, 0xFF);
                    assert_int_equal(fr.len, len);
                    assert_int_equal(ht_yost_decode_slots(&s, fr.data, fr.len, &d), HT_YOST_OK);
                    assert_decoded(&d, yv_stream[i].nat);
                }
            }
            if (frames != 1)
                print_error("stream vector %zu: %d frames (checksum 0x%02X in the vector)\n", i, frames, p[7]);
            assert_int_equal(frames, 1);
            assert_int_equal(f.checksum_errors, 0);
        }
    }
}

/* The emulator's encoder writes the API's bytes from the API's values. */
static void test_emulator_encodes(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(yv_stream); i++) {
        for (int bits = 0; bits < 2; bits++) {
            struct ht_yost_emu e;
            ht_yost_emu_init(&e, 1);
            e.header_bits = bits ? HT_YOST_DRIVER_HEADER : 0x47;
            ht_yost_slots_driver(&e.slots);
            e.streaming = e.stream_header = 1;
            struct ht_yost_data d;
            nat_of(yv_stream[i].nat, &d);
            uint8_t want[256], got[256];
            size_t nw = unhex(bits ? yv_stream[i].hdr4f : yv_stream[i].hdr47, want, sizeof want);
            size_t ng = ht_yost_emu_packet(&e, &d, yv_stream[i].timestamp, got, sizeof got);
            assert_int_equal(ng, nw);
            assert_memory_equal(got, want, nw);
        }
    }
}

static void rot(const double q[4], const double v[3], double out[3]) /* q = w, x, y, z; R(q) v */
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                      {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                      {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    for (int i = 0; i < 3; i++)
        out[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

static void test_conversion_every_component(void **st)
{
    (void)st;
    for (size_t i = 0; i < N(yv_stream); i++) {
        struct ht_yost_data d;
        nat_of(yv_stream[i].nat, &d);
        double g[3], a[3], m[3], q[4];
        ht_yost_to_si_rh(&d, g, a, m, q);
        const double got[13] = {g[0], g[1], g[2], a[0], a[1], a[2], m[0], m[1], m[2], q[0], q[1], q[2], q[3]};
        static const char *names[13] = {"gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z", "mag x",
                                        "mag y", "mag z", "q w", "q x", "q y", "q z"};
        for (int j = 0; j < 13; j++) {
            double want = yv_stream[i].rh[j];
            if (!(fabs(got[j] - want) <= 1e-12 * fmax(1.0, fabs(want))))
                print_error("vector %zu %s: %.17g, expected %.17g\n", i, names[j], got[j], want);
            assert_true(fabs(got[j] - want) <= 1e-12 * fmax(1.0, fabs(want)));
        }
        /* geometry: the natural frame is the right-handed one mirrored in z (M = diag(1, 1, -1)); the
         * converted quaternion must rotate mirrored vectors as the sensor's rotates the originals:
         * R(q_rh) M v = M R(q_nat) v, for every basis vector */
        double n = 0;
        for (int j = 0; j < 4; j++)
            n += yv_stream[i].nat[10 + j] * yv_stream[i].nat[10 + j];
        n = sqrt(n);
        const double qn[4] = {yv_stream[i].nat[13] / n, yv_stream[i].nat[10] / n, yv_stream[i].nat[11] / n,
                              yv_stream[i].nat[12] / n};
        const double qr[4] = {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
        for (int b = 0; b < 3; b++) {
            double v[3] = {b == 0, b == 1, b == 2}, mv[3] = {v[0], v[1], -v[2]}, r1[3], r2[3];
            rot(qr, mv, r1);
            rot(qn, v, r2);
            r2[2] = -r2[2];
            for (int j = 0; j < 3; j++) {
                if (fabs(r1[j] - r2[j]) > 1e-9)
                    print_error("vector %zu: the converted quaternion is not the mirrored rotation (axis %d)\n", i, b);
                assert_true(fabs(r1[j] - r2[j]) <= 1e-9);
            }
        }
        /* and the vectors are the mirrored ones (x, y, -z) in SI units; the rate a pseudo-vector (-x, -y, z) */
        for (int j = 0; j < 3; j++) {
            double s = j == 2 ? -1 : 1;
            assert_true(a[j] == (double)d.accel_g[j] * 9.80665 * s);
            assert_true(m[j] == (double)d.mag_gauss[j] * 100.0 * s);
            assert_true(g[j] == -(double)d.gyro_rad_s[j] * s);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_commands),
        cmocka_unit_test(test_replies),
        cmocka_unit_test(test_stream_decode),
        cmocka_unit_test(test_emulator_encodes),
        cmocka_unit_test(test_conversion_every_component),
    };
    return cmocka_run_group_tests_name("yost_vectors", tests, NULL, NULL);
}
