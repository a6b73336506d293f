#include "yost_driver.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_driver_status_t.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_time.h"

struct drv {
    const struct ht_yost_driver_cfg *cfg;
    lcm_t *lcm;
    volatile sig_atomic_t *stop;
    struct ht_serial port;
    int open;
    char port_path[512];
    char imu_chan[96], status_chan[96];
    struct ht_yost_framer framer;
    struct ht_yost_slots slots;
    int proto;                     /* 2 or 3 once known (cfg->protocol, or detected), 0 not yet */
    int proto_from;                /* how proto was known: PROTO_FROM_* */
    int usb_generation;            /* --port auto: what the USB ids say (2, 3), 0 nothing */
    struct ht_yost3_framer framer3; /* 3.x */
    struct ht_yost3_slots slots3;
    struct ht_yost3_axes axes3;    /* the sensor's axis_order */
    uint8_t rx3[8192];             /* a 3.x settings reply being read */
    int stream_len;
    struct ht_yost_unwrap unwrap;
    struct ht_yost_check check; /* plausibility of values and time stamps; rejections by reason */
    uint64_t rejected_reported; /* total rejections already reported on stderr */
    char reported_error[1024];  /* the connection error last said on stderr */
    int64_t seq;
    int8_t state;
    int64_t serial_number;
    uint8_t axis;               /* 2.x: the sensor's axis directions (0x8F): converted in software */
    int repeat_reported;        /* the first repeated sample of this connection was said on stderr */
    char firmware[80], hardware[80], last_error[1024];
    struct ht_yost_driver_stats st;
    uint64_t fr_checksum0, fr_resync0, fr_dropped0; /* framer counters at the start of this connection */
    int64_t last_status_us, samples_at_status;
    int64_t last_data_mono;
    double measured_rate;
};

enum { PROTO_FROM_OPTION = 1, PROTO_FROM_USB, PROTO_FROM_PROBE };

void ht_yost_driver_cfg_default(struct ht_yost_driver_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->port = "auto";
    c->sensor = "HAND";
    c->rate_hz = 100.0;
    c->baud = 115200;
    c->status_period_s = 1.0;
    c->open_path = HT_SERIAL_AUTO;
}

static void set_error(struct drv *d, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void set_error(struct drv *d, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->last_error, sizeof d->last_error, fmt, ap);
    va_end(ap);
}

static void report_rejected(struct drv *d, int final);

/* the active framer's counters */
static uint64_t fr_checksum(const struct drv *d)
{
    return d->proto == 3 ? d->framer3.checksum_errors : d->framer.checksum_errors;
}
static uint64_t fr_resyncs(const struct drv *d)
{
    return d->proto == 3 ? d->framer3.resyncs : d->framer.resyncs;
}
static uint64_t fr_dropped(const struct drv *d)
{
    return d->proto == 3 ? d->framer3.bytes_dropped : d->framer.bytes_dropped;
}

static void publish_status(struct drv *d)
{
    int64_t now = ht_now_us();
    double dt = (double)(now - d->last_status_us) * 1e-6;
    if (d->last_status_us && dt > 0)
        d->measured_rate = (double)(d->st.n_samples - d->samples_at_status) / dt;
    d->last_status_us = now;
    d->samples_at_status = d->st.n_samples;
    report_rejected(d, 0);
    ht_driver_status_t m = {0};
    m.utime = now;
    m.sensor = (char *)d->cfg->sensor;
    m.port = d->port_path;
    m.serial_number = d->serial_number;
    m.firmware = d->firmware;
    m.hardware = d->hardware;
    m.protocol = (int8_t)d->proto;
    m.state = d->state;
    m.configured_rate_hz = d->cfg->rate_hz;
    m.measured_rate_hz = d->measured_rate;
    /* framer counters of the current connection + the totals of earlier ones */
    m.n_samples = d->st.n_samples;
    m.n_checksum_errors = d->st.n_checksum_errors + (int64_t)(fr_checksum(d) - d->fr_checksum0);
    m.n_resyncs = d->st.n_resyncs + (int64_t)(fr_resyncs(d) - d->fr_resync0);
    m.n_bytes_dropped = d->st.n_bytes_dropped + (int64_t)(fr_dropped(d) - d->fr_dropped0);
    m.n_reconnects = d->st.n_reconnects;
    m.n_stalls = d->st.n_stalls;
    m.n_rejected = d->st.n_rejected;
    m.n_repeated = d->st.n_repeated;
    m.last_error = d->last_error;
    if (ht_driver_status_t_publish(d->lcm, d->status_chan, &m) != 0)
        HT_WARN("publish %s failed", d->status_chan);
}

/* "3 time order, 1 jump": the rejections by reason */
static void rejected_by_reason(const struct drv *d, char *out, size_t cap)
{
    size_t k = 0;
    out[0] = 0;
    for (int r = 1; r < HT_YOST_REJ_N; r++)
        if (d->check.rejected[r] && k < cap)
            k += (size_t)snprintf(out + k, cap - k, "%s%llu %s", k ? ", " : "",
                                  (unsigned long long)d->check.rejected[r], ht_yost_reject_name(r));
}

/* on stderr, at most once per status period: the rejections since the last report */
static void report_rejected(struct drv *d, int final)
{
    if ((uint64_t)d->st.n_rejected == d->rejected_reported)
        return;
    char why[256];
    rejected_by_reason(d, why, sizeof why);
    if (final)
        HT_INFO("%s: %lld samples rejected as implausible in all (%s)", d->port_path, (long long)d->st.n_rejected, why);
    else
        HT_WARN("%s: %llu more samples rejected as implausible; in all %lld (%s)", d->port_path,
                (unsigned long long)((uint64_t)d->st.n_rejected - d->rejected_reported), (long long)d->st.n_rejected,
                why);
    d->rejected_reported = (uint64_t)d->st.n_rejected;
}

static void set_state(struct drv *d, int8_t s)
{
    if (d->state != s) {
        d->state = s;
        publish_status(d);
    }
}

/* fold this connection's framer counters into the totals */
static void bank_framer(struct drv *d)
{
    d->st.n_checksum_errors += (int64_t)(fr_checksum(d) - d->fr_checksum0);
    d->st.n_resyncs += (int64_t)(fr_resyncs(d) - d->fr_resync0);
    d->st.n_bytes_dropped += (int64_t)(fr_dropped(d) - d->fr_dropped0);
    d->fr_checksum0 = fr_checksum(d);
    d->fr_resync0 = fr_resyncs(d);
    d->fr_dropped0 = fr_dropped(d);
}

