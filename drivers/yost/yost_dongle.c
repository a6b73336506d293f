/* The dongle driver: Yost 3-Space 2.x wireless sensors behind one dongle (docs/yost-protocol.md,
 * "Wireless sensors through a dongle"). One process per dongle: it reads the dongle's wireless table,
 * configures every named sensor over FA (logical id addressed; replies and streamed packets carry the
 * dongle's wireless header: status, time stamp, echo, checksum, logical id, serial, length), opens the
 * dongle's floodgates and publishes IMU_<NAME> and DRIVER_STATUS_<NAME> per sensor. Each sensor has
 * the wired driver's checks (plausibility, time order, repeats); a sensor that goes silent (out of
 * range, switched off) is a counted stall said on stderr, retried, and the others keep streaming. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_driver_status_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_time.h"
#include "yost_driver.h"

struct wls {
    const struct ht_yost_wl_sensor_cfg *cfg;
    char imu_chan[96], status_chan[96];
    int lid; /* resolved from the table, -1 not (yet) */
    uint32_t serial;
    char firmware[80], hardware[120], last_error[512];
    uint8_t axis;
    int streaming; /* configured and started */
    int silent;    /* no data for the stall timeout (said on stderr) */
    int8_t state;
    struct ht_yost_unwrap unwrap;
    struct ht_yost_check check;
    int64_t seq, n_samples, n_rejected, n_repeated, n_stalls, n_reconnects;
    int64_t last_data_mono, last_try_mono;
    int repeat_reported;
    uint64_t rejected_reported;
    int64_t last_status_us, samples_at_status;
    double measured_rate;
};

struct dng {
    const struct ht_yost_driver_cfg *cfg;
    lcm_t *lcm;
    volatile sig_atomic_t *stop;
    struct ht_serial port;
    int open;
    char port_path[512];
    struct ht_yost_framer framer; /* bits: the dongle's wired header (F9 replies) or the wireless one */
    struct ht_yost_slots slots;
    int stream_len;
    uint32_t serial;
    char firmware[80], hardware[80], last_error[1024], reported_error[1024];
    uint32_t table[HT_YOST_WL_MAX_LID + 1];
    struct wls s[HT_YOST_DONGLE_MAX_SENSORS];
    int n;
    /* link counters: the totals of closed connections, the framer's at this connection's start */
    int64_t n_checksum_errors, n_resyncs, n_bytes_dropped, n_misaddressed, n_reconnects;
    uint64_t fr_checksum0, fr_resync0, fr_dropped0;
    int64_t last_status_us;
    int dongle_timeouts; /* retries in a row that got no answer at all (not even a radio failure) */
    int stopping;
    uint32_t stop_pending; /* at exit: lids whose stop reply has not come yet */
};

int ht_yost_wl_parse_spec(const char *spec, struct ht_yost_wl_sensor_cfg *out, int max, int *n, char *msg,
                          size_t msglen)
{
    *n = 0;
    if (!spec || !*spec) {
        snprintf(msg, msglen, "no sensors given (NAME=ID,...)");
        return -1;
    }
    const char *p = spec;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        const char *eq = memchr(p, '=', len);
        if (!eq || eq == p || eq + 1 == p + len) {
            snprintf(msg, msglen, "'%.*s' is not NAME=ID (ID a logical id 0..14 or a serial 0xHEX)", (int)len, p);
            return -1;
        }
        if (*n >= max) {
            snprintf(msg, msglen, "more than %d sensors (a dongle has logical ids 0..14)", max);
            return -1;
        }
        struct ht_yost_wl_sensor_cfg *c = &out[*n];
        size_t nl = (size_t)(eq - p);
        if (nl >= sizeof c->name) {
            snprintf(msg, msglen, "sensor name '%.*s' is too long", (int)nl, p);
            return -1;
        }
        for (size_t i = 0; i < nl; i++)
            if (!isalnum((unsigned char)p[i]) && p[i] != '_') {
                snprintf(msg, msglen, "sensor name '%.*s': letters, digits and _ only", (int)nl, p);
                return -1;
            }
        memcpy(c->name, p, nl);
        c->name[nl] = 0;
        char id[32];
        size_t il = len - nl - 1;
        if (il >= sizeof id) {
            snprintf(msg, msglen, "%s: '%.*s' is no logical id 0..14 nor a serial 0xHEX", c->name, (int)il, eq + 1);
            return -1;
        }
        memcpy(id, eq + 1, il);
        id[il] = 0;
        char *e = NULL;
        errno = 0;
        if (id[0] == '0' && (id[1] == 'x' || id[1] == 'X')) {
            unsigned long long v = strtoull(id + 2, &e, 16);
            if (!id[2] || *e || errno || v > 0xFFFFFFFFull || v == 0 || strlen(id + 2) > 8 || !isxdigit((unsigned char)id[2])) {
                snprintf(msg, msglen, "%s: '%s' is not a serial number 0x1..0xFFFFFFFF", c->name, id);
                return -1;
            }
            c->lid = -1;
            c->serial = (uint32_t)v;
        } else {
            long v = strtol(id, &e, 10);
            if (!id[0] || *e || errno || v < 0 || v > HT_YOST_WL_MAX_LID || !isdigit((unsigned char)id[0])) {
                snprintf(msg, msglen, "%s: '%s' is no logical id 0..14 nor a serial 0xHEX", c->name, id);
                return -1;
            }
            c->lid = (int)v;
            c->serial = 0;
        }
        for (int j = 0; j < *n; j++) {
            char a[96], b[96];
            if (ht_channel_name(a, sizeof a, "", out[j].name, "") == 0 &&
                ht_channel_name(b, sizeof b, "", c->name, "") == 0 && strcmp(a, b) == 0) {
                snprintf(msg, msglen, "sensor name %s given twice", c->name);
                return -1;
            }
            if (out[j].lid == c->lid && (c->lid >= 0 || out[j].serial == c->serial)) {
                snprintf(msg, msglen, "%s and %s name the same sensor (%s)", out[j].name, c->name, id);
                return -1;
            }
        }
        (*n)++;
        p = end ? end + 1 : p + len;
        if (end && !*p) {
            snprintf(msg, msglen, "a trailing ','");
            return -1;
        }
    }
    return 0;
}

