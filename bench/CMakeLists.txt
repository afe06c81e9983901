# Benchmarks of the code the task compiler generates (see bench/README.md).
find_package(benchmark REQUIRED)

# tasc-bench-task: exact Jacobians of the compiled RoSta task against its values and
# against central finite differences of its own value code; prints the two ratios.
# bench/baseline: the generator's output for RoSta before the fast generator (issue 14), under
# its own namespace, compiled in for the side-by-side BM_ValuesBaseline case.
add_executable(tasc-bench-task bench_task_jacobians.cpp baseline/rosta_baseline.cpp)
target_link_libraries(tasc-bench-task PRIVATE tasc::task::rosta tasc::allocation_counter tasc::json benchmark::benchmark)
tasc_warnings(tasc-bench-task)

# tasc-bench-kernel: the RoSta kernel cycle (TaskKernel::step) and its stages against a
# finite-difference kernel, an Orocos KDL + JacobiSVD cycle and a dynamic-size kernel;
# per-cycle percentiles. KDL comes from Debian's liborocos-kdl-dev, whose CMake package
# defines only variables (orocos_kdl_LIBRARIES = orocos-kdl, headers in /usr/include/kdl);
# without it the KDL case is left out.
find_package(orocos_kdl QUIET)
add_executable(tasc-bench-kernel bench_kernel_cycle.cpp)
target_link_libraries(tasc-bench-kernel PRIVATE tasc::task::rosta tasc::kernel tasc::sim tasc::allocation_counter
                      tasc::json benchmark::benchmark)
if(orocos_kdl_FOUND)
  target_sources(tasc-bench-kernel PRIVATE kdl_cycle.cpp)
  target_include_directories(tasc-bench-kernel SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(tasc-bench-kernel PRIVATE ${orocos_kdl_LIBRARIES})
  target_compile_definitions(tasc-bench-kernel PRIVATE TASC_BENCH_HAVE_KDL=1)
else()
  message(STATUS "orocos_kdl not found (Debian: liborocos-kdl-dev): tasc-bench-kernel without the KDL baseline")
  target_compile_definitions(tasc-bench-kernel PRIVATE TASC_BENCH_HAVE_KDL=0)
endif()
tasc_warnings(tasc-bench-kernel)

# tasc-bench-latency: wake-up latency of the 1 kHz tasc loop (the RoSta kernel step every
# period) and of cyclictest (rt-tests), running at the same time. It uses the real-time
# runner (kernel/include/tasc/realtime/periodic_runner.hpp, part of tasc::kernel) when the
# tree has it, else its own clock_nanosleep loop.
add_executable(tasc-bench-latency bench_latency.cpp)
target_link_libraries(tasc-bench-latency PRIVATE tasc::task::rosta tasc::kernel tasc::sim tasc::json benchmark::benchmark)
if(EXISTS "${PROJECT_SOURCE_DIR}/kernel/include/tasc/realtime/periodic_runner.hpp"
   AND EXISTS "${PROJECT_SOURCE_DIR}/kernel/src/realtime/rt_setup.cpp")
  target_compile_definitions(tasc-bench-latency PRIVATE TASC_BENCH_HAVE_RUNNER=1)
else()
  target_compile_definitions(tasc-bench-latency PRIVATE TASC_BENCH_HAVE_RUNNER=0)
endif()
tasc_warnings(tasc-bench-latency)
