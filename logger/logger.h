/* logger: LCM event logs that lcm-logplayer replays. One file set per
 * session, HT_SESSION metadata as the first event of every file, rotation
 * by size and time, periodic flush (bounded loss on SIGKILL), counters of
 * received vs written events. */
#ifndef HT_LOGGER_H
#define HT_LOGGER_H

#include <lcm/lcm.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum ht_logger_err { HT_LOGGER_OK = 0, HT_LOGGER_ERR_ARG = 1, HT_LOGGER_ERR_IO = 2 } ht_logger_err;

struct ht_logger_cfg {
    const char *dir;          /* default "." */
    const char *session_id;   /* default <UTC time>-<pid> */
    const char *channels;     /* the channel pattern, default ".*" (used by the caller's subscription) */
    const char *config_text;  /* stored in HT_SESSION */
    double rotate_mb;         /* 0 = never; default 0 */
    double rotate_s;          /* 0 = never; default 0 */
    int flush_ms;             /* default 100 */
};

/* n_received = n_written + n_write_errors + n_lost_before_writing + n_buffered */
struct ht_logger_stats {
    int64_t n_received;            /* events handed to the logger, and those lost before it (below) */
    int64_t n_written;             /* events in the files: whole records that reached them (HT_SESSION not counted) */
    int64_t n_write_errors;        /* events dropped: they could not be written (disk full...) */
    int64_t n_lost_before_writing; /* ht_logger_add_lost */
    int64_t n_buffered;            /* received, not yet in the file */
    int64_t n_seq_gaps, bytes_written;
    /* IMU_* / ORIENT_* / DRIVER_STATUS_* events that do not decode as their
     * type (logged all the same: seq and sensor tracking skip them) */
    int64_t n_undecodable;
    int file_index, first_index;   /* first_index: the file this process started with (> 0: a restart) */
};

struct ht_logger;
void ht_logger_cfg_default(struct ht_logger_cfg *c);
/* Opens the first free file of the session (<session>.lcm, else the next
 * rotation index: a restarted logger never overwrites a file). lcm: where LOGGER_STATUS is published. The caller
 * feeds the messages (liblcm's subscription or rx_queue). */
struct ht_logger *ht_logger_create(const struct ht_logger_cfg *c, lcm_t *lcm, char *msg, size_t msglen);
/* One received message, written with its receive time (us since the epoch). */
void ht_logger_record(struct ht_logger *l, const char *channel, const void *data, uint32_t len, int64_t recv_utime);
/* Messages that reached the logger but were dropped before the writer (a
 * full socket buffer or queue): counted as received, never written. */
void ht_logger_add_lost(struct ht_logger *l, int64_t n);
/* Call often (after lcm_handle_timeout): flushes, rotates, publishes status. */
ht_logger_err ht_logger_tick(struct ht_logger *l, int64_t now_mono_us);
void ht_logger_get_stats(struct ht_logger *l, struct ht_logger_stats *s);
/* Checks dir and session_id (a safe file name: no '/', no '..'); 0 or -1 with msg. */
int ht_logger_check_cfg(const struct ht_logger_cfg *c, char *msg, size_t msglen);
/* The final flush and LOGGER_STATUS: what could not be written is counted
 * into n_write_errors. Call before ht_logger_destroy. */
void ht_logger_finish(struct ht_logger *l);
const char *ht_logger_current_file(const struct ht_logger *l);
void ht_logger_destroy(struct ht_logger *l); /* flushes and closes */

#ifdef __cplusplus
}
#endif
#endif
