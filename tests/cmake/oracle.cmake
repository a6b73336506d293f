# Area "oracle" (issue 18, the filter's part): independent oracles of the paper modes, truth checks,
# HAND_POSE against the simulator's truth, ht-filter's read batching and --out-url.
# Skips exit 77 (SKIP_RETURN_CODE) and print "SKIP: <why>".
add_executable(dataset_to_log ${PROJECT_SOURCE_DIR}/tests/oracle/dataset_to_log.c)
target_link_libraries(dataset_to_log PRIVATE ht_dataset ht_lcmtypes ht_common ht_warnings)

add_test(NAME oracle_paper_modes COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/oracle/oracle_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${HT_SHARED_DATA_DIR}
         ${CMAKE_BINARY_DIR}/oracle-test)
set_tests_properties(oracle_paper_modes PROPERTIES LABELS "unit;data" TIMEOUT 600 SKIP_RETURN_CODE 77
                     ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")

ht_cmocka_test(test_filter_truth SOURCES ${PROJECT_SOURCE_DIR}/tests/test_filter_truth.c LIBS ht_filter_core ht_sim LABELS unit)
ht_cmocka_test(test_hand_pose SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_pose.c LIBS ht_filter_node ht_sim LABELS unit)

# ht-filter's read batching above --batch-above-hz and --out-url (multicast: run in a netns).
set(_port 8010)
foreach(case batching out_url)
  add_test(NAME filter_io_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/filter_io_test.py ${case} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${_port})
  set_tests_properties(filter_io_${case} PROPERTIES LABELS lcm TIMEOUT 120 ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")
  if(case STREQUAL batching)
    set_tests_properties(filter_io_${case} PROPERTIES RUN_SERIAL TRUE) # its rates need the CPU
  endif()
  math(EXPR _port "${_port} + 3")
endforeach()
