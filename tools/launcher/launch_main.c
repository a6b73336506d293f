/* ht-launch: starts every process of a session and supervises them.
 *   ht-launch run CONFIG       drivers (or emulators), filter, logger from a config file
 *   ht-launch demo [options]   the same with two emulated sensors, HAND (2.x) and INDEX (3.x)
 *   ht-launch check CONFIG     validate a config and print the plan (and the hand model, if any)
 *   ht-launch demo --hand 2|16 the simulated glove with ht-hand (docs/hand.md)
 *   ht-launch calibrate        send the running session's ht-hand its calibration command
 * A child that dies is restarted with backoff; Ctrl-C (SIGINT/SIGTERM) stops
 * all cleanly: drivers first, the logger last, so the log keeps everything.
 * The drivers start only once the logger, the filter and ht-hand are subscribed (each creates its
 * --ready-file; READY_WAIT_US at most, then a warning), so no sample of the session's start is
 * missing from the log or the estimates however slowly they start.
 *
 * Supervision policy (every decision is a line on stderr, a summary at the end):
 *  - a child that exits or is killed is restarted after a backoff: 0.25 s, doubling at each
 *    restart up to 10 s; a child that had run 30 s or more starts over at 0.25 s;
 *  - it is not restarted, and the session stops (exit 1), when it exits with status 2 (bad
 *    usage or configuration; the driver: not a Yost sensor) or 127 (cannot be executed),
 *    or when it died within 30 s of its start GIVE_UP_AFTER times in a row (a crash loop);
 *  - exit status: 0 after Ctrl-C / SIGTERM / duration_s, restarts or not; 1 when the session
 *    stopped because a child could not run; 2 for a bad option or configuration. */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "config.h"
#include "ht_lcm.h"
#include "ht_log.h"
#include "ht_proc.h"
#include "ht_time.h"

#define MAX_CHILDREN (2 * (HT_CFG_MAX_SENSORS + HT_CFG_MAX_DONGLES) + 4)
#define MAX_ARGS 40
#define BACKOFF_FIRST_MS 250
#define BACKOFF_MAX_MS 10000
#define HEALTHY_US 30000000 /* a child that ran this long starts its backoff over */
#define GIVE_UP_AFTER 8     /* deaths in a row, each within HEALTHY_US of the start */
#define READY_WAIT_US 20000000 /* the receivers' start before the drivers are started anyway */

enum role { ROLE_EMULATOR = 0, ROLE_LOGGER = 1, ROLE_FILTER = 2, ROLE_DRIVER = 3, ROLE_VIEWER = 4, ROLE_HAND = 5 };

struct child {
    char name[96];
    enum role role;
    char *argv[MAX_ARGS];
    int argc;
    char store[MAX_ARGS][1024]; /* a dongle's --dongle list: 15 x NAME=0xSERIAL */
    pid_t pid;
    int restarts;
    int quick_deaths; /* in a row, each within HEALTHY_US of its start */
    int64_t started_us, restart_at_us;
    int backoff_ms;
    char last_exit[64]; /* "exit status 1", "signal 9 (Killed)"; "" if it never died */
    char wait_path[600]; /* start only once this exists (emulator pty link) */
    char ready_path[600]; /* a receiver's --ready-file: it exists once the child is subscribed */
    int ready_ms;         /* how long the first start took to be ready; -1 not (yet) ready */
};


static struct child g_ch[MAX_CHILDREN];
static int g_n;
static char g_bindir[400];
static char g_state_file[PATH_MAX + 32];
static int64_t g_epoch_us;          /* the session's start (wall clock): the simulated glove's t = 0 */
static double g_calibrate_at_s = -1; /* demo --hand: send HAND_CALIBRATE this long after the start */

static struct child *add_child(const char *name, enum role role, const char *exe)
{
    struct child *c = &g_ch[g_n++];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->role = role;
    c->backoff_ms = BACKOFF_FIRST_MS;
    snprintf(c->store[0], sizeof c->store[0], "%s/%s", g_bindir, exe);
    c->argv[c->argc] = c->store[c->argc];
    c->argc++;
    return c;
}

static void arg(struct child *c, const char *a)
{
    if (c->argc >= MAX_ARGS - 1)
        return;
    snprintf(c->store[c->argc], sizeof c->store[0], "%s", a);
    c->argv[c->argc] = c->store[c->argc];
    c->argc++;
    c->argv[c->argc] = NULL;
}

static void argf(struct child *c, const char *fmt, double v) __attribute__((format(printf, 2, 0)));
static void argf(struct child *c, const char *fmt, double v)
{
    char b[64];
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    snprintf(b, sizeof b, fmt, v); /* fmt is always a literal at the call sites */
#pragma GCC diagnostic pop
    arg(c, b);
}

