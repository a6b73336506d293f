/* hand_node: the logic of the ht-hand process (docs/hand.md, "The live path"). No sockets: messages
 * come in by ht_hand_node_feed (channel + encoded bytes, as liblcm hands them over) and go out through
 * the caller's publish callback, so a test, a replay and the process run the same code.
 *
 * In: IMU_<SENSOR> of every segment's sensor (ht_imu_t); HAND_CALIBRATE (ht_hand_calibrate_t).
 * Out: HAND_JOINTS (ht_hand_joints_t) once per time step after a calibration; HAND_CALIBRATION
 * (ht_hand_calibration_t) after each calibration command.
 *
 * Filters: one robust-mode filter core per sensor run here, on the IMU samples (6D: the magnetometer
 * is dropped unless the heading is "mag"), with the glove parameters (tilt_tau_s, bias_tilt_tau_s);
 * ht-filter's ORIENT_ channels are 9D with the general defaults and are not used.
 *
 * Time alignment: the bus is not causally ordered and the sensors are not synchronous. Time steps
 * are a grid of step_s on the samples' host time (utime, the one clock all drivers share). Step t is
 * taken once every sensor has a sample with utime >= t (or, if one lags, once any sample is
 * max_wait_s past t); each sensor's estimate at t is its latest one with utime <= t (zero-order hold,
 * from a short history). A sensor whose latest estimate at t is older than stale_s leaves its
 * segment without FLAG_VALID. A sample older than its sensor's last one is counted and skipped; so is one
 * stamped more than 5 s ahead of the sensors' median last stamp (it would stop the glove for good). */
#ifndef HT_HAND_NODE_H
#define HT_HAND_NODE_H

#include <stdint.h>

#include "ht_hand.h"

#ifdef __cplusplus
extern "C" {
#endif

struct ht_hand_node_cfg {
    ht_hand_segment_def defs[HT_HAND_MAX_SEGMENTS];
    int n_segments;
    char model[HT_HAND_NAME_MAX];
    ht_hand_params hand;        /* heading, time constants */
    double tilt_tau_s;          /* the filters' (robust mode); default 0.25 (docs/hand.md: chosen for a glove
                                   by cross-validation, bench/hand_cv.c) */
    double bias_tilt_tau_s;     /* default 5 */
    double step_s;              /* HAND_JOINTS period; default 0.01 */
    double max_wait_s;          /* default 0.1 */
    double stale_s;             /* default 0.25 */
    double pose_max_gyro_std_rad_s; /* a sensor whose angular rate varies more than this (standard deviation of
                                       the gyro over the reference pose, bias removed) moved: the calibration fails;
                                       default 0.15 (8.6 deg/s). Measured on the simulated glove (test_hand_node):
                                       still with its tremor 0.05-0.07 rad/s, 0.1-0.2 m/s^2; the index moving
                                       0.31 rad/s, 4.1 m/s^2 */
    double pose_max_accel_std_m_s2; /* ... or whose accelerometer does; default 1.0 */
};

struct ht_hand_node_stats {
    int64_t n_in;               /* messages fed */
    int64_t n_decode_errors;    /* undecodable or inconsistent messages (IMU, command) */
    int64_t n_unknown_sensor;   /* IMU samples of a sensor on no segment */
    int64_t n_rejected;         /* samples the filter refused (NaN, absurd) */
    int64_t n_out_of_order;     /* samples older than their sensor's last */
    int64_t n_ahead;            /* samples stamped > 5 s ahead of the sensors' median last stamp (refused, unless
                                   400 in a row from one sensor: then its clock did jump, and they are taken) */
    int64_t n_steps;            /* time steps taken */
    int64_t n_skipped_steps;    /* steps jumped over after a gap in every sensor */
    int64_t n_published;        /* HAND_JOINTS published */
    int64_t n_stale;            /* segment outputs without FLAG_VALID for a stale sensor */
    int64_t n_bad_commands;     /* HAND_CALIBRATE with windows out of range */
    int64_t n_calibrations, n_calibration_failures;
    int64_t n_hand_errors;      /* hand step errors */
};

typedef void (*ht_hand_node_publish_fn)(void *ctx, const char *channel, const void *data, int len);

struct ht_hand_node;

void ht_hand_node_cfg_default(struct ht_hand_node_cfg *c);
/* NULL (msg says why: the model, the parameters) or a node. */
struct ht_hand_node *ht_hand_node_create(const struct ht_hand_node_cfg *c, ht_hand_node_publish_fn pub, void *ctx,
                                         char *msg, int msglen);
void ht_hand_node_destroy(struct ht_hand_node *n);
/* One message of channel chan; any bytes. */
void ht_hand_node_feed(struct ht_hand_node *n, const char *chan, const void *data, int len);
void ht_hand_node_get_stats(const struct ht_hand_node *n, struct ht_hand_node_stats *s);
/* 1 once a calibration succeeded. */
int ht_hand_node_calibrated(const struct ht_hand_node *n);

#ifdef __cplusplus
}
#endif
#endif
