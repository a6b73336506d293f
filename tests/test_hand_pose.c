/* HAND_POSE (filter/filter_node.c) against the simulator's truth, and
 * ht_filter_ref_to_enu against a frame built independently.
 *
 * The simulator is the emulator's motion and sensor model (TRUTH_<SENSOR> is
 * its q_true): both segments start at identity in one world frame whose axes
 * are ENU (gravity along +z, field (0, 22, -42) uT: north +y), the index
 * 0.37 s out of step with the hand, as ht-sim-log and the demo run them; each
 * sensor is mounted turned on its segment (mount()), so that neither starts in
 * the ENU frame and ref_to_enu is not the identity. The
 * node is fed encoded IMU_HAND / IMU_INDEX messages (ht_filter_node_feed) and
 * publishes on an in-process LCM (memq://): no network.
 * Truth: q_hand = q_true_hand, q_index = q_true_index (the ENU frame),
 * q_index_rel_hand = q_true_hand* (x) q_true_index (index vectors into the
 * hand frame), flexion = angle between the first published relative pose's
 * truth and the current one. */
#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "filter_node.h"
#include "ht_filter.h"
#include "ht_hand_pose_t.h"
#include "ht_imu_t.h"
#include "ht_quat.h"
#include "ht_sim.h"

#define DEG 57.29577951308232
#define N_STEPS 12000 /* 120 s at 100 Hz: the whole script once, and more */

struct truth_hist {
    double qh[N_STEPS][4], qi[N_STEPS][4];
};

struct pose_check {
    const struct truth_hist *tr;
    int n, have_rel0;
    double rel0_true[4];
    double se_hand, se_index, se_rel, se_rel_swapped, se_flex, max_rel;
    int n_invalid;
};

static void on_pose(const lcm_recv_buf_t *rb, const char *chan, const ht_hand_pose_t *m, void *user)
{
    (void)rb;
    (void)chan;
    struct pose_check *c = user;
    assert_true(m->hand_seq >= 0 && m->hand_seq < N_STEPS && m->index_seq >= 0 && m->index_seq < N_STEPS);
    const double *qh = c->tr->qh[m->hand_seq], *qi = c->tr->qi[m->index_seq];
    double hc[4], rel[4], rel_sw[4];
    ht_qconj(qh, hc);
    ht_qmul(hc, qi, rel);
    ht_qmul(qi, hc, rel_sw); /* the other order: what a swapped product would be near */
    if (!c->have_rel0) {
        memcpy(c->rel0_true, rel, sizeof rel);
        c->have_rel0 = 1;
    }
    if (!m->valid) {
        c->n_invalid++;
        return;
    }
    double eh = ht_qangle(m->q_hand_wxyz, qh) * DEG, ei = ht_qangle(m->q_index_wxyz, qi) * DEG;
    double er = ht_qangle(m->q_index_rel_hand_wxyz, rel) * DEG;
    double es = ht_qangle(m->q_index_rel_hand_wxyz, rel_sw) * DEG;
    double ef = (m->flexion_rad - ht_qangle(c->rel0_true, rel)) * DEG;
    c->se_hand += eh * eh;
    c->se_index += ei * ei;
    c->se_rel += er * er;
    c->se_rel_swapped += es * es;
    c->se_flex += ef * ef;
    if (er > c->max_rel)
        c->max_rel = er;
    c->n++;
}

/* The sensor mounted turned by q_mount on its segment: it measures the segment's vectors in its own
 * frame, q_mount* v q_mount, and its true orientation is q_true (x) q_mount. A start orientation that
 * is not the ENU frame: the reference frame (the sensor at start) is not ENU, and ref_to_enu matters. */
static void mount(struct ht_sim_sample *s, const double q_mount[4])
{
    double q[4];
    ht_qrotate_inv(q_mount, s->gyro_rad_s, s->gyro_rad_s);
    ht_qrotate_inv(q_mount, s->accel_m_s2, s->accel_m_s2);
    ht_qrotate_inv(q_mount, s->mag_ut, s->mag_ut);
    ht_qmul(s->q_true_wxyz, q_mount, q);
    memcpy(s->q_true_wxyz, q, sizeof q);
}

