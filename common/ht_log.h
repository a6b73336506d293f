/* ht_log: process logging to stderr, "<proc>: <level>: message".
 * The level comes from -v/-q or the HT_LOG_LEVEL environment variable
 * (error, warn, info, debug). Checked before formatting. */
#ifndef HT_LOG_H
#define HT_LOG_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum ht_log_level { HT_LOG_ERROR = 0, HT_LOG_WARN = 1, HT_LOG_INFO = 2, HT_LOG_DEBUG = 3 };

/* Set the process name and take the level from HT_LOG_LEVEL (default info). */
void ht_log_init(const char *progname);
void ht_log_set_level(enum ht_log_level level);
/* -v raises, -q lowers the level by one step. */
void ht_log_adjust(int delta);
enum ht_log_level ht_log_get_level(void);
const char *ht_log_progname(void);

void ht_log(enum ht_log_level level, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#define HT_ERROR(...) ht_log(HT_LOG_ERROR, __VA_ARGS__)
#define HT_WARN(...) ht_log(HT_LOG_WARN, __VA_ARGS__)
#define HT_INFO(...) ht_log(HT_LOG_INFO, __VA_ARGS__)
#define HT_DEBUG(...) ht_log(HT_LOG_DEBUG, __VA_ARGS__)

/* Rate limiter for per-sample warnings: returns 1 at most once per
 * period_us; *suppressed counts the calls swallowed in between. */
struct ht_ratelimit {
    int64_t last_us;
    int64_t suppressed;
};
int ht_ratelimit_ok(struct ht_ratelimit *rl, int64_t now_us, int64_t period_us);

#ifdef __cplusplus
}
#endif
#endif
