#include "yost3_proto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *ht_yost3_strerror(ht_yost3_err e)
{
    switch (e) {
    case HT_YOST3_OK: return "ok";
    case HT_YOST3_ERR_ARG: return "invalid argument";
    case HT_YOST3_ERR_SHORT: return "incomplete frame";
    case HT_YOST3_ERR_PROTO: return "malformed data";
    case HT_YOST3_ERR_CHECKSUM: return "checksum mismatch";
    case HT_YOST3_ERR_KEY: return "unknown settings key";
    case HT_YOST3_ERR_REFUSED: return "refused by the sensor";
    case HT_YOST3_ERR_SPACE: return "output buffer too small";
    }
    return "unknown error";
}

/* Yost's 3.x command table (tss3/commands.py THREESPACE_COMMANDS, StreamableCommands):
 * parameter and output bytes (S = a NUL-terminated string), streamable. */
#define S (-2)
static const struct cmd_info {
    uint8_t num;
    int8_t in, out;
    uint8_t stream;
} k_cmds[] = {
    {0, 0, 16, 1},   {1, 0, 12, 1},   {2, 0, 36, 1},   {3, 0, 16, 1},   {4, 0, 24, 1},   {5, 0, 16, 1},
    {6, 0, 16, 1},   {7, 0, 12, 1},   {8, 0, 36, 1},   {9, 0, 16, 1},   {10, 0, 24, 1},  {11, 0, 24, 1},
    {12, 0, 24, 1},  {13, 0, 4, 1},   {14, 0, 4, 1},   {15, 1, 4, 1},   {16, 1, 4, 1},   {17, 0, 4, 1},
    {19, 0, 0, 0},   {20, 0, 0, 0},   {22, 0, 0, 0},   {31, 0, 1, 0},   {32, 0, 36, 1},  {33, 0, 12, 1},
    {34, 0, 12, 1},  {35, 0, 12, 1},  {37, 0, 36, 1},  {38, 0, 12, 1},  {39, 0, 12, 1},  {40, 0, 12, 1},
    {41, 0, 12, 1},  {42, 0, 12, 1},  {43, 0, 4, 1},   {44, 0, 4, 1},   {45, 0, 4, 1},   {48, 13, 12, 0},
    {49, 13, 12, 0}, {50, 13, 12, 0}, {51, 1, 12, 1},  {52, 1, 12, 1},  {53, 1, 12, 1},  {54, 1, 12, 1},
    {55, 1, 12, 1},  {56, 1, 12, 1},  {57, 0, 0, 0},   {58, 0, 0, 0},   {59, 0, 0, 0},   {60, 0, 0, 0},
    {61, 0, 0, 0},   {62, 7, 0, 0},   {63, 0, 7, 1},   {64, 0, 1, 0},   {65, 1, 12, 1},  {66, 1, 12, 1},
    {67, 1, 12, 1},  {68, 0, 0, 0},   {69, 0, 0, 0},   {70, 0, 58, 1},  {71, 0, 58, 1},  {72, 0, 1, 1},
    {73, 16, 0, 0},  {74, 0, 0, 0},   {83, 1, S, 0},   {84, 0, S, 0},   {85, 0, 0, 0},   {86, 0, 0, 0},
    {87, 1, 0, 0},   {93, 0, S, 1},   {94, 0, 8, 1},   {95, 8, 0, 0},   {96, 0, 0, 0},   {97, 0, 0, 0},
    {120, 0, 0, 0},  {126, 0, 2, 0},  {127, 0, S, 0},  {128, 0, 4, 0},  {164, 1, 0, 0},  {165, 1, 0, 0},
    {166, 0, 1, 0},  {167, 0, 0, 0},  {168, 0, 1, 0},  {170, 0, S, 0},  {171, 0, S, 0},  {172, S, 0, 0},
    {173, S, 0, 0},  {174, 0, 0, 0},  {175, 0, 8, 0},  {176, 0, S, 0},  {177, 2, S, 0},  {178, S, 0, 0},
    {179, 8, 0, 0},  {180, 0, 8, 0},  {181, 0, 0, 0},  {200, 0, 2, 1},  {201, 0, 4, 1},  {202, 0, 1, 1},
    {203, 0, 1, 1},  {208, 0, 28, 0}, {209, 0, 0, 0},  {210, 0, 0, 0},  {214, 0, 1, 1},  {215, 0, 16, 1},
    {216, 0, 4, 1},  {217, 0, 1, 1},  {218, 0, 4, 1},  {219, 0, 1, 1},  {221, 20, 0, 0}, {225, 0, 0, 0},
    {226, 0, 0, 0},  {229, 0, 0, 0},  {238, 0, 12, 1}, {250, 0, 1, 1},
};
#undef S

static const struct cmd_info *cmd_find(uint8_t cmd)
{
    for (size_t i = 0; i < sizeof k_cmds / sizeof k_cmds[0]; i++)
        if (k_cmds[i].num == cmd)
            return &k_cmds[i];
    return NULL;
}

int ht_yost3_cmd_param_len(uint8_t cmd)
{
    const struct cmd_info *c = cmd_find(cmd);
    return c ? c->in : -1;
}

int ht_yost3_cmd_out_len(uint8_t cmd)
{
    const struct cmd_info *c = cmd_find(cmd);
    return c ? c->out : -1;
}

