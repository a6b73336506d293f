/* ht-filter-offline: run filter modes over a recorded input, as fast as the
 * CPU allows, deterministically. Input: an LCM log with IMU_* channels, or a
 * BROAD / FIUMARGDB CSV file. Output: an LCM log of ORIENT_* (and
 * FILTER_DIAG_*) events and/or a CSV of estimates. */
#include <errno.h>
#include <math.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>


#include "ht_dataset.h"
#include "ht_dataset_imu.h"
#include "ht_filter.h"
#include "ht_filter_sample_conv.h"
#include "ht_channels.h"
#include "ht_evlog.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_quat.h"

#define MAX_SENSORS 64

/* --compare: an estimate waiting for its counterpart, the recorded one (from the input log) or the
 * one this build made, matched by (sensor, mode, seq) over the whole log. A log of a multicast bus
 * is not causally ordered (a recorded estimate can come before the sample it answers), so nothing
 * here depends on the order of the events: only the entries not yet matched are kept (48 bytes
 * each), and what is left at the end has no counterpart in the log. */
struct pend {
    int64_t seq;
    int32_t key; /* sensor * HT_MODE_COUNT_ + mode index + 1; 0 = empty slot */
    int32_t recorded; /* 1: from the log, waiting for its input; 0: made here, waiting for a recorded one */
    double q[4];
};

struct pend_table {
    struct pend *e;
    size_t cap, n; /* cap a power of two, n <= cap / 2 */
};

struct cmp_stats {
    int64_t n, identical, recorded_no_input, input_no_recorded;
    double max_deg, sum_deg;
};

#define MAX_OVERRIDES 32

struct run {
    const char *ov_key[MAX_OVERRIDES], *ov_val[MAX_OVERRIDES];
    int n_ov;
    ht_filter_mode modes[HT_MODE_COUNT_];
    int n_modes;
    char sensors[MAX_SENSORS][64];
    ht_filter *filters[MAX_SENSORS][HT_MODE_COUNT_];
    int n_sensors;  /* names seen (samples or recorded estimates) */
    int n_filtered; /* sensors with samples, filtered */
    char ready[MAX_SENSORS]; /* every mode's filter made */
    int64_t n_no_filter; /* samples of sensors beyond MAX_SENSORS (or out of memory), skipped */
    FILE *csv;
    struct ht_evlog *out;
    char orient_chan[MAX_SENSORS][HT_MODE_COUNT_][96], diag_chan[MAX_SENSORS][HT_MODE_COUNT_][96];
    int diag;
    int64_t n_in, n_rejected, n_out;
    int progress;
    int last_pct;
    int compare;
    struct pend_table pend;
    int prescanned; /* recorded_pair holds the whole log's */
    char recorded_pair[MAX_SENSORS][HT_MODE_COUNT_]; /* the log has recorded estimates of this sensor and mode */
    struct cmp_stats cmp[MAX_SENSORS][HT_MODE_COUNT_];
    int64_t n_recorded, cmp_other_mode, cmp_too_many_sensors, n_bad_orient;
    int oom;
};

