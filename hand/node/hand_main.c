/* ht-hand: the hand model live (docs/hand.md). Thin main over hand_node.
 *   ht-hand --config FILE [--lcm-url URL] [--io batched|lcm] [--batch-above-hz HZ] [--batch-us US]
 *                                               run: IMU_<SENSOR> + HAND_CALIBRATE in (udpm://: the batched
 *                                               receiver, common/ht_udpm_loop, as ht-filter), HAND_JOINTS +
 *                                               HAND_CALIBRATION out (liblcm: HAND_JOINTS of 16 segments is
 *                                               larger than one short datagram of ht_udpm_tx)
 *   ht-hand --calibrate [--flex-s S] [--pose-s S] [--lcm-url URL]
 *                                               send one HAND_CALIBRATE command and exit
 *   ht-hand --config FILE --log IN.lcm --out OUT.lcm
 *                                               offline: the log's events in its order, no bus; OUT gets
 *                                               HAND_JOINTS and HAND_CALIBRATION (stamped as the input) */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>

#include "config.h"
#include "hand_node.h"
#include "ht_channels.h"
#include "ht_evlog.h"
#include "ht_hand_calibrate_t.h"
#include "ht_hand_calibration_t.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"
#include "ht_udpm.h"
#include "ht_udpm_loop.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: ht-hand --config FILE [--lcm-url URL] [--step-s S] [--io MODE] [--batch-above-hz HZ]\n"
               "                [--batch-us US] [--ready-file PATH]\n"
               "       ht-hand --calibrate [--flex-s S] [--pose-s S] [--lcm-url URL]\n"
               "       ht-hand --config FILE --log IN.lcm --out OUT.lcm   (offline, in the log's order)\n"
               "Runs the session config's hand model ([segment NAME] sections) on the segments' IMU_<SENSOR>\n"
               "samples (its own 6D filters) and publishes HAND_JOINTS per time step once calibrated;\n"
               "--calibrate sends the command: flex every joint for --flex-s (default 8; 0 = no axes), then\n"
               "hold the reference pose (hand flat, fingers straight and together) for --pose-s (default 2.5).\n"
               "Receiving (the samples; HAND_JOINTS and HAND_CALIBRATION are published with liblcm):\n"
               HT_UDPM_LOOP_USAGE
               "--ready-file PATH: created once subscribed (ht-launch waits for it before starting the drivers).\n"
               "Exit: 0 stopped by SIGINT/SIGTERM, 1 LCM failure, 2 bad usage or configuration.\n");
}

/* A calibration's outcome on stderr, for the user at the glove (the message itself is on HAND_CALIBRATION). */
static void say_calibration(const char *chan, const void *data, int len)
{
    ht_hand_calibration_t c;
    if (strcmp(chan, HT_CHANNEL_HAND_CALIBRATION) != 0 || ht_hand_calibration_t_decode(data, 0, len, &c) < 0)
        return;
    if (c.status == HT_HAND_CALIBRATION_T_STATUS_OK)
        HT_INFO("calibrated (%d segments)%s%s", c.n_segments, c.message[0] ? ": " : "", c.message);
    else
        HT_WARN("calibration failed, the previous one stays: %s", c.message);
    ht_hand_calibration_t_decode_cleanup(&c);
}

static void publish(void *ctx, const char *chan, const void *data, int len)
{
    say_calibration(chan, data, len);
    if (lcm_publish((lcm_t *)ctx, chan, data, (unsigned)len) != 0)
        HT_WARN("publish %s failed", chan);
}

struct offline {
    struct ht_evlog *out;
    int64_t ts; /* the input event's timestamp */
    int64_t n_out, n_fail;
};

static void publish_log(void *ctx, const char *chan, const void *data, int len)
{
    struct offline *o = ctx;
    if (ht_evlog_write(o->out, o->ts, chan, data, len) == 0)
        o->n_out++;
    else
        o->n_fail++;
}

/* The node's counters; with rx (batched) the receiver's too: every loss named (kernel drops, datagrams
 * cut, fragmented or not LCM). */
static void print_stats(const struct ht_hand_node *node, const struct ht_udpm_rx *rx, int live)
{
    struct ht_hand_node_stats s;
    ht_hand_node_get_stats(node, &s);
    HT_INFO("stopping: %lld messages in, %lld undecodable, %lld of unknown sensors, %lld rejected, %lld out of order, "
            "%lld ahead, %lld steps (%lld skipped), %lld HAND_JOINTS, %lld stale segment outputs, %lld calibrations "
            "(%lld failed, %lld bad commands)",
            (long long)s.n_in, (long long)s.n_decode_errors, (long long)s.n_unknown_sensor, (long long)s.n_rejected,
            (long long)s.n_out_of_order, (long long)s.n_ahead, (long long)s.n_steps, (long long)s.n_skipped_steps, (long long)s.n_published,
            (long long)s.n_stale, (long long)s.n_calibrations, (long long)s.n_calibration_failures,
            (long long)s.n_bad_commands);
    if (rx) {
        char line[512];
        ht_udpm_rx_summary(rx, line, sizeof line);
        HT_INFO("batched I/O: %s", line);
    } else if (live) {
        HT_INFO("liblcm I/O: datagrams the kernel dropped are not counted (--io batched counts them)");
    }
}

