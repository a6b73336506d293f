/* yost_emu: the sensor side of the Yost 3-Space 2.x protocol of a wired USB
 * sensor, as a pure state machine (bytes in -> bytes out; no I/O, no clock:
 * the caller passes the time and the filter's current sample).
 *
 * Every command of the 2.x command table (yost_cmd_table.c) is parsed with
 * its parameter length. Answers as the real sensor does: F7 = data only,
 * F9 = response header (the bits set with 0xDD) + data; a command the unit
 * cannot do (unknown, wireless/battery or dongle only, a bad value) gets the
 * failure byte (non-zero, length 0) with F9 and silence with F7, after its
 * parameters were consumed; bad checksums are ignored.
 *
 * The data model (docs/yost-protocol.md, "The emulator's model"): the
 * caller's sample (untared orientation, corrected gyro / accel / compass,
 * confidence, temperature) is the filter's output; every other
 * representation is computed from it: tared (0x60-0x62) and offset
 * (0x13/0x15) orientation as quaternion, Euler angles in the decomposition
 * order of 0x10, rotation matrix, axis-angle, two vectors; normalized, raw
 * (calibration coefficients and ranges) and linear acceleration. Settings
 * are stored and read back, committed with 0xE1 and restored by the
 * software reset 0xE2. Streaming timing (0x52: interval, duration, delay;
 * interval 0 = every filter cycle) is scheduled by ht_yost_emu_stream_due. */
#ifndef YOST_EMU_H
#define YOST_EMU_H

#include <stddef.h>
#include <stdint.h>

#include "yost_proto.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One output of the sensor's filter loop: natural (left-handed) axes, sensor units. quat_xyzw in d:
 * the untared orientation (sensor -> global). */
struct ht_yost_emu_sample {
    struct ht_yost_data d;
    float temp_c;
    uint64_t t_us; /* the caller's sensor clock of the sample (before 0x5F's adjustment) */
};

/* What is stored and read back besides the header, slots, timing and axes (the fields of struct
 * ht_yost_emu); all of it is committed (0xE1) and restored by the software reset (0xE2). */
struct ht_yost_emu_settings {
    uint8_t euler_order, ref_mode, oversample, gyro_on, accel_on, compass_on, accel_range, filter_mode;
    uint8_t avg_mode, gyro_range, compass_range, cal_mode, led_mode, sleep_mode, joystick_on, mouse_on, mouse_abs;
    uint8_t present[2];
    uint8_t mag_threshold[16], accel_threshold[8]; /* stored as sent (f32 u32 f32 f32 / f32 u32) */
    uint32_t update_rate_us, uart_baud;
    float avg_percent;
    float compass_ref[3], accel_ref[3];
    float accel_trust[2], compass_trust[2];
    float cal[3][12]; /* 0 compass, 1 accel, 2 gyro: matrix (row-major) + bias */
    float led_rgb[3];
    float tare_xyzw[4], offset_xyzw[4], base_offset_xyzw[4];
    uint8_t control_mode[2][8];
    float control_data[2][8][10];
    float ortho[2][24][3];
};

struct ht_yost_emu {
    uint32_t header_bits;
    struct ht_yost_slots slots;
    uint32_t interval_us, duration_us, delay_us;
    uint8_t axis; /* 0x74 / 0x8F */
    struct ht_yost_emu_settings set;
    struct { /* what 0xE1 committed */
        uint32_t header_bits;
        struct ht_yost_slots slots;
        uint32_t interval_us, duration_us, delay_us;
        uint8_t axis;
        struct ht_yost_emu_settings set;
    } committed;
    int streaming;
    int stream_header;   /* started with F9: packets carry the header */
    uint64_t stream_next_us, stream_end_us; /* the next packet's due time; 0 end = until 0x56 */
    uint32_t serial;
    char firmware[12];
    char hardware[32];
    uint32_t filter_period_us; /* the filter loop's period (interval 0 streams at it); default 1000 */
    float up_w[3], north_w[3]; /* the global frame: up (what the accelerometer reads at rest), north */
    struct ht_yost_emu_sample cur; /* the filter's latest output (ht_yost_emu_set_sample) */
    int cur_used;                  /* a reply carried cur (the caller publishes its truth) */
    int32_t clock_adjust_us;       /* 0x5F: sensor time = caller's clock + this */
    float diff_prev[4];            /* 0x05: the tared orientation at the previous call */
    int have_diff_prev;
    uint8_t in[1024];
    size_t n_in;
    /* counters */
    uint64_t n_commands, n_bad_checksum, n_unsupported, n_commits, n_packets, n_resets;
    /* injected faults (set by the caller after init) */
    uint32_t get_header_xor; /* 0xDE (get header) answers the header set XOR this (a unit that did not take it) */
};

void ht_yost_emu_init(struct ht_yost_emu *e, uint32_t serial);
/* The filter's latest output: what gets, streamed packets and 0x60 (tare) read. */
void ht_yost_emu_set_sample(struct ht_yost_emu *e, const struct ht_yost_emu_sample *s);
/* Feed host bytes; replies go to out (up to cap). now_us: the caller's sensor clock (0x55 schedules
 * from it; header time stamps are the current sample's). Returns the reply bytes written. */
size_t ht_yost_emu_input(struct ht_yost_emu *e, const uint8_t *p, size_t n, uint64_t now_us, uint8_t *out, size_t cap);
/* Streaming: 1 and *due_us when a packet is due at now_us (then call ht_yost_emu_packet with the
 * sample of *due_us); the schedule advances by the interval, and the stream ends after the duration.
 * 0 when none is due. */
int ht_yost_emu_stream_due(struct ht_yost_emu *e, uint64_t now_us, uint64_t *due_us);
/* Microseconds until the next packet is due (0 if due), or -1 when not streaming. */
int64_t ht_yost_emu_stream_wait(const struct ht_yost_emu *e, uint64_t now_us);
/* The sensor's time stamp (0x5F-adjusted) of the caller's clock t_us. */
uint32_t ht_yost_emu_stamp(const struct ht_yost_emu *e, uint64_t t_us);
/* A streamed packet for the current slots from d (the untared orientation in d->quat_xyzw; the rest
 * of the model from the current sample), stamped ts_us. Returns bytes or 0. */
size_t ht_yost_emu_packet(struct ht_yost_emu *e, const struct ht_yost_data *d, uint32_t ts_us, uint8_t *out, size_t cap);
/* The data of one streamable get (0x00-0x0C, 0x20-0x2D, 0x40-0x43, 0xFA) from sample s, into out
 * (>= its length). Returns the length, or -1 if the unit has no such data. */
int ht_yost_emu_data(struct ht_yost_emu *e, uint8_t cmd, const struct ht_yost_emu_sample *s, uint8_t *out);

#ifdef __cplusplus
}
#endif
#endif