static void usage(FILE *f)
{
    fprintf(f, "usage: ht-filter-offline [options] INPUT\n"
               "Runs handtrack filter modes over a recording, as fast as the CPU allows.\n"
               "  INPUT                an LCM log with IMU_<SENSOR> channels (ht.imu_t), or a BROAD or\n"
               "                       FIUMARGDB .csv file (../shared/data)\n"
               "  -m, --mode LIST      comma-separated modes: gmv,gmv-d,gmvdmk,gyro,robust or all (default all)\n"
               "  -s, --sensor NAME    sensor name for CSV inputs (default HAND)\n"
               "  -o, --out-csv FILE   write estimates as CSV (sensor,mode,seq,t_us,qw,qx,qy,qz,flags)\n"
               "  -l, --out-log FILE   write an LCM log: ORIENT_<SENSOR> and FILTER_DIAG_<SENSOR> for the first mode,\n"
               "                       ORIENT_<SENSOR>_<MODE> / FILTER_DIAG_<SENSOR>_<MODE> for the others\n"
               "      --no-diag        leave FILTER_DIAG_* out of the log\n"
               "      --no-progress    no progress bar (default: shown when stderr is a terminal)\n"
               "  -p, --param KEY=VAL  override a filter parameter for every mode (names: filter/include/ht_filter.h)\n"
               "      --compare        (LCM log input) compare with the ORIENT_* estimates recorded in it:\n"
               "                       max/mean angle difference per sensor and mode\n"
               "                       (every recorded estimate is matched to the new one of the same sensor, mode\n"
               "                       and seq anywhere in the log; both counts of the unmatched are printed)\n"
               "  -v, -q               more / less logging\n"
               "  -h, --help\n"
               "Exit: 0 done (warnings, e.g. a truncated last event, allowed), 1 an I/O error, 2 a bad option or an\n"
               "INPUT that is no usable recording (empty, not an LCM event log, no IMU_* event, bad CSV).\n");
}

static int parse_modes(const char *s, struct run *r)
{
    r->n_modes = 0;
    if (strcmp(s, "all") == 0) {
        for (int i = 0; i < HT_MODE_COUNT_; i++)
            r->modes[r->n_modes++] = (ht_filter_mode)i;
        return 0;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        ht_filter_mode m;
        if (ht_filter_mode_parse(tok, &m) != 0) {
            HT_ERROR("--mode: unknown mode '%s' (gmv, gmv-d, gmvdmk, gyro, robust, all)", tok);
            return -1;
        }
        if (r->n_modes < HT_MODE_COUNT_)
            r->modes[r->n_modes++] = m;
    }
    return r->n_modes ? 0 : -1;
}

/* The sensor's index (names interned in order of appearance), or -1 past MAX_SENSORS. */
static int sensor_index(struct run *r, const char *name)
{
    for (int i = 0; i < r->n_sensors; i++)
        if (strcmp(r->sensors[i], name) == 0)
            return i;
    if (r->n_sensors == MAX_SENSORS)
        return -1;
    int i = r->n_sensors++;
    snprintf(r->sensors[i], sizeof r->sensors[i], "%s", name);
    return i;
}

/* The filters of sensor i, made at its first sample. 0 or -1. */
static int sensor_filters(struct run *r, int i)
{
    if (r->ready[i])
        return 0;
    const char *name = r->sensors[i];
    for (int k = 0; k < r->n_modes; k++) {
        if (r->filters[i][k]) /* made by an earlier call that failed on a later mode */
            continue;
        ht_filter_params p;
        ht_filter_params_default(&p, r->modes[k]);
        for (int o = 0; o < r->n_ov; o++)
            ht_filter_params_set(&p, r->ov_key[o], r->ov_val[o], NULL, 0); /* checked in main */
        const char *suffix = k == 0 ? NULL : ht_filter_mode_name(r->modes[k]); /* primary: ORIENT_<SENSOR> */
        if (ht_mode_channel(r->orient_chan[i][k], sizeof r->orient_chan[i][k], "ORIENT_", name, suffix) != 0 ||
            ht_mode_channel(r->diag_chan[i][k], sizeof r->diag_chan[i][k], "FILTER_DIAG_", name, suffix) != 0 ||
            !(r->filters[i][k] = ht_filter_create(&p, NULL, NULL, 0)))
            return -1;
    }
    r->ready[i] = 1;
    r->n_filtered++;
    return 0;
}

/* The index in r->modes of a mode name, or -1 (unknown or not replayed). */
static int mode_index(const struct run *r, const char *name)
{
    ht_filter_mode m;
    if (ht_filter_mode_parse(name, &m) == 0)
        for (int j = 0; j < r->n_modes; j++)
            if (r->modes[j] == m)
                return j;
    return -1;
}

