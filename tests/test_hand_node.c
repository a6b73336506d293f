/* ht-hand's node (hand/node/hand_node.h) on the simulated glove's stream, encoded as the drivers do:
 * the joint angles against the simulator's truth after a calibration on command; one HAND_JOINTS per
 * time step whatever order the sensors' samples arrive in; the calibration message reproduced by a
 * second node over the same messages (a replay); hostile messages counted and without effect. */
#include "cmocka_wrap.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hand_msg.h"
#include "hand_node.h"
#include "ht_hand_calibrate_t.h"
#include "ht_hand_calibration_t.h"
#include "ht_hand_joints_t.h"
#include "ht_hand_sim.h"
#include "ht_imu_t.h"

#define DEG 57.29577951308232
#define BASE_US 1700000000000000LL /* host time of the simulator's t = 0 */
#define STEP_US 10000

/* what a node published */
struct sink {
    int64_t n_joints, n_cal, n_bad, n_gap;
    int64_t last_t;
    uint8_t last_joints[8192], cal[8192];
    int last_joints_len, cal_len;
    const double (*truth)[HT_HAND_SIM_MAX][3]; /* [sim sample][segment] */
    int64_t n_truth;
    int types[HT_HAND_SIM_MAX];
    double se[HT_JOINT_COUNT_], worst[HT_JOINT_COUNT_];
    int64_t cnt[HT_JOINT_COUNT_];
    double score_from_s;
};

static void on_pub(void *ctx, const char *chan, const void *data, int len)
{
    struct sink *k = ctx;
    if (strcmp(chan, "HAND_CALIBRATION") == 0) {
        assert_true(len <= (int)sizeof k->cal);
        memcpy(k->cal, data, (size_t)len);
        k->cal_len = len;
        k->n_cal++;
        return;
    }
    assert_string_equal(chan, "HAND_JOINTS");
    ht_hand_joints_t m;
    assert_true(ht_hand_joints_t_decode(data, 0, len, &m) >= 0);
    if (ht_hand_msg_check(&m))
        k->n_bad++;
    if (k->n_joints && m.utime != k->last_t + STEP_US)
        k->n_gap++; /* a step missing or twice */
    k->last_t = m.utime;
    k->n_joints++;
    assert_true(len <= (int)sizeof k->last_joints);
    memcpy(k->last_joints, data, (size_t)len);
    k->last_joints_len = len;
    /* the truth at the step's time: the simulator's sample at or before it */
    double t_s = (double)(m.utime - BASE_US) * 1e-6;
    int64_t idx = (m.utime - BASE_US) / 5000;
    if (k->truth && t_s >= k->score_from_s && idx < k->n_truth)
        for (int i = 1; i < m.n_segments; i++) {
            int jt = m.joint[i], na = jt == HT_JOINT_HINGE ? 1 : 2;
            for (int a = 0; a < na; a++) {
                double e = fabs(m.angle_rad[3 * i + a] - k->truth[idx][i][a]) * DEG;
                k->se[jt] += e * e;
                k->cnt[jt]++;
                if (e > k->worst[jt])
                    k->worst[jt] = e;
            }
        }
    ht_hand_joints_t_decode_cleanup(&m);
}

static uint64_t g_rng = 88172645463325252ULL, g_junk = 1;
static uint64_t xs(uint64_t *r)
{
    *r ^= *r << 13, *r ^= *r >> 7, *r ^= *r << 17;
    return *r;
}
static uint64_t rnd(void) { return xs(&g_rng); }
static uint64_t junk_rnd(void) { return xs(&g_junk); } /* the hostile bytes: the stream's order stays the same */

struct stream {
    int n_seg;
    int64_t n; /* sim samples */
    struct ht_hand_sim_sample *s;
    double (*truth)[HT_HAND_SIM_MAX][3];
};

