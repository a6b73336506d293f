# lab box (tools/lab/, ./ht install-lab): the udev rule's matching against the udev properties of Yost
# and other devices (an evaluator of the rule language; `udevadm verify` where installed), and the
# installer without root (--dry-run, --prefix, bad options, the refusal to install into /etc).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME lab_udev_rule COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/lab/udev_rule_test.py
           ${PROJECT_SOURCE_DIR}/tools/lab/99-handtrack-yost.rules)
  set_tests_properties(lab_udev_rule PROPERTIES LABELS unit TIMEOUT 60)
  add_test(NAME lab_install COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/lab/install_lab_test.py
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(lab_install PROPERTIES LABELS unit TIMEOUT 300)
endif()
