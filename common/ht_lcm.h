/* ht_lcm: LCM set-up shared by every process. */
#ifndef HT_LCM_H
#define HT_LCM_H

#include <lcm/lcm.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Default URL: LCM's default group, this host only (ttl=0).
 * LCM_DEFAULT_URL in the environment overrides it, as in LCM itself. */
#define HT_LCM_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"

/* The URL to use: url if non-NULL and non-empty, else $LCM_DEFAULT_URL, else HT_LCM_DEFAULT_URL. */
const char *ht_lcm_url(const char *url);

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