static void make_stream(struct stream *st, int n_seg, double seconds, uint64_t seed)
{
    struct ht_hand_sim_params p;
    ht_hand_sim_params_default(&p);
    p.n_segments = n_seg;
    p.seed = seed;
    static struct ht_hand_sim sim;
    assert_int_equal(ht_hand_sim_init(&sim, &p), 0);
    st->n_seg = n_seg;
    st->n = (int64_t)(seconds * p.rate_hz);
    st->s = malloc((size_t)st->n * sizeof *st->s);
    st->truth = malloc((size_t)st->n * sizeof *st->truth);
    assert_non_null(st->s);
    assert_non_null(st->truth);
    for (int64_t k = 0; k < st->n; k++) {
        ht_hand_sim_next(&sim, &st->s[k]);
        memcpy(st->truth[k], st->s[k].angle_true_rad, sizeof st->truth[k]);
    }
}

static void free_stream(struct stream *st)
{
    free(st->s);
    free(st->truth);
}

static const char *const glove_sensors[] = {"HAND",    "THUMB1",  "THUMB2",  "THUMB3", "INDEX1", "INDEX2",
                                            "INDEX3",  "MIDDLE1", "MIDDLE2", "MIDDLE3", "RING1", "RING2",
                                            "RING3",   "LITTLE1", "LITTLE2", "LITTLE3"};

static const char *sensor_name(int n_seg, int i) { return n_seg == 2 ? (i ? "INDEX" : "HAND") : glove_sensors[i]; }

static struct ht_hand_node *new_node(int n_seg, struct sink *k)
{
    struct ht_hand_node_cfg c;
    ht_hand_node_cfg_default(&c);
    c.n_segments = n_seg == 2 ? ht_hand_model_paper(c.defs, HT_HAND_MAX_SEGMENTS)
                              : ht_hand_model_glove16(c.defs, HT_HAND_MAX_SEGMENTS);
    char msg[256];
    struct ht_hand_node *n = ht_hand_node_create(&c, on_pub, k, msg, sizeof msg);
    if (!n)
        fail_msg("%s", msg);
    return n;
}

static int encode_imu(const struct stream *st, int64_t k, int i, int64_t utime, uint8_t *buf, int cap)
{
    const struct ht_sim_sample *x = &st->s[k].imu[i];
    ht_imu_t m = {.utime = utime, .device_utime = -1, .seq = k, .sensor = (char *)sensor_name(st->n_seg, i),
                  .has_mag = 1};
    memcpy(m.gyro_rad_s, x->gyro_rad_s, sizeof m.gyro_rad_s);
    memcpy(m.accel_m_s2, x->accel_m_s2, sizeof m.accel_m_s2);
    memcpy(m.mag_ut, x->mag_ut, sizeof m.mag_ut);
    return ht_imu_t_encode(buf, 0, cap, &m);
}

static void feed_cmd(struct ht_hand_node *n, double flex_s, double pose_s)
{
    uint8_t buf[256];
    ht_hand_calibrate_t c = {.utime = 1, .sender = "test", .flex_s = flex_s, .pose_s = pose_s};
    int len = ht_hand_calibrate_t_encode(buf, 0, sizeof buf, &c);
    ht_hand_node_feed(n, "HAND_CALIBRATE", buf, len);
}

/* Feeds the stream as a bus would: each sensor's host stamp is its sample time plus its own
 * latency (0-3 ms) and jitter (0-2 ms, never reordering one sensor's samples), and the samples of
 * 25 ms blocks arrive in a shuffled order across sensors. The command arrives at cmd_s. hostile: a
 * hostile message before every 50th sample. */
