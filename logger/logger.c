#include "logger.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "ht_channels.h"
#include "ht_driver_status_t.h"
#include "ht_evlog.h"
#include "ht_imu_t.h"
#include "ht_log.h"
#include "ht_logger_status_t.h"
#include "ht_orient_t.h"
#include "ht_session_t.h"
#include "ht_time.h"

#ifndef HT_VERSION
#define HT_VERSION "unknown"
#endif

#define MAX_STREAMS 256
#define MAX_SENSORS 64

struct stream {
    char chan[96];
    int64_t last_seq;
};

struct ht_logger {
    struct ht_logger_cfg cfg;
    char dir[512], session_id[128], file[700];
    lcm_t *lcm;
    struct ht_evlog *log;
    int file_index;
    int64_t file_bytes, file_start_us, last_flush_us, last_status_us;
    struct ht_logger_stats st;
    struct stream streams[MAX_STREAMS];
    int n_streams;
    char sensors[MAX_SENSORS][64];
    int64_t serials[MAX_SENSORS];
    int n_sensors;
    int meta_dirty;
    char config_copy[8192];
    struct ht_ratelimit rl_decode;
};

void ht_logger_cfg_default(struct ht_logger_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->dir = ".";
    c->channels = ".*";
    c->flush_ms = 100;
}

static int write_raw(struct ht_logger *l, int64_t ts, const char *chan, const void *data, int len)
{
    if (ht_evlog_write(l->log, ts, chan, data, len) != 0) {
        l->st.n_write_errors++;
        return -1;
    }
    int64_t b = 28 + (int64_t)strlen(chan) + len; /* the eventlog record size */
    l->file_bytes += b;
    l->st.bytes_written += b;
    return 0;
}

static void write_session(struct ht_logger *l)
{
    ht_session_t m = {0};
    char *names[MAX_SENSORS];
    for (int i = 0; i < l->n_sensors; i++)
        names[i] = l->sensors[i];
    m.utime = ht_now_us();
    m.session_id = l->session_id;
    m.version = HT_VERSION;
    m.config = l->config_copy;
    m.n_sensors = l->n_sensors;
    m.sensors = names;
    m.serial_numbers = l->serials;
    m.file_index = l->file_index;
    int n = ht_session_t_encoded_size(&m);
    char *buf = malloc((size_t)n);
    if (buf && ht_session_t_encode(buf, 0, n, &m) == n)
        write_raw(l, m.utime, HT_CHANNEL_SESSION, buf, n);
    free(buf);
    l->meta_dirty = 0;
}

static int open_file(struct ht_logger *l)
{
    if (l->file_index == 0)
        snprintf(l->file, sizeof l->file, "%s/%s.lcm", l->dir, l->session_id);
    else
        snprintf(l->file, sizeof l->file, "%s/%s.%03d.lcm", l->dir, l->session_id, l->file_index);
    l->log = ht_evlog_open(l->file, "w");
    if (!l->log) {
        HT_ERROR("%s: %s", l->file, strerror(errno));
        return -1;
    }
    l->file_bytes = 0;
    l->file_start_us = ht_mono_us();
    write_session(l);
    ht_evlog_flush(l->log);
    HT_INFO("logging to %s", l->file);
    return 0;
}

static void undecodable(struct ht_logger *l, const char *chan, const char *type, int len)
{
    l->st.n_undecodable++;
    if (ht_ratelimit_ok(&l->rl_decode, ht_mono_us(), 1000000))
        HT_WARN("%s: an event that does not decode as %s (%d bytes; logged as received, %lld such so far)", chan,
                type, len, (long long)l->st.n_undecodable);
}

/* Decodes (checked decoders: any bytes are safe) only to follow seq and the
 * sensors' serial numbers; the event itself is logged as received. */
static void track_seq(struct ht_logger *l, const char *chan, const void *data, int len)
{
    int64_t seq;
    if (strncmp(chan, "IMU_", 4) == 0) {
        ht_imu_t m;
        if (ht_imu_t_decode(data, 0, len, &m) < 0) {
            undecodable(l, chan, "ht.imu_t", len);
            return;
        }
        seq = m.seq;
        ht_imu_t_decode_cleanup(&m);
    } else if (strncmp(chan, "ORIENT_", 7) == 0) {
        ht_orient_t m;
        if (ht_orient_t_decode(data, 0, len, &m) < 0) {
            undecodable(l, chan, "ht.orient_t", len);
            return;
        }
        seq = m.seq;
        ht_orient_t_decode_cleanup(&m);
    } else if (strncmp(chan, "DRIVER_STATUS_", 14) == 0) {
        ht_driver_status_t m;
        if (ht_driver_status_t_decode(data, 0, len, &m) < 0) {
            undecodable(l, chan, "ht.driver_status_t", len);
            return;
        }
        int i = 0;
        for (; i < l->n_sensors; i++)
            if (strcmp(l->sensors[i], m.sensor) == 0)
                break;
        if (i == l->n_sensors && i < MAX_SENSORS) {
            snprintf(l->sensors[i], 64, "%s", m.sensor);
            l->serials[i] = -1;
            l->n_sensors++;
            l->meta_dirty = 1;
        }
        if (i < l->n_sensors && m.serial_number >= 0 && l->serials[i] != m.serial_number) {
            l->serials[i] = m.serial_number;
            l->meta_dirty = 1;
        }
        ht_driver_status_t_decode_cleanup(&m);
        return;
    } else {
        return;
    }
    for (int i = 0; i < l->n_streams; i++) {
        if (strcmp(l->streams[i].chan, chan) == 0) {
            if (seq > l->streams[i].last_seq + 1)
                l->st.n_seq_gaps += seq - l->streams[i].last_seq - 1;
            l->streams[i].last_seq = seq;
            return;
        }
    }
    if (l->n_streams < MAX_STREAMS) {
        snprintf(l->streams[l->n_streams].chan, sizeof l->streams[0].chan, "%s", chan);
        l->streams[l->n_streams++].last_seq = seq;
    }
}

