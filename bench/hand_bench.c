/* ./ht bench hand: the emulated 16-sensor glove (tools/sim/ht_hand_sim.h) through the filter core and
 * the hand library (bench/hand_run.h), three relative-heading variants (constraint, the baseline without
 * it, the magnetometer), twice: with the filter parameters ht-hand runs (ht_hand_node_cfg_default: the
 * glove's, chosen by cross-validation in bench/hand_cv.c; a worn glove is never at rest, so the gyro
 * bias must come from the tilt corrections) and with the robust mode's defaults. Prints one JSON
 * object (docs/hand.md).
 * Usage: hand_bench [DURATION_S [SENSORS [SEED]]]   (defaults 600 16 1; 200 Hz, disturbance zones) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hand_node.h"
#include "hand_run.h"
#include "ht_args.h"

static void jnum(const char *key, double v, const char *sep)
{
    if (v != v)
        printf("\"%s\": null%s", key, sep);
    else
        printf("\"%s\": %.3f%s", key, v, sep);
}

static void print_run(const char *name, const struct hand_run_result *r, const char *sep)
{
    static const char *const names[HT_HEADING_COUNT_] = {"constraint", "baseline", "magnetometer"};
    printf(" \"%s\": {\n  \"joint_rmse_deg\": {", name);
    for (int m = 0; m < HT_HEADING_COUNT_; m++) {
        printf("%s\n   \"%s\": {", m ? "," : "", names[m]);
        jnum("hinge", r->rmse_deg[m][HT_JOINT_HINGE], ", ");
        jnum("2dof", r->rmse_deg[m][HT_JOINT_2DOF], ", ");
        jnum("2dof_flexion", r->rmse_2dof_flex_deg[m], ", ");
        jnum("2dof_abduction", r->rmse_2dof_abd_deg[m], ", ");
        jnum("hinge_max_abs", r->max_hinge_err_deg[m], ", ");
        jnum("hinge_last_60s", r->final_hinge_rmse_deg[m], "}");
    }
    printf("},\n  \"axis_identification_err_deg\": {\"mean\": %.2f, \"max\": %.2f}, \"mount_err_max_deg\": %.2f,\n",
           r->axis_err_mean_deg, r->axis_err_max_deg, r->mount_err_max_deg);
    printf("  \"filter_tilt_rmse_deg\": {\"6d\": %.3f, \"9d\": %.3f},\n", r->filter_tilt_rmse_deg[0],
           r->filter_tilt_rmse_deg[1]);
    printf("  \"filter_cpu_core_fraction\": %.4f,\n", r->live_cpu_s / r->sim_time_s);
    printf("  \"steps\": %lld, \"scored_steps\": %lld, \"low_quality_flags\": %lld, \"errors\": %lld}%s\n",
           (long long)r->n_steps, (long long)r->n_scored, (long long)r->n_low_quality, (long long)r->n_errors, sep);
}

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "[DURATION_S [SENSORS [SEED]]]");
    struct hand_run_cfg cfg = {.n_segments = 16, .duration_s = 600.0, .rate_hz = 200.0, .disturbance = 1,
                               .seed = 1, .bias_scale = 1.0, .pose_from_accel = 1, .timing = 1};
    char *end = NULL;
    if (argc > 1 && (cfg.duration_s = strtod(argv[1], &end), *end || !(cfg.duration_s > 14.0 && cfg.duration_s <= 86400))) {
        fprintf(stderr, "hand_bench: error: DURATION_S '%s' must be a number of seconds in (14, 86400]\n", argv[1]);
        return 2;
    }
    if (argc > 2 && strcmp(argv[2], "16") != 0 && strcmp(argv[2], "2") != 0) {
        fprintf(stderr, "hand_bench: error: SENSORS '%s' must be 16 or 2\n", argv[2]);
        return 2;
    }
    if (argc > 2)
        cfg.n_segments = atoi(argv[2]);
    if (argc > 3 && (cfg.seed = (uint64_t)strtoull(argv[3], &end, 10), *end || !*argv[3] || argv[3][0] == '-')) {
        fprintf(stderr, "hand_bench: error: SEED '%s' must be a non-negative integer\n", argv[3]);
        return 2;
    }
    if (argc > 4) {
        fprintf(stderr, "hand_bench: error: too many arguments\n");
        return 2;
    }
    struct hand_run_result glove, dflt;
    char msg[256];
    struct ht_hand_node_cfg node; /* what ht-hand runs: the bench measures that, not a copy of its numbers */
    ht_hand_node_cfg_default(&node);
    char tilt[32], bias[32];
    snprintf(tilt, sizeof tilt, "%.17g", node.tilt_tau_s);
    snprintf(bias, sizeof bias, "%.17g", node.bias_tilt_tau_s);
    cfg.n_filter_set = 2;
    cfg.filter_set[0][0] = "tilt_tau_s";
    cfg.filter_set[0][1] = tilt;
    cfg.filter_set[1][0] = "bias_tilt_tau_s";
    cfg.filter_set[1][1] = bias;
    if (hand_run(&cfg, &glove, msg, sizeof msg) != 0) {
        fprintf(stderr, "hand_bench: %s\n", msg);
        return 1;
    }
    cfg.n_filter_set = 0;
    if (hand_run(&cfg, &dflt, msg, sizeof msg) != 0) {
        fprintf(stderr, "hand_bench: %s\n", msg);
        return 1;
    }
    printf("{\"bench\": \"hand\", \"sensors\": %d, \"rate_hz\": %.0f, \"duration_s\": %.0f, \"seed\": %llu, "
           "\"disturbance\": true,\n",
           cfg.n_segments, cfg.rate_hz, cfg.duration_s, (unsigned long long)cfg.seed);
    printf(" \"targets\": {\"hinge_deg\": 2, \"2dof_deg\": 3, \"filter_cpu_core_fraction\": 0.10},\n");
    printf(" \"glove_filter_param_values\": {\"tilt_tau_s\": %s, \"bias_tilt_tau_s\": %s},\n", tilt, bias);
    printf(" \"filter_cpu_note\": \"CPU time of the %d 6D filters + the hand (constraint) over the simulated time\",\n",
           cfg.n_segments);
    print_run("glove_filter_params", &glove, ",");
    print_run("default_filter_params", &dflt, "}");
    return 0;
}
