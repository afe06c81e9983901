# A separate project: the task compiler (tasks/compiler) under libFuzzer, ASan and UBSan,
# built with clang++-19. Configured and built by tests/fuzz_taskc/run_fuzz.sh from CTest.
cmake_minimum_required(VERSION 3.25)
project(tasc_taskc_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
endif()
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
set(compiler ${TASC_SOURCE_DIR}/tasks/compiler)
add_executable(fuzz_taskc ${TASC_SOURCE_DIR}/tests/fuzz_taskc/fuzz_taskc.cpp ${compiler}/document.cpp
  ${compiler}/expression.cpp ${compiler}/task_loader.cpp ${compiler}/codegen.cpp)
target_include_directories(fuzz_taskc PRIVATE ${compiler} ${TASC_SOURCE_DIR}/kernel/include)
target_compile_definitions(fuzz_taskc PRIVATE TASC_TEMPLATES="${TASC_SOURCE_DIR}/tasks/templates")
target_compile_options(fuzz_taskc PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                          -Wall -Wextra -Wpedantic -Werror
                                          -Wno-deprecated-declarations)  # libstdc++ 12 stable_sort under clang 19
target_link_options(fuzz_taskc PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_taskc PRIVATE yaml-cpp Eigen3::Eigen)
