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
#include "ht_filter.h"
#include "ht_filter_sample_conv.h"
#include "ht_channels.h"
#include "ht_evlog.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_quat.h"

#define MAX_SENSORS 64
#define RING 8192 /* new estimates kept per sensor and mode for --compare */

struct ring_entry {
    int64_t seq;
    double q[4];
};

struct cmp_stats {
    int64_t n, identical;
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
    int n_sensors;
    FILE *csv;
    struct ht_evlog *out;
    char orient_chan[MAX_SENSORS][HT_MODE_COUNT_][96], diag_chan[MAX_SENSORS][HT_MODE_COUNT_][96];
    int diag;
    int64_t n_in, n_rejected, n_out;
    int progress;
    int last_pct;
    int compare;
    struct ring_entry *ring[MAX_SENSORS][HT_MODE_COUNT_];
    struct cmp_stats cmp[MAX_SENSORS][HT_MODE_COUNT_];
    int64_t cmp_unmatched, cmp_other_mode;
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
               "  -v, -q               more / less logging\n"
               "  -h, --help\n");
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

static int sensor_index(struct run *r, const char *name)
{
    for (int i = 0; i < r->n_sensors; i++)
        if (strcmp(r->sensors[i], name) == 0)
            return i;
    if (r->n_sensors == MAX_SENSORS)
        return -1;
    int i = r->n_sensors++;
    snprintf(r->sensors[i], sizeof r->sensors[i], "%s", name);
    for (int k = 0; k < r->n_modes; k++) {
        ht_filter_params p;
        ht_filter_params_default(&p, r->modes[k]);
        for (int o = 0; o < r->n_ov; o++)
            ht_filter_params_set(&p, r->ov_key[o], r->ov_val[o], NULL, 0); /* checked in main */
        r->filters[i][k] = ht_filter_create(&p, NULL, NULL, 0);
        const char *suffix = k == 0 ? NULL : ht_filter_mode_name(r->modes[k]); /* primary: ORIENT_<SENSOR> */
        if (!r->filters[i][k] ||
            ht_mode_channel(r->orient_chan[i][k], sizeof r->orient_chan[i][k], "ORIENT_", name, suffix) != 0 ||
            ht_mode_channel(r->diag_chan[i][k], sizeof r->diag_chan[i][k], "FILTER_DIAG_", name, suffix) != 0)
            return -1;
        if (r->compare) {
            r->ring[i][k] = calloc(RING, sizeof(struct ring_entry));
            if (!r->ring[i][k])
                return -1;
            for (int j = 0; j < RING; j++)
                r->ring[i][k][j].seq = -1;
        }
    }
    return i;
}

static void write_event(struct run *r, int64_t ts, const char *chan, void *buf, int len)
{
    if (ht_evlog_write(r->out, ts, chan, buf, len) == 0)
        r->n_out++;
}

