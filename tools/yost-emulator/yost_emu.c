#include "yost_emu.h"

#include <math.h>
#include <string.h>

/* ---- quaternion and matrix helpers (x, y, z, w; R maps sensor -> global, row-major) ---- */

static void qmul(const float a[4], const float b[4], float out[4])
{
    float r[4];
    r[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    r[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    r[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
    r[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    memcpy(out, r, sizeof r);
}

static void qconj(const float q[4], float out[4])
{
    out[0] = -q[0];
    out[1] = -q[1];
    out[2] = -q[2];
    out[3] = q[3];
}

static int is_identity(const float q[4])
{
    return q[0] == 0.0f && q[1] == 0.0f && q[2] == 0.0f && q[3] == 1.0f;
}

static int qnormalize(float q[4])
{
    double n = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2] + (double)q[3] * q[3]);
    if (!(n > 1e-6) || !isfinite(n))
        return -1;
    for (int i = 0; i < 4; i++)
        q[i] = (float)(q[i] / n);
    return 0;
}

static void qmat(const float q[4], double R[3][3])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    R[0][0] = 1 - 2 * (y * y + z * z);
    R[0][1] = 2 * (x * y - w * z);
    R[0][2] = 2 * (x * z + w * y);
    R[1][0] = 2 * (x * y + w * z);
    R[1][1] = 1 - 2 * (x * x + z * z);
    R[1][2] = 2 * (y * z - w * x);
    R[2][0] = 2 * (x * z - w * y);
    R[2][1] = 2 * (y * z + w * x);
    R[2][2] = 1 - 2 * (x * x + y * y);
}

/* rotation matrix -> quaternion (Shepperd); -1 if R is not a rotation */
static int matq(const float m[9], float q[4])
{
    double R[3][3], t;
    for (int i = 0; i < 9; i++)
        R[i / 3][i % 3] = m[i];
    double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                 R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
    if (!(fabs(det - 1.0) < 0.05))
        return -1;
    double tr = R[0][0] + R[1][1] + R[2][2];
    double x, y, z, w;
    if (tr > 0) {
        t = sqrt(tr + 1.0) * 2;
        w = 0.25 * t, x = (R[2][1] - R[1][2]) / t, y = (R[0][2] - R[2][0]) / t, z = (R[1][0] - R[0][1]) / t;
    } else if (R[0][0] > R[1][1] && R[0][0] > R[2][2]) {
        t = sqrt(1.0 + R[0][0] - R[1][1] - R[2][2]) * 2;
        w = (R[2][1] - R[1][2]) / t, x = 0.25 * t, y = (R[0][1] + R[1][0]) / t, z = (R[0][2] + R[2][0]) / t;
    } else if (R[1][1] > R[2][2]) {
        t = sqrt(1.0 + R[1][1] - R[0][0] - R[2][2]) * 2;
        w = (R[0][2] - R[2][0]) / t, x = (R[0][1] + R[1][0]) / t, y = 0.25 * t, z = (R[1][2] + R[2][1]) / t;
    } else {
        t = sqrt(1.0 + R[2][2] - R[0][0] - R[1][1]) * 2;
        w = (R[1][0] - R[0][1]) / t, x = (R[0][2] + R[2][0]) / t, y = (R[1][2] + R[2][1]) / t, z = 0.25 * t;
    }
    q[0] = (float)x, q[1] = (float)y, q[2] = (float)z, q[3] = (float)w;
    return qnormalize(q);
}

static void mulv(double R[3][3], const float v[3], int transpose, double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = transpose ? R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2]
                           : R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

/* 3x3 inverse (row-major); -1 if singular */
static int inv3(const float m[9], double out[9])
{
    double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7], i = m[8];
    double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    double det = a * A + b * B + c * C;
    if (!(fabs(det) > 1e-12) || !isfinite(det))
        return -1;
    double r[9] = {A, -(b * i - c * h), b * f - c * e, B, a * i - c * g, -(a * f - c * d), C, -(a * h - b * g),
                   a * e - b * d};
    for (int k = 0; k < 9; k++)
        out[k] = r[k] / det;
    return 0;
}

static void put_f(uint8_t *p, const double *v, int n)
{
    for (int i = 0; i < n; i++)
        ht_yost_put_f32(p + 4 * i, (float)v[i]);
}

static void put_ff(uint8_t *p, const float *v, int n)
{
    for (int i = 0; i < n; i++)
        ht_yost_put_f32(p + 4 * i, v[i]);
}

static void get_ff(const uint8_t *p, float *v, int n)
{
    for (int i = 0; i < n; i++)
        v[i] = ht_yost_be_f32(p + 4 * i);
}

