/* ht-yost-emulator: a Yost 3-Space USB sensor on a pseudo-terminal.
 * Speaks the 2.x protocol of a wired sensor (yost_emu.c: every command of
 * the API's table parsed, every get of the data model answered) and runs a
 * filter loop at --filter-hz over a motion + sensor model (publishing its
 * ground truth on LCM for every sample that leaves it, streamed or
 * answered), or replays a FIUMARGDB recording at its real rate. Fault
 * injection: dropped bytes, flipped bits, garbage bursts, stalls,
 * disconnect/reconnect. */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "ht_dataset.h"
#include "ht_ground_truth_t.h"
#include "ht_hand.h"
#include "ht_hand_joints_t.h"
#include "ht_hand_sim.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_sim.h"
#include "ht_time.h"
#include "yost3_emu.h"
#include "yost_dongle_emu.h"
#include "yost_emu.h"


struct opts {
    const char *link, *sensor, *source, *lcm_url, *stats_file, *sent_csv, *rx_log;
    uint64_t serial;
    uint64_t seed;
    int protocol; /* 2: firmware 2.x (yost_emu.c), 3: 3.x (yost3_emu.c) */
    double drop_p, flip_p, flip_lid_p;
    double stall_at, stall_for, disc_at, disc_for, garbage_at, duration;
    int garbage_n;
    int clock_mono, truth;
    double filter_hz;
    int filter_hz_given;
    int64_t epoch_us; /* --epoch-us: the motion's t = 0 on the wall clock (0 = this process's start) */
    int axis_dir; /* --axis-dir: the committed axis directions (0x8F), default 0x00 */
    int dongle_n; /* --dongle N: a wireless dongle with N sensors at logical ids 0..N-1 (0: a wired sensor) */
    int oor_lid;  /* --out-of-range LID:AT[:FOR]: that sensor leaves the radio's range AT s into streaming */
    double oor_at, oor_for;
    int flip_reply_keys; /* --flip-reply-key N: 3.x, the first N settings read replies damaged in a key */
    int bad_get_header;  /* --bad-get-header: 2.x, 0xDE reads back another header: 1 always, 2 after a replug */
    int ascii_noise;     /* --ascii-noise: 3.x, a 0x00 byte before each ASCII answer (the probe's) */
    int stray_cmd;          /* --stray-byte CMD: a 0x00 before every F9 reply to CMD; -1 none */
    double clock_set_at;    /* --clock-set AT:US: the sensor clock set to US AT s into the first stream; -1 none */
    uint64_t clock_set_us;
    double bad_at;          /* --bad-packet-at AT:KIND: one streamed packet AT s into the first stream; -1 none */
    int bad_kind;           /* 1 status (a failure status byte), 2 ts63 (3.x: a time stamp >= 2^63) */
};

struct stats {
    uint64_t packets_sent, packets_faulted, ts_only_faults, bytes_dropped, bits_flipped, garbage_bytes;
    uint64_t disconnects, stall_windows, samples, truths;
    uint64_t repeated; /* streamed packets that carried the previous packet's sample again (the stream
                          outran the filter loop: same time stamp, same values) */
    uint64_t write_drops; /* writes given up on: nobody read the pty for 100 ms */
    uint64_t lid_flips;   /* --flip-lid: packets whose logical id byte was changed */
    uint64_t stray_bytes; /* --stray-byte: bytes written before replies */
    uint64_t bad_packets; /* --bad-packet-at: packets sent with the fault */
};

struct emu_run {
    struct opts o;
    struct stats st;
    struct ht_yost_emu emu;
    struct ht_yost3_emu emu3; /* --protocol 3: mirrored into emu's streaming state (emu3_mirror) */
    int master, slave;
    char slave_name[128];
    lcm_t *lcm;
    FILE *sent;
    FILE *rx; /* --rx-log: every byte the host wrote, as read */
    char truth_chan[96];
    struct ht_sim sim;
    struct ht_hand_sim *hand; /* --source hand16:/hand2:SENSOR: the whole glove's motion, this segment streamed */
    int hand_seg;
    char hand_truth_chan[96];
    struct ht_dataset_row *rows;
    int64_t n_rows, row;
    uint64_t rng;
    int64_t start_mono, stream_start_mono;
    int streaming3;   /* 3.x: the schedule below runs (2.x: the protocol state's, ht_yost_emu_stream_due) */
    int64_t next_due; /* 3.x: when the next packet is due (host clock) */
    int64_t last_mono_stamp; /* --clock mono: the last packet's stamp (host clock) */
    /* the filter loop's current output: sample index (tick), its model sample and truth */
    int64_t tick, truth_tick, sent_tick;
    int64_t period_us;
    struct ht_yost_emu_sample cur;
    ht_ground_truth_t cur_truth;
    double cur_q[4];
    /* --dongle: this run is the dongle (the link, its faults and stats); wl[] its sensors, each a
     * run of its own (model, truth, counters) that never owns the pty */
    struct ht_yost_dongle_emu dongle;
    struct emu_run *wl;
    int lid; /* a wireless sensor's logical id; -1 a wired sensor or the dongle */
    char name_buf[64];
    int bad_pending; /* --bad-packet-at: the next streamed packet gets the fault */
    int inject_faulted; /* the packet being sent was faulted on purpose (counted as faulted by emit) */
};

static double urand(struct emu_run *r)
{
    r->rng = r->rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(r->rng >> 11) / 9007199254740992.0;
}