int ht_yost3_cmd_streamable(uint8_t cmd)
{
    const struct cmd_info *c = cmd_find(cmd);
    return c && c->stream;
}

uint8_t ht_yost3_checksum(const uint8_t *p, size_t n)
{
    unsigned s = 0;
    for (size_t i = 0; i < n; i++)
        s += p[i];
    return (uint8_t)(s & 0xFF);
}

size_t ht_yost3_encode_command(uint8_t *out, size_t cap, uint8_t start, uint8_t cmd, const uint8_t *params,
                               size_t nparams)
{
    if (!out || (nparams && !params) || (start != HT_YOST3_START_CMD && start != HT_YOST3_START_CMD_HDR))
        return 0;
    size_t len = 2 + nparams + 1;
    if (cap < len)
        return 0;
    out[0] = start;
    out[1] = cmd;
    if (nparams)
        memcpy(out + 2, params, nparams);
    out[len - 1] = ht_yost3_checksum(out + 1, len - 2);
    return len;
}

/* ---- little-endian ---- */
uint16_t ht_yost3_le_u16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
uint32_t ht_yost3_le_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
uint64_t ht_yost3_le_u64(const uint8_t *p) { return (uint64_t)ht_yost3_le_u32(p) | (uint64_t)ht_yost3_le_u32(p + 4) << 32; }
float ht_yost3_le_f32(const uint8_t *p)
{
    uint32_t u = ht_yost3_le_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}
void ht_yost3_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
void ht_yost3_put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}
void ht_yost3_put_u64(uint8_t *p, uint64_t v)
{
    ht_yost3_put_u32(p, (uint32_t)v);
    ht_yost3_put_u32(p + 4, (uint32_t)(v >> 32));
}
void ht_yost3_put_f32(uint8_t *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    ht_yost3_put_u32(p, u);
}

/* ---- header ---- */
static const uint8_t k_field_size[6] = {1, 4, 1, 1, 4, 2};

size_t ht_yost3_header_size(uint8_t bits)
{
    if (bits & ~HT_YOST3_HDR_ALL)
        return 0;
    size_t n = 0;
    for (int b = 0; b < 6; b++)
        if (bits & (1u << b))
            n += k_field_size[b];
    return n;
}

ht_yost3_err ht_yost3_header_decode(uint8_t bits, const uint8_t *p, size_t n, struct ht_yost3_header *h)
{
    if (!p || !h || (bits & ~HT_YOST3_HDR_ALL))
        return HT_YOST3_ERR_ARG;
    if (n < ht_yost3_header_size(bits))
        return HT_YOST3_ERR_SHORT;
    memset(h, 0, sizeof *h);
    h->bits = bits;
    size_t k = 0;
    if (bits & HT_YOST3_HDR_STATUS)
        h->status = (int8_t)p[k++];
    if (bits & HT_YOST3_HDR_TIMESTAMP) {
        h->timestamp_us = ht_yost3_le_u32(p + k);
        k += 4;
    }
    if (bits & HT_YOST3_HDR_ECHO)
        h->echo = p[k++];
    if (bits & HT_YOST3_HDR_CHECKSUM)
        h->checksum = p[k++];
    if (bits & HT_YOST3_HDR_SERIAL) {
        h->serial = ht_yost3_le_u32(p + k);
        k += 4;
    }
    if (bits & HT_YOST3_HDR_LENGTH)
        h->length = ht_yost3_le_u16(p + k);
    return HT_YOST3_OK;
}

size_t ht_yost3_header_encode(const struct ht_yost3_header *h, uint8_t *out, size_t cap)
{
    if (!h || !out || (h->bits & ~HT_YOST3_HDR_ALL) || cap < ht_yost3_header_size(h->bits))
        return 0;
    size_t k = 0;
    if (h->bits & HT_YOST3_HDR_STATUS)
        out[k++] = (uint8_t)h->status;
    if (h->bits & HT_YOST3_HDR_TIMESTAMP) {
        ht_yost3_put_u32(out + k, h->timestamp_us);
        k += 4;
    }
    if (h->bits & HT_YOST3_HDR_ECHO)
        out[k++] = h->echo;
    if (h->bits & HT_YOST3_HDR_CHECKSUM)
        out[k++] = h->checksum;
    if (h->bits & HT_YOST3_HDR_SERIAL) {
        ht_yost3_put_u32(out + k, h->serial);
        k += 4;
    }
    if (h->bits & HT_YOST3_HDR_LENGTH) {
        ht_yost3_put_u16(out + k, h->length);
        k += 2;
    }
    return k;
}

