#include "ht_lcm.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_log.h"

const char *ht_lcm_url(const char *url)
{
    if (url && *url)
        return url;
    const char *env = getenv("LCM_DEFAULT_URL");
    if (env && *env)
        return env;
    return HT_LCM_DEFAULT_URL;
}

/* Is there a route covering 224.0.0.0 (a default route or a 224.0.0.0/4 one)?
 * Reads /proc/net/route, whose addresses are in network byte order printed as
 * host-order hex (224.0.0.0 -> 000000E0 on little-endian). -1 if unknown. */
static int have_multicast_route(void)
{
    FILE *f = fopen("/proc/net/route", "r");
    if (!f)
        return -1;
    char line[256];
    int found = 0;
    unsigned char grp[4] = {224, 0, 0, 0};
    unsigned group;
    memcpy(&group, grp, sizeof group);
    while (fgets(line, sizeof line, f)) {
        char iface[64];
        unsigned dest, gw, flags, refcnt, use, metric, mask;
        if (sscanf(line, "%63s %x %x %x %u %u %u %x", iface, &dest, &gw, &flags, &refcnt, &use, &metric,
                   &mask) == 8 &&
            (group & mask) == (dest & mask))
            found = 1;
    }
    fclose(f);
    return found;
}

lcm_t *ht_lcm_create(const char *url)
{
    const char *u = ht_lcm_url(url);
    lcm_t *lcm = lcm_create(u);
    if (lcm)
        return lcm;
    HT_ERROR("cannot create LCM instance for '%s'", u);
    if (strncmp(u, "udpm://", 7) == 0) {
        int r = have_multicast_route();
        if (r == 0)
            HT_ERROR("this host has no multicast route. Fix (as root): "
                     "ip link set lo up && ip route add 224.0.0.0/4 dev lo");
        else
            HT_ERROR("LCM udpm needs a multicast route and a free port; check 'ip route' "
                     "(fix as root: ip link set lo up && ip route add 224.0.0.0/4 dev lo) "
                     "or use --lcm-url memq:// for a single process");
    } else if (strncmp(u, "file://", 7) == 0) {
        HT_ERROR("check that the log file exists and is readable (or use ?mode=w to write)");
    }
    return NULL;
}

int ht_channel_name(char *out, unsigned outlen, const char *prefix, const char *sensor, const char *suffix)
{
    if (!sensor || !*sensor)
        return -1;
    int n = snprintf(out, outlen, "%s%s%s", prefix ? prefix : "", sensor, suffix ? suffix : "");
    if (n < 0 || (unsigned)n >= outlen)
        return -1;
    size_t plen = prefix ? strlen(prefix) : 0;
    for (size_t i = plen; i < plen + strlen(sensor); i++) {
        unsigned char c = (unsigned char)out[i];
        out[i] = isalnum(c) ? (char)toupper(c) : '_';
    }
    return 0;
}
