# The viewer against hostile datagrams, foreign origins and unordered logs (UDP 8000-8009, HTTP 8750-8759).
set(_viewer_env "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
set(_vport 8000)
set(_hport 8750)
foreach(case junk origin replay)
  add_test(NAME viewer_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_robust_test.py ${case} ${_vport} ${_hport})
  set_tests_properties(viewer_${case} PROPERTIES LABELS "lcm;viewer" TIMEOUT 120 ENVIRONMENT "${_viewer_env}")
  math(EXPR _vport "${_vport} + 1")
  math(EXPR _hport "${_hport} + 2")
endforeach()

# ttl=0 receives from this host only (ht_udpm): two namespaces joined by a veth.
add_executable(udpm_rx_probe ${PROJECT_SOURCE_DIR}/tests/udpm_rx_probe.c)
target_link_libraries(udpm_rx_probe PRIVATE ht_common ht_warnings)
add_test(NAME udpm_ttl0_local_only_netns COMMAND ${PROJECT_SOURCE_DIR}/tests/viewer/udpm_local_only_netns_test.sh
         $<TARGET_FILE:udpm_rx_probe> ${PROJECT_SOURCE_DIR}/.venv/bin/python 8005)
set_tests_properties(udpm_ttl0_local_only_netns PROPERTIES LABELS "lcm;e2e" TIMEOUT 60 SKIP_RETURN_CODE 77
                     ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")

# The viewer's HAND_JOINTS handling (the skeleton's state, lengths, hostile messages): no network.
add_test(NAME viewer_hand COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tests/viewer/viewer_hand_test.py)
set_tests_properties(viewer_hand PROPERTIES LABELS "viewer" TIMEOUT 60 ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")
