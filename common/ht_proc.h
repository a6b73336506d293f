/* ht_proc: what every process's main() shares: the stop flag set by
 * SIGINT/SIGTERM, and strict number parsing for options. */
#ifndef HT_PROC_H
#define HT_PROC_H

#include <signal.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Set to 1 by SIGINT or SIGTERM once ht_install_stop_handler() ran. */
extern volatile sig_atomic_t ht_stop_requested;

/* SIGINT/SIGTERM set ht_stop_requested (no SA_RESTART: blocking calls return
 * EINTR so loops notice at once); SIGPIPE is ignored. */
void ht_install_stop_handler(void);

/* After getopt: 0 if argv[first..] is empty, else an "unexpected argument"
 * error is logged and 2 (the exit status for a bad option) returned. */
int ht_no_extra_args(int argc, char **argv, int first);

/* --ready-file PATH (ht-launch passes it to the processes that receive): once the process is
 * subscribed (and the logger's file is open), PATH is created, so the launcher starts the drivers
 * only when nothing they publish can be missed. NULL: nothing. A file that cannot be written is
 * warned about (the launcher then waits its timeout and says so) and -1 returned. */
int ht_ready_file(const char *path);

/* The whole string is a number in [lo, hi]: 0 and *out, else -1. */
int ht_parse_double(const char *s, double lo, double hi, double *out);

#ifdef __cplusplus
}
#endif
#endif
