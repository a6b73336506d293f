/* Per-sample cost of every filter mode on a real recording (in memory).
 * Prints one JSON object per mode: {"mode":..., "ns_per_sample":..., "samples":...}.
 * Usage: filter_speed DATASET.csv [REPEATS [MODE]] (MODE: only that one, e.g. for a profiler) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_args.h"
#include "ht_dataset.h"
#include "ht_filter.h"
#include "ht_time.h"

int main(int argc, char **argv)
{
    ht_args_positional(argc, argv, "DATASET.csv [REPEATS [MODE]]");
    if (argc < 2) {
        fprintf(stderr, "usage: %s DATASET.csv [REPEATS [MODE]]\n", argv[0]);
        return 2;
    }
    int repeats = argc > 2 ? atoi(argv[2]) : 5;
    struct ht_dataset_row *rows;
    int64_t n;
    char msg[512];
    if (ht_dataset_load(argv[1], -1, &rows, &n, msg, sizeof msg) != HT_DATASET_OK) {
        fprintf(stderr, "filter_speed: %s\n", msg);
        return 1;
    }
    ht_filter_sample *s = calloc((size_t)n, sizeof *s);
    for (int64_t i = 0; i < n; i++) {
        s[i].t_us = rows[i].t_us;
        memcpy(s[i].gyro_rad_s, rows[i].gyro_rad_s, sizeof s[i].gyro_rad_s);
        memcpy(s[i].accel_m_s2, rows[i].accel_m_s2, sizeof s[i].accel_m_s2);
        memcpy(s[i].mag_ut, rows[i].mag_ut, sizeof s[i].mag_ut);
        s[i].has_mag = 1;
        s[i].has_confidence = rows[i].has_confidence;
        s[i].confidence = rows[i].confidence;
    }
    const char *only = argc > 3 ? argv[3] : NULL;
    for (int mode = 0; mode < HT_MODE_COUNT_; mode++) {
        if (only && strcmp(only, ht_filter_mode_name((ht_filter_mode)mode)) != 0) {
            continue;
        }
        ht_filter_params p;
        ht_filter_params_default(&p, (ht_filter_mode)mode);
        ht_filter *f = ht_filter_create(&p, NULL, NULL, 0);
        double best = 1e30, sink = 0;
        for (int r = 0; r < repeats; r++) {
            ht_filter_reset(f);
            ht_filter_output o;
            int64_t t0 = ht_mono_ns();
            for (int64_t i = 0; i < n; i++) {
                ht_filter_step(f, &s[i], &o, NULL);
                sink += o.q_wxyz[1];
            }
            double ns = (double)(ht_mono_ns() - t0) / (double)n;
            best = ns < best ? ns : best;
        }
        printf("{\"mode\": \"%s\", \"ns_per_sample\": %.1f, \"samples\": %lld, \"check\": %.3f}\n",
               ht_filter_mode_name((ht_filter_mode)mode), best, (long long)n, sink);
        ht_filter_destroy(f);
    }
    free(s);
    free(rows);
    return 0;
}
