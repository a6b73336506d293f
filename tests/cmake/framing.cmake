# Framing and counting faults of the Yost drivers (review s10, findings 3, 4, 8, 9): a stray byte before a
# reply, the 32-bit clock's wrap across a stall or a silence, and content faults of correctly framed packets
# (a real clock jump, a failure status, a 3.x time stamp >= 2^63) counted as rejections, not as resyncs.
set(_frm_port 7640)
foreach(case stray stray_dongle wrap wrap_dongle jump jump3 ts63 jump_dongle)
  add_test(NAME pty_framing_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/pty/framing_test.py ${case} ${_frm_port})
  set_tests_properties(pty_framing_${case} PROPERTIES LABELS "pty;lcm" TIMEOUT 180
                       ENVIRONMENT "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
  math(EXPR _frm_port "${_frm_port} + 1")
endforeach()
