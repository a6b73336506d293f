#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ht_filter.h"
#include "ht_lcm.h"
#include "yost_baud.h"

void ht_session_cfg_default(struct ht_session_cfg *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->log_dir, sizeof c->log_dir, "out/sessions");
    snprintf(c->modes, sizeof c->modes, "robust,gmv");
    c->flush_ms = 100;
    c->diag_every = 10;
    c->viewer_port = 8642;
    snprintf(c->filter_io, sizeof c->filter_io, "auto");
    c->filter_batch_us = 1000;
    snprintf(c->logger_io, sizeof c->logger_io, "auto");
    snprintf(c->hand_io, sizeof c->hand_io, "auto");
    snprintf(c->hand_model, sizeof c->hand_model, "custom");
    snprintf(c->hand_heading, sizeof c->hand_heading, "constraint");
}

/* ---------------------------------------------------------------- errors */

/* Every error goes on its own line of msg; the last 96 bytes are kept for the line that says how
 * many did not fit. */
struct errs {
    char *msg;
    size_t cap, used;
    const char *path;
    int n, dropped;
};

static void err(struct errs *e, int line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void err(struct errs *e, int line, const char *fmt, ...)
{
    e->n++;
    char buf[1024];
    int k = line > 0 ? snprintf(buf, sizeof buf, "%s:%d: ", e->path, line) : snprintf(buf, sizeof buf, "%s: ", e->path);
    if (k < 0 || (size_t)k >= sizeof buf)
        k = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + k, sizeof buf - (size_t)k, fmt, ap);
    va_end(ap);
    size_t len = strlen(buf), reserve = 96;
    if (!e->msg || e->cap <= reserve || e->used + len + 2 > e->cap - reserve) {
        e->dropped++;
        return;
    }
    if (e->used)
        e->msg[e->used++] = '\n';
    memcpy(e->msg + e->used, buf, len + 1);
    e->used += len;
}

static int finish(struct errs *e)
{
    if (e->dropped && e->msg && e->cap > e->used + 2)
        snprintf(e->msg + e->used, e->cap - e->used, "%s%s: %d more error%s not shown", e->used ? "\n" : "", e->path,
                 e->dropped, e->dropped == 1 ? "" : "s");
    return e->n;
}

/* ---------------------------------------------------------------- values */

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = 0;
    return s;
}

static int num(const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (end == v || *end || errno || !(d >= lo && d <= hi))
        return -1;
    *out = d;
    return 0;
}

static int whole(const char *v, double lo, double hi, double *out)
{
    return num(v, lo, hi, out) == 0 && *out == floor(*out) ? 0 : -1;
}

static int valid_name(const char *s)
{
    if (!*s || strlen(s) > 40)
        return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_')
            return 0;
    return 1;
}

static int io_mode(const char *v) { return strcmp(v, "auto") == 0 || strcmp(v, "batched") == 0 || strcmp(v, "lcm") == 0; }

/* The list as ht-filter --modes takes it (no spaces, each mode once, "all" alone), into out;
 * -1 with the reason in why. */
static int parse_modes(const char *v, char *out, size_t outlen, char *why, size_t whylen)
{
    char buf[256];
    if (strlen(v) >= sizeof buf) {
        snprintf(why, whylen, "list too long");
        return -1;
    }
    memcpy(buf, v, strlen(v) + 1);
    int seen[HT_MODE_COUNT_] = {0}, count = 0, all = 0;
    size_t used = 0;
    out[0] = 0;
    char *p = buf;
    for (;;) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = 0;
        char *t = trim(p);
        ht_filter_mode m;
        if (!*t) {
            snprintf(why, whylen, "empty mode in the list '%s' (a comma too many?)", v);
            return -1;
        }
        if (strcmp(t, "all") == 0) {
            all = 1;
        } else if (ht_filter_mode_parse(t, &m) != 0) {
            snprintf(why, whylen, "unknown filter mode '%s' (gmv, gmv-d, gmvdmk, gyro, robust, all)", t);
            return -1;
        } else if (seen[m]) {
            snprintf(why, whylen, "filter mode '%s' listed twice", t);
            return -1;
        } else {
            seen[m] = 1;
        }
        count++;
        if (all && count > 1) {
            snprintf(why, whylen, "'all' already lists every mode: give it alone or list the modes");
            return -1;
        }
        int k = snprintf(out + used, outlen - used, "%s%s", used ? "," : "", t);
        if (k < 0 || (size_t)k >= outlen - used) {
            snprintf(why, whylen, "list too long (at most %zu characters)", outlen - 1);
            return -1;
        }
        used += (size_t)k;
        if (!comma)
            break;
        p = comma + 1;
    }
    return 0;
}

/* ---------------------------------------------------------------- keys */

