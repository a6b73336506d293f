# Issue 12: hostile bytes for every decoder (items 2) and the filter's sensor table (item 5).
ht_cmocka_test(test_lcm_decode SOURCES ${PROJECT_SOURCE_DIR}/tests/test_lcm_decode.c LIBS ht_lcmtypes LABELS unit)
