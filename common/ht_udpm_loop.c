/* ht_udpm_loop: the batched receive loop of ht-filter and ht-hand (see ht_udpm_loop.h). */
#include "ht_udpm_loop.h"

#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"

void ht_udpm_loop_opts_default(struct ht_udpm_loop_opts *o)
{
    o->io = NULL;
    o->batch_above_hz = 4000.0;
    o->batch_us = 1000.0;
}

int ht_udpm_loop_opts_parse(struct ht_udpm_loop_opts *o, int c, const char *arg)
{
    switch (c) {
    case 'i':
        if (strcmp(arg, "batched") != 0 && strcmp(arg, "lcm") != 0) {
            HT_ERROR("--io: '%s' is not batched or lcm", arg);
            return -1;
        }
        o->io = arg;
        return 1;
    case 'B':
        if (ht_parse_double(arg, 0.0, 1e7, &o->batch_above_hz) != 0) {
            HT_ERROR("--batch-above-hz: '%s' is not a rate in 0..1e7 Hz", arg);
            return -1;
        }
        return 1;
    case 'b':
        if (ht_parse_double(arg, 1.0, 100000.0, &o->batch_us) != 0) {
            HT_ERROR("--batch-us: '%s' is not a period in 1..100000 us", arg);
            return -1;
        }
        return 1;
    default: return 0;
    }
}

int ht_udpm_loop_batched(const struct ht_udpm_loop_opts *o, const char *in_url, const char *out_url)
{
    const char *out = out_url ? out_url : in_url;
    const int in_udpm = strncmp(in_url, "udpm://", 7) == 0, out_udpm = strncmp(out, "udpm://", 7) == 0;
    const int batched = o->io ? strcmp(o->io, "batched") == 0 : in_udpm && out_udpm;
    if (batched && !(in_udpm && out_udpm)) {
        HT_ERROR("--io batched needs udpm:// URLs (have %s%s%s); use --io lcm", in_url, out_url ? " and " : "",
                 out_url ? out_url : "");
        return -1;
    }
    return batched;
}

/* Warns (once a second at most) when the receiver's loss counters grew since *seen. */
static void say_losses(const struct ht_udpm_rx *rx, int64_t *seen, struct ht_ratelimit *rl, int64_t now)
{
    struct ht_udpm_rx_stats rs;
    ht_udpm_rx_stats(rx, &rs);
    const int64_t lost = rs.fragments + rs.truncated + rs.bad + rs.kernel_dropped;
    if (lost <= *seen || !ht_ratelimit_ok(rl, now, 1000000))
        return; /* said, or said less than a second ago (then said later, or by the final call) */
    *seen = lost;
    HT_WARN("datagrams lost: %lld dropped by the kernel (socket buffer full)%s; cannot use %lld fragmented, "
            "%lld over the receive slot, %lld not LCM (messages that large need --io lcm)",
            (long long)rs.kernel_dropped, rs.drops_counted ? "" : " (not counted)", (long long)rs.fragments,
            (long long)rs.truncated, (long long)rs.bad);
}

int ht_udpm_loop_run(struct ht_udpm_rx *rx, const struct ht_udpm_loop_cfg *c)
{
    struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
    int64_t win_start = ht_mono_us(), win_n = 0, lost_seen = 0;
    double rate_hz = 0.0;
    int batching = 0;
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
            if (c->after_drain)
                c->after_drain(c->user);
            if (k < 0) {
                HT_ERROR("receive failed: %s", strerror(errno));
                return -1;
            }
            win_n += k;
        }
        int64_t now = ht_mono_us();
        say_losses(rx, &lost_seen, &rl, now);
        if (now - win_start >= 100000) {
            rate_hz = (double)win_n * 1e6 / (double)(now - win_start);
            win_n = 0;
            win_start = now;
            int b = c->batch_above_hz > 0 && rate_hz > c->batch_above_hz;
            if (b != batching)
                HT_INFO("input %.0f samples/s: %s", rate_hz,
                        b ? "reading in batches" : "reading every datagram as it arrives");
            batching = b;
        }
        if (batching && r > 0) {
            struct timespec ts = {0, c->batch_us * 1000L};
            nanosleep(&ts, NULL);
        }
        if (c->tick)
            c->tick(c->user, now, rate_hz);
    }
    /* what arrived before the stop request is still processed (the last batch period) */
    if (ht_udpm_rx_drain(rx) < 0)
        HT_WARN("final read failed: %s", strerror(errno));
    if (c->after_drain)
        c->after_drain(c->user);
    /* a backlog beyond that (a process that fell behind) is not processed, but counted and said */
    const int64_t left = ht_udpm_rx_discard(rx);
    if (left > 0)
        HT_WARN("stopping: %lld datagrams still queued were not processed", (long long)left);
    say_losses(rx, &lost_seen, &(struct ht_ratelimit){0}, ht_mono_us());
    return 0;
}

ht_udpm_err ht_udpm_loop_open(struct ht_udpm_rx **rx, const char *url, const char *channel_regex,
                              const struct ht_udpm_rx_opts *opts, ht_udpm_handler handler, void *user,
                              const char *what)
{
    char msg[256];
    ht_udpm_err e = ht_udpm_rx_open_opts(rx, url, channel_regex, opts, handler, user, msg, sizeof msg);
    if (e != HT_UDPM_OK) {
        HT_ERROR("%s from %s: %s", what, url, msg);
        return e;
    }
    struct ht_udpm_rx_stats rs;
    ht_udpm_rx_stats(*rx, &rs);
    if (ht_udpm_buf_short(url, rs.recv_buf_bytes, msg, sizeof msg))
        HT_WARN("%s", msg);
    return HT_UDPM_OK;
}

int ht_lcm_loop_run(lcm_t *lcm, void (*tick)(void *user, int64_t now_us), void *user)
{
    while (!ht_stop_requested) {
        if (lcm_handle_timeout(lcm, 200) < 0 && !ht_stop_requested && errno != EINTR) {
            HT_ERROR("LCM receive failed");
            return -1;
        }
        if (tick)
            tick(user, ht_mono_us());
    }
    return 0;
}

void ht_udpm_rx_summary(const struct ht_udpm_rx *rx, char *out, size_t outlen)
{
    struct ht_udpm_rx_stats r;
    ht_udpm_rx_stats(rx, &r);
    char drops[64] = "kernel drops not counted";
    if (r.drops_counted)
        snprintf(drops, sizeof drops, "%lld dropped by the kernel", (long long)r.kernel_dropped);
    snprintf(out, outlen,
             "%lld datagrams in %lld reads (%lld on other channels%s, %lld fragments, %lld bad, %lld truncated, "
             "%lld from other hosts dropped), %s, %lld left unprocessed at the stop",
             (long long)r.datagrams, (long long)r.reads, (long long)r.other,
             r.kernel_filter ? ", the rest dropped by the kernel" : "", (long long)r.fragments, (long long)r.bad,
             (long long)r.truncated, (long long)r.foreign, drops, (long long)r.discarded);
}
