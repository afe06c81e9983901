# A separate project: the hal fuzz target built with clang++-19 -fsanitize=fuzzer,address
# (the main build uses g++). Configured and built by tests/hal/fuzz/run_fuzz.sh from CTest.
cmake_minimum_required(VERSION 3.25)
project(tasc_hal_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
endif()
find_package(yaml-cpp REQUIRED)
set(hal ${TASC_SOURCE_DIR}/hal)
add_executable(fuzz_hal ${TASC_SOURCE_DIR}/tests/hal/fuzz/fuzz_hal.cpp
  ${hal}/src/yaml_reader.cpp ${hal}/src/hal_config.cpp ${hal}/src/canopen/protocol.cpp ${hal}/src/canopen/cia402.cpp
  ${hal}/src/canopen/can_bus.cpp ${hal}/src/canopen/master.cpp ${hal}/src/canopen/sensor_node.cpp
  ${hal}/src/canopen/eds.cpp ${hal}/src/drive_plan.cpp
  ${hal}/simulated/src/simulated_drive.cpp ${hal}/simulated/src/simulated_sensor_node.cpp)
target_include_directories(fuzz_hal PRIVATE ${hal}/include ${hal}/simulated/include)
target_compile_options(fuzz_hal PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                                        -Wall -Wextra -Wpedantic -Werror)
target_link_options(fuzz_hal PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_hal PRIVATE yaml-cpp)
