# Benchmarks: they print numbers; they are not tests. Run with ./ht bench.
add_executable(filter_speed filter_speed.c)
target_link_libraries(filter_speed PRIVATE ht_filter_core ht_dataset ht_common ht_warnings)
add_executable(latency_probe latency_probe.c)
target_link_libraries(latency_probe PRIVATE ht_lcmtypes ht_common ht_warnings)
add_executable(lcm_blast lcm_blast.c)
target_link_libraries(lcm_blast PRIVATE ht_lcmtypes ht_common ht_warnings)
add_executable(udp_floor udp_floor.c)
target_link_libraries(udp_floor PRIVATE ht_common ht_warnings)
# The hand: simulated glove -> filter core -> hand library (./ht bench hand; tests/test_hand_constraint).
add_library(ht_hand_run STATIC hand_run.c)
target_include_directories(ht_hand_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(ht_hand_run PUBLIC ht_hand_core ht_filter_core ht_hand_sim PRIVATE ht_warnings m)
add_executable(hand_bench hand_bench.c)
target_link_libraries(hand_bench PRIVATE ht_hand_run ht_hand_node ht_common ht_warnings)
# The glove's filter parameters by cross-validation (./ht bench hand-cv; docs/hand.md).
add_executable(hand_cv hand_cv.c)
target_link_libraries(hand_cv PRIVATE ht_hand_run ht_common ht_warnings m)
# The simulated glove on the bus in real time (./ht bench hand-live: bench/hand_live.sh).
add_executable(glove_blast glove_blast.c)
target_link_libraries(glove_blast PRIVATE ht_hand_sim ht_hand_core ht_lcmtypes ht_common ht_warnings)
