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
    HT_YOST_CMD_SET_AXIS = 0x74,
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

/* Wireless (through a dongle, F8/FA with a logical id 0..14). An F8 reply, an F8-started streamed
 * packet and a manual-flush (0xB4/0xB5) reply are [status u8][lid u8], then, only when status is 0,
 * [len u8][data]; a failure (any non-zero status) is those 2 bytes alone. FA replies carry the dongle's
 * wireless response header (0xDB bits, the same fields as 0xDD's) instead. A sensor streams at most
 * 96 data bytes per packet over the radio. */
#define HT_YOST_WL_MAX_LID 14
#define HT_YOST_WL_MAX_DATA 96
/* What the driver sets on a dongle (0xDB): its wired header plus the logical id and the serial number,
 * so that a frame whose lid byte (not covered by the checksum) was damaged is not given to another
 * sensor: the lid and the serial must agree. */
#define HT_YOST_DRIVER_WL_HEADER (HT_YOST_DRIVER_HEADER | HT_YOST_HDR_LID | HT_YOST_HDR_SERIAL)
struct ht_yost_wl_reply {
    uint8_t status; /* 0 = success */
    uint8_t lid;
    const uint8_t *data; /* into the parsed bytes; NULL on failure */
    size_t len;
};
/* 1 with *r and *used (the reply's bytes) when p[0..n) starts with a complete reply; 0 when more bytes
 * are needed; -1 when p cannot start one (a logical id above 14). */
int ht_yost_wl_reply_parse(const uint8_t *p, size_t n, struct ht_yost_wl_reply *r, size_t *used);
/* Encode one (emulator side): failure when status != 0 (data ignored). Returns bytes or 0. */
size_t ht_yost_wl_reply_encode(uint8_t status, uint8_t lid, const uint8_t *data, size_t len, uint8_t *out, size_t cap);

/* Big-endian helpers */
uint32_t ht_yost_be_u32(const uint8_t *p);
float ht_yost_be_f32(const uint8_t *p);
void ht_yost_put_u32(uint8_t *p, uint32_t v);
void ht_yost_put_f32(uint8_t *p, float v);

/* The 2.x command table (yost_cmd_table.c): every command of Yost's 2.x API with its parameter and
 * reply lengths in bytes, and the units it exists on. reply_len -1: it varies (0x54, the slots'). */
enum {
    HT_YOST_ON_USB = 0x01,     /* a wired sensor (USB, and the base class every sensor shares) */
    HT_YOST_ON_WL = 0x02,      /* a wireless sensor only (battery, radio settings) */
    HT_YOST_ON_DONGLE = 0x04,  /* a dongle */
    HT_YOST_STREAMABLE = 0x08, /* may be put in a streaming slot */
};
struct ht_yost_cmd_info {
    uint8_t cmd;
    uint8_t param_len;
    int16_t reply_len;
    uint8_t units; /* HT_YOST_ON_* | HT_YOST_STREAMABLE */
    const char *name; /* the API's name */
};
/* The entry of a command, NULL if the 2.x protocol has none. */
const struct ht_yost_cmd_info *ht_yost_cmd_info(uint8_t cmd);
/* The whole table, sorted by command byte; *n entries. */
const struct ht_yost_cmd_info *ht_yost_cmd_table(size_t *n);

/* Data length of a streamable command (slot; 0xFF = empty: 0), or -1 if it cannot stream. */
int ht_yost_slot_data_len(uint8_t cmd);

/* Streaming slots: up to 8 commands, 0xFF = empty. */
struct ht_yost_slots {
    uint8_t cmd[8];
};
/* The driver's slots: confidence, corrected gyro/accel/compass, tared quaternion (last: see the .c). */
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

