# The README's reliability promises equal the promise column of docs/reliability.md.
add_test(NAME readme_reliability COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${PROJECT_SOURCE_DIR}/tests/docs/reliability_sync.py)
set_tests_properties(readme_reliability PROPERTIES LABELS unit)