/* ---- settings ---- */
static const struct {
    const char *key;
    enum ht_yost3_type t;
} k_settings[] = {
    {"default", HT_YOST3_T_ACTION},       {"commit", HT_YOST3_T_ACTION},
    {"reboot", HT_YOST3_T_ACTION},        {"serial_number", HT_YOST3_T_U64},
    {"timestamp", HT_YOST3_T_U64},        {"version_firmware", HT_YOST3_T_STR},
    {"version_hardware", HT_YOST3_T_STR}, {"update_rate_sensor", HT_YOST3_T_U32},
    {"header", HT_YOST3_T_U8},            {"header_status", HT_YOST3_T_U8},
    {"header_timestamp", HT_YOST3_T_U8},  {"header_echo", HT_YOST3_T_U8},
    {"header_checksum", HT_YOST3_T_U8},   {"header_serial", HT_YOST3_T_U8},
    {"header_length", HT_YOST3_T_U8},     {"valid_commands", HT_YOST3_T_STR},
    {"pm_mode", HT_YOST3_T_U8},           {"stream_slots", HT_YOST3_T_STR},
    {"stream_interval", HT_YOST3_T_U64},  {"stream_hz", HT_YOST3_T_F32},
    {"stream_duration", HT_YOST3_T_F32},  {"stream_delay", HT_YOST3_T_F32},
    {"stream_mode", HT_YOST3_T_U8},       {"stream_count", HT_YOST3_T_U64},
    {"streamable_commands", HT_YOST3_T_STR}, {"debug_mode", HT_YOST3_T_U8},
    {"axis_order", HT_YOST3_T_STR},       {"axis_order_c", HT_YOST3_T_STR},
    {"axis_offset_enabled", HT_YOST3_T_U8}, {"euler_order", HT_YOST3_T_STR},
    {"filter_mode", HT_YOST3_T_U8},       {"valid_accels", HT_YOST3_T_STR},
    {"valid_gyros", HT_YOST3_T_STR},      {"valid_mags", HT_YOST3_T_STR},
    {"valid_baros", HT_YOST3_T_STR},      {"valid_components", HT_YOST3_T_STR},
    {"primary_accel", HT_YOST3_T_STR},    {"primary_gyro", HT_YOST3_T_STR},
    {"primary_mag", HT_YOST3_T_STR},      {"odr_all", HT_YOST3_T_U32},
    {"odr_accel", HT_YOST3_T_U32},        {"odr_gyro", HT_YOST3_T_U32},
    {"odr_mag", HT_YOST3_T_U32},          {"odr_baro", HT_YOST3_T_U32},
};

enum ht_yost3_type ht_yost3_setting_type(const char *key)
{
    if (!key)
        return HT_YOST3_T_UNKNOWN;
    for (size_t i = 0; i < sizeof k_settings / sizeof k_settings[0]; i++)
        if (strcmp(k_settings[i].key, key) == 0)
            return k_settings[i].t;
    return HT_YOST3_T_UNKNOWN;
}

int ht_yost3_type_size(enum ht_yost3_type t)
{
    switch (t) {
    case HT_YOST3_T_U8: return 1;
    case HT_YOST3_T_U32: case HT_YOST3_T_F32: return 4;
    case HT_YOST3_T_U64: return 8;
    case HT_YOST3_T_ACTION: return 0;
    case HT_YOST3_T_STR: case HT_YOST3_T_UNKNOWN: break;
    }
    return -1;
}

static void put_bytes(struct ht_yost3_build *b, const void *p, size_t n)
{
    if (b->failed || b->cap - b->n < n) {
        b->failed = 1;
        return;
    }
    memcpy(b->out + b->n, p, n);
    b->n += n;
}

static void add_key(struct ht_yost3_build *b, const char *key)
{
    size_t kl = key ? strlen(key) : 0;
    if (!kl || kl > HT_YOST3_KEY_MAX || strpbrk(key, " :;")) {
        b->failed = 1;
        return;
    }
    if (b->keys)
        put_bytes(b, ";", 1);
    put_bytes(b, key, kl + 1); /* with its NUL */
    b->keys++;
}

void ht_yost3_build_begin(struct ht_yost3_build *b, uint8_t *out, size_t cap, int start)
{
    memset(b, 0, sizeof *b);
    b->out = out;
    b->cap = out ? cap : 0;
    if (start == HT_YOST3_START_WRITE || start == HT_YOST3_START_WRITE_ID) {
        uint8_t s = (uint8_t)start;
        put_bytes(b, &s, 1);
    } else if (start == HT_YOST3_BUILD_READ_REPLY_ID) {
        uint8_t id[4];
        ht_yost3_put_u32(id, HT_YOST3_READ_ID);
        put_bytes(b, id, 4);
    } else if (start != HT_YOST3_BUILD_READ_REPLY) {
        b->failed = 1;
    }
    b->body = b->n;
}

void ht_yost3_build_u(struct ht_yost3_build *b, const char *key, enum ht_yost3_type t, uint64_t v)
{
    uint8_t p[8];
    int n = ht_yost3_type_size(t);
    if (t == HT_YOST3_T_F32 || n <= 0 || (n < 8 && v >> (8 * n))) {
        b->failed = 1;
        return;
    }
    add_key(b, key);
    ht_yost3_put_u64(p, v);
    put_bytes(b, p, (size_t)n);
}

void ht_yost3_build_f32(struct ht_yost3_build *b, const char *key, float v)
{
    uint8_t p[4];
    add_key(b, key);
    ht_yost3_put_f32(p, v);
    put_bytes(b, p, 4);
}

void ht_yost3_build_str(struct ht_yost3_build *b, const char *key, const char *v)
{
    if (!v || strlen(v) > HT_YOST3_STR_MAX) {
        b->failed = 1;
        return;
    }
    add_key(b, key);
    put_bytes(b, v, strlen(v) + 1);
}

