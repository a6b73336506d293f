/* The emulator's protocol state machine (tools/yost-emulator/yost_emu.c)
 * without the network: what Yost's API needs to recognise a USB unit, the
 * parameter lengths the issue found wrong, the failure byte, the battery of
 * a wireless unit refused on USB, settings read back / committed / reset,
 * the tare and the orientation representations from one sample, and the
 * streaming schedule (delay, duration, interval 0 = the filter rate). The
 * API-driven judge is tests/pty/yost_api_test.py (needs PyPI). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "yost_emu.h"
#include "yost_proto.h"

/* one command; the reply (header 0x45 unless bits given with set_header) into out */
static size_t cmd(struct ht_yost_emu *e, uint8_t start, uint8_t c, const uint8_t *p, size_t np, uint8_t *out)
{
    uint8_t pkt[300];
    size_t n = ht_yost_encode_command(pkt, sizeof pkt, start, 0, c, p, np);
    assert_true(n > 0);
    return ht_yost_emu_input(e, pkt, n, 1000, out, 1024);
}

static void setup(struct ht_yost_emu *e)
{
    ht_yost_emu_init(e, 0x11223344u);
    e->header_bits = 0x45; /* success, echo, length: [status][echo][len] data */
}

static void test_hardware_string(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    setup(&e);
    uint8_t out[1024];
    size_t n = cmd(&e, 0xF7, HT_YOST_CMD_HARDWARE, NULL, 0, out);
    assert_int_equal(n, 32);
    /* Yost's API: characters 4..23 (hardware_version[4:-8]) stripped = the unit type */
    char type[21];
    memcpy(type, out + 4, 20);
    type[20] = 0;
    for (int i = 19; i >= 0 && type[i] == ' '; i--)
        type[i] = 0;
    assert_string_equal(type, "USB");
    assert_memory_equal(out, "TSS-", 4);
}

/* The example: F7 75 <f32 F7 ED ED 00>: 0x75 has 4 parameter bytes; an emulator that read 0
 * answered the serial number hidden in them. */
static void test_params_not_commands(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    setup(&e);
    uint8_t out[1024], p[4] = {0xF7, 0xED, 0xED, 0x00};
    size_t n = cmd(&e, 0xF7, 0x75, p, 4, out);
    assert_int_equal(n, 0);
    assert_int_equal(e.n_commands, 1);
    /* every command of the table: its parameters consumed, then the serial number answered once */
    size_t nt;
    const struct ht_yost_cmd_info *t = ht_yost_cmd_table(&nt);
    for (size_t i = 0; i < nt; i++) {
        if (t[i].cmd == 0xDD || t[i].cmd == 0xE2 || t[i].cmd == 0xFF)
            continue;
        setup(&e);
        uint8_t par[64], pkt[80];
        memset(par, 0xED, sizeof par);
        size_t k = ht_yost_encode_command(pkt, sizeof pkt, 0xF9, 0, t[i].cmd, par, t[i].param_len);
        memcpy(pkt + k, "\xF9\xED\xED", 3);
        n = ht_yost_emu_input(&e, pkt, k + 3, 1000, out, sizeof out);
        assert_true(n >= 3 + 3 + 4);
        assert_int_equal(out[1], t[i].cmd);
        size_t second = 3 + out[2];
        if (out[0] != 0)
            assert_int_equal(out[2], 0); /* failure: the failure byte, no data */
        if (second + 7 != n || out[second + 1] != 0xED)
            print_error("0x%02X (%s): not its %u parameter bytes\n", t[i].cmd, t[i].name, t[i].param_len);
        assert_int_equal(second + 7, n);
        assert_int_equal(out[second + 1], 0xED);
    }
}

