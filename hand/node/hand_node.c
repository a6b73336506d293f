#include "hand_node.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_channels.h"
#include "ht_filter.h"
#include "ht_hand_calibrate_t.h"
#include "ht_hand_calibration_t.h"
#include "ht_hand_joints_t.h"
#include "ht_imu_t.h"
#include "ht_quat.h"
#include "hand_msg.h"

#define HIST 64          /* estimates kept per sensor (0.32 s at 200 Hz) */
#define MAX_FLEX_S 60.0
#define MAX_POSE_S 10.0
#define MAX_CATCH_UP 200 /* steps taken in one feed; beyond, the grid jumps ahead */
#define MAX_AHEAD_US 5000000 /* a sample this far ahead of the sensors' median last stamp is refused... */
#define AHEAD_ACCEPT 400     /* ...unless its sensor sent this many such in a row (the clock did jump) */

struct est {
    int64_t utime;
    double q[4];      /* levelled (q_filter times ref_to_enu) */
    double gyro[3];   /* the sample's, rad/s */
    double accel[3];
};

struct sensor {
    ht_filter *f;
    double r[4];
    int have_r;
    struct est h[HIST];
    int n_h, head; /* head: index of the newest */
    int64_t last_utime;
    int n_ahead; /* consecutive samples refused as too far ahead */
};

enum calib_phase { CAL_IDLE, CAL_FLEX, CAL_POSE };

struct ht_hand_node {
    struct ht_hand_node_cfg c;
    ht_hand_node_publish_fn pub;
    void *ctx;
    ht_hand *hand;
    struct sensor s[HT_HAND_MAX_SEGMENTS];
    int n;
    int64_t step_us, wait_us, stale_us;
    int64_t next_t; /* the next step's time; 0 = the grid is not started */
    int64_t newest;
    int calibrated;
    /* calibration */
    enum calib_phase phase;
    double flex_s, pose_s;
    int64_t phase_end;
    int phase_pending; /* the command came before the first step: the window starts at it */
    double (*gyro)[HT_HAND_MAX_SEGMENTS][3]; /* [step][segment] during the flexing */
    size_t n_gyro, cap_gyro;
    double acc_sum[HT_HAND_MAX_SEGMENTS][3]; /* over the pose: sums and sums of squares (the stillness check) */
    double acc_sq[HT_HAND_MAX_SEGMENTS][3];
    double gyr_sum[HT_HAND_MAX_SEGMENTS][3];
    double gyr_sq[HT_HAND_MAX_SEGMENTS][3];
    int64_t n_acc;
    struct ht_hand_node_stats st;
    uint8_t *buf;
    int buf_len;
};

void ht_hand_node_cfg_default(struct ht_hand_node_cfg *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->model, sizeof c->model, "custom");
    ht_hand_params_default(&c->hand);
    c->tilt_tau_s = 0.25;     /* by cross-validation: bench/hand_cv.c, docs/hand.md */
    c->bias_tilt_tau_s = 5.0;
    c->step_s = 0.01;
    c->max_wait_s = 0.1;
    c->stale_s = 0.25;
    c->pose_max_gyro_std_rad_s = 0.15;
    c->pose_max_accel_std_m_s2 = 1.0;
}

