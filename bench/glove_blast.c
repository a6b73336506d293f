/* glove_blast: the simulated 16-sensor glove (tools/sim/ht_hand_sim) on the bus in real time, for the
 * live benchmark (bench/hand_live.sh): every period, one ht_imu_t per sensor on IMU_<SENSOR> (the
 * glove16 model's sensor names; utime the host clock, device_utime the simulator's), sent in one batch
 * (ht_udpm_tx); at 3 s, when the simulator's flexing begins, one HAND_CALIBRATE (flex 8 s, pose 2.5 s)
 * so that ht-hand calibrates and publishes HAND_JOINTS as in a session. Prints what it sent (JSON).
 * A tick that comes late (a loaded host) sends its samples at once: none is skipped.
 * usage: glove_blast RATE_HZ SECONDS URL */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_args.h"
#include "ht_channels.h"
#include "ht_hand.h"
#include "ht_hand_calibrate_t.h"
#include "ht_hand_sim.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"
#include "ht_udpm.h"

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    ht_args_positional(argc, argv, "RATE_HZ SECONDS URL");
    double rate, secs;
    if (argc != 4 || ht_parse_double(argv[1], 1, 1000, &rate) != 0 || ht_parse_double(argv[2], 0.1, 1e5, &secs) != 0) {
        fprintf(stderr, "usage: %s RATE_HZ SECONDS URL   (rate 1..1000 Hz per sensor)\n", argv[0]);
        return 2;
    }
    const char *url = argv[3];
    ht_hand_segment_def defs[HT_HAND_MAX_SEGMENTS];
    const int n = ht_hand_model_glove16(defs, HT_HAND_MAX_SEGMENTS);
    static struct ht_hand_sim sim;
    struct ht_hand_sim_params hp;
    ht_hand_sim_params_default(&hp);
    hp.n_segments = n;
    hp.rate_hz = rate;
    if (n != HT_HAND_SIM_MAX || ht_hand_sim_init(&sim, &hp) != 0) {
        fprintf(stderr, "glove_blast: the simulator does not run %d segments at %g Hz\n", n, rate);
        return 2;
    }
    char chans[HT_HAND_MAX_SEGMENTS][HT_HAND_NAME_MAX + 8];
    for (int i = 0; i < n; i++)
        snprintf(chans[i], sizeof chans[i], "IMU_%s", defs[i].sensor);
    char msg[256];
    struct ht_udpm_tx *tx = NULL;
    lcm_t *lcm = ht_lcm_create(url);
    if (!lcm || ht_udpm_tx_open(&tx, url, msg, sizeof msg) != HT_UDPM_OK) {
        fprintf(stderr, "glove_blast: %s: %s\n", url, lcm ? msg : "cannot create LCM");
        return 1;
    }
    ht_install_stop_handler();
    const int64_t ticks = (int64_t)(rate * secs), t0 = ht_mono_ns(), epoch_us = ht_now_us();
    int64_t sent = 0, failed = 0, commands = 0, late = 0;
    uint8_t buf[512];
    static struct ht_hand_sim_sample s;
    for (int64_t k = 0; k < ticks && !ht_stop_requested; k++) {
        int64_t due = t0 + (int64_t)((double)k * 1e9 / rate), left = due - ht_mono_ns();
        if (left > 0) {
            struct timespec ts = {left / 1000000000, left % 1000000000};
            nanosleep(&ts, NULL);
        } else if (left < -2000000) {
            late++; /* more than 2 ms late */
        }
        ht_hand_sim_next(&sim, &s);
        const int64_t now = ht_now_us();
        for (int i = 0; i < n; i++) {
            ht_imu_t m = {0};
            m.utime = now;
            m.device_utime = epoch_us + s.t_us;
            m.seq = k;
            m.sensor = (char *)defs[i].sensor;
            memcpy(m.gyro_rad_s, s.imu[i].gyro_rad_s, sizeof m.gyro_rad_s);
            memcpy(m.accel_m_s2, s.imu[i].accel_m_s2, sizeof m.accel_m_s2);
            memcpy(m.mag_ut, s.imu[i].mag_ut, sizeof m.mag_ut);
            m.has_mag = 1;
            int len = ht_imu_t_encode(buf, 0, sizeof buf, &m);
            if (len > 0 && ht_udpm_tx_queue(tx, chans[i], buf, (size_t)len) == HT_UDPM_OK)
                sent++;
            else
                failed++;
        }
        if (ht_udpm_tx_flush(tx) != HT_UDPM_OK)
            HT_WARN("send failed");
        if (k == (int64_t)(3.0 * rate)) { /* the simulator's flexing starts at 3 s */
            ht_hand_calibrate_t c = {.utime = now, .sender = "glove_blast", .flex_s = 8, .pose_s = 2.5};
            commands += ht_hand_calibrate_t_publish(lcm, HT_CHANNEL_HAND_CALIBRATE, &c) == 0;
        }
    }
    struct ht_udpm_tx_stats ts;
    ht_udpm_tx_stats(tx, &ts);
    double el = (double)(ht_mono_ns() - t0) * 1e-9;
    sent -= ts.failed; /* queued, then refused by the kernel */
    printf("{\"sent\": %lld, \"not_sent\": %lld, \"commands\": %lld, \"late_ticks\": %lld, \"seconds\": %.2f, "
           "\"rate\": %.0f}\n",
           (long long)sent, (long long)(failed + ts.failed), (long long)commands, (long long)late, el, (double)sent / el);
    ht_udpm_tx_close(tx);
    lcm_destroy(lcm);
    return 0;
}
