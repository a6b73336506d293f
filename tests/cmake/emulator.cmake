# Area "emulator" (issue 14): the Yost emulator against Yost's own 2.x Python API and command table.
# The API (PyPI threespace 2.0.2.3, pyserial 3.5) is downloaded at test time into the build tree
# (yost-api/, reused by reruns), never committed; without PyPI the tests skip (exit 77, "SKIP: ...").
set(_yost_api_cache ${CMAKE_BINARY_DIR}/yost-api)

# The unmodified API connects to the emulator over a pty and judges every command of its USB class.
add_test(NAME yost_api_judge COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/pty/yost_api_test.py 7100 ${_yost_api_cache})
set_tests_properties(yost_api_judge PROPERTIES LABELS "yost-api;pty;lcm" TIMEOUT 600 SKIP_RETURN_CODE 77
                     ENVIRONMENT "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}"
                     RESOURCE_LOCK yost-api-cache)

# yost_proto's command table and the emulator's parser against the API's table, every command.
add_executable(yost_emu_probe ${PROJECT_SOURCE_DIR}/tests/yost_emu_probe.c)
target_link_libraries(yost_emu_probe PRIVATE ht_yost_emu ht_warnings)
add_test(NAME yost_api_lengths COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/vectors/api_lengths_test.py $<TARGET_FILE:yost_emu_probe> ${_yost_api_cache})
set_tests_properties(yost_api_lengths PROPERTIES LABELS "yost-api;unit" TIMEOUT 300 SKIP_RETURN_CODE 77
                     RESOURCE_LOCK yost-api-cache)

# The emulator's state machine without the network (what the API needs, parameter lengths, failure
# byte, battery refused, settings, tare, streaming schedule).
ht_cmocka_test(test_yost_emu SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost_emu.c LIBS ht_yost_emu LABELS unit)