struct ht_hand_node *ht_hand_node_create(const struct ht_hand_node_cfg *c, ht_hand_node_publish_fn pub, void *ctx,
                                         char *msg, int msglen)
{
    if (!c || !pub) {
        snprintf(msg, (size_t)msglen, "hand node: NULL argument");
        return NULL;
    }
    if (!(c->step_s >= 0.001 && c->step_s <= 1) || !(c->max_wait_s >= 0 && c->max_wait_s <= 10) ||
        !(c->stale_s > 0 && c->stale_s <= 60) || !(c->pose_max_gyro_std_rad_s > 0) ||
        !(c->pose_max_accel_std_m_s2 > 0)) {
        snprintf(msg, (size_t)msglen, "hand node: step_s 0.001..1, max_wait_s 0..10, stale_s 0..60 s, "
                                      "pose_max_gyro_std_rad_s and pose_max_accel_std_m_s2 > 0");
        return NULL;
    }
    struct ht_hand_node *n = calloc(1, sizeof *n);
    if (!n) {
        snprintf(msg, (size_t)msglen, "hand node: out of memory");
        return NULL;
    }
    n->c = *c;
    n->pub = pub;
    n->ctx = ctx;
    n->n = c->n_segments;
    ht_hand_err e;
    n->hand = ht_hand_create(c->defs, c->n_segments, &c->hand, &e, msg, (size_t)msglen);
    if (!n->hand) {
        free(n);
        return NULL;
    }
    ht_filter_params fp;
    ht_filter_params_default(&fp, HT_MODE_ROBUST);
    fp.tilt_tau_s = c->tilt_tau_s;
    fp.bias_tilt_tau_s = c->bias_tilt_tau_s;
    char why[256];
    if (ht_filter_params_validate(&fp, why, sizeof why) != HT_FILTER_OK) {
        snprintf(msg, (size_t)msglen, "hand node: filter parameters: %s", why);
        ht_hand_node_destroy(n);
        return NULL;
    }
    for (int i = 0; i < n->n; i++)
        if (!(n->s[i].f = ht_filter_create(&fp, NULL, why, sizeof why))) {
            snprintf(msg, (size_t)msglen, "hand node: filter: %s", why);
            ht_hand_node_destroy(n);
            return NULL;
        }
    n->step_us = (int64_t)llround(c->step_s * 1e6);
    n->wait_us = (int64_t)llround(c->max_wait_s * 1e6);
    n->stale_us = (int64_t)llround(c->stale_s * 1e6);
    n->cap_gyro = (size_t)(MAX_FLEX_S / c->step_s) + 2;
    n->gyro = malloc(n->cap_gyro * sizeof *n->gyro);
    n->buf_len = 65536;
    n->buf = malloc((size_t)n->buf_len);
    if (!n->gyro || !n->buf) {
        snprintf(msg, (size_t)msglen, "hand node: out of memory");
        ht_hand_node_destroy(n);
        return NULL;
    }
    return n;
}

void ht_hand_node_destroy(struct ht_hand_node *n)
{
    if (!n)
        return;
    for (int i = 0; i < n->n; i++)
        ht_filter_destroy(n->s[i].f);
    ht_hand_destroy(n->hand);
    free(n->gyro);
    free(n->buf);
    free(n);
}

void ht_hand_node_get_stats(const struct ht_hand_node *n, struct ht_hand_node_stats *s) { *s = n->st; }
int ht_hand_node_calibrated(const struct ht_hand_node *n) { return n->calibrated; }

/* The sensor's estimate at time t: its latest with utime <= t (the oldest kept if none is). NULL if none. */
static const struct est *at(const struct sensor *s, int64_t t)
{
    if (s->n_h == 0)
        return NULL;
    const struct est *best = NULL;
    for (int k = 0; k < s->n_h; k++) {
        const struct est *e = &s->h[(s->head - k + HIST) % HIST];
        best = e;
        if (e->utime <= t)
            return e;
    }
    return best;
}

static void publish_calibration(struct ht_hand_node *n, int64_t t, int ok, const char *text, const int8_t *has_axis,
                                const double *jp, const double *jc, const double *rms, const double *acc,
                                const double *q)
{
    char *seg[HT_HAND_MAX_SEGMENTS], *sen[HT_HAND_MAX_SEGMENTS];
    double mount[4 * HT_HAND_MAX_SEGMENTS];
    for (int i = 0; i < n->n; i++) {
        const ht_hand_segment_def *d = ht_hand_segment(n->hand, i);
        seg[i] = (char *)d->name;
        sen[i] = (char *)d->sensor;
        if (!ok || ht_hand_get_mount(n->hand, i, mount + 4 * i) != HT_HAND_OK) {
            memset(mount + 4 * i, 0, 4 * sizeof *mount);
            mount[4 * i] = 1;
        }
    }
    ht_hand_calibration_t m = {.utime = t, .model = n->c.model,
                               .status = ok ? HT_HAND_CALIBRATION_T_STATUS_OK : HT_HAND_CALIBRATION_T_STATUS_FAILED,
                               .message = (char *)text, .flex_s = n->flex_s, .pose_s = n->pose_s,
                               .n_segments = n->n, .segment = seg, .sensor = sen, .has_axis = (int8_t *)has_axis,
                               .n_vec = 3 * n->n, .j_parent = (double *)jp, .j_child = (double *)jc,
                               .axis_rms_rad_s = (double *)rms, .pose_accel_m_s2 = (double *)acc, .n_q = 4 * n->n,
                               .pose_q_wxyz = (double *)q, .mount_wxyz = mount};
    int len = ht_hand_calibration_t_encode(n->buf, 0, n->buf_len, &m);
    if (len > 0)
        n->pub(n->ctx, HT_CHANNEL_HAND_CALIBRATION, n->buf, len);
}

