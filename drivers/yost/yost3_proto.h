/* yost3_proto: the Yost Labs 3-Space 3.x ("tss3") binary protocol. Pure: no
 * I/O, no clock, no allocation. Facts: ../shared/docs/yost-3space-v3-protocol.md
 * (the decisions on its UNKNOWNs: docs/yost-v3.md).
 *
 *  - commands: F7 (reply = data only) / F9 (reply = header + data),
 *    checksum = (cmd + parameter bytes) mod 256, parameters little-endian;
 *  - the response header: a u8 `header` setting (status s8, time stamp u32,
 *    echo u8, checksum u8, serial u32, length u16), decoded field by field;
 *    streamed packets carry echo 84;
 *  - binary settings frames: FC/FA reads and FD/FB writes, their replies
 *    (FC/FD: with the ids 0xC695B5E1 / 0x822AAE18), typed by a key table;
 *  - the 16 streaming slots (`stream_slots` text, `cmd[:param]`, 255 empty)
 *    and their little-endian data, with the u64 time stamp of command 94;
 *  - an incremental framer for header-framed replies and packets that
 *    resynchronises one byte at a time, validated by echo, length, checksum;
 *  - the ASCII settings lines of the generation probe (`UUU?UUU\n`). */
#ifndef YOST3_PROTO_H
#define YOST3_PROTO_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ht_yost3_err {
    HT_YOST3_OK = 0,
    HT_YOST3_ERR_ARG = 1,      /* bad argument (caller bug) */
    HT_YOST3_ERR_SHORT = 2,    /* incomplete: more bytes are needed (not an error in a stream) */
    HT_YOST3_ERR_PROTO = 3,    /* malformed data (bad start, separator, length, text, number) */
    HT_YOST3_ERR_CHECKSUM = 4, /* a frame whose checksum does not match */
    HT_YOST3_ERR_KEY = 5,      /* a settings key unknown: to the device (its <KEY_ERROR>), or, in a write request, to this table */
    HT_YOST3_ERR_REFUSED = 6,  /* the device answered with an error (write err != 0, status != 0) */
    HT_YOST3_ERR_SPACE = 7,    /* the output buffer is too small */
} ht_yost3_err;

const char *ht_yost3_strerror(ht_yost3_err e);

/* Start bytes */
enum {
    HT_YOST3_START_CMD = 0xF7,        /* command, reply = data only */
    HT_YOST3_START_CMD_HDR = 0xF9,    /* command, reply = header + data */
    HT_YOST3_START_READ = 0xFA,       /* settings read, reply without the id */
    HT_YOST3_START_WRITE = 0xFB,      /* settings write, reply without the id */
    HT_YOST3_START_READ_ID = 0xFC,    /* settings read, reply starts with HT_YOST3_READ_ID */
    HT_YOST3_START_WRITE_ID = 0xFD,   /* settings write, reply starts with HT_YOST3_WRITE_ID */
};
#define HT_YOST3_READ_ID 0xC695B5E1u  /* little-endian on the wire: E1 B5 95 C6 */
#define HT_YOST3_WRITE_ID 0x822AAE18u /* 18 AE 2A 82 */