int ht_yost_port_send(struct ht_serial *port, uint8_t start, uint8_t lid, uint8_t cmd, const uint8_t *params,
                      size_t np)
{
    uint8_t pkt[64];
    size_t n = ht_yost_encode_command(pkt, sizeof pkt, start, lid, cmd, params, np);
    return n && ht_serial_write_all(port, pkt, n, 500) == 0 ? 0 : -1;
}

static int send_cmd(struct drv *d, uint8_t start, uint8_t cmd, const uint8_t *params, size_t np)
{
    return ht_yost_port_send(&d->port, start, 0, cmd, params, np);
}

int ht_yost_port_drain(struct ht_serial *port, int quiet_ms, int max_ms)
{
    uint8_t buf[512];
    int64_t end = ht_mono_us() + (int64_t)max_ms * 1000;
    while (ht_mono_us() < end) {
        ssize_t k = ht_serial_read(port, buf, sizeof buf, quiet_ms);
        if (k < 0)
            return -1;
        if (k == 0)
            return 0;
    }
    return 1; /* still talking */
}

static int drain(struct drv *d, int quiet_ms, int max_ms)
{
    return ht_yost_port_drain(&d->port, quiet_ms, max_ms);
}

/* Reply bytes before the deadline end (host clock): > 0 bytes read, 0 none yet, -1 the port failed,
 * -2 timed out. Past the deadline, what already arrived is still read (a driver kept off the CPU past
 * its deadline must not call a reply that is waiting in the buffer a timeout); *late counts those reads. */
static ssize_t read_reply(struct drv *d, uint8_t *buf, size_t cap, int64_t end, int *late)
{
    int left = (int)((end - ht_mono_us()) / 1000);
    if (left <= 0 && (*late)++ >= 64)
        return -2;
    ssize_t k = ht_serial_read(&d->port, buf, cap, left > 0 ? left : 0);
    if (k < 0)
        return -1;
    return left <= 0 && k == 0 ? -2 : k;
}

/* One F9 transaction: the reply frame with echo == cmd. */
static ht_yost_err txn(struct drv *d, uint8_t cmd, const uint8_t *params, size_t np, uint8_t *out, size_t want,
                       int timeout_ms)
{
    if (send_cmd(d, HT_YOST_START_WIRED_HDR, cmd, params, np) != 0)
        return HT_YOST_ERR_IO;
    ht_yost_framer_reset(&d->framer);
    d->framer.expect_stream_len = -1;
    d->framer.max_len = (int)want; /* a longer candidate is no frame: a stray byte before the reply is passed */
    int64_t end = ht_mono_us() + (int64_t)timeout_ms * 1000;
    uint8_t buf[256];
    int late_reads = 0;
    while (!*d->stop) {
        ssize_t k = read_reply(d, buf, sizeof buf, end, &late_reads);
        if (k < 0)
            return k == -1 ? HT_YOST_ERR_IO : HT_YOST_ERR_TIMEOUT;
        for (ssize_t off = 0; off < k;) {
            off += (ssize_t)ht_yost_framer_feed(&d->framer, buf + off, (size_t)(k - off));
            struct ht_yost_frame fr;
            while (ht_yost_framer_next(&d->framer, &fr)) {
                if (fr.h.echo != cmd)
                    continue;
                if (fr.h.status != 0)
                    return HT_YOST_ERR_SUPP;
                if (fr.len != want) {
                    set_error(d, "%s: the reply to command 0x%02X has %u data bytes, not %zu", d->port_path, cmd,
                              (unsigned)fr.len, want);
                    return HT_YOST_ERR_PROTO;
                }
                if (want)
                    memcpy(out, fr.data, want);
                return HT_YOST_OK;
            }
        }
    }
    return HT_YOST_ERR_TIMEOUT;
}

static void copy_ascii(char *dst, size_t cap, const uint8_t *src, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; i < n && k + 1 < cap; i++)
        if (src[i] >= 0x20 && src[i] < 0x7F)
            dst[k++] = (char)src[i];
    while (k && dst[k - 1] == ' ')
        k--;
    dst[k] = 0;
}

/* Stop any stream (F7 56 56 means stop streaming in both generations and gets no reply in either)
 * and drain until the line is quiet. */
static ht_yost_err quiesce(struct drv *d)
{
    for (int i = 0; i < 3; i++) { /* the unit may still stream from a previous run */
        if (send_cmd(d, HT_YOST_START_WIRED, HT_YOST_CMD_STOP_STREAM, NULL, 0) != 0)
            return HT_YOST_ERR_IO;
        int r = drain(d, 60, 1000);
        if (r < 0)
            return HT_YOST_ERR_IO;
        if (r == 0)
            break;
    }
    return HT_YOST_OK;
}

