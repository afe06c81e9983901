add_executable(tasc main.cpp task_commands.cpp)
target_link_libraries(tasc PRIVATE tasc::kernel tasc::tasks CLI11::CLI11)
tasc_warnings(tasc)