static int all_finite(const float *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* ---- settings ---- */

static void identity_q(float q[4])
{
    q[0] = q[1] = q[2] = 0.0f;
    q[3] = 1.0f;
}

static void defaults(struct ht_yost_emu *e)
{
    struct ht_yost_emu_settings *s = &e->set;
    memset(s, 0, sizeof *s);
    e->header_bits = 0;
    memset(e->slots.cmd, 0xFF, 8);
    e->slots.cmd[0] = 0x00; /* factory default slot 0: tared quaternion */
    e->interval_us = 10000;
    e->duration_us = 0xFFFFFFFFu;
    e->delay_us = 0;
    e->axis = 0;
    /* the manual's factory settings (../shared/docs/yost-3space-protocol.md sec. 3) */
    s->euler_order = 5; /* YXZ */
    s->ref_mode = 1;
    s->oversample = 1;
    s->gyro_on = s->accel_on = s->compass_on = 1;
    s->accel_range = 0;   /* +-2 g */
    s->filter_mode = 1;   /* Kalman */
    s->gyro_range = 2;    /* +-2000 deg/s */
    s->compass_range = 1; /* +-1.3 G */
    s->cal_mode = 1;      /* scale-bias */
    s->uart_baud = 115200;
    s->led_rgb[2] = 1.0f;
    s->accel_trust[0] = s->accel_trust[1] = 1.0f;
    s->compass_trust[0] = s->compass_trust[1] = 1.0f;
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++)
            s->cal[k][4 * i] = 1.0f; /* identity matrix (0, 4, 8), bias 0 */
    memcpy(s->accel_ref, e->up_w, sizeof s->accel_ref);
    memcpy(s->compass_ref, e->north_w, sizeof s->compass_ref);
    identity_q(s->tare_xyzw);
    identity_q(s->offset_xyzw);
    identity_q(s->base_offset_xyzw);
}

static void commit(struct ht_yost_emu *e)
{
    e->committed.header_bits = e->header_bits;
    e->committed.slots = e->slots;
    e->committed.interval_us = e->interval_us;
    e->committed.duration_us = e->duration_us;
    e->committed.delay_us = e->delay_us;
    e->committed.axis = e->axis;
    e->committed.set = e->set;
}

static void restore(struct ht_yost_emu *e)
{
    e->header_bits = e->committed.header_bits;
    e->slots = e->committed.slots;
    e->interval_us = e->committed.interval_us;
    e->duration_us = e->committed.duration_us;
    e->delay_us = e->committed.delay_us;
    e->axis = e->committed.axis;
    e->set = e->committed.set;
}

void ht_yost_emu_init(struct ht_yost_emu *e, uint32_t serial)
{
    memset(e, 0, sizeof *e);
    e->serial = serial;
    memcpy(e->firmware, "25Apr2016A00", 12);
    /* the real layout: "TSS-", the unit type in characters 4-23 (space padded; Yost's API strips it and
     * wants USB, USB-HH, MUSB, ...), an 8-character revision at 24-31 */
    memset(e->hardware, ' ', sizeof e->hardware);
    memcpy(e->hardware, "TSS-USB", 7);
    memcpy(e->hardware + 24, "emulator", 8);
    e->filter_period_us = 1000;
    e->up_w[2] = -1.0f; /* the simulator's world in natural axes: X east, Y north, Z down */
    e->north_w[1] = 1.0f;
    defaults(e);
    commit(e);
    identity_q(e->cur.d.quat_xyzw);
    e->cur.d.accel_g[2] = 1.0f;
    e->cur.d.mag_gauss[1] = 0.25f;
    e->cur.temp_c = 25.0f;
}

void ht_yost_emu_set_sample(struct ht_yost_emu *e, const struct ht_yost_emu_sample *s)
{
    e->cur = *s;
}

uint32_t ht_yost_emu_stamp(const struct ht_yost_emu *e, uint64_t t_us)
{
    return (uint32_t)t_us + (uint32_t)e->clock_adjust_us;
}

/* ---- the data model ---- */

/* the orientation the sensor reports: untared q, then the offset (body side), then the tare */
static void orient(const struct ht_yost_emu *e, const float q_untared[4], int tared, float out[4])
{
    float q[4];
    memcpy(q, q_untared, sizeof q);
    if (!is_identity(e->set.offset_xyzw)) {
        float c[4];
        qconj(e->set.offset_xyzw, c);
        qmul(q, c, q);
    }
    if (tared && !is_identity(e->set.tare_xyzw)) {
        float c[4];
        qconj(e->set.tare_xyzw, c);
        qmul(c, q, q);
    }
    memcpy(out, q, sizeof q);
}

