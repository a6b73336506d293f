/* The session config of ht-launch: a full file parses to the values written;
 * every kind of mistake is refused with FILE:LINE and the key or section. */
#include "cmocka_wrap.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"

static struct ht_session_cfg *new_cfg(void)
{
    struct ht_session_cfg *c = malloc(sizeof *c);
    assert_non_null(c);
    ht_session_cfg_default(c);
    return c;
}

static void test_full_config(void **st)
{
    (void)st;
    static const char text[] = "# a lab session\n"
                               "[session]\n"
                               "log_dir = out/sessions\n"
                               "modes = robust,gmv   # primary first\n"
                               "lcm_url = udpm://239.255.76.67:7667?ttl=1\n"
                               "rotate_mb = 512\n"
                               "flush_ms = 50\n"
                               "diag_every = 5\n"
                               "viewer_port = 0\n"
                               "filter_io = lcm\n"
                               "filter_batch_us = 2000\n"
                               "logger_io = lcm\n"
                               "hand_io = batched\n"
                               "\n"
                               "[sensor hand]\n"
                               "port = auto\n"
                               "serial = 1234ABCD\n"
                               "rate_hz = 200\n"
                               "protocol = 3\n"
                               "[sensor INDEX]\n"
                               "port = emulator\n"
                               "emulator_source = sim\n"
                               "emulator_seed = 7\n"
                               "protocol = auto\n";
    struct ht_session_cfg *c = new_cfg();
    char msg[256] = "";
    if (ht_session_cfg_parse(c, "lab.conf", text, msg, sizeof msg) != 0)
        fail_msg("%s", msg);
    assert_string_equal(c->log_dir, "out/sessions");
    assert_string_equal(c->modes, "robust,gmv");
    assert_string_equal(c->lcm_url, "udpm://239.255.76.67:7667?ttl=1");
    assert_int_equal((int)c->rotate_mb, 512);
    assert_int_equal(c->flush_ms, 50);
    assert_int_equal(c->diag_every, 5);
    assert_int_equal(c->viewer_port, 0);
    assert_string_equal(c->filter_io, "lcm");
    assert_int_equal((int)c->filter_batch_us, 2000);
    assert_string_equal(c->logger_io, "lcm");
    assert_string_equal(c->hand_io, "batched");
    assert_int_equal(c->n_sensors, 2);
    assert_string_equal(c->sensors[0].name, "HAND"); /* channel-safe upper case */
    assert_string_equal(c->sensors[0].port, "auto");
    assert_string_equal(c->sensors[0].serial, "1234ABCD");
    assert_int_equal((int)c->sensors[0].rate_hz, 200);
    assert_int_equal(c->sensors[0].protocol, 3);
    assert_int_equal(c->sensors[1].protocol, 0);
    assert_int_equal(c->sensors[1].emu_seed, 7);
    assert_int_equal((int)c->sensors[1].rate_hz, 100); /* default */
    free(c);
}

static void test_defaults(void **st)
{
    (void)st;
    struct ht_session_cfg *c = new_cfg();
    char msg[256];
    assert_int_equal(ht_session_cfg_parse(c, "a.conf", "[sensor A]\nport = emulator\n", msg, sizeof msg), 0);
    assert_string_equal(c->filter_io, "auto");
    assert_int_equal((int)c->filter_batch_us, 1000);
    assert_string_equal(c->logger_io, "auto");
    assert_string_equal(c->hand_io, "auto");
    assert_int_equal(c->diag_every, 10);
    free(c);
}

/* A config is refused when it has an error: ht_session_cfg_parse returns the number of errors. */
static int parse(struct ht_session_cfg *c, const char *text, char *msg, size_t n)
{
    return ht_session_cfg_parse(c, "x.conf", text, msg, n);
}

static void expect_refused(const char *const (*bad)[2], size_t n)
{
    for (size_t i = 0; i < n; i++) {
        struct ht_session_cfg *c = new_cfg();
        char msg[4096] = "";
        if (parse(c, bad[i][0], msg, sizeof msg) == 0)
            fail_msg("config %zu accepted: %s", i, bad[i][0]);
        if (!strstr(msg, bad[i][1]))
            fail_msg("config %zu: message '%s' lacks '%s'", i, msg, bad[i][1]);
        free(c);
    }
}

