/* yost_proto: the Yost Labs 3-Space (firmware 2.x) binary protocol. Pure:
 * no I/O, no clock, no allocation. Facts: ../shared/docs/yost-3space-protocol.md
 *
 *  - commands: F7/F9 (wired) and F8/FA (wireless, logical id), checksum =
 *    sum of the bytes after the start byte, mod 256;
 *  - the wired response header (0xDD bitfield), decoded field by field;
 *  - streaming slots and their data, big-endian floats;
 *  - an incremental framer for header-framed responses that resynchronises
 *    byte by byte after garbage, validated by length, echo and checksum;
 *  - conversion from the sensor's left-handed natural axes to handtrack's
 *    right-handed sensor frame, SI units; 32-bit timestamp unwrapping. */
#ifndef YOST_PROTO_H
#define YOST_PROTO_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ht_yost_err {
    HT_YOST_OK = 0,
    HT_YOST_ERR_ARG = 1,     /* bad argument (caller bug) */
    HT_YOST_ERR_PROTO = 2,   /* malformed or unexpected data from the device */
    HT_YOST_ERR_IO = 3,      /* the port failed (errno kept by the I/O layer) */
    HT_YOST_ERR_TIMEOUT = 4, /* no (valid) answer in time */
    HT_YOST_ERR_NOTYOST = 5, /* the device does not answer like a 3-Space sensor */
    HT_YOST_ERR_SUPP = 6,    /* the sensor refused the command (failure bit set) */
} ht_yost_err;

const char *ht_yost_strerror(ht_yost_err e);

/* Start bytes */
enum { HT_YOST_START_WIRED = 0xF7, HT_YOST_START_WIRED_HDR = 0xF9, HT_YOST_START_WL = 0xF8, HT_YOST_START_WL_HDR = 0xFA };

/* Commands used by the driver */
enum {
    HT_YOST_CMD_TARED_QUAT = 0x00,
    HT_YOST_CMD_CORRECTED_ALL = 0x25,
    HT_YOST_CMD_CORRECTED_GYRO = 0x26,
    HT_YOST_CMD_CORRECTED_ACCEL = 0x27,
    HT_YOST_CMD_CORRECTED_COMPASS = 0x28,
    HT_YOST_CMD_CONFIDENCE = 0x2D,
    HT_YOST_CMD_SET_SLOTS = 0x50,
    HT_YOST_CMD_GET_SLOTS = 0x51,
    HT_YOST_CMD_SET_TIMING = 0x52,
    HT_YOST_CMD_GET_TIMING = 0x53,
    HT_YOST_CMD_GET_BATCH = 0x54,
    HT_YOST_CMD_START_STREAM = 0x55,
    HT_YOST_CMD_STOP_STREAM = 0x56,
    HT_YOST_CMD_GET_AXIS = 0x8F,
    HT_YOST_CMD_SET_HEADER = 0xDD,
    HT_YOST_CMD_GET_HEADER = 0xDE,
    HT_YOST_CMD_FIRMWARE = 0xDF,
    HT_YOST_CMD_COMMIT = 0xE1,
    HT_YOST_CMD_HARDWARE = 0xE6,
    HT_YOST_CMD_SERIAL = 0xED,
};

/* Response header bits (0xDD) */
enum {
    HT_YOST_HDR_SUCCESS = 0x01,   /* u8: 0 = success */
    HT_YOST_HDR_TIMESTAMP = 0x02, /* u32 us */
    HT_YOST_HDR_ECHO = 0x04,      /* u8 command echo, 0xFF for streamed packets */
    HT_YOST_HDR_CHECKSUM = 0x08,  /* u8 sum of the data bytes mod 256 */
    HT_YOST_HDR_LID = 0x10,       /* u8 logical id, 0xFE wired */
    HT_YOST_HDR_SERIAL = 0x20,    /* u32 */
    HT_YOST_HDR_LENGTH = 0x40,    /* u8 data length */
};
/* What the driver sets: enough for resync (echo, checksum, length) plus time. */
#define HT_YOST_DRIVER_HEADER (HT_YOST_HDR_SUCCESS | HT_YOST_HDR_TIMESTAMP | HT_YOST_HDR_ECHO | HT_YOST_HDR_CHECKSUM | HT_YOST_HDR_LENGTH)

uint8_t ht_yost_checksum(const uint8_t *p, size_t n);

/* Encode a command. start: one of the start bytes; lid used for F8/FA only.
 * Returns the packet length, or 0 if cap is too small / args bad. */
size_t ht_yost_encode_command(uint8_t *out, size_t cap, uint8_t start, uint8_t lid, uint8_t cmd, const uint8_t *params,
                              size_t nparams);

