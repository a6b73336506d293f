/* The driver's plausibility checks (ht_yost_check_sample) on real Yost
 * streams: every row of FIUMARGDB rec11-13 (a 3-Space sensor, recorded),
 * back in the sensor's natural axes and units, as the emulator replays them,
 * must pass with zero rejections, on the replay's 120 Hz clock and on the
 * recording's own time stamps, with the host receiving each sample late by a
 * varying 0-80 ms (a loaded host), in order. Skips without ../shared/data. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "ht_dataset.h"
#include "yost_proto.h"

static void to_natural(const struct ht_dataset_row *w, struct ht_yost_data *d)
{
    const double G = 9.80665;
    memset(d, 0, sizeof *d);
    d->gyro_rad_s[0] = (float)-w->gyro_rad_s[0];
    d->gyro_rad_s[1] = (float)-w->gyro_rad_s[1];
    d->gyro_rad_s[2] = (float)w->gyro_rad_s[2];
    for (int i = 0; i < 3; i++) {
        double s = i == 2 ? -1 : 1;
        d->accel_g[i] = (float)(s * w->accel_m_s2[i] / G);
        d->mag_gauss[i] = (float)(s * w->mag_ut[i] / 100.0);
    }
    d->quat_xyzw[0] = (float)-w->onboard_quat_wxyz[1];
    d->quat_xyzw[1] = (float)-w->onboard_quat_wxyz[2];
    d->quat_xyzw[2] = (float)w->onboard_quat_wxyz[3];
    d->quat_xyzw[3] = (float)w->onboard_quat_wxyz[0];
    d->confidence = (float)w->confidence;
    d->has_gyro = d->has_accel = d->has_mag = d->has_quat = d->has_confidence = 1;
}

static void test_fiumargdb_passes(void **st)
{
    (void)st;
    const char *dir = getenv("HT_DATA_DIR");
    int done = 0;
    for (int rec = 11; rec <= 13; rec++) {
        char path[1024], msg[512];
        snprintf(path, sizeof path, "%s/fiumargdb/rec%d.csv", dir ? dir : "", rec);
        struct ht_dataset_row *rows = NULL;
        int64_t n = 0;
        if (!dir || ht_dataset_load(path, HT_DATASET_FIUMARGDB, &rows, &n, msg, sizeof msg) != HT_DATASET_OK) {
            printf("SKIP: %s not readable\n", path);
            continue;
        }
        /* the logged time stamps (ms, first column): the reader puts rows on the 120 Hz row clock */
        int64_t *logged = calloc((size_t)n, sizeof *logged);
        FILE *f = fopen(path, "r");
        assert_non_null(logged);
        assert_non_null(f);
        char line[4096];
        int64_t k = -1;
        while (fgets(line, sizeof line, f) && k < n)
            if (k++ >= 0)
                logged[k - 1] = (int64_t)(strtod(line, NULL) * 1000.0);
        fclose(f);
        assert_int_equal(k, n);
        for (int clock = 0; clock < 2; clock++) {
            struct ht_yost_check c;
            memset(&c, 0, sizeof c);
            ht_yost_check_init(&c, 200.0); /* what the replay test configures */
            uint64_t rng = 12345;
            int64_t last = -1, host = 0;
            int64_t checked = 0;
            for (int64_t i = 0; i < n; i++) {
                struct ht_yost_data d;
                to_natural(&rows[i], &d);
                /* clock 0: the emulator's replay, one row every 1/120 s; clock 1: the logged time (ms), whose
                 * repeated values are samples the sensor did not renew: the driver drops those as equal time */
                int64_t dev = 1000000 + (clock == 0 ? rows[i].t_us : logged[i]);
                if (clock == 1 && dev == last)
                    continue;
                last = dev;
                /* received 0-80 ms late, in order (a serial line is FIFO) */
                rng = rng * 6364136223846793005ull + 1442695040888963407ull;
                int64_t late = (int64_t)((rng >> 33) % 80000);
                host = host > dev + 3000000 + late ? host : dev + 3000000 + late;
                int r = ht_yost_check_sample(&c, &d, dev, host);
                if (r != HT_YOST_REJ_NONE)
                    print_error("rec%d row %lld (clock %d): rejected (%s)\n", rec, (long long)i, clock,
                                ht_yost_reject_name(r));
                assert_int_equal(r, HT_YOST_REJ_NONE);
                checked++;
            }
            printf("rec%d, %s clock: %lld samples, 0 rejected\n", rec, clock ? "recorded" : "120 Hz replay",
                   (long long)checked);
        }
        free(rows);
        free(logged);
        done++;
    }
    if (!done)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_fiumargdb_passes)};
    return cmocka_run_group_tests_name("yost_check_data", tests, NULL, NULL);
}
