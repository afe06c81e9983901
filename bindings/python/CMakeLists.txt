# The Python package `tasc`: the pybind11 module tasc._tasc and the pure-Python files
# (__init__.py, plotting.py, the one plotting code `tasc run --plot` uses too), for
# Debian's /usr/bin/python3 with Debian's numpy and pybind11.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for (Debian's)")
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)

set(TASC_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python" CACHE INTERNAL "build-tree directory holding the package")
# NO_EXTRAS: no LTO (the link of the static libraries stays quick).
pybind11_add_module(tasc_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(tasc_python PROPERTIES OUTPUT_NAME _tasc
                                             LIBRARY_OUTPUT_DIRECTORY "${TASC_PYTHON_PACKAGE_DIR}/tasc")
target_link_libraries(tasc_python PRIVATE tasc::embed tasc::loop)
target_compile_definitions(tasc_python PRIVATE TASC_VERSION="${PROJECT_VERSION}")
tasc_warnings(tasc_python)

# The package's Python files next to the module in the build tree (copied on change).
set(py_files __init__.py plotting.py)
set(py_outputs "")
foreach(f IN LISTS py_files)
  add_custom_command(OUTPUT "${TASC_PYTHON_PACKAGE_DIR}/tasc/${f}"
                     COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/tasc/${f}"
                             "${TASC_PYTHON_PACKAGE_DIR}/tasc/${f}"
                     DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tasc/${f}" VERBATIM)
  list(APPEND py_outputs "${TASC_PYTHON_PACKAGE_DIR}/tasc/${f}")
endforeach()
add_custom_target(tasc_python_files ALL DEPENDS ${py_outputs})
add_dependencies(tasc_python tasc_python_files)
