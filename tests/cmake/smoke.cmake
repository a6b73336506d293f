# Smoke tier (label smoke): every ./ht command the README lists, typed as a newcomer would in a
# view of the tree without out/ whose build/release is this build (tests/smoke/smoke.sh), and
# --help / an unknown option of every ./ht command and every program in bin/.
# UDP ports 8020-8029, HTTP ports 8760-8769. The sanitizer build runs only the cheap options case.
set(_smoke_work ${CMAKE_BINARY_DIR}/smoke)
set(_smoke_port 8020)
set(_smoke_http 8760)
if(HT_SANITIZE)
  set(_smoke_cases options)
else()
  set(_smoke_cases options env demo run bench spy fuzz)
endif()
foreach(case IN LISTS _smoke_cases)
  add_test(NAME smoke_${case} COMMAND ${PROJECT_SOURCE_DIR}/tests/smoke/smoke.sh ${case} ${PROJECT_SOURCE_DIR}
           ${CMAKE_BINARY_DIR} ${_smoke_work} ${_smoke_port} ${_smoke_http})
  set_tests_properties(smoke_${case} PROPERTIES LABELS smoke TIMEOUT 600 SKIP_REGULAR_EXPRESSION "SKIP:"
                       ENVIRONMENT "HT_DATA_DIR=${HT_SHARED_DATA_DIR}"
                       RESOURCE_LOCK smoke_build)
  math(EXPR _smoke_port "${_smoke_port} + 1")
  math(EXPR _smoke_http "${_smoke_http} + 2")
endforeach()

# Every mutant of tests/mutants.txt still applies (its original text is in its file exactly once):
# code that moves makes its mutant stale, and this says which to update (./ht mutate --check).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME mutants_apply COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/mutate.py --check)
  set_tests_properties(mutants_apply PROPERTIES LABELS unit TIMEOUT 60)
endif()