static void write_state(void)
{
    if (!g_state_file[0])
        return;
    char tmp[PATH_MAX + 64];
    snprintf(tmp, sizeof tmp, "%s.tmp", g_state_file);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return;
    fprintf(f, "{\"launcher_pid\": %d, \"children\": [", (int)getpid());
    for (int i = 0; i < g_n; i++) {
        fprintf(f, "%s{\"name\": \"%s\", \"pid\": %d, \"restarts\": %d, \"last_exit\": \"%s\"", i ? ", " : "",
                g_ch[i].name, (int)g_ch[i].pid, g_ch[i].restarts, g_ch[i].last_exit);
        if (g_ch[i].ready_path[0])
            fprintf(f, ", \"ready_ms\": %d", g_ch[i].ready_ms);
        fputc('}', f);
    }
    fprintf(f, "]}\n");
    fclose(f);
    rename(tmp, g_state_file);
}

static int start_child(struct child *c)
{
    if (c->ready_path[0])
        unlink(c->ready_path); /* a stale one would say ready before the child is */
    if (c->wait_path[0]) {
        for (int i = 0; i < 100 && access(c->wait_path, F_OK) != 0; i++)
            usleep(20000);
    }
    pid_t pid = fork();
    if (pid < 0) {
        HT_ERROR("fork %s: %s", c->name, strerror(errno));
        return -1;
    }
    if (pid == 0) {
        setpgid(0, 0); /* Ctrl-C reaches the launcher only; it stops the children in order */
        execv(c->argv[0], c->argv);
        fprintf(stderr, "ht-launch: cannot run %s: %s\n", c->argv[0], strerror(errno));
        _exit(127);
    }
    c->pid = pid;
    c->started_us = ht_mono_us();
    if (c->restarts)
        HT_INFO("started %s (pid %d), restart %d", c->name, (int)pid, c->restarts);
    else
        HT_INFO("started %s (pid %d)", c->name, (int)pid);
    write_state();
    return 0;
}

static void describe_status(int st, char *out, size_t n)
{
    if (WIFSIGNALED(st))
        snprintf(out, n, "signal %d (%s)", WTERMSIG(st), strsignal(WTERMSIG(st)));
    else
        snprintf(out, n, "exit status %d", WIFEXITED(st) ? WEXITSTATUS(st) : -1);
}

static void stop_child(struct child *c)
{
    if (c->pid <= 0)
        return;
    kill(c->pid, SIGTERM);
    int64_t end = ht_mono_us() + 5000000;
    int st;
    char how[64];
    while (ht_mono_us() < end) {
        pid_t r = waitpid(c->pid, &st, WNOHANG);
        if (r == c->pid) {
            describe_status(st, how, sizeof how);
            if (WIFEXITED(st) && WEXITSTATUS(st) == 0)
                HT_INFO("stopped %s (pid %d): %s", c->name, (int)c->pid, how);
            else
                HT_WARN("stopped %s (pid %d): %s", c->name, (int)c->pid, how);
            c->pid = 0;
            return;
        }
        if (r < 0 && errno == ECHILD) {
            c->pid = 0;
            return;
        }
        usleep(10000);
    }
    HT_WARN("%s did not stop within 5 s: SIGKILL", c->name);
    kill(c->pid, SIGKILL);
    waitpid(c->pid, &st, 0);
    HT_WARN("stopped %s (pid %d) with SIGKILL", c->name, (int)c->pid);
    c->pid = 0;
}

/* A receiver: it says when it is subscribed (--ready-file), the drivers wait for it. */
static void ready_file(struct child *c, const char *session_dir)
{
    snprintf(c->ready_path, sizeof c->ready_path, "%s/.ready-%s", session_dir, c->name);
    c->ready_ms = -1;
    arg(c, "--ready-file"), arg(c, c->ready_path);
}

/* The drivers may start: every receiver is subscribed (its ready file exists; one that died and
 * is waiting for its restart is not), or READY_WAIT_US passed since t0 (then a warning per
 * receiver that is not). Ready times are kept for launcher.json. */
static int receivers_ready(int64_t t0)
{
    const int64_t now = ht_mono_us();
    int waiting = 0;
    for (int i = 0; i < g_n; i++) {
        struct child *c = &g_ch[i];
        if (!c->ready_path[0] || c->ready_ms >= 0)
            continue;
        if (c->pid > 0 && access(c->ready_path, F_OK) == 0) {
            c->ready_ms = (int)((now - t0) / 1000);
            HT_DEBUG("%s subscribed after %d ms", c->name, c->ready_ms);
            continue;
        }
        waiting++;
    }
    if (!waiting)
        return 1;
    if (now - t0 <= READY_WAIT_US)
        return 0;
    for (int i = 0; i < g_n; i++)
        if (g_ch[i].ready_path[0] && g_ch[i].ready_ms < 0)
            HT_WARN("%s not subscribed after %d s: starting the drivers anyway (the session's first samples may be "
                    "missing from %s)",
                    g_ch[i].name, READY_WAIT_US / 1000000,
                    g_ch[i].role == ROLE_LOGGER   ? "the log"
                    : g_ch[i].role == ROLE_FILTER ? "the estimates"
                                                  : "the hand model");
    return 1;
}