static int open_pty(struct emu_run *r)
{
    r->master = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (r->master < 0 || grantpt(r->master) != 0 || unlockpt(r->master) != 0) {
        HT_ERROR("cannot create a pseudo-terminal: %s", strerror(errno));
        return -1;
    }
    snprintf(r->slave_name, sizeof r->slave_name, "%s", ptsname(r->master));
    /* keep a slave fd open: the line stays up while the driver reconnects, and raw mode sticks */
    r->slave = open(r->slave_name, O_RDWR | O_NOCTTY);
    struct termios t;
    if (r->slave >= 0 && tcgetattr(r->slave, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(r->slave, TCSANOW, &t);
    }
    unlink(r->o.link);
    if (symlink(r->slave_name, r->o.link) != 0) {
        HT_ERROR("symlink %s -> %s: %s", r->o.link, r->slave_name, strerror(errno));
        return -1;
    }
    HT_INFO("sensor %s on %s (-> %s)", r->o.sensor, r->o.link, r->slave_name);
    return 0;
}

static void close_pty(struct emu_run *r)
{
    unlink(r->o.link);
    if (r->slave >= 0)
        close(r->slave);
    if (r->master >= 0)
        close(r->master);
    r->slave = r->master = -1;
}

static void write_stats(struct emu_run *r)
{
    if (!r->o.stats_file)
        return;
    char tmp[600];
    snprintf(tmp, sizeof tmp, "%s.tmp", r->o.stats_file);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return;
    fprintf(f,
            "{\"packets_sent\": %llu, \"packets_faulted\": %llu, \"ts_only_faults\": %llu, \"bytes_dropped\": %llu, "
            "\"bits_flipped\": %llu, \"garbage_bytes\": %llu, \"disconnects\": %llu, \"stall_windows\": %llu, "
            "\"commands\": %llu, \"bad_checksum\": %llu, \"unsupported\": %llu, \"commits\": %llu, "
            "\"resets\": %llu, \"truths\": %llu, \"streaming\": %d, \"interval_us\": %u, \"repeated\": %llu, "
            "\"write_drops\": %llu, \"damaged_replies\": %llu, \"stray_bytes\": %llu, \"bad_packets\": %llu}\n",
            (unsigned long long)r->st.packets_sent, (unsigned long long)r->st.packets_faulted,
            (unsigned long long)r->st.ts_only_faults, (unsigned long long)r->st.bytes_dropped,
            (unsigned long long)r->st.bits_flipped, (unsigned long long)r->st.garbage_bytes,
            (unsigned long long)r->st.disconnects, (unsigned long long)r->st.stall_windows,
            (unsigned long long)r->emu.n_commands, (unsigned long long)r->emu.n_bad_checksum,
            (unsigned long long)r->emu.n_unsupported, (unsigned long long)r->emu.n_commits,
            (unsigned long long)r->emu.n_resets, (unsigned long long)r->st.truths, r->emu.streaming,
            r->emu.interval_us, (unsigned long long)r->st.repeated, (unsigned long long)r->st.write_drops,
            (unsigned long long)r->emu3.n_damaged_replies, (unsigned long long)r->st.stray_bytes,
            (unsigned long long)r->st.bad_packets);
    if (r->o.dongle_n) { /* the dongle's counters and each sensor's, one line each (the file stays one JSON object) */
        fseek(f, -2, SEEK_CUR); /* before the closing "}\n" */
        fprintf(f, ", \"wl_commands\": %llu, \"wl_failures\": %llu, \"paused_drops\": %llu, \"queue_drops\": %llu, "
                   "\"lid_flips\": %llu, \"sensors\": [",
                (unsigned long long)r->dongle.n_wl_commands, (unsigned long long)r->dongle.n_wl_failures,
                (unsigned long long)r->dongle.n_paused_drops, (unsigned long long)r->dongle.n_queue_drops,
                (unsigned long long)r->st.lid_flips);
        for (int i = 0; i < r->o.dongle_n; i++) {
            const struct emu_run *w = &r->wl[i];
            fprintf(f, "%s\n  {\"lid\": %d, \"name\": \"%s\", \"serial\": %u, \"packets_sent\": %llu, "
                       "\"packets_faulted\": %llu, \"truths\": %llu, \"streaming\": %d, \"in_range\": %d, "
                       "\"commits\": %llu, \"repeated\": %llu}",
                    i ? "," : "", w->lid, w->o.sensor, w->emu.serial, (unsigned long long)w->st.packets_sent,
                    (unsigned long long)w->st.packets_faulted, (unsigned long long)w->st.truths, w->emu.streaming,
                    r->dongle.in_range[i], (unsigned long long)w->emu.n_commits, (unsigned long long)w->st.repeated);
        }
        fprintf(f, "]}\n");
    }
    fclose(f);
    rename(tmp, r->o.stats_file);
}

/* 3.x: the 64-bit clock (us since power-up), with the `timestamp` setting's offset */
static uint64_t sensor_clock64(struct emu_run *r, int64_t mono)
{
    return r->o.clock_mono ? (uint64_t)mono : (uint64_t)(mono - r->start_mono);
}

/* 3.x: the main loop and the stats read emu's streaming state and counters; emu3 sets them */
static void emu3_mirror(struct emu_run *r)
{
    if (r->o.protocol != 3)
        return;
    r->emu.streaming = r->emu3.streaming;
    r->emu.interval_us = r->emu3.interval_us;
    r->emu.delay_us = r->emu3.delay_us;
    r->emu.n_commands = r->emu3.n_commands + r->emu3.n_settings_reads + r->emu3.n_settings_writes + r->emu3.n_ascii;
    r->emu.n_bad_checksum = r->emu3.n_bad_checksum;
    r->emu.n_unsupported = r->emu3.n_unsupported;
    r->emu.n_commits = r->emu3.n_commits;
}

/* right-handed SI (handtrack) -> the sensor's natural left-handed axes and units */
static void to_natural(const double g[3], const double a[3], const double m[3], const double q[4], double conf,
                       struct ht_yost_data *d)
{
    const double G = 9.80665;
    memset(d, 0, sizeof *d);
    d->gyro_rad_s[0] = (float)-g[0];
    d->gyro_rad_s[1] = (float)-g[1];
    d->gyro_rad_s[2] = (float)g[2];
    d->accel_g[0] = (float)(a[0] / G);
    d->accel_g[1] = (float)(a[1] / G);
    d->accel_g[2] = (float)(-a[2] / G);
    d->mag_gauss[0] = (float)(m[0] / 100.0);
    d->mag_gauss[1] = (float)(m[1] / 100.0);
    d->mag_gauss[2] = (float)(-m[2] / 100.0);
    d->quat_xyzw[0] = (float)-q[1];
    d->quat_xyzw[1] = (float)-q[2];
    d->quat_xyzw[2] = (float)q[3];
    d->quat_xyzw[3] = (float)q[0];
    d->confidence = (float)conf;
    d->has_gyro = d->has_accel = d->has_mag = d->has_quat = d->has_confidence = 1;
}

/* temperature of the model: 25 C, slowly varying (+-0.5 C over 5 min) */
static float temp_at(int64_t t_us)
{
    return (float)(25.0 + 0.5 * sin(6.283185307179586 * (double)t_us * 1e-6 / 300.0));
}

/* The glove: every emulator of it steps the same motion (same seed, same --epoch-us); this one
 * streams its segment's IMU, and the root segment's also publishes the joint-angle truth on
 * HAND_JOINTS_TRUTH (ht_hand_joints_t, heading "truth"). */
static void publish_hand_truth(struct emu_run *r, const struct ht_hand_sim_sample *s)
{
    ht_hand_segment_def d[HT_HAND_MAX_SEGMENTS];
    int n = s->n == 16 ? ht_hand_model_glove16(d, HT_HAND_MAX_SEGMENTS) : ht_hand_model_paper(d, HT_HAND_MAX_SEGMENTS);
    if (n != s->n)
        return;
    char *seg[HT_HAND_MAX_SEGMENTS], *sen[HT_HAND_MAX_SEGMENTS];
    int32_t parent[HT_HAND_MAX_SEGMENTS], flags[HT_HAND_MAX_SEGMENTS];
    int8_t joint[HT_HAND_MAX_SEGMENTS];
    double q[4 * HT_HAND_MAX_SEGMENTS], a[3 * HT_HAND_MAX_SEGMENTS], zero[HT_HAND_MAX_SEGMENTS] = {0};
    for (int i = 0; i < n; i++) {
        seg[i] = d[i].name;
        sen[i] = d[i].sensor;
        parent[i] = -1;
        for (int k = 0; k < n; k++)
            if (strcmp(d[k].name, d[i].parent) == 0)
                parent[i] = k;
        joint[i] = (int8_t)d[i].joint;
        flags[i] = HT_HAND_JOINTS_T_FLAG_VALID;
        memcpy(q + 4 * i, s->q_seg_true_wxyz[i], 4 * sizeof *q);
        memcpy(a + 3 * i, s->angle_true_rad[i], 3 * sizeof *a);
    }
    ht_hand_joints_t m = {.utime = ht_now_us(), .model = n == 16 ? "glove16" : "paper", .heading = "truth",
                          .n_segments = n, .segment = seg, .sensor = sen, .parent = parent, .joint = joint,
                          .n_q = 4 * n, .q_wxyz = q, .n_angles = 3 * n, .angle_rad = a, .residual_rad = zero,
                          .heading_offset_rad = zero, .flags = flags};
    ht_hand_joints_t_publish(r->lcm, r->hand_truth_chan, &m);
}

static int hand_model_at(struct emu_run *r, int64_t tick)
{
    static struct ht_hand_sim_sample s;
    int64_t steps = tick - r->tick;
    if (r->tick < 0) /* the shared time line: catch up from the epoch */
        steps = tick + 1;
    /* never capped (unlike the single sensor's sim): a starved emulator that skipped samples of the
       motion would stay behind the glove's other segments for good */
    for (int64_t i = 0; i < steps; i++)
        ht_hand_sim_next(r->hand, &s);
    r->tick = tick;
    const struct ht_sim_sample *x = &s.imu[r->hand_seg];
    to_natural(x->gyro_rad_s, x->accel_m_s2, x->mag_ut, x->q_true_wxyz, x->confidence, &r->cur.d);
    ht_ground_truth_t *truth = &r->cur_truth;
    memset(truth, 0, sizeof *truth);
    truth->valid = 1;
    memcpy(r->cur_q, x->q_true_wxyz, 4 * sizeof(double));
    truth->segment = (int8_t)r->hand_seg;
    truth->source = "emulator-hand";
    r->cur.t_us = (uint64_t)(tick * r->period_us);
    r->cur.temp_c = temp_at((int64_t)r->cur.t_us);
    if (r->lcm && r->o.truth && r->hand_seg == 0)
        publish_hand_truth(r, &s);
    return 1;
}

/* The filter's output at host time mono: the simulator stepped to the filter tick of mono (at most
 * 2000 steps: after a long idle the motion resumes where it was), or the current replay row (next:
 * the next row, for a streamed packet). 0 at the end of a replay. */
static int model_at(struct emu_run *r, int64_t mono, int next)
{
    ht_ground_truth_t *truth = &r->cur_truth;
    if (r->rows) {
        if (next || r->row == 0) { /* a get before the first packet reads the first row, keeping it */
            if (r->row >= r->n_rows)
                return 0;
            const struct ht_dataset_row *w = &r->rows[next ? r->row++ : r->row];
            to_natural(w->gyro_rad_s, w->accel_m_s2, w->mag_ut, w->onboard_quat_wxyz, w->confidence, &r->cur.d);
            memset(truth, 0, sizeof *truth);
            truth->valid = (int8_t)w->truth_valid;
            memcpy(r->cur_q, w->truth_wxyz, 4 * sizeof(double));
            truth->has_pos = 1;
            memcpy(truth->pos_m, w->pos_m, sizeof truth->pos_m);
            truth->segment = (int8_t)w->segment;
            truth->source = "fiumargdb-trio";
            r->tick = r->row + (next ? 0 : -1);
            r->cur.t_us = (uint64_t)(mono - r->start_mono);
            r->cur.temp_c = temp_at((int64_t)r->cur.t_us);
        }
        return 1;
    }
    int64_t tick = (mono - r->start_mono) / r->period_us;
    if (tick <= r->tick)
        return 1;
    if (r->hand)
        return hand_model_at(r, tick);
    struct ht_sim_sample s;
    int64_t steps = tick - r->tick;
    for (int64_t i = 0; i < (steps < 2000 ? steps : 2000); i++)
        ht_sim_next(&r->sim, &s);
    r->tick = tick;
    to_natural(s.gyro_rad_s, s.accel_m_s2, s.mag_ut, s.q_true_wxyz, s.confidence, &r->cur.d);
    memset(truth, 0, sizeof *truth);
    truth->valid = 1;
    memcpy(r->cur_q, s.q_true_wxyz, 4 * sizeof(double));
    truth->segment = (int8_t)s.segment;
    truth->source = "emulator";
    r->cur.t_us = (uint64_t)(tick * r->period_us);
    r->cur.temp_c = temp_at((int64_t)r->cur.t_us);
    return 1;
}

/* TRUTH_<SENSOR> of the current sample, once per sample, stamped as the sensor stamped it */
static void publish_truth(struct emu_run *r, uint64_t ts)
{
    if (!r->lcm || !r->o.truth || r->tick == r->truth_tick)
        return;
    r->truth_tick = r->tick;
    ht_ground_truth_t g = r->cur_truth;
    g.utime = ht_now_us();
    g.seq = (int64_t)r->st.truths++;
    g.device_utime = (int64_t)ts;
    g.sensor = (char *)r->o.sensor;
    memcpy(g.q_wxyz, r->cur_q, sizeof g.q_wxyz);
    ht_ground_truth_t_publish(r->lcm, r->truth_chan, &g);
}

/* 1 when the host's bytes wait to be read */
static int input_pending(const struct emu_run *r)
{
    struct pollfd pf = {r->master, POLLIN, 0};
    return poll(&pf, 1, 0) > 0 && (pf.revents & POLLIN);
}

/* 1 when all n bytes went out */
static int write_out(struct emu_run *r, const uint8_t *p, size_t n)
{
    if (r->master < 0)
        return 0;
    while (n) {
        ssize_t k = write(r->master, p, n);
        if (k > 0) {
            p += k;
            n -= (size_t)k;
            continue;
        }
        if (k < 0 && errno == EAGAIN) {
            struct pollfd pf = {r->master, POLLOUT, 0};
            if (poll(&pf, 1, 100) <= 0) {
                r->st.write_drops++;
                return 0; /* nobody reads: drop, as a sensor whose host fell behind */
            }
            continue;
        }
        return 0;
    }
    return 1;
}

static void emit(struct emu_run *r, struct emu_run *s, uint8_t *pkt, size_t n, uint64_t ts, const struct ht_yost_data *dp,
                 int lid_off);

/* now_mono: when it goes out; due_mono: when the sample was due (its time stamp is that of the
 * filter's sample at that time, as a sensor stamps the sample's time, not the transmission's;
 * --clock mono stamps the transmission, for latency) */
static void send_packet(struct emu_run *r, int64_t now_mono, int64_t due_mono)
{
    if (!model_at(r, due_mono, 1)) {
        HT_INFO("replay finished (%lld rows)", (long long)r->n_rows);
        ht_stop_requested = 1;
        return;
    }
    if (r->rows)
        r->cur.t_us = (uint64_t)(due_mono - r->start_mono);
    const struct ht_yost_data d = r->cur.d;
    uint64_t ts;
    uint8_t pkt[2200];
    size_t n;
    if (r->o.clock_mono) { /* the transmission's time, strictly increasing: packets sent in one burst (the
                              emulator catching up) got the same stamp and the driver refused them as out of order */
        now_mono = now_mono > r->last_mono_stamp ? now_mono : r->last_mono_stamp + 1;
        r->last_mono_stamp = now_mono;
    }
    int bad = r->bad_pending ? r->o.bad_kind : 0;
    if (r->o.protocol == 3) {
        uint64_t c = sensor_clock64(r, r->o.clock_mono ? now_mono : r->start_mono + (int64_t)r->cur.t_us);
        int64_t offset = r->emu3.clock_offset_us;
        if (bad == 2) /* --bad-packet-at AT:ts63: this packet's u64 time stamp 2^63 later, its checksum valid */
            r->emu3.clock_offset_us = (int64_t)((uint64_t)offset + (1ull << 63));
        ts = ht_yost3_emu_time(&r->emu3, c);
        ht_yost3_emu_set_sample(&r->emu3, &d);
        n = ht_yost3_emu_packet(&r->emu3, &d, c, pkt, sizeof pkt);
        r->emu3.clock_offset_us = offset;
        if (bad == 1 && n && (r->emu3.header & HT_YOST3_HDR_STATUS))
            pkt[0] = 0x01; /* the status byte (first; outside the checksum): a failure */
        emu3_mirror(r);
    } else {
        ht_yost_emu_set_sample(&r->emu, &r->cur);
        ts = r->o.clock_mono ? ht_yost_emu_stamp(&r->emu, (uint64_t)now_mono) : ht_yost_emu_stamp(&r->emu, r->cur.t_us);
        n = ht_yost_emu_packet(&r->emu, &d, (uint32_t)ts, pkt, sizeof pkt);
        if (bad == 1 && n && r->emu.stream_header && (r->emu.header_bits & HT_YOST_HDR_SUCCESS))
            pkt[0] = 0x01;
    }
    if (!n)
        return;
    if (bad) {
        r->bad_pending = 0;
        r->inject_faulted = 1;
        r->st.bad_packets++;
    }
    emit(r, r, pkt, n, ts, &d, -1);
}

/* A packet of sensor s (s == r wired; a dongle's sensor: r the dongle) onto r's link, with r's fault
 * injection; s's counters, sent-csv line and truth. */
static void emit(struct emu_run *r, struct emu_run *s, uint8_t *pkt, size_t n, uint64_t ts, const struct ht_yost_data *dp,
                 int lid_off)
{
    const struct ht_yost_data d = *dp;
    r->st.packets_sent++;
    r->st.samples++;
    if (s != r) {
        s->st.packets_sent++;
        s->st.samples++;
    }
    if (!s->rows && s->tick == s->sent_tick) {
        s->st.repeated++;
        if (s != r)
            r->st.repeated++;
    }
    s->sent_tick = s->tick;
    int faulted = r->inject_faulted, ts_only = !r->inject_faulted;
    r->inject_faulted = 0;
    if (r->o.flip_p > 0) {
        for (size_t i = 0; i < n; i++) {
            if (urand(r) < r->o.flip_p) {
                pkt[i] ^= (uint8_t)(1u << (int)(urand(r) * 8));
                r->st.bits_flipped++;
                faulted = 1;
                if (!(i >= 1 && i <= 4)) /* outside the header time stamp */
                    ts_only = 0;
            }
        }
    }
    if (lid_off >= 0 && (size_t)lid_off < n && r->o.flip_lid_p > 0 && urand(r) < r->o.flip_lid_p) {
        pkt[lid_off] ^= (uint8_t)(1u << (int)(urand(r) * 2)); /* another sensor's lid (0..3 stay in 0..3) */
        r->st.lid_flips++;
        faulted = 1;
        ts_only = 0;
    }
    if (r->o.drop_p > 0) {
        size_t k = 0;
        for (size_t i = 0; i < n; i++) {
            if (urand(r) < r->o.drop_p) {
                r->st.bytes_dropped++;
                faulted = 1;
                ts_only = 0;
                continue;
            }
            pkt[k++] = pkt[i];
        }
        n = k;
    }
    if (!write_out(r, pkt, n)) { /* not (all) delivered: the host did not read for 100 ms */
        faulted = 1;
        ts_only = 0;
    }
    if (faulted) {
        r->st.packets_faulted++;
        if (s != r)
            s->st.packets_faulted++;
        if (ts_only)
            r->st.ts_only_faults++;
    }
    if (r->sent && s != r) /* a dongle's: the logical id first */
        fprintf(r->sent, "%d,", s->lid);
    if (r->sent) /* what went on the wire, back in handtrack's frame: for tests */
        fprintf(r->sent, "%llu,%llu,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                (unsigned long long)s->st.packets_sent - 1, (unsigned long long)ts, faulted, -(double)d.gyro_rad_s[0],
                -(double)d.gyro_rad_s[1], (double)d.gyro_rad_s[2], d.accel_g[0] * 9.80665, d.accel_g[1] * 9.80665,
                -(double)d.accel_g[2] * 9.80665, d.mag_gauss[0] * 100.0, d.mag_gauss[1] * 100.0,
                -(double)d.mag_gauss[2] * 100.0, (double)d.quat_xyzw[3], -(double)d.quat_xyzw[0],
                -(double)d.quat_xyzw[1], (double)d.quat_xyzw[2], (double)d.confidence);
    publish_truth(s, ts);
}

/* --dongle: the packet of wireless sensor s (due at due_mono), framed by the dongle; nothing goes out
 * when the dongle holds it (floodgates closed, pull mode) or the sensor is out of range */
static void send_packet_wl(struct emu_run *r, struct emu_run *s, int64_t now_mono, int64_t due_mono)
{
    model_at(s, due_mono, 1);
    const struct ht_yost_data d = s->cur.d;
    if (r->o.clock_mono) { /* as send_packet: one strictly increasing clock for the link */
        now_mono = now_mono > r->last_mono_stamp ? now_mono : r->last_mono_stamp + 1;
        r->last_mono_stamp = now_mono;
    }
    ht_yost_emu_set_sample(&s->emu, &s->cur);
    uint64_t ts = r->o.clock_mono ? ht_yost_emu_stamp(&s->emu, (uint64_t)now_mono) : ht_yost_emu_stamp(&s->emu, s->cur.t_us);
    uint8_t pkt[256];
    size_t n = ht_yost_dongle_emu_packet(&r->dongle, s->lid, &d, (uint32_t)ts, pkt, sizeof pkt);
    /* where the logical id is in an FA-framed packet (the wireless header's fields before it), for --flip-lid */
    uint32_t b = r->dongle.wl_header_bits;
    int lid_off = r->dongle.stream_wl_hdr[s->lid] && (b & HT_YOST_HDR_LID)
                      ? (int)(ht_yost_header_size(b & (HT_YOST_HDR_SUCCESS | HT_YOST_HDR_TIMESTAMP | HT_YOST_HDR_ECHO |
                                                         HT_YOST_HDR_CHECKSUM)))
                      : -1;
    if (n && r->bad_pending && r->o.bad_kind == 1 && r->dongle.stream_wl_hdr[s->lid] && (b & HT_YOST_HDR_SUCCESS)) {
        pkt[0] = 0x01; /* --bad-packet-at AT:status: the wireless header's status byte, outside the checksum */
        r->bad_pending = 0;
        r->inject_faulted = 1;
        r->st.bad_packets++;
    }
    if (n)
        emit(r, s, pkt, n, ts, &d, lid_off);
}

/* Streaming schedule: 2.x's is the protocol state's (interval, delay, duration); 3.x streams at its
 * interval from the start (+ delay), at most 100 ms behind (a sensor whose host fell behind skips). */
static int64_t stream_wait(struct emu_run *r, int64_t now)
{
    if (r->o.dongle_n) { /* the soonest of the sensors' */
        int64_t best = -1;
        for (int i = 0; i < r->o.dongle_n; i++) {
            int64_t w = ht_yost_emu_stream_wait(&r->wl[i].emu, (uint64_t)now);
            if (w >= 0 && (best < 0 || w < best))
                best = w;
        }
        return best;
    }
    if (r->o.protocol != 3)
        return ht_yost_emu_stream_wait(&r->emu, (uint64_t)now);
    if (!r->emu3.streaming)
        return -1;
    if (!r->streaming3)
        return 0;
    return r->next_due > now ? r->next_due - now : 0;
}

static int stream_due(struct emu_run *r, int64_t now, uint64_t *due, int *which)
{
    *which = -1;
    if (r->o.dongle_n) { /* a packet of the first sensor that has one due */
        for (int i = 0; i < r->o.dongle_n; i++)
            if (ht_yost_emu_stream_due(&r->wl[i].emu, (uint64_t)now, due)) {
                *which = i;
                return 1;
            }
        return 0;
    }
    if (r->o.protocol != 3)
        return ht_yost_emu_stream_due(&r->emu, (uint64_t)now, due);
    if (!r->emu3.streaming) {
        r->streaming3 = 0;
        return 0;
    }
    if (!r->streaming3) { /* just started: the first sample is due now (+ delay) */
        r->streaming3 = 1;
        r->next_due = now + r->emu3.delay_us;
    }
    if (now < r->next_due)
        return 0;
    *due = (uint64_t)r->next_due;
    int64_t period = r->rows ? llround(1e6 / 120.0) : r->emu3.interval_us > 0 ? (int64_t)r->emu3.interval_us
                                                                              : r->period_us;
    r->next_due += period;
    if (now - r->next_due > 100000)
        r->next_due = now; /* fell far behind: do not burst */
    return 1;
}

/* a sensor at power-up: the protocol state, the filter loop's rate, the source's global frame */
static void emu_setup(struct emu_run *r)
{
    if (r->o.protocol == 3) {
        ht_yost3_emu_init(&r->emu3, r->o.serial);
        memset(&r->emu, 0, sizeof r->emu);
        emu3_mirror(r);
        r->streaming3 = 0;
    } else {
        ht_yost_emu_init(&r->emu, (uint32_t)r->o.serial);
        r->emu.filter_period_us = (uint32_t)r->period_us;
        r->emu.axis = r->emu.committed.axis = (uint8_t)r->o.axis_dir; /* committed: a reset (0xE2) keeps them */
    }
    r->sent_tick = -1;
    if (r->o.dongle_n) { /* a dongle at power-up: its sensors too (each keeps its own motion) */
        ht_yost_dongle_emu_init(&r->dongle, (uint32_t)r->o.serial);
        for (int i = 0; i < r->o.dongle_n; i++) {
            struct emu_run *w = &r->wl[i];
            ht_yost_emu_init(&w->emu, (uint32_t)w->o.serial);
            w->emu.filter_period_us = (uint32_t)w->period_us;
            w->emu.axis = w->emu.committed.axis = (uint8_t)w->o.axis_dir;
            ht_yost_dongle_emu_pair(&r->dongle, i, &w->emu);
            w->sent_tick = -1;
        }
    }
}

/* --dongle: the top-level counters of the stats file from the dongle's and its sensors' */
static void dongle_mirror(struct emu_run *r)
{
    if (!r->o.dongle_n)
        return;
    r->emu.streaming = 0;
    r->emu.n_commits = r->dongle.n_commits;
    r->emu.n_commands = r->dongle.n_commands + r->dongle.n_wl_commands;
    r->emu.n_bad_checksum = r->dongle.n_bad_checksum;
    r->emu.n_unsupported = r->dongle.n_unsupported;
    r->emu.n_resets = 0;
    r->st.truths = 0;
    for (int i = 0; i < r->o.dongle_n; i++) {
        r->st.truths += r->wl[i].st.truths;
        r->emu.streaming |= r->wl[i].emu.streaming;
        r->emu.n_commits += r->wl[i].emu.n_commits;
        r->emu.n_unsupported += r->wl[i].emu.n_unsupported;
        r->emu.n_resets += r->wl[i].emu.n_resets;
        r->emu.interval_us = r->wl[i].emu.interval_us;
    }
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ht-yost-emulator --link PATH [options]\n"
            "A Yost 3-Space sensor on a pseudo-terminal (the driver opens PATH).\n"
            "  -L, --link PATH        symlink to the pty slave (required)\n"
            "  -s, --sensor NAME      name for TRUTH_<NAME> (default HAND)\n"
            "      --source SRC       sim (motion + sensor model, default) or fiumargdb:FILE.csv (replay at 120 Hz)\n"
            "      --serial N         serial number (default 0x12345678; 3.x: 64-bit, a 32-bit N becomes\n"
            "                         0x11000000xxxxxxxx, family USB)\n"
            "      --protocol 2|3     firmware 2.x (default) or the 3.x protocol (docs/yost-v3.md)\n"
            "      --seed N           noise / fault seed (default 1)\n"
            "      --phase S          sim: start the motion script S seconds in\n"
            "      --drop-bytes P     drop each streamed byte with probability P\n"
            "      --flip-bits P      flip one bit of each streamed byte with probability P\n"
            "      --flip-lid P       with --dongle: give a streamed packet another sensor's logical id (one of its two\n"
            "                         low bits flipped) with probability P: the checksum does not cover it\n"
            "      --garbage-at S     write --garbage-n random bytes S seconds into streaming\n"
            "      --garbage-n N      (default 37)\n"
            "      --stall-at S       stop streaming S seconds in, for --stall-for seconds (commands still answered)\n"
            "      --stall-for S      (default 2)\n"
            "      --disconnect-at S  close the pty S seconds in (unplug), recreate it after --disconnect-for\n"
            "      --disconnect-for S (default 1)\n"
            "      --duration S       exit after S seconds (default: run until SIGINT/SIGTERM)\n"
            "      --filter-hz HZ     the sensor's filter loop rate (default 1000): samples and their time\n"
            "                         stamps; a stream faster than it repeats samples, interval 0 streams at it\n"
            "      --clock mono       time stamps from CLOCK_MONOTONIC (latency benchmarks)\n"
            "      --axis-dir N       committed axis directions, a 0x8F byte (0..0x3D, order code 0..5): answered to\n"
            "                         0x8F and streamed in (0x74 changes them for the session; default 0)\n"
            "      --dongle N         a wireless dongle (hardware TSS-DNG) with N wireless sensors (1..15) paired at\n"
            "                         logical ids 0..N-1, each its own model (seed + lid, phase + 1.7 s x lid) and\n"
            "                         serial (--serial + 1 + lid; --serial is the dongle's); --sensor is then a\n"
            "                         comma-separated list of their names for TRUTH_<NAME> (default WL0,WL1,...);\n"
            "                         the faults below hit the dongle's link; --sent-csv lines start with the lid\n"
            "      --out-of-range LID:AT[:FOR]  with --dongle: the sensor at LID leaves the radio's range AT s into\n"
            "                         streaming, for FOR s (default: for good); its commands fail meanwhile\n"
            "      --flip-reply-key N --protocol 3: flip one bit in the first key of the first N binary settings\n"
            "                         read replies (serial_number -> rerial_number; the checksum then fails)\n"
            "      --bad-get-header always|after-replug  2.x: 0xDE (get header) reads back another header than\n"
            "                         the one set (bit 0x40 flipped), from the start or from the first replug on\n"
            "      --ascii-noise      --protocol 3: one 0x00 byte (line noise) before each ASCII answer, the\n"
            "                         probe's included\n"
            "      --no-truth         do not publish TRUTH_<NAME>\n"
            "      --source hand16:SENSOR / hand2:SENSOR  one sensor of the simulated glove (docs/hand.md): every\n"
            "                         emulator with the same --seed and --epoch-us steps the same hand; the root's\n"
            "                         (HAND) publishes the joint-angle truth on HAND_JOINTS_TRUTH; filter loop 200 Hz\n"
            "      --epoch-us T       the motion's t = 0 on the wall clock (default: this process's start)\n"
            "      --stray-byte CMD   2.x: write one 0x00 byte before every F9 reply to command CMD (0x00..0xFF): noise\n"
            "                         on the line before a reply\n"
            "      --clock-set AT:US  the sensor clock is set to US microseconds AT s into the first stream (as 0x5F\n"
            "                         does; 3.x: the 64-bit clock): a real clock jump, or a wrap soon after\n"
            "      --bad-packet-at AT:KIND  one streamed packet AT s into the first stream: KIND status (a failure\n"
            "                         status byte, outside the checksum) or ts63 (3.x: its time stamp slot >= 2^63, the\n"
            "                         checksum valid); counted as faulted\n"
            "      --stats-file F     write counters (JSON) to F every second and at exit\n"
            "      --sent-csv F       log every streamed sample (index, time stamp, faulted, values) to F\n"
            "      --rx-log F         write every byte the host sends to F (raw, unbuffered)\n"
            "      --lcm-url URL\n"
            "  -v, -q, -h\n");
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    static struct emu_run run; /* static: the early exits (bad options) leave nothing allocated */
    struct emu_run *r = &run;
    r->o.sensor = "HAND";
    r->o.source = "sim";
    r->o.serial = 0x12345678u;
    r->o.protocol = 2;
    r->o.seed = 1;
    r->o.stall_at = r->o.disc_at = r->o.garbage_at = -1;
    r->o.stall_for = 2;
    r->o.disc_for = 1;
    r->o.garbage_n = 37;
    r->o.truth = 1;
    r->o.filter_hz = 1000;
    r->o.oor_lid = -1;
    r->o.stray_cmd = -1;
    r->o.clock_set_at = r->o.bad_at = -1;
    r->lid = -1;
    double phase = 0;
    int sensor_given = 0;
    const char *serial_arg = NULL;
    static const struct option lo[] = {
        {"link", required_argument, 0, 'L'},       {"sensor", required_argument, 0, 's'},
        {"source", required_argument, 0, 'S'},     {"serial", required_argument, 0, 'n'},
        {"seed", required_argument, 0, 'e'},       {"phase", required_argument, 0, 'P'},
        {"drop-bytes", required_argument, 0, 'd'}, {"flip-bits", required_argument, 0, 'f'},
        {"garbage-at", required_argument, 0, 'g'}, {"garbage-n", required_argument, 0, 'G'},
        {"stall-at", required_argument, 0, 't'},   {"stall-for", required_argument, 0, 'T'},
        {"disconnect-at", required_argument, 0, 'c'}, {"disconnect-for", required_argument, 0, 'C'},
        {"duration", required_argument, 0, 'D'},   {"clock", required_argument, 0, 'k'},
        {"no-truth", no_argument, 0, 'N'},         {"stats-file", required_argument, 0, 'F'},
        {"lcm-url", required_argument, 0, 'U'},    {"help", no_argument, 0, 'h'},
        {"sent-csv", required_argument, 0, 'W'},  {"filter-hz", required_argument, 0, 'H'},
        {"axis-dir", required_argument, 0, 'X'},   {"protocol", required_argument, 0, 'R'},
        {"rx-log", required_argument, 0, 'x'},    {"epoch-us", required_argument, 0, 'E'},
        {"dongle", required_argument, 0, 'o'},     {"out-of-range", required_argument, 0, 'O'},
        {"flip-lid", required_argument, 0, 'l'},   {"flip-reply-key", required_argument, 0, 'K'},
        {"bad-get-header", required_argument, 0, 'B'}, {"ascii-noise", no_argument, 0, 'A'},
        {"stray-byte", required_argument, 0, 'y'}, {"clock-set", required_argument, 0, 'j'},
        {"bad-packet-at", required_argument, 0, 'Q'},
        {0, 0, 0, 0}};
    /* numeric options: finite, in range (NaN, inf, 1e999 and trailing text refused); '-': integers */
    static const struct {
        int c;
        double lo, hi;
        int integer;
        const char *what;
    } num[] = {
        {'e', 0, 9007199254740992.0, 1, "an integer seed >= 0"},
        {'P', 0, 86400, 0, "seconds in [0, 86400]"},
        {'d', 0, 1, 0, "a probability in [0, 1]"},
        {'f', 0, 1, 0, "a probability in [0, 1]"},
        {'g', 0, 86400, 0, "seconds in [0, 86400]"},
        {'G', 0, 256, 1, "a byte count in 0..256"},
        {'t', 0, 86400, 0, "seconds in [0, 86400]"},
        {'T', 0, 86400, 0, "seconds in [0, 86400]"},
        {'c', 0, 86400, 0, "seconds in [0, 86400]"},
        {'C', 0, 86400, 0, "seconds in [0, 86400]"},
        {'D', 0, 86400, 0, "seconds in [0, 86400]"},
        {'H', 10, 10000, 0, "a rate in [10, 10000] Hz"},
        {'o', 1, 15, 1, "a number of wireless sensors in 1..15"},
        {'l', 0, 1, 0, "a probability in [0, 1]"},
        {'E', 1, 9007199254740992.0, 1, "a wall-clock time in microseconds since the epoch"},
        {'K', 0, 1000, 1, "a number of replies in 0..1000"},
    };
    int c;
    while ((c = getopt_long(argc, argv, "L:s:vqh", lo, NULL)) != -1) {
        double v = 0;
        for (size_t i = 0; i < sizeof num / sizeof num[0]; i++) {
            if (num[i].c != c)
                continue;
            if (ht_parse_double(optarg, num[i].lo, num[i].hi, &v) != 0 || (num[i].integer && v != floor(v))) {
                const char *name = "?";
                for (const struct option *o = lo; o->name; o++)
                    if (o->val == c)
                        name = o->name;
                HT_ERROR("option --%s: '%s' is not %s", name, optarg, num[i].what);
                return 2;
            }
        }
        switch (c) {
        case 'L': r->o.link = optarg; break;
        case 's': r->o.sensor = optarg; sensor_given = 1; break;
        case 'S': r->o.source = optarg; break;
        case 'n': serial_arg = optarg; break; /* its width depends on --protocol */
        case 'R':
            if (strcmp(optarg, "2") != 0 && strcmp(optarg, "3") != 0) {
                HT_ERROR("option --protocol: '%s' is not 2 or 3", optarg);
                return 2;
            }
            r->o.protocol = optarg[0] - '0';
            break;
        case 'e': r->o.seed = (uint64_t)v; break;
        case 'P': phase = v; break;
        case 'd': r->o.drop_p = v; break;
        case 'f': r->o.flip_p = v; break;
        case 'g': r->o.garbage_at = v; break;
        case 'G': r->o.garbage_n = (int)v; break;
        case 't': r->o.stall_at = v; break;
        case 'T': r->o.stall_for = v; break;
        case 'c': r->o.disc_at = v; break;
        case 'C': r->o.disc_for = v; break;
        case 'D': r->o.duration = v; break;
        case 'k':
            if (strcmp(optarg, "mono") != 0) {
                HT_ERROR("--clock: only 'mono' is known");
                return 2;
            }
            r->o.clock_mono = 1;
            break;
        case 'N': r->o.truth = 0; break;
        case 'F': r->o.stats_file = optarg; break;
        case 'U': r->o.lcm_url = optarg; break;
        case 'W': r->o.sent_csv = optarg; break;
        case 'H': r->o.filter_hz = v, r->o.filter_hz_given = 1; break;
        case 'E': r->o.epoch_us = (int64_t)v; break;
        case 'X': {
            char *end = NULL;
            errno = 0;
            long a = strtol(optarg, &end, 0);
            if (!*optarg || *end || errno || a < 0 || a > 0xFF || !ht_yost_axis_valid((uint8_t)a)) {
                HT_ERROR("option --axis-dir: '%s' is not one of the 48 axis direction bytes (order code 0..5 | "
                         "0x20 -X | 0x10 -Y | 0x08 -Z)", optarg);
                return 2;
            }
            r->o.axis_dir = (int)a;
            break;
        }
        case 'x': r->o.rx_log = optarg; break;
        case 'o': r->o.dongle_n = (int)v; break;
        case 'l': r->o.flip_lid_p = v; break;
        case 'K': r->o.flip_reply_keys = (int)v; break;
        case 'A': r->o.ascii_noise = 1; break;
        case 'B':
            if (strcmp(optarg, "always") != 0 && strcmp(optarg, "after-replug") != 0) {
                HT_ERROR("option --bad-get-header: '%s' is not 'always' or 'after-replug'", optarg);
                return 2;
            }
            r->o.bad_get_header = optarg[0] == 'a' && optarg[1] == 'l' ? 1 : 2;
            break;
        case 'O': {
            int lid = -1, used = 0;
            double at = -1, dur = 0;
            int k = sscanf(optarg, "%d:%lf%n:%lf%n", &lid, &at, &used, &dur, &used);
            if (k < 2 || optarg[used] || lid < 0 || lid > 14 || !(at >= 0 && at <= 86400) || !(dur >= 0 && dur <= 86400)) {
                HT_ERROR("option --out-of-range: '%s' is not LID:AT[:FOR] (lid 0..14, seconds in [0, 86400])", optarg);
                return 2;
            }
            r->o.oor_lid = lid;
            r->o.oor_at = at;
            r->o.oor_for = dur;
            break;
        }
        case 'y': {
            char *end = NULL;
            errno = 0;
            long b = strtol(optarg, &end, 0);
            if (!*optarg || *end || errno || b < 0 || b > 0xFF) {
                HT_ERROR("option --stray-byte: '%s' is not a command byte 0x00..0xFF", optarg);
                return 2;
            }
            r->o.stray_cmd = (int)b;
            break;
        }
        case 'j': {
            char *end = NULL;
            double at = strtod(optarg, &end);
            unsigned long long us = 0;
            int ok = end != optarg && *end == ':' && isfinite(at) && at >= 0 && at <= 86400 && end[1] && end[1] != '-';
            if (ok) {
                const char *u = end + 1;
                errno = 0;
                us = strtoull(u, &end, 0);
                ok = !*end && !errno;
            }
            if (!ok) {
                HT_ERROR("option --clock-set: '%s' is not AT:US (seconds in [0, 86400], a clock value in microseconds)",
                         optarg);
                return 2;
            }
            r->o.clock_set_at = at;
            r->o.clock_set_us = us;
            break;
        }
        case 'Q': {
            char *end = NULL;
            double at = strtod(optarg, &end);
            int kind = end != optarg && *end == ':' && isfinite(at) && at >= 0 && at <= 86400
                           ? strcmp(end + 1, "status") == 0 ? 1 : strcmp(end + 1, "ts63") == 0 ? 2 : 0
                           : 0;
            if (!kind) {
                HT_ERROR("option --bad-packet-at: '%s' is not AT:KIND (seconds in [0, 86400]; KIND status or ts63)",
                         optarg);
                return 2;
            }
            r->o.bad_at = at;
            r->o.bad_kind = kind;
            break;
        }
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (optind < argc) {
        HT_ERROR("unexpected argument '%s' (try --help)", argv[optind]);
        return 2;
    }
    if (!r->o.link) {
        HT_ERROR("need --link PATH (try --help)");
        return 2;
    }
    if (serial_arg) {
        char *end = NULL;
        errno = 0;
        unsigned long long n = strtoull(serial_arg, &end, 0);
        if (!*serial_arg || *end || errno || (r->o.protocol == 2 && n > 0xFFFFFFFFull) || serial_arg[0] == '-') {
            HT_ERROR("option --serial: '%s' is not a %d-bit serial number (decimal or 0x hex)", serial_arg,
                     r->o.protocol == 2 ? 32 : 64);
            return 2;
        }
        r->o.serial = n;
    }
    if (r->o.dongle_n && (r->o.protocol != 2 || strcmp(r->o.source, "sim") != 0)) {
        HT_ERROR("option --dongle: a 2.x dongle with simulated sensors only (not with --protocol 3 or a replay)");
        return 2;
    }
    if (r->o.stray_cmd >= 0 && r->o.protocol != 2) {
        HT_ERROR("option --stray-byte: 2.x replies only (not with --protocol 3)");
        return 2;
    }
    if (r->o.bad_kind == 2 && r->o.protocol != 3) {
        HT_ERROR("option --bad-packet-at: ts63 is a 3.x fault (a u64 time stamp): only with --protocol 3");
        return 2;
    }
    if (r->o.protocol == 2 && r->o.clock_set_at >= 0 && r->o.clock_set_us > 0xFFFFFFFFull) {
        HT_ERROR("option --clock-set: a 2.x clock is 32 bits (at most 0xFFFFFFFF)");
        return 2;
    }
    if (!r->o.dongle_n && r->o.flip_lid_p > 0) {
        HT_ERROR("option --flip-lid: only with --dongle");
        return 2;
    }
    if (r->o.bad_get_header && (r->o.protocol != 2 || r->o.dongle_n)) {
        HT_ERROR("option --bad-get-header: only for a wired 2.x sensor");
        return 2;
    }
    if (r->o.ascii_noise && r->o.protocol != 3) {
        HT_ERROR("option --ascii-noise: only with --protocol 3 (ASCII settings answers)");
        return 2;
    }
    if (r->o.flip_reply_keys && r->o.protocol != 3) {
        HT_ERROR("option --flip-reply-key: only with --protocol 3 (binary settings replies)");
        return 2;
    }
    if (!r->o.dongle_n && r->o.oor_lid >= 0) {
        HT_ERROR("option --out-of-range: only with --dongle");
        return 2;
    }
    if (r->o.dongle_n && r->o.oor_lid >= r->o.dongle_n) {
        HT_ERROR("option --out-of-range: no sensor at logical id %d (--dongle %d: ids 0..%d)", r->o.oor_lid,
                 r->o.dongle_n, r->o.dongle_n - 1);
        return 2;
    }
    if (r->o.dongle_n && r->o.serial + (uint64_t)r->o.dongle_n > 0xFFFFFFFFull) {
        HT_ERROR("option --serial: the sensors' serials (--serial + 1 + lid) must fit 32 bits");
        return 2;
    }
    if (r->o.protocol == 3 && r->o.serial <= 0xFFFFFFFFull)
        r->o.serial |= 0x11ull << 56; /* family USB: the top byte of a 3.x serial number */
    if (ht_lcm_url_usage(r->o.lcm_url, "--lcm-url"))
        return 2;
    if (strncmp(r->o.source, "fiumargdb:", 10) == 0) {
        char msg[512];
        if (ht_dataset_load(r->o.source + 10, HT_DATASET_FIUMARGDB, &r->rows, &r->n_rows, msg, sizeof msg) !=
            HT_DATASET_OK) {
            HT_ERROR("%s", msg);
            return 2;
        }
    } else if (strncmp(r->o.source, "hand16:", 7) == 0 || strncmp(r->o.source, "hand2:", 6) == 0) {
        const int n = r->o.source[4] == '1' ? 16 : 2;
        const char *name = strchr(r->o.source, ':') + 1;
        ht_hand_segment_def d[HT_HAND_MAX_SEGMENTS];
        int nd = n == 16 ? ht_hand_model_glove16(d, HT_HAND_MAX_SEGMENTS) : ht_hand_model_paper(d, HT_HAND_MAX_SEGMENTS);
        r->hand_seg = -1;
        for (int i = 0; i < nd; i++)
            if (strcmp(d[i].sensor, name) == 0)
                r->hand_seg = i;
        if (r->hand_seg < 0) {
            HT_ERROR("--source %s: '%s' is not a sensor of the %s model (%s%s...)", r->o.source, name,
                     n == 16 ? "glove16" : "paper", d[0].sensor, nd > 1 ? ", " : "");
            return 2;
        }
        if (!r->o.filter_hz_given)
            r->o.filter_hz = 200; /* the whole glove is stepped per tick: a sensor's loop rate is enough */
        struct ht_hand_sim_params hp;
        ht_hand_sim_params_default(&hp);
        hp.n_segments = n;
        hp.seed = r->o.seed;
        hp.rate_hz = r->o.filter_hz;
        r->hand = malloc(sizeof *r->hand);
        if (!r->hand || ht_hand_sim_init(r->hand, &hp) != 0) {
            HT_ERROR("--source %s: cannot set up the glove simulator", r->o.source);
            return 2;
        }
        snprintf(r->hand_truth_chan, sizeof r->hand_truth_chan, "HAND_JOINTS_TRUTH");
    } else if (strcmp(r->o.source, "sim") == 0) {
        struct ht_sim_params sp;
        ht_sim_params_default(&sp);
        sp.seed = r->o.seed;
        sp.phase_offset_s = phase;
        sp.rate_hz = r->o.filter_hz;
        ht_sim_init(&r->sim, &sp);
    } else {
        HT_ERROR("--source: '%s' is neither 'sim', 'fiumargdb:FILE' nor 'hand16:SENSOR' / 'hand2:SENSOR'", r->o.source);
        return 2;
    }
    if (r->o.truth) {
        r->lcm = ht_lcm_create(r->o.lcm_url);
        if (!r->lcm)
            return 1;
        ht_channel_name(r->truth_chan, sizeof r->truth_chan, "TRUTH_", r->o.sensor, "");
    }
    r->rng = r->o.seed * 0x9E3779B97F4A7C15ull + 7;
    if (r->o.sent_csv && !(r->sent = fopen(r->o.sent_csv, "w"))) {
        HT_ERROR("%s: %s", r->o.sent_csv, strerror(errno));
        return 1;
    }
    if (r->sent)
        setvbuf(r->sent, NULL, _IOLBF, 0);
    if (r->o.rx_log && !(r->rx = fopen(r->o.rx_log, "wb"))) {
        HT_ERROR("%s: %s", r->o.rx_log, strerror(errno));
        return 1;
    }
    if (r->rx)
        setvbuf(r->rx, NULL, _IONBF, 0);
    ht_install_stop_handler();
    r->period_us = (int64_t)llround(1e6 / r->o.filter_hz);
    if (r->o.dongle_n) {
        static struct emu_run wl[HT_YOST_DONGLE_LIDS];
        r->wl = wl;
        const char *names = sensor_given ? r->o.sensor : "";
        for (int i = 0; i < r->o.dongle_n; i++) {
            struct emu_run *w = &wl[i];
            w->o = r->o;
            w->o.dongle_n = 0;
            w->lid = i;
            /* the i-th name of the list, or WL<i> */
            const char *comma = strchr(names, ',');
            size_t len = comma ? (size_t)(comma - names) : strlen(names);
            if (len && len < sizeof w->name_buf) {
                memcpy(w->name_buf, names, len);
                w->name_buf[len] = 0;
            } else
                snprintf(w->name_buf, sizeof w->name_buf, "WL%d", i);
            names = comma ? comma + 1 : names + len;
            w->o.sensor = w->name_buf;
            w->o.serial = r->o.serial + 1 + (uint64_t)i;
            w->o.seed = r->o.seed + (uint64_t)i;
            struct ht_sim_params sp;
            ht_sim_params_default(&sp);
            sp.seed = w->o.seed;
            sp.phase_offset_s = phase + 1.7 * i;
            sp.rate_hz = r->o.filter_hz;
            ht_sim_init(&w->sim, &sp);
            w->lcm = r->lcm;
            if (r->o.truth && ht_channel_name(w->truth_chan, sizeof w->truth_chan, "TRUTH_", w->o.sensor, "") != 0) {
                HT_ERROR("option --sensor: '%s' is not a sensor name", w->o.sensor);
                return 2;
            }
            w->period_us = r->period_us;
            w->master = w->slave = -1;
            w->tick = w->truth_tick = -1;
        }
        if (*names) {
            HT_ERROR("option --sensor: more names than --dongle %d sensors", r->o.dongle_n);
            return 2;
        }
    }
    emu_setup(r);
    r->emu3.flip_reply_keys = (unsigned)r->o.flip_reply_keys; /* at power-up only: not again after a replug */
    r->emu3.ascii_noise = r->o.ascii_noise;
    if (r->o.bad_get_header == 1)
        r->emu.get_header_xor = 0x40;
    r->master = r->slave = -1;
    if (open_pty(r) != 0)
        return 1;
    r->start_mono = ht_mono_us();
    if (r->o.epoch_us > 0) { /* the shared time line: tick 0 at the epoch, whenever this process started */
        int64_t ago = ht_now_us() - r->o.epoch_us;
        if (ago > 0)
            r->start_mono -= ago;
    }
    r->tick = r->truth_tick = -1;
    int64_t last_stats = 0, reconnect_at = -1;
    int was_streaming = 0, garbage_done = 0, disc_done = 0, stall_counted = 0, oor_done = 0, clock_set_done = 0;
    int bad_done = 0;
    for (int i = 0; i < r->o.dongle_n; i++)
        r->wl[i].start_mono = r->start_mono;
    while (!ht_stop_requested) {
        int64_t now = ht_mono_us();
        if (r->o.duration > 0 && now - r->start_mono > (int64_t)(r->o.duration * 1e6))
            break;
        if (reconnect_at >= 0 && now >= reconnect_at) {
            if (open_pty(r) != 0)
                break;
            emu_setup(r); /* a replugged sensor starts afresh */
            if (r->o.bad_get_header)
                r->emu.get_header_xor = 0x40;
            r->emu3.ascii_noise = r->o.ascii_noise;
            reconnect_at = -1;
        }
        int64_t wait_us = 100000;
        int64_t w = r->master >= 0 ? stream_wait(r, now) : -1;
        if (w >= 0)
            wait_us = w < wait_us ? w : wait_us;
        struct pollfd pf = {r->master, POLLIN, 0};
        struct timespec to = {(time_t)(wait_us / 1000000), (long)(wait_us % 1000000) * 1000};
        int pr = r->master >= 0 ? ppoll(&pf, 1, &to, NULL) : (nanosleep(&to, NULL), 0);
        now = ht_mono_us();
        if (pr > 0 && (pf.revents & POLLIN)) {
            uint8_t in[512], out[8192];
            ssize_t k = read(r->master, in, sizeof in);
            if (k > 0) {
                size_t m;
                if (r->rx)
                    fwrite(in, 1, (size_t)k, r->rx);
                if (r->o.dongle_n) { /* the sensors' gets answer from their filters' latest outputs */
                    for (int i = 0; i < r->o.dongle_n; i++) {
                        struct emu_run *ws = &r->wl[i];
                        /* not past a packet that is due but not sent yet (the emulator kept off the CPU): its
                         * sample would then be older than the one the get moved the model to, and the packets
                         * of the catch-up would repeat one sample (a real sensor streams and answers in order) */
                        int64_t t = ws->emu.streaming && (int64_t)ws->emu.stream_next_us <= now
                                        ? (int64_t)ws->emu.stream_next_us - 1 : now;
                        model_at(ws, t, 0);
                        ht_yost_emu_set_sample(&ws->emu, &ws->cur);
                        ws->emu.cur_used = 0;
                    }
                    m = ht_yost_dongle_emu_input(&r->dongle, in, (size_t)k, (uint64_t)now, out, sizeof out);
                    for (int i = 0; i < r->o.dongle_n; i++)
                        if (r->wl[i].emu.cur_used)
                            publish_truth(&r->wl[i], ht_yost_emu_stamp(&r->wl[i].emu, r->wl[i].cur.t_us));
                    dongle_mirror(r);
                } else if (r->o.protocol == 3) { /* its gets answer from the last streamed sample (yost3_emu.c) */
                    m = ht_yost3_emu_input(&r->emu3, in, (size_t)k, sensor_clock64(r, now), out, sizeof out);
                    emu3_mirror(r);
                } else {
                    model_at(r, now, 0); /* gets answer from the filter's latest output */
                    ht_yost_emu_set_sample(&r->emu, &r->cur);
                    r->emu.cur_used = 0;
                    m = ht_yost_emu_input(&r->emu, in, (size_t)k, (uint64_t)now, out, sizeof out);
                }
                /* --stray-byte: a reply to that command (its echo, where the F9 header puts it) gets a 0x00 first */
                uint32_t hb = r->o.dongle_n ? r->dongle.header_bits : r->emu.header_bits;
                size_t eo = ht_yost_header_size(hb & (HT_YOST_HDR_SUCCESS | HT_YOST_HDR_TIMESTAMP));
                if (r->o.stray_cmd >= 0 && (hb & HT_YOST_HDR_ECHO) && m > eo && out[eo] == (uint8_t)r->o.stray_cmd) {
                    const uint8_t z = 0x00;
                    if (write_out(r, &z, 1))
                        r->st.stray_bytes++;
                }
                write_out(r, out, m);
                if (r->emu.cur_used)
                    publish_truth(r, ht_yost_emu_stamp(&r->emu, r->cur.t_us));
            }
        }
        if (r->emu.streaming && !was_streaming) {
            r->stream_start_mono = now;
            was_streaming = 1;
        }
        if (!r->emu.streaming)
            was_streaming = 0;
        double since = r->stream_start_mono ? (double)(now - r->stream_start_mono) * 1e-6 : -1;
        if (r->o.dongle_n && r->o.oor_lid >= 0 && since >= 0) { /* a sensor leaves the radio's range, and returns */
            int *in_range = &r->dongle.in_range[r->o.oor_lid];
            int gone = since >= r->o.oor_at && (r->o.oor_for <= 0 || since < r->o.oor_at + r->o.oor_for);
            if (gone && *in_range && !oor_done) {
                HT_INFO("fault: the sensor at logical id %d is out of range%s", r->o.oor_lid,
                        r->o.oor_for > 0 ? "" : " for good");
                *in_range = 0;
                oor_done = 1;
            } else if (!gone && !*in_range && oor_done == 1) {
                HT_INFO("fault over: the sensor at logical id %d is in range again", r->o.oor_lid);
                *in_range = 1;
                oor_done = 2;
            }
        }
        if (r->o.clock_set_at >= 0 && !clock_set_done && since >= r->o.clock_set_at) {
            /* the sensor clock (what the packets are stamped with) reads clock_set_us now */
            uint64_t t = (uint64_t)(now - r->start_mono);
            if (r->o.protocol == 3)
                r->emu3.clock_offset_us = (int64_t)(r->o.clock_set_us - sensor_clock64(r, now));
            else
                r->emu.clock_adjust_us = (int32_t)((uint32_t)r->o.clock_set_us - (uint32_t)t);
            for (int i = 0; i < r->o.dongle_n; i++)
                r->wl[i].emu.clock_adjust_us = r->emu.clock_adjust_us;
            clock_set_done = 1;
            HT_INFO("fault: the sensor clock set to %llu us", (unsigned long long)r->o.clock_set_us);
        }
        if (r->o.bad_at >= 0 && !bad_done && since >= r->o.bad_at) {
            r->bad_pending = 1; /* the next packet */
            bad_done = 1;
            HT_INFO("fault: a packet with %s", r->o.bad_kind == 1 ? "a failure status" : "a time stamp >= 2^63");
        }
        uint64_t due;
        int which, n_burst = 0;
        while (r->master >= 0 && stream_due(r, now, &due, &which)) {
            if (n_burst++ && input_pending(r))
                break; /* a command between two packets of a catch-up burst is answered first, as a sensor
                          does: a stop is obeyed before the rest of the burst (a starved emulator went on
                          streaming after the host had stopped reading: e2e_demo under load) */
            if (r->rows && r->o.protocol != 3) /* a replay streams its rows at their own rate */
                r->emu.stream_next_us = due + (uint64_t)llround(1e6 / 120.0);
            int stalled = r->o.stall_at >= 0 && since >= r->o.stall_at && since < r->o.stall_at + r->o.stall_for;
            if (stalled && !stall_counted) {
                r->st.stall_windows++;
                stall_counted = 1;
                HT_INFO("fault: stalling for %.1f s", r->o.stall_for);
            }
            if (!stalled && which >= 0)
                send_packet_wl(r, &r->wl[which], now, (int64_t)due);
            else if (!stalled)
                send_packet(r, now, (int64_t)due);
            if (!garbage_done && r->o.garbage_at >= 0 && since >= r->o.garbage_at) {
                uint8_t g[256];
                int n = r->o.garbage_n > 256 ? 256 : r->o.garbage_n;
                for (int i = 0; i < n; i++)
                    g[i] = (uint8_t)(urand(r) * 256);
                write_out(r, g, (size_t)n);
                r->st.garbage_bytes += (uint64_t)n;
                garbage_done = 1;
                HT_INFO("fault: %d bytes of garbage", n);
            }
            if (!disc_done && r->o.disc_at >= 0 && since >= r->o.disc_at) {
                HT_INFO("fault: unplugging for %.1f s", r->o.disc_for);
                close_pty(r);
                r->st.disconnects++;
                disc_done = 1;
                reconnect_at = now + (int64_t)(r->o.disc_for * 1e6);
            }
        }
        if (r->lcm)
            lcm_handle_timeout(r->lcm, 0);
        if (now - last_stats > 1000000) {
            dongle_mirror(r);
            write_stats(r);
            last_stats = now;
        }
    }
    dongle_mirror(r);
    write_stats(r);
    close_pty(r);
    if (r->lcm)
        lcm_destroy(r->lcm);
    free(r->rows);
    free(r->hand);
    if (r->sent)
        fclose(r->sent);
    if (r->rx)
        fclose(r->rx);
    HT_INFO("sent %llu packets (%llu with injected faults)", (unsigned long long)r->st.packets_sent,
            (unsigned long long)r->st.packets_faulted);
    return 0;
}