void ht_logger_record(struct ht_logger *l, const char *chan, const void *data, uint32_t len, int64_t recv_utime)
{
    l->st.n_received++;
    track_seq(l, chan, data, (int)len);
    if (write_raw(l, recv_utime, chan, data, (int)len) == 0)
        l->st.n_written++;
}

void ht_logger_add_lost(struct ht_logger *l, int64_t n)
{
    if (n > 0)
        l->st.n_received += n;
}

struct ht_logger *ht_logger_create(const struct ht_logger_cfg *c, lcm_t *lcm, char *msg, size_t msglen)
{
    struct ht_logger *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(msg, msglen, "out of memory");
        return NULL;
    }
    l->cfg = *c;
    l->lcm = lcm;
    snprintf(l->dir, sizeof l->dir, "%s", c->dir);
    snprintf(l->config_copy, sizeof l->config_copy, "%s", c->config_text ? c->config_text : "");
    if (c->session_id && *c->session_id) {
        snprintf(l->session_id, sizeof l->session_id, "%s", c->session_id);
    } else {
        time_t t = time(NULL);
        struct tm tm;
        gmtime_r(&t, &tm);
        char ts[32];
        strftime(ts, sizeof ts, "%Y%m%dT%H%M%SZ", &tm);
        snprintf(l->session_id, sizeof l->session_id, "%s-%d", ts, (int)getpid());
    }
    struct stat st;
    if (stat(l->dir, &st) != 0 && mkdir(l->dir, 0777) != 0) {
        snprintf(msg, msglen, "%s: %s", l->dir, strerror(errno));
        free(l);
        return NULL;
    }
    if (open_file(l) != 0) {
        snprintf(msg, msglen, "%s: cannot create the log: %s", l->file, strerror(errno));
        free(l);
        return NULL;
    }
    l->last_flush_us = l->last_status_us = ht_mono_us();
    return l;
}

static void publish_status(struct ht_logger *l)
{
    ht_logger_status_t m = {0};
    m.utime = ht_now_us();
    m.session_id = l->session_id;
    m.file = l->file;
    m.file_index = l->file_index;
    m.n_received = l->st.n_received;
    m.n_written = l->st.n_written;
    m.n_write_errors = l->st.n_write_errors;
    m.n_seq_gaps = l->st.n_seq_gaps;
    m.bytes_written = l->st.bytes_written;
    m.flush_ms = l->cfg.flush_ms;
    ht_logger_status_t_publish(l->lcm, HT_CHANNEL_LOGGER_STATUS, &m);
}

ht_logger_err ht_logger_tick(struct ht_logger *l, int64_t now)
{
    if (l->meta_dirty)
        write_session(l);
    if (now - l->last_flush_us >= (int64_t)l->cfg.flush_ms * 1000) {
        ht_evlog_flush(l->log);
        l->last_flush_us = now;
    }
    if ((l->cfg.rotate_mb > 0 && (double)l->file_bytes > l->cfg.rotate_mb * 1048576.0) ||
        (l->cfg.rotate_s > 0 && (double)(now - l->file_start_us) > l->cfg.rotate_s * 1e6)) {
        ht_evlog_close(l->log);
        l->file_index++;
        if (open_file(l) != 0)
            return HT_LOGGER_ERR_IO;
    }
    if (now - l->last_status_us >= 1000000) {
        publish_status(l);
        l->last_status_us = now;
    }
    return HT_LOGGER_OK;
}

void ht_logger_get_stats(const struct ht_logger *l, struct ht_logger_stats *s)
{
    *s = l->st;
    s->file_index = l->file_index;
}

const char *ht_logger_current_file(const struct ht_logger *l) { return l->file; }

void ht_logger_destroy(struct ht_logger *l)
{
    if (!l)
        return;
    publish_status(l);
    if (ht_evlog_close(l->log) != 0)
        HT_ERROR("%s: closing the log failed: %s", l->file, strerror(errno));
    free(l);
}
