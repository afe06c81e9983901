add_executable(tasc main.cpp options.cpp task_commands.cpp run_command.cpp dds_commands.cpp doctor_command.cpp
                    simcart_command.cpp)
target_link_libraries(tasc PRIVATE tasc::kernel tasc::tasks tasc::loop tasc::dds tasc::json tasc::simcart_runner
                                   CLI11::CLI11)

# version.hpp (`tasc --version`): the project version and the source's git commit, written at
# every build by version.cmake ("unknown" without git).
set(tasc_version_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(tasc_cli_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${tasc_version_dir}/version.hpp
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${tasc_version_dir}/version.hpp
  VERBATIM)
add_dependencies(tasc tasc_cli_version)
target_include_directories(tasc PRIVATE ${tasc_version_dir})
find_program(TASC_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TASC_PYTHON_EXECUTABLE)
  set(TASC_PYTHON_EXECUTABLE /usr/bin/python3)
endif()
target_compile_definitions(tasc PRIVATE TASC_CLI_DDS=1
  TASC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/bindings/python/tasc/plotting.py"
  TASC_PYTHON="${TASC_PYTHON_EXECUTABLE}")
tasc_warnings(tasc)

# tasc-static: the same CLI fully static, for the HIL VM that has no shared libraries
# (tests/hil: the RoSta loop over CAN). Built from the loop's and hal's objects so that
# yaml-cpp comes in as its static archive.
if(TASC_HAL_STATIC_TOOLS)
  add_executable(tasc-static main.cpp options.cpp task_commands.cpp run_command.cpp doctor_command.cpp
    $<TARGET_OBJECTS:tasc_loop> $<TARGET_OBJECTS:tasc_hal_objects>)
  add_dependencies(tasc-static tasc_cli_version)
  target_include_directories(tasc-static PRIVATE
    $<TARGET_PROPERTY:tasc_loop,INTERFACE_INCLUDE_DIRECTORIES> ${PROJECT_SOURCE_DIR}/kernel/sim/include ${PROJECT_SOURCE_DIR}/kernel/json/include
    ${PROJECT_SOURCE_DIR}/hal/include
    ${tasc_version_dir})
  target_link_libraries(tasc-static PRIVATE tasc::kernel tasc::tasks CLI11::CLI11 tasc::json ${TASC_YAML_CPP_STATIC})
  target_link_options(tasc-static PRIVATE -static)
  # No DDS in the VM (Debian ships Cyclone DDS as a shared library only): no --dds, monitor, set.
  target_compile_definitions(tasc-static PRIVATE TASC_CLI_DDS=0 TASC_PLOT_SCRIPT="" TASC_PYTHON="/usr/bin/python3")
  tasc_warnings(tasc-static)
endif()
