# Area "hand" (issue 16): the hand library (hand/), the glove simulator (tools/sim/ht_hand_sim) and the
# pipeline of ./ht bench hand (bench/hand_run.c). docs/hand.md.
ht_cmocka_test(test_hand_angles SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_angles.c LIBS ht_hand_core LABELS unit)
ht_cmocka_test(test_hand_calib SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_calib.c LIBS ht_hand_core ht_hand_sim LABELS unit)
ht_cmocka_test(test_hand_constraint SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_constraint.c LIBS ht_hand_run LABELS unit)
# CPU-bound simulations (1.2 s and 2.7 s of CPU in release): under ASan on a loaded 2-CPU VM (load average
# 8-10) they passed 300 s; a timeout is a hang detector here, not a speed check
set_tests_properties(test_hand_calib test_hand_constraint PROPERTIES TIMEOUT 900)
ht_cmocka_test(test_hand_msg SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_msg.c LIBS ht_hand_msg LABELS unit)
# ht-hand's node on the simulated stream: angles vs truth, one HAND_JOINTS per step, replay, hostile input.
ht_cmocka_test(test_hand_node SOURCES ${PROJECT_SOURCE_DIR}/tests/test_hand_node.c LIBS ht_hand_node ht_hand_sim LABELS unit)
set_tests_properties(test_hand_node PROPERTIES TIMEOUT 900) # 0.7 s release; 101 s under ASan on the loaded VM
# The hand live: demo --hand 2 end to end, hostile datagrams on the hand's channels, and the batched
# receiver counting every datagram of a 16-sensor glove (multicast: netns; ports 7800-7802).
set(_hand_port 7800)
foreach(case glove hostile batched)
  add_test(NAME e2e_hand_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${PROJECT_SOURCE_DIR}/tests/e2e/hand_test.py ${case} ${_hand_port})
  set_tests_properties(e2e_hand_${case} PROPERTIES LABELS "e2e;lcm" TIMEOUT 240 ENVIRONMENT "${_pyenv}")
  math(EXPR _hand_port "${_hand_port} + 1")
endforeach()