void ht_yost3_build_action(struct ht_yost3_build *b, const char *key)
{
    add_key(b, key);
}

void ht_yost3_build_key_error(struct ht_yost3_build *b)
{
    if (b->keys)
        put_bytes(b, ";", 1);
    put_bytes(b, "<KEY_ERROR>", 12);
    b->keys++;
}

size_t ht_yost3_build_end(struct ht_yost3_build *b)
{
    if (!b->keys)
        b->failed = 1;
    put_bytes(b, "", 1); /* the terminator */
    if (b->failed)
        return 0;
    uint8_t c = ht_yost3_checksum(b->out + b->body, b->n - b->body);
    put_bytes(b, &c, 1);
    return b->failed ? 0 : b->n;
}

size_t ht_yost3_encode_read(uint8_t *out, size_t cap, uint8_t start, const char *keys)
{
    if (!out || !keys || (start != HT_YOST3_START_READ && start != HT_YOST3_START_READ_ID))
        return 0;
    size_t kl = strlen(keys);
    if (!kl || kl + 3 > cap || memchr(keys, ' ', kl))
        return 0;
    out[0] = start;
    memcpy(out + 1, keys, kl);
    out[1 + kl] = 0;
    out[2 + kl] = ht_yost3_checksum((const uint8_t *)keys, kl);
    return kl + 3;
}

ht_yost3_err ht_yost3_parse_read(const uint8_t *p, size_t n, char *keys, size_t cap, size_t *used)
{
    if (!p || !keys || cap < 2 || !used)
        return HT_YOST3_ERR_ARG;
    if (!n)
        return HT_YOST3_ERR_SHORT;
    if (p[0] != HT_YOST3_START_READ && p[0] != HT_YOST3_START_READ_ID)
        return HT_YOST3_ERR_PROTO;
    size_t i = 1;
    while (i < n && p[i] != 0) {
        if (i - 1 >= cap - 1 || p[i] < 0x20 || p[i] > 0x7E)
            return HT_YOST3_ERR_PROTO; /* too long or not text: no read request */
        i++;
    }
    if (i + 1 >= n)
        return HT_YOST3_ERR_SHORT;
    size_t kl = i - 1;
    if (!kl)
        return HT_YOST3_ERR_PROTO;
    if (ht_yost3_checksum(p + 1, kl) != p[i + 1])
        return HT_YOST3_ERR_CHECKSUM;
    memcpy(keys, p + 1, kl);
    keys[kl] = 0;
    *used = i + 2;
    return HT_YOST3_OK;
}

/* An entry's value of type e->type at p[*i]: e filled, *i past it. */
static ht_yost3_err parse_value(const uint8_t *p, size_t n, size_t *i, struct ht_yost3_kv *e)
{
    enum ht_yost3_type t = e->type;
    if (t == HT_YOST3_T_STR) {
        size_t s0 = *i, j = *i;
        while (j < n && p[j] != 0) {
            if (j - s0 >= HT_YOST3_STR_MAX)
                return HT_YOST3_ERR_PROTO;
            j++;
        }
        if (j >= n)
            return HT_YOST3_ERR_SHORT;
        e->str = (const char *)p + s0;
        e->str_len = j - s0;
        *i = j + 1;
        return HT_YOST3_OK;
    }
    size_t vs = (size_t)ht_yost3_type_size(t);
    if (n - *i < vs)
        return HT_YOST3_ERR_SHORT;
    if (t == HT_YOST3_T_F32)
        e->f = ht_yost3_le_f32(p + *i);
    else if (t == HT_YOST3_T_U8)
        e->u = p[*i];
    else if (t == HT_YOST3_T_U32)
        e->u = ht_yost3_le_u32(p + *i);
    else if (t == HT_YOST3_T_U64)
        e->u = ht_yost3_le_u64(p + *i);
    *i += vs;
    return HT_YOST3_OK;
}

/* unknown: what a key the table does not know means (PROTO in a reply: damage, for the device
 * answers <KEY_ERROR> to a key it does not know; KEY in a write request: the host asked for a
 * setting the device does not store) */
static ht_yost3_err parse_kv(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                             size_t *used, ht_yost3_err unknown)
{
    if (!p || !n_kv || !used || (max && !kv))
        return HT_YOST3_ERR_ARG;
    size_t i = 0, cnt = 0;
    int key_error = 0;
    *n_kv = 0;
    for (;;) {
        /* the key */
        size_t k0 = i;
        while (i < n && p[i] != 0) {
            if (i - k0 >= HT_YOST3_KEY_MAX + 2 || p[i] < 0x20 || p[i] > 0x7E)
                return HT_YOST3_ERR_PROTO;
            i++;
        }
        if (i >= n)
            return HT_YOST3_ERR_SHORT;
        size_t kl = i - k0;
        i++; /* the NUL */
        char key[HT_YOST3_KEY_MAX + 14];
        if (!kl || kl > sizeof key - 1)
            return HT_YOST3_ERR_PROTO;
        memcpy(key, p + k0, kl);
        key[kl] = 0;
        if (strcmp(key, "<KEY_ERROR>") == 0) {
            /* the device's answer to a key it does not know: no value; the rest of the frame and its
             * checksum are still checked (a damaged frame is no refusal by the device) */
            key_error = 1;
        } else {
            if (kl > HT_YOST3_KEY_MAX || strpbrk(key, " :;"))
                return HT_YOST3_ERR_PROTO;
            enum ht_yost3_type t = ht_yost3_setting_type(key);
            if (t == HT_YOST3_T_UNKNOWN)
                return unknown; /* its value cannot be sized */
            if (cnt >= max)
                return HT_YOST3_ERR_PROTO;
            struct ht_yost3_kv *e = &kv[cnt];
            memset(e, 0, sizeof *e);
            memcpy(e->key, key, kl + 1);
            e->type = t;
            ht_yost3_err ve = parse_value(p, n, &i, e);
            if (ve != HT_YOST3_OK)
                return ve;
            cnt++;
        }
        /* the separator */
        if (i >= n)
            return HT_YOST3_ERR_SHORT;
        uint8_t sep = p[i++];
        if (sep == 0)
            break;
        if (sep != ';')
            return HT_YOST3_ERR_PROTO;
    }
    if (i >= n)
        return HT_YOST3_ERR_SHORT;
    if (ht_yost3_checksum(p, i) != p[i])
        return HT_YOST3_ERR_CHECKSUM;
    *n_kv = cnt;
    *used = i + 1;
    return key_error ? HT_YOST3_ERR_KEY : HT_YOST3_OK;
}