/* Euler angles (pitch about X, yaw about Y, roll about Z) of R = R_i(a) R_j(b) R_k(c) for the
 * decomposition order of 0x10: 0 XYZ, 1 YZX, 2 ZXY, 3 ZYX, 4 XZY, 5 YXZ */
static void euler(double R[3][3], int order, double out[3])
{
    static const int ax[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}, {0, 2, 1}, {1, 0, 2}};
    int i = ax[order][0], j = ax[order][1], k = ax[order][2];
    double s = order <= 2 ? 1.0 : -1.0; /* cyclic orders: +1 */
    double sb = s * R[i][k];
    sb = sb > 1 ? 1 : sb < -1 ? -1 : sb;
    out[i] = atan2(-s * R[j][k], R[k][k]);
    out[j] = asin(sb);
    out[k] = atan2(-s * R[i][j], R[i][i]);
}

static const double k_gyro_counts[3] = {131.0, 65.5, 16.4};                                 /* per deg/s */
static const double k_accel_counts[3] = {16384.0, 8192.0, 4096.0};                          /* per g */
static const double k_compass_counts[8] = {1370.0, 1100.0, 855.0, 670.0, 450.0, 400.0, 330.0, 230.0}; /* per G */

/* raw counts of a corrected vector: corrected = M (raw / k - bias)  =>  raw = k (M^-1 corrected + bias) */
static void raw_of(const float cal[12], double k, const float v[3], double out[3])
{
    double inv[9];
    if (inv3(cal, inv) != 0) { /* refused when set; the factory identity otherwise */
        for (int i = 0; i < 3; i++)
            out[i] = k * v[i];
        return;
    }
    for (int i = 0; i < 3; i++)
        out[i] = k * (inv[3 * i] * v[0] + inv[3 * i + 1] * v[1] + inv[3 * i + 2] * v[2] + cal[9 + i]);
}

static void unit(const float v[3], double out[3])
{
    double n = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    for (int i = 0; i < 3; i++)
        out[i] = n > 0 ? v[i] / n : 0.0;
}

/* The model's sample (natural axes) in the sensor's axis directions (0x8F / 0x74): what it reports */
static struct ht_yost_data in_axes(const struct ht_yost_emu *e, const struct ht_yost_data *natural)
{
    struct ht_yost_data d = *natural;
    ht_yost_axes_from_natural(e->axis, &d);
    return d;
}

