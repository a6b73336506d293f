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


static void usage(FILE *f)
{
    fprintf(f,
            "usage: ht-filter [options]\n"
            "Runs one filter per sensor and mode on IMU_<SENSOR>; publishes ORIENT_<SENSOR>,\n"
            "FILTER_DIAG_<SENSOR> (first mode) and ORIENT_<SENSOR>_<MODE> (the others), and HAND_POSE.\n"
            "  -m, --modes LIST      comma-separated: gmv, gmv-d, gmvdmk, gyro, robust, all (default robust)\n"
            "  -s, --sensors LIST    only these sensors (default: every IMU_* channel seen)\n"
            "      --hand NAME       hand sensor for HAND_POSE (default HAND)\n"
            "      --index NAME      index sensor for HAND_POSE (default INDEX)\n"
            "      --diag-every N    FILTER_DIAG every N samples, 0 = never (default 10)\n"
            "      --lcm-url URL     (default $LCM_DEFAULT_URL or " HT_LCM_DEFAULT_URL ")\n"
            "      --out-url URL     publish estimates on another URL (default: --lcm-url); a separate port\n"
            "                        spares the filter from receiving its own output\n"
            "  -v, -q, -h\n");
}

int main(int argc, char **argv)
{
    ht_log_init(argv[0]);
    struct ht_filter_node_cfg cfg;
    ht_filter_node_cfg_default(&cfg);
    const char *url = NULL, *out_url = NULL;
    static const struct option opts[] = {{"modes", required_argument, 0, 'm'},   {"sensors", required_argument, 0, 's'},
                                         {"hand", required_argument, 0, 'H'},    {"index", required_argument, 0, 'I'},
                                         {"diag-every", required_argument, 0, 'd'}, {"lcm-url", required_argument, 0, 'U'},
                                         {"out-url", required_argument, 0, 'O'},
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
        case 's': cfg.sensors = optarg; break;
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
    lcm_t *lcm = ht_lcm_create(url);
    if (!lcm)
        return 1;
    lcm_t *lcm_out = lcm;
    if (out_url && !(lcm_out = ht_lcm_create(out_url))) {
        lcm_destroy(lcm);
        return 1;
    }
    struct ht_filter_node *node = ht_filter_node_create(&cfg, lcm, lcm_out);
    if (!node) {
        HT_ERROR("cannot subscribe to IMU_*");
        lcm_destroy(lcm);
        return 1;
    }
    ht_install_stop_handler();
    char modes[128] = "";
    for (int k = 0; k < cfg.n_modes; k++)
        snprintf(modes + strlen(modes), sizeof modes - strlen(modes), "%s%s", k ? "," : "",
                 ht_filter_mode_name(cfg.modes[k]));
    HT_INFO("modes %s (primary %s), LCM %s%s%s", modes, ht_filter_mode_name(cfg.modes[0]), ht_lcm_url(url),
            out_url ? ", estimates on " : "", out_url ? out_url : "");
    int64_t last = ht_mono_us();
    while (!ht_stop_requested) {
        if (lcm_handle_timeout(lcm, 200) < 0 && !ht_stop_requested && errno != EINTR) {
            HT_ERROR("LCM receive failed");
            break;
        }
        if (ht_mono_us() - last > 10000000) {
            struct ht_filter_node_stats s;
            ht_filter_node_get_stats(node, &s);
            HT_DEBUG("%d sensors, %lld samples in, %lld rejected, %lld seq gaps", s.n_sensors, (long long)s.n_in,
                     (long long)s.n_rejected, (long long)s.n_seq_gaps);
            last = ht_mono_us();
        }
    }
    struct ht_filter_node_stats s;
    ht_filter_node_get_stats(node, &s);
    HT_INFO("stopping: %d sensors, %lld samples in, %lld rejected, %lld seq gaps, %lld estimates out", s.n_sensors,
            (long long)s.n_in, (long long)s.n_rejected, (long long)s.n_seq_gaps, (long long)s.n_published);
    ht_filter_node_destroy(node);
    if (lcm_out != lcm)
        lcm_destroy(lcm_out);
    lcm_destroy(lcm);
    return 0;
}
