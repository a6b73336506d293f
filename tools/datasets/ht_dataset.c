#include "ht_dataset.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_COLS 64

enum col {
    C_T, C_GX, C_GY, C_GZ, C_AX, C_AY, C_AZ, C_MX, C_MY, C_MZ, C_QW, C_QX, C_QY, C_QZ, C_MOV,
    C_SQW, C_SQX, C_SQY, C_SQZ, C_STILL, C_TRACK, C_PX, C_PY, C_PZ, C_COUNT
};

static const char *const k_broad[C_COUNT] = {"t", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x",
                                             "mag_y", "mag_z", "q_w", "q_x", "q_y", "q_z", "movement"};
static const char *const k_fiu[C_COUNT] = {"Timestamp", "gyro_x", "gyro_y", "gyro_z", "acc_x", "acc_y",
                                           "acc_z", "mag_x", "mag_y", "mag_z", "cam_qw", "cam_qx",
                                           "cam_qy", "cam_qz", NULL, "ss_qw", "ss_qx", "ss_qy",
                                           "ss_qz", "stillness", "isTracked", "pos_x", "pos_y", "pos_z"};

struct ht_dataset {
    FILE *f;
    ht_dataset_kind kind;
    int col[C_COUNT];
    int ncols;
    int64_t index;
    int seen_b;
    char line[4096];
};

const char *ht_dataset_strerror(ht_dataset_err e)
{
    switch (e) {
    case HT_DATASET_OK: return "ok";
    case HT_DATASET_ERR_IO: return "I/O error";
    case HT_DATASET_ERR_FORMAT: return "format error";
    case HT_DATASET_ERR_ARG: return "invalid argument";
    case HT_DATASET_EOF: return "end of file";
    }
    return "unknown";
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' '))
        s[--n] = 0;
    return s;
}

static int split(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        char *c = strchr(p, ',');
        if (c)
            *c = 0;
        fields[n++] = trim(p);
        if (!c)
            break;
        p = c + 1;
    }
    return n;
}

struct ht_dataset *ht_dataset_open(const char *path, int kind, ht_dataset_err *err, char *msg, size_t msglen)
{
    ht_dataset_err e = HT_DATASET_OK;
    struct ht_dataset *d = NULL;
    FILE *f = path ? fopen(path, "r") : NULL;
    if (!f) {
        e = path ? HT_DATASET_ERR_IO : HT_DATASET_ERR_ARG;
        snprintf(msg, msglen, "%s: %s", path ? path : "(null)", path ? strerror(errno) : "no path");
        goto out;
    }
    d = calloc(1, sizeof *d);
    if (!d) {
        e = HT_DATASET_ERR_IO;
        goto out;
    }
    d->f = f;
    if (!fgets(d->line, sizeof d->line, f)) {
        snprintf(msg, msglen, "%s: empty file", path);
        e = HT_DATASET_ERR_FORMAT;
        goto out;
    }
    char *fields[MAX_COLS];
    int n = split(d->line, fields, MAX_COLS);
    d->ncols = n;
    if (kind < 0) {
        kind = HT_DATASET_BROAD;
        for (int i = 0; i < n; i++)
            if (strcmp(fields[i], "cam_qw") == 0)
                kind = HT_DATASET_FIUMARGDB;
    }
    d->kind = (ht_dataset_kind)kind;
    const char *const *names = kind == HT_DATASET_FIUMARGDB ? k_fiu : k_broad;
    for (int c = 0; c < C_COUNT; c++) {
        d->col[c] = -1;
        if (!names[c])
            continue;
        for (int i = 0; i < n; i++)
            if (strcmp(fields[i], names[c]) == 0)
                d->col[c] = i;
        if (d->col[c] < 0) {
            snprintf(msg, msglen, "%s: header has no column '%s' (not a %s file?)", path, names[c],
                     kind == HT_DATASET_FIUMARGDB ? "FIUMARGDB" : "BROAD");
            e = HT_DATASET_ERR_FORMAT;
            goto out;
        }
    }
out:
    if (e != HT_DATASET_OK) {
        if (d)
            d->f = NULL;
        free(d);
        if (f)
            fclose(f);
        d = NULL;
    }
    if (err)
        *err = e;
    return d;
}

ht_dataset_kind ht_dataset_get_kind(const struct ht_dataset *d) { return d->kind; }

static int num(char **fields, int nf, int col, double *out)
{
    if (col < 0 || col >= nf)
        return -1;
    char *end;
    const char *s = fields[col];
    if (strcmp(s, "nan") == 0 || strcmp(s, "NaN") == 0) {
        *out = NAN;
        return 0;
    }
    *out = strtod(s, &end);
    return (end == s || *end) ? -1 : 0;
}