/* 2.x: stop any stream, identify, set header/slots/timing, start. */
static ht_yost_err configure2(struct drv *d)
{
    ht_yost_err q = quiesce(d);
    if (q != HT_YOST_OK)
        return q;
    uint8_t p[12];
    ht_yost_put_u32(p, HT_YOST_DRIVER_HEADER);
    if (send_cmd(d, HT_YOST_START_WIRED, HT_YOST_CMD_SET_HEADER, p, 4) != 0) /* F7: no reply */
        return HT_YOST_ERR_IO;
    uint8_t r[32];
    ht_yost_err e = HT_YOST_ERR_TIMEOUT;
    for (int i = 0; i < 3 && e == HT_YOST_ERR_TIMEOUT; i++)
        e = txn(d, HT_YOST_CMD_SERIAL, NULL, 0, r, 4, 400);
    if (e == HT_YOST_ERR_TIMEOUT || e == HT_YOST_ERR_PROTO)
        return HT_YOST_ERR_NOTYOST;
    if (e != HT_YOST_OK)
        return e;
    d->serial_number = ht_yost_be_u32(r);
    if ((e = txn(d, HT_YOST_CMD_GET_HEADER, NULL, 0, r, 4, 400)) != HT_YOST_OK)
        return e;
    if (ht_yost_be_u32(r) != HT_YOST_DRIVER_HEADER) {
        set_error(d, "%s: the sensor reads back header 0x%08X (0xDE) after the driver set 0x%08X (0xDD): it did not "
                     "take the header", d->port_path, (unsigned)ht_yost_be_u32(r), (unsigned)HT_YOST_DRIVER_HEADER);
        return HT_YOST_ERR_PROTO;
    }
    if ((e = txn(d, HT_YOST_CMD_FIRMWARE, NULL, 0, r, 12, 400)) != HT_YOST_OK)
        return e;
    copy_ascii(d->firmware, sizeof d->firmware, r, 12);
    if ((e = txn(d, HT_YOST_CMD_HARDWARE, NULL, 0, r, 32, 400)) != HT_YOST_OK)
        return e;
    copy_ascii(d->hardware, sizeof d->hardware, r, 32);
    char type[24];
    copy_ascii(type, sizeof type, r + 4, 20); /* the unit type (docs: 1.1) */
    if (strncmp(type, "DNG", 3) == 0) {
        set_error(d, "%s: a wireless dongle (hardware '%s'): name its sensors with --dongle NAME=ID,... (one driver "
                     "for all of them; docs/yost-protocol.md)", d->port_path, d->hardware);
        HT_ERROR("%s", d->last_error);
        return HT_YOST_ERR_PROTO;
    }
    if ((e = txn(d, HT_YOST_CMD_GET_AXIS, NULL, 0, r, 1, 400)) != HT_YOST_OK)
        return e;
    if (!ht_yost_axis_valid(r[0])) {
        snprintf(d->last_error, sizeof d->last_error,
                 "sensor axis directions 0x%02X (0x8F) are none of the 48 valid configurations: not converted", r[0]);
        HT_ERROR("%s", d->last_error);
        return HT_YOST_ERR_PROTO;
    }
    /* converted in software, the sensor left as the lab set it up (docs/architecture.md, axis directions) */
    if (r[0] != d->axis || r[0] != HT_YOST_AXIS_DEFAULT)
        HT_INFO("%s: sensor axis directions 0x%02X: samples converted from them to the right-handed frame",
                d->port_path, r[0]);
    d->axis = r[0];
    ht_yost_slots_driver(&d->slots);
    if ((e = txn(d, HT_YOST_CMD_SET_SLOTS, d->slots.cmd, 8, NULL, 0, 400)) != HT_YOST_OK)
        return e;
    uint32_t interval = (uint32_t)llround(1e6 / d->cfg->rate_hz);
    ht_yost_put_u32(p, interval);
    ht_yost_put_u32(p + 4, 0xFFFFFFFFu);
    ht_yost_put_u32(p + 8, 0);
    if ((e = txn(d, HT_YOST_CMD_SET_TIMING, p, 12, NULL, 0, 400)) != HT_YOST_OK)
        return e;
    d->stream_len = ht_yost_slots_data_len(&d->slots);
    if ((e = txn(d, HT_YOST_CMD_START_STREAM, NULL, 0, NULL, 0, 400)) != HT_YOST_OK)
        return e;
    d->framer.expect_stream_len = d->stream_len;
    d->framer.max_len = -1; /* streaming: packets and the bare start/stop replies only */
    d->repeat_reported = 0;
    /* the unwrap is kept: a stall's re-initialisation does not reset the sensor's clock, and after its 2^32 us
     * wrap a fresh unwrap would take device time back by 2^32 us (it is reset with the connection: close_port) */
    d->st.n_rejected += ht_yost_check_end(&d->check); /* a sample held from the last stream */
    ht_yost_check_init(&d->check, d->cfg->rate_hz);
    d->last_data_mono = ht_mono_us();
    HT_INFO("%s: streaming %s at %.1f Hz (serial %08llX, firmware %s, %s)", d->port_path, d->cfg->sensor,
            d->cfg->rate_hz, (unsigned long long)d->serial_number, d->firmware, d->hardware);
    set_state(d, HT_DRIVER_STATUS_T_STATE_STREAMING);
    return HT_YOST_OK;
}

/* ---- 3.x ---- */
static int send3(struct drv *d, const uint8_t *p, size_t n)
{
    return ht_serial_write_all(&d->port, p, n, 500) == 0 ? 0 : -1;
}

/* One 3.x settings exchange: req out, then the reply (a read reply when n_write_keys == 0,
 * else a write reply for that many keys) from d->rx3, skipping bytes before it one at a time.
 * kv points into d->rx3 until the next exchange. A reply with the right id that fails its check
 * (its checksum, or, read, a key that cannot be in it) is damage: counted in n_checksum_errors and
 * skipped; no valid reply after it in time is PROTO (message set), nothing at all TIMEOUT. */
static ht_yost_err settings3(struct drv *d, const uint8_t *req, size_t n, unsigned n_write_keys, struct ht_yost3_kv *kv,
                             size_t max, size_t *nkv, int timeout_ms)
{
    if (send3(d, req, n) != 0)
        return HT_YOST_ERR_IO;
    size_t have = 0;
    int64_t end = ht_mono_us() + (int64_t)timeout_ms * 1000;
    int late_reads = 0;
    const char *damage = NULL; /* what the last damaged reply failed */
    while (!*d->stop) {
        while (have) {
            size_t used;
            ht_yost3_err e;
            if (n_write_keys) {
                uint8_t err, ok;
                e = ht_yost3_parse_write_reply(d->rx3, have, 1, n_write_keys, &err, &ok, &used);
                if (e == HT_YOST3_ERR_REFUSED) {
                    set_error(d, "%s: the sensor refused a setting (err %u after %u of %u)", d->port_path, err, ok,
                              n_write_keys);
                    return HT_YOST_ERR_SUPP;
                }
            } else {
                e = ht_yost3_parse_read_reply(d->rx3, have, kv, max, nkv, &used);
                if (e == HT_YOST3_ERR_KEY) {
                    set_error(d, "%s: the sensor does not know a setting the driver reads (<KEY_ERROR>)", d->port_path);
                    return HT_YOST_ERR_SUPP;
                }
            }
            if (e == HT_YOST3_OK)
                return HT_YOST_OK;
            if (e == HT_YOST3_ERR_SHORT && have < sizeof d->rx3)
                break;
            if ((e == HT_YOST3_ERR_CHECKSUM || (e == HT_YOST3_ERR_PROTO && !n_write_keys)) && have >= 4 &&
                ht_yost3_le_u32(d->rx3) == (n_write_keys ? HT_YOST3_WRITE_ID : HT_YOST3_READ_ID)) {
                d->st.n_checksum_errors++; /* the reply, damaged on the line: dropped */
                damage = e == HT_YOST3_ERR_CHECKSUM ? "a bad checksum" : "a key or separator that cannot be in it";
            }
            memmove(d->rx3, d->rx3 + 1, --have); /* not a reply here: one byte on */
        }
        ssize_t k = read_reply(d, d->rx3 + have, sizeof d->rx3 - have, end, &late_reads);
        if (k == -1)
            return HT_YOST_ERR_IO;
        if (k < 0)
            break;
        have += (size_t)k;
    }
    if (damage) {
        set_error(d, "%s: a damaged reply to a 3.x settings %s (%s): dropped", d->port_path,
                  n_write_keys ? "write" : "read", damage);
        return HT_YOST_ERR_PROTO;
    }
    return HT_YOST_ERR_TIMEOUT;
}

