/* ht_lcm: LCM set-up shared by every process. */
#ifndef HT_LCM_H
#define HT_LCM_H

#include <lcm/lcm.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Default URL: LCM's default group, this host only (ttl=0).
 * LCM_DEFAULT_URL in the environment overrides it, as in LCM itself. */
#define HT_LCM_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"

/* The URL to use: url if non-NULL and non-empty, else $LCM_DEFAULT_URL, else HT_LCM_DEFAULT_URL. */
const char *ht_lcm_url(const char *url);

/* Can liblcm ever open url? Pure (no I/O, no sockets). A URL is PROVIDER://NETWORK[?K=V&...] with
 * one of liblcm's providers: udpm (checked in full by ht_udpm_parse_url: an IPv4 multicast group,
 * port 1..65535, ttl 0..255, only ttl and recv_buf_size), mpudpm (group, port and ttl the same way),
 * tcpq (port 1..65535), file (a file name; mode r, w or a; speed and start_timestamp numbers) and
 * memq. liblcm 1.3 refuses an unknown provider or port 99999 only at lcm_create (with no reason the
 * user can act on) and opens ttl=300 without a word: here each is an error. NULL or "" is the
 * default URL: 0.
 * Returns 0, or -1 with why in msg ("unknown LCM provider 'bogus' in 'bogus://x' (udpm, ...)"). */
int ht_lcm_url_check(const char *url, char *msg, size_t msglen);

/* For main() right after option parsing: checks ht_lcm_url(url) (the option, else $LCM_DEFAULT_URL,
 * else the default). A URL that can never work is a usage error: logs "OPTION: why" (or
 * "$LCM_DEFAULT_URL: why") and returns 2, the exit status for a bad option; 0 if fine. */
int ht_lcm_url_usage(const char *url, const char *option);

/* lcm_create() with a clear diagnosis on failure: for udpm URLs it checks
 * for a multicast route and prints the exact fix. Returns NULL on failure
 * (message already logged). */
lcm_t *ht_lcm_create(const char *url);

/* Upper-case a sensor name into a channel-safe form (A-Z, 0-9, _). Returns 0
 * on success, -1 if the name is empty or too long. */
int ht_channel_name(char *out, unsigned outlen, const char *prefix, const char *sensor, const char *suffix);

#ifdef __cplusplus
}
#endif
#endif
