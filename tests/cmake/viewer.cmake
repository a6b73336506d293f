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
