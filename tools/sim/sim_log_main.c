/* ht-sim-log: writes an LCM log of an emulated glove (IMU_<SENSOR> and
 * TRUTH_<SENSOR> for each sensor) from the ht_sim motion + sensor model.
 * Deterministic for a given seed. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


#include "ht_evlog.h"
#include "ht_ground_truth_t.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_sim.h"

#define MAX_SECONDS 1e6 /* 11.6 days */
#define MAX_RATE_HZ 10000.0
#define MAX_SEED 1000000000000ULL /* per-sensor seeds are seed * 100 + i */

/* A finite number in (0, hi], or a message and -1. */
static int num_opt(const char *opt, const char *s, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v) || errno == ERANGE) {
        HT_ERROR("%s: '%s' is not a finite number", opt, s);
        return -1;
    }
    if (!(v > 0 && v <= hi)) {
        HT_ERROR("%s: %s is out of range (0, %g]", opt, s, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    double seconds = 60, rate = 100;
    unsigned long long seed = 1;
    const char *sensors = "HAND,INDEX";
    static const struct option opts[] = {{"seconds", required_argument, 0, 't'}, {"rate", required_argument, 0, 'r'},
                                         {"seed", required_argument, 0, 'S'},    {"sensors", required_argument, 0, 's'},
                                         {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "t:r:s:vqh", opts, NULL)) != -1) {
        switch (c) {
        case 't':
            if (num_opt("--seconds", optarg, MAX_SECONDS, &seconds) != 0)
                return 2;
            break;
        case 'r':
            if (num_opt("--rate", optarg, MAX_RATE_HZ, &rate) != 0)
                return 2;
            break;
        case 'S': {
            char *end;
            errno = 0;
            seed = strtoull(optarg, &end, 10);
            if (optarg[0] < '0' || optarg[0] > '9' || *end || errno == ERANGE || seed > MAX_SEED) {
                HT_ERROR("--seed: '%s' is not an integer in [0, %llu]", optarg, (unsigned long long)MAX_SEED);
                return 2;
            }
            break;
        }
        case 's': sensors = optarg; break;
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h':
            printf("usage: ht-sim-log [--seconds S] [--rate HZ] [--seed N] [--sensors A,B] OUT.lcm\n"
                   "Writes IMU_<SENSOR> and TRUTH_<SENSOR> events of an emulated glove.\n"
                   "  --seconds S    0 < S <= %g (default 60)\n"
                   "  --rate HZ      0 < HZ <= %g (default 100)\n"
                   "  --seed N       integer, 0 <= N <= %llu (default 1)\n"
                   "  --sensors A,B  1 to 8 names of 1 to 31 letters, digits or '_' (default HAND,INDEX)\n"
                   "Exit: 0 written, 1 a write error, 2 a bad option.\n",
                   MAX_SECONDS, MAX_RATE_HZ, (unsigned long long)MAX_SEED);
            return 0;
        default: return 2;
        }
    }
    if (optind != argc - 1) {
        HT_ERROR("need exactly one OUT file (try --help)");
        return 2;
    }
    char names[8][32];
    int ns = 0;
    char buf[256];
    if (strlen(sensors) >= sizeof buf) {
        HT_ERROR("--sensors: too long");
        return 2;
    }
    snprintf(buf, sizeof buf, "%s", sensors);
    for (char *t = strtok(buf, ","); t; t = strtok(NULL, ",")) {
        size_t l = strlen(t), ok = l > 0 && l < sizeof names[0];
        for (size_t j = 0; j < l; j++)
            ok = ok && (isalnum((unsigned char)t[j]) || t[j] == '_');
        if (!ok || ns == 8) {
            HT_ERROR("--sensors: '%s': %s", sensors, ns == 8 ? "more than 8 sensors" : "a name is not 1 to 31 letters, digits or '_'");
            return 2;
        }
        snprintf(names[ns++], sizeof names[0], "%s", t);
    }
    if (!ns) {
        HT_ERROR("--sensors: no sensor name in '%s'", sensors);
        return 2;
    }
    int64_t n = (int64_t)(seconds * rate);
    if (n < 1) {
        HT_ERROR("--seconds %g at --rate %g gives no sample", seconds, rate);
        return 2;
    }
    struct ht_evlog *log = ht_evlog_open(argv[optind], "w");
    if (!log) {
        HT_ERROR("%s: %s", argv[optind], strerror(errno));
        return 1;
    }
    struct ht_sim sims[8];
    for (int i = 0; i < ns; i++) {
        struct ht_sim_params p;
        ht_sim_params_default(&p);
        p.rate_hz = rate;
        p.seed = seed * 100 + (uint64_t)i;
        p.phase_offset_s = 0.37 * i; /* the index moves a little out of step with the hand */
        ht_sim_init(&sims[i], &p);
    }
    const int64_t t0 = 1700000000000000LL; /* fixed epoch: deterministic logs */
    for (int64_t k = 0; k < n; k++) {
        for (int i = 0; i < ns; i++) {
            struct ht_sim_sample s;
            ht_sim_next(&sims[i], &s);
            ht_imu_t m = {0};
            m.utime = t0 + s.t_us;
            m.device_utime = s.t_us;
            m.seq = k;
            m.sensor = names[i];
            memcpy(m.gyro_rad_s, s.gyro_rad_s, sizeof m.gyro_rad_s);
            memcpy(m.accel_m_s2, s.accel_m_s2, sizeof m.accel_m_s2);
            memcpy(m.mag_ut, s.mag_ut, sizeof m.mag_ut);
            m.has_mag = 1;
            m.has_confidence = 1;
            m.confidence = (float)s.confidence;
            char chan[64], enc[1024];
            int len = ht_imu_t_encode(enc, 0, sizeof enc, &m);
            ht_channel_name(chan, sizeof chan, "IMU_", names[i], "");
            if (len < 0 || ht_evlog_write(log, m.utime, chan, enc, len) != 0) {
                HT_ERROR("write failed: %s", strerror(errno));
                return 1;
            }
            ht_ground_truth_t g = {0};
            g.utime = m.utime;
            g.seq = k;
            g.device_utime = s.t_us;
            g.sensor = names[i];
            g.source = "emulator";
            g.valid = 1;
            memcpy(g.q_wxyz, s.q_true_wxyz, sizeof g.q_wxyz);
            g.segment = (int8_t)s.segment;
            len = ht_ground_truth_t_encode(enc, 0, sizeof enc, &g);
            ht_channel_name(chan, sizeof chan, "TRUTH_", names[i], "");
            if (len < 0 || ht_evlog_write(log, m.utime, chan, enc, len) != 0) {
                HT_ERROR("write failed: %s", strerror(errno));
                return 1;
            }
        }
    }
    if (ht_evlog_close(log) != 0) {
        HT_ERROR("%s: %s", argv[optind], strerror(errno));
        return 1;
    }
    HT_INFO("wrote %lld samples x %d sensors to %s", (long long)n, ns, argv[optind]);
    return 0;
}
