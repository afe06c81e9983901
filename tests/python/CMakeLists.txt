# pytest (Debian's python3-pytest under /usr/bin/python3) on the module built in this tree.
# One CTest test per file; a missing pytest or numpy fails loudly (no skip).
foreach(file test_task test_loop test_errors)
  add_test(NAME python.${file}
           COMMAND ${Python3_EXECUTABLE} -m pytest -v -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py)
  set_tests_properties(python.${file} PROPERTIES TIMEOUT 300 LABELS python
    ENVIRONMENT "PYTHONPATH=${TASC_PYTHON_PACKAGE_DIR};TASC_CLI=$<TARGET_FILE:tasc>;PYTHONDONTWRITEBYTECODE=1")
endforeach()

# `tasc run` draws its plots with the package's plotting.py (the one plotting code).
add_test(NAME python.cli_run_plots
         COMMAND bash ${run_and_match} zero "plots: .*/cli_run_plots/fig4_outputs.png, .*/fig5_cart.png"
                 -- $<TARGET_FILE:tasc> run --fast --seconds 20 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_plots)
set_tests_properties(python.cli_run_plots PROPERTIES TIMEOUT 120 LABELS python)
