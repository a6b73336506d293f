#include "filter_node.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_channels.h"
#include "ht_filter_sample_conv.h"
#include "ht_hand_pose_t.h"
#include "ht_log.h"
#include "ht_quat.h"
#include "ht_time.h"
#include "ht_udpm.h"

#define HT_NODE_STR_(x) #x
#define HT_NODE_STR(x) HT_NODE_STR_(x)

struct sensor {
    char name[64];
    ht_filter *f[HT_MODE_COUNT_];
    char orient_chan[HT_MODE_COUNT_][96], diag_chan[HT_MODE_COUNT_][96];
    ht_filter_output last[HT_MODE_COUNT_];
    int64_t last_seq, n;
    int64_t last_rx_us; /* monotonic time of its last sample */
    int have, reserved;
};

struct ht_filter_node {
    struct ht_filter_node_cfg cfg;
    lcm_t *lcm;               /* publishing (and the fallback for what tx cannot send) */
    struct ht_udpm_tx *tx;    /* batched publishing, or NULL */
    lcm_t *lcm_in;            /* receiving through liblcm, or NULL (ht_filter_node_feed) */
    lcm_subscription_t *sub;
    struct ht_ratelimit rl_decode;
    char res[HT_NODE_MAX_SENSORS][HT_NODE_MAX_NAME + 1]; /* reserved: cfg.reserved and the allowed */
    int n_res, n_res_present; /* reserved sensors, and those that have their slot */
    int64_t last_expire_scan;
    int warned_name;
    struct { char name[HT_NODE_MAX_NAME + 1]; int64_t at_us; } gone[HT_NODE_MAX_SENSORS]; /* recently expired */
    int n_gone;
    struct sensor s[HT_NODE_MAX_SENSORS];
    int n_sensors;
    char allow[HT_NODE_MAX_SENSORS][64];
    int n_allow;
    double rel0[4];  /* the first relative pose: flexion is measured from it */
    int have_rel0;
    struct ht_filter_node_stats st;
    struct ht_ratelimit rl;
};

void ht_filter_node_cfg_default(struct ht_filter_node_cfg *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->modes[0] = HT_MODE_ROBUST;
    cfg->n_modes = 1;
    cfg->hand = "HAND";
    cfg->index = "INDEX";
    cfg->diag_every = 10;
    cfg->expire_s = HT_NODE_EXPIRE_S_DEFAULT;
}

int ht_filter_node_reserve(struct ht_filter_node_cfg *cfg, const char *name, char *msg, size_t msglen)
{
    size_t len = strlen(name);
    if (len == 0 || len > HT_NODE_MAX_NAME) {
        snprintf(msg, msglen, "sensor name '%s': %s", name,
                 len ? "longer than " HT_NODE_STR(HT_NODE_MAX_NAME) " characters" : "empty");
        return -1;
    }
    for (int i = 0; i < cfg->n_reserved; i++)
        if (strcmp(cfg->reserved[i], name) == 0)
            return 0;
    if (cfg->n_reserved == HT_NODE_MAX_SENSORS) {
        snprintf(msg, msglen, "more than %d sensors configured", HT_NODE_MAX_SENSORS);
        return -1;
    }
    cfg->reserved[cfg->n_reserved++] = name;
    return 0;
}

int ht_filter_node_parse_modes(struct ht_filter_node_cfg *cfg, const char *csv, char *msg, size_t msglen)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", csv);
    cfg->n_modes = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        ht_filter_mode m;
        if (strcmp(t, "all") == 0) {
            for (int i = 0; i < HT_MODE_COUNT_; i++)
                cfg->modes[i] = (ht_filter_mode)i;
            cfg->n_modes = HT_MODE_COUNT_;
            continue;
        }
        if (ht_filter_mode_parse(t, &m) != 0) {
            snprintf(msg, msglen, "unknown filter mode '%s' (gmv, gmv-d, gmvdmk, gyro, robust, all)", t);
            return -1;
        }
        for (int i = 0; i < cfg->n_modes; i++)
            if (cfg->modes[i] == m) {
                snprintf(msg, msglen, "filter mode '%s' listed twice", t);
                return -1;
            }
        if (cfg->n_modes < HT_MODE_COUNT_)
            cfg->modes[cfg->n_modes++] = m;
    }
    if (cfg->n_modes == 0) {
        snprintf(msg, msglen, "no filter mode given");
        return -1;
    }
    return 0;
}

static int is_reserved(const struct ht_filter_node *n, const char *name)
{
    for (int i = 0; i < n->n_res; i++)
        if (strcmp(n->res[i], name) == 0)
            return 1;
    return 0;
}

