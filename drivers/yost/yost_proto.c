#include "yost_proto.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *ht_yost_strerror(ht_yost_err e)
{
    switch (e) {
    case HT_YOST_OK: return "ok";
    case HT_YOST_ERR_ARG: return "invalid argument";
    case HT_YOST_ERR_PROTO: return "protocol error";
    case HT_YOST_ERR_IO: return "I/O error";
    case HT_YOST_ERR_TIMEOUT: return "timeout";
    case HT_YOST_ERR_NOTYOST: return "not a Yost 3-Space sensor";
    case HT_YOST_ERR_SUPP: return "command refused by the sensor";
    }
    return "unknown error";
}

uint8_t ht_yost_checksum(const uint8_t *p, size_t n)
{
    unsigned s = 0;
    for (size_t i = 0; i < n; i++)
        s += p[i];
    return (uint8_t)(s & 0xFF);
}

size_t ht_yost_encode_command(uint8_t *out, size_t cap, uint8_t start, uint8_t lid, uint8_t cmd, const uint8_t *params,
                              size_t nparams)
{
    int wireless = start == HT_YOST_START_WL || start == HT_YOST_START_WL_HDR;
    if (!out || (nparams && !params) ||
        (start != HT_YOST_START_WIRED && start != HT_YOST_START_WIRED_HDR && !wireless) || (wireless && lid > 14))
        return 0;
    size_t len = 1 + (size_t)wireless + 1 + nparams + 1;
    if (cap < len)
        return 0;
    size_t k = 0;
    out[k++] = start;
    if (wireless)
        out[k++] = lid;
    out[k++] = cmd;
    if (nparams)
        memcpy(out + k, params, nparams);
    k += nparams;
    out[k] = ht_yost_checksum(out + 1, k - 1);
    return k + 1;
}

int ht_yost_wl_reply_parse(const uint8_t *p, size_t n, struct ht_yost_wl_reply *r, size_t *used)
{
    if (!p || !r || !used)
        return -1;
    if (n < 2)
        return 0; /* the status and the lid first */
    if (p[1] > HT_YOST_WL_MAX_LID)
        return -1;
    memset(r, 0, sizeof *r);
    r->status = p[0];
    r->lid = p[1];
    if (r->status != 0) { /* as Yost's API reads it: a failure has no length byte */
        *used = 2;
        return 1;
    }
    if (n < 3 || n < 3 + (size_t)p[2])
        return 0;
    r->len = p[2];
    r->data = p + 3;
    *used = 3 + r->len;
    return 1;
}

size_t ht_yost_wl_reply_encode(uint8_t status, uint8_t lid, const uint8_t *data, size_t len, uint8_t *out, size_t cap)
{
    if (!out || lid > HT_YOST_WL_MAX_LID || len > 255 || (len && !data && !status))
        return 0;
    size_t need = status ? 2 : 3 + len;
    if (cap < need)
        return 0;
    out[0] = status;
    out[1] = lid;
    if (status)
        return 2;
    out[2] = (uint8_t)len;
    if (len)
        memcpy(out + 3, data, len);
    return need;
}

uint32_t ht_yost_be_u32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

float ht_yost_be_f32(const uint8_t *p)
{
    uint32_t u = ht_yost_be_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

void ht_yost_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

void ht_yost_put_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    ht_yost_put_u32(p, u);
}

static const uint8_t k_field_size[7] = {1, 4, 1, 1, 1, 4, 1};

size_t ht_yost_header_size(uint32_t bits)
{
    size_t n = 0;
    for (int b = 0; b < 7; b++)
        if (bits & (1u << b))
            n += k_field_size[b];
    return n;
}

ht_yost_err ht_yost_header_decode(uint32_t bits, const uint8_t *p, size_t n, struct ht_yost_header *h)
{
    if (!p || !h || (bits & ~0x7Fu))
        return HT_YOST_ERR_ARG;
    if (n < ht_yost_header_size(bits))
        return HT_YOST_ERR_PROTO;
    memset(h, 0, sizeof *h);
    h->bits = bits;
    size_t k = 0;
    if (bits & HT_YOST_HDR_SUCCESS)
        h->status = p[k++];
    if (bits & HT_YOST_HDR_TIMESTAMP) {
        h->timestamp_us = ht_yost_be_u32(p + k);
        k += 4;
    }
    if (bits & HT_YOST_HDR_ECHO)
        h->echo = p[k++];
    if (bits & HT_YOST_HDR_CHECKSUM)
        h->checksum = p[k++];
    if (bits & HT_YOST_HDR_LID)
        h->lid = p[k++];
    if (bits & HT_YOST_HDR_SERIAL) {
        h->serial = ht_yost_be_u32(p + k);
        k += 4;
    }
    if (bits & HT_YOST_HDR_LENGTH)
        h->length = p[k++];
    return HT_YOST_OK;
}

