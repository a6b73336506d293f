#include "ht_log.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static const char *g_prog = "handtrack";
static enum ht_log_level g_level = HT_LOG_INFO;
static const char *const g_names[] = {"error", "warning", "info", "debug"};

void ht_log_init(const char *progname)
{
    if (progname) {
        const char *slash = strrchr(progname, '/');
        g_prog = slash ? slash + 1 : progname;
    }
    const char *env = getenv("HT_LOG_LEVEL");
    if (env && *env) {
        for (int i = 0; i <= HT_LOG_DEBUG; i++) {
            if (strncasecmp(env, g_names[i], 4) == 0)
                g_level = (enum ht_log_level)i;
        }
    }
}

void ht_log_set_level(enum ht_log_level level) { g_level = level; }

void ht_log_adjust(int delta)
{
    int l = (int)g_level + delta;
    if (l < HT_LOG_ERROR)
        l = HT_LOG_ERROR;
    if (l > HT_LOG_DEBUG)
        l = HT_LOG_DEBUG;
    g_level = (enum ht_log_level)l;
}

enum ht_log_level ht_log_get_level(void) { return g_level; }
const char *ht_log_progname(void) { return g_prog; }

void ht_log(enum ht_log_level level, const char *fmt, ...)
{
    if (level > g_level)
        return;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    fprintf(stderr, "%s: %s: %s\n", g_prog, g_names[level], buf);
}

int ht_ratelimit_ok(struct ht_ratelimit *rl, int64_t now_us, int64_t period_us)
{
    if (rl->last_us == 0 || now_us - rl->last_us >= period_us) {
        rl->last_us = now_us;
        return 1;
    }
    rl->suppressed++;
    return 0;
}