/* Commands the driver and the emulator use (the full table: the protocol notes' appendix A). */
enum {
    HT_YOST3_CMD_TARED_QUAT = 0,
    HT_YOST3_CMD_UNTARED_QUAT = 6,
    HT_YOST3_CMD_NORMALIZED_ALL = 32,
    HT_YOST3_CMD_NORMALIZED_GYRO = 33,
    HT_YOST3_CMD_NORMALIZED_ACCEL = 34,
    HT_YOST3_CMD_NORMALIZED_MAG = 35,
    HT_YOST3_CMD_CORRECTED_ALL = 37,
    HT_YOST3_CMD_CORRECTED_GYRO = 38,
    HT_YOST3_CMD_CORRECTED_ACCEL = 39,
    HT_YOST3_CMD_CORRECTED_MAG = 40,
    HT_YOST3_CMD_CONFIDENCE = 45,
    HT_YOST3_CMD_NORMALIZED_GYRO_ID = 51,
    HT_YOST3_CMD_NORMALIZED_ACCEL_ID = 52,
    HT_YOST3_CMD_NORMALIZED_MAG_ID = 53,
    HT_YOST3_CMD_CORRECTED_GYRO_ID = 54,
    HT_YOST3_CMD_CORRECTED_ACCEL_ID = 55,
    HT_YOST3_CMD_CORRECTED_MAG_ID = 56,
    HT_YOST3_CMD_STOP_LOGGING = 61,
    HT_YOST3_CMD_RAW_GYRO = 65,
    HT_YOST3_CMD_RAW_ACCEL = 66,
    HT_YOST3_CMD_RAW_MAG = 67,
    HT_YOST3_CMD_STREAM_LABEL = 83,
    HT_YOST3_CMD_GET_BATCH = 84, /* also the echo of every streamed packet */
    HT_YOST3_CMD_START_STREAM = 85,
    HT_YOST3_CMD_STOP_STREAM = 86,
    HT_YOST3_CMD_GET_TIMESTAMP = 94,
    HT_YOST3_CMD_SET_TIMESTAMP = 95,
    HT_YOST3_CMD_TARE = 96,
    HT_YOST3_CMD_CLOSE_FILE = 174,
    HT_YOST3_CMD_FILE_STOP_STREAM = 181,
    HT_YOST3_CMD_COMMIT = 225,
};
#define HT_YOST3_ECHO_STREAM HT_YOST3_CMD_GET_BATCH
#define HT_YOST3_ECHO_FILE 177 /* file / live-log chunks */

/* Parameter bytes of a command of Yost's 3.x table: >= 0 fixed, -2 a
 * NUL-terminated string, -1 not in the table (its framing is unknown). */
int ht_yost3_cmd_param_len(uint8_t cmd);
/* Output bytes of a command: >= 0 fixed, -2 variable (strings), -1 not in the table. */
int ht_yost3_cmd_out_len(uint8_t cmd);
/* 1 when the command may be put in a streaming slot (Yost's StreamableCommands). */
int ht_yost3_cmd_streamable(uint8_t cmd);

uint8_t ht_yost3_checksum(const uint8_t *p, size_t n);

/* start: F7 or F9. Returns the packet length, or 0 (bad start, params NULL with nparams, cap too small). */
size_t ht_yost3_encode_command(uint8_t *out, size_t cap, uint8_t start, uint8_t cmd, const uint8_t *params,
                               size_t nparams);

/* Response header bits (the u8 `header` setting). Fields in ascending bit order, nothing between. */
enum {
    HT_YOST3_HDR_STATUS = 0x01,    /* s8: 0 = success */
    HT_YOST3_HDR_TIMESTAMP = 0x02, /* u32 us since power-up (wraps after 71.6 min) */
    HT_YOST3_HDR_ECHO = 0x04,      /* u8: the command, 84 for streamed packets */
    HT_YOST3_HDR_CHECKSUM = 0x08,  /* u8: sum of the data bytes mod 256 */
    HT_YOST3_HDR_SERIAL = 0x10,    /* u32 */
    HT_YOST3_HDR_LENGTH = 0x20,    /* u16: data bytes after the header */
    HT_YOST3_HDR_ALL = 0x3F,
};
/* What Yost's API insists on (echo, checksum, length), and what the framer needs. */
#define HT_YOST3_HDR_REQUIRED (HT_YOST3_HDR_ECHO | HT_YOST3_HDR_CHECKSUM | HT_YOST3_HDR_LENGTH)
/* The driver's: the required bits plus status and the time stamp. */
#define HT_YOST3_DRIVER_HEADER (HT_YOST3_HDR_REQUIRED | HT_YOST3_HDR_STATUS | HT_YOST3_HDR_TIMESTAMP)
#define HT_YOST3_HEADER_MAX 13

struct ht_yost3_header {
    uint8_t bits;
    int8_t status;
    uint32_t timestamp_us;
    uint8_t echo;
    uint8_t checksum;
    uint32_t serial;
    uint16_t length;
};
/* Bytes of a header with these bits (bits above 0x3F: 0). */
size_t ht_yost3_header_size(uint8_t bits);
ht_yost3_err ht_yost3_header_decode(uint8_t bits, const uint8_t *p, size_t n, struct ht_yost3_header *h);
/* Returns bytes written or 0. */
size_t ht_yost3_header_encode(const struct ht_yost3_header *h, uint8_t *out, size_t cap);

