/* seqpub: the logger tests' publisher. Publishes COUNT ht_imu_t messages on
 * CHANNEL at RATE Hz with exact seqs (0, 1, 2, ...; with GAP_EVERY > 0 one
 * seq is skipped after every GAP_EVERY messages: an injected gap), and
 * writes "seq utime" of every message it published to RECORD (utime: the
 * wall-clock publish time, also in the message). Prints a JSON summary.
 * usage: seqpub URL RATE COUNT RECORD [GAP_EVERY [CHANNEL]] */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "ht_args.h"
#include "ht_imu_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_time.h"

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    ht_args_positional(argc, argv, "URL RATE COUNT RECORD [GAP_EVERY [CHANNEL]]");
    if (argc < 5) {
        fprintf(stderr, "usage: %s URL RATE COUNT RECORD [GAP_EVERY [CHANNEL]]\n", argv[0]);
        return 2;
    }
    double rate = atof(argv[2]);
    long count = atol(argv[3]), gap_every = argc > 5 ? atol(argv[5]) : 0;
    const char *chan = argc > 6 ? argv[6] : "IMU_T0";
    if (!(rate > 0) || count < 1 || gap_every < 0)
        return 2;
    FILE *rec = fopen(argv[4], "w");
    int64_t *useq = malloc(sizeof(int64_t) * 2 * (size_t)count);
    if (!rec || !useq)
        return 1;
    lcm_t *lcm = ht_lcm_create(argv[1]);
    if (!lcm)
        return 1;
    int64_t seq = 0, sent = 0, failed = 0, skipped = 0;
    int64_t t0 = ht_mono_ns();
    for (long k = 0; k < count; k++) {
        int64_t due = t0 + (int64_t)((double)k * 1e9 / rate);
        for (int64_t left; (left = due - ht_mono_ns()) > 0;) {
            struct timespec ts = {0, left > 200000 ? left - 100000 : left};
            nanosleep(&ts, NULL);
        }
        ht_imu_t m = {0};
        m.utime = ht_now_us();
        m.device_utime = -1;
        m.seq = seq;
        m.sensor = "T0";
        m.accel_m_s2[2] = 9.81;
        if (ht_imu_t_publish(lcm, chan, &m) == 0) {
            useq[2 * sent] = seq;
            useq[2 * sent + 1] = m.utime;
            sent++;
        } else {
            failed++;
        }
        seq++;
        if (gap_every > 0 && (k + 1) % gap_every == 0 && k + 1 < count) {
            seq++;
            skipped++;
        }
    }
    for (int64_t i = 0; i < sent; i++)
        fprintf(rec, "%lld %lld\n", (long long)useq[2 * i], (long long)useq[2 * i + 1]);
    fclose(rec);
    printf("{\"sent\": %lld, \"failed\": %lld, \"skipped_seqs\": %lld}\n", (long long)sent, (long long)failed,
           (long long)skipped);
    free(useq);
    lcm_destroy(lcm);
    return failed ? 1 : 0;
}
