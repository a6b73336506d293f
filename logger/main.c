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
               "  -v, -q, -h\n");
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
    const char *url = NULL;
    char *config = NULL;
    static const struct option opts[] = {{"dir", required_argument, 0, 'd'},      {"session-id", required_argument, 0, 'S'},
                                         {"channels", required_argument, 0, 'c'}, {"config", required_argument, 0, 'C'},
                                         {"rotate-mb", required_argument, 0, 'R'}, {"rotate-s", required_argument, 0, 'T'},
                                         {"flush-ms", required_argument, 0, 'F'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"help", no_argument, 0, 'h'},           {0, 0, 0, 0}};
    int c;
    double v;
    while ((c = getopt_long(argc, argv, "d:c:vqh", opts, NULL)) != -1) {
        switch (c) {
        case 'd': cfg.dir = optarg; break;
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
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (ht_no_extra_args(argc, argv, optind))
        return 2;
    lcm_t *lcm = ht_lcm_create(url);
    if (!lcm)
        return 1;
    char msg[800];
    struct ht_logger *l = ht_logger_create(&cfg, lcm, msg, sizeof msg);
    if (!l) {
        HT_ERROR("%s", msg);
        lcm_destroy(lcm);
        return 1;
    }
    ht_install_stop_handler();
    int rc = 0;
    int wait_ms = cfg.flush_ms < 50 ? cfg.flush_ms : 50;
    while (!ht_stop_requested) {
        if (lcm_handle_timeout(lcm, wait_ms) < 0 && !ht_stop_requested && errno != EINTR) {
            HT_ERROR("LCM receive failed");
            rc = 1;
            break;
        }
        if (ht_logger_tick(l, ht_mono_us()) != HT_LOGGER_OK) {
            rc = 1;
            break;
        }
    }
    /* drain what is already queued before closing: nothing received is lost */
    while (lcm_handle_timeout(lcm, 0) > 0)
        ;
    struct ht_logger_stats s;
    ht_logger_get_stats(l, &s);
    HT_INFO("stopped: %lld events received, %lld written, %lld write errors, %lld seq gaps, %d file(s), last %s",
            (long long)s.n_received, (long long)s.n_written, (long long)s.n_write_errors, (long long)s.n_seq_gaps,
            s.file_index + 1, ht_logger_current_file(l));
    ht_logger_destroy(l);
    lcm_destroy(lcm);
    free(config);
    return rc;
}
