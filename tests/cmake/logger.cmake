# The logger's durability (area logger; UDP ports 7970-7979).
ht_cmocka_test(test_evlog_write SOURCES ${PROJECT_SOURCE_DIR}/tests/logger/test_evlog_write.c LIBS ht_common LABELS unit)
target_link_options(test_evlog_write PRIVATE -Wl,--wrap=pwrite)
