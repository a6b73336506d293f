/* ht_udpm against liblcm over real UDP multicast (needs a multicast route;
 * ctest runs it in the test namespace): liblcm publishes, ht_udpm_rx
 * receives; ht_udpm_tx publishes, liblcm receives. Port from HT_UDPM_TEST_PORT. */
#include "cmocka_wrap.h"

#include <arpa/inet.h>
#include <lcm/lcm.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ht_imu_t.h"
#include "ht_time.h"
#include "ht_udpm.h"

static char g_url[128];

struct got {
    int n;
    int64_t seq_sum;
    char last_channel[64];
};

static void on_dgram(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    struct got *g = user;
    (void)recv_utime;
    ht_imu_t m;
    assert_true(ht_imu_t_decode(data, 0, (int)len, &m) >= 0);
    g->n++;
    g->seq_sum += m.seq;
    snprintf(g->last_channel, sizeof g->last_channel, "%s", channel);
    ht_imu_t_decode_cleanup(&m);
}

/* Drains rx until want messages arrived or 2 s passed. */
static void drain_until(struct ht_udpm_rx *rx, const struct got *g, int want)
{
    int64_t t0 = ht_mono_us();
    while (g->n < want && ht_mono_us() - t0 < 2000000) {
        struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
        if (poll(&p, 1, 50) > 0)
            assert_true(ht_udpm_rx_drain(rx) >= 0);
    }
}

/* Drains rx until *counter (a field of *s, the stats read after each drain) reaches want, or 1 s passed. */
static void drain_until_stat(struct ht_udpm_rx *rx, struct ht_udpm_rx_stats *s, const int64_t *counter, int64_t want)
{
    int64_t t0 = ht_mono_us();
    do {
        ht_udpm_rx_drain(rx);
        ht_udpm_rx_stats(rx, s);
    } while (*counter < want && ht_mono_us() - t0 < 1000000);
}

/* A liblcm publisher and an ht_udpm receiver on pattern, delivering into g. */
static lcm_t *open_pair(const char *pattern, struct got *g, struct ht_udpm_rx **rx)
{
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    char msg[256];
    assert_int_equal(ht_udpm_rx_open(rx, g_url, pattern, on_dgram, g, msg, sizeof msg), HT_UDPM_OK);
    return lcm;
}

static void test_liblcm_to_rx(void **st)
{
    (void)st;
    struct got g = {0};
    struct ht_udpm_rx *rx;
    lcm_t *lcm = open_pair("IMU_.*", &g, &rx);
    ht_imu_t m = {0};
    m.sensor = "HAND";
    m.device_utime = -1;
    const int N = 200;
    for (int i = 0; i < N; i++) {
        m.seq = i;
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
        assert_int_equal(ht_imu_t_publish(lcm, "ORIENT_HAND", &m), 0); /* another channel: dropped by the kernel */
    }
    drain_until(rx, &g, N);
    /* liblcm on Linux sends up to 65,499 bytes as one LC02 datagram: this one is over the
     * receiver's 4 KiB slot (counted as truncated); and above that in LC03 fragments (counted).
     * One at a time: the socket's default buffer holds one 64 KiB datagram, not many. */
    static uint8_t big[5000], huge[100000];
    struct ht_udpm_rx_stats s;
    assert_int_equal(lcm_publish(lcm, "IMU_BIG", big, sizeof big), 0);
    drain_until_stat(rx, &s, &s.truncated, 1);
    assert_int_equal(lcm_publish(lcm, "IMU_HUGE", huge, sizeof huge), 0);
    drain_until_stat(rx, &s, &s.fragments, 2);
    m.seq = N;
    assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
    drain_until(rx, &g, N + 1);
    ht_udpm_rx_stats(rx, &s);
    if (s.truncated != 1 || s.fragments != 2)
        fail_msg("fragments %lld (want 2), truncated %lld (want 1), bad %lld, datagrams %lld", (long long)s.fragments,
                 (long long)s.truncated, (long long)s.bad, (long long)s.datagrams);
    assert_int_equal(g.n, N + 1);
    assert_int_equal(g.seq_sum, (int64_t)N * (N + 1) / 2);
    assert_string_equal(g.last_channel, "IMU_HAND");
    assert_int_equal(s.messages, N + 1);
    assert_int_equal(s.kernel_filter, 1);
    assert_int_equal(s.other, 0);        /* ORIENT_HAND never reached the socket */
    assert_int_equal(s.bad, 0);
    assert_true(s.reads <= s.datagrams); /* batched reads */
    ht_udpm_rx_close(rx);
    lcm_destroy(lcm);
}

