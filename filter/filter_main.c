/* ht-filter: the orientation filter process (IMU_* in, ORIENT_* out). */
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "filter_node.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"
#include "ht_udpm.h"
#include "ht_udpm_loop.h"


static void usage(FILE *f)
{
    fprintf(f,
            "usage: ht-filter [options]\n"
            "Runs one filter per sensor and mode on IMU_<SENSOR>; publishes ORIENT_<SENSOR>,\n"
            "FILTER_DIAG_<SENSOR> (first mode) and ORIENT_<SENSOR>_<MODE> (the others), and HAND_POSE.\n"
            "  -m, --modes LIST      comma-separated: gmv, gmv-d, gmvdmk, gyro, robust, all (default robust)\n"
            "  -s, --sensors LIST    only these sensors (default: every IMU_* channel seen)\n"
            "      --sensor NAMES    configured sensors (comma-separated, repeatable; ht-launch passes its\n"
            "                        own): each always has one of the %d slots, whatever other names\n"
            "                        arrive, and never expires\n"
            "      --expire-s S      a sensor not configured that sends no sample for S seconds loses\n"
            "                        its slot; back, it starts a fresh filter (default %g; 0 = never)\n"
            "      --hand NAME       hand sensor for HAND_POSE (default HAND)\n"
            "      --index NAME      index sensor for HAND_POSE (default INDEX)\n"
            "      --diag-every N    FILTER_DIAG every N samples, 0 = never (default 10)\n"
            "      --lcm-url URL     (default $LCM_DEFAULT_URL or " HT_LCM_DEFAULT_URL ")\n"
            "      --out-url URL     publish estimates on another URL (default: --lcm-url); a separate port\n"
            "                        spares the filter from receiving its own output\n"
            HT_UDPM_LOOP_USAGE
            "                        (batched also sends the estimates in batches: sendmmsg)\n"
            "      --ready-file PATH create PATH once subscribed (ht-launch waits for it before starting\n"
            "                        the drivers)\n"
            "Sensor names longer than %d characters are refused (counted, warned once).\n"
            "  -v, -q, -h\n",
            HT_NODE_MAX_SENSORS, HT_NODE_EXPIRE_S_DEFAULT, HT_NODE_MAX_NAME);
}

/* At -v, every 10 s: the node's counters (and the input rate when known, >= 0). */
static void debug_progress(const struct ht_filter_node *node, int64_t *last_us, int64_t now_us, double rate_hz)
{
    if (now_us - *last_us <= 10000000)
        return;
    struct ht_filter_node_stats s;
    ht_filter_node_get_stats(node, &s);
    char rate[48] = "";
    if (rate_hz >= 0)
        snprintf(rate, sizeof rate, ", %.0f samples/s", rate_hz);
    HT_DEBUG("%d sensors, %lld samples in, %lld rejected, %lld seq gaps%s", s.n_sensors, (long long)s.n_in,
             (long long)s.n_rejected, (long long)s.n_seq_gaps, rate);
    *last_us = now_us;
}

struct batched_ctx {
    struct ht_filter_node *node;
    struct ht_udpm_tx *tx;
    int64_t last_dbg;
};

static void flush_estimates(void *user) { ht_udpm_tx_flush(((struct batched_ctx *)user)->tx); }

static void batched_tick(void *user, int64_t now_us, double rate_hz)
{
    struct batched_ctx *b = user;
    debug_progress(b->node, &b->last_dbg, now_us, rate_hz);
}

/* The batched loop (common/ht_udpm_loop): the estimates of each batch flushed after it. */
static int run_batched(struct ht_filter_node *node, struct ht_udpm_rx *rx, struct ht_udpm_tx *tx,
                       const struct ht_udpm_loop_opts *io)
{
    struct batched_ctx b = {.node = node, .tx = tx, .last_dbg = ht_mono_us()};
    const struct ht_udpm_loop_cfg c = {.batch_above_hz = io->batch_above_hz, .batch_us = (long)io->batch_us,
                                       .after_drain = flush_estimates, .tick = batched_tick, .user = &b};
    return ht_udpm_loop_run(rx, &c);
}

