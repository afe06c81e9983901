# A project outside tasc's source tree that uses only the installed package: it compiles
# its own task file with tasc_add_task() and runs that task's closed loop on the simulated
# robot; a C program embeds a shipped task's kernel through the C API.
cmake_minimum_required(VERSION 3.25)
project(tasc_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(tasc 0.1 REQUIRED)

tasc_add_task(press press.yaml)
add_executable(press_run press_run.cpp)
target_link_libraries(press_run PRIVATE tasc::task::press tasc::loop)

add_executable(embed_c "${TASC_EXAMPLE_C}")
target_link_libraries(embed_c PRIVATE tasc::c)
set_target_properties(embed_c PROPERTIES C_STANDARD 11)