/* Little-endian helpers */
uint16_t ht_yost3_le_u16(const uint8_t *p);
uint32_t ht_yost3_le_u32(const uint8_t *p);
uint64_t ht_yost3_le_u64(const uint8_t *p);
float ht_yost3_le_f32(const uint8_t *p);
void ht_yost3_put_u16(uint8_t *p, uint16_t v);
void ht_yost3_put_u32(uint8_t *p, uint32_t v);
void ht_yost3_put_u64(uint8_t *p, uint64_t v);
void ht_yost3_put_f32(uint8_t *p, float v);

/* ---- settings ---- */
/* Value types of the settings keys this library knows (Yost's settings.py formats). */
enum ht_yost3_type {
    HT_YOST3_T_UNKNOWN = 0,
    HT_YOST3_T_U8,     /* 'b' */
    HT_YOST3_T_U32,    /* 'u' */
    HT_YOST3_T_U64,    /* 'U' */
    HT_YOST3_T_F32,    /* 'f' */
    HT_YOST3_T_STR,    /* 'S': NUL-terminated */
    HT_YOST3_T_ACTION, /* commit, default, reboot: no value */
};
#define HT_YOST3_KEY_MAX 50   /* the C API's limit */
#define HT_YOST3_STR_MAX 1024 /* longest string value accepted (valid_commands is ~500) */
enum ht_yost3_type ht_yost3_setting_type(const char *key);
/* Bytes of a value of this type (strings: -1, actions 0). */
int ht_yost3_type_size(enum ht_yost3_type t);

/* One decoded key/value of a settings frame (a read reply or a write request). */
struct ht_yost3_kv {
    char key[HT_YOST3_KEY_MAX + 1];
    enum ht_yost3_type type;
    uint64_t u;      /* U8/U32/U64 */
    float f;         /* F32 */
    const char *str; /* STR: points into the parsed bytes (NUL-terminated there) */
    size_t str_len;
};

/* Builder of the key/value body shared by read replies and write requests:
 * [prefix] key 00 value [; key 00 value ...] 00 chk, chk = the sum of the
 * body (after the prefix) mod 256. prefix: FB/FD (a write request), or the
 * read id (a read reply to FC), or nothing (a reply to FA): begin with
 * start = FB, FD, HT_YOST3_BUILD_READ_REPLY_ID or HT_YOST3_BUILD_READ_REPLY. */
enum { HT_YOST3_BUILD_READ_REPLY = 0x100, HT_YOST3_BUILD_READ_REPLY_ID = 0x101 };
struct ht_yost3_build {
    uint8_t *out;
    size_t cap, n, body;
    unsigned keys;
    int failed; /* a value did not fit or was bad: end() returns 0 */
};
void ht_yost3_build_begin(struct ht_yost3_build *b, uint8_t *out, size_t cap, int start);
void ht_yost3_build_u(struct ht_yost3_build *b, const char *key, enum ht_yost3_type t, uint64_t v);
void ht_yost3_build_f32(struct ht_yost3_build *b, const char *key, float v);
void ht_yost3_build_str(struct ht_yost3_build *b, const char *key, const char *v);
void ht_yost3_build_action(struct ht_yost3_build *b, const char *key);
/* A read reply's entry for an unknown key: <KEY_ERROR> with no value. */
void ht_yost3_build_key_error(struct ht_yost3_build *b);
/* Returns the frame length, or 0 when something failed or no key was added. */
size_t ht_yost3_build_end(struct ht_yost3_build *b);

/* A settings read request: start FA or FC, keys "k1;k2". Returns bytes or 0. */
size_t ht_yost3_encode_read(uint8_t *out, size_t cap, uint8_t start, const char *keys);
/* Parse a read request (emulator side) at p: start FA/FC, keys until NUL, chk.
 * keys (cap >= 2) gets the key string; *used the frame's length. */
ht_yost3_err ht_yost3_parse_read(const uint8_t *p, size_t n, char *keys, size_t cap, size_t *used);

/* Parse a key/value body (a read reply without its id) at p: up to max
 * entries into kv, *n_kv entries, *used bytes (including the checksum).
 * Values are typed by the key table. SHORT: incomplete; KEY: an intact frame
 * (checksum checked) with a <KEY_ERROR> entry, the device's answer to a key it
 * does not know (*used its length; its other entries not returned); CHECKSUM:
 * a checksum that does not match; PROTO: a key the table does not know (in a
 * reply to keys of the table it is damage: its value cannot be sized, so the
 * checksum cannot be reached), a bad separator, a key or string too long,
 * more than max entries. */
