# The logger's durability (area logger; UDP ports 7970-7979).
ht_cmocka_test(test_evlog_write SOURCES ${PROJECT_SOURCE_DIR}/tests/logger/test_evlog_write.c LIBS ht_common LABELS unit)
target_link_options(test_evlog_write PRIVATE -Wl,--wrap=pwrite)

add_executable(seqpub ${PROJECT_SOURCE_DIR}/tests/logger/seqpub.c)
target_link_libraries(seqpub PRIVATE ht_lcmtypes ht_common ht_warnings)
add_library(ht_stall_shim MODULE ${PROJECT_SOURCE_DIR}/tests/logger/stall_shim.c)
target_link_libraries(ht_stall_shim PRIVATE dl)
set_target_properties(ht_stall_shim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} PREFIX "")

set(_port 7970)
foreach(case args restart sigkill sigterm rotate counters diskfull)
  add_test(NAME logger_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/logger/durability_test.py ${case} ${_port})
  set_tests_properties(logger_${case} PROPERTIES LABELS "lcm" TIMEOUT 180 SKIP_REGULAR_EXPRESSION "SKIP:"
                       ENVIRONMENT "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
  math(EXPR _port "${_port} + 1")
endforeach()