size_t ht_yost_header_encode(const struct ht_yost_header *h, uint8_t *out, size_t cap)
{
    size_t need = ht_yost_header_size(h->bits);
    if (cap < need || (h->bits & ~0x7Fu))
        return 0;
    size_t k = 0;
    if (h->bits & HT_YOST_HDR_SUCCESS)
        out[k++] = h->status;
    if (h->bits & HT_YOST_HDR_TIMESTAMP) {
        ht_yost_put_u32(out + k, h->timestamp_us);
        k += 4;
    }
    if (h->bits & HT_YOST_HDR_ECHO)
        out[k++] = h->echo;
    if (h->bits & HT_YOST_HDR_CHECKSUM)
        out[k++] = h->checksum;
    if (h->bits & HT_YOST_HDR_LID)
        out[k++] = h->lid;
    if (h->bits & HT_YOST_HDR_SERIAL) {
        ht_yost_put_u32(out + k, h->serial);
        k += 4;
    }
    if (h->bits & HT_YOST_HDR_LENGTH)
        out[k++] = h->length;
    return k;
}

int ht_yost_slot_data_len(uint8_t cmd)
{
    if (cmd == 0xFF)
        return 0;
    const struct ht_yost_cmd_info *c = ht_yost_cmd_info(cmd);
    return c && (c->units & HT_YOST_STREAMABLE) ? c->reply_len : -1;
}

void ht_yost_slots_driver(struct ht_yost_slots *s)
{
    /* the quaternion last: a byte dropped inside a packet shifts everything after it and the framer
     * completes the packet with the next one's first byte (0x00, which the 8-bit sum cannot see);
     * with the unit quaternion at the end, such a packet fails the norm check wherever the drop */
    memset(s->cmd, 0xFF, sizeof s->cmd);
    s->cmd[0] = HT_YOST_CMD_CONFIDENCE;
    s->cmd[1] = HT_YOST_CMD_CORRECTED_ALL;
    s->cmd[2] = HT_YOST_CMD_TARED_QUAT;
}

int ht_yost_slots_data_len(const struct ht_yost_slots *s)
{
    int n = 0;
    for (int i = 0; i < 8; i++) {
        int l = ht_yost_slot_data_len(s->cmd[i]);
        if (l < 0)
            return -1;
        n += l;
    }
    return n;
}

static void get3(const uint8_t *p, float v[3])
{
    for (int j = 0; j < 3; j++)
        v[j] = ht_yost_be_f32(p + 4 * j);
}
static void put3f(uint8_t *p, const float v[3])
{
    for (int j = 0; j < 3; j++)
        ht_yost_put_f32(p + 4 * j, v[j]);
}

ht_yost_err ht_yost_decode_slots(const struct ht_yost_slots *s, const uint8_t *data, size_t n, struct ht_yost_data *out)
{
    if (!s || !out || (n && !data))
        return HT_YOST_ERR_ARG;
    int total = ht_yost_slots_data_len(s);
    if (total < 0 || (size_t)total != n)
        return HT_YOST_ERR_PROTO;
    memset(out, 0, sizeof *out);
    size_t k = 0;
    for (int i = 0; i < 8; i++) {
        uint8_t c = s->cmd[i];
        const uint8_t *p = data + k;
        switch (c) {
        case HT_YOST_CMD_CORRECTED_ALL:
            get3(p, out->gyro_rad_s);
            get3(p + 12, out->accel_g);
            get3(p + 24, out->mag_gauss);
            out->has_gyro = out->has_accel = out->has_mag = 1;
            break;
        case HT_YOST_CMD_CORRECTED_GYRO: get3(p, out->gyro_rad_s); out->has_gyro = 1; break;
        case HT_YOST_CMD_CORRECTED_ACCEL: get3(p, out->accel_g); out->has_accel = 1; break;
        case HT_YOST_CMD_CORRECTED_COMPASS: get3(p, out->mag_gauss); out->has_mag = 1; break;
        case HT_YOST_CMD_TARED_QUAT:
            for (int j = 0; j < 4; j++)
                out->quat_xyzw[j] = ht_yost_be_f32(p + 4 * j);
            out->has_quat = 1;
            break;
        case HT_YOST_CMD_CONFIDENCE: out->confidence = ht_yost_be_f32(p); out->has_confidence = 1; break;
        default: break; /* other slot data is skipped */
        }
        k += (size_t)ht_yost_slot_data_len(c);
    }
    return HT_YOST_OK;
}