/* A 3.x settings read of keys (';' between them), tried up to 3 times while no reply or only a
 * damaged one comes: PROTO (message set) when a damaged one came and no valid one, TIMEOUT when
 * nothing came. A damaged reply that a retry made good leaves no message (it is counted). */
static ht_yost_err read3(struct drv *d, const char *keys, struct ht_yost3_kv *kv, size_t max, size_t *nkv)
{
    uint8_t req[512];
    size_t n = ht_yost3_encode_read(req, sizeof req, HT_YOST3_START_READ_ID, keys);
    if (!n)
        return HT_YOST_ERR_ARG;
    char before[sizeof d->last_error];
    memcpy(before, d->last_error, sizeof before);
    ht_yost_err e = HT_YOST_ERR_TIMEOUT;
    int damaged = 0;
    for (int i = 0; i < 3 && (e == HT_YOST_ERR_TIMEOUT || e == HT_YOST_ERR_PROTO); i++) {
        e = settings3(d, req, n, 0, kv, max, nkv, 500);
        damaged |= e == HT_YOST_ERR_PROTO;
    }
    if (e == HT_YOST_OK)
        memcpy(d->last_error, before, sizeof before);
    return e == HT_YOST_ERR_TIMEOUT && damaged ? HT_YOST_ERR_PROTO : e;
}

/* One 3.x F9 command: the reply frame with echo == cmd (no data expected). */
static ht_yost_err txn3(struct drv *d, uint8_t cmd, int timeout_ms)
{
    uint8_t pkt[8];
    size_t n = ht_yost3_encode_command(pkt, sizeof pkt, HT_YOST3_START_CMD_HDR, cmd, NULL, 0);
    if (!n || send3(d, pkt, n) != 0)
        return HT_YOST_ERR_IO;
    ht_yost3_framer_reset(&d->framer3);
    d->framer3.expect_stream_len = -1;
    int64_t end = ht_mono_us() + (int64_t)timeout_ms * 1000;
    uint8_t buf[256];
    int late_reads = 0;
    while (!*d->stop) {
        ssize_t k = read_reply(d, buf, sizeof buf, end, &late_reads);
        if (k < 0)
            return k == -1 ? HT_YOST_ERR_IO : HT_YOST_ERR_TIMEOUT;
        for (ssize_t off = 0; off < k;) {
            off += (ssize_t)ht_yost3_framer_feed(&d->framer3, buf + off, (size_t)(k - off));
            struct ht_yost3_frame fr;
            while (ht_yost3_framer_next(&d->framer3, &fr)) {
                if (fr.h.echo != cmd)
                    continue;
                if (fr.h.status == 0 && fr.len)
                    set_error(d, "%s: the 3.x reply to command %u carries %u data bytes, none expected", d->port_path,
                              cmd, (unsigned)fr.len);
                return fr.h.status != 0 ? HT_YOST_ERR_SUPP : fr.len ? HT_YOST_ERR_PROTO : HT_YOST_OK;
            }
        }
    }
    return HT_YOST_ERR_TIMEOUT;
}

/* 1 when bytes hold a 3.x settings answer, or its start: a run of printable bytes with <KEY_ERROR
 * or a key=... (the probe's answer arriving late, read where the 2.x firmware date was expected) */
static int looks_3x_answer(const char *b, size_t n)
{
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && (unsigned char)b[j] >= 0x20 && (unsigned char)b[j] <= 0x7E)
            j++;
        size_t k = i;
        while (k < j && ((b[k] >= 'a' && b[k] <= 'z') || (b[k] >= '0' && b[k] <= '9') || b[k] == '_'))
            k++;
        for (size_t m = i; m + 10 <= j; m++)
            if (memcmp(b + m, "<KEY_ERROR", 10) == 0)
                return 1;
        if (k > i && k < j && b[k] == '=')
            return 1;
        i = j + 1;
    }
    return 0;
}

/* The generation, by the safe probe order (docs/yost-v3.md): after the stop and drain, the 3.x
 * probe line (no 2.x start byte in it); only when nothing answers it, the 2.x firmware query
 * F7 DF DF (a get: no 2.x set-command ever reaches a sensor before its generation is known).
 * Lines end at \r or \n; any other byte outside 0x20-0x7E (line noise) starts a new one. Past each
 * deadline one read at timeout 0 takes what already arrived (a driver kept off the CPU must not
 * call an answer waiting in the buffer silence). */
static ht_yost_err detect(struct drv *d)
{
    ht_yost_err q = quiesce(d);
    if (q != HT_YOST_OK)
        return q;
    if (send3(d, (const uint8_t *)HT_YOST3_PROBE, strlen(HT_YOST3_PROBE)) != 0)
        return HT_YOST_ERR_IO;
    char line[256];
    size_t n = 0;
    int64_t end = ht_mono_us() + 500000;
    uint8_t buf[256];
    for (int last = 0; !last && !*d->stop;) {
        int64_t left = end - ht_mono_us();
        last = left <= 0;
        ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, last ? 0 : (int)(left / 1000) + 1);
        if (k < 0)
            return HT_YOST_ERR_IO;
        for (ssize_t i = 0; i < k; i++) {
            uint8_t c = buf[i];
            if (c != '\n' && c != '\r') {
                if (c < 0x20 || c > 0x7E)
                    n = 0; /* noise: the line starts after it */
                else if (n < sizeof line - 1)
                    line[n++] = (char)c;
                continue;
            }
            enum ht_yost3_line cl = ht_yost3_classify_line(line, n);
            n = 0;
            if (cl == HT_YOST3_LINE_FIRMWARE) {
                drain(d, 30, 500);
                d->proto = 3;
                d->proto_from = PROTO_FROM_PROBE;
                return HT_YOST_OK;
            }
            if (cl == HT_YOST3_LINE_BOOTLOADER) {
                set_error(d, "%s: a 3.x sensor in its bootloader (it answers 'OK'): start its firmware (3-Space "
                             "Suite) first", d->port_path);
                return HT_YOST_ERR_PROTO;
            }
        }
    }
    /* silent: perhaps 2.x */
    if (send_cmd(d, HT_YOST_START_WIRED, HT_YOST_CMD_FIRMWARE, NULL, 0) != 0)
        return HT_YOST_ERR_IO;
    n = 0;
    end = ht_mono_us() + 500000;
    for (int last = 0; !last && !*d->stop && n < 12;) {
        int64_t left = end - ht_mono_us();
        last = left <= 0;
        ssize_t k = ht_serial_read(&d->port, buf, 12 - n, last ? 0 : (int)(left / 1000) + 1);
        if (k < 0)
            return HT_YOST_ERR_IO;
        memcpy(line + n, buf, (size_t)k);
        n += (size_t)k;
    }
    /* DDMonYYYY + 3 characters, e.g. 25Apr2016A00 */
    int date = n == 12;
    for (int i = 0; date && i < 9; i++) {
        int c = (unsigned char)line[i];
        date = (i < 2 || i >= 5) ? (c >= '0' && c <= '9') : ((c | 0x20) >= 'a' && (c | 0x20) <= 'z');
    }
    if (!date && looks_3x_answer(line, n)) { /* the probe's answer, late */
        HT_WARN("%s: the answer to the 3.x probe came after its 0.5 s (the 2.x firmware query was sent meanwhile): "
                "a 3.x sensor", d->port_path);
        drain(d, 30, 500);
        d->proto = 3;
        d->proto_from = PROTO_FROM_PROBE;
        return HT_YOST_OK;
    }
    if (!date)
        return HT_YOST_ERR_NOTYOST;
    d->proto = 2;
    d->proto_from = PROTO_FROM_PROBE;
    return HT_YOST_OK;
}