static void on_msg(const lcm_recv_buf_t *rbuf, const char *chan, void *user)
{
    ht_hand_node_feed((struct ht_hand_node *)user, chan, rbuf->data, (int)rbuf->data_size);
}

static void on_datagram(const char *chan, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    (void)recv_utime;
    ht_hand_node_feed((struct ht_hand_node *)user, chan, data, (int)len);
}

int main(int argc, char **argv)
{
    ht_log_init("ht-hand");
    const char *cfg_path = NULL, *url = NULL, *log_in = NULL, *log_out = NULL, *ready = NULL;
    double flex_s = 8, pose_s = 2.5, step_s = 0.01;
    int calibrate = 0;
    struct ht_udpm_loop_opts io;
    ht_udpm_loop_opts_default(&io);
    static const struct option opts[] = {HT_UDPM_LOOP_LONGOPTS,
                                         {"config", required_argument, 0, 'c'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"calibrate", no_argument, 0, 'C'},    {"flex-s", required_argument, 0, 'f'},
                                         {"pose-s", required_argument, 0, 'p'}, {"step-s", required_argument, 0, 's'},
                                         {"log", required_argument, 0, 'l'},    {"out", required_argument, 0, 'o'},
                                         {"ready-file", required_argument, 0, 'Y'},
                                         {"help", no_argument, 0, 'h'},         {0, 0, 0, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "vqh", opts, NULL)) != -1) {
        switch (c) {
        case 'Y': ready = optarg; break;
        case 'c': cfg_path = optarg; break;
        case 'U': url = optarg; break;
        case 'C': calibrate = 1; break;
        case 'l': log_in = optarg; break;
        case 'o': log_out = optarg; break;
        case 'f':
            if (ht_parse_double(optarg, 0, 60, &flex_s) != 0 || (flex_s > 0 && flex_s < 2)) {
                HT_ERROR("--flex-s: '%s' is not 0 or 2..60 s", optarg);
                return 2;
            }
            break;
        case 'p':
            if (ht_parse_double(optarg, 0.2, 10, &pose_s) != 0) {
                HT_ERROR("--pose-s: '%s' is not 0.2..10 s", optarg);
                return 2;
            }
            break;
        case 's':
            if (ht_parse_double(optarg, 0.001, 1, &step_s) != 0) {
                HT_ERROR("--step-s: '%s' is not 0.001..1 s", optarg);
                return 2;
            }
            break;
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default:
            switch (ht_udpm_loop_opts_parse(&io, c, optarg)) {
            case 1: break;
            case 0: usage(stderr); /* fall through */
            default: return 2;
            }
        }
    }
    if (ht_no_extra_args(argc, argv, optind) || ht_lcm_url_usage(url, "--lcm-url"))
        return 2;
    if (calibrate == !!cfg_path) {
        HT_ERROR("give --config FILE (run) or --calibrate (send the command)");
        usage(stderr);
        return 2;
    }
    if (!!log_in != !!log_out || (log_in && calibrate)) {
        HT_ERROR("--log IN and --out OUT go together, with --config");
        return 2;
    }
    const int batched = log_in || calibrate ? 0 : ht_udpm_loop_batched(&io, ht_lcm_url(url), NULL);
    if (batched < 0)
        return 2;
    /* 16 sensors x 200 Hz through liblcm (--io lcm): its default socket buffer (rmem_default, 208 KiB here) lost
       ~1.5 % of the samples on a loaded machine; ask for the processes' 4 MiB unless the URL says */
    char big_url[600];
    const char *u = ht_lcm_url(url);
    if (strncmp(u, "udpm://", 7) == 0 && !strstr(u, "recv_buf_size") && strlen(u) < 500) {
        snprintf(big_url, sizeof big_url, "%s%crecv_buf_size=%d", u, strchr(u, '?') ? '&' : '?',
                 HT_UDPM_PROCESS_RECV_BUF);
        u = big_url;
    }
    lcm_t *lcm = NULL;
    if (!log_in && !(lcm = ht_lcm_create(u)))
        return 1;
    if (calibrate) {
        ht_hand_calibrate_t m = {.utime = ht_now_us(), .sender = "ht-hand --calibrate", .flex_s = flex_s, .pose_s = pose_s};
        int rc = ht_hand_calibrate_t_publish(lcm, HT_CHANNEL_HAND_CALIBRATE, &m) == 0 ? 0 : 1;
        if (rc == 0)
            HT_INFO("sent %s: flex every joint for %g s now, then hold the flat pose for %g s", HT_CHANNEL_HAND_CALIBRATE,
                    flex_s, pose_s);
        lcm_destroy(lcm);
        return rc;
    }
    static struct ht_session_cfg cfg;
    static char msg[16384];
    ht_session_cfg_default(&cfg);
    int nerr = ht_session_cfg_load(&cfg, cfg_path, msg, sizeof msg);
    if (nerr || cfg.n_segments == 0) {
        HT_ERROR("%s", nerr ? msg : "no [segment NAME] section: no hand model to run");
        if (lcm)
            lcm_destroy(lcm);
        return 2;
    }
    static struct ht_hand_node_cfg nc;
    ht_hand_node_cfg_default(&nc);
    nc.n_segments = ht_session_cfg_segments(&cfg, nc.defs);
    snprintf(nc.model, sizeof nc.model, "%s", cfg.hand_model);
    ht_hand_heading_parse(cfg.hand_heading, &nc.hand.heading);
    nc.step_s = step_s;
    if (log_in) {
        struct ht_evlog *in = ht_evlog_open(log_in, "r");
        if (!in) {
            HT_ERROR("%s: %s", log_in, strerror(errno));
            return 2;
        }
        struct offline o = {.out = ht_evlog_open(log_out, "w")};
        if (!o.out) {
            HT_ERROR("%s: %s", log_out, strerror(errno));
            ht_evlog_close(in);
            return 2;
        }
        struct ht_hand_node *node = ht_hand_node_create(&nc, publish_log, &o, msg, (int)sizeof msg);
        if (!node) {
            HT_ERROR("%s", msg);
            ht_evlog_close(in);
            ht_evlog_close(o.out);
            return 2;
        }
        struct ht_evlog_event ev;
        int r;
        while ((r = ht_evlog_read(in, &ev)) == 1) {
            o.ts = ev.timestamp;
            ht_hand_node_feed(node, ev.channel, ev.data, ev.datalen);
        }
        if (r < 0 || in->truncated)
            HT_WARN("%s: %s", log_in, r < 0 ? "read error" : "ends inside a record (a cut log): stopped there");
        print_stats(node, NULL, 0);
        HT_INFO("offline: %lld events written to %s (%lld not written)", (long long)o.n_out, log_out,
                (long long)o.n_fail);
        ht_hand_node_destroy(node);
        ht_evlog_close(in);
        int rc = ht_evlog_close(o.out) == 0 && o.n_fail == 0 ? 0 : 1;
        return r < 0 ? 1 : rc;
    }
    struct ht_hand_node *node = ht_hand_node_create(&nc, publish, lcm, msg, (int)sizeof msg);
    if (!node) {
        HT_ERROR("%s", msg);
        lcm_destroy(lcm);
        return 2;
    }
    struct ht_udpm_rx *rx = NULL;
    if (batched) {
        /* kernel drops counted (SO_RXQ_OVFL); the socket buffer as ht-filter's unless the URL says */
        const struct ht_udpm_rx_opts ro = {.default_recv_buf = HT_UDPM_PROCESS_RECV_BUF, .count_drops = 1};
        if (ht_udpm_loop_open(&rx, ht_lcm_url(url), "IMU_.*|" HT_CHANNEL_HAND_CALIBRATE, &ro, on_datagram, node,
                              "samples") != HT_UDPM_OK) {
            ht_hand_node_destroy(node);
            lcm_destroy(lcm);
            return 1;
        }
    } else if (!lcm_subscribe(lcm, "IMU_.*", on_msg, node) ||
               !lcm_subscribe(lcm, HT_CHANNEL_HAND_CALIBRATE, on_msg, node)) {
        HT_ERROR("cannot subscribe");
        ht_hand_node_destroy(node);
        lcm_destroy(lcm);
        return 1;
    }
    ht_install_stop_handler();
    const int64_t t_start = ht_mono_us();
    HT_INFO("model %s: %d segments, heading %s, step %g s, %s I/O; waiting for %s (ht-hand --calibrate)", nc.model,
            nc.n_segments, cfg.hand_heading, step_s, batched ? "batched" : "liblcm", HT_CHANNEL_HAND_CALIBRATE);
    ht_ready_file(ready);
    int rc;
    if (batched) {
        const struct ht_udpm_loop_cfg lc = {.batch_above_hz = io.batch_above_hz, .batch_us = (long)io.batch_us};
        rc = ht_udpm_loop_run(rx, &lc) == 0 ? 0 : 1;
    } else {
        rc = ht_lcm_loop_run(lcm, NULL, NULL) == 0 ? 0 : 1;
    }
    print_stats(node, rx, 1);
    ht_udpm_rx_close(rx);
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) == 0) {
        double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec + (double)ru.ru_stime.tv_sec +
                     1e-6 * (double)ru.ru_stime.tv_usec;
        double wall = (double)(ht_mono_us() - t_start) * 1e-6;
        HT_INFO("cpu %.2f s over %.1f s: %.2f %% of one core", cpu, wall, wall > 0 ? 100 * cpu / wall : 0);
    }
    ht_hand_node_destroy(node);
    lcm_destroy(lcm);
    return rc;
}
