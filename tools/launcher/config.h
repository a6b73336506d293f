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
 *
 *   [sensor HAND]
 *   port = /dev/ttyACM0         # a path, "auto" (USB vendor 0x2476) or "emulator"
 *   serial = 0012AB34           # with port = auto: pick by USB serial
 *   rate_hz = 100
 *   baud = 115200
 *   emulator_source = sim       # with port = emulator: sim or fiumargdb:FILE.csv
 *   emulator_seed = 1
 *   emulator_phase_s = 0
 */
#ifndef HT_LAUNCH_CONFIG_H
#define HT_LAUNCH_CONFIG_H

#include <stddef.h>

#define HT_CFG_MAX_SENSORS 32

struct ht_sensor_cfg {
    char name[64];
    char port[512];
    char serial[64];
    double rate_hz;
    int baud;
    char emu_source[512];
    int emu_seed;
    double emu_phase_s;
    int line;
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
    struct ht_sensor_cfg sensors[HT_CFG_MAX_SENSORS];
    int n_sensors;
    char text[16384]; /* the file as read, for the session metadata */
};

void ht_session_cfg_default(struct ht_session_cfg *c);
/* 0 ok; -1 with "FILE:LINE: message" in msg. */
int ht_session_cfg_parse(struct ht_session_cfg *c, const char *path, const char *text, char *msg, size_t msglen);
int ht_session_cfg_load(struct ht_session_cfg *c, const char *path, char *msg, size_t msglen);

#endif
