#include "logger.h"
#include "seq_track.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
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
    struct ht_seq_track seq;
    int64_t last_used; /* n_received when it last had an event: the least recent one is replaced */
};

struct ht_logger {
    struct ht_logger_cfg cfg;
    char dir[512], session_id[128], file[700];
    lcm_t *lcm;
    struct ht_evlog *log;
    int file_index, first_index;
    int64_t closed_written, closed_bytes; /* events and bytes of the files already closed */
    int64_t session_nums[256];            /* event numbers of the HT_SESSION records in this file */
    int n_session_recs;
    int failing;                          /* writing fails (write_error says why) */
    int64_t fail_since_us, fail_errors0;  /* when it started, n_write_errors then */
    int64_t rotate_retry_us;              /* a rotation that could not open the next file: retry then */
    struct ht_ratelimit fail_rl;
    char write_error[1400];
    int64_t file_bytes, file_start_us, last_flush_us, last_status_us;
    struct ht_logger_stats st;
    struct stream streams[MAX_STREAMS];
    int n_streams;
    char sensors[MAX_SENSORS][64];
    int64_t serials[MAX_SENSORS];
    int8_t protocols[MAX_SENSORS]; /* DRIVER_STATUS.protocol: 2, 3, 0 not known */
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

/* Events of this file in the file: the records written minus the HT_SESSION ones among them. */
static int64_t file_events_written(const struct ht_logger *l)
{
    int64_t n = l->log->n_written;
    for (int i = 0; i < l->n_session_recs; i++)
        if (l->session_nums[i] < l->log->n_written)
            n--;
    return n;
}

static void write_session(struct ht_logger *l)
{
    if (l->n_session_recs == (int)(sizeof l->session_nums / sizeof l->session_nums[0])) {
        l->meta_dirty = 0; /* the metadata changed that often: the file keeps the ones it has */
        return;
    }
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
    m.protocols = l->protocols;
    m.file_index = l->file_index;
    m.run_first_index = l->first_index;
    int n = ht_session_t_encoded_size(&m);
    char *buf = malloc((size_t)n);
    int64_t num = l->log->next_eventnum;
    if (buf && ht_session_t_encode(buf, 0, n, &m) == n &&
        ht_evlog_write(l->log, m.utime, HT_CHANNEL_SESSION, buf, n) == 0) {
        l->session_nums[l->n_session_recs++] = num;
        l->file_bytes += 28 + (int64_t)strlen(HT_CHANNEL_SESSION) + n;
        l->meta_dirty = 0;
    } /* else: retried at the next tick */
    free(buf);
}

static void file_name(const struct ht_logger *l, int index, char *out, size_t len)
{
    if (index == 0)
        snprintf(out, len, "%s/%s.lcm", l->dir, l->session_id);
    else
        snprintf(out, len, "%s/%s.%03d.lcm", l->dir, l->session_id, index);
}

/* Creates the first free file of the session from index on (never an
 * existing one: O_EXCL), with HT_SESSION first. */
static struct ht_evlog *create_file(const struct ht_logger *l, int *index, char *path, size_t len)
{
    for (int i = *index; i < *index + 100000; i++) {
        file_name(l, i, path, len);
        struct ht_evlog *g = ht_evlog_open(path, "x");
        if (g) {
            *index = i;
            return g;
        }
        if (errno != EEXIST)
            return NULL;
    }
    errno = EEXIST;
    return NULL;
}

/* The new file becomes the current one; the old one (if any) is flushed and
 * closed, and what could not be written of it counted as lost. */
static void switch_to(struct ht_logger *l, struct ht_evlog *g, int index, const char *path)
{
    if (l->log) {
        ht_evlog_flush(l->log);
        int64_t left = l->log->n_buffered; /* events not written, HT_SESSION records not counted */
        for (int i = 0; i < l->n_session_recs; i++)
            if (l->session_nums[i] >= l->log->n_written)
                left--;
        int64_t ev = file_events_written(l);
        int64_t by = l->log->bytes_written;
        if (ht_evlog_close(l->log) != 0 || left) {
            HT_ERROR("%s: closing: %s; %lld events not written", l->file, strerror(errno), (long long)left);
            l->st.n_write_errors += left;
        }
        l->closed_written += ev;
        l->closed_bytes += by;
    }
    l->log = g;
    l->file_index = index;
    snprintf(l->file, sizeof l->file, "%s", path);
    l->n_session_recs = 0;
    l->file_bytes = 0;
    l->file_start_us = ht_mono_us();
    write_session(l);
    ht_evlog_flush(l->log);
    HT_INFO("logging to %s", l->file);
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
            l->protocols[i] = 0;
            l->n_sensors++;
            l->meta_dirty = 1;
        }
        if (i < l->n_sensors && m.serial_number >= 0 && l->serials[i] != m.serial_number) {
            l->serials[i] = m.serial_number;
            l->meta_dirty = 1;
        }
        if (i < l->n_sensors && (m.protocol == 2 || m.protocol == 3) && l->protocols[i] != m.protocol) {
            l->protocols[i] = m.protocol;
            l->meta_dirty = 1;
        }
        ht_driver_status_t_decode_cleanup(&m);
        return;
    } else {
        return;
    }
    struct stream *s = NULL;
    for (int i = 0; i < l->n_streams && !s; i++)
        if (strcmp(l->streams[i].chan, chan) == 0)
            s = &l->streams[i];
    if (!s) { /* a new stream; with the table full (channels from anywhere), the least recent one's slot */
        if (l->n_streams < MAX_STREAMS) {
            s = &l->streams[l->n_streams++];
        } else {
            s = &l->streams[0];
            for (int i = 1; i < l->n_streams; i++)
                if (l->streams[i].last_used < s->last_used)
                    s = &l->streams[i];
        }
        memset(s, 0, sizeof *s);
        snprintf(s->chan, sizeof s->chan, "%s", chan);
    }
    s->last_used = l->st.n_received;
    l->st.n_seq_gaps += ht_seq_track_push(&s->seq, seq);
}

