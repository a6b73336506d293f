/* The emulator's axis directions (issue #14): 0x8F answers the committed byte, 0x74 changes it for the
 * session (invalid bytes refused with the failure status), and streamed packets are in those axes. */
#include <string.h>

#include "cmocka_wrap.h"
#include "yost_emu.h"

/* one F9 command; returns the reply's frame (header 0x4F set first) */
static int command(struct ht_yost_emu *e, uint8_t cmd, const uint8_t *params, size_t np, struct ht_yost_framer *f,
                   struct ht_yost_frame *fr)
{
    uint8_t pkt[32], out[256];
    size_t n = ht_yost_encode_command(pkt, sizeof pkt, HT_YOST_START_WIRED_HDR, 0, cmd, params, np);
    size_t m = ht_yost_emu_input(e, pkt, n, 1234, out, sizeof out);
    ht_yost_framer_reset(f);
    ht_yost_framer_feed(f, out, m);
    return ht_yost_framer_next(f, fr);
}

static void test_emu_axis_commands(void **st)
{
    (void)st;
    struct ht_yost_emu e;
    ht_yost_emu_init(&e, 7);
    e.header_bits = HT_YOST_DRIVER_HEADER;
    e.axis = 0x13; /* committed (--axis-dir) */
    struct ht_yost_framer f;
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, -1);
    struct ht_yost_frame fr;
    assert_int_equal(command(&e, HT_YOST_CMD_GET_AXIS, NULL, 0, &f, &fr), 1);
    assert_true(fr.h.status == 0 && fr.len == 1 && fr.data[0] == 0x13);
    uint8_t v = 0x2D;
    assert_int_equal(command(&e, HT_YOST_CMD_SET_AXIS, &v, 1, &f, &fr), 1);
    assert_int_equal(fr.h.status, 0);
    assert_int_equal(command(&e, HT_YOST_CMD_GET_AXIS, NULL, 0, &f, &fr), 1);
    assert_int_equal(fr.data[0], 0x2D);
    v = 0x07; /* order code 7: no such configuration */
    assert_int_equal(command(&e, HT_YOST_CMD_SET_AXIS, &v, 1, &f, &fr), 1);
    assert_int_not_equal(fr.h.status, 0);
    assert_int_equal(command(&e, HT_YOST_CMD_GET_AXIS, NULL, 0, &f, &fr), 1);
    assert_int_equal(fr.data[0], 0x2D); /* unchanged */
    assert_int_equal(e.n_commits, 0);

    /* a streamed packet: in the axes set, i.e. the driver's conversion gives the natural sample back */
    struct ht_yost_slots s;
    ht_yost_slots_driver(&s);
    e.slots = s;
    e.stream_header = 1;
    struct ht_yost_data n = {0};
    n.has_gyro = n.has_accel = n.has_mag = n.has_quat = n.has_confidence = 1;
    const float g[3] = {0.5f, -1.25f, 2.0f}, a[3] = {0.1f, 0.9f, -0.3f}, m[3] = {0.2f, 0.0f, -0.45f};
    memcpy(n.gyro_rad_s, g, sizeof g);
    memcpy(n.accel_g, a, sizeof a);
    memcpy(n.mag_gauss, m, sizeof m);
    n.quat_xyzw[0] = 0.6f;
    n.quat_xyzw[3] = 0.8f;
    n.confidence = 0.5f;
    uint8_t pkt[256];
    size_t len = ht_yost_emu_packet(&e, &n, 99, pkt, sizeof pkt);
    ht_yost_framer_init(&f, HT_YOST_DRIVER_HEADER, ht_yost_slots_data_len(&s));
    ht_yost_framer_feed(&f, pkt, len);
    assert_int_equal(ht_yost_framer_next(&f, &fr), 1);
    struct ht_yost_data d;
    assert_int_equal(ht_yost_decode_slots(&s, fr.data, fr.len, &d), HT_YOST_OK);
    /* 0x2D: order ZYX (data X = forward = natural Z, data Z = right = natural X), X and Z negated */
    assert_true(d.accel_g[0] == -a[2] && d.accel_g[1] == a[1] && d.accel_g[2] == -a[0]);
    assert_int_equal(ht_yost_axes_to_natural(0x2D, &d), HT_YOST_OK);
    assert_memory_equal(d.gyro_rad_s, n.gyro_rad_s, sizeof g);
    assert_memory_equal(d.accel_g, n.accel_g, sizeof a);
    assert_memory_equal(d.mag_gauss, n.mag_gauss, sizeof m);
    assert_memory_equal(d.quat_xyzw, n.quat_xyzw, sizeof n.quat_xyzw);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_emu_axis_commands)};
    return cmocka_run_group_tests_name("yost_emu_axes", tests, NULL, NULL);
}