int ht_yost_emu_data(struct ht_yost_emu *e, uint8_t cmd, const struct ht_yost_emu_sample *smp, uint8_t *out)
{
    const struct ht_yost_data dd = in_axes(e, &smp->d);
    const struct ht_yost_data *d = &dd;
    const struct ht_yost_emu_settings *s = &e->set;
    float q[4];
    double R[3][3], v[12];
    static const float fwd[3] = {0, 0, 1}, down[3] = {0, -1, 0};
    switch (cmd) {
    case 0x00: case 0x06: /* quaternion */
        orient(e, d->quat_xyzw, cmd == 0x00, q);
        put_ff(out, q, 4);
        return 16;
    case 0x01: case 0x07: /* Euler */
        orient(e, d->quat_xyzw, cmd == 0x01, q);
        qmat(q, R);
        euler(R, s->euler_order, v);
        put_f(out, v, 3);
        return 12;
    case 0x02: case 0x08: /* rotation matrix, row-major */
        orient(e, d->quat_xyzw, cmd == 0x02, q);
        qmat(q, R);
        put_f(out, &R[0][0], 9);
        return 36;
    case 0x03: case 0x09: { /* axis, angle (rad, 0..pi) */
        orient(e, d->quat_xyzw, cmd == 0x03, q);
        double sgn = q[3] < 0 ? -1.0 : 1.0;
        double vn = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]);
        double w = fabs((double)q[3]);
        v[3] = 2.0 * atan2(vn, w);
        for (int i = 0; i < 3; i++)
            v[i] = vn > 1e-12 ? sgn * q[i] / vn : (i == 0 ? 1.0 : 0.0);
        put_f(out, v, 4);
        return 16;
    }
    case 0x04: case 0x0A: /* the sensor's forward (+Z) and down (-Y) axes in the global frame */
        orient(e, d->quat_xyzw, cmd == 0x04, q);
        qmat(q, R);
        mulv(R, fwd, 0, v);
        mulv(R, down, 0, v + 3);
        put_f(out, v, 6);
        return 24;
    case 0x0B: case 0x0C: { /* the global forward/north and down/gravity in the sensor frame */
        orient(e, d->quat_xyzw, cmd == 0x0B, q);
        qmat(q, R);
        float g[3] = {-e->up_w[0], -e->up_w[1], -e->up_w[2]};
        mulv(R, cmd == 0x0B ? fwd : e->north_w, 1, v);
        mulv(R, cmd == 0x0B ? down : g, 1, v + 3);
        put_f(out, v, 6);
        return 24;
    }
    case 0x05: { /* the tared orientation's change since the previous 0x05: conj(prev) * now */
        float now[4], c[4];
        orient(e, d->quat_xyzw, 1, now);
        if (e->have_diff_prev) {
            qconj(e->diff_prev, c);
            qmul(c, now, q);
        } else {
            identity_q(q);
        }
        memcpy(e->diff_prev, now, sizeof now);
        e->have_diff_prev = 1;
        put_ff(out, q, 4);
        return 16;
    }
    case 0x20: /* normalized: gyro rad/s, accel and compass unit vectors */
        put_ff(out, d->gyro_rad_s, 3);
        unit(d->accel_g, v);
        unit(d->mag_gauss, v + 3);
        put_f(out + 12, v, 6);
        return 36;
    case 0x21: case 0x26: put_ff(out, d->gyro_rad_s, 3); return 12;
    case 0x22: unit(d->accel_g, v); put_f(out, v, 3); return 12;
    case 0x23: unit(d->mag_gauss, v); put_f(out, v, 3); return 12;
    case 0x25:
        put_ff(out, d->gyro_rad_s, 3);
        put_ff(out + 12, d->accel_g, 3);
        put_ff(out + 24, d->mag_gauss, 3);
        return 36;
    case 0x27: put_ff(out, d->accel_g, 3); return 12;
    case 0x28: put_ff(out, d->mag_gauss, 3); return 12;
    case 0x29: /* linear acceleration, global frame, g: R(untared) accel - up */
        qmat(d->quat_xyzw, R);
        mulv(R, d->accel_g, 0, v);
        for (int i = 0; i < 3; i++)
            v[i] -= e->up_w[i];
        put_f(out, v, 3);
        return 12;
    case 0x2B: ht_yost_put_f32(out, smp->temp_c); return 4;
    case 0x2C: ht_yost_put_f32(out, (float)(smp->temp_c * 1.8 + 32.0)); return 4;
    case 0x2D: ht_yost_put_f32(out, d->confidence); return 4;
    case 0x40: case 0x41: case 0x42: case 0x43: { /* raw counts (as floats) of the current ranges */
        double kg = k_gyro_counts[s->gyro_range < 3 ? s->gyro_range : 2] * 180.0 / 3.14159265358979323846;
        double ka = k_accel_counts[s->accel_range < 3 ? s->accel_range : 0];
        double kc = k_compass_counts[s->compass_range < 8 ? s->compass_range : 1];
        raw_of(s->cal[2], kg, d->gyro_rad_s, v);
        raw_of(s->cal[1], ka, d->accel_g, v + 3);
        raw_of(s->cal[0], kc, d->mag_gauss, v + 6);
        if (cmd == 0x40) {
            put_f(out, v, 9);
            return 36;
        }
        put_f(out, v + 3 * (cmd - 0x41), 3);
        return 12;
    }
    case 0xFA: out[0] = 0; return 1; /* no button pressed */
    default: return -1;
    }
}

/* ---- commands ---- */

static size_t reply(struct ht_yost_emu *e, int with_header, uint8_t echo, int ok, const uint8_t *data, size_t n,
                    uint32_t ts, uint8_t *out, size_t cap)
{
    size_t k = 0;
    if (!ok)
        n = 0;
    if (with_header) {
        struct ht_yost_header h = {0};
        h.bits = e->header_bits;
        h.status = ok ? 0 : 1;
        h.timestamp_us = ts;
        h.echo = echo;
        h.checksum = ht_yost_checksum(data, n);
        h.lid = 0xFE;
        h.serial = e->serial;
        h.length = (uint8_t)n;
        k = ht_yost_header_encode(&h, out, cap);
        if (!k && ht_yost_header_size(e->header_bits))
            return 0;
    }
    if (n && k + n <= cap) {
        memcpy(out + k, data, n);
        k += n;
    }
    return k;
}

static int slots_ok(const struct ht_yost_slots *s)
{
    int n = 0;
    for (int i = 0; i < 8; i++) {
        if (s->cmd[i] == 0xFF)
            continue;
        const struct ht_yost_cmd_info *c = ht_yost_cmd_info(s->cmd[i]);
        if (!c || !(c->units & HT_YOST_STREAMABLE) || !(c->units & HT_YOST_ON_USB))
            return 0; /* e.g. the battery slots 0xC9-0xCB: a USB unit has none */
        n += c->reply_len;
    }
    return n <= 256;
}

