/* The session configuration (one INI-style file), validated entirely before
 * anything starts; every error names file, line and key.
 *
 *   [session]
 *   log_dir = out/sessions      # where logs go (created)
 *   modes = robust,gmv          # filter modes; the first is primary (ORIENT_<SENSOR>)
 *   lcm_url = udpm://239.255.76.67:7667?ttl=0
 *   rotate_mb = 0               # 0 = never
 *   rotate_s = 0
 *   flush_ms = 100
 *   diag_every = 10
 *   duration_s = 0              # 0 = until Ctrl-C
 *   viewer_port = 8642          # the live 3D view (http://127.0.0.1:PORT/); 0 = off
 *   filter_io = auto            # ht-filter --io: auto (batched on udpm://), batched or lcm
 *   filter_batch_us = 1000      # ht-filter --batch-us: read period above 4 kHz of input
 *   logger_io = auto            # ht-logger --io: auto (batched on udpm://), batched or lcm
 *   hand_io = auto              # ht-hand --io (with a hand model): auto (batched on udpm://), batched or lcm
 *
 *   [sensor HAND]
 *   port = /dev/ttyACM0         # a path, "auto" (USB vendor 0x2476) or "emulator"
 *   serial = 0012AB34           # with port = auto: pick by USB serial
 *   rate_hz = 100
 *   baud = 115200               # 9600, 19200, 38400, 57600, 115200, 230400, 460800 or 921600
 *   protocol = auto             # the sensor's generation: auto (detected), 2 or 3 (docs/yost-v3.md);
 *                               # with port = emulator: the emulator's (auto = 2); a session may mix them
 *   emulator_source = sim       # with port = emulator: sim or fiumargdb:FILE.csv
 *   emulator_seed = 1
 *   emulator_phase_s = 0
 *
 *   [dongle GLOVE]              # a 2.x wireless dongle: one driver for the sensors behind it
 *   port = /dev/ttyACM0         # a path, "auto" or "emulator" (a dongle emulator with these sensors)
 *   serial = 0012AB34           # with port = auto
 *   rate_hz = 200               # every sensor of the dongle streams at it
 *   baud = 115200
 *   emulator_seed = 1           # with port = emulator (its sensors: seed + logical id)
 *   emulator_phase_s = 0
 *
 *   [sensor INDEX]
 *   dongle = GLOVE              # behind [dongle GLOVE]: no port / rate_hz / baud / protocol of its own
 *   id = 1                      # its logical id in the dongle's wireless table (0..14), or its serial
 *                               # number 0xHEX (not with port = emulator)
 *   [hand]                      # optional: the hand model's name and heading (docs/hand.md)
 *   model = glove16             # a name for HAND_JOINTS' model field; default "custom"
 *   heading = constraint        # constraint (6D, default), off (the baseline) or mag (9D)
 *
 *   [segment index1]            # the hand model: one section per segment (none = no ht-hand)
 *   parent = hand               # the parent segment; absent for the one root
 *   sensor = INDEX1             # a configured [sensor NAME]
 *   joint = 2dof                # free (the root only), hinge, 2dof or 3dof
 *   length_m = 0.045            # for drawing, > 0; default 0.04
 */
#ifndef HT_LAUNCH_CONFIG_H
#define HT_LAUNCH_CONFIG_H

#include <stddef.h>

#include "ht_hand.h"

#define HT_CFG_MAX_SENSORS 32
#define HT_CFG_MAX_DONGLES 8
#define HT_CFG_DONGLE_SENSORS 15 /* logical ids 0..14 */

struct ht_sensor_cfg {
    char name[64];
    char port[512];
    char serial[64];
    double rate_hz;
    int baud;
    int protocol; /* 0 auto, 2, 3 */
    char emu_source[512];
    int emu_seed;
    double emu_phase_s;
    int line;             /* of the [sensor NAME] header */
    int emu_source_line;  /* of emulator_source, 0 if not given */
    int is_dongle;        /* a [dongle NAME] section, in dongles[] (same fields; no protocol, source sim) */
    char dongle[64];      /* a sensor behind a dongle: its name ("" wired) */
    int dongle_index;     /* index into dongles[], -1 wired */
    char wl_id[32];       /* behind a dongle: the id as written (logical id or 0xSERIAL) */
    int wl_lid;           /* that id: a logical id 0..14, or -1 when it is a serial */
};

struct ht_segment_cfg {
    ht_hand_segment_def def; /* name as written (lower case kept), sensor upper case */
    int line, parent_line, sensor_line, joint_line;
};

struct ht_session_cfg {
    char log_dir[512];
    char modes[128];
    char lcm_url[256];
    double rotate_mb, rotate_s, duration_s;
    int flush_ms, diag_every;
    int viewer_port; /* 0 = no 3D view */
    char filter_io[16]; /* "auto", "batched" or "lcm" */
    double filter_batch_us;
    char logger_io[16]; /* "auto", "batched" or "lcm" */
    char hand_io[16];   /* "auto", "batched" or "lcm" */
    struct ht_sensor_cfg sensors[HT_CFG_MAX_SENSORS];
    int n_sensors;
    struct ht_sensor_cfg dongles[HT_CFG_MAX_DONGLES];
    int n_dongles;
    struct ht_segment_cfg segments[HT_HAND_MAX_SEGMENTS]; /* in the file's order */
    int n_segments;       /* 0 = no hand model (no ht-hand) */
    char hand_model[HT_HAND_NAME_MAX];   /* [hand] model, default "custom" */
    char hand_heading[16];               /* [hand] heading, default "constraint" */
    char text[16384]; /* the file as read, for the session metadata */
};

void ht_session_cfg_default(struct ht_session_cfg *c);

/* Parses text[0..len) (a NUL byte in it is an error, not the end). Every error is reported, one per
 * line of msg ("FILE:LINE: [section] key: message"; when msg is full, a last line says how many more
 * there were). Returns the number of errors: 0 = valid. Pure: no I/O. */
int ht_session_cfg_parse_n(struct ht_session_cfg *c, const char *path, const char *text, size_t len, char *msg,
                           size_t msglen);
/* The same on a C string. */
int ht_session_cfg_parse(struct ht_session_cfg *c, const char *path, const char *text, char *msg, size_t msglen);
/* Can the session's processes talk over url (what lcm_url or $LCM_DEFAULT_URL gives them)? Checks it
 * (ht_lcm_url_check), refuses memq:// and file:// (one process only) and filter_io/logger_io/hand_io =
 * batched on anything but udpm://. 0, or -1 with the reason in msg. Pure. */
int ht_session_cfg_check_bus(const struct ht_session_cfg *c, const char *url, char *msg, size_t msglen);
/* Reads the file (a regular file, at most sizeof c->text - 1 bytes), parses it, then checks what
 * the file names: every emulator_source = fiumargdb:FILE must be a readable file. Returns the
 * number of errors as ht_session_cfg_parse_n (a file that cannot be read: 1). */
/* The segments as the hand library's model (defs: room for HT_HAND_MAX_SEGMENTS); the count. */
int ht_session_cfg_segments(const struct ht_session_cfg *c, ht_hand_segment_def *defs);
int ht_session_cfg_load(struct ht_session_cfg *c, const char *path, char *msg, size_t msglen);

#endif