static void test_errors_name_file_line_and_key(void **st)
{
    (void)st;
    static const char *const bad[][2] = {
        {"[session]\nmode = robust\n[sensor A]\nport = emulator\n", "x.conf:2: [session]: unknown key 'mode'"},
        {"[session]\nmodes = robust,fast\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] modes: unknown filter mode 'fast'"},
        {"[session]\nfilter_io = threads\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] filter_io: invalid value 'threads'"},
        {"[session]\nlogger_io = kafka\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] logger_io: invalid value 'kafka'"},
        {"[session]\nhand_io = zmq\n[sensor A]\nport = emulator\n", "x.conf:2: [session] hand_io: invalid value 'zmq'"},
        {"[session]\nfilter_batch_us = 0\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] filter_batch_us: invalid value '0'"},
        {"[sensor A]\nport = emulator\nrate_hz = fast\n", "x.conf:3: [sensor A] rate_hz: invalid value 'fast'"},
        {"[sensor A]\nport = emulator\nspeed = 3\n", "x.conf:3: [sensor A]: unknown key 'speed'"},
        {"port = auto\n", "x.conf:1: key 'port' outside a section"},
        {"[sensor A\n", "x.conf:1: malformed section header"},
        {"[sessions]\n", "x.conf:1: unknown section [sessions]"},
        {"[sensor A]\nport = emulator\n[sensor a]\nport = auto\n", "x.conf:3: sensor 'a' defined twice (first on line 1)"},
        {"[sensor A]\nrate_hz = 100\n", "x.conf:1: [sensor A] port: required"},
        {"[sensor A]\nport = /dev/ttyACM0\nserial = 12\n", "x.conf:3: [sensor A] serial: only applies with port = auto"},
        {"[session]\nlog_dir = x\n", "no [sensor NAME] section"},
        {"[sensor A]\nport\n", "x.conf:2: expected 'key = value'"},
    };
    expect_refused(bad, sizeof bad / sizeof bad[0]);
}

/* What `ht-launch check` used to pass and `run` then failed on (or ran wrongly). */
static void test_refuses_what_a_child_would(void **st)
{
    (void)st;
    static const char *const bad[][2] = {
        /* a URL no process can open, or one that reaches no other process */
        {"[session]\nlcm_url = garbage://x\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] lcm_url: unknown LCM provider 'garbage'"},
        {"[session]\nlcm_url = udpm://239.255.76.67:99999\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] lcm_url: bad port '99999'"},
        {"[session]\nlcm_url = udpm://239.255.76.67:7980?ttl=300\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] lcm_url: ttl must be 0..255"},
        {"[session]\nlcm_url = memq://\n[sensor A]\nport = emulator\n", "x.conf:2: [session] lcm_url: 'memq://' reaches one process only"},
        {"[session]\nlcm_url = tcpq://localhost:7700\nlogger_io = batched\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] lcm_url: logger_io = batched needs a udpm:// URL"},
        {"[session]\nlcm_url = tcpq://localhost:7700\nhand_io = batched\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] lcm_url: hand_io = batched needs a udpm:// URL"},
        /* modes the filter refuses */
        {"[session]\nmodes = robust,robust\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] modes: filter mode 'robust' listed twice"},
        {"[session]\nmodes = robust,,gmv\n[sensor A]\nport = emulator\n", "x.conf:2: [session] modes: empty mode in the list"},
        {"[session]\nmodes = gmv,\n[sensor A]\nport = emulator\n", "x.conf:2: [session] modes: empty mode in the list"},
        {"[session]\nmodes = all,robust\n[sensor A]\nport = emulator\n", "x.conf:2: [session] modes: 'all' already lists"},
        /* values the children refuse */
        {"[sensor A]\nport = /dev/ttyUSB0\nbaud = 1200\n", "x.conf:3: [sensor A] baud: invalid value '1200' (9600, 19200, "
                                                          "38400, 57600, 115200, 230400, 460800 or 921600)"},
        {"[sensor A]\nport = /dev/ttyUSB0\nbaud = 100000\n", "x.conf:3: [sensor A] baud: invalid value '100000'"},
        {"[sensor A]\nport = /dev/ttyUSB0\nprotocol = 4\n", "x.conf:3: [sensor A] protocol: invalid value '4' (auto, 2 or 3)"},
        {"[sensor A]\nport = auto\nprotocol = 3.0\n", "x.conf:3: [sensor A] protocol: invalid value '3.0' (auto, 2 or 3)"},
        {"[session]\nrotate_s = 0.05\n[sensor A]\nport = emulator\n", "x.conf:2: [session] rotate_s: invalid value '0.05'"},
        {"[session]\nrotate_mb = 0.0001\n[sensor A]\nport = emulator\n", "x.conf:2: [session] rotate_mb: invalid value"},
        {"[session]\nflush_ms = 1.5\n[sensor A]\nport = emulator\n", "x.conf:2: [session] flush_ms: invalid value '1.5'"},
        {"[sensor A]\nport = emulator\nemulator_source = fiumargdb:\n", "x.conf:3: [sensor A] emulator_source: invalid value"},
        /* keys that would be silently ignored */
        {"[sensor A]\nport = /dev/ttyACM0\nemulator_seed = 3\n",
         "x.conf:3: [sensor A] emulator_seed: only applies with port = emulator"},
        {"[sensor A]\nemulator_source = sim\nport = auto\n",
         "x.conf:2: [sensor A] emulator_source: only applies with port = emulator"},
    };
    expect_refused(bad, sizeof bad / sizeof bad[0]);
}