/* Frees the slots of the sensors (not reserved) silent for cfg.expire_s;
 * looked at 4 times a second at most, and whenever the table is full. */
static void expire_silent(struct ht_filter_node *n, int64_t now, int force)
{
    if (n->cfg.expire_s <= 0 || (!force && now - n->last_expire_scan < 250000))
        return;
    n->last_expire_scan = now;
    const int64_t lim = (int64_t)(n->cfg.expire_s * 1e6);
    for (int i = n->n_sensors - 1; i >= 0; i--) {
        struct sensor *s = &n->s[i];
        if (s->reserved || now - s->last_rx_us <= lim)
            continue;
        HT_INFO("sensor %s: no sample for %.1f s: its slot is freed (a fresh filter if it comes back)", s->name,
                (double)(now - s->last_rx_us) / 1e6);
        int g = n->n_gone < HT_NODE_MAX_SENSORS ? n->n_gone++ : (int)(n->st.n_expired % HT_NODE_MAX_SENSORS);
        size_t len = strnlen(s->name, sizeof n->gone[g].name - 1); /* (snprintf: gcc -O1 -Wrestrict, both in n) */
        memcpy(n->gone[g].name, s->name, len);
        n->gone[g].name[len] = 0;
        n->gone[g].at_us = s->last_rx_us;
        n->st.n_expired++;
        for (int k = 0; k < n->cfg.n_modes; k++)
            ht_filter_destroy(s->f[k]);
        if (i != n->n_sensors - 1)
            *s = n->s[n->n_sensors - 1];
        n->n_sensors--;
        n->st.n_sensors = n->n_sensors;
    }
}

static struct sensor *find_sensor(struct ht_filter_node *n, const char *name, int64_t now)
{
    for (int i = 0; i < n->n_sensors; i++)
        if (strcmp(n->s[i].name, name) == 0)
            return &n->s[i];
    size_t len = strnlen(name, HT_NODE_MAX_NAME + 1);
    if (len == 0 || len > HT_NODE_MAX_NAME) {
        n->st.n_name_refused++;
        if (!n->warned_name) {
            n->warned_name = 1;
            HT_WARN("a sensor name %s (%.20s...): its samples are refused and counted (warned once)",
                    len ? "longer than " HT_NODE_STR(HT_NODE_MAX_NAME) " characters" : "that is empty", name);
        }
        return NULL;
    }
    if (n->n_allow) {
        int ok = 0;
        for (int i = 0; i < n->n_allow; i++)
            ok |= strcmp(n->allow[i], name) == 0;
        if (!ok) {
            n->st.n_ignored++;
            return NULL;
        }
    }
    const int reserved = is_reserved(n, name);
    /* the slots kept for the configured sensors that have none yet */
    const int keep = reserved ? 0 : n->n_res - n->n_res_present;
    if (n->n_sensors + keep >= HT_NODE_MAX_SENSORS)
        expire_silent(n, now, 1);
    if (n->n_sensors + keep >= HT_NODE_MAX_SENSORS) {
        n->st.n_ignored++;
        n->st.n_table_full++;
        if (ht_ratelimit_ok(&n->rl, now, 1000000))
            HT_WARN("sensor table full (%d slots, %d kept for configured sensors): ignoring '%s' (%lld samples so "
                    "far; a slot not configured is freed after %.0f s without a sample, if --expire-s > 0)",
                    HT_NODE_MAX_SENSORS, keep, name, (long long)n->st.n_table_full, n->cfg.expire_s);
        return NULL;
    }
    struct sensor *s = &n->s[n->n_sensors];
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    for (int k = 0; k < n->cfg.n_modes; k++) {
        ht_filter_params p;
        ht_filter_params_default(&p, n->cfg.modes[k]);
        s->f[k] = ht_filter_create(&p, NULL, NULL, 0);
        const char *mode = k == 0 ? NULL : ht_filter_mode_name(n->cfg.modes[k]);
        if (!s->f[k] || ht_mode_channel(s->orient_chan[k], sizeof s->orient_chan[k], "ORIENT_", name, mode) != 0 ||
            ht_mode_channel(s->diag_chan[k], sizeof s->diag_chan[k], "FILTER_DIAG_", name, mode) != 0) {
            HT_WARN("cannot set up sensor '%s'", name);
            for (int j = 0; j <= k; j++)
                ht_filter_destroy(s->f[j]);
            return NULL;
        }
    }
    s->reserved = reserved;
    s->last_rx_us = now;
    n->n_res_present += reserved;
    n->n_sensors++;
    n->st.n_sensors = n->n_sensors;
    HT_INFO("sensor %s: %d mode(s), primary %s on %s", name, n->cfg.n_modes, ht_filter_mode_name(n->cfg.modes[0]),
            s->orient_chan[0]);
    for (int g = 0; g < n->n_gone; g++)
        if (strcmp(n->gone[g].name, name) == 0) {
            HT_INFO("sensor %s is back after %.1f s without a sample: a fresh filter (reference frame and bias "
                    "start again)", name, (double)(now - n->gone[g].at_us) / 1e6);
            n->gone[g] = n->gone[--n->n_gone];
            break;
        }
    return s;
}

