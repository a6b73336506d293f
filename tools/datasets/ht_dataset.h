/* ht_dataset: readers for the recorded datasets (BROAD CSV, FIUMARGDB CSV)
 * into handtrack's conventions: right-handed sensor frame, SI units,
 * Hamilton scalar-first quaternions mapping sensor -> reference.
 *
 * FIUMARGDB is in the Yost's left-handed axes; the reader applies the
 * mirror documented in ../shared/data/fiumargdb/README.md: acc and mag
 * (x, y, -z), gyro (-x, -y, +z) (a pseudo-vector), quaternions
 * [w, -x, -y, z]. Its rows are placed on the 120 Hz row clock (the
 * logged time stamps stall); accel g -> m/s^2, mag gauss -> uT. */
#ifndef HT_DATASET_H
#define HT_DATASET_H

#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ht_dataset_err {
    HT_DATASET_OK = 0,
    HT_DATASET_ERR_IO = 1,      /* cannot open/read (errno kept) */
    HT_DATASET_ERR_FORMAT = 2,  /* header lacks a column, or a row does not parse */
    HT_DATASET_ERR_ARG = 3,
    HT_DATASET_EOF = 4,
} ht_dataset_err;

typedef enum ht_dataset_kind { HT_DATASET_BROAD = 0, HT_DATASET_FIUMARGDB = 1 } ht_dataset_kind;

struct ht_dataset_row {
    int64_t index;               /* row number from 0 */
    int64_t t_us;                /* sample time, us from the first row */
    double gyro_rad_s[3];
    double accel_m_s2[3];
    double mag_ut[3];
    int has_confidence;
    double confidence;
    int has_onboard_quat;
    double onboard_quat_wxyz[4]; /* FIUMARGDB: the Yost onboard KF */
    int truth_valid;             /* 0: NaN (BROAD) or untracked (FIUMARGDB) */
    double truth_wxyz[4];
    int has_pos;
    double pos_m[3];
    int movement;                /* BROAD movement mask; FIUMARGDB: 1 */
    int segment;                 /* FIUMARGDB: 0 before B, 1 at B, 2 after B; BROAD -1 */
};

struct ht_dataset;

/* Kind guessed from the header when kind < 0. */
struct ht_dataset *ht_dataset_open(const char *path, int kind, ht_dataset_err *err, char *msg, size_t msglen);
ht_dataset_err ht_dataset_next(struct ht_dataset *d, struct ht_dataset_row *row, char *msg, size_t msglen);
ht_dataset_kind ht_dataset_get_kind(const struct ht_dataset *d);
void ht_dataset_close(struct ht_dataset *d);
const char *ht_dataset_strerror(ht_dataset_err e);

/* Whole file into memory; *rows malloc'd (free()). Returns HT_DATASET_OK. */
ht_dataset_err ht_dataset_load(const char *path, int kind, struct ht_dataset_row **rows, int64_t *n, char *msg,
                               size_t msglen);

#ifdef __cplusplus
}
#endif
#endif