static void feed(struct ht_filter_node *node, const char *sensor, int64_t seq, const struct ht_sim_sample *s)
{
    ht_imu_t m = {0};
    m.utime = 1700000000000000LL + s->t_us;
    m.device_utime = s->t_us;
    m.seq = seq;
    m.sensor = (char *)sensor;
    memcpy(m.gyro_rad_s, s->gyro_rad_s, sizeof m.gyro_rad_s);
    memcpy(m.accel_m_s2, s->accel_m_s2, sizeof m.accel_m_s2);
    memcpy(m.mag_ut, s->mag_ut, sizeof m.mag_ut);
    m.has_mag = 1;
    m.has_confidence = 1;
    m.confidence = (float)s->confidence;
    uint8_t buf[512];
    int len = ht_imu_t_encode(buf, 0, sizeof buf, &m);
    assert_true(len > 0);
    char chan[64];
    snprintf(chan, sizeof chan, "IMU_%s", sensor);
    ht_filter_node_feed(node, chan, buf, (uint32_t)len);
}

static void test_hand_pose_against_truth(void **st)
{
    (void)st;
    static struct truth_hist tr;
    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    struct pose_check c = {.tr = &tr};
    ht_hand_pose_t_subscription_t *sub = ht_hand_pose_t_subscribe(lcm, "HAND_POSE", on_pose, &c);
    assert_non_null(sub);
    struct ht_filter_node_cfg cfg;
    ht_filter_node_cfg_default(&cfg); /* robust primary, HAND and INDEX */
    cfg.diag_every = 0;
    struct ht_filter_node *node = ht_filter_node_create(&cfg, lcm, NULL);
    assert_non_null(node);
    struct ht_sim sh, si;
    struct ht_sim_params ph, pi;
    ht_sim_params_default(&ph);
    ph.seed = 100;
    ph.disturbance = 0; /* the composition is under test here, not the filter's magnetic robustness */
    pi = ph;
    pi.seed = 101;
    pi.phase_offset_s = 0.37;
    ht_sim_init(&sh, &ph);
    ht_sim_init(&si, &pi);
    /* 40 deg about (1, 2, 3) and 25 deg about (-2, 1, 0.5): unit quaternions (cos(a/2), sin(a/2) axis) */
    const double ch = cos(20.0 / DEG), sh_ = sin(20.0 / DEG) / sqrt(14.0), ci = cos(12.5 / DEG),
                 si_ = sin(12.5 / DEG) / sqrt(5.25);
    const double mount_h[4] = {ch, sh_, 2 * sh_, 3 * sh_}, mount_i[4] = {ci, -2 * si_, si_, 0.5 * si_};
    for (int k = 0; k < N_STEPS; k++) {
        struct ht_sim_sample a, b;
        ht_sim_next(&sh, &a);
        ht_sim_next(&si, &b);
        mount(&a, mount_h);
        mount(&b, mount_i);
        memcpy(tr.qh[k], a.q_true_wxyz, sizeof tr.qh[k]);
        memcpy(tr.qi[k], b.q_true_wxyz, sizeof tr.qi[k]);
        feed(node, "HAND", k, &a);
        feed(node, "INDEX", k, &b);
        while (lcm_handle_timeout(lcm, 0) > 0) {
        }
    }
    double rh = sqrt(c.se_hand / c.n), ri = sqrt(c.se_index / c.n), rr = sqrt(c.se_rel / c.n),
           rs = sqrt(c.se_rel_swapped / c.n), rf = sqrt(c.se_flex / c.n);
    print_message("HAND_POSE: %d valid poses (%d before both filters were valid); rms error vs truth: hand %.2f deg, "
                  "index %.2f deg, index relative to hand %.2f deg (max %.2f; the other product order would be "
                  "%.2f deg off), flexion %.2f deg\n",
                  c.n, c.n_invalid, rh, ri, rr, c.max_rel, rs, rf);
    assert_true(c.n >= N_STEPS - 50); /* one pose per index sample once both are initialised */
    /* measured: hand 1.14, index 1.18, relative 0.44 (max 1.44), flexion 0.40 deg; the other product
     * order is 61 deg rms off the truth; ENU and start frame swapped (q r instead of r q): hand 41 deg */
    assert_true(rh < 2.5 && ri < 2.5);
    assert_true(rr < 2.0 && c.max_rel < 4.0);
    assert_true(rf < 1.5);
    assert_true(rs > 5.0); /* the motion tells the two orders apart */
    ht_hand_pose_t_unsubscribe(lcm, sub);
    ht_filter_node_destroy(node);
    lcm_destroy(lcm);
}

/* A discontinuity of an input's seq (messages lost on the way, a driver restarted) is counted once
 * per discontinuity in n_seq_gaps; consecutive messages are not. */
