# Benchmarks: they print numbers; they are not tests. Run with ./ht bench.
add_executable(filter_speed filter_speed.c)
target_link_libraries(filter_speed PRIVATE ht_filter_core ht_dataset ht_common ht_warnings)
add_executable(latency_probe latency_probe.c)
target_link_libraries(latency_probe PRIVATE ht_lcmtypes ht_common ht_warnings)
add_executable(lcm_blast lcm_blast.c)
target_link_libraries(lcm_blast PRIVATE ht_lcmtypes ht_common ht_warnings)
add_executable(udp_floor udp_floor.c)
target_link_libraries(udp_floor PRIVATE ht_common ht_warnings)
