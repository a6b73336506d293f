# Logger: LCM event logs with session metadata, rotation, flush policy, counters.
add_library(ht_logger STATIC logger.c seq_track.c)
target_include_directories(ht_logger PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ht_logger PRIVATE HT_VERSION="${HT_VERSION_STRING}")
target_link_libraries(ht_logger PUBLIC ht_lcmtypes ht_common PRIVATE ht_warnings)
# the receive thread (batched udpm reads) and its queue to the writer
add_library(ht_rx_queue STATIC rx_queue.c)
target_include_directories(ht_rx_queue PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(ht_rx_queue PUBLIC ht_common Threads::Threads PRIVATE ht_warnings)
add_executable(ht-logger main.c)
target_link_libraries(ht-logger PRIVATE ht_logger ht_rx_queue ht_warnings)