static uint64_t pend_hash(int32_t key, int64_t seq)
{
    uint64_t h = (uint64_t)seq * 0x9E3779B97F4A7C15ull ^ (uint64_t)key * 0xC2B2AE3D27D4EB4Full;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    return h ^ (h >> 29);
}

static int pend_grow(struct pend_table *t)
{
    size_t cap = t->cap ? t->cap * 2 : 1024;
    struct pend *e = calloc(cap, sizeof *e);
    if (!e)
        return -1;
    for (size_t i = 0; i < t->cap; i++)
        if (t->e[i].key) {
            size_t j = pend_hash(t->e[i].key, t->e[i].seq) & (cap - 1);
            while (e[j].key)
                j = (j + 1) & (cap - 1);
            e[j] = t->e[i];
        }
    free(t->e);
    t->e = e;
    t->cap = cap;
    return 0;
}

/* Linear probing, deletion by backward shift (no tombstones). */
static void pend_delete(struct pend_table *t, size_t i)
{
    size_t m = t->cap - 1, j = i;
    for (;;) {
        j = (j + 1) & m;
        if (!t->e[j].key)
            break;
        size_t h = pend_hash(t->e[j].key, t->e[j].seq) & m;
        if (i <= j ? (h <= i || h > j) : (h <= i && h > j)) { /* its home is not in (i, j]: move it back */
            t->e[i] = t->e[j];
            i = j;
        }
    }
    t->e[i].key = 0;
    t->n--;
}

static void cmp_pair(struct cmp_stats *c, const double mine[4], const double rec[4])
{
    int same = memcmp(mine, rec, 4 * sizeof(double)) == 0;
    double deg = same ? 0.0 : ht_qangle(mine, rec) * 57.29577951308232;
    c->n++;
    c->identical += same;
    c->sum_deg += deg;
    if (deg > c->max_deg)
        c->max_deg = deg;
}

/* One estimate of sensor si, mode k, sample seq: recorded (from the log) or made here. Compared
 * with its counterpart if that was seen already, else kept until it comes. */
static void cmp_offer(struct run *r, int si, int k, int64_t seq, const double q[4], int recorded)
{
    struct pend_table *t = &r->pend;
    int32_t key = si * HT_MODE_COUNT_ + k + 1;
    if (t->cap) {
        size_t m = t->cap - 1;
        for (size_t i = pend_hash(key, seq) & m; t->e[i].key; i = (i + 1) & m) {
            struct pend *e = &t->e[i];
            if (e->key == key && e->seq == seq && e->recorded != recorded) {
                cmp_pair(&r->cmp[si][k], recorded ? e->q : q, recorded ? q : e->q);
                pend_delete(t, i);
                return;
            }
        }
    }
    if (!recorded && r->prescanned && !r->recorded_pair[si][k]) { /* none in the whole log: count, keep nothing */
        r->cmp[si][k].input_no_recorded++;
        return;
    }
    if ((t->n + 1) * 2 > t->cap && pend_grow(t) != 0) {
        r->oom = 1;
        return;
    }
    size_t m = t->cap - 1, i = pend_hash(key, seq) & m;
    while (t->e[i].key)
        i = (i + 1) & m;
    t->e[i].key = key;
    t->e[i].seq = seq;
    t->e[i].recorded = recorded;
    memcpy(t->e[i].q, q, sizeof t->e[i].q);
    t->n++;
}

/* What is left has no counterpart anywhere in the log. */
static void cmp_finish(struct run *r)
{
    for (size_t i = 0; i < r->pend.cap; i++) {
        const struct pend *e = &r->pend.e[i];
        if (!e->key)
            continue;
        struct cmp_stats *c = &r->cmp[(e->key - 1) / HT_MODE_COUNT_][(e->key - 1) % HT_MODE_COUNT_];
        if (e->recorded)
            c->recorded_no_input++;
        else
            c->input_no_recorded++;
    }
    free(r->pend.e);
    memset(&r->pend, 0, sizeof r->pend);
}