static int list_has(const char *list, size_t n, int v)
{
    char tmp[HT_YOST3_STR_MAX + 1];
    if (n >= sizeof tmp)
        n = sizeof tmp - 1;
    memcpy(tmp, list, n);
    tmp[n] = 0;
    for (char *save = NULL, *t = strtok_r(tmp, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (atoi(t) == v)
            return 1;
    return 0;
}

/* 3.x: identify (one read), configure (one write: debug off, the driver's header, slots and
 * interval; never commit), read back, start. */
static ht_yost_err configure3(struct drv *d)
{
    ht_yost_err e = quiesce(d);
    if (e != HT_YOST_OK)
        return e;
    uint8_t req[512];
    struct ht_yost3_kv kv[16];
    size_t nkv = 0, n;
    e = read3(d, "serial_number;version_firmware;valid_commands;axis_order", kv, 16, &nkv);
    if (e == HT_YOST_ERR_TIMEOUT)
        return HT_YOST_ERR_NOTYOST;
    if (e != HT_YOST_OK)
        return e;
    if (nkv != 4) {
        set_error(d, "%s: the 3.x identification read returned %zu of its 4 settings", d->port_path, nkv);
        return HT_YOST_ERR_PROTO;
    }
    d->serial_number = (int64_t)kv[0].u;
    copy_ascii(d->firmware, sizeof d->firmware, (const uint8_t *)kv[1].str, kv[1].str_len);
    static const int need[] = {HT_YOST3_CMD_CORRECTED_GYRO, HT_YOST3_CMD_CORRECTED_ACCEL, HT_YOST3_CMD_CORRECTED_MAG,
                               HT_YOST3_CMD_TARED_QUAT, HT_YOST3_CMD_GET_TIMESTAMP, HT_YOST3_CMD_START_STREAM,
                               HT_YOST3_CMD_STOP_STREAM, HT_YOST3_CMD_GET_BATCH};
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++)
        if (!list_has(kv[2].str, kv[2].str_len, need[i])) {
            set_error(d, "%s: the sensor lacks command %d (valid_commands), which the driver streams", d->port_path,
                      need[i]);
            return HT_YOST_ERR_PROTO;
        }
    char order[16];
    copy_ascii(order, sizeof order, (const uint8_t *)kv[3].str, kv[3].str_len);
    if (ht_yost3_axes_parse(order, &d->axes3) != HT_YOST3_OK) {
        set_error(d, "%s: the sensor's axis_order '%s' is not one the driver can convert", d->port_path, order);
        return HT_YOST_ERR_PROTO;
    }
    d->hardware[0] = 0;
    char before[sizeof d->last_error];
    memcpy(before, d->last_error, sizeof before);
    if (read3(d, "version_hardware", kv, 16, &nkv) == HT_YOST_OK && nkv == 1) /* optional */
        copy_ascii(d->hardware, sizeof d->hardware, (const uint8_t *)kv[0].str, kv[0].str_len);
    memcpy(d->last_error, before, sizeof before); /* not an error of this configuration */
    ht_yost3_slots_driver(&d->slots3);
    char slots[128];
    ht_yost3_slots_format(&d->slots3, slots, sizeof slots);
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, req, sizeof req, HT_YOST3_START_WRITE_ID);
    ht_yost3_build_u(&b, "debug_mode", HT_YOST3_T_U8, 0); /* no ASCII debug lines in the binary stream */
    ht_yost3_build_u(&b, "header", HT_YOST3_T_U8, HT_YOST3_DRIVER_HEADER);
    ht_yost3_build_str(&b, "stream_slots", slots);
    ht_yost3_build_u(&b, "stream_interval", HT_YOST3_T_U64, (uint64_t)llround(1e6 / d->cfg->rate_hz));
    ht_yost3_build_f32(&b, "stream_duration", 0.0f);
    ht_yost3_build_f32(&b, "stream_delay", 0.0f);
    ht_yost3_build_u(&b, "stream_mode", HT_YOST3_T_U8, 0);
    n = ht_yost3_build_end(&b);
    if (!n)
        return HT_YOST_ERR_ARG;
    if ((e = settings3(d, req, n, b.keys, NULL, 0, &nkv, 500)) != HT_YOST_OK)
        return e;
    if ((e = read3(d, "header;stream_slots", kv, 16, &nkv)) != HT_YOST_OK)
        return e;
    struct ht_yost3_slots back;
    char txt[256] = "";
    if (nkv == 2)
        copy_ascii(txt, sizeof txt, (const uint8_t *)kv[1].str, kv[1].str_len);
    if (nkv != 2 || kv[0].u != HT_YOST3_DRIVER_HEADER || ht_yost3_slots_parse(&back, txt) != HT_YOST3_OK ||
        memcmp(back.cmd, d->slots3.cmd, sizeof back.cmd) != 0) {
        set_error(d, "%s: the header or slots read back differ from what the driver wrote", d->port_path);
        return HT_YOST_ERR_PROTO;
    }
    bank_framer(d); /* the framer's counters so far (a stall's re-initialisation comes here) go into the totals */
    ht_yost3_framer_init(&d->framer3, HT_YOST3_DRIVER_HEADER, -1);
    d->fr_checksum0 = d->fr_resync0 = d->fr_dropped0 = 0;
    d->stream_len = ht_yost3_slots_data_len(&d->slots3);
    if ((e = txn3(d, HT_YOST3_CMD_START_STREAM, 500)) != HT_YOST_OK)
        return e;
    d->framer3.expect_stream_len = d->stream_len;
    d->st.n_rejected += ht_yost_check_end(&d->check); /* a sample held from the last stream */
    ht_yost_check_init(&d->check, d->cfg->rate_hz);
    d->last_data_mono = ht_mono_us();
    HT_INFO("%s: streaming %s at %.1f Hz (3.x, serial %016llX, firmware %s, axis_order %s)", d->port_path,
            d->cfg->sensor, d->cfg->rate_hz, (unsigned long long)d->serial_number, d->firmware, order);
    set_state(d, HT_DRIVER_STATUS_T_STATE_STREAMING);
    return HT_YOST_OK;
}

