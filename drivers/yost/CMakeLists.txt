# Yost 3-Space: pure protocol library, serial I/O layer, driver process.
add_library(ht_yost_proto STATIC yost_proto.c)
target_include_directories(ht_yost_proto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht_yost_proto PRIVATE ht_warnings PUBLIC m)
