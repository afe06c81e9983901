# The hardware abstraction: the RobotHardware interface and lifecycle, the `sim` backend
# (SimulatedRobot), the CANopen/CiA 402 master and its SocketCAN transport, the hardware
# configuration file, the simulated drives; and the tools tasc-simcart and tasc-canopen-hil.
set(tasc_hal_sources
  src/simulated_robot.cpp
  src/wheel_odometry.cpp
  src/hardware.cpp
  src/sim_backend.cpp
  src/hal_config.cpp
  src/canopen_backend.cpp
  src/socketcan_bus.cpp
  src/can_interface_status.cpp
  src/canopen/protocol.cpp
  src/canopen/cia402.cpp
  src/canopen/can_bus.cpp
  src/canopen/master.cpp
  src/canopen/simulated_drive.cpp
  src/canopen/frame_recorder.cpp
)
# One set of objects for the ordinary library and for the statically linked tools.
add_library(tasc_hal_objects OBJECT ${tasc_hal_sources})
target_include_directories(tasc_hal_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(tasc_hal_objects PRIVATE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_features(tasc_hal_objects PUBLIC cxx_std_20)
tasc_warnings(tasc_hal_objects)

add_library(tasc_hal STATIC $<TARGET_OBJECTS:tasc_hal_objects>)
add_library(tasc::hal ALIAS tasc_hal)
target_include_directories(tasc_hal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tasc_hal PUBLIC cxx_std_20)
target_link_libraries(tasc_hal PRIVATE yaml-cpp)

add_subdirectory(tools)