static void publish_status(struct ht_logger *l);

static void update_stats(struct ht_logger *l)
{
    l->st.n_written = l->closed_written + file_events_written(l);
    l->st.bytes_written = l->closed_bytes + l->log->bytes_written;
    int64_t sess_buffered = 0;
    for (int i = 0; i < l->n_session_recs; i++)
        if (l->session_nums[i] >= l->log->n_written)
            sess_buffered++;
    l->st.n_buffered = l->log->n_buffered - sess_buffered;
}

/* Writing failed (e == errno): said at once the first time, with the free space. */
static void write_failed(struct ht_logger *l, int e)
{
    int64_t now = ht_mono_us();
    struct statvfs vfs;
    char space[600] = "";
    if (statvfs(l->dir, &vfs) == 0)
        snprintf(space, sizeof space, "; %llu bytes free in %s",
                 (unsigned long long)vfs.f_bavail * (unsigned long long)vfs.f_frsize, l->dir);
    snprintf(l->write_error, sizeof l->write_error, "%s: %s%s", l->file, strerror(e), space);
    update_stats(l);
    if (!l->failing) {
        l->failing = 1;
        l->fail_since_us = now;
        l->fail_errors0 = l->st.n_write_errors;
        l->fail_rl.last_us = now; /* the next "still fails" in 5 s */
        HT_ERROR("writing the log fails: %s; %lld events held in memory, later ones dropped (counted) "
                 "until space returns; retrying every %d ms",
                 l->write_error, (long long)l->st.n_buffered, l->cfg.flush_ms);
        publish_status(l);
        l->last_status_us = now;
    } else if (ht_ratelimit_ok(&l->fail_rl, now, 5000000)) {
        HT_ERROR("writing the log still fails (%.1f s): %s; %lld events dropped so far", (double)(now - l->fail_since_us) * 1e-6,
                 l->write_error, (long long)(l->st.n_write_errors - l->fail_errors0));
    }
}

static void write_ok(struct ht_logger *l)
{
    if (!l->failing)
        return;
    int64_t now = ht_mono_us();
    l->failing = 0;
    l->write_error[0] = 0;
    update_stats(l);
    HT_WARN("writing the log resumed after %.1f s: %lld events were dropped (n_write_errors %lld in all)",
            (double)(now - l->fail_since_us) * 1e-6, (long long)(l->st.n_write_errors - l->fail_errors0),
            (long long)l->st.n_write_errors);
    publish_status(l);
    l->last_status_us = now;
}

/* The next file of the session (not while writing fails: the buffer waits for the current one). */
static void rotate(struct ht_logger *l, int64_t now)
{
    if (l->failing || now < l->rotate_retry_us)
        return;
    char path[sizeof l->file];
    int index = l->file_index + 1;
    struct ht_evlog *g = create_file(l, &index, path, sizeof path);
    if (g) {
        switch_to(l, g, index, path);
    } else {
        HT_ERROR("rotation: %s: %s; writing on in %s, retrying in 1 s", path, strerror(errno), l->file);
        l->rotate_retry_us = now + 1000000;
    }
}

void ht_logger_record(struct ht_logger *l, const char *chan, const void *data, uint32_t len, int64_t recv_utime)
{
    l->st.n_received++;
    track_seq(l, chan, data, (int)len);
    /* by size: before the record that would cross the limit, so no file grows past it */
    if (l->cfg.rotate_mb > 0 && l->log->n_buffered + l->log->n_written > l->n_session_recs &&
        (double)(l->file_bytes + 28 + (int64_t)strlen(chan) + len) > l->cfg.rotate_mb * 1048576.0)
        rotate(l, ht_mono_us());
    if (ht_evlog_write(l->log, recv_utime, chan, data, (int32_t)len) == 0) {
        l->file_bytes += 28 + (int64_t)strlen(chan) + len; /* the eventlog record size */
        return;
    }
    int e = errno;
    l->st.n_write_errors++;
    write_failed(l, e);
}

