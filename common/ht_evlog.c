#include "ht_evlog.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}
static void put64(unsigned char *p, uint64_t v)
{
    put32(p, (uint32_t)(v >> 32));
    put32(p + 4, (uint32_t)v);
}
static uint32_t get32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}
static uint64_t get64(const unsigned char *p) { return (uint64_t)get32(p) << 32 | get32(p + 4); }

static int reserve(struct ht_evlog *l, size_t n)
{
    if (n <= l->cap)
        return 0;
    size_t c = l->cap ? l->cap : 4096;
    while (c < n)
        c *= 2;
    unsigned char *b = realloc(l->buf, c);
    if (!b)
        return -1;
    l->buf = b;
    l->cap = c;
    return 0;
}

static struct ht_evlog *open_writer(const char *path, int excl)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_CLOEXEC | (excl ? O_EXCL : O_TRUNC), 0644);
    if (fd < 0)
        return NULL;
    struct ht_evlog *l = calloc(1, sizeof *l);
    unsigned char *b = malloc(HT_EVLOG_WBUF);
    if (!l || !b) {
        free(l);
        free(b);
        close(fd);
        if (excl)
            unlink(path); /* we created it */
        errno = ENOMEM;
        return NULL;
    }
    l->fd = fd;
    l->writing = 1;
    l->wbuf = b;
    l->wcap = HT_EVLOG_WBUF;
    return l;
}

struct ht_evlog *ht_evlog_open(const char *path, const char *mode)
{
    int w = mode && (mode[0] == 'w' || mode[0] == 'x');
    if (!path || !mode || (!w && mode[0] != 'r')) {
        errno = EINVAL;
        return NULL;
    }
    if (w)
        return open_writer(path, mode[0] == 'x');
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    struct ht_evlog *l = calloc(1, sizeof *l);
    if (!l) {
        fclose(f);
        errno = ENOMEM;
        return NULL;
    }
    l->f = f;
    l->fd = -1;
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        /* read through a mapping: no copy into a buffer, no read() per event */
        void *m = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE, fileno(f), 0);
        if (m != MAP_FAILED) {
            madvise(m, (size_t)st.st_size, MADV_SEQUENTIAL);
            l->map = m;
            l->map_len = (size_t)st.st_size;
        }
    }
    return l;
}

static int read_mapped(struct ht_evlog *l, struct ht_evlog_event *ev)
{
    for (;;) {
        if (l->map_pos + 4 > l->map_len) {
            if (l->map_pos < l->map_len)
                l->truncated = 1;
            l->map_pos = l->map_len;
            return 0;
        }
        const unsigned char *p = l->map + l->map_pos;
        if (get32(p) != HT_EVLOG_MAGIC) { /* out of sync: slide to the next magic */
            l->map_pos++;
            l->bytes_skipped++;
            if (l->map_pos + 4 <= l->map_len && get32(l->map + l->map_pos) == HT_EVLOG_MAGIC)
                l->n_resyncs++;
            continue;
        }
        if (l->map_pos + 28 > l->map_len) {
            l->truncated = 1;
            l->map_pos = l->map_len;
            return 0;
        }
        int32_t clen = (int32_t)get32(p + 20), dlen = (int32_t)get32(p + 24);
        if (clen < 0 || dlen < 0 || clen > 65536 || dlen > (1 << 28)) {
            l->n_resyncs++;
            l->map_pos += 4; /* garbage lengths: search on after this magic */
            continue;
        }
        size_t need = 28 + (size_t)clen + (size_t)dlen;
        if (l->map_pos + need > l->map_len) {
            /* runs past the end: a cut-short last record, or a false magic in garbage;
             * search on (reaching the end without another record marks it truncated) */
            l->map_pos += 4;
            l->bytes_skipped += 4;
            continue;
        }
        memcpy(l->chan, p + 28, (size_t)clen);
        l->chan[clen] = 0;
        ev->eventnum = (int64_t)get64(p + 4);
        ev->timestamp = (int64_t)get64(p + 12);
        ev->channel = l->chan;
        ev->channellen = clen;
        ev->data = p + 28 + clen;
        ev->datalen = dlen;
        l->map_pos += need;
        return 1;
    }
}

