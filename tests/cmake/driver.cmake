# driver area: the Yost driver's plausibility checks, protocol vectors, options and port discovery.
ht_cmocka_test(test_yost_check_data SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost_check_data.c
               LIBS ht_yost_proto ht_dataset LABELS data)
set_tests_properties(test_yost_check_data PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")
