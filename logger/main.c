/* ht-logger: records LCM traffic into event logs that lcm-logplayer replays. */
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"
#include "logger.h"
#include "rx_queue.h"


static void usage(FILE *f)
{
    fprintf(f, "usage: ht-logger [options]\n"
               "Records LCM channels into DIR/<session>.lcm (then <session>.001.lcm, ... on rotation).\n"
               "  -d, --dir DIR          directory (created if missing; default .)\n"
               "      --session-id ID    session name (default <UTC time>-<pid>)\n"
               "  -c, --channels REGEX   channels to record (default .*)\n"
               "      --config FILE      configuration text stored in the HT_SESSION metadata\n"
               "      --rotate-mb N      start a new file after N MiB (default never)\n"
               "      --rotate-s S       start a new file after S seconds (default never)\n"
               "      --flush-ms MS      flush period; a SIGKILL loses at most this much (default 100)\n"
               "      --lcm-url URL\n"
               "      --io MODE          batched: a receive thread reads the udpm group every --batch-us\n"
               "                         (recvmmsg, kernel time stamps) into a queue, so the senders are not\n"
               "                         woken per message and disk stalls do not stop the reading;\n"
               "                         REGEX is a POSIX extended one (default for udpm:// URLs);\n"
               "                         lcm: liblcm's subscription (GLib regex; any LCM provider)\n"
               "      --batch-us US      read period of --io batched, microseconds (default 1000)\n"
               "      --queue-mb N       queue of --io batched between reading and writing, MiB (default 64;\n"
               "                         resident once used): how long a disk stall may last\n"
               "      --ready-file PATH  create PATH once subscribed and the file is open (ht-launch waits\n"
               "                         for it before starting the drivers)\n"
               "  -v, -q, -h\n"
               "Never overwrites a file: a logger restarted with the same --session-id continues in the next\n"
               "free rotation index (HT_SESSION.run_first_index says where this run began). Exit status: 0,\n"
               "2 bad option, 1 error, 3 stopped normally but some received events were not logged (disk full,\n"
               "full queue or socket buffer: counted on LOGGER_STATUS and in the final summary).\n");
}

static void on_lcm(const lcm_recv_buf_t *rbuf, const char *chan, void *user)
{
    struct ht_logger **l = user; /* subscribed before the logger (its files) exists; called once it does */
    if (*l)
        ht_logger_record(*l, chan, rbuf->data, rbuf->data_size, rbuf->recv_utime);
}

static void on_queued(const char *chan, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    ht_logger_record(user, chan, data, len, recv_utime);
}

