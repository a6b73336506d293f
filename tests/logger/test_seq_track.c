/* logger/seq_track: the loss on the bus counted from a stream's seqs. Which bugs: a reordered
 * pair counted as two losses (the old rule: last = seq whatever its order), a late datagram that
 * does not close its gap, a repeat counted, a forged seq of last + 10^15 adding 10^15 losses,
 * int64 overflow near the limits (UBSan), a restart from 0 counted as a loss, a late seq from
 * before the stream began closing a gap never counted. */
#include "cmocka_wrap.h"

#include <stdint.h>

#include "seq_track.h"

static int64_t push_all(struct ht_seq_track *t, const int64_t *seqs, int n)
{
    int64_t gaps = 0;
    for (int i = 0; i < n; i++)
        gaps += ht_seq_track_push(t, seqs[i]);
    return gaps;
}

static void test_in_order_and_skips(void **state)
{
    (void)state;
    struct ht_seq_track t = {0};
    const int64_t s[] = {10, 11, 12, 15, 16, 20};
    assert_int_equal(push_all(&t, s, 6), 2 + 3);
    assert_int_equal(t.n_restarts, 0);
}

static void test_reordered_closes_its_gap(void **state)
{
    (void)state;
    struct ht_seq_track t = {0};
    const int64_t s[] = {5, 7, 6, 8};
    assert_int_equal(push_all(&t, s, 4), 0);
    /* a loss that stays a loss, and one that arrives 63 behind (still in the window) */
    struct ht_seq_track u = {0};
    int64_t gaps = 0;
    for (int64_t k = 0; k < 200; k++)
        if (k != 50 && k != 120)
            gaps += ht_seq_track_push(&u, k);
    assert_int_equal(gaps, 2);
    gaps += ht_seq_track_push(&u, 120); /* 79 behind 199: out of the window, held */
    for (int64_t k = 200; k < 210; k++)  /* the stream goes on: it was a straggler, ignored */
        gaps += ht_seq_track_push(&u, k);
    assert_int_equal(gaps, 2);
    assert_int_equal(u.n_restarts, 0);
    struct ht_seq_track w = {0};
    gaps = 0;
    for (int64_t k = 0; k < 100; k++)
        if (k != 36)
            gaps += ht_seq_track_push(&w, k);
    assert_int_equal(gaps, 1);
    gaps += ht_seq_track_push(&w, 36); /* 63 behind 99 */
    assert_int_equal(gaps, 0);
    assert_int_equal(w.n_restarts, 0);
}

static void test_repeats(void **state)
{
    (void)state;
    struct ht_seq_track t = {0};
    const int64_t s[] = {1, 2, 2, 3, 1, 5, 4, 4, 5};
    assert_int_equal(push_all(&t, s, 9), 0);
}

static void test_before_the_start(void **state)
{
    (void)state;
    struct ht_seq_track t = {0};
    const int64_t s[] = {100, 99, 101}; /* 99 came before the stream began: nothing to close */
    assert_int_equal(push_all(&t, s, 3), 0);
}

static void test_forged_and_restarts(void **state)
{
    (void)state;
    struct ht_seq_track t = {0};
    int64_t gaps = 0;
    for (int64_t k = 0; k < 1000; k++)
        gaps += ht_seq_track_push(&t, k);
    gaps += ht_seq_track_push(&t, 999 + 1000000000000000LL); /* from another host */
    for (int64_t k = 1000; k < 1010; k++)
        gaps += ht_seq_track_push(&t, k);
    assert_int_equal(gaps, 0);
    assert_int_equal(t.n_restarts, 0);
    gaps += ht_seq_track_push(&t, 0); /* the publisher restarted: held, then confirmed */
    gaps += ht_seq_track_push(&t, 1);
    gaps += ht_seq_track_push(&t, 3);
    assert_int_equal(gaps, 1);
    assert_int_equal(t.n_restarts, 1);
    gaps += ht_seq_track_push(&t, -1000);   /* two jumps in a row: the second is held, */
    gaps += ht_seq_track_push(&t, 5000000); /* the first forgotten */
    gaps += ht_seq_track_push(&t, 5000003); /* confirmed, two lost after it */
    assert_int_equal(gaps, 1 + 2);
    assert_int_equal(t.n_restarts, 2);
    /* the limits: no overflow, nothing counted */
    struct ht_seq_track u = {0};
    const int64_t lim[] = {INT64_MAX, INT64_MIN, INT64_MAX - 1, INT64_MAX, INT64_MIN, INT64_MIN + 2, 0};
    assert_int_equal(push_all(&u, lim, 7), 1); /* INT64_MIN + 2 after INT64_MIN: one skipped */
    /* the largest forward jump still a loss, once the next seq confirms it */
    struct ht_seq_track v = {0};
    ht_seq_track_push(&v, 5);
    assert_int_equal(ht_seq_track_push(&v, 5 + HT_SEQ_MAX_JUMP), 0); /* held */
    assert_int_equal(ht_seq_track_push(&v, 6 + HT_SEQ_MAX_JUMP), HT_SEQ_MAX_JUMP - 1);
    assert_int_equal(ht_seq_track_push(&v, 6 + 2 * HT_SEQ_MAX_JUMP + 10), 0); /* beyond: a restart */
    assert_int_equal(ht_seq_track_push(&v, 6 + 2 * HT_SEQ_MAX_JUMP + 12), 1);
    assert_int_equal(v.n_restarts, 1);
}

static void test_jumps_held(void **state)
{
    (void)state;
    /* one stray datagram far ahead: nothing counted (it would have been 499,900 losses) */
    struct ht_seq_track t = {0};
    int64_t gaps = 0;
    for (int64_t k = 0; k < 100; k++)
        gaps += ht_seq_track_push(&t, k);
    gaps += ht_seq_track_push(&t, 500000);
    for (int64_t k = 100; k < 110; k++)
        gaps += ht_seq_track_push(&t, k);
    assert_int_equal(gaps, 0);
    assert_int_equal(t.n_restarts, 0);
    /* a real loss of 200: counted when the next seq confirms it */
    gaps += ht_seq_track_push(&t, 310);
    assert_int_equal(gaps, 0);
    gaps += ht_seq_track_push(&t, 311);
    assert_int_equal(gaps, 200);
    /* a restart confirmed 64 later (the largest step a confirmation takes: no shift by 64, UBSan) */
    struct ht_seq_track u = {0};
    for (int64_t k = 0; k <= 1000; k++)
        ht_seq_track_push(&u, k);
    assert_int_equal(ht_seq_track_push(&u, 0), 0);
    assert_int_equal(ht_seq_track_push(&u, HT_SEQ_WINDOW), HT_SEQ_WINDOW - 1);
    assert_int_equal(ht_seq_track_push(&u, 5), -1); /* late, inside the window: closes its gap */
    assert_int_equal(u.n_restarts, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_in_order_and_skips),  cmocka_unit_test(test_reordered_closes_its_gap),
        cmocka_unit_test(test_repeats),             cmocka_unit_test(test_before_the_start),
        cmocka_unit_test(test_forged_and_restarts), cmocka_unit_test(test_jumps_held),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