static void test_node_counts_seq_gaps(void **st)
{
    (void)st;
    lcm_t *lcm = lcm_create("memq://");
    assert_non_null(lcm);
    struct ht_filter_node_cfg cfg;
    ht_filter_node_cfg_default(&cfg);
    cfg.diag_every = 0;
    struct ht_filter_node *node = ht_filter_node_create(&cfg, lcm, NULL);
    assert_non_null(node);
    struct ht_sim sim;
    struct ht_sim_params p;
    ht_sim_params_default(&p);
    ht_sim_init(&sim, &p);
    const int64_t seqs[] = {0, 1, 2, 3, 9, 10, 11, 0, 1, 2}; /* 4 -> 9 lost, then a restart at 0 */
    for (size_t k = 0; k < sizeof seqs / sizeof seqs[0]; k++) {
        struct ht_sim_sample s;
        ht_sim_next(&sim, &s);
        feed(node, "HAND", seqs[k], &s);
    }
    struct ht_filter_node_stats ns;
    ht_filter_node_get_stats(node, &ns);
    assert_int_equal(ns.n_in, 10);
    assert_int_equal(ns.n_seq_gaps, 2);
    ht_filter_node_destroy(node);
    lcm_destroy(lcm);
}

/* A sensor held still in a known orientation q_s (sensor -> ENU), built from
 * an axis and an angle: the filter's reference frame is the sensor frame at
 * start, so the rotation from it to ENU is q_s itself. Without a field only
 * the vertical is known: r must level (map the start frame's measured up to
 * +z). */
static void test_ref_to_enu_known_frame(void **st)
{
    (void)st;
    const double ax[3] = {0.3, -0.5, 0.8}, ang = 2.1; /* 120 deg about a skew axis */
    double an = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    double qs[4] = {cos(ang / 2), sin(ang / 2) * ax[0] / an, sin(ang / 2) * ax[1] / an, sin(ang / 2) * ax[2] / an};
    const double f_enu[3] = {0, 0, 9.80665}, m_enu[3] = {0, 21.0, -43.0}; /* north along +y, dipping */
    double f_s[3], m_s[3];
    ht_qrotate_inv(qs, f_enu, f_s);
    ht_qrotate_inv(qs, m_enu, m_s);
    for (int with_mag = 1; with_mag >= 0; with_mag--) {
        for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
            ht_filter_params p;
            ht_filter_params_default(&p, (ht_filter_mode)mode);
            ht_filter *f = ht_filter_create(&p, NULL, NULL, 0);
            assert_non_null(f);
            double r[4];
            assert_int_equal(ht_filter_ref_to_enu(f, r), HT_FILTER_ERR_STATE);
            ht_filter_sample s = {0};
            ht_filter_output o;
            memcpy(s.accel_m_s2, f_s, sizeof f_s);
            memcpy(s.mag_ut, m_s, sizeof m_s);
            s.has_mag = with_mag;
            for (int i = 0; i < 40; i++) {
                s.t_us = i * 10000;
                ht_filter_step(f, &s, &o, NULL);
            }
            assert_int_equal(ht_filter_ref_to_enu(f, r), HT_FILTER_OK);
            if (with_mag) {
                double e = ht_qangle(r, qs);
                if (mode == 0)
                    print_message("ref_to_enu: %.3g rad from the known frame (its inverse would be %.3g rad)\n", e,
                                  ht_qangle(r, (double[4]){qs[0], -qs[1], -qs[2], -qs[3]}));
                assert_true(e < 1e-9);
            }
            /* either way: r maps the start frame's measured up (f_s) to +z */
            double r_c[4], up[3], t[4], pf[4] = {0, f_s[0], f_s[1], f_s[2]};
            ht_qconj(r, r_c);
            ht_qmul(r, pf, t);
            ht_qmul(t, r_c, t);
            double nf = sqrt(t[1] * t[1] + t[2] * t[2] + t[3] * t[3]);
            up[0] = t[1] / nf;
            up[1] = t[2] / nf;
            up[2] = t[3] / nf;
            assert_true(fabs(up[0]) < 1e-9 && fabs(up[1]) < 1e-9 && up[2] > 1 - 1e-12);
            ht_filter_destroy(f);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_pose_against_truth),
        cmocka_unit_test(test_node_counts_seq_gaps),
        cmocka_unit_test(test_ref_to_enu_known_frame),
    };
    return cmocka_run_group_tests_name("hand_pose", tests, NULL, NULL);
}