int ht_evlog_read(struct ht_evlog *l, struct ht_evlog_event *ev)
{
    if (l->map)
        return read_mapped(l, ev);
    unsigned char h[28];
    size_t got = fread(h, 1, 4, l->f);
    if (got < 4)
        return ferror(l->f) ? -1 : (got ? (l->truncated = 1, 0) : 0);
    while (get32(h) != HT_EVLOG_MAGIC) { /* out of sync: slide to the next magic */
        memmove(h, h + 1, 3);
        int c = fgetc(l->f);
        if (c == EOF)
            return ferror(l->f) ? -1 : (l->truncated = 1, 0);
        h[3] = (unsigned char)c;
        l->bytes_skipped++;
        if (get32(h) == HT_EVLOG_MAGIC)
            l->n_resyncs++;
    }
    if (fread(h + 4, 1, 24, l->f) != 24) {
        l->truncated = 1;
        return ferror(l->f) ? -1 : 0;
    }
    int32_t clen = (int32_t)get32(h + 20), dlen = (int32_t)get32(h + 24);
    if (clen < 0 || dlen < 0 || clen > 65536 || dlen > (1 << 28)) {
        l->n_resyncs++; /* garbage lengths: resume the search after this magic */
        fseek(l->f, -24, SEEK_CUR);
        return ht_evlog_read(l, ev);
    }
    if (reserve(l, (size_t)clen + 1 + (size_t)dlen) != 0)
        return -1;
    size_t need = (size_t)clen + (size_t)dlen;
    if (fread(l->buf, 1, need, l->f) != need) {
        l->truncated = 1;
        return ferror(l->f) ? -1 : 0;
    }
    /* channel NUL-terminated in place: move the data one byte on */
    memmove(l->buf + clen + 1, l->buf + clen, (size_t)dlen);
    l->buf[clen] = 0;
    ev->eventnum = (int64_t)get64(h + 4);
    ev->timestamp = (int64_t)get64(h + 12);
    ev->channel = (const char *)l->buf;
    ev->channellen = clen;
    ev->data = l->buf + clen + 1;
    ev->datalen = dlen;
    return 1;
}

/* Whole records in wbuf[0, n): how many and where the last one ends. */
static size_t whole_records(const unsigned char *b, size_t n, int64_t *count)
{
    size_t off = 0;
    *count = 0;
    while (off + 28 <= n) {
        size_t rec = 28 + (size_t)get32(b + off + 20) + (size_t)get32(b + off + 24);
        if (off + rec > n)
            break;
        off += rec;
        ++*count;
    }
    return off;
}

int ht_evlog_flush(struct ht_evlog *l)
{
    if (!l->writing)
        return 0;
    size_t done = 0;
    int err = 0;
    while (done < l->wlen) {
        l->n_write_calls++;
        ssize_t k = pwrite(l->fd, l->wbuf + done, l->wlen - done, (off_t)(l->bytes_written + (int64_t)done));
        if (k > 0) {
            done += (size_t)k;
            continue;
        }
        if (k < 0 && errno == EINTR)
            continue;
        err = k < 0 ? errno : ENOSPC; /* a write of 0 bytes: treat as no space */
        break;
    }
    int64_t nrec = l->n_buffered;
    size_t whole = done;
    if (done < l->wlen) {
        /* cut back to the last whole record written: the rest is retried */
        whole = whole_records(l->wbuf, done, &nrec);
        if (whole < done && ftruncate(l->fd, (off_t)(l->bytes_written + (int64_t)whole)) != 0)
            l->trunc_failed = 1;
    }
    l->n_written += nrec;
    l->n_buffered -= nrec;
    l->bytes_written += (int64_t)whole;
    memmove(l->wbuf, l->wbuf + whole, l->wlen - whole);
    l->wlen -= whole;
    l->write_errno = err;
    if (err) {
        errno = err;
        return -1;
    }
    return 0;
}

int ht_evlog_write(struct ht_evlog *l, int64_t ts, const char *channel, const void *data, int32_t datalen)
{
    if (!l->writing || datalen < 0) {
        errno = EINVAL;
        return -1;
    }
    size_t clen = strlen(channel);
    size_t n = 28 + clen + (size_t)datalen;
    if (l->wlen + n > l->wcap) {
        if (l->write_errno) { /* retried by the next ht_evlog_flush only */
            errno = l->write_errno;
            return -1;
        }
        if (l->wlen && ht_evlog_flush(l) != 0)
            return -1;
        if (n > l->wcap) { /* a record larger than the buffer: the buffer grows to hold it */
            unsigned char *b = realloc(l->wbuf, n);
            if (!b)
                return -1;
            l->wbuf = b;
            l->wcap = n;
        }
    }
    unsigned char *p = l->wbuf + l->wlen;
    put32(p, HT_EVLOG_MAGIC);
    put64(p + 4, (uint64_t)l->next_eventnum++);
    put64(p + 12, (uint64_t)ts);
    put32(p + 20, (uint32_t)clen);
    put32(p + 24, (uint32_t)datalen);
    memcpy(p + 28, channel, clen);
    memcpy(p + 28 + clen, data, (size_t)datalen);
    l->wlen += n;
    l->n_buffered++;
    return 0;
}

long ht_evlog_tell(const struct ht_evlog *l)
{
    if (l->writing)
        return (long)(l->bytes_written + (int64_t)l->wlen);
    return l->map ? (long)l->map_pos : ftell(l->f);
}

int ht_evlog_close(struct ht_evlog *l)
{
    if (!l)
        return 0;
    int rc = 0;
    if (l->writing) {
        rc = ht_evlog_flush(l);
        int e = errno;
        if (close(l->fd) != 0 && rc == 0)
            rc = -1;
        else if (rc != 0)
            errno = e;
        free(l->wbuf);
    } else {
        if (l->map)
            munmap((void *)l->map, l->map_len);
        rc = fclose(l->f);
    }
    free(l->buf);
    free(l);
    return rc;
}