static void run(struct ht_hand_node *n, const struct stream *st, double cmd_s, int hostile, uint64_t seed)
{
    g_rng = seed;
    enum { BLOCK = 5 };
    int64_t lat[HT_HAND_SIM_MAX];
    for (int i = 0; i < st->n_seg; i++)
        lat[i] = (int64_t)(rnd() % 3000);
    int cmd_sent = 0;
    struct item { int64_t k; int i; } items[BLOCK * HT_HAND_SIM_MAX];
    static uint8_t buf[1024];
    int64_t count = 0;
    for (int64_t k0 = 0; k0 < st->n; k0 += BLOCK) {
        int m = 0;
        for (int64_t k = k0; k < k0 + BLOCK && k < st->n; k++)
            for (int i = 0; i < st->n_seg; i++)
                items[m++] = (struct item){k, i};
        for (int a = m - 1; a > 0; a--) { /* shuffle, then restore each sensor's own order */
            int b = (int)(rnd() % (uint64_t)(a + 1));
            struct item t = items[a];
            items[a] = items[b];
            items[b] = t;
        }
        for (int i = 0; i < st->n_seg; i++) {
            int64_t next = k0;
            for (int a = 0; a < m; a++)
                if (items[a].i == i)
                    items[a].k = next++;
        }
        for (int a = 0; a < m; a++) {
            const int64_t k = items[a].k;
            const int i = items[a].i;
            if (!cmd_sent && (double)st->s[k].t_us * 1e-6 >= cmd_s) {
                feed_cmd(n, 8.0, 2.5);
                cmd_sent = 1;
            }
            int64_t utime = BASE_US + st->s[k].t_us + lat[i] + (int64_t)(rnd() % 2000);
            int len = encode_imu(st, k, i, utime, buf, sizeof buf);
            assert_true(len > 0);
            if (hostile && ++count % 50 == 0) {
                uint8_t junk[300];
                for (size_t j = 0; j < sizeof junk; j++)
                    junk[j] = (uint8_t)junk_rnd();
                switch ((count / 50) % 9) {
                case 0: ht_hand_node_feed(n, "IMU_HAND", junk, (int)(junk_rnd() % sizeof junk)); break;
                case 1: ht_hand_node_feed(n, "IMU_INDEX", buf, len / 2); break; /* truncated */
                case 2: ht_hand_node_feed(n, "HAND_CALIBRATE", junk, 20); break;
                case 3: ht_hand_node_feed(n, "IMU_NOBODY", buf, len); break;
                case 4: { /* a NaN sample (as an older stamp: the node must not take it as the newest) */
                    ht_imu_t x = {.utime = utime - 1, .device_utime = -1, .sensor = "HAND"};
                    x.gyro_rad_s[0] = NAN;
                    x.accel_m_s2[2] = 9.81;
                    uint8_t b2[512];
                    int l2 = ht_imu_t_encode(b2, 0, sizeof b2, &x);
                    ht_hand_node_feed(n, "IMU_HAND", b2, l2);
                    break;
                }
                case 5: { /* a sample of another sensor on this channel */
                    char chan[32];
                    snprintf(chan, sizeof chan, "IMU_%s", sensor_name(st->n_seg, (i + 1) % st->n_seg));
                    ht_hand_node_feed(n, chan, buf, len);
                    break;
                }
                case 6: { /* a command with windows out of range */
                    uint8_t b2[128];
                    ht_hand_calibrate_t c = {.sender = "test", .flex_s = NAN, .pose_s = 1};
                    ht_hand_node_feed(n, "HAND_CALIBRATE", b2, ht_hand_calibrate_t_encode(b2, 0, sizeof b2, &c));
                    break;
                }
                case 7: { /* a good sample from an hour ahead: it must not stop HAND (nor the grid) */
                    ht_imu_t x = {.utime = utime + 3600000000LL, .device_utime = -1, .sensor = "HAND"};
                    x.accel_m_s2[2] = 9.81;
                    uint8_t b2[512];
                    int l2 = ht_imu_t_encode(b2, 0, sizeof b2, &x);
                    ht_hand_node_feed(n, "IMU_HAND", b2, l2);
                    break;
                }
                default: ht_hand_node_feed(n, "IMU_HAND", NULL, 0); break;
                }
            }
            char chan[32];
            snprintf(chan, sizeof chan, "IMU_%s", sensor_name(st->n_seg, i));
            ht_hand_node_feed(n, chan, buf, len);
        }
    }
}

