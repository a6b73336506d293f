# driver area: the Yost driver's plausibility checks, protocol vectors, options and port discovery.
ht_cmocka_test(test_yost_check_data SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost_check_data.c
               LIBS ht_yost_proto ht_dataset LABELS data)
set_tests_properties(test_yost_check_data PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")

# Bad options of the emulator and the driver: exit 2 with a message naming option and value.
add_test(NAME options_yost_driver_emulator COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/options_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(options_yost_driver_emulator PROPERTIES LABELS unit TIMEOUT 120)