enum { S_LOG_DIR, S_MODES, S_LCM_URL, S_ROTATE_MB, S_ROTATE_S, S_DURATION_S, S_FLUSH_MS, S_DIAG_EVERY, S_VIEWER_PORT,
       S_FILTER_IO, S_FILTER_BATCH_US, S_LOGGER_IO, S_HAND_IO, S_N };
static const char *const session_keys[S_N] = {"log_dir",    "modes",       "lcm_url",   "rotate_mb",
                                              "rotate_s",   "duration_s",  "flush_ms",  "diag_every",
                                              "viewer_port", "filter_io", "filter_batch_us", "logger_io",
                                              "hand_io"};
#define SESSION_KNOWN                                                                                                   \
    "log_dir modes lcm_url rotate_mb rotate_s duration_s flush_ms diag_every viewer_port filter_io filter_batch_us "     \
    "logger_io hand_io"
enum { K_PORT, K_SERIAL, K_RATE_HZ, K_BAUD, K_EMU_SOURCE, K_EMU_SEED, K_EMU_PHASE, K_PROTOCOL, K_DONGLE, K_ID, K_N };
static const char *const sensor_keys[K_N] = {"port", "serial", "rate_hz", "baud", "emulator_source", "emulator_seed",
                                             "emulator_phase_s", "protocol", "dongle", "id"};
#define SENSOR_KNOWN "port serial rate_hz baud emulator_source emulator_seed emulator_phase_s protocol dongle id"
/* the keys of a [dongle NAME] section */
#define DONGLE_KNOWN "port serial rate_hz baud emulator_seed emulator_phase_s"
static int dongle_key(int k)
{
    return k == K_PORT || k == K_SERIAL || k == K_RATE_HZ || k == K_BAUD || k == K_EMU_SEED || k == K_EMU_PHASE;
}

/* A wireless sensor's id: a logical id 0..14 (decimal), or a serial number 0x + 1..8 hex digits (not 0).
 * *lid: the logical id, or -1 for a serial. 0, or -1. */
static int parse_wl_id(const char *v, int *lid)
{
    char *end;
    errno = 0;
    if (v[0] == '0' && (v[1] == 'x' || v[1] == 'X')) {
        if (!isxdigit((unsigned char)v[2]) || strlen(v + 2) > 8)
            return -1;
        unsigned long long u = strtoull(v + 2, &end, 16);
        if (*end || errno || u == 0)
            return -1;
        *lid = -1;
        return 0;
    }
    if (!isdigit((unsigned char)v[0]))
        return -1;
    long l = strtol(v, &end, 10);
    if (*end || errno || l < 0 || l > 14)
        return -1;
    *lid = (int)l;
    return 0;
}

enum { G_PARENT, G_SENSOR, G_JOINT, G_LENGTH, G_N };
static const char *const segment_keys[G_N] = {"parent", "sensor", "joint", "length_m"};
#define SEGMENT_KNOWN "parent sensor joint length_m"
enum { H_MODEL, H_HEADING, H_N };
static const char *const hand_keys[H_N] = {"model", "heading"};
#define HAND_KNOWN "model heading"

static int key_index(const char *const *keys, int n, const char *key)
{
    for (int i = 0; i < n; i++)
        if (strcmp(keys[i], key) == 0)
            return i;
    return -1;
}

/* Copies a string value; an error (not a silent truncation) if it does not fit. */
static int str_value(struct errs *e, int line, const char *sec, const char *key, const char *val, char *dst, size_t n)
{
    size_t len = strlen(val);
    if (len >= n) {
        err(e, line, "%s %s: too long (%zu characters, at most %zu)", sec, key, len, n - 1);
        return -1;
    }
    memcpy(dst, val, len + 1);
    return 0;
}