size_t ht_yost_encode_slots(const struct ht_yost_slots *s, const struct ht_yost_data *in, uint8_t *out, size_t cap)
{
    int total = ht_yost_slots_data_len(s);
    if (total < 0 || (size_t)total > cap)
        return 0;
    memset(out, 0, (size_t)total);
    size_t k = 0;
    for (int i = 0; i < 8; i++) {
        uint8_t c = s->cmd[i];
        uint8_t *p = out + k;
        switch (c) {
        case HT_YOST_CMD_CORRECTED_ALL:
            put3f(p, in->gyro_rad_s);
            put3f(p + 12, in->accel_g);
            put3f(p + 24, in->mag_gauss);
            break;
        case HT_YOST_CMD_CORRECTED_GYRO: put3f(p, in->gyro_rad_s); break;
        case HT_YOST_CMD_CORRECTED_ACCEL: put3f(p, in->accel_g); break;
        case HT_YOST_CMD_CORRECTED_COMPASS: put3f(p, in->mag_gauss); break;
        case HT_YOST_CMD_TARED_QUAT:
            for (int j = 0; j < 4; j++)
                ht_yost_put_f32(p + 4 * j, in->quat_xyzw[j]);
            break;
        case HT_YOST_CMD_CONFIDENCE: ht_yost_put_f32(p, in->confidence); break;
        default: break;
        }
        k += (size_t)ht_yost_slot_data_len(c);
    }
    return k;
}

const char *ht_yost_reject_name(int r)
{
    static const char *const names[HT_YOST_REJ_N] = {"none", "decode", "non-finite", "range", "below resolution", "quaternion norm",
                                                     "confidence", "jump", "time order", "time ahead",
                                                     "failure status"};
    return r >= 0 && r < HT_YOST_REJ_N ? names[r] : "?";
}

int ht_yost_reject_misframed(int r)
{
    switch (r) {
    case HT_YOST_REJ_DECODE:
    case HT_YOST_REJ_NONFINITE:
    case HT_YOST_REJ_RANGE:
    case HT_YOST_REJ_TINY:
    case HT_YOST_REJ_QUAT: return 1;
    default: return 0;
    }
}

