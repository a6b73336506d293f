/* One dataset row as the ht_imu_t sample that ht-filter-offline filters (and the oracle test's
 * dataset_to_log writes): host and device time the row's time, seq its index, the field always
 * present. Header only; needs the generated ht_imu_t. */
#ifndef HT_DATASET_IMU_H
#define HT_DATASET_IMU_H

#include <string.h>

#include "ht_dataset.h"
#include "ht_imu_t.h"

/* sensor: borrowed, must outlive m */
static inline void ht_dataset_row_to_imu(const struct ht_dataset_row *row, char *sensor, ht_imu_t *m)
{
    memset(m, 0, sizeof *m);
    m->utime = row->t_us;
    m->device_utime = row->t_us;
    m->seq = row->index;
    m->sensor = sensor;
    memcpy(m->gyro_rad_s, row->gyro_rad_s, sizeof m->gyro_rad_s);
    memcpy(m->accel_m_s2, row->accel_m_s2, sizeof m->accel_m_s2);
    memcpy(m->mag_ut, row->mag_ut, sizeof m->mag_ut);
    m->has_mag = 1;
    m->has_confidence = (int8_t)row->has_confidence;
    m->confidence = (float)row->confidence;
}

#endif
