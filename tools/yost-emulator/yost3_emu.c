#include "yost3_emu.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* what the emulator implements: listed in valid_commands / streamable_commands */
static const char k_valid_commands[] = "0,6,37,38,39,40,45,54,55,56,65,66,67,83,84,85,86,94,95,96,225";
static const char k_streamable[] = "0,6,37,38,39,40,45,54,55,56,65,66,67,94";
#define FIRMWARE "handtrack emulator 3.x (tss3 protocol of yostlabs 2026.8.26)"
#define HARDWARE "TSS-USB 3.x handtrack emulator"

static int listed(const char *list, int cmd)
{
    const char *p = list;
    while (*p) {
        char *end;
        long v = strtol(p, &end, 10);
        if (v == cmd)
            return 1;
        p = *end ? end + 1 : end;
    }
    return 0;
}

static int set_axis_order(struct ht_yost3_emu *e, const char *s)
{
    if (strlen(s) >= sizeof e->axis_order || ht_yost3_axes_parse(s, &e->axes) != HT_YOST3_OK)
        return -1;
    snprintf(e->axis_order, sizeof e->axis_order, "%s", s);
    return 0;
}

static void defaults(struct ht_yost3_emu *e)
{
    /* the factory header is UNKNOWN (notes 6.3): 0 here, so that a client that does not set the
     * bits it needs gets nothing it could misread (the official API sets echo, checksum, length) */
    e->header = 0;
    ht_yost3_slots_clear(&e->slots);
    e->slots.cmd[0] = HT_YOST3_CMD_TARED_QUAT;
    e->interval_us = 10000;
    e->delay_us = 0;
    e->duration_s = 0;
    e->stream_mode = 0;
    e->stream_count = 0;
    e->debug_mode = 0;
    e->filter_mode = 1;
    e->axis_offset_enabled = 0;
    e->pm_mode = 0;
    set_axis_order(e, "xyz");
    e->tare_xyzw[0] = e->tare_xyzw[1] = e->tare_xyzw[2] = 0;
    e->tare_xyzw[3] = 1;
}

void ht_yost3_emu_init(struct ht_yost3_emu *e, uint64_t serial)
{
    memset(e, 0, sizeof *e);
    e->serial = serial;
    defaults(e);
    e->cur.quat_xyzw[3] = 1;
}

uint64_t ht_yost3_emu_time(const struct ht_yost3_emu *e, uint64_t now_us)
{
    return (uint64_t)((int64_t)now_us + e->clock_offset_us);
}

void ht_yost3_emu_set_sample(struct ht_yost3_emu *e, const struct ht_yost_data *d)
{
    e->cur = *d;
}

/* ---- the data model: gets, in the axis_order frame ---- */
static void axes(const struct ht_yost3_emu *e, const float in[3], int pseudo, float out[3])
{
    ht_yost3_axes_from_natural(&e->axes, in, pseudo, out);
}

static void put3(uint8_t *p, const float v[3])
{
    for (int j = 0; j < 3; j++)
        ht_yost3_put_f32(p + 4 * j, v[j]);
}