static int all_finite(const float *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int within(const float *v, int n, double max)
{
    for (int i = 0; i < n; i++)
        if (!(fabs((double)v[i]) <= max))
            return 0;
    return 1;
}

static int tiny(const float v[3])
{
    for (int i = 0; i < 3; i++)
        if (v[i] != 0.0f && fabs((double)v[i]) < HT_YOST_TINY)
            return 1;
    return 0;
}

int ht_yost_data_check(const struct ht_yost_data *d)
{
    if ((d->has_gyro && !all_finite(d->gyro_rad_s, 3)) || (d->has_accel && !all_finite(d->accel_g, 3)) ||
        (d->has_mag && !all_finite(d->mag_gauss, 3)) || (d->has_quat && !all_finite(d->quat_xyzw, 4)) ||
        (d->has_confidence && !isfinite(d->confidence)))
        return HT_YOST_REJ_NONFINITE;
    if ((d->has_gyro && !within(d->gyro_rad_s, 3, HT_YOST_GYRO_MAX_RAD_S)) ||
        (d->has_accel && !within(d->accel_g, 3, HT_YOST_ACCEL_MAX_G)) ||
        (d->has_mag && !within(d->mag_gauss, 3, HT_YOST_COMPASS_MAX_GAUSS)))
        return HT_YOST_REJ_RANGE;
    if ((d->has_gyro && tiny(d->gyro_rad_s)) || (d->has_accel && tiny(d->accel_g)) ||
        (d->has_mag && tiny(d->mag_gauss)))
        return HT_YOST_REJ_TINY;
    if (d->has_quat) {
        double s = 0;
        for (int i = 0; i < 4; i++)
            s += (double)d->quat_xyzw[i] * d->quat_xyzw[i];
        if (!(fabs(sqrt(s) - 1.0) <= HT_YOST_QUAT_NORM_TOL))
            return HT_YOST_REJ_QUAT;
    }
    if (d->has_confidence && !(d->confidence >= 0.0f && d->confidence <= 1.0f))
        return HT_YOST_REJ_CONFIDENCE;
    return HT_YOST_REJ_NONE;
}

int ht_yost_data_plausible(const struct ht_yost_data *d)
{
    return ht_yost_data_check(d) == HT_YOST_REJ_NONE;
}

void ht_yost_check_init(struct ht_yost_check *c, double rate_hz)
{
    c->interval_us = rate_hz > 0 ? (int64_t)(1e6 / rate_hz) : 0;
    /* at 1 Hz a fixed 1 s equals the interval: any jitter upwards was a time-order fault */
    int64_t gap = 2 * c->interval_us + HT_YOST_TIME_AHEAD_SLACK_US;
    c->max_gap_us = gap > HT_YOST_TIME_MAX_GAP_US ? gap : HT_YOST_TIME_MAX_GAP_US;
    if (c->have_acand) { /* a held sample of the old stream: never confirmed */
        c->rejected[HT_YOST_REJ_TIME_AHEAD]++;
        c->held_rejected++;
    }
    c->have_prev = c->have_cand = c->have_jcand = c->have_acand = c->have_anchor = 0;
}

int ht_yost_check_end(struct ht_yost_check *c)
{
    if (c->have_acand) {
        c->rejected[HT_YOST_REJ_TIME_AHEAD]++;
        c->held_rejected++;
        c->have_acand = 0;
    }
    int n = c->held_rejected;
    c->held_rejected = 0;
    c->held_release = 0;
    return n;
}

int ht_yost_check_take_held(struct ht_yost_check *c, struct ht_yost_data *d, int64_t *dev_us, int *n_rejected)
{
    int r = c->held_release;
    if (r) {
        *d = c->released;
        *dev_us = c->released_dev_us;
    }
    *n_rejected = c->held_rejected;
    c->held_release = c->held_rejected = 0;
    return r;
}

static double norm3(const float v[3])
{
    return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
}

/* JUMP against the previous accepted sample, dt_s of device time later */
static int jumped(const struct ht_yost_data *p, const struct ht_yost_data *d, double dt_s)
{
    if (p->has_gyro && d->has_gyro)
        for (int i = 0; i < 3; i++)
            if (fabs((double)d->gyro_rad_s[i] - p->gyro_rad_s[i]) > HT_YOST_GYRO_MAX_RAD_S2 * dt_s)
                return 1;
    double mag_step = HT_YOST_MAG_MAX_STEP_UT * fmax(1.0, dt_s / 0.01); /* per 10 ms */
    if (p->has_mag && d->has_mag && fabs(norm3(d->mag_gauss) - norm3(p->mag_gauss)) * 100.0 > mag_step)
        return 1;
    return 0;
}

int ht_yost_check_sample(struct ht_yost_check *c, const struct ht_yost_data *d, int64_t dev_us, int64_t host_us)
{
    /* a sample held as ahead by the previous call is decided by this one: confirmed below, or rejected */
    int held = c->have_acand;
    c->held_release = 0;
    int confirmed = 0;
    int r = ht_yost_data_check(d);
    const int64_t max_gap = c->max_gap_us > 0 ? c->max_gap_us : HT_YOST_TIME_MAX_GAP_US; /* (never initialised: 1 s) */
    if (r == HT_YOST_REJ_NONE && c->have_prev) {
        int64_t dt = dev_us - c->prev_dev_us;
        if (!(dt > 0 && dt <= max_gap)) {
            /* a jump of more than the largest gap (1 s; more at low rates) either way (a clock reset, a
             * glitch) is accepted when the next packet follows it; a smaller step back never is: the
             * previous sample's time stamp was too late (a flip within the slack), and the stream is
             * published again once it has passed it, so that published times always increase */
            int64_t dc = dev_us - c->cand_dev_us;
            if (dt > -max_gap && dt <= 0) {
                c->have_cand = 0;
                r = HT_YOST_REJ_TIME_ORDER;
            } else if (c->have_cand && dc > 0 && dc <= max_gap) {
                c->have_anchor = 0; /* the jump was real (the sensor clock was reset): start afresh */
                dt = dc;
            } else {
                c->cand_dev_us = dev_us;
                c->have_cand = 1;
                r = HT_YOST_REJ_TIME_ORDER;
            }
        }
        int64_t off = host_us - dev_us;
        if (r == HT_YOST_REJ_NONE && c->have_anchor && off < c->anchor_us - HT_YOST_TIME_AHEAD_SLACK_US) {
            /* faster than any delivery so far by more than the slack: a corrupted time stamp, or the
             * minimum was not reached yet (every sample so far late); the latter repeats in the next
             * sample, which confirms it: never locked out */
            /* confirmed: the same offset, and the held time stamp at least an interval (less half the slack)
             * before this one (a stamp flipped upwards by less than an interval is within the slack: at low
             * rates it must not pass as confirmed) */
            if (held && llabs(off - c->acand_off_us) <= HT_YOST_TIME_AHEAD_SLACK_US &&
                dev_us - c->acand_dev_us >= c->interval_us - HT_YOST_TIME_AHEAD_SLACK_US / 2 &&
                dev_us > c->acand_dev_us) {
                c->anchor_us = off;
                confirmed = 1;
            } else {
                if (held) { /* the one held before is not confirmed by this one: rejected */
                    c->rejected[HT_YOST_REJ_TIME_AHEAD]++;
                    c->held_rejected++;
                }
                c->acand = *d;
                c->acand_dev_us = dev_us;
                c->acand_off_us = off;
                c->have_acand = 1;
                return HT_YOST_HELD; /* decided by the next sample; not counted yet */
            }
        }
        if (r == HT_YOST_REJ_NONE && jumped(&c->prev, d, (double)(dt > c->interval_us ? dt : c->interval_us) * 1e-6)) {
            /* a real step larger than the limits (or a stale reference) is accepted when the next
             * sample confirms it, as for the time stamp: never locked out */
            int64_t dj = dev_us - c->jcand_dev_us;
            if (!(c->have_jcand && dj > 0 &&
                  !jumped(&c->jcand, d, (double)(dj > c->interval_us ? dj : c->interval_us) * 1e-6))) {
                c->jcand = *d;
                c->jcand_dev_us = dev_us;
                c->have_jcand = 1;
                r = HT_YOST_REJ_JUMP;
            }
        }
    }
    /* the held sample: published before this one when this one confirmed it, this one accepted, and it
     * follows the last accepted sample without a jump; else rejected now */
    if (held) {
        int ok = confirmed && r == HT_YOST_REJ_NONE && c->acand_dev_us > c->prev_dev_us &&
                 !jumped(&c->prev, &c->acand,
                         (double)(c->acand_dev_us - c->prev_dev_us > c->interval_us ? c->acand_dev_us - c->prev_dev_us
                                                                                    : c->interval_us) * 1e-6);
        if (ok) {
            c->released = c->acand;
            c->released_dev_us = c->acand_dev_us;
            c->held_release = 1;
        } else {
            c->rejected[HT_YOST_REJ_TIME_AHEAD]++;
            c->held_rejected++;
        }
        c->have_acand = 0;
    }
    if (r != HT_YOST_REJ_NONE) {
        c->rejected[r]++;
        return r;
    }
    c->have_prev = 1;
    c->have_cand = c->have_jcand = c->have_acand = 0;
    c->prev = *d;
    c->prev_dev_us = dev_us;
    if (!c->have_anchor || host_us - dev_us < c->anchor_us) {
        c->anchor_us = host_us - dev_us;
        c->have_anchor = 1;
    }
    return HT_YOST_REJ_NONE;
}

int ht_yost_check_repeat(struct ht_yost_check *c, const struct ht_yost_data *d, int64_t dev_us)
{
    /* decoded samples are zeroed before they are filled (ht_yost_decode_slots): the whole struct compares */
    if (c->have_acand && dev_us == c->acand_dev_us && memcmp(&c->acand, d, sizeof *d) == 0) {
        c->repeated++; /* a repeat of the sample held as ahead of time (ht_yost_check_take_held) */
        return 1;
    }
    if (!c->have_prev || dev_us != c->prev_dev_us || memcmp(&c->prev, d, sizeof *d) != 0)
        return 0;
    c->repeated++;
    return 1;
}

/* which natural axis each data axis is, per order code (protocol notes 5.2) */
static const uint8_t k_axis_order[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {2, 0, 1}, {1, 2, 0}, {2, 1, 0}};
static const int k_axis_order_det[6] = {1, -1, -1, 1, 1, -1};

int ht_yost_axis_valid(uint8_t axis)
{
    return (axis & 0xC0) == 0 && (axis & 0x07) <= 5;
}

/* order, signs and det(A) of a valid byte */
static void axis_parts(uint8_t axis, const uint8_t **order, int sign[3], int *det)
{
    *order = k_axis_order[axis & 0x07];
    sign[0] = axis & 0x20 ? -1 : 1;
    sign[1] = axis & 0x10 ? -1 : 1;
    sign[2] = axis & 0x08 ? -1 : 1;
    *det = k_axis_order_det[axis & 0x07] * sign[0] * sign[1] * sign[2];
}

ht_yost_err ht_yost_axis_matrix(uint8_t axis, int a[3][3])
{
    if (!a || !ht_yost_axis_valid(axis))
        return HT_YOST_ERR_ARG;
    const uint8_t *order;
    int sign[3], det;
    axis_parts(axis, &order, sign, &det);
    memset(a, 0, 9 * sizeof a[0][0]);
    for (int i = 0; i < 3; i++)
        a[i][order[i]] = sign[i];
    return HT_YOST_OK;
}

/* v (3 floats) data <-> natural; s: extra sign (det(A) for pseudo-vectors) */
static void remap3(float v[3], const uint8_t *order, const int sign[3], int s, int to_natural)
{
    float in[3] = {v[0], v[1], v[2]};
    for (int i = 0; i < 3; i++) {
        if (to_natural)
            v[order[i]] = sign[i] * s < 0 ? -in[i] : in[i];
        else
            v[i] = sign[i] * s < 0 ? -in[order[i]] : in[order[i]];
    }
}

static ht_yost_err axes_convert(uint8_t axis, struct ht_yost_data *d, int to_natural)
{
    if (!d || !ht_yost_axis_valid(axis))
        return HT_YOST_ERR_ARG;
    const uint8_t *order;
    int sign[3], det;
    axis_parts(axis, &order, sign, &det);
    remap3(d->accel_g, order, sign, 1, to_natural);
    remap3(d->mag_gauss, order, sign, 1, to_natural);
    remap3(d->gyro_rad_s, order, sign, det, to_natural);
    remap3(d->quat_xyzw, order, sign, det, to_natural); /* x, y, z; w (index 3) untouched */
    return HT_YOST_OK;
}

ht_yost_err ht_yost_axes_to_natural(uint8_t axis, struct ht_yost_data *d)
{
    return axes_convert(axis, d, 1);
}

ht_yost_err ht_yost_axes_from_natural(uint8_t axis, struct ht_yost_data *d)
{
    return axes_convert(axis, d, 0);
}

ht_yost_err ht_yost_to_si_rh_axes(uint8_t axis, const struct ht_yost_data *d, double g[3], double a[3], double m[3],
                                  double q[4])
{
    if (!d)
        return HT_YOST_ERR_ARG;
    struct ht_yost_data n = *d;
    ht_yost_err e = ht_yost_axes_to_natural(axis, &n);
    if (e != HT_YOST_OK)
        return e;
    ht_yost_to_si_rh(&n, g, a, m, q);
    return HT_YOST_OK;
}

void ht_yost_to_si_rh(const struct ht_yost_data *d, double g[3], double a[3], double m[3], double q[4])
{
    const double G = 9.80665;
    g[0] = -(double)d->gyro_rad_s[0];
    g[1] = -(double)d->gyro_rad_s[1];
    g[2] = (double)d->gyro_rad_s[2];
    a[0] = d->accel_g[0] * G;
    a[1] = d->accel_g[1] * G;
    a[2] = -(double)d->accel_g[2] * G;
    m[0] = d->mag_gauss[0] * 100.0;
    m[1] = d->mag_gauss[1] * 100.0;
    m[2] = -(double)d->mag_gauss[2] * 100.0;
    q[0] = d->quat_xyzw[3];
    q[1] = -(double)d->quat_xyzw[0];
    q[2] = -(double)d->quat_xyzw[1];
    q[3] = d->quat_xyzw[2];
}

int64_t ht_yost_unwrap_push(struct ht_yost_unwrap *u, uint32_t ts)
{
    if (u->have && ts < u->last && u->last - ts > 0x80000000u)
        u->high += (int64_t)1 << 32; /* wrapped forwards */
    u->have = 1;
    u->last = ts;
    return u->high + ts;
}

ht_yost_err ht_yost_framer_init(struct ht_yost_framer *f, uint32_t bits, int expect_stream_len)
{
    const uint32_t need = HT_YOST_HDR_SUCCESS | HT_YOST_HDR_ECHO | HT_YOST_HDR_CHECKSUM | HT_YOST_HDR_LENGTH;
    if (!f || (bits & need) != need || (bits & ~0x7Fu))
        return HT_YOST_ERR_ARG;
    memset(f, 0, sizeof *f);
    f->bits = bits;
    f->hdr = ht_yost_header_size(bits);
    f->expect_stream_len = expect_stream_len;
    f->max_len = -1;
    f->in_sync = 1;
    return HT_YOST_OK;
}

void ht_yost_framer_reset(struct ht_yost_framer *f)
{
    f->n = 0;
    f->consumed = 0;
    f->in_sync = 1;
}

static void drop(struct ht_yost_framer *f, size_t k)
{
    memmove(f->buf, f->buf + k, f->n - k);
    f->n -= k;
}

size_t ht_yost_framer_feed(struct ht_yost_framer *f, const uint8_t *p, size_t n)
{
    if (f->consumed) {
        drop(f, f->consumed);
        f->consumed = 0;
    }
    size_t room = sizeof f->buf - f->n;
    size_t k = n < room ? n : room;
    memcpy(f->buf + f->n, p, k);
    f->n += k;
    return k;
}

/* Skip one byte: counts it, and counts a resync when sync was lost. */
static void slide(struct ht_yost_framer *f)
{
    if (f->in_sync) {
        f->resyncs++;
        f->in_sync = 0;
    }
    f->bytes_dropped++;
    drop(f, 1);
}

void ht_yost_framer_reject(struct ht_yost_framer *f)
{
    if (!f->consumed)
        return;
    f->consumed = 0;
    f->frames--;
    f->in_sync = 1; /* the slide counts a resync */
    slide(f);
}

int ht_yost_framer_next(struct ht_yost_framer *f, struct ht_yost_frame *out)
{
    if (f->consumed) {
        drop(f, f->consumed);
        f->consumed = 0;
    }
    while (f->n >= f->hdr) {
        struct ht_yost_header h;
        ht_yost_header_decode(f->bits, f->buf, f->n, &h);
        /* cheap structural check first: the stream length. Any status byte and any length are
         * framed as Yost's API reads them (non-zero = failure, then the length given) */
        int stream_pkt = h.echo == 0xFF && f->expect_stream_len >= 0;
        if (stream_pkt && h.length != f->expect_stream_len) {
            f->length_errors++;
            slide(f);
            continue;
        }
        /* a reply longer than the longest expected (ht_yost_framer_init: the modes) */
        if (!stream_pkt && f->max_len >= 0 && h.length > f->max_len) {
            f->length_errors++;
            slide(f);
            continue;
        }
        /* while streaming, only streamed packets (echo 0xFF) and the bare
         * start/stop replies are expected: anything else is garbage */
        if (!stream_pkt && f->expect_stream_len >= 0 && f->max_len < 0 &&
            !(h.length == 0 && (h.echo == HT_YOST_CMD_START_STREAM || h.echo == HT_YOST_CMD_STOP_STREAM))) {
            slide(f);
            continue;
        }
        if (f->n < f->hdr + h.length)
            return 0; /* need more */
        const uint8_t *data = f->buf + f->hdr;
        if (ht_yost_checksum(data, h.length) != h.checksum) {
            f->checksum_errors++;
            slide(f);
            continue;
        }
        out->h = h;
        out->data = data;
        out->len = h.length;
        f->consumed = f->hdr + h.length;
        f->frames++;
        f->in_sync = 1;
        return 1;
    }
    return 0;
}