ht_yost3_err ht_yost3_parse_kv(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                               size_t *used)
{
    return parse_kv(p, n, kv, max, n_kv, used, HT_YOST3_ERR_PROTO);
}

ht_yost3_err ht_yost3_parse_read_reply(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                                       size_t *used)
{
    if (!p || !used)
        return HT_YOST3_ERR_ARG;
    if (n < 4)
        return HT_YOST3_ERR_SHORT;
    if (ht_yost3_le_u32(p) != HT_YOST3_READ_ID)
        return HT_YOST3_ERR_PROTO;
    ht_yost3_err e = ht_yost3_parse_kv(p + 4, n - 4, kv, max, n_kv, used);
    if (e == HT_YOST3_OK || e == HT_YOST3_ERR_KEY) /* KEY: an intact frame, *used its length */
        *used += 4;
    return e;
}

ht_yost3_err ht_yost3_parse_write(const uint8_t *p, size_t n, struct ht_yost3_kv *kv, size_t max, size_t *n_kv,
                                  size_t *used)
{
    if (!p || !used)
        return HT_YOST3_ERR_ARG;
    if (!n)
        return HT_YOST3_ERR_SHORT;
    if (p[0] != HT_YOST3_START_WRITE && p[0] != HT_YOST3_START_WRITE_ID)
        return HT_YOST3_ERR_PROTO;
    ht_yost3_err e = parse_kv(p + 1, n - 1, kv, max, n_kv, used, HT_YOST3_ERR_KEY);
    if (e == HT_YOST3_OK)
        *used += 1;
    return e;
}

size_t ht_yost3_encode_write_reply(uint8_t *out, size_t cap, int with_id, uint8_t err, uint8_t n_ok)
{
    size_t k = with_id ? 4 : 0;
    if (!out || cap < k + 3)
        return 0;
    if (with_id)
        ht_yost3_put_u32(out, HT_YOST3_WRITE_ID);
    out[k] = err;
    out[k + 1] = n_ok;
    out[k + 2] = (uint8_t)(err + n_ok);
    return k + 3;
}

ht_yost3_err ht_yost3_parse_write_reply(const uint8_t *p, size_t n, int with_id, unsigned n_keys, uint8_t *err,
                                        uint8_t *n_ok, size_t *used)
{
    if (!p || !err || !n_ok || !used)
        return HT_YOST3_ERR_ARG;
    size_t k = with_id ? 4 : 0;
    if (n < k + 3)
        return HT_YOST3_ERR_SHORT;
    if (with_id && ht_yost3_le_u32(p) != HT_YOST3_WRITE_ID)
        return HT_YOST3_ERR_PROTO;
    uint8_t e = p[k], ok = p[k + 1];
    if ((uint8_t)(e + ok) != p[k + 2])
        return HT_YOST3_ERR_CHECKSUM;
    if (ok > n_keys || (e == 0 && ok != n_keys) || (e != 0 && ok >= n_keys))
        return HT_YOST3_ERR_PROTO;
    *err = e;
    *n_ok = ok;
    *used = k + 3;
    return e ? HT_YOST3_ERR_REFUSED : HT_YOST3_OK;
}

/* ---- slots ---- */
void ht_yost3_slots_clear(struct ht_yost3_slots *s)
{
    memset(s->cmd, HT_YOST3_SLOT_EMPTY, sizeof s->cmd);
    for (int i = 0; i < HT_YOST3_SLOTS; i++)
        s->param[i] = -1;
}

void ht_yost3_slots_driver(struct ht_yost3_slots *s)
{
    ht_yost3_slots_clear(s);
    s->cmd[0] = HT_YOST3_CMD_CORRECTED_GYRO;
    s->cmd[1] = HT_YOST3_CMD_CORRECTED_ACCEL;
    s->cmd[2] = HT_YOST3_CMD_CORRECTED_MAG;
    s->cmd[3] = HT_YOST3_CMD_CONFIDENCE;
    s->cmd[4] = HT_YOST3_CMD_TARED_QUAT;
    s->cmd[5] = HT_YOST3_CMD_GET_TIMESTAMP;
}