static void test_paper_live_angles(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 70.0, 5);
    static struct sink k;
    memset(&k, 0, sizeof k);
    k.truth = (const double(*)[HT_HAND_SIM_MAX][3])st.truth;
    k.n_truth = st.n;
    k.score_from_s = 16.0;
    struct ht_hand_node *n = new_node(2, &k);
    run(n, &st, 3.0, 0, 7);
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(n, &s);
    assert_int_equal(k.n_cal, 1);
    assert_true(ht_hand_node_calibrated(n));
    ht_hand_calibration_t cal;
    assert_true(ht_hand_calibration_t_decode(k.cal, 0, k.cal_len, &cal) >= 0);
    assert_int_equal(cal.status, HT_HAND_CALIBRATION_T_STATUS_OK);
    assert_int_equal(cal.has_axis[1], 1);
    /* the calibration ends 8 + 2.5 s after the step following the command */
    double end_s = (double)(cal.utime - BASE_US) * 1e-6;
    assert_true(end_s > 13.4 && end_s < 13.6);
    ht_hand_calibration_t_decode_cleanup(&cal);
    /* one HAND_JOINTS per step from the calibration's end to the last step */
    assert_int_equal(k.n_gap, 0);
    assert_int_equal(k.n_bad, 0);
    assert_int_equal(k.n_joints, s.n_published);
    int64_t want = (k.last_t - (BASE_US + (int64_t)(end_s * 1e6 + 0.5))) / STEP_US + 1;
    assert_true(llabs(k.n_joints - want) <= 1);
    assert_true(k.n_joints > 5000);
    assert_int_equal(s.n_out_of_order, 0);
    assert_int_equal(s.n_decode_errors, 0);
    double rmse = sqrt(k.se[HT_JOINT_2DOF] / (double)k.cnt[HT_JOINT_2DOF]);
    print_message("paper, 70 s, from 16 s: MCP RMSE %.2f deg (worst %.1f), %lld HAND_JOINTS\n", rmse,
                  k.worst[HT_JOINT_2DOF], (long long)k.n_joints);
    assert_true(rmse < 4.0);
    ht_hand_node_destroy(n);
    free_stream(&st);
}

static void test_glove_live_angles(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 16, 60.0, 2);
    static struct sink k;
    memset(&k, 0, sizeof k);
    k.truth = (const double(*)[HT_HAND_SIM_MAX][3])st.truth;
    k.n_truth = st.n;
    k.score_from_s = 20.0;
    struct ht_hand_node *n = new_node(16, &k);
    run(n, &st, 3.0, 0, 11);
    assert_int_equal(k.n_cal, 1);
    assert_int_equal(k.n_gap, 0);
    assert_int_equal(k.n_bad, 0);
    double hinge = sqrt(k.se[HT_JOINT_HINGE] / (double)k.cnt[HT_JOINT_HINGE]);
    double dof2 = sqrt(k.se[HT_JOINT_2DOF] / (double)k.cnt[HT_JOINT_2DOF]);
    print_message("glove16, 60 s, from 20 s: hinge RMSE %.2f deg, 2dof %.2f deg, %lld HAND_JOINTS\n", hinge, dof2,
                  (long long)k.n_joints);
    assert_true(hinge < 3.0);
    assert_true(dof2 < 6.0);
    ht_hand_node_destroy(n);
    free_stream(&st);
}

/* A replay: a second node over the same messages publishes the same calibration and the same last
 * HAND_JOINTS, byte for byte; and hostile messages in between change nothing but the counters. */