/* Header */
struct ht_yost_header {
    uint32_t bits;
    uint8_t status;      /* 0 = success */
    uint32_t timestamp_us;
    uint8_t echo;
    uint8_t checksum;
    uint8_t lid;
    uint32_t serial;
    uint8_t length;
};
size_t ht_yost_header_size(uint32_t bits); /* bytes for bits 0..6 */
/* Decode a header of the given bits from p (n >= header_size). */
ht_yost_err ht_yost_header_decode(uint32_t bits, const uint8_t *p, size_t n, struct ht_yost_header *h);
/* Encode (emulator side). Returns bytes written or 0. */
size_t ht_yost_header_encode(const struct ht_yost_header *h, uint8_t *out, size_t cap);

/* Big-endian helpers */
uint32_t ht_yost_be_u32(const uint8_t *p);
float ht_yost_be_f32(const uint8_t *p);
void ht_yost_put_u32(uint8_t *p, uint32_t v);
void ht_yost_put_f32(uint8_t *p, float v);

/* Data length of a streamable command (slot), or -1 if unknown / not supported. */
int ht_yost_slot_data_len(uint8_t cmd);

/* Streaming slots: up to 8 commands, 0xFF = empty. */
struct ht_yost_slots {
    uint8_t cmd[8];
};
/* The driver's slots: corrected gyro/accel/compass, tared quaternion, confidence. */
void ht_yost_slots_driver(struct ht_yost_slots *s);
/* Total data length of the slots, or -1 if a slot is not supported. */
int ht_yost_slots_data_len(const struct ht_yost_slots *s);

/* One decoded streamed packet, in the sensor's own (natural, left-handed) axes and units. */
struct ht_yost_data {
    int has_gyro, has_accel, has_mag, has_quat, has_confidence;
    float gyro_rad_s[3];
    float accel_g[3];
    float mag_gauss[3];
    float quat_xyzw[4];
    float confidence;
};
ht_yost_err ht_yost_decode_slots(const struct ht_yost_slots *s, const uint8_t *data, size_t n, struct ht_yost_data *out);
/* Encode (emulator side): data for the slots. Returns bytes or 0. */
size_t ht_yost_encode_slots(const struct ht_yost_slots *s, const struct ht_yost_data *in, uint8_t *out, size_t cap);

/* Plausibility (no NaN/Inf, magnitudes a real sensor can give, |q| ~ 1,
 * confidence in [0,1]). Returns 1 if plausible. */
int ht_yost_data_plausible(const struct ht_yost_data *d);

/* Natural left-handed axes (X right, Y up, Z forward) -> handtrack's
 * right-handed sensor frame (X right, Y up, Z backward): vectors (x, y, -z),
 * rates (-x, -y, z) (pseudo-vector), quaternion [w, -x, -y, z]. SI units:
 * accel g -> m/s^2 (9.80665), gauss -> uT (100). */
void ht_yost_to_si_rh(const struct ht_yost_data *d, double gyro_rad_s[3], double accel_m_s2[3], double mag_ut[3],
                      double quat_wxyz[4]);

/* 32-bit microsecond timestamp -> 64-bit, unwrapped. */
struct ht_yost_unwrap {
    int have;
    uint32_t last;
    int64_t high;
};
int64_t ht_yost_unwrap_push(struct ht_yost_unwrap *u, uint32_t ts);

/* Incremental framer for header-framed responses and streamed packets.
 * Requires the header to contain SUCCESS, ECHO, CHECKSUM and LENGTH. */
struct ht_yost_frame {
    struct ht_yost_header h;
    const uint8_t *data; /* valid until the next framer call */
    size_t len;
};

#define HT_YOST_FRAMER_BUF 1024
struct ht_yost_framer {
    uint32_t bits;
    size_t hdr;
    int expect_stream_len;    /* >= 0: streamed packets (echo 0xFF) must have this length */
    uint8_t buf[HT_YOST_FRAMER_BUF];
    size_t n;                 /* bytes in buf */
    size_t consumed;          /* bytes of the frame returned last, dropped on the next call */
    int in_sync;
    /* counters */
    uint64_t frames, bytes_dropped, checksum_errors, resyncs, length_errors;
};
ht_yost_err ht_yost_framer_init(struct ht_yost_framer *f, uint32_t header_bits, int expect_stream_len);
/* Append bytes; returns the number accepted (less than n when the buffer is full: call next first). */
size_t ht_yost_framer_feed(struct ht_yost_framer *f, const uint8_t *p, size_t n);
/* 1 and *out when a valid frame is available, 0 when more bytes are needed. */
int ht_yost_framer_next(struct ht_yost_framer *f, struct ht_yost_frame *out);
void ht_yost_framer_reset(struct ht_yost_framer *f);

#ifdef __cplusplus
}
#endif
#endif
