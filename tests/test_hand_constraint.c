/* hand/ magnetometer-free relative heading: the simulated 16-sensor glove (never still, so the 6D
 * filters' heading drifts with the gyro bias; magnetic disturbance zones) through the filter core and
 * the hand library (bench/hand_run.c, the pipeline of ./ht bench hand), 150 s at 200 Hz.
 *
 * The bounds: with the constraint the hinge joints stay within 2.5 deg RMSE and the 2dof joints within
 * 5 deg, and within a third of the baseline's error (without the constraint: the relative heading of the
 * reference pose only; 1.7 / 6.5 deg here since still_min_s is 0.5 s, 5+ / 10+ before, when brief pauses
 * zeroed the in-motion bias), so a correction that does nothing, has its sign flipped, or is applied to
 * the wrong segment cannot pass; and the paper's two sensors (hand + index, one 2dof joint) likewise. The run also checks the calibration on the way (axes, mounts) and that no call
 * failed. Not a speed test: the CPU time is the bench's business. */
#include <math.h>
#include <stdio.h>

#include "cmocka_wrap.h"
#include "hand_run.h"

static void run(int n_seg, struct hand_run_result *r)
{
    struct hand_run_cfg cfg = {.n_segments = n_seg, .duration_s = 150.0, .rate_hz = 200.0, .disturbance = 1,
                               .seed = 3, .bias_scale = 1.0, .pose_from_accel = 1, .timing = 0};
    cfg.n_filter_set = 2;
    cfg.filter_set[0][0] = "tilt_tau_s";
    cfg.filter_set[0][1] = "1.0";
    cfg.filter_set[1][0] = "bias_tilt_tau_s";
    cfg.filter_set[1][1] = "20";
    char msg[256] = "";
    int rc = hand_run(&cfg, r, msg, sizeof msg);
    if (rc != 0)
        print_error("hand_run: %s\n", msg);
    assert_int_equal(rc, 0);
    static const char *const names[3] = {"constraint", "baseline", "magnetometer"};
    for (int m = 0; m < 3; m++)
        printf("%2d sensors %-12s hinge %7.3f deg  2dof %7.3f deg (flexion %.3f, abduction %.3f)\n", n_seg, names[m],
               r->rmse_deg[m][HT_JOINT_HINGE], r->rmse_deg[m][HT_JOINT_2DOF], r->rmse_2dof_flex_deg[m],
               r->rmse_2dof_abd_deg[m]);
    printf("axes %.2f deg max, mounts %.2f deg max, errors %lld\n", r->axis_err_max_deg, r->mount_err_max_deg,
           (long long)r->n_errors);
    assert_int_equal(r->n_errors, 0);
    assert_true(r->n_scored > (int64_t)(100 * 200));
    assert_true(r->axis_err_max_deg < 3.0);
    assert_true(r->mount_err_max_deg < 3.0);
}

static void test_glove16(void **st)
{
    (void)st;
    struct hand_run_result r;
    run(16, &r);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_HINGE] < 2.5);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_2DOF] < 5.0);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_HINGE] < r.rmse_deg[HT_HEADING_OFF][HT_JOINT_HINGE] / 3.0);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_2DOF] < r.rmse_deg[HT_HEADING_OFF][HT_JOINT_2DOF] / 3.0);
    assert_true(isfinite(r.rmse_deg[HT_HEADING_MAG][HT_JOINT_HINGE]));
}

static void test_paper_two_sensors(void **st)
{
    (void)st;
    struct hand_run_result r;
    run(2, &r);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_2DOF] < 5.0);
    assert_true(r.rmse_deg[HT_HEADING_CONSTRAINT][HT_JOINT_2DOF] < r.rmse_deg[HT_HEADING_OFF][HT_JOINT_2DOF] / 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_glove16),
        cmocka_unit_test(test_paper_two_sensors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