/* --compare on a regular file: which (sensor, mode) pairs have recorded estimates anywhere in the
 * log (a first pass that decodes only ORIENT_*), so that the new estimates of the other pairs are
 * counted rather than kept to the end. */
static void cmp_prescan(struct run *r, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return;
    struct ht_evlog *log = ht_evlog_open(path, "r");
    if (!log)
        return;
    struct ht_evlog_event ev;
    int rc;
    while ((rc = ht_evlog_read(log, &ev)) == 1) {
        ht_orient_t o;
        if (strncmp(ev.channel, "ORIENT_", 7) != 0 || ht_orient_t_decode(ev.data, 0, ev.datalen, &o) < 0)
            continue;
        int si = sensor_index(r, o.sensor), k = mode_index(r, o.mode);
        if (si >= 0 && k >= 0)
            r->recorded_pair[si][k] = 1;
        ht_orient_t_decode_cleanup(&o);
    }
    r->prescanned = rc == 0;
    ht_evlog_close(log);
}

static void write_event(struct run *r, int64_t ts, const char *chan, void *buf, int len)
{
    if (ht_evlog_write(r->out, ts, chan, buf, len) == 0)
        r->n_out++;
}

static void process(struct run *r, const ht_imu_t *m, int64_t event_ts)
{
    int si = sensor_index(r, m->sensor);
    if (si < 0 || sensor_filters(r, si) != 0) {
        if (!r->n_no_filter++)
            HT_ERROR("sensor %s: no filter (more than %d sensors, or out of memory): its samples are skipped",
                     m->sensor, MAX_SENSORS);
        return;
    }
    r->n_in++;
    ht_filter_sample s;
    ht_imu_to_sample(m, &s);
    for (int k = 0; k < r->n_modes; k++) {
        ht_filter_output o;
        ht_filter_diag d;
        if (ht_filter_step(r->filters[si][k], &s, &o, r->diag ? &d : NULL) != HT_FILTER_OK && k == 0)
            r->n_rejected++;
        const char *mname = ht_filter_mode_name(r->modes[k]);
        if (r->compare)
            cmp_offer(r, si, k, m->seq, o.q_wxyz, 0);
        if (r->csv)
            fprintf(r->csv, "%s,%s,%lld,%lld,%.9f,%.9f,%.9f,%.9f,%u\n", m->sensor, mname, (long long)m->seq,
                    (long long)s.t_us, o.q_wxyz[0], o.q_wxyz[1], o.q_wxyz[2], o.q_wxyz[3], o.flags);
        if (r->out) {
            char buf[4096];
            ht_orient_t om;
            ht_fill_orient(&om, m, mname, &o);
            int len = ht_orient_t_encode(buf, 0, sizeof buf, &om);
            if (len > 0)
                write_event(r, event_ts, r->orient_chan[si][k], buf, len);
            if (r->diag) {
                ht_filter_diag_t dm;
                ht_fill_diag(&dm, m, mname, &d);
                len = ht_filter_diag_t_encode(buf, 0, sizeof buf, &dm);
                if (len > 0)
                    write_event(r, event_ts, r->diag_chan[si][k], buf, len);
            }
        }
    }
}

/* A recorded estimate from the input log. */
static void compare_recorded(struct run *r, const ht_orient_t *o)
{
    r->n_recorded++;
    int k = mode_index(r, o->mode);
    if (k < 0) {
        r->cmp_other_mode++;
        return;
    }
    int si = sensor_index(r, o->sensor);
    if (si < 0) {
        r->cmp_too_many_sensors++;
        return;
    }
    r->recorded_pair[si][k] = 1; /* (a log that grew after the pre-scan) */
    cmp_offer(r, si, k, o->seq, o->q_wxyz, 1);
}