static void process(struct run *r, const ht_imu_t *m, int64_t event_ts)
{
    int si = sensor_index(r, m->sensor);
    if (si < 0) {
        HT_ERROR("too many sensors (max %d)", MAX_SENSORS);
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
        if (r->compare) {
            struct ring_entry *e = &r->ring[si][k][(uint64_t)m->seq % RING];
            e->seq = m->seq;
            memcpy(e->q, o.q_wxyz, sizeof e->q);
        }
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

/* A recorded estimate from the input log vs the one this build just made. */
static void compare_recorded(struct run *r, const ht_orient_t *o)
{
    ht_filter_mode m;
    int si = -1, k = -1;
    for (int i = 0; i < r->n_sensors; i++)
        if (strcmp(r->sensors[i], o->sensor) == 0)
            si = i;
    if (ht_filter_mode_parse(o->mode, &m) == 0)
        for (int j = 0; j < r->n_modes; j++)
            if (r->modes[j] == m)
                k = j;
    if (k < 0) {
        r->cmp_other_mode++;
        return;
    }
    if (si < 0) {
        r->cmp_unmatched++;
        return;
    }
    const struct ring_entry *e = &r->ring[si][k][(uint64_t)o->seq % RING];
    if (e->seq != o->seq) {
        r->cmp_unmatched++;
        return;
    }
    struct cmp_stats *c = &r->cmp[si][k];
    int same = memcmp(e->q, o->q_wxyz, sizeof e->q) == 0;
    double deg = same ? 0.0 : ht_qangle(e->q, o->q_wxyz) * 57.29577951308232;
    c->n++;
    c->identical += same;
    c->sum_deg += deg;
    if (deg > c->max_deg)
        c->max_deg = deg;
}

static void print_compare(const struct run *r)
{
    printf("| sensor | mode | compared | bit-identical | max diff (deg) | mean diff (deg) |\n");
    printf("|---|---|---:|---:|---:|---:|\n");
    for (int i = 0; i < r->n_sensors; i++)
        for (int k = 0; k < r->n_modes; k++) {
            const struct cmp_stats *c = &r->cmp[i][k];
            if (!c->n)
                continue;
            printf("| %s | %s | %lld | %lld | %.3g | %.3g |\n", r->sensors[i], ht_filter_mode_name(r->modes[k]),
                   (long long)c->n, (long long)c->identical, c->max_deg, c->sum_deg / (double)c->n);
        }
    if (r->cmp_unmatched || r->cmp_other_mode)
        printf("(%lld recorded estimates had no counterpart, %lld were of modes not replayed)\n",
               (long long)r->cmp_unmatched, (long long)r->cmp_other_mode);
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
        ht_imu_t m = {0};
        m.utime = rows[i].t_us;
        m.device_utime = rows[i].t_us;
        m.seq = rows[i].index;
        m.sensor = name;
        memcpy(m.gyro_rad_s, rows[i].gyro_rad_s, sizeof m.gyro_rad_s);
        memcpy(m.accel_m_s2, rows[i].accel_m_s2, sizeof m.accel_m_s2);
        memcpy(m.mag_ut, rows[i].mag_ut, sizeof m.mag_ut);
        m.has_mag = 1;
        m.has_confidence = (int8_t)rows[i].has_confidence;
        m.confidence = (float)rows[i].confidence;
        process(r, &m, rows[i].t_us);
        if ((i & 1023) == 0 || i == n - 1)
            progress(r, (double)(i + 1) / (double)n);
    }
    free(rows);
    return 0;
}

static int run_log(struct run *r, const char *path)
{
    struct ht_evlog *log = ht_evlog_open(path, "r");
    if (!log) {
        HT_ERROR("%s: cannot open LCM log: %s", path, strerror(errno));
        return 1;
    }
    struct stat st;
    long size = stat(path, &st) == 0 ? (long)st.st_size : 0;
    int64_t n_events = 0, n_bad = 0, n_bad_orient = 0;
    struct ht_evlog_event ev;
    int rc;
    while ((rc = ht_evlog_read(log, &ev)) == 1) {
        n_events++;
        if (strncmp(ev.channel, "IMU_", 4) == 0) {
            ht_imu_t m;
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
                n_bad_orient++;
            }
        }
        if ((n_events & 4095) == 0 && size > 0)
            progress(r, (double)ht_evlog_tell(log) / (double)size);
    }
    if (size > 0)
        progress(r, 1.0);
    if (rc < 0)
        HT_ERROR("%s: read error: %s", path, strerror(errno));
    if (log->truncated)
        HT_WARN("%s: the log ends inside an event (truncated file): the partial event was skipped", path);
    if (log->n_resyncs)
        HT_WARN("%s: %lld corrupt stretch(es), %lld bytes skipped to the next event", path, (long long)log->n_resyncs,
                (long long)log->bytes_skipped);
    if (n_bad)
        HT_WARN("%lld IMU_* events did not decode as ht.imu_t and were skipped", (long long)n_bad);
    if (n_bad_orient)
        HT_WARN("%lld ORIENT_* events did not decode as ht.orient_t and were not compared", (long long)n_bad_orient);
    ht_evlog_close(log);
    return rc < 0 ? 1 : 0;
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
    int rc = (len > 4 && strcmp(in + len - 4, ".csv") == 0) ? run_csv(&r, in, sensor) : run_log(&r, in);
    HT_INFO("%lld samples in, %lld rejected, %d sensor(s) x %d mode(s), %lld events out", (long long)r.n_in,
            (long long)r.n_rejected, r.n_sensors, r.n_modes, (long long)r.n_out);
    if (r.compare)
        print_compare(&r);
    for (int i = 0; i < r.n_sensors; i++)
        for (int k = 0; k < r.n_modes; k++) {
            ht_filter_destroy(r.filters[i][k]);
            free(r.ring[i][k]);
        }
    if (r.csv && r.csv != stdout)
        fclose(r.csv);
    if (r.out && ht_evlog_close(r.out) != 0) {
        HT_ERROR("%s: write failed: %s", log_path, strerror(errno));
        rc = 1;
    }
    return rc;
}
