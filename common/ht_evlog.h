/* ht_evlog: LCM event-log files (the format lcm-logger writes and
 * lcm-logplayer reads), with a reusable buffer: the replay and the logger
 * move millions of events.
 * Writing: whole records are gathered in a 1 MiB buffer (HT_EVLOG_WBUF) and
 * written with pwrite(2) when it is full or on ht_evlog_flush. What reached
 * the file is counted in whole records (n_written, bytes_written); a write
 * that fails part-way (disk full) is cut back to the last whole record
 * (ftruncate), the rest stays buffered and is retried by the next flush, so
 * the file never holds a partial record while the writer lives.
 * Record: u32 magic 0xEDA1DA01, i64 event number, i64 timestamp (us),
 * i32 channel length, i32 data length, channel, data; all big-endian. */
#ifndef HT_EVLOG_H
#define HT_EVLOG_H

#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HT_EVLOG_MAGIC 0xEDA1DA01u
#define HT_EVLOG_WBUF (1u << 20) /* writer's buffer, bytes */

struct ht_evlog_event {
    int64_t eventnum;
    int64_t timestamp;
    const char *channel; /* NUL-terminated, valid until the next read */
    int32_t channellen;
    const void *data;
    int32_t datalen;
};

struct ht_evlog {
    FILE *f;
    int writing;
    int64_t next_eventnum;
    unsigned char *buf;
    size_t cap;
    int64_t n_resyncs;      /* reader: times a bad magic was skipped */
    int64_t bytes_skipped;  /* reader: bytes skipped to find the next record */
    int truncated;          /* reader: the file ended inside a record */
    const unsigned char *map; /* reader: the whole file mapped (regular files), else NULL */
    size_t map_len, map_pos;
    char chan[65537];
    /* writer */
    int fd;
    unsigned char *wbuf;
    size_t wcap, wlen;      /* wlen: bytes buffered, whole records */
    int64_t n_buffered;     /* records buffered, not yet in the file */
    int64_t n_written;      /* records that reached the file */
    int64_t bytes_written;  /* = the file's size: whole records only */
    int64_t n_write_calls;  /* pwrite(2) calls */
    int write_errno;        /* the last flush failed with this (ENOSPC...); 0 after one that succeeded */
    int trunc_failed;       /* cutting a partial record off failed: the file holds one (readers skip it) */
};

/* mode "r", "w" (create or truncate) or "x" (create; fails with EEXIST if
 * the file exists: never overwrites). NULL with errno on failure. */
struct ht_evlog *ht_evlog_open(const char *path, const char *mode);
/* 1 and *ev for the next event, 0 at the end (see ->truncated), -1 on a read error. */
int ht_evlog_read(struct ht_evlog *l, struct ht_evlog_event *ev);
/* Buffers one record: 0, or -1 (errno) if it was not taken: the buffer is
 * full and flushing it failed now or at the last flush (a full buffer is
 * only retried by ht_evlog_flush, so a full disk costs no call per event). */
int ht_evlog_write(struct ht_evlog *l, int64_t timestamp, const char *channel, const void *data, int32_t datalen);
/* Writes the buffered records: 0 if all reached the file, -1 (errno, also in
 * write_errno) if some are still buffered (whole records written before the
 * failure are counted in n_written). */
int ht_evlog_flush(struct ht_evlog *l);
long ht_evlog_tell(const struct ht_evlog *l);
/* Flushes (writer) and closes; -1 if records were left unwritten (their
 * number is in n_buffered before the call: read it first) or close failed. */
int ht_evlog_close(struct ht_evlog *l);

#ifdef __cplusplus
}
#endif
#endif
