# Benchmarks of the code the task compiler generates (see bench/README.md).
find_package(benchmark REQUIRED)

# tasc-bench-task: exact Jacobians of the compiled RoSta task against its values and
# against central finite differences of its own value code; prints the two ratios.
add_executable(tasc-bench-task bench_task_jacobians.cpp heap_counter.cpp)
target_link_libraries(tasc-bench-task PRIVATE tasc::task::rosta benchmark::benchmark)
tasc_warnings(tasc-bench-task)