static ht_yost_err configure(struct drv *d)
{
    set_state(d, HT_DRIVER_STATUS_T_STATE_CONFIGURING);
    d->last_error[0] = 0; /* an attempt of its own: an earlier error (disconnected, stalled) is not its */
    if (!d->proto) {
        ht_yost_err e = detect(d);
        if (e != HT_YOST_OK)
            return e;
        HT_INFO("%s: a %s sensor", d->port_path, d->proto == 3 ? "3.x" : "2.x");
        publish_status(d);
    }
    return d->proto == 3 ? configure3(d) : configure2(d);
}

/* A decoded sample (natural axes) at device time dev: checked, converted, published. 0 published, 1 a
 * repeat of the last sample (not published, no fault), 2 held (time ahead: the next sample decides),
 * -1 rejected (counted; *why the reason) */
static int publish_sample(struct drv *d, const struct ht_yost_data *y, int64_t dev, int64_t host_mono, int *why_out)
{
    *why_out = HT_YOST_REJ_NONE;
    if (ht_yost_check_repeat(&d->check, y, dev)) {
        /* the stream outran the sensor's filter: the same sample again, nothing new */
        d->st.n_repeated++;
        if (!d->repeat_reported)
            HT_INFO("%s: packets repeat the last sample (time stamp %lld us, same values): the stream (%.1f Hz) is "
                    "faster than the sensor's filter; repeats are not published (counted as n_repeated)",
                    d->port_path, (long long)dev, d->cfg->rate_hz);
        d->repeat_reported = 1;
        return 1;
    }
    int64_t prev_dev = d->check.prev_dev_us;
    int why = ht_yost_check_publish(&d->check, d->lcm, d->imu_chan, d->cfg->sensor, &d->seq, y, dev, host_mono,
                                    &d->st.n_samples, &d->st.n_rejected);
    if (why == HT_YOST_HELD)
        return 2; /* time ahead: the next sample decides */
    if (why != HT_YOST_REJ_NONE) {
        HT_DEBUG("sample rejected (%s): device time %lld us, %lld us after the last accepted one",
                 ht_yost_reject_name(why), (long long)dev, (long long)(dev - prev_dev));
        *why_out = why;
        return -1;
    }
    return 0;
}

int ht_yost_check_publish(struct ht_yost_check *c, lcm_t *lcm, const char *chan, const char *sensor, int64_t *seq,
                          const struct ht_yost_data *y, int64_t device_us, int64_t host_mono_us, int64_t *n_samples,
                          int64_t *n_rejected)
{
    int why = ht_yost_check_sample(c, y, device_us, host_mono_us);
    struct ht_yost_data held;
    int64_t held_dev;
    int n_held_rejected;
    int release = ht_yost_check_take_held(c, &held, &held_dev, &n_held_rejected);
    *n_rejected += n_held_rejected;
    if (why == HT_YOST_HELD)
        return why;
    if (why != HT_YOST_REJ_NONE) {
        (*n_rejected)++;
        return why;
    }
    if (release) { /* the sample before this one, held as ahead of time, confirmed by this one */
        ht_yost_publish_imu(lcm, chan, sensor, (*seq)++, held_dev, &held);
        (*n_samples)++;
    }
    ht_yost_publish_imu(lcm, chan, sensor, (*seq)++, device_us, y);
    (*n_samples)++;
    return HT_YOST_REJ_NONE;
}

void ht_yost_publish_imu(lcm_t *lcm, const char *chan, const char *sensor, int64_t seq, int64_t device_us,
                         const struct ht_yost_data *y)
{
    ht_imu_t m = {0};
    m.utime = ht_now_us();
    m.device_utime = device_us;
    m.seq = seq;
    m.sensor = (char *)sensor;
    ht_yost_to_si_rh(y, m.gyro_rad_s, m.accel_m_s2, m.mag_ut, m.onboard_quat_wxyz);
    m.has_mag = 1;
    m.has_onboard_quat = (int8_t)y->has_quat;
    m.has_confidence = (int8_t)y->has_confidence;
    m.confidence = y->confidence;
    if (ht_imu_t_publish(lcm, chan, &m) != 0)
        HT_WARN("publish %s failed", chan);
}

/* 3.x: a packet in the sensor's axis_order frame, device time from its u64 time stamp slot */
static void handle_frame3(struct drv *d, const struct ht_yost3_frame *fr, int64_t host_mono)
{
    if (fr->h.echo != HT_YOST3_ECHO_STREAM)
        return; /* start reply */
    if (fr->h.status != 0) { /* a failure (framed by its length: the status byte is outside the checksum), as 2.x */
        d->check.rejected[HT_YOST_REJ_STATUS]++;
        d->st.n_rejected++;
        return; /* consumed: nothing was misframed (ht_yost_reject_misframed) */
    }
    struct ht_yost3_data y3;
    if (ht_yost3_decode_slots(&d->slots3, fr->data, fr->len, &y3) != HT_YOST3_OK || !y3.has_timestamp) {
        d->check.rejected[HT_YOST_REJ_DECODE]++;
        d->st.n_rejected++;
        ht_yost3_framer_reject(&d->framer3);
        return;
    }
    ht_yost3_data_to_natural(&d->axes3, &y3);
    struct ht_yost_data y = {0};
    memcpy(y.gyro_rad_s, y3.gyro_rad_s, sizeof y.gyro_rad_s);
    memcpy(y.accel_g, y3.accel_g, sizeof y.accel_g);
    memcpy(y.mag_gauss, y3.mag_gauss, sizeof y.mag_gauss);
    memcpy(y.quat_xyzw, y3.quat_xyzw, sizeof y.quat_xyzw);
    y.has_gyro = y3.has_gyro;
    y.has_accel = y3.has_accel;
    y.has_mag = y3.has_mag;
    y.has_quat = y3.has_quat;
    y.confidence = y3.confidence;
    y.has_confidence = y3.has_confidence;
    if (y3.timestamp_us > (uint64_t)INT64_MAX) { /* a time no sensor reaches (two cancelling flips in its top byte) */
        d->check.rejected[HT_YOST_REJ_TIME_ORDER]++;
        d->st.n_rejected++;
        return; /* consumed: a fault in the content of a packet framed right */
    }
    int why;
    if (publish_sample(d, &y, (int64_t)y3.timestamp_us, host_mono, &why) < 0 && ht_yost_reject_misframed(why))
        ht_yost3_framer_reject(&d->framer3); /* maybe no frame: look for the next packet inside it */
}