static void test_replay_and_hostile(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 25.0, 9);
    static struct sink a, b, c;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    memset(&c, 0, sizeof c);
    struct ht_hand_node *na = new_node(2, &a), *nb = new_node(2, &b), *nc = new_node(2, &c);
    run(na, &st, 3.0, 0, 21);
    run(nb, &st, 3.0, 0, 21);
    run(nc, &st, 3.0, 1, 21);
    assert_int_equal(a.n_cal, 1);
    assert_int_equal(b.n_cal, 1);
    assert_int_equal(a.cal_len, b.cal_len);
    assert_memory_equal(a.cal, b.cal, (size_t)a.cal_len);
    assert_int_equal(a.last_joints_len, b.last_joints_len);
    assert_memory_equal(a.last_joints, b.last_joints, (size_t)a.last_joints_len);
    assert_int_equal(a.n_joints, b.n_joints);
    /* the hostile run: the same outputs, the bad messages counted */
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(nc, &s);
    print_message("hostile: %lld undecodable, %lld unknown sensor, %lld rejected, %lld out of order, %lld ahead, "
                  "%lld bad commands\n",
                  (long long)s.n_decode_errors, (long long)s.n_unknown_sensor, (long long)s.n_rejected,
                  (long long)s.n_out_of_order, (long long)s.n_ahead, (long long)s.n_bad_commands);
    assert_true(s.n_decode_errors > 0);
    assert_true(s.n_unknown_sensor > 0);
    assert_true(s.n_rejected + s.n_out_of_order > 0);
    assert_true(s.n_bad_commands > 0);
    assert_true(s.n_ahead > 0);
    assert_int_equal(c.n_cal, 1);
    assert_int_equal(c.cal_len, a.cal_len);
    assert_memory_equal(c.cal, a.cal, (size_t)a.cal_len);
    assert_int_equal(c.n_joints, a.n_joints);
    assert_memory_equal(c.last_joints, a.last_joints, (size_t)a.last_joints_len);
    ht_hand_node_destroy(na);
    ht_hand_node_destroy(nb);
    ht_hand_node_destroy(nc);
    free_stream(&st);
}

/* A sensor that stops: its segment loses FLAG_VALID, the steps go on (the others' wait is bounded). */
static void test_stale_sensor(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 20.0, 4);
    static struct sink k;
    memset(&k, 0, sizeof k);
    struct ht_hand_node *n = new_node(2, &k);
    uint8_t buf[1024];
    int cmd = 0;
    for (int64_t j = 0; j < st.n; j++) {
        double t = (double)st.s[j].t_us * 1e-6;
        if (!cmd && t >= 3.0)
            feed_cmd(n, 8, 2.5), cmd = 1;
        for (int i = 0; i < 2; i++) {
            if (i == 1 && t > 16.0)
                continue; /* INDEX goes silent at 16 s */
            int len = encode_imu(&st, j, i, BASE_US + st.s[j].t_us + 1, buf, sizeof buf);
            ht_hand_node_feed(n, i ? "IMU_INDEX" : "IMU_HAND", buf, len);
        }
    }
    ht_hand_joints_t m;
    assert_true(ht_hand_joints_t_decode(k.last_joints, 0, k.last_joints_len, &m) >= 0);
    assert_true(m.flags[0] & HT_HAND_FLAG_VALID);
    assert_false(m.flags[1] & HT_HAND_FLAG_VALID);
    ht_hand_joints_t_decode_cleanup(&m);
    double last_s = (double)(k.last_t - BASE_US) * 1e-6;
    assert_true(last_s > 19.8); /* the steps went on without INDEX */
    assert_int_equal(k.n_gap, 0);
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(n, &s);
    assert_true(s.n_stale > 0);
    ht_hand_node_destroy(n);
    free_stream(&st);
}

/* The host clock steps an hour ahead for every sensor: refused for a while (one hostile stamp must not
 * stop a sensor), then taken; the steps go on in the new time. */
static void test_clock_jump(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 30.0, 6);
    static struct sink k;
    memset(&k, 0, sizeof k);
    struct ht_hand_node *n = new_node(2, &k);
    uint8_t buf[1024];
    const int64_t jump = 3600000000LL;
    for (int64_t j = 0; j < st.n; j++) {
        double t = (double)st.s[j].t_us * 1e-6;
        if (j == 600)
            feed_cmd(n, 8, 2.5);
        for (int i = 0; i < 2; i++) {
            int len = encode_imu(&st, j, i, BASE_US + st.s[j].t_us + 1 + (t >= 20.0 ? jump : 0), buf, sizeof buf);
            ht_hand_node_feed(n, i ? "IMU_INDEX" : "IMU_HAND", buf, len);
        }
    }
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(n, &s);
    print_message("clock jump: %lld refused as ahead, %lld skipped steps, last step %.1f s after the jump\n",
                  (long long)s.n_ahead, (long long)s.n_skipped_steps, (double)(k.last_t - BASE_US - jump) * 1e-6);
    assert_true(s.n_ahead > 0 && s.n_ahead < 2 * 400);
    assert_true(k.last_t > BASE_US + jump + 25000000); /* stepping in the new time */
    ht_hand_node_destroy(n);
    free_stream(&st);
}