/* Publishes through the batched transmitter when there is one (sent at the
 * caller's next ht_udpm_tx_flush), else, or for a message too large for one
 * datagram, through liblcm. 0 on success. */
static int node_publish(struct ht_filter_node *n, const char *chan, const uint8_t *buf, int len)
{
    if (n->tx) {
        ht_udpm_err e = ht_udpm_tx_queue(n->tx, chan, buf, (size_t)len);
        if (e != HT_UDPM_ERR_SIZE)
            return 0; /* queued (a failed send of earlier datagrams is counted by tx) */
    }
    if (lcm_publish(n->lcm, chan, buf, (unsigned)len) == 0)
        return 0;
    n->st.n_publish_errors++;
    return -1;
}

#define DEFINE_PUBLISH(type)                                                                                          \
    static int publish_##type(struct ht_filter_node *n, const char *chan, const type *m)                             \
    {                                                                                                                 \
        uint8_t buf[HT_UDPM_SHORT_MAX];                                                                               \
        int len = type##_encoded_size(m);                                                                             \
        if (len <= 0 || len > (int)sizeof buf || type##_encode(buf, 0, len, m) != len) {                              \
            int r = type##_publish(n->lcm, chan, m); /* large: liblcm fragments it */                                 \
            if (r != 0)                                                                                               \
                n->st.n_publish_errors++;                                                                             \
            return r;                                                                                                 \
        }                                                                                                             \
        return node_publish(n, chan, buf, len);                                                                       \
    }
DEFINE_PUBLISH(ht_orient_t)
DEFINE_PUBLISH(ht_filter_diag_t)
DEFINE_PUBLISH(ht_hand_pose_t)

static void publish_pose(struct ht_filter_node *n, struct sensor *hand, struct sensor *index, int64_t utime)
{
    double rh[4], ri[4], qh[4], qi[4], hc[4], rel[4];
    if (ht_filter_ref_to_enu(hand->f[0], rh) != HT_FILTER_OK || ht_filter_ref_to_enu(index->f[0], ri) != HT_FILTER_OK)
        return;
    ht_qmul(rh, hand->last[0].q_wxyz, qh); /* both in the common ENU frame */
    ht_qmul(ri, index->last[0].q_wxyz, qi);
    ht_qconj(qh, hc);
    ht_qmul(hc, qi, rel);
    if (!n->have_rel0) {
        memcpy(n->rel0, rel, sizeof rel);
        n->have_rel0 = 1;
    }

    ht_hand_pose_t m = {0};
    m.utime = utime;
    m.mode = (char *)ht_filter_mode_name(n->cfg.modes[0]);
    m.hand_seq = hand->last_seq;
    m.index_seq = index->last_seq;
    memcpy(m.q_hand_wxyz, qh, sizeof qh);
    memcpy(m.q_index_wxyz, qi, sizeof qi);
    memcpy(m.q_index_rel_hand_wxyz, rel, sizeof rel);
    m.flexion_rad = ht_qangle(n->rel0, rel);
    m.valid = (hand->last[0].flags & HT_FILTER_FLAG_VALID) && (index->last[0].flags & HT_FILTER_FLAG_VALID);
    publish_ht_hand_pose_t(n, HT_CHANNEL_HAND_POSE, &m);
}

