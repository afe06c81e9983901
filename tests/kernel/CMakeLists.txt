# Kernel, simulated backend and closed-loop tests (issue 3).
tasc_test(test_kernel_units tasc::task::rosta tasc::sim)
tasc_test(test_kernel_safety tasc::task::rosta tasc::sim tasc::loop)
tasc_test(test_kernel_no_allocation tasc::task::rosta tasc::sim)
target_compile_definitions(test_kernel_no_allocation PRIVATE EIGEN_RUNTIME_NO_MALLOC)
tasc_test(test_simulated_robot tasc::hal tasc::kernel)
tasc_test(test_kernel_latency tasc::task::rosta tasc::sim)