static void on_datagram(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    (void)recv_utime;
    ht_filter_node_feed(user, channel, data, len);
}

static void lcm_tick(void *user, int64_t now_us)
{
    static int64_t last;
    if (!last)
        last = now_us;
    debug_progress(user, &last, now_us, -1.0);
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    struct ht_filter_node_cfg cfg;
    ht_filter_node_cfg_default(&cfg);
    const char *url = NULL, *out_url = NULL, *ready = NULL;
    struct ht_udpm_loop_opts io;
    ht_udpm_loop_opts_default(&io);
    static const struct option opts[] = {{"modes", required_argument, 0, 'm'},   {"sensors", required_argument, 0, 's'},
                                         {"hand", required_argument, 0, 'H'},    {"index", required_argument, 0, 'I'},
                                         {"diag-every", required_argument, 0, 'd'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"out-url", required_argument, 0, 'O'},
                                         HT_UDPM_LOOP_LONGOPTS,
                                         {"sensor", required_argument, 0, 'S'},
                                         {"expire-s", required_argument, 0, 'E'},
                                         {"ready-file", required_argument, 0, 'Y'},
                                         {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    int c;
    char msg[256];
    while ((c = getopt_long(argc, argv, "m:s:vqh", opts, NULL)) != -1) {
        switch (c) {
        case 'm':
            if (ht_filter_node_parse_modes(&cfg, optarg, msg, sizeof msg) != 0) {
                HT_ERROR("--modes: %s", msg);
                return 2;
            }
            break;
        case 's': {
            static char names[1024];
            if (strlen(optarg) >= sizeof names) {
                HT_ERROR("--sensors: the list is longer than %zu characters", sizeof names - 1);
                return 2;
            }
            snprintf(names, sizeof names, "%s", optarg);
            cfg.sensors = optarg;
            for (char *save = NULL, *t = strtok_r(names, ",", &save); t; t = strtok_r(NULL, ",", &save))
                if (ht_filter_node_reserve(&cfg, t, msg, sizeof msg) != 0) {
                    HT_ERROR("--sensors: %s", msg);
                    return 2;
                }
            break;
        }
        case 'S': {
            static char names[HT_NODE_MAX_SENSORS][1024];
            static int n_opts;
            if (n_opts == HT_NODE_MAX_SENSORS || strlen(optarg) >= sizeof names[0]) {
                HT_ERROR("--sensor: too many names");
                return 2;
            }
            char *buf = names[n_opts++];
            snprintf(buf, sizeof names[0], "%s", optarg);
            if (!buf[0] && ht_filter_node_reserve(&cfg, buf, msg, sizeof msg) != 0) { /* says: empty */
                HT_ERROR("--sensor: %s", msg);
                return 2;
            }
            for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
                if (ht_filter_node_reserve(&cfg, t, msg, sizeof msg) != 0) {
                    HT_ERROR("--sensor: %s", msg);
                    return 2;
                }
            break;
        }
        case 'E':
            if (ht_parse_double(optarg, 0.0, 1e6, &cfg.expire_s) != 0) {
                HT_ERROR("--expire-s: '%s' is not a time in 0..1e6 s", optarg);
                return 2;
            }
            break;
        case 'H': cfg.hand = optarg; break;
        case 'I': cfg.index = optarg; break;
        case 'd': {
            char *end;
            long v = strtol(optarg, &end, 10);
            if (*end || end == optarg || v < 0 || v > 1000000) {
                HT_ERROR("--diag-every: '%s' is not a count >= 0", optarg);
                return 2;
            }
            cfg.diag_every = (int)v;
            break;
        }
        case 'U': url = optarg; break;
        case 'O': out_url = optarg; break;
        case 'Y': ready = optarg; break;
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
    if (ht_no_extra_args(argc, argv, optind) || ht_lcm_url_usage(url, "--lcm-url") ||
        (out_url && ht_lcm_url_usage(out_url, "--out-url")))
        return 2;
    const char *in_u = ht_lcm_url(url), *out_u = out_url ? out_url : in_u;
    const int batched = ht_udpm_loop_batched(&io, in_u, out_url);
    if (batched < 0)
        return 2;
    lcm_t *lcm_out = ht_lcm_create(out_u); /* publishing; in batched mode only what tx cannot send */
    if (!lcm_out)
        return 1;
    lcm_t *lcm_in = NULL;
    struct ht_udpm_rx *rx = NULL;
    struct ht_udpm_tx *tx = NULL;
    struct ht_filter_node *node = NULL;
    int rc = 1;
    if (batched) {
        ht_udpm_err e = ht_udpm_tx_open(&tx, out_u, msg, sizeof msg);
        if (e != HT_UDPM_OK) {
            HT_ERROR("estimates on %s: %s", out_u, msg);
            goto out;
        }
        if (!(node = ht_filter_node_create(&cfg, lcm_out, tx)))
            goto out;
        /* capped by net.core.rmem_max; a URL's recv_buf_size wins */
        const struct ht_udpm_rx_opts ro = {.default_recv_buf = HT_UDPM_PROCESS_RECV_BUF};
        if (ht_udpm_loop_open(&rx, in_u, HT_FILTER_NODE_CHANNELS, &ro, on_datagram, node, "samples") != HT_UDPM_OK)
            goto out;
    } else {
        if (!(lcm_in = out_url ? ht_lcm_create(in_u) : lcm_out))
            goto out;
        if (!(node = ht_filter_node_create(&cfg, lcm_out, NULL)) || ht_filter_node_subscribe(node, lcm_in) != 0) {
            HT_ERROR("cannot subscribe to %s", HT_FILTER_NODE_CHANNELS);
            goto out;
        }
    }
    ht_install_stop_handler();
    char modes[128] = "";
    for (int k = 0; k < cfg.n_modes; k++)
        snprintf(modes + strlen(modes), sizeof modes - strlen(modes), "%s%s", k ? "," : "",
                 ht_filter_mode_name(cfg.modes[k]));
    HT_INFO("modes %s (primary %s), LCM %s%s%s, %s I/O", modes, ht_filter_mode_name(cfg.modes[0]), in_u,
            out_url ? ", estimates on " : "", out_url ? out_url : "", batched ? "batched" : "liblcm");
    ht_ready_file(ready);
    rc = batched ? run_batched(node, rx, tx, &io) : ht_lcm_loop_run(lcm_in, lcm_tick, node);
    struct ht_filter_node_stats s;
    ht_filter_node_get_stats(node, &s);
    HT_INFO("stopping: %d sensors, %lld samples in, %lld rejected, %lld undecodable, %lld seq gaps, "
            "%lld estimates out, %lld publish errors; %lld ignored (%lld for a full sensor table), "
            "%lld with a refused name, %lld slots expired",
            s.n_sensors, (long long)s.n_in, (long long)s.n_rejected, (long long)s.n_decode_errors,
            (long long)s.n_seq_gaps, (long long)s.n_published, (long long)s.n_publish_errors,
            (long long)s.n_ignored, (long long)s.n_table_full, (long long)s.n_name_refused,
            (long long)s.n_expired);
    if (rx) {
        char rxs[512];
        struct ht_udpm_tx_stats t;
        ht_udpm_rx_summary(rx, rxs, sizeof rxs);
        ht_udpm_tx_stats(tx, &t);
        HT_INFO("batched I/O: %s; %lld sent in %lld writes (%lld segmented sends%s), %lld refused", rxs,
                (long long)t.sent, (long long)t.writes, (long long)t.gso_writes,
                t.gso_refused ? "; the kernel refused UDP_SEGMENT" : "", (long long)t.failed);
    }
    rc = rc == 0 ? 0 : 1;
out:
    ht_udpm_rx_close(rx);
    ht_filter_node_destroy(node); /* before tx: nothing is queued after this */
    ht_udpm_tx_close(tx);
    if (lcm_in && lcm_in != lcm_out)
        lcm_destroy(lcm_in);
    lcm_destroy(lcm_out);
    return rc;
}
