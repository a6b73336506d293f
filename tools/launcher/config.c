#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_filter.h"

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
}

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
    if (end == v || *trim(end) || errno || !(d >= lo && d <= hi))
        return -1;
    *out = d;
    return 0;
}

#define ERR(...)                                                                                               \
    do {                                                                                                       \
        int k_ = snprintf(msg, msglen, "%s:%d: ", path, line);                                                 \
        snprintf(msg + (k_ > 0 && (size_t)k_ < msglen ? k_ : 0), msglen - (k_ > 0 && (size_t)k_ < msglen ? (size_t)k_ : 0), \
                 __VA_ARGS__);                                                                                 \
        return -1;                                                                                             \
    } while (0)

static int valid_name(const char *s)
{
    if (!*s || strlen(s) > 40)
        return 0;
    for (; *s; s++)
        if (!isalnum((unsigned char)*s) && *s != '_')
            return 0;
    return 1;
}

static int check_modes(const char *v, char *bad, size_t n)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", v);
    int count = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        ht_filter_mode m;
        t = trim(t);
        if (strcmp(t, "all") != 0 && ht_filter_mode_parse(t, &m) != 0) {
            snprintf(bad, n, "%s", t);
            return -1;
        }
        count++;
    }
    if (!count)
        snprintf(bad, n, "(empty)");
    return count ? 0 : -1;
}

/* Is key one of the space-separated words of known? (a whole word: "mode" is not "modes") */
static int io_mode(const char *v) { return strcmp(v, "auto") == 0 || strcmp(v, "batched") == 0 || strcmp(v, "lcm") == 0; }