/* a u8 setting with values 0..max */
static int set_u8(uint8_t *dst, const uint8_t *p, unsigned max)
{
    if (p[0] > max)
        return 0;
    *dst = p[0];
    return 1;
}

static int set_cal(float cal[12], const uint8_t *p)
{
    float c[12];
    double inv[9];
    get_ff(p, c, 12);
    if (!all_finite(c, 12) || inv3(c, inv) != 0)
        return 0;
    memcpy(cal, c, sizeof c);
    return 1;
}

/* Execute one command (its parameters at p, as many as the table says). Returns reply bytes. */
static size_t execute(struct ht_yost_emu *e, int hdr, uint8_t cmd, const uint8_t *p, uint64_t now, uint8_t *out,
                      size_t cap)
{
    struct ht_yost_emu_settings *s = &e->set;
    const struct ht_yost_cmd_info *info = ht_yost_cmd_info(cmd);
    uint8_t d[256];
    int n = 0, ok = 1;
    e->n_commands++;
    uint32_t ts = ht_yost_emu_stamp(e, e->cur.t_us); /* "the most recent sample's time" */
    if (!info || !(info->units & HT_YOST_ON_USB)) {
        e->n_unsupported++; /* a wireless-only (battery, radio) or dongle command, or none at all */
        return reply(e, hdr, cmd, 0, d, 0, ts, out, cap);
    }
    if (info->units & HT_YOST_STREAMABLE) {
        n = ht_yost_emu_data(e, cmd, &e->cur, d);
        e->cur_used = 1;
        return reply(e, hdr, cmd, n >= 0, d, n < 0 ? 0 : (size_t)n, ts, out, cap);
    }
    switch (cmd) {
    /* identity */
    case HT_YOST_CMD_SERIAL: ht_yost_put_u32(d, e->serial); n = 4; break;
    case HT_YOST_CMD_FIRMWARE: memcpy(d, e->firmware, 12); n = 12; break;
    case HT_YOST_CMD_HARDWARE: memcpy(d, e->hardware, 32); n = 32; break;
    /* header, slots, timing, streaming */
    case HT_YOST_CMD_SET_HEADER: e->header_bits = ht_yost_be_u32(p) & 0x7F; break;
    case HT_YOST_CMD_GET_HEADER: ht_yost_put_u32(d, e->header_bits ^ e->get_header_xor); n = 4; break;
    case HT_YOST_CMD_SET_SLOTS: {
        struct ht_yost_slots sl;
        memcpy(sl.cmd, p, 8);
        if (slots_ok(&sl)) {
            e->slots = sl;
        } else {
            memset(e->slots.cmd, 0xFF, 8); /* as the manual says: invalid -> all slots reset */
            ok = 0;
        }
        break;
    }
    case HT_YOST_CMD_GET_SLOTS: memcpy(d, e->slots.cmd, 8); n = 8; break;
    case HT_YOST_CMD_SET_TIMING: {
        uint32_t iv = ht_yost_be_u32(p);
        e->interval_us = iv > 0 && iv < 1000 ? 1000 : iv; /* 1..999 -> 1000; 0 = every filter cycle */
        e->duration_us = ht_yost_be_u32(p + 4);
        e->delay_us = ht_yost_be_u32(p + 8);
        break;
    }
    case HT_YOST_CMD_GET_TIMING:
        ht_yost_put_u32(d, e->interval_us);
        ht_yost_put_u32(d + 4, e->duration_us);
        ht_yost_put_u32(d + 8, e->delay_us);
        n = 12;
        break;
    case HT_YOST_CMD_GET_BATCH: /* one packet of the current slots */
        for (int i = 0; i < 8; i++) {
            int k = ht_yost_emu_data(e, e->slots.cmd[i], &e->cur, d + n);
            n += k > 0 ? k : 0;
        }
        e->cur_used = 1;
        break;
    case HT_YOST_CMD_START_STREAM:
        e->streaming = 1;
        e->stream_header = hdr;
        e->stream_next_us = now + e->delay_us;
        e->stream_end_us = e->duration_us == 0xFFFFFFFFu ? 0 : e->stream_next_us + e->duration_us;
        break;
    case HT_YOST_CMD_STOP_STREAM: e->streaming = 0; break;
    case 0x5F: /* set the sensor clock */
        e->clock_adjust_us = (int32_t)(ht_yost_be_u32(p) - (uint32_t)e->cur.t_us);
        break;
    case 0x19: d[0] = 0; n = 1; break; /* checkLongCommands: none pending */
    /* tare and offsets */
    case 0x60: {
        const struct ht_yost_data t = in_axes(e, &e->cur.d);
        orient(e, t.quat_xyzw, 0, s->tare_xyzw);
        e->cur_used = 1;
        break;
    }
    case 0x61: {
        float q[4];
        get_ff(p, q, 4);
        ok = all_finite(q, 4) && qnormalize(q) == 0;
        if (ok)
            memcpy(s->tare_xyzw, q, sizeof q);
        break;
    }
    case 0x62: {
        float m[9], q[4];
        get_ff(p, m, 9);
        ok = all_finite(m, 9) && matq(m, q) == 0;
        if (ok)
            memcpy(s->tare_xyzw, q, sizeof q);
        break;
    }
    case 0x80: put_ff(d, s->tare_xyzw, 4); n = 16; break;
    case 0x81: {
        double R[3][3];
        qmat(s->tare_xyzw, R);
        put_f(d, &R[0][0], 9);
        n = 36;
        break;
    }
    case 0x13: memcpy(s->offset_xyzw, e->cur.d.quat_xyzw, 16); e->cur_used = 1; break; /* mounting offset */
    case 0x14: identity_q(s->base_offset_xyzw); break;
    case 0x15: {
        float q[4];
        get_ff(p, q, 4);
        ok = all_finite(q, 4) && qnormalize(q) == 0;
        if (ok)
            memcpy(s->offset_xyzw, q, sizeof q);
        break;
    }
    case 0x16: memcpy(s->base_offset_xyzw, e->cur.d.quat_xyzw, 16); e->cur_used = 1; break;
    case 0x9F: put_ff(d, s->offset_xyzw, 4); n = 16; break;
    /* filter and sensor settings: stored, read back */
    case 0x10: ok = set_u8(&s->euler_order, p, 5); break;
    case 0x9C: d[0] = s->euler_order; n = 1; break;
    case 0x11: memcpy(s->mag_threshold, p, 16); break;
    case 0x9D: memcpy(d, s->mag_threshold, 16); n = 16; break;
    case 0x12: memcpy(s->accel_threshold, p, 8); break;
    case 0x9E: memcpy(d, s->accel_threshold, 8); n = 8; break;
    case 0x63: s->accel_trust[0] = s->accel_trust[1] = ht_yost_be_f32(p); break;
    case 0x64: get_ff(p, s->accel_trust, 2); break;
    case 0x65: s->compass_trust[0] = s->compass_trust[1] = ht_yost_be_f32(p); break;
    case 0x66: get_ff(p, s->compass_trust, 2); break;
    case 0x82: put_ff(d, s->accel_trust, 2); n = 8; break;
    case 0x83: put_ff(d, s->compass_trust, 2); n = 8; break;
    case 0x67: s->update_rate_us = ht_yost_be_u32(p); break;
    case 0x92: ht_yost_put_u32(d, s->update_rate_us); n = 4; break;
    case 0x84: ht_yost_put_u32(d, e->filter_period_us); n = 4; break; /* the last filter update's time */
    case 0x69: ok = set_u8(&s->ref_mode, p, 2); break;
    case 0x87: d[0] = s->ref_mode; n = 1; break;
    case 0x6A: ok = p[0] >= 1 && set_u8(&s->oversample, p, 255); break;
    case 0x90: d[0] = s->oversample; n = 1; break;
    case 0x6B: ok = set_u8(&s->gyro_on, p, 1); break;
    case 0x6C: ok = set_u8(&s->accel_on, p, 1); break;
    case 0x6D: ok = set_u8(&s->compass_on, p, 1); break;
    case 0x8C: d[0] = s->gyro_on; n = 1; break;
    case 0x8D: d[0] = s->accel_on; n = 1; break;
    case 0x8E: d[0] = s->compass_on; n = 1; break;
    case HT_YOST_CMD_SET_AXIS: ok = ht_yost_axis_valid(p[0]); if (ok) e->axis = p[0]; break; /* this session */
    case HT_YOST_CMD_GET_AXIS: d[0] = e->axis; n = 1; break;
    case 0x75: {
        float f = ht_yost_be_f32(p);
        ok = f >= 0.0f && f < 1.0f;
        if (ok)
            s->avg_percent = f;
        break;
    }
    case 0x91: ht_yost_put_f32(d, s->avg_percent); n = 4; break;
    case 0x76: get_ff(p, s->compass_ref, 3); break;
    case 0x77: get_ff(p, s->accel_ref, 3); break;
    case 0x85: put_ff(d, s->compass_ref, 3); n = 12; break;
    case 0x86: put_ff(d, s->accel_ref, 3); n = 12; break;
    case 0x78: e->have_diff_prev = 0; break; /* reset the filter */
    case 0x79: ok = set_u8(&s->accel_range, p, 2); break;
    case 0x94: d[0] = s->accel_range; n = 1; break;
    case 0x7B: ok = set_u8(&s->filter_mode, p, 3); break;
    case 0x98: d[0] = s->filter_mode; n = 1; break;
    case 0x7C: ok = set_u8(&s->avg_mode, p, 1); break;
    case 0x99: d[0] = s->avg_mode; n = 1; break;
    case 0x7D: ok = set_u8(&s->gyro_range, p, 2); break;
    case 0x9A: d[0] = s->gyro_range; n = 1; break;
    case 0x7E: ok = set_u8(&s->compass_range, p, 7); break;
    case 0x9B: d[0] = s->compass_range; n = 1; break;
    /* calibration */
    case 0xA0: ok = set_cal(s->cal[0], p); break;
    case 0xA1: ok = set_cal(s->cal[1], p); break;
    case 0xA6: ok = set_cal(s->cal[2], p); break;
    case 0xA2: case 0xA3: case 0xA4: put_ff(d, s->cal[cmd - 0xA2], 12); n = 48; break;
    case 0xA5: break; /* gyro auto-calibration: the model's gyro has no bias to learn */
    case 0xA9: ok = set_u8(&s->cal_mode, p, 1); break;
    case 0xAA: d[0] = s->cal_mode; n = 1; break;
    case 0xAB: case 0xAE: break; /* ortho calibration point from the current orientation / perform */
    case 0xAC: ok = p[0] < 2 && p[1] < 24; if (ok) get_ff(p + 2, s->ortho[p[0]][p[1]], 3); break;
    case 0xAD: ok = p[0] < 2 && p[1] < 24; if (ok) { put_ff(d, s->ortho[p[0]][p[1]], 3); n = 12; } break;
    case 0xAF: memset(s->ortho, 0, sizeof s->ortho); break;
    /* LED, sleep, UART, HID */
    case 0xC4: ok = set_u8(&s->led_mode, p, 1); break;
    case 0xC8: d[0] = s->led_mode; n = 1; break;
    case 0xE3: ok = set_u8(&s->sleep_mode, p, 1); break;
    case 0xE4: d[0] = s->sleep_mode; n = 1; break;
    case 0xE7: {
        static const uint32_t bauds[] = {1200, 2400, 4800, 9600, 19200, 28800, 38400, 57600, 115200, 230400, 460800,
                                         921600};
        uint32_t b = ht_yost_be_u32(p);
        ok = 0;
        for (size_t i = 0; i < sizeof bauds / sizeof bauds[0]; i++)
            ok |= b == bauds[i];
        if (ok)
            s->uart_baud = b;
        break;
    }
    case 0xE8: ht_yost_put_u32(d, s->uart_baud); n = 4; break;
    case 0xEE: get_ff(p, s->led_rgb, 3); break;
    case 0xEF: put_ff(d, s->led_rgb, 3); n = 12; break;
    case 0xF0: ok = set_u8(&s->joystick_on, p, 1); break;
    case 0xF1: ok = set_u8(&s->mouse_on, p, 1); break;
    case 0xF2: d[0] = s->joystick_on; n = 1; break;
    case 0xF3: d[0] = s->mouse_on; n = 1; break;
    case 0xF4: ok = p[0] < 2 && p[1] < 8; if (ok) s->control_mode[p[0]][p[1]] = p[2]; break;
    case 0xF6: ok = p[0] < 2 && p[1] < 8; if (ok) { d[0] = s->control_mode[p[0]][p[1]]; n = 1; } break;
    case 0xF5: ok = p[0] < 2 && p[1] < 8 && p[2] < 10; if (ok) s->control_data[p[0]][p[1]][p[2]] = ht_yost_be_f32(p + 3); break;
    case 0xF7:
        ok = p[0] < 2 && p[1] < 8 && p[2] < 10;
        if (ok) {
            ht_yost_put_f32(d, s->control_data[p[0]][p[1]][p[2]]);
            n = 4;
        }
        break;
    case 0xFB: ok = set_u8(&s->mouse_abs, p, 1); break;
    case 0xFC: d[0] = s->mouse_abs; n = 1; break;
    case 0xFD: ok = p[0] <= 1 && p[1] <= 1; if (ok) memcpy(s->present, p, 2); break;
    case 0xFE: memcpy(d, s->present, 2); n = 2; break;
    /* flash */
    case HT_YOST_CMD_COMMIT:
        e->n_commits++; /* counted so tests can prove the driver never commits */
        commit(e);
        break;
    case 0xE2: /* software reset: no answer; the committed settings come back */
        e->n_resets++;
        e->streaming = 0;
        restore(e);
        e->have_diff_prev = 0;
        e->clock_adjust_us = 0;
        return 0;
    default: /* in the table for a USB unit but not modelled: refused */
        ok = 0;
        break;
    }
    if (!ok)
        e->n_unsupported++; /* not modelled, or a value the unit refuses */
    return reply(e, hdr, cmd, ok, d, (size_t)n, ts, out, cap);
}

