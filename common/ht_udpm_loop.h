/* ht_udpm_loop: the batched receive loop and its options, shared by the processes that read every
 * sample of the group (ht-filter, ht-hand): poll the ht_udpm receiver, drain every queued datagram,
 * and above an input rate sleep a batch period between reads (one wake-up per period instead of one
 * per sample). The options --io, --batch-above-hz and --batch-us are parsed here so that every such
 * process spells them alike.
 *
 * Losses are said, rate-limited to one warning a second: datagrams the receiver cannot use
 * (fragmented, over its slot, not LCM) and, when the receiver counts them (opts.count_drops or
 * opts.timestamps), the datagrams the kernel dropped for a full socket buffer. */
#ifndef HT_UDPM_LOOP_H
#define HT_UDPM_LOOP_H

#include <getopt.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "ht_udpm.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The long options, for a getopt_long table (their codes: 'i', 'B', 'b'). */
#define HT_UDPM_LOOP_LONGOPTS                                                                                        \
    {"io", required_argument, 0, 'i'}, {"batch-above-hz", required_argument, 0, 'B'},                               \
        {"batch-us", required_argument, 0, 'b'}
/* Their usage lines (the defaults below). */
#define HT_UDPM_LOOP_USAGE                                                                                           \
    "      --io MODE         batched: read the LCM udpm datagrams in batches (recvmmsg; default for\n"                 \
    "                        udpm:// URLs); lcm: liblcm's own receive thread (default for other URLs)\n"           \
    "      --batch-above-hz HZ  above this total input rate, read the socket every --batch-us\n"                    \
    "                        instead of at every datagram (default 4000; 0 = never)\n"                              \
    "      --batch-us US     that read period, microseconds (default 1000): fewer wake-ups,\n"                      \
    "                        at most that much more latency\n"

struct ht_udpm_loop_opts {
    const char *io;        /* "batched", "lcm" or NULL (by the URL) */
    double batch_above_hz; /* default 4000 */
    double batch_us;       /* default 1000 */
};
void ht_udpm_loop_opts_default(struct ht_udpm_loop_opts *o);
/* For getopt's c and optarg: 1 if c is one of the options above (parsed into o), -1 if its value is
 * bad (said, an exit status 2 for the caller), 0 if c is not one of them. */
int ht_udpm_loop_opts_parse(struct ht_udpm_loop_opts *o, int c, const char *arg);
/* 1 for the batched loop, 0 for liblcm's, for these URLs (out_url may be NULL: the process publishes
 * on in_url); -1 (said) if --io batched was asked for a URL that is not udpm://. */
int ht_udpm_loop_batched(const struct ht_udpm_loop_opts *o, const char *in_url, const char *out_url);

struct ht_udpm_loop_cfg {
    double batch_above_hz;
    long batch_us;
    void (*after_drain)(void *user);                         /* after every drain (e.g. flush); or NULL */
    void (*tick)(void *user, int64_t now_us, double rate_hz); /* every turn of the loop (progress); or NULL */
    void *user;
};
/* Runs until ht_stop_requested (ht_proc.h); what arrived before the stop is still read (one more
 * drain), a backlog beyond that discarded and counted (stats.discarded, said). Returns 0, or -1 on a
 * socket error (said). */
int ht_udpm_loop_run(struct ht_udpm_rx *rx, const struct ht_udpm_loop_cfg *c);

/* Opens a process's receiver (ht_udpm_rx_open_opts) and says what went wrong: an error is logged as
 * "WHAT from URL: why"; a socket buffer smaller than the URL asked for is warned about. */
ht_udpm_err ht_udpm_loop_open(struct ht_udpm_rx **rx, const char *url, const char *channel_regex,
                              const struct ht_udpm_rx_opts *opts, ht_udpm_handler handler, void *user,
                              const char *what);

/* The --io lcm loop: lcm_handle_timeout until ht_stop_requested, tick (or NULL) after each turn.
 * Returns 0, or -1 when liblcm's receive failed (said). */
int ht_lcm_loop_run(lcm_t *lcm, void (*tick)(void *user, int64_t now_us), void *user);

/* One line of the receiver's counters, for a process's stopping summary (every loss named). */
void ht_udpm_rx_summary(const struct ht_udpm_rx *rx, char *out, size_t outlen);

#ifdef __cplusplus
}
#endif
#endif