static int known_key(const char *known, const char *key)
{
    size_t n = strlen(key);
    for (const char *p = known; n && (p = strstr(p, key)); p += n)
        if ((p == known || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

int ht_session_cfg_parse(struct ht_session_cfg *c, const char *path, const char *text, char *msg, size_t msglen)
{
    snprintf(c->text, sizeof c->text, "%s", text);
    char *copy = strdup(text);
    if (!copy) {
        snprintf(msg, msglen, "out of memory");
        return -1;
    }
    int line = 0, rc = 0;
    struct ht_sensor_cfg *sec = NULL;
    int in_session = 0;
    for (char *ln = copy, *next; ln && *ln; ln = next) {
        next = strchr(ln, '\n');
        if (next)
            *next++ = 0;
        line++;
        char *hash = strchr(ln, '#');
        if (hash)
            *hash = 0;
        char *s = trim(ln);
        if (!*s)
            continue;
        if (*s == '[') {
            char *e = strchr(s, ']');
            if (!e || *trim(e + 1)) {
                rc = -1;
                snprintf(msg, msglen, "%s:%d: malformed section header '%s'", path, line, s);
                break;
            }
            *e = 0;
            char *name = trim(s + 1);
            in_session = 0;
            sec = NULL;
            if (strcmp(name, "session") == 0) {
                in_session = 1;
            } else if (strncmp(name, "sensor", 6) == 0 && isspace((unsigned char)name[6])) {
                char *sn = trim(name + 6);
                if (!valid_name(sn)) {
                    rc = -1;
                    snprintf(msg, msglen, "%s:%d: sensor name '%s': use letters, digits and _ (max 40)", path, line, sn);
                    break;
                }
                for (int i = 0; i < c->n_sensors; i++)
                    if (strcasecmp(c->sensors[i].name, sn) == 0) {
                        rc = -1;
                        snprintf(msg, msglen, "%s:%d: sensor '%s' defined twice (first on line %d)", path, line, sn,
                                 c->sensors[i].line);
                        break;
                    }
                if (rc)
                    break;
                if (c->n_sensors == HT_CFG_MAX_SENSORS) {
                    rc = -1;
                    snprintf(msg, msglen, "%s:%d: more than %d sensors", path, line, HT_CFG_MAX_SENSORS);
                    break;
                }
                sec = &c->sensors[c->n_sensors++];
                memset(sec, 0, sizeof *sec);
                for (size_t i = 0; sn[i] && i < sizeof sec->name - 1; i++)
                    sec->name[i] = (char)toupper((unsigned char)sn[i]);
                sec->rate_hz = 100;
                sec->baud = 115200;
                snprintf(sec->emu_source, sizeof sec->emu_source, "sim");
                sec->emu_seed = c->n_sensors;
                sec->line = line;
            } else {
                rc = -1;
                snprintf(msg, msglen, "%s:%d: unknown section [%s] (expected [session] or [sensor NAME])", path, line,
                         name);
                break;
            }
            continue;
        }
        char *eq = strchr(s, '=');
        if (!eq) {
            rc = -1;
            snprintf(msg, msglen, "%s:%d: expected 'key = value', got '%s'", path, line, s);
            break;
        }
        *eq = 0;
        char *key = trim(s), *val = trim(eq + 1);
        double d;
        char bad[64];
        if (!in_session && !sec) {
            rc = -1;
            snprintf(msg, msglen, "%s:%d: key '%s' outside a section", path, line, key);
            break;
        }
        if (in_session) {
            if (strcmp(key, "log_dir") == 0)
                snprintf(c->log_dir, sizeof c->log_dir, "%s", val);
            else if (strcmp(key, "modes") == 0) {
                if (check_modes(val, bad, sizeof bad)) {
                    rc = -1;
                    snprintf(msg, msglen, "%s:%d: modes: unknown filter mode '%s' (gmv, gmv-d, gmvdmk, gyro, robust, all)",
                             path, line, bad);
                    break;
                }
                snprintf(c->modes, sizeof c->modes, "%s", val);
            } else if (strcmp(key, "lcm_url") == 0)
                snprintf(c->lcm_url, sizeof c->lcm_url, "%s", val);
            else if (strcmp(key, "rotate_mb") == 0 && !num(val, 0, 1e6, &d))
                c->rotate_mb = d;
            else if (strcmp(key, "rotate_s") == 0 && !num(val, 0, 1e7, &d))
                c->rotate_s = d;
            else if (strcmp(key, "duration_s") == 0 && !num(val, 0, 1e7, &d))
                c->duration_s = d;
            else if (strcmp(key, "flush_ms") == 0 && !num(val, 1, 60000, &d))
                c->flush_ms = (int)d;
            else if (strcmp(key, "diag_every") == 0 && !num(val, 0, 1e6, &d))
                c->diag_every = (int)d;
            else if (strcmp(key, "viewer_port") == 0 && !num(val, 0, 65535, &d) && d == (int)d)
                c->viewer_port = (int)d;
            else if (strcmp(key, "filter_io") == 0 && io_mode(val))
                snprintf(c->filter_io, sizeof c->filter_io, "%s", val);
            else if (strcmp(key, "logger_io") == 0 && io_mode(val))
                snprintf(c->logger_io, sizeof c->logger_io, "%s", val);
            else if (strcmp(key, "filter_batch_us") == 0 && !num(val, 1, 100000, &d))
                c->filter_batch_us = d;
            else {
                rc = -1;
                const char *known = "log_dir modes lcm_url rotate_mb rotate_s duration_s flush_ms diag_every viewer_port "
                                    "filter_io filter_batch_us logger_io";
                if (known_key(known, key))
                    snprintf(msg, msglen, "%s:%d: [session] %s: invalid value '%s'", path, line, key, val);
                else
                    snprintf(msg, msglen, "%s:%d: [session]: unknown key '%s' (known: %s)", path, line, key, known);
                break;
            }
        } else {
            if (strcmp(key, "port") == 0)
                snprintf(sec->port, sizeof sec->port, "%s", val);
            else if (strcmp(key, "serial") == 0)
                snprintf(sec->serial, sizeof sec->serial, "%s", val);
            else if (strcmp(key, "rate_hz") == 0 && !num(val, 1, 1000, &d))
                sec->rate_hz = d;
            else if (strcmp(key, "baud") == 0 && !num(val, 1200, 921600, &d))
                sec->baud = (int)d;
            else if (strcmp(key, "emulator_source") == 0 &&
                     (strcmp(val, "sim") == 0 || strncmp(val, "fiumargdb:", 10) == 0))
                snprintf(sec->emu_source, sizeof sec->emu_source, "%s", val);
            else if (strcmp(key, "emulator_seed") == 0 && !num(val, 0, 1e9, &d))
                sec->emu_seed = (int)d;
            else if (strcmp(key, "emulator_phase_s") == 0 && !num(val, 0, 1e6, &d))
                sec->emu_phase_s = d;
            else {
                rc = -1;
                const char *known = "port serial rate_hz baud emulator_source emulator_seed emulator_phase_s";
                if (known_key(known, key))
                    snprintf(msg, msglen, "%s:%d: [sensor %s] %s: invalid value '%s'", path, line, sec->name, key, val);
                else
                    snprintf(msg, msglen, "%s:%d: [sensor %s]: unknown key '%s' (known: %s)", path, line, sec->name,
                             key, known);
                break;
            }
        }
    }
    free(copy);
    if (rc)
        return rc;
    line = 0;
    if (c->n_sensors == 0)
        ERR("no [sensor NAME] section: nothing to run");
    for (int i = 0; i < c->n_sensors; i++) {
        line = c->sensors[i].line;
        if (!c->sensors[i].port[0])
            ERR("[sensor %s]: key 'port' is required (a path, auto or emulator)", c->sensors[i].name);
        if (c->sensors[i].serial[0] && strcmp(c->sensors[i].port, "auto") != 0)
            ERR("[sensor %s]: 'serial' only applies with port = auto", c->sensors[i].name);
    }
    return 0;
}

int ht_session_cfg_load(struct ht_session_cfg *c, const char *path, char *msg, size_t msglen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(msg, msglen, "%s: %s", path, strerror(errno));
        return -1;
    }
    static char buf[16384];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    int big = !feof(f);
    fclose(f);
    if (big) {
        snprintf(msg, msglen, "%s: larger than %zu bytes", path, sizeof buf - 1);
        return -1;
    }
    return ht_session_cfg_parse(c, path, buf, msg, msglen);
}