/* The end of the pose window: the axes from the flexing, then the pose; HAND_CALIBRATION either way. */
static void finish_calibration(struct ht_hand_node *n, int64_t t)
{
    int8_t has_axis[HT_HAND_MAX_SEGMENTS] = {0};
    double jp[3 * HT_HAND_MAX_SEGMENTS] = {0}, jc[3 * HT_HAND_MAX_SEGMENTS] = {0}, rms[HT_HAND_MAX_SEGMENTS] = {0};
    double acc[3 * HT_HAND_MAX_SEGMENTS] = {0}, q[4 * HT_HAND_MAX_SEGMENTS] = {0};
    char text[1024] = "";
    size_t used = 0;
    double (*gp)[3] = NULL, (*gc)[3] = NULL;
    if (n->n_gyro) {
        gp = malloc(n->n_gyro * sizeof *gp);
        gc = malloc(n->n_gyro * sizeof *gc);
    }
    for (int i = 0; i < n->n && gp && gc; i++) {
        int p = ht_hand_parent(n->hand, i);
        ht_joint_type jt = ht_hand_segment(n->hand, i)->joint;
        if (p < 0 || (jt != HT_JOINT_HINGE && jt != HT_JOINT_2DOF))
            continue;
        for (size_t k = 0; k < n->n_gyro; k++) {
            memcpy(gp[k], n->gyro[k][p], sizeof gp[k]);
            memcpy(gc[k], n->gyro[k][i], sizeof gc[k]);
        }
        ht_hand_err e = ht_hand_identify_axis((const double(*)[3])gp, (const double(*)[3])gc, n->n_gyro, jp + 3 * i,
                                              jc + 3 * i, rms + i);
        if (e == HT_HAND_OK)
            e = ht_hand_set_axis(n->hand, i, jp + 3 * i, jc + 3 * i);
        if (e == HT_HAND_OK) {
            has_axis[i] = 1;
        } else {
            memset(jp + 3 * i, 0, 3 * sizeof *jp);
            memset(jc + 3 * i, 0, 3 * sizeof *jc);
            int k = snprintf(text + used, sizeof text - used, "%s%s: no axis (%s)", used ? "; " : "",
                             ht_hand_segment(n->hand, i)->name, ht_hand_strerror(e));
            if (k > 0 && (size_t)k < sizeof text - used)
                used += (size_t)k;
        }
    }
    free(gp);
    free(gc);
    for (int i = 0; i < n->n; i++) {
        const struct est *e = at(&n->s[i], t);
        if (e)
            memcpy(q + 4 * i, e->q, 4 * sizeof *q);
        else
            q[4 * i] = 1;
        for (int j = 0; j < 3; j++)
            acc[3 * i + j] = n->n_acc ? n->acc_sum[i][j] / (double)n->n_acc : 0;
    }
    /* the pose must be still: a sensor that moved gives a wrong up (its mean accelerometer) and heading */
    int moved = 0;
    for (int i = 0; i < n->n && n->n_acc > 1; i++) {
        double gv = 0, av = 0, k = (double)n->n_acc;
        for (int j = 0; j < 3; j++) {
            double gm = n->gyr_sum[i][j] / k, am = n->acc_sum[i][j] / k;
            gv += fmax(0, n->gyr_sq[i][j] / k - gm * gm);
            av += fmax(0, n->acc_sq[i][j] / k - am * am);
        }
        double gs = sqrt(gv), as = sqrt(av);
        if (!(gs <= n->c.pose_max_gyro_std_rad_s && as <= n->c.pose_max_accel_std_m_s2)) {
            moved++;
            int w = snprintf(text + used, sizeof text - used,
                             "%s%s moved during the pose (gyro std %.3f rad/s, accel std %.2f m/s^2; limits %.3f, %.2f)",
                             used ? "; " : "", ht_hand_segment(n->hand, i)->sensor, gs, as,
                             n->c.pose_max_gyro_std_rad_s, n->c.pose_max_accel_std_m_s2);
            if (w > 0 && (size_t)w < sizeof text - used)
                used += (size_t)w;
        }
    }
    ht_hand_err e = moved ? HT_HAND_ERR_DATA
                          : ht_hand_calibrate_pose(n->hand, (const double(*)[4])q,
                                                   n->n_acc ? (const double(*)[3])acc : NULL, n->n);
    int ok = e == HT_HAND_OK;
    if (ok) {
        n->calibrated = 1;
        n->st.n_calibrations++;
    } else {
        n->st.n_calibration_failures++;
        if (!moved)
            snprintf(text + used, sizeof text - used, "%spose: %s", used ? "; " : "", ht_hand_strerror(e));
    }
    publish_calibration(n, t, ok, text, has_axis, jp, jc, rms, acc, q);
    n->phase = CAL_IDLE;
}

