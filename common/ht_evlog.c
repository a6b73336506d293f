#include "ht_evlog.h"

#include <errno.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>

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

struct ht_evlog *ht_evlog_open(const char *path, const char *mode)
{
    int w = mode && mode[0] == 'w';
    if (!path || !mode || (!w && mode[0] != 'r')) {
        errno = EINVAL;
        return NULL;
    }
    FILE *f = fopen(path, w ? "wb" : "rb");
    if (!f)
        return NULL;
    struct ht_evlog *l = calloc(1, sizeof *l);
    if (!l) {
        fclose(f);
        errno = ENOMEM;
        return NULL;
    }
    l->f = f;
    l->writing = w;
    setvbuf(f, NULL, _IOFBF, 1 << 20);
    struct stat st;
    if (!w && fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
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

int ht_evlog_write(struct ht_evlog *l, int64_t ts, const char *channel, const void *data, int32_t datalen)
{
    size_t clen = strlen(channel);
    size_t n = 28 + clen + (size_t)datalen;
    if (reserve(l, n) != 0)
        return -1;
    unsigned char *p = l->buf;
    put32(p, HT_EVLOG_MAGIC);
    put64(p + 4, (uint64_t)l->next_eventnum++);
    put64(p + 12, (uint64_t)ts);
    put32(p + 20, (uint32_t)clen);
    put32(p + 24, (uint32_t)datalen);
    memcpy(p + 28, channel, clen);
    memcpy(p + 28 + clen, data, (size_t)datalen);
    return fwrite(p, 1, n, l->f) == n ? 0 : -1;
}

int ht_evlog_flush(struct ht_evlog *l) { return fflush(l->f); }
long ht_evlog_tell(const struct ht_evlog *l) { return l->map ? (long)l->map_pos : ftell(l->f); }

int ht_evlog_close(struct ht_evlog *l)
{
    if (!l)
        return 0;
    if (l->map)
        munmap((void *)l->map, l->map_len);
    int rc = fclose(l->f);
    free(l->buf);
    free(l);
    return rc;
}
