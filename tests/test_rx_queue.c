/* The logger's receive thread and queue (logger/rx_queue.c) against liblcm
 * over real UDP multicast (ctest runs it in the test namespace): order and
 * contents kept, large and fragmented messages whole, a full queue counted,
 * nothing in the socket lost at the stop. Port from HT_RXQ_TEST_PORT. */
#include "cmocka_wrap.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ht_time.h"
#include "rx_queue.h"

static char g_url[160];

struct seen {
    int n, bad_order, bad_bytes, big;
    int64_t last, first_utime;
};

/* payload: u32 counter, then bytes (counter + i) */
static uint32_t fill(uint8_t *buf, uint32_t counter, uint32_t len)
{
    memcpy(buf, &counter, 4);
    for (uint32_t i = 4; i < len; i++)
        buf[i] = (uint8_t)(counter + i);
    return len;
}

static void on_msg(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    struct seen *s = user;
    uint32_t c;
    assert_true(len >= 4);
    memcpy(&c, data, 4);
    for (uint32_t i = 4; i < len; i++)
        if (data[i] != (uint8_t)(c + i)) {
            s->bad_bytes++;
            break;
        }
    s->bad_order += (int64_t)c <= s->last;
    s->last = c;
    s->big += len > 65536;
    if (!s->n++)
        s->first_utime = recv_utime;
    assert_true(strncmp(channel, "Q_", 2) == 0);
}

static void pop_until(struct ht_rxq *q, struct seen *s, int want)
{
    int64_t t0 = ht_mono_us();
    while (s->n < want && ht_mono_us() - t0 < 3000000)
        ht_rxq_pop(q, on_msg, s, 50);
}

static void test_order_contents_sizes(void **st)
{
    (void)st;
    struct ht_rxq *q;
    char msg[256];
    const struct ht_rxq_cfg c = {.url = g_url, .channels = "Q_.*", .queue_bytes = 8 << 20, .batch_us = 1000};
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_OK);
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    static uint8_t buf[200000];
    const int N = 3000;
    struct seen s = {.last = -1};
    for (int i = 0; i < N; i++) {
        uint32_t len = i == N / 2 ? 200000 : 4 + (uint32_t)(i * 37 % 3000); /* one fragmented message */
        assert_int_equal(lcm_publish(lcm, i % 2 ? "Q_A" : "Q_B", buf, fill(buf, (uint32_t)i, len)), 0);
        lcm_publish(lcm, "OTHER", buf, 8); /* not subscribed */
        if (i % 100 == 99) { /* paced: the test's socket buffer is the system default */
            ht_rxq_pop(q, on_msg, &s, 0);
            nanosleep(&(struct timespec){0, 2000000}, NULL);
        }
    }
    pop_until(q, &s, N);
    struct ht_rxq_stats rs;
    ht_rxq_stats(q, &rs);
    /* every message arrives whole and in order, or the kernel says it dropped it at this socket (a
     * receive thread kept off the CPU on a loaded machine: 7 of 3,000 once, with a 2 MiB buffer) */
    if (rs.rx.kernel_dropped)
        print_message("the kernel dropped %lld datagrams at the socket (machine load)\n",
                      (long long)rs.rx.kernel_dropped);
    assert_true(s.n <= N && s.n + rs.rx.kernel_dropped >= N);
    assert_int_equal(s.bad_order, 0);
    assert_int_equal(s.bad_bytes, 0);
    assert_int_equal(s.big, rs.rx.kernel_dropped ? s.big : 1);
    int64_t now = ht_now_us();
    assert_true(s.first_utime > now - 30000000 && s.first_utime <= now);
    assert_int_equal(rs.received, s.n);
    assert_int_equal(rs.queue_dropped, 0);
    assert_true(rs.rx.other + rs.rx.kernel_dropped >= N - 100); /* OTHER, counted and not queued */
    assert_int_equal(rs.rx.reasm.completed, rs.rx.kernel_dropped ? s.big : 1);
    assert_false(ht_rxq_failed(q));
    ht_rxq_free(q);
    lcm_destroy(lcm);
}

/* A queue too small for what arrives while nobody takes from it: the excess is
 * counted, what was queued comes out whole and in order. */
static void test_full_queue_counted(void **st)
{
    (void)st;
    struct ht_rxq *q;
    char msg[256];
    const struct ht_rxq_cfg c = {.url = g_url, .channels = "Q_.*", .queue_bytes = 4096, .batch_us = 500};
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_OK);
    lcm_t *lcm = lcm_create(g_url);
    uint8_t buf[300];
    const int N = 150;
    for (int i = 0; i < N; i++)
        assert_int_equal(lcm_publish(lcm, "Q_A", buf, fill(buf, (uint32_t)i, sizeof buf)), 0);
    struct ht_rxq_stats rs;
    int64_t t0 = ht_mono_us();
    do {
        nanosleep(&(struct timespec){0, 10000000}, NULL);
        ht_rxq_stats(q, &rs);
    } while (rs.received < N && ht_mono_us() - t0 < 2000000);
    struct seen s = {.last = -1};
    for (int k = 0; k < 5; k++) /* the queue wraps around as it is emptied and refilled */
        ht_rxq_pop(q, on_msg, &s, 20);
    ht_rxq_stats(q, &rs);
    assert_int_equal(rs.received, N);
    assert_true(rs.queue_dropped > 0);
    assert_int_equal(s.n + rs.queue_dropped, N);
    assert_true(s.n >= 4096 / 400);
    assert_int_equal(s.bad_order, 0);
    assert_int_equal(s.bad_bytes, 0);
    assert_true(rs.queue_peak_bytes <= 4096);
    /* room again: the next ones are queued */
    for (int i = N; i < N + 5; i++)
        assert_int_equal(lcm_publish(lcm, "Q_A", buf, fill(buf, (uint32_t)i, sizeof buf)), 0);
    pop_until(q, &s, s.n + 5);
    assert_int_equal(s.last, N + 4);
    ht_rxq_free(q);
    lcm_destroy(lcm);
}