static void take_step(struct ht_hand_node *n, int64_t t)
{
    double q[HT_HAND_MAX_SEGMENTS][4];
    int stale[HT_HAND_MAX_SEGMENTS] = {0};
    const struct est *e[HT_HAND_MAX_SEGMENTS];
    for (int i = 0; i < n->n; i++) {
        e[i] = at(&n->s[i], t);
        if (!e[i])
            return; /* not before every sensor has an estimate */
        memcpy(q[i], e[i]->q, sizeof q[i]);
        stale[i] = t - e[i]->utime > n->stale_us || e[i]->utime > t;
    }
    n->st.n_steps++;
    if (n->phase_pending) {
        n->phase_pending = 0;
        n->phase_end = t + (int64_t)llround((n->phase == CAL_FLEX ? n->flex_s : n->pose_s) * 1e6);
    }
    if (n->phase == CAL_FLEX) {
        if (n->n_gyro < n->cap_gyro) {
            for (int i = 0; i < n->n; i++)
                memcpy(n->gyro[n->n_gyro][i], e[i]->gyro, sizeof n->gyro[0][0]);
            n->n_gyro++;
        }
        if (t >= n->phase_end) {
            n->phase = CAL_POSE;
            n->phase_end = t + (int64_t)llround(n->pose_s * 1e6);
        }
    } else if (n->phase == CAL_POSE) {
        for (int i = 0; i < n->n; i++)
            for (int j = 0; j < 3; j++) {
                n->acc_sum[i][j] += e[i]->accel[j];
                n->acc_sq[i][j] += e[i]->accel[j] * e[i]->accel[j];
                n->gyr_sum[i][j] += e[i]->gyro[j];
                n->gyr_sq[i][j] += e[i]->gyro[j] * e[i]->gyro[j];
            }
        n->n_acc++;
        if (t >= n->phase_end)
            finish_calibration(n, t);
    }
    if (!n->calibrated)
        return;
    ht_hand_segment_out out[HT_HAND_MAX_SEGMENTS];
    if (ht_hand_step(n->hand, n->c.step_s, (const double(*)[4])q, n->n, out) != HT_HAND_OK) {
        n->st.n_hand_errors++;
        return;
    }
    for (int i = 0; i < n->n; i++)
        if (stale[i]) {
            out[i].flags &= ~(uint32_t)HT_HAND_FLAG_VALID;
            n->st.n_stale++;
        }
    struct ht_hand_msg_buf b;
    ht_hand_joints_t m;
    if (ht_hand_msg_fill(n->hand, out, t, n->c.model, &b, &m) != 0)
        return;
    int len = ht_hand_joints_t_encode(n->buf, 0, n->buf_len, &m);
    if (len > 0) {
        n->pub(n->ctx, HT_CHANNEL_HAND_JOINTS, n->buf, len);
        n->st.n_published++;
    }
}

/* Takes the steps that are due: every sensor past t, or the newest sample max_wait past t. */
static void advance(struct ht_hand_node *n)
{
    if (!n->next_t) {
        for (int i = 0; i < n->n; i++)
            if (n->s[i].n_h == 0)
                return;
        int64_t t0 = n->s[0].last_utime;
        for (int i = 1; i < n->n; i++)
            if (n->s[i].last_utime < t0)
                t0 = n->s[i].last_utime;
        n->next_t = t0 - t0 % n->step_us + n->step_us;
    }
    for (int k = 0;; k++) {
        int64_t t = n->next_t, all = INT64_MAX;
        for (int i = 0; i < n->n; i++)
            if (n->s[i].last_utime < all)
                all = n->s[i].last_utime;
        if (!(all >= t || n->newest >= t + n->wait_us))
            return;
        if (k == MAX_CATCH_UP) { /* a gap: jump to the present */
            int64_t to = n->newest - n->wait_us;
            to = to - to % n->step_us;
            if (to > t) {
                n->st.n_skipped_steps += (to - t) / n->step_us;
                n->next_t = to;
            }
            k = 0;
            t = n->next_t;
            if (!(all >= t || n->newest >= t + n->wait_us))
                return;
        }
        take_step(n, t);
        n->next_t = t + n->step_us;
    }
}

/* The median of the sensors' last stamps (those with a sample): the glove's present. 0 if none. */
static int64_t median_last(const struct ht_hand_node *n)
{
    int64_t v[HT_HAND_MAX_SEGMENTS];
    int k = 0;
    for (int i = 0; i < n->n; i++)
        if (n->s[i].n_h) {
            int64_t x = n->s[i].last_utime;
            int j = k++;
            while (j > 0 && v[j - 1] > x) { /* insertion sort: 32 at most */
                v[j] = v[j - 1];
                j--;
            }
            v[j] = x;
        }
    return k ? v[(k - 1) / 2] : 0;
}

