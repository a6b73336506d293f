# bench/accuracy.py's common-layout datasets (issue 13): the reader on a real Inria recording (skips
# without the dataset) and the scoring protocol on synthetic cases with a known answer.
add_test(NAME accuracy_common_layout_synthetic
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tests/accuracy/common_layout_test.py synthetic)
set_tests_properties(accuracy_common_layout_synthetic PROPERTIES LABELS unit TIMEOUT 120)
add_test(NAME accuracy_common_layout_inria
         COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tests/accuracy/common_layout_test.py inria
                 ${HT_SHARED_DATA_DIR})
set_tests_properties(accuracy_common_layout_inria PROPERTIES LABELS data TIMEOUT 120 SKIP_RETURN_CODE 77)