/* Plausibility of one decoded sample, and of its device time stamp against
 * the stream so far. The Yost checksum is an 8-bit sum of the data only: two
 * bit flips that cancel (same bit, opposite directions) pass it, and the
 * header's time stamp is not covered at all. What a real sensor cannot send
 * is rejected, each for one reason (the first that applies, in this order):
 *  - NONFINITE: a NaN or infinite float;
 *  - RANGE: a component beyond the sensor's largest full scale (2.x: gyro
 *    2000 deg/s, accelerometer 8 g, compass 8.1 G; 0x7D/0x79/0x7E) with 20 %
 *    for the calibration's scale, i.e. 41.9 rad/s, 9.6 g, 9.72 G;
 *  - TINY: a non-zero gyro, accelerometer or compass component below 1e-9
 *    (rad/s, g, gauss): far below what the sensor resolves (FIUMARGDB's
 *    smallest non-zero values: 1.2e-3 rad/s, 2.4e-4 g, 1.2e-6 G); a bit
 *    flip in a high exponent bit makes such values;
 *  - QUAT: | |q| - 1 | > 1e-5 (the sensor normalises in float: in the
 *    FIUMARGDB recordings <= 4e-7 in 99.9 % of the rows, 4.2e-6 at worst);
 *  - CONFIDENCE: the confidence factor outside [0, 1];
 *  - JUMP: a change from the previous accepted sample that the physics do
 *    not allow in the device time between them (at least one configured
 *    sample interval: time stamps closer than that are jitter, the samples
 *    are one interval apart on the sensor): a gyro component faster than
 *    5000 rad/s^2 (12x the largest step in FIUMARGDB, 3.5 rad/s in one 8.3 ms
 *    row), or the magnetic field's magnitude by more than 100 uT per 10 ms
 *    (at least 100 uT: a rotation leaves it unchanged; moving over FIUMARGDB's
 *    steel bars changed it by at most 37 uT in one row). The accelerometer has
 *    no jump limit: a shock takes it from rest to full scale within a sample.
 *    A jump the next sample confirms was real: that one is accepted;
 *  - TIME_ORDER: the time stamp does not follow the previous one (backwards,
 *    equal, or more than the largest gap later: 1 s, or at rates below
 *    about 2 Hz two sample intervals + 10 ms, so that jitter and one lost
 *    sample pass at 1 Hz). A jump of more than that either way that the next
 *    packet follows (within the gap) was real (a clock reset): that one is
 *    accepted. A smaller step back never is: published time stamps always
 *    increase (the stream is published again once it has passed the last);
 *  - TIME_AHEAD: the time stamp is later than the host clock allows: the
 *    host-minus-device offset is below its running minimum (the fastest
 *    delivery seen) by more than 10 ms. Load on the host only delays
 *    reception; a device clock that runs fast is followed (each accepted
 *    sample lowers the minimum); a minimum not reached yet (every sample so
 *    far late by more than 10 ms) is confirmed by the next sample, which is
 *    then accepted.
 * A flip in a low bit of the time stamp (below the sample interval, or below
 * the 10 ms slack upwards) cannot be told from jitter and is not caught. */
enum ht_yost_reject {
    HT_YOST_REJ_NONE = 0,
    HT_YOST_REJ_DECODE,     /* (the driver's: data does not decode for the slots) */
    HT_YOST_REJ_NONFINITE,
    HT_YOST_REJ_RANGE,
    HT_YOST_REJ_TINY,
    HT_YOST_REJ_QUAT,
    HT_YOST_REJ_CONFIDENCE,
    HT_YOST_REJ_JUMP,
    HT_YOST_REJ_TIME_ORDER,
    HT_YOST_REJ_TIME_AHEAD,
    HT_YOST_REJ_STATUS,     /* (the driver's: a streamed packet with a non-zero (failure) status byte) */
    HT_YOST_REJ_N
};
const char *ht_yost_reject_name(int reason);
/* What the framer does with a frame (it passed echo, length and checksum) whose sample was rejected
 * for this reason. 1: the reason is one a frame taken at the wrong offset makes (a byte dropped inside
 * a packet shifts its data; the 8-bit sum cannot see a dropped 0x00): DECODE, NONFINITE, RANGE, TINY,
 * QUAT (the quaternion is the last slot: a shift anywhere breaks its norm). The frame is rescanned from
 * one byte after its start (ht_yost_framer_reject), so that the packet whose first bytes it took is
 * still found. (Two cancelling bit flips in a correctly framed packet can make these too: rescanning
 * it costs a resync count and its bytes as dropped, never a packet.) 0: a fault in the content of a
 * packet a shift does not make: CONFIDENCE (the first slot), JUMP, TIME_ORDER, TIME_AHEAD (the header's
 * time stamp, or a 3.x time stamp slot >= 2^63), STATUS (the header's status byte, outside the
 * checksum): the frame is consumed as framed; no resync, no byte dropped. */
int ht_yost_reject_misframed(int reason);

#define HT_YOST_GYRO_MAX_RAD_S (2000.0 * 3.14159265358979323846 / 180.0 * 1.2)
#define HT_YOST_ACCEL_MAX_G (8.0 * 1.2)
#define HT_YOST_COMPASS_MAX_GAUSS (8.1 * 1.2)
#define HT_YOST_TINY 1e-9
#define HT_YOST_QUAT_NORM_TOL 1e-5
#define HT_YOST_GYRO_MAX_RAD_S2 5000.0
#define HT_YOST_MAG_MAX_STEP_UT 100.0
#define HT_YOST_TIME_MAX_GAP_US 1000000 /* the largest gap between two samples; more at low rates (check_init) */
#define HT_YOST_TIME_AHEAD_SLACK_US 10000