ht_yost3_err ht_yost3_parse_kv(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                               size_t *used);
/* A read reply to FC: checks the id then parse_kv. */
ht_yost3_err ht_yost3_parse_read_reply(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                                       size_t *used);
/* A write request (emulator side): start FB/FD, then parse_kv, except that a key the table does
 * not know is KEY (the host asked for a setting the device does not store: refused). */
ht_yost3_err ht_yost3_parse_write(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                                  size_t *used);

/* Write reply: [id] err num_successes chk (chk = err + num_successes mod 256). with_id: reply to FD. */
size_t ht_yost3_encode_write_reply(uint8_t *out, size_t cap, int with_id, uint8_t err, uint8_t n_ok);
/* Decode one (with_id: it must start with the id); n_keys: how many keys were written. The
 * API's acceptance rule: err == 0 and n_ok == n_keys, or err != 0 and n_ok < n_keys (else PROTO);
 * REFUSED when err != 0. *used = 7 or 3. */
ht_yost3_err ht_yost3_parse_write_reply(const uint8_t *p, size_t n, int with_id, unsigned n_keys, uint8_t *err,
                                        uint8_t *n_ok, size_t *used);

/* ---- streaming slots ---- */
#define HT_YOST3_SLOTS 16
#define HT_YOST3_SLOT_EMPTY 255
struct ht_yost3_slots {
    uint8_t cmd[HT_YOST3_SLOTS];   /* 255 = empty */
    int16_t param[HT_YOST3_SLOTS]; /* -1: none; else the u8 of `cmd:param` */
};
void ht_yost3_slots_clear(struct ht_yost3_slots *s);
/* The driver's slots: corrected gyro, accel, mag, the motionless confidence (the filter's
 * stillness when it has one, as with 2.x), tared quaternion, u64 time stamp (38,39,40,45,0,94:
 * 64 data bytes; the notes' recommendation 38,39,40,0,94 plus the confidence). */
void ht_yost3_slots_driver(struct ht_yost3_slots *s);
/* Parse a `stream_slots` value ("38,39,40,0,94" or with 255 padding, `65:0` for a part id).
 * PROTO: not a number, > 16 entries, a parameter out of 0..255, a command that is not streamable,
 * or a parameter on a command that takes none (or none on one that needs one). */
ht_yost3_err ht_yost3_slots_parse(struct ht_yost3_slots *s, const char *text);
/* Format as the device reads it back: 16 entries, 255 padded. Returns the length or 0. */
size_t ht_yost3_slots_format(const struct ht_yost3_slots *s, char *out, size_t cap);
/* Total data bytes of the slots (>= 0), or -1 when a slot's output is not fixed. */
int ht_yost3_slots_data_len(const struct ht_yost3_slots *s);

/* One decoded packet, in the sensor's own axes (its axis_order) and units. */
struct ht_yost3_data {
    int has_gyro, has_accel, has_mag, has_quat, has_confidence, has_timestamp;
    float gyro_rad_s[3];
    float accel_g[3];
    float mag_gauss[3];
    float quat_xyzw[4];
    float confidence;
    uint64_t timestamp_us; /* command 94: the sensor clock, us since power-up */
};
/* n must equal the slots' data length. Slots with other data are skipped. */
ht_yost3_err ht_yost3_decode_slots(const struct ht_yost3_slots *s, const uint8_t *data, size_t n,
                                   struct ht_yost3_data *out);
/* Emulator side: the data of the slots from d (slots it does not model are zeros). Returns bytes or 0. */
size_t ht_yost3_encode_slots(const struct ht_yost3_slots *s, const struct ht_yost3_data *d, uint8_t *out, size_t cap);

/* ---- axis_order ---- */
/* A sensor's `axis_order` ("xyz", "x-zy", "-y-x-z": each axis once, each optionally negated, as
 * Yost's settings.py validates it) as a signed permutation of the natural axes (X right, Y up,
 * Z forward, left-handed): out[i] = sign[i] * natural[map[i]] for vectors; rates and a
 * quaternion's vector part also take det (the handedness change: Yost's axes.py). */