/* Loss before the writer (socket buffer, queue) into the logger's counters, with a warning. */
static void account_losses(struct ht_logger *l, struct ht_rxq *q, int64_t *seen, struct ht_ratelimit *rl, int final)
{
    struct ht_rxq_stats s;
    ht_rxq_stats(q, &s);
    int64_t lost = s.queue_dropped + s.rx.kernel_dropped;
    if (lost > *seen) {
        ht_logger_add_lost(l, lost - *seen);
        *seen = lost;
        if (final || ht_ratelimit_ok(rl, ht_mono_us(), 1000000))
            HT_WARN("lost before writing: %lld messages (queue full: %lld, socket buffer full: %lld; "
                    "raise --queue-mb or recv_buf_size in the URL)",
                    (long long)lost, (long long)s.queue_dropped, (long long)s.rx.kernel_dropped);
    }
    if (final && (s.rx.bad || s.rx.truncated || s.rx.reasm.rejected || s.rx.reasm.abandoned))
        HT_WARN("datagrams not logged: %lld not LCM, %lld truncated, %lld fragments rejected, "
                "%lld fragmented messages incomplete",
                (long long)s.rx.bad, (long long)s.rx.truncated, (long long)s.rx.reasm.rejected,
                (long long)s.rx.reasm.abandoned);
    if (final && s.rx.foreign)
        HT_WARN("%lld datagrams from other hosts dropped (ttl=0: this host's only)", (long long)s.rx.foreign);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    char *buf = calloc(1, 8192);
    if (buf)
        buf[fread(buf, 1, 8191, f)] = 0;
    fclose(f);
    return buf;
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    struct ht_logger_cfg cfg;
    ht_logger_cfg_default(&cfg);
    const char *url = NULL, *io = NULL, *ready = NULL;
    char *config = NULL;
    double batch_us = 1000.0, queue_mb = 64.0;
    static const struct option opts[] = {{"dir", required_argument, 0, 'd'},      {"session-id", required_argument, 0, 'S'},
                                         {"channels", required_argument, 0, 'c'}, {"config", required_argument, 0, 'C'},
                                         {"rotate-mb", required_argument, 0, 'R'}, {"rotate-s", required_argument, 0, 'T'},
                                         {"flush-ms", required_argument, 0, 'F'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"io", required_argument, 0, 'I'},       {"batch-us", required_argument, 0, 'b'},
                                         {"queue-mb", required_argument, 0, 'Q'}, {"help", no_argument, 0, 'h'},
                                         {"ready-file", required_argument, 0, 'Y'}, {0, 0, 0, 0}};
    int c;
    double v;
    while ((c = getopt_long(argc, argv, "d:c:vqh", opts, NULL)) != -1) {
        switch (c) {
        case 'd': cfg.dir = optarg; break;
        case 'Y': ready = optarg; break;
        case 'S': cfg.session_id = optarg; break;
        case 'c': cfg.channels = optarg; break;
        case 'C':
            if (!(config = slurp(optarg))) {
                HT_ERROR("--config: %s: %s", optarg, strerror(errno));
                return 2;
            }
            cfg.config_text = config;
            break;
        case 'R':
            if (ht_parse_double(optarg, 0.001, 1e6, &cfg.rotate_mb)) {
                HT_ERROR("--rotate-mb: '%s' is not a size in MiB", optarg);
                return 2;
            }
            break;
        case 'T':
            if (ht_parse_double(optarg, 0.1, 1e7, &cfg.rotate_s)) {
                HT_ERROR("--rotate-s: '%s' is not a number of seconds", optarg);
                return 2;
            }
            break;
        case 'F':
            if (ht_parse_double(optarg, 1, 60000, &v)) {
                HT_ERROR("--flush-ms: '%s' is not in 1..60000", optarg);
                return 2;
            }
            cfg.flush_ms = (int)v;
            break;
        case 'U': url = optarg; break;
        case 'I':
            if (strcmp(optarg, "batched") != 0 && strcmp(optarg, "lcm") != 0) {
                HT_ERROR("--io: '%s' is not batched or lcm", optarg);
                return 2;
            }
            io = optarg;
            break;
        case 'b':
            if (ht_parse_double(optarg, 1.0, 100000.0, &batch_us)) {
                HT_ERROR("--batch-us: '%s' is not a period in 1..100000 us", optarg);
                return 2;
            }
            break;
        case 'Q':
            if (ht_parse_double(optarg, 1.0, 65536.0, &queue_mb)) {
                HT_ERROR("--queue-mb: '%s' is not a size in 1..65536 MiB", optarg);
                return 2;
            }
            break;
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (ht_no_extra_args(argc, argv, optind) || ht_lcm_url_usage(url, "--lcm-url")) {
        free(config);
        return 2;
    }
    const char *u = ht_lcm_url(url);
    const int udpm = strncmp(u, "udpm://", 7) == 0;
    const int batched = io ? strcmp(io, "batched") == 0 : udpm;
    if (batched && !udpm) {
        HT_ERROR("--io batched needs a udpm:// URL (have %s); use --io lcm", u);
        free(config);
        return 2;
    }
    int rc = 1;
    struct ht_logger *l = NULL;
    struct ht_rxq *q = NULL;
    char msg[800];
    lcm_t *lcm = NULL;
    /* everything is checked before the first file is created */
    if (ht_logger_check_cfg(&cfg, msg, sizeof msg) != 0) {
        HT_ERROR("%s", msg);
        rc = 2;
        goto out;
    }
    lcm = ht_lcm_create(url); /* LOGGER_STATUS; with --io lcm also the subscription */
    if (!lcm)
        goto out;
    if (batched) {
        const struct ht_rxq_cfg qc = {.url = u, .channels = cfg.channels,
                                      .queue_bytes = (size_t)(queue_mb * 1048576.0), .batch_us = (long)batch_us};
        ht_udpm_err e = ht_rxq_start(&q, &qc, msg, sizeof msg);
        if (e != HT_UDPM_OK) {
            HT_ERROR("%s: %s", ht_udpm_strerror(e), msg);
            rc = e == HT_UDPM_ERR_ARG ? 2 : 1;
            goto out;
        }
        struct ht_rxq_stats rs;
        ht_rxq_stats(q, &rs);
        if (ht_udpm_buf_short(u, rs.rx.recv_buf_bytes, msg, sizeof msg))
            HT_WARN("%s", msg);
    } else {
        lcm_subscription_t *sub = lcm_subscribe(lcm, cfg.channels, on_lcm, &l);
        if (!sub) {
            HT_ERROR("cannot subscribe to '%s'", cfg.channels);
            rc = 2;
            goto out;
        }
        lcm_subscription_set_queue_capacity(sub, 1000000);
    }
    if (!(l = ht_logger_create(&cfg, lcm, msg, sizeof msg))) {
        HT_ERROR("%s", msg);
        goto out;
    }
    HT_DEBUG("reading %s with %s", u, batched ? "batched reads" : "liblcm");
    ht_install_stop_handler();
    ht_ready_file(ready);
    rc = 0;
    int wait_ms = cfg.flush_ms < 50 ? cfg.flush_ms : 50;
    int64_t lost_seen = 0;
    struct ht_ratelimit rl = {0};
    while (!ht_stop_requested) {
        if (q) {
            ht_rxq_pop(q, on_queued, l, wait_ms);
            account_losses(l, q, &lost_seen, &rl, 0);
            if (ht_rxq_failed(q)) {
                rc = 1;
                break;
            }
        } else if (lcm_handle_timeout(lcm, wait_ms) < 0 && !ht_stop_requested && errno != EINTR) {
            HT_ERROR("LCM receive failed");
            rc = 1;
            break;
        }
        if (ht_logger_tick(l, ht_mono_us()) != HT_LOGGER_OK) {
            rc = 1;
            break;
        }
    }
    /* write what is already received before closing: nothing received is lost */
    if (q) {
        ht_rxq_stop(q); /* it reads what the socket holds, then ends */
        while (!ht_rxq_finished(q))
            ht_rxq_pop(q, on_queued, l, 50);
        ht_rxq_pop(q, on_queued, l, 0);
        account_losses(l, q, &lost_seen, &rl, 1);
    } else {
        while (lcm_handle_timeout(lcm, 0) > 0)
            ;
    }
    ht_logger_finish(l);
    struct ht_logger_stats s;
    ht_logger_get_stats(l, &s);
    HT_INFO("stopped: %lld events received, %lld written, %lld write errors, %lld lost before writing, "
            "%lld seq gaps, %lld undecodable (logged), %d file(s) from index %d, last %s",
            (long long)s.n_received, (long long)s.n_written, (long long)s.n_write_errors,
            (long long)s.n_lost_before_writing, (long long)s.n_seq_gaps, (long long)s.n_undecodable, s.file_index - s.first_index + 1,
            s.first_index, ht_logger_current_file(l));
    if (rc == 0 && s.n_written < s.n_received) {
        HT_ERROR("%lld of %lld events received were not logged (%lld could not be written, %lld lost before "
                 "writing): exit status 3",
                 (long long)(s.n_received - s.n_written), (long long)s.n_received, (long long)s.n_write_errors,
                 (long long)s.n_lost_before_writing);
        rc = 3;
    }
out:
    ht_logger_destroy(l);
    ht_rxq_free(q);
    if (lcm)
        lcm_destroy(lcm);
    free(config);
    return rc;
}