/* A regex that is not a plain prefix: matched in user space, the rest counted as other. */
static void test_regex_subscription(void **st)
{
    (void)st;
    struct got g = {0};
    struct ht_udpm_rx *rx;
    lcm_t *lcm = open_pair("IMU_(HAND|INDEX)", &g, &rx);
    ht_imu_t m = {0};
    m.sensor = "X";
    for (int i = 0; i < 10; i++) {
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_HANDX", &m), 0); /* anchored: not a match */
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_INDEX", &m), 0);
    }
    drain_until(rx, &g, 20);
    struct ht_udpm_rx_stats s;
    drain_until_stat(rx, &s, &s.other, 10); /* let the non-matching ones arrive too */
    assert_int_equal(g.n, 20);
    assert_int_equal(s.kernel_filter, 0); /* not a prefix pattern */
    assert_int_equal(s.other, 10);
    ht_udpm_rx_close(rx);
    lcm_destroy(lcm);
}

/* With the logger's options: liblcm's large messages (one 60 kB LC02 datagram, a
 * 300 kB LC03 message) arrive whole, with the kernel's receive time. */
struct big_got {
    int n;
    uint32_t len[4];
    int intact[4];
    int64_t utime[4];
};

static void on_big(const char *channel, const uint8_t *data, uint32_t len, int64_t recv_utime, void *user)
{
    struct big_got *g = user;
    (void)channel;
    if (g->n >= 4)
        return;
    int ok = 1;
    for (uint32_t i = 0; i < len && ok; i++)
        ok = data[i] == (uint8_t)(i * 13 + len);
    g->len[g->n] = len;
    g->intact[g->n] = ok;
    g->utime[g->n++] = recv_utime;
}

static void test_large_messages_with_logger_options(void **st)
{
    (void)st;
    /* a socket buffer that holds a 300 kB message (liblcm sends its fragments back to back) */
    char url[160];
    snprintf(url, sizeof url, "%s&recv_buf_size=2097152", g_url);
    const struct ht_udpm_rx_opts o = {.max_datagram = 65536, .reassemble = 1, .timestamps = 1};
    struct ht_udpm_rx *rx;
    struct big_got g = {0};
    char msg[256];
    assert_int_equal(ht_udpm_rx_open_opts(&rx, url, "BIG_.*", &o, on_big, &g, msg, sizeof msg), HT_UDPM_OK);
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    static const uint32_t sizes[] = {60000, 300000, 10};
    static uint8_t buf[300000];
    for (int k = 0; k < 3; k++) {
        for (uint32_t i = 0; i < sizes[k]; i++)
            buf[i] = (uint8_t)(i * 13 + sizes[k]);
        assert_int_equal(lcm_publish(lcm, "BIG_X", buf, sizes[k]), 0);
        int64_t t0 = ht_mono_us();
        while (g.n < k + 1 && ht_mono_us() - t0 < 2000000) {
            struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
            if (poll(&p, 1, 50) > 0)
                assert_true(ht_udpm_rx_drain(rx) >= 0);
        }
        assert_int_equal(g.n, k + 1);
        assert_int_equal(g.len[k], sizes[k]);
        assert_true(g.intact[k]);
        int64_t now = ht_now_us();
        if (g.utime[k] > now || g.utime[k] < now - 2000000)
            fail_msg("receive time %lld, now %lld", (long long)g.utime[k], (long long)now);
    }
    struct ht_udpm_rx_stats s;
    ht_udpm_rx_stats(rx, &s);
    assert_int_equal(s.truncated, 0);
    assert_int_equal(s.bad, 0);
    assert_int_equal(s.kernel_dropped, 0);
    assert_int_equal(s.reasm.completed, 1);
    assert_true(s.fragments > 4);
    assert_int_equal(s.kernel_filter, 0); /* with the drop count on, the kernel keeps every channel */
    ht_udpm_rx_close(rx);
    lcm_destroy(lcm);
}

struct lcm_got {
    int n;
    int64_t seq_sum;
    int64_t last_seq[3];
    int out_of_order;
};

static void on_lcm_imu(const lcm_recv_buf_t *rbuf, const char *chan, const ht_imu_t *m, void *user)
{
    (void)rbuf;
    assert_string_equal(chan, "IMU_TX");
    assert_string_equal(m->sensor, "TX");
    struct lcm_got *g = user;
    g->n++;
    g->seq_sum += m->seq;
}