/* What is in the socket when the stop is asked for still comes out. */
static void test_stop_drains_the_socket(void **st)
{
    (void)st;
    struct ht_rxq *q;
    char msg[256];
    const struct ht_rxq_cfg c = {.url = g_url, .channels = "Q_.*", .batch_us = 50000}; /* asleep most of the time */
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_OK);
    lcm_t *lcm = lcm_create(g_url);
    uint8_t buf[64];
    struct seen s = {.last = -1};
    assert_int_equal(lcm_publish(lcm, "Q_A", buf, fill(buf, 0, sizeof buf)), 0);
    pop_until(q, &s, 1); /* the thread is now in its 50 ms pause */
    for (int i = 1; i <= 100; i++)
        assert_int_equal(lcm_publish(lcm, "Q_A", buf, fill(buf, (uint32_t)i, sizeof buf)), 0);
    ht_rxq_stop(q);
    while (!ht_rxq_finished(q))
        ht_rxq_pop(q, on_msg, &s, 50);
    ht_rxq_pop(q, on_msg, &s, 0);
    assert_int_equal(s.n, 101);
    assert_int_equal(s.bad_order, 0);
    ht_rxq_free(q);
    lcm_destroy(lcm);
}

/* The logger's socket asks for 4 MiB when its URL names no recv_buf_size: the kernel grants that
 * (doubled, as SO_RCVBUF reads back) or net.core.rmem_max, whichever is less, and never less than
 * its default; a URL's own recv_buf_size wins. */
static long read_sysctl(const char *path)
{
    FILE *f = fopen(path, "r");
    long v = -1;
    if (f) {
        if (fscanf(f, "%ld", &v) != 1)
            v = -1;
        fclose(f);
    }
    return v;
}

static void test_default_receive_buffer(void **st)
{
    (void)st;
    long rmem_max = read_sysctl("/proc/sys/net/core/rmem_max"), rmem_default = read_sysctl("/proc/sys/net/core/rmem_default");
    assert_true(rmem_max > 0 && rmem_default > 0);
    long want = (4L << 20) < rmem_max ? (4L << 20) : rmem_max;
    struct ht_rxq *q;
    char msg[256];
    struct ht_rxq_stats rs;
    char plain[160]; /* g_url without its recv_buf_size option */
    snprintf(plain, sizeof plain, "%s", g_url);
    char *opt = strstr(plain, "&recv_buf_size=");
    assert_non_null(opt);
    *opt = 0;
    const struct ht_rxq_cfg c = {.url = plain, .channels = "Q_.*"};
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_OK);
    ht_rxq_stats(q, &rs);
    print_message("rmem_default %ld, rmem_max %ld: granted %d bytes\n", rmem_default, rmem_max, rs.rx.recv_buf_bytes);
    assert_int_equal(rs.rx.recv_buf_bytes, 2 * want);
    ht_rxq_stop(q);
    ht_rxq_free(q);
    char url[300];
    snprintf(url, sizeof url, "%s&recv_buf_size=65536", plain);
    const struct ht_rxq_cfg c2 = {.url = url, .channels = "Q_.*"};
    assert_int_equal(ht_rxq_start(&q, &c2, msg, sizeof msg), HT_UDPM_OK);
    ht_rxq_stats(q, &rs);
    assert_int_equal(rs.rx.recv_buf_bytes, 2 * 65536);
    ht_rxq_stop(q);
    ht_rxq_free(q);
}

static void test_start_errors(void **st)
{
    (void)st;
    struct ht_rxq *q = NULL;
    char msg[256] = "";
    struct ht_rxq_cfg c = {.url = "tcpq://x", .channels = ".*"};
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_ERR_URL);
    assert_null(q);
    c.url = g_url;
    c.channels = "Q_(";
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_ERR_ARG);
    assert_non_null(strstr(msg, "POSIX"));
    c.channels = ".*";
    c.queue_bytes = 100;
    assert_int_equal(ht_rxq_start(&q, &c, msg, sizeof msg), HT_UDPM_ERR_ARG);
    assert_null(q);
}

int main(void)
{
    const char *port = getenv("HT_RXQ_TEST_PORT");
    /* a socket buffer that holds the 200 kB message, whose fragments liblcm sends back to back */
    snprintf(g_url, sizeof g_url, "udpm://239.255.76.67:%s?ttl=0&recv_buf_size=2097152", port ? port : "7842");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order_contents_sizes),
        cmocka_unit_test(test_full_queue_counted),
        cmocka_unit_test(test_stop_drains_the_socket),
        cmocka_unit_test(test_start_errors),
        cmocka_unit_test(test_default_receive_buffer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