/* Nothing is silently truncated, merged or cut short. */
static void test_no_silent_changes(void **st)
{
    (void)st;
    static char long_dir[1200], long_url[600], long_port[1200];
    snprintf(long_dir, sizeof long_dir, "[session]\nlog_dir = %0600d\n[sensor A]\nport = emulator\n", 0);
    snprintf(long_url, sizeof long_url, "[session]\nlcm_url = udpm://239.255.76.67:7980?ttl=0%0260d\n[sensor A]\nport = emulator\n", 0);
    snprintf(long_port, sizeof long_port, "[sensor A]\nport = /dev/%0520d\n", 0);
    const char *const bad[][2] = {
        {long_dir, "x.conf:2: [session] log_dir: too long (600 characters, at most 511)"},
        {long_url, "x.conf:2: [session] lcm_url: too long (291 characters, at most 255)"},
        {long_port, "x.conf:2: [sensor A] port: too long (525 characters, at most 511)"},
        {"[session]\nflush_ms = 50\n[sensor A]\nport = emulator\n[session]\nflush_ms = 60\n",
         "x.conf:5: section [session] given twice (first on line 1)"},
        {"[session]\nflush_ms = 50\nflush_ms = 60\n[sensor A]\nport = emulator\n",
         "x.conf:3: [session] flush_ms: given twice (first on line 2)"},
        {"[sensor A]\nport = emulator\nrate_hz = 50\nrate_hz = 60\n", "x.conf:4: [sensor A] rate_hz: given twice (first on line 3)"},
        {"[sensor A]\nport =\n", "x.conf:2: [sensor A] port: no value"},
    };
    expect_refused(bad, sizeof bad / sizeof bad[0]);

    /* the filter takes the modes without spaces: the plan gets them so */
    struct ht_session_cfg *c = new_cfg();
    char msg[512] = "";
    assert_int_equal(parse(c, "[session]\nmodes = robust , gmv-d\n[sensor A]\nport = emulator\n", msg, sizeof msg), 0);
    assert_string_equal(c->modes, "robust,gmv-d");
    free(c);
}