static void process_imu(struct ht_filter_node *n, const ht_imu_t *m)
{
    const int64_t now = ht_mono_us();
    expire_silent(n, now, 0);
    struct sensor *s = find_sensor(n, m->sensor, now);
    if (!s)
        return;
    s->last_rx_us = now;
    n->st.n_in++;
    if (s->have && m->seq != s->last_seq + 1)
        n->st.n_seq_gaps++;
    s->last_seq = m->seq;
    s->have = 1;
    s->n++;
    ht_filter_sample smp;
    ht_imu_to_sample(m, &smp);
    for (int k = 0; k < n->cfg.n_modes; k++) {
        ht_filter_diag d;
        int want_diag = n->cfg.diag_every > 0 && (s->n % n->cfg.diag_every) == 0;
        if (ht_filter_step(s->f[k], &smp, &s->last[k], want_diag ? &d : NULL) != HT_FILTER_OK && k == 0)
            n->st.n_rejected++;
        const char *mode = ht_filter_mode_name(n->cfg.modes[k]);
        ht_orient_t o;
        ht_fill_orient(&o, m, mode, &s->last[k]);
        if (publish_ht_orient_t(n, s->orient_chan[k], &o) == 0)
            n->st.n_published++;
        if (want_diag) {
            ht_filter_diag_t dm;
            ht_fill_diag(&dm, m, mode, &d);
            publish_ht_filter_diag_t(n, s->diag_chan[k], &dm);
        }
    }
    if (n->cfg.hand && n->cfg.index && (strcmp(s->name, n->cfg.hand) == 0 || strcmp(s->name, n->cfg.index) == 0)) {
        struct sensor *h = NULL, *i = NULL;
        for (int j = 0; j < n->n_sensors; j++) {
            if (strcmp(n->s[j].name, n->cfg.hand) == 0)
                h = &n->s[j];
            if (strcmp(n->s[j].name, n->cfg.index) == 0)
                i = &n->s[j];
        }
        if (h && i && h->have && i->have && s == i) /* once per index sample */
            publish_pose(n, h, i, m->utime);
    }
}

static void on_lcm_message(const lcm_recv_buf_t *rbuf, const char *chan, void *user)
{
    ht_filter_node_feed(user, chan, rbuf->data, rbuf->data_size);
}

void ht_filter_node_feed(struct ht_filter_node *n, const char *chan, const uint8_t *data, uint32_t len)
{
    ht_imu_t m;
    if (len > INT32_MAX || ht_imu_t_decode(data, 0, (int)len, &m) < 0) {
        n->st.n_decode_errors++;
        if (ht_ratelimit_ok(&n->rl_decode, ht_mono_us(), 1000000))
            HT_WARN("%s: a message that does not decode as ht_imu_t (%u bytes; %lld so far)", chan, len,
                    (long long)n->st.n_decode_errors);
        return;
    }
    process_imu(n, &m);
    ht_imu_t_decode_cleanup(&m);
}

struct ht_filter_node *ht_filter_node_create(const struct ht_filter_node_cfg *cfg, lcm_t *lcm_out,
                                             struct ht_udpm_tx *tx)
{
    struct ht_filter_node *n = calloc(1, sizeof *n);
    if (!n)
        return NULL;
    n->cfg = *cfg;
    n->lcm = lcm_out;
    n->tx = tx;
    if (cfg->sensors) {
        char buf[1024];
        snprintf(buf, sizeof buf, "%s", cfg->sensors);
        for (char *save = NULL, *t = strtok_r(buf, ",", &save); t && n->n_allow < HT_NODE_MAX_SENSORS;
             t = strtok_r(NULL, ",", &save))
            snprintf(n->allow[n->n_allow++], 64, "%s", t);
    }
    for (int i = 0; i < cfg->n_reserved + n->n_allow; i++) {
        const char *name = i < cfg->n_reserved ? cfg->reserved[i] : n->allow[i - cfg->n_reserved];
        if (!is_reserved(n, name) && n->n_res < HT_NODE_MAX_SENSORS)
            snprintf(n->res[n->n_res++], sizeof n->res[0], "%s", name);
    }
    n->cfg.n_reserved = 0; /* the names are copied: the caller's strings are not kept */
    return n;
}

int ht_filter_node_subscribe(struct ht_filter_node *n, lcm_t *lcm_in)
{
    /* raw messages, decoded (and any that do not decode counted) by ht_filter_node_feed */
    n->sub = lcm_subscribe(lcm_in, HT_FILTER_NODE_CHANNELS, on_lcm_message, n);
    if (!n->sub)
        return -1;
    n->lcm_in = lcm_in;
    /* 16 sensors x 1 kHz must never overflow the receive queue */
    lcm_subscription_set_queue_capacity(n->sub, 100000);
    return 0;
}

void ht_filter_node_destroy(struct ht_filter_node *n)
{
    if (!n)
        return;
    if (n->sub)
        lcm_unsubscribe(n->lcm_in, n->sub);
    for (int i = 0; i < n->n_sensors; i++)
        for (int k = 0; k < n->cfg.n_modes; k++)
            ht_filter_destroy(n->s[i].f[k]);
    free(n);
}

void ht_filter_node_get_stats(const struct ht_filter_node *n, struct ht_filter_node_stats *s) { *s = n->st; }