/* a decimal 0..255 at *p up to one of the stop characters; advances *p */
static int parse_u8(const char **p, const char *stops)
{
    const char *s = *p;
    int v = 0, nd = 0;
    while (*s == ' ')
        s++;
    while (*s >= '0' && *s <= '9') {
        v = v * 10 + (*s - '0');
        if (++nd > 3 || v > 255)
            return -1;
        s++;
    }
    while (*s == ' ')
        s++;
    if (!nd || !strchr(stops, *s))
        return -1;
    *p = s;
    return v;
}

ht_yost3_err ht_yost3_slots_parse(struct ht_yost3_slots *s, const char *text)
{
    if (!s || !text)
        return HT_YOST3_ERR_ARG;
    struct ht_yost3_slots t;
    ht_yost3_slots_clear(&t);
    const char *p = text;
    int i = 0;
    if (!*p)
        return HT_YOST3_ERR_PROTO;
    for (;;) {
        if (i >= HT_YOST3_SLOTS)
            return HT_YOST3_ERR_PROTO;
        int c = parse_u8(&p, ",:");
        if (c < 0)
            return HT_YOST3_ERR_PROTO;
        int param = -1;
        if (*p == ':') {
            p++;
            param = parse_u8(&p, ",");
            if (param < 0)
                return HT_YOST3_ERR_PROTO;
        }
        if (c != HT_YOST3_SLOT_EMPTY) {
            if (!ht_yost3_cmd_streamable((uint8_t)c))
                return HT_YOST3_ERR_PROTO;
            int in = ht_yost3_cmd_param_len((uint8_t)c);
            if ((in == 1) != (param >= 0))
                return HT_YOST3_ERR_PROTO;
        } else if (param >= 0) {
            return HT_YOST3_ERR_PROTO;
        }
        t.cmd[i] = (uint8_t)c;
        t.param[i] = (int16_t)param;
        i++;
        if (!*p)
            break;
        p++; /* ',' */
    }
    *s = t;
    return HT_YOST3_OK;
}

size_t ht_yost3_slots_format(const struct ht_yost3_slots *s, char *out, size_t cap)
{
    if (!s || !out || !cap)
        return 0;
    size_t k = 0;
    for (int i = 0; i < HT_YOST3_SLOTS; i++) {
        int w;
        if (s->cmd[i] != HT_YOST3_SLOT_EMPTY && s->param[i] >= 0)
            w = snprintf(out + k, cap - k, "%s%u:%d", i ? "," : "", s->cmd[i], s->param[i]);
        else
            w = snprintf(out + k, cap - k, "%s%u", i ? "," : "", s->cmd[i]);
        if (w < 0 || (size_t)w >= cap - k)
            return 0;
        k += (size_t)w;
    }
    return k;
}

int ht_yost3_slots_data_len(const struct ht_yost3_slots *s)
{
    int n = 0;
    for (int i = 0; i < HT_YOST3_SLOTS; i++) {
        if (s->cmd[i] == HT_YOST3_SLOT_EMPTY)
            continue;
        int l = ht_yost3_cmd_out_len(s->cmd[i]);
        if (l < 0 || !ht_yost3_cmd_streamable(s->cmd[i]))
            return -1;
        n += l;
    }
    return n;
}

static void get3(const uint8_t *p, float v[3])
{
    for (int j = 0; j < 3; j++)
        v[j] = ht_yost3_le_f32(p + 4 * j);
}
static void put3(uint8_t *p, const float v[3])
{
    for (int j = 0; j < 3; j++)
        ht_yost3_put_f32(p + 4 * j, v[j]);
}

ht_yost3_err ht_yost3_decode_slots(const struct ht_yost3_slots *s, const uint8_t *data, size_t n,
                                   struct ht_yost3_data *out)
{
    if (!s || !out || (n && !data))
        return HT_YOST3_ERR_ARG;
    int total = ht_yost3_slots_data_len(s);
    if (total < 0 || (size_t)total != n)
        return HT_YOST3_ERR_PROTO;
    memset(out, 0, sizeof *out);
    size_t k = 0;
    for (int i = 0; i < HT_YOST3_SLOTS; i++) {
        uint8_t c = s->cmd[i];
        if (c == HT_YOST3_SLOT_EMPTY)
            continue;
        const uint8_t *p = data + k;
        switch (c) {
        case HT_YOST3_CMD_CORRECTED_ALL:
            get3(p, out->gyro_rad_s);
            get3(p + 12, out->accel_g);
            get3(p + 24, out->mag_gauss);
            out->has_gyro = out->has_accel = out->has_mag = 1;
            break;
        case HT_YOST3_CMD_CORRECTED_GYRO: get3(p, out->gyro_rad_s); out->has_gyro = 1; break;
        case HT_YOST3_CMD_CORRECTED_ACCEL: get3(p, out->accel_g); out->has_accel = 1; break;
        case HT_YOST3_CMD_CORRECTED_MAG: get3(p, out->mag_gauss); out->has_mag = 1; break;
        case HT_YOST3_CMD_TARED_QUAT:
            for (int j = 0; j < 4; j++)
                out->quat_xyzw[j] = ht_yost3_le_f32(p + 4 * j);
            out->has_quat = 1;
            break;
        case HT_YOST3_CMD_CONFIDENCE: out->confidence = ht_yost3_le_f32(p); out->has_confidence = 1; break;
        case HT_YOST3_CMD_GET_TIMESTAMP: out->timestamp_us = ht_yost3_le_u64(p); out->has_timestamp = 1; break;
        default: break; /* other slot data is skipped */
        }
        k += (size_t)ht_yost3_cmd_out_len(c);
    }
    return HT_YOST3_OK;
}

