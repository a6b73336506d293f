/* ht_lcm_url_check: the one place that says whether an LCM URL can ever work (every program's
 * --lcm-url and ht-launch's lcm_url). What liblcm opens is accepted; what it refuses at lcm_create
 * (an unknown provider, port 99999) or opens without a word (ttl=300) is refused with the reason. */
#include "cmocka_wrap.h"

#include <stdlib.h>
#include <string.h>

#include "ht_lcm.h"

static void test_good_urls(void **st)
{
    (void)st;
    static const char *const good[] = {
        NULL,
        "",
        HT_LCM_DEFAULT_URL,
        "udpm://",
        "udpm://239.255.76.67:7667",
        "udpm://239.255.76.67:7980?ttl=1",
        "udpm://239.255.76.67:1?ttl=255&recv_buf_size=2097152",
        "mpudpm://239.255.76.67:7667?ttl=0",
        "tcpq://localhost:7700",
        "tcpq://",
        "file:///tmp/x.lcm?mode=w",
        "file:///tmp/x.lcm?speed=2&start_timestamp=0",
        "memq://",
    };
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        char msg[256] = "";
        if (ht_lcm_url_check(good[i], msg, sizeof msg) != 0)
            fail_msg("refused '%s': %s", good[i] ? good[i] : "(null)", msg);
    }
}

static void test_bad_urls(void **st)
{
    (void)st;
    static const struct {
        const char *url, *want;
    } bad[] = {
        {"bogus://x", "unknown LCM provider 'bogus' in 'bogus://x' (udpm, mpudpm, tcpq, file, memq)"},
        {"garbage://x", "unknown LCM provider 'garbage'"},
        {"udpm", "'udpm' is not an LCM URL"},
        {"239.255.76.67:7667", "is not an LCM URL"},
        {"udpm://239.255.76.67:99999", "bad port '99999'"},
        {"udpm://239.255.76.67:0", "bad port '0'"},
        {"udpm://239.255.76.67:76x7", "bad port '76x7'"},
        {"udpm://239.255.76.67:7667?ttl=300", "ttl must be 0..255"},
        {"udpm://239.255.76.67:7667?ttl=-1", "ttl must be 0..255"},
        {"udpm://239.255.76.67:7667?ttl", "option without a value"},
        {"udpm://239.255.76.67:7667?tll=1", "unknown option 'tll'"},
        {"udpm://10.1.2.3:7667", "not a multicast address"},
        {"udpm://239.255.76:7667", "bad IPv4 address"},
        {"mpudpm://239.255.76.67:70000", "bad port"},
        {"mpudpm://239.255.76.67:7667?ttl=256", "ttl must be 0..255"},
        {"tcpq://localhost:99999", "bad port"},
        {"file://", "no file name"},
        {"file:///tmp/x.lcm?mode=x", "mode must be r, w or a"},
        {"file:///tmp/x.lcm?speed=fast", "speed must be a number"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char msg[256] = "";
        if (ht_lcm_url_check(bad[i].url, msg, sizeof msg) != -1)
            fail_msg("accepted '%s'", bad[i].url);
        if (!strstr(msg, bad[i].want))
            fail_msg("'%s': message '%s' lacks '%s'", bad[i].url, msg, bad[i].want);
    }
    assert_int_equal(ht_lcm_url_check("bogus://x", NULL, 0), -1); /* no message buffer: still the answer */
}

static void test_usage_exit_status(void **st)
{
    (void)st;
    assert_int_equal(ht_lcm_url_usage("bogus://x", "--lcm-url"), 2);
    assert_int_equal(ht_lcm_url_usage("udpm://239.255.76.67:7980?ttl=0", "--lcm-url"), 0);
    setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:99999", 1);
    assert_int_equal(ht_lcm_url_usage(NULL, "--lcm-url"), 2); /* the environment's URL is checked too */
    setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7980?ttl=0", 1);
    assert_int_equal(ht_lcm_url_usage(NULL, "--lcm-url"), 0);
    unsetenv("LCM_DEFAULT_URL");
    assert_int_equal(ht_lcm_url_usage(NULL, "--lcm-url"), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good_urls),
        cmocka_unit_test(test_bad_urls),
        cmocka_unit_test(test_usage_exit_status),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
