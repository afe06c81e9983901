add_executable(tasc main.cpp task_commands.cpp run_command.cpp dds_commands.cpp)
target_link_libraries(tasc PRIVATE tasc::kernel tasc::tasks tasc::runtime tasc::dds CLI11::CLI11)
find_program(TASC_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TASC_PYTHON_EXECUTABLE)
  set(TASC_PYTHON_EXECUTABLE /usr/bin/python3)
endif()
target_compile_definitions(tasc PRIVATE
  TASC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/bindings/python/tasc/plotting.py"
  TASC_PYTHON="${TASC_PYTHON_EXECUTABLE}")
tasc_warnings(tasc)
