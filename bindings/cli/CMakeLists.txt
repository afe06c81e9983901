add_executable(tasc main.cpp options.cpp task_commands.cpp run_command.cpp dds_commands.cpp doctor_command.cpp
                    simcart_command.cpp journal.cpp)
target_link_libraries(tasc PRIVATE tasc::kernel tasc::tasks tasc::loop tasc::dds tasc::json tasc::simcart_runner
                                   CLI11::CLI11)
# The run's log to the journal under systemd (journal.cpp): libsystemd's sd-journal.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TASC_LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(tasc PRIVATE PkgConfig::TASC_LIBSYSTEMD)
find_program(TASC_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TASC_PYTHON_EXECUTABLE)
  set(TASC_PYTHON_EXECUTABLE /usr/bin/python3)
endif()
target_compile_definitions(tasc PRIVATE TASC_CLI_DDS=1 TASC_CLI_JOURNAL=1
  TASC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/bindings/python/tasc/plotting.py"
  TASC_PYTHON="${TASC_PYTHON_EXECUTABLE}")
tasc_warnings(tasc)

# tasc-static: the same CLI fully static, for the HIL VM that has no shared libraries
# (tests/hil: the RoSta loop over CAN). Built from the loop's and hal's objects so that
# yaml-cpp comes in as its static archive.
if(TASC_HAL_STATIC_TOOLS)
  add_executable(tasc-static main.cpp options.cpp task_commands.cpp run_command.cpp doctor_command.cpp
    $<TARGET_OBJECTS:tasc_loop> $<TARGET_OBJECTS:tasc_hal_objects>)
  add_dependencies(tasc-static tasc_version)
  target_include_directories(tasc-static PRIVATE
    $<TARGET_PROPERTY:tasc_loop,INTERFACE_INCLUDE_DIRECTORIES> ${PROJECT_SOURCE_DIR}/kernel/sim/include ${PROJECT_SOURCE_DIR}/kernel/json/include
    ${PROJECT_SOURCE_DIR}/hal/include)
  target_link_libraries(tasc-static PRIVATE tasc::kernel tasc::tasks CLI11::CLI11 tasc::json ${TASC_YAML_CPP_STATIC})
  target_link_options(tasc-static PRIVATE -static)
  # No DDS in the VM (Debian ships Cyclone DDS as a shared library only): no --dds, monitor, set;
  # no journal (libsystemd is a shared library only): the log goes to stderr.
  target_compile_definitions(tasc-static PRIVATE TASC_CLI_DDS=0 TASC_CLI_JOURNAL=0 TASC_PLOT_SCRIPT="" TASC_PYTHON="/usr/bin/python3")
  tasc_warnings(tasc-static)
endif()
