# The RealtimeSanitizer build of the `tasc run` closed loop: a separate small project, built
# with clang++-19 by the CTest test realtime.rtsan.build (tests/support/rtsan-build.sh),
# because the main build uses g++. It compiles the real cycle (ClosedLoop<rosta> in the
# periodic runner, the simulated robot, the generated RoSta task code) with -DTASC_RTSAN, so
# that every cycle's real-time section runs inside __rtsan_realtime_enter/exit, and links
# the RealtimeSanitizer runtime whole.
#
#   cmake -S tests/realtime/rtsan -B <dir> -DCMAKE_CXX_COMPILER=clang++-19 \
#         -DTASC_SOURCE_DIR=<repo> -DTASC_GENERATED_DIR=<build>/tasks/tasc_generated \
#         -DTASC_RTSAN_RUNTIME=<libclang_rt.rtsan-x86_64.a>
cmake_minimum_required(VERSION 3.25)
project(tasc_rtsan LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 19)
  message(FATAL_ERROR "tasc rtsan: needs clang 19 or newer (got ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION})")
endif()
foreach(v TASC_SOURCE_DIR TASC_GENERATED_DIR TASC_RTSAN_RUNTIME)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "tasc rtsan: -D${v}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${TASC_RTSAN_RUNTIME}")
  message(FATAL_ERROR "tasc rtsan: the RealtimeSanitizer runtime '${TASC_RTSAN_RUNTIME}' does not exist "
                      "(Debian package libclang-rt-19-dev)")
endif()
if(NOT EXISTS "${TASC_GENERATED_DIR}/rosta/rosta.cpp")
  message(FATAL_ERROR "tasc rtsan: no generated RoSta task in '${TASC_GENERATED_DIR}' (build tasc first)")
endif()
# The generated task is several translation units (tasc-taskc writes them all).
file(GLOB tasc_rosta_sources "${TASC_GENERATED_DIR}/rosta/*.cpp")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${TASC_SOURCE_DIR}/cmake")
set(TASC_WERROR ON)
include(TascWarnings)

# The loop's version header (version.cpp), as the main build writes it (a test binary: no
# project version).
set(tasc_version_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${TASC_SOURCE_DIR} -DOUTPUT=${tasc_version_dir}/tasc_version.hpp
                        -DVERSION=rtsan -P ${TASC_SOURCE_DIR}/kernel/loop/version.cmake COMMAND_ERROR_IS_FATAL ANY)
add_executable(tasc-rtsan-closed-loop
  rtsan_closed_loop.cpp
  "${TASC_SOURCE_DIR}/kernel/loop/src/simulation.cpp"
  "${TASC_SOURCE_DIR}/kernel/loop/src/log.cpp"
  "${TASC_SOURCE_DIR}/kernel/loop/src/version.cpp"
  "${TASC_SOURCE_DIR}/hal/src/simulated_robot.cpp"
  "${TASC_SOURCE_DIR}/hal/src/wheel_odometry.cpp"
  "${TASC_SOURCE_DIR}/hal/src/hardware.cpp"
  "${TASC_SOURCE_DIR}/hal/src/sim_backend.cpp"
  "${TASC_SOURCE_DIR}/kernel/src/realtime/rt_setup.cpp"
  ${tasc_rosta_sources})
target_include_directories(tasc-rtsan-closed-loop PRIVATE
  "${TASC_SOURCE_DIR}/kernel/include"
  "${TASC_SOURCE_DIR}/hal/include"
  "${TASC_SOURCE_DIR}/kernel/sim/include"
  "${TASC_SOURCE_DIR}/kernel/json/include"
  "${TASC_SOURCE_DIR}/kernel/loop/include"
  "${TASC_GENERATED_DIR}"
  "${tasc_version_dir}")
target_compile_definitions(tasc-rtsan-closed-loop PRIVATE TASC_RTSAN)
target_compile_options(tasc-rtsan-closed-loop PRIVATE -fno-omit-frame-pointer)
target_link_libraries(tasc-rtsan-closed-loop PRIVATE Eigen3::Eigen Threads::Threads
  -Wl,--whole-archive "${TASC_RTSAN_RUNTIME}" -Wl,--no-whole-archive ${CMAKE_DL_LIBS} rt)
tasc_warnings(tasc-rtsan-closed-loop)
