#include "yost_emu.h"

#include <string.h>

void ht_yost_emu_init(struct ht_yost_emu *e, uint32_t serial)
{
    memset(e, 0, sizeof *e);
    e->serial = serial;
    memcpy(e->firmware, "25Apr2016A00", 12);
    memset(e->hardware, ' ', sizeof e->hardware);
    memcpy(e->hardware, "TSS-USB handtrack emulator", 26);
    memset(e->slots.cmd, 0xFF, 8);
    e->slots.cmd[0] = 0x00; /* factory default slot 0: tared quaternion */
    e->interval_us = 10000;
    e->duration_us = 0xFFFFFFFFu;
}

/* Parameter bytes of a command (0 for unknown ones). */
static int param_len(uint8_t cmd)
{
    switch (cmd) {
    case 0x50: return 8;
    case 0x52: return 12;
    case 0xDD: case 0xDB: case 0x5F: case 0xE7: case 0x67: return 4;
    case 0x10: case 0x69: case 0x6B: case 0x6C: case 0x6D: case 0x74: case 0x79: case 0x7B: case 0x7D: case 0x7E:
    case 0xA9: case 0xC4: case 0xE3: case 0xE9: return 1;
    case 0x15: case 0x61: return 16;
    case 0x62: return 36;
    case 0x76: case 0x77: case 0xEE: return 12;
    default: return 0;
    }
}

static size_t reply(struct ht_yost_emu *e, int with_header, uint8_t echo, int ok, const uint8_t *data, size_t n,
                    uint32_t now_us, uint8_t *out, size_t cap)
{
    size_t k = 0;
    if (with_header) {
        struct ht_yost_header h = {0};
        h.bits = e->header_bits;
        h.status = ok ? 0 : 1;
        h.timestamp_us = now_us;
        h.echo = echo;
        h.checksum = ok ? ht_yost_checksum(data, n) : 0;
        h.lid = 0xFE;
        h.serial = e->serial;
        h.length = ok ? (uint8_t)n : 0;
        k = ht_yost_header_encode(&h, out, cap);
    }
    if (ok && n && k + n <= cap) {
        memcpy(out + k, data, n);
        k += n;
    }
    return k;
}

/* Execute one command. Returns reply bytes. */
static size_t execute(struct ht_yost_emu *e, int hdr, uint8_t cmd, const uint8_t *p, uint32_t now, uint8_t *out,
                      size_t cap)
{
    uint8_t d[64];
    size_t n = 0;
    int ok = 1;
    e->n_commands++;
    switch (cmd) {
    case HT_YOST_CMD_SET_HEADER:
        e->header_bits = ht_yost_be_u32(p) & 0x7F;
        break;
    case HT_YOST_CMD_GET_HEADER:
        ht_yost_put_u32(d, e->header_bits);
        n = 4;
        break;
    case HT_YOST_CMD_SERIAL:
        ht_yost_put_u32(d, e->serial);
        n = 4;
        break;
    case HT_YOST_CMD_FIRMWARE:
        memcpy(d, e->firmware, 12);
        n = 12;
        break;
    case HT_YOST_CMD_HARDWARE:
        memcpy(d, e->hardware, 32);
        n = 32;
        break;
    case HT_YOST_CMD_GET_AXIS:
        d[0] = e->axis;
        n = 1;
        break;
    case HT_YOST_CMD_SET_AXIS: /* axis directions, this session (0xE1 would commit them): see ht_yost_emu_packet */
        ok = ht_yost_axis_valid(p[0]);
        if (ok)
            e->axis = p[0];
        break;
    case HT_YOST_CMD_SET_SLOTS: {
        struct ht_yost_slots s;
        memcpy(s.cmd, p, 8);
        int len = ht_yost_slots_data_len(&s);
        if (len < 0 || len > 256) {
            memset(e->slots.cmd, 0xFF, 8); /* as the manual says: invalid -> all slots reset */
            ok = 0;
        } else {
            e->slots = s;
        }
        break;
    }
    case HT_YOST_CMD_GET_SLOTS:
        memcpy(d, e->slots.cmd, 8);
        n = 8;
        break;
    case HT_YOST_CMD_SET_TIMING: {
        uint32_t iv = ht_yost_be_u32(p);
        e->interval_us = iv > 0 && iv < 1000 ? 1000 : iv;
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
    case HT_YOST_CMD_START_STREAM:
        e->streaming = 1;
        e->stream_header = hdr;
        break;
    case HT_YOST_CMD_STOP_STREAM:
        e->streaming = 0;
        break;
    case HT_YOST_CMD_COMMIT:
        e->n_commits++; /* counted so tests can prove the driver never commits */
        break;
    default:
        ok = 0;
        e->n_unsupported++;
        break;
    }
    return reply(e, hdr, cmd, ok, d, n, now, out, cap);
}

size_t ht_yost_emu_input(struct ht_yost_emu *e, const uint8_t *p, size_t n, uint32_t now_us, uint8_t *out, size_t cap)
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
            size_t len = 1 + (size_t)wl + 1 + (size_t)param_len(cmd) + 1;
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

size_t ht_yost_emu_packet(struct ht_yost_emu *e, const struct ht_yost_data *d, uint32_t ts_us, uint8_t *out, size_t cap)
{
    uint8_t data[256];
    struct ht_yost_data in = *d; /* d is in natural axes: stream it in the configured axis directions */
    ht_yost_axes_from_natural(e->axis, &in);
    size_t n = ht_yost_encode_slots(&e->slots, &in, data, sizeof data);
    if (!n && ht_yost_slots_data_len(&e->slots) != 0)
        return 0;
    e->n_packets++;
    if (!e->stream_header) {
        if (n > cap)
            return 0;
        memcpy(out, data, n);
        return n;
    }
    return reply(e, 1, 0xFF, 1, data, n, ts_us, out, cap);
}