static void test_battery_refused(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    uint8_t out[1024];
    for (uint8_t c = 0xC9; c <= 0xCB; c++) {
        setup(&e);
        size_t n = cmd(&e, 0xF9, c, NULL, 0, out);
        assert_int_equal(n, 3);
        assert_int_not_equal(out[0], 0); /* failure */
        assert_int_equal(out[1], c);
        assert_int_equal(out[2], 0);
        assert_int_equal(cmd(&e, 0xF7, c, NULL, 0, out), 0); /* F7: silence */
        /* as a slot: refused, all slots reset (the manual's rule for an invalid slot) */
        uint8_t slots[8] = {0x00, c, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
        n = cmd(&e, 0xF9, HT_YOST_CMD_SET_SLOTS, slots, 8, out);
        assert_int_not_equal(out[0], 0);
        for (int i = 0; i < 8; i++)
            assert_int_equal(e.slots.cmd[i], 0xFF);
    }
    /* a dongle command with a parameter (0xD0: serial at logical id): consumed, refused */
    setup(&e);
    uint8_t lid = 0xED;
    size_t n = cmd(&e, 0xF9, 0xD0, &lid, 1, out);
    assert_int_equal(n, 3);
    assert_int_not_equal(out[0], 0);
}

static void test_settings(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    setup(&e);
    uint8_t out[1024], v = 2;
    assert_int_equal(cmd(&e, 0xF7, 0x9A, NULL, 0, out), 1);
    assert_int_equal(out[0], 2); /* factory +-2000 deg/s */
    v = 1;
    cmd(&e, 0xF9, 0x7D, &v, 1, out);
    assert_int_equal(out[0], 0);
    cmd(&e, 0xF7, 0x9A, NULL, 0, out);
    assert_int_equal(out[0], 1);
    v = 7; /* no such range: refused, kept */
    cmd(&e, 0xF9, 0x7D, &v, 1, out);
    assert_int_not_equal(out[0], 0);
    cmd(&e, 0xF7, 0x9A, NULL, 0, out);
    assert_int_equal(out[0], 1);
    /* commit, change, software reset (no answer): the committed value comes back */
    assert_int_equal(cmd(&e, 0xF9, HT_YOST_CMD_COMMIT, NULL, 0, out), 3);
    v = 0;
    cmd(&e, 0xF9, 0x7D, &v, 1, out);
    assert_int_equal(cmd(&e, 0xF9, 0xE2, NULL, 0, out), 0);
    cmd(&e, 0xF7, 0x9A, NULL, 0, out);
    assert_int_equal(out[0], 1);
    /* LED colour: three floats back */
    uint8_t rgb[12];
    ht_yost_put_f32(rgb, 0.25f);
    ht_yost_put_f32(rgb + 4, 0.5f);
    ht_yost_put_f32(rgb + 8, 0.75f);
    cmd(&e, 0xF7, 0xEE, rgb, 12, out);
    assert_int_equal(cmd(&e, 0xF7, 0xEF, NULL, 0, out), 12);
    assert_memory_equal(out, rgb, 12);
}

static struct ht_yost_emu_sample sample(void)
{
    struct ht_yost_emu_sample s;
    memset(&s, 0, sizeof s);
    const double a = 0.7; /* 0.7 rad about (2, 3, 6)/7: no two components alike */
    s.d.quat_xyzw[0] = (float)(sin(a / 2) * 2 / 7);
    s.d.quat_xyzw[1] = (float)(sin(a / 2) * 3 / 7);
    s.d.quat_xyzw[2] = (float)(sin(a / 2) * 6 / 7);
    s.d.quat_xyzw[3] = (float)cos(a / 2);
    s.d.accel_g[0] = 0.1f, s.d.accel_g[1] = 0.2f, s.d.accel_g[2] = -0.95f;
    s.d.gyro_rad_s[2] = 0.5f;
    s.d.mag_gauss[1] = 0.3f;
    s.temp_c = 26.0f;
    s.t_us = 5000;
    return s;
}

static void getf(const uint8_t *p, float *v, int n)
{
    for (int i = 0; i < n; i++)
        v[i] = ht_yost_be_f32(p + 4 * i);
}

static void test_orientation_and_tare(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    setup(&e);
    struct ht_yost_emu_sample s = sample();
    ht_yost_emu_set_sample(&e, &s);
    uint8_t out[1024];
    float q[4], R[9], aa[4];
    assert_int_equal(cmd(&e, 0xF7, 0x06, NULL, 0, out), 16);
    getf(out, q, 4);
    assert_memory_equal(q, s.d.quat_xyzw, 16);
    /* the matrix of the quaternion; the axis-angle of it */
    assert_int_equal(cmd(&e, 0xF7, 0x08, NULL, 0, out), 36);
    getf(out, R, 9);
    double x = q[0], y = q[1], z = q[2], w = q[3];
    assert_true(fabs(R[1] - 2 * (x * y - w * z)) < 1e-6 && fabs(R[5] - 2 * (y * z - w * x)) < 1e-6);
    assert_int_equal(cmd(&e, 0xF7, 0x09, NULL, 0, out), 16);
    getf(out, aa, 4);
    assert_true(fabs(aa[3] - 0.7) < 1e-5 && fabs(aa[0] - 2.0 / 7) < 1e-5 && fabs(aa[2] - 6.0 / 7) < 1e-5);
    /* Euler, order YXZ (factory): R = Ry(yaw) Rx(pitch) Rz(roll) -> R[1][2] = -sin(pitch) */
    assert_int_equal(cmd(&e, 0xF7, 0x07, NULL, 0, out), 12);
    float eu[3];
    getf(out, eu, 3);
    assert_true(fabs(-sin(eu[0]) - R[5]) < 1e-5);
    assert_true(fabs(atan2(R[2], R[8]) - eu[1]) < 1e-5 && fabs(atan2(R[3], R[4]) - eu[2]) < 1e-5);
    /* tare with the current orientation: tared = identity, the tare = the untared orientation */
    assert_int_equal(cmd(&e, 0xF9, 0x60, NULL, 0, out), 3);
    assert_int_equal(out[0], 0);
    assert_int_equal(cmd(&e, 0xF7, 0x00, NULL, 0, out), 16);
    getf(out, q, 4);
    assert_true(fabs(q[3]) > 1 - 1e-6);
    assert_int_equal(cmd(&e, 0xF7, 0x80, NULL, 0, out), 16);
    getf(out, q, 4);
    assert_memory_equal(q, s.d.quat_xyzw, 16);
    /* tare with a quaternion T: tared = conj(T) q (the orientation relative to the tare's; T on the
     * global side), by the Hamilton product written out here */
    const float T[4] = {0.5f, -0.5f, 0.5f, 0.5f}; /* x, y, z, w */
    uint8_t tp[16];
    for (int i = 0; i < 4; i++)
        ht_yost_put_f32(tp + 4 * i, T[i]);
    cmd(&e, 0xF9, 0x61, tp, 16, out);
    assert_int_equal(out[0], 0);
    assert_int_equal(cmd(&e, 0xF7, 0x00, NULL, 0, out), 16);
    getf(out, q, 4);
    const float *u = s.d.quat_xyzw;
    double cx = -T[0], cy = -T[1], cz = -T[2], cw = T[3];
    double want[4] = {cw * u[0] + cx * u[3] + cy * u[2] - cz * u[1], cw * u[1] - cx * u[2] + cy * u[3] + cz * u[0],
                      cw * u[2] + cx * u[1] - cy * u[0] + cz * u[3], cw * u[3] - cx * u[0] - cy * u[1] - cz * u[2]};
    for (int i = 0; i < 4; i++)
        assert_true(fabs(q[i] - want[i]) < 1e-6);
    /* F = 1.8 C + 32; linear acceleration = R accel - up */
    assert_int_equal(cmd(&e, 0xF7, 0x2C, NULL, 0, out), 4);
    assert_true(fabs(ht_yost_be_f32(out) - (26.0 * 1.8 + 32)) < 1e-4);
    /* get replies carry the sample's time stamp */
    assert_int_equal(cmd(&e, 0xF7, 0xDD, (const uint8_t[]){0, 0, 0, 0x47}, 4, out), 0);
    assert_int_equal(cmd(&e, 0xF9, 0x2D, NULL, 0, out), 7 + 4);
    assert_int_equal(ht_yost_be_u32(out + 1), 5000);
}

static void test_streaming_schedule(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    setup(&e);
    uint8_t out[1024], p[12];
    uint64_t due;
    ht_yost_put_u32(p, 10000);
    ht_yost_put_u32(p + 4, 300000);
    ht_yost_put_u32(p + 8, 200000);
    cmd(&e, 0xF9, HT_YOST_CMD_SET_TIMING, p, 12, out);
    uint8_t pkt[8];
    size_t n = ht_yost_encode_command(pkt, sizeof pkt, 0xF9, 0, HT_YOST_CMD_START_STREAM, NULL, 0);
    ht_yost_emu_input(&e, pkt, n, 1000000, out, sizeof out);
    assert_int_equal(ht_yost_emu_stream_wait(&e, 1000000), 200000);
    assert_false(ht_yost_emu_stream_due(&e, 1199999, &due)); /* the delay */
    int packets = 0;
    uint64_t first = 0, last = 0;
    for (uint64_t t = 1200000; t < 3000000; t += 500)
        while (ht_yost_emu_stream_due(&e, t, &due)) {
            if (!packets)
                first = due;
            assert_true(!packets || due == last + 10000); /* one interval apart, no duplicate */
            last = due;
            packets++;
        }
    assert_int_equal(first, 1200000);
    assert_int_equal(packets, 30); /* 300 ms of 10 ms */
    assert_false(e.streaming);     /* ended by itself */
    /* interval 0: the filter's rate, not a flood */
    ht_yost_put_u32(p, 0);
    ht_yost_put_u32(p + 4, 0xFFFFFFFFu);
    ht_yost_put_u32(p + 8, 0);
    e.filter_period_us = 4000;
    cmd(&e, 0xF9, HT_YOST_CMD_SET_TIMING, p, 12, out);
    ht_yost_emu_input(&e, pkt, n, 5000000, out, sizeof out);
    packets = 0;
    for (uint64_t t = 5000000; t < 5100000; t += 100)
        while (ht_yost_emu_stream_due(&e, t, &due))
            packets++;
    assert_int_equal(packets, 25);
    assert_true(e.streaming);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hardware_string),   cmocka_unit_test(test_params_not_commands),
        cmocka_unit_test(test_battery_refused),   cmocka_unit_test(test_settings),
        cmocka_unit_test(test_orientation_and_tare), cmocka_unit_test(test_streaming_schedule),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