/* Before a calibration nothing is published; a failed calibration says so and changes nothing. */
static void test_uncalibrated(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 6.0, 3);
    static struct sink k;
    memset(&k, 0, sizeof k);
    struct ht_hand_node *n = new_node(2, &k);
    uint8_t buf[1024];
    for (int64_t j = 0; j < st.n; j++)
        for (int i = 0; i < 2; i++) {
            int len = encode_imu(&st, j, i, BASE_US + st.s[j].t_us + 1, buf, sizeof buf);
            ht_hand_node_feed(n, i ? "IMU_INDEX" : "IMU_HAND", buf, len);
        }
    assert_int_equal(k.n_joints, 0);
    assert_false(ht_hand_node_calibrated(n));
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(n, &s);
    assert_true(s.n_steps > 500);
    ht_hand_node_destroy(n);
    free_stream(&st);
}

/* The reference pose must be held still: a pose taken while the hand moves fails, names a sensor
 * that moved and leaves the node uncalibrated; the same pose window over the simulator's still start
 * passes (the limits are not so tight that a resting hand fails). Catches a stillness check that is
 * missing, inverted, or computed without removing the gyro's bias (the simulated sensors have one). */
static void test_pose_must_be_still(void **st_)
{
    (void)st_;
    struct stream st;
    make_stream(&st, 2, 24.0, 11);
    for (int64_t j = 0; j < st.n; j++) /* a cheap gyro's bias, 0.1 rad/s on each axis: still is still */
        for (int i = 0; i < 2; i++)
            for (int a = 0; a < 3; a++)
                st.s[j].imu[i].gyro_rad_s[a] += 0.1;
    for (int still = 1; still >= 0; still--) {
        static struct sink k;
        memset(&k, 0, sizeof k);
        struct ht_hand_node *n = new_node(2, &k);
        uint8_t buf[1024];
        double cmd_s = still ? 0.3 : 18.0; /* the simulator: flat 0-3 s; moving from 14 s */
        int sent = 0;
        for (int64_t j = 0; j < st.n; j++) {
            if (!sent && st.s[j].t_us >= (int64_t)(cmd_s * 1e6)) {
                feed_cmd(n, 0, 2.0);
                sent = 1;
            }
            for (int i = 0; i < 2; i++) {
                int len = encode_imu(&st, j, i, BASE_US + st.s[j].t_us + 1, buf, sizeof buf);
                ht_hand_node_feed(n, i ? "IMU_INDEX" : "IMU_HAND", buf, len);
            }
        }
        assert_int_equal(k.n_cal, 1);
        ht_hand_calibration_t cal;
        assert_true(ht_hand_calibration_t_decode(k.cal, 0, k.cal_len, &cal) >= 0);
        if (still) {
            assert_int_equal(cal.status, HT_HAND_CALIBRATION_T_STATUS_OK);
            assert_null(strstr(cal.message, "moved"));
            assert_true(ht_hand_node_calibrated(n));
        } else {
            assert_int_equal(cal.status, HT_HAND_CALIBRATION_T_STATUS_FAILED);
            assert_non_null(strstr(cal.message, "moved during the pose"));
            assert_true(strstr(cal.message, "HAND") || strstr(cal.message, "INDEX"));
            assert_false(ht_hand_node_calibrated(n));
            assert_int_equal(k.n_joints, 0);
        }
        struct ht_hand_node_stats s;
        ht_hand_node_get_stats(n, &s);
        assert_int_equal(s.n_calibration_failures, still ? 0 : 1);
        ht_hand_calibration_t_decode_cleanup(&cal);
        ht_hand_node_destroy(n);
    }
    free_stream(&st);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_live_angles), cmocka_unit_test(test_glove_live_angles),
        cmocka_unit_test(test_replay_and_hostile), cmocka_unit_test(test_stale_sensor),
        cmocka_unit_test(test_uncalibrated),  cmocka_unit_test(test_clock_jump),
        cmocka_unit_test(test_pose_must_be_still),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
