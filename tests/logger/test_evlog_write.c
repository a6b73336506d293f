/* ht_evlog's writer: the buffer it asks for is the one it writes with (every
 * pwrite(2) seen through the linker's --wrap), a write that fails part-way
 * (disk full) leaves only whole records in the file and the rest buffered,
 * writing resumes where it stopped, and "x" never overwrites a file. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmocka_wrap.h"
#include "ht_evlog.h"

ssize_t __real_pwrite(int fd, const void *buf, size_t n, off_t off);
ssize_t __wrap_pwrite(int fd, const void *buf, size_t n, off_t off);

static long g_calls;
static size_t g_min_size = (size_t)-1, g_bytes;
static long long g_budget = -1; /* bytes the "disk" still takes; -1: unlimited */

ssize_t __wrap_pwrite(int fd, const void *buf, size_t n, off_t off)
{
    g_calls++;
    if (n < g_min_size)
        g_min_size = n;
    if (g_budget == 0) {
        errno = ENOSPC;
        return -1;
    }
    if (g_budget > 0 && (long long)n > g_budget)
        n = (size_t)g_budget; /* a short write, as the kernel does when the disk fills */
    ssize_t k = __real_pwrite(fd, buf, n, off);
    if (k > 0) {
        g_bytes += (size_t)k;
        if (g_budget > 0)
            g_budget -= k;
    }
    return k;
}

static char g_path[256];

static int64_t file_size(void)
{
    struct stat st;
    assert_int_equal(stat(g_path, &st), 0);
    return (int64_t)st.st_size;
}

/* Reads the file back: every record whole and in order (payload = its index), returns how many. */
static int64_t read_back(int64_t *bytes_skipped, int *truncated)
{
    struct ht_evlog *r = ht_evlog_open(g_path, "r");
    assert_non_null(r);
    struct ht_evlog_event ev;
    int64_t n = 0;
    while (ht_evlog_read(r, &ev) == 1) {
        assert_int_equal(ev.timestamp, n);
        assert_int_equal(ev.datalen, 100);
        int64_t v;
        memcpy(&v, ev.data, sizeof v);
        assert_int_equal(v, n);
        n++;
    }
    *bytes_skipped = r->bytes_skipped;
    *truncated = r->truncated;
    ht_evlog_close(r);
    return n;
}

static int put(struct ht_evlog *w, int64_t i)
{
    unsigned char d[100] = {0};
    memcpy(d, &i, sizeof i);
    return ht_evlog_write(w, i, "IMU_T0", d, (int32_t)sizeof d);
}

#define REC (28 + 6 + 100)
#define MIB (1 << 20) /* the write size promised (HT_EVLOG_WBUF), as a literal: smaller writes fail the test */

static void test_writes_are_the_buffer_size(void **st)
{
    (void)st;
    unlink(g_path);
    g_calls = 0, g_bytes = 0, g_min_size = (size_t)-1, g_budget = -1;
    struct ht_evlog *w = ht_evlog_open(g_path, "w");
    assert_non_null(w);
    const int64_t n = 3 * (MIB / REC) + 17; /* three full buffers and a bit */
    for (int64_t i = 0; i < n; i++)
        assert_int_equal(put(w, i), 0);
    /* three writes so far, each a full buffer of whole records */
    assert_int_equal(g_calls, 3);
    assert_true(g_min_size >= MIB - REC);
    assert_int_equal(w->n_written + w->n_buffered, n);
    assert_int_equal(w->bytes_written, (int64_t)g_bytes);
    assert_int_equal(ht_evlog_close(w), 0);
    assert_int_equal(g_calls, 4);
    assert_int_equal((int64_t)g_bytes, n * REC);
    assert_int_equal(file_size(), n * REC);
    int64_t skipped;
    int trunc;
    assert_int_equal(read_back(&skipped, &trunc), n);
    assert_int_equal(trunc, 0);
}

static void test_disk_full_keeps_whole_records_and_resumes(void **st)
{
    (void)st;
    unlink(g_path);
    g_calls = 0, g_bytes = 0, g_budget = -1;
    struct ht_evlog *w = ht_evlog_open(g_path, "w");
    assert_non_null(w);
    for (int64_t i = 0; i < 1000; i++)
        assert_int_equal(put(w, i), 0);
    g_budget = 500 * REC + 57; /* the disk fills in the middle of record 500 */
    assert_int_equal(ht_evlog_flush(w), -1);
    assert_int_equal(errno, ENOSPC);
    assert_int_equal(w->write_errno, ENOSPC);
    /* the partial record was cut off: the file holds records 0..499, whole */
    assert_int_equal(w->n_written, 500);
    assert_int_equal(w->n_buffered, 500);
    assert_int_equal(w->bytes_written, 500 * REC);
    assert_int_equal(file_size(), 500 * REC);
    int64_t skipped;
    int trunc;
    assert_int_equal(read_back(&skipped, &trunc), 500);
    assert_int_equal(trunc, 0);
    assert_int_equal(skipped, 0);
    /* records are taken until the buffer is full, then refused without a write per record */
    int64_t i = 1000, refused = 0;
    long calls = g_calls;
    for (; i < 1000 + (int64_t)(MIB / REC) + 100; i++)
        if (put(w, i - refused) != 0) {
            assert_int_equal(errno, ENOSPC);
            refused++;
        }
    assert_true(refused > 0);
    assert_int_equal(g_calls, calls);
    int64_t taken = i - refused;
    assert_int_equal(w->n_written + w->n_buffered, taken);
    /* space returns: the next flush writes the rest after record 499, nothing twice */
    g_budget = -1;
    assert_int_equal(ht_evlog_flush(w), 0);
    assert_int_equal(w->write_errno, 0);
    assert_int_equal(w->n_written, taken);
    assert_int_equal(w->n_buffered, 0);
    assert_int_equal(ht_evlog_close(w), 0);
    assert_int_equal(file_size(), taken * REC);
    assert_int_equal(read_back(&skipped, &trunc), taken);
    assert_int_equal(trunc, 0);
    assert_int_equal(skipped, 0);
}

static void test_exclusive_never_overwrites(void **st)
{
    (void)st;
    unlink(g_path);
    g_budget = -1;
    struct ht_evlog *w = ht_evlog_open(g_path, "x");
    assert_non_null(w);
    for (int64_t i = 0; i < 10; i++)
        assert_int_equal(put(w, i), 0);
    assert_int_equal(ht_evlog_close(w), 0);
    errno = 0;
    assert_null(ht_evlog_open(g_path, "x"));
    assert_int_equal(errno, EEXIST);
    assert_int_equal(file_size(), 10 * REC);
}

int main(void)
{
    snprintf(g_path, sizeof g_path, "/tmp/ht-evlog-write-%d.lcm", (int)getpid());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_writes_are_the_buffer_size),
        cmocka_unit_test(test_disk_full_keeps_whole_records_and_resumes),
        cmocka_unit_test(test_exclusive_never_overwrites),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    unlink(g_path);
    return rc;
}