/* host_mono: read after the frame's bytes arrived */
static void handle_frame(struct drv *d, const struct ht_yost_frame *fr, int64_t host_mono)
{
    if (fr->h.echo != 0xFF)
        return; /* start reply */
    struct ht_yost_data y;
    int bad = fr->h.status != 0 ? HT_YOST_REJ_STATUS /* a failure: no data (Yost's API: non-zero = failure) */
              : ht_yost_decode_slots(&d->slots, fr->data, fr->len, &y) != HT_YOST_OK ? HT_YOST_REJ_DECODE
                                                                                   : HT_YOST_REJ_NONE;
    if (bad != HT_YOST_REJ_NONE) {
        d->check.rejected[bad]++;
        d->st.n_rejected++;
        if (ht_yost_reject_misframed(bad)) /* a status is the content of a packet framed right: consumed */
            ht_yost_framer_reject(&d->framer);
        return;
    }
    ht_yost_axes_to_natural(d->axis, &y); /* validated at configure */
    struct ht_yost_unwrap uw = d->unwrap; /* kept only if the sample is: a corrupted time stamp must not fake a wrap */
    int64_t dev = ht_yost_unwrap_push(&uw, fr->h.timestamp_us);
    int why;
    int pr = publish_sample(d, &y, dev, host_mono, &why);
    if (pr < 0) {
        if (ht_yost_reject_misframed(why))
            ht_yost_framer_reject(&d->framer); /* maybe no frame: look for the next packet inside it */
        return;
    }
    if (pr == 0) /* published; a held sample's (or its repeat's) time stamp is not trusted yet: no fake wrap */
        d->unwrap = uw;
}

/* streamed bytes through the active generation's framer */
static void feed_stream(struct drv *d, const uint8_t *buf, size_t k, int64_t now, int mark_data)
{
    for (size_t off = 0; off < k;) {
        if (d->proto == 3) {
            off += ht_yost3_framer_feed(&d->framer3, buf + off, k - off);
            struct ht_yost3_frame fr;
            while (ht_yost3_framer_next(&d->framer3, &fr)) {
                handle_frame3(d, &fr, now);
                if (mark_data)
                    d->last_data_mono = now;
            }
        } else {
            off += ht_yost_framer_feed(&d->framer, buf + off, k - off);
            struct ht_yost_frame fr;
            while (ht_yost_framer_next(&d->framer, &fr)) {
                handle_frame(d, &fr, now);
                if (mark_data)
                    d->last_data_mono = now;
            }
        }
    }
}

