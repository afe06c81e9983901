find_package(Threads REQUIRED)

add_library(tasc_kernel STATIC
  src/jacobian_check.cpp
  src/realtime/rt_setup.cpp
  src/realtime/readiness.cpp
)
add_library(tasc::kernel ALIAS tasc_kernel)
target_include_directories(tasc_kernel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tasc_kernel PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_features(tasc_kernel PUBLIC cxx_std_20)
tasc_warnings(tasc_kernel)