static void test_tx_to_liblcm(void **st)
{
    (void)st;
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    struct lcm_got g = {0};
    ht_imu_t_subscription_t *sub = ht_imu_t_subscribe(lcm, "IMU_TX", on_lcm_imu, &g);
    ht_imu_t_subscription_set_queue_capacity(sub, 1000);
    struct ht_udpm_tx *tx;
    char msg[256];
    assert_int_equal(ht_udpm_tx_open(&tx, g_url, msg, sizeof msg), HT_UDPM_OK);
    const int N = 150; /* more than one sendmmsg batch */
    ht_imu_t m = {0};
    m.sensor = "TX";
    for (int i = 0; i < N; i++) {
        uint8_t buf[512];
        m.seq = i;
        int len = ht_imu_t_encode(buf, 0, (int)sizeof buf, &m);
        assert_true(len > 0);
        assert_int_equal(ht_udpm_tx_queue(tx, "IMU_TX", buf, (size_t)len), HT_UDPM_OK);
    }
    assert_int_equal(ht_udpm_tx_flush(tx), HT_UDPM_OK);
    static uint8_t big[2000];
    assert_int_equal(ht_udpm_tx_queue(tx, "IMU_TX", big, sizeof big), HT_UDPM_ERR_SIZE); /* caller uses liblcm */
    int64_t t0 = ht_mono_us();
    while (g.n < N && ht_mono_us() - t0 < 2000000)
        lcm_handle_timeout(lcm, 50);
    assert_int_equal(g.n, N);
    assert_int_equal(g.seq_sum, (int64_t)N * (N - 1) / 2);
    struct ht_udpm_tx_stats s;
    ht_udpm_tx_stats(tx, &s);
    assert_int_equal(s.sent, N);
    assert_int_equal(s.failed, 0);
    assert_true(s.writes < N); /* batched */
    ht_udpm_tx_close(tx);
    ht_imu_t_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
}

/* Datagrams from anyone on the group that are not LCM: counted as bad, nothing delivered, the
 * next real message still arrives. */
/* Datagrams of three sizes queued interleaved: sent as segmented writes where the
 * kernel takes them, received by liblcm one by one, each channel in order. */
static void on_lcm_mixed(const lcm_recv_buf_t *rbuf, const char *chan, const ht_imu_t *m, void *user)
{
    (void)rbuf;
    struct lcm_got *g = user;
    int k = (int)strlen(chan) - (int)strlen("IMU_A");
    assert_true(k >= 0 && k < 3);
    assert_int_equal(strlen(m->sensor), (size_t)k + 1);
    g->out_of_order += m->seq != g->last_seq[k] + 1;
    g->last_seq[k] = m->seq;
    g->n++;
}

/* refuse_gso: the kernel refuses UDP_SEGMENT on a socket without UDP checksums (EINVAL), as
 * it does on a device without checksum offload (EIO): everything must still arrive, in order. */
static void tx_mixed_sizes(int refuse_gso)
{
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    struct lcm_got g = {.last_seq = {-1, -1, -1}};
    ht_imu_t_subscription_t *sub = ht_imu_t_subscribe(lcm, "IMU_A+", on_lcm_mixed, &g);
    ht_imu_t_subscription_set_queue_capacity(sub, 1000);
    struct ht_udpm_tx *tx;
    char msg[256];
    assert_int_equal(ht_udpm_tx_open(&tx, g_url, msg, sizeof msg), HT_UDPM_OK);
    int one = 1;
    if (refuse_gso)
        assert_int_equal(setsockopt(ht_udpm_tx_fd(tx), SOL_SOCKET, SO_NO_CHECK, &one, sizeof one), 0);
    static const char *chans[] = {"IMU_A", "IMU_AA", "IMU_AAA"}, *names[] = {"A", "AA", "AAA"};
    const int per = 70; /* 210 datagrams: several batches, groups longer than one batch's share */
    for (int i = 0; i < per; i++) {
        for (int k = 0; k < 3; k++) {
            ht_imu_t m = {0};
            m.sensor = (char *)names[k];
            m.seq = i;
            uint8_t buf[512];
            int len = ht_imu_t_encode(buf, 0, (int)sizeof buf, &m);
            assert_int_equal(ht_udpm_tx_queue(tx, chans[k], buf, (size_t)len), HT_UDPM_OK);
        }
        if (i % 20 == 19)
            assert_int_equal(ht_udpm_tx_flush(tx), HT_UDPM_OK);
    }
    assert_int_equal(ht_udpm_tx_flush(tx), HT_UDPM_OK);
    int64_t t0 = ht_mono_us();
    while (g.n < 3 * per && ht_mono_us() - t0 < 2000000)
        lcm_handle_timeout(lcm, 50);
    struct ht_udpm_tx_stats s;
    ht_udpm_tx_stats(tx, &s);
    if (g.n != 3 * per)
        fail_msg("liblcm received %d of %d; sent %lld, refused %lld, %lld writes (%lld segmented)%s", g.n, 3 * per,
                 (long long)s.sent, (long long)s.failed, (long long)s.writes, (long long)s.gso_writes,
                 s.gso_refused ? ", segmentation refused" : "");
    assert_int_equal(g.out_of_order, 0);
    assert_int_equal(s.sent, 3 * per);
    assert_int_equal(s.failed, 0);
    if (refuse_gso) {
        assert_int_equal(s.gso_refused, 1);
        assert_int_equal(s.gso_writes, 0);
    } else if (!s.gso_refused) {
        assert_true(s.gso_writes > 0 && s.writes < 10);
    } else {
        print_message("the kernel refused UDP_SEGMENT: sent one datagram per message\n");
    }
    ht_udpm_tx_close(tx);
    ht_imu_t_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
}

