/* tools/datasets/ht_dataset: rows that are not numbers a recording can hold. Which bugs: a time of
 * inf or nan turned into an unspecified t_us by llround (the accuracy bench then scores garbage), a
 * truth with a NaN in x, y or z (only w was checked) or an isTracked of NaN (NaN != 0 is true)
 * counted as a valid truth. */
#include "cmocka_wrap.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ht_dataset.h"

static char g_path[64];

static void write_file(const char *text)
{
    snprintf(g_path, sizeof g_path, "/tmp/ht-dataset-XXXXXX");
    int fd = mkstemp(g_path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static const char *k_broad = "t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,q_w,q_x,q_y,q_z,movement\n";

static void test_broad_times_and_truth(void **st)
{
    (void)st;
    char text[1024];
    snprintf(text, sizeof text,
             "%s0.01,0,0,0,0,0,9.8,20,0,-40,1,0,0,0,1\n"
             "0.02,0,0,0,0,0,9.8,20,0,-40,1,nan,0,0,1\n"
             "0.03,0,0,0,0,0,9.8,20,0,-40,nan,0,0,0,1\n"
             "0.04,0,0,0,0,0,9.8,20,0,-40,0,0,0,0,1\n"
             "inf,0,0,0,0,0,9.8,20,0,-40,1,0,0,0,1\n",
             k_broad);
    write_file(text);
    ht_dataset_err e;
    char msg[256];
    struct ht_dataset *d = ht_dataset_open(g_path, -1, &e, msg, sizeof msg);
    assert_non_null(d);
    struct ht_dataset_row r;
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_OK);
    assert_int_equal(r.t_us, 10000);
    assert_true(r.truth_valid);
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_OK);
    assert_false(r.truth_valid); /* q_x NaN */
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_OK);
    assert_false(r.truth_valid); /* q_w NaN */
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_OK);
    assert_false(r.truth_valid); /* a zero quaternion */
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_ERR_FORMAT);
    assert_non_null(strstr(msg, "row 5")); /* the row, and what is wrong with it */
    assert_non_null(strstr(msg, "not a finite time"));
    ht_dataset_close(d);
    unlink(g_path);
    const char *bad[] = {"nan", "-inf", "1e300", "NaN"};
    for (int k = 0; k < 4; k++) {
        snprintf(text, sizeof text, "%s%s,0,0,0,0,0,9.8,20,0,-40,1,0,0,0,1\n", k_broad, bad[k]);
        write_file(text);
        d = ht_dataset_open(g_path, -1, &e, msg, sizeof msg);
        assert_non_null(d);
        assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_ERR_FORMAT);
        ht_dataset_close(d);
        unlink(g_path);
    }
}

static void test_fiumargdb_truth(void **st)
{
    (void)st;
    const char *head = "Timestamp,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,cam_qw,cam_qx,cam_qy,cam_qz,"
                       "ss_qw,ss_qx,ss_qy,ss_qz,stillness,isTracked,pos_x,pos_y,pos_z\n";
    char text[1024];
    snprintf(text, sizeof text,
             "%s0,0,0,0,0,0,1,0.2,0,-0.4,1,0,0,0,1,0,0,0,0.5,1,0.5,0,0\n"
             "1,0,0,0,0,0,1,0.2,0,-0.4,1,0,0,0,1,0,0,0,0.5,nan,0.5,0,0\n"
             "2,0,0,0,0,0,1,0.2,0,-0.4,1,0,inf,0,1,0,0,0,0.5,1,0.5,0,0\n"
             "3,0,0,0,0,0,1,0.2,0,-0.4,1,0,0,0,1,0,0,0,0.5,0,0.5,0,0\n",
             head);
    write_file(text);
    ht_dataset_err e;
    char msg[256];
    struct ht_dataset *d = ht_dataset_open(g_path, -1, &e, msg, sizeof msg);
    assert_non_null(d);
    assert_int_equal(ht_dataset_get_kind(d), HT_DATASET_FIUMARGDB);
    struct ht_dataset_row r;
    const int want[] = {1, 0, 0, 0}; /* tracked; isTracked NaN; a component inf; not tracked */
    for (int k = 0; k < 4; k++) {
        assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_OK);
        assert_int_equal(r.truth_valid, want[k]);
    }
    assert_int_equal(ht_dataset_next(d, &r, msg, sizeof msg), HT_DATASET_EOF);
    ht_dataset_close(d);
    unlink(g_path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_broad_times_and_truth), cmocka_unit_test(test_fiumargdb_truth)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