void ht_logger_add_lost(struct ht_logger *l, int64_t n)
{
    if (n > 0) {
        l->st.n_received += n;
        l->st.n_lost_before_writing += n;
    }
}

int ht_logger_check_cfg(const struct ht_logger_cfg *c, char *msg, size_t msglen)
{
    if (!c->dir || !*c->dir) {
        snprintf(msg, msglen, "--dir: empty");
        return -1;
    }
    if (strlen(c->dir) > 400) {
        snprintf(msg, msglen, "--dir: longer than 400 characters");
        return -1;
    }
    const char *id = c->session_id;
    if (!id)
        return 0;
    size_t n = strlen(id);
    int ok = n > 0 && n <= 100 && id[0] != '.' && id[0] != '-' && !strstr(id, "..");
    for (size_t i = 0; ok && i < n; i++)
        ok = (id[i] >= 'A' && id[i] <= 'Z') || (id[i] >= 'a' && id[i] <= 'z') || (id[i] >= '0' && id[i] <= '9') ||
             id[i] == '-' || id[i] == '_' || id[i] == '.';
    if (!ok) {
        snprintf(msg, msglen, "--session-id: '%.100s' is not a safe file name: 1 to 100 of A-Z a-z 0-9 . _ -, "
                 "not starting with '.' or '-', no '..' (it names files in --dir)", id);
        return -1;
    }
    return 0;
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
    if (ht_logger_check_cfg(c, msg, msglen) != 0) {
        free(l);
        return NULL;
    }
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
    char path[sizeof l->file];
    int index = 0;
    struct ht_evlog *g = create_file(l, &index, path, sizeof path);
    if (!g) {
        snprintf(msg, msglen, "%s: cannot create the log: %s", path, strerror(errno));
        free(l);
        return NULL;
    }
    l->first_index = index;
    if (index > 0)
        HT_WARN("%s/%s.lcm exists: continuing session %s in a new file, %s (file_index %d; after a restart "
                "of the logger?); the earlier files are kept as they are",
                l->dir, l->session_id, l->session_id, path, index);
    switch_to(l, g, index, path);
    l->last_flush_us = l->last_status_us = ht_mono_us();
    return l;
}

static void publish_status(struct ht_logger *l)
{
    update_stats(l);
    ht_logger_status_t m = {0};
    m.utime = ht_now_us();
    m.session_id = l->session_id;
    m.file = l->file;
    m.file_index = l->file_index;
    m.n_received = l->st.n_received;
    m.n_written = l->st.n_written;
    m.n_write_errors = l->st.n_write_errors;
    m.n_lost_before_writing = l->st.n_lost_before_writing;
    m.n_buffered = l->st.n_buffered;
    m.write_error = l->write_error;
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
        if (ht_evlog_flush(l->log) == 0)
            write_ok(l);
        else
            write_failed(l, errno);
        l->last_flush_us = now;
    }
    if ((l->cfg.rotate_mb > 0 && (double)l->file_bytes > l->cfg.rotate_mb * 1048576.0) ||
        (l->cfg.rotate_s > 0 && (double)(now - l->file_start_us) > l->cfg.rotate_s * 1e6))
        rotate(l, now);
    if (now - l->last_status_us >= 1000000) {
        publish_status(l);
        l->last_status_us = now;
    }
    return HT_LOGGER_OK;
}

void ht_logger_get_stats(struct ht_logger *l, struct ht_logger_stats *s)
{
    update_stats(l);
    *s = l->st;
    s->file_index = l->file_index;
    s->first_index = l->first_index;
}

const char *ht_logger_current_file(const struct ht_logger *l) { return l->file; }

void ht_logger_finish(struct ht_logger *l)
{
    if (ht_evlog_flush(l->log) == 0)
        write_ok(l);
    else {
        write_failed(l, errno);
        update_stats(l);
        HT_ERROR("%s: %lld events could not be written before the end", l->file, (long long)l->st.n_buffered);
        l->st.n_write_errors += l->st.n_buffered;
        l->log->n_buffered = 0; /* counted as lost: close() must not write them after all */
        l->log->wlen = 0;
    }
    publish_status(l);
}

void ht_logger_destroy(struct ht_logger *l)
{
    if (!l)
        return;
    if (ht_evlog_close(l->log) != 0)
        HT_ERROR("%s: closing the log failed: %s", l->file, strerror(errno));
    free(l);
}
