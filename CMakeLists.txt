cmake_minimum_required(VERSION 3.25)
project(handtrack VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Real-time orientation tracking for an IMU data glove")

option(HT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HT_WERROR "Treat warnings as errors on project code" ON)
option(HT_BUILD_JAVA "Build the Java type jar for lcm-spy" ON)
option(HT_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
add_compile_definitions(_GNU_SOURCE)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HtWarnings)

find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(cmocka 1.1 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# Debian's lcm-gen 1.3.1; never a lcm-gen from a Python venv or pyenv shim ahead in PATH.
find_program(LCM_GEN lcm-gen PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

if(HT_SANITIZE)
  # -O1, as AddressSanitizer's documentation advises: the Eigen cores at -O0 made the CPU-bound tests
  # (test_filter_api, test_hand_calib, test_hand_constraint, ht-hand's axis fit in e2e_hand_glove) pass
  # their timeouts on a loaded 2-CPU VM; asserts stay on (Debug: no NDEBUG)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE HT_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HT_GIT_DESCRIBE)
  set(HT_GIT_DESCRIBE "unknown")
endif()
set(HT_VERSION_STRING "${PROJECT_VERSION}+${HT_GIT_DESCRIBE}")
set(HT_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Datasets (BROAD, FIUMARGDB)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(logger)
add_subdirectory(drivers/yost)
add_subdirectory(tools)
add_subdirectory(filter)
add_subdirectory(hand)
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