static void close_port(struct drv *d)
{
    if (d->open) {
        bank_framer(d);
        ht_serial_close(&d->port);
        d->open = 0;
    }
    memset(&d->unwrap, 0, sizeof d->unwrap); /* the next connection (a replug, or another sensor) starts a clock anew */
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static int resolve_port(struct drv *d)
{
    d->usb_generation = 0;
    if (strcmp(d->cfg->port, "auto") != 0) {
        snprintf(d->port_path, sizeof d->port_path, "%s", d->cfg->port);
        return 0;
    }
    static char paths[16][512], serials[16][64];
    static int gens[16];
    int n = ht_serial_list_yost(paths, serials, gens, 16);
    if (n < 0) {
        set_error(d, "--port auto: cannot list the serial ports (libserialport)");
        return -1;
    }
    int i = ht_serial_pick_yost(serials, n, d->cfg->serial_filter);
    if (i >= 0) {
        snprintf(d->port_path, sizeof d->port_path, "%s", paths[i]);
        d->usb_generation = gens[i]; /* 2 or 3 when the USB ids tell (no probe then), else 0 */
        return 0;
    }
    char found[600] = "";
    size_t k = 0;
    for (int j = 0; j < n && k < sizeof found; j++)
        k += (size_t)snprintf(found + k, sizeof found - k, "%s%s (serial '%s')", j ? ", " : "", paths[j], serials[j]);
    if (n == 0)
        set_error(d, "--port auto: no Yost sensor (USB vendor id 0x2476) found");
    else if (i == -2)
        set_error(d, "--port auto: %d Yost sensors found: %s; choose one with --serial", n, found);
    else
        set_error(d, "--port auto: no Yost sensor with serial '%s' among %s", d->cfg->serial_filter, found);
    return -1;
}

/* NOT YOST: what was sent and got no answer, by the generation and how it was known */
static void notyost_error(struct drv *d)
{
    const char *from = d->proto_from == PROTO_FROM_OPTION ? "as --protocol says"
                       : d->proto_from == PROTO_FROM_USB  ? "as its USB ids say; no probe sent"
                       : d->proto == 3                    ? "as its answer to the 3.x probe says"
                                                          : "as its answer to the 2.x firmware query says";
    if (d->proto == 2)
        set_error(d, "%s: configuring: no answer to 'get serial number' (a 2.x sensor, %s): not a Yost 3-Space "
                     "sensor (or wrong baud rate)", d->port_path, from);
    else if (d->proto == 3)
        set_error(d, "%s: configuring: no answer to a 3.x settings read (a 3.x sensor, %s): not a Yost 3-Space "
                     "sensor (or wrong baud rate)", d->port_path, from);
    else
        set_error(d, "%s: configuring: no answer to the 3.x probe nor to the 2.x firmware query: not a Yost 3-Space "
                     "sensor (or wrong baud rate)", d->port_path);
}

/* Open + configure with backoff. Returns 0 streaming, 2 fatal (no wait), 1 stop requested. */
static int connect(struct drv *d, int first)
{
    int backoff_ms = 100;
    while (!*d->stop) {
        char msg[600] = "";
        ht_yost_err e = HT_YOST_ERR_IO;
        d->last_error[0] = 0; /* this attempt's error only */
        if (resolve_port(d) == 0) {
            e = ht_serial_open(&d->port, d->port_path, d->cfg->baud, d->cfg->open_path, msg, sizeof msg);
            if (e == HT_YOST_OK) {
                d->open = 1;
                ht_yost_framer_init(&d->framer, HT_YOST_DRIVER_HEADER, -1);
                ht_yost3_framer_init(&d->framer3, HT_YOST3_DRIVER_HEADER, -1);
                d->fr_checksum0 = d->fr_resync0 = d->fr_dropped0 = 0;
                /* auto: from the USB ids when they tell, else probed; again on every connection (a
                 * replug may be another sensor) */
                d->proto = d->cfg->protocol ? d->cfg->protocol : d->usb_generation;
                d->proto_from = d->cfg->protocol ? PROTO_FROM_OPTION : d->proto ? PROTO_FROM_USB : 0;
                e = configure(d);
                if (e != HT_YOST_OK) {
                    if (e == HT_YOST_ERR_NOTYOST)
                        notyost_error(d);
                    else if (!d->last_error[0] || e != HT_YOST_ERR_PROTO)
                        snprintf(d->last_error, sizeof d->last_error, "%s: configuring: %s", d->port_path,
                                 ht_yost_strerror(e));
                    close_port(d);
                }
            } else {
                snprintf(d->last_error, sizeof d->last_error, "%s", msg);
            }
        }
        if (e == HT_YOST_OK) {
            if (!first)
                d->st.n_reconnects++;
            d->reported_error[0] = 0;
            return 0;
        }
        if (first && !d->cfg->wait) {
            HT_ERROR("%s (use --wait to keep trying)", d->last_error);
            return 2;
        }
        set_state(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
        if (strcmp(d->last_error, d->reported_error) != 0) { /* once, and again when it changes */
            HT_WARN("%s; waiting for the sensor (--wait): retrying, said again only if this changes", d->last_error);
            snprintf(d->reported_error, sizeof d->reported_error, "%s", d->last_error);
        }
        HT_DEBUG("%s; retrying in %d ms", d->last_error, backoff_ms);
        int64_t until = ht_mono_us() + backoff_ms * 1000;
        while (!*d->stop && ht_mono_us() < until) {
            sleep_ms(50);
            if (ht_now_us() - d->last_status_us >= (int64_t)(d->cfg->status_period_s * 1e6))
                publish_status(d);
        }
        backoff_ms = backoff_ms * 2 > 2000 ? 2000 : backoff_ms * 2;
    }
    return 1;
}

int ht_yost_driver_run(const struct ht_yost_driver_cfg *cfg, lcm_t *lcm, volatile sig_atomic_t *stop)
{
    if (cfg->n_wireless > 0)
        return ht_yost_dongle_run(cfg, lcm, stop);
    struct drv *d = calloc(1, sizeof *d);
    if (!d)
        return 1;
    d->cfg = cfg;
    d->lcm = lcm;
    d->stop = stop;
    d->serial_number = -1;
    d->state = HT_DRIVER_STATUS_T_STATE_STARTING;
    snprintf(d->port_path, sizeof d->port_path, "%s", cfg->port);
    if (ht_channel_name(d->imu_chan, sizeof d->imu_chan, "IMU_", cfg->sensor, "") != 0 ||
        ht_channel_name(d->status_chan, sizeof d->status_chan, "DRIVER_STATUS_", cfg->sensor, "") != 0) {
        HT_ERROR("bad sensor name '%s'", cfg->sensor);
        free(d);
        return 2;
    }
    publish_status(d);
    double interval_s = 1.0 / cfg->rate_hz;
    int64_t stall_us = (int64_t)(1e6 * (cfg->stall_timeout_s > 0 ? cfg->stall_timeout_s
                                                                  : fmax(1.0, 20.0 * interval_s)));
    int rc = connect(d, 1);
    uint8_t buf[4096];
    while (rc == 0 && !*stop) {
        ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, 100);
        int64_t now = ht_mono_us(); /* after the bytes arrived */
        if (k < 0) {
            HT_WARN("%s: port gone (unplugged?); reconnecting", d->port_path);
            set_error(d, "%s: disconnected", d->port_path);
            close_port(d);
            set_state(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
            rc = connect(d, 0);
            continue;
        }
        feed_stream(d, buf, (size_t)k, now, 1);
        if (ht_mono_us() - d->last_data_mono > stall_us) {
            d->st.n_stalls++;
            HT_WARN("%s: no data for %.1f s: stalled; re-initialising", d->port_path, (double)stall_us * 1e-6);
            set_error(d, "%s: stalled", d->port_path);
            set_state(d, HT_DRIVER_STATUS_T_STATE_STALLED);
            ht_yost_err e = configure(d);
            if (e != HT_YOST_OK) { /* not answering at all: drop the port and reconnect */
                close_port(d);
                set_state(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
                rc = connect(d, 0);
            }
            continue;
        }
        if (ht_now_us() - d->last_status_us >= (int64_t)(cfg->status_period_s * 1e6))
            publish_status(d);
    }
    if (d->open) {
        /* stop the stream, and publish what was already on the wire: no sample sent is lost */
        send_cmd(d, HT_YOST_START_WIRED, HT_YOST_CMD_STOP_STREAM, NULL, 0);
        int64_t end = ht_mono_us() + 300000;
        while (ht_mono_us() < end) {
            ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, 50);
            int64_t now = ht_mono_us();
            if (k <= 0)
                break;
            feed_stream(d, buf, (size_t)k, now, 0);
        }
        close_port(d);
    }
    d->st.n_rejected += ht_yost_check_end(&d->check); /* a sample still held when the stream ended */
    d->state = HT_DRIVER_STATUS_T_STATE_STOPPED;
    d->rejected_reported = (uint64_t)d->st.n_rejected; /* said once below, as the total */
    publish_status(d);
    d->rejected_reported = 0;
    report_rejected(d, 1);
    if (d->st.n_repeated)
        HT_INFO("%s: %lld packets repeated the last sample (stream faster than the sensor's filter): not published",
                d->port_path, (long long)d->st.n_repeated);
    int code = rc == 2 ? 2 : 0;
    free(d);
    return code;
}