size_t ht_yost3_encode_slots(const struct ht_yost3_slots *s, const struct ht_yost3_data *d, uint8_t *out, size_t cap)
{
    if (!s || !d || !out)
        return 0;
    int total = ht_yost3_slots_data_len(s);
    if (total < 0 || (size_t)total > cap)
        return 0;
    memset(out, 0, (size_t)total);
    size_t k = 0;
    for (int i = 0; i < HT_YOST3_SLOTS; i++) {
        uint8_t c = s->cmd[i];
        if (c == HT_YOST3_SLOT_EMPTY)
            continue;
        uint8_t *p = out + k;
        switch (c) {
        case HT_YOST3_CMD_CORRECTED_ALL:
            put3(p, d->gyro_rad_s);
            put3(p + 12, d->accel_g);
            put3(p + 24, d->mag_gauss);
            break;
        case HT_YOST3_CMD_CORRECTED_GYRO: put3(p, d->gyro_rad_s); break;
        case HT_YOST3_CMD_CORRECTED_ACCEL: put3(p, d->accel_g); break;
        case HT_YOST3_CMD_CORRECTED_MAG: put3(p, d->mag_gauss); break;
        case HT_YOST3_CMD_TARED_QUAT:
            for (int j = 0; j < 4; j++)
                ht_yost3_put_f32(p + 4 * j, d->quat_xyzw[j]);
            break;
        case HT_YOST3_CMD_CONFIDENCE: ht_yost3_put_f32(p, d->confidence); break;
        case HT_YOST3_CMD_GET_TIMESTAMP: ht_yost3_put_u64(p, d->timestamp_us); break;
        default: break;
        }
        k += (size_t)ht_yost3_cmd_out_len(c);
    }
    return k;
}

/* ---- axis_order ---- */
ht_yost3_err ht_yost3_axes_parse(const char *order, struct ht_yost3_axes *a)
{
    if (!order || !a)
        return HT_YOST3_ERR_ARG;
    struct ht_yost3_axes t;
    int seen = 0, k = 0;
    const char *p = order;
    while (*p && k < 3) {
        int neg = *p == '-';
        if (neg)
            p++;
        int c = *p | 0x20; /* lower case */
        int ax = c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
        if (ax < 0 || (seen & (1 << ax)))
            return HT_YOST3_ERR_PROTO;
        seen |= 1 << ax;
        t.map[k] = (int8_t)ax;
        t.sign[k] = (int8_t)(neg ? -1 : 1);
        k++;
        p++;
    }
    if (k != 3 || *p)
        return HT_YOST3_ERR_PROTO;
    int inversions = (t.map[0] > t.map[1]) + (t.map[0] > t.map[2]) + (t.map[1] > t.map[2]);
    t.det = (int8_t)((inversions % 2 ? -1 : 1) * t.sign[0] * t.sign[1] * t.sign[2]);
    *a = t;
    return HT_YOST3_OK;
}

void ht_yost3_axes_from_natural(const struct ht_yost3_axes *a, const float in[3], int pseudo, float out[3])
{
    float v[3];
    for (int i = 0; i < 3; i++)
        v[i] = (float)(a->sign[i] * (pseudo ? a->det : 1)) * in[a->map[i]];
    memcpy(out, v, sizeof v);
}

void ht_yost3_axes_to_natural(const struct ht_yost3_axes *a, const float in[3], int pseudo, float out[3])
{
    float v[3];
    for (int i = 0; i < 3; i++)
        v[a->map[i]] = (float)(a->sign[i] * (pseudo ? a->det : 1)) * in[i];
    memcpy(out, v, sizeof v);
}

void ht_yost3_data_to_natural(const struct ht_yost3_axes *a, struct ht_yost3_data *d)
{
    ht_yost3_axes_to_natural(a, d->gyro_rad_s, 1, d->gyro_rad_s);
    ht_yost3_axes_to_natural(a, d->accel_g, 0, d->accel_g);
    ht_yost3_axes_to_natural(a, d->mag_gauss, 0, d->mag_gauss);
    ht_yost3_axes_to_natural(a, d->quat_xyzw, 1, d->quat_xyzw);
}

/* ---- framer ---- */
ht_yost3_err ht_yost3_framer_init(struct ht_yost3_framer *f, uint8_t bits, int expect_stream_len)
{
    if (!f || (bits & HT_YOST3_HDR_REQUIRED) != HT_YOST3_HDR_REQUIRED || (bits & ~HT_YOST3_HDR_ALL) ||
        expect_stream_len > HT_YOST3_FRAME_MAX)
        return HT_YOST3_ERR_ARG;
    memset(f, 0, sizeof *f);
    f->bits = bits;
    f->hdr = ht_yost3_header_size(bits);
    f->expect_stream_len = expect_stream_len;
    f->in_sync = 1;
    return HT_YOST3_OK;
}

