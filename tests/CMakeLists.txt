# Tests, in tiers (labels): unit, lcm (multi-process over udpm), pty, golden, e2e, data (real datasets).
include_directories(${CMOCKA_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/common)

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
ht_cmocka_test(test_lcmtypes SOURCES test_lcmtypes.c LIBS ht_lcmtypes LABELS unit)
ht_cmocka_test(test_udpm SOURCES test_udpm.c LIBS ht_common LABELS unit)
ht_cmocka_test(test_launch_config SOURCES test_launch_config.c LIBS ht_launch_config LABELS unit)
target_compile_definitions(test_launch_config PRIVATE HT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ht_cmocka_test(test_udpm_interop SOURCES test_udpm_interop.c LIBS ht_common ht_lcmtypes LABELS lcm)
set_property(TEST test_udpm_interop APPEND PROPERTY ENVIRONMENT "HT_UDPM_TEST_PORT=7841")
ht_cmocka_test(test_rx_queue SOURCES test_rx_queue.c LIBS ht_rx_queue LABELS lcm)
ht_cmocka_test(test_seq_track SOURCES logger/test_seq_track.c LIBS ht_logger LABELS unit)
set_property(TEST test_rx_queue APPEND PROPERTY ENVIRONMENT "HT_RXQ_TEST_PORT=7842")

add_executable(lcm_pubsub lcm_pubsub.c)
target_link_libraries(lcm_pubsub PRIVATE ht_lcmtypes ht_common ht_warnings)
add_test(NAME lcm_pubsub_multiprocess COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm_pubsub_test.sh $<TARGET_FILE:lcm_pubsub> 7811)
set_tests_properties(lcm_pubsub_multiprocess PROPERTIES LABELS lcm TIMEOUT 60)

add_executable(encode_imu encode_imu.c)
target_link_libraries(encode_imu PRIVATE ht_lcmtypes ht_warnings)
# The Java tests exist only in builds that make the jar (release; the sanitizer and fuzz presets
# set HT_BUILD_JAVA=OFF): registered there, not reported as passed where they cannot run.
string(REPLACE ";" " " _types "${HT_LCMTYPES_LIST}")
if(HT_BUILD_JAVA)
  set(_jar ${HT_TYPES_JAR})
  set(_bindings_test bindings_java_python)
else()
  set(_jar none)
  set(_bindings_test bindings_python)
endif()
add_test(NAME ${_bindings_test} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_bindings.sh ${_jar} ${HT_PYTHONPATH}
         "${_types}" ${PROJECT_SOURCE_DIR}/.venv/bin/python $<TARGET_FILE:encode_imu>)
set_tests_properties(${_bindings_test} PROPERTIES LABELS unit TIMEOUT 60)
if(HT_BUILD_JAVA)
  add_test(NAME java_receives_segmented COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/java_receive_test.sh
           ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${_jar} 7843)
  set_tests_properties(java_receives_segmented PROPERTIES LABELS lcm TIMEOUT 60 SKIP_RETURN_CODE 77)
endif()
ht_cmocka_test(test_yost_proto SOURCES test_yost_proto.c LIBS ht_yost_proto LABELS unit)

# The serial layer on real ptys, libserialport linked statically with the ioctl shim.
find_library(SERIALPORT_STATIC libserialport.a REQUIRED)
add_executable(test_serial_paths test_serial_paths.c ${PROJECT_SOURCE_DIR}/drivers/yost/yost_serial.c)
target_include_directories(test_serial_paths PRIVATE ${PROJECT_SOURCE_DIR}/drivers/yost)
target_link_libraries(test_serial_paths PRIVATE ht_yost_proto ht_yost3_proto ${SERIALPORT_STATIC} ${CMOCKA_LIBRARIES} util ht_warnings)
target_link_options(test_serial_paths PRIVATE -Wl,--wrap=ioctl)
add_test(NAME test_serial_paths COMMAND test_serial_paths)
set_tests_properties(test_serial_paths PROPERTIES LABELS pty TIMEOUT 60)

# The driver process against the emulator on a pty, over real LCM (one port each).
set(_pyenv "HT_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};PYTHONPATH=${HT_PYTHONPATH}")
set(_port 7831)
foreach(case clean faults replug stall notyost replay)
  add_test(NAME pty_driver_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${CMAKE_CURRENT_SOURCE_DIR}/pty/driver_test.py ${case} ${_port})
  set_tests_properties(pty_driver_${case} PROPERTIES LABELS "pty;lcm" TIMEOUT 120
                       ENVIRONMENT "${_pyenv};HT_DATA_DIR=${HT_SHARED_DATA_DIR}" SKIP_RETURN_CODE 77)
  math(EXPR _port "${_port} + 1")
endforeach()

if(HT_BUILD_FUZZ)
  # the libraries' sources compiled into each target with the fuzzer's instrumentation
  function(ht_fuzz_target name)
    cmake_parse_arguments(F "" "" "SOURCES;INCLUDES;LIBS" ${ARGN})
    add_executable(${name} fuzz/${name}.c ${F_SOURCES})
    target_include_directories(${name} PRIVATE ${F_INCLUDES})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE ${F_LIBS} ht_warnings)
  endfunction()
  ht_fuzz_target(fuzz_yost
                 SOURCES ${PROJECT_SOURCE_DIR}/drivers/yost/yost_proto.c ${PROJECT_SOURCE_DIR}/drivers/yost/yost_cmd_table.c
                         ${PROJECT_SOURCE_DIR}/tools/yost-emulator/yost_emu.c ${PROJECT_SOURCE_DIR}/tools/yost-emulator/yost_dongle_emu.c
                 INCLUDES ${PROJECT_SOURCE_DIR}/drivers/yost ${PROJECT_SOURCE_DIR}/tools/yost-emulator LIBS m)
  ht_fuzz_target(fuzz_udpm SOURCES ${PROJECT_SOURCE_DIR}/common/ht_udpm_wire.c INCLUDES ${PROJECT_SOURCE_DIR}/common)
endif()

# End-to-end: the whole pipeline as separate processes over real LCM.
set(_port 7861)
foreach(case demo restart logplayer slow_start)
  add_test(NAME e2e_${case} COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python
           ${CMAKE_CURRENT_SOURCE_DIR}/e2e/pipeline_test.py ${case} ${_port})
  set_tests_properties(e2e_${case} PROPERTIES LABELS "e2e;lcm" TIMEOUT 180 ENVIRONMENT "${_pyenv}")
  math(EXPR _port "${_port} + 1")
endforeach()
add_test(NAME e2e_netns_two_hosts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/netns_test.sh
         ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR}/.venv/bin/python 7891)