static void test_tx_mixed_sizes_to_liblcm(void **st)
{
    (void)st;
    tx_mixed_sizes(0);
}

static void test_tx_segmentation_refused(void **st)
{
    (void)st;
    tx_mixed_sizes(1);
}

static void test_junk_counted(void **st)
{
    (void)st;
    struct got g = {0};
    struct ht_udpm_rx *rx;
    lcm_t *lcm = open_pair("IMU_.*", &g, &rx);
    struct ht_udpm_url u;
    assert_int_equal(ht_udpm_parse_url(g_url, &u, NULL, 0), HT_UDPM_OK);
    int fd = socket(AF_INET, SOCK_DGRAM, 0);
    assert_true(fd >= 0);
    struct sockaddr_in d = {.sin_family = AF_INET, .sin_port = htons(u.port)};
    memcpy(&d.sin_addr, u.group, 4);
    unsigned char ttl = 0;
    setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    static const struct {
        const char *b;
        size_t n;
    } junk[] = {{"garbage", 7}, {"LC02", 4}, {"LC02\0\0\0\1IMU_unterminated", 24}, {"LC03short", 9}, {"", 0}};
    for (int i = 0; i < 5; i++)
        assert_int_equal(sendto(fd, junk[i].b, junk[i].n, 0, (struct sockaddr *)&d, sizeof d), (ssize_t)junk[i].n);
    close(fd);
    ht_imu_t m = {0};
    m.sensor = "HAND";
    assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
    drain_until(rx, &g, 1);
    struct ht_udpm_rx_stats s;
    ht_udpm_rx_stats(rx, &s);
    assert_int_equal(g.n, 1);
    assert_int_equal(s.bad, 5);
    ht_udpm_rx_close(rx);
    lcm_destroy(lcm);
}

/* opts.count_drops: the kernel's drops for a full socket buffer are counted (SO_RXQ_OVFL), and only they:
 * the kernel's channel filter is off (its drops would be in the same count), the other channel counted
 * as other. A flood into a small buffer: every datagram sent is delivered, other, or dropped. Catches a
 * drop count that stays 0 (the option not set) or that includes the filtered channels. */