/* The value checks alone (NONFINITE, RANGE, TINY, QUAT, CONFIDENCE); no state. */
int ht_yost_data_check(const struct ht_yost_data *d);
/* 1 when ht_yost_data_check() finds nothing. */
int ht_yost_data_plausible(const struct ht_yost_data *d);

struct ht_yost_check {
    int64_t interval_us;      /* the configured sample interval: the shortest time a jump is given */
    int64_t max_gap_us;       /* TIME_ORDER's largest step: max(1 s, 2 intervals + 10 ms) (check_init) */
    int have_prev;
    struct ht_yost_data prev; /* the last accepted sample */
    int64_t prev_dev_us;
    int have_cand;
    int64_t cand_dev_us; /* a jumped time stamp waiting for confirmation */
    int have_jcand;
    struct ht_yost_data jcand; /* a jumped sample waiting for confirmation */
    int64_t jcand_dev_us;
    int have_anchor;
    int64_t anchor_us;   /* min over accepted samples of host - device time */
    int have_acand;
    int64_t acand_off_us; /* host - device time of the sample held as ahead */
    struct ht_yost_data acand; /* that sample, held until the next one decides (ht_yost_check_take_held) */
    int64_t acand_dev_us;
    int held_release;  /* 1: the held sample is confirmed, to be published (ht_yost_check_take_held) */
    struct ht_yost_data released;
    int64_t released_dev_us;
    int held_rejected; /* held samples rejected since the last ht_yost_check_take_held */
    uint64_t rejected[HT_YOST_REJ_N];
    uint64_t repeated; /* packets that repeated the last accepted sample (ht_yost_check_repeat): no fault */
};
/* A new stream at rate_hz (the configured rate): forget the history, keep the counts. */
void ht_yost_check_init(struct ht_yost_check *c, double rate_hz);
/* dev_us: the unwrapped device time stamp; host_us: a monotonic host clock
 * read after the bytes arrived. Returns HT_YOST_REJ_NONE when the sample is
 * to be published (it becomes the reference for the next), else the reason
 * (counted in c->rejected). */
int ht_yost_check_sample(struct ht_yost_check *c, const struct ht_yost_data *d, int64_t dev_us, int64_t host_us);
/* HT_YOST_HELD from ht_yost_check_sample: the sample arrived faster than any before it by more than
 * the slack (time ahead). That is a corrupted time stamp, or every earlier sample was late (a loaded
 * host delivered the stream's first packets in a burst). The next sample tells which, so the held
 * sample is neither published nor counted yet. After every ht_yost_check_sample (and
 * ht_yost_check_init) the caller calls ht_yost_check_take_held: it returns 1 when the sample just
 * checked confirmed the held one (the delivery really got faster: publish *d at *dev_us now, before
 * the sample just checked), else 0; *n_rejected: the held samples rejected since the last call (not
 * confirmed, or a new stream began; counted in c->rejected as TIME_AHEAD). */
#define HT_YOST_HELD (-1)
int ht_yost_check_take_held(struct ht_yost_check *c, struct ht_yost_data *d, int64_t *dev_us, int *n_rejected);
/* The stream ends (a stop, a re-configuration, a silence): a sample still held is rejected (TIME_AHEAD).
 * Returns the held samples rejected and not yet taken, for the caller's count. Call before
 * ht_yost_check_init and before the final status. */
int ht_yost_check_end(struct ht_yost_check *c);
/* The header time stamp is "the total accumulated time of the most recent sample" (manual 4.4.1): when
 * the stream interval is shorter than the sensor's filter period (500 Hz streamed, 250 Hz filtered) a
 * packet carries the same sample again, with the same time stamp and the same values. Returns 1 when d
 * at dev_us is such a repeat of the last accepted sample (same device time, bit-identical values):
 * nothing new, not a fault; counted in c->repeated, not in c->rejected, and not to be published (it
 * would give the filter a zero time step). A packet with the same time stamp and different values is
 * no repeat: ht_yost_check_sample rejects it (TIME_ORDER). Call before ht_yost_check_sample. */
int ht_yost_check_repeat(struct ht_yost_check *c, const struct ht_yost_data *d, int64_t dev_us);

/* Natural left-handed axes (X right, Y up, Z forward) -> handtrack's
 * right-handed sensor frame (X right, Y up, Z backward): vectors (x, y, -z),
 * rates (-x, -y, z) (pseudo-vector), quaternion [w, -x, -y, z]. SI units:
 * accel g -> m/s^2 (9.80665), gauss -> uT (100). */
void ht_yost_to_si_rh(const struct ht_yost_data *d, double gyro_rad_s[3], double accel_m_s2[3], double mag_ut[3],
                      double quat_wxyz[4]);

