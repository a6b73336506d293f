/* Tests: a simulator sample as the filter's input (the field and the confidence always present). */
#ifndef HT_TEST_SIM_H
#define HT_TEST_SIM_H
#include <string.h>

#include "ht_filter.h"
#include "ht_sim.h"

static inline void ht_test_sim_to_sample(const struct ht_sim_sample *s, ht_filter_sample *o)
{
    memset(o, 0, sizeof *o);
    o->t_us = s->t_us;
    memcpy(o->gyro_rad_s, s->gyro_rad_s, sizeof o->gyro_rad_s);
    memcpy(o->accel_m_s2, s->accel_m_s2, sizeof o->accel_m_s2);
    memcpy(o->mag_ut, s->mag_ut, sizeof o->mag_ut);
    o->has_mag = 1;
    o->has_confidence = 1;
    o->confidence = s->confidence;
}
#endif
