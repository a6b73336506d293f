# Replay and log-reading robustness (issue 12): UDP ports 7950-7959.
set(_replay_env "PYTHONPATH=${HT_PYTHONPATH}")
add_test(NAME replay_reordered_log COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/replay/reorder_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})
set_tests_properties(replay_reordered_log PROPERTIES LABELS e2e TIMEOUT 600 ENVIRONMENT "${_replay_env}")
# ./ht replay (scripts/replay.sh) builds the release tree: checked from the release build only.
if(HT_SANITIZE)
  set(_replay_src "")
else()
  set(_replay_src ${PROJECT_SOURCE_DIR})
endif()
add_test(NAME replay_bad_input COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/replay/bad_input_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${_replay_src})
set_tests_properties(replay_bad_input PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT "${_replay_env}")
add_test(NAME replay_tools_bad_event COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/replay/tools_bad_event_test.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})
set_tests_properties(replay_tools_bad_event PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}:${PROJECT_SOURCE_DIR}/tools")
# ./ht plot's joint angle figures and RMSE table on a log with known joint angles (no network).
add_test(NAME plot_hand_joints COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/replay/plot_hand_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(plot_hand_joints PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}:${PROJECT_SOURCE_DIR}/tools")
