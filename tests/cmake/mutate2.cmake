# tools/session_report.py's error angle against hand-made quaternions (no LCM traffic).
add_test(NAME report_angle COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tests/report_angle_test.py)
set_tests_properties(report_angle PROPERTIES LABELS unit TIMEOUT 60 ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")