static void set_err(char *dst, size_t cap, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void set_err(char *dst, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dst, cap, fmt, ap);
    va_end(ap);
}

static int64_t link_checksum(const struct dng *d)
{
    return d->n_checksum_errors + (int64_t)(d->framer.checksum_errors - d->fr_checksum0) + d->n_misaddressed;
}

static void report_rejected(struct dng *d, struct wls *w, int final)
{
    if ((uint64_t)w->n_rejected == w->rejected_reported)
        return;
    char why[256] = "";
    size_t k = 0;
    for (int r = 1; r < HT_YOST_REJ_N && k < sizeof why; r++)
        if (w->check.rejected[r])
            k += (size_t)snprintf(why + k, sizeof why - k, "%s%llu %s", k ? ", " : "",
                                  (unsigned long long)w->check.rejected[r], ht_yost_reject_name(r));
    if (final)
        HT_INFO("%s %s: %lld samples rejected as implausible in all (%s)", d->port_path, w->cfg->name,
                (long long)w->n_rejected, why);
    else
        HT_WARN("%s %s: %llu more samples rejected as implausible; in all %lld (%s)", d->port_path, w->cfg->name,
                (unsigned long long)((uint64_t)w->n_rejected - w->rejected_reported), (long long)w->n_rejected, why);
    w->rejected_reported = (uint64_t)w->n_rejected;
}

static void publish_status(struct dng *d, struct wls *w)
{
    int64_t now = ht_now_us();
    double dt = (double)(now - w->last_status_us) * 1e-6;
    if (w->last_status_us && dt > 0)
        w->measured_rate = (double)(w->n_samples - w->samples_at_status) / dt;
    w->last_status_us = now;
    w->samples_at_status = w->n_samples;
    report_rejected(d, w, 0);
    ht_driver_status_t m = {0};
    m.utime = now;
    m.sensor = (char *)w->cfg->name;
    m.port = d->port_path;
    m.serial_number = w->serial ? (int64_t)w->serial : -1;
    m.firmware = w->firmware;
    m.hardware = w->hardware;
    m.protocol = 2;
    m.state = w->state;
    m.configured_rate_hz = d->cfg->rate_hz;
    m.measured_rate_hz = w->measured_rate;
    m.n_samples = w->n_samples;
    /* the link's: one framer for every sensor of the dongle (a damaged frame's logical id is no guide) */
    m.n_checksum_errors = link_checksum(d);
    m.n_resyncs = d->n_resyncs + (int64_t)(d->framer.resyncs - d->fr_resync0);
    m.n_bytes_dropped = d->n_bytes_dropped + (int64_t)(d->framer.bytes_dropped - d->fr_dropped0);
    m.n_reconnects = d->n_reconnects + w->n_reconnects;
    m.n_stalls = w->n_stalls;
    m.n_rejected = w->n_rejected;
    m.n_repeated = w->n_repeated;
    m.last_error = w->last_error[0] ? w->last_error : d->last_error;
    if (ht_driver_status_t_publish(d->lcm, w->status_chan, &m) != 0)
        HT_WARN("publish %s failed", w->status_chan);
}

static void publish_all(struct dng *d)
{
    for (int i = 0; i < d->n; i++)
        publish_status(d, &d->s[i]);
    d->last_status_us = ht_now_us();
}

static void set_state(struct dng *d, struct wls *w, int8_t st)
{
    if (w->state != st) {
        w->state = st;
        publish_status(d, w);
    }
}

static void set_state_all(struct dng *d, int8_t st)
{
    for (int i = 0; i < d->n; i++)
        set_state(d, &d->s[i], st);
}

static void bank_framer(struct dng *d)
{
    d->n_checksum_errors += (int64_t)(d->framer.checksum_errors - d->fr_checksum0);
    d->n_resyncs += (int64_t)(d->framer.resyncs - d->fr_resync0);
    d->n_bytes_dropped += (int64_t)(d->framer.bytes_dropped - d->fr_dropped0);
    d->fr_checksum0 = d->framer.checksum_errors;
    d->fr_resync0 = d->framer.resyncs;
    d->fr_dropped0 = d->framer.bytes_dropped;
}