/* Hamilton product, xyzw */
static void qmul(const float a[4], const float b[4], float r[4])
{
    r[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    r[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    r[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    r[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
}

static void put_quat(const struct ht_yost3_emu *e, uint8_t *p, const float q[4])
{
    float v[3];
    axes(e, q, 1, v); /* the vector part turns like a rate: negated when the handedness changes */
    put3(p, v);
    ht_yost3_put_f32(p + 12, q[3]);
}

/* Output of a get (cmd, param: -1 none) into out; returns its length, -1 when not modelled. */
static int get_data(const struct ht_yost3_emu *e, uint8_t cmd, int param, uint64_t now, uint8_t *out)
{
    const struct ht_yost_data *d = &e->cur;
    float v[3];
    int part = cmd == 54 || cmd == 55 || cmd == 56 || cmd == 65 || cmd == 66 || cmd == 67;
    if (part != (param >= 0) || (part && param != 0)) /* one part of each kind: id 0 */
        return -1;
    switch (cmd) {
    case HT_YOST3_CMD_TARED_QUAT: {
        float conj[4] = {-e->tare_xyzw[0], -e->tare_xyzw[1], -e->tare_xyzw[2], e->tare_xyzw[3]}, q[4];
        qmul(conj, d->quat_xyzw, q);
        put_quat(e, out, q);
        return 16;
    }
    case HT_YOST3_CMD_UNTARED_QUAT: put_quat(e, out, d->quat_xyzw); return 16;
    case HT_YOST3_CMD_CORRECTED_ALL:
        axes(e, d->gyro_rad_s, 1, v);
        put3(out, v);
        axes(e, d->accel_g, 0, v);
        put3(out + 12, v);
        axes(e, d->mag_gauss, 0, v);
        put3(out + 24, v);
        return 36;
    /* raw = corrected: the model has no calibration (the notes: raw is in physical units too) */
    case HT_YOST3_CMD_CORRECTED_GYRO: case HT_YOST3_CMD_CORRECTED_GYRO_ID: case HT_YOST3_CMD_RAW_GYRO:
        axes(e, d->gyro_rad_s, 1, v);
        put3(out, v);
        return 12;
    case HT_YOST3_CMD_CORRECTED_ACCEL: case HT_YOST3_CMD_CORRECTED_ACCEL_ID: case HT_YOST3_CMD_RAW_ACCEL:
        axes(e, d->accel_g, 0, v);
        put3(out, v);
        return 12;
    case HT_YOST3_CMD_CORRECTED_MAG: case HT_YOST3_CMD_CORRECTED_MAG_ID: case HT_YOST3_CMD_RAW_MAG:
        axes(e, d->mag_gauss, 0, v);
        put3(out, v);
        return 12;
    case HT_YOST3_CMD_CONFIDENCE: ht_yost3_put_f32(out, d->confidence); return 4;
    case HT_YOST3_CMD_GET_TIMESTAMP: ht_yost3_put_u64(out, ht_yost3_emu_time(e, now)); return 8;
    default: return -1;
    }
}

static const char *label(uint8_t cmd)
{
    switch (cmd) {
    case 0: return "TaredQuatX,TaredQuatY,TaredQuatZ,TaredQuatW";
    case 6: return "UntaredQuatX,UntaredQuatY,UntaredQuatZ,UntaredQuatW";
    case 37: return "GyroX,GyroY,GyroZ,AccelX,AccelY,AccelZ,MagX,MagY,MagZ";
    case 38: case 54: case 65: return "GyroX,GyroY,GyroZ";
    case 39: case 55: case 66: return "AccelX,AccelY,AccelZ";
    case 40: case 56: case 67: return "MagX,MagY,MagZ";
    case 45: return "Confidence";
    case 94: return "Timestamp";
    default: return NULL;
    }
}

/* the data of every slot, concatenated; -1 when a slot is not modelled */
static int batch(const struct ht_yost3_emu *e, uint64_t now, uint8_t *out, size_t cap)
{
    size_t k = 0;
    for (int i = 0; i < HT_YOST3_SLOTS; i++) {
        if (e->slots.cmd[i] == HT_YOST3_SLOT_EMPTY)
            continue;
        if (cap - k < 64)
            return -1;
        int n = get_data(e, e->slots.cmd[i], e->slots.param[i], now, out + k);
        if (n < 0)
            return -1;
        k += (size_t)n;
    }
    return (int)k;
}

static size_t reply(const struct ht_yost3_emu *e, int with_header, uint8_t echo, int8_t status, const uint8_t *data,
                    size_t n, uint64_t now, uint8_t *out, size_t cap)
{
    size_t k = 0;
    if (with_header) {
        struct ht_yost3_header h = {0};
        h.bits = e->header;
        h.status = status;
        h.timestamp_us = (uint32_t)ht_yost3_emu_time(e, now);
        h.echo = echo;
        h.checksum = ht_yost3_checksum(data, n);
        h.serial = (uint32_t)e->serial; /* which 32 bits is UNKNOWN (notes 6.3): the low ones here */
        h.length = (uint16_t)n;
        k = ht_yost3_header_encode(&h, out, cap);
        if (!k && ht_yost3_header_size(e->header))
            return 0;
    }
    if (n && k + n <= cap) {
        memcpy(out + k, data, n);
        k += n;
    }
    return k;
}

static size_t execute(struct ht_yost3_emu *e, int hdr, uint8_t cmd, const uint8_t *p, size_t np, uint64_t now,
                      uint8_t *out, size_t cap)
{
    uint8_t d[2200];
    int n = 0;
    int8_t status = 0;
    e->n_commands++;
    switch (cmd) {
    case HT_YOST3_CMD_START_STREAM:
        e->streaming = 1;
        e->stream_header = hdr;
        e->stream_start_us = now;
        e->stream_sent = 0;
        break;
    case HT_YOST3_CMD_STOP_STREAM: e->streaming = 0; break;
    case HT_YOST3_CMD_SET_TIMESTAMP: e->clock_offset_us = (int64_t)(ht_yost3_le_u64(p) - now); break;
    case HT_YOST3_CMD_TARE: memcpy(e->tare_xyzw, e->cur.quat_xyzw, sizeof e->tare_xyzw); break;
    case HT_YOST3_CMD_COMMIT: e->n_commits++; break; /* counted so tests can prove the driver never commits */
    case HT_YOST3_CMD_STREAM_LABEL: {
        const char *l = label(p[0]);
        if (!l || !listed(k_streamable, p[0])) {
            status = 1;
            break;
        }
        n = (int)strlen(l) + 1;
        memcpy(d, l, (size_t)n);
        break;
    }
    case HT_YOST3_CMD_GET_BATCH:
        n = batch(e, now, d, sizeof d);
        if (n < 0) {
            n = 0;
            status = 1;
        }
        break;
    default:
        n = get_data(e, cmd, np == 1 ? p[0] : -1, now, d);
        if (n < 0 || !listed(k_valid_commands, cmd)) {
            n = 0;
            status = 1;
            e->n_unsupported++;
        }
        break;
    }
    return reply(e, hdr, cmd, status, d, (size_t)n, now, out, cap);
}

/* ---- settings ---- */
enum { ACC_R = 1, ACC_W = 2, ACC_RW = 3, ACC_ACT = 4 };
enum key_id {
    K_SERIAL, K_TIMESTAMP, K_FW, K_HW, K_HEADER, K_HBIT0, K_HBIT1, K_HBIT2, K_HBIT3, K_HBIT4, K_HBIT5,
    K_VALID_CMDS, K_PM_MODE, K_SLOTS, K_INTERVAL, K_HZ, K_DURATION, K_DELAY, K_MODE, K_COUNT, K_STREAMABLE,
    K_DEBUG, K_AXIS, K_AXIS_OFFSET, K_FILTER, K_VALID_ACC, K_VALID_GYR, K_VALID_MAG, K_VALID_BARO, K_PRIM_ACC,
    K_PRIM_GYR, K_PRIM_MAG, K_ODR, K_COMMIT, K_DEFAULT,
};
static const struct {
    const char *key;
    int id, acc;
} k_keys[] = {
    {"serial_number", K_SERIAL, ACC_R},      {"timestamp", K_TIMESTAMP, ACC_RW},
    {"version_firmware", K_FW, ACC_R},       {"version_hardware", K_HW, ACC_R},
    {"header", K_HEADER, ACC_RW},            {"header_status", K_HBIT0, ACC_RW},
    {"header_timestamp", K_HBIT1, ACC_RW},   {"header_echo", K_HBIT2, ACC_RW},
    {"header_checksum", K_HBIT3, ACC_RW},    {"header_serial", K_HBIT4, ACC_RW},
    {"header_length", K_HBIT5, ACC_RW},      {"valid_commands", K_VALID_CMDS, ACC_R},
    {"pm_mode", K_PM_MODE, ACC_W},           {"stream_slots", K_SLOTS, ACC_RW},
    {"stream_interval", K_INTERVAL, ACC_RW}, {"stream_hz", K_HZ, ACC_RW},
    {"stream_duration", K_DURATION, ACC_RW}, {"stream_delay", K_DELAY, ACC_RW},
    {"stream_mode", K_MODE, ACC_RW},         {"stream_count", K_COUNT, ACC_RW},
    {"streamable_commands", K_STREAMABLE, ACC_R}, {"debug_mode", K_DEBUG, ACC_RW},
    {"axis_order", K_AXIS, ACC_RW},          {"axis_offset_enabled", K_AXIS_OFFSET, ACC_RW},
    {"filter_mode", K_FILTER, ACC_RW},       {"valid_accels", K_VALID_ACC, ACC_R},
    {"valid_gyros", K_VALID_GYR, ACC_R},     {"valid_mags", K_VALID_MAG, ACC_R},
    {"valid_baros", K_VALID_BARO, ACC_R},    {"primary_accel", K_PRIM_ACC, ACC_RW},
    {"primary_gyro", K_PRIM_GYR, ACC_RW},    {"primary_mag", K_PRIM_MAG, ACC_RW},
    {"odr_all", K_ODR, ACC_W},               {"odr_accel", K_ODR, ACC_W},
    {"odr_gyro", K_ODR, ACC_W},              {"odr_mag", K_ODR, ACC_W},
    {"odr_baro", K_ODR, ACC_W},              {"commit", K_COMMIT, ACC_ACT},
    {"default", K_DEFAULT, ACC_ACT},
};

struct val {
    uint64_t u;
    float f;
    char s[HT_YOST3_STR_MAX + 1];
};

static int find_key(const char *key, enum ht_yost3_type *t)
{
    for (size_t i = 0; i < sizeof k_keys / sizeof k_keys[0]; i++)
        if (strcmp(k_keys[i].key, key) == 0) {
            *t = ht_yost3_setting_type(key);
            return (int)i;
        }
    return -1;
}

/* 0 and v filled, or -1 (not readable) */
static int get_setting(const struct ht_yost3_emu *e, int i, uint64_t now, struct val *v)
{
    if (!(k_keys[i].acc & ACC_R))
        return -1;
    memset(v, 0, sizeof *v);
    int id = k_keys[i].id;
    switch (id) {
    case K_SERIAL: v->u = e->serial; break;
    case K_TIMESTAMP: v->u = ht_yost3_emu_time(e, now); break;
    case K_FW: snprintf(v->s, sizeof v->s, "%s", FIRMWARE); break;
    case K_HW: snprintf(v->s, sizeof v->s, "%s", HARDWARE); break;
    case K_HEADER: v->u = e->header; break;
    case K_HBIT0: case K_HBIT1: case K_HBIT2: case K_HBIT3: case K_HBIT4: case K_HBIT5:
        v->u = (e->header >> (id - K_HBIT0)) & 1;
        break;
    case K_VALID_CMDS: snprintf(v->s, sizeof v->s, "%s", k_valid_commands); break;
    case K_SLOTS: ht_yost3_slots_format(&e->slots, v->s, sizeof v->s); break;
    case K_INTERVAL: v->u = e->interval_us; break;
    case K_HZ: v->f = (float)(1e6 / e->interval_us); break;
    case K_DURATION: v->f = e->duration_s; break;
    case K_DELAY: v->f = (float)(e->delay_us * 1e-6); break;
    case K_MODE: v->u = e->stream_mode; break;
    case K_COUNT: v->u = e->stream_count; break;
    case K_STREAMABLE: snprintf(v->s, sizeof v->s, "%s", k_streamable); break;
    case K_DEBUG: v->u = e->debug_mode; break;
    case K_AXIS: snprintf(v->s, sizeof v->s, "%s", e->axis_order); break;
    case K_AXIS_OFFSET: v->u = e->axis_offset_enabled; break;
    case K_FILTER: v->u = e->filter_mode; break;
    case K_VALID_ACC: case K_VALID_GYR: case K_VALID_MAG: case K_PRIM_ACC: case K_PRIM_GYR: case K_PRIM_MAG:
        snprintf(v->s, sizeof v->s, "0");
        break;
    case K_VALID_BARO: v->s[0] = 0; break; /* no barometer */
    default: return -1;
    }
    return 0;
}

/* 0 applied, -1 refused (not writable, out of range) */
static int set_setting(struct ht_yost3_emu *e, int i, uint64_t now, const struct val *v)
{
    int id = k_keys[i].id;
    if (!(k_keys[i].acc & (ACC_W | ACC_ACT)))
        return -1;
    switch (id) {
    case K_TIMESTAMP: e->clock_offset_us = (int64_t)(v->u - now); break;
    case K_HEADER:
        if (v->u & ~(uint64_t)HT_YOST3_HDR_ALL)
            return -1;
        e->header = (uint8_t)v->u;
        break;
    case K_HBIT0: case K_HBIT1: case K_HBIT2: case K_HBIT3: case K_HBIT4: case K_HBIT5: {
        uint8_t bit = (uint8_t)(1u << (id - K_HBIT0));
        if (v->u > 1)
            return -1;
        e->header = (uint8_t)(v->u ? e->header | bit : e->header & ~bit);
        break;
    }
    case K_PM_MODE:
        if (v->u > 3)
            return -1;
        e->pm_mode = (uint8_t)v->u;
        break;
    case K_SLOTS: {
        struct ht_yost3_slots s;
        if (ht_yost3_slots_parse(&s, v->s) != HT_YOST3_OK)
            return -1;
        for (int k = 0; k < HT_YOST3_SLOTS; k++)
            if (s.cmd[k] != HT_YOST3_SLOT_EMPTY && !listed(k_streamable, s.cmd[k]))
                return -1;
        uint8_t tmp[2200];
        struct ht_yost3_emu probe = *e;
        probe.slots = s;
        if (batch(&probe, now, tmp, sizeof tmp) < 0)
            return -1; /* a part id this sensor does not have */
        e->slots = s;
        break;
    }
    case K_INTERVAL:
        if (v->u > 0xFFFFFFFFu)
            return -1;
        e->interval_us = v->u < 500 ? 500 : (uint32_t)v->u; /* values below 500 are clamped */
        break;
    case K_HZ:
        if (!(v->f > 0 && v->f <= 2000.0f))
            return -1;
        e->interval_us = (uint32_t)lround(1e6 / v->f);
        if (e->interval_us < 500)
            e->interval_us = 500;
        break;
    case K_DURATION:
        if (!(v->f >= 0 && v->f < 1e9f))
            return -1;
        e->duration_s = v->f;
        break;
    case K_DELAY:
        if (!(v->f >= 0 && v->f < 4000.0f))
            return -1;
        e->delay_us = (uint32_t)lround(v->f * 1e6);
        break;
    case K_MODE:
        if (v->u > 1)
            return -1;
        e->stream_mode = (uint8_t)v->u;
        break;
    case K_COUNT: e->stream_count = v->u; break;
    case K_DEBUG:
        if (v->u > 1)
            return -1;
        e->debug_mode = (uint8_t)v->u;
        break;
    case K_AXIS:
        if (set_axis_order(e, v->s) != 0)
            return -1;
        break;
    case K_AXIS_OFFSET:
        if (v->u > 1)
            return -1;
        e->axis_offset_enabled = (uint8_t)v->u;
        break;
    case K_FILTER:
        if (v->u > 2)
            return -1;
        e->filter_mode = (uint8_t)v->u;
        break;
    case K_PRIM_ACC: case K_PRIM_GYR: case K_PRIM_MAG:
        if (strcmp(v->s, "0") != 0)
            return -1;
        break;
    case K_ODR:
        if (v->u == 0 || v->u > 2000)
            return -1;
        break;
    case K_COMMIT: e->n_commits++; break;
    case K_DEFAULT: {
        uint64_t serial = e->serial;
        int64_t off = e->clock_offset_us;
        defaults(e);
        e->serial = serial;
        e->clock_offset_us = off;
        break;
    }
    default: return -1;
    }
    return 0;
}

static size_t settings_read(struct ht_yost3_emu *e, int with_id, char *keys, uint64_t now, uint8_t *out, size_t cap)
{
    struct ht_yost3_build b;
    ht_yost3_build_begin(&b, out, cap, with_id ? HT_YOST3_BUILD_READ_REPLY_ID : HT_YOST3_BUILD_READ_REPLY);
    e->n_settings_reads++;
    for (char *save = NULL, *k = strtok_r(keys, ";", &save); k; k = strtok_r(NULL, ";", &save)) {
        enum ht_yost3_type t;
        int i = find_key(k, &t);
        static struct val v;
        if (i < 0 || get_setting(e, i, now, &v) != 0) {
            ht_yost3_build_key_error(&b);
            continue;
        }
        if (t == HT_YOST3_T_STR)
            ht_yost3_build_str(&b, k, v.s);
        else if (t == HT_YOST3_T_F32)
            ht_yost3_build_f32(&b, k, v.f);
        else
            ht_yost3_build_u(&b, k, t, v.u);
    }
    size_t n = ht_yost3_build_end(&b);
    size_t first_key = with_id ? 4 : 0;
    if (e->flip_reply_keys && n > first_key) { /* a fault on the line: one bit of a key */
        out[first_key] ^= 1;
        e->flip_reply_keys--;
        e->n_damaged_replies++;
    }
    return n;
}

static size_t settings_write(struct ht_yost3_emu *e, int with_id, const struct ht_yost3_kv *kv, size_t n,
                             uint64_t now, uint8_t *out, size_t cap)
{
    uint8_t ok = 0, err = 0;
    e->n_settings_writes++;
    for (size_t j = 0; j < n; j++) {
        enum ht_yost3_type t;
        int i = find_key(kv[j].key, &t);
        static struct val v;
        memset(&v, 0, sizeof v);
        v.u = kv[j].u;
        v.f = kv[j].f;
        if (kv[j].str) {
            memcpy(v.s, kv[j].str, kv[j].str_len);
            v.s[kv[j].str_len] = 0;
        }
        /* in order; the first refusal stops (err 1, the successes so far) */
        if (i < 0 || set_setting(e, i, now, &v) != 0) {
            err = 1;
            break;
        }
        ok++;
    }
    return ht_yost3_encode_write_reply(out, cap, with_id, err, ok);
}

/* ---- ASCII settings lines ---- */
static size_t ascii_read(struct ht_yost3_emu *e, char *keys, uint64_t now, uint8_t *out, size_t cap)
{
    size_t k = 0;
    int first = 1;
    e->n_ascii++;
    for (char *save = NULL, *key = strtok_r(keys, ";", &save); key; key = strtok_r(NULL, ";", &save)) {
        enum ht_yost3_type t;
        int i = find_key(key, &t);
        static struct val v;
        char item[HT_YOST3_STR_MAX + 80];
        if (i < 0 || get_setting(e, i, now, &v) != 0)
            snprintf(item, sizeof item, "<KEY_ERROR>");
        else if (t == HT_YOST3_T_STR)
            snprintf(item, sizeof item, "%s=%s", key, v.s);
        else if (t == HT_YOST3_T_F32)
            snprintf(item, sizeof item, "%s=%.6f", key, (double)v.f);
        else
            snprintf(item, sizeof item, "%s=%llu", key, (unsigned long long)v.u);
        size_t l = strlen(item);
        if (k + l + 4 > cap)
            break;
        if (!first)
            out[k++] = ';';
        memcpy(out + k, item, l);
        k += l;
        first = 0;
    }
    if (k + 2 <= cap) {
        out[k++] = '\r';
        out[k++] = '\n';
    }
    return k;
}

static size_t ascii_write(struct ht_yost3_emu *e, char *items, uint64_t now, uint8_t *out, size_t cap)
{
    unsigned ok = 0, err = 0;
    e->n_ascii++;
    for (char *save = NULL, *it = strtok_r(items, ";", &save); it; it = strtok_r(NULL, ";", &save)) {
        char *eq = strchr(it, '=');
        if (eq)
            *eq = 0;
        enum ht_yost3_type t;
        int i = find_key(it, &t);
        static struct val v;
        memset(&v, 0, sizeof v);
        int bad = i < 0 || (t == HT_YOST3_T_ACTION) != !eq;
        if (!bad && eq) {
            const char *s = eq + 1;
            char *end = NULL;
            errno = 0;
            if (t == HT_YOST3_T_STR) {
                snprintf(v.s, sizeof v.s, "%s", s);
            } else if (t == HT_YOST3_T_F32) {
                v.f = strtof(s, &end);
                bad = !*s || *end || errno || !isfinite(v.f);
            } else {
                v.u = strtoull(s, &end, 0);
                int sz = ht_yost3_type_size(t);
                bad = !*s || *s == '-' || *end || errno || (sz < 8 && v.u >> (8 * sz));
            }
        }
        if (bad || set_setting(e, i, now, &v) != 0) {
            err = 1;
            break;
        }
        ok++;
    }
    int w = snprintf((char *)out, cap, "%u,%u\r\n", err, ok);
    return w > 0 && (size_t)w < cap ? (size_t)w : 0;
}

/* ---- input ---- */
static void consume(struct ht_yost3_emu *e, size_t k)
{
    memmove(e->in, e->in + k, e->n_in - k);
    e->n_in -= k;
}

/* One frame at the start of the buffer: > 0 bytes consumed, 0 need more, -1 drop a byte. */
static long frame(struct ht_yost3_emu *e, uint64_t now, uint8_t *out, size_t cap, size_t *produced)
{
    const uint8_t *p = e->in;
    size_t n = e->n_in;
    uint8_t s = p[0];
    *produced = 0;
    if (s == HT_YOST3_START_CMD || s == HT_YOST3_START_CMD_HDR) {
        if (n < 2)
            return 0;
        int pl = ht_yost3_cmd_param_len(p[1]);
        size_t len;
        if (pl == -1)
            return -1; /* a number not in the table: its length is unknown */
        if (pl == -2) {
            const uint8_t *z = memchr(p + 2, 0, n - 2);
            if (!z)
                return n - 2 > HT_YOST3_STR_MAX ? -1 : 0;
            len = (size_t)(z - p) + 2;
        } else {
            len = 2 + (size_t)pl + 1;
        }
        if (n < len)
            return 0;
        if (ht_yost3_checksum(p + 1, len - 2) != p[len - 1]) {
            e->n_bad_checksum++;
            return -1;
        }
        *produced = execute(e, s == HT_YOST3_START_CMD_HDR, p[1], p + 2, len - 3, now, out, cap);
        return (long)len;
    }
    if (s == HT_YOST3_START_READ || s == HT_YOST3_START_READ_ID) {
        char keys[2048];
        size_t used;
        ht_yost3_err r = ht_yost3_parse_read(p, n, keys, sizeof keys, &used);
        if (r == HT_YOST3_ERR_SHORT)
            return 0;
        if (r != HT_YOST3_OK) {
            if (r == HT_YOST3_ERR_CHECKSUM)
                e->n_bad_checksum++;
            return -1;
        }
        *produced = settings_read(e, s == HT_YOST3_START_READ_ID, keys, now, out, cap);
        return (long)used;
    }
    if (s == HT_YOST3_START_WRITE || s == HT_YOST3_START_WRITE_ID) {
        static struct ht_yost3_kv kv[64];
        size_t nkv, used;
        ht_yost3_err r = ht_yost3_parse_write(p, n, kv, 64, &nkv, &used);
        if (r == HT_YOST3_ERR_SHORT)
            return 0;
        if (r == HT_YOST3_ERR_KEY) { /* a key it does not store: its value cannot be sized */
            *produced = ht_yost3_encode_write_reply(out, cap, s == HT_YOST3_START_WRITE_ID, 1, 0);
            return 1;
        }
        if (r != HT_YOST3_OK) {
            if (r == HT_YOST3_ERR_CHECKSUM)
                e->n_bad_checksum++;
            return -1;
        }
        *produced = settings_write(e, s == HT_YOST3_START_WRITE_ID, kv, nkv, now, out, cap);
        return (long)used;
    }
    if (s == '?' || s == '!') {
        const uint8_t *nl = memchr(p, '\n', n);
        if (!nl)
            return n > 2048 ? -1 : 0;
        size_t len = (size_t)(nl - p) + 1;
        char line[2048];
        size_t l = len - 2; /* without the start and the \n */
        if (l && p[len - 2] == '\r')
            l--;
        for (size_t i = 1; i <= l; i++)
            if (p[i] < 0x20 || p[i] > 0x7E)
                return -1;
        memcpy(line, p + 1, l);
        line[l] = 0;
        size_t pre = e->ascii_noise && cap ? 1 : 0; /* a fault: line noise before the answer */
        if (pre)
            out[0] = 0x00;
        *produced = pre + (s == '?' ? ascii_read(e, line, now, out + pre, cap - pre)
                                    : ascii_write(e, line, now, out + pre, cap - pre));
        return (long)len;
    }
    return -1; /* starts nothing: the probe's U's, garbage */
}

size_t ht_yost3_emu_input(struct ht_yost3_emu *e, const uint8_t *p, size_t n, uint64_t now_us, uint8_t *out,
                          size_t cap)
{
    size_t produced = 0;
    while (n) {
        size_t room = sizeof e->in - e->n_in;
        size_t k = n < room ? n : room;
        memcpy(e->in + e->n_in, p, k);
        e->n_in += k;
        p += k;
        n -= k;
        while (e->n_in) {
            size_t made;
            long r = frame(e, now_us, out + produced, cap - produced, &made);
            if (r == 0) {
                if (e->n_in < sizeof e->in)
                    break; /* a frame's start: wait for the rest */
                r = -1;    /* a full buffer that frames nothing */
            }
            if (r < 0) {
                e->n_dropped++;
                consume(e, 1);
                continue;
            }
            produced += made;
            consume(e, (size_t)r);
        }
    }
    return produced;
}

size_t ht_yost3_emu_packet(struct ht_yost3_emu *e, const struct ht_yost_data *d, uint64_t now_us, uint8_t *out,
                           size_t cap)
{
    e->cur = *d;
    if (!e->streaming)
        return 0;
    if (e->stream_mode == 0 && e->duration_s > 0 && now_us - e->stream_start_us >= (uint64_t)(e->duration_s * 1e6)) {
        e->streaming = 0;
        return 0;
    }
    if (e->stream_mode == 1 && e->stream_sent >= e->stream_count) {
        e->streaming = 0;
        return 0;
    }
    uint8_t data[2200];
    int n = batch(e, now_us, data, sizeof data);
    if (n < 0)
        return 0;
    e->stream_sent++;
    e->n_packets++;
    return reply(e, e->stream_header, HT_YOST3_ECHO_STREAM, 0, data, (size_t)n, now_us, out, cap);
}