static void session_key(struct ht_session_cfg *c, struct errs *e, int line, int k, const char *val)
{
    const char *sec = "[session]";
    double d;
    char why[256];
    switch (k) {
    case S_LOG_DIR: str_value(e, line, sec, "log_dir", val, c->log_dir, sizeof c->log_dir); return;
    case S_MODES: {
        char out[sizeof c->modes];
        if (parse_modes(val, out, sizeof out, why, sizeof why) != 0)
            err(e, line, "[session] modes: %s", why);
        else
            memcpy(c->modes, out, sizeof out);
        return;
    }
    case S_LCM_URL:
        if (str_value(e, line, sec, "lcm_url", val, c->lcm_url, sizeof c->lcm_url) != 0)
            return;
        if (ht_lcm_url_check(val, why, sizeof why) != 0) {
            err(e, line, "[session] lcm_url: %s", why);
            c->lcm_url[0] = 0;
        }
        return;
    case S_ROTATE_MB:
        if (num(val, 0, 1e6, &d) || (d > 0 && d < 0.001))
            break;
        c->rotate_mb = d;
        return;
    case S_ROTATE_S:
        if (num(val, 0, 1e7, &d) || (d > 0 && d < 0.1))
            break;
        c->rotate_s = d;
        return;
    case S_DURATION_S:
        if (num(val, 0, 1e7, &d))
            break;
        c->duration_s = d;
        return;
    case S_FLUSH_MS:
        if (whole(val, 1, 60000, &d))
            break;
        c->flush_ms = (int)d;
        return;
    case S_DIAG_EVERY:
        if (whole(val, 0, 1e6, &d))
            break;
        c->diag_every = (int)d;
        return;
    case S_VIEWER_PORT:
        if (whole(val, 0, 65535, &d))
            break;
        c->viewer_port = (int)d;
        return;
    case S_FILTER_IO:
    case S_LOGGER_IO:
    case S_HAND_IO:
        if (!io_mode(val))
            break;
        snprintf(k == S_FILTER_IO ? c->filter_io : k == S_LOGGER_IO ? c->logger_io : c->hand_io, sizeof c->filter_io,
                 "%s", val);
        return;
    case S_FILTER_BATCH_US:
        if (num(val, 1, 100000, &d))
            break;
        c->filter_batch_us = d;
        return;
    }
    static const char *const allowed[S_N] = {
        [S_ROTATE_MB] = "0 = never, else 0.001..1000000 MiB", [S_ROTATE_S] = "0 = never, else 0.1..10000000 s",
        [S_DURATION_S] = "0..10000000 s, 0 = until Ctrl-C",    [S_FLUSH_MS] = "a whole number in 1..60000",
        [S_DIAG_EVERY] = "a whole number in 0..1000000",       [S_VIEWER_PORT] = "0 = off, else 1..65535",
        [S_FILTER_IO] = "auto, batched or lcm",               [S_LOGGER_IO] = "auto, batched or lcm",
        [S_FILTER_BATCH_US] = "1..100000 us"};
    err(e, line, "[session] %s: invalid value '%s' (%s)", session_keys[k], val, allowed[k] ? allowed[k] : "?");
}

static void sensor_key(struct ht_sensor_cfg *s, struct errs *e, int line, int k, const char *val)
{
    char sec[80];
    snprintf(sec, sizeof sec, "[%s %s]", s->is_dongle ? "dongle" : "sensor", s->name);
    double d;
    switch (k) {
    case K_DONGLE:
        if (!valid_name(val))
            break;
        for (size_t i = 0; val[i] && i < sizeof s->dongle - 1; i++)
            s->dongle[i] = (char)toupper((unsigned char)val[i]);
        return;
    case K_ID:
        if (parse_wl_id(val, &s->wl_lid) != 0)
            break;
        snprintf(s->wl_id, sizeof s->wl_id, "%s", val);
        return;
    case K_PORT: str_value(e, line, sec, "port", val, s->port, sizeof s->port); return;
    case K_SERIAL: str_value(e, line, sec, "serial", val, s->serial, sizeof s->serial); return;
    case K_RATE_HZ:
        if (num(val, 1, 1000, &d))
            break;
        s->rate_hz = d;
        return;
    case K_BAUD:
        if (whole(val, 1, 1e7, &d) || ht_yost_baud_index((int)d) < 0)
            break;
        s->baud = (int)d;
        return;
    case K_EMU_SOURCE:
        if (strcmp(val, "sim") != 0 && strcmp(val, "hand16") != 0 && strcmp(val, "hand2") != 0 &&
            !(strncmp(val, "fiumargdb:", 10) == 0 && val[10]))
            break;
        if (str_value(e, line, sec, "emulator_source", val, s->emu_source, sizeof s->emu_source) == 0)
            s->emu_source_line = line;
        return;
    case K_EMU_SEED:
        if (whole(val, 0, 1e9, &d))
            break;
        s->emu_seed = (int)d;
        return;
    case K_EMU_PHASE:
        if (num(val, 0, 1e6, &d))
            break;
        s->emu_phase_s = d;
        return;
    case K_PROTOCOL:
        if (strcmp(val, "auto") == 0)
            s->protocol = 0;
        else if (strcmp(val, "2") == 0 || strcmp(val, "3") == 0)
            s->protocol = val[0] - '0';
        else
            break;
        return;
    }
    static const char *const allowed[K_N] = {
        [K_RATE_HZ] = "1..1000 Hz", [K_BAUD] = HT_YOST_BAUD_TEXT, [K_EMU_SOURCE] = "sim, hand16, hand2 or fiumargdb:FILE.csv",
        [K_EMU_SEED] = "a whole number in 0..1000000000", [K_EMU_PHASE] = "0..1000000 s",
        [K_PROTOCOL] = "auto, 2 or 3", [K_DONGLE] = "the name of a [dongle NAME] section",
        [K_ID] = "a logical id 0..14 or a serial number 0x1..0xFFFFFFFF"};
    err(e, line, "%s %s: invalid value '%s' (%s)", sec, sensor_keys[k], val, allowed[k] ? allowed[k] : "?");
}

