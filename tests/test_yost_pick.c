/* --port auto: which discovered Yost sensor the driver opens (ht_serial_pick_yost). */
#include <string.h>

#include "cmocka_wrap.h"
#include "yost_serial.h"

static void test_pick(void **st)
{
    (void)st;
    char s[3][64] = {"1234ABCD", "00C0FFEE", ""};
    assert_int_equal(ht_serial_pick_yost(s, 0, NULL), -1);        /* none found */
    assert_int_equal(ht_serial_pick_yost(s, 0, "1234ABCD"), -1);
    assert_int_equal(ht_serial_pick_yost(s, 1, NULL), 0);         /* the only one */
    assert_int_equal(ht_serial_pick_yost(s, 1, ""), 0);
    assert_int_equal(ht_serial_pick_yost(s, 2, NULL), -2);        /* several: must choose */
    assert_int_equal(ht_serial_pick_yost(s, 2, "1234abcd"), 0);   /* case */
    assert_int_equal(ht_serial_pick_yost(s, 2, "0x1234ABCD"), 0); /* 0x prefix */
    assert_int_equal(ht_serial_pick_yost(s, 2, "c0ffee"), 1);     /* leading zeros */
    assert_int_equal(ht_serial_pick_yost(s, 2, "0xC0FFEE"), 1);
    assert_int_equal(ht_serial_pick_yost(s, 2, "1234ABC"), -1);   /* a prefix is not a match */
    assert_int_equal(ht_serial_pick_yost(s, 2, "234ABCD"), -1);
    assert_int_equal(ht_serial_pick_yost(s, 3, "0"), -1);         /* an empty USB serial matches nothing */
    assert_int_equal(ht_serial_pick_yost(s, 1, "C0FFEE"), -1);    /* only among those found */
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_pick)};
    return cmocka_run_group_tests_name("yost_pick", tests, NULL, NULL);
}
