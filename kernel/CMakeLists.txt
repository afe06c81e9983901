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

# The heap-allocation counter (tasc/realtime/allocation_counter.hpp): replaces the global
# allocation functions of every executable it is linked into; for tests and benchmarks only,
# never for a product. The replacement malloc must not be turned back into a call of itself
# by the optimiser (-fno-builtin).
add_library(tasc_allocation_counter STATIC src/realtime/allocation_counter.cpp)
add_library(tasc::allocation_counter ALIAS tasc_allocation_counter)
target_link_libraries(tasc_allocation_counter PUBLIC tasc::kernel)
target_compile_options(tasc_allocation_counter PRIVATE -fno-builtin)
tasc_warnings(tasc_allocation_counter)

# The one JSON writer (tasc/json.hpp, header-only, Debian's nlohmann-json3-dev): NaN and inf
# are null everywhere.
add_library(tasc_json INTERFACE)
add_library(tasc::json ALIAS tasc_json)
target_include_directories(tasc_json INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/json/include>)
target_link_libraries(tasc_json INTERFACE nlohmann_json::nlohmann_json)