/* Every error is reported, each on its own line, in the order of the file. */
static void test_every_error_reported(void **st)
{
    (void)st;
    static const char text[] = "[session]\n"                 /* 1 */
                               "lcm_url = garbage://x\n"     /* 2 */
                               "modes = robust,robust\n"     /* 3 */
                               "flush_ms = x\n"              /* 4 */
                               "[sensor A]\n"                /* 5 */
                               "port = emulator\n"           /* 6 */
                               "baud = 1200\n"               /* 7 */
                               "colour = red\n"              /* 8 */
                               "[sensor B]\n"                /* 9 */
                               "rate_hz = 0\n";              /* 10; and B has no port */
    static const char *const want[] = {
        "x.conf:2: [session] lcm_url: unknown LCM provider 'garbage'",
        "x.conf:3: [session] modes: filter mode 'robust' listed twice",
        "x.conf:4: [session] flush_ms: invalid value 'x'",
        "x.conf:7: [sensor A] baud: invalid value '1200'",
        "x.conf:8: [sensor A]: unknown key 'colour'",
        "x.conf:10: [sensor B] rate_hz: invalid value '0'",
        "x.conf:9: [sensor B] port: required",
    };
    const size_t n_want = sizeof want / sizeof want[0];
    struct ht_session_cfg *c = new_cfg();
    char msg[8192] = "";
    int n = parse(c, text, msg, sizeof msg);
    char *line = msg;
    for (size_t i = 0; i < n_want; i++) {
        char *nl = strchr(line, '\n');
        if (nl)
            *nl = 0;
        if (strncmp(line, want[i], strlen(want[i])) != 0)
            fail_msg("error %zu is '%s', expected '%s...'", i + 1, line, want[i]);
        if (!nl && i + 1 < n_want)
            fail_msg("only %zu error lines, expected %zu", i + 1, n_want);
        line = nl ? nl + 1 : line + strlen(line);
    }
    assert_string_equal(line, "");
    assert_int_equal(n, (int)n_want);
    free(c);

    /* more errors than msg holds: the count is exact and the last line says how many are not shown */
    static char many[8192];
    size_t used = (size_t)snprintf(many, sizeof many, "[sensor A]\nport = emulator\n");
    for (int i = 0; i < 200; i++)
        used += (size_t)snprintf(many + used, sizeof many - used, "bad%d = 1\n", i);
    c = new_cfg();
    char small[1024];
    n = parse(c, many, small, sizeof small);
    assert_int_equal(n, 200);
    const char *last = strrchr(small, '\n');
    assert_non_null(last);
    int shown = 0;
    for (const char *p = small; (p = strstr(p, "unknown key")); p++)
        shown++;
    char tail[64];
    snprintf(tail, sizeof tail, "\nx.conf: %d more errors not shown", 200 - shown);
    assert_string_equal(last, tail);
    assert_true(shown > 3);
    free(c);
}

static char g_dir[64];