static void segment_key(struct ht_segment_cfg *g, struct errs *e, int line, int k, const char *val)
{
    char sec[80];
    snprintf(sec, sizeof sec, "[segment %s]", g->def.name);
    double d;
    ht_joint_type t;
    switch (k) {
    case G_PARENT:
        if (!valid_name(val) || strlen(val) >= HT_HAND_NAME_MAX) {
            err(e, line, "%s parent: '%s': a segment name (letters, digits and _, max %d)", sec, val,
                HT_HAND_NAME_MAX - 1);
            return;
        }
        snprintf(g->def.parent, sizeof g->def.parent, "%s", val);
        g->parent_line = line;
        return;
    case G_SENSOR:
        if (!valid_name(val) || strlen(val) >= HT_HAND_NAME_MAX) {
            err(e, line, "%s sensor: '%s': a sensor name (letters, digits and _, max %d)", sec, val,
                HT_HAND_NAME_MAX - 1);
            return;
        }
        for (size_t i = 0; val[i]; i++)
            g->def.sensor[i] = (char)toupper((unsigned char)val[i]);
        g->sensor_line = line;
        return;
    case G_JOINT:
        if (ht_joint_type_parse(val, &t) != 0)
            break;
        g->def.joint = t;
        g->joint_line = line;
        return;
    case G_LENGTH:
        if (num(val, 0.001, 1.0, &d))
            break;
        g->def.length_m = d;
        return;
    }
    static const char *const allowed[G_N] = {[G_JOINT] = "free (the root), hinge, 2dof or 3dof",
                                             [G_LENGTH] = "0.001..1 m"};
    err(e, line, "%s %s: invalid value '%s' (%s)", sec, segment_keys[k], val, allowed[k] ? allowed[k] : "?");
}

static void hand_key(struct ht_session_cfg *c, struct errs *e, int line, int k, const char *val)
{
    ht_hand_heading h;
    if (k == H_MODEL) {
        if (!valid_name(val) || strlen(val) >= sizeof c->hand_model)
            err(e, line, "[hand] model: '%s': a name (letters, digits and _, max %zu)", val, sizeof c->hand_model - 1);
        else
            snprintf(c->hand_model, sizeof c->hand_model, "%s", val);
    } else if (ht_hand_heading_parse(val, &h) != 0) {
        err(e, line, "[hand] heading: invalid value '%s' (constraint, off or mag)", val);
    } else {
        snprintf(c->hand_heading, sizeof c->hand_heading, "%s", val);
    }
}

int ht_session_cfg_segments(const struct ht_session_cfg *c, ht_hand_segment_def *defs)
{
    for (int i = 0; i < c->n_segments; i++)
        defs[i] = c->segments[i].def;
    return c->n_segments;
}

/* The model as a whole: every sensor configured, then the hand library's own check (one root, free
 * there only, parents that exist, no cycle, nothing twice), its message put on the line it is about. */
static void check_segments(const struct ht_session_cfg *c, struct errs *e, int hand_line)
{
    if (c->n_segments == 0) {
        if (hand_line)
            err(e, hand_line, "[hand]: no [segment NAME] section (the model's segments)");
        return;
    }
    int bad = 0;
    for (int i = 0; i < c->n_segments; i++) {
        const struct ht_segment_cfg *g = &c->segments[i];
        if (!g->sensor_line) {
            err(e, g->line, "[segment %s] sensor: required (the [sensor NAME] on this segment)", g->def.name);
            bad = 1;
            continue;
        }
        int found = 0;
        for (int k = 0; k < c->n_sensors; k++)
            found |= strcmp(c->sensors[k].name, g->def.sensor) == 0;
        if (!found) {
            err(e, g->sensor_line, "[segment %s] sensor: '%s' is not a configured [sensor NAME]", g->def.name,
                g->def.sensor);
            bad = 1;
        }
        if (!g->joint_line) {
            err(e, g->line, "[segment %s] joint: required (free for the root, hinge, 2dof or 3dof)", g->def.name);
            bad = 1;
        }
    }
    if (bad || e->n) /* the library's check once the rest is right */
        return;
    ht_hand_segment_def defs[HT_HAND_MAX_SEGMENTS];
    int n = ht_session_cfg_segments(c, defs);
    char why[256];
    ht_hand_err he;
    ht_hand *h = ht_hand_create(defs, n, NULL, &he, why, sizeof why);
    if (h) {
        ht_hand_destroy(h);
        return;
    }
    /* the library's messages start "segment NAME: ..." and say which key */
    int line = c->segments[0].line;
    const char *key = "model";
    for (int i = 0; i < n; i++) {
        const struct ht_segment_cfg *g = &c->segments[i];
        char head[64];
        snprintf(head, sizeof head, "segment %s:", g->def.name);
        if (strncmp(why, head, strlen(head)) != 0)
            continue;
        const char *rest = why + strlen(head);
        line = g->line;
        if (strstr(rest, "second root")) {
            key = "parent"; /* the section header: it has none */
        } else if (strstr(rest, "parent") || strstr(rest, "cycle")) {
            if (g->parent_line)
                line = g->parent_line, key = "parent";
            if (strstr(rest, "joint free") && g->joint_line)
                line = g->joint_line, key = "joint";
        } else if (strstr(rest, "sensor")) {
            line = g->sensor_line, key = "sensor";
        } else if (strstr(rest, "joint")) {
            line = g->joint_line, key = "joint";
        }
        break;
    }
    err(e, line, "[segment] %s: %s", key, why);
}

