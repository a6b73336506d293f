# Issue 12: hostile bytes for every decoder (items 2) and the filter's sensor table (item 5).
ht_cmocka_test(test_lcm_decode SOURCES ${PROJECT_SOURCE_DIR}/tests/test_lcm_decode.c LIBS ht_lcmtypes LABELS unit)

# Real processes over real multicast (run inside a network namespace): ports 7960-7969.
set(_port 7960)
foreach(case filter-batched filter-lcm logger-batched logger-lcm offline table-flood table-expire)
  add_test(NAME decode_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/decode/hostile_test.py ${case} ${_port})
  set_tests_properties(decode_${case} PROPERTIES LABELS lcm TIMEOUT 180
                       ENVIRONMENT "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
  math(EXPR _port "${_port} + 1")
endforeach()