ht_dataset_err ht_dataset_next(struct ht_dataset *d, struct ht_dataset_row *r, char *msg, size_t msglen)
{
    if (!d || !r)
        return HT_DATASET_ERR_ARG;
    for (;;) {
        if (!fgets(d->line, sizeof d->line, d->f))
            return ferror(d->f) ? HT_DATASET_ERR_IO : HT_DATASET_EOF;
        if (trim(d->line)[0] != 0)
            break; /* skip blank lines */
    }
    char *fields[MAX_COLS];
    int nf = split(d->line, fields, MAX_COLS);
    double v[C_COUNT];
    for (int c = 0; c < C_COUNT; c++) {
        v[c] = 0;
        if (d->col[c] >= 0 && num(fields, nf, d->col[c], &v[c]) != 0) {
            snprintf(msg, msglen, "row %lld: column %d does not parse as a number", (long long)d->index + 1,
                     d->col[c] + 1);
            return HT_DATASET_ERR_FORMAT;
        }
    }
    /* a time that is no finite number of seconds a sample can have (llround of it is undefined) */
    if (d->kind == HT_DATASET_BROAD && !(fabs(v[C_T]) < 9.2e12)) {
        snprintf(msg, msglen, "row %lld: the time '%s' is not a finite time in seconds", (long long)d->index + 1,
                 d->col[C_T] < nf ? fields[d->col[C_T]] : "");
        return HT_DATASET_ERR_FORMAT;
    }
    memset(r, 0, sizeof *r);
    r->index = d->index++;
    r->segment = -1;
    /* the truth is valid only if it says so and its four components are numbers of a rotation */
    const double qn = v[C_QW] * v[C_QW] + v[C_QX] * v[C_QX] + v[C_QY] * v[C_QY] + v[C_QZ] * v[C_QZ];
    const int truth_finite = isfinite(v[C_QW]) && isfinite(v[C_QX]) && isfinite(v[C_QY]) && isfinite(v[C_QZ]) &&
                             qn > 0.25; /* and a rotation: a zero quaternion is none */
    if (d->kind == HT_DATASET_BROAD) {
        r->t_us = (int64_t)llround(v[C_T] * 1e6);
        for (int j = 0; j < 3; j++) {
            r->gyro_rad_s[j] = v[C_GX + j];
            r->accel_m_s2[j] = v[C_AX + j];
            r->mag_ut[j] = v[C_MX + j];
        }
        r->truth_valid = truth_finite;
        for (int j = 0; j < 4; j++)
            r->truth_wxyz[j] = v[C_QW + j];
        r->movement = v[C_MOV] != 0;
    } else {
        const double g = 9.80665;
        r->t_us = (int64_t)llround((double)r->index * 1e6 / 120.0); /* row clock */
        /* left-handed Yost axes -> right-handed: mirror z */
        r->gyro_rad_s[0] = -v[C_GX];
        r->gyro_rad_s[1] = -v[C_GY];
        r->gyro_rad_s[2] = v[C_GZ];
        r->accel_m_s2[0] = v[C_AX] * g;
        r->accel_m_s2[1] = v[C_AY] * g;
        r->accel_m_s2[2] = -v[C_AZ] * g;
        r->mag_ut[0] = v[C_MX] * 100.0;
        r->mag_ut[1] = v[C_MY] * 100.0;
        r->mag_ut[2] = -v[C_MZ] * 100.0;
        r->truth_valid = isfinite(v[C_TRACK]) && v[C_TRACK] != 0 && truth_finite;
        r->truth_wxyz[0] = v[C_QW];
        r->truth_wxyz[1] = -v[C_QX];
        r->truth_wxyz[2] = -v[C_QY];
        r->truth_wxyz[3] = v[C_QZ];
        r->has_onboard_quat = 1;
        r->onboard_quat_wxyz[0] = v[C_SQW];
        r->onboard_quat_wxyz[1] = -v[C_SQX];
        r->onboard_quat_wxyz[2] = -v[C_SQY];
        r->onboard_quat_wxyz[3] = v[C_SQZ];
        r->has_confidence = 1;
        r->confidence = v[C_STILL];
        r->has_pos = 1;
        r->pos_m[0] = v[C_PX];
        r->pos_m[1] = v[C_PY];
        r->pos_m[2] = v[C_PZ]; /* the position frame is the right-handed frame the mirror yields */
        r->movement = 1;
        int at_b = v[C_PX] < 0.03;
        if (at_b)
            d->seen_b = 1;
        r->segment = at_b ? 1 : (d->seen_b ? 2 : 0);
    }
    return HT_DATASET_OK;
}

void ht_dataset_close(struct ht_dataset *d)
{
    if (!d)
        return;
    if (d->f)
        fclose(d->f);
    free(d);
}

ht_dataset_err ht_dataset_load(const char *path, int kind, struct ht_dataset_row **rows, int64_t *n, char *msg,
                               size_t msglen)
{
    ht_dataset_err e;
    struct ht_dataset *d = ht_dataset_open(path, kind, &e, msg, msglen);
    if (!d)
        return e;
    int64_t cap = 65536, cnt = 0;
    struct ht_dataset_row *buf = malloc((size_t)cap * sizeof *buf);
    while (buf) {
        if (cnt == cap) {
            struct ht_dataset_row *nb = realloc(buf, (size_t)(cap *= 2) * sizeof *buf);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
        }
        e = ht_dataset_next(d, &buf[cnt], msg, msglen);
        if (e == HT_DATASET_EOF)
            break;
        if (e != HT_DATASET_OK) {
            free(buf);
            ht_dataset_close(d);
            return e;
        }
        cnt++;
    }
    ht_dataset_close(d);
    if (!buf) {
        snprintf(msg, msglen, "%s: out of memory", path);
        return HT_DATASET_ERR_IO;
    }
    *rows = buf;
    *n = cnt;
    return HT_DATASET_OK;
}