static void build_plan(const struct ht_session_cfg *cfg, const char *session_dir, const char *session_id,
                       const char *cfg_path)
{
    g_n = 0;
    for (int i = 0; i < cfg->n_sensors; i++) {
        const struct ht_sensor_cfg *s = &cfg->sensors[i];
        if (strcmp(s->port, "emulator") != 0)
            continue;
        char name[96];
        snprintf(name, sizeof name, "emulator-%s", s->name);
        struct child *c = add_child(name, ROLE_EMULATOR, "ht-yost-emulator");
        char link[600], stats[600];
        snprintf(link, sizeof link, "%s/tty%s", session_dir, s->name);
        snprintf(stats, sizeof stats, "%s/emulator-%s.json", session_dir, s->name);
        arg(c, "--link"), arg(c, link), arg(c, "--sensor"), arg(c, s->name);
        char src[600]; /* one sensor of the simulated glove: hand16:NAME */
        snprintf(src, sizeof src, "%s%s%s", s->emu_source, strncmp(s->emu_source, "hand", 4) == 0 ? ":" : "",
                 strncmp(s->emu_source, "hand", 4) == 0 ? s->name : "");
        arg(c, "--source"), arg(c, src), arg(c, "--stats-file"), arg(c, stats);
        arg(c, "--seed"), argf(c, "%.0f", s->emu_seed), arg(c, "--phase"), argf(c, "%g", s->emu_phase_s);
        arg(c, "--serial"), argf(c, "%.0f", (double)(0x10000000u + (unsigned)i));
        if (strncmp(s->emu_source, "hand", 4) == 0) /* every segment's emulator on one time line */
            arg(c, "--epoch-us"), argf(c, "%.0f", (double)g_epoch_us);
        if (s->protocol == 3) /* auto: the emulator's default, 2.x */
            arg(c, "--protocol"), arg(c, "3");
    }
    for (int j = 0; j < cfg->n_dongles; j++) { /* a dongle emulator: its sensors at their logical ids */
        const struct ht_sensor_cfg *g = &cfg->dongles[j];
        if (strcmp(g->port, "emulator") != 0)
            continue;
        int n = 0;
        const char *at[HT_CFG_DONGLE_SENSORS] = {0};
        for (int i = 0; i < cfg->n_sensors; i++)
            if (cfg->sensors[i].dongle_index == j && cfg->sensors[i].wl_lid >= 0) {
                at[cfg->sensors[i].wl_lid] = cfg->sensors[i].name;
                n = cfg->sensors[i].wl_lid + 1 > n ? cfg->sensors[i].wl_lid + 1 : n;
            }
        char names[HT_CFG_DONGLE_SENSORS * 66] = ""; /* "" at a free id: the emulator names it WL<id> */
        for (int l = 0; l < n; l++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", l ? "," : "", at[l] ? at[l] : "");
        char name[96], link[600], stats[600];
        snprintf(name, sizeof name, "emulator-%s", g->name);
        struct child *c = add_child(name, ROLE_EMULATOR, "ht-yost-emulator");
        snprintf(link, sizeof link, "%s/tty%s", session_dir, g->name);
        snprintf(stats, sizeof stats, "%s/emulator-%s.json", session_dir, g->name);
        arg(c, "--link"), arg(c, link), arg(c, "--dongle"), argf(c, "%.0f", n), arg(c, "--sensor"), arg(c, names);
        arg(c, "--stats-file"), arg(c, stats);
        arg(c, "--seed"), argf(c, "%.0f", g->emu_seed), arg(c, "--phase"), argf(c, "%g", g->emu_phase_s);
        arg(c, "--serial"), argf(c, "%.0f", (double)(0x20000000u + 0x100u * (unsigned)j));
    }
    struct child *lg = add_child("logger", ROLE_LOGGER, "ht-logger");
    arg(lg, "--dir"), arg(lg, session_dir), arg(lg, "--session-id"), arg(lg, session_id);
    ready_file(lg, session_dir);
    arg(lg, "--flush-ms"), argf(lg, "%.0f", cfg->flush_ms);
    if (strcmp(cfg->logger_io, "auto") != 0)
        arg(lg, "--io"), arg(lg, cfg->logger_io);
    if (cfg_path)
        arg(lg, "--config"), arg(lg, cfg_path);
    if (cfg->rotate_mb > 0)
        arg(lg, "--rotate-mb"), argf(lg, "%g", cfg->rotate_mb);
    if (cfg->rotate_s > 0)
        arg(lg, "--rotate-s"), argf(lg, "%g", cfg->rotate_s);
    struct child *fl = add_child("filter", ROLE_FILTER, "ht-filter");
    arg(fl, "--modes"), arg(fl, cfg->modes), arg(fl, "--diag-every"), argf(fl, "%.0f", cfg->diag_every);
    ready_file(fl, session_dir);
    if (strcmp(cfg->filter_io, "auto") != 0)
        arg(fl, "--io"), arg(fl, cfg->filter_io);
    arg(fl, "--batch-us"), argf(fl, "%g", cfg->filter_batch_us);
    if (cfg->n_sensors > 0) { /* their slots in the filter are kept whatever else arrives */
        char names[600] = "";
        for (int i = 0; i < cfg->n_sensors; i++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", i ? "," : "", cfg->sensors[i].name);
        arg(fl, "--sensor"), arg(fl, names);
    }
    if (cfg->n_segments > 0) { /* the hand model: ht-hand reads it from the effective config */
        struct child *h = add_child("hand", ROLE_HAND, "ht-hand");
        char conf[600];
        snprintf(conf, sizeof conf, "%s/session.conf", session_dir);
        arg(h, "--config"), arg(h, conf);
        if (strcmp(cfg->hand_io, "auto") != 0)
            arg(h, "--io"), arg(h, cfg->hand_io);
        ready_file(h, session_dir);
    }
    if (cfg->viewer_port > 0) {
        struct child *v = add_child("viewer", ROLE_VIEWER, "ht-viewer");
        arg(v, "--port"), argf(v, "%.0f", cfg->viewer_port);
        if (cfg->n_segments > 0) { /* the skeleton's segment lengths */
            char conf[600];
            snprintf(conf, sizeof conf, "%s/session.conf", session_dir);
            arg(v, "--config"), arg(v, conf);
        }
    }
    for (int j = 0; j < cfg->n_dongles; j++) { /* one driver per dongle, for all its sensors */
        const struct ht_sensor_cfg *g = &cfg->dongles[j];
        char name[96], port[600], spec[HT_CFG_DONGLE_SENSORS * 100] = "";
        snprintf(name, sizeof name, "driver-%s", g->name);
        struct child *c = add_child(name, ROLE_DRIVER, "ht-yost-driver");
        if (strcmp(g->port, "emulator") == 0) {
            snprintf(port, sizeof port, "%s/tty%s", session_dir, g->name);
            snprintf(c->wait_path, sizeof c->wait_path, "%s", port);
        } else {
            snprintf(port, sizeof port, "%s", g->port);
        }
        for (int i = 0; i < cfg->n_sensors; i++)
            if (cfg->sensors[i].dongle_index == j)
                snprintf(spec + strlen(spec), sizeof spec - strlen(spec), "%s%s=%s", spec[0] ? "," : "",
                         cfg->sensors[i].name, cfg->sensors[i].wl_id);
        arg(c, "--port"), arg(c, port), arg(c, "--dongle"), arg(c, spec), arg(c, "--rate"), argf(c, "%g", g->rate_hz),
            arg(c, "--baud"), argf(c, "%.0f", g->baud), arg(c, "--wait");
        if (g->serial[0])
            arg(c, "--serial"), arg(c, g->serial);
    }
    for (int i = 0; i < cfg->n_sensors; i++) {
        const struct ht_sensor_cfg *s = &cfg->sensors[i];
        if (s->dongle_index >= 0)
            continue; /* the dongle's driver publishes it */
        char name[96];
        snprintf(name, sizeof name, "driver-%s", s->name);
        struct child *c = add_child(name, ROLE_DRIVER, "ht-yost-driver");
        char port[600];
        if (strcmp(s->port, "emulator") == 0) {
            snprintf(port, sizeof port, "%s/tty%s", session_dir, s->name);
            snprintf(c->wait_path, sizeof c->wait_path, "%s", port);
        } else {
            snprintf(port, sizeof port, "%s", s->port);
        }
        arg(c, "--port"), arg(c, port), arg(c, "--sensor"), arg(c, s->name), arg(c, "--rate"),
            argf(c, "%g", s->rate_hz), arg(c, "--baud"), argf(c, "%.0f", s->baud), arg(c, "--wait");
        if (s->serial[0])
            arg(c, "--serial"), arg(c, s->serial);
        if (s->protocol)
            arg(c, "--protocol"), argf(c, "%.0f", s->protocol);
    }
}

static void print_plan(void)
{
    for (int i = 0; i < g_n; i++) {
        fprintf(stderr, "  %-18s", g_ch[i].name);
        for (int k = 0; k < g_ch[i].argc; k++)
            fprintf(stderr, " %s", g_ch[i].argv[k]);
        fputc('\n', stderr);
    }
}

/* A child died with status st: restart it later (0), or stop the session (1). */
static int child_died(struct child *c, int st, const char *session_dir)
{
    pid_t pid = c->pid;
    c->pid = 0;
    int64_t ran = ht_mono_us() - c->started_us;
    describe_status(st, c->last_exit, sizeof c->last_exit);
    if (ran >= HEALTHY_US) { /* it had been healthy: start the backoff over */
        c->backoff_ms = BACKOFF_FIRST_MS;
        c->quick_deaths = 0;
    } else {
        c->quick_deaths++;
    }
    int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    if (code == 2 || code == 127) {
        HT_ERROR("%s (pid %d) %s after %.2f s (%s; its messages are above): not restarting it; stopping the session",
                 c->name, (int)pid, c->last_exit, (double)ran * 1e-6,
                 code == 2 ? "a bad option or configuration, or a device it cannot use" : "it cannot be executed");
        return 1;
    }
    if (c->quick_deaths >= GIVE_UP_AFTER) {
        HT_ERROR("%s (pid %d) %s after %.2f s: it died %d times in a row within %d s of its start; giving up on it and "
                 "stopping the session",
                 c->name, (int)pid, c->last_exit, (double)ran * 1e-6, c->quick_deaths, HEALTHY_US / 1000000);
        return 1;
    }
    HT_WARN("%s (pid %d) %s after %.2f s; restarting in %d ms (restart %d; the backoff doubles up to %d s)", c->name,
            (int)pid, c->last_exit, (double)ran * 1e-6, c->backoff_ms, c->restarts + 1, BACKOFF_MAX_MS / 1000);
    if (c->role == ROLE_LOGGER)
        HT_WARN("the logger restarts: the session log continues in a new file in %s (the next rotation index)",
                session_dir);
    c->restart_at_us = ht_mono_us() + (int64_t)c->backoff_ms * 1000;
    c->backoff_ms = c->backoff_ms * 2 > BACKOFF_MAX_MS ? BACKOFF_MAX_MS : c->backoff_ms * 2;
    return 0;
}

static void summary(const char *session_dir)
{
    int total = 0;
    for (int i = 0; i < g_n; i++)
        total += g_ch[i].restarts;
    if (!total) {
        HT_INFO("summary: no child was restarted");
        return;
    }
    HT_WARN("summary: %d restart%s", total, total == 1 ? "" : "s");
    for (int i = 0; i < g_n; i++) {
        const struct child *c = &g_ch[i];
        if (!c->restarts)
            continue;
        if (c->role == ROLE_LOGGER)
            HT_WARN("summary: %s restarted %d time%s (last death: %s); the session log continues in a new file "
                    "after each restart, in %s",
                    c->name, c->restarts, c->restarts == 1 ? "" : "s", c->last_exit, session_dir);
        else
            HT_WARN("summary: %s restarted %d time%s (last death: %s)", c->name, c->restarts,
                    c->restarts == 1 ? "" : "s", c->last_exit);
    }
}

/* ht-hand --calibrate: one HAND_CALIBRATE command (not supervised; reaped by the loop's waitpid). */
static pid_t send_calibrate(double flex_s, double pose_s)
{
    char exe[600], f[32], p[32];
    snprintf(exe, sizeof exe, "%s/ht-hand", g_bindir);
    snprintf(f, sizeof f, "%g", flex_s);
    snprintf(p, sizeof p, "%g", pose_s);
    pid_t pid = fork();
    if (pid == 0) {
        setpgid(0, 0);
        execl(exe, exe, "--calibrate", "--flex-s", f, "--pose-s", p, (char *)NULL);
        fprintf(stderr, "ht-launch: cannot run %s: %s\n", exe, strerror(errno));
        _exit(127);
    }
    if (pid > 0)
        HT_INFO("calibration: HAND_CALIBRATE sent (flex every joint for %s s, then the flat pose for %s s)", f, p);
    return pid;
}

static int supervise(double duration_s, const char *session_dir)
{
    int failed = 0, drivers_started = 0;
    for (int i = 0; i < g_n && !failed; i++) /* the drivers once the receivers are subscribed, below */
        if (g_ch[i].role != ROLE_DRIVER && start_child(&g_ch[i]) != 0)
            failed = 1;
    int64_t t0 = ht_mono_us();
    while (!ht_stop_requested && !failed) {
        if (!drivers_started && receivers_ready(t0)) { /* a receiver that died meanwhile is restarted first */
            drivers_started = 1;
            write_state();
            for (int i = 0; i < g_n && !failed && !ht_stop_requested; i++)
                if (g_ch[i].role == ROLE_DRIVER && start_child(&g_ch[i]) != 0)
                    failed = 1;
        }
        if (duration_s > 0 && ht_mono_us() - t0 > (int64_t)(duration_s * 1e6))
            break;
        int st;
        pid_t pid;
        while (!failed && (pid = waitpid(-1, &st, WNOHANG)) > 0)
            for (int i = 0; i < g_n; i++)
                if (g_ch[i].pid == pid) {
                    failed = child_died(&g_ch[i], st, session_dir);
                    write_state();
                    break;
                }
        for (int i = 0; i < g_n && !ht_stop_requested && !failed; i++) {
            struct child *c = &g_ch[i];
            if (c->pid == 0 && c->restart_at_us && ht_mono_us() >= c->restart_at_us) {
                c->restart_at_us = 0;
                c->restarts++;
                if (start_child(c) != 0)
                    failed = 1;
            }
        }
        if (g_calibrate_at_s >= 0 && ht_mono_us() - t0 >= (int64_t)(g_calibrate_at_s * 1e6)) {
            g_calibrate_at_s = -1;
            send_calibrate(8.0, 2.0); /* the pose 11-13 s: 1 s for the command's delay before the motion at 14 s */
        }
        usleep(20000);
    }
    HT_INFO("stopping the session%s", failed ? " (a child could not run)" : "");
    const enum role order[] = {ROLE_DRIVER, ROLE_EMULATOR, ROLE_VIEWER, ROLE_HAND, ROLE_FILTER, ROLE_LOGGER};
    for (int r = 0; r < 6; r++)
        for (int i = 0; i < g_n; i++)
            if (g_ch[i].role == order[r])
                stop_child(&g_ch[i]);
    write_state();
    for (int i = 0; i < g_n; i++)
        if (g_ch[i].ready_path[0])
            unlink(g_ch[i].ready_path);
    summary(session_dir);
    if (failed)
        HT_ERROR("the session stopped because a child could not run (see above)");
    return failed;
}

/* demo --hand N: the simulated glove's sensors (one seed: one hand), the model as the shipped configs. */
static void demo_hand_config(char *out, size_t cap, int n, const char *modes, double seconds, double viewer_port,
                             double rate)
{
    ht_hand_segment_def d[HT_HAND_MAX_SEGMENTS];
    int nd = n == 16 ? ht_hand_model_glove16(d, HT_HAND_MAX_SEGMENTS) : ht_hand_model_paper(d, HT_HAND_MAX_SEGMENTS);
    size_t u = 0;
#define PUT(...) (u += (size_t)snprintf(out + u, u < cap ? cap - u : 0, __VA_ARGS__))
    PUT("# the demo: the simulated glove, %d emulated sensors of one hand motion, and ht-hand\n"
        "[session]\nmodes = %s\nduration_s = %g\nviewer_port = %.0f\n",
        n, modes, seconds, viewer_port);
    for (int i = 0; i < nd; i++)
        PUT("[sensor %s]\nport = emulator\nrate_hz = %g\nemulator_source = hand%d\nemulator_seed = 1\n", d[i].sensor,
            rate, n);
    PUT("[hand]\nmodel = %s\n", n == 16 ? "glove16" : "paper");
    for (int i = 0; i < nd; i++) {
        PUT("[segment %s]\n", d[i].name);
        if (d[i].parent[0])
            PUT("parent = %s\n", d[i].parent);
        PUT("sensor = %s\njoint = %s\nlength_m = %g\n", d[i].sensor, ht_joint_type_name(d[i].joint), d[i].length_m);
    }
#undef PUT
}

static void usage(FILE *f)
{
    fprintf(f, "usage: ht-launch run CONFIG [--session-dir DIR]\n"
               "       ht-launch check CONFIG\n"
               "       ht-launch demo [--seconds S] [--session-dir DIR] [--modes LIST] [--rate HZ] [--viewer-port N]\n"
               "                      [--hand 2|16]\n"
               "       ht-launch calibrate [--flex-s S] [--pose-s S]   (a running session's ht-hand: docs/hand.md)\n"
               "demo --hand N: the simulated glove (N emulated sensors, one hand motion) with ht-hand, calibrated\n"
               "on command 3 s after the start as the simulator's time line expects.\n"
               "Starts drivers (or emulators), the filter and the logger as separate processes,\n"
               "restarts a child that dies (backoff 0.25 s doubling to 10 s) and stops all cleanly on\n"
               "Ctrl-C (drivers first, the logger last). A child that exits 2 (bad usage) or 127 (cannot\n"
               "run), or dies within 30 s of its start 8 times in a row, is not restarted: the session stops.\n"
               "The session directory gets the log (<id>.lcm), launcher.json and the effective config.\n"
               "Exit: 0 after Ctrl-C/SIGTERM or the duration (restarts or not), 1 the session stopped because\n"
               "a child could not run, 2 bad option or configuration (every error is listed).\n");
}

int main(int argc, char **argv)
{
    ht_log_init("ht-launch");
    if (argc < 2 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    const char *cmd = argv[1];
    char exe[PATH_MAX];
    ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k <= 0 || k >= (ssize_t)sizeof g_bindir) {
        HT_ERROR("cannot find my own directory");
        return 1;
    }
    exe[k] = 0;
    *strrchr(exe, '/') = 0;
    memcpy(g_bindir, exe, strlen(exe) + 1); /* k < sizeof g_bindir checked above */

    static struct ht_session_cfg cfg;
    ht_session_cfg_default(&cfg);
    const char *cfg_path = NULL, *session_dir = NULL;
    double seconds = 30, rate = 100;
    const char *modes = NULL;
    static const struct option opts[] = {{"session-dir", required_argument, 0, 'd'}, {"seconds", required_argument, 0, 't'},
                                         {"modes", required_argument, 0, 'm'},       {"rate", required_argument, 0, 'r'},
                                         {"viewer-port", required_argument, 0, 'V'},
                                         {"hand", required_argument, 0, 'N'},
                                         {"flex-s", required_argument, 0, 'f'},
                                         {"pose-s", required_argument, 0, 'p'},
                                         {"help", no_argument, 0, 'h'},              {0, 0, 0, 0}};
    optind = 2;
    double viewer_port = 8642, hand_n = 0, flex_s = 8, pose_s = 2.5;
    const char *demo_only = NULL; /* a demo option given to run or check */
    const char *calibrate_only = NULL; /* --flex-s / --pose-s given to another command */
    int c;
    while ((c = getopt_long(argc, argv, "d:t:m:r:vqh", opts, NULL)) != -1) {
        char *end = NULL;
        if (strchr("tmrVN", c))
            demo_only = c == 't' ? "--seconds" : c == 'm' ? "--modes" : c == 'r' ? "--rate" : c == 'N' ? "--hand"
                                                                                            : "--viewer-port";
        switch (c) {
        case 'd': session_dir = optarg; break;
        case 't': seconds = strtod(optarg, &end); break;
        case 'm': modes = optarg; break;
        case 'r': rate = strtod(optarg, &end); break;
        case 'V': viewer_port = strtod(optarg, &end); break;
        case 'N': hand_n = strtod(optarg, &end); break;
        case 'f': flex_s = strtod(optarg, &end), calibrate_only = "--flex-s"; break;
        case 'p': pose_s = strtod(optarg, &end), calibrate_only = "--pose-s"; break;
        case 'v': ht_log_adjust(1); break;
        case 'q': ht_log_adjust(-1); break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
        if (end && (*end || end == optarg)) {
            HT_ERROR("-%c: '%s' is not a number", c, optarg);
            return 2;
        }
    }
    static char msg[16384];
    static char demo_cfg[12288];
    int nerr = 0;
    if (calibrate_only && strcmp(cmd, "calibrate") != 0) {
        HT_ERROR("%s applies to calibrate only", calibrate_only);
        return 2;
    }
    if (strcmp(cmd, "calibrate") == 0) {
        if (optind < argc || demo_only) {
            HT_ERROR("calibrate: takes --flex-s and --pose-s only");
            return 2;
        }
        if (!((flex_s == 0 || (flex_s >= 2 && flex_s <= 60)) && pose_s >= 0.2 && pose_s <= 10)) {
            HT_ERROR("calibrate: --flex-s 0 or 2..60 s, --pose-s 0.2..10 s");
            return 2;
        }
        pid_t pid = send_calibrate(flex_s, pose_s);
        int st = 0;
        if (pid < 0 || waitpid(pid, &st, 0) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0)
            return 1;
        return 0;
    }
    if (strcmp(cmd, "run") == 0 || strcmp(cmd, "check") == 0) {
        if (optind >= argc) {
            HT_ERROR("%s: CONFIG file expected", cmd);
            return 2;
        }
        if (optind + 1 < argc) {
            HT_ERROR("%s: one CONFIG file only (unexpected '%s')", cmd, argv[optind + 1]);
            return 2;
        }
        if (demo_only) {
            HT_ERROR("%s applies to demo only (run and check take it from the config)", demo_only);
            return 2;
        }
        cfg_path = argv[optind];
        nerr = ht_session_cfg_load(&cfg, cfg_path, msg, sizeof msg);
    } else if (strcmp(cmd, "demo") == 0) {
        if (optind < argc) {
            HT_ERROR("demo: unexpected argument '%s' (try --help)", argv[optind]);
            return 2;
        }
        if (!(seconds > 0) || !(rate >= 1 && rate <= 1000)) {
            HT_ERROR("demo: --seconds must be > 0 and --rate in 1..1000");
            return 2;
        }
        if (hand_n != 0 && hand_n != 2 && hand_n != 16) {
            HT_ERROR("demo: --hand is 2 (the paper's sensors) or 16 (the glove)");
            return 2;
        }
        if (hand_n)
            demo_hand_config(demo_cfg, sizeof demo_cfg, (int)hand_n, modes ? modes : "robust", seconds, viewer_port,
                             rate);
        else
        snprintf(demo_cfg, sizeof demo_cfg,
                 "# the demo: two emulated Yost sensors on ptys, one of each generation (HAND 2.x, INDEX 3.x)\n"
                 "[session]\nmodes = %s\nduration_s = %g\nviewer_port = %.0f\n"
                 "[sensor HAND]\nport = emulator\nrate_hz = %g\nemulator_seed = 1\nprotocol = 2\n"
                 "[sensor INDEX]\nport = emulator\nrate_hz = %g\nemulator_seed = 2\nemulator_phase_s = 0.37\nprotocol = 3\n",
                 modes ? modes : "robust,gmv,gmv-d,gmvdmk", seconds, viewer_port, rate, rate);
        nerr = ht_session_cfg_parse(&cfg, "(demo)", demo_cfg, msg, sizeof msg);
        if (hand_n)
            g_calibrate_at_s = 3.0; /* the simulator's flexing starts at 3 s, its pose ends at 14 s */
    } else {
        HT_ERROR("unknown command '%s' (run, check, demo, calibrate)", cmd);
        return 2;
    }
    if (nerr) {
        for (char *line = msg, *nl; line && *line; line = nl) {
            if ((nl = strchr(line, '\n')))
                *nl++ = 0;
            HT_ERROR("%s", line);
        }
        HT_ERROR("%s: %d error%s: nothing started", cfg_path ? cfg_path : "(demo)", nerr, nerr == 1 ? "" : "s");
        return 2;
    }
    if (cfg.lcm_url[0]) {
        setenv("LCM_DEFAULT_URL", cfg.lcm_url, 1);
    } else if (ht_session_cfg_check_bus(&cfg, ht_lcm_url(NULL), msg, sizeof msg) != 0) {
        HT_ERROR("%s (no lcm_url in the config): %s", getenv("LCM_DEFAULT_URL") ? "$LCM_DEFAULT_URL" : "the default URL",
                 msg);
        return 2;
    }
    g_epoch_us = ht_now_us();
    char sid[64], dir[PATH_MAX];
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(sid, sizeof sid, "%Y%m%dT%H%M%SZ", &tm);
    snprintf(sid + strlen(sid), sizeof sid - strlen(sid), "-%d", (int)getpid());
    if (session_dir)
        snprintf(dir, sizeof dir, "%s", session_dir);
    else
        snprintf(dir, sizeof dir, "%s/%s", cfg.log_dir, sid);
    build_plan(&cfg, dir, sid, NULL);
    int missing = 0;
    for (int i = 0; i < g_n; i++)
        if (access(g_ch[i].argv[0], X_OK) != 0) {
            HT_ERROR("%s: cannot run %s: %s (not built? ./ht build)", g_ch[i].name, g_ch[i].argv[0], strerror(errno));
            missing = 1;
        }
    if (missing)
        return 1;
    if (strcmp(cmd, "check") == 0) {
        fprintf(stderr, "%s: valid; %d sensor(s); would run:\n", cfg_path, cfg.n_sensors);
        print_plan();
        if (cfg.n_segments) {
            fprintf(stderr, "hand model '%s' (heading %s), %d segment(s):\n", cfg.hand_model, cfg.hand_heading,
                    cfg.n_segments);
            for (int i = 0; i < cfg.n_segments; i++) {
                const ht_hand_segment_def *d = &cfg.segments[i].def;
                fprintf(stderr, "  segment %-10s parent %-10s sensor %-10s joint %-6s %.3f m\n", d->name,
                        d->parent[0] ? d->parent : "-", d->sensor, ht_joint_type_name(d->joint), d->length_m);
            }
        }
        return 0;
    }
    char mk[PATH_MAX + 16];
    snprintf(mk, sizeof mk, "%s", dir);
    for (char *p = mk + 1; *p; p++)
        if (*p == '/') {
            *p = 0;
            mkdir(mk, 0777);
            *p = '/';
        }
    if (mkdir(mk, 0777) != 0 && errno != EEXIST) {
        HT_ERROR("%s: %s", dir, strerror(errno));
        return 1;
    }
    char eff[PATH_MAX + 32];
    snprintf(eff, sizeof eff, "%s/session.conf", dir);
    FILE *f = fopen(eff, "w");
    if (f) {
        fputs(cfg.text, f);
        fclose(f);
    }
    build_plan(&cfg, dir, sid, eff);
    snprintf(g_state_file, sizeof g_state_file, "%s/launcher.json", dir);
    HT_INFO("session %s in %s (LCM %s)", sid, dir, ht_lcm_url(NULL));
    if (cfg.viewer_port > 0)
        HT_INFO("live 3D view: http://127.0.0.1:%d/", cfg.viewer_port);
    print_plan();
    ht_install_stop_handler();
    int rc = supervise(cfg.duration_s, dir);
    printf("%s\n", dir); /* for scripts: where the session went */
    return rc;
}