/* ---------------------------------------------------------------- the file */

int ht_session_cfg_check_bus(const struct ht_session_cfg *c, const char *url, char *msg, size_t msglen)
{
    if (ht_lcm_url_check(url, msg, msglen) != 0)
        return -1;
    const char *u = url && *url ? url : HT_LCM_DEFAULT_URL;
    if (strncmp(u, "memq://", 7) == 0 || strncmp(u, "file://", 7) == 0) {
        snprintf(msg, msglen, "'%s' reaches one process only: the session's processes need udpm://, mpudpm:// or tcpq://",
                 u);
        return -1;
    }
    const char *which = strcmp(c->filter_io, "batched") == 0   ? "filter_io"
                        : strcmp(c->logger_io, "batched") == 0 ? "logger_io"
                        : strcmp(c->hand_io, "batched") == 0   ? "hand_io"
                                                               : NULL;
    if (which && strncmp(u, "udpm://", 7) != 0) {
        snprintf(msg, msglen, "%s = batched needs a udpm:// URL (have '%s'): use auto or lcm", which, u);
        return -1;
    }
    return 0;
}

int ht_session_cfg_parse(struct ht_session_cfg *c, const char *path, const char *text, char *msg, size_t msglen)
{
    return ht_session_cfg_parse_n(c, path, text, strlen(text), msg, msglen);
}