/* Axis directions (0x74 set / 0x8F get, "data axes"): bits 0-2 the order code 0..5 (XYZ, XZY, YXZ,
 * YZX, ZXY, ZYX: which natural axis each data axis is), then 0x20 / 0x10 / 0x08 negate data X / Y / Z
 * (after the permutation). 6 orders x 8 sign patterns = the 48 valid bytes; bits 6-7 set or an order
 * code 6-7 is invalid. Default 0x00: data axes = natural axes.
 *   data[i] = sign[i] * natural[order[i]], i.e. data = A * natural for a vector (accelerometer,
 * compass). The sensor computes rotations (rates, quaternions) with the same formulas in whatever axes
 * it is given (it is left-handed in its natural axes), so a rotation R becomes A R A^T in the data axes:
 * an angular rate and a quaternion's vector part (pseudo-vectors) become det(A) * A * natural, w stays.
 * Permutations and sign changes only: the conversion is exact in float. */
#define HT_YOST_AXIS_DEFAULT 0x00
int ht_yost_axis_valid(uint8_t axis);
/* A for a valid byte (data = A * natural); HT_YOST_ERR_ARG for an invalid one. */
ht_yost_err ht_yost_axis_matrix(uint8_t axis, int a[3][3]);
/* A sample read from a sensor with these axis directions -> the same sample in natural axes, in place. */
ht_yost_err ht_yost_axes_to_natural(uint8_t axis, struct ht_yost_data *d);
/* The inverse (emulator side): natural axes -> the sensor's configured axes, in place. */
ht_yost_err ht_yost_axes_from_natural(uint8_t axis, struct ht_yost_data *d);
/* ht_yost_axes_to_natural then ht_yost_to_si_rh: a sample in the sensor's configured axes -> handtrack's
 * right-handed frame, SI units, whatever the configuration. */
ht_yost_err ht_yost_to_si_rh_axes(uint8_t axis, const struct ht_yost_data *d, double gyro_rad_s[3], double accel_m_s2[3],
                                  double mag_ut[3], double quat_wxyz[4]);

/* 32-bit microsecond timestamp -> 64-bit, unwrapped. */
struct ht_yost_unwrap {
    int have;
    uint32_t last;
    int64_t high;
};
int64_t ht_yost_unwrap_push(struct ht_yost_unwrap *u, uint32_t ts);

/* Incremental framer for header-framed responses and streamed packets.
 * Requires the header to contain SUCCESS, ECHO, CHECKSUM and LENGTH. As Yost's API reads them
 * (threespace 2.0.2.3 _readDataWiredProHeader): any non-zero status byte is a failure, and a frame's
 * data is the length its header gives, failure or not (checksummed like any other); what a failure
 * means is the caller's (h.status). */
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
    int max_len;              /* >= 0: the longest reply expected (see below); -1 any (ht_yost_framer_init) */
    uint8_t buf[HT_YOST_FRAMER_BUF];
    size_t n;                 /* bytes in buf */
    size_t consumed;          /* bytes of the frame returned last, dropped on the next call */
    int in_sync;
    /* counters */
    uint64_t frames, bytes_dropped, checksum_errors, resyncs, length_errors;
};
/* The modes: expect_stream_len >= 0 and max_len < 0: streaming: streamed packets of that length and the bare
 * (length 0) start/stop replies only. expect_stream_len >= 0 and max_len >= 0: a transaction while packets
 * stream (a dongle's): those packets, and replies of at most max_len data bytes. expect_stream_len < 0 and
 * max_len >= 0: a transaction, nothing streamed: every frame at most max_len bytes. Both < 0: any frame. A
 * candidate header giving a longer length is no frame and the framer slides past it (counted as a length
 * error), as Yost's API does ("header length <= expected size", v3 notes 2.4): one stray byte before a
 * reply otherwise reads the reply's checksum byte as a length, and the reply waits behind that candidate
 * until the transaction times out. A failure reply (status != 0) is bounded too (real ones carry no data). */
ht_yost_err ht_yost_framer_init(struct ht_yost_framer *f, uint32_t header_bits, int expect_stream_len);
/* Append bytes; returns the number accepted (less than n when the buffer is full: call next first). */
size_t ht_yost_framer_feed(struct ht_yost_framer *f, const uint8_t *p, size_t n);
/* 1 and *out when a valid frame is available, 0 when more bytes are needed. */
int ht_yost_framer_next(struct ht_yost_framer *f, struct ht_yost_frame *out);
void ht_yost_framer_reset(struct ht_yost_framer *f);
/* The frame returned last passed the checksum but its content was rejected
 * for a reason that points to misframing (ht_yost_reject_misframed): it was
 * no frame. The next call resumes one byte after its start instead of after
 * its end (counted as a resync), so that a packet whose first bytes it took
 * (a byte dropped inside it, completed by the next packet's) is still found. */
void ht_yost_framer_reject(struct ht_yost_framer *f);

#ifdef __cplusplus
}
#endif
#endif
