# Dataset readers (BROAD, FIUMARGDB CSV) shared by the importer, the offline filter and benchmarks.
add_library(ht_dataset STATIC ht_dataset.c)
target_include_directories(ht_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht_dataset PRIVATE ht_warnings PUBLIC m)
