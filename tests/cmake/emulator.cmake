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