void ht_yost3_framer_reset(struct ht_yost3_framer *f)
{
    f->n = 0;
    f->consumed = 0;
    f->in_sync = 1;
}

static void drop(struct ht_yost3_framer *f, size_t k)
{
    memmove(f->buf, f->buf + k, f->n - k);
    f->n -= k;
}

size_t ht_yost3_framer_feed(struct ht_yost3_framer *f, const uint8_t *p, size_t n)
{
    if (f->consumed) {
        drop(f, f->consumed);
        f->consumed = 0;
    }
    size_t room = sizeof f->buf - f->n;
    size_t k = n < room ? n : room;
    if (k)
        memcpy(f->buf + f->n, p, k);
    f->n += k;
    return k;
}

static void slide(struct ht_yost3_framer *f)
{
    if (f->in_sync) {
        f->resyncs++;
        f->in_sync = 0;
    }
    f->bytes_dropped++;
    drop(f, 1);
}

void ht_yost3_framer_reject(struct ht_yost3_framer *f)
{
    if (!f->consumed)
        return;
    f->consumed = 0;
    f->frames--;
    f->in_sync = 1; /* the slide counts a resync */
    slide(f);
}

int ht_yost3_framer_next(struct ht_yost3_framer *f, struct ht_yost3_frame *out)
{
    if (f->consumed) {
        drop(f, f->consumed);
        f->consumed = 0;
    }
    while (f->n >= f->hdr) {
        struct ht_yost3_header h;
        ht_yost3_header_decode(f->bits, f->buf, f->n, &h);
        int streaming = f->expect_stream_len >= 0;
        int stream_pkt = h.echo == HT_YOST3_ECHO_STREAM;
        if (h.length > HT_YOST3_FRAME_MAX || (streaming && stream_pkt && h.length != f->expect_stream_len)) {
            f->length_errors++;
            slide(f);
            continue;
        }
        /* while streaming only packets and the bare start/stop replies are expected */
        if (streaming && !stream_pkt &&
            !(h.length == 0 && (h.echo == HT_YOST3_CMD_START_STREAM || h.echo == HT_YOST3_CMD_STOP_STREAM))) {
            slide(f);
            continue;
        }
        if (f->n < f->hdr + h.length)
            return 0;
        const uint8_t *data = f->buf + f->hdr;
        if (ht_yost3_checksum(data, h.length) != h.checksum) {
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

/* ---- probe lines ---- */
enum ht_yost3_line ht_yost3_classify_line(const char *line, size_t n)
{
    if (!line)
        return HT_YOST3_LINE_OTHER;
    while (n && (line[n - 1] == '\n' || line[n - 1] == '\r'))
        n--;
    if (!n)
        return HT_YOST3_LINE_OTHER;
    for (size_t i = 0; i < n; i++)
        if ((unsigned char)line[i] < 0x20 || (unsigned char)line[i] > 0x7E)
            return HT_YOST3_LINE_OTHER;
    if (n == 2 && memcmp(line, "OK", 2) == 0)
        return HT_YOST3_LINE_BOOTLOADER;
    size_t d = 0;
    while (d < n && line[d] >= '0' && line[d] <= '9')
        d++;
    if (d && d <= 20 && n - d >= 7 && memcmp(line + d, " Level:", 7) == 0)
        return HT_YOST3_LINE_DEBUG;
    /* entries separated by ';': each <KEY_ERROR> or key=value with a key free of " :;" */
    size_t i = 0;
    while (i <= n) {
        size_t j = i;
        while (j < n && line[j] != ';')
            j++;
        size_t el = j - i;
        const char *e = line + i;
        if (!(el == 11 && memcmp(e, "<KEY_ERROR>", 11) == 0)) {
            const char *eq = memchr(e, '=', el);
            if (!eq || eq == e)
                return HT_YOST3_LINE_OTHER;
            for (const char *c = e; c < eq; c++)
                if (*c == ' ' || *c == ':' || *c == '=')
                    return HT_YOST3_LINE_OTHER;
        }
        i = j + 1;
    }
    return HT_YOST3_LINE_FIRMWARE;
}

int ht_yost3_usb_serial_is_v3(const char *s)
{
    if (!s || strlen(s) != 16)
        return 0;
    for (int i = 0; i < 16; i++) {
        char c = s[i];
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')))
            return 0;
    }
    return 1;
}

int ht_yost3_usb_port_generation(uint16_t vid, uint16_t pid, const char *iserial)
{
    int g = ht_yost3_usb_generation(vid, pid);
    if (g < 0)
        return 0;
    if (g == 0 && ht_yost3_usb_serial_is_v3(iserial))
        return 3; /* a 3.x unit in its bootloader still has its 16-digit serial */
    return g;
}

int ht_yost3_usb_generation(uint16_t vid, uint16_t pid)
{
    if (vid != HT_YOST3_USB_VID)
        return -1;
    if (pid == 0x1000)
        return 0;
    if ((pid & 0x3000) == 0x3000)
        return 3;
    switch (pid) {
    case 0x1010: case 0x1020: case 0x1030: case 0x1040: case 0x1050: case 0x1060: case 0x1080: case 0x1090:
    case 0x1100:
        return 2;
    default: return -1;
    }
}
