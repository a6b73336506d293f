/* lcm_blast: publishes ht_imu_t messages at a fixed total rate over CHANNELS
 * channels (IMU_B0..), each with its own seq, for SECONDS; prints how many
 * it sent (JSON). usage: lcm_blast RATE_HZ SECONDS CHANNELS [URL] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_args.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_time.h"

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    ht_args_positional(argc, argv, "RATE_HZ SECONDS CHANNELS [URL]");
    if (argc < 4) {
        fprintf(stderr, "usage: %s RATE_HZ SECONDS CHANNELS [URL]\n", argv[0]);
        return 2;
    }
    double rate = atof(argv[1]), secs = atof(argv[2]);
    int nch = atoi(argv[3]);
    if (!(rate > 0) || !(secs > 0) || nch < 1 || nch > 64)
        return 2;
    lcm_t *lcm = ht_lcm_create(argc > 4 ? argv[4] : NULL);
    if (!lcm)
        return 1;
    char names[64][16], chans[64][24];
    int64_t seq[64] = {0};
    for (int i = 0; i < nch; i++) {
        snprintf(names[i], sizeof names[i], "B%d", i);
        snprintf(chans[i], sizeof chans[i], "IMU_B%d", i);
    }
    int64_t n = (int64_t)(rate * secs), sent = 0, failed = 0;
    int64_t t0 = ht_mono_ns();
    for (int64_t k = 0; k < n; k++) {
        int64_t due = t0 + (int64_t)((double)k * 1e9 / rate);
        while (ht_mono_ns() < due) {
            int64_t left = due - ht_mono_ns();
            if (left > 200000) {
                struct timespec ts = {0, left - 100000};
                nanosleep(&ts, NULL);
            }
        }
        int c = (int)(k % nch);
        ht_imu_t m = {0};
        m.utime = ht_now_us();
        m.device_utime = -1;
        m.seq = seq[c]++;
        m.sensor = names[c];
        m.accel_m_s2[2] = 9.81;
        if (ht_imu_t_publish(lcm, chans[c], &m) == 0)
            sent++;
        else
            failed++;
    }
    double el = (double)(ht_mono_ns() - t0) * 1e-9;
    printf("{\"sent\": %lld, \"failed\": %lld, \"seconds\": %.2f, \"rate\": %.0f}\n", (long long)sent, (long long)failed,
           el, (double)sent / el);
    lcm_destroy(lcm);
    return 0;
}
