/* On recorded Yost data (FIUMARGDB rec11-13): the right-handed conversion of
 * the dataset reader (and the driver) is the right one. Between two rests,
 * integrating the converted gyro must carry the measured gravity and field
 * of the first rest onto those of the second; the other handedness (the gyro
 * mirrored like a plain vector) must not. Skips when ../shared/data is absent. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka_wrap.h"
#include "ht_dataset.h"
#include "ht_quat.h"

static double angle(const double a[3], const double b[3])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), nb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double c = d / (na * nb);
    return acos(c > 1 ? 1 : (c < -1 ? -1 : c)) * 57.29577951308232;
}
static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* median over movements of the gravity and field prediction errors (deg) */
/* rest: the 15-row mean of |gyro| below 0.15 rad/s (the README's motion detector) */
static double *g_smooth;

static void smooth_gyro(const struct ht_dataset_row *r, int64_t n)
{
    g_smooth = calloc((size_t)n, sizeof *g_smooth);
    for (int64_t i = 0; i < n; i++) {
        double s = 0;
        int c = 0;
        for (int64_t j = i - 7; j <= i + 7; j++)
            if (j >= 0 && j < n) {
                s += sqrt(r[j].gyro_rad_s[0] * r[j].gyro_rad_s[0] + r[j].gyro_rad_s[1] * r[j].gyro_rad_s[1] +
                          r[j].gyro_rad_s[2] * r[j].gyro_rad_s[2]);
                c++;
            }
        g_smooth[i] = s / c;
    }
}

static void evaluate(const struct ht_dataset_row *r, int64_t n, int wrong_hand, double *acc_med, double *mag_med, int *count)
{
    static double ea[4096], em[4096];
    int k = 0;
    int64_t i = 2;
    while (i < n - 200 && k < 4096) {
        /* a rest of at least 30 rows (0.25 s) */
        int64_t j = i;
        while (j < n && g_smooth[j] < 0.15)
            j++;
        if (j - i < 30) {
            i = j + 1;
            continue;
        }
        int64_t end_rest = j; /* integrate from here until the next rest */
        double q[4] = {1, 0, 0, 0};
        int64_t m = end_rest;
        int still = 0;
        for (; m < n && still < 30; m++) {
            double g[3] = {r[m].gyro_rad_s[0], r[m].gyro_rad_s[1], r[m].gyro_rad_s[2]};
            if (wrong_hand) { /* the rejected alternative: gyro mirrored like the vectors (x, y, -z) */
                g[0] = -g[0];
                g[1] = -g[1];
                g[2] = -g[2];
            }
            double gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            still = g_smooth[m] < 0.15 ? still + 1 : 0;
            double h = 0.5 * gn / 120.0, s = gn > 1e-12 ? sin(h) / gn : 0.5 / 120.0;
            double dq[4] = {cos(h), g[0] * s, g[1] * s, g[2] * s};
            ht_qmul(q, dq, q);
        }
        if (m >= n - 30)
            break;
        m -= 29; /* the first row of the new rest */
        /* means over 30 rows before the motion and 30 rows into the next rest */
        double a0[3] = {0}, a1[3] = {0}, m0[3] = {0}, m1[3] = {0};
        for (int t = 0; t < 30; t++)
            for (int c = 0; c < 3; c++) {
                a0[c] += r[end_rest - 1 - t].accel_m_s2[c];
                m0[c] += r[end_rest - 1 - t].mag_ut[c];
                a1[c] += r[m + t].accel_m_s2[c];
                m1[c] += r[m + t].mag_ut[c];
            }
        double pa[3], pm[3];
        ht_qrotate_inv(q, a0, pa);
        ht_qrotate_inv(q, m0, pm);
        /* only movements that turned the sensor, outside the distorted area */
        if (angle(a0, a1) > 10 && r[end_rest].pos_m[0] > 0.03 && r[m].pos_m[0] > 0.03) {
            ea[k] = angle(pa, a1);
            em[k] = angle(pm, m1);
            k++;
        }
        i = m;
    }
    qsort(ea, (size_t)k, sizeof ea[0], cmp);
    qsort(em, (size_t)k, sizeof em[0], cmp);
    *count = k;
    *acc_med = k ? ea[k / 2] : NAN;
    *mag_med = k ? em[k / 2] : NAN;
}

static int g_missing; /* recordings not found: the run is reported as skipped (exit 77), not passed */

static void test_convention_on_recorded_data(void **st)
{
    (void)st;
    const char *dir = getenv("HT_DATA_DIR");
    int done = 0;
    for (int rec = 11; rec <= 13; rec++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/fiumargdb/rec%d.csv", dir ? dir : "../shared/data", rec);
        FILE *f = fopen(path, "r");
        if (!f) {
            print_message("SKIP: %s not found (../shared/data absent)\n", path);
            g_missing++;
            continue;
        }
        fclose(f);
        struct ht_dataset_row *rows;
        int64_t n;
        char msg[512];
        assert_int_equal(ht_dataset_load(path, HT_DATASET_FIUMARGDB, &rows, &n, msg, sizeof msg), HT_DATASET_OK);
        smooth_gyro(rows, n);
        double am, mm, aw, mw;
        int k, kw;
        evaluate(rows, n, 0, &am, &mm, &k);
        evaluate(rows, n, 1, &aw, &mw, &kw);
        print_message("rec%d: %d movements; median error of the predicted gravity %.1f deg, field %.1f deg "
                      "(the other handedness: %.1f / %.1f deg)\n", rec, k, am, mm, aw, mw);
        assert_true(k >= 5);
        assert_true(am < 10.0 && mm < 45.0); /* the field also changes with position (H vs A): looser */
        assert_true(aw > 3 * am && mw > 2 * mm);
        free(rows);
        free(g_smooth);
        done++;
    }
    if (!done)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_convention_on_recorded_data)};
    int rc = cmocka_run_group_tests_name("fiumargdb_convention", tests, NULL, NULL);
    return rc ? rc : (g_missing ? 77 : 0);
}