static const char *tmp_file(const char *name, const char *text, size_t len)
{
    static char path[128];
    snprintf(path, sizeof path, "%s/%s", g_dir, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    fclose(f);
    return path;
}

static void expect_load(const char *path, int n_errors, const char *want)
{
    struct ht_session_cfg *c = new_cfg();
    char msg[4096] = "";
    int n = ht_session_cfg_load(c, path, msg, sizeof msg);
    if (n != n_errors || !strstr(msg, want))
        fail_msg("%s: %d errors '%s', expected %d with '%s'", path, n, msg, n_errors, want);
    free(c);
}

/* The file itself: read whole or refused, and what it names must exist. */
static void test_load(void **st)
{
    (void)st;
    snprintf(g_dir, sizeof g_dir, "/tmp/ht-cfg-XXXXXX");
    assert_non_null(mkdtemp(g_dir));
    static const char nul[] = "[sensor A]\nport = emulator\nrate_hz = 50\0junk\n[sensor B]\nrate_hz = x\n";
    const char *p = tmp_file("nul.conf", nul, sizeof nul - 1);
    char want[600];
    snprintf(want, sizeof want, "%s:3: NUL byte at column 13", p);
    expect_load(p, 3, want); /* and parsing goes on: B's rate and its missing port */
    snprintf(want, sizeof want, "%s:5: [sensor B] rate_hz: invalid value 'x'", p);
    expect_load(p, 3, want);

    snprintf(want, sizeof want, "%s: is a directory, not a config file", g_dir);
    expect_load(g_dir, 1, want);
    expect_load("/nonexistent/x.conf", 1, "/nonexistent/x.conf: No such file or directory");

    static char big[20000];
    memset(big, '#', sizeof big - 1);
    expect_load(tmp_file("big.conf", big, sizeof big - 1), 1, "larger than 16383 bytes");

    char text[512];
    snprintf(text, sizeof text, "[sensor A]\nport = emulator\nemulator_source = fiumargdb:%s/none.csv\n", g_dir);
    char emu[128];
    snprintf(emu, sizeof emu, "%s", tmp_file("emu.conf", text, strlen(text)));
    snprintf(want, sizeof want, "%s:3: [sensor A] emulator_source: cannot read '%s/none.csv': No such file or directory",
             emu, g_dir);
    expect_load(emu, 1, want);
    tmp_file("none.csv", "t\n", 2);
    expect_load(emu, 0, "");
    snprintf(text, sizeof text, "[sensor A]\nport = emulator\nemulator_source = fiumargdb:%s\n", g_dir);
    p = tmp_file("emudir.conf", text, strlen(text));
    snprintf(want, sizeof want, "%s:3: [sensor A] emulator_source: '%s' is not a file", p, g_dir);
    expect_load(p, 1, want);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", g_dir);
    assert_int_equal(system(cmd), 0);
}

/* [hand] and [segment NAME]: the hand model (docs/hand.md). Two sensors, then the segments. */
#define TWO "[sensor HAND]\nport = emulator\n[sensor INDEX]\nport = emulator\n" /* lines 1-4 */
#define ROOT "[segment hand]\nsensor = HAND\njoint = free\n"                   /* lines 5-7 */

static void test_segments(void **st)
{
    (void)st;
    static const char text[] = TWO "[hand]\nmodel = paper\nheading = off\n" /* 5-7 */
                               "[segment hand]\nsensor = hand\njoint = free\nlength_m = 0.08\n"
                               "[segment index]\nparent = hand\nsensor = INDEX\njoint = 2dof\n";
    struct ht_session_cfg *c = new_cfg();
    char msg[1024] = "";
    if (parse(c, text, msg, sizeof msg) != 0)
        fail_msg("%s", msg);
    assert_int_equal(c->n_segments, 2);
    assert_string_equal(c->hand_model, "paper");
    assert_string_equal(c->hand_heading, "off");
    ht_hand_segment_def d[HT_HAND_MAX_SEGMENTS];
    assert_int_equal(ht_session_cfg_segments(c, d), 2);
    assert_string_equal(d[0].name, "hand");
    assert_string_equal(d[0].parent, "");
    assert_string_equal(d[0].sensor, "HAND"); /* upper case, as the channels */
    assert_int_equal(d[0].joint, HT_JOINT_FREE);
    assert_true(d[0].length_m == 0.08);
    assert_string_equal(d[1].parent, "hand");
    assert_int_equal(d[1].joint, HT_JOINT_2DOF);
    assert_true(d[1].length_m == 0.04); /* the default */
    /* without segments: no model, the defaults */
    ht_session_cfg_default(c);
    assert_int_equal(parse(c, TWO, msg, sizeof msg), 0);
    assert_int_equal(c->n_segments, 0);
    assert_string_equal(c->hand_model, "custom");
    assert_string_equal(c->hand_heading, "constraint");
    free(c);
}

static void test_segment_errors(void **st)
{
    (void)st;
    static const char *const bad[][2] = {
        {TWO ROOT "[segment index]\nparent = palm\nsensor = INDEX\njoint = 2dof\n",
         "x.conf:9: [segment] parent: segment index: parent palm is not a segment"},
        {TWO ROOT "[segment a]\nparent = b\nsensor = INDEX\njoint = hinge\n"
                  "[segment b]\nparent = a\nsensor = HAND\njoint = hinge\n",
         "x.conf:14: [segment] sensor: segment b: sensor HAND already used"},
        {TWO "[sensor C]\nport = emulator\n[sensor D]\nport = emulator\n[segment hand]\nsensor = HAND\njoint = free\n"
             "[segment a]\nparent = b\nsensor = INDEX\njoint = hinge\n"
             "[segment b]\nparent = a\nsensor = C\njoint = hinge\n",
         "x.conf:13: [segment] parent: segment a: its parents form a cycle"},
        {TWO ROOT "[segment index]\nsensor = INDEX\njoint = free\n",
         "x.conf:8: [segment] parent: segment index: a second root (no parent; the first is hand)"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = THUMB1\njoint = hinge\n",
         "x.conf:10: [segment index] sensor: 'THUMB1' is not a configured [sensor NAME]"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = INDEX\njoint = ball\n",
         "x.conf:11: [segment index] joint: invalid value 'ball' (free (the root), hinge, 2dof or 3dof)"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = INDEX\njoint = free\n",
         "x.conf:11: [segment] joint: segment index: joint free is for the root only"},
        {TWO "[segment hand]\nsensor = HAND\njoint = hinge\n",
         "x.conf:7: [segment] joint: segment hand: the root's joint must be free"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = INDEX\n",
         "x.conf:8: [segment index] joint: required"},
        {TWO ROOT "[segment index]\nparent = hand\njoint = 2dof\n", "x.conf:8: [segment index] sensor: required"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = INDEX\njoint = 2dof\nlength_m = 0\n",
         "x.conf:12: [segment index] length_m: invalid value '0' (0.001..1 m)"},
        {TWO ROOT "[segment index]\nparent = hand\nsensor = INDEX\njoint = 2dof\nangle = 3\n",
         "x.conf:12: [segment index]: unknown key 'angle' (known: parent sensor joint length_m)"},
        {TWO ROOT "[segment index]\nparent = hand\nparent = hand\n", "x.conf:10: [segment index] parent: given twice"},
        {TWO ROOT "[segment hand]\nsensor = INDEX\n", "x.conf:8: segment 'hand' defined twice (first on line 5)"},
        {TWO ROOT "[segment in-dex]\n", "x.conf:8: segment name 'in-dex'"},
        {TWO "[segment a]\nparent = b\nsensor = HAND\njoint = hinge\n[segment b]\nparent = a\nsensor = INDEX\n"
             "joint = hinge\n",
         "x.conf:5: [segment] model: hand model: no root segment"},
        {"[sensor HAND]\nport = emulator\nemulator_source = hand2\nemulator_seed = 1\n[sensor INDEX]\nport = emulator\n"
         "emulator_source = hand2\nemulator_seed = 2\n",
         "x.conf:8: [sensor INDEX] emulator_seed: the simulated glove's sensors need one source and one seed"},
        {"[sensor HAND]\nport = emulator\nemulator_source = hand5\n",
         "x.conf:3: [sensor HAND] emulator_source: invalid value 'hand5' (sim, hand16, hand2 or fiumargdb:FILE.csv)"},
        {TWO "[hand]\nheading = compass\n", "x.conf:6: [hand] heading: invalid value 'compass'"},
        {TWO "[hand]\nmodel = glove16\n", "x.conf:5: [hand]: no [segment NAME] section"},
        {TWO "[hand]\n[hand]\n", "x.conf:6: section [hand] given twice (first on line 5)"},
    };
    expect_refused(bad, sizeof bad / sizeof bad[0]);
}

/* The shipped configs are valid, and their models are the hand library's. */
static void test_shipped_hand_configs(void **st)
{
    (void)st;
    static const struct { const char *file; int (*model)(ht_hand_segment_def *, int); const char *name; } ship[] = {
        {HT_SOURCE_DIR "/configs/paper-hand.conf", ht_hand_model_paper, "paper"},
        {HT_SOURCE_DIR "/configs/glove16.conf", ht_hand_model_glove16, "glove16"},
    };
    for (size_t i = 0; i < sizeof ship / sizeof ship[0]; i++) {
        struct ht_session_cfg *c = new_cfg();
        char msg[2048] = "";
        if (ht_session_cfg_load(c, ship[i].file, msg, sizeof msg) != 0)
            fail_msg("%s", msg);
        ht_hand_segment_def got[HT_HAND_MAX_SEGMENTS], want[HT_HAND_MAX_SEGMENTS];
        int n = ht_session_cfg_segments(c, got), m = ship[i].model(want, HT_HAND_MAX_SEGMENTS);
        assert_int_equal(n, m);
        assert_string_equal(c->hand_model, ship[i].name);
        for (int k = 0; k < n; k++) {
            assert_string_equal(got[k].name, want[k].name);
            assert_string_equal(got[k].parent, want[k].parent);
            assert_string_equal(got[k].sensor, want[k].sensor);
            assert_int_equal(got[k].joint, want[k].joint);
        }
        free(c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_config),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_errors_name_file_line_and_key),
        cmocka_unit_test(test_refuses_what_a_child_would),
        cmocka_unit_test(test_no_silent_changes),
        cmocka_unit_test(test_every_error_reported),
        cmocka_unit_test(test_load),
        cmocka_unit_test(test_segments),
        cmocka_unit_test(test_segment_errors),
        cmocka_unit_test(test_shipped_hand_configs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
