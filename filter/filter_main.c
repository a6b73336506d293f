/* ht-filter: the orientation filter process (IMU_* in, ORIENT_* out). */
#include <errno.h>
#include <getopt.h>
#include <poll.h>
#include <time.h>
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
            "      --io MODE         batched: read and send LCM udpm datagrams in batches (recvmmsg,\n"
            "                        sendmmsg; default for udpm:// URLs); lcm: liblcm's own receive\n"
            "                        thread and publish (default for other URLs)\n"
            "      --batch-above-hz HZ  above this total input rate, read the socket every --batch-us\n"
            "                        instead of at every datagram (default 4000; 0 = never)\n"
            "      --batch-us US     that read period, microseconds (default 1000): fewer wake-ups,\n"
            "                        at most that much more latency\n"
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

/* The batched loop: poll, drain every queued datagram, flush the estimates.
 * Above batch_above_hz it sleeps batch_us between reads (one wake-up per
 * period instead of one per sample). Returns 0, or -1 on a socket error. */
static int run_batched(struct ht_filter_node *node, struct ht_udpm_rx *rx, struct ht_udpm_tx *tx,
                       double batch_above_hz, long batch_us)
{
    struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
    int64_t win_start = ht_mono_us(), win_n = 0, last_dbg = win_start;
    double rate_hz = 0.0;
    int batching = 0;
    int64_t lost_seen = 0;
    struct ht_ratelimit rl = {0};
    while (!ht_stop_requested) {
        int r = poll(&p, 1, 200);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            HT_ERROR("poll: %s", strerror(errno));
            return -1;
        }
        if (r > 0) {
            int k = ht_udpm_rx_drain(rx);
            ht_udpm_tx_flush(tx);
            if (k < 0) {
                HT_ERROR("receive failed: %s", strerror(errno));
                return -1;
            }
            win_n += k;
        }
        int64_t now = ht_mono_us();
        struct ht_udpm_rx_stats rs;
        ht_udpm_rx_stats(rx, &rs);
        if (rs.fragments + rs.truncated + rs.bad > lost_seen) {
            lost_seen = rs.fragments + rs.truncated + rs.bad;
            if (ht_ratelimit_ok(&rl, now, 1000000))
                HT_WARN("datagrams this receiver cannot use: %lld fragmented, %lld over 4 KiB, %lld not LCM "
                        "(samples that large need --io lcm)",
                        (long long)rs.fragments, (long long)rs.truncated, (long long)rs.bad);
        }
        if (now - win_start >= 100000) {
            rate_hz = (double)win_n * 1e6 / (double)(now - win_start);
            win_n = 0;
            win_start = now;
            int b = batch_above_hz > 0 && rate_hz > batch_above_hz;
            if (b != batching)
                HT_INFO("input %.0f samples/s: %s", rate_hz,
                        b ? "reading in batches" : "reading every datagram as it arrives");
            batching = b;
        }
        if (batching && r > 0) {
            struct timespec ts = {0, batch_us * 1000L};
            nanosleep(&ts, NULL);
        }
        debug_progress(node, &last_dbg, now, rate_hz);
    }
    /* what arrived before the stop request is still processed (the last batch period) */
    if (ht_udpm_rx_drain(rx) < 0)
        HT_WARN("final read failed: %s", strerror(errno));
    ht_udpm_tx_flush(tx);
    return 0;
}

static void on_datagram(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    (void)recv_utime;
    ht_filter_node_feed(user, channel, data, len);
}