static void test_count_drops(void **st)
{
    (void)st;
    char url[160], msg[256];
    snprintf(url, sizeof url, "%s&recv_buf_size=16384", g_url);
    struct got g = {0}, g2 = {0};
    struct ht_udpm_rx *rx, *plain;
    const struct ht_udpm_rx_opts o = {.count_drops = 1};
    assert_int_equal(ht_udpm_rx_open_opts(&rx, url, "IMU_.*", &o, on_dgram, &g, msg, sizeof msg), HT_UDPM_OK);
    assert_int_equal(ht_udpm_rx_open(&plain, url, "IMU_.*", on_dgram, &g2, msg, sizeof msg), HT_UDPM_OK);
    lcm_t *lcm = lcm_create(g_url);
    assert_non_null(lcm);
    ht_imu_t m = {0};
    m.sensor = "HAND";
    m.device_utime = -1;
    const int N = 2000;
    for (int i = 0; i < N; i++) { /* nobody reads meanwhile: the 16 KiB buffers overflow */
        m.seq = i;
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
        assert_int_equal(ht_imu_t_publish(lcm, "ORIENT_HAND", &m), 0);
    }
    struct ht_udpm_rx_stats s, p;
    drain_until_stat(rx, &s, &s.datagrams, 1);
    drain_until_stat(plain, &p, &p.datagrams, 1);
    while (ht_udpm_rx_drain(rx) > 0 || ht_udpm_rx_drain(plain) > 0)
        ;
    assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0); /* its control message carries the total */
    drain_until(rx, &g, g.n + 1);
    ht_udpm_rx_stats(rx, &s);
    ht_udpm_rx_stats(plain, &p);
    assert_int_equal(s.drops_counted, 1);
    assert_int_equal(s.kernel_filter, 0);
    if (s.kernel_dropped == 0 || s.messages + s.other + s.kernel_dropped != 2 * N + 1)
        fail_msg("%lld delivered + %lld other + %lld dropped by the kernel != %d sent", (long long)s.messages,
                 (long long)s.other, (long long)s.kernel_dropped, 2 * N + 1);
    assert_int_equal(s.messages, g.n);
    assert_int_equal(p.drops_counted, 0);
    assert_int_equal(p.kernel_dropped, 0);
    assert_int_equal(p.kernel_filter, 1);
    ht_udpm_rx_close(rx);
    ht_udpm_rx_close(plain);
    lcm_destroy(lcm);
}

/* ht_udpm_rx_discard: a stopping process's backlog read unprocessed and counted, none handed over.
 * Catches a backlog that vanishes uncounted, or one that is processed after all. */
static void test_discard_counted(void **st)
{
    (void)st;
    struct got g = {0};
    struct ht_udpm_rx *rx;
    lcm_t *lcm = open_pair("IMU_.*", &g, &rx);
    ht_imu_t m = {0};
    m.sensor = "HAND";
    m.device_utime = -1;
    const int N = 100;
    for (int i = 0; i < N; i++)
        assert_int_equal(ht_imu_t_publish(lcm, "IMU_HAND", &m), 0);
    struct pollfd p = {.fd = ht_udpm_rx_fd(rx), .events = POLLIN};
    assert_int_equal(poll(&p, 1, 2000), 1);
    int64_t n = 0;
    for (int64_t t0 = ht_mono_us(); n < N && ht_mono_us() - t0 < 2000000;)
        n += ht_udpm_rx_discard(rx);
    struct ht_udpm_rx_stats s;
    ht_udpm_rx_stats(rx, &s);
    assert_int_equal(n, N);
    assert_int_equal(s.discarded, N);
    assert_int_equal(g.n, 0);
    assert_int_equal(s.datagrams, 0);
    assert_int_equal(ht_udpm_rx_discard(rx), 0);
    ht_udpm_rx_close(rx);
    lcm_destroy(lcm);
}

static void test_open_errors(void **st)
{
    (void)st;
    struct ht_udpm_rx *rx;
    struct ht_udpm_tx *tx;
    char msg[256] = "";
    struct got g = {0};
    assert_int_equal(ht_udpm_rx_open(&rx, "file:///tmp/x", "IMU_.*", on_dgram, &g, msg, sizeof msg), HT_UDPM_ERR_URL);
    assert_non_null(strstr(msg, "not a udpm"));
    assert_int_equal(ht_udpm_rx_open(&rx, g_url, "IMU_(", on_dgram, &g, msg, sizeof msg), HT_UDPM_ERR_ARG);
    assert_non_null(strstr(msg, "bad channel pattern"));
    assert_int_equal(ht_udpm_tx_open(&tx, "udpm://1.2.3.4:7667", msg, sizeof msg), HT_UDPM_ERR_URL);
}

int main(void)
{
    const char *port = getenv("HT_UDPM_TEST_PORT");
    snprintf(g_url, sizeof g_url, "udpm://239.255.76.67:%s?ttl=0", port ? port : "7841");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_liblcm_to_rx),
        cmocka_unit_test(test_regex_subscription),
        cmocka_unit_test(test_tx_to_liblcm),
        cmocka_unit_test(test_tx_mixed_sizes_to_liblcm),
        cmocka_unit_test(test_tx_segmentation_refused),
        cmocka_unit_test(test_large_messages_with_logger_options),
        cmocka_unit_test(test_junk_counted),
        cmocka_unit_test(test_count_drops),
        cmocka_unit_test(test_discard_counted),
        cmocka_unit_test(test_open_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
