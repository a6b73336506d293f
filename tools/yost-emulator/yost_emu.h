/* yost_emu: the sensor side of the Yost 3-Space protocol subset the driver
 * uses, as a pure state machine (bytes in -> bytes out; no I/O, no clock).
 * Answers as the real sensor does: F7 = data only, F9 = response header
 * (the bits set with 0xDD) + data; unsupported commands get the failure bit
 * with F9 and silence with F7; bad checksums are ignored. */
#ifndef YOST_EMU_H
#define YOST_EMU_H

#include <stddef.h>
#include <stdint.h>

#include "yost_proto.h"

#ifdef __cplusplus
extern "C" {
#endif

struct ht_yost_emu {
    uint32_t header_bits;
    struct ht_yost_slots slots;
    uint32_t interval_us, duration_us, delay_us;
    int streaming;
    int stream_header;     /* started with F9: packets carry the header */
    uint32_t serial;
    char firmware[12];
    char hardware[32];
    uint8_t axis;          /* axis directions (0x8F / 0x74); streamed data is in these axes */
    uint8_t in[1024];
    size_t n_in;
    /* counters */
    uint64_t n_commands, n_bad_checksum, n_unsupported, n_commits, n_packets;
};

void ht_yost_emu_init(struct ht_yost_emu *e, uint32_t serial);
/* Feed host bytes; replies go to out (up to cap). now_us: the sensor clock
 * (for header time stamps). Returns the reply bytes written. */
size_t ht_yost_emu_input(struct ht_yost_emu *e, const uint8_t *p, size_t n, uint32_t now_us, uint8_t *out, size_t cap);
/* A streamed packet for the current slots from d (in the sensor's natural axes; streamed in the
 * configured axis directions, e->axis). Returns bytes or 0. */
size_t ht_yost_emu_packet(struct ht_yost_emu *e, const struct ht_yost_data *d, uint32_t ts_us, uint8_t *out, size_t cap);

#ifdef __cplusplus
}
#endif
#endif