static void feed_imu(struct ht_hand_node *n, const char *name, const void *data, int len)
{
    int i = ht_hand_find_sensor(n->hand, name);
    if (i < 0) {
        n->st.n_unknown_sensor++;
        return;
    }
    ht_imu_t m;
    if (ht_imu_t_decode(data, 0, len, &m) < 0) {
        n->st.n_decode_errors++;
        return;
    }
    struct sensor *s = &n->s[i];
    int ok = m.sensor && strcmp(m.sensor, name) == 0 && m.utime > 0;
    if (!ok) {
        n->st.n_decode_errors++;
    } else if (s->n_h && m.utime <= s->last_utime) {
        n->st.n_out_of_order++;
    } else if (n->newest && m.utime > median_last(n) + MAX_AHEAD_US && ++s->n_ahead < AHEAD_ACCEPT) {
        n->st.n_ahead++; /* a stamp from the future would stop this sensor (and the grid) for good */
    } else {
        s->n_ahead = 0;
        ht_filter_sample fs;
        memset(&fs, 0, sizeof fs);
        fs.t_us = m.device_utime >= 0 ? m.device_utime : m.utime;
        memcpy(fs.gyro_rad_s, m.gyro_rad_s, sizeof fs.gyro_rad_s);
        memcpy(fs.accel_m_s2, m.accel_m_s2, sizeof fs.accel_m_s2);
        memcpy(fs.mag_ut, m.mag_ut, sizeof fs.mag_ut);
        fs.has_mag = n->c.hand.heading == HT_HEADING_MAG && m.has_mag;
        ht_filter_output o;
        if (ht_filter_step(s->f, &fs, &o, NULL) != HT_FILTER_OK) {
            n->st.n_rejected++;
        } else {
            if (!s->have_r && ht_filter_ref_to_enu(s->f, s->r) == HT_FILTER_OK)
                s->have_r = 1;
            s->head = (s->head + 1) % HIST;
            if (s->n_h < HIST)
                s->n_h++;
            struct est *e = &s->h[s->head];
            e->utime = m.utime;
            if (s->have_r)
                ht_qmul(s->r, o.q_wxyz, e->q);
            else
                memcpy(e->q, o.q_wxyz, sizeof e->q);
            memcpy(e->gyro, m.gyro_rad_s, sizeof e->gyro);
            memcpy(e->accel, m.accel_m_s2, sizeof e->accel);
            s->last_utime = m.utime;
            if (m.utime > n->newest)
                n->newest = m.utime;
        }
    }
    ht_imu_t_decode_cleanup(&m);
    if (ok)
        advance(n);
}

static void feed_command(struct ht_hand_node *n, const void *data, int len)
{
    ht_hand_calibrate_t m;
    if (ht_hand_calibrate_t_decode(data, 0, len, &m) < 0) {
        n->st.n_decode_errors++;
        return;
    }
    ht_hand_calibrate_t_decode_cleanup(&m);
    if (!((m.flex_s == 0 || (m.flex_s >= 2 && m.flex_s <= MAX_FLEX_S)) && m.pose_s >= 0.2 && m.pose_s <= MAX_POSE_S)) {
        n->st.n_bad_commands++;
        return;
    }
    /* from the next step on (a command during a calibration starts it over) */
    n->flex_s = m.flex_s;
    n->pose_s = m.pose_s;
    n->n_gyro = 0;
    n->n_acc = 0;
    memset(n->acc_sum, 0, sizeof n->acc_sum);
    memset(n->acc_sq, 0, sizeof n->acc_sq);
    memset(n->gyr_sum, 0, sizeof n->gyr_sum);
    memset(n->gyr_sq, 0, sizeof n->gyr_sq);
    int64_t t = n->next_t;
    n->phase_pending = t == 0;
    if (m.flex_s > 0) {
        n->phase = CAL_FLEX;
        n->phase_end = t + (int64_t)llround(m.flex_s * 1e6);
    } else {
        n->phase = CAL_POSE;
        n->phase_end = t + (int64_t)llround(m.pose_s * 1e6);
    }
}

void ht_hand_node_feed(struct ht_hand_node *n, const char *chan, const void *data, int len)
{
    n->st.n_in++;
    if (!chan || !data || len < 0) {
        n->st.n_decode_errors++;
        return;
    }
    if (strncmp(chan, "IMU_", 4) == 0)
        feed_imu(n, chan + 4, data, len);
    else if (strcmp(chan, HT_CHANNEL_HAND_CALIBRATE) == 0)
        feed_command(n, data, len);
}