struct ht_yost3_axes {
    int8_t map[3], sign[3], det;
};
ht_yost3_err ht_yost3_axes_parse(const char *order, struct ht_yost3_axes *a);
/* natural -> the axis_order frame; pseudo: 1 for rates and quaternion vector parts */
void ht_yost3_axes_from_natural(const struct ht_yost3_axes *a, const float in[3], int pseudo, float out[3]);
/* the axis_order frame -> natural (the inverse) */
void ht_yost3_axes_to_natural(const struct ht_yost3_axes *a, const float in[3], int pseudo, float out[3]);
/* A decoded packet in the axis_order frame -> the natural frame (gyro, accel, mag, quaternion). */
void ht_yost3_data_to_natural(const struct ht_yost3_axes *a, struct ht_yost3_data *d);

/* ---- framer ---- */
/* Incremental framer for header-framed replies and streamed packets. The header must
 * contain echo, checksum and length (HT_YOST3_HDR_REQUIRED). A candidate is refused, and
 * the framer slides one byte, when: its length exceeds HT_YOST3_FRAME_MAX; while
 * streaming (expect_stream_len >= 0) its echo is neither 84 with exactly that length nor
 * a bare (length 0) start/stop reply; the checksum of its data does not match. A streamed
 * packet with a non-zero status is framed by its length like any other (as 2.x's framer
 * does): the caller counts it (the status byte is outside the checksum). Binary settings
 * replies carry no header: they are not framed here (ht_yost3_parse_read_reply). */
#define HT_YOST3_FRAME_MAX 2048 /* the API's largest live-log chunk; also the largest command */
struct ht_yost3_frame {
    struct ht_yost3_header h;
    const uint8_t *data; /* valid until the next framer call */
    size_t len;
};
struct ht_yost3_framer {
    uint8_t bits;
    size_t hdr;
    int expect_stream_len;
    uint8_t buf[HT_YOST3_HEADER_MAX + HT_YOST3_FRAME_MAX + 64];
    size_t n, consumed;
    int in_sync;
    uint64_t frames, bytes_dropped, checksum_errors, resyncs, length_errors;
};
ht_yost3_err ht_yost3_framer_init(struct ht_yost3_framer *f, uint8_t header_bits, int expect_stream_len);
/* Returns the number of bytes accepted (less than n when full: call next first). */
size_t ht_yost3_framer_feed(struct ht_yost3_framer *f, const uint8_t *p, size_t n);
/* 1 and *out when a frame is available, 0 when more bytes are needed. */
int ht_yost3_framer_next(struct ht_yost3_framer *f, struct ht_yost3_frame *out);
void ht_yost3_framer_reset(struct ht_yost3_framer *f);
/* The frame returned last passed the checksum but its content was rejected for a reason that points to
 * misframing (ht_yost_reject_misframed): it was no frame. The next call resumes one byte after its start
 * (counted as a resync), as ht_yost_framer_reject. */
void ht_yost3_framer_reject(struct ht_yost3_framer *f);

/* ---- generation probe (ASCII) ---- */
/* The 3.x probe line: a settings read of the unknown key "UUU" after the bootloader's
 * auto-baud "UUU"; no 2.x start byte in it. */
#define HT_YOST3_PROBE "UUU?UUU\n"
enum ht_yost3_line {
    HT_YOST3_LINE_OTHER = 0, /* not a 3.x answer */
    HT_YOST3_LINE_FIRMWARE,  /* <KEY_ERROR> or key=value[;...]: 3.x firmware */
    HT_YOST3_LINE_BOOTLOADER,/* OK */
    HT_YOST3_LINE_DEBUG,     /* "<digits> Level:...": a 3.x debug message (not an answer) */
};
/* Classify one line (without or with its \r\n). */
enum ht_yost3_line ht_yost3_classify_line(const char *line, size_t n);

/* USB identification (Yost's serial.py): 3 for a 3.x product id, 2 for a 2.x one,
 * 0 for the bootloader id 0x1000 (both generations), -1 not a Yost device. */
#define HT_YOST3_USB_VID 0x2476
int ht_yost3_usb_generation(uint16_t vid, uint16_t pid);
/* 1 when a USB iSerial string is a 3.x serial number: 16 alphanumeric characters (the u64 serial
 * as 16 hex digits; the API's own test is "16 alphanumeric"); 2.x units report 8 hex digits. */
int ht_yost3_usb_serial_is_v3(const char *iserial);
/* The generation of a Yost USB port from what the USB descriptors say: 3 or 2 when they tell,
 * 0 when they do not (the bootloader id, an unknown id with a short serial): probe then. */
int ht_yost3_usb_port_generation(uint16_t vid, uint16_t pid, const char *iserial);

#ifdef __cplusplus
}
#endif
#endif
