# Small helpers every process shares: logging, clocks, LCM set-up.
add_library(ht_common STATIC ht_log.c ht_lcm.c ht_evlog.c ht_proc.c ht_udpm.c ht_udpm_loop.c ht_udpm_wire.c)
target_include_directories(ht_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht_common PUBLIC PkgConfig::LCM PRIVATE ht_warnings)
