#include "ht_lcm.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_log.h"
#include "ht_udpm.h"

const char *ht_lcm_url(const char *url)
{
    if (url && *url)
        return url;
    const char *env = getenv("LCM_DEFAULT_URL");
    if (env && *env)
        return env;
    return HT_LCM_DEFAULT_URL;
}

/* ---- pure: URL checks ---- */

#define URL_FAIL(...)                                                                                                 \
    do {                                                                                                              \
        if (msg && msglen)                                                                                            \
            snprintf(msg, msglen, __VA_ARGS__);                                                                       \
        return -1;                                                                                                    \
    } while (0)

/* s[0..n) is a whole decimal number in [lo, hi]. */
static int whole_long(const char *s, size_t n, long lo, long hi)
{
    char buf[24];
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, s, n);
    buf[n] = '\0';
    for (size_t i = 0; i < n; i++)
        if (!isdigit((unsigned char)buf[i]) && !(i == 0 && buf[i] == '-'))
            return 0;
    long v = strtol(buf, NULL, 10);
    return v >= lo && v <= hi;
}

static int whole_number(const char *s, size_t n)
{
    char buf[32];
    if (n == 0 || n >= sizeof buf)
        return 0;
    memcpy(buf, s, n);
    buf[n] = '\0';
    char *end;
    double d = strtod(buf, &end);
    return *end == '\0' && d == d;
}

/* ":PORT" at the end of network[0..n), if any, is 1..65535. */
static int port_ok(const char *net, size_t n)
{
    const char *colon = memchr(net, ':', n);
    return !colon || whole_long(colon + 1, n - (size_t)(colon + 1 - net), 1, 65535);
}

int ht_lcm_url_check(const char *url, char *msg, size_t msglen)
{
    if (!url || !*url)
        return 0;
    const char *sep = strstr(url, "://");
    if (!sep)
        URL_FAIL("'%s' is not an LCM URL (PROVIDER://NETWORK?OPTIONS, e.g. " HT_LCM_DEFAULT_URL ")", url);
    size_t plen = (size_t)(sep - url);
    const char *net = sep + 3, *q = strchr(net, '?');
    size_t nlen = q ? (size_t)(q - net) : strlen(net);
#define PROVIDER(name) (plen == sizeof name - 1 && strncmp(url, name, plen) == 0)
    if (PROVIDER("udpm")) {
        struct ht_udpm_url u;
        return ht_udpm_parse_url(url, &u, msg, msglen) == HT_UDPM_OK ? 0 : -1;
    }
    if (!PROVIDER("mpudpm") && !PROVIDER("tcpq") && !PROVIDER("file") && !PROVIDER("memq"))
        URL_FAIL("unknown LCM provider '%.*s' in '%s' (udpm, mpudpm, tcpq, file, memq)", (int)plen, url, url);
    if ((PROVIDER("mpudpm") || PROVIDER("tcpq")) && !port_ok(net, nlen))
        URL_FAIL("bad port in '%s' (1..65535)", url);
    if (PROVIDER("file") && nlen == 0)
        URL_FAIL("no file name in '%s' (file:///PATH?mode=r|w|a)", url);
    for (const char *opt = q ? q + 1 : NULL; opt && *opt;) {
        const char *amp = strchr(opt, '&');
        size_t n = amp ? (size_t)(amp - opt) : strlen(opt);
        const char *eq = memchr(opt, '=', n);
        size_t klen = eq ? (size_t)(eq - opt) : n;
        const char *v = eq ? eq + 1 : opt + n;
        size_t vlen = eq ? n - klen - 1 : 0;
#define KEY(name) (klen == sizeof name - 1 && strncmp(opt, name, klen) == 0)
        if (PROVIDER("mpudpm") && KEY("ttl") && !whole_long(v, vlen, 0, 255))
            URL_FAIL("ttl must be 0..255 in '%s'", url);
        if (PROVIDER("file")) {
            if (KEY("mode") && !(vlen == 1 && strchr("rwa", v[0])))
                URL_FAIL("mode must be r, w or a in '%s'", url);
            if ((KEY("speed") || KEY("start_timestamp")) && !whole_number(v, vlen))
                URL_FAIL("%.*s must be a number in '%s'", (int)klen, opt, url);
        }
#undef KEY
        opt = amp ? amp + 1 : NULL;
    }
#undef PROVIDER
    return 0;
}

int ht_lcm_url_usage(const char *url, const char *option)
{
    char why[512];
    const char *u = ht_lcm_url(url);
    if (ht_lcm_url_check(u, why, sizeof why) == 0)
        return 0;
    HT_ERROR("%s: %s", url && *url ? option : "$LCM_DEFAULT_URL", why);
    return 2;
}

/* ---- set-up ---- */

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
