# ht-launch as a user meets it (tests/launch/launch_test.py): check on good and bad files, bad
# options, --lcm-url in every program, and supervision with stand-ins for the children (restart
# backoff, a child that cannot run, a logger restart, stop order). No LCM traffic: a URL in
# these tests (ports 7980-7989) is only ever checked, never opened.
ht_cmocka_test(test_lcm_url SOURCES ${PROJECT_SOURCE_DIR}/tests/test_lcm_url.c LIBS ht_common LABELS unit)
foreach(case check options lcm_url backoff healthy usage_exit logger stop_order)
  add_test(NAME launch_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/launch/launch_test.py ${case} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
  set_tests_properties(launch_${case} PROPERTIES LABELS unit TIMEOUT 180)
endforeach()
