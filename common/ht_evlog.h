/* ht_evlog: LCM event-log files (the format lcm-logger writes and
 * lcm-logplayer reads), with a reusable buffer and one fread/fwrite per
 * event: the replay and the logger move millions of events.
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
};

/* mode "r" or "w". NULL with errno on failure. */
struct ht_evlog *ht_evlog_open(const char *path, const char *mode);
/* 1 and *ev for the next event, 0 at the end (see ->truncated), -1 on a read error. */
int ht_evlog_read(struct ht_evlog *l, struct ht_evlog_event *ev);
/* 0 or -1 (errno). */
int ht_evlog_write(struct ht_evlog *l, int64_t timestamp, const char *channel, const void *data, int32_t datalen);
int ht_evlog_flush(struct ht_evlog *l);
long ht_evlog_tell(const struct ht_evlog *l);
int ht_evlog_close(struct ht_evlog *l);

#ifdef __cplusplus
}
#endif
#endif
