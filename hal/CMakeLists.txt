add_library(tasc_hal STATIC
  src/simulated_robot.cpp
)
add_library(tasc::hal ALIAS tasc_hal)
target_include_directories(tasc_hal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tasc_hal PUBLIC cxx_std_20)
tasc_warnings(tasc_hal)