/* a new header layout for the framer, the counters kept */
static void framer_bits(struct dng *d, uint32_t bits)
{
    bank_framer(d);
    ht_yost_framer_init(&d->framer, bits, -1);
    d->fr_checksum0 = d->fr_resync0 = d->fr_dropped0 = 0;
}

static int send_pkt(struct dng *d, uint8_t start, uint8_t lid, uint8_t cmd, const uint8_t *params, size_t np)
{
    return ht_yost_port_send(&d->port, start, lid, cmd, params, np);
}

static int drain(struct dng *d, int quiet_ms, int max_ms)
{
    return ht_yost_port_drain(&d->port, quiet_ms, max_ms);
}

static void handle_frame(struct dng *d, const struct ht_yost_frame *fr, int64_t host_mono);

/* One transaction. lid < 0: F9 to the dongle (framer bits: its wired header); else FA to the sensor at
 * lid (the wireless header), while the other sensors' streamed packets that arrive meanwhile are
 * published. The reply frame with echo == cmd (and that lid). */
static ht_yost_err txn(struct dng *d, int lid, uint8_t cmd, const uint8_t *params, size_t np, uint8_t *out,
                       size_t want, int timeout_ms)
{
    if (send_pkt(d, lid < 0 ? HT_YOST_START_WIRED_HDR : HT_YOST_START_WL_HDR, (uint8_t)(lid < 0 ? 0 : lid), cmd,
                 params, np) != 0)
        return HT_YOST_ERR_IO;
    /* replies of at most the length wanted (a stray byte before one is passed), between the streamed packets
     * of the length kept (or, before anything streams, no packets) */
    d->framer.max_len = (int)want;
    int64_t end = ht_mono_us() + (int64_t)timeout_ms * 1000;
    uint8_t buf[512];
    ht_yost_err e = HT_YOST_ERR_TIMEOUT;
    int late = 0;
    while (!*d->stop) {
        int left = (int)((end - ht_mono_us()) / 1000);
        if (left <= 0 && late++ >= 64)
            break;
        ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, left > 0 ? left : 0);
        int64_t now = ht_mono_us();
        if (k < 0) {
            e = HT_YOST_ERR_IO;
            goto out;
        }
        if (k == 0 && left <= 0)
            break;
        int done = 0;
        for (ssize_t off = 0; off < k;) {
            off += (ssize_t)ht_yost_framer_feed(&d->framer, buf + off, (size_t)(k - off));
            struct ht_yost_frame fr;
            while (ht_yost_framer_next(&d->framer, &fr)) {
                if (lid >= 0 && fr.h.echo == 0xFF) { /* another sensor's packet (also after the reply: the rest
                                                        of this read) */
                    handle_frame(d, &fr, now);
                    continue;
                }
                if (done || fr.h.echo != cmd || (lid >= 0 && fr.h.lid != lid))
                    continue;
                if (fr.h.status != 0)
                    e = HT_YOST_ERR_SUPP; /* the sensor refused, or the radio did not reach it */
                else if (fr.len != want)
                    e = HT_YOST_ERR_PROTO;
                else {
                    if (want)
                        memcpy(out, fr.data, want);
                    e = HT_YOST_OK;
                }
                done = 1;
            }
        }
        if (done)
            goto out;
    }
out:
    d->framer.max_len = -1;
    return e;
}