int ht_session_cfg_parse_n(struct ht_session_cfg *c, const char *path, const char *text, size_t len, char *msg,
                           size_t msglen)
{
    struct errs e = {.msg = msg, .cap = msglen, .path = path};
    if (msg && msglen)
        msg[0] = 0;
    if (len >= sizeof c->text) {
        err(&e, 0, "larger than %zu bytes (a session config is a few lines: is this the right file?)", sizeof c->text - 1);
        return finish(&e);
    }
    memcpy(c->text, text, len);
    c->text[len] = 0;
    char *copy = malloc(len + 1);
    if (!copy) {
        err(&e, 0, "out of memory");
        return finish(&e);
    }
    memcpy(copy, text, len);
    copy[len] = 0;

    /* where each key was first set, per section; a key set twice is an error */
    int session_line = 0, session_key_line[S_N] = {0}, sensor_key_line[HT_CFG_MAX_SENSORS][K_N];
    int dongle_key_line[HT_CFG_MAX_DONGLES][K_N];
    memset(sensor_key_line, 0, sizeof sensor_key_line);
    memset(dongle_key_line, 0, sizeof dongle_key_line);
    struct ht_sensor_cfg scratch; /* a sensor section that is itself an error: its keys are still checked */
    int scratch_key_line[K_N];
    int lcm_url_line = 0;
    enum { NONE, SESSION, SENSOR, SEGMENT, HAND, SKIP } in = NONE;
    struct ht_segment_cfg gscratch, *gsec = NULL;
    int segment_key_line[HT_HAND_MAX_SEGMENTS][G_N], gscratch_key_line[G_N], hand_key_line[H_N] = {0}, hand_line = 0;
    memset(segment_key_line, 0, sizeof segment_key_line);
    struct ht_sensor_cfg *sec = NULL;
    int *sec_key_line = NULL;
    int line = 0;
    for (size_t pos = 0; pos < len;) {
        char *ln = copy + pos;
        char *nl = memchr(ln, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - ln) : len - pos;
        pos += n + 1;
        line++;
        ln[n] = 0;
        if (strlen(ln) != n) {
            err(&e, line, "NUL byte at column %zu (not a text file?)", strlen(ln) + 1);
            continue;
        }
        char *hash = strchr(ln, '#');
        if (hash)
            *hash = 0;
        char *s = trim(ln);
        if (!*s)
            continue;
        if (*s == '[') {
            char *end = strchr(s, ']');
            if (!end || *trim(end + 1)) {
                err(&e, line, "malformed section header '%s' (expected [session], [sensor NAME], [dongle NAME], [hand] "
                    "or [segment NAME])", s);
                in = SKIP;
                continue;
            }
            *end = 0;
            char *name = trim(s + 1);
            if (strcmp(name, "session") == 0) {
                if (session_line)
                    err(&e, line, "section [session] given twice (first on line %d)", session_line);
                else
                    session_line = line;
                in = SESSION;
                continue;
            }
            if (strcmp(name, "hand") == 0) {
                if (hand_line)
                    err(&e, line, "section [hand] given twice (first on line %d)", hand_line);
                else
                    hand_line = line;
                in = HAND;
                continue;
            }
            if (strncmp(name, "segment", 7) == 0 && isspace((unsigned char)name[7])) {
                char *gn = trim(name + 7);
                in = SEGMENT;
                gsec = &gscratch;
                sec_key_line = gscratch_key_line;
                memset(gscratch_key_line, 0, sizeof gscratch_key_line);
                int dup = 0;
                for (int i = 0; i < c->n_segments && !dup; i++)
                    if (strcmp(c->segments[i].def.name, gn) == 0) {
                        err(&e, line, "segment '%s' defined twice (first on line %d)", gn, c->segments[i].line);
                        dup = 1;
                    }
                if (!valid_name(gn) || strlen(gn) >= HT_HAND_NAME_MAX)
                    err(&e, line, "segment name '%s': use letters, digits and _ (max %d)", gn, HT_HAND_NAME_MAX - 1);
                else if (!dup && c->n_segments == HT_HAND_MAX_SEGMENTS)
                    err(&e, line, "more than %d segments", HT_HAND_MAX_SEGMENTS);
                else if (!dup) {
                    sec_key_line = segment_key_line[c->n_segments];
                    gsec = &c->segments[c->n_segments++];
                }
                memset(gsec, 0, sizeof *gsec);
                snprintf(gsec->def.name, sizeof gsec->def.name, "%.*s", HT_HAND_NAME_MAX - 1, gn);
                gsec->def.length_m = 0.04;
                gsec->def.joint = HT_JOINT_3DOF;
                gsec->line = line;
                continue;
            }
            int is_dongle = strncmp(name, "dongle", 6) == 0 && isspace((unsigned char)name[6]);
            if (!is_dongle && !(strncmp(name, "sensor", 6) == 0 && isspace((unsigned char)name[6]))) {
                err(&e, line, "unknown section [%s] (expected [session], [sensor NAME], [dongle NAME], [hand] or "
                    "[segment NAME])", name);
                in = SKIP;
                continue;
            }
            char *sn = trim(name + 6);
            const char *what = is_dongle ? "dongle" : "sensor";
            struct ht_sensor_cfg *list = is_dongle ? c->dongles : c->sensors;
            int *count = is_dongle ? &c->n_dongles : &c->n_sensors;
            int max = is_dongle ? HT_CFG_MAX_DONGLES : HT_CFG_MAX_SENSORS;
            in = SENSOR;
            sec = &scratch;
            sec_key_line = scratch_key_line;
            memset(&scratch, 0, sizeof scratch);
            memset(scratch_key_line, 0, sizeof scratch_key_line);
            int dup = 0;
            for (int i = 0; i < *count && !dup; i++)
                if (strcasecmp(list[i].name, sn) == 0) {
                    err(&e, line, "%s '%s' defined twice (first on line %d)", what, sn, list[i].line);
                    dup = 1;
                }
            if (!valid_name(sn))
                err(&e, line, "%s name '%s': use letters, digits and _ (max 40)", what, sn);
            else if (!dup && *count == max)
                err(&e, line, "more than %d %ss", max, what);
            else if (!dup) {
                sec_key_line = is_dongle ? dongle_key_line[*count] : sensor_key_line[*count];
                sec = &list[(*count)++];
            }
            memset(sec, 0, sizeof *sec);
            sec->is_dongle = is_dongle;
            sec->dongle_index = -1;
            sec->wl_lid = -1;
            for (size_t i = 0; sn[i] && i < sizeof sec->name - 1; i++)
                sec->name[i] = (char)toupper((unsigned char)sn[i]);
            sec->rate_hz = 100;
            sec->baud = 115200;
            snprintf(sec->emu_source, sizeof sec->emu_source, "sim");
            sec->emu_seed = is_dongle ? 1 : c->n_sensors;
            sec->line = line;
            continue;
        }
        if (in == SKIP)
            continue; /* the keys of a section that is already an error */
        char *eq = strchr(s, '=');
        if (!eq) {
            err(&e, line, "expected 'key = value', got '%s'", s);
            continue;
        }
        *eq = 0;
        char *key = trim(s), *val = trim(eq + 1);
        if (in == NONE) {
            err(&e, line, "key '%s' outside a section (put it under [session], [sensor NAME] or [dongle NAME])", key);
            continue;
        }
        char secname[80] = "[session]";
        if (in == SENSOR)
            snprintf(secname, sizeof secname, "[%s %s]", sec->is_dongle ? "dongle" : "sensor", sec->name);
        else if (in == SEGMENT)
            snprintf(secname, sizeof secname, "[segment %s]", gsec->def.name);
        else if (in == HAND)
            snprintf(secname, sizeof secname, "[hand]");
        int k = in == SESSION ? key_index(session_keys, S_N, key)
                : in == SENSOR ? key_index(sensor_keys, K_N, key)
                : in == SEGMENT ? key_index(segment_keys, G_N, key)
                                : key_index(hand_keys, H_N, key);
        if (k < 0 || (in == SENSOR && sec->is_dongle && !dongle_key(k))) {
            err(&e, line, "%s: %s key '%s' (known: %s)", secname, k < 0 ? "unknown" : "not a dongle's", key,
                in == SESSION                       ? SESSION_KNOWN
                : in == SENSOR && sec->is_dongle    ? DONGLE_KNOWN
                : in == SENSOR                      ? SENSOR_KNOWN
                : in == SEGMENT                     ? SEGMENT_KNOWN
                                                    : HAND_KNOWN);
            continue;
        }
        int *first = in == SESSION ? &session_key_line[k] : in == HAND ? &hand_key_line[k] : &sec_key_line[k];
        if (*first) {
            err(&e, line, "%s %s: given twice (first on line %d)", secname, key, *first);
            continue;
        }
        *first = line;
        if (!*val) {
            err(&e, line, "%s %s: no value", secname, key);
            continue;
        }
        if (in == SESSION) {
            if (k == S_LCM_URL)
                lcm_url_line = line;
            session_key(c, &e, line, k, val);
        } else if (in == SENSOR) {
            sensor_key(sec, &e, line, k, val);
        } else if (in == SEGMENT) {
            segment_key(gsec, &e, line, k, val);
        } else {
            hand_key(c, &e, line, k, val);
        }
    }
    free(copy);

    if (c->n_sensors == 0 && e.n == 0)
        err(&e, 0, "no [sensor NAME] section: nothing to run");
    char why[512];
    if (c->lcm_url[0] && ht_session_cfg_check_bus(c, c->lcm_url, why, sizeof why) != 0)
        err(&e, lcm_url_line, "[session] lcm_url: %s", why);
    /* dongles: like a sensor's port keys, and at least one sensor behind each */
    for (int j = 0; j < c->n_dongles; j++) {
        const struct ht_sensor_cfg *g = &c->dongles[j];
        const int *kl = dongle_key_line[j];
        int emu = strcmp(g->port, "emulator") == 0, n = 0;
        if (!kl[K_PORT])
            err(&e, g->line, "[dongle %s] port: required (a path, auto or emulator)", g->name);
        if (kl[K_SERIAL] && g->port[0] && strcmp(g->port, "auto") != 0)
            err(&e, kl[K_SERIAL], "[dongle %s] serial: only applies with port = auto", g->name);
        for (int k = K_EMU_SEED; k <= K_EMU_PHASE; k++)
            if (kl[k] && g->port[0] && !emu)
                err(&e, kl[k], "[dongle %s] %s: only applies with port = emulator", g->name, sensor_keys[k]);
        for (int i = 0; i < c->n_sensors; i++)
            n += strcmp(c->sensors[i].dongle, g->name) == 0;
        if (n == 0)
            err(&e, g->line, "[dongle %s]: no [sensor NAME] with dongle = %s", g->name, g->name);
        else if (n > HT_CFG_DONGLE_SENSORS)
            err(&e, g->line, "[dongle %s]: %d sensors; a dongle has %d logical ids", g->name, n, HT_CFG_DONGLE_SENSORS);
        for (int i = 0; i < c->n_sensors; i++)
            if (strcmp(c->sensors[i].name, g->name) == 0)
                err(&e, g->line, "[dongle %s]: a sensor has that name too (line %d)", g->name, c->sensors[i].line);
    }
    for (int i = 0; i < c->n_sensors; i++) {
        struct ht_sensor_cfg *s = &c->sensors[i];
        const int *kl = sensor_key_line[i];
        if (kl[K_DONGLE]) { /* behind a dongle: the dongle's port and rate, its id in the dongle's table */
            for (int j = 0; j < c->n_dongles; j++)
                if (strcmp(c->dongles[j].name, s->dongle) == 0)
                    s->dongle_index = j;
            if (s->dongle[0] && s->dongle_index < 0)
                err(&e, kl[K_DONGLE], "[sensor %s] dongle: no [dongle %s] section", s->name, s->dongle);
            if (!kl[K_ID])
                err(&e, s->line, "[sensor %s] id: required with dongle (a logical id 0..14 or a serial 0xHEX)", s->name);
            for (int k = K_PORT; k <= K_PROTOCOL; k++)
                if (kl[k])
                    err(&e, kl[k], "[sensor %s] %s: a sensor behind a dongle has the dongle's (set it in [dongle %s])",
                        s->name, sensor_keys[k], s->dongle);
            if (s->dongle_index < 0 || !s->wl_id[0])
                continue;
            const struct ht_sensor_cfg *g = &c->dongles[s->dongle_index];
            s->rate_hz = g->rate_hz;
            s->protocol = 2;
            if (strcmp(g->port, "emulator") == 0 && s->wl_lid < 0)
                err(&e, kl[K_ID], "[sensor %s] id: with [dongle %s] port = emulator, a logical id 0..14 (the "
                    "emulator's sensors have serials of its own)", s->name, g->name);
            for (int j = 0; j < i; j++)
                if (c->sensors[j].dongle_index == s->dongle_index && c->sensors[j].wl_lid == s->wl_lid &&
                    (s->wl_lid >= 0 || strtoull(c->sensors[j].wl_id + 2, NULL, 16) == strtoull(s->wl_id + 2, NULL, 16)))
                    err(&e, kl[K_ID], "[sensor %s] id: %s is sensor %s's already (line %d)", s->name, s->wl_id,
                        c->sensors[j].name, c->sensors[j].line);
            continue;
        }
        if (kl[K_ID])
            err(&e, kl[K_ID], "[sensor %s] id: only applies with dongle = NAME", s->name);
        int emu = strcmp(s->port, "emulator") == 0;
        if (!kl[K_PORT])
            err(&e, s->line, "[sensor %s] port: required (a path, auto or emulator)", s->name);
        if (kl[K_SERIAL] && s->port[0] && strcmp(s->port, "auto") != 0)
            err(&e, kl[K_SERIAL], "[sensor %s] serial: only applies with port = auto", s->name);
        for (int k = K_EMU_SOURCE; k <= K_EMU_PHASE; k++)
            if (kl[k] && s->port[0] && !emu)
                err(&e, kl[k], "[sensor %s] %s: only applies with port = emulator", s->name, sensor_keys[k]);
    }
    /* the simulated glove's sensors: one hand, so one seed */
    for (int i = 0, first = -1; i < c->n_sensors; i++) {
        const struct ht_sensor_cfg *s = &c->sensors[i];
        if (strcmp(s->port, "emulator") != 0 || strncmp(s->emu_source, "hand", 4) != 0)
            continue;
        if (first < 0) {
            first = i;
        } else if (s->emu_seed != c->sensors[first].emu_seed ||
                   strcmp(s->emu_source, c->sensors[first].emu_source) != 0) {
            const int *kl = sensor_key_line[i];
            err(&e, kl[K_EMU_SEED] ? kl[K_EMU_SEED] : s->emu_source_line,
                "[sensor %s] emulator_seed: the simulated glove's sensors need one source and one seed (%s, seed %d "
                "as [sensor %s]; have %s, %d)",
                s->name, c->sensors[first].emu_source, c->sensors[first].emu_seed, c->sensors[first].name,
                s->emu_source, s->emu_seed);
        }
    }
    check_segments(c, &e, hand_line);
    return finish(&e);
}