size_t ht_yost_emu_input(struct ht_yost_emu *e, const uint8_t *p, size_t n, uint64_t now_us, uint8_t *out, size_t cap)
{
    size_t produced = 0;
    while (n) {
        size_t room = sizeof e->in - e->n_in;
        size_t k = n < room ? n : room;
        memcpy(e->in + e->n_in, p, k);
        e->n_in += k;
        p += k;
        n -= k;
        for (;;) {
            /* find a start byte */
            size_t s = 0;
            while (s < e->n_in && e->in[s] != 0xF7 && e->in[s] != 0xF9 && e->in[s] != 0xF8 && e->in[s] != 0xFA)
                s++;
            if (s) {
                memmove(e->in, e->in + s, e->n_in - s);
                e->n_in -= s;
            }
            if (e->n_in < 3)
                break;
            int wl = e->in[0] == 0xF8 || e->in[0] == 0xFA;
            uint8_t cmd = e->in[1 + wl];
            const struct ht_yost_cmd_info *info = ht_yost_cmd_info(cmd);
            size_t len = 1 + (size_t)wl + 1 + (info ? info->param_len : 0) + 1;
            if (e->n_in < len)
                break;
            if (ht_yost_checksum(e->in + 1, len - 2) != e->in[len - 1]) {
                e->n_bad_checksum++; /* silently ignored, as the sensor does */
                memmove(e->in, e->in + 1, e->n_in - 1);
                e->n_in--;
                continue;
            }
            if (!wl)
                produced += execute(e, e->in[0] == 0xF9, cmd, e->in + 2, now_us, out + produced, cap - produced);
            /* wireless (dongle) commands: a wired sensor ignores them */
            memmove(e->in, e->in + len, e->n_in - len);
            e->n_in -= len;
        }
    }
    return produced;
}

