/* Multi-process LCM check: "lcm_pubsub sub URL N READYFILE" waits for N
 * ht_imu_t messages on IMU_TEST (creating READYFILE once subscribed);
 * "lcm_pubsub pub URL N" publishes N of them. Exit 0 when every message
 * arrived in order with its values. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_args.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_time.h"

static int64_t g_next = 0, g_bad = 0;

static void on_imu(const lcm_recv_buf_t *rbuf, const char *ch, const ht_imu_t *m, void *u)
{
    (void)rbuf;
    (void)ch;
    (void)u;
    if (m->seq != g_next || m->gyro_rad_s[0] != (double)m->seq * 0.5 || strcmp(m->sensor, "TEST") != 0)
        g_bad++;
    g_next = m->seq + 1;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    ht_args_positional(argc, argv, "pub|sub URL N [READYFILE]");
    if (argc < 4) {
        fprintf(stderr, "usage: %s pub|sub URL N [READYFILE]\n", argv[0]);
        return 2;
    }
    int n = atoi(argv[3]);
    lcm_t *lcm = ht_lcm_create(argv[2]);
    if (!lcm)
        return 1;
    int rc = 0;
    if (strcmp(argv[1], "pub") == 0) {
        for (int i = 0; i < n; i++) {
            ht_imu_t m = {0};
            m.utime = ht_now_us();
            m.seq = i;
            m.sensor = "TEST";
            m.gyro_rad_s[0] = i * 0.5;
            if (ht_imu_t_publish(lcm, "IMU_TEST", &m) != 0)
                rc = 1;
            struct timespec ts = {0, 1000000};
            nanosleep(&ts, NULL);
        }
    } else {
        ht_imu_t_subscription_t *sub = ht_imu_t_subscribe(lcm, "IMU_TEST", on_imu, NULL);
        if (argc > 4) {
            FILE *f = fopen(argv[4], "w");
            if (f)
                fclose(f);
        }
        int64_t deadline = ht_mono_us() + 10000000;
        while (g_next < n && ht_mono_us() < deadline)
            lcm_handle_timeout(lcm, 100);
        ht_imu_t_unsubscribe(lcm, sub);
        printf("received %lld of %d, %lld bad\n", (long long)g_next, n, (long long)g_bad);
        rc = (g_next == n && g_bad == 0) ? 0 : 1;
    }
    lcm_destroy(lcm);
    return rc;
}
