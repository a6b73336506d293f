/* Converting between handtrack's LCM messages and the filter core's structs. */
#ifndef HT_FILTER_SAMPLE_CONV_H
#define HT_FILTER_SAMPLE_CONV_H

#include <string.h>

#include "ht_filter.h"
#include "ht_filter_diag_t.h"
#include "ht_imu_t.h"
#include "ht_orient_t.h"

/* Device time when the sample has one, else host time. */
static inline void ht_imu_to_sample(const ht_imu_t *m, ht_filter_sample *s)
{
    memset(s, 0, sizeof *s);
    s->t_us = m->device_utime >= 0 ? m->device_utime : m->utime;
    memcpy(s->gyro_rad_s, m->gyro_rad_s, sizeof s->gyro_rad_s);
    memcpy(s->accel_m_s2, m->accel_m_s2, sizeof s->accel_m_s2);
    memcpy(s->mag_ut, m->mag_ut, sizeof s->mag_ut);
    s->has_mag = m->has_mag;
    s->has_confidence = m->has_confidence;
    s->confidence = m->confidence;
}

static inline void ht_fill_orient(ht_orient_t *o, const ht_imu_t *m, const char *mode, const ht_filter_output *out)
{
    o->utime = m->utime;
    o->device_utime = m->device_utime;
    o->seq = m->seq;
    o->sensor = m->sensor;
    o->mode = (char *)mode;
    memcpy(o->q_wxyz, out->q_wxyz, sizeof o->q_wxyz);
    o->flags = (int32_t)out->flags;
}

static inline void ht_fill_diag(ht_filter_diag_t *d, const ht_imu_t *m, const char *mode, const ht_filter_diag *g)
{
    d->utime = m->utime;
    d->seq = m->seq;
    d->sensor = m->sensor;
    d->mode = (char *)mode;
    memcpy(d->gyro_bias_rad_s, g->gyro_bias_rad_s, sizeof d->gyro_bias_rad_s);
    memcpy(d->gyro_bias_slope_rad_s2, g->gyro_bias_slope_rad_s2, sizeof d->gyro_bias_slope_rad_s2);
    d->bias_n_samples = g->bias_n_samples;
    d->gyro_max_avg_rad_s = g->gyro_max_avg_rad_s;
    d->is_static = g->is_static;
    d->alpha = g->alpha;
    d->mu = g->mu;
    d->acc_corr_angle_rad = g->acc_corr_angle_rad;
    d->mag_corr_angle_rad = g->mag_corr_angle_rad;
    d->mag_norm_ut = g->mag_norm_ut;
    d->mag_dip_rad = g->mag_dip_rad;
    d->dt_s = g->dt_s;
    d->n_samples = g->n_samples;
    d->n_rejected_nonfinite = g->n_rejected_nonfinite;
    d->n_rejected_range = g->n_rejected_range;
    d->n_dt_nonpositive = g->n_dt_nonpositive;
    d->n_gaps = g->n_gaps;
    d->n_clock_jumps = g->n_clock_jumps;
}

#endif