static uint64_t period_us(const struct ht_yost_emu *e)
{
    return e->interval_us ? e->interval_us : (e->filter_period_us ? e->filter_period_us : 1000);
}

int ht_yost_emu_stream_due(struct ht_yost_emu *e, uint64_t now_us, uint64_t *due_us)
{
    if (!e->streaming)
        return 0;
    if (e->stream_end_us && e->stream_next_us >= e->stream_end_us) {
        e->streaming = 0; /* the duration is over */
        return 0;
    }
    if (now_us < e->stream_next_us)
        return 0;
    *due_us = e->stream_next_us;
    e->stream_next_us += period_us(e);
    if (now_us > e->stream_next_us + 100000)
        e->stream_next_us = now_us; /* fell far behind (host stalled us): no burst */
    return 1;
}

int64_t ht_yost_emu_stream_wait(const struct ht_yost_emu *e, uint64_t now_us)
{
    if (!e->streaming)
        return -1;
    if (e->stream_end_us && e->stream_next_us >= e->stream_end_us)
        return 0; /* ends now: ht_yost_emu_stream_due stops it */
    return now_us >= e->stream_next_us ? 0 : (int64_t)(e->stream_next_us - now_us);
}

size_t ht_yost_emu_packet(struct ht_yost_emu *e, const struct ht_yost_data *d, uint32_t ts_us, uint8_t *out, size_t cap)
{
    uint8_t data[256];
    struct ht_yost_emu_sample smp = e->cur;
    smp.d = *d;
    size_t n = 0;
    for (int i = 0; i < 8; i++) {
        int l = ht_yost_slot_data_len(e->slots.cmd[i]);
        if (l < 0 || n + (size_t)l > sizeof data)
            return 0;
        int k = ht_yost_emu_data(e, e->slots.cmd[i], &smp, data + n);
        if (k < 0 && l > 0)
            return 0;
        n += (size_t)l;
    }
    e->n_packets++;
    if (!e->stream_header) {
        if (n > cap)
            return 0;
        memcpy(out, data, n);
        return n;
    }
    return reply(e, 1, 0xFF, 1, data, n, ts_us, out, cap);
}