static void print_compare(const struct run *r)
{
    /* rows by sensor name: the order of the events in the log changes nothing */
    int order[MAX_SENSORS];
    for (int i = 0; i < r->n_sensors; i++)
        order[i] = i;
    for (int i = 1; i < r->n_sensors; i++)
        for (int j = i; j > 0 && strcmp(r->sensors[order[j - 1]], r->sensors[order[j]]) > 0; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    int64_t n = 0, same = 0, no_input = 0, no_rec = 0;
    printf("| sensor | mode | compared | bit-identical | max diff (deg) | mean diff (deg) | recorded, no input | "
           "input, no recorded |\n");
    printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
    for (int j = 0; j < r->n_sensors; j++)
        for (int k = 0; k < r->n_modes; k++) {
            int i = order[j];
            const struct cmp_stats *c = &r->cmp[i][k];
            if (!c->n && !c->recorded_no_input && !c->input_no_recorded)
                continue;
            printf("| %s | %s | %lld | %lld | %.3g | %.3g | %lld | %lld |\n", r->sensors[i],
                   ht_filter_mode_name(r->modes[k]), (long long)c->n, (long long)c->identical, c->max_deg,
                   c->n ? c->sum_deg / (double)c->n : 0.0, (long long)c->recorded_no_input,
                   (long long)c->input_no_recorded);
            n += c->n;
            same += c->identical;
            no_input += c->recorded_no_input;
            no_rec += c->input_no_recorded;
        }
    printf("compare: %lld recorded estimates: %lld compared (%lld bit-identical), %lld with no input in the log, "
           "%lld of modes not replayed, %lld of sensors beyond %d; %lld new estimates with no recorded one\n",
           (long long)r->n_recorded, (long long)n, (long long)same, (long long)no_input, (long long)r->cmp_other_mode,
           (long long)r->cmp_too_many_sensors, MAX_SENSORS, (long long)no_rec);
}

static void progress(struct run *r, double frac)
{
    if (!r->progress)
        return;
    int pct = (int)(frac * 100.0);
    if (pct == r->last_pct)
        return;
    r->last_pct = pct;
    char bar[41];
    int fill = pct * 40 / 100;
    for (int i = 0; i < 40; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[40] = 0;
    fprintf(stderr, "\r[%s] %3d%%  %lld samples", bar, pct, (long long)r->n_in);
    if (pct >= 100)
        fputc('\n', stderr);
}

static int run_csv(struct run *r, const char *path, const char *sensor)
{
    struct ht_dataset_row *rows;
    int64_t n;
    char msg[512];
    ht_dataset_err e = ht_dataset_load(path, -1, &rows, &n, msg, sizeof msg);
    if (e != HT_DATASET_OK) {
        HT_ERROR("%s", msg);
        return e == HT_DATASET_ERR_FORMAT ? 2 : 1;
    }
    char name[64];
    snprintf(name, sizeof name, "%s", sensor);
    for (int64_t i = 0; i < n; i++) {
        ht_imu_t m;
        ht_dataset_row_to_imu(&rows[i], name, &m);
        process(r, &m, rows[i].t_us);
        if ((i & 1023) == 0 || i == n - 1)
            progress(r, (double)(i + 1) / (double)n);
    }
    free(rows);
    return 0;
}

/* Exit codes (also the CSV path's): 0 done (warnings allowed), 1 an I/O error, 2 an input that is no
 * usable log (empty, not an LCM event log, no IMU_* event). */
static int run_log(struct run *r, const char *path)
{
    if (r->compare)
        cmp_prescan(r, path);
    struct ht_evlog *log = ht_evlog_open(path, "r");
    if (!log) {
        HT_ERROR("%s: cannot open LCM log: %s", path, strerror(errno));
        return 1;
    }
    struct stat st;
    int regular = stat(path, &st) == 0 && S_ISREG(st.st_mode); /* else a pipe: no size, no offsets */
    long size = regular ? (long)st.st_size : 0;
    int64_t n_events = 0, n_imu = 0, n_bad = 0, n_back = 0, max_back = 0, prev_ts = 0;
    long end_good = 0; /* byte offset just after the last whole event */
    struct ht_evlog_event ev;
    int rc;
    while ((rc = ht_evlog_read(log, &ev)) == 1) {
        if (n_events++ && ev.timestamp < prev_ts) {
            n_back++;
            if (prev_ts - ev.timestamp > max_back)
                max_back = prev_ts - ev.timestamp;
        }
        prev_ts = ev.timestamp;
        end_good = ht_evlog_tell(log);
        if (strncmp(ev.channel, "IMU_", 4) == 0) {
            ht_imu_t m;
            n_imu++;
            if (ht_imu_t_decode(ev.data, 0, ev.datalen, &m) >= 0) {
                process(r, &m, ev.timestamp);
                ht_imu_t_decode_cleanup(&m);
            } else {
                n_bad++;
            }
        } else if (r->compare && strncmp(ev.channel, "ORIENT_", 7) == 0) {
            ht_orient_t o;
            if (ht_orient_t_decode(ev.data, 0, ev.datalen, &o) >= 0) {
                compare_recorded(r, &o);
                ht_orient_t_decode_cleanup(&o);
            } else {
                r->n_bad_orient++;
            }
        }
        if ((n_events & 4095) == 0 && size > 0)
            progress(r, (double)ht_evlog_tell(log) / (double)size);
    }
    if (size > 0 && n_events)
        progress(r, 1.0);
    int ret = 0;
    if (rc < 0) {
        HT_ERROR("%s: read error after %lld events: %s", path, (long long)n_events, strerror(errno));
        ret = 1;
    } else if (n_events == 0 && size == 0 && !log->truncated) {
        HT_ERROR("%s: empty file (0 bytes): not an LCM event log", path);
        ret = 2;
    } else if (n_events == 0) {
        if (regular)
            HT_ERROR("%s: not an LCM event log: no complete event in its %ld bytes", path, size);
        else
            HT_ERROR("%s: not an LCM event log: no complete event in it", path);
        ret = 2;
    } else {
        if (log->truncated && !regular)
            HT_WARN("%s: truncated after %lld events: an incomplete event at the end was skipped; the events before "
                    "it were used", path, (long long)n_events);
        else if (log->truncated)
            HT_WARN("%s: truncated after %lld events: the %ld bytes from byte offset %ld are an incomplete event and "
                    "were skipped; the events before them were used",
                    path, (long long)n_events, size - end_good, end_good);
        if (log->n_resyncs)
            HT_WARN("%s: %lld corrupt stretch(es), %lld bytes skipped to the next event", path,
                    (long long)log->n_resyncs, (long long)log->bytes_skipped);
        if (n_back)
            HT_WARN("%s: event timestamps go backwards %lld times in %lld events (at most %.6f s): a log of a multicast "
                    "bus is not in time order; samples and estimates are matched by sensor, mode and seq",
                    path, (long long)n_back, (long long)n_events, (double)max_back * 1e-6);
        if (n_bad)
            HT_WARN("%lld IMU_* events did not decode as ht.imu_t and were skipped", (long long)n_bad);
        if (r->n_bad_orient)
            HT_WARN("%lld ORIENT_* events did not decode as ht.orient_t and were not compared",
                    (long long)r->n_bad_orient);
        if (!n_imu) {
            HT_ERROR("%s: no IMU_* event in its %lld events: nothing to filter", path, (long long)n_events);
            ret = 2;
        }
    }
    ht_evlog_close(log);
    return ret;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    static const struct option opts[] = {{"mode", required_argument, 0, 'm'},    {"sensor", required_argument, 0, 's'},
                                         {"out-csv", required_argument, 0, 'o'}, {"out-log", required_argument, 0, 'l'},
                                         {"no-diag", no_argument, 0, 'D'},       {"no-progress", no_argument, 0, 'P'},
                                         {"compare", no_argument, 0, 'C'},       {"param", required_argument, 0, 'p'},
                                         {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    struct run r;
    memset(&r, 0, sizeof r);
    r.diag = 1;
    r.progress = isatty(2);
    r.last_pct = -1;
    parse_modes("all", &r);
    const char *csv_path = NULL, *log_path = NULL, *sensor = "HAND";
    int c;
    while ((c = getopt_long(argc, argv, "m:s:o:l:p:vqh", opts, NULL)) != -1) {
        switch (c) {
        case 'm':
            if (parse_modes(optarg, &r) != 0)
                return 2;
            break;
        case 's': sensor = optarg; break;
        case 'o': csv_path = optarg; break;
        case 'l': log_path = optarg; break;
        case 'D': r.diag = 0; break;
        case 'P': r.progress = 0; break;
        case 'C': r.compare = 1; break;
        case 'p': {
            char *eq = strchr(optarg, '=');
            char msg[256];
            ht_filter_params tp;
            ht_filter_params_default(&tp, HT_MODE_ROBUST);
            if (!eq || r.n_ov == MAX_OVERRIDES) {
                HT_ERROR("--param: expected KEY=VALUE, got '%s'", optarg);
                return 2;
            }
            *eq = 0;
            if (ht_filter_params_set(&tp, optarg, eq + 1, msg, sizeof msg) != HT_FILTER_OK ||
                ht_filter_params_validate(&tp, msg, sizeof msg) != HT_FILTER_OK) {
                HT_ERROR("--param: %s", msg);
                return 2;
            }
            r.ov_key[r.n_ov] = optarg;
            r.ov_val[r.n_ov++] = eq + 1;
            break;
        }
        case 'v': ht_log_adjust(+1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (optind != argc - 1) {
        HT_ERROR("expected exactly one INPUT (try --help)");
        return 2;
    }
    const char *in = argv[optind];
    if (csv_path) {
        r.csv = strcmp(csv_path, "-") == 0 ? stdout : fopen(csv_path, "w");
        if (!r.csv) {
            HT_ERROR("%s: %s", csv_path, strerror(errno));
            return 1;
        }
        fprintf(r.csv, "sensor,mode,seq,t_us,qw,qx,qy,qz,flags\n");
    }
    if (log_path && !(r.out = ht_evlog_open(log_path, "w"))) {
        HT_ERROR("%s: %s", log_path, strerror(errno));
        return 1;
    }
    size_t len = strlen(in);
    int is_csv = len > 4 && strcmp(in + len - 4, ".csv") == 0;
    if (is_csv && r.compare) {
        HT_ERROR("--compare needs an LCM log as INPUT (a CSV file has no recorded estimates)");
        return 2;
    }
    int rc = is_csv ? run_csv(&r, in, sensor) : run_log(&r, in);
    HT_INFO("%lld samples in, %lld rejected, %d sensor(s) x %d mode(s), %lld events out", (long long)r.n_in,
            (long long)r.n_rejected, r.n_filtered, r.n_modes, (long long)r.n_out);
    if (r.compare && rc == 0) {
        cmp_finish(&r);
        if (r.oom) {
            HT_ERROR("--compare: out of memory for the estimates waiting for their counterpart: comparison incomplete");
            rc = 1;
        } else {
            print_compare(&r);
        }
    }
    free(r.pend.e);
    for (int i = 0; i < r.n_sensors; i++)
        for (int k = 0; k < r.n_modes; k++)
            ht_filter_destroy(r.filters[i][k]);
    if (r.csv && r.csv != stdout)
        fclose(r.csv);
    if (r.out && ht_evlog_close(r.out) != 0) {
        HT_ERROR("%s: write failed: %s", log_path, strerror(errno));
        rc = 1;
    }
    if (rc != 0 && r.out && r.n_out == 0)
        unlink(log_path); /* the input could not be read or was no usable log: leave no empty output behind */
    return rc;
}