/* liblcm's loop: its receive thread, one message per lcm_handle. */
static int run_lcm(struct ht_filter_node *node, lcm_t *lcm)
{
    int64_t last = ht_mono_us();
    while (!ht_stop_requested) {
        if (lcm_handle_timeout(lcm, 200) < 0 && !ht_stop_requested && errno != EINTR) {
            HT_ERROR("LCM receive failed");
            return -1;
        }
        debug_progress(node, &last, ht_mono_us(), -1.0);
    }
    return 0;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    struct ht_filter_node_cfg cfg;
    ht_filter_node_cfg_default(&cfg);
    const char *url = NULL, *out_url = NULL, *io = NULL;
    double batch_above_hz = 4000.0, batch_us_d = 1000.0;
    static const struct option opts[] = {{"modes", required_argument, 0, 'm'},   {"sensors", required_argument, 0, 's'},
                                         {"hand", required_argument, 0, 'H'},    {"index", required_argument, 0, 'I'},
                                         {"diag-every", required_argument, 0, 'd'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"out-url", required_argument, 0, 'O'},
                                         {"io", required_argument, 0, 'i'},
                                         {"batch-above-hz", required_argument, 0, 'B'},
                                         {"batch-us", required_argument, 0, 'b'},
                                         {"sensor", required_argument, 0, 'S'},
                                         {"expire-s", required_argument, 0, 'E'},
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
        case 'i':
            if (strcmp(optarg, "batched") != 0 && strcmp(optarg, "lcm") != 0) {
                HT_ERROR("--io: '%s' is not batched or lcm", optarg);
                return 2;
            }
            io = optarg;
            break;
        case 'B':
            if (ht_parse_double(optarg, 0.0, 1e7, &batch_above_hz) != 0) {
                HT_ERROR("--batch-above-hz: '%s' is not a rate in 0..1e7 Hz", optarg);
                return 2;
            }
            break;
        case 'b':
            if (ht_parse_double(optarg, 1.0, 100000.0, &batch_us_d) != 0) {
                HT_ERROR("--batch-us: '%s' is not a period in 1..100000 us", optarg);
                return 2;
            }
            break;
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (ht_no_extra_args(argc, argv, optind) || ht_lcm_url_usage(url, "--lcm-url") ||
        (out_url && ht_lcm_url_usage(out_url, "--out-url")))
        return 2;
    const char *in_u = ht_lcm_url(url), *out_u = out_url ? out_url : in_u;
    const int in_udpm = strncmp(in_u, "udpm://", 7) == 0, out_udpm = strncmp(out_u, "udpm://", 7) == 0;
    const int batched = io ? strcmp(io, "batched") == 0 : in_udpm && out_udpm;
    if (batched && !(in_udpm && out_udpm)) {
        HT_ERROR("--io batched needs udpm:// URLs (have %s%s%s); use --io lcm", in_u, out_url ? " and " : "",
                 out_url ? out_url : "");
        return 2;
    }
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
        e = ht_udpm_rx_open_opts(&rx, in_u, HT_FILTER_NODE_CHANNELS, &ro, on_datagram, node, msg, sizeof msg);
        if (e != HT_UDPM_OK) {
            HT_ERROR("samples from %s: %s", in_u, msg);
            goto out;
        }
        struct ht_udpm_rx_stats rs;
        ht_udpm_rx_stats(rx, &rs);
        if (ht_udpm_buf_short(in_u, rs.recv_buf_bytes, msg, sizeof msg))
            HT_WARN("%s", msg);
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
    rc = batched ? run_batched(node, rx, tx, batch_above_hz, (long)batch_us_d) : run_lcm(node, lcm_in);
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
        struct ht_udpm_rx_stats r;
        struct ht_udpm_tx_stats t;
        ht_udpm_rx_stats(rx, &r);
        ht_udpm_tx_stats(tx, &t);
        HT_INFO("batched I/O: %lld datagrams in %lld reads (%lld on other channels%s, %lld fragments, %lld bad, "
                "%lld truncated, %lld from other hosts dropped); %lld sent in %lld writes (%lld segmented sends%s), %lld refused",
                (long long)r.datagrams, (long long)r.reads, (long long)r.other,
                r.kernel_filter ? ", the rest dropped by the kernel" : "", (long long)r.fragments, (long long)r.bad,
                (long long)r.truncated, (long long)r.foreign, (long long)t.sent, (long long)t.writes, (long long)t.gso_writes,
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
