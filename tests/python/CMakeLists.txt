# pytest (Debian's python3-pytest under /usr/bin/python3) on the module built in this tree.
# One CTest test per file; a missing pytest or numpy fails loudly (no skip).
foreach(file test_task test_loop test_errors)
  add_test(NAME python.${file}
           COMMAND ${Python3_EXECUTABLE} -m pytest -v -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py)
  set_tests_properties(python.${file} PROPERTIES TIMEOUT 300 LABELS python
    ENVIRONMENT "PYTHONPATH=${TASC_PYTHON_PACKAGE_DIR};TASC_CLI=$<TARGET_FILE:tasc>;PYTHONDONTWRITEBYTECODE=1")
endforeach()