set_tests_properties(e2e_netns_two_hosts PROPERTIES LABELS "e2e;lcm" TIMEOUT 120 ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}"
                     SKIP_RETURN_CODE 77)

add_test(NAME readme_catalogue COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tools/msg_catalogue.py --check)
set_tests_properties(readme_catalogue PROPERTIES LABELS unit)

# The live 3D view in headless Chromium during an emulated demo.
add_test(NAME browser_viewer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/viewer_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
         7921 8743 ${CMAKE_BINARY_DIR}/viewer-screenshot.png)
set_tests_properties(browser_viewer PROPERTIES LABELS "e2e;browser" TIMEOUT 180 SKIP_RETURN_CODE 77)
# The hand's skeleton and joint angle list in headless Chromium on a known live HAND_JOINTS stream.
add_test(NAME browser_skeleton COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/skeleton_test.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
         ${PROJECT_SOURCE_DIR}/.venv/bin/python 7924 8746 ${CMAKE_BINARY_DIR}/skeleton-screenshot.png)
set_tests_properties(browser_skeleton PROPERTIES LABELS "e2e;browser" TIMEOUT 180 SKIP_RETURN_CODE 77
                     ENVIRONMENT "PYTHONPATH=${HT_PYTHONPATH}")
ht_cmocka_test(test_fiumargdb_convention SOURCES test_fiumargdb_convention.c LIBS ht_dataset LABELS data)
ht_cmocka_test(test_dataset_reader SOURCES test_dataset_reader.c LIBS ht_dataset LABELS unit)
set_tests_properties(test_fiumargdb_convention PROPERTIES SKIP_RETURN_CODE 77)

# Accuracy regression guard on the real datasets (skips without them): the robust mode must stay
# within a margin of its published figures (docs/accuracy.md).
add_test(NAME accuracy_robust_real_data COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/bench/accuracy.py
         --data ${HT_SHARED_DATA_DIR} --out ${CMAKE_BINARY_DIR}/accuracy-test --modes robust --no-peers
         --check broad:robust:2.4 --check fiumargdb:robust:6.1 --check inria:robust:26.9)
# "slow": 248 s in the ASan build (load 10), so the ASan pass leaves it out (scripts/test-inner.sh)
set_tests_properties(accuracy_robust_real_data PROPERTIES LABELS "data;slow" TIMEOUT 600
                     ENVIRONMENT "HT_BUILD_DIR=${CMAKE_BINARY_DIR}" SKIP_RETURN_CODE 77)
ht_cmocka_test(test_evlog SOURCES test_evlog.c LIBS ht_common PkgConfig::LCM LABELS unit)

# Each area's further tests live in tests/cmake/<area>.cmake (one file per area, so that work on
# different areas does not edit the same lines).
file(GLOB _ht_test_areas CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/*.cmake)
foreach(_area IN LISTS _ht_test_areas)
  include(${_area})
endforeach()

# Sanitizer builds: the same options for a bare `ctest` as scripts/test-inner.sh passes
# (tests/lsan.supp: LeakSanitizer suppressions, none at present).
if(HT_SANITIZE)
  get_property(_all_tests DIRECTORY PROPERTY TESTS)
  foreach(_t IN LISTS _all_tests)
    set_property(TEST ${_t} APPEND PROPERTY ENVIRONMENT
                 "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1"
                 "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp"
                 "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  endforeach()
endif()
