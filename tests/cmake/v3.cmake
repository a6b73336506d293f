# v3 area: the Yost 3-Space 3.x protocol (issue 15; docs/yost-v3.md).
ht_cmocka_test(test_yost3_proto SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost3_proto.c LIBS ht_yost3_proto LABELS unit)
