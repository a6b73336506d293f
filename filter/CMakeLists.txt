# Filter core: C++17 + Eigen behind the C API in include/ht_filter.h. Pure (no I/O).
add_library(ht_filter_core STATIC src/filter.cpp src/params.cpp src/stillness.cpp src/bias.cpp)
target_include_directories(ht_filter_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ht_filter_core PRIVATE Eigen3::Eigen ht_warnings)
target_compile_options(ht_filter_core PRIVATE -fno-exceptions -fno-rtti -fno-math-errno)
# -O3 (not the build type's -O2): full inlining of Eigen's small fixed-size
# expressions; bench/filter_speed measured gmv 278 -> 228 ns/sample, same goldens.
target_compile_options(ht_filter_core PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
set_target_properties(ht_filter_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(ht-filter-offline offline_main.c)
target_include_directories(ht-filter-offline PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht-filter-offline PRIVATE ht_filter_core ht_dataset ht_lcmtypes ht_common ht_warnings)

add_library(ht_filter_node STATIC filter_node.c)
target_include_directories(ht_filter_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ht_filter_node PUBLIC ht_filter_core ht_lcmtypes ht_common PRIVATE ht_warnings)
add_executable(ht-filter filter_main.c)
target_link_libraries(ht-filter PRIVATE ht_filter_node ht_warnings)
