/* ht_evlog: the LCM event-log format both ways (LCM's own reader reads what
 * we write, we read what it writes), a truncated file, a corrupt stretch. */
#include <lcm/eventlog.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmocka_wrap.h"
#include "ht_evlog.h"

static char g_path[256];

static void write_events(const char *path, int n)
{
    struct ht_evlog *w = ht_evlog_open(path, "w");
    assert_non_null(w);
    for (int i = 0; i < n; i++) {
        char chan[32], data[64];
        snprintf(chan, sizeof chan, "CH_%d", i % 3);
        memset(data, i & 0xFF, sizeof data);
        assert_int_equal(ht_evlog_write(w, 1000 + i, chan, data, 10 + i % 40), 0);
    }
    assert_int_equal(ht_evlog_close(w), 0);
}

static int read_all(const char *path, int *truncated, int64_t *resyncs)
{
    struct ht_evlog *r = ht_evlog_open(path, "r");
    assert_non_null(r);
    struct ht_evlog_event ev;
    int n = 0, rc;
    while ((rc = ht_evlog_read(r, &ev)) == 1) {
        int i = (int)(ev.timestamp - 1000);
        char chan[32];
        snprintf(chan, sizeof chan, "CH_%d", i % 3);
        assert_string_equal(ev.channel, chan);
        assert_int_equal(ev.datalen, 10 + i % 40);
        assert_int_equal(((const unsigned char *)ev.data)[ev.datalen - 1], i & 0xFF);
        n++;
    }
    assert_int_equal(rc, 0);
    *truncated = r->truncated;
    *resyncs = r->n_resyncs;
    ht_evlog_close(r);
    return n;
}

static void test_lcm_compatible(void **st)
{
    (void)st;
    write_events(g_path, 500);
    lcm_eventlog_t *l = lcm_eventlog_create(g_path, "r");
    assert_non_null(l);
    int n = 0;
    lcm_eventlog_event_t *ev;
    while ((ev = lcm_eventlog_read_next_event(l))) {
        assert_true(ev->timestamp == 1000 + n && ev->eventnum == n);
        lcm_eventlog_free_event(ev);
        n++;
    }
    lcm_eventlog_destroy(l);
    assert_int_equal(n, 500);
    /* and ours reads what LCM writes */
    lcm_eventlog_t *w = lcm_eventlog_create(g_path, "w");
    for (int i = 0; i < 100; i++) {
        char chan[32], data[64];
        snprintf(chan, sizeof chan, "CH_%d", i % 3);
        memset(data, i & 0xFF, sizeof data);
        lcm_eventlog_event_t e = {0};
        e.timestamp = 1000 + i;
        e.channellen = (int32_t)strlen(chan);
        e.channel = chan;
        e.datalen = 10 + i % 40;
        e.data = data;
        assert_int_equal(lcm_eventlog_write_event(w, &e), 0);
    }
    lcm_eventlog_destroy(w);
    int tr;
    int64_t rs;
    assert_int_equal(read_all(g_path, &tr, &rs), 100);
    assert_false(tr);
}

static void test_truncated_and_corrupt(void **st)
{
    (void)st;
    write_events(g_path, 300);
    FILE *f = fopen(g_path, "rb");
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    rewind(f);
    unsigned char *buf = malloc((size_t)size);
    assert_int_equal(fread(buf, 1, (size_t)size, f), (size_t)size);
    fclose(f);
    /* offset of record 150: walk the lengths */
    long off = 0;
    for (int i = 0; i < 150; i++) {
        long clen = (long)buf[off + 20] << 24 | buf[off + 21] << 16 | buf[off + 22] << 8 | buf[off + 23];
        long dlen = (long)buf[off + 24] << 24 | buf[off + 25] << 16 | buf[off + 26] << 8 | buf[off + 27];
        off += 28 + clen + dlen;
    }
    /* a corrupt stretch between records (with a false magic in it), then the last record cut short */
    f = fopen(g_path, "wb");
    fwrite(buf, 1, (size_t)off, f);
    const unsigned char garbage[] = {0x13, 0x37, 0xED, 0xA1, 0xDA, 0x01, 0xFF, 0xFF, 0xFF, 0xFF, 0x42, 0x42, 0x42};
    fwrite(garbage, 1, sizeof garbage, f);
    fwrite(buf + off, 1, (size_t)(size - off - 7), f);
    fclose(f);
    free(buf);
    int tr;
    int64_t rs;
    assert_int_equal(read_all(g_path, &tr, &rs), 299); /* every intact record, none invented */
    assert_true(tr);
    assert_true(rs >= 1);
}

static int teardown(void **st)
{
    (void)st;
    unlink(g_path);
    return 0;
}

int main(void)
{
    snprintf(g_path, sizeof g_path, "/tmp/ht-evlog-test-%d.lcm", (int)getpid());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lcm_compatible),
        cmocka_unit_test(test_truncated_and_corrupt),
    };
    return cmocka_run_group_tests_name("evlog", tests, NULL, teardown);
}
