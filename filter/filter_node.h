/* filter_node: the filter process's logic. Subscribes IMU_* (every sensor,
 * or the listed ones), runs one filter per sensor and mode, publishes
 * ORIENT_* and FILTER_DIAG_* (channel rule in common/ht_channels.h) and
 * HAND_POSE when the hand and the index sensors both stream. */
#ifndef HT_FILTER_NODE_H
#define HT_FILTER_NODE_H

#include <lcm/lcm.h>
#include <stdint.h>

#include "ht_filter.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HT_NODE_MAX_SENSORS 64
/* A sensor name's longest length: a longer name is refused (counted, warned
 * once), never truncated (a truncated name would match no later sample). */
#define HT_NODE_MAX_NAME 63
/* A sensor with no sample for this long (monotonic clock at processing)
 * loses its slot; when it comes back it gets a fresh filter (and says so). */
#define HT_NODE_EXPIRE_S_DEFAULT 10.0

struct ht_filter_node_cfg {
    ht_filter_mode modes[HT_MODE_COUNT_];
    int n_modes;                /* >= 1; the first is the primary mode */
    const char *sensors;        /* comma-separated names, NULL = every IMU_* channel */
    const char *hand, *index;   /* sensor names for HAND_POSE; default HAND, INDEX */
    int diag_every;             /* publish FILTER_DIAG every N samples (default 10; 0 = never) */
    /* configured sensors (ht-filter --sensor, and every name of --sensors):
     * a slot is kept for each, whatever other names flood the table, and
     * they never expire */
    const char *reserved[HT_NODE_MAX_SENSORS];
    int n_reserved;
    double expire_s;            /* see HT_NODE_EXPIRE_S_DEFAULT; <= 0 = never */
};

struct ht_filter_node_stats {
    int64_t n_in, n_rejected, n_decode_errors, n_published, n_publish_errors, n_ignored, n_seq_gaps;
    int64_t n_name_refused;  /* samples whose sensor name is empty or longer than HT_NODE_MAX_NAME (not in n_ignored) */
    int64_t n_table_full;    /* samples of a new sensor ignored for want of a free slot (also in n_ignored) */
    int64_t n_expired;       /* slots freed after HT_NODE_EXPIRE_S of silence */
    int n_sensors;
};

struct ht_filter_node;

/* Parses "gmv,robust" into cfg->modes; -1 on an unknown name (msg says which). */
int ht_filter_node_parse_modes(struct ht_filter_node_cfg *cfg, const char *csv, char *msg, size_t msglen);
void ht_filter_node_cfg_default(struct ht_filter_node_cfg *cfg);
/* The channels the filter takes samples from (an LCM subscription pattern). */
#define HT_FILTER_NODE_CHANNELS "IMU_.*"

struct ht_udpm_tx;
/* lcm_out: where estimates are published; tx (optional): the batched
 * transmitter for the same URL, used first (the caller flushes it after each
 * batch of input). Samples arrive by ht_filter_node_subscribe (liblcm's
 * receive path) or ht_filter_node_feed (the caller's). */
struct ht_filter_node *ht_filter_node_create(const struct ht_filter_node_cfg *cfg, lcm_t *lcm_out,
                                             struct ht_udpm_tx *tx);
/* Adds name to cfg->reserved; -1 (msg says why) if empty, too long or too many. */
int ht_filter_node_reserve(struct ht_filter_node_cfg *cfg, const char *name, char *msg, size_t msglen);
/* liblcm's receive path: every message goes through ht_filter_node_feed. */
int ht_filter_node_subscribe(struct ht_filter_node *n, lcm_t *lcm_in);
/* One encoded ht_imu_t from channel chan; undecodable ones are counted
 * (n_decode_errors) and warned about once a second. */
void ht_filter_node_feed(struct ht_filter_node *n, const char *chan, const uint8_t *data, uint32_t len);
void ht_filter_node_destroy(struct ht_filter_node *n);
void ht_filter_node_get_stats(const struct ht_filter_node *n, struct ht_filter_node_stats *s);

#ifdef __cplusplus
}
#endif
#endif