/* a radio transaction: the dongle retries (0xD3), Yost's APIs add software retries; so do we */
static ht_yost_err txn_wl(struct dng *d, int lid, uint8_t cmd, const uint8_t *params, size_t np, uint8_t *out,
                          size_t want, int tries)
{
    ht_yost_err e = HT_YOST_ERR_TIMEOUT;
    for (int i = 0; i < tries && !*d->stop; i++) {
        e = txn(d, lid, cmd, params, np, out, want, 300);
        if (e == HT_YOST_OK || e == HT_YOST_ERR_IO || e == HT_YOST_ERR_PROTO)
            break;
    }
    return e;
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

/* Configure and start one sensor (FA, the wireless header already set on the dongle). */
static ht_yost_err configure_sensor(struct dng *d, struct wls *w, int index, int tries)
{
    uint8_t r[32], p[12];
    int lid = w->lid;
    ht_yost_err e = txn_wl(d, lid, HT_YOST_CMD_STOP_STREAM, NULL, 0, NULL, 0, tries);
    if (e == HT_YOST_OK)
        e = txn_wl(d, lid, HT_YOST_CMD_SERIAL, NULL, 0, r, 4, tries);
    if (e != HT_YOST_OK) {
        set_err(w->last_error, sizeof w->last_error, "%s: %s (logical id %d, serial %08X) does not answer through the "
                "dongle (%s): out of range or off?", d->port_path, w->cfg->name, lid, (unsigned)w->serial,
                ht_yost_strerror(e));
        return e;
    }
    if (ht_yost_be_u32(r) != d->table[lid]) {
        set_err(w->last_error, sizeof w->last_error, "%s: %s: the sensor at logical id %d says serial %08X, the "
                "dongle's table %08X", d->port_path, w->cfg->name, lid, (unsigned)ht_yost_be_u32(r),
                (unsigned)d->table[lid]);
        return HT_YOST_ERR_PROTO;
    }
    if ((e = txn_wl(d, lid, HT_YOST_CMD_FIRMWARE, NULL, 0, r, 12, tries)) != HT_YOST_OK)
        return e;
    copy_ascii(w->firmware, sizeof w->firmware, r, 12);
    if ((e = txn_wl(d, lid, HT_YOST_CMD_HARDWARE, NULL, 0, r, 32, tries)) != HT_YOST_OK)
        return e;
    char hw[40];
    copy_ascii(hw, sizeof hw, r, 32);
    snprintf(w->hardware, sizeof w->hardware, "%s (via dongle %08X, logical id %d)", hw, (unsigned)d->serial, lid);
    if ((e = txn_wl(d, lid, HT_YOST_CMD_GET_AXIS, NULL, 0, r, 1, tries)) != HT_YOST_OK)
        return e;
    if (!ht_yost_axis_valid(r[0])) {
        set_err(w->last_error, sizeof w->last_error, "%s: %s: axis directions 0x%02X (0x8F) are none of the 48 valid "
                "configurations: not converted", d->port_path, w->cfg->name, r[0]);
        return HT_YOST_ERR_PROTO;
    }
    w->axis = r[0];
    if ((e = txn_wl(d, lid, HT_YOST_CMD_SET_SLOTS, d->slots.cmd, 8, NULL, 0, tries)) != HT_YOST_OK)
        return e;
    uint32_t interval = (uint32_t)llround(1e6 / d->cfg->rate_hz);
    ht_yost_put_u32(p, interval);
    ht_yost_put_u32(p + 4, 0xFFFFFFFFu);
    /* staggered starts: the sensors' packets spread over the interval (Yost's example staggers too) */
    ht_yost_put_u32(p + 8, (uint32_t)((uint64_t)interval * (uint64_t)index / (uint64_t)d->n));
    if ((e = txn_wl(d, lid, HT_YOST_CMD_SET_TIMING, p, 12, NULL, 0, tries)) != HT_YOST_OK)
        return e;
    /* the unwrap is kept: re-configuring does not reset the sensor's clock (past its 2^32 us wrap a fresh
     * unwrap would take device time back by 2^32 us); another sensor under this name gets a new one (configure) */
    w->n_rejected += ht_yost_check_end(&w->check); /* a sample held from the last stream */
    ht_yost_check_init(&w->check, d->cfg->rate_hz);
    w->repeat_reported = 0;
    if ((e = txn_wl(d, lid, HT_YOST_CMD_START_STREAM, NULL, 0, NULL, 0, tries)) != HT_YOST_OK)
        return e;
    w->streaming = 1;
    w->silent = 0;
    w->last_data_mono = w->last_try_mono = ht_mono_us();
    w->last_error[0] = 0;
    HT_INFO("%s: streaming %s at %.1f Hz (logical id %d, serial %08X, firmware %s, %s)", d->port_path, w->cfg->name,
            d->cfg->rate_hz, lid, (unsigned)w->serial, w->firmware, hw);
    return HT_YOST_OK;
}

/* Stop, identify the dongle, read its table, configure every sensor, open the floodgates.
 * HT_YOST_OK even when some sensors do not answer (they are retried while the others stream). */
static ht_yost_err configure(struct dng *d, int first)
{
    set_state_all(d, HT_DRIVER_STATUS_T_STATE_CONFIGURING);
    for (int i = 0; i < 3; i++) { /* close the floodgates: nothing streams in while configuring */
        if (send_pkt(d, HT_YOST_START_WIRED, 0, HT_YOST_CMD_STOP_STREAM, NULL, 0) != 0)
            return HT_YOST_ERR_IO;
        int r = drain(d, 60, 1000);
        if (r < 0)
            return HT_YOST_ERR_IO;
        if (r == 0)
            break;
    }
    uint8_t p[4], r[32];
    ht_yost_put_u32(p, HT_YOST_DRIVER_HEADER);
    if (send_pkt(d, HT_YOST_START_WIRED, 0, HT_YOST_CMD_SET_HEADER, p, 4) != 0)
        return HT_YOST_ERR_IO;
    framer_bits(d, HT_YOST_DRIVER_HEADER);
    ht_yost_err e = HT_YOST_ERR_TIMEOUT;
    for (int i = 0; i < 3 && e == HT_YOST_ERR_TIMEOUT; i++)
        e = txn(d, -1, HT_YOST_CMD_SERIAL, NULL, 0, r, 4, 400);
    if (e == HT_YOST_ERR_TIMEOUT || e == HT_YOST_ERR_PROTO)
        return HT_YOST_ERR_NOTYOST;
    if (e != HT_YOST_OK)
        return e;
    d->serial = ht_yost_be_u32(r);
    if ((e = txn(d, -1, HT_YOST_CMD_FIRMWARE, NULL, 0, r, 12, 400)) != HT_YOST_OK)
        return e;
    copy_ascii(d->firmware, sizeof d->firmware, r, 12);
    if ((e = txn(d, -1, HT_YOST_CMD_HARDWARE, NULL, 0, r, 32, 400)) != HT_YOST_OK)
        return e;
    copy_ascii(d->hardware, sizeof d->hardware, r, 32);
    /* the unit type at characters 4-23 (docs: 1.1): a dongle is DNG */
    char type[24];
    copy_ascii(type, sizeof type, r + 4, 20);
    if (strncmp(type, "DNG", 3) != 0) {
        set_err(d->last_error, sizeof d->last_error, "%s: not a wireless dongle (hardware '%s'): the sensors given "
                "with --dongle need one; a wired sensor takes --sensor", d->port_path, d->hardware);
        return HT_YOST_ERR_PROTO;
    }
    ht_yost_put_u32(p, HT_YOST_DRIVER_WL_HEADER);
    if ((e = txn(d, -1, 0xDB, p, 4, NULL, 0, 400)) != HT_YOST_OK)
        return e;
    if ((e = txn(d, -1, 0xDC, NULL, 0, r, 4, 400)) != HT_YOST_OK)
        return e;
    if (ht_yost_be_u32(r) != HT_YOST_DRIVER_WL_HEADER) {
        set_err(d->last_error, sizeof d->last_error, "%s: the dongle's wireless header reads back 0x%08X, not 0x%02X",
                d->port_path, (unsigned)ht_yost_be_u32(r), HT_YOST_DRIVER_WL_HEADER);
        return HT_YOST_ERR_PROTO;
    }
    uint8_t one = 1; /* auto-flush: the dongle forwards each packet as it arrives (as Yost's APIs set it) */
    if ((e = txn(d, -1, 0xB0, &one, 1, NULL, 0, 400)) != HT_YOST_OK)
        return e;
    for (uint8_t lid = 0; lid <= HT_YOST_WL_MAX_LID; lid++) {
        if ((e = txn(d, -1, 0xD0, &lid, 1, r, 4, 400)) != HT_YOST_OK)
            return e;
        d->table[lid] = ht_yost_be_u32(r);
    }
    /* the configured sensors in the table: a mismatch is the configuration's, said and fatal */
    for (int i = 0; i < d->n; i++) {
        struct wls *w = &d->s[i];
        w->lid = -1;
        if (w->cfg->lid >= 0 && d->table[w->cfg->lid])
            w->lid = w->cfg->lid;
        for (int l = 0; l <= HT_YOST_WL_MAX_LID && w->cfg->lid < 0; l++)
            if (d->table[l] == w->cfg->serial)
                w->lid = l;
        if (w->lid < 0) {
            char paired[400] = "";
            size_t k = 0;
            for (int l = 0; l <= HT_YOST_WL_MAX_LID && k < sizeof paired; l++)
                if (d->table[l])
                    k += (size_t)snprintf(paired + k, sizeof paired - k, "%s%d=0x%08X", k ? ", " : "", l,
                                          (unsigned)d->table[l]);
            char want[48];
            if (w->cfg->lid >= 0)
                snprintf(want, sizeof want, "at logical id %d", w->cfg->lid);
            else
                snprintf(want, sizeof want, "with serial 0x%08X", (unsigned)w->cfg->serial);
            set_err(d->last_error, sizeof d->last_error, "%s: dongle %08X has no sensor %s for %s (its wireless "
                    "table: %s)", d->port_path, (unsigned)d->serial, want, w->cfg->name, k ? paired : "empty");
            return HT_YOST_ERR_PROTO;
        }
        if (w->serial != d->table[w->lid]) /* another sensor under this name (or the first): its own clock */
            memset(&w->unwrap, 0, sizeof w->unwrap);
        w->serial = d->table[w->lid];
    }
    HT_INFO("%s: dongle %08X (firmware %s, %s): %d sensors", d->port_path, (unsigned)d->serial, d->firmware,
            d->hardware, d->n);
    framer_bits(d, HT_YOST_DRIVER_WL_HEADER);
    ht_yost_slots_driver(&d->slots);
    d->stream_len = ht_yost_slots_data_len(&d->slots);
    int ok = 0;
    for (int i = 0; i < d->n && !*d->stop; i++) {
        struct wls *w = &d->s[i];
        w->streaming = 0;
        e = configure_sensor(d, w, i, 3);
        if (e == HT_YOST_ERR_IO)
            return e;
        if (e == HT_YOST_OK) {
            ok++;
            continue;
        }
        if (e == HT_YOST_ERR_PROTO) { /* the sensor is not what the table says: the configuration's */
            snprintf(d->last_error, sizeof d->last_error, "%s", w->last_error);
            return e;
        }
        HT_WARN("%s; the other sensors go on, this one is retried", w->last_error);
        w->silent = 1;
        w->n_stalls++;
        w->last_try_mono = ht_mono_us();
        set_state(d, w, HT_DRIVER_STATUS_T_STATE_STALLED);
    }
    (void)first;
    d->framer.expect_stream_len = d->stream_len;
    if (send_pkt(d, HT_YOST_START_WIRED, 0, HT_YOST_CMD_START_STREAM, NULL, 0) != 0) /* open the floodgates */
        return HT_YOST_ERR_IO;
    for (int i = 0; i < d->n; i++)
        if (d->s[i].streaming)
            set_state(d, &d->s[i], HT_DRIVER_STATUS_T_STATE_STREAMING);
    if (!ok)
        HT_WARN("%s: none of the %d sensors answers yet; retrying", d->port_path, d->n);
    return HT_YOST_OK;
}

static int publish_sample(struct dng *d, struct wls *w, const struct ht_yost_data *y, int64_t dev, int64_t host_mono,
                          int *why_out)
{
    *why_out = HT_YOST_REJ_NONE;
    if (ht_yost_check_repeat(&w->check, y, dev)) {
        w->n_repeated++;
        if (!w->repeat_reported)
            HT_INFO("%s %s: packets repeat the last sample (the stream is faster than the sensor's filter): not "
                    "published, counted as n_repeated", d->port_path, w->cfg->name);
        w->repeat_reported = 1;
        return 1;
    }
    int why = ht_yost_check_publish(&w->check, d->lcm, w->imu_chan, w->cfg->name, &w->seq, y, dev, host_mono,
                                    &w->n_samples, &w->n_rejected);
    if (why == HT_YOST_HELD)
        return 2; /* time ahead: the next sample decides */
    if (why != HT_YOST_REJ_NONE) {
        HT_DEBUG("%s: sample rejected (%s)", w->cfg->name, ht_yost_reject_name(why));
        *why_out = why;
        return -1;
    }
    return 0;
}

static void handle_frame(struct dng *d, const struct ht_yost_frame *fr, int64_t host_mono)
{
    if (fr->h.echo != 0xFF) { /* a start / stop reply; at exit a sensor's stop reply ends its stream */
        if (d->stopping && fr->h.echo == HT_YOST_CMD_STOP_STREAM && fr->h.lid <= HT_YOST_WL_MAX_LID)
            d->stop_pending &= ~(1u << fr->h.lid);
        return;
    }
    struct wls *w = NULL;
    for (int i = 0; i < d->n; i++)
        if (d->s[i].lid >= 0 && d->s[i].lid == fr->h.lid)
            w = &d->s[i];
    /* the lid and the serial are outside the checksum: they must agree, or the frame is no one's. Consumed:
     * the frame passed echo, length and checksum, and a shift inside a packet (a dropped byte) leaves its
     * header's lid and serial intact: a damaged header byte of a packet framed right */
    if (!w || fr->h.serial != w->serial) {
        d->n_misaddressed++;
        return;
    }
    struct ht_yost_data y;
    int bad = fr->h.status != 0                                                       ? HT_YOST_REJ_STATUS
              : ht_yost_decode_slots(&d->slots, fr->data, fr->len, &y) != HT_YOST_OK ? HT_YOST_REJ_DECODE
                                                                                     : HT_YOST_REJ_NONE;
    if (bad != HT_YOST_REJ_NONE) {
        w->check.rejected[bad]++;
        w->n_rejected++;
        if (ht_yost_reject_misframed(bad)) /* a status is the content of a packet framed right: consumed */
            ht_yost_framer_reject(&d->framer);
        return;
    }
    ht_yost_axes_to_natural(w->axis, &y);
    if (w->silent) { /* back after a silence (still streaming): a new stream, as after a re-configuration; the
                        time stamp gap of the silence is no fault */
        w->n_rejected += ht_yost_check_end(&w->check); /* a sample held from the last stream */
        ht_yost_check_init(&w->check, d->cfg->rate_hz); /* the unwrap is kept: the sensor's clock ran on */
    }
    struct ht_yost_unwrap uw = w->unwrap;
    int64_t dev = ht_yost_unwrap_push(&uw, fr->h.timestamp_us);
    int why;
    int pr = publish_sample(d, w, &y, dev, host_mono, &why);
    if (pr < 0) {
        if (ht_yost_reject_misframed(why))
            ht_yost_framer_reject(&d->framer); /* maybe no frame: look for the next packet inside it */
        return;
    }
    if (pr == 0) /* published; a held sample's (or its repeat's) time stamp is not trusted yet: no fake wrap */
        w->unwrap = uw;
    w->last_data_mono = host_mono;
    d->dongle_timeouts = 0;
    if (w->silent) { /* back in range, still streaming */
        w->silent = 0;
        w->n_reconnects++;
        w->last_error[0] = 0;
        HT_INFO("%s %s: data again (logical id %d)", d->port_path, w->cfg->name, w->lid);
    }
    if (w->state != HT_DRIVER_STATUS_T_STATE_STREAMING)
        set_state(d, w, HT_DRIVER_STATUS_T_STATE_STREAMING);
}

static void feed(struct dng *d, const uint8_t *buf, size_t k, int64_t now)
{
    for (size_t off = 0; off < k;) {
        off += ht_yost_framer_feed(&d->framer, buf + off, k - off);
        struct ht_yost_frame fr;
        while (ht_yost_framer_next(&d->framer, &fr))
            handle_frame(d, &fr, now);
    }
}

static void close_port(struct dng *d)
{
    if (d->open) {
        bank_framer(d);
        ht_serial_close(&d->port);
        d->open = 0;
    }
    for (int i = 0; i < d->n; i++)
        d->s[i].streaming = 0;
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static int resolve_port(struct dng *d)
{
    if (strcmp(d->cfg->port, "auto") != 0) {
        snprintf(d->port_path, sizeof d->port_path, "%s", d->cfg->port);
        return 0;
    }
    static char paths[16][512], serials[16][64];
    int n = ht_serial_list_yost(paths, serials, NULL, 16);
    int i = n < 0 ? -1 : ht_serial_pick_yost(serials, n, d->cfg->serial_filter);
    if (i >= 0) {
        snprintf(d->port_path, sizeof d->port_path, "%s", paths[i]);
        return 0;
    }
    set_err(d->last_error, sizeof d->last_error, n < 0 ? "--port auto: cannot list the serial ports"
                                                 : n == 0 ? "--port auto: no Yost device (USB vendor id 0x2476) found"
                                                 : i == -2 ? "--port auto: several Yost devices; choose with --serial"
                                                           : "--port auto: no Yost device with that --serial");
    return -1;
}

/* 0 streaming, 2 fatal (no --wait), 1 stop requested */
static int connect_dongle(struct dng *d, int first)
{
    int backoff_ms = 100;
    while (!*d->stop) {
        char msg[600] = "";
        ht_yost_err e = HT_YOST_ERR_IO;
        d->last_error[0] = 0;
        if (resolve_port(d) == 0) {
            e = ht_serial_open(&d->port, d->port_path, d->cfg->baud, d->cfg->open_path, msg, sizeof msg);
            if (e == HT_YOST_OK) {
                d->open = 1;
                ht_yost_framer_init(&d->framer, HT_YOST_DRIVER_HEADER, -1);
                d->fr_checksum0 = d->fr_resync0 = d->fr_dropped0 = 0;
                e = configure(d, first);
                if (e != HT_YOST_OK) {
                    if (!d->last_error[0])
                        set_err(d->last_error, sizeof d->last_error, "%s: configuring the dongle: %s", d->port_path,
                                e == HT_YOST_ERR_NOTYOST ? "no answer to 'get serial number': not a Yost dongle (or "
                                                           "wrong baud rate)"
                                                         : ht_yost_strerror(e));
                    close_port(d);
                }
            } else {
                snprintf(d->last_error, sizeof d->last_error, "%s", msg);
            }
        }
        if (e == HT_YOST_OK) {
            if (!first)
                d->n_reconnects++;
            d->reported_error[0] = 0;
            d->dongle_timeouts = 0;
            return 0;
        }
        if (first && !d->cfg->wait) {
            HT_ERROR("%s (use --wait to keep trying)", d->last_error);
            return 2;
        }
        set_state_all(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
        if (strcmp(d->last_error, d->reported_error) != 0) {
            HT_WARN("%s; waiting for the dongle (--wait): retrying, said again only if this changes", d->last_error);
            snprintf(d->reported_error, sizeof d->reported_error, "%s", d->last_error);
        }
        int64_t until = ht_mono_us() + backoff_ms * 1000;
        while (!*d->stop && ht_mono_us() < until) {
            sleep_ms(50);
            if (ht_now_us() - d->last_status_us >= (int64_t)(d->cfg->status_period_s * 1e6))
                publish_all(d);
        }
        backoff_ms = backoff_ms * 2 > 2000 ? 2000 : backoff_ms * 2;
    }
    return 1;
}

/* Sensors without data for stall_us: said and counted once, then retried every retry_us (one FA
 * attempt per command: the others' packets are published meanwhile). Returns -1 when the dongle
 * itself is gone (no answer at all, not even a radio failure), else 0. */
static int watch_sensors(struct dng *d, int64_t stall_us, int64_t retry_us)
{
    int64_t now = ht_mono_us();
    for (int i = 0; i < d->n; i++) {
        struct wls *w = &d->s[i];
        if (!w->silent && w->streaming && now - w->last_data_mono > stall_us) {
            w->silent = 1;
            w->n_stalls++;
            w->last_try_mono = now;
            set_err(w->last_error, sizeof w->last_error, "%s: %s (logical id %d): no data for %.1f s: out of range "
                    "or off?", d->port_path, w->cfg->name, w->lid, (double)stall_us * 1e-6);
            HT_WARN("%s; the other sensors go on, this one is retried", w->last_error);
            set_state(d, w, HT_DRIVER_STATUS_T_STATE_STALLED);
            continue;
        }
        if (w->silent && now - w->last_try_mono > retry_us) {
            ht_yost_err e = configure_sensor(d, w, i, 1);
            w->last_try_mono = ht_mono_us();
            if (e == HT_YOST_ERR_IO)
                return -1;
            /* not even the dongle's failure reply, three retries in a row (one can be a loaded host) */
            if (e == HT_YOST_ERR_TIMEOUT && ++d->dongle_timeouts >= 3)
                return -1;
            if (e != HT_YOST_ERR_TIMEOUT)
                d->dongle_timeouts = 0;
            if (e == HT_YOST_OK) {
                w->n_reconnects++;
                HT_INFO("%s %s: streaming again", d->port_path, w->cfg->name);
                set_state(d, w, HT_DRIVER_STATUS_T_STATE_STREAMING);
            }
        }
    }
    return 0;
}

int ht_yost_dongle_run(const struct ht_yost_driver_cfg *cfg, lcm_t *lcm, volatile sig_atomic_t *stop)
{
    struct dng *d = calloc(1, sizeof *d);
    if (!d)
        return 1;
    d->cfg = cfg;
    d->lcm = lcm;
    d->stop = stop;
    d->n = cfg->n_wireless > HT_YOST_DONGLE_MAX_SENSORS ? HT_YOST_DONGLE_MAX_SENSORS : cfg->n_wireless;
    snprintf(d->port_path, sizeof d->port_path, "%s", cfg->port);
    for (int i = 0; i < d->n; i++) {
        struct wls *w = &d->s[i];
        w->cfg = &cfg->wireless[i];
        w->lid = -1;
        w->state = HT_DRIVER_STATUS_T_STATE_STARTING;
        if (ht_channel_name(w->imu_chan, sizeof w->imu_chan, "IMU_", w->cfg->name, "") != 0 ||
            ht_channel_name(w->status_chan, sizeof w->status_chan, "DRIVER_STATUS_", w->cfg->name, "") != 0) {
            HT_ERROR("bad sensor name '%s'", w->cfg->name);
            free(d);
            return 2;
        }
    }
    publish_all(d);
    double interval_s = 1.0 / cfg->rate_hz;
    int64_t stall_us = (int64_t)(1e6 * (cfg->stall_timeout_s > 0 ? cfg->stall_timeout_s : fmax(1.0, 20.0 * interval_s)));
    int64_t retry_us = stall_us > 1000000 ? stall_us : 1000000;
    int rc = connect_dongle(d, 1);
    uint8_t buf[4096];
    while (rc == 0 && !*stop) {
        ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, 100);
        int64_t now = ht_mono_us();
        if (k < 0) {
            HT_WARN("%s: dongle gone (unplugged?); reconnecting", d->port_path);
            set_err(d->last_error, sizeof d->last_error, "%s: disconnected", d->port_path);
            close_port(d);
            set_state_all(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
            rc = connect_dongle(d, 0);
            continue;
        }
        feed(d, buf, (size_t)k, now);
        if (watch_sensors(d, stall_us, retry_us) != 0) {
            HT_WARN("%s: the dongle does not answer; reconnecting", d->port_path);
            set_err(d->last_error, sizeof d->last_error, "%s: the dongle stopped answering", d->port_path);
            close_port(d);
            set_state_all(d, HT_DRIVER_STATUS_T_STATE_DISCONNECTED);
            rc = connect_dongle(d, 0);
            continue;
        }
        if (ht_now_us() - d->last_status_us >= (int64_t)(cfg->status_period_s * 1e6))
            publish_all(d);
    }
    if (d->open) {
        /* stop every sensor and publish what it sent before: its stop reply comes after its last packet
         * (up to 2 s for all of them, then 50 ms of quiet); then close the floodgates */
        d->stopping = 1;
        for (int i = 0; i < d->n; i++)
            if (d->s[i].lid >= 0 && d->s[i].streaming && !d->s[i].silent &&
                send_pkt(d, HT_YOST_START_WL_HDR, (uint8_t)d->s[i].lid, HT_YOST_CMD_STOP_STREAM, NULL, 0) == 0)
                d->stop_pending |= 1u << d->s[i].lid;
        int64_t end = ht_mono_us() + 2000000;
        while (ht_mono_us() < end) {
            ssize_t k = ht_serial_read(&d->port, buf, sizeof buf, d->stop_pending ? 100 : 50);
            if (k < 0 || (k == 0 && !d->stop_pending))
                break;
            feed(d, buf, (size_t)k, ht_mono_us());
        }
        send_pkt(d, HT_YOST_START_WIRED, 0, HT_YOST_CMD_STOP_STREAM, NULL, 0);
        close_port(d);
    }
    for (int i = 0; i < d->n; i++) {
        struct wls *w = &d->s[i];
        w->n_rejected += ht_yost_check_end(&w->check); /* a sample still held when the stream ended */
        w->state = HT_DRIVER_STATUS_T_STATE_STOPPED;
        w->rejected_reported = (uint64_t)w->n_rejected;
        publish_status(d, w);
        w->rejected_reported = 0;
        HT_INFO("%s %s: %lld samples published, %lld rejected, %lld repeated, %lld stalls", d->port_path,
                w->cfg->name, (long long)w->n_samples, (long long)w->n_rejected, (long long)w->n_repeated,
                (long long)w->n_stalls);
        report_rejected(d, w, 1);
        if (w->n_repeated)
            HT_INFO("%s %s: %lld packets repeated the last sample: not published", d->port_path, w->cfg->name,
                    (long long)w->n_repeated);
    }
    if (d->n_misaddressed)
        HT_INFO("%s: %lld frames whose logical id and serial disagreed: dropped (counted as checksum errors)",
                d->port_path, (long long)d->n_misaddressed);
    int code = rc == 2 ? 2 : 0;
    free(d);
    return code;
}
