# Replay and log-reading robustness (issue 12): UDP ports 7950-7959.
set(_replay_env "PYTHONPATH=${HT_PYTHONPATH}")
add_test(NAME replay_reordered_log COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/replay/reorder_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})
set_tests_properties(replay_reordered_log PROPERTIES LABELS e2e TIMEOUT 300 ENVIRONMENT "${_replay_env}")
