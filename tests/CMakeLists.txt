# Tests, in tiers (labels): unit, lcm (multi-process over udpm), pty, golden, e2e, data (real datasets).
include_directories(${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})

function(ht_cmocka_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} ${CMOCKA_LIBRARIES} m ht_warnings)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 300
                       ENVIRONMENT "HT_SOURCE_DIR=${PROJECT_SOURCE_DIR};HT_DATA_DIR=${HT_SHARED_DATA_DIR}")
endfunction()

ht_cmocka_test(test_filter_equations SOURCES test_filter_equations.cpp LIBS ht_filter_core Eigen3::Eigen LABELS unit)
target_include_directories(test_filter_equations PRIVATE ${PROJECT_SOURCE_DIR}/filter/src)
ht_cmocka_test(test_filter_api SOURCES test_filter_api.c LIBS ht_filter_core ht_sim LABELS unit golden)
