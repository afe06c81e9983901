# The RealtimeSanitizer build of the DDS measurement input's cycle side: a separate small
# project, built with clang++-19 by the CTest test dds.rtsan.build (tests/support/rtsan-build.sh),
# because the main build uses g++ (as tests/realtime/rtsan for the closed loop). It compiles the
# real DdsMeasurementInput and DdsMeasurementPublisher (bindings/dds) against Cyclone DDS and
# links the RealtimeSanitizer runtime whole.
#
#   cmake -S tests/dds/rtsan -B <dir> -DCMAKE_CXX_COMPILER=clang++-19 -DTASC_SOURCE_DIR=<repo> \
#         -DTASC_RTSAN_RUNTIME=<libclang_rt.rtsan-x86_64.a>
cmake_minimum_required(VERSION 3.25)
project(tasc_dds_rtsan LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 19)
  message(FATAL_ERROR "tasc dds rtsan: needs clang 19 or newer (got ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION})")
endif()
foreach(v TASC_SOURCE_DIR TASC_RTSAN_RUNTIME)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "tasc dds rtsan: -D${v}=... is required")
  endif()
endforeach()
if(NOT EXISTS "${TASC_RTSAN_RUNTIME}")
  message(FATAL_ERROR "tasc dds rtsan: the RealtimeSanitizer runtime '${TASC_RTSAN_RUNTIME}' does not exist "
                      "(Debian package libclang-rt-19-dev)")
endif()

find_package(CycloneDDS REQUIRED)
find_package(Threads REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${TASC_SOURCE_DIR}/cmake")
set(TASC_WERROR ON)
include(TascWarnings)

idlc_generate(TARGET tasc_dds_msgs FILES "${TASC_SOURCE_DIR}/bindings/dds/idl/tasc_msgs.idl"
              DEFAULT_EXTENSIBILITY final)
add_executable(tasc-rtsan-dds-measurement
  rtsan_measurement_input.cpp
  "${TASC_SOURCE_DIR}/bindings/dds/src/measurement.cpp"
  "${TASC_SOURCE_DIR}/bindings/dds/src/participant.cpp")
target_include_directories(tasc-rtsan-dds-measurement PRIVATE
  "${TASC_SOURCE_DIR}/bindings/dds/include"
  "${TASC_SOURCE_DIR}/hal/include"
  "${TASC_SOURCE_DIR}/kernel/include")
target_compile_options(tasc-rtsan-dds-measurement PRIVATE -fno-omit-frame-pointer)
target_link_libraries(tasc-rtsan-dds-measurement PRIVATE tasc_dds_msgs CycloneDDS::ddsc Threads::Threads
  -Wl,--whole-archive "${TASC_RTSAN_RUNTIME}" -Wl,--no-whole-archive ${CMAKE_DL_LIBS} rt)
tasc_warnings(tasc-rtsan-dds-measurement)
