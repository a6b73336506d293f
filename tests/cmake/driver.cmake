# driver area: the Yost driver's plausibility checks, protocol vectors, options and port discovery.
ht_cmocka_test(test_yost_check_data SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost_check_data.c
               LIBS ht_yost_proto ht_dataset LABELS data)
set_tests_properties(test_yost_check_data PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP:")

# Bad options of the emulator and the driver: exit 2 with a message naming option and value.
add_test(NAME options_yost_driver_emulator COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/options_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(options_yost_driver_emulator PROPERTIES LABELS unit TIMEOUT 120)

# --port auto: the choice among discovered sensors (--serial), as a unit.
ht_cmocka_test(test_yost_pick SOURCES ${PROJECT_SOURCE_DIR}/tests/test_yost_pick.c LIBS ht_yost_serial LABELS unit)

# The driver's port errors on stderr (--wait: once and on change) and --port auto without a sensor.
set(_drv_port 7995)
foreach(case wait auto)
  add_test(NAME pty_driver_ports_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/pty/driver_ports_test.py ${case} ${_drv_port})
  set_tests_properties(pty_driver_ports_${case} PROPERTIES LABELS "pty;lcm" TIMEOUT 120 SKIP_REGULAR_EXPRESSION "SKIP:"
                       ENVIRONMENT "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
  math(EXPR _drv_port "${_drv_port} + 1")
endforeach()
