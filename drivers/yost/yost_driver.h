/* yost_driver: one Yost 3-Space sensor -> LCM. Configures the sensor
 * (never writes its flash), streams, converts, publishes IMU_<SENSOR> and
 * DRIVER_STATUS_<SENSOR>, and recovers from unplug, garbage and stalls. */
#ifndef YOST_DRIVER_H
#define YOST_DRIVER_H

#include <lcm/lcm.h>
#include <signal.h>
#include <stdint.h>

#include "yost3_proto.h"
#include "yost_proto.h"
#include "yost_serial.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A wireless sensor behind a dongle: its name and how to find it in the dongle's wireless table. */
struct ht_yost_wl_sensor_cfg {
    char name[64];
    int lid;         /* logical id 0..14, or -1: by serial */
    uint32_t serial; /* with lid -1 */
};
#define HT_YOST_DONGLE_MAX_SENSORS 15

struct ht_yost_driver_cfg {
    const char *port;          /* path, or "auto" (first Yost by USB vendor id) */
    const char *serial_filter; /* with auto: USB serial / sensor serial (hex) to pick; NULL any */
    const char *sensor;        /* name, e.g. "HAND" */
    double rate_hz;            /* streaming rate; default 100 */
    int baud;                  /* default 115200 (USB CDC ignores it) */
    int wait;                  /* 1: wait for the port / a Yost sensor instead of exiting 2 */
    double status_period_s;    /* default 1.0 */
    double stall_timeout_s;    /* no data this long = stalled; default max(1 s, 20 intervals) */
    enum ht_serial_path open_path;
    int protocol;              /* 2 (firmware 2.x), 3 (3.x), 0 auto: the safe probe order (docs/yost-v3.md) */
    /* a dongle (2.x wireless): n_wireless > 0 sensors, one IMU_<NAME> / DRIVER_STATUS_<NAME> each;
     * sensor is then unused (yost_dongle.c) */
    int n_wireless;
    struct ht_yost_wl_sensor_cfg wireless[HT_YOST_DONGLE_MAX_SENSORS];
};

struct ht_yost_driver_stats {
    int64_t n_samples, n_checksum_errors, n_resyncs, n_bytes_dropped, n_reconnects, n_stalls, n_rejected, n_repeated;
};

void ht_yost_driver_cfg_default(struct ht_yost_driver_cfg *c);
/* Runs until *stop becomes non-zero. Returns the process exit code:
 * 0 clean stop, 1 runtime failure, 2 bad port / not a Yost sensor (without wait). */
int ht_yost_driver_run(const struct ht_yost_driver_cfg *cfg, lcm_t *lcm, volatile sig_atomic_t *stop);

/* "NAME=ID,NAME=ID,...": ID a logical id (decimal 0..14) or a serial number (0x + 1..8 hex digits);
 * names are channel names (letters, digits, _), each name and each ID once. Fills out[0..*n). 0, or -1
 * with the reason in msg. Pure. */
int ht_yost_wl_parse_spec(const char *spec, struct ht_yost_wl_sensor_cfg *out, int max, int *n, char *msg,
                          size_t msglen);
/* The dongle driver (yost_dongle.c): cfg->n_wireless sensors behind the dongle on cfg->port. Same exit
 * codes as ht_yost_driver_run, which calls it when cfg->n_wireless > 0. */
int ht_yost_dongle_run(const struct ht_yost_driver_cfg *cfg, lcm_t *lcm, volatile sig_atomic_t *stop);

/* One command packet (ht_yost_encode_command) written within 500 ms: 0, or -1. */
int ht_yost_port_send(struct ht_serial *port, uint8_t start, uint8_t lid, uint8_t cmd, const uint8_t *params,
                      size_t np);
/* Read and discard until the line is quiet for quiet_ms (max max_ms): 0 quiet, 1 still talking,
 * -1 the port is gone. Both drivers use it. */
int ht_yost_port_drain(struct ht_serial *port, int quiet_ms, int max_ms);

/* IMU_<SENSOR> on chan: one accepted sample (sensor's natural axes) in handtrack's right-handed SI
 * frame, stamped with its device time; used by the wired and the dongle driver alike. */
void ht_yost_publish_imu(lcm_t *lcm, const char *chan, const char *sensor, int64_t seq, int64_t device_us,
                         const struct ht_yost_data *y);

/* One decoded sample through the stream checks (ht_yost_check_sample) and onto IMU_<SENSOR>, for the
 * wired and the dongle driver alike: a sample held as ahead of time that this one confirms is published
 * first. Counts into *n_samples and *n_rejected (also the held samples rejected now). Returns
 * HT_YOST_REJ_NONE (published), HT_YOST_HELD (the next sample decides) or the rejection reason. */
int ht_yost_check_publish(struct ht_yost_check *c, lcm_t *lcm, const char *chan, const char *sensor, int64_t *seq,
                          const struct ht_yost_data *y, int64_t device_us, int64_t host_mono_us, int64_t *n_samples,
                          int64_t *n_rejected);

#ifdef __cplusplus
}
#endif
#endif
