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

if(HT_BUILD_FUZZ)
  # every decoder on arbitrary bytes, and the filter's entry (./ht fuzz 60 lcmtypes); the generated
  # decoders get the fuzzer's instrumentation (coverage) in this build only
  target_compile_options(ht_lcmtypes PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  ht_fuzz_target(fuzz_lcmtypes SOURCES ${PROJECT_SOURCE_DIR}/filter/filter_node.c
                 INCLUDES ${PROJECT_SOURCE_DIR}/filter ${PROJECT_SOURCE_DIR}/common
                 LIBS ht_lcmtypes ht_filter_core ht_common m)
endif()
