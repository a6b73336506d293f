/* latency_probe: receives IMU_* (ht.imu_t) or ORIENT_* (ht.orient_t) messages
 * whose device time stamps come from an emulator run with --clock mono, and
 * prints the latency from the emulator writing the frame to this process
 * receiving the message: p50, p99, max in microseconds (JSON).
 * usage: latency_probe CHANNEL imu|orient COUNT [URL] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_args.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_orient_t.h"
#include "ht_time.h"

static double *g_lat;
static int g_n, g_max, g_skip = 200; /* skip the start-up transient */

static void add(int64_t dev)
{
    uint32_t now = (uint32_t)ht_mono_us();
    uint32_t d = now - (uint32_t)dev;
    if (g_skip > 0) {
        g_skip--;
        return;
    }
    if (g_n < g_max)
        g_lat[g_n++] = (double)d;
}
static void on_imu(const lcm_recv_buf_t *b, const char *c, const ht_imu_t *m, void *u)
{
    (void)b, (void)c, (void)u;
    add(m->device_utime);
}
static void on_orient(const lcm_recv_buf_t *b, const char *c, const ht_orient_t *m, void *u)
{
    (void)b, (void)c, (void)u;
    add(m->device_utime);
}
static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    ht_args_positional(argc, argv, "CHANNEL imu|orient COUNT [URL]");
    if (argc < 4) {
        fprintf(stderr, "usage: %s CHANNEL imu|orient COUNT [URL]\n", argv[0]);
        return 2;
    }
    g_max = atoi(argv[3]);
    g_lat = calloc((size_t)g_max, sizeof *g_lat);
    lcm_t *lcm = ht_lcm_create(argc > 4 ? argv[4] : NULL);
    if (!lcm || !g_lat)
        return 1;
    if (strcmp(argv[2], "imu") == 0)
        ht_imu_t_subscription_set_queue_capacity(ht_imu_t_subscribe(lcm, argv[1], on_imu, NULL), 100000);
    else
        ht_orient_t_subscription_set_queue_capacity(ht_orient_t_subscribe(lcm, argv[1], on_orient, NULL), 100000);
    int64_t deadline = ht_mono_us() + 120000000;
    while (g_n < g_max && ht_mono_us() < deadline)
        lcm_handle_timeout(lcm, 200);
    if (g_n == 0) {
        HT_ERROR("no messages on %s", argv[1]);
        return 1;
    }
    qsort(g_lat, (size_t)g_n, sizeof *g_lat, cmp);
    printf("{\"channel\": \"%s\", \"samples\": %d, \"p50_us\": %.0f, \"p99_us\": %.0f, \"max_us\": %.0f}\n", argv[1],
           g_n, g_lat[g_n / 2], g_lat[(int)(g_n * 0.99)], g_lat[g_n - 1]);
    lcm_destroy(lcm);
    free(g_lat);
    return 0;
}
