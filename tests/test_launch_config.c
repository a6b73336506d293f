/* The session config of ht-launch: a full file parses to the values written;
 * every kind of mistake is refused with FILE:LINE and the key or section. */
#include "cmocka_wrap.h"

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
                               "\n"
                               "[sensor hand]\n"
                               "port = auto\n"
                               "serial = 1234ABCD\n"
                               "rate_hz = 200\n"
                               "[sensor INDEX]\n"
                               "port = emulator\n"
                               "emulator_source = sim\n"
                               "emulator_seed = 7\n";
    struct ht_session_cfg *c = new_cfg();
    char msg[256] = "";
    assert_int_equal(ht_session_cfg_parse(c, "lab.conf", text, msg, sizeof msg), 0);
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
    assert_int_equal(c->n_sensors, 2);
    assert_string_equal(c->sensors[0].name, "HAND"); /* channel-safe upper case */
    assert_string_equal(c->sensors[0].port, "auto");
    assert_string_equal(c->sensors[0].serial, "1234ABCD");
    assert_int_equal((int)c->sensors[0].rate_hz, 200);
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
    assert_int_equal(c->diag_every, 10);
    free(c);
}

static void test_errors_name_file_line_and_key(void **st)
{
    (void)st;
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"[session]\nmode = robust\n[sensor A]\nport = emulator\n", "x.conf:2: [session]: unknown key 'mode'"},
        {"[session]\nmodes = robust,fast\n[sensor A]\nport = emulator\n", "x.conf:2: modes: unknown filter mode 'fast'"},
        {"[session]\nfilter_io = threads\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] filter_io: invalid value 'threads'"},
        {"[session]\nlogger_io = kafka\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] logger_io: invalid value 'kafka'"},
        {"[session]\nfilter_batch_us = 0\n[sensor A]\nport = emulator\n",
         "x.conf:2: [session] filter_batch_us: invalid value '0'"},
        {"[sensor A]\nport = emulator\nrate_hz = fast\n", "x.conf:3: [sensor A] rate_hz: invalid value 'fast'"},
        {"[sensor A]\nport = emulator\nspeed = 3\n", "x.conf:3: [sensor A]: unknown key 'speed'"},
        {"port = auto\n", "x.conf:1: key 'port' outside a section"},
        {"[sensor A\n", "x.conf:1: malformed section header"},
        {"[sessions]\n", "x.conf:1: unknown section [sessions]"},
        {"[sensor A]\nport = emulator\n[sensor a]\nport = auto\n", "x.conf:3: sensor 'a' defined twice (first on line 1)"},
        {"[sensor A]\nrate_hz = 100\n", "x.conf:1: [sensor A]: key 'port' is required"},
        {"[sensor A]\nport = /dev/ttyACM0\nserial = 12\n", "'serial' only applies with port = auto"},
        {"[session]\nlog_dir = x\n", "no [sensor NAME] section"},
        {"[sensor A]\nport\n", "x.conf:2: expected 'key = value'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        struct ht_session_cfg *c = new_cfg();
        char msg[512] = "";
        if (ht_session_cfg_parse(c, "x.conf", bad[i].text, msg, sizeof msg) != -1)
            fail_msg("accepted: %s", bad[i].text);
        if (!strstr(msg, bad[i].want))
            fail_msg("config %zu: message '%s' lacks '%s'", i, msg, bad[i].want);
        free(c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_config),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_errors_name_file_line_and_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
