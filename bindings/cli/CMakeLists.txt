add_executable(tasc main.cpp task_commands.cpp run_command.cpp dds_commands.cpp)
target_link_libraries(tasc PRIVATE tasc::kernel tasc::tasks tasc::runtime tasc::dds CLI11::CLI11)
find_program(TASC_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TASC_PYTHON_EXECUTABLE)
  set(TASC_PYTHON_EXECUTABLE /usr/bin/python3)
endif()
target_compile_definitions(tasc PRIVATE TASC_CLI_DDS=1
  TASC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/bindings/python/tasc/plotting.py"
  TASC_PYTHON="${TASC_PYTHON_EXECUTABLE}")
tasc_warnings(tasc)

# tasc-static: the same CLI fully static, for the HIL VM that has no shared libraries
# (tests/hil: the RoSta loop over CAN). Built from the runtime's and hal's objects so that
# yaml-cpp comes in as its static archive.
if(TASC_HAL_STATIC_TOOLS)
  add_executable(tasc-static main.cpp task_commands.cpp run_command.cpp
    $<TARGET_OBJECTS:tasc_runtime> $<TARGET_OBJECTS:tasc_hal_objects>)
  target_include_directories(tasc-static PRIVATE
    $<TARGET_PROPERTY:tasc_runtime,INTERFACE_INCLUDE_DIRECTORIES> ${PROJECT_SOURCE_DIR}/hal/include)
  target_link_libraries(tasc-static PRIVATE tasc::kernel tasc::tasks CLI11::CLI11 ${TASC_YAML_CPP_STATIC})
  target_link_options(tasc-static PRIVATE -static)
  # No DDS in the VM (Debian ships Cyclone DDS as a shared library only): no --dds, monitor, set.
  target_compile_definitions(tasc-static PRIVATE TASC_CLI_DDS=0 TASC_PLOT_SCRIPT="" TASC_PYTHON="/usr/bin/python3")
  tasc_warnings(tasc-static)
endif()
