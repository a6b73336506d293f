/* yost3_emu: the sensor side of the 3-Space 3.x protocol, as a pure state
 * machine (bytes in -> bytes out; no I/O, no clock: the caller passes the
 * sensor clock). What it answers (docs/yost-v3.md, "The emulator"):
 *  - F7/F9 commands of Yost's 3.x table: F7 = data only, F9 = the header of
 *    the `header` setting + data; the gets of its data model (orientation
 *    tared and untared, corrected/raw gyro, accel, mag by part 0 and primary,
 *    confidence, u64 time stamp), tare, set time stamp, streaming label and
 *    batch, start/stop streaming, commit (counted, no effect); other commands
 *    of the table: F9 = a header with status 1 and no data, F7 = nothing;
 *    numbers not in the table cannot be framed: the byte is dropped;
 *  - binary settings reads FA/FC and writes FB/FD, ASCII `?k;k\n` and
 *    `!k=v;k=v\n`, for the keys it stores (yost3_emu.c k_keys), unknown keys
 *    answered <KEY_ERROR> (reads) or err 1 (writes);
 *  - streaming: packets of the 16 slots with echo 84, at stream_interval /
 *    stream_hz, after stream_delay, ending after stream_duration or
 *    stream_count (stream_mode); data in the sensor's axis_order frame.
 * Bytes that start nothing it knows (the probe's U's, garbage) are dropped one
 * at a time; frames with a bad checksum are ignored and counted. */
#ifndef YOST3_EMU_H
#define YOST3_EMU_H

#include <stddef.h>
#include <stdint.h>

#include "yost3_proto.h"
#include "yost_proto.h" /* struct ht_yost_data: the emulator's sensor model output, natural axes */

#ifdef __cplusplus
extern "C" {
#endif

struct ht_yost3_emu {
    /* settings */
    uint8_t header;
    struct ht_yost3_slots slots;
    uint32_t interval_us, delay_us; /* stream_interval (>= 500), stream_delay */
    float duration_s;
    uint8_t stream_mode;
    uint64_t stream_count;
    uint64_t serial;
    uint8_t debug_mode, filter_mode, axis_offset_enabled, pm_mode;
    char axis_order[8];
    struct ht_yost3_axes axes;                  /* axis_order as a signed permutation */
    int64_t clock_offset_us;                    /* `timestamp` = the caller's clock + this */
    float tare_xyzw[4];
    /* the data model's latest sample (natural axes), for gets */
    struct ht_yost_data cur;
    /* streaming state */
    int streaming;
    int stream_header; /* started with F9: packets carry the header */
    uint64_t stream_start_us, stream_sent;
    /* input */
    uint8_t in[4096];
    size_t n_in;
    /* counters */
    uint64_t n_commands, n_bad_checksum, n_unsupported, n_commits, n_packets, n_settings_reads, n_settings_writes,
        n_ascii, n_dropped;
    /* injected faults (set by the caller after init) */
    unsigned flip_reply_keys;   /* binary settings read replies still to damage: bit 0 of their first key's
                                   first byte flipped (serial_number -> rerial_number), the checksum left */
    uint64_t n_damaged_replies; /* replies so damaged */
    int ascii_noise;            /* a 0x00 byte (line noise) before each ASCII answer, the probe's included */
};

void ht_yost3_emu_init(struct ht_yost3_emu *e, uint64_t serial);
/* Host bytes in; replies to out (up to cap). now_us: the sensor clock (us since power-up). */
size_t ht_yost3_emu_input(struct ht_yost3_emu *e, const uint8_t *p, size_t n, uint64_t now_us, uint8_t *out,
                          size_t cap);
/* The model's current sample (natural axes): what gets answer. */
void ht_yost3_emu_set_sample(struct ht_yost3_emu *e, const struct ht_yost_data *d);
/* A streamed packet of the current slots from d at now_us (also becomes the current sample).
 * Returns bytes, 0 when not streaming or when the stream just ended (duration / count). */
size_t ht_yost3_emu_packet(struct ht_yost3_emu *e, const struct ht_yost_data *d, uint64_t now_us, uint8_t *out,
                           size_t cap);
/* The sensor clock as the `timestamp` setting and command 94 give it. */
uint64_t ht_yost3_emu_time(const struct ht_yost3_emu *e, uint64_t now_us);

#ifdef __cplusplus
}
#endif
#endif