int ht_session_cfg_load(struct ht_session_cfg *c, const char *path, char *msg, size_t msglen)
{
    struct errs e = {.msg = msg, .cap = msglen, .path = path};
    if (msg && msglen)
        msg[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        err(&e, 0, "%s", strerror(errno));
        return finish(&e);
    }
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
        fclose(f);
        err(&e, 0, "is a directory, not a config file");
        return finish(&e);
    }
    static char buf[sizeof c->text + 1];
    size_t n = fread(buf, 1, sizeof buf, f);
    int rerr = ferror(f) ? errno : 0;
    fclose(f);
    if (rerr) {
        err(&e, 0, "%s", strerror(rerr));
        return finish(&e);
    }
    /* the file's own errors, then what it names (the emulator's recordings): all of them */
    e.n = ht_session_cfg_parse_n(c, path, buf, n, msg, msglen);
    e.used = msg && msglen ? strlen(msg) : 0;
    if (e.used && strstr(msg, " more error") && strstr(msg, " not shown"))
        return e.n; /* msg is already full */
    for (int i = 0; i < c->n_sensors; i++) {
        const struct ht_sensor_cfg *s = &c->sensors[i];
        if (strcmp(s->port, "emulator") != 0 || strncmp(s->emu_source, "fiumargdb:", 10) != 0)
            continue;
        const char *file = s->emu_source + 10;
        struct stat fs;
        if (stat(file, &fs) != 0 || access(file, R_OK) != 0)
            err(&e, s->emu_source_line, "[sensor %s] emulator_source: cannot read '%s': %s", s->name, file, strerror(errno));
        else if (!S_ISREG(fs.st_mode))
            err(&e, s->emu_source_line, "[sensor %s] emulator_source: '%s' is not a file", s->name, file);
    }
    return finish(&e);
}
