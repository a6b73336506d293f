/* The paper modes against the simulator's known truth, in the conditions the
 * papers say their corrections are for, with bounds a broken filter cannot
 * meet (each bound is between the measured value of the real filter and that
 * of the planted bugs listed in the oracle area's report; the values are
 * printed on every run).
 *
 * 1. A gyro bias above the stillness threshold (0.035 rad/s on z, drifting):
 *    no rest is ever detected, so the bias is never estimated and plain gyro
 *    integration drifts by tens of degrees; the gravity and magnetic
 *    corrections (Eqs. 6-20) must hold every paper mode to a few degrees.
 * 2. Linear acceleration (the script's translations, up to 3 m/s^2, no
 *    rotation): alpha falls (the sensor's confidence), so gmv must lean on
 *    q_GM (Eq. 19: alpha = 0 gives q_GM) and keep its tilt; following q_GA
 *    would tilt it by atan(3 / 9.8) = 17 deg.
 * 3. Rest after motion: gmv-d and gmvdmk must end each rest on the
 *    accelerometer's branch (q_OUT = SLERP(q_SM, q_SA, alpha), alpha ~ 1 at
 *    rest): the tilt error at the end of every rest is small. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "ht_filter.h"
#include "ht_quat.h"
#include "ht_sim.h"
#include "ht_test_sim.h"

#define DEG 57.29577951308232

static ht_filter *make(ht_filter_mode mode)
{
    ht_filter_params p;
    ht_filter_params_default(&p, mode);
    ht_filter *f = ht_filter_create(&p, NULL, NULL, 0);
    assert_non_null(f);
    return f;
}

/* Tilt error: angle between the true and the estimated vertical (sensor frame). */
static double tilt_err(const double q[4], const double qt[4])
{
    const double up[3] = {0, 0, 1};
    double a[3], b[3];
    ht_qrotate_inv(q, up, a);
    ht_qrotate_inv(qt, up, b);
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

struct score {
    double rmse_deg;        /* total orientation error, every sample after the first second */
    double accel_max_tilt;  /* max tilt error while the true linear acceleration exceeds 1 m/s^2, deg */
    double rest_end_tilt;   /* max tilt error at the last sample of each rest after the first, deg */
};

/* mode < 0: plain integration of the raw gyro (no bias, no correction). */
static struct score run(int mode, const struct ht_sim_params *sp, int n)
{
    ht_filter *f = mode >= 0 ? make((ht_filter_mode)mode) : NULL;
    struct ht_sim sim;
    ht_sim_init(&sim, sp);
    double q[4] = {1, 0, 0, 0}, se = 0;
    int k = 0, prev_seg = -1, rests = 0;
    double prev_q[4] = {1, 0, 0, 0}, prev_qt[4] = {1, 0, 0, 0};
    int rest_run = 0; /* consecutive samples at rest (no rotation, no linear acceleration) */
    struct score sc = {0, 0, 0};
    for (int i = 0; i < n; i++) {
        struct ht_sim_sample ss;
        ht_sim_next(&sim, &ss);
        if (f) {
            ht_filter_sample s;
            ht_filter_output o;
            ht_test_sim_to_sample(&ss, &s);
            ht_filter_step(f, &s, &o, NULL);
            memcpy(q, o.q_wxyz, sizeof q);
        } else if (i > 0) {
            double dt = 1.0 / sp->rate_hz, h = 0.5 * dt;
            double w = sqrt(ss.gyro_rad_s[0] * ss.gyro_rad_s[0] + ss.gyro_rad_s[1] * ss.gyro_rad_s[1] +
                            ss.gyro_rad_s[2] * ss.gyro_rad_s[2]) * h;
            double sc_ = w > 0 ? sin(w) / w * h : h;
            double dq[4] = {cos(w), ss.gyro_rad_s[0] * sc_, ss.gyro_rad_s[1] * sc_, ss.gyro_rad_s[2] * sc_};
            ht_qmul(q, dq, q);
        }
        double wn = sqrt(ss.omega_true_rad_s[0] * ss.omega_true_rad_s[0] + ss.omega_true_rad_s[1] * ss.omega_true_rad_s[1] +
                         ss.omega_true_rad_s[2] * ss.omega_true_rad_s[2]);
        double an = sqrt(ss.lin_acc_m_s2[0] * ss.lin_acc_m_s2[0] + ss.lin_acc_m_s2[1] * ss.lin_acc_m_s2[1] +
                         ss.lin_acc_m_s2[2] * ss.lin_acc_m_s2[2]);
        if (i >= (int)sp->rate_hz) {
            double e = ht_qangle(q, ss.q_true_wxyz) * DEG;
            se += e * e;
            k++;
        }
        if (an > 1.0) {
            double t = tilt_err(q, ss.q_true_wxyz) * DEG;
            if (t > sc.accel_max_tilt)
                sc.accel_max_tilt = t;
        }
        int rest = wn == 0.0 && an == 0.0 && ss.segment == prev_seg;
        /* the last sample of a rest of at least 1 s, after the first rest */
        if (!rest && rest_run >= (int)sp->rate_hz && rests++ > 0) {
            double t = tilt_err(prev_q, prev_qt) * DEG;
            if (t > sc.rest_end_tilt)
                sc.rest_end_tilt = t;
        }
        rest_run = rest ? rest_run + 1 : 0;
        prev_seg = ss.segment;
        memcpy(prev_q, q, sizeof q);
        memcpy(prev_qt, ss.q_true_wxyz, sizeof prev_qt);
    }
    sc.rmse_deg = sqrt(se / k);
    ht_filter_destroy(f);
    return sc;
}

static const char *name(int mode) { return mode < 0 ? "plain gyro" : ht_filter_mode_name((ht_filter_mode)mode); }

/* 1: the bias is never observable at rest; the corrections must do the work. */
static void test_corrections_beat_undetected_bias(void **st)
{
    (void)st;
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = 0;
    sp.gyro_bias_rad_s[0] = 0.012;
    sp.gyro_bias_rad_s[1] = -0.008;
    sp.gyro_bias_rad_s[2] = 0.035; /* above gyro_threshold_rad_s = 0.0232 even at rest */
    const int n = 12000;           /* 120 s */
    struct score plain = run(-1, &sp, n), gyro = run(HT_MODE_GYRO, &sp, n);
    print_message("undetected bias, 120 s: %-10s rmse %.2f deg\n", name(-1), plain.rmse_deg);
    print_message("undetected bias, 120 s: %-10s rmse %.2f deg\n", name(HT_MODE_GYRO), gyro.rmse_deg);
    assert_true(plain.rmse_deg > 40.0); /* the scenario really drifts */
    const double bound[3] = {6.0, 11.0, 9.0}; /* measured 4.07, 7.36, 5.90 deg, x1.5 */
    for (int mode = HT_MODE_GMV; mode <= HT_MODE_GMVDMK; mode++) {
        struct score s = run(mode, &sp, n);
        print_message("undetected bias, 120 s: %-10s rmse %.2f deg (bound %.1f)\n", name(mode), s.rmse_deg, bound[mode]);
        assert_true(s.rmse_deg < bound[mode]);
        assert_true(s.rmse_deg < plain.rmse_deg / 10);
    }
}

/* 2 and 3: the default motion in a clean field. */
static void test_weights_follow_the_papers(void **st)
{
    (void)st;
    struct ht_sim_params sp;
    ht_sim_params_default(&sp);
    sp.disturbance = 0;
    const int n = 12000;
    int failed = 0;
    for (int mode = HT_MODE_GMV; mode <= HT_MODE_GMVDMK; mode++) {
        struct score s = run(mode, &sp, n);
        print_message("clean field, 120 s: %-7s rmse %.2f deg, max tilt under linear acceleration %.2f deg, "
                      "max tilt at the end of a rest %.2f deg\n",
                      name(mode), s.rmse_deg, s.accel_max_tilt, s.rest_end_tilt);
        /* measured 0.28, 0.22, 0.23 deg; swapping the outer SLERP's arguments (gmv-d, gmvdmk) gives
         * 4.1 and 3.0, no correction in gmv 3.2, the weight 1 - alpha in gmv 1.8 */
        if (!(s.rest_end_tilt < 1.0)) {
            print_error("FAIL: %s: tilt at the end of a rest %.2f deg >= 1.0\n", name(mode), s.rest_end_tilt);
            failed++;
        }
        /* measured 4.08 deg; q_GA's 17 deg with the weight 1 - alpha */
        if (mode == HT_MODE_GMV && !(s.accel_max_tilt < 8.0)) {
            print_error("FAIL: gmv: tilt under linear acceleration %.2f deg >= 8.0\n", s.accel_max_tilt);
            failed++;
        }
    }
    assert_int_equal(failed, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corrections_beat_undetected_bias),
        cmocka_unit_test(test_weights_follow_the_papers),
    };
    return cmocka_run_group_tests_name("filter_truth", tests, NULL, NULL);
}
